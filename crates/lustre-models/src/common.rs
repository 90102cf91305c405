//! Small helpers the model files share (kept here so each model file stays about its model).

use crate::microfacet::{d3, MicrofacetLobe};
use glam::DVec3;
use lustre_core::brdf::{Brdf, BrdfSample, EvalContext};
use lustre_core::bsdf::BsdfSample;
use lustre_core::math::{Vec2, Vec3};
use lustre_core::sampling;
use lustre_core::spectrum::{Rgb, Spectrum};

/// Largest u below 1 in f32.
pub const ONE_MINUS_EPS: f32 = 0.999_999_94;

/// Split a uniform sample between two strategies chosen with probability `p` and `1 - p`,
/// returning which one and the first coordinate stretched back to [0, 1).
#[inline]
pub fn pick(u: Vec2, p: f32) -> (bool, Vec2) {
    if u.x < p {
        (true, Vec2::new((u.x / p).min(ONE_MINUS_EPS), u.y))
    } else {
        (
            false,
            Vec2::new(((u.x - p) / (1.0 - p)).clamp(0.0, ONE_MINUS_EPS), u.y),
        )
    }
}

/// Mean of an RGB triple (a lobe's weight when choosing which lobe to sample).
#[inline]
pub fn mean(c: Rgb) -> f32 {
    (c.0[0] + c.0[1] + c.0[2]) / 3.0
}

/// Density, per solid angle of `wi`, of reflecting `wo` about a half vector drawn from an
/// isotropic Beckmann D(h) cos(theta_h) with RMS slope `m`: D(h) cos(theta_h) / (4 wo.h).
/// The proposal two models sample their glossy lobe with (HTSG, measured tables).
pub fn beckmann_reflection_pdf(m: f64, wo: Vec3, wi: Vec3) -> f64 {
    let h = wo + wi;
    let len = h.length();
    if !(len > 1e-7) {
        return 0.0;
    }
    let h = h / len;
    let c = wo.dot(h) as f64;
    let cz = h.z as f64;
    if c <= 0.0 || cz <= 0.0 {
        return 0.0;
    }
    let tan2 = (1.0 - cz * cz).max(0.0) / (cz * cz);
    let pdf_h = (-tan2 / (m * m)).exp() / (std::f64::consts::PI * m * m * cz * cz * cz);
    pdf_h / (4.0 * c)
}

/// Reflect `wo` about a half vector drawn from the isotropic Beckmann D(h) cos(theta_h) of
/// RMS slope `m` (the sampler whose density is [`beckmann_reflection_pdf`]); `u1`, `u2` are
/// uniform in [0, 1). None when the reflected direction would leave through the facet.
pub fn sample_beckmann_reflection(m: f64, wo: Vec3, u1: f64, u2: f64) -> Option<Vec3> {
    let tan2 = -m * m * (1.0 - u1.min(1.0 - 1e-12)).ln();
    let cz = 1.0 / (1.0 + tan2).sqrt();
    let sz = (1.0 - cz * cz).max(0.0).sqrt();
    let phi = 2.0 * std::f64::consts::PI * u2;
    let h = Vec3::new((sz * phi.cos()) as f32, (sz * phi.sin()) as f32, cz as f32);
    let c = wo.dot(h);
    (c > 0.0).then(|| (2.0 * c * h - wo).normalize())
}

/// A sample of `model` from the mixture whose density is [`half_vector_or_cosine_pdf`]: with
/// probability `p_glossy`, wo reflected about the half vector that `sample_h` draws from the
/// stretched uniform sample (given as cos theta_h and (sin phi_h, cos phi_h)); otherwise the
/// cosine-weighted hemisphere. The sampler of Ward and Ashikhmin-Shirley; None from below
/// the surface.
pub fn sample_half_vector_or_cosine(
    model: &impl Brdf,
    wo: Vec3,
    u: Vec2,
    p_glossy: f32,
    sample_h: impl FnOnce(Vec2) -> (f64, (f64, f64)),
    ctx: &EvalContext,
) -> Option<BrdfSample> {
    if wo.z <= 0.0 {
        return None;
    }
    let (glossy, u) = pick(u, p_glossy);
    let wi = if glossy {
        let (cos_theta_h, phi_h) = sample_h(u);
        reflect_about_half_vector(wo, cos_theta_h, phi_h)
    } else {
        sampling::cosine_hemisphere(u)
    };
    BrdfSample::at(model, wo, wi, ctx)
}

/// `wo` reflected about the half vector at polar angle theta_h (given by its cosine) and
/// azimuth phi (given by its sine and cosine).
fn reflect_about_half_vector(wo: Vec3, cos_theta_h: f64, (sin_phi, cos_phi): (f64, f64)) -> Vec3 {
    let sin_theta_h = (1.0 - cos_theta_h * cos_theta_h).max(0.0).sqrt();
    let h = DVec3::new(sin_theta_h * cos_phi, sin_theta_h * sin_phi, cos_theta_h);
    let o = wo.as_dvec3();
    (2.0 * o.dot(h) * h - o).as_vec3()
}

/// The density per solid angle of wi of the mixture that reflects wo about a half vector
/// drawn with density `pdf_h` (per solid angle of h) with probability `p_glossy`, and
/// otherwise samples the cosine-weighted hemisphere: p pdf_h(h) / (4 wo.h) + (1 - p) cos
/// theta_i / pi, with the half-vector Jacobian of Eq. (M3). 0 below the surface.
pub fn half_vector_or_cosine_pdf(
    wo: Vec3,
    wi: Vec3,
    p_glossy: f32,
    pdf_h: impl Fn(DVec3) -> f64,
) -> f32 {
    if wo.z <= 0.0 || wi.z <= 0.0 {
        return 0.0;
    }
    let ps = p_glossy as f64;
    let (o, i) = (wo.as_dvec3(), wi.as_dvec3());
    let h = (o + i).normalize();
    let c = o.dot(h);
    let glossy = if c > 0.0 { pdf_h(h) / (4.0 * c) } else { 0.0 };
    (ps * glossy + (1.0 - ps) * cosine_pdf(i.z)) as f32
}

/// The cosine-weighted hemisphere density.
#[inline]
pub fn cosine_pdf(cos: f64) -> f64 {
    sampling::cosine_hemisphere_pdf(cos as f32) as f64
}

#[inline]
pub fn splat(v: f64) -> Spectrum {
    Spectrum::splat(v as f32)
}

/// A sample of `model` from the mixture of its microfacet lobe, chosen with probability
/// `p_lobe`, and the cosine-weighted hemisphere (the sampler of the glossy-plus-diffuse
/// models); None from below the surface or when the lobe's sample falls below it.
pub fn sample_lobe_or_cosine(
    model: &impl Brdf,
    lobe: &MicrofacetLobe,
    wo: Vec3,
    u: Vec2,
    p_lobe: f32,
    ctx: &EvalContext,
) -> Option<BrdfSample> {
    if wo.z <= 0.0 {
        return None;
    }
    let (from_lobe, u) = pick(u, p_lobe);
    let wi = if from_lobe {
        lobe.sample(d3(wo), u.as_dvec2())?.0.as_vec3()
    } else {
        sampling::cosine_hemisphere(u)
    };
    BrdfSample::at(model, wo, wi, ctx)
}

/// The density of [`sample_lobe_or_cosine`] per unit solid angle (0 below the surface).
pub fn lobe_or_cosine_pdf(lobe: &MicrofacetLobe, wo: Vec3, wi: Vec3, p_lobe: f32) -> f32 {
    if wo.z <= 0.0 || wi.z <= 0.0 {
        return 0.0;
    }
    let ps = p_lobe as f64;
    (ps * lobe.pdf(d3(wo), d3(wi)) + (1.0 - ps) * cosine_pdf(wi.z as f64)) as f32
}

/// A transmission model's sample through the reflection interface, which has no crossed
/// index to report.
pub fn without_eta(s: BsdfSample) -> BrdfSample {
    BrdfSample {
        wi: s.wi,
        f: s.f,
        pdf: s.pdf,
        is_delta: s.is_delta,
    }
}
