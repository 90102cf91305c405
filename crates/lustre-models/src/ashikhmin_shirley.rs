//! # Ashikhmin-Shirley — anisotropic Phong with a coupled diffuse term
//!
//! Phong's cos^n highlight made anisotropic (two exponents n_u, n_v along the tangents),
//! normalised, Fresnel-weighted with Schlick's approximation, and paired with a diffuse term
//! that gives up the energy the highlight takes: at grazing angles the surface becomes a
//! mirror and the body colour fades, as for real glossy paint.
//!
//! **Reference.** M. Ashikhmin and P. Shirley, "An Anisotropic Phong BRDF Model", *Journal of
//! Graphics Tools* 5(2), 25-32, 2000 (numbered for this page; the paper's terms named):
//!
//! 1. Specular: rho_s = sqrt((n_u + 1)(n_v + 1))/(8 pi) (n.h)^(n_u cos^2 phi_h + n_v sin^2 phi_h)
//!    / ((h.k) max(n.k1, n.k2)) F(k.h), with k either direction (h.k1 = h.k2);
//! 2. Fresnel (Schlick): F(k.h) = R_s + (1 - R_s)(1 - k.h)^5;
//! 3. Diffuse: rho_d = 28 R_d/(23 pi) (1 - R_s)(1 - (1 - n.k1/2)^5)(1 - (1 - n.k2/2)^5);
//! 4. Sampling of h: phi = atan(sqrt((n_u + 1)/(n_v + 1)) tan(pi u1/2)) (one quadrant, mapped
//!    to the four), cos theta_h = (1 - u2)^(1/(n_u cos^2 phi + n_v sin^2 phi + 1)), with density
//!    p(h) = sqrt((n_u + 1)(n_v + 1))/(2 pi) (n.h)^(n_u cos^2 phi + n_v sin^2 phi), and
//!    p(k2) = p(h)/(4 k1.h).
//!
//! **Parameters.** Declared once, as the `Param` handles before `PARAMS` in this file;
//! `lustre models ashikhmin_shirley` and docs/models.md list them with their defaults, ranges and
//! the choices they depend on.
//!
//! **Deviations.** None. The model is reciprocal; its albedo stays below 1 over the suite's
//! spread of parameters (measured values in docs/models.md).
//!
//! ```toml
//! [[material]]
//! name = "satin"
//! model = "ashikhmin_shirley"
//! rd = [0.4, 0.05, 0.1]
//! rs = [0.05, 0.05, 0.05]
//! nu = 20
//! nv = 400
//! ```

use crate::common;
use lustre_core::brdf::{
    Brdf, BrdfSample, Built, EvalContext, LobeFlags, ModelInfo, ParamError, ParamInfo, ParamSet,
};
use lustre_core::math::{Vec2, Vec3};
use lustre_core::schema::{Colour, Float, Param};
use lustre_core::spectrum::{Color, Spectrum, LANES};
use std::f64::consts::{FRAC_PI_2, PI};

#[derive(Clone, Debug)]
pub struct AshikhminShirley {
    pub rd: Color,
    pub rs: Color,
    pub nu: f64,
    pub nv: f64,
}

impl AshikhminShirley {
    /// The exponent n_u cos^2 phi_h + n_v sin^2 phi_h for a unit h.
    #[inline]
    fn exponent(&self, h: glam::DVec3) -> f64 {
        let s2 = h.x * h.x + h.y * h.y;
        if s2 <= 0.0 {
            return self.nu; // phi undefined at the pole; (n.h)^e = 1 whatever e
        }
        (self.nu * h.x * h.x + self.nv * h.y * h.y) / s2
    }

    /// Eq. (4): density of h.
    fn pdf_h(&self, h: glam::DVec3) -> f64 {
        if h.z <= 0.0 {
            return 0.0;
        }
        ((self.nu + 1.0) * (self.nv + 1.0)).sqrt() / (2.0 * PI) * h.z.powf(self.exponent(h))
    }

    /// Eq. (4): a half vector drawn with density [`Self::pdf_h`], as cos theta_h and
    /// (sin phi_h, cos phi_h).
    fn sample_h(&self, u: Vec2) -> (f64, (f64, f64)) {
        // A quadrant from u.x, then the first-quadrant angle.
        let ux = u.x as f64 * 4.0;
        let q = (ux.floor() as u32).min(3);
        let v = ux - q as f64;
        let base = (((self.nu + 1.0) / (self.nv + 1.0)).sqrt() * (FRAC_PI_2 * v).tan()).atan();
        let phi = match q {
            0 => base,
            1 => PI - base,
            2 => PI + base,
            _ => 2.0 * PI - base,
        };
        let (sp, cp) = phi.sin_cos();
        let e = self.nu * cp * cp + self.nv * sp * sp;
        let cos_t = (1.0 - u.y as f64).max(0.0).powf(1.0 / (e + 1.0));
        (cos_t, (sp, cp))
    }

    fn specular_probability(&self) -> f32 {
        let s = common::mean(self.rs.reflectance_rgb()).max(0.05);
        let d = common::mean(self.rd.reflectance_rgb())
            * (1.0 - common::mean(self.rs.reflectance_rgb()));
        s / (s + d)
    }
}

impl Brdf for AshikhminShirley {
    fn eval(&self, wo: Vec3, wi: Vec3, ctx: &EvalContext) -> Spectrum {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return Spectrum::ZERO;
        }
        let (o, i) = (wo.as_dvec3(), wi.as_dvec3());
        let h = (o + i).normalize();
        let kh = i.dot(h).max(0.0);
        let rs = ctx.reflectance(&self.rs);
        let rd = ctx.reflectance(&self.rd);
        let norm = ((self.nu + 1.0) * (self.nv + 1.0)).sqrt() / (8.0 * PI);
        let lobe = norm * h.z.max(0.0).powf(self.exponent(h)) / (kh * o.z.max(i.z)).max(1e-12); // Eq. (1)
        let m = (1.0 - kh).max(0.0);
        let m5 = m * m * m * m * m;
        let g = |c: f64| {
            let t = 1.0 - 0.5 * c;
            1.0 - t * t * t * t * t
        };
        let diffuse_shape = 28.0 / (23.0 * PI) * g(o.z) * g(i.z); // Eq. (3)
        let mut out = [0f32; LANES];
        for (c, v) in out.iter_mut().enumerate() {
            let r = rs[c] as f64;
            let f = r + (1.0 - r) * m5; // Eq. (2)
            *v = (lobe * f + rd[c] as f64 * (1.0 - r) * diffuse_shape) as f32; // Eq. (1) + (3)
        }
        Spectrum(out)
    }

    fn sample(&self, wo: Vec3, u: Vec2, ctx: &EvalContext) -> Option<BrdfSample> {
        let p = self.specular_probability();
        common::sample_half_vector_or_cosine(self, wo, u, p, |u| self.sample_h(u), ctx)
    }

    fn pdf(&self, wo: Vec3, wi: Vec3, _ctx: &EvalContext) -> f32 {
        // Eq. (4): the density of h over 4 (wo.h).
        common::half_vector_or_cosine_pdf(wo, wi, self.specular_probability(), |h| self.pdf_h(h))
    }

    fn lobes(&self) -> LobeFlags {
        let mut f = LobeFlags::DIFFUSE | LobeFlags::GLOSSY;
        if self.nu != self.nv {
            f = f | LobeFlags::ANISOTROPIC;
        }
        f
    }
}

const RD: Param<Colour> = Param::colour("rd", 0.0, 1.0, [0.5, 0.1, 0.1], "diffuse colour R_d");
const RS: Param<Colour> = Param::colour(
    "rs",
    0.0,
    1.0,
    [0.05, 0.05, 0.05],
    "specular reflectance at normal incidence R_s (Schlick's F0)",
);
const NU: Param<Float> = Param::float(
    "nu",
    1.0,
    10000.0,
    100.0,
    "Phong exponent along the tangent x",
);
const NV: Param<Float> = Param::float(
    "nv",
    1.0,
    10000.0,
    100.0,
    "Phong exponent along the tangent y",
);

static PARAMS: &[ParamInfo] = &[RD.info, RS.info, NU.info, NV.info];

fn build(p: &ParamSet) -> Result<Built, ParamError> {
    Ok(Built::new(AshikhminShirley {
        rd: RD.read(p),
        rs: RS.read(p),
        nu: NU.read(p),
        nv: NV.read(p),
    }))
}

pub static INFO: ModelInfo = ModelInfo {
    key: "ashikhmin_shirley",
    title: "Ashikhmin-Shirley anisotropic Phong",
    citation: "M. Ashikhmin and P. Shirley, An Anisotropic Phong BRDF Model, Journal of \
               Graphics Tools 5(2):25-32, 2000",
    summary: "Anisotropic, normalised Phong lobe with Schlick Fresnel and a coupled diffuse.",
    params: PARAMS,
    build,
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::conformance::{self, Expect};
    use lustre_core::spectrum::Rgb;

    #[test]
    fn conformance() {
        for (nu, nv) in [(10.0, 10.0), (100.0, 1000.0), (1000.0, 20.0), (1.0, 1.0)] {
            for rs in [0.05f32, 0.9] {
                let m = AshikhminShirley {
                    rd: Rgb([1.0, 0.5, 0.1]).into(),
                    rs: Rgb([rs; 3]).into(),
                    nu,
                    nv,
                };
                // Measured below 1 everywhere (docs/models.md), so the bound is asserted.
                let label = format!("ashikhmin_shirley nu {nu} nv {nv} rs {rs}");
                conformance::check_printing(&m, &Expect::reciprocal_conserving(), label);
            }
        }
    }

    #[test]
    fn specular_at_normal_incidence_matches_the_formula() {
        let m = AshikhminShirley {
            rd: Rgb([0.0; 3]).into(),
            rs: Rgb([0.05; 3]).into(),
            nu: 50.0,
            nv: 50.0,
        };
        // wo = wi = n: h = n, h.k = 1, F = R_s: rho_s = (n + 1)/(8 pi) R_s.
        let f = m.eval(Vec3::Z, Vec3::Z, &EvalContext::RGB)[0] as f64;
        assert!((f - 51.0 / (8.0 * PI) * 0.05).abs() < 1e-6, "{f}");
    }

    #[test]
    fn diffuse_vanishes_for_a_perfect_mirror_coat() {
        let m = AshikhminShirley {
            rd: Rgb([1.0; 3]).into(),
            rs: Rgb([1.0; 3]).into(),
            nu: 10.0,
            nv: 10.0,
        };
        let wo = Vec3::new(0.0, 0.6, 0.8);
        let wi = Vec3::new(0.6, 0.0, 0.8);
        let h = (wo + wi).normalize();
        let lobe = (11.0 / (8.0 * std::f32::consts::PI)) * h.z.powf(10.0) / (wi.dot(h) * 0.8);
        assert!((m.eval(wo, wi, &EvalContext::RGB)[0] - lobe).abs() < 1e-5);
    }
}
