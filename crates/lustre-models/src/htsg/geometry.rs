//! The rough surface's geometry in HTSG: Smith's shadowing for a Gaussian surface, the
//! effective roughness sigma seen at grazing angles, and the geometrical factor G.

use crate::special::erfc;
use std::f64::consts::PI;

pub(super) const SQRT_PI: f64 = 1.772_453_850_905_516;

/// Smith's one-direction shadowing for a Gaussian surface, Eqs. (24) and (25) with the
/// erratum: S(theta) = [1 - erfc(a)/2] / [Lambda + 1], a = tau cot(theta) / (2 sigma0),
/// Lambda = [e^(-a^2) / (sqrt(pi) a) - erfc(a)] / 2. The published Eq. (25) lacks the
/// e^(-a^2); without it Lambda is not Smith's and S is too small by 10-15% at moderate
/// angles.
pub fn shadowing1(cos_theta: f64, sigma0: f64, tau: f64) -> f64 {
    if !(cos_theta > 0.0) {
        return 0.0;
    }
    if !(sigma0 > 0.0) {
        return 1.0; // a smooth plane shadows nothing
    }
    let cos = cos_theta.min(1.0);
    let sin = (1.0 - cos * cos).max(0.0).sqrt();
    if sin == 0.0 {
        return 1.0;
    }
    let a = tau * cos / (2.0 * sigma0 * sin); // tau cot(theta) / (2 sigma0)
    let erfc_a = erfc(a);
    let lambda = 0.5 * ((-a * a).exp() / (SQRT_PI * a) - erfc_a); // Eq. (25), erratum
    ((1.0 - 0.5 * erfc_a) / (lambda + 1.0)).clamp(0.0, 1.0) // Eq. (24)
}

/// K(theta) = tan(theta) erfc(tau / (2 sigma0 tan(theta))), Eqs. (82)-(83); 0 at normal
/// incidence (the erfc vanishes faster than any power there).
pub fn k_factor(cos_theta: f64, sigma0: f64, tau: f64) -> f64 {
    let cos = cos_theta.clamp(0.0, 1.0);
    let sin = (1.0 - cos * cos).max(0.0).sqrt();
    if !(sigma0 > 0.0) || sin < 1e-12 {
        return 0.0;
    }
    if cos == 0.0 {
        return f64::INFINITY;
    }
    let tan = sin / cos;
    tan * erfc(tau / (2.0 * sigma0 * tan))
}

/// z0 / sigma0 from Eq. (81), sqrt(pi/2) z0 = (sigma0/4)(K_i + K_r) e^(-z0^2/(2 sigma0^2)),
/// i.e. x e^(x^2/2) = c with x = z0/sigma0 and c = (K_i + K_r)/sqrt(8 pi). Newton's method
/// to convergence (|dx| <= 1e-15 x), returning (x, iterations). The function x e^(x^2/2) - c
/// is increasing and convex on x >= 0, so Newton converges from any start (monotonically
/// after at most one step); the start is c for c <= 1 and sqrt(2 ln c) above, where the
/// root is close to it, so 3-6 steps suffice. c = 0 (normal incidence, K -> 0) gives 0.
pub fn z0_ratio(k_sum: f64) -> (f64, u32) {
    let c = k_sum / (8.0 * PI).sqrt();
    if !(c > 0.0) {
        return (0.0, 0);
    }
    if !c.is_finite() {
        return (f64::INFINITY, 0);
    }
    let mut x = if c <= 1.0 { c } else { (2.0 * c.ln()).sqrt() };
    for it in 1..=100 {
        let e = (0.5 * x * x).exp();
        let dx = (x * e - c) / ((1.0 + x * x) * e);
        x -= dx;
        if !(x > 0.0) {
            x = 0.5 * (x + dx); // stay in x > 0 (cannot happen from these starts; a guard)
        }
        if dx.abs() <= 1e-15 * x {
            return (x, it);
        }
    }
    (x, 100)
}

/// The effective roughness sigma = sigma0 / sqrt(1 + (z0/sigma0)^2), Eq. (80), for the
/// incident and reflected polar cosines: the part of the surface that is both lit and seen
/// lies above z0 and is smoother than the whole.
pub fn effective_sigma(sigma0: f64, tau: f64, cos_i: f64, cos_r: f64) -> f64 {
    if !(sigma0 > 0.0) {
        return 0.0;
    }
    let k = k_factor(cos_i, sigma0, tau) + k_factor(cos_r, sigma0, tau);
    let (x, _) = z0_ratio(k);
    if !x.is_finite() {
        return 0.0;
    }
    sigma0 / (1.0 + x * x).sqrt() // Eq. (80)
}
/// The geometrical factor G of Eq. (76) in its closed unpolarised form. With unit vectors
/// v = k_r - k_i = wo + wi (directions away from the surface), Eq. (76) reads
/// G = (v.v / v_z)^2 [(s_r.k_i)^2 + (p_r.k_i)^2][(s_i.k_r)^2 + (p_i.k_r)^2] / |k_r x k_i|^4;
/// since (s_i, p_i, k_i) and (s_r, p_r, k_r) are orthonormal triads, each bracket is
/// 1 - (k_i.k_r)^2 = |k_r x k_i|^2 and G = |v|^4 / v_z^2 exactly (the test
/// `geometry_factor_closed_form_matches_eq76` checks this against the s/p form).
#[inline]
pub fn geometry_factor(wo: [f64; 3], wi: [f64; 3]) -> f64 {
    let v = [wo[0] + wi[0], wo[1] + wi[1], wo[2] + wi[2]];
    let vv = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    vv * vv / (v[2] * v[2]) // Eq. (76)
}

/// Eq. (76) evaluated with the polarisation vectors s = k x n / |k x n|, p = s x k, as the
/// paper writes it (test and documentation only; degenerate pairs give the closed form).
pub fn geometry_factor_eq76(wo: [f64; 3], wi: [f64; 3]) -> f64 {
    fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    }
    fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
        a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    }
    fn unit(a: [f64; 3]) -> Option<[f64; 3]> {
        let l = dot(a, a).sqrt();
        (l > 1e-12).then(|| [a[0] / l, a[1] / l, a[2] / l])
    }
    let n = [0.0, 0.0, 1.0];
    let ki = [-wi[0], -wi[1], -wi[2]]; // propagation direction of the incident wave
    let kr = wo;
    let (Some(si), Some(sr)) = (unit(cross(ki, n)), unit(cross(kr, n))) else {
        return geometry_factor(wo, wi);
    };
    let (pi, pr) = (cross(si, ki), cross(sr, kr));
    let c = cross(kr, ki);
    let c2 = dot(c, c);
    if c2 < 1e-12 {
        return geometry_factor(wo, wi);
    }
    let v = [kr[0] - ki[0], kr[1] - ki[1], kr[2] - ki[2]];
    let scale = (dot(v, v) / v[2]).powi(2);
    let b_r = dot(sr, ki).powi(2) + dot(pr, ki).powi(2);
    let b_i = dot(si, kr).powi(2) + dot(pi, kr).powi(2);
    scale * b_r * b_i / (c2 * c2) // Eq. (76)
}
