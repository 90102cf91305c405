//! The colour context a model is evaluated in: what the lanes of a spectrum mean, and how
//! a user's colour is read in it.

use crate::spectrum::{Color, ColorMode, FittedRgb, Spectrum, Wavelengths};

/// What the lanes of a spectrum mean while a model is evaluated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EvalContext {
    pub mode: ColorMode,
    pub lambdas: Wavelengths,
}

impl Default for EvalContext {
    fn default() -> Self {
        EvalContext::RGB
    }
}

impl EvalContext {
    pub const RGB: EvalContext = EvalContext {
        mode: ColorMode::Rgb,
        lambdas: Wavelengths::RGB_REPRESENTATIVE,
    };

    /// A user reflectance colour read in this context's mode: the RGB triple itself, or its
    /// spectrum (Jakob and Hanika 2019), fitted when the colour was made, at the context's
    /// wavelengths.
    #[inline]
    pub fn color(&self, c: &FittedRgb) -> Spectrum {
        match self.mode {
            ColorMode::Rgb => c.rgb().to_spectrum(),
            ColorMode::Spectral => c.reflectance_at(&self.lambdas),
        }
    }

    /// A light colour read in this context's mode: RGB, or scale x reflectance x D65 so that
    /// white light is D65 (see [`crate::color::upsample::illuminant`]), fitted when the
    /// colour was made.
    #[inline]
    pub fn illuminant(&self, c: &FittedRgb) -> Spectrum {
        match self.mode {
            ColorMode::Rgb => c.rgb().to_spectrum(),
            ColorMode::Spectral => c.illuminant_at(&self.lambdas),
        }
    }

    /// A user colour read as a reflectance in this context's mode: an RGB triple as
    /// [`EvalContext::color`]; a spectrum's values at the context's wavelengths in spectral
    /// mode, its cached projection (sRGB under D65) in RGB mode. See [`Color`].
    #[inline]
    pub fn reflectance(&self, c: &Color) -> Spectrum {
        match c {
            Color::Rgb(rgb) => self.color(rgb),
            Color::Spectral(s) => match self.mode {
                ColorMode::Rgb => s.reflectance_rgb().to_spectrum(),
                ColorMode::Spectral => s.reflectance_at(&self.lambdas),
            },
            Color::Texel(t) => match self.mode {
                ColorMode::Rgb => c.reflectance_rgb().to_spectrum(),
                ColorMode::Spectral => t.spectrum.at(&self.lambdas),
            },
        }
    }

    /// A user colour read as a light's (an illuminant): an RGB triple as
    /// [`EvalContext::illuminant`]; a spectrum normalised to unit luminance (times its
    /// scale) at the context's wavelengths in spectral mode, its cached projection in RGB
    /// mode, where D65 is (1, 1, 1). See [`Color`].
    ///
    /// No renderer hands this a textured colour: light and emitter colours are scene values
    /// (a triple, a grey number or a spectrum table, resolved once at load), and textures
    /// feed only reflection models' parameters. Should one arrive, it is read as an
    /// illuminant from its RGB value, fitted on every call (a coefficient-table read each).
    #[inline]
    pub fn light(&self, c: &Color) -> Spectrum {
        match c {
            Color::Rgb(rgb) => self.illuminant(rgb),
            Color::Spectral(s) => match self.mode {
                ColorMode::Rgb => s.light_rgb().to_spectrum(),
                ColorMode::Spectral => s.light_at(&self.lambdas),
            },
            Color::Texel(_) => match self.mode {
                ColorMode::Rgb => c.light_rgb().to_spectrum(),
                ColorMode::Spectral => FittedRgb::new(c.light_rgb()).illuminant_at(&self.lambdas),
            },
        }
    }

    /// The context of one spectral wavelength set.
    pub fn spectral(lambdas: Wavelengths) -> EvalContext {
        EvalContext {
            mode: ColorMode::Spectral,
            lambdas,
        }
    }
}
