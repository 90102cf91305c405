//! The checkerboard and the grid, point-sampled or box-filtered over the pixel footprint.
//!
//! The filtered checker is the closed form of Pharr, Jakob and Humphreys, *Physically Based
//! Rendering* (3rd ed., section 10.5.1): over the box [u - du, u + du] x [v - dv, v + dv]
//! the fraction of odd cells along each axis comes from the integral of the 1D square wave,
//! and a cell is odd in the sum exactly when one of its two axes is odd, so the fraction of
//! `b` is `su + sv - 2 su sv`. Past a footprint of one cell the answer is the mean, 1/2.
//! The grid uses the same separable box: the fraction of line along each axis, and a point
//! lies on a line when it does on either axis (`lu + lv - lu lv`).

use super::mip::floor;
use super::{Filter, TexPoint};

/// The footprint's half-widths along u and v.
#[inline]
fn half_widths(p: &TexPoint) -> (f64, f64) {
    let du = (p.duv_dx.x.abs()).max(p.duv_dy.x.abs()) as f64;
    let dv = (p.duv_dx.y.abs()).max(p.duv_dy.y.abs()) as f64;
    (sanitize(du), sanitize(dv))
}

#[inline]
fn sanitize(d: f64) -> f64 {
    if d.is_finite() {
        d
    } else {
        1e30
    }
}

#[inline]
fn coord(x: f32) -> f64 {
    if x.is_finite() {
        x as f64
    } else {
        0.0
    }
}

/// Whether an integer-valued `x` is odd (without a floating-point remainder; every float
/// from 2^53 up is an even integer).
#[inline]
fn odd(x: f64) -> bool {
    x.abs() < 9_007_199_254_740_992.0 && (x as i64) & 1 != 0
}

/// `floor(x)` as an integer where |x| < 4e15 (there the float floor is that integer
/// exactly), else None; without the saturating conversion's range and NaN tests.
#[inline(always)]
fn cell(x: f64) -> Option<i64> {
    if x.abs() < 4.0e15 {
        // SAFETY: |x| < 4e15 is finite and inside i64's range.
        let t = unsafe { x.to_int_unchecked::<i64>() };
        Some(t - ((t as f64) > x) as i64)
    } else {
        None
    }
}

/// The weight of the checker's `b` (1 on odd cells, 0 on even ones, a fraction filtered).
#[inline(always)]
pub fn checker_weight(p: &TexPoint, filter: Filter) -> f64 {
    let (u, v) = (coord(p.uv.x), coord(p.uv.y));
    let point = || (odd(floor(u)) != odd(floor(v))) as u8 as f64;
    if filter == Filter::Bilinear {
        return point();
    }
    let (du, dv) = half_widths(p);
    // The common case, a footprint inside one cell, in integers (the same cells and
    // parities as the floats below wherever every edge converts).
    if let (Some(u0), Some(u1), Some(v0), Some(v1)) =
        (cell(u - du), cell(u + du), cell(v - dv), cell(v + dv))
    {
        if u0 == u1 && v0 == v1 {
            return ((u0 ^ v0) & 1) as u8 as f64;
        }
    }
    box_filtered_checker(u, v, du, dv)
}

/// The checker's `b` weight box-filtered over the footprint `u ± du`, `v ± dv`, in floats
/// alone (every coordinate, however large).
#[inline]
fn box_filtered_checker(u: f64, v: f64, du: f64, dv: f64) -> f64 {
    let (u0, v0) = (floor(u - du), floor(v - dv));
    if u0 == floor(u + du) && v0 == floor(v + dv) {
        // The footprint is inside one cell, the point's own (u - du <= u <= u + du).
        return (odd(u0) != odd(v0)) as u8 as f64;
    }
    if du >= 1.0 || dv >= 1.0 {
        return 0.5;
    }
    // Integral from 0 to x of the square wave that is 1 on odd cells [2k + 1, 2k + 2).
    let odd_integral = |x: f64| floor(x / 2.0) + 2.0 * ((x / 2.0 - floor(x / 2.0)) - 0.5).max(0.0);
    let fraction = |c: f64, d: f64| {
        if d == 0.0 {
            odd(floor(c)) as u8 as f64
        } else {
            (odd_integral(c + d) - odd_integral(c - d)) / (2.0 * d)
        }
    };
    let (su, sv) = (fraction(u, du), fraction(v, dv));
    (su + sv - 2.0 * su * sv).clamp(0.0, 1.0)
}

/// The weight of the grid's line colour: lines of full width `width` centred on integer u
/// and on integer v.
#[inline(always)]
pub fn grid_line_weight(p: &TexPoint, width: f64, filter: Filter) -> f64 {
    let (u, v) = (coord(p.uv.x), coord(p.uv.y));
    let w = width.clamp(0.0, 1.0);
    let point = filter == Filter::Bilinear;
    let (du, dv) = half_widths(p);
    let (lu, lv) = (
        line_fraction(u, du, w, point),
        line_fraction(v, dv, w, point),
    );
    lu + lv - lu * lv
}

/// The fraction of the box [c - d, c + d] on the lines of width `w` centred on the
/// integers (the line indicator at c where `point` or d = 0).
#[inline(always)]
fn line_fraction(c: f64, d: f64, w: f64, point: bool) -> f64 {
    if point || d == 0.0 {
        let y = c + w / 2.0;
        (y - floor(y) < w) as u8 as f64
    } else if d >= 1.0 {
        w
    } else {
        // Integral from 0 to x of the line indicator (1 on [k - w/2, k + w/2)), from
        // y = x + w/2 and its floor.
        let integral = |y: f64, floor_y: f64| floor_y * w + (y - floor_y).min(w);
        let (lo, hi) = (c - d + w / 2.0, c + d + w / 2.0);
        let (floor_lo, floor_hi) = match (cell(lo), cell(hi)) {
            (Some(a), Some(b)) => (a as f64, b as f64),
            _ => (floor(lo), floor(hi)),
        };
        if floor_lo == floor_hi && lo - floor_lo >= w {
            // The box lies in one cell's fill: the two integrals are equal (both
            // floor * w + w), so the fraction is 0 exactly.
            return 0.0;
        }
        ((integral(hi, floor_hi) - integral(lo, floor_lo)) / (2.0 * d)).clamp(0.0, 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec2;

    fn at(u: f32, v: f32, d: f32) -> TexPoint {
        TexPoint {
            uv: Vec2::new(u, v),
            duv_dx: Vec2::new(d, 0.0),
            duv_dy: Vec2::new(0.0, d),
        }
    }

    #[test]
    fn the_checker_point_samples_its_cells() {
        assert_eq!(checker_weight(&at(0.5, 0.5, 0.0), Filter::Trilinear), 0.0);
        assert_eq!(checker_weight(&at(1.5, 0.5, 0.0), Filter::Trilinear), 1.0);
        assert_eq!(checker_weight(&at(-0.5, 0.5, 0.0), Filter::Trilinear), 1.0);
        assert_eq!(checker_weight(&at(1.5, 1.5, 0.0), Filter::Bilinear), 0.0);
    }

    #[test]
    fn the_filtered_checker_averages_its_footprint() {
        // A box of half-width 0.5 centred on the corner (1, 1) covers a quarter of each of
        // four cells: two odd, two even.
        let w = checker_weight(&at(1.0, 1.0, 0.5), Filter::Trilinear);
        assert!((w - 0.5).abs() < 1e-12, "{w}");
        // Centred on the edge u = 1 inside the even row: half even, half odd.
        let w = checker_weight(&at(1.0, 0.5, 0.25), Filter::Trilinear);
        assert!((w - 0.5).abs() < 1e-12, "{w}");
        let w = checker_weight(&at(0.9, 0.5, 0.2), Filter::Trilinear);
        // The box [0.7, 1.1] x [0.3, 0.7]: 0.1 of its 0.4 along u is in the odd cell.
        assert!((w - 0.25).abs() < 1e-6, "{w}");
        // Footprints past a cell give the mean.
        assert_eq!(checker_weight(&at(0.3, 0.3, 3.0), Filter::Trilinear), 0.5);
        // Unfiltered, a wide footprint still point-samples.
        assert_eq!(checker_weight(&at(0.3, 0.3, 3.0), Filter::Bilinear), 0.0);
    }

    #[test]
    fn the_grid_covers_its_line_fraction() {
        assert_eq!(
            grid_line_weight(&at(0.02, 0.5, 0.0), 0.1, Filter::Trilinear),
            1.0
        );
        assert_eq!(
            grid_line_weight(&at(0.5, 0.5, 0.0), 0.1, Filter::Trilinear),
            0.0
        );
        // A box of one cell along both axes: line fraction w on each axis.
        let w = grid_line_weight(&at(0.5, 0.5, 1.0), 0.1, Filter::Trilinear);
        assert!((w - (0.1 + 0.1 - 0.01)).abs() < 1e-12, "{w}");
        // Half a cell wide along u only, centred on a line: 0.1 / 1.0 line fraction in u.
        let p = TexPoint {
            uv: Vec2::new(1.0, 0.5),
            duv_dx: Vec2::new(0.5, 0.0),
            duv_dy: Vec2::ZERO,
        };
        let w = grid_line_weight(&p, 0.1, Filter::Trilinear);
        assert!((w - 0.1).abs() < 1e-9, "{w}");
    }

    #[test]
    fn the_integer_cells_are_the_float_floors() {
        let mut xs = vec![
            0.0f64, -0.0, 0.5, -0.5, 1.0, -1.0, 3.999e15, -3.999e15, 4.0e15, -4.0e15, 1e-300,
            -1e-300,
        ];
        for i in 0..20_000 {
            let x = (i as f64 * 0.618_034).fract() * 40.0 - 20.0;
            xs.extend([x, x * 1e9, x * 1e14, (x * 8.0).round() / 8.0]);
        }
        for x in xs {
            match cell(x) {
                Some(c) => {
                    assert_eq!((c as f64).to_bits(), floor(x).to_bits(), "{x}");
                    assert_eq!(c & 1 != 0, odd(floor(x)), "{x}");
                }
                None => assert!(x.abs() >= 4.0e15, "{x}"),
            }
        }
    }

    #[test]
    fn the_checker_s_integer_cells_give_the_float_weights_bits() {
        // The weight as the floats alone give it, against the shipped one (whose common
        // case works in integers): equal bit for bit.
        let reference = |p: &TexPoint| {
            let (u, v) = (coord(p.uv.x), coord(p.uv.y));
            let (du, dv) = half_widths(p);
            box_filtered_checker(u, v, du, dv)
        };
        let mut inside = 0;
        for i in 0..20_000 {
            let (u, v) = (i as f32 * 0.0173 - 40.0, i as f32 * -0.0291 + 61.0);
            let d = (i % 19) as f32 * 0.011;
            for p in [
                at(u, v, d),
                at(u * 1e7, v, d),
                at(f32::NAN, v, f32::INFINITY),
            ] {
                let got = checker_weight(&p, Filter::Trilinear);
                assert_eq!(got.to_bits(), reference(&p).to_bits(), "{p:?}");
                inside += (got == 0.0 || got == 1.0) as u32;
            }
        }
        assert!(inside > 10_000, "{inside}");
    }

    #[test]
    fn the_grid_s_fill_shortcut_gives_the_integral_s_bits() {
        // The box filter from the integrals alone, against the shipped weight (which
        // skips them for a box in one cell's fill): equal bit for bit.
        let reference = |p: &TexPoint, w: f64| {
            let integral = |x: f64| {
                let y = x + w / 2.0;
                floor(y) * w + (y - floor(y)).min(w)
            };
            let fraction = |c: f64, d: f64| {
                if d == 0.0 {
                    let y = c + w / 2.0;
                    (y - floor(y) < w) as u8 as f64
                } else if d >= 1.0 {
                    w
                } else {
                    ((integral(c + d) - integral(c - d)) / (2.0 * d)).clamp(0.0, 1.0)
                }
            };
            let (du, dv) = half_widths(p);
            let (lu, lv) = (fraction(p.uv.x as f64, du), fraction(p.uv.y as f64, dv));
            lu + lv - lu * lv
        };
        let mut fills = 0;
        for i in 0..4000 {
            let (u, v) = (i as f32 * 0.0173 - 20.0, i as f32 * 0.0291 - 31.0);
            let d = (i % 17) as f32 * 0.013;
            let p = at(u, v, d);
            for w in [0.05, 0.2, 0.5] {
                let got = grid_line_weight(&p, w, Filter::Trilinear);
                assert_eq!(got.to_bits(), reference(&p, w).to_bits(), "{p:?} {w}");
                fills += (got == 0.0) as u32;
            }
        }
        assert!(fills > 1000, "{fills}");
    }
}
