//! A gonioreflectometer CSV binned into an isotropic (theta_i, theta_o, delta_phi) grid that
//! renders like any model.

use super::merl::{rgb_of, spectrum_of};
use super::spectra::{BinSpectrum, Bins, SpectralBins, SpectralSum};
use super::*;
use lustre_core::spectrum::{ColorMode, Wavelengths, LANES};

/// Degrees rounded to 1e-6, the key that decides which rows share a grid line.
pub(super) fn grid_key(deg: f64) -> i64 {
    (deg * 1e6).round() as i64
}

/// A gonioreflectometer CSV as an isotropic grid in (theta_i, theta_o, delta_phi), usable as
/// a [`Brdf`] (see the module page for the binning, interpolation and reciprocity).
#[derive(Clone, Debug, PartialEq)]
pub struct GonioTable {
    /// Source polar angles, radians, ascending.
    pub theta_i: Vec<f64>,
    /// Detector polar angles, radians, ascending.
    pub theta_o: Vec<f64>,
    /// |phi_o - phi_i| folded into [0, pi], radians, ascending.
    pub delta_phi: Vec<f64>,
    /// f_r per channel at cell (a, b, c), index `c + n_dphi (b + n_theta_o a)`. Fixed once
    /// the table is evaluated in spectral mode: the cells' spectra are fitted from it then.
    pub values: Vec<[f64; 3]>,
    /// The cells' spectra, fitted on the first spectral evaluation ([`super::spectra`]).
    pub(super) spectra: SpectralBins,
}

impl GonioTable {
    /// Bin measurements onto their grid; `path` names the file in errors.
    pub fn from_measurements(data: &Measurements, path: &Path) -> Result<GonioTable> {
        use std::collections::BTreeMap;
        if data.is_empty() {
            return Err(MeasuredError::format(path, 0, "the CSV has no data rows"));
        }
        let fold = |s: &Sample| {
            let d = (s.phi_o - s.phi_i).to_degrees().rem_euclid(360.0);
            if d > 180.0 {
                360.0 - d
            } else {
                d
            }
        };
        let mut ti = BTreeMap::new();
        let mut to = BTreeMap::new();
        let mut dp = BTreeMap::new();
        for s in &data.samples {
            ti.insert(grid_key(s.theta_i.to_degrees()), s.theta_i);
            to.insert(grid_key(s.theta_o.to_degrees()), s.theta_o);
            let d = fold(s);
            dp.insert(grid_key(d), d.to_radians());
        }
        let index = |m: &BTreeMap<i64, f64>| -> BTreeMap<i64, usize> {
            m.keys().enumerate().map(|(i, &k)| (k, i)).collect()
        };
        let (ii, io, ip) = (index(&ti), index(&to), index(&dp));
        let (na, nb, nc) = (ti.len(), to.len(), dp.len());
        let cells = na * nb * nc;
        if cells > 20_000_000 {
            return Err(MeasuredError::format(
                path,
                0,
                format!("{na} x {nb} x {nc} grid cells is too large to tabulate"),
            ));
        }
        let mut sum = vec![[0.0f64; 3]; cells];
        let mut count = vec![0u32; cells];
        for s in &data.samples {
            let a = ii[&grid_key(s.theta_i.to_degrees())];
            let b = io[&grid_key(s.theta_o.to_degrees())];
            let c = ip[&grid_key(fold(s))];
            let idx = c + nc * (b + nb * a);
            for (acc, v) in sum[idx].iter_mut().zip(s.value) {
                *acc += v;
            }
            count[idx] += 1;
        }
        let empty = count.iter().filter(|&&n| n == 0).count();
        if empty > 0 {
            return Err(MeasuredError::format(
                path,
                0,
                format!(
                    "not a complete grid: {empty} of {cells} cells of (theta_i, theta_o, \
                     |phi_o - phi_i|) = {na} x {nb} x {nc} distinct angles have no row \
                     (`lustre gonio` with one --phi-i writes a complete grid)"
                ),
            ));
        }
        let values = sum
            .iter()
            .zip(&count)
            .map(|(s, &n)| s.map(|v| v / n as f64))
            .collect();
        Ok(GonioTable {
            theta_i: ti.into_values().collect(),
            theta_o: to.into_values().collect(),
            delta_phi: dp.into_values().collect(),
            values,
            spectra: SpectralBins::default(),
        })
    }

    /// Read a gonioreflectometer CSV as a table.
    pub fn read_csv(path: &Path) -> Result<GonioTable> {
        GonioTable::from_measurements(&Measurements::read_csv(path)?, path)
    }

    /// The cells a reading with the light at `theta_i` as the source interpolates, with
    /// their trilinear weights, in the order the reading sums them (weights of zero left out).
    fn taps(&self, theta_i: f64, theta_o: f64, delta_phi: f64) -> ([(usize, f64); 8], usize) {
        // Bracketing nodes and weight on an ascending axis; constant beyond its ends.
        fn bracket(axis: &[f64], x: f64) -> (usize, usize, f64) {
            let n = axis.len();
            if n == 1 || x <= axis[0] {
                return (0, 0, 0.0);
            }
            if x >= axis[n - 1] {
                return (n - 1, n - 1, 0.0);
            }
            let hi = axis.partition_point(|&a| a <= x).min(n - 1);
            let lo = hi - 1;
            (lo, hi, (x - axis[lo]) / (axis[hi] - axis[lo]))
        }
        let (a0, a1, ta) = bracket(&self.theta_i, theta_i);
        let (b0, b1, tb) = bracket(&self.theta_o, theta_o);
        let (c0, c1, tc) = bracket(&self.delta_phi, delta_phi);
        let (nb, nc) = (self.theta_o.len(), self.delta_phi.len());
        let mut taps = [(0, 0.0); 8];
        let mut len = 0;
        for (a, wa) in [(a0, 1.0 - ta), (a1, ta)] {
            for (b, wb) in [(b0, 1.0 - tb), (b1, tb)] {
                for (c, wc) in [(c0, 1.0 - tc), (c1, tc)] {
                    let w = wa * wb * wc;
                    if w == 0.0 {
                        continue;
                    }
                    taps[len] = (c + nc * (b + nb * a), w);
                    len += 1;
                }
            }
        }
        (taps, len)
    }

    /// Trilinear reading of the grid with the light at `theta_i` as the source.
    pub(super) fn read(&self, theta_i: f64, theta_o: f64, delta_phi: f64) -> [f64; 3] {
        let (taps, len) = self.taps(theta_i, theta_o, delta_phi);
        let mut out = [0.0; 3];
        for &(idx, w) in &taps[..len] {
            for (o, x) in out.iter_mut().zip(self.values[idx]) {
                *o += w * x;
            }
        }
        out
    }

    /// [`GonioTable::read`] of the cells' spectra from `bins`.
    fn read_spectral(
        &self,
        theta_i: f64,
        theta_o: f64,
        delta_phi: f64,
        lambdas: &Wavelengths,
        bins: Bins,
    ) -> [f64; LANES] {
        let (taps, len) = self.taps(theta_i, theta_o, delta_phi);
        let mut out = SpectralSum::default();
        for &(idx, w) in &taps[..len] {
            let s = match bins {
                Bins::Stored(b) => b[idx].at(lambdas),
                Bins::Fresh => BinSpectrum::fresh(self.values[idx], lambdas),
            };
            out.add(w, s);
        }
        out.0
    }

    /// The spectra of every cell, fitted on the first call (see `super::spectra`).
    pub fn bin_spectra(&self) -> &[BinSpectrum] {
        self.spectra
            .get_or_fit(self.values.len(), |i| Some(self.values[i]))
    }

    /// f_r at four wavelengths for a direction pair: [`GonioTable::eval_dirs`] with the
    /// cells' spectra from `bins` in place of their triples.
    pub fn eval_spectral_with(
        &self,
        wi: [f64; 3],
        wo: [f64; 3],
        lambdas: &Wavelengths,
        bins: Bins,
    ) -> Spectrum {
        if wi[2] <= 0.0 || wo[2] <= 0.0 {
            return Spectrum::ZERO;
        }
        let (ti, to, dphi) = Self::grid_angles(wi, wo);
        let (wa, wb) = (self.source_weight(ti), self.source_weight(to));
        let a = self.read_spectral(ti, to, dphi, lambdas, bins);
        let b = self.read_spectral(to, ti, dphi, lambdas, bins);
        Spectrum(std::array::from_fn(|l| {
            ((wa * a[l] + wb * b[l]) / (wa + wb)) as f32
        }))
    }

    /// [`GonioTable::eval_spectral_with`] the stored spectra (fitted on the first call).
    pub fn eval_spectral(&self, wi: [f64; 3], wo: [f64; 3], lambdas: &Wavelengths) -> Spectrum {
        self.eval_spectral_with(wi, wo, lambdas, Bins::Stored(self.bin_spectra()))
    }

    /// (theta_i, theta_o, |phi_o - phi_i| folded into [0, pi]) of a direction pair.
    fn grid_angles(wi: [f64; 3], wo: [f64; 3]) -> (f64, f64, f64) {
        let (ti, pi_) = angles(wi);
        let (to, po) = angles(wo);
        let d = (po - pi_).rem_euclid(2.0 * PI);
        (ti, to, if d > PI { 2.0 * PI - d } else { d })
    }

    /// How much a reading with the source at `theta` is trusted: 1 inside the measured source
    /// range, falling linearly to 0.001 over the 5 degrees beyond it.
    pub(super) fn source_weight(&self, theta: f64) -> f64 {
        let last = *self.theta_i.last().unwrap_or(&0.0);
        let over = (theta - last) / 5f64.to_radians();
        (1.0 - over).clamp(1e-3, 1.0)
    }

    /// f_r per channel for a direction pair: the two reciprocal readings, weighted.
    pub fn eval_dirs(&self, wi: [f64; 3], wo: [f64; 3]) -> [f64; 3] {
        if wi[2] <= 0.0 || wo[2] <= 0.0 {
            return [0.0; 3];
        }
        let (ti, to, dphi) = Self::grid_angles(wi, wo);
        let (wa, wb) = (self.source_weight(ti), self.source_weight(to));
        let a = self.read(ti, to, dphi);
        let b = self.read(to, ti, dphi);
        [0, 1, 2].map(|c| (wa * a[c] + wb * b[c]) / (wa + wb))
    }
}

impl Brdf for GonioTable {
    fn eval(&self, wo: Vec3, wi: Vec3, ctx: &EvalContext) -> Spectrum {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return Spectrum::ZERO;
        }
        match ctx.mode {
            ColorMode::Rgb => spectrum_of(ctx, rgb_of(self.eval_dirs(to_f64(wi), to_f64(wo)))),
            ColorMode::Spectral => self.eval_spectral(to_f64(wi), to_f64(wo), &ctx.lambdas),
        }
    }

    fn lobes(&self) -> LobeFlags {
        LobeFlags::DIFFUSE | LobeFlags::GLOSSY
    }
}
