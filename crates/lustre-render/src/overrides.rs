//! Settings given on top of a scene's own: the CLI's render flags and the Python package's
//! keyword arguments, checked against the same limits as the scene file's fields.

use lustre_core::scene::{
    Interpolation, PixelFilter, Renderer, SamplerKind, Scene, ShadingMode, ToneMap, TraceSchedule,
};
use lustre_core::shading::Convention;
use lustre_core::spectrum::ColorMode;
use lustre_scene::limits;

/// Each field, when set, replaces the scene's setting. `width` alone keeps the scene's
/// aspect (the height follows, rounded), and so does `height` alone.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overrides {
    pub renderer: Option<Renderer>,
    pub shading: Option<ShadingMode>,
    pub interpolation: Option<Interpolation>,
    pub convention: Option<Convention>,
    pub color_mode: Option<ColorMode>,
    pub width: Option<u32>,
    pub height: Option<u32>,
    pub spp: Option<u32>,
    pub seed: Option<u64>,
    pub max_depth: Option<u32>,
    pub exposure: Option<f32>,
    pub tonemap: Option<ToneMap>,
    pub msaa: Option<u32>,
    pub cull_backfaces: bool,
    pub raster_shadows: bool,
    pub sample_shading: bool,
    pub sampler: Option<SamplerKind>,
    pub pixel_filter: Option<PixelFilter>,
    pub trace_schedule: Option<TraceSchedule>,
    pub sample_clamp: Option<f32>,
}

/// A refused value: `field` is the flag's name without dashes (`spp`, `max-depth`,
/// `width/--height`), so each front end can say it its own way.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OverrideError {
    pub field: &'static str,
    pub message: String,
}

impl std::fmt::Display for OverrideError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.field, self.message)
    }
}

impl std::error::Error for OverrideError {}

fn checked<T>(field: &'static str, r: Result<T, String>) -> Result<T, OverrideError> {
    r.map_err(|message| OverrideError { field, message })
}

impl Overrides {
    /// Apply to the scene; nothing is changed when a value is refused.
    pub fn apply(&self, scene: &mut Scene) -> Result<(), OverrideError> {
        let exposure = self
            .exposure
            .map(|e| checked("exposure", limits::exposure(e as f64)))
            .transpose()?;
        let spp = self
            .spp
            .map(|n| checked("spp", limits::spp(n as i64)))
            .transpose()?;
        let max_depth = self
            .max_depth
            .map(|d| checked("max-depth", limits::max_depth(d as i64)))
            .transpose()?;
        let sample_clamp = self
            .sample_clamp
            .map(|c| checked("sample-clamp", limits::sample_clamp(c as f64)))
            .transpose()?;
        if let Some(m) = self.msaa {
            if ![1, 4, 8].contains(&m) {
                return Err(OverrideError {
                    field: "msaa",
                    message: format!("{m} is not one of 1, 4, 8"),
                });
            }
        }
        let cam = &scene.camera;
        // Saturating arithmetic in i64, so a huge side is refused by the limit, not wrapped.
        let (width, height) = match (self.width, self.height) {
            (Some(w), Some(h)) => (w as i64, h as i64),
            (Some(w), None) => {
                let aspect = cam.height as f64 / cam.width as f64;
                (w as i64, ((w as f64 * aspect).round() as i64).max(1))
            }
            (None, Some(h)) => {
                let aspect = cam.width as f64 / cam.height as f64;
                (((h as f64 * aspect).round() as i64).max(1), h as i64)
            }
            (None, None) => (cam.width as i64, cam.height as i64),
        };
        let size = checked("width/--height", limits::image_size(width, height))?;

        let s = &mut scene.settings;
        if let Some(r) = self.renderer {
            s.renderer = r;
        }
        if let Some(m) = self.shading {
            s.shading = m;
        }
        if let Some(i) = self.interpolation {
            s.interpolation = i;
        }
        if let Some(c) = self.color_mode {
            s.color_mode = c;
        }
        if let Some(k) = self.sampler {
            s.sampler = k;
        }
        if let Some(f) = self.pixel_filter {
            s.pixel_filter = f;
        }
        if let Some(t) = self.trace_schedule {
            s.trace_schedule = t;
        }
        if let Some(c) = sample_clamp {
            s.sample_clamp = Some(c);
        }
        if let Some(t) = self.tonemap {
            s.tonemap = t;
        }
        if let Some(e) = exposure {
            s.exposure = e;
        }
        if let Some(n) = spp {
            s.spp = n;
        }
        if let Some(seed) = self.seed {
            s.seed = seed;
        }
        if let Some(d) = max_depth {
            s.max_depth = d;
        }
        if let Some(m) = self.msaa {
            s.msaa = m;
        }
        s.cull_backfaces |= self.cull_backfaces;
        s.raster_shadows |= self.raster_shadows;
        s.sample_shading |= self.sample_shading;
        if let Some(c) = self.convention {
            scene.convention = c;
        }
        (scene.camera.width, scene.camera.height) = size;
        Ok(())
    }
}
