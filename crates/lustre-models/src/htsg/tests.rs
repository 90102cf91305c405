use super::*;
use crate::conformance::{self, Expect};
use lustre_core::brdf::{ParamDefault, ParamValue};
use lustre_core::math::spherical_direction;

fn dir(theta_deg: f64, phi_deg: f64) -> Vec3 {
    spherical_direction(theta_deg.to_radians() as f32, phi_deg.to_radians() as f32)
}

fn with(sigma0: f64, tau: f64, a: f32) -> Htsg {
    Htsg {
        sigma0,
        tau,
        uniform_diffuse: Rgb([a, a * 0.8, a * 0.6]).into(),
        ..Htsg::aluminium()
    }
}

fn spectral() -> EvalContext {
    EvalContext::spectral(Wavelengths([410.0, 500.0, 590.0, 680.0]))
}

#[test]
fn ln_gamma_matches_factorials() {
    let mut ln_fact = 0.0f64;
    for m in 1..=200u32 {
        ln_fact += (m as f64).ln();
        let v = ln_gamma(m as f64 + 1.0);
        assert!(
            (v - ln_fact).abs() <= 1e-13 * ln_fact.max(1.0),
            "ln {m}!: {v} vs {ln_fact}"
        );
    }
    assert!((ln_gamma(0.5) - 0.5723649429247004).abs() < 1e-14);
    assert!((ln_gamma(1001.0) - 5912.128178488163).abs() < 1e-10);
}

/// g of Eq. (79) for the paper's aluminium, sigma0 = 0.28 um, tau = 1.77 um, at lambda =
/// 0.55 um in the specular direction (theta_r = theta_i), computed by hand:
///   K = tan(t) erfc(tau / (2 sigma0 tan t)), tau/(2 sigma0) = 3.16071;
///   c = 2K / sqrt(8 pi) = 2K / 5.01326; x e^(x^2/2) = c; sigma = 0.28 / sqrt(1 + x^2);
///   g = (4 pi sigma cos t / 0.55)^2.
///  0 deg: K = 0, sigma = 0.28 exactly, g = (4 pi 0.28 / 0.55)^2 = 6.39742^2 = 40.9270.
/// 45 deg: tan = 1, erfc(3.16071) = 7.825e-6, c = 3.12e-6 -> sigma = 0.28 (to 1e-11),
///         g = 40.9270 / 2 = 20.4635.
/// 60 deg: tan = 1.73205, erfc(1.82484) = 0.0098597, K = 0.017077, c = 0.0068129,
///         x = 0.0068128, sigma = 0.279994, g = 40.9270 (0.279994/0.28)^2 / 4 = 10.2313.
/// 75 deg: tan = 3.73205, erfc(0.846915) = 0.231029, K = 0.862211, c = 0.343973,
///         x = 0.326155 (0.326155 e^0.053188 = 0.34397), sigma = 0.266199,
///         g = (4 pi 0.266199 0.258819 / 0.55)^2 = 1.57417^2 = 2.47799.
/// 85 deg: tan = 11.4301, erfc(0.276527) = 0.695744, K = 7.95243, c = 3.17256,
///         x = 1.32275 (1.32275 e^0.874834 = 3.1726), sigma = 0.168857,
///         g = (4 pi 0.168857 0.0871557 / 0.55)^2 = 0.336249^2 = 0.113064.
#[test]
fn g_for_the_aluminium_experiment() {
    let m = Htsg::aluminium();
    for (deg, g_hand) in [
        (0.0, 40.9270),
        (45.0, 20.4635),
        (60.0, 10.2313),
        (75.0, 2.47799),
        (85.0, 0.113064),
    ] {
        let t = f64::to_radians(deg);
        let g = m.g_value(t, t, 0.55);
        assert!(
            ((g - g_hand) / g_hand).abs() < 2e-5,
            "g({deg} deg) = {g}, by hand {g_hand}"
        );
        let f = m.specular_fraction(t, 0.55);
        assert!(
            ((-f.ln() - g_hand) / g_hand).abs() < 2e-5,
            "e^-g({deg} deg) = {f:e}"
        );
    }
    // The surface becomes a mirror at grazing incidence: e^(-g) increases with theta.
    let mut last = 0.0;
    for i in 0..=89 {
        let f = m.specular_fraction(f64::to_radians(i as f64), 0.55);
        assert!(f >= last, "e^-g not monotone at {i} deg");
        last = f;
    }
    assert!(m.specular_fraction(f64::to_radians(89.9), 0.55) > 0.99);
}

#[test]
fn effective_roughness_is_below_sigma0_and_tends_to_it_at_normal_incidence() {
    let (s0, tau) = (0.28, 1.77);
    assert_eq!(effective_sigma(s0, tau, 1.0, 1.0), s0);
    // sigma -> sigma0 as both angles -> 0.
    for deg in [1e-3, 0.1, 1.0, 5.0] {
        let c = f64::cos(f64::to_radians(deg));
        let s = effective_sigma(s0, tau, c, c);
        assert!((s - s0).abs() <= 1e-9 * s0, "{deg} deg: sigma {s}");
    }
    // sigma < sigma0 for every oblique pair (strictly, once K is representable), and it
    // decreases towards grazing.
    let mut last = s0;
    for i in 1..=180 {
        let deg = i as f64 * 0.5;
        let c = f64::cos(f64::to_radians(deg.min(89.999)));
        let s = effective_sigma(s0, tau, c, 1.0);
        assert!(s <= s0 && s <= last + 1e-15, "{deg} deg: sigma {s}");
        if deg >= 45.0 {
            assert!(s < s0, "{deg} deg: sigma {s} not below sigma0");
        }
        last = s;
    }
    // A rougher-sloped surface (tau / sigma0 small) loses more.
    let c = f64::cos(f64::to_radians(70.0));
    assert!(effective_sigma(1.0, 2.0, c, c) / 1.0 < effective_sigma(0.28, 1.77, c, c) / 0.28);
}

#[test]
fn newton_for_z0_converges() {
    for i in 0..=60 {
        let k = 10f64.powf(-8.0 + i as f64 * 0.25); // K_i + K_r from 1e-8 to 1e7
        let (x, it) = z0_ratio(k);
        let c = k / (8.0 * PI).sqrt();
        let res = x * (0.5 * x * x).exp() - c;
        assert!(res.abs() <= 1e-12 * c, "K = {k:e}: residual {res:e}");
        assert!(it <= 12, "K = {k:e}: {it} Newton steps");
    }
    assert_eq!(z0_ratio(0.0), (0.0, 0));
}

/// Brute force: every term from m = 1 to m_max, in log space.
fn brute(g: f64, a: f64, m_max: u32) -> f64 {
    let mut ln_fact = 0.0;
    let mut s = 0.0;
    for m in 1..=m_max {
        let mf = m as f64;
        ln_fact += mf.ln();
        s += (mf * g.ln() - g - ln_fact - mf.ln() - a / mf).exp();
    }
    s
}

#[test]
fn series_is_converged() {
    // The adaptive sum against all terms up to g + 40 sqrt(g) + 200 (the rest is below
    // 1e-300): relative difference below 2 SERIES_EPS + rounding, i.e. < 5e-9.
    for g in [
        1e-6, 0.01, 0.113, 1.0, 2.478, 10.23, 40.93, 95.5, 300.0, 999.0,
    ] {
        for a in [0.0, 0.1, 1.0, 10.0, 100.0, 1e3, 1e4] {
            let s = series(g, a, SERIES_EPS);
            let m_max = (g + 40.0 * g.sqrt() + 200.0 + 4.0 * a.sqrt()) as u32;
            let b = brute(g, a, m_max);
            if b < 1e-290 {
                assert!(s.value < 1e-280, "g {g} a {a}: {} vs {b}", s.value);
                continue;
            }
            let rel = ((s.value - b) / b).abs();
            assert!(
                rel < 5e-9,
                "g {g} a {a}: {} vs brute {b} (rel {rel:e}, {} terms)",
                s.value,
                s.terms
            );
        }
    }
    // Adding terms beyond the stopping point changes the value by less than the bound.
    for g in [0.5, 41.0, 500.0] {
        let s = series(g, 3.0, SERIES_EPS);
        let tighter = series(g, 3.0, 1e-15);
        assert!(tighter.terms > s.terms);
        assert!(((tighter.value - s.value) / s.value).abs() < 2.0 * SERIES_EPS);
    }
    // And ten terms are not enough for the Al case at normal incidence (g = 40.9).
    let ten = brute(40.93, 0.0, 10);
    let full = series(40.93, 0.0, SERIES_EPS).value;
    assert!(ten < 1e-6 * full, "ten terms {ten:e} vs {full:e}");
}

#[test]
fn series_terms_stay_affordable() {
    // About 2 sqrt(2 g ln(1/eps)) terms: 150 at g = 41, < 600 below the switch.
    let t41 = series(40.93, 0.0, SERIES_EPS).terms;
    assert!(t41 > 20 && t41 < 150, "{t41}");
    assert!(series(999.0, 0.0, SERIES_EPS).terms < 600);
    assert!(series(1e-3, 0.0, SERIES_EPS).terms <= 4);
}

#[test]
fn rough_limit_is_continuous_with_the_series() {
    // The bare forms at the switch g = 1000: relative mismatch (x^2 - 4x + 2)/(2g) to
    // first order, x = a/g. Stated bound: 0.2% for x <= 4 (D within e^-4 of its peak),
    // and 0.2% of the lobe's peak value (a = 0) everywhere.
    let g = G_ROUGH;
    let peak = series(g, 0.0, SERIES_EPS).value;
    for i in 0..=200 {
        let x = i as f64 * 0.1;
        let a = x * g;
        let s = series(g, a, SERIES_EPS).value;
        let r = rough_limit(g, a);
        let rel = ((s - r) / s).abs();
        if x <= 4.0 {
            assert!(rel < 2e-3, "x = {x}: relative mismatch {rel:e}");
        }
        assert!(
            (s - r).abs() < 2e-3 * peak,
            "x = {x}: mismatch {:e} of peak",
            (s - r).abs() / peak
        );
    }
    // With the blend, D is continuous in g: no jump at either end of the band.
    for a in [0.0, 500.0, 2000.0, 4000.0] {
        for g0 in [G_ROUGH, G_BLEND_END] {
            let lo = d_sum(g0 * (1.0 - 1e-12), a).value;
            let hi = d_sum(g0 * (1.0 + 1e-12), a).value;
            assert!(
                ((hi - lo) / lo).abs() < 1e-8,
                "jump at g = {g0}, a = {a}: {lo} {hi}"
            );
        }
    }
}

#[test]
fn geometry_factor_closed_form_matches_eq76() {
    for wo in conformance::test_directions() {
        for wi in conformance::test_directions() {
            let (o, i) = (unit64(wo), unit64(wi));
            let a = geometry_factor(o, i);
            let b = geometry_factor_eq76(o, i);
            assert!((a - b).abs() <= 1e-9 * a.max(1.0), "{wo} {wi}: {a} vs {b}");
        }
    }
    // In the specular direction v = 2 cos(theta) z, so G = 16 cos^4 / (4 cos^2) = 4 cos^2.
    let w = dir(60.0, 0.0);
    let m = Vec3::new(-w.x, -w.y, w.z);
    let g = geometry_factor(
        [w.x as f64, w.y as f64, w.z as f64],
        [m.x as f64, m.y as f64, m.z as f64],
    );
    assert!((g - 4.0 * 0.25).abs() < 1e-6);
}

#[test]
fn rough_limit_is_torrance_sparrow_beckmann() {
    // A surface rough against the wavelength (g > 1250 everywhere below): HTSG's rho_dd
    // equals F D_beckmann S / (4 cos_i cos_r) with m = 2 sigma / tau.
    let m = with(5.0, 30.0, 0.0);
    let ctx = EvalContext::RGB;
    let lambda = 0.532; // the G lane
    let (n, k) = m.index.at(1, 532.0, ColorMode::Rgb);
    for (ti, to, phi) in [
        (0.0, 10.0, 0.0),
        (30.0, 20.0, 180.0),
        (45.0, 40.0, 150.0),
        (20.0, 35.0, 90.0),
    ] {
        let (wi, wo) = (dir(ti, 0.0), dir(to, phi));
        let f = m.eval(wo, wi, &ctx)[1] as f64;
        let (ci, co) = (wi.z as f64, wo.z as f64);
        let sigma = effective_sigma(m.sigma0, m.tau, ci, co);
        assert!(g_of(sigma, ci, co, lambda) > G_BLEND_END);
        let h = (wo + wi).normalize();
        let hz = h.z as f64;
        let mb = 2.0 * sigma / m.tau;
        let tan2 = (1.0 - hz * hz) / (hz * hz);
        let d_beckmann = (-tan2 / (mb * mb)).exp() / (PI * mb * mb * hz.powi(4));
        let s = shadowing1(ci, m.sigma0, m.tau) * shadowing1(co, m.sigma0, m.tau);
        let fr = fresnel::conductor(wo.dot(h) as f64, n, k);
        let ts = fr * d_beckmann * s / (4.0 * ci * co);
        assert!(
            ((f - ts) / ts).abs() < 1e-4,
            "{ti} {to} {phi}: HTSG {f} vs TS {ts}"
        );
    }
}

#[test]
fn reciprocal_on_a_dense_grid() {
    for m in [Htsg::aluminium(), with(0.1, 3.0, 0.05), with(2.0, 5.0, 0.0)] {
        for ctx in [EvalContext::RGB, spectral()] {
            for ti in (0..=88).step_by(8) {
                for to in (0..=88).step_by(11) {
                    for phi in [0.0, 45.0, 170.0] {
                        let (a, b) = (dir(ti as f64, 0.0), dir(to as f64, phi));
                        let f = m.eval(a, b, &ctx);
                        let r = m.eval(b, a, &ctx);
                        for c in 0..LANES {
                            let tol = 1e-4 * f[c].abs().max(r[c].abs()) + 1e-30;
                            assert!((f[c] - r[c]).abs() <= tol, "{ti} {to} {phi}: {f:?} {r:?}");
                        }
                    }
                }
            }
        }
    }
}

#[test]
fn smooth_limit_is_a_fresnel_mirror() {
    let ctx = EvalContext::RGB;
    for sigma0 in [0.0, 1e-6] {
        let m = with(sigma0, 1.77, 0.0);
        for deg in [0.0, 30.0, 60.0, 80.0, 89.0] {
            let wo = dir(deg, 20.0);
            // No directional diffuse: exactly none at sigma0 = 0, and its albedo vanishes.
            for ti in (0..=89).step_by(7) {
                for phi in [0.0, 90.0, 200.0] {
                    let f = m.eval(wo, dir(ti as f64, phi), &ctx);
                    assert!(sigma0 > 0.0 || f.is_black(), "{deg}: rho_dd = {f:?}");
                }
            }
            let dd = conformance::albedo_adaptive(&m, wo, &ctx);
            assert!(
                dd.iter().all(|&v| v < 1e-6),
                "{sigma0} {deg}: dd albedo {dd:?}"
            );
            // The mirror keeps everything: e^-g -> 1 and its weight -> |F|^2.
            let t = f64::to_radians(deg);
            assert!(m.specular_fraction(t, 0.55) > 1.0 - 1e-9);
            let s = m.sample(wo, Vec2::new(0.0, 0.5), &ctx).unwrap();
            assert!(s.is_delta);
            for lane in 0..3 {
                let l = ctx.lambdas.0[lane];
                let (n, k) = m.index.at(lane, l, ColorMode::Rgb);
                let fr = fresnel::conductor(wo.z as f64, n, k);
                let w = s.f[lane] as f64 * s.wi.z as f64;
                assert!(
                    (w - fr).abs() < 1e-4,
                    "{sigma0} {deg} lane {lane}: {w} vs F {fr}"
                );
            }
        }
    }
    // Continuity of the limit: the directional diffuse shrinks with sigma0.
    let wo = dir(30.0, 0.0);
    let wi = dir(32.0, 180.0);
    let small = with(0.002, 1.77, 0.0).eval(wo, wi, &ctx).max_value();
    let smaller = with(0.0002, 1.77, 0.0).eval(wo, wi, &ctx).max_value();
    assert!(smaller < small && smaller < 0.02 * small.max(1e-30) + 1e-12);
}

#[test]
fn finite_and_non_negative_everywhere() {
    let mut thetas: Vec<f64> = (0..=89).map(|i| i as f64).collect();
    thetas.extend([89.5, 89.9, 89.99, 89.999, 89.9999]);
    let models = [
        Htsg::aluminium(),
        with(0.0, 1.77, 0.1),
        with(1e-4, 1.77, 0.0),
        with(0.05, 0.2, 0.02),
        with(3.0, 10.0, 0.0),
        with(20.0, 0.01, 0.3), // absurdly steep
        with(0.28, 200.0, 0.0),
        Htsg {
            index: Index::Rgb {
                eta: Rgb([0.2, 1.0, 1.5]),
                k: Rgb([3.0, 0.0, 8.0]),
            },
            ..Htsg::aluminium()
        },
    ];
    for m in &models {
        for ctx in [EvalContext::RGB, spectral()] {
            for &ti in thetas.iter().step_by(3).chain(thetas[90..].iter()) {
                for &to in thetas.iter().step_by(5).chain(thetas[90..].iter()) {
                    for phi in [0.0, 90.0, 179.0, 180.0] {
                        let (wi, wo) = (dir(ti, 0.0), dir(to, phi));
                        let f = m.eval(wo, wi, &ctx);
                        assert!(
                            f.is_finite() && f.min_value() >= 0.0,
                            "{m:?} {ti} {to} {phi}: {f:?}"
                        );
                        let p = m.pdf(wo, wi, &ctx);
                        assert!(p.is_finite() && p >= 0.0);
                    }
                }
                let wo = dir(ti, 0.0);
                for u in [0.0, 0.3, 0.7, 0.999_999] {
                    if let Some(s) = m.sample(wo, Vec2::new(u, 0.4), &ctx) {
                        assert!(s.f.is_finite() && s.pdf.is_finite() && s.pdf > 0.0);
                    }
                }
            }
            // Directions whose cosine is at the edge of f32.
            let flat = Vec3::new(1.0, 0.0, 1e-7).normalize();
            let f = m.eval(flat, flat, &ctx);
            assert!(f.is_finite() && f.min_value() >= 0.0, "{f:?}");
        }
    }
}

#[test]
fn conformance_aluminium() {
    conformance::check(&Htsg::aluminium(), &Expect::reciprocal_unbounded());
}

#[test]
fn conformance_other_surfaces() {
    for m in [
        with(0.05, 1.0, 0.05),
        with(1.0, 4.0, 0.0),
        with(0.0, 1.0, 0.1),
    ] {
        conformance::check(&m, &Expect::reciprocal_unbounded());
    }
}

#[test]
fn parameters_build_and_are_checked() {
    let built = INFO.instantiate(&ParamSet::new()).unwrap();
    assert!(built.warnings.is_empty());
    let err = INFO
        .instantiate(&ParamSet::new().with("material", ParamValue::Text("unobtainium".into())))
        .unwrap_err();
    assert_eq!(err.param, "material");
    assert!(err.message.contains("Al"), "{}", err.message);
    // material = "" takes eta and k: with Al's triples it matches the measured Al closely.
    let rgb = INFO
        .instantiate(&ParamSet::new().with("material", ParamValue::Text(String::new())))
        .unwrap();
    let (wo, wi) = (dir(30.0, 0.0), dir(40.0, 180.0));
    let a = built.brdf.eval(wo, wi, &EvalContext::RGB);
    let b = rgb.brdf.eval(wo, wi, &EvalContext::RGB);
    for c in 0..3 {
        assert!(((a[c] - b[c]) / a[c]).abs() < 0.01, "{a:?} {b:?}");
    }
    assert!(INFO
        .instantiate(&ParamSet::new().with("tau", ParamValue::Float(0.0)))
        .is_err());
    let steep = INFO
        .instantiate(&ParamSet::new().with("sigma0", ParamValue::Float(2.0)))
        .unwrap();
    assert_eq!(steep.warnings.len(), 1);
    assert!(INFO.params.iter().all(|p| p
        .check(&match p.default {
            ParamDefault::Float(v) => ParamValue::Float(v),
            ParamDefault::Color(c) => ParamValue::Color(c),
            ParamDefault::Bool(b) => ParamValue::Bool(b),
            ParamDefault::Text(t) => ParamValue::Text(t.into()),
        })
        .is_ok()));
}

/// The aluminium table of docs/htsg.md (sigma0 = 0.28 um, tau = 1.77 um), row by row,
/// at the precision it is printed with; and at normal incidence, where the shadowing
/// function is 1, g is Eq. (79) with sigma = sigma0: (2 pi sigma0 2 cos theta / lambda)^2.
#[test]
fn htsg_aluminium_table_matches_docs_and_paper() {
    let m = Htsg::aluminium();
    let g0 = (2.0 * PI * m.sigma0 / 0.55 * 2.0).powi(2);
    assert!((m.g_value(0.0, 0.0, 0.55) - g0).abs() < 1e-9 * g0);
    // theta_i, sigma / sigma0, g at 0.55 um, e^-g at 0.55 um and at 630 / 532 / 465 nm,
    // series terms at the mirror direction (docs/htsg.md, "The aluminium of the paper").
    let rows: [(f64, f64, f64, [f64; 4], u32); 6] = [
        (
            0.0,
            1.00000,
            40.927,
            [2.8e-14, 1.0e-19, 1.4e-25, 1.7e-18],
            77,
        ),
        (
            45.0,
            1.00000,
            20.464,
            [1.7e-7, 3.2e-10, 3.7e-13, 1.3e-9],
            52,
        ),
        (70.0, 0.99368, 4.727, [2.7e-2, 6.4e-3, 1.3e-3, 8.9e-3], 22),
        (75.0, 0.95071, 2.478, [0.151, 0.071, 0.031, 0.084], 16),
        (85.0, 0.60306, 0.113, [0.917, 0.886, 0.854, 0.893], 6),
        (89.0, 0.42246, 0.0022, [0.998, 0.998, 0.997, 0.998], 3),
    ];
    let close = |got: f64, want: f64, what: &str, deg: f64| {
        // Half a unit in the last printed digit: at most 5% of the two-digit entries
        // ("1.0e-19"), far less for the others.
        assert!(
            (got - want).abs() <= 0.051 * want.abs() + 1e-5,
            "theta_i {deg}: {what} {got}, docs/htsg.md {want}"
        );
    };
    for (deg, ratio, g, e, terms) in rows {
        let t = f64::to_radians(deg);
        let c = t.cos();
        close(
            effective_sigma(m.sigma0, m.tau, c, c) / m.sigma0,
            ratio,
            "sigma/sigma0",
            deg,
        );
        close(m.g_value(t, t, 0.55), g, "g", deg);
        for (lambda, want) in [0.630, 0.532, 0.465, 0.55].into_iter().zip(e) {
            close(m.specular_fraction(t, lambda), want, "e^-g", deg);
        }
        let w = dir(deg, 0.0);
        let mirror = Vec3::new(-w.x, -w.y, w.z);
        assert_eq!(
            m.series_terms(mirror, w, 0.55),
            terms,
            "theta_i {deg}: terms"
        );
    }
}

/// A textured a(lambda) (what a shading point in spectral mode hands the model: the value
/// with its texels' spectra) is read as those spectra: building the model and evaluating it
/// reads no coefficient table, and a smooth surface's continuous part is the blend itself.
#[test]
fn textured_uniform_diffuse_reads_its_texel_spectra_without_the_table() {
    use lustre_core::color::rgb_table::lookups_on_this_thread;
    use lustre_core::color::texel::{SpectralBlend, TexelCoeffs, TexelColor, TexelSpectrum};
    use std::sync::Arc;
    let (a, b) = ([0.25, 0.1, 0.02], [0.05, 0.2, 0.3]);
    let blend = SpectralBlend::lerp(
        &SpectralBlend::single(TexelCoeffs::of_rgb(a)),
        &SpectralBlend::single(TexelCoeffs::of_rgb(b)),
        0.25,
    )
    .unwrap();
    let texel = TexelColor {
        rgb: [0, 1, 2].map(|c| (a[c] + 0.25 * (b[c] - a[c])) as f64),
        spectrum: TexelSpectrum::from(blend),
    };
    let ctx = spectral();
    let expect = texel.spectrum.at(&ctx.lambdas);
    let (wo, wi) = (dir(30.0, 0.0), dir(50.0, 140.0));
    let before = lookups_on_this_thread();
    let build = |sigma0: f64| {
        let set = ParamSet::new()
            .with("sigma0", ParamValue::Float(sigma0))
            .with(
                "uniform_diffuse",
                ParamValue::Texel(Arc::new(texel.clone())),
            );
        (INFO.build)(&set).unwrap().brdf
    };
    let (smooth, rough) = (build(0.0), build(0.28));
    let f_smooth = smooth.eval(wo, wi, &ctx);
    let f_rough = rough.eval(wo, wi, &ctx);
    let _ = rough.sample(wo, Vec2::new(0.7, 0.3), &ctx);
    assert_eq!(
        lookups_on_this_thread(),
        before,
        "a build or evaluation read the table"
    );
    assert_eq!(f_smooth.0.map(f32::to_bits), expect.0.map(f32::to_bits));
    // The rough surface adds its directional diffuse, which is positive at every lane.
    for l in 0..LANES {
        assert!(
            f_rough[l] > expect[l],
            "lane {l}: {} vs {}",
            f_rough[l],
            expect[l]
        );
    }
    assert!(rough.lobes().contains(LobeFlags::NOT_ENERGY_CONSERVING));
}
