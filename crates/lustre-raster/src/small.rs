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
//! Because the triangle is small, every edge function over its box fits an i32, and the 16
//! candidates of a 4 x 4 box are evaluated as one loop of independent lanes.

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
    // The lanes that are candidates inside `clip`.
    let span = |lo: i64, hi: i64| -> u32 {
        let (lo, hi) = (lo.clamp(0, 4), hi.clamp(0, 4));
        if lo >= hi {
            0
        } else {
            ((1u32 << hi) - 1) & !((1u32 << lo) - 1)
        }
    };
    let cols = span(clip.x0 - col0, col_end.min(clip.x1) - col0);
    let rows = span(clip.y0 - row0, row_end.min(clip.y1) - row0);
    if cols == 0 || rows == 0 {
        return Mask {
            col0,
            row0,
            bits: 0,
        };
    }
    let mut valid = 0u32;
    for r in 0..4 {
        if rows & (1 << r) != 0 {
            valid |= cols << (4 * r);
        }
    }

    // The sample position of the box's first candidate.
    let (px, py) = (
        col0 * SUBPIXEL + HALF_PIXEL + offset[0],
        row0 * SUBPIXEL + HALF_PIXEL + offset[1],
    );
    let sign = if area2 > 0 { -1 } else { 1 };
    let mut e0 = [0i32; 3];
    let mut step_x = [0i32; 3];
    let mut step_y = [0i32; 3];
    let mut least = [0i32; 3];
    for k in 0..3 {
        let (a, b) = (&v[k], &v[(k + 1) % 3]);
        let (ax, ay) = (a.x as i64, a.y as i64);
        let dx = (b.x as i64 - ax) * sign;
        let dy = (b.y as i64 - ay) * sign;
        // E(p) = (p.x - a.x) A + (p.y - a.y) B with A = dy, B = -dx.
        let (ea, eb) = (dy, -dx);
        e0[k] = ((px - ax) * ea + (py - ay) * eb) as i32;
        step_x[k] = (ea * SUBPIXEL) as i32;
        step_y[k] = (eb * SUBPIXEL) as i32;
        let inclusive = ea > 0 || (ea == 0 && eb > 0);
        least[k] = if inclusive { 0 } else { 1 };
    }
    let mut bits = 0u32;
    for lane in 0..16 {
        let (c, r) = ((lane & 3) as i32, (lane >> 2) as i32);
        let mut inside = true;
        for k in 0..3 {
            inside &= e0[k] + step_x[k] * c + step_y[k] * r >= least[k];
        }
        bits |= (inside as u32) << lane;
    }
    Mask {
        col0,
        row0,
        bits: (bits & valid) as u16,
    }
}
