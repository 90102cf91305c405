//! Eight shading points at once: the lane types of the renderers' eight-wide paths, and
//! [`Real`], the number a formula is written against once to run on one value (`f32`) or
//! on eight ([`F8`]).
//!
//! Lanes are plain `[f32; 8]` arrays whose loops the compiler turns into vector
//! instructions (structure of arrays: [`V8`] holds eight vectors as three lanes, [`S8`]
//! eight spectra as four). Every lane operation is the IEEE-754 single-precision operation
//! of its one-value original, in the same order — glam's `dot` is `(x x' + y y') + z z'`,
//! its `normalize` a multiply by `1 / sqrt(dot)` — with no fused multiply-add and no
//! approximate reciprocal or square root, so a lane has the one-value result's bits. A
//! function with no exact lane form (`powf`) is called once per lane that needs it.
//!
//! A model's `eval` written against [`Real`] is its [`crate::brdf::Brdf::eval`] with
//! `f32` and its [`crate::brdf::Brdf::eval_lanes`] with [`F8`]: one declaration, two
//! widths, the same operations.

use crate::math::Vec3;
use crate::spectrum::{self, Spectrum};
use std::ops::{Add, BitAnd, Div, Mul, Neg, Not, Sub};

/// Points shaded together.
pub const LANES: usize = 8;

/// One f32 per lane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct F8(pub [f32; LANES]);

/// A three-vector per lane, structure of arrays.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct V8 {
    pub x: F8,
    pub y: F8,
    pub z: F8,
}

/// A spectrum per lane, structure of arrays: `.0[c]` holds channel c of the eight lanes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct S8(pub [F8; spectrum::LANES]);

/// Lane masks: all bits set where a comparison held, none where it failed (a vector
/// compare's result, so that a selection is bit operations).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct M8(pub [u32; LANES]);

/// Arithmetic shared by one value and a lane of values, so that a formula written once
/// performs the same operations in both.
pub trait Arith:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self>
{
    fn constant(v: f32) -> Self;
}

impl Arith for f32 {
    #[inline(always)]
    fn constant(v: f32) -> f32 {
        v
    }
}

impl Arith for F8 {
    #[inline(always)]
    fn constant(v: f32) -> F8 {
        F8::splat(v)
    }
}

/// A number a reflection model is written against: one `f32` (the model's `eval`) or eight
/// lanes (its `eval_lanes`), with its directions, spectra and masks. Branches become masks:
/// a lane outside a mask keeps what the one-value code's early return gives (zero).
pub trait Real: Arith {
    /// Which lanes a condition holds in (`bool` for one value).
    type Mask: Copy + BitAnd<Output = Self::Mask> + Not<Output = Self::Mask>;
    /// A direction per lane (glam's `Vec3` for one value).
    type Vector: Copy + Direction<Self>;
    /// A spectrum per lane.
    type Spectrum: Copy;

    /// The lanes where `self <= o` (false where either is NaN).
    fn le(self, o: Self) -> Self::Mask;
    /// True when no lane of the mask is set.
    fn none(m: Self::Mask) -> bool;
    /// `f32::max` in each lane (the other operand where one is NaN).
    fn max(self, o: Self) -> Self;
    /// `self.powf(n)` in the lanes of `m` (one libm call each), zero in the others.
    fn powf_where(self, n: f32, m: Self::Mask) -> Self;
    /// `s + Spectrum::splat(v)` in each lane.
    fn spectrum_plus(s: Spectrum, v: Self) -> Self::Spectrum;
    /// `s` in every lane.
    fn spectrum(s: Spectrum) -> Self::Spectrum;
    /// `s` in the lanes of `m`, `Spectrum::ZERO` in the others.
    fn spectrum_where(m: Self::Mask, s: Self::Spectrum) -> Self::Spectrum;
    /// `Spectrum::ZERO` in every lane.
    fn spectrum_zero() -> Self::Spectrum;
}

/// The lanes where `!(v <= 0)`: above zero, or NaN (where a one-value `if v <= 0.0 {
/// return }` does not return).
#[inline(always)]
pub fn above<R: Real>(v: R) -> R::Mask {
    !v.le(R::constant(0.0))
}

/// The lanes of `active` where both `wo` and `wi` are [`above`] the horizon, or `None`
/// where no lane is: a reflection model's prologue, whose one-value form returns zero
/// below the horizon.
#[inline(always)]
pub fn both_above<R: Real>(wo: &R::Vector, wi: &R::Vector, active: R::Mask) -> Option<R::Mask> {
    let lit = active & above(wo.z()) & above(wi.z());
    if R::none(lit) {
        None
    } else {
        Some(lit)
    }
}

/// A direction's operations as glam's `Vec3` performs them.
pub trait Direction<R>: Copy {
    fn z(&self) -> R;
    /// glam's `dot`.
    fn dot(&self, o: &Self) -> R;
    /// glam's `+`.
    fn plus(&self, o: &Self) -> Self;
    /// glam's `normalize` (times `1 / length`; no check).
    fn normalize(&self) -> Self;
    /// [`crate::math::reflect`] about the normal `n`.
    fn reflect(&self, n: Vec3) -> Self;
}

impl Real for f32 {
    type Mask = bool;
    type Vector = Vec3;
    type Spectrum = Spectrum;

    #[inline(always)]
    fn le(self, o: f32) -> bool {
        self <= o
    }
    #[inline(always)]
    fn none(m: bool) -> bool {
        !m
    }
    #[inline(always)]
    fn max(self, o: f32) -> f32 {
        f32::max(self, o)
    }
    #[inline(always)]
    fn powf_where(self, n: f32, m: bool) -> f32 {
        if m {
            self.powf(n)
        } else {
            0.0
        }
    }
    #[inline(always)]
    fn spectrum_plus(s: Spectrum, v: f32) -> Spectrum {
        s + Spectrum::splat(v)
    }
    #[inline(always)]
    fn spectrum(s: Spectrum) -> Spectrum {
        s
    }
    #[inline(always)]
    fn spectrum_where(m: bool, s: Spectrum) -> Spectrum {
        if m {
            s
        } else {
            Spectrum::ZERO
        }
    }
    #[inline(always)]
    fn spectrum_zero() -> Spectrum {
        Spectrum::ZERO
    }
}

impl Direction<f32> for Vec3 {
    #[inline(always)]
    fn z(&self) -> f32 {
        self.z
    }
    #[inline(always)]
    fn dot(&self, o: &Vec3) -> f32 {
        Vec3::dot(*self, *o)
    }
    #[inline(always)]
    fn plus(&self, o: &Vec3) -> Vec3 {
        *self + *o
    }
    #[inline(always)]
    fn normalize(&self) -> Vec3 {
        Vec3::normalize(*self)
    }
    #[inline(always)]
    fn reflect(&self, n: Vec3) -> Vec3 {
        crate::math::reflect(*self, n)
    }
}

impl Real for F8 {
    type Mask = M8;
    type Vector = V8;
    type Spectrum = S8;

    #[inline(always)]
    fn le(self, o: F8) -> M8 {
        self.test(o, |a, b| a <= b)
    }
    #[inline(always)]
    fn none(m: M8) -> bool {
        m.0.iter().fold(0, |a, b| a | b) == 0
    }
    #[inline(always)]
    fn max(self, o: F8) -> F8 {
        self.zip(o, f32::max)
    }
    #[inline(always)]
    fn powf_where(self, n: f32, m: M8) -> F8 {
        let mut out = F8::splat(0.0);
        for l in m.lanes() {
            out.0[l] = self.0[l].powf(n);
        }
        out
    }
    #[inline(always)]
    fn spectrum_plus(s: Spectrum, v: F8) -> S8 {
        S8(s.0.map(|c| F8::splat(c) + v))
    }
    #[inline(always)]
    fn spectrum(s: Spectrum) -> S8 {
        S8::splat(s)
    }
    #[inline(always)]
    fn spectrum_where(m: M8, s: S8) -> S8 {
        S8::pick(m, &s, &S8::ZERO)
    }
    #[inline(always)]
    fn spectrum_zero() -> S8 {
        S8::ZERO
    }
}

impl Direction<F8> for V8 {
    #[inline(always)]
    fn z(&self) -> F8 {
        self.z
    }
    #[inline(always)]
    fn dot(&self, o: &V8) -> F8 {
        V8::dot(self, o)
    }
    #[inline(always)]
    fn plus(&self, o: &V8) -> V8 {
        self.add(o)
    }
    #[inline(always)]
    fn normalize(&self) -> V8 {
        self.scale(self.dot(self).map(|d| 1.0 / d.sqrt()))
    }
    /// `2 w.n n - w`: glam's `f32 * Vec3`, then `-`.
    #[inline(always)]
    fn reflect(&self, n: Vec3) -> V8 {
        let twice = F8::splat(2.0) * self.dot(&V8::splat(n));
        V8::splat(n).scale(twice).sub(self)
    }
}

impl F8 {
    #[inline(always)]
    pub fn splat(v: f32) -> F8 {
        F8([v; LANES])
    }

    #[inline(always)]
    pub fn map(self, f: impl Fn(f32) -> f32) -> F8 {
        F8(std::array::from_fn(|i| f(self.0[i])))
    }

    #[inline(always)]
    pub fn zip(self, o: F8, f: impl Fn(f32, f32) -> f32) -> F8 {
        F8(std::array::from_fn(|i| f(self.0[i], o.0[i])))
    }

    /// Lanes where `f(self, o)` holds.
    #[inline(always)]
    pub fn test(self, o: F8, f: impl Fn(f32, f32) -> bool) -> M8 {
        M8(std::array::from_fn(|i| {
            if f(self.0[i], o.0[i]) {
                u32::MAX
            } else {
                0
            }
        }))
    }

    /// Lanes that are finite and above zero (`v.is_finite() && v > 0.0`), tested on the
    /// bits as integers: positive finite floats are the bit patterns 1 to 0x7f7f_ffff. (The
    /// compiler turns the float form into a classification lane by lane, about twelve
    /// scalar instructions a lane.)
    #[inline(always)]
    pub fn positive_finite(self) -> M8 {
        M8(self.0.map(|v| {
            if v.to_bits().wrapping_sub(1) < 0x7f7f_ffff {
                u32::MAX
            } else {
                0
            }
        }))
    }

    /// `a` where the mask is set, else `b`, lane by lane.
    #[inline(always)]
    pub fn pick(m: M8, a: F8, b: F8) -> F8 {
        F8(std::array::from_fn(|i| {
            f32::from_bits((a.0[i].to_bits() & m.0[i]) | (b.0[i].to_bits() & !m.0[i]))
        }))
    }
}

macro_rules! lanewise {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for F8 {
            type Output = F8;
            #[inline(always)]
            fn $f(self, o: F8) -> F8 {
                self.zip(o, |a, b| a $op b)
            }
        }
    };
}
lanewise!(Add, add, +);
lanewise!(Sub, sub, -);
lanewise!(Mul, mul, *);
lanewise!(Div, div, /);

impl Neg for F8 {
    type Output = F8;
    #[inline(always)]
    fn neg(self) -> F8 {
        self.map(|v| -v)
    }
}

impl M8 {
    pub const NONE: M8 = M8([0; LANES]);
    pub const ALL: M8 = M8([u32::MAX; LANES]);

    /// The mask of the lanes where `f(lane)` holds.
    #[inline(always)]
    pub fn from_fn(f: impl Fn(usize) -> bool) -> M8 {
        M8(std::array::from_fn(|l| if f(l) { u32::MAX } else { 0 }))
    }

    /// The first `len` lanes.
    #[inline(always)]
    pub fn first(len: usize) -> M8 {
        M8::from_fn(|l| l < len)
    }

    #[inline(always)]
    pub fn is_set(self, l: usize) -> bool {
        self.0[l] != 0
    }

    /// The set lanes, in order.
    #[inline(always)]
    pub fn lanes(self) -> impl Iterator<Item = usize> {
        (0..LANES).filter(move |&l| self.0[l] != 0)
    }
}

impl BitAnd for M8 {
    type Output = M8;
    #[inline(always)]
    fn bitand(self, o: M8) -> M8 {
        M8(std::array::from_fn(|l| self.0[l] & o.0[l]))
    }
}

impl Not for M8 {
    type Output = M8;
    #[inline(always)]
    fn not(self) -> M8 {
        M8(self.0.map(|m| !m))
    }
}

impl V8 {
    #[inline(always)]
    pub fn splat(v: Vec3) -> V8 {
        V8 {
            x: F8::splat(v.x),
            y: F8::splat(v.y),
            z: F8::splat(v.z),
        }
    }

    #[inline(always)]
    pub fn get(&self, l: usize) -> Vec3 {
        Vec3::new(self.x.0[l], self.y.0[l], self.z.0[l])
    }

    /// glam's `dot`: `(x x' + y y') + z z'`.
    #[inline(always)]
    pub fn dot(&self, o: &V8) -> F8 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    /// Each lane's vector times its lane of `k` (glam's `Vec3 * f32`).
    #[inline(always)]
    pub fn scale(&self, k: F8) -> V8 {
        V8 {
            x: self.x * k,
            y: self.y * k,
            z: self.z * k,
        }
    }

    #[inline(always)]
    pub fn add(&self, o: &V8) -> V8 {
        V8 {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }

    #[inline(always)]
    pub fn sub(&self, o: &V8) -> V8 {
        V8 {
            x: self.x - o.x,
            y: self.y - o.y,
            z: self.z - o.z,
        }
    }

    #[inline(always)]
    pub fn neg(&self) -> V8 {
        V8 {
            x: -self.x,
            y: -self.y,
            z: -self.z,
        }
    }

    #[inline(always)]
    pub fn pick(m: M8, a: &V8, b: &V8) -> V8 {
        V8 {
            x: F8::pick(m, a.x, b.x),
            y: F8::pick(m, a.y, b.y),
            z: F8::pick(m, a.z, b.z),
        }
    }
}

impl S8 {
    pub const ZERO: S8 = S8([F8([0.0; LANES]); spectrum::LANES]);

    /// `s` in every lane.
    #[inline(always)]
    pub fn splat(s: Spectrum) -> S8 {
        S8(s.0.map(F8::splat))
    }

    /// The eight spectra, lane l from `s[l]`.
    #[inline(always)]
    pub fn from_lanes(s: &[Spectrum; LANES]) -> S8 {
        S8(std::array::from_fn(|c| {
            F8(std::array::from_fn(|l| s[l].0[c]))
        }))
    }

    /// The eight spectra, `[l]` from lane l.
    #[inline(always)]
    pub fn to_lanes(&self) -> [Spectrum; LANES] {
        std::array::from_fn(|l| self.get(l))
    }

    #[inline(always)]
    pub fn get(&self, l: usize) -> Spectrum {
        Spectrum(std::array::from_fn(|c| self.0[c].0[l]))
    }

    #[inline(always)]
    pub fn set(&mut self, l: usize, s: Spectrum) {
        for c in 0..spectrum::LANES {
            self.0[c].0[l] = s.0[c];
        }
    }

    /// `a` where the mask is set, else `b`, lane by lane.
    #[inline(always)]
    pub fn pick(m: M8, a: &S8, b: &S8) -> S8 {
        // A loop, not a nested `from_fn`: the compiler leaves the latter out of line.
        let mut out = *b;
        for (o, a) in out.0.iter_mut().zip(&a.0) {
            *o = F8::pick(m, *a, *o);
        }
        out
    }

    /// `Spectrum::sanitized` in every lane: a value that is not finite and above zero
    /// becomes zero.
    #[inline(always)]
    pub fn sanitized(&self) -> S8 {
        S8(self
            .0
            .map(|c| F8::pick(c.positive_finite(), c, F8::splat(0.0))))
    }

    /// Each lane's spectrum times `k` (`Spectrum * f32`).
    #[inline(always)]
    pub fn scale(&self, k: f32) -> S8 {
        S8(self.0.map(|c| c * F8::splat(k)))
    }

    /// Channel by channel, `a + b`.
    #[inline(always)]
    pub fn add(&self, o: &S8) -> S8 {
        let mut out = *self;
        for (a, b) in out.0.iter_mut().zip(&o.0) {
            *a = *a + *b;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The integer test is the float one on the special values and on bit patterns spread
    /// over every exponent and both signs.
    #[test]
    fn positive_finite_is_is_finite_and_above_zero() {
        let mut values = vec![
            0.0,
            -0.0,
            f32::MIN_POSITIVE,
            f32::from_bits(1),
            -f32::from_bits(1),
            f32::MAX,
            f32::MIN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            -f32::NAN,
            f32::from_bits(0x7f80_0001),
            f32::from_bits(0xffff_ffff),
        ];
        let mut state = 0x9e37_79b9_u32;
        for _ in 0..200_000 {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            values.push(f32::from_bits(state));
        }
        for chunk in values.chunks(LANES) {
            let mut lanes = F8::splat(1.0);
            lanes.0[..chunk.len()].copy_from_slice(chunk);
            let mask = lanes.positive_finite();
            let spectra = S8([lanes, -lanes, lanes, F8::splat(0.5)]).sanitized();
            for (l, v) in lanes.0.iter().enumerate() {
                let want = v.is_finite() && *v > 0.0;
                assert_eq!(mask.is_set(l), want, "{v:e} ({:#x})", v.to_bits());
                let scalar = Spectrum([*v, -*v, *v, 0.5]).sanitized();
                assert_eq!(
                    spectra.get(l).0.map(f32::to_bits),
                    scalar.0.map(f32::to_bits)
                );
            }
        }
    }
}
