//! Motion blur against the exact time-averaged coverage of a moving square.
//!
//! A Lambertian square of side 2 lies in the plane z = 0 and faces a camera on the z axis
//! whose picture is 12 x 4 world units at that plane on 48 x 16 pixels: 4 pixels per unit,
//! the square's rows on whole pixels. During the shutter its centre moves in x from -3 to 1
//! at constant speed, 16 pixels. A directional light along -z gives the square one radiance
//! L0 everywhere, so a pixel's time-averaged value is L0 times the fraction of the shutter
//! time and pixel area the square covers, an integral of the pixel's overlap with the
//! moving interval that the test evaluates on a fine time grid.

use lustre_scene::animation::load_str;
use lustre_testkit::text::camera;
use lustre_trace::motion::render_motion;
use lustre_trace::{render, Integrator, TraceOptions};
use std::path::Path;

/// The moving square's scene, its shutter sampled at `time_samples` instants.
fn scene(time_samples: u32) -> String {
    let camera = camera([0.0, 0.0, 10.0], [0.0; 3], 22.619864948040426, 48, 16);
    format!(
        r#"
{camera}

[render]
renderer = "direct"

[[material]]
name = "matte"
model = "lambert"
color = [0.5, 0.5, 0.5]

[[light]]
name = "sun"
type = "directional"
direction = [0, 0, -1]

[[object]]
name = "square"
shape = "quad"
size = [2, 2]
material = "matte"

[animation]
frames = 2
shutter = [0, 1]
time_samples = {time_samples}

[[animation.object]]
name = "square"
translate = [ {{ frame = 0, value = [-3, 0, 0] }}, {{ frame = 1, value = [1, 0, 0] }} ]
"#
    )
}

/// The tracer's pixel filter: a tent of radius one pixel about the pixel's centre.
fn tent_weights(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            let u = -1.0 + 2.0 * (i as f64 + 0.5) / n as f64;
            (u, (1.0 - u.abs()) * 2.0 / n as f64)
        })
        .collect()
}

/// The exact expected value of pixel (px, py) in units of L0: the tent-filtered fraction of
/// the shutter time during which the square covers each point, integrated on fine grids
/// (the integrand is piecewise linear, so the grids' error is far below the test's bounds).
fn coverage(px: u32, py: u32) -> f64 {
    let tent = tent_weights(400);
    let fy: f64 = tent
        .iter()
        .filter(|(u, _)| (4.0..12.0).contains(&(py as f64 + 0.5 + u)))
        .map(|(_, w)| w)
        .sum();
    let steps = 400;
    let mut fx = 0.0;
    for (u, w) in &tent {
        let x = -6.0 + (px as f64 + 0.5 + u) / 4.0;
        let inside = (0..steps)
            .filter(|i| {
                let c = -3.0 + 4.0 * (*i as f64 + 0.5) / steps as f64;
                (x - c).abs() < 1.0
            })
            .count();
        fx += w * inside as f64 / steps as f64;
    }
    fx * fy
}

/// The blurred image, and L0 (a still frame's value inside the square).
fn blurred(time_samples: u32, spp: u32) -> (lustre_core::film::Film, f64) {
    let text = scene(time_samples);
    let a = load_str(&text, "moving_square.toml", Path::new(".")).unwrap();
    let anim = a.animation.unwrap();
    let base = a.loaded.scene;
    let opts = TraceOptions {
        integrator: Integrator::Direct,
        spp,
        seed: 7,
        max_depth: 1,
        crop: None,
        progress: None,
    };
    let slices: Vec<_> = anim
        .shutter_times(0)
        .into_iter()
        .map(|t| anim.scene_at(&base, t).unwrap())
        .collect();
    assert_eq!(slices.len(), time_samples as usize);
    let film = render_motion(&slices, &opts);
    // Still at the shutter's opening: the square spans x in [-4, -2], columns 8..16.
    let still = render(&anim.scene_at(&base, 0.0).unwrap(), &opts);
    let l0 = still.pixels[(8 * 48 + 12) as usize][1] as f64;
    assert!(l0 > 0.01);
    (film, l0)
}

/// Largest and mean error against the exact coverage, in units of L0.
fn errors(film: &lustre_core::film::Film, l0: f64) -> (f64, f64, f64) {
    let (mut max, mut sum, mut row_total) = (0.0f64, 0.0, 0.0);
    for y in 0..16u32 {
        for x in 0..48u32 {
            let want = coverage(x, y);
            let got = film.pixels[(y * 48 + x) as usize][1] as f64 / l0;
            max = max.max((got - want).abs());
            sum += (got - want).abs();
            if y == 8 {
                row_total += got;
            }
        }
    }
    (max, sum / (48.0 * 16.0), row_total)
}

#[test]
fn moving_square_converges_to_its_time_averaged_coverage() {
    let (film, l0) = blurred(64, 512);
    let (max, mean, row_total) = errors(&film, l0);
    assert!(max < 0.06 && mean < 0.005, "max {max}, mean {mean}");
    // Energy: a row holds the square's 8 pixels of width whatever the motion.
    assert!((row_total - 8.0).abs() < 0.08, "row total {row_total}");
    // Two instants: two copies of the square side by side instead of the ramp.
    let (film2, l0) = blurred(2, 512);
    let (max2, mean2, _) = errors(&film2, l0);
    assert!(
        max2 > 0.12 && mean2 > 5.0 * mean,
        "2 instants: max {max2}, mean {mean2}"
    );
    // One instant is no blur at all: the square sits at the shutter's opening.
    let (film1, l0) = blurred(1, 64);
    let (max1, _, _) = errors(&film1, l0);
    assert!(max1 > 0.5, "one instant: max {max1}");
}

#[test]
fn motion_blur_is_deterministic() {
    let (a, _) = blurred(16, 32);
    let (b, _) = blurred(16, 32);
    assert_eq!(a.pixels, b.pixels);
}
