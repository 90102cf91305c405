//! Coverage of small triangles as a bit mask: the pixel centres a triangle at most
//! `SMALL_EXTENT` wide and tall covers, decided for all of them at once by three edge
//! functions, with no sorting of corners and no division.
//!
//! The rule is the scan-line walk's (see `scan`), written per edge. With the edge function
//! E(p) = (p.x - a.x) A + (p.y - a.y) B of each edge a -> b, signed so that it is positive
//! inside, a centre exactly on an edge is inside when the edge is a left edge (A > 0: the
//! interior lies to its right) or a horizontal top edge (A = 0, B > 0: the interior lies
//! below), and outside otherwise. That is the walk's half-open spans (left edge in, right
//! edge out) and half-open rows (top vertex's row in, bottom vertex's row out): the tests
//! compare the two on random triangles whose corners and edges pass through centres.
//!
//! Because the triangle is small, every edge function over its box fits an i32, and each
//! candidate costs three additions and one sign test.

use crate::scan::{first_centre_at_or_after, PixelRect, RasterVertex, HALF_PIXEL, SUBPIXEL};

/// The largest width and height (fixed-point) of a triangle whose coverage is a mask: its
/// box then holds at most 4 x 4 pixel centres.
pub(crate) const SMALL_EXTENT: i64 = 4 * SUBPIXEL;

/// The covered centres of a small triangle: bit `4 * r + c` is the pixel (col0 + c, row0 + r).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Mask {
    pub col0: i64,
    pub row0: i64,
    pub bits: u16,
}

impl Mask {
    /// The covered columns of row `r` (0..4) of the box, as 4 bits.
    #[inline]
    pub fn row(&self, r: i64) -> u32 {
        (self.bits as u32 >> (4 * r)) & 0xF
    }
}

/// Is the triangle small enough for `coverage`?
#[inline]
pub(crate) fn is_small(v: &[RasterVertex; 3]) -> bool {
    let (min_x, max_x) = (
        v[0].x.min(v[1].x).min(v[2].x),
        v[0].x.max(v[1].x).max(v[2].x),
    );
    let (min_y, max_y) = (
        v[0].y.min(v[1].y).min(v[2].y),
        v[0].y.max(v[1].y).max(v[2].y),
    );
    (max_x as i64 - min_x as i64) <= SMALL_EXTENT && (max_y as i64 - min_y as i64) <= SMALL_EXTENT
}

/// The pixels of `clip` whose sample at fixed-point `offset` from the centre the small
/// triangle covers (`is_small(v)`, `area2` its non-zero `signed_area2`).
#[inline]
pub(crate) fn coverage(
    v: &[RasterVertex; 3],
    area2: i64,
    offset: [i64; 2],
    clip: PixelRect,
) -> Mask {
    let min_x = v[0].x.min(v[1].x).min(v[2].x) as i64;
    let max_x = v[0].x.max(v[1].x).max(v[2].x) as i64;
    let min_y = v[0].y.min(v[1].y).min(v[2].y) as i64;
    let max_y = v[0].y.max(v[1].y).max(v[2].y) as i64;
    // Centres c with min <= c + offset < max, on each axis (at most 4 of them).
    let col0 = first_centre_at_or_after(min_x - offset[0]);
    let col_end = first_centre_at_or_after(max_x - offset[0]);
    let row0 = first_centre_at_or_after(min_y - offset[1]);
    let row_end = first_centre_at_or_after(max_y - offset[1]);
    // The candidates inside `clip`, relative to the box (at most 4 x 4).
    let (c_lo, c_hi) = (
        (clip.x0 - col0).max(0),
        (col_end.min(clip.x1) - col0).min(4),
    );
    let (r_lo, r_hi) = (
        (clip.y0 - row0).max(0),
        (row_end.min(clip.y1) - row0).min(4),
    );
    let mut bits = 0u32;
    if c_lo >= c_hi || r_lo >= r_hi {
        return Mask {
            col0,
            row0,
            bits: 0,
        };
    }
    // The sample position of the first candidate.
    let (px, py) = (
        (col0 + c_lo) * SUBPIXEL + HALF_PIXEL + offset[0],
        (row0 + r_lo) * SUBPIXEL + HALF_PIXEL + offset[1],
    );
    let sign = if area2 > 0 { -1 } else { 1 };
    // Per edge: its function at the first candidate less the least value that counts as
    // inside (0 on an inclusive edge, 1 on an exclusive one), and its steps per pixel.
    let edge = |k: usize| {
        let (a, b) = (&v[k], &v[(k + 1) % 3]);
        let (ax, ay) = (a.x as i64, a.y as i64);
        // E(p) = (p.x - a.x) A + (p.y - a.y) B with A = dy, B = -dx.
        let ea = (b.y as i64 - ay) * sign;
        let eb = -(b.x as i64 - ax) * sign;
        let exclusive = !(ea > 0 || (ea == 0 && eb > 0)) as i64;
        (
            ((px - ax) * ea + (py - ay) * eb - exclusive) as i32,
            (ea * SUBPIXEL) as i32,
            (eb * SUBPIXEL) as i32,
        )
    };
    let (e0, e1, e2) = (edge(0), edge(1), edge(2));
    let (mut r0, mut r1, mut r2) = (e0.0, e1.0, e2.0);
    for r in r_lo..r_hi {
        let (mut f0, mut f1, mut f2) = (r0, r1, r2);
        for c in c_lo..c_hi {
            // Inside when no edge function is negative: one sign test for all three.
            let inside = (f0 | f1 | f2) >= 0;
            bits |= (inside as u32) << (4 * r + c);
            f0 += e0.1;
            f1 += e1.1;
            f2 += e2.1;
        }
        r0 += e0.2;
        r1 += e1.2;
        r2 += e2.2;
    }
    Mask {
        col0,
        row0,
        bits: bits as u16,
    }
}

/// Does the triangle (`area2` its non-zero `signed_area2`) cover the fixed-point point
/// (x, y)? `coverage`'s rule for one point.
#[inline]
pub(crate) fn covers_point(v: &[RasterVertex; 3], area2: i64, x: i64, y: i64) -> bool {
    let sign = if area2 > 0 { -1 } else { 1 };
    let mut least = 0i64;
    for k in 0..3 {
        let (a, b) = (&v[k], &v[(k + 1) % 3]);
        let (ax, ay) = (a.x as i64, a.y as i64);
        let ea = (b.y as i64 - ay) * sign;
        let eb = -(b.x as i64 - ax) * sign;
        let exclusive = !(ea > 0 || (ea == 0 && eb > 0)) as i64;
        least = least.min((x - ax) * ea + (y - ay) * eb - exclusive);
    }
    least >= 0
}
