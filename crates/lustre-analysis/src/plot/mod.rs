//! Plots of reflection models: polar plots in the plane of incidence, 3D lobes, directional
//! albedo, the theta_h / theta_d image slice, a lit sphere, model cards and data-vs-fit.
//!
//! Each plot is one function taking a plain options struct; it writes PNG or SVG (chosen by
//! the output's extension) and returns the numbers it drew, so tests check values, not
//! pixels. The `*_data` functions compute the same numbers without drawing.
//!
//! **Drawing.** [plotters](https://crates.io/crates/plotters) with its SVG and bitmap
//! backends; PNG files are encoded with the `image` crate. Text is set in DejaVu Sans
//! (Bitstream Vera licence, `fonts/LICENSE-DejaVu.txt`), embedded in the library and
//! registered with plotters' `ab_glyph` font support, so output does not depend on the fonts
//! installed. SVG files name the font family `sans-serif`.
//!
//! **Geometry.** The plane of incidence is the x-z plane of the local frame. The light comes
//! from the left: w_i = (-sin theta_i, 0, cos theta_i). The viewer direction is
//! w_o = (sin theta_o, 0, cos theta_o) with the signed theta_o in [-90, 90] degrees, so the
//! mirror direction is theta_o = +theta_i and negative angles are back towards the light.
//!
//! **Colours.** Lines use the Okabe-Ito colour-blind-safe palette ([`PALETTE`]); images use
//! a viridis-like perceptually ordered map ([`colormap`]).

use crate::fit::LoadedData;
use crate::measured::{from_half_diff, sph, to_vec3, write_lab_file as write_file};
use crate::{AnalysisError, ModelSpec, Result, Subject};
use lustre_core::brdf::EvalContext;
use lustre_core::math::{Frame, Vec3};
use lustre_core::shading::Convention;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::sync::Once;

pub mod htsg;
pub mod spectral;

mod albedo_curve;
mod figure;
mod fit_overlay;
mod half_diff_slice;
mod lit_sphere;
mod lobe;
mod model_card;
mod polar_plot;

pub use albedo_curve::{
    accurate_albedo, albedo, albedo_csv, albedo_data, draw_albedo, AlbedoOptions, AlbedoSeries,
};
pub use fit_overlay::{data_vs_fit, in_plane_data, InPlaneData};
pub use half_diff_slice::{slice, slice_data, SliceData, SliceOptions};
pub use lit_sphere::{aces, sphere, sphere_data, SphereData, SphereOptions};
pub use lobe::{lobe3d, lobe_data, LobeData, LobeOptions, LOBE_MAX_THETA_DEG};
pub use model_card::{card, CardOptions};
pub use polar_plot::{
    draw_polar, monochromatic, plane_directions, polar, polar_data, PolarData, PolarOptions,
    PolarSeries,
};

use figure::*;
use lit_sphere::SphereFigure;
pub(crate) use polar_plot::build_all;
use polar_plot::{default_polar_title, plane_series, PolarFigure};

static FONT: &[u8] = include_bytes!("../../fonts/DejaVuSans.ttf");
static FONT_ONCE: Once = Once::new();

/// Register the embedded font with plotters (idempotent).
pub fn ensure_font() {
    FONT_ONCE.call_once(|| {
        for style in [FontStyle::Normal, FontStyle::Bold] {
            let _ = plotters::style::register_font("sans-serif", style, FONT);
        }
    });
}

/// The Okabe-Ito palette (M. Okabe and K. Ito, "Color Universal Design", 2002), in the
/// order lines take it: blue, vermillion, bluish green, reddish purple, orange, sky blue,
/// black, and a dark yellow in place of the palette's yellow (too light on white); then four
/// colours of the ColorBrewer "Dark2" and "Set1" sets for plots with many curves.
pub const PALETTE: [RGBColor; 12] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
    RGBColor(160, 140, 0),
    RGBColor(117, 112, 179),
    RGBColor(102, 166, 30),
    RGBColor(166, 86, 40),
    RGBColor(231, 41, 138),
];

/// The i-th line colour.
pub fn palette(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// A viridis-like colour map (t in [0, 1]), interpolated between nine samples of viridis
/// (van der Walt and Smith, matplotlib 2015).
pub fn colormap(t: f64) -> RGBColor {
    const STOPS: [(u8, u8, u8); 9] = [
        (68, 1, 84),
        (71, 44, 122),
        (59, 81, 139),
        (44, 113, 142),
        (33, 144, 141),
        (39, 173, 129),
        (92, 200, 99),
        (170, 220, 50),
        (253, 231, 37),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * 8.0;
    let i = (x.floor() as usize).min(7);
    let f = x - i as f64;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    let l = |p: u8, q: u8| (p as f64 + f * (q as f64 - p as f64)).round() as u8;
    RGBColor(l(a.0, b.0), l(a.1, b.1), l(a.2, b.2))
}

/// What the radius (or the y axis) of a plot shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Quantity {
    /// The bare BRDF f_r, 1/sr.
    #[default]
    Fr,
    /// f_r cos(theta_i): reflected radiance per unit incident radiance-solid-angle, 1/sr.
    FrCos,
    /// pi f_r cos(theta_i): the classic convention's I / I_light (for the lecture's models,
    /// exactly kd (N.L) + ks (R.V)^n).
    Intensity,
}

impl Quantity {
    pub fn parse(s: &str) -> Option<Quantity> {
        match s {
            "fr" | "f_r" => Some(Quantity::Fr),
            "fr_cos" | "frcos" | "f_r_cos" => Some(Quantity::FrCos),
            "intensity" | "classic" => Some(Quantity::Intensity),
            _ => None,
        }
    }
    pub fn label(self) -> &'static str {
        match self {
            Quantity::Fr => "f_r  [1/sr]",
            Quantity::FrCos => "f_r cos θi  [1/sr]",
            Quantity::Intensity => "I / I_light = π f_r cos θi",
        }
    }
    /// The factor applied to f_r for an incident cosine.
    #[inline]
    pub fn factor(self, cos_i: f64) -> f64 {
        match self {
            Quantity::Fr => 1.0,
            Quantity::FrCos => cos_i.max(0.0),
            Quantity::Intensity => PI * cos_i.max(0.0),
        }
    }
}

/// Which number of an RGB value a plot draws.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Channel {
    /// (r + g + b) / 3.
    #[default]
    Mean,
    /// Rec. 709 relative luminance.
    Luminance,
    Red,
    Green,
    Blue,
}

impl Channel {
    pub fn parse(s: &str) -> Option<Channel> {
        match s {
            "mean" => Some(Channel::Mean),
            "luminance" | "y" => Some(Channel::Luminance),
            "r" | "red" => Some(Channel::Red),
            "g" | "green" => Some(Channel::Green),
            "b" | "blue" => Some(Channel::Blue),
            _ => None,
        }
    }
    #[inline]
    pub fn pick(self, v: [f64; 3]) -> f64 {
        match self {
            Channel::Mean => (v[0] + v[1] + v[2]) / 3.0,
            Channel::Luminance => 0.2126 * v[0] + 0.7152 * v[1] + 0.0722 * v[2],
            Channel::Red => v[0],
            Channel::Green => v[1],
            Channel::Blue => v[2],
        }
    }
}

/// A colour for a wavelength in nm (a darkened version of the spectral hue, after Dan
/// Bruton's piecewise-linear approximation), so that curves at 450, 550 and 650 nm are blue,
/// green and red.
pub fn wavelength_color(nm: f64) -> RGBColor {
    let (r, g, b) = match nm {
        l if l < 440.0 => ((440.0 - l) / 60.0, 0.0, 1.0),
        l if l < 490.0 => (0.0, (l - 440.0) / 50.0, 1.0),
        l if l < 510.0 => (0.0, 1.0, (510.0 - l) / 20.0),
        l if l < 580.0 => ((l - 510.0) / 70.0, 1.0, 0.0),
        l if l < 645.0 => (1.0, (645.0 - l) / 65.0, 0.0),
        _ => (1.0, 0.0, 0.0),
    };
    // Darken (the pure hues are too light on white), green most.
    let c = |v: f64, k: f64| (v.clamp(0.0, 1.0) * k * 255.0).round() as u8;
    RGBColor(c(r, 0.85), c(g, 0.62), c(b, 0.85))
}

/// Linear or logarithmic radius / value axis.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum AxisScale {
    #[default]
    Linear,
    /// Logarithmic, showing this many decades below the (rounded-up) maximum.
    Log { decades: f64 },
}
