//! `shape = "obj"`: an OBJ file's parts as scene objects, each with the scene material the
//! object's `materials` table maps it to, or its MTL material as a `phong` material (maps
//! included, see `mtl_maps.rs`). A file is read once per normal choice; its meshes carry
//! MikkTSpace tangents wherever they have UVs.

use super::objects::NormalChoice;
use super::{quoted_list, span_of, Ctx, Resolver, Result, DEFAULT_CREASE_DEG};
use crate::normals::{clean, compute_normals, Weighting};
use crate::obj;
use crate::raw::RawObject;
use lustre_core::material::Material;
use lustre_core::math::Mat4;
use lustre_core::mesh::{Object, TriangleMesh};
use std::collections::HashMap;
use std::ops::Range;
use std::sync::Arc;
use toml::Spanned;

pub(super) struct LoadedObj {
    parts: Vec<(String, Option<usize>, Arc<TriangleMesh>)>,
    materials: Vec<obj::MtlMaterial>,
    dropped: usize,
}

impl Resolver<'_> {
    pub(super) fn obj_object(
        &mut self,
        ctx: &Ctx,
        raw: &Spanned<RawObject>,
        name: &str,
        transform: Mat4,
        material: Option<usize>,
        objects: &mut Vec<Object>,
    ) -> Result<()> {
        let o = raw.get_ref();
        self.only_fields(ctx, "obj", o, &["file", "materials"])?;
        let Some(file) = &o.file else {
            return Err(self.err(
                span_of(raw),
                format!(
                    "{}: shape \"obj\" needs \"file\" (a path relative to the scene file)",
                    ctx.0
                ),
            ));
        };
        let location = obj::locate(file.get_ref(), self.base_dir);
        let normals = match self.normal_options(ctx, o)? {
            NormalChoice::Own => None,
            NormalChoice::Computed(w, c) => Some((w, c)),
            NormalChoice::Exact => {
                let span = o.normals.as_ref().map_or_else(|| span_of(raw), span_of);
                return Err(self.err(
                    span,
                    format!(
                        "{}: \"exact\" needs the surface a shape was cut from; an OBJ mesh \
                         has none (use \"file\", \"angle\" or \"area\")",
                        ctx.field("normals")
                    ),
                ));
            }
        };
        let cache_key = format!("{}|{normals:?}", location.describe());
        let loaded = match self.obj_files.get(&cache_key) {
            Some(l) => l.clone(),
            None => {
                let (data, notes) = match self.provided.get(file.get_ref()) {
                    Some(held) => (held.clone(), Vec::new()),
                    None => crate::formats::load_mesh(&location)
                        .map_err(|m| self.field_err(ctx, "file", file, m))?,
                };
                for note in notes {
                    self.warn(span_of(file), format!("{}: {note}", ctx.0));
                }
                let loaded = Arc::new(build_obj(data, normals));
                self.obj_files.insert(cache_key, loaded.clone());
                loaded
            }
        };
        if loaded.dropped > 0 {
            self.warn(
                span_of(file),
                format!(
                    "{}: {} degenerate triangle(s) dropped",
                    ctx.0, loaded.dropped
                ),
            );
        }
        if loaded.parts.is_empty() {
            return Err(self.field_err(
                ctx,
                "file",
                file,
                format!("'{}' has no triangles", location.describe()),
            ));
        }
        // Scene materials for the OBJ's materials and groups.
        let mut mapping: HashMap<String, usize> = HashMap::new();
        if let Some(map) = &o.materials {
            for (key, target) in map.get_ref() {
                let known = loaded.parts.iter().any(|(n, _, _)| n == key)
                    || loaded.materials.iter().any(|m| &m.name == key);
                if !known {
                    let mut names: Vec<&str> =
                        loaded.parts.iter().map(|(n, _, _)| n.as_str()).collect();
                    names.extend(loaded.materials.iter().map(|m| m.name.as_str()));
                    names.sort_unstable();
                    names.dedup();
                    return Err(self.field_err(
                        ctx,
                        "materials",
                        target,
                        format!(
                            "'{}' has no material or object named \"{key}\" (it has: {})",
                            location.describe(),
                            quoted_list(&names)
                        ),
                    ));
                }
                let index = self.material_ref(ctx, &format!("materials.{key}"), target)?;
                mapping.insert(key.clone(), index);
            }
        }
        let mut mtl_materials: HashMap<usize, usize> = HashMap::new();
        for (part_name, mtl, mesh) in &loaded.parts {
            let by_mtl = mtl.and_then(|i| mapping.get(&loaded.materials[i].name).copied());
            let index = match (by_mtl, mapping.get(part_name)) {
                (Some(i), _) | (None, Some(&i)) => i,
                (None, None) => match (mtl, material) {
                    (Some(i), _) => match mtl_materials.get(i) {
                        Some(&m) => m,
                        None => {
                            let m =
                                self.mtl_material(ctx, name, &loaded.materials[*i], span_of(file))?;
                            mtl_materials.insert(*i, m);
                            m
                        }
                    },
                    (None, Some(m)) => m,
                    (None, None) => self.default_material(),
                },
            };
            objects.push(Object {
                name: format!("{name}/{part_name}"),
                mesh: mesh.clone(),
                transform,
                material: index,
            });
        }
        Ok(())
    }

    /// An MTL material as a `phong` scene material named `OBJECT/MTLNAME`.
    pub(super) fn mtl_material(
        &mut self,
        ctx: &Ctx,
        object: &str,
        mtl: &obj::MtlMaterial,
        span: Range<usize>,
    ) -> Result<usize> {
        let name = format!("{object}/{}", mtl.name);
        if let Some(&i) = self.material_index.get(&name) {
            return Ok(i);
        }
        let (params, notes) = obj::phong_params(mtl);
        let info = lustre_models::find("phong").ok_or_else(|| {
            self.err(
                span.clone(),
                format!(
                    "{}: the phong model is not available for MTL materials",
                    ctx.0
                ),
            )
        })?;
        let built = info.instantiate(&params).map_err(|e| {
            self.err(
                span.clone(),
                format!("{}: MTL material \"{}\": {e}", ctx.0, mtl.name),
            )
        })?;
        for note in notes.iter().chain(&built.warnings) {
            self.warn(
                span.clone(),
                format!("material \"{name}\" (from MTL): {note}"),
            );
        }
        let (textures, relief) =
            self.mtl_maps(ctx, &mtl.name, &mtl.maps, info, &params, span.clone())?;
        self.material_index
            .insert(name.clone(), self.materials.len());
        let mut material = Material::single(&name, info.key, built.brdf);
        material.textures = textures.map(Arc::new);
        material.relief = relief.map(Arc::new);
        self.materials.push(material);
        Ok(self.materials.len() - 1)
    }
}

fn build_obj(data: obj::ObjFile, normals: Option<(Weighting, f64)>) -> LoadedObj {
    let mut dropped = 0;
    let parts = data
        .parts
        .into_iter()
        .filter_map(|mut part| {
            dropped += clean(&mut part.mesh);
            if part.mesh.indices.is_empty() {
                return None;
            }
            let mesh = match normals {
                None if part.has_normals => part.mesh,
                None => compute_normals(
                    &part.mesh,
                    Weighting::Angle,
                    (DEFAULT_CREASE_DEG as f32).to_radians(),
                ),
                Some((w, crease)) => compute_normals(&part.mesh, w, (crease as f32).to_radians()),
            };
            let mut mesh = mesh;
            clean(&mut mesh);
            // With UVs, the tangents are MikkTSpace's (what normal maps are baked against).
            if let Some(t) = crate::tangents::mikktspace_tangents(&mesh) {
                mesh.tangents = Some(t);
            }
            Some((part.name, part.material, Arc::new(mesh)))
        })
        .collect();
    LoadedObj {
        parts,
        materials: data.materials,
        dropped,
    }
}
