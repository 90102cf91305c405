//! [`MipMap::trilinear`] at eight points together: each point's level of detail and taps
//! as the one-point lookup finds them, the positions, weights and blends computed in lanes
//! (plain arrays whose loops the compiler vectorises) with the one-point lookup's IEEE-754
//! double-precision operations in the same order, so each lane's value is its bits.

use super::{finite_or_zero, floor_i64, lerp, MipMap};
use crate::texture::Wrap;

/// Points looked up together.
pub const LANES: usize = 8;

type Lane = [f64; LANES];

#[inline(always)]
fn lane(f: impl Fn(usize) -> f64) -> Lane {
    std::array::from_fn(f)
}

impl MipMap {
    /// [`MipMap::trilinear`] at the lanes where `active` is set (the others read zero).
    #[inline(always)]
    pub fn trilinear_lanes(
        &self,
        u: &[f32; LANES],
        v: &[f32; LANES],
        duv_dx: &[[f32; 2]; LANES],
        duv_dy: &[[f32; 2]; LANES],
        wrap: Wrap,
        active: &[bool; LANES],
    ) -> [[f64; 3]; LANES] {
        let mut level = [0usize; LANES];
        let mut t = [0.0f64; LANES];
        for i in 0..LANES {
            if active[i] {
                (level[i], t[i]) = self.level_of_detail(duv_dx[i], duv_dy[i]);
            }
        }
        let a = self.bilinear_lanes(&level, u, v, wrap, active);
        let top = self.levels.len() - 1;
        let second: [bool; LANES] =
            std::array::from_fn(|i| active[i] && !(t[i] == 0.0 || level[i] + 1 > top));
        if !second.contains(&true) {
            return a;
        }
        let next = level.map(|l| (l + 1).min(top));
        let b = self.bilinear_lanes(&next, u, v, wrap, &second);
        std::array::from_fn(|i| {
            if second[i] {
                std::array::from_fn(|k| lerp(a[i][k], b[i][k], t[i]))
            } else {
                a[i]
            }
        })
    }

    /// `Level::bilinear` of level `level[i]` at each active lane.
    #[inline(always)]
    fn bilinear_lanes(
        &self,
        level: &[usize; LANES],
        u: &[f32; LANES],
        v: &[f32; LANES],
        wrap: Wrap,
        active: &[bool; LANES],
    ) -> [[f64; 3]; LANES] {
        let w = lane(|i| self.levels[level[i]].width as f64);
        let h = lane(|i| self.levels[level[i]].height as f64);
        let x = lane(|i| (finite_or_zero(u[i]) as f64 * w[i] - 0.5).clamp(-1e15, 1e15));
        let y = lane(|i| (finite_or_zero(v[i]) as f64 * h[i] - 0.5).clamp(-1e15, 1e15));
        let x0: [i64; LANES] = x.map(floor_i64);
        let y0: [i64; LANES] = y.map(floor_i64);
        let tx = lane(|i| x[i] - x0[i] as f64);
        let ty = lane(|i| y[i] - y0[i] as f64);
        // The four taps (top left, top right, bottom left, bottom right), each wrapped:
        // inside the image the texels the one-point lookup reads directly.
        let mut taps = [[[0.0f32; 3]; LANES]; 4];
        for i in 0..LANES {
            if active[i] {
                let l = &self.levels[level[i]];
                let ([xa, xb], [ya, yb]) = l.tap_lines(x0[i], y0[i], wrap);
                let (top, bottom) = (ya * l.width, yb * l.width);
                taps[0][i] = l.texels[top + xa];
                taps[1][i] = l.texels[top + xb];
                taps[2][i] = l.texels[bottom + xa];
                taps[3][i] = l.texels[bottom + xb];
            }
        }
        let mut out = [[0.0f64; 3]; LANES];
        for k in 0..3 {
            let tap = |j: usize| lane(|i| taps[j][i][k] as f64);
            let (a, b, c, d) = (tap(0), tap(1), tap(2), tap(3));
            let top = lane(|i| lerp(a[i], b[i], tx[i]));
            let bottom = lane(|i| lerp(c[i], d[i], tx[i]));
            for i in 0..LANES {
                out[i][k] = lerp(top[i], bottom[i], ty[i]);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Random points and footprints (magnified, minified past the coarsest level, blends
    /// between levels, far outside [0, 1], non-finite) on images of odd and power-of-two
    /// sides, in each wrap mode: every lane has the one-point lookup's bits.
    #[test]
    fn the_lanes_give_the_one_point_bits() {
        let mut seed = 7u32;
        let mut rnd = || {
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (seed >> 8) as f32 / (1u32 << 24) as f32
        };
        for (w, h) in [(13, 7), (16, 16), (1, 5), (64, 32)] {
            let texels = (0..w * h)
                .map(|i| {
                    [
                        (i % 7) as f32 * 0.1,
                        (i % 5) as f32 * 0.2,
                        0.3 + (i % 3) as f32,
                    ]
                })
                .collect();
            let map = MipMap::build(w, h, texels);
            for wrap in [Wrap::Repeat, Wrap::Clamp, Wrap::Mirror] {
                for round in 0..200 {
                    let u: [f32; LANES] = std::array::from_fn(|_| rnd() * 6.0 - 3.0);
                    let mut v: [f32; LANES] = std::array::from_fn(|_| rnd() * 6.0 - 3.0);
                    if round % 17 == 0 {
                        v[3] = f32::NAN;
                        v[5] = 1e20;
                    }
                    let scale = [0.0, 0.001, 0.03, 0.3, 3.0][round % 5];
                    let dx: [[f32; 2]; LANES] =
                        std::array::from_fn(|_| [rnd() * scale, rnd() * scale]);
                    let dy: [[f32; 2]; LANES] =
                        std::array::from_fn(|_| [rnd() * scale, -rnd() * scale]);
                    let active: [bool; LANES] = std::array::from_fn(|i| (i + round) % 7 != 0);
                    let got = map.trilinear_lanes(&u, &v, &dx, &dy, wrap, &active);
                    for i in (0..LANES).filter(|&i| active[i]) {
                        let want = map.trilinear(u[i], v[i], dx[i], dy[i], wrap);
                        assert_eq!(
                            got[i].map(f64::to_bits),
                            want.map(f64::to_bits),
                            "{w}x{h} {wrap:?} lane {i}: {} {}",
                            u[i],
                            v[i]
                        );
                    }
                }
            }
        }
    }
}
