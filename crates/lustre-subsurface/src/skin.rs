//! # Skin — colour from melanin and hemoglobin
//!
//! Two pigments make most of the colour of skin: melanin in the epidermis, absorbing more
//! the shorter the wavelength (brown), and hemoglobin in the blood of the dermis, with its
//! Soret band near 415 nm and the alpha/beta bands at 540-580 nm (red). Light crosses the
//! epidermis, diffuses in the dermis and crosses the epidermis again.
//!
//! ## Part 1: spectral reflectance from pigment concentrations
//!
//! A two-layer model: an absorbing epidermis of thickness d_e over a semi-infinite scattering
//! dermis.
//!
//! - Melanin: mu_a,mel(lambda) = 6.6e11 lambda^-3.33 cm^-1, lambda in nm (S. L. Jacques,
//!   "Optical properties of biological tissues: a review", *Phys. Med. Biol.* 58, R37, 2013,
//!   and the OMLC notes "Skin optics", 1998).
//! - Baseline (bloodless, pigmentless) skin: mu_a,base = 0.244 + 85.3 e^{-(lambda-154)/66.2}
//!   cm^-1 (Jacques, OMLC "Skin optics", after Saidi 1992).
//! - Hemoglobin: molar extinction of oxy- and deoxy-hemoglobin at 2 nm steps, 380-780 nm,
//!   from S. Prahl's compilation (OMLC, "Tabulated molar extinction coefficient for
//!   hemoglobin in water", 1998, from W. B. Gratzer and N. Kollias); whole blood at
//!   150 g/L, 64 500 g/mol: mu_a = 2.303 eps 150 / 64500 cm^-1. The table was checked
//!   row by row against a saved copy of the OMLC page (see [`HEMOGLOBIN`]).
//! - Epidermis: mu_a,epi = f_mel mu_a,mel + (1 - f_mel) mu_a,base.
//! - Dermis: mu_a,derm = f_blood [S mu_a,oxy + (1 - S) mu_a,deoxy] + (1 - f_blood) mu_a,base;
//!   reduced scattering mu_s' = 46.0 (lambda / 500 nm)^-1.421 cm^-1 (Jacques 2013, skin).
//! - Dermis reflectance: the closed-form total diffuse reflectance of Jensen et al.'s dipole
//!   with eta = 1.4 ([`crate::dipole::Dipole::total_rd`]); epidermis transmission
//!   T_e = e^{-mu_a,epi d_e} in (collimated) times e^{-2 mu_a,epi d_e} out (diffuse light's
//!   mean path is twice the thickness); plus the surface's Fresnel reflection at normal
//!   incidence.
//!
//! | parameter | range | meaning |
//! |---|---|---|
//! | `melanin` | 0-0.5 | melanosome volume fraction of the epidermis (1-3% pale, 11-16% medium, 18-43% dark; Jacques) |
//! | `blood` | 0-0.1 | blood volume fraction of the dermis (0.2-7%) |
//! | `oxygenation` | 0-1 | hemoglobin oxygen saturation S (~0.75 typical) |
//! | `epidermis_mm` | 0.01-0.5 | epidermis thickness (0.06-0.1 mm typical) |
//!
//! ## Part 2: Tsumura's image decomposition
//!
//! N. Tsumura, N. Ojima, K. Sato, M. Shiraishi, H. Shimizu, H. Nabeshima, S. Akazaki,
//! K. Hori, Y. Miyake, "Image-based skin color and texture analysis/synthesis by extracting
//! hemoglobin and melanin information in the skin", *ACM Trans. Graph.* 22(3), SIGGRAPH 2003,
//! 770-779. In optical density (-log of linear RGB), a skin pixel is
//! d = m sigma_m + h sigma_h + s (1, 1, 1) + bias: melanin and hemoglobin densities along two
//! fixed colour vectors, and shading — a multiplicative intensity — along (1, 1, 1) (their
//! Sec. 3). Projecting d onto the plane orthogonal to (1, 1, 1) removes shading; independent
//! component analysis of the projected 2D points finds the two pigment directions (their
//! Sec. 4, FastICA after Hyvarinen 1999); the densities follow by inverting the 2 x 2
//! mixing; the shading is the remaining (1, 1, 1) component. Synthesis scales the density
//! maps (tanning: melanin up; flushing: hemoglobin up) and maps back with exp(-d).
//!
//! **Input it needs.** Linear RGB in [0, 1] (not sRGB-encoded: decode first), white-balanced
//! (a white under the scene's light is (1, 1, 1)), diffuse (no specular highlights: they add
//! a surface-reflection term that is not in the model), and mostly skin. Pixels that are
//! clipped (a channel >= 0.995) or too dark (a channel < 0.004) are masked out; the image is
//! refused with a [`SkinError`] when the values are not finite or above 1, when fewer than
//! 25% (or 64) pixels are usable, when it does not look like white-balanced skin (median red
//! below median blue), or when the pigment variation is too small for ICA to find two
//! directions (give the vectors instead).
//!
//! **Deviations.** (1) ICA determines the pigment vectors only in the plane orthogonal to
//! (1, 1, 1); their (1, 1, 1) components are then taken as zero, so the shading map absorbs
//! the pigments' grey part (give the full vectors to separate it; Tsumura et al. likewise
//! leave it in). (2) ICA's sign and order ambiguity is resolved with reference vectors from
//! the absorption spectra above at 630/532/465 nm (melanin: rising to the blue; hemoglobin:
//! the green band). (3) Maps come out in units of the (unit-length) projected vectors.

use crate::dipole::Dipole;
use std::path::Path;

// ---------------------------------------------------------------------------------------
// Part 1: spectra.

/// Prahl's molar extinction coefficients (cm^-1 / M): (lambda nm, HbO2, Hb), every 2 nm
/// from 380 to 780 nm, copied digit for digit from S. Prahl, "Tabulated Molar Extinction
/// Coefficient for Hemoglobin in Water" (omlc.org/spectra/hemoglobin/summary.html, 1998;
/// data of W. B. Gratzer and N. Kollias). Checked against a saved copy of that page
/// (repository yamileva/oct, `Skin/data/Tabulated Molar Extinction Coefficient for
/// Hemoglobin in Water.txt`); a test spot-checks the peaks.
pub static HEMOGLOBIN: &[(f32, f64, f64)] = &[
    (380.0, 109564.0, 145232.0),
    (382.0, 116968.0, 145232.0),
    (384.0, 125420.0, 148668.0),
    (386.0, 135132.0, 153908.0),
    (388.0, 148100.0, 159544.0),
    (390.0, 167748.0, 167780.0),
    (392.0, 189740.0, 180004.0),
    (394.0, 212060.0, 191540.0),
    (396.0, 231612.0, 202124.0),
    (398.0, 248404.0, 212712.0),
    (400.0, 266232.0, 223296.0),
    (402.0, 284224.0, 236188.0),
    (404.0, 308716.0, 253368.0),
    (406.0, 354208.0, 270548.0),
    (408.0, 422320.0, 287356.0),
    (410.0, 466840.0, 303956.0),
    (412.0, 500200.0, 321344.0),
    (414.0, 524280.0, 342596.0),
    (416.0, 521880.0, 363848.0),
    (418.0, 515520.0, 385680.0),
    (420.0, 480360.0, 407560.0),
    (422.0, 431880.0, 429880.0),
    (424.0, 376236.0, 461200.0),
    (426.0, 326032.0, 481840.0),
    (428.0, 283112.0, 500840.0),
    (430.0, 246072.0, 528600.0),
    (432.0, 214120.0, 552160.0),
    (434.0, 165332.0, 552160.0),
    (436.0, 132820.0, 547040.0),
    (438.0, 119140.0, 501560.0),
    (440.0, 102580.0, 413280.0),
    (442.0, 92780.0, 363240.0),
    (444.0, 81444.0, 282724.0),
    (446.0, 76324.0, 237224.0),
    (448.0, 67044.0, 173320.0),
    (450.0, 62816.0, 103292.0),
    (452.0, 58864.0, 62640.0),
    (454.0, 53552.0, 36170.0),
    (456.0, 49496.0, 30698.8),
    (458.0, 47496.0, 25886.4),
    (460.0, 44480.0, 23388.8),
    (462.0, 41320.0, 20891.2),
    (464.0, 39807.2, 19260.8),
    (466.0, 37073.2, 18142.4),
    (468.0, 34870.8, 17025.6),
    (470.0, 33209.2, 16156.4),
    (472.0, 31620.0, 15310.0),
    (474.0, 30113.6, 15048.4),
    (476.0, 28850.8, 14792.8),
    (478.0, 27718.0, 14657.2),
    (480.0, 26629.2, 14550.0),
    (482.0, 25701.6, 14881.2),
    (484.0, 25180.4, 15212.4),
    (486.0, 24669.6, 15543.6),
    (488.0, 24174.8, 15898.0),
    (490.0, 23684.4, 16684.0),
    (492.0, 23086.8, 17469.6),
    (494.0, 22457.6, 18255.6),
    (496.0, 21850.4, 19041.2),
    (498.0, 21260.0, 19891.2),
    (500.0, 20932.8, 20862.0),
    (502.0, 20596.4, 21832.8),
    (504.0, 20418.0, 22803.6),
    (506.0, 19946.0, 23774.4),
    (508.0, 19996.0, 24745.2),
    (510.0, 20035.2, 25773.6),
    (512.0, 20150.4, 26936.8),
    (514.0, 20429.2, 28100.0),
    (516.0, 21001.6, 29263.2),
    (518.0, 22509.6, 30426.4),
    (520.0, 24202.4, 31589.6),
    (522.0, 26450.4, 32851.2),
    (524.0, 29269.2, 34397.6),
    (526.0, 32496.4, 35944.0),
    (528.0, 35990.0, 37490.0),
    (530.0, 39956.8, 39036.4),
    (532.0, 43876.0, 40584.0),
    (534.0, 46924.0, 42088.0),
    (536.0, 49752.0, 43592.0),
    (538.0, 51712.0, 45092.0),
    (540.0, 53236.0, 46592.0),
    (542.0, 53292.0, 48148.0),
    (544.0, 52096.0, 49708.0),
    (546.0, 49868.0, 51268.0),
    (548.0, 46660.0, 52496.0),
    (550.0, 43016.0, 53412.0),
    (552.0, 39675.2, 54080.0),
    (554.0, 36815.2, 54520.0),
    (556.0, 34476.8, 54540.0),
    (558.0, 33456.0, 54164.0),
    (560.0, 32613.2, 53788.0),
    (562.0, 32620.0, 52276.0),
    (564.0, 33915.6, 50572.0),
    (566.0, 36495.2, 48828.0),
    (568.0, 40172.0, 46948.0),
    (570.0, 44496.0, 45072.0),
    (572.0, 49172.0, 43340.0),
    (574.0, 53308.0, 41716.0),
    (576.0, 55540.0, 40092.0),
    (578.0, 54728.0, 38467.6),
    (580.0, 50104.0, 37020.0),
    (582.0, 43304.0, 35676.4),
    (584.0, 34639.6, 34332.8),
    (586.0, 26600.4, 32851.6),
    (588.0, 19763.2, 31075.2),
    (590.0, 14400.8, 28324.4),
    (592.0, 10468.4, 25470.0),
    (594.0, 7678.8, 22574.8),
    (596.0, 5683.6, 19800.0),
    (598.0, 4504.4, 17058.4),
    (600.0, 3200.0, 14677.2),
    (602.0, 2664.0, 13622.4),
    (604.0, 2128.0, 12567.6),
    (606.0, 1789.2, 11513.2),
    (608.0, 1647.6, 10477.6),
    (610.0, 1506.0, 9443.6),
    (612.0, 1364.4, 8591.2),
    (614.0, 1222.8, 7762.0),
    (616.0, 1110.0, 7344.8),
    (618.0, 1026.0, 6927.2),
    (620.0, 942.0, 6509.6),
    (622.0, 858.0, 6193.2),
    (624.0, 774.0, 5906.8),
    (626.0, 707.6, 5620.0),
    (628.0, 658.8, 5366.8),
    (630.0, 610.0, 5148.8),
    (632.0, 561.2, 4930.8),
    (634.0, 512.4, 4730.8),
    (636.0, 478.8, 4602.4),
    (638.0, 460.4, 4473.6),
    (640.0, 442.0, 4345.2),
    (642.0, 423.6, 4216.8),
    (644.0, 405.2, 4088.4),
    (646.0, 390.4, 3965.08),
    (648.0, 379.2, 3857.6),
    (650.0, 368.0, 3750.12),
    (652.0, 356.8, 3642.64),
    (654.0, 345.6, 3535.16),
    (656.0, 335.2, 3427.68),
    (658.0, 325.6, 3320.2),
    (660.0, 319.6, 3226.56),
    (662.0, 314.0, 3140.28),
    (664.0, 308.4, 3053.96),
    (666.0, 302.8, 2967.68),
    (668.0, 298.0, 2881.4),
    (670.0, 294.0, 2795.12),
    (672.0, 290.0, 2708.84),
    (674.0, 285.6, 2627.64),
    (676.0, 282.0, 2554.4),
    (678.0, 279.2, 2481.16),
    (680.0, 277.6, 2407.92),
    (682.0, 276.0, 2334.68),
    (684.0, 274.4, 2261.48),
    (686.0, 272.8, 2188.24),
    (688.0, 274.4, 2115.0),
    (690.0, 276.0, 2051.96),
    (692.0, 277.6, 2000.48),
    (694.0, 279.2, 1949.04),
    (696.0, 282.0, 1897.56),
    (698.0, 286.0, 1846.08),
    (700.0, 290.0, 1794.28),
    (702.0, 294.0, 1741.0),
    (704.0, 298.0, 1687.76),
    (706.0, 302.8, 1634.48),
    (708.0, 308.4, 1583.52),
    (710.0, 314.0, 1540.48),
    (712.0, 319.6, 1497.4),
    (714.0, 325.2, 1454.36),
    (716.0, 332.0, 1411.32),
    (718.0, 340.0, 1368.28),
    (720.0, 348.0, 1325.88),
    (722.0, 356.0, 1285.16),
    (724.0, 364.0, 1244.44),
    (726.0, 372.4, 1203.68),
    (728.0, 381.2, 1152.8),
    (730.0, 390.0, 1102.2),
    (732.0, 398.8, 1102.2),
    (734.0, 407.6, 1102.2),
    (736.0, 418.8, 1101.76),
    (738.0, 432.4, 1100.48),
    (740.0, 446.0, 1115.88),
    (742.0, 459.6, 1161.64),
    (744.0, 473.2, 1207.4),
    (746.0, 487.6, 1266.04),
    (748.0, 502.8, 1333.24),
    (750.0, 518.0, 1405.24),
    (752.0, 533.2, 1515.32),
    (754.0, 548.4, 1541.76),
    (756.0, 562.0, 1560.48),
    (758.0, 574.0, 1560.48),
    (760.0, 586.0, 1548.52),
    (762.0, 598.0, 1508.44),
    (764.0, 610.0, 1459.56),
    (766.0, 622.8, 1410.52),
    (768.0, 636.4, 1361.32),
    (770.0, 650.0, 1311.88),
    (772.0, 663.6, 1262.44),
    (774.0, 677.2, 1213.0),
    (776.0, 689.2, 1163.56),
    (778.0, 699.6, 1114.8),
    (780.0, 710.0, 1075.44),
];

fn interp_hb(lambda: f32) -> (f64, f64) {
    let t = HEMOGLOBIN;
    if lambda <= t[0].0 {
        return (t[0].1, t[0].2);
    }
    for w in t.windows(2) {
        if lambda <= w[1].0 {
            let a = ((lambda - w[0].0) / (w[1].0 - w[0].0)) as f64;
            return (
                w[0].1 + a * (w[1].1 - w[0].1),
                w[0].2 + a * (w[1].2 - w[0].2),
            );
        }
    }
    let l = t[t.len() - 1];
    (l.1, l.2)
}

/// Absorption coefficient of whole blood (150 g/L hemoglobin) at oxygenation S, mm^-1.
pub fn mu_a_blood(lambda: f32, oxygenation: f64) -> f64 {
    let (oxy, deoxy) = interp_hb(lambda);
    let eps = oxygenation * oxy + (1.0 - oxygenation) * deoxy;
    2.303 * eps * 150.0 / 64500.0 / 10.0
}

/// Absorption coefficient of melanosomes, mm^-1 (Jacques' power law).
pub fn mu_a_melanin(lambda: f32) -> f64 {
    6.6e11 * (lambda as f64).powf(-3.33) / 10.0
}

/// Baseline absorption of skin without blood or melanin, mm^-1.
pub fn mu_a_baseline(lambda: f32) -> f64 {
    (0.244 + 85.3 * (-(lambda as f64 - 154.0) / 66.2).exp()) / 10.0
}

/// Reduced scattering coefficient of the dermis, mm^-1.
pub fn mu_s_prime_dermis(lambda: f32) -> f64 {
    46.0 * (lambda as f64 / 500.0).powf(-1.421) / 10.0
}

/// Pigment concentrations of a skin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SkinParams {
    pub melanin: f64,
    pub blood: f64,
    pub oxygenation: f64,
    pub epidermis_mm: f64,
}

impl Default for SkinParams {
    fn default() -> Self {
        SkinParams {
            melanin: 0.03,
            blood: 0.02,
            oxygenation: 0.75,
            epidermis_mm: 0.08,
        }
    }
}

const SKIN_ETA: f64 = 1.4;

/// Spectral reflectance of the two-layer skin at `lambda` (nm), in [0, 1].
pub fn skin_reflectance(p: &SkinParams, lambda: f32) -> f64 {
    let base = mu_a_baseline(lambda);
    let epi = p.melanin * mu_a_melanin(lambda) + (1.0 - p.melanin) * base;
    let derm = p.blood * mu_a_blood(lambda, p.oxygenation) + (1.0 - p.blood) * base;
    let rd = Dipole::new(mu_s_prime_dermis(lambda), derm, SKIN_ETA)
        .map(|d| d.total_rd())
        .unwrap_or(0.0);
    let te = (-3.0 * epi * p.epidermis_mm).exp();
    let f0 = ((SKIN_ETA - 1.0) / (SKIN_ETA + 1.0)).powi(2);
    (f0 + (1.0 - f0) * te * rd).clamp(0.0, 1.0)
}

/// The linear sRGB colour of the skin under D65.
pub fn skin_srgb(p: &SkinParams) -> [f64; 3] {
    lustre_core::color::reflectance_to_srgb(|l| skin_reflectance(p, l))
}

// ---------------------------------------------------------------------------------------
// Part 2: Tsumura's decomposition.

/// Why an image cannot be decomposed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SkinError {
    #[error("image buffer has {got} pixels, expected {width} x {height} = {}", width * height)]
    Size {
        width: usize,
        height: usize,
        got: usize,
    },
    #[error("pixel ({x}, {y}) is {value}: the input must be finite, non-negative linear RGB")]
    NotLinear { x: usize, y: usize, value: f32 },
    #[error("pixel ({x}, {y}) has value {value} > 1: scale linear RGB to [0, 1] (white = 1)")]
    AboveOne { x: usize, y: usize, value: f32 },
    #[error("only {usable} of {total} pixels are usable skin (others clipped at >= 0.995 or darker than 0.004 in a channel); need 25% and at least 64")]
    TooFewSkinPixels { usable: usize, total: usize },
    #[error("median red {r:.3} is below median blue {b:.3}: this does not look like white-balanced skin")]
    NotSkin { r: f32, b: f32 },
    #[error("the pigment variation is too small or one-dimensional for ICA (covariance eigenvalues {0:e}, {1:e}); give the pigment vectors instead")]
    Degenerate(f64, f64),
    #[error("the given pigment vectors are parallel once shading is removed")]
    ParallelVectors,
    #[error("{0}")]
    Io(String),
}

/// Pigment colour vectors in optical-density space (R, G, B).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PigmentVectors {
    pub melanin: [f64; 3],
    pub hemoglobin: [f64; 3],
}

impl PigmentVectors {
    /// References from the absorption spectra at 630 / 532 / 465 nm (unit length), used to
    /// label and orient ICA's components.
    pub fn reference() -> PigmentVectors {
        let ls = [630.0, 532.0, 465.0];
        let norm = |v: [f64; 3]| {
            let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            v.map(|x| x / n)
        };
        PigmentVectors {
            melanin: norm(ls.map(mu_a_melanin)),
            hemoglobin: norm(ls.map(|l| mu_a_blood(l, 0.75))),
        }
    }
}

/// The result of [`decompose`]: per-pixel maps (row-major), the mask of usable pixels, and
/// the pigment vectors used (3D; from ICA they lie in the plane orthogonal to (1, 1, 1)).
#[derive(Clone, Debug, PartialEq)]
pub struct Decomposition {
    pub width: usize,
    pub height: usize,
    pub melanin: Vec<f64>,
    pub hemoglobin: Vec<f64>,
    pub shading: Vec<f64>,
    pub valid: Vec<bool>,
    pub vectors: PigmentVectors,
}

// An orthonormal basis of the plane orthogonal to (1, 1, 1).
const E1: [f64; 3] = [
    std::f64::consts::FRAC_1_SQRT_2,
    -std::f64::consts::FRAC_1_SQRT_2,
    0.0,
];
const E2: [f64; 3] = [
    0.408_248_290_463_863,
    0.408_248_290_463_863,
    -0.816_496_580_927_726,
];

fn dot3(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn project(d: [f64; 3]) -> [f64; 2] {
    [dot3(d, E1), dot3(d, E2)]
}

fn embed(p: [f64; 2]) -> [f64; 3] {
    [0, 1, 2].map(|k| p[0] * E1[k] + p[1] * E2[k])
}

const CLIP: f32 = 0.995;
const DARK: f32 = 0.004;

fn validate(img: &[[f32; 3]], width: usize, height: usize) -> Result<Vec<bool>, SkinError> {
    if img.len() != width * height || img.is_empty() {
        return Err(SkinError::Size {
            width,
            height,
            got: img.len(),
        });
    }
    let mut valid = Vec::with_capacity(img.len());
    for (i, p) in img.iter().enumerate() {
        for &v in p {
            if !v.is_finite() || v < 0.0 {
                return Err(SkinError::NotLinear {
                    x: i % width,
                    y: i / width,
                    value: v,
                });
            }
            if v > 1.0 + 1e-6 {
                return Err(SkinError::AboveOne {
                    x: i % width,
                    y: i / width,
                    value: v,
                });
            }
        }
        valid.push(p.iter().all(|v| (DARK..CLIP).contains(v)));
    }
    let usable = valid.iter().filter(|&&v| v).count();
    if usable < 64 || usable * 4 < img.len() {
        return Err(SkinError::TooFewSkinPixels {
            usable,
            total: img.len(),
        });
    }
    let median = |c: usize| {
        let mut v: Vec<f32> = img
            .iter()
            .zip(&valid)
            .filter(|(_, &ok)| ok)
            .map(|(p, _)| p[c])
            .collect();
        let k = v.len() / 2;
        *v.select_nth_unstable_by(k, |a, b| a.total_cmp(b)).1
    };
    let (r, b) = (median(0), median(2));
    if r < b {
        return Err(SkinError::NotSkin { r, b });
    }
    Ok(valid)
}

fn density(p: [f32; 3]) -> [f64; 3] {
    p.map(|v| -(v as f64).ln())
}

/// FastICA on 2D points (Hyvarinen 1999, symmetric-free: one unit, the second orthogonal),
/// with the logcosh contrast (g = tanh) and a fixed start: deterministic. Returns the two
/// mixing columns (unit length) in the original 2D coordinates.
pub fn fast_ica_2d(points: &[[f64; 2]]) -> Result<[[f64; 2]; 2], SkinError> {
    let n = points.len() as f64;
    let mean = points
        .iter()
        .fold([0.0; 2], |a, p| [a[0] + p[0] / n, a[1] + p[1] / n]);
    let (mut cxx, mut cxy, mut cyy) = (0.0, 0.0, 0.0);
    for p in points {
        let (x, y) = (p[0] - mean[0], p[1] - mean[1]);
        cxx += x * x / n;
        cxy += x * y / n;
        cyy += y * y / n;
    }
    // Eigen-decomposition of the 2x2 covariance.
    let tr = cxx + cyy;
    let det = cxx * cyy - cxy * cxy;
    let disc = (tr * tr / 4.0 - det).max(0.0).sqrt();
    let (l1, l2) = (tr / 2.0 + disc, tr / 2.0 - disc);
    if !(l2 > 1e-10 && l2 > 1e-6 * l1) {
        return Err(SkinError::Degenerate(l1, l2));
    }
    let v1 = if cxy.abs() > 1e-300 {
        let v = [l1 - cyy, cxy];
        let m = (v[0] * v[0] + v[1] * v[1]).sqrt();
        [v[0] / m, v[1] / m]
    } else if cxx >= cyy {
        [1.0, 0.0]
    } else {
        [0.0, 1.0]
    };
    let v2 = [-v1[1], v1[0]];
    let (s1, s2) = (l1.sqrt(), l2.sqrt());
    // Whitened z = D^{-1/2} E^T (p - mean).
    let z: Vec<[f64; 2]> = points
        .iter()
        .map(|p| {
            let (x, y) = (p[0] - mean[0], p[1] - mean[1]);
            [(v1[0] * x + v1[1] * y) / s1, (v2[0] * x + v2[1] * y) / s2]
        })
        .collect();
    // One-unit fixed point: w <- E[z tanh(w.z)] - E[1 - tanh^2(w.z)] w, normalised. Start
    // at 45 degrees (an axis start can sit on a saddle for symmetric sources).
    let mut w = [
        std::f64::consts::FRAC_1_SQRT_2,
        std::f64::consts::FRAC_1_SQRT_2,
    ];
    for _ in 0..500 {
        let (mut a, mut gp) = ([0.0; 2], 0.0);
        for q in &z {
            let u = w[0] * q[0] + w[1] * q[1];
            let t = u.tanh();
            a[0] += q[0] * t;
            a[1] += q[1] * t;
            gp += 1.0 - t * t;
        }
        let mut nw = [a[0] / n - gp / n * w[0], a[1] / n - gp / n * w[1]];
        let m = (nw[0] * nw[0] + nw[1] * nw[1]).sqrt();
        if !(m > 0.0) {
            break;
        }
        nw = [nw[0] / m, nw[1] / m];
        let c = (nw[0] * w[0] + nw[1] * w[1]).abs();
        w = nw;
        if 1.0 - c < 1e-12 {
            break;
        }
    }
    let w2 = [-w[1], w[0]];
    // Mixing columns in whitened space are the rows of the orthogonal W; back to the plane
    // coordinates with E D^{1/2}.
    let unwhite = |u: [f64; 2]| {
        let a = [s1 * u[0], s2 * u[1]];
        let c = [v1[0] * a[0] + v2[0] * a[1], v1[1] * a[0] + v2[1] * a[1]];
        let m = (c[0] * c[0] + c[1] * c[1]).sqrt();
        [c[0] / m, c[1] / m]
    };
    Ok([unwhite(w), unwhite(w2)])
}

/// Decompose a linear-RGB skin image into melanin, hemoglobin and shading. With `vectors`
/// None the pigment vectors are estimated by ICA; otherwise those are used.
pub fn decompose(
    img: &[[f32; 3]],
    width: usize,
    height: usize,
    vectors: Option<PigmentVectors>,
) -> Result<Decomposition, SkinError> {
    let valid = validate(img, width, height)?;
    let vectors = match vectors {
        Some(v) => v,
        None => {
            let pts: Vec<[f64; 2]> = img
                .iter()
                .zip(&valid)
                .filter(|(_, &ok)| ok)
                .map(|(p, _)| project(density(*p)))
                .collect();
            let cols = fast_ica_2d(&pts)?;
            let r = PigmentVectors::reference();
            let (rm, rh) = (project(r.melanin), project(r.hemoglobin));
            let d2 = |a: [f64; 2], b: [f64; 2]| a[0] * b[0] + a[1] * b[1];
            // Assign by the better total alignment, then orient along the references.
            let keep = d2(cols[0], rm).abs() + d2(cols[1], rh).abs()
                >= d2(cols[1], rm).abs() + d2(cols[0], rh).abs();
            let (mut m, mut h) = if keep {
                (cols[0], cols[1])
            } else {
                (cols[1], cols[0])
            };
            if d2(m, rm) < 0.0 {
                m = [-m[0], -m[1]];
            }
            if d2(h, rh) < 0.0 {
                h = [-h[0], -h[1]];
            }
            PigmentVectors {
                melanin: embed(m),
                hemoglobin: embed(h),
            }
        }
    };
    let (pm, ph) = (project(vectors.melanin), project(vectors.hemoglobin));
    let det = pm[0] * ph[1] - pm[1] * ph[0];
    let scale = (pm[0].hypot(pm[1]) * ph[0].hypot(ph[1])).max(1e-300);
    if !(det.abs() > 1e-6 * scale) {
        return Err(SkinError::ParallelVectors);
    }
    let n = img.len();
    let (mut mel, mut hem, mut sh) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for i in 0..n {
        if !valid[i] {
            continue;
        }
        let d = density(img[i]);
        let p = project(d);
        // Solve p = m pm + h ph (Cramer).
        let m = (p[0] * ph[1] - p[1] * ph[0]) / det;
        let h = (pm[0] * p[1] - pm[1] * p[0]) / det;
        let rest: Vec<f64> = (0..3)
            .map(|k| d[k] - m * vectors.melanin[k] - h * vectors.hemoglobin[k])
            .collect();
        mel[i] = m;
        hem[i] = h;
        sh[i] = rest.iter().sum::<f64>() / 3.0;
    }
    Ok(Decomposition {
        width,
        height,
        melanin: mel,
        hemoglobin: hem,
        shading: sh,
        valid,
        vectors,
    })
}

/// Density scales for [`synthesize`]: 1 = unchanged. Tanning: melanin > 1; flushing:
/// hemoglobin > 1. `shading` scales the shading density (1 keeps the lighting).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scales {
    pub melanin: f64,
    pub hemoglobin: f64,
    pub shading: f64,
}

impl Default for Scales {
    fn default() -> Self {
        Scales {
            melanin: 1.0,
            hemoglobin: 1.0,
            shading: 1.0,
        }
    }
}

/// Rebuild linear RGB from the maps: exp(-(k_m m sigma_m + k_h h sigma_h + k_s s (1,1,1))).
/// Masked pixels come back from `original` when given (else black). Values are not clamped.
pub fn synthesize(
    dec: &Decomposition,
    scales: Scales,
    original: Option<&[[f32; 3]]>,
) -> Vec<[f32; 3]> {
    let v = dec.vectors;
    (0..dec.melanin.len())
        .map(|i| {
            if !dec.valid[i] {
                return original.map(|o| o[i]).unwrap_or([0.0; 3]);
            }
            let (m, h, s) = (
                dec.melanin[i] * scales.melanin,
                dec.hemoglobin[i] * scales.hemoglobin,
                dec.shading[i] * scales.shading,
            );
            [0, 1, 2].map(|k| (-(m * v.melanin[k] + h * v.hemoglobin[k] + s)).exp() as f32)
        })
        .collect()
}

/// Read a PNG as linear RGB in [0, 1]; `srgb_encoded` decodes the sRGB transfer function
/// (8-bit PNGs usually are encoded; the decomposition needs linear values).
pub fn read_png(
    path: &Path,
    srgb_encoded: bool,
) -> Result<(Vec<[f32; 3]>, usize, usize), SkinError> {
    let img = image::open(path)
        .map_err(|e| SkinError::Io(format!("cannot read {}: {e}", path.display())))?;
    let rgb = img.to_rgb32f();
    let (w, h) = (rgb.width() as usize, rgb.height() as usize);
    let px = rgb
        .pixels()
        .map(|p| {
            let c = [p.0[0], p.0[1], p.0[2]];
            if srgb_encoded {
                c.map(lustre_core::film::srgb_decode)
            } else {
                c
            }
        })
        .collect();
    Ok((px, w, h))
}

/// Write a density map as an 8-bit grey PNG, mapping [lo, hi] to [0, 255] (masked: 0).
pub fn write_map_png(
    path: &Path,
    dec: &Decomposition,
    map: &[f64],
    lo: f64,
    hi: f64,
) -> Result<(), SkinError> {
    let bytes: Vec<u8> = map
        .iter()
        .zip(&dec.valid)
        .map(|(&v, &ok)| {
            if ok {
                (((v - lo) / (hi - lo)).clamp(0.0, 1.0) * 255.0).round() as u8
            } else {
                0
            }
        })
        .collect();
    image::save_buffer(
        path,
        &bytes,
        dec.width as u32,
        dec.height as u32,
        image::ExtendedColorType::L8,
    )
    .map_err(|e| SkinError::Io(format!("cannot write {}: {e}", path.display())))
}

/// Write a decomposition to a folder, as the `lustre skin decompose` command does: the three
/// maps as linear single-value OpenEXR images (`melanin.exr`, `hemoglobin.exr`,
/// `shading.exr`; NaN where a pixel was not usable), the input as `original.exr` (so that
/// masked pixels come back unchanged), the pigment vectors as `vectors.txt`, and 8-bit
/// previews of the two pigment maps (`melanin.png`, `hemoglobin.png`, scaled to their range).
pub fn save_decomposition(
    dir: &Path,
    dec: &Decomposition,
    original: &[[f32; 3]],
) -> Result<(), SkinError> {
    use lustre_core::film::Film;
    std::fs::create_dir_all(dir)
        .map_err(|e| SkinError::Io(format!("cannot create {}: {e}", dir.display())))?;
    let io = |e: lustre_core::film::FilmError| SkinError::Io(e.to_string());
    let (w, h) = (dec.width as u32, dec.height as u32);
    let map_film = |map: &[f64]| Film {
        width: w,
        height: h,
        pixels: map
            .iter()
            .zip(&dec.valid)
            .map(|(&v, &ok)| if ok { [v as f32; 3] } else { [f32::NAN; 3] })
            .collect(),
    };
    map_film(&dec.melanin)
        .write_exr(&dir.join("melanin.exr"))
        .map_err(io)?;
    map_film(&dec.hemoglobin)
        .write_exr(&dir.join("hemoglobin.exr"))
        .map_err(io)?;
    map_film(&dec.shading)
        .write_exr(&dir.join("shading.exr"))
        .map_err(io)?;
    Film {
        width: w,
        height: h,
        pixels: original.to_vec(),
    }
    .write_exr(&dir.join("original.exr"))
    .map_err(io)?;
    let v = dec.vectors;
    let text = format!(
        "# pigment colour vectors in optical-density space (R, G, B)\nmelanin = {} {} {}\nhemoglobin = {} {} {}\n",
        v.melanin[0], v.melanin[1], v.melanin[2], v.hemoglobin[0], v.hemoglobin[1], v.hemoglobin[2]
    );
    std::fs::write(dir.join("vectors.txt"), text)
        .map_err(|e| SkinError::Io(format!("cannot write vectors.txt: {e}")))?;
    for (name, map) in [("melanin", &dec.melanin), ("hemoglobin", &dec.hemoglobin)] {
        let (lo, hi) = map
            .iter()
            .zip(&dec.valid)
            .filter(|(_, &ok)| ok)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (&v, _)| {
                (lo.min(v), hi.max(v))
            });
        let (lo, hi) = if lo < hi { (lo, hi) } else { (0.0, 1.0) };
        write_map_png(&dir.join(format!("{name}.png")), dec, map, lo, hi)?;
    }
    Ok(())
}

/// Read back what [`save_decomposition`] wrote: the decomposition and the original image.
pub fn load_decomposition(dir: &Path) -> Result<(Decomposition, Vec<[f32; 3]>), SkinError> {
    use lustre_core::film::Film;
    let read =
        |name: &str| Film::read_exr(&dir.join(name)).map_err(|e| SkinError::Io(e.to_string()));
    let (m, hb, sh, orig) = (
        read("melanin.exr")?,
        read("hemoglobin.exr")?,
        read("shading.exr")?,
        read("original.exr")?,
    );
    for f in [&hb, &sh, &orig] {
        if (f.width, f.height) != (m.width, m.height) {
            return Err(SkinError::Io(format!(
                "{}: the maps have different sizes",
                dir.display()
            )));
        }
    }
    let path = dir.join("vectors.txt");
    let text = std::fs::read_to_string(&path)
        .map_err(|e| SkinError::Io(format!("cannot read {}: {e}", path.display())))?;
    let mut vectors = [None, None];
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let bad = || {
            SkinError::Io(format!(
                "{}:{}: expected `name = x y z`",
                path.display(),
                n + 1
            ))
        };
        let (key, rest) = line.split_once('=').ok_or_else(bad)?;
        let vals: Vec<f64> = rest
            .split_whitespace()
            .map(|t| t.parse::<f64>().map_err(|_| bad()))
            .collect::<Result<_, _>>()?;
        if vals.len() != 3 || vals.iter().any(|v| !v.is_finite()) {
            return Err(bad());
        }
        let slot = match key.trim() {
            "melanin" => 0,
            "hemoglobin" => 1,
            _ => return Err(bad()),
        };
        vectors[slot] = Some([vals[0], vals[1], vals[2]]);
    }
    let (Some(melanin), Some(hemoglobin)) = (vectors[0], vectors[1]) else {
        return Err(SkinError::Io(format!(
            "{}: needs both melanin and hemoglobin",
            path.display()
        )));
    };
    let valid: Vec<bool> = m.pixels.iter().map(|p| p[0].is_finite()).collect();
    let take = |f: &Film| -> Vec<f64> {
        f.pixels
            .iter()
            .map(|p| if p[0].is_finite() { p[0] as f64 } else { 0.0 })
            .collect()
    };
    Ok((
        Decomposition {
            width: m.width as usize,
            height: m.height as usize,
            melanin: take(&m),
            hemoglobin: take(&hb),
            shading: take(&sh),
            valid,
            vectors: PigmentVectors {
                melanin,
                hemoglobin,
            },
        },
        orig.pixels,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use lustre_core::sampling::Rng;

    #[test]
    fn hemoglobin_table_matches_prahls_peaks() {
        // Spot checks against omlc.org/spectra/hemoglobin/summary.html: the Soret peaks of
        // HbO2 (414 nm) and Hb (432-434 nm), the HbO2 Q bands (542, 576 nm), the isosbestic
        // neighbourhood near 500 nm, and the ends of the range.
        let at = |l: f32| *HEMOGLOBIN.iter().find(|r| r.0 == l).expect("tabulated");
        assert_eq!(at(414.0), (414.0, 524280.0, 342596.0));
        assert_eq!(at(432.0).2, 552160.0);
        assert_eq!(at(542.0).1, 53292.0);
        assert_eq!(at(576.0).1, 55540.0);
        assert_eq!(at(500.0), (500.0, 20932.8, 20862.0));
        assert_eq!(at(380.0), (380.0, 109564.0, 145232.0));
        assert_eq!(at(780.0), (780.0, 710.0, 1075.44));
        assert_eq!(HEMOGLOBIN.len(), 201);
        assert!(HEMOGLOBIN.windows(2).all(|w| w[1].0 - w[0].0 == 2.0));
        // In the red, deoxy-hemoglobin absorbs about 10x more than oxy-hemoglobin.
        let r = at(660.0);
        assert!(r.2 / r.1 > 9.0);
    }

    fn norm(v: [f64; 3]) -> [f64; 3] {
        let n = dot3(v, v).sqrt();
        v.map(|x| x / n)
    }

    /// Known vectors (in the spirit of Tsumura's: melanin rising to blue, hemoglobin peaking
    /// in green), with grey parts.
    fn truth() -> PigmentVectors {
        PigmentVectors {
            melanin: norm([0.35, 0.6, 0.9]),
            hemoglobin: norm([0.15, 0.85, 0.5]),
        }
    }

    /// A synthetic skin image from independent, non-Gaussian maps.
    fn synthetic(w: usize, h: usize) -> (Vec<[f32; 3]>, Vec<f64>, Vec<f64>, Vec<f64>) {
        let v = truth();
        let mut rng = Rng::new(4, 4);
        let (mut img, mut ms, mut hs, mut ss) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for y in 0..h {
            for x in 0..w {
                // Melanin: uniform freckle-like texture; hemoglobin: blotches (squared
                // uniform, skewed); shading: a smooth gradient.
                let m = 0.2 + 0.5 * rng.uniform_f64();
                let u = rng.uniform_f64();
                let hh = 0.1 + 0.6 * u * u;
                let s = 0.2 + 0.4 * (x as f64 / w as f64) + 0.1 * (y as f64 / h as f64);
                let p = [0, 1, 2]
                    .map(|k| (-(m * v.melanin[k] + hh * v.hemoglobin[k] + s)).exp() as f32);
                img.push(p);
                ms.push(m);
                hs.push(hh);
                ss.push(s);
            }
        }
        (img, ms, hs, ss)
    }

    fn corr(a: &[f64], b: &[f64]) -> f64 {
        let n = a.len() as f64;
        let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
        let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
        for i in 0..a.len() {
            sab += (a[i] - ma) * (b[i] - mb);
            saa += (a[i] - ma).powi(2);
            sbb += (b[i] - mb).powi(2);
        }
        sab / (saa * sbb).sqrt()
    }

    #[test]
    fn given_vectors_recover_maps_exactly() {
        let (img, ms, hs, ss) = synthetic(64, 64);
        let d = decompose(&img, 64, 64, Some(truth())).unwrap();
        for i in 0..img.len() {
            assert!((d.melanin[i] - ms[i]).abs() < 1e-4);
            assert!((d.hemoglobin[i] - hs[i]).abs() < 1e-4);
            assert!((d.shading[i] - ss[i]).abs() < 1e-4);
        }
    }

    /// Stated tolerance: ICA finds each projected pigment direction within 2 degrees, and the
    /// recovered maps correlate with the truth at >= 0.995.
    #[test]
    fn ica_recovers_directions_and_maps() {
        let (img, ms, hs, _) = synthetic(96, 96);
        let d = decompose(&img, 96, 96, None).unwrap();
        let t = truth();
        for (got, want) in [
            (d.vectors.melanin, t.melanin),
            (d.vectors.hemoglobin, t.hemoglobin),
        ] {
            let (g, w) = (project(got), project(want));
            let c = (g[0] * w[0] + g[1] * w[1]) / (g[0].hypot(g[1]) * w[0].hypot(w[1]));
            assert!(
                c > 2f64.to_radians().cos(),
                "direction off by {} deg",
                c.acos().to_degrees()
            );
        }
        assert!(corr(&d.melanin, &ms) > 0.995, "{}", corr(&d.melanin, &ms));
        assert!(
            corr(&d.hemoglobin, &hs) > 0.995,
            "{}",
            corr(&d.hemoglobin, &hs)
        );
    }

    #[test]
    fn scaling_intensity_changes_only_shading() {
        let (img, ..) = synthetic(64, 64);
        let a = decompose(&img, 64, 64, None).unwrap();
        let dim: Vec<[f32; 3]> = img.iter().map(|p| p.map(|v| v * 0.5)).collect();
        let b = decompose(&dim, 64, 64, None).unwrap();
        for i in 0..img.len() {
            assert!((a.melanin[i] - b.melanin[i]).abs() < 1e-5);
            assert!((a.hemoglobin[i] - b.hemoglobin[i]).abs() < 1e-5);
            assert!((b.shading[i] - a.shading[i] - 2f64.ln()).abs() < 1e-5);
        }
    }

    #[test]
    fn round_trip_is_identity() {
        let (mut img, ..) = synthetic(64, 64);
        img[5] = [1.0, 1.0, 1.0]; // a clipped pixel: masked, passed through
        let d = decompose(&img, 64, 64, None).unwrap();
        assert!(!d.valid[5]);
        let back = synthesize(&d, Scales::default(), Some(&img));
        for i in 0..img.len() {
            for k in 0..3 {
                assert!((back[i][k] - img[i][k]).abs() < 1e-5 * img[i][k].max(1e-3));
            }
        }
        // Tanning darkens every valid pixel, most in the blue.
        let tan = synthesize(
            &d,
            Scales {
                melanin: 1.5,
                ..Default::default()
            },
            Some(&img),
        );
        assert!(tan[100][2] < img[100][2] && tan[100][2] / img[100][2] < tan[100][0] / img[100][0]);
    }

    #[test]
    fn saved_decomposition_reads_back_and_synthesizes_the_same() {
        let (mut img, ..) = synthetic(32, 24);
        img[7] = [1.0, 1.0, 1.0];
        let d = decompose(&img, 32, 24, None).unwrap();
        let dir = std::env::temp_dir().join(format!("lustre-skin-{}", std::process::id()));
        save_decomposition(&dir, &d, &img).unwrap();
        let (back, orig) = load_decomposition(&dir).unwrap();
        assert_eq!(back.valid, d.valid);
        assert_eq!(orig, img);
        let a = synthesize(&d, Scales::default(), Some(&img));
        let b = synthesize(&back, Scales::default(), Some(&orig));
        for (p, q) in a.iter().zip(&b) {
            for k in 0..3 {
                // EXR keeps f32: the maps round-trip to float precision.
                assert!((p[k] - q[k]).abs() < 1e-5, "{p:?} vs {q:?}");
            }
        }
        assert!(load_decomposition(&dir.join("missing")).is_err());
    }

    #[test]
    fn refuses_unusable_images() {
        let (img, ..) = synthetic(32, 32);
        assert!(matches!(
            decompose(&img, 31, 32, None),
            Err(SkinError::Size { .. })
        ));
        let mut hdr = img.clone();
        hdr[3][1] = 2.0;
        assert!(matches!(
            decompose(&hdr, 32, 32, None),
            Err(SkinError::AboveOne { .. })
        ));
        let mut nan = img.clone();
        nan[3][1] = f32::NAN;
        assert!(matches!(
            decompose(&nan, 32, 32, None),
            Err(SkinError::NotLinear { .. })
        ));
        let dark = vec![[0.001f32, 0.001, 0.001]; 1024];
        assert!(matches!(
            decompose(&dark, 32, 32, None),
            Err(SkinError::TooFewSkinPixels { .. })
        ));
        let blue: Vec<[f32; 3]> = img.iter().map(|p| [p[2], p[1], p[0]]).collect();
        assert!(matches!(
            decompose(&blue, 32, 32, None),
            Err(SkinError::NotSkin { .. })
        ));
        let flat = vec![[0.6f32, 0.4, 0.3]; 1024];
        assert!(matches!(
            decompose(&flat, 32, 32, None),
            Err(SkinError::Degenerate(..))
        ));
    }

    #[test]
    fn skin_tones_pale_to_dark() {
        let mut prev = f64::INFINITY;
        for mel in [0.01, 0.05, 0.12, 0.25, 0.43] {
            let c = skin_srgb(&SkinParams {
                melanin: mel,
                ..Default::default()
            });
            let y = 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
            assert!(y < prev, "melanin {mel}: Y {y}");
            assert!(
                c[0] > c[1] && c[1] > c[2] && c[2] > 0.0,
                "melanin {mel}: {c:?}"
            );
            prev = y;
        }
        let pale = skin_srgb(&SkinParams {
            melanin: 0.01,
            ..Default::default()
        });
        assert!(pale[0] > 0.3, "{pale:?}");
        // More blood, redder: green drops relative to red.
        let flushed = skin_srgb(&SkinParams {
            blood: 0.06,
            ..Default::default()
        });
        let normal = skin_srgb(&SkinParams::default());
        assert!(flushed[1] / flushed[0] < normal[1] / normal[0]);
    }
}
