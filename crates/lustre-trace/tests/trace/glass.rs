//! Transmission through the path tracer on analytic slabs: a glass slab in front of a
//! uniform emitter transmits (1 - R)^2 / (1 - R^2) of its radiance at normal incidence (every
//! internal reflection summed), an index-matched absorbing slab exactly its Beer-Lambert
//! colour, and a dispersive slab in spectral mode (hero wavelength kept alone) the same as a
//! constant-index one.

use glam::Vec3;
use lustre_core::sampling::Rng;
use lustre_trace::accel::Accel;
use lustre_trace::integrator::Tracer;
use lustre_trace::sampler::PathSampler;
use lustre_trace::Integrator;
use std::path::Path;

/// A 4 x 4 x `thickness` slab of `material` (TOML lines) at z = 0, a 40 x 40 emitter of
/// radiance 1 behind it at z = -3 facing the camera, the camera at z = 5.
fn slab(material: &str, thickness: f32, spectral: bool) -> lustre_core::scene::Scene {
    let mode = if spectral {
        "color_mode = \"spectral\"\n"
    } else {
        ""
    };
    let text = format!(
        "background = [0, 0, 0]\n\
         [camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\nfov = 10\nwidth = 8\nheight = 8\n\
         [render]\nrenderer = \"path\"\nconvention = \"radiometric\"\n{mode}\
         [[material]]\nname = \"slab\"\n{material}\n\
         [[light]]\nname = \"wall\"\ntype = \"quad\"\ncorner = [-20, -20, -3]\n\
         edge_u = [40, 0, 0]\nedge_v = [0, 40, 0]\ncolor = [1, 1, 1]\nradiance = 1.0\n\
         [[object]]\nname = \"slab\"\nshape = \"box\"\nsize = [4, 4, {thickness}]\nmaterial = \"slab\"\n"
    );
    lustre_scene::load_str(&text, "slab.toml", Path::new("."))
        .unwrap_or_else(|e| panic!("{e}"))
        .scene
}

/// The mean radiance of `n` camera rays straight through the slab's centre.
fn mean_through(scene: &lustre_core::scene::Scene, n: u32) -> [f64; 3] {
    let accel = Accel::new(scene);
    let tracer = Tracer::new(scene, &accel);
    let mut sum = [0f64; 3];
    for i in 0..n {
        let mut rng = PathSampler::Independent(Rng::new(17, i as u64));
        let u_lambda = rng.uniform();
        let l = tracer.radiance(
            Vec3::new(0.0, 0.0, 5.0),
            Vec3::new(0.0, 0.0, -1.0),
            &mut rng,
            Integrator::Path,
            64,
            u_lambda,
        );
        for c in 0..3 {
            sum[c] += l[c] as f64;
        }
    }
    sum.map(|s| s / n as f64)
}

#[test]
fn a_glass_slab_transmits_one_minus_r_squared_over_one_minus_r_squared() {
    let scene = slab("model = \"dielectric\"\nior = 1.5", 0.5, false);
    let n = 40_000;
    let got = mean_through(&scene, n);
    let r = 0.04f64; // ((1.5 - 1) / (1.5 + 1))^2
    let expected = (1.0 - r) * (1.0 - r) / (1.0 - r * r);
    // Each path transmits or not (and Russian roulette reweights), sigma about 0.3 / sqrt(n).
    let tol = 5.0 * 0.3 / (n as f64).sqrt();
    for c in got {
        assert!((c - expected).abs() < tol, "{got:?} vs {expected}");
    }
}

#[test]
fn an_index_matched_absorbing_slab_transmits_its_beer_lambert_colour() {
    let glass = "model = \"dielectric\"\nior = 1.0\nabsorption_color = [0.8, 0.5, 0.2]\nabsorption_distance = 0.5";
    // At the absorption distance the colour itself; twice as thick, its square.
    for (thickness, want) in [(0.5, [0.8, 0.5, 0.2]), (1.0, [0.64, 0.25, 0.04])] {
        let got = mean_through(&slab(glass, thickness, false), 16);
        for (g, e) in got.iter().zip(want) {
            assert!((g - e).abs() < 1e-4, "{got:?}");
        }
    }
}

#[test]
fn an_absorbing_glass_slab_sums_its_attenuated_internal_reflections() {
    // One pass transmits tau; the slab T = (1 - R)^2 tau / (1 - R^2 tau^2).
    let scene = slab(
        "model = \"dielectric\"\nior = 1.5\nabsorption_color = [0.5, 0.5, 0.5]\nabsorption_distance = 0.5",
        0.5,
        false,
    );
    let n = 40_000;
    let got = mean_through(&scene, n);
    let (r, tau) = (0.04f64, 0.5f64);
    let expected = (1.0 - r) * (1.0 - r) * tau / (1.0 - r * r * tau * tau);
    let tol = 5.0 * 0.3 / (n as f64).sqrt();
    assert!((got[0] - expected).abs() < tol, "{got:?} vs {expected}");
}

#[test]
fn a_dispersive_slab_in_spectral_mode_matches_a_constant_index_one() {
    // At normal incidence the direction does not depend on the index, so BK7 (dispersive:
    // the hero wavelength alone after the first interface) and its n at 589.3 nm (all four
    // wavelengths kept) differ only by BK7's R(lambda), 0.0418 to 0.0443, < 0.3 % in T.
    let n = 40_000;
    let bk7 = mean_through(
        &slab("model = \"dielectric\"\nior_table = \"BK7\"", 0.5, true),
        n,
    );
    let flat = mean_through(&slab("model = \"dielectric\"\nior = 1.5168", 0.5, true), n);
    for c in 0..3 {
        // The hero-only paths carry colour noise: a few per cent per sample.
        assert!(
            (bk7[c] - flat[c]).abs() < 0.02 * flat[c] + 0.01,
            "{bk7:?} vs {flat:?}"
        );
        assert!(flat[c] > 0.5, "{flat:?}");
    }
}
