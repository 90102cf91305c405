//! Time in a scene: the `[animation]` table, keyframed cameras, objects and lights, and the
//! turntable / orbit shorthands (syntax in docs/animation.md).
//!
//! An animation never changes what the renderers read: [`Animation::scene_at`] takes the
//! scene the loader built and returns an ordinary [`Scene`] for one instant, with the camera,
//! object transforms and lights moved. Meshes are shared (`Arc`), so a frame costs a copy of
//! the scene's small tables, not a rebuild of its geometry.
//!
//! Time is counted in frames: frame `n` is the instant `n`, its shutter opens at
//! `n + shutter[0]` and closes at `n + shutter[1]`.

mod build;
pub mod curve;
pub(crate) mod raw;

use crate::error::SceneError;
use crate::LoadedScene;
use curve::{Curve, RotationCurve};
use glam::{Mat4, Quat, Vec3};
use lustre_core::light::LightKind;
use lustre_core::scene::Scene;
use lustre_core::spectrum::{Color, Rgb};
use std::path::Path;

/// The most frames an animation may have.
pub const MAX_FRAMES: i64 = 1_000_000;
/// The most instants a frame's shutter may be split into.
pub const MAX_TIME_SAMPLES: i64 = 256;

/// A place in the scene file, kept for errors that only appear at some instant.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Place {
    file: String,
    line: usize,
    column: usize,
}

impl Place {
    fn error(&self, message: String) -> SceneError {
        SceneError::At {
            file: self.file.clone(),
            line: self.line,
            column: self.column,
            message,
        }
    }
}

/// A full revolution (or several) about an axis over the animation.
#[derive(Clone, Debug, PartialEq)]
pub struct Spin {
    pub center: Vec3,
    /// Unit axis; positive turns are right-handed about it.
    pub axis: Vec3,
    pub turns: f64,
    /// Degrees at frame 0.
    pub phase_deg: f64,
}

impl Spin {
    /// The rotation at time `t` of an animation of `frames` frames: frame `frames` comes
    /// back to frame 0, so a sequence loops without a repeated frame.
    fn matrix(&self, t: f64, frames: f64) -> Mat4 {
        let deg = self.phase_deg + 360.0 * self.turns * t / frames;
        let r = Mat4::from_axis_angle(self.axis, (deg.to_radians()) as f32);
        Mat4::from_translation(self.center) * r * Mat4::from_translation(-self.center)
    }
}

#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct CameraAnim {
    eye: Option<Curve<[f64; 3]>>,
    look_at: Option<Curve<[f64; 3]>>,
    up: Option<Curve<[f64; 3]>>,
    /// Degrees.
    fov: Option<Curve<f64>>,
    turntable: Option<Spin>,
}

#[derive(Clone, Debug, PartialEq)]
pub(crate) struct ObjectAnim {
    /// Indices into the scene's objects (an OBJ file gives several).
    objects: Vec<usize>,
    pivot: Option<Vec3>,
    translate: Option<Curve<[f64; 3]>>,
    rotate: Option<RotationCurve>,
    scale: Option<Curve<[f64; 3]>>,
    turntable: Option<Spin>,
}

#[derive(Clone, Debug, PartialEq)]
pub(crate) struct LightAnim {
    light: usize,
    position: Option<Curve<[f64; 3]>>,
    direction: Option<Curve<[f64; 3]>>,
    intensity: Option<Curve<f64>>,
    color: Option<Curve<[f64; 3]>>,
    orbit: Option<Spin>,
    /// The `[[animation.light]]` table, for an error at an instant.
    place: Place,
}

/// A scene's animation: frame count, rate, shutter and the tracks.
#[derive(Clone, Debug, PartialEq)]
pub struct Animation {
    pub frames: u32,
    pub fps: f64,
    /// Open and close, in frames after the frame's instant (0 <= open <= close <= 1).
    pub shutter: [f64; 2],
    /// Instants the shutter interval is split into for motion blur.
    pub time_samples: u32,
    camera: CameraAnim,
    objects: Vec<ObjectAnim>,
    lights: Vec<LightAnim>,
    frames_place: Place,
    camera_place: Place,
}

/// A scene as loaded, with its animation when the file has an `[animation]` table.
#[derive(Debug, Clone)]
pub struct AnimatedScene {
    pub loaded: LoadedScene,
    pub animation: Option<Animation>,
}

/// Load a scene file and its animation.
pub fn load_file(path: &Path) -> Result<AnimatedScene, SceneError> {
    // glTF, Mitsuba XML and lone meshes carry no Lustre animation table.
    if crate::formats::is_foreign_scene(path) {
        return Ok(AnimatedScene {
            loaded: crate::load_file(path)?,
            animation: None,
        });
    }
    let name = path.display().to_string();
    let text = lustre_core::io::read_text_bounded(path, lustre_core::io::MAX_SCENE_FILE_BYTES)
        .map_err(|e| SceneError::Read {
            file: name.clone(),
            reason: e.reason,
        })?;
    load_str(&text, &name, path.parent().unwrap_or(Path::new(".")))
}

/// Load a scene and its animation from text (see [`crate::load_str`]).
pub fn load_str(
    text: &str,
    source_name: &str,
    base_dir: &Path,
) -> Result<AnimatedScene, SceneError> {
    let loaded = crate::load_str(text, source_name, base_dir)?;
    let animation = build::animation(text, source_name, &loaded.scene)?;
    Ok(AnimatedScene { loaded, animation })
}

impl Animation {
    /// Refuse a frame outside `0..frames`, pointing at the `frames` field.
    pub fn check_frame(&self, frame: u64) -> Result<(), SceneError> {
        if frame >= self.frames as u64 {
            return Err(self.frames_place.error(format!(
                "animation field \"frames\": frame {frame} is outside the animation's frames 0..{} \
                 (the last frame is {})",
                self.frames,
                self.frames - 1
            )));
        }
        Ok(())
    }

    /// True when the shutter stays open for part of a frame (motion blur is asked for).
    pub fn has_motion_blur(&self) -> bool {
        self.shutter[1] > self.shutter[0] && self.time_samples > 1
    }

    /// The instants (in frames) at which a frame's shutter interval is sampled: the
    /// midpoints of `time_samples` equal slices of [open, close], or the opening instant
    /// alone without motion blur.
    pub fn shutter_times(&self, frame: u64) -> Vec<f64> {
        let [open, close] = self.shutter;
        let n = frame as f64;
        if !self.has_motion_blur() {
            return vec![n + open];
        }
        let k = self.time_samples;
        (0..k)
            .map(|i| n + open + (close - open) * (i as f64 + 0.5) / k as f64)
            .collect()
    }

    /// The scene at time `t` (in frames): `base` (the scene the loader built, after any
    /// overrides of settings or image size) with its camera, object transforms and lights
    /// moved. Fails, naming the `[animation.camera]` table, when the camera degenerates at
    /// that instant (eye on look_at, or up along the view).
    pub fn scene_at(&self, base: &Scene, t: f64) -> Result<Scene, SceneError> {
        let mut scene = base.clone();
        let frames = self.frames as f64;
        let cam = &self.camera;
        let c = &mut scene.camera;
        if let Some(k) = &cam.eye {
            c.eye = vec3(k.eval(t));
        }
        if let Some(k) = &cam.look_at {
            c.look_at = vec3(k.eval(t));
        }
        if let Some(k) = &cam.up {
            c.up = vec3(k.eval(t));
        }
        if let Some(k) = &cam.fov {
            // A smooth curve may overshoot its keys; the field of view stays inside (0, 180).
            c.fov_y = (k.eval(t).clamp(0.01, 179.0) as f32).to_radians();
        }
        if let Some(spin) = &cam.turntable {
            let m = spin.matrix(t, frames);
            c.eye = m.transform_point3(c.eye);
            c.look_at = m.transform_point3(c.look_at);
            c.up = m.transform_vector3(c.up);
        }
        let view = c.look_at - c.eye;
        if !(view.length() > 1e-6)
            || !(c.up.length() > 1e-6)
            || c.up.normalize().cross(view.normalize()).length() < 1e-4
        {
            return Err(self.camera_place.error(format!(
                "animation.camera: at frame {t} the camera has eye {:?}, look_at {:?}, up {:?}: \
                 eye must differ from look_at and up must not lie along the view",
                c.eye.to_array(),
                c.look_at.to_array(),
                c.up.to_array()
            )));
        }
        // Indices were found in the scene the animation was loaded with; a base scene with
        // fewer objects or lights (not the loader's) leaves the missing ones alone.
        for anim in &self.objects {
            for &i in &anim.objects {
                if let Some(o) = scene.objects.get_mut(i) {
                    o.transform = anim.matrix(o.transform, t, frames);
                }
            }
        }
        for anim in &self.lights {
            if let Some(light) = scene.lights.get_mut(anim.light) {
                anim.apply(light, t, frames)?;
            }
        }
        Ok(scene)
    }
}

impl ObjectAnim {
    /// world = spin(t) * translate(t) * [about the pivot: rotate(t) * scale(t)] * placed,
    /// where `placed` is the object's own `transform` from the file.
    fn matrix(&self, placed: Mat4, t: f64, frames: f64) -> Mat4 {
        let pivot = self.pivot.unwrap_or(placed.w_axis.truncate());
        let r = self.rotate.as_ref().map_or(Quat::IDENTITY, |c| c.eval(t));
        // A smooth curve may overshoot its (positive) keys; a scale stays positive, so the
        // transform stays invertible and its normals finite.
        let s = self
            .scale
            .as_ref()
            .map_or(Vec3::ONE, |c| vec3(c.eval(t)).max(Vec3::splat(1e-6)));
        let tr = self
            .translate
            .as_ref()
            .map_or(Vec3::ZERO, |c| vec3(c.eval(t)));
        let about_pivot = Mat4::from_translation(pivot)
            * Mat4::from_quat(r)
            * Mat4::from_scale(s)
            * Mat4::from_translation(-pivot);
        let spin = self
            .turntable
            .as_ref()
            .map_or(Mat4::IDENTITY, |s| s.matrix(t, frames));
        spin * Mat4::from_translation(tr) * about_pivot * placed
    }
}

impl LightAnim {
    fn apply(
        &self,
        light: &mut lustre_core::light::Light,
        t: f64,
        frames: f64,
    ) -> Result<(), SceneError> {
        // Keys such as [0, 1, 0] then [0, -1, 0] pass through the zero vector, which has no
        // direction: refuse that instant rather than light the scene with NaN.
        if let Some(k) = &self.direction {
            if !(vec3(k.eval(t)).length() > 1e-6) {
                return Err(self.place.error(format!(
                    "animation.light \"{}\" field \"direction\": at frame {t} the interpolated \
                     direction is the zero vector; add a key between opposite directions",
                    light.name
                )));
            }
        }
        let spin = self.orbit.as_ref().map(|s| s.matrix(t, frames));
        let position = |p: &mut Vec3| {
            if let Some(k) = &self.position {
                *p = vec3(k.eval(t));
            }
            if let Some(m) = spin {
                *p = m.transform_point3(*p);
            }
        };
        let direction = |d: &mut Vec3| {
            if let Some(k) = &self.direction {
                *d = vec3(k.eval(t)).normalize();
            }
            if let Some(m) = spin {
                *d = m.transform_vector3(*d).normalize();
            }
        };
        match &mut light.kind {
            LightKind::Directional { direction: d } => direction(d),
            LightKind::Point { position: p } => position(p),
            LightKind::Spot {
                position: p,
                direction: d,
                ..
            } => {
                position(p);
                direction(d);
            }
        }
        if let Some(k) = &self.intensity {
            light.intensity = k.eval(t).max(0.0) as f32;
        }
        if let Some(k) = &self.color {
            let c = k.eval(t);
            light.color = Color::from(Rgb([
                c[0].max(0.0) as f32,
                c[1].max(0.0) as f32,
                c[2].max(0.0) as f32,
            ]));
        }
        Ok(())
    }
}

fn vec3(v: [f64; 3]) -> Vec3 {
    Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32)
}

#[cfg(test)]
mod tests;
