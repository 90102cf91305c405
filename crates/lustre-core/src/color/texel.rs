//! Spectral texels: a texture's colours as sigmoid spectra (Jakob and Hanika 2019), made
//! once per texel, and the filtered blend of several of them that one lookup returns.
//!
//! In spectral mode an image's every texel, on every mip level, holds the coefficients of
//! its colour's upsampled spectrum ([`TexelCoeffs`], from [`super::rgb_table`] when the
//! pyramid's spectral form is built). A bilinear or trilinear lookup returns the taps'
//! coefficients with the filter's weights ([`SpectralBlend`]); the model evaluates each
//! tap's spectrum at the path's wavelengths and sums them with those weights. That is the
//! linear filter applied to the upsampled spectra themselves, which is what a renderer
//! that stored a spectrum per texel would compute: no fit and no table lookup at a
//! shading point.
//!
//! Blends follow the RGB lookups' `a + t (b - a)` rule: blending a blend with an equal one
//! gives it back unchanged, so a uniform texture's blend is its one texel's spectrum with
//! weight 1, and it evaluates to the constant colour's spectrum bit for bit.
//!
//! What one flat blend cannot hold, a [`TexelSpectrum`] holds as a small tree of blends: the
//! product of two colours (an image times a coloured factor), the mix of two blends whose
//! union outgrows [`BLEND_TERMS`], and a clamp narrower than a reflectance's [0, 1]. Every
//! node is evaluated from the stored coefficients at the path's wavelengths, so no texture
//! value reads the coefficient table at a shading point, whatever its tree.

use super::upsample::SigmoidSpectrum;
use crate::spectrum::{Spectrum, Wavelengths, LANES};
use std::sync::Arc;

/// One texel's spectrum: the constant of a grey, or the sigmoid polynomial's coefficients
/// (f32: the table stores f32, so nothing is lost).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TexelCoeffs {
    Flat(f32),
    Sigmoid([f32; 3]),
}

impl TexelCoeffs {
    /// The spectrum of a linear sRGB reflectance (channels clamped to [0, 1]), from the
    /// coefficient table: the same spectrum [`super::upsample::reflectance`] gives.
    pub fn of_rgb(rgb: [f32; 3]) -> TexelCoeffs {
        TexelCoeffs::from(super::upsample::reflectance_spectrum(rgb))
    }

    /// The value at `l` nm: the same arithmetic as [`SigmoidSpectrum::at`].
    #[inline]
    pub fn at(&self, l: f32) -> f32 {
        SigmoidSpectrum::from(*self).at(l)
    }
}

impl From<SigmoidSpectrum> for TexelCoeffs {
    fn from(s: SigmoidSpectrum) -> TexelCoeffs {
        match s {
            SigmoidSpectrum::Constant(v) => TexelCoeffs::Flat(v),
            SigmoidSpectrum::Sigmoid(c) => TexelCoeffs::Sigmoid(c.map(|v| v as f32)),
        }
    }
}

impl From<TexelCoeffs> for SigmoidSpectrum {
    #[inline]
    fn from(t: TexelCoeffs) -> SigmoidSpectrum {
        match t {
            TexelCoeffs::Flat(v) => SigmoidSpectrum::Constant(v),
            TexelCoeffs::Sigmoid(c) => SigmoidSpectrum::Sigmoid(c.map(|v| v as f64)),
        }
    }
}

/// The most texel spectra one flat blend holds: the eight taps of a trilinear lookup and
/// four more (a trilinear image mixed with a constant or a checker's other colour, say). A
/// larger union is a [`TexelSpectrum::Mix`] of two blends.
pub const BLEND_TERMS: usize = 12;

/// A weighted sum of texel spectra.
#[derive(Clone, Copy, Debug)]
pub struct SpectralBlend {
    len: u8,
    weight: [f32; BLEND_TERMS],
    coeffs: [TexelCoeffs; BLEND_TERMS],
}

/// Blends are equal when their terms are, in order (the slots past `len` are no part of
/// the value).
impl PartialEq for SpectralBlend {
    fn eq(&self, other: &SpectralBlend) -> bool {
        self.len == other.len && self.terms().eq(other.terms())
    }
}

impl SpectralBlend {
    /// One spectrum with weight 1.
    pub fn single(c: TexelCoeffs) -> SpectralBlend {
        let mut b = SpectralBlend {
            len: 1,
            weight: [0.0; BLEND_TERMS],
            coeffs: [TexelCoeffs::Flat(0.0); BLEND_TERMS],
        };
        b.weight[0] = 1.0;
        b.coeffs[0] = c;
        b
    }

    pub fn terms(&self) -> impl Iterator<Item = (f32, TexelCoeffs)> + '_ {
        (0..self.len as usize).map(|i| (self.weight[i], self.coeffs[i]))
    }

    /// `a + t (b - a)`: `a` itself when the two are equal or t = 0, `b` when t = 1, else
    /// the union of their terms (equal spectra merged) with weights (1 - t) and t. `None`
    /// when the union has more than [`BLEND_TERMS`] spectra ([`TexelSpectrum::lerp`] then
    /// keeps the two as a mix).
    pub fn lerp(a: &SpectralBlend, b: &SpectralBlend, t: f64) -> Option<SpectralBlend> {
        if a == b || t == 0.0 {
            return Some(*a);
        }
        if t == 1.0 {
            return Some(*b);
        }
        let mut out = SpectralBlend { len: 0, ..*a };
        let (wa, wb) = ((1.0 - t) as f32, t as f32);
        for (w, c) in a
            .terms()
            .map(|(w, c)| (w * wa, c))
            .chain(b.terms().map(|(w, c)| (w * wb, c)))
        {
            out.add(w, c)?;
        }
        Some(out)
    }

    /// The blend times a grey factor `k` (the weights scaled; `k` = 1 gives it back).
    pub fn scaled(&self, k: f32) -> SpectralBlend {
        if k == 1.0 {
            return *self;
        }
        let mut out = *self;
        for w in &mut out.weight[..self.len as usize] {
            *w *= k;
        }
        out
    }

    /// The single grey this blend is, if it is one.
    pub fn as_flat(&self) -> Option<f32> {
        match (self.len, self.coeffs[0]) {
            (1, TexelCoeffs::Flat(v)) => Some(self.weight[0] * v),
            _ => None,
        }
    }

    fn add(&mut self, w: f32, c: TexelCoeffs) -> Option<()> {
        let n = self.len as usize;
        if let Some(i) = self.coeffs[..n].iter().position(|k| *k == c) {
            self.weight[i] += w;
            return Some(());
        }
        if n == BLEND_TERMS {
            return None;
        }
        self.weight[n] = w;
        self.coeffs[n] = c;
        self.len += 1;
        Some(())
    }

    /// The blend at four wavelengths.
    #[inline]
    pub fn at(&self, lambdas: &Wavelengths) -> Spectrum {
        let mut out = [0f32; LANES];
        for (w, c) in self.terms() {
            for (o, &l) in out.iter_mut().zip(lambdas.0.iter()) {
                *o += w * c.at(l);
            }
        }
        Spectrum(out)
    }
}

/// A textured colour's spectrum: one flat blend of texel spectra (every lookup of an image,
/// a pattern or a mix of constants), or the product, mix or clamp of such spectra where one
/// blend cannot hold the result. Compared by value.
///
/// The flat blend, what nearly every lookup returns, is held inline (a lookup allocates
/// nothing); the rarer tree nodes behind an `Arc`.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq)]
pub enum TexelSpectrum {
    Blend(SpectralBlend),
    /// The lane-wise product of two spectra.
    Product(Arc<(TexelSpectrum, TexelSpectrum)>),
    /// `(1 - t) a + t b`, lane-wise, with the blends' f32 weights `(1 - t)` and `t`.
    Mix(Arc<(TexelSpectrum, TexelSpectrum)>, f64),
    /// The spectrum clamped to [min, max] at every wavelength.
    Clamp(Arc<TexelSpectrum>, f64, f64),
}

impl From<SpectralBlend> for TexelSpectrum {
    fn from(b: SpectralBlend) -> TexelSpectrum {
        TexelSpectrum::Blend(b)
    }
}

impl TexelSpectrum {
    /// The flat blend this spectrum is, if it is one.
    pub fn blend(&self) -> Option<&SpectralBlend> {
        match self {
            TexelSpectrum::Blend(b) => Some(b),
            _ => None,
        }
    }

    /// `a + t (b - a)`: one flat blend where [`SpectralBlend::lerp`] holds the union,
    /// else a [`TexelSpectrum::Mix`] node (with the same shortcuts: `a` for equal inputs or
    /// t = 0, `b` for t = 1).
    pub fn lerp(a: TexelSpectrum, b: TexelSpectrum, t: f64) -> TexelSpectrum {
        if a == b || t == 0.0 {
            return a;
        }
        if t == 1.0 {
            return b;
        }
        if let (TexelSpectrum::Blend(x), TexelSpectrum::Blend(y)) = (&a, &b) {
            if let Some(m) = SpectralBlend::lerp(x, y, t) {
                return TexelSpectrum::Blend(m);
            }
        }
        TexelSpectrum::Mix(Arc::new((a, b)), t)
    }

    /// The product of two spectra: a grey factor scales the other's weights (one flat
    /// blend, as [`SpectralBlend::scaled`]); two colours make a [`TexelSpectrum::Product`].
    pub fn product(a: TexelSpectrum, b: TexelSpectrum) -> TexelSpectrum {
        let flat = |s: &TexelSpectrum| s.blend().and_then(SpectralBlend::as_flat);
        match (&a, &b, flat(&a), flat(&b)) {
            (TexelSpectrum::Blend(x), _, _, Some(k)) => TexelSpectrum::Blend(x.scaled(k)),
            (_, TexelSpectrum::Blend(y), Some(k), None) => TexelSpectrum::Blend(y.scaled(k)),
            _ => TexelSpectrum::Product(Arc::new((a, b))),
        }
    }

    /// The spectrum at four wavelengths.
    pub fn at(&self, lambdas: &Wavelengths) -> Spectrum {
        match self {
            TexelSpectrum::Blend(b) => b.at(lambdas),
            TexelSpectrum::Product(ab) => ab.0.at(lambdas) * ab.1.at(lambdas),
            TexelSpectrum::Mix(ab, t) => {
                let (wa, wb) = ((1.0 - t) as f32, *t as f32);
                let (x, y) = (ab.0.at(lambdas), ab.1.at(lambdas));
                Spectrum(std::array::from_fn(|i| wa * x.0[i] + wb * y.0[i]))
            }
            TexelSpectrum::Clamp(s, lo, hi) => {
                let (lo, hi) = (*lo as f32, *hi as f32);
                s.at(lambdas).map(|v| v.max(lo).min(hi))
            }
        }
    }
}

/// A textured colour at one shading point: its RGB value (what RGB mode and RGB-only
/// readers see) and its spectrum (what spectral mode evaluates).
#[derive(Clone, Debug, PartialEq)]
pub struct TexelColor {
    pub rgb: [f64; 3],
    pub spectrum: TexelSpectrum,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blending_equal_spectra_gives_them_back_exactly() {
        let a = SpectralBlend::single(TexelCoeffs::Sigmoid([1.5, -2.0, 0.25]));
        for t in [0.0, 0.3, 1.0, 1.7] {
            assert_eq!(SpectralBlend::lerp(&a, &a, t), Some(a));
        }
        let w = Wavelengths([400.0, 500.0, 600.0, 700.0]);
        let s = a.at(&w);
        for i in 0..LANES {
            assert_eq!(s[i], TexelCoeffs::Sigmoid([1.5, -2.0, 0.25]).at(w.0[i]));
        }
    }

    #[test]
    fn a_blend_is_the_weighted_sum_of_its_spectra() {
        let (p, q) = (
            TexelCoeffs::Sigmoid([3.0, -1.0, -0.5]),
            TexelCoeffs::Flat(0.25),
        );
        let b = SpectralBlend::lerp(&SpectralBlend::single(p), &SpectralBlend::single(q), 0.25)
            .unwrap();
        let w = Wavelengths([380.0, 480.0, 580.0, 680.0]);
        let s = b.at(&w);
        for i in 0..LANES {
            let want = 0.75 * p.at(w.0[i]) + 0.25 * q.at(w.0[i]);
            assert!((s[i] - want).abs() < 1e-6, "{} vs {want}", s[i]);
        }
        // One more distinct spectrum than a blend holds does not fit; repeated ones merge.
        let mut acc = SpectralBlend::single(TexelCoeffs::Flat(0.0));
        for k in 1..BLEND_TERMS {
            let next = SpectralBlend::single(TexelCoeffs::Flat(k as f32 / 100.0));
            acc = SpectralBlend::lerp(&acc, &next, 0.5).unwrap();
            acc = SpectralBlend::lerp(&acc, &next, 0.5).unwrap();
        }
        assert_eq!(acc.terms().count(), BLEND_TERMS);
        let extra = SpectralBlend::single(TexelCoeffs::Flat(0.99));
        assert_eq!(SpectralBlend::lerp(&acc, &extra, 0.5), None);
        // The spectrum that does not fit one blend is the mix of the two, exactly.
        let mixed = TexelSpectrum::lerp(acc.into(), extra.into(), 0.25);
        assert!(matches!(mixed, TexelSpectrum::Mix(..)));
        let s = mixed.at(&w);
        let (x, y) = (acc.at(&w), extra.at(&w));
        for i in 0..LANES {
            assert_eq!(s[i], 0.75 * x[i] + 0.25 * y[i]);
        }
    }

    #[test]
    fn a_product_of_two_colours_is_the_product_of_their_spectra() {
        let (p, q) = (
            SpectralBlend::single(TexelCoeffs::Sigmoid([3.0, -1.0, -0.5])),
            SpectralBlend::lerp(
                &SpectralBlend::single(TexelCoeffs::Sigmoid([-2.0, 1.5, 0.25])),
                &SpectralBlend::single(TexelCoeffs::Flat(0.5)),
                0.4,
            )
            .unwrap(),
        );
        let w = Wavelengths([390.0, 470.0, 590.0, 710.0]);
        let prod = TexelSpectrum::product(p.into(), q.into());
        assert!(matches!(prod, TexelSpectrum::Product(_)));
        assert_eq!(prod.at(&w), p.at(&w) * q.at(&w));
        // A grey factor scales the weights and stays one blend.
        let grey = SpectralBlend::single(TexelCoeffs::Flat(0.5));
        assert_eq!(
            TexelSpectrum::product(p.into(), grey.into()),
            TexelSpectrum::Blend(p.scaled(0.5))
        );
        // A clamp holds the spectrum inside its bounds at every wavelength.
        let c = TexelSpectrum::Clamp(Arc::new(prod.clone()), 0.1, 0.2).at(&w);
        for i in 0..LANES {
            assert_eq!(c[i], prod.at(&w)[i].clamp(0.1, 0.2));
        }
    }
}
