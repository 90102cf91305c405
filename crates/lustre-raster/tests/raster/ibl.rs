//! Image-based lighting in the raster renderer (`lustre_core::ibl`): the white furnace,
//! the split-sum tables against brute-force integrals of the models, and the error of the
//! whole approximation against a Monte Carlo integral of the same model under the studio.

// `!(x > 0.0)` rejects NaN as well as non-positive values, as in the crates.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use crate::common;

use lustre_core::brdf::{Brdf, EvalContext, ParamSet, ParamValue};
use lustre_core::environment::Environment;
use lustre_core::ibl::split_sum::{bin_cos, Response, COS_BINS};
use lustre_core::ibl::EnvShading;
use lustre_core::material::Material;
use lustre_core::math::{Frame, Mat4, Vec2, Vec3};
use lustre_core::mesh::Object;
use lustre_core::scene::ShadingMode;
use lustre_core::shading::Convention;
use lustre_core::spectrum::{ColorMode, Rgb};
use std::f32::consts::PI;
use std::sync::Arc;

fn model(key: &str, params: &[(&str, ParamValue)]) -> Arc<dyn Brdf> {
    let mut set = ParamSet::new();
    for (n, v) in params {
        set.set(n, v.clone());
    }
    lustre_models::find(key)
        .expect("model")
        .instantiate(&set)
        .expect("builds")
        .brdf
}

fn copper(alpha: f64) -> Arc<dyn Brdf> {
    model(
        "conductor",
        &[
            ("material", ParamValue::Text("Cu".into())),
            ("alpha", ParamValue::Float(alpha)),
        ],
    )
}

#[test]
fn white_furnace_a_white_lambertian_sphere_renders_one() {
    // Inside a constant environment of radiance 1, radiometric convention: every pixel of
    // a white Lambertian sphere is 1. The SH coefficients of a constant are exact and the
    // Lambertian's albedo table is 1, so the bound is float rounding (1e-4) in RGB mode,
    // and the raster's spectral quadrature of D65 back to RGB white (0.5 %) in spectral mode.
    for (mode, tol) in [(ColorMode::Rgb, 1e-4), (ColorMode::Spectral, 5e-3)] {
        for shading in [ShadingMode::Phong, ShadingMode::Gouraud, ShadingMode::Flat] {
            let cam = common::camera(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, 40.0, 48, 48);
            let mut scene = common::with_shading(common::scene(cam), shading);
            scene.convention = Convention::Radiometric;
            scene.settings.color_mode = mode;
            scene.materials.push(common::lambert([1.0; 3]));
            scene.environment = Some(Environment::constant(Rgb([1.0; 3])));
            scene.objects.push(Object {
                name: "sphere".into(),
                mesh: Arc::new(lustre_scene::shapes::uv_sphere(1.0, 48, 24)),
                transform: Mat4::IDENTITY,
                material: 0,
            });
            let film = lustre_raster::render(&scene, &Default::default());
            let mut covered = 0;
            for y in 0..48 {
                for x in 0..48 {
                    if common::is_background(&film, x, y) {
                        continue;
                    }
                    covered += 1;
                    let v = film.get(x, y);
                    for c in v {
                        assert!(
                            (c - 1.0).abs() <= tol,
                            "{mode:?} {shading:?} ({x}, {y}): {v:?}"
                        );
                    }
                }
            }
            assert!(covered > 500, "{covered}");
        }
    }
}

/// Brute-force directional albedo: f cos over the hemisphere on a uniform stratified grid of
/// `n` x `n` cells (no importance sampling, so independent of the model's sampler).
fn brute_force_albedo(brdf: &dyn Brdf, cos_o: f32, n: u32) -> [f64; 3] {
    let wo = Vec3::new((1.0 - cos_o * cos_o).sqrt(), 0.0, cos_o);
    let mut sum = [0.0f64; 3];
    for j in 0..n {
        for i in 0..n {
            let u = Vec2::new((i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32);
            let wi = lustre_core::sampling::uniform_hemisphere(u);
            let f = brdf.eval(wo, wi, &EvalContext::RGB);
            for c in 0..3 {
                sum[c] += (f[c] * wi.z) as f64;
            }
        }
    }
    sum.map(|s| s * 2.0 * PI as f64 / (n * n) as f64)
}

#[test]
fn the_split_sum_table_matches_brute_force_integrals_of_the_model() {
    // The tabulated directional albedo of rough copper (GGX, Smith, measured n + ik) at
    // three roughnesses and three view angles, against 4 million uniform samples: within 2 %.
    for alpha in [0.15, 0.3, 0.6] {
        let brdf = copper(alpha);
        let r = Response::of_brdf(brdf.as_ref(), &[EvalContext::RGB]);
        assert_eq!(r.glossy.len(), 1, "a conductor is one glossy part");
        for j in [1, 7, COS_BINS - 1] {
            let want = brute_force_albedo(brdf.as_ref(), bin_cos(j), 2048);
            let got = r.glossy[0].albedo[j];
            for c in 0..3 {
                let rel = (got[c] as f64 - want[c]).abs() / want[c];
                assert!(
                    rel <= 0.02,
                    "alpha {alpha}, cos {}: channel {c} table {} brute force {} ({rel:.4})",
                    bin_cos(j),
                    got[c],
                    want[c]
                );
            }
            assert!(
                r.diffuse[j].is_black(),
                "no diffuse part: {:?}",
                r.diffuse[j]
            );
        }
    }
}

#[test]
fn a_ggx_models_equivalent_roughness_is_about_its_own_alpha() {
    // Near normal incidence the conductor's lobe f cos = F D G / (4 cos_o) is the GGX
    // reflection lobe the rule matches against, up to Fresnel and shadowing; shadowing
    // trims the wide lobes' grazing directions, so a rough model reads a little less rough.
    // Measured: 0.10, 0.27, 0.44 for alpha 0.1, 0.3, 0.6; asked: within 30 %.
    let fitted: Vec<(f32, f32)> = [0.1f32, 0.3, 0.6]
        .into_iter()
        .map(|alpha| {
            let r = Response::of_brdf(copper(alpha as f64).as_ref(), &[EvalContext::RGB]);
            (alpha, r.glossy[0].alpha[COS_BINS - 1])
        })
        .collect();
    eprintln!("(alpha, equivalent alpha): {fitted:?}");
    for (alpha, f) in fitted {
        assert!(
            (f - alpha).abs() <= 0.3 * alpha,
            "alpha {alpha}: fitted {f}"
        );
    }
}

#[test]
fn a_plastic_splits_into_a_diffuse_and_a_glossy_part() {
    let brdf = model("plastic", &[]);
    let r = Response::of_brdf(brdf.as_ref(), &[EvalContext::RGB]);
    assert_eq!(r.glossy.len(), 1);
    let j = COS_BINS / 2;
    let want = brute_force_albedo(brdf.as_ref(), bin_cos(j), 2048);
    let got = r.diffuse[j] + r.glossy[0].albedo[j];
    for c in 0..3 {
        assert!(
            (got[c] as f64 - want[c]).abs() <= 0.02 * want[c],
            "{got:?} vs {want:?}"
        );
    }
    assert!(r.diffuse[j][0] > 0.3 * got[0], "{:?}", r.diffuse[j]);
}

/// Reference: L_o = integral L_env f cos by Monte Carlo of the same model (its own
/// importance sampler, `n` x `n` stratified samples), the environment read exactly
/// (nearest texel, the sun included).
fn reference(env: &Environment, brdf: &dyn Brdf, frame: &Frame, wo: Vec3, n: u32) -> [f32; 3] {
    let wo_l = frame.to_local(wo);
    let mut sum = [0.0f64; 3];
    for j in 0..n {
        for i in 0..n {
            let u = Vec2::new((i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32);
            let Some(s) = brdf.sample(wo_l, u, &EvalContext::RGB) else {
                continue;
            };
            if !(s.pdf > 0.0) {
                continue;
            }
            let l = env.radiance_rgb(frame.to_world(s.wi));
            let w = s.f * (s.wi.z / s.pdf);
            for c in 0..3 {
                sum[c] += (w[c] * l[c]) as f64;
            }
        }
    }
    sum.map(|s| (s / (n * n) as f64) as f32)
}

/// Mean and median relative error (luminance) of the IBL against the reference over the
/// visible half of a sphere seen along +Z (a 24 x 24 grid of points).
fn sphere_errors(env: &Environment, brdf: Arc<dyn Brdf>) -> (f32, f32) {
    let mats = vec![Material::single("m", "m", brdf)];
    let shading = EnvShading::new(env, &mats, &[EvalContext::RGB], 1.0);
    let wo = Vec3::Z;
    let mut errors = Vec::new();
    let g = 24;
    for y in 0..g {
        for x in 0..g {
            let px = (x as f32 + 0.5) / g as f32 * 2.0 - 1.0;
            let py = 1.0 - (y as f32 + 0.5) / g as f32 * 2.0;
            let r2 = px * px + py * py;
            if r2 >= 0.95 {
                continue;
            }
            let n = Vec3::new(px, py, (1.0 - r2).sqrt());
            let frame = Frame::from_normal(n);
            let got = shading.shade(0, &mats[0], &frame, wo);
            let want = reference(env, &mats[0], &frame, wo, 96);
            let lum = |c: [f32; 3]| Rgb(c).luminance();
            let w = lum(want);
            errors.push((lum([got[0], got[1], got[2]]) - w).abs() / w.max(1e-6));
        }
    }
    errors.sort_by(f32::total_cmp);
    let mean = errors.iter().sum::<f32>() / errors.len() as f32;
    (mean, errors[errors.len() / 2])
}

#[test]
fn ibl_against_monte_carlo_of_the_same_model_under_the_studio() {
    // The numbers of docs/raster.md, "Image-based lighting": a diffuse sphere and a rough
    // copper sphere (alpha 0.3) under the studio. The bounds are the measured errors
    // rounded up, so that a regression fails.
    let env = lustre_core::environment::named("studio").expect("studio");
    let diffuse = model("lambert", &[("color", ParamValue::Color([0.8, 0.8, 0.8]))]);
    let (mean_d, median_d) = sphere_errors(&env, diffuse);
    let (mean_c, median_c) = sphere_errors(&env, copper(0.3));
    eprintln!("diffuse: mean {mean_d:.4} median {median_d:.4}; copper 0.3: mean {mean_c:.4} median {median_c:.4}");
    // Measured: diffuse 3.9 % mean, 3.0 % median; copper 14.5 % mean, 12.1 % median.
    assert!(
        mean_d <= 0.045 && median_d <= 0.035,
        "diffuse {mean_d} {median_d}"
    );
    assert!(
        mean_c <= 0.16 && median_c <= 0.13,
        "copper {mean_c} {median_c}"
    );
}
