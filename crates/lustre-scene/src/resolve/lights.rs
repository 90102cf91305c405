//! `[[light]]`: the lecture's directional, point and spot lights, and area lights (quad,
//! disc, sphere). Fields that do not apply to a light's type are refused.

use super::{did_you_mean, limits, span_of, Ctx, Resolver, Result};

use crate::raw::{RawLight, Vec3Raw};
use lustre_core::light::{AreaLight, AreaShape, Falloff, Light, LightKind, SpotProfile};
use lustre_core::shading::Convention;
use lustre_core::spectrum::Color;
use std::ops::Range;
use toml::Spanned;

/// The spot profiles a scene may name: see [`SpotProfile`].
const SPOT_PROFILES: [&str; 4] = ["opengl", "smooth", "linear_angle", "gltf"];

pub(super) enum LightOut {
    Classic(Light),
    Area(AreaLight),
}

impl Resolver<'_> {
    pub(super) fn light(
        &mut self,
        raw: &Spanned<RawLight>,
        index: usize,
        convention: Convention,
    ) -> Result<LightOut> {
        let l = raw.get_ref();
        let kind = l.kind.get_ref().as_str();
        const KINDS: [&str; 6] = ["directional", "point", "spot", "quad", "disc", "sphere"];
        let type_ctx = Ctx(format!("light {}", index + 1));
        self.choice(&type_ctx, "type", &l.kind, &KINDS, |k| {
            KINDS.contains(&k).then_some(())
        })?;
        let name = l.name.as_ref().map_or_else(
            || format!("{kind} light {}", index + 1),
            |n| n.get_ref().clone(),
        );
        let ctx = Ctx::named("light", &name);
        // Which optional fields this kind reads; any other that is given is a mistake.
        let allowed: &[&str] = match kind {
            "directional" => &["color", "intensity", "direction"],
            "point" => &["color", "intensity", "position", "falloff"],
            "spot" => &[
                "color",
                "intensity",
                "position",
                "direction",
                "look_at",
                "cutoff",
                "profile",
                "exponent",
                "inner_angle",
                "falloff",
            ],
            "quad" => &[
                "color",
                "radiance",
                "corner",
                "edge_u",
                "edge_v",
                "two_sided",
            ],
            "disc" => &[
                "color",
                "radiance",
                "center",
                "normal",
                "radius",
                "two_sided",
            ],
            _ => &["color", "radiance", "center", "radius", "two_sided"],
        };
        let given: [(&str, Option<Range<usize>>); 19] = [
            ("color", l.color.as_ref().map(span_of)),
            ("intensity", l.intensity.as_ref().map(span_of)),
            ("radiance", l.radiance.as_ref().map(span_of)),
            ("position", l.position.as_ref().map(span_of)),
            ("direction", l.direction.as_ref().map(span_of)),
            ("look_at", l.look_at.as_ref().map(span_of)),
            ("cutoff", l.cutoff.as_ref().map(span_of)),
            ("profile", l.profile.as_ref().map(span_of)),
            ("exponent", l.exponent.as_ref().map(span_of)),
            ("inner_angle", l.inner_angle.as_ref().map(span_of)),
            ("falloff", l.falloff.as_ref().map(span_of)),
            ("corner", l.corner.as_ref().map(span_of)),
            ("edge_u", l.edge_u.as_ref().map(span_of)),
            ("edge_v", l.edge_v.as_ref().map(span_of)),
            ("center", l.center.as_ref().map(span_of)),
            ("normal", l.normal.as_ref().map(span_of)),
            ("radius", l.radius.as_ref().map(span_of)),
            ("two_sided", l.two_sided.as_ref().map(span_of)),
            ("name", None),
        ];
        for (field, span) in given {
            if let Some(span) = span {
                if !allowed.contains(&field) {
                    let hint = if field == "intensity" {
                        " (area lights take \"radiance\")"
                    } else if field == "radiance" {
                        " (this light takes \"intensity\")"
                    } else {
                        ""
                    };
                    return Err(self.err(
                        span,
                        format!(
                            "{}: does not apply to a {kind} light{hint}; it takes: {}",
                            ctx.field(field),
                            allowed.join(", ")
                        ),
                    ));
                }
            }
        }
        let color = match &l.color {
            Some(c) => self.light_color(&ctx, "color", c)?,
            None => Color::WHITE,
        };
        let intensity = match &l.intensity {
            Some(v) => self.non_negative(&ctx, "intensity", v)?,
            None => 1.0,
        };
        let falloff = match &l.falloff {
            Some(v) => self.falloff(&ctx, v)?,
            None => Falloff::InverseSquare,
        };
        if convention == Convention::Radiometric && falloff != Falloff::InverseSquare {
            let span = l.falloff.as_ref().map_or(span_of(raw), span_of);
            self.warn(span, format!("{}: the scene uses the radiometric convention but this light's falloff is not the physical inverse square", ctx.0));
        }
        let required = |v: &Option<Vec3Raw>, field: &str| -> Result<Vec3Raw> {
            v.clone().ok_or_else(|| {
                self.err(
                    span_of(raw),
                    format!("{}: a {kind} light needs \"{field}\"", ctx.0),
                )
            })
        };
        let classic = |kind: LightKind| {
            Ok(LightOut::Classic(Light {
                name: name.clone(),
                kind,
                color: color.clone(),
                intensity,
                falloff,
            }))
        };
        let radiance = match &l.radiance {
            Some(v) => self.non_negative(&ctx, "radiance", v)?,
            None => 1.0,
        };
        let two_sided = l.two_sided.as_ref().is_some_and(|b| *b.get_ref());
        let area = |shape: AreaShape| {
            Ok(LightOut::Area(AreaLight {
                name: name.clone(),
                shape,
                color: color.clone(),
                radiance,
                two_sided,
            }))
        };
        match kind {
            "directional" => {
                let direction =
                    self.direction(&ctx, "direction", &required(&l.direction, "direction")?)?;
                classic(LightKind::Directional { direction })
            }
            "point" => {
                let position = self.vec3(&ctx, "position", &required(&l.position, "position")?)?;
                classic(LightKind::Point { position })
            }
            "spot" => {
                let position = self.vec3(&ctx, "position", &required(&l.position, "position")?)?;
                let direction = match (&l.direction, &l.look_at) {
                    (Some(d), None) => self.direction(&ctx, "direction", d)?,
                    (None, Some(t)) => {
                        let target = self.vec3(&ctx, "look_at", t)?;
                        (target - position).try_normalize().ok_or_else(|| {
                            self.field_err(&ctx, "look_at", t, "must differ from position")
                        })?
                    }
                    (Some(_), Some(t)) => {
                        return Err(self.field_err(
                            &ctx,
                            "look_at",
                            t,
                            "give either direction or look_at, not both",
                        ))
                    }
                    (None, None) => {
                        return Err(self.err(
                            span_of(raw),
                            format!("{}: a spot light needs \"direction\" or \"look_at\"", ctx.0),
                        ))
                    }
                };
                let cutoff = match &l.cutoff {
                    Some(c) => self.open_range(&ctx, "cutoff", c, 0.0, 180.0)?,
                    None => 30.0,
                };
                let profile_name = match &l.profile {
                    Some(p) => self.choice(&ctx, "profile", p, &SPOT_PROFILES, |n| {
                        SPOT_PROFILES.contains(&n).then(|| n.to_string())
                    })?,
                    None if l.inner_angle.is_some() => "smooth".to_string(),
                    None => "opengl".to_string(),
                };
                let profile = if profile_name != "opengl" {
                    if let Some(e) = &l.exponent {
                        return Err(self.field_err(&ctx, "exponent", e, "applies to the \"opengl\" profile only (the other profiles take inner_angle)"));
                    }
                    let inner = match &l.inner_angle {
                        Some(a) => {
                            let inner = self.non_negative(&ctx, "inner_angle", a)?;
                            if inner >= cutoff {
                                return Err(self.field_err(
                                    &ctx,
                                    "inner_angle",
                                    a,
                                    format!("{inner} must be less than the cutoff ({cutoff})"),
                                ));
                            }
                            inner
                        }
                        None => 0.75 * cutoff,
                    };
                    let inner_angle = inner.to_radians();
                    match profile_name.as_str() {
                        "linear_angle" => SpotProfile::LinearAngle { inner_angle },
                        "gltf" => SpotProfile::Gltf { inner_angle },
                        _ => SpotProfile::Smooth { inner_angle },
                    }
                } else {
                    if let Some(a) = &l.inner_angle {
                        return Err(self.field_err(&ctx, "inner_angle", a, "applies to the \"smooth\", \"linear_angle\" and \"gltf\" profiles only (the opengl profile takes exponent)"));
                    }
                    let exponent = match &l.exponent {
                        Some(e) => self.non_negative(&ctx, "exponent", e)?,
                        None => 0.0,
                    };
                    SpotProfile::OpenGl { exponent }
                };
                classic(LightKind::Spot {
                    position,
                    direction,
                    cutoff: cutoff.to_radians(),
                    profile,
                })
            }
            "quad" => {
                let corner = self.vec3(&ctx, "corner", &required(&l.corner, "corner")?)?;
                let eu_raw = required(&l.edge_u, "edge_u")?;
                let ev_raw = required(&l.edge_v, "edge_v")?;
                let edge_u = self.vec3(&ctx, "edge_u", &eu_raw)?;
                let edge_v = self.vec3(&ctx, "edge_v", &ev_raw)?;
                if !(edge_u.cross(edge_v).length() > 0.0) {
                    return Err(self.field_err(
                        &ctx,
                        "edge_v",
                        &ev_raw,
                        "edge_u and edge_v must be non-zero and not parallel",
                    ));
                }
                area(AreaShape::Quad {
                    corner,
                    edge_u,
                    edge_v,
                })
            }
            "disc" => {
                let center = self.vec3(&ctx, "center", &required(&l.center, "center")?)?;
                let normal = self.direction(&ctx, "normal", &required(&l.normal, "normal")?)?;
                let radius = self.area_radius(&ctx, raw, l)?;
                area(AreaShape::Disc {
                    center,
                    normal,
                    radius,
                })
            }
            _ => {
                let center = self.vec3(&ctx, "center", &required(&l.center, "center")?)?;
                let radius = self.area_radius(&ctx, raw, l)?;
                area(AreaShape::Sphere { center, radius })
            }
        }
    }

    pub(super) fn area_radius(
        &self,
        ctx: &Ctx,
        raw: &Spanned<RawLight>,
        l: &RawLight,
    ) -> Result<f32> {
        match &l.radius {
            Some(r) => self.positive(ctx, "radius", r),
            None => Err(self.err(span_of(raw), format!("{}: needs \"radius\"", ctx.0))),
        }
    }

    pub(super) fn falloff(&self, ctx: &Ctx, v: &Spanned<toml::Value>) -> Result<Falloff> {
        const NAMES: [&str; 2] = ["inverse_square", "none"];
        match v.get_ref() {
            toml::Value::String(s) => match s.as_str() {
                "inverse_square" => Ok(Falloff::InverseSquare),
                "none" => Ok(Falloff::None),
                other => {
                    let hint = did_you_mean(other, &NAMES);
                    Err(self.err(span_of(v), format!("{}: \"{}\" is not one of \"inverse_square\", \"none\" or a table {{ constant, linear, quadratic }}{hint}", ctx.field("falloff"), limits::echo(other))))
                }
            },
            toml::Value::Table(t) => {
                let mut k = [0.0f32; 3];
                for (key, value) in t {
                    let slot = match key.as_str() {
                        "constant" => 0,
                        "linear" => 1,
                        "quadratic" => 2,
                        _ => return Err(self.err(span_of(v), format!("{}: unknown field \"{key}\" (expected constant, linear, quadratic)", ctx.field("falloff")))),
                    };
                    let x = match value {
                        toml::Value::Float(f) => *f,
                        toml::Value::Integer(i) => *i as f64,
                        _ => return Err(self.err(span_of(v), format!("{}: \"{key}\" must be a number", ctx.field("falloff")))),
                    };
                    if !(x.is_finite() && x >= 0.0) {
                        return Err(self.err(span_of(v), format!("{}: \"{key}\" must be a finite number >= 0, got {x}", ctx.field("falloff"))));
                    }
                    k[slot] = x as f32;
                }
                if k[0] + k[1] + k[2] <= 0.0 {
                    return Err(self.err(span_of(v), format!("{}: constant, linear and quadratic cannot all be 0", ctx.field("falloff"))));
                }
                Ok(Falloff::Classic {
                    constant: k[0],
                    linear: k[1],
                    quadratic: k[2],
                })
            }
            _ => Err(self.err(span_of(v), format!("{}: expected \"inverse_square\", \"none\" or a table {{ constant, linear, quadratic }}", ctx.field("falloff")))),
        }
    }
}
