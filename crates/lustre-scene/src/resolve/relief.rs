//! A material's `normal_map` or `bump`: the shading normal varied over the surface
//! (`lustre_core::texture::relief`; docs/textures.md has the syntax).
//!
//! ```toml
//! normal_map = { image = "bricks_normal.png", strength = 1.0, convention = "opengl" }
//! bump = { image = "bricks_height.png", height = 0.02 }
//! ```
//!
//! Either takes the fields of an image or pattern texture besides its own; a normal map
//! may also be a constant colour `[r, g, b]`. They belong to the material (not to a lobe):
//! every lobe is shaded with the one perturbed normal.

use super::{number, quoted_list, span_of, Ctx, Resolver, Result};
use crate::raw::{FreeTable, RawObject};
use lustre_core::mesh::Object;
use lustre_core::texture::relief::{NormalConvention, Relief};
use lustre_core::texture::Texture;
use std::ops::Range;
use std::sync::Arc;
use toml::Spanned;

/// The material keys that hold a relief, not a model parameter.
pub(super) const RELIEF_KEYS: [&str; 2] = ["normal_map", "bump"];

impl Resolver<'_> {
    /// A mesh without UVs under a material that needs them: an anisotropic model then runs
    /// in a frame from the normal alone, and a texture reads one value everywhere.
    pub(super) fn warn_missing_uvs(&mut self, raw: &Spanned<RawObject>, placed: &[Object]) {
        for obj in placed {
            if obj.mesh.uvs.is_some() {
                continue;
            }
            let Some(m) = self.materials.get(obj.material) else {
                continue;
            };
            let anisotropic = lustre_core::brdf::Brdf::lobes(m)
                .contains(lustre_core::brdf::LobeFlags::ANISOTROPIC);
            let (name, textured) = (m.name.clone(), m.textures.is_some());
            if anisotropic {
                let frame = if obj.mesh.tangents.is_some() {
                    "its tangents run around the object's z axis (z x n)"
                } else {
                    "its tangent is an arbitrary direction perpendicular to the normal (from the normal alone)"
                };
                self.warn(
                    span_of(raw),
                    format!(
                        "object \"{}\": the anisotropic material \"{}\" is on a mesh without UVs, so {frame}; give the mesh texture coordinates for tangents from MikkTSpace",
                        crate::limits::echo(&obj.name),
                        crate::limits::echo(&name)
                    ),
                );
            }
            if textured {
                self.warn(
                    span_of(raw),
                    format!(
                        "object \"{}\": the textured material \"{}\" is on a mesh without UVs, so its textures read their value at UV (0, 0) everywhere",
                        crate::limits::echo(&obj.name),
                        crate::limits::echo(&name)
                    ),
                );
            }
        }
    }

    /// Objects whose material has a relief: a mesh with UVs gets MikkTSpace tangents (the
    /// frame normal maps are baked against; a built-in shape's own tangents circle its z
    /// axis), and a mesh without UVs a warning that its map is ignored.
    pub(super) fn relief_tangents(&mut self, raw: &Spanned<RawObject>, placed: &mut [Object]) {
        for obj in placed {
            let Some(m) = self.materials.get(obj.material) else {
                continue;
            };
            let Some(relief) = &m.relief else {
                continue;
            };
            if obj.mesh.uvs.is_none() {
                let what = match relief.as_ref() {
                    Relief::NormalMap { .. } => "normal map",
                    Relief::Bump { .. } => "bump map",
                };
                let message = format!(
                    "object \"{}\": the material \"{}\" has a {what}, but the mesh has no UVs to read it at: the map is ignored",
                    crate::limits::echo(&obj.name),
                    crate::limits::echo(&m.name)
                );
                self.warn(span_of(raw), message);
                continue;
            }
            let key = Arc::as_ptr(&obj.mesh) as usize;
            if let Some((_, mesh)) = self.relief_meshes.get(&key) {
                obj.mesh = mesh.clone();
                continue;
            }
            let Some(tangents) = crate::tangents::mikktspace_tangents(&obj.mesh) else {
                continue;
            };
            let mut mesh = obj.mesh.as_ref().clone();
            mesh.tangents = Some(tangents);
            let mesh = Arc::new(mesh);
            self.relief_meshes
                .insert(key, (obj.mesh.clone(), mesh.clone()));
            obj.mesh = mesh;
        }
    }

    /// The material's relief, if it gives one.
    pub(super) fn material_relief(&mut self, ctx: &Ctx, t: &FreeTable) -> Result<Option<Relief>> {
        let mut found: Option<(&Spanned<String>, &Spanned<toml::Value>)> = None;
        for (k, v) in &t.entries {
            if !RELIEF_KEYS.contains(&k.get_ref().as_str()) {
                continue;
            }
            if let Some((first, _)) = found {
                return Err(self.err(
                    span_of(k),
                    format!(
                        "{}: give either \"normal_map\" or \"bump\", not both (\"{}\" is given already)",
                        ctx.field(k.get_ref()),
                        first.get_ref()
                    ),
                ));
            }
            found = Some((k, v));
        }
        let Some((key, value)) = found else {
            return Ok(None);
        };
        let field = key.get_ref().as_str();
        let span = span_of(value);
        let relief = match (field, value.get_ref()) {
            ("normal_map", toml::Value::Array(a)) => {
                let c: Option<Vec<f64>> = a.iter().map(number).collect();
                match c {
                    Some(c) if c.len() == 3 && c.iter().all(|x| (0.0..=1.0).contains(x)) => {
                        Relief::NormalMap {
                            texture: Texture::constant([c[0], c[1], c[2]]),
                            strength: 1.0,
                            convention: NormalConvention::OpenGl,
                        }
                    }
                    _ => {
                        return Err(self.err(
                            span,
                            format!(
                                "{}: a constant normal is a colour [r, g, b] of numbers in [0, 1] (the flat normal is [0.5, 0.5, 1])",
                                ctx.field(field)
                            ),
                        ))
                    }
                }
            }
            ("normal_map", toml::Value::Table(table)) => {
                let mut table = table.clone();
                let strength =
                    self.relief_number(ctx, field, "strength", &mut table, 1.0, span.clone())?;
                let convention = match table.remove("convention") {
                    None => NormalConvention::OpenGl,
                    Some(toml::Value::String(s)) if NormalConvention::parse(&s).is_some() => {
                        NormalConvention::parse(&s).unwrap_or_default()
                    }
                    Some(_) => {
                        return Err(self.err(
                            span,
                            format!(
                                "{} field \"convention\": must be one of {} (green along +v, or along -v)",
                                ctx.field(field),
                                quoted_list(&NormalConvention::NAMES)
                            ),
                        ))
                    }
                };
                let texture = self.relief_texture(ctx, field, span.clone(), &table)?;
                // Texels are unit normals encoded in [0, 1]; a map outside (an EXR of signed
                // values) is clamped to it, with a warning.
                let (lo, hi) = texture.bounds();
                let (lo, hi) = (
                    lo.iter().cloned().fold(f64::INFINITY, f64::min),
                    hi.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
                );
                let texture = if lo >= 0.0 && hi <= 1.0 {
                    texture
                } else {
                    self.warn(
                        span,
                        format!(
                            "{}: the map's values span [{lo}, {hi}]; a normal map stores (n + 1) / 2 in [0, 1], so they are clamped to it",
                            ctx.field(field)
                        ),
                    );
                    Texture::Clamp {
                        input: Box::new(texture),
                        min: 0.0,
                        max: 1.0,
                    }
                };
                Relief::NormalMap {
                    texture,
                    strength: strength as f32,
                    convention,
                }
            }
            ("bump", toml::Value::Table(table)) => {
                let mut table = table.clone();
                let height =
                    self.relief_number(ctx, field, "height", &mut table, 1.0, span.clone())?;
                let texture = self.relief_texture(ctx, field, span, &table)?;
                Relief::Bump {
                    texture,
                    height: height as f32,
                }
            }
            _ => {
                let what = if field == "bump" {
                    "a height texture { image = \"h.png\", height = 0.01 }"
                } else {
                    "a texture { image = \"n.png\" } or a colour [r, g, b]"
                };
                return Err(self.err(span, format!("{}: must be {what}", ctx.field(field))));
            }
        };
        Ok(Some(relief))
    }

    /// The texture part of a relief table (its own fields taken out already).
    fn relief_texture(
        &mut self,
        ctx: &Ctx,
        field: &str,
        span: Range<usize>,
        table: &toml::Table,
    ) -> Result<Texture> {
        if !super::texture::is_texture(table) {
            return Err(self.err(
                span,
                format!(
                    "{}: needs an \"image\" or a \"texture\" (a pattern)",
                    ctx.field(field)
                ),
            ));
        }
        self.data_texture(ctx, field, span, table)
    }

    /// A finite number field of a relief table, removed from it.
    fn relief_number(
        &self,
        ctx: &Ctx,
        field: &str,
        key: &str,
        table: &mut toml::Table,
        default: f64,
        span: Range<usize>,
    ) -> Result<f64> {
        match table.remove(key) {
            None => Ok(default),
            Some(v) => match number(&v) {
                Some(x) if x.is_finite() && (x as f32).is_finite() && x.abs() <= 1e6 => Ok(x),
                _ => Err(self.err(
                    span,
                    format!(
                        "{} field \"{key}\": must be a finite number (at most 1e6 in size)",
                        ctx.field(field)
                    ),
                )),
            },
        }
    }
}
