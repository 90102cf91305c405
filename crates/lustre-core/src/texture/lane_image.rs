//! An image texture read at eight points at once: with AVX2, the UV transform on eight f32
//! lanes, then on each half of four f64 lanes the level of detail (its log2 included), the
//! two levels' texel positions, floors, weights and wrapped tap indices, the taps gathered
//! from the pyramid's one texel array, and the bilinear and trilinear blends; each lane by
//! the operations of [`ImageTexture::read`] in its order, so each has its bits.
//!
//! The lanes wrap indices with masks, so they take pyramids whose every side is a power of
//! two (any wrap mode) and clamped images of any size; other images, and processors
//! without AVX2, are read point by point.

use super::{ImageTexture, TexPoint};
use crate::lanes::{LANES, M8};

impl ImageTexture {
    /// [`ImageTexture::read`] at `points[l]` for each lane `l` of `active`, into `out[l]`;
    /// the other lanes of `out` are left as they are.
    #[inline]
    pub(super) fn read_lanes<const N: usize>(
        &self,
        points: &[TexPoint; LANES],
        active: M8,
        out: &mut [[f64; N]; LANES],
    ) {
        #[cfg(target_arch = "x86_64")]
        if super::simd::avx2() && (self.wrap == super::Wrap::Clamp || self.map.is_power_of_two()) {
            // SAFETY: the processor has AVX2.
            unsafe { avx2::read::<N>(self, points, active, out) };
            return;
        }
        active
            .lanes()
            .for_each(|l| out[l] = self.read::<N>(&points[l]));
    }
}

#[cfg(target_arch = "x86_64")]
pub(super) mod avx2 {
    use super::super::mip::Span;
    use super::super::simd::*;
    use super::super::{Filter, UvTransform, Wrap};
    use super::*;
    use std::arch::x86_64::*;

    /// [`UvTransform::apply`] on eight points (f32, its operations in its order).
    #[target_feature(enable = "avx2")]
    #[inline]
    pub(in super::super) fn transform(t: &UvTransform, p: Points8) -> Points8 {
        if t.is_identity() {
            return p;
        }
        let (sx, sy) = (_mm256_set1_ps(t.scale.x), _mm256_set1_ps(t.scale.y));
        let rotation = (t.rotation != 0.0).then(|| {
            let (s, c) = t.rotation.sin_cos();
            (_mm256_set1_ps(s), _mm256_set1_ps(c))
        });
        let linear = |x: __m256, y: __m256| {
            let (x, y) = (_mm256_mul_ps(x, sx), _mm256_mul_ps(y, sy));
            match rotation {
                None => (x, y),
                Some((s, c)) => (
                    _mm256_sub_ps(_mm256_mul_ps(c, x), _mm256_mul_ps(s, y)),
                    _mm256_add_ps(_mm256_mul_ps(s, x), _mm256_mul_ps(c, y)),
                ),
            }
        };
        let (u, v) = linear(p.u, p.v);
        let (dxu, dxv) = linear(p.dxu, p.dxv);
        let (dyu, dyv) = linear(p.dyu, p.dyv);
        Points8 {
            u: _mm256_add_ps(u, _mm256_set1_ps(t.offset.x)),
            v: _mm256_add_ps(v, _mm256_set1_ps(t.offset.y)),
            dxu,
            dxv,
            dyu,
            dyv,
        }
    }

    /// The lanes' reads (see the module's comment).
    ///
    /// # Safety
    /// The processor has AVX2; the image's wrap is `Clamp` or its pyramid's sides are
    /// powers of two.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn read<const N: usize>(
        img: &ImageTexture,
        points: &[TexPoint; LANES],
        active: M8,
        out: &mut [[f64; N]; LANES],
    ) {
        let q = transform(&img.transform, Points8::load(points));
        // v = 0 is the image's bottom row; then a non-finite coordinate reads as 0.
        let v = _mm256_sub_ps(_mm256_set1_ps(1.0), q.v);
        let (u, v) = (widen(finite_or_zero_ps(q.u)), widen(finite_or_zero_ps(v)));
        let d = [widen(q.dxu), widen(q.dxv), widen(q.dyu), widen(q.dyv)];
        let mut channels = [[_mm256_setzero_pd(); 2]; N];
        for h in 0..2 {
            let lanes = match img.filter {
                Filter::Trilinear => {
                    trilinear::<N>(img, u[h], v[h], [d[0][h], d[1][h], d[2][h], d[3][h]])
                }
                Filter::Bilinear => {
                    // SAFETY: level 0 exists.
                    unsafe { bilinear::<N>(img, _mm256_setzero_si256(), u[h], v[h]) }
                }
            };
            for k in 0..N {
                channels[k][h] = lanes[k];
            }
        }
        store_lanes::<N>(&channels, mask_bits(active), out);
    }

    /// [`super::super::mip::MipMap::trilinear_channels`] on four lanes: the level of
    /// detail of the footprint `d` (the x derivative's u and v, the y derivative's), the
    /// finer level's read, and where the level of detail is not an integer the blend
    /// toward the coarser level's.
    #[target_feature(enable = "avx2")]
    #[inline]
    fn trilinear<const N: usize>(
        img: &ImageTexture,
        u: __m256d,
        v: __m256d,
        d: [__m256d; 4],
    ) -> [__m256d; N] {
        let (_, spans) = img.map.spans();
        let (w, h) = (
            _mm256_set1_pd(spans[0].size[0]),
            _mm256_set1_pd(spans[0].size[1]),
        );
        let len2 = |du: __m256d, dv: __m256d| {
            let (a, b) = (_mm256_mul_pd(du, w), _mm256_mul_pd(dv, h));
            _mm256_add_pd(_mm256_mul_pd(a, a), _mm256_mul_pd(b, b))
        };
        let width2 = max_num(len2(d[0], d[1]), len2(d[2], d[3]));
        let top = _mm256_set1_pd(img.map.top());
        let finite = is_finite(width2);
        let above = _mm256_and_pd(
            finite,
            _mm256_cmp_pd::<_CMP_GT_OQ>(width2, _mm256_set1_pd(1.0)),
        );
        let from_log = _mm256_min_pd(_mm256_mul_pd(_mm256_set1_pd(0.5), lod_log2(width2)), top);
        let lod = select(above, from_log, select(finite, _mm256_setzero_pd(), top));
        let fine = _mm256_round_pd::<{ _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC }>(lod);
        let t = _mm256_sub_pd(lod, fine);
        // SAFETY: `fine` is a level in [0, top], `coarse` the next one, at most `top`.
        let a = unsafe { bilinear::<N>(img, to_i64(fine), u, v) };
        let blended = _mm256_cmp_pd::<_CMP_NEQ_UQ>(t, _mm256_setzero_pd());
        if _mm256_movemask_pd(blended) == 0 {
            return a;
        }
        let coarse = _mm256_min_pd(_mm256_add_pd(fine, _mm256_set1_pd(1.0)), top);
        // SAFETY: as above.
        let b = unsafe { bilinear::<N>(img, to_i64(coarse), u, v) };
        std::array::from_fn(|k| {
            let lerp = _mm256_add_pd(a[k], _mm256_mul_pd(t, _mm256_sub_pd(b[k], a[k])));
            select(blended, lerp, a[k])
        })
    }

    /// `Wrap::index` of the lanes' indices `i` on sides `n`, where `Clamp` or `n` is a
    /// power of two (a repeat is a mask, a mirror a mask and a reflection).
    #[target_feature(enable = "avx2")]
    #[inline]
    fn wrap_index(wrap: Wrap, i: __m256i, n: __m256i) -> __m256i {
        let one = _mm256_set1_epi64x(1);
        let last = _mm256_sub_epi64(n, one);
        match wrap {
            Wrap::Repeat => _mm256_and_si256(i, last),
            Wrap::Clamp => {
                let zero = _mm256_setzero_si256();
                let i = _mm256_blendv_epi8(i, zero, _mm256_cmpgt_epi64(zero, i));
                _mm256_blendv_epi8(i, last, _mm256_cmpgt_epi64(i, last))
            }
            Wrap::Mirror => {
                let period_last = _mm256_sub_epi64(_mm256_add_epi64(n, n), one);
                let m = _mm256_and_si256(i, period_last);
                let reflected = _mm256_sub_epi64(period_last, m);
                _mm256_blendv_epi8(m, reflected, _mm256_cmpgt_epi64(m, last))
            }
        }
    }

    /// [`super::super::mip::Level::bilinear_channels`] on four lanes, each lane on its own
    /// level (`level`, i64 lanes).
    ///
    /// # Safety
    /// Every lane of `level` is a level of the image's pyramid.
    #[target_feature(enable = "avx2")]
    #[inline]
    unsafe fn bilinear<const N: usize>(
        img: &ImageTexture,
        level: __m256i,
        u: __m256d,
        v: __m256d,
    ) -> [__m256d; N] {
        const FIELDS: i64 = (std::mem::size_of::<Span>() / 8) as i64;
        const _: () = assert!(std::mem::size_of::<Span>() == 40);
        let (texels, spans) = img.map.spans();
        let first = _mm_cvtsi128_si64(_mm256_castsi256_si128(level));
        let shared = _mm256_cmpeq_epi64(level, _mm256_set1_epi64x(first));
        let (width, height, start, sx, sy) =
            if _mm256_movemask_pd(_mm256_castsi256_pd(shared)) == 0b1111 {
                // The four lanes read one level (the common case: neighbouring pixels'
                // footprints): its fields broadcast.
                // SAFETY: `first` is a lane of `level`, a level of the pyramid.
                let s = unsafe { spans.get_unchecked(first as usize) };
                (
                    _mm256_set1_epi64x(s.width as i64),
                    _mm256_set1_epi64x(s.height as i64),
                    _mm256_set1_epi64x(s.start as i64),
                    _mm256_set1_pd(s.size[0]),
                    _mm256_set1_pd(s.size[1]),
                )
            } else {
                let fields = spans.as_ptr() as *const i64;
                let row = _mm256_mul_epu32(level, _mm256_set1_epi64x(FIELDS));
                let field = |k: i64| _mm256_add_epi64(row, _mm256_set1_epi64x(k));
                // SAFETY: each lane's level is a span of five 8-byte fields (`Span`,
                // `repr(C)`): width, height and start as usize, then the size as two f64.
                unsafe {
                    (
                        _mm256_i64gather_epi64::<8>(fields, field(0)),
                        _mm256_i64gather_epi64::<8>(fields, field(1)),
                        _mm256_i64gather_epi64::<8>(fields, field(2)),
                        _mm256_i64gather_pd::<8>(fields as *const f64, field(3)),
                        _mm256_i64gather_pd::<8>(fields as *const f64, field(4)),
                    )
                }
            };
        let half = _mm256_set1_pd(0.5);
        let position = |c: __m256d, size: __m256d| {
            let x = clamp(_mm256_sub_pd(_mm256_mul_pd(c, size), half), -1e15, 1e15);
            let cell = floor(x);
            (to_i64(cell), _mm256_sub_pd(x, cell))
        };
        let ((x0, tx), (y0, ty)) = (position(u, sx), position(v, sy));
        let one = _mm256_set1_epi64x(1);
        let wrap = img.wrap;
        let (xa, xb) = (
            wrap_index(wrap, x0, width),
            wrap_index(wrap, _mm256_add_epi64(x0, one), width),
        );
        let (ya, yb) = (
            wrap_index(wrap, y0, height),
            wrap_index(wrap, _mm256_add_epi64(y0, one), height),
        );
        // Rows and columns are under 2^32, so the low halves' product is exact.
        let top = _mm256_add_epi64(start, _mm256_mul_epu32(ya, width));
        let bottom = _mm256_add_epi64(start, _mm256_mul_epu32(yb, width));
        // Each tap's index in f32 units: three channels a texel.
        let floats = |i: __m256i| _mm256_add_epi64(_mm256_add_epi64(i, i), i);
        let taps = [
            floats(_mm256_add_epi64(top, xa)),
            floats(_mm256_add_epi64(top, xb)),
            floats(_mm256_add_epi64(bottom, xa)),
            floats(_mm256_add_epi64(bottom, xb)),
        ];
        let base = texels.as_ptr() as *const f32;
        std::array::from_fn(|k| {
            // SAFETY: every tap is a texel of its lane's level (wrapped into its sides),
            // channel k < 3 of it.
            let tap =
                |i: __m256i| _mm256_cvtps_pd(unsafe { _mm256_i64gather_ps::<4>(base.add(k), i) });
            let (a, b, c, d) = (tap(taps[0]), tap(taps[1]), tap(taps[2]), tap(taps[3]));
            let lerp =
                |a: __m256d, b: __m256d, t| _mm256_add_pd(a, _mm256_mul_pd(t, _mm256_sub_pd(b, a)));
            lerp(lerp(a, b, tx), lerp(c, d, tx), ty)
        })
    }
}
