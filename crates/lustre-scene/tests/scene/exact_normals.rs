//! `normals = "exact"`: the exact surface's normals at the vertices, per object.

use lustre_scene::load_str;
use std::path::Path;

const CAMERA: &str = "[camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\n";

fn load(text: &str) -> lustre_scene::LoadedScene {
    load_str(text, "scene.toml", Path::new(".")).unwrap_or_else(|e| panic!("{e}"))
}

/// The largest distance (about the angle in radians) between a sphere mesh's vertex normals
/// and the radial direction at each vertex.
fn worst_radial_angle(mesh: &lustre_core::mesh::TriangleMesh) -> f32 {
    mesh.positions
        .iter()
        .zip(&mesh.normals)
        .map(|(p, n)| (*n - p.normalize()).length())
        .fold(0.0, f32::max)
}

#[test]
fn a_coarse_sphere_gets_radial_normals_exact_and_averaged_ones_mesh() {
    let sphere = |normals: &str| {
        let text = format!(
            "{CAMERA}\n[[object]]\nshape = \"sphere\"\nsegments = [12, 6]\nnormals = \"{normals}\"\n"
        );
        load(&text).scene.objects[0].mesh.clone()
    };
    assert!(worst_radial_angle(&sphere("exact")) < 1e-5);
    // Averaged over the faces of a 12 x 6 sphere, the normals lean toward the larger faces.
    let averaged = worst_radial_angle(&sphere("angle"));
    assert!(averaged > 0.01, "{averaged}");
}

#[test]
fn a_circular_revolution_profile_gets_the_sphere_normals() {
    // Half a unit circle from the bottom pole to the top, 7 uneven steps.
    let angles = [0.0f64, 0.3, 0.7, 1.2, 1.9, 2.5, 3.0];
    let mut profile: Vec<String> = angles
        .iter()
        .map(|a| format!("[{}, {}]", a.sin(), -a.cos()))
        .collect();
    profile.push("[0, 1]".into());
    let text = |normals: &str| {
        format!(
            "{CAMERA}\n[[object]]\nshape = \"revolution\"\nsegments = 12\nprofile = [{}]\nnormals = \"{normals}\"\n",
            profile.join(", ")
        )
    };
    let exact = load(&text("exact")).scene.objects[0].mesh.clone();
    let worst = worst_radial_angle(&exact);
    assert!(worst < 1e-4, "{worst}");
    let computed = load(&text("angle")).scene.objects[0].mesh.clone();
    assert!(worst_radial_angle(&computed) > 0.02);
}

#[test]
fn the_teapot_exact_normals_differ_from_the_averaged_ones_at_a_coarse_level() {
    let teapot = |normals: &str| {
        let text = format!(
            "{CAMERA}\n[[object]]\nshape = \"teapot\"\nlevel = 3\nnormals = \"{normals}\"\n"
        );
        load(&text).scene.objects[0].mesh.clone()
    };
    let (exact, file) = (teapot("exact"), teapot("file"));
    assert_eq!(exact.triangle_count(), file.triangle_count());
    // At each place both meshes have a vertex, the closest pair of normals: a coarse cut's
    // averaged normals lean away from the patches' somewhere on the body.
    let mut worst = 0.0f32;
    for (p, n) in exact.positions.iter().zip(&exact.normals) {
        let closest = file
            .positions
            .iter()
            .zip(&file.normals)
            .filter(|(q, _)| (**q - *p).length() < 1e-4)
            .map(|(_, m)| (*m - *n).length())
            .fold(f32::INFINITY, f32::min);
        if closest.is_finite() {
            worst = worst.max(closest);
        }
    }
    assert!(worst > 0.05, "{worst}");
}

#[test]
fn exact_normals_on_an_obj_are_an_error_naming_the_field() {
    let dir = std::env::temp_dir().join(format!("lustre-exact-normals-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("tri.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let text =
        format!("{CAMERA}\n[[object]]\nshape = \"obj\"\nfile = \"tri.obj\"\nnormals = \"exact\"\n");
    let err = load_str(&text, "scene.toml", &dir).unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains("normals") && msg.contains("exact"), "{msg}");
    assert_eq!(err.line(), Some(8), "{msg}");
    std::fs::remove_dir_all(&dir).ok();
}
