//! Python values to model parameters, checked against the model's own list.

use crate::value_error;
use lustre_core::brdf::{ModelInfo, ParamSet, ParamValue};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyString};

/// One Python value as a parameter value: a bool, a number, a string, or three numbers
/// (a colour). `name` is the parameter's name for the error.
pub fn value(name: &str, v: &Bound<'_, PyAny>) -> PyResult<ParamValue> {
    if v.is_instance_of::<PyBool>() {
        return Ok(ParamValue::Bool(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(ParamValue::Text(v.extract()?));
    }
    if let Ok(x) = v.extract::<f64>() {
        return Ok(ParamValue::Float(x));
    }
    if let Ok(c) = v.extract::<Vec<f64>>() {
        if let [r, g, b] = c[..] {
            return Ok(ParamValue::Color([r, g, b]));
        }
        return Err(value_error(format!(
            "{name}: a colour has 3 channels, got {}",
            c.len()
        )));
    }
    Err(value_error(format!(
        "{name}: expected a number, a bool, a string or [r, g, b], got {}",
        v.get_type().name()?
    )))
}

/// Keyword arguments as a parameter set for `info`, validated (names, kinds, ranges): the
/// error names the model and the parameter.
pub fn param_set(info: &ModelInfo, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<ParamSet> {
    let mut set = ParamSet::new();
    if let Some(kw) = kwargs {
        for (k, v) in kw.iter() {
            let name: String = k.extract()?;
            set.set(&name, value(&name, &v)?);
        }
    }
    set.validate(info)
        .map_err(|e| value_error(format!("{}: {e}", info.key)))?;
    Ok(set)
}

/// A registry model by key, or an error listing the keys.
pub fn find_model(key: &str) -> PyResult<&'static ModelInfo> {
    lustre_models::find(key).ok_or_else(|| {
        value_error(format!(
            "no model '{key}'{} (available: {})",
            lustre_scene::hint::did_you_mean(key, &lustre_models::keys()),
            lustre_models::keys().join(", ")
        ))
    })
}
