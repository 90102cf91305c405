//! A row of spheres lit only by a built-in environment, rendered by the raster's
//! image-based lighting: `cargo run --release -p lustre-raster --example ibl_spheres --
//! studio out.png [spectral]`. Left to right: white Lambertian, red plastic, copper at
//! alpha 0.05, 0.3 and 0.6, gold at alpha 0.15, a Phong material (n = 64).

use lustre_core::brdf::{ParamSet, ParamValue};
use lustre_core::camera::Camera;
use lustre_core::material::Material;
use lustre_core::math::{Mat4, Vec3};
use lustre_core::mesh::Object;
use lustre_core::scene::{RenderSettings, Scene};
use lustre_core::shading::Convention;
use lustre_core::spectrum::{ColorMode, Rgb};
use std::sync::Arc;

fn material(key: &str, params: &[(&str, ParamValue)]) -> Material {
    let mut set = ParamSet::new();
    for (n, v) in params {
        set.set(n, v.clone());
    }
    let brdf = lustre_models::find(key)
        .expect("model")
        .instantiate(&set)
        .expect("builds")
        .brdf;
    Material::single(key, key, brdf)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let env_name = args.get(1).map_or("studio", String::as_str);
    let out = args.get(2).map_or("ibl_spheres.png", String::as_str);
    let spectral = args.get(3).is_some_and(|a| a == "spectral");
    let text = |s: &str| ParamValue::Text(s.into());
    let materials = vec![
        material("lambert", &[("color", ParamValue::Color([0.8, 0.8, 0.8]))]),
        material("plastic", &[]),
        material(
            "conductor",
            &[("material", text("Cu")), ("alpha", ParamValue::Float(0.05))],
        ),
        material(
            "conductor",
            &[("material", text("Cu")), ("alpha", ParamValue::Float(0.3))],
        ),
        material(
            "conductor",
            &[("material", text("Cu")), ("alpha", ParamValue::Float(0.6))],
        ),
        material(
            "conductor",
            &[("material", text("Au")), ("alpha", ParamValue::Float(0.15))],
        ),
        material("phong", &[("n", ParamValue::Float(64.0))]),
    ];
    let mesh = Arc::new(lustre_scene::shapes::uv_sphere(0.45, 96, 48));
    let count = materials.len();
    let objects = (0..count)
        .map(|i| Object {
            name: format!("sphere_{i}"),
            mesh: mesh.clone(),
            transform: Mat4::from_translation(Vec3::new(
                i as f32 - (count as f32 - 1.0) / 2.0,
                0.0,
                0.0,
            )),
            material: i,
        })
        .collect();
    let scene = Scene {
        camera: Camera {
            eye: Vec3::new(0.0, 0.0, 9.0),
            look_at: Vec3::ZERO,
            up: Vec3::Y,
            fov_y: 12f32.to_radians(),
            width: 140 * count as u32,
            height: 160,
            near: 0.1,
            far: 100.0,
            projection: lustre_core::camera::Projection::Perspective,
        },
        objects,
        materials,
        lights: Vec::new(),
        area_lights: Vec::new(),
        background: Rgb([0.05; 3]),
        environment: lustre_core::environment::named(env_name),
        ambient: lustre_core::spectrum::FittedRgb::BLACK,
        convention: Convention::Radiometric,
        settings: RenderSettings {
            color_mode: if spectral {
                ColorMode::Spectral
            } else {
                ColorMode::Rgb
            },
            ..RenderSettings::default()
        },
    };
    let start = std::time::Instant::now();
    let film = lustre_raster::render(&scene, &Default::default());
    eprintln!("rendered in {:.3} s", start.elapsed().as_secs_f64());
    film.write_png(
        std::path::Path::new(out),
        0.0,
        lustre_core::scene::ToneMap::Reinhard,
    )
    .expect("write");
}
