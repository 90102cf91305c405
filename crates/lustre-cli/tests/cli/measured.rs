//! Measured data as a scene material (issue 6): a MERL table and a gonioreflectometer CSV,
//! both written by the test from a known Cook-Torrance material, render the same picture as
//! that analytic material, in the rasterizer and in the ray tracer; a missing or malformed
//! file is a scene error naming the scene file, its line and the `file` field.
//!
//! Tolerances (the measured figures print with --nocapture; measured on 2026-12-13: MERL
//! 0.04% / 0.03%, CSV 0.23% / 0.23%): over the pixels the sphere covers, the mean absolute
//! difference is below 0.5% (MERL 90 x 90 x 180) and 1% (gonio CSV, sources every 5
//! degrees, detector 2 x 4 degrees) of the analytic image's mean, and 99% of the pixel
//! channels differ by less than 0.5% (MERL) / 1% (CSV) of the image's peak.

use lustre_analysis::gonio::{self, GonioGrid};
use lustre_analysis::measured::{MeasuredBrdf, MERL_DIMS};
use lustre_core::film::Film;
use lustre_testkit::text::camera;
use std::path::{Path, PathBuf};

const MATERIAL: &str = r#"model = "cook_torrance"
color = [0.8, 0.45, 0.25]
kd = 0.35
ks = 0.65
alpha = 0.3
distribution = "beckmann""#;

fn dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("lustre-measured-scene-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// One sphere under two point lights; `material` is the body of the `[[material]]` table.
fn scene(material: &str) -> String {
    let camera = camera([0.0, 0.0, 4.2], [0.0; 3], 35.0, 96, 96);
    format!(
        r#"background = [0, 0, 0]
{camera}

[render]
shading = "phong"
convention = "radiometric"

[[light]]
type = "point"
position = [-3, 3, 4]
intensity = 30

[[light]]
type = "point"
position = [4, -1, 2]
intensity = 12

[[material]]
name = "m"
{material}

[[object]]
shape = "sphere"
radius = 1
segments = [64, 32]
material = "m"
"#
    )
}

fn load(path: &Path) -> lustre_core::scene::Scene {
    lustre_scene::load_file(path)
        .unwrap_or_else(|e| panic!("{e}"))
        .scene
}

fn write_scene(name: &str, material: &str) -> PathBuf {
    let p = dir().join(name);
    std::fs::write(&p, scene(material)).unwrap();
    p
}

fn traced(scene: &lustre_core::scene::Scene) -> Film {
    let mut opts = lustre_trace::TraceOptions::from_scene(scene);
    opts.integrator = lustre_trace::Integrator::Direct;
    opts.spp = 4;
    lustre_trace::render(scene, &opts)
}

/// (mean |a - b| / mean a over covered pixels, 99th percentile of |a - b| / peak).
fn difference(a: &Film, b: &Film) -> (f64, f64) {
    let peak = a
        .pixels
        .iter()
        .flat_map(|p| p.iter().copied())
        .fold(0f32, f32::max) as f64;
    let mut diffs = Vec::new();
    let (mut sum_a, mut sum_d) = (0.0, 0.0);
    for (p, q) in a.pixels.iter().zip(&b.pixels) {
        if p.iter().all(|&v| v <= 0.0) {
            continue; // background
        }
        for k in 0..3 {
            sum_a += p[k] as f64;
            let d = (p[k] - q[k]).abs() as f64;
            sum_d += d;
            diffs.push(d / peak);
        }
    }
    diffs.sort_by(|x, y| x.total_cmp(y));
    (sum_d / sum_a, diffs[diffs.len() * 99 / 100])
}

fn compare(truth: &Path, measured: &Path, what: &str, mean_tol: f64, p99_tol: f64) {
    let (t, m) = (load(truth), load(measured));
    assert!(t
        .materials
        .iter()
        .any(|x| x.lobes[0].model == "cook_torrance"));
    assert!(m.materials.iter().any(|x| x.lobes[0].model == "measured"));
    for (renderer, a, b) in [
        (
            "raster",
            lustre_raster::render(&t, &Default::default()),
            lustre_raster::render(&m, &Default::default()),
        ),
        ("trace", traced(&t), traced(&m)),
    ] {
        let (mean, p99) = difference(&a, &b);
        println!(
            "{what} / {renderer}: mean |diff| {:.3}% of mean, 99th percentile {:.3}% of peak",
            100.0 * mean,
            100.0 * p99
        );
        assert!(
            mean < mean_tol,
            "{what} / {renderer}: mean difference {mean}"
        );
        assert!(p99 < p99_tol, "{what} / {renderer}: 99th percentile {p99}");
        assert!(b.pixels.iter().flatten().all(|v| v.is_finite()));
    }
}

fn analytic() -> lustre_analysis::Subject {
    let spec = "cook_torrance:color=0.8/0.45/0.25,kd=0.35,ks=0.65,alpha=0.3,distribution=beckmann";
    lustre_analysis::ModelSpec::parse(spec)
        .unwrap()
        .build()
        .unwrap()
}

#[test]
fn a_merl_material_renders_like_the_model_it_was_measured_from() {
    let truth = write_scene("truth.toml", MATERIAL);
    MeasuredBrdf::from_brdf(analytic().brdf.as_ref(), MERL_DIMS)
        .write_merl(&dir().join("data/ct.binary"))
        .unwrap();
    // Relative to the scene file's folder.
    let measured = write_scene(
        "merl.toml",
        "model = \"measured\"\nfile = \"data/ct.binary\"",
    );
    compare(&truth, &measured, "MERL", 0.005, 0.005);
}

#[test]
fn a_gonio_csv_material_renders_like_the_model_it_was_measured_from() {
    let truth = write_scene("truth_csv.toml", MATERIAL);
    let grid = GonioGrid {
        theta_i_deg: (0..18).map(|k| 5.0 * k as f64).collect(),
        ..GonioGrid::default()
    };
    gonio::run(&gonio::GonioOptions {
        specimen: gonio::Specimen::Model(
            lustre_analysis::ModelSpec::parse(
                "cook_torrance:color=0.8/0.45/0.25,kd=0.35,ks=0.65,alpha=0.3,distribution=beckmann",
            )
            .unwrap(),
        ),
        grid,
        noise: 0.0,
        seed: 1,
        output: dir().join("ct.csv"),
    })
    .unwrap();
    let measured = write_scene("csv.toml", "model = \"measured\"\nfile = \"ct.csv\"");
    compare(&truth, &measured, "gonio CSV", 0.01, 0.01);
}

#[test]
fn a_missing_or_malformed_file_is_a_scene_error_at_the_file_field() {
    let missing = write_scene(
        "missing.toml",
        "model = \"measured\"\nfile = \"nowhere.binary\"",
    );
    let e = lustre_scene::load_file(&missing).unwrap_err().to_string();
    assert!(e.contains("missing.toml:"), "{e}");
    assert!(e.contains("file") && e.contains("nowhere.binary"), "{e}");
    std::fs::write(
        dir().join("broken.csv"),
        "theta_i_deg,phi_i_deg,theta_o_deg,phi_o_deg,r,g,b\n10,0,x,0,1,1,1\n",
    )
    .unwrap();
    let broken = write_scene("broken.toml", "model = \"measured\"\nfile = \"broken.csv\"");
    let e = lustre_scene::load_file(&broken).unwrap_err().to_string();
    assert!(
        e.contains("broken.toml:") && e.contains("broken.csv:2") && e.contains("theta_o_deg"),
        "{e}"
    );
    // The line of the scene error is the line of the `file` key (line 28 of the scene).
    let line = scene("model = \"measured\"\nfile = \"broken.csv\"")
        .lines()
        .position(|l| l.starts_with("file ="))
        .unwrap()
        + 1;
    assert!(e.contains(&format!("broken.toml:{line}")), "{e}");
}
