//! # Fresnel reflectance — how much light a smooth interface reflects
//!
//! A microfacet is a tiny mirror; what fraction of the light it reflects depends on the angle
//! and on the two media. Glass reflects 4% head-on and everything at grazing; a metal
//! reflects most light at every angle, with a colour; a plastic's coat reflects white light.
//!
//! **References and equations** (numbered for this page; `// Eq. (n)` marks the line):
//!
//! 1. Exact unpolarised dielectric (M. Born and E. Wolf, *Principles of Optics*, 7th ed.,
//!    Sec. 1.5.2, Fresnel's formulae): with eta = n_t / n_i and Snell's law
//!    sin theta_t = sin theta_i / eta,
//!    r_s = (cos_i - eta cos_t)/(cos_i + eta cos_t), r_p = (eta cos_i - cos_t)/(eta cos_i + cos_t),
//!    F = (r_s^2 + r_p^2)/2; total internal reflection (F = 1) when sin theta_t > 1.
//! 2. Exact conductor: the same formulae with the complex index eta = n + ik (Born and Wolf,
//!    Sec. 14.2), cos_t = sqrt(1 - sin^2 theta_i / eta^2) complex, F = (|r_s|^2 + |r_p|^2)/2.
//!    At normal incidence F0 = |(eta - 1)/(eta + 1)|^2 = ((n-1)^2 + k^2)/((n+1)^2 + k^2).
//! 3. Cook and Torrance's method (R. L. Cook and K. E. Torrance, "A Reflectance Model for
//!    Computer Graphics", *ACM TOG* 1(1), 7-24, 1982, section on the Fresnel term and on
//!    colour): the index recovered from the normal-incidence reflectance,
//!    n = (1 + sqrt F0)/(1 - sqrt F0), then the dielectric formula in their closed form
//!    F = 1/2 (g - c)^2/(g + c)^2 {1 + [c(g + c) - 1]^2/[c(g - c) + 1]^2}, c = cos theta,
//!    g^2 = n^2 + c^2 - 1.
//! 4. Their colour shift: the highlight's colour moves from the F0 colour at normal incidence
//!    to the light's colour at grazing, interpolated by the Fresnel curve of the average
//!    index: C(theta) = C0 + (C90 - C0) max(0, F_avg(theta) - F_avg(0))/(F_avg(90) - F_avg(0)),
//!    with C90 = the light's colour (reflectance 1 in every lane, since a BRDF multiplies the
//!    light's colour) and F_avg(90) = 1.
//! 5. Schlick's approximation (C. Schlick, "An Inexpensive BRDF Model for Physically-based
//!    Rendering", *Computer Graphics Forum* 13(3), 233-246, 1994):
//!    F = F0 + (1 - F0)(1 - cos theta)^5.
//!
//! **Lanes.** In RGB mode each of the three lanes is evaluated with its own F0 / n / k. In
//! spectral mode F0 triples are reflectances and are read with `ctx.color` (the core's
//! spectral upsampling); n and k triples are *not* reflectances (k reaches 10 and more), so
//! [`index_lanes`] interpolates them piecewise-linearly in wavelength between the lanes'
//! representative wavelengths (blue 465, green 532, red 630 nm), holding the end values.
//! Measured spectral n + ik by name is `conductor`'s `material`.
//!
//! **Deviations.** Cook and Torrance evaluate their colour shift per wavelength from measured
//! spectra; with RGB triples we interpolate per lane, which is the RGB version of the same rule.

use crate::special::Complex;
use lustre_core::brdf::EvalContext;
use lustre_core::spectrum::{Color, Rgb, Spectrum, LANES};

/// Eq. (1): unpolarised reflectance of a dielectric interface. `cos_i` is the cosine of the
/// incident angle on the side the light comes from (negative: from inside, eta is inverted);
/// `eta` = n_transmitted / n_incident for light arriving from outside.
pub fn dielectric(cos_i: f64, eta: f64) -> f64 {
    let (mut cos_i, mut eta) = (cos_i.clamp(-1.0, 1.0), eta);
    if cos_i < 0.0 {
        eta = 1.0 / eta;
        cos_i = -cos_i;
    }
    let sin2_i = (1.0 - cos_i * cos_i).max(0.0);
    let sin2_t = sin2_i / (eta * eta);
    if sin2_t >= 1.0 {
        return 1.0; // total internal reflection
    }
    let cos_t = (1.0 - sin2_t).max(0.0).sqrt();
    let r_s = (cos_i - eta * cos_t) / (cos_i + eta * cos_t); // Eq. (1)
    let r_p = (eta * cos_i - cos_t) / (eta * cos_i + cos_t); // Eq. (1)
    0.5 * (r_s * r_s + r_p * r_p)
}

/// Eq. (2): unpolarised reflectance of a conductor with complex relative index n + ik.
pub fn conductor(cos_i: f64, n: f64, k: f64) -> f64 {
    let cos_i = cos_i.clamp(0.0, 1.0);
    // An index of exactly 0 + 0i is meaningless (and a carried, unused lane may hold it).
    let eta = Complex::new(n.max(1e-4), k.max(0.0));
    let sin2_i = 1.0 - cos_i * cos_i;
    let sin2_t = Complex::real(sin2_i) / (eta * eta);
    let cos_t = (Complex::real(1.0) - sin2_t).sqrt();
    let ci = Complex::real(cos_i);
    let eta_ct = eta * cos_t;
    let eta_ci = eta * ci;
    let r_s = (ci - eta_ct) / (ci + eta_ct); // Eq. (2)
    let r_p = (eta_ci - cos_t) / (eta_ci + cos_t); // Eq. (2)
    0.5 * (r_s.norm2() + r_p.norm2())
}

/// Eq. (2) at normal incidence: ((n-1)^2 + k^2)/((n+1)^2 + k^2).
pub fn conductor_f0(n: f64, k: f64) -> f64 {
    ((n - 1.0) * (n - 1.0) + k * k) / ((n + 1.0) * (n + 1.0) + k * k)
}

/// Eq. (2) inverted: the index n + ik whose normal reflectance is `f0` and whose reflectance
/// at the cosine `cos` is `f_theta` (both in (0, 1)).
///
/// The indices of normal reflectance r lie on the circle
/// (n - (1 + r)/(1 - r))^2 + k^2 = 4 r / (1 - r)^2 (Eq. 2 at cos = 1). Along it, from its
/// smallest n (k = 0, n < 1: total reflection at oblique angles) toward larger n, the
/// oblique reflectance falls from 1; the first crossing of `f_theta` on that branch is the
/// metal-like solution (n small, k large), the one spanned by B. Gulbrandsen's
/// parametrisation ("Artist Friendly Metallic Fresnel", JCGT 3(4), 2014; see
/// [`gulbrandsen_edge_tint`]). A log-spaced walk brackets it and bisection refines it; where
/// no point of the branch reaches `f_theta`, the closest one is returned.
pub fn conductor_from_two_reflectances(f0: f64, f_theta: f64, cos: f64) -> (f64, f64) {
    let r = f0.clamp(1e-4, 0.9999);
    let k_of = |n: f64| {
        ((r * (n + 1.0).powi(2) - (n - 1.0).powi(2)) / (1.0 - r))
            .max(0.0)
            .sqrt()
    };
    let sq = r.sqrt();
    let (n_lo, n_hi) = ((1.0 - sq) / (1.0 + sq), (1.0 + sq) / (1.0 - sq));
    let err = |n: f64| conductor(cos, n, k_of(n)) - f_theta;
    const STEPS: usize = 2000;
    let at = |i: usize| n_lo * (n_hi / n_lo).powf(i as f64 / STEPS as f64);
    let mut best = (f64::INFINITY, n_lo);
    let mut prev = (at(1), err(at(1)));
    for i in 2..STEPS {
        let n = at(i);
        let e = err(n);
        if e.abs() < best.0 {
            best = (e.abs(), n);
        }
        if (prev.1 > 0.0) != (e > 0.0) {
            let (mut a, mut b) = (prev.0, n);
            for _ in 0..100 {
                let m = 0.5 * (a + b);
                if (err(m) > 0.0) == (prev.1 > 0.0) {
                    a = m;
                } else {
                    b = m;
                }
            }
            let n = 0.5 * (a + b);
            return (n, k_of(n));
        }
        prev = (n, e);
    }
    (best.1, k_of(best.1))
}

/// B. Gulbrandsen's edge tint g of an index n with normal reflectance r (JCGT 3(4), 2014,
/// Eq. for n(r, g) solved for g): n = g (1 - r)/(1 + r) + (1 - g)(1 + sqrt r)/(1 - sqrt r).
/// 0 is the dielectric of that F0, 1 his smallest n; above 1 is a smaller n still.
pub fn gulbrandsen_edge_tint(r: f64, n: f64) -> f64 {
    let n_min = (1.0 - r) / (1.0 + r);
    let n_max = (1.0 + r.sqrt()) / (1.0 - r.sqrt());
    (n_max - n) / (n_max - n_min)
}

/// Eq. (3): Cook and Torrance's index from the normal-incidence reflectance.
pub fn cook_ior_from_f0(f0: f64) -> f64 {
    let s = f0.clamp(0.0, 0.999_9).sqrt();
    (1.0 + s) / (1.0 - s)
}

/// Eq. (3): Cook and Torrance's closed form of the dielectric Fresnel term (n >= 1).
pub fn cook(cos: f64, n: f64) -> f64 {
    let c = cos.clamp(0.0, 1.0);
    if n <= 1.0 {
        return 0.0; // no interface (F0 = 0)
    }
    let g = (n * n + c * c - 1.0).max(0.0).sqrt();
    let a = (g - c) / (g + c);
    let b = (c * (g + c) - 1.0) / (c * (g - c) + 1.0);
    0.5 * a * a * (1.0 + b * b)
}

/// Eq. (5): Schlick's approximation.
pub fn schlick(cos: f64, f0: f64) -> f64 {
    let m = (1.0 - cos.clamp(0.0, 1.0)).max(0.0);
    let m2 = m * m;
    f0 + (1.0 - f0) * m2 * m2 * m
}

/// Eq. (4): Cook and Torrance's colour shift for one lane, given the lane's F0 and the
/// average index's curve value t = (F_avg(theta) - F_avg(0))/(1 - F_avg(0)).
#[inline]
fn shift(f0: f64, t: f64) -> f64 {
    f0 + (1.0 - f0) * t.clamp(0.0, 1.0)
}

/// An optical-constant triple (n or k per RGB lane) read in the context's mode: the triple
/// itself in RGB mode; in spectral mode a piecewise-linear interpolation in wavelength through
/// (465 nm, blue), (532 nm, green), (630 nm, red), constant outside.
pub fn index_lanes(c: Rgb, ctx: &EvalContext) -> Spectrum {
    match ctx.mode {
        lustre_core::spectrum::ColorMode::Rgb => c.to_spectrum(),
        lustre_core::spectrum::ColorMode::Spectral => {
            let knots = [(465.0f32, c.0[2]), (532.0, c.0[1]), (630.0, c.0[0])];
            let mut out = [0f32; LANES];
            for (o, &l) in out.iter_mut().zip(ctx.lambdas.0.iter()) {
                *o = if l <= knots[0].0 {
                    knots[0].1
                } else if l >= knots[2].0 {
                    knots[2].1
                } else {
                    let i = if l < knots[1].0 { 0 } else { 1 };
                    let (l0, v0) = knots[i];
                    let (l1, v1) = knots[i + 1];
                    v0 + (v1 - v0) * (l - l0) / (l1 - l0)
                };
            }
            Spectrum(out)
        }
    }
}

/// A Fresnel term chosen at load time. One small `match`, in one place.
///
/// An F0 colour is an RGB triple with its spectrum fitted when the model is built, or, at a
/// shading point of a textured F0 in spectral mode, the texels' spectra
/// ([`lustre_core::color::texel`]): in neither case is the coefficient table read here.
#[derive(Clone, Debug, PartialEq)]
pub enum Fresnel {
    /// F = 1 (a perfect mirror facet).
    One,
    /// Eq. (5) with a colour F0.
    Schlick { f0: Color },
    /// Eq. (1) with one real index for every lane (the highlight keeps the light's colour).
    Dielectric { eta: f64 },
    /// Eq. (2) with n and k per lane.
    Conductor { eta: Rgb, k: Rgb },
    /// Eq. (3) per lane: n from each lane's F0, then the dielectric formula.
    Cook { f0: Color },
    /// Eq. (3) + (4): the curve of the average index shifts the F0 colour toward the light's.
    CookShift { f0: Color },
}

/// The names scene files use for [`Fresnel`], in the order of the `fresnel` choice.
pub const NAMES: &[&str] = &[
    "schlick",
    "cook",
    "cook_shift",
    "dielectric",
    "conductor",
    "none",
];

impl Fresnel {
    /// Reflectance per lane at the cosine between the incident direction and the facet normal.
    pub fn eval(&self, cos: f64, ctx: &EvalContext) -> Spectrum {
        let mut out = [0f32; LANES];
        match self {
            Fresnel::One => return Spectrum::ONE,
            Fresnel::Dielectric { eta } => return Spectrum::splat(dielectric(cos, *eta) as f32),
            Fresnel::Schlick { f0 } => {
                let f0 = ctx.reflectance(f0);
                for (o, &a) in out.iter_mut().zip(f0.0.iter()) {
                    *o = schlick(cos, a as f64) as f32;
                }
            }
            Fresnel::Conductor { eta, k } => {
                let (n, k) = (index_lanes(*eta, ctx), index_lanes(*k, ctx));
                for (i, o) in out.iter_mut().enumerate() {
                    *o = conductor(cos, n[i] as f64, k[i] as f64) as f32;
                }
            }
            Fresnel::Cook { f0 } => {
                let f0 = ctx.reflectance(f0);
                for (o, &a) in out.iter_mut().zip(f0.0.iter()) {
                    *o = cook(cos, cook_ior_from_f0(a as f64)) as f32;
                }
            }
            Fresnel::CookShift { f0 } => {
                let rgb = f0.reflectance_rgb().0;
                let avg = (rgb[0] + rgb[1] + rgb[2]) as f64 / 3.0;
                let n_avg = cook_ior_from_f0(avg);
                let f_avg0 = cook(1.0, n_avg);
                let t = (cook(cos, n_avg) - f_avg0) / (1.0 - f_avg0).max(1e-9); // Eq. (4)
                let f0 = ctx.reflectance(f0);
                for (o, &a) in out.iter_mut().zip(f0.0.iter()) {
                    *o = shift(a as f64, t) as f32; // Eq. (4)
                }
            }
        }
        Spectrum(out)
    }

    /// True when the term is the same in every lane (a white highlight).
    pub fn is_achromatic(&self) -> bool {
        matches!(self, Fresnel::One | Fresnel::Dielectric { .. })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn glass_at_normal_incidence() {
        // ((n - 1)/(n + 1))^2 = 0.04 for n = 1.5.
        assert!((dielectric(1.0, 1.5) - 0.04).abs() < 1e-12);
        assert!((cook(1.0, 1.5) - 0.04).abs() < 1e-12);
        assert!((conductor(1.0, 1.5, 0.0) - 0.04).abs() < 1e-12);
        // Grazing: everything is reflected.
        assert!((dielectric(0.0, 1.5) - 1.0).abs() < 1e-9);
    }

    #[test]
    fn total_internal_reflection() {
        // From inside glass (cos < 0), beyond the critical angle asin(1/1.5) = 41.8 deg.
        let crit = (1.0f64 / 1.5).asin();
        let beyond = -(crit + 0.01).cos();
        let before = -(crit - 0.01).cos();
        assert_eq!(dielectric(beyond, 1.5), 1.0);
        assert!(dielectric(before, 1.5) < 1.0);
        // Inside at normal incidence the reflectance is the same 4%.
        assert!((dielectric(-1.0, 1.5) - 0.04).abs() < 1e-12);
    }

    #[test]
    fn dielectric_agrees_with_cook_and_complex_forms() {
        for i in 0..=20 {
            let c = i as f64 / 20.0;
            for n in [1.2, 1.5, 2.4] {
                let a = dielectric(c, n);
                assert!((a - cook(c, n)).abs() < 1e-12, "cook at {c}, {n}");
                assert!(
                    (a - conductor(c, n, 0.0)).abs() < 1e-9,
                    "complex at {c}, {n}"
                );
            }
        }
    }

    #[test]
    fn two_reflectances_give_back_the_index() {
        // Metal-like indices (n < 3, k > 1) are recovered from F0 and F(60 deg) alone.
        let c60 = 0.5;
        for (n, k) in [
            (0.2, 3.9),
            (0.27, 2.78),
            (1.1, 2.2),
            (0.05, 4.0),
            (2.9, 3.1),
        ] {
            let (n2, k2) =
                conductor_from_two_reflectances(conductor_f0(n, k), conductor(c60, n, k), c60);
            assert!(
                (n2 - n).abs() < 1e-6 && (k2 - k).abs() < 1e-6,
                "({n}, {k}) -> ({n2}, {k2})"
            );
        }
        // Gulbrandsen's end points: g = 0 is the dielectric of that F0, g = 1 his smallest n.
        let r = 0.6f64;
        assert!(gulbrandsen_edge_tint(r, (1.0 + r.sqrt()) / (1.0 - r.sqrt())).abs() < 1e-12);
        assert!((gulbrandsen_edge_tint(r, (1.0 - r) / (1.0 + r)) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn conductor_f0_from_n_and_k() {
        for (n, k) in [(0.2, 3.0), (1.1, 2.5), (2.9, 3.1)] {
            let expect = ((n - 1.0) * (n - 1.0) + k * k) / ((n + 1.0) * (n + 1.0) + k * k);
            assert!((conductor(1.0, n, k) - expect).abs() < 1e-12);
            assert_eq!(conductor_f0(n, k), expect);
            // And it rises to 1 at grazing incidence.
            assert!((conductor(0.0, n, k) - 1.0).abs() < 1e-9);
        }
    }

    #[test]
    fn cook_f0_round_trip() {
        for f0 in [0.02, 0.04, 0.2, 0.5, 0.9] {
            let n = cook_ior_from_f0(f0);
            assert!((cook(1.0, n) - f0).abs() < 1e-12, "F0 {f0} -> n {n}");
            assert!((((n - 1.0) / (n + 1.0)).powi(2) - f0).abs() < 1e-12);
        }
    }

    #[test]
    fn schlick_end_points() {
        assert_eq!(schlick(1.0, 0.04), 0.04);
        assert_eq!(schlick(0.0, 0.04), 1.0);
        // Within 4% absolute of the exact curve for glass (the largest error, 3.6%, is near
        // 80 degrees).
        let mut worst = 0f64;
        for i in 0..=100 {
            let c = i as f64 / 100.0;
            worst = worst.max((schlick(c, 0.04) - dielectric(c, 1.5)).abs());
        }
        assert!(worst < 0.04, "worst {worst}");
    }

    #[test]
    fn colour_shift_goes_from_f0_colour_to_the_lights() {
        let f = Fresnel::CookShift {
            f0: Rgb([0.95, 0.64, 0.54]).into(),
        };
        let ctx = EvalContext::RGB;
        let head_on = f.eval(1.0, &ctx);
        assert!((head_on[0] - 0.95).abs() < 1e-6 && (head_on[2] - 0.54).abs() < 1e-6);
        let grazing = f.eval(0.0, &ctx);
        for c in 0..3 {
            assert!((grazing[c] - 1.0).abs() < 1e-5);
        }
        // Monotone in between, lanes never cross.
        let mid = f.eval(0.005, &ctx);
        assert!(mid[0] > mid[1] && mid[1] > mid[2] && mid[2] > 0.54);
    }

    #[test]
    fn index_lanes_interpolate_in_wavelength() {
        let ctx = EvalContext {
            mode: lustre_core::spectrum::ColorMode::Spectral,
            lambdas: lustre_core::spectrum::Wavelengths([400.0, 498.5, 581.0, 700.0]),
        };
        let s = index_lanes(Rgb([3.0, 2.0, 1.0]), &ctx);
        assert_eq!(s.0, [1.0, 1.5, 2.5, 3.0]);
        assert_eq!(
            index_lanes(Rgb([3.0, 2.0, 1.0]), &EvalContext::RGB).0,
            [3.0, 2.0, 1.0, 0.0]
        );
    }

    #[test]
    fn spectra_are_finite_in_every_lane() {
        let ctx = EvalContext::RGB;
        for f in [
            Fresnel::Conductor {
                eta: Rgb([0.2, 0.9, 1.1]),
                k: Rgb([3.9, 2.4, 2.2]),
            },
            Fresnel::Cook {
                f0: Rgb([1.0, 0.0, 0.5]).into(),
            },
            Fresnel::Schlick { f0: Color::WHITE },
        ] {
            for i in 0..=10 {
                let s = f.eval(i as f64 / 10.0, &ctx);
                assert!(s.is_finite() && s.min_value() >= 0.0 && s.max_value() <= 1.0 + 1e-6);
            }
        }
    }
}
