//! The measured_metals example in RGB and spectral mode: each sphere's mean colour agrees
//! between the modes within 1 %. `cargo test -p lustre-raster --test raster measured_metals:: --
//! --nocapture` prints the table that docs/color.md shows.

use glam::Vec2;
use lustre_core::film::Film;
use lustre_core::scene::Scene;
use lustre_core::spectrum::ColorMode;
use lustre_raster::{render, RasterOptions};

/// Mean linear sRGB of the pixels whose centre ray meets the sphere of `object` (radius 1
/// in object space) well inside its outline: 0.95 of the radius, so the tessellated outline
/// and the background never enter.
fn sphere_mean(scene: &Scene, film: &Film, object: usize) -> ([f64; 3], usize) {
    let centre = scene.objects[object]
        .transform
        .transform_point3(glam::Vec3::ZERO);
    let r = 0.95f32;
    let (mut sum, mut n) = ([0f64; 3], 0);
    for y in 0..film.height {
        for x in 0..film.width {
            let (o, d) = scene
                .camera
                .ray_through(Vec2::new(x as f32 + 0.5, y as f32 + 0.5));
            let oc = o - centre;
            let b = oc.dot(d);
            if b * b - (oc.length_squared() - r * r) > 0.0 {
                let p = film.get(x, y);
                for c in 0..3 {
                    sum[c] += p[c] as f64;
                }
                n += 1;
            }
        }
    }
    (sum.map(|v| v / n.max(1) as f64), n)
}

#[test]
fn each_sphere_has_the_same_mean_colour_in_both_modes() {
    let base = lustre_scene::example("measured_metals")
        .unwrap()
        .load()
        .unwrap()
        .scene;
    let with_mode = |mode| {
        let mut s = base.clone();
        s.settings.color_mode = mode;
        render(&s, &RasterOptions::default())
    };
    let (rgb, spectral) = (with_mode(ColorMode::Rgb), with_mode(ColorMode::Spectral));
    // The two pictures, to look at.
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"));
    for (film, name) in [
        (&rgb, "measured_metals_rgb.png"),
        (&spectral, "measured_metals_spectral.png"),
    ] {
        film.write_png(
            &dir.join(name),
            base.settings.exposure,
            base.settings.tonemap,
        )
        .unwrap();
    }
    println!("| sphere | RGB mode mean | spectral mode mean | largest difference |");
    println!("|---|---|---|---|");
    let mut worst = 0f64;
    for (i, o) in base.objects.iter().enumerate() {
        let (a, n) = sphere_mean(&base, &rgb, i);
        let (b, _) = sphere_mean(&base, &spectral, i);
        assert!(n > 2000, "{}: {n} pixels", o.name);
        let diff = (0..3)
            .map(|c| (a[c] - b[c]).abs() / b[c])
            .fold(0f64, f64::max);
        worst = worst.max(diff);
        let t = |v: [f64; 3]| format!("({:.4}, {:.4}, {:.4})", v[0], v[1], v[2]);
        println!(
            "| {} | {} | {} | {:.2} % |",
            o.name,
            t(a),
            t(b),
            100.0 * diff
        );
        assert!(
            diff < 0.01,
            "{}: RGB {a:?} vs spectral {b:?} ({:.2} %)",
            o.name,
            100.0 * diff
        );
    }
    assert!(worst > 0.0, "the modes are different computations");
}
