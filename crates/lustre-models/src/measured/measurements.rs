//! The laboratory's sample list: pairs of directions with f_r per channel, and the CSV that
//! `lustre gonio` writes and the fitter reads.

use super::*;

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
pub(super) fn fmt_angle(rad: f64) -> String {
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
