//! The `lustre` binary against inputs found by trying to break it: every one ends in a clear
//! error and a non-zero exit, or now works, never in a panic, a hang or a lost error.

use crate::common::{lustre, scratch, SPHERE};
use std::path::{Path, PathBuf};
use std::process::Output;

fn run(args: &[&str]) -> Output {
    lustre().args(args).output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// `lustre render -q` of `text`, written as `s.toml` in `dir`, to `o.png` beside it.
fn render_scene(dir: &Path, text: &str) -> Output {
    std::fs::write(dir.join("s.toml"), text).unwrap();
    run(&[
        "render",
        "-q",
        dir.join("s.toml").to_str().unwrap(),
        "-o",
        dir.join("o.png").to_str().unwrap(),
    ])
}

/// Expect a clean refusal (exit 1, not a panic's 101) whose message has every needle.
fn refused(o: &Output, needles: &[&str]) -> String {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    for n in needles {
        assert!(err.contains(n), "'{n}' not in: {err}");
    }
    err
}

#[test]
fn an_obj_whose_mtl_has_a_short_kd_is_refused_with_its_line() {
    let dir = scratch("mtl");
    std::fs::write(dir.join("m.mtl"), "newmtl a\nKd\n").unwrap();
    std::fs::write(
        dir.join("t.obj"),
        "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n",
    )
    .unwrap();
    let o = render_scene(
        &dir,
        &format!(
            "{}\n[[object]]\nshape = \"obj\"\nfile = \"t.obj\"\n",
            *SPHERE
        ),
    );
    refused(&o, &["m.mtl:2: field \"Kd\""]);
}

#[test]
fn a_device_as_the_scene_file_is_refused_unread() {
    for device in ["/dev/zero", "/dev/urandom"] {
        let o = run(&["render", "-q", device, "-o", "/tmp/never.png"]);
        refused(&o, &["not a regular file"]);
    }
}

#[test]
fn flags_obey_the_scene_files_limits() {
    let dir = scratch("limits");
    let out = dir.join("o.png");
    let out = out.to_str().unwrap();
    for (args, needle) in [
        (
            &["--width", "16384", "--height", "16384"][..],
            "exceeds the limit",
        ),
        (&["--width", "16385"][..], "out of range"),
        (&["--width", "10000"][..], "exceeds the limit"),
        (&["--threads", "100000"][..], "--threads"),
        (&["--spp", "1048577"][..], "--spp"),
        (&["--max-depth", "1025"][..], "--max-depth"),
        (&["--exposure=1000"][..], "--exposure"),
        (&["--exposure=-1000"][..], "--exposure"),
        (&["--exposure=NaN"][..], "--exposure"),
    ] {
        let mut all = vec!["render", "-q", "-o", out];
        all.extend_from_slice(args);
        let o = run(&all);
        refused(&o, &[needle]);
    }
    // The limits themselves are accepted.
    let o = run(&[
        "render",
        "-q",
        "-o",
        out,
        "--width",
        "32",
        "--height",
        "24",
        "--threads",
        "1024",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn a_small_png_on_a_full_device_is_an_error() {
    let dir = scratch("full");
    for name in ["f.png", "f.exr"] {
        let link = dir.join(name);
        let _ = std::fs::remove_file(&link);
        std::os::unix::fs::symlink("/dev/full", &link).unwrap();
        let o = run(&[
            "render",
            "-q",
            "-o",
            link.to_str().unwrap(),
            "--width",
            "64",
            "--height",
            "48",
        ]);
        refused(&o, &["No space left on device"]);
    }
}

#[test]
fn a_library_the_editor_saves_with_principled_subsurface_pastes_into_a_scene() {
    let (materials, warnings) = lustre_editor::library::from_toml(
        "[[material]]\nname = \"skin\"\nmodel = \"principled\"\nsubsurface = 0.5\nroughness = 0.4\n",
    )
    .unwrap();
    assert!(warnings.is_empty(), "{warnings:?}");
    let library = lustre_editor::library::to_toml(&materials).unwrap();
    assert!(library.contains("subsurface = 0.5"), "{library}");
    let dir = scratch("paste");
    let scene = SPHERE.replace("material = \"red\"", "material = \"skin\"") + &library;
    let o = render_scene(&dir, &scene);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// The lines of a successful render's standard error that speak of area lights.
fn area_light_lines(o: &Output) -> Vec<String> {
    assert!(o.status.success(), "{}", stderr(o));
    stderr(o)
        .lines()
        .filter(|l| l.contains("area light"))
        .map(String::from)
        .collect()
}

#[test]
fn the_raster_on_an_area_lit_scene_says_the_same_whatever_chose_it() {
    let dir = scratch("raster");
    let out = dir.join("o.png");
    let out = out.to_str().unwrap();
    let by_flag = run(&[
        "render",
        "--example",
        "cornell_box_area",
        "--renderer",
        "raster",
        "--width",
        "32",
        "-o",
        out,
    ]);
    let flag_warning = area_light_lines(&by_flag);
    // The raster samples area lights: nothing to warn about.
    assert_eq!(flag_warning.len(), 0, "{}", stderr(&by_flag));
    let text = lustre_scene::example("cornell_box_area").unwrap().toml;
    let scene = if text.contains("renderer =") {
        text.lines()
            .map(|l| {
                if l.trim_start().starts_with("renderer =") {
                    "renderer = \"raster\""
                } else {
                    l
                }
            })
            .collect::<Vec<_>>()
            .join("\n")
    } else {
        format!("{text}\n[render]\nrenderer = \"raster\"\n")
    };
    std::fs::write(dir.join("s.toml"), scene).unwrap();
    let by_file = run(&[
        "render",
        dir.join("s.toml").to_str().unwrap(),
        "--width",
        "32",
        "-o",
        out,
    ]);
    let file_warning = area_light_lines(&by_file);
    assert_eq!(flag_warning, file_warning);
}

#[test]
fn os_error_text_is_printed_once() {
    let o = run(&["render", "-q", "/nonexistent/lustre/s.toml"]);
    let err = refused(&o, &["No such file or directory"]);
    assert_eq!(err.matches("No such file").count(), 1, "{err}");
    let o = run(&[
        "gonio",
        "--model",
        "merl:/nonexistent/x.binary",
        "-o",
        "/tmp/never.csv",
    ]);
    let err = stderr(&o);
    assert!(!o.status.success());
    assert!(err.matches("No such file").count() <= 1, "{err}");
}

#[test]
fn unknown_names_on_the_command_line_get_a_hint() {
    let o = run(&["render", "--example", "cornel_box", "-o", "/tmp/never.png"]);
    refused(&o, &["did you mean \"cornell_box\"?"]);
    let o = run(&["models", "phnog"]);
    refused(&o, &["did you mean \"phong\"?"]);
    let o = run(&[
        "plot",
        "polar",
        "-m",
        "cook_torance",
        "-o",
        "/tmp/never.png",
    ]);
    refused(&o, &["did you mean \"cook_torrance\"?"]);
    // A huge name is not echoed whole.
    let long = "z".repeat(100_000);
    let o = run(&["models", &long]);
    let err = refused(&o, &["(100000 characters)"]);
    assert!(err.len() < 4000, "{} bytes", err.len());
}

#[test]
fn the_path_render_summary_gives_spp_not_shading() {
    let dir = scratch("summary");
    let out = dir.join("o.png");
    let o = run(&[
        "render",
        "--renderer",
        "path",
        "--spp",
        "3",
        "--width",
        "16",
        "-o",
        out.to_str().unwrap(),
    ]);
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("3 spp") && !err.contains("shading"), "{err}");
    let o = run(&[
        "render",
        "--renderer",
        "raster",
        "--width",
        "16",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(stderr(&o).contains("phong shading"), "{}", stderr(&o));
}

#[test]
fn readme_lines_that_name_files_run_as_written() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let dir = scratch("readme");
    let out = |n: &str| dir.join(n).to_str().unwrap().to_string();
    for args in [
        vec![
            "render",
            "-q",
            "examples/goblet.toml",
            "--width",
            "64",
            "-o",
            &out("g.png"),
        ],
        vec![
            "plot",
            "polar",
            "--scene",
            "examples/cornell_box_measured.toml",
            "--material",
            "red",
            "--wavelengths",
            "450,550,650",
            "-o",
            &out("p.png"),
        ],
        vec![
            "skin",
            "decompose",
            "examples/skin_patch.exr",
            "--out",
            &out("maps"),
        ],
    ] {
        let o = lustre().current_dir(&root).args(&args).output().unwrap();
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    }
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    assert!(readme.contains("cargo install --locked --path crates/lustre-cli"));
    assert!(!readme.contains("[SCENE.toml]"));
}

// ---- lustre merge --------------------------------------------------------------------

/// Render `args` (a scene and settings) as the whole image and as crops.
fn render_to(dir: &Path, name: &str, crop: Option<[u32; 4]>) -> PathBuf {
    let out = dir.join(format!("{name}.exr"));
    let mut args = vec![
        "render".to_string(),
        "-q".into(),
        "--renderer".into(),
        "direct".into(),
        "--spp".into(),
        "2".into(),
        "--width".into(),
        "64".into(),
        "--height".into(),
        "48".into(),
        "-o".into(),
        out.to_str().unwrap().into(),
    ];
    if let Some(c) = crop {
        args.push("--crop".into());
        args.push(format!("{},{},{},{}", c[0], c[1], c[2], c[3]));
    }
    let o = lustre().args(&args).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    // The crop's file is named after its window.
    match crop {
        Some(c) => dir.join(format!("{name}.{}_{}_{}_{}.exr", c[0], c[1], c[2], c[3])),
        None => out,
    }
}

#[test]
fn merge_joins_four_tilings_into_the_full_render_bytes() {
    let dir = scratch("merge");
    let full = std::fs::read(render_to(&dir, "full", None)).unwrap();
    let tilings: [&[[u32; 4]]; 4] = [
        &[[0, 0, 32, 48], [32, 0, 64, 48]],
        &[[0, 0, 64, 7], [0, 7, 64, 30], [0, 30, 64, 48]],
        &[
            [0, 0, 21, 17],
            [21, 0, 64, 17],
            [0, 17, 40, 48],
            [40, 17, 64, 48],
        ],
        &[
            [0, 0, 50, 13],
            [50, 0, 64, 13],
            [0, 13, 20, 48],
            [20, 13, 64, 30],
            [20, 30, 64, 48],
        ],
    ];
    for (t, tiles) in tilings.iter().enumerate() {
        let parts: Vec<PathBuf> = tiles
            .iter()
            .map(|w| render_to(&dir, &format!("t{t}"), Some(*w)))
            .collect();
        let merged = dir.join(format!("merged{t}.exr"));
        let o = lustre()
            .arg("merge")
            .args(&parts)
            .arg("-o")
            .arg(&merged)
            .output()
            .unwrap();
        assert!(o.status.success(), "tiling {t}: {}", stderr(&o));
        assert!(
            std::fs::read(&merged).unwrap() == full,
            "tiling {t} differs from the full render"
        );
    }
}

#[test]
fn merge_with_missing_or_overlapping_crops_names_the_pixels() {
    let dir = scratch("merge-bad");
    let left = render_to(&dir, "c", Some([0, 0, 32, 48]));
    let top = render_to(&dir, "c", Some([0, 0, 64, 10]));
    let right = render_to(&dir, "c", Some([40, 10, 64, 48]));
    let merged = dir.join("m.exr");
    let m = merged.to_str().unwrap();
    let o = run(&["merge", left.to_str().unwrap(), "-o", m]);
    refused(&o, &["1536 of the 64x48", "32,0,64,48"]);
    assert!(!merged.exists());
    let o = run(&[
        "merge",
        top.to_str().unwrap(),
        right.to_str().unwrap(),
        "-o",
        m,
    ]);
    refused(&o, &["0,10,40,48"]);
    let o = run(&[
        "merge",
        left.to_str().unwrap(),
        top.to_str().unwrap(),
        right.to_str().unwrap(),
        "-o",
        m,
    ]);
    refused(&o, &["overlap", "0,0,32,10"]);
    // The help names only options that exist.
    let help = String::from_utf8(run(&["merge", "--help"]).stdout).unwrap();
    assert!(!help.contains("--window"), "{help}");
    assert!(help.contains("--size"), "{help}");
}

#[test]
fn merge_takes_windows_from_names_with_size_for_crops_that_do_not_record_them() {
    let dir = scratch("merge-legacy");
    let full = render_to(&dir, "whole", None);
    let whole = lustre_core::film::Film::read_exr(&full).unwrap();
    // Two halves written as plain EXRs (no recorded window), their windows in their names.
    let mut names = Vec::new();
    for w in [[0u32, 0, 32, 48], [32, 0, 64, 48]] {
        let mut part = lustre_core::film::Film::new(w[2] - w[0], w[3] - w[1], [0.0; 3]);
        for y in w[1]..w[3] {
            for x in w[0]..w[2] {
                part.set(x - w[0], y - w[1], whole.get(x, y));
            }
        }
        let p = dir.join(format!("old.{}_{}_{}_{}.exr", w[0], w[1], w[2], w[3]));
        part.write_exr(&p).unwrap();
        names.push(p.to_str().unwrap().to_string());
    }
    let merged = dir.join("m.exr");
    let m = merged.to_str().unwrap();
    let o = run(&["merge", &names[0], &names[1], "-o", m]);
    refused(&o, &["--size"]);
    let o = run(&["merge", &names[0], &names[1], "--size", "64,48", "-o", m]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::read(&merged).unwrap() == std::fs::read(&full).unwrap());
}
