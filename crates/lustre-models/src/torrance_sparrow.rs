//! # Torrance-Sparrow — the first microfacet model (off-specular peaks)
//!
//! Torrance and Sparrow explained why measured highlights of rough surfaces peak *beyond*
//! the mirror direction at grazing incidence: the surface is made of mirror-like V-grooves
//! whose slope angles follow a Gaussian; Fresnel reflection grows toward grazing and the
//! grooves shadow and mask each other. Their model, with a Lambertian part for the light
//! scattered inside the material, is the ancestor of every microfacet BRDF.
//!
//! **Reference.** K. E. Torrance and E. M. Sparrow, "Theory for Off-Specular Reflection From
//! Roughened Surfaces", *Journal of the Optical Society of America* 57(9), 1105-1114, 1967
//! (numbered for this page; the paper's quantities named):
//!
//! 1. f_r = kd rho/pi + ks F(psi) G P(alpha) / (4 cos theta_i cos theta_r) — the specular
//!    part is the facet-mirror reflection with the Jacobian 1/(4 cos psi) of the paper's
//!    derivation; psi is the angle between wi and the facet normal h;
//! 2. P(alpha) = c exp(-(alpha/m)^2), alpha the angle between h and the normal (the
//!    paper's Gaussian in the slope angle; microfacet `gaussian`, Eq. T1-T2 for the constant c);
//! 3. G: the V-groove shadowing-masking (the paper's geometrical attenuation factor, in the
//!    closed form min{1, 2(n.h)(n.wo)/(wo.h), 2(n.h)(n.wi)/(wo.h)} of Blinn 1977 / Cook and
//!    Torrance 1982; microfacet Eq. M4), or Smith's for the same distribution;
//! 4. F: exact Fresnel reflectance of the facet at psi with the complex index n + ik
//!    (fresnel Eq. 1-2; k = 0 is a dielectric).
//!
//! **Parameters.** Declared once, as the `Param` handles before `PARAMS` in this file;
//! `lustre models torrance_sparrow` and docs/models.md list them with their defaults, ranges and
//! the choices they depend on.
//!
//! **Deviations.** The paper leaves the Gaussian's constant free (it is absorbed into the
//! measured magnitude); Lustre normalises it (int D cos = 1) so that ks means a reflectance.
//! The paper's V-groove G is written for grooves in the plane of incidence; the closed form
//! used here is the standard 3D generalisation.
//!
//! ```toml
//! [[material]]
//! name = "rough_magnesia"
//! model = "torrance_sparrow"
//! color = [0.9, 0.9, 0.9]
//! m = 0.3
//! ior = 1.7
//! ```

use crate::common::{self, splat};
use crate::fresnel;
use crate::microfacet::{d3, Gaussian, MicrofacetLobe, Shadowing, SHADOWINGS};
use lustre_core::brdf::{
    Brdf, BrdfSample, Built, EvalContext, LobeFlags, ModelInfo, ParamError, ParamInfo, ParamSet,
};
use lustre_core::math::{Vec2, Vec3};
use lustre_core::schema::{Choice, Colour, Float, Param};
use lustre_core::spectrum::{Color, Spectrum};
use std::sync::Arc;

#[derive(Clone, Debug)]
pub struct TorranceSparrow {
    pub color: Color,
    pub kd: f32,
    pub ks: f32,
    pub ior: f64,
    pub k: f64,
    pub lobe: MicrofacetLobe,
}

impl TorranceSparrow {
    pub fn new(
        color: impl Into<Color>,
        kd: f32,
        ks: f32,
        m: f64,
        ior: f64,
        k: f64,
        g: Shadowing,
    ) -> Self {
        TorranceSparrow {
            color: color.into(),
            kd,
            ks,
            ior,
            k,
            lobe: MicrofacetLobe::new(Arc::new(Gaussian::new(m, m)), g),
        }
    }

    fn specular_probability(&self) -> f32 {
        let (s, d) = (
            self.ks,
            self.kd * common::mean(self.color.reflectance_rgb()),
        );
        if s + d > 0.0 {
            s / (s + d)
        } else {
            0.0
        }
    }
}

impl Brdf for TorranceSparrow {
    fn eval(&self, wo: Vec3, wi: Vec3, ctx: &EvalContext) -> Spectrum {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return Spectrum::ZERO;
        }
        let diffuse = ctx.reflectance(&self.color) * (self.kd / std::f32::consts::PI);
        match self.lobe.eval(d3(wo), d3(wi)) {
            Some((dg, h)) => {
                let f = fresnel::conductor(d3(wi).dot(h), self.ior, self.k); // Eq. (4)
                diffuse + splat(self.ks as f64 * f * dg) // Eq. (1)
            }
            None => diffuse,
        }
    }

    fn sample(&self, wo: Vec3, u: Vec2, ctx: &EvalContext) -> Option<BrdfSample> {
        let p = self.specular_probability();
        common::sample_lobe_or_cosine(self, &self.lobe, wo, u, p, ctx)
    }

    fn pdf(&self, wo: Vec3, wi: Vec3, _ctx: &EvalContext) -> f32 {
        common::lobe_or_cosine_pdf(&self.lobe, wo, wi, self.specular_probability())
    }

    fn lobes(&self) -> LobeFlags {
        let mut f = LobeFlags::GLOSSY;
        if self.kd > 0.0 {
            f = f | LobeFlags::DIFFUSE;
        }
        if self.lobe.shadowing == Shadowing::None {
            f = f | LobeFlags::NOT_ENERGY_CONSERVING;
        }
        f
    }
}

const COLOR: Param<Colour> =
    Param::colour("color", 0.0, 1.0, [0.5, 0.5, 0.5], "diffuse colour rho");
const KD: Param<Float> = Param::float("kd", 0.0, 1.0, 0.3, "diffuse weight");
const KS: Param<Float> = Param::float("ks", 0.0, 1.0, 0.7, "specular weight");
const M: Param<Float> = Param::float(
    "m",
    0.001,
    1.0,
    0.2,
    "width m of the Gaussian exp(-(alpha/m)^2) in the facet slope angle alpha",
)
.unit("rad");
const IOR: Param<Float> = Param::float(
    "ior",
    1.0,
    10.0,
    1.5,
    "real part n of the facets' index of refraction",
);
const K: Param<Float> = Param::float(
    "k",
    0.0,
    20.0,
    0.0,
    "extinction coefficient k of the facets' index (0: a dielectric)",
);
const SHADOWING: Param<Choice> = Param::choice(
    "shadowing",
    SHADOWINGS,
    "vcavity",
    "shadowing-masking G: vcavity (the paper's V-grooves), smith, smith_separable, none",
);

static PARAMS: &[ParamInfo] = &[
    COLOR.info,
    KD.info,
    KS.info,
    M.info,
    IOR.info,
    K.info,
    SHADOWING.info,
];

fn build(p: &ParamSet) -> Result<Built, ParamError> {
    let m = TorranceSparrow::new(
        COLOR.read(p),
        KD.f32(p),
        KS.f32(p),
        M.read(p),
        IOR.read(p),
        K.read(p),
        Shadowing::parse(SHADOWING.read(p)),
    );
    let sum = m.kd + m.ks;
    let mut built = Built::new(m);
    if sum > 1.0 + 1e-6 {
        built = built.warn(format!(
            "kd + ks = {sum:.4} exceeds 1: this material reflects more light than it receives"
        ));
    }
    Ok(built)
}

pub static INFO: ModelInfo = ModelInfo {
    key: "torrance_sparrow",
    title: "Torrance-Sparrow V-groove microfacet model",
    citation: "K. E. Torrance and E. M. Sparrow, Theory for Off-Specular Reflection From \
               Roughened Surfaces, Journal of the Optical Society of America 57(9):1105-1114, 1967",
    summary: "Gaussian V-grooves with Fresnel and shadowing: off-specular peaks at grazing.",
    params: PARAMS,
    build,
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::conformance::{self, Expect};
    use lustre_core::math::spherical_direction;
    use lustre_core::spectrum::Rgb;

    #[test]
    fn conformance() {
        for (m, g) in [
            (0.03, Shadowing::Smith),
            (0.2, Shadowing::VCavity),
            (0.6, Shadowing::Smith),
        ] {
            {
                let b = TorranceSparrow::new(Rgb([0.7, 0.5, 0.3]), 0.3, 0.7, m, 1.5, 0.0, g);
                conformance::check(&b, &Expect::reciprocal_conserving());
            }
        }
        let metal =
            TorranceSparrow::new(Rgb([0.0; 3]), 0.0, 1.0, 0.3, 1.2, 3.0, Shadowing::VCavity);
        conformance::check(&metal, &Expect::reciprocal_conserving());
    }

    #[test]
    fn off_specular_peak_at_grazing_incidence() {
        // The paper's result: at grazing incidence the specular peak lies beyond the mirror
        // direction (larger theta_r), because F and G grow with the facet angle.
        let m = TorranceSparrow::new(Rgb([0.0; 3]), 0.0, 1.0, 0.35, 1.5, 0.0, Shadowing::VCavity);
        let wi = spherical_direction(75f32.to_radians(), std::f32::consts::PI);
        let ctx = EvalContext::RGB;
        let mut best = (0.0f32, 0.0f32);
        for i in 0..900 {
            let t = (i as f32 * 0.1).to_radians();
            let wo = spherical_direction(t, 0.0);
            let v = m.eval(wo, wi, &ctx)[0] * wi.z; // reflected radiance per unit irradiance
            if v > best.0 {
                best = (v, t.to_degrees());
            }
        }
        assert!(best.1 > 76.0, "peak at {} deg", best.1);
    }
}
