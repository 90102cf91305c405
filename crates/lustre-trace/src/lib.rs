//! # lustre-trace
//!
//! Ray-traced direct illumination with shadows and area lights, and a unidirectional path
//! tracer as the reference for indirect light, over a two-level BVH.
//!
//! Key design decision: *a pixel is a pure function of (scene, pixel, seed)*. Every camera
//! sample draws its numbers from a [`sampler::PathSampler`] made from (pixel, sample, seed)
//! alone (Owen-scrambled Sobol' points by default, or independent PCG streams), and a
//! pixel's samples are summed in a fixed order. The tent filter is either importance-sampled
//! (each sample's film position drawn from the tent around its own pixel, so no sample is
//! shared between pixels) or splatted, gathered in a fixed order (see `pixels.rs`). Hence the
//! same bytes for any thread count, and crops that [`merge`] into exactly the whole render,
//! with no overlap borders.
//!
//! Spectral mode (`color_mode = "spectral"`): each camera sample also draws its four
//! wavelengths from the same stream, stratified over the pixel's samples (sample s of N takes
//! its hero offset in the s-th of N equal strata of [0, 1/4), so the pixel's 4N wavelengths
//! stratify 360-830 nm), and the sample's spectral radiance becomes linear sRGB before it is
//! summed (see [`integrator`]).
//!
//! The lecture's lights are evaluated by `lustre_core::shading::direct_lighting`, the one
//! lighting function the rasterizer also calls, with a shadow ray as its visibility test; the
//! tracer only adds what that function cannot know: occlusion, area lights and indirect light.
//!
//! ```no_run
//! # fn demo(scene: &lustre_core::scene::Scene) {
//! use lustre_trace::{render, Integrator, TraceOptions};
//! let film = render(scene, &TraceOptions::from_scene(scene));
//! film.write_exr(std::path::Path::new("out.exr")).unwrap();
//! # }
//! ```

// `!(x > 0.0)` is used on purpose throughout: unlike `x <= 0.0` it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod accel;
pub mod bssrdf;
pub mod bvh;
pub mod environment;
pub mod integrator;
pub mod lights;
pub mod motion;
mod pixels;
pub mod sampler;
pub mod subsurface;
pub mod transmission;
pub mod wavefront;

use accel::Accel;
use glam::Vec3;
use integrator::Tracer;
use lustre_core::film::Film;
use lustre_core::light::Incidence;
use lustre_core::scene::{PixelFilter, Renderer, Scene};
use pixels::{CameraRays, PixelSampling};
use rayon::prelude::*;
use std::sync::atomic::{AtomicU32, Ordering};

pub use accel::{Hit, Ray, Surface};

/// Which light transport to compute.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Integrator {
    /// Emission, lecture lights with shadows, area lights (light + BRDF sampling, MIS);
    /// mirror (delta) bounces are followed up to `max_depth`, diffuse and glossy are not.
    #[default]
    Direct,
    /// Unidirectional path tracing with next-event estimation, MIS and Russian roulette.
    Path,
}

/// What to render. `crop` is a half-open pixel window `[x0, y0, x1, y1]`.
#[derive(Clone, Copy)]
pub struct TraceOptions<'a> {
    pub integrator: Integrator,
    /// Samples per pixel (0 is treated as 1).
    pub spp: u32,
    pub seed: u64,
    /// Longest path in bounces: 0 shows emitters only, 1 is direct lighting. (Mitsuba's
    /// `max_depth` counts one more: ours + 1.)
    pub max_depth: u32,
    pub crop: Option<[u32; 4]>,
    /// Called with the finished fraction in [0, 1] after every row, from worker threads.
    pub progress: Option<&'a (dyn Fn(f32) + Sync)>,
}

impl std::fmt::Debug for TraceOptions<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TraceOptions")
            .field("integrator", &self.integrator)
            .field("spp", &self.spp)
            .field("seed", &self.seed)
            .field("max_depth", &self.max_depth)
            .field("crop", &self.crop)
            .field("progress", &self.progress.is_some())
            .finish()
    }
}

impl TraceOptions<'_> {
    /// Options from the scene's render settings (the path integrator if the scene asks for
    /// it, direct otherwise), whole frame, no progress.
    pub fn from_scene(scene: &Scene) -> TraceOptions<'static> {
        let s = &scene.settings;
        TraceOptions {
            integrator: if s.renderer == Renderer::Path {
                Integrator::Path
            } else {
                Integrator::Direct
            },
            spp: s.spp,
            seed: s.seed,
            max_depth: s.max_depth,
            crop: None,
            progress: None,
        }
    }
}

/// The crop window clamped to the film, as `[x0, y0, x1, y1]` with x0 <= x1, y0 <= y1.
pub fn crop_window(width: u32, height: u32, crop: Option<[u32; 4]>) -> [u32; 4] {
    match crop {
        None => [0, 0, width, height],
        Some([x0, y0, x1, y1]) => {
            let x1 = x1.min(width);
            let y1 = y1.min(height);
            [x0.min(x1), y0.min(y1), x1, y1]
        }
    }
}

/// Render a full-size film. With a crop only the window is traced; the other pixels are 0.
/// Runs on the current rayon pool.
pub fn render(scene: &Scene, opts: &TraceOptions) -> Film {
    let (win, rect) = render_window(scene, opts);
    full_frame(win, rect, (scene.camera.width, scene.camera.height))
}

/// [`render`] with the scene's acceleration structure built beforehand ([`Accel::new`] of
/// this `scene`), so that a caller can time the build apart from the tracing or reuse it.
pub fn render_with_accel(scene: &Scene, accel: &Accel, opts: &TraceOptions) -> Film {
    let schedule = wavefront::Schedule::from_setting(scene.settings.trace_schedule);
    let (win, rect) = render_window_in(scene, opts, None, schedule, Some(accel));
    full_frame(win, rect, (scene.camera.width, scene.camera.height))
}

/// Render only the crop window: a film of the window's size and the window itself (its
/// top-left corner is the offset in the full image). [`merge`] accepts these directly.
pub fn render_window(scene: &Scene, opts: &TraceOptions) -> (Film, [u32; 4]) {
    render_window_until(scene, opts, None)
}

/// [`render_window`] under a given path schedule (the scene's `trace_schedule` ignored).
pub fn render_window_scheduled(
    scene: &Scene,
    opts: &TraceOptions,
    schedule: wavefront::Schedule,
) -> (Film, [u32; 4]) {
    render_window_in(scene, opts, None, schedule, None)
}

/// A render stopped by its cancel flag: no image comes back.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Cancelled;

impl std::fmt::Display for Cancelled {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("render cancelled")
    }
}

impl std::error::Error for Cancelled {}

/// As [`render_window`], but rows not yet started are skipped once `cancel` is true (set from
/// any thread). A render that saw the flag raised returns [`Cancelled`]; an uncancelled one
/// gives exactly the bytes of [`render_window`], since rows are independent.
pub fn render_window_cancellable(
    scene: &Scene,
    opts: &TraceOptions,
    cancel: &std::sync::atomic::AtomicBool,
) -> Result<(Film, [u32; 4]), Cancelled> {
    let out = render_window_until(scene, opts, Some(cancel));
    if cancel.load(Ordering::Relaxed) {
        return Err(Cancelled);
    }
    Ok(out)
}

fn render_window_until(
    scene: &Scene,
    opts: &TraceOptions,
    cancel: Option<&std::sync::atomic::AtomicBool>,
) -> (Film, [u32; 4]) {
    let schedule = wavefront::Schedule::from_setting(scene.settings.trace_schedule);
    render_window_in(scene, opts, cancel, schedule, None)
}

/// The window's render under `schedule`, with `prebuilt` as the scene's acceleration
/// structure, or one built here if it is `None` (and only if the window is not empty).
fn render_window_in(
    scene: &Scene,
    opts: &TraceOptions,
    cancel: Option<&std::sync::atomic::AtomicBool>,
    schedule: wavefront::Schedule,
    prebuilt: Option<&Accel>,
) -> (Film, [u32; 4]) {
    let (w, h) = (scene.camera.width, scene.camera.height);
    let rect = crop_window(w, h, opts.crop);
    let [x0, y0, x1, y1] = rect;
    let (ww, wh) = (x1 - x0, y1 - y0);
    let mut film = Film::new(ww, wh, [0.0; 3]);
    if ww == 0 || wh == 0 {
        return (film, rect);
    }
    let built;
    let accel = match prebuilt {
        Some(a) => a,
        None => {
            built = Accel::new(scene);
            &built
        }
    };
    let tracer = Tracer::new(scene, accel);
    let job = PixelSampling {
        tracer: &tracer,
        camera: CameraRays::new(&scene.camera),
        integrator: opts.integrator,
        max_depth: opts.max_depth,
        seed: opts.seed,
        spp: opts.spp.max(1),
        sampler: scene.settings.sampler,
        spectral: scene.settings.color_mode == lustre_core::spectrum::ColorMode::Spectral,
        schedule,
    };
    if scene.settings.pixel_filter == PixelFilter::Splat {
        job.splat_window(rect, (w, h), &mut film, cancel, opts.progress);
        return (film, rect);
    }
    let done = AtomicU32::new(0);
    film.pixels
        .par_chunks_mut(ww as usize)
        .enumerate()
        .for_each(|(row, pixels)| {
            if cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
                return;
            }
            job.importance_row(y0 + row as u32, x0, pixels);
            if let Some(p) = opts.progress {
                let n = done.fetch_add(1, Ordering::Relaxed) + 1;
                p(n as f32 / wh as f32);
            }
        });
    (film, rect)
}

/// The `width` x `height` image of a rendered window `win` at `rect`: the window itself
/// when it is the whole image, else the window pasted into a black frame.
fn full_frame(win: Film, rect: [u32; 4], (width, height): (u32, u32)) -> Film {
    if rect == [0, 0, width, height] {
        return win;
    }
    let mut film = Film::new(width, height, [0.0; 3]);
    let [x0, y0, x1, y1] = rect;
    for y in y0..y1 {
        for x in x0..x1 {
            film.set(x, y, win.get(x - x0, y - y0));
        }
    }
    film
}

/// Why crops could not be merged.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum MergeError {
    /// A window does not lie inside the image, or is reversed.
    BadWindow { index: usize, window: [u32; 4] },
    /// A part's film is neither the full image nor the size of its window.
    SizeMismatch {
        index: usize,
        film: (u32, u32),
        window: [u32; 4],
    },
    /// Two parts cover the same pixel with different values (not crops of one render).
    Conflict { x: u32, y: u32 },
    /// No part covers this pixel (the first such, in row order).
    Uncovered { x: u32, y: u32 },
}

impl std::fmt::Display for MergeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MergeError::BadWindow { index, window } => {
                write!(f, "part {index}: window {window:?} is not inside the image")
            }
            MergeError::SizeMismatch {
                index,
                film,
                window,
            } => write!(
                f,
                "part {index}: a {}x{} film fits neither the image nor its window {window:?}",
                film.0, film.1
            ),
            MergeError::Conflict { x, y } => {
                write!(
                    f,
                    "parts disagree at pixel ({x}, {y}): not crops of the same render"
                )
            }
            MergeError::Uncovered { x, y } => write!(f, "no part covers pixel ({x}, {y})"),
        }
    }
}

impl std::error::Error for MergeError {}

/// Join crops into one `width` x `height` film. Each part is a film with its window: either a
/// full-size film (as [`render`] returns) or a window-size one (as [`render_window`]
/// returns). Every pixel must be covered; overlaps are allowed only where the parts agree
/// bit for bit. Pixels are copied, never blended, so the result equals a whole render.
pub fn merge(parts: &[(Film, [u32; 4])], width: u32, height: u32) -> Result<Film, MergeError> {
    let mut film = Film::new(width, height, [0.0; 3]);
    let mut covered = vec![false; width as usize * height as usize];
    for (index, (part, window)) in parts.iter().enumerate() {
        let [x0, y0, x1, y1] = *window;
        if x0 > x1 || y0 > y1 || x1 > width || y1 > height {
            return Err(MergeError::BadWindow {
                index,
                window: *window,
            });
        }
        let (ox, oy) = if part.width == width && part.height == height {
            (0, 0)
        } else if part.width == x1 - x0 && part.height == y1 - y0 {
            (x0, y0)
        } else {
            return Err(MergeError::SizeMismatch {
                index,
                film: (part.width, part.height),
                window: *window,
            });
        };
        if part.pixels.len() != part.width as usize * part.height as usize {
            return Err(MergeError::SizeMismatch {
                index,
                film: (part.width, part.height),
                window: *window,
            });
        }
        for y in y0..y1 {
            for x in x0..x1 {
                let v = part.get(x - ox, y - oy);
                let i = (y * width + x) as usize;
                if covered[i] {
                    let old = film.pixels[i];
                    if old.map(f32::to_bits) != v.map(f32::to_bits) {
                        return Err(MergeError::Conflict { x, y });
                    }
                } else {
                    covered[i] = true;
                    film.pixels[i] = v;
                }
            }
        }
    }
    if let Some(i) = covered.iter().position(|c| !c) {
        return Err(MergeError::Uncovered {
            x: i as u32 % width.max(1),
            y: i as u32 / width.max(1),
        });
    }
    Ok(film)
}

/// Traced shadow rays for another renderer (the rasterizer, composed by the CLI: the raster
/// crate must not depend on this one, so it takes a visibility closure and the CLI passes
/// `|p, inc| tester.visible(p, inc)`).
pub struct ShadowTester {
    accel: Accel,
}

impl std::fmt::Debug for ShadowTester {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ShadowTester")
            .field("accel", &self.accel)
            .finish()
    }
}

impl ShadowTester {
    /// Build the BVH of a scene once.
    pub fn new(scene: &Scene) -> ShadowTester {
        ShadowTester {
            accel: Accel::new(scene),
        }
    }

    /// Does the light described by `incidence` reach the surface point `from`?
    ///
    /// Without a normal the origin is moved toward the light, by 8 times the tracer's
    /// offset to cover grazing directions. Prefer [`ShadowTester::visible_from_surface`]
    /// where the normal is known.
    pub fn visible(&self, from: Vec3, incidence: &Incidence) -> bool {
        let e = 8.0 * self.accel.offset_scale(from);
        let o = from + incidence.wi * e;
        self.unblocked(o, from, incidence)
    }

    /// As [`ShadowTester::visible`], offsetting along the geometric normal `ng` (either
    /// orientation) as the tracer does.
    pub fn visible_from_surface(&self, from: Vec3, ng: Vec3, incidence: &Incidence) -> bool {
        let o = self.accel.offset(from, ng, incidence.wi);
        self.unblocked(o, from, incidence)
    }

    fn unblocked(&self, o: Vec3, from: Vec3, inc: &Incidence) -> bool {
        let tmax = if inc.distance.is_finite() {
            (inc.distance - (o - from).length()) * (1.0 - 1e-4)
        } else {
            f32::INFINITY
        };
        !(tmax > 0.0) || !self.accel.occluded(&Ray::new(o, inc.wi, tmax))
    }

    /// The underlying structure, for other ray queries.
    pub fn accel(&self) -> &Accel {
        &self.accel
    }
}
