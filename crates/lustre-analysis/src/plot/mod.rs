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

static FONT: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");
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

// ---------------------------------------------------------------------------------------
// Output

type DResult<DB> = std::result::Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// Something that draws itself into a drawing area of any backend.
trait Figure {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DResult<DB>;
}

fn plot_err(path: &Path, e: impl std::fmt::Display) -> AnalysisError {
    AnalysisError::Plot {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// Draw a figure to PNG or SVG by the extension of `path`.
fn save(path: &Path, size: (u32, u32), fig: &impl Figure) -> Result<()> {
    ensure_font();
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    crate::measured::check_output_folder(path)?;
    match ext.as_str() {
        "svg" => {
            let mut svg = String::new();
            {
                let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
                root.fill(&WHITE).map_err(|e| plot_err(path, e))?;
                fig.draw(&root).map_err(|e| plot_err(path, e))?;
                root.present().map_err(|e| plot_err(path, e))?;
            }
            write_file(path, svg.as_bytes())
        }
        "png" => {
            let k = SUPERSAMPLE;
            let big = (size.0 * k, size.1 * k);
            let mut buf = vec![255u8; big.0 as usize * big.1 as usize * 3];
            let drawn = {
                let root = BitMapBackend::with_buffer(&mut buf, big).into_drawing_area();
                SCALE.with(|s| s.set(k as f64));
                let r = root
                    .fill(&WHITE)
                    .and_then(|_| fig.draw(&root))
                    .and_then(|_| root.present());
                SCALE.with(|s| s.set(1.0));
                r
            };
            drawn.map_err(|e| plot_err(path, e))?;
            let img = downsample(&buf, size, k);
            // Encoded in memory, then written in one checked call: the image crate's own
            // file writer loses the error of a small file on a full disk.
            let mut png = std::io::Cursor::new(Vec::new());
            img.write_to(&mut png, image::ImageFormat::Png)
                .map_err(|e| plot_err(path, e))?;
            write_file(path, png.get_ref())
        }
        other => Err(AnalysisError::Invalid(format!(
            "{}: unknown plot format '{other}' (use .png or .svg)",
            path.display()
        ))),
    }
}

/// Box-filter a `k`-times supersampled RGB buffer down to `size` (averaging sRGB values).
fn downsample(buf: &[u8], size: (u32, u32), k: u32) -> image::RgbImage {
    let bw = (size.0 * k) as usize;
    let mut out = image::RgbImage::new(size.0, size.1);
    let n = k * k;
    for y in 0..size.1 {
        for x in 0..size.0 {
            let mut acc = [0u32; 3];
            for dy in 0..k {
                for dx in 0..k {
                    let i = (((y * k + dy) as usize) * bw + (x * k + dx) as usize) * 3;
                    for c in 0..3 {
                        acc[c] += buf[i + c] as u32;
                    }
                }
            }
            out.put_pixel(x, y, image::Rgb(acc.map(|a| ((a + n / 2) / n) as u8)));
        }
    }
    out
}

thread_local! {
    /// Drawing scale: PNG figures are drawn at `SUPERSAMPLE` times their size and filtered
    /// down (antialiasing); every pixel measure in a figure goes through [`px`].
    static SCALE: std::cell::Cell<f64> = const { std::cell::Cell::new(1.0) };
}

/// PNG supersampling factor per axis.
const SUPERSAMPLE: u32 = 3;

fn scale() -> f64 {
    SCALE.with(|s| s.get())
}

/// A length in output pixels, in drawing pixels.
fn px(v: f64) -> f64 {
    v * scale()
}

fn pxi(v: f64) -> i32 {
    px(v).round() as i32
}

/// A stroke width in output pixels, in drawing pixels.
fn sw(v: u32) -> u32 {
    (v as f64 * scale()).round() as u32
}

fn font(size: f64) -> TextStyle<'static> {
    font_color(size, RGBColor(30, 30, 30))
}

fn font_color(size: f64, c: RGBColor) -> TextStyle<'static> {
    ("sans-serif", px(size)).into_font().color(&c)
}

/// Draw a title centred at the top and return the area below it.
fn with_title<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    size: f64,
) -> std::result::Result<DrawingArea<DB, Shift>, DrawingAreaErrorKind<DB::ErrorType>> {
    let (w, _) = area.dim_in_pixel();
    area.draw(&Text::new(
        title.to_string(),
        ((w / 2) as i32, pxi(12.0)),
        anchored(font(size), HPos::Center, VPos::Top),
    ))?;
    Ok(area.margin(pxi(size * 1.3 + 20.0), 0, 0, 0))
}

/// The house style of a line chart's axes: both axes described, integer labels on x, a
/// light grid; `text` is the axis description's font size (tick labels are 3 px smaller).
fn draw_line_axes<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    x_desc: &str,
    y_desc: &str,
    text: f64,
) -> DResult<DB> {
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_label_formatter(&fmt_int)
        .axis_desc_style(font(text))
        .label_style(font(text - 3.0))
        .light_line_style(RGBColor(240, 240, 240))
        .bold_line_style(GRID)
        .x_labels(10)
        .draw()
}

/// `text` broken into lines no wider than `max_w` pixels in `style`: at spaces, and inside a
/// word only when the word alone is too wide.
fn wrap_label<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    style: &TextStyle,
    max_w: i32,
) -> Vec<String> {
    let fits = |s: &str| {
        area.estimate_text_size(s, style)
            .map(|(w, _)| w as i32 <= max_w)
            .unwrap_or(true)
    };
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    for word in text.split(' ') {
        let candidate = if line.is_empty() {
            word.to_string()
        } else {
            format!("{line} {word}")
        };
        if fits(&candidate) {
            line = candidate;
            continue;
        }
        if !line.is_empty() {
            lines.push(std::mem::take(&mut line));
        }
        for ch in word.chars() {
            line.push(ch);
            if !fits(&line) && line.chars().count() > 1 {
                line.pop();
                lines.push(std::mem::replace(&mut line, ch.to_string()));
            }
        }
    }
    if !line.is_empty() || lines.is_empty() {
        lines.push(line);
    }
    lines
}

fn fmt_int(v: &f64) -> String {
    format!("{:.0}", v)
}

fn anchored(style: TextStyle<'static>, h: HPos, v: VPos) -> TextStyle<'static> {
    style.pos(Pos::new(h, v))
}

const GRID: RGBColor = RGBColor(215, 215, 215);
const INK: RGBColor = RGBColor(40, 40, 40);
const MUTED: RGBColor = RGBColor(110, 110, 110);

/// A "nice" number near x (1, 2, 2.5, 5 times a power of ten), rounding up or to nearest.
fn nice(x: f64, round: bool) -> f64 {
    if x.is_nan() || x <= 0.0 || !x.is_finite() {
        return 1.0;
    }
    let e = x.log10().floor();
    let f = x / 10f64.powf(e);
    let n = if round {
        if f < 1.5 {
            1.0
        } else if f < 2.25 {
            2.0
        } else if f < 3.5 {
            2.5
        } else if f < 7.5 {
            5.0
        } else {
            10.0
        }
    } else if f <= 1.0 {
        1.0
    } else if f <= 2.0 {
        2.0
    } else if f <= 2.5 {
        2.5
    } else if f <= 5.0 {
        5.0
    } else {
        10.0
    };
    n * 10f64.powf(e)
}

fn fmt_tick(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if (0.001..10000.0).contains(&a) {
        let s = format!("{:.4}", v);
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        format!("{v:.0e}")
    }
}

fn fmt_decade(e: i32) -> String {
    match e {
        0 => "1".into(),
        1 => "10".into(),
        -1 => "0.1".into(),
        -2 => "0.01".into(),
        _ => format!("1e{e}"),
    }
}

// ---------------------------------------------------------------------------------------
// Polar plot in the plane of incidence

/// Options of [`polar`].
#[derive(Clone, Debug)]
pub struct PolarOptions {
    /// One or more models, overlaid.
    pub models: Vec<ModelSpec>,
    /// One or more angles of incidence, degrees in [0, 90).
    pub theta_i_deg: Vec<f64>,
    pub quantity: Quantity,
    pub scale: AxisScale,
    pub channel: Channel,
    /// Samples of theta_o over [-90, 90] (inclusive ends: `steps + 1` points).
    pub steps: usize,
    /// Divide each curve by its own maximum (compare shapes, as Torrance and Sparrow's
    /// figures of relative intensity do).
    pub normalize: bool,
    /// Wavelengths in nm. Empty: evaluate in RGB mode and plot `channel`. Otherwise each
    /// model is evaluated in spectral mode (`EvalContext::spectral`) at each wavelength, one
    /// curve per model, angle of incidence and wavelength, labelled in nm; `channel` is then
    /// unused (a wavelength is one value).
    pub wavelengths_nm: Vec<f64>,
    pub title: Option<String>,
    pub output: PathBuf,
    pub size: (u32, u32),
}

/// The evaluation context of one wavelength: every lane at `nm`, so lane 0 is the value.
pub fn monochromatic(nm: f64) -> EvalContext {
    EvalContext::spectral(lustre_core::spectrum::Wavelengths([nm as f32; 4]))
}

impl PolarOptions {
    pub fn new(models: Vec<ModelSpec>, output: impl Into<PathBuf>) -> PolarOptions {
        PolarOptions {
            models,
            theta_i_deg: vec![45.0],
            quantity: Quantity::Fr,
            scale: AxisScale::Linear,
            channel: Channel::Mean,
            steps: 360,
            normalize: false,
            wavelengths_nm: Vec::new(),
            title: None,
            output: output.into(),
            size: (1040, 520),
        }
    }
}

/// One curve of a polar plot.
#[derive(Clone, Debug, PartialEq)]
pub struct PolarSeries {
    pub label: String,
    pub theta_i_deg: f64,
    /// The wavelength of a spectral curve (nm); None in RGB mode.
    pub lambda_nm: Option<f64>,
    /// Which of the plotted models (in the order given) the curve belongs to.
    pub model: usize,
    /// Signed viewer angles, degrees.
    pub theta_o_deg: Vec<f64>,
    /// f_r(w_o, w_i) per channel at each angle (1/sr), as `eval` returned it.
    pub f_r: Vec<[f64; 3]>,
    /// The plotted number: the quantity of the chosen channel (divided by the curve's
    /// maximum when the options say `normalize`).
    pub value: Vec<f64>,
}

/// What a polar plot drew.
#[derive(Clone, Debug, PartialEq)]
pub struct PolarData {
    pub series: Vec<PolarSeries>,
    pub quantity: Quantity,
    /// Each curve was divided by its maximum.
    pub normalized: bool,
    /// The value at the outer ring.
    pub r_max: f64,
    /// The value at the centre (0 for a linear axis).
    pub r_min: f64,
}

/// The light and viewer directions in the plane of incidence (see the module page).
pub fn plane_directions(theta_i_deg: f64, theta_o_deg: f64) -> (Vec3, Vec3) {
    let ti = theta_i_deg.to_radians();
    let to = theta_o_deg.to_radians();
    let wi = Vec3::new(-(ti.sin() as f32), 0.0, ti.cos() as f32);
    let wo = Vec3::new(to.sin() as f32, 0.0, to.cos() as f32);
    (wi, wo)
}

fn plane_series(
    subject: &Subject,
    theta_i_deg: f64,
    steps: usize,
    quantity: Quantity,
    channel: Channel,
    lambda_nm: Option<f64>,
) -> PolarSeries {
    let ctx = lambda_nm.map_or(EvalContext::RGB, monochromatic);
    // At one wavelength every lane holds the same value: plot lane 0.
    let channel = if lambda_nm.is_some() {
        Channel::Red
    } else {
        channel
    };
    let steps = steps.max(2);
    let mut theta_o_deg = Vec::with_capacity(steps + 1);
    let mut f_r = Vec::with_capacity(steps + 1);
    let mut value = Vec::with_capacity(steps + 1);
    let k = quantity.factor(theta_i_deg.to_radians().cos());
    for s in 0..=steps {
        let to = -90.0 + 180.0 * s as f64 / steps as f64;
        let (wi, wo) = plane_directions(theta_i_deg, to);
        let f = subject.brdf.eval(wo, wi, &ctx);
        let v = [f[0] as f64, f[1] as f64, f[2] as f64];
        theta_o_deg.push(to);
        f_r.push(v);
        value.push(k * channel.pick(v));
    }
    PolarSeries {
        label: subject.label.clone(),
        theta_i_deg,
        lambda_nm,
        model: 0,
        theta_o_deg,
        f_r,
        value,
    }
}

fn radius_range(series: &[PolarSeries], scale: AxisScale) -> (f64, f64) {
    let max = series
        .iter()
        .flat_map(|s| s.value.iter().copied())
        .filter(|v| v.is_finite())
        .fold(0.0f64, f64::max);
    match scale {
        AxisScale::Linear => (0.0, nice(if max > 0.0 { max } else { 1.0 }, false)),
        AxisScale::Log { decades } => {
            let hi = 10f64.powf(if max > 0.0 { max.log10().ceil() } else { 0.0 });
            (hi / 10f64.powf(decades.max(1.0).round()), hi)
        }
    }
}

/// The numbers of a polar plot without drawing it.
pub fn polar_data(subjects: &[Subject], opts: &PolarOptions) -> PolarData {
    let mut series = Vec::new();
    let lambdas: Vec<Option<f64>> = if opts.wavelengths_nm.is_empty() {
        vec![None]
    } else {
        opts.wavelengths_nm.iter().copied().map(Some).collect()
    };
    for (model, s) in subjects.iter().enumerate() {
        for &ti in &opts.theta_i_deg {
            for &lambda in &lambdas {
                let mut ps = plane_series(s, ti, opts.steps, opts.quantity, opts.channel, lambda);
                ps.model = model;
                let mut parts = Vec::new();
                if subjects.len() > 1 || (opts.theta_i_deg.len() == 1 && lambda.is_none()) {
                    parts.push(ps.label.clone());
                }
                if opts.theta_i_deg.len() > 1 {
                    parts.push(format!("θi = {ti}°"));
                }
                if let Some(l) = lambda {
                    parts.push(format!("{l} nm"));
                }
                ps.label = parts.join(", ");
                if opts.normalize {
                    let m = ps
                        .value
                        .iter()
                        .copied()
                        .filter(|v| v.is_finite())
                        .fold(0.0, f64::max);
                    if m > 0.0 {
                        for v in &mut ps.value {
                            *v /= m;
                        }
                    }
                }
                series.push(ps);
            }
        }
    }
    let (r_min, r_max) = radius_range(&series, opts.scale);
    PolarData {
        series,
        quantity: opts.quantity,
        normalized: opts.normalize,
        r_max,
        r_min,
    }
}

/// Draw f_r (or f_r cos theta_i, or the classic intensity) against the signed viewer angle
/// in the plane of incidence, for every model and angle of incidence in `opts`, overlaid.
pub fn polar(opts: &PolarOptions) -> Result<PolarData> {
    let subjects = build_all(&opts.models)?;
    let data = polar_data(&subjects, opts);
    let title = opts
        .title
        .clone()
        .unwrap_or_else(|| default_polar_title(&subjects, opts));
    save(
        &opts.output,
        opts.size,
        &PolarFigure {
            data: &data,
            scale: opts.scale,
            title,
        },
    )?;
    Ok(data)
}

/// Draw polar data computed with [`polar_data`] (`opts.title` or a generic title).
pub fn draw_polar(opts: &PolarOptions, data: &PolarData) -> Result<()> {
    let title = opts
        .title
        .clone()
        .unwrap_or_else(|| "f_r in the plane of incidence".to_string());
    save(
        &opts.output,
        opts.size,
        &PolarFigure {
            data,
            scale: opts.scale,
            title,
        },
    )
}

fn default_polar_title(subjects: &[Subject], opts: &PolarOptions) -> String {
    let what = match opts.quantity {
        Quantity::Fr => "f_r",
        Quantity::FrCos => "f_r cos θi",
        Quantity::Intensity => "π f_r cos θi",
    };
    if subjects.len() == 1 {
        format!("{what} of {} in the plane of incidence", subjects[0].label)
    } else {
        format!("{what} in the plane of incidence")
    }
}

pub(crate) fn build_all(models: &[ModelSpec]) -> Result<Vec<Subject>> {
    if models.is_empty() {
        return Err(AnalysisError::Invalid("no model to plot".into()));
    }
    models.iter().map(|m| m.build()).collect()
}

struct PolarFigure<'a> {
    data: &'a PolarData,
    scale: AxisScale,
    title: String,
}

impl PolarFigure<'_> {
    fn rho(&self, v: f64) -> f64 {
        let d = self.data;
        match self.scale {
            AxisScale::Linear => (v / d.r_max).clamp(0.0, 1.05),
            AxisScale::Log { .. } => {
                if v.is_nan() || v <= d.r_min {
                    0.0
                } else {
                    ((v / d.r_min).log10() / (d.r_max / d.r_min).log10()).clamp(0.0, 1.05)
                }
            }
        }
    }
}

impl Figure for PolarFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DResult<DB> {
        let (w, h) = area.dim_in_pixel();
        let (w, h) = (w as f64, h as f64);
        let d = self.data;
        area.draw(&Text::new(
            self.title.clone(),
            ((w / 2.0) as i32, pxi(16.0)),
            anchored(font(22.0), HPos::Center, VPos::Top),
        ))?;
        // Layout: the semicircle on the left, the legend on the right, centred vertically.
        // The legend is as wide as its widest label needs, up to 42% of the image; longer
        // labels wrap.
        let widest = d
            .series
            .iter()
            .filter_map(|s| area.estimate_text_size(&s.label, &font(14.0)).ok())
            .map(|(tw, _)| tw as f64)
            .fold(0.0, f64::max);
        let legend_w = (widest + px(56.0)).clamp(px(170.0), (w * 0.42).max(px(170.0)));
        let top = px(62.0);
        let below = px(78.0); // room for the surface, its hatching and the captions
        let r = ((w - legend_w - px(100.0)) / 2.0)
            .min(h - top - below - px(12.0))
            .max(px(40.0));
        let cx = px(50.0) + r;
        let cy = top + (h - top - below - r) / 2.0 + r;
        let at = |theta_deg: f64, rho: f64| -> (i32, i32) {
            let t = theta_deg.to_radians();
            (
                (cx + rho * r * t.sin()).round() as i32,
                (cy - rho * r * t.cos()).round() as i32,
            )
        };
        // Rings.
        let rings: Vec<(f64, String)> = match self.scale {
            AxisScale::Linear => {
                let step = nice(d.r_max / 4.0, true);
                let mut v = step;
                let mut out = Vec::new();
                while v <= d.r_max * (1.0 + 1e-9) {
                    out.push((v / d.r_max, fmt_tick(v)));
                    v += step;
                }
                out
            }
            AxisScale::Log { .. } => {
                let lo = d.r_min.log10().round() as i32;
                let hi = d.r_max.log10().round() as i32;
                (lo + 1..=hi)
                    .map(|e| (self.rho(10f64.powi(e)), fmt_decade(e)))
                    .collect()
            }
        };
        for (rho, label) in &rings {
            let pts: Vec<(i32, i32)> = (0..=360)
                .map(|k| at(-90.0 + 0.5 * k as f64, *rho))
                .collect();
            area.draw(&PathElement::new(pts, GRID.stroke_width(sw(1))))?;
            let (x, y) = at(90.0, *rho);
            area.draw(&Text::new(
                label.clone(),
                (x + pxi(3.0), y - pxi(4.0)),
                anchored(font_color(13.0, MUTED), HPos::Left, VPos::Bottom),
            ))?;
        }
        // Spokes every 15 degrees, labels every 30.
        for k in 0..=12 {
            let t = -90.0 + 15.0 * k as f64;
            area.draw(&PathElement::new(
                vec![at(t, 0.0), at(t, 1.0)],
                GRID.stroke_width(sw(1)),
            ))?;
            if k % 2 == 0 && k != 0 && k != 12 {
                let (x, y) = at(t, 1.0 + px(22.0) / r);
                area.draw(&Text::new(
                    format!("{}°", t as i32),
                    (x, y),
                    anchored(font_color(14.0, MUTED), HPos::Center, VPos::Center),
                ))?;
            }
        }
        // The surface with hatching below it.
        let (x0, x1) = ((cx - r - px(12.0)) as i32, (cx + r + px(12.0)) as i32);
        let yb = cy as i32;
        let mut x = x0;
        while x < x1 {
            area.draw(&PathElement::new(
                vec![(x + pxi(8.0), yb + pxi(1.0)), (x, yb + pxi(9.0))],
                RGBColor(150, 150, 150).stroke_width(sw(1)),
            ))?;
            x += pxi(9.0);
        }
        area.draw(&PathElement::new(
            vec![(x0, yb), (x1, yb)],
            INK.stroke_width(sw(2)),
        ))?;
        area.draw(&Text::new(
            format!(
                "radius: {}{}{}",
                d.quantity.label(),
                if d.normalized {
                    ", each curve divided by its maximum"
                } else {
                    ""
                },
                if matches!(self.scale, AxisScale::Log { .. }) {
                    ", log scale"
                } else {
                    ""
                }
            ),
            (cx as i32, yb + pxi(34.0)),
            anchored(font_color(15.0, INK), HPos::Center, VPos::Top),
        ))?;
        area.draw(&Text::new(
            "angle: viewing direction θo from the normal (negative: towards the light)".to_string(),
            (cx as i32, yb + pxi(56.0)),
            anchored(font_color(12.0, MUTED), HPos::Center, VPos::Top),
        ))?;
        // Light directions (dashed, arrow pointing at the surface) and mirror directions.
        let mut incidences: Vec<f64> = d.series.iter().map(|s| s.theta_i_deg).collect();
        incidences.sort_by(|a, b| a.total_cmp(b));
        incidences.dedup();
        let light = RGBColor(200, 150, 0);
        for &ti in &incidences {
            let a = at(-ti, 1.0);
            let b = at(-ti, px(6.0) / r);
            area.draw(&DashedPathElement::new(
                vec![a, b],
                pxi(7.0),
                pxi(5.0),
                light.stroke_width(sw(2)),
            ))?;
            // Arrow head at b, pointing at the centre.
            let t = (-ti).to_radians();
            let (ux, uy) = (-t.sin(), t.cos());
            let (qx, qy) = (-uy, ux);
            let (bx, by) = (b.0 as f64, b.1 as f64);
            let (backx, backy) = (bx - px(13.0) * ux, by - px(13.0) * uy);
            area.draw(&Polygon::new(
                vec![
                    (bx as i32, by as i32),
                    ((backx + px(5.0) * qx) as i32, (backy + px(5.0) * qy) as i32),
                    ((backx - px(5.0) * qx) as i32, (backy - px(5.0) * qy) as i32),
                ],
                light.filled(),
            ))?;
            // Inside the circle, a few degrees towards the horizon from the light's line: the
            // tick labels outside the circle stay clear (at theta_i = 30 they shared a place).
            let (lx, ly) = at(-(ti + 5.0).min(85.0), 0.88);
            area.draw(&Text::new(
                format!("light {}°", ti),
                (lx, ly),
                anchored(
                    font_color(13.0, RGBColor(150, 110, 0)),
                    HPos::Right,
                    VPos::Center,
                ),
            ))?;
            if ti > 0.0 {
                area.draw(&DashedPathElement::new(
                    vec![at(ti, 0.0), at(ti, 1.0)],
                    pxi(2.0),
                    pxi(4.0),
                    MUTED.stroke_width(sw(1)),
                ))?;
            }
        }
        // Curves. Spectral curves take their wavelength's colour and a line style per model
        // (solid, dashed, dotted); RGB curves the palette in order.
        let spectral = d.series.iter().any(|s| s.lambda_nm.is_some());
        let style = |i: usize, s: &PolarSeries| -> (RGBColor, u32) {
            match s.lambda_nm {
                Some(nm) if spectral => (wavelength_color(nm), (s.model % 3) as u32),
                _ => (palette(i), 0),
            }
        };
        let stroke = |pts: Vec<(i32, i32)>, col: RGBColor, dash: u32| -> DResult<DB> {
            let st = col.stroke_width(sw(3));
            match dash {
                0 => area.draw(&PathElement::new(pts, st))?,
                1 => area.draw(&DashedPathElement::new(pts, pxi(9.0), pxi(6.0), st))?,
                _ => area.draw(&DashedPathElement::new(pts, pxi(3.0), pxi(5.0), st))?,
            }
            Ok(())
        };
        for (i, s) in d.series.iter().enumerate() {
            let pts: Vec<(i32, i32)> = s
                .theta_o_deg
                .iter()
                .zip(&s.value)
                .map(|(&t, &v)| at(t, self.rho(v)))
                .collect();
            let (col, dash) = style(i, s);
            stroke(pts, col, dash)?;
        }
        // Legend: labels wrap to the image's right edge.
        let lx = (w - legend_w + px(6.0)) as i32;
        let mut ly = (top + px(8.0)) as i32;
        let text_w = (w as i32 - lx - pxi(38.0) - pxi(8.0)).max(pxi(40.0));
        for (i, s) in d.series.iter().enumerate() {
            let (col, dash) = style(i, s);
            stroke(vec![(lx, ly), (lx + pxi(30.0), ly)], col, dash)?;
            for line in wrap_label(area, &s.label, &font(14.0), text_w) {
                area.draw(&Text::new(
                    line,
                    (lx + pxi(38.0), ly),
                    anchored(font(14.0), HPos::Left, VPos::Center),
                ))?;
                ly += pxi(18.0);
            }
            ly += pxi(6.0);
        }
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------
// 3D lobe

/// Options of [`lobe3d`].
#[derive(Clone, Debug)]
pub struct LobeOptions {
    pub model: ModelSpec,
    /// Light direction: polar angle and azimuth, degrees. The default azimuth 180 puts the
    /// light on the -x side, so the specular lobe leans towards +x.
    pub theta_i_deg: f64,
    pub phi_i_deg: f64,
    /// Camera azimuth and elevation (degrees) of an orthographic view.
    pub view_azimuth_deg: f64,
    pub view_elevation_deg: f64,
    pub quantity: Quantity,
    pub channel: Channel,
    pub theta_steps: usize,
    pub phi_steps: usize,
    pub title: Option<String>,
    pub output: PathBuf,
    pub size: (u32, u32),
}

impl LobeOptions {
    pub fn new(model: ModelSpec, output: impl Into<PathBuf>) -> LobeOptions {
        LobeOptions {
            model,
            theta_i_deg: 45.0,
            phi_i_deg: 180.0,
            view_azimuth_deg: -60.0,
            view_elevation_deg: 25.0,
            quantity: Quantity::Fr,
            channel: Channel::Mean,
            theta_steps: 45,
            phi_steps: 96,
            title: None,
            output: output.into(),
            size: (820, 680),
        }
    }
}

/// The lobe surface stops this far from the normal (degrees): at the horizon some models'
/// f_r grows without bound (1 / cos theta_o), which would draw as thin spikes along the
/// surface.
pub const LOBE_MAX_THETA_DEG: f64 = 87.0;

/// What a lobe plot drew: r(theta_o, phi_o) on the grid (vertices, inclusive ends).
#[derive(Clone, Debug, PartialEq)]
pub struct LobeData {
    pub theta_o_deg: Vec<f64>,
    pub phi_o_deg: Vec<f64>,
    /// `value[a][b]` at (theta_o_deg[a], phi_o_deg[b]).
    pub value: Vec<Vec<f64>>,
    pub max: f64,
}

/// The lobe's numbers without drawing.
pub fn lobe_data(subject: &Subject, opts: &LobeOptions) -> LobeData {
    let ctx = EvalContext::RGB;
    let wi = to_vec3(sph(
        opts.theta_i_deg.to_radians(),
        opts.phi_i_deg.to_radians(),
    ));
    let k = opts.quantity.factor(opts.theta_i_deg.to_radians().cos());
    let nt = opts.theta_steps.max(4);
    let np = opts.phi_steps.max(8);
    let theta_o_deg: Vec<f64> = (0..=nt).map(|a| 90.0 * a as f64 / nt as f64).collect();
    let phi_o_deg: Vec<f64> = (0..=np).map(|b| 360.0 * b as f64 / np as f64).collect();
    let mut max = 0.0f64;
    let value: Vec<Vec<f64>> = theta_o_deg
        .iter()
        .map(|&t| {
            phi_o_deg
                .iter()
                .map(|&p| {
                    // The last ring stops short of the horizon (see LOBE_MAX_THETA_DEG).
                    let tt = t.min(LOBE_MAX_THETA_DEG).to_radians();
                    let wo = to_vec3(sph(tt, p.to_radians()));
                    let f = subject.brdf.eval(wo, wi, &ctx);
                    let v = k * opts.channel.pick([f[0] as f64, f[1] as f64, f[2] as f64]);
                    let v = if v.is_finite() { v.max(0.0) } else { 0.0 };
                    max = max.max(v);
                    v
                })
                .collect()
        })
        .collect();
    LobeData {
        theta_o_deg,
        phi_o_deg,
        value,
        max,
    }
}

/// Draw the surface r(w_o) = f_r(w_o, w_i) (normalised to its maximum) over the hemisphere,
/// seen from the chosen direction, coloured by r, with the surface disc, the normal and the
/// light direction.
pub fn lobe3d(opts: &LobeOptions) -> Result<LobeData> {
    let subject = opts.model.build()?;
    let data = lobe_data(&subject, opts);
    let title = opts.title.clone().unwrap_or_else(|| {
        format!(
            "Lobe of {} (light at θi = {}°)",
            subject.label, opts.theta_i_deg
        )
    });
    save(
        &opts.output,
        opts.size,
        &LobeFigure {
            data: &data,
            opts,
            title,
        },
    )?;
    Ok(data)
}

struct LobeFigure<'a> {
    data: &'a LobeData,
    opts: &'a LobeOptions,
    title: String,
}

type V3 = [f64; 3];

fn v_sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn v_cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn v_dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn v_norm(a: V3) -> V3 {
    let l = v_dot(a, a).sqrt().max(1e-30);
    [a[0] / l, a[1] / l, a[2] / l]
}

impl Figure for LobeFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DResult<DB> {
        let (w, h) = area.dim_in_pixel();
        let (w, h) = (w as f64, h as f64);
        area.draw(&Text::new(
            self.title.clone(),
            ((w / 2.0) as i32, pxi(16.0)),
            anchored(font(20.0), HPos::Center, VPos::Top),
        ))?;
        let d = self.data;
        let o = self.opts;
        let (az, el) = (
            o.view_azimuth_deg.to_radians(),
            o.view_elevation_deg.to_radians(),
        );
        let cam = [el.cos() * az.cos(), el.cos() * az.sin(), el.sin()];
        let right = v_norm(v_cross([0.0, 0.0, 1.0], cam));
        let up = v_cross(cam, right);
        let scale_max = if d.max > 0.0 { d.max } else { 1.0 };
        // Vertices.
        let pos: Vec<Vec<V3>> = d
            .theta_o_deg
            .iter()
            .zip(&d.value)
            .map(|(&t, row)| {
                d.phi_o_deg
                    .iter()
                    .zip(row)
                    .map(|(&p, &v)| {
                        let dir = sph(t.min(LOBE_MAX_THETA_DEG).to_radians(), p.to_radians());
                        let r = v / scale_max;
                        [dir[0] * r, dir[1] * r, dir[2] * r]
                    })
                    .collect()
            })
            .collect();
        let wi = sph(o.theta_i_deg.to_radians(), o.phi_i_deg.to_radians());
        // Fit the scene (lobe, disc of radius 1.1, light arrow to 1.35) in the plot box.
        let mut pts2: Vec<(f64, f64)> = Vec::new();
        for row in &pos {
            for p in row {
                pts2.push((v_dot(*p, right), v_dot(*p, up)));
            }
        }
        for k in 0..64 {
            let a = k as f64 / 64.0 * 2.0 * PI;
            let p = [1.1 * a.cos(), 1.1 * a.sin(), 0.0];
            pts2.push((v_dot(p, right), v_dot(p, up)));
        }
        let lp = [1.35 * wi[0], 1.35 * wi[1], 1.35 * wi[2]];
        pts2.push((v_dot(lp, right), v_dot(lp, up)));
        pts2.push((0.0, 1.2 * up[2]));
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for &(x, y) in &pts2 {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        let bar_w = px(110.0);
        let (bx0, bx1, by0, by1) = (px(30.0), w - bar_w - px(20.0), px(60.0), h - px(30.0));
        let s = ((bx1 - bx0) / (x1 - x0)).min((by1 - by0) / (y1 - y0));
        let ox = (bx0 + bx1) / 2.0 - s * (x0 + x1) / 2.0;
        let oy = (by0 + by1) / 2.0 + s * (y0 + y1) / 2.0;
        let proj = |p: V3| -> (i32, i32) {
            (
                (ox + s * v_dot(p, right)).round() as i32,
                (oy - s * v_dot(p, up)).round() as i32,
            )
        };
        // The surface disc and the normal.
        let disc: Vec<(i32, i32)> = (0..96)
            .map(|k| {
                let a = k as f64 / 96.0 * 2.0 * PI;
                proj([1.1 * a.cos(), 1.1 * a.sin(), 0.0])
            })
            .collect();
        area.draw(&Polygon::new(
            disc.clone(),
            RGBColor(232, 232, 236).filled(),
        ))?;
        let mut ring = disc.clone();
        ring.push(disc[0]);
        area.draw(&PathElement::new(
            ring,
            RGBColor(170, 170, 180).stroke_width(sw(1)),
        ))?;
        for ax in [[1.1, 0.0, 0.0], [0.0, 1.1, 0.0]] {
            area.draw(&PathElement::new(
                vec![proj([-ax[0], -ax[1], 0.0]), proj(ax)],
                RGBColor(200, 200, 205).stroke_width(sw(1)),
            ))?;
        }
        area.draw(&PathElement::new(
            vec![proj([0.0, 0.0, 0.0]), proj([0.0, 0.0, 1.2])],
            MUTED.stroke_width(sw(1)),
        ))?;
        area.draw(&Text::new(
            "n",
            {
                let (x, y) = proj([0.0, 0.0, 1.24]);
                (x, y - pxi(4.0))
            },
            anchored(font_color(15.0, MUTED), HPos::Center, VPos::Bottom),
        ))?;
        // The light direction, drawn before the lobe so that the lobe hides what it covers.
        let light = RGBColor(213, 94, 0);
        let a = proj([1.35 * wi[0], 1.35 * wi[1], 1.35 * wi[2]]);
        let b = proj([0.0, 0.0, 0.0]);
        area.draw(&DashedPathElement::new(
            vec![a, b],
            pxi(8.0),
            pxi(5.0),
            light.stroke_width(sw(2)),
        ))?;
        // Quads, far to near (painter's algorithm), shaded by a headlight.
        let mut quads: Vec<(f64, [V3; 4], f64)> = Vec::new();
        for a in 0..pos.len() - 1 {
            for b in 0..pos[a].len() - 1 {
                let vals = [
                    d.value[a][b],
                    d.value[a + 1][b],
                    d.value[a + 1][b + 1],
                    d.value[a][b + 1],
                ];
                let (vmin, vmax) = vals
                    .iter()
                    .fold((f64::MAX, 0.0f64), |(lo, hi), &v| (lo.min(v), hi.max(v)));
                // Skip quads collapsed onto the origin, and slivers between a lit vertex and
                // one where f_r drops to zero (at the horizon): they draw as stray lines.
                if vmax < 1e-4 * scale_max || (vmin < 1e-4 * scale_max && vmax > 0.05 * scale_max) {
                    continue;
                }
                let q = [pos[a][b], pos[a + 1][b], pos[a + 1][b + 1], pos[a][b + 1]];
                let depth = q.iter().map(|p| v_dot(*p, cam)).sum::<f64>() / 4.0;
                let val =
                    (d.value[a][b] + d.value[a + 1][b] + d.value[a + 1][b + 1] + d.value[a][b + 1])
                        / (4.0 * scale_max);
                quads.push((depth, q, val));
            }
        }
        quads.sort_by(|a, b| a.0.total_cmp(&b.0));
        for (_, q, val) in &quads {
            let n = v_norm(v_cross(v_sub(q[2], q[0]), v_sub(q[3], q[1])));
            let shade = 0.5 + 0.5 * v_dot(n, cam).abs();
            let c = colormap(*val);
            let c = RGBColor(
                (c.0 as f64 * shade) as u8,
                (c.1 as f64 * shade) as u8,
                (c.2 as f64 * shade) as u8,
            );
            let poly: Vec<(i32, i32)> = q.iter().map(|p| proj(*p)).collect();
            // Two filled triangles (a quad seen edge-on may fold into a bow-tie), each skipped
            // when it covers less than a pixel, and no outlines: plotters draws stray lines
            // for such slivers. The 3x supersampling hides the seams.
            for tri in [[poly[0], poly[1], poly[2]], [poly[0], poly[2], poly[3]]] {
                let area2 = ((tri[1].0 - tri[0].0) as i64 * (tri[2].1 - tri[0].1) as i64
                    - (tri[2].0 - tri[0].0) as i64 * (tri[1].1 - tri[0].1) as i64)
                    .abs() as f64;
                if area2 < 2.0 * px(1.0) * px(1.0) {
                    continue;
                }
                area.draw(&Polygon::new(tri.to_vec(), c.filled()))?;
            }
        }
        area.draw(&Circle::new(a, pxi(6.0), light.filled()))?;
        area.draw(&Text::new(
            format!("light θi = {}°", o.theta_i_deg),
            (a.0, a.1 - pxi(10.0)),
            anchored(font_color(14.0, light), HPos::Center, VPos::Bottom),
        ))?;
        // Colour bar.
        let (cx0, cy0, cy1) = (
            (w - bar_w + px(10.0)) as i32,
            pxi(90.0),
            (h - px(60.0)) as i32,
        );
        let steps = (cy1 - cy0).max(1);
        for k in 0..steps {
            let t = 1.0 - k as f64 / steps as f64;
            area.draw(&Rectangle::new(
                [(cx0, cy0 + k), (cx0 + pxi(22.0), cy0 + k + 1)],
                colormap(t).filled(),
            ))?;
        }
        area.draw(&Rectangle::new(
            [(cx0, cy0), (cx0 + pxi(22.0), cy1)],
            INK.stroke_width(sw(1)),
        ))?;
        for k in 0..=4 {
            let t = k as f64 / 4.0;
            let y = cy1 - ((cy1 - cy0) as f64 * t) as i32;
            area.draw(&Text::new(
                fmt_tick(t * d.max),
                (cx0 + pxi(28.0), y),
                anchored(font(12.0), HPos::Left, VPos::Center),
            ))?;
        }
        area.draw(&Text::new(
            o.quantity.label().to_string(),
            (cx0 + pxi(11.0), cy0 - pxi(12.0)),
            anchored(font(12.0), HPos::Center, VPos::Bottom),
        ))?;
        area.draw(&Text::new(
            format!(
                "radius ∝ value; view az {}°, el {}°",
                o.view_azimuth_deg, o.view_elevation_deg
            ),
            (pxi(30.0), (h - px(14.0)) as i32),
            anchored(font_color(12.0, MUTED), HPos::Left, VPos::Center),
        ))?;
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------
// Directional albedo

/// Options of [`albedo`].
#[derive(Clone, Debug)]
pub struct AlbedoOptions {
    pub models: Vec<ModelSpec>,
    /// Points over [0, 89] degrees.
    pub steps: usize,
    pub channel: Channel,
    /// Wavelengths in nm: empty for RGB mode, else one curve per model and wavelength in
    /// spectral mode (as [`PolarOptions::wavelengths_nm`]).
    pub wavelengths_nm: Vec<f64>,
    pub title: Option<String>,
    pub output: PathBuf,
    /// Also write the curves' numbers here (CSV: label, lambda_nm, theta_deg, r, g, b,
    /// value; lambda_nm empty in RGB mode).
    pub csv: Option<PathBuf>,
    pub size: (u32, u32),
}

impl AlbedoOptions {
    pub fn new(models: Vec<ModelSpec>, output: impl Into<PathBuf>) -> AlbedoOptions {
        AlbedoOptions {
            models,
            steps: 45,
            channel: Channel::Mean,
            wavelengths_nm: Vec::new(),
            title: None,
            output: output.into(),
            csv: None,
            size: (900, 560),
        }
    }
}

/// One model's albedo curve.
#[derive(Clone, Debug, PartialEq)]
pub struct AlbedoSeries {
    pub label: String,
    /// The wavelength of a spectral curve (nm); None in RGB mode.
    pub lambda_nm: Option<f64>,
    /// Which of the plotted models (in the order given) the curve belongs to.
    pub model: usize,
    pub theta_deg: Vec<f64>,
    /// `Brdf::albedo` per channel.
    pub albedo: Vec<[f64; 3]>,
    pub value: Vec<f64>,
}

/// Directional albedo by adaptive cubature (see [`crate::albedo`]); `Brdf::albedo`'s
/// 1024-sample importance estimate is not used by the plot: near grazing it is off by
/// several hundredths.
pub use crate::albedo::accurate_albedo;

/// The albedo curves without drawing: [`accurate_albedo`] of each model at
/// w = (sin theta, 0, cos theta).
pub fn albedo_data(subjects: &[Subject], opts: &AlbedoOptions) -> Vec<AlbedoSeries> {
    let n = opts.steps.max(2);
    let lambdas: Vec<Option<f64>> = if opts.wavelengths_nm.is_empty() {
        vec![None]
    } else {
        opts.wavelengths_nm.iter().copied().map(Some).collect()
    };
    subjects
        .iter()
        .enumerate()
        .flat_map(|(model, s)| lambdas.iter().map(move |&l| (model, s, l)))
        .map(|(model, s, lambda)| {
            let ctx = lambda.map_or(EvalContext::RGB, monochromatic);
            let channel = if lambda.is_some() {
                Channel::Red
            } else {
                opts.channel
            };
            let theta_deg: Vec<f64> = (0..=n).map(|k| 89.0 * k as f64 / n as f64).collect();
            let albedo: Vec<[f64; 3]> = theta_deg
                .iter()
                .map(|&t| {
                    let w = to_vec3(sph(t.to_radians(), 0.0));
                    accurate_albedo(s.brdf.as_ref(), w, &ctx)
                })
                .collect();
            let value = albedo.iter().map(|a| channel.pick(*a)).collect();
            AlbedoSeries {
                label: match lambda {
                    Some(l) => format!("{}, {l} nm", s.label),
                    None => s.label.clone(),
                },
                lambda_nm: lambda,
                model,
                theta_deg,
                albedo,
                value,
            }
        })
        .collect()
}

/// Draw directional albedo against the angle of incidence for every model, with the
/// energy-conservation bound 1.
pub fn albedo(opts: &AlbedoOptions) -> Result<Vec<AlbedoSeries>> {
    let subjects = build_all(&opts.models)?;
    crate::measured::check_output_folder(&opts.output)?;
    if let Some(csv) = &opts.csv {
        crate::measured::check_output_folder(csv)?;
    }
    let series = albedo_data(&subjects, opts);
    if let Some(csv) = &opts.csv {
        write_file(csv, albedo_csv(&series).as_bytes())?;
    }
    let title = opts
        .title
        .clone()
        .unwrap_or_else(|| "Directional albedo".to_string());
    save(
        &opts.output,
        opts.size,
        &AlbedoFigure {
            series: &series,
            title,
        },
    )?;
    Ok(series)
}

/// The curves as CSV text (the layout of [`AlbedoOptions::csv`]; labels quoted).
pub fn albedo_csv(series: &[AlbedoSeries]) -> String {
    let mut s = String::from("label,lambda_nm,theta_deg,r,g,b,value\n");
    for c in series {
        let label = c.label.replace('"', "\"\"");
        let lambda = c.lambda_nm.map(|l| l.to_string()).unwrap_or_default();
        for ((t, a), v) in c.theta_deg.iter().zip(&c.albedo).zip(&c.value) {
            s.push_str(&format!(
                "\"{label}\",{lambda},{t},{},{},{},{v}\n",
                a[0], a[1], a[2]
            ));
        }
    }
    s
}

/// Draw albedo curves computed with [`albedo_data`].
pub fn draw_albedo(opts: &AlbedoOptions, series: &[AlbedoSeries]) -> Result<()> {
    let title = opts
        .title
        .clone()
        .unwrap_or_else(|| "Directional albedo".to_string());
    save(&opts.output, opts.size, &AlbedoFigure { series, title })
}

struct AlbedoFigure<'a> {
    series: &'a [AlbedoSeries],
    title: String,
}

impl Figure for AlbedoFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DResult<DB> {
        let max = self
            .series
            .iter()
            .flat_map(|s| s.value.iter().copied())
            .filter(|v| v.is_finite())
            .fold(0.0f64, f64::max);
        let ymax = nice((max * 1.08).max(1.1), false).min((max * 1.15).max(1.1));
        let body = with_title(area, &self.title, 22.0)?;
        let (w, _) = body.dim_in_pixel();
        let legend_w = self
            .series
            .iter()
            .map(|s| s.label.chars().count())
            .max()
            .unwrap_or(8) as f64
            * 8.0
            + 60.0;
        let (plot_area, legend) = body.split_horizontally(w as i32 - pxi(legend_w.min(360.0)));
        let mut chart = ChartBuilder::on(&plot_area)
            .margin(pxi(18.0))
            .x_label_area_size(pxi(50.0))
            .y_label_area_size(pxi(64.0))
            .build_cartesian_2d(0f64..90f64, 0f64..ymax)?;
        draw_line_axes(
            &mut chart,
            "angle of incidence θi  [degrees]",
            "directional albedo ρ(θi)",
            16.0,
        )?;
        chart.draw_series(std::iter::once(DashedPathElement::new(
            vec![(0.0, 1.0), (90.0, 1.0)],
            pxi(6.0),
            pxi(4.0),
            MUTED.stroke_width(sw(1)),
        )))?;
        chart.draw_series(std::iter::once(Text::new(
            "energy conservation bound".to_string(),
            (2.0, 1.0),
            anchored(font_color(12.0, MUTED), HPos::Left, VPos::Bottom),
        )))?;
        // Spectral curves: the wavelength's colour, solid / dashed / dotted per model.
        let spectral = self.series.iter().any(|s| s.lambda_nm.is_some());
        let style = |i: usize, s: &AlbedoSeries| -> (RGBColor, usize) {
            match s.lambda_nm {
                Some(nm) if spectral => (wavelength_color(nm), s.model % 3),
                _ => (palette(i), 0),
            }
        };
        let dashes = [
            (0, 0),
            (pxi(9.0) as u32, pxi(6.0) as u32),
            (pxi(3.0) as u32, pxi(5.0) as u32),
        ];
        for (i, s) in self.series.iter().enumerate() {
            let (col, dash) = style(i, s);
            let pts: Vec<(f64, f64)> = s
                .theta_deg
                .iter()
                .copied()
                .zip(s.value.iter().copied())
                .collect();
            if dash == 0 {
                chart.draw_series(LineSeries::new(pts, col.stroke_width(sw(3))))?;
            } else {
                let (a, b) = dashes[dash];
                chart.draw_series(std::iter::once(DashedPathElement::new(
                    pts,
                    a,
                    b,
                    col.stroke_width(sw(3)),
                )))?;
            }
        }
        let mut y = pxi(30.0);
        let text_w = (legend.dim_in_pixel().0 as i32 - pxi(40.0) - pxi(8.0)).max(pxi(40.0));
        for (i, s) in self.series.iter().enumerate() {
            let (col, dash) = style(i, s);
            let seg = vec![(pxi(4.0), y), (pxi(32.0), y)];
            if dash == 0 {
                legend.draw(&PathElement::new(seg, col.stroke_width(sw(3))))?;
            } else {
                let (a, b) = dashes[dash];
                legend.draw(&DashedPathElement::new(seg, a, b, col.stroke_width(sw(3))))?;
            }
            for line in wrap_label(&legend, &s.label, &font(14.0), text_w) {
                legend.draw(&Text::new(
                    line,
                    (pxi(40.0), y),
                    anchored(font(14.0), HPos::Left, VPos::Center),
                ))?;
                y += pxi(18.0);
            }
            y += pxi(6.0);
        }
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------
// theta_h / theta_d slice (Burley 2012)

/// Options of [`slice`]: the image of f_r over (theta_h, theta_d) at a fixed phi_d, as in
/// B. Burley, "Physically-Based Shading at Disney", SIGGRAPH 2012 course notes, Sec. 3
/// (which uses phi_d = 90 degrees).
#[derive(Clone, Debug)]
pub struct SliceOptions {
    pub model: ModelSpec,
    pub phi_d_deg: f64,
    /// Cells per axis.
    pub resolution: usize,
    /// Colour by log10 f_r (true) or linearly.
    pub log: bool,
    pub channel: Channel,
    pub title: Option<String>,
    pub output: PathBuf,
    pub size: (u32, u32),
}

impl SliceOptions {
    pub fn new(model: ModelSpec, output: impl Into<PathBuf>) -> SliceOptions {
        SliceOptions {
            model,
            phi_d_deg: 90.0,
            resolution: 90,
            log: true,
            channel: Channel::Mean,
            title: None,
            output: output.into(),
            size: (760, 620),
        }
    }
}

/// What a slice drew: f_r at cell centres, NaN where a direction is below the horizon.
#[derive(Clone, Debug, PartialEq)]
pub struct SliceData {
    pub theta_h_deg: Vec<f64>,
    pub theta_d_deg: Vec<f64>,
    /// Row-major: `value[j * theta_h_deg.len() + i]` at (theta_h_deg[i], theta_d_deg[j]).
    pub value: Vec<f64>,
    /// Range of the defined values.
    pub min: f64,
    pub max: f64,
}

/// The slice's numbers without drawing (phi_h = 0).
pub fn slice_data(subject: &Subject, opts: &SliceOptions) -> SliceData {
    let ctx = EvalContext::RGB;
    let n = opts.resolution.max(2);
    let cells: Vec<f64> = (0..n).map(|a| (a as f64 + 0.5) * 90.0 / n as f64).collect();
    let pd = opts.phi_d_deg.to_radians();
    let mut value = Vec::with_capacity(n * n);
    let (mut min, mut max) = (f64::MAX, f64::MIN);
    for &td in &cells {
        for &th in &cells {
            let (wi, wo) = from_half_diff(th.to_radians(), 0.0, td.to_radians(), pd);
            let v = if wi[2] <= 0.0 || wo[2] <= 0.0 {
                f64::NAN
            } else {
                let f = subject.brdf.eval(to_vec3(wo), to_vec3(wi), &ctx);
                opts.channel.pick([f[0] as f64, f[1] as f64, f[2] as f64])
            };
            if v.is_finite() {
                min = min.min(v);
                max = max.max(v);
            }
            value.push(v);
        }
    }
    if min > max {
        min = 0.0;
        max = 0.0;
    }
    SliceData {
        theta_h_deg: cells.clone(),
        theta_d_deg: cells,
        value,
        min,
        max,
    }
}

/// Draw the theta_h / theta_d image of a model with a colour scale.
pub fn slice(opts: &SliceOptions) -> Result<SliceData> {
    let subject = opts.model.build()?;
    let data = slice_data(&subject, opts);
    let mut title = opts.title.clone().unwrap_or_else(|| {
        format!(
            "{}: f_r over (θh, θd), φd = {}°",
            subject.label, opts.phi_d_deg
        )
    });
    if !subject.isotropic && opts.title.is_none() {
        title.push_str(" (anisotropic: φh = 0 only)");
    }
    save(
        &opts.output,
        opts.size,
        &SliceFigure {
            data: &data,
            log: opts.log,
            title,
        },
    )?;
    Ok(data)
}

struct SliceFigure<'a> {
    data: &'a SliceData,
    log: bool,
    title: String,
}

impl SliceFigure<'_> {
    /// The colour-scale range in display units (log10 or linear).
    /// The colour scale spans the 0.5th to 99.5th percentile of the defined values (so a
    /// grazing-angle spike does not turn the rest of the image into one colour), and at most
    /// four decades on the log scale; values outside take the end colours.
    fn range(&self) -> (f64, f64) {
        let d = self.data;
        let mut v: Vec<f64> = d.value.iter().copied().filter(|v| v.is_finite()).collect();
        v.sort_by(|a, b| a.total_cmp(b));
        let pick = |q: f64| -> f64 {
            if v.is_empty() {
                0.0
            } else {
                v[((v.len() - 1) as f64 * q).round() as usize]
            }
        };
        let (p_lo, p_hi) = (pick(0.005), pick(0.995));
        let (lo, hi) = if self.log {
            let hi = p_hi.max(1e-12);
            let lo = p_lo.max(hi * 1e-4).max(1e-12);
            (lo.log10(), hi.log10())
        } else {
            (p_lo.min(0.0), p_hi)
        };
        if hi - lo < 1e-9 {
            // A constant image: a band around the value, so it maps to the middle colour.
            let pad = if self.log {
                0.5
            } else {
                lo.abs().max(1e-3) * 0.5
            };
            (lo - pad, hi + pad)
        } else {
            (lo, hi)
        }
    }
    fn display(&self, v: f64) -> f64 {
        if self.log {
            v.max(1e-12).log10()
        } else {
            v
        }
    }
}

impl Figure for SliceFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DResult<DB> {
        let d = self.data;
        let (w, _) = area.dim_in_pixel();
        let titled = with_title(area, &self.title, 19.0)?;
        let (left, right) = titled.split_horizontally(w as i32 - pxi(130.0));
        let (lo, hi) = self.range();
        let mut chart = ChartBuilder::on(&left)
            .margin(pxi(14.0))
            .x_label_area_size(pxi(48.0))
            .y_label_area_size(pxi(56.0))
            .build_cartesian_2d(0f64..90f64, 0f64..90f64)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("θh  [degrees]")
            .y_desc("θd  [degrees]")
            .x_label_formatter(&fmt_int)
            .y_label_formatter(&fmt_int)
            .axis_desc_style(font(16.0))
            .label_style(font(13.0))
            .draw()?;
        let n = d.theta_h_deg.len();
        let cell = 90.0 / n as f64;
        let undefined = RGBColor(60, 60, 60);
        chart.draw_series((0..d.value.len()).map(|idx| {
            let (i, j) = (idx % n, idx / n);
            let v = d.value[idx];
            let c = if v.is_finite() {
                colormap((self.display(v) - lo) / (hi - lo)) // clamped to [0, 1]
            } else {
                undefined
            };
            let x = i as f64 * cell;
            let y = j as f64 * cell;
            Rectangle::new([(x, y), (x + cell, y + cell)], c.filled())
        }))?;
        // Colour bar.
        let mut bar = ChartBuilder::on(&right)
            .margin_top(pxi(14.0))
            .margin_bottom(pxi(62.0))
            .margin_right(pxi(8.0))
            .y_label_area_size(pxi(0.0))
            .right_y_label_area_size(pxi(70.0))
            .build_cartesian_2d(0f64..1f64, lo..hi)?;
        let steps = 128;
        bar.draw_series((0..steps).map(|k| {
            let a = lo + (hi - lo) * k as f64 / steps as f64;
            let b = lo + (hi - lo) * (k + 1) as f64 / steps as f64;
            Rectangle::new(
                [(0.0, a), (1.0, b)],
                colormap((k as f64 + 0.5) / steps as f64).filled(),
            )
        }))?;
        let log = self.log;
        let fmt = move |v: &f64| {
            if log {
                fmt_tick(crate::round_sig(10f64.powf(*v), 2))
            } else {
                fmt_tick(crate::round_sig(*v, 3))
            }
        };
        bar.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_labels(6)
            .y_label_formatter(&fmt)
            .y_desc(if log {
                "f_r [1/sr] (log)"
            } else {
                "f_r [1/sr]"
            })
            .axis_desc_style(font(13.0))
            .label_style(font(12.0))
            .draw()?;
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------
// Lit sphere

/// Options of [`sphere`]: an orthographic view of a unit sphere lit by one directional light.
#[derive(Clone, Debug)]
pub struct SphereOptions {
    pub model: ModelSpec,
    /// Angle between the light and the viewing direction, degrees.
    pub light_theta_deg: f64,
    /// Where the light comes from on screen, degrees counter-clockwise from +x (right);
    /// 135 is the upper left.
    pub light_phi_deg: f64,
    /// Classic (the default): pixel = pi f_r cos theta_i, the radiance reflected under a
    /// light of irradiance pi at normal incidence, so a white Lambertian facing the light
    /// reads 1 and shows white; radiometric: f_r cos theta_i (unit irradiance).
    pub convention: Convention,
    pub exposure: f64,
    /// Edge of the square image in pixels (the disc is this less the caption band).
    pub size: u32,
    /// Samples per pixel along each axis (antialiasing).
    pub supersample: u32,
    /// Display mapping of the linear pixel values: clip at 1 and encode sRGB (false, the
    /// default: values are shown as they are), or the filmic curve [`aces`] first (true:
    /// highlights above 1 keep a gradient, everything else is darker).
    pub tonemap: bool,
    pub title: Option<String>,
    pub output: PathBuf,
    /// Light with a built-in environment (`lustre_core::environment::named`) instead of the
    /// directional light, through the raster's image-based lighting (`lustre_core::ibl`).
    pub environment: Option<lustre_core::environment::Environment>,
}

impl SphereOptions {
    pub fn new(model: ModelSpec, output: impl Into<PathBuf>) -> SphereOptions {
        SphereOptions {
            model,
            light_theta_deg: 45.0,
            light_phi_deg: 135.0,
            convention: Convention::Classic,
            exposure: 1.0,
            size: 360,
            supersample: 3,
            tonemap: false,
            title: None,
            output: output.into(),
            environment: None,
        }
    }
}

/// The caption band below the sphere: 60 pixels, less on small images.
fn sphere_caption_band(size: u32) -> u32 {
    (size / 6).min(60)
}

/// The linear RGB image of a sphere (row-major, top row first); None outside the disc.
#[derive(Clone, Debug, PartialEq)]
pub struct SphereData {
    /// Edge of the disc in pixels.
    pub size: u32,
    pub pixels: Vec<Option<[f32; 3]>>,
}

/// Shade the sphere: for each pixel of the disc the normal n = (x, y, sqrt(1 - x^2 - y^2)),
/// a tangent frame following the sphere's latitude (for anisotropic models), and
/// scale f_r(w_o, w_i) cos theta_i with the viewer along +z.
pub fn sphere_data(subject: &Subject, opts: &SphereOptions) -> SphereData {
    let ctx = EvalContext::RGB;
    let n = (opts.size - sphere_caption_band(opts.size).min(opts.size)).max(8);
    let ss = opts.supersample.max(1);
    let lt = opts.light_theta_deg.to_radians();
    let lp = opts.light_phi_deg.to_radians();
    let light = Vec3::new(
        (lt.sin() * lp.cos()) as f32,
        (lt.sin() * lp.sin()) as f32,
        lt.cos() as f32,
    );
    let view = Vec3::Z;
    let scale = opts.convention.scale() * opts.exposure as f32;
    let lit_by_env = opts.environment.as_ref().map(|env| {
        let m = vec![lustre_core::material::Material::single(
            "subject",
            "subject",
            subject.brdf.clone(),
        )];
        (env, m)
    });
    let env_shading = lit_by_env
        .as_ref()
        .map(|(env, m)| lustre_core::ibl::EnvShading::new(env, m, &[ctx], opts.convention.scale()));
    let mut pixels = Vec::with_capacity((n * n) as usize);
    for py in 0..n {
        for px in 0..n {
            let mut sum = [0.0f32; 3];
            let mut hits = 0;
            for sy in 0..ss {
                for sx in 0..ss {
                    let x = 2.0 * (px as f32 + (sx as f32 + 0.5) / ss as f32) / n as f32 - 1.0;
                    let y = 1.0 - 2.0 * (py as f32 + (sy as f32 + 0.5) / ss as f32) / n as f32;
                    let r2 = x * x + y * y;
                    if r2 > 1.0 {
                        continue;
                    }
                    hits += 1;
                    let normal = Vec3::new(x, y, (1.0 - r2).sqrt());
                    let frame = Frame::from_normal_tangent(normal, Vec3::Y.cross(normal));
                    if let (Some(env), Some((_, m))) = (&env_shading, &lit_by_env) {
                        let l = env.shade(0, &m[0], &frame, view);
                        for c in 0..3 {
                            sum[c] += opts.exposure as f32 * l[c];
                        }
                        continue;
                    }
                    let wo = frame.to_local(view);
                    let wi = frame.to_local(light);
                    if wi.z <= 0.0 || wo.z <= 0.0 {
                        continue;
                    }
                    let f = subject.brdf.eval(wo, wi, &ctx).sanitized();
                    for c in 0..3 {
                        sum[c] += scale * f[c] * wi.z;
                    }
                }
            }
            pixels.push(if hits * 2 >= ss * ss {
                let k = 1.0 / (ss * ss) as f32;
                Some([sum[0] * k, sum[1] * k, sum[2] * k])
            } else {
                None
            });
        }
    }
    SphereData { size: n, pixels }
}

/// An 8-bit sRGB value; a value that is not finite (a model's failure) shows black.
fn srgb8(v: f32) -> u8 {
    lustre_core::film::encode_srgb8(if v.is_finite() { v } else { 0.0 })
}

/// Render the lit sphere (PNG recommended; SVG works but stores one rectangle per pixel).
pub fn sphere(opts: &SphereOptions) -> Result<SphereData> {
    let subject = opts.model.build()?;
    let data = sphere_data(&subject, opts);
    let caption = opts.title.clone().unwrap_or_else(|| subject.label.clone());
    let side = opts.size.max(data.size);
    save(
        &opts.output,
        (side, side),
        &SphereFigure {
            data: &data,
            caption,
            light_theta_deg: opts.light_theta_deg,
            tonemap: opts.tonemap,
        },
    )?;
    Ok(data)
}

struct SphereFigure<'a> {
    data: &'a SphereData,
    caption: String,
    light_theta_deg: f64,
    tonemap: bool,
}

const SPHERE_BG: RGBColor = RGBColor(28, 29, 34);

impl Figure for SphereFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DResult<DB> {
        let (w, h) = area.dim_in_pixel();
        area.fill(&SPHERE_BG)?;
        let k = scale().round().max(1.0) as i32;
        let n = self.data.size as i32;
        let ox = (w as i32 - n * k) / 2;
        let oy = ((h as i32 - n * k) / 2 - pxi(12.0)).max(0);
        for (idx, p) in self.data.pixels.iter().enumerate() {
            if let Some(c) = p {
                let (x, y) = ((idx as i32) % n, (idx as i32) / n);
                let c = if self.tonemap {
                    [aces(c[0]), aces(c[1]), aces(c[2])]
                } else {
                    *c
                };
                let color = RGBColor(srgb8(c[0]), srgb8(c[1]), srgb8(c[2]));
                let (x, y) = (ox + x * k, oy + y * k);
                if k == 1 {
                    area.draw_pixel((x, y), &color)?;
                } else {
                    area.draw(&Rectangle::new([(x, y), (x + k, y + k)], color.filled()))?;
                }
            }
        }
        area.draw(&Text::new(
            self.caption.clone(),
            ((w / 2) as i32, h as i32 - pxi(32.0)),
            anchored(
                font_color(15.0, RGBColor(225, 225, 230)),
                HPos::Center,
                VPos::Center,
            ),
        ))?;
        area.draw(&Text::new(
            format!("light {}° from the view direction", self.light_theta_deg),
            ((w / 2) as i32, h as i32 - pxi(13.0)),
            anchored(
                font_color(12.0, RGBColor(160, 160, 170)),
                HPos::Center,
                VPos::Center,
            ),
        ))?;
        Ok(())
    }
}

/// The ACES filmic curve as fitted by K. Narkowicz ("ACES Filmic Tone Mapping Curve",
/// 2015): close to linear in the shadows, a soft shoulder instead of a hard clip.
pub fn aces(x: f32) -> f32 {
    let x = x.max(0.0) * 0.8;
    ((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14)).clamp(0.0, 1.0)
}

// ---------------------------------------------------------------------------------------
// Model card: the polar plot beside the lit sphere

/// Options of [`card`]: one model's polar plot with its lit sphere beside it.
#[derive(Clone, Debug)]
pub struct CardOptions {
    pub polar: PolarOptions,
    /// The sphere's model is the polar plot's first one.
    pub light_theta_deg: f64,
    pub output: PathBuf,
}

/// Draw a polar plot (left) and a lit sphere of the first model (right) in one image.
pub fn card(opts: &CardOptions) -> Result<(PolarData, SphereData)> {
    let subjects = build_all(&opts.polar.models)?;
    let pd = polar_data(&subjects, &opts.polar);
    let mut so = SphereOptions::new(opts.polar.models[0].clone(), &opts.output);
    so.light_theta_deg = opts.light_theta_deg;
    so.size = opts.polar.size.1.saturating_sub(60).max(64);
    let sd = sphere_data(&subjects[0], &so);
    let title = opts
        .polar
        .title
        .clone()
        .unwrap_or_else(|| default_polar_title(&subjects, &opts.polar));
    let (w, h) = opts.polar.size;
    let side = h;
    save(
        &opts.output,
        (w + side, h),
        &CardFigure {
            polar: PolarFigure {
                data: &pd,
                scale: opts.polar.scale,
                title,
            },
            sphere: SphereFigure {
                data: &sd,
                caption: subjects[0].label.clone(),
                light_theta_deg: opts.light_theta_deg,
                tonemap: true,
            },
            split: w,
        },
    )?;
    Ok((pd, sd))
}

struct CardFigure<'a> {
    polar: PolarFigure<'a>,
    sphere: SphereFigure<'a>,
    split: u32,
}

impl Figure for CardFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DResult<DB> {
        let (l, r) = area.split_horizontally(pxi(self.split as f64));
        self.polar.draw(&l)?;
        self.sphere.draw(&r)
    }
}

// ---------------------------------------------------------------------------------------
// Data against fits in the plane of incidence

/// One panel of a data-vs-fit plot: the data points at one angle of incidence.
#[derive(Clone, Debug, PartialEq)]
pub struct InPlaneData {
    pub theta_i_deg: f64,
    /// (signed theta_o in degrees, f_r per channel).
    pub points: Vec<(f64, [f64; 3])>,
}

/// The in-plane data of a data set: for a MERL table, the table sampled every 3 degrees at
/// theta_i = 20, 45, 70; for a CSV, the samples lying in the plane of incidence (phi_o =
/// phi_i or phi_i + 180, within 0.01 degrees), grouped by theta_i, at most three groups
/// spread over the measured range.
pub fn in_plane_data(data: &LoadedData) -> Vec<InPlaneData> {
    let ctx = EvalContext::RGB;
    if let Some(reference) = &data.reference {
        return [20.0, 45.0, 70.0]
            .iter()
            .map(|&ti| InPlaneData {
                theta_i_deg: ti,
                points: (-29..=29)
                    .map(|k| {
                        let to = 3.0 * k as f64;
                        let (wi, wo) = plane_directions(ti, to);
                        let f = reference.brdf.eval(wo, wi, &ctx);
                        (to, [f[0] as f64, f[1] as f64, f[2] as f64])
                    })
                    .collect(),
            })
            .collect();
    }
    let tol = 0.01f64.to_radians();
    let mut groups: Vec<InPlaneData> = Vec::new();
    for s in &data.measurements.samples {
        let dphi = (s.phi_o - s.phi_i).rem_euclid(2.0 * PI);
        let signed = if (dphi - PI).abs() < tol {
            s.theta_o.to_degrees()
        } else if dphi < tol || (2.0 * PI - dphi) < tol {
            -s.theta_o.to_degrees()
        } else {
            continue;
        };
        let ti = (s.theta_i.to_degrees() * 1e6).round() / 1e6;
        match groups.iter_mut().find(|g| g.theta_i_deg == ti) {
            Some(g) => g.points.push((signed, s.value)),
            None => groups.push(InPlaneData {
                theta_i_deg: ti,
                points: vec![(signed, s.value)],
            }),
        }
    }
    groups.retain(|g| g.points.len() >= 3);
    groups.sort_by(|a, b| a.theta_i_deg.total_cmp(&b.theta_i_deg));
    for g in &mut groups {
        g.points.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    if groups.len() > 3 {
        let want = [20.0, 45.0, 70.0];
        let mut chosen: Vec<InPlaneData> = Vec::new();
        for w in want {
            if let Some(g) = groups
                .iter()
                .filter(|g| !chosen.iter().any(|c| c.theta_i_deg == g.theta_i_deg))
                .min_by(|a, b| {
                    (a.theta_i_deg - w)
                        .abs()
                        .total_cmp(&(b.theta_i_deg - w).abs())
                })
            {
                chosen.push(g.clone());
            }
        }
        chosen.sort_by(|a, b| a.theta_i_deg.total_cmp(&b.theta_i_deg));
        groups = chosen;
    }
    groups
}

/// Draw the data (points) against one or more fitted models (lines) in the plane of
/// incidence, one panel per angle of incidence, f_r (channel mean) on a log axis.
pub fn data_vs_fit(
    path: &Path,
    title: &str,
    data: &LoadedData,
    fits: &[Subject],
) -> Result<Vec<InPlaneData>> {
    let panels = in_plane_data(data);
    if panels.is_empty() {
        return Err(AnalysisError::Invalid(format!(
            "{}: the data has no samples in the plane of incidence to plot",
            data.label
        )));
    }
    let curves: Vec<Vec<PolarSeries>> = fits
        .iter()
        .map(|s| {
            panels
                .iter()
                .map(|p| plane_series(s, p.theta_i_deg, 180, Quantity::Fr, Channel::Mean, None))
                .collect()
        })
        .collect();
    let size = (420 * panels.len() as u32 + 40, 560);
    save(
        path,
        size,
        &FitFigure {
            title: title.to_string(),
            data_label: data.label.clone(),
            panels: &panels,
            fits,
            curves: &curves,
        },
    )?;
    Ok(panels)
}

struct FitFigure<'a> {
    title: String,
    data_label: String,
    panels: &'a [InPlaneData],
    fits: &'a [Subject],
    curves: &'a [Vec<PolarSeries>],
}

impl Figure for FitFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DResult<DB> {
        let titled = with_title(area, &self.title, 21.0)?;
        let (body, legend) = titled.split_vertically(
            titled.dim_in_pixel().1 as i32
                - pxi(34.0 + 22.0 * ((self.fits.len() as f64 + 1.0) / 3.0).floor()),
        );
        let cols = body.split_evenly((1, self.panels.len()));
        let mut vmax = 0.0f64;
        let mut vmin = f64::MAX;
        for p in self.panels {
            for (_, v) in &p.points {
                let m = Channel::Mean.pick(*v);
                if m > 0.0 {
                    vmax = vmax.max(m);
                    vmin = vmin.min(m);
                }
            }
        }
        for c in self.curves.iter().flatten() {
            for &v in &c.value {
                if v > 0.0 {
                    vmax = vmax.max(v);
                }
            }
        }
        if vmax <= 0.0 {
            vmax = 1.0;
        }
        let hi = 10f64.powf((vmax * 1.5).log10().ceil());
        let lo = (vmin.min(vmax) * 0.5).max(hi * 1e-4);
        let lo = 10f64.powf(lo.log10().floor());
        for (k, (panel, col)) in self.panels.iter().zip(&cols).enumerate() {
            let mut chart = ChartBuilder::on(col)
                .caption(
                    format!("θi = {}°", crate::round_sig(panel.theta_i_deg, 4)),
                    font(16.0),
                )
                .margin(pxi(10.0))
                .x_label_area_size(pxi(44.0))
                .y_label_area_size(pxi(if k == 0 { 62.0 } else { 40.0 }))
                .build_cartesian_2d(-90f64..90f64, (lo..hi).log_scale())?;
            chart
                .configure_mesh()
                .x_desc("signed θo  [degrees]")
                .x_label_formatter(&fmt_int)
                .y_desc(if k == 0 { "f_r  [1/sr]" } else { "" })
                .axis_desc_style(font(14.0))
                .label_style(font(12.0))
                .light_line_style(RGBColor(242, 242, 242))
                .bold_line_style(GRID)
                .x_labels(7)
                .y_label_formatter(&|v| fmt_tick(crate::round_sig(*v, 2)))
                .draw()?;
            chart.draw_series(panel.points.iter().filter_map(|(t, v)| {
                let m = Channel::Mean.pick(*v);
                (m > 0.0).then(|| Circle::new((*t, m.max(lo)), pxi(3.0), INK.filled()))
            }))?;
            for (i, fit_curves) in self.curves.iter().enumerate() {
                let c = &fit_curves[k];
                chart.draw_series(LineSeries::new(
                    c.theta_o_deg
                        .iter()
                        .zip(&c.value)
                        .filter(|(_, v)| **v >= lo)
                        .map(|(t, v)| (*t, *v)),
                    palette(i).stroke_width(sw(2)),
                ))?;
            }
        }
        // Legend: equal columns as wide as the longest label.
        let (lw, _) = legend.dim_in_pixel();
        let mut labels = vec![format!("data: {}", self.data_label)];
        labels.extend(self.fits.iter().map(|f| f.label.clone()));
        let longest = labels.iter().map(|l| l.chars().count()).max().unwrap_or(10) as f64;
        let col_w = pxi(longest * 8.2 + 44.0);
        let cols_n = ((lw as i32 - pxi(20.0)) / col_w).max(1);
        for (i, label) in labels.iter().enumerate() {
            let (c, r) = (i as i32 % cols_n, i as i32 / cols_n);
            let (x, y) = (pxi(20.0) + c * col_w, pxi(12.0) + r * pxi(22.0));
            if i == 0 {
                legend.draw(&Circle::new((x + pxi(11.0), y), pxi(4.0), INK.filled()))?;
            } else {
                legend.draw(&PathElement::new(
                    vec![(x, y), (x + pxi(22.0), y)],
                    palette(i - 1).stroke_width(sw(3)),
                ))?;
            }
            legend.draw(&Text::new(
                label.clone(),
                (x + pxi(28.0), y),
                anchored(font(14.0), HPos::Left, VPos::Center),
            ))?;
        }
        Ok(())
    }
}
