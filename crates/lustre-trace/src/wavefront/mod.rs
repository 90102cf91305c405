//! The wavefront integrator: the paths of a wave of camera samples (a run of one row's
//! pixel samples, [`WAVE`] by default) advance together, one stage at a time over the whole
//! wave, instead of [`crate::integrator::BATCH`] paths at a time.
//!
//! Each bounce is four stages over queues of path indices:
//!
//! 1. **Intersect**: the live paths' rays, as one stream in path order. Camera rays of a
//!    wave are those of neighbouring pixels' samples, so consecutive queries walk the same
//!    tree nodes and triangles while they are in cache.
//! 2. **Bin**: the live paths are sorted by what they hit (`bins::MaterialBins`: misses
//!    first, then by material, then emitters without one), a stable counting sort.
//! 3. **Shade**: first the Sobol' draws of the vertex's first slots for every live path, over
//!    lanes of eight paths in path order (`integrator::prefill_vertex_draws`); then each
//!    bin's paths in turn run the vertex kernel (`Tracer::shade`, the scalar integrator's
//!    own): emission, the lecture lights, one area-light or environment sample (its shadow
//!    ray queued), one BSDF sample and Russian roulette. One model's points are evaluated
//!    one after another, so its code and its tables stay hot. A path whose ray (not the
//!    camera's) found nothing in a scene without an environment ends without the call
//!    (`PathState::end_if_lost`).
//! 4. **Shadow**: the queued shadow rays as one stream of occlusion queries; each unblocked
//!    one adds its contribution. Then the finished paths leave the live queue
//!    (compaction, keeping path order).
//!
//! Every path draws the same numbers in the same order and performs the same arithmetic as
//! in the scalar integrator, so a pixel gets the same bits under either schedule (tested on
//! every example scene family) and for any wave size or thread count.

mod bins;
#[cfg(test)]
mod tests;

use crate::integrator::{prefill_vertex_draws, BatchState, CameraSample, PathState, Tracer, BATCH};
use crate::sampler::VertexDraws;
use crate::Integrator;
use bins::MaterialBins;
use lustre_core::scene::TraceSchedule;
use lustre_core::spectrum::Spectrum;

/// Camera samples in one wave by default: enough that a stage's queue amortises its setup
/// and one material's bin holds many points, few enough that the wave's path states (about
/// 200 bytes each) stay in the second-level cache.
pub const WAVE: usize = 1024;

/// Paths whose Sobol' draws are computed together: eight lanes' worth of runs, few enough
/// that their arrays stay in the first-level cache.
const DRAW_QUEUE: usize = 64;

/// How the renderer groups its camera samples' paths.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Schedule {
    /// [`Tracer::radiance_batch`]: [`BATCH`] paths at a time, in sample order.
    Batch,
    /// `radiance_wave`: waves of `wave` paths, stage by stage, shaded by material.
    Wavefront { wave: usize },
}

impl Schedule {
    /// The schedule a scene's `trace_schedule` setting asks for.
    pub fn from_setting(s: TraceSchedule) -> Schedule {
        match s {
            TraceSchedule::Batch => Schedule::Batch,
            TraceSchedule::Wavefront => Schedule::Wavefront { wave: WAVE },
        }
    }

    /// How many camera samples the renderer hands over at a time.
    pub fn samples_per_call(self) -> usize {
        match self {
            Schedule::Batch => BATCH,
            Schedule::Wavefront { wave } => wave.max(1),
        }
    }

    /// The values of `samples`' camera rays into `out`, under this schedule (the same bits
    /// under either).
    /// `batch` is the batch schedule's working state, kept by the caller from one call to
    /// the next (the wavefront keeps its own per wave).
    pub(crate) fn trace(
        self,
        tracer: &Tracer,
        batch: &mut BatchState,
        samples: &mut [CameraSample],
        integrator: Integrator,
        max_depth: u32,
        out: &mut [Spectrum],
    ) {
        match self {
            Schedule::Batch => tracer.radiance_batch_in(batch, samples, integrator, max_depth, out),
            Schedule::Wavefront { .. } => {
                radiance_wave(tracer, samples, integrator, max_depth, out)
            }
        }
    }
}

/// The values a wave of camera rays carry back (`out[i]` for `samples[i]`), each as
/// [`Tracer::radiance`] computes it alone, bit for bit. `out` must be as long as `samples`.
pub(crate) fn radiance_wave(
    tracer: &Tracer,
    samples: &mut [CameraSample],
    integrator: Integrator,
    max_depth: u32,
    out: &mut [Spectrum],
) {
    debug_assert_eq!(samples.len(), out.len());
    let n = samples.len();
    if n == 0 {
        return;
    }
    let accel = tracer.accel();
    let waves = tracer.sample_waves(samples);
    let rgb = tracer.rgb_wave();
    let path = integrator == Integrator::Path;
    let emitters_only_allowed = !tracer.has_environment();

    let mut paths: Vec<PathState> = (0..n).map(|_| PathState::UNSTARTED).collect();
    for (p, cs) in paths.iter_mut().zip(samples.iter()) {
        p.start(cs.origin, cs.dir);
    }
    let mut live: Vec<u32> = (0..n as u32).collect();
    let mut bins = MaterialBins::new(tracer.scene().materials.len());
    let mut shadows: Vec<u32> = Vec::with_capacity(n);
    let simd = accel.simd_level();
    let mut draws = VertexDraws::<DRAW_QUEUE>::new();
    while !live.is_empty() {
        // 1. Intersect the live rays, in path order.
        for &i in &live {
            paths[i as usize].find_hit(accel, max_depth, path, emitters_only_allowed);
        }
        // 2. Bin the hits by material.
        let order = bins.sort(&live, |i| {
            let p = &paths[i as usize];
            p.hit.as_ref().map(|h| {
                accel
                    .object_of(h)
                    .and_then(|o| tracer.scene().objects.get(o))
                    .map(|o| o.material)
            })
        });
        // 3. The Sobol' draws of this vertex's first slots for every path that may scatter
        // at its hit, over lanes of paths in path order (a pixel's samples are neighbours
        // and share their slots' hashes); then shade bin by bin, the light samples' shadow
        // rays queued.
        prefill_vertex_draws(
            &mut draws,
            live.iter().map(|&i| i as usize),
            &paths,
            samples,
            simd,
            max_depth,
            path,
        );
        shadows.clear();
        for &i in order {
            let i = i as usize;
            let wave = waves.get(i).map_or(rgb, |w| &w.1);
            let p = &mut paths[i];
            if p.end_if_lost(&mut samples[i].rng, !emitters_only_allowed) {
                continue;
            }
            tracer.shade(wave, p, &mut samples[i].rng, max_depth, path);
            if p.pending_shadow().is_some() {
                shadows.push(i as u32);
            }
        }
        // 4. The shadow rays as one stream; then compaction of the live queue.
        for &i in &shadows {
            let p = &mut paths[i as usize];
            let unblocked = p.pending_shadow().is_some_and(|ray| !accel.occluded(ray));
            p.settle_shadow(unblocked, tracer.split());
        }
        live.retain(|&i| !paths[i as usize].done);
    }
    for (i, (p, o)) in paths.iter().zip(out.iter_mut()).enumerate() {
        *o = tracer.finish(p, waves.get(i).map(|w| &w.0));
    }
}
