//! The samplers and pixel filters: every combination keeps the same bytes for any thread
//! count and crop, stays unbiased on an analytic case, and Sobol' points beat independent
//! ones there at equal sample counts.

use crate::common::*;
use lustre_core::film::Film;
use lustre_core::light::AreaShape;
use lustre_core::math::{Mat4, Vec3};
use lustre_core::scene::{PixelFilter, SamplerKind, Scene};
use lustre_trace::{merge, render, render_window, Integrator};
use std::sync::Arc;

const COMBINATIONS: [(SamplerKind, PixelFilter); 4] = [
    (SamplerKind::Sobol, PixelFilter::Importance),
    (SamplerKind::Sobol, PixelFilter::Splat),
    (SamplerKind::Independent, PixelFilter::Importance),
    (SamplerKind::Independent, PixelFilter::Splat),
];

fn bits(f: &Film) -> Vec<[u32; 3]> {
    f.pixels.iter().map(|p| p.map(f32::to_bits)).collect()
}

/// A lit room with a ball: area and point light, indirect light.
fn room(sampler: SamplerKind, filter: PixelFilter) -> Scene {
    let ball = Arc::new(uv_sphere(0.4, 16, 8));
    let mut s = scene(
        room_camera(),
        vec![
            object(Arc::new(room_walls()), Mat4::IDENTITY, 0),
            object(ball, Mat4::from_translation(Vec3::new(0.3, 0.4, 0.0)), 1),
        ],
        vec![lambert(0.7), lambert(0.3)],
    );
    light_the_room(&mut s);
    s.settings.sampler = sampler;
    s.settings.pixel_filter = filter;
    s
}

#[test]
fn every_sampler_and_filter_gives_the_same_bytes_for_any_threads_and_crops() {
    let windows = [
        [0, 0, 13, 7],
        [13, 0, 40, 7],
        [0, 7, 29, 30],
        [29, 7, 40, 30],
    ];
    let mut images = Vec::new();
    for (sampler, filter) in COMBINATIONS {
        let s = room(sampler, filter);
        let (w, h) = (s.camera.width, s.camera.height);
        let o = opts(Integrator::Path, 4, 4);
        let one = with_threads(1, || render(&s, &o));
        let two = with_threads(2, || render(&s, &o));
        assert_eq!(bits(&one), bits(&two), "{sampler:?} {filter:?}: threads");
        let parts: Vec<(Film, [u32; 4])> = windows
            .iter()
            .map(|&win| {
                let mut o = opts(Integrator::Path, 4, 4);
                o.crop = Some(win);
                with_threads(2, || render_window(&s, &o))
            })
            .collect();
        let merged = merge(&parts, w, h).unwrap();
        assert_eq!(bits(&merged), bits(&one), "{sampler:?} {filter:?}: crops");
        assert!(one.pixels.iter().all(|p| p.iter().all(|v| v.is_finite())));
        assert!(one.pixels.iter().filter(|p| p[1] > 0.0).count() > 600);
        images.push(bits(&one));
    }
    // The settings reach the renderer: all four images differ.
    for i in 0..images.len() {
        for j in i + 1..images.len() {
            assert_ne!(
                images[i], images[j],
                "{:?} and {:?}",
                COMBINATIONS[i], COMBINATIONS[j]
            );
        }
    }
}

/// The point-to-rectangle form factor at the origin (normal +z) of an axis-aligned rectangle
/// [x0, x1] x [y0, y1] at height h, facing down, by the polygon formula (Lambert 1760):
/// F = 1/(2 pi) sum_i theta_i (n . g_i).
fn rectangle_form_factor(x0: f64, x1: f64, y0: f64, y1: f64, h: f64) -> f64 {
    let poly = [[x0, y0, h], [x1, y0, h], [x1, y1, h], [x0, y1, h]];
    let mut sum = 0.0;
    for i in 0..4 {
        let (a, b) = (poly[i], poly[(i + 1) % 4]);
        let la = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        let lb = (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]).sqrt();
        let cos = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (la * lb);
        // n . (a x b) / |a x b|, with n = +z.
        let cz = a[0] * b[1] - a[1] * b[0];
        let cx = a[1] * b[2] - a[2] * b[1];
        let cy = a[2] * b[0] - a[0] * b[2];
        let lc = (cx * cx + cy * cy + cz * cz).sqrt();
        sum += cos.clamp(-1.0, 1.0).acos() * cz / lc;
    }
    (sum / (2.0 * std::f64::consts::PI)).abs()
}

/// A unit-albedo Lambert plane z = 0 under a rectangular light of radiance 2, seen at the
/// origin by a 1x1 camera with a tiny field of view: the pixel's exact value is 2 F.
fn receiver(sampler: SamplerKind, filter: PixelFilter) -> (Scene, f64) {
    let plane = Arc::new(square(20.0, 0.0));
    let cam = camera(Vec3::new(4.0, -3.0, 0.6), Vec3::ZERO, 0.01, 1, 1);
    let mut s = scene(
        cam,
        vec![object(plane, Mat4::IDENTITY, 0)],
        vec![lambert(1.0)],
    );
    let (x0, x1, y0, y1, h) = add_form_factor_quad(&mut s);
    s.settings.sampler = sampler;
    s.settings.pixel_filter = filter;
    let exact = 2.0 * rectangle_form_factor(x0 as f64, x1 as f64, y0 as f64, y1 as f64, h as f64);
    (s, exact)
}

/// The mean and the mean squared error of the pixel over `seeds` renders at `spp`.
fn error_over_seeds(sampler: SamplerKind, filter: PixelFilter, spp: u32, seeds: u64) -> (f64, f64) {
    let (mut sum, mut sq) = (0.0, 0.0);
    let mut exact = 0.0;
    for seed in 0..seeds {
        let (s, e) = receiver(sampler, filter);
        exact = e;
        let mut o = opts(Integrator::Direct, spp, 1);
        o.seed = seed;
        let v = render(&s, &o).pixels[0][1] as f64;
        sum += v;
        sq += (v - e) * (v - e);
    }
    (
        sum / seeds as f64 / exact,
        sq / seeds as f64 / (exact * exact),
    )
}

/// At 16 samples the Sobol' pixel's error over seeds is several times below the
/// independent one's (the light samples of one pixel stratify the rectangle), and both
/// estimators are unbiased. Relative MSE of independent sampling here is about 1.5e-2 / 16;
/// stratifying a smooth 2D integrand over 16 cells cuts it far more than the 3x asked.
#[test]
fn sobol_points_lower_the_error_of_an_area_light_at_equal_samples() {
    let seeds = 200;
    for filter in [PixelFilter::Importance, PixelFilter::Splat] {
        let (mean_i, mse_i) = error_over_seeds(SamplerKind::Independent, filter, 16, seeds);
        let (mean_s, mse_s) = error_over_seeds(SamplerKind::Sobol, filter, 16, seeds);
        assert!(
            (mean_i - 1.0).abs() < 4.0 * (mse_i / seeds as f64).sqrt() + 1e-3,
            "{filter:?}: independent mean {mean_i}"
        );
        assert!(
            (mean_s - 1.0).abs() < 4.0 * (mse_s / seeds as f64).sqrt() + 1e-3,
            "{filter:?}: Sobol mean {mean_s}"
        );
        assert!(
            mse_s * 3.0 < mse_i,
            "{filter:?}: relative MSE Sobol {mse_s:e}, independent {mse_i:e}"
        );
    }
}

/// Inside a sphere that emits 1 everywhere and reflects nothing, every sample sees 1: the
/// splatted image, a weighted mean, is 1 in every pixel, borders included.
#[test]
fn a_splatted_constant_image_is_that_constant_everywhere() {
    let sphere = Arc::new(icosphere(5.0, 2));
    let cam = camera(Vec3::ZERO, Vec3::new(0.0, 0.0, -1.0), 60.0, 9, 7);
    let mut s = scene(
        cam,
        vec![object(sphere, Mat4::IDENTITY, 0)],
        vec![lambert(0.0)],
    );
    s.area_lights
        .push(area(AreaShape::Mesh { object: 0 }, 1.0, true));
    for sampler in [SamplerKind::Sobol, SamplerKind::Independent] {
        s.settings.sampler = sampler;
        s.settings.pixel_filter = PixelFilter::Splat;
        let film = render(&s, &opts(Integrator::Direct, 5, 1));
        for p in &film.pixels {
            assert!((p[1] - 1.0).abs() < 1e-5, "{sampler:?}: {}", p[1]);
        }
    }
}
