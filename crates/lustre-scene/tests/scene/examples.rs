//! Every built-in example loads, and the ones with a stated content have it.

use lustre_core::light::{Falloff, LightKind};
use lustre_core::scene::{Renderer, ShadingMode};
use lustre_core::shading::Convention;
use std::sync::Arc;

#[test]
fn every_example_loads_without_error() {
    assert!(lustre_scene::examples().len() >= 9);
    for e in lustre_scene::examples() {
        let loaded = e
            .load()
            .unwrap_or_else(|err| panic!("example {} failed: {err}", e.name));
        assert_eq!(loaded.source, format!("example:{}", e.name));
        assert!(!loaded.scene.objects.is_empty(), "{}", e.name);
        assert!(
            loaded.warnings.is_empty(),
            "example {} warns: {:?}",
            e.name,
            loaded.warnings
        );
        assert!(!e.description.is_empty());
    }
}

#[test]
fn examples_on_disk_match_the_embedded_copies() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    for e in lustre_scene::examples() {
        let path = dir.join(format!("{}.toml", e.name));
        let loaded = lustre_scene::load_file(&path).unwrap();
        assert_eq!(
            loaded.scene.objects.len(),
            e.load().unwrap().scene.objects.len()
        );
    }
}

#[test]
fn default_scene_is_the_default_example() {
    let d = lustre_scene::default_scene();
    assert_eq!(d.source, "example:default");
    assert!(d.scene.triangle_count() > 1000);
    assert!(lustre_scene::example("nope").is_none());
}

#[test]
fn teapot_shading_examples_differ_only_in_shading() {
    let modes = [
        ("teapot_flat", ShadingMode::Flat),
        ("teapot_gouraud", ShadingMode::Gouraud),
        ("teapot_phong", ShadingMode::Phong),
    ];
    for (name, mode) in modes {
        let s = lustre_scene::example(name).unwrap().load().unwrap().scene;
        assert_eq!(s.settings.shading, mode);
    }
}

#[test]
fn bench_scene_is_exactly_the_benchmark() {
    let s = lustre_scene::example("bench_spheres")
        .unwrap()
        .load()
        .unwrap()
        .scene;
    assert_eq!((s.camera.width, s.camera.height), (1920, 1080));
    assert_eq!(s.camera.eye, glam::Vec3::new(0.0, 0.0, 12.0));
    assert_eq!(s.camera.look_at, glam::Vec3::ZERO);
    assert_eq!(s.camera.up, glam::Vec3::Y);
    assert!((s.camera.fov_y - 45f32.to_radians()).abs() < 1e-6);
    assert_eq!(s.objects.len(), 100);
    // 2 * 140 * 69 per sphere: the pole rows are triangles, not degenerate quads, so the
    // issue's nominal 19,600 (= 2 * 140 * 70) counts 280 triangles that would have no area.
    assert_eq!(s.triangle_count(), 100 * 2 * 140 * 69);
    // One mesh shared by all spheres.
    assert!(s
        .objects
        .iter()
        .all(|o| Arc::ptr_eq(&o.mesh, &s.objects[0].mesh)));
    let (lo, hi) = s.objects[0].mesh.bounds();
    assert!((hi - lo - glam::Vec3::splat(0.9)).length() < 1e-5);
    // Centred grid, spacing 1.
    let mut xs: Vec<f32> = s.objects.iter().map(|o| o.transform.w_axis.x).collect();
    xs.sort_by(f32::total_cmp);
    xs.dedup();
    assert_eq!(xs.len(), 10);
    assert_eq!((xs[0], xs[9]), (-4.5, 4.5));
    assert_eq!(s.lights.len(), 1);
    assert_eq!(
        s.lights[0].kind,
        LightKind::Point {
            position: glam::Vec3::new(5.0, 5.0, 10.0)
        }
    );
    assert_eq!(s.lights[0].falloff, Falloff::None);
    assert_eq!(s.settings.shading, ShadingMode::Phong);
    assert_eq!(s.settings.renderer, Renderer::Raster);
    assert_eq!(s.convention, Convention::Classic);
    assert_eq!(s.materials.len(), 1);
    assert_eq!(s.materials[0].lobes[0].model, "phong");
}

#[test]
fn cornell_box_uses_the_measured_geometry() {
    let s = lustre_scene::example("cornell_box")
        .unwrap()
        .load()
        .unwrap()
        .scene;
    let names: Vec<&str> = s.objects.iter().map(|o| o.name.as_str()).collect();
    assert!(names.contains(&"cornell_box/left_wall"), "{names:?}");
    let red = s.materials.iter().position(|m| m.name == "red").unwrap();
    let left = s
        .objects
        .iter()
        .find(|o| o.name == "cornell_box/left_wall")
        .unwrap();
    assert_eq!(left.material, red);
    // The widest view inside the box's front edges (the example's comment says why).
    assert!((s.camera.fov_y.to_degrees() - 37.5).abs() < 1e-3);
    assert_eq!(s.camera.eye, glam::Vec3::new(278.0, 273.0, -800.0));
    // The point light is under the ceiling (y = 548.8), above the light patch.
    match s.lights[0].kind {
        LightKind::Point { position } => assert!(position.y < 548.8 && position.y > 500.0),
        other => panic!("{other:?}"),
    }
}

#[test]
fn the_complete_example_in_format_md_loads() {
    let doc = include_str!("../../FORMAT.md");
    let start = doc.find("```toml\n").expect("a toml block") + "```toml\n".len();
    let end = start + doc[start..].find("```").unwrap();
    let loaded = lustre_scene::load_str(&doc[start..end], "FORMAT.md", std::path::Path::new("."))
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(loaded.scene.objects.len(), 3);
    assert_eq!(
        loaded.scene.materials.len(),
        3,
        "porcelain, coated and default"
    );
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
}
