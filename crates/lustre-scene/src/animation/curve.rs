//! Keyframe curves: values at key times, interpolated linearly or smoothly, and rotations
//! interpolated as unit quaternions the short way.
//!
//! Smooth curves are cubic Hermite segments whose tangents are Catmull-Rom's finite
//! differences on non-uniform key times, m_i = (p_{i+1} - p_{i-1}) / (t_{i+1} - t_{i-1}) (one-sided
//! at the end keys) [Catmull & Rom 1974; the Hermite basis as in Foley et al., *Computer
//! Graphics*, 2nd ed., eq. 11.19]. Each segment starts and ends with the tangent its
//! neighbour uses, so the curve is C1 through its keys. Before the first key a curve holds the
//! first value, after the last key the last.
//!
//! Rotations: linear keys use slerp; smooth keys use Shoemake's squad [Shoemake,
//! "Animating rotation with quaternion curves", SIGGRAPH 1985, and his 1987 course notes],
//! whose inner quaternions make it C1 for evenly spaced keys. Consecutive keys are put in the
//! same hemisphere (q and -q are the same rotation) so that every segment turns the short way.

use glam::{Quat, Vec3};

/// How a track moves between its keys.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interp {
    Linear,
    /// Catmull-Rom tangents, cubic Hermite segments (squad for rotations).
    Smooth,
}

/// Values that a curve can blend: vectors and numbers.
pub trait Blend: Copy {
    fn add(self, o: Self) -> Self;
    fn scale(self, s: f64) -> Self;
}

impl Blend for f64 {
    fn add(self, o: f64) -> f64 {
        self + o
    }
    fn scale(self, s: f64) -> f64 {
        self * s
    }
}

impl Blend for [f64; 3] {
    fn add(self, o: [f64; 3]) -> [f64; 3] {
        [self[0] + o[0], self[1] + o[1], self[2] + o[2]]
    }
    fn scale(self, s: f64) -> [f64; 3] {
        [self[0] * s, self[1] * s, self[2] * s]
    }
}

/// A curve through keys at strictly increasing times (the loader checks the order).
#[derive(Clone, Debug, PartialEq)]
pub struct Curve<T> {
    pub times: Vec<f64>,
    pub values: Vec<T>,
    pub interp: Interp,
    /// Tangents (value per unit time), for smooth curves.
    tangents: Vec<T>,
}

impl<T: Blend> Curve<T> {
    /// A curve through `(time, value)` keys; `times` must be strictly increasing and
    /// non-empty.
    pub fn new(times: Vec<f64>, values: Vec<T>, interp: Interp) -> Curve<T> {
        assert!(!times.is_empty() && times.len() == values.len());
        let n = times.len();
        let diff = |a: usize, b: usize| {
            values[b]
                .add(values[a].scale(-1.0))
                .scale(1.0 / (times[b] - times[a]))
        };
        let tangents = (0..n)
            .map(|i| {
                if n == 1 {
                    values[0].scale(0.0)
                } else if i == 0 {
                    diff(0, 1)
                } else if i == n - 1 {
                    diff(n - 2, n - 1)
                } else {
                    diff(i - 1, i + 1)
                }
            })
            .collect();
        Curve {
            times,
            values,
            interp,
            tangents,
        }
    }

    /// The value at time `t`.
    pub fn eval(&self, t: f64) -> T {
        let n = self.times.len();
        if n == 1 || t <= self.times[0] {
            return self.values[0];
        }
        if t >= self.times[n - 1] {
            return self.values[n - 1];
        }
        let i = segment(&self.times, t);
        let (t0, t1) = (self.times[i], self.times[i + 1]);
        let h = t1 - t0;
        let s = (t - t0) / h;
        let (p0, p1) = (self.values[i], self.values[i + 1]);
        match self.interp {
            Interp::Linear => p0.scale(1.0 - s).add(p1.scale(s)),
            Interp::Smooth => {
                let (s2, s3) = (s * s, s * s * s);
                let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
                let h10 = s3 - 2.0 * s2 + s;
                let h01 = -2.0 * s3 + 3.0 * s2;
                let h11 = s3 - s2;
                p0.scale(h00)
                    .add(self.tangents[i].scale(h10 * h))
                    .add(p1.scale(h01))
                    .add(self.tangents[i + 1].scale(h11 * h))
            }
        }
    }
}

/// The index i of the segment [times[i], times[i+1]) holding t (times[0] < t < times[last]).
fn segment(times: &[f64], t: f64) -> usize {
    let after = times.partition_point(|&k| k <= t);
    (after - 1).min(times.len() - 2)
}

/// Rotation keys as unit quaternions.
#[derive(Clone, Debug, PartialEq)]
pub struct RotationCurve {
    pub times: Vec<f64>,
    quats: Vec<Quat>,
    /// Squad's inner quaternions (smooth only).
    inner: Vec<Quat>,
    pub interp: Interp,
}

impl RotationCurve {
    pub fn new(times: Vec<f64>, keys: Vec<Quat>, interp: Interp) -> RotationCurve {
        assert!(!times.is_empty() && times.len() == keys.len());
        let mut quats: Vec<Quat> = Vec::with_capacity(keys.len());
        for q in keys {
            let q = q.normalize();
            // The short way: q and -q are one rotation; take the one nearer the previous key.
            let q = match quats.last() {
                Some(p) if p.dot(q) < 0.0 => -q,
                _ => q,
            };
            quats.push(q);
        }
        let n = quats.len();
        let inner = (0..n)
            .map(|i| {
                if i == 0 || i == n - 1 {
                    quats[i]
                } else {
                    let inv = quats[i].conjugate();
                    let a = log(inv * quats[i + 1]);
                    let b = log(inv * quats[i - 1]);
                    (quats[i] * exp(-(a + b) * 0.25)).normalize()
                }
            })
            .collect();
        RotationCurve {
            times,
            quats,
            inner,
            interp,
        }
    }

    pub fn eval(&self, t: f64) -> Quat {
        let n = self.times.len();
        if n == 1 || t <= self.times[0] {
            return self.quats[0];
        }
        if t >= self.times[n - 1] {
            return self.quats[n - 1];
        }
        let i = segment(&self.times, t);
        let s = ((t - self.times[i]) / (self.times[i + 1] - self.times[i])) as f32;
        let (q0, q1) = (self.quats[i], self.quats[i + 1]);
        match self.interp {
            Interp::Linear => slerp(q0, q1, s),
            Interp::Smooth => {
                let outer = slerp(q0, q1, s);
                let inner = slerp(self.inner[i], self.inner[i + 1], s);
                slerp(outer, inner, 2.0 * s * (1.0 - s)).normalize()
            }
        }
    }
}

/// Spherical linear interpolation along the arc from a to b as given (no sign flip: the
/// curve has already chosen the short way between its keys, and squad's inner blend must
/// not flip).
fn slerp(a: Quat, b: Quat, s: f32) -> Quat {
    let d = a.dot(b).clamp(-1.0, 1.0);
    if d.abs() > 0.9995 {
        return (a * (1.0 - s) + b * s).normalize();
    }
    let theta = d.acos();
    let sin = theta.sin();
    let wa = ((1.0 - s) * theta).sin() / sin;
    let wb = (s * theta).sin() / sin;
    (a * wa + b * wb).normalize()
}

/// The logarithm of a unit quaternion: half the rotation angle times the axis.
fn log(q: Quat) -> Vec3 {
    let v = Vec3::new(q.x, q.y, q.z);
    let len = v.length();
    if len < 1e-9 {
        return Vec3::ZERO;
    }
    v / len * len.atan2(q.w)
}

fn exp(v: Vec3) -> Quat {
    let theta = v.length();
    if theta < 1e-9 {
        return Quat::IDENTITY;
    }
    let a = v / theta * theta.sin();
    Quat::from_xyzw(a.x, a.y, a.z, theta.cos())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn keys() -> (Vec<f64>, Vec<f64>) {
        (
            vec![0.0, 1.0, 3.0, 4.5, 8.0],
            vec![0.0, 2.0, -1.0, 5.0, 4.0],
        )
    }

    #[test]
    fn curves_pass_through_their_keys() {
        let (t, v) = keys();
        for interp in [Interp::Linear, Interp::Smooth] {
            let c = Curve::new(t.clone(), v.clone(), interp);
            for (ti, vi) in t.iter().zip(&v) {
                assert!((c.eval(*ti) - vi).abs() < 1e-12, "{interp:?} at {ti}");
            }
            // Held outside the keys.
            assert_eq!(c.eval(-5.0), 0.0);
            assert_eq!(c.eval(100.0), 4.0);
        }
    }

    #[test]
    fn linear_curve_is_a_straight_line_between_keys() {
        let c = Curve::new(
            vec![2.0, 6.0],
            vec![[1.0, 0.0, -4.0], [3.0, 8.0, 0.0]],
            Interp::Linear,
        );
        assert_eq!(c.eval(3.0), [1.5, 2.0, -3.0]);
    }

    /// Value and slope just left and right of each interior key: both must agree (C0 for
    /// linear, C1 for smooth), and the smooth slope must be Catmull-Rom's difference.
    #[test]
    fn curves_are_continuous_and_smooth_ones_c1() {
        let (t, v) = keys();
        let eps = 1e-6;
        let lin = Curve::new(t.clone(), v.clone(), Interp::Linear);
        let smooth = Curve::new(t.clone(), v.clone(), Interp::Smooth);
        for i in 1..t.len() - 1 {
            let k = t[i];
            for c in [&lin, &smooth] {
                assert!((c.eval(k - eps) - c.eval(k + eps)).abs() < 1e-4);
            }
            let left = (smooth.eval(k) - smooth.eval(k - eps)) / eps;
            let right = (smooth.eval(k + eps) - smooth.eval(k)) / eps;
            let catmull_rom = (v[i + 1] - v[i - 1]) / (t[i + 1] - t[i - 1]);
            assert!((left - right).abs() < 1e-3, "key {i}: {left} vs {right}");
            assert!(
                (left - catmull_rom).abs() < 1e-3,
                "key {i}: {left} vs {catmull_rom}"
            );
            // The linear curve has a kink here (its slopes differ), which the test would see.
            let lin_left = (lin.eval(k) - lin.eval(k - eps)) / eps;
            let lin_right = (lin.eval(k + eps) - lin.eval(k)) / eps;
            assert!((lin_left - lin_right).abs() > 0.1);
        }
        // Samples along the whole curve change by at most slope * step: no jumps anywhere.
        let mut prev = smooth.eval(0.0);
        for j in 1..=8000 {
            let x = smooth.eval(j as f64 * 1e-3);
            assert!((x - prev).abs() < 0.02, "jump at {}", j as f64 * 1e-3);
            prev = x;
        }
    }

    fn about_z(deg: f32) -> Quat {
        Quat::from_axis_angle(Vec3::Z, deg.to_radians())
    }

    #[test]
    fn rotations_take_the_short_way() {
        // From 0 to 270 degrees about z the short way is -90 degrees: halfway is -45,
        // not +135.
        for interp in [Interp::Linear, Interp::Smooth] {
            let c = RotationCurve::new(vec![0.0, 10.0], vec![about_z(0.0), about_z(270.0)], interp);
            let x = c.eval(5.0) * Vec3::X;
            let want = Vec3::new(45f32.to_radians().cos(), -(45f32.to_radians().sin()), 0.0);
            assert!((x - want).length() < 1e-4, "{interp:?}: {x}");
            // Keys given as -q reach the same rotations the same way.
            let c2 =
                RotationCurve::new(vec![0.0, 10.0], vec![-about_z(0.0), about_z(270.0)], interp);
            assert!((c2.eval(5.0) * Vec3::X - want).length() < 1e-4);
        }
    }

    #[test]
    fn rotation_curves_pass_through_keys_and_are_continuous() {
        let t = vec![0.0, 1.0, 2.0, 3.0];
        let q = vec![
            about_z(0.0),
            Quat::from_axis_angle(Vec3::X, 1.0),
            Quat::from_axis_angle(Vec3::new(1.0, 1.0, 0.0).normalize(), 2.0),
            about_z(-60.0),
        ];
        for interp in [Interp::Linear, Interp::Smooth] {
            let c = RotationCurve::new(t.clone(), q.clone(), interp);
            for (ti, qi) in t.iter().zip(&q) {
                assert!(c.eval(*ti).dot(*qi).abs() > 1.0 - 1e-5);
            }
            let mut prev = c.eval(0.0);
            for j in 1..=3000 {
                let x = c.eval(j as f64 * 1e-3);
                assert!(x.dot(prev).abs() > 0.9999, "{interp:?}: jump at {j}");
                prev = x;
            }
        }
        // Squad's angular velocity agrees on both sides of an interior key (evenly spaced).
        let c = RotationCurve::new(t, q, Interp::Smooth);
        let eps = 1e-3;
        let vel = |a: f64, b: f64| {
            let d = c.eval(b) * c.eval(a).conjugate();
            let (axis, angle) = d.to_axis_angle();
            axis * angle / (b - a) as f32
        };
        for k in [1.0, 2.0] {
            let left = vel(k - eps, k);
            let right = vel(k, k + eps);
            assert!(
                (left - right).length() < 0.02 * left.length().max(1.0),
                "{left} vs {right}"
            );
        }
    }
}
