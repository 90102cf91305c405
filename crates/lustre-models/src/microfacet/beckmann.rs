//! Beckmann distribution, isotropic and anisotropic, with visible-normal sampling.
//!
//! * D(m) = exp(-tan^2 theta_m (cos^2 phi_m / a_x^2 + sin^2 phi_m / a_y^2)) /
//!   (pi a_x a_y cos^4 theta_m) — P. Beckmann and A. Spizzichino, *The Scattering of
//!   Electromagnetic Waves from Rough Surfaces*, 1963; normalised form Walter et al. 2007,
//!   Eq. (25); anisotropic form as in Heitz 2014. a is the RMS slope (of the slope vector's
//!   length; each axis has RMS slope a/sqrt 2).                                    (B1)
//! * Smith Lambda(w) = (erf(nu) - 1)/2 + exp(-nu^2)/(2 nu sqrt(pi)), nu = 1/(a tan theta),
//!   a the projected roughness sqrt(cos^2 phi a_x^2 + sin^2 phi a_y^2) (Heitz 2014;
//!   Walter et al. 2007, Eq. 27 gives G1 = 1/(1 + Lambda) and a rational fit).      (B2)
//! * Visible normals: the stretched a = 1 configuration (E. Heitz and E. d'Eon, "Importance
//!   Sampling Microfacet-Based BSDFs using the Distribution of Visible Normals", EGSR 2014,
//!   Sec. 4) with W. Jakob's improved inversion of the slope marginal ("An Improved Visible
//!   Normal Sampling Routine for the Beckmann Distribution", tech. note, 2014): in b = erf(x)
//!   the marginal CDF is (1 + b + tan theta exp(-erfinv(b)^2)/sqrt(pi)) divided by
//!   (1 + erf(cot theta) + tan theta exp(-cot^2 theta)/sqrt(pi)), solved by safeguarded Newton iteration; the
//!   other slope is an independent standard Gaussian.                               (B3)

use super::Ndf;
use crate::special::{erf, erf_inv, erfc};
use glam::{DVec2, DVec3};
use std::f64::consts::PI;

#[derive(Clone, Debug)]
pub struct Beckmann {
    pub alpha_x: f64,
    pub alpha_y: f64,
}

impl Beckmann {
    pub fn new(alpha_x: f64, alpha_y: f64) -> Beckmann {
        Beckmann {
            alpha_x: alpha_x.max(super::MIN_ALPHA),
            alpha_y: alpha_y.max(super::MIN_ALPHA),
        }
    }
}

/// Smith's Lambda for the a = 1 Beckmann distribution in terms of nu = cot theta / a.
pub fn lambda_of_nu(nu: f64) -> f64 {
    if nu <= 0.0 {
        return f64::INFINITY;
    }
    -0.5 * erfc(nu) + (-nu * nu).exp() / (2.0 * nu * PI.sqrt()) // Eq. (B2)
}

/// Eq. (B3): slopes of visible normals of the a = 1 distribution for a direction in the
/// x-z plane at cos theta = `cos_theta`.
fn sample_slopes_unit(cos_theta: f64, u: DVec2) -> (f64, f64) {
    if cos_theta > 0.999_999 {
        // Normal incidence: the visible distribution is the distribution of slopes itself.
        let r = (-(1.0 - u.x).max(1e-300).ln()).sqrt();
        let phi = 2.0 * PI * u.y;
        return (r * phi.cos(), r * phi.sin());
    }
    let sin_theta = (1.0 - cos_theta * cos_theta).max(0.0).sqrt();
    let tan_theta = sin_theta / cos_theta;
    let cot_theta = cos_theta / sin_theta;
    let inv_sqrt_pi = 1.0 / PI.sqrt();
    let target = u.x.clamp(1e-9, 1.0 - 1e-9);
    let (mut lo, mut hi) = (-1.0, erf(cot_theta));
    let norm = 1.0 / (1.0 + hi + inv_sqrt_pi * tan_theta * (-cot_theta * cot_theta).exp());
    // Jakob's initial guess (a fit of the inverse CDF in theta).
    let theta = cos_theta.acos();
    let fit = 1.0 + theta * (-0.876 + theta * (0.4265 - 0.0594 * theta));
    let mut b = hi - (1.0 + hi) * (1.0 - target).powf(fit);
    for _ in 0..40 {
        if !(b >= lo && b <= hi) {
            b = 0.5 * (lo + hi);
        }
        let x = erf_inv(b);
        let value = norm * (1.0 + b + inv_sqrt_pi * tan_theta * (-x * x).exp()) - target;
        if value.abs() < 1e-11 {
            break;
        }
        if value > 0.0 {
            hi = b;
        } else {
            lo = b;
        }
        let derivative = norm * (1.0 - x * tan_theta);
        b -= value / derivative;
    }
    let slope_x = erf_inv(b.clamp(-1.0 + 1e-15, 1.0 - 1e-15));
    let slope_y = erf_inv((2.0 * u.y - 1.0).clamp(-1.0 + 1e-15, 1.0 - 1e-15));
    (slope_x, slope_y)
}

impl Ndf for Beckmann {
    fn set_alphas(&mut self, alpha_x: f64, alpha_y: f64) -> bool {
        *self = Beckmann::new(alpha_x, alpha_y);
        true
    }
    fn d(&self, m: DVec3) -> f64 {
        if m.z <= 0.0 {
            return 0.0;
        }
        let (ax, ay) = (self.alpha_x, self.alpha_y);
        let z2 = m.z * m.z;
        let e = (m.x * m.x / (ax * ax) + m.y * m.y / (ay * ay)) / z2;
        (-e).exp() / (PI * ax * ay * z2 * z2) // Eq. (B1)
    }

    fn lambda(&self, w: DVec3) -> f64 {
        let s2 = self.alpha_x * self.alpha_x * w.x * w.x + self.alpha_y * self.alpha_y * w.y * w.y;
        if s2 <= 0.0 {
            return 0.0;
        }
        lambda_of_nu(w.z / s2.sqrt()) // Eq. (B2): nu = cot theta / a
    }

    fn sample_wm(&self, wo: DVec3, u: DVec2) -> DVec3 {
        // Stretch to a = 1.
        let ws = DVec3::new(self.alpha_x * wo.x, self.alpha_y * wo.y, wo.z).normalize();
        let (mut sx, mut sy) = sample_slopes_unit(ws.z, u);
        // Rotate into the azimuth of the stretched direction.
        let r = (ws.x * ws.x + ws.y * ws.y).sqrt();
        let (cp, sp) = if r > 1e-12 {
            (ws.x / r, ws.y / r)
        } else {
            (1.0, 0.0)
        };
        let t = cp * sx - sp * sy;
        sy = sp * sx + cp * sy;
        sx = t;
        // Unstretch the slopes; the normal is (-slope_x, -slope_y, 1) normalised.
        DVec3::new(-self.alpha_x * sx, -self.alpha_y * sy, 1.0).normalize()
    }

    fn pdf_wm(&self, wo: DVec3, wm: DVec3) -> f64 {
        self.d_visible(wo, wm)
    }

    fn alpha(&self) -> (f64, f64) {
        (self.alpha_x, self.alpha_y)
    }
}
