use super::merl::{rgb_of, spectrum_of};
use super::*;
use crate::conformance::{self, Expect};
use lustre_core::brdf::ParamValue;

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lustre-measured-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn cook(roughness: f64) -> std::sync::Arc<dyn Brdf> {
    crate::find("cook_torrance")
        .unwrap()
        .instantiate(&ParamSet::new().with("alpha", ParamValue::Float(roughness)))
        .unwrap()
        .brdf
}

/// The worst relative error of `m` against `truth` (green, RGB mode) away from grazing
/// angles: theta_i up to 60 degrees, theta_o from 5 to 65, three azimuths. `each` sees every
/// pair of directions with the value of `m` there.
fn worst_relative_error(
    m: &dyn Brdf,
    truth: &dyn Brdf,
    mut each: impl FnMut(Vec3, Vec3, f64),
) -> f64 {
    let ctx = EvalContext::RGB;
    let mut worst = 0.0f64;
    for ti in [0.0f32, 20.0, 40.0, 60.0] {
        for to in [5.0f32, 25.0, 45.0, 65.0] {
            for po in [0.0f32, 90.0, 180.0] {
                let wi = lustre_core::math::spherical_direction(ti.to_radians(), 0.0);
                let wo = lustre_core::math::spherical_direction(to.to_radians(), po.to_radians());
                let (a, b) = (
                    m.eval(wo, wi, &ctx)[1] as f64,
                    truth.eval(wo, wi, &ctx)[1] as f64,
                );
                worst = worst.max((a - b).abs() / b.max(1e-3));
                each(wo, wi, a);
            }
        }
    }
    worst
}

/// A gonio-style grid of a model: sources every `step` degrees, detector 2 x 4 degrees.
fn gonio_grid(brdf: &dyn Brdf, step: f64) -> Measurements {
    let mut samples = Vec::new();
    let mut ti = 0.0f64;
    while ti < 89.0 {
        for a in 0..45 {
            let to = (a as f64 + 0.5) * 2.0;
            for b in 0..90 {
                let po = b as f64 * 4.0;
                let wi = sph(ti.to_radians(), 0.0);
                let wo = sph(to.to_radians(), po.to_radians());
                let f = brdf.eval(to_vec3(wo), to_vec3(wi), &EvalContext::RGB);
                samples.push(Sample {
                    theta_i: ti.to_radians(),
                    phi_i: 0.0,
                    theta_o: to.to_radians(),
                    phi_o: po.to_radians(),
                    value: [f[0] as f64, f[1] as f64, f[2] as f64],
                });
            }
        }
        ti += step;
    }
    Measurements { samples }
}

#[test]
fn half_diff_inverts() {
    for &(th, ph, td, pd) in &[
        (0.3, 0.0, 0.5, 1.0),
        (0.01, 0.0, 1.2, -2.0),
        (0.9, 0.0, 0.2, 3.0),
    ] {
        let (wi, wo) = from_half_diff(th, ph, td, pd);
        let (a, b, c, d) = half_diff(wi, wo);
        assert!((a - th).abs() < 1e-9 && (b - ph).abs() < 1e-9);
        assert!(
            (c - td).abs() < 1e-9 && (d - pd).abs() < 1e-9,
            "{d} vs {pd}"
        );
    }
}

#[test]
fn csv_parse_errors_name_the_line_and_column() {
    let e = Measurements::parse_csv("# x\n10,0,20,180,0.1,0.1\n", Path::new("a.csv"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("a.csv:2") && e.contains("found 6"), "{e}");
    let e = Measurements::parse_csv("10,0,20,x,0.1,0.1,0.1\n", Path::new("a.csv"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("phi_o_deg"), "{e}");
    let m = Measurements::parse_csv("10,0,20,180,0.25\n", Path::new("a.csv")).unwrap();
    assert_eq!(m.samples[0].value, [0.25; 3]);
}

#[test]
fn merl_header_is_checked() {
    let e = MeasuredBrdf::parse_merl(&[0u8; 20], Path::new("m.binary"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("m.binary"), "{e}");
}

#[test]
fn an_incomplete_csv_grid_is_refused_with_the_count() {
    let text = "0,0,10,0,0.1\n0,0,20,0,0.1\n30,0,10,0,0.1\n";
    let m = Measurements::parse_csv(text, Path::new("g.csv")).unwrap();
    let e = GonioTable::from_measurements(&m, Path::new("g.csv"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("g.csv") && e.contains("1 of 4 cells"), "{e}");
}

#[test]
fn the_model_needs_a_file_and_names_it_when_it_is_bad() {
    let e = INFO.instantiate(&ParamSet::new()).unwrap_err();
    assert_eq!(e.param, "file");
    let bad = tmp("bad.csv");
    std::fs::write(
        &bad,
        "theta_i_deg,phi_i_deg,theta_o_deg,phi_o_deg,r,g,b\n1,2,3\n",
    )
    .unwrap();
    let e = INFO
        .instantiate(&ParamSet::new().with("file", ParamValue::Text(bad.display().to_string())))
        .unwrap_err();
    assert_eq!(e.param, "file");
    assert!(
        e.message.contains("bad.csv:2") && e.message.contains("found 3"),
        "{}",
        e.message
    );
    let e = INFO
        .instantiate(&ParamSet::new().with("file", ParamValue::Text("/no/such/file.binary".into())))
        .unwrap_err();
    assert!(e.message.contains("/no/such/file.binary"), "{}", e.message);
    assert!(needs_file(&INFO));
    assert!(!needs_file(&crate::lambert::INFO));
}

/// A MERL table of Cook-Torrance through the file format, as the registry model: close
/// to the model, fitted sampler, and the conformance suite (chi-square included).
#[test]
fn merl_material_matches_its_model_and_passes_conformance() {
    let truth = cook(0.3);
    let path = tmp("ct.binary");
    MeasuredBrdf::from_brdf(truth.as_ref(), [45, 45, 90])
        .write_merl(&path)
        .unwrap();
    let built = INFO
        .instantiate(&ParamSet::new().with("file", ParamValue::Text(path.display().to_string())))
        .unwrap();
    let m = built.brdf;
    let worst = worst_relative_error(m.as_ref(), truth.as_ref(), |_, _, _| {});
    assert!(worst < 0.08, "worst relative error {worst}");
    conformance::check(m.as_ref(), &Expect::reciprocal_unbounded());
}

#[test]
fn gonio_csv_material_matches_its_model_and_passes_conformance() {
    let truth = cook(0.4);
    let path = tmp("ct.csv");
    gonio_grid(truth.as_ref(), 5.0)
        .write_csv(&path, &[])
        .unwrap();
    let m = Measured::load(&path).unwrap();
    assert!(matches!(m.data, MeasuredData::Gonio(_)));
    assert!(m.lobe_m.is_some(), "a glossy table gets the lobe sampler");
    let worst = worst_relative_error(&m, truth.as_ref(), |wo, wi, a| {
        // Exactly reciprocal by construction.
        let r = m.eval(wi, wo, &EvalContext::RGB)[1] as f64;
        assert!((r - a).abs() <= 1e-6 * a.max(1e-6), "{r} vs {a}");
    });
    assert!(worst < 0.1, "worst relative error {worst}");
    conformance::check(&m, &Expect::reciprocal_unbounded());
}

/// Spectral mode keeps the magnitude of f_r above 1 (a glossy peak) and its hue.
#[test]
fn spectral_mode_keeps_glossy_peaks() {
    use lustre_core::spectrum::Wavelengths;
    let truth = cook(0.2);
    let m = Measured::new(MeasuredData::Merl(MeasuredBrdf::from_brdf(
        truth.as_ref(),
        [30, 30, 60],
    )));
    let wi = lustre_core::math::spherical_direction(0.5, 0.0);
    let wo = lustre_core::math::spherical_direction(0.5, std::f32::consts::PI);
    let rgb = m.eval(wo, wi, &EvalContext::RGB);
    assert!(rgb[1] > 1.0, "a peak above 1: {rgb:?}");
    let ctx = EvalContext::spectral(Wavelengths([550.0; 4]));
    let s = m.eval(wo, wi, &ctx)[0];
    assert!((s - rgb[1]).abs() < 0.1 * rgb[1], "{s} vs {}", rgb[1]);
}

#[test]
fn a_lambertian_table_samples_the_cosine() {
    let lam = crate::lambert::INFO
        .instantiate(&ParamSet::new())
        .unwrap()
        .brdf;
    let m = Measured::new(MeasuredData::Merl(MeasuredBrdf::from_brdf(
        lam.as_ref(),
        [16, 16, 32],
    )));
    assert_eq!(m.lobe_m, None);
    let wo = Vec3::new(0.3, 0.1, 0.9).normalize();
    let wi = Vec3::new(-0.2, 0.4, 0.8).normalize();
    let f = m.eval(wo, wi, &EvalContext::RGB)[0];
    assert!((f - 0.8 / std::f32::consts::PI).abs() < 1e-5, "{f}");
    conformance::check(&m, &Expect::reciprocal_conserving());
}

/// A Cook-Torrance model with a coloured F0 over a coloured body: bins of many hues.
fn coloured_cook() -> std::sync::Arc<dyn Brdf> {
    crate::find("cook_torrance")
        .unwrap()
        .instantiate(
            &ParamSet::new()
                .with("fresnel", ParamValue::Text("schlick".into()))
                .with("f0", ParamValue::Color([0.95, 0.64, 0.3]))
                .with("color", ParamValue::Color([0.2, 0.5, 0.7]))
                .with("alpha", ParamValue::Float(0.3)),
        )
        .unwrap()
        .brdf
}

/// Direction pairs over the hemisphere (between cells and at grazing angles).
fn direction_pairs() -> Vec<([f64; 3], [f64; 3])> {
    let mut out = Vec::new();
    for ti in [0.0f64, 7.0, 23.0, 41.0, 66.0, 84.0] {
        for to in [3.0f64, 19.0, 37.0, 58.0, 79.0] {
            for po in [0.0f64, 33.0, 95.0, 170.0, 181.0, 300.0] {
                out.push((
                    sph(ti.to_radians(), 0.4),
                    sph(to.to_radians(), 0.4 + po.to_radians()),
                ));
            }
        }
    }
    out
}

fn wavelength_sets() -> [lustre_core::spectrum::Wavelengths; 3] {
    use lustre_core::spectrum::Wavelengths;
    [
        Wavelengths([380.0, 455.5, 560.25, 700.0]),
        Wavelengths([361.0, 512.0, 640.0, 829.0]),
        Wavelengths([430.0, 480.0, 590.0, 610.0]),
    ]
}

/// Spectral mode blends the spectra of the bins a lookup interpolates; the stored spectra,
/// fitted on the first spectral evaluation, give exactly what fitting each bin's triple at
/// every evaluation gives, for both table layouts. Fitting reads the coefficient table (once
/// a bin, none for grey or unmeasured bins); evaluating afterwards reads none.
#[test]
fn stored_bin_spectra_are_the_per_evaluation_fits_exactly() {
    use lustre_core::color::rgb_table::lookups_on_this_thread;
    let merl = MeasuredBrdf::from_brdf(coloured_cook().as_ref(), [20, 20, 40]);
    let gonio = GonioTable::from_measurements(
        &gonio_grid(coloured_cook().as_ref(), 15.0),
        Path::new("t.csv"),
    )
    .unwrap();
    assert!(!merl.spectra_fitted());
    let before = lookups_on_this_thread();
    let stored = merl.bin_spectra();
    let fit = lookups_on_this_thread() - before;
    assert!(merl.spectra_fitted());
    assert!(
        fit > 0 && fit as usize <= merl.cells(),
        "{fit} reads for {} cells",
        merl.cells()
    );
    let _ = gonio.bin_spectra();
    let bits = |s: Spectrum| s.0.map(f32::to_bits);
    let mut nonzero = 0;
    for (wi, wo) in direction_pairs() {
        for w in &wavelength_sets() {
            let a = merl.eval_spectral(wi, wo, w);
            assert_eq!(
                bits(a),
                bits(merl.eval_spectral_with(wi, wo, w, Bins::Stored(stored)))
            );
            let b = gonio.eval_spectral(wi, wo, w);
            // The reference: every bin fitted again at this evaluation.
            let (fa, fb) = (
                merl.eval_spectral_with(wi, wo, w, Bins::Fresh),
                gonio.eval_spectral_with(wi, wo, w, Bins::Fresh),
            );
            assert_eq!(bits(a), bits(fa), "MERL {wi:?} {wo:?} {w:?}");
            assert_eq!(bits(b), bits(fb), "gonio {wi:?} {wo:?} {w:?}");
            assert!(a.is_finite() && b.is_finite());
            nonzero += (a.max_value() > 0.0) as usize;
        }
    }
    assert!(nonzero > 100, "{nonzero} evaluations reflect");
    // Evaluations through the model read no table (the reference fits above did).
    let m = Measured::new(MeasuredData::Merl(merl.clone()));
    let ctx = EvalContext::spectral(wavelength_sets()[0]);
    let _ = m.eval(Vec3::Z, Vec3::Z, &ctx);
    let start = lookups_on_this_thread();
    for (wi, wo) in direction_pairs() {
        let _ = m.eval(to_vec3(wo), to_vec3(wi), &ctx);
    }
    assert_eq!(
        lookups_on_this_thread(),
        start,
        "a fitted table's evaluation read the table"
    );
}

/// At a cell's own direction pair the blend is that cell's spectrum, which is the
/// per-evaluation upsampling of its triple; between cells the blend of spectra departs from
/// the spectrum of the blended triple by a small fraction, bounded here.
#[test]
fn a_cell_reads_its_own_spectrum_and_blends_stay_near_the_blended_triples() {
    let merl = MeasuredBrdf::from_brdf(coloured_cook().as_ref(), [20, 20, 40]);
    let w = wavelength_sets()[0];
    let ctx = EvalContext::spectral(w);
    let old = |wi, wo| spectrum_of(&ctx, rgb_of(merl.eval_dirs(wi, wo)));
    let mut cells = 0;
    for (i, j, k) in [
        (3, 4, 10),
        (7, 2, 25),
        (10, 11, 3),
        (14, 6, 33),
        (5, 15, 20),
    ] {
        let (th, td, pd) = merl.cell_angles(i, j, k);
        let (wi, wo) = from_half_diff(th, 0.0, td, pd);
        if wi[2] <= 1e-6 || wo[2] <= 1e-6 {
            continue;
        }
        let (a, b) = (merl.eval_spectral(wi, wo, &w), old(wi, wo));
        for l in 0..4 {
            assert!(
                (a[l] - b[l]).abs() <= 1e-4 * b[l].abs().max(1e-3),
                "cell {i} {j} {k}: {a:?} vs {b:?}"
            );
        }
        cells += 1;
    }
    assert!(cells >= 4);
    let mut worst = 0.0f32;
    for (wi, wo) in direction_pairs() {
        let (a, b) = (merl.eval_spectral(wi, wo, &w), old(wi, wo));
        for l in 0..4 {
            worst = worst.max((a[l] - b[l]).abs() / b[l].abs().max(0.05));
        }
    }
    eprintln!("MERL 20 x 20 x 40: blend of spectra vs spectrum of the blend: worst {worst:.2e}");
    assert!(worst < 0.05, "worst relative departure {worst}");
}

/// A grey bin is its value at every wavelength, a black or negative one zero.
#[test]
fn grey_and_black_bins_are_exact() {
    let w = wavelength_sets()[1];
    for v in [0.3, 1.0, 7.5] {
        let s = BinSpectrum::of([v; 3]).at(&w);
        assert_eq!(s.0, [v as f32; 4]);
        assert_eq!(s.0, BinSpectrum::fresh([v; 3], &w).0);
    }
    for v in [[0.0; 3], [-1.0, -2.0, -0.5], [f64::NAN; 3]] {
        assert_eq!(BinSpectrum::of(v).at(&w), Spectrum::ZERO);
    }
}
