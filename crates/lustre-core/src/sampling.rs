//! Deterministic random numbers and warps.
//!
//! The stream is a pure function of (pixel, sample index, seed): a renderer asks
//! [`Rng::for_pixel`] for its generator, never a thread-local or entropy-seeded one, so the
//! same command gives the same image bytes whatever the thread count or tile order.

use crate::math::{Vec2, Vec3};
use std::f32::consts::{FRAC_1_PI, PI};

/// PCG32 (O'Neill 2014): small, fast, statistically good, and reproducible.
#[derive(Clone, Debug)]
pub struct Rng {
    state: u64,
    inc: u64,
}

const PCG_MULT: u64 = 6364136223846793005;

/// SplitMix64 finaliser: a good hash to turn structured seeds into stream ids.
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E3779B97F4A7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
    z ^ (z >> 31)
}

impl Rng {
    #[inline]
    pub fn new(seed: u64, stream: u64) -> Rng {
        let mut r = Rng {
            state: 0,
            inc: (stream << 1) | 1,
        };
        r.next_u32();
        r.state = r.state.wrapping_add(seed);
        r.next_u32();
        r
    }

    /// The generator of one pixel sample: a function of its coordinates, index and seed only.
    pub fn for_pixel(x: u32, y: u32, sample: u32, seed: u64) -> Rng {
        Rng::for_pixel_sample(Rng::pixel_key(x, y, seed), sample)
    }

    /// The part of [`Rng::for_pixel`] that depends on the pixel and seed only, so that a
    /// renderer hashes it once per pixel rather than once per sample.
    #[inline]
    pub fn pixel_key(x: u32, y: u32, seed: u64) -> u64 {
        mix64(((x as u64) << 32 | y as u64) ^ mix64(seed))
    }

    /// `Rng::for_pixel(x, y, sample, seed)` from `Rng::pixel_key(x, y, seed)`.
    #[inline]
    pub fn for_pixel_sample(key: u64, sample: u32) -> Rng {
        Rng::new(mix64(key ^ sample as u64), key)
    }

    #[inline]
    pub fn next_u32(&mut self) -> u32 {
        let old = self.state;
        self.state = old.wrapping_mul(PCG_MULT).wrapping_add(self.inc);
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        let rot = (old >> 59) as u32;
        xorshifted.rotate_right(rot)
    }

    /// Uniform in [0, 1).
    #[inline]
    pub fn uniform(&mut self) -> f32 {
        // 24 random bits: every value is exactly representable and strictly below 1.
        (self.next_u32() >> 8) as f32 * (1.0 / 16_777_216.0)
    }

    #[inline]
    pub fn uniform_f64(&mut self) -> f64 {
        let hi = (self.next_u32() as u64) << 21;
        let lo = (self.next_u32() >> 11) as u64;
        (hi | lo) as f64 * (1.0 / 9_007_199_254_740_992.0)
    }

    #[inline]
    pub fn uniform2(&mut self) -> Vec2 {
        Vec2::new(self.uniform(), self.uniform())
    }
}

/// Concentric mapping of the unit square to the unit disk (Shirley and Chiu 1997).
///
/// Both wedges are written through one angle a = (pi/4) minor/major in [-pi/4, pi/4]: the
/// wedge around the x axis has theta = a, the one around the y axis theta = pi/2 - a, whose
/// cosine and sine are a's sine and cosine. So there is one division, one short polynomial
/// ([`sin_cos_quarter`]) and selects instead of a branch on a random coin and a libm call:
/// this runs at every diffuse bounce.
// Always inlined: its callers (the cosine sample above all) are per-vertex kernels, and
// out of line it costs a call and the spills around it.
#[inline(always)]
pub fn concentric_disk(u: Vec2) -> Vec2 {
    let o = 2.0 * u - Vec2::ONE;
    if o.x == 0.0 && o.y == 0.0 {
        return Vec2::ZERO;
    }
    let x_major = o.x.abs() > o.y.abs();
    let (major, minor) = if x_major { (o.x, o.y) } else { (o.y, o.x) };
    let (s, c) = sin_cos_quarter(std::f32::consts::FRAC_PI_4 * (minor / major));
    let (cos_theta, sin_theta) = if x_major { (c, s) } else { (s, c) };
    major * Vec2::new(cos_theta, sin_theta)
}

/// (sin a, cos a) for |a| <= pi/4 by their Taylor polynomials to degree 9 and 10: the
/// truncation error is below 2e-9 there (a^11 / 11!), far under f32's resolution, so the
/// result is within 7e-8 of the exact values, about an ulp (tested against f64 on a dense
/// grid).
/// Outside [-pi/4, pi/4] it is not accurate.
#[inline]
pub fn sin_cos_quarter(a: f32) -> (f32, f32) {
    let a2 = a * a;
    let sin = a + a
        * a2
        * (-1.0 / 6.0 + a2 * (1.0 / 120.0 + a2 * (-1.0 / 5040.0 + a2 * (1.0 / 362_880.0))));
    let cos = 1.0
        + a2 * (-0.5
            + a2 * (1.0 / 24.0
                + a2 * (-1.0 / 720.0 + a2 * (1.0 / 40_320.0 + a2 * (-1.0 / 3_628_800.0)))));
    (sin, cos)
}

/// Cosine-weighted direction on the +z hemisphere (Malley's method).
#[inline]
pub fn cosine_hemisphere(u: Vec2) -> Vec3 {
    let d = concentric_disk(u);
    let z = (1.0 - d.x * d.x - d.y * d.y).max(0.0).sqrt();
    Vec3::new(d.x, d.y, z)
}

#[inline]
pub fn cosine_hemisphere_pdf(cos_theta: f32) -> f32 {
    cos_theta.max(0.0) * FRAC_1_PI
}

/// Uniform direction on the +z hemisphere.
pub fn uniform_hemisphere(u: Vec2) -> Vec3 {
    let z = u.x;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = 2.0 * PI * u.y;
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

pub const UNIFORM_HEMISPHERE_PDF: f32 = 0.5 * FRAC_1_PI;

/// Uniform direction on the unit sphere.
pub fn uniform_sphere(u: Vec2) -> Vec3 {
    let z = 1.0 - 2.0 * u.x;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = 2.0 * PI * u.y;
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

pub const UNIFORM_SPHERE_PDF: f32 = 0.25 * FRAC_1_PI;

/// Power heuristic (beta = 2) for multiple importance sampling (Veach 1997).
#[inline]
pub fn power_heuristic(nf: f32, f_pdf: f32, ng: f32, g_pdf: f32) -> f32 {
    let f = nf * f_pdf;
    let g = ng * g_pdf;
    if f.is_infinite() {
        return 1.0;
    }
    if f == 0.0 && g == 0.0 {
        return 0.0;
    }
    (f * f) / (f * f + g * g)
}

/// The base-2 radical inverse of `i` (van der Corput's sequence) as 32 fraction bits: the
/// binary digits of i mirrored about the radix point, `sum d_k 2^k -> sum d_k 2^(-k-1)`
/// (pbrt-v4 section 8.6.1), which is a bit reversal. The first coordinate of the Hammersley
/// and Halton sets and of Sobol' points; divide by 2^32 for a number in [0, 1).
#[inline]
pub fn radical_inverse_base2(i: u32) -> u32 {
    i.reverse_bits()
}

/// The radical inverse of `i` in `base` (>= 2), in [0, 1): the coordinate of the Halton
/// sequence for that base (Halton 1960; pbrt-v4 section 8.6.1). Base 2 is
/// [`radical_inverse_base2`], exact; other bases sum the mirrored digits in f64.
pub fn radical_inverse(i: u64, base: u64) -> f64 {
    if base == 2 {
        if let Ok(i) = u32::try_from(i) {
            return radical_inverse_base2(i) as f64 * (1.0 / 4_294_967_296.0);
        }
    }
    let inv = 1.0 / base as f64;
    let (mut i, mut f, mut r) = (i, inv, 0.0);
    while i > 0 {
        r += f * (i % base) as f64;
        i /= base;
        f *= inv;
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn radical_inverses_mirror_the_digits() {
        // 1 = 1b -> .1b, 6 = 110b -> .011b, 11 = 1011b -> .1101b.
        assert_eq!(radical_inverse_base2(0), 0);
        assert_eq!(radical_inverse_base2(1), 1 << 31);
        assert_eq!(radical_inverse_base2(6), 0b011 << 29);
        assert_eq!(radical_inverse_base2(11), 0b1101 << 28);
        assert_eq!(radical_inverse_base2(u32::MAX), u32::MAX);
        for (i, want) in [
            (0, 0.0),
            (1, 0.5),
            (2, 0.25),
            (3, 0.75),
            (6, 0.375),
            (11, 0.8125),
        ] {
            assert_eq!(radical_inverse(i, 2), want, "{i}");
        }
        // Base 2 beyond 32 bits: 2^32 -> 2^-33.
        assert_eq!(radical_inverse(1 << 32, 2), 2f64.powi(-33));
        // 5 = 12 in base 3 -> .21 = 2/3 + 1/9; 7 = 12 in base 5 -> .21 = 2/5 + 1/25.
        assert!((radical_inverse(5, 3) - 7.0 / 9.0).abs() < 1e-15);
        assert!((radical_inverse(7, 5) - 11.0 / 25.0).abs() < 1e-15);
        assert_eq!(radical_inverse(0, 7), 0.0);
    }

    /// The polynomial against f64 sine and cosine over its whole range, and the disk map
    /// against the textbook form (two wedges, libm) it replaces.
    #[test]
    fn sin_cos_quarter_is_accurate_and_the_disk_map_unchanged() {
        let mut worst = 0.0f64;
        for i in 0..=200_000 {
            let a = (i as f32 / 100_000.0 - 1.0) * std::f32::consts::FRAC_PI_4;
            let (s, c) = sin_cos_quarter(a);
            let (es, ec) = (a as f64).sin_cos();
            worst = worst.max((s as f64 - es).abs()).max((c as f64 - ec).abs());
        }
        assert!(worst < 1e-7, "worst error {worst:e}");
        let mut rng = Rng::new(3, 4);
        for _ in 0..100_000 {
            let u = rng.uniform2();
            let o = 2.0 * u - Vec2::ONE;
            let (r, theta) = if o.x.abs() > o.y.abs() {
                (o.x, (PI / 4.0) * (o.y / o.x))
            } else {
                (o.y, PI / 2.0 - (PI / 4.0) * (o.x / o.y))
            };
            let textbook = r * Vec2::new(theta.cos(), theta.sin());
            let d = concentric_disk(u);
            assert!((d - textbook).length() < 1e-6, "{u}: {d} vs {textbook}");
            assert!(d.length() <= 1.0 + 1e-6);
        }
        assert_eq!(concentric_disk(Vec2::splat(0.5)), Vec2::ZERO);
    }

    #[test]
    fn rng_is_a_function_of_its_key() {
        let a: Vec<u32> = {
            let mut r = Rng::for_pixel(3, 7, 1, 42);
            (0..8).map(|_| r.next_u32()).collect()
        };
        let b: Vec<u32> = {
            let mut r = Rng::for_pixel(3, 7, 1, 42);
            (0..8).map(|_| r.next_u32()).collect()
        };
        let c: Vec<u32> = {
            let mut r = Rng::for_pixel(3, 7, 2, 42);
            (0..8).map(|_| r.next_u32()).collect()
        };
        assert_eq!(a, b);
        assert_ne!(a, c);
    }

    #[test]
    fn uniform_is_in_unit_interval_and_unbiased() {
        let mut r = Rng::new(1, 2);
        let n = 100_000;
        let mut sum = 0.0f64;
        for _ in 0..n {
            let u = r.uniform();
            assert!((0.0..1.0).contains(&u));
            sum += u as f64;
        }
        assert!((sum / n as f64 - 0.5).abs() < 0.005);
    }

    #[test]
    fn cosine_samples_are_unit_and_upper() {
        let mut r = Rng::new(9, 9);
        for _ in 0..1000 {
            let w = cosine_hemisphere(r.uniform2());
            assert!((w.length() - 1.0).abs() < 1e-4);
            assert!(w.z >= 0.0);
        }
    }
}
