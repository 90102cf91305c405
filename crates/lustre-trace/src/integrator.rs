//! The two integrators, written as one path loop over a batch of paths.
//!
//! `direct` is the path loop stopped after the first diffuse or glossy bounce (it follows
//! mirror bounces, so a mirror shows the directly lit scene); `path` continues with Russian
//! roulette. At every vertex: emission found by the previous BRDF sample (MIS-weighted),
//! point/spot/directional lights through
//! [`direct_lighting`](lustre_core::shading::direct_lighting) with a shadow-ray closure,
//! one area-light sample (MIS-weighted), then one BRDF sample to continue.
//!
//! The renderer hands the loop a batch of camera samples ([`Tracer::radiance_batch`]), and
//! each bounce runs in three passes over the batch's live paths: the rays' hits, the shading
//! at the hits (ending with the next ray and the light sample's shadow ray), the shadow
//! rays. Each path's random numbers and sums are those of tracing it alone (tested), so the
//! batch changes no pixel; it lets independent paths overlap in the processor.
//!
//! Everything is computed in radiance (radiometric units) and multiplied by the convention's
//! scale at the end; only the first vertex's lecture lights go through `direct_lighting`
//! with the scene's own convention, which already includes that scale and the ambient term.
//! So the classic convention is exactly pi times the radiometric picture for every light
//! path (see docs/trace.md), plus the ambient term and the background colour.
//!
//! Colour: in RGB mode a path carries linear sRGB lanes. In spectral mode every camera
//! sample carries its own four wavelengths (hero-wavelength sampling, stratified over the
//! pixel's samples: see [`Tracer::radiance`]); models, lecture lights and area lights are
//! read at them, and the sample's spectral radiance is converted to XYZ and linear sRGB
//! before it reaches the film, so the image converges to the spectral integral as samples
//! are added.

mod diffuse;
mod path_state;
mod rare_vertices;
mod shading_frame;
mod vertex_lights;

pub use path_state::CameraSample;
pub(crate) use path_state::{prefill_vertex_draws, PathState};

use crate::accel::{Accel, Hit, Ray, Surface};
use crate::environment::EnvLight;
use crate::lights::Emitters;
use crate::sampler::{PathSampler, VertexDraws};
use crate::subsurface::SubsurfaceLight;
use crate::transmission::sides_agree;
use crate::Integrator;
use diffuse::DiffuseLobe;
use glam::Vec3;
use lustre_core::brdf::{Brdf, EvalContext};
use lustre_core::color::{sample_wavelengths, SpectralSum, UNIFORM_LAMBDA_PDF};
use lustre_core::material::Material;
use lustre_core::math::Frame;
use lustre_core::sampling::power_heuristic;
use lustre_core::scene::Scene;
use lustre_core::shading::{Convention, LightSet, LightSpectra};
use lustre_core::spectrum::{ColorMode, Spectrum, Wavelengths, LANES};
use vertex_lights::UsableSides;

/// Paths traced together ([`Tracer::radiance_batch`]): enough independent paths to keep
/// the processor's pipeline full, few enough that their state stays in L1.
pub const BATCH: usize = 16;
/// Russian roulette starts after this many bounces.
const RR_START: u32 = 3;
/// Shadow rays toward sampled light points stop this fraction short of the (offset) target.
const SHADOW_SHORTEN: f32 = 1e-4;

/// [`Spectrum::sanitized`] in four lanes at once: a lane is kept where it is above zero
/// and below infinity (false for NaN), which is exactly where it is finite and positive,
/// so the bits are `sanitized`'s (tested).
#[inline(always)]
pub(crate) fn sanitized_lanes(l: Spectrum) -> Spectrum {
    let v = glam::Vec4::from_array(l.0);
    let keep = v.cmpgt(glam::Vec4::ZERO) & v.cmplt(glam::Vec4::splat(f32::INFINITY));
    Spectrum(glam::Vec4::select(keep, v, glam::Vec4::ZERO).to_array())
}

/// A sample's linear sRGB (lanes 0..3) scaled so that its largest component is at most
/// `limit`: the colour's hue and saturation are kept and only its brightness is cut, so a
/// clamped firefly stays the colour of the caustic it belongs to.
pub(crate) fn clamp_sample(rgb: Spectrum, limit: f32) -> Spectrum {
    let peak = rgb[0].max(rgb[1]).max(rgb[2]);
    if peak > limit {
        // The product may round one ulp past the limit; the limit is a promise.
        let scale = limit / peak;
        Spectrum(rgb.0.map(|v| (v * scale).min(limit)))
    } else {
        rgb
    }
}

pub struct Tracer<'a> {
    scene: &'a Scene,
    accel: &'a Accel,
    emitters: Emitters,
    /// RGB renders: the one colour context of the render and its lights.
    rgb: Wave<'a>,
    /// Spectral renders: the lecture lights' spectra, read at each sample's wavelengths.
    spectra: Option<LightSpectra>,
    scale: f32,
    /// Spectral renders: the background colour, linear sRGB, added where a camera ray
    /// leaves the scene (a display colour, not a spectrum to sample).
    background_rgb: [f32; 3],
    /// Pass 1 of the subsurface materials (empty when the scene has none).
    subsurface: SubsurfaceLight,
    /// The scene's environment with its sampling tables.
    env: Option<EnvLight<'a>>,
    /// Probability that a light sample goes to the environment rather than to the area
    /// lights (1 with only an environment, 0 without one or with a constant one, which
    /// BRDF sampling alone handles: see [`EnvLight::is_sampled`]).
    p_env: f32,
    /// The camera's pixel footprint, for texture lookups (`lustre_core::texture::footprint`).
    footprint: lustre_core::texture::footprint::PixelFootprint,
    /// The largest RGB component a finished sample may carry (the scene's `sample_clamp`).
    sample_clamp: Option<f32>,
    /// Per scene material: whether it transmits and whether it is purely specular, asked
    /// once here instead of through its lobes' models at every vertex (a textured material
    /// is built anew at each hit and asked there).
    material_kinds: Vec<MaterialKind>,
}

/// The batch schedule's working state: the paths' states (each started in place from its
/// camera ray, [`PathState::start`]) and the queue of their Sobol' draws. A caller that
/// traces many batches (a row's samples) keeps one, so that it is set up once instead of
/// for every batch (its draws' queue then also keeps the last pixel's slot seeds from one
/// batch to the next).
pub(crate) struct BatchState {
    paths: [PathState; BATCH],
    draws: VertexDraws<BATCH>,
}

impl BatchState {
    pub(crate) fn new() -> BatchState {
        BatchState {
            paths: [PathState::UNSTARTED; BATCH],
            draws: VertexDraws::new(),
        }
    }
}

/// What the path loop asks of a material at every vertex.
#[derive(Clone, Copy)]
struct MaterialKind {
    transmits: bool,
    purely_specular: bool,
    /// RGB renders: the material as one Lambertian lobe, evaluated and sampled without
    /// calling its model (the same bits).
    diffuse: Option<DiffuseLobe>,
}

impl MaterialKind {
    fn of(m: &lustre_core::material::Material, mode: ColorMode) -> MaterialKind {
        MaterialKind {
            transmits: m.transmits(),
            purely_specular: m.is_purely_specular(),
            diffuse: match mode {
                ColorMode::Rgb => DiffuseLobe::of(m, &EvalContext::RGB),
                ColorMode::Spectral => None,
            },
        }
    }
}

/// A scattering vertex's hit, surface and material, handed from the hit's shading to
/// its scattering.
#[derive(Clone, Copy)]
struct Vertex<'v> {
    material: &'v Material,
    kind: MaterialKind,
    hit: &'v Hit,
    s: &'v Surface,
    wo: Vec3,
}

/// What one camera sample is evaluated in: its colour context (the render's RGB one, or the
/// sample's four wavelengths) and the lecture lights read in it.
pub struct Wave<'a> {
    pub ctx: EvalContext,
    /// Lights of the first vertex, in the scene's convention with the ambient term.
    first: LightSet<'a>,
    /// Lights of later vertices: radiometric, no ambient term.
    deep: LightSet<'a>,
    /// What a camera ray that leaves the scene sees, in the context's lanes (RGB renders;
    /// zero in spectral ones, which add the background in RGB).
    background: Spectrum,
}

impl<'a> Tracer<'a> {
    pub fn new(scene: &'a Scene, accel: &'a Accel) -> Tracer<'a> {
        let ctx = EvalContext::RGB;
        let first = LightSet::new(&scene.lights, scene.ambient, scene.convention, ctx);
        let mut deep = LightSet::new(&scene.lights, scene.ambient, Convention::Radiometric, ctx);
        deep.ambient = Spectrum::ZERO;
        let spectral = scene.settings.color_mode == ColorMode::Spectral;
        let emitter_ctx = if spectral {
            EvalContext::spectral(Wavelengths::RGB_REPRESENTATIVE)
        } else {
            ctx
        };
        let emitters = Emitters::new(scene, accel, &emitter_ctx);
        let env = scene.environment.as_ref().map(|e| {
            // The texels' spectra are made here, once, never per evaluation.
            e.prepare(scene.settings.color_mode);
            EnvLight::new(e)
        });
        let p_env = match (&env, emitters.is_empty()) {
            (Some(e), _) if !e.is_sampled() => 0.0,
            (None, _) => 0.0,
            (Some(_), true) => 1.0,
            (Some(_), false) => 0.5,
        };
        Tracer {
            scene,
            accel,
            emitters,
            env,
            p_env,
            rgb: Wave {
                ctx,
                first,
                deep,
                // `ctx` is RGB: the background triple itself.
                background: scene.background.to_spectrum().sanitized(),
            },
            spectra: spectral.then(|| LightSpectra::new(&scene.lights, scene.ambient)),
            scale: scene.convention.scale(),
            background_rgb: scene
                .background
                .0
                .map(|v| if v.is_finite() { v.max(0.0) } else { 0.0 }),
            subsurface: SubsurfaceLight::build(scene, accel),
            footprint: lustre_core::texture::footprint::PixelFootprint::new(&scene.camera),
            sample_clamp: scene.settings.sample_clamp,
            material_kinds: scene
                .materials
                .iter()
                .map(|m| MaterialKind::of(m, scene.settings.color_mode))
                .collect(),
        }
    }

    /// The value one camera ray carries back, in the scene's convention, as linear sRGB in
    /// lanes 0..3: [`Tracer::radiance_batch`] for one sample.
    pub fn radiance(
        &self,
        origin: Vec3,
        dir: Vec3,
        rng: &mut PathSampler,
        integrator: Integrator,
        max_depth: u32,
        u_lambda: f32,
    ) -> Spectrum {
        let mut batch = [CameraSample {
            origin,
            dir,
            rng: rng.clone(),
            u_lambda,
        }];
        let mut out = [Spectrum::ZERO];
        self.radiance_batch(&mut batch, integrator, max_depth, &mut out);
        *rng = batch[0].rng.clone();
        out[0]
    }

    /// The values a batch of camera rays carry back (`out[i]` for `samples[i]`), each as
    /// [`Tracer::radiance`] would compute it alone, bit for bit: every sample draws from its
    /// own generator in the same order and performs the same arithmetic; only the order in
    /// which the samples' steps are interleaved differs.
    ///
    /// In RGB mode that is the traced RGB. In spectral mode a sample carries the four
    /// wavelengths [`sample_wavelengths`]`(u_lambda)` (stratified with offset u_lambda, each
    /// of density 1/470 nm^-1), and its spectral radiance is integrated against the CIE
    /// observer into XYZ, then linear sRGB: an unbiased estimate of the pixel's colour, whose
    /// average over samples converges to the spectral integral. Only `u_lambda mod 1/4`
    /// matters. `u_lambda` is unused in RGB mode.
    ///
    /// Why batches: one path is a long chain of dependent steps (hit, surface, frame, light
    /// sample, shadow ray, BRDF sample, next ray), so a processor working on one path at a
    /// time mostly waits on latencies. The samples are traced [`BATCH`] at a time, and each
    /// step runs for all of a group's live paths in turn (`PathState`), so independent
    /// paths overlap in the processor's pipeline. `out` must be as long as `samples`.
    pub fn radiance_batch(
        &self,
        samples: &mut [CameraSample],
        integrator: Integrator,
        max_depth: u32,
        out: &mut [Spectrum],
    ) {
        let mut state = BatchState::new();
        self.radiance_batch_in(&mut state, samples, integrator, max_depth, out);
    }

    /// [`Tracer::radiance_batch`] in a caller's working state (see [`BatchState`]).
    pub(crate) fn radiance_batch_in(
        &self,
        state: &mut BatchState,
        samples: &mut [CameraSample],
        integrator: Integrator,
        max_depth: u32,
        out: &mut [Spectrum],
    ) {
        let waves = self.sample_waves(samples);
        debug_assert_eq!(samples.len(), out.len());
        let wave_of = |i: usize| waves.get(i).map_or(&self.rgb, |w| &w.1);
        let path = integrator == Integrator::Path;
        let BatchState { paths, draws } = state;
        for (c, (chunk, out)) in samples
            .chunks_mut(BATCH)
            .zip(out.chunks_mut(BATCH))
            .enumerate()
        {
            let first = c * BATCH;
            let paths = &mut paths[..chunk.len()];
            for (p, cs) in paths.iter_mut().zip(chunk.iter()) {
                p.start(cs.origin, cs.dir);
            }
            self.advance(paths, draws, chunk, |i| wave_of(first + i), path, max_depth);
            for (i, (p, o)) in paths.iter().zip(out.iter_mut()).enumerate() {
                *o = self.finish(p, waves.get(first + i).map(|w| &w.0));
            }
        }
    }

    /// Trace started paths (`paths[i]` drawing from `chunk[i]`'s generator, evaluated in
    /// `wave_of(i)`) until every one is done.
    fn advance<'w>(
        &'w self,
        paths: &mut [PathState],
        draws: &mut VertexDraws<BATCH>,
        chunk: &mut [CameraSample],
        wave_of: impl Fn(usize) -> &'w Wave<'w>,
        path: bool,
        max_depth: u32,
    ) {
        let mut live = paths.len();
        while live > 0 {
            // Hits of every live path's ray.
            for p in paths.iter_mut().filter(|p| !p.done) {
                p.find_hit(self.accel, max_depth, path, self.env.is_none());
            }
            // The Sobol' draws of the vertex for every live path at once, over lanes; then
            // the shading at the hits: emission, lecture lights, the light sample (its
            // shadow ray left pending) and the next ray.
            prefill_vertex_draws(
                draws,
                (0..paths.len()).filter(|&i| !paths[i].done),
                paths,
                chunk,
                self.accel.simd_level(),
                max_depth,
                path,
            );
            let environment = self.env.is_some();
            for (i, p) in paths.iter_mut().enumerate() {
                if !p.done && !p.end_if_lost(&mut chunk[i].rng, environment) {
                    self.shade(wave_of(i), p, &mut chunk[i].rng, max_depth, path);
                }
            }
            // The light samples' shadow rays.
            live = 0;
            for p in paths.iter_mut() {
                p.resolve_shadow(self.accel, self.split());
                live += !p.done as usize;
            }
        }
    }

    /// Spectral renders: each sample's four wavelengths and the lecture lights read at them
    /// (`[i]` for `samples[i]`); RGB renders: empty (every sample is evaluated in
    /// [`Tracer::rgb_wave`]).
    pub(crate) fn sample_waves(&self, samples: &[CameraSample]) -> Vec<(Wavelengths, Wave<'_>)> {
        match self.spectra.as_ref() {
            None => Vec::new(),
            Some(spectra) => samples
                .iter()
                .map(|cs| {
                    let lambdas = sample_wavelengths(cs.u_lambda);
                    let ctx = EvalContext::spectral(lambdas);
                    let mut deep =
                        spectra.light_set(&self.scene.lights, Convention::Radiometric, ctx);
                    deep.ambient = Spectrum::ZERO;
                    let wave = Wave {
                        ctx,
                        first: spectra.light_set(&self.scene.lights, self.scene.convention, ctx),
                        deep,
                        background: Spectrum::ZERO,
                    };
                    (lambdas, wave)
                })
                .collect(),
        }
    }

    /// The colour context and lights of an RGB render's every sample.
    pub(crate) fn rgb_wave(&self) -> &Wave<'_> {
        &self.rgb
    }

    /// Whether the scene has an environment (then every ray needs its true closest hit:
    /// see [`PathState::find_hit`]).
    pub(crate) fn has_environment(&self) -> bool {
        self.env.is_some()
    }

    /// The scene's acceleration structure.
    pub(crate) fn accel(&self) -> &Accel {
        self.accel
    }

    /// The scene traced.
    pub(crate) fn scene(&self) -> &Scene {
        self.scene
    }

    /// What a finished path carries back: its sums in the scene's convention, sanitized;
    /// in spectral mode (`lambdas`) converted to linear sRGB, with the background added in
    /// RGB where the camera ray left the scene; then scaled down to the sample clamp.
    pub(crate) fn finish(&self, p: &PathState, lambdas: Option<&Wavelengths>) -> Spectrum {
        let direct = self.sample_rgb(p.fixed + p.phys * self.scale, p.escaped, lambdas);
        match self.sample_clamp {
            Some(limit) => {
                let indirect = self.sample_rgb(p.indirect * self.scale, false, lambdas);
                direct + clamp_sample(indirect, limit)
            }
            None => direct,
        }
    }

    /// Whether the paths keep their indirect light apart, for the sample clamp.
    #[inline]
    pub(crate) fn split(&self) -> bool {
        self.sample_clamp.is_some()
    }

    /// Light in the lanes as a sample's linear sRGB: sanitized; in spectral mode
    /// (`lambdas`) integrated against the observer, with the background added in RGB where
    /// the camera ray left the scene.
    #[inline(always)]
    fn sample_rgb(&self, l: Spectrum, escaped: bool, lambdas: Option<&Wavelengths>) -> Spectrum {
        let l = sanitized_lanes(l);
        match lambdas {
            None => l,
            Some(lambdas) => self.spectral_rgb(l, escaped, lambdas),
        }
    }

    /// A spectral sample's sanitized light `l` as linear sRGB, with the background where
    /// the camera ray left the scene.
    #[inline(never)]
    fn spectral_rgb(&self, l: Spectrum, escaped: bool, lambdas: &Wavelengths) -> Spectrum {
        let mut sum = SpectralSum::default();
        sum.add(l, lambdas, UNIFORM_LAMBDA_PDF);
        let mut rgb = sum.to_rgb(LANES);
        if escaped {
            for (c, b) in rgb.iter_mut().zip(self.background_rgb) {
                *c += b;
            }
        }
        Spectrum::rgb(rgb[0], rgb[1], rgb[2])
    }

    /// One path vertex at `p.hit`: what it emits toward the previous vertex, then, if the
    /// path may scatter here, the lecture lights, subsurface light, one area-light sample
    /// (left in `p.pending` with its shadow ray) and one BRDF sample for the next ray.
    ///
    /// The common vertex (an RGB path at an untextured material) runs in this one
    /// function; the rarer cases (a kept wavelength, an escaped ray, a textured material,
    /// a dispersive interface) are calls, so that their locals (a wavelength's light sets,
    /// a material built at the hit) take no room in it and its values stay in registers.
    pub(crate) fn shade(
        &self,
        wave: &Wave,
        p: &mut PathState,
        rng: &mut PathSampler,
        max_depth: u32,
        path: bool,
    ) {
        rng.start_vertex(p.bounce);
        match p.hero {
            // A path past a dispersive interface is evaluated at its one kept wavelength.
            Some(l) => self.shade_at_wavelength(l, p, rng, max_depth, path),
            None => self.shade_in(wave, p, rng, max_depth, path),
        }
    }

    #[inline(never)]
    fn shade_at_wavelength(
        &self,
        lambda: f32,
        p: &mut PathState,
        rng: &mut PathSampler,
        max_depth: u32,
        path: bool,
    ) {
        let wave = self.single_wavelength(lambda);
        self.shade_in(&wave, p, rng, max_depth, path);
    }

    #[inline(always)]
    fn shade_in(
        &self,
        wave: &Wave,
        p: &mut PathState,
        rng: &mut PathSampler,
        max_depth: u32,
        path: bool,
    ) {
        let ctx = &wave.ctx;
        let accel = self.accel;
        let may_scatter = p.bounce < max_depth && (path || p.only_delta);
        let Some(hit) = p.hit.take() else {
            self.shade_escaped(wave, p);
            return;
        };
        if let Some(sigma) = p.medium {
            // The segment ran inside an absorbing interior (Beer-Lambert).
            p.beta *= lustre_core::bsdf::beer_lambert(sigma, hit.t * p.ray.d.length());
        }
        if !may_scatter && accel.hit_light(&hit).is_none() {
            // The path ends here and the surface emits nothing: skip rebuilding its
            // geometry (the usual end of a `direct` sample's BRDF ray).
            p.done = true;
            return;
        }
        let s = accel.surface(&p.ray, &hit);
        let wo = (-p.ray.d).normalize_or_zero();

        if let Some(li) = s.light {
            let le = self.emitters.le_at(li, s.ng, wo, ctx);
            if !le.is_black() {
                let w = if p.specular {
                    1.0
                } else {
                    let pl = (1.0 - self.p_env) * self.emitters.pdf(li, p.prev_p, s.p, s.ng);
                    power_heuristic(1.0, p.prev_pdf, 1.0, pl)
                };
                p.add_light(p.beta * le * w, p.emission_direct, self.split());
            }
        }

        if !may_scatter {
            p.done = true;
            return;
        }
        let Some((material, kind)) =
            s.object
                .and_then(|o| self.scene.objects.get(o))
                .and_then(|o| {
                    let m = self.scene.materials.get(o.material)?;
                    Some((m, self.material_kinds[o.material]))
                })
        else {
            p.done = true; // a pure emitter (Accel leaves out objects without a material)
            return;
        };
        let at = Vertex {
            material,
            kind,
            hit: &hit,
            s: &s,
            wo,
        };
        match &material.textures {
            None => self.scatter(wave, &at, p, rng, path),
            Some(_) => self.scatter_textured(wave, &at, p, rng, path),
        }
    }

    /// The scattering vertex from its shading frames on: at a dispersive interface (of
    /// a path not yet at one wavelength) through a call that keeps one wavelength.
    #[inline(always)]
    fn scatter(
        &self,
        wave: &Wave,
        at: &Vertex,
        p: &mut PathState,
        rng: &mut PathSampler,
        path: bool,
    ) {
        let transmissive = at.kind.transmits;
        let frames = self.shading_frames(at.material, at.hit, at.s, at.wo, transmissive);
        if transmissive && p.hero.is_none() && at.material.dispersive(&wave.ctx) {
            self.scatter_dispersive(wave, at, frames, p, rng, path);
        } else {
            self.scatter_at(wave, at, frames, p, rng, path);
        }
    }

    /// The lecture lights, subsurface light, area-light sample and BRDF sample of a
    /// scattering vertex, in `frames` (`(base, frame)` of [`Tracer::shading_frames`]).
    #[inline(always)]
    fn scatter_at(
        &self,
        wave: &Wave,
        at: &Vertex,
        frames: (Frame, Frame),
        p: &mut PathState,
        rng: &mut PathSampler,
        path: bool,
    ) {
        let ctx = &wave.ctx;
        let accel = self.accel;
        let (material, kind, s, wo) = (at.material, at.kind, at.s, at.wo);
        let (base, frame) = frames;
        let transmissive = kind.transmits;
        let ng = s.ng;
        let side = if transmissive || wo.dot(ng) >= 0.0 {
            1.0
        } else {
            -1.0
        };
        let usable = UsableSides {
            transmissive,
            ng,
            side,
        };
        let wo_l = frame.to_local(wo);
        let beta = p.beta;
        // The offset of the rays this vertex spawns (the light sample's shadow ray, the
        // next ray): one scale for both.
        let offset_e = accel.offset_scale(s.p);

        // Lecture lights: the one lighting function, with a shadow ray as visibility.
        let set = if p.bounce == 0 {
            &wave.first
        } else {
            &wave.deep
        };
        // Seen from inside a transmitting object, the lecture lights are outside: none.
        let lecture = !(transmissive && wo.dot(ng) < 0.0);
        // (`direct_lighting` answers zero at once for a set without lights or ambient
        // term, the usual case in a scene lit by area lights: no call then.)
        let dl = if !lecture || (set.lights.is_empty() && set.ambient.is_black()) {
            Spectrum::ZERO
        } else {
            let lit = if transmissive { &base } else { &frame };
            self.lecture_lights(set, material, s.p, lit, wo, ng, side)
        };
        if p.bounce == 0 {
            p.fixed += beta * dl;
        } else {
            p.add_light(beta * dl, p.only_delta, self.split());
        }
        // Light diffused beneath the surface (pass 2 of subsurface.rs), radiometric.
        if material.subsurface.is_some() {
            let sss = self.subsurface.radiance(s.object, s.p, s.ng, s.ns, wo, ctx);
            p.add_light(beta * sss, p.only_delta, self.split());
        }

        // One area-light sample, MIS-weighted against BRDF sampling; its shadow ray is
        // traced with the batch's others (nothing below reads `phys`, so adding the
        // contribution then is the same sum in the same order).
        let u_sel = rng.uniform();
        let u_light = rng.uniform2();
        let to_env = u_sel < self.p_env;
        if let (true, Some(env)) = (to_env, &self.env) {
            if !kind.purely_specular {
                self.sample_environment(
                    env,
                    p,
                    material,
                    &frame,
                    wo_l,
                    ng,
                    usable,
                    s.p,
                    u_sel / self.p_env,
                    u_light,
                    kind.diffuse,
                    ctx,
                );
            }
        } else if !self.emitters.is_empty() && !kind.purely_specular {
            // The selection number rescaled to [0, 1) for the area lights' own choice (the
            // same number as before when there is no environment: p_env = 0).
            let u_sel = if self.p_env > 0.0 {
                ((u_sel - self.p_env) / (1.0 - self.p_env)).clamp(0.0, 0.999_999_94)
            } else {
                u_sel
            };
            if let Some(mut ls) = self.emitters.sample_at(accel, s.p, u_sel, u_light, ctx) {
                ls.pdf *= 1.0 - self.p_env;
                let wi_l = frame.to_local(ls.wi);
                if usable.accepts(wi_l, ls.wi) && !ls.le.is_black() {
                    let f = match kind.diffuse {
                        Some(d) => d.eval(wo_l, wi_l),
                        None => material.eval(wo_l, wi_l, ctx),
                    };
                    if !f.is_black() {
                        let o = Accel::offset_by(s.p, ng, ls.wi, offset_e);
                        let target = accel.offset(ls.p, ls.n, o - ls.p);
                        let shadow = Ray::new(o, target - o, 1.0 - SHADOW_SHORTEN);
                        let pb = match kind.diffuse {
                            Some(d) => d.pdf(wo_l, wi_l),
                            None => material.pdf(wo_l, wi_l, ctx),
                        };
                        let w = power_heuristic(1.0, ls.pdf, 1.0, pb);
                        let c = beta * f * ls.le * (wi_l.z.abs() * w / ls.pdf);
                        p.pending = Some((shadow, c, p.only_delta));
                    }
                }
            }
        }

        // Continue by sampling the BRDF.
        p.done = true; // until the sample below gives a next ray
        let sampled = if transmissive {
            let uc = rng.uniform();
            material.sample_bsdf(wo_l, uc, rng.uniform2(), ctx)
        } else {
            let u = rng.uniform2();
            match kind.diffuse {
                Some(d) => d.sample(wo_l, u),
                None => material.sample(wo_l, u, ctx),
            }
            .map(Into::into)
        };
        let Some(bs) = sampled else {
            return;
        };
        if !(bs.pdf > 0.0) || bs.f.is_black() {
            return;
        }
        let wi = frame.to_world(bs.wi).normalize_or_zero();
        if transmissive {
            if !sides_agree(bs.wi.z, wi, ng) {
                return;
            }
            if bs.is_transmission(wo_l) {
                // Into the inside (against the normal) enters the interior; out leaves it.
                p.medium = if wi.dot(ng) < 0.0 {
                    material.interior(ctx)
                } else {
                    None
                };
            }
        } else if wi.dot(ng) * side <= 0.0 {
            return; // would pass through the surface: no transmission in a BRDF
        }
        p.beta *= bs.f * (bs.wi.z.abs() / bs.pdf);
        if !p.beta.is_finite() || p.beta.is_black() {
            return;
        }
        p.specular = bs.is_delta;
        p.emission_direct = p.only_delta;
        p.only_delta &= bs.is_delta;
        p.prev_pdf = bs.pdf;
        p.prev_p = s.p;
        p.bounce += 1;
        if path && p.bounce > RR_START {
            let m = p.beta.max_value();
            if m < 1.0 {
                let q = (1.0 - m).max(0.05);
                if rng.uniform() < q {
                    return;
                }
                p.beta *= 1.0 / (1.0 - q);
            }
        }
        p.ray = Ray::new(Accel::offset_by(s.p, ng, wi, offset_e), wi, f32::INFINITY);
        p.done = false;
    }
}

#[cfg(test)]
mod tests;
