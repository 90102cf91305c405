//! RGB -> spectrum upsampling (Jakob and Hanika 2019).
//!
//! W. Jakob and J. Hanika, "A Low-Dimensional Function Space for Efficient Spectral
//! Upsampling", *Computer Graphics Forum* 38(2), 2019. A reflectance is the sigmoid of a
//! quadratic polynomial in wavelength, s(lambda) = S(c0 x^2 + c1 x + c2) with
//! S(z) = 1/2 + z / (2 sqrt(1 + z^2)) (their Eq. 3-4): smooth, bounded in (0, 1), three
//! numbers per colour. The coefficients are found per colour by Gauss-Newton iteration on
//! the round-trip error in linear sRGB (the paper optimises in CIELAB). As in the paper,
//! the renderers read a precomputed table of these fits ([`super::rgb_table`]) rather than
//! fitting per colour; [`fit_reflectance`] is the direct fit that fills and checks it.
//! Greys, including white and black, are the constant spectrum, exactly.
//!
//! Illuminant colours (light RGB) become scale * s(lambda) * D65(lambda) with
//! scale = 2 max(rgb), as pbrt-v4 does, so (1, 1, 1) light is exactly D65.

use super::{cmf, d65, matrices, LAMBDA_MAX, LAMBDA_MIN};
use crate::spectrum::{Rgb, Spectrum, Wavelengths, LANES};
use std::sync::OnceLock;

/// A fitted reflectance spectrum.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SigmoidSpectrum {
    Constant(f32),
    Sigmoid([f64; 3]),
}

impl SigmoidSpectrum {
    #[inline]
    pub fn at(&self, l: f32) -> f32 {
        match *self {
            SigmoidSpectrum::Constant(v) => v,
            SigmoidSpectrum::Sigmoid(c) => {
                let x = ((l - LAMBDA_MIN) / (LAMBDA_MAX - LAMBDA_MIN)) as f64;
                sigmoid(c[0] * x * x + c[1] * x + c[2]) as f32
            }
        }
    }
}

#[inline]
fn sigmoid(z: f64) -> f64 {
    if z.is_infinite() {
        return if z > 0.0 { 1.0 } else { 0.0 };
    }
    0.5 + z / (2.0 * (1.0 + z * z).sqrt())
}

/// Per-nanometre weights that turn a reflectance under D65 into linear sRGB.
fn weights() -> &'static Vec<(f64, [f64; 3])> {
    static W: OnceLock<Vec<(f64, [f64; 3])>> = OnceLock::new();
    W.get_or_init(|| {
        let m = matrices();
        let (lo, hi) = (LAMBDA_MIN as i32, LAMBDA_MAX as i32);
        (lo..=hi)
            .map(|l| {
                let trap = if l == lo || l == hi { 0.5 } else { 1.0 };
                let c = cmf(l as f32);
                let e = d65(l as f32) as f64 * trap * m.d65_y_norm;
                let xyz = [c[0] as f64 * e, c[1] as f64 * e, c[2] as f64 * e];
                let x = (l as f64 - LAMBDA_MIN as f64) / (LAMBDA_MAX - LAMBDA_MIN) as f64;
                (x, super::mul3v(m.xyz_to_rgb, xyz))
            })
            .collect()
    })
}

fn round_trip(c: [f64; 3]) -> [f64; 3] {
    let mut rgb = [0f64; 3];
    for (x, w) in weights() {
        let s = sigmoid(c[0] * x * x + c[1] * x + c[2]);
        for k in 0..3 {
            rgb[k] += s * w[k];
        }
    }
    rgb
}

/// Fit the sigmoid-polynomial reflectance whose colour under D65 is `target` (linear sRGB,
/// each channel in [0, 1]). Returns the best fit found (exact for greys).
pub fn fit_reflectance(target: [f32; 3]) -> SigmoidSpectrum {
    let t = target.map(|v| v.clamp(0.0, 1.0) as f64);
    if (t[0] - t[1]).abs() < 1e-7 && (t[1] - t[2]).abs() < 1e-7 {
        return SigmoidSpectrum::Constant(t[0] as f32);
    }
    // Continuation from mid grey toward the target, warm-starting each step (the paper's
    // strategy for reaching saturated colours without the iteration diverging).
    let mut c = [0f64; 3];
    let steps = 8;
    for step in 1..=steps {
        let a = step as f64 / steps as f64;
        let goal = [
            0.5 + a * (t[0] - 0.5),
            0.5 + a * (t[1] - 0.5),
            0.5 + a * (t[2] - 0.5),
        ];
        c = gauss_newton(c, goal, if step == steps { 40 } else { 8 });
    }
    SigmoidSpectrum::Sigmoid(c)
}

/// Fit the reflectance whose colour is `target`, starting from the coefficients `start`
/// (a nearby colour's fit): Gauss-Newton without the continuation from grey.
pub fn fit_from(start: [f64; 3], target: [f32; 3]) -> [f64; 3] {
    let t = target.map(|v| v.clamp(0.0, 1.0) as f64);
    gauss_newton(start, t, 40)
}

/// The largest channel error of the coefficients' round trip against `target` (linear
/// sRGB under D65).
pub fn fit_error(c: [f64; 3], target: [f32; 3]) -> f64 {
    let r = round_trip(c);
    (0..3)
        .map(|k| (r[k] - target[k].clamp(0.0, 1.0) as f64).abs())
        .fold(0.0, f64::max)
}

fn gauss_newton(mut c: [f64; 3], goal: [f64; 3], iterations: usize) -> [f64; 3] {
    let residual = |c: [f64; 3]| {
        let r = round_trip(c);
        [r[0] - goal[0], r[1] - goal[1], r[2] - goal[2]]
    };
    let norm = |r: [f64; 3]| r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
    let mut r = residual(c);
    for _ in 0..iterations {
        if norm(r) < 1e-14 {
            break;
        }
        // Jacobian by central differences.
        let mut j = [[0f64; 3]; 3];
        for k in 0..3 {
            let h = 1e-4 * (1.0 + c[k].abs());
            let mut cp = c;
            let mut cm = c;
            cp[k] += h;
            cm[k] -= h;
            let (rp, rm) = (round_trip(cp), round_trip(cm));
            for i in 0..3 {
                j[i][k] = (rp[i] - rm[i]) / (2.0 * h);
            }
        }
        let det = j[0][0] * (j[1][1] * j[2][2] - j[1][2] * j[2][1])
            - j[0][1] * (j[1][0] * j[2][2] - j[1][2] * j[2][0])
            + j[0][2] * (j[1][0] * j[2][1] - j[1][1] * j[2][0]);
        if !(det.abs() > 1e-300) {
            break;
        }
        let inv = super::invert3(j);
        let step = super::mul3v(inv, r);
        // Backtracking: halve the step until the residual decreases.
        let mut scale = 1.0;
        let mut improved = false;
        for _ in 0..12 {
            let trial = [
                c[0] - scale * step[0],
                c[1] - scale * step[1],
                c[2] - scale * step[2],
            ];
            let rt = residual(trial);
            if trial.iter().all(|v| v.is_finite()) && norm(rt) < norm(r) {
                c = trial;
                r = rt;
                improved = true;
                break;
            }
            scale *= 0.5;
        }
        if !improved {
            break;
        }
    }
    c
}

/// The spectrum of a reflectance colour, from the coefficient table
/// ([`super::rgb_table`]): greys exactly constant, other colours interpolated from the
/// table's fits. A trilinear lookup, no fitting: models that keep an RGB colour read it
/// here at every evaluation, and textures read it once per texel when their spectral
/// pyramid is built.
#[inline]
pub fn reflectance_spectrum(c: [f32; 3]) -> SigmoidSpectrum {
    super::rgb_table::table().lookup(c)
}

/// A reflectance colour read at four wavelengths. Channels above 1 are clamped (a
/// reflectance cannot exceed 1); use [`illuminant`] for light colours.
pub fn reflectance(c: Rgb, lambdas: &Wavelengths) -> Spectrum {
    let s = reflectance_spectrum(c.0);
    let mut out = [0f32; LANES];
    for (o, &l) in out.iter_mut().zip(lambdas.0.iter()) {
        *o = s.at(l);
    }
    Spectrum(out)
}

/// A light colour read at four wavelengths: scale * s(lambda) * D65(lambda) normalised so
/// that (1, 1, 1) is exactly D65 and integrates to linear sRGB white.
pub fn illuminant(c: Rgb, lambdas: &Wavelengths) -> Spectrum {
    let r = illuminant_over_d65(c, lambdas);
    Spectrum(std::array::from_fn(|i| r.0[i] * d65(lambdas.0[i])))
}

/// [`illuminant`] divided by D65: scale * s(lambda), the light relative to the working
/// space's white (exactly 1 in every lane for RGB white, exactly g for a grey g).
pub fn illuminant_over_d65(c: Rgb, lambdas: &Wavelengths) -> Spectrum {
    let m = c.0.iter().copied().fold(0f32, f32::max);
    if !(m > 0.0) {
        return Spectrum::ZERO;
    }
    let (scale, s) = if (c.0[0] - c.0[1]).abs() < 1e-7 && (c.0[1] - c.0[2]).abs() < 1e-7 {
        (c.0[0], SigmoidSpectrum::Constant(1.0))
    } else {
        let scale = 2.0 * m;
        (scale, reflectance_spectrum(c.0.map(|v| v / scale)))
    };
    let mut out = [0f32; LANES];
    for (o, &l) in out.iter_mut().zip(lambdas.0.iter()) {
        *o = scale * s.at(l);
    }
    Spectrum(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::color::reflectance_to_srgb;

    #[test]
    fn srgb_round_trips_through_its_spectrum() {
        let mut worst = 0f64;
        let steps = [0.05f32, 0.2, 0.4, 0.6, 0.8, 0.95];
        for &r in &steps {
            for &g in &steps {
                for &b in &steps {
                    let s = fit_reflectance([r, g, b]);
                    let back = reflectance_to_srgb(|l| s.at(l) as f64);
                    for (k, t) in [r, g, b].iter().enumerate() {
                        worst = worst.max((back[k] - *t as f64).abs());
                    }
                }
            }
        }
        assert!(worst < 0.01, "worst channel error {worst}");
    }

    #[test]
    fn white_and_grey_stay_flat() {
        for v in [0.0f32, 0.18, 1.0] {
            let s = fit_reflectance([v, v, v]);
            for l in [380.0, 500.0, 700.0] {
                assert_eq!(s.at(l), v);
            }
        }
    }

    #[test]
    fn spectra_are_bounded() {
        let s = fit_reflectance([0.9, 0.05, 0.1]);
        for l in 360..=830 {
            let v = s.at(l as f32);
            assert!((0.0..=1.0).contains(&v));
        }
    }

    #[test]
    fn white_light_is_d65() {
        let w = Wavelengths([400.0, 500.0, 600.0, 700.0]);
        let s = illuminant(Rgb::WHITE, &w);
        for i in 0..4 {
            assert!((s[i] - d65(w.0[i])).abs() < 1e-4);
        }
    }
}
