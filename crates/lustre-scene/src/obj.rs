//! Wavefront OBJ meshes and their MTL materials (through `tobj`, after the line checks of
//! `crate::obj_lines`).
//!
//! Polygons are triangulated and each OBJ object/material group becomes one part. An MTL
//! material is the Phong model of the lecture, so it maps onto the `phong` model directly:
//!
//! | MTL | `phong` parameter | mapping |
//! |---|---|---|
//! | `Kd` | `kd`, `color` | kd = max(Kd), color = Kd / kd (black when Kd = 0) |
//! | `Ka` | `ka` | ka = max(Ka) (its hue is dropped: the model's ambient uses `color`) |
//! | `Ks` | `ks` | ks = max(Ks) (its hue is dropped: the highlight takes the light's colour) |
//! | `Ns` | `n` | n = Ns, clamped to [0, 10000]; 32 when absent |
//!
//! Coefficients above 1 are clamped with a warning. `d`, `illum`, `Ni` and textures are
//! ignored. The scene path `data:NAME` reads a copy of the project's data embedded in the
//! binary (e.g. `data:cornell_box.obj`), so built-in examples need no files.

use lustre_core::brdf::{ParamSet, ParamValue};
use lustre_core::math::{Vec2, Vec3};
use lustre_core::mesh::TriangleMesh;
use std::cell::RefCell;
use std::io::BufReader;
use std::path::{Path, PathBuf};

/// Data files embedded in the binary, reachable as `data:NAME`.
pub const EMBEDDED_DATA: &[(&str, &str)] = &[
    (
        "cornell_box.obj",
        include_str!("../../../data/cornell_box.obj"),
    ),
    (
        "utah_teapot_newell.bpt",
        include_str!("../../../data/utah_teapot_newell.bpt"),
    ),
    // Spectra for colour fields (`color = { file = "data:...", column = "red" }`).
    (
        "cornell_box_reflectance.csv",
        include_str!("../../../data/cornell_box_reflectance.csv"),
    ),
    (
        "cornell_box_light.csv",
        include_str!("../../../data/cornell_box_light.csv"),
    ),
];

/// The prefix that names an embedded data file.
pub const DATA_PREFIX: &str = "data:";

/// One group of an OBJ file: triangles that share an object name and a material.
#[derive(Debug, Clone)]
pub struct ObjPart {
    /// The `o` / `g` name (tobj's model name).
    pub name: String,
    /// Index into [`ObjFile::materials`].
    pub material: Option<usize>,
    pub mesh: TriangleMesh,
    /// True when the file gave a normal for every vertex.
    pub has_normals: bool,
}

/// An MTL material reduced to what the Phong mapping reads.
#[derive(Debug, Clone, PartialEq)]
pub struct MtlMaterial {
    pub name: String,
    pub ka: [f32; 3],
    pub kd: [f32; 3],
    pub ks: [f32; 3],
    pub ns: Option<f32>,
    /// Its texture maps (`crate::mtl_maps`).
    pub maps: crate::mtl_maps::MtlMaps,
}

#[derive(Debug, Clone)]
pub struct ObjFile {
    pub parts: Vec<ObjPart>,
    pub materials: Vec<MtlMaterial>,
}

/// Where a scene-relative path points: an embedded data file or a file on disk.
pub fn locate(path: &str, base_dir: &Path) -> Located {
    match path.strip_prefix(DATA_PREFIX) {
        Some(name) => Located::Embedded(name.to_string()),
        None => Located::Disk(base_dir.join(path)),
    }
}

#[derive(Debug, Clone, PartialEq)]
pub enum Located {
    Embedded(String),
    Disk(PathBuf),
}

impl Located {
    pub fn describe(&self) -> String {
        match self {
            Located::Embedded(name) => format!("{DATA_PREFIX}{name}"),
            Located::Disk(p) => p.display().to_string(),
        }
    }

    /// The file's text, at most `cap` bytes of it (see [`lustre_core::io`]), or a message
    /// that names the path looked for.
    pub fn read(&self, cap: u64) -> Result<String, String> {
        match self {
            Located::Embedded(name) => EMBEDDED_DATA
                .iter()
                .find(|(n, _)| n == name)
                .map(|(_, text)| text.to_string())
                .ok_or_else(|| {
                    let known: Vec<&str> = EMBEDDED_DATA.iter().map(|(n, _)| *n).collect();
                    format!(
                        "no embedded data file '{name}' (embedded: {})",
                        known.join(", ")
                    )
                }),
            Located::Disk(p) => lustre_core::io::read_text_bounded(p, cap)
                .map_err(|e| format!("cannot read '{}': {}", p.display(), e.reason)),
        }
    }

    /// A sibling file (an OBJ's `mtllib`), in the same place.
    fn sibling(&self, name: &Path) -> Located {
        match self {
            Located::Embedded(_) => Located::Embedded(name.to_string_lossy().into_owned()),
            Located::Disk(p) => Located::Disk(p.parent().unwrap_or(Path::new(".")).join(name)),
        }
    }
}

/// Load an OBJ file and its MTL libraries. Errors name the path looked for, and the line
/// and field of a malformed line.
pub fn load(location: &Located) -> Result<ObjFile, String> {
    use lustre_core::io::MAX_MESH_FILE_BYTES;
    let text = location.read(MAX_MESH_FILE_BYTES)?;
    parse(&text, &location.describe(), |mtl| {
        let where_ = location.sibling(mtl);
        Ok((where_.read(MAX_MESH_FILE_BYTES)?, where_.describe()))
    })
}

/// Parse OBJ text; `read_mtl` supplies each `mtllib` it names, as its text and the name
/// that messages use for it (an in-memory entry point for tests and fuzzing). `name` names
/// the OBJ in messages. Every line is checked before tobj sees it, so malformed lines are
/// errors with their line and field, never a panic inside the parser.
pub fn parse(
    text: &str,
    name: &str,
    read_mtl: impl Fn(&Path) -> Result<(String, String), String>,
) -> Result<ObjFile, String> {
    crate::obj_lines::check_obj(text, name)?;
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ..Default::default()
    };
    let failed_mtl: RefCell<Option<String>> = RefCell::new(None);
    let mtl_dirs: RefCell<Vec<Option<PathBuf>>> = RefCell::new(Vec::new());
    let result =
        tobj::load_obj_buf(
            &mut BufReader::new(text.as_bytes()),
            &options,
            |mtl| match read_mtl(mtl).and_then(|(mtl_text, mtl_name)| {
                crate::obj_lines::check_mtl(&mtl_text, &mtl_name).map(|()| (mtl_text, mtl_name))
            }) {
                Ok((mtl_text, name)) => {
                    let r = tobj::load_mtl_buf(&mut BufReader::new(mtl_text.as_bytes()));
                    // Which folder each material's maps are named relative to.
                    if let Ok((mats, _)) = &r {
                        let dir = (!name.starts_with(DATA_PREFIX)).then(|| {
                            Path::new(&name)
                                .parent()
                                .unwrap_or(Path::new("."))
                                .to_path_buf()
                        });
                        mtl_dirs
                            .borrow_mut()
                            .extend(std::iter::repeat_n(dir, mats.len()));
                    }
                    r
                }
                Err(message) => {
                    *failed_mtl.borrow_mut() = Some(message);
                    Err(tobj::LoadError::OpenFileFailed)
                }
            },
        );
    let (models, materials) = result.map_err(|e| format!("cannot parse OBJ '{name}': {e}"))?;
    let materials = match materials {
        Ok(m) => m,
        Err(e) => {
            return Err(match failed_mtl.into_inner() {
                Some(message) => {
                    format!("material library of '{}': {message}", name)
                }
                None => format!("material library of '{}': {e}", name),
            })
        }
    };
    let mtl_dirs = mtl_dirs.into_inner();
    let materials = materials
        .into_iter()
        .enumerate()
        .map(|(i, m)| MtlMaterial {
            maps: crate::mtl_maps::MtlMaps::from_tobj(
                &m,
                mtl_dirs.get(i).cloned().flatten().as_deref(),
            ),
            name: m.name,
            ka: m.ambient.unwrap_or([0.0; 3]),
            kd: m.diffuse.unwrap_or([0.8; 3]),
            ks: m.specular.unwrap_or([0.0; 3]),
            ns: m.shininess,
        })
        .collect::<Vec<_>>();
    let parts = models
        .into_iter()
        .map(|model| {
            let m = model.mesh;
            let triple = |v: &[f32], i: usize| Vec3::new(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
            let count = m.positions.len() / 3;
            let positions: Vec<Vec3> = (0..count).map(|i| triple(&m.positions, i)).collect();
            let has_normals = m.normals.len() == m.positions.len() && count > 0;
            let normals = if has_normals {
                (0..count).map(|i| triple(&m.normals, i)).collect()
            } else {
                vec![Vec3::ZERO; count]
            };
            let uvs = (m.texcoords.len() == 2 * count && count > 0).then(|| {
                (0..count)
                    .map(|i| Vec2::new(m.texcoords[2 * i], m.texcoords[2 * i + 1]))
                    .collect()
            });
            let indices = m
                .indices
                .chunks_exact(3)
                .map(|c| [c[0], c[1], c[2]])
                .collect();
            ObjPart {
                name: model.name,
                material: m.material_id.filter(|&i| i < materials.len()),
                mesh: TriangleMesh {
                    positions,
                    normals,
                    tangents: None,
                    uvs,
                    indices,
                },
                has_normals,
            }
        })
        .collect();
    Ok(ObjFile { parts, materials })
}

/// The `phong` parameters of an MTL material, and notes on what was clamped.
pub fn phong_params(m: &MtlMaterial) -> (ParamSet, Vec<String>) {
    let mut notes = Vec::new();
    let max3 = |c: [f32; 3]| c.iter().copied().fold(0.0f32, f32::max);
    let mut coefficient = |field: &str, key: &str, c: [f32; 3]| -> f64 {
        let v = max3(c);
        let v = if v.is_finite() { v } else { 0.0 };
        if v > 1.0 {
            notes.push(format!("MTL {field} = {v} clamped to 1 for {key}"));
            1.0
        } else {
            v as f64
        }
    };
    let kd_raw = max3(m.kd);
    let kd = coefficient("Kd", "kd", m.kd);
    let ka = coefficient("Ka", "ka", m.ka);
    let ks = coefficient("Ks", "ks", m.ks);
    let color = if kd_raw > 0.0 && kd_raw.is_finite() {
        m.kd.map(|c| (c.max(0.0) / kd_raw) as f64)
    } else {
        [0.0; 3]
    };
    let n =
        m.ns.filter(|n| n.is_finite())
            .map_or(32.0, |n| n.clamp(0.0, 10000.0) as f64);
    let params = ParamSet::new()
        .with("color", ParamValue::Color(color))
        .with("ka", ParamValue::Float(ka))
        .with("kd", ParamValue::Float(kd))
        .with("ks", ParamValue::Float(ks))
        .with("n", ParamValue::Float(n));
    (params, notes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mtl_maps_to_phong() {
        let m = MtlMaterial {
            name: "red".into(),
            ka: [0.1, 0.05, 0.05],
            kd: [0.6, 0.3, 0.15],
            ks: [0.3, 0.3, 0.3],
            ns: Some(50.0),
            maps: Default::default(),
        };
        let (p, notes) = phong_params(&m);
        assert!(notes.is_empty());
        assert_eq!(p.get("kd"), Some(&ParamValue::Float(0.6f32 as f64)));
        match p.get("color") {
            Some(ParamValue::Color(c)) => {
                assert!((c[0] - 1.0).abs() < 1e-6 && (c[1] - 0.5).abs() < 1e-6);
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(p.get("n"), Some(&ParamValue::Float(50.0)));
    }

    #[test]
    fn embedded_cornell_box_loads() {
        let obj = load(&locate("data:cornell_box.obj", Path::new("."))).unwrap();
        let names: Vec<&str> = obj.parts.iter().map(|p| p.name.as_str()).collect();
        for expected in [
            "floor",
            "light",
            "ceiling",
            "back_wall",
            "left_wall",
            "tall_block",
        ] {
            assert!(names.contains(&expected), "{names:?}");
        }
        assert!(obj.materials.is_empty());
    }

    #[test]
    fn missing_files_name_the_path() {
        let err = load(&locate("nowhere/x.obj", Path::new("/tmp/base"))).unwrap_err();
        assert!(err.contains("/tmp/base/nowhere/x.obj"), "{err}");
        let err = load(&locate("data:nothing.obj", Path::new("."))).unwrap_err();
        assert!(err.contains("nothing.obj"), "{err}");
    }
}
