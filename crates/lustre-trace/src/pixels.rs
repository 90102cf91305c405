//! How camera samples become pixels, through the tent filter of radius 1 pixel (the
//! `pixel_filter` setting).
//!
//! - `importance` (filter importance sampling): a sample's film position is drawn from the
//!   tent around its own pixel's centre and the pixel is the plain mean of its samples; no
//!   sample reaches another pixel.
//! - `splat` (as Mitsuba 3's film does): a sample's film position is uniform in its own
//!   pixel, and its value goes to every pixel whose tent it falls in (its own and up to
//!   three neighbours), weighted by the tent there; a pixel is the weighted mean of what
//!   reached it, sum(w L) / sum(w). Neighbouring pixels then share samples, so their errors
//!   are correlated: compare the two by the error against a converged image, not by
//!   per-pixel noise.
//!
//! Splatting keeps the tracer's determinism with a gather: each *source* pixel sums, in
//! sample order, its samples' weighted values for each of its 3x3 neighbours (a pure
//! function of the pixel and the seed), and each target pixel adds its neighbours' partial
//! sums in a fixed order. A crop traces one pixel of margin around its window, so crops and
//! tiles give exactly the whole render's bytes.

use crate::integrator::{BatchState, CameraSample, Tracer};
use crate::sampler::{CameraDraws, PathSampler};
use crate::wavefront::Schedule;
use crate::Integrator;
use glam::{Vec2, Vec3, Vec4};
use lustre_core::film::Film;
use lustre_core::sampling::Rng;
use lustre_core::scene::SamplerKind;
use lustre_core::spectrum::{Spectrum, LANES};
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};

/// Rows of a splatted window gathered together: few enough that the source rows' partial
/// sums stay small (the band and its two margin rows), enough to keep every thread busy.
const SPLAT_BAND: u32 = 32;

/// One source pixel's partial sums for its 3x3 neighbours: `[(dy + 1) * 3 + (dx + 1)]` holds
/// (sum of w L over the three colours, sum of w) for the pixel at offset (dx, dy).
type Splats = [[f32; 4]; 9];

/// What every pixel of one render shares.
pub(crate) struct PixelSampling<'a> {
    pub tracer: &'a Tracer<'a>,
    pub camera: CameraRays,
    pub integrator: Integrator,
    pub max_depth: u32,
    pub seed: u64,
    /// Samples per pixel, at least 1.
    pub spp: u32,
    pub sampler: SamplerKind,
    pub spectral: bool,
    /// How the samples' paths are grouped (the same values either way).
    pub schedule: Schedule,
}

impl PixelSampling<'_> {
    /// Sample `s` of pixel (x, y) and the position in the pixel it was drawn at ([0, 1)^2,
    /// splatting), or None where the camera gives no finite ray. `ahead` is the sample's
    /// first draw and its index bit-reversed if they were computed ahead ([`CameraDraws`];
    /// Sobol' samplers only).
    #[inline(always)]
    fn camera_sample(
        &self,
        key: u64,
        (x, y): (u32, u32),
        s: u32,
        splat: bool,
        ahead: Option<(Vec2, u32)>,
    ) -> Option<(CameraSample, Vec2)> {
        let (mut rng, u) = match ahead {
            Some((u, index_reversed)) => {
                let mut rng = PathSampler::sobol_at_reversed(key, index_reversed);
                rng.skip_camera_draw();
                (rng, u)
            }
            None => {
                let mut rng = PathSampler::for_pixel_sample(self.sampler, key, s);
                let u = rng.uniform2();
                (rng, u)
            }
        };
        let film = if splat {
            Vec2::new(x as f32 + u.x, y as f32 + u.y)
        } else {
            Vec2::new(x as f32 + 0.5 + tent(u.x), y as f32 + 0.5 + tent(u.y))
        };
        let u_lambda = if !self.spectral {
            0.0
        } else if self.sampler == SamplerKind::Sobol {
            // One slot stratified over the pixel's samples: offsets in [0, 1/4).
            rng.uniform() / LANES as f32
        } else {
            // Sample s in the s-th of the pixel's strata of [0, 1/4).
            let strata = (LANES as u32 * self.spp) as f32;
            (s as f32 + rng.uniform()) / strata
        };
        let (origin, dir) = self.camera.ray_through(film);
        if !(origin.is_finite() && dir.is_finite()) {
            return None;
        }
        Some((
            CameraSample {
                origin,
                dir,
                rng,
                u_lambda,
            },
            u,
        ))
    }

    /// Trace every sample of the pixels `xs` of row `y`, as many at a time as the schedule
    /// takes ([`Schedule::samples_per_call`]), and hand each
    /// value to `add(column, position in its pixel, value)` in (pixel, sample) order.
    fn trace_row(
        &self,
        y: u32,
        xs: std::ops::Range<u32>,
        splat: bool,
        mut add: impl FnMut(usize, Vec2, &Spectrum),
    ) {
        let cap = self.schedule.samples_per_call();
        let mut batch: Vec<CameraSample> = Vec::with_capacity(cap);
        let mut owners: Vec<(usize, Vec2)> = Vec::with_capacity(cap);
        let mut out = vec![Spectrum::ZERO; cap];
        let mut state = BatchState::new();
        let mut flush = |batch: &mut Vec<CameraSample>, owners: &mut Vec<(usize, Vec2)>| {
            let n = batch.len();
            self.schedule.trace(
                self.tracer,
                &mut state,
                batch,
                self.integrator,
                self.max_depth,
                &mut out[..n],
            );
            for (l, &(col, u)) in out[..n].iter().zip(owners.iter()) {
                add(col, u, l);
            }
            batch.clear();
            owners.clear();
        };
        let x0 = xs.start;
        let sobol = self.sampler == SamplerKind::Sobol;
        let simd = self.tracer.accel().simd_level();
        let mut ahead = ([Vec2::ZERO; 8], [0u32; 8]);
        for x in xs {
            let key = Rng::pixel_key(x, y, self.seed);
            // The film positions of a Sobol' pixel's samples, eight at a time over lanes.
            let camera = sobol.then(|| CameraDraws::new(key));
            for s in 0..self.spp {
                let first = camera.as_ref().map(|c| {
                    if s % 8 == 0 {
                        ahead = c.draws8(simd, s);
                    }
                    let l = (s % 8) as usize;
                    (ahead.0[l], ahead.1[l])
                });
                let Some((cs, u)) = self.camera_sample(key, (x, y), s, splat, first) else {
                    continue;
                };
                batch.push(cs);
                owners.push(((x - x0) as usize, u));
                if batch.len() == cap {
                    flush(&mut batch, &mut owners);
                }
            }
        }
        flush(&mut batch, &mut owners);
    }

    /// Filter importance sampling: the pixels from `x0` on of row `y`, each the mean of its
    /// own samples.
    pub fn importance_row(&self, y: u32, x0: u32, pixels: &mut [[f32; 3]]) {
        let mut sums = vec![[0.0f32; 3]; pixels.len()];
        self.trace_row(y, x0..x0 + pixels.len() as u32, false, |col, _, l| {
            for (c, v) in sums[col].iter_mut().enumerate() {
                *v += l[c];
            }
        });
        let inv_spp = 1.0 / self.spp as f32;
        for (px, sum) in pixels.iter_mut().zip(&sums) {
            *px = sum.map(|v| {
                let v = v * inv_spp;
                if v.is_finite() && v > 0.0 {
                    v
                } else {
                    0.0
                }
            });
        }
    }

    /// The partial sums of the source pixels `xs` of row `y` (zeros once `cancel` is up).
    fn splat_row(
        &self,
        y: u32,
        xs: std::ops::Range<u32>,
        cancel: Option<&AtomicBool>,
    ) -> Vec<Splats> {
        let mut row = vec![[[0.0f32; 4]; 9]; xs.len()];
        if cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
            return row;
        }
        self.trace_row(y, xs, true, |col, u, l| {
            // The tent of the pixel at offset d, at the sample's offset from that centre.
            let wx = [-1.0, 0.0, 1.0].map(|d| (1.0 - (u.x - 0.5 - d).abs()).max(0.0));
            let wy = [-1.0, 0.0, 1.0].map(|d| (1.0 - (u.y - 0.5 - d).abs()).max(0.0));
            // A position in [0, 1) lies in at most two tents along each axis: its own pixel's
            // and the one on the side of the centre it lies (the other weight is exactly 0),
            // so the 2x2 block from column `i0`, row `j0` holds every positive weight.
            let (i0, j0) = ((wx[2] > 0.0) as usize, (wy[2] > 0.0) as usize);
            let (xa, xb) = (wx[i0], wx[i0 + 1]);
            let (ya, yb) = (wy[j0], wy[j0 + 1]);
            // The block's four weights, wx * wy as the full 3x3 loop multiplies them.
            let w = [xa * ya, xb * ya, xa * yb, xb * yb];
            let value = Vec4::new(l[0], l[1], l[2], 1.0);
            // Slots j0 * 3 + i0 + {0, 1, 3, 4} of the source pixel's nine.
            let block: &mut [[f32; 4]; 5] = (&mut row[col][j0 * 3 + i0..j0 * 3 + i0 + 5])
                .try_into()
                .expect("a 2x2 block inside the 3x3 slots");
            for (k, slot) in [0, 1, 3, 4].into_iter().enumerate() {
                // (w L, w) where the weight is positive, zero elsewhere (an infinite L times
                // a zero weight would be NaN). Adding that zero may turn a slot's -0 into
                // +0, which no pixel sees: the gather keeps only positive means.
                let add = if w[k] > 0.0 { value * w[k] } else { Vec4::ZERO };
                block[slot] = (Vec4::from_array(block[slot]) + add).to_array();
            }
        });
        row
    }

    /// Splatting: the window `rect` of a `size` image into `film` (the window's size),
    /// band by band; `progress` gets the finished fraction after each band.
    pub fn splat_window(
        &self,
        rect: [u32; 4],
        size: (u32, u32),
        film: &mut Film,
        cancel: Option<&AtomicBool>,
        progress: Option<&(dyn Fn(f32) + Sync)>,
    ) {
        let [x0, y0, x1, y1] = rect;
        let (ww, wh) = ((x1 - x0) as usize, y1 - y0);
        // The sources: the window and one pixel of margin, inside the image.
        let (sx0, sx1) = (x0.saturating_sub(1), (x1 + 1).min(size.0));
        let (sy0, sy1) = (y0.saturating_sub(1), (y1 + 1).min(size.1));
        // Source rows kept from one band to the next, contiguous from `rows[0].0`.
        let mut rows: Vec<(u32, Vec<Splats>)> = Vec::new();
        let mut band = y0;
        while band < y1 {
            if cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
                return;
            }
            let band_end = (band + SPLAT_BAND).min(y1);
            let (lo, hi) = (band.saturating_sub(1).max(sy0), (band_end + 1).min(sy1));
            rows.retain(|(y, _)| *y >= lo);
            let from = rows.last().map_or(lo, |(y, _)| y + 1).max(lo);
            let new: Vec<(u32, Vec<Splats>)> = (from..hi)
                .into_par_iter()
                .map(|y| (y, self.splat_row(y, sx0..sx1, cancel)))
                .collect();
            rows.extend(new);
            let first = rows[0].0;
            let rows = &rows;
            let start = (band - y0) as usize * ww;
            let end = (band_end - y0) as usize * ww;
            film.pixels[start..end]
                .par_chunks_mut(ww)
                .enumerate()
                .for_each(|(r, out)| {
                    let ty = band + r as u32;
                    for (c, px) in out.iter_mut().enumerate() {
                        let tx = x0 + c as u32;
                        let mut acc = [0.0f32; 4];
                        for dy in -1i64..=1 {
                            let sy = ty as i64 - dy;
                            if sy < sy0 as i64 || sy >= sy1 as i64 {
                                continue;
                            }
                            let src = &rows[(sy - first as i64) as usize].1;
                            for dx in -1i64..=1 {
                                let sx = tx as i64 - dx;
                                if sx < sx0 as i64 || sx >= sx1 as i64 {
                                    continue;
                                }
                                let slot = src[(sx - sx0 as i64) as usize]
                                    [((dy + 1) * 3 + dx + 1) as usize];
                                for (a, v) in acc.iter_mut().zip(slot) {
                                    *a += v;
                                }
                            }
                        }
                        *px = if acc[3] > 0.0 {
                            [0, 1, 2].map(|k| {
                                let v = acc[k] / acc[3];
                                if v.is_finite() && v > 0.0 {
                                    v
                                } else {
                                    0.0
                                }
                            })
                        } else {
                            [0.0; 3]
                        };
                    }
                });
            if let Some(p) = progress {
                p((band_end - y0) as f32 / wh as f32);
            }
            band = band_end;
        }
    }
}

/// `Camera::ray_through` with the inverse view matrix computed once per render instead of
/// once per ray: the same operations in the same order, so the same rays bit for bit (a
/// test checks), through the rasterizer's picture plane.
pub(crate) struct CameraRays {
    eye: Vec3,
    inv_view: lustre_core::math::Mat4,
    width: f32,
    height: f32,
    tan_half: f32,
    aspect: f32,
    /// An orthographic camera's half width and half height, world units.
    ortho_half: Option<(f32, f32)>,
}

impl CameraRays {
    pub fn new(c: &lustre_core::camera::Camera) -> CameraRays {
        CameraRays {
            eye: c.eye,
            inv_view: c.view_matrix().inverse(),
            width: c.width as f32,
            height: c.height as f32,
            tan_half: (0.5 * c.fov_y).tan(),
            aspect: c.aspect(),
            ortho_half: match c.projection {
                lustre_core::camera::Projection::Perspective => None,
                lustre_core::camera::Projection::Orthographic { height } => {
                    Some((0.5 * height * c.aspect(), 0.5 * height))
                }
            },
        }
    }

    #[inline]
    pub fn ray_through(&self, film: Vec2) -> (Vec3, Vec3) {
        let ndc_x = 2.0 * film.x / self.width - 1.0;
        let ndc_y = 1.0 - 2.0 * film.y / self.height;
        if let Some((hw, hh)) = self.ortho_half {
            let on_film = Vec3::new(hw * ndc_x, hh * ndc_y, 0.0);
            let dir = self.inv_view.transform_vector3(-Vec3::Z).normalize();
            return (self.inv_view.transform_point3(on_film), dir);
        }
        let dir_cam = Vec3::new(
            ndc_x * self.tan_half * self.aspect,
            ndc_y * self.tan_half,
            -1.0,
        );
        let dir = self.inv_view.transform_vector3(dir_cam).normalize();
        (self.eye, dir)
    }
}

/// Offset drawn from the tent filter of radius 1 pixel, by inverting its CDF.
#[inline]
fn tent(u: f32) -> f32 {
    let u = 2.0 * u;
    // Both halves through one square root and selects: u is random, so a branch here
    // would be mispredicted half the time (twice per camera sample).
    let lower = u < 1.0;
    let r = (if lower { u } else { (2.0 - u).max(0.0) }).sqrt();
    if lower {
        r - 1.0
    } else {
        1.0 - r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn precomputed_camera_rays_are_the_cameras_rays() {
        let cam = lustre_core::camera::Camera {
            eye: Vec3::new(1.0, 2.0, 3.0),
            look_at: Vec3::new(-0.5, 0.2, 0.1),
            up: Vec3::Y,
            fov_y: 0.9,
            width: 320,
            height: 200,
            near: 0.1,
            far: 100.0,
            projection: lustre_core::camera::Projection::Perspective,
        };
        let ortho = lustre_core::camera::Camera {
            projection: lustre_core::camera::Projection::Orthographic { height: 3.0 },
            ..cam
        };
        for cam in [cam, ortho] {
            let fast = CameraRays::new(&cam);
            for (x, y) in [(0.0, 0.0), (12.25, 199.9), (160.0, 100.0), (319.5, 0.5)] {
                let a = cam.ray_through(Vec2::new(x, y));
                let b = fast.ray_through(Vec2::new(x, y));
                assert_eq!(a.0, b.0);
                assert_eq!(a.1, b.1);
            }
        }
    }

    #[test]
    fn tent_samples_cover_minus_one_to_one() {
        assert_eq!(tent(0.0), -1.0);
        assert_eq!(tent(0.5), 0.0);
        assert!((tent(0.999_999) - 1.0).abs() < 1e-2);
        assert!((tent(0.125) + 0.5).abs() < 1e-6);
    }
}
