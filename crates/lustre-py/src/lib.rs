//! # lustre-py — the native half of the Python package `lustre`
//!
//! The module `lustre._lustre` exposes the library, not the command line: the model
//! registry with its parameter schema, vectorised BRDF evaluation over NumPy arrays, scenes
//! and the shared render path of [`lustre_render`], and the laboratory's gonioreflectometer,
//! fitter and comparison. The pure-Python package around it (`python/lustre`) turns the
//! plain dicts returned here into dataclasses and images that show themselves in Jupyter.
//!
//! Every call that does real work releases the GIL (`Python::allow_threads`), so several
//! Python threads render or evaluate at once on rayon's pool.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

mod brdf;
mod lab;
mod params;
mod scene;

/// The registry as plain data: one dict per model, each parameter a dict with its kind,
/// range, default, unit and doc.
#[pyfunction]
fn models(py: Python<'_>) -> PyResult<Bound<'_, PyList>> {
    use lustre_core::brdf::{ParamDefault, ParamKind};
    let out = PyList::empty(py);
    for m in lustre_models::REGISTRY {
        let d = PyDict::new(py);
        d.set_item("key", m.key)?;
        d.set_item("title", m.title)?;
        d.set_item("citation", m.citation)?;
        d.set_item("summary", m.summary)?;
        let params = PyList::empty(py);
        for p in m.params {
            let pd = PyDict::new(py);
            pd.set_item("name", p.name)?;
            let (kind, min, max, choices): (&str, Option<f64>, Option<f64>, Vec<&str>) =
                match p.kind {
                    ParamKind::Float { min, max } => ("float", Some(min), Some(max), vec![]),
                    ParamKind::Color { min, max } => ("color", Some(min), Some(max), vec![]),
                    ParamKind::Bool => ("bool", None, None, vec![]),
                    ParamKind::Choice(c) => ("choice", None, None, c.to_vec()),
                    ParamKind::Text => ("text", None, None, vec![]),
                    ParamKind::File => ("file", None, None, vec![]),
                };
            pd.set_item("kind", kind)?;
            pd.set_item("min", min)?;
            pd.set_item("max", max)?;
            pd.set_item("choices", choices)?;
            match p.default {
                ParamDefault::Float(v) => pd.set_item("default", v)?,
                ParamDefault::Color(c) => pd.set_item("default", c.to_vec())?,
                ParamDefault::Bool(b) => pd.set_item("default", b)?,
                ParamDefault::Text(t) => pd.set_item("default", t)?,
            }
            pd.set_item("unit", p.unit)?;
            pd.set_item("doc", p.doc)?;
            params.append(pd)?;
        }
        d.set_item("params", params)?;
        out.append(d)?;
    }
    Ok(out)
}

/// The built-in example scenes: (name, description) pairs.
#[pyfunction]
fn examples() -> Vec<(&'static str, &'static str)> {
    lustre_scene::examples()
        .iter()
        .map(|e| (e.name, e.description))
        .collect()
}

pub(crate) fn value_error(message: impl Into<String>) -> PyErr {
    PyValueError::new_err(message.into())
}

#[pymodule]
fn _lustre(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(models, m)?)?;
    m.add_function(wrap_pyfunction!(examples, m)?)?;
    m.add_class::<brdf::Brdf>()?;
    m.add_class::<scene::Scene>()?;
    m.add_function(wrap_pyfunction!(scene::render, m)?)?;
    m.add_function(wrap_pyfunction!(scene::encode_png, m)?)?;
    m.add_function(wrap_pyfunction!(scene::write_exr, m)?)?;
    m.add_function(wrap_pyfunction!(lab::gonio, m)?)?;
    m.add_function(wrap_pyfunction!(lab::fit, m)?)?;
    m.add_function(wrap_pyfunction!(lab::compare, m)?)?;
    Ok(())
}
