//! Fitting a model's parameters to measured or gonioreflectometer data, and comparing models.
//!
//! # What is fitted
//!
//! Every `Float` parameter of the model ([`ModelInfo::params`]) and every `Color` parameter,
//! unless it is held in [`FitOptions::fixed`] or left out of [`FitOptions::free`]. Colours
//! are fitted as one grey value ([`ColorFit::Grey`], the default: one unknown, robust) or per
//! channel ([`ColorFit::PerChannel`]: three unknowns). `Bool`, `Choice` and `Text`
//! parameters are never fitted: they take the value in `fixed` or their default. Bounds are
//! the parameter list's ranges, narrowed by [`FitOptions::bounds`]. A parameter whose range
//! spans more than a factor of 50 (an exponent in [0, 10000], a roughness in [0.001, 1]) is
//! searched on a logarithmic scale, the others linearly. A parameter that does not change
//! f_r at the data when moved from its default (the ambient `ka` of the classic models, an
//! index of refraction the chosen Fresnel term ignores) is reported as such and kept; one
//! whose `active_when` the held choices rule out is not fitted at all unless named in `free`. A
//! parameter whose zero means "use another one" (default 0 at the bottom of its range and a
//! doc saying "0 = ...", like a microfacet model's `alpha_x` / `alpha_y` that default to the
//! isotropic `alpha`) is fitted only when named in `free`.
//!
//! # Error metrics ([`ErrorMetric`]), per sample and channel, with eps = 0.01 1/sr
//!
//! - `cosine_relative` (default): r = cos(theta_i) (f_model - f_data) / (f_data + eps) —
//!   relative error, so the dim diffuse tail counts as much as the highlight, with the
//!   cosine weighting that reflects how much each sample matters to a rendered image.
//! - `log`: r = ln(f_model cos(theta_i) + eps) - ln(f_data cos(theta_i) + eps) — the
//!   compressive metric of fits to shiny measured materials (Löw et al. 2012 use a similar
//!   log mapping).
//! - `cosine`: r = cos(theta_i) (f_model - f_data) — absolute, cosine weighted (the
//!   L2 metric on f_r cos theta_i of Ngan et al. 2005).
//!
//! The reported error is the root mean square of r over all samples and channels.
//!
//! Samples with theta_i or theta_o beyond [`FitOptions::max_theta_deg`] (80 degrees by
//! default) are left out: grazing measurements are the least reliable in a real instrument,
//! and there the models differ most by construction (a microfacet model's f_r grows like
//! 1 / cos theta_o, a normalised Phong lobe does not), so a few grazing samples would
//! otherwise decide the fit of the whole hemisphere.
//!
//! # The optimiser
//!
//! Levenberg-Marquardt (K. Levenberg 1944; D. W. Marquardt, *SIAM J. Appl. Math.* 11(2),
//! 1963) on the residual vector, in normalised coordinates t in [0, 1] per unknown, with a
//! forward-difference Jacobian, Marquardt's diagonal scaling (J^T J + lambda diag(J^T J)),
//! projection onto the box after each step, and an active set that freezes an unknown sitting
//! on a bound while the gradient pushes it outwards. Restarts are deterministic: the model's
//! default parameters plus the best of `probes` Halton points of the box (screened by their
//! cost) start `1 + restarts` short descents (a quarter of `max_iterations`, at least 8);
//! the best end point is then polished with up to `max_iterations` more. The same data and
//! options always give the same numbers.

use crate::measured::{sph, to_vec3, MeasuredBrdf, Measurements, Sample, Subsample};
use crate::{find_model, plot, AnalysisError, ModelSpec, Result, Subject};
use lustre_core::brdf::{
    Brdf, EvalContext, ModelInfo, ParamDefault, ParamKind, ParamSet, ParamValue,
};
use lustre_core::math::Vec3;
use rayon::prelude::*;
use std::path::PathBuf;
use std::sync::Arc;

mod report;
pub use report::{comparison_table, model_params};

/// The floor added to f_r in the relative and log metrics, in 1/sr.
pub const METRIC_EPS: f64 = 0.01;

/// How a model's mismatch with the data is measured (see the module page).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ErrorMetric {
    #[default]
    CosineRelative,
    Log,
    Cosine,
}

impl ErrorMetric {
    pub const ALL: [ErrorMetric; 3] = [
        ErrorMetric::CosineRelative,
        ErrorMetric::Log,
        ErrorMetric::Cosine,
    ];

    pub fn parse(s: &str) -> Option<ErrorMetric> {
        match s {
            "cosine_relative" | "relative" => Some(ErrorMetric::CosineRelative),
            "log" => Some(ErrorMetric::Log),
            "cosine" | "absolute" => Some(ErrorMetric::Cosine),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            ErrorMetric::CosineRelative => "cosine_relative",
            ErrorMetric::Log => "log",
            ErrorMetric::Cosine => "cosine",
        }
    }

    /// The residual of one sample channel.
    #[inline]
    pub fn residual(self, model: f64, data: f64, cos_i: f64) -> f64 {
        match self {
            ErrorMetric::CosineRelative => cos_i * (model - data) / (data.max(0.0) + METRIC_EPS),
            ErrorMetric::Log => {
                (model.max(0.0) * cos_i + METRIC_EPS).ln()
                    - (data.max(0.0) * cos_i + METRIC_EPS).ln()
            }
            ErrorMetric::Cosine => cos_i * (model - data),
        }
    }
}

/// How colour parameters are fitted.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ColorFit {
    /// One grey value for all three channels.
    #[default]
    Grey,
    /// One value per channel.
    PerChannel,
}

/// What to fit and how.
#[derive(Clone, Debug, PartialEq)]
pub struct FitOptions {
    /// The registry key of the model.
    pub model: String,
    /// Parameters held at these values (and the values of non-numeric parameters).
    /// Names the model does not have are ignored (so one set serves several models).
    pub fixed: ParamSet,
    /// When given, only these parameters are fitted (the other numeric ones keep their
    /// value in `fixed` or their default).
    pub free: Option<Vec<String>>,
    pub color_fit: ColorFit,
    pub metric: ErrorMetric,
    /// Descents started from the best Halton probes, beyond the one from the defaults.
    pub restarts: usize,
    /// Halton points of the parameter box screened for starting points.
    pub probes: usize,
    /// Levenberg-Marquardt iterations per descent.
    pub max_iterations: usize,
    /// Narrower bounds (name, min, max) than the parameter list's.
    pub bounds: Vec<(String, f64, f64)>,
    /// Samples with theta_i or theta_o beyond this (degrees) are left out of the fit.
    pub max_theta_deg: f64,
}

impl FitOptions {
    /// Defaults: grey colours, cosine-relative metric, 4 restarts from 64 probes, 60
    /// iterations, samples within 80 degrees of the normal.
    pub fn new(model: &str) -> FitOptions {
        FitOptions {
            model: model.to_string(),
            fixed: ParamSet::new(),
            free: None,
            color_fit: ColorFit::Grey,
            metric: ErrorMetric::CosineRelative,
            restarts: 4,
            probes: 64,
            max_iterations: 60,
            bounds: Vec::new(),
            max_theta_deg: 80.0,
        }
    }

    pub fn fix(mut self, name: &str, v: ParamValue) -> FitOptions {
        self.fixed.set(name, v);
        self
    }
}

/// One fitted parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct FittedParam {
    pub name: String,
    pub value: ParamValue,
    pub min: f64,
    pub max: f64,
    /// Ended on (within 1e-6 of) a bound of its box.
    pub at_bound: bool,
    /// False when changing it did not change f_r at the data (not identifiable).
    pub sensitive: bool,
}

/// The RMS error of a fit under each metric.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MetricErrors {
    pub cosine_relative: f64,
    pub log: f64,
    pub cosine: f64,
}

/// The outcome of a fit.
#[derive(Clone, Debug, PartialEq)]
pub struct FitReport {
    pub model: String,
    /// The complete parameter set (fitted values and the held ones), ready to instantiate.
    pub params: ParamSet,
    pub fitted: Vec<FittedParam>,
    pub metric: ErrorMetric,
    /// RMS residual under `metric`.
    pub error: f64,
    pub errors: MetricErrors,
    pub samples: usize,
    /// Model evaluations over the whole data set (cost and Jacobian columns).
    pub evaluations: usize,
    pub descents: usize,
}

impl FitReport {
    /// The fitted model as a spec (for plotting or rendering).
    pub fn spec(&self) -> ModelSpec {
        ModelSpec::model(&self.model, self.params.clone()).with_label(format!("{} fit", self.model))
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Scale {
    Linear,
    /// v = lo (hi / lo)^t, lo > 0.
    Log,
    /// v = lo + (1 + hi - lo)^t - 1.
    Log1p,
}

#[derive(Clone, Debug)]
struct Var {
    name: &'static str,
    /// None for a Float or a grey colour; the channel for per-channel colours.
    channel: Option<usize>,
    is_color: bool,
    lo: f64,
    hi: f64,
    scale: Scale,
}

impl Var {
    fn value(&self, t: f64) -> f64 {
        let t = t.clamp(0.0, 1.0);
        let v = match self.scale {
            Scale::Linear => self.lo + t * (self.hi - self.lo),
            Scale::Log => self.lo * (self.hi / self.lo).powf(t),
            Scale::Log1p => self.lo + (1.0 + self.hi - self.lo).powf(t) - 1.0,
        };
        v.clamp(self.lo, self.hi)
    }
    fn t(&self, v: f64) -> f64 {
        let v = v.clamp(self.lo, self.hi);
        let t = match self.scale {
            Scale::Linear => {
                if self.hi > self.lo {
                    (v - self.lo) / (self.hi - self.lo)
                } else {
                    0.0
                }
            }
            Scale::Log => (v / self.lo).ln() / (self.hi / self.lo).ln(),
            Scale::Log1p => (1.0 + v - self.lo).ln() / (1.0 + self.hi - self.lo).ln(),
        };
        t.clamp(0.0, 1.0)
    }
}

fn make_vars(info: &ModelInfo, opts: &FitOptions) -> Result<Vec<Var>> {
    if let Some(free) = &opts.free {
        for n in free {
            if info.param(n).is_none() {
                return Err(AnalysisError::Invalid(format!(
                    "{}: cannot fit unknown parameter '{n}'",
                    info.key
                )));
            }
        }
    }
    let mut vars = Vec::new();
    for p in info.params {
        let chosen = match &opts.free {
            Some(free) => free.iter().any(|n| n == p.name),
            // A parameter the held choices make inactive (`ior` when `fresnel` is not
            // "dielectric") is no unknown.
            None => {
                opts.fixed.get(p.name).is_none()
                    && !is_zero_switch(p)
                    && p.is_active(info, &opts.fixed)
            }
        };
        if !chosen {
            continue;
        }
        let (min, max, is_color) = match p.kind {
            ParamKind::Float { min, max } => (min, max, false),
            ParamKind::Color { min, max } => (min, max, true),
            _ => continue,
        };
        let (mut lo, mut hi) = (min, max);
        if let Some((_, a, b)) = opts.bounds.iter().find(|(n, _, _)| n == p.name) {
            lo = a.max(min);
            hi = b.min(max);
            if lo.is_nan() || hi.is_nan() || lo > hi {
                return Err(AnalysisError::Invalid(format!(
                    "{}: bounds for '{}' [{a}, {b}] do not meet its range [{min}, {max}]",
                    info.key, p.name
                )));
            }
        }
        let scale = if lo > 0.0 && hi / lo > 50.0 {
            Scale::Log
        } else if lo >= 0.0 && hi - lo > 50.0 {
            Scale::Log1p
        } else {
            Scale::Linear
        };
        let channels: Vec<Option<usize>> = if is_color && opts.color_fit == ColorFit::PerChannel {
            vec![Some(0), Some(1), Some(2)]
        } else {
            vec![None]
        };
        for channel in channels {
            vars.push(Var {
                name: p.name,
                channel,
                is_color,
                lo,
                hi,
                scale,
            });
        }
    }
    Ok(vars)
}

fn default_value(d: ParamDefault) -> ParamValue {
    match d {
        ParamDefault::Float(v) => ParamValue::Float(v),
        ParamDefault::Color(c) => ParamValue::Color(c),
        ParamDefault::Bool(b) => ParamValue::Bool(b),
        ParamDefault::Text(t) => ParamValue::Text(t.to_string()),
    }
}

/// A parameter whose zero means "use another parameter" (its default is 0, the bottom of its
/// range, and its doc says "0 = ..." or "0 means"): fitting it would jump across that switch.
fn is_zero_switch(p: &lustre_core::brdf::ParamInfo) -> bool {
    matches!(
        (p.kind, p.default),
        (ParamKind::Float { min, .. }, ParamDefault::Float(d)) if min == 0.0 && d == 0.0
    ) && (p.doc.contains("0 = ") || p.doc.contains("0 means"))
}

/// The fixed parameters that this model has (others are dropped).
fn fixed_for(info: &ModelInfo, fixed: &ParamSet) -> ParamSet {
    ParamSet {
        values: fixed
            .values
            .iter()
            .filter(|(n, _)| info.param(n).is_some())
            .cloned()
            .collect(),
    }
}

fn params_at(info: &ModelInfo, vars: &[Var], t: &[f64], fixed: &ParamSet) -> ParamSet {
    let mut set = fixed.clone();
    for (var, &ti) in vars.iter().zip(t) {
        let v = var.value(ti);
        if !var.is_color {
            set.set(var.name, ParamValue::Float(v));
            continue;
        }
        match var.channel {
            None => set.set(var.name, ParamValue::Color([v; 3])),
            Some(c) => {
                let mut col = match set.get(var.name) {
                    Some(ParamValue::Color(col)) => *col,
                    Some(ParamValue::Float(g)) => [*g; 3],
                    _ => match info.param(var.name).map(|p| p.default) {
                        Some(ParamDefault::Color(col)) => col,
                        _ => [v; 3],
                    },
                };
                col[c] = v;
                set.set(var.name, ParamValue::Color(col));
            }
        }
    }
    set
}

fn default_t(info: &ModelInfo, vars: &[Var], fixed: &ParamSet) -> Vec<f64> {
    vars.iter()
        .map(|var| {
            let v = match (fixed.get(var.name), info.param(var.name).map(|p| p.default)) {
                (Some(ParamValue::Float(x)), _) => *x,
                (Some(ParamValue::Color(c)), _) => c[var.channel.unwrap_or(0)],
                (_, Some(ParamDefault::Float(x))) => x,
                (_, Some(ParamDefault::Color(c))) => match var.channel {
                    Some(ch) => c[ch],
                    None => (c[0] + c[1] + c[2]) / 3.0,
                },
                _ => var.lo,
            };
            var.t(v)
        })
        .collect()
}

/// Precomputed geometry of one sample.
struct Prepared {
    wi: Vec3,
    wo: Vec3,
    cos_i: f64,
    value: [f64; 3],
}

struct Problem<'a> {
    info: &'static ModelInfo,
    vars: Vec<Var>,
    fixed: ParamSet,
    data: Vec<Prepared>,
    metric: ErrorMetric,
    evaluations: std::sync::atomic::AtomicUsize,
    _marker: std::marker::PhantomData<&'a ()>,
}

/// The residual a model that fails to build gets (per sample channel).
const FAILED_RESIDUAL: f64 = 1e3;

impl Problem<'_> {
    fn brdf(&self, t: &[f64]) -> Option<Arc<dyn Brdf>> {
        let set = params_at(self.info, &self.vars, t, &self.fixed);
        self.info.instantiate(&set).ok().map(|b| b.brdf)
    }

    fn residuals(&self, t: &[f64]) -> Vec<f64> {
        self.evaluations
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let Some(brdf) = self.brdf(t) else {
            return vec![FAILED_RESIDUAL; 3 * self.data.len()];
        };
        residuals_of(brdf.as_ref(), &self.data, self.metric)
    }
}

fn residuals_of(brdf: &dyn Brdf, data: &[Prepared], metric: ErrorMetric) -> Vec<f64> {
    let ctx = EvalContext::RGB;
    let mut out = vec![0.0; 3 * data.len()];
    out.par_chunks_mut(3 * 512)
        .zip(data.par_chunks(512))
        .for_each(|(r, d)| {
            for (k, s) in d.iter().enumerate() {
                let f = brdf.eval(s.wo, s.wi, &ctx);
                for c in 0..3 {
                    let v = f[c] as f64;
                    let v = if v.is_finite() { v } else { 1e6 };
                    r[3 * k + c] = metric.residual(v, s.value[c], s.cos_i);
                }
            }
        });
    out
}

/// The samples used for fitting: both directions within `max_theta` of the normal.
fn prepare(data: &[Sample], max_theta: f64) -> Vec<Prepared> {
    let limit = max_theta.min(std::f64::consts::FRAC_PI_2 - 1e-9);
    data.iter()
        .filter(|s| s.theta_i <= limit && s.theta_o <= limit)
        .map(|s| Prepared {
            wi: to_vec3(sph(s.theta_i, s.phi_i)),
            wo: to_vec3(sph(s.theta_o, s.phi_o)),
            cos_i: s.theta_i.cos(),
            value: s.value,
        })
        .collect()
}

fn half_sq(r: &[f64]) -> f64 {
    0.5 * r.iter().map(|x| x * x).sum::<f64>()
}

fn rms(r: &[f64]) -> f64 {
    if r.is_empty() {
        0.0
    } else {
        (r.iter().map(|x| x * x).sum::<f64>() / r.len() as f64).sqrt()
    }
}

/// The RMS error of any BRDF against the data under each metric (samples with both
/// directions within `max_theta_deg` of the normal).
pub fn errors_of(brdf: &dyn Brdf, data: &Measurements, max_theta_deg: f64) -> MetricErrors {
    let p = prepare(&data.samples, max_theta_deg.to_radians());
    MetricErrors {
        cosine_relative: rms(&residuals_of(brdf, &p, ErrorMetric::CosineRelative)),
        log: rms(&residuals_of(brdf, &p, ErrorMetric::Log)),
        cosine: rms(&residuals_of(brdf, &p, ErrorMetric::Cosine)),
    }
}

/// The radical inverse of `i` in base `b` (the Halton sequence's coordinate).
fn radical_inverse(mut i: u64, b: u64) -> f64 {
    let inv = 1.0 / b as f64;
    let (mut f, mut r) = (inv, 0.0);
    while i > 0 {
        r += f * (i % b) as f64;
        i /= b;
        f *= inv;
    }
    r
}

const PRIMES: [u64; 24] = [
    2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53, 59, 61, 67, 71, 73, 79, 83, 89,
];

/// Solve the symmetric system `a x = b` (n x n, row-major) by Gaussian elimination with
/// partial pivoting. None when singular.
fn solve(mut a: Vec<f64>, mut b: Vec<f64>, n: usize) -> Option<Vec<f64>> {
    for col in 0..n {
        let piv =
            (col..n).max_by(|&i, &j| a[i * n + col].abs().total_cmp(&a[j * n + col].abs()))?;
        if a[piv * n + col].abs() < 1e-300 {
            return None;
        }
        if piv != col {
            for k in 0..n {
                a.swap(piv * n + k, col * n + k);
            }
            b.swap(piv, col);
        }
        for row in col + 1..n {
            let f = a[row * n + col] / a[col * n + col];
            if f != 0.0 {
                for k in col..n {
                    a[row * n + k] -= f * a[col * n + k];
                }
                b[row] -= f * b[col];
            }
        }
    }
    let mut x = vec![0.0; n];
    for row in (0..n).rev() {
        let mut s = b[row];
        for k in row + 1..n {
            s -= a[row * n + k] * x[k];
        }
        x[row] = s / a[row * n + row];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

struct Descent {
    t: Vec<f64>,
    cost: f64,
    sensitive: Vec<bool>,
}

/// Forward-difference Jacobian (columns), stepping backwards at the upper bound.
fn jacobian(p: &Problem, t: &[f64], r: &[f64]) -> Vec<Vec<f64>> {
    const H: f64 = 1e-5;
    (0..t.len())
        .map(|j| {
            let mut tt = t.to_vec();
            let h = if t[j] + H <= 1.0 { H } else { -H };
            tt[j] += h;
            let r2 = p.residuals(&tt);
            r2.iter().zip(r).map(|(a, b)| (a - b) / h).collect()
        })
        .collect()
}

fn levenberg_marquardt(p: &Problem, t0: Vec<f64>, max_iterations: usize) -> Descent {
    let k = t0.len();
    let mut t = t0;
    let mut r = p.residuals(&t);
    let mut cost = half_sq(&r);
    let mut lambda = 1e-3;
    let mut sensitive = vec![true; k];
    for _ in 0..max_iterations {
        let jac = jacobian(p, &t, &r);
        let mut a = vec![0.0; k * k];
        let mut g = vec![0.0; k];
        for i in 0..k {
            g[i] = jac[i].iter().zip(&r).map(|(x, y)| x * y).sum();
            for j in i..k {
                let v: f64 = jac[i].iter().zip(&jac[j]).map(|(x, y)| x * y).sum();
                a[i * k + j] = v;
                a[j * k + i] = v;
            }
        }
        for i in 0..k {
            sensitive[i] = a[i * k + i] > 0.0;
        }
        // The active set: unknowns free to move this iteration.
        let free: Vec<usize> = (0..k)
            .filter(|&i| {
                sensitive[i] && !((t[i] <= 0.0 && g[i] > 0.0) || (t[i] >= 1.0 && g[i] < 0.0))
            })
            .collect();
        if free.is_empty() {
            break;
        }
        let m = free.len();
        let mut improved = false;
        let mut converged = false;
        for _ in 0..12 {
            let mut aa = vec![0.0; m * m];
            let mut bb = vec![0.0; m];
            for (ii, &i) in free.iter().enumerate() {
                bb[ii] = -g[i];
                for (jj, &j) in free.iter().enumerate() {
                    aa[ii * m + jj] = a[i * k + j];
                }
                aa[ii * m + ii] += lambda * a[i * k + i] + 1e-12;
            }
            let Some(delta) = solve(aa, bb, m) else {
                lambda *= 10.0;
                continue;
            };
            let mut tn = t.clone();
            for (ii, &i) in free.iter().enumerate() {
                tn[i] = (t[i] + delta[ii]).clamp(0.0, 1.0);
            }
            let step: f64 = tn
                .iter()
                .zip(&t)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            let rn = p.residuals(&tn);
            let cn = half_sq(&rn);
            if cn < cost {
                let rel = (cost - cn) / cost.max(1e-300);
                t = tn;
                r = rn;
                cost = cn;
                lambda = (lambda / 3.0).max(1e-12);
                improved = true;
                if rel < 1e-9 || step < 1e-10 || cost < 1e-24 * r.len() as f64 {
                    converged = true;
                }
                break;
            }
            if step < 1e-12 {
                converged = true;
                break;
            }
            lambda *= 4.0;
            if lambda > 1e12 {
                converged = true;
                break;
            }
        }
        if converged || !improved || cost == 0.0 {
            break;
        }
    }
    Descent { t, cost, sensitive }
}

/// Fit `opts.model` to `data`. Deterministic: the same data and options give the same result.
pub fn fit(data: &Measurements, opts: &FitOptions) -> Result<FitReport> {
    let info = find_model(&opts.model)?;
    let fixed = fixed_for(info, &opts.fixed);
    fixed
        .validate(info)
        .map_err(|source| AnalysisError::Param {
            model: info.key.to_string(),
            source,
        })?;
    let vars = make_vars(info, opts)?;
    let prepared = prepare(&data.samples, opts.max_theta_deg.to_radians());
    if prepared.is_empty() {
        return Err(AnalysisError::Invalid(
            "no samples above the horizon to fit".into(),
        ));
    }
    let problem = Problem {
        info,
        vars,
        fixed,
        data: prepared,
        metric: opts.metric,
        evaluations: std::sync::atomic::AtomicUsize::new(0),
        _marker: std::marker::PhantomData,
    };
    // Parameters that do not change f_r at the data (from the defaults) are not fitted.
    let mut problem = problem;
    let mut dropped: Vec<Var> = Vec::new();
    {
        // Probed at the defaults, the centre of the box and one Halton point, so that a
        // parameter switched off at the defaults (a colour under kd = 0) still counts.
        let n = problem.vars.len();
        let bases = [
            default_t(info, &problem.vars, &problem.fixed),
            vec![0.5; n],
            (0..n)
                .map(|d| radical_inverse(7, PRIMES[d % PRIMES.len()]))
                .collect(),
        ];
        let r0: Vec<Vec<f64>> = bases.iter().map(|t| problem.residuals(t)).collect();
        let mut keep = Vec::new();
        for (i, var) in problem.vars.iter().enumerate() {
            let changed = bases.iter().zip(&r0).any(|(t0, r0)| {
                let mut t = t0.clone();
                t[i] = if t[i] <= 0.9 { t[i] + 0.1 } else { t[i] - 0.1 };
                let r = problem.residuals(&t);
                r.iter().zip(r0).any(|(a, b)| a != b)
            });
            if changed {
                keep.push(var.clone());
            } else {
                dropped.push(var.clone());
            }
        }
        problem.vars = keep;
    }
    let k = problem.vars.len();
    let t_default = default_t(info, &problem.vars, &problem.fixed);

    let mut best = if k == 0 {
        let r = problem.residuals(&[]);
        Descent {
            t: vec![],
            cost: half_sq(&r),
            sensitive: vec![],
        }
    } else {
        // Screen Halton probes; descend from the defaults and the best probes.
        let mut probes: Vec<(f64, Vec<f64>)> = (1..=opts.probes as u64)
            .map(|i| {
                let t: Vec<f64> = (0..k)
                    .map(|d| radical_inverse(i, PRIMES[d % PRIMES.len()]))
                    .collect();
                (half_sq(&problem.residuals(&t)), t)
            })
            .collect();
        probes.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut starts = vec![t_default.clone()];
        starts.extend(probes.into_iter().take(opts.restarts).map(|(_, t)| t));
        // Every start gets a short descent; the best is then polished to convergence.
        let short = (opts.max_iterations / 4).max(8).min(opts.max_iterations);
        let mut best: Option<Descent> = None;
        for s in starts {
            let d = levenberg_marquardt(&problem, s, short);
            if match &best {
                None => true,
                Some(b) => d.cost < b.cost,
            } {
                best = Some(d);
            }
        }
        let b = best.unwrap();
        let polished = levenberg_marquardt(&problem, b.t.clone(), opts.max_iterations);
        if polished.cost <= b.cost {
            polished
        } else {
            b
        }
    };
    let descents = if k == 0 { 0 } else { 1 + opts.restarts };
    // Identifiability is what the probe before the descents found (a derivative that only
    // vanishes at the optimum, like Oren-Nayar's at sigma = 0, does not make a parameter
    // irrelevant).
    best.sensitive = vec![true; k];

    let params = params_at(info, &problem.vars, &best.t, &problem.fixed);
    let brdf = info
        .instantiate(&params)
        .map_err(|source| AnalysisError::Param {
            model: info.key.to_string(),
            source,
        })?
        .brdf;
    let mut fitted: Vec<FittedParam> = Vec::new();
    for (i, var) in problem.vars.iter().enumerate() {
        let at_bound = best.t[i] <= 1e-6 || best.t[i] >= 1.0 - 1e-6;
        if let Some(f) = fitted.iter_mut().find(|f| f.name == var.name) {
            f.at_bound |= at_bound;
            f.sensitive &= best.sensitive[i];
            continue;
        }
        fitted.push(FittedParam {
            name: var.name.to_string(),
            value: params
                .get(var.name)
                .cloned()
                .unwrap_or(ParamValue::Float(0.0)),
            min: var.lo,
            max: var.hi,
            at_bound,
            sensitive: best.sensitive[i],
        });
    }
    for var in &dropped {
        if fitted.iter().any(|f| f.name == var.name) {
            continue;
        }
        fitted.push(FittedParam {
            name: var.name.to_string(),
            value: params
                .get(var.name)
                .cloned()
                .or_else(|| info.param(var.name).map(|p| default_value(p.default)))
                .unwrap_or(ParamValue::Float(0.0)),
            min: var.lo,
            max: var.hi,
            at_bound: false,
            sensitive: false,
        });
    }
    let r = residuals_of(brdf.as_ref(), &problem.data, opts.metric);
    let errors = MetricErrors {
        cosine_relative: rms(&residuals_of(
            brdf.as_ref(),
            &problem.data,
            ErrorMetric::CosineRelative,
        )),
        log: rms(&residuals_of(
            brdf.as_ref(),
            &problem.data,
            ErrorMetric::Log,
        )),
        cosine: rms(&residuals_of(
            brdf.as_ref(),
            &problem.data,
            ErrorMetric::Cosine,
        )),
    };
    Ok(FitReport {
        model: info.key.to_string(),
        params,
        fitted,
        metric: opts.metric,
        error: rms(&r),
        errors,
        samples: problem.data.len(),
        evaluations: problem
            .evaluations
            .load(std::sync::atomic::Ordering::Relaxed),
        descents,
    })
}

/// The options of one model of a comparison: `model` is a key or a spec
/// `KEY:NAME=VALUE,...` whose values are held (over `base.fixed`, which every model shares).
pub fn compare_options(model: &str, base: &FitOptions) -> Result<FitOptions> {
    let spec = ModelSpec::parse(model)?;
    let crate::Source::Model { key, params } = spec.source else {
        return Err(AnalysisError::Invalid(format!(
            "{model}: only registry models can be fitted"
        )));
    };
    let mut o = base.clone();
    o.model = key;
    for (name, value) in params.values {
        o.fixed.set(&name, value);
    }
    Ok(o)
}

/// Parse `--fix NAME=VALUE` assignments shared by several models (keys or specs): each name
/// must belong to at least one of them, and its value is read by that model's parameter list.
pub fn shared_fixed(models: &[String], assignments: &[&str]) -> Result<ParamSet> {
    let keys: Vec<&str> = models
        .iter()
        .map(|m| m.split_once(':').map_or(m.as_str(), |(k, _)| k).trim())
        .collect();
    let mut fixed = ParamSet::new();
    for a in assignments {
        let name = a.split_once('=').map_or(*a, |(n, _)| n).trim();
        let info = keys
            .iter()
            .filter_map(|k| find_model(k).ok())
            .find(|i| i.param(name).is_some())
            .ok_or_else(|| {
                AnalysisError::Invalid(format!(
                    "--fix {a}: none of the compared models ({}) has a parameter '{name}'",
                    keys.join(", ")
                ))
            })?;
        for (n, v) in crate::parse_params(info, &[a])?.values {
            fixed.set(&n, v);
        }
    }
    Ok(fixed)
}

/// Fit several models to the same data; the reports come back best (lowest error) first.
/// `base` supplies everything but the model; each model is a key or a spec (see
/// [`compare_options`]). Models that fail to fit are skipped with their error in the
/// second list.
pub fn compare(
    data: &Measurements,
    models: &[String],
    base: &FitOptions,
) -> (Vec<FitReport>, Vec<(String, AnalysisError)>) {
    let mut ok = Vec::new();
    let mut failed = Vec::new();
    for m in models {
        match compare_options(m, base).and_then(|o| fit(data, &o)) {
            Ok(r) => ok.push(r),
            Err(e) => failed.push((m.clone(), e)),
        }
    }
    ok.sort_by(|a: &FitReport, b: &FitReport| a.error.total_cmp(&b.error));
    (ok, failed)
}

/// Where fitting data comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum DataSource {
    /// The laboratory CSV (see [`crate::measured`]).
    Csv(PathBuf),
    /// A MERL binary file, thinned for fitting.
    Merl { path: PathBuf, subsample: Subsample },
}

impl DataSource {
    /// `.binary` files are MERL (default subsampling), anything else CSV.
    pub fn from_path(path: impl Into<PathBuf>) -> DataSource {
        let path = path.into();
        if path.extension().is_some_and(|e| e == "binary") {
            DataSource::Merl {
                path,
                subsample: Subsample::default(),
            }
        } else {
            DataSource::Csv(path)
        }
    }
}

/// Data ready for fitting, with what the data-vs-fit plot draws as "data".
#[derive(Clone, Debug)]
pub struct LoadedData {
    pub measurements: Measurements,
    pub label: String,
    /// For a MERL table, the interpolated table itself: the plot samples it in the plane of
    /// incidence. For a CSV, the plot uses the samples that lie in the plane.
    pub reference: Option<Subject>,
}

/// Read a data source.
pub fn load(source: &DataSource) -> Result<LoadedData> {
    match source {
        DataSource::Csv(p) => Ok(LoadedData {
            measurements: Measurements::read_csv(p)?,
            label: file_label(p),
            reference: None,
        }),
        DataSource::Merl { path, subsample } => {
            let m = MeasuredBrdf::read_merl(path)?;
            Ok(LoadedData {
                measurements: m.to_measurements(*subsample),
                label: file_label(path),
                reference: Some(Subject::new(file_label(path), Arc::new(m))),
            })
        }
    }
}

fn file_label(p: &std::path::Path) -> String {
    p.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "data".into())
}

/// What `lustre fit` does.
#[derive(Clone, Debug)]
pub struct FitCommand {
    pub data: DataSource,
    pub options: FitOptions,
    /// Data against fit in the plane of incidence (PNG or SVG by extension).
    pub plot: Option<PathBuf>,
    /// The text report.
    pub report: Option<PathBuf>,
}

/// Load the data, fit, write the optional plot and report, return the report.
pub fn run(cmd: &FitCommand) -> Result<FitReport> {
    let data = load(&cmd.data)?;
    let report = fit(&data.measurements, &cmd.options)?;
    if let Some(path) = &cmd.plot {
        let title = format!("{} fitted to {}", report.model, data.label);
        plot::data_vs_fit(path, &title, &data, &[report.spec().build()?])?;
    }
    if let Some(path) = &cmd.report {
        crate::measured::write_lab_file(path, report.to_text().as_bytes())?;
    }
    Ok(report)
}

/// What `lustre compare` does.
#[derive(Clone, Debug)]
pub struct CompareCommand {
    pub data: DataSource,
    pub models: Vec<String>,
    /// Options shared by every fit (its `model` is ignored).
    pub options: FitOptions,
    pub plot: Option<PathBuf>,
    /// The Markdown table and the per-model reports.
    pub report: Option<PathBuf>,
}

/// The outcome of `lustre compare`.
#[derive(Debug)]
pub struct CompareReport {
    /// Best first.
    pub reports: Vec<FitReport>,
    pub failed: Vec<(String, AnalysisError)>,
    pub table: String,
}

/// Fit every model, write the overlay plot and the table, return them best first.
pub fn run_compare(cmd: &CompareCommand) -> Result<CompareReport> {
    let data = load(&cmd.data)?;
    let (reports, failed) = compare(&data.measurements, &cmd.models, &cmd.options);
    if reports.is_empty() {
        let why: Vec<String> = failed.iter().map(|(m, e)| format!("{m}: {e}")).collect();
        return Err(AnalysisError::Invalid(format!(
            "no model could be fitted: {}",
            why.join("; ")
        )));
    }
    let table = comparison_table(&reports);
    if let Some(path) = &cmd.plot {
        let subjects: Vec<Subject> = reports
            .iter()
            .map(|r| r.spec().build())
            .collect::<Result<_>>()?;
        plot::data_vs_fit(
            path,
            &format!("Models fitted to {}", data.label),
            &data,
            &subjects,
        )?;
    }
    if let Some(path) = &cmd.report {
        let mut s = table.clone();
        for r in &reports {
            s.push('\n');
            s.push_str(&r.to_text());
        }
        for (m, e) in &failed {
            s.push_str(&format!("\n{m}: not fitted: {e}\n"));
        }
        crate::measured::write_lab_file(path, s.as_bytes())?;
    }
    Ok(CompareReport {
        reports,
        failed,
        table,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scales_invert() {
        for (lo, hi, s) in [
            (0.0, 1.0, Scale::Linear),
            (0.001, 1.0, Scale::Log),
            (0.0, 10000.0, Scale::Log1p),
        ] {
            let v = Var {
                name: "x",
                channel: None,
                is_color: false,
                lo,
                hi,
                scale: s,
            };
            for t in [0.0, 0.2, 0.7, 1.0] {
                assert!((v.t(v.value(t)) - t).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn solver_solves() {
        let x = solve(vec![4.0, 1.0, 1.0, 3.0], vec![1.0, 2.0], 2).unwrap();
        assert!((4.0 * x[0] + x[1] - 1.0).abs() < 1e-12);
        assert!((x[0] + 3.0 * x[1] - 2.0).abs() < 1e-12);
    }
}
