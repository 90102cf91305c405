//! # Phong — the lecture's reflection model, (R.V)^n
//!
//! Ambient plus Lambertian diffuse plus a highlight that falls off as the n-th power of the
//! cosine between the mirror direction R of the light and the view direction V: large n is a
//! small, sharp highlight (polished), small n a broad one (rough). The highlight keeps the
//! light's colour; the diffuse term takes the object's.
//!
//! **Reference.** B. T. Phong, "Illumination for Computer Generated Pictures", *Comm. ACM*
//! 18(6), 311-317, 1975: I = ka C Ia + sum_lights Il [kd C (N.L) + ks (R.V)^n] (Eq. 1 of the
//! lecture's form, with ka + kd + ks = 1). Normalised form: E. P. Lafortune and Y. D.
//! Willems, "Using the Modified Phong Reflectance Model for Physically Based Rendering",
//! Report CW197, KU Leuven, 1994: f_r = kd C / pi + ks (n + 2) / (2 pi) (R.V)^n.
//!
//! **As a BRDF.** Lustre evaluates lighting as pi f_r cos(theta_i) in the classic convention
//! (see `lustre_core::shading`), so the classic model is the BRDF
//! f_r = kd C / pi + ks (R.V)^n / (pi cos theta_i). It reproduces the lecture's formula
//! exactly, is not reciprocal (the 1/cos theta_i) and does not conserve energy: its albedo
//! exceeds 1 at grazing incidence for any ks > 0. The normalised form is reciprocal and its
//! albedo is at most kd + ks <= 1.
//!
//! **Parameters.** Declared once, as the `Param` handles before `PARAMS` in this file;
//! `lustre models phong` and docs/models.md list them with their defaults, ranges and
//! the choices they depend on.
//!
//! The loader checks ka + kd + ks <= 1 (the lecture states = 1) and warns when a material
//! breaks it: such a surface reflects more light than it receives.
//!
//! **Deviations.** None in the classic form. R.V below zero contributes nothing (the paper's
//! cosine is clamped).
//!
//! ```toml
//! [[material]]
//! name = "red_plastic"
//! model = "phong"
//! color = [0.8, 0.3, 0.2]
//! ka = 0.1
//! kd = 0.6
//! ks = 0.3
//! n = 32
//! ```

use crate::common::pick;
use lustre_core::brdf::{
    Brdf, BrdfSample, Built, EvalContext, LobeFlags, ModelInfo, ParamError, ParamInfo, ParamSet,
};
use lustre_core::lanes::{above, both_above, Direction, Real, F8, M8, S8, V8};
use lustre_core::math::{reflect, Frame, Vec2, Vec3};
use lustre_core::sampling;
use lustre_core::schema::{Colour, Flag, Float, Param};
use lustre_core::spectrum::{Color, Spectrum};
use std::f32::consts::{FRAC_1_PI, PI};

#[derive(Clone, Debug)]
pub struct Phong {
    pub color: Color,
    pub ka: f32,
    pub kd: f32,
    pub ks: f32,
    pub n: f32,
    pub normalized: bool,
}

impl Phong {
    /// f_r at `wo`, `wi` in the lanes of `active` (zero elsewhere and below the horizon):
    /// one pair with `f32` (`eval`), eight with `F8` (`eval_lanes`). R.V at or below zero
    /// gives no highlight (the paper's clamped cosine).
    #[inline(always)]
    fn eval_at<R: Real>(
        &self,
        wo: R::Vector,
        wi: R::Vector,
        active: R::Mask,
        ctx: &EvalContext,
    ) -> R::Spectrum {
        let Some(lit) = both_above::<R>(&wo, &wi, active) else {
            return R::spectrum_zero();
        };
        let cos_alpha = wi.reflect(Vec3::Z).dot(&wo);
        let lobe = cos_alpha.powf_where(self.n, lit & above(cos_alpha));
        R::spectrum_where(lit, self.f(lobe, wi.z(), 2.0, ctx))
    }

    /// f_r for a highlight whose cosine power is `lobe` (about the mirror direction for
    /// Phong, the half vector for Blinn-Phong) at incidence cosine `cos_i`: kd C / pi plus
    /// ks times the lobe, scaled by the normalisation (n + k)/(k pi) (k = 2 for Phong, 8 for
    /// Blinn-Phong) or, classic, by 1/(pi cos theta_i).
    #[inline(always)]
    pub(crate) fn f<R: Real>(&self, lobe: R, cos_i: R, k: f32, ctx: &EvalContext) -> R::Spectrum {
        let diffuse = ctx.reflectance(&self.color) * (self.kd * FRAC_1_PI);
        let specular = if self.normalized {
            R::constant(self.ks * (self.n + k) / (k * PI)) * lobe
        } else {
            R::constant(self.ks) * lobe / (R::constant(PI) * cos_i)
        };
        R::spectrum_plus(diffuse, specular)
    }

    /// A sample of `model` from the mixture of cosine-weighted diffuse and the highlight
    /// direction that `highlight` makes from the stretched uniform sample, chosen with the
    /// highlight's share of kd + ks. None from below the surface.
    pub(crate) fn sample_mixture(
        &self,
        model: &impl Brdf,
        wo: Vec3,
        u: Vec2,
        ctx: &EvalContext,
        highlight: impl FnOnce(Vec2) -> Vec3,
    ) -> Option<BrdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        let (specular, u) = pick(u, specular_weight(self.kd, self.ks));
        let wi = if specular {
            highlight(u)
        } else {
            sampling::cosine_hemisphere(u)
        };
        BrdfSample::at(model, wo, wi, ctx)
    }

    /// The density of [`Self::sample_mixture`] whose highlight directions have density
    /// `highlight_pdf(wo, wi)` (0 below the surface).
    pub(crate) fn mixture_pdf(
        &self,
        wo: Vec3,
        wi: Vec3,
        highlight_pdf: impl FnOnce(Vec3, Vec3) -> f32,
    ) -> f32 {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return 0.0;
        }
        let ps = specular_weight(self.kd, self.ks);
        ps * highlight_pdf(wo, wi) + (1.0 - ps) * sampling::cosine_hemisphere_pdf(wi.z)
    }
}

impl Brdf for Phong {
    fn eval(&self, wo: Vec3, wi: Vec3, ctx: &EvalContext) -> Spectrum {
        self.eval_at::<f32>(wo, wi, true, ctx)
    }

    fn eval_lanes(&self, wo: &V8, wi: &V8, active: M8, ctx: &EvalContext) -> S8 {
        self.eval_at::<F8>(*wo, *wi, active, ctx)
    }

    /// Mixture of cosine-weighted diffuse and the cos^n lobe about the mirror direction.
    fn sample(&self, wo: Vec3, u: Vec2, ctx: &EvalContext) -> Option<BrdfSample> {
        self.sample_mixture(self, wo, u, ctx, |u| {
            let lobe_dir = sample_cos_power(u, self.n);
            Frame::from_normal(reflect(wo, Vec3::Z)).to_world(lobe_dir)
        })
    }

    fn pdf(&self, wo: Vec3, wi: Vec3, _ctx: &EvalContext) -> f32 {
        self.mixture_pdf(wo, wi, |wo, wi| {
            let r = reflect(wo, Vec3::Z);
            let cos_alpha = r.dot(wi).max(0.0);
            (self.n + 1.0) / (2.0 * PI) * cos_alpha.powf(self.n)
        })
    }

    fn lobes(&self) -> LobeFlags {
        lobe_flags(self.normalized)
    }

    fn ambient(&self, ctx: &EvalContext) -> Spectrum {
        ctx.reflectance(&self.color) * self.ka
    }
}

/// The probability of sampling the highlight rather than the diffuse term: the highlight's
/// share of kd + ks (Phong and Blinn-Phong).
fn specular_weight(kd: f32, ks: f32) -> f32 {
    let total = kd + ks;
    if total > 0.0 {
        ks / total
    } else {
        0.0
    }
}

/// The lobes of both forms of Phong and Blinn-Phong: the classic form's 1/cos theta_i makes
/// it neither reciprocal nor energy conserving.
fn lobe_flags(normalized: bool) -> LobeFlags {
    let f = LobeFlags::DIFFUSE | LobeFlags::GLOSSY;
    if normalized {
        f
    } else {
        f | LobeFlags::NON_RECIPROCAL | LobeFlags::NOT_ENERGY_CONSERVING
    }
}

/// A direction around +z with density (n + 1)/(2 pi) cos^n(alpha).
pub fn sample_cos_power(u: Vec2, n: f32) -> Vec3 {
    let cos_a = u.x.powf(1.0 / (n + 1.0));
    let sin_a = (1.0 - cos_a * cos_a).max(0.0).sqrt();
    let phi = 2.0 * PI * u.y;
    Vec3::new(sin_a * phi.cos(), sin_a * phi.sin(), cos_a)
}

const COLOR: Param<Colour> = Param::colour(
    "color",
    0.0,
    1.0,
    [0.8, 0.8, 0.8],
    "object colour C, used by the diffuse and ambient terms",
);
const KA: Param<Float> = Param::float(
    "ka",
    0.0,
    1.0,
    0.1,
    "ambient coefficient (classic convention)",
);
const KD: Param<Float> = Param::float("kd", 0.0, 1.0, 0.6, "diffuse coefficient");
const KS: Param<Float> = Param::float("ks", 0.0, 1.0, 0.3, "specular coefficient");
const N: Param<Float> = Param::float(
    "n",
    0.0,
    10000.0,
    32.0,
    "specular exponent: large is a small sharp highlight",
);
const NORMALIZED: Param<Flag> = Param::flag(
    "normalized",
    false,
    "use the energy-conserving form of Lafortune and Willems 1994",
);

pub(crate) static PARAMS: &[ParamInfo] = &[
    COLOR.info,
    KA.info,
    KD.info,
    KS.info,
    N.info,
    NORMALIZED.info,
];

/// The lecture's rule ka + kd + ks <= 1, as a warning naming the sum.
fn coefficient_warning(ka: f32, kd: f32, ks: f32) -> Option<String> {
    let sum = ka + kd + ks;
    if sum > 1.0 + 1e-6 {
        Some(format!(
            "ka + kd + ks = {ka} + {kd} + {ks} = {sum:.4} exceeds 1: this material reflects \
             more light than it receives (the lecture's model assumes ka + kd + ks = 1)"
        ))
    } else {
        None
    }
}

/// Builds the model `make` forms from Phong's parameters (Blinn-Phong takes the same list),
/// warning when the coefficients break the lecture's rule.
pub(crate) fn build_from_phong_params<M: Brdf + 'static>(
    p: &ParamSet,
    make: impl FnOnce(Phong) -> M,
) -> Result<Built, ParamError> {
    let m = Phong {
        color: COLOR.read(p),
        ka: KA.f32(p),
        kd: KD.f32(p),
        ks: KS.f32(p),
        n: N.f32(p),
        normalized: NORMALIZED.read(p),
    };
    let warning = coefficient_warning(m.ka, m.kd, m.ks);
    let mut built = Built::new(make(m));
    if let Some(w) = warning {
        built = built.warn(w);
    }
    Ok(built)
}

fn build(p: &ParamSet) -> Result<Built, ParamError> {
    build_from_phong_params(p, |m| m)
}

pub static INFO: ModelInfo = ModelInfo {
    key: "phong",
    title: "Phong (R.V)^n, classic or normalised",
    citation: "B. T. Phong, Illumination for Computer Generated Pictures, Communications of the \
               ACM 18(6):311-317, 1975; normalised form: E. P. Lafortune and Y. D. Willems, Using \
               the Modified Phong Reflectance Model for Physically Based Rendering, Report CW197, \
               Dept. of Computer Science, K.U. Leuven, 1994",
    summary: "Ambient + Lambert + a cos^n highlight around the mirror direction.",
    params: PARAMS,
    build,
};

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::conformance::{self, Expect};
    use lustre_core::spectrum::Rgb;

    fn phong(normalized: bool, n: f32) -> Phong {
        Phong {
            color: Rgb([0.8, 0.3, 0.2]).into(),
            ka: 0.1,
            kd: 0.6,
            ks: 0.3,
            n,
            normalized,
        }
    }

    /// A random parameter set: either form, exponents from 0 to 10000 (integers and not),
    /// any coefficients.
    pub(crate) fn random_phong(rng: &mut lustre_core::sampling::Rng) -> Phong {
        let n = match (rng.uniform() * 4.0) as u32 {
            0 => (rng.uniform() * 200.0).floor(),
            1 => 10000.0 * rng.uniform().powi(3),
            2 => [0.0, 1.0, 32.0, 10000.0][(rng.uniform() * 4.0) as usize % 4],
            _ => 100.0 * rng.uniform(),
        };
        Phong {
            color: Rgb([rng.uniform(), rng.uniform(), rng.uniform()]).into(),
            ka: rng.uniform(),
            kd: rng.uniform(),
            ks: rng.uniform(),
            n,
            normalized: rng.uniform() < 0.5,
        }
    }

    #[test]
    fn eval_lanes_has_evals_bits() {
        let mut rng = lustre_core::sampling::Rng::new(23, 2);
        for i in 0..300 {
            let m = random_phong(&mut rng);
            crate::lane_conformance::check(&m, &mut rng, 20, &format!("phong {i}: {m:?}"));
        }
        // The sphere grid's material.
        crate::lane_conformance::check(&phong(false, 32.0), &mut rng, 2000, "grid phong");
    }

    #[test]
    fn classic_reproduces_the_lecture_formula() {
        // I / Il = kd C (N.L) + ks (R.V)^n  ==  pi f_r cos(theta_i)
        let m = phong(false, 20.0);
        let wi = Vec3::new(0.3, 0.1, 0.9).normalize();
        let wo = Vec3::new(-0.2, 0.0, 0.95).normalize();
        let f = m.eval(wo, wi, &EvalContext::RGB);
        let r = reflect(wi, Vec3::Z);
        for (lane, c) in [0.8f32, 0.3, 0.2].iter().enumerate() {
            let expect = 0.6 * c * wi.z + 0.3 * r.dot(wo).powf(20.0);
            assert!((PI * f[lane] * wi.z - expect).abs() < 1e-5);
        }
    }

    #[test]
    fn ambient_is_ka_times_colour() {
        let a = phong(false, 8.0).ambient(&EvalContext::RGB);
        assert!((a[0] - 0.08).abs() < 1e-7 && (a[1] - 0.03).abs() < 1e-7);
    }

    #[test]
    fn coefficient_rule() {
        assert!(coefficient_warning(0.1, 0.6, 0.3).is_none());
        let w = coefficient_warning(0.2, 0.7, 0.4).unwrap();
        assert!(w.contains("1.3"), "{w}");
        let built = INFO
            .instantiate(
                &ParamSet::new()
                    .with("kd", lustre_core::brdf::ParamValue::Float(0.9))
                    .with("ks", lustre_core::brdf::ParamValue::Float(0.5)),
            )
            .unwrap();
        assert_eq!(built.warnings.len(), 1);
    }

    #[test]
    fn conformance_normalized() {
        for n in [1.0, 10.0, 100.0] {
            conformance::check(&phong(true, n), &Expect::reciprocal_conserving());
        }
    }

    #[test]
    fn conformance_classic() {
        for n in [1.0, 10.0, 100.0] {
            conformance::check(&phong(false, n), &Expect::non_reciprocal_unbounded());
        }
    }
}
