//! A mip-map pyramid of RGB texels with bilinear and trilinear lookups.
//!
//! Level 0 is the image; each further level halves both sides (rounding up) with a 2 x 2
//! box filter until the image is 1 x 1. Sides need not be powers of two: on an odd side
//! the last output texel averages the last source texel with itself, so a uniform image
//! stays exactly uniform on every level (four equal values times 1/4 is exact in floating
//! point) at the price of a half-texel bias at that edge.
//!
//! Every level's texels lie in one array, level 0 first ([`MipMap::level`] views one), so
//! that the lane reads gather each lane's taps from one base whatever level it reads.
//!
//! Lookups interpolate with `a + t (b - a)`, which returns `a` exactly when `a == b`: a
//! uniform texture returns its texel value bit for bit, whatever the coordinates and the
//! footprint. A non-finite coordinate is read as 0, so no lookup returns a NaN.
//!
//! **Spectral form.** For spectral mode every level also has, per texel, the coefficients
//! of its colour's upsampled spectrum (Jakob and Hanika 2019, from the coefficient table of
//! [`crate::color::rgb_table`]; each level's texels from that level's own RGB texels, so a
//! level's spectra round-trip to the same colours RGB mode filters). They are computed once
//! per pyramid, on its first spectral lookup or by [`MipMap::spectral_levels`] ahead of a
//! render, and never in RGB mode. The spectral lookups ([`MipMap::trilinear_spectral`])
//! read the same taps with the same weights as the RGB ones and return the taps' spectra
//! with those weights ([`SpectralBlend`]): linear filtering of the spectra themselves.

use super::Wrap;
use crate::color::texel::{SpectralBlend, TexelCoeffs};
use std::sync::OnceLock;

/// One level of the pyramid, as its lookups read it: its size and its texels (a view into
/// the pyramid's one array of every level's texels).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Level<'a> {
    pub width: usize,
    pub height: usize,
    /// Row-major, top row first; a level's own lookups take v = 0 at the top row (the
    /// texture node above flips v so that scenes see v = 0 at the bottom).
    pub texels: &'a [[f32; 3]],
    /// `[width, height]` as f64, made with the level (a lookup scales by them; a usize's
    /// conversion is several instructions on x86-64's baseline).
    size: [f64; 2],
}

/// Where a level lies in the pyramid's array of texels. `repr(C)` with 8-byte fields: the
/// lane reads gather a lane's level's fields by their index (see [`super::lane_image`]).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Span {
    pub(crate) width: usize,
    pub(crate) height: usize,
    /// The index of the level's first texel in the pyramid's array.
    pub(crate) start: usize,
    /// `[width, height]` as f64.
    pub(crate) size: [f64; 2],
}

impl Span {
    fn new(width: usize, height: usize, start: usize) -> Span {
        Span {
            width,
            height,
            start,
            size: [width as f64, height as f64],
        }
    }

    fn range(&self) -> std::ops::Range<usize> {
        self.start..self.start + self.width * self.height
    }
}

/// [`Wrap::index`], with a power-of-two side repeated by a mask instead of a division (for
/// such an n, `i & (n - 1)` is `i.rem_euclid(n)`, negative i included).
#[inline(always)]
fn wrapped(wrap: Wrap, i: i64, n: usize) -> usize {
    if (i as u64) < n as u64 {
        return i as usize;
    }
    if wrap == Wrap::Repeat && n.is_power_of_two() {
        return (i & (n as i64 - 1)) as usize;
    }
    wrap.index(i, n)
}

impl Level<'_> {
    /// The columns and rows of a bilinear lookup's taps at (x0, y0) and (x0 + 1, y0 + 1),
    /// each wrapped once.
    #[inline]
    fn tap_lines(&self, x0: i64, y0: i64, wrap: Wrap) -> ([usize; 2], [usize; 2]) {
        (
            [
                wrapped(wrap, x0, self.width),
                wrapped(wrap, x0 + 1, self.width),
            ],
            [
                wrapped(wrap, y0, self.height),
                wrapped(wrap, y0 + 1, self.height),
            ],
        )
    }

    /// Bilinear lookup at (u, v) in [0, 1]^2 (texel centres at (i + 0.5) / width), of the
    /// first `N` channels (`N` <= 3), each with the same operations whatever `N` is and so
    /// the same bits: a scalar lookup (`N` = 1) blends one channel, not three. Inlined, so
    /// that a trilinear lookup's two reads overlap and the caller keeps its values in
    /// registers.
    #[inline(always)]
    pub fn bilinear_channels<const N: usize>(&self, u: f32, v: f32, wrap: Wrap) -> [f64; N] {
        let x = finite_or_zero(u) as f64 * self.size[0] - 0.5;
        let y = finite_or_zero(v) as f64 * self.size[1] - 0.5;
        // Far outside [0, 1] the texel index would overflow; the wrap makes the exact
        // position meaningless there anyway.
        let (x, y) = (x.clamp(-1e15, 1e15), y.clamp(-1e15, 1e15));
        let (x0, y0) = (floor_clamped(x), floor_clamped(y));
        let (tx, ty) = (x - x0 as f64, y - y0 as f64);
        self.blend_taps::<N>(x0, y0, tx, ty, wrap)
    }

    /// The bilinear blend of the four taps at (x0, y0) and (x0 + 1, y0 + 1) with the
    /// weights `tx`, `ty`, first `N` channels.
    #[inline(always)]
    fn blend_taps<const N: usize>(
        &self,
        x0: i64,
        y0: i64,
        tx: f64,
        ty: f64,
        wrap: Wrap,
    ) -> [f64; N] {
        let [a, b, c, d] = self.taps_at(x0, y0, wrap);
        // A loop, not `array::from_fn`: the compiler keeps the blend in registers (its
        // closure, for the second level of a trilinear read, it called out of line with
        // the taps copied through the stack).
        let mut out = [0.0; N];
        for (k, o) in out.iter_mut().enumerate() {
            let top = lerp(a[k] as f64, b[k] as f64, tx);
            let bottom = lerp(c[k] as f64, d[k] as f64, tx);
            *o = lerp(top, bottom, ty);
        }
        out
    }

    /// The texels of the four taps at (x0, y0) and (x0 + 1, y0 + 1): top left, top right,
    /// bottom left, bottom right.
    #[inline(always)]
    fn taps_at(&self, x0: i64, y0: i64, wrap: Wrap) -> [[f32; 3]; 4] {
        // Inside the image (every mode reads the texels themselves): two rows of two. A
        // repeat moves the top-left tap into the image first, so that only the taps across
        // the image's edge take the wrapped path (the weights are the unwrapped ones).
        let (ix, iy) = match wrap {
            Wrap::Repeat => (
                wrapped(wrap, x0, self.width) as i64,
                wrapped(wrap, y0, self.height) as i64,
            ),
            _ => (x0, y0),
        };
        if (ix as u64) < self.width as u64 - 1 && (iy as u64) < self.height as u64 - 1 {
            let i = iy as usize * self.width + ix as usize;
            let (top, bottom) = (&self.texels[i..i + 2], &self.texels[i + self.width..][..2]);
            [top[0], top[1], bottom[0], bottom[1]]
        } else {
            let ([xa, xb], [ya, yb]) = self.tap_lines(x0, y0, wrap);
            let (top, bottom) = (ya * self.width, yb * self.width);
            [
                self.texels[top + xa],
                self.texels[top + xb],
                self.texels[bottom + xa],
                self.texels[bottom + xb],
            ]
        }
    }
}

/// The bilinear reads of `fine` and `coarse` at (u, v), first `N` channels: each the bits
/// of [`Level::bilinear_channels`], their texel positions, floors and weights computed
/// side by side (four lanes: x and y on each level).
#[inline(always)]
fn bilinear_pair<const N: usize>(
    fine: Level,
    coarse: Level,
    u: f32,
    v: f32,
    wrap: Wrap,
) -> ([f64; N], [f64; N]) {
    let (u, v) = (finite_or_zero(u) as f64, finite_or_zero(v) as f64);
    let coord = [u, v, u, v];
    let size = [fine.size[0], fine.size[1], coarse.size[0], coarse.size[1]];
    let mut cell = [0i64; 4];
    let mut frac = [0.0; 4];
    for (k, (c, f)) in cell.iter_mut().zip(frac.iter_mut()).enumerate() {
        let x = (coord[k] * size[k] - 0.5).clamp(-1e15, 1e15);
        *c = floor_clamped(x);
        *f = x - *c as f64;
    }
    (
        fine.blend_taps::<N>(cell[0], cell[1], frac[0], frac[1], wrap),
        coarse.blend_taps::<N>(cell[2], cell[3], frac[2], frac[3], wrap),
    )
}

impl Level<'_> {
    /// The four taps of a bilinear lookup at (u, v): texel indices (top left, top right,
    /// bottom left, bottom right) and the weights along x and y, as [`Level::bilinear_channels`]
    /// reads them.
    #[inline]
    fn taps(&self, u: f32, v: f32, wrap: Wrap) -> ([usize; 4], f64, f64) {
        let x = finite_or_zero(u) as f64 * self.size[0] - 0.5;
        let y = finite_or_zero(v) as f64 * self.size[1] - 0.5;
        let (x, y) = (x.clamp(-1e15, 1e15), y.clamp(-1e15, 1e15));
        let (x0, y0) = (floor_clamped(x), floor_clamped(y));
        let (tx, ty) = (x - x0 as f64, y - y0 as f64);
        let ([xa, xb], [ya, yb]) = self.tap_lines(x0, y0, wrap);
        let (top, bottom) = (ya * self.width, yb * self.width);
        ([top + xa, top + xb, bottom + xa, bottom + xb], tx, ty)
    }

    /// The bilinear lookup of [`Level::bilinear_channels`] with the taps' spectra (`spectra` holds
    /// this level's texel coefficients).
    fn bilinear_spectral(
        &self,
        spectra: &[TexelCoeffs],
        u: f32,
        v: f32,
        wrap: Wrap,
    ) -> ([f64; 3], Option<SpectralBlend>) {
        let (i, tx, ty) = self.taps(u, v, wrap);
        let (a, b, c, d) = (
            self.texels[i[0]],
            self.texels[i[1]],
            self.texels[i[2]],
            self.texels[i[3]],
        );
        let rgb = std::array::from_fn(|k| {
            let top = lerp(a[k] as f64, b[k] as f64, tx);
            let bottom = lerp(c[k] as f64, d[k] as f64, tx);
            lerp(top, bottom, ty)
        });
        let s = i.map(|i| SpectralBlend::single(spectra[i]));
        let blend = SpectralBlend::lerp(&s[0], &s[1], tx).and_then(|top| {
            let bottom = SpectralBlend::lerp(&s[2], &s[3], tx)?;
            SpectralBlend::lerp(&top, &bottom, ty)
        });
        (rgb, blend)
    }
}

/// `x.floor() as i64` of a coordinate the lookups have clamped to [-1e15, 1e15] (so finite
/// and inside i64's range), without the library call (x86-64's baseline has no rounding
/// instruction) and without the saturating conversion's range and NaN tests: the
/// truncation, one lower for a negative non-integer.
#[inline(always)]
fn floor_clamped(x: f64) -> i64 {
    debug_assert!(x.abs() <= 1e15, "{x}");
    // SAFETY: |x| <= 1e15 is finite and inside i64's range.
    let t = unsafe { x.to_int_unchecked::<i64>() };
    t - ((t as f64) > x) as i64
}

/// `x.floor()` without the library call; the same value (bar the sign of a zero).
#[inline]
pub(crate) fn floor(x: f64) -> f64 {
    if x.abs() < 4.0e15 {
        let t = x as i64 as f64;
        t - ((t > x) as u8 as f64)
    } else {
        x.floor()
    }
}

#[inline]
fn finite_or_zero(x: f32) -> f32 {
    if x.is_finite() {
        x
    } else {
        0.0
    }
}

/// `a + t (b - a)`: exactly `a` when `a == b`.
#[inline]
pub(crate) fn lerp(a: f64, b: f64, t: f64) -> f64 {
    a + t * (b - a)
}

/// The pyramid.
#[derive(Clone, Debug)]
pub struct MipMap {
    /// Every level's texels, the image first, each level row-major.
    texels: Vec<[f32; 3]>,
    /// Where each level lies in `texels`, the image first.
    spans: Vec<Span>,
    /// Every level's sides are powers of two (the lane reads wrap them with masks).
    power_of_two: bool,
    /// The one texel of a pyramid whose texels are all the same bits (see
    /// [`MipMap::uniform`]).
    uniform: Option<[f32; 3]>,
    /// The coarsest level's index as f64 (the largest level of detail).
    top: f64,
    /// Per level, per texel: the spectrum's coefficients (made on first spectral use).
    spectral: OnceLock<Vec<Vec<TexelCoeffs>>>,
}

/// Pyramids are equal when their texels are (whether the spectral form is made yet is not
/// part of the value).
impl PartialEq for MipMap {
    fn eq(&self, other: &MipMap) -> bool {
        self.spans == other.spans && self.texels == other.texels
    }
}

impl MipMap {
    /// Build the pyramid of a `width` x `height` image (both >= 1, `texels.len()` =
    /// width x height; the caller checks).
    pub fn build(width: usize, height: usize, mut texels: Vec<[f32; 3]>) -> MipMap {
        debug_assert_eq!(texels.len(), width * height);
        let mut spans = vec![Span::new(width, height, 0)];
        let (mut w, mut h) = (width, height);
        while w > 1 || h > 1 {
            let start = spans.last().map_or(0, |s| s.range().end);
            (w, h) = (w.div_ceil(2), h.div_ceil(2));
            spans.push(Span::new(w, h, start));
        }
        let total = spans.last().map_or(0, |s| s.range().end);
        texels.reserve_exact(total - texels.len());
        for pair in spans.windows(2) {
            downsample(&mut texels, &pair[0], &pair[1]);
        }
        MipMap::of_levels(texels, spans)
    }

    /// A pyramid of only the image itself (bilinear lookups, no mip-mapping).
    pub fn single(width: usize, height: usize, texels: Vec<[f32; 3]>) -> MipMap {
        MipMap::of_levels(texels, vec![Span::new(width, height, 0)])
    }

    fn of_levels(texels: Vec<[f32; 3]>, spans: Vec<Span>) -> MipMap {
        let uniform = uniform_texel(&texels);
        let power_of_two = spans
            .iter()
            .all(|s| s.width.is_power_of_two() && s.height.is_power_of_two());
        MipMap {
            top: (spans.len() - 1) as f64,
            texels,
            spans,
            power_of_two,
            uniform,
            spectral: OnceLock::new(),
        }
    }

    /// Level `i` (0: the image).
    #[inline]
    pub fn level(&self, i: usize) -> Level<'_> {
        let s = &self.spans[i];
        Level {
            width: s.width,
            height: s.height,
            texels: &self.texels[s.range()],
            size: s.size,
        }
    }

    /// How many levels the pyramid has.
    #[inline]
    pub fn level_count(&self) -> usize {
        self.spans.len()
    }

    /// Every level's texels in one array, level 0 first, and where each level lies in it.
    #[inline]
    pub(crate) fn spans(&self) -> (&[[f32; 3]], &[Span]) {
        (&self.texels, &self.spans)
    }

    /// Every level's sides are powers of two.
    #[inline]
    pub(crate) fn is_power_of_two(&self) -> bool {
        self.power_of_two
    }

    /// The texel of a pyramid whose every texel on every level has the same bits, each
    /// channel finite and not -0: then every RGB lookup, bilinear or trilinear, returns
    /// exactly that texel (each blend is `a + t (a - a)` = `a + (+-0)` = `a`), so a lookup
    /// can return it without reading the taps (`uniform_lookups_return_the_texel_bits`).
    #[inline]
    pub fn uniform(&self) -> Option<[f32; 3]> {
        self.uniform
    }

    pub fn width(&self) -> usize {
        self.spans[0].width
    }
    pub fn height(&self) -> usize {
        self.spans[0].height
    }

    /// Trilinear lookup of the first `N` channels (`N` <= 3, each with the same bits
    /// whatever `N` is): the footprint's larger side `(du, dv)` vectors, in UV units, picks
    /// the level of detail log2(width in texels); the two nearest levels are read
    /// bilinearly and blended. A footprint under one texel reads level 0 bilinearly.
    #[inline]
    pub fn trilinear_channels<const N: usize>(
        &self,
        u: f32,
        v: f32,
        duv_dx: [f32; 2],
        duv_dy: [f32; 2],
        wrap: Wrap,
    ) -> [f64; N] {
        let (l0, t) = self.level_of_detail(duv_dx, duv_dy);
        let (a, b) = if t != 0.0 && l0 + 1 < self.spans.len() {
            bilinear_pair::<N>(self.level(l0), self.level(l0 + 1), u, v, wrap)
        } else {
            return self.level(l0).bilinear_channels::<N>(u, v, wrap);
        };
        let mut out = [0.0; N];
        for (k, o) in out.iter_mut().enumerate() {
            *o = lerp(a[k], b[k], t);
        }
        out
    }

    /// The level below the footprint's level of detail and the blend toward the next one:
    /// log2 of the footprint's larger side in texels of level 0 ([`lod_log2`]).
    #[inline]
    pub(crate) fn level_of_detail(&self, duv_dx: [f32; 2], duv_dy: [f32; 2]) -> (usize, f64) {
        let [w, h] = self.spans[0].size;
        let len2 = |d: [f32; 2]| {
            let (a, b) = (d[0] as f64 * w, d[1] as f64 * h);
            a * a + b * b
        };
        // log2 of the footprint's width in texels, from its square (no square root).
        let width2 = len2(duv_dx).max(len2(duv_dy));
        let top = self.top;
        let lod = if width2.is_finite() && width2 > 1.0 {
            (0.5 * lod_log2(width2)).min(top)
        } else if width2.is_finite() {
            0.0
        } else {
            top
        };
        debug_assert!((0.0..=top).contains(&lod), "{lod}");
        // SAFETY: lod is in [0, top] (the log2 of a finite width2 > 1 is finite and
        // positive), inside usize's range.
        let l0 = unsafe { lod.to_int_unchecked::<usize>() };
        (l0, lod - l0 as f64)
    }

    /// The coarsest level's index as f64.
    #[inline]
    pub(crate) fn top(&self) -> f64 {
        self.top
    }

    /// Every level's texel spectra, made on the first call (one table lookup per texel;
    /// greys exactly constant).
    pub fn spectral_levels(&self) -> &[Vec<TexelCoeffs>] {
        self.spectral.get_or_init(|| {
            self.spans
                .iter()
                .map(|s| {
                    self.texels[s.range()]
                        .iter()
                        .map(|t| TexelCoeffs::of_rgb(*t))
                        .collect()
                })
                .collect()
        })
    }

    /// [`Level::bilinear_channels`] on level 0 with the taps' spectra; `None` for the blend only
    /// where it cannot be held (see [`SpectralBlend::lerp`]).
    pub fn bilinear_spectral(
        &self,
        u: f32,
        v: f32,
        wrap: Wrap,
    ) -> ([f64; 3], Option<SpectralBlend>) {
        self.level(0)
            .bilinear_spectral(&self.spectral_levels()[0], u, v, wrap)
    }

    /// [`MipMap::trilinear_channels`] with the taps' spectra: the same levels, taps and weights.
    pub fn trilinear_spectral(
        &self,
        u: f32,
        v: f32,
        duv_dx: [f32; 2],
        duv_dy: [f32; 2],
        wrap: Wrap,
    ) -> ([f64; 3], Option<SpectralBlend>) {
        let spectra = self.spectral_levels();
        let (l0, t) = self.level_of_detail(duv_dx, duv_dy);
        let (a, sa) = self.level(l0).bilinear_spectral(&spectra[l0], u, v, wrap);
        if t == 0.0 || l0 + 1 >= self.spans.len() {
            return (a, sa);
        }
        let (b, sb) = self
            .level(l0 + 1)
            .bilinear_spectral(&spectra[l0 + 1], u, v, wrap);
        let rgb = std::array::from_fn(|k| lerp(a[k], b[k], t));
        let blend = match (sa, sb) {
            (Some(sa), Some(sb)) => SpectralBlend::lerp(&sa, &sb, t),
            _ => None,
        };
        (rgb, blend)
    }

    /// The smallest and largest value of each channel (level 0 bounds every level).
    pub fn channel_bounds(&self) -> ([f64; 3], [f64; 3]) {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for t in self.level(0).texels {
            for k in 0..3 {
                lo[k] = lo[k].min(t[k] as f64);
                hi[k] = hi[k].max(t[k] as f64);
            }
        }
        (lo, hi)
    }
}

/// [`MipMap::uniform`]'s texel: the first texel where every texel of every level has its
/// bits (the scan stops at the first that differs), its channels finite and not -0 (for
/// -0, `-0 + (+0)` is +0, so a blend would not return its bits).
fn uniform_texel(texels: &[[f32; 3]]) -> Option<[f32; 3]> {
    let first = *texels.first()?;
    if !first
        .iter()
        .all(|c| c.is_finite() && c.to_bits() != (-0.0f32).to_bits())
    {
        return None;
    }
    let bits = first.map(f32::to_bits);
    texels
        .iter()
        .all(|t| t.map(f32::to_bits) == bits)
        .then_some(first)
}

/// Appends level `dst` to `texels`, each texel the 2 x 2 box of level `src` below it.
fn downsample(texels: &mut Vec<[f32; 3]>, src: &Span, dst: &Span) {
    debug_assert_eq!(texels.len(), dst.start);
    for y in 0..dst.height {
        let (y0, y1) = (2 * y, (2 * y + 1).min(src.height - 1));
        for x in 0..dst.width {
            let (x0, x1) = (2 * x, (2 * x + 1).min(src.width - 1));
            let (r0, r1) = (src.start + y0 * src.width, src.start + y1 * src.width);
            let (a, b) = (texels[r0 + x0], texels[r0 + x1]);
            let (c, d) = (texels[r1 + x0], texels[r1 + x1]);
            let t = std::array::from_fn(|k| (a[k] + b[k] + c[k] + d[k]) * 0.25);
            texels.push(t);
        }
    }
}

/// The level of detail's log2 of `x` (a finite `x` > 1; both the one-point and the lane
/// reads take it, so that they agree bit for bit): the exponent's bits, and for the
/// mantissa m, brought into (1/sqrt 2, sqrt 2], log2 m = (2 / ln 2) atanh s with
/// s = (m - 1) / (m + 1), |s| <= 0.1716, summed to s^17 (the next term is under 4.5e-16).
/// Within 2.75 * 2^-52 max(1, log2 x) of libm's `log2` on (1, 2^30], at most 3.6e-15
/// (`the_level_of_detail_log2_is_libm_s_to_4_ulp`), exact at powers of two, monotone.
/// Plain multiplications and additions in this order, no fused ones, so that the AVX2
/// form (`simd::lod_log2`) gives its bits.
#[inline(always)]
pub(crate) fn lod_log2(x: f64) -> f64 {
    let bits = x.to_bits();
    let e = ((bits >> 52) as i64 - 1023) as f64;
    let m = f64::from_bits((bits & MANTISSA) | ONE);
    let (m, e) = if m > std::f64::consts::SQRT_2 {
        (m * 0.5, e + 1.0)
    } else {
        (m, e)
    };
    let s = (m - 1.0) / (m + 1.0);
    let s2 = s * s;
    let mut p = LOG2_SERIES[LOG2_SERIES.len() - 1];
    for c in LOG2_SERIES.iter().rev().skip(1) {
        p = p * s2 + c;
    }
    e + s * p
}

/// A double's mantissa bits, and 1.0's bits (its exponent).
pub(crate) const MANTISSA: u64 = (1 << 52) - 1;
pub(crate) const ONE: u64 = 0x3ff0_0000_0000_0000;

/// log2 m = sum over k of 2 / ((2k + 1) ln 2) s^(2k + 1): the coefficients of s, s^3, ...
pub(crate) const LOG2_SERIES: [f64; 9] = {
    let mut c = [0.0; 9];
    let mut k = 0;
    while k < 9 {
        c[k] = 2.0 / ((2 * k + 1) as f64 * std::f64::consts::LN_2);
        k += 1;
    }
    c
};

#[cfg(test)]
#[path = "mip_tests.rs"]
mod tests;
