//! Scan conversion of small triangles: those whose bounding box holds at most
//! [`MAX_SIDE`] pixel centres on either axis, which are most of a dense mesh's triangles.
//!
//! Each candidate centre is tested against the triangle's three edge functions in exact
//! integer arithmetic, four centres of a row at a time, instead of the walk's two exact
//! divisions per scan line after sorting the corners. The rule is the walk's: a centre
//! exactly on an edge is inside when the edge is a left edge, or a horizontal top edge, and
//! outside on a right or a horizontal bottom edge. With each edge function G positive inside
//! and written G(x, y) = a x + b y + c, a left edge is one where a > 0 (the inside lies
//! towards +x) and a horizontal top edge one where a = 0 and b > 0 (the inside lies below):
//! the top-left rule. The half-open rows of the walk (a scan line through the top vertex in,
//! through the bottom vertex out) follow from it, since a centre on no horizontal edge that
//! passes all three tests lies strictly between the triangle's top and bottom.
//!
//! The attributes of each row's span come from the walk's own functions
//! ([`attribute_plane`], [`span_start`]) with the same arguments, so every pixel gets the
//! walk's bits; the tests below check that on random triangles whose edges pass through
//! pixel centres.

use super::{
    attribute_plane, emit_span, signed_area2, PixelRect, RasterVertex, HALF_PIXEL, SUBPIXEL,
};
use lustre_core::math::Vec4;

/// The most pixel centres of a triangle's bounding box, on either axis, that this path
/// takes. It bounds the edge functions' values at the candidate centres to a few million
/// fixed-point units squared, so they fit an i32.
pub(crate) const MAX_SIDE: i64 = 4;

/// Scan-convert a triangle whose bounding box holds at most `MAX_SIDE` centres on either
/// axis. `cells` is that box of candidate pixels cut to the tile (not empty); `emit` is
/// called as by [`super::scan_triangle`], in the same order and with the same values.
#[inline]
pub(crate) fn scan(v: &[RasterVertex; 3], cells: PixelRect, emit: impl FnMut(i64, i64, Vec4)) {
    let area2 = signed_area2(v);
    if area2 == 0 {
        return;
    }
    let mask = coverage_mask(v, area2, cells);
    if mask != 0 {
        scan_cells(v, area2, cells.x0, cells.y0, mask, emit);
    }
}

/// The centres of `cells` (not empty, at most `MAX_SIDE` on either axis, within
/// `MAX_SIDE + 1` pixels of every corner) that the triangle covers, by the rule of the
/// module's notes: bit `4 r + c` stands for the centre of column `cells.x0 + c` in row
/// `cells.y0 + r`. `area2` is the triangle's [`signed_area2`], not zero.
#[inline(always)]
pub(crate) fn coverage_mask(v: &[RasterVertex; 3], area2: i64, cells: PixelRect) -> u32 {
    // The corners in an order of positive area, so that every edge function is positive
    // inside (the attributes keep the original order).
    let (p1, p2) = if area2 > 0 {
        (v[1], v[2])
    } else {
        (v[2], v[1])
    };
    let corners = [(v[0].x, v[0].y), (p1.x, p1.y), (p2.x, p2.y)];
    // The first candidate centre. Every corner lies within MAX_SIDE + 1 pixels of it on
    // each axis, so the edge functions below stay far inside an i32.
    let first = (
        (cells.x0 * SUBPIXEL + HALF_PIXEL) as i32,
        (cells.y0 * SUBPIXEL + HALF_PIXEL) as i32,
    );
    let mut at_first = [0i32; 3];
    let mut step_x = [0i32; 3];
    let mut step_y = [0i32; 3];
    for k in 0..3 {
        let (p, q) = (corners[k], corners[(k + 1) % 3]);
        // Edge k runs from corner k to corner k + 1: G(c) = (q - p) x (c - p).
        let (a, b) = (p.1 - q.1, q.0 - p.0);
        let g = a * (first.0 - p.0) + b * (first.1 - p.1);
        // On the edge itself: inside for a left or a horizontal top edge, else outside.
        let outside_on_edge = (a < 0) | ((a == 0) & (b <= 0));
        at_first[k] = g - outside_on_edge as i32;
        step_x[k] = a * SUBPIXEL as i32;
        step_y[k] = b * SUBPIXEL as i32;
    }
    let columns = (cells.x1 - cells.x0) as u32;
    let column_mask = (1u32 << columns) - 1;
    let mut mask = 0;
    let mut row_g = at_first;
    for row in 0..(cells.y1 - cells.y0) as u32 {
        mask |= (row_coverage(row_g, step_x) & column_mask) << (4 * row);
        for k in 0..3 {
            row_g[k] += step_y[k];
        }
    }
    mask
}

/// Emit the centres of `mask` (bits as in [`coverage_mask`], for the box whose first
/// centre is pixel (x0, y0)) as spans, row by row, with the walk's attributes.
#[inline(always)]
pub(crate) fn scan_cells(
    v: &[RasterVertex; 3],
    area2: i64,
    x0: i64,
    y0: i64,
    mask: u32,
    mut emit: impl FnMut(i64, i64, Vec4),
) {
    let plane = attribute_plane(v, area2);
    let mut above: Option<(i64, Vec4)> = None;
    let (mut row, mut rest) = (y0, mask);
    while rest != 0 {
        let covered = rest & 0xf;
        rest >>= 4;
        if covered == 0 {
            above = None;
        } else {
            // A row of a convex shape covers one run of centres.
            let x_begin = x0 + covered.trailing_zeros() as i64;
            let x_end = x_begin + covered.count_ones() as i64;
            emit_span(v, plane, &mut above, x_begin, x_end, row, &mut emit);
        }
        row += 1;
    }
}

/// A small triangle's covered centres in one tile, as setup bins them: the mask (16 bits,
/// as in [`coverage_mask`], not zero) and the position of the box's first centre in the
/// tile (6 bits each), packed in one u32 that is never 0.
#[inline(always)]
pub(crate) fn pack_cells(mask: u32, x_in_tile: i64, y_in_tile: i64) -> u32 {
    debug_assert!(mask != 0 && mask < 1 << 16);
    debug_assert!((0..64).contains(&x_in_tile) && (0..64).contains(&y_in_tile));
    mask | (x_in_tile as u32) << 16 | (y_in_tile as u32) << 22
}

/// Scan-convert a triangle from its packed cells (see [`pack_cells`]) in the tile `rect`.
#[inline(always)]
pub(crate) fn scan_packed(
    v: &[RasterVertex; 3],
    cells: u32,
    rect: PixelRect,
    emit: impl FnMut(i64, i64, Vec4),
) {
    let mask = cells & 0xffff;
    let x0 = rect.x0 + ((cells >> 16) & 63) as i64;
    let y0 = rect.y0 + ((cells >> 22) & 63) as i64;
    scan_cells(v, signed_area2(v), x0, y0, mask, emit);
}

/// The part of `mask` (bits as in [`coverage_mask`]) in columns `c0..c1` and rows `r0..r1`
/// of its box, as the mask of that sub-box.
#[inline]
pub(crate) fn sub_mask(mask: u32, c0: u32, c1: u32, r0: u32, r1: u32) -> u32 {
    let columns = ((1u32 << (c1 - c0)) - 1) << c0;
    (r0..r1).fold(0, |sub, r| {
        sub | (((mask >> (4 * r)) & columns) >> c0) << (4 * (r - r0))
    })
}

/// Bit k set when the row's k-th candidate centre (k < 4) passes all three edge tests:
/// `g` holds the biased edge functions at the row's first centre, `step` their change per
/// pixel to the right. A value is non-negative exactly when the centre is inside that edge,
/// so the OR of the three is non-negative exactly when it is inside all of them.
#[inline]
fn row_coverage(g: [i32; 3], step: [i32; 3]) -> u32 {
    let lanes: [i32; 4] = std::array::from_fn(|k| {
        let k = k as i32;
        (g[0] + k * step[0]) | (g[1] + k * step[1]) | (g[2] + k * step[2])
    });
    lanes
        .iter()
        .enumerate()
        .fold(0, |mask, (k, &l)| mask | (((l >= 0) as u32) << k))
}

#[cfg(test)]
mod tests {
    use super::super::{record, scan_triangle, scan_walk, Emitted, Lcg};
    use super::*;

    fn walk(v: &[RasterVertex; 3], rect: PixelRect) -> Emitted {
        record(|e| {
            if signed_area2(v) != 0 {
                scan_walk(v, rect, e)
            }
        })
    }

    fn dispatched(v: &[RasterVertex; 3], rect: PixelRect) -> Emitted {
        record(|e| scan_triangle(v, rect, e))
    }

    /// A corner within `extent` fixed-point units of (cx, cy), on a grid of `grid` units
    /// (a grid of 128 or 64 puts corners, and so many edges, exactly on pixel centres).
    fn corner(rng: &mut Lcg, cx: i64, cy: i64, extent: i64, grid: i64) -> RasterVertex {
        let snap = |c: i64| c.div_euclid(grid) * grid;
        RasterVertex {
            x: snap(cx + rng.range(-extent, extent + 1)) as i32,
            y: snap(cy + rng.range(-extent, extent + 1)) as i32,
            z: rng.range(0, 1 << 20) as f32 / (1 << 20) as f32,
            q: 0.25 + rng.range(0, 1 << 20) as f32 / (1 << 20) as f32,
        }
    }

    #[test]
    fn small_triangles_cover_the_walks_pixels_with_its_attribute_bits() {
        let mut rng = Lcg(7);
        let tile = |x0: i64, y0: i64| PixelRect {
            x0,
            y0,
            x1: x0 + 8,
            y1: y0 + 8,
        };
        let (mut small_taken, mut pixels, mut on_edges) = (0, 0, 0);
        for i in 0..200_000 {
            let grid = [1, 16, 64, 128, 256][i % 5];
            let extent = [96, 200, 384, 640][(i / 5) % 4];
            // Centred near a tile corner, so that many triangles are cut by the tile.
            let (cx, cy) = (
                8 * 256 + rng.range(-600, 600),
                8 * 256 + rng.range(-600, 600),
            );
            let mut v = [0; 3].map(|_| corner(&mut rng, cx, cy, extent, grid));
            if i % 50 == 0 {
                // Degenerate: three corners on one line (or two equal).
                let (dx, dy) = (rng.range(-3, 4) * 64, rng.range(-3, 4) * 64);
                v[1] = RasterVertex {
                    x: v[0].x + dx as i32,
                    y: v[0].y + dy as i32,
                    ..v[1]
                };
                v[2] = RasterVertex {
                    x: v[0].x + 2 * dx as i32,
                    y: v[0].y + 2 * dy as i32,
                    ..v[2]
                };
            }
            for rect in [tile(0, 0), tile(8, 0), tile(0, 8), tile(8, 8), tile(4, 4)] {
                let expected = walk(&v, rect);
                let got = dispatched(&v, rect);
                assert_eq!(got, expected, "triangle {v:?} in {rect:?}");
                pixels += expected.len();
            }
            let xs = v.map(|c| c.x as i64);
            let ys = v.map(|c| c.y as i64);
            let side = |c: [i64; 3]| {
                super::super::first_centre_at_or_after(*c.iter().max().unwrap())
                    - super::super::first_centre_at_or_after(*c.iter().min().unwrap())
            };
            if side(xs) <= MAX_SIDE && side(ys) <= MAX_SIDE {
                small_taken += 1;
            }
            if v.iter().any(|c| (c.x - HALF_PIXEL as i32) % 256 == 0) {
                on_edges += 1;
            }
        }
        // The test means something: most triangles take the small path, many have corners
        // on pixel centres, and they cover pixels.
        assert!(small_taken > 100_000, "{small_taken}");
        assert!(on_edges > 30_000, "{on_edges}");
        assert!(pixels > 200_000, "{pixels}");
    }

    #[test]
    fn shared_edges_through_centres_are_drawn_once() {
        // Two triangles of a 2 x 2 pixel square split along its diagonal, which passes
        // through the centres (0.5, 0.5) and (1.5, 1.5); the square's corners are centres
        // too. Each of its pixel centres inside the half-open square is drawn exactly once.
        let c = |x: i64, y: i64| RasterVertex {
            x: (x * 256 + 128) as i32,
            y: (y * 256 + 128) as i32,
            z: 0.5,
            q: 1.0,
        };
        let rect = PixelRect {
            x0: 0,
            y0: 0,
            x1: 8,
            y1: 8,
        };
        let (a, b) = ([c(0, 0), c(2, 0), c(2, 2)], [c(0, 0), c(2, 2), c(0, 2)]);
        let mut counts = [[0; 4]; 4];
        for t in [a, b] {
            for (x, y, _) in dispatched(&t, rect) {
                counts[y as usize][x as usize] += 1;
            }
            assert_eq!(dispatched(&t, rect), walk(&t, rect));
        }
        assert_eq!(counts, [[1, 1, 0, 0], [1, 1, 0, 0], [0; 4], [0; 4]]);
    }
}
