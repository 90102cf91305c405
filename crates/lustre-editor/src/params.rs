//! Model parameters between JSON (the page), [`ParamSet`] (the models) and TOML (the library
//! and scene files). The model's own [`ParamInfo`](lustre_core::brdf::ParamInfo) list is the
//! only source of names, kinds, ranges, units and docs.

use lustre_core::brdf::{
    Built, ModelInfo, ParamDefault, ParamError, ParamKind, ParamSet, ParamValue,
};
use lustre_core::material::Material;
use serde_json::{json, Map, Value};

/// A request the page got wrong: HTTP 400 with a message and, where it is about one
/// parameter, that parameter's name and allowed range.
#[derive(Debug, Clone, PartialEq)]
pub struct BadRequest {
    pub message: String,
    pub param: Option<String>,
    pub range: Option<(f64, f64)>,
}

impl BadRequest {
    pub fn new(message: impl Into<String>) -> BadRequest {
        BadRequest {
            message: message.into(),
            param: None,
            range: None,
        }
    }

    pub fn to_json(&self) -> Value {
        let mut v = json!({ "error": self.message });
        if let Some(p) = &self.param {
            v["param"] = json!(p);
        }
        if let Some((lo, hi)) = self.range {
            v["min"] = json!(lo);
            v["max"] = json!(hi);
        }
        v
    }
}

impl std::fmt::Display for BadRequest {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

/// The allowed numeric range of a parameter, if it has one.
pub fn range_of(info: &ModelInfo, param: &str) -> Option<(f64, f64)> {
    match info.param(param)?.kind {
        ParamKind::Float { min, max } | ParamKind::Color { min, max } => Some((min, max)),
        _ => None,
    }
}

fn param_error(info: &ModelInfo, e: ParamError) -> BadRequest {
    let range = range_of(info, &e.param);
    BadRequest {
        message: format!("model '{}': {}", info.key, e),
        param: Some(e.param),
        range,
    }
}

/// Whether the editor offers this model. A model that reads a data file (`measured`) is
/// not offered: the server reads no file but its assets and the library, so a page could
/// not choose one without opening the machine's files to it.
pub fn editable(info: &ModelInfo) -> bool {
    !lustre_models::measured::needs_file(info)
}

/// The model with this key, or a 400 that lists the known keys.
pub fn model(key: &str) -> Result<&'static ModelInfo, BadRequest> {
    let info = lustre_models::find(key).ok_or_else(|| {
        BadRequest::new(format!(
            "unknown model '{key}' (known: {})",
            lustre_models::keys().join(", ")
        ))
    })?;
    if !editable(info) {
        return Err(BadRequest::new(format!(
            "model '{key}' reads a data file, which the editor does not open; \
             use it in a scene file (file = \"...\", see docs/lab.md)"
        )));
    }
    Ok(info)
}

/// JSON values to a parameter set: numbers, `[r, g, b]`, booleans and strings.
pub fn from_json(info: &ModelInfo, params: &Map<String, Value>) -> Result<ParamSet, BadRequest> {
    let mut set = ParamSet::new();
    for (name, v) in params {
        let value = match v {
            Value::Number(n) => ParamValue::Float(n.as_f64().unwrap_or(f64::NAN)),
            Value::Bool(b) => ParamValue::Bool(*b),
            Value::String(s) => ParamValue::Text(s.clone()),
            Value::Array(a) if a.len() == 3 && a.iter().all(Value::is_number) => {
                let c: Vec<f64> = a.iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect();
                ParamValue::Color([c[0], c[1], c[2]])
            }
            _ => {
                return Err(BadRequest {
                    message: format!(
                        "model '{}': {name}: expected a number, [r, g, b], true/false or a string",
                        info.key
                    ),
                    param: Some(name.clone()),
                    range: range_of(info, name),
                })
            }
        };
        set.set(name, value);
    }
    Ok(set)
}

/// Validate against the model's list and build it (`ModelInfo::instantiate`).
pub fn build(info: &ModelInfo, set: &ParamSet) -> Result<Built, BadRequest> {
    info.instantiate(set).map_err(|e| param_error(info, e))
}

/// JSON model + params to a one-lobe material.
pub fn material(
    name: &str,
    key: &str,
    params: &Map<String, Value>,
) -> Result<(Material, Vec<String>), BadRequest> {
    let info = model(key)?;
    let set = from_json(info, params)?;
    let built = build(info, &set)?;
    Ok((Material::single(name, info.key, built.brdf), built.warnings))
}

pub fn value_to_json(v: &ParamValue) -> Value {
    match v {
        ParamValue::Float(f) => json!(f),
        ParamValue::Color(c) => json!(c),
        ParamValue::Texel(t) => json!(t.rgb),
        ParamValue::Fitted(f) => json!(f.rgb().0),
        // The page edits colours in RGB: a spectrum shows as its projection.
        ParamValue::Spectrum(s) => json!(s.reflectance_rgb().0),
        ParamValue::Bool(b) => json!(b),
        ParamValue::Text(t) => json!(t),
    }
}

fn default_to_json(d: &ParamDefault) -> Value {
    match d {
        ParamDefault::Float(f) => json!(f),
        ParamDefault::Color(c) => json!(c),
        ParamDefault::Bool(b) => json!(b),
        ParamDefault::Text(t) => json!(t),
    }
}

/// `GET /api/models`: every registered model with its parameter list, in registry order.
pub fn models_json() -> Value {
    let named = lustre_core::color::ior::names();
    let models: Vec<Value> = lustre_models::REGISTRY
        .iter()
        .filter(|m| editable(m))
        .map(|m| {
            let params: Vec<Value> = m
                .params
                .iter()
                .map(|p| {
                    let mut v = json!({
                        "name": p.name,
                        "default": default_to_json(&p.default),
                        "unit": p.unit,
                        "doc": p.doc,
                        // The choice this parameter depends on, for the panel to hide or
                        // grey it out: {"param": "fresnel", "in": ["conductor"]}, or null.
                        "active_when": p.active_when.map(|w| json!({
                            "param": w.param,
                            "in": w.values,
                        })),
                        "textureable": p.is_textureable(),
                    });
                    match p.kind {
                        ParamKind::Float { min, max } => {
                            v["kind"] = json!("float");
                            v["min"] = json!(min);
                            v["max"] = json!(max);
                        }
                        ParamKind::Color { min, max } => {
                            v["kind"] = json!("color");
                            v["min"] = json!(min);
                            v["max"] = json!(max);
                        }
                        ParamKind::Bool => v["kind"] = json!("bool"),
                        ParamKind::Choice(options) => {
                            v["kind"] = json!("choice");
                            v["options"] = json!(options);
                        }
                        // A data file (a measured BRDF): typed as a path, no list to offer.
                        ParamKind::File => v["kind"] = json!("file"),
                        ParamKind::Text => {
                            v["kind"] = json!("text");
                            // Text parameters name measured materials (optical constants).
                            v["options"] = json!(named);
                        }
                    }
                    v
                })
                .collect();
            json!({
                "key": m.key,
                "title": m.title,
                "summary": m.summary,
                "citation": m.citation,
                "params": params,
            })
        })
        .collect();
    json!({ "models": models })
}

/// A parameter value as TOML.
pub fn value_to_toml(v: &ParamValue) -> toml::Value {
    match v {
        ParamValue::Float(f) => toml::Value::Float(*f),
        ParamValue::Color(c) => {
            toml::Value::Array(c.iter().map(|x| toml::Value::Float(*x)).collect())
        }
        ParamValue::Texel(t) => {
            toml::Value::Array(t.rgb.iter().map(|x| toml::Value::Float(*x)).collect())
        }
        ParamValue::Fitted(f) => toml::Value::Array(
            f.rgb()
                .0
                .iter()
                .map(|x| toml::Value::Float(*x as f64))
                .collect(),
        ),
        // A spectrum as the scene format writes one: its samples and scale.
        ParamValue::Spectrum(s) => {
            let list = |v: &[f32]| {
                toml::Value::Array(v.iter().map(|x| toml::Value::Float(*x as f64)).collect())
            };
            let mut t = toml::Table::new();
            t.insert("wavelengths".into(), list(&s.table().lambda));
            t.insert("values".into(), list(&s.table().value));
            if s.scale() != 1.0 {
                t.insert("scale".into(), toml::Value::Float(s.scale() as f64));
            }
            toml::Value::Table(t)
        }
        ParamValue::Bool(b) => toml::Value::Boolean(*b),
        ParamValue::Text(t) => toml::Value::String(t.clone()),
    }
}

/// A TOML value as a parameter value (integers are read as floats, as the scene loader does).
pub fn value_from_toml(v: &toml::Value) -> Option<ParamValue> {
    Some(match v {
        toml::Value::Float(f) => ParamValue::Float(*f),
        toml::Value::Integer(i) => ParamValue::Float(*i as f64),
        toml::Value::Boolean(b) => ParamValue::Bool(*b),
        toml::Value::String(s) => ParamValue::Text(s.clone()),
        toml::Value::Array(a) if a.len() == 3 => {
            let mut c = [0.0; 3];
            for (i, x) in a.iter().enumerate() {
                c[i] = match x {
                    toml::Value::Float(f) => *f,
                    toml::Value::Integer(n) => *n as f64,
                    _ => return None,
                };
            }
            ParamValue::Color(c)
        }
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn models_that_read_a_file_are_neither_listed_nor_accepted() {
        let listed = models_json();
        let keys: Vec<&str> = listed
            .as_array()
            .or_else(|| listed["models"].as_array())
            .expect("a model list")
            .iter()
            .map(|m| m["key"].as_str().unwrap())
            .collect();
        assert!(keys.contains(&"cook_torrance"), "{keys:?}");
        assert!(!keys.contains(&"measured"), "{keys:?}");
        let refused = model("measured").unwrap_err();
        assert!(refused.message.contains("data file"), "{}", refused.message);
        assert!(model("cook_torrance").is_ok());
    }

    #[test]
    fn each_parameter_carries_its_dependency_and_texture_flag() {
        let listed = models_json();
        let ct = listed["models"]
            .as_array()
            .unwrap()
            .iter()
            .find(|m| m["key"] == "cook_torrance")
            .unwrap();
        let param = |name: &str| {
            ct["params"]
                .as_array()
                .unwrap()
                .iter()
                .find(|p| p["name"] == name)
                .unwrap_or_else(|| panic!("{name}"))
                .clone()
        };
        assert_eq!(
            param("eta")["active_when"],
            json!({"param": "fresnel", "in": ["conductor"]})
        );
        assert_eq!(
            param("ior")["active_when"],
            json!({"param": "fresnel", "in": ["dielectric"]})
        );
        assert_eq!(
            param("f0")["active_when"],
            json!({"param": "fresnel", "in": ["schlick", "cook", "cook_shift"]})
        );
        assert_eq!(param("kd")["active_when"], Value::Null);
        assert_eq!(param("kd")["textureable"], json!(true));
        assert_eq!(param("color")["textureable"], json!(true));
        assert_eq!(param("fresnel")["textureable"], json!(false));
    }
}
