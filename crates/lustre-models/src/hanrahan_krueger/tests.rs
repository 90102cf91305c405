//! The model's own tests: reciprocity, closed-form single scattering against the known
//! semi-infinite albedo and against an analog random walk, the adding-doubling table
//! against an unrestricted walk and against Chandrasekhar's H-function, its bounded cost at
//! the largest coefficients, and the shared conformance suite.

use super::*;
use crate::bssrdf::hg_scatter;
use lustre_core::brdf::ParamValue;
use lustre_core::math::spherical_direction;
use lustre_core::sampling::{mix64, Rng};

/// An analog random walk through the stack, the independent reference of these tests.
impl HanrahanKrueger {
    /// One random walk through the stack for channel c, entering from outside with cosine
    /// `mu_i`. Returns (scattering events, weight, outside exit cosine) for a photon that
    /// leaves through the top, `None` when it is absorbed, lost through the bottom, or would
    /// scatter more than `max_events` times. The entry weight includes T12.
    fn walk(&self, c: usize, mu_i: f64, rng: &mut Rng, max_events: u32) -> Option<(u32, f64, f64)> {
        let mut weight = self.t12(mu_i);
        let mu_t = refract_cos(mu_i, self.eta)?;
        let sin_t = (1.0 - mu_t * mu_t).max(0.0).sqrt();
        // Propagation direction (downwards).
        let mut d = Vec3::new(sin_t as f32, 0.0, -mu_t as f32);
        let mut z = 0.0f64;
        let mut k = 0usize;
        let mut events = 0u32;
        let nl = self.layers.len();
        let top = |k: usize| -> f64 { -self.layers[..k].iter().map(|l| l.thickness).sum::<f64>() };
        loop {
            let l = &self.layers[k];
            let st = l.sigma_t(c);
            let dz = d.z as f64;
            let (zt, zb) = (top(k), top(k) - l.thickness);
            let dist_b = if dz < 0.0 {
                (z - zb) / -dz
            } else if dz > 0.0 {
                (zt - z) / dz
            } else {
                f64::INFINITY
            };
            let s = if st > 0.0 {
                -(1.0 - rng.uniform_f64()).ln() / st
            } else {
                f64::INFINITY
            };
            if s < dist_b {
                z += s * dz;
                if events >= max_events {
                    return None;
                }
                events += 1;
                weight *= l.sigma_s[c] / st;
                d = hg_scatter(d, l.g, rng.uniform_f64(), rng.uniform_f64());
                if weight < 0.05 {
                    if rng.uniform_f64() < 0.5 {
                        return None;
                    }
                    weight *= 2.0;
                }
                if events > 1_000_000 {
                    return None;
                }
            } else if !dist_b.is_finite() {
                return None;
            } else if dz > 0.0 {
                z = zt;
                if k == 0 {
                    // At the top boundary from inside: Fresnel reflect or leave.
                    let f = fresnel_dielectric(dz, 1.0 / self.eta);
                    if rng.uniform_f64() < f {
                        d.z = -d.z;
                    } else {
                        let mu_o = (1.0 - self.eta * self.eta * (1.0 - dz * dz))
                            .max(0.0)
                            .sqrt();
                        return Some((events, weight, mu_o));
                    }
                } else {
                    k -= 1;
                }
            } else {
                z = zb;
                if k + 1 == nl {
                    return None;
                }
                k += 1;
            }
        }
    }

    /// Monte Carlo directional albedo of channel c at outside cosine `mu_i` from the photons
    /// that leave after `min_events..=max_events` scattering events (test and report use).
    fn walk_albedo(
        &self,
        c: usize,
        mu_i: f64,
        photons: usize,
        seed: u64,
        min_events: u32,
        max_events: u32,
    ) -> f64 {
        let mut rng = Rng::new(seed, mix64(c as u64 ^ mu_i.to_bits()));
        let mut sum = 0.0;
        for _ in 0..photons {
            if let Some((e, w, _)) = self.walk(c, mu_i, &mut rng, max_events) {
                if e >= min_events {
                    sum += w;
                }
            }
        }
        sum / photons as f64
    }
}

fn dirs() -> Vec<Vec3> {
    let mut v = Vec::new();
    for t in [0.0f32, 20.0, 45.0, 70.0, 85.0] {
        for p in [0.0f32, 70.0, 180.0, 290.0] {
            v.push(spherical_direction(t.to_radians(), p.to_radians()));
        }
    }
    v
}

fn skin() -> HanrahanKrueger {
    let (l, e) = HanrahanKrueger::skin_layers();
    HanrahanKrueger::new(l, e, 0.0)
}

/// A layer with the same coefficients in every channel.
fn grey_layer(sigma_s: f64, sigma_a: f64, thickness: f64, g: f64) -> Layer {
    Layer {
        sigma_s: [sigma_s; 3],
        sigma_a: [sigma_a; 3],
        thickness,
        g,
    }
}

fn slab(w: f64, depth: f64, g: f64, eta: f64) -> HanrahanKrueger {
    HanrahanKrueger::new(
        vec![Layer::from_albedo_depth([w; 3], [depth; 3], 1.0, g)],
        eta,
        0.0,
    )
}

#[test]
fn non_negative_finite_and_reciprocal() {
    let (l, e) = HanrahanKrueger::leaf_layers();
    for m in [
        skin(),
        HanrahanKrueger::new(l, e, 0.3),
        slab(0.9, 2.0, -0.3, 1.5),
    ] {
        for &a in &dirs() {
            for &b in &dirs() {
                let f = m.eval(a, b, &EvalContext::RGB);
                let r = m.eval(b, a, &EvalContext::RGB);
                assert!(f.is_finite() && f.min_value() >= 0.0);
                for c in 0..3 {
                    assert!(
                        (f[c] - r[c]).abs() <= 1e-5 * f[c].abs().max(1e-3),
                        "{a} {b} {f:?} {r:?}"
                    );
                }
                assert!(m.pdf(a, b, &EvalContext::RGB) >= 0.0);
            }
        }
    }
}

#[test]
fn zero_optical_depth_gives_no_scattering() {
    for m in [
        slab(0.9, 0.0, 0.5, 1.5),
        HanrahanKrueger::new(vec![grey_layer(0.0, 0.0, 5.0, 0.0)], 1.3, 0.0),
    ] {
        for &a in &dirs() {
            for &b in &dirs() {
                assert_eq!(m.eval(a, b, &EvalContext::RGB), Spectrum::ZERO);
            }
        }
    }
}

/// (W/2)[1 - mu ln((1 + mu)/mu)]: isotropic, index-matched, semi-infinite.
#[test]
fn semi_infinite_isotropic_single_scatter_albedo() {
    for w in [1.0, 0.6] {
        let m = HanrahanKrueger::new(vec![grey_layer(w, 1.0 - w, f64::INFINITY, 0.0)], 1.0, 0.0);
        for (mu, expect) in [(1.0f64, 0.15343), (0.5, 0.22535)] {
            let wo = Vec3::new((1.0 - mu * mu).sqrt() as f32, 0.0, mu as f32);
            let a = subsurface_albedo(&m, 0, wo, true);
            let closed = 0.5 * w * (1.0 - mu * ((1.0 + mu) / mu).ln());
            assert!((closed - expect * w).abs() < 1e-5);
            assert!((a - closed).abs() < 2e-4, "mu {mu}: {a} vs {closed}");
        }
    }
}

#[test]
fn albedo_at_most_one() {
    let ms = [
        skin(),
        slab(1.0, 50.0, 0.0, 1.0),
        slab(1.0, 3.0, 0.8, 1.5),
        slab(0.99, 1.0, -0.5, 1.3),
    ];
    for m in &ms {
        for mu in [1.0f32, 0.7, 0.3, 0.05] {
            let wo = Vec3::new((1.0 - mu * mu).sqrt(), 0.0, mu);
            let spec = fresnel_dielectric(mu as f64, m.eta);
            for c in 0..3 {
                let a = subsurface_albedo(m, c, wo, false) + spec;
                assert!(
                    a <= 1.0 + 0.02,
                    "model {:?} eta {}: albedo {a} (spec {spec}) at mu {mu} c {c}",
                    m.layers[0],
                    m.eta
                );
            }
        }
    }
}

#[test]
fn closed_form_single_scatter_agrees_with_one_event_walk() {
    for m in [slab(0.8, 1.0, 0.0, 1.0), slab(0.95, 2.0, 0.7, 1.4), skin()] {
        for mu in [0.9f64, 0.4] {
            let wo = Vec3::new((1.0 - mu * mu).sqrt() as f32, 0.0, mu as f32);
            for c in 0..3 {
                let closed = subsurface_albedo(&m, c, wo, true);
                let mc = m.walk_albedo(c, mu, 200_000, 11, 1, 1);
                let sigma = (closed / 200_000.0).sqrt();
                assert!(
                    (mc - closed).abs() < 5.0 * sigma + 2e-3 * closed,
                    "mu {mu} c {c}: mc {mc} closed {closed}"
                );
            }
        }
    }
}

/// The whole subsurface albedo (closed-form first order plus the adding-doubling table)
/// against an independent analog walk that counts every photon leaving through the top,
/// after any number of events and internal reflections: within 3% + 0.004.
#[test]
fn subsurface_albedo_agrees_with_unrestricted_walk() {
    let default_stack = HanrahanKrueger::new(
        vec![Layer {
            sigma_s: [100.0; 3],
            sigma_a: [0.5, 1.0, 2.0],
            thickness: 0.2,
            g: 0.8,
        }],
        1.4,
        0.0,
    );
    let slab = HanrahanKrueger::new(
        vec![Layer::from_albedo_depth(
            [0.95, 0.8, 0.99],
            [3.0, 3.0, 3.0],
            1.0,
            0.5,
        )],
        1.3,
        0.0,
    );
    for (m, photons) in [(slab, 100_000), (skin(), 20_000), (default_stack, 20_000)] {
        for mu in [0.95f64, 0.6, 0.3] {
            let wo = Vec3::new((1.0 - mu * mu).sqrt() as f32, 0.0, mu as f32);
            for c in 0..3 {
                let model = subsurface_albedo(&m, c, wo, false);
                let walk = m.walk_albedo(c, mu, photons, 99, 1, u32::MAX);
                assert!(
                    (model - walk).abs() < 0.03 * walk + 0.004,
                    "{:?} mu {mu} c {c}: model {model} walk {walk}",
                    m.layers[0]
                );
            }
        }
    }
}

/// Chandrasekhar's H-function of isotropic scattering with albedo W, by iterating
/// 1/H(mu) = sqrt(1 - W) + (W/2) int_0^1 mu' H(mu') / (mu + mu') dmu' (Chandrasekhar,
/// *Radiative Transfer*, 1950, Ch. V) on a 200-point midpoint grid.
fn chandrasekhar_h(w: f64, mu: f64) -> f64 {
    let n = 200;
    let grid: Vec<f64> = (0..n).map(|k| (k as f64 + 0.5) / n as f64).collect();
    let mut h = vec![1.0; n];
    let eval = |h: &[f64], x: f64| {
        let s: f64 = grid
            .iter()
            .zip(h)
            .map(|(&m, &hm)| m * hm / (x + m))
            .sum::<f64>()
            / n as f64;
        1.0 / ((1.0 - w).sqrt() + 0.5 * w * s)
    };
    for _ in 0..400 {
        h = grid.iter().map(|&x| eval(&h, x)).collect();
    }
    eval(&h, mu)
}

/// The documented range at its top: sigma_s_1 = 100, 1000 and 10000 mm^-1 (sigma_a = 0.5,
/// an index-matched, isotropic layer 1 m deep, so semi-infinite) against the exact plane
/// albedo 1 - H(mu) sqrt(1 - W) (Chandrasekhar 1950): within 1e-3 at mu = 1, 0.5 and 0.2
/// (the error measured is at most 1.4e-4),
/// with at most MAX_DOUBLINGS doublings per channel however large the coefficients.
#[test]
fn cost_is_bounded_and_albedo_matches_h_function_up_to_sigma_s_10000() {
    for sigma_s in [100.0, 1000.0, 10000.0] {
        let m = HanrahanKrueger::new(vec![grey_layer(sigma_s, 0.5, 1000.0, 0.0)], 1.0, 0.0);
        assert!(
            m.doublings() <= 3 * multiple::MAX_DOUBLINGS,
            "sigma_s {sigma_s}: {} doublings",
            m.doublings()
        );
        let w = sigma_s / (sigma_s + 0.5);
        for mu in [1.0f64, 0.5, 0.2] {
            let wo = Vec3::new((1.0 - mu * mu).sqrt() as f32, 0.0, mu as f32);
            let exact = 1.0 - chandrasekhar_h(w, mu) * (1.0 - w).sqrt();
            let model = subsurface_albedo(&m, 0, wo, false);
            eprintln!("sigma_s {sigma_s} mu {mu}: model {model:.5} exact {exact:.5}");
            assert!(
                (model - exact).abs() < 1e-3,
                "sigma_s {sigma_s} mu {mu}: model {model} exact {exact}"
            );
        }
    }
    // The scene parameters at their documented maxima, both layers: still bounded.
    let p = ParamSet::new()
        .with("layers", ParamValue::Float(2.0))
        .with("sigma_s_1", ParamValue::Color([1e4; 3]))
        .with("sigma_a_1", ParamValue::Color([1e4; 3]))
        .with("thickness_1", ParamValue::Float(1e3))
        .with("sigma_s_2", ParamValue::Color([1e4; 3]))
        .with("thickness_2", ParamValue::Float(1e3));
    let built = INFO.instantiate(&p).unwrap();
    let f = built
        .brdf
        .eval(Vec3::new(0.3, 0.0, 0.954), Vec3::Z, &EvalContext::RGB);
    assert!(f.is_finite() && f.min_value() >= 0.0);
    let m = HanrahanKrueger::new(
        vec![
            grey_layer(1e4, 1e4, 1e3, 0.8),
            grey_layer(1e4, 0.0, 1e3, 0.8),
        ],
        1.4,
        0.0,
    );
    assert!(m.doublings() <= 2 * 3 * multiple::MAX_DOUBLINGS);
}

/// A conservative, index-matched, deep slab reflects everything: within 2e-3 (the angular
/// error of the table and of the albedo cubature; measured at most 7e-4).
#[test]
fn a_conservative_semi_infinite_slab_reflects_everything() {
    for g in [0.0, 0.8] {
        let m = HanrahanKrueger::new(vec![grey_layer(1e4, 0.0, 1e3, g)], 1.0, 0.0);
        for mu in [1.0f32, 0.5, 0.1] {
            let wo = Vec3::new((1.0 - mu * mu).sqrt(), 0.0, mu);
            let a = subsurface_albedo(&m, 0, wo, false);
            eprintln!("conservative g {g} mu {mu}: albedo {a:.5}");
            assert!((a - 1.0).abs() < 2e-3, "g {g} mu {mu}: {a}");
        }
    }
}

/// The shared suite of every model (non-negativity, reciprocity, energy, sampling
/// consistency and chi-square), on the presets and a rough custom stack.
#[test]
fn conformance_suite() {
    use crate::conformance::{self, Expect};
    let t = |s: &str| ParamValue::Text(s.into());
    for p in [
        ParamSet::new().with("preset", t("skin")),
        ParamSet::new()
            .with("preset", t("leaf"))
            .with("roughness", ParamValue::Float(0.3)),
        ParamSet::new()
            .with("albedo_1", ParamValue::Color([0.99, 0.98, 0.95]))
            .with("depth_1", ParamValue::Color([3.0; 3]))
            .with("g_1", ParamValue::Float(0.3))
            .with("eta", ParamValue::Float(1.5))
            .with("roughness", ParamValue::Float(0.1)),
    ] {
        let b = INFO.instantiate(&p).unwrap();
        conformance::check(b.brdf.as_ref(), &Expect::reciprocal_conserving());
    }
}

#[test]
fn sample_agrees_with_eval_and_pdf() {
    let (l, e) = HanrahanKrueger::leaf_layers();
    for m in [skin(), HanrahanKrueger::new(l, e, 0.25)] {
        let ctx = EvalContext::RGB;
        let mut rng = Rng::new(5, 5);
        for &wo in &dirs() {
            for _ in 0..64 {
                let Some(s) = m.sample(wo, rng.uniform2(), &ctx) else {
                    continue;
                };
                assert!(s.pdf > 0.0 && s.f.is_finite());
                if s.is_delta {
                    continue;
                }
                let f = m.eval(wo, s.wi, &ctx);
                let p = m.pdf(wo, s.wi, &ctx);
                assert!((p - s.pdf).abs() <= 1e-3 * p, "{p} {}", s.pdf);
                for c in 0..3 {
                    assert!((f[c] - s.f[c]).abs() <= 1e-4 * f[c].max(1e-3));
                }
            }
            // pdf integrates to 1 - P(delta) (rough: <= 1, some GGX samples go below).
            let mut total = 0.0;
            let n = 200;
            for i in 0..n {
                for j in 0..n {
                    let mu = (i as f32 + 0.5) / n as f32;
                    let phi = 2.0 * std::f32::consts::PI * (j as f32 + 0.5) / n as f32;
                    let st = (1.0 - mu * mu).sqrt();
                    let wi = Vec3::new(st * phi.cos(), st * phi.sin(), mu);
                    total += m.pdf(wo, wi, &ctx) as f64;
                }
            }
            total *= 2.0 * PI / (n * n) as f64;
            let expect = if m.roughness > 0.0 {
                1.0
            } else {
                1.0 - m.spec_prob(wo)
            };
            assert!(
                total <= expect + 0.01 && total > 0.5 * expect,
                "{total} vs {expect}"
            );
        }
    }
}

#[test]
fn built_from_params_and_deterministic() {
    let skin = INFO
        .instantiate(&ParamSet::new().with("preset", ParamValue::Text("skin".into())))
        .unwrap();
    let again = INFO
        .instantiate(&ParamSet::new().with("preset", ParamValue::Text("skin".into())))
        .unwrap();
    let (a, b) = (
        Vec3::new(0.3, 0.1, 0.9).normalize(),
        Vec3::new(-0.5, 0.2, 0.7).normalize(),
    );
    assert_eq!(
        skin.brdf.eval(a, b, &EvalContext::RGB),
        again.brdf.eval(a, b, &EvalContext::RGB)
    );
    // Skin looks reddish: more red than blue comes back.
    let f = skin.brdf.eval(a, b, &EvalContext::RGB);
    assert!(f[0] > f[2]);
    let bad = INFO.instantiate(&ParamSet::new().with("albedo_1", ParamValue::Color([0.9; 3])));
    assert!(bad.is_err());
    let ok = INFO.instantiate(
        &ParamSet::new()
            .with("albedo_1", ParamValue::Color([0.9; 3]))
            .with("depth_1", ParamValue::Color([2.0; 3])),
    );
    assert!(ok.is_ok());
    let spectral = EvalContext::spectral(lustre_core::spectrum::Wavelengths([
        450.0, 500.0, 600.0, 700.0,
    ]));
    assert!(skin.brdf.eval(a, b, &spectral).is_finite());
}
