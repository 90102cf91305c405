//! The aluminium experiment of He, Torrance, Sillion and Greenberg (1991): how much of the
//! reflection is the mirror (specular) term e^(-g) against the angle of incidence, and the
//! diagnostics a researcher wants: g itself and the number of series terms the
//! directional-diffuse sum needed, at several wavelengths ([`htsg()`]).
//!
//! [`experiment`] is the whole experiment in one call (`lustre plot htsg --experiment
//! aluminium -o DIR`): the in-plane polar plots of HTSG beside Cook-Torrance with the
//! equivalent Beckmann roughness m = 2 sigma0 / tau at several incident angles and
//! wavelengths (spectral mode), the diagnostics figure, the directional albedo of both
//! against the angle of incidence, and a text report of the numbers. The Cook-Torrance
//! side is the registry's `conductor` model with `distribution = "beckmann"`,
//! `shadowing = "smith"` and the same measured n + ik: Cook and Torrance's microfacet form
//! (D G F / (4 cos theta_i cos theta_o), Walter et al. 2007's normalisation) with the exact
//! conductor Fresnel factor, which is what HTSG's directional-diffuse term tends to for
//! g >> 1 (docs/htsg.md, "the rough limit"), so the two differ only by the wave-optics
//! effects HTSG adds.

use super::*;
use lustre_core::brdf::Brdf;
use lustre_core::color::ior;
use lustre_core::spectrum::Rgb;
use lustre_models::htsg::{Htsg, Index};

#[derive(Clone, Debug)]
pub struct HtsgOptions {
    /// RMS height (um) and autocorrelation length (um).
    pub sigma0: f64,
    pub tau: f64,
    /// A measured material for the complex index (`lustre_core::color::ior::named`).
    pub material: String,
    pub wavelengths_nm: Vec<f64>,
    pub title: Option<String>,
    pub output: PathBuf,
    pub size: (u32, u32),
}

impl HtsgOptions {
    /// The lecture's aluminium: sigma0 = 0.28 um, tau = 1.77 um.
    pub fn aluminium(output: impl Into<PathBuf>) -> HtsgOptions {
        HtsgOptions {
            sigma0: 0.28,
            tau: 1.77,
            material: "Al".into(),
            wavelengths_nm: vec![450.0, 550.0, 650.0],
            title: None,
            output: output.into(),
            size: (1100, 480),
        }
    }
}

/// Per wavelength: the specular fraction, g and the series terms at each incident angle
/// (viewer in the mirror direction).
#[derive(Clone, Debug, PartialEq)]
pub struct HtsgCurves {
    pub lambda_nm: f64,
    pub specular_fraction: Vec<f64>,
    pub g: Vec<f64>,
    pub terms: Vec<u32>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct HtsgData {
    pub theta_deg: Vec<f64>,
    pub curves: Vec<HtsgCurves>,
}

pub fn htsg_data(opts: &HtsgOptions) -> Result<HtsgData> {
    if !(opts.sigma0 >= 0.0 && opts.sigma0 <= 10.0 && opts.tau > 0.0 && opts.tau <= 100.0) {
        return Err(AnalysisError::Invalid(
            "sigma0 must be in [0, 10] um and tau in (0, 100] um".into(),
        ));
    }
    let table = ior::named(&opts.material).ok_or_else(|| {
        AnalysisError::Invalid(format!(
            "no measured material '{}' (known: {})",
            opts.material,
            ior::names().join(", ")
        ))
    })?;
    let model = Htsg {
        sigma0: opts.sigma0,
        tau: opts.tau,
        index: Index::Measured(table),
        uniform_diffuse: Rgb::BLACK.into(),
    };
    let theta_deg: Vec<f64> = (0..=89).map(f64::from).collect();
    let curves = opts
        .wavelengths_nm
        .iter()
        .map(|&l| {
            let um = l / 1000.0;
            let mut c = HtsgCurves {
                lambda_nm: l,
                specular_fraction: Vec::new(),
                g: Vec::new(),
                terms: Vec::new(),
            };
            for &t in &theta_deg {
                let th = t.to_radians();
                c.specular_fraction.push(model.specular_fraction(th, um));
                c.g.push(model.g_value(th, th, um));
                let (s, co) = (th.sin() as f32, th.cos() as f32);
                let wi = Vec3::new(-s, 0.0, co);
                let wo = Vec3::new(s, 0.0, co);
                c.terms.push(model.series_terms(wo, wi, um));
            }
            c
        })
        .collect();
    Ok(HtsgData { theta_deg, curves })
}

pub fn htsg(opts: &HtsgOptions) -> Result<HtsgData> {
    let data = htsg_data(opts)?;
    let title = opts.title.clone().unwrap_or_else(|| {
        format!(
            "HTSG 1991, {}: sigma0 = {} um, tau = {} um (Beckmann-equivalent m = 2 sigma0 / tau = {:.3})",
            opts.material,
            opts.sigma0,
            opts.tau,
            2.0 * opts.sigma0 / opts.tau
        )
    });
    save(&opts.output, opts.size, &HtsgFigure { data: &data, title })?;
    Ok(data)
}

/// The experiment's settings (the lecture's aluminium by [`ExperimentOptions::aluminium`]).
#[derive(Clone, Debug)]
pub struct ExperimentOptions {
    pub sigma0: f64,
    pub tau: f64,
    pub material: String,
    pub wavelengths_nm: Vec<f64>,
    /// One polar plot per angle of incidence, degrees.
    pub theta_i_deg: Vec<f64>,
    /// The output folder.
    pub dir: PathBuf,
}

impl ExperimentOptions {
    /// sigma0 = 0.28 um, tau = 1.77 um, measured Al, at 450, 550 and 650 nm, polar plots at
    /// 0, 30, 45, 60 and 75 degrees.
    pub fn aluminium(dir: impl Into<PathBuf>) -> ExperimentOptions {
        ExperimentOptions {
            sigma0: 0.28,
            tau: 1.77,
            material: "Al".into(),
            wavelengths_nm: vec![450.0, 550.0, 650.0],
            theta_i_deg: vec![0.0, 30.0, 45.0, 60.0, 75.0],
            dir: dir.into(),
        }
    }

    /// m = 2 sigma0 / tau, the RMS slope of the Gaussian surface (Beckmann's m).
    pub fn beckmann_m(&self) -> f64 {
        2.0 * self.sigma0 / self.tau
    }

    /// The two models compared: HTSG and the Beckmann-equivalent Cook-Torrance.
    pub fn models(&self) -> Result<Vec<ModelSpec>> {
        let m = self.beckmann_m();
        if !(m > 0.0 && m <= 1.0) {
            return Err(AnalysisError::Invalid(format!(
                "2 sigma0 / tau = {m:.3}: the Cook-Torrance comparison needs a slope in (0, 1]"
            )));
        }
        let htsg = ModelSpec::parse(&format!(
            "htsg:sigma0={},tau={},material={}",
            self.sigma0, self.tau, self.material
        ))?
        .with_label("HTSG");
        let ct = ModelSpec::parse(&format!(
            "conductor:material={},distribution=beckmann,shadowing=smith,alpha={m}",
            self.material
        ))?
        .with_label(format!("Cook-Torrance (m = {m:.3})"));
        Ok(vec![htsg, ct])
    }
}

/// What the experiment measured (also written to `report.txt`).
#[derive(Clone, Debug)]
pub struct ExperimentReport {
    pub diagnostics: HtsgData,
    /// Per angle of incidence of `theta_i_deg`: the polar data drawn.
    pub polar: Vec<PolarData>,
    /// Directional albedo, HTSG then Cook-Torrance, one series per wavelength each.
    pub albedo: Vec<AlbedoSeries>,
    /// The files written.
    pub files: Vec<PathBuf>,
    pub text: String,
}

/// Run the experiment of [`ExperimentOptions`] and write its figures and report into `dir`.
pub fn experiment(opts: &ExperimentOptions) -> Result<ExperimentReport> {
    if opts.wavelengths_nm.is_empty() || opts.theta_i_deg.is_empty() {
        return Err(AnalysisError::Invalid(
            "the experiment needs at least one wavelength and one angle of incidence".into(),
        ));
    }
    if let Some(l) = opts
        .wavelengths_nm
        .iter()
        .find(|l| !(300.0..=1000.0).contains(*l))
    {
        return Err(AnalysisError::Invalid(format!(
            "wavelength {l} nm is outside [300, 1000] nm"
        )));
    }
    if let Some(t) = opts.theta_i_deg.iter().find(|t| !(0.0..90.0).contains(*t)) {
        return Err(AnalysisError::Invalid(format!(
            "angle of incidence {t} is outside [0, 90) degrees"
        )));
    }
    // The experiment's own folder is made; the folder it goes in must exist.
    crate::measured::check_output_folder(&opts.dir)?;
    if !opts.dir.is_dir() {
        std::fs::create_dir(&opts.dir).map_err(|e| AnalysisError::io(&opts.dir, e))?;
    }
    let models = opts.models()?;
    let subjects = build_all(&models)?;
    let mut files = Vec::new();
    let mut h = HtsgOptions::aluminium(opts.dir.join("specular_fraction.png"));
    h.sigma0 = opts.sigma0;
    h.tau = opts.tau;
    h.material = opts.material.clone();
    h.wavelengths_nm = opts.wavelengths_nm.clone();
    let diagnostics = htsg(&h)?;
    files.push(h.output.clone());
    let model = Htsg {
        sigma0: opts.sigma0,
        tau: opts.tau,
        index: Index::Measured(ior::named(&opts.material).ok_or_else(|| {
            AnalysisError::Invalid(format!("no measured material '{}'", opts.material))
        })?),
        uniform_diffuse: Rgb::BLACK.into(),
    };
    let fraction =
        |theta_deg: f64, nm: f64| model.specular_fraction(theta_deg.to_radians(), nm * 1e-3);

    let mut polar_all = Vec::new();
    for &ti in &opts.theta_i_deg {
        let mut p = PolarOptions::new(models.clone(), opts.dir.join(format!("polar_{ti:.0}.png")));
        p.theta_i_deg = vec![ti];
        p.wavelengths_nm = opts.wavelengths_nm.clone();
        let spec: Vec<String> = opts
            .wavelengths_nm
            .iter()
            .map(|&l| format!("{:.1e}", fraction(ti, l)))
            .collect();
        let nm: Vec<String> = opts.wavelengths_nm.iter().map(|l| format!("{l}")).collect();
        p.size = (1400, 620);
        p.title = Some(format!(
            "{}, θi = {ti}°. HTSG mirror lobe (not drawn): e^(-g) = {} at {} nm",
            opts.material,
            spec.join(", "),
            nm.join(", ")
        ));
        let data = polar_data(&subjects, &p);
        draw_polar(&p, &data)?;
        files.push(p.output.clone());
        polar_all.push(data);
    }

    let mut a = AlbedoOptions::new(models.clone(), opts.dir.join("albedo.png"));
    a.wavelengths_nm = opts.wavelengths_nm.clone();
    a.size = (1100, 600);
    a.title = Some(format!(
        "Directional albedo, {}: HTSG (mirror lobe included) and Cook-Torrance",
        opts.material
    ));
    let albedo_series = quadrature_albedo_series(&subjects, &opts.wavelengths_nm);
    draw_albedo(&a, &albedo_series)?;
    files.push(a.output.clone());

    // The report: e^(-g) and the albedo of both models against the angle of incidence.
    let mut text = format!(
        "HTSG 1991 aluminium experiment: {} sigma0 = {} um, tau = {} um, Beckmann-equivalent m = 2 sigma0 / tau = {:.4}

",
        opts.material,
        opts.sigma0,
        opts.tau,
        opts.beckmann_m()
    );
    let nl = opts.wavelengths_nm.len();
    text.push_str("theta_i |");
    for l in &opts.wavelengths_nm {
        text.push_str(&format!(" e^-g {l:.0} |"));
    }
    for name in ["HTSG", "CT"] {
        for l in &opts.wavelengths_nm {
            text.push_str(&format!(" albedo {name} {l:.0} |"));
        }
    }
    text.push('\n');
    let theta = &albedo_series[0].theta_deg;
    for (k, &t) in theta.iter().enumerate() {
        if k % 5 != 0 && k + 1 != theta.len() {
            continue;
        }
        text.push_str(&format!("{t:7.1} |"));
        for &l in &opts.wavelengths_nm {
            text.push_str(&format!(" {:9.3e} |", fraction(t, l)));
        }
        for s in &albedo_series {
            text.push_str(&format!(" {:>14.4} |", s.value[k]));
        }
        text.push('\n');
    }
    let max_htsg = albedo_series[..nl]
        .iter()
        .flat_map(|s| s.value.iter().copied())
        .fold(0.0f64, f64::max);
    text.push_str(&format!(
        "\nHTSG's largest directional albedo over these angles and wavelengths: {max_htsg:.4} (the model does not promise energy conservation; this is the measured value).\n"
    ));
    let report_path = opts.dir.join("report.txt");
    crate::measured::write_lab_file(&report_path, text.as_bytes())?;
    files.push(report_path);
    Ok(ExperimentReport {
        diagnostics,
        polar: polar_all,
        albedo: albedo_series,
        files,
        text,
    })
}

/// Directional albedo of an isotropic model for light along `wo` (in the x-z plane): the
/// weight of its delta lobe, if any (the mirror sample `sample` returns for u.x = 0), plus
/// the integral of f_r cos theta over the hemisphere by the midpoint rule on a 120 x 120
/// grid in (theta, phi in [0, pi]), doubled (the plane of incidence is a plane of symmetry).
/// Deterministic and free of the sampler's noise, which matters where the mirror lobe's
/// share changes quickly (70-85 degrees for the Al surface).
pub fn quadrature_albedo(brdf: &dyn Brdf, wo: Vec3, ctx: &EvalContext) -> f64 {
    let mut total = 0.0;
    if let Some(s) = brdf.sample(wo, lustre_core::math::Vec2::new(0.0, 0.5), ctx) {
        if s.is_delta {
            total += (s.f[0] * s.wi.z) as f64;
        }
    }
    const N: usize = 120;
    let dt = 0.5 * PI / N as f64;
    let dp = PI / N as f64;
    for a in 0..N {
        let t = (a as f64 + 0.5) * dt;
        let w = 2.0 * t.sin() * t.cos() * dt * dp;
        for b in 0..N {
            let p = (b as f64 + 0.5) * dp;
            let wi = to_vec3(sph(t, p));
            total += brdf.eval(wo, wi, ctx)[0] as f64 * w;
        }
    }
    total
}

/// [`quadrature_albedo`] for every model and wavelength over 0..89 degrees, as the albedo
/// plot's series (one wavelength per curve, lane 0).
pub fn quadrature_albedo_series(subjects: &[Subject], wavelengths_nm: &[f64]) -> Vec<AlbedoSeries> {
    let theta_deg: Vec<f64> = (0..=45).map(|k| 89.0 * k as f64 / 45.0).collect();
    let mut out = Vec::new();
    for (model, s) in subjects.iter().enumerate() {
        for &l in wavelengths_nm {
            let ctx = monochromatic(l);
            let value: Vec<f64> = {
                use rayon::prelude::*;
                theta_deg
                    .par_iter()
                    .map(|&t| {
                        quadrature_albedo(s.brdf.as_ref(), to_vec3(sph(t.to_radians(), 0.0)), &ctx)
                    })
                    .collect()
            };
            out.push(AlbedoSeries {
                label: format!("{}, {l} nm", s.label),
                lambda_nm: Some(l),
                model,
                theta_deg: theta_deg.clone(),
                albedo: value.iter().map(|&v| [v; 3]).collect(),
                value,
            });
        }
    }
    out
}

struct HtsgFigure<'a> {
    data: &'a HtsgData,
    title: String,
}

impl Figure for HtsgFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DResult<DB> {
        let body = with_title(area, &self.title, 18.0)?;
        let (w, _) = body.dim_in_pixel();
        let (left, right) = body.split_horizontally(w as i32 / 2);
        let t = &self.data.theta_deg;
        let mut a = ChartBuilder::on(&left)
            .margin(pxi(16.0))
            .x_label_area_size(pxi(46.0))
            .y_label_area_size(pxi(60.0))
            .build_cartesian_2d(0f64..90f64, 0f64..1f64)?;
        draw_line_axes(
            &mut a,
            "angle of incidence θi  [degrees]",
            "specular fraction e^(-g)",
            15.0,
        )?;
        for c in &self.data.curves {
            let col = wavelength_color(c.lambda_nm);
            a.draw_series(LineSeries::new(
                t.iter().copied().zip(c.specular_fraction.iter().copied()),
                col.stroke_width(sw(3)),
            ))?
            .label(format!("{:.0} nm", c.lambda_nm))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + pxi(20.0), y)], col.stroke_width(sw(3)))
            });
        }
        a.configure_series_labels()
            .legend_area_size(pxi(28.0))
            .position(SeriesLabelPosition::UpperLeft)
            .label_font(font(13.0))
            .background_style(WHITE.mix(0.9))
            .border_style(GRID)
            .draw()?;
        let max_terms = self
            .data
            .curves
            .iter()
            .flat_map(|c| c.terms.iter().copied())
            .max()
            .unwrap_or(1)
            .max(1) as f64;
        let mut b = ChartBuilder::on(&right)
            .margin(pxi(16.0))
            .x_label_area_size(pxi(46.0))
            .y_label_area_size(pxi(60.0))
            .build_cartesian_2d(0f64..90f64, 0f64..(max_terms * 1.1))?;
        draw_line_axes(
            &mut b,
            "angle of incidence θi  [degrees]",
            "series terms (solid), g (dashed)",
            15.0,
        )?;
        for c in &self.data.curves {
            let col = wavelength_color(c.lambda_nm);
            b.draw_series(LineSeries::new(
                t.iter().copied().zip(c.terms.iter().map(|&n| n as f64)),
                col.stroke_width(sw(3)),
            ))?;
            b.draw_series(std::iter::once(DashedPathElement::new(
                t.iter()
                    .copied()
                    .zip(c.g.iter().map(|&g| g.min(max_terms * 1.1)))
                    .collect::<Vec<_>>(),
                pxi(7.0) as u32,
                pxi(4.0) as u32,
                col.stroke_width(sw(2)),
            )))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_surface_becomes_a_mirror_at_grazing_incidence() {
        let d = htsg_data(&HtsgOptions::aluminium("unused.png")).unwrap();
        for c in &d.curves {
            // Essentially 0 at normal incidence, growing toward 1 at grazing incidence.
            assert!(c.specular_fraction[0] < 1e-10);
            assert!(c.specular_fraction[85] > 0.5, "{}", c.specular_fraction[85]);
            assert!(c.specular_fraction.windows(2).all(|w| w[1] >= w[0] - 1e-12));
            // The series needs more than ten terms where g is large (the warning).
            assert!(c.terms[0] > 10, "{}", c.terms[0]);
        }
        // Sooner in the red than in the blue: g scales as 1 / lambda^2.
        assert!(d.curves[2].specular_fraction[80] > d.curves[0].specular_fraction[80]);
    }
}
