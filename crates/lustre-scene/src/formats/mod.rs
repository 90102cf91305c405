//! Formats other than Lustre's own TOML: PLY meshes, glTF 2.0 and Mitsuba 3 scenes.
//!
//! A mesh file (OBJ or PLY) is an object's shape. A whole-scene format is imported into a
//! Lustre scene description — TOML text plus the meshes it names — and then loaded by the
//! same resolver as a scene file, so that every value is checked once, in one place, and
//! `lustre convert` writes exactly what the loader understood. `docs/formats.md` lists what
//! each format maps to and what it refuses.

pub mod gltf;
pub mod ply;
pub mod scene_text;

use crate::obj::{self, Located, ObjFile, ObjPart};

/// A mesh file by its extension: `.ply` through [`ply`], everything else as OBJ. The
/// warnings say what the file held that Lustre does not apply.
pub fn load_mesh(location: &Located) -> Result<(ObjFile, Vec<String>), String> {
    let described = location.describe();
    if !described.to_ascii_lowercase().ends_with(".ply") {
        return obj::load(location).map(|o| (o, Vec::new()));
    }
    let bytes = match location {
        Located::Disk(p) => lustre_core::io::read_bounded(p, lustre_core::io::MAX_MESH_FILE_BYTES)
            .map_err(|e| format!("cannot read '{}': {}", p.display(), e.reason))?,
        Located::Embedded(name) => {
            return Err(format!(
                "no embedded data file '{name}' (no PLY data is embedded)"
            ))
        }
    };
    ply_as_obj(&bytes, &described)
}

/// A PLY file's bytes as a one-part [`ObjFile`] named after the file.
pub fn ply_as_obj(bytes: &[u8], name: &str) -> Result<(ObjFile, Vec<String>), String> {
    let read = ply::parse(bytes, name)?;
    let mut warnings = Vec::new();
    if read.colors.is_some() {
        warnings.push(format!(
            "'{name}' has vertex colours (red, green, blue): read but not applied (Lustre's \
             materials give an object its colour)"
        ));
    }
    let part = std::path::Path::new(name)
        .file_stem()
        .map_or("mesh".to_string(), |s| s.to_string_lossy().into_owned());
    Ok((
        ObjFile {
            parts: vec![ObjPart {
                name: part,
                material: None,
                mesh: read.mesh,
                has_normals: read.has_normals,
            }],
            materials: Vec::new(),
        },
        warnings,
    ))
}

/// True for the whole-scene formats imported by [`import_file`]: `.gltf`, `.glb`, `.xml`.
pub fn is_foreign_scene(path: &std::path::Path) -> bool {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    matches!(ext.as_deref(), Some("gltf" | "glb" | "xml"))
}

/// Import a glTF or Mitsuba scene file as Lustre scene text and meshes.
pub fn import_file(path: &std::path::Path) -> Result<scene_text::Imported, String> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    match ext.as_deref() {
        Some("gltf" | "glb") => gltf::import_file(path),
        _ => Err(format!(
            "'{}' is not a glTF (.gltf, .glb) file",
            path.display()
        )),
    }
}
