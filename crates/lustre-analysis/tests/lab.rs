//! The laboratory's tests, one binary for the crate: measured-data round trips, the
//! gonioreflectometer's energy, fits that recover known parameters, plots whose numbers are
//! checked, spectral curves, and regressions. Each module under lab/ is one subject; the
//! helpers they share stand here.

use lustre_analysis::fit::FitReport;
use lustre_analysis::gonio::GonioGrid;
use lustre_analysis::{ModelSpec, Subject};
use lustre_core::brdf::ParamValue;
use lustre_core::Vec3;
use std::path::PathBuf;

#[path = "lab/fit.rs"]
mod fit;
#[path = "lab/gonio.rs"]
mod gonio;
#[path = "lab/measured.rs"]
mod measured;
#[path = "lab/plot.rs"]
mod plot;
#[path = "lab/regressions.rs"]
mod regressions;
#[path = "lab/spectral.rs"]
mod spectral;

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lustre-analysis-tests-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn spec(text: &str) -> ModelSpec {
    ModelSpec::parse(text).unwrap()
}

fn subject(text: &str) -> Subject {
    spec(text).build().unwrap()
}

/// A gonioreflectometer grid with its sources at the polar angles `theta_i` (degrees) and
/// azimuth 0, the detector's `theta_o_steps` x `phi_o_steps`.
fn grid(theta_i: &[f64], theta_o_steps: usize, phi_o_steps: usize) -> GonioGrid {
    GonioGrid {
        theta_i_deg: theta_i.to_vec(),
        phi_i_deg: vec![0.0],
        theta_o_steps,
        phi_o_steps,
    }
}

fn v3(w: [f64; 3]) -> Vec3 {
    Vec3::new(w[0] as f32, w[1] as f32, w[2] as f32)
}

fn assert_png(path: &std::path::Path) -> (u32, u32) {
    let img = image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    // Something was drawn: not a blank page.
    let rgb = img.to_rgb8();
    let non_white = rgb.pixels().filter(|p| p.0 != [255, 255, 255]).count();
    assert!(non_white > 1000, "{} looks empty", path.display());
    (img.width(), img.height())
}

/// A fitted parameter as one number: a colour as the mean of its channels.
fn float_of(report: &FitReport, name: &str) -> f64 {
    match report.params.get(name) {
        Some(ParamValue::Float(v)) => *v,
        Some(ParamValue::Color(c)) => (c[0] + c[1] + c[2]) / 3.0,
        other => panic!("{name}: {other:?}"),
    }
}
