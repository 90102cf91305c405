//! End-to-end tests of the `lustre` binary: exit codes, error messages, determinism.

use crate::common::{fails, lustre, render, rendered, scratch, succeeds, write, SPHERE};
use std::path::PathBuf;

#[test]
fn renders_the_default_scene_without_arguments() {
    let dir = scratch("default");
    let out = dir.join("d.png");
    let o = lustre()
        .args(["render", "-q", "--width", "160", "-o"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let img = image::open(&out).unwrap().to_rgb8();
    assert_eq!(img.width(), 160);
    // Not a blank image: the default scene shows something lit.
    let distinct: std::collections::HashSet<_> = img.pixels().map(|p| p.0).collect();
    assert!(distinct.len() > 50);
}

/// The sphere scene written into the scratch folder `name` and rendered once per set of
/// flags in `runs`: the scene file, and the bytes of each image in order.
fn sphere_renders(name: &str, runs: &[&[&str]]) -> (PathBuf, Vec<Vec<u8>>) {
    let dir = scratch(name);
    let scene = write(&dir, "s.toml", &SPHERE);
    let images = runs
        .iter()
        .enumerate()
        .map(|(i, flags)| rendered(&scene, flags, &dir.join(format!("{i}.png"))))
        .collect();
    (scene, images)
}

#[test]
fn same_bytes_for_one_and_two_threads() {
    let (_, outputs) = sphere_renders("threads", &[&["--threads", "1"], &["--threads", "2"]]);
    assert_eq!(outputs[0], outputs[1]);
}

fn fails_with(scene_text: &str, expect: &[&str]) {
    // One folder per call: the tests calling this run in parallel.
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = scratch(&format!("bad-{call}"));
    let name = format!("bad{}.toml", expect.join("").len());
    let scene = write(&dir, &name, scene_text);
    let o = render(Some(&scene), &[], &dir.join("never.png"))
        .output()
        .unwrap();
    assert!(!o.status.success(), "a bad scene must exit non-zero");
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert!(err.contains(&name), "the message names the file: {err}");
    for e in expect {
        assert!(err.contains(e), "expected '{e}' in: {err}");
    }
    assert!(!dir.join("never.png").exists());
}

#[test]
fn out_of_range_parameter_names_line_and_field() {
    let bad = SPHERE.replace(
        "color = [0.8, 0.3, 0.2]",
        "color = [0.8, 0.3, 0.2]\nks = 1.5",
    );
    // `ks = 1.5` is on line 14 of the file.
    fails_with(&bad, &[":14:", "ks", "1.5"]);
}

#[test]
fn syntax_error_names_line() {
    let bad = SPHERE.replace("fov = 40", "fov = = 40");
    fails_with(&bad, &[":6:"]);
}

#[test]
fn unknown_model_is_refused() {
    let bad = SPHERE.replace("model = \"phong\"", "model = \"phongg\"");
    fails_with(&bad, &["phongg"]);
}

#[test]
fn an_unknown_sampler_or_pixel_filter_is_refused() {
    let bad = format!(
        "{}\n[render]\nrenderer = \"direct\"\nsampler = \"halton\"\n",
        *SPHERE
    );
    fails_with(&bad, &["sampler", "halton"]);
    let bad = format!("{}\n[render]\npixel_filter = \"gauss\"\n", *SPHERE);
    fails_with(&bad, &["pixel_filter", "gauss"]);
}

#[test]
fn the_sampler_and_pixel_filter_flags_reach_the_tracer() {
    let direct = |sampler, filter| {
        let flags = ["--renderer", "direct", "--spp", "2", "--sampler", sampler];
        [&flags[..], &["--pixel-filter", filter]].concat()
    };
    let runs = [
        direct("sobol", "importance"),
        direct("independent", "importance"),
        direct("sobol", "splat"),
    ];
    let runs: Vec<&[&str]> = runs.iter().map(Vec::as_slice).collect();
    let (_, outputs) = sphere_renders("sampler-flags", &runs);
    assert_ne!(outputs[0], outputs[1]);
    assert_ne!(outputs[0], outputs[2]);
}

/// `--trace-schedule` and the scene's `trace_schedule` reach the tracer: the wavefront
/// schedule gives the batch schedule's bytes, and an unknown name is refused by both.
#[test]
fn the_trace_schedule_flag_and_setting_give_the_same_image() {
    let path = |schedule| {
        [
            "--renderer",
            "path",
            "--spp",
            "2",
            "--trace-schedule",
            schedule,
        ]
    };
    let (scene, outputs) = sphere_renders("trace-schedule", &[&path("batch"), &path("wavefront")]);
    assert_eq!(outputs[0], outputs[1]);
    let bad_png = scene.with_file_name("bad.png");
    let err = fails(&mut render(
        Some(&scene),
        &["--trace-schedule", "simd"],
        &bad_png,
    ));
    assert!(err.contains("simd"));
    let bad = format!("{}\n[render]\ntrace_schedule = \"simd\"\n", *SPHERE);
    fails_with(&bad, &["trace_schedule", "simd"]);
}

/// `--sample-clamp` and the scene's `sample_clamp` reach the tracer alike, and a limit that
/// is not a positive number is refused by both with the field named.
#[test]
fn the_sample_clamp_flag_and_setting_give_the_same_image() {
    let dir = scratch("sample-clamp");
    // The Cornell box: its walls light each other, so it has indirect light to clamp.
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/cornell_box.toml"
    ))
    .unwrap();
    assert_eq!(text.matches("[render]\n").count(), 1);
    let scene = write(&dir, "s.toml", &text);
    let clamped = text.replace("[render]\n", "[render]\nsample_clamp = 0.05\n");
    let clamped_scene = write(&dir, "c.toml", &clamped);
    let path = ["--renderer", "path", "--spp", "2", "--width", "32"];
    let free = rendered(&scene, &path, &dir.join("free.png"));
    let flag = [&path[..], &["--sample-clamp", "0.05"]].concat();
    let by_flag = rendered(&scene, &flag, &dir.join("flag.png"));
    let by_setting = rendered(&clamped_scene, &path, &dir.join("setting.png"));
    assert_eq!(by_flag, by_setting);
    assert_ne!(free, by_flag, "a clamp of 0.05 changed nothing");
    let err = fails(&mut render(
        Some(&scene),
        &["--sample-clamp", "0"],
        &dir.join("bad.png"),
    ));
    assert!(
        err.contains("--sample-clamp: must be a finite number > 0"),
        "{err}"
    );
    let bad = format!("{}\n[render]\nsample_clamp = 0\n", *SPHERE);
    fails_with(&bad, &["sample_clamp", "finite number > 0"]);
}

#[test]
fn field_of_view_must_be_inside_0_180() {
    fails_with(&SPHERE.replace("fov = 40", "fov = 180"), &["fov"]);
    fails_with(&SPHERE.replace("fov = 40", "fov = 0"), &["fov"]);
}

#[test]
fn zero_up_vector_is_refused() {
    fails_with(
        &SPHERE.replace("up = [0.0, 1.0, 0.0]", "up = [0.0, 0.0, 0.0]"),
        &["up"],
    );
}

#[test]
fn missing_scene_file_names_the_path() {
    let err = fails(lustre().args(["render", "/nonexistent/dir/scene.toml", "-q"]));
    assert!(err.contains("/nonexistent/dir/scene.toml"), "{err}");
}

#[test]
fn bad_flags_are_refused_cleanly() {
    for args in [
        vec!["render", "--width", "0", "-q"],
        vec!["render", "--width", "100000", "-q"],
        vec!["render", "--threads", "0", "-q"],
        vec!["render", "--example", "no_such_scene", "-q"],
        vec!["render", "-o", "/tmp/lustre-x.jpeg", "-q", "--width", "32"],
        vec!["render", "--sampler", "halton", "-q"],
        vec!["render", "--pixel-filter", "gauss", "-q"],
    ] {
        let o = lustre().args(&args).output().unwrap();
        assert!(!o.status.success(), "{args:?} should fail");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(err.contains("error"), "{args:?}: {err}");
    }
}

#[test]
fn lists_scenes_and_models() {
    let o = lustre().arg("scenes").output().unwrap();
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    for name in ["default", "cornell_box", "bench_spheres"] {
        assert!(text.contains(name), "{text}");
    }
    let o = lustre().arg("models").output().unwrap();
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    for key in ["lambert", "phong", "blinn_phong"] {
        assert!(text.contains(key), "{text}");
    }
    assert!(text.contains("ka") && text.contains("[0, 1]"));
}

#[test]
fn every_example_renders() {
    let dir = scratch("examples");
    let o = lustre().arg("scenes").output().unwrap();
    let text = String::from_utf8_lossy(&o.stdout).to_string();
    let names: Vec<&str> = text
        .lines()
        .skip(1)
        .filter_map(|l| l.split_whitespace().next())
        .collect();
    assert!(names.len() >= 5, "{text}");
    for name in names {
        let out = dir.join(format!("{name}.png"));
        let flags = ["--width", "64", "--spp", "1", "--example", name];
        succeeds(&mut render(None, &flags, &out), name);
        assert!(out.exists());
    }
}

#[test]
fn mirror_under_point_lights_is_warned_about() {
    let dir = scratch("mirror");
    let text = SPHERE.replace(
        "model = \"phong\"\ncolor = [0.8, 0.3, 0.2]",
        "model = \"conductor\"\nmaterial = \"Ag\"\nalpha = 0",
    );
    assert!(text.contains("conductor"));
    let scene = write(&dir, "m.toml", &text);
    let o = render(Some(&scene), &[], &dir.join("m.png"))
        .output()
        .unwrap();
    assert!(o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("warning") && err.contains("mirror"), "{err}");
}

#[test]
fn skin_decompose_then_synthesize_is_the_identity() {
    use lustre_analysis::skin::{synthesize, Decomposition, PigmentVectors, Scales};
    let dir = scratch("skin");
    // A synthetic skin image from known, independent maps.
    let (w, h) = (48, 32);
    let mut rng = lustre_core::sampling::Rng::new(3, 3);
    let n = w * h;
    let melanin: Vec<f64> = (0..n)
        .map(|_| 0.3 + 0.4 * (rng.uniform() as f64).powi(2))
        .collect();
    let hemoglobin: Vec<f64> = (0..n)
        .map(|_| 0.2 + 0.5 * (rng.uniform() as f64).powi(3))
        .collect();
    let shading: Vec<f64> = (0..n)
        .map(|i| 0.1 + 0.2 * (i % w) as f64 / w as f64)
        .collect();
    let truth = Decomposition {
        width: w,
        height: h,
        melanin,
        hemoglobin,
        shading,
        valid: vec![true; n],
        vectors: PigmentVectors::reference(),
    };
    let img = synthesize(&truth, Scales::default(), None);
    let input = dir.join("skin.exr");
    lustre_core::film::Film {
        width: w as u32,
        height: h as u32,
        pixels: img.clone(),
    }
    .write_exr(&input)
    .unwrap();
    let maps = dir.join("maps");
    succeeds(
        lustre()
            .args(["skin", "decompose"])
            .arg(&input)
            .arg("--out")
            .arg(&maps)
            .arg("--reference-vectors"),
        "skin decompose",
    );
    assert!(maps.join("melanin.png").exists());
    let back = dir.join("back.exr");
    succeeds(
        lustre()
            .args(["skin", "synthesize"])
            .arg(&maps)
            .arg("-o")
            .arg(&back),
        "skin synthesize",
    );
    let got = lustre_core::film::Film::read_exr(&back).unwrap();
    for (a, b) in got.pixels.iter().zip(&img) {
        for k in 0..3 {
            assert!((a[k] - b[k]).abs() < 1e-4, "{a:?} vs {b:?}");
        }
    }
    // A grey card is not skin: refused with the reason, non-zero exit.
    let grey = dir.join("grey.exr");
    lustre_core::film::Film::new(32, 32, [0.3, 0.3, 0.3])
        .write_exr(&grey)
        .unwrap();
    let err = fails(
        lustre()
            .args(["skin", "decompose"])
            .arg(&grey)
            .arg("--out")
            .arg(dir.join("grey")),
    );
    assert!(err.contains("grey.exr"));
}

#[test]
fn laboratory_commands_measure_fit_and_plot() {
    let dir = scratch("lab");
    let csv = dir.join("ct.csv");
    let o = lustre()
        .args([
            "gonio",
            "-m",
            "cook_torrance:alpha=0.3",
            "--theta-o-steps",
            "12",
            "--phi-o-steps",
            "24",
            "-o",
        ])
        .arg(&csv)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = lustre()
        .args(["fit", "--model", "cook_torrance", "-d"])
        .arg(&csv)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    let alpha: f64 = text
        .lines()
        .find(|l| l.trim_start().starts_with("alpha "))
        .and_then(|l| l.split_whitespace().nth(2))
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no alpha in:\n{text}"));
    assert!((alpha - 0.3).abs() < 0.01, "fitted alpha {alpha}");
    for (kind, extra) in [
        ("polar", vec!["--theta-i", "20,60"]),
        ("albedo", vec![]),
        ("sphere", vec!["--size", "64"]),
    ] {
        let out = dir.join(format!("{kind}.svg"));
        let mut cmd = lustre();
        cmd.args(["plot", kind, "-m", "phong:n=20", "-o"])
            .arg(&out)
            .args(&extra);
        let o = cmd.output().unwrap();
        assert!(
            o.status.success(),
            "{kind}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(std::fs::metadata(&out).unwrap().len() > 100);
    }
    let err = fails(
        lustre()
            .args(["plot", "polar", "-m", "phong:n=-3", "-o"])
            .arg(dir.join("bad.png")),
    );
    assert!(err.contains("n"));
}

#[test]
fn an_object_whose_material_does_not_exist_is_a_located_load_error() {
    // The one invalid-material policy: refused at load with file, line and field, for
    // every renderer (neither draws the object its own way), exit code 1.
    let bad = SPHERE.replace("material = \"red\"", "material = \"blue\"");
    for renderer in ["raster", "path"] {
        let with_renderer = bad.replace(
            "[[light]]",
            &format!("[render]\nrenderer = \"{renderer}\"\n\n[[light]]"),
        );
        fails_with(
            &with_renderer,
            &[
                ":17:",
                "object \"object 1\" field \"material\"",
                "no material named \"blue\"",
            ],
        );
    }
}
