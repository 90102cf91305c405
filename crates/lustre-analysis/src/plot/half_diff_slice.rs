//! The theta_h / theta_d image slice of Burley (2012): f_r over the half and difference
//! angles at a fixed phi_d, as a false-colour image.

use super::*;

/// Options of [`slice()`]: the image of f_r over (theta_h, theta_d) at a fixed phi_d, as in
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
    /// Row-major: `value[j * theta_h_deg.len() + i]` at (theta_h_deg\[i\], theta_d_deg\[j\]).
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
