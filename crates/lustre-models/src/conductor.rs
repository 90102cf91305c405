//! # Conductor — a metal given by its complex index of refraction n + ik
//!
//! A polished metal is a mirror whose reflectance, and therefore colour, comes from its
//! optical constants: n (refraction) and k (absorption). Smooth, it reflects a sharp image
//! (a Dirac delta lobe); rough, it is a microfacet surface whose facets are that mirror.
//! There is no diffuse term: light that enters a metal is absorbed within nanometres.
//!
//! **References.** Fresnel's equations for an absorbing medium (M. Born and E. Wolf,
//! *Principles of Optics*, Sec. 14.2; fresnel module, Eq. 2). The rough version is the
//! microfacet model of B. Walter et al., "Microfacet Models for Refraction through Rough
//! Surfaces", EGSR 2007, Eq. (20) (microfacet module, Eq. M1):
//!
//! 1. smooth: f_r = F(cos theta_o) delta(wi - R(wo)) / cos theta_i, R the mirror direction;
//! 2. rough: f_r = F(wo . h) D(h) G(wo, wi) / (4 cos theta_o cos theta_i).
//!
//! **Parameters.** Declared once, as the `Param` handles before `PARAMS` in this file;
//! `lustre models conductor` and docs/models.md list them with their defaults, ranges and
//! the choices they depend on.
//!
//! The default n, k are a neutral, silvery test metal (F0 = 0.92), not a measured material.
//!
//! **Measured metals.** `material = "Cu"` (or Au, Ag, Al, Cr, Fe, Ni, Ti, W, brass, and the
//! alternative tables `Cu_McPeak`, `Au_pbrt`, ...: the names of `lustre_core::color::ior`,
//! each with the publication of its measurement, listed by `lustre models conductor`), or
//! `ior_file = "my_metal.csv"` (a header row and `#` comments allowed; linear between rows,
//! end values held), replaces `eta` and `k`. In spectral mode n(lambda), k(lambda) are read
//! at each lane's wavelength through [`Conductor::with_spectral_constants`]. In RGB mode
//! the reflectance is that of [`fit_rgb`]: the metal's spectral Fresnel reflectance is
//! integrated against the CIE observer under D65 at normal incidence and at 60 degrees, and
//! each CIE channel X, Y, Z (relative to white) gets the index (n, k) whose Fresnel curve
//! passes through both of its values (the F0 and edge tint of B. Gulbrandsen, "Artist
//! Friendly Metallic Fresnel", JCGT 3(4), 2014, fitted to the integrated colour rather than
//! chosen by hand); the three curves are mapped to linear sRGB. RGB mode then renders the
//! spectral colour at 0 and 60 degrees exactly, within 0.06 % at 30, 2.2 % at 75 and 3.2 %
//! at 85 degrees (worst channel of every shipped metal, tested), white at grazing. The fit
//! runs once per table (cached) and at build for an `ior_file`.
//! An unknown name is refused with the list of known ones.
//!
//! **Deviations.** In spectral mode user-given n, k triples are interpolated linearly in
//! wavelength between the lanes' representative wavelengths (fresnel module,
//! `index_lanes`). The RGB-mode fit reproduces the integrated colour of the reflectance, not
//! of every product of it with other spectra: a metal seen in a coloured light or after
//! several bounces differs between the modes, as any RGB rendering does. Delta lobes are
//! invisible under point lights: a smooth conductor lit only by point lights renders black,
//! by physics (the loader/renderers warn).
//!
//! ```toml
//! [[material]]
//! name = "brushed_metal"
//! model = "conductor"
//! eta = [0.2, 0.9, 1.1]
//! k = [3.9, 2.4, 2.2]
//! alpha_x = 0.05
//! alpha_y = 0.3
//! ```

use crate::common::splat;
use crate::fresnel::{self, conductor as fresnel_conductor};
use crate::microfacet::{d3, MicrofacetLobe};
use crate::params::Roughness;
use lustre_core::brdf::{
    Brdf, BrdfSample, Built, EvalContext, LobeFlags, ModelInfo, ParamError, ParamInfo, ParamSet,
};
use lustre_core::color::ior::{self, ComplexIor};
use lustre_core::math::{Vec2, Vec3};
use lustre_core::schema::{Colour, FilePath, Param, Text};
use lustre_core::spectrum::{Rgb, Spectrum, Wavelengths, LANES};
use std::sync::{Arc, OnceLock};

/// Optical constants as a function of wavelength (nm): (n, k). The measured-data module
/// provides these; see the manual page.
pub type SpectralConstants = Arc<dyn Fn(f32) -> (f32, f32) + Send + Sync>;

#[derive(Clone)]
pub struct Conductor {
    pub eta: Rgb,
    pub k: Rgb,
    /// None: a smooth mirror (delta lobe).
    pub lobe: Option<MicrofacetLobe>,
    /// Measured n(lambda), k(lambda), used in spectral mode when present.
    pub spectral: Option<SpectralConstants>,
    /// The same metal's RGB-mode reflectance ([`fit_rgb`]), used in RGB mode when present
    /// instead of `eta` and `k`.
    pub rgb_fit: Option<RgbFit>,
}

impl std::fmt::Debug for Conductor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Conductor")
            .field("eta", &self.eta)
            .field("k", &self.k)
            .field("lobe", &self.lobe)
            .field("spectral", &self.spectral.is_some())
            .field("rgb_fit", &self.rgb_fit)
            .finish()
    }
}

impl Conductor {
    /// The hook for measured metals: evaluate n and k from a function of wavelength in
    /// spectral mode (RGB mode keeps the triples, which the data module can set from the
    /// same data at the representative wavelengths).
    pub fn with_spectral_constants(mut self, f: SpectralConstants) -> Conductor {
        self.spectral = Some(f);
        self
    }

    /// F per lane at the cosine `cos` (fresnel Eq. 2).
    pub fn fresnel(&self, cos: f64, ctx: &EvalContext) -> Spectrum {
        if let (Some(fit), lustre_core::spectrum::ColorMode::Rgb) = (&self.rgb_fit, ctx.mode) {
            let f = fit.reflectance(cos);
            return Spectrum::rgb(f[0] as f32, f[1] as f32, f[2] as f32);
        }
        let (n, k) = self.constants(ctx);
        let mut out = [0f32; LANES];
        for (i, o) in out.iter_mut().enumerate() {
            *o = fresnel_conductor(cos, n[i] as f64, k[i] as f64) as f32;
        }
        Spectrum(out)
    }

    fn constants(&self, ctx: &EvalContext) -> (Spectrum, Spectrum) {
        match (&self.spectral, ctx.mode) {
            (Some(f), lustre_core::spectrum::ColorMode::Spectral) => {
                let Wavelengths(l) = ctx.lambdas;
                let mut n = [0f32; LANES];
                let mut k = [0f32; LANES];
                for i in 0..LANES {
                    (n[i], k[i]) = f(l[i]);
                }
                (Spectrum(n), Spectrum(k))
            }
            _ => (
                crate::fresnel::index_lanes(self.eta, ctx),
                crate::fresnel::index_lanes(self.k, ctx),
            ),
        }
    }
}

impl Brdf for Conductor {
    fn eval(&self, wo: Vec3, wi: Vec3, ctx: &EvalContext) -> Spectrum {
        let Some(lobe) = &self.lobe else {
            return Spectrum::ZERO; // a delta lobe has no finite value
        };
        match lobe.eval(d3(wo), d3(wi)) {
            Some((dg, m)) if dg > 0.0 => self.fresnel(d3(wo).dot(m), ctx) * splat(dg), // Eq. (2)
            _ => Spectrum::ZERO,
        }
    }

    fn sample(&self, wo: Vec3, u: Vec2, ctx: &EvalContext) -> Option<BrdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        let Some(lobe) = &self.lobe else {
            // Eq. (1): the mirror direction with probability 1, weight F / cos theta_i.
            let wi = Vec3::new(-wo.x, -wo.y, wo.z);
            return Some(BrdfSample {
                wi,
                f: self.fresnel(wo.z as f64, ctx) * (1.0 / wi.z),
                pdf: 1.0,
                is_delta: true,
            });
        };
        let (wi, _) = lobe.sample(d3(wo), u.as_dvec2())?;
        let wi = wi.as_vec3();
        BrdfSample::at(self, wo, wi, ctx)
    }

    fn pdf(&self, wo: Vec3, wi: Vec3, _ctx: &EvalContext) -> f32 {
        match &self.lobe {
            Some(lobe) => lobe.pdf(d3(wo), d3(wi)) as f32,
            None => 0.0,
        }
    }

    fn lobes(&self) -> LobeFlags {
        self.lobe
            .as_ref()
            .map_or(LobeFlags::SPECULAR, |l| l.ndf.glossy_flags())
    }
}

/// The angle of incidence, besides normal incidence, at which [`fit_rgb`] matches the
/// spectral colour: 60 degrees, where a metal's Fresnel curve has begun to turn toward
/// grazing white (Gulbrandsen's edge tint governs this part of the curve).
pub const FIT_ANGLE_DEG: f64 = 60.0;

/// RGB-mode reflectance of a measured metal ([`fit_rgb`]): a Fresnel curve per CIE XYZ
/// channel (relative to white), turned into linear sRGB.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RgbFit {
    /// The spectral reflectance projected to linear sRGB under D65 at normal incidence and
    /// at [`FIT_ANGLE_DEG`]: what the fit reproduces.
    pub f0: [f64; 3],
    pub f60: [f64; 3],
    /// Per XYZ channel (X / X_white, Y / Y_white, Z / Z_white) the index n + ik whose Fresnel
    /// curve passes through that channel's reflectance at both angles.
    pub eta: [f64; 3],
    pub k: [f64; 3],
    /// Gulbrandsen's edge tint g of each channel's index ([`fresnel::gulbrandsen_edge_tint`]).
    pub edge_tint: [f64; 3],
    /// Linear sRGB from the three relative XYZ reflectances: XYZ -> sRGB times the white.
    to_rgb: [[f64; 3]; 3],
}

impl RgbFit {
    /// Linear sRGB reflectance at the cosine `cos`: 1 (white) at grazing incidence, `f0` at
    /// normal incidence and `f60` at 60 degrees.
    pub fn reflectance(&self, cos: f64) -> [f64; 3] {
        let f: [f64; 3] = std::array::from_fn(|j| fresnel_conductor(cos, self.eta[j], self.k[j]));
        std::array::from_fn(|c| (0..3).map(|j| self.to_rgb[c][j] * f[j]).sum())
    }
}

/// The spectral Fresnel reflectance of `ior` at the cosine `cos`, integrated against the CIE
/// 1931 observer under D65 at 1 nm and expressed in linear sRGB (a white mirror is 1).
pub fn spectral_reflectance_rgb(ior: &dyn Fn(f32) -> (f32, f32), cos: f64) -> [f64; 3] {
    lustre_core::color::reflectance_to_srgb(|l| {
        let (n, k) = ior(l);
        fresnel_conductor(cos, n as f64, k as f64)
    })
}

/// The RGB-mode reflectance of a metal given by n(lambda), k(lambda).
///
/// Its spectral Fresnel reflectance is integrated against the CIE observer under D65 at
/// normal incidence and at [`FIT_ANGLE_DEG`]. Each CIE channel, divided by white's, lies in
/// [0, 1] (a reflectance at most 1 at every wavelength has X <= X_white), so a Fresnel curve
/// can pass through both of its values: the index of
/// [`fresnel::conductor_from_two_reflectances`]. RGB mode evaluates the three curves and
/// maps them to linear sRGB, which is linear, so it renders the spectral colour at both
/// angles exactly, turns white at grazing incidence like every Fresnel curve, and stays a
/// real Fresnel curve per channel in between. (Fitting per sRGB channel instead cannot
/// work for gold: the red of its normal-incidence colour is 1.04, outside the gamut, and no
/// Fresnel curve exceeds 1.)
pub fn fit_rgb(ior: &dyn Fn(f32) -> (f32, f32)) -> RgbFit {
    use lustre_core::color::{linear_srgb_to_xyz, xyz_to_linear_srgb};
    let cos60 = FIT_ANGLE_DEG.to_radians().cos();
    let f0 = spectral_reflectance_rgb(ior, 1.0);
    let f60 = spectral_reflectance_rgb(ior, cos60);
    let white = linear_srgb_to_xyz([1.0; 3]);
    let relative = |rgb: [f64; 3]| {
        let xyz = linear_srgb_to_xyz(rgb);
        std::array::from_fn::<f64, 3, _>(|j| (xyz[j] / white[j]).clamp(0.0, 1.0))
    };
    let (t0, t60) = (relative(f0), relative(f60));
    let mut fit = RgbFit {
        f0,
        f60,
        eta: [0.0; 3],
        k: [0.0; 3],
        edge_tint: [0.0; 3],
        to_rgb: [[0.0; 3]; 3],
    };
    for j in 0..3 {
        let (n, k) = fresnel::conductor_from_two_reflectances(t0[j], t60[j], cos60);
        fit.eta[j] = n;
        fit.k[j] = k;
        fit.edge_tint[j] = fresnel::gulbrandsen_edge_tint(t0[j].clamp(1e-4, 0.9999), n);
        let mut unit = [0.0; 3];
        unit[j] = white[j];
        for (row, v) in fit.to_rgb.iter_mut().zip(xyz_to_linear_srgb(unit)) {
            row[j] = v;
        }
    }
    fit
}

/// [`fit_rgb`] of a shipped table, computed on first use and kept.
pub fn fit_rgb_named(name: &str) -> Option<&'static RgbFit> {
    static FITS: OnceLock<Vec<OnceLock<RgbFit>>> = OnceLock::new();
    let names = ior::names();
    let i = names.iter().position(|n| n.eq_ignore_ascii_case(name))?;
    let fits = FITS.get_or_init(|| names.iter().map(|_| OnceLock::new()).collect());
    let table = ior::named(names[i])?;
    Some(fits[i].get_or_init(|| fit_rgb(&|l| table.at(l))))
}

/// The shipped tables and the RGB-mode (n, k) fitted to each (the metals among them: tables
/// with k > 0.5 at 550 nm), as `lustre models conductor` prints them.
pub fn measured_tables_text() -> String {
    let mut out = String::from(
        "    Measured tables (material = NAME; or ior_file = a CSV of wavelength_nm, n, k):\n",
    );
    for line in ior::catalogue() {
        out.push_str(&format!("      {line}\n"));
    }
    out.push_str(&format!(
        "    RGB mode: the spectral reflectance in linear sRGB (D65) at 0 and {FIT_ANGLE_DEG} \
         degrees, reproduced by one Fresnel curve (n, k) per CIE X, Y, Z channel:\n"
    ));
    for name in ior::names() {
        let table = ior::named(name).expect("listed");
        if table.at(550.0).1 < 0.5 {
            continue;
        }
        let f = fit_rgb_named(name).expect("listed");
        let t = |v: [f64; 3]| format!("[{:.3}, {:.3}, {:.3}]", v[0], v[1], v[2]);
        out.push_str(&format!(
            "      {name:10} F0 {}  F60 {}  n {}  k {}\n",
            t(f.f0),
            t(f.f60),
            t(f.eta),
            t(f.k)
        ));
    }
    out
}

/// The table of the shipped metals' RGB-mode values that docs/color.md shows (a test checks
/// the manual holds exactly this text).
pub fn rgb_table_markdown() -> String {
    let t = |v: [f64; 3]| format!("{:.3}, {:.3}, {:.3}", v[0], v[1], v[2]);
    let mut out = String::from(
        "| metal | measurement | F0 (linear sRGB) | F(60 deg) | n (X, Y, Z) | k (X, Y, Z) |\n\
         |---|---|---|---|---|---|\n",
    );
    for name in ior::names() {
        if ior::named(name).expect("listed").at(550.0).1 < 0.5 {
            continue;
        }
        let f = fit_rgb_named(name).expect("listed");
        let cite = ior::entry(name).expect("listed").cite;
        out.push_str(&format!(
            "| `{name}` | {cite} | {} | {} | {} | {} |\n",
            t(f.f0),
            t(f.f60),
            t(f.eta),
            t(f.k)
        ));
    }
    out
}

const ETA: Param<Colour> = Param::colour(
    "eta",
    0.01,
    10.0,
    [0.2, 0.2, 0.2],
    "real part n of the complex index of refraction, per RGB lane",
);
const K: Param<Colour> = Param::colour(
    "k",
    0.0,
    20.0,
    [3.0, 3.0, 3.0],
    "extinction coefficient k (imaginary part of the index), per RGB lane",
);
const ROUGHNESS: Roughness = Roughness::new(0.1, 0.0, "ggx", "smith");
const MATERIAL: Param<Text> = Param::text(
    "material",
    "",
    "name of a measured metal (Cu, Au, Ag, Al, Cr, Fe, Ni, Ti, W, brass, \
     Cu_McPeak, Au_pbrt, ...; sources listed below): overrides eta and k",
);
const IOR_FILE: Param<FilePath> = Param::file(
    "ior_file",
    "a CSV of wavelength_nm, n, k (header and # comments allowed): overrides \
     material, eta and k",
);

const R: [ParamInfo; 5] = ROUGHNESS.infos();
static PARAMS: &[ParamInfo] = &[
    ETA.info,
    K.info,
    R[0],
    R[1],
    R[2],
    R[3],
    R[4],
    MATERIAL.info,
    IOR_FILE.info,
];

/// Measured constants from the parameters: `ior_file` (read and fitted now) or `material`
/// (a shipped table, fitted once per process).
fn measured_constants(p: &ParamSet) -> Result<Option<(Arc<ComplexIor>, RgbFit)>, ParamError> {
    let file = IOR_FILE.read(p);
    if !file.trim().is_empty() {
        let text = std::fs::read_to_string(&file)
            .map_err(|e| ParamError::new("ior_file", format!("cannot read {file}: {e}")))?;
        let table = ComplexIor::from_csv(&file, &text)
            .map_err(|e| ParamError::new("ior_file", format!("{file}: {e}")))?;
        let bad = table
            .n
            .value
            .iter()
            .chain(&table.k.value)
            .position(|v| !(v.is_finite() && *v >= 0.0));
        if let Some(i) = bad {
            return Err(ParamError::new(
                "ior_file",
                format!(
                    "{file}: value {} of n, k is not a finite number >= 0",
                    i + 1
                ),
            ));
        }
        let fit = fit_rgb(&|l| table.at(l));
        return Ok(Some((Arc::new(table), fit)));
    }
    let material = MATERIAL.read(p);
    if material.is_empty() {
        return Ok(None);
    }
    let unknown = || {
        ParamError::new(
            "material",
            format!(
                "no measured optical constants named '{material}' (known: {}); or give \
                 ior_file = \"metal.csv\", or eta = [n_r, n_g, n_b] and k = [k_r, k_g, k_b]",
                ior::names().join(", ")
            ),
        )
    };
    let table = ior::named(&material).ok_or_else(unknown)?;
    let fit = *fit_rgb_named(&material).ok_or_else(unknown)?;
    Ok(Some((Arc::new(table.clone()), fit)))
}

fn build(p: &ParamSet) -> Result<Built, ParamError> {
    let measured = measured_constants(p)?;
    let (ax, ay) = ROUGHNESS.alphas(p);
    let lobe = (ax > 0.0 || ay > 0.0).then(|| ROUGHNESS.lobe(p, ax, ay));
    let smooth = lobe.is_none();
    let mut m = Conductor {
        eta: ETA.rgb(p),
        k: K.rgb(p),
        lobe,
        spectral: None,
        rgb_fit: None,
    };
    if let Some((table, fit)) = measured {
        m.rgb_fit = Some(fit);
        m = m.with_spectral_constants(Arc::new(move |lambda| table.at(lambda)));
    }
    let mut built = Built::new(m);
    if smooth {
        built = built.warn(
            "a smooth conductor (alpha = 0) is a perfect mirror: point and directional lights \
             contribute nothing to it (a delta lobe); it shows only reflections of area lights \
             and the environment in the ray tracer",
        );
    }
    Ok(built)
}

pub static INFO: ModelInfo = ModelInfo {
    key: "conductor",
    title: "Conductor (smooth or rough metal, complex index n + ik)",
    citation: "Fresnel equations for absorbing media: M. Born and E. Wolf, Principles of Optics, \
               7th ed., Cambridge University Press, 1999, Sec. 14.2; rough surfaces: B. Walter, \
               S. R. Marschner, H. Li, K. E. Torrance, Microfacet Models for Refraction through \
               Rough Surfaces, EGSR 2007",
    summary: "A metal from its optical constants: a mirror, or a microfacet surface of mirrors.",
    params: PARAMS,
    build,
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::conformance::{self, Expect};
    use crate::fresnel;
    use lustre_core::brdf::ParamValue;

    fn build_with(alpha: (f64, f64), dist: &str) -> Built {
        INFO.instantiate(
            &ParamSet::new()
                .with("alpha_x", ParamValue::Float(alpha.0))
                .with("alpha_y", ParamValue::Float(alpha.1))
                .with("alpha", ParamValue::Float(alpha.0.max(alpha.1)))
                .with("distribution", ParamValue::Text(dist.into()))
                .with("eta", ParamValue::Color([0.2, 0.9, 1.1]))
                .with("k", ParamValue::Color([3.9, 2.4, 2.2])),
        )
        .unwrap()
    }

    #[test]
    fn conformance_rough() {
        for (dist, alphas) in [
            (
                "ggx",
                &[(0.02, 0.02), (0.3, 0.3), (0.05, 0.4), (0.9, 0.9)][..],
            ),
            ("beckmann", &[(0.02, 0.02), (0.05, 0.4), (0.9, 0.9)][..]),
            ("gaussian", &[(0.1, 0.1), (0.05, 0.4)][..]),
        ] {
            for &alpha in alphas {
                let b = build_with(alpha, dist);
                conformance::check(b.brdf.as_ref(), &Expect::reciprocal_conserving());
            }
        }
    }

    #[test]
    fn smooth_is_a_delta_mirror_with_the_fresnel_weight() {
        let b = build_with((0.0, 0.0), "ggx");
        assert_eq!(b.warnings.len(), 1);
        let m = b.brdf.as_ref();
        assert_eq!(m.lobes(), LobeFlags::SPECULAR);
        conformance::check(m, &Expect::reciprocal_conserving());
        let ctx = EvalContext::RGB;
        let wo = Vec3::new(0.6, 0.0, 0.8);
        let s = m.sample(wo, Vec2::new(0.3, 0.7), &ctx).unwrap();
        assert!(s.is_delta && (s.wi - Vec3::new(-0.6, 0.0, 0.8)).length() < 1e-6);
        assert!(m.eval(wo, s.wi, &ctx).is_black());
        // The albedo is F(theta_o) per lane.
        let a = m.albedo(wo, &ctx);
        for (c, (n, k)) in [(0.2, 3.9), (0.9, 2.4), (1.1, 2.2)].into_iter().enumerate() {
            let f = fresnel::conductor(0.8, n, k) as f32;
            assert!((a[c] - f).abs() < 1e-4, "lane {c}: {} vs {f}", a[c]);
        }
    }

    #[test]
    fn normal_incidence_albedo_tends_to_f0_for_a_smooth_surface() {
        let b = build_with((0.02, 0.02), "ggx");
        let a = conformance::albedo_adaptive(b.brdf.as_ref(), Vec3::Z, &EvalContext::RGB);
        let f0 = fresnel::conductor_f0(0.2, 3.9);
        assert!((a[0] - f0).abs() < 0.01, "{} vs {f0}", a[0]);
    }

    #[test]
    fn measured_materials_by_name() {
        let e = INFO
            .instantiate(&ParamSet::new().with("material", ParamValue::Text("unobtainium".into())))
            .unwrap_err();
        assert_eq!(e.param, "material");
        assert!(
            e.message.contains("Cu") && e.message.contains("eta"),
            "{}",
            e.message
        );
        // Copper: red lane brighter than blue head-on, in RGB and in spectral mode, and the
        // spectral lanes read the table itself.
        let b = INFO
            .instantiate(
                &ParamSet::new()
                    .with("material", ParamValue::Text("Cu".into()))
                    .with("alpha", ParamValue::Float(0.0)),
            )
            .unwrap();
        let a = b.brdf.albedo(Vec3::Z, &EvalContext::RGB);
        assert!(a[0] > a[1] && a[1] > a[2], "{a:?}");
        let table = ior::named("Cu").unwrap();
        let ctx = EvalContext {
            mode: lustre_core::spectrum::ColorMode::Spectral,
            lambdas: Wavelengths([450.0, 520.0, 600.0, 680.0]),
        };
        let s = b.brdf.albedo(Vec3::Z, &ctx);
        for (i, l) in [450.0f32, 520.0, 600.0, 680.0].iter().enumerate() {
            let (n, k) = table.at(*l);
            let f0 = fresnel::conductor_f0(n as f64, k as f64) as f32;
            assert!((s[i] - f0).abs() < 1e-4, "{l} nm: {} vs {f0}", s[i]);
        }
        conformance::check(b.brdf.as_ref(), &Expect::reciprocal_conserving());
    }

    /// A smooth conductor from the measured table `name` (or other parameters).
    fn smooth(params: ParamSet) -> Built {
        INFO.instantiate(&params.with("alpha", ParamValue::Float(0.0)))
            .unwrap()
    }

    /// The metals among the shipped tables (the dielectrics BK7, water, PMMA have k ~ 0).
    fn shipped_metals() -> Vec<&'static str> {
        ior::names()
            .into_iter()
            .filter(|n| ior::named(n).unwrap().at(550.0).1 > 0.5)
            .collect()
    }

    /// Reflectance of a smooth conductor seen at `deg` from the normal: the weight of its
    /// mirror sample times the cosine, F per lane.
    fn reflectance_at(b: &Built, deg: f64, ctx: &EvalContext) -> Spectrum {
        let t = deg.to_radians();
        let wo = Vec3::new(t.sin() as f32, 0.0, t.cos() as f32);
        let s = b.brdf.sample(wo, Vec2::new(0.5, 0.5), ctx).unwrap();
        assert!(s.is_delta);
        s.f * s.wi.z
    }

    /// The same surface in spectral mode, one wavelength at a time at 1 nm, projected to
    /// linear sRGB under D65.
    fn spectral_projection(b: &Built, deg: f64) -> [f64; 3] {
        lustre_core::color::reflectance_to_srgb(|l| {
            reflectance_at(b, deg, &EvalContext::spectral(Wavelengths([l; 4])))[0] as f64
        })
    }

    #[test]
    fn rgb_mode_matches_the_spectral_colour_of_every_shipped_metal() {
        // For every shipped metal: the RGB-mode reflectance at normal incidence and at 60
        // degrees is the spectral reflectance projected to linear sRGB (the fit makes both
        // exact; measured 6e-8, tolerance 1e-4). Between and beyond, one Fresnel curve per
        // CIE channel is not the mixture of curves the channel integrates: measured worst
        // (red, brass and gold) 5.6e-4 at 30 degrees, 2.2 % at 75, 3.2 % at 85.
        let metals = shipped_metals();
        assert!(metals.len() >= 14, "{metals:?}");
        let angles = [
            (0.0, 1e-4),
            (60.0, 1e-4),
            (30.0, 0.01),
            (75.0, 0.03),
            (85.0, 0.05),
        ];
        let mut worst = [0f64; 5];
        for name in metals {
            let b = smooth(ParamSet::new().with("material", ParamValue::Text(name.into())));
            for (a, (deg, tol)) in angles.into_iter().enumerate() {
                let rgb = reflectance_at(&b, deg, &EvalContext::RGB);
                let spec = spectral_projection(&b, deg);
                for c in 0..3 {
                    let rel = (rgb[c] as f64 - spec[c]).abs() / spec[c];
                    worst[a] = worst[a].max(rel);
                    assert!(
                        rel < tol,
                        "{name} at {deg} deg, channel {c}: RGB {rgb:?} vs spectral {spec:?}"
                    );
                }
            }
        }
        println!("worst relative error at {angles:?}: {worst:?}");
    }

    #[test]
    fn three_wavelengths_miss_the_colour_of_gold() {
        // The simple alternative to the fit, n, k read at 630, 532, 465 nm, gives gold's
        // normal-incidence colour far off the integrated one (measured -9 %, -3 %, +11 %;
        // over 5 % in the blue asserted), so the test above can tell the two apart.
        let au = ior::named("Au").unwrap();
        let spec = spectral_reflectance_rgb(&|l| au.at(l), 1.0);
        let three: Vec<f64> = [630.0, 532.0, 465.0]
            .iter()
            .map(|&l| {
                let (n, k) = au.at(l);
                fresnel::conductor_f0(n as f64, k as f64)
            })
            .collect();
        let miss: Vec<f64> = (0..3).map(|c| (three[c] - spec[c]) / spec[c]).collect();
        println!("gold F0 at three wavelengths {three:?}, integrated {spec:?}: {miss:?}");
        assert!(miss[2].abs() > 0.05, "{miss:?}");
    }

    #[test]
    fn a_wavelength_independent_index_is_fitted_to_itself() {
        // A constant n + ik reflects the same at every wavelength, so its projection is that
        // grey and the fit must return the very n, k in every channel.
        for (n, k) in [(0.2, 3.9), (1.1, 2.2), (2.5, 0.8)] {
            let f = fit_rgb(&|_| (n as f32, k as f32));
            for c in 0..3 {
                assert!(
                    (f.eta[c] - n).abs() < 1e-3 && (f.k[c] - k).abs() < 1e-3,
                    "({n}, {k}): fitted ({}, {})",
                    f.eta[c],
                    f.k[c]
                );
            }
        }
    }

    #[test]
    fn a_csv_of_n_and_k_is_read_and_fitted() {
        let dir = std::env::temp_dir().join(format!("lustre-conductor-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        // The copper table itself as a user file: the same RGB constants as material = "Cu".
        let cu = ior::named("Cu").unwrap();
        let mut csv = String::from("# copper, Johnson and Christy\nwavelength_nm,n,k\n");
        for (i, l) in cu.n.lambda.iter().enumerate() {
            csv.push_str(&format!("{l},{},{}\n", cu.n.value[i], cu.k.value[i]));
        }
        let path = dir.join("cu.csv");
        std::fs::write(&path, csv).unwrap();
        let file = smooth(
            ParamSet::new()
                .with("ior_file", ParamValue::Text(path.display().to_string()))
                .with("material", ParamValue::Text("Ag".into())),
        );
        let named = smooth(ParamSet::new().with("material", ParamValue::Text("Cu".into())));
        for ctx in [
            EvalContext::RGB,
            EvalContext::spectral(Wavelengths([420.0, 510.0, 600.0, 700.0])),
        ] {
            assert_eq!(
                reflectance_at(&file, 40.0, &ctx),
                reflectance_at(&named, 40.0, &ctx)
            );
        }
        // Errors name the parameter, the file and the line.
        let bad = dir.join("bad.csv");
        std::fs::write(&bad, "wavelength,n,k\n400,0.5,2\n500,x,2\n").unwrap();
        let e = INFO
            .instantiate(
                &ParamSet::new().with("ior_file", ParamValue::Text(bad.display().to_string())),
            )
            .unwrap_err();
        assert_eq!(e.param, "ior_file");
        assert!(
            e.message.contains("bad.csv") && e.message.contains("line 3"),
            "{}",
            e.message
        );
        let e = INFO
            .instantiate(&ParamSet::new().with(
                "ior_file",
                ParamValue::Text(dir.join("missing.csv").display().to_string()),
            ))
            .unwrap_err();
        assert!(e.message.contains("missing.csv"), "{}", e.message);
    }

    #[test]
    fn the_tables_text_names_every_source_and_fit() {
        let t = measured_tables_text();
        for m in ior::MATERIALS {
            assert!(t.contains(m.source), "{}", m.name);
        }
        assert!(t.contains("Cu_McPeak") && t.contains("F60 ["), "{t}");
    }

    #[test]
    fn the_manual_shows_the_computed_table() {
        // docs/color.md carries the output of rgb_table_markdown(); when the data or the fit
        // change, this prints the new table to paste.
        let manual = include_str!("../../../docs/color.md");
        let table = rgb_table_markdown();
        assert!(
            manual.contains(&table),
            "docs/color.md should hold:\n{table}"
        );
    }

    #[test]
    fn spectral_hook_reads_constants_per_wavelength() {
        let Built { brdf: _, .. } = build_with((0.2, 0.2), "ggx");
        let c = Conductor {
            eta: Rgb([1.0; 3]),
            k: Rgb([1.0; 3]),
            lobe: None,
            spectral: None,
            rgb_fit: None,
        }
        .with_spectral_constants(Arc::new(|l| (0.2, l / 100.0)));
        let ctx = EvalContext {
            mode: lustre_core::spectrum::ColorMode::Spectral,
            lambdas: Wavelengths([400.0, 500.0, 600.0, 700.0]),
        };
        let f = c.fresnel(1.0, &ctx);
        for (i, l) in [400.0, 500.0, 600.0, 700.0].iter().enumerate() {
            let expect = fresnel::conductor_f0(0.2, l / 100.0) as f32;
            assert!((f[i] - expect).abs() < 1e-6);
        }
    }
}
