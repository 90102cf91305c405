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

mod command;
mod optimiser;
mod report;
mod residuals;
mod unknowns;

pub use command::{
    load, run, run_compare, CompareCommand, CompareReport, DataSource, FitCommand, LoadedData,
};
pub use report::{comparison_table, model_params};
pub use residuals::errors_of;

use optimiser::*;
use residuals::*;
use unknowns::*;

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
        let value = params.get(var.name).cloned();
        fitted.push(fitted_param(var, value, at_bound, best.sensitive[i]));
    }
    for var in &dropped {
        if fitted.iter().any(|f| f.name == var.name) {
            continue;
        }
        let value = params
            .get(var.name)
            .cloned()
            .or_else(|| info.param(var.name).map(|p| default_value(p.default)));
        fitted.push(fitted_param(var, value, false, false));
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

/// A fitted or dropped unknown as the report lists it: its box, and `value` (0 where the
/// model has none to give).
fn fitted_param(
    var: &Var,
    value: Option<ParamValue>,
    at_bound: bool,
    sensitive: bool,
) -> FittedParam {
    FittedParam {
        name: var.name.to_string(),
        value: value.unwrap_or(ParamValue::Float(0.0)),
        min: var.lo,
        max: var.hi,
        at_bound,
        sensitive,
    }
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
