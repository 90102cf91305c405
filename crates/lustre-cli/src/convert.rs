//! `lustre convert IN -o OUT.toml`: a glTF, Mitsuba or PLY/OBJ file written as a Lustre
//! scene, with its meshes as binary PLY files (and its texture images) beside it, so that what the importer
//! understood can be read and edited. Rendering the written scene gives the same image as
//! rendering the original: the scene text is the one the importer builds the scene from,
//! and binary PLY stores each `f32` bit for bit.

use anyhow::{bail, Result};
use lustre_scene::formats::{ply, scene_text::Imported};
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct ConvertArgs {
    /// The file to convert: .gltf, .glb, .xml (Mitsuba 3), or a mesh (.ply, .obj).
    input: PathBuf,
    /// The Lustre scene to write (.toml); meshes go beside it as OUT_STEM.*.ply.
    #[arg(short, long)]
    output: PathBuf,
}

pub fn convert(args: ConvertArgs) -> Result<()> {
    let imported = import(&args.input)?;
    for w in &imported.warnings {
        eprintln!("warning: {w}");
    }
    let dir = args.output.parent().unwrap_or(Path::new(".")).to_path_buf();
    let dir = if dir.as_os_str().is_empty() {
        PathBuf::from(".")
    } else {
        dir
    };
    let mut toml = imported.toml.clone();
    // Mesh files are named after the output, so converting two scenes into one folder
    // does not overwrite one's meshes with the other's.
    let out_stem = args
        .output
        .file_stem()
        .map_or("scene".to_string(), |s| s.to_string_lossy().into_owned());
    for (name, mesh) in &imported.meshes {
        let file = format!(
            "{out_stem}.{}",
            name.split_once('.').map_or(name.as_str(), |(_, rest)| rest)
        );
        toml = toml.replace(
            &format!("file = {}", lustre_scene::formats::scene_text::quote(name)),
            &format!("file = {}", lustre_scene::formats::scene_text::quote(&file)),
        );
        let bytes = ply::write(
            &mesh.mesh,
            mesh.has_normals,
            ply::Encoding::BinaryLittleEndian,
        );
        lustre_core::io::write_file(&dir.join(&file), &bytes)
            .map_err(|e| anyhow::anyhow!("cannot write the mesh: {e}"))?;
    }
    // Texture images (embedded in the source or read beside it) go beside the scene too.
    for (name, bytes) in &imported.images {
        let file = format!(
            "{out_stem}.{}",
            name.split_once('.').map_or(name.as_str(), |(_, rest)| rest)
        );
        toml = toml.replace(
            &format!("image = {}", lustre_scene::formats::scene_text::quote(name)),
            &format!(
                "image = {}",
                lustre_scene::formats::scene_text::quote(&file)
            ),
        );
        lustre_core::io::write_file(&dir.join(&file), bytes)
            .map_err(|e| anyhow::anyhow!("cannot write the image: {e}"))?;
    }
    // The written scene must load: check it before saying it was written.
    let check = lustre_scene::load_str(&toml, &args.output.display().to_string(), &dir);
    lustre_core::io::write_file(&args.output, toml.as_bytes())
        .map_err(|e| anyhow::anyhow!("cannot write the scene: {e}"))?;
    check.map_err(|e| anyhow::anyhow!("the written scene does not load: {e}"))?;
    eprintln!(
        "wrote {} and {} mesh file(s) and {} image(s) beside it",
        args.output.display(),
        imported.meshes.len(),
        imported.images.len()
    );
    Ok(())
}

/// A scene format, or a lone mesh, through its importer.
fn import(input: &Path) -> Result<Imported> {
    if !lustre_scene::formats::is_foreign_scene(input) {
        bail!(
            "'{}': lustre convert reads .gltf, .glb, .xml (Mitsuba 3), .ply and .obj",
            input.display()
        );
    }
    lustre_scene::formats::import_file(input).map_err(|e| anyhow::anyhow!("{e}"))
}
