//! "Apply to scene": a known scene (a built-in example, or the scene file named at start; see
//! [`crate::scenes`]) with the edited material on one of its objects.
//!
//! The scene's TOML is edited as data (the `toml` crate): a `[[material]]` is appended and
//! the object's `material` (or one entry of an OBJ object's `materials` map) points at it;
//! then the text goes through `lustre_scene::load_str` like any scene file, so the editor
//! owns no scene syntax beyond `[[material]]`.

use crate::library::LibMaterial;
use crate::params::{self, BadRequest};
use crate::scenes::{SceneSource, Scenes};
use crate::textures::TextureFolder;
use serde::Deserialize;

/// Largest side of an "apply" render, pixels.
pub const MAX_SIDE: u32 = 640;

fn default_side() -> u32 {
    480
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ApplyRequest {
    pub scene: String,
    /// An object's name, or `OBJECT/GROUP` for one group of an OBJ object.
    pub object: String,
    pub material: LibMaterial,
    /// Longest side of the image (the example's aspect is kept), 16 ..= 640.
    #[serde(default = "default_side")]
    pub size: u32,
}

/// The objects of a scene file a material can go on: each object's name and, for an OBJ
/// object with a `materials` map, `OBJECT/GROUP` for each group.
pub(crate) fn objects_of(table: &toml::Table) -> Vec<String> {
    let mut names = Vec::new();
    let Some(list) = table.get("object").and_then(|v| v.as_array()) else {
        return names;
    };
    for (i, o) in list.iter().enumerate() {
        let Some(t) = o.as_table() else { continue };
        let name = t
            .get("name")
            .and_then(|v| v.as_str())
            .map(str::to_string)
            .unwrap_or(format!("object {}", i + 1));
        if let Some(map) = t.get("materials").and_then(|v| v.as_table()) {
            for k in map.keys() {
                names.push(format!("{name}/{k}"));
            }
        }
        names.push(name);
    }
    names
}

/// The scene text with the material substituted and the resolution bounded.
pub fn substituted(req: &ApplyRequest, source: &SceneSource) -> Result<String, BadRequest> {
    substituted_with(req, source, &TextureFolder::default())
}

/// [`substituted`], texture images read from `textures` (written as absolute paths, since
/// the scene's own folder is another).
pub fn substituted_with(
    req: &ApplyRequest,
    source: &SceneSource,
    textures: &TextureFolder,
) -> Result<String, BadRequest> {
    if !(16..=MAX_SIDE).contains(&req.size) {
        return Err(BadRequest {
            message: format!("size: {} is out of range [16, {MAX_SIDE}] pixels", req.size),
            param: Some("size".into()),
            range: Some((16.0, MAX_SIDE as f64)),
        });
    }
    let mut table: toml::Table = source
        .text
        .parse()
        .map_err(|e| BadRequest::new(format!("scene {} does not parse: {e}", source.name)))?;

    // The material, in scene syntax, under a name the example does not use.
    let info = params::model(&req.material.model)?;
    textures.material(
        &req.material.name,
        &req.material.model,
        &req.material.params,
    )?;
    let set = params::from_json(info, &crate::textures::constants(&req.material.params))?;
    let used: Vec<String> = table
        .get("material")
        .and_then(|v| v.as_array())
        .map(|a| {
            a.iter()
                .filter_map(|m| m.get("name")?.as_str().map(str::to_string))
                .collect()
        })
        .unwrap_or_default();
    let mut name = "editor".to_string();
    while used.contains(&name) {
        name.push('_');
    }
    let mut mat = toml::Table::new();
    mat.insert("name".into(), toml::Value::String(name.clone()));
    mat.insert("model".into(), toml::Value::String(info.key.into()));
    for (k, v) in &set.values {
        mat.insert(k.clone(), params::value_to_toml(v));
    }
    for (k, v) in &req.material.params {
        if crate::textures::is_texture(v) {
            mat.insert(k.clone(), textures.to_toml(k, v, true)?);
        }
    }
    match table.get_mut("material") {
        Some(toml::Value::Array(a)) => a.push(toml::Value::Table(mat)),
        _ => {
            table.insert(
                "material".into(),
                toml::Value::Array(vec![toml::Value::Table(mat)]),
            );
        }
    }

    // Point the object (or one OBJ group) at it.
    let known = objects_of(&table);
    if !known.contains(&req.object) {
        return Err(BadRequest::new(format!(
            "scene '{}' has no object '{}' (its objects: {})",
            req.scene,
            req.object,
            known.join(", ")
        )));
    }
    let (obj_name, group) = match req.object.split_once('/') {
        Some((o, g)) if known.iter().any(|k| k == o) => (o.to_string(), Some(g.to_string())),
        _ => (req.object.clone(), None),
    };
    let objects = table
        .get_mut("object")
        .and_then(|v| v.as_array_mut())
        .ok_or_else(|| BadRequest::new("scene has no objects"))?;
    for (i, o) in objects.iter_mut().enumerate() {
        let Some(t) = o.as_table_mut() else { continue };
        let this = t
            .get("name")
            .and_then(|v| v.as_str())
            .map(str::to_string)
            .unwrap_or(format!("object {}", i + 1));
        if this != obj_name {
            continue;
        }
        match &group {
            Some(g) => {
                if let Some(map) = t.get_mut("materials").and_then(|v| v.as_table_mut()) {
                    if map.contains_key(g) {
                        map.insert(g.clone(), toml::Value::String(name.clone()));
                    }
                }
            }
            None => {
                // The whole object: drop per-group mappings so every group takes it.
                t.remove("materials");
                t.insert("material".into(), toml::Value::String(name.clone()));
            }
        }
    }

    // Bound the resolution, keeping the example's aspect.
    if let Some(cam) = table.get_mut("camera").and_then(|v| v.as_table_mut()) {
        let get = |k: &str, d: i64| cam.get(k).and_then(|v| v.as_integer()).unwrap_or(d);
        let (w, h) = (
            get("width", 640).max(1) as f64,
            get("height", 480).max(1) as f64,
        );
        let scale = req.size as f64 / w.max(h);
        let w2 = ((w * scale).round() as i64).max(1);
        let h2 = ((h * scale).round() as i64).max(1);
        cam.insert("width".into(), toml::Value::Integer(w2));
        cam.insert("height".into(), toml::Value::Integer(h2));
    }
    toml::to_string(&table).map_err(|e| BadRequest::new(format!("cannot write scene: {e}")))
}

/// Render the scene with the material on the object (the raster pipeline, whatever
/// renderer the scene asks for: the editor is for quick looks).
pub fn render(req: &ApplyRequest, scenes: &Scenes) -> Result<(Vec<u8>, Vec<String>), BadRequest> {
    render_with(req, scenes, &TextureFolder::default())
}

/// [`render`], texture images read from `textures`.
pub fn render_with(
    req: &ApplyRequest,
    scenes: &Scenes,
    textures: &TextureFolder,
) -> Result<(Vec<u8>, Vec<String>), BadRequest> {
    let source = scenes.get(&req.scene)?;
    let text = substituted_with(req, source, textures)?;
    let loaded = source.load_text(&text)?;
    let film = lustre_raster::render(&loaded.scene, &lustre_raster::RasterOptions::default());
    let s = &loaded.scene.settings;
    Ok((
        crate::render::png_with(&film, s.exposure, s.tonemap),
        loaded.warnings,
    ))
}
