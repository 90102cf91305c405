//! GGX / Trowbridge-Reitz distribution, isotropic and anisotropic, with Heitz's exact
//! visible-normal sampler.
//!
//! * D(m) = 1 / (pi a_x a_y cos^4 theta_m (1 + tan^2 theta_m (cos^2 phi_m / a_x^2 +
//!   sin^2 phi_m / a_y^2))^2) — T. S. Trowbridge and K. P. Reitz, *JOSA* 65(5), 1975;
//!   B. Walter et al., "Microfacet Models for Refraction through Rough Surfaces", EGSR 2007,
//!   Eq. (33) (isotropic); anisotropic form E. Heitz, "Understanding the Masking-Shadowing
//!   Function in Microfacet-Based BRDFs", *JCGT* 3(2), 2014.
//!   In Cartesian form: D = 1 / (pi a_x a_y (x^2/a_x^2 + y^2/a_y^2 + z^2)^2).        (G1)
//! * Smith Lambda(w) = (-1 + sqrt(1 + a^2 tan^2 theta)) / 2 with the projected roughness
//!   a^2 = cos^2 phi a_x^2 + sin^2 phi a_y^2 (Heitz 2014, stretch invariance); hence
//!   G1 = 2 / (1 + sqrt(1 + a^2 tan^2 theta)) (Walter et al. 2007, Eq. 34).         (G2)
//! * Visible normals: E. Heitz, "Sampling the GGX Distribution of Visible Normals", *JCGT*
//!   7(4), 2018, Listing 1: stretch wo to the a = 1 configuration, sample the projected
//!   hemisphere (a disk warped toward the visible half), unstretch.                  (G3)

use super::Ndf;
use glam::{DVec2, DVec3};
use std::f64::consts::PI;

#[derive(Clone, Debug)]
pub struct Ggx {
    pub alpha_x: f64,
    pub alpha_y: f64,
}

impl Ggx {
    pub fn new(alpha_x: f64, alpha_y: f64) -> Ggx {
        Ggx {
            alpha_x: alpha_x.max(super::MIN_ALPHA),
            alpha_y: alpha_y.max(super::MIN_ALPHA),
        }
    }
}

impl Ndf for Ggx {
    fn set_alphas(&mut self, alpha_x: f64, alpha_y: f64) -> bool {
        *self = Ggx::new(alpha_x, alpha_y);
        true
    }
    fn d(&self, m: DVec3) -> f64 {
        if m.z <= 0.0 {
            return 0.0;
        }
        let (ax, ay) = (self.alpha_x, self.alpha_y);
        let s = m.x * m.x / (ax * ax) + m.y * m.y / (ay * ay) + m.z * m.z;
        1.0 / (PI * ax * ay * s * s) // Eq. (G1)
    }

    fn lambda(&self, w: DVec3) -> f64 {
        let z2 = w.z * w.z;
        if z2 <= 0.0 {
            return f64::INFINITY;
        }
        let a2_tan2 = (self.alpha_x * self.alpha_x * w.x * w.x
            + self.alpha_y * self.alpha_y * w.y * w.y)
            / z2;
        0.5 * (-1.0 + (1.0 + a2_tan2).sqrt()) // Eq. (G2)
    }

    fn sample_wm(&self, wo: DVec3, u: DVec2) -> DVec3 {
        // Eq. (G3): stretch.
        let vh = DVec3::new(self.alpha_x * wo.x, self.alpha_y * wo.y, wo.z).normalize();
        // An orthonormal basis around vh (t1 horizontal).
        let lensq = vh.x * vh.x + vh.y * vh.y;
        let t1 = if lensq > 0.0 {
            DVec3::new(-vh.y, vh.x, 0.0) / lensq.sqrt()
        } else {
            DVec3::X
        };
        let t2 = vh.cross(t1);
        // Uniform point on the unit disk, the half facing away from vh squeezed by (1 + vh.z)/2.
        let r = u.x.sqrt();
        let phi = 2.0 * PI * u.y;
        let p1 = r * phi.cos();
        let mut p2 = r * phi.sin();
        let s = 0.5 * (1.0 + vh.z);
        p2 = (1.0 - s) * (1.0 - p1 * p1).max(0.0).sqrt() + s * p2;
        // Reproject onto the hemisphere around vh, then unstretch.
        let nh = p1 * t1 + p2 * t2 + (1.0 - p1 * p1 - p2 * p2).max(0.0).sqrt() * vh;
        DVec3::new(self.alpha_x * nh.x, self.alpha_y * nh.y, nh.z.max(1e-9)).normalize()
    }

    fn pdf_wm(&self, wo: DVec3, wm: DVec3) -> f64 {
        self.d_visible(wo, wm)
    }

    fn alpha(&self) -> (f64, f64) {
        (self.alpha_x, self.alpha_y)
    }
}
