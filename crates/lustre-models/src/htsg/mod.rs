//! # HTSG — He, Torrance, Sillion and Greenberg's comprehensive physical model (1991)
//!
//! **Intuition.** Light is a wave, and a surface is rough *compared with the wavelength*.
//! Where the height variations are small against lambda, the reflected waves stay in phase
//! and form a mirror image (the *specular* lobe); where they are large, the phases scatter
//! and the light spreads into a glossy lobe around the mirror direction (the *directional
//! diffuse* lobe); light that enters the material and comes back out, or bounces many times,
//! is spread evenly (the *uniform diffuse* term). Which regime a surface is in is measured by
//! one number, g = [2 pi sigma (cos theta_i + cos theta_r) / lambda]^2, the squared phase
//! spread of the reflected wave: the fraction e^(-g) of the light stays in the mirror lobe.
//! g shrinks with the cosines, so *every rough surface becomes a mirror at grazing angles*,
//! and it shrinks with lambda, so red light is more mirror-like than blue. A second effect
//! makes grazing light see a smoother surface still: only the peaks of the surface are both
//! lit and seen, and the effective roughness sigma < sigma0 of those peaks enters g.
//!
//! **Reference.** X. D. He, K. E. Torrance, F. X. Sillion, D. P. Greenberg, "A Comprehensive
//! Physical Model for Light Reflection", *Computer Graphics (SIGGRAPH '91)* 25(4), 175-186,
//! 1991. The surface is an isotropic Gaussian random height field (RMS height sigma0,
//! Gaussian autocorrelation of length tau) of a conductor or dielectric with complex index
//! n + ik; the scattered field is computed by Kirchhoff (physical-optics) theory, extended
//! from Beckmann and Spizzichino (*The Scattering of Electromagnetic Waves from Rough
//! Surfaces*, 1963).
//!
//! **Equations as implemented** (`// Eq. (n)` marks the implementing line). Numbers without
//! a letter are the paper's; we checked them against the annotations of an independent
//! implementation, `bsdfmodel/he.h` of the BSDF benchmark library
//! (github.com/bsdfbenchmark/bbm), which also follows the errata of R. Pacanowski and
//! N. Holzschuch ("Demystifying the He, Torrance, Sillion and Greenberg BRDF") and describes
//! Westin's reference code. The three summary equations carry this page's labels (H1)-(H3)
//! because we could not verify the paper's own numbers for them.
//! Directions: wi (towards the light) and wo (towards the viewer) point away from the
//! surface; the paper's propagation vectors are k_i = -wi, k_r = wo.
//!
//! * (H1) f_r = rho_sp + rho_dd + rho_ud, unpolarised, for each wavelength (lane).
//! * (H2) rho_sp = |F(theta_i)|^2 e^(-g) S delta(mirror): the specular lobe, with g of
//!   Eq. (79) at theta_r = theta_i and S = S(theta_i)^2.
//! * (H3) rho_dd = |F(theta_b)|^2 G S D / (pi cos theta_i cos theta_r), with the Fresnel
//!   reflectance at the local angle theta_b between wi and the bisector, cos theta_b = |wo + wi|/2.
//! * rho_ud = a(lambda), the uniform-diffuse BRDF value (a parameter, as in the paper).
//! * Eq. (24) S(theta) = [1 - erfc(a)/2] / [Lambda(a) + 1], a = tau cot(theta) / (2 sigma0),
//!   S = S(theta_i) S(theta_r) (Smith's shadowing for a Gaussian surface).
//! * Eq. (25) Lambda = [e^(-a^2) / (sqrt(pi) a) - erfc(a)] / 2 — **with the e^(-a^2) that
//!   the published Eq. (25) omits** (the erratum: without it Lambda is not Smith's function;
//!   S comes out 10-15% low at moderate angles; the errata of Pacanowski and Holzschuch and
//!   Westin's reference code both include it).
//! * Eq. (76) G = (v.v / v_z)^2 [(s_r.k_i)^2 + (p_r.k_i)^2][(s_i.k_r)^2 + (p_i.k_r)^2] /
//!   |k_r x k_i|^4 with v = k_r - k_i *in unit vectors*. For unpolarised light each bracket
//!   equals |k_r x k_i|^2 (s, p, k are orthonormal triads), so G = |v|^4 / v_z^2 exactly; the
//!   model uses the closed form, a test checks it against the s/p form.
//! * Eq. (78) D = (pi^2 tau^2 / (4 lambda^2)) sum_{m>=1} g^m e^(-g) / (m! m)
//!   exp(-v_xy^2 tau^2 / (4m)).
//! * Eq. (79) g = [2 pi sigma (cos theta_i + cos theta_r) / lambda]^2 (= sigma^2 v_z^2 with the
//!   wave vector).
//! * Eq. (80) sigma = sigma0 / sqrt(1 + z0^2 / sigma0^2).
//! * Eq. (81) sqrt(pi/2) z0 = (sigma0/4)(K_i + K_r) exp(-z0^2 / (2 sigma0^2)), solved for z0 by
//!   Newton's method to |dz0| <= 1e-15 z0 (3-6 steps; the function is convex, so it always
//!   converges); at normal incidence K -> 0 and z0 = 0, sigma = sigma0.
//! * Eqs. (82)-(83) K(theta) = tan(theta) erfc(tau / (2 sigma0 tan(theta))), for theta_i and
//!   theta_r.
//! * Eq. (84) v_xy = sqrt(v_x^2 + v_y^2), the tangential part of the wave vector v.
//! * (R) The rough-surface limit of Eq. (78) for g >> 1: the Poisson weights g^m e^(-g)/m!
//!   concentrate at m = g and the sum tends to exp(-v_xy^2 tau^2 / (4g)) / g, i.e.
//!   D -> (pi^2 tau^2 / (4 lambda^2 g)) exp(-tau^2 tan^2(theta_h) / (4 sigma^2)): Beckmann's
//!   slope distribution with m = 2 sigma / tau (Beckmann and Spizzichino, Sec. 5.3). With it,
//!   (H3) *is* Torrance-Sparrow with a Beckmann D, Smith-Gaussian S and the bisector Fresnel
//!   (test `rough_limit_is_torrance_sparrow_beckmann`), which fixes the normalisation of every
//!   factor above.
//!
//! **Unit or wave vector?** Published implementations differ here: bbm's "he" variant puts
//! the unit difference vector into the exponent of Eq. (78), Westin's reference code writes
//! exp(-pi^2 (tau/lambda)^2 v_xy^2 / m) with a unit v, which is the same as the wave-vector
//! form. Lustre takes **v = k (k_r - k_i), the wave vector, k = 2 pi / lambda, in Eqs. (78),
//! (79) and (84)** (Westin's reading), because:
//! (1) the exponent v_xy^2 tau^2 / (4m) must be dimensionless and tau is a length, so v must
//! be an inverse length; (2) g = sigma^2 v_z^2 is Eq. (79) only with the wave vector;
//! (3) only then does the rough limit (R) become Beckmann's slope distribution, independent
//! of lambda as geometric optics demands; with the unit vector the Al lobe would be about
//! k^2 ~ 130 times too wide in tan^2 (essentially flat) and would change with the choice of
//! length unit. G of Eq. (76) takes the *unit* vectors: it must be dimensionless for (H3)
//! to be a BRDF, and the Torrance-Sparrow identity of (R) holds only so.
//!
//! **Evaluating D.** The series is summed in log space, with
//! ln t_m = m ln g - g - ln Gamma(m+1) - ln m - v_xy^2 tau^2 / (4m), starting at its peak (terms rise to a peak near m = g, later
//! off-specular, and then fall; ten terms are far from enough at g = 41, the Al case at
//! normal incidence) and walking outward until a proven geometric bound on the rest is below
//! 1e-9 of the sum ([`series`]). For g >= 1000 the rough limit (R) replaces it, blended
//! linearly over g in [1000, 1250] so that D is continuous; the two differ by about
//! (x^2 - 4x + 2)/(2g) relative, x = v_xy^2 tau^2 / (4g) (below 0.1% near the lobe's peak at
//! the switch; the test states the bound).
//!
//! **Wavelengths.** In spectral mode every lane is evaluated at its own wavelength. In RGB
//! mode the R, G, B lanes are evaluated at the representative wavelengths of
//! `Wavelengths::RGB_REPRESENTATIVE`, **630, 532 and 465 nm** (ctx.lambdas), both in g and in
//! the measured n + ik: an RGB image is the model at three wavelengths, not an average over
//! the primaries' bands. `eta`/`k` triples (when no material is named) are the lanes
//! themselves in RGB mode and are interpolated linearly in wavelength between 465, 532 and
//! 630 nm in spectral mode (the reflectance upsampler would clamp k > 1).
//!
//! **The mirror lobe under point lights.** (H2) is a Dirac delta: `eval` returns only
//! rho_dd + rho_ud, and `sample` returns the mirror direction as an `is_delta` sample of
//! weight |F|^2 e^(-g) S (pbrt's convention: f = weight / cos theta_i, pdf = the probability
//! of picking it). A point or directional light reflected by an ideal mirror reaches the eye
//! only from one exact direction, a set of measure zero: **under point lights the specular
//! term is invisible — by physics, not by a shortcut** — and the raster renderer shows
//! rho_dd + rho_ud only. In the ray tracer the delta samples reflect the scene (and area
//! lights); in plots its strength is reported as the number e^(-g)
//! ([`Htsg::specular_fraction`]), with [`Htsg::g_value`] and [`Htsg::series_terms`] as the
//! other diagnostics. For the Al surface e^(-g) is 2e-18 at normal incidence and 0.89 at 85
//! degrees (lambda = 0.55 um; table in docs/htsg.md).
//!
//! **Deviations and choices.**
//! * Eq. (25) with the erratum's e^(-a^2) (above).
//! * The series is truncated adaptively with a stated bound and replaced by (R) above
//!   g = 1000 (blend to 1250); the paper leaves the evaluation open.
//! * The specular lobe is an ideal Dirac delta; the paper writes it over the source's solid
//!   angle (a Delta / (cos theta_i d omega_i) window), which is the same for a renderer.
//! * Unpolarised throughout: |F|^2 is the mean of |r_s|^2 and |r_p|^2 (`fresnel::conductor`),
//!   and Eq. (76)'s polarisation brackets reduce to the closed form above.
//! * S uses sigma0 (as the paper), sigma of Eq. (80) enters only g.
//! * HTSG does not promise energy conservation; the measured directional albedo is in
//!   docs/htsg.md (it stays below 1 for the Al case, at most 0.917). The uniform-diffuse
//!   a(lambda) is added to the surface reflection, not taken from it, so pi a + |F|^2 can
//!   exceed 1: `lobes()` adds `NOT_ENERGY_CONSERVING` whenever a > 0.
//! * a(lambda) in spectral mode is the RGB triple upsampled like any reflectance colour
//!   (`ctx.color`).
//! * Sampling (not in the paper): the mirror lobe with probability min(mean weight, 0.9),
//!   otherwise a Beckmann half-vector proposal with m = 2 sigma0 / tau (70%) or the cosine
//!   (30%); `pdf` is that mixture's exact density, so the chi-square test applies.
//!
//! **Parameters.** Declared once, as the `Param` handles before `PARAMS` in this file;
//! `lustre models htsg` and docs/models.md list them with their defaults, ranges and
//! the choices they depend on.
//!
//! The `eta`/`k` defaults are Rakic's aluminium at 630/532/465 nm. The loader warns when
//! 2 sigma0 / tau > 1 (slopes beyond the Kirchhoff approximation's comfort).
//!
//! ```toml
//! [[material]]
//! name = "rough_aluminium"      # the paper's Al experiment
//! model = "htsg"
//! sigma0 = 0.28                 # um
//! tau = 1.77                    # um
//! material = "Al"
//! uniform_diffuse = [0.0, 0.0, 0.0]
//! ```

use crate::fresnel;
use crate::special::erfc;
use lustre_core::brdf::{
    Brdf, BrdfSample, Built, EvalContext, LobeFlags, ModelInfo, ParamError, ParamInfo, ParamSet,
};
use lustre_core::color::ior::{self, ComplexIor};
use lustre_core::math::{Vec2, Vec3};
use lustre_core::sampling;
use lustre_core::schema::{Colour, Float, Param, Text};
use lustre_core::spectrum::{ColorMode, Rgb, Spectrum, Wavelengths, LANES};
use std::f64::consts::PI;

/// Truncation bound of the series of Eq. (78): the terms left out sum to less than this
/// fraction of the terms kept (a proven bound, see [`series`]).
pub const SERIES_EPS: f64 = 1e-9;

/// From this g on the rough-surface limit (R) replaces the series of Eq. (78) ...
pub const G_ROUGH: f64 = 1000.0;

/// ... and between [`G_ROUGH`] and this value the two are blended linearly in g, so that D is
/// continuous in g (the bare forms differ by about 1/(2g) ~ 0.05% at the switch, measured by
/// the test `rough_limit_is_continuous_with_the_series`).
pub const G_BLEND_END: f64 = 1250.0;

/// The largest probability given to the mirror lobe when sampling (the rest goes to the
/// directional- and uniform-diffuse lobes, which must keep some samples).
const P_SPECULAR_MAX: f64 = 0.9;

/// Of the non-mirror samples, the share drawn from the Beckmann proposal (the rest is
/// cosine-weighted).
const P_GLOSSY: f64 = 0.7;

const SQRT_PI: f64 = 1.772_453_850_905_516;

// ---------------------------------------------------------------------------------------
// Special functions (f64)
// ---------------------------------------------------------------------------------------

/// ln Gamma(x) for x > 0: Stirling's series to the x^-9 term for x >= 15 (truncation error
/// below 3e-16 there), shifted up by the recurrence Gamma(x + 1) = x Gamma(x) below.
pub fn ln_gamma(x: f64) -> f64 {
    let mut x = x;
    let mut shift = 0.0;
    while x < 15.0 {
        shift += x.ln();
        x += 1.0;
    }
    let r = 1.0 / x;
    let r2 = r * r;
    let series = r
        * (1.0 / 12.0
            - r2 * (1.0 / 360.0 - r2 * (1.0 / 1260.0 - r2 * (1.0 / 1680.0 - r2 / 1188.0))));
    (x - 0.5) * x.ln() - x + 0.5 * (2.0 * PI).ln() + series - shift
}

/// Size of the tables of ln m and ln m! (the series rarely needs m beyond ~1200).
const LN_TABLE: usize = 2048;

fn ln_tables() -> &'static (Vec<f64>, Vec<f64>) {
    static T: std::sync::OnceLock<(Vec<f64>, Vec<f64>)> = std::sync::OnceLock::new();
    T.get_or_init(|| {
        let ln: Vec<f64> = (0..LN_TABLE).map(|m| (m as f64).ln()).collect();
        let mut fact = vec![0.0; LN_TABLE];
        for m in 1..LN_TABLE {
            fact[m] = fact[m - 1] + ln[m];
        }
        (ln, fact)
    })
}

/// ln m for a positive integer m (tabulated below 2048).
#[inline]
fn ln_int(m: f64) -> f64 {
    if m < LN_TABLE as f64 {
        ln_tables().0[m as usize]
    } else {
        m.ln()
    }
}

/// ln m! for a non-negative integer m (tabulated below 2048, else [`ln_gamma`]).
#[inline]
fn ln_factorial(m: f64) -> f64 {
    if m < LN_TABLE as f64 {
        ln_tables().1[m as usize]
    } else {
        ln_gamma(m + 1.0)
    }
}

// ---------------------------------------------------------------------------------------
// The pieces of the model, as plain functions of angles and lengths (um)
// ---------------------------------------------------------------------------------------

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

/// g = [2 pi sigma (cos theta_i + cos theta_r) / lambda]^2, Eq. (79): the surface's
/// roughness seen by the wave, in phase units squared.
#[inline]
pub fn g_of(sigma: f64, cos_i: f64, cos_r: f64, lambda_um: f64) -> f64 {
    let p = 2.0 * PI * sigma * (cos_i + cos_r) / lambda_um;
    p * p
}

/// How D's sum was evaluated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Series {
    /// sum_{m>=1} g^m e^(-g) / (m! m) e^(-a/m), or its rough limit e^(-a/g)/g.
    pub value: f64,
    /// Terms of the series evaluated (0 when only the rough limit was used).
    pub terms: u32,
    /// Weight of the rough limit: 0 = series only, 1 = rough limit only, between: blend.
    pub rough_weight: f64,
}

/// The series of Eq. (78) without its prefactor, with a = v_xy^2 tau^2 / 4:
/// S(g, a) = sum_{m>=1} t_m, t_m = g^m e^(-g) / (m! m) e^(-a/m), to relative accuracy `eps`.
///
/// In log space, ln t_m = m ln g - g - ln Gamma(m+1) - ln m - a/m (ln m and ln m! from
/// tables below m = 2048, [`ln_gamma`] above). ln t_m is concave in m
/// (its second difference is ln[(m+1)^3 / (m (m+2)^2)] - 2a/(m(m+1)(m+2)) < 0), so the
/// terms rise to one peak (near m = g, later when a is large) and fall. The sum starts at
/// the peak (found by bisection on the sign of ln t_{m+1} - ln t_m), walks outward in both
/// directions, and stops on each side once the geometric bound on everything beyond,
/// t r / (1 - r) with r the current term ratio (the ratios only shrink away from the peak,
/// by concavity), is below eps times the sum so far. Cost: about 2 sqrt(2 g ln(1/eps)) + 2
/// terms, one exp each.
pub fn series(g: f64, a: f64, eps: f64) -> Series {
    let none = Series {
        value: 0.0,
        terms: 0,
        rough_weight: 0.0,
    };
    if !(g > 0.0) || !g.is_finite() || !(a >= 0.0) {
        return none;
    }
    let ln_g = g.ln();
    // ln t_{m+1} - ln t_m (m a positive integer).
    let step = |m: f64| -> f64 { ln_g - 2.0 * ln_int(m + 1.0) + ln_int(m) + a / (m * (m + 1.0)) };
    // The peak: the smallest m >= 1 with step(m) <= 0.
    let peak = if step(1.0) <= 0.0 {
        1.0
    } else {
        let mut lo = 1.0f64; // step(lo) > 0
        let mut hi = (2.0 * g).max(a.sqrt()).max(2.0).ceil();
        while step(hi) > 0.0 {
            lo = hi;
            hi *= 2.0;
        }
        while hi - lo > 1.0 {
            let mid = (0.5 * (lo + hi)).floor();
            if step(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        hi
    };
    let ln_peak = peak * ln_g - g - ln_factorial(peak) - ln_int(peak) - a / peak; // Eq. (78)
    if ln_peak < -745.0 {
        // Every term underflows (far from the lobe): the sum is below 1e-300.
        return Series { terms: 1, ..none };
    }
    // Terms are summed relative to the peak term (t = t_m / t_peak), then scaled back; each
    // step multiplies by the ratio r = e^(step), one exp per term.
    let mut sum = 1.0;
    let mut terms = 1u32;
    // Upward.
    let (mut m, mut t) = (peak, 1.0f64);
    loop {
        let d = step(m);
        let r = d.exp();
        if r < 1.0 && t * r / (1.0 - r) <= eps * sum {
            break;
        }
        if !d.is_finite() || terms > 1_000_000 {
            break; // a guard: cannot happen for finite g and a
        }
        t *= r;
        m += 1.0;
        sum += t;
        terms += 1;
    }
    // Downward.
    let (mut m, mut t) = (peak, 1.0f64);
    while m > 1.0 {
        let r = (-step(m - 1.0)).exp(); // t_{m-1} / t_m
        if r < 1.0 && t * r / (1.0 - r) <= eps * sum {
            break;
        }
        t *= r;
        m -= 1.0;
        sum += t;
        terms += 1;
    }
    Series {
        value: sum * ln_peak.exp(),
        terms,
        rough_weight: 0.0,
    }
}

/// The rough-surface limit of the series (g >> 1): the Poisson weights g^m e^(-g)/m!
/// concentrate at m = g, so S(g, a) -> e^(-a/g) / g. With g = sigma^2 v_z^2 and
/// a = v_xy^2 tau^2 / 4 this is exp(-tau^2 tan^2(theta_h) / (4 sigma^2)) / g: Beckmann's
/// slope distribution with m = 2 sigma / tau (Beckmann and Spizzichino 1963, Sec. 5.3).
#[inline]
pub fn rough_limit(g: f64, a: f64) -> f64 {
    (-a / g).exp() / g
}

/// S(g, a) as the model evaluates it: the series below [`G_ROUGH`], the rough limit above
/// [`G_BLEND_END`], a linear blend in between (continuous in g).
pub fn d_sum(g: f64, a: f64) -> Series {
    if !(g > 0.0) {
        return Series {
            value: 0.0,
            terms: 0,
            rough_weight: 0.0,
        };
    }
    if g < G_ROUGH {
        return series(g, a, SERIES_EPS);
    }
    let rough = rough_limit(g, a);
    if g >= G_BLEND_END {
        return Series {
            value: rough,
            terms: 0,
            rough_weight: 1.0,
        };
    }
    let s = series(g, a, SERIES_EPS);
    let w = (g - G_ROUGH) / (G_BLEND_END - G_ROUGH);
    Series {
        value: (1.0 - w) * s.value + w * rough,
        terms: s.terms,
        rough_weight: w,
    }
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

// ---------------------------------------------------------------------------------------
// The model
// ---------------------------------------------------------------------------------------

/// Where the complex index n + ik comes from.
#[derive(Clone)]
pub enum Index {
    /// A measured table, read at each lane's wavelength.
    Measured(&'static ComplexIor),
    /// RGB triples: in RGB mode the lanes themselves; in spectral mode interpolated linearly
    /// in wavelength between the representative wavelengths 465, 532, 630 nm (ends held).
    Rgb { eta: Rgb, k: Rgb },
}

impl std::fmt::Debug for Index {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Index::Measured(t) => write!(f, "Measured({})", t.name),
            Index::Rgb { eta, k } => write!(f, "Rgb {{ eta: {:?}, k: {:?} }}", eta.0, k.0),
        }
    }
}

impl Index {
    /// (n, k) of a lane at its wavelength (nm).
    pub fn at(&self, lane: usize, lambda_nm: f32, mode: ColorMode) -> (f64, f64) {
        match self {
            Index::Measured(t) => {
                let (n, k) = t.at(lambda_nm);
                (n as f64, k as f64)
            }
            Index::Rgb { eta, k } => match mode {
                ColorMode::Rgb => {
                    let l = lane.min(2);
                    (eta.0[l] as f64, k.0[l] as f64)
                }
                ColorMode::Spectral => (
                    rgb_lerp(eta, lambda_nm) as f64,
                    rgb_lerp(k, lambda_nm) as f64,
                ),
            },
        }
    }
}

/// A per-lane value given as an RGB triple, read at a wavelength by linear interpolation
/// between the representative wavelengths (B 465, G 532, R 630 nm), holding the ends.
fn rgb_lerp(c: &Rgb, lambda_nm: f32) -> f32 {
    let w = Wavelengths::RGB_REPRESENTATIVE.0;
    let (lr, lg, lb) = (w[0], w[1], w[2]);
    let [r, g, b] = c.0;
    if lambda_nm <= lb {
        b
    } else if lambda_nm <= lg {
        b + (g - b) * (lambda_nm - lb) / (lg - lb)
    } else if lambda_nm <= lr {
        g + (r - g) * (lambda_nm - lg) / (lr - lg)
    } else {
        r
    }
}

/// An f32 direction as an f64 unit vector (renormalised: f32 inputs are unit to ~1e-7 only).
#[inline]
pub fn unit64(v: Vec3) -> [f64; 3] {
    let (x, y, z) = (v.x as f64, v.y as f64, v.z as f64);
    let l = (x * x + y * y + z * z).sqrt();
    if l > 0.0 {
        [x / l, y / l, z / l]
    } else {
        [0.0, 0.0, 0.0]
    }
}

/// The HTSG model. Lengths in micrometres.
#[derive(Clone, Debug)]
pub struct Htsg {
    /// RMS height sigma0 (um).
    pub sigma0: f64,
    /// Autocorrelation length tau (um).
    pub tau: f64,
    pub index: Index,
    /// a(lambda), the uniform-diffuse BRDF value (1/sr).
    pub uniform_diffuse: Rgb,
}

/// Everything of one (wo, wi) pair that does not depend on the wavelength.
struct Geometry {
    cos_i: f64,
    cos_r: f64,
    /// |v_xy|^2 and v_z of the unit-vector difference v = wo + wi.
    vxy2: f64,
    /// G S / (pi cos_i cos_r): the wavelength-free factor of Eq. (H3).
    gs_over: f64,
    /// cos of the local (bisector) angle of incidence, |v|/2.
    cos_b: f64,
    /// Effective roughness, Eq. (80).
    sigma: f64,
}

impl Htsg {
    /// The Al experiment of the paper: sigma0 = 0.28 um, tau = 1.77 um, measured Al.
    pub fn aluminium() -> Htsg {
        Htsg {
            sigma0: 0.28,
            tau: 1.77,
            index: Index::Measured(ior::named("Al").expect("Al is embedded")),
            uniform_diffuse: Rgb::BLACK,
        }
    }

    fn lanes(ctx: &EvalContext) -> usize {
        match ctx.mode {
            ColorMode::Rgb => 3,
            ColorMode::Spectral => LANES,
        }
    }

    fn geometry(&self, wo: Vec3, wi: Vec3) -> Geometry {
        let (o, i) = (unit64(wo), unit64(wi));
        let (cos_i, cos_r) = (i[2], o[2]);
        let vxy2 = (o[0] + i[0]).powi(2) + (o[1] + i[1]).powi(2);
        let vz = cos_i + cos_r;
        let vv = vxy2 + vz * vz;
        let g_factor = vv * vv / (vz * vz); // Eq. (76), closed form
        let s = shadowing1(cos_i, self.sigma0, self.tau) * shadowing1(cos_r, self.sigma0, self.tau);
        Geometry {
            cos_i,
            cos_r,
            vxy2,
            gs_over: g_factor * s / (PI * cos_i * cos_r),
            cos_b: (0.5 * vv.sqrt()).min(1.0),
            sigma: effective_sigma(self.sigma0, self.tau, cos_i, cos_r),
        }
    }

    /// The directional-diffuse f_r of one lane, Eq. (H3) with D from Eqs. (78)-(79).
    fn directional_diffuse(&self, geo: &Geometry, lambda_um: f64, fresnel_b: f64) -> f64 {
        let k = 2.0 * PI / lambda_um; // wave number
        let g = g_of(geo.sigma, geo.cos_i, geo.cos_r, lambda_um); // Eq. (79)
        if !(g > 0.0) {
            return 0.0;
        }
        let a = k * k * geo.vxy2 * self.tau * self.tau / 4.0; // v_xy^2 tau^2 / 4, wave vector
        let prefactor = PI * PI * self.tau * self.tau / (4.0 * lambda_um * lambda_um); // Eq. (78)
        let d = prefactor * d_sum(g, a).value; // Eq. (78)
        fresnel_b * geo.gs_over * d // Eq. (H3)
    }

    /// |F(theta_i)|^2 e^(-g) S of the mirror lobe, Eq. (H2), per lane, for a view cosine.
    fn specular_weights(&self, cos_o: f64, ctx: &EvalContext) -> Spectrum {
        let mut out = Spectrum::ZERO;
        if !(cos_o > 0.0) {
            return out;
        }
        let s1 = shadowing1(cos_o, self.sigma0, self.tau);
        let sigma = effective_sigma(self.sigma0, self.tau, cos_o, cos_o);
        for lane in 0..Self::lanes(ctx) {
            let l_nm = ctx.lambdas.0[lane];
            let (n, k) = self.index.at(lane, l_nm, ctx.mode);
            let f = fresnel::conductor(cos_o, n, k);
            let g = g_of(sigma, cos_o, cos_o, l_nm as f64 * 1e-3);
            out[lane] = (f * (-g).exp() * s1 * s1) as f32; // Eq. (H2)
        }
        out
    }

    /// e^(-g) at the mirror direction for incident angle theta_i (radians) and wavelength
    /// (um): the fraction of the reflected light that stays in the mirror lobe before
    /// Fresnel and shadowing.
    pub fn specular_fraction(&self, theta_i: f64, lambda_um: f64) -> f64 {
        (-self.g_value(theta_i, theta_i, lambda_um)).exp()
    }

    /// g of Eq. (79) with the effective roughness of Eq. (80) for polar angles theta_i and
    /// theta_r (radians) and a wavelength (um).
    pub fn g_value(&self, theta_i: f64, theta_r: f64, lambda_um: f64) -> f64 {
        let (ci, cr) = (theta_i.cos(), theta_r.cos());
        g_of(
            effective_sigma(self.sigma0, self.tau, ci, cr),
            ci,
            cr,
            lambda_um,
        )
    }

    /// The number of series terms D needs for this pair and wavelength (0: rough limit).
    pub fn series_terms(&self, wo: Vec3, wi: Vec3, lambda_um: f64) -> u32 {
        self.d_diagnostics(wo, wi, lambda_um).terms
    }

    /// g, a = v_xy^2 tau^2 / 4 and the evaluated sum of Eq. (78), for plots.
    pub fn d_diagnostics(&self, wo: Vec3, wi: Vec3, lambda_um: f64) -> Series {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return d_sum(0.0, 0.0);
        }
        let geo = self.geometry(wo, wi);
        let k = 2.0 * PI / lambda_um;
        let g = g_of(geo.sigma, geo.cos_i, geo.cos_r, lambda_um);
        d_sum(g, k * k * geo.vxy2 * self.tau * self.tau / 4.0)
    }

    /// The probability of sampling the mirror lobe for this wo, and its weights per lane.
    fn specular_choice(&self, wo: Vec3, ctx: &EvalContext) -> (f64, Spectrum) {
        let w = self.specular_weights(wo.z as f64, ctx);
        let mean = w.average(ctx.mode) as f64;
        if !(mean > 0.0) {
            return (0.0, w);
        }
        let continuous = self.sigma0 > 0.0 || self.uniform_diffuse.0.iter().any(|&v| v > 0.0);
        let p = if continuous {
            mean.min(P_SPECULAR_MAX)
        } else {
            1.0
        };
        (p, w)
    }

    /// The Beckmann slope of the glossy proposal: m = 2 sigma0 / tau, the rough limit's.
    fn proposal_m(&self) -> f64 {
        (2.0 * self.sigma0 / self.tau).clamp(0.02, 1.5)
    }

    /// Density of the Beckmann half-vector proposal, per solid angle of wi.
    fn proposal_pdf(&self, wo: Vec3, wi: Vec3) -> f64 {
        crate::common::beckmann_reflection_pdf(self.proposal_m(), wo, wi)
    }
}

impl Brdf for Htsg {
    /// f_r = rho_dd + rho_ud (Eq. H1 without its delta term, which `sample` returns).
    fn eval(&self, wo: Vec3, wi: Vec3, ctx: &EvalContext) -> Spectrum {
        if !(wo.z > 0.0) || !(wi.z > 0.0) {
            return Spectrum::ZERO;
        }
        let ud = match ctx.mode {
            ColorMode::Rgb => self.uniform_diffuse.to_spectrum(),
            ColorMode::Spectral => ctx.color(self.uniform_diffuse),
        };
        if !(self.sigma0 > 0.0) {
            return ud;
        }
        let geo = self.geometry(wo, wi);
        let mut out = Spectrum::ZERO;
        for lane in 0..Self::lanes(ctx) {
            let l_nm = ctx.lambdas.0[lane];
            let (n, k) = self.index.at(lane, l_nm, ctx.mode);
            let f = fresnel::conductor(geo.cos_b, n, k); // |F|^2 at the bisector angle
            let dd = self.directional_diffuse(&geo, l_nm as f64 * 1e-3, f);
            out[lane] = if dd.is_finite() { dd as f32 } else { 0.0 };
        }
        (out + ud).sanitized()
    }

    fn sample(&self, wo: Vec3, u: Vec2, ctx: &EvalContext) -> Option<BrdfSample> {
        if !(wo.z > 0.0) {
            return None;
        }
        let (p_spec, w) = self.specular_choice(wo, ctx);
        let ux = u.x as f64;
        if ux < p_spec {
            let wi = Vec3::new(-wo.x, -wo.y, wo.z);
            return Some(BrdfSample {
                wi,
                f: w / wi.z,
                pdf: p_spec as f32,
                is_delta: true,
            });
        }
        if p_spec >= 1.0 {
            return None;
        }
        // Stretch u.x back to [0, 1) and pick the continuous proposal.
        let ux = ((ux - p_spec) / (1.0 - p_spec)).clamp(0.0, 1.0 - 1e-12);
        let wi = if ux < P_GLOSSY {
            let m = self.proposal_m();
            crate::common::sample_beckmann_reflection(m, wo, ux / P_GLOSSY, u.y as f64)?
        } else {
            let u1 = ((ux - P_GLOSSY) / (1.0 - P_GLOSSY)).min(1.0 - 1e-12);
            sampling::cosine_hemisphere(Vec2::new(u1 as f32, u.y))
        };
        BrdfSample::at(self, wo, wi, ctx)
    }

    /// The density of the continuous part of `sample`, including the probability of not
    /// choosing the mirror lobe (pbrt's convention for mixed delta / smooth models).
    fn pdf(&self, wo: Vec3, wi: Vec3, ctx: &EvalContext) -> f32 {
        if !(wo.z > 0.0) || !(wi.z > 0.0) {
            return 0.0;
        }
        let (p_spec, _) = self.specular_choice(wo, ctx);
        if p_spec >= 1.0 {
            return 0.0;
        }
        let cos = sampling::cosine_hemisphere_pdf(wi.z) as f64;
        let p = P_GLOSSY * self.proposal_pdf(wo, wi) + (1.0 - P_GLOSSY) * cos;
        ((1.0 - p_spec) * p) as f32
    }

    /// GLOSSY | DIFFUSE | SPECULAR, plus NOT_ENERGY_CONSERVING when a(lambda) > 0: the
    /// paper's uniform-diffuse term is added to, not taken from, the surface reflection, so
    /// pi a + |F|^2 can exceed 1 (measured: 1.27 for a smooth Al surface with a = 0.1).
    fn lobes(&self) -> LobeFlags {
        let f = LobeFlags::GLOSSY | LobeFlags::DIFFUSE | LobeFlags::SPECULAR;
        if self.uniform_diffuse.0.iter().any(|&v| v > 0.0) {
            f | LobeFlags::NOT_ENERGY_CONSERVING
        } else {
            f
        }
    }
}

// ---------------------------------------------------------------------------------------
// Parameters
// ---------------------------------------------------------------------------------------

/// Aluminium (Rakic 1995) read at 630, 532, 465 nm: the defaults of `eta` and `k`, so that
/// `material = ""` with default triples is close to the named default.
const AL_ETA_RGB: [f64; 3] = [1.43, 0.94, 0.69];
const AL_K_RGB: [f64; 3] = [7.51, 6.42, 5.63];

const SIGMA0: Param<Float> = Param::float(
    "sigma0",
    0.0,
    20.0,
    0.28,
    "RMS height of the surface; 0 is a smooth mirror",
)
.unit("um");
const TAU: Param<Float> = Param::float(
    "tau",
    0.01,
    200.0,
    1.77,
    "autocorrelation length of the heights (mean slope ~ 2 sigma0 / tau)",
)
.unit("um");
const MATERIAL: Param<Text> = Param::text(
    "material",
    "Al",
    "measured complex index by name (Al, Cu, Au, Ag, ...); empty: use eta and k",
);
const ETA: Param<Colour> = Param::colour(
    "eta",
    0.01,
    10.0,
    AL_ETA_RGB,
    "real part n of the index per lane (used when material is empty)",
);
const K: Param<Colour> = Param::colour(
    "k",
    0.0,
    20.0,
    AL_K_RGB,
    "imaginary part k of the index per lane (used when material is empty)",
);
const UNIFORM_DIFFUSE: Param<Colour> = Param::colour(
    "uniform_diffuse",
    0.0,
    std::f64::consts::FRAC_1_PI,
    [0.0, 0.0, 0.0],
    "a(lambda), the uniform-diffuse BRDF value (albedo pi a; at most 1/pi)",
)
.unit("1/sr");

pub(crate) static PARAMS: &[ParamInfo] = &[
    SIGMA0.info,
    TAU.info,
    MATERIAL.info,
    ETA.info,
    K.info,
    UNIFORM_DIFFUSE.info,
];

fn build(p: &ParamSet) -> Result<Built, ParamError> {
    let name = MATERIAL.read(p);
    let index = if name.trim().is_empty() {
        Index::Rgb {
            eta: ETA.rgb(p),
            k: K.rgb(p),
        }
    } else {
        match ior::named(name.trim()) {
            Some(t) => Index::Measured(t),
            None => {
                return Err(ParamError::new(
                    "material",
                    format!(
                        "unknown material '{name}' (known: {}; or \"\" to use eta and k)",
                        ior::names().join(", ")
                    ),
                ))
            }
        }
    };
    let m = Htsg {
        sigma0: SIGMA0.read(p),
        tau: TAU.read(p),
        index,
        uniform_diffuse: UNIFORM_DIFFUSE.rgb(p),
    };
    let slope = 2.0 * m.sigma0 / m.tau;
    let mut built = Built::new(m);
    if slope > 1.0 {
        built = built.warn(format!(
            "2 sigma0 / tau = {slope:.3} > 1: slopes this steep break the Kirchhoff \
             approximation HTSG rests on (and its single-scattering shadowing)"
        ));
    }
    Ok(built)
}

pub static INFO: ModelInfo = ModelInfo {
    key: "htsg",
    title: "He-Torrance-Sillion-Greenberg physical-optics model",
    citation: "X. D. He, K. E. Torrance, F. X. Sillion, D. P. Greenberg, A Comprehensive \
               Physical Model for Light Reflection, Computer Graphics (SIGGRAPH '91) \
               25(4):175-186, 1991",
    summary: "Wave-optics reflection from a Gaussian rough surface: mirror + directional \
              diffuse + uniform diffuse, per wavelength.",
    params: PARAMS,
    build,
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::conformance::{self, Expect};
    use lustre_core::brdf::{ParamDefault, ParamValue};
    use lustre_core::math::spherical_direction;

    fn dir(theta_deg: f64, phi_deg: f64) -> Vec3 {
        spherical_direction(theta_deg.to_radians() as f32, phi_deg.to_radians() as f32)
    }

    fn with(sigma0: f64, tau: f64, a: f32) -> Htsg {
        Htsg {
            sigma0,
            tau,
            uniform_diffuse: Rgb([a, a * 0.8, a * 0.6]),
            ..Htsg::aluminium()
        }
    }

    fn spectral() -> EvalContext {
        EvalContext::spectral(Wavelengths([410.0, 500.0, 590.0, 680.0]))
    }

    #[test]
    fn ln_gamma_matches_factorials() {
        let mut ln_fact = 0.0f64;
        for m in 1..=200u32 {
            ln_fact += (m as f64).ln();
            let v = ln_gamma(m as f64 + 1.0);
            assert!(
                (v - ln_fact).abs() <= 1e-13 * ln_fact.max(1.0),
                "ln {m}!: {v} vs {ln_fact}"
            );
        }
        assert!((ln_gamma(0.5) - 0.5723649429247004).abs() < 1e-14);
        assert!((ln_gamma(1001.0) - 5912.128178488163).abs() < 1e-10);
    }

    /// g of Eq. (79) for the paper's aluminium, sigma0 = 0.28 um, tau = 1.77 um, at lambda =
    /// 0.55 um in the specular direction (theta_r = theta_i), computed by hand:
    ///   K = tan(t) erfc(tau / (2 sigma0 tan t)), tau/(2 sigma0) = 3.16071;
    ///   c = 2K / sqrt(8 pi) = 2K / 5.01326; x e^(x^2/2) = c; sigma = 0.28 / sqrt(1 + x^2);
    ///   g = (4 pi sigma cos t / 0.55)^2.
    ///  0 deg: K = 0, sigma = 0.28 exactly, g = (4 pi 0.28 / 0.55)^2 = 6.39742^2 = 40.9270.
    /// 45 deg: tan = 1, erfc(3.16071) = 7.825e-6, c = 3.12e-6 -> sigma = 0.28 (to 1e-11),
    ///         g = 40.9270 / 2 = 20.4635.
    /// 60 deg: tan = 1.73205, erfc(1.82484) = 0.0098597, K = 0.017077, c = 0.0068129,
    ///         x = 0.0068128, sigma = 0.279994, g = 40.9270 (0.279994/0.28)^2 / 4 = 10.2313.
    /// 75 deg: tan = 3.73205, erfc(0.846915) = 0.231029, K = 0.862211, c = 0.343973,
    ///         x = 0.326155 (0.326155 e^0.053188 = 0.34397), sigma = 0.266199,
    ///         g = (4 pi 0.266199 0.258819 / 0.55)^2 = 1.57417^2 = 2.47799.
    /// 85 deg: tan = 11.4301, erfc(0.276527) = 0.695744, K = 7.95243, c = 3.17256,
    ///         x = 1.32275 (1.32275 e^0.874834 = 3.1726), sigma = 0.168857,
    ///         g = (4 pi 0.168857 0.0871557 / 0.55)^2 = 0.336249^2 = 0.113064.
    #[test]
    fn g_for_the_aluminium_experiment() {
        let m = Htsg::aluminium();
        for (deg, g_hand) in [
            (0.0, 40.9270),
            (45.0, 20.4635),
            (60.0, 10.2313),
            (75.0, 2.47799),
            (85.0, 0.113064),
        ] {
            let t = f64::to_radians(deg);
            let g = m.g_value(t, t, 0.55);
            assert!(
                ((g - g_hand) / g_hand).abs() < 2e-5,
                "g({deg} deg) = {g}, by hand {g_hand}"
            );
            let f = m.specular_fraction(t, 0.55);
            assert!(
                ((-f.ln() - g_hand) / g_hand).abs() < 2e-5,
                "e^-g({deg} deg) = {f:e}"
            );
        }
        // The surface becomes a mirror at grazing incidence: e^(-g) increases with theta.
        let mut last = 0.0;
        for i in 0..=89 {
            let f = m.specular_fraction(f64::to_radians(i as f64), 0.55);
            assert!(f >= last, "e^-g not monotone at {i} deg");
            last = f;
        }
        assert!(m.specular_fraction(f64::to_radians(89.9), 0.55) > 0.99);
    }

    #[test]
    fn effective_roughness_is_below_sigma0_and_tends_to_it_at_normal_incidence() {
        let (s0, tau) = (0.28, 1.77);
        assert_eq!(effective_sigma(s0, tau, 1.0, 1.0), s0);
        // sigma -> sigma0 as both angles -> 0.
        for deg in [1e-3, 0.1, 1.0, 5.0] {
            let c = f64::cos(f64::to_radians(deg));
            let s = effective_sigma(s0, tau, c, c);
            assert!((s - s0).abs() <= 1e-9 * s0, "{deg} deg: sigma {s}");
        }
        // sigma < sigma0 for every oblique pair (strictly, once K is representable), and it
        // decreases towards grazing.
        let mut last = s0;
        for i in 1..=180 {
            let deg = i as f64 * 0.5;
            let c = f64::cos(f64::to_radians(deg.min(89.999)));
            let s = effective_sigma(s0, tau, c, 1.0);
            assert!(s <= s0 && s <= last + 1e-15, "{deg} deg: sigma {s}");
            if deg >= 45.0 {
                assert!(s < s0, "{deg} deg: sigma {s} not below sigma0");
            }
            last = s;
        }
        // A rougher-sloped surface (tau / sigma0 small) loses more.
        let c = f64::cos(f64::to_radians(70.0));
        assert!(effective_sigma(1.0, 2.0, c, c) / 1.0 < effective_sigma(0.28, 1.77, c, c) / 0.28);
    }

    #[test]
    fn newton_for_z0_converges() {
        for i in 0..=60 {
            let k = 10f64.powf(-8.0 + i as f64 * 0.25); // K_i + K_r from 1e-8 to 1e7
            let (x, it) = z0_ratio(k);
            let c = k / (8.0 * PI).sqrt();
            let res = x * (0.5 * x * x).exp() - c;
            assert!(res.abs() <= 1e-12 * c, "K = {k:e}: residual {res:e}");
            assert!(it <= 12, "K = {k:e}: {it} Newton steps");
        }
        assert_eq!(z0_ratio(0.0), (0.0, 0));
    }

    /// Brute force: every term from m = 1 to m_max, in log space.
    fn brute(g: f64, a: f64, m_max: u32) -> f64 {
        let mut ln_fact = 0.0;
        let mut s = 0.0;
        for m in 1..=m_max {
            let mf = m as f64;
            ln_fact += mf.ln();
            s += (mf * g.ln() - g - ln_fact - mf.ln() - a / mf).exp();
        }
        s
    }

    #[test]
    fn series_is_converged() {
        // The adaptive sum against all terms up to g + 40 sqrt(g) + 200 (the rest is below
        // 1e-300): relative difference below 2 SERIES_EPS + rounding, i.e. < 5e-9.
        for g in [
            1e-6, 0.01, 0.113, 1.0, 2.478, 10.23, 40.93, 95.5, 300.0, 999.0,
        ] {
            for a in [0.0, 0.1, 1.0, 10.0, 100.0, 1e3, 1e4] {
                let s = series(g, a, SERIES_EPS);
                let m_max = (g + 40.0 * g.sqrt() + 200.0 + 4.0 * a.sqrt()) as u32;
                let b = brute(g, a, m_max);
                if b < 1e-290 {
                    assert!(s.value < 1e-280, "g {g} a {a}: {} vs {b}", s.value);
                    continue;
                }
                let rel = ((s.value - b) / b).abs();
                assert!(
                    rel < 5e-9,
                    "g {g} a {a}: {} vs brute {b} (rel {rel:e}, {} terms)",
                    s.value,
                    s.terms
                );
            }
        }
        // Adding terms beyond the stopping point changes the value by less than the bound.
        for g in [0.5, 41.0, 500.0] {
            let s = series(g, 3.0, SERIES_EPS);
            let tighter = series(g, 3.0, 1e-15);
            assert!(tighter.terms > s.terms);
            assert!(((tighter.value - s.value) / s.value).abs() < 2.0 * SERIES_EPS);
        }
        // And ten terms are not enough for the Al case at normal incidence (g = 40.9).
        let ten = brute(40.93, 0.0, 10);
        let full = series(40.93, 0.0, SERIES_EPS).value;
        assert!(ten < 1e-6 * full, "ten terms {ten:e} vs {full:e}");
    }

    #[test]
    fn series_terms_stay_affordable() {
        // About 2 sqrt(2 g ln(1/eps)) terms: 150 at g = 41, < 600 below the switch.
        let t41 = series(40.93, 0.0, SERIES_EPS).terms;
        assert!(t41 > 20 && t41 < 150, "{t41}");
        assert!(series(999.0, 0.0, SERIES_EPS).terms < 600);
        assert!(series(1e-3, 0.0, SERIES_EPS).terms <= 4);
    }

    #[test]
    fn rough_limit_is_continuous_with_the_series() {
        // The bare forms at the switch g = 1000: relative mismatch (x^2 - 4x + 2)/(2g) to
        // first order, x = a/g. Stated bound: 0.2% for x <= 4 (D within e^-4 of its peak),
        // and 0.2% of the lobe's peak value (a = 0) everywhere.
        let g = G_ROUGH;
        let peak = series(g, 0.0, SERIES_EPS).value;
        for i in 0..=200 {
            let x = i as f64 * 0.1;
            let a = x * g;
            let s = series(g, a, SERIES_EPS).value;
            let r = rough_limit(g, a);
            let rel = ((s - r) / s).abs();
            if x <= 4.0 {
                assert!(rel < 2e-3, "x = {x}: relative mismatch {rel:e}");
            }
            assert!(
                (s - r).abs() < 2e-3 * peak,
                "x = {x}: mismatch {:e} of peak",
                (s - r).abs() / peak
            );
        }
        // With the blend, D is continuous in g: no jump at either end of the band.
        for a in [0.0, 500.0, 2000.0, 4000.0] {
            for g0 in [G_ROUGH, G_BLEND_END] {
                let lo = d_sum(g0 * (1.0 - 1e-12), a).value;
                let hi = d_sum(g0 * (1.0 + 1e-12), a).value;
                assert!(
                    ((hi - lo) / lo).abs() < 1e-8,
                    "jump at g = {g0}, a = {a}: {lo} {hi}"
                );
            }
        }
    }

    #[test]
    fn geometry_factor_closed_form_matches_eq76() {
        for wo in conformance::test_directions() {
            for wi in conformance::test_directions() {
                let (o, i) = (unit64(wo), unit64(wi));
                let a = geometry_factor(o, i);
                let b = geometry_factor_eq76(o, i);
                assert!((a - b).abs() <= 1e-9 * a.max(1.0), "{wo} {wi}: {a} vs {b}");
            }
        }
        // In the specular direction v = 2 cos(theta) z, so G = 16 cos^4 / (4 cos^2) = 4 cos^2.
        let w = dir(60.0, 0.0);
        let m = Vec3::new(-w.x, -w.y, w.z);
        let g = geometry_factor(
            [w.x as f64, w.y as f64, w.z as f64],
            [m.x as f64, m.y as f64, m.z as f64],
        );
        assert!((g - 4.0 * 0.25).abs() < 1e-6);
    }

    #[test]
    fn rough_limit_is_torrance_sparrow_beckmann() {
        // A surface rough against the wavelength (g > 1250 everywhere below): HTSG's rho_dd
        // equals F D_beckmann S / (4 cos_i cos_r) with m = 2 sigma / tau.
        let m = with(5.0, 30.0, 0.0);
        let ctx = EvalContext::RGB;
        let lambda = 0.532; // the G lane
        let (n, k) = m.index.at(1, 532.0, ColorMode::Rgb);
        for (ti, to, phi) in [
            (0.0, 10.0, 0.0),
            (30.0, 20.0, 180.0),
            (45.0, 40.0, 150.0),
            (20.0, 35.0, 90.0),
        ] {
            let (wi, wo) = (dir(ti, 0.0), dir(to, phi));
            let f = m.eval(wo, wi, &ctx)[1] as f64;
            let (ci, co) = (wi.z as f64, wo.z as f64);
            let sigma = effective_sigma(m.sigma0, m.tau, ci, co);
            assert!(g_of(sigma, ci, co, lambda) > G_BLEND_END);
            let h = (wo + wi).normalize();
            let hz = h.z as f64;
            let mb = 2.0 * sigma / m.tau;
            let tan2 = (1.0 - hz * hz) / (hz * hz);
            let d_beckmann = (-tan2 / (mb * mb)).exp() / (PI * mb * mb * hz.powi(4));
            let s = shadowing1(ci, m.sigma0, m.tau) * shadowing1(co, m.sigma0, m.tau);
            let fr = fresnel::conductor(wo.dot(h) as f64, n, k);
            let ts = fr * d_beckmann * s / (4.0 * ci * co);
            assert!(
                ((f - ts) / ts).abs() < 1e-4,
                "{ti} {to} {phi}: HTSG {f} vs TS {ts}"
            );
        }
    }

    #[test]
    fn reciprocal_on_a_dense_grid() {
        for m in [Htsg::aluminium(), with(0.1, 3.0, 0.05), with(2.0, 5.0, 0.0)] {
            for ctx in [EvalContext::RGB, spectral()] {
                for ti in (0..=88).step_by(8) {
                    for to in (0..=88).step_by(11) {
                        for phi in [0.0, 45.0, 170.0] {
                            let (a, b) = (dir(ti as f64, 0.0), dir(to as f64, phi));
                            let f = m.eval(a, b, &ctx);
                            let r = m.eval(b, a, &ctx);
                            for c in 0..LANES {
                                let tol = 1e-4 * f[c].abs().max(r[c].abs()) + 1e-30;
                                assert!((f[c] - r[c]).abs() <= tol, "{ti} {to} {phi}: {f:?} {r:?}");
                            }
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn smooth_limit_is_a_fresnel_mirror() {
        let ctx = EvalContext::RGB;
        for sigma0 in [0.0, 1e-6] {
            let m = with(sigma0, 1.77, 0.0);
            for deg in [0.0, 30.0, 60.0, 80.0, 89.0] {
                let wo = dir(deg, 20.0);
                // No directional diffuse: exactly none at sigma0 = 0, and its albedo vanishes.
                for ti in (0..=89).step_by(7) {
                    for phi in [0.0, 90.0, 200.0] {
                        let f = m.eval(wo, dir(ti as f64, phi), &ctx);
                        assert!(sigma0 > 0.0 || f.is_black(), "{deg}: rho_dd = {f:?}");
                    }
                }
                let dd = conformance::albedo_adaptive(&m, wo, &ctx);
                assert!(
                    dd.iter().all(|&v| v < 1e-6),
                    "{sigma0} {deg}: dd albedo {dd:?}"
                );
                // The mirror keeps everything: e^-g -> 1 and its weight -> |F|^2.
                let t = f64::to_radians(deg);
                assert!(m.specular_fraction(t, 0.55) > 1.0 - 1e-9);
                let s = m.sample(wo, Vec2::new(0.0, 0.5), &ctx).unwrap();
                assert!(s.is_delta);
                for lane in 0..3 {
                    let l = ctx.lambdas.0[lane];
                    let (n, k) = m.index.at(lane, l, ColorMode::Rgb);
                    let fr = fresnel::conductor(wo.z as f64, n, k);
                    let w = s.f[lane] as f64 * s.wi.z as f64;
                    assert!(
                        (w - fr).abs() < 1e-4,
                        "{sigma0} {deg} lane {lane}: {w} vs F {fr}"
                    );
                }
            }
        }
        // Continuity of the limit: the directional diffuse shrinks with sigma0.
        let wo = dir(30.0, 0.0);
        let wi = dir(32.0, 180.0);
        let small = with(0.002, 1.77, 0.0).eval(wo, wi, &ctx).max_value();
        let smaller = with(0.0002, 1.77, 0.0).eval(wo, wi, &ctx).max_value();
        assert!(smaller < small && smaller < 0.02 * small.max(1e-30) + 1e-12);
    }

    #[test]
    fn finite_and_non_negative_everywhere() {
        let mut thetas: Vec<f64> = (0..=89).map(|i| i as f64).collect();
        thetas.extend([89.5, 89.9, 89.99, 89.999, 89.9999]);
        let models = [
            Htsg::aluminium(),
            with(0.0, 1.77, 0.1),
            with(1e-4, 1.77, 0.0),
            with(0.05, 0.2, 0.02),
            with(3.0, 10.0, 0.0),
            with(20.0, 0.01, 0.3), // absurdly steep
            with(0.28, 200.0, 0.0),
            Htsg {
                index: Index::Rgb {
                    eta: Rgb([0.2, 1.0, 1.5]),
                    k: Rgb([3.0, 0.0, 8.0]),
                },
                ..Htsg::aluminium()
            },
        ];
        for m in &models {
            for ctx in [EvalContext::RGB, spectral()] {
                for &ti in thetas.iter().step_by(3).chain(thetas[90..].iter()) {
                    for &to in thetas.iter().step_by(5).chain(thetas[90..].iter()) {
                        for phi in [0.0, 90.0, 179.0, 180.0] {
                            let (wi, wo) = (dir(ti, 0.0), dir(to, phi));
                            let f = m.eval(wo, wi, &ctx);
                            assert!(
                                f.is_finite() && f.min_value() >= 0.0,
                                "{m:?} {ti} {to} {phi}: {f:?}"
                            );
                            let p = m.pdf(wo, wi, &ctx);
                            assert!(p.is_finite() && p >= 0.0);
                        }
                    }
                    let wo = dir(ti, 0.0);
                    for u in [0.0, 0.3, 0.7, 0.999_999] {
                        if let Some(s) = m.sample(wo, Vec2::new(u, 0.4), &ctx) {
                            assert!(s.f.is_finite() && s.pdf.is_finite() && s.pdf > 0.0);
                        }
                    }
                }
                // Directions whose cosine is at the edge of f32.
                let flat = Vec3::new(1.0, 0.0, 1e-7).normalize();
                let f = m.eval(flat, flat, &ctx);
                assert!(f.is_finite() && f.min_value() >= 0.0, "{f:?}");
            }
        }
    }

    #[test]
    fn conformance_aluminium() {
        conformance::check(&Htsg::aluminium(), &Expect::reciprocal_unbounded());
    }

    #[test]
    fn conformance_other_surfaces() {
        for m in [
            with(0.05, 1.0, 0.05),
            with(1.0, 4.0, 0.0),
            with(0.0, 1.0, 0.1),
        ] {
            conformance::check(&m, &Expect::reciprocal_unbounded());
        }
    }

    #[test]
    fn parameters_build_and_are_checked() {
        let built = INFO.instantiate(&ParamSet::new()).unwrap();
        assert!(built.warnings.is_empty());
        let err = INFO
            .instantiate(&ParamSet::new().with("material", ParamValue::Text("unobtainium".into())))
            .unwrap_err();
        assert_eq!(err.param, "material");
        assert!(err.message.contains("Al"), "{}", err.message);
        // material = "" takes eta and k: with Al's triples it matches the measured Al closely.
        let rgb = INFO
            .instantiate(&ParamSet::new().with("material", ParamValue::Text(String::new())))
            .unwrap();
        let (wo, wi) = (dir(30.0, 0.0), dir(40.0, 180.0));
        let a = built.brdf.eval(wo, wi, &EvalContext::RGB);
        let b = rgb.brdf.eval(wo, wi, &EvalContext::RGB);
        for c in 0..3 {
            assert!(((a[c] - b[c]) / a[c]).abs() < 0.01, "{a:?} {b:?}");
        }
        assert!(INFO
            .instantiate(&ParamSet::new().with("tau", ParamValue::Float(0.0)))
            .is_err());
        let steep = INFO
            .instantiate(&ParamSet::new().with("sigma0", ParamValue::Float(2.0)))
            .unwrap();
        assert_eq!(steep.warnings.len(), 1);
        assert!(INFO.params.iter().all(|p| p
            .check(&match p.default {
                ParamDefault::Float(v) => ParamValue::Float(v),
                ParamDefault::Color(c) => ParamValue::Color(c),
                ParamDefault::Bool(b) => ParamValue::Bool(b),
                ParamDefault::Text(t) => ParamValue::Text(t.into()),
            })
            .is_ok()));
    }

    /// The aluminium table of docs/htsg.md (sigma0 = 0.28 um, tau = 1.77 um), row by row,
    /// at the precision it is printed with; and at normal incidence, where the shadowing
    /// function is 1, g is Eq. (79) with sigma = sigma0: (2 pi sigma0 2 cos theta / lambda)^2.
    #[test]
    fn htsg_aluminium_table_matches_docs_and_paper() {
        let m = Htsg::aluminium();
        let g0 = (2.0 * PI * m.sigma0 / 0.55 * 2.0).powi(2);
        assert!((m.g_value(0.0, 0.0, 0.55) - g0).abs() < 1e-9 * g0);
        // theta_i, sigma / sigma0, g at 0.55 um, e^-g at 0.55 um and at 630 / 532 / 465 nm,
        // series terms at the mirror direction (docs/htsg.md, "The aluminium of the paper").
        let rows: [(f64, f64, f64, [f64; 4], u32); 6] = [
            (
                0.0,
                1.00000,
                40.927,
                [2.8e-14, 1.0e-19, 1.4e-25, 1.7e-18],
                77,
            ),
            (
                45.0,
                1.00000,
                20.464,
                [1.7e-7, 3.2e-10, 3.7e-13, 1.3e-9],
                52,
            ),
            (70.0, 0.99368, 4.727, [2.7e-2, 6.4e-3, 1.3e-3, 8.9e-3], 22),
            (75.0, 0.95071, 2.478, [0.151, 0.071, 0.031, 0.084], 16),
            (85.0, 0.60306, 0.113, [0.917, 0.886, 0.854, 0.893], 6),
            (89.0, 0.42246, 0.0022, [0.998, 0.998, 0.997, 0.998], 3),
        ];
        let close = |got: f64, want: f64, what: &str, deg: f64| {
            // Half a unit in the last printed digit: at most 5% of the two-digit entries
            // ("1.0e-19"), far less for the others.
            assert!(
                (got - want).abs() <= 0.051 * want.abs() + 1e-5,
                "theta_i {deg}: {what} {got}, docs/htsg.md {want}"
            );
        };
        for (deg, ratio, g, e, terms) in rows {
            let t = f64::to_radians(deg);
            let c = t.cos();
            close(
                effective_sigma(m.sigma0, m.tau, c, c) / m.sigma0,
                ratio,
                "sigma/sigma0",
                deg,
            );
            close(m.g_value(t, t, 0.55), g, "g", deg);
            for (lambda, want) in [0.630, 0.532, 0.465, 0.55].into_iter().zip(e) {
                close(m.specular_fraction(t, lambda), want, "e^-g", deg);
            }
            let w = dir(deg, 0.0);
            let mirror = Vec3::new(-w.x, -w.y, w.z);
            assert_eq!(
                m.series_terms(mirror, w, 0.55),
                terms,
                "theta_i {deg}: terms"
            );
        }
    }
}
