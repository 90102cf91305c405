//! Equirectangular coordinates without the C library's inverse trigonometry.
//!
//! Every environment lookup of the raster (each glossy part of each lit pixel, and every
//! background pixel) turns a direction into the map's (u, v), which
//! [`crate::environment::uv_of_direction`] does with `acos` and `atan2`; measured on the
//! sphere grid, those two calls were the largest single cost of the environment's frame
//! (docs/bench-log.md). Here both angles come from one polynomial arctangent:
//! `theta = atan2(sqrt(x^2 + z^2), y)` (the same angle as `acos(y)` for a unit direction,
//! and better conditioned near the poles) and `phi = atan2(-x, z)`.
//!
//! The arctangent on [0, 1] is `a P(a^2)` with P of degree 6, its coefficients a minimax
//! fit to atan made for this module (Lawson's iteration on least squares over 2000
//! Chebyshev nodes); the whole circle follows from the octant symmetries
//! `atan(1/a) = pi/2 - atan(a)`, `atan2(y, -x) = pi - atan2(y, x)` and oddness. Its error is
//! 2.5e-7 rad in exact arithmetic; in f32, tested over the sphere, both angles are within
//! [`MAX_ANGLE_ERROR`] of the exact ones: a 1/3000 of a texel of a 2048-wide map (0.003 rad
//! per texel), so a lookup reads the texel the library's angles give except where a
//! direction lies within that distance of a texel edge, where it may read the neighbour
//! (near the poles the library's f32 `acos` is the less accurate of the two).

use crate::math::{Vec2, Vec3};
use std::f32::consts::{FRAC_PI_2, PI};

/// The largest difference, in radians, between an angle of [`uv_of_direction`] and the exact
/// angle of the same f32 direction (tested below on a dense set of directions).
pub const MAX_ANGLE_ERROR: f32 = 1e-6;

/// Coefficients of `atan(a) ~ a (c0 + c1 a^2 + ... + c6 a^12)` on [0, 1].
const ATAN: [f32; 7] = [
    0.999_996_1,
    -0.333_173_7,
    0.198_078_2,
    -0.132_333_5,
    0.079_623_74,
    -0.033_604_235,
    0.006_811_788,
];

/// atan2(y, x) in (-pi, pi], within [`MAX_ANGLE_ERROR`]; 0 at the origin.
#[inline]
pub fn atan2(y: f32, x: f32) -> f32 {
    let (ax, ay) = (x.abs(), y.abs());
    let (lo, hi) = if ay > ax { (ax, ay) } else { (ay, ax) };
    let a = if hi > 0.0 { lo / hi } else { 0.0 };
    let s = a * a;
    let p = ATAN[0]
        + s * (ATAN[1]
            + s * (ATAN[2] + s * (ATAN[3] + s * (ATAN[4] + s * (ATAN[5] + s * ATAN[6])))));
    let mut r = a * p;
    if ay > ax {
        r = FRAC_PI_2 - r;
    }
    if x < 0.0 {
        r = PI - r;
    }
    if y < 0.0 {
        -r
    } else {
        r
    }
}

/// (u, v) of a map-frame direction (not necessarily unit), in [0, 1) x [0, 1], as
/// [`crate::environment::uv_of_direction`] gives it within [`MAX_ANGLE_ERROR`] per angle.
#[inline]
pub fn uv_of_direction(d: Vec3) -> Vec2 {
    let theta = atan2((d.x * d.x + d.z * d.z).sqrt(), d.y);
    let mut phi = atan2(-d.x, d.z);
    if phi < 0.0 {
        phi += 2.0 * PI;
    }
    let u = phi * (0.5 / PI);
    Vec2::new(if u >= 1.0 { 0.0 } else { u }, theta * (1.0 / PI))
}

/// floor(x) for x > -2^31 by truncation: `f32::floor` is a library call on the baseline
/// x86-64 target (no SSE4.1 rounding instruction), a measurable share of every bilinear tap.
#[inline]
pub fn floor(x: f32) -> f32 {
    let t = x as i32 as f32;
    if t > x {
        t - 1.0
    } else {
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Directions from a fine spiral over the sphere, plus the axes and the seams.
    fn directions() -> Vec<Vec3> {
        let n = 200_000;
        let golden = PI * (3.0 - 5f32.sqrt());
        let mut out: Vec<Vec3> = (0..n)
            .map(|i| {
                let y = 1.0 - 2.0 * (i as f32 + 0.5) / n as f32;
                let r = (1.0 - y * y).sqrt();
                let phi = golden * i as f32;
                Vec3::new(r * phi.cos(), y, r * phi.sin())
            })
            .collect();
        out.extend([Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z]);
        out.extend([Vec3::new(1e-7, 0.0, 1.0), Vec3::new(-1e-7, 0.0, 1.0)]);
        out
    }

    #[test]
    fn the_angles_are_exact_within_the_bound() {
        // Against the angles of the same f32 direction computed in f64 (the library's f32
        // acos near the poles is itself off by more than this bound), and against the
        // library's uv_of_direction away from the poles.
        use std::f64::consts::PI as PI64;
        let mut worst: f64 = 0.0;
        for d in directions() {
            let d = d.normalize();
            let (x, y, z) = (d.x as f64, d.y as f64, d.z as f64);
            let theta = (x * x + z * z).sqrt().atan2(y);
            let phi = (-x).atan2(z).rem_euclid(2.0 * PI64);
            let fast = uv_of_direction(d);
            let dv = (fast.y as f64 * PI64 - theta).abs();
            // u wraps at 1: compare on the circle; an error in phi moves the direction by
            // sin(theta) times as much (nothing at a pole, where phi is arbitrary).
            let du = (fast.x as f64 * 2.0 * PI64 - phi).abs();
            let du = du.min(2.0 * PI64 - du) * theta.sin();
            worst = worst.max(dv).max(du);
            assert!(
                (0.0..1.0).contains(&fast.x) && (0.0..=1.0).contains(&fast.y),
                "{d}"
            );
            if d.y.abs() < 0.9 {
                let lib = crate::environment::uv_of_direction(d);
                let du = (fast.x - lib.x).abs();
                assert!(
                    du.min(1.0 - du) < 1e-6 && (fast.y - lib.y).abs() < 1e-6,
                    "{d}"
                );
            }
        }
        let worst = worst as f32;
        assert!(worst <= MAX_ANGLE_ERROR, "worst angle error {worst} rad");
        // The bound is tight enough to mean something: the polynomial is not exact.
        assert!(worst > 1e-8, "{worst}");
    }

    #[test]
    fn atan2_keeps_the_quadrants() {
        for (y, x) in [
            (1.0, 1.0),
            (1.0, -1.0),
            (-1.0, -1.0),
            (-1.0, 1.0),
            (0.0, -1.0),
        ] {
            let (f, e) = (atan2(y, x), f32::atan2(y, x));
            assert!((f - e).abs() < 1e-6, "atan2({y}, {x}) = {f}, not {e}");
        }
        assert_eq!(atan2(0.0, 0.0), 0.0);
    }

    #[test]
    fn floor_matches_the_librarys() {
        for i in -4000..4000 {
            let x = i as f32 * 0.001_7;
            assert_eq!(floor(x), x.floor(), "{x}");
        }
        assert_eq!(floor(-1.0), -1.0);
        assert_eq!(floor(2.0), 2.0);
    }
}
