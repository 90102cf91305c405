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
//! Attributes (depth, 1/w and the two weights that locate the pixel in the triangle) are
//! linear in screen space, with constant gradients per triangle. They are interpolated down
//! the left edge from one scan line to the next (one row in y plus the edge's whole-pixel step
//! in x), then across each span by a constant increment per pixel.

use lustre_core::math::Vec4;

/// Sub-pixel steps per pixel (8 bits of sub-pixel precision).
pub(crate) const SUBPIXEL: i64 = 256;
pub(crate) const HALF_PIXEL: i64 = SUBPIXEL / 2;
/// Fixed-point coordinates are clamped to this magnitude so that every product in the
/// edge arithmetic fits an i64 (the guard band keeps real coordinates far inside it).
const FIXED_LIMIT: f32 = (1u32 << 28) as f32;

/// Triangles whose bounding box holds at most this many pixel columns (inside the tile) find
/// each span by testing centres instead of walking the edges.
const NARROW_COLUMNS: i64 = 4;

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
            (f + 0.5f32.copysign(f)) as i32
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

/// A triangle's corners sorted top to bottom (by y, then x), and the side of the long edge
/// top-bot its middle corner lies on: all that coverage depends on.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Sorted {
    pub top: RasterVertex,
    pub mid: RasterVertex,
    pub bot: RasterVertex,
    /// The two short edges are the left side of every span.
    pub mid_is_left: bool,
}

impl Sorted {
    #[inline]
    pub fn new(v: &[RasterVertex; 3]) -> Sorted {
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
        let cross = (mid.y as i64 - top.y as i64) * (bot.x as i64 - top.x as i64)
            - (mid.x as i64 - top.x as i64) * (bot.y as i64 - top.y as i64);
        Sorted {
            top,
            mid,
            bot,
            mid_is_left: cross > 0,
        }
    }

    /// Does the scan-line walk cover the fixed-point point (x, y)? The walk's own decisions
    /// as one test: the point's row lies in [top.y, bot.y), and x is at or right of the left
    /// edge and left of the right edge on that row. "At or right of the edge from a to b"
    /// (a.y < b.y) is the sign of the edge function (x - a.x)(b.y - a.y) - (y - a.y)(b.x - a.x),
    /// which is exactly the comparison `edge_column`'s division makes, so the answers agree
    /// bit for bit, ties included.
    #[cfg(test)]
    pub fn covers(&self, x: i64, y: i64) -> bool {
        y >= self.top.y as i64 && y < self.bot.y as i64 && self.covers_on_row(x, y)
    }

    /// `covers` for a point whose row is known to cross the triangle (top.y <= y < bot.y).
    #[inline]
    fn covers_on_row(&self, x: i64, y: i64) -> bool {
        let (top, mid, bot) = (&self.top, &self.mid, &self.bot);
        let right_of = |a: &RasterVertex, b: &RasterVertex| {
            let (ax, ay) = (a.x as i64, a.y as i64);
            (x - ax) * (b.y as i64 - ay) - (y - ay) * (b.x as i64 - ax) >= 0
        };
        let short = if y < mid.y as i64 {
            right_of(top, mid)
        } else {
            right_of(mid, bot)
        };
        let long = right_of(top, bot);
        if self.mid_is_left {
            short && !long
        } else {
            long && !short
        }
    }
}

/// Does the triangle (`area2` its non-zero `signed_area2`) cover the fixed-point point
/// (x, y)? The scan's rule written per edge: with the edge function E(p) = (p.x - a.x) A + (p.y - a.y) B
/// of each edge a -> b, signed so that it is positive inside, a point exactly on an edge is
/// inside when the edge is a left edge (A > 0: the interior lies to its right) or a
/// horizontal top edge (A = 0, B > 0: the interior lies below), as the walk's half-open
/// spans and rows decide. No sorting and no division: setup uses it on triangles whose box
/// holds a single pixel centre (the tests compare it with the scan).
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

/// Scan-convert one triangle inside `rect` (a tile, already inside the image), calling
/// `emit(x, y, attrs)` for every covered pixel, in scan-line order. `attrs` is
/// (depth, q, q*b1, q*b2): depth and q = 1/w (or 1) interpolated, and the weights b1, b2 of
/// vertices 1 and 2 multiplied by q, so that b = attrs.z / attrs.y at every pixel.
/// The caller has skipped zero-area triangles.
#[inline]
pub(crate) fn scan_triangle(
    v: &[RasterVertex; 3],
    rect: PixelRect,
    emit: impl FnMut(i64, i64, Vec4),
) {
    scan_spans(v, rect, SpanSource::Fastest, emit);
}

/// How `scan_spans` finds each scan line's span (both give the same spans).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) enum SpanSource {
    /// Centre tests for a narrow box, else the edge walk.
    Fastest,
    /// Always the edge walk (the reference the other is tested against).
    #[cfg(test)]
    Walk,
}

/// `scan_triangle`, with the spans found as `source` says.
#[inline(always)]
fn scan_spans(
    v: &[RasterVertex; 3],
    rect: PixelRect,
    source: SpanSource,
    mut emit: impl FnMut(i64, i64, Vec4),
) {
    let area2 = signed_area2(v);
    if area2 == 0 {
        return;
    }
    let narrow_columns = match source {
        SpanSource::Fastest => NARROW_COLUMNS,
        #[cfg(test)]
        SpanSource::Walk => 0,
    };
    let sorted = Sorted::new(v);
    let Sorted {
        top,
        mid,
        bot,
        mid_is_left,
    } = sorted;

    let row_begin = first_centre_at_or_after(top.y as i64).max(rect.y0);
    let row_end = first_centre_at_or_after(bot.y as i64).min(rect.y1);
    if row_begin >= row_end {
        return; // no scan line of this tile crosses the triangle
    }
    // The columns whose centres the bounding box holds, inside the tile: every covered
    // pixel is among them. A narrow triangle's span is found by testing these few centres
    // with the exact edge test, cheaper than the walk's two exact divisions per scan line
    // and the same span.
    let col_begin = first_centre_at_or_after(top.x.min(mid.x).min(bot.x) as i64).max(rect.x0);
    let col_end = first_centre_at_or_after(top.x.max(mid.x).max(bot.x) as i64).min(rect.x1);
    if col_begin >= col_end {
        return;
    }
    let narrow = col_end - col_begin <= narrow_columns;
    let mid_y = mid.y as i64;

    let mut walk = AttributeWalk::new(v, area2);
    for row in row_begin..row_end {
        let yc = row * SUBPIXEL + HALF_PIXEL;
        // Where does this scan line enter and leave the triangle (inside the tile)?
        let (x_begin, x_end) = if narrow {
            let inside = |col: i64| sorted.covers_on_row(col * SUBPIXEL + HALF_PIXEL, yc);
            let mut b = col_begin;
            while b < col_end && !inside(b) {
                b += 1;
            }
            let mut e = b;
            while e < col_end && inside(e) {
                e += 1;
            }
            (b, e)
        } else {
            // Walk the edges.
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
            (left.max(rect.x0), right.min(rect.x1))
        };
        if x_begin >= x_end {
            walk.gap();
            continue;
        }
        walk.span(row, x_begin, x_end, &mut emit);
    }
}

/// The attributes (depth, q, q*b1, q*b2) along a triangle's spans, from the top scan line
/// down: linear in screen space with constant gradients. Each span starts from the one
/// above it, one row down plus the left edge's whole-pixel step in x; a span with no span
/// above it (the first, or one after a scan line that covered nothing) starts from the
/// triangle's plane. Across a span the attributes grow by a constant per pixel.
struct AttributeWalk<'v> {
    v: &'v [RasterVertex; 3],
    area2: i64,
    a0: Vec4,
    /// d/dx and d/dy, computed at the first span: many tiny triangles cover nothing.
    grads: Option<(Vec4, Vec4)>,
    /// The previous scan line's first column and attributes there.
    above: Option<(i64, Vec4)>,
}

impl<'v> AttributeWalk<'v> {
    #[inline(always)]
    fn new(v: &'v [RasterVertex; 3], area2: i64) -> AttributeWalk<'v> {
        AttributeWalk {
            v,
            area2,
            // Per-vertex attributes: depth, q, and the two weights premultiplied by q.
            a0: Vec4::new(v[0].z, v[0].q, 0.0, 0.0),
            grads: None,
            above: None,
        }
    }

    /// A scan line that covers nothing.
    #[inline(always)]
    fn gap(&mut self) {
        self.above = None;
    }

    /// Emit the pixels x_begin..x_end (not empty) of scan line `row`.
    #[inline(always)]
    fn span(&mut self, row: i64, x_begin: i64, x_end: i64, emit: &mut impl FnMut(i64, i64, Vec4)) {
        let to_px = 1.0 / SUBPIXEL as f32;
        let v = self.v;
        let (x0, y0) = (v[0].x as i64, v[0].y as i64);
        let (a0, area2) = (self.a0, self.area2);
        let (ddx, ddy) = *self.grads.get_or_insert_with(|| {
            let a1 = Vec4::new(v[1].z, v[1].q, v[1].q, 0.0);
            let a2 = Vec4::new(v[2].z, v[2].q, 0.0, v[2].q);
            let dx1 = (v[1].x as i64 - x0) as f32 * to_px;
            let dy1 = (v[1].y as i64 - y0) as f32 * to_px;
            let dx2 = (v[2].x as i64 - x0) as f32 * to_px;
            let dy2 = (v[2].y as i64 - y0) as f32 * to_px;
            let inv_area = (((SUBPIXEL * SUBPIXEL) as f64) / area2 as f64) as f32;
            let (d1, d2) = (a1 - a0, a2 - a0);
            (
                (d1 * dy2 - d2 * dy1) * inv_area,
                (d2 * dx1 - d1 * dx2) * inv_area,
            )
        });
        let start = match self.above {
            Some((prev_x, prev)) => prev + ddy + ddx * (x_begin - prev_x) as f32,
            None => {
                let yc = row * SUBPIXEL + HALF_PIXEL;
                let fx = (x_begin * SUBPIXEL + HALF_PIXEL - x0) as f32 * to_px;
                let fy = (yc - y0) as f32 * to_px;
                a0 + ddx * fx + ddy * fy
            }
        };
        self.above = Some((x_begin, start));
        let mut attrs = start;
        for x in x_begin..x_end {
            emit(x, row, attrs);
            attrs += ddx;
        }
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

    /// A small random generator (the tests need no crate for it).
    fn lcg(seed: &mut u64) -> u64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        *seed >> 33
    }

    /// Random small triangles on a quarter-pixel grid (so that many corners and edges pass
    /// exactly through pixel centres and sample positions), some degenerate.
    fn small_triangles(count: usize, span: u64) -> Vec<[RasterVertex; 3]> {
        let mut seed = 7u64;
        (0..count)
            .map(|_| {
                let (cx, cy) = (lcg(&mut seed) % 256, lcg(&mut seed) % 256);
                [0, 1, 2].map(|_| RasterVertex {
                    x: ((cx + lcg(&mut seed) % span) * 64) as i32 - 2048,
                    y: ((cy + lcg(&mut seed) % span) * 64) as i32 - 2048,
                    z: (lcg(&mut seed) % 1000) as f32 / 1000.0,
                    q: 0.5 + (lcg(&mut seed) % 100) as f32 / 100.0,
                })
            })
            .collect()
    }

    #[test]
    fn narrow_spans_are_the_edge_walks_spans_and_attributes() {
        // Tiles of 16 pixels from -8, so that triangles straddle tile edges.
        let mut fragments = 0;
        for (k, t) in small_triangles(20_000, 24).iter().enumerate() {
            if signed_area2(t) == 0 {
                continue;
            }
            let (tx, ty) = ((k % 5) as i64 * 16 - 8, (k / 5 % 5) as i64 * 16 - 8);
            let rect = PixelRect {
                x0: tx,
                y0: ty,
                x1: tx + 16,
                y1: ty + 16,
            };
            let run = |source: SpanSource| {
                let mut out = Vec::new();
                scan_spans(t, rect, source, |x, y, a| {
                    out.push((x, y, a.to_array().map(f32::to_bits)))
                });
                out
            };
            let walked = run(SpanSource::Walk);
            assert_eq!(run(SpanSource::Fastest), walked, "{t:?} in {rect:?}");
            fragments += walked.len();
        }
        assert!(fragments > 1000, "{fragments}");
    }

    #[test]
    fn the_point_tests_agree_with_the_scan() {
        let (mut covering, mut empty) = (0, 0);
        for offsets in [
            crate::samples::offsets(1),
            crate::samples::offsets(4),
            crate::samples::offsets(8),
        ] {
            let reach = crate::samples::reach(&offsets);
            for t in small_triangles(20_000, 8) {
                let area2 = signed_area2(&t);
                if area2 == 0 {
                    continue;
                }
                // pixel_bounds clips to [0, width) x [0, height): shift into the image.
                let moved = t.map(|mut r| {
                    r.x += 16 * SUBPIXEL as i32;
                    r.y += 16 * SUBPIXEL as i32;
                    r
                });
                let Some(px) = pixel_bounds(&moved, 128, 128, reach) else {
                    continue;
                };
                // Each sample of each pixel of the box scanned alone, and told by `covers`.
                let s = Sorted::new(&moved);
                let mut scanned = false;
                for o in &offsets {
                    let shifted = moved.map(|mut r| {
                        r.x -= o[0] as i32;
                        r.y -= o[1] as i32;
                        r
                    });
                    for row in px.y0..px.y1 {
                        for col in px.x0..px.x1 {
                            let pixel = PixelRect {
                                x0: col,
                                y0: row,
                                x1: col + 1,
                                y1: row + 1,
                            };
                            let mut hit = false;
                            scan_spans(&shifted, pixel, SpanSource::Walk, |_, _, _| hit = true);
                            let (x, y) = (col * SUBPIXEL + HALF_PIXEL, row * SUBPIXEL + HALF_PIXEL);
                            assert_eq!(s.covers(x + o[0], y + o[1]), hit, "{moved:?} {col} {row}");
                            scanned |= hit;
                        }
                    }
                }
                if offsets.len() == 1 && px.width() == 1 && px.height() == 1 {
                    let (x, y) = (px.x0 * SUBPIXEL + HALF_PIXEL, px.y0 * SUBPIXEL + HALF_PIXEL);
                    assert_eq!(covers_point(&moved, area2, x, y), scanned, "{moved:?}");
                }
                if scanned {
                    covering += 1;
                } else {
                    empty += 1;
                }
            }
        }
        assert!(covering > 1000 && empty > 1000, "{covering} {empty}");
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
