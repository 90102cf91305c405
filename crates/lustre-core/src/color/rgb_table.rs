//! The RGB -> sigmoid-polynomial coefficient table (Jakob and Hanika 2019, section 4).
//!
//! W. Jakob and J. Hanika, "A Low-Dimensional Function Space for Efficient Spectral
//! Upsampling", *Computer Graphics Forum* 38(2), 2019. Fitting a colour's three
//! coefficients by Gauss-Newton ([`super::upsample::fit_reflectance`]) costs hundreds of
//! microseconds, far too much for every texel of an image. The paper instead tabulates the
//! coefficients over the RGB cube once and interpolates:
//!
//! - three tables, one per channel that is the largest (`l`), so that the other two,
//!   divided by it, lie in [0, 1]: `x = c[(l + 1) % 3] / z`, `y = c[(l + 2) % 3] / z` with
//!   `z = c[l]`;
//! - `z` sampled at `smoothstep(k / (res - 1))`, denser near 0 and 1 where the coefficients
//!   change fastest; `x` and `y` uniformly;
//! - a lookup interpolates the three coefficients trilinearly in (x, y, z).
//!
//! Each entry is Lustre's own fit of its grid colour, warm-started from its neighbour in
//! the grid (the paper's continuation: a neighbour's solution is a good start, so each
//! entry takes a few Gauss-Newton steps). The table is made once by
//! `cargo run --release -p lustre-core --example rgb_table -- write` into
//! `crates/lustre-core/data/colorimetry/rgb_sigmoid_table.bin` (little-endian f32, the
//! layout in [`RgbTable::from_bytes`]) and embedded with `include_bytes!`; a test compares
//! sample entries with fresh fits. The table's error against the direct fit over a dense
//! RGB grid is in docs/color.md (the same example prints it: `-- error`).

use super::upsample::{fit_error, fit_from, fit_reflectance, SigmoidSpectrum};
use std::sync::OnceLock;

/// Grid points along each of x, y and z.
pub const RESOLUTION: usize = 32;

/// The magic at the start of the asset ("LSRT": Lustre sigmoid RGB table) and its version.
const MAGIC: [u8; 4] = *b"LSRT";
const VERSION: u32 = 1;

/// The tables of the three largest-channel cases.
#[derive(Clone, Debug, PartialEq)]
pub struct RgbTable {
    res: usize,
    /// The z of each slice: smoothstep(k / (res - 1)).
    z: Vec<f32>,
    /// Coefficients, index ((l * res + zi) * res + yi) * res + xi.
    coeffs: Vec<[f32; 3]>,
}

#[inline]
fn smoothstep(t: f64) -> f64 {
    t * t * (3.0 - 2.0 * t)
}

/// The coefficients of a constant spectrum v in (0, 1): S(c2) = v.
fn constant_coeffs(v: f64) -> [f64; 3] {
    let v = v.clamp(1e-6, 1.0 - 1e-6);
    [0.0, 0.0, (2.0 * v - 1.0) / (2.0 * (v * (1.0 - v)).sqrt())]
}

/// One entry's fit: Gauss-Newton from the neighbour's coefficients, or, where that stalls
/// (from a neighbour deep in the sigmoid's flat tails, as near z = 1), the direct fit's
/// continuation from grey, whichever round-trips closer.
fn fit_entry(start: [f64; 3], target: [f32; 3]) -> [f64; 3] {
    let warm = fit_from(start, target);
    let e = fit_error(warm, target);
    if e < 1e-6 {
        return warm;
    }
    match fit_reflectance(target) {
        SigmoidSpectrum::Sigmoid(c) if fit_error(c, target) < e => c,
        _ => warm,
    }
}

impl RgbTable {
    /// The colour of grid entry (l, zi, yi, xi).
    fn grid_colour(&self, l: usize, zi: usize, yi: usize, xi: usize) -> [f32; 3] {
        let z = self.z[zi] as f64;
        let step = 1.0 / (self.res - 1) as f64;
        let mut c = [0f32; 3];
        c[l] = z as f32;
        c[(l + 1) % 3] = (xi as f64 * step * z) as f32;
        c[(l + 2) % 3] = (yi as f64 * step * z) as f32;
        c
    }

    #[inline]
    fn index(&self, l: usize, zi: usize, yi: usize, xi: usize) -> usize {
        ((l * self.res + zi) * self.res + yi) * self.res + xi
    }

    /// Fit every entry (seconds in release; see the module's documentation).
    ///
    /// Each z slice starts at its grey corner (x = y = 1), whose spectrum is the constant
    /// z, and walks away from it: along y = 1 to x = 0, then each column from y = 1 down
    /// to y = 0, every entry warm-started from the one before. The slices' grey corners are
    /// exact; z = 0 holds black's fit (large negative constants), z = 1 white's.
    pub fn generate(res: usize) -> RgbTable {
        assert!(res >= 2, "a table needs two grid points per axis");
        let z = (0..res)
            .map(|k| smoothstep(k as f64 / (res - 1) as f64) as f32)
            .collect();
        let mut t = RgbTable {
            res,
            z,
            coeffs: vec![[0.0; 3]; 3 * res * res * res],
        };
        let top = res - 1;
        for l in 0..3 {
            for zi in 0..res {
                let grey = constant_coeffs(t.z[zi] as f64);
                let mut row_start = grey;
                for xi in (0..res).rev() {
                    let mut c = row_start;
                    for yi in (0..res).rev() {
                        let target = t.grid_colour(l, zi, yi, xi);
                        c = if xi == top && yi == top || zi == 0 {
                            grey
                        } else {
                            fit_entry(c, target)
                        };
                        if yi == top {
                            row_start = c;
                        }
                        let i = t.index(l, zi, yi, xi);
                        t.coeffs[i] = c.map(|v| v as f32);
                    }
                }
            }
        }
        t
    }

    /// The asset's bytes: magic, version, resolution (u32 LE each), the z grid, then the
    /// coefficients, all f32 LE.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(12 + 4 * (self.z.len() + 3 * self.coeffs.len()));
        out.extend_from_slice(&MAGIC);
        out.extend_from_slice(&VERSION.to_le_bytes());
        out.extend_from_slice(&(self.res as u32).to_le_bytes());
        for z in &self.z {
            out.extend_from_slice(&z.to_le_bytes());
        }
        for c in &self.coeffs {
            for v in c {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
        out
    }

    /// Read [`RgbTable::to_bytes`]'s layout, checking its size and that every value is
    /// finite.
    pub fn from_bytes(bytes: &[u8]) -> Result<RgbTable, String> {
        let word = |i: usize| -> Option<[u8; 4]> { bytes.get(4 * i..4 * i + 4)?.try_into().ok() };
        if word(0) != Some(MAGIC) {
            return Err("not an RGB sigmoid table (bad magic)".into());
        }
        let version = word(1).map(u32::from_le_bytes);
        if version != Some(VERSION) {
            return Err(format!("table version {version:?}, expected {VERSION}"));
        }
        let res = word(2).map(u32::from_le_bytes).unwrap_or(0) as usize;
        if !(2..=256).contains(&res) {
            return Err(format!("table resolution {res} outside 2..=256"));
        }
        let entries = 3 * res * res * res;
        let words = 3 + res + 3 * entries;
        if bytes.len() != 4 * words {
            return Err(format!(
                "table of resolution {res} has {} bytes, expected {}",
                bytes.len(),
                4 * words
            ));
        }
        let f = |i: usize| f32::from_le_bytes(word(i).unwrap_or([0; 4]));
        let z: Vec<f32> = (0..res).map(|k| f(3 + k)).collect();
        let coeffs: Vec<[f32; 3]> = (0..entries)
            .map(|e| std::array::from_fn(|k| f(3 + res + 3 * e + k)))
            .collect();
        if !z
            .iter()
            .chain(coeffs.iter().flatten())
            .all(|v| v.is_finite())
        {
            return Err("table holds a non-finite value".into());
        }
        if z.windows(2).any(|w| w[0] >= w[1]) {
            return Err("table z grid is not increasing".into());
        }
        Ok(RgbTable { res, z, coeffs })
    }

    pub fn resolution(&self) -> usize {
        self.res
    }

    /// The grid colour and stored coefficients of entry (l, zi, yi, xi), for checks.
    pub fn entry(&self, l: usize, zi: usize, yi: usize, xi: usize) -> ([f32; 3], [f32; 3]) {
        (
            self.grid_colour(l, zi, yi, xi),
            self.coeffs[self.index(l, zi, yi, xi)],
        )
    }

    /// The interpolated coefficients of a linear sRGB reflectance. Channels are clamped to
    /// [0, 1]; greys (all three channels equal, black and white included) are the constant
    /// spectrum exactly, as the direct fit makes them. The result's coefficients are f32
    /// values (in f64), so storing them as f32 loses nothing.
    pub fn lookup(&self, rgb: [f32; 3]) -> SigmoidSpectrum {
        let c = rgb.map(|v| if v > 0.0 { v.min(1.0) } else { 0.0 });
        if c[0] == c[1] && c[1] == c[2] {
            return SigmoidSpectrum::Constant(c[0]);
        }
        LOOKUPS.with(|n| n.set(n.get() + 1));
        let l = if c[0] > c[1] {
            if c[0] > c[2] {
                0
            } else {
                2
            }
        } else if c[1] > c[2] {
            1
        } else {
            2
        };
        let z = c[l];
        let top = (self.res - 1) as f32;
        let x = (c[(l + 1) % 3] / z * top).clamp(0.0, top);
        let y = (c[(l + 2) % 3] / z * top).clamp(0.0, top);
        // The z slice below z: the last grid z not above it (z > 0 here: not grey).
        let zi = self.z.partition_point(|&g| g <= z).clamp(1, self.res - 1) - 1;
        let tz = ((z - self.z[zi]) / (self.z[zi + 1] - self.z[zi])).clamp(0.0, 1.0);
        let (xi, yi) = (
            (x as usize).min(self.res - 2),
            (y as usize).min(self.res - 2),
        );
        let (tx, ty) = (x - xi as f32, y - yi as f32);
        let at =
            |dz: usize, dy: usize, dx: usize| self.coeffs[self.index(l, zi + dz, yi + dy, xi + dx)];
        let lerp = |a: [f32; 3], b: [f32; 3], t: f32| -> [f32; 3] {
            std::array::from_fn(|k| a[k] + t * (b[k] - a[k]))
        };
        let slice = |dz: usize| {
            let bottom = lerp(at(dz, 0, 0), at(dz, 0, 1), tx);
            let top = lerp(at(dz, 1, 0), at(dz, 1, 1), tx);
            lerp(bottom, top, ty)
        };
        let k = lerp(slice(0), slice(1), tz);
        SigmoidSpectrum::Sigmoid(k.map(|v| v as f64))
    }
}

thread_local! {
    /// Interpolations of the table made on this thread (greys, which read no entry, are
    /// not counted). A plain per-thread count, cheap enough for every lookup: tests read it
    /// to show that rendering reads no table, only loading does.
    static LOOKUPS: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
}

/// How many times this thread has interpolated the table ([`RgbTable::lookup`] of a
/// colour that is not grey). A renderer running in a one-thread pool does all its work on
/// that thread, so a test reads this there before and after a render.
pub fn lookups_on_this_thread() -> u64 {
    LOOKUPS.with(|n| n.get())
}

/// The embedded table (decoded once).
pub fn table() -> &'static RgbTable {
    static TABLE: OnceLock<RgbTable> = OnceLock::new();
    TABLE.get_or_init(|| {
        RgbTable::from_bytes(include_bytes!(
            "../../data/colorimetry/rgb_sigmoid_table.bin"
        ))
        .unwrap_or_else(|e| {
            // The asset is part of the crate and checked by its tests; a damaged copy
            // falls back to fitting the table here (seconds) rather than failing.
            eprintln!("warning: embedded RGB sigmoid table unreadable ({e}); refitting");
            RgbTable::generate(RESOLUTION)
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::color::reflectance_to_srgb;

    fn rgb_of(s: &SigmoidSpectrum) -> [f64; 3] {
        reflectance_to_srgb(|l| s.at(l) as f64)
    }

    fn max_diff(a: &SigmoidSpectrum, b: &SigmoidSpectrum) -> f64 {
        (360..=830)
            .map(|l| (a.at(l as f32) - b.at(l as f32)).abs() as f64)
            .fold(0.0, f64::max)
    }

    #[test]
    fn the_embedded_table_holds_fresh_fits_of_its_grid_colours() {
        let t = table();
        assert_eq!(t.resolution(), RESOLUTION);
        let r = RESOLUTION;
        let mut checked = 0;
        for (i, (zi, yi, xi)) in [
            (r / 2, 0, 0),
            (r / 2, r - 1, 0),
            (r / 4, r / 3, r - 1),
            (r - 2, r / 2, r / 5),
            (3, 1, r - 3),
            (r - 1, r / 2, r / 2),
            (r / 3, r - 2, r - 5),
            (2 * r / 3, 4, 9),
        ]
        .into_iter()
        .enumerate()
        {
            let l = i % 3;
            let (colour, stored) = t.entry(l, zi, yi, xi);
            let stored = SigmoidSpectrum::Sigmoid(stored.map(|v| v as f64));
            let fresh = fit_reflectance(colour);
            let fresh_rgb = rgb_of(&fresh);
            let fresh_err = (0..3)
                .map(|k| (fresh_rgb[k] - colour[k] as f64).abs())
                .fold(0.0, f64::max);
            // Both reach the colour; a colour's sigmoid spectrum is then unique.
            assert!(
                fresh_err < 1e-5,
                "fresh fit of {colour:?} off by {fresh_err}"
            );
            let got = rgb_of(&stored);
            for k in 0..3 {
                assert!(
                    (got[k] - colour[k] as f64).abs() < 1e-5,
                    "entry {l},{zi},{yi},{xi} ({colour:?}) round-trips to {got:?}"
                );
            }
            let d = max_diff(&stored, &fresh);
            assert!(d < 1e-3, "entry {colour:?}: spectra differ by {d}");
            checked += 1;
        }
        assert_eq!(checked, 8);
    }

    #[test]
    fn the_table_agrees_with_the_direct_fit_within_its_stated_bound() {
        // docs/color.md states the bound: linear sRGB within 3e-3 of the direct fit's, the
        // spectra within 3e-3 of it on average (1 nm, over 360-830 nm).
        let steps = [0.0f32, 0.13, 0.31, 0.5, 0.66, 0.87, 1.0];
        let (mut rgb_max, mut spectrum_sum, mut n) = (0f64, 0f64, 0);
        for &r in &steps {
            for &g in &steps {
                for &b in &steps {
                    if r == g && g == b {
                        continue;
                    }
                    let c = [r, g, b];
                    let (fit, got) = (fit_reflectance(c), table().lookup(c));
                    let (a, t) = (rgb_of(&fit), rgb_of(&got));
                    for k in 0..3 {
                        rgb_max = rgb_max.max((a[k] - t[k]).abs());
                    }
                    spectrum_sum += max_diff(&fit, &got);
                    n += 1;
                }
            }
        }
        assert!(rgb_max < 3e-3, "sRGB off by {rgb_max}");
        let mean = spectrum_sum / n as f64;
        assert!(mean < 3e-3, "spectra off by {mean} on average");
    }

    #[test]
    fn white_is_flat_and_near_white_nearly_so() {
        for v in [0.0f32, 0.18, 0.5, 1.0] {
            assert_eq!(table().lookup([v; 3]), SigmoidSpectrum::Constant(v));
        }
        // One channel a thousandth below white: the spectrum stays within 2e-2 of flat.
        for c in [[1.0, 1.0, 0.999f32], [0.999, 1.0, 1.0], [1.0, 0.999, 1.0]] {
            let s = table().lookup(c);
            for l in 360..=830 {
                let v = s.at(l as f32);
                assert!((0.98..=1.0).contains(&v), "{c:?} at {l} nm: {v}");
            }
        }
    }

    #[test]
    fn damaged_assets_are_refused() {
        let good = table().to_bytes();
        assert_eq!(RgbTable::from_bytes(&good).as_ref(), Ok(table()));
        assert!(RgbTable::from_bytes(&good[..good.len() - 4]).is_err());
        assert!(RgbTable::from_bytes(b"LSRT").is_err());
        let mut nan = good.clone();
        let at = nan.len() - 4;
        nan[at..].copy_from_slice(&f32::NAN.to_le_bytes());
        assert!(RgbTable::from_bytes(&nan).is_err());
    }
}
