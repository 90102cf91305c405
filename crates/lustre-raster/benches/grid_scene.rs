//! The benchmark scene of issue 2, built in code: a 10 x 10 grid of UV spheres (radius
//! 0.45, 140 x 70 segments, 1.0 apart, centred on the origin) at 1920 x 1080, camera at
//! (0, 0, 12) looking at the origin with a 45 degree vertical field of view, one point light
//! at (5, 5, 10), Phong ka 0.1 kd 0.6 ks 0.3 n 32, colour (0.8, 0.3, 0.2).

use lustre_core::brdf::Brdf;
use lustre_core::camera::Camera;
use lustre_core::light::{Falloff, Light, LightKind};
use lustre_core::material::Material;
use lustre_core::math::{Mat4, Vec3};
use lustre_core::mesh::Object;
use lustre_core::scene::{RenderSettings, Scene, ShadingMode};
use lustre_core::shading::Convention;
use lustre_core::spectrum::Rgb;
use lustre_models::phong::Phong;
use lustre_scene::shapes::uv_sphere;
use std::sync::Arc;

/// `side` x `side` spheres (10 for the grid, 1 for the single sphere).
pub fn sphere_grid(side: u32, shading: ShadingMode) -> Scene {
    let brdf: Arc<dyn Brdf> = Arc::new(Phong {
        color: Rgb([0.8, 0.3, 0.2]).into(),
        ka: 0.1,
        kd: 0.6,
        ks: 0.3,
        n: 32.0,
        normalized: false,
    });
    // One mesh shared by every sphere, placed by each object's transform.
    let mesh = Arc::new(uv_sphere(0.45, 140, 70));
    let offset = (side as f32 - 1.0) / 2.0;
    let mut objects = Vec::new();
    for j in 0..side {
        for i in 0..side {
            let centre = Vec3::new(i as f32 - offset, j as f32 - offset, 0.0);
            objects.push(Object {
                name: format!("sphere_{i}_{j}"),
                mesh: mesh.clone(),
                transform: Mat4::from_translation(centre),
                material: 0,
            });
        }
    }
    Scene {
        camera: Camera {
            eye: Vec3::new(0.0, 0.0, 12.0),
            look_at: Vec3::ZERO,
            up: Vec3::Y,
            fov_y: 45f32.to_radians(),
            width: 1920,
            height: 1080,
            near: 0.1,
            far: 100.0,
            projection: lustre_core::camera::Projection::Perspective,
        },
        objects,
        materials: vec![Material::single("red_plastic", "phong", brdf)],
        lights: vec![Light {
            name: "key".into(),
            kind: LightKind::Point {
                position: Vec3::new(5.0, 5.0, 10.0),
            },
            color: Rgb::WHITE.into(),
            intensity: 1.0,
            falloff: Falloff::None,
        }],
        area_lights: Vec::new(),
        background: Rgb([0.0; 3]),
        environment: None,
        ambient: lustre_core::spectrum::FittedRgb::WHITE,
        convention: Convention::Classic,
        settings: RenderSettings {
            shading,
            ..RenderSettings::default()
        },
    }
}
