//! The trilinear lookup of eight points at once (the lanes of a renderer's batch): each
//! lane's level of detail, its two levels' texel positions, floors and weights computed as
//! loops over the lanes, then each lane's taps gathered and blended, every lane with the
//! operations of [`MipMap::trilinear_channels`] and so its bits.

use super::{finite_or_zero, floor_clamped, lerp, lod_of_width2, MipMap, Wrap};
use crate::lanes::{LANES, M8};

impl MipMap {
    /// [`MipMap::trilinear_channels`] at `uv[l]` with the footprint `duv_dx[l]`,
    /// `duv_dy[l]` for each lane `l` of `active`, into `out[l]`; the other lanes of `out`
    /// are left as they are.
    #[inline]
    pub fn trilinear_lanes<const N: usize>(
        &self,
        uv: &[[f32; 2]; LANES],
        duv_dx: &[[f32; 2]; LANES],
        duv_dy: &[[f32; 2]; LANES],
        wrap: Wrap,
        active: M8,
        out: &mut [[f64; N]; LANES],
    ) {
        let [w, h] = self.levels[0].size;
        let len2 = |d: [f32; 2]| {
            let (a, b) = (d[0] as f64 * w, d[1] as f64 * h);
            a * a + b * b
        };
        let mut width2 = [0.0; LANES];
        for (l, w2) in width2.iter_mut().enumerate() {
            *w2 = len2(duv_dx[l]).max(len2(duv_dy[l]));
        }
        // The logarithm only where a lane reads (a library call each); the others read
        // level 0.
        let mut lod = [0.0; LANES];
        for l in active.lanes() {
            lod[l] = lod_of_width2(width2[l], self.top);
        }
        let last = self.levels.len() - 1;
        let mut fine = [0usize; LANES];
        let mut blend = [0.0; LANES];
        // Per lane: the sizes of its fine level (x, y) and of the next (x, y; the fine one
        // again on the coarsest level, whose blend is 0).
        let mut size = [[0.0; LANES]; 4];
        for l in 0..LANES {
            debug_assert!((0.0..=self.top).contains(&lod[l]), "{}", lod[l]);
            // SAFETY: lod is in [0, top], inside usize's range.
            let l0 = unsafe { lod[l].to_int_unchecked::<usize>() };
            fine[l] = l0;
            blend[l] = lod[l] - l0 as f64;
            let (f, c) = (self.levels[l0].size, self.levels[(l0 + 1).min(last)].size);
            (size[0][l], size[1][l], size[2][l], size[3][l]) = (f[0], f[1], c[0], c[1]);
        }
        let mut coord = [[0.0; LANES]; 4];
        for l in 0..LANES {
            let (u, v) = (
                finite_or_zero(uv[l][0]) as f64,
                finite_or_zero(uv[l][1]) as f64,
            );
            (coord[0][l], coord[1][l], coord[2][l], coord[3][l]) = (u, v, u, v);
        }
        let mut cell = [[0i64; LANES]; 4];
        let mut frac = [[0.0; LANES]; 4];
        for k in 0..4 {
            for l in 0..LANES {
                let x = (coord[k][l] * size[k][l] - 0.5).clamp(-1e15, 1e15);
                cell[k][l] = floor_clamped(x);
                frac[k][l] = x - cell[k][l] as f64;
            }
        }
        for l in active.lanes() {
            let a = self.levels[fine[l]]
                .blend_taps::<N>(cell[0][l], cell[1][l], frac[0][l], frac[1][l], wrap);
            if blend[l] == 0.0 || fine[l] == last {
                out[l] = a;
                continue;
            }
            let b = self.levels[fine[l] + 1]
                .blend_taps::<N>(cell[2][l], cell[3][l], frac[2][l], frac[3][l], wrap);
            let mut o = [0.0; N];
            for (k, o) in o.iter_mut().enumerate() {
                *o = lerp(a[k], b[k], blend[l]);
            }
            out[l] = o;
        }
    }
}
