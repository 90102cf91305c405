//! `[[object]]`: generated shapes, computed normals and transforms composed in the order
//! written (OBJ files are read in `obj_files.rs`). Identical shapes share one mesh.

use super::{number, span_of, Ctx, Resolver, Result, DEFAULT_CREASE_DEG, MAX_SHAPE_TRIANGLES};

use crate::exact_normals;
use crate::normals::{clean, compute_normals, Weighting};
use crate::raw::{RawObject, RawStep};
use crate::shapes;
use crate::teapot;
use crate::transform::{compose, Step};
use lustre_core::light::{AreaLight, AreaShape};
use lustre_core::math::{Mat3, Mat4, Vec2, Vec3};
use lustre_core::mesh::{Object, TriangleMesh};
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
