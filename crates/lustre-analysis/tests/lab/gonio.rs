//! The virtual gonioreflectometer: its output integrates to the albedo, its CSV is the
//! documented one, and the rendered microfacet surface conserves energy and fits its slope.

use crate::{float_of, grid, spec, subject, tmp};
use lustre_analysis::fit;
use lustre_analysis::gonio::{self, GonioGrid, GonioOptions};
use lustre_analysis::measured::Measurements;
use lustre_core::brdf::EvalContext;
use lustre_core::Vec3;

#[test]
fn gonio_output_integrates_to_the_albedo() {
    let grid = grid(&[0.0, 30.0, 60.0], 90, 180);
    let ctx = EvalContext::RGB;
    for text in [
        "lambert:color=0.8/0.5/0.2",
        "blinn_phong:kd=0.5,ks=0.4,n=20,normalized=true",
        "phong:kd=0.3,ks=0.6,n=12,normalized=true",
    ] {
        let m = subject(text);
        let data = gonio::measure(m.brdf.as_ref(), &grid, 0.0, 0);
        for (ti, _, r) in gonio::reflectance(&data, &grid) {
            let wi = Vec3::new(
                (ti.to_radians().sin()) as f32,
                0.0,
                ti.to_radians().cos() as f32,
            );
            let a = m.brdf.albedo(wi, &ctx);
            for c in 0..3 {
                let tol = if text.starts_with("lambert") {
                    2e-3
                } else {
                    0.02
                };
                assert!(
                    (r[c] - a[c] as f64).abs() <= tol * (a[c] as f64).max(0.05),
                    "{text} at {ti}: gonio {} vs albedo {}",
                    r[c],
                    a[c]
                );
            }
        }
    }
}

#[test]
fn gonio_run_writes_the_documented_csv() {
    let out = tmp("gonio.csv");
    let report = gonio::run(&GonioOptions {
        specimen: gonio::Specimen::Model(spec("lambert:color=0.5")),
        grid: grid(&[20.0], 30, 60),
        noise: 0.0,
        seed: 1,
        output: out.clone(),
    })
    .unwrap();
    assert!((report.reflectance[0].2[0] - 0.5).abs() < 2e-3);
    let back = Measurements::read_csv(&out).unwrap();
    assert_eq!(back.len(), 30 * 60);
    let f = back.samples[0].value[0];
    assert!((f - 0.5 / std::f64::consts::PI).abs() < 1e-6);
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.contains("theta_i_deg,phi_i_deg,theta_o_deg,phi_o_deg,r,g,b"));
    assert!(gonio::run(&GonioOptions {
        specimen: gonio::Specimen::Model(spec("lambert")),
        grid: GonioGrid {
            theta_i_deg: vec![95.0],
            ..GonioGrid::default()
        },
        noise: 0.0,
        seed: 1,
        output: tmp("bad.csv"),
    })
    .is_err());
}

// The rendered microfacet surface

#[test]
fn heightfield_gonio_conserves_energy_and_fits_its_slope() {
    use lustre_analysis::heightfield::{HeightField, HeightFieldOptions};
    let grid = grid(&[0.0, 30.0, 60.0], 45, 90);
    let opts = HeightFieldOptions {
        resolution: 128,
        rms_slope: 0.15,
        rays: 150_000,
        ..HeightFieldOptions::default()
    };
    let field = HeightField::gaussian(&opts);
    assert!((field.rms_slope() - 0.15).abs() < 1e-9);
    let data = lustre_analysis::heightfield::measure_heightfield(&grid, &opts);
    // Perfect mirror facets: all the light comes back in one bounce, except what the
    // surface shadows or masks (a few per cent at these slopes).
    for (ti, _, r) in gonio::reflectance(&data, &grid) {
        assert!(
            r[0] <= 1.0 + 1e-9 && r[0] > 0.93,
            "theta_i {ti}: reflectance {}",
            r[0]
        );
    }
    let o = lustre_analysis::heightfield::slope_fit_options();
    let r = fit::fit(&data, &o).unwrap();
    // Beckmann's m is the RMS slope of the facets over both axes: sqrt(2) sigma.
    let want = 0.15 * 2f64.sqrt();
    let got = float_of(&r, "alpha");
    assert!(
        (got - want).abs() < 0.15 * want,
        "alpha {got}, RMS slope predicts {want}\n{}",
        r.to_text()
    );
}
