//! The laboratory from Python: the virtual gonioreflectometer, the fitter and the
//! comparison of models, returning arrays and plain dicts (the Python side makes them
//! dataclasses) instead of the CLI's CSV files and printed tables.

use crate::{params, value_error};
use lustre_analysis::fit::{ColorFit, ErrorMetric, FitOptions, FitReport};
use lustre_analysis::gonio::GonioGrid;
use lustre_core::brdf::ParamValue;
use lustre_models::measured::{Measurements, Sample};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

fn analysis_error(e: impl std::fmt::Display) -> PyErr {
    value_error(e.to_string())
}

fn measurements_to_dict<'py>(py: Python<'py>, m: &Measurements) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let col = |f: fn(&Sample) -> f64| m.samples.iter().map(f).collect::<Vec<f64>>();
    d.set_item("theta_i", col(|s| s.theta_i).into_pyarray(py))?;
    d.set_item("phi_i", col(|s| s.phi_i).into_pyarray(py))?;
    d.set_item("theta_o", col(|s| s.theta_o).into_pyarray(py))?;
    d.set_item("phi_o", col(|s| s.phi_o).into_pyarray(py))?;
    let values: Vec<f64> = m.samples.iter().flat_map(|s| s.value).collect();
    let value = Array2::from_shape_vec((m.samples.len(), 3), values)
        .expect("three channels per sample")
        .into_pyarray(py);
    d.set_item("value", value)?;
    Ok(d)
}

/// Measure a registry model on a grid of source positions and detector directions, as
/// `lustre gonio` does. Returns the samples (angles in radians, f_r per channel) and the
/// integrated reflectance per source position.
#[pyfunction]
#[pyo3(signature = (model, params=None, *, theta_i_deg=None, phi_i_deg=None,
    theta_o_steps=45, phi_o_steps=90, noise=0.0, seed=0))]
#[allow(clippy::too_many_arguments)]
pub fn gonio<'py>(
    py: Python<'py>,
    model: &str,
    params: Option<&Bound<'py, PyDict>>,
    theta_i_deg: Option<Vec<f64>>,
    phi_i_deg: Option<Vec<f64>>,
    theta_o_steps: usize,
    phi_o_steps: usize,
    noise: f64,
    seed: u64,
) -> PyResult<Bound<'py, PyDict>> {
    let info = params::find_model(model)?;
    let set = params::param_set(info, params)?;
    let built = info
        .instantiate(&set)
        .map_err(|e| value_error(format!("{}: {e}", info.key)))?;
    let defaults = GonioGrid::default();
    let grid = GonioGrid {
        theta_i_deg: theta_i_deg.unwrap_or(defaults.theta_i_deg),
        phi_i_deg: phi_i_deg.unwrap_or(defaults.phi_i_deg),
        theta_o_steps,
        phi_o_steps,
    };
    if theta_o_steps == 0 || phi_o_steps == 0 {
        return Err(value_error(
            "theta_o_steps, phi_o_steps: the detector grid needs at least one step in each",
        ));
    }
    if let Some(t) = grid.theta_i_deg.iter().find(|t| !(0.0..90.0).contains(*t)) {
        return Err(value_error(format!(
            "theta_i_deg: {t} is outside [0, 90) degrees"
        )));
    }
    if !(noise.is_finite() && noise >= 0.0) {
        return Err(value_error("noise: must be a non-negative number"));
    }
    let brdf = built.brdf;
    let (data, reflectance) = py.allow_threads(|| {
        let data = lustre_analysis::gonio::measure(brdf.as_ref(), &grid, noise, seed);
        let r = lustre_analysis::gonio::reflectance(&data, &grid);
        (data, r)
    });
    let d = measurements_to_dict(py, &data)?;
    d.set_item("reflectance", reflectance)?;
    Ok(d)
}

/// Samples from five arrays (angles in radians, values (N, 3) in 1/sr).
fn measurements(data: &Bound<'_, PyDict>) -> PyResult<Measurements> {
    let get = |k: &str| -> PyResult<Vec<f64>> {
        let v = data
            .get_item(k)?
            .ok_or_else(|| value_error(format!("data: no '{k}' array")))?;
        let a: PyReadonlyArray1<f64> = v
            .extract()
            .map_err(|_| value_error(format!("data['{k}']: expected a 1-D float64 array")))?;
        Ok(a.as_array().to_vec())
    };
    let (ti, pi, to, po) = (
        get("theta_i")?,
        get("phi_i")?,
        get("theta_o")?,
        get("phi_o")?,
    );
    let value = data
        .get_item("value")?
        .ok_or_else(|| value_error("data: no 'value' array"))?;
    let value: PyReadonlyArray2<f64> = value
        .extract()
        .map_err(|_| value_error("data['value']: expected an (N, 3) float64 array"))?;
    let value = value.as_array();
    let n = ti.len();
    if [pi.len(), to.len(), po.len(), value.nrows()] != [n; 4] || value.ncols() != 3 {
        return Err(value_error(
            "data: the angle arrays and the (N, 3) value array must have one row per sample",
        ));
    }
    let mut samples = Vec::with_capacity(n);
    for i in 0..n {
        let s = Sample {
            theta_i: ti[i],
            phi_i: pi[i],
            theta_o: to[i],
            phi_o: po[i],
            value: [value[[i, 0]], value[[i, 1]], value[[i, 2]]],
        };
        let finite = [s.theta_i, s.phi_i, s.theta_o, s.phi_o]
            .iter()
            .chain(&s.value)
            .all(|x| x.is_finite());
        if !finite {
            return Err(value_error(format!("data: sample {i} is not finite")));
        }
        samples.push(s);
    }
    Ok(Measurements { samples })
}

/// Data given as a dict of arrays, or a CSV / MERL file path.
fn data_from(data: &Bound<'_, PyAny>) -> PyResult<Measurements> {
    if let Ok(d) = data.downcast::<PyDict>() {
        return measurements(d);
    }
    let path: std::path::PathBuf = data.extract().map_err(|_| {
        value_error("data: expected a dict of arrays (as gonio returns) or a file path")
    })?;
    let source = lustre_analysis::fit::DataSource::from_path(path);
    Ok(lustre_analysis::fit::load(&source)
        .map_err(analysis_error)?
        .measurements)
}

#[allow(clippy::too_many_arguments)]
fn options(
    model: &str,
    fixed: Option<&Bound<'_, PyDict>>,
    free: Option<Vec<String>>,
    metric: &str,
    per_channel: bool,
    restarts: usize,
    max_iterations: usize,
    max_theta_deg: f64,
) -> PyResult<FitOptions> {
    let mut o = FitOptions::new(model);
    if let Some(f) = fixed {
        for (k, v) in f.iter() {
            let name: String = k.extract()?;
            o.fixed.set(&name, params::value(&name, &v)?);
        }
    }
    o.free = free;
    o.metric = ErrorMetric::parse(metric).ok_or_else(|| {
        value_error(format!(
            "metric: '{metric}' is not one of: cosine_relative, log, cosine"
        ))
    })?;
    o.color_fit = if per_channel {
        ColorFit::PerChannel
    } else {
        ColorFit::Grey
    };
    o.restarts = restarts;
    o.max_iterations = max_iterations;
    o.max_theta_deg = max_theta_deg;
    Ok(o)
}

fn py_value(py: Python<'_>, v: &ParamValue) -> PyResult<PyObject> {
    Ok(match v {
        ParamValue::Float(x) => x.into_pyobject(py)?.into_any().unbind(),
        ParamValue::Color(c) => c.to_vec().into_pyobject(py)?.into_any().unbind(),
        ParamValue::Texel(t) => t.rgb.to_vec().into_pyobject(py)?.into_any().unbind(),
        ParamValue::Fitted(f) => f.rgb().0.to_vec().into_pyobject(py)?.into_any().unbind(),
        ParamValue::Spectrum(s) => s.label().into_pyobject(py)?.into_any().unbind(),
        ParamValue::Bool(b) => b.into_pyobject(py)?.to_owned().into_any().unbind(),
        ParamValue::Text(t) => t.into_pyobject(py)?.into_any().unbind(),
    })
}

fn report_dict<'py>(py: Python<'py>, r: &FitReport) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("model", &r.model)?;
    let params = PyDict::new(py);
    for (n, v) in &r.params.values {
        params.set_item(n, py_value(py, v)?)?;
    }
    d.set_item("params", params)?;
    let fitted = PyList::empty(py);
    for f in &r.fitted {
        let fd = PyDict::new(py);
        fd.set_item("name", &f.name)?;
        fd.set_item("value", py_value(py, &f.value)?)?;
        fd.set_item("min", f.min)?;
        fd.set_item("max", f.max)?;
        fd.set_item("at_bound", f.at_bound)?;
        fd.set_item("sensitive", f.sensitive)?;
        fitted.append(fd)?;
    }
    d.set_item("fitted", fitted)?;
    d.set_item("metric", r.metric.name())?;
    d.set_item("error", r.error)?;
    let errors = PyDict::new(py);
    errors.set_item("cosine_relative", r.errors.cosine_relative)?;
    errors.set_item("log", r.errors.log)?;
    errors.set_item("cosine", r.errors.cosine)?;
    d.set_item("errors", errors)?;
    d.set_item("samples", r.samples)?;
    d.set_item("evaluations", r.evaluations)?;
    d.set_item("descents", r.descents)?;
    Ok(d)
}

/// Fit a registry model's parameters to data, as `lustre fit` does.
#[pyfunction]
#[pyo3(signature = (data, model, *, fixed=None, free=None, metric="cosine_relative",
    per_channel=false, restarts=4, max_iterations=60, max_theta_deg=80.0))]
#[allow(clippy::too_many_arguments)]
pub fn fit<'py>(
    py: Python<'py>,
    data: &Bound<'py, PyAny>,
    model: &str,
    fixed: Option<&Bound<'py, PyDict>>,
    free: Option<Vec<String>>,
    metric: &str,
    per_channel: bool,
    restarts: usize,
    max_iterations: usize,
    max_theta_deg: f64,
) -> PyResult<Bound<'py, PyDict>> {
    params::find_model(model)?;
    let data = data_from(data)?;
    let o = options(
        model,
        fixed,
        free,
        metric,
        per_channel,
        restarts,
        max_iterations,
        max_theta_deg,
    )?;
    let report = py
        .allow_threads(|| lustre_analysis::fit::fit(&data, &o))
        .map_err(analysis_error)?;
    report_dict(py, &report)
}

/// The reports (best first) and the models that failed with their messages.
type Compared<'py> = (Bound<'py, PyList>, Vec<(String, String)>);

/// Fit several models to the same data; returns (reports best first, failures as
/// (model, message) pairs), as `lustre compare` does.
#[pyfunction]
#[pyo3(signature = (data, models, *, metric="cosine_relative", per_channel=false,
    restarts=4, max_iterations=60, max_theta_deg=80.0))]
#[allow(clippy::too_many_arguments)]
pub fn compare<'py>(
    py: Python<'py>,
    data: &Bound<'py, PyAny>,
    models: Vec<String>,
    metric: &str,
    per_channel: bool,
    restarts: usize,
    max_iterations: usize,
    max_theta_deg: f64,
) -> PyResult<Compared<'py>> {
    let data = data_from(data)?;
    let first = models.first().map(String::as_str).unwrap_or("lambert");
    let base = options(
        first,
        None,
        None,
        metric,
        per_channel,
        restarts,
        max_iterations,
        max_theta_deg,
    )?;
    let (ok, failed) = py.allow_threads(|| lustre_analysis::fit::compare(&data, &models, &base));
    let reports = PyList::empty(py);
    for r in &ok {
        reports.append(report_dict(py, r)?)?;
    }
    let failed = failed
        .into_iter()
        .map(|(m, e)| (m, e.to_string()))
        .collect();
    Ok((reports, failed))
}
