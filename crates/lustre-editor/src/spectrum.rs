//! `POST /api/spectrum`: the spectrum a reflectance colour becomes in spectral mode — the
//! renderers' own upsampling (`lustre_core::color::upsample`, Jakob and Hanika 2019: the
//! sigmoid of a quadratic in wavelength, fitted so that the spectrum seen under D65 gives the
//! colour back) read over the renderers' wavelength range, with the colour it projects back
//! to, so the page can plot the curve and say how exactly it reproduces the colour.

use crate::params::BadRequest;
use lustre_core::color::upsample::{reflectance_spectrum, SigmoidSpectrum};
use lustre_core::color::{reflectance_to_srgb, LAMBDA_MAX, LAMBDA_MIN};
use serde::Deserialize;
use serde_json::{json, Value};

/// Spacing of the returned samples, nanometres.
pub const STEP_NM: f32 = 5.0;

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpectrumRequest {
    /// Linear sRGB reflectance, each channel in [0, 1].
    pub color: [f64; 3],
}

pub fn spectrum(req: &SpectrumRequest) -> Result<Value, BadRequest> {
    if let Some(c) = req
        .color
        .iter()
        .find(|c| !(c.is_finite() && (0.0..=1.0).contains(*c)))
    {
        return Err(BadRequest {
            message: format!(
                "color: {c} is out of range [0, 1] (a reflectance; colours beyond 1 are not upsampled this way)"
            ),
            param: Some("color".into()),
            range: Some((0.0, 1.0)),
        });
    }
    let c = req.color.map(|x| x as f32);
    let s = reflectance_spectrum(c);
    let n = ((LAMBDA_MAX - LAMBDA_MIN) / STEP_NM).round() as usize;
    let lambda: Vec<f32> = (0..=n).map(|i| LAMBDA_MIN + STEP_NM * i as f32).collect();
    let value: Vec<f32> = lambda.iter().map(|&l| s.at(l)).collect();
    let back = reflectance_to_srgb(|l| s.at(l) as f64);
    let (kind, coefficients) = match s {
        SigmoidSpectrum::Constant(v) => ("constant", vec![v as f64]),
        SigmoidSpectrum::Sigmoid(c) => ("sigmoid", c.to_vec()),
    };
    Ok(json!({
        "color": req.color,
        "lambda_nm": lambda,
        "value": value,
        "range_nm": [LAMBDA_MIN, LAMBDA_MAX],
        "kind": kind,
        "coefficients": coefficients,
        "round_trip": back,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn of(c: [f64; 3]) -> Value {
        spectrum(&SpectrumRequest { color: c }).expect("answers")
    }

    #[test]
    fn a_grey_is_flat_at_its_value() {
        let v = of([0.4, 0.4, 0.4]);
        assert_eq!(v["kind"], "constant");
        let values = v["value"].as_array().unwrap();
        assert_eq!(values.len(), 95, "360..830 nm every 5 nm");
        assert!(values
            .iter()
            .all(|x| (x.as_f64().unwrap() - 0.4).abs() < 1e-6));
    }

    #[test]
    fn a_red_rises_toward_long_wavelengths_and_projects_back_to_itself() {
        let c = [0.7, 0.06, 0.04];
        let v = of(c);
        assert_eq!(v["kind"], "sigmoid");
        let values: Vec<f64> = v["value"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let at = |nm: f64| values[((nm - 360.0) / 5.0) as usize];
        assert!(at(650.0) > 0.5 && at(450.0) < 0.1, "{values:?}");
        assert!(values.iter().all(|x| (0.0..=1.0).contains(x)));
        let back: Vec<f64> = v["round_trip"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        for k in 0..3 {
            assert!((back[k] - c[k]).abs() < 2e-3, "{back:?} vs {c:?}");
        }
    }

    #[test]
    fn colours_outside_the_unit_cube_are_refused_with_the_range() {
        let e = spectrum(&SpectrumRequest {
            color: [1.5, 0.0, 0.0],
        })
        .expect_err("refused");
        assert_eq!(e.range, Some((0.0, 1.0)));
        assert!(spectrum(&SpectrumRequest {
            color: [f64::NAN, 0.0, 0.0]
        })
        .is_err());
    }
}
