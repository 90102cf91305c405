//! Motion blur: the image averaged over the shutter interval.
//!
//! The design is the accumulation buffer's [Haeberli & Akeley, "The accumulation buffer",
//! SIGGRAPH 1990] carried to the ray tracer, in the way Cook, Porter and Carpenter's
//! distributed ray tracing stratifies time [Cook et al., SIGGRAPH 1984]: the shutter interval
//! is cut into K equal slices and the caller hands one scene per slice, at the slice's
//! midpoint instant. Each slice is an ordinary frame — its own BVH built from the scene at
//! that instant — rendered with its share of the pixel's samples; the films are averaged
//! with weights equal to those shares. The estimate is the midpoint rule in time over K
//! instants, so moving edges show as K faint copies when K is small and blur smoothly as K
//! grows (the error of the time integral falls as 1/K^2 for steady motion).
//!
//! Deterministic: slice k always gets samples `spp / K` (one more for the first `spp % K`
//! slices) and the seed `mix64(seed ^ k)`, whatever the thread count. Cost: K BVH builds
//! and the same number of camera samples as a still frame of `spp`.

use crate::{render_window, TraceOptions};
use lustre_core::film::Film;
use lustre_core::sampling::mix64;
use lustre_core::scene::Scene;

/// How many of `spp` samples slice `k` of `slices` takes.
pub fn slice_samples(spp: u32, slices: usize, k: usize) -> u32 {
    let spp = spp.max(1) as usize;
    let slices = slices.max(1);
    (spp / slices + usize::from(k < spp % slices)) as u32
}

/// Render the time average over `slices` (the scene at each slice's midpoint, in shutter
/// order). The camera size and settings come from the first slice. Slices that would get no
/// sample (more slices than samples per pixel) are skipped. Returns the crop window's film
/// and the window, as [`crate::render_window`] does.
pub fn render_motion_window(slices: &[Scene], opts: &TraceOptions) -> (Film, [u32; 4]) {
    assert!(!slices.is_empty(), "motion blur needs at least one instant");
    let spp = opts.spp.max(1);
    let used: Vec<(usize, u32)> = (0..slices.len())
        .map(|k| (k, slice_samples(spp, slices.len(), k)))
        .filter(|&(_, n)| n > 0)
        .collect();
    let mut sum: Option<(Film, [u32; 4])> = None;
    let parts = used.len() as f32;
    for (done, &(k, n)) in used.iter().enumerate() {
        let report = |f: f32| {
            if let Some(p) = opts.progress {
                p((done as f32 + f) / parts);
            }
        };
        let slice_opts = TraceOptions {
            spp: n,
            seed: mix64(opts.seed ^ k as u64),
            progress: Some(&report),
            ..*opts
        };
        let (film, rect) = render_window(&slices[k], &slice_opts);
        let w = n as f32 / spp as f32;
        match &mut sum {
            None => {
                let mut f = film;
                f.pixels
                    .iter_mut()
                    .for_each(|p| p.iter_mut().for_each(|c| *c *= w));
                sum = Some((f, rect));
            }
            Some((acc, _)) => {
                for (a, p) in acc.pixels.iter_mut().zip(&film.pixels) {
                    for c in 0..3 {
                        a[c] += w * p[c];
                    }
                }
            }
        }
    }
    sum.expect("at least one slice has a sample")
}

/// [`render_motion_window`] for the whole image (or the crop pasted into a black frame).
pub fn render_motion(slices: &[Scene], opts: &TraceOptions) -> Film {
    let (win, rect) = render_motion_window(slices, opts);
    let cam = &slices[0].camera;
    crate::full_frame(win, rect, (cam.width, cam.height))
}

#[cfg(test)]
mod tests {
    use super::slice_samples;

    #[test]
    fn samples_are_shared_out_exactly() {
        for spp in [1u32, 7, 16, 100] {
            for k in [1usize, 3, 8, 16, 200] {
                let total: u32 = (0..k).map(|i| slice_samples(spp, k, i)).sum();
                assert_eq!(total, spp, "spp {spp}, {k} slices");
            }
        }
        assert_eq!(slice_samples(10, 4, 0), 3);
        assert_eq!(slice_samples(10, 4, 3), 2);
    }
}
