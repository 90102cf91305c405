//! The MERL binary table (Matusik et al. 2003): reading, writing, trilinear lookup in the
//! half / difference angles, and thinning into a fitting data set.

use super::spectra::{BinSpectrum, Bins, SpectralBins, SpectralSum};
use super::*;
use lustre_core::spectrum::{ColorMode, Wavelengths};

/// How to thin a MERL table into a fitting data set: keep every `step`-th cell on each axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Subsample {
    pub theta_h_step: usize,
    pub theta_d_step: usize,
    pub phi_d_step: usize,
}

impl Default for Subsample {
    /// Every 3rd theta_h and theta_d cell and every 6th phi_d cell: 30 x 30 x 30 = 27,000 cells
    /// of a standard table, of which the measured (above-horizon) ones are kept.
    fn default() -> Self {
        Subsample {
            theta_h_step: 3,
            theta_d_step: 3,
            phi_d_step: 6,
        }
    }
}

/// A tabulated isotropic BRDF in the MERL parameterisation, usable as a [`Brdf`].
#[derive(Clone, Debug, PartialEq)]
pub struct MeasuredBrdf {
    /// Resolution (theta_h, theta_d, phi_d).
    pub dims: [usize; 3],
    /// f_r in 1/sr (already scaled), channel-major like the file; negative = not measured.
    /// Fixed once the table is evaluated in spectral mode: the bins' spectra are fitted from
    /// it then.
    pub values: Vec<f64>,
    /// The bins' spectra, fitted on the first spectral evaluation ([`super::spectra`]).
    spectra: SpectralBins,
}

impl MeasuredBrdf {
    /// A table of `values` (channel-major, 3 x the cells of `dims`; negative = not measured).
    pub fn new(dims: [usize; 3], values: Vec<f64>) -> MeasuredBrdf {
        assert_eq!(
            values.len(),
            3 * dims.iter().product::<usize>(),
            "3 values a cell"
        );
        MeasuredBrdf {
            dims,
            values,
            spectra: SpectralBins::default(),
        }
    }

    pub(super) fn cells(&self) -> usize {
        self.dims[0] * self.dims[1] * self.dims[2]
    }

    #[inline]
    pub(super) fn index(&self, i: usize, j: usize, k: usize) -> usize {
        k + self.dims[2] * (j + self.dims[1] * i)
    }

    /// The half / difference angles of cell (i, j, k) (phi_h = 0).
    pub fn cell_angles(&self, i: usize, j: usize, k: usize) -> (f64, f64, f64) {
        let th = (i as f64 / self.dims[0] as f64).powi(2) * FRAC_PI_2;
        let td = j as f64 / self.dims[1] as f64 * FRAC_PI_2;
        let pd = k as f64 / self.dims[2] as f64 * PI;
        (th, td, pd)
    }

    /// Tabulate a BRDF: each cell takes f_r at its own direction pair; cells with a direction
    /// below the horizon are marked unmeasured (-1), as in the MERL files.
    pub fn from_brdf(brdf: &dyn Brdf, dims: [usize; 3]) -> MeasuredBrdf {
        use rayon::prelude::*;
        let n = dims[0] * dims[1] * dims[2];
        let mut m = MeasuredBrdf::new(dims, vec![-1.0; 3 * n]);
        let ctx = EvalContext::RGB;
        let rows: Vec<Vec<(usize, [f64; 3])>> = (0..dims[0])
            .into_par_iter()
            .map(|i| {
                let mut row = Vec::with_capacity(dims[1] * dims[2]);
                for j in 0..dims[1] {
                    for k in 0..dims[2] {
                        let (th, td, pd) = m.cell_angles(i, j, k);
                        let (wi, wo) = from_half_diff(th, 0.0, td, pd);
                        if wi[2] <= 1e-9 || wo[2] <= 1e-9 {
                            continue;
                        }
                        let f = brdf.eval(to_vec3(wo), to_vec3(wi), &ctx);
                        row.push((m.index(i, j, k), [f[0] as f64, f[1] as f64, f[2] as f64]));
                    }
                }
                row
            })
            .collect();
        for row in rows {
            for (idx, v) in row {
                for (c, vc) in v.into_iter().enumerate() {
                    m.values[c * n + idx] = vc;
                }
            }
        }
        m
    }

    /// Read a MERL `.binary` file.
    pub fn read_merl(path: &Path) -> Result<MeasuredBrdf> {
        let bytes = lustre_core::io::read_bounded(path, lustre_core::io::MAX_DATA_FILE_BYTES)
            .map_err(|e| MeasuredError::io(path, std::io::Error::other(e.reason)))?;
        MeasuredBrdf::parse_merl(&bytes, path)
    }

    /// Parse MERL bytes; `path` is used in error messages only.
    pub fn parse_merl(bytes: &[u8], path: &Path) -> Result<MeasuredBrdf> {
        let bad = |m: String| MeasuredError::format(path, 0, m);
        if bytes.len() < 12 {
            return Err(bad(format!(
                "{} bytes: too short for the 12-byte MERL header",
                bytes.len()
            )));
        }
        let mut dims = [0usize; 3];
        for (k, d) in dims.iter_mut().enumerate() {
            let v = i32::from_le_bytes(bytes[4 * k..4 * k + 4].try_into().unwrap());
            if !(1..=4096).contains(&v) {
                return Err(bad(format!("header dimension {} is {v}", k + 1)));
            }
            *d = v as usize;
        }
        let n = dims[0] * dims[1] * dims[2];
        let expect = 12 + 3 * n * 8;
        if bytes.len() != expect {
            return Err(bad(format!(
                "header says {} x {} x {} cells: expected {expect} bytes, found {}",
                dims[0],
                dims[1],
                dims[2],
                bytes.len()
            )));
        }
        let mut values = Vec::with_capacity(3 * n);
        for (idx, chunk) in bytes[12..].chunks_exact(8).enumerate() {
            let raw = f64::from_le_bytes(chunk.try_into().unwrap());
            let scale = MERL_SCALE[idx / n];
            let value = raw * scale;
            if value.is_finite() && value > MAX_MEASURED_VALUE {
                return Err(bad(format!(
                    "the value at byte {}: {value:e} is beyond the largest BRDF value Lustre \
                     accepts ({MAX_MEASURED_VALUE:e} per sr)",
                    12 + 8 * idx
                )));
            }
            values.push(if raw.is_finite() && raw >= 0.0 {
                value
            } else {
                -1.0
            });
        }
        Ok(MeasuredBrdf::new(dims, values))
    }

    /// The MERL file bytes (values divided by the channel scales; unmeasured cells -1).
    pub fn to_merl_bytes(&self) -> Vec<u8> {
        let n = self.cells();
        let mut out = Vec::with_capacity(12 + 3 * n * 8);
        for d in self.dims {
            out.extend_from_slice(&(d as i32).to_le_bytes());
        }
        for (idx, &v) in self.values.iter().enumerate() {
            let raw = if v >= 0.0 {
                v / MERL_SCALE[idx / n]
            } else {
                -1.0
            };
            out.extend_from_slice(&raw.to_le_bytes());
        }
        out
    }

    /// Write a MERL `.binary` file.
    pub fn write_merl(&self, path: &Path) -> Result<()> {
        write_file(path, &self.to_merl_bytes())
    }

    /// The continuous index coordinates of a half / difference triple.
    pub(super) fn coords(&self, theta_h: f64, theta_d: f64, phi_d: f64) -> (f64, f64, f64) {
        let uh = (theta_h.max(0.0) / FRAC_PI_2).sqrt() * self.dims[0] as f64;
        let ud = theta_d.max(0.0) / FRAC_PI_2 * self.dims[1] as f64;
        let p = phi_d.rem_euclid(PI);
        let up = p / PI * self.dims[2] as f64;
        (uh, ud, up)
    }

    /// The measured cells a lookup at a half / difference triple interpolates, with their
    /// trilinear weights in the index coordinates (periodic in phi_d), in the order the
    /// lookup sums them: cells that `measured` refuses and weights of zero are left out.
    fn taps(
        &self,
        theta_h: f64,
        theta_d: f64,
        phi_d: f64,
        measured: impl Fn(usize) -> bool,
    ) -> ([(usize, f64); 8], usize) {
        let (uh, ud, up) = self.coords(theta_h, theta_d, phi_d);
        let axis = |u: f64, n: usize| -> (usize, usize, f64) {
            let i0 = (u.floor().max(0.0) as usize).min(n - 1);
            let i1 = (i0 + 1).min(n - 1);
            let t = (u - i0 as f64).clamp(0.0, 1.0);
            (i0, i1, t)
        };
        let (i0, i1, ti) = axis(uh, self.dims[0]);
        let (j0, j1, tj) = axis(ud, self.dims[1]);
        let np = self.dims[2];
        let k0 = (up.floor() as usize) % np;
        let k1 = (k0 + 1) % np;
        let tk = (up - up.floor()).clamp(0.0, 1.0);
        let mut taps = [(0, 0.0); 8];
        let mut len = 0;
        for (i, wi) in [(i0, 1.0 - ti), (i1, ti)] {
            for (j, wj) in [(j0, 1.0 - tj), (j1, tj)] {
                for (k, wk) in [(k0, 1.0 - tk), (k1, tk)] {
                    let w = wi * wj * wk;
                    if w <= 0.0 {
                        continue;
                    }
                    let idx = self.index(i, j, k);
                    if !measured(idx) {
                        continue;
                    }
                    taps[len] = (idx, w);
                    len += 1;
                }
            }
        }
        (taps, len)
    }

    /// f_r per channel at a half / difference triple, trilinear in the index coordinates
    /// (periodic in phi_d), skipping unmeasured cells. Zero when no neighbour was measured.
    pub fn lookup(&self, theta_h: f64, theta_d: f64, phi_d: f64) -> [f64; 3] {
        let (taps, len) = self.taps(theta_h, theta_d, phi_d, |idx| !(self.values[idx] < 0.0));
        let n = self.cells();
        let mut acc = [0.0; 3];
        let mut wsum = 0.0;
        for &(idx, w) in &taps[..len] {
            for (c, a) in acc.iter_mut().enumerate() {
                *a += w * self.values[c * n + idx];
            }
            wsum += w;
        }
        if wsum <= 0.0 {
            return [0.0; 3];
        }
        acc.map(|a| a / wsum)
    }

    /// The triple of cell `idx`, None where it was not measured.
    fn cell_rgb(&self, idx: usize) -> Option<[f64; 3]> {
        let n = self.cells();
        (!(self.values[idx] < 0.0)).then(|| [0, 1, 2].map(|c| self.values[c * n + idx]))
    }

    /// The spectra of every cell, fitted on the first call (see `super::spectra`).
    pub fn bin_spectra(&self) -> &[BinSpectrum] {
        self.spectra.get_or_fit(self.cells(), |i| self.cell_rgb(i))
    }

    /// Whether [`MeasuredBrdf::bin_spectra`] has been fitted.
    pub fn spectra_fitted(&self) -> bool {
        self.spectra.is_fitted()
    }

    /// f_r at four wavelengths for a direction pair (local frame, away from the surface):
    /// the spectra of the cells [`MeasuredBrdf::lookup`] interpolates, blended with its
    /// weights, read from `bins`.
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
        let (th, _, td, pd) = half_diff(wi, wo);
        // The stored spectra mark the unmeasured cells themselves: one array read a tap.
        let (taps, len) = match bins {
            Bins::Stored(b) => self.taps(th, td, pd, |idx| b[idx].is_measured()),
            Bins::Fresh => self.taps(th, td, pd, |idx| !(self.values[idx] < 0.0)),
        };
        let mut acc = SpectralSum::default();
        let mut wsum = 0.0;
        for &(idx, w) in &taps[..len] {
            let s = match bins {
                Bins::Stored(b) => b[idx].at(lambdas),
                Bins::Fresh => BinSpectrum::fresh(self.cell_rgb(idx).unwrap_or([0.0; 3]), lambdas),
            };
            acc.add(w, s);
            wsum += w;
        }
        if wsum <= 0.0 {
            return Spectrum::ZERO;
        }
        Spectrum(acc.0.map(|a| (a / wsum) as f32))
    }

    /// [`MeasuredBrdf::eval_spectral_with`] the stored spectra (fitted on the first call).
    pub fn eval_spectral(&self, wi: [f64; 3], wo: [f64; 3], lambdas: &Wavelengths) -> Spectrum {
        self.eval_spectral_with(wi, wo, lambdas, Bins::Stored(self.bin_spectra()))
    }

    /// The MERL reference code's lookup: truncate each index coordinate to its cell.
    /// Unmeasured cells read as zero.
    pub fn lookup_nearest(&self, theta_h: f64, theta_d: f64, phi_d: f64) -> [f64; 3] {
        let (uh, ud, up) = self.coords(theta_h, theta_d, phi_d);
        let i = (uh as usize).min(self.dims[0] - 1);
        let j = (ud as usize).min(self.dims[1] - 1);
        let k = (up as usize).min(self.dims[2] - 1);
        let idx = self.index(i, j, k);
        let n = self.cells();
        [0, 1, 2].map(|c| self.values[c * n + idx].max(0.0))
    }

    /// f_r per channel for a direction pair (local frame, away from the surface).
    pub fn eval_dirs(&self, wi: [f64; 3], wo: [f64; 3]) -> [f64; 3] {
        if wi[2] <= 0.0 || wo[2] <= 0.0 {
            return [0.0; 3];
        }
        let (th, _, td, pd) = half_diff(wi, wo);
        self.lookup(th, td, pd)
    }

    /// The measured cells as a fitting data set, thinned by `sub` (see [`Subsample`]). Each
    /// cell becomes one direction pair, at an azimuth phi_h that varies from cell to cell.
    pub fn to_measurements(&self, sub: Subsample) -> Measurements {
        let n = self.cells();
        let mut samples = Vec::new();
        for i in (0..self.dims[0]).step_by(sub.theta_h_step.max(1)) {
            for j in (0..self.dims[1]).step_by(sub.theta_d_step.max(1)) {
                for k in (0..self.dims[2]).step_by(sub.phi_d_step.max(1)) {
                    let idx = self.index(i, j, k);
                    if self.values[idx] < 0.0 {
                        continue;
                    }
                    let (th, td, pd) = self.cell_angles(i, j, k);
                    // An isotropic table holds for every phi_h: spread the samples over
                    // azimuth (golden-ratio sequence) so that an anisotropic model fitted to
                    // them sees both tangent directions.
                    let phi_h =
                        2.0 * PI * ((samples.len() as f64 * 0.618_033_988_749_894_9).fract());
                    let (wi, wo) = from_half_diff(th, phi_h, td, pd);
                    if wi[2] <= 1e-9 || wo[2] <= 1e-9 {
                        continue;
                    }
                    let (theta_i, phi_i) = angles(wi);
                    let (theta_o, phi_o) = angles(wo);
                    samples.push(Sample {
                        theta_i,
                        phi_i,
                        theta_o,
                        phi_o,
                        value: [0, 1, 2].map(|c| self.values[c * n + idx]),
                    });
                }
            }
        }
        Measurements { samples }
    }
}

impl Brdf for MeasuredBrdf {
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

/// A measured RGB triple of f_r in the context's mode. In spectral mode the reflectance
/// upsampler works on colours in [0, 1] (it would clip a glossy peak of 5 sr^-1 to 1), so
/// the triple is divided by its largest channel, upsampled, and scaled back: the hue is
/// upsampled, the magnitude kept. A table's evaluation reads this for RGB mode; in
/// spectral mode it blends its bins' stored spectra ([`super::spectra`]), which are this
/// function of each bin's triple.
pub(super) fn spectrum_of(ctx: &EvalContext, c: Rgb) -> Spectrum {
    let peak = c.0.iter().copied().fold(0.0f32, f32::max);
    if !(peak > 0.0) {
        return Spectrum::ZERO;
    }
    let hue = Rgb(c.0.map(|v| v / peak));
    match ctx.mode {
        lustre_core::spectrum::ColorMode::Rgb => hue.to_spectrum() * peak,
        lustre_core::spectrum::ColorMode::Spectral => {
            lustre_core::color::upsample::reflectance(hue, &ctx.lambdas) * peak
        }
    }
}

pub(super) fn rgb_of(v: [f64; 3]) -> Rgb {
    let c = |x: f64| {
        if x.is_finite() {
            x.max(0.0) as f32
        } else {
            0.0
        }
    };
    Rgb([c(v[0]), c(v[1]), c(v[2])])
}
