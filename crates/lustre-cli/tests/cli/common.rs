//! What every module of the binary's tests starts from: the `lustre` binary under test and a
//! scratch folder per test.

use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;

/// A valid scene: a red Phong sphere under a point light, 96 x 64. Tests break it one field
/// at a time or add to it.
pub const SPHERE: &str = r#"
[camera]
eye = [0.0, 0.0, 4.0]
look_at = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fov = 40
width = 96
height = 64

[[material]]
name = "red"
model = "phong"
color = [0.8, 0.3, 0.2]

[[object]]
shape = "sphere"
material = "red"

[[light]]
type = "point"
position = [3.0, 3.0, 5.0]
"#;

pub fn lustre() -> Command {
    Command::new(env!("CARGO_BIN_EXE_lustre"))
}

/// Runs `command` and expects it to succeed; the failure names `what` and shows stderr.
pub fn succeeds(command: &mut Command, what: &str) -> std::process::Output {
    let o = command.output().unwrap();
    assert!(
        o.status.success(),
        "{what}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

/// An empty folder of this test process, named `name`. All modules run in one process, in
/// parallel, so a name handed out twice would let two tests write over each other's files:
/// that panics instead.
pub fn scratch(name: &str) -> PathBuf {
    static NAMES: Mutex<Option<HashSet<String>>> = Mutex::new(None);
    let fresh = NAMES
        .lock()
        .unwrap()
        .get_or_insert_with(HashSet::new)
        .insert(name.to_string());
    assert!(fresh, "scratch folder '{name}' is handed out twice");
    let dir = std::env::temp_dir().join(format!("lustre-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

pub fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}
