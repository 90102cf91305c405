//! Textures in the tracer: a uniform texture renders the constant's bytes in both colour
//! modes, and a textured material varies where its texture does.

use lustre_core::film::Film;
use lustre_core::scene::Scene;
use lustre_testkit::scenes::BallOnFloor;
use lustre_testkit::text::camera_up;
use lustre_testkit::{load, load_full, scratch_dir};
use lustre_trace::{render, TraceOptions};
use std::path::Path;

/// The testkit's sphere on a plane under the key and the panel light, traced with direct
/// light (radiometric), with the given lines for the sphere's Cook-Torrance material and the
/// plane's Lambert one.
fn scene(ball: &str, floor: &str, mode: &str) -> String {
    BallOnFloor {
        top: "background = [0.1, 0.1, 0.1]",
        render: &format!(
            "renderer = \"direct\"\nspp = 4\ncolor_mode = \"{mode}\"\nconvention = \"radiometric\""
        ),
        ball: &format!("model = \"cook_torrance\"\n{ball}"),
        floor: &format!("model = \"lambert\"\n{floor}"),
        panel: true,
        ..BallOnFloor::default()
    }
    .text()
}

fn trace(s: &Scene) -> Film {
    render(s, &TraceOptions::from_scene(s))
}

#[test]
fn a_uniform_texture_renders_the_bytes_of_its_constant() {
    let d = scratch_dir("trace-tex-uniform");
    Film::new(3, 7, [0.25, 0.5, 0.75])
        .write_exr(&d.join("flat.exr"))
        .unwrap();
    let constant = ("alpha = 0.3", "color = [0.25, 0.5, 0.75]");
    let textured = (
        r#"alpha = { texture = "checker", a = 0.3, b = 0.3, scale = 5, rotation_deg = 10 }"#,
        r#"color = { image = "flat.exr", scale = [3, 2], wrap = "mirror" }"#,
    );
    for mode in ["rgb", "spectral"] {
        let a = load(&scene(constant.0, constant.1, mode), &d);
        let b = load(&scene(textured.0, textured.1, mode), &d);
        assert!(b.materials.iter().all(|m| m.textures.is_some()));
        assert!(
            trace(&a).pixels == trace(&b).pixels,
            "{mode}: the textured image differs"
        );
    }
}

#[test]
fn a_checker_floor_alternates_between_its_colours() {
    let d = Path::new(".");
    let plain = load(&scene("alpha = 0.3", "color = [0.8, 0.8, 0.8]", "rgb"), d);
    let checker = load(
        &scene(
            "alpha = 0.3",
            r#"color = { texture = "checker", a = [0.8, 0.8, 0.8], b = [0.1, 0.1, 0.1], scale = 3 }"#,
            "rgb",
        ),
        d,
    );
    let (fp, fc) = (trace(&plain), trace(&checker));
    // Floor pixels are either as bright as the plain floor (a cells) or about 1/8 of it.
    let (mut same, mut dark) = (0, 0);
    for (p, c) in fp.pixels.iter().zip(&fc.pixels) {
        if p[1] > 0.2 && (p[1] - 0.1).abs() > 1e-3 {
            let r = c[1] / p[1];
            if (r - 1.0).abs() < 1e-4 {
                same += 1;
            } else if (r - 0.125).abs() < 0.02 {
                dark += 1;
            }
        }
    }
    assert!(
        same > 100 && dark > 100,
        "{same} unchanged, {dark} darkened"
    );
}

/// The built-in sphere written as an OBJ with its UVs and normals (no tangents).
fn sphere_obj(path: &Path, segments_u: u32, segments_v: u32) {
    let m = lustre_scene::shapes::uv_sphere(1.0, segments_u, segments_v);
    let mut s = String::new();
    for p in &m.positions {
        s += &format!("v {:?} {:?} {:?}\n", p.x, p.y, p.z);
    }
    for n in &m.normals {
        s += &format!("vn {:?} {:?} {:?}\n", n.x, n.y, n.z);
    }
    for t in m.uvs.as_ref().unwrap() {
        s += &format!("vt {:?} {:?}\n", t.x, t.y);
    }
    for [a, b, c] in &m.indices {
        let (a, b, c) = (a + 1, b + 1, c + 1);
        s += &format!("f {a}/{a}/{a} {b}/{b}/{b} {c}/{c}/{c}\n");
    }
    std::fs::write(path, s).unwrap();
}

fn anisotropic_sphere(object: &str) -> String {
    let camera = camera_up([0.0, -3.2, 1.2], [0.0; 3], [0.0, 0.0, 1.0], 40.0, 64, 64);
    format!(
        r#"
background = [0, 0, 0]
{camera}
[render]
renderer = "direct"
spp = 4
convention = "radiometric"
[[material]]
name = "brushed"
model = "cook_torrance"
color = [0.9, 0.6, 0.3]
kd = 0.0
ks = 1.0
alpha_x = 0.05
alpha_y = 0.4
[[light]]
name = "key"
type = "point"
position = [2, -3, 3]
intensity = 20
[[light]]
name = "fill"
type = "point"
position = [-3, -2, -1]
intensity = 8
[[object]]
name = "ball"
material = "brushed"
{object}
"#
    )
}

/// An anisotropic model on the sphere given as an OBJ with UVs (tangents from MikkTSpace)
/// gives the built-in sphere's image (tangents along the longitude): the frame follows u.
#[test]
fn an_anisotropic_obj_sphere_with_uvs_matches_the_built_in_sphere() {
    let d = scratch_dir("trace-aniso");
    sphere_obj(&d.join("sphere.obj"), 48, 24);
    let built_in = load(
        &anisotropic_sphere("shape = \"sphere\"\nsegments = [48, 24]"),
        &d,
    );
    let loaded = load_full(
        &anisotropic_sphere("shape = \"obj\"\nfile = \"sphere.obj\""),
        &d,
    );
    assert!(loaded.scene.objects[0].mesh.tangents.is_some());
    assert!(
        loaded.warnings.iter().all(|w| !w.contains("without UVs")),
        "{:?}",
        loaded.warnings
    );
    let (a, b) = (trace(&built_in), trace(&loaded.scene));
    let mut errors: Vec<f64> = a
        .pixels
        .iter()
        .zip(&b.pixels)
        .filter(|(p, _)| p[0] > 1e-3)
        .map(|(p, q)| ((p[0] - q[0]).abs() / p[0]) as f64)
        .collect();
    assert!(errors.len() > 300, "{} lit pixels", errors.len());
    errors.sort_by(f64::total_cmp);
    let median = errors[errors.len() / 2];
    eprintln!(
        "median relative error {median:.2e} over {} pixels",
        errors.len()
    );
    assert!(median < 1e-2, "median relative error {median}");
}

#[test]
fn an_anisotropic_material_on_a_mesh_without_uvs_is_warned_about() {
    let d = scratch_dir("trace-aniso-nouv");
    std::fs::write(d.join("tri.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let loaded = load_full(
        &anisotropic_sphere("shape = \"obj\"\nfile = \"tri.obj\""),
        &d,
    );
    assert!(
        loaded
            .warnings
            .iter()
            .any(|w| w.contains("anisotropic material \"brushed\"") && w.contains("without UVs")),
        "{:?}",
        loaded.warnings
    );
}
