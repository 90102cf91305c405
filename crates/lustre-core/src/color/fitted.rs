//! RGB colours with their spectra fitted once: what a model, a light or a scene stores for
//! a colour given as linear sRGB.
//!
//! A [`FittedRgb`] is made where the colour is read from the scene or the model's
//! parameters (load time, or a frame's build for an animated light), and holds the triple
//! with the sigmoid-polynomial coefficients (Jakob and Hanika 2019) of both of its
//! spectral readings: as a reflectance ([`super::upsample::reflectance`]) and as a light
//! ([`super::upsample::illuminant`]). RGB mode reads the triple; spectral mode evaluates
//! the stored polynomials, so no coefficient table is read at a shading point. The
//! coefficients are exactly those the table's lookup returns, and the evaluation is the
//! same arithmetic, so a spectral image is the same, bit for bit, as one that looks the
//! colour up at every evaluation (pbrt-v4's `RGBAlbedoSpectrum` and Mitsuba's
//! `SRGBReflectanceSpectrum` likewise convert once, when the scene is built).

use super::texel::TexelCoeffs;
use super::upsample::{reflectance_spectrum, SigmoidSpectrum};
use crate::spectrum::{Rgb, Spectrum, Wavelengths, LANES};

/// A linear sRGB colour with its reflectance and illuminant spectra.
///
/// Equality and `Debug` see the triple only: the spectra are functions of it.
#[derive(Clone, Copy)]
pub struct FittedRgb {
    rgb: Rgb,
    /// The reflectance spectrum (channels clamped to [0, 1]).
    reflectance: TexelCoeffs,
    /// The light spectrum over D65 is `light_scale * light(lambda)`: pbrt-v4's
    /// `RGBIlluminantSpectrum` scale 2 max(rgb) with the reflectance of rgb / scale, a grey
    /// g as g times the constant 1, black (or a colour with no positive channel) as zero.
    light_scale: f32,
    light: TexelCoeffs,
    /// The spectra above were fitted. A colour made for an RGB-mode shading point
    /// ([`FittedRgb::rgb_mode`]) skips the fit; its spectral readings look the table up.
    fitted: bool,
}

impl std::fmt::Debug for FittedRgb {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_tuple("FittedRgb").field(&self.rgb.0).finish()
    }
}

impl PartialEq for FittedRgb {
    fn eq(&self, o: &FittedRgb) -> bool {
        self.rgb == o.rgb
    }
}

impl From<Rgb> for FittedRgb {
    fn from(c: Rgb) -> FittedRgb {
        FittedRgb::new(c)
    }
}

impl FittedRgb {
    /// White: the constant 1 as a reflectance, D65 as a light.
    pub const WHITE: FittedRgb = FittedRgb::grey_const(1.0);
    /// Black: zero in both roles.
    pub const BLACK: FittedRgb = FittedRgb {
        rgb: Rgb::BLACK,
        reflectance: TexelCoeffs::Flat(0.0),
        light_scale: 0.0,
        light: TexelCoeffs::Flat(0.0),
        fitted: true,
    };

    /// A grey in (0, 1]: what [`FittedRgb::new`] makes of it, without the table.
    const fn grey_const(v: f32) -> FittedRgb {
        FittedRgb {
            rgb: Rgb([v; 3]),
            reflectance: TexelCoeffs::Flat(v),
            light_scale: v,
            light: TexelCoeffs::Flat(1.0),
            fitted: true,
        }
    }

    /// The colour without its spectra, for a value that RGB mode alone reads: a textured
    /// colour at an RGB-mode shading point, where a fit would cost two table lookups at
    /// every point whose texel changes and nothing would ever read it. Read in spectral
    /// mode it stays correct by looking the table up at each reading.
    pub fn rgb_mode(c: Rgb) -> FittedRgb {
        FittedRgb {
            rgb: c,
            reflectance: TexelCoeffs::Flat(0.0),
            light_scale: 0.0,
            light: TexelCoeffs::Flat(0.0),
            fitted: false,
        }
    }

    /// The colour with both spectra fitted: at most two lookups of the coefficient table
    /// (none for a grey). The one place where an RGB colour becomes a spectrum.
    pub fn new(c: Rgb) -> FittedRgb {
        let m = c.0.iter().copied().fold(0f32, f32::max);
        let (light_scale, light) = if !(m > 0.0) {
            (0.0, SigmoidSpectrum::Constant(0.0))
        } else if (c.0[0] - c.0[1]).abs() < 1e-7 && (c.0[1] - c.0[2]).abs() < 1e-7 {
            (c.0[0], SigmoidSpectrum::Constant(1.0))
        } else {
            let scale = 2.0 * m;
            (scale, reflectance_spectrum(c.0.map(|v| v / scale)))
        };
        FittedRgb {
            rgb: c,
            reflectance: reflectance_spectrum(c.0).into(),
            light_scale,
            light: light.into(),
            fitted: true,
        }
    }

    /// The triple as given.
    #[inline]
    pub fn rgb(&self) -> Rgb {
        self.rgb
    }

    /// The reflectance spectrum's coefficients (a texture constant's or texel's spectrum).
    pub fn reflectance_coeffs(&self) -> TexelCoeffs {
        if self.fitted {
            self.reflectance
        } else {
            TexelCoeffs::of_rgb(self.rgb.0)
        }
    }

    /// The reflectance at four wavelengths: [`super::upsample::reflectance`] of the triple.
    #[inline]
    pub fn reflectance_at(&self, lambdas: &Wavelengths) -> Spectrum {
        if !self.fitted {
            return super::upsample::reflectance(self.rgb, lambdas);
        }
        Spectrum(lambdas.0.map(|l| self.reflectance.at(l)))
    }

    /// The light over D65 at four wavelengths: [`super::upsample::illuminant_over_d65`] of
    /// the triple (exactly 1 in every lane for white).
    #[inline]
    pub fn illuminant_over_d65_at(&self, lambdas: &Wavelengths) -> Spectrum {
        if !self.fitted {
            return super::upsample::illuminant_over_d65(self.rgb, lambdas);
        }
        let mut out = [0f32; LANES];
        for (o, &l) in out.iter_mut().zip(lambdas.0.iter()) {
            *o = self.light_scale * self.light.at(l);
        }
        Spectrum(out)
    }

    /// The light at four wavelengths: [`super::upsample::illuminant`] of the triple, D65
    /// for white.
    #[inline]
    pub fn illuminant_at(&self, lambdas: &Wavelengths) -> Spectrum {
        let r = self.illuminant_over_d65_at(lambdas);
        Spectrum(std::array::from_fn(|i| r.0[i] * super::d65(lambdas.0[i])))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::color::upsample;

    /// The stored spectra are the per-evaluation conversions, bit for bit.
    #[test]
    fn fitted_spectra_are_the_table_conversions_exactly() {
        let lambdas = [
            Wavelengths([380.0, 455.5, 560.25, 700.0]),
            Wavelengths([361.0, 512.0, 640.0, 829.0]),
        ];
        let colours = [
            [0.8, 0.2, 0.1],
            [0.05, 0.6, 0.9],
            [0.5, 0.5, 0.5],
            [1.0, 1.0, 1.0],
            [0.0, 0.0, 0.0],
            [2.0, 0.5, 0.25],
            [-0.5, 0.25, 0.75],
            [3.0, 3.0, 3.0],
        ];
        for c in colours {
            let f = FittedRgb::new(Rgb(c));
            for w in &lambdas {
                let bits = |s: Spectrum| s.0.map(f32::to_bits);
                assert_eq!(
                    bits(f.reflectance_at(w)),
                    bits(upsample::reflectance(Rgb(c), w)),
                    "{c:?}"
                );
                assert_eq!(
                    bits(f.illuminant_at(w)),
                    bits(upsample::illuminant(Rgb(c), w)),
                    "{c:?}"
                );
                assert_eq!(
                    bits(f.illuminant_over_d65_at(w)),
                    bits(upsample::illuminant_over_d65(Rgb(c), w)),
                    "{c:?}"
                );
            }
        }
        for (constant, rgb) in [
            (FittedRgb::WHITE, Rgb::WHITE),
            (FittedRgb::BLACK, Rgb::BLACK),
        ] {
            let made = FittedRgb::new(rgb);
            assert_eq!(constant.reflectance, made.reflectance);
            assert_eq!(constant.light, made.light);
            assert_eq!(constant.light_scale.to_bits(), made.light_scale.to_bits());
        }
    }

    /// A colour made for RGB mode reads the triple without a fit, and its spectral readings
    /// are still the fitted colour's, bit for bit.
    #[test]
    fn an_rgb_mode_colour_skips_the_fit_and_reads_the_same_spectra() {
        let c = Rgb([0.7, 0.3, 0.2]);
        let before = crate::color::rgb_table::lookups_on_this_thread();
        let quick = FittedRgb::rgb_mode(c);
        assert_eq!(crate::color::rgb_table::lookups_on_this_thread(), before);
        assert_eq!(quick.rgb(), c);
        let full = FittedRgb::new(c);
        assert_eq!(quick, full);
        let w = Wavelengths([400.0, 500.0, 600.0, 700.0]);
        let bits = |s: Spectrum| s.0.map(f32::to_bits);
        assert_eq!(
            bits(quick.reflectance_at(&w)),
            bits(full.reflectance_at(&w))
        );
        assert_eq!(bits(quick.illuminant_at(&w)), bits(full.illuminant_at(&w)));
        assert_eq!(quick.reflectance_coeffs(), full.reflectance_coeffs());
    }

    /// Reading a fitted colour does not read the table; making one does (for a colour).
    #[test]
    fn evaluating_a_fitted_colour_reads_no_table() {
        let before = crate::color::rgb_table::lookups_on_this_thread();
        let f = FittedRgb::new(Rgb([0.7, 0.3, 0.2]));
        let made = crate::color::rgb_table::lookups_on_this_thread();
        assert_eq!(made - before, 2, "a reflectance and a light fit");
        let w = Wavelengths([400.0, 500.0, 600.0, 700.0]);
        let _ = (f.reflectance_at(&w), f.illuminant_at(&w));
        assert_eq!(crate::color::rgb_table::lookups_on_this_thread(), made);
        let _ = FittedRgb::new(Rgb([0.25; 3]));
        assert_eq!(
            crate::color::rgb_table::lookups_on_this_thread(),
            made,
            "greys"
        );
    }
}
