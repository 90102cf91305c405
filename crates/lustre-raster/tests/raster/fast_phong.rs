//! Fast Phong (Bishop and Weimer 1986) against exact per-pixel Phong.

use crate::common::*;
use lustre_core::film::Film;
use lustre_core::math::Vec3;
use lustre_core::scene::{Scene, ShadingMode};
use lustre_raster::{render, RasterOptions};

/// `s` rendered with exact per-pixel Phong and with fast Phong.
fn exact_and_fast(s: &Scene) -> (Film, Film) {
    let with = |mode| render(&with_shading(s.clone(), mode), &RasterOptions::default());
    (with(ShadingMode::Phong), with(ShadingMode::FastPhong))
}

#[test]
fn fast_phong_is_exact_where_the_series_is() {
    // A constant normal, a Lambertian model and a directional light: the intensity is the
    // same at every pixel, a polynomial of degree zero, which its Taylor series (and the
    // forward differences stepping it) reproduce exactly. Large triangles, spans that cross
    // tiles.
    let mut s = scene(screen_plane_camera(200));
    s.materials.push(lambert([0.7, 0.5, 0.3]));
    s.lights
        .push(directional_light(Vec3::new(-0.3, -0.4, -1.0)));
    add(
        &mut s,
        quad(
            Vec3::new(-8.0, -7.0, 0.0),
            Vec3::new(9.0, -8.0, 0.0),
            Vec3::new(7.0, 9.0, 0.0),
            Vec3::new(-9.0, 6.0, 0.0),
        ),
        0,
    );
    let (exact, fast) = exact_and_fast(&s);
    assert!(exact.pixels.iter().filter(|p| **p != BACKGROUND).count() > 20_000);
    let d = max_difference(&exact, &fast);
    assert!(d < 1e-5, "{d}");
}

#[test]
fn a_quadratic_intensity_is_reproduced_too() {
    // Screen-space interpolation of a normal that varies linearly while staying nearly
    // unit gives an intensity close to a quadratic: fast Phong stays within a small
    // fraction of an 8-bit step where a first-order walk would not.
    let mut s = scene(screen_plane_camera(128));
    s.settings.interpolation = lustre_core::scene::Interpolation::Screen;
    s.materials.push(lambert([1.0; 3]));
    s.lights.push(directional_light(Vec3::new(0.0, 0.0, -1.0)));
    let p = vec![
        Vec3::new(-9.0, -9.0, 0.0),
        Vec3::new(9.0, -9.0, 0.0),
        Vec3::new(0.0, 9.0, 0.0),
    ];
    let n = vec![
        Vec3::new(-0.1, -0.1, 1.0).normalize(),
        Vec3::new(0.1, -0.1, 1.0).normalize(),
        Vec3::new(0.0, 0.12, 1.0).normalize(),
    ];
    let mut m = mesh(p, vec![[0, 1, 2]], Vec3::Z);
    m.normals = n;
    add(&mut s, m, 0);
    let (exact, fast) = exact_and_fast(&s);
    let d = max_difference(&exact, &fast);
    assert!(d < 0.5 / 255.0, "{d}");
    assert!(d > 0.0, "the test must not be trivially exact");
}

/// The documented bound on the default scene's teapot (docs/raster.md), in 8-bit units
/// over the channels of every pixel: the mean error, and the error that 99.9 % of the
/// values stay within. (The largest errors sit on a few pixels where the intensity has a
/// kink the series cannot follow: the terminator, a silhouette.)
const TEAPOT_MEAN_ERROR: f64 = 0.15;
const TEAPOT_ERROR_999: u32 = 10;

#[test]
fn fast_phong_stays_within_the_documented_bound_on_the_teapot() {
    let scene = lustre_scene::default_scene().scene;
    let (e, t) = (scene.settings.exposure, scene.settings.tonemap);
    let (exact, fast) = exact_and_fast(&scene);
    let (a, b) = (exact.to_srgb8(e, t), fast.to_srgb8(e, t));
    let errors: Vec<u32> = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (*x as i32 - *y as i32).unsigned_abs())
        .collect();
    let mean = errors.iter().map(|&d| d as f64).sum::<f64>() / errors.len() as f64;
    let mut sorted = errors.clone();
    sorted.sort_unstable();
    let p999 = sorted[sorted.len() * 999 / 1000];
    println!(
        "mean {mean}, 99.9 % {p999}, max {}",
        sorted[sorted.len() - 1]
    );
    assert!(mean <= TEAPOT_MEAN_ERROR, "mean {mean}");
    assert!(p999 <= TEAPOT_ERROR_999, "99.9 % {p999}");
    assert!(
        errors.iter().any(|&d| d > 0),
        "fast Phong must differ somewhere"
    );
}
