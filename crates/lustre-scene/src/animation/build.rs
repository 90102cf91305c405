//! The `[animation]` table checked against the scene it animates: every number finite and in
//! range, keys in increasing frame order and inside the animation's frames, names that exist,
//! fields that the light's kind has. Errors name file, line, column, table and field.

use super::curve::{Curve, Interp, RotationCurve};
use super::raw::{AnimationOnly, RawAnimation, RawKey, RawKeys, RawSpin};
use super::{
    Animation, CameraAnim, LightAnim, ObjectAnim, Place, Spin, MAX_FRAMES, MAX_TIME_SAMPLES,
};
use crate::error::{SceneError, SourceText};
use crate::limits::echo;
use glam::{Quat, Vec3};
use lustre_core::light::LightKind;
use lustre_core::scene::Scene;
use std::ops::Range;
use toml::Spanned;

type Result<T> = std::result::Result<T, SceneError>;

/// The animation of a scene file, or `None` when it has no `[animation]` table. The scene
/// loader has already read the file, so its syntax is known to be good.
pub(super) fn animation(text: &str, source_name: &str, scene: &Scene) -> Result<Option<Animation>> {
    let src = SourceText {
        name: source_name,
        text,
    };
    let only: AnimationOnly = toml::from_str(text).map_err(|e| {
        let span = e.span().unwrap_or(0..0);
        src.error(
            span,
            format!("animation: {}", e.message().trim().replace('\n', ": ")),
        )
    })?;
    match only.animation {
        None => Ok(None),
        Some(raw) => Builder { src, scene }.build(&raw).map(Some),
    }
}

struct Builder<'a> {
    src: SourceText<'a>,
    scene: &'a Scene,
}

impl Builder<'_> {
    fn err(&self, span: Range<usize>, message: impl Into<String>) -> SceneError {
        self.src.error(span, message)
    }

    fn place(&self, span: Range<usize>) -> Place {
        let (line, column) = self.src.position(span.start);
        Place {
            file: self.src.name.to_string(),
            line,
            column,
        }
    }

    fn build(&self, raw: &Spanned<RawAnimation>) -> Result<Animation> {
        let a = raw.get_ref();
        let frames = *a.frames.get_ref();
        if !(1..=MAX_FRAMES).contains(&frames) {
            return Err(self.err(
                a.frames.span(),
                format!("animation field \"frames\": {frames} is outside [1, {MAX_FRAMES}]"),
            ));
        }
        let fps = match &a.fps {
            Some(f) => {
                let v = *f.get_ref();
                if !(v > 0.0 && v <= 1000.0) {
                    return Err(self.err(
                        f.span(),
                        format!("animation field \"fps\": {v} is outside (0, 1000]"),
                    ));
                }
                v
            }
            None => 24.0,
        };
        let shutter = match &a.shutter {
            Some(s) => {
                let v = s.get_ref();
                let ok = v.len() == 2
                    && v.iter().all(|x| (0.0..=1.0).contains(x.get_ref()))
                    && v[0].get_ref() <= v[1].get_ref();
                if !ok {
                    return Err(self.err(
                        s.span(),
                        "animation field \"shutter\": expected [open, close] in frames with \
                         0 <= open <= close <= 1",
                    ));
                }
                [*v[0].get_ref(), *v[1].get_ref()]
            }
            None => [0.0, 0.0],
        };
        let time_samples = match &a.time_samples {
            Some(n) => {
                let v = *n.get_ref();
                if !(1..=MAX_TIME_SAMPLES).contains(&v) {
                    return Err(self.err(
                        n.span(),
                        format!("animation field \"time_samples\": {v} is outside [1, {MAX_TIME_SAMPLES}]"),
                    ));
                }
                v as u32
            }
            None => 8,
        };
        let frames_f = frames as f64;
        let camera = match &a.camera {
            Some(c) => {
                let t = "animation.camera";
                let c_raw = c.get_ref();
                let interp = self.interp(t, &c_raw.interpolation)?;
                CameraAnim {
                    eye: self.vec_curve(t, "eye", &c_raw.eye, interp, frames_f)?,
                    look_at: self.vec_curve(t, "look_at", &c_raw.look_at, interp, frames_f)?,
                    up: self.vec_curve(t, "up", &c_raw.up, interp, frames_f)?,
                    fov: self.number_curve(t, "fov", &c_raw.fov, interp, frames_f, (0.0, 180.0))?,
                    turntable: self.spin(
                        t,
                        "turntable",
                        &c_raw.turntable,
                        Some(self.scene.camera.look_at),
                    )?,
                }
            }
            None => CameraAnim::default(),
        };
        let mut objects = Vec::new();
        for o in &a.object {
            let o = o.get_ref();
            let name = o.name.get_ref();
            let t = format!("animation.object \"{}\"", echo(name));
            let found: Vec<usize> = (self.scene.objects.iter().enumerate())
                .filter(|(_, x)| x.name == *name || x.name.starts_with(&format!("{name}/")))
                .map(|(i, _)| i)
                .collect();
            if found.is_empty() {
                let names: Vec<&str> = self.scene.objects.iter().map(|x| x.name.as_str()).collect();
                return Err(self.err(
                    o.name.span(),
                    format!(
                        "{t} field \"name\": the scene has no object named \"{}\"{} (it has: {})",
                        echo(name),
                        crate::hint::did_you_mean(name, &names),
                        quoted(&names)
                    ),
                ));
            }
            let interp = self.interp(&t, &o.interpolation)?;
            let pivot = match &o.pivot {
                Some(p) => Some(self.finite_vec(&t, "pivot", p.get_ref(), p.span())?),
                None => None,
            };
            let default_center =
                pivot.unwrap_or(self.scene.objects[found[0]].transform.w_axis.truncate());
            objects.push(ObjectAnim {
                objects: found,
                pivot,
                translate: self.vec_curve(&t, "translate", &o.translate, interp, frames_f)?,
                rotate: self.rotation_curve(&t, &o.rotate, interp, frames_f)?,
                scale: self.scale_curve(&t, &o.scale, interp, frames_f)?,
                turntable: self.spin(&t, "turntable", &o.turntable, Some(default_center))?,
            });
        }
        let mut lights = Vec::new();
        for l in &a.light {
            let place = self.place(l.span());
            let l = l.get_ref();
            let name = l.name.get_ref();
            let t = format!("animation.light \"{}\"", echo(name));
            let Some(index) = self.scene.lights.iter().position(|x| x.name == *name) else {
                let names: Vec<&str> = self.scene.lights.iter().map(|x| x.name.as_str()).collect();
                let area = self.scene.area_lights.iter().any(|x| x.name == *name);
                let why = if area {
                    " (it is an area light: only point, spot and directional lights are animated)"
                        .to_string()
                } else {
                    format!(
                        "{} (it has: {})",
                        crate::hint::did_you_mean(name, &names),
                        quoted(&names)
                    )
                };
                return Err(self.err(
                    l.name.span(),
                    format!(
                        "{t} field \"name\": no point, spot or directional light named \"{}\"{why}",
                        echo(name)
                    ),
                ));
            };
            let kind = &self.scene.lights[index].kind;
            let (has_position, has_direction) = match kind {
                LightKind::Directional { .. } => (false, true),
                LightKind::Point { .. } => (true, false),
                LightKind::Spot { .. } => (true, true),
            };
            for (field, given, has) in [
                (
                    "position",
                    l.position.as_ref().map(|k| k.span()),
                    has_position,
                ),
                (
                    "direction",
                    l.direction.as_ref().map(|k| k.span()),
                    has_direction,
                ),
            ] {
                if let (Some(span), false) = (given, has) {
                    return Err(self.err(
                        span,
                        format!("{t} field \"{field}\": the light's kind has no {field}"),
                    ));
                }
            }
            let interp = self.interp(&t, &l.interpolation)?;
            let direction = self.vec_curve(&t, "direction", &l.direction, interp, frames_f)?;
            if let Some(keys) = &l.direction {
                self.nonzero_keys(&t, "direction", keys)?;
            }
            let color = self.vec_curve(&t, "color", &l.color, interp, frames_f)?;
            if let Some(keys) = &l.color {
                for k in keys.get_ref() {
                    let v = k.get_ref().value.get_ref();
                    if as_vec3(v).is_some_and(|c| c.iter().any(|x| *x < 0.0)) {
                        return Err(self.err(
                            k.get_ref().value.span(),
                            format!("{t} field \"color\": colour channels must not be negative"),
                        ));
                    }
                }
            }
            lights.push(LightAnim {
                light: index,
                position: self.vec_curve(&t, "position", &l.position, interp, frames_f)?,
                direction,
                intensity: self.number_curve(
                    &t,
                    "intensity",
                    &l.intensity,
                    interp,
                    frames_f,
                    (-0.0, f64::MAX),
                )?,
                color,
                orbit: self.spin(&t, "orbit", &l.orbit, Some(Vec3::ZERO))?,
                place,
            });
        }
        let camera_span = a.camera.as_ref().map_or(raw.span(), |c| c.span());
        Ok(Animation {
            frames: frames as u32,
            fps,
            shutter,
            time_samples,
            camera,
            objects,
            lights,
            frames_place: self.place(a.frames.span()),
            camera_place: self.place(camera_span),
        })
    }

    fn interp(&self, table: &str, raw: &Option<Spanned<String>>) -> Result<Interp> {
        match raw {
            None => Ok(Interp::Linear),
            Some(s) => match s.get_ref().as_str() {
                "linear" => Ok(Interp::Linear),
                "smooth" => Ok(Interp::Smooth),
                other => Err(self.err(
                    s.span(),
                    format!(
                        "{table} field \"interpolation\": '{}' is not one of \"linear\", \"smooth\"{}",
                        echo(other),
                        crate::hint::did_you_mean(other, &["linear", "smooth"])
                    ),
                )),
            },
        }
    }

    /// The keys' frames: finite, inside [0, frames], strictly increasing.
    fn times(&self, table: &str, field: &str, keys: &RawKeys, frames: f64) -> Result<Vec<f64>> {
        let list = keys.get_ref();
        if list.is_empty() {
            return Err(self.err(
                keys.span(),
                format!("{table} field \"{field}\": needs at least one key"),
            ));
        }
        let mut times: Vec<f64> = Vec::with_capacity(list.len());
        for k in list {
            let f = &k.get_ref().frame;
            let t = *f.get_ref();
            if !(0.0..=frames).contains(&t) {
                return Err(self.err(
                    f.span(),
                    format!("{table} field \"{field}\": key frame {t} is outside the animation's frames [0, {frames}]"),
                ));
            }
            if let Some(&prev) = times.last() {
                if !(t > prev) {
                    return Err(self.err(
                        f.span(),
                        format!(
                            "{table} field \"{field}\": keys out of order: frame {t} comes after frame \
                             {prev}; keys must be in increasing frame order"
                        ),
                    ));
                }
            }
            times.push(t);
        }
        Ok(times)
    }

    fn key_error(&self, table: &str, field: &str, k: &RawKey, expected: &str) -> SceneError {
        self.err(
            k.value.span(),
            format!(
                "{table} field \"{field}\": key at frame {}: expected {expected}",
                k.frame.get_ref()
            ),
        )
    }

    /// The keys' frames and their values, each read by `value`, or None without keys; a
    /// key whose value `value` refuses is an error that names the key and says what
    /// `expected` is.
    fn key_values<T>(
        &self,
        table: &str,
        field: &str,
        keys: &Option<RawKeys>,
        frames: f64,
        expected: &str,
        value: impl Fn(&toml::Value) -> Option<T>,
    ) -> Result<Option<(Vec<f64>, Vec<T>)>> {
        let Some(keys) = keys else { return Ok(None) };
        let times = self.times(table, field, keys, frames)?;
        let mut values = Vec::with_capacity(times.len());
        for k in keys.get_ref() {
            let k = k.get_ref();
            match value(k.value.get_ref()) {
                Some(v) => values.push(v),
                None => return Err(self.key_error(table, field, k, expected)),
            }
        }
        Ok(Some((times, values)))
    }

    fn vec_curve(
        &self,
        table: &str,
        field: &str,
        keys: &Option<RawKeys>,
        interp: Interp,
        frames: f64,
    ) -> Result<Option<Curve<[f64; 3]>>> {
        let expected = "value = [x, y, z] of finite numbers";
        let keyed = self.key_values(table, field, keys, frames, expected, as_vec3)?;
        Ok(keyed.map(|(times, values)| Curve::new(times, values, interp)))
    }

    fn number_curve(
        &self,
        table: &str,
        field: &str,
        keys: &Option<RawKeys>,
        interp: Interp,
        frames: f64,
        open_range: (f64, f64),
    ) -> Result<Option<Curve<f64>>> {
        let (lo, hi) = open_range;
        let intensity = field == "intensity";
        let expected = if intensity {
            "value = a number >= 0".to_string()
        } else {
            format!("value = a number in ({lo}, {hi})")
        };
        let allowed = |v: f64| {
            if intensity {
                v >= 0.0
            } else {
                v > lo && v < hi
            }
        };
        let keyed = self.key_values(table, field, keys, frames, &expected, |v| {
            as_number(v).filter(|v| v.is_finite() && allowed(*v))
        })?;
        Ok(keyed.map(|(times, values)| Curve::new(times, values, interp)))
    }

    fn scale_curve(
        &self,
        table: &str,
        keys: &Option<RawKeys>,
        interp: Interp,
        frames: f64,
    ) -> Result<Option<Curve<[f64; 3]>>> {
        let expected = "value = a positive number or [sx, sy, sz] of positive numbers";
        let keyed = self.key_values(table, "scale", keys, frames, expected, |v| {
            let uniform = as_number(v).map(|s| [s; 3]);
            uniform
                .or_else(|| as_vec3(v))
                .filter(|v| v.iter().all(|x| *x > 0.0))
        })?;
        Ok(keyed.map(|(times, values)| Curve::new(times, values, interp)))
    }

    fn rotation_curve(
        &self,
        table: &str,
        keys: &Option<RawKeys>,
        interp: Interp,
        frames: f64,
    ) -> Result<Option<RotationCurve>> {
        let expected = "value = { axis = [x, y, z] (not zero), angle = DEGREES }";
        let keyed = self.key_values(table, "rotate", keys, frames, expected, |v| {
            let t = v.as_table().filter(|t| t.len() == 2)?;
            let axis = as_vec3(t.get("axis")?)?;
            let angle = as_number(t.get("angle")?).filter(|a| a.is_finite())?;
            let axis = Vec3::new(axis[0] as f32, axis[1] as f32, axis[2] as f32);
            (axis.length() > 0.0)
                .then(|| Quat::from_axis_angle(axis.normalize(), (angle as f32).to_radians()))
        })?;
        Ok(keyed.map(|(times, quats)| RotationCurve::new(times, quats, interp)))
    }

    fn nonzero_keys(&self, table: &str, field: &str, keys: &RawKeys) -> Result<()> {
        for k in keys.get_ref() {
            let k = k.get_ref();
            if as_vec3(k.value.get_ref()).is_some_and(|v| v.iter().all(|x| *x == 0.0)) {
                return Err(self.key_error(
                    table,
                    field,
                    k,
                    "a direction that is not the zero vector",
                ));
            }
        }
        Ok(())
    }

    fn finite_vec(
        &self,
        table: &str,
        field: &str,
        v: &[f64; 3],
        span: Range<usize>,
    ) -> Result<Vec3> {
        if v.iter().all(|x| x.is_finite() && x.abs() < 1e12) {
            Ok(Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32))
        } else {
            Err(self.err(
                span,
                format!("{table} field \"{field}\": expected finite numbers, got {v:?}"),
            ))
        }
    }

    fn spin(
        &self,
        table: &str,
        field: &str,
        raw: &Option<Spanned<RawSpin>>,
        default_center: Option<Vec3>,
    ) -> Result<Option<Spin>> {
        let Some(raw) = raw else { return Ok(None) };
        let s = raw.get_ref();
        let t = format!("{table} {field}");
        let center = match &s.center {
            Some(c) => self.finite_vec(&t, "center", c.get_ref(), c.span())?,
            None => default_center.unwrap_or(Vec3::ZERO),
        };
        let axis = match &s.axis {
            Some(a) => {
                let v = self.finite_vec(&t, "axis", a.get_ref(), a.span())?;
                if !(v.length() > 0.0) {
                    return Err(self.err(
                        a.span(),
                        format!("{t} field \"axis\": must not be the zero vector"),
                    ));
                }
                v.normalize()
            }
            None => Vec3::Y,
        };
        let number = |f: &Option<Spanned<f64>>, name: &str, default: f64| -> Result<f64> {
            match f {
                Some(v) if v.get_ref().is_finite() && v.get_ref().abs() <= 1e6 => Ok(*v.get_ref()),
                Some(v) => Err(self.err(
                    v.span(),
                    format!("{t} field \"{name}\": expected a finite number within [-1e6, 1e6]"),
                )),
                None => Ok(default),
            }
        };
        Ok(Some(Spin {
            center,
            axis,
            turns: number(&s.turns, "turns", 1.0)?,
            phase_deg: number(&s.phase, "phase", 0.0)?,
        }))
    }
}

fn as_number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(f) => Some(*f),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

fn as_vec3(v: &toml::Value) -> Option<[f64; 3]> {
    let a = v.as_array()?;
    if a.len() != 3 {
        return None;
    }
    let mut out = [0.0; 3];
    for (o, x) in out.iter_mut().zip(a) {
        *o = as_number(x).filter(|x| x.is_finite() && x.abs() < 1e12)?;
    }
    Some(out)
}

fn quoted(names: &[&str]) -> String {
    if names.is_empty() {
        return "none".into();
    }
    names
        .iter()
        .map(|n| format!("\"{}\"", echo(n)))
        .collect::<Vec<_>>()
        .join(", ")
}
