//! # Measured — a BRDF given by data: a MERL table or a gonioreflectometer CSV
//!
//! **Intuition.** Instead of a formula, the material *is* a measurement: a table of f_r
//! values over pairs of directions, read from a file and interpolated. It renders, plots
//! and fits like any analytic model. Two layouts are read:
//!
//! * a **MERL** binary table (W. Matusik, H. Pfister, M. Brand, L. McMillan, "A
//!   Data-Driven Reflectance Model", *ACM Trans. Graph.* 22(3) (SIGGRAPH 2003), 759-769),
//!   isotropic, in Rusinkiewicz's half / difference angles (S. Rusinkiewicz, "A New Change
//!   of Variables for Efficient BRDF Representation", EGWR 1998) — [`MeasuredBrdf`];
//! * the laboratory's **CSV** of (theta_i, phi_i, theta_o, phi_o, r, g, b) rows, the layout
//!   `lustre gonio` writes, read as an isotropic grid in (theta_i, theta_o, |phi_o - phi_i|)
//!   — [`GonioTable`].
//!
//! # The CSV layout (what the gonioreflectometer writes and the fitter reads)
//!
//! ```text
//! # comment lines start with '#'
//! theta_i_deg,phi_i_deg,theta_o_deg,phi_o_deg,r,g,b
//! 30,180,0,0,0.2546,0.2546,0.2546
//! ```
//!
//! | column | meaning |
//! |---|---|
//! | `theta_i_deg` | polar angle of the light (incident) direction from the normal, degrees, [0, 90] |
//! | `phi_i_deg` | azimuth of the light direction, degrees, measured from the tangent x axis |
//! | `theta_o_deg` | polar angle of the viewer (outgoing, reflected) direction, degrees |
//! | `phi_o_deg` | azimuth of the viewer direction, degrees |
//! | `r`, `g`, `b` | f_r in 1/sr for the linear sRGB red, green and blue channels |
//!
//! Both directions point away from the surface. The header line is optional on reading; a
//! row with a single value column after the four angles (`...,phi_o_deg,f`) is read as grey.
//!
//! # The MERL format
//!
//! A file is three little-endian `i32` dimensions (90, 90, 180) followed by
//! 3 x 90 x 90 x 180 little-endian `f64` values, channel-major (all red, then all green, then
//! all blue). The cell (i, j, k) sits at index `k + n_phi (j + n_theta_d i)` of each channel
//! block and holds the BRDF at
//!
//! - theta_h = (i / 90)^2 (pi / 2) (the non-linear half-angle axis: index = sqrt(theta_h / (pi/2)) 90),
//! - theta_d = j / 90 (pi / 2),
//! - phi_d = k / 180 pi (phi_d and phi_d + pi are the same by reciprocity, so phi_d in [0, pi)).
//!
//! Stored values are multiplied on reading by the per-channel scales 1/1500, 1.15/1500 and
//! 1.66/1500 (red, green, blue). Negative stored values mark cells that were not measured
//! (below the horizon); they are skipped by the interpolation. Other dimensions than
//! (90, 90, 180) are accepted with the same mapping scaled to the stored resolution, which
//! lets tests use small files. Evaluation interpolates trilinearly in the index coordinates
//! (periodically in phi_d), so at a cell's own direction it returns the stored value exactly;
//! [`MeasuredBrdf::lookup_nearest`] is the reference code's truncating lookup.
//!
//! # The CSV as a material
//!
//! The rows are binned on the grid of their distinct theta_i, theta_o and
//! delta_phi = |phi_o - phi_i| folded into [0, 180] degrees (isotropy); rows that fall in the
//! same cell are averaged. Every cell of that grid must be measured — `lustre gonio` with one
//! source azimuth writes such a grid — otherwise loading fails with the number of empty
//! cells. Evaluation is trilinear in (theta_i, theta_o, delta_phi), constant beyond the
//! outermost measured angles. An instrument measures only a few source angles (0, 15, ...,
//! 75 degrees by default), so the table is evaluated both ways, with the light as source and,
//! by Helmholtz reciprocity, with the viewer as source, and the two readings are averaged
//! with weights that fall from 1 to 0.001 over the 5 degrees beyond the last measured source
//! angle: the result is exactly reciprocal and grazing light is read from the detector side,
//! which was measured. Linear interpolation between source angles blurs a sharp lobe that
//! moves with theta_i: measure at source steps finer than the lobe's width
//! (`lustre gonio --theta-i 0,5,10,...,85`) for a glossy specimen.
//!
//! # Sampling (not part of either format)
//!
//! At load the table is probed with the viewer at normal incidence for a glossy peak: with
//! f_0 the value with the light there too and f_80 the value with the light 80 degrees off
//! (half angle 40 degrees: the diffuse floor), the lobe width m = tan(theta_h) at the first
//! half angle where f - f_80 falls below (f_0 - f_80)/e (a Beckmann lobe's 1/e width),
//! clamped to [0.02, 1]. When f_0 > 1.5 f_80, `sample` draws a Beckmann half vector
//! of that m with probability 1/2 and the cosine hemisphere otherwise; else the cosine alone.
//! `pdf` is that mixture's exact density (the chi-square test of the conformance suite
//! applies).
//!
//! **Parameters.** Declared once, as the `Param` handles before `PARAMS` in this file;
//! `lustre models measured` and docs/models.md list them with their defaults, ranges and
//! the choices they depend on.
//!
//! **Deviations.** Colours are linear sRGB triples, so a measured table is not a spectral
//! measurement. In spectral mode every bin's triple is upsampled once, on the table's first
//! spectral evaluation (its hue, the triple over its largest channel, as a reflectance
//! spectrum, times that channel), and an evaluation blends the spectra of the bins it
//! interpolates with the same weights as the RGB lookup (measured/spectra.rs).
//!
//! ```toml
//! [[material]]
//! name = "measured_paint"
//! model = "measured"
//! file = "data/gold-metallic-paint.binary"   # or a CSV written by `lustre gonio`
//! ```

use lustre_core::brdf::{
    Brdf, BrdfSample, Built, EvalContext, LobeFlags, ModelInfo, ParamError, ParamInfo, ParamSet,
};
use lustre_core::math::{Vec2, Vec3};
use lustre_core::sampling;
use lustre_core::schema::{FilePath, Param};
use lustre_core::spectrum::{Rgb, Spectrum};
use std::f64::consts::{FRAC_PI_2, PI};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Per-channel scale factors of the MERL format (red, green, blue).
pub const MERL_SCALE: [f64; 3] = [1.0 / 1500.0, 1.15 / 1500.0, 1.66 / 1500.0];
/// The standard MERL resolution: theta_h, theta_d, phi_d.
pub const MERL_DIMS: [usize; 3] = [90, 90, 180];

/// Why a measured file could not be read. The message names the file and, for text, the line.
#[derive(Debug)]
pub enum MeasuredError {
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    /// `line` is 1-based; 0 for binary files.
    Format {
        path: PathBuf,
        line: usize,
        message: String,
    },
}

/// Largest measured BRDF value a data file may hold, per steradian: far above any real
/// material's peak (a mirror-like MERL sample reaches about 1e4), and far enough below
/// f32's range that interpolating and weighting such values stays finite.
pub const MAX_MEASURED_VALUE: f64 = 1e12;

impl std::fmt::Display for MeasuredError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MeasuredError::Io { path, source } => write!(f, "{}: {source}", path.display()),
            MeasuredError::Format {
                path,
                line,
                message,
            } => write!(f, "{}:{line}: {message}", path.display()),
        }
    }
}

impl std::error::Error for MeasuredError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            MeasuredError::Io { source, .. } => Some(source),
            MeasuredError::Format { .. } => None,
        }
    }
}

impl MeasuredError {
    fn io(path: &Path, source: std::io::Error) -> MeasuredError {
        MeasuredError::Io {
            path: path.to_path_buf(),
            source,
        }
    }
    fn format(path: &Path, line: usize, message: impl Into<String>) -> MeasuredError {
        MeasuredError::Format {
            path: path.to_path_buf(),
            line,
            message: message.into(),
        }
    }
}

pub type Result<T> = std::result::Result<T, MeasuredError>;

mod directions;
mod gonio_table;
mod measurements;
mod merl;
mod spectra;
#[cfg(test)]
mod tests;

pub use directions::{angles, from_half_diff, half_diff, sph, to_f64, to_vec3};
pub use gonio_table::GonioTable;
pub use measurements::{write_file, Measurements, Sample};
pub use merl::{MeasuredBrdf, Subsample};
pub use spectra::{BinSpectrum, Bins};

/// Which table a measured material holds.
#[derive(Clone, Debug)]
pub enum MeasuredData {
    Merl(MeasuredBrdf),
    Gonio(GonioTable),
}

/// The `measured` model: a table plus the sampler fitted to it at load.
#[derive(Clone, Debug)]
pub struct Measured {
    pub data: MeasuredData,
    /// Beckmann width of the glossy proposal; `None` samples the cosine alone.
    pub lobe_m: Option<f64>,
}

/// Probability of the glossy proposal when the table has a peak.
const P_GLOSSY: f64 = 0.5;

impl Measured {
    /// Load a MERL `.binary` (recognised by its header) or a gonio CSV.
    pub fn load(path: &Path) -> Result<Measured> {
        let bytes = lustre_core::io::read_bounded(path, lustre_core::io::MAX_DATA_FILE_BYTES)
            .map_err(|e| MeasuredError::io(path, std::io::Error::other(e.reason)))?;
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        let data = if ext == "csv" || (ext != "binary" && looks_like_text(&bytes)) {
            let text = String::from_utf8(bytes)
                .map_err(|_| MeasuredError::format(path, 0, "a .csv file must be UTF-8 text"))?;
            let m = Measurements::parse_csv(&text, path)?;
            MeasuredData::Gonio(GonioTable::from_measurements(&m, path)?)
        } else {
            MeasuredData::Merl(MeasuredBrdf::parse_merl(&bytes, path)?)
        };
        Ok(Measured::new(data))
    }

    pub fn new(data: MeasuredData) -> Measured {
        let mut m = Measured { data, lobe_m: None };
        m.lobe_m = m.fit_lobe();
        m
    }

    fn eval_rgb(&self, wi: [f64; 3], wo: [f64; 3]) -> [f64; 3] {
        match &self.data {
            MeasuredData::Merl(t) => t.eval_dirs(wi, wo),
            MeasuredData::Gonio(t) => t.eval_dirs(wi, wo),
        }
    }

    /// The Beckmann width of the table's peak at normal incidence (module page), or None.
    fn fit_lobe(&self) -> Option<f64> {
        let mean = |v: [f64; 3]| (v[0] + v[1] + v[2]) / 3.0;
        // wo at normal incidence, wi at 2 theta_h in the x-z plane: the half angle is theta_h.
        let at = |theta_h: f64| mean(self.eval_rgb(sph(2.0 * theta_h, PI), [0.0, 0.0, 1.0]));
        let f0 = at(0.0);
        let floor = at(40f64.to_radians());
        if !(f0 > 1.5 * floor) || !(f0 > 0.0) {
            return None;
        }
        let target = floor + (f0 - floor) / std::f64::consts::E;
        let mut theta_h = 0.0;
        while theta_h < 40f64.to_radians() {
            theta_h += 0.1f64.to_radians();
            if at(theta_h) < target {
                break;
            }
        }
        Some(theta_h.tan().clamp(0.02, 1.0))
    }

    /// The glossy proposal's density (a Beckmann lobe of RMS slope `m`).
    fn lobe_pdf(m: f64, wo: Vec3, wi: Vec3) -> f64 {
        crate::common::beckmann_reflection_pdf(m, wo, wi)
    }
}

fn looks_like_text(bytes: &[u8]) -> bool {
    bytes
        .iter()
        .take(512)
        .all(|&b| b == b'\n' || b == b'\r' || b == b'\t' || (32..127).contains(&b))
}

impl Brdf for Measured {
    fn eval(&self, wo: Vec3, wi: Vec3, ctx: &EvalContext) -> Spectrum {
        if !(wo.z > 0.0) || !(wi.z > 0.0) {
            return Spectrum::ZERO;
        }
        match &self.data {
            MeasuredData::Merl(t) => t.eval(wo, wi, ctx),
            MeasuredData::Gonio(t) => t.eval(wo, wi, ctx),
        }
    }

    fn sample(&self, wo: Vec3, u: Vec2, ctx: &EvalContext) -> Option<BrdfSample> {
        if !(wo.z > 0.0) {
            return None;
        }
        let wi = match self.lobe_m {
            Some(m) if (u.x as f64) < P_GLOSSY => {
                crate::common::sample_beckmann_reflection(m, wo, u.x as f64 / P_GLOSSY, u.y as f64)?
            }
            Some(_) => {
                let u1 = ((u.x as f64 - P_GLOSSY) / (1.0 - P_GLOSSY)).clamp(0.0, 1.0 - 1e-7);
                sampling::cosine_hemisphere(Vec2::new(u1 as f32, u.y))
            }
            None => sampling::cosine_hemisphere(u),
        };
        BrdfSample::at(self, wo, wi, ctx)
    }

    fn pdf(&self, wo: Vec3, wi: Vec3, _ctx: &EvalContext) -> f32 {
        if !(wo.z > 0.0) || !(wi.z > 0.0) {
            return 0.0;
        }
        let cos = sampling::cosine_hemisphere_pdf(wi.z) as f64;
        match self.lobe_m {
            Some(m) => (P_GLOSSY * Self::lobe_pdf(m, wo, wi) + (1.0 - P_GLOSSY) * cos) as f32,
            None => cos as f32,
        }
    }

    fn lobes(&self) -> LobeFlags {
        LobeFlags::DIFFUSE | LobeFlags::GLOSSY
    }
}

const FILE: Param<FilePath> = Param::file(
    "file",
    "the measured data: a MERL .binary table or a gonioreflectometer .csv (the layout \
          `lustre gonio` writes), relative to the scene file",
);

static PARAMS: &[ParamInfo] = &[FILE.info];

fn build(p: &ParamSet) -> std::result::Result<Built, ParamError> {
    let file = FILE.read(p);
    if file.trim().is_empty() {
        return Err(ParamError::new(
            "file",
            "a measured material needs a file: a MERL .binary table or a .csv written by \
             `lustre gonio`",
        ));
    }
    let m = Measured::load(Path::new(&file)).map_err(|e| ParamError::new("file", e.to_string()))?;
    Ok(Built::new(m))
}

pub static INFO: ModelInfo = ModelInfo {
    key: "measured",
    title: "Measured BRDF (MERL table or gonioreflectometer CSV)",
    citation: "W. Matusik, H. Pfister, M. Brand, L. McMillan, \"A Data-Driven Reflectance \
               Model\", ACM Trans. Graph. 22(3) (SIGGRAPH 2003), 759-769",
    summary: "Reflection read from measured data and interpolated: a MERL table or the CSV \
              the virtual gonioreflectometer writes.",
    params: PARAMS,
    build,
};

/// True when a model cannot be built from its defaults because it needs a data file: it has
/// a file parameter with no default and refuses to build without it (an optional file, like
/// the conductor's `ior_file`, does not count).
pub fn needs_file(info: &ModelInfo) -> bool {
    info.params.iter().any(|p| {
        matches!(p.kind, lustre_core::brdf::ParamKind::File)
            && p.default == lustre_core::brdf::ParamDefault::Text("")
    }) && info
        .instantiate(&lustre_core::brdf::ParamSet::new())
        .is_err()
}
