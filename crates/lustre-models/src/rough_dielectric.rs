//! # Rough dielectric — frosted glass, etched or ground transparent surfaces
//!
//! A rough transparent surface is a field of tiny smooth glass facets: each reflects and
//! refracts like the smooth `dielectric`, and their spread of normals blurs both the
//! reflection and what is seen through the surface.
//!
//! **Reference.** B. Walter, S. R. Marschner, H. Li, K. E. Torrance, "Microfacet Models for
//! Refraction through Rough Surfaces", EGSR 2007. With i the incident (wi), o the outgoing
//! (wo) direction, eta_i, eta_o the indices on their sides and m the facet normal:
//!
//! 1. reflection half vector h_r = sign(i.n) (i + o) normalised (Eq. 13);
//! 2. generalized half vector of refraction h_t = -(eta_i i + eta_o o) normalised (Eq. 16),
//!    taken on the outside (+z) of the surface;
//! 3. reflection f_r = F(i.h_r) D(h_r) G(i, o, h_r) / (4 |i.n| |o.n|) (Eq. 20);
//! 4. refraction f_t = |i.h_t| |o.h_t| / (|i.n| |o.n|) eta_o^2 (1 - F(i.h_t)) D(h_t) G(i, o, h_t)
//!    / (eta_i (i.h_t) + eta_o (o.h_t))^2 (Eq. 21), the radiance form (o toward the camera);
//!    the importance form lacks its factor (eta_o / eta_i)^2 ([`TransportMode`]; E. Veach,
//!    PhD thesis, Stanford 1997, Eq. 5.7);
//! 5. G = G1(i, m) G1(o, m), Smith's separable form with each side's facing test (Eq. 23),
//!    G1 = 1 / (1 + Lambda) of GGX (Eqs. 33-34) or Beckmann (Eqs. 25-27);
//! 6. sampling: a facet normal m from the normals visible from wo (E. Heitz, "Sampling the
//!    GGX Distribution of Visible Normals", JCGT 7(4), 2018; Heitz and d'Eon 2014 for
//!    Beckmann), then reflection with probability F(o.m), refraction otherwise;
//!    pdf = D_wo(m) |dm/dwi| times that probability, with the Jacobians
//!    |dh_r/di| = 1 / (4 |i.h_r|) (Eq. 14) and |dh_t/di| = eta_i^2 |i.h_t| / (eta_i (i.h_t) +
//!    eta_o (o.h_t))^2 (Eq. 17).
//!
//! The frame's +z is the object's outside; wo.z < 0 is a path inside it. The surface loses
//! the light that real facets would scatter more than once (single scattering): measured
//! against the white furnace in docs/glass.md and the tests.
//!
//! | parameter | default | range | meaning |
//! |---|---|---|---|
//! | `alpha` | 0.1 | [0.001, 1] | roughness: GGX alpha / Beckmann RMS slope |
//! | `alpha_x`, `alpha_y` | 0 | [0, 1] | anisotropic roughness; 0 = use `alpha` |
//! | `distribution` | ggx | ggx, beckmann | D |
//! | `ior`, `ior_table`, `ior_file`, `ior_formula`, `ext_ior` | | | as `dielectric` |
//! | `absorption_color`, `absorption_distance` | white, 1 | | Beer-Lambert interior |
//!
//! **Deviations.** Walter's Eq. 21 is written for eta_i, eta_o of the two sides; a
//! relative index eta' = eta_i / eta_o is used here (the same value). In spectral mode the
//! index is read at the hero wavelength (see `dielectric`). Facets are one-sided: a facet
//! seen from behind by either direction contributes nothing (Walter's chi+ functions).
//!
//! ```toml
//! [[material]]
//! name = "frosted"
//! model = "rough_dielectric"
//! alpha = 0.2
//! ior = 1.5
//! ```

use crate::common;
use crate::fresnel;
use crate::microfacet::{Beckmann, Ggx, Ndf};
use crate::refractive_index::{Interface, INTERFACE};
use glam::{DVec2, DVec3};
use lustre_core::brdf::{
    Brdf, BrdfSample, Built, EvalContext, LobeFlags, ModelInfo, ParamError, ParamInfo, ParamSet,
};
use lustre_core::bsdf::{BsdfSample, TransportMode};
use lustre_core::math::{Vec2, Vec3};
use lustre_core::schema::{Choice, Float, Param};
use lustre_core::spectrum::Spectrum;
use std::sync::Arc;

#[derive(Clone, Debug)]
pub struct RoughDielectric {
    pub interface: Interface,
    pub ndf: Arc<dyn Ndf>,
}

/// The geometry of one (wo, wi) pair: the facet normal and the relative index across it.
struct Pair {
    wm: DVec3,
    reflect: bool,
    /// n on wi's side over n on wo's side (1 for reflection).
    etap: f64,
}

fn d3(v: Vec3) -> DVec3 {
    DVec3::new(v.x as f64, v.y as f64, v.z as f64)
}

/// w on the upper side, for Smith's Lambda (even in the direction's sign).
fn up(w: DVec3) -> DVec3 {
    if w.z < 0.0 {
        -w
    } else {
        w
    }
}

impl RoughDielectric {
    pub fn new(interface: Interface, ndf: Arc<dyn Ndf>) -> RoughDielectric {
        RoughDielectric { interface, ndf }
    }

    /// The facet normal joining wo and wi (Eqs. 1-2), None where no facet can (a direction
    /// in the plane, a back-facing facet, or wi = -wo at eta = 1).
    fn pair(wo: DVec3, wi: DVec3, eta: f64) -> Option<Pair> {
        let (co, ci) = (wo.z, wi.z);
        if co == 0.0 || ci == 0.0 {
            return None;
        }
        let reflect = co * ci > 0.0;
        let etap = if reflect {
            1.0
        } else if co > 0.0 {
            eta
        } else {
            1.0 / eta
        };
        let h = wi * etap + wo; // Eq. (1) / (2), up to sign and length
        if h.length_squared() < 1e-20 {
            return None;
        }
        let mut wm = h.normalize();
        if wm.z < 0.0 {
            wm = -wm;
        }
        // Walter's chi+: both directions on the facet's own side of their macro side.
        if wm.dot(wi) * ci <= 0.0 || wm.dot(wo) * co <= 0.0 {
            return None;
        }
        Some(Pair { wm, reflect, etap })
    }

    /// Eqs. (3)-(5) for a relative index `eta` (interior over exterior) in transport `mode`.
    pub fn eval_mode(&self, wo: Vec3, wi: Vec3, eta: f64, mode: TransportMode) -> f64 {
        let (wo, wi) = (d3(wo), d3(wi));
        let Some(Pair { wm, reflect, etap }) = Self::pair(wo, wi, eta) else {
            return 0.0;
        };
        let f = fresnel::dielectric(wo.dot(wm), eta);
        let g = self.ndf.g1(up(wo)) * self.ndf.g1(up(wi)); // Eq. (5)
        let d = self.ndf.d(wm);
        let (co, ci) = (wo.z.abs(), wi.z.abs());
        if reflect {
            return f * d * g / (4.0 * co * ci); // Eq. (3)
        }
        // Eq. (4) with eta_o / eta_i = 1 / etap: divide Walter's numerator and denominator
        // by eta_o^2.
        let denom = wi.dot(wm) + wo.dot(wm) / etap;
        let ft = (wi.dot(wm) * wo.dot(wm)).abs() / (co * ci) * (1.0 - f) * d * g / (denom * denom);
        match mode {
            TransportMode::Radiance => ft / (etap * etap),
            TransportMode::Importance => ft,
        }
    }

    /// The density of [`RoughDielectric::sample_at`]'s directions (Eq. 6).
    pub fn pdf_at(&self, wo: Vec3, wi: Vec3, eta: f64) -> f64 {
        let (wo, wi) = (d3(wo), d3(wi));
        let Some(Pair { wm, reflect, etap }) = Self::pair(wo, wi, eta) else {
            return 0.0;
        };
        let r = fresnel::dielectric(wo.dot(wm), eta);
        let pdf_wm = self.ndf.d_visible(up(wo), wm);
        if reflect {
            return pdf_wm / (4.0 * wo.dot(wm).abs()) * r; // Eq. (6), Walter Eq. 14
        }
        let denom = wi.dot(wm) + wo.dot(wm) / etap;
        let dwm_dwi = wi.dot(wm).abs() / (denom * denom); // Walter Eq. 17 over eta_o^2
        pdf_wm * dwm_dwi * (1.0 - r)
    }

    /// Eq. (6): a visible facet normal, then reflection or refraction through it by Fresnel.
    pub fn sample_at(&self, wo: Vec3, uc: f32, u: Vec2, eta: f64) -> Option<(Vec3, f32)> {
        let wo64 = d3(wo);
        if wo64.z == 0.0 || !wo.is_finite() {
            return None;
        }
        let wm = self
            .ndf
            .sample_wm(up(wo64), DVec2::new(u.x as f64, u.y as f64));
        let c = wo64.dot(wm);
        let r = fresnel::dielectric(c, eta);
        let refracted = (uc as f64) >= r;
        let (wi, etap) = if !refracted {
            (-wo64 + wm * (2.0 * c), 1.0)
        } else {
            let etap = if wo64.z > 0.0 { eta } else { 1.0 / eta };
            let n = if c >= 0.0 { wm } else { -wm };
            let cos_o = c.abs();
            let sin2_t = (1.0 - cos_o * cos_o).max(0.0) / (etap * etap);
            if sin2_t >= 1.0 {
                return None;
            }
            let cos_t = (1.0 - sin2_t).sqrt();
            (-wo64 / etap + n * (cos_o / etap - cos_t), etap)
        };
        let wi = Vec3::new(wi.x as f32, wi.y as f32, wi.z as f32).normalize_or_zero();
        // A reflection must stay on wo's side and a refraction cross: a facet can send the
        // direction past the macro surface, where no facet joins the pair (Walter's chi+).
        let crossed = wi.z * wo.z < 0.0;
        if wi == Vec3::ZERO || wi.z == 0.0 || crossed != refracted {
            return None;
        }
        Some((wi, etap as f32))
    }
}

impl Brdf for RoughDielectric {
    fn eval(&self, wo: Vec3, wi: Vec3, ctx: &EvalContext) -> Spectrum {
        let eta = self.interface.eta(ctx);
        Spectrum::splat(self.eval_mode(wo, wi, eta, TransportMode::Radiance) as f32)
    }

    fn pdf(&self, wo: Vec3, wi: Vec3, ctx: &EvalContext) -> f32 {
        self.pdf_at(wo, wi, self.interface.eta(ctx)) as f32
    }

    /// The two-number interface splits u.x: its leading bits choose the facet, its trailing
    /// ones (u.x 2^12 mod 1) the lobe. The tracer calls `sample_bsdf` with its own number.
    fn sample(&self, wo: Vec3, u: Vec2, ctx: &EvalContext) -> Option<BrdfSample> {
        let uc = (u.x * 4096.0).fract();
        self.sample_bsdf(wo, uc, u, ctx).map(common::without_eta)
    }

    fn sample_bsdf(&self, wo: Vec3, uc: f32, u: Vec2, ctx: &EvalContext) -> Option<BsdfSample> {
        let (wi, eta) = self.sample_at(wo, uc, u, self.interface.eta(ctx))?;
        let pdf = self.pdf(wo, wi, ctx);
        (pdf > 0.0 && pdf.is_finite()).then(|| BsdfSample {
            wi,
            f: self.eval(wo, wi, ctx),
            pdf,
            is_delta: false,
            eta,
        })
    }

    fn lobes(&self) -> LobeFlags {
        self.ndf.glossy_flags() | LobeFlags::TRANSMISSION
    }

    fn interior(&self, ctx: &EvalContext) -> Option<Spectrum> {
        self.interface.sigma_a(ctx)
    }

    fn dispersive(&self, ctx: &EvalContext) -> bool {
        self.interface.dispersive(ctx)
    }
}

const ALPHA: Param<Float> = Param::float(
    "alpha",
    0.001,
    1.0,
    0.1,
    "roughness (GGX alpha / Beckmann RMS slope); use `dielectric` for a smooth surface",
);
const ALPHA_X: Param<Float> = Param::float(
    "alpha_x",
    0.0,
    1.0,
    0.0,
    "roughness along the tangent (0 = use alpha)",
);
const ALPHA_Y: Param<Float> = Param::float(
    "alpha_y",
    0.0,
    1.0,
    0.0,
    "roughness along the bitangent (0 = use alpha)",
);
const DISTRIBUTION: Param<Choice> = Param::choice(
    "distribution",
    &["ggx", "beckmann"],
    "ggx",
    "microfacet normal distribution",
);
const I: [ParamInfo; 7] = INTERFACE.infos();
static PARAMS: &[ParamInfo] = &[
    ALPHA.info,
    ALPHA_X.info,
    ALPHA_Y.info,
    DISTRIBUTION.info,
    I[0],
    I[1],
    I[2],
    I[3],
    I[4],
    I[5],
    I[6],
];

pub static INFO: ModelInfo = ModelInfo {
    key: "rough_dielectric",
    title: "Rough dielectric (Walter et al. 2007)",
    citation:
        "B. Walter, S. R. Marschner, H. Li, K. E. Torrance, Microfacet Models for Refraction \
               through Rough Surfaces, Eurographics Symposium on Rendering 2007",
    summary: "Frosted glass: microfacet reflection and refraction with GGX or Beckmann facets",
    params: PARAMS,
    build,
};

fn build(p: &ParamSet) -> Result<Built, ParamError> {
    let interface = INTERFACE.read(p)?;
    if interface.interior.is_constant() && (interface.eta_at(550.0) - 1.0).abs() < 1e-3 {
        return Err(ParamError::new(
            INTERFACE.ior.info.name,
            "the interior and exterior indices are equal: the surface would not bend light \
             (refraction through rough facets is undefined at eta = 1); change ior or ext_ior",
        ));
    }
    let alpha = ALPHA.read(p);
    let pick = |handle: &Param<Float>| {
        let v = handle.read(p);
        if v > 0.0 {
            v
        } else {
            alpha
        }
    };
    let (ax, ay) = (pick(&ALPHA_X).max(1e-3), pick(&ALPHA_Y).max(1e-3));
    let ndf: Arc<dyn Ndf> = match DISTRIBUTION.read(p) {
        "beckmann" => Arc::new(Beckmann::new(ax, ay)),
        _ => Arc::new(Ggx::new(ax, ay)),
    };
    Ok(Built::new(RoughDielectric::new(interface, ndf)))
}
