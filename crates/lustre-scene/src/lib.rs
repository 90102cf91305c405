//! # lustre-scene
//!
//! The scene file format (TOML) and the geometry it can name. Only this crate knows file
//! syntax; everything downstream reads the built [`lustre_core::scene::Scene`].
//!
//! Key design decision: *parse raw with spans, then resolve*. The first stage (`raw`)
//! deserialises the file into structures that keep the byte span of every value and reject
//! unknown fields; the second (`resolve`) checks meaning (ranges, NaN, references, model
//! parameters against each model's published list) and builds meshes, materials and lights.
//! Because every value still carries its span, every error reads
//! `scene.toml:12:9: material "red" field "ks": 1.5 is out of range [0, 1]`.
//!
//! The format is documented in `FORMAT.md` next to this crate's `Cargo.toml`.

// `!(x > 0.0)` is deliberate: it is true for NaN too, which is what a loader must refuse.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod animation;
pub mod error;
pub mod exact_normals;
pub mod formats;
pub mod hint;
pub mod limits;
pub mod mtl_maps;
pub mod normals;
pub mod obj;
mod obj_lines;
mod raw;
mod resolve;
pub mod shapes;
pub mod tangents;
pub mod teapot;
pub mod transform;

pub use error::SceneError;
pub use limits::{MAX_PIXELS, MAX_RESOLUTION};

use std::path::Path;

/// A loaded scene with the loader's warnings.
#[derive(Debug, Clone)]
pub struct LoadedScene {
    pub scene: lustre_core::scene::Scene,
    /// Things worth saying that do not stop the load (Phong's ka + kd + ks > 1, a
    /// non-physical falloff in a radiometric scene, dropped degenerate triangles), each
    /// prefixed by `file:line:column:` and the material, light or object it is about.
    pub warnings: Vec<String>,
    /// The file path, or `example:NAME` for a built-in scene.
    pub source: String,
}

/// Load a scene file; relative paths inside it (OBJ files) are relative to its folder.
/// A `.gltf`, `.glb` or `.xml` (Mitsuba 3) file is imported first (see [`formats`]).
pub fn load_file(path: &Path) -> Result<LoadedScene, SceneError> {
    let name = path.display().to_string();
    if formats::is_foreign_scene(path) {
        let imported = formats::import_file(path).map_err(|message| SceneError::Import {
            file: name.clone(),
            message: if message.starts_with(&name) {
                message
            } else {
                format!("{name}: {message}")
            },
        })?;
        return load_imported(&imported, &name, path.parent().unwrap_or(Path::new(".")));
    }
    let text = lustre_core::io::read_text_bounded(path, lustre_core::io::MAX_SCENE_FILE_BYTES)
        .map_err(|e| SceneError::Read {
            file: name.clone(),
            reason: e.reason,
        })?;
    let base = path.parent().unwrap_or(Path::new("."));
    load_str(&text, &name, base)
}

/// Load a scene from text. `source_name` names it in messages; `base_dir` anchors the
/// relative paths the scene mentions.
pub fn load_str(text: &str, source_name: &str, base_dir: &Path) -> Result<LoadedScene, SceneError> {
    let resolved = resolve::load(text, source_name, base_dir)?;
    Ok(LoadedScene {
        scene: resolved.scene,
        warnings: resolved.warnings,
        source: source_name.to_string(),
    })
}

/// Build an imported scene. An error in the scene text it was turned into names the
/// source file and the line of that text (which `lustre convert` writes out).
pub fn load_imported(
    imported: &formats::scene_text::Imported,
    source_name: &str,
    base_dir: &Path,
) -> Result<LoadedScene, SceneError> {
    let converted = format!("{source_name} (as converted to a Lustre scene)");
    let resolved = resolve::load_with(
        &imported.toml,
        &converted,
        base_dir,
        &imported.provided(),
        &imported.provided_images(),
    )?;
    let mut warnings = imported.warnings.clone();
    warnings.extend(resolved.warnings);
    Ok(LoadedScene {
        scene: resolved.scene,
        warnings,
        source: source_name.to_string(),
    })
}

/// A built-in example scene.
#[derive(Debug, Clone, Copy)]
pub struct Example {
    pub name: &'static str,
    pub description: &'static str,
    /// The scene file, as shipped in the project's `examples/` folder.
    pub toml: &'static str,
}

macro_rules! example {
    ($name:literal, $description:literal) => {
        Example {
            name: $name,
            description: $description,
            toml: include_str!(concat!("../../../examples/", $name, ".toml")),
        }
    };
}

static EXAMPLES: &[Example] = &[
    example!(
        "default",
        "Phong-shaded Utah teapot between two spheres on a floor (the default scene)"
    ),
    example!(
        "teapot_flat",
        "The Utah teapot, flat shading: one normal and one intensity per polygon"
    ),
    example!(
        "teapot_gouraud",
        "The Utah teapot, Gouraud shading: lighting at the vertices, intensities interpolated"
    ),
    example!(
        "teapot_phong",
        "The Utah teapot, Phong shading: normals interpolated, lighting per pixel"
    ),
    example!(
        "goblet",
        "Phong's goblet: a surface of revolution from a 2D profile"
    ),
    example!(
        "sphere_grid_exponent",
        "Grid of Phong spheres: specular exponent n across, ambient ka down"
    ),
    example!(
        "lights",
        "One scene lit by a directional, a point and a spot light"
    ),
    example!(
        "cornell_box",
        "The Cornell box (measured geometry) lit by a point light under the ceiling"
    ),
    example!(
        "cornell_box_area",
        "The Cornell box under its area light: --renderer direct (direct only) or path (with indirect light)"
    ),
    example!(
        "cornell_box_measured",
        "The Cornell box in its measured spectral reflectances and light spectrum, path traced in spectral mode"
    ),
    example!(
        "measured_metals",
        "Copper, gold, silver, aluminium from measured n, k beside Schlick RGB versions (spectral)"
    ),
    example!(
        "htsg_aluminium",
        "HTSG 1991 beside Cook-Torrance on the lecture's aluminium: plates at grazing angles become mirrors (ray tracer)"
    ),
    example!(
        "copper_roughness",
        "Cook-Torrance copper-coloured spheres over a roughness sweep (m = 0.05 to 0.5)"
    ),
    example!(
        "brushed_steel_teapot",
        "A brushed stainless-steel teapot: Ward's anisotropic model"
    ),
    example!(
        "plastic_spheres",
        "Plastic: a clear coat over coloured bodies; the highlight keeps the light's colour"
    ),
    example!(
        "oren_nayar_vs_lambert",
        "Retro-reflection: Oren-Nayar beside Lambert, lit from behind the camera"
    ),
    example!(
        "model_row",
        "One sphere per reflection model under the same lights"
    ),
    example!(
        "subsurface_marble",
        "A marble teapot lit from behind: Jensen's dipole, light through the handle and spout (ray tracer)"
    ),
    example!(
        "subsurface_marble_lambert",
        "The teapot of subsurface_marble with a Lambertian surface of the same R_d: no light comes through"
    ),
    example!(
        "subsurface_materials",
        "Marble, skim milk, whole milk, skin 1 and ketchup teapots lit from behind (Jensen et al. 2001)"
    ),
    example!(
        "teapot_turntable",
        "Animated: the teapot on a turntable, 36 frames (--frames 0..36 --compare-shading flat,gouraud,phong)"
    ),
    example!(
        "cornell_box_flythrough",
        "Animated: a smooth camera path into the Cornell box and out, 96 frames"
    ),
    example!(
        "copper_light_orbit",
        "Animated: a point light orbiting three Cook-Torrance copper spheres, 48 frames"
    ),
    example!(
        "exact_normals",
        "Coarse spheres and teapots shaded with averaged and with exact-surface normals"
    ),
    example!(
        "studio_showcase",
        "Six materials under the generated photo studio environment (path traced)"
    ),
    example!(
        "sky_showcase",
        "The same materials outdoors under the Preetham sky with a low sun (path traced)"
    ),
    example!(
        "glass_cornell",
        "A BK7 glass sphere and a glass of water in the Cornell box: caustics and refraction (path tracer)"
    ),
    example!(
        "frosted_glass",
        "Smooth, lightly and heavily frosted glass panes in front of light stripes (path tracer)"
    ),
    example!(
        "bench_spheres",
        "Benchmark: 10 x 10 UV spheres of 140 x 70 segments (1.96 M triangles) at 1920 x 1080"
    ),
    example!(
        "bricks",
        "Bricks with colour, roughness and bump maps under a grazing sun and the studio: bumped (left) and flat (right)"
    ),
];

/// Every built-in example, in the order `lustre scenes` lists them.
pub fn examples() -> &'static [Example] {
    EXAMPLES
}

/// The built-in example with this name.
pub fn example(name: &str) -> Option<&'static Example> {
    EXAMPLES.iter().find(|e| e.name == name)
}

impl Example {
    /// Load the example. Built-ins reach data through `data:` paths; the few that read
    /// files beside them (the brick example's textures) find them in the source tree's
    /// `examples/` folder when it exists, else relative to the working directory.
    pub fn load(&self) -> Result<LoadedScene, SceneError> {
        load_str(
            self.toml,
            &format!("example:{}", self.name),
            Example::base_dir(),
        )
    }

    /// The folder the examples' own files (the brick textures) are read from: the source
    /// tree's `examples/` folder when it exists, else the working directory.
    pub fn base_dir() -> &'static Path {
        let shipped = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples"));
        if shipped.is_dir() {
            shipped
        } else {
            Path::new(".")
        }
    }
}

/// The built-in default scene (the `default` example).
pub fn default_scene() -> LoadedScene {
    example("default")
        .expect("the default example exists")
        .load()
        .expect("the default example is valid (a test checks it)")
}

/// Warnings that depend on how the scene will be rendered, for a caller that has applied
/// its overrides (the CLI's `--renderer`), so they read the same whether the scene file or
/// a flag chose the renderer: the raster renderer draws no subsurface diffusion, and
/// materials made only of Dirac (mirror) lobes are black under the lecture's lights in it —
/// by physics, not by a bug — so say so instead of rendering a silently black object. (Area
/// lights need no warning: the raster samples them, see docs/raster.md.)
pub fn render_warnings(scene: &lustre_core::scene::Scene) -> Vec<String> {
    use lustre_core::scene::Renderer;
    let mut out = Vec::new();
    let raster = scene.settings.renderer == Renderer::Raster;
    for (i, m) in scene.materials.iter().enumerate() {
        let used = scene.objects.iter().any(|o| o.material == i);
        if used && raster && m.subsurface.is_some() {
            out.push(format!(
                "material \"{}\" scatters light beneath its surface (subsurface): the raster \
                 renderer draws only its surface lobes and the single-scattering term, not the \
                 diffusion through the object; render with --renderer direct or path",
                m.name
            ));
        }
        if used && raster && m.transmits() {
            out.push(format!(
                "material \"{}\" lets light through (a dielectric): the raster renderer draws \
                 only its reflection of the lecture lights, as an opaque surface, with neither \
                 refraction nor what lies behind it (a smooth one shows black apart from the \
                 ambient term); render with --renderer path (or direct) to see through it",
                m.name
            ));
            continue;
        }
        if used && raster && m.is_purely_specular() {
            out.push(format!(
                "material \"{}\" has only mirror (delta) lobes: point, spot and directional \
                 lights reflect from it in one direction only, so the raster renderer shows it \
                 black apart from the ambient term. Give it roughness, or render with \
                 --renderer direct or path to see what it reflects",
                m.name
            ));
        }
    }
    out
}
