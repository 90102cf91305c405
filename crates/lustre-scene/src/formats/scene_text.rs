//! An imported scene as Lustre scene text plus the meshes it names, and the helpers that
//! write that text. Numbers are written so that they read back to the same `f32`, so the
//! imported scene and the TOML that `lustre convert` writes build the same `Scene`.

use crate::obj::{ObjFile, ObjPart};
use lustre_core::math::{Mat4, Vec3};
use lustre_core::mesh::TriangleMesh;
use std::collections::HashMap;

/// A scene read from another format: Lustre scene text, the meshes its objects name (by the
/// `file` the text gives them), and what the importer could not carry over.
#[derive(Debug, Clone, Default)]
pub struct Imported {
    pub toml: String,
    /// Mesh files by the relative path the text names them with, in the order written.
    pub meshes: Vec<(String, MeshFile)>,
    /// Texture images (PNG bytes) by the relative path the text names them with: images
    /// embedded in the source file, or read beside it, carried so that the scene needs no
    /// file but its own.
    pub images: Vec<(String, Vec<u8>)>,
    pub warnings: Vec<String>,
}

/// One mesh of an imported scene.
#[derive(Debug, Clone)]
pub struct MeshFile {
    pub mesh: TriangleMesh,
    /// True when the source gave a normal for every vertex (else the loader computes them).
    pub has_normals: bool,
}

impl Imported {
    /// The meshes as the in-memory files the scene resolver looks up first.
    pub(crate) fn provided(&self) -> HashMap<String, ObjFile> {
        self.meshes
            .iter()
            .map(|(file, m)| {
                let part = std::path::Path::new(file)
                    .file_stem()
                    .map_or("mesh".to_string(), |s| s.to_string_lossy().into_owned());
                let obj = ObjFile {
                    parts: vec![ObjPart {
                        name: part,
                        material: None,
                        mesh: m.mesh.clone(),
                        has_normals: m.has_normals,
                    }],
                    materials: Vec::new(),
                };
                (file.clone(), obj)
            })
            .collect()
    }
}

impl Imported {
    /// The images as the in-memory files the scene resolver looks up first.
    pub(crate) fn provided_images(&self) -> HashMap<String, Vec<u8>> {
        self.images.iter().cloned().collect()
    }
}

/// An `f32` as a TOML number that reads back (through `f64`, as the loader reads) to the
/// same `f32`: its shortest form when that does, else its exact `f64` value.
pub fn num(x: f32) -> String {
    let x = if x == 0.0 { 0.0 } else { x };
    let short = format!("{x:?}");
    if short.parse::<f64>().ok().map(|v| v as f32) == Some(x) {
        short
    } else {
        format!("{:?}", x as f64)
    }
}

pub fn vec3(v: Vec3) -> String {
    format!("[{}, {}, {}]", num(v.x), num(v.y), num(v.z))
}

pub fn rgb(c: [f32; 3]) -> String {
    vec3(Vec3::from_array(c))
}

/// A TOML string literal.
pub fn quote(s: &str) -> String {
    toml::Value::String(s.to_string()).to_string()
}

/// A transform as one row-major `matrix` step.
pub fn matrix_step(m: &Mat4) -> String {
    let rows: Vec<String> = (0..4)
        .map(|r| {
            let row = m.row(r);
            format!(
                "[{}, {}, {}, {}]",
                num(row.x),
                num(row.y),
                num(row.z),
                num(row.w)
            )
        })
        .collect();
    format!("[{{ matrix = [{}] }}]", rows.join(", "))
}

/// Names made unique by a numeric suffix, in the order asked for.
#[derive(Default)]
pub struct UniqueNames(std::collections::HashSet<String>);

impl UniqueNames {
    pub fn take(&mut self, wanted: &str) -> String {
        let wanted = if wanted.is_empty() { "unnamed" } else { wanted };
        let mut name = wanted.to_string();
        let mut k = 2;
        while !self.0.insert(name.clone()) {
            name = format!("{wanted} ({k})");
            k += 1;
        }
        name
    }
}

/// A camera position for a scene without one: on the +z side of the bounds, far enough that
/// a 45-degree vertical field of view holds the bounding sphere. Returns the `[camera]`
/// table's eye, look_at, near and far.
pub fn framing_camera(lo: Vec3, hi: Vec3) -> (Vec3, Vec3, f32, f32) {
    let (lo, hi) = if lo.is_finite() && hi.is_finite() {
        (lo, hi)
    } else {
        (Vec3::splat(-1.0), Vec3::splat(1.0))
    };
    let center = 0.5 * (lo + hi);
    let radius = (0.5 * (hi - lo).length()).max(1e-3);
    let distance = radius / (22.5f32.to_radians()).sin() * 1.1;
    let eye = center + Vec3::new(0.0, 0.0, distance);
    (
        eye,
        center,
        (distance - radius).max(distance * 1e-3) * 0.5,
        (distance + radius) * 2.0,
    )
}
