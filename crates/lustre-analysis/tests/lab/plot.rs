//! Plots whose numbers are checked: polar series, slices, the lobe, albedo, sphere and card.

use crate::{assert_png, spec, subject, tmp};
use lustre_analysis::plot::{self, AxisScale, Channel, Quantity};
use lustre_core::brdf::EvalContext;
use lustre_core::Vec3;

#[test]
fn polar_series_equals_eval_at_its_angles() {
    let models = vec![
        spec("phong:kd=0.2,ks=0.7,n=20"),
        spec("lambert:color=0.6/0.3/0.2"),
    ];
    let mut o = plot::PolarOptions::new(models, tmp("polar.png"));
    o.theta_i_deg = vec![30.0, 60.0];
    o.quantity = Quantity::FrCos;
    o.steps = 90;
    let data = plot::polar(&o).unwrap();
    assert_eq!(data.series.len(), 4);
    assert_eq!(assert_png(&tmp("polar.png")), o.size);
    let ctx = EvalContext::RGB;
    for (s, m) in data
        .series
        .iter()
        .zip(["phong", "phong", "lambert", "lambert"])
    {
        let brdf = if m == "phong" {
            subject("phong:kd=0.2,ks=0.7,n=20")
        } else {
            subject("lambert:color=0.6/0.3/0.2")
        };
        assert_eq!(s.theta_o_deg.len(), 91);
        for ((&to, f), &v) in s.theta_o_deg.iter().zip(&s.f_r).zip(&s.value) {
            let ti = s.theta_i_deg.to_radians();
            let wi = Vec3::new(-(ti.sin() as f32), 0.0, ti.cos() as f32);
            let t = to.to_radians();
            let wo = Vec3::new(t.sin() as f32, 0.0, t.cos() as f32);
            let e = brdf.brdf.eval(wo, wi, &ctx);
            for c in 0..3 {
                assert_eq!(f[c], e[c] as f64);
            }
            let want = ti.cos() * (e[0] as f64 + e[1] as f64 + e[2] as f64) / 3.0;
            assert!((v - want).abs() <= 1e-12 * want.abs().max(1.0));
        }
    }
    // The peak of the Phong curve is at the mirror angle.
    let s = &data.series[0];
    let (imax, _) = s
        .value
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .unwrap();
    assert_eq!(s.theta_o_deg[imax], 30.0);
    // Normalised curves peak at 1 and keep their shape.
    let mut on = o.clone();
    on.normalize = true;
    on.output = tmp("polar_norm.png");
    let dn = plot::polar(&on).unwrap();
    for (a, b) in dn.series.iter().zip(&data.series) {
        let m = b.value.iter().copied().fold(0.0, f64::max);
        assert!((a.value.iter().copied().fold(0.0, f64::max) - 1.0).abs() < 1e-12);
        assert!((a.value[40] - b.value[40] / m).abs() < 1e-12);
    }
    // Log scale and SVG output.
    o.scale = AxisScale::Log { decades: 3.0 };
    o.output = tmp("polar.svg");
    let d = plot::polar(&o).unwrap();
    assert!((d.r_max / d.r_min - 1000.0).abs() < 1e-6);
    assert!(std::fs::read_to_string(tmp("polar.svg"))
        .unwrap()
        .contains("<svg"));
}

#[test]
fn slice_of_a_lambertian_is_constant() {
    let o = plot::SliceOptions::new(spec("lambert:color=0.7"), tmp("slice.png"));
    let d = plot::slice(&o).unwrap();
    assert_png(&tmp("slice.png"));
    let want = 0.7 / std::f64::consts::PI;
    // At phi_d = 90 degrees every (theta_h, theta_d) pair is above the horizon.
    assert!(d.value.iter().all(|v| v.is_finite()));
    for v in &d.value {
        assert!((v - want).abs() < 1e-6, "{v}");
    }
    assert!((d.max - d.min).abs() < 1e-6);
    // At phi_d = 0 (the plane of incidence) large theta_h + theta_d go below the horizon.
    let o0 = plot::SliceOptions {
        phi_d_deg: 0.0,
        ..plot::SliceOptions::new(spec("lambert:color=0.7"), tmp("slice0.svg"))
    };
    let d0 = plot::slice(&o0).unwrap();
    let defined: Vec<f64> = d0.value.iter().copied().filter(|v| v.is_finite()).collect();
    assert!(defined.len() > d0.value.len() / 3 && defined.len() < d0.value.len());
    for v in defined {
        assert!((v - want).abs() < 1e-6, "{v}");
    }
}

#[test]
fn slice_of_blinn_phong_depends_on_theta_h_only() {
    // Normalised Blinn-Phong without diffuse is a function of theta_h alone.
    let o = plot::SliceOptions {
        resolution: 30,
        ..plot::SliceOptions::new(
            spec("blinn_phong:kd=0,ks=1,n=10,normalized=true"),
            tmp("s2.svg"),
        )
    };
    let d = plot::slice(&o).unwrap();
    let n = d.theta_h_deg.len();
    for i in 0..n {
        let col: Vec<f64> = (0..n)
            .map(|j| d.value[j * n + i])
            .filter(|v| v.is_finite())
            .collect();
        for v in &col {
            assert!((v - col[0]).abs() < 1e-5 * col[0].max(1e-3));
        }
    }
}

#[test]
fn lobe_albedo_sphere_and_card_draw_and_return_their_numbers() {
    let lo = plot::LobeOptions::new(spec("blinn_phong:n=20"), tmp("lobe.png"));
    let d = plot::lobe3d(&lo).unwrap();
    assert_png(&tmp("lobe.png"));
    let max = d.value.iter().flatten().copied().fold(0.0, f64::max);
    assert_eq!(max, d.max);
    // The lobe's maximum is on the mirror side of the light (phi_o near 0 for phi_i = 180).
    let (mut best, mut at) = (0.0, 0.0);
    for (a, row) in d.value.iter().enumerate() {
        for (b, v) in row.iter().enumerate() {
            if *v > best {
                best = *v;
                at = d.phi_o_deg[b];
                let _ = a;
            }
        }
    }
    assert!(!(90.0..=270.0).contains(&at), "peak at phi_o = {at}");

    let ao = plot::AlbedoOptions::new(
        vec![spec("lambert:color=0.5"), spec("phong")],
        tmp("albedo.svg"),
    );
    let series = plot::albedo(&ao).unwrap();
    for v in &series[0].value {
        assert!((v - 0.5).abs() < 1e-6);
    }
    assert_eq!(series[1].theta_deg.len(), ao.steps + 1);

    let mut so = plot::SphereOptions::new(spec("lambert:color=1"), tmp("sphere.png"));
    so.light_theta_deg = 0.0;
    so.size = 65;
    so.supersample = 1;
    let s = plot::sphere(&so).unwrap();
    assert_eq!(assert_png(&tmp("sphere.png")), (65, 65));
    // Classic convention: a white Lambertian facing the light is exactly 1 at the centre.
    let n = s.size as usize;
    assert_eq!(n % 2, 1, "an odd disc has a pixel at its centre");
    let c = s.pixels[n / 2 * n + n / 2].unwrap();
    assert!((c[0] - 1.0).abs() < 1e-3, "{c:?}");
    assert!(s.pixels[0].is_none());

    let card = plot::CardOptions {
        polar: plot::PolarOptions::new(vec![spec("phong:n=40")], tmp("card.png")),
        light_theta_deg: 30.0,
        output: tmp("card.png"),
    };
    plot::card(&card).unwrap();
    let (w, h) = assert_png(&tmp("card.png"));
    assert_eq!(
        (w, h),
        (card.polar.size.0 + card.polar.size.1, card.polar.size.1)
    );
    let _ = Channel::Mean;
}
