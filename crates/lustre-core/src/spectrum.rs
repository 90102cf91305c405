//! Spectra: one type for both colour modes.
//!
//! A [`Spectrum`] holds four lanes. In RGB mode the lanes are linear sRGB red, green, blue
//! (the fourth lane is carried but unused); in spectral mode they are the values at the four
//! wavelengths of the [`Wavelengths`] in the evaluation context. Models are written once
//! against lanes and read the context when they need to know what a lane means (a measured
//! complex index of refraction, a wavelength-dependent roughness term).

use std::ops::{Add, AddAssign, Div, Index, IndexMut, Mul, MulAssign, Sub};
use std::sync::Arc;

pub use crate::color::fitted::FittedRgb;

pub const LANES: usize = 4;

#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Spectrum(pub [f32; LANES]);

impl Spectrum {
    pub const ZERO: Spectrum = Spectrum([0.0; LANES]);
    pub const ONE: Spectrum = Spectrum([1.0; LANES]);

    #[inline]
    pub const fn splat(v: f32) -> Spectrum {
        Spectrum([v; LANES])
    }

    /// An RGB triple (RGB mode lanes); the fourth lane is zero.
    #[inline]
    pub const fn rgb(r: f32, g: f32, b: f32) -> Spectrum {
        Spectrum([r, g, b, 0.0])
    }

    #[inline]
    pub fn map(self, f: impl Fn(f32) -> f32) -> Spectrum {
        Spectrum(self.0.map(f))
    }

    #[inline]
    pub fn zip(self, o: Spectrum, f: impl Fn(f32, f32) -> f32) -> Spectrum {
        let mut r = [0.0; LANES];
        for (i, r) in r.iter_mut().enumerate() {
            *r = f(self.0[i], o.0[i]);
        }
        Spectrum(r)
    }

    pub fn max_value(self) -> f32 {
        self.0.iter().copied().fold(f32::MIN, f32::max)
    }

    pub fn min_value(self) -> f32 {
        self.0.iter().copied().fold(f32::MAX, f32::min)
    }

    pub fn is_black(self) -> bool {
        self.0.iter().all(|&v| v == 0.0)
    }

    pub fn is_finite(self) -> bool {
        self.0.iter().all(|v| v.is_finite())
    }

    /// Replace NaN and infinities by zero and negative values by zero: the last guard before
    /// a value reaches the film, so that a model's numerical accident never becomes a NaN pixel.
    pub fn sanitized(self) -> Spectrum {
        self.map(|v| if v.is_finite() && v > 0.0 { v } else { 0.0 })
    }

    /// Average over the lanes that carry data in the given mode.
    pub fn average(self, mode: ColorMode) -> f32 {
        match mode {
            ColorMode::Rgb => (self.0[0] + self.0[1] + self.0[2]) / 3.0,
            ColorMode::Spectral => self.0.iter().sum::<f32>() / LANES as f32,
        }
    }

    pub fn sqrt(self) -> Spectrum {
        self.map(f32::sqrt)
    }

    pub fn exp(self) -> Spectrum {
        self.map(f32::exp)
    }

    pub fn clamp(self, lo: f32, hi: f32) -> Spectrum {
        self.map(|v| v.clamp(lo, hi))
    }
}

impl From<[f32; 3]> for Spectrum {
    fn from(c: [f32; 3]) -> Self {
        Spectrum::rgb(c[0], c[1], c[2])
    }
}

impl Index<usize> for Spectrum {
    type Output = f32;
    fn index(&self, i: usize) -> &f32 {
        &self.0[i]
    }
}

impl IndexMut<usize> for Spectrum {
    fn index_mut(&mut self, i: usize) -> &mut f32 {
        &mut self.0[i]
    }
}

macro_rules! lanewise {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for Spectrum {
            type Output = Spectrum;
            #[inline]
            fn $f(self, o: Spectrum) -> Spectrum {
                Spectrum([self.0[0] $op o.0[0], self.0[1] $op o.0[1], self.0[2] $op o.0[2], self.0[3] $op o.0[3]])
            }
        }
        impl $tr<f32> for Spectrum {
            type Output = Spectrum;
            #[inline]
            fn $f(self, o: f32) -> Spectrum {
                Spectrum([self.0[0] $op o, self.0[1] $op o, self.0[2] $op o, self.0[3] $op o])
            }
        }
    };
}
lanewise!(Add, add, +);
lanewise!(Sub, sub, -);
lanewise!(Mul, mul, *);
lanewise!(Div, div, /);

impl Mul<Spectrum> for f32 {
    type Output = Spectrum;
    #[inline]
    fn mul(self, s: Spectrum) -> Spectrum {
        s * self
    }
}

impl AddAssign for Spectrum {
    #[inline]
    fn add_assign(&mut self, o: Spectrum) {
        *self = *self + o;
    }
}

impl MulAssign<f32> for Spectrum {
    #[inline]
    fn mul_assign(&mut self, o: f32) {
        *self = *self * o;
    }
}

impl MulAssign for Spectrum {
    #[inline]
    fn mul_assign(&mut self, o: Spectrum) {
        *self = *self * o;
    }
}

/// Which meaning the lanes of a [`Spectrum`] have.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ColorMode {
    /// Lanes are linear sRGB (Rec. 709 primaries, D65 white): the fast path.
    #[default]
    Rgb,
    /// Lanes are samples at the context's wavelengths.
    Spectral,
}

/// The four wavelengths (nm) the lanes stand for.
///
/// In RGB mode these are representative wavelengths for the red, green and blue lanes, used
/// only by models whose physics needs a wavelength (measured n + ik, HTSG's g). The values
/// are the peaks of the sRGB primaries' dominant wavelengths as commonly quoted for such
/// use (e.g. by the reference implementations of wave-optics BRDFs): 630, 532, 465 nm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wavelengths(pub [f32; LANES]);

impl Wavelengths {
    pub const RGB_REPRESENTATIVE: Wavelengths = Wavelengths([630.0, 532.0, 465.0, 550.0]);
}

/// A colour given by the user as linear sRGB, to be read in the current mode.
///
/// In RGB mode it is the triple itself; in spectral mode it is an upsampled reflectance
/// spectrum evaluated at the context's wavelengths (see the colour-science module).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rgb(pub [f32; 3]);

impl Rgb {
    pub const WHITE: Rgb = Rgb([1.0, 1.0, 1.0]);
    pub const BLACK: Rgb = Rgb([0.0, 0.0, 0.0]);

    pub fn to_spectrum(self) -> Spectrum {
        Spectrum::from(self.0)
    }

    /// Relative luminance (Rec. 709 weights) of the linear triple.
    pub fn luminance(self) -> f32 {
        0.2126 * self.0[0] + 0.7152 * self.0[1] + 0.0722 * self.0[2]
    }
}

/// Relative luminance of an RGB-mode spectrum.
pub fn luminance(s: Spectrum) -> f32 {
    0.2126 * s[0] + 0.7152 * s[1] + 0.0722 * s[2]
}

/// A colour as the user gave it: an RGB triple, or a sampled spectrum.
///
/// The same value is read in one of two roles, which fix what its numbers mean:
///
/// - **as a reflectance** ([`crate::brdf::EvalContext::reflectance`]): an RGB triple is the
///   colour itself in RGB mode and its upsampled spectrum in spectral mode; a spectrum is its
///   values (times its `scale`) in spectral mode and, in RGB mode, its projection: the linear
///   sRGB of the spectrum seen under D65, normalised by Y(D65), so that the constant 1 is
///   (1, 1, 1).
/// - **as a light colour** ([`crate::brdf::EvalContext::light`]): an RGB triple is the colour
///   in RGB mode and scale x upsampled x D65 in spectral mode, (1, 1, 1) being exactly D65; a
///   spectrum is first normalised to unit luminance (Y = 1, the luminance of RGB white, so
///   that D65 of any scale becomes exactly the D65 of RGB white), then multiplied by its
///   `scale`; in RGB mode it is the linear sRGB of that normalised spectrum, so D65 is
///   (1, 1, 1). The light's intensity or radiance multiplies either.
///
/// Both projections are computed once when the spectrum is made (1 nm integration) and
/// cached, so RGB mode costs nothing extra.
#[derive(Clone, Debug, PartialEq)]
pub enum Color {
    /// An RGB triple with its spectra, fitted when the colour was read
    /// ([`crate::color::fitted`]).
    Rgb(FittedRgb),
    Spectral(SpectralColor),
    /// A textured colour at one shading point: its RGB value and the filtered blend of its
    /// texels' spectra (see [`crate::color::texel`]). It reads as its RGB value in RGB mode
    /// and as the blend in spectral mode, in both roles.
    Texel(Arc<crate::color::texel::TexelColor>),
}

impl Color {
    pub const WHITE: Color = Color::Rgb(FittedRgb::WHITE);
    pub const BLACK: Color = Color::Rgb(FittedRgb::BLACK);

    /// The colour as RGB when it is a reflectance: the triple, or the spectrum's projection.
    pub fn reflectance_rgb(&self) -> Rgb {
        match self {
            Color::Rgb(c) => c.rgb(),
            Color::Spectral(s) => s.reflectance_rgb(),
            Color::Texel(t) => Rgb(t.rgb.map(|v| v as f32)),
        }
    }

    /// The colour as RGB when it is a light's: the triple, or the normalised spectrum's
    /// projection (D65 -> (1, 1, 1), times the spectrum's scale).
    pub fn light_rgb(&self) -> Rgb {
        match self {
            Color::Rgb(c) => c.rgb(),
            Color::Spectral(s) => s.light_rgb(),
            Color::Texel(t) => Rgb(t.rgb.map(|v| v as f32)),
        }
    }

    pub fn is_spectral(&self) -> bool {
        matches!(self, Color::Spectral(_))
    }

    /// For messages: `[r, g, b]` or the spectrum's label.
    pub fn describe(&self) -> String {
        match self {
            Color::Rgb(c) => {
                let c = c.rgb();
                format!("[{}, {}, {}]", c.0[0], c.0[1], c.0[2])
            }
            Color::Spectral(s) => s.label().to_string(),
            Color::Texel(t) => format!("[{}, {}, {}] (textured)", t.rgb[0], t.rgb[1], t.rgb[2]),
        }
    }
}

/// The colour with its spectra fitted (see [`FittedRgb::new`]).
impl From<Rgb> for Color {
    fn from(c: Rgb) -> Color {
        Color::Rgb(FittedRgb::new(c))
    }
}

impl From<SpectralColor> for Color {
    fn from(s: SpectralColor) -> Color {
        Color::Spectral(s)
    }
}

/// A tabulated spectrum with its cached RGB projections: cheap to clone (shared), compared by
/// value.
///
/// Between samples the values are interpolated linearly in wavelength; outside the table the
/// end values are held (a paint measured from 400 to 700 nm keeps its 400 nm value below 400
/// nm). `scale` multiplies the values in both roles (see [`Color`]).
#[derive(Clone)]
pub struct SpectralColor(Arc<SpectralData>);

#[derive(Debug, PartialEq)]
struct SpectralData {
    label: String,
    table: crate::color::Tabulated,
    /// The table at 1 nm over 360-830 nm when every sample lies on a whole nanometre: then
    /// linear interpolation between 1 nm steps *is* the table's interpolation, and a lookup
    /// is one index instead of a search.
    dense: Option<crate::color::DenseSpectrum>,
    scale: f32,
    reflectance_rgb: Rgb,
    /// scale / Y(table): the factor that gives the spectrum unit luminance as a light.
    light_factor: f32,
    light_rgb: Rgb,
}

impl SpectralColor {
    /// A spectrum from checked samples (see [`crate::color::check_samples`]); `label` names
    /// it in messages (`"illuminant D65"`, `"spectra.csv column red"`). A spectrum with no
    /// luminance (zero over the visible range) is a black light.
    pub fn new(
        label: impl Into<String>,
        table: crate::color::Tabulated,
        scale: f32,
    ) -> Result<SpectralColor, String> {
        crate::color::check_samples(&table.lambda, &table.value, |i| format!("sample {}", i + 1))?;
        if !(scale.is_finite() && scale >= 0.0) {
            return Err(format!("scale {scale} must be a finite number >= 0"));
        }
        let table = crate::color::Tabulated::new(table.lambda, table.value, true);
        let refl = crate::color::reflectance_to_srgb(|l| (scale * table.at(l)) as f64);
        let y = crate::color::emission_luminance(|l| table.at(l) as f64);
        let light_factor = if y > 0.0 && y.is_finite() {
            (scale as f64 / y) as f32
        } else {
            0.0
        };
        let light = crate::color::emission_to_srgb(|l| (light_factor * table.at(l)) as f64);
        let dense = table
            .lambda
            .iter()
            .all(|l| l.fract() == 0.0)
            .then(|| crate::color::DenseSpectrum::from_fn(|l| table.at(l)));
        let to_rgb = |c: [f64; 3]| Rgb(c.map(|v| v as f32));
        Ok(SpectralColor(Arc::new(SpectralData {
            label: label.into(),
            table,
            dense,
            scale,
            reflectance_rgb: to_rgb(refl),
            light_factor,
            light_rgb: to_rgb(light),
        })))
    }

    pub fn label(&self) -> &str {
        &self.0.label
    }

    /// The samples as given (before `scale`).
    pub fn table(&self) -> &crate::color::Tabulated {
        &self.0.table
    }

    pub fn scale(&self) -> f32 {
        self.0.scale
    }

    /// The table's value at `l` nm (linear between samples, end values held).
    #[inline]
    fn value(&self, l: f32) -> f32 {
        match &self.0.dense {
            Some(d) if (crate::color::LAMBDA_MIN..=crate::color::LAMBDA_MAX).contains(&l) => {
                d.at(l)
            }
            _ => self.0.table.at(l),
        }
    }

    /// The value as a reflectance at `l` nm: scale x the interpolated table.
    #[inline]
    pub fn reflectance(&self, l: f32) -> f32 {
        self.0.scale * self.value(l)
    }

    /// The value as a light at `l` nm: normalised to unit luminance, times scale, in the
    /// units of [`crate::color::upsample::illuminant`] (where D65 is its CIE table).
    #[inline]
    pub fn light(&self, l: f32) -> f32 {
        self.0.light_factor * self.value(l)
    }

    pub fn reflectance_at(&self, lambdas: &Wavelengths) -> Spectrum {
        Spectrum(lambdas.0.map(|l| self.reflectance(l)))
    }

    pub fn light_at(&self, lambdas: &Wavelengths) -> Spectrum {
        Spectrum(lambdas.0.map(|l| self.light(l)))
    }

    /// Linear sRGB of the spectrum as a reflectance under D65 (the constant 1 -> (1, 1, 1)).
    pub fn reflectance_rgb(&self) -> Rgb {
        self.0.reflectance_rgb
    }

    /// Linear sRGB of the spectrum as a light, normalised to luminance `scale`.
    pub fn light_rgb(&self) -> Rgb {
        self.0.light_rgb
    }

    /// The largest sample (wavelength nm, scaled value).
    pub fn max_sample(&self) -> (f32, f32) {
        let t = &self.0.table;
        let i = (0..t.value.len())
            .max_by(|&a, &b| t.value[a].total_cmp(&t.value[b]))
            .unwrap_or(0);
        (t.lambda[i], t.value[i] * self.0.scale)
    }

    /// The smallest sample (wavelength nm, scaled value).
    pub fn min_sample(&self) -> (f32, f32) {
        let t = &self.0.table;
        let i = (0..t.value.len())
            .min_by(|&a, &b| t.value[a].total_cmp(&t.value[b]))
            .unwrap_or(0);
        (t.lambda[i], t.value[i] * self.0.scale)
    }
}

impl PartialEq for SpectralColor {
    fn eq(&self, o: &SpectralColor) -> bool {
        Arc::ptr_eq(&self.0, &o.0) || *self.0 == *o.0
    }
}

impl std::fmt::Debug for SpectralColor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SpectralColor")
            .field("label", &self.0.label)
            .field("samples", &self.0.table.lambda.len())
            .field("scale", &self.0.scale)
            .field("reflectance_rgb", &self.0.reflectance_rgb.0)
            .field("light_rgb", &self.0.light_rgb.0)
            .finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::color::{self, Tabulated};

    fn spectral(lambda: &[f32], value: &[f32], scale: f32) -> SpectralColor {
        SpectralColor::new(
            "test",
            Tabulated::new(lambda.to_vec(), value.to_vec(), false),
            scale,
        )
        .unwrap()
    }

    #[test]
    fn a_flat_reflectance_projects_to_its_grey() {
        let s = spectral(&[300.0, 900.0], &[0.5, 0.5], 1.0);
        for c in s.reflectance_rgb().0 {
            assert!((c - 0.5).abs() < 1e-5, "{:?}", s.reflectance_rgb());
        }
        let s = spectral(&[300.0, 900.0], &[0.5, 0.5], 1.5);
        assert!(
            (s.reflectance_rgb().0[1] - 0.75).abs() < 1e-5,
            "scale multiplies"
        );
    }

    #[test]
    fn a_reflectance_projection_is_its_colour_under_d65() {
        // A step at 600 nm: red and a little green, no blue; equal to the direct integral.
        let s = spectral(&[599.0, 601.0], &[0.0, 0.9], 1.0);
        let rgb = s.reflectance_rgb().0;
        let direct = color::reflectance_to_srgb(|l| if l < 600.0 { 0.0 } else { 0.9 });
        for k in 0..3 {
            assert!(
                (rgb[k] as f64 - direct[k]).abs() < 0.01,
                "{rgb:?} vs {direct:?}"
            );
        }
        assert!(rgb[0] > 0.5 && rgb[2] < 0.05, "{rgb:?}");
    }

    #[test]
    fn light_spectra_have_unit_luminance_times_scale() {
        // The projection's luminance is the scale, in RGB mode and in spectral mode (the
        // latter integrated from 64 fixed wavelengths with their weights, within 0.1%).
        for (t, scale) in [
            (color::blackbody_table(3200.0), 1.0f32),
            (color::named_illuminant("A").unwrap(), 2.5),
        ] {
            let s = SpectralColor::new("l", t, scale).unwrap();
            let y = s.light_rgb().luminance();
            assert!((y - scale).abs() < 1e-3 * scale, "RGB-mode luminance {y}");
            let q = color::FixedWavelengths::stratified(16);
            let rgb = Rgb(q.to_rgb(q.groups().iter().map(|w| s.light_at(w))));
            let lum = rgb.luminance();
            assert!(
                (lum - scale).abs() < 1e-3 * scale,
                "spectral luminance {lum}"
            );
            for k in 0..3 {
                assert!(
                    (rgb.0[k] - s.light_rgb().0[k]).abs() < 2e-3 * scale,
                    "{rgb:?} vs {:?}",
                    s.light_rgb()
                );
            }
        }
    }

    #[test]
    fn warm_blackbodies_are_red_and_d65_is_white() {
        let warm = SpectralColor::new("2700 K", color::blackbody_table(2700.0), 1.0).unwrap();
        let c = warm.light_rgb().0;
        assert!(c[0] > c[1] && c[1] > c[2], "{c:?}");
        let d65 = SpectralColor::new("D65", color::named_illuminant("D65").unwrap(), 1.0).unwrap();
        for v in d65.light_rgb().0 {
            assert!((v - 1.0).abs() < 1e-5, "{:?}", d65.light_rgb());
        }
        // And it is the very spectrum RGB white becomes in spectral mode.
        let w = Wavelengths([380.0, 455.5, 560.0, 802.0]);
        let white = color::upsample::illuminant(Rgb::WHITE, &w);
        let table = d65.light_at(&w);
        for k in 0..4 {
            assert!(
                (white[k] - table[k]).abs() < 1e-4 * white[k],
                "{white:?} vs {table:?}"
            );
        }
    }

    #[test]
    fn bad_samples_are_refused() {
        let t = |l: &[f32], v: &[f32]| {
            SpectralColor::new("t", Tabulated::new(l.to_vec(), v.to_vec(), true), 1.0)
        };
        assert!(t(&[400.0, 400.0], &[1.0, 1.0])
            .unwrap_err()
            .contains("must increase"));
        assert!(t(&[400.0, 500.0], &[1.0, -1.0])
            .unwrap_err()
            .contains("negative"));
        assert!(t(&[400.0], &[1.0]).unwrap_err().contains("at least two"));
        assert!(t(&[400.0, 500.0], &[1.0])
            .unwrap_err()
            .contains("one value per wavelength"));
        assert!(t(&[400.0, 500.0], &[1.0, f32::NAN]).is_err());
        // A black spectrum is a black light, not an error.
        let black = t(&[400.0, 500.0], &[0.0, 0.0]).unwrap();
        assert_eq!(black.light_rgb(), Rgb::BLACK);
    }

    #[test]
    fn whole_nanometre_tables_read_the_same_through_the_fast_path() {
        let t = Tabulated::new(
            vec![400.0, 404.0, 408.0, 700.0],
            vec![0.1, 0.5, 0.2, 0.9],
            true,
        );
        let fast = SpectralColor::new("fast", t.clone(), 1.0).unwrap();
        let shifted = Tabulated::new(
            vec![400.5, 404.0, 408.0, 700.0],
            vec![0.1, 0.5, 0.2, 0.9],
            true,
        );
        let exact = SpectralColor::new("search", shifted.clone(), 1.0).unwrap();
        for k in 0..4800 {
            let l = 350.0 + k as f32 * 0.1;
            assert!((fast.reflectance(l) - t.at(l)).abs() < 1e-6, "at {l}");
            assert_eq!(exact.reflectance(l), shifted.at(l), "at {l}");
        }
    }
}
