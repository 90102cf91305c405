//! The preview: a tiny scene (one sample object, a key light from the dragged direction, an
//! optional backlight) rendered by `lustre-raster`, and the polar lobe of the material.
//!
//! The sample object is a built-in shape (sphere, cube, cylinder, Utah teapot) or any object
//! of a known scene (see [`crate::scenes`]), fitted to the same framing. Previews are
//! rendered with [`lustre_raster::render_cancellable`], so the server can stop one that a
//! newer request for the same slot has made useless.

use crate::params::{self, BadRequest};
use crate::scenes::{SampleMesh, Scenes};
use lustre_core::brdf::{Brdf, EvalContext};
use lustre_core::camera::Camera;
use lustre_core::film::Film;
use lustre_core::light::{Falloff, Light, LightKind};
use lustre_core::material::Material;
use lustre_core::math::{Mat4, Vec3};
use lustre_core::mesh::{Object, TriangleMesh};
use lustre_core::scene::{RenderSettings, Scene, ShadingMode, ToneMap};
use lustre_core::shading::Convention;
use lustre_core::spectrum::Rgb;
use serde::Deserialize;
use serde_json::{json, Map, Value};
use std::sync::atomic::AtomicBool;
use std::sync::{Arc, OnceLock};

/// Smallest and largest preview side, pixels.
pub const MIN_SIZE: u32 = 16;
pub const MAX_SIZE: u32 = 512;

/// The built-in sample shapes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Shape {
    #[default]
    Sphere,
    Cube,
    Cylinder,
    Teapot,
}

impl Shape {
    pub const ALL: [Shape; 4] = [Shape::Sphere, Shape::Cube, Shape::Cylinder, Shape::Teapot];

    pub fn name(self) -> &'static str {
        match self {
            Shape::Sphere => "sphere",
            Shape::Cube => "cube",
            Shape::Cylinder => "cylinder",
            Shape::Teapot => "teapot",
        }
    }
}

/// What a slot shows its material on: a built-in shape or an object of a scene.
#[derive(Clone)]
pub enum SampleShape {
    Builtin(Shape),
    Mesh(Arc<SampleMesh>),
}

impl std::fmt::Debug for SampleShape {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SampleShape::Builtin(s) => write!(f, "{}", s.name()),
            SampleShape::Mesh(m) => write!(f, "mesh of {} triangles", m.mesh.triangle_count()),
        }
    }
}

impl SampleShape {
    fn sample(&self) -> &SampleMesh {
        match self {
            SampleShape::Builtin(s) => sample(*s),
            SampleShape::Mesh(m) => m,
        }
    }
}

/// The request's `shape`: `"sphere"`, `"cube"`, `"cylinder"`, `"teapot"`, or
/// `{"scene": NAME, "object": NAME}` for an object of a known scene.
fn parse_shape(v: &Value, scenes: &Scenes) -> Result<SampleShape, BadRequest> {
    let names = || {
        Shape::ALL
            .iter()
            .map(|s| s.name())
            .collect::<Vec<_>>()
            .join(", ")
    };
    match v {
        Value::String(name) => Shape::ALL
            .into_iter()
            .find(|s| s.name() == name)
            .map(SampleShape::Builtin)
            .ok_or_else(|| {
                BadRequest::new(format!(
                    "shape: '{name}' is not one of {}, or {{\"scene\": ..., \"object\": ...}}",
                    names()
                ))
            }),
        Value::Object(o) => {
            let field = |k: &str| o.get(k).and_then(Value::as_str);
            match (field("scene"), field("object"), o.len()) {
                (Some(scene), Some(object), 2) => {
                    Ok(SampleShape::Mesh(scenes.mesh(scene, object)?))
                }
                _ => Err(BadRequest::new(
                    "shape: a scene mesh is {\"scene\": NAME, \"object\": NAME} (both strings, nothing else)",
                )),
            }
        }
        _ => Err(BadRequest::new(format!(
            "shape: expected one of {} or {{\"scene\": ..., \"object\": ...}}",
            names()
        ))),
    }
}

fn default_shape() -> Value {
    Value::String("sphere".into())
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Background {
    #[default]
    Black,
    Checker,
}

fn default_size() -> u32 {
    96
}
fn default_shading() -> String {
    "phong".into()
}
fn default_convention() -> String {
    "classic".into()
}
fn default_light() -> [f32; 3] {
    [-0.5, 0.55, 0.67]
}
fn default_view() -> String {
    "preview".into()
}
fn default_environment() -> String {
    "studio".into()
}

/// What the editor may light the sample with: a built-in environment, or its own lights.
pub const ENVIRONMENT_CHOICES: [&str; 3] = ["studio", "sky", "lights"];

/// `POST /api/preview`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PreviewRequest {
    /// Which sample slot the preview is for; with `view` it names the generation counter.
    #[serde(default)]
    pub slot: u32,
    /// Which picture of the slot ("preview", "thumb", "compare", "wipe-a", "wipe-b"): each
    /// has its own counter.
    #[serde(default = "default_view")]
    pub view: String,
    /// Increases with every change the page makes; a request older than the newest one seen
    /// for its slot and view is answered 409 without rendering (or its image is dropped).
    #[serde(default)]
    pub generation: u64,
    pub model: String,
    #[serde(default)]
    pub params: Map<String, Value>,
    /// `"sphere"` (default), `"cube"`, `"cylinder"`, `"teapot"`, or `{"scene", "object"}`.
    #[serde(default = "default_shape")]
    pub shape: Value,
    #[serde(default = "default_size")]
    pub size: u32,
    #[serde(default = "default_shading")]
    pub shading: String,
    #[serde(default = "default_convention")]
    pub convention: String,
    #[serde(default)]
    pub background: Background,
    /// Direction toward the key light in camera space: x right, y up, z toward the viewer.
    #[serde(default = "default_light")]
    pub light: [f32; 3],
    #[serde(default)]
    pub backlight: bool,
    /// `"studio"` (default) or `"sky"`: lit by that built-in environment through the
    /// raster's image-based lighting; `"lights"`: by the key, fill and back lights.
    #[serde(default = "default_environment")]
    pub environment: String,
    /// Turn of the environment about the vertical axis, degrees (the preview's drag).
    #[serde(default)]
    pub environment_rotation: f32,
    /// `"rgb"` (default) or `"spectral"`: the raster's colour mode.
    #[serde(default)]
    pub color_mode: ColorModeName,
    /// A first image while a slider moves: under an environment the material's split-sum
    /// response is fitted with a quarter of the samples (`Quadrature::Preview`), and the
    /// refined image that follows (without `quick`) fits it fully.
    #[serde(default)]
    pub quick: bool,
}

/// The colour mode a preview is rendered in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum ColorModeName {
    #[default]
    Rgb,
    Spectral,
}

/// The preview's look: everything but the material.
#[derive(Clone, Debug)]
pub struct Stage {
    pub shape: SampleShape,
    pub size: u32,
    pub shading: ShadingMode,
    pub convention: Convention,
    pub background: Background,
    pub light: Vec3,
    pub backlight: bool,
    /// A built-in environment's name, or None for the lights.
    pub environment: Option<&'static str>,
    /// Radians about the vertical axis.
    pub environment_rotation: f32,
    pub color_mode: lustre_core::spectrum::ColorMode,
    /// How finely the environment's responses are fitted ([`PreviewRequest::quick`]).
    pub environment_fit: lustre_core::ibl::split_sum::Quadrature,
}

impl PreviewRequest {
    /// Check everything the request says except the generation; build the material. Scene
    /// meshes are looked up in `scenes`.
    pub fn resolve(&self, scenes: &Scenes) -> Result<(Stage, Material), BadRequest> {
        self.resolve_with(scenes, &crate::textures::TextureFolder::default())
    }

    /// [`Self::resolve`], with texture images read from `textures`.
    pub fn resolve_with(
        &self,
        scenes: &Scenes,
        textures: &crate::textures::TextureFolder,
    ) -> Result<(Stage, Material), BadRequest> {
        if !(MIN_SIZE..=MAX_SIZE).contains(&self.size) {
            return Err(BadRequest {
                message: format!(
                    "size: {} is out of range [{MIN_SIZE}, {MAX_SIZE}] pixels",
                    self.size
                ),
                param: Some("size".into()),
                range: Some((MIN_SIZE as f64, MAX_SIZE as f64)),
            });
        }
        let shading = ShadingMode::parse(&self.shading).ok_or_else(|| {
            BadRequest::new(format!(
                "shading: '{}' is not one of flat, gouraud, phong",
                self.shading
            ))
        })?;
        let convention = Convention::parse(&self.convention).ok_or_else(|| {
            BadRequest::new(format!(
                "convention: '{}' is not one of classic, radiometric",
                self.convention
            ))
        })?;
        let l = Vec3::from_array(self.light);
        if !l.is_finite() || l.length() < 1e-6 || l.length() > 1e3 {
            return Err(BadRequest::new(
                "light: must be a finite, non-zero direction [x, y, z]",
            ));
        }
        let environment = match ENVIRONMENT_CHOICES.iter().find(|c| **c == self.environment) {
            Some(&"lights") => None,
            Some(c) => Some(*c),
            None => {
                return Err(BadRequest::new(format!(
                    "environment: '{}' is not one of {}",
                    self.environment,
                    ENVIRONMENT_CHOICES.join(", ")
                )))
            }
        };
        if !self.environment_rotation.is_finite() || self.environment_rotation.abs() > 1e6 {
            return Err(BadRequest::new(
                "environment_rotation: must be a finite angle in degrees",
            ));
        }
        if self.view.len() > 32 {
            return Err(BadRequest::new("view: at most 32 characters"));
        }
        let (material, _) = textures.material("preview", &self.model, &self.params)?;
        let shape = parse_shape(&self.shape, scenes)?;
        Ok((
            Stage {
                shape,
                size: self.size,
                shading,
                convention,
                background: self.background,
                light: l.normalize(),
                backlight: self.backlight,
                environment,
                environment_rotation: self.environment_rotation.rem_euclid(360.0).to_radians(),
                color_mode: match self.color_mode {
                    ColorModeName::Rgb => lustre_core::spectrum::ColorMode::Rgb,
                    ColorModeName::Spectral => lustre_core::spectrum::ColorMode::Spectral,
                },
                environment_fit: if self.quick {
                    lustre_core::ibl::split_sum::Quadrature::Preview
                } else {
                    lustre_core::ibl::split_sum::Quadrature::Full
                },
            },
            material,
        ))
    }
}

/// The sample objects, built once and scaled to fit the unit sphere at the origin (z up).
fn sample(shape: Shape) -> &'static SampleMesh {
    static MESHES: OnceLock<Vec<SampleMesh>> = OnceLock::new();
    let all = MESHES.get_or_init(|| {
        use lustre_scene::shapes;
        let fit = |mesh: TriangleMesh, rotate_deg: f32, radius: f32| {
            let s = SampleMesh::fit(Arc::new(mesh), Mat4::IDENTITY, radius);
            SampleMesh {
                transform: Mat4::from_rotation_z(rotate_deg.to_radians()) * s.transform,
                ..s
            }
        };
        vec![
            fit(shapes::uv_sphere(1.0, 72, 36), 0.0, 1.0),
            fit(shapes::cuboid(Vec3::splat(1.0)), 35.0, 1.05),
            fit(shapes::cylinder(1.0, 1.6, 64, true), 0.0, 1.05),
            fit(lustre_scene::teapot::teapot(10), 0.0, 1.08),
        ]
    });
    &all[shape as usize]
}

/// The preview camera: a little above the equator, looking at the origin, z up.
pub fn camera(width: u32, height: u32) -> Camera {
    Camera {
        eye: Vec3::new(0.0, -4.6, 1.35),
        look_at: Vec3::ZERO,
        up: Vec3::Z,
        fov_y: 29f32.to_radians(),
        width,
        height,
        near: 0.5,
        far: 50.0,
        projection: lustre_core::camera::Projection::Perspective,
    }
}

/// Camera-space direction (x right, y up, z toward the viewer) to world space.
fn camera_to_world(cam: &Camera, d: Vec3) -> Vec3 {
    let forward = (cam.look_at - cam.eye).normalize();
    let right = forward.cross(cam.up).normalize();
    let up = right.cross(forward);
    (right * d.x + up * d.y - forward * d.z).normalize()
}

/// Marks pixels no surface covers, so the checker can be drawn behind the object afterwards
/// (shaded values are sanitised to >= 0, so a negative value is never a surface).
const UNCOVERED: [f32; 3] = [-1.0, -1.0, -1.0];

/// The environments' brightness in the preview: the studio's soft boxes give the normals
/// that face them about twice the average irradiance, which would clip a white Lambertian
/// sample under the display's clamp; 0.6 keeps it below 1 nearly everywhere.
const PREVIEW_ENVIRONMENT_SCALE: f32 = 0.6;

/// A built-in environment, its map generated once per process and shared (by `Arc`) with
/// every preview, so the raster's image-based-lighting tables, kept per map, are made once.
fn builtin_environment(name: &str) -> Option<lustre_core::environment::Environment> {
    static BUILT: OnceLock<Vec<(&'static str, lustre_core::environment::Environment)>> =
        OnceLock::new();
    let all = BUILT.get_or_init(|| {
        ENVIRONMENT_CHOICES
            .iter()
            .filter_map(|n| Some((*n, lustre_core::environment::named(n)?)))
            .collect()
    });
    all.iter().find(|(n, _)| *n == name).map(|(_, e)| e.clone())
}

/// Build the preview scene around a material.
pub fn scene(stage: &Stage, material: Material) -> Scene {
    let cam = camera(stage.size, stage.size);
    let s = stage.shape.sample();
    let strength = match stage.convention {
        Convention::Classic => 1.0,
        // Irradiance pi W/m^2 makes a white Lambertian surface facing the light read 1.
        Convention::Radiometric => std::f32::consts::PI,
    };
    let to_key = camera_to_world(&cam, stage.light);
    let mut lights = vec![Light {
        name: "key".into(),
        kind: LightKind::Directional { direction: -to_key },
        color: Rgb([1.0, 0.98, 0.95]).into(),
        intensity: strength,
        falloff: Falloff::None,
    }];
    // A weak fill from near the camera, so that a metal's shape reads beside its highlight.
    let to_fill = camera_to_world(&cam, Vec3::new(0.35, -0.15, 1.0));
    lights.push(Light {
        name: "fill".into(),
        kind: LightKind::Directional {
            direction: -to_fill,
        },
        color: Rgb([0.9, 0.93, 1.0]).into(),
        intensity: 0.18 * strength,
        falloff: Falloff::None,
    });
    if stage.backlight {
        // A rim light from behind and above, on the side opposite the key.
        let side = if stage.light.x > 0.0 { -0.55 } else { 0.55 };
        let to_back = camera_to_world(&cam, Vec3::new(side, 0.45, -0.7));
        lights.push(Light {
            name: "back".into(),
            kind: LightKind::Directional {
                direction: -to_back,
            },
            color: Rgb([0.85, 0.9, 1.0]).into(),
            intensity: 0.8 * strength,
            falloff: Falloff::None,
        });
    }
    let ambient = match stage.convention {
        Convention::Classic => Rgb([1.0, 1.0, 1.0]),
        Convention::Radiometric => Rgb::BLACK,
    };
    // Under an environment the sample is lit by it alone (the raster's image-based
    // lighting, which also replaces the ambient term); the map's up is the preview's +z.
    let environment = stage.environment.and_then(|name| {
        let mut env = builtin_environment(name)?;
        env.orient(lustre_core::environment::Up::Z, stage.environment_rotation);
        // Hidden from the camera: the raster would draw it as the background, and the
        // preview's uncovered pixels must stay marked for the checker or black behind.
        env.visible_to_camera = false;
        // The classic convention multiplies light by pi; a 1/pi scale keeps a white
        // Lambertian reading about 1 in both conventions, as the lights' strengths do.
        env.scale *= PREVIEW_ENVIRONMENT_SCALE / strength;
        Some(env)
    });
    if environment.is_some() {
        lights.clear();
    }
    Scene {
        camera: cam,
        objects: vec![Object {
            name: "sample".into(),
            mesh: s.mesh.clone(),
            transform: s.transform,
            material: 0,
        }],
        materials: vec![material],
        lights,
        area_lights: Vec::new(),
        background: Rgb(UNCOVERED),
        environment,
        ambient: ambient.into(),
        convention: stage.convention,
        settings: RenderSettings {
            shading: stage.shading,
            color_mode: stage.color_mode,
            ..RenderSettings::default()
        },
    }
}

/// Render the preview; returns the film with the background drawn in, or
/// [`lustre_raster::Cancelled`] when `cancel` was raised before it was done.
pub fn render(
    stage: &Stage,
    material: Material,
    cancel: &AtomicBool,
) -> Result<Film, lustre_raster::Cancelled> {
    let scene = scene(stage, material);
    let opts = lustre_raster::RasterOptions {
        environment_fit: stage.environment_fit,
        ..Default::default()
    };
    let mut film = lustre_raster::render_cancellable(&scene, &opts, cancel)?;
    fill_background(&mut film, stage.background);
    Ok(film)
}

fn fill_background(film: &mut Film, bg: Background) {
    let cells = 8.0;
    let (w, h) = (film.width, film.height);
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            if film.pixels[i][0] >= 0.0 {
                continue;
            }
            film.pixels[i] = match bg {
                Background::Black => [0.0; 3],
                Background::Checker => {
                    let cx = (x as f32 * cells / w as f32) as u32;
                    let cy = (y as f32 * cells / h as f32) as u32;
                    if (cx + cy) & 1 == 0 {
                        [0.32, 0.32, 0.32]
                    } else {
                        [0.06, 0.06, 0.06]
                    }
                }
            };
        }
    }
}

/// Encode a film as an 8-bit sRGB PNG (fast compression: previews are small and short-lived).
pub fn png(film: &Film) -> Vec<u8> {
    png_with(film, 0.0, ToneMap::Clamp)
}

/// Encode with an exposure (stops) and a tone map.
pub fn png_with(film: &Film, exposure: f32, tonemap: ToneMap) -> Vec<u8> {
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    use image::ImageEncoder;
    let bytes = film.to_srgb8(exposure, tonemap);
    let mut out = Vec::with_capacity(bytes.len() / 2 + 256);
    PngEncoder::new_with_quality(&mut out, CompressionType::Fast, FilterType::Sub)
        .write_image(
            &bytes,
            film.width,
            film.height,
            image::ExtendedColorType::Rgb8,
        )
        .expect("encoding a PNG into memory does not fail");
    out
}

fn default_theta() -> f64 {
    45.0
}

/// `POST /api/lobe`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LobeRequest {
    pub model: String,
    #[serde(default)]
    pub params: Map<String, Value>,
    /// Angle of incidence, degrees in [0, 89].
    #[serde(default = "default_theta")]
    pub theta_i_deg: f64,
    #[serde(default)]
    pub slot: u32,
    #[serde(default)]
    pub generation: u64,
}

/// The polar lobe in the plane of incidence (light from the left, at -theta_i; the viewer
/// sweeps theta_o over [-90, 90]) and the directional albedo at theta_i and at normal
/// incidence.
pub fn lobe(req: &LobeRequest) -> Result<Value, BadRequest> {
    if !(req.theta_i_deg.is_finite() && (0.0..=89.0).contains(&req.theta_i_deg)) {
        return Err(BadRequest {
            message: format!(
                "theta_i_deg: {} is out of range [0, 89] degrees",
                req.theta_i_deg
            ),
            param: Some("theta_i_deg".into()),
            range: Some((0.0, 89.0)),
        });
    }
    let (material, warnings) = params::material("lobe", &req.model, &req.params)?;
    let ctx = EvalContext::RGB;
    let ti = (req.theta_i_deg as f32).to_radians();
    let steps = 180;
    let mut theta = Vec::with_capacity(steps + 1);
    let mut f_r = Vec::with_capacity(steps + 1);
    for k in 0..=steps {
        // Stop just short of grazing: some models are singular at 90 degrees.
        let deg = -89.5 + 179.0 * k as f64 / steps as f64;
        // The directions of `lustre plot polar`: light from the left, viewer swept.
        let (wi, wo) = lustre_analysis::plot::plane_directions(req.theta_i_deg, deg);
        let f = material.eval(wo, wi, &ctx).sanitized();
        theta.push(deg);
        f_r.push([f[0] as f64, f[1] as f64, f[2] as f64]);
    }
    let albedo = |w: Vec3| {
        let a = material.albedo(w, &ctx);
        [a[0] as f64, a[1] as f64, a[2] as f64]
    };
    Ok(json!({
        "theta_i_deg": req.theta_i_deg,
        "theta_o_deg": theta,
        "f_r": f_r,
        "albedo": albedo(Vec3::new(ti.sin(), 0.0, ti.cos())),
        "albedo_normal": albedo(Vec3::Z),
        "lobes": material.lobes().0,
        "warnings": warnings,
        "generation": req.generation,
    }))
}

#[cfg(test)]
mod environment_tests {
    use super::*;

    fn preview(extra: Value) -> Film {
        let mut body = json!({
            "model": "conductor",
            "params": {"material": "Au", "alpha": 0.0},
            "size": 48,
        });
        for (k, v) in extra.as_object().expect("object") {
            body[k] = v.clone();
        }
        let req: PreviewRequest = serde_json::from_value(body).expect("request");
        let (stage, material) = req
            .resolve(&Scenes::new(None).expect("scenes"))
            .expect("resolves");
        render(&stage, material, &AtomicBool::new(false)).expect("renders")
    }

    /// Mean linear RGB of the pixels the sample covers (the background is black).
    fn mean(film: &Film) -> [f32; 3] {
        let covered: Vec<&[f32; 3]> = film
            .pixels
            .iter()
            .filter(|p| p.iter().any(|c| *c > 0.0))
            .collect();
        let n = covered.len().max(1) as f32;
        [0, 1, 2].map(|c| covered.iter().map(|p| p[c]).sum::<f32>() / n)
    }

    #[test]
    fn a_smooth_gold_sphere_is_gold_under_the_studio_and_black_under_the_lights() {
        // A mirror reflects nothing of point or directional lights; under the default studio
        // it reflects the studio, tinted by gold's Fresnel (red above blue).
        let lit = mean(&preview(json!({})));
        assert!(lit[0] > 0.1 && lit[0] > 1.5 * lit[2], "{lit:?}");
        let dark = preview(json!({"environment": "lights"}));
        assert!(
            dark.pixels.iter().all(|p| p.iter().all(|c| *c < 1e-3)),
            "not black"
        );
    }

    #[test]
    fn turning_the_environment_changes_the_reflection() {
        let a = preview(json!({}));
        let b = preview(json!({"environment_rotation": 90.0}));
        assert_ne!(a.pixels, b.pixels);
        let c = preview(json!({"environment_rotation": 450.0}));
        assert_eq!(b.pixels, c.pixels, "angles are taken modulo 360");
    }

    #[test]
    fn an_unknown_environment_is_refused_by_name() {
        let req: PreviewRequest =
            serde_json::from_value(json!({"model": "lambert", "environment": "moon"}))
                .expect("parses");
        let err = req
            .resolve(&Scenes::new(None).expect("scenes"))
            .expect_err("refused");
        assert!(
            err.message.contains("environment") && err.message.contains("studio"),
            "{}",
            err.message
        );
    }
}
