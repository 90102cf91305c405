//! `lustre.Brdf`: one registry model, evaluated over NumPy arrays of directions.
//!
//! Directions are (N, 3) float32 arrays in the local shading frame (z = normal), both
//! pointing away from the surface, as in `lustre_core::brdf`. The work runs on rayon's pool
//! with the GIL released; each row is computed by the model's own scalar code, so a value
//! here is the value the renderers and the laboratory see, bit for bit.

use crate::{params, value_error};
use lustre_core::brdf::{Brdf as BrdfTrait, EvalContext};
use lustre_core::math::{Vec2, Vec3};
use lustre_core::shading::Convention;
use lustre_core::spectrum::{Spectrum, Wavelengths, LANES};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;
use std::sync::Arc;

/// Rows per rayon task: large enough that scheduling costs nothing next to the models.
const CHUNK: usize = 4096;

#[pyclass(module = "lustre._lustre", frozen)]
pub struct Brdf {
    key: &'static str,
    brdf: Arc<dyn BrdfTrait>,
    #[pyo3(get)]
    warnings: Vec<String>,
    params: Vec<(String, String)>,
}

/// The channels one call computes: RGB, or the given wavelengths in groups of four lanes.
enum Channels {
    Rgb,
    Spectral(Vec<f32>),
}

impl Channels {
    fn new(wavelengths: Option<Vec<f32>>) -> PyResult<Channels> {
        match wavelengths {
            None => Ok(Channels::Rgb),
            Some(l) if l.is_empty() => Err(value_error("wavelengths: give at least one")),
            Some(l) => {
                if let Some(bad) = l.iter().find(|x| !(x.is_finite() && **x > 0.0)) {
                    return Err(value_error(format!(
                        "wavelengths: {bad} nm is not a positive wavelength"
                    )));
                }
                Ok(Channels::Spectral(l))
            }
        }
    }

    fn count(&self) -> usize {
        match self {
            Channels::Rgb => 3,
            Channels::Spectral(l) => l.len(),
        }
    }

    /// The evaluation contexts and, for each, the output columns it fills.
    fn contexts(&self) -> Vec<(EvalContext, std::ops::Range<usize>)> {
        match self {
            Channels::Rgb => vec![(EvalContext::RGB, 0..3)],
            Channels::Spectral(l) => l
                .chunks(LANES)
                .enumerate()
                .map(|(g, group)| {
                    let mut lanes = [group[group.len() - 1]; LANES];
                    lanes[..group.len()].copy_from_slice(group);
                    let start = g * LANES;
                    (
                        EvalContext::spectral(Wavelengths(lanes)),
                        start..start + group.len(),
                    )
                })
                .collect(),
        }
    }
}

fn convention(name: &str) -> PyResult<Convention> {
    Convention::parse(name).ok_or_else(|| {
        value_error(format!(
            "convention: '{name}' is not one of: classic, radiometric"
        ))
    })
}

fn directions(name: &str, a: &PyReadonlyArray2<'_, f32>) -> PyResult<Vec<Vec3>> {
    let v = a.as_array();
    if v.ncols() != 3 {
        return Err(value_error(format!(
            "{name}: expected an (N, 3) array, got shape {:?}",
            v.shape()
        )));
    }
    Ok(v.rows()
        .into_iter()
        .map(|r| Vec3::new(r[0], r[1], r[2]))
        .collect())
}

fn same_length(a: usize, b: usize) -> PyResult<()> {
    if a != b {
        return Err(value_error(format!(
            "the two arrays have {a} and {b} rows: give one direction pair per row"
        )));
    }
    Ok(())
}

/// Fill an (N, channels) row-major buffer from a per-row function of one context.
fn per_row(
    n: usize,
    channels: &Channels,
    scale: f32,
    f: impl Fn(usize, &EvalContext) -> Spectrum + Sync,
) -> Vec<f32> {
    let k = channels.count();
    let mut out = vec![0.0f32; n * k];
    let contexts = channels.contexts();
    out.par_chunks_mut(CHUNK * k)
        .enumerate()
        .for_each(|(c, block)| {
            for (r, row) in block.chunks_mut(k).enumerate() {
                let i = c * CHUNK + r;
                for (ctx, cols) in &contexts {
                    let s = f(i, ctx);
                    for (lane, col) in cols.clone().enumerate() {
                        row[col] = s.0[lane] * scale;
                    }
                }
            }
        });
    out
}

fn to_array(py: Python<'_>, rows: usize, cols: usize, v: Vec<f32>) -> Bound<'_, PyArray2<f32>> {
    Array2::from_shape_vec((rows, cols), v)
        .expect("the buffer has rows x cols values")
        .into_pyarray(py)
}

#[pymethods]
impl Brdf {
    /// Brdf(model, **params): a registry model built from keyword parameters, checked
    /// against its schema (see `lustre.models()`).
    #[new]
    #[pyo3(signature = (model, **params))]
    fn new(model: &str, params: Option<&Bound<'_, PyDict>>) -> PyResult<Brdf> {
        let info = params::find_model(model)?;
        let set = params::param_set(info, params)?;
        let built = info
            .instantiate(&set)
            .map_err(|e| value_error(format!("{}: {e}", info.key)))?;
        Ok(Brdf {
            key: info.key,
            brdf: built.brdf,
            warnings: built.warnings,
            params: set
                .values
                .iter()
                .map(|(n, v)| (n.clone(), v.describe()))
                .collect(),
        })
    }

    /// The model's registry key.
    #[getter]
    fn model(&self) -> &'static str {
        self.key
    }

    fn __repr__(&self) -> String {
        let p: Vec<String> = self
            .params
            .iter()
            .map(|(n, v)| format!(", {n}={v}"))
            .collect();
        format!("Brdf(\"{}\"{})", self.key, p.concat())
    }

    /// f_r(wo, wi) per row, in 1/sr (radiometric) or times pi (classic).
    #[pyo3(signature = (wi, wo, wavelengths=None, convention="radiometric"))]
    fn eval<'py>(
        &self,
        py: Python<'py>,
        wi: PyReadonlyArray2<'py, f32>,
        wo: PyReadonlyArray2<'py, f32>,
        wavelengths: Option<Vec<f32>>,
        convention: &str,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let scale = self::convention(convention)?.scale();
        let (wi, wo) = (directions("wi", &wi)?, directions("wo", &wo)?);
        same_length(wi.len(), wo.len())?;
        let channels = Channels::new(wavelengths)?;
        let brdf = &*self.brdf;
        let n = wi.len();
        let out = py
            .allow_threads(|| per_row(n, &channels, scale, |i, ctx| brdf.eval(wo[i], wi[i], ctx)));
        Ok(to_array(py, n, channels.count(), out))
    }

    /// The density per solid angle with which `sample(wo, ...)` draws each wi.
    fn pdf<'py>(
        &self,
        py: Python<'py>,
        wi: PyReadonlyArray2<'py, f32>,
        wo: PyReadonlyArray2<'py, f32>,
    ) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let (wi, wo) = (directions("wi", &wi)?, directions("wo", &wo)?);
        same_length(wi.len(), wo.len())?;
        let brdf = &*self.brdf;
        let ctx = EvalContext::RGB;
        let out: Vec<f32> = py.allow_threads(|| {
            wi.par_iter()
                .zip(wo.par_iter())
                .with_min_len(CHUNK)
                .map(|(&i, &o)| brdf.pdf(o, i, &ctx))
                .collect()
        });
        Ok(out.into_pyarray(py))
    }

    /// Draw an incident direction per row given the viewer direction wo and uniform
    /// numbers u of shape (N, 2). Returns (wi, f, pdf, is_delta, valid); rows where the
    /// model draws nothing have valid False and zeros elsewhere.
    #[pyo3(signature = (wo, u, wavelengths=None, convention="radiometric"))]
    #[allow(clippy::type_complexity)]
    fn sample<'py>(
        &self,
        py: Python<'py>,
        wo: PyReadonlyArray2<'py, f32>,
        u: PyReadonlyArray2<'py, f32>,
        wavelengths: Option<Vec<f32>>,
        convention: &str,
    ) -> PyResult<(
        Bound<'py, PyArray2<f32>>,
        Bound<'py, PyArray2<f32>>,
        Bound<'py, PyArray1<f32>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
    )> {
        let scale = self::convention(convention)?.scale();
        let wo = directions("wo", &wo)?;
        let uv = u.as_array();
        if uv.ncols() != 2 {
            return Err(value_error(format!(
                "u: expected an (N, 2) array, got shape {:?}",
                uv.shape()
            )));
        }
        let u: Vec<Vec2> = uv
            .rows()
            .into_iter()
            .map(|r| Vec2::new(r[0], r[1]))
            .collect();
        same_length(wo.len(), u.len())?;
        let channels = Channels::new(wavelengths)?;
        let contexts = channels.contexts();
        let k = channels.count();
        let brdf = &*self.brdf;
        let n = wo.len();
        // The direction is drawn in the first context; the other wavelength groups share
        // it (a model's sampling does not depend on the wavelength).
        let rows: Vec<(Vec3, Vec<f32>, f32, bool, bool)> = py.allow_threads(|| {
            (0..n)
                .into_par_iter()
                .with_min_len(CHUNK)
                .map(|i| {
                    let Some(s) = brdf.sample(wo[i], u[i], &contexts[0].0) else {
                        return (Vec3::ZERO, vec![0.0; k], 0.0, false, false);
                    };
                    let mut f = vec![0.0f32; k];
                    for (g, (ctx, cols)) in contexts.iter().enumerate() {
                        let value = if g == 0 {
                            s.f
                        } else if s.is_delta {
                            brdf.sample(wo[i], u[i], ctx)
                                .map_or(Spectrum::ZERO, |t| t.f)
                        } else {
                            brdf.eval(wo[i], s.wi, ctx)
                        };
                        for (lane, col) in cols.clone().enumerate() {
                            f[col] = value.0[lane] * scale;
                        }
                    }
                    (s.wi, f, s.pdf, s.is_delta, true)
                })
                .collect()
        });
        let mut wi = Vec::with_capacity(n * 3);
        let mut f = Vec::with_capacity(n * k);
        let (mut pdf, mut delta, mut valid) = (Vec::new(), Vec::new(), Vec::new());
        for (w, fr, p, d, v) in rows {
            wi.extend_from_slice(&[w.x, w.y, w.z]);
            f.extend_from_slice(&fr);
            pdf.push(p);
            delta.push(d);
            valid.push(v);
        }
        Ok((
            to_array(py, n, 3, wi),
            to_array(py, n, k, f),
            pdf.into_pyarray(py),
            delta.into_pyarray(py),
            valid.into_pyarray(py),
        ))
    }

    /// Directional albedo per row of wo: the integral of f_r cos(theta_i) over the
    /// hemisphere, as the model computes it (its closed form, or a fixed stratified estimate).
    #[pyo3(signature = (wo, wavelengths=None))]
    fn albedo<'py>(
        &self,
        py: Python<'py>,
        wo: PyReadonlyArray2<'py, f32>,
        wavelengths: Option<Vec<f32>>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let wo = directions("wo", &wo)?;
        let channels = Channels::new(wavelengths)?;
        let brdf = &*self.brdf;
        let n = wo.len();
        let out = py.allow_threads(|| per_row(n, &channels, 1.0, |i, ctx| brdf.albedo(wo[i], ctx)));
        Ok(to_array(py, n, channels.count(), out))
    }
}
