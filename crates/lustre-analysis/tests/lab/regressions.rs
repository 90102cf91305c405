//! Regression tests of the laboratory's defects found by trying to break it: each is named
//! after what it reproduces and failed before its fix.

use crate::{assert_png, grid, spec, subject, tmp};
use lustre_analysis::fit::{self, FitOptions};
use lustre_analysis::gonio::{self, GonioGrid, GonioOptions, Specimen};
use lustre_analysis::measured::{sph, to_vec3};
use lustre_analysis::plot;
use lustre_analysis::ModelSpec;
use lustre_core::brdf::{Brdf, EvalContext, ParamSet, ParamValue};

fn grazing_grid(theta_i: f64) -> GonioGrid {
    grid(&[theta_i], 45, 90)
}

fn small_data() -> lustre_analysis::measured::Measurements {
    let truth = subject("cook_torrance:alpha=0.3,kd=0.2,ks=0.8,distribution=ggx");
    let grid = grid(&[20.0, 50.0], 12, 24);
    gonio::measure(truth.brdf.as_ref(), &grid, 0.0, 1)
}

/// A compared model may be a spec (`cook_torrance:distribution=beckmann`), and a shared
/// `--fix` holds its parameter in every model that has it.
#[test]
fn compare_ranks_model_specs_and_holds_fixed_parameters() {
    let data = small_data();
    let models = vec![
        "cook_torrance:distribution=beckmann".to_string(),
        "cook_torrance:distribution=ggx,shadowing=smith".to_string(),
        "ward".to_string(),
    ];
    let mut base = FitOptions::new("");
    base.restarts = 1;
    base.fixed = fit::shared_fixed(&models, &["alpha=0.5"]).unwrap();
    let (reports, failed) = fit::compare(&data, &models, &base);
    assert!(failed.is_empty(), "{failed:?}");
    assert_eq!(reports.len(), 3);
    let cook: Vec<_> = reports
        .iter()
        .filter(|r| r.model == "cook_torrance")
        .collect();
    assert_eq!(cook.len(), 2);
    for r in &cook {
        assert_eq!(
            r.params.get("alpha"),
            Some(&ParamValue::Float(0.5)),
            "{}",
            r.to_text()
        );
        assert!(r.fitted.iter().all(|p| p.name != "alpha"));
    }
    let dists: Vec<_> = cook
        .iter()
        .map(|r| r.params.get("distribution").cloned())
        .collect();
    assert!(dists.contains(&Some(ParamValue::Text("beckmann".into()))));
    assert!(dists.contains(&Some(ParamValue::Text("ggx".into()))));
    // Ward has no `alpha`: it is fitted freely.
    let ward = reports.iter().find(|r| r.model == "ward").unwrap();
    assert!(ward.params.get("alpha").is_none());
    // The table tells the two Cook-Torrance rows apart by their held choices.
    let table = fit::comparison_table(&reports);
    assert!(
        table.contains("distribution=beckmann") && table.contains("distribution=ggx"),
        "{table}"
    );
    // A `--fix` no compared model has is an error, not silently ignored.
    let e = fit::shared_fixed(&models, &["nosuch=1"])
        .unwrap_err()
        .to_string();
    assert!(e.contains("nosuch") && e.contains("ward"), "{e}");
}

/// A fit report names every parameter, held choices and defaults included, and its spec
/// and scene lines rebuild exactly the fitted model.
#[test]
fn fit_report_is_complete_and_its_spec_rebuilds_the_model() {
    let data = small_data();
    let mut o = FitOptions::new("cook_torrance");
    o.restarts = 1;
    o.fixed = ParamSet::new().with("distribution", ParamValue::Text("ggx".into()));
    let r = fit::fit(&data, &o).unwrap();
    let text = r.to_text();
    let info = lustre_models::find("cook_torrance").unwrap();
    for p in info.params {
        assert!(
            text.contains(&format!("  {} ", p.name)),
            "{} missing:\n{text}",
            p.name
        );
    }
    assert!(text.contains("distribution = \"ggx\""), "{text}");
    assert!(
        text.contains("shadowing = \"vcavity\"") && text.contains("fresnel = \"cook\""),
        "{text}"
    );
    let rebuilt = ModelSpec::parse(&r.spec_text()).unwrap().build().unwrap();
    let fitted = r.spec().build().unwrap();
    let ctx = EvalContext::RGB;
    for (ti, to) in [(10.0, 30.0), (45.0, 45.0), (70.0, 20.0)] {
        let wi = to_vec3(sph(f64::to_radians(ti), std::f64::consts::PI));
        let wo = to_vec3(sph(f64::to_radians(to), 0.0));
        assert_eq!(
            rebuilt.brdf.eval(wo, wi, &ctx),
            fitted.brdf.eval(wo, wi, &ctx)
        );
    }
    // Pasted under [[material]], the scene lines load as the same model.
    let scene = format!(
        "[camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\n\n[[material]]\nname = \"fit\"\n{}\n\n\
         [[object]]\nshape = \"sphere\"\nmaterial = \"fit\"\n",
        r.scene_lines().join("\n")
    );
    let loaded = lustre_scene::load_str(&scene, "pasted.toml", std::path::Path::new("."))
        .unwrap_or_else(|e| panic!("{e}\n{scene}"));
    let m = &loaded.scene.materials[0];
    let wi = to_vec3(sph(0.5, std::f64::consts::PI));
    let wo = to_vec3(sph(0.7, 0.0));
    let (a, b) = (m.eval(wo, wi, &ctx), fitted.brdf.eval(wo, wi, &ctx));
    for c in 0..3 {
        assert!(
            (a[c] - b[c]).abs() <= 1e-6 * b[c].abs().max(1.0),
            "{a:?} vs {b:?}"
        );
    }
}

/// The reference: n x n stratified uniform hemisphere directions (jittered, fixed seed).
fn stratified_albedo(brdf: &dyn Brdf, wo: lustre_core::Vec3, n: usize) -> [f64; 3] {
    let ctx = EvalContext::RGB;
    let mut rng = lustre_core::sampling::Rng::new(12345, 1);
    let mut sum = [0.0; 3];
    for i in 0..n {
        for j in 0..n {
            let cos_t = (i as f64 + rng.uniform_f64()) / n as f64;
            let phi = 2.0 * std::f64::consts::PI * (j as f64 + rng.uniform_f64()) / n as f64;
            let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
            let wi = lustre_core::Vec3::new(
                (sin_t * phi.cos()) as f32,
                (sin_t * phi.sin()) as f32,
                cos_t as f32,
            );
            let f = brdf.eval(wo, wi, &ctx);
            for c in 0..3 {
                // Uniform hemisphere pdf 1 / (2 pi).
                sum[c] += f[c] as f64 * cos_t * 2.0 * std::f64::consts::PI;
            }
        }
    }
    sum.map(|s| s / (n * n) as f64)
}

/// `plot albedo` integrates accurately at grazing incidence: V-cavity Cook-Torrance with
/// alpha = 1 at 89 degrees (the 1024-sample estimate read 0.960), against a 1024 x 1024
/// stratified uniform reference; and a Lambertian exactly.
#[test]
fn albedo_is_accurate_at_grazing_incidence() {
    let ctx = EvalContext::RGB;
    let wo = to_vec3(sph(89f64.to_radians(), 0.0));
    for text in [
        "cook_torrance:alpha=1",
        "cook_torrance:alpha=0.1,distribution=ggx",
    ] {
        let m = subject(text);
        let got = plot::accurate_albedo(m.brdf.as_ref(), wo, &ctx);
        let want = stratified_albedo(m.brdf.as_ref(), wo, 1024);
        for c in 0..3 {
            assert!(
                (got[c] - want[c]).abs() < 2e-3,
                "{text}: {got:?} vs {want:?}"
            );
        }
    }
    let lambert = subject("lambert:color=0.7");
    let a = plot::accurate_albedo(lambert.brdf.as_ref(), wo, &ctx);
    assert!((a[0] - 0.7).abs() < 1e-4, "{a:?}");
    // And the numbers are exported as CSV, one row per angle.
    let mut o = plot::AlbedoOptions::new(vec![spec("lambert:color=0.5")], tmp("albedo_csv.png"));
    o.steps = 4;
    o.csv = Some(tmp("albedo.csv"));
    plot::albedo(&o).unwrap();
    let csv = std::fs::read_to_string(tmp("albedo.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "label,lambda_nm,theta_deg,r,g,b,value");
    assert_eq!(lines.len(), 1 + 5);
    let last: Vec<&str> = lines[5].split(',').collect();
    assert_eq!(last[2], "89");
    assert!(
        (last[6].parse::<f64>().unwrap() - 0.5).abs() < 1e-4,
        "{}",
        lines[5]
    );
}

/// The gonioreflectometer's reflectance at 89 degrees for alpha = 0.1 (the lobe inside the
/// last detector band read 1.24): at most 1, and equal to the model's albedo (a stratified
/// reference with a million directions).
#[test]
fn gonio_reflectance_at_grazing_stays_below_one() {
    let text = "cook_torrance:alpha=0.1,kd=0,ks=1,fresnel=none";
    let report = gonio::run(&GonioOptions {
        specimen: Specimen::Model(spec(text)),
        grid: grazing_grid(89.0),
        noise: 0.0,
        seed: 1,
        output: tmp("grazing.csv"),
    })
    .unwrap();
    let r = report.reflectance[0].2;
    let m = subject(text);
    let wi = to_vec3(sph(89f64.to_radians(), 0.0));
    let albedo = plot::accurate_albedo(m.brdf.as_ref(), wi, &EvalContext::RGB);
    let reference = stratified_albedo(m.brdf.as_ref(), wi, 1024);
    assert!(r[0] <= 1.0, "reflectance {r:?}");
    assert!(
        (r[0] - reference[0]).abs() < 2e-3,
        "reflectance {r:?}, reference {reference:?}"
    );
    // The detector cells and the albedo plot integrate alike (reciprocity).
    assert!((r[0] - albedo[0]).abs() < 1e-4, "{r:?} vs {albedo:?}");
    // A constant f_r integrates exactly over the detector cells.
    let lambert = subject("lambert:color=0.6");
    let l = gonio::model_reflectance(lambert.brdf.as_ref(), &grazing_grid(89.0));
    assert!((l[0].2[0] - 0.6).abs() < 1e-6, "{l:?}");
}

/// `plot` and `gonio` refuse a missing output folder (as `render` does) instead of making it.
#[test]
fn plot_and_gonio_refuse_a_missing_output_folder() {
    let missing = tmp("no-such-folder");
    let _ = std::fs::remove_dir_all(&missing);
    let e = plot::polar(&plot::PolarOptions::new(
        vec![spec("lambert")],
        missing.join("p.png"),
    ))
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("no-such-folder") && e.contains("does not exist"),
        "{e}"
    );
    let e = gonio::run(&GonioOptions {
        specimen: Specimen::Model(spec("lambert")),
        grid: grazing_grid(30.0),
        noise: 0.0,
        seed: 1,
        output: missing.join("g.csv"),
    })
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("no-such-folder") && e.contains("does not exist"),
        "{e}"
    );
    assert!(!missing.exists(), "the folder was created");
}

/// `plot sphere --size 384` is a 384-pixel image (it was 444), and a white Lambertian
/// facing the light shows white (it was mid-grey).
#[test]
fn sphere_size_is_the_image_size_and_white_lambert_shows_white() {
    let mut so = plot::SphereOptions::new(spec("lambert:color=1"), tmp("sphere384.png"));
    so.light_theta_deg = 0.0;
    so.size = 384;
    let s = plot::sphere(&so).unwrap();
    assert_eq!(assert_png(&tmp("sphere384.png")), (384, 384));
    let img = image::open(tmp("sphere384.png")).unwrap().to_rgb8();
    let n = s.size;
    // The point of the disc facing the light is the brightest.
    let brightest = img.pixels().map(|p| p.0[0]).max().unwrap();
    assert_eq!(
        brightest, 255,
        "a white Lambertian facing the light must show white"
    );
    assert!((300..384).contains(&n), "disc {n}");
}
