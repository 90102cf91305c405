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

/// Textured materials, loaded from scene text: an image (13 x 7, not a power of two; 16 x 16)
/// on colour and scalar parameters in each wrap mode, trilinear and bilinear, minified
/// (a large UV scale: the coarser mip levels and the blends between them) and magnified (a
/// UV scale under one: many pixels per texel), a checker and a grid (filtered and point
/// sampled), a mix and a scale, on Phong, Lambert and Cook-Torrance lobes.
fn textured_materials(dir: &std::path::Path) -> Vec<lustre_core::material::Material> {
    let ramp = image::RgbImage::from_fn(13, 7, |x, y| {
        image::Rgb([
            (30 + 15 * x) as u8,
            (40 + 25 * y) as u8,
            (60 + ((x * 7 + y * 13) % 11) * 15) as u8,
        ])
    });
    ramp.save(dir.join("ramp.png")).unwrap();
    let tile = image::RgbImage::from_fn(16, 16, |x, y| {
        let v = (40 + ((x * 5 + y * 3) % 16) * 12) as u8;
        image::Rgb([v, v, v])
    });
    tile.save(dir.join("tile.png")).unwrap();
    let text = r#"
[camera]
eye = [0.0, 0.0, 4.0]
look_at = [0.0, 0.0, 0.0]
[[material]]
name = "phong image"
model = "phong"
color = { image = "ramp.png", scale = 3, rotation_deg = 20 }
ks = { texture = "checker", a = 0.1, b = 0.6, scale = 6 }
n = { texture = "grid", line = 4, fill = 40, width = 0.2, scale = 5 }
[[material]]
name = "lambert magnified"
model = "lambert"
color = { image = "ramp.png", wrap = "clamp", scale = 0.4, offset = [-0.1, 0.3] }
[[material]]
name = "cook torrance minified"
model = "cook_torrance"
color = { texture = "checker", a = [0.8, 0.4, 0.2], b = [0.2, 0.4, 0.8], scale = 40 }
alpha = { image = "tile.png", wrap = "mirror", scale = 25 }
ks = { texture = "grid", line = 0.2, fill = 0.6, scale = 12 }
kd = 0.5
[[material]]
name = "phong bilinear"
model = "phong"
color = { texture = "mix", a = [0.9, 0.2, 0.1], b = { image = "ramp.png", filter = "bilinear", wrap = "mirror", scale = 9 }, amount = { texture = "checker", a = 0.2, b = 0.9, scale = 3, filter = "bilinear" } }
ks = { texture = "scale", input = { image = "tile.png", filter = "bilinear", scale = 0.7 }, by = 0.8 }
n = { texture = "grid", line = 8, fill = 30, scale = 7, filter = "bilinear" }
"#;
    let materials = lustre_testkit::load(text, dir).materials;
    assert!(materials.iter().all(|m| m.textures.is_some()));
    materials
}

/// The busy scene with the textured materials, one per sphere in turn, and a plane at a
/// grazing angle with UVs (its far end minified past the coarsest levels).
fn textured(perspective: bool, dir: &std::path::Path) -> Scene {
    let mut s = busy(perspective);
    s.materials = textured_materials(dir);
    for (i, o) in s.objects.iter_mut().enumerate() {
        o.material = i % s.materials.len();
    }
    let mut floor = quad(
        Vec3::new(-4.0, -1.6, 1.5),
        Vec3::new(4.0, -1.6, 1.5),
        Vec3::new(4.0, -1.2, -30.0),
        Vec3::new(-4.0, -1.2, -30.0),
    );
    floor.uvs = Some(
        [[0.0, 0.0], [2.0, 0.0], [2.0, 16.0], [0.0, 16.0]]
            .map(|[u, v]| lustre_core::math::Vec2::new(u, v))
            .to_vec(),
    );
    for material in 0..s.materials.len() {
        let shift = Mat4::from_translation(Vec3::new(0.0, -0.05 * material as f32, 0.0));
        let mut piece = floor.clone();
        piece.positions = piece
            .positions
            .iter()
            .map(|p| Vec3::new(p.x / 4.0 + 2.0 * material as f32 - 3.0, p.y, p.z))
            .collect();
        add_transformed(&mut s, piece, material, shift);
    }
    s
}

#[test]
fn lanes_give_the_scalar_bytes_on_textured_materials() {
    let d = lustre_testkit::scratch_dir("lanes-textured");
    assert!(same_bytes(&textured(true, &d)) > 10_000);
    assert!(same_bytes(&textured(false, &d)) > 10_000);
}

#[test]
fn lanes_give_the_scalar_bytes_on_textured_materials_under_an_environment() {
    let d = lustre_testkit::scratch_dir("lanes-textured-env");
    let mut s = textured(true, &d);
    s.environment = lustre_core::environment::named("studio");
    assert!(same_bytes(&s) > 10_000);
    s.environment = lustre_core::environment::named("sky");
    s.convention = Convention::Radiometric;
    assert!(same_bytes(&s) > 10_000);
}
