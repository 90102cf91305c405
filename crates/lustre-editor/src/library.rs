//! The material library: a TOML file of `[[material]]` tables in exactly the syntax of scene
//! files (`name`, `model`, then the model's parameters), so a material designed in the editor
//! is pasted into a scene unchanged.

use crate::params::{self, BadRequest};
use crate::textures::TextureFolder;
use serde::Deserialize;
use serde_json::{json, Map, Value};
use std::path::Path;

/// One material as the page sends and receives it.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LibMaterial {
    pub name: String,
    pub model: String,
    #[serde(default)]
    pub params: Map<String, Value>,
}

/// Most materials a library may hold (the page shows them as slots).
pub const MAX_MATERIALS: usize = 256;

fn check_name(name: &str) -> Result<(), BadRequest> {
    if name.is_empty() || name.chars().count() > 64 || name.chars().any(char::is_control) {
        return Err(BadRequest::new(format!(
            "material name {name:?}: must be 1 to 64 characters, no control characters"
        )));
    }
    Ok(())
}

/// Check every material (names unique, models known, parameters valid) and write the TOML.
pub fn to_toml(materials: &[LibMaterial]) -> Result<String, BadRequest> {
    to_toml_with(materials, &TextureFolder::default())
}

/// [`to_toml`] for a library whose textures read images from `textures` (named relative to
/// the library, which lies in that folder).
pub fn to_toml_with(
    materials: &[LibMaterial],
    textures: &TextureFolder,
) -> Result<String, BadRequest> {
    if materials.len() > MAX_MATERIALS {
        return Err(BadRequest::new(format!(
            "at most {MAX_MATERIALS} materials in a library"
        )));
    }
    let mut out = String::from(
        "# Lustre material library, written by `lustre editor`.\n\
         # Each [[material]] can be pasted into a scene file unchanged.\n",
    );
    let mut seen = std::collections::HashSet::new();
    for m in materials {
        check_name(&m.name)?;
        if !seen.insert(m.name.as_str()) {
            return Err(BadRequest::new(format!(
                "material name '{}' is used twice",
                m.name
            )));
        }
        let info = params::model(&m.model)?;
        textures
            .material(&m.name, &m.model, &m.params)
            .map_err(|e| BadRequest {
                message: format!("material '{}': {}", m.name, e.message),
                ..e
            })?;
        let set = params::from_json(info, &crate::textures::constants(&m.params))?;
        out.push_str("\n[[material]]\n");
        out.push_str(&format!("name = {}\n", toml::Value::String(m.name.clone())));
        out.push_str(&format!(
            "model = {}\n",
            toml::Value::String(info.key.into())
        ));
        // Parameters in the model's own order, so files diff well.
        for p in info.params {
            if let Some(v) = set.get(p.name) {
                out.push_str(&format!("{} = {}\n", p.name, params::value_to_toml(v)));
            } else if let Some(t) = m.params.get(p.name) {
                let t = textures.to_toml(p.name, t, false)?;
                out.push_str(&format!("{} = {}\n", p.name, t));
            }
        }
    }
    Ok(out)
}

/// Read a library (or any scene file's materials). Materials given as `lobes` are skipped
/// with a warning: the editor edits one model per material.
pub fn from_toml(text: &str) -> Result<(Vec<LibMaterial>, Vec<String>), String> {
    from_toml_with(text, &TextureFolder::default())
}

/// [`from_toml`] for a library whose textures read images from `textures`.
pub fn from_toml_with(
    text: &str,
    textures: &TextureFolder,
) -> Result<(Vec<LibMaterial>, Vec<String>), String> {
    let table: toml::Table = text.parse().map_err(|e: toml::de::Error| e.to_string())?;
    let mut out = Vec::new();
    let mut warnings = Vec::new();
    let Some(list) = table.get("material") else {
        return Ok((out, warnings));
    };
    let list = list
        .as_array()
        .ok_or("'material' must be an array of tables ([[material]])")?;
    for (i, entry) in list.iter().enumerate() {
        let t = entry
            .as_table()
            .ok_or(format!("material {}: not a table", i + 1))?;
        let name = t
            .get("name")
            .and_then(|v| v.as_str())
            .ok_or(format!("material {}: no name", i + 1))?
            .to_string();
        let Some(model) = t.get("model").and_then(|v| v.as_str()) else {
            warnings.push(format!(
                "material '{name}': has no single model (lobes are not edited here); skipped"
            ));
            continue;
        };
        let mut params = Map::new();
        for (k, v) in t {
            if k == "name" || k == "model" {
                continue;
            }
            if let Some(t) = v
                .as_table()
                .filter(|t| t.contains_key("texture") || t.contains_key("image"))
            {
                params.insert(
                    k.clone(),
                    crate::textures::toml_to_json(&toml::Value::Table(t.clone())),
                );
                continue;
            }
            let pv = params::value_from_toml(v)
                .ok_or(format!("material '{name}': {k}: unsupported value {v}"))?;
            params.insert(k.clone(), params::value_to_json(&pv));
        }
        let m = LibMaterial {
            name,
            model: model.to_string(),
            params,
        };
        // Validate as the scene loader would; a bad entry is reported, not fatal.
        match to_toml_with(std::slice::from_ref(&m), textures) {
            Ok(_) => out.push(m),
            Err(e) => warnings.push(format!("skipped: {}", e.message)),
        }
        if out.len() >= MAX_MATERIALS {
            break;
        }
    }
    Ok((out, warnings))
}

pub fn to_json(materials: &[LibMaterial]) -> Value {
    Value::Array(
        materials
            .iter()
            .map(|m| json!({ "name": m.name, "model": m.model, "params": m.params }))
            .collect(),
    )
}

/// `GET /api/examples`: the one-model `[[material]]` tables of every built-in example scene,
/// read as a library is (entries given as `lobes` or reading a data file are left out), for
/// the page's library panel. Made once: the examples are compiled in.
pub fn examples_json() -> Value {
    static EXAMPLES: std::sync::OnceLock<Value> = std::sync::OnceLock::new();
    EXAMPLES
        .get_or_init(|| {
            let scenes: Vec<Value> = lustre_scene::examples()
                .iter()
                .filter_map(|e| {
                    let (materials, _skipped) = from_toml(e.toml).ok()?;
                    (!materials.is_empty())
                        .then(|| json!({ "scene": e.name, "materials": to_json(&materials) }))
                })
                .collect();
            json!({ "scenes": scenes })
        })
        .clone()
}

/// Write the library so that a crash, a full disk or a planted link never leaves a wrong
/// file:
///
/// - a library that is a symbolic link is written through to its target (followed to
///   the end of the chain), and the link stays a link;
/// - the text goes to a new file in the target's folder, under a random name, created with
///   `O_CREAT | O_EXCL`, which fails on any existing name, a symbolic link included
///   (POSIX: the link is not followed), so nothing already there is ever opened or
///   truncated; an existing name is skipped for another random one;
/// - it takes the mode of the file it replaces (a new library: 0666 less the umask);
/// - it is flushed to the disk (`fsync`) before it is renamed over the target, and the
///   folder is flushed after the rename, so the rename itself survives a crash.
///
/// On any error the temporary file is removed and the library is left as it was.
pub fn save(path: &Path, text: &str) -> std::io::Result<()> {
    let target = final_target(path)?;
    let dir = match target.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    let mode = match std::fs::metadata(&target) {
        Ok(m) if m.is_file() => Some(m.permissions()),
        Ok(_) => {
            return Err(std::io::Error::other(format!(
                "{} is not a regular file",
                target.display()
            )))
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
        Err(e) => return Err(e),
    };
    let stem = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "library".into());
    let names = (0..16).map(|_| random_name(&stem));
    let (tmp, mut file) = create_new_in(&dir, names)?;
    let written = (|| {
        use std::io::Write;
        if let Some(mode) = mode {
            file.set_permissions(mode)?;
        }
        file.write_all(text.as_bytes())?;
        file.sync_all()?;
        drop(file);
        std::fs::rename(&tmp, &target)?;
        sync_dir(&dir)
    })();
    if written.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    written
}

/// Follow `path` through symbolic links (at most 40, as the kernel does) to the name that
/// is not a link: the file to replace, or the name a new library takes.
pub fn final_target(path: &Path) -> std::io::Result<std::path::PathBuf> {
    let mut p = path.to_path_buf();
    for _ in 0..40 {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let to = std::fs::read_link(&p)?;
                p = match p.parent() {
                    Some(dir) if to.is_relative() => dir.join(to),
                    _ => to,
                };
            }
            Ok(_) => return Ok(p),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(p),
            Err(e) => return Err(e),
        }
    }
    Err(std::io::Error::other(format!(
        "{}: too many levels of symbolic links",
        path.display()
    )))
}

/// `.NAME.RANDOM.tmp`: hidden, beside the library, unguessable.
fn random_name(stem: &str) -> String {
    let mut bytes = [0u8; 12];
    let hex: String = match getrandom::fill(&mut bytes) {
        Ok(()) => bytes.iter().map(|b| format!("{b:02x}")).collect(),
        // Without randomness the name is guessable, but O_EXCL still refuses what is there.
        Err(_) => format!("{}-{:?}", std::process::id(), std::time::SystemTime::now()),
    };
    format!(".{stem}.{hex}.tmp")
}

/// Create the first of `names` in `dir` that does not exist yet (`create_new`, i.e.
/// `O_CREAT | O_EXCL`: an existing file or link of that name is never opened) and return
/// its path and handle.
pub fn create_new_in(
    dir: &Path,
    names: impl IntoIterator<Item = String>,
) -> std::io::Result<(std::path::PathBuf, std::fs::File)> {
    let mut last = None;
    for name in names {
        let path = dir.join(&name);
        let mut open = std::fs::OpenOptions::new();
        open.write(true).create_new(true);
        match open.open(&path) {
            Ok(f) => return Ok((path, f)),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => last = Some(e),
            Err(e) => return Err(e),
        }
    }
    Err(last.unwrap_or_else(|| std::io::Error::other("no name to create a temporary file")))
}

/// Flush a folder's entries (the rename) to the disk. Folders cannot be opened as files
/// everywhere; there the rename is as durable as the file system makes it.
fn sync_dir(dir: &Path) -> std::io::Result<()> {
    #[cfg(unix)]
    {
        std::fs::File::open(dir)?.sync_all()
    }
    #[cfg(not(unix))]
    {
        let _ = dir;
        Ok(())
    }
}
