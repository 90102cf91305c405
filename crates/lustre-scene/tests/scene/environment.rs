//! The `[environment]` table: each source, its fields, and located errors for bad input.

use lustre_core::environment::{EnvSource, Up};
use lustre_scene::load_str;
use std::path::{Path, PathBuf};

const CAMERA: &str = "[camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\n";

fn scene(env: &str) -> String {
    format!("{CAMERA}\n[environment]\n{env}\n")
}

fn temp_dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("lustre-scene-env-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn error(env: &str, dir: &Path) -> String {
    match load_str(&scene(env), "s.toml", dir) {
        Ok(_) => panic!("expected an error for {env}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn each_source_loads_with_its_fields() {
    let dir = temp_dir();
    let s = load_str(
        &scene("name = \"studio\"\nscale = 2\nrotation = 90\nup = \"z\"\nvisible = false"),
        "s.toml",
        &dir,
    )
    .unwrap();
    assert!(
        s.warnings.iter().all(|w| !w.contains("no lights")),
        "{:?}",
        s.warnings
    );
    let env = s.scene.environment.unwrap();
    assert_eq!(env.label, "studio");
    assert_eq!(env.scale, 2.0);
    assert!(!env.visible_to_camera);
    let m = lustre_core::environment::Environment::orientation_for(Up::Z, 90f32.to_radians());
    assert!((env.orientation.col(1) - m.col(1)).length() < 1e-6);
    assert!(matches!(env.source, EnvSource::Map(_)));

    let s = load_str(&scene("radiance = [1, 0.5, 0.25]"), "s.toml", &dir).unwrap();
    match s.scene.environment.unwrap().source {
        EnvSource::Constant(c) => assert_eq!(c.0, [1.0, 0.5, 0.25]),
        other => panic!("{other:?}"),
    }

    let s = load_str(
        &scene("name = \"sky\"\nturbidity = 4\nsun_elevation = 20\nsun_azimuth = -30"),
        "s.toml",
        &dir,
    )
    .unwrap();
    let env = s.scene.environment.unwrap();
    let sun = env.sun.unwrap();
    assert!((sun.direction.y - 20f32.to_radians().sin()).abs() < 1e-5);

    // A map file, relative to the scene's directory, with a bad texel reported by count.
    let mut film = lustre_core::film::Film::new(16, 8, [0.5; 3]);
    film.set(3, 3, [f32::NAN, 0.0, 0.0]);
    film.set(4, 3, [f32::INFINITY, 0.0, 0.0]);
    film.write_exr(&dir.join("room.exr")).unwrap();
    let s = load_str(&scene("file = \"room.exr\""), "s.toml", &dir).unwrap();
    assert!(
        s.warnings
            .iter()
            .any(|w| w.contains("2 texel(s)") && w.contains("s.toml:")),
        "{:?}",
        s.warnings
    );
    assert_eq!(s.scene.environment.unwrap().map().unwrap().width, 16);
}

#[test]
fn bad_input_gives_located_errors() {
    let dir = temp_dir();
    lustre_core::film::Film::new(8, 8, [1.0; 3])
        .write_exr(&dir.join("square.exr"))
        .unwrap();
    std::fs::write(dir.join("broken.hdr"), b"#?RADIANCE\ngarbage").unwrap();
    let line = 5; // [environment] is on line 4 of `scene`.
    for (env, needle) in [
        ("file = \"missing.exr\"", "no such file"),
        ("file = \"square.exr\"", "not equirectangular"),
        ("file = \"broken.hdr\"", "cannot read the map"),
        ("name = \"studoi\"", "did you mean \"studio\""),
        ("name = \"sky\"\nturbidity = 40", "turbidity"),
        ("name = \"sky\"\nsun_elevation = -5", "sun_elevation"),
        (
            "name = \"studio\"\nturbidity = 3",
            "applies only to name = \"sky\"",
        ),
        ("name = \"studio\"\nup = \"x\"", "\"x\" is not one of"),
        ("name = \"studio\"\nscale = -1", "must not be negative"),
        ("radiance = [1, -1, 0]", "must not be negative"),
        ("name = \"studio\"\nfile = \"a.exr\"", "exactly one of"),
        ("scale = 1", "exactly one of"),
        ("name = \"studio\"\nbrightness = 2", "brightness"),
    ] {
        let e = error(env, &dir);
        assert!(e.contains(needle), "{env}: {e}");
        assert!(e.starts_with("s.toml:"), "{env}: {e}");
        if !needle.contains("exactly one") && !needle.contains("brightness") {
            assert!(e.contains("environment field"), "{env}: {e}");
            let l: usize = e.split(':').nth(1).unwrap().parse().unwrap();
            assert!(l >= line, "{env}: {e}");
        }
    }
}
