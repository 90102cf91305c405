//! Texture inputs in the editor: a textureable number or colour parameter may hold, instead
//! of its constant, a texture table in the scene syntax of docs/textures.md (`{"texture":
//! "checker", "a": ..., "b": ..., "scale": 8}`, `{"image": "wood.png"}`, nested `mix` and
//! `scale`), sent by the page as a JSON object.
//!
//! The editor owns no texture code: the textured parameters go through
//! `lustre_scene::load_str` as a one-material scene, exactly as a scene file's would, and the
//! resulting per-point lookups ([`MaterialTextures`]) drive the preview's raster render.
//!
//! Images come only from the library file's own folder: the page picks a name from
//! [`TextureFolder::images`] (regular PNG and OpenEXR files directly in that folder), and any
//! other name, a path included, is refused before anything is read.

use crate::params::{self, BadRequest};
use lustre_core::brdf::{ModelInfo, ParamKind};
use lustre_core::material::Material;
use lustre_core::texture::material::MaterialTextures;
use lustre_core::texture::TexPoint;
use serde_json::{Map, Value};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// Most images listed from the library's folder.
pub const MAX_IMAGES: usize = 256;
/// Textures nest (a mix of a checker and an image); the scene loader refuses deeper ones,
/// the editor refuses them before building TOML.
const MAX_DEPTH: usize = 8;
/// Textured parameter sets kept built (an image is decoded and its mip pyramid made once).
const CACHE: usize = 32;

/// True for a JSON value that is a texture table rather than a constant.
pub fn is_texture(v: &Value) -> bool {
    v.as_object()
        .is_some_and(|o| o.contains_key("texture") || o.contains_key("image"))
}

/// The parameters of the map that hold a plain value, not a texture: what the model is
/// built from before its textures are applied.
pub fn constants(params: &Map<String, Value>) -> Map<String, Value> {
    params
        .iter()
        .filter(|(_, v)| !is_texture(v))
        .map(|(k, v)| (k.clone(), v.clone()))
        .collect()
}

/// True when any parameter of the map holds a texture.
pub fn any_texture(params: &Map<String, Value>) -> bool {
    params.values().any(is_texture)
}

/// The folder the editor reads texture images from: the library file's.
#[derive(Default)]
pub struct TextureFolder {
    dir: Option<PathBuf>,
    /// Built lookups per (model, textured parameters as JSON).
    cache: Mutex<HashMap<String, Arc<MaterialTextures>>>,
}

impl TextureFolder {
    /// The folder of this library file (none without a library: then only patterns).
    pub fn for_library(library: Option<&Path>) -> TextureFolder {
        let dir = library.map(|l| match l.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        });
        TextureFolder {
            dir,
            cache: Mutex::new(HashMap::new()),
        }
    }

    pub fn dir(&self) -> Option<&Path> {
        self.dir.as_deref()
    }

    /// The PNG and OpenEXR files directly in the folder (regular files, not links), sorted.
    pub fn images(&self) -> Vec<String> {
        let Some(dir) = &self.dir else {
            return Vec::new();
        };
        let Ok(entries) = std::fs::read_dir(dir) else {
            return Vec::new();
        };
        let mut names: Vec<String> = entries
            .filter_map(|e| {
                let e = e.ok()?;
                let name = e.file_name().into_string().ok()?;
                let lower = name.to_ascii_lowercase();
                let image = lower.ends_with(".png") || lower.ends_with(".exr");
                let plain = !name.starts_with('.') && !name.chars().any(char::is_control);
                (image && plain && e.file_type().ok()?.is_file()).then_some(name)
            })
            .collect();
        names.sort();
        names.truncate(MAX_IMAGES);
        names
    }

    /// Check every image a texture names against [`Self::images`].
    fn check_images(&self, param: &str, v: &Value) -> Result<(), BadRequest> {
        let mut named = Vec::new();
        walk(v, 0, &mut named).map_err(|m| bad_param(param, m))?;
        if named.is_empty() {
            return Ok(());
        }
        let listed = self.images();
        for n in named {
            if !listed.contains(&n) {
                let offer = if self.dir.is_none() {
                    "the editor was started without a library, so no images are offered".into()
                } else if listed.is_empty() {
                    "the library's folder holds no PNG or OpenEXR file".into()
                } else {
                    format!("the library's folder offers: {}", listed.join(", "))
                };
                return Err(bad_param(
                    param,
                    format!("image {n:?} is not an image of the library's folder ({offer})"),
                ));
            }
        }
        Ok(())
    }

    /// The one-lobe material of `key` with `params`, textures included; without a texture,
    /// [`params::material`]. Warnings are the model's and the texture loader's (a texture
    /// clamped to its parameter's range).
    pub fn material(
        &self,
        name: &str,
        key: &str,
        given: &Map<String, Value>,
    ) -> Result<(Material, Vec<String>), BadRequest> {
        if !any_texture(given) {
            return params::material(name, key, given);
        }
        let info = params::model(key)?;
        let (constants, textured) = split(info, given)?;
        for (p, v) in &textured {
            self.check_images(p, v)?;
        }
        let lookups = self.lookups(info, &textured)?;
        let (mut material, warnings) = params::material(name, key, &constants)?;
        let set = params::from_json(info, &constants)?;
        let mut lookups = (*lookups).clone();
        for lobe in &mut lookups.lobes {
            lobe.base = set.clone();
        }
        let lookups = Arc::new(lookups);
        // The load-time model, as the scene loader makes it: textures read at UV (0.5, 0.5).
        let centre = MaterialTextures::at(
            &lookups,
            &material,
            &TexPoint::at(lustre_core::math::Vec2::splat(0.5)),
        );
        material.lobes = centre.lobes;
        material.lobes[0].model = info.key.into();
        material.textures = Some(lookups);
        Ok((material, warnings))
    }

    /// The parameters with every texture replaced by its value at UV (0.5, 0.5): what the
    /// reflectance views (one point of the surface) evaluate.
    pub fn at_centre(
        &self,
        key: &str,
        given: &Map<String, Value>,
    ) -> Result<Map<String, Value>, BadRequest> {
        if !any_texture(given) {
            return Ok(given.clone());
        }
        let info = params::model(key)?;
        let (mut constants, textured) = split(info, given)?;
        for (p, v) in &textured {
            self.check_images(p, v)?;
        }
        let lookups = self.lookups(info, &textured)?;
        let point = TexPoint::at(lustre_core::math::Vec2::splat(0.5));
        for lobe in &lookups.lobes {
            for tp in &lobe.params {
                let v = tp.texture.eval(&point);
                let json = match tp.kind {
                    ParamKind::Color { .. } => serde_json::json!(v),
                    _ => serde_json::json!(v[0]),
                };
                constants.insert(tp.name.clone(), json);
            }
        }
        Ok(constants)
    }

    /// The textured parameters' lookups, built by the scene loader (cached).
    fn lookups(
        &self,
        info: &ModelInfo,
        textured: &Map<String, Value>,
    ) -> Result<Arc<MaterialTextures>, BadRequest> {
        let key = format!("{}\n{}", info.key, Value::Object(textured.clone()));
        if let Some(hit) = self.cache_lock().get(&key) {
            return Ok(hit.clone());
        }
        let mut mat = toml::Table::new();
        mat.insert("name".into(), toml::Value::String("editor".into()));
        mat.insert("model".into(), toml::Value::String(info.key.into()));
        for (k, v) in textured {
            mat.insert(k.clone(), json_to_toml(v).map_err(|m| bad_param(k, m))?);
        }
        // The loader wants a camera; it is never rendered.
        let mut scene: toml::Table =
            "[camera]\neye = [0.0, 0.0, 1.0]\nlook_at = [0.0, 0.0, 0.0]\nwidth = 16\nheight = 16\n"
                .parse()
                .expect("a fixed camera table parses");
        scene.insert(
            "material".into(),
            toml::Value::Array(vec![toml::Value::Table(mat)]),
        );
        let text = toml::to_string(&scene)
            .map_err(|e| BadRequest::new(format!("cannot write the texture: {e}")))?;
        let base = self.dir.clone().unwrap_or_else(|| PathBuf::from("."));
        let loaded = lustre_scene::load_str(&text, "texture", &base)
            .map_err(|e| BadRequest::new(format!("texture: {e}")))?;
        let textures = loaded
            .scene
            .materials
            .iter()
            .find(|m| m.name == "editor")
            .and_then(|m| m.textures.clone())
            .ok_or_else(|| BadRequest::new("texture: the material has no textured parameter"))?;
        let mut cache = self.cache_lock();
        if cache.len() >= CACHE {
            cache.clear();
        }
        cache.insert(key, textures.clone());
        Ok(textures)
    }

    fn cache_lock(&self) -> std::sync::MutexGuard<'_, HashMap<String, Arc<MaterialTextures>>> {
        self.cache.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// A textured parameter as the scene file writes it, images named by `image_path`
    /// (relative for the library beside them, absolute for another scene's folder).
    pub fn to_toml(
        &self,
        param: &str,
        v: &Value,
        absolute: bool,
    ) -> Result<toml::Value, BadRequest> {
        self.check_images(param, v)?;
        let mut v = v.clone();
        if absolute {
            if let Some(dir) = &self.dir {
                let dir = std::fs::canonicalize(dir).unwrap_or_else(|_| dir.clone());
                rewrite_images(&mut v, &|n| dir.join(n).display().to_string());
            }
        }
        json_to_toml(&v).map_err(|m| bad_param(param, m))
    }
}

fn bad_param(param: &str, message: String) -> BadRequest {
    BadRequest {
        message: format!("{param}: {message}"),
        param: Some(param.into()),
        range: None,
    }
}

/// A request's parameters split: the constants, and the textured ones.
type ConstantsAndTextures = (Map<String, Value>, Map<String, Value>);

/// The constants and the textured parameters of a request; a texture on a parameter that
/// takes none (a choice, a switch, an unknown name) is refused by name.
fn split(info: &ModelInfo, given: &Map<String, Value>) -> Result<ConstantsAndTextures, BadRequest> {
    let (mut constants, mut textured) = (Map::new(), Map::new());
    for (k, v) in given {
        if !is_texture(v) {
            constants.insert(k.clone(), v.clone());
            continue;
        }
        match info.param(k) {
            Some(p) if p.is_textureable() => {
                textured.insert(k.clone(), v.clone());
            }
            Some(_) => {
                return Err(bad_param(
                    k,
                    format!("model '{}': this parameter takes no texture", info.key),
                ))
            }
            None => {
                return Err(bad_param(
                    k,
                    format!("model '{}' has no parameter '{k}'", info.key),
                ))
            }
        }
    }
    Ok((constants, textured))
}

/// Collect the image names of a texture (and check its depth and that no name is a path).
fn walk(v: &Value, depth: usize, named: &mut Vec<String>) -> Result<(), String> {
    if depth > MAX_DEPTH {
        return Err(format!("textures nest at most {MAX_DEPTH} deep"));
    }
    match v {
        Value::Object(o) => {
            if let Some(img) = o.get("image") {
                let Some(n) = img.as_str() else {
                    return Err("image: expected a file name".into());
                };
                if n.contains(['/', '\\']) || n.starts_with('.') || n.is_empty() {
                    return Err(format!(
                        "image {n:?}: a file name of the library's folder, not a path"
                    ));
                }
                named.push(n.to_string());
            }
            for (k, x) in o {
                if k != "image" {
                    walk(x, depth + 1, named)?;
                }
            }
            Ok(())
        }
        Value::Array(a) => a.iter().try_for_each(|x| walk(x, depth + 1, named)),
        _ => Ok(()),
    }
}

fn rewrite_images(v: &mut Value, to: &dyn Fn(&str) -> String) {
    match v {
        Value::Object(o) => {
            for (k, x) in o.iter_mut() {
                match (k.as_str(), &*x) {
                    ("image", Value::String(n)) => *x = Value::String(to(n)),
                    _ => rewrite_images(x, to),
                }
            }
        }
        Value::Array(a) => a.iter_mut().for_each(|x| rewrite_images(x, to)),
        _ => {}
    }
}

/// JSON (as the page sends a texture) to TOML (as the scene loader reads it): whole
/// numbers stay integers (`channel = 0`), objects become inline tables.
pub fn json_to_toml(v: &Value) -> Result<toml::Value, String> {
    Ok(match v {
        Value::Null => return Err("null is not a value".into()),
        Value::Bool(b) => toml::Value::Boolean(*b),
        Value::Number(n) => match n.as_i64() {
            Some(i) => toml::Value::Integer(i),
            None => toml::Value::Float(n.as_f64().unwrap_or(f64::NAN)),
        },
        Value::String(s) => toml::Value::String(s.clone()),
        Value::Array(a) => {
            toml::Value::Array(a.iter().map(json_to_toml).collect::<Result<_, _>>()?)
        }
        Value::Object(o) => {
            let mut t = toml::Table::new();
            for (k, x) in o {
                t.insert(k.clone(), json_to_toml(x)?);
            }
            toml::Value::Table(t)
        }
    })
}

/// A texture table of a library file as the page edits it.
pub fn toml_to_json(v: &toml::Value) -> Value {
    match v {
        toml::Value::String(s) => Value::String(s.clone()),
        toml::Value::Integer(i) => Value::from(*i),
        toml::Value::Float(f) => serde_json::json!(f),
        toml::Value::Boolean(b) => Value::Bool(*b),
        toml::Value::Datetime(d) => Value::String(d.to_string()),
        toml::Value::Array(a) => Value::Array(a.iter().map(toml_to_json).collect()),
        toml::Value::Table(t) => Value::Object(
            t.iter()
                .map(|(k, x)| (k.clone(), toml_to_json(x)))
                .collect(),
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn params(v: Value) -> Map<String, Value> {
        v.as_object().expect("object").clone()
    }

    #[test]
    fn a_checker_colour_builds_lookups_that_alternate_between_its_inputs() {
        let folder = TextureFolder::default();
        let (m, _) = folder
            .material(
                "t",
                "lambert",
                &params(json!({"color": {"texture": "checker", "a": [0.8, 0.1, 0.1], "b": [0.1, 0.1, 0.8], "scale": 2}})),
            )
            .expect("builds");
        let t = m.textures.as_ref().expect("textured");
        let lookup = |u: f32, v: f32| {
            t.lobes[0].params[0]
                .texture
                .eval(&TexPoint::at(lustre_core::math::Vec2::new(u, v)))
        };
        let (a, b) = (lookup(0.1, 0.1), lookup(0.6, 0.1));
        assert!(
            (a[0] - 0.8).abs() < 1e-6 && (a[2] - 0.1).abs() < 1e-6,
            "{a:?}"
        );
        assert!(
            (b[0] - 0.1).abs() < 1e-6 && (b[2] - 0.8).abs() < 1e-6,
            "{b:?}"
        );
    }

    #[test]
    fn textures_on_parameters_that_take_none_or_unlisted_images_are_refused() {
        let folder = TextureFolder::default();
        let choice = folder
            .material(
                "t",
                "cook_torrance",
                &params(json!({"fresnel": {"texture": "checker", "a": 0, "b": 1}})),
            )
            .expect_err("refused");
        assert!(
            choice.message.contains("takes no texture"),
            "{}",
            choice.message
        );
        let image = folder
            .material(
                "t",
                "lambert",
                &params(json!({"color": {"image": "wood.png"}})),
            )
            .expect_err("refused");
        assert!(
            image.message.contains("without a library"),
            "{}",
            image.message
        );
        let path = folder
            .material(
                "t",
                "lambert",
                &params(json!({"color": {"image": "../etc/x.png"}})),
            )
            .expect_err("refused");
        assert!(path.message.contains("not a path"), "{}", path.message);
    }

    #[test]
    fn the_centre_value_replaces_a_texture_for_the_reflectance_views() {
        let folder = TextureFolder::default();
        // At UV (0.5, 0.5) a checker of scale 1 is on cell (0, 0): its `a`.
        let flat = folder
            .at_centre(
                "lambert",
                &params(json!({"color": {"texture": "checker", "a": [0.25, 0.5, 0.75], "b": [0.0, 0.0, 0.0]}})),
            )
            .expect("flattens");
        assert_eq!(flat["color"], json!([0.25, 0.5, 0.75]));
    }

    fn preview(params: Value) -> lustre_core::film::Film {
        let req: crate::render::PreviewRequest = serde_json::from_value(json!({
            "model": "lambert", "params": params, "size": 48, "environment": "lights",
        }))
        .expect("request");
        let scenes = crate::scenes::Scenes::new(None).expect("scenes");
        let (stage, material) = req
            .resolve_with(&scenes, &TextureFolder::default())
            .expect("resolves");
        crate::render::render(&stage, material, &std::sync::atomic::AtomicBool::new(false))
            .expect("renders")
    }

    #[test]
    fn a_uniform_checker_previews_as_its_constant_and_a_contrasting_one_does_not() {
        let constant = preview(json!({"color": [0.6, 0.3, 0.2]}));
        let uniform = preview(
            json!({"color": {"texture": "checker", "a": [0.6, 0.3, 0.2], "b": [0.6, 0.3, 0.2], "scale": 8}}),
        );
        assert_eq!(
            constant.pixels, uniform.pixels,
            "the same bytes as the constant"
        );
        let checker = preview(
            json!({"color": {"texture": "checker", "a": [0.6, 0.3, 0.2], "b": [0.05, 0.05, 0.4], "scale": 8}}),
        );
        // Blue-dominant pixels appear only where the checker's b cells are.
        let blue = checker
            .pixels
            .iter()
            .filter(|p| p[2] > p[0] && p[2] > 0.01)
            .count();
        let red = checker
            .pixels
            .iter()
            .filter(|p| p[0] > p[2] && p[0] > 0.01)
            .count();
        assert!(blue > 50 && red > 50, "blue {blue}, red {red} of 48 x 48");
    }

    #[test]
    fn json_and_toml_texture_tables_round_trip() {
        let v = json!({"texture": "mix", "a": 0.2, "b": [0.1, 0.2, 0.3], "amount": {"image": "m.png", "channel": 1}});
        let t = json_to_toml(&v).expect("converts");
        assert_eq!(t["amount"]["channel"], toml::Value::Integer(1));
        assert_eq!(toml_to_json(&t), v);
    }
}
