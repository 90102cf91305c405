//! The conformance suite every model passes (test-only).
//!
//! `check(model, expect)` runs, over a fixed spread of direction pairs:
//! 1. no negative, NaN or infinite values of f_r or pdf;
//! 2. reciprocity f(wo, wi) = f(wi, wo) when the model claims it;
//! 3. directional albedo <= 1 (within the estimator's error) for models that conserve
//!    energy, estimated by deterministic adaptive cubature of f_r cos over the hemisphere
//!    ([`albedo_adaptive`]) -- independent of the model's own sampler and robust to sharp
//!    lobes -- plus the reflectance of any delta lobe (read from the delta samples' weights);
//!    for models that do not conserve energy the measured maximum is reported instead
//!    ([`check_report`] returns it, `check` prints it);
//! 4. sample() agrees with eval() and pdf() at the direction it returns.
//!
//! The chi-square goodness-of-fit test of each sampler against its pdf lives in
//! [`chi_square`] and is called from here too. Its expected counts come from the same
//! adaptive cubature, so very sharp lobes (alpha down to ~0.01) are integrated correctly.

pub use crate::albedo::delta_albedo;
use lustre_core::brdf::{Brdf, EvalContext};
use lustre_core::math::{spherical_direction, Vec2, Vec3};
use lustre_core::sampling::{self, Rng};

#[derive(Clone, Debug)]
pub struct Expect {
    pub reciprocal: bool,
    pub energy_conserving: bool,
    /// Run the chi-square test of the sampler.
    pub chi_square: bool,
}

impl Expect {
    pub fn reciprocal_conserving() -> Expect {
        Expect {
            reciprocal: true,
            energy_conserving: true,
            chi_square: true,
        }
    }
    pub fn non_reciprocal_unbounded() -> Expect {
        Expect {
            reciprocal: false,
            energy_conserving: false,
            chi_square: true,
        }
    }
    /// Reciprocal, but its albedo may exceed 1 (measured and reported instead of asserted).
    pub fn reciprocal_unbounded() -> Expect {
        Expect {
            reciprocal: true,
            energy_conserving: false,
            chi_square: true,
        }
    }
}

/// A fixed spread of unit directions in the upper hemisphere, grazing ones included.
pub fn test_directions() -> Vec<Vec3> {
    let mut dirs = Vec::new();
    for &theta_deg in &[0.0f32, 10.0, 30.0, 45.0, 60.0, 75.0, 85.0, 89.0] {
        for &phi_deg in &[0.0f32, 37.0, 90.0, 160.0, 250.0] {
            dirs.push(spherical_direction(
                theta_deg.to_radians(),
                phi_deg.to_radians(),
            ));
            if theta_deg == 0.0 {
                break;
            }
        }
    }
    dirs
}

/// Directional albedo by stratified uniform hemisphere sampling (independent of the model's
/// sampler). Returns the mean over the lanes that carry data.
pub fn albedo_uniform(m: &dyn Brdf, wo: Vec3, n: usize, ctx: &EvalContext) -> [f64; 3] {
    let mut sum = [0f64; 3];
    let mut rng = Rng::new(12345, 1);
    for i in 0..n {
        for j in 0..n {
            let u = Vec2::new(
                (i as f32 + rng.uniform()) / n as f32,
                (j as f32 + rng.uniform()) / n as f32,
            );
            let wi = sampling::uniform_hemisphere(u);
            let f = m.eval(wo, wi, ctx);
            for (c, s) in sum.iter_mut().enumerate() {
                *s += (f[c] * wi.z) as f64 / sampling::UNIFORM_HEMISPHERE_PDF as f64;
            }
        }
    }
    sum.map(|s| s / (n * n) as f64)
}

/// Adaptive cubature over the sphere in (theta, phi) with the sin theta weight.
///
/// Each rectangle is estimated with the 2 x 2 Gauss-Legendre rule and split in four while
/// the split changes the estimate by more than `tol` (halved at each level) and by more
/// than 0.1% of itself, while `depth` remains. Deterministic and independent of any sampler.
pub mod cubature {
    use super::*;

    /// A rectangle is accepted when splitting it changes the estimate by less than this
    /// fraction (or by less than the absolute tolerance).
    const RELATIVE: f64 = 1e-3;

    /// Deepest subdivision: 4^7 rectangles per starting cell at most (a discontinuity, such
    /// as the edge of a pdf's support, would otherwise be chased forever).
    const MAX_DEPTH: u32 = 7;

    const GL: [f64; 2] = [0.211_324_865_405_187_1, 0.788_675_134_594_812_9];

    /// The 2 x 2 Gauss-Legendre estimate of int f(w) dw over one rectangle, for 3 lanes.
    fn rule(f: &dyn Fn(Vec3) -> [f64; 3], t0: f64, t1: f64, p0: f64, p1: f64) -> [f64; 3] {
        let mut s = [0f64; 3];
        for a in GL {
            for b in GL {
                let t = t0 + (t1 - t0) * a;
                let p = p0 + (p1 - p0) * b;
                let v = f(spherical_direction(t as f32, p as f32));
                let w = t.sin();
                for c in 0..3 {
                    s[c] += v[c] * w;
                }
            }
        }
        let area = 0.25 * (t1 - t0) * (p1 - p0);
        s.map(|v| v * area)
    }

    #[allow(clippy::too_many_arguments)]
    fn refine(
        f: &dyn Fn(Vec3) -> [f64; 3],
        t0: f64,
        t1: f64,
        p0: f64,
        p1: f64,
        coarse: [f64; 3],
        tol: f64,
        depth: u32,
    ) -> [f64; 3] {
        let (tm, pm) = (0.5 * (t0 + t1), 0.5 * (p0 + p1));
        let quads = [
            (t0, tm, p0, pm),
            (tm, t1, p0, pm),
            (t0, tm, pm, p1),
            (tm, t1, pm, p1),
        ];
        let ests = quads.map(|(a, b, c, d)| rule(f, a, b, c, d));
        let mut fine = [0f64; 3];
        for e in &ests {
            for c in 0..3 {
                fine[c] += e[c];
            }
        }
        let err = (0..3)
            .map(|c| (fine[c] - coarse[c]).abs())
            .fold(0.0, f64::max);
        let size = (0..3).map(|c| fine[c].abs()).fold(0.0, f64::max);
        if depth == 0 || err <= tol || err <= RELATIVE * size {
            return fine;
        }
        let mut out = [0f64; 3];
        for (q, e) in quads.iter().zip(ests) {
            let r = refine(f, q.0, q.1, q.2, q.3, e, tol * 0.5, depth - 1);
            for c in 0..3 {
                out[c] += r[c];
            }
        }
        out
    }

    /// int f(w) dw over theta in [t0, t1], phi in [p0, p1], starting from an n_t x n_p grid.
    #[allow(clippy::too_many_arguments)]
    pub fn integrate(
        f: &dyn Fn(Vec3) -> [f64; 3],
        t0: f64,
        t1: f64,
        p0: f64,
        p1: f64,
        n_t: usize,
        n_p: usize,
        tol: f64,
    ) -> [f64; 3] {
        let mut out = [0f64; 3];
        let (dt, dp) = ((t1 - t0) / n_t as f64, (p1 - p0) / n_p as f64);
        let cell_tol = tol / (n_t * n_p) as f64;
        for i in 0..n_t {
            for j in 0..n_p {
                let (a, b) = (t0 + i as f64 * dt, t0 + (i + 1) as f64 * dt);
                let (c, d) = (p0 + j as f64 * dp, p0 + (j + 1) as f64 * dp);
                let coarse = rule(f, a, b, c, d);
                let r = refine(f, a, b, c, d, coarse, cell_tol, MAX_DEPTH);
                for k in 0..3 {
                    out[k] += r[k];
                }
            }
        }
        out
    }
}

/// Directional albedo int f_r(wo, wi) cos theta_i dwi by adaptive cubature (no sampler).
pub fn albedo_adaptive(m: &dyn Brdf, wo: Vec3, ctx: &EvalContext) -> [f64; 3] {
    let f = |wi: Vec3| {
        let v = m.eval(wo, wi, ctx);
        let c = wi.z.max(0.0) as f64;
        [v[0] as f64 * c, v[1] as f64 * c, v[2] as f64 * c]
    };
    cubature::integrate(
        &f,
        0.0,
        std::f64::consts::FRAC_PI_2,
        0.0,
        2.0 * std::f64::consts::PI,
        8,
        16,
        2e-4,
    )
}

/// What a conformance run measured.
#[derive(Clone, Copy, Debug, Default)]
pub struct Report {
    /// The largest directional albedo over the test directions and lanes (delta lobes included).
    pub max_albedo: f64,
    /// The direction where it was found.
    pub worst_wo: Vec3,
    /// The directional albedo at normal incidence, mean of the three lanes.
    pub normal_albedo: f64,
}

/// Directional albedo (non-delta by cubature, plus delta lobes) over the test directions.
pub fn measure_albedo(m: &dyn Brdf) -> Report {
    let ctx = EvalContext::RGB;
    let mut report = Report::default();
    for wo in test_directions() {
        let a = albedo_adaptive(m, wo, &ctx);
        let d = delta_albedo(m, wo, &ctx);
        let total = [a[0] + d[0], a[1] + d[1], a[2] + d[2]];
        for v in total {
            if v > report.max_albedo {
                report.max_albedo = v;
                report.worst_wo = wo;
            }
        }
        if wo.z > 0.9999 {
            report.normal_albedo = (total[0] + total[1] + total[2]) / 3.0;
        }
    }
    report
}

pub fn check(m: &dyn Brdf, expect: &Expect) {
    let r = check_report(m, expect);
    if !expect.energy_conserving {
        eprintln!(
            "{m:?}: measured maximum directional albedo {:.4}",
            r.max_albedo
        );
    }
}

/// [`check_report`], printing the largest directional albedo it measured under `label`
/// (the figure docs/models.md quotes for a model whose bound is measured, not assumed).
pub fn check_printing(m: &dyn Brdf, expect: &Expect, label: impl std::fmt::Display) {
    let r = check_report(m, expect);
    eprintln!("{label}: max albedo {:.4}", r.max_albedo);
}

pub fn check_report(m: &dyn Brdf, expect: &Expect) -> Report {
    let ctx = EvalContext::RGB;
    let dirs = test_directions();
    // 1 and 2.
    for &wo in &dirs {
        for &wi in &dirs {
            let f = m.eval(wo, wi, &ctx);
            assert!(
                f.is_finite() && f.min_value() >= 0.0,
                "{m:?}: f({wo}, {wi}) = {f:?}"
            );
            let p = m.pdf(wo, wi, &ctx);
            assert!(p.is_finite() && p >= 0.0, "{m:?}: pdf({wo}, {wi}) = {p}");
            if expect.reciprocal {
                let g = m.eval(wi, wo, &ctx);
                for c in 0..3 {
                    let tol = 1e-4 * f[c].abs().max(g[c].abs()).max(1e-3);
                    assert!(
                        (f[c] - g[c]).abs() <= tol,
                        "{m:?}: not reciprocal at {wo}, {wi}: {} vs {}",
                        f[c],
                        g[c]
                    );
                }
            }
        }
    }
    // 3.
    let report = measure_albedo(m);
    if expect.energy_conserving {
        assert!(
            report.max_albedo <= 1.0 + 0.01,
            "{m:?}: albedo {} > 1 at wo = {}",
            report.max_albedo,
            report.worst_wo
        );
    }
    // 4.
    let mut rng = Rng::new(7, 3);
    for &wo in &dirs {
        for _ in 0..64 {
            let Some(s) = m.sample(wo, rng.uniform2(), &ctx) else {
                continue;
            };
            if s.is_delta {
                continue;
            }
            assert!(
                (s.wi.length() - 1.0).abs() < 1e-3,
                "{m:?}: sampled wi not unit"
            );
            let f = m.eval(wo, s.wi, &ctx);
            let p = m.pdf(wo, s.wi, &ctx);
            assert!(
                (s.pdf - p).abs() <= 1e-3 * p.max(1e-3),
                "{m:?}: sample pdf {} vs pdf() {}",
                s.pdf,
                p
            );
            for c in 0..3 {
                assert!(
                    (s.f[c] - f[c]).abs() <= 1e-3 * f[c].abs().max(1e-3),
                    "{m:?}: sample f {:?} vs eval {:?}",
                    s.f,
                    f
                );
            }
        }
    }
    if expect.chi_square {
        for &theta in &[0.0f32, 40.0, 80.0] {
            let wo = spherical_direction(theta.to_radians(), 0.3);
            chi_square::test(m, wo, &ctx);
        }
    }
    report
}

/// Chi-square goodness-of-fit of a sampler against its pdf (after pbrt-v4's and Mitsuba 3's
/// harnesses): bin the sphere in (cos theta, phi), histogram many samples, integrate the pdf
/// over each bin numerically, pool cells with an expected count below 5, and reject at a
/// significance of 1% corrected for the number of tests run in the suite (Sidak).
pub mod chi_square {
    use super::*;
    pub use crate::special::chi2_cdf;

    const THETA_BINS: usize = 10;
    const PHI_BINS: usize = 20;
    const SAMPLES: usize = 200_000;

    /// The two-number sampler, `Brdf::sample`, at wo against `pdf`.
    pub fn test(m: &dyn Brdf, wo: Vec3, ctx: &EvalContext) {
        let mut rng = Rng::new(99, (wo.z * 1000.0) as u64);
        test_draws(m, wo, ctx, || {
            m.sample(wo, rng.uniform2(), ctx)
                .map(|s| (s.wi, s.is_delta))
        });
    }

    /// Any sampler of `m` at wo against `pdf`: `draw` gives one sampled direction and
    /// whether it came from a delta lobe (those are counted, not binned: `pdf` leaves them
    /// out), or None where the sampler gives nothing.
    pub fn test_draws(
        m: &dyn Brdf,
        wo: Vec3,
        ctx: &EvalContext,
        mut draw: impl FnMut() -> Option<(Vec3, bool)>,
    ) {
        let mut observed = vec![0f64; THETA_BINS * PHI_BINS];
        let mut delta = 0usize;
        for _ in 0..SAMPLES {
            if let Some((wi, is_delta)) = draw() {
                if is_delta {
                    delta += 1;
                    continue;
                }
                observed[bin(wi)] += 1.0;
            }
        }
        if delta == SAMPLES {
            return;
        }
        // Expected counts: integrate the pdf over each bin by adaptive cubature in
        // (theta, phi), so that a lobe much narrower than a bin is still integrated
        // correctly (the pdf is defined on the whole sphere, so lower bins are integrated too).
        let mut expected = vec![0f64; THETA_BINS * PHI_BINS];
        let pdf = |w: Vec3| {
            let p = m.pdf(wo, w, ctx) as f64;
            [p, 0.0, 0.0]
        };
        for t in 0..THETA_BINS {
            // Bin t covers z in [z0, z1]: theta from acos(z1) to acos(z0).
            let z0 = -1.0 + 2.0 * t as f64 / THETA_BINS as f64;
            let z1 = -1.0 + 2.0 * (t + 1) as f64 / THETA_BINS as f64;
            let (th0, th1) = (z1.clamp(-1.0, 1.0).acos(), z0.clamp(-1.0, 1.0).acos());
            for p in 0..PHI_BINS {
                let p0 = 2.0 * std::f64::consts::PI * p as f64 / PHI_BINS as f64;
                let p1 = 2.0 * std::f64::consts::PI * (p + 1) as f64 / PHI_BINS as f64;
                let mass = cubature::integrate(&pdf, th0, th1, p0, p1, 3, 3, 1e-6)[0];
                expected[t * PHI_BINS + p] = mass * SAMPLES as f64;
            }
        }
        // Pool sparse cells.
        let mut order: Vec<usize> = (0..expected.len()).collect();
        order.sort_by(|&a, &b| expected[a].partial_cmp(&expected[b]).unwrap());
        let (mut chsq, mut dof) = (0f64, 0usize);
        let (mut pooled_obs, mut pooled_exp) = (0f64, 0f64);
        for &i in &order {
            if expected[i] == 0.0 {
                assert!(
                    observed[i] <= SAMPLES as f64 * 1e-5,
                    "{m:?}: {} samples where pdf is zero (bin {i}, wo = {wo})",
                    observed[i]
                );
                continue;
            }
            if expected[i] < 5.0 {
                pooled_obs += observed[i];
                pooled_exp += expected[i];
            } else {
                let d = observed[i] - expected[i];
                chsq += d * d / expected[i];
                dof += 1;
            }
        }
        if pooled_exp > 0.0 {
            let d = pooled_obs - pooled_exp;
            chsq += d * d / pooled_exp.max(5.0);
            dof += 1;
        }
        if dof < 2 {
            return;
        }
        let dof = dof - 1;
        let p_value = 1.0 - chi2_cdf(chsq, dof as f64);
        // 1% significance, Sidak-corrected for ~500 tests in the suite.
        let alpha = 1.0 - (1.0f64 - 0.01).powf(1.0 / 500.0);
        assert!(
            p_value > alpha,
            "{m:?}: chi-square test failed for wo = {wo}: chi2 = {chsq:.1}, dof = {dof}, p = {p_value:.2e}"
        );
    }

    fn bin(w: Vec3) -> usize {
        let z = w.z.clamp(-1.0, 1.0) as f64;
        let t = (((z + 1.0) / 2.0) * THETA_BINS as f64) as usize;
        let mut phi = (w.y as f64).atan2(w.x as f64);
        if phi < 0.0 {
            phi += 2.0 * std::f64::consts::PI;
        }
        let p = (phi / (2.0 * std::f64::consts::PI) * PHI_BINS as f64) as usize;
        t.min(THETA_BINS - 1) * PHI_BINS + p.min(PHI_BINS - 1)
    }
}
