//! Transmission: what a model that refracts adds to the [`Brdf`](crate::brdf::Brdf) interface.
//!
//! A reflection model sees both directions in the upper hemisphere (z > 0 in the shading
//! frame) and returns zero elsewhere. A model whose [`LobeFlags`](crate::brdf::LobeFlags)
//! contain `TRANSMISSION` is defined over the whole sphere instead: the frame's +z side is the
//! surface's *outside* (the side its geometric normal points to), a direction with z < 0 lies
//! inside, and `eval`/`pdf` answer for every pair (wo, wi). `wo.z < 0` means the path arrived
//! from inside the object.
//!
//! Sampling such a model goes through [`Brdf::sample_bsdf`](crate::brdf::Brdf::sample_bsdf),
//! which takes a third uniform number (the choice between reflection and refraction needs
//! one besides the two of the microfacet sampler, as in pbrt-v4 and Mitsuba 3) and returns a
//! [`BsdfSample`]: the direction, f, pdf, whether it came from a delta lobe, and the relative
//! index `eta` of the boundary it crossed.
//!
//! **Radiance, not importance.** Lustre's tracers carry radiance from the camera. Radiance
//! crossing an interface from index n_i into n_t scales by (n_t / n_i)^2 (Veach 1997, thesis,
//! Sec. 5.2, Eq. 5.7: the BTDF of radiance is not symmetric, f_t(wi -> wo) / n_o^2 =
//! f_t(wo -> wi) / n_i^2), importance does not. So `eval` and `sample_bsdf` return the
//! radiance BTDF; the models offer the importance one through their own
//! [`TransportMode`]-taking functions for tests and for a future light tracer.

use crate::math::Vec3;
use crate::spectrum::Spectrum;

/// Which quantity a path carries across an interface (Veach 1997, Sec. 5.2).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TransportMode {
    /// Radiance from the camera: the BTDF carries the 1 / eta^2 of the interface.
    Radiance,
    /// Importance from the lights: no eta^2 factor.
    Importance,
}

/// A direction drawn from a model that may transmit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BsdfSample {
    /// Incident direction, local frame; below the surface (z < 0) when `wo` is above it and
    /// the sample refracted (and the reverse).
    pub wi: Vec3,
    /// The bare f(wo, wi) (radiance BSDF). For a delta lobe its weight over |cos theta_i|.
    pub f: Spectrum,
    /// Density per unit solid angle, or the discrete probability of a delta lobe.
    pub pdf: f32,
    /// True when the sample came from a Dirac delta lobe.
    pub is_delta: bool,
    /// The relative index across the boundary the sample crossed: n on wi's side over n on
    /// wo's side (1 for a reflection, and for a thin sheet that does not bend light).
    pub eta: f32,
}

impl BsdfSample {
    /// True when wi and wo lie on opposite sides of the surface.
    pub fn is_transmission(&self, wo: Vec3) -> bool {
        wo.z * self.wi.z < 0.0
    }
}

impl From<crate::brdf::BrdfSample> for BsdfSample {
    fn from(s: crate::brdf::BrdfSample) -> BsdfSample {
        BsdfSample {
            wi: s.wi,
            f: s.f,
            pdf: s.pdf,
            is_delta: s.is_delta,
            eta: 1.0,
        }
    }
}

/// Snell's law in the local frame: the direction `wo` refracts into across the plane z = 0,
/// for the relative index `eta` = n on the far side over n on wo's side. None under total
/// internal reflection. Both directions point away from the surface.
pub fn refract(wo: Vec3, eta: f32) -> Option<Vec3> {
    let n = if wo.z >= 0.0 { Vec3::Z } else { -Vec3::Z };
    let cos_o = wo.z.abs();
    let sin2_o = (1.0 - cos_o * cos_o).max(0.0);
    let sin2_t = sin2_o / (eta * eta);
    if sin2_t >= 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    Some((-wo / eta + n * (cos_o / eta - cos_t)).normalize())
}

/// The Beer-Lambert absorption coefficient (per scene unit) of a medium through which light
/// keeps the fraction `color` after travelling `distance` scene units: sigma_a = -ln(c) / d,
/// lane by lane (T(d) = exp(-sigma_a d), A. Beer 1852). A lane of 0 is clamped to 1e-6
/// (nearly opaque, still finite).
pub fn absorption_from_transmittance(color: Spectrum, distance: f32) -> Spectrum {
    color.map(|c| -c.clamp(1e-6, 1.0).ln() / distance.max(1e-12))
}

/// exp(-sigma_a t): what a segment of length `t` inside a medium transmits.
pub fn beer_lambert(sigma_a: Spectrum, t: f32) -> Spectrum {
    (sigma_a * -t.max(0.0)).exp()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refraction_obeys_snells_law_and_the_reverse_path() {
        for deg in [0.0f32, 10.0, 30.0, 60.0, 85.0] {
            let t = deg.to_radians();
            let wo = Vec3::new(t.sin(), 0.0, t.cos());
            let wi = refract(wo, 1.5).unwrap();
            let sin_t = (wi.x * wi.x + wi.y * wi.y).sqrt();
            assert!((t.sin() - 1.5 * sin_t).abs() < 1e-5);
            assert!(wi.z < 0.0 && wi.x <= 0.0);
            let back = refract(wi, 1.0 / 1.5).unwrap();
            assert!((back - wo).length() < 1e-5, "{back} vs {wo}");
        }
        // From inside glass beyond the critical angle asin(1/1.5) = 41.8 degrees: none.
        let t = 42.0f32.to_radians();
        assert!(refract(Vec3::new(t.sin(), 0.0, -t.cos()), 1.0 / 1.5).is_none());
        let t = 41.5f32.to_radians();
        assert!(refract(Vec3::new(t.sin(), 0.0, -t.cos()), 1.0 / 1.5).is_some());
    }

    #[test]
    fn beer_lambert_gives_back_the_colour_at_its_distance() {
        let c = Spectrum([0.8, 0.5, 0.2, 1.0]);
        let sigma = absorption_from_transmittance(c, 2.0);
        let t = beer_lambert(sigma, 2.0);
        for i in 0..4 {
            assert!((t[i] - c[i]).abs() < 1e-6);
        }
        let t4 = beer_lambert(sigma, 4.0);
        assert!((t4[1] - 0.25).abs() < 1e-6);
    }
}
