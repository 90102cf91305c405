//! Lanes of `f32`, the registers the triangle-packet test ([`super::wide::WoopRayPack`]) is
//! written in, in implementations with the same results bit for bit:
//!
//! * [`Avx2`]: eight lanes in one AVX register (`core::arch::x86_64`), loaded from one
//!   packet.
//! * [`Avx512`]: sixteen lanes in one AVX-512 register, loaded from two packets, so a pair of
//!   packets is tested by one instruction stream.
//! * [`Portable`]: plain arrays and lane loops of either width, for every other machine (the
//!   compiler turns the loops into SSE2 or NEON code).
//!
//! The intrinsic types' methods are `inline(always)` wrappers, so they must only run inside a
//! function compiled with the matching `#[target_feature]` (the ray queries' AVX2 build and
//! its AVX-512 pair loops, chosen at run time in `accel::Accel` through a [`Build`]): there
//! they become single instructions.
//!
//! All perform only IEEE-754 single-precision `+ - * /` and ordered comparisons lane by lane
//! (no fused multiply-add, no approximate reciprocal), so they round identically, and
//! identically to the scalar watertight test the tests check them against.

use std::ops::IndexMut;

/// Lanes of `f32` and their comparison masks.
pub trait Lanes: Copy {
    /// A lane mask: lane k set where the comparison held.
    type Mask: Copy;
    /// The lanes as an array (`[f32; 8]` or `[f32; 16]`).
    type Array: Copy + IndexMut<usize, Output = f32>;
    fn splat(v: f32) -> Self;
    fn from_array(a: &Self::Array) -> Self;
    fn to_array(self) -> Self::Array;
    fn add(self, o: Self) -> Self;
    fn sub(self, o: Self) -> Self;
    fn mul(self, o: Self) -> Self;
    /// Lane-wise minimum and maximum. Where only `self`'s lane is NaN every implementation
    /// gives `o`'s (`minps`/`maxps` give their second operand, `f32::min`/`max` the number;
    /// the slab tests rely on it, tested); where `o`'s lane is NaN they differ, and a
    /// caller's result must not depend on it.
    fn min(self, o: Self) -> Self;
    fn max(self, o: Self) -> Self;
    /// Each lane with its sign bit flipped where `s`'s lane has its sign bit set (exact:
    /// a negation where `s` is negative, -0 or a NaN with the bit).
    fn xor_sign(self, s: Self) -> Self;
    fn lt(self, o: Self) -> Self::Mask;
    fn gt(self, o: Self) -> Self::Mask;
    fn le(self, o: Self) -> Self::Mask;
    fn ge(self, o: Self) -> Self::Mask;
    fn eq(self, o: Self) -> Self::Mask;
    fn and(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    fn or(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    /// `!a & b`.
    fn and_not(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    /// Bit k of the result is lane k of the mask.
    fn bits(m: Self::Mask) -> u32;
}

/// Eight lanes: one packet's coordinate row, loaded with [`Lanes::from_array`].
pub trait Lanes8: Lanes<Array = [f32; 8]> {}
impl<T: Lanes<Array = [f32; 8]>> Lanes8 for T {}

/// Sixteen lanes, loaded from the same coordinate row of two packets (lanes 0..8 from the
/// first, 8..16 from the second).
pub trait Lanes16: Lanes<Array = [f32; 16]> {
    fn load2(a: &[f32; 8], b: &[f32; 8]) -> Self;
}

/// One build of the ray queries: its lane types, and whether it tests packets in pairs.
pub trait Build {
    type L8: Lanes8;
    type L16: Lanes16;
    /// Leaves and small bottom levels test two packets at a time with [`Build::L16`]
    /// (otherwise one at a time with [`Build::L8`]; the hits are the same).
    const PAIRS: bool;
}

/// The baseline build: portable lanes, one packet at a time.
pub struct BaselineBuild;
impl Build for BaselineBuild {
    type L8 = Portable<8>;
    type L16 = Portable<16>;
    const PAIRS: bool = false;
}

/// Lane loops over arrays (any target).
#[derive(Clone, Copy, Debug)]
pub struct Portable<const N: usize>([f32; N]);

impl<const N: usize> Portable<N> {
    #[inline(always)]
    fn zip(self, o: Self, f: impl Fn(f32, f32) -> f32) -> Self {
        Portable(std::array::from_fn(|i| f(self.0[i], o.0[i])))
    }
    #[inline(always)]
    fn cmp(self, o: Self, f: impl Fn(f32, f32) -> bool) -> u32 {
        let mut m = 0;
        for i in 0..N {
            m |= (f(self.0[i], o.0[i]) as u32) << i;
        }
        m
    }
}

impl<const N: usize> Lanes for Portable<N>
where
    [f32; N]: IndexMut<usize, Output = f32>,
{
    type Mask = u32;
    type Array = [f32; N];
    #[inline(always)]
    fn splat(v: f32) -> Self {
        Portable([v; N])
    }
    #[inline(always)]
    fn from_array(a: &[f32; N]) -> Self {
        Portable(*a)
    }
    #[inline(always)]
    fn to_array(self) -> [f32; N] {
        self.0
    }
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        self.zip(o, |a, b| a + b)
    }
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        self.zip(o, |a, b| a - b)
    }
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        self.zip(o, |a, b| a * b)
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        self.zip(o, f32::min)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        self.zip(o, f32::max)
    }
    #[inline(always)]
    fn xor_sign(self, s: Self) -> Self {
        self.zip(s, |a, s| {
            f32::from_bits(a.to_bits() ^ (s.to_bits() & 0x8000_0000))
        })
    }
    #[inline(always)]
    fn lt(self, o: Self) -> u32 {
        self.cmp(o, |a, b| a < b)
    }
    #[inline(always)]
    fn gt(self, o: Self) -> u32 {
        self.cmp(o, |a, b| a > b)
    }
    #[inline(always)]
    fn le(self, o: Self) -> u32 {
        self.cmp(o, |a, b| a <= b)
    }
    #[inline(always)]
    fn ge(self, o: Self) -> u32 {
        self.cmp(o, |a, b| a >= b)
    }
    #[inline(always)]
    fn eq(self, o: Self) -> u32 {
        self.cmp(o, |a, b| a == b)
    }
    #[inline(always)]
    fn and(a: u32, b: u32) -> u32 {
        a & b
    }
    #[inline(always)]
    fn or(a: u32, b: u32) -> u32 {
        a | b
    }
    #[inline(always)]
    fn and_not(a: u32, b: u32) -> u32 {
        // b holds only the N lane bits, so the complement adds none.
        !a & b
    }
    #[inline(always)]
    fn bits(m: u32) -> u32 {
        m
    }
}

impl Lanes16 for Portable<16> {
    #[inline(always)]
    fn load2(a: &[f32; 8], b: &[f32; 8]) -> Self {
        Portable(std::array::from_fn(|i| if i < 8 { a[i] } else { b[i - 8] }))
    }
}

#[cfg(target_arch = "x86_64")]
pub use avx2::{Avx2, Avx2Build};
#[cfg(target_arch = "x86_64")]
pub use avx512::{Avx512, Avx512Build};

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{Build, Lanes, Portable};
    use core::arch::x86_64::*;

    /// The AVX2 build: AVX2 lanes, one packet at a time.
    pub struct Avx2Build;
    impl Build for Avx2Build {
        type L8 = Avx2;
        type L16 = Portable<16>;
        const PAIRS: bool = false;
    }

    /// One AVX register. Only for code compiled with AVX2 enabled (see the module notes).
    #[derive(Clone, Copy, Debug)]
    pub struct Avx2(__m256);

    // SAFETY (every method): the intrinsics need AVX, which the caller guarantees by
    // running them only inside `#[target_feature(enable = "avx2")]` functions reached
    // after `is_x86_feature_detected!("avx2")`.
    impl Lanes for Avx2 {
        type Mask = __m256;
        type Array = [f32; 8];
        #[inline(always)]
        fn splat(v: f32) -> Self {
            unsafe { Avx2(_mm256_set1_ps(v)) }
        }
        #[inline(always)]
        fn from_array(a: &[f32; 8]) -> Self {
            unsafe { Avx2(_mm256_loadu_ps(a.as_ptr())) }
        }
        #[inline(always)]
        fn to_array(self) -> [f32; 8] {
            let mut a = [0.0f32; 8];
            unsafe { _mm256_storeu_ps(a.as_mut_ptr(), self.0) };
            a
        }
        #[inline(always)]
        fn add(self, o: Self) -> Self {
            unsafe { Avx2(_mm256_add_ps(self.0, o.0)) }
        }
        #[inline(always)]
        fn sub(self, o: Self) -> Self {
            unsafe { Avx2(_mm256_sub_ps(self.0, o.0)) }
        }
        #[inline(always)]
        fn mul(self, o: Self) -> Self {
            unsafe { Avx2(_mm256_mul_ps(self.0, o.0)) }
        }
        #[inline(always)]
        fn min(self, o: Self) -> Self {
            unsafe { Avx2(_mm256_min_ps(self.0, o.0)) }
        }
        #[inline(always)]
        fn max(self, o: Self) -> Self {
            unsafe { Avx2(_mm256_max_ps(self.0, o.0)) }
        }
        #[inline(always)]
        fn xor_sign(self, s: Self) -> Self {
            unsafe {
                let sign = _mm256_and_ps(s.0, _mm256_set1_ps(-0.0));
                Avx2(_mm256_xor_ps(self.0, sign))
            }
        }
        // Ordered, non-signalling predicates: false where either lane is NaN, as the
        // scalar `<`, `>`, `<=`, `>=`, `==` are.
        #[inline(always)]
        fn lt(self, o: Self) -> __m256 {
            unsafe { _mm256_cmp_ps::<_CMP_LT_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn gt(self, o: Self) -> __m256 {
            unsafe { _mm256_cmp_ps::<_CMP_GT_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn le(self, o: Self) -> __m256 {
            unsafe { _mm256_cmp_ps::<_CMP_LE_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn ge(self, o: Self) -> __m256 {
            unsafe { _mm256_cmp_ps::<_CMP_GE_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn eq(self, o: Self) -> __m256 {
            unsafe { _mm256_cmp_ps::<_CMP_EQ_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn and(a: __m256, b: __m256) -> __m256 {
            unsafe { _mm256_and_ps(a, b) }
        }
        #[inline(always)]
        fn or(a: __m256, b: __m256) -> __m256 {
            unsafe { _mm256_or_ps(a, b) }
        }
        #[inline(always)]
        fn and_not(a: __m256, b: __m256) -> __m256 {
            unsafe { _mm256_andnot_ps(a, b) }
        }
        #[inline(always)]
        fn bits(m: __m256) -> u32 {
            unsafe { _mm256_movemask_ps(m) as u32 }
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod avx512 {
    use super::{Avx2, Build, Lanes, Lanes16};
    use core::arch::x86_64::*;

    /// The lanes of the AVX-512 pair loops (`accel::Accel::closest_pairs_avx512`): AVX2
    /// lanes for a packet left over, AVX-512 lanes for pairs.
    pub struct Avx512Build;
    impl Build for Avx512Build {
        type L8 = Avx2;
        type L16 = Avx512;
        const PAIRS: bool = true;
    }

    /// One AVX-512 register. Only for code compiled with AVX-512 F and DQ enabled.
    #[derive(Clone, Copy, Debug)]
    pub struct Avx512(__m512);

    // SAFETY (every method): the intrinsics need AVX-512 F (and DQ for the 256-bit insert),
    // which the caller guarantees by running them only inside functions compiled with those
    // features, reached after `is_x86_feature_detected!` reported both.
    impl Lanes16 for Avx512 {
        #[inline(always)]
        fn load2(a: &[f32; 8], b: &[f32; 8]) -> Self {
            unsafe {
                let lo = _mm512_castps256_ps512(_mm256_loadu_ps(a.as_ptr()));
                Avx512(_mm512_insertf32x8::<1>(lo, _mm256_loadu_ps(b.as_ptr())))
            }
        }
    }

    impl Lanes for Avx512 {
        type Mask = __mmask16;
        type Array = [f32; 16];
        #[inline(always)]
        fn splat(v: f32) -> Self {
            unsafe { Avx512(_mm512_set1_ps(v)) }
        }
        #[inline(always)]
        fn from_array(a: &[f32; 16]) -> Self {
            unsafe { Avx512(_mm512_loadu_ps(a.as_ptr())) }
        }
        #[inline(always)]
        fn to_array(self) -> [f32; 16] {
            let mut a = [0.0f32; 16];
            unsafe { _mm512_storeu_ps(a.as_mut_ptr(), self.0) };
            a
        }
        #[inline(always)]
        fn add(self, o: Self) -> Self {
            unsafe { Avx512(_mm512_add_ps(self.0, o.0)) }
        }
        #[inline(always)]
        fn sub(self, o: Self) -> Self {
            unsafe { Avx512(_mm512_sub_ps(self.0, o.0)) }
        }
        #[inline(always)]
        fn mul(self, o: Self) -> Self {
            unsafe { Avx512(_mm512_mul_ps(self.0, o.0)) }
        }
        #[inline(always)]
        fn min(self, o: Self) -> Self {
            unsafe { Avx512(_mm512_min_ps(self.0, o.0)) }
        }
        #[inline(always)]
        fn max(self, o: Self) -> Self {
            unsafe { Avx512(_mm512_max_ps(self.0, o.0)) }
        }
        #[inline(always)]
        fn xor_sign(self, s: Self) -> Self {
            unsafe {
                let sign = _mm512_and_ps(s.0, _mm512_set1_ps(-0.0));
                Avx512(_mm512_xor_ps(self.0, sign))
            }
        }
        // Ordered, non-signalling predicates, as in the AVX2 lanes.
        #[inline(always)]
        fn lt(self, o: Self) -> __mmask16 {
            unsafe { _mm512_cmp_ps_mask::<_CMP_LT_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn gt(self, o: Self) -> __mmask16 {
            unsafe { _mm512_cmp_ps_mask::<_CMP_GT_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn le(self, o: Self) -> __mmask16 {
            unsafe { _mm512_cmp_ps_mask::<_CMP_LE_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn ge(self, o: Self) -> __mmask16 {
            unsafe { _mm512_cmp_ps_mask::<_CMP_GE_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn eq(self, o: Self) -> __mmask16 {
            unsafe { _mm512_cmp_ps_mask::<_CMP_EQ_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn and(a: __mmask16, b: __mmask16) -> __mmask16 {
            a & b
        }
        #[inline(always)]
        fn or(a: __mmask16, b: __mmask16) -> __mmask16 {
            a | b
        }
        #[inline(always)]
        fn and_not(a: __mmask16, b: __mmask16) -> __mmask16 {
            !a & b
        }
        #[inline(always)]
        fn bits(m: __mmask16) -> u32 {
            m as u32
        }
    }
}
