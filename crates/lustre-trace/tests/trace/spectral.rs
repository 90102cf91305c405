//! Spectral mode in the tracer: per-sample wavelengths that converge to the RGB answer where
//! the scene is spectrally flat, determinism, and the measured Cornell box.

use crate::common::*;
use lustre_core::film::Film;
use lustre_core::math::Vec3;
use lustre_core::scene::Scene;
use lustre_core::spectrum::ColorMode;
use lustre_trace::{render, Integrator};

/// A closed grey room (rho 0.7 walls, a rho 0.3 ball), a ceiling area light and a point
/// light, both white: spectrally flat everywhere, so spectral mode must give the RGB image.
fn room(mode: ColorMode) -> Scene {
    let mut s = lit_room(
        &[(Vec3::new(-0.6, 0.4, 0.0), 1)],
        vec![lambert(0.7), lambert(0.3)],
    );
    s.settings.color_mode = mode;
    s
}

fn channel_means(f: &Film) -> [f64; 3] {
    let mut m = [0f64; 3];
    for p in &f.pixels {
        for c in 0..3 {
            m[c] += p[c] as f64;
        }
    }
    m.map(|v| v / f.pixels.len() as f64)
}

/// The room lit by its point light only, with importance-sampled pixels, in RGB and in
/// spectral mode. With importance sampling a pixel's value is the mean of its own samples,
/// whose wavelengths stratify the range; a splatted pixel mixes four pixels' strata with
/// unequal weights, which cancel less (the tests measure the quadrature, not the filter).
fn point_lit_rooms() -> (Scene, Scene) {
    let mut rgb_scene = room(ColorMode::Rgb);
    rgb_scene.area_lights.clear();
    rgb_scene.settings.pixel_filter = lustre_core::scene::PixelFilter::Importance;
    let mut spec_scene = rgb_scene.clone();
    spec_scene.settings.color_mode = ColorMode::Spectral;
    (rgb_scene, spec_scene)
}

#[test]
fn a_flat_scene_by_point_light_matches_rgb_pixel_by_pixel() {
    // Direct light from a point light only: the camera rays are the same in both modes (the
    // wavelengths are drawn after the pixel position), and no other random number changes
    // what a pixel sees, so the only difference is the wavelength quadrature of D65 x a flat
    // reflectance through the observer: 4 x spp stratified, jittered wavelengths per pixel.
    // Where a pixel is smooth the strata cancel each other's errors (about 0.4% at 64 spp,
    // as a simulation of the estimator predicts); where its samples straddle an edge they
    // carry different radiance and converge only as 1/sqrt(spp). Measured at 64 spp: median
    // 0.4%, 90th percentile 2.2%, 99th 12%. Tolerances: median 1%, 90th percentile 5%,
    // image mean 0.2% per channel.
    let (rgb_scene, spec_scene) = point_lit_rooms();
    let o = opts(Integrator::Direct, 64, 1);
    let rgb = render(&rgb_scene, &o);
    let spec = render(&spec_scene, &o);
    let mut errs = Vec::new();
    for (a, b) in rgb.pixels.iter().zip(&spec.pixels) {
        if a[1] > 0.0 {
            for c in 0..3 {
                errs.push((a[c] - b[c]).abs() / a[c]);
            }
        } else {
            assert_eq!(*b, [0.0; 3], "unlit stays black");
        }
    }
    assert!(errs.len() > 300, "the point light lights the room");
    errs.sort_by(f32::total_cmp);
    let n = errs.len();
    let (median, p90) = (errs[n / 2], errs[n * 9 / 10]);
    assert!(
        median <= 0.01 && p90 <= 0.05,
        "median {median}, 90th percentile {p90}"
    );
    let (m_rgb, m_spec) = (channel_means(&rgb), channel_means(&spec));
    for c in 0..3 {
        assert!(
            (m_rgb[c] - m_spec[c]).abs() <= 0.002 * m_rgb[c],
            "{m_rgb:?} vs {m_spec:?}"
        );
    }
}

#[test]
fn spectral_error_falls_with_samples() {
    // The same scene: the spectral image converges to the RGB one as samples are added.
    let (rgb_scene, spec_scene) = point_lit_rooms();
    let err = |spp: u32| {
        let o = opts(Integrator::Direct, spp, 1);
        let (a, b) = (render(&rgb_scene, &o), render(&spec_scene, &o));
        let mut e = 0f64;
        for (p, q) in a.pixels.iter().zip(&b.pixels) {
            for c in 0..3 {
                e += ((p[c] - q[c]) as f64).powi(2);
            }
        }
        (e / a.pixels.len() as f64).sqrt()
    };
    let (e1, e4, e16) = (err(1), err(4), err(16));
    assert!(e1 > 0.0, "one sample of four wavelengths is not exact");
    assert!(e4 < 0.6 * e1 && e16 < 0.6 * e4, "{e1} {e4} {e16}");
}

#[test]
fn a_flat_path_traced_scene_matches_rgb_on_average() {
    // Path tracing with the area light: both images are noisy and their noise is independent
    // (spectral mode draws one more number per sample), so compare the image means of
    // 40 x 30 x 64 paths. Over six seeds the mean's relative standard deviation is 0.4% in
    // either mode (0.6% for the difference of two); tolerance 2%, over 3 standard deviations.
    // The grey room must also stay grey in spectral mode: channels within 2% of each other.
    let o = opts(Integrator::Path, 64, 6);
    let rgb = channel_means(&render(&room(ColorMode::Rgb), &o));
    let spec = channel_means(&render(&room(ColorMode::Spectral), &o));
    for c in 0..3 {
        assert!(
            (rgb[c] - spec[c]).abs() <= 0.02 * rgb[c],
            "channel {c}: rgb {rgb:?} vs spectral {spec:?}"
        );
        assert!(
            (spec[c] - spec[1]).abs() <= 0.02 * spec[1],
            "grey: {spec:?}"
        );
    }
}

#[test]
fn spectral_renders_are_the_same_bytes_for_one_and_two_threads() {
    same_bytes_for_one_and_two_threads(&room(ColorMode::Spectral));
}

#[test]
fn the_measured_cornell_box_renders_without_nan() {
    let mut s = lustre_scene::example("cornell_box_measured")
        .unwrap()
        .load()
        .unwrap()
        .scene;
    assert_eq!(s.settings.color_mode, ColorMode::Spectral);
    s.camera.width = 48;
    s.camera.height = 48;
    let film = render(&s, &opts(Integrator::Path, 8, 5));
    assert!(film
        .pixels
        .iter()
        .all(|p| p.iter().all(|v| v.is_finite() && *v >= 0.0)));
    // The walls keep their paint: the picture's left edge (the red wall) is redder than its
    // right edge (the green wall). Only the outer eighth on each side: further in, the back
    // wall enters the band at the top and bottom rows.
    let (mut left, mut right) = ([0f64; 3], [0f64; 3]);
    for y in 10..38 {
        for x in 0..48u32 {
            let p = film.get(x, y);
            let side = if x < 6 {
                &mut left
            } else if x >= 42 {
                &mut right
            } else {
                continue;
            };
            for c in 0..3 {
                side[c] += p[c] as f64;
            }
        }
    }
    assert!(left[0] > 2.0 * left[1], "red wall: {left:?}");
    assert!(right[1] > 1.5 * right[0], "green wall: {right:?}");
}
