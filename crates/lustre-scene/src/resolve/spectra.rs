//! Colour fields: `[r, g, b]`, one grey number, or a spectrum table.
//!
//! ```toml
//! color = [0.8, 0.2, 0.1]                               # linear sRGB
//! color = 0.8                                           # grey
//! color = { illuminant = "D65" }                        # lights: D65, A, E
//! color = { blackbody = 3200 }                          # lights: Planck's law, kelvin
//! color = { file = "paint.csv", column = "red" }        # a CSV column (by name or number)
//! color = { wavelengths = [400, 550, 700], values = [0.1, 0.5, 0.9] }
//! color = { blackbody = 2700, scale = 2 }               # any of them, times scale
//! ```
//!
//! A light's spectrum is normalised to unit luminance (then times `scale`), a reflectance is
//! read as given (times `scale`); see [`lustre_core::spectrum::Color`]. A file path is relative
//! to the scene file, or `data:NAME` for a file embedded in the binary (the Cornell box
//! tables). Errors name the scene field, and for a bad CSV its own file and line.

use super::{did_you_mean, limits, number, quoted_list, span_of, Ctx, Resolver, Result};

use crate::obj;
use lustre_core::color::{self, CsvColumn, Tabulated};
use lustre_core::spectrum::{Color, Rgb, SpectralColor};
use std::ops::Range;
use toml::Spanned;

/// What a colour field is: the sources it takes and the normalisation that applies.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Role {
    /// A material's colour (reflectance, or another non-negative spectral quantity): files
    /// and tables only, values as given.
    Reflectance,
    /// A light's or an emitter's colour: also illuminants and blackbodies; normalised to unit
    /// luminance.
    Light,
}

/// The keys a spectrum table may have.
const KEYS: [&str; 7] = [
    "illuminant",
    "blackbody",
    "file",
    "column",
    "wavelengths",
    "values",
    "scale",
];

/// Highest blackbody temperature accepted, K.
const MAX_KELVIN: f64 = 1.0e6;

impl Resolver<'_> {
    /// A colour field of a light or an emitter: `[r, g, b]`, a grey number (both with
    /// channels >= 0) or a spectrum table.
    pub(super) fn light_color(
        &self,
        ctx: &Ctx,
        field: &str,
        v: &Spanned<toml::Value>,
    ) -> Result<Color> {
        let rgb = match v.get_ref() {
            toml::Value::Table(t) => {
                return Ok(Color::Spectral(self.spectrum(
                    ctx,
                    field,
                    span_of(v),
                    t,
                    Role::Light,
                )?))
            }
            toml::Value::Array(a) if a.len() == 3 => {
                let c: Option<Vec<f64>> = a.iter().map(number).collect();
                c.map(|c| [c[0], c[1], c[2]])
            }
            other => number(other).map(|g| [g; 3]),
        };
        let Some(c) = rgb else {
            return Err(self.field_err(
                ctx,
                field,
                v,
                "expected a colour [r, g, b], one grey number or a spectrum { illuminant | blackbody | file | wavelengths + values }",
            ));
        };
        if c.iter()
            .any(|x| !(x.is_finite() && (*x as f32).is_finite()))
        {
            return Err(self.field_err(
                ctx,
                field,
                v,
                format!("every channel must be a finite number, got {c:?}"),
            ));
        }
        if c.iter().any(|x| *x < 0.0) {
            return Err(self.field_err(
                ctx,
                field,
                v,
                format!("colour channels must not be negative, got {c:?}"),
            ));
        }
        Ok(Color::from(Rgb(c.map(|x| x as f32))))
    }

    /// A spectrum table (the value of a colour field), checked and with its projections
    /// computed. `span` is the table's place in the scene file.
    pub(super) fn spectrum(
        &self,
        ctx: &Ctx,
        field: &str,
        span: Range<usize>,
        t: &toml::Table,
        role: Role,
    ) -> Result<SpectralColor> {
        let fail = |msg: String| self.err(span.clone(), format!("{}: {msg}", ctx.field(field)));
        for key in t.keys() {
            if !KEYS.contains(&key.as_str()) {
                let hint = did_you_mean(key, &KEYS);
                return Err(fail(format!(
                    "unknown key \"{}\" in a spectrum{hint}; a spectrum takes one of \"illuminant\", \"blackbody\", \"file\" (with \"column\"), \"wavelengths\" + \"values\", and optionally \"scale\"",
                    limits::echo(key)
                )));
            }
        }
        let sources: Vec<&str> = ["illuminant", "blackbody", "file", "wavelengths"]
            .into_iter()
            .filter(|k| t.contains_key(*k))
            .collect();
        let source = match sources.as_slice() {
            [one] => *one,
            [] if t.contains_key("values") => {
                return Err(fail("\"values\" needs \"wavelengths\" (nm), one per value".into()))
            }
            [] => {
                return Err(fail(
                    "an empty spectrum: give one of \"illuminant\", \"blackbody\", \"file\" or \"wavelengths\" + \"values\"".into(),
                ))
            }
            many => {
                return Err(fail(format!(
                    "give one source of the spectrum, not {}",
                    quoted_list(many)
                )))
            }
        };
        if t.contains_key("column") && source != "file" {
            return Err(fail("\"column\" applies to \"file\" only".into()));
        }
        if t.contains_key("values") && source != "wavelengths" {
            return Err(fail("\"values\" goes with \"wavelengths\" only".into()));
        }
        if role == Role::Reflectance && (source == "illuminant" || source == "blackbody") {
            return Err(fail(format!(
                "\"{source}\" is a light's spectrum; a material colour takes \"file\" or \"wavelengths\" + \"values\""
            )));
        }
        let scale = match t.get("scale") {
            None => 1.0,
            Some(v) => match number(v) {
                Some(s) if s.is_finite() && s >= 0.0 && (s as f32).is_finite() => s,
                _ => {
                    return Err(fail(format!(
                        "\"scale\" must be a finite number >= 0, got {v}"
                    )))
                }
            },
        };
        let (label, table) = match source {
            "illuminant" => {
                let Some(toml::Value::String(name)) = t.get("illuminant") else {
                    return Err(fail(format!(
                        "\"illuminant\" must be a name, one of {}",
                        quoted_list(&color::ILLUMINANT_NAMES)
                    )));
                };
                let table = color::named_illuminant(name).ok_or_else(|| {
                    let hint = did_you_mean(name, &color::ILLUMINANT_NAMES);
                    fail(format!(
                        "unknown illuminant \"{}\"{hint}; known: {} (CIE D65 daylight, A incandescent, E equal energy)",
                        limits::echo(name),
                        quoted_list(&color::ILLUMINANT_NAMES)
                    ))
                })?;
                (format!("illuminant {name}"), table)
            }
            "blackbody" => {
                let k = t.get("blackbody").and_then(number);
                let Some(k) = k.filter(|k| k.is_finite() && *k > 0.0 && *k <= MAX_KELVIN) else {
                    return Err(fail(format!(
                        "\"blackbody\" must be a temperature in kelvin in (0, {MAX_KELVIN}], got {}",
                        t["blackbody"]
                    )));
                };
                (format!("blackbody {k} K"), color::blackbody_table(k as f32))
            }
            "file" => {
                let Some(toml::Value::String(path)) = t.get("file") else {
                    return Err(fail("\"file\" must be a path (a string)".into()));
                };
                let column = match t.get("column") {
                    None => CsvColumn::Only,
                    Some(toml::Value::String(c)) => CsvColumn::Name(c),
                    Some(toml::Value::Integer(i)) if *i >= 1 => CsvColumn::Index(*i as usize),
                    Some(other) => {
                        return Err(fail(format!(
                            "\"column\" must be a header name or a number >= 1 (1 = the first column after the wavelength), got {other}"
                        )))
                    }
                };
                let located = obj::locate(path, self.base_dir);
                let text = located
                    .read(lustre_core::io::MAX_DATA_FILE_BYTES)
                    .map_err(&fail)?;
                let table = Tabulated::spectrum_from_csv(&text, column).map_err(|e| {
                    let place = located.describe();
                    // "line N: ..." becomes "FILE:N: ...", the file's own position.
                    let msg = match e.strip_prefix("line ").and_then(|r| r.split_once(": ")) {
                        Some((n, rest)) if n.parse::<usize>().is_ok() => {
                            format!("{place}:{n}: {rest}")
                        }
                        _ => format!("{place}: {e}"),
                    };
                    fail(msg)
                })?;
                let label = match t.get("column") {
                    Some(toml::Value::String(c)) => format!("{path} column \"{c}\""),
                    Some(toml::Value::Integer(i)) => format!("{path} column {i}"),
                    _ => path.clone(),
                };
                (label, table)
            }
            _ => {
                let list = |key: &str| -> Result<Vec<f32>> {
                    let Some(v) = t.get(key) else {
                        return Err(fail(
                            "\"wavelengths\" needs \"values\", one per wavelength".into(),
                        ));
                    };
                    let arr = v
                        .as_array()
                        .ok_or_else(|| fail(format!("\"{key}\" must be a list of numbers")))?;
                    arr.iter()
                        .enumerate()
                        .map(|(i, x)| {
                            number(x)
                                .filter(|x| (*x as f32).is_finite())
                                .map(|x| x as f32)
                                .ok_or_else(|| {
                                    fail(format!(
                                        "\"{key}\" entry {} must be a finite number, got {x}",
                                        i + 1
                                    ))
                                })
                        })
                        .collect()
                };
                let lambda = list("wavelengths")?;
                let value = list("values")?;
                color::check_samples(&lambda, &value, |i| format!("entry {}", i + 1))
                    .map_err(fail)?;
                let n = lambda.len();
                (
                    format!("table of {n} samples"),
                    Tabulated::new(lambda, value, true),
                )
            }
        };
        let label = if scale == 1.0 {
            label
        } else {
            format!("{label} x {scale}")
        };
        SpectralColor::new(label, table, scale as f32).map_err(fail)
    }
}
