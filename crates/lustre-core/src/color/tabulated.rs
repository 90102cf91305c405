//! Spectra as data: a piecewise-linear table of wavelength (from code or a CSV file, with
//! its checks) and the dense 1 nm form a renderer reads on every sample.

use super::{DENSE_N, LAMBDA_MIN};
use crate::spectrum::{Spectrum, Wavelengths};

/// A piecewise-linear tabulated function of wavelength (nm), zero or clamped outside.
#[derive(Clone, Debug, PartialEq)]
pub struct Tabulated {
    pub lambda: Vec<f32>,
    pub value: Vec<f32>,
    /// Outside the table: hold the end values (true) or return zero (false).
    pub clamp_ends: bool,
}

impl Tabulated {
    pub fn new(lambda: Vec<f32>, value: Vec<f32>, clamp_ends: bool) -> Tabulated {
        Tabulated {
            lambda,
            value,
            clamp_ends,
        }
    }

    /// Linear interpolation between the two neighbouring samples.
    pub fn at(&self, l: f32) -> f32 {
        let n = self.lambda.len();
        if n == 0 {
            return 0.0;
        }
        if l <= self.lambda[0] {
            return if self.clamp_ends || l == self.lambda[0] {
                self.value[0]
            } else {
                0.0
            };
        }
        if l >= self.lambda[n - 1] {
            return if self.clamp_ends || l == self.lambda[n - 1] {
                self.value[n - 1]
            } else {
                0.0
            };
        }
        // The interval [lambda_i, lambda_i+1) holding l: guessed as if the samples were evenly
        // spaced (they are in most tables, so this is O(1) per lookup; the renderers make
        // millions), checked, and found by bisection where the guess misses.
        let span = self.lambda[n - 1] - self.lambda[0];
        let mut g = (((l - self.lambda[0]) / span) * (n - 1) as f32) as usize;
        g = g.min(n - 2);
        if self.lambda[g] > l && g > 0 {
            g -= 1;
        } else if self.lambda[g + 1] <= l && g + 2 < n {
            g += 1;
        }
        let i = if self.lambda[g] <= l && l < self.lambda[g + 1] {
            g
        } else {
            self.lambda.partition_point(|&x| x <= l) - 1
        };
        let t = (l - self.lambda[i]) / (self.lambda[i + 1] - self.lambda[i]);
        self.value[i] * (1.0 - t) + self.value[i + 1] * t
    }

    pub fn sample(&self, lambdas: &Wavelengths) -> Spectrum {
        Spectrum(lambdas.0.map(|l| self.at(l)))
    }

    /// Parse a CSV of `wavelength, value` (the column chosen by index), skipping `#` lines,
    /// the header and rows whose chosen column is blank.
    pub fn from_csv(text: &str, column: usize, clamp_ends: bool) -> Result<Tabulated, String> {
        let mut lambda = Vec::new();
        let mut value = Vec::new();
        for (i, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let cols: Vec<&str> = line.split(',').map(str::trim).collect();
            let Ok(l) = cols[0].parse::<f32>() else {
                if lambda.is_empty() {
                    continue; // the header row
                }
                return Err(format!("line {}: '{}' is not a wavelength", i + 1, cols[0]));
            };
            let Some(v) = cols.get(column) else {
                return Err(format!("line {}: no column {column}", i + 1));
            };
            if v.is_empty() {
                continue;
            }
            let v: f32 = v
                .parse()
                .map_err(|_| format!("line {}: '{v}' is not a number", i + 1))?;
            if !l.is_finite() || !v.is_finite() {
                return Err(format!("line {}: not finite", i + 1));
            }
            if let Some(&last) = lambda.last() {
                if l <= last {
                    return Err(format!("line {}: wavelengths must increase", i + 1));
                }
            }
            lambda.push(l);
            value.push(v);
        }
        if lambda.len() < 2 {
            return Err("fewer than two rows of data".into());
        }
        Ok(Tabulated::new(lambda, value, clamp_ends))
    }
}

/// Which column of a CSV file holds a spectrum's values (the wavelength is always the first).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CsvColumn<'a> {
    /// The only value column; an error when the file has more than one.
    Only,
    /// By position: 1 is the first column after the wavelength.
    Index(usize),
    /// By the name in the header row (`wavelength_nm,white,green,red`).
    Name(&'a str),
}

/// Check the samples of a spectrum: at least two, finite, wavelengths positive and strictly
/// increasing, values not negative. `at(i)` names sample i in messages (a CSV line, a list
/// index).
pub fn check_samples(
    lambda: &[f32],
    value: &[f32],
    at: impl Fn(usize) -> String,
) -> Result<(), String> {
    if lambda.len() != value.len() {
        return Err(format!(
            "{} wavelengths but {} values: give one value per wavelength",
            lambda.len(),
            value.len()
        ));
    }
    if lambda.len() < 2 {
        return Err(format!(
            "a spectrum needs at least two samples, got {}",
            lambda.len()
        ));
    }
    for i in 0..lambda.len() {
        let (l, v) = (lambda[i], value[i]);
        if !(l.is_finite() && l > 0.0) {
            return Err(format!(
                "{}: wavelength {l} must be a positive finite number (nm)",
                at(i)
            ));
        }
        if i > 0 && !(l > lambda[i - 1]) {
            return Err(format!(
                "{}: wavelengths must increase, but {l} nm follows {} nm",
                at(i),
                lambda[i - 1]
            ));
        }
        if !v.is_finite() {
            return Err(format!("{}: value {v} is not a finite number", at(i)));
        }
        if v < 0.0 {
            return Err(format!(
                "{}: value {v} at {l} nm is negative (a spectrum cannot be)",
                at(i)
            ));
        }
    }
    Ok(())
}

impl Tabulated {
    /// A spectrum from a CSV file: `#` lines and blank lines are skipped, an optional header
    /// row (the first row whose first field is not a number) names the columns, and each
    /// data row is `wavelength_nm, value, ...`. Rows whose chosen column is blank are
    /// skipped. Values must be finite and not negative, wavelengths increasing. Errors name
    /// the 1-based line. End values are held outside the table.
    pub fn spectrum_from_csv(text: &str, column: CsvColumn) -> Result<Tabulated, String> {
        let mut header: Option<Vec<String>> = None;
        let mut col: Option<usize> = None;
        let mut lambda = Vec::new();
        let mut value = Vec::new();
        let mut lines = Vec::new();
        for (i, line) in text.lines().enumerate() {
            let n = i + 1;
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let cols: Vec<&str> = line.split(',').map(str::trim).collect();
            let Ok(l) = cols[0].parse::<f32>() else {
                if lambda.is_empty() && header.is_none() {
                    header = Some(cols.iter().map(|c| c.to_string()).collect());
                    continue;
                }
                return Err(format!(
                    "line {n}: '{}' is not a wavelength (a number, nm)",
                    cols[0]
                ));
            };
            let c = match col {
                Some(c) => c,
                None => {
                    let c = choose_column(header.as_deref(), cols.len(), column)
                        .map_err(|e| format!("line {n}: {e}"))?;
                    col = Some(c);
                    c
                }
            };
            let Some(v) = cols.get(c) else {
                return Err(format!(
                    "line {n}: has {} columns, no column {c} after the wavelength",
                    cols.len()
                ));
            };
            if v.is_empty() {
                continue;
            }
            let v: f32 = v
                .parse()
                .map_err(|_| format!("line {n}: '{v}' is not a number"))?;
            lambda.push(l);
            value.push(v);
            lines.push(n);
        }
        if lambda.len() < 2 {
            return Err(format!(
                "a spectrum needs at least two rows of data, found {}",
                lambda.len()
            ));
        }
        check_samples(&lambda, &value, |i| format!("line {}", lines[i]))?;
        Ok(Tabulated::new(lambda, value, true))
    }
}

/// The column index a [`CsvColumn`] picks, given the header (if any) and the width of the
/// first data row.
fn choose_column(
    header: Option<&[String]>,
    width: usize,
    column: CsvColumn,
) -> Result<usize, String> {
    let names = || -> String {
        match header {
            Some(h) => h[1..]
                .iter()
                .map(|s| format!("\"{s}\""))
                .collect::<Vec<_>>()
                .join(", "),
            None => format!("{} unnamed", width.saturating_sub(1)),
        }
    };
    let values = header.map_or(width, |h| h.len().max(width)) - 1;
    match column {
        CsvColumn::Only => {
            if values == 1 {
                Ok(1)
            } else if values == 0 {
                Err("no value column after the wavelength".into())
            } else {
                Err(format!(
                    "the file has {values} value columns ({}): choose one with column = NAME or a number (1 = the first after the wavelength)",
                    names()
                ))
            }
        }
        CsvColumn::Index(i) => {
            if i >= 1 && i <= values {
                Ok(i)
            } else {
                Err(format!(
                    "column {i} does not exist: the file has {values} value column(s) ({}), numbered from 1",
                    names()
                ))
            }
        }
        CsvColumn::Name(name) => match header {
            Some(h) => h
                .iter()
                .skip(1)
                .position(|c| c == name)
                .map(|p| p + 1)
                .ok_or_else(|| format!("no column named \"{name}\" (columns: {})", names())),
            None => Err(format!(
                "no column named \"{name}\": the file has no header row (choose a column by number)"
            )),
        },
    }
}

/// A spectrum stored at 1 nm steps over 360-830 nm (linear between steps, end values held):
/// constant-time lookups for a renderer that reads a light at new wavelengths on every
/// sample.
#[derive(Clone, Debug, PartialEq)]
pub struct DenseSpectrum {
    values: Vec<f32>,
}

impl DenseSpectrum {
    /// Sample `f` at 360, 361, ..., 830 nm.
    pub fn from_fn(f: impl Fn(f32) -> f32) -> DenseSpectrum {
        DenseSpectrum {
            values: (0..DENSE_N).map(|i| f(LAMBDA_MIN + i as f32)).collect(),
        }
    }

    #[inline]
    pub fn at(&self, l: f32) -> f32 {
        let x = (l - LAMBDA_MIN).clamp(0.0, (DENSE_N - 1) as f32);
        let i = (x as usize).min(DENSE_N - 2);
        let t = x - i as f32;
        self.values[i] * (1.0 - t) + self.values[i + 1] * t
    }

    #[inline]
    pub fn sample(&self, lambdas: &Wavelengths) -> Spectrum {
        Spectrum(lambdas.0.map(|l| self.at(l)))
    }
}
