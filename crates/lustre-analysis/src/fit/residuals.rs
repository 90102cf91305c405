//! The residual vector a fit minimises: the chosen metric at every sample kept by the angle
//! limit, and the RMS errors reported under each metric.

use super::*;

/// Precomputed geometry of one sample.
pub(super) struct Prepared {
    pub(super) wi: Vec3,
    pub(super) wo: Vec3,
    pub(super) cos_i: f64,
    pub(super) value: [f64; 3],
}

pub(super) struct Problem<'a> {
    pub(super) info: &'static ModelInfo,
    pub(super) vars: Vec<Var>,
    pub(super) fixed: ParamSet,
    pub(super) data: Vec<Prepared>,
    pub(super) metric: ErrorMetric,
    pub(super) evaluations: std::sync::atomic::AtomicUsize,
    pub(super) _marker: std::marker::PhantomData<&'a ()>,
}

/// The residual a model that fails to build gets (per sample channel).
pub(super) const FAILED_RESIDUAL: f64 = 1e3;

impl Problem<'_> {
    pub(super) fn brdf(&self, t: &[f64]) -> Option<Arc<dyn Brdf>> {
        let set = params_at(self.info, &self.vars, t, &self.fixed);
        self.info.instantiate(&set).ok().map(|b| b.brdf)
    }

    pub(super) fn residuals(&self, t: &[f64]) -> Vec<f64> {
        self.evaluations
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let Some(brdf) = self.brdf(t) else {
            return vec![FAILED_RESIDUAL; 3 * self.data.len()];
        };
        residuals_of(brdf.as_ref(), &self.data, self.metric)
    }
}

pub(super) fn residuals_of(brdf: &dyn Brdf, data: &[Prepared], metric: ErrorMetric) -> Vec<f64> {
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
pub(super) fn prepare(data: &[Sample], max_theta: f64) -> Vec<Prepared> {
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

pub(super) fn half_sq(r: &[f64]) -> f64 {
    0.5 * r.iter().map(|x| x * x).sum::<f64>()
}

pub(super) fn rms(r: &[f64]) -> f64 {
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
