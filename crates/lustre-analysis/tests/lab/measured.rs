//! Measured data: MERL and CSV round trips, the MERL layout and scales, interpolation
//! between cells.

use crate::{spec, subject, tmp, v3};
use lustre_analysis::gonio::{self, GonioGrid};
use lustre_analysis::measured::{
    from_half_diff, MeasuredBrdf, Measurements, MERL_DIMS, MERL_SCALE,
};
use lustre_analysis::plot;
use lustre_analysis::Subject;
use lustre_core::brdf::{Brdf, EvalContext};
use lustre_core::Vec3;
use std::sync::Arc;

#[test]
fn merl_round_trip_at_the_sample_directions() {
    let model = subject("blinn_phong:kd=0.5,ks=0.4,n=30,normalized=true,color=0.8/0.4/0.2");
    let dims = [18, 15, 24];
    let table = MeasuredBrdf::from_brdf(model.brdf.as_ref(), dims);
    let path = tmp("round_trip.binary");
    table.write_merl(&path).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(bytes.len(), 12 + 3 * 18 * 15 * 24 * 8);
    assert_eq!(i32::from_le_bytes(bytes[0..4].try_into().unwrap()), 18);
    let back = MeasuredBrdf::read_merl(&path).unwrap();
    assert_eq!(back.dims, dims);
    let ctx = EvalContext::RGB;
    let mut checked = 0;
    for i in 0..dims[0] {
        for j in 0..dims[1] {
            for k in 0..dims[2] {
                let (th, td, pd) = back.cell_angles(i, j, k);
                let (wi, wo) = from_half_diff(th, 0.0, td, pd);
                if wi[2] <= 1e-6 || wo[2] <= 1e-6 {
                    continue;
                }
                let got = back.eval_dirs(wi, wo);
                let want = model.brdf.eval(v3(wo), v3(wi), &ctx);
                for c in 0..3 {
                    let w = want[c] as f64;
                    assert!(
                        (got[c] - w).abs() <= 1e-6 * w.abs().max(1e-3),
                        "cell ({i},{j},{k}) channel {c}: {} vs {w}",
                        got[c]
                    );
                }
                checked += 1;
            }
        }
    }
    assert!(checked > 2000, "{checked}");
}

#[test]
fn merl_standard_file_layout_and_scales() {
    // A hand-made file: the standard header and a few chosen raw values.
    let n = 90 * 90 * 180;
    let mut bytes = Vec::with_capacity(12 + 3 * n * 8);
    for d in [90i32, 90, 180] {
        bytes.extend_from_slice(&d.to_le_bytes());
    }
    for c in 0..3 {
        for idx in 0..n {
            let raw: f64 = if idx == 0 { 1500.0 } else { 750.0 + c as f64 };
            bytes.extend_from_slice(&raw.to_le_bytes());
        }
    }
    let path = tmp("hand_made.binary");
    std::fs::write(&path, &bytes).unwrap();
    let m = MeasuredBrdf::read_merl(&path).unwrap();
    assert_eq!(m.dims, MERL_DIMS);
    // Cell (0, 0, 0) is theta_h = theta_d = phi_d = 0: the normal-incidence mirror pair.
    let v = m.lookup_nearest(0.0, 0.0, 0.0);
    assert!((v[0] - 1.0).abs() < 1e-12);
    assert!((v[1] - 1.15).abs() < 1e-12);
    assert!((v[2] - 1.66).abs() < 1e-12);
    // Any other cell: raw (750 + c) times the channel's scale.
    let v = m.lookup_nearest(0.4, 0.7, 1.3);
    for c in 0..3 {
        assert!((v[c] - (750.0 + c as f64) * MERL_SCALE[c]).abs() < 1e-12);
    }
    // The non-linear theta_h axis: index = sqrt(theta_h / (pi/2)) * 90.
    let (th, _, _) = m.cell_angles(45, 0, 0);
    assert!((th - 0.25 * std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    // Writing the table back gives the same raw values (to rounding of the scale factors).
    let again = m.to_merl_bytes();
    assert_eq!(again.len(), bytes.len());
    assert!(again[..12] == bytes[..12]);
    for (a, b) in again[12..].chunks_exact(8).zip(bytes[12..].chunks_exact(8)) {
        let (a, b) = (
            f64::from_le_bytes(a.try_into().unwrap()),
            f64::from_le_bytes(b.try_into().unwrap()),
        );
        assert!((a - b).abs() < 1e-9 * b.abs());
    }
}

#[test]
fn merl_interpolates_between_cells_and_renders_as_a_brdf() {
    let model = subject("phong:kd=0.6,ks=0.3,n=10,normalized=true");
    let table = MeasuredBrdf::from_brdf(model.brdf.as_ref(), [30, 30, 60]);
    // Half-way between two theta_d cells the trilinear value is the mean of the two.
    let (th, td0, pd) = table.cell_angles(10, 8, 5);
    let (_, td1, _) = table.cell_angles(10, 9, 5);
    let a = table.lookup(th, td0, pd);
    let b = table.lookup(th, td1, pd);
    let m = table.lookup(th, 0.5 * (td0 + td1), pd);
    for c in 0..3 {
        assert!((m[c] - 0.5 * (a[c] + b[c])).abs() < 1e-9);
    }
    // As a Brdf: close to the model between the cells, and reciprocal.
    let brdf: Arc<dyn Brdf> = Arc::new(table);
    let ctx = EvalContext::RGB;
    let wi = Vec3::new(0.3, 0.2, 0.93).normalize();
    let wo = Vec3::new(-0.4, 0.1, 0.91).normalize();
    let f = brdf.eval(wo, wi, &ctx);
    let g = brdf.eval(wi, wo, &ctx);
    let t = model.brdf.eval(wo, wi, &ctx);
    assert!((f[0] - g[0]).abs() < 1e-6);
    assert!((f[0] - t[0]).abs() < 0.05 * t[0], "{} vs {}", f[0], t[0]);
    let sphere = plot::sphere_data(
        &Subject::new("measured", brdf),
        &plot::SphereOptions::new(spec("lambert"), tmp("unused.png")),
    );
    assert!(sphere.pixels.iter().flatten().any(|p| p[0] > 0.1));
}

#[test]
fn csv_round_trip() {
    let model = subject("blinn_phong:kd=0.3,ks=0.6,n=25,color=0.9/0.5/0.1");
    let grid = GonioGrid {
        theta_i_deg: vec![0.0, 33.3, 61.0],
        phi_i_deg: vec![0.0, 45.0],
        theta_o_steps: 9,
        phi_o_steps: 12,
    };
    let data = gonio::measure(model.brdf.as_ref(), &grid, 0.05, 7);
    let path = tmp("round_trip.csv");
    data.write_csv(&path, &["a comment".to_string()]).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.starts_with("# a comment\ntheta_i_deg,phi_i_deg,theta_o_deg,phi_o_deg,r,g,b\n"));
    let back = Measurements::read_csv(&path).unwrap();
    assert_eq!(back.len(), data.len());
    for (a, b) in data.samples.iter().zip(&back.samples) {
        for (x, y) in [
            (a.theta_i, b.theta_i),
            (a.phi_i, b.phi_i),
            (a.theta_o, b.theta_o),
            (a.phi_o, b.phi_o),
        ] {
            assert!((x - y).abs() < 1e-12, "{x} vs {y}");
        }
        assert_eq!(a.value, b.value);
    }
}
