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
use lustre_core::brdf::{
    Brdf, BrdfSample, Built, EvalContext, LobeFlags, ModelInfo, ParamError, ParamInfo, ParamSet,
};
use lustre_core::color::ior::{self, ComplexIor};
use lustre_core::math::{Vec2, Vec3};
use lustre_core::sampling;
use lustre_core::schema::{Colour, Float, Param, Text};
use lustre_core::spectrum::{Color, ColorMode, Rgb, Spectrum, Wavelengths, LANES};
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

mod geometry;
mod series;
#[cfg(test)]
mod tests;

pub use crate::special::ln_gamma;
pub use geometry::{
    effective_sigma, geometry_factor, geometry_factor_eq76, k_factor, shadowing1, z0_ratio,
};
pub use series::{d_sum, g_of, rough_limit, series, Series};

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
    /// a(lambda), the uniform-diffuse BRDF value (1/sr): an RGB triple with its spectra
    /// fitted at build, or a textured value with its texels' spectra, so that no evaluation
    /// and no shading point's build reads the coefficient table.
    pub uniform_diffuse: Color,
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
            uniform_diffuse: Color::BLACK,
        }
    }

    /// Whether a(lambda) is anywhere non-zero (judged on its RGB value).
    fn has_uniform_diffuse(&self) -> bool {
        self.uniform_diffuse
            .reflectance_rgb()
            .0
            .iter()
            .any(|&v| v > 0.0)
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
        let continuous = self.sigma0 > 0.0 || self.has_uniform_diffuse();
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
        let ud = ctx.reflectance(&self.uniform_diffuse);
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
        if self.has_uniform_diffuse() {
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
        uniform_diffuse: UNIFORM_DIFFUSE.fitted_or_texel(p),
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
