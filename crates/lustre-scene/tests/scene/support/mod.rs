//! What the modules share: the glTF writer, a one-object scene as text, the loader's
//! refusal of a scene, the search of its warnings, and a spot light's fields.

pub mod gltf_writer;

use lustre_core::light::{LightKind, SpotProfile};
use lustre_core::math::Vec3;
use std::path::Path;

/// One object named "o" with the material "m" under a point light at (0, 0, 5), seen from
/// (0, 0, 5): `material` is the material's body after its name, `shape` the object's shape
/// lines.
pub fn one_object(material: &str, shape: &str) -> String {
    format!(
        r#"
[camera]
eye = [0, 0, 5]
look_at = [0, 0, 0]
[[material]]
name = "m"
{material}
[[object]]
name = "o"
{shape}
material = "m"
[[light]]
name = "l"
type = "point"
position = [0, 0, 5]
"#
    )
}

/// The loader's message for `text` (named t.toml, its files resolved in `dir`), which it must
/// refuse; `what` names the case when it is accepted.
pub fn load_error(text: &str, dir: &Path, what: &str) -> String {
    match lustre_scene::load_str(text, "t.toml", dir) {
        Ok(_) => panic!("accepted: {what}"),
        Err(e) => e.to_string(),
    }
}

/// Whether one of the loader's warnings for `loaded` names every one of `needles`.
pub fn warns(loaded: &lustre_scene::LoadedScene, needles: &[&str]) -> bool {
    loaded
        .warnings
        .iter()
        .any(|w| needles.iter().all(|n| w.contains(n)))
}

/// A spot light's position, direction, cut-off and profile; any other light fails the test.
pub fn spot(kind: &LightKind) -> (Vec3, Vec3, f32, SpotProfile) {
    match *kind {
        LightKind::Spot {
            position,
            direction,
            cutoff,
            profile,
        } => (position, direction, cutoff, profile),
        ref other => panic!("not a spot light: {other:?}"),
    }
}
