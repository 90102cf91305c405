//! Per-pixel Phong shades eight pixels at a time where it can (the crate's `phong_lanes`
//! module): the image bytes equal those of the one-pixel-at-a-time path
//! (`RasterOptions::scalar_shading`) on scenes built to reach the lane code's branches.

use crate::common::*;
use lustre_core::film::Film;
use lustre_core::light::Falloff;
use lustre_core::math::{Mat4, Vec3};
use lustre_core::mesh::TriangleMesh;
use lustre_core::scene::{Scene, ShadingMode};
use lustre_core::shading::Convention;
use lustre_core::spectrum::Rgb;
use lustre_raster::{render, RasterOptions};
use lustre_scene::shapes::uv_sphere;

fn bits(f: &Film) -> Vec<u32> {
    f.pixels.iter().flat_map(|p| p.map(f32::to_bits)).collect()
}

/// Render `scene` both ways and require the same bytes; returns the lit pixel count, so a
/// test can check it shades something.
fn same_bytes(scene: &Scene) -> usize {
    let lanes = render(scene, &RasterOptions::default());
    let scalar = render(
        scene,
        &RasterOptions {
            scalar_shading: true,
            ..Default::default()
        },
    );
    let (a, b) = (bits(&lanes), bits(&scalar));
    let differing = a.iter().zip(&b).filter(|(x, y)| x != y).count();
    assert_eq!(differing, 0, "{differing} channel values differ");
    lanes
        .pixels
        .iter()
        .filter(|p| p.iter().zip(BACKGROUND).any(|(c, b)| *c != b))
        .count()
}

fn model(key: &str) -> lustre_core::material::Material {
    let info = lustre_models::find(key).expect("registered model");
    let built = info.instantiate(&Default::default()).expect("defaults");
    lustre_core::material::Material::single(key, key, built.brdf)
}

/// Coarse spheres (rim normals point past the eye: the tilt of `facing_viewer`), one
/// mirrored, a plane seen from its back, lights in front, behind and to the side.
fn busy(perspective: bool) -> Scene {
    let mut cam = camera(Vec3::new(0.4, 0.7, 4.0), Vec3::ZERO, 55.0, 200, 150);
    if !perspective {
        cam.projection = lustre_core::camera::Projection::Orthographic { height: 4.0 };
    }
    let mut s = with_shading(scene(cam), ShadingMode::Phong);
    s.ambient = Rgb([0.15, 0.2, 0.25]).into();
    s.materials
        .push(phong([0.8, 0.3, 0.2], 0.1, 0.6, 0.3, 32.0));
    s.materials.push(lambert([0.2, 0.7, 0.4]));
    s.materials.push(model("cook_torrance"));
    s.lights.push(point_light(Vec3::new(2.0, 3.0, 4.0)));
    let mut falling = point_light(Vec3::new(-2.5, 0.5, 1.0));
    falling.falloff = Falloff::InverseSquare;
    falling.intensity = 6.0;
    s.lights.push(falling);
    s.lights.push(directional_light(Vec3::new(0.3, -0.2, 1.0)));
    for i in 0..6 {
        let at = Vec3::new((i % 3) as f32 - 1.0, (i / 3) as f32 - 0.5, -0.3 * i as f32);
        let mirror = if i == 4 {
            Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0))
        } else {
            Mat4::IDENTITY
        };
        add_transformed(
            &mut s,
            uv_sphere(0.42, 10 + 4 * i, 5 + 2 * i),
            i as usize % 3,
            Mat4::from_translation(at) * mirror,
        );
    }
    // Wound to face away from the camera: lit from the side the camera sees.
    add(
        &mut s,
        quad(
            Vec3::new(-3.0, 3.0, -2.5),
            Vec3::new(3.0, 3.0, -2.5),
            Vec3::new(3.0, -3.0, -2.5),
            Vec3::new(-3.0, -3.0, -2.5),
        ),
        1,
    );
    s
}

#[test]
fn lanes_give_the_scalar_bytes_in_perspective() {
    assert!(same_bytes(&busy(true)) > 10_000);
}

#[test]
fn lanes_give_the_scalar_bytes_in_an_orthographic_view() {
    assert!(same_bytes(&busy(false)) > 10_000);
}

#[test]
fn lanes_give_the_scalar_bytes_in_the_radiometric_convention() {
    let mut s = busy(true);
    s.convention = Convention::Radiometric;
    s.ambient = Rgb([0.0; 3]).into();
    assert!(same_bytes(&s) > 10_000);
}

/// A mesh whose normals are zero (the face normal stands in) and one whose normals are
/// not unit.
#[test]
fn lanes_give_the_scalar_bytes_with_degenerate_normals() {
    let mut s = busy(true);
    let flat = TriangleMesh {
        normals: vec![Vec3::ZERO; 4],
        ..quad(
            Vec3::new(-1.5, -1.2, 0.5),
            Vec3::new(-0.5, -1.2, 0.5),
            Vec3::new(-0.5, -0.4, 0.6),
            Vec3::new(-1.5, -0.4, 0.6),
        )
    };
    add(&mut s, flat, 0);
    let long = TriangleMesh {
        normals: vec![Vec3::new(0.0, 0.4, 3.0); 4],
        ..quad(
            Vec3::new(0.5, -1.2, 0.5),
            Vec3::new(1.5, -1.2, 0.5),
            Vec3::new(1.5, -0.4, 0.6),
            Vec3::new(0.5, -0.4, 0.6),
        )
    };
    add(&mut s, long, 2);
    assert!(same_bytes(&s) > 10_000);
}

/// The light exactly at a lit point (no incidence there) and lights behind every surface.
#[test]
fn lanes_give_the_scalar_bytes_with_lights_behind_and_on_the_surface() {
    let mut s = busy(true);
    s.lights.clear();
    s.lights.push(point_light(Vec3::new(0.0, 0.0, -10.0)));
    s.lights.push(directional_light(Vec3::new(0.0, 0.0, 1.0)));
    s.lights.push(point_light(Vec3::new(-1.0, -0.5, 0.42)));
    same_bytes(&s);
}

/// With an environment the lanes add its term (`Shader::environment_rgb`) per pixel to the
/// lights' sum: the studio (maps only), the sky (its sun a directional term), and the
/// studio alone with no lights.
#[test]
fn lanes_give_the_scalar_bytes_under_an_environment() {
    for name in ["studio", "sky"] {
        let mut s = busy(true);
        s.environment = lustre_core::environment::named(name);
        assert!(s.environment.is_some(), "{name}");
        assert!(same_bytes(&s) > 10_000, "{name}");
    }
    let mut s = busy(false);
    s.environment = lustre_core::environment::named("studio");
    s.lights.clear();
    assert!(same_bytes(&s) > 10_000);
}
