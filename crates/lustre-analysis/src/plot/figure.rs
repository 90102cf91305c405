//! What every figure shares: the [`Figure`] trait, saving to PNG (supersampled, then
//! filtered down) or SVG, the text styles, the axes and the choice of round tick values.

use super::*;

pub(super) type DResult<DB> =
    std::result::Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// Something that draws itself into a drawing area of any backend.
pub(super) trait Figure {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DResult<DB>;
}

pub(super) fn plot_err(path: &Path, e: impl std::fmt::Display) -> AnalysisError {
    AnalysisError::Plot {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// Draw a figure to PNG or SVG by the extension of `path`.
pub(super) fn save(path: &Path, size: (u32, u32), fig: &impl Figure) -> Result<()> {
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
pub(super) fn downsample(buf: &[u8], size: (u32, u32), k: u32) -> image::RgbImage {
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
pub(super) const SUPERSAMPLE: u32 = 3;

pub(super) fn scale() -> f64 {
    SCALE.with(|s| s.get())
}

/// A length in output pixels, in drawing pixels.
pub(super) fn px(v: f64) -> f64 {
    v * scale()
}

pub(super) fn pxi(v: f64) -> i32 {
    px(v).round() as i32
}

/// A stroke width in output pixels, in drawing pixels.
pub(super) fn sw(v: u32) -> u32 {
    (v as f64 * scale()).round() as u32
}

pub(super) fn font(size: f64) -> TextStyle<'static> {
    font_color(size, RGBColor(30, 30, 30))
}

pub(super) fn font_color(size: f64, c: RGBColor) -> TextStyle<'static> {
    ("sans-serif", px(size)).into_font().color(&c)
}

/// Draw a title centred at the top and return the area below it.
pub(super) fn with_title<DB: DrawingBackend>(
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
pub(super) fn draw_line_axes<DB: DrawingBackend>(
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
pub(super) fn wrap_label<DB: DrawingBackend>(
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

pub(super) fn fmt_int(v: &f64) -> String {
    format!("{:.0}", v)
}

pub(super) fn anchored(style: TextStyle<'static>, h: HPos, v: VPos) -> TextStyle<'static> {
    style.pos(Pos::new(h, v))
}

pub(super) const GRID: RGBColor = RGBColor(215, 215, 215);
pub(super) const INK: RGBColor = RGBColor(40, 40, 40);
pub(super) const MUTED: RGBColor = RGBColor(110, 110, 110);

/// A "nice" number near x (1, 2, 2.5, 5 times a power of ten), rounding up or to nearest.
pub(super) fn nice(x: f64, round: bool) -> f64 {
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

pub(super) fn fmt_tick(v: f64) -> String {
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

pub(super) fn fmt_decade(e: i32) -> String {
    match e {
        0 => "1".into(),
        1 => "10".into(),
        -1 => "0.1".into(),
        -2 => "0.01".into(),
        _ => format!("1e{e}"),
    }
}
