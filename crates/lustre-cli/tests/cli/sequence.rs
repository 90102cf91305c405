//! Frame sequences end to end: frame N of a sequence is the single-frame render of N byte for
//! byte, an interrupted and resumed sequence gives the same files, bad ranges and unwritable
//! patterns are clear errors, and the movie outputs are written.

use crate::common::{lustre, scratch};
use lustre_testkit::text::camera;
use std::path::{Path, PathBuf};
use std::process::Output;
use std::sync::LazyLock;

static SCENE: LazyLock<String> = LazyLock::new(|| {
    let camera = camera([0.0, 1.0, 5.0], [0.0; 3], 40.0, 48, 32);
    format!(
        r#"
{camera}

[render]
spp = 4

[[material]]
name = "red"
model = "phong"
color = [0.8, 0.2, 0.2]

[[light]]
name = "key"
type = "point"
position = [3, 3, 3]

[[object]]
name = "box"
shape = "box"
material = "red"

[animation]
frames = 6
shutter = [0, 0.5]
time_samples = 2

[[animation.object]]
name = "box"
turntable = {{ axis = [0, 1, 0] }}

[[animation.light]]
name = "key"
orbit = {{ axis = [0, 1, 0], turns = -1 }}
"#
    )
});

fn scene(dir: &Path) -> PathBuf {
    let p = dir.join("anim.toml");
    std::fs::write(&p, &*SCENE).unwrap();
    p
}

fn run(args: &[&str]) -> Output {
    lustre().args(args).arg("-q").output().unwrap()
}

fn ok(args: &[&str]) {
    let out = run(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn fails(args: &[&str]) -> String {
    let out = run(args);
    assert!(!out.status.success(), "{args:?} should fail");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn bytes(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn a_frame_of_a_sequence_is_the_single_frame_render() {
    let dir = scratch("single");
    let s = scene(&dir);
    let s = s.to_str().unwrap();
    for renderer in ["raster", "direct"] {
        let pattern = dir.join(format!("{renderer}_%03d.png"));
        ok(&[
            "render",
            s,
            "--renderer",
            renderer,
            "--frames",
            "0..6",
            "-o",
            pattern.to_str().unwrap(),
        ]);
        for n in [0u32, 3, 5] {
            let single = dir.join(format!("{renderer}_single_{n}.png"));
            ok(&[
                "render",
                s,
                "--renderer",
                renderer,
                "--frame",
                &n.to_string(),
                "-o",
                single.to_str().unwrap(),
            ]);
            let framed = dir.join(format!("{renderer}_{n:03}.png"));
            assert_eq!(bytes(&single), bytes(&framed), "{renderer} frame {n}");
        }
        // The frames differ: the box turns.
        assert_ne!(
            bytes(&dir.join(format!("{renderer}_000.png"))),
            bytes(&dir.join(format!("{renderer}_003.png")))
        );
    }
    // Without --frame an animated scene renders frame 0.
    let plain = dir.join("plain.png");
    ok(&["render", s, "-o", plain.to_str().unwrap()]);
    assert_eq!(bytes(&plain), bytes(&dir.join("raster_000.png")));
}

#[test]
fn an_interrupted_sequence_resumes_to_the_same_files() {
    let dir = scratch("resume");
    let s = scene(&dir);
    let s = s.to_str().unwrap();
    // `--renderer direct --frames RANGE -o PATTERN` on the animated scene.
    let direct = |range: &str, pattern: &Path| {
        ok(&[
            "render",
            s,
            "--renderer",
            "direct",
            "--frames",
            range,
            "-o",
            pattern.to_str().unwrap(),
        ])
    };
    let whole = dir.join("whole_%02d.png");
    direct("0..6", &whole);
    // "Interrupted" after frames 0..2, with a half-written temporary file of frame 2 left.
    let part = dir.join("part_%02d.png");
    direct("0..2", &part);
    std::fs::write(dir.join(".part_02.partial.png"), b"half a frame").unwrap();
    // A finished frame is not rendered again: mark one to see that it is kept.
    let marked = dir.join("part_01.png");
    let original = bytes(&marked);
    std::fs::write(&marked, b"kept").unwrap();
    direct("0..6", &part);
    assert_eq!(bytes(&marked), b"kept");
    std::fs::write(&marked, &original).unwrap();
    for n in 0..6 {
        assert_eq!(
            bytes(&dir.join(format!("part_{n:02}.png"))),
            bytes(&dir.join(format!("whole_{n:02}.png"))),
            "frame {n}"
        );
    }
    // --force renders existing frames again.
    std::fs::write(&marked, b"stale").unwrap();
    ok(&[
        "render",
        s,
        "--renderer",
        "direct",
        "--frames",
        "1..2",
        "--force",
        "-o",
        part.to_str().unwrap(),
    ]);
    assert_eq!(bytes(&marked), original);
}

#[test]
fn bad_ranges_and_patterns_are_clear_errors() {
    let dir = scratch("errors");
    let s = scene(&dir);
    let s = s.to_str().unwrap();
    let pattern = dir.join("f_%04d.png");
    let p = pattern.to_str().unwrap();
    let e = fails(&["render", s, "--frame", "6", "-o", p]);
    assert!(
        e.contains("frame 6 is outside the animation's frames 0..6") && e.contains("anim.toml:"),
        "{e}"
    );
    // `--frames RANGE -o OUTPUT` on the animated scene.
    let frames = |range: &str, output: &Path| {
        fails(&[
            "render",
            s,
            "--frames",
            range,
            "-o",
            output.to_str().unwrap(),
        ])
    };
    let e = frames("2..9", &pattern);
    assert!(e.contains("frame 8 is outside"), "{e}");
    let e = frames("0..3", &dir.join("one.png"));
    assert!(e.contains("need a file-name pattern"), "{e}");
    let e = frames("0..3", &dir.join("f_%s.png"));
    assert!(e.contains("one %d or %0Nd"), "{e}");
    // A folder that cannot be made: a file stands where it should be.
    std::fs::write(dir.join("blocker"), b"").unwrap();
    let e = frames("0..3", &dir.join("blocker/f_%02d.png"));
    assert!(e.contains("cannot create the folder"), "{e}");
    assert!(!dir.join("f_0000.png").exists());
    // A scene without an animation.
    let still = dir.join("still.toml");
    std::fs::write(&still, SCENE.split("[animation]").next().unwrap()).unwrap();
    let e = fails(&[
        "render",
        still.to_str().unwrap(),
        "--frames",
        "0..2",
        "-o",
        p,
    ]);
    assert!(e.contains("need an [animation] table"), "{e}");
    let e = fails(&[
        "render",
        s,
        "--frames",
        "0..2",
        "--compare-shading",
        "flat,gourad",
        "-o",
        p,
    ]);
    assert!(e.contains("'gourad' is not a shading mode"), "{e}");
}

#[test]
fn movie_outputs_are_written() {
    let dir = scratch("movies");
    let s = scene(&dir);
    let s = s.to_str().unwrap();
    let pattern = dir.join("m_%02d.png");
    let (apng, gif, sheet) = (dir.join("a.png"), dir.join("a.gif"), dir.join("sheet.png"));
    ok(&[
        "render",
        s,
        "--compare-shading",
        "gouraud,phong",
        "-o",
        pattern.to_str().unwrap(),
        "--apng",
        apng.to_str().unwrap(),
        "--gif",
        gif.to_str().unwrap(),
        "--contact-sheet",
        sheet.to_str().unwrap(),
    ]);
    // All six frames, each two panels wide.
    let frame = image::open(dir.join("m_05.png")).unwrap();
    assert_eq!((frame.width(), frame.height()), (96, 32));
    let a = bytes(&apng);
    assert!(
        a.windows(4).any(|w| w == b"acTL"),
        "an animated PNG has an acTL chunk"
    );
    assert_eq!(a.windows(4).filter(|w| *w == b"fcTL").count(), 6);
    let g = bytes(&gif);
    assert!(g.starts_with(b"GIF89a"));
    let sheet = image::open(&sheet).unwrap();
    // 6 frames on a 3 x 2 grid of 96 x 32 with 2-pixel gaps.
    assert_eq!((sheet.width(), sheet.height()), (3 * 98 + 2, 2 * 34 + 2));
    // Without ffmpeg on PATH the video is refused with the reason.
    let out = lustre()
        .args([
            "render",
            s,
            "-o",
            pattern.to_str().unwrap(),
            "--video",
            dir.join("v.mp4").to_str().unwrap(),
            "-q",
        ])
        .env("PATH", "")
        .output()
        .unwrap();
    assert!(!out.status.success());
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(e.contains("ffmpeg program is not on PATH"), "{e}");
}
