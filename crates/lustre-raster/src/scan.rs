//! Stage 4: scan conversion, the lecture's scan-line algorithm.
//!
//! Vertices are snapped to a fixed-point grid of 1/256 pixel, and every coverage decision is
//! made in exact integer arithmetic: the x-intercept of an edge on a scan line is a rational
//! number of the edge's two endpoints, and the first pixel whose centre lies at or right of
//! it is found with one exact integer division. Because the answer is exact, two triangles
//! that share an edge get the same intercept on every scan line, whichever triangle asks and
//! whichever tile it is drawn in.
//!
//! Fill rule (half-open, equivalent to the top-left rule): a pixel centre exactly on a left
//! edge is inside, on a right edge outside; a scan line exactly through the top vertex is
//! inside, through the bottom vertex outside. A pixel on an edge shared by two triangles is
//! therefore drawn exactly once.
//!
//! Triangles whose bounding box holds at most 4 x 4 pixel centres (most triangles of a dense
//! mesh) take a second, cheaper path (`small`) that tests each candidate centre against
//! three exact edge functions with the same rule, and so covers the same pixels. With one
//! sample per pixel, setup already tests those centres (`small::coverage_mask`, eight
//! triangles at a time in `setup_lanes`) and bins the covered ones with the triangle, so
//! the tile only emits them ([`scan_binned`]).
//!
//! Attributes (depth, 1/w and the two weights that locate the pixel in the triangle) are
//! linear in screen space, with constant gradients per triangle. They are interpolated down
//! the left edge from one scan line to the next (one row in y plus the edge's whole-pixel step
//! in x), then across each span by a constant increment per pixel.

use lustre_core::math::Vec4;

pub(crate) mod small;

/// Sub-pixel steps per pixel (8 bits of sub-pixel precision).
pub(crate) const SUBPIXEL: i64 = 256;
pub(crate) const HALF_PIXEL: i64 = SUBPIXEL / 2;
/// Fixed-point coordinates are clamped to this magnitude so that every product in the
/// edge arithmetic fits an i64 (the guard band keeps real coordinates far inside it).
pub(crate) const FIXED_LIMIT: f32 = (1u32 << 28) as f32;

/// A vertex after the perspective divide and viewport, ready to scan.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct RasterVertex {
    /// Screen position in 1/256 pixel (x right, y down).
    pub x: i32,
    pub y: i32,
    /// Depth in [0, 1].
    pub z: f32,
    /// 1/w for perspective-correct interpolation, 1 for screen-space interpolation.
    pub q: f32,
}

impl RasterVertex {
    /// Snap a screen-space point from `Camera::clip_to_screen` (x, y, depth, 1/w).
    /// None when it is not finite.
    #[inline]
    pub fn from_screen(s: Vec4, perspective: bool) -> Option<RasterVertex> {
        if !s.is_finite() {
            return None;
        }
        // Round to the nearest step (half away from zero) by truncation, which compiles to
        // one instruction where round() may be a library call.
        let snap = |v: f32| {
            let f = (v * SUBPIXEL as f32).clamp(-FIXED_LIMIT, FIXED_LIMIT);
            let rounded = f + 0.5f32.copysign(f);
            // SAFETY: `s` is finite, so `f` is a number within +-2^28 and `rounded` within
            // +-(2^28 + 1): finite and inside i32, where the unchecked conversion is the
            // same truncation as `as` without its tests for NaN and saturation.
            unsafe { rounded.to_int_unchecked::<i32>() }
        };
        Some(RasterVertex {
            x: snap(s.x),
            y: snap(s.y),
            z: s.z,
            q: if perspective { s.w } else { 1.0 },
        })
    }
}

/// A rectangle of pixels, half-open: x0 <= x < x1, y0 <= y < y1.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct PixelRect {
    pub x0: i64,
    pub y0: i64,
    pub x1: i64,
    pub y1: i64,
}

impl PixelRect {
    pub fn width(&self) -> usize {
        (self.x1 - self.x0).max(0) as usize
    }
    pub fn height(&self) -> usize {
        (self.y1 - self.y0).max(0) as usize
    }
}

/// Twice the signed area in fixed-point units. Negative means clockwise on screen (y down),
/// which is counter-clockwise as seen by the camera: a front face.
#[inline]
pub(crate) fn signed_area2(v: &[RasterVertex; 3]) -> i64 {
    let (ax, ay) = (v[0].x as i64, v[0].y as i64);
    (v[1].x as i64 - ax) * (v[2].y as i64 - ay) - (v[2].x as i64 - ax) * (v[1].y as i64 - ay)
}

/// The index of the first pixel (column or row) whose centre is at or after the fixed-point
/// coordinate `c`: the smallest i with i * 256 + 128 >= c.
#[inline]
pub(crate) fn first_centre_at_or_after(c: i64) -> i64 {
    (c - HALF_PIXEL + SUBPIXEL - 1) >> 8
}

/// The pixels whose samples the triangle's bounding box can cover, inside the image, for
/// samples at most `reach` fixed-point units from their pixel centres on either axis.
/// None when it covers no sample (a triangle between samples, or off screen).
#[inline]
pub(crate) fn pixel_bounds(
    v: &[RasterVertex; 3],
    width: i64,
    height: i64,
    reach: i64,
) -> Option<PixelRect> {
    let min_x = v[0].x.min(v[1].x).min(v[2].x) as i64 - reach;
    let max_x = v[0].x.max(v[1].x).max(v[2].x) as i64 + reach;
    let min_y = v[0].y.min(v[1].y).min(v[2].y) as i64 - reach;
    let max_y = v[0].y.max(v[1].y).max(v[2].y) as i64 + reach;
    let r = PixelRect {
        x0: first_centre_at_or_after(min_x).max(0),
        x1: first_centre_at_or_after(max_x).min(width),
        y0: first_centre_at_or_after(min_y).max(0),
        y1: first_centre_at_or_after(max_y).min(height),
    };
    (r.x0 < r.x1 && r.y0 < r.y1).then_some(r)
}

/// Ceiling division for a positive divisor, exact. A 64-bit integer division is slow on
/// many CPUs, so the quotient is estimated in f64 (|n| < 2^59 keeps it within one of the
/// exact quotient) and then corrected with exact integer products.
#[inline]
fn ceil_div(n: i64, d: i64) -> i64 {
    // Truncation is a plain conversion instruction (ceil() may be a library call); the
    // estimate is then at most two away from the answer.
    let mut q = (n as f64 / d as f64) as i64;
    while q * d < n {
        q += 1;
    }
    while (q - 1) * d >= n {
        q -= 1;
    }
    q
}

/// On the scan line through fixed-point y = `yc` (a pixel centre), the first column whose
/// centre is at or right of the edge from `a` to `b`, with a.y < b.y. Exact: the edge's x is
/// (a.x (b.y - a.y) + (yc - a.y)(b.x - a.x)) / (b.y - a.y), compared with centres i*256+128.
#[inline]
fn edge_column(a: &RasterVertex, b: &RasterVertex, yc: i64) -> i64 {
    let (ax, ay) = (a.x as i64, a.y as i64);
    let d = b.y as i64 - ay;
    let n = (yc - ay) * (b.x as i64 - ax) + (ax - HALF_PIXEL) * d;
    ceil_div(n, SUBPIXEL * d)
}

/// Scan-convert one triangle inside `rect` (a tile, already inside the image), calling
/// `emit(x, y, attrs)` for every covered pixel, in scan-line order. `attrs` is
/// (depth, q, q*b1, q*b2): depth and q = 1/w (or 1) interpolated, and the weights b1, b2 of
/// vertices 1 and 2 multiplied by q, so that b = attrs.z / attrs.y at every pixel.
///
/// A triangle whose bounding box holds at most `small::MAX_SIDE` pixel centres on either
/// axis takes the small-triangle path (`small::scan`), which finds the same pixels by
/// testing each candidate centre against three edge functions and gives them the same
/// attribute bits; the rest take the scan-line walk.
#[inline]
pub(crate) fn scan_triangle(
    v: &[RasterVertex; 3],
    rect: PixelRect,
    emit: impl FnMut(i64, i64, Vec4),
) {
    let min_x = v[0].x.min(v[1].x).min(v[2].x) as i64;
    let max_x = v[0].x.max(v[1].x).max(v[2].x) as i64;
    let min_y = v[0].y.min(v[1].y).min(v[2].y) as i64;
    let max_y = v[0].y.max(v[1].y).max(v[2].y) as i64;
    let (col_begin, col_end) = (
        first_centre_at_or_after(min_x),
        first_centre_at_or_after(max_x),
    );
    let (row_begin, row_end) = (
        first_centre_at_or_after(min_y),
        first_centre_at_or_after(max_y),
    );
    if col_end - col_begin <= small::MAX_SIDE && row_end - row_begin <= small::MAX_SIDE {
        let box_ = PixelRect {
            x0: col_begin.max(rect.x0),
            x1: col_end.min(rect.x1),
            y0: row_begin.max(rect.y0),
            y1: row_end.min(rect.y1),
        };
        if box_.x0 < box_.x1 && box_.y0 < box_.y1 {
            small::scan(v, box_, emit);
        }
    } else {
        scan_walk(v, rect, emit);
    }
}

/// The attributes' screen-space gradients (d/dx, d/dy) over a triangle of twice the signed
/// area `area2` (fixed-point units, not zero), and their value at vertex 0.
#[inline]
pub(crate) fn attribute_plane(v: &[RasterVertex; 3], area2: i64) -> (Vec4, Vec4, Vec4) {
    let to_px = 1.0 / SUBPIXEL as f32;
    let (x0, y0) = (v[0].x as i64, v[0].y as i64);
    let a0 = Vec4::new(v[0].z, v[0].q, 0.0, 0.0);
    let a1 = Vec4::new(v[1].z, v[1].q, v[1].q, 0.0);
    let a2 = Vec4::new(v[2].z, v[2].q, 0.0, v[2].q);
    let dx1 = (v[1].x as i64 - x0) as f32 * to_px;
    let dy1 = (v[1].y as i64 - y0) as f32 * to_px;
    let dx2 = (v[2].x as i64 - x0) as f32 * to_px;
    let dy2 = (v[2].y as i64 - y0) as f32 * to_px;
    let inv_area = (((SUBPIXEL * SUBPIXEL) as f64) / area2 as f64) as f32;
    let (d1, d2) = (a1 - a0, a2 - a0);
    (
        a0,
        (d1 * dy2 - d2 * dy1) * inv_area,
        (d2 * dx1 - d1 * dx2) * inv_area,
    )
}

/// The attributes where a span starts. The first span of a run of covered scan lines
/// starts from the triangle's plane at its first pixel centre; each later one from the
/// span above it, one row down plus the (whole-pixel) step in x between the two starts.
/// Both scan paths call this, so they give the same bits.
#[inline]
pub(crate) fn span_start(
    v: &[RasterVertex; 3],
    plane: (Vec4, Vec4, Vec4),
    above: Option<(i64, Vec4)>,
    x_begin: i64,
    yc: i64,
) -> Vec4 {
    let (a0, ddx, ddy) = plane;
    match above {
        Some((prev_x, prev)) => prev + ddy + ddx * (x_begin - prev_x) as f32,
        None => {
            let to_px = 1.0 / SUBPIXEL as f32;
            let fx = (x_begin * SUBPIXEL + HALF_PIXEL - v[0].x as i64) as f32 * to_px;
            let fy = (yc - v[0].y as i64) as f32 * to_px;
            a0 + ddx * fx + ddy * fy
        }
    }
}

/// The scan-line walk (see the module's notes), for triangles of any size. The caller has
/// skipped zero-area triangles.
#[inline]
pub(crate) fn scan_walk(
    v: &[RasterVertex; 3],
    rect: PixelRect,
    mut emit: impl FnMut(i64, i64, Vec4),
) {
    // Sort the corners top to bottom (the rows of the upper and lower halves).
    let mut s = [v[0], v[1], v[2]];
    if (s[1].y, s[1].x) < (s[0].y, s[0].x) {
        s.swap(0, 1);
    }
    if (s[2].y, s[2].x) < (s[1].y, s[1].x) {
        s.swap(1, 2);
    }
    if (s[1].y, s[1].x) < (s[0].y, s[0].x) {
        s.swap(0, 1);
    }
    let [top, mid, bot] = s;
    // Is the middle corner left of the long edge top-bot? Then the two short edges are the
    // left side of every span.
    let cross = (mid.y as i64 - top.y as i64) * (bot.x as i64 - top.x as i64)
        - (mid.x as i64 - top.x as i64) * (bot.y as i64 - top.y as i64);
    let mid_is_left = cross > 0;

    let row_begin = first_centre_at_or_after(top.y as i64).max(rect.y0);
    let row_end = first_centre_at_or_after(bot.y as i64).min(rect.y1);
    if row_begin >= row_end {
        return; // no scan line of this tile crosses the triangle
    }
    let mid_y = mid.y as i64;

    let area2 = signed_area2(v);
    if area2 == 0 {
        return;
    }
    // The attribute plane is computed at the first span that covers a pixel: many tiny
    // triangles cover none.
    let mut plane: Option<(Vec4, Vec4, Vec4)> = None;

    let mut edge_walk: Option<(i64, Vec4)> = None;
    for row in row_begin..row_end {
        let yc = row * SUBPIXEL + HALF_PIXEL;
        // Walk the edges: where does this scan line enter and leave the triangle?
        let long = edge_column(&top, &bot, yc);
        let short = if yc < mid_y {
            edge_column(&top, &mid, yc)
        } else {
            edge_column(&mid, &bot, yc)
        };
        let (left, right) = if mid_is_left {
            (short, long)
        } else {
            (long, short)
        };
        let x_begin = left.max(rect.x0);
        let x_end = right.min(rect.x1);
        if x_begin >= x_end {
            edge_walk = None;
            continue;
        }
        let plane = *plane.get_or_insert_with(|| attribute_plane(v, area2));
        emit_span(v, plane, &mut edge_walk, x_begin, x_end, row, &mut emit);
    }
}

/// Emit the span of pixels `x_begin..x_end` (not empty) on scan line `row`: its start
/// from [`span_start`] (after the span `above`, which it then replaces), then a constant
/// increment per pixel. Every scan path emits its spans here, so they give the same bits.
#[inline(always)]
pub(crate) fn emit_span(
    v: &[RasterVertex; 3],
    plane: (Vec4, Vec4, Vec4),
    above: &mut Option<(i64, Vec4)>,
    x_begin: i64,
    x_end: i64,
    row: i64,
    emit: &mut impl FnMut(i64, i64, Vec4),
) {
    let yc = row * SUBPIXEL + HALF_PIXEL;
    let start = span_start(v, plane, *above, x_begin, yc);
    *above = Some((x_begin, start));
    let mut attrs = start;
    for x in x_begin..x_end {
        emit(x, row, attrs);
        attrs += plane.1;
    }
}

/// Scan-convert one binned triangle inside the tile `rect`: `cells` is the packed record
/// of the centres that setup found it to cover in this tile ([`small::pack_cells`]), or 0
/// for a triangle that setup left to [`scan_triangle`]. Both give the same pixels, order
/// and bits.
#[inline(always)]
pub(crate) fn scan_binned(
    v: &[RasterVertex; 3],
    cells: u32,
    rect: PixelRect,
    emit: impl FnMut(i64, i64, Vec4),
) {
    if cells == 0 {
        scan_triangle(v, rect, emit);
    } else {
        small::scan_packed(v, cells, rect, emit);
    }
}

/// Every emitted (x, y, attribute bits), in order: what the scan paths' tests compare.
#[cfg(test)]
pub(crate) type Emitted = Vec<(i64, i64, [u32; 4])>;

/// The pixels and attribute bits a scan emits, recorded in order.
#[cfg(test)]
pub(crate) fn record(f: impl FnOnce(&mut dyn FnMut(i64, i64, Vec4))) -> Emitted {
    let mut out = Vec::new();
    f(&mut |x, y, a: Vec4| out.push((x, y, [a.x, a.y, a.z, a.w].map(f32::to_bits))));
    out
}

/// The scan and setup tests' random numbers (a 64-bit LCG, the high bits drawn).
#[cfg(test)]
pub(crate) struct Lcg(pub(crate) u64);
#[cfg(test)]
impl Lcg {
    pub(crate) fn next(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        self.0 >> 33
    }
    /// Uniform in lo..hi.
    pub(crate) fn range(&mut self, lo: i64, hi: i64) -> i64 {
        lo + (self.next() % (hi - lo) as u64) as i64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vtx(x: f32, y: f32) -> RasterVertex {
        RasterVertex::from_screen(Vec4::new(x, y, 0.5, 1.0), true).unwrap()
    }

    fn covered(v: &[RasterVertex; 3]) -> Vec<(i64, i64)> {
        let mut out = Vec::new();
        let rect = PixelRect {
            x0: 0,
            y0: 0,
            x1: 64,
            y1: 64,
        };
        scan_triangle(v, rect, |x, y, _| out.push((x, y)));
        out
    }

    #[test]
    fn centres_on_left_and_top_edges_are_in_right_and_bottom_out() {
        // A right triangle with corners on pixel centres: (0.5,0.5), (4.5,0.5), (0.5,4.5).
        let t = [vtx(0.5, 0.5), vtx(4.5, 0.5), vtx(0.5, 4.5)];
        let px = covered(&t);
        // Top edge row 0 is in (columns 0..4, right corner excluded); left edge column 0 in;
        // the bottom corner's row 4 is out; the hypotenuse (a right edge) is out.
        assert!(px.contains(&(0, 0)) && px.contains(&(3, 0)) && !px.contains(&(4, 0)));
        assert!(px.contains(&(0, 3)) && !px.contains(&(0, 4)));
        assert!(!px.contains(&(1, 3)) && px.contains(&(2, 1)));
        assert_eq!(px.len(), 4 + 3 + 2 + 1);
    }

    #[test]
    fn edge_column_is_exact() {
        let a = vtx(0.0, 0.0);
        let b = vtx(3.0, 3.0);
        // On the row through y = 1.5 the edge is at x = 1.5: pixel 1's centre is on it.
        assert_eq!(edge_column(&a, &b, SUBPIXEL + HALF_PIXEL), 1);
        assert_eq!(first_centre_at_or_after(128), 0);
        assert_eq!(first_centre_at_or_after(129), 1);
        assert_eq!(first_centre_at_or_after(-128), -1);
        assert_eq!(first_centre_at_or_after(-129), -1);
        assert_eq!(first_centre_at_or_after(-385), -2);
    }

    #[test]
    fn ceil_div_is_exact_at_the_limits() {
        let mut seed = 1u64;
        for _ in 0..100_000 {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1);
            let d = ((seed >> 20) % (1 << 37)) as i64 + 1;
            let n = ((seed as i64) >> 5) / (1 + (seed >> 60) as i64);
            let exact = -((-n).div_euclid(d));
            assert_eq!(ceil_div(n, d), exact, "{n} / {d}");
        }
        for (n, d) in [
            (-(1i64 << 58), 3),
            ((1i64 << 58) + 1, 1 << 36),
            (7, 7),
            (-7, 7),
            (0, 5),
        ] {
            assert_eq!(ceil_div(n, d), -((-n).div_euclid(d)));
        }
    }

    #[test]
    fn weights_reproduce_the_corners() {
        let t = [vtx(0.5, 0.5), vtx(8.5, 0.5), vtx(0.5, 8.5)];
        let rect = PixelRect {
            x0: 0,
            y0: 0,
            x1: 64,
            y1: 64,
        };
        scan_triangle(&t, rect, |x, y, a| {
            let (b1, b2) = (a.z / a.y, a.w / a.y);
            assert!((b1 - x as f32 / 8.0).abs() < 1e-5, "{x} {y} {b1}");
            assert!((b2 - y as f32 / 8.0).abs() < 1e-5);
        });
    }
}
