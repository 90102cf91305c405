//! The model card: one model's polar plot beside its lit sphere, in one image.

use super::*;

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
