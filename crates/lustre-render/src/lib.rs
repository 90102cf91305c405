//! # lustre-render — from a Scene to a Film
//!
//! The one render path of every front end: the CLI's `lustre render` and the Python
//! package's `lustre.render` both call [`render`], so an image made from Python is the image
//! the CLI writes, byte for byte. It picks the renderer the scene's settings name (the raster
//! pipeline, with the tracer's shadow rays when the scene asks for raster shadows; or the
//! ray tracer's direct or path integrator), renders a crop window when one is given, reports
//! progress and stops early when a cancel flag is raised.
//!
//! Flags and keyword arguments are applied to the scene's settings by the caller before the
//! call; [`overrides`] holds the checks they share with the scene file.

pub mod overrides;

use lustre_core::film::Film;
use lustre_core::math::Vec3;
use lustre_core::scene::{Renderer, Scene};
use std::sync::atomic::{AtomicBool, Ordering};

/// What to render beyond the scene itself.
#[derive(Clone, Copy, Default)]
pub struct Job<'a> {
    /// Half-open pixel window `[x0, y0, x1, y1]` (ray tracers only; see [`check_crop`]).
    pub crop: Option<[u32; 4]>,
    /// Called with the fraction done, 0..1, from worker threads.
    pub progress: Option<&'a (dyn Fn(f32) + Sync)>,
    /// Raised from any thread to stop the render; the call then returns
    /// [`RenderError::Cancelled`].
    pub cancel: Option<&'a AtomicBool>,
}

/// A finished render: the film (the crop window's size when cropped) and where it sits.
#[derive(Clone, Debug, PartialEq)]
pub struct Rendered {
    pub film: Film,
    /// The window the film covers in the whole image, `[x0, y0, x1, y1]`.
    pub window: [u32; 4],
}

/// Why a render gave no image.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum RenderError {
    /// The cancel flag was raised before the render finished.
    Cancelled,
    /// The request itself is wrong (a crop for the raster renderer, a crop outside the image).
    Invalid(String),
}

impl std::fmt::Display for RenderError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RenderError::Cancelled => f.write_str("render cancelled"),
            RenderError::Invalid(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for RenderError {}

/// Refuse a crop the renderers cannot honour: one for the raster renderer, an empty one, or
/// one reaching outside the image.
pub fn check_crop(scene: &Scene, crop: Option<[u32; 4]>) -> Result<(), RenderError> {
    let Some(c) = crop else { return Ok(()) };
    let (w, h) = (scene.camera.width, scene.camera.height);
    if c[2] <= c[0] || c[3] <= c[1] {
        return Err(RenderError::Invalid(
            "crop: the window must have x1 > x0 and y1 > y0".into(),
        ));
    }
    if c[2] > w || c[3] > h {
        return Err(RenderError::Invalid(format!(
            "crop {},{},{},{} reaches outside the {w}x{h} image",
            c[0], c[1], c[2], c[3]
        )));
    }
    if scene.settings.renderer == Renderer::Raster {
        return Err(RenderError::Invalid(
            "crop is for the ray tracer (renderer direct or path)".into(),
        ));
    }
    Ok(())
}

/// Refuse a scene with an object whose material index names no material (a hand-built
/// scene: the loader refuses such a file), so that no renderer sees one
/// ([`Scene::invalid_material`]).
pub fn check_materials(scene: &Scene) -> Result<(), RenderError> {
    match scene.invalid_material() {
        Some(bad) => Err(RenderError::Invalid(bad.to_string())),
        None => Ok(()),
    }
}

/// Render the scene with the renderer its settings name, on the current rayon pool. The
/// result does not depend on the pool's thread count.
pub fn render(scene: &Scene, job: &Job) -> Result<Rendered, RenderError> {
    check_crop(scene, job.crop)?;
    check_materials(scene)?;
    let settings = &scene.settings;
    let (w, h) = (scene.camera.width, scene.camera.height);
    let cancelled = || job.cancel.is_some_and(|c| c.load(Ordering::Relaxed));
    if cancelled() {
        return Err(RenderError::Cancelled);
    }
    match settings.renderer {
        Renderer::Raster => {
            // Shadows in the raster pipeline are the tracer's shadow rays from each lit
            // point; the two renderers then agree on direct light (see docs/trace.md).
            let tester = settings
                .raster_shadows
                .then(|| lustre_trace::ShadowTester::new(scene));
            let visible = |p: Vec3, ng: Vec3, inc: &lustre_core::light::Incidence| {
                tester
                    .as_ref()
                    .is_none_or(|t| t.visible_from_surface(p, ng, inc))
            };
            let opts = lustre_raster::RasterOptions {
                progress: job.progress,
                visibility: tester
                    .is_some()
                    .then_some(&visible as lustre_raster::Visibility),
                ..Default::default()
            };
            let film = match job.cancel {
                Some(flag) => lustre_raster::render_cancellable(scene, &opts, flag)
                    .map_err(|_| RenderError::Cancelled)?,
                None => lustre_raster::render(scene, &opts),
            };
            Ok(Rendered {
                film,
                window: [0, 0, w, h],
            })
        }
        Renderer::Direct | Renderer::Path => {
            let opts = trace_options(scene, job);
            let (film, window) = match job.cancel {
                Some(flag) => lustre_trace::render_window_cancellable(scene, &opts, flag)
                    .map_err(|_| RenderError::Cancelled)?,
                None => lustre_trace::render_window(scene, &opts),
            };
            Ok(Rendered { film, window })
        }
    }
}

/// The tracer's options for a scene's settings and a job: the one place a renderer choice
/// becomes an integrator.
pub fn trace_options<'a>(scene: &Scene, job: &Job<'a>) -> lustre_trace::TraceOptions<'a> {
    let settings = &scene.settings;
    lustre_trace::TraceOptions {
        integrator: if settings.renderer == Renderer::Direct {
            lustre_trace::Integrator::Direct
        } else {
            lustre_trace::Integrator::Path
        },
        spp: settings.spp,
        seed: settings.seed,
        max_depth: settings.max_depth,
        crop: job.crop,
        progress: job.progress,
    }
}

/// Renders the time slices of a shutter interval (see `lustre_trace::motion`): the tracers
/// average the slices' films; the raster draws the first slice, the instant the shutter
/// opens. One slice is an ordinary [`render`].
pub fn render_slices(slices: &[Scene], job: &Job) -> Result<Rendered, RenderError> {
    let scene = &slices[0];
    if slices.len() == 1 || scene.settings.renderer == Renderer::Raster {
        return render(scene, job);
    }
    check_crop(scene, job.crop)?;
    for s in slices {
        check_materials(s)?;
    }
    if job.cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
        return Err(RenderError::Cancelled);
    }
    let (film, window) =
        lustre_trace::motion::render_motion_window(slices, &trace_options(scene, job));
    Ok(Rendered { film, window })
}
