//! What every module of the binary's tests starts from: the `lustre` binary under test and a
//! scratch folder per test.

use lustre_testkit::text::camera_up;
use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::{LazyLock, Mutex};

/// A valid scene: a red Phong sphere under a point light, 96 x 64. Tests break it one field
/// at a time or add to it.
pub static SPHERE: LazyLock<String> = LazyLock::new(|| {
    let camera = camera_up([0.0, 0.0, 4.0], [0.0; 3], [0.0, 1.0, 0.0], 40.0, 96, 64);
    format!(
        r#"
{camera}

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
"#
    )
});

pub fn lustre() -> Command {
    Command::new(env!("CARGO_BIN_EXE_lustre"))
}

/// `lustre render [scene] <flags> -q -o <out>`, not yet run: the quiet render of a scene
/// file (or, with none, of what the flags choose) into `out`.
pub fn render(scene: Option<&Path>, flags: &[&str], out: &Path) -> Command {
    let mut command = lustre();
    command.arg("render");
    if let Some(scene) = scene {
        command.arg(scene);
    }
    command.args(flags).args(["-q", "-o"]).arg(out);
    command
}

/// The bytes of the image that [`render`] of `scene` with `flags` writes to `out`; the
/// render must succeed.
pub fn rendered(scene: &Path, flags: &[&str], out: &Path) -> Vec<u8> {
    succeeds(&mut render(Some(scene), flags, out), "render");
    std::fs::read(out).unwrap()
}

/// Runs `command` and expects it to fail; its stderr.
pub fn fails(command: &mut Command) -> String {
    let o = command.output().unwrap();
    assert!(!o.status.success(), "{command:?} succeeded");
    String::from_utf8_lossy(&o.stderr).into_owned()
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
