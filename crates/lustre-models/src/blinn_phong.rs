//! # Blinn-Phong — the half-vector highlight, (N.H)^n
//!
//! Phong's highlight measured with the half vector H = (L + V)/|L + V| instead of the mirror
//! direction: the cosine between N and H. It is cheaper when the light and viewer are far
//! away (H is constant), its highlight is rounder at grazing angles (and closer to
//! measurements and to microfacet models), and for the same look its exponent is about four
//! times Phong's.
//!
//! **Reference.** J. F. Blinn, "Models of Light Reflection for Computer Synthesized Pictures",
//! *SIGGRAPH '77* (Computer Graphics 11(2)), 192-198, 1977, Eq. for the specular term
//! D1 = (N.H)^n. Normalised form: the factor (n + 8)/(8 pi) (T. Akenine-Moller, E. Haines,
//! N. Hoffman, *Real-Time Rendering*, 3rd ed., 2008, Sec. 7.6), an approximation to the
//! exact normalisation that keeps the albedo below kd + ks.
//!
//! **As a BRDF**, as for Phong: classic f_r = kd C / pi + ks (N.H)^n / (pi cos theta_i)
//! (reproduces I = kd C (N.L) + ks (N.H)^n in the classic convention; not reciprocal, not
//! energy conserving); normalised f_r = kd C / pi + ks (n + 8)/(8 pi) (N.H)^n (reciprocal).
//!
//! Parameters are Phong's (`color`, `ka`, `kd`, `ks`, `n`, `normalized`), with the same
//! ka + kd + ks <= 1 check.
//!
//! **Deviations.** The (n + 8)/(8 pi) normalisation is approximate: its albedo at normal
//! incidence is within a few per cent of ks for n >= 1 and below it (the conformance suite
//! measures it).
//!
//! ```toml
//! [[material]]
//! name = "blinn"
//! model = "blinn_phong"
//! color = [0.2, 0.4, 0.8]
//! n = 128
//! ```

use crate::phong::{build_from_phong_params, sample_cos_power, Phong, PARAMS};
use lustre_core::brdf::{
    Brdf, BrdfSample, Built, EvalContext, LobeFlags, ModelInfo, ParamError, ParamSet,
};
use lustre_core::lanes::{both_above, Direction, Real, F8, M8, S8, V8};
use lustre_core::math::{reflect, Vec2, Vec3};
use lustre_core::spectrum::Spectrum;
use std::f32::consts::PI;

/// Phong's coefficients, with the highlight measured about the half vector instead.
#[derive(Clone, Debug)]
pub struct BlinnPhong(pub Phong);

impl BlinnPhong {
    /// f_r at `wo`, `wi` in the lanes of `active` (zero elsewhere and below the horizon):
    /// one pair with `f32` (`eval`), eight with `F8` (`eval_lanes`).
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
        let h = wo.plus(&wi).normalize();
        let lobe = h.z().max(R::constant(0.0)).powf_where(self.0.n, lit);
        R::spectrum_where(lit, self.0.f(lobe, wi.z(), 8.0, ctx))
    }
}

impl Brdf for BlinnPhong {
    fn eval(&self, wo: Vec3, wi: Vec3, ctx: &EvalContext) -> Spectrum {
        self.eval_at::<f32>(wo, wi, true, ctx)
    }

    fn eval_lanes(&self, wo: &V8, wi: &V8, active: M8, ctx: &EvalContext) -> S8 {
        self.eval_at::<F8>(*wo, *wi, active, ctx)
    }

    /// Mixture of cosine-weighted diffuse and a cos^n distribution of half vectors.
    fn sample(&self, wo: Vec3, u: Vec2, ctx: &EvalContext) -> Option<BrdfSample> {
        let n = self.0.n;
        self.0
            .sample_mixture(self, wo, u, ctx, |u| reflect(wo, sample_cos_power(u, n)))
    }

    fn pdf(&self, wo: Vec3, wi: Vec3, _ctx: &EvalContext) -> f32 {
        let n = self.0.n;
        self.0.mixture_pdf(wo, wi, |wo, wi| {
            let h = (wo + wi).normalize();
            let pdf_h = (n + 1.0) / (2.0 * PI) * h.z.max(0.0).powf(n);
            pdf_h / (4.0 * wo.dot(h)).max(1e-12)
        })
    }

    fn lobes(&self) -> LobeFlags {
        self.0.lobes()
    }

    fn ambient(&self, ctx: &EvalContext) -> Spectrum {
        self.0.ambient(ctx)
    }
}

fn build(p: &ParamSet) -> Result<Built, ParamError> {
    build_from_phong_params(p, BlinnPhong)
}

pub static INFO: ModelInfo = ModelInfo {
    key: "blinn_phong",
    title: "Blinn-Phong (N.H)^n, classic or normalised",
    citation: "J. F. Blinn, Models of Light Reflection for Computer Synthesized Pictures, \
               Computer Graphics (SIGGRAPH '77) 11(2):192-198, 1977",
    summary: "Phong's model with the half vector: (N.H)^n.",
    params: PARAMS,
    build,
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::conformance::{self, Expect};
    use lustre_core::spectrum::Rgb;

    fn model(normalized: bool, n: f32) -> BlinnPhong {
        BlinnPhong(Phong {
            color: Rgb([0.2, 0.4, 0.8]).into(),
            ka: 0.1,
            kd: 0.5,
            ks: 0.4,
            n,
            normalized,
        })
    }

    #[test]
    fn eval_lanes_has_evals_bits() {
        let mut rng = lustre_core::sampling::Rng::new(23, 3);
        for i in 0..300 {
            let m = BlinnPhong(crate::phong::tests::random_phong(&mut rng));
            crate::lane_conformance::check(&m, &mut rng, 20, &format!("blinn_phong {i}: {m:?}"));
        }
    }

    #[test]
    fn classic_reproduces_the_formula() {
        let m = model(false, 50.0);
        let wi = Vec3::new(0.4, 0.0, 0.9).normalize();
        let wo = Vec3::new(-0.3, 0.2, 0.9).normalize();
        let h = (wi + wo).normalize();
        let f = m.eval(wo, wi, &EvalContext::RGB);
        let expect = 0.5 * 0.8 * wi.z + 0.4 * h.z.powf(50.0);
        assert!((PI * f[2] * wi.z - expect).abs() < 1e-5);
    }

    #[test]
    fn conformance_normalized() {
        for n in [1.0, 20.0, 300.0] {
            conformance::check(&model(true, n), &Expect::reciprocal_conserving());
        }
    }

    #[test]
    fn conformance_classic() {
        for n in [1.0, 20.0, 300.0] {
            conformance::check(&model(false, n), &Expect::non_reciprocal_unbounded());
        }
    }
}
