//! Data against fits in the plane of incidence: the measured samples that lie in the plane,
//! a panel per angle of incidence, with each fitted model's curve through them.

use super::*;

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
