//! Directional albedo against the angle of incidence, one curve per model (and wavelength).

use super::*;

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
