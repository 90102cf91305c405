//! Formats other than Lustre's own TOML: PLY meshes, glTF 2.0 and Mitsuba 3 scenes.
//!
//! A mesh file (OBJ or PLY) is an object's shape. A whole-scene format is imported into a
//! Lustre scene description — TOML text plus the meshes it names — and then loaded by the
//! same resolver as a scene file, so that every value is checked once, in one place, and
//! `lustre convert` writes exactly what the loader understood. `docs/formats.md` lists what
//! each format maps to and what it refuses.

pub mod gltf;
mod gltf_accessor;
mod gltf_buffers;
mod gltf_textures;
pub mod mitsuba;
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

/// True for the files imported by [`import_file`]: the scene formats `.gltf`, `.glb`,
/// `.xml`, and a lone mesh `.ply` or `.obj` (see [`import_mesh_file`]).
pub fn is_foreign_scene(path: &std::path::Path) -> bool {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    matches!(ext.as_deref(), Some("gltf" | "glb" | "xml" | "ply" | "obj"))
}

/// Import a glTF or Mitsuba scene file as Lustre scene text and meshes.
pub fn import_file(path: &std::path::Path) -> Result<scene_text::Imported, String> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    match ext.as_deref() {
        Some("gltf" | "glb") => gltf::import_file(path),
        Some("xml") => mitsuba::import_file(path),
        Some("ply" | "obj") => import_mesh_file(path),
        _ => Err(format!(
            "'{}' is not a glTF (.gltf, .glb), Mitsuba (.xml), PLY or OBJ file",
            path.display()
        )),
    }
}

/// A lone mesh file (PLY or OBJ) as a scene: one object (its groups merged, MTL materials
/// dropped for Lustre's default material) under a camera that frames it and a directional
/// light from the camera.
pub fn import_mesh_file(path: &std::path::Path) -> Result<scene_text::Imported, String> {
    let location = Located::Disk(path.to_path_buf());
    let (obj, warnings) = load_mesh(&location)?;
    let has_normals = obj.parts.iter().all(|p| p.has_normals);
    let mut mesh = lustre_core::mesh::TriangleMesh::default();
    for p in obj.parts {
        let offset = mesh.positions.len() as u32;
        mesh.positions.extend(&p.mesh.positions);
        mesh.normals.extend(&p.mesh.normals);
        mesh.indices
            .extend(p.mesh.indices.iter().map(|t| t.map(|i| i + offset)));
    }
    if mesh.indices.is_empty() {
        return Err(format!("'{}' has no triangles", path.display()));
    }
    let (lo, hi) = mesh.bounds();
    let (eye, look, near, far) = scene_text::framing_camera(lo, hi);
    let stem = path
        .file_stem()
        .map_or("mesh".to_string(), |s| s.to_string_lossy().into_owned());
    let file = format!("{stem}.mesh.ply");
    let toml = format!(
        "# A view of {} made by Lustre.\n\n[camera]\neye = {}\nlook_at = {}\nfov = 45\nnear = {}\nfar = {}\n\n\
         [[light]]\nname = \"key\"\ntype = \"directional\"\ndirection = {}\nintensity = 1.0\n\n\
         [[object]]\nname = {}\nshape = \"mesh\"\nfile = {}\n",
        path.display(),
        scene_text::vec3(eye),
        scene_text::vec3(look),
        scene_text::num(near),
        scene_text::num(far),
        scene_text::vec3((look - eye).normalize_or_zero()),
        scene_text::quote(&stem),
        scene_text::quote(&file),
    );
    Ok(scene_text::Imported {
        toml,
        meshes: vec![(file, scene_text::MeshFile { mesh, has_normals })],
        images: Vec::new(),
        warnings,
    })
}
