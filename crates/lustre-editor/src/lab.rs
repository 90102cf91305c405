//! The reflectance lab's views beside the preview: directional albedo against the angle of
//! incidence and the theta_h / theta_d slice, computed by the same `lustre-analysis`
//! functions that `lustre plot albedo` and `lustre plot slice` draw from, so the editor and
//! the CLI show the same numbers. Requests are bounded (angles, cell counts) so a view
//! costs at most a fraction of a second.

use crate::params::{self, BadRequest};
use lustre_analysis::plot::{albedo_data, slice_data, AlbedoOptions, SliceOptions};
use lustre_analysis::{ModelSpec, Subject};
use serde::Deserialize;
use serde_json::{json, Map, Value};

/// Points of the albedo curve over [0, 89] degrees (each one an adaptive cubature).
pub const ALBEDO_STEPS: (usize, usize) = (2, 45);
/// Cells per axis of the slice.
pub const SLICE_RESOLUTION: (usize, usize) = (8, 90);

fn default_albedo_steps() -> usize {
    18
}
fn default_slice_resolution() -> usize {
    45
}
fn default_phi_d() -> f64 {
    90.0
}

/// `POST /api/albedo`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AlbedoRequest {
    pub model: String,
    #[serde(default)]
    pub params: Map<String, Value>,
    #[serde(default = "default_albedo_steps")]
    pub steps: usize,
    #[serde(default)]
    pub slot: u32,
    #[serde(default)]
    pub generation: u64,
}

/// `POST /api/slice`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SliceRequest {
    pub model: String,
    #[serde(default)]
    pub params: Map<String, Value>,
    #[serde(default = "default_phi_d")]
    pub phi_d_deg: f64,
    #[serde(default = "default_slice_resolution")]
    pub resolution: usize,
    #[serde(default)]
    pub slot: u32,
    #[serde(default)]
    pub generation: u64,
}

fn out_of_range(name: &str, got: f64, (lo, hi): (f64, f64), unit: &str) -> BadRequest {
    BadRequest {
        message: format!("{name}: {got} is out of range [{lo}, {hi}]{unit}"),
        param: Some(name.into()),
        range: Some((lo, hi)),
    }
}

fn subject(key: &str, given: &Map<String, Value>) -> Result<(Subject, Vec<String>), BadRequest> {
    let info = params::model(key)?;
    let set = params::from_json(info, given)?;
    let built = params::build(info, &set)?;
    Ok((Subject::new(info.key, built.brdf), built.warnings))
}

/// Directional albedo per channel at `steps + 1` angles of incidence in [0, 89] degrees
/// (`lustre_analysis::plot::albedo_data`, adaptive cubature), and their channel mean.
pub fn albedo(req: &AlbedoRequest) -> Result<Value, BadRequest> {
    let (lo, hi) = ALBEDO_STEPS;
    if !(lo..=hi).contains(&req.steps) {
        return Err(out_of_range(
            "steps",
            req.steps as f64,
            (lo as f64, hi as f64),
            "",
        ));
    }
    let (s, warnings) = subject(&req.model, &req.params)?;
    let mut opts = AlbedoOptions::new(Vec::new(), "");
    opts.steps = req.steps;
    let series = albedo_data(std::slice::from_ref(&s), &opts);
    let curve = &series[0];
    Ok(json!({
        "theta_deg": curve.theta_deg,
        "albedo": curve.albedo,
        "value": curve.value,
        "warnings": warnings,
        "generation": req.generation,
    }))
}

/// f_r (channel mean) over (theta_h, theta_d) at one phi_d
/// (`lustre_analysis::plot::slice_data`); cells below the horizon are null.
pub fn slice(req: &SliceRequest) -> Result<Value, BadRequest> {
    let (lo, hi) = SLICE_RESOLUTION;
    if !(lo..=hi).contains(&req.resolution) {
        return Err(out_of_range(
            "resolution",
            req.resolution as f64,
            (lo as f64, hi as f64),
            "",
        ));
    }
    if !(req.phi_d_deg.is_finite() && (0.0..=180.0).contains(&req.phi_d_deg)) {
        return Err(out_of_range(
            "phi_d_deg",
            req.phi_d_deg,
            (0.0, 180.0),
            " degrees",
        ));
    }
    let (s, warnings) = subject(&req.model, &req.params)?;
    let mut opts = SliceOptions::new(ModelSpec::built(s.label.clone(), s.brdf.clone()), "");
    opts.resolution = req.resolution;
    opts.phi_d_deg = req.phi_d_deg;
    let data = slice_data(&s, &opts);
    // JSON has no NaN: a cell below the horizon is null.
    let value: Vec<Value> = data
        .value
        .iter()
        .map(|v| if v.is_finite() { json!(v) } else { Value::Null })
        .collect();
    Ok(json!({
        "theta_h_deg": data.theta_h_deg,
        "theta_d_deg": data.theta_d_deg,
        "phi_d_deg": req.phi_d_deg,
        "value": value,
        "min": data.min,
        "max": data.max,
        "isotropic": s.isotropic,
        "warnings": warnings,
        "generation": req.generation,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lambert(color: f64) -> Map<String, Value> {
        json!({ "color": [color, color, color] })
            .as_object()
            .unwrap()
            .clone()
    }

    #[test]
    fn lambert_albedo_is_its_colour_at_every_angle() {
        let req = AlbedoRequest {
            model: "lambert".into(),
            params: lambert(0.6),
            steps: 6,
            slot: 0,
            generation: 0,
        };
        let v = albedo(&req).unwrap();
        let theta = v["theta_deg"].as_array().unwrap();
        assert_eq!(theta.len(), 7);
        assert_eq!(theta[6], json!(89.0));
        for a in v["albedo"].as_array().unwrap() {
            for c in a.as_array().unwrap() {
                let c = c.as_f64().unwrap();
                assert!((c - 0.6).abs() < 2e-3, "{c}");
            }
        }
    }

    #[test]
    fn lambert_slice_is_flat_at_colour_over_pi() {
        let req = SliceRequest {
            model: "lambert".into(),
            params: lambert(0.5),
            phi_d_deg: 90.0,
            resolution: 10,
            slot: 0,
            generation: 0,
        };
        let v = slice(&req).unwrap();
        let expect = 0.5 / std::f64::consts::PI;
        assert_eq!(v["value"].as_array().unwrap().len(), 100);
        assert!((v["min"].as_f64().unwrap() - expect).abs() < 1e-5);
        assert!((v["max"].as_f64().unwrap() - expect).abs() < 1e-5);
        // At phi_d = 90 degrees the difference vector is across the plane of the half
        // vector's tilt, so both directions stay above the horizon; at phi_d = 0 a cell with
        // theta_h + theta_d > 90 degrees puts one below it: null, never NaN.
        assert!(!v["value"].as_array().unwrap().iter().any(Value::is_null));
        let in_plane = slice(&SliceRequest {
            phi_d_deg: 0.0,
            ..req
        })
        .unwrap();
        let nulls = in_plane["value"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|x| x.is_null())
            .count();
        // 45 cells of a 10 x 10 grid have theta_h + theta_d > 90; the 10 with a sum of
        // exactly 90 put a direction on the horizon, where rounding decides.
        assert!(
            (45..=55).contains(&nulls),
            "{nulls} cells below the horizon"
        );
    }

    #[test]
    fn out_of_bounds_requests_are_refused_with_their_range() {
        let a = AlbedoRequest {
            model: "lambert".into(),
            params: Map::new(),
            steps: 1000,
            slot: 0,
            generation: 0,
        };
        let e = albedo(&a).unwrap_err();
        assert_eq!(e.param.as_deref(), Some("steps"));
        assert_eq!(e.range, Some((2.0, 45.0)));
        let mut s = SliceRequest {
            model: "lambert".into(),
            params: Map::new(),
            phi_d_deg: 90.0,
            resolution: 4,
            slot: 0,
            generation: 0,
        };
        assert_eq!(slice(&s).unwrap_err().param.as_deref(), Some("resolution"));
        s.resolution = 20;
        s.phi_d_deg = 200.0;
        assert_eq!(slice(&s).unwrap_err().param.as_deref(), Some("phi_d_deg"));
        s.phi_d_deg = 90.0;
        s.model = "nope".into();
        assert!(slice(&s).unwrap_err().message.contains("unknown model"));
    }
}
