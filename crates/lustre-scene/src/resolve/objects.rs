//! `[[object]]`: generated shapes, computed normals, transforms composed in the order
//! written, and OBJ files with their MTL materials. Identical shapes share one mesh.

use super::{
    number, quoted_list, span_of, Ctx, Resolver, Result, DEFAULT_CREASE_DEG, MAX_SHAPE_TRIANGLES,
};

use crate::exact_normals;
use crate::normals::{clean, compute_normals, Weighting};
use crate::obj;
use crate::raw::{RawObject, RawStep};
use crate::shapes;
use crate::teapot;
use crate::transform::{compose, Step};
use lustre_core::light::{AreaLight, AreaShape};
use lustre_core::material::Material;
use lustre_core::math::{Mat3, Mat4, Vec2, Vec3};
use lustre_core::mesh::{Object, TriangleMesh};
use std::collections::HashMap;
use std::ops::Range;
use std::sync::Arc;
use toml::Spanned;

/// Where an object's vertex normals come from (`normals`, `crease_angle`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum NormalChoice {
    /// The shape's (or the file's) own.
    Own,
    /// Averaged from the faces, with this weighting and crease angle in degrees.
    Computed(Weighting, f64),
    /// The exact surface's at the vertices (see [`crate::exact_normals`]).
    Exact,
}

pub(super) struct LoadedObj {
    parts: Vec<(String, Option<usize>, Arc<TriangleMesh>)>,
    materials: Vec<obj::MtlMaterial>,
    dropped: usize,
}

impl Resolver<'_> {
    pub(super) fn object(
        &mut self,
        raw: &Spanned<RawObject>,
        index: usize,
        objects: &mut Vec<Object>,
        area_lights: &mut Vec<AreaLight>,
    ) -> Result<()> {
        let o = raw.get_ref();
        let name = o
            .name
            .as_ref()
            .map_or_else(|| format!("object {}", index + 1), |n| n.get_ref().clone());
        let ctx = Ctx::named("object", &name);
        let transform = self.transform(&ctx, &o.transform)?;
        let material = match &o.material {
            Some(m) => Some(self.material_ref(&ctx, "material", m)?),
            None => None,
        };
        let emission = match &o.emission {
            Some(e) => Some(self.light_color(&ctx, "emission", e)?),
            None => None,
        };
        if let (Some(two_sided), None) = (&o.two_sided, &emission) {
            return Err(self.field_err(
                &ctx,
                "two_sided",
                two_sided,
                "applies only to an emissive object (one with \"emission\")",
            ));
        }
        let first_new = objects.len();
        if matches!(o.shape.get_ref().as_str(), "obj" | "mesh") {
            self.obj_object(&ctx, raw, &name, transform, material, objects)?;
        } else {
            let mesh = self.shape(&ctx, raw)?;
            let material = match material {
                Some(m) => m,
                None => self.default_material(),
            };
            objects.push(Object {
                name: name.clone(),
                mesh,
                transform,
                material,
            });
        }
        self.warn_missing_uvs(raw, &objects[first_new..]);
        self.relief_tangents(raw, &mut objects[first_new..]);
        if let Some(color) = emission {
            for (i, obj) in objects.iter().enumerate().skip(first_new) {
                area_lights.push(AreaLight {
                    name: obj.name.clone(),
                    shape: AreaShape::Mesh { object: i },
                    color: color.clone(),
                    radiance: 1.0,
                    two_sided: o.two_sided.as_ref().is_some_and(|b| *b.get_ref()),
                });
            }
        }
        Ok(())
    }

    pub(super) fn transform(&self, ctx: &Ctx, steps: &[Spanned<RawStep>]) -> Result<Mat4> {
        let mut out = Vec::with_capacity(steps.len());
        for raw in steps {
            let s = raw.get_ref();
            let given = [
                s.translate.is_some(),
                s.rotate.is_some(),
                s.scale.is_some(),
                s.matrix.is_some(),
            ]
            .iter()
            .filter(|g| **g)
            .count();
            if given != 1 {
                return Err(self.err(span_of(raw), format!("{}: each step is exactly one of {{translate = [x, y, z]}}, {{rotate = {{axis = [x, y, z], angle = degrees}}}}, {{scale = s or [x, y, z]}}, {{matrix = [[4 numbers] x 4 rows]}}; this one has {given}", ctx.field("transform"))));
            }
            let step = if let Some(t) = &s.translate {
                Step::Translate(self.vec3(ctx, "translate", t)?)
            } else if let Some(r) = &s.rotate {
                let rot = r.get_ref();
                let axis = self.direction(ctx, "axis", &rot.axis)?;
                let angle = self.finite(ctx, "angle", &rot.angle)?;
                Step::Rotate {
                    axis,
                    angle_deg: angle as f32,
                }
            } else if let Some(v) = &s.scale {
                let factors = match v.get_ref() {
                    toml::Value::Float(_) | toml::Value::Integer(_) => {
                        number(v.get_ref()).map(|x| [x; 3])
                    }
                    toml::Value::Array(a) if a.len() == 3 => {
                        let n: Option<Vec<f64>> = a.iter().map(number).collect();
                        n.map(|n| [n[0], n[1], n[2]])
                    }
                    _ => None,
                };
                let Some(f) = factors else {
                    return Err(self.field_err(ctx, "scale", v, "expected a number or [x, y, z]"));
                };
                if !f
                    .iter()
                    .all(|x| (*x as f32).is_finite() && *x as f32 != 0.0)
                {
                    return Err(self.field_err(
                        ctx,
                        "scale",
                        v,
                        format!("factors must be finite and non-zero, got {f:?}"),
                    ));
                }
                Step::Scale(Vec3::new(f[0] as f32, f[1] as f32, f[2] as f32))
            } else {
                let v = s.matrix.as_ref().expect("one step kind is given");
                let rows = matrix_rows(v.get_ref()).ok_or_else(|| {
                    self.field_err(
                        ctx,
                        "matrix",
                        v,
                        "expected 4 rows of 4 finite numbers (row-major), or 16 numbers",
                    )
                })?;
                if rows[3] != [0.0, 0.0, 0.0, 1.0] {
                    return Err(self.field_err(
                        ctx,
                        "matrix",
                        v,
                        "the last row must be [0, 0, 0, 1] (an affine transform)",
                    ));
                }
                let m = Step::Matrix(rows).matrix();
                if !(Mat3::from_mat4(m).determinant().abs() > 1e-12) {
                    return Err(self.field_err(
                        ctx,
                        "matrix",
                        v,
                        "is singular (its 3x3 part has determinant 0)",
                    ));
                }
                Step::Matrix(rows)
            };
            out.push(step);
        }
        let m = compose(&out);
        if !m.is_finite() || !(Mat3::from_mat4(m).determinant().abs() > 1e-20) {
            let span = steps.first().map_or(0..0, span_of);
            return Err(self.err(
                span,
                format!(
                    "{}: the composed transform is degenerate",
                    ctx.field("transform")
                ),
            ));
        }
        Ok(m)
    }

    /// Generated shapes: sphere, plane, quad, box, cylinder, cone, revolution, teapot.
    pub(super) fn shape(
        &mut self,
        ctx: &Ctx,
        raw: &Spanned<RawObject>,
    ) -> Result<Arc<TriangleMesh>> {
        let o = raw.get_ref();
        const SHAPES: [&str; 10] = [
            "sphere",
            "plane",
            "quad",
            "box",
            "cylinder",
            "cone",
            "revolution",
            "teapot",
            "obj",
            "mesh",
        ];
        let shape = self.choice(ctx, "shape", &o.shape, &SHAPES, |s| {
            SHAPES.contains(&s).then(|| s.to_string())
        })?;
        let allowed: &[&str] = match shape.as_str() {
            "sphere" => &["radius", "segments"],
            "plane" | "quad" | "box" => &["size"],
            "cylinder" | "cone" => &["radius", "height", "segments", "caps"],
            "revolution" => &["profile", "segments"],
            _ => &["level"],
        };
        self.only_fields(ctx, &shape, o, allowed)?;
        let mut key = shape.clone();
        let mesh = match shape.as_str() {
            "sphere" => {
                let radius = self.opt_positive(ctx, "radius", &o.radius, 1.0)?;
                let (u, v) =
                    match &o.segments {
                        Some(s) => match s.get_ref() {
                            toml::Value::Integer(n) => (*n, (*n / 2).max(2)),
                            toml::Value::Array(a) if a.len() == 2 => {
                                match (a[0].as_integer(), a[1].as_integer()) {
                                    (Some(u), Some(v)) => (u, v),
                                    _ => return Err(self.field_err(
                                        ctx,
                                        "segments",
                                        s,
                                        "expected an integer or [around, pole_to_pole] integers",
                                    )),
                                }
                            }
                            _ => {
                                return Err(self.field_err(
                                    ctx,
                                    "segments",
                                    s,
                                    "expected an integer or [around, pole_to_pole] integers",
                                ))
                            }
                        },
                        None => (48, 24),
                    };
                let seg_span = o.segments.as_ref().map_or(span_of(raw), span_of);
                if !(3..=100_000).contains(&u) || !(2..=100_000).contains(&v) {
                    return Err(self.err(seg_span, format!("{}: [{u}, {v}] is out of range (around in [3, 100000], pole to pole in [2, 100000])", ctx.field("segments"))));
                }
                self.triangle_budget(ctx, seg_span.clone(), 2 * u as u64 * v as u64)?;
                key += &format!("|{radius}|{u}|{v}");
                self.cached(&key, || shapes::uv_sphere(radius, u as u32, v as u32))
            }
            "plane" | "quad" => {
                let default = if shape == "plane" { 10.0 } else { 1.0 };
                let size = self.size::<2>(ctx, &o.size, default)?;
                key += &format!("|{size:?}");
                self.cached(&key, || shapes::quad(Vec2::new(size[0], size[1])))
            }
            "box" => {
                let size = self.size::<3>(ctx, &o.size, 1.0)?;
                key += &format!("|{size:?}");
                self.cached(&key, || shapes::cuboid(Vec3::from_array(size)))
            }
            "cylinder" | "cone" => {
                let radius = self.opt_positive(ctx, "radius", &o.radius, 1.0)?;
                let height = self.opt_positive(ctx, "height", &o.height, 1.0)?;
                let segments = self.segments_1d(ctx, raw, 32)?;
                let caps = o.caps.as_ref().is_none_or(|c| *c.get_ref());
                key += &format!("|{radius}|{height}|{segments}|{caps}");
                if shape == "cylinder" {
                    self.cached(&key, || shapes::cylinder(radius, height, segments, caps))
                } else {
                    self.cached(&key, || shapes::cone(radius, height, segments, caps))
                }
            }
            "revolution" => {
                let Some(profile) = &o.profile else {
                    return Err(self.err(
                        span_of(raw),
                        format!("{}: a revolution needs \"profile\" = [[r, z], ...]", ctx.0),
                    ));
                };
                if profile.get_ref().len() < 2 {
                    return Err(self.field_err(
                        ctx,
                        "profile",
                        profile,
                        "needs at least 2 points [r, z]",
                    ));
                }
                let mut points = Vec::new();
                for p in profile.get_ref() {
                    let [r, z] = *p.get_ref();
                    if !((r as f32).is_finite() && (z as f32).is_finite()) {
                        return Err(self.field_err(
                            ctx,
                            "profile",
                            p,
                            format!("point [{r}, {z}] must be finite"),
                        ));
                    }
                    if r < 0.0 {
                        return Err(self.field_err(
                            ctx,
                            "profile",
                            p,
                            format!("point [{r}, {z}]: the radius r must not be negative"),
                        ));
                    }
                    points.push(Vec2::new(r as f32, z as f32));
                }
                let segments = self.segments_1d(ctx, raw, 48)?;
                self.triangle_budget(
                    ctx,
                    span_of(profile),
                    2 * segments as u64 * points.len() as u64,
                )?;
                // The profile's own corners decide the normals: computed with a crease,
                // unless the profile is read as a smooth curve (`normals = "exact"`).
                let (weighting, crease) = match self.normal_options(ctx, o)? {
                    NormalChoice::Exact => {
                        return Ok(Arc::new(exact_normals::revolution(&points, segments)))
                    }
                    NormalChoice::Computed(w, c) => (w, c),
                    NormalChoice::Own => (Weighting::Angle, DEFAULT_CREASE_DEG),
                };
                let mut m = shapes::revolution(&points, segments);
                clean(&mut m);
                let mut m = compute_normals(&m, weighting, (crease as f32).to_radians());
                clean(&mut m);
                return Ok(Arc::new(m));
            }
            _ => {
                let level = match &o.level {
                    Some(l) => self.int(ctx, "level", l, 1, 64)?,
                    None => 8,
                };
                key += &format!("|{level}");
                if matches!(self.normal_options(ctx, o)?, NormalChoice::Exact) {
                    key += "|exact";
                    return Ok(self.cached(&key, || exact_normals::teapot(level as u32)));
                }
                self.cached(&key, || teapot::teapot(level as u32))
            }
        };
        // Recompute normals when asked; every other shape's own normals are the exact ones.
        match self.normal_options(ctx, o)? {
            NormalChoice::Own | NormalChoice::Exact => Ok(mesh),
            NormalChoice::Computed(weighting, crease) => {
                key += &format!("|normals {weighting:?} {crease}");
                let base = mesh;
                Ok(self.cached(&key, || {
                    let mut m = compute_normals(&base, weighting, (crease as f32).to_radians());
                    clean(&mut m);
                    m
                }))
            }
        }
    }

    /// A mesh without UVs under a material that needs them: an anisotropic model then runs
    /// in a frame from the normal alone, and a texture reads one value everywhere.
    fn warn_missing_uvs(&mut self, raw: &Spanned<RawObject>, placed: &[Object]) {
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

    pub(super) fn cached(
        &mut self,
        key: &str,
        build: impl FnOnce() -> TriangleMesh,
    ) -> Arc<TriangleMesh> {
        if let Some(m) = self.meshes.get(key) {
            return m.clone();
        }
        let mut mesh = build();
        clean(&mut mesh);
        let mesh = Arc::new(mesh);
        self.meshes.insert(key.to_string(), mesh.clone());
        mesh
    }

    pub(super) fn triangle_budget(
        &self,
        ctx: &Ctx,
        span: Range<usize>,
        triangles: u64,
    ) -> Result<()> {
        if triangles > MAX_SHAPE_TRIANGLES {
            return Err(self.err(
                span,
                format!(
                    "{}: {triangles} triangles exceed the limit of {MAX_SHAPE_TRIANGLES} per shape",
                    ctx.0
                ),
            ));
        }
        Ok(())
    }

    pub(super) fn only_fields(
        &self,
        ctx: &Ctx,
        shape: &str,
        o: &RawObject,
        allowed: &[&str],
    ) -> Result<()> {
        let given: [(&str, Option<Range<usize>>); 9] = [
            ("radius", o.radius.as_ref().map(span_of)),
            ("segments", o.segments.as_ref().map(span_of)),
            ("size", o.size.as_ref().map(span_of)),
            ("height", o.height.as_ref().map(span_of)),
            ("caps", o.caps.as_ref().map(span_of)),
            ("profile", o.profile.as_ref().map(span_of)),
            ("level", o.level.as_ref().map(span_of)),
            ("file", o.file.as_ref().map(span_of)),
            ("materials", o.materials.as_ref().map(span_of)),
        ];
        for (field, span) in given {
            if let Some(span) = span {
                if !allowed.contains(&field) {
                    let takes = if allowed.is_empty() {
                        "none".to_string()
                    } else {
                        allowed.join(", ")
                    };
                    return Err(self.err(
                        span,
                        format!(
                            "{}: does not apply to shape \"{shape}\" (it takes: {takes})",
                            ctx.field(field)
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    pub(super) fn opt_positive(
        &self,
        ctx: &Ctx,
        field: &str,
        v: &Option<Spanned<f64>>,
        default: f32,
    ) -> Result<f32> {
        match v {
            Some(v) => self.positive(ctx, field, v),
            None => Ok(default),
        }
    }

    pub(super) fn segments_1d(
        &self,
        ctx: &Ctx,
        raw: &Spanned<RawObject>,
        default: u32,
    ) -> Result<u32> {
        let Some(s) = &raw.get_ref().segments else {
            return Ok(default);
        };
        match s.get_ref().as_integer() {
            Some(n) if (3..=100_000).contains(&n) => Ok(n as u32),
            Some(n) => Err(self.field_err(
                ctx,
                "segments",
                s,
                format!("{n} is out of range [3, 100000]"),
            )),
            None => Err(self.field_err(ctx, "segments", s, "expected an integer")),
        }
    }

    /// `size = s` (every side) or `size = [x, y(, z)]`, positive and finite.
    pub(super) fn size<const N: usize>(
        &self,
        ctx: &Ctx,
        v: &Option<Spanned<toml::Value>>,
        default: f32,
    ) -> Result<[f32; N]> {
        let Some(v) = v else {
            return Ok([default; N]);
        };
        let numbers: Option<Vec<f64>> = match v.get_ref() {
            toml::Value::Array(a) if a.len() == N => a.iter().map(number).collect(),
            other => number(other).map(|x| vec![x; N]),
        };
        let Some(numbers) = numbers else {
            return Err(self.field_err(
                ctx,
                "size",
                v,
                format!("expected a number or an array of {N} numbers"),
            ));
        };
        if !numbers.iter().all(|x| (*x as f32).is_finite() && *x > 0.0) {
            return Err(self.field_err(
                ctx,
                "size",
                v,
                format!("sides must be finite and greater than 0, got {numbers:?}"),
            ));
        }
        let mut out = [0.0; N];
        for (o, x) in out.iter_mut().zip(numbers) {
            *o = x as f32;
        }
        Ok(out)
    }

    /// `normals` and `crease_angle`.
    pub(super) fn normal_options(&self, ctx: &Ctx, o: &RawObject) -> Result<NormalChoice> {
        let crease = match &o.crease_angle {
            Some(c) => {
                let a = self.finite(ctx, "crease_angle", c)?;
                if !(0.0..=180.0).contains(&a) {
                    return Err(self.field_err(
                        ctx,
                        "crease_angle",
                        c,
                        format!("{a} is out of range [0, 180] degrees"),
                    ));
                }
                Some(a)
            }
            None => None,
        };
        let names = ["file", "exact", "area", "angle"];
        let (mode, exact) = match &o.normals {
            Some(n) => self.choice(ctx, "normals", n, &names, |m| match m {
                "file" => Some((None, false)),
                "exact" => Some((None, true)),
                "area" => Some((Some(Weighting::Area), false)),
                "angle" => Some((Some(Weighting::Angle), false)),
                _ => None,
            })?,
            None => (crease.map(|_| Weighting::Angle), false),
        };
        if let (None, Some(c)) = (mode, &o.crease_angle) {
            return Err(self.field_err(
                ctx,
                "crease_angle",
                c,
                "applies to computed normals (normals = \"angle\" or \"area\")",
            ));
        }
        Ok(match mode {
            Some(w) => NormalChoice::Computed(w, crease.unwrap_or(DEFAULT_CREASE_DEG)),
            None if exact => NormalChoice::Exact,
            None => NormalChoice::Own,
        })
    }

    // ---- OBJ ------------------------------------------------------------------------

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

/// `[[a, b, c, d], x 4]` or 16 numbers, row-major, all finite.
fn matrix_rows(v: &toml::Value) -> Option<[[f32; 4]; 4]> {
    let toml::Value::Array(a) = v else {
        return None;
    };
    let flat: Vec<f64> = if a.len() == 16 {
        a.iter().map(number).collect::<Option<_>>()?
    } else if a.len() == 4 {
        let mut flat = Vec::with_capacity(16);
        for row in a {
            let toml::Value::Array(r) = row else {
                return None;
            };
            if r.len() != 4 {
                return None;
            }
            for x in r {
                flat.push(number(x)?);
            }
        }
        flat
    } else {
        return None;
    };
    if !flat.iter().all(|x| (*x as f32).is_finite()) {
        return None;
    }
    let mut rows = [[0.0f32; 4]; 4];
    for (i, x) in flat.iter().enumerate() {
        rows[i / 4][i % 4] = *x as f32;
    }
    Some(rows)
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matrix_forms() {
        let nested: toml::Value =
            toml::from_str::<toml::Table>("m = [[1,0,0,2],[0,1,0,3],[0,0,1,4],[0,0,0,1]]").unwrap()
                ["m"]
                .clone();
        let flat: toml::Value =
            toml::from_str::<toml::Table>("m = [1,0,0,2, 0,1,0,3, 0,0,1,4, 0,0,0,1]").unwrap()["m"]
                .clone();
        assert_eq!(matrix_rows(&nested), matrix_rows(&flat));
        assert_eq!(matrix_rows(&nested).unwrap()[1][3], 3.0);
    }
}
