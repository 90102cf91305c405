//! The environment prefiltered per roughness: the first factor of the split sum.
//!
//! Karis (2013) splits the glossy integral `integral L(l) f(v, l) cos(theta_l) dl` into the
//! average radiance over the lobe times the lobe's directional albedo. The first factor is
//! precomputed per roughness by convolving the map with the GGX lobe under the assumption
//! n = v = r (the view along the reflected direction), weighting each importance sample of
//! the GGX normal distribution by n . l ("Real Shading in Unreal Engine 4", SIGGRAPH 2013
//! course notes, section "Image-based lighting", the `PrefilterEnvMap` procedure). With
//! n = v the sampled density of l is D(h) / 4, so the kernel is
//!
//! ```text
//! K_alpha(l; r) ~ D_alpha(h) max(r . l, 0),   h = (r + l) / |r + l|,
//! D_alpha(h) = alpha^2 / (pi ((r . h)^2 (alpha^2 - 1) + 1)^2)     (GGX, Walter et al. 2007, Eq. 33)
//! ```
//!
//! normalised to unit weight, so a level holds the kernel-weighted *mean* radiance.
//!
//! Levels: `LEVELS` roughness values alpha_k = (k / (LEVELS - 1))^2 (uniform in the
//! "perceptual" roughness sqrt(alpha)), level 0 being the map itself (a mirror). Each level
//! halves the resolution of the one before down to 32 x 16, since a wider kernel needs
//! fewer texels. A level is filtered with `SAMPLES` Hammersley samples per texel, each read
//! from a box-filtered mip chain at the level whose texel solid angle matches the sample's
//! (filtered importance sampling, Krivanek and Colbert 2008, GPU Gems 3 ch. 20, Eq. 20-3
//! with their +1 bias), so the result is smooth with few samples. Lookups between levels
//! interpolate linearly in alpha; within a level, bilinearly.
//!
//! Cost: for a 512 x 256 base, about 6 million bilinear reads once per map; the base map is
//! at most `BASE_WIDTH` wide (a larger map is box-filtered down), so a mirror's reflection
//! is as sharp as a 512 x 256 panorama (0.7 degrees per texel), not the full map.

use crate::environment::stratified_sums;
use crate::math::{Frame, Vec2, Vec3};
use crate::spectrum::Spectrum;
use std::f32::consts::PI;

/// Number of roughness levels (level 0: the mirror).
pub const LEVELS: usize = 7;
/// Importance samples per texel of a filtered level.
pub const SAMPLES: u32 = 128;
/// The widest base level (texels); larger maps are filtered down to it.
pub const BASE_WIDTH: u32 = 512;

/// The GGX roughness of level k.
pub fn level_alpha(k: usize) -> f32 {
    let r = k as f32 / (LEVELS - 1) as f32;
    r * r
}

/// A linear-sRGB equirectangular image in the map frame (row 0 at the top, width = 2 height).
#[derive(Clone, Debug)]
pub struct RgbImage {
    pub width: u32,
    pub height: u32,
    pub texels: Vec<[f32; 3]>,
}

impl RgbImage {
    /// `texels` resampled to `width` (box filter: the mean of the source texels' centres that
    /// fall inside each target texel, at least the nearest one).
    pub fn resampled(src: &RgbImage, width: u32) -> RgbImage {
        let width = width.max(2);
        let height = width / 2;
        if width == src.width && height == src.height {
            return src.clone();
        }
        let ss = (src.width as f32 / width as f32).ceil().max(1.0) as u32;
        let inv = 1.0 / (ss * ss) as f32;
        let sums = stratified_sums(width, height, ss, |sum, uv| {
            let sx = ((uv.x * src.width as f32) as u32).min(src.width - 1);
            let sy = ((uv.y * src.height as f32) as u32).min(src.height - 1);
            let t = src.texels[(sy * src.width + sx) as usize];
            for c in 0..3 {
                sum[c] += t[c];
            }
        });
        let texels = sums.into_iter().map(|s| s.map(|s| s * inv)).collect();
        RgbImage {
            width,
            height,
            texels,
        }
    }

    /// Half the size, each texel the solid-angle-weighted mean of its 2 x 2 children.
    fn halved(&self) -> RgbImage {
        let (w, h) = ((self.width / 2).max(2), (self.height / 2).max(1));
        let mut texels = Vec::with_capacity((w * h) as usize);
        for y in 0..h {
            for x in 0..w {
                let mut sum = [0.0f32; 3];
                let mut weight = 0.0;
                for dy in 0..2 {
                    let sy = (2 * y + dy).min(self.height - 1);
                    let s = ((sy as f32 + 0.5) / self.height as f32 * PI).sin();
                    for dx in 0..2 {
                        let sx = (2 * x + dx).min(self.width - 1);
                        let t = self.texels[(sy * self.width + sx) as usize];
                        for c in 0..3 {
                            sum[c] += t[c] * s;
                        }
                        weight += s;
                    }
                }
                texels.push(sum.map(|v| v / weight.max(1e-12)));
            }
        }
        RgbImage {
            width: w,
            height: h,
            texels,
        }
    }

    /// Bilinear read at map direction `d` (u wraps, v clamps).
    pub fn bilinear(&self, d: Vec3) -> [f32; 3] {
        let (taps, weights) = bilinear_taps(self.width, self.height, d);
        let mut out = [0.0f32; 3];
        for (i, w) in taps.into_iter().zip(weights) {
            let t = self.texels[i];
            for c in 0..3 {
                out[c] += t[c] * w;
            }
        }
        out
    }
}

/// The four texels around map direction `d` and their bilinear weights.
#[inline]
fn bilinear_taps(width: u32, height: u32, d: Vec3) -> ([usize; 4], [f32; 4]) {
    bilinear_taps_uv(width, height, crate::environment::uv_of_direction(d))
}

/// The four texels around equirectangular coordinates `uv` and their bilinear weights.
#[inline]
fn bilinear_taps_uv(width: u32, height: u32, uv: Vec2) -> ([usize; 4], [f32; 4]) {
    let x = uv.x * width as f32 - 0.5;
    let y = (uv.y * height as f32 - 0.5).clamp(0.0, (height - 1) as f32);
    let (x0, y0) = (super::equirect::floor(x), super::equirect::floor(y));
    let (fx, fy) = (x - x0, y - y0);
    // u is in [0, 1], so x0 is in [-1, width - 1]: the wrap needs no division.
    let w = width as i64;
    let x0 = x0 as i64;
    let xa = if x0 < 0 { x0 + w } else { x0.min(w - 1) } as usize;
    let xb = if xa + 1 >= width as usize { 0 } else { xa + 1 };
    let ya = y0 as usize;
    let yb = (ya + 1).min(height as usize - 1);
    let row = width as usize;
    (
        [ya * row + xa, ya * row + xb, yb * row + xa, yb * row + xb],
        [
            (1.0 - fx) * (1.0 - fy),
            fx * (1.0 - fy),
            (1.0 - fx) * fy,
            fx * fy,
        ],
    )
}

/// The i-th of n points of the Hammersley set (radical inverse in base 2).
pub fn hammersley(i: u32, n: u32) -> Vec2 {
    Vec2::new(
        (i as f32 + 0.5) / n as f32,
        crate::sampling::radical_inverse(i as u64, 2) as f32,
    )
}

/// A GGX half vector around +z for the uniform sample `u` (Walter et al. 2007, Eq. 35-36).
pub fn sample_ggx(alpha: f32, u: Vec2) -> Vec3 {
    let tan2 = alpha * alpha * u.x / (1.0 - u.x).max(1e-7);
    let cos_t = 1.0 / (1.0 + tan2).sqrt();
    let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
    let phi = 2.0 * PI * u.y;
    Vec3::new(sin_t * phi.cos(), sin_t * phi.sin(), cos_t)
}

/// GGX normal distribution D(h) at cos(theta_h) (Walter et al. 2007, Eq. 33).
pub fn ggx_d(alpha: f32, cos_h: f32) -> f32 {
    let a2 = alpha * alpha;
    let t = cos_h * cos_h * (a2 - 1.0) + 1.0;
    a2 / (PI * t * t)
}

/// The mean resultant length |E\[l\]| = E\[l . r\] of the GGX reflection lobe of roughness
/// alpha seen at normal incidence: l = reflect(r, h) with h drawn from D(h) cos(theta_h),
/// whose density is D(h) / 4, the shape of a microfacet model's f cos(theta_i) =
/// F D G / (4 cos(theta_o)) with F and G constant. 1 for a mirror, 2/3 for a cosine lobe.
/// The equivalent-roughness rule of the split-sum tables ([`super::split_sum`]) inverts
/// it: a lobe of the same concentration is lit by the level of that alpha. (The level's
/// kernel itself carries Karis's extra n . l weight; matching against it instead made
/// every lobe about 1.4 times too rough and doubled the error on rough copper.)
pub fn lobe_concentration(alpha: f32) -> f32 {
    if alpha <= 0.0 {
        return 1.0;
    }
    let n = 4096;
    let (mut sum_w, mut sum_c) = (0.0f64, 0.0f64);
    for i in 0..n {
        let h = sample_ggx(alpha, hammersley(i, n));
        let cos_l = 2.0 * h.z * h.z - 1.0;
        if cos_l > 0.0 {
            sum_w += 1.0;
            sum_c += cos_l as f64;
        }
    }
    (sum_c / sum_w.max(1e-30)) as f32
}

/// The prefiltered levels, each stored per colour context ("group"): RGB in one group, or
/// the raster's spectral wavelength groups, every texel upsampled once.
#[derive(Clone, Debug)]
pub struct Pyramid {
    pub levels: Vec<Level>,
    pub groups: usize,
}

#[derive(Clone, Debug)]
pub struct Level {
    pub width: u32,
    pub height: u32,
    pub alpha: f32,
    /// `groups` blocks of `width * height` texels.
    pub texels: Vec<Spectrum>,
}

impl Pyramid {
    /// Filter `base` (already at most [`BASE_WIDTH`] wide) into the levels, then convert
    /// each texel once with `convert` into each group's lanes.
    pub fn build(
        base: &RgbImage,
        groups: usize,
        mut convert: impl FnMut([f32; 3], &mut [Spectrum]),
    ) -> Pyramid {
        let mut mips = vec![base.clone()];
        while mips.last().is_some_and(|m| m.width > 8) {
            let next = mips.last().map(RgbImage::halved);
            mips.extend(next);
        }
        let mut levels = Vec::with_capacity(LEVELS);
        for k in 0..LEVELS {
            let alpha = level_alpha(k);
            let width = (base.width >> k).max(base.width.min(32)).max(2);
            let rgb = if k == 0 {
                base.clone()
            } else {
                filter_level(&mips, alpha, width)
            };
            let count = rgb.texels.len();
            let mut texels = vec![Spectrum::ZERO; groups * count];
            let mut scratch = vec![Spectrum::ZERO; groups];
            for (i, t) in rgb.texels.iter().enumerate() {
                convert(*t, &mut scratch);
                for g in 0..groups {
                    texels[g * count + i] = scratch[g];
                }
            }
            levels.push(Level {
                width: rgb.width,
                height: rgb.height,
                alpha,
                texels,
            });
        }
        Pyramid { levels, groups }
    }

    /// The mean radiance over the GGX kernel of roughness `alpha` around map direction `d`,
    /// in group `group`'s lanes.
    #[inline]
    pub fn lookup(&self, group: usize, d: Vec3, alpha: f32) -> Spectrum {
        let last = self.levels.len() - 1;
        let r = alpha.clamp(0.0, 1.0).sqrt() * last as f32;
        // r >= 0: truncation is its floor.
        let k0 = (r as usize).min(last);
        let k1 = (k0 + 1).min(last);
        let t = r - k0 as f32;
        // One (u, v) for both levels, from the polynomial arctangent.
        let uv = crate::environment::uv_of_direction(d);
        let a = self.levels[k0].bilinear(group, uv);
        if t <= 0.0 || k1 == k0 {
            return a;
        }
        a * (1.0 - t) + self.levels[k1].bilinear(group, uv) * t
    }
}

impl Level {
    #[inline]
    fn bilinear(&self, group: usize, uv: Vec2) -> Spectrum {
        let (taps, weights) = bilinear_taps_uv(self.width, self.height, uv);
        let base = group * (self.width * self.height) as usize;
        let t = &self.texels[base..];
        t[taps[0]] * weights[0]
            + t[taps[1]] * weights[1]
            + t[taps[2]] * weights[2]
            + t[taps[3]] * weights[3]
    }
}

/// One filtered level: every texel the GGX-kernel mean of the environment around its centre.
fn filter_level(mips: &[RgbImage], alpha: f32, width: u32) -> RgbImage {
    let height = width / 2;
    let base = &mips[0];
    let texel_omega = 4.0 * PI / (base.width * base.height) as f32;
    let samples: Vec<(Vec3, f32, f32)> = (0..SAMPLES)
        .filter_map(|i| {
            let h = sample_ggx(alpha, hammersley(i, SAMPLES));
            let cos_l = 2.0 * h.z * h.z - 1.0;
            if cos_l <= 0.0 {
                return None;
            }
            let l = Vec3::new(2.0 * h.z * h.x, 2.0 * h.z * h.y, cos_l);
            // Density of l with n = v: D(h) (n.h) / (4 v.h) = D(h) / 4.
            let pdf = ggx_d(alpha, h.z) / 4.0;
            let omega_s = 1.0 / (SAMPLES as f32 * pdf.max(1e-12));
            let mip = (0.5 * (omega_s / texel_omega).log2() + 1.0).max(0.0);
            Some((l, cos_l, mip))
        })
        .collect();
    let mut texels = Vec::with_capacity((width * height) as usize);
    for y in 0..height {
        for x in 0..width {
            let uv = Vec2::new(
                (x as f32 + 0.5) / width as f32,
                (y as f32 + 0.5) / height as f32,
            );
            let r = crate::environment::direction_of_uv(uv);
            let frame = Frame::from_normal(r);
            let mut sum = [0.0f32; 3];
            let mut weight = 0.0f32;
            for &(l, cos_l, mip) in &samples {
                let dir = frame.to_world(l);
                let c = read_mip(mips, dir, mip);
                for k in 0..3 {
                    sum[k] += c[k] * cos_l;
                }
                weight += cos_l;
            }
            texels.push(sum.map(|s| s / weight.max(1e-12)));
        }
    }
    RgbImage {
        width,
        height,
        texels,
    }
}

/// Trilinear read of the mip chain at fractional level `mip`.
fn read_mip(mips: &[RgbImage], d: Vec3, mip: f32) -> [f32; 3] {
    let last = mips.len() - 1;
    let m = mip.min(last as f32);
    let m0 = m.floor() as usize;
    let m1 = (m0 + 1).min(last);
    let t = m - m0 as f32;
    let a = mips[m0].bilinear(d);
    if m1 == m0 || t <= 0.0 {
        return a;
    }
    let b = mips[m1].bilinear(d);
    [0, 1, 2].map(|c| a[c] * (1.0 - t) + b[c] * t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_constant_map_stays_constant_at_every_level() {
        let base = RgbImage {
            width: 64,
            height: 32,
            texels: vec![[0.5, 1.0, 2.0]; 64 * 32],
        };
        let p = Pyramid::build(&base, 1, |t, out| out[0] = Spectrum::rgb(t[0], t[1], t[2]));
        for alpha in [0.0, 0.05, 0.3, 0.77, 1.0] {
            for d in [Vec3::Y, Vec3::new(0.6, 0.0, 0.8), -Vec3::Y] {
                let v = p.lookup(0, d, alpha);
                for (c, want) in [0.5, 1.0, 2.0].into_iter().enumerate() {
                    assert!((v[c] - want).abs() < 1e-4 * want, "{alpha} {d}: {v:?}");
                }
            }
        }
    }

    #[test]
    fn the_lobe_concentration_falls_from_a_mirror_to_a_wide_lobe() {
        assert_eq!(lobe_concentration(0.0), 1.0);
        let mut last = 1.0;
        for k in 1..=10 {
            let c = lobe_concentration(k as f32 / 10.0);
            assert!(c < last, "not decreasing at {k}: {c} >= {last}");
            last = c;
        }
        // GGX at alpha = 1 is D = 1/pi: h cosine-distributed about r; l then spreads
        // wider than a cosine lobe (whose concentration is 2/3).
        assert!(last < 2.0 / 3.0, "{last}");
    }

    #[test]
    fn a_bright_spot_blurs_into_a_lobe_of_the_levels_width() {
        // One bright texel straight up: the filtered level at alpha peaks there and falls
        // off away from it, and falls off faster for a smaller alpha.
        let (w, h) = (128, 64);
        let mut texels = vec![[0.0f32; 3]; w * h];
        for x in 0..w {
            texels[x] = [1.0; 3];
        }
        let base = RgbImage {
            width: w as u32,
            height: h as u32,
            texels,
        };
        let p = Pyramid::build(&base, 1, |t, out| out[0] = Spectrum::rgb(t[0], t[1], t[2]));
        let off = Vec3::new(0.5f32.sin(), 0.5f32.cos(), 0.0);
        let ratio = |a: f32| p.lookup(0, off, a)[0] / p.lookup(0, Vec3::Y, a)[0];
        assert!(ratio(0.25) < ratio(0.69), "{} {}", ratio(0.25), ratio(0.69));
        assert!(ratio(0.69) < 1.0);
    }
}
