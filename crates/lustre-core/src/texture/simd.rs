//! AVX2 building blocks of the lane lookups ([`super::lane_image`], [`super::lane_patterns`]):
//! eight texture points loaded as structure of arrays, the one-point code's f32 and f64
//! operations on four or eight lanes at once with its exact semantics (comparisons,
//! `max`, `clamp`, floors and conversions written so that each lane has the bits the
//! scalar operation gives), and the level of detail's log2 on four lanes.
//!
//! Every function here is `#[target_feature(enable = "avx2")]`, reached only after
//! [`avx2`] reports the processor has it. No fused multiply-add is used anywhere (the
//! feature is not enabled), so each product and sum rounds as the scalar code's does.

#![cfg(target_arch = "x86_64")]

use super::mip::{LOG2_SERIES, MANTISSA, ONE};
use super::TexPoint;
use crate::lanes::{LANES, M8};
use std::arch::x86_64::*;

/// The processor runs AVX2 (detected once, cached by `std`).
#[inline]
pub(super) fn avx2() -> bool {
    std::arch::is_x86_feature_detected!("avx2")
}

/// Eight texture points, field by field (f32, one lane each).
#[derive(Clone, Copy)]
pub(super) struct Points8 {
    pub(super) u: __m256,
    pub(super) v: __m256,
    pub(super) dxu: __m256,
    pub(super) dxv: __m256,
    pub(super) dyu: __m256,
    pub(super) dyv: __m256,
}

const _: () = {
    assert!(std::mem::size_of::<TexPoint>() == 24);
    assert!(std::mem::offset_of!(TexPoint, duv_dx) == 8);
    assert!(std::mem::offset_of!(TexPoint, duv_dy) == 16);
};

impl Points8 {
    /// The points' fields gathered (a `TexPoint` is six f32 in `repr(C)` order).
    #[target_feature(enable = "avx2")]
    #[inline]
    pub(super) fn load(points: &[TexPoint; LANES]) -> Points8 {
        let base = points.as_ptr() as *const f32;
        let index = _mm256_setr_epi32(0, 6, 12, 18, 24, 30, 36, 42);
        // SAFETY: every index + k (k < 6) is a field of one of the eight points.
        let field = |k: usize| unsafe { _mm256_i32gather_ps::<4>(base.add(k), index) };
        Points8 {
            u: field(0),
            v: field(1),
            dxu: field(2),
            dxv: field(3),
            dyu: field(4),
            dyv: field(5),
        }
    }
}

/// The low (lanes 0-3) and high (lanes 4-7) halves of eight f32 lanes, as f64.
#[target_feature(enable = "avx2")]
#[inline]
pub(super) fn widen(x: __m256) -> [__m256d; 2] {
    [
        _mm256_cvtps_pd(_mm256_castps256_ps128(x)),
        _mm256_cvtps_pd(_mm256_extractf128_ps::<1>(x)),
    ]
}

/// `if x.is_finite() { x } else { 0.0 }` on eight f32 lanes.
#[target_feature(enable = "avx2")]
#[inline]
pub(super) fn finite_or_zero_ps(x: __m256) -> __m256 {
    let abs = _mm256_andnot_ps(_mm256_set1_ps(-0.0), x);
    let finite = _mm256_cmp_ps::<_CMP_LT_OQ>(abs, _mm256_set1_ps(f32::INFINITY));
    _mm256_and_ps(x, finite)
}

/// `a.max(b)` on eight f32 lanes: the other where one is NaN (for equal zeros of either
/// sign the scalar may return either; the callers' inputs are absolute values).
#[target_feature(enable = "avx2")]
#[inline]
pub(super) fn max_num_ps(a: __m256, b: __m256) -> __m256 {
    let m = _mm256_max_ps(a, b);
    _mm256_blendv_ps(m, a, _mm256_cmp_ps::<_CMP_UNORD_Q>(b, b))
}

/// `a.max(b)` on four f64 lanes (as [`max_num_ps`]).
#[target_feature(enable = "avx2")]
#[inline]
pub(super) fn max_num(a: __m256d, b: __m256d) -> __m256d {
    let m = _mm256_max_pd(a, b);
    _mm256_blendv_pd(m, a, _mm256_cmp_pd::<_CMP_UNORD_Q>(b, b))
}

/// `|x|` on eight f32 lanes.
#[target_feature(enable = "avx2")]
#[inline]
pub(super) fn abs_ps(x: __m256) -> __m256 {
    _mm256_andnot_ps(_mm256_set1_ps(-0.0), x)
}

/// `|x|` on four f64 lanes.
#[target_feature(enable = "avx2")]
#[inline]
pub(super) fn abs(x: __m256d) -> __m256d {
    _mm256_andnot_pd(_mm256_set1_pd(-0.0), x)
}

/// `x.is_finite()` on four f64 lanes (all bits set where true).
#[target_feature(enable = "avx2")]
#[inline]
pub(super) fn is_finite(x: __m256d) -> __m256d {
    _mm256_cmp_pd::<_CMP_LT_OQ>(abs(x), _mm256_set1_pd(f64::INFINITY))
}

/// `if m { a } else { b }` lane by lane.
#[target_feature(enable = "avx2")]
#[inline]
pub(super) fn select(m: __m256d, a: __m256d, b: __m256d) -> __m256d {
    _mm256_blendv_pd(b, a, m)
}

/// `x.clamp(lo, hi)` with its semantics (a NaN stays NaN; `x` itself where inside).
#[target_feature(enable = "avx2")]
#[inline]
pub(super) fn clamp(x: __m256d, lo: f64, hi: f64) -> __m256d {
    let (lo, hi) = (_mm256_set1_pd(lo), _mm256_set1_pd(hi));
    let x = select(_mm256_cmp_pd::<_CMP_LT_OQ>(x, lo), lo, x);
    select(_mm256_cmp_pd::<_CMP_GT_OQ>(x, hi), hi, x)
}

/// `x.floor()` with a zero's sign made +0, as the scalar code's floors give it (they
/// truncate to an integer and back).
#[target_feature(enable = "avx2")]
#[inline]
pub(super) fn floor(x: __m256d) -> __m256d {
    _mm256_add_pd(
        _mm256_round_pd::<{ _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC }>(x),
        _mm256_setzero_pd(),
    )
}

/// 1.5 * 2^52: added to an integer-valued f64 of magnitude under 2^51, its bits minus this
/// constant's bits are the integer.
const INT_MAGIC: f64 = 6_755_399_441_055_744.0;

/// An integer-valued `x` with |x| < 2^51 as i64 lanes (exact).
#[target_feature(enable = "avx2")]
#[inline]
pub(super) fn to_i64(x: __m256d) -> __m256i {
    let m = _mm256_set1_pd(INT_MAGIC);
    _mm256_sub_epi64(
        _mm256_castpd_si256(_mm256_add_pd(x, m)),
        _mm256_castpd_si256(m),
    )
}

/// Whether an integer-valued `x` with |x| < 2^51 is odd (all bits set where it is), as
/// f64 lane masks.
#[target_feature(enable = "avx2")]
#[inline]
pub(super) fn is_odd(x: __m256d) -> __m256d {
    let bit = _mm256_and_si256(to_i64(x), _mm256_set1_epi64x(1));
    _mm256_castsi256_pd(_mm256_cmpeq_epi64(bit, _mm256_set1_epi64x(1)))
}

/// The eight lanes' masks as [`M8`]'s lane order from the two halves' f64 masks.
#[target_feature(enable = "avx2")]
#[inline]
pub(super) fn lane_bits(halves: [__m256d; 2]) -> u32 {
    (_mm256_movemask_pd(halves[0]) | _mm256_movemask_pd(halves[1]) << 4) as u32
}

/// The lanes of `m` as a bit mask (bit l for lane l).
#[inline]
pub(super) fn mask_bits(m: M8) -> u32 {
    m.lanes().fold(0, |b, l| b | 1 << l)
}

/// `out[l][k] = channels[k][l]` for the lanes `l` of `bits`.
#[target_feature(enable = "avx2")]
#[inline]
pub(super) fn store_lanes<const N: usize>(
    channels: &[[__m256d; 2]; N],
    bits: u32,
    out: &mut [[f64; N]; LANES],
) {
    if N == 1 {
        // One channel: `out` is eight f64 in lane order, written under the lanes' masks.
        let bits = _mm256_set1_epi64x(bits as i64);
        let mask = |lanes: __m256i| _mm256_cmpeq_epi64(_mm256_and_si256(bits, lanes), lanes);
        let base = out.as_mut_ptr() as *mut f64;
        // SAFETY: `[[f64; 1]; 8]` is eight contiguous f64; each half writes four of them,
        // only its masked lanes.
        unsafe {
            _mm256_maskstore_pd(base, mask(_mm256_setr_epi64x(1, 2, 4, 8)), channels[0][0]);
            let high = mask(_mm256_setr_epi64x(16, 32, 64, 128));
            _mm256_maskstore_pd(base.add(4), high, channels[0][1]);
        }
        return;
    }
    let mut lanes = [[0.0f64; LANES]; N];
    for (dst, src) in lanes.iter_mut().zip(channels) {
        // SAFETY: each half is four f64 stored into four of the eight slots.
        unsafe {
            _mm256_storeu_pd(dst.as_mut_ptr(), src[0]);
            _mm256_storeu_pd(dst.as_mut_ptr().add(4), src[1]);
        }
    }
    let mut rest = bits;
    while rest != 0 {
        let l = rest.trailing_zeros() as usize;
        rest &= rest - 1;
        for (k, o) in out[l].iter_mut().enumerate() {
            *o = lanes[k][l];
        }
    }
}

/// [`super::mip::lod_log2`] on four lanes, by its operations in its order (its bits).
#[target_feature(enable = "avx2")]
#[inline]
pub(super) fn lod_log2(x: __m256d) -> __m256d {
    let bits = _mm256_castpd_si256(x);
    // The biased exponent as f64: its bits ORed into 2^52's mantissa, less 2^52 (exact).
    let two52 = _mm256_set1_pd(4_503_599_627_370_496.0);
    let biased = _mm256_or_si256(_mm256_srli_epi64::<52>(bits), _mm256_castpd_si256(two52));
    let e = _mm256_sub_pd(_mm256_castsi256_pd(biased), two52);
    let e = _mm256_sub_pd(e, _mm256_set1_pd(1023.0));
    let mantissa = _mm256_and_si256(bits, _mm256_set1_epi64x(MANTISSA as i64));
    let m = _mm256_castsi256_pd(_mm256_or_si256(mantissa, _mm256_set1_epi64x(ONE as i64)));
    let high = _mm256_cmp_pd::<_CMP_GT_OQ>(m, _mm256_set1_pd(std::f64::consts::SQRT_2));
    let m = select(high, _mm256_mul_pd(m, _mm256_set1_pd(0.5)), m);
    let e = select(high, _mm256_add_pd(e, _mm256_set1_pd(1.0)), e);
    let one = _mm256_set1_pd(1.0);
    let s = _mm256_div_pd(_mm256_sub_pd(m, one), _mm256_add_pd(m, one));
    let s2 = _mm256_mul_pd(s, s);
    let mut p = _mm256_set1_pd(LOG2_SERIES[LOG2_SERIES.len() - 1]);
    for c in LOG2_SERIES.iter().rev().skip(1) {
        p = _mm256_add_pd(_mm256_mul_pd(p, s2), _mm256_set1_pd(*c));
    }
    _mm256_add_pd(e, _mm256_mul_pd(s, p))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lanes_log2_has_the_one_point_bits() {
        if !avx2() {
            return;
        }
        let mut x = 1.0f64;
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        for i in 0..200_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let lanes: [f64; 4] = std::array::from_fn(|k| match (i + k) % 4 {
                0 => 1.0 + (state >> 11) as f64 / (1u64 << 53) as f64 * 1e12,
                1 => f64::from_bits(0x3ff0_0000_0000_0000 | (state >> 12)) * 2f64.powi(k as i32),
                2 => {
                    x *= 1.000_37;
                    x
                }
                _ => std::f64::consts::SQRT_2 * (1.0 + (state >> 40) as f64 * 1e-16),
            });
            // SAFETY: AVX2 is present (checked above).
            let got: [f64; 4] = unsafe {
                let mut out = [0.0; 4];
                _mm256_storeu_pd(out.as_mut_ptr(), lod_log2(_mm256_loadu_pd(lanes.as_ptr())));
                out
            };
            for k in 0..4 {
                let want = super::super::mip::lod_log2(lanes[k]);
                assert_eq!(got[k].to_bits(), want.to_bits(), "{}", lanes[k]);
            }
        }
    }
}
