//! Set-up that the renderers' and the command line's tests share: the scenes both renderers
//! are checked on, written once as scene text, the scene-text tables most scenes write alike
//! (`text`), the meshes, cameras and scenes built in code (`built`), the loading of scene
//! text, scratch folders, the analytic answers of the lit plane, and the timing of the cost
//! examples (`timing`). A dev-dependency only; it stands above the scene crate
//! (floor 2) and below nothing, so any renderer's tests can use it.

pub mod built;
pub mod colours;
pub mod plane;
pub mod scenes;
pub mod text;
pub mod timing;

use lustre_core::film::Film;
use lustre_core::scene::Scene;
use std::path::{Path, PathBuf};

/// Loads scene text, resolving files against `dir`; a load error fails the test with the
/// loader's message (file, line and field).
pub fn load(text: &str, dir: &Path) -> Scene {
    load_full(text, dir).scene
}

/// [`load`], keeping the loader's warnings.
pub fn load_full(text: &str, dir: &Path) -> lustre_scene::LoadedScene {
    lustre_scene::load_str(text, "test.toml", dir).unwrap_or_else(|e| panic!("{e}"))
}

/// A fresh folder under the system's temporary folder, named by `tag` and the process id.
/// Tests of one binary share a process: each test passes a tag of its own, prefixed by its
/// renderer ("raster-relief-ramp"), so that no two tests write into one folder.
pub fn scratch_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("lustre-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap_or_else(|e| panic!("{}: {e}", d.display()));
    d
}

/// The luminance of a pixel as the mean of its three channels.
pub fn mean_channel(p: &[f32; 3]) -> f32 {
    (p[0] + p[1] + p[2]) / 3.0
}

/// Every channel of every pixel of `film` is `expected` within a relative 1e-5 (absolute
/// 1e-8 near zero).
pub fn assert_uniform(film: &Film, expected: f32, what: &str) {
    for (i, p) in film.pixels.iter().enumerate() {
        for c in p {
            assert!(
                (c - expected).abs() <= 1e-5 * expected.max(1e-3),
                "{what}: pixel {i} is {c}, expected {expected}"
            );
        }
    }
}
