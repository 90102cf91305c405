//! A "physical-ish" experiment for the gonioreflectometer: a rendered microfacet surface.
//!
//! Instead of evaluating a model, [`measure_heightfield`] builds a random Gaussian height field
//! (white noise smoothed by a periodic Gaussian filter, scaled to a chosen RMS slope), shoots
//! a collimated beam of rays at it from each source direction, reflects every ray once in the
//! mirror direction of the facet it hits (a perfect mirror with a Schlick Fresnel factor), and
//! bins the rays that escape without hitting the surface again by their outgoing direction on
//! the [`GonioGrid`] detector. The estimate of the BRDF of a detector cell of solid angle dw
//! at direction theta_o is
//!
//! ```text
//! f_r = (energy reaching the cell / energy incident) / (dw cos theta_o)
//! ```
//!
//! so that `gonio::reflectance` of the result is the fraction of the beam reflected in one
//! bounce. Rays that hit the surface a second time are dropped (one bounce only): that is the
//! energy microfacet models also lose, and the reason rough surfaces reflect less at grazing
//! incidence. The result is in the CSV layout the fitter reads: a microfacet model fitted to
//! it should find a roughness close to the surface's RMS slope (Beckmann's m is the RMS slope
//! of the facets; B. Walter et al., "Microfacet Models for Refraction through Rough Surfaces",
//! EGSR 2007, Sec. 5.1).
//!
//! The surface is periodic, so a beam over one tile is a beam over an infinite surface. The
//! random stream is a function of the seed only.

use crate::fit::{ErrorMetric, FitOptions};
use crate::gonio::{gaussian, GonioGrid};
use crate::measured::{sph, Measurements, Sample};
use lustre_core::brdf::{ParamSet, ParamValue};
use lustre_core::sampling::Rng;
use std::f64::consts::PI;

/// The surface and the beam.
#[derive(Clone, Debug, PartialEq)]
pub struct HeightFieldOptions {
    /// Grid cells per side of the periodic tile (the tile is 1 x 1).
    pub resolution: usize,
    /// Correlation length of the Gaussian filter, in cells.
    pub correlation_cells: f64,
    /// The RMS slope of the surface (per axis slope sigma; Beckmann's m = sigma sqrt 2).
    pub rms_slope: f64,
    /// Schlick's reflectance at normal incidence of each facet (1 = a perfect mirror).
    pub f0: f64,
    /// Rays per source direction.
    pub rays: usize,
    pub seed: u64,
}

impl Default for HeightFieldOptions {
    fn default() -> Self {
        HeightFieldOptions {
            resolution: 256,
            correlation_cells: 4.0,
            rms_slope: 0.2,
            f0: 1.0,
            rays: 400_000,
            seed: 1,
        }
    }
}

/// A periodic height field on a unit tile, bilinear between grid points.
#[derive(Clone, Debug)]
pub struct HeightField {
    pub n: usize,
    pub h: Vec<f64>,
}

impl HeightField {
    /// A Gaussian random surface with the requested RMS slope (measured along both axes on
    /// the grid and scaled to match).
    pub fn gaussian(opts: &HeightFieldOptions) -> HeightField {
        let n = opts.resolution.max(8);
        let mut rng = Rng::new(opts.seed, 0x6865_6967);
        let noise: Vec<f64> = (0..n * n).map(|_| gaussian(&mut rng)).collect();
        // Separable periodic Gaussian blur.
        let s = opts.correlation_cells.max(0.5);
        let r = (3.0 * s).ceil() as isize;
        let kernel: Vec<f64> = (-r..=r)
            .map(|k| (-(k * k) as f64 / (2.0 * s * s)).exp())
            .collect();
        let wrap = |i: isize| i.rem_euclid(n as isize) as usize;
        // One periodic pass of the kernel along x or along y.
        let pass = |src: &[f64], along_x: bool| -> Vec<f64> {
            let mut out = vec![0.0; n * n];
            for y in 0..n {
                for x in 0..n {
                    let at = |d: isize| {
                        if along_x {
                            y * n + wrap(x as isize + d)
                        } else {
                            wrap(y as isize + d) * n + x
                        }
                    };
                    out[y * n + x] = kernel
                        .iter()
                        .enumerate()
                        .map(|(k, w)| w * src[at(k as isize - r)])
                        .sum();
                }
            }
            out
        };
        let h = pass(&pass(&noise, true), false);
        let mut field = HeightField { n, h };
        let s_now = field.rms_slope();
        if s_now > 0.0 {
            let k = opts.rms_slope / s_now;
            for v in &mut field.h {
                *v *= k;
            }
        }
        field
    }

    #[inline]
    fn at(&self, x: isize, y: isize) -> f64 {
        let n = self.n as isize;
        self.h[(y.rem_euclid(n) * n + x.rem_euclid(n)) as usize]
    }

    /// RMS of the finite-difference slope along x and y.
    pub fn rms_slope(&self) -> f64 {
        let n = self.n as isize;
        let d = 1.0 / self.n as f64;
        let mut sum = 0.0;
        for y in 0..n {
            for x in 0..n {
                let sx = (self.at(x + 1, y) - self.at(x, y)) / d;
                let sy = (self.at(x, y + 1) - self.at(x, y)) / d;
                sum += sx * sx + sy * sy;
            }
        }
        (sum / (2.0 * (n * n) as f64)).sqrt()
    }

    /// Height and normal of the bilinear patch at (x, y) in tile units.
    fn surface(&self, x: f64, y: f64) -> (f64, [f64; 3]) {
        let n = self.n as f64;
        let (gx, gy) = (x * n, y * n);
        let (ix, iy) = (gx.floor(), gy.floor());
        let (fx, fy) = (gx - ix, gy - iy);
        let (ix, iy) = (ix as isize, iy as isize);
        let h00 = self.at(ix, iy);
        let h10 = self.at(ix + 1, iy);
        let h01 = self.at(ix, iy + 1);
        let h11 = self.at(ix + 1, iy + 1);
        let h = h00 * (1.0 - fx) * (1.0 - fy)
            + h10 * fx * (1.0 - fy)
            + h01 * (1.0 - fx) * fy
            + h11 * fx * fy;
        // Partial derivatives in tile units.
        let dhdx = ((h10 - h00) * (1.0 - fy) + (h11 - h01) * fy) * n;
        let dhdy = ((h01 - h00) * (1.0 - fx) + (h11 - h10) * fx) * n;
        let l = (dhdx * dhdx + dhdy * dhdy + 1.0).sqrt();
        (h, [-dhdx / l, -dhdy / l, 1.0 / l])
    }

    fn max_height(&self) -> f64 {
        self.h.iter().copied().fold(f64::MIN, f64::max)
    }

    /// March a ray from `o` along `d` (which must point into or along the surface region)
    /// and return the first point below the surface, refined by bisection. None if the
    /// ray leaves the height range upwards or travels too far.
    fn intersect(&self, o: [f64; 3], d: [f64; 3], hmax: f64, hmin: f64) -> Option<[f64; 3]> {
        // Steps of at most 0.3 cells horizontally (1 cell along a near-vertical ray): the
        // bisection below then finds the crossing inside the step.
        let horizontal = (d[0] * d[0] + d[1] * d[1]).sqrt();
        let dt = 0.3 / self.n as f64 / horizontal.max(0.3);
        let mut t = 0.0;
        let below = |p: [f64; 3]| p[2] < self.surface(p[0], p[1]).0;
        let at = |t: f64| [o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]];
        let max_t = 50.0;
        while t < max_t {
            let p = at(t + dt);
            if p[2] > hmax + 1e-9 && d[2] > 0.0 {
                return None;
            }
            if p[2] < hmin - 1e-9 && d[2] < 0.0 {
                // Cannot happen for a ray starting above the surface, but be safe.
                return Some(p);
            }
            if below(p) {
                let (mut a, mut b) = (t, t + dt);
                for _ in 0..40 {
                    let m = 0.5 * (a + b);
                    if below(at(m)) {
                        b = m;
                    } else {
                        a = m;
                    }
                }
                return Some(at(a));
            }
            t += dt;
        }
        None
    }
}

/// The fit whose answer a measured height field of mirror facets is checked against:
/// Cook-Torrance with Beckmann facets and Smith shadowing, no diffuse term and no Fresnel
/// (F = 1, as the facets are perfect mirrors), only alpha free, under the cosine metric.
/// Beckmann's m is the facets' RMS slope over both axes, so the fit should give sqrt(2)
/// times [`HeightFieldOptions::rms_slope`].
pub fn slope_fit_options() -> FitOptions {
    let mut o = FitOptions::new("cook_torrance");
    o.free = Some(vec!["alpha".into()]);
    o.fixed = ParamSet::new()
        .with("kd", ParamValue::Float(0.0))
        .with("ks", ParamValue::Float(1.0))
        .with("fresnel", ParamValue::Text("none".into()))
        .with("distribution", ParamValue::Text("beckmann".into()))
        .with("shadowing", ParamValue::Text("smith".into()));
    o.metric = ErrorMetric::Cosine;
    o
}

/// Measure the height field on `grid`: one bounce, mirror facets with Schlick's Fresnel.
pub fn measure_heightfield(grid: &GonioGrid, opts: &HeightFieldOptions) -> Measurements {
    use rayon::prelude::*;
    let field = HeightField::gaussian(opts);
    let hmax = field.max_height();
    let hmin = field.h.iter().copied().fold(f64::MAX, f64::min);
    let det = grid.detector();
    let nt = grid.theta_o_steps;
    let np = grid.phi_o_steps;
    let dtheta = 0.5 * PI / nt as f64;
    let dphi = 2.0 * PI / np as f64;
    let mut samples = Vec::new();
    for (si, &ti) in grid.theta_i_deg.iter().enumerate() {
        for (sj, &pi_) in grid.phi_i_deg.iter().enumerate() {
            let wi = sph(ti.to_radians(), pi_.to_radians());
            let d = [-wi[0], -wi[1], -wi[2]];
            let chunks = 64usize;
            let per = opts.rays.div_ceil(chunks);
            let bins: Vec<Vec<f64>> = (0..chunks)
                .into_par_iter()
                .map(|c| {
                    let mut bins = vec![0.0; nt * np];
                    let mut rng =
                        Rng::new(opts.seed ^ (((si * 7919 + sj) as u64) << 20), c as u64 + 1);
                    for _ in 0..per {
                        // A point of the beam's cross-section: uniform over the tile at the
                        // top of the height range, then traced down.
                        let (x, y) = (rng.uniform_f64(), rng.uniform_f64());
                        let o = [x, y, hmax + 1e-6];
                        let Some(p) = field.intersect(o, d, hmax + 1e-6, hmin) else {
                            continue;
                        };
                        let (_, nrm) = field.surface(p[0].rem_euclid(1.0), p[1].rem_euclid(1.0));
                        let c = wi[0] * nrm[0] + wi[1] * nrm[1] + wi[2] * nrm[2];
                        if c <= 0.0 {
                            continue;
                        }
                        let wo = [
                            2.0 * c * nrm[0] - wi[0],
                            2.0 * c * nrm[1] - wi[1],
                            2.0 * c * nrm[2] - wi[2],
                        ];
                        if wo[2] <= 0.0 {
                            continue;
                        }
                        // One bounce: the reflected ray must escape.
                        let start = [
                            p[0] + 1e-7 * nrm[0],
                            p[1] + 1e-7 * nrm[1],
                            p[2] + 1e-7 * nrm[2],
                        ];
                        if field.intersect(start, wo, hmax + 1e-6, hmin).is_some() {
                            continue;
                        }
                        let fresnel = opts.f0 + (1.0 - opts.f0) * (1.0 - c).powi(5);
                        let theta = wo[2].clamp(-1.0, 1.0).acos();
                        let phi = wo[1].atan2(wo[0]).rem_euclid(2.0 * PI);
                        let a = ((theta / dtheta) as usize).min(nt - 1);
                        // Azimuth bins centred on the detector's phi_o = b dphi.
                        let b = (((phi / dphi) + 0.5) as usize) % np;
                        bins[a * np + b] += fresnel;
                    }
                    bins
                })
                .collect();
            let total = (per * chunks) as f64;
            let mut sum = vec![0.0; nt * np];
            for b in bins {
                for (s, v) in sum.iter_mut().zip(b) {
                    *s += v;
                }
            }
            for (k, &(theta_o, phi_o, dw)) in det.iter().enumerate() {
                let f = sum[k] / total / (dw * theta_o.cos());
                samples.push(Sample {
                    theta_i: ti.to_radians(),
                    phi_i: pi_.to_radians(),
                    theta_o,
                    phi_o,
                    value: [f; 3],
                });
            }
        }
    }
    Measurements { samples }
}
