//! The polar plot in the plane of incidence: the chosen quantity (f_r, f_r cos theta_i,
//! the classic intensity) of several models overlaid, and the directions it samples.

use super::*;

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

pub(super) fn plane_series(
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

pub(super) fn default_polar_title(subjects: &[Subject], opts: &PolarOptions) -> String {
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

pub(super) struct PolarFigure<'a> {
    pub(super) data: &'a PolarData,
    pub(super) scale: AxisScale,
    pub(super) title: String,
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
