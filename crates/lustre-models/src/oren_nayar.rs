//! # Oren-Nayar — rough diffuse surfaces (clay, plaster, the full Moon)
//!
//! A rough matte surface is a field of tiny Lambertian V-cavities. Seen from the light's
//! side, the lit facets face the viewer, so the surface is brighter toward the light
//! (back-scatter, "retro-reflection") and flatter than Lambert's cosine: a clay pot or the
//! full Moon looks like a disk, not a ball. Light bouncing between facets adds a little
//! more, proportional to rho^2.
//!
//! **Reference.** M. Oren and S. K. Nayar, "Generalization of Lambert's Reflectance Model",
//! *SIGGRAPH '94*, 239-246, 1994 (and "Generalization of the Lambertian Model and
//! Implications for Machine Vision", *IJCV* 14(3), 1995). Equations of the paper's
//! functional approximation as implemented (numbered for this page), with
//! alpha = max(theta_i, theta_r), beta = min(theta_i, theta_r), dphi = phi_r - phi_i:
//!
//! 1. Direct term: f1 = rho/pi [C1 + cos(dphi) C2 tan(beta) + (1 - |cos dphi|) C3 tan((alpha + beta)/2)],
//! 2. C1 = 1 - 0.5 sigma^2/(sigma^2 + 0.33),
//! 3. C2 = 0.45 sigma^2/(sigma^2 + 0.09) sin(alpha) if cos(dphi) >= 0, else
//!    0.45 sigma^2/(sigma^2 + 0.09) (sin(alpha) - (2 beta/pi)^3),
//! 4. C3 = 0.125 sigma^2/(sigma^2 + 0.09) (4 alpha beta/pi^2)^2,
//! 5. Interreflection: f2 = 0.17 rho^2/pi sigma^2/(sigma^2 + 0.13) [1 - cos(dphi) (2 beta/pi)^2],
//! 6. Full model f_r = f1 + f2 (the paper's L_r = L1 + L2 divided by E0 cos theta_i);
//! 7. Qualitative model: f_r = rho/pi [A + B max(0, cos dphi) sin(alpha) tan(beta)],
//!    A = 1 - 0.5 sigma^2/(sigma^2 + 0.33), B = 0.45 sigma^2/(sigma^2 + 0.09).
//!
//! **Sigma convention.** sigma is the standard deviation of the facets' slope angle, in
//! radians (the paper's Gaussian distribution of facet slopes with zero mean). sigma = 0 is
//! Lambert exactly (C1 = A = 1, all other terms vanish).
//!
//! **Parameters.** Declared once, as the `Param` handles before `PARAMS` in this file;
//! `lustre models oren_nayar` and docs/models.md list them with their defaults, ranges and
//! the choices they depend on.
//!
//! **Deviations.** Near grazing, with the directions on opposite sides (cos dphi < 0), the
//! approximation's term cos(dphi) C2 tan(beta) can make Eq. (1) negative; Lustre clamps f1
//! at 0 (a BRDF cannot be negative). Sampling is cosine-weighted (no closed-form sampler).
//!
//! ```toml
//! [[material]]
//! name = "clay"
//! model = "oren_nayar"
//! color = [0.7, 0.45, 0.3]
//! sigma = 0.5
//! ```

use lustre_core::brdf::{
    Brdf, Built, EvalContext, LobeFlags, ModelInfo, ParamError, ParamInfo, ParamSet,
};
use lustre_core::math::Vec3;
use lustre_core::schema::{Choice, Colour, Float, Param};
use lustre_core::spectrum::{Color, Spectrum};
use std::f64::consts::{FRAC_1_PI, PI};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Form {
    Full,
    Qualitative,
}

#[derive(Clone, Debug)]
pub struct OrenNayar {
    pub color: Color,
    /// Standard deviation of the facet slope angle, radians.
    pub sigma: f64,
    pub form: Form,
}

/// The angles the model needs: (alpha, beta, cos dphi), theta from the local z axis.
fn angles(wo: Vec3, wi: Vec3) -> (f64, f64, f64) {
    let (o, i) = (wo.as_dvec3(), wi.as_dvec3());
    let theta_o = (o.x.hypot(o.y)).atan2(o.z);
    let theta_i = (i.x.hypot(i.y)).atan2(i.z);
    let so = o.x.hypot(o.y);
    let si = i.x.hypot(i.y);
    let cos_dphi = if so > 1e-9 && si > 1e-9 {
        ((o.x * i.x + o.y * i.y) / (so * si)).clamp(-1.0, 1.0)
    } else {
        0.0 // one direction is the normal: beta = 0 and dphi does not matter
    };
    (theta_o.max(theta_i), theta_o.min(theta_i), cos_dphi)
}

impl OrenNayar {
    /// The (direct, interreflection) factors multiplying rho/pi and rho^2/pi.
    pub fn factors(&self, wo: Vec3, wi: Vec3) -> (f64, f64) {
        let s2 = self.sigma * self.sigma;
        let (alpha, beta, cos_dphi) = angles(wo, wi);
        match self.form {
            Form::Qualitative => {
                let a = 1.0 - 0.5 * s2 / (s2 + 0.33); // Eq. (7)
                let b = 0.45 * s2 / (s2 + 0.09); // Eq. (7)
                (a + b * cos_dphi.max(0.0) * alpha.sin() * beta.tan(), 0.0) // Eq. (7)
            }
            Form::Full => {
                let c1 = 1.0 - 0.5 * s2 / (s2 + 0.33); // Eq. (2)
                let two_beta_pi = 2.0 * beta / PI;
                let c2 = if cos_dphi >= 0.0 {
                    0.45 * s2 / (s2 + 0.09) * alpha.sin() // Eq. (3)
                } else {
                    0.45 * s2 / (s2 + 0.09) * (alpha.sin() - two_beta_pi.powi(3))
                    // Eq. (3)
                };
                let c3 = 0.125 * s2 / (s2 + 0.09) * (4.0 * alpha * beta / (PI * PI)).powi(2); // Eq. (4)
                let direct = c1
                    + cos_dphi * c2 * beta.tan()
                    + (1.0 - cos_dphi.abs()) * c3 * (0.5 * (alpha + beta)).tan(); // Eq. (1)
                let inter = 0.17 * s2 / (s2 + 0.13) * (1.0 - cos_dphi * two_beta_pi * two_beta_pi); // Eq. (5)
                (direct.max(0.0), inter)
            }
        }
    }
}

impl Brdf for OrenNayar {
    fn eval(&self, wo: Vec3, wi: Vec3, ctx: &EvalContext) -> Spectrum {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return Spectrum::ZERO;
        }
        let rho = ctx.reflectance(&self.color);
        let (direct, inter) = self.factors(wo, wi);
        // Eq. (6): rho/pi f1 + rho^2/pi f2.
        rho * (direct * FRAC_1_PI) as f32 + rho * rho * (inter * FRAC_1_PI) as f32
    }

    /// Both forms are fits, not derived bounds: with rho = 1 the albedo exceeds 1 slightly
    /// near grazing for moderate sigma (measured in docs/models.md).
    fn lobes(&self) -> LobeFlags {
        LobeFlags::DIFFUSE | LobeFlags::NOT_ENERGY_CONSERVING
    }
}

const COLOR: Param<Colour> = Param::colour(
    "color",
    0.0,
    1.0,
    [0.8, 0.8, 0.8],
    "albedo rho of the Lambertian facets",
);
const SIGMA: Param<Float> = Param::float(
    "sigma",
    0.0,
    1.5,
    0.3,
    "roughness: standard deviation of the facet slope angle, in radians (0 = Lambert)",
)
.unit("rad");
const FORM: Param<Choice> = Param::choice(
    "form",
    &["full", "qualitative"],
    "full",
    "full: the paper's approximation with interreflections; qualitative: its simpler A + B form",
);

static PARAMS: &[ParamInfo] = &[COLOR.info, SIGMA.info, FORM.info];

fn build(p: &ParamSet) -> Result<Built, ParamError> {
    Ok(Built::new(OrenNayar {
        color: COLOR.read(p),
        sigma: SIGMA.read(p),
        form: if FORM.read(p) == "qualitative" {
            Form::Qualitative
        } else {
            Form::Full
        },
    }))
}

pub static INFO: ModelInfo = ModelInfo {
    key: "oren_nayar",
    title: "Oren-Nayar rough diffuse",
    citation: "M. Oren and S. K. Nayar, Generalization of Lambert's Reflectance Model, \
               Proceedings of SIGGRAPH '94, 239-246, 1994",
    summary: "Lambertian V-cavities: flatter than Lambert, brighter toward the light.",
    params: PARAMS,
    build,
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::conformance::{self, Expect};
    use crate::lambert::Lambert;
    use lustre_core::math::spherical_direction;
    use lustre_core::spectrum::Rgb;

    fn on(sigma: f64, form: Form, c: [f32; 3]) -> OrenNayar {
        OrenNayar {
            color: Rgb(c).into(),
            sigma,
            form,
        }
    }

    #[test]
    fn conformance() {
        for form in [Form::Full, Form::Qualitative] {
            for sigma in [0.0, 0.2, 0.5, 1.0] {
                let m = on(sigma, form, [1.0, 0.5, 0.2]);
                let label = format!("oren_nayar {form:?} sigma {sigma}");
                conformance::check_printing(&m, &Expect::reciprocal_unbounded(), label);
            }
        }
    }

    #[test]
    fn sigma_zero_is_lambert() {
        let lambert = Lambert {
            reflectance: Rgb([0.9, 0.5, 0.2]).into(),
        };
        let dirs = conformance::test_directions();
        for form in [Form::Full, Form::Qualitative] {
            let m = on(0.0, form, [0.9, 0.5, 0.2]);
            for &wo in &dirs {
                for &wi in &dirs {
                    let (a, b) = (
                        m.eval(wo, wi, &EvalContext::RGB),
                        lambert.eval(wo, wi, &EvalContext::RGB),
                    );
                    for c in 0..3 {
                        assert!((a[c] - b[c]).abs() < 1e-7);
                    }
                }
            }
        }
    }

    #[test]
    fn back_scatter_is_brighter_than_forward() {
        // Light and viewer on the same side (dphi = 0) vs opposite sides.
        let m = on(0.5, Form::Full, [0.8; 3]);
        let wi = spherical_direction(60f32.to_radians(), 0.0);
        let back = m.eval(
            spherical_direction(50f32.to_radians(), 0.0),
            wi,
            &EvalContext::RGB,
        );
        let fwd = m.eval(
            spherical_direction(50f32.to_radians(), std::f32::consts::PI),
            wi,
            &EvalContext::RGB,
        );
        assert!(back[0] > 1.3 * fwd[0], "{} vs {}", back[0], fwd[0]);
    }

    #[test]
    fn qualitative_matches_its_closed_form() {
        let m = on(0.4, Form::Qualitative, [1.0; 3]);
        let wo = spherical_direction(0.7, 0.2);
        let wi = spherical_direction(0.4, 0.9);
        let s2 = 0.16f64;
        let (a, b) = (1.0 - 0.5 * s2 / (s2 + 0.33), 0.45 * s2 / (s2 + 0.09));
        let expect = (a + b * (0.7f64).cos().max(0.0) * 0.7f64.sin() * 0.4f64.tan()) / PI;
        assert!((m.eval(wo, wi, &EvalContext::RGB)[0] as f64 - expect).abs() < 1e-5);
    }
}
