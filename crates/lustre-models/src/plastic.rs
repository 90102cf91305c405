//! # Plastic — a clear dielectric coat over a coloured diffuse base
//!
//! The lecture's plastic: pigment particles in a clear binder. The binder's surface reflects
//! a little light at its Fresnel reflectance — a highlight in the *light's* colour, stronger
//! at grazing angles — and the light that enters is scattered by the pigment and leaves with
//! the *body's* colour. What the coat reflects is not available to the body, so the body
//! darkens where the coat is bright.
//!
//! **Model** (numbered for this page):
//!
//! 1. Smooth coat: a delta mirror lobe of weight F(cos theta_o) (exact dielectric Fresnel,
//!    fresnel Eq. 1, the same in every lane) plus the body
//!    f_d = rho (1 - F(cos theta_o))(1 - F(cos theta_i)) / (pi (1 - F_avg)),
//!    F_avg = 2 int_0^1 F(mu) mu dmu.
//! 2. Rough coat: the microfacet dielectric reflection F(wo.h) D G / (4 cos cos) (microfacet
//!    Eq. M1) plus f_d = rho (1 - E(wo))(1 - E(wi)) / (pi (1 - E_avg)), where E(w) is the
//!    directional albedo of the coat lobe and E_avg = 2 int E(mu) mu dmu.
//!
//! The body term is the energy-coupled diffuse of C. Kelemen and L. Szirmay-Kalos, "A
//! Microfacet Based Coupled Specular-Matte BRDF Model with Importance Sampling", Eurographics
//! 2001 Short Presentations, Eq. (4): it is reciprocal, and the albedo is exactly
//! E(wo) + rho (1 - E(wo)) <= 1 — what the coat does not reflect, the body reflects in
//! proportion to rho. E(mu) is tabulated at construction (32 values of cos theta_o, each a
//! 24 x 24 stratified estimate with the coat's own visible-normal sampler; linear
//! interpolation), E_avg by the trapezoidal rule on that table; F_avg by Simpson's rule.
//!
//! **Parameters.** Declared once, as the `Param` handles before `PARAMS` in this file;
//! `lustre models plastic` and docs/models.md list them with their defaults, ranges and
//! the choices they depend on.
//!
//! **Deviations.** A physically layered model would refract light into the coat, reflect
//! part of it back down at the inner interface (total internal reflection beyond the
//! critical angle) and scale radiance by 1/eta^2 (e.g. Weidlich and Wilkie 2007); the
//! coupled form above keeps the look and exact energy bookkeeping at a fraction of the cost.
//! The smooth coat's highlight is a delta lobe: under point lights only the body shows (by
//! physics); the loader warns.
//!
//! ```toml
//! [[material]]
//! name = "red_plastic"
//! model = "plastic"
//! color = [0.7, 0.05, 0.05]
//! ior = 1.5
//! alpha = 0.08
//! ```

use crate::common::{self, pick, splat};
use crate::fresnel::dielectric;
use crate::microfacet::{d3, MicrofacetLobe};
use crate::params::Roughness;
use glam::DVec2;
use lustre_core::brdf::{
    Brdf, BrdfSample, Built, EvalContext, LobeFlags, ModelInfo, ParamError, ParamInfo, ParamSet,
};
use lustre_core::math::{Vec2, Vec3};
use lustre_core::sampling;
use lustre_core::schema::{Colour, Float, Param};
use lustre_core::spectrum::{Color, Spectrum};
use std::f64::consts::PI;

const E_NODES: usize = 32;

#[derive(Clone, Debug)]
pub struct Plastic {
    pub color: Color,
    pub ior: f64,
    /// None: a smooth coat.
    pub coat: Option<MicrofacetLobe>,
    /// E(mu) of the coat at mu = i / (E_NODES - 1); for a smooth coat, F(mu).
    e_table: Vec<f64>,
    /// 2 int E(mu) mu dmu.
    e_avg: f64,
}

impl Plastic {
    pub fn new(color: impl Into<Color>, ior: f64, coat: Option<MicrofacetLobe>) -> Plastic {
        let mut e_table = Vec::with_capacity(E_NODES);
        for i in 0..E_NODES {
            let mu = (i as f64 / (E_NODES - 1) as f64).max(1e-3);
            e_table.push(match &coat {
                None => dielectric(mu, ior),
                Some(l) => coat_albedo(l, ior, mu),
            });
        }
        let e_avg = match &coat {
            // Simpson's rule on 2 F(mu) mu for the smooth coat.
            None => {
                let n = 200;
                let h = 1.0 / n as f64;
                let g = |mu: f64| 2.0 * dielectric(mu, ior) * mu;
                let mut s = g(0.0) + g(1.0);
                for i in 1..n {
                    s += g(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
                }
                s * h / 3.0
            }
            // Trapezoid on the table.
            Some(_) => {
                let h = 1.0 / (E_NODES - 1) as f64;
                let mut s = 0.0;
                for i in 0..E_NODES - 1 {
                    let (m0, m1) = (i as f64 * h, (i + 1) as f64 * h);
                    s += 0.5 * h * (2.0 * e_table[i] * m0 + 2.0 * e_table[i + 1] * m1);
                }
                s
            }
        };
        Plastic {
            color: color.into(),
            ior,
            coat,
            e_table,
            e_avg,
        }
    }

    /// E(mu) for the rough coat, F(mu) for the smooth one.
    fn e(&self, mu: f64) -> f64 {
        if self.coat.is_none() {
            return dielectric(mu, self.ior);
        }
        let x = mu.clamp(0.0, 1.0) * (E_NODES - 1) as f64;
        let i = (x.floor() as usize).min(E_NODES - 2);
        let t = x - i as f64;
        self.e_table[i] * (1.0 - t) + self.e_table[i + 1] * t
    }

    /// Eq. (1)/(2): the body term's factor (1 - E(wo))(1 - E(wi)) / (pi (1 - E_avg)).
    fn body(&self, mu_o: f64, mu_i: f64) -> f64 {
        (1.0 - self.e(mu_o)) * (1.0 - self.e(mu_i)) / (PI * (1.0 - self.e_avg).max(1e-6))
    }

    /// Probability of sampling the coat: its share of the albedo at wo.
    fn coat_probability(&self, mu_o: f64) -> f32 {
        let e = self.e(mu_o);
        let body = (1.0 - e) * common::mean(self.color.reflectance_rgb()) as f64;
        if e + body > 0.0 {
            (e / (e + body)) as f32
        } else {
            1.0
        }
    }
}

/// Directional albedo of the coat lobe, with its own sampler (a construction-time table).
fn coat_albedo(l: &MicrofacetLobe, ior: f64, mu: f64) -> f64 {
    let wo = glam::DVec3::new((1.0 - mu * mu).max(0.0).sqrt(), 0.0, mu);
    let n = 24;
    let mut s = 0.0;
    for i in 0..n {
        for j in 0..n {
            let u = DVec2::new((i as f64 + 0.5) / n as f64, (j as f64 + 0.5) / n as f64);
            if let Some((wi, m)) = l.sample(wo, u) {
                let pdf = l.pdf(wo, wi);
                if let Some((dg, _)) = l.eval(wo, wi) {
                    if pdf > 0.0 {
                        s += dielectric(wo.dot(m), ior) * dg * wi.z / pdf;
                    }
                }
            }
        }
    }
    (s / (n * n) as f64).min(1.0)
}

impl Brdf for Plastic {
    fn eval(&self, wo: Vec3, wi: Vec3, ctx: &EvalContext) -> Spectrum {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return Spectrum::ZERO;
        }
        let body = ctx.reflectance(&self.color) * self.body(wo.z as f64, wi.z as f64) as f32;
        let Some(coat) = &self.coat else {
            return body; // Eq. (1): the delta lobe has no finite value
        };
        match coat.eval(d3(wo), d3(wi)) {
            Some((dg, m)) => body + splat(dielectric(d3(wo).dot(m), self.ior) * dg), // Eq. (2)
            None => body,
        }
    }

    fn sample(&self, wo: Vec3, u: Vec2, ctx: &EvalContext) -> Option<BrdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        let pc = self.coat_probability(wo.z as f64);
        let (take_coat, u) = pick(u, pc);
        let wi = if take_coat {
            match &self.coat {
                None => {
                    // Eq. (1): the mirror lobe, chosen with probability pc.
                    let wi = Vec3::new(-wo.x, -wo.y, wo.z);
                    let f = dielectric(wo.z as f64, self.ior) as f32 / wi.z;
                    return Some(BrdfSample {
                        wi,
                        f: Spectrum::splat(f),
                        pdf: pc,
                        is_delta: true,
                    });
                }
                Some(l) => l.sample(d3(wo), u.as_dvec2())?.0.as_vec3(),
            }
        } else {
            sampling::cosine_hemisphere(u)
        };
        BrdfSample::at(self, wo, wi, ctx)
    }

    /// The density of the non-delta part (for a smooth coat the delta lobe's probability is
    /// left out, as the interface requires).
    fn pdf(&self, wo: Vec3, wi: Vec3, _ctx: &EvalContext) -> f32 {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return 0.0;
        }
        let pc = self.coat_probability(wo.z as f64) as f64;
        let coat = match &self.coat {
            Some(l) => pc * l.pdf(d3(wo), d3(wi)),
            None => 0.0,
        };
        (coat + (1.0 - pc) * common::cosine_pdf(wi.z as f64)) as f32
    }

    fn lobes(&self) -> LobeFlags {
        let coat = self
            .coat
            .as_ref()
            .map_or(LobeFlags::SPECULAR, |l| l.ndf.glossy_flags());
        LobeFlags::DIFFUSE | coat
    }
}

const COLOR: Param<Colour> = Param::colour(
    "color",
    0.0,
    1.0,
    [0.8, 0.1, 0.1],
    "body (diffuse) reflectance rho under the coat",
);
const IOR: Param<Float> = Param::float(
    "ior",
    1.0,
    3.0,
    1.5,
    "index of refraction of the clear coat",
);
const ROUGHNESS: Roughness = Roughness::new(0.1, 0.0, "ggx", "smith");

const R: [ParamInfo; 5] = ROUGHNESS.infos();
static PARAMS: &[ParamInfo] = &[COLOR.info, IOR.info, R[0], R[1], R[2], R[3], R[4]];

fn build(p: &ParamSet) -> Result<Built, ParamError> {
    let (ax, ay) = ROUGHNESS.alphas(p);
    let coat = (ax > 0.0 || ay > 0.0).then(|| ROUGHNESS.lobe(p, ax, ay));
    let smooth = coat.is_none();
    let mut built = Built::new(Plastic::new(COLOR.read(p), IOR.read(p), coat));
    if smooth {
        built = built.warn(
            "a smooth plastic coat (alpha = 0) is a delta lobe: its highlight is invisible \
             under point and directional lights (only the body shows); use alpha > 0 for a \
             visible highlight",
        );
    }
    Ok(built)
}

pub static INFO: ModelInfo = ModelInfo {
    key: "plastic",
    title: "Plastic (dielectric coat over a diffuse base)",
    citation: "Coupled specular-matte model: C. Kelemen and L. Szirmay-Kalos, A Microfacet Based \
               Coupled Specular-Matte BRDF Model with Importance Sampling, Eurographics 2001 \
               Short Presentations; coat: B. Walter, S. R. Marschner, H. Li, K. E. Torrance, \
               Microfacet Models for Refraction through Rough Surfaces, EGSR 2007",
    summary: "A white Fresnel highlight over a coloured body that loses what the coat reflects.",
    params: PARAMS,
    build,
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::conformance::{self, albedo_adaptive, Expect};
    use lustre_core::brdf::ParamValue;

    fn plastic(alpha: (f64, f64), dist: &str, color: [f64; 3]) -> Built {
        INFO.instantiate(
            &ParamSet::new()
                .with("alpha_x", ParamValue::Float(alpha.0))
                .with("alpha_y", ParamValue::Float(alpha.1))
                .with("alpha", ParamValue::Float(alpha.0.max(alpha.1)))
                .with("distribution", ParamValue::Text(dist.into()))
                .with("color", ParamValue::Color(color)),
        )
        .unwrap()
    }

    #[test]
    fn conformance_rough_and_smooth() {
        for alpha in [(0.0, 0.0), (0.03, 0.03), (0.3, 0.3), (0.1, 0.5)] {
            for dist in ["ggx", "beckmann"] {
                let b = plastic(alpha, dist, [0.8, 0.1, 0.1]);
                conformance::check(b.brdf.as_ref(), &Expect::reciprocal_conserving());
            }
        }
    }

    #[test]
    fn albedo_is_coat_plus_what_the_body_keeps() {
        // E(wo) + rho (1 - E(wo)): exact energy bookkeeping; with rho = 1 the surface is white.
        for alpha in [0.0, 0.2, 0.6] {
            let b = plastic((alpha, alpha), "ggx", [1.0, 1.0, 1.0]);
            let m = b.brdf.as_ref();
            for deg in [0.0f32, 45.0, 75.0] {
                let wo = lustre_core::math::spherical_direction(deg.to_radians(), 0.0);
                let a = albedo_adaptive(m, wo, &EvalContext::RGB)[0]
                    + conformance::delta_albedo(m, wo, &EvalContext::RGB)[0];
                assert!(
                    (a - 1.0).abs() < 0.02,
                    "alpha {alpha}, {deg} deg: albedo {a}"
                );
            }
        }
    }

    #[test]
    fn highlight_is_white_and_body_keeps_its_colour() {
        let b = plastic((0.1, 0.1), "ggx", [0.8, 0.1, 0.1]);
        let ctx = EvalContext::RGB;
        let wo = Vec3::new(0.5, 0.0, 0.866);
        let wi = Vec3::new(-0.5, 0.0, 0.866); // mirror: the highlight
        let off = Vec3::new(0.0, 0.7, 0.714).normalize(); // off the highlight: the body
        let f = b.brdf.eval(wo, wi, &ctx);
        let g = b.brdf.eval(wo, off, &ctx);
        let body = f - g; // the difference is the coat alone, nearly (body differs slightly)
        assert!((body[0] - body[1]).abs() < 0.02 * body[0]);
        assert!(g[0] > 5.0 * g[1]);
    }
}
