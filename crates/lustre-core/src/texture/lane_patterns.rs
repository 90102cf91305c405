//! The checker's and the grid's weights at eight points at once (AVX2, each half of four
//! lanes in f64), by the operations of [`super::procedural`] in its order, so each lane has
//! the one-point weight's bits; then a pattern of two constant inputs blended on the lanes
//! too, and one with other inputs blended lane by lane by [`super::blend`].
//!
//! The checker's weight is its box filter in floats ([`super::procedural`]'s
//! `box_filtered_checker`, whose bits the one-point weight's integer cells give): every
//! branch computed on every lane and the lane's own selected. A cell's parity is read from
//! the bits of its floor plus 1.5 * 2^52, exact for a floor under 2^51 in magnitude; a lane
//! whose u or v is 2^50 or more is left to the one-point lookup.

#![cfg(target_arch = "x86_64")]

use super::lane_image::avx2::transform;
use super::simd::*;
use super::{blend, Filter, TexPoint, Texture, UvTransform};
use crate::lanes::{LANES, M8};
use std::arch::x86_64::*;

/// The texture points' coordinates and the footprints' half-widths along u and v, as
/// [`super::procedural`]'s `coord` and `half_widths` give them, each half of four lanes.
struct Footprints {
    u: [__m256d; 2],
    v: [__m256d; 2],
    du: [__m256d; 2],
    dv: [__m256d; 2],
}

impl Footprints {
    #[target_feature(enable = "avx2")]
    #[inline]
    fn of(q: &Points8) -> Footprints {
        let half_width = |a: __m256, b: __m256| {
            let d = widen(max_num_ps(abs_ps(a), abs_ps(b)));
            d.map(|d| select(is_finite(d), d, _mm256_set1_pd(1e30)))
        };
        Footprints {
            u: widen(finite_or_zero_ps(q.u)),
            v: widen(finite_or_zero_ps(q.v)),
            du: half_width(q.dxu, q.dyu),
            dv: half_width(q.dxv, q.dyv),
        }
    }
}

/// 1.0 where `m`, else 0.0.
#[target_feature(enable = "avx2")]
#[inline]
fn one_where(m: __m256d) -> __m256d {
    _mm256_and_pd(m, _mm256_set1_pd(1.0))
}

/// The checker's `b` weight on four lanes (see the module's comment).
#[target_feature(enable = "avx2")]
#[inline]
fn checker_weight(u: __m256d, v: __m256d, du: __m256d, dv: __m256d, filter: Filter) -> __m256d {
    let differ = |a: __m256d, b: __m256d| one_where(_mm256_xor_pd(is_odd(a), is_odd(b)));
    if filter == Filter::Bilinear {
        return differ(floor(u), floor(v));
    }
    let (u0, v0) = (floor(_mm256_sub_pd(u, du)), floor(_mm256_sub_pd(v, dv)));
    let (u1, v1) = (floor(_mm256_add_pd(u, du)), floor(_mm256_add_pd(v, dv)));
    let inside = _mm256_and_pd(
        _mm256_cmp_pd::<_CMP_EQ_OQ>(u0, u1),
        _mm256_cmp_pd::<_CMP_EQ_OQ>(v0, v1),
    );
    let one = _mm256_set1_pd(1.0);
    let wide = _mm256_or_pd(
        _mm256_cmp_pd::<_CMP_GE_OQ>(du, one),
        _mm256_cmp_pd::<_CMP_GE_OQ>(dv, one),
    );
    let half = _mm256_set1_pd(0.5);
    // Integral from 0 to x of the square wave that is 1 on odd cells.
    let odd_integral = |x: __m256d| {
        let x2 = _mm256_mul_pd(x, half);
        let f = floor(x2);
        let rest = max_num(
            _mm256_sub_pd(_mm256_sub_pd(x2, f), half),
            _mm256_setzero_pd(),
        );
        _mm256_add_pd(f, _mm256_mul_pd(_mm256_set1_pd(2.0), rest))
    };
    let fraction = |c: __m256d, d: __m256d| {
        let box_ = _mm256_div_pd(
            _mm256_sub_pd(
                odd_integral(_mm256_add_pd(c, d)),
                odd_integral(_mm256_sub_pd(c, d)),
            ),
            _mm256_mul_pd(_mm256_set1_pd(2.0), d),
        );
        let at_point = one_where(is_odd(floor(c)));
        select(
            _mm256_cmp_pd::<_CMP_EQ_OQ>(d, _mm256_setzero_pd()),
            at_point,
            box_,
        )
    };
    let cells = differ(u0, v0);
    // The fractions only where a lane's footprint straddles an edge and is under a cell.
    if _mm256_movemask_pd(_mm256_or_pd(inside, wide)) == 0b1111 {
        return select(inside, cells, half);
    }
    let (su, sv) = (fraction(u, du), fraction(v, dv));
    let mixed = _mm256_sub_pd(
        _mm256_add_pd(su, sv),
        _mm256_mul_pd(_mm256_mul_pd(_mm256_set1_pd(2.0), su), sv),
    );
    let filtered = select(wide, half, clamp(mixed, 0.0, 1.0));
    select(inside, cells, filtered)
}

/// The grid's line fraction along one axis on four lanes ([`super::procedural`]'s
/// `line_fraction`), `w` the clamped line width.
#[target_feature(enable = "avx2")]
#[inline]
fn line_fraction(c: __m256d, d: __m256d, w: f64, point: bool) -> __m256d {
    let (wv, half_w) = (_mm256_set1_pd(w), _mm256_set1_pd(w / 2.0));
    let y = _mm256_add_pd(c, half_w);
    let on_line = one_where(_mm256_cmp_pd::<_CMP_LT_OQ>(_mm256_sub_pd(y, floor(y)), wv));
    if point {
        return on_line;
    }
    let lo = _mm256_add_pd(_mm256_sub_pd(c, d), half_w);
    let hi = _mm256_add_pd(_mm256_add_pd(c, d), half_w);
    let (floor_lo, floor_hi) = (floor(lo), floor(hi));
    let integral = |y: __m256d, f: __m256d| {
        _mm256_add_pd(_mm256_mul_pd(f, wv), _mm256_min_pd(_mm256_sub_pd(y, f), wv))
    };
    let boxed = clamp(
        _mm256_div_pd(
            _mm256_sub_pd(integral(hi, floor_hi), integral(lo, floor_lo)),
            _mm256_mul_pd(_mm256_set1_pd(2.0), d),
        ),
        0.0,
        1.0,
    );
    let fill = _mm256_and_pd(
        _mm256_cmp_pd::<_CMP_EQ_OQ>(floor_lo, floor_hi),
        _mm256_cmp_pd::<_CMP_GE_OQ>(_mm256_sub_pd(lo, floor_lo), wv),
    );
    let boxed = select(fill, _mm256_setzero_pd(), boxed);
    let boxed = select(
        _mm256_cmp_pd::<_CMP_GE_OQ>(d, _mm256_set1_pd(1.0)),
        wv,
        boxed,
    );
    select(
        _mm256_cmp_pd::<_CMP_EQ_OQ>(d, _mm256_setzero_pd()),
        on_line,
        boxed,
    )
}

/// Which pattern, with its parameters.
#[derive(Clone, Copy)]
pub(super) enum Pattern {
    Checker(Filter),
    Grid { width: f64, filter: Filter },
}

/// A pattern of inputs `a` (weight 0) and `b` (weight 1) at `points[l]` for each lane `l`
/// of `active`, first `N` channels, into `out[l]`; the other lanes of `out` are left as
/// they are.
///
/// # Safety
/// The processor has AVX2.
#[target_feature(enable = "avx2")]
pub(super) unsafe fn eval<const N: usize>(
    pattern: Pattern,
    transform_: &UvTransform,
    [a, b]: [&Texture; 2],
    points: &[TexPoint; LANES],
    active: M8,
    out: &mut [[f64; N]; LANES],
    one_point: impl Fn(&TexPoint) -> [f64; N],
) {
    let q = transform(transform_, Points8::load(points));
    let f = Footprints::of(&q);
    let limit = _mm256_set1_pd((1u64 << 50) as f64);
    let mut weights = [_mm256_setzero_pd(); 2];
    let mut huge = [_mm256_setzero_pd(); 2];
    for h in 0..2 {
        weights[h] = match pattern {
            Pattern::Checker(filter) => {
                huge[h] = _mm256_cmp_pd::<_CMP_NLT_UQ>(max_num(abs(f.u[h]), abs(f.v[h])), limit);
                checker_weight(f.u[h], f.v[h], f.du[h], f.dv[h], filter)
            }
            Pattern::Grid { width, filter } => {
                let (w, point) = (width.clamp(0.0, 1.0), filter == Filter::Bilinear);
                let (lu, lv) = (
                    line_fraction(f.u[h], f.du[h], w, point),
                    line_fraction(f.v[h], f.dv[h], w, point),
                );
                _mm256_sub_pd(_mm256_add_pd(lu, lv), _mm256_mul_pd(lu, lv))
            }
        };
    }
    let bits = mask_bits(active);
    let one_point_lanes = bits & lane_bits(huge);
    let lanes = bits & !one_point_lanes;
    match (a, b) {
        (Texture::Constant(a), Texture::Constant(b)) => {
            let channels = weights.map(|w| {
                let (at_a, at_b) = (
                    _mm256_cmp_pd::<_CMP_LE_OQ>(w, _mm256_setzero_pd()),
                    _mm256_cmp_pd::<_CMP_GE_OQ>(w, _mm256_set1_pd(1.0)),
                );
                let channel: [__m256d; N] = std::array::from_fn(|k| {
                    let (x, y) = (_mm256_set1_pd(a.rgb[k]), _mm256_set1_pd(b.rgb[k]));
                    let lerp = _mm256_add_pd(x, _mm256_mul_pd(w, _mm256_sub_pd(y, x)));
                    select(at_a, x, select(at_b, y, lerp))
                });
                channel
            });
            let channels: [[__m256d; 2]; N] =
                std::array::from_fn(|k| [channels[0][k], channels[1][k]]);
            store_lanes::<N>(&channels, lanes, out);
        }
        _ => {
            let mut w = [0.0f64; LANES];
            // SAFETY: each half is four f64 stored into four of the eight slots.
            unsafe {
                _mm256_storeu_pd(w.as_mut_ptr(), weights[0]);
                _mm256_storeu_pd(w.as_mut_ptr().add(4), weights[1]);
            }
            let mut rest = lanes;
            while rest != 0 {
                let l = rest.trailing_zeros() as usize;
                rest &= rest - 1;
                out[l] = blend::<N>(a, b, w[l], &points[l]);
            }
        }
    }
    let mut rest = one_point_lanes;
    while rest != 0 {
        let l = rest.trailing_zeros() as usize;
        rest &= rest - 1;
        out[l] = one_point(&points[l]);
    }
}
