//! # Lambert — the ideal diffuse reflector
//!
//! Light is scattered equally in every direction: the surface looks equally bright from any
//! viewpoint, and its brightness under a light follows only the cosine of the incident angle
//! (Lambert's cosine law).
//!
//! **Reference.** J. H. Lambert, *Photometria, sive de mensura et gradibus luminis, colorum et
//! umbrae*, 1760. In BRDF form: f_r = rho / pi (e.g. Nicodemus et al. 1977, NBS Monograph 160).
//!
//! **Parameters.** Declared once, as the `Param` handles before `PARAMS` in this file;
//! `lustre models lambert` and docs/models.md list them with their defaults, ranges and
//! the choices they depend on.
//!
//! **Deviations.** None.
//!
//! ```toml
//! [[material]]
//! name = "matte"
//! model = "lambert"
//! color = [0.8, 0.2, 0.2]
//! ```

use lustre_core::brdf::{
    Brdf, Built, EvalContext, LobeFlags, ModelInfo, ParamError, ParamInfo, ParamSet,
};
use lustre_core::lanes::{both_above, Real, F8, M8, S8, V8};
use lustre_core::math::Vec3;
use lustre_core::schema::{Colour, Param};
use lustre_core::spectrum::{Color, Spectrum};
use std::f32::consts::FRAC_1_PI;

#[derive(Clone, Debug)]
pub struct Lambert {
    pub reflectance: Color,
}

impl Lambert {
    /// f_r = rho / pi at `wo`, `wi` in the lanes of `active` (zero elsewhere and below the
    /// horizon): one pair with `f32` (`eval`), eight with `F8` (`eval_lanes`).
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
        R::spectrum_where(
            lit,
            R::spectrum(ctx.reflectance(&self.reflectance) * FRAC_1_PI),
        )
    }
}

impl Brdf for Lambert {
    fn eval(&self, wo: Vec3, wi: Vec3, ctx: &EvalContext) -> Spectrum {
        self.eval_at::<f32>(wo, wi, true, ctx)
    }

    fn eval_lanes(&self, wo: &V8, wi: &V8, active: M8, ctx: &EvalContext) -> S8 {
        self.eval_at::<F8>(*wo, *wi, active, ctx)
    }

    fn lobes(&self) -> LobeFlags {
        LobeFlags::DIFFUSE
    }

    fn is_lambertian(&self) -> bool {
        true
    }

    fn albedo(&self, wo: Vec3, ctx: &EvalContext) -> Spectrum {
        if wo.z <= 0.0 {
            Spectrum::ZERO
        } else {
            ctx.reflectance(&self.reflectance)
        }
    }
}

const COLOR: Param<Colour> = Param::colour(
    "color",
    0.0,
    1.0,
    [0.8, 0.8, 0.8],
    "reflectance rho: the fraction of incident light scattered (its albedo)",
);

static PARAMS: &[ParamInfo] = &[COLOR.info];

fn build(p: &ParamSet) -> Result<Built, ParamError> {
    Ok(Built::new(Lambert {
        reflectance: COLOR.read(p),
    }))
}

pub static INFO: ModelInfo = ModelInfo {
    key: "lambert",
    title: "Lambert (ideal diffuse)",
    citation:
        "J. H. Lambert, Photometria, 1760; BRDF form rho/pi as in F. E. Nicodemus et al., \
               Geometrical Considerations and Nomenclature for Reflectance, NBS Monograph 160, 1977",
    summary: "Equal brightness from every viewpoint; the cosine law only.",
    params: PARAMS,
    build,
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::conformance;
    use lustre_core::spectrum::Rgb;

    #[test]
    fn conformance() {
        for c in [[0.0, 0.0, 0.0], [0.5, 0.2, 0.9], [1.0, 1.0, 1.0]] {
            let m = Lambert {
                reflectance: Rgb(c).into(),
            };
            conformance::check(&m, &conformance::Expect::reciprocal_conserving());
        }
    }

    #[test]
    fn eval_lanes_has_evals_bits() {
        let mut rng = lustre_core::sampling::Rng::new(23, 4);
        for i in 0..100 {
            let m = Lambert {
                reflectance: Rgb([rng.uniform(), rng.uniform(), rng.uniform()]).into(),
            };
            crate::lane_conformance::check(&m, &mut rng, 20, &format!("lambert {i}"));
        }
    }

    #[test]
    fn value_is_rho_over_pi() {
        let m = Lambert {
            reflectance: Rgb([0.5, 0.5, 0.5]).into(),
        };
        let f = m.eval(Vec3::Z, Vec3::new(0.6, 0.0, 0.8), &EvalContext::RGB);
        assert!((f[0] - 0.5 / std::f32::consts::PI).abs() < 1e-7);
    }
}
