//! The reflectance lab's views beside the preview: directional albedo against the angle of
//! incidence and the theta_h / theta_d slice, computed by the same `lustre-analysis`
//! functions that `lustre plot albedo` and `lustre plot slice` draw from, so the editor and
//! the CLI show the same numbers. Requests are bounded (angles, cell counts) so a view
//! costs at most a fraction of a second.

use crate::params::{self, BadRequest};
use lustre_analysis::plot::{accurate_albedo, lobe_data, slice_data, LobeOptions, SliceOptions};
use lustre_analysis::{ModelSpec, Subject};
use serde::Deserialize;
use serde_json::{json, Map, Value};
use std::time::{Duration, Instant};

/// Points of the albedo curve over [0, 89] degrees (each one an adaptive cubature).
pub const ALBEDO_STEPS: (usize, usize) = (2, 45);
/// The time one albedo curve may take: a slow model (HTSG: about 0.7 s per angle in the dev
/// profile) gets fewer angles, spread over the same range, so that the view answers within
/// about this; past twice this the curve stops where it is.
pub const ALBEDO_BUDGET: Duration = Duration::from_millis(1500);
/// Rings (theta) and meridians (phi) of the 3D lobe's grid.
pub const LOBE3D_THETA_STEPS: (usize, usize) = (4, 90);
pub const LOBE3D_PHI_STEPS: (usize, usize) = (8, 180);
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

fn default_theta_i() -> f64 {
    45.0
}
fn default_lobe3d_theta_steps() -> usize {
    24
}
fn default_lobe3d_phi_steps() -> usize {
    48
}

/// `POST /api/lobe3d`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Lobe3dRequest {
    pub model: String,
    #[serde(default)]
    pub params: Map<String, Value>,
    #[serde(default = "default_theta_i")]
    pub theta_i_deg: f64,
    #[serde(default = "default_lobe3d_theta_steps")]
    pub theta_steps: usize,
    #[serde(default = "default_lobe3d_phi_steps")]
    pub phi_steps: usize,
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

/// A count in [lo, hi], or else the error naming the field and its range.
fn count_in(name: &str, got: usize, (lo, hi): (usize, usize)) -> Result<(), BadRequest> {
    if (lo..=hi).contains(&got) {
        Ok(())
    } else {
        Err(out_of_range(name, got as f64, (lo as f64, hi as f64), ""))
    }
}

/// An angle that is finite and in [lo, hi] degrees, or else the error naming the field.
fn degrees_in(name: &str, got: f64, (lo, hi): (f64, f64)) -> Result<(), BadRequest> {
    if got.is_finite() && (lo..=hi).contains(&got) {
        Ok(())
    } else {
        Err(out_of_range(name, got, (lo, hi), " degrees"))
    }
}

fn subject(key: &str, given: &Map<String, Value>) -> Result<(Subject, Vec<String>), BadRequest> {
    let info = params::model(key)?;
    let set = params::from_json(info, given)?;
    let built = params::build(info, &set)?;
    Ok((Subject::new(info.key, built.brdf), built.warnings))
}

/// Directional albedo per channel at up to `steps + 1` angles of incidence spread over
/// [0, 89] degrees, each by `lustre_analysis::plot::accurate_albedo` (the adaptive cubature
/// `lustre plot albedo` draws, at w = (sin theta, 0, cos theta)), and their channel mean.
/// Fewer angles when the first one shows that all would overrun [`ALBEDO_BUDGET`]
/// (`steps_used` says how many); `complete` is false when the curve was stopped at twice
/// the budget. None when `keep_going` says a newer request took its place.
pub fn albedo(
    req: &AlbedoRequest,
    keep_going: &dyn Fn() -> bool,
) -> Result<Option<Value>, BadRequest> {
    count_in("steps", req.steps, ALBEDO_STEPS)?;
    let (s, warnings) = subject(&req.model, &req.params)?;
    let ctx = lustre_core::brdf::EvalContext::RGB;
    let at = |deg: f64| {
        let t = deg.to_radians();
        let w = lustre_core::math::Vec3::new(t.sin() as f32, 0.0, t.cos() as f32);
        accurate_albedo(s.brdf.as_ref(), w, &ctx)
    };
    let t0 = Instant::now();
    let mut albedo = vec![at(0.0)];
    let first = t0.elapsed().as_secs_f64().max(1e-6);
    let affordable = (ALBEDO_BUDGET.as_secs_f64() / first) as usize;
    let steps = req
        .steps
        .min(affordable.saturating_sub(1))
        .max(ALBEDO_STEPS.0);
    let mut theta_deg = vec![0.0];
    let mut complete = true;
    for k in 1..=steps {
        if !keep_going() {
            return Ok(None);
        }
        if t0.elapsed() > 2 * ALBEDO_BUDGET {
            complete = false;
            break;
        }
        let deg = 89.0 * k as f64 / steps as f64;
        theta_deg.push(deg);
        albedo.push(at(deg));
    }
    let value: Vec<f64> = albedo.iter().map(|a| (a[0] + a[1] + a[2]) / 3.0).collect();
    Ok(Some(json!({
        "theta_deg": theta_deg,
        "albedo": albedo,
        "value": value,
        "steps_used": steps,
        "complete": complete,
        "warnings": warnings,
        "generation": req.generation,
    })))
}

/// f_r (channel mean) over the hemisphere of viewer directions for light at theta_i (from
/// the -x side), on a (theta_o, phi_o) grid: `lustre_analysis::plot::lobe_data`, the numbers
/// of `lustre plot lobe`.
pub fn lobe3d(req: &Lobe3dRequest) -> Result<Value, BadRequest> {
    count_in("theta_steps", req.theta_steps, LOBE3D_THETA_STEPS)?;
    count_in("phi_steps", req.phi_steps, LOBE3D_PHI_STEPS)?;
    degrees_in("theta_i_deg", req.theta_i_deg, (0.0, 89.0))?;
    let (s, warnings) = subject(&req.model, &req.params)?;
    let mut opts = LobeOptions::new(ModelSpec::built(s.label.clone(), s.brdf.clone()), "");
    opts.theta_i_deg = req.theta_i_deg;
    opts.theta_steps = req.theta_steps;
    opts.phi_steps = req.phi_steps;
    let data = lobe_data(&s, &opts);
    Ok(json!({
        "theta_i_deg": req.theta_i_deg,
        "phi_i_deg": opts.phi_i_deg,
        "theta_o_deg": data.theta_o_deg,
        "phi_o_deg": data.phi_o_deg,
        "value": data.value,
        "max": data.max,
        "warnings": warnings,
        "generation": req.generation,
    }))
}

/// f_r (channel mean) over (theta_h, theta_d) at one phi_d
/// (`lustre_analysis::plot::slice_data`); cells below the horizon are null.
pub fn slice(req: &SliceRequest) -> Result<Value, BadRequest> {
    count_in("resolution", req.resolution, SLICE_RESOLUTION)?;
    degrees_in("phi_d_deg", req.phi_d_deg, (0.0, 180.0))?;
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
        let v = albedo(&req, &|| true).unwrap().unwrap();
        assert_eq!(v["complete"], json!(true));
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
    fn lambert_3d_lobe_is_a_hemisphere_of_colour_over_pi() {
        let req = Lobe3dRequest {
            model: "lambert".into(),
            params: lambert(0.5),
            theta_i_deg: 30.0,
            theta_steps: 6,
            phi_steps: 12,
            slot: 0,
            generation: 0,
        };
        let v = lobe3d(&req).unwrap();
        let rows = v["value"].as_array().unwrap();
        assert_eq!(rows.len(), 7);
        let expect = 0.5 / std::f64::consts::PI;
        for row in rows {
            assert_eq!(row.as_array().unwrap().len(), 13);
            for x in row.as_array().unwrap() {
                assert!((x.as_f64().unwrap() - expect).abs() < 1e-5, "{x}");
            }
        }
        let too_fine = Lobe3dRequest {
            phi_steps: 1000,
            ..req
        };
        assert_eq!(
            lobe3d(&too_fine).unwrap_err().param.as_deref(),
            Some("phi_steps")
        );
    }

    #[test]
    fn a_superseded_albedo_curve_stops() {
        let req = AlbedoRequest {
            model: "lambert".into(),
            params: lambert(0.6),
            steps: 6,
            slot: 0,
            generation: 0,
        };
        let asked = std::cell::Cell::new(0);
        let out = albedo(&req, &|| {
            asked.set(asked.get() + 1);
            asked.get() < 3
        })
        .unwrap();
        assert!(out.is_none());
        assert_eq!(asked.get(), 3, "it stopped at the first 'no'");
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
        let e = albedo(&a, &|| true).unwrap_err();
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
