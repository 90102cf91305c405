//! Bad input is skipped, never a panic or a NaN pixel.

use crate::common::*;
use lustre_core::math::{Mat4, Vec3};
use lustre_core::mesh::TriangleMesh;
use lustre_core::scene::ShadingMode;
use lustre_raster::{coverage_counts, depth_buffer, render, RasterOptions};

fn check(s: &lustre_core::scene::Scene) {
    for mode in [ShadingMode::Flat, ShadingMode::Gouraud, ShadingMode::Phong] {
        let s = with_shading(s.clone(), mode);
        let film = render(&s, &RasterOptions::default());
        assert!(film.pixels.iter().flatten().all(|v| v.is_finite()));
        let _ = depth_buffer(&s);
        let _ = coverage_counts(&s);
    }
}

#[test]
fn degenerate_and_non_finite_geometry_is_skipped() {
    let mut s = scene(camera(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, 60.0, 70, 50));
    s.materials.push(lambert([0.5; 3]));
    s.lights.push(point_light(Vec3::new(1.0, 1.0, 1.0)));
    let nan = Vec3::new(f32::NAN, 0.0, 0.0);
    let inf = Vec3::new(f32::INFINITY, 1.0, 0.0);
    let huge = Vec3::new(1e30, -1e30, 0.5);
    let p = [
        Vec3::new(-1.0, -1.0, 0.0),
        Vec3::new(1.0, -1.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
    ];
    let m = TriangleMesh {
        positions: vec![p[0], p[1], p[2], nan, inf, huge, p[0], p[0]],
        // Fewer normals than positions, one of them zero.
        normals: vec![Vec3::Z, Vec3::ZERO],
        tangents: Some(vec![Vec3::X]),
        uvs: None,
        indices: vec![
            [0, 1, 2],
            [0, 1, 3],
            [4, 1, 2],
            [5, 0, 1],
            [6, 7, 0], // zero area
            [0, 0, 0],
            [0, 1, 99], // index out of range
        ],
    };
    add(&mut s, m, 0);
    // An object whose material does not exist, and an empty one.
    add(&mut s, quad(p[0], p[1], p[2], p[2]), 7);
    add(&mut s, TriangleMesh::default(), 0);
    // A singular transform.
    add_transformed(&mut s, quad(p[0], p[1], p[2], p[2]), 0, Mat4::ZERO);
    check(&s);
    let film = render(&s, &RasterOptions::default());
    assert!(film.pixels.iter().any(|px| *px != BACKGROUND));
}

#[test]
fn zero_sized_images_render_empty() {
    for (w, h) in [(0, 0), (0, 10), (10, 0)] {
        let mut s = scene(camera(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, 60.0, w, h));
        s.materials.push(lambert([0.5; 3]));
        add(&mut s, quad(Vec3::X, Vec3::Y, Vec3::Z, Vec3::ONE), 0);
        let film = render(&s, &RasterOptions::default());
        assert_eq!(film.pixels.len(), (w * h) as usize);
        assert!(coverage_counts(&s).is_empty());
    }
}

#[test]
fn progress_reaches_one() {
    let mut s = scene(camera(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, 60.0, 200, 150));
    s.materials.push(lambert([0.5; 3]));
    add(&mut s, square_at_z0(1.0), 0);
    let last = std::sync::Mutex::new(Vec::new());
    let progress = |f: f32| last.lock().unwrap().push(f);
    render(
        &s,
        &RasterOptions {
            progress: Some(&progress),
            ..Default::default()
        },
    );
    let seen = last.into_inner().unwrap();
    assert!(seen.iter().all(|f| (0.0..=1.0).contains(f)));
    assert!((seen.iter().cloned().fold(0.0, f32::max) - 1.0).abs() < 1e-6);
}
