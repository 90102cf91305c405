//! The loader's second stage: check the raw, spanned file and build the runtime [`Scene`].
//!
//! Every check names the table (`camera`, `material "red"`, `light "key"`, `object "cup"`),
//! the field and the place in the file. Nothing here panics on any input: numbers are checked
//! for NaN, infinity and range before they are used, and geometry limits keep a typo from
//! asking for billions of triangles.

//!
//! The work is split by table: [`materials`] (models and their parameter lists), [`lights`],
//! [`objects`] (shapes, normals, transforms) and [`obj_files`] (OBJ files); this file holds
//! the entry point, the camera and render settings, and the checks every table shares.

mod environment;
mod lights;
use lights::LightOut;
mod materials;
mod mtl_maps;
mod obj_files;
mod objects;
mod relief;
mod spectra;
mod texture;

use crate::error::{SceneError, SourceText};
use crate::raw::{RawCamera, RawObject, RawRender, RawScene, Vec3Raw};
use lustre_core::camera::Camera;
use lustre_core::material::Material;
use lustre_core::math::Vec3;
use lustre_core::mesh::{Object, TriangleMesh};
use lustre_core::scene::{
    Interpolation, PixelFilter, RenderSettings, Renderer, SamplerKind, Scene, ShadingMode, ToneMap,
    TraceSchedule,
};
use lustre_core::shading::Convention;
use lustre_core::spectrum::{ColorMode, FittedRgb, Rgb};
use std::collections::HashMap;
use std::ops::Range;
use std::path::Path;
use std::sync::Arc;
use toml::Spanned;

pub(crate) use crate::limits::MAX_SHAPE_TRIANGLES;
use crate::limits::{self, MAX_RESOLUTION};
/// Default crease angle for computed normals, degrees.
pub const DEFAULT_CREASE_DEG: f64 = 40.0;

type Result<T> = std::result::Result<T, SceneError>;

/// The built scene and the loader's warnings.
pub(crate) struct Resolved {
    pub scene: Scene,
    pub warnings: Vec<String>,
}

/// Parse `text` and build the scene. `base_dir` anchors relative file paths.
pub(crate) fn load(text: &str, source_name: &str, base_dir: &Path) -> Result<Resolved> {
    load_with(
        text,
        source_name,
        base_dir,
        &HashMap::new(),
        &HashMap::new(),
    )
}

/// [`load`] with mesh files and texture images held in memory (an imported glTF or
/// Mitsuba scene's), found by the path the scene text gives them before any file is
/// looked for.
pub(crate) fn load_with(
    text: &str,
    source_name: &str,
    base_dir: &Path,
    provided: &HashMap<String, crate::obj::ObjFile>,
    provided_images: &HashMap<String, Vec<u8>>,
) -> Result<Resolved> {
    let src = SourceText {
        name: source_name,
        text,
    };
    let raw: RawScene = toml::from_str(text).map_err(|e| {
        let span = e.span().unwrap_or(0..0);
        src.error(span.clone(), describe_toml_error(text, span, e.message()))
    })?;
    let mut r = Resolver {
        src,
        base_dir,
        warnings: Vec::new(),
        materials: Vec::new(),
        material_index: HashMap::new(),
        meshes: HashMap::new(),
        obj_files: HashMap::new(),
        provided,
        provided_images,
        texture_images: HashMap::new(),
        lobe_textures: None,
        relief_meshes: HashMap::new(),
    };
    r.scene(raw)
}

/// A TOML or serde message made to read like the loader's own: on one line, with the table
/// and the key it is about (found in the text before the span), and with Rust's type names
/// replaced by words.
fn describe_toml_error(text: &str, span: Range<usize>, message: &str) -> String {
    let message = message
        .trim()
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join(": ")
        .replace("expected i64", "expected an integer")
        .replace("expected f64", "expected a number")
        .replace("expected a boolean", "expected true or false")
        .replace('`', "\"");
    let mut start = span.start.min(text.len());
    while !text.is_char_boundary(start) {
        start -= 1;
    }
    let before = &text[..start];
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    // The key whose value the span starts at: `key = ` right before it on the same line.
    let prefix = before[line_start..].trim_end();
    let key = prefix.strip_suffix('=').map(|p| {
        let p = p.trim_end();
        let k = p
            .rsplit(|c: char| c.is_whitespace() || c == '{' || c == ',' || c == '[')
            .next()
            .unwrap_or("");
        k.trim_matches('"').to_string()
    });
    // The table: the last header line before the error's line (none when the error is in a
    // header line itself).
    let own_line = text[line_start..].lines().next().unwrap_or("").trim_start();
    let table = (!own_line.starts_with('['))
        .then(|| {
            before[..line_start]
                .lines()
                .rev()
                .map(str::trim)
                .find(|l| l.starts_with('['))
        })
        .flatten()
        .map(|l| l.split('#').next().unwrap_or(l).trim().to_string());
    match (table, key) {
        (Some(t), Some(k)) if !k.is_empty() => format!("{t} field \"{k}\": {message}"),
        (None, Some(k)) if !k.is_empty() => format!("field \"{k}\": {message}"),
        (Some(t), _) => format!("{t}: {message}"),
        _ => message,
    }
}

/// What a message is about: `camera`, `material "red"`, `object "cup"`.
#[derive(Clone)]
struct Ctx(String);

impl Ctx {
    /// `material "red"`, with a name from the file shown cut when it is very long.
    fn named(table: &str, name: &str) -> Ctx {
        Ctx(format!("{table} \"{}\"", limits::echo(name)))
    }

    fn field(&self, field: &str) -> String {
        format!("{} field \"{}\"", self.0, limits::echo(field))
    }
}

struct Resolver<'a> {
    src: SourceText<'a>,
    base_dir: &'a Path,
    warnings: Vec<String>,
    materials: Vec<Material>,
    material_index: HashMap<String, usize>,
    /// Generated meshes by a key of their parameters, so identical shapes share one mesh.
    meshes: HashMap<String, Arc<TriangleMesh>>,
    /// Loaded OBJ files by location and normal options.
    obj_files: HashMap<String, Arc<obj_files::LoadedObj>>,
    /// Mesh files held in memory, by the path the scene gives them.
    provided: &'a HashMap<String, crate::obj::ObjFile>,
    /// Texture images (PNG bytes) held in memory, by the path the scene gives them.
    provided_images: &'a HashMap<String, Vec<u8>>,
    /// Texture images by file and how they are read (resolve/texture.rs).
    texture_images: HashMap<texture::ImageKey, Arc<lustre_core::texture::mip::MipMap>>,
    /// The textured parameters of the lobe just resolved, for its material to collect.
    lobe_textures: Option<lustre_core::texture::material::TexturedLobe>,
    /// Meshes given MikkTSpace tangents for a normal or bump map, by the mesh they came
    /// from (resolve/relief.rs): source -> (source, with tangents); holding the source
    /// keeps its address from being reused while the map lives.
    relief_meshes: HashMap<usize, (Arc<TriangleMesh>, Arc<TriangleMesh>)>,
}

fn span_of<T>(v: &Spanned<T>) -> Range<usize> {
    v.span()
}

use crate::hint::did_you_mean;

fn quoted_list(items: &[&str]) -> String {
    items
        .iter()
        .map(|s| format!("\"{s}\""))
        .collect::<Vec<_>>()
        .join(", ")
}

impl Resolver<'_> {
    /// The one invalid-material policy (`Scene::invalid_material`): every object the table
    /// `raw` made has a material of the scene, or the file is refused here, at the table's
    /// `material` field (the table itself when it names none), so no renderer sees one.
    fn check_materials(
        &self,
        raw: &Spanned<RawObject>,
        index: usize,
        made: &[Object],
    ) -> Result<()> {
        let Some(bad) = made.iter().find(|o| o.material >= self.materials.len()) else {
            return Ok(());
        };
        let o = raw.get_ref();
        let name = o
            .name
            .as_ref()
            .map_or_else(|| format!("object {}", index + 1), |n| n.get_ref().clone());
        let span = o.material.as_ref().map_or_else(|| span_of(raw), span_of);
        Err(self.err(
            span,
            format!(
                "{}: material index {} names none of the scene's {} materials",
                Ctx::named("object", &name).field("material"),
                bad.material,
                self.materials.len()
            ),
        ))
    }

    fn err(&self, span: Range<usize>, message: impl Into<String>) -> SceneError {
        self.src.error(span, message)
    }

    fn field_err<T>(
        &self,
        ctx: &Ctx,
        field: &str,
        v: &Spanned<T>,
        msg: impl AsRef<str>,
    ) -> SceneError {
        self.err(
            span_of(v),
            format!("{}: {}", ctx.field(field), msg.as_ref()),
        )
    }

    fn warn(&mut self, span: Range<usize>, message: impl AsRef<str>) {
        let w = self.src.warning(span, message);
        self.warnings.push(w);
    }

    // ---- numbers --------------------------------------------------------------------

    fn finite(&self, ctx: &Ctx, field: &str, v: &Spanned<f64>) -> Result<f64> {
        let x = *v.get_ref();
        // Finite in f32 too: the renderers work in single precision.
        if x.is_finite() && (x as f32).is_finite() {
            Ok(x)
        } else {
            Err(self.field_err(ctx, field, v, format!("must be a finite number, got {x}")))
        }
    }

    fn positive(&self, ctx: &Ctx, field: &str, v: &Spanned<f64>) -> Result<f32> {
        let x = self.finite(ctx, field, v)?;
        if x > 0.0 {
            Ok(x as f32)
        } else {
            Err(self.field_err(ctx, field, v, format!("must be greater than 0, got {x}")))
        }
    }

    fn non_negative(&self, ctx: &Ctx, field: &str, v: &Spanned<f64>) -> Result<f32> {
        let x = self.finite(ctx, field, v)?;
        if x >= 0.0 {
            Ok(x as f32)
        } else {
            Err(self.field_err(ctx, field, v, format!("must not be negative, got {x}")))
        }
    }

    /// A number in the open interval (lo, hi).
    fn open_range(
        &self,
        ctx: &Ctx,
        field: &str,
        v: &Spanned<f64>,
        lo: f64,
        hi: f64,
    ) -> Result<f32> {
        let x = self.finite(ctx, field, v)?;
        if x > lo && x < hi {
            Ok(x as f32)
        } else {
            Err(self.field_err(ctx, field, v, format!("{x} is out of range ({lo}, {hi})")))
        }
    }

    fn int(&self, ctx: &Ctx, field: &str, v: &Spanned<i64>, lo: i64, hi: i64) -> Result<i64> {
        limits::int_in(*v.get_ref(), lo, hi).map_err(|m| self.field_err(ctx, field, v, m))
    }

    fn vec3(&self, ctx: &Ctx, field: &str, v: &Vec3Raw) -> Result<Vec3> {
        let a = v.get_ref();
        if a.iter().all(|x| x.is_finite() && (*x as f32).is_finite()) {
            Ok(Vec3::new(a[0] as f32, a[1] as f32, a[2] as f32))
        } else {
            Err(self.field_err(
                ctx,
                field,
                v,
                format!("every component must be a finite number, got {a:?}"),
            ))
        }
    }

    fn direction(&self, ctx: &Ctx, field: &str, v: &Vec3Raw) -> Result<Vec3> {
        let d = self.vec3(ctx, field, v)?;
        d.try_normalize()
            .ok_or_else(|| self.field_err(ctx, field, v, "must not be the zero vector"))
    }

    fn color(&self, ctx: &Ctx, field: &str, v: &Vec3Raw) -> Result<Rgb> {
        let c = self.vec3(ctx, field, v)?;
        if c.min_element() >= 0.0 {
            Ok(Rgb(c.to_array()))
        } else {
            Err(self.field_err(
                ctx,
                field,
                v,
                format!(
                    "colour channels must not be negative, got {:?}",
                    v.get_ref()
                ),
            ))
        }
    }

    fn choice<T>(
        &self,
        ctx: &Ctx,
        field: &str,
        v: &Spanned<String>,
        names: &[&str],
        parse: impl Fn(&str) -> Option<T>,
    ) -> Result<T> {
        parse(v.get_ref()).ok_or_else(|| {
            let hint = did_you_mean(v.get_ref(), names);
            self.field_err(
                ctx,
                field,
                v,
                format!(
                    "\"{}\" is not one of {}{hint}",
                    limits::echo(v.get_ref()),
                    quoted_list(names)
                ),
            )
        })
    }

    // ---- the scene ------------------------------------------------------------------

    fn scene(&mut self, raw: RawScene) -> Result<Resolved> {
        let camera = match &raw.camera {
            Some(c) => self.camera(c)?,
            None => return Err(self.err(0..0, "the scene has no [camera] table")),
        };
        let (settings, convention) = match &raw.render {
            Some(r) => self.render(r.get_ref())?,
            None => (RenderSettings::default(), Convention::Classic),
        };
        let top = Ctx("scene".into());
        let background = match &raw.background {
            Some(v) => self.color(&top, "background", v)?,
            None => Rgb::BLACK,
        };
        let ambient = match &raw.ambient {
            Some(v) => self.color(&top, "ambient", v)?.into(),
            None => FittedRgb::BLACK,
        };
        for m in &raw.material {
            self.material(m)?;
        }
        let mut lights = Vec::new();
        let mut area_lights = Vec::new();
        for (i, l) in raw.light.iter().enumerate() {
            match self.light(l, i, convention)? {
                LightOut::Classic(light) => lights.push(light),
                LightOut::Area(area) => area_lights.push(area),
            }
        }
        let mut objects = Vec::new();
        for (i, o) in raw.object.iter().enumerate() {
            let first = objects.len();
            self.object(o, i, &mut objects, &mut area_lights)?;
            self.check_materials(o, i, &objects[first..])?;
        }
        // Warnings that depend on the renderer (the raster ignores area lights) come from
        // `render_warnings`, after a caller's overrides: the CLI's --renderer may choose it.
        let environment = match &raw.environment {
            Some(e) => Some(self.environment(e)?),
            None => None,
        };
        if lights.is_empty() && area_lights.is_empty() && environment.is_none() {
            self.warnings
                .push(format!("{}: the scene has no lights", self.src.name));
        }
        let scene = Scene {
            camera,
            objects,
            materials: std::mem::take(&mut self.materials),
            lights,
            area_lights,
            background,
            environment,
            ambient,
            convention,
            settings,
        };
        Ok(Resolved {
            scene,
            warnings: std::mem::take(&mut self.warnings),
        })
    }

    fn camera(&self, raw: &Spanned<RawCamera>) -> Result<Camera> {
        let ctx = Ctx("camera".into());
        let c = raw.get_ref();
        let eye = self.vec3(&ctx, "eye", &c.eye)?;
        let look_at = self.vec3(&ctx, "look_at", &c.look_at)?;
        let up = match &c.up {
            Some(u) => self.vec3(&ctx, "up", u)?,
            None => Vec3::Y,
        };
        let view = look_at - eye;
        if !(view.length() > 0.0) {
            return Err(self.field_err(&ctx, "look_at", &c.look_at, "must differ from eye"));
        }
        let up_span = c.up.as_ref().map_or(span_of(raw), span_of);
        if !(up.length() > 0.0) {
            return Err(self.err(
                up_span,
                format!("{}: must not be the zero vector", ctx.field("up")),
            ));
        }
        if up.normalize().cross(view.normalize()).length() < 1e-4 {
            return Err(self.err(
                up_span,
                format!(
                    "{}: {:?} is parallel to the view direction (look_at - eye)",
                    ctx.field("up"),
                    up.to_array()
                ),
            ));
        }
        let fov = match &c.fov {
            Some(f) => self.open_range(&ctx, "fov", f, 0.0, 180.0)?,
            None => 45.0,
        };
        let width = match &c.width {
            Some(w) => self.int(&ctx, "width", w, 1, MAX_RESOLUTION)?,
            None => 640,
        };
        let height = match &c.height {
            Some(h) => self.int(&ctx, "height", h, 1, MAX_RESOLUTION)?,
            None => 480,
        };
        if let Err(message) = limits::image_size(width, height) {
            let span = c
                .height
                .as_ref()
                .or(c.width.as_ref())
                .map_or(span_of(raw), span_of);
            return Err(self.err(span, format!("camera: {message}")));
        }
        let near = match &c.near {
            Some(n) => self.positive(&ctx, "near", n)?,
            None => 0.1,
        };
        let far = match &c.far {
            Some(f) => self.positive(&ctx, "far", f)?,
            None => 1000.0,
        };
        if !(far > near) {
            let span = c
                .far
                .as_ref()
                .or(c.near.as_ref())
                .map_or(span_of(raw), span_of);
            return Err(self.err(
                span,
                format!("camera: near ({near}) must be less than far ({far})"),
            ));
        }
        let projection = self.projection(&ctx, raw)?;
        Ok(Camera {
            eye,
            look_at,
            up,
            fov_y: fov.to_radians(),
            width: width as u32,
            height: height as u32,
            near,
            far,
            projection,
        })
    }

    /// `projection` and its `view_height`: an orthographic camera needs the height and
    /// takes no `fov`; a perspective one takes no height.
    fn projection(
        &self,
        ctx: &Ctx,
        raw: &Spanned<RawCamera>,
    ) -> Result<lustre_core::camera::Projection> {
        use lustre_core::camera::Projection;
        let c = raw.get_ref();
        let orthographic = match &c.projection {
            None => false,
            Some(p) => match p.get_ref().as_str() {
                "perspective" => false,
                "orthographic" => true,
                other => {
                    return Err(self.field_err(
                        ctx,
                        "projection",
                        p,
                        format!(
                            "\"{}\" is not a projection; known: \"perspective\", \"orthographic\"",
                            crate::limits::echo(other)
                        ),
                    ))
                }
            },
        };
        match (orthographic, &c.view_height) {
            (false, None) => Ok(Projection::Perspective),
            (false, Some(h)) => Err(self.field_err(
                ctx,
                "view_height",
                h,
                "applies to an orthographic camera (projection = \"orthographic\")",
            )),
            (true, None) => Err(self.err(
                span_of(raw),
                format!(
                    "{}: an orthographic camera needs the film's height in world units",
                    ctx.field("view_height")
                ),
            )),
            (true, Some(h)) => {
                if let Some(f) = &c.fov {
                    return Err(self.field_err(
                        ctx,
                        "fov",
                        f,
                        "applies to a perspective camera; an orthographic one has a view_height",
                    ));
                }
                let height = self.positive(ctx, "view_height", h)?;
                Ok(Projection::Orthographic { height })
            }
        }
    }

    fn render(&self, r: &RawRender) -> Result<(RenderSettings, Convention)> {
        let ctx = Ctx("render".into());
        let mut s = RenderSettings::default();
        if let Some(v) = &r.renderer {
            s.renderer = self.choice(&ctx, "renderer", v, Renderer::NAMES, Renderer::parse)?;
        }
        if let Some(v) = &r.shading {
            s.shading = self.choice(&ctx, "shading", v, ShadingMode::NAMES, ShadingMode::parse)?;
        }
        if let Some(v) = &r.interpolation {
            s.interpolation = self.choice(
                &ctx,
                "interpolation",
                v,
                Interpolation::NAMES,
                Interpolation::parse,
            )?;
        }
        if let Some(v) = &r.cull_backfaces {
            s.cull_backfaces = *v.get_ref();
        }
        let convention = match &r.convention {
            Some(v) => self.choice(&ctx, "convention", v, Convention::NAMES, Convention::parse)?,
            None => Convention::Classic,
        };
        if let Some(v) = &r.color_mode {
            s.color_mode =
                self.choice(&ctx, "color_mode", v, ColorMode::NAMES, ColorMode::parse)?;
        }
        if let Some(v) = &r.exposure {
            s.exposure = limits::exposure(*v.get_ref())
                .map_err(|m| self.field_err(&ctx, "exposure", v, m))?;
        }
        if let Some(v) = &r.tonemap {
            s.tonemap = self.choice(&ctx, "tonemap", v, ToneMap::NAMES, ToneMap::parse)?;
        }
        if let Some(v) = &r.spp {
            s.spp = self.int(&ctx, "spp", v, 1, limits::MAX_SPP)? as u32;
        }
        if let Some(v) = &r.seed {
            s.seed = self.int(&ctx, "seed", v, 0, i64::MAX)? as u64;
        }
        if let Some(v) = &r.max_depth {
            s.max_depth = self.int(&ctx, "max_depth", v, 0, limits::MAX_DEPTH)? as u32;
        }
        if let Some(v) = &r.shadows {
            s.raster_shadows = *v.get_ref();
        }
        if let Some(v) = &r.msaa {
            let n = self.int(&ctx, "msaa", v, 1, 8)?;
            if !matches!(n, 1 | 4 | 8) {
                return Err(self.field_err(&ctx, "msaa", v, format!("{n} is not 1, 4 or 8")));
            }
            s.msaa = n as u32;
        }
        if let Some(v) = &r.sample_shading {
            s.sample_shading = *v.get_ref();
        }
        if let Some(v) = &r.sampler {
            s.sampler = self.choice(&ctx, "sampler", v, SamplerKind::NAMES, SamplerKind::parse)?;
        }
        if let Some(v) = &r.pixel_filter {
            s.pixel_filter = self.choice(
                &ctx,
                "pixel_filter",
                v,
                PixelFilter::NAMES,
                PixelFilter::parse,
            )?;
        }
        if let Some(v) = &r.trace_schedule {
            s.trace_schedule = self.choice(
                &ctx,
                "trace_schedule",
                v,
                TraceSchedule::NAMES,
                TraceSchedule::parse,
            )?;
        }
        if let Some(v) = &r.sample_clamp {
            s.sample_clamp = Some(
                limits::sample_clamp(*v.get_ref())
                    .map_err(|m| self.field_err(&ctx, "sample_clamp", v, m))?,
            );
        }
        Ok((s, convention))
    }
}

fn number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(f) => Some(*f),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}
