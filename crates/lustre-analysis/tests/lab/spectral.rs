//! Spectral curves at a wavelength against spectral evaluation, and the HTSG aluminium
//! experiment's figures and numbers.

use crate::{assert_png, spec, subject, tmp};
use lustre_analysis::plot;
use lustre_core::brdf::EvalContext;
use lustre_core::Vec3;

/// Each spectral series is eval() in spectral mode at its own wavelength, labelled in nm.
#[test]
fn polar_series_at_a_wavelength_equals_spectral_eval() {
    let models = vec![
        spec("htsg"),
        spec("conductor:material=Al,distribution=beckmann,alpha=0.3"),
    ];
    let mut o = plot::PolarOptions::new(models, tmp("polar_spectral.png"));
    o.theta_i_deg = vec![30.0, 70.0];
    o.wavelengths_nm = vec![450.0, 550.0, 650.0];
    o.steps = 60;
    let data = plot::polar(&o).unwrap();
    assert_eq!(data.series.len(), 2 * 2 * 3);
    assert_png(&tmp("polar_spectral.png"));
    let subjects = [
        subject("htsg"),
        subject("conductor:material=Al,distribution=beckmann,alpha=0.3"),
    ];
    for s in &data.series {
        let l = s.lambda_nm.expect("a spectral series");
        assert!(s.label.contains(&format!("{l} nm")), "{}", s.label);
        let ctx = EvalContext::spectral(lustre_core::spectrum::Wavelengths([l as f32; 4]));
        for ((&to, f), &v) in s.theta_o_deg.iter().zip(&s.f_r).zip(&s.value) {
            let (wi, wo) = plot::plane_directions(s.theta_i_deg, to);
            let e = subjects[s.model].brdf.eval(wo, wi, &ctx)[0] as f64;
            assert_eq!(f[0], e);
            assert_eq!(v, e);
        }
    }
    // HTSG is spectral: the same geometry differs between 450 and 650 nm.
    let peak = |k: usize| data.series[k].value.iter().copied().fold(0.0, f64::max);
    assert!(
        (peak(0) - peak(2)).abs() > 1e-3 * peak(0),
        "{} {}",
        peak(0),
        peak(2)
    );
}

#[test]
fn albedo_at_a_wavelength_equals_spectral_albedo() {
    let mut o = plot::AlbedoOptions::new(
        vec![spec("conductor:material=Cu,alpha=0.2")],
        tmp("albedo_spectral.png"),
    );
    o.wavelengths_nm = vec![450.0, 650.0];
    o.steps = 6;
    let series = plot::albedo(&o).unwrap();
    assert_eq!(series.len(), 2);
    let cu = subject("conductor:material=Cu,alpha=0.2");
    for s in &series {
        let l = s.lambda_nm.unwrap();
        let ctx = EvalContext::spectral(lustre_core::spectrum::Wavelengths([l as f32; 4]));
        for (&t, &v) in s.theta_deg.iter().zip(&s.value) {
            let w = Vec3::new(
                t.to_radians().sin() as f32,
                0.0,
                t.to_radians().cos() as f32,
            );
            assert_eq!(v, plot::accurate_albedo(cu.brdf.as_ref(), w, &ctx)[0]);
        }
    }
    // Copper reflects red far better than blue.
    assert!(series[1].value[0] > series[0].value[0] + 0.2);
}

#[test]
fn the_aluminium_experiment_writes_its_figures_and_reports_the_numbers() {
    use lustre_analysis::plot::htsg::{experiment, quadrature_albedo, ExperimentOptions};
    let mut e = ExperimentOptions::aluminium(tmp("aluminium"));
    e.wavelengths_nm = vec![550.0];
    e.theta_i_deg = vec![45.0, 80.0];
    assert!((e.beckmann_m() - 2.0 * 0.28 / 1.77).abs() < 1e-12);
    let r = experiment(&e).unwrap();
    for f in &r.files {
        assert!(f.exists(), "{}", f.display());
    }
    assert_eq!(r.polar.len(), 2);
    assert_eq!(r.polar[0].series.len(), 2); // HTSG and Cook-Torrance at 550 nm
    assert!(r.text.contains("e^-g 550") && r.text.contains("albedo HTSG 550"));
    // The quadrature albedo of a Lambertian is its reflectance (the rule's accuracy).
    let lam = subject("lambert:color=0.5");
    let a = quadrature_albedo(
        lam.brdf.as_ref(),
        Vec3::new(0.5, 0.0, 0.866),
        &plot::monochromatic(550.0),
    );
    assert!((a - 0.5).abs() < 1e-3, "{a}");
    // HTSG's albedo includes the mirror lobe: at 80 degrees it is e^(-g) ~ 0.4 of the light.
    let htsg = &r.albedo[0];
    let ct = &r.albedo[1];
    assert!(htsg.label.starts_with("HTSG") && ct.label.starts_with("Cook-Torrance"));
    for (&h, &c) in htsg.value.iter().zip(&ct.value) {
        assert!(h > 0.0 && h < 1.0 && c > 0.0 && c < 1.0, "{h} {c}");
    }
    // Away from grazing incidence the two models agree within a few percent (HTSG's rough
    // limit is the Beckmann Cook-Torrance); at normal incidence within 1%.
    assert!(
        (htsg.value[0] - ct.value[0]).abs() < 0.01 * ct.value[0],
        "{} {}",
        htsg.value[0],
        ct.value[0]
    );
}
