//! # Microfacet theory — distributions of facet normals and their shadowing
//!
//! A rough surface is a field of tiny mirrors. Reflection from wo to wi can only happen on
//! facets whose normal is the half vector h = (wo + wi)/|wo + wi|; how many there are is the
//! *normal distribution* D(h); how many of those are both lit and seen is the
//! *shadowing-masking* G(wo, wi); how much each reflects is the Fresnel term F. Together
//! (B. Walter, S. R. Marschner, H. Li, K. E. Torrance, "Microfacet Models for Refraction
//! through Rough Surfaces", EGSR 2007, Eq. 20):
//!
//! ```text
//! f_r(wo, wi) = F(wo . h) D(h) G(wo, wi) / (4 cos theta_o cos theta_i)            (M1)
//! ```
//!
//! where D is a density of facet normals normalised so that the projected facet area is the
//! macro-surface's: int D(m) cos theta_m dm = 1 (M2). The 4 is the Jacobian of the half-vector
//! map, dh/dwi = 1/(4 |wi . h|) (M3).
//!
//! **Distributions** (each in its own file, each a [`Ndf`]): [`ggx::Ggx`] (Trowbridge-Reitz),
//! [`beckmann::Beckmann`], [`gaussian::Gaussian`] (Torrance-Sparrow's Gaussian in the slope
//! angle). All three are isotropic or anisotropic (alpha_x along the tangent x, alpha_y
//! along y).
//!
//! **Shadowing-masking** ([`Shadowing`]):
//! * Cook and Torrance's V-cavity G = min(1, 2 (n.h)(n.wo)/(wo.h), 2 (n.h)(n.wi)/(wo.h))
//!   (Cook and Torrance 1982, the geometrical attenuation factor, after J. F. Blinn 1977 and
//!   Torrance and Sparrow 1967) (M4);
//! * Smith's G1(w) = 1/(1 + Lambda(w)) with each distribution's Lambda (Smith 1967; Heitz 2014),
//!   height-correlated G2 = 1/(1 + Lambda(wo) + Lambda(wi)) (Heitz 2014) (M5), or
//!   the separable G1(wo) G1(wi) (Heitz 2014) (M6).
//!
//! **Sampling.** Visible normals D_wo(m) = G1(wo) max(0, wo.m) D(m)/cos theta_o (Heitz 2014,
//! the distribution of visible normals) (M7) for GGX (Heitz 2018) and Beckmann (Heitz and d'Eon 2014 / Jakob 2014); plain
//! D(m) cos theta_m for the Gaussian, where no visible-normal sampler exists. Either way
//! pdf(wi) = pdf(m)/(4 wo.m) (M3).
//!
//! All arithmetic is in f64; models convert at their interface.

pub mod beckmann;
pub mod gaussian;
pub mod ggx;

pub use beckmann::Beckmann;
pub use gaussian::Gaussian;
pub use ggx::Ggx;

use glam::{DVec2, DVec3};
use lustre_core::brdf::LobeFlags;
use std::fmt::Debug;
use std::sync::Arc;

/// Roughness is clamped to at least this: below it the lobes are narrower than f32 directions
/// can resolve. Models treat roughness 0 as a smooth (delta) surface before they get here.
pub const MIN_ALPHA: f64 = 1e-4;

/// A microfacet normal distribution, in the local frame (z = macro normal).
pub trait Ndf: Send + Sync + Debug {
    /// The density of facet normals D(m), Eq. (M2)-normalised; zero below the horizon.
    fn d(&self, m: DVec3) -> f64;
    /// Smith's Lambda(w), w with w.z > 0.
    fn lambda(&self, w: DVec3) -> f64;
    /// A facet normal for the outgoing direction wo and a uniform 2D sample.
    fn sample_wm(&self, wo: DVec3, u: DVec2) -> DVec3;
    /// The density `sample_wm` draws m with, per unit solid angle.
    fn pdf_wm(&self, wo: DVec3, wm: DVec3) -> f64;
    /// (alpha_x, alpha_y).
    fn alpha(&self) -> (f64, f64);
    /// Become the distribution of this kind with these roughnesses, exactly as
    /// [`distribution`] makes it, in place; false when the kind cannot (the caller then
    /// makes a new one).
    fn set_alphas(&mut self, _alpha_x: f64, _alpha_y: f64) -> bool {
        false
    }
    /// The lobe flags of a reflection or transmission lobe drawn from this distribution:
    /// glossy, and anisotropic when alpha_x and alpha_y differ.
    fn glossy_flags(&self) -> LobeFlags {
        let (ax, ay) = self.alpha();
        if ax != ay {
            LobeFlags::GLOSSY | LobeFlags::ANISOTROPIC
        } else {
            LobeFlags::GLOSSY
        }
    }
    /// True when `sample_wm` samples visible normals, Eq. (M7).
    fn samples_visible_normals(&self) -> bool {
        true
    }

    /// Smith's masking G1(w) = 1/(1 + Lambda(w)), Eq. (M5).
    fn g1(&self, w: DVec3) -> f64 {
        if w.z <= 0.0 {
            return 0.0;
        }
        1.0 / (1.0 + self.lambda(w))
    }

    /// The distribution of normals visible from wo, Eq. (M7).
    fn d_visible(&self, wo: DVec3, m: DVec3) -> f64 {
        let c = wo.dot(m);
        if wo.z <= 0.0 || c <= 0.0 {
            return 0.0;
        }
        self.g1(wo) * c * self.d(m) / wo.z
    }
}

/// The distribution names scene files use, in the order of the `distribution` choice.
pub const DISTRIBUTIONS: &[&str] = &["ggx", "beckmann", "gaussian"];

/// Build a distribution by name. Unknown names are refused by the parameter list before this.
pub fn distribution(name: &str, alpha_x: f64, alpha_y: f64) -> Arc<dyn Ndf> {
    match name {
        "beckmann" => Arc::new(Beckmann::new(alpha_x, alpha_y)),
        "gaussian" => Arc::new(Gaussian::new(alpha_x, alpha_y)),
        _ => Arc::new(Ggx::new(alpha_x, alpha_y)),
    }
}

/// Which shadowing-masking term a microfacet lobe uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shadowing {
    /// Smith, height-correlated, Eq. (M5).
    Smith,
    /// Smith, separable G1 G1, Eq. (M6).
    SmithSeparable,
    /// Cook-Torrance's V-cavity, Eq. (M4).
    VCavity,
    /// G = 1 (no shadowing: the albedo can exceed 1 at grazing angles).
    None,
}

/// The names scene files use for [`Shadowing`].
pub const SHADOWINGS: &[&str] = &["smith", "smith_separable", "vcavity", "none"];

impl Shadowing {
    pub fn parse(s: &str) -> Shadowing {
        match s {
            "smith_separable" => Shadowing::SmithSeparable,
            "vcavity" => Shadowing::VCavity,
            "none" => Shadowing::None,
            _ => Shadowing::Smith,
        }
    }
}

/// Cook and Torrance's V-cavity G, Eq. (M4). wo, wi above the surface, m their half vector.
pub fn g_vcavity(wo: DVec3, wi: DVec3, m: DVec3) -> f64 {
    let c = wo.dot(m);
    if c <= 0.0 || m.z <= 0.0 {
        return 0.0;
    }
    let a = 2.0 * m.z * wo.z / c; // Eq. (M4)
    let b = 2.0 * m.z * wi.z / c; // Eq. (M4)
    1f64.min(a).min(b)
}

/// A microfacet reflection lobe without its Fresnel term: D G / (4 cos cos), its sampler and
/// its pdf. The models multiply in their own F.
#[derive(Clone, Debug)]
pub struct MicrofacetLobe {
    pub ndf: Arc<dyn Ndf>,
    pub shadowing: Shadowing,
}

impl MicrofacetLobe {
    pub fn new(ndf: Arc<dyn Ndf>, shadowing: Shadowing) -> MicrofacetLobe {
        MicrofacetLobe { ndf, shadowing }
    }

    /// The shadowing-masking term for a reflection pair with half vector m.
    pub fn g(&self, wo: DVec3, wi: DVec3, m: DVec3) -> f64 {
        shadowing_of(&*self.ndf, self.shadowing, wo, wi, m)
    }

    /// D(h) G / (4 cos theta_o cos theta_i) and the half vector h, Eq. (M1) without F.
    /// None when either direction is below the surface.
    pub fn eval(&self, wo: DVec3, wi: DVec3) -> Option<(f64, DVec3)> {
        lobe_eval(&*self.ndf, self.shadowing, wo, wi)
    }

    /// A reflected direction and its facet normal, or None when the sample leaves the
    /// upper hemisphere (its probability is then simply lost, and `pdf` stays exact).
    pub fn sample(&self, wo: DVec3, u: DVec2) -> Option<(DVec3, DVec3)> {
        if wo.z <= 0.0 {
            return None;
        }
        let m = self.ndf.sample_wm(wo, u);
        let c = wo.dot(m);
        if !(c > 0.0) {
            return None;
        }
        let wi = 2.0 * c * m - wo;
        if wi.z <= 0.0 {
            return None;
        }
        Some((wi.normalize(), m))
    }

    /// pdf(wi) = pdf(m) / (4 wo . m), Eq. (M3).
    pub fn pdf(&self, wo: DVec3, wi: DVec3) -> f64 {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return 0.0;
        }
        let h = wo + wi;
        let len = h.length();
        if !(len > 1e-12) {
            return 0.0;
        }
        let m = h / len;
        let c = wo.dot(m);
        if c <= 0.0 {
            return 0.0;
        }
        self.ndf.pdf_wm(wo, m) / (4.0 * c) // Eq. (M3)
    }
}

/// [`MicrofacetLobe::g`] for a distribution of any type (a model's own, or one made on the
/// stack for a textured roughness): the same operations whichever it is.
#[inline]
pub fn shadowing_of<N: Ndf + ?Sized>(
    ndf: &N,
    shadowing: Shadowing,
    wo: DVec3,
    wi: DVec3,
    m: DVec3,
) -> f64 {
    match shadowing {
        Shadowing::Smith => 1.0 / (1.0 + ndf.lambda(wo) + ndf.lambda(wi)), // Eq. (M5)
        Shadowing::SmithSeparable => ndf.g1(wo) * ndf.g1(wi),              // Eq. (M6)
        Shadowing::VCavity => g_vcavity(wo, wi, m),
        Shadowing::None => 1.0,
    }
}

/// [`MicrofacetLobe::eval`] for a distribution of any type, as [`shadowing_of`].
#[inline]
pub fn lobe_eval<N: Ndf + ?Sized>(
    ndf: &N,
    shadowing: Shadowing,
    wo: DVec3,
    wi: DVec3,
) -> Option<(f64, DVec3)> {
    if wo.z <= 0.0 || wi.z <= 0.0 {
        return None;
    }
    let h = wo + wi;
    let len = h.length();
    if !(len > 1e-12) {
        return None;
    }
    let m = h / len;
    let d = ndf.d(m);
    if d == 0.0 {
        return Some((0.0, m));
    }
    let g = shadowing_of(ndf, shadowing, wo, wi, m);
    Some((d * g / (4.0 * wo.z * wi.z), m)) // Eq. (M1)
}

/// f32 local direction to f64.
#[inline]
pub fn d3(v: glam::Vec3) -> DVec3 {
    v.as_dvec3()
}

#[cfg(test)]
mod tests;
