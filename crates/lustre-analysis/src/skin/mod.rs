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
//!   with eta = 1.4 ([`Dipole::total_rd`](lustre_models::bssrdf::dipole::Dipole::total_rd));
//!   epidermis transmission T_e = e^{-mu_a,epi d_e} in (collimated) times e^{-2 mu_a,epi d_e}
//!   out (diffuse light's mean path is twice the thickness); plus the surface's Fresnel
//!   reflection at normal incidence.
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

// `!(x > 0.0)` is used on purpose: it refuses NaN as well as non-positive values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod decompose;
mod pigments;
#[cfg(test)]
mod tests;

pub use decompose::*;
pub use pigments::*;
