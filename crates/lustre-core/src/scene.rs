//! The built runtime scene: what the renderers consume.
//!
//! The scene crate parses a file into this; renderers read it and nothing else. Settings that
//! the command line can override live in [`RenderSettings`].

use crate::camera::Camera;
use crate::environment::Environment;
use crate::light::{AreaLight, Light};
use crate::material::Material;
use crate::mesh::Object;
use crate::shading::Convention;
use crate::spectrum::{ColorMode, FittedRgb, Rgb};

/// Where the lighting is evaluated (independent of *which* reflection model is evaluated).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ShadingMode {
    /// One normal (the face normal) and one intensity per polygon.
    Flat,
    /// The model evaluated at the vertices; intensities interpolated.
    Gouraud,
    /// Normals interpolated and renormalised per pixel; the model evaluated per pixel.
    #[default]
    Phong,
    /// Bishop and Weimer's fast Phong shading (SIGGRAPH 1986): the Phong intensity of each
    /// triangle as its second-order Taylor series in screen space, evaluated by forward
    /// differences along each span.
    FastPhong,
}

/// How attributes are interpolated across a triangle on screen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Interpolation {
    /// Linear in screen space, as the lecture's scan-line algorithm does (and as early
    /// hardware did): cheap, but wrong under perspective (textures and highlights swim).
    Screen,
    /// Linear in object space: interpolate a/w and 1/w, divide per pixel.
    #[default]
    Perspective,
}

/// Tone mapping from linear radiance to display values, after exposure.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ToneMap {
    /// Clamp to [0, 1].
    #[default]
    Clamp,
    /// Reinhard's x / (1 + x) on each channel.
    Reinhard,
}

/// Which renderer draws the scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Renderer {
    /// The lecture's pipeline: scan conversion, z-buffer, flat / Gouraud / Phong shading.
    #[default]
    Raster,
    /// Ray-traced direct illumination with shadows and area lights.
    Direct,
    /// Unidirectional path tracing: direct plus indirect light.
    Path,
}

/// Where the ray tracer's random numbers come from (docs/trace.md, "Sampling").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum SamplerKind {
    /// Owen-scrambled Sobol' points per pixel, each dimension pair its own (0,2)-sequence.
    #[default]
    Sobol,
    /// Independent uniform numbers from a per-sample PCG stream.
    Independent,
}

/// How the ray tracer's samples reach the pixels through the tent filter of radius 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PixelFilter {
    /// Filter importance sampling: each sample's film position is drawn from the tent
    /// around its own pixel, and the sample counts for that pixel alone.
    Importance,
    /// Samples uniform in their pixel, each splatted with tent weights over the pixels it
    /// reaches; a pixel is the weighted mean of what reached it. The default: the more
    /// efficient of the two, measured (docs/trace.md, "Sampling").
    #[default]
    Splat,
}

/// How the ray tracer schedules its paths (docs/trace.md, "The wavefront integrator"); both
/// give the same image bit for bit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum TraceSchedule {
    /// Small batches of paths, each advanced through all its bounces together.
    #[default]
    Batch,
    /// Waves of many paths advanced stage by stage (intersect, shade by material, shadow
    /// rays).
    Wavefront,
}

#[derive(Clone, Debug, PartialEq)]
pub struct RenderSettings {
    pub renderer: Renderer,
    pub shading: ShadingMode,
    pub interpolation: Interpolation,
    pub cull_backfaces: bool,
    /// Exposure in stops: pixel values are multiplied by 2^exposure before tone mapping.
    pub exposure: f32,
    pub tonemap: ToneMap,
    pub color_mode: ColorMode,
    /// Samples per pixel (ray tracer; the rasterizer takes one sample at each pixel centre).
    pub spp: u32,
    pub seed: u64,
    /// Longest path (number of bounces) for the path tracer.
    pub max_depth: u32,
    /// Shadows in the rasterizer (traced shadow rays from the rasterised point).
    pub raster_shadows: bool,
    /// Samples per pixel of the rasterizer's multisample antialiasing: 1 (off, one sample at
    /// the pixel centre), 4 or 8 (the D3D / Vulkan standard sample positions).
    pub msaa: u32,
    /// With `msaa` > 1: light every sample (true) instead of once per pixel and triangle.
    pub sample_shading: bool,
    /// The ray tracer's sample generator.
    pub sampler: SamplerKind,
    /// The ray tracer's reconstruction: filter importance sampling or splatting.
    pub pixel_filter: PixelFilter,
    /// The ray tracer's path schedule.
    pub trace_schedule: TraceSchedule,
    /// The largest RGB component one ray-traced sample may carry (`None`: no limit). A
    /// brighter sample is scaled down to it, hue kept: this removes fireflies at the price
    /// of energy (a bias toward darker caustics and highlights), as pbrt-v4's film
    /// `maxcomponentvalue` does.
    pub sample_clamp: Option<f32>,
}

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings {
            renderer: Renderer::Raster,
            shading: ShadingMode::Phong,
            interpolation: Interpolation::Perspective,
            cull_backfaces: false,
            exposure: 0.0,
            tonemap: ToneMap::Clamp,
            color_mode: ColorMode::Rgb,
            spp: 16,
            seed: 0,
            max_depth: 8,
            raster_shadows: false,
            msaa: 1,
            sample_shading: false,
            sampler: SamplerKind::default(),
            pixel_filter: PixelFilter::default(),
            trace_schedule: TraceSchedule::default(),
            sample_clamp: None,
        }
    }
}

#[derive(Clone, Debug)]
pub struct Scene {
    pub camera: Camera,
    pub objects: Vec<Object>,
    pub materials: Vec<Material>,
    /// The lecture's lights: directional, point, spot.
    pub lights: Vec<Light>,
    /// Area lights (ray tracer only).
    pub area_lights: Vec<AreaLight>,
    /// Colour of pixels that no surface covers (linear), where no environment shows.
    pub background: Rgb,
    /// Light from infinitely far away (a map, a constant, a sky with its sun), seen by
    /// rays that leave the scene and, unless hidden, by camera rays as the background.
    pub environment: Option<Environment>,
    /// Ambient light for the classic convention's ka term, with its light spectrum fitted
    /// when the scene is made (a render reads it in either mode without the coefficient
    /// table).
    pub ambient: FittedRgb,
    pub convention: Convention,
    pub settings: RenderSettings,
}

impl Scene {
    pub fn triangle_count(&self) -> usize {
        self.objects.iter().map(|o| o.mesh.triangle_count()).sum()
    }

    /// The first object whose material index names none of the scene's materials.
    ///
    /// Lustre's one policy for such an object: the scene is refused before any renderer
    /// sees it. The scene loader reports it as a located error at the object's `material`
    /// field, and `lustre_render::render` refuses a hand-built scene that has one. A
    /// renderer called directly with such a scene leaves the object out (the raster and
    /// the tracer alike), rather than guessing a material.
    pub fn invalid_material(&self) -> Option<InvalidMaterial> {
        self.objects.iter().enumerate().find_map(|(object, o)| {
            (o.material >= self.materials.len()).then_some(InvalidMaterial {
                object,
                material: o.material,
            })
        })
    }
}

/// An object whose material index is out of range: see [`Scene::invalid_material`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct InvalidMaterial {
    /// Index into [`Scene::objects`].
    pub object: usize,
    /// Its material index.
    pub material: usize,
}

impl std::fmt::Display for InvalidMaterial {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "object {}: material index {} names no material of the scene",
            self.object, self.material
        )
    }
}
