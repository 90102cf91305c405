//! Fitting: fits that recover known parameters of every fitted model, determinism, the
//! fit and compare commands, a fit to a MERL file.

use crate::{assert_png, float_of, grid, subject, tmp};
use lustre_analysis::fit::{self, ColorFit, CompareCommand, DataSource, FitCommand, FitOptions};
use lustre_analysis::gonio::{self, GonioGrid};
use lustre_analysis::measured::MeasuredBrdf;
use lustre_analysis::ModelSpec;
use lustre_core::brdf::{ParamSet, ParamValue};

fn fit_grid() -> GonioGrid {
    grid(&[10.0, 30.0, 50.0, 70.0], 30, 60)
}

/// Generate gonio data from `key` with `truth` (plus `extra` held fixed), fit the names in
/// `truth` and check each within `tol` (relative). Fails when the model or one of the
/// parameters is not in the registry: a renamed parameter must break this test.
fn recovers(key: &str, truth: &[(&str, f64)], extra: &[(&str, ParamValue)], noise: f64, tol: f64) {
    let info =
        lustre_models::find(key).unwrap_or_else(|| panic!("model '{key}' is not in the registry"));
    let names = truth
        .iter()
        .map(|(n, _)| n)
        .chain(extra.iter().map(|(n, _)| n));
    for n in names {
        assert!(
            info.param(n).is_some(),
            "model '{key}' has no parameter '{n}'"
        );
    }
    let mut params = ParamSet::new();
    for (n, v) in extra {
        params.set(n, v.clone());
    }
    let mut fixed = params.clone();
    for (n, v) in truth {
        let kind = info.param(n).unwrap().kind;
        let value = match kind {
            lustre_core::brdf::ParamKind::Color { .. } => ParamValue::Color([*v; 3]),
            _ => ParamValue::Float(*v),
        };
        params.set(n, value);
    }
    let model = ModelSpec::model(key, params).build().unwrap();
    let data = gonio::measure(model.brdf.as_ref(), &fit_grid(), noise, 11);
    let mut opts = FitOptions::new(key);
    opts.free = Some(truth.iter().map(|(n, _)| n.to_string()).collect());
    // Hold everything else at the generating values.
    for (n, v) in extra {
        fixed.set(n, v.clone());
    }
    opts.fixed = fixed;
    let report = fit::fit(&data, &opts).unwrap();
    for (n, want) in truth {
        let got = float_of(&report, n);
        assert!(
            (got - want).abs() <= tol * want.abs(),
            "{key}: {n} fitted {got}, true {want} (noise {noise}, tolerance {tol})\n{}",
            report.to_text()
        );
    }
}

#[test]
fn fit_recovers_blinn_phong_exponent_and_ks() {
    let extra = [
        ("kd", ParamValue::Float(0.5)),
        ("ka", ParamValue::Float(0.0)),
        ("normalized", ParamValue::Bool(true)),
    ];
    recovers(
        "blinn_phong",
        &[("n", 40.0), ("ks", 0.35)],
        &extra,
        0.0,
        0.01,
    );
    // 5% relative detector noise: within 5%.
    recovers(
        "blinn_phong",
        &[("n", 40.0), ("ks", 0.35)],
        &extra,
        0.05,
        0.05,
    );
}

#[test]
fn fit_recovers_phong_exponent_ks_and_kd() {
    let extra = [
        ("ka", ParamValue::Float(0.0)),
        ("normalized", ParamValue::Bool(false)),
    ];
    let truth = [("n", 120.0), ("ks", 0.25), ("kd", 0.6)];
    recovers("phong", &truth, &extra, 0.0, 0.01);
    recovers("phong", &truth, &extra, 0.05, 0.05);
}

#[test]
fn fit_recovers_cook_torrance_roughness_and_f0() {
    let extra = [
        ("kd", ParamValue::Float(0.0)),
        ("ks", ParamValue::Float(1.0)),
        ("fresnel", ParamValue::Text("schlick".into())),
    ];
    let truth = [("alpha", 0.2), ("f0", 0.6)];
    recovers("cook_torrance", &truth, &extra, 0.0, 0.02);
    recovers("cook_torrance", &truth, &extra, 0.05, 0.06);
}

#[test]
fn fit_recovers_ward_alpha_x_and_alpha_y() {
    let truth = [("alpha_x", 0.15), ("alpha_y", 0.35)];
    recovers("ward", &truth, &[], 0.0, 0.02);
    recovers("ward", &truth, &[], 0.05, 0.06);
}

#[test]
fn fit_recovers_oren_nayar_sigma() {
    // sigma in radians, mid-range of the model's [0, 1.5].
    recovers("oren_nayar", &[("sigma", 0.6)], &[], 0.0, 0.02);
    recovers("oren_nayar", &[("sigma", 0.6)], &[], 0.05, 0.10);
}

#[test]
fn fit_is_deterministic_and_reports_unused_parameters() {
    let m = subject("blinn_phong:kd=0.4,ks=0.4,n=60,normalized=true");
    let data = gonio::measure(m.brdf.as_ref(), &fit_grid(), 0.02, 3);
    let opts = FitOptions::new("blinn_phong").fix("normalized", ParamValue::Bool(true));
    let a = fit::fit(&data, &opts).unwrap();
    let b = fit::fit(&data, &opts).unwrap();
    assert_eq!(a, b);
    let ka = a.fitted.iter().find(|p| p.name == "ka").unwrap();
    assert!(!ka.sensitive, "{}", a.to_text());
    assert!(a.error < 0.05, "{}", a.to_text());
    for metric in fit::ErrorMetric::ALL {
        let mut o = opts.clone();
        o.metric = metric;
        o.color_fit = ColorFit::PerChannel;
        let r = fit::fit(&data, &o).unwrap();
        assert!(
            (float_of(&r, "n") - 60.0).abs() < 3.0,
            "{metric:?}: {}",
            r.to_text()
        );
    }
}

#[test]
fn fit_and_compare_commands_write_their_files() {
    let csv = tmp("fit_data.csv");
    let m = subject("blinn_phong:kd=0.5,ks=0.3,n=50,normalized=true,color=0.7/0.4/0.3");
    gonio::measure(m.brdf.as_ref(), &fit_grid(), 0.0, 0)
        .write_csv(&csv, &[])
        .unwrap();
    let base = FitOptions::new("blinn_phong")
        .fix("normalized", ParamValue::Bool(true))
        .fix("ka", ParamValue::Float(0.0));
    let mut base_pc = base.clone();
    base_pc.color_fit = ColorFit::PerChannel;
    let report = fit::run(&FitCommand {
        data: DataSource::from_path(&csv),
        options: base_pc.clone(),
        plot: Some(tmp("fit.png")),
        report: Some(tmp("fit.txt")),
    })
    .unwrap();
    assert!(report.error < 1e-3, "{}", report.to_text());
    assert!(std::fs::read_to_string(tmp("fit.txt"))
        .unwrap()
        .contains("blinn_phong"));
    assert_png(&tmp("fit.png"));
    let cmp = fit::run_compare(&CompareCommand {
        data: DataSource::from_path(&csv),
        models: vec!["lambert".into(), "phong".into(), "blinn_phong".into()],
        options: base_pc,
        plot: Some(tmp("compare.svg")),
        report: Some(tmp("compare.md")),
    })
    .unwrap();
    assert_eq!(cmp.reports[0].model, "blinn_phong", "{}", cmp.table);
    assert_eq!(
        cmp.reports.last().unwrap().model,
        "lambert",
        "{}",
        cmp.table
    );
    assert!(cmp.table.starts_with("| rank | model |"));
    assert!(std::fs::read_to_string(tmp("compare.svg"))
        .unwrap()
        .contains("<svg"));
}

#[test]
fn fit_from_a_merl_file() {
    let m = subject("blinn_phong:kd=0.4,ks=0.5,n=80,normalized=true");
    let path = tmp("fit.binary");
    MeasuredBrdf::from_brdf(m.brdf.as_ref(), [45, 45, 90])
        .write_merl(&path)
        .unwrap();
    let opts = FitOptions::new("blinn_phong")
        .fix("normalized", ParamValue::Bool(true))
        .fix("color", ParamValue::Color([0.8; 3]));
    let mut o = opts.clone();
    o.free = Some(vec!["kd".into(), "ks".into(), "n".into()]);
    let r = fit::run(&FitCommand {
        data: DataSource::from_path(&path),
        options: o,
        plot: Some(tmp("fit_merl.png")),
        report: None,
    })
    .unwrap();
    assert!((float_of(&r, "n") - 80.0).abs() < 2.0, "{}", r.to_text());
    assert!((float_of(&r, "ks") - 0.5).abs() < 0.02, "{}", r.to_text());
}
