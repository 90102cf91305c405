//! A measured table's bins as spectra, fitted once: what spectral mode reads.
//!
//! A bin holds an RGB triple of f_r. Spectral mode upsamples it the way [`spectrum_of`]
//! upsamples one triple: its hue (the triple over its largest channel) as a reflectance
//! spectrum (Jakob and Hanika 2019), times that largest channel, so a glossy peak above 1
//! keeps its magnitude. The spectra of all bins are fitted on the table's first spectral
//! evaluation (the colour mode is chosen after the table is loaded, and an RGB-mode render
//! never pays for them), and an evaluation blends the spectra of the bins its lookup
//! interpolates, with the lookup's weights: the table's interpolation applied to the
//! upsampled spectra, as a table measured spectrally would be interpolated, and no
//! coefficient table is read at an evaluation.
//!
//! The fit runs on the evaluating thread, serially: a parallel fit from inside a render's
//! worker could take on another of the render's tasks while it waits, and that task would
//! evaluate the same table and wait on the fit it is part of. A 90 x 90 x 180 MERL table
//! fits in about 60 ms of one thread and stores 16 bytes a bin, 23 MB (docs/models.md).

use super::merl::{rgb_of, spectrum_of};
use lustre_core::brdf::EvalContext;
use lustre_core::color::upsample::{reflectance_spectrum, SigmoidSpectrum};
use lustre_core::spectrum::{Spectrum, Wavelengths, LANES};
use std::sync::{Arc, OnceLock};

/// One bin's spectrum: `peak` times the sigmoid polynomial `hue` (coefficients as the
/// coefficient table stores them, f32). A grey bin's hue is the constant 1, stored as the
/// coefficients (0, 0, +inf), whose sigmoid is exactly 1 at every wavelength; an unmeasured
/// bin has a negative peak (a lookup leaves it out).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BinSpectrum {
    peak: f32,
    hue: [f32; 3],
}

/// The coefficients whose sigmoid is 1 everywhere: 0 x^2 + 0 x + inf is +inf.
const CONSTANT_ONE: [f32; 3] = [0.0, 0.0, f32::INFINITY];

impl BinSpectrum {
    /// No reflection (a triple with no positive channel).
    pub const ZERO: BinSpectrum = BinSpectrum {
        peak: 0.0,
        hue: CONSTANT_ONE,
    };
    /// A bin that was not measured.
    pub const UNMEASURED: BinSpectrum = BinSpectrum {
        peak: -1.0,
        hue: CONSTANT_ONE,
    };

    /// False for [`BinSpectrum::UNMEASURED`].
    #[inline]
    pub fn is_measured(&self) -> bool {
        self.peak >= 0.0
    }

    /// The spectrum of a bin's triple of f_r: one lookup of the coefficient table (none for
    /// a grey or a black bin).
    pub fn of(v: [f64; 3]) -> BinSpectrum {
        let c = rgb_of(v);
        let peak = c.0.iter().copied().fold(0.0f32, f32::max);
        if !(peak > 0.0) {
            return BinSpectrum::ZERO;
        }
        match reflectance_spectrum(c.0.map(|x| x / peak)) {
            SigmoidSpectrum::Sigmoid(k) => BinSpectrum {
                peak,
                hue: k.map(|x| x as f32),
            },
            // A hue's largest channel is exactly 1, so a grey hue is the constant 1; any
            // other constant v goes into the peak (v peak is the product the per-evaluation
            // upsampling forms).
            SigmoidSpectrum::Constant(v) => BinSpectrum {
                peak: v * peak,
                hue: CONSTANT_ONE,
            },
        }
    }

    /// The spectrum at four wavelengths: exactly `spectrum_of` of the bin's triple.
    #[inline]
    pub fn at(&self, lambdas: &Wavelengths) -> Spectrum {
        if !(self.peak > 0.0) {
            return Spectrum::ZERO;
        }
        let s = SigmoidSpectrum::Sigmoid(self.hue.map(|x| x as f64));
        let mut out = [0f32; LANES];
        for (o, &l) in out.iter_mut().zip(lambdas.0.iter()) {
            *o = s.at(l) * self.peak;
        }
        Spectrum(out)
    }

    /// The same spectrum fitted at this evaluation, from the bin's triple: the reference the
    /// stored spectra are checked against, and what [`Bins::Fresh`] reads.
    pub fn fresh(v: [f64; 3], lambdas: &Wavelengths) -> Spectrum {
        spectrum_of(&EvalContext::spectral(*lambdas), rgb_of(v))
    }
}

/// A table's bin spectra, fitted on first use (see the module page). Clones share the
/// fitted spectra; equality and `Debug` ignore them (they are a function of the table).
#[derive(Clone, Default)]
pub struct SpectralBins(OnceLock<Arc<[BinSpectrum]>>);

impl std::fmt::Debug for SpectralBins {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("SpectralBins")
    }
}

impl PartialEq for SpectralBins {
    fn eq(&self, _: &SpectralBins) -> bool {
        true
    }
}

impl SpectralBins {
    /// The spectra of bins `0..n`, bin `i` fitted from `rgb(i)` (None: unmeasured) on the
    /// first call.
    pub fn get_or_fit(&self, n: usize, rgb: impl Fn(usize) -> Option<[f64; 3]>) -> &[BinSpectrum] {
        self.0.get_or_init(|| {
            (0..n)
                .map(|i| rgb(i).map_or(BinSpectrum::UNMEASURED, BinSpectrum::of))
                .collect()
        })
    }

    /// Whether the spectra are fitted (a render in spectral mode has evaluated the table).
    pub fn is_fitted(&self) -> bool {
        self.0.get().is_some()
    }
}

/// Where a spectral evaluation reads a bin's spectrum: the stored fits, or (the reference)
/// a fit of the bin's triple at every evaluation, which the stored ones equal bit for bit.
#[derive(Clone, Copy)]
pub enum Bins<'a> {
    Stored(&'a [BinSpectrum]),
    Fresh,
}

/// A weighted sum of bin spectra, in f64 like the RGB lookups' sums.
#[derive(Clone, Copy, Default)]
pub struct SpectralSum(pub [f64; LANES]);

impl SpectralSum {
    #[inline]
    pub fn add(&mut self, w: f64, s: Spectrum) {
        for (a, &v) in self.0.iter_mut().zip(s.0.iter()) {
            *a += w * v as f64;
        }
    }
}
