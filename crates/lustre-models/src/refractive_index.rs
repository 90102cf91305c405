//! # Refractive index — the number, table or formula a dielectric reads its index from
//!
//! Shared by `dielectric`, `rough_dielectric` and `thin_dielectric`. The interior's index
//! n(lambda) comes from exactly one of:
//!
//! | parameter | default | meaning |
//! |---|---|---|
//! | `ior` | 1.5 | a constant index (no dispersion), in [0.01, 10] |
//! | `ior_table` | "" | a shipped measured table: `BK7` (SCHOTT N-BK7), `water` (20 C), `PMMA` |
//! | `ior_file` | "" | a CSV of `wavelength_nm, n` (header and `#` comments allowed) |
//! | `ior_formula` | "" | `"cauchy A B [C]"` or `"sellmeier B1 B2 B3 C1 C2 C3"` (lambda in um) |
//! | `ext_ior` | 1 | the constant index of the medium outside (1.333 for glass under water) |
//! | `absorption_color` | [1, 1, 1] | the fraction of light the interior lets through ... |
//! | `absorption_distance` | 1 | ... over this many scene units (Beer-Lambert) |
//!
//! **Formulas.** Cauchy (A. L. Cauchy 1836): n(lambda) = A + B / lambda^2 + C / lambda^4 (R1).
//! Sellmeier (W. Sellmeier 1871; the form of SCHOTT's catalogue):
//! n^2(lambda) = 1 + sum_j B_j lambda^2 / (lambda^2 - C_j) (R2), lambda in micrometres, C_j in
//! um^2. A table is linear between rows.
//!
//! **Which wavelength.** In spectral mode the models read the index at the sample's hero
//! wavelength (lane 0), and a dispersive index makes the tracer keep that wavelength alone
//! after the interface (pbrt-v4's terminated secondary wavelengths), so the render stays
//! unbiased. In RGB mode every lane uses the index at [`RGB_WAVELENGTH_NM`] = 589.3 nm (the
//! sodium D line, where catalogue indices n_D are quoted).
//!
//! **Checks.** A table or formula must give a finite index > 0 at every wavelength the
//! spectral renderer samples (360-830 nm), or the scene is refused, naming the parameter.
//! Absorption is Beer-Lambert, T(d) = exp(-sigma_a d) (A. Beer 1852) (R3), with
//! sigma_a = -ln(absorption_color) / absorption_distance per lane.

use lustre_core::brdf::{EvalContext, ParamError, ParamInfo, ParamSet};
use lustre_core::color::{Tabulated, LAMBDA_MAX, LAMBDA_MIN};
use lustre_core::schema::{Colour, FilePath, Float, Param, Text};
use lustre_core::spectrum::{ColorMode, Spectrum};

/// The wavelength whose index RGB-mode renders use.
pub const RGB_WAVELENGTH_NM: f32 = 589.3;

/// The shipped tables a dielectric may name (the metals of the same catalogue are refused).
pub const TABLES: &[&str] = &["BK7", "water", "PMMA"];

/// n(lambda) of the interior.
#[derive(Clone, Debug, PartialEq)]
pub enum IndexCurve {
    Constant(f64),
    Table(Tabulated),
    /// Eq. (R1): A, B (um^2), C (um^4).
    Cauchy([f64; 3]),
    /// Eq. (R2): B1, B2, B3, C1, C2, C3 (um^2).
    Sellmeier([f64; 6]),
}

impl IndexCurve {
    /// n at wavelength `l` nm.
    pub fn at(&self, l: f32) -> f64 {
        let um = l as f64 * 1e-3;
        match self {
            IndexCurve::Constant(n) => *n,
            IndexCurve::Table(t) => t.at(l) as f64,
            IndexCurve::Cauchy([a, b, c]) => a + b / (um * um) + c / (um * um * um * um), // Eq. (R1)
            IndexCurve::Sellmeier(k) => {
                let l2 = um * um;
                let mut n2 = 1.0;
                for j in 0..3 {
                    n2 += k[j] * l2 / (l2 - k[j + 3]); // Eq. (R2)
                }
                if n2 > 0.0 {
                    n2.sqrt()
                } else {
                    f64::NAN
                }
            }
        }
    }

    pub fn is_constant(&self) -> bool {
        matches!(self, IndexCurve::Constant(_))
    }

    /// Parse `"cauchy A B [C]"` or `"sellmeier B1 B2 B3 C1 C2 C3"`.
    pub fn parse_formula(text: &str) -> Result<IndexCurve, String> {
        let mut words = text.split_whitespace();
        let kind = words.next().unwrap_or("").to_ascii_lowercase();
        let numbers: Vec<f64> = words
            .map(|w| {
                w.parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| format!("'{w}' is not a finite number"))
            })
            .collect::<Result<_, _>>()?;
        match (kind.as_str(), numbers.len()) {
            ("cauchy", 2) => Ok(IndexCurve::Cauchy([numbers[0], numbers[1], 0.0])),
            ("cauchy", 3) => Ok(IndexCurve::Cauchy([numbers[0], numbers[1], numbers[2]])),
            ("sellmeier", 6) => {
                let mut k = [0.0; 6];
                k.copy_from_slice(&numbers);
                Ok(IndexCurve::Sellmeier(k))
            }
            ("cauchy", n) => Err(format!("cauchy takes 2 or 3 numbers (A B [C]), got {n}")),
            ("sellmeier", n) => Err(format!(
                "sellmeier takes 6 numbers (B1 B2 B3 C1 C2 C3), got {n}"
            )),
            _ => Err(format!(
                "'{text}' is not a formula: write \"cauchy A B [C]\" or \"sellmeier B1 B2 B3 C1 C2 C3\" \
                 (lambda in micrometres)"
            )),
        }
    }

    /// The first wavelength of 360-830 nm (1 nm steps, and the ends) where n is not a finite
    /// number > 0, with its value.
    fn first_bad_wavelength(&self) -> Option<(f32, f64)> {
        let steps = (LAMBDA_MAX - LAMBDA_MIN) as usize;
        (0..=steps)
            .map(|i| LAMBDA_MIN + i as f32)
            .map(|l| (l, self.at(l)))
            .find(|(_, n)| !(n.is_finite() && *n > 0.0))
    }
}

/// The two media of an interface and the interior's absorption.
#[derive(Clone, Debug, PartialEq)]
pub struct Interface {
    pub interior: IndexCurve,
    /// The exterior's constant index.
    pub exterior: f64,
    /// The interior's Beer-Lambert colour (in [0, 1]) after `absorption_distance`; None for a
    /// clear interior. An RGB triple with its spectrum fitted when the model is built, or a
    /// textured colour's texel spectra.
    pub absorption: Option<(lustre_core::spectrum::Color, f64)>,
}

impl Interface {
    /// A constant-index interface with a clear interior and air outside.
    pub fn constant(eta: f64) -> Interface {
        Interface {
            interior: IndexCurve::Constant(eta),
            exterior: 1.0,
            absorption: None,
        }
    }

    /// The relative index n_interior / n_exterior at wavelength `l` nm.
    pub fn eta_at(&self, l: f32) -> f64 {
        self.interior.at(l) / self.exterior
    }

    /// The relative index the models use in this context: at the hero wavelength (lane 0)
    /// in spectral mode, at [`RGB_WAVELENGTH_NM`] in RGB mode.
    pub fn eta(&self, ctx: &EvalContext) -> f64 {
        match ctx.mode {
            ColorMode::Spectral => self.eta_at(ctx.lambdas.0[0]),
            ColorMode::Rgb => self.eta_at(RGB_WAVELENGTH_NM),
        }
    }

    /// The relative index of each lane (the RGB-mode lanes all at 589.3 nm).
    pub fn eta_lanes(&self, ctx: &EvalContext) -> [f64; 4] {
        match ctx.mode {
            ColorMode::Spectral => ctx.lambdas.0.map(|l| self.eta_at(l)),
            ColorMode::Rgb => [self.eta_at(RGB_WAVELENGTH_NM); 4],
        }
    }

    /// True when the index varies with wavelength and the context samples wavelengths.
    pub fn dispersive(&self, ctx: &EvalContext) -> bool {
        ctx.mode == ColorMode::Spectral && !self.interior.is_constant()
    }

    /// The interior's absorption coefficient per scene unit, Eq. (R3).
    pub fn sigma_a(&self, ctx: &EvalContext) -> Option<Spectrum> {
        let (c, d) = self.absorption.as_ref()?;
        Some(lustre_core::bsdf::absorption_from_transmittance(
            ctx.reflectance(c),
            *d as f32,
        ))
    }
}

/// The parameters of this page as typed handles, declared once for every glass model.
#[derive(Clone, Copy, Debug)]
pub struct InterfaceParams {
    pub ior: Param<Float>,
    pub ext_ior: Param<Float>,
    pub ior_table: Param<Text>,
    pub ior_file: Param<FilePath>,
    pub ior_formula: Param<Text>,
    pub absorption_color: Param<Colour>,
    pub absorption_distance: Param<Float>,
}

/// The interface group of `dielectric`, `rough_dielectric` and `thin_dielectric`.
///
/// The indices and the absorption describe the media on either side, not the surface, so no
/// texture may drive them: a path that enters at one point and leaves at another must see
/// one interior (pbrt-v4's `DielectricMaterial` and Mitsuba's `dielectric` likewise take a
/// constant index and texture only the roughness).
pub const INTERFACE: InterfaceParams = InterfaceParams {
    ior: Param::float(
        "ior",
        0.01,
        10.0,
        1.5,
        "index of refraction of the interior (constant; ior_table, ior_file or ior_formula override it)",
    )
    .not_textureable(),
    ext_ior: Param::float(
        "ext_ior",
        0.01,
        10.0,
        1.0,
        "index of refraction of the medium outside (1 = air, 1.333 = water)",
    )
    .not_textureable(),
    ior_table: Param::text(
        "ior_table",
        "",
        "a shipped measured index: BK7 (SCHOTT N-BK7), water (20 C) or PMMA (dispersive)",
    ),
    ior_file: Param::file(
        "ior_file",
        "a CSV of wavelength_nm, n covering 360-830 nm (header and # comments allowed)",
    ),
    ior_formula: Param::text(
        "ior_formula",
        "",
        "\"cauchy A B [C]\" or \"sellmeier B1 B2 B3 C1 C2 C3\" (wavelength in micrometres)",
    ),
    absorption_color: Param::colour(
        "absorption_color",
        0.0,
        1.0,
        [1.0, 1.0, 1.0],
        "fraction of light the interior transmits over absorption_distance (white = clear)",
    )
    .not_textureable(),
    absorption_distance: Param::float(
        "absorption_distance",
        1e-6,
        1e9,
        1.0,
        "the path length inside over which absorption_color is transmitted",
    )
    .unit("scene units")
    .not_textureable(),
};

impl InterfaceParams {
    /// The five parameters of the two indices (a thin sheet has no interior to absorb in).
    pub const fn index_infos(&self) -> [ParamInfo; 5] {
        [
            self.ior.info,
            self.ext_ior.info,
            self.ior_table.info,
            self.ior_file.info,
            self.ior_formula.info,
        ]
    }

    /// The index parameters followed by the interior's absorption.
    pub const fn infos(&self) -> [ParamInfo; 7] {
        let i = self.index_infos();
        [
            i[0],
            i[1],
            i[2],
            i[3],
            i[4],
            self.absorption_color.info,
            self.absorption_distance.info,
        ]
    }

    /// The interface with the interior's absorption, for a model that lists [`Self::infos`].
    pub fn read(&self, p: &ParamSet) -> Result<Interface, ParamError> {
        let mut interface = self.read_index(p)?;
        let c = self.absorption_color.rgb(p);
        let d = self.absorption_distance.read(p);
        interface.absorption =
            (c.0 != [1.0; 3]).then(|| (self.absorption_color.fitted_or_texel(p), d));
        Ok(interface)
    }

    /// The interface with a clear interior, for a model that lists [`Self::index_infos`].
    pub fn read_index(&self, p: &ParamSet) -> Result<Interface, ParamError> {
        let table = self.ior_table.read(p);
        let file = self.ior_file.read(p);
        let formula = self.ior_formula.read(p);
        let given: Vec<&str> = [
            (self.ior_table.info.name, &table),
            (self.ior_file.info.name, &file),
            (self.ior_formula.info.name, &formula),
        ]
        .iter()
        .filter(|(_, v)| !v.trim().is_empty())
        .map(|(n, _)| *n)
        .collect();
        if given.len() > 1 {
            return Err(ParamError::new(
                given[1],
                format!(
                    "give only one of ior_table, ior_file, ior_formula (also given: {})",
                    given[0]
                ),
            ));
        }
        let interior = if !table.trim().is_empty() {
            let name = TABLES
                .iter()
                .find(|t| t.eq_ignore_ascii_case(table.trim()))
                .ok_or_else(|| {
                    ParamError::new(
                        self.ior_table.info.name,
                        format!(
                            "'{table}' is not a shipped dielectric table (known: {})",
                            TABLES.join(", ")
                        ),
                    )
                })?;
            let measured = lustre_core::color::ior::named(name).ok_or_else(|| {
                ParamError::new(
                    self.ior_table.info.name,
                    format!("the table '{name}' is not shipped"),
                )
            })?;
            IndexCurve::Table(measured.n.clone())
        } else if !file.trim().is_empty() {
            let text = lustre_core::io::read_text_bounded(
                std::path::Path::new(&file),
                lustre_core::io::MAX_DATA_FILE_BYTES,
            )
            .map_err(|e| ParamError::new(self.ior_file.info.name, e.to_string()))?;
            let t = Tabulated::from_csv(&text, 1, false)
                .map_err(|e| ParamError::new(self.ior_file.info.name, format!("{file}: {e}")))?;
            let (lo, hi) = (t.lambda[0], t.lambda[t.lambda.len() - 1]);
            if lo > LAMBDA_MIN || hi < LAMBDA_MAX {
                return Err(ParamError::new(
                    self.ior_file.info.name,
                    format!(
                        "{file}: the table covers {lo}-{hi} nm, but the spectral renderer samples \
                         {LAMBDA_MIN}-{LAMBDA_MAX} nm: extend it to cover that range"
                    ),
                ));
            }
            IndexCurve::Table(t)
        } else if !formula.trim().is_empty() {
            IndexCurve::parse_formula(&formula)
                .map_err(|e| ParamError::new(self.ior_formula.info.name, e))?
        } else {
            IndexCurve::Constant(self.ior.read(p))
        };
        let field = given.first().copied().unwrap_or(self.ior.info.name);
        if let Some((l, n)) = interior.first_bad_wavelength() {
            return Err(ParamError::new(
                field,
                format!("the index is {n} at {l} nm: an index of refraction must be a finite number > 0"),
            ));
        }
        Ok(Interface {
            interior,
            exterior: self.ext_ior.read(p),
            absorption: None,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A textured Fresnel F0 and a textured absorption colour (what a shading point in
    /// spectral mode hands the model: the value with its texels' spectra) are read as those
    /// spectra: building the models and evaluating them reads no coefficient table.
    #[test]
    fn textured_f0_and_absorption_read_their_texel_spectra_without_the_table() {
        use lustre_core::brdf::ParamValue;
        use lustre_core::color::rgb_table::lookups_on_this_thread;
        use lustre_core::color::texel::{SpectralBlend, TexelCoeffs, TexelColor, TexelSpectrum};
        use lustre_core::math::Vec3;
        use lustre_core::spectrum::Wavelengths;
        let (a, b) = ([0.9, 0.3, 0.1], [0.2, 0.5, 0.8]);
        let blend = SpectralBlend::lerp(
            &SpectralBlend::single(TexelCoeffs::of_rgb(a)),
            &SpectralBlend::single(TexelCoeffs::of_rgb(b)),
            0.25,
        )
        .unwrap();
        let texel = TexelColor {
            rgb: [0, 1, 2].map(|c| (a[c] + 0.25 * (b[c] - a[c])) as f64),
            spectrum: TexelSpectrum::from(blend),
        };
        let value = ParamValue::Texel(std::sync::Arc::new(texel.clone()));
        let lambdas = Wavelengths([400.0, 480.0, 560.0, 650.0]);
        let ctx = EvalContext::spectral(lambdas);
        let expect = texel.spectrum.at(&lambdas);
        let before = lookups_on_this_thread();
        // A shading point builds the model directly (a texel value is no scene value).
        let build = |key: &str, set: ParamSet| (crate::find(key).unwrap().build)(&set).unwrap();
        let cook = build(
            "cook_torrance",
            ParamSet::new()
                .with("fresnel", ParamValue::Text("schlick".into()))
                .with("f0", value.clone()),
        );
        let glass = build(
            "dielectric",
            ParamSet::new()
                .with("absorption_color", value)
                .with("absorption_distance", ParamValue::Float(2.0)),
        );
        let f0 = crate::params::FRESNEL.read(
            &ParamSet::new()
                .with("fresnel", ParamValue::Text("schlick".into()))
                .with("f0", ParamValue::Texel(std::sync::Arc::new(texel.clone()))),
        );
        let head_on = f0.eval(1.0, &ctx);
        let sigma = glass.brdf.interior(&ctx).unwrap();
        let w = Vec3::new(0.3, 0.1, 0.9).normalize();
        let _ = cook
            .brdf
            .eval(w, Vec3::new(-0.2, 0.1, 0.95).normalize(), &ctx);
        assert_eq!(
            lookups_on_this_thread(),
            before,
            "a build or evaluation read the table"
        );
        // Schlick at normal incidence is F0 itself; the absorption is -ln(T) / d per lane.
        assert_eq!(head_on.0.map(f32::to_bits), expect.0.map(f32::to_bits));
        for l in 0..4 {
            let t = expect[l].clamp(1e-6, 1.0);
            assert_eq!(sigma[l].to_bits(), (-t.ln() / 2.0).to_bits(), "lane {l}");
        }
        // The blend of the texels' spectra, not the spectrum of the blended triple: two
        // spectra of about the same colour that differ per wavelength (here by 0.15 of the
        // value at some lane, for two unlike texels blended at 1/4).
        let of_triple = lustre_core::color::upsample::reflectance(
            lustre_core::spectrum::Rgb(texel.rgb.map(|v| v as f32)),
            &lambdas,
        );
        let departure = (0..4)
            .map(|l| (expect[l] - of_triple[l]).abs() / of_triple[l].max(0.05))
            .fold(0.0f32, f32::max);
        eprintln!("texel blend vs spectrum of the blended triple: {departure:.2e}");
        assert!(departure > 0.0 && departure < 0.3, "{departure}");
    }

    #[test]
    fn sellmeier_with_schotts_bk7_coefficients_gives_the_shipped_table() {
        let f = IndexCurve::parse_formula(
            "sellmeier 1.03961212 0.231792344 1.01046945 0.00600069867 0.0200179144 103.560653",
        )
        .unwrap();
        let t = lustre_core::color::ior::named("BK7").unwrap();
        for l in [400.0f32, 486.1, 587.6, 656.3, 800.0] {
            assert!(
                (f.at(l) - t.n.at(l) as f64).abs() < 2e-5,
                "{l}: {} vs {}",
                f.at(l),
                t.n.at(l)
            );
        }
        // SCHOTT's catalogue n_d of N-BK7 at 587.56 nm is 1.51680.
        assert!((f.at(587.56) - 1.51680).abs() < 1e-5);
    }

    /// The media's parameters are constant over a surface; a rough glass's roughness is not.
    #[test]
    fn only_the_roughness_of_glass_may_be_textured() {
        for info in [
            &crate::dielectric::INFO,
            &crate::rough_dielectric::INFO,
            &crate::thin_dielectric::INFO,
        ] {
            for p in info.params {
                let textureable = matches!(p.name, "alpha" | "alpha_x" | "alpha_y");
                assert_eq!(p.is_textureable(), textureable, "{}.{}", info.key, p.name);
            }
        }
        assert_eq!(crate::thin_dielectric::INFO.params.len(), 5);
        assert_eq!(crate::dielectric::INFO.params.len(), 7);
    }

    #[test]
    fn cauchy_is_a_plus_b_over_lambda_squared() {
        let f = IndexCurve::parse_formula("cauchy 1.5 0.004").unwrap();
        assert!((f.at(500.0) - (1.5 + 0.004 / 0.25)).abs() < 1e-12);
        assert!(IndexCurve::parse_formula("cauchy 1.5").is_err());
        assert!(IndexCurve::parse_formula("sellmeier 1 2 3").is_err());
        assert!(IndexCurve::parse_formula("cauchy 1.5 nan").is_err());
        assert!(IndexCurve::parse_formula("abbe 1.5 60").is_err());
    }

    #[test]
    fn a_formula_with_a_pole_in_the_visible_is_found() {
        // C1 = 0.25 um^2 puts a pole at 500 nm: n^2 < 0 just below it.
        let f = IndexCurve::parse_formula("sellmeier 1 0 0 0.25 0 0").unwrap();
        let (l, _) = f.first_bad_wavelength().expect("a bad wavelength");
        assert!((360.0..=500.0).contains(&l));
        assert!(IndexCurve::Constant(1.5).first_bad_wavelength().is_none());
        let negative = IndexCurve::parse_formula("cauchy -1 0.001").unwrap();
        assert!(negative.first_bad_wavelength().is_some());
    }
}
