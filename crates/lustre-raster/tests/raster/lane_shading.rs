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

/// The other models and forms with a lane evaluation of their own (Blinn-Phong, the
/// normalised forms, a material of two lobes), under a light with the classic falloff.
#[test]
fn lanes_give_the_scalar_bytes_for_blinn_phong_and_normalised_forms() {
    use lustre_models::{blinn_phong::BlinnPhong, phong::Phong};
    use std::sync::Arc;
    let mut s = busy(true);
    let form = |normalized, n| Phong {
        color: Rgb([0.3, 0.5, 0.9]).into(),
        ka: 0.05,
        kd: 0.5,
        ks: 0.45,
        n,
        normalized,
    };
    let material = |brdf: Arc<dyn lustre_core::brdf::Brdf>| {
        lustre_core::material::Material::single("m", "m", brdf)
    };
    s.materials[0] = material(Arc::new(BlinnPhong(form(false, 64.0))));
    s.materials[1] = material(Arc::new(form(true, 20.0)));
    let mut two = material(Arc::new(BlinnPhong(form(true, 300.0))));
    two.lobes[0].weight = 0.4;
    two.lobes.extend(lambert([0.6, 0.6, 0.2]).lobes);
    two.lobes[1].weight = 0.6;
    s.materials[2] = two;
    s.lights[0].falloff = Falloff::Classic {
        constant: 0.5,
        linear: 0.25,
        quadratic: 0.125,
    };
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

/// With an environment the lanes add its term (`Shader::environment_rgb_lanes`) to the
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
[[material]]
name = "cook torrance ggx anisotropic"
model = "cook_torrance"
distribution = "ggx"
shadowing = "smith"
paper_normalization = true
alpha_x = { texture = "checker", a = 0.1, b = 0.5, scale = 7 }
alpha_y = { image = "tile.png", scale = 3 }
kd = { texture = "grid", line = 0.1, fill = 0.4, scale = 5 }
[[material]]
name = "cook torrance gaussian"
model = "cook_torrance"
distribution = "gaussian"
alpha = { texture = "checker", a = 0.2, b = 0.4, scale = 5 }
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

/// Random unit vectors, frames and materials through `EnvShading::shade_rgb_lanes` and
/// through `EnvShading::shade_material` one point at a time: the same bits in every lane
/// (all four colour lanes), under the studio, the sky (its sun evaluated per lane) and a
/// rotated studio (the map frame's transform), for materials the lanes read from packed
/// bins (the grid's Phong, a Lambertian), for those the one-point code shades lane by lane
/// (two glossy lobes, a textured material) and for microfacet models, plastic and Ward,
/// views from behind the surface included.
#[test]
fn the_lane_environment_term_has_the_one_point_bits() {
    use lustre_core::brdf::{Brdf, EvalContext};
    use lustre_core::ibl::lanes::{FrameLanes, F8, LANES, V8};
    use lustre_core::ibl::EnvShading;
    use lustre_core::math::{Frame, Mat3};

    let d = lustre_testkit::scratch_dir("raster-env-lanes");
    let textured = lustre_testkit::load(
        &lustre_testkit::scenes::BallOnFloor {
            ball: "model = \"phong\"\ncolor = { texture = \"checker\", a = [0.9, 0.2, 0.1], b = [0.1, 0.1, 0.8], scale = 4 }",
            ..Default::default()
        }
        .text(),
        &d,
    )
    .materials;
    let mut two_lobes = phong([0.8, 0.3, 0.2], 0.1, 0.6, 0.3, 32.0);
    two_lobes.lobes.extend(model("cook_torrance").lobes);
    let mut mats = vec![
        phong([0.8, 0.3, 0.2], 0.1, 0.6, 0.3, 32.0),
        lambert([0.2, 0.7, 0.4]),
        model("cook_torrance"),
        model("conductor"),
        model("plastic"),
        model("ward"),
        two_lobes,
    ];
    mats.extend(textured.into_iter().filter(|m| m.textures.is_some()));
    assert_eq!(mats.len(), 8, "the textured material");
    let mut rotated = lustre_core::environment::named("studio").unwrap();
    rotated.orientation = Mat3::from_rotation_y(0.7) * Mat3::from_rotation_x(0.3);
    let envs = [
        ("studio", lustre_core::environment::named("studio").unwrap()),
        ("sky", lustre_core::environment::named("sky").unwrap()),
        ("rotated studio", rotated),
    ];
    let mut state = 0x9e37_79b9_u32;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 17;
        state ^= state << 5;
        (state as f32 / u32::MAX as f32) * 2.0 - 1.0
    };
    let mut unit = move || loop {
        let v = Vec3::new(next(), next(), next());
        if v.length_squared() > 1e-4 && v.length_squared() <= 1.0 {
            break v.normalize();
        }
    };
    for (name, env) in &envs {
        let shading = EnvShading::new(env, &mats, &[EvalContext::RGB], std::f32::consts::PI);
        let (mut lit, mut compared) = (0, 0);
        for round in 0..400 {
            let len = 1 + round % LANES;
            let mut frames = [Frame::from_normal(Vec3::Z); LANES];
            let mut wos = [Vec3::Z; LANES];
            let mut material = [0usize; LANES];
            for l in 0..LANES {
                frames[l] = Frame::from_normal(unit());
                wos[l] = unit();
                // One index past the materials: no environment light.
                material[l] = (next().abs() * (mats.len() + 1) as f32) as usize % (mats.len() + 1);
            }
            let lanes = |f: &dyn Fn(usize) -> Vec3| V8 {
                x: F8(std::array::from_fn(|l| f(l).x)),
                y: F8(std::array::from_fn(|l| f(l).y)),
                z: F8(std::array::from_fn(|l| f(l).z)),
            };
            let frame = FrameLanes {
                s: lanes(&|l| frames[l].s),
                t: lanes(&|l| frames[l].t),
                n: lanes(&|l| frames[l].n),
            };
            let brdf = |l: usize| -> &dyn Brdf { mats.get(material[l]).unwrap_or(&mats[0]) };
            let got = shading.shade_rgb_lanes(len, &material, brdf, &frame, &lanes(&|l| wos[l]));
            for l in 0..LANES {
                let want = if l < len {
                    shading.shade_material(0, Some(material[l]), brdf(l), &frames[l], wos[l], true)
                } else {
                    lustre_core::spectrum::Spectrum::ZERO
                };
                assert_eq!(
                    got[l].0.map(f32::to_bits),
                    want.0.map(f32::to_bits),
                    "{name}, round {round}, lane {l} (material {}): {:?} against {:?}",
                    material[l],
                    got[l],
                    want
                );
                compared += 1;
                lit += usize::from(!want.is_black());
            }
        }
        // Most points face the viewer's side of their frame and are lit.
        assert!(lit > compared / 3, "{name}: {lit} of {compared} lit");
    }
}
