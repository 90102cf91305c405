//! The `[animation]` table as written, with the byte span of every value (see
//! docs/animation.md). Shape only: [`super::build`] checks meaning.

use crate::raw::Vec3Raw;
use serde::Deserialize;
use toml::Spanned;

/// A list of keys: `eye = [ {frame = 0, value = [0, 1, 5]}, {frame = 48, value = [2, 1, 5]} ]`.
pub(crate) type RawKeys = Spanned<Vec<Spanned<RawKey>>>;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawAnimation {
    pub frames: Spanned<i64>,
    pub fps: Option<Spanned<f64>>,
    /// `[open, close]` in frames after the frame's own time.
    pub shutter: Option<Spanned<Vec<Spanned<f64>>>>,
    /// Instants the tracer renders across the shutter (motion blur).
    pub time_samples: Option<Spanned<i64>>,
    pub camera: Option<Spanned<RawCameraAnim>>,
    #[serde(default)]
    pub object: Vec<Spanned<RawObjectAnim>>,
    #[serde(default)]
    pub light: Vec<Spanned<RawLightAnim>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawKey {
    pub frame: Spanned<f64>,
    pub value: Spanned<toml::Value>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawCameraAnim {
    pub interpolation: Option<Spanned<String>>,
    pub eye: Option<RawKeys>,
    pub look_at: Option<RawKeys>,
    pub up: Option<RawKeys>,
    pub fov: Option<RawKeys>,
    pub turntable: Option<Spanned<RawSpin>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawObjectAnim {
    pub name: Spanned<String>,
    pub interpolation: Option<Spanned<String>>,
    pub pivot: Option<Vec3Raw>,
    pub translate: Option<RawKeys>,
    pub rotate: Option<RawKeys>,
    pub scale: Option<RawKeys>,
    pub turntable: Option<Spanned<RawSpin>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawLightAnim {
    pub name: Spanned<String>,
    pub interpolation: Option<Spanned<String>>,
    pub position: Option<RawKeys>,
    pub direction: Option<RawKeys>,
    pub intensity: Option<RawKeys>,
    pub color: Option<RawKeys>,
    pub orbit: Option<Spanned<RawSpin>>,
}

/// A turntable or an orbit: `turns` revolutions about `axis` through `center` over the
/// animation's frames, starting at `phase` degrees.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSpin {
    pub center: Option<Vec3Raw>,
    pub axis: Option<Vec3Raw>,
    pub turns: Option<Spanned<f64>>,
    pub phase: Option<Spanned<f64>>,
}

/// The file read a second time for its `[animation]` table alone; the first reading (the
/// scene loader's) has already refused unknown fields and syntax errors elsewhere.
#[derive(Debug, Deserialize)]
pub(crate) struct AnimationOnly {
    pub animation: Option<Spanned<RawAnimation>>,
}
