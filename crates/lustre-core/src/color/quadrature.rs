//! Quadrature for a fixed set of wavelengths: the weights that turn the values of a spectrum
//! at those wavelengths into its CIE XYZ, white-balanced for D65, the white of linear sRGB.
//!
//! A renderer that reads every spectrum at the same few wavelengths (the raster renderer's
//! 32) cannot weight them equally: XYZ = integral S(lambda) c(lambda) d lambda, and the
//! midpoint rule with equal weights, applied to D65 x c-bar, gives white as
//! (0.99667, 1.00010, 1.00107) at 32 wavelengths (D65 is a 5 nm table with structure on the
//! scale of the strata), so a grey surface under a white light comes out tinted.
//!
//! **The rule.** The radiance that reaches the observer is written S = r D65, with r its
//! *ratio* to the working space's white, and r is interpolated between the fixed wavelengths
//! by the cubic through the four nearest (Lagrange; the one-sided four at the ends; held
//! constant outside the outermost wavelengths): r(lambda) = sum_i r_i phi_i(lambda). Then
//!
//!   XYZ_k = sum_i S(lambda_i) w_ik,  w_ik = integral phi_i D65 c_k d lambda / D65(lambda_i),
//!
//! the integral taken on the same 1 nm trapezoidal grid as [`super::integrate_xyz`]. The
//! basis functions sum to one at every wavelength, so for S = D65 (r = 1) the sum is the 1 nm
//! integral of D65 x c-bar itself: white is white to rounding, for any set of wavelengths.
//! For other spectra the error is that of interpolating the smooth ratio r. Measured on the
//! 24 colours of a colour chart (upsampled, under D65) against the 1 nm integral, largest
//! error of any channel at 32 wavelengths: equal weights 3.0e-3; equal weights rescaled per
//! channel so that white is white 1.1e-3; the ratio held constant over each stratum 1.7e-3,
//! interpolated linearly 3.6e-3, by the cubic 2.8e-4 (tested below 1e-3 in `shading`).

use super::{cmf, d65, LAMBDA_MAX, LAMBDA_MIN};
use crate::spectrum::{Spectrum, Wavelengths, LANES};

/// A fixed set of wavelength groups (four lanes each) with its XYZ weights.
#[derive(Clone, Debug, PartialEq)]
pub struct FixedWavelengths {
    groups: Vec<Wavelengths>,
    /// Per group, per lane: the weights (X, Y, Z) of that wavelength's value, in the units
    /// of [`super::integrate_xyz`] (so D65 sums to its unnormalised XYZ).
    weights: Vec<[[f64; 3]; LANES]>,
    /// The same for values relative to D65 (S / D65 at the wavelength): `weights` times
    /// D65 there.
    relative: Vec<[[f64; 3]; LANES]>,
}

impl FixedWavelengths {
    /// Weights for the given groups of wavelengths (each in 360-830 nm, all distinct).
    pub fn new(groups: Vec<Wavelengths>) -> FixedWavelengths {
        // All wavelengths, sorted, remembering where each came from.
        let mut all: Vec<(f32, usize, usize)> = groups
            .iter()
            .enumerate()
            .flat_map(|(g, w)| (0..LANES).map(move |i| (w.0[i], g, i)))
            .collect();
        all.sort_by(|a, b| a.0.total_cmp(&b.0));
        let n = all.len();
        let mut acc = vec![[0f64; 3]; n];
        let (lo, hi) = (LAMBDA_MIN as i32, LAMBDA_MAX as i32);
        for l in lo..=hi {
            let trapezoid = if l == lo || l == hi { 0.5 } else { 1.0 };
            let lf = l as f32;
            let c = cmf(lf);
            let base = trapezoid * d65(lf) as f64;
            let xs = |i: usize| all[i].0 as f64;
            for (idx, share) in cubic_basis(n, &xs, l as f64) {
                for k in 0..3 {
                    acc[idx][k] += share * base * c[k] as f64;
                }
            }
        }
        let mut weights = vec![[[0f64; 3]; LANES]; groups.len()];
        let mut relative = weights.clone();
        for (idx, &(l, g, i)) in all.iter().enumerate() {
            let white = d65(l) as f64;
            weights[g][i] = acc[idx].map(|v| if white > 0.0 { v / white } else { 0.0 });
            relative[g][i] = acc[idx];
        }
        FixedWavelengths {
            groups,
            weights,
            relative,
        }
    }

    /// `groups` groups of four wavelengths at the midpoints of `4 * groups` equal strata of
    /// 360-830 nm ([`super::wavelength_groups`]), with their weights.
    pub fn stratified(groups: usize) -> FixedWavelengths {
        FixedWavelengths::new(super::wavelength_groups(groups))
    }

    pub fn groups(&self) -> &[Wavelengths] {
        &self.groups
    }

    /// The (X, Y, Z) weights of group `g`'s four lanes.
    pub fn weights(&self, g: usize) -> &[[f64; 3]; LANES] {
        &self.weights[g]
    }

    /// The (X, Y, Z) weights of group `g`'s four lanes for values relative to D65
    /// (S(lambda) / D65(lambda)): a renderer whose lights are stored that way finds RGB
    /// white as exactly 1 in every lane, and a grey's lanes carry the very number RGB mode
    /// computes, so its grey is RGB mode's to the last bit.
    pub fn relative_weights(&self, g: usize) -> &[[f64; 3]; LANES] {
        &self.relative[g]
    }

    /// Linear sRGB of a spectrum given by its values at every group (`values[g]` at
    /// `groups()[g]`), white-balanced so that D65 is (1, 1, 1).
    pub fn to_rgb(&self, values: impl IntoIterator<Item = Spectrum>) -> [f32; 3] {
        let mut sum = super::SpectralSum::default();
        for (g, s) in values.into_iter().enumerate() {
            sum.add_weighted(s, &self.weights[g]);
        }
        sum.to_rgb_weighted()
    }
}

impl super::SpectralSum {
    /// Add one spectrum with per-lane (X, Y, Z) quadrature weights ([`FixedWavelengths`]).
    #[inline]
    pub fn add_weighted(&mut self, s: Spectrum, weights: &[[f64; 3]; LANES]) {
        for (v, w) in s.0.iter().zip(weights) {
            let v = *v as f64;
            for k in 0..3 {
                self.xyz[k] += v * w[k];
            }
        }
    }

    /// Linear sRGB of a sum of weighted spectra
    /// ([`SpectralSum::add_weighted`](Self::add_weighted)): the weights already integrate, so
    /// there is no count to divide by.
    pub fn to_rgb_weighted(&self) -> [f32; 3] {
        let n = super::matrices().d65_y_norm;
        super::xyz_to_linear_srgb(self.xyz.map(|v| v * n)).map(|v| v as f32)
    }
}

/// The interpolation basis at `l`: (index, value) of the samples whose basis functions are
/// not zero there. Inside the samples' range, the cubic through the four nearest samples
/// (Lagrange; the first or last four near the ends); outside it the end value held. `n`
/// samples at increasing positions `x(i)`; fewer than four use linear interpolation.
fn cubic_basis(n: usize, x: &dyn Fn(usize) -> f64, l: f64) -> Vec<(usize, f64)> {
    if n == 1 || l <= x(0) {
        return vec![(0, 1.0)];
    }
    if l >= x(n - 1) {
        return vec![(n - 1, 1.0)];
    }
    // The interval [x(j - 1), x(j)) that holds l.
    let mut j = 1;
    while x(j) <= l {
        j += 1;
    }
    let (start, count) = if n < 4 {
        (j - 1, 2)
    } else {
        ((j as isize - 2).clamp(0, n as isize - 4) as usize, 4)
    };
    (start..start + count)
        .map(|i| {
            let mut w = 1.0;
            for m in start..start + count {
                if m != i {
                    w *= (l - x(m)) / (x(i) - x(m));
                }
            }
            (i, w)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::color::{reflectance_to_srgb, upsample, SpectralSum, UNIFORM_LAMBDA_PDF};
    use crate::spectrum::Rgb;

    #[test]
    fn d65_is_white_for_any_number_of_groups() {
        // The weights' defining property: the working space's white integrates to (1, 1, 1)
        // to rounding (1e-12), for the raster's 8 groups and for other sizes.
        for g in [1, 3, 8, 16] {
            let q = FixedWavelengths::stratified(g);
            let rgb = q.to_rgb(q.groups().iter().map(|w| Spectrum(w.0.map(d65))));
            for c in rgb {
                assert!((c as f64 - 1.0).abs() < 1e-6, "{g} groups: {rgb:?}");
            }
            let mut sum = SpectralSum::default();
            for w in q.groups() {
                sum.add(Spectrum(w.0.map(d65)), w, UNIFORM_LAMBDA_PDF);
            }
            let equal = sum.to_rgb(4 * g);
            if g == 8 {
                // The equal-weight midpoint rule is not balanced: red is 0.33 % low at 32
                // wavelengths (what the weights correct).
                assert!((equal[0] - 0.99667).abs() < 2e-4, "{equal:?}");
            }
        }
    }

    #[test]
    fn the_basis_reproduces_cubics_and_holds_the_ends() {
        let xs = [370.0, 385.0, 400.0, 430.0, 431.0, 500.0, 640.0];
        let x = |i: usize| xs[i];
        let p = |l: f64| 0.3 + 0.01 * l - 2e-5 * l * l + 1e-8 * l * l * l;
        for k in 0..=300 {
            let l = 370.0 + k as f64 * 0.9;
            let b = cubic_basis(xs.len(), &x, l);
            let sum: f64 = b.iter().map(|&(_, w)| w).sum();
            assert!((sum - 1.0).abs() < 1e-12, "partition of unity at {l}");
            let v: f64 = b.iter().map(|&(i, w)| w * p(xs[i])).sum();
            assert!((v - p(l)).abs() < 1e-9, "at {l}: {v} vs {}", p(l));
        }
        assert_eq!(cubic_basis(xs.len(), &x, 360.0), vec![(0, 1.0)]);
        assert_eq!(cubic_basis(xs.len(), &x, 700.0), vec![(6, 1.0)]);
        // At a sample the basis is that sample alone.
        for (i, &(j, w)) in cubic_basis(xs.len(), &x, 430.0).iter().enumerate() {
            assert!(
                (w - f64::from(u8::from(j == 3))).abs() < 1e-12,
                "{i}: {j} {w}"
            );
        }
    }

    #[test]
    fn weights_sum_like_the_one_nanometre_integral() {
        // Weighted with D65, the Y weights sum to the 1 nm integral of D65 y-bar.
        let q = FixedWavelengths::stratified(8);
        let y: f64 = (0..8)
            .map(|g| {
                (0..LANES)
                    .map(|i| q.weights(g)[i][1] * d65(q.groups()[g].0[i]) as f64)
                    .sum::<f64>()
            })
            .sum();
        let direct = crate::color::integrate_xyz(|l| d65(l) as f64)[1];
        assert!((y / direct - 1.0).abs() < 1e-12, "{y} vs {direct}");
    }

    #[test]
    fn upsampled_colours_integrate_close_to_the_one_nanometre_answer() {
        // A smooth reflectance (an upsampled saturated colour) x D65 through 32 weighted
        // wavelengths lands within 1e-3 of the 1 nm integral (measured: 2.8e-4 at worst on a
        // colour chart; equal weights miss these by 2e-3).
        let q = FixedWavelengths::stratified(8);
        for c in [[0.8, 0.1, 0.05], [0.05, 0.1, 0.7], [0.1, 0.6, 0.1]] {
            let rgb = Rgb(c);
            let fixed = q.to_rgb(
                q.groups()
                    .iter()
                    .map(|w| upsample::reflectance(rgb, w) * Spectrum(w.0.map(d65))),
            );
            let dense =
                reflectance_to_srgb(|l| upsample::reflectance(rgb, &Wavelengths([l; 4]))[0] as f64);
            for k in 0..3 {
                assert!(
                    (fixed[k] as f64 - dense[k]).abs() < 1e-3,
                    "{c:?}: {fixed:?} vs {dense:?}"
                );
            }
        }
    }
}
