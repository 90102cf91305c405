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
fn a_lobe_of_one_roughness_is_lit_from_one_level() {
    // The sphere grid's Phong (n 32) and rough copper keep about one equivalent roughness
    // over the view angles, so each is lit at one baked level, not between two per pixel.
    let phong = model(
        "phong",
        &[
            ("color", ParamValue::Color([0.8, 0.3, 0.2])),
            ("ka", ParamValue::Float(0.1)),
            ("kd", ParamValue::Float(0.6)),
            ("ks", ParamValue::Float(0.3)),
            ("n", ParamValue::Float(32.0)),
        ],
    );
    for (name, brdf) in [("phong 32", phong), ("copper 0.3", copper(0.3))] {
        let r = Response::of_brdf(brdf.as_ref(), &[EvalContext::RGB]);
        let part = &r.glossy[0];
        let fixed = lustre_core::ibl::fixed_roughness(part);
        eprintln!("{name}: alpha per bin {:?}, fixed {fixed:?}", part.alpha);
        let a = fixed.unwrap_or_else(|| panic!("{name} is read between two levels"));
        let (lo, hi) = part
            .alpha
            .iter()
            .fold((1f32, 0f32), |(l, h), a| (l.min(*a), h.max(*a)));
        assert!(lo <= a && a <= hi, "{name}: {a} outside [{lo}, {hi}]");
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
    // Measured: diffuse 1.5 % mean, 0.9 % median; copper 14.0 % mean, 11.3 % median.
    assert!(
        mean_d <= 0.02 && median_d <= 0.012,
        "diffuse {mean_d} {median_d}"
    );
    assert!(
        mean_c <= 0.15 && median_c <= 0.12,
        "copper {mean_c} {median_c}"
    );
}

/// Directional albedo of `brdf` at `cos_o` from its own importance sampler on an `n` x `n`
/// stratified grid (the reference for lobes too sharp for a uniform grid).
fn sampled_albedo(brdf: &dyn Brdf, cos_o: f32, n: u32) -> f64 {
    let wo = Vec3::new((1.0 - cos_o * cos_o).max(0.0).sqrt(), 0.0, cos_o);
    let mut sum = 0.0f64;
    for j in 0..n {
        for i in 0..n {
            let u = Vec2::new((i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32);
            if let Some(s) = brdf.sample(wo, u, &EvalContext::RGB) {
                if s.pdf > 0.0 && s.wi.z > 0.0 && s.f[1].is_finite() {
                    sum += (s.f[1] * s.wi.z / s.pdf) as f64;
                }
            }
        }
    }
    sum / (n * n) as f64
}

#[test]
fn white_furnace_a_fresnel_one_conductor_renders_its_albedo_at_every_roughness() {
    // Inside a constant environment of radiance 1 (radiometric) the prefiltered levels are
    // exactly 1, so each pixel of a Cook-Torrance sphere with F = 1 (GGX, Smith) shows the
    // split-sum table's albedo at its own n . v: the test measures the table's quadrature
    // and its interpolation between view angles against the model's directional albedo,
    // made here with 128 x 128 importance samples at 65 view angles (linear in between).
    // Pixels are compared where cos(theta_o) >= 0.1 at the analytic sphere's hit point (at
    // the rim the mesh's interpolated normals and partial pixels differ from the sphere).
    let size = 64;
    for alpha in [0.05, 0.2, 0.5, 1.0] {
        let brdf = model(
            "cook_torrance",
            &[
                ("kd", ParamValue::Float(0.0)),
                ("ks", ParamValue::Float(1.0)),
                ("alpha", ParamValue::Float(alpha)),
                ("distribution", ParamValue::Text("ggx".into())),
                ("shadowing", ParamValue::Text("smith".into())),
                ("fresnel", ParamValue::Text("none".into())),
            ],
        );
        let table: Vec<f64> = (0..=64)
            .map(|k| sampled_albedo(brdf.as_ref(), (k as f32 / 64.0).max(1e-3), 128))
            .collect();
        let reference = |c: f32| {
            let p = (c * 64.0).clamp(0.0, 64.0);
            let k = (p as usize).min(63);
            let t = (p - k as f32) as f64;
            table[k] * (1.0 - t) + table[k + 1] * t
        };
        let cam = common::camera(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, 32.0, size, size);
        let mut scene = common::scene(cam);
        scene.convention = Convention::Radiometric;
        scene
            .materials
            .push(Material::single("m", "m", brdf.clone()));
        scene.environment = Some(Environment::constant(Rgb([1.0; 3])));
        scene.objects.push(Object {
            name: "sphere".into(),
            mesh: Arc::new(lustre_scene::shapes::uv_sphere(1.0, 192, 96)),
            transform: Mat4::IDENTITY,
            material: 0,
        });
        let film = lustre_raster::render(&scene, &Default::default());
        let (mut worst, mut sum, mut count) = (0.0f64, 0.0f64, 0);
        for y in 0..size {
            for x in 0..size {
                let (o, d) = common::pixel_ray(&cam, x, y);
                // The unit sphere's nearer hit: |o + t d| = 1.
                let b = o.dot(d);
                let disc = b * b - (o.length_squared() - 1.0);
                if disc <= 0.0 || common::is_background(&film, x, y) {
                    continue;
                }
                let n = (o + d * (-b - disc.sqrt())).normalize();
                let cos_o = n.dot(-d);
                if cos_o < 0.1 {
                    continue;
                }
                let got = film.get(x, y);
                let want = reference(cos_o);
                let err = (got[1] as f64 - want).abs() / want;
                worst = worst.max(err);
                sum += err;
                count += 1;
                assert!(
                    (got[0] - got[1]).abs() < 1e-5 && (got[2] - got[1]).abs() < 1e-5,
                    "F = 1 reflects every channel alike: {got:?}"
                );
            }
        }
        assert!(count > 1500, "{count}");
        let mean = sum / count as f64;
        eprintln!("alpha {alpha}: relative error mean {mean:.4}, worst {worst:.4}");
        assert!(
            mean <= MEAN_BOUND && worst <= WORST_BOUND,
            "alpha {alpha}: mean {mean}, worst {worst}"
        );
    }
}

/// The split sum's error in a white furnace, relative to the model's directional albedo
/// (docs/raster.md, "What each approximation costs"): measured at most 1.1 % on average
/// (alpha 0.2) and 1.9 % at worst (alpha 1), rounded up so that a regression fails.
const MEAN_BOUND: f64 = 0.015;
const WORST_BOUND: f64 = 0.025;

#[test]
fn the_quick_fit_stays_near_the_full_one() {
    // The editor's first image fits the response with an 8 x 8 grid per view angle instead
    // of 16 x 16 (`Quadrature::Preview`): its albedo table, equivalent roughness and mean
    // direction stay within the measured distances of the full fit's, bin by bin, for
    // rough copper and a Phong plastic (a mixed lobe, split into diffuse and glossy).
    use lustre_core::ibl::split_sum::Quadrature;
    let plastic = model(
        "phong",
        &[
            ("color", ParamValue::Color([0.8, 0.3, 0.2])),
            ("kd", ParamValue::Float(0.6)),
            ("ks", ParamValue::Float(0.3)),
            ("n", ParamValue::Float(32.0)),
        ],
    );
    let (mut worst_albedo, mut worst_alpha, mut worst_dir) = (0.0f32, 0.0f32, 0.0f32);
    for brdf in [copper(0.1), copper(0.3), copper(0.6), plastic] {
        let m = Material::single("m", "m", brdf);
        let full = Response::of_material_with(&m, &[EvalContext::RGB], Quadrature::Full);
        let quick = Response::of_material_with(&m, &[EvalContext::RGB], Quadrature::Preview);
        assert_eq!(full.glossy.len(), quick.glossy.len());
        let total = |r: &Response, j: usize| {
            let mut t = r.diffuse[j];
            for p in &r.glossy {
                t += p.albedo[j];
            }
            t
        };
        for j in 0..COS_BINS {
            let (a, b) = (total(&full, j), total(&quick, j));
            for c in 0..3 {
                worst_albedo = worst_albedo.max((a[c] - b[c]).abs() / a[c].max(1e-3));
            }
            for (p, q) in full.glossy.iter().zip(&quick.glossy) {
                worst_alpha = worst_alpha.max((p.alpha[j] - q.alpha[j]).abs());
                let (d, e) = (p.direction[j], q.direction[j]);
                worst_dir = worst_dir.max((d.0 * e.0 + d.1 * e.1).clamp(-1.0, 1.0).acos());
            }
        }
    }
    eprintln!("quick fit: albedo {worst_albedo:.4} (relative), alpha {worst_alpha:.4}, direction {worst_dir:.4} rad");
    // Measured: 2.8 % (albedo), 0.024 (alpha), 0.048 rad (direction).
    assert!(
        worst_albedo <= 0.035 && worst_alpha <= 0.03 && worst_dir <= 0.06,
        "albedo {worst_albedo}, alpha {worst_alpha}, direction {worst_dir}"
    );
}
