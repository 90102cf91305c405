//! The conformance suite of the models that transmit, over the whole sphere of directions:
//! chi-square of every sampler (with its own lobe-choice number) against its pdf, the
//! generalized reciprocity of refraction, the white furnace, and sample/eval/pdf agreement.

use crate::conformance::chi_square;
use crate::microfacet::{Beckmann, Ggx, Ndf};
use crate::refractive_index::Interface;
use crate::rough_dielectric::RoughDielectric;
use lustre_core::brdf::{Brdf, EvalContext, LobeFlags};
use lustre_core::bsdf::TransportMode;
use lustre_core::math::{spherical_direction, Vec2, Vec3};
use lustre_core::sampling::Rng;
use std::sync::Arc;

/// Directions above (outside) and below (inside) the surface.
pub fn sphere_directions() -> Vec<Vec3> {
    let mut out = Vec::new();
    for &deg in &[0.0f32, 20.0, 45.0, 70.0, 85.0] {
        let w = spherical_direction(deg.to_radians(), 0.7);
        out.push(w);
        out.push(Vec3::new(w.x, w.y, -w.z));
    }
    out
}

/// Chi-square of `sample_bsdf` (three independent numbers) against `pdf` over the sphere,
/// by the reflection suite's harness.
pub fn chi_square_sphere(m: &dyn Brdf, wo: Vec3, ctx: &EvalContext) {
    let mut rng = Rng::new(41, (wo.z * 1000.0 + 2000.0) as u64);
    chi_square::test_draws(m, wo, ctx, || {
        let uc = rng.uniform();
        m.sample_bsdf(wo, uc, rng.uniform2(), ctx)
            .map(|s| (s.wi, s.is_delta))
    });
}

/// Non-negative, finite, and `sample_bsdf` agrees with `eval` and `pdf` where it lands.
pub fn check_sphere(m: &dyn Brdf, ctx: &EvalContext) {
    assert!(m.lobes().contains(LobeFlags::TRANSMISSION));
    let dirs = sphere_directions();
    let mut rng = Rng::new(3, 4);
    for &wo in &dirs {
        for &wi in &dirs {
            let f = m.eval(wo, wi, ctx);
            let p = m.pdf(wo, wi, ctx);
            assert!(f.is_finite() && f.min_value() >= 0.0 && p.is_finite() && p >= 0.0);
        }
        for _ in 0..64 {
            let Some(s) = m.sample_bsdf(wo, rng.uniform(), rng.uniform2(), ctx) else {
                continue;
            };
            assert!(
                s.f.is_finite() && s.pdf > 0.0 && s.pdf.is_finite(),
                "{m:?} {s:?}"
            );
            assert!((s.wi.length() - 1.0).abs() < 1e-4);
            if s.is_transmission(wo) {
                assert!(s.eta != 1.0 || !m.lobes().contains(LobeFlags::GLOSSY));
            } else {
                assert_eq!(s.eta, 1.0);
            }
            if !s.is_delta {
                let f = m.eval(wo, s.wi, ctx);
                let p = m.pdf(wo, s.wi, ctx);
                assert!((f[0] - s.f[0]).abs() <= 1e-4 * f[0].max(1.0), "{m:?}");
                assert!((p - s.pdf).abs() <= 1e-4 * p.max(1.0), "{m:?}");
            }
        }
    }
}

fn rough(dist: &str, alpha: f64, eta: f64) -> RoughDielectric {
    let ndf: Arc<dyn Ndf> = match dist {
        "beckmann" => Arc::new(Beckmann::new(alpha, alpha)),
        _ => Arc::new(Ggx::new(alpha, alpha)),
    };
    RoughDielectric::new(Interface::constant(eta), ndf)
}

#[test]
fn rough_dielectric_samplers_match_their_pdf_over_the_sphere() {
    let ctx = EvalContext::RGB;
    for dist in ["ggx", "beckmann"] {
        for alpha in [0.08, 0.3, 0.7] {
            let m = rough(dist, alpha, 1.5);
            check_sphere(&m, &ctx);
            for &wo in &[
                spherical_direction(0.2, 0.3),
                spherical_direction(1.0, 0.3),
                spherical_direction(1.35, 2.0),
                Vec3::new(0.3, 0.1, -0.95).normalize(),
                Vec3::new(0.8, 0.2, -0.5).normalize(), // beyond the critical angle
            ] {
                chi_square_sphere(&m, wo, &ctx);
            }
        }
    }
}

#[test]
fn rough_dielectric_two_number_sampler_matches_its_pdf() {
    // `Brdf::sample` (two numbers, the lobe from u.x's trailing bits), through the
    // reflection suite's own harness, which bins the whole sphere too.
    let m = rough("ggx", 0.3, 1.5);
    for wo in [
        spherical_direction(0.6, 0.3),
        Vec3::new(0.3, 0.1, -0.95).normalize(),
    ] {
        crate::conformance::chi_square::test(&m, wo, &EvalContext::RGB);
    }
}

/// Veach 1997, Eq. 5.7: f(wo, wi) / n(wo)^2 = f(wi, wo) / n(wi)^2 for the radiance BTDF,
/// with n the index of each direction's side; plain reciprocity for reflection.
#[test]
fn rough_dielectric_obeys_generalized_reciprocity() {
    let ctx = EvalContext::RGB;
    let eta = 1.5f64;
    let n_of = |w: Vec3| if w.z > 0.0 { 1.0 } else { eta };
    let mut rng = Rng::new(8, 8);
    let mut checked = 0;
    for dist in ["ggx", "beckmann"] {
        let m = rough(dist, 0.4, eta);
        for _ in 0..4000 {
            let a = lustre_core::sampling::uniform_sphere(rng.uniform2());
            let b = lustre_core::sampling::uniform_sphere(rng.uniform2());
            let fab = m.eval_mode(a, b, eta, TransportMode::Radiance);
            let fba = m.eval_mode(b, a, eta, TransportMode::Radiance);
            let lhs = fab / (n_of(a) * n_of(a));
            let rhs = fba / (n_of(b) * n_of(b));
            // Near the critical angle F is steep, so f32 directions give an absolute error.
            assert!(
                (lhs - rhs).abs() <= 1e-4 * lhs.abs().max(rhs.abs()) + 1e-5,
                "{a} {b}: {lhs} vs {rhs}"
            );
            // Importance is the adjoint of radiance.
            let imp = m.eval_mode(b, a, eta, TransportMode::Importance);
            assert!((imp - fab).abs() <= 1e-4 * fab + 1e-5, "{imp} vs {fab}");
            checked += (fab > 0.0 && a.z * b.z < 0.0) as usize;
        }
    }
    assert!(checked > 500, "{checked} transmitted pairs");
    let _ = ctx;
}

/// The white furnace: power scattered into the whole sphere (importance weights) is at most
/// 1 and the loss, the energy of multiple scattering between facets that the single-
/// scattering model drops, grows with roughness. The measured values are printed and
/// recorded in docs/glass.md.
#[test]
fn rough_dielectric_white_furnace_loss_is_bounded_and_grows_with_roughness() {
    let eta = 1.5;
    for dist in ["ggx", "beckmann"] {
        let mut previous_loss = -1.0;
        for alpha in [0.01, 0.1, 0.3, 0.6, 1.0] {
            let m = rough(dist, alpha, eta);
            let mut worst = 0.0f64;
            for (deg, below) in [
                (0.0f32, false),
                (45.0, false),
                (80.0, false),
                (20.0, true),
                (60.0, true),
            ] {
                let t = deg.to_radians();
                let wo = Vec3::new(t.sin(), 0.0, if below { -t.cos() } else { t.cos() });
                let n = 256;
                let mut sum = 0.0f64;
                for i in 0..n {
                    for j in 0..n {
                        for k in 0..4 {
                            let u =
                                Vec2::new((i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32);
                            let uc = (k as f32 + 0.5) / 4.0;
                            if let Some((wi, _)) = m.sample_at(wo, uc, u, eta) {
                                let p = m.pdf_at(wo, wi, eta);
                                if p > 0.0 {
                                    sum += m.eval_mode(wo, wi, eta, TransportMode::Importance)
                                        * wi.z.abs() as f64
                                        / p;
                                }
                            }
                        }
                    }
                }
                let albedo = sum / (n * n * 4) as f64;
                assert!(
                    albedo <= 1.0 + 2e-3,
                    "{dist} {alpha} {deg} below {below}: {albedo}"
                );
                eprintln!("furnace {dist} alpha {alpha} theta {deg} inside {below}: {albedo:.4}");
                worst = worst.max(1.0 - albedo);
            }
            assert!(
                worst >= previous_loss - 2e-3,
                "{dist}: loss falls at alpha {alpha}"
            );
            if alpha <= 0.01 {
                assert!(worst < 0.01, "{dist}: {worst} lost at alpha 0.01");
            }
            previous_loss = worst;
        }
    }
}

/// As alpha tends to 0 the rough model's reflected fraction tends to Fresnel's.
#[test]
fn a_nearly_smooth_rough_dielectric_reflects_fresnels_fraction() {
    let eta = 1.5;
    let m = rough("ggx", 0.002, eta);
    for deg in [10.0f32, 50.0, 80.0] {
        let t = deg.to_radians();
        let wo = Vec3::new(t.sin(), 0.0, t.cos());
        let mut rng = Rng::new(1, 2);
        let (mut refl, n) = (0usize, 40_000);
        for _ in 0..n {
            if let Some((wi, _)) = m.sample_at(wo, rng.uniform(), rng.uniform2(), eta) {
                refl += (wi.z > 0.0) as usize;
            }
        }
        let f = crate::fresnel::dielectric(t.cos() as f64, eta);
        let got = refl as f64 / n as f64;
        assert!(
            (got - f).abs() < 5.0 * (f * (1.0 - f) / n as f64).sqrt() + 2e-3,
            "{deg}: {got} vs {f}"
        );
    }
}
