//! The state of one path in flight, shared by the batch and wavefront schedules: its ray,
//! throughput, sums and MIS state, and the shadow ray of its last light sample.

use crate::accel::{Accel, Hit, Ray, SimdLevel};
use crate::sampler::{PathSampler, VertexDraws};
use glam::Vec3;
use lustre_core::spectrum::Spectrum;

/// A camera ray and the generator its path draws from (after the film position and the
/// wavelength offset were drawn).
#[derive(Clone, Debug)]
pub struct CameraSample {
    pub origin: Vec3,
    pub dir: Vec3,
    pub rng: PathSampler,
    /// Spectral renders: the wavelength offset (see
    /// [`Tracer::radiance_batch`](super::Tracer::radiance_batch)).
    pub u_lambda: f32,
}

/// One path in flight: its ray, throughput, sums and MIS state, the hit of its ray, and
/// the shadow ray of its last light sample with the contribution that ray carries if it is
/// unblocked.
pub(crate) struct PathState {
    pub(super) ray: Ray,
    pub(crate) hit: Option<Hit>,
    /// Already in output units (lecture lights at the first vertex, the background).
    pub(super) fixed: Spectrum,
    /// Radiance, scaled by the convention at the end: all of it, or with a sample clamp
    /// only the direct light (see [`PathState::add_light`]).
    pub(super) phys: Spectrum,
    /// With a sample clamp: the indirect light, clamped on its own at the end.
    pub(super) indirect: Spectrum,
    pub(super) beta: Spectrum,
    /// The last bounce was a delta lobe (or there was none): emitters count fully.
    pub(super) specular: bool,
    /// Every bounce so far was a delta lobe: light found at this vertex is direct light.
    pub(super) only_delta: bool,
    /// The emission this vertex's ray finds is direct light: the ray left a vertex reached
    /// through delta lobes only (what the `direct` integrator also counts).
    pub(super) emission_direct: bool,
    pub(super) prev_pdf: f32,
    pub(super) prev_p: Vec3,
    pub(crate) bounce: u32,
    /// The camera ray left the scene.
    pub(super) escaped: bool,
    pub(crate) done: bool,
    /// The shadow ray of the last light sample, the contribution it carries if unblocked,
    /// and whether that is direct light.
    pub(super) pending: Option<(Ray, Spectrum, bool)>,
    /// The absorption coefficient of the interior the ray travels in (None: clear).
    pub(super) medium: Option<Spectrum>,
    /// Spectral paths past a dispersive interface: the one wavelength kept (its lane carries
    /// the path, the others are zero).
    pub(super) hero: Option<f32>,
}

impl PathState {
    /// A path before its camera ray is set ([`PathState::start`]).
    pub(crate) const UNSTARTED: PathState = PathState {
        ray: Ray {
            o: Vec3::ZERO,
            d: Vec3::Z,
            tmax: f32::INFINITY,
        },
        hit: None,
        fixed: Spectrum::ZERO,
        phys: Spectrum::ZERO,
        indirect: Spectrum::ZERO,
        beta: Spectrum::ONE,
        specular: true, // the camera ray sees emitters with full weight
        only_delta: true,
        emission_direct: true,
        prev_pdf: 0.0,
        prev_p: Vec3::ZERO,
        bounce: 0,
        escaped: false,
        done: false,
        pending: None,
        medium: None,
        hero: None,
    };

    /// Start the path of a camera ray. Field by field, in place: building a whole new state
    /// and moving it in went through stack temporaries whose pieces the processor could not
    /// forward to the wider loads that copied them (6 % of a Cornell box `direct` profile
    /// fell on those copies; frames were as much faster without them).
    #[inline]
    pub(crate) fn start(&mut self, origin: Vec3, dir: Vec3) {
        self.ray.o = origin;
        self.ray.d = dir;
        self.ray.tmax = f32::INFINITY;
        self.prev_p = origin;
        self.hit = None;
        self.fixed = Spectrum::ZERO;
        self.phys = Spectrum::ZERO;
        self.indirect = Spectrum::ZERO;
        self.beta = Spectrum::ONE;
        self.specular = true;
        self.only_delta = true;
        self.emission_direct = true;
        self.prev_pdf = 0.0;
        self.bounce = 0;
        self.escaped = false;
        self.done = false;
        self.pending = None;
        self.medium = None;
        self.hero = None;
    }

    /// Add light found by the path. Without a sample clamp (`split` false) every
    /// contribution goes to `phys`, in the order found; with one, the indirect light (what
    /// the `direct` integrator does not compute) goes to `indirect`, to be clamped apart.
    #[inline]
    pub(super) fn add_light(&mut self, contribution: Spectrum, direct: bool, split: bool) {
        if split && !direct {
            self.indirect += contribution;
        } else {
            self.phys += contribution;
        }
    }

    /// The pending light sample's shadow ray, traced: its contribution is added if the ray
    /// is unblocked (nothing in [`Tracer::shade`] reads the sums, so adding it after the
    /// vertex is the same sum in the same order).
    #[inline]
    pub(crate) fn resolve_shadow(&mut self, accel: &Accel, split: bool) {
        if let Some((ray, contribution, direct)) = self.pending.take() {
            if !accel.occluded(&ray) {
                self.add_light(contribution, direct, split);
            }
        }
    }

    /// The pending shadow ray, if the last vertex left one.
    pub(crate) fn pending_shadow(&self) -> Option<&Ray> {
        self.pending.as_ref().map(|(ray, _, _)| ray)
    }

    /// Add the pending light sample's contribution (its shadow ray was found unblocked) or
    /// drop it.
    #[inline]
    pub(crate) fn settle_shadow(&mut self, unblocked: bool, split: bool) {
        if let Some((_, contribution, direct)) = self.pending.take() {
            if unblocked {
                self.add_light(contribution, direct, split);
            }
        }
    }

    /// Whether the path may scatter at its next vertex (else only that vertex's emission
    /// counts): below `max_depth`, and for the `direct` integrator (`path` false) only after
    /// delta lobes.
    #[inline]
    pub(crate) fn may_scatter(&self, max_depth: u32, path: bool) -> bool {
        self.bounce < max_depth && (path || self.only_delta)
    }

    /// End the path if its ray, not the camera's, left a scene without an environment:
    /// that vertex adds nothing and draws nothing, so the path ends without the vertex
    /// kernel's call (what [`Tracer::shade`](super::Tracer::shade) does there, its sampler
    /// moved to the vertex as `shade` moves it). The usual end of a `direct` sample whose
    /// last ray misses the lights. Returns whether it ended.
    #[inline(always)]
    pub(crate) fn end_if_lost(&mut self, rng: &mut PathSampler, environment: bool) -> bool {
        if self.hit.is_some() || self.bounce == 0 || environment {
            return false;
        }
        rng.start_vertex(self.bounce);
        self.done = true;
        true
    }

    /// The hit of the path's ray: only what it sees of the emitters if the path ends at
    /// that vertex and every emitter can be tested alone (see [`Accel::visible_emitter`]).
    /// `emitters_only_allowed` is false when a miss means something (an environment): then
    /// every ray needs its true closest hit.
    pub(crate) fn find_hit(
        &mut self,
        accel: &Accel,
        max_depth: u32,
        path: bool,
        emitters_only_allowed: bool,
    ) {
        self.hit = if self.bounce > 0
            && !self.may_scatter(max_depth, path)
            && emitters_only_allowed
            && accel.emitters_testable_alone()
        {
            accel.visible_emitter(&self.ray)
        } else {
            accel.intersect(&self.ray)
        };
    }
}

/// Hand every path of `order` that may scatter at its hit the first Sobol' slots of that
/// vertex, computed ahead over lanes of paths ([`VertexDraws`]) in runs of `N`; the vertex
/// kernel's draws there then return them (the same bits as drawing them one at a time).
/// `order` should keep a pixel's samples together: they share their slots' hashes.
/// Independent samplers are left alone.
pub(crate) fn prefill_vertex_draws<const N: usize>(
    draws: &mut VertexDraws<N>,
    order: impl Iterator<Item = usize>,
    paths: &[PathState],
    samples: &mut [CameraSample],
    simd: SimdLevel,
    max_depth: u32,
    path: bool,
) {
    fn flush<const N: usize>(
        draws: &mut VertexDraws<N>,
        queued: &[u32; N],
        paths: &[PathState],
        samples: &mut [CameraSample],
        simd: SimdLevel,
    ) {
        draws.compute(simd);
        for (k, &i) in queued[..draws.len()].iter().enumerate() {
            let i = i as usize;
            samples[i]
                .rng
                .set_prefilled(paths[i].bounce, &draws.draws(k));
        }
        draws.clear();
    }
    let mut queued = [0u32; N];
    draws.clear();
    for i in order {
        let p = &paths[i];
        if p.hit.is_some()
            && p.may_scatter(max_depth, path)
            && draws.push(&samples[i].rng, p.bounce)
        {
            queued[draws.len() - 1] = i as u32;
            if draws.is_full() {
                flush(draws, &queued, paths, samples, simd);
            }
        }
    }
    if !draws.is_empty() {
        flush(draws, &queued, paths, samples, simd);
    }
}
