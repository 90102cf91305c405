//! # lustre-raster
//!
//! The lecture's raster pipeline: 4x4 transforms, clipping in homogeneous space, perspective
//! divide and viewport, back-face culling, scan conversion with a consistent fill rule, a
//! z-buffer, and flat / Gouraud / Phong shading. One module per stage:
//!
//! | stage | module |
//! |---|---|
//! | 1. vertex stage (transforms, normals, Gouraud lighting) | `vertex` |
//! | 2. clipping (near, far, guard band) | `clip` |
//! | 3. divide, viewport, culling, binning into tiles | `setup` |
//! | 4. scan conversion and z-buffer, per tile | `scan`, `tile` |
//! | 5. fragment stage (shading modes) | `fragment`, `phong_lanes` |
//! | 6. the image: each tile written into the render target | `target` |
//!
//! Key design decision: **sort-middle tiles with deferred shading and exact coverage.**
//! Triangles are binned to 64 x 64 pixel tiles in submission order; tiles are rasterised in
//! parallel, each against its own z-buffer, storing only the nearest triangle and its
//! interpolation weights per pixel, and each visible pixel is then shaded once. Coverage is
//! decided in exact fixed-point arithmetic (1/256 pixel), so shared edges are drawn exactly
//! once. Nothing depends on the thread count: the image bytes are the same for any pool.
//!
//! Cancellation: [`render_cancellable`] takes a flag that another thread may raise (the
//! editor does when a newer slider value arrives). It is read between stages, before each
//! tile that holds triangles or shows the environment, every 64 triangles a tile
//! scan-converts and every 64 pixels it shades, and once after the last tile,
//! so a render stops within about one row of work per thread; the outcome is then
//! [`Cancelled`], never a partly drawn film.
//!
//! Lighting is the core's: every mode calls [`lustre_core::shading::direct_lighting`] with
//! the material's BRDF, except per-pixel Phong's common case (`phong_lanes`), which
//! evaluates the same arithmetic for eight pixels at a time, to the same bytes, and calls
//! the material's BRDF per pixel.
//!
//! Colour mode: in `ColorMode::Spectral` the core's `Shader` lights every point at the same
//! 32 stratified wavelengths and integrates them to linear sRGB, so a spectral raster image
//! has no colour noise (see docs/color.md).

mod area_samples;
mod background;
mod clip;
mod fast_phong;
mod fragment;
mod phong_lanes;
mod relief;
mod samples;
mod scan;
mod setup;
mod setup_lanes;
mod target;
mod tile;
mod vertex;
mod vertex_lanes;

use lustre_core::brdf::Brdf;
use lustre_core::film::Film;
use lustre_core::light::Incidence;
use lustre_core::math::{Frame, Vec3};
use lustre_core::scene::{Interpolation, Scene, ShadingMode};
use lustre_core::shading::Shader;
use lustre_core::spectrum::Spectrum;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
pub use target::{RenderTarget, TargetFormat};

/// Does light reach a point? Called with the world position being lit, its geometric normal
/// (to offset a shadow ray off the surface) and the light's incidence.
pub type Visibility<'a> = &'a (dyn Fn(Vec3, Vec3, &Incidence) -> bool + Sync);

/// Options of one raster render.
#[derive(Clone, Copy, Default)]
pub struct RasterOptions<'a> {
    /// Called with the fraction done, 0..1 (from any thread).
    pub progress: Option<&'a (dyn Fn(f32) + Sync)>,
    /// Shadows: a visibility test applied wherever lighting is evaluated (vertices for
    /// Gouraud, centroids for flat, pixels for Phong). None is the lecture's model: every
    /// light reaches every surface that faces it. The raster crate has no ray caster of its
    /// own; the caller passes one (the CLI passes the tracer's shadow rays).
    pub visibility: Option<Visibility<'a>>,
    /// How finely the environment's split-sum responses are fitted (`Preview`: a quarter of
    /// the samples, for a quick first image; see `lustre_core::ibl::split_sum`).
    pub environment_fit: lustre_core::ibl::split_sum::Quadrature,
    /// Shade every pixel one at a time. Off (the default), per-pixel Phong's common case
    /// shades eight pixels at a time (see the `phong_lanes` module), with the same bytes;
    /// on, every pixel takes the scalar path the lanes are tested against.
    pub scalar_shading: bool,
}

/// Render the scene with the raster pipeline. Settings come from `scene.settings` (shading
/// mode, interpolation, back-face culling); runs on the current rayon pool. A fresh
/// [`RenderTarget`] each call: a caller rendering frame after frame keeps one and calls
/// [`render_into`] instead.
pub fn render(scene: &Scene, opts: &RasterOptions) -> Film {
    let mut target = RenderTarget::new(TargetFormat::Linear);
    render_into(scene, opts, &mut target);
    target.into_film().expect("a linear target holds a film")
}

/// Render into a target the caller keeps across frames (see the `target` module): the same
/// image as [`render`], in the target's format, without allocating it again, nor rewriting
/// the tiles that hold the background already (a frame's empty tiles, when the last frame
/// left them holding the same background).
pub fn render_into(scene: &Scene, opts: &RasterOptions, target: &mut RenderTarget) {
    if render_with(scene, opts, None, target).is_err() {
        unreachable!("a render without a cancel flag is never cancelled")
    }
}

/// A render stopped by its cancel flag before it finished: no image comes back.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Cancelled {
    /// Tiles completely rendered (shaded, or empty) before the render stopped.
    pub tiles_done: usize,
    /// Tiles in the image.
    pub tiles: usize,
}

impl std::fmt::Display for Cancelled {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "render cancelled after {} of {} tiles",
            self.tiles_done, self.tiles
        )
    }
}

impl std::error::Error for Cancelled {}

/// As [`render`], but stops early once `cancel` is true (set from any thread; it is never
/// cleared here). Returns the film only if the whole image was rendered; a render that saw
/// the flag raised returns [`Cancelled`], even if it was raised after the last tile. An
/// uncancelled render gives exactly the bytes of [`render`].
pub fn render_cancellable(
    scene: &Scene,
    opts: &RasterOptions,
    cancel: &AtomicBool,
) -> Result<Film, Cancelled> {
    let mut target = RenderTarget::new(TargetFormat::Linear);
    render_with(scene, opts, Some(cancel), &mut target)?;
    Ok(target.into_film().expect("a linear target holds a film"))
}

/// As [`render_into`], stopping early as [`render_cancellable`] does; a cancelled render
/// leaves the target holding no image (0 x 0).
pub fn render_into_cancellable(
    scene: &Scene,
    opts: &RasterOptions,
    target: &mut RenderTarget,
    cancel: &AtomicBool,
) -> Result<(), Cancelled> {
    render_with(scene, opts, Some(cancel), target)
}

fn render_with(
    scene: &Scene,
    opts: &RasterOptions,
    cancel: Option<&AtomicBool>,
    target: &mut RenderTarget,
) -> Result<(), Cancelled> {
    let cam = &scene.camera;
    let lights = area_samples::with_area_lights(scene);
    let mut ctx = Context::new(scene, &lights, opts);
    ctx.cancel = cancel;
    let tiles = ctx.grid.count().max(1);
    let stopped = |tiles_done| Cancelled { tiles_done, tiles };
    if ctx.cancelled() {
        target.forget();
        return Err(stopped(0));
    }
    if cam.width == 0 || cam.height == 0 {
        target.write(cam.width, cam.height, &NoPixels);
        report(opts, 1.0);
        return Ok(());
    }
    // The frame's working arrays, in the memory the target kept from its last frame.
    let Some(geo) = Geometry::build(&ctx, opts, &mut target.buffers) else {
        target.forget();
        return Err(stopped(0));
    };
    let frame = TileFrame {
        ctx: &ctx,
        geo: &geo,
        opts,
        tiles_done: AtomicUsize::new(0),
    };
    let written = target.write(cam.width, cam.height, &frame);
    let tiles_done = frame.tiles_done.into_inner();
    target.buffers = geo.into_buffers();
    // Tiles skipped for the flag leave the image unwritten: never hand such a target out.
    if !written || ctx.cancelled() {
        target.forget();
        return Err(stopped(tiles_done));
    }
    Ok(())
}

/// The frame of an image with no pixels.
struct NoPixels;

impl target::WriteFrame for NoPixels {
    fn write<E: target::Encoder>(&self, _: target::TargetImage<'_, E>) -> bool {
        true
    }
}

/// The tiles of a frame, each rasterised, shaded and written into the target.
struct TileFrame<'a> {
    ctx: &'a Context<'a>,
    geo: &'a Geometry,
    opts: &'a RasterOptions<'a>,
    tiles_done: AtomicUsize,
}

impl target::WriteFrame for TileFrame<'_> {
    fn write<E: target::Encoder>(&self, image: target::TargetImage<'_, E>) -> bool {
        let (ctx, geo) = (self.ctx, self.geo);
        let tiles = ctx.grid.count().max(1);
        let bands_done = AtomicUsize::new(0);
        // The tiles no triangle reaches show the background colour, unless the environment
        // is in view.
        let mut background_tiles = tile::empty_tiles(geo, ctx.grid.count());
        if !ctx.background.is_uniform() {
            background_tiles.fill(false);
        }
        image.write_tiles(
            &ctx.grid,
            ctx.background.colour(),
            &background_tiles,
            |t| {
                if ctx.cancelled() {
                    return None;
                }
                let pixels = if !tile::is_empty(geo, t) {
                    let visible = tile::resolve_visibility(ctx, geo, t)?;
                    let pixels = fragment::shade_tile(ctx, geo, &visible);
                    visible.recycle();
                    pixels?
                } else {
                    // The environment in view, looked up here so that the tiles share it.
                    ctx.background.tile(ctx.grid.rect(t))
                };
                self.tiles_done.fetch_add(1, Ordering::Relaxed);
                Some(pixels)
            },
            |n, background| {
                self.tiles_done.fetch_add(background, Ordering::Relaxed);
                let done = bands_done.fetch_add(n, Ordering::Relaxed) + n;
                report(self.opts, 0.4 + 0.6 * done as f32 / tiles as f32);
            },
        )
    }
}

/// The z-buffer of a render: depth in [0, 1] per pixel (row-major), +infinity where no
/// triangle covers the pixel centre (one sample per pixel, whatever `msaa` says). For tests
/// and tools.
pub fn depth_buffer(scene: &Scene) -> Vec<f32> {
    let cam = &scene.camera;
    let mut depth = vec![f32::INFINITY; cam.width as usize * cam.height as usize];
    if depth.is_empty() {
        return depth;
    }
    let ctx = Context::new(scene, &scene.lights, &RasterOptions::default()).at_pixel_centres();
    let mut buffers = FrameBuffers::default();
    let geo =
        Geometry::build(&ctx, &RasterOptions::default(), &mut buffers).expect("never cancelled");
    tile::assemble(
        &ctx.grid,
        &mut depth,
        |t| tile::resolve_visibility(&ctx, &geo, t).map(|v| v.depth),
        |_| {},
    );
    depth
}

/// How many times scan conversion covers each pixel centre (row-major), without the depth
/// test and whatever `msaa` says.
/// A closed, consistently drawn mesh covers each pixel of its silhouette exactly once per
/// layer; this is the test hook for the fill rule.
pub fn coverage_counts(scene: &Scene) -> Vec<u32> {
    let cam = &scene.camera;
    let mut counts = vec![0u32; cam.width as usize * cam.height as usize];
    if counts.is_empty() {
        return counts;
    }
    let ctx = Context::new(scene, &scene.lights, &RasterOptions::default()).at_pixel_centres();
    let mut buffers = FrameBuffers::default();
    let geo =
        Geometry::build(&ctx, &RasterOptions::default(), &mut buffers).expect("never cancelled");
    tile::assemble(
        &ctx.grid,
        &mut counts,
        |t| Some(tile::coverage(&ctx, &geo, t)),
        |_| {},
    );
    counts
}

fn report(opts: &RasterOptions, fraction: f32) {
    if let Some(p) = opts.progress {
        p(fraction.clamp(0.0, 1.0));
    }
}

/// Screen coordinates stay within about +-2^19 pixels (see the `clip` module): the guard
/// band factor is this over the larger image side.
const GUARD_BAND_PIXELS: f32 = (1u32 << 19) as f32;

/// Everything the stages read about the render, computed once.
pub(crate) struct Context<'a> {
    pub scene: &'a Scene,
    /// The lights, read in the render's colour mode (spectral: a fixed wavelength set).
    pub shader: Shader<'a>,
    pub visibility: Option<Visibility<'a>>,
    /// Guard band: x and y are clipped to |x|, |y| <= guard * w.
    pub guard: f32,
    /// Perspective-correct interpolation (else the lecture's screen-space interpolation).
    pub perspective: bool,
    pub shading: ShadingMode,
    pub cull_backfaces: bool,
    /// Some object has an anisotropic material and mesh tangents.
    pub needs_tangents: bool,
    pub grid: tile::TileGrid,
    /// Sample offsets within a pixel, fixed-point (one at the centre without antialiasing).
    pub samples: Vec<[i64; 2]>,
    /// How far a sample lies from its pixel centre at most (fixed-point, either axis).
    pub sample_reach: i64,
    /// Light every sample instead of once per pixel and triangle.
    pub sample_shading: bool,
    /// Raised by another thread to stop the render (see [`render_cancellable`]).
    pub cancel: Option<&'a AtomicBool>,
    /// Per scene object: the radiance it emits as an emissive mesh (linear RGB) and whether
    /// both its sides emit; None for an object that is no light.
    pub emission: Vec<Option<([f32; 3], bool)>>,
    /// What uncovered pixels show: the environment in view, or the background colour.
    pub background: background::Background<'a>,
    /// The camera's pixel footprint, for texture lookups.
    pub footprint: lustre_core::texture::footprint::PixelFootprint,
    /// Per-pixel Phong's eight-pixel path, where the render is its case.
    pub lanes: Option<phong_lanes::LaneLighting<'a>>,
}

impl<'a> Context<'a> {
    /// `lights`: the scene's lights and the point emitters standing for its area lights.
    fn new(
        scene: &'a Scene,
        lights: &'a [lustre_core::light::Light],
        opts: &RasterOptions<'a>,
    ) -> Context<'a> {
        let cam = &scene.camera;
        let s = &scene.settings;
        let longest = cam.width.max(cam.height).max(1) as f32;
        let mut ctx = Context {
            scene,
            shader: Shader::new(lights, scene.ambient, scene.convention, s.color_mode)
                .with_environment_fitted(
                    scene.environment.as_ref(),
                    &scene.materials,
                    opts.environment_fit,
                ),
            visibility: opts.visibility,
            guard: (GUARD_BAND_PIXELS / longest).max(1.0),
            perspective: s.interpolation == Interpolation::Perspective,
            shading: s.shading,
            cull_backfaces: s.cull_backfaces,
            needs_tangents: false,
            grid: tile::TileGrid::new(cam.width, cam.height),
            samples: samples::offsets(s.msaa),
            sample_reach: 0,
            sample_shading: s.sample_shading,
            cancel: None,
            emission: area_samples::emission_by_object(scene),
            background: background::Background::new(scene),
            footprint: lustre_core::texture::footprint::PixelFootprint::new(cam),
            lanes: None,
        };
        if !opts.scalar_shading {
            ctx.lanes = phong_lanes::LaneLighting::new(
                scene,
                &ctx.shader,
                ctx.shading,
                opts.visibility.is_some(),
            );
        }
        ctx.sample_reach = samples::reach(&ctx.samples);
        // Flat shading lights the face normal alone; the other modes may need tangents.
        ctx.needs_tangents = ctx.shading != ShadingMode::Flat
            && vertex::object_table(&ctx).iter().any(|o| o.use_tangents);
        ctx
    }

    /// Lighting at a point: the one lighting function, in the render's colour mode, with the
    /// caller's shadow test if any. `material` is the scene's material index and `brdf` that
    /// material at the point (itself, or its value at the point's texture lookups); `ng` is
    /// the geometric normal at `p`.
    #[inline]
    pub(crate) fn light(
        &self,
        material: usize,
        brdf: &dyn Brdf,
        p: Vec3,
        ng: Vec3,
        frame: &Frame,
        wo: Vec3,
    ) -> Spectrum {
        match self.visibility {
            None => self
                .shader
                .shade_material(Some(material), brdf, p, frame, wo, |_, _| true),
            Some(visible) => {
                self.shader
                    .shade_material(Some(material), brdf, p, frame, wo, |q, inc| {
                        visible(q, ng, inc)
                    })
            }
        }
    }

    /// The same render sampled once at each pixel centre (the test hooks' view).
    fn at_pixel_centres(mut self) -> Context<'a> {
        self.samples = samples::offsets(1);
        self.sample_reach = 0;
        self
    }

    /// Has the caller asked the render to stop? (A relaxed load: the flag carries no data.)
    #[inline]
    pub(crate) fn cancelled(&self) -> bool {
        self.cancel.is_some_and(|c| c.load(Ordering::Relaxed))
    }

    fn gouraud(&self) -> bool {
        self.shading == ShadingMode::Gouraud
    }
}

/// The scene after the vertex stage and setup: what the tiles read.
pub(crate) struct Geometry {
    pub objects: Vec<vertex::ObjectInfo>,
    pub total_tris: u32,
    pub vertices: vertex::Vertices,
    pub chunks: Vec<setup::Chunk>,
    /// Global number of each chunk's first clipped triangle, minus `total_tris`.
    pub clip_bases: Vec<u32>,
    /// Setup chunks the frame does not need, kept for their memory.
    spare_chunks: Vec<setup::Chunk>,
    pair_arrays: setup::PairArrays,
}

/// The working arrays of a frame's vertex stage and setup (megabytes for a big scene: 42 B a
/// vertex, about 20 B per binned triangle), kept by a [`RenderTarget`] from frame to frame
/// so that a kept target's frames make them in the memory of the frame before, at the
/// largest size any of its frames needed. Each frame writes every element it reads.
#[derive(Default)]
pub(crate) struct FrameBuffers {
    vertices: vertex::Vertices,
    chunks: Vec<setup::Chunk>,
    spare_chunks: Vec<setup::Chunk>,
    clip_bases: Vec<u32>,
    pair_arrays: setup::PairArrays,
}

impl Geometry {
    /// Run the vertex stage and setup in `buffers`' memory, which the geometry takes (and
    /// [`Geometry::into_buffers`] gives back); None, with `buffers` left as they were, when
    /// the render was cancelled between stages.
    fn build(ctx: &Context, opts: &RasterOptions, buffers: &mut FrameBuffers) -> Option<Geometry> {
        let mut objects = vertex::object_table(ctx);
        if !ctx.needs_tangents {
            objects.iter_mut().for_each(|o| o.use_tangents = false);
        }
        let total_tris = objects.last().map_or(0, |o| o.tri_base + o.tri_count);
        let FrameBuffers {
            mut vertices,
            mut chunks,
            mut spare_chunks,
            mut clip_bases,
            pair_arrays,
        } = std::mem::take(buffers);
        vertex::run(ctx, &objects, &mut vertices);
        report(opts, 0.15);
        if ctx.cancelled() {
            *buffers = FrameBuffers {
                vertices,
                chunks,
                spare_chunks,
                clip_bases,
                pair_arrays,
            };
            return None;
        }
        setup::run(
            ctx,
            &objects,
            &vertices,
            total_tris,
            &mut chunks,
            &mut spare_chunks,
            &pair_arrays,
        );
        clip_bases.clear();
        let mut acc = 0u32;
        for c in &chunks {
            clip_bases.push(acc);
            acc += c.clipped_tris.len() as u32;
        }
        report(opts, 0.4);
        let geo = Geometry {
            objects,
            total_tris,
            vertices,
            chunks,
            clip_bases,
            spare_chunks,
            pair_arrays,
        };
        if ctx.cancelled() {
            *buffers = geo.into_buffers();
            return None;
        }
        Some(geo)
    }

    /// The frame's arrays, for the next frame to reuse.
    fn into_buffers(self) -> FrameBuffers {
        FrameBuffers {
            vertices: self.vertices,
            chunks: self.chunks,
            spare_chunks: self.spare_chunks,
            clip_bases: self.clip_bases,
            pair_arrays: self.pair_arrays,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use lustre_core::light::Incidence;

    /// The default example (a teapot, two spheres, a floor) at `size` px, Phong shading.
    fn big_scene(size: u32) -> Scene {
        let mut scene = lustre_scene::default_scene().scene;
        scene.camera.width = size;
        scene.camera.height = size;
        scene.settings.shading = ShadingMode::Phong;
        scene
    }

    #[test]
    fn a_cancelled_render_stops_early_and_says_so() {
        let scene = big_scene(384);
        // The visibility hook runs wherever lighting is evaluated (per pixel and light in
        // Phong mode): count the evaluations of a whole render, then of one cancelled after
        // the first few hundred.
        let count = |cancel_after: Option<usize>| {
            let calls = AtomicUsize::new(0);
            let flag = AtomicBool::new(false);
            let visible = |_: Vec3, _: Vec3, _: &Incidence| {
                let n = calls.fetch_add(1, Ordering::Relaxed) + 1;
                if cancel_after.is_some_and(|limit| n >= limit) {
                    flag.store(true, Ordering::Relaxed);
                }
                true
            };
            let opts = RasterOptions {
                visibility: Some(&visible),
                ..Default::default()
            };
            let result = render_cancellable(&scene, &opts, &flag);
            (result, calls.into_inner())
        };
        let (full, full_calls) = count(None);
        let full = full.expect("an unraised flag never cancels");
        // The same bytes as the plain render (which has no visibility hook: every light
        // reaches every surface, as the hook above answers).
        assert_eq!(
            full.pixels,
            render(&scene, &RasterOptions::default()).pixels
        );

        let (cancelled, calls) = count(Some(500));
        let Err(c) = cancelled else {
            panic!("a render whose flag was raised must not return a film")
        };
        assert!(c.tiles_done < c.tiles, "{c}");
        assert_eq!(c.tiles, 36);
        // Each worker finishes at most the batch of 64 pixels it is shading (times the
        // lights) after the flag goes up.
        let threads = rayon::current_num_threads();
        let lights = scene.lights.len();
        assert!(
            calls <= 500 + threads * 64 * lights,
            "{calls} lighting evaluations after cancelling at 500 ({threads} threads, {lights} lights); a full render makes {full_calls}"
        );
        assert!(full_calls > 20 * calls, "{full_calls} vs {calls}");
    }

    #[test]
    fn a_flag_raised_before_the_render_renders_nothing() {
        let scene = big_scene(64);
        let flag = AtomicBool::new(true);
        let result = render_cancellable(&scene, &RasterOptions::default(), &flag);
        assert_eq!(
            result.map(|_| ()),
            Err(Cancelled {
                tiles_done: 0,
                tiles: 1
            })
        );
    }
}
