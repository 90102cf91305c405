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
//! **Deviations.** Colours are linear sRGB triples; in spectral mode they are upsampled like
//! any reflectance colour (`ctx.color`), so a measured table is not a spectral measurement.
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

/// One measurement: a pair of directions and f_r per channel (1/sr). Angles in radians.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub theta_i: f64,
    pub phi_i: f64,
    pub theta_o: f64,
    pub phi_o: f64,
    pub value: [f64; 3],
}

impl Sample {
    /// Light (incident) direction in the local frame.
    pub fn wi(&self) -> [f64; 3] {
        sph(self.theta_i, self.phi_i)
    }
    /// Viewer (outgoing) direction in the local frame.
    pub fn wo(&self) -> [f64; 3] {
        sph(self.theta_o, self.phi_o)
    }
}

/// A set of measurements (from a CSV, a MERL table or the virtual gonioreflectometer).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Measurements {
    pub samples: Vec<Sample>,
}

impl Measurements {
    pub fn len(&self) -> usize {
        self.samples.len()
    }
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// Read the CSV layout documented at the top of this module.
    pub fn read_csv(path: &Path) -> Result<Measurements> {
        let text = lustre_core::io::read_text_bounded(path, lustre_core::io::MAX_DATA_FILE_BYTES)
            .map_err(|e| MeasuredError::io(path, std::io::Error::other(e.reason)))?;
        Measurements::parse_csv(&text, path)
    }

    /// Parse CSV text; `path` is used in error messages only.
    pub fn parse_csv(text: &str, path: &Path) -> Result<Measurements> {
        let mut samples = Vec::new();
        for (n, line) in text.lines().enumerate() {
            let line_no = n + 1;
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            if line.starts_with("theta_i") {
                continue; // the header
            }
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            if fields.len() != 7 && fields.len() != 5 {
                return Err(MeasuredError::format(
                    path,
                    line_no,
                    format!(
                        "expected 7 columns (theta_i_deg,phi_i_deg,theta_o_deg,phi_o_deg,r,g,b) \
                         or 5 (one grey value), found {}",
                        fields.len()
                    ),
                ));
            }
            const NAMES: [&str; 7] = [
                "theta_i_deg",
                "phi_i_deg",
                "theta_o_deg",
                "phi_o_deg",
                "r",
                "g",
                "b",
            ];
            let mut v = [0.0f64; 7];
            for (k, f) in fields.iter().enumerate() {
                let x: f64 = f.parse().map_err(|_| {
                    MeasuredError::format(
                        path,
                        line_no,
                        format!("column {} ('{}'): '{f}' is not a number", k + 1, NAMES[k]),
                    )
                })?;
                if !x.is_finite() {
                    return Err(MeasuredError::format(
                        path,
                        line_no,
                        format!("column {} ('{}') is not finite", k + 1, NAMES[k]),
                    ));
                }
                if k >= 4 && x.abs() > MAX_MEASURED_VALUE {
                    return Err(MeasuredError::format(
                        path,
                        line_no,
                        format!(
                            "column {} ('{}'): {x:e} is beyond the largest BRDF value Lustre \
                             accepts ({MAX_MEASURED_VALUE:e} per sr)",
                            k + 1,
                            NAMES[k]
                        ),
                    ));
                }
                v[k] = x;
            }
            if fields.len() == 5 {
                v[5] = v[4];
                v[6] = v[4];
            }
            for (k, t) in [(0usize, v[0]), (2, v[2])] {
                if !(0.0..=90.0).contains(&t) {
                    return Err(MeasuredError::format(
                        path,
                        line_no,
                        format!("{} = {t} is outside [0, 90] degrees", NAMES[k]),
                    ));
                }
            }
            samples.push(Sample {
                theta_i: v[0].to_radians(),
                phi_i: v[1].to_radians(),
                theta_o: v[2].to_radians(),
                phi_o: v[3].to_radians(),
                value: [v[4], v[5], v[6]],
            });
        }
        Ok(Measurements { samples })
    }

    /// The CSV text: comment lines, the header, one row per sample (17 significant digits,
    /// so a write / read round trip is exact to f64 precision).
    pub fn to_csv(&self, comments: &[String]) -> String {
        let mut s = String::new();
        for c in comments {
            for line in c.lines() {
                s.push_str("# ");
                s.push_str(line);
                s.push('\n');
            }
        }
        s.push_str("theta_i_deg,phi_i_deg,theta_o_deg,phi_o_deg,r,g,b\n");
        for m in &self.samples {
            s.push_str(&format!(
                "{},{},{},{},{:e},{:e},{:e}\n",
                fmt_angle(m.theta_i),
                fmt_angle(m.phi_i),
                fmt_angle(m.theta_o),
                fmt_angle(m.phi_o),
                m.value[0],
                m.value[1],
                m.value[2]
            ));
        }
        s
    }

    /// Write the CSV layout, with `comments` as leading `#` lines.
    pub fn write_csv(&self, path: &Path, comments: &[String]) -> Result<()> {
        write_file(path, self.to_csv(comments).as_bytes())
    }
}

/// Degrees with enough digits for an exact round trip, but short when the angle is round.
fn fmt_angle(rad: f64) -> String {
    let d = rad.to_degrees();
    let r = (d * 1e9).round() / 1e9;
    if (r - d).abs() < 1e-12 {
        format!("{r}")
    } else {
        format!("{d:e}")
    }
}

/// Write `bytes` to `path`, creating its folder.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<()> {
    if let Some(parent) = path.parent() {
        if !parent.as_os_str().is_empty() {
            std::fs::create_dir_all(parent).map_err(|e| MeasuredError::io(parent, e))?;
        }
    }
    let mut f = std::fs::File::create(path).map_err(|e| MeasuredError::io(path, e))?;
    f.write_all(bytes).map_err(|e| MeasuredError::io(path, e))
}

/// The unit direction of polar angle `theta` and azimuth `phi` (radians), z = normal.
#[inline]
pub fn sph(theta: f64, phi: f64) -> [f64; 3] {
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = phi.sin_cos();
    [st * cp, st * sp, ct]
}

#[inline]
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline]
fn normalize(a: [f64; 3]) -> [f64; 3] {
    let l = dot(a, a).sqrt();
    [a[0] / l, a[1] / l, a[2] / l]
}

/// Rotation of `v` about the z axis by `a` radians.
#[inline]
fn rot_z(v: [f64; 3], a: f64) -> [f64; 3] {
    let (s, c) = a.sin_cos();
    [v[0] * c - v[1] * s, v[0] * s + v[1] * c, v[2]]
}

/// Rotation of `v` about the y axis by `a` radians.
#[inline]
fn rot_y(v: [f64; 3], a: f64) -> [f64; 3] {
    let (s, c) = a.sin_cos();
    [v[0] * c + v[2] * s, v[1], v[2] * c - v[0] * s]
}

/// Rusinkiewicz's half / difference angles (theta_h, phi_h, theta_d, phi_d) of a pair of
/// unit directions: the half vector's polar angles, and the polar angles of `wi` in the
/// frame where the half vector is the pole.
pub fn half_diff(wi: [f64; 3], wo: [f64; 3]) -> (f64, f64, f64, f64) {
    let h = normalize([wi[0] + wo[0], wi[1] + wo[1], wi[2] + wo[2]]);
    let theta_h = h[2].clamp(-1.0, 1.0).acos();
    let phi_h = h[1].atan2(h[0]);
    let d = rot_y(rot_z(wi, -phi_h), -theta_h);
    let theta_d = d[2].clamp(-1.0, 1.0).acos();
    let phi_d = d[1].atan2(d[0]);
    (theta_h, phi_h, theta_d, phi_d)
}

/// The inverse of [`half_diff`]: (wi, wo) from the four angles.
pub fn from_half_diff(theta_h: f64, phi_h: f64, theta_d: f64, phi_d: f64) -> ([f64; 3], [f64; 3]) {
    let d = sph(theta_d, phi_d);
    let wi = rot_z(rot_y(d, theta_h), phi_h);
    let h = sph(theta_h, phi_h);
    let c = 2.0 * dot(wi, h);
    let wo = [c * h[0] - wi[0], c * h[1] - wi[1], c * h[2] - wi[2]];
    (wi, wo)
}

/// A direction's (theta, phi) in radians, phi in (-pi, pi].
pub fn angles(w: [f64; 3]) -> (f64, f64) {
    (w[2].clamp(-1.0, 1.0).acos(), w[1].atan2(w[0]))
}

#[inline]
pub fn to_vec3(w: [f64; 3]) -> Vec3 {
    Vec3::new(w[0] as f32, w[1] as f32, w[2] as f32)
}

#[inline]
pub fn to_f64(w: Vec3) -> [f64; 3] {
    [w.x as f64, w.y as f64, w.z as f64]
}

/// How to thin a MERL table into a fitting data set: keep every `step`-th cell on each axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Subsample {
    pub theta_h_step: usize,
    pub theta_d_step: usize,
    pub phi_d_step: usize,
}

impl Default for Subsample {
    /// Every 3rd theta_h and theta_d cell and every 6th phi_d cell: 30 x 30 x 30 = 27,000 cells
    /// of a standard table, of which the measured (above-horizon) ones are kept.
    fn default() -> Self {
        Subsample {
            theta_h_step: 3,
            theta_d_step: 3,
            phi_d_step: 6,
        }
    }
}

/// A tabulated isotropic BRDF in the MERL parameterisation, usable as a [`Brdf`].
#[derive(Clone, Debug, PartialEq)]
pub struct MeasuredBrdf {
    /// Resolution (theta_h, theta_d, phi_d).
    pub dims: [usize; 3],
    /// f_r in 1/sr (already scaled), channel-major like the file; negative = not measured.
    pub values: Vec<f64>,
}

impl MeasuredBrdf {
    fn cells(&self) -> usize {
        self.dims[0] * self.dims[1] * self.dims[2]
    }

    #[inline]
    fn index(&self, i: usize, j: usize, k: usize) -> usize {
        k + self.dims[2] * (j + self.dims[1] * i)
    }

    /// The half / difference angles of cell (i, j, k) (phi_h = 0).
    pub fn cell_angles(&self, i: usize, j: usize, k: usize) -> (f64, f64, f64) {
        let th = (i as f64 / self.dims[0] as f64).powi(2) * FRAC_PI_2;
        let td = j as f64 / self.dims[1] as f64 * FRAC_PI_2;
        let pd = k as f64 / self.dims[2] as f64 * PI;
        (th, td, pd)
    }

    /// Tabulate a BRDF: each cell takes f_r at its own direction pair; cells with a direction
    /// below the horizon are marked unmeasured (-1), as in the MERL files.
    pub fn from_brdf(brdf: &dyn Brdf, dims: [usize; 3]) -> MeasuredBrdf {
        use rayon::prelude::*;
        let n = dims[0] * dims[1] * dims[2];
        let mut m = MeasuredBrdf {
            dims,
            values: vec![-1.0; 3 * n],
        };
        let ctx = EvalContext::RGB;
        let rows: Vec<Vec<(usize, [f64; 3])>> = (0..dims[0])
            .into_par_iter()
            .map(|i| {
                let mut row = Vec::with_capacity(dims[1] * dims[2]);
                for j in 0..dims[1] {
                    for k in 0..dims[2] {
                        let (th, td, pd) = m.cell_angles(i, j, k);
                        let (wi, wo) = from_half_diff(th, 0.0, td, pd);
                        if wi[2] <= 1e-9 || wo[2] <= 1e-9 {
                            continue;
                        }
                        let f = brdf.eval(to_vec3(wo), to_vec3(wi), &ctx);
                        row.push((m.index(i, j, k), [f[0] as f64, f[1] as f64, f[2] as f64]));
                    }
                }
                row
            })
            .collect();
        for row in rows {
            for (idx, v) in row {
                for (c, vc) in v.into_iter().enumerate() {
                    m.values[c * n + idx] = vc;
                }
            }
        }
        m
    }

    /// Read a MERL `.binary` file.
    pub fn read_merl(path: &Path) -> Result<MeasuredBrdf> {
        let bytes = lustre_core::io::read_bounded(path, lustre_core::io::MAX_DATA_FILE_BYTES)
            .map_err(|e| MeasuredError::io(path, std::io::Error::other(e.reason)))?;
        MeasuredBrdf::parse_merl(&bytes, path)
    }

    /// Parse MERL bytes; `path` is used in error messages only.
    pub fn parse_merl(bytes: &[u8], path: &Path) -> Result<MeasuredBrdf> {
        let bad = |m: String| MeasuredError::format(path, 0, m);
        if bytes.len() < 12 {
            return Err(bad(format!(
                "{} bytes: too short for the 12-byte MERL header",
                bytes.len()
            )));
        }
        let mut dims = [0usize; 3];
        for (k, d) in dims.iter_mut().enumerate() {
            let v = i32::from_le_bytes(bytes[4 * k..4 * k + 4].try_into().unwrap());
            if !(1..=4096).contains(&v) {
                return Err(bad(format!("header dimension {} is {v}", k + 1)));
            }
            *d = v as usize;
        }
        let n = dims[0] * dims[1] * dims[2];
        let expect = 12 + 3 * n * 8;
        if bytes.len() != expect {
            return Err(bad(format!(
                "header says {} x {} x {} cells: expected {expect} bytes, found {}",
                dims[0],
                dims[1],
                dims[2],
                bytes.len()
            )));
        }
        let mut values = Vec::with_capacity(3 * n);
        for (idx, chunk) in bytes[12..].chunks_exact(8).enumerate() {
            let raw = f64::from_le_bytes(chunk.try_into().unwrap());
            let scale = MERL_SCALE[idx / n];
            let value = raw * scale;
            if value.is_finite() && value > MAX_MEASURED_VALUE {
                return Err(bad(format!(
                    "the value at byte {}: {value:e} is beyond the largest BRDF value Lustre \
                     accepts ({MAX_MEASURED_VALUE:e} per sr)",
                    12 + 8 * idx
                )));
            }
            values.push(if raw.is_finite() && raw >= 0.0 {
                value
            } else {
                -1.0
            });
        }
        Ok(MeasuredBrdf { dims, values })
    }

    /// The MERL file bytes (values divided by the channel scales; unmeasured cells -1).
    pub fn to_merl_bytes(&self) -> Vec<u8> {
        let n = self.cells();
        let mut out = Vec::with_capacity(12 + 3 * n * 8);
        for d in self.dims {
            out.extend_from_slice(&(d as i32).to_le_bytes());
        }
        for (idx, &v) in self.values.iter().enumerate() {
            let raw = if v >= 0.0 {
                v / MERL_SCALE[idx / n]
            } else {
                -1.0
            };
            out.extend_from_slice(&raw.to_le_bytes());
        }
        out
    }

    /// Write a MERL `.binary` file.
    pub fn write_merl(&self, path: &Path) -> Result<()> {
        write_file(path, &self.to_merl_bytes())
    }

    /// The continuous index coordinates of a half / difference triple.
    fn coords(&self, theta_h: f64, theta_d: f64, phi_d: f64) -> (f64, f64, f64) {
        let uh = (theta_h.max(0.0) / FRAC_PI_2).sqrt() * self.dims[0] as f64;
        let ud = theta_d.max(0.0) / FRAC_PI_2 * self.dims[1] as f64;
        let p = phi_d.rem_euclid(PI);
        let up = p / PI * self.dims[2] as f64;
        (uh, ud, up)
    }

    /// f_r per channel at a half / difference triple, trilinear in the index coordinates
    /// (periodic in phi_d), skipping unmeasured cells. Zero when no neighbour was measured.
    pub fn lookup(&self, theta_h: f64, theta_d: f64, phi_d: f64) -> [f64; 3] {
        let (uh, ud, up) = self.coords(theta_h, theta_d, phi_d);
        let axis = |u: f64, n: usize| -> (usize, usize, f64) {
            let i0 = (u.floor().max(0.0) as usize).min(n - 1);
            let i1 = (i0 + 1).min(n - 1);
            let t = (u - i0 as f64).clamp(0.0, 1.0);
            (i0, i1, t)
        };
        let (i0, i1, ti) = axis(uh, self.dims[0]);
        let (j0, j1, tj) = axis(ud, self.dims[1]);
        let np = self.dims[2];
        let k0 = (up.floor() as usize) % np;
        let k1 = (k0 + 1) % np;
        let tk = (up - up.floor()).clamp(0.0, 1.0);
        let n = self.cells();
        let mut acc = [0.0; 3];
        let mut wsum = 0.0;
        for (i, wi) in [(i0, 1.0 - ti), (i1, ti)] {
            for (j, wj) in [(j0, 1.0 - tj), (j1, tj)] {
                for (k, wk) in [(k0, 1.0 - tk), (k1, tk)] {
                    let w = wi * wj * wk;
                    if w <= 0.0 {
                        continue;
                    }
                    let idx = self.index(i, j, k);
                    if self.values[idx] < 0.0 {
                        continue;
                    }
                    for (c, a) in acc.iter_mut().enumerate() {
                        *a += w * self.values[c * n + idx];
                    }
                    wsum += w;
                }
            }
        }
        if wsum <= 0.0 {
            return [0.0; 3];
        }
        acc.map(|a| a / wsum)
    }

    /// The MERL reference code's lookup: truncate each index coordinate to its cell.
    /// Unmeasured cells read as zero.
    pub fn lookup_nearest(&self, theta_h: f64, theta_d: f64, phi_d: f64) -> [f64; 3] {
        let (uh, ud, up) = self.coords(theta_h, theta_d, phi_d);
        let i = (uh as usize).min(self.dims[0] - 1);
        let j = (ud as usize).min(self.dims[1] - 1);
        let k = (up as usize).min(self.dims[2] - 1);
        let idx = self.index(i, j, k);
        let n = self.cells();
        [0, 1, 2].map(|c| self.values[c * n + idx].max(0.0))
    }

    /// f_r per channel for a direction pair (local frame, away from the surface).
    pub fn eval_dirs(&self, wi: [f64; 3], wo: [f64; 3]) -> [f64; 3] {
        if wi[2] <= 0.0 || wo[2] <= 0.0 {
            return [0.0; 3];
        }
        let (th, _, td, pd) = half_diff(wi, wo);
        self.lookup(th, td, pd)
    }

    /// The measured cells as a fitting data set, thinned by `sub` (see [`Subsample`]). Each
    /// cell becomes one direction pair, at an azimuth phi_h that varies from cell to cell.
    pub fn to_measurements(&self, sub: Subsample) -> Measurements {
        let n = self.cells();
        let mut samples = Vec::new();
        for i in (0..self.dims[0]).step_by(sub.theta_h_step.max(1)) {
            for j in (0..self.dims[1]).step_by(sub.theta_d_step.max(1)) {
                for k in (0..self.dims[2]).step_by(sub.phi_d_step.max(1)) {
                    let idx = self.index(i, j, k);
                    if self.values[idx] < 0.0 {
                        continue;
                    }
                    let (th, td, pd) = self.cell_angles(i, j, k);
                    // An isotropic table holds for every phi_h: spread the samples over
                    // azimuth (golden-ratio sequence) so that an anisotropic model fitted to
                    // them sees both tangent directions.
                    let phi_h =
                        2.0 * PI * ((samples.len() as f64 * 0.618_033_988_749_894_9).fract());
                    let (wi, wo) = from_half_diff(th, phi_h, td, pd);
                    if wi[2] <= 1e-9 || wo[2] <= 1e-9 {
                        continue;
                    }
                    let (theta_i, phi_i) = angles(wi);
                    let (theta_o, phi_o) = angles(wo);
                    samples.push(Sample {
                        theta_i,
                        phi_i,
                        theta_o,
                        phi_o,
                        value: [0, 1, 2].map(|c| self.values[c * n + idx]),
                    });
                }
            }
        }
        Measurements { samples }
    }
}

impl Brdf for MeasuredBrdf {
    fn eval(&self, wo: Vec3, wi: Vec3, ctx: &EvalContext) -> Spectrum {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return Spectrum::ZERO;
        }
        let v = self.eval_dirs(to_f64(wi), to_f64(wo));
        spectrum_of(ctx, rgb_of(v))
    }

    fn lobes(&self) -> LobeFlags {
        LobeFlags::DIFFUSE | LobeFlags::GLOSSY
    }
}

/// A measured RGB triple of f_r in the context's mode. In spectral mode the reflectance
/// upsampler works on colours in [0, 1] (it would clip a glossy peak of 5 sr^-1 to 1), so
/// the triple is divided by its largest channel, upsampled, and scaled back: the hue is
/// upsampled, the magnitude kept.
fn spectrum_of(ctx: &EvalContext, c: Rgb) -> Spectrum {
    let peak = c.0.iter().copied().fold(0.0f32, f32::max);
    if !(peak > 0.0) {
        return Spectrum::ZERO;
    }
    ctx.color(Rgb(c.0.map(|v| v / peak))) * peak
}

fn rgb_of(v: [f64; 3]) -> Rgb {
    let c = |x: f64| {
        if x.is_finite() {
            x.max(0.0) as f32
        } else {
            0.0
        }
    };
    Rgb([c(v[0]), c(v[1]), c(v[2])])
}

/// Degrees rounded to 1e-6, the key that decides which rows share a grid line.
fn grid_key(deg: f64) -> i64 {
    (deg * 1e6).round() as i64
}

/// A gonioreflectometer CSV as an isotropic grid in (theta_i, theta_o, delta_phi), usable as
/// a [`Brdf`] (see the module page for the binning, interpolation and reciprocity).
#[derive(Clone, Debug, PartialEq)]
pub struct GonioTable {
    /// Source polar angles, radians, ascending.
    pub theta_i: Vec<f64>,
    /// Detector polar angles, radians, ascending.
    pub theta_o: Vec<f64>,
    /// |phi_o - phi_i| folded into [0, pi], radians, ascending.
    pub delta_phi: Vec<f64>,
    /// f_r per channel at cell (a, b, c), index `c + n_dphi (b + n_theta_o a)`.
    pub values: Vec<[f64; 3]>,
}

impl GonioTable {
    /// Bin measurements onto their grid; `path` names the file in errors.
    pub fn from_measurements(data: &Measurements, path: &Path) -> Result<GonioTable> {
        use std::collections::BTreeMap;
        if data.is_empty() {
            return Err(MeasuredError::format(path, 0, "the CSV has no data rows"));
        }
        let fold = |s: &Sample| {
            let d = (s.phi_o - s.phi_i).to_degrees().rem_euclid(360.0);
            if d > 180.0 {
                360.0 - d
            } else {
                d
            }
        };
        let mut ti = BTreeMap::new();
        let mut to = BTreeMap::new();
        let mut dp = BTreeMap::new();
        for s in &data.samples {
            ti.insert(grid_key(s.theta_i.to_degrees()), s.theta_i);
            to.insert(grid_key(s.theta_o.to_degrees()), s.theta_o);
            let d = fold(s);
            dp.insert(grid_key(d), d.to_radians());
        }
        let index = |m: &BTreeMap<i64, f64>| -> BTreeMap<i64, usize> {
            m.keys().enumerate().map(|(i, &k)| (k, i)).collect()
        };
        let (ii, io, ip) = (index(&ti), index(&to), index(&dp));
        let (na, nb, nc) = (ti.len(), to.len(), dp.len());
        let cells = na * nb * nc;
        if cells > 20_000_000 {
            return Err(MeasuredError::format(
                path,
                0,
                format!("{na} x {nb} x {nc} grid cells is too large to tabulate"),
            ));
        }
        let mut sum = vec![[0.0f64; 3]; cells];
        let mut count = vec![0u32; cells];
        for s in &data.samples {
            let a = ii[&grid_key(s.theta_i.to_degrees())];
            let b = io[&grid_key(s.theta_o.to_degrees())];
            let c = ip[&grid_key(fold(s))];
            let idx = c + nc * (b + nb * a);
            for (acc, v) in sum[idx].iter_mut().zip(s.value) {
                *acc += v;
            }
            count[idx] += 1;
        }
        let empty = count.iter().filter(|&&n| n == 0).count();
        if empty > 0 {
            return Err(MeasuredError::format(
                path,
                0,
                format!(
                    "not a complete grid: {empty} of {cells} cells of (theta_i, theta_o, \
                     |phi_o - phi_i|) = {na} x {nb} x {nc} distinct angles have no row \
                     (`lustre gonio` with one --phi-i writes a complete grid)"
                ),
            ));
        }
        let values = sum
            .iter()
            .zip(&count)
            .map(|(s, &n)| s.map(|v| v / n as f64))
            .collect();
        Ok(GonioTable {
            theta_i: ti.into_values().collect(),
            theta_o: to.into_values().collect(),
            delta_phi: dp.into_values().collect(),
            values,
        })
    }

    /// Read a gonioreflectometer CSV as a table.
    pub fn read_csv(path: &Path) -> Result<GonioTable> {
        GonioTable::from_measurements(&Measurements::read_csv(path)?, path)
    }

    /// Trilinear reading of the grid with the light at `theta_i` as the source.
    fn read(&self, theta_i: f64, theta_o: f64, delta_phi: f64) -> [f64; 3] {
        // Bracketing nodes and weight on an ascending axis; constant beyond its ends.
        fn bracket(axis: &[f64], x: f64) -> (usize, usize, f64) {
            let n = axis.len();
            if n == 1 || x <= axis[0] {
                return (0, 0, 0.0);
            }
            if x >= axis[n - 1] {
                return (n - 1, n - 1, 0.0);
            }
            let hi = axis.partition_point(|&a| a <= x).min(n - 1);
            let lo = hi - 1;
            (lo, hi, (x - axis[lo]) / (axis[hi] - axis[lo]))
        }
        let (a0, a1, ta) = bracket(&self.theta_i, theta_i);
        let (b0, b1, tb) = bracket(&self.theta_o, theta_o);
        let (c0, c1, tc) = bracket(&self.delta_phi, delta_phi);
        let (nb, nc) = (self.theta_o.len(), self.delta_phi.len());
        let mut out = [0.0; 3];
        for (a, wa) in [(a0, 1.0 - ta), (a1, ta)] {
            for (b, wb) in [(b0, 1.0 - tb), (b1, tb)] {
                for (c, wc) in [(c0, 1.0 - tc), (c1, tc)] {
                    let w = wa * wb * wc;
                    if w == 0.0 {
                        continue;
                    }
                    let v = self.values[c + nc * (b + nb * a)];
                    for (o, x) in out.iter_mut().zip(v) {
                        *o += w * x;
                    }
                }
            }
        }
        out
    }

    /// How much a reading with the source at `theta` is trusted: 1 inside the measured source
    /// range, falling linearly to 0.001 over the 5 degrees beyond it.
    fn source_weight(&self, theta: f64) -> f64 {
        let last = *self.theta_i.last().unwrap_or(&0.0);
        let over = (theta - last) / 5f64.to_radians();
        (1.0 - over).clamp(1e-3, 1.0)
    }

    /// f_r per channel for a direction pair: the two reciprocal readings, weighted.
    pub fn eval_dirs(&self, wi: [f64; 3], wo: [f64; 3]) -> [f64; 3] {
        if wi[2] <= 0.0 || wo[2] <= 0.0 {
            return [0.0; 3];
        }
        let (ti, pi_) = angles(wi);
        let (to, po) = angles(wo);
        let d = (po - pi_).rem_euclid(2.0 * PI);
        let dphi = if d > PI { 2.0 * PI - d } else { d };
        let (wa, wb) = (self.source_weight(ti), self.source_weight(to));
        let a = self.read(ti, to, dphi);
        let b = self.read(to, ti, dphi);
        [0, 1, 2].map(|c| (wa * a[c] + wb * b[c]) / (wa + wb))
    }
}

impl Brdf for GonioTable {
    fn eval(&self, wo: Vec3, wi: Vec3, ctx: &EvalContext) -> Spectrum {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return Spectrum::ZERO;
        }
        spectrum_of(ctx, rgb_of(self.eval_dirs(to_f64(wi), to_f64(wo))))
    }

    fn lobes(&self) -> LobeFlags {
        LobeFlags::DIFFUSE | LobeFlags::GLOSSY
    }
}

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
        spectrum_of(ctx, rgb_of(self.eval_rgb(to_f64(wi), to_f64(wo))))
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::conformance::{self, Expect};
    use lustre_core::brdf::ParamValue;

    fn tmp(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("lustre-measured-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir.join(name)
    }

    fn cook(roughness: f64) -> std::sync::Arc<dyn Brdf> {
        crate::find("cook_torrance")
            .unwrap()
            .instantiate(&ParamSet::new().with("alpha", ParamValue::Float(roughness)))
            .unwrap()
            .brdf
    }

    /// A gonio-style grid of a model: sources every `step` degrees, detector 2 x 4 degrees.
    fn gonio_grid(brdf: &dyn Brdf, step: f64) -> Measurements {
        let mut samples = Vec::new();
        let mut ti = 0.0f64;
        while ti < 89.0 {
            for a in 0..45 {
                let to = (a as f64 + 0.5) * 2.0;
                for b in 0..90 {
                    let po = b as f64 * 4.0;
                    let wi = sph(ti.to_radians(), 0.0);
                    let wo = sph(to.to_radians(), po.to_radians());
                    let f = brdf.eval(to_vec3(wo), to_vec3(wi), &EvalContext::RGB);
                    samples.push(Sample {
                        theta_i: ti.to_radians(),
                        phi_i: 0.0,
                        theta_o: to.to_radians(),
                        phi_o: po.to_radians(),
                        value: [f[0] as f64, f[1] as f64, f[2] as f64],
                    });
                }
            }
            ti += step;
        }
        Measurements { samples }
    }

    #[test]
    fn half_diff_inverts() {
        for &(th, ph, td, pd) in &[
            (0.3, 0.0, 0.5, 1.0),
            (0.01, 0.0, 1.2, -2.0),
            (0.9, 0.0, 0.2, 3.0),
        ] {
            let (wi, wo) = from_half_diff(th, ph, td, pd);
            let (a, b, c, d) = half_diff(wi, wo);
            assert!((a - th).abs() < 1e-9 && (b - ph).abs() < 1e-9);
            assert!(
                (c - td).abs() < 1e-9 && (d - pd).abs() < 1e-9,
                "{d} vs {pd}"
            );
        }
    }

    #[test]
    fn csv_parse_errors_name_the_line_and_column() {
        let e = Measurements::parse_csv("# x\n10,0,20,180,0.1,0.1\n", Path::new("a.csv"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("a.csv:2") && e.contains("found 6"), "{e}");
        let e = Measurements::parse_csv("10,0,20,x,0.1,0.1,0.1\n", Path::new("a.csv"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("phi_o_deg"), "{e}");
        let m = Measurements::parse_csv("10,0,20,180,0.25\n", Path::new("a.csv")).unwrap();
        assert_eq!(m.samples[0].value, [0.25; 3]);
    }

    #[test]
    fn merl_header_is_checked() {
        let e = MeasuredBrdf::parse_merl(&[0u8; 20], Path::new("m.binary"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("m.binary"), "{e}");
    }

    #[test]
    fn an_incomplete_csv_grid_is_refused_with_the_count() {
        let text = "0,0,10,0,0.1\n0,0,20,0,0.1\n30,0,10,0,0.1\n";
        let m = Measurements::parse_csv(text, Path::new("g.csv")).unwrap();
        let e = GonioTable::from_measurements(&m, Path::new("g.csv"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("g.csv") && e.contains("1 of 4 cells"), "{e}");
    }

    #[test]
    fn the_model_needs_a_file_and_names_it_when_it_is_bad() {
        let e = INFO.instantiate(&ParamSet::new()).unwrap_err();
        assert_eq!(e.param, "file");
        let bad = tmp("bad.csv");
        std::fs::write(
            &bad,
            "theta_i_deg,phi_i_deg,theta_o_deg,phi_o_deg,r,g,b\n1,2,3\n",
        )
        .unwrap();
        let e = INFO
            .instantiate(&ParamSet::new().with("file", ParamValue::Text(bad.display().to_string())))
            .unwrap_err();
        assert_eq!(e.param, "file");
        assert!(
            e.message.contains("bad.csv:2") && e.message.contains("found 3"),
            "{}",
            e.message
        );
        let e = INFO
            .instantiate(
                &ParamSet::new().with("file", ParamValue::Text("/no/such/file.binary".into())),
            )
            .unwrap_err();
        assert!(e.message.contains("/no/such/file.binary"), "{}", e.message);
        assert!(needs_file(&INFO));
        assert!(!needs_file(&crate::lambert::INFO));
    }

    /// A MERL table of Cook-Torrance through the file format, as the registry model: close
    /// to the model, fitted sampler, and the conformance suite (chi-square included).
    #[test]
    fn merl_material_matches_its_model_and_passes_conformance() {
        let truth = cook(0.3);
        let path = tmp("ct.binary");
        MeasuredBrdf::from_brdf(truth.as_ref(), [45, 45, 90])
            .write_merl(&path)
            .unwrap();
        let built = INFO
            .instantiate(
                &ParamSet::new().with("file", ParamValue::Text(path.display().to_string())),
            )
            .unwrap();
        let m = built.brdf;
        let ctx = EvalContext::RGB;
        // Relative error of the interpolated table away from grazing angles.
        let mut worst = 0.0f64;
        for ti in [0.0f32, 20.0, 40.0, 60.0] {
            for to in [5.0f32, 25.0, 45.0, 65.0] {
                for po in [0.0f32, 90.0, 180.0] {
                    let wi = lustre_core::math::spherical_direction(ti.to_radians(), 0.0);
                    let wo =
                        lustre_core::math::spherical_direction(to.to_radians(), po.to_radians());
                    let (a, b) = (
                        m.eval(wo, wi, &ctx)[1] as f64,
                        truth.eval(wo, wi, &ctx)[1] as f64,
                    );
                    worst = worst.max((a - b).abs() / b.max(1e-3));
                }
            }
        }
        assert!(worst < 0.08, "worst relative error {worst}");
        conformance::check(m.as_ref(), &Expect::reciprocal_unbounded());
    }

    #[test]
    fn gonio_csv_material_matches_its_model_and_passes_conformance() {
        let truth = cook(0.4);
        let path = tmp("ct.csv");
        gonio_grid(truth.as_ref(), 5.0)
            .write_csv(&path, &[])
            .unwrap();
        let m = Measured::load(&path).unwrap();
        assert!(matches!(m.data, MeasuredData::Gonio(_)));
        assert!(m.lobe_m.is_some(), "a glossy table gets the lobe sampler");
        let ctx = EvalContext::RGB;
        let mut worst = 0.0f64;
        for ti in [0.0f32, 20.0, 40.0, 60.0] {
            for to in [5.0f32, 25.0, 45.0, 65.0] {
                for po in [0.0f32, 90.0, 180.0] {
                    let wi = lustre_core::math::spherical_direction(ti.to_radians(), 0.0);
                    let wo =
                        lustre_core::math::spherical_direction(to.to_radians(), po.to_radians());
                    let (a, b) = (
                        m.eval(wo, wi, &ctx)[1] as f64,
                        truth.eval(wo, wi, &ctx)[1] as f64,
                    );
                    worst = worst.max((a - b).abs() / b.max(1e-3));
                    // Exactly reciprocal by construction.
                    let r = m.eval(wi, wo, &ctx)[1] as f64;
                    assert!((r - a).abs() <= 1e-6 * a.max(1e-6), "{r} vs {a}");
                }
            }
        }
        assert!(worst < 0.1, "worst relative error {worst}");
        conformance::check(&m, &Expect::reciprocal_unbounded());
    }

    /// Spectral mode keeps the magnitude of f_r above 1 (a glossy peak) and its hue.
    #[test]
    fn spectral_mode_keeps_glossy_peaks() {
        use lustre_core::spectrum::Wavelengths;
        let truth = cook(0.2);
        let m = Measured::new(MeasuredData::Merl(MeasuredBrdf::from_brdf(
            truth.as_ref(),
            [30, 30, 60],
        )));
        let wi = lustre_core::math::spherical_direction(0.5, 0.0);
        let wo = lustre_core::math::spherical_direction(0.5, std::f32::consts::PI);
        let rgb = m.eval(wo, wi, &EvalContext::RGB);
        assert!(rgb[1] > 1.0, "a peak above 1: {rgb:?}");
        let ctx = EvalContext::spectral(Wavelengths([550.0; 4]));
        let s = m.eval(wo, wi, &ctx)[0];
        assert!((s - rgb[1]).abs() < 0.1 * rgb[1], "{s} vs {}", rgb[1]);
    }

    #[test]
    fn a_lambertian_table_samples_the_cosine() {
        let lam = crate::lambert::INFO
            .instantiate(&ParamSet::new())
            .unwrap()
            .brdf;
        let m = Measured::new(MeasuredData::Merl(MeasuredBrdf::from_brdf(
            lam.as_ref(),
            [16, 16, 32],
        )));
        assert_eq!(m.lobe_m, None);
        let wo = Vec3::new(0.3, 0.1, 0.9).normalize();
        let wi = Vec3::new(-0.2, 0.4, 0.8).normalize();
        let f = m.eval(wo, wi, &EvalContext::RGB)[0];
        assert!((f - 0.8 / std::f32::consts::PI).abs() < 1e-5, "{f}");
        conformance::check(&m, &Expect::reciprocal_conserving());
    }
}
