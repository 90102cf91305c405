//! Irradiance from spherical harmonics (Ramamoorthi and Hanrahan 2001), bands 0, 1, 2 and 4.
//!
//! The irradiance a Lambertian surface with normal n receives from an environment,
//! `E(n) = integral L(w) max(n . w, 0) dw` (R&H Eq. 1), is a convolution of the radiance
//! with the clamped cosine, so in spherical harmonics it is a product per band:
//! `E(n) = sum_{l, m} A_l L_lm Y_lm(n)` (Eq. 7), with the radiance coefficients
//! `L_lm = integral L(w) Y_lm(w) dw` (Eq. 10) computed as a sum over the map's texels, each
//! weighted by its solid angle. The clamped cosine's coefficients are `A_0 = pi`,
//! `A_1 = 2 pi / 3`, zero for odd l > 1, and for even l (Eq. 9)
//! `A_l = 2 pi (-1)^(l/2 - 1) / ((l + 2)(l - 1)) * l! / (2^l ((l/2)!)^2)`:
//! `A_2 = pi / 4`, `A_4 = -pi / 24`, `A_6 = pi / 64`.
//!
//! Why band 4 as well as R&H's nine terms (l <= 2): their bound, about 3 % of the mean
//! irradiance on average, holds for natural light; an environment whose energy sits in a
//! few small bright sources (the generated studio's soft boxes, close to R&H's point-light
//! worst case) misses it with nine terms (measured 3.5 % on average, 9.4 % at worst). Band 3
//! is multiplied by A_3 = 0, so adding band 4 costs nine coefficients, not sixteen, and the
//! first term left out is A_6, a third of A_4: the studio's error falls to the figures in
//! docs/raster.md (tested below and in `ibl/tests.rs`). A constant environment is
//! represented exactly (only L_00 is non-zero).
//!
//! Reference: R. Ramamoorthi and P. Hanrahan, "An Efficient Representation for Irradiance
//! Environment Maps", SIGGRAPH 2001, pp. 497-500.

use super::lanes::{Arith, F8, V8};
use crate::math::Vec3;
use crate::spectrum::{Spectrum, LANES};
use std::f32::consts::PI;

/// Number of coefficients kept: bands 0, 1, 2 (nine) and band 4 (nine).
pub const SH_COUNT: usize = 18;

/// Radiance coefficients L_lm in the order (0,0), (1,-1), (1,0), (1,1), (2,-2), (2,-1),
/// (2,0), (2,1), (2,2), (4,-4) .. (4,4), each in the lanes of one colour context.
pub type ShCoeffs = [Spectrum; SH_COUNT];

/// The real spherical harmonics Y_lm of bands 0, 1, 2 and 4 at a unit direction, in the
/// order of [`ShCoeffs`] (Eq. 3 for l <= 2; band 4 from the same normalisation,
/// `sqrt((2l + 1)/(4 pi) (l - |m|)!/(l + |m|)!)` times the associated Legendre function).
/// The map frame's +Y is up; the irradiance is a sum over whole bands, which is invariant
/// under rotation, so any fixed choice of axes gives the same E(n).
pub fn basis(d: Vec3) -> [f32; SH_COUNT] {
    let p = polynomials(d.x, d.y, d.z);
    std::array::from_fn(|i| BASIS_SCALE[i] * p[i])
}

/// The normalisation constant of each entry of [`basis`].
const BASIS_SCALE: [f32; SH_COUNT] = [
    0.282_095, 0.488_603, 0.488_603, 0.488_603, 1.092_548, 1.092_548, 0.315_392, 1.092_548,
    0.546_274, 2.503_343, 1.770_131, 0.946_175, 0.669_047, 0.105_786, 0.669_047, 0.473_087,
    1.770_131, 0.625_836,
];

/// The polynomial part of each entry of [`basis`] (the entry without its constant), for
/// one direction (`T = f32`) or a lane of directions ([`F8`]): the same operations either
/// way.
#[inline(always)]
fn polynomials<T: Arith>(x: T, y: T, z: T) -> [T; SH_COUNT] {
    let c = T::constant;
    let (x2, y2, z2) = (x * x, y * y, z * z);
    let (xy, yz, xz) = (x * y, y * z, x * z);
    let x2_y2 = x2 - y2;
    [
        c(1.0),
        y,
        z,
        x,
        xy,
        yz,
        c(3.0) * z2 - c(1.0),
        xz,
        x2_y2,
        xy * x2_y2,
        (c(3.0) * x2 - y2) * yz,
        xy * (c(7.0) * z2 - c(1.0)),
        yz * (c(7.0) * z2 - c(3.0)),
        c(35.0) * z2 * z2 - c(30.0) * z2 + c(3.0),
        xz * (c(7.0) * z2 - c(3.0)),
        x2_y2 * (c(7.0) * z2 - c(1.0)),
        (x2 - c(3.0) * y2) * xz,
        x2 * x2 - c(6.0) * x2 * y2 + y2 * y2,
    ]
}

/// The clamped cosine's coefficient A_l (Eq. 8 and 9) for each entry of [`ShCoeffs`].
const KERNEL: [f32; SH_COUNT] = {
    let a0 = PI;
    let a1 = 2.0 * PI / 3.0;
    let a2 = PI / 4.0;
    let a4 = -PI / 24.0;
    [
        a0, a1, a1, a1, a2, a2, a2, a2, a2, a4, a4, a4, a4, a4, a4, a4, a4, a4,
    ]
};

/// Accumulates the projection sum L_lm = sum L(w_i) Y_lm(w_i) dw_i (Eq. 10).
#[derive(Clone, Debug)]
pub struct Projector {
    coeffs: ShCoeffs,
}

impl Default for Projector {
    fn default() -> Projector {
        Projector {
            coeffs: [Spectrum::ZERO; SH_COUNT],
        }
    }
}

impl Projector {
    /// Add radiance `l` arriving from unit direction `d` over solid angle `d_omega`.
    #[inline]
    pub fn add(&mut self, d: Vec3, l: Spectrum, d_omega: f32) {
        for (c, y) in self.coeffs.iter_mut().zip(basis(d)) {
            *c += l * (y * d_omega);
        }
    }

    pub fn finish(self) -> ShCoeffs {
        self.coeffs
    }
}

/// The coefficients of a constant radiance: only L_00 = 4 pi Y_00 L is non-zero.
pub fn constant(l: Spectrum) -> ShCoeffs {
    let mut c = [Spectrum::ZERO; SH_COUNT];
    c[0] = l * (4.0 * PI * 0.282_095);
    c
}

/// Irradiance E(n) at unit normal `n` (same frame as the coefficients), Eq. 7:
/// `sum A_l L_lm Y_lm(n)` over the kept coefficients.
///
/// Clamped at zero: the truncated series can dip slightly below zero opposite a bright
/// source, where the true irradiance is small but never negative.
pub fn irradiance(l: &ShCoeffs, n: Vec3) -> Spectrum {
    let y = basis(n);
    let mut e = Spectrum::ZERO;
    for i in 0..SH_COUNT {
        e += l[i] * (KERNEL[i] * y[i]);
    }
    e.map(|v| v.max(0.0))
}

/// [`irradiance`] prepared for many normals: each coefficient multiplied once by its kernel
/// A_l, its basis constant and a common `scale`, so that an evaluation is one product per
/// coefficient with the polynomial part of its basis function. Equal to
/// `irradiance(l, n) * scale` up to the rounding of the reordered products.
#[derive(Clone, Debug)]
pub struct IrradianceSeries {
    terms: ShCoeffs,
}

impl IrradianceSeries {
    pub fn new(l: &ShCoeffs, scale: f32) -> IrradianceSeries {
        IrradianceSeries {
            terms: std::array::from_fn(|i| l[i] * (KERNEL[i] * BASIS_SCALE[i] * scale)),
        }
    }

    /// `scale` E(n) at unit normal `n`, clamped at zero as [`irradiance`] is. Inlined
    /// into the raster's per-pixel caller, whose registers it would otherwise spill.
    #[inline(always)]
    pub fn eval(&self, n: Vec3) -> Spectrum {
        let p = polynomials(n.x, n.y, n.z);
        let mut e = self.terms[0];
        for i in 1..SH_COUNT {
            e += self.terms[i] * p[i];
        }
        e.map(|v| v.max(0.0))
    }

    /// [`IrradianceSeries::eval`] at each lane's normal, colour lane by colour lane: entry
    /// c holds colour lane c of every point, with each point's bits of `eval`.
    #[inline(always)]
    pub fn eval_lanes(&self, n: &V8) -> [F8; LANES] {
        let p = polynomials(n.x, n.y, n.z);
        std::array::from_fn(|c| {
            let mut e = F8::splat(self.terms[0][c]);
            for i in 1..SH_COUNT {
                e = e + F8::splat(self.terms[i][c]) * p[i];
            }
            e.map(|v| v.max(0.0))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Unit directions with their solid angles: a fine latitude-longitude grid.
    fn sphere_quadrature(n: usize) -> Vec<(Vec3, f32)> {
        let (w, h) = (2 * n, n);
        let mut out = Vec::with_capacity(w * h);
        for j in 0..h {
            let (t0, t1) = (PI * j as f32 / h as f32, PI * (j + 1) as f32 / h as f32);
            let d_omega = (t0.cos() - t1.cos()) * 2.0 * PI / w as f32;
            let theta = 0.5 * (t0 + t1);
            for i in 0..w {
                let phi = 2.0 * PI * (i as f32 + 0.5) / w as f32;
                let d = Vec3::new(
                    theta.sin() * phi.cos(),
                    theta.sin() * phi.sin(),
                    theta.cos(),
                );
                out.push((d, d_omega));
            }
        }
        out
    }

    #[test]
    fn the_basis_is_orthonormal() {
        // integral Y_i Y_j dw = delta_ij: a wrong constant or a typo in a polynomial shows
        // here as a diagonal away from 1 or a non-zero off-diagonal entry.
        let q = sphere_quadrature(256);
        let mut gram = [[0.0f64; SH_COUNT]; SH_COUNT];
        for (d, w) in &q {
            let y = basis(*d);
            for i in 0..SH_COUNT {
                for j in 0..SH_COUNT {
                    gram[i][j] += (y[i] * y[j] * w) as f64;
                }
            }
        }
        for (i, row) in gram.iter().enumerate() {
            for (j, g) in row.iter().enumerate() {
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((g - want).abs() < 2e-3, "<Y{i}, Y{j}> = {g}");
            }
        }
    }

    #[test]
    fn the_prepared_series_is_the_irradiance_sum() {
        let mut p = Projector::default();
        for (i, (d, w)) in sphere_quadrature(8).into_iter().enumerate() {
            let l = Spectrum::rgb(1.0 + (i % 7) as f32, (i % 3) as f32, 0.5);
            p.add(d, l, w);
        }
        let sh = p.finish();
        let series = IrradianceSeries::new(&sh, 0.7);
        for (n, _) in sphere_quadrature(6) {
            let want = irradiance(&sh, n) * 0.7;
            let got = series.eval(n);
            for c in 0..3 {
                assert!(
                    (got[c] - want[c]).abs() <= 1e-5 * want[c].abs().max(1.0),
                    "{n}: {got:?} vs {want:?}"
                );
            }
        }
    }

    /// Legendre polynomial P_l(x) by its three-term recurrence.
    fn legendre(l: usize, x: f64) -> f64 {
        let (mut p0, mut p1) = (1.0, x);
        if l == 0 {
            return 1.0;
        }
        for k in 1..l {
            let p2 = ((2 * k + 1) as f64 * x * p1 - k as f64 * p0) / (k + 1) as f64;
            (p0, p1) = (p1, p2);
        }
        p1
    }

    #[test]
    fn a_directional_light_gives_the_truncated_clamped_cosine_exactly() {
        // A delta light of irradiance 1 from direction s projects to L_lm = Y_lm(s), and by
        // the addition theorem E(n) = sum_l A_l (2l + 1) / (4 pi) P_l(n . s): an exact answer
        // that checks every basis constant and the kernel together, for any s.
        let kept = [0usize, 1, 2, 4];
        let a = |l: usize| match l {
            0 => std::f64::consts::PI,
            1 => 2.0 * std::f64::consts::PI / 3.0,
            2 => std::f64::consts::PI / 4.0,
            _ => -std::f64::consts::PI / 24.0,
        };
        let q = sphere_quadrature(32);
        let mut worst = 0.0f64;
        for (s, _) in q.iter().step_by(37) {
            let mut p = Projector::default();
            p.add(*s, Spectrum::splat(1.0), 1.0);
            let sh = p.finish();
            for (n, _) in q.iter().step_by(11) {
                let x = n.dot(*s) as f64;
                let want: f64 = kept
                    .iter()
                    .map(|&l| {
                        a(l) * (2 * l + 1) as f64 / (4.0 * std::f64::consts::PI) * legendre(l, x)
                    })
                    .sum::<f64>()
                    .max(0.0);
                let got = irradiance(&sh, *n)[0] as f64;
                assert!((got - want).abs() < 2e-5, "s {s}, n {n}: {got} vs {want}");
                worst = worst.max((got - x.max(0.0)).abs());
            }
        }
        // The truncation's own error against max(n . s, 0): 0.0586 of the peak at worst
        // (nine terms: 0.094, R&H's point-light case).
        assert!(worst < 0.0600, "worst error {worst}");
    }
}
