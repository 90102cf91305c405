//! Colour science: CIE 1931 colour matching, illuminants, spectrum -> XYZ -> linear sRGB,
//! RGB -> spectrum upsampling, and the wavelength sets the renderers use.
//!
//! **Data.** CIE 1931 2-degree colour-matching functions at 1 nm (360-830 nm) and CIE D65
//! at 5 nm, as tabulated by the CIE (CIE 015:2018; here from the colour-science 0.4.7 and
//! pbrt-v4 copies, see `crates/lustre-core/data/README.md`). Tables are linearly interpolated
//! and zero outside their range.
//!
//! **White.** Lustre's spectral mode is balanced for D65, the white point of sRGB: an RGB
//! light colour (1, 1, 1) becomes the D65 spectrum, a white reflectance (1, 1, 1) becomes the
//! constant 1, and their product integrates to linear sRGB (1, 1, 1) exactly. The XYZ <-> RGB
//! matrices are built from the sRGB primaries and the white point *computed from the tables*
//! (not the rounded standard one), so that this holds to rounding error.

pub mod fitted;
pub mod ior;
pub mod quadrature;
pub mod rgb_table;
pub mod texel;
pub mod upsample;

mod tabulated;

pub use quadrature::FixedWavelengths;
pub use tabulated::{check_samples, CsvColumn, DenseSpectrum, Tabulated};

use crate::spectrum::{Spectrum, Wavelengths, LANES};
use std::sync::OnceLock;

/// The visible range Lustre samples, nm.
pub const LAMBDA_MIN: f32 = 360.0;
pub const LAMBDA_MAX: f32 = 830.0;

/// Number of 1 nm samples in 360..=830 nm.
const DENSE_N: usize = (LAMBDA_MAX - LAMBDA_MIN) as usize + 1;

/// The names [`named_illuminant`] knows.
pub const ILLUMINANT_NAMES: [&str; 3] = ["D65", "A", "E"];

/// A CIE standard illuminant as a table: `D65` (the CIE's 5 nm table), `A` (its formula at
/// 1 nm, see [`illuminant_a`]) or `E` (equal energy). Relative values, as the CIE gives them.
pub fn named_illuminant(name: &str) -> Option<Tabulated> {
    match name {
        "D65" => {
            let d = &cie().d65;
            Some(Tabulated::new(d.lambda.clone(), d.value.clone(), true))
        }
        "A" => Some(tabulate_1nm(illuminant_a)),
        "E" => Some(Tabulated::new(
            vec![LAMBDA_MIN, LAMBDA_MAX],
            vec![1.0, 1.0],
            true,
        )),
        _ => None,
    }
}

/// Planck's law at temperature `t` kelvin as a 1 nm table over 360-830 nm, relative (1 at the
/// Wien peak). A light made from it is normalised to unit luminance like any light spectrum.
pub fn blackbody_table(t: f32) -> Tabulated {
    tabulate_1nm(|l| blackbody_normalized(l, t))
}

fn tabulate_1nm(f: impl Fn(f32) -> f32) -> Tabulated {
    let lambda: Vec<f32> = (0..DENSE_N).map(|i| LAMBDA_MIN + i as f32).collect();
    let value = lambda.iter().map(|&l| f(l)).collect();
    Tabulated::new(lambda, value, true)
}

/// Luminance Y of an emission spectrum in the units where D65 has Y = 1 (the normalisation of
/// [`emission_to_srgb`]).
pub fn emission_luminance(spd: impl Fn(f32) -> f64) -> f64 {
    integrate_xyz(spd)[1] * matrices().d65_y_norm
}

struct Cie {
    x: Tabulated,
    y: Tabulated,
    z: Tabulated,
    d65: Tabulated,
}

fn cie() -> &'static Cie {
    static CIE: OnceLock<Cie> = OnceLock::new();
    CIE.get_or_init(|| {
        let cmf = include_str!("../../data/colorimetry/cie1931_2deg_xyz_cmf_1nm.csv");
        let d65 = include_str!("../../data/colorimetry/cie_d65_5nm.csv");
        Cie {
            x: Tabulated::from_csv(cmf, 1, false).expect("embedded CMF table"),
            y: Tabulated::from_csv(cmf, 2, false).expect("embedded CMF table"),
            z: Tabulated::from_csv(cmf, 3, false).expect("embedded CMF table"),
            d65: Tabulated::from_csv(d65, 1, false).expect("embedded D65 table"),
        }
    })
}

/// CIE 1931 x-bar, y-bar, z-bar at wavelength `l` nm.
pub fn cmf(l: f32) -> [f32; 3] {
    let c = cie();
    [c.x.at(l), c.y.at(l), c.z.at(l)]
}

/// [`cmf`] for l in 360-830 nm by direct indexing of the 1 nm table (the same linear
/// interpolation, to rounding): what [`SpectralSum`] reads for every lane of every sample.
#[inline]
fn cmf_visible(l: f32) -> [f32; 3] {
    static T: OnceLock<Vec<[f32; 3]>> = OnceLock::new();
    let t = T.get_or_init(|| (0..DENSE_N).map(|i| cmf(LAMBDA_MIN + i as f32)).collect());
    let x = (l - LAMBDA_MIN).clamp(0.0, (DENSE_N - 1) as f32);
    let i = (x as usize).min(DENSE_N - 2);
    let f = x - i as f32;
    let (a, b) = (t[i], t[i + 1]);
    [
        a[0] * (1.0 - f) + b[0] * f,
        a[1] * (1.0 - f) + b[1] * f,
        a[2] * (1.0 - f) + b[2] * f,
    ]
}

/// CIE D65 relative spectral power (100 at 560 nm).
pub fn d65(l: f32) -> f32 {
    cie().d65.at(l)
}

/// Planck's law: spectral radiance of a blackbody at temperature `t` kelvin, wavelength `l`
/// nm, in W / (m^2 sr m).
pub fn blackbody(l: f32, t: f32) -> f64 {
    const C: f64 = 299_792_458.0;
    const H: f64 = 6.626_070_15e-34;
    const KB: f64 = 1.380_649e-23;
    if !(t > 0.0) {
        return 0.0;
    }
    let l = l as f64 * 1e-9;
    2.0 * H * C * C / (l.powi(5) * ((H * C / (l * KB * t as f64)).exp() - 1.0))
}

/// Blackbody normalised to 1 at its peak (Wien's displacement law), so temperatures can be
/// compared by colour alone.
pub fn blackbody_normalized(l: f32, t: f32) -> f32 {
    let peak_nm = 2.897_771_955e-3 / t as f64 * 1e9;
    (blackbody(l, t) / blackbody(peak_nm as f32, t)) as f32
}

/// CIE standard illuminant A (CIE 015:2018 Eq. 2.1): Planck at 2856 K with c2 = 1.435e-2 m K,
/// normalised to 100 at 560 nm.
pub fn illuminant_a(l: f32) -> f32 {
    // The CIE defines A with c2 = 1.435e7 nm K and T = 2848 K (2856 K on the ITS-90 scale).
    let c2 = 1.435e7f64;
    let f = |l: f64| l.powi(-5) / ((c2 / (2848.0 * l)).exp() - 1.0);
    (100.0 * f(l as f64) / f(560.0)) as f32
}

/// Integrate a function of wavelength against the CMFs at 1 nm steps over 360-830 nm
/// (trapezoidal on the CMF table's own grid). Returns unnormalised XYZ.
pub fn integrate_xyz(spd: impl Fn(f32) -> f64) -> [f64; 3] {
    let mut xyz = [0f64; 3];
    let (lo, hi) = (LAMBDA_MIN as i32, LAMBDA_MAX as i32);
    for l in lo..=hi {
        let w = if l == lo || l == hi { 0.5 } else { 1.0 };
        let s = spd(l as f32) * w;
        let c = cmf(l as f32);
        for i in 0..3 {
            xyz[i] += s * c[i] as f64;
        }
    }
    xyz
}

/// Chromaticity (x, y) of XYZ.
pub fn chromaticity(xyz: [f64; 3]) -> (f64, f64) {
    let s = xyz[0] + xyz[1] + xyz[2];
    (xyz[0] / s, xyz[1] / s)
}

struct Matrices {
    xyz_to_rgb: [[f64; 3]; 3],
    rgb_to_xyz: [[f64; 3]; 3],
    /// 1 / integral of D65 * y-bar (1 nm steps): the normalisation that makes D65 have Y = 1.
    d65_y_norm: f64,
}

fn matrices() -> &'static Matrices {
    static M: OnceLock<Matrices> = OnceLock::new();
    M.get_or_init(|| {
        let white = integrate_xyz(|l| d65(l) as f64);
        let norm = 1.0 / white[1];
        let w = [white[0] * norm, 1.0, white[2] * norm];
        // sRGB primaries (IEC 61966-2-1 / Rec. 709).
        let prim = [(0.64, 0.33), (0.30, 0.60), (0.15, 0.06)];
        let mut p = [[0f64; 3]; 3]; // columns: XYZ of each primary with Y = 1
        for (j, (x, y)) in prim.iter().enumerate() {
            p[0][j] = x / y;
            p[1][j] = 1.0;
            p[2][j] = (1.0 - x - y) / y;
        }
        let pinv = invert3(p);
        let s = mul3v(pinv, w);
        let mut rgb_to_xyz = p;
        for row in rgb_to_xyz.iter_mut() {
            for j in 0..3 {
                row[j] *= s[j];
            }
        }
        Matrices {
            xyz_to_rgb: invert3(rgb_to_xyz),
            rgb_to_xyz,
            d65_y_norm: norm,
        }
    })
}

pub fn xyz_to_linear_srgb(xyz: [f64; 3]) -> [f64; 3] {
    mul3v(matrices().xyz_to_rgb, xyz)
}

pub fn linear_srgb_to_xyz(rgb: [f64; 3]) -> [f64; 3] {
    mul3v(matrices().rgb_to_xyz, rgb)
}

/// The linear sRGB colour of a reflectance spectrum seen under D65 (white reflectance ->
/// (1, 1, 1)), by 1 nm integration.
pub fn reflectance_to_srgb(refl: impl Fn(f32) -> f64) -> [f64; 3] {
    let n = matrices().d65_y_norm;
    let xyz = integrate_xyz(|l| refl(l) * d65(l) as f64);
    xyz_to_linear_srgb(xyz.map(|v| v * n))
}

/// The linear sRGB colour of an emission spectrum, with the D65 spectrum mapping to (1,1,1).
pub fn emission_to_srgb(spd: impl Fn(f32) -> f64) -> [f64; 3] {
    let n = matrices().d65_y_norm;
    let xyz = integrate_xyz(spd);
    xyz_to_linear_srgb(xyz.map(|v| v * n))
}

/// Accumulates spectral samples into linear sRGB. Each lane value is weighted by the CMFs at
/// its wavelength divided by its sampling density, so a set of stratified (or random) lanes
/// gives an unbiased estimate of the 1 nm integral.
#[derive(Clone, Copy, Debug, Default)]
pub struct SpectralSum {
    xyz: [f64; 3],
}

impl SpectralSum {
    /// Add one spectrum whose lanes are at `lambdas`, each drawn with density `pdf` (1/nm).
    /// For the uniform sets of [`wavelength_groups`], pdf = 1 / (830 - 360) per lane and the
    /// caller adds every group, then calls [`SpectralSum::to_rgb`] with the number of lane
    /// samples per pixel.
    #[inline]
    pub fn add(&mut self, s: Spectrum, lambdas: &Wavelengths, pdf: f32) {
        for i in 0..LANES {
            let l = lambdas.0[i];
            let c = if (LAMBDA_MIN..=LAMBDA_MAX).contains(&l) {
                cmf_visible(l)
            } else {
                cmf(l)
            };
            let v = s.0[i] as f64 / pdf as f64;
            for k in 0..3 {
                self.xyz[k] += v * c[k] as f64;
            }
        }
    }

    /// Linear sRGB of the average over `samples` lane samples (4 per spectrum added).
    pub fn to_rgb(&self, samples: usize) -> [f32; 3] {
        let n = matrices().d65_y_norm / samples as f64;
        xyz_to_linear_srgb(self.xyz.map(|v| v * n)).map(|v| v as f32)
    }
}

/// `groups` sets of four wavelengths that together stratify 360-830 nm into `4 * groups`
/// equal strata, sampled at the strata midpoints. Group g takes strata g, g + G, g + 2G,
/// g + 3G, so each group alone already spans the visible range. The raster renderer uses the
/// same set at every pixel: its spectral images are free of colour noise by construction.
pub fn wavelength_groups(groups: usize) -> Vec<Wavelengths> {
    let n = 4 * groups.max(1);
    let width = (LAMBDA_MAX - LAMBDA_MIN) / n as f32;
    (0..groups.max(1))
        .map(|g| {
            let mut l = [0f32; LANES];
            for (i, li) in l.iter_mut().enumerate() {
                let stratum = g + i * groups.max(1);
                *li = LAMBDA_MIN + (stratum as f32 + 0.5) * width;
            }
            Wavelengths(l)
        })
        .collect()
}

/// Four wavelengths from one uniform number u: stratified with a random offset (hero
/// wavelength sampling, Wilkie et al. 2014). Density per lane: 1 / (830 - 360).
pub fn sample_wavelengths(u: f32) -> Wavelengths {
    let range = LAMBDA_MAX - LAMBDA_MIN;
    let mut l = [0f32; LANES];
    for (i, li) in l.iter_mut().enumerate() {
        let t = (u + i as f32 / LANES as f32).fract();
        *li = LAMBDA_MIN + t * range;
    }
    Wavelengths(l)
}

/// Density of each lane of [`sample_wavelengths`] and [`wavelength_groups`], 1/nm.
pub const UNIFORM_LAMBDA_PDF: f32 = 1.0 / (LAMBDA_MAX - LAMBDA_MIN);

fn mul3v(m: [[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [
        m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
        m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
        m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2],
    ]
}

fn invert3(m: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    let inv = 1.0 / det;
    [
        [
            (m[1][1] * m[2][2] - m[1][2] * m[2][1]) * inv,
            (m[0][2] * m[2][1] - m[0][1] * m[2][2]) * inv,
            (m[0][1] * m[1][2] - m[0][2] * m[1][1]) * inv,
        ],
        [
            (m[1][2] * m[2][0] - m[1][0] * m[2][2]) * inv,
            (m[0][0] * m[2][2] - m[0][2] * m[2][0]) * inv,
            (m[0][2] * m[1][0] - m[0][0] * m[1][2]) * inv,
        ],
        [
            (m[1][0] * m[2][1] - m[1][1] * m[2][0]) * inv,
            (m[0][1] * m[2][0] - m[0][0] * m[2][1]) * inv,
            (m[0][0] * m[1][1] - m[0][1] * m[1][0]) * inv,
        ],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_energy_is_at_one_third() {
        let (x, y) = chromaticity(integrate_xyz(|_| 1.0));
        assert!((x - 1.0 / 3.0).abs() < 2e-4, "x = {x}");
        assert!((y - 1.0 / 3.0).abs() < 2e-4, "y = {y}");
    }

    #[test]
    fn d65_white_point() {
        let (x, y) = chromaticity(integrate_xyz(|l| d65(l) as f64));
        assert!((x - 0.3127).abs() < 5e-5, "x = {x}");
        assert!((y - 0.3290).abs() < 5e-5, "y = {y}");
    }

    #[test]
    fn illuminant_a_white_point() {
        // CIE 015:2018 Table: A has x, y = (0.44757, 0.40745).
        let (x, y) = chromaticity(integrate_xyz(|l| illuminant_a(l) as f64));
        assert!(
            (x - 0.44757).abs() < 2e-4 && (y - 0.40745).abs() < 2e-4,
            "{x} {y}"
        );
    }

    #[test]
    fn white_reflectance_under_d65_is_rgb_white() {
        let rgb = reflectance_to_srgb(|_| 1.0);
        for c in rgb {
            assert!((c - 1.0).abs() < 1e-9, "{rgb:?}");
        }
    }

    #[test]
    fn blackbody_peak_follows_wien() {
        // 5800 K peaks near 500 nm.
        let t = 5800.0;
        let peak = (360..830)
            .max_by(|&a, &b| blackbody(a as f32, t).total_cmp(&blackbody(b as f32, t)))
            .unwrap();
        assert!((peak as f32 - 499.6).abs() < 2.0, "{peak}");
        assert!((blackbody_normalized(499.6, t) - 1.0).abs() < 1e-4);
    }

    #[test]
    fn stratified_groups_cover_the_range_once() {
        let g = wavelength_groups(8);
        let mut all: Vec<f32> = g.iter().flat_map(|w| w.0).collect();
        all.sort_by(f32::total_cmp);
        assert_eq!(all.len(), 32);
        let width = (LAMBDA_MAX - LAMBDA_MIN) / 32.0;
        for (i, l) in all.iter().enumerate() {
            assert!((l - (LAMBDA_MIN + (i as f32 + 0.5) * width)).abs() < 1e-3);
        }
    }

    #[test]
    fn spectral_sum_of_flat_white_under_d65_is_white() {
        let groups = wavelength_groups(16);
        let mut sum = SpectralSum::default();
        for w in &groups {
            let s = Spectrum(w.0.map(d65));
            sum.add(s, w, UNIFORM_LAMBDA_PDF);
        }
        let rgb = sum.to_rgb(4 * groups.len());
        for c in rgb {
            assert!((c - 1.0).abs() < 0.01, "{rgb:?}");
        }
    }

    fn xy_of(t: &Tabulated) -> (f64, f64) {
        chromaticity(integrate_xyz(|l| t.at(l) as f64))
    }

    #[test]
    fn named_illuminants_have_their_cie_chromaticities() {
        // CIE 015:2018 Table 1: A at (0.44757, 0.40745), D65 at (0.31272, 0.32903); E is
        // equal energy. Tolerance 2e-4 (the 1 nm quadrature; A is tabulated at 1 nm).
        for (name, x0, y0) in [
            ("A", 0.44757, 0.40745),
            ("D65", 0.31272, 0.32903),
            ("E", 1.0 / 3.0, 1.0 / 3.0),
        ] {
            let (x, y) = xy_of(&named_illuminant(name).unwrap());
            assert!(
                (x - x0).abs() < 2e-4 && (y - y0).abs() < 2e-4,
                "{name}: {x} {y}"
            );
        }
        assert!(named_illuminant("D50").is_none());
    }

    #[test]
    fn blackbody_chromaticities() {
        // Planck at 2856 K (ITS-90 temperature of illuminant A) lands on A's (0.4476, 0.4074)
        // to 5e-4 (A's definition uses the older c2 = 1.435e-2 m K).
        let (x, y) = xy_of(&blackbody_table(2856.0));
        assert!(
            (x - 0.4476).abs() < 5e-4 && (y - 0.4074).abs() < 5e-4,
            "{x} {y}"
        );
        // 6504 K is D65's correlated colour temperature; D65 lies above the Planckian locus
        // (Duv about +0.003), so the blackbody is within 0.002 in x and 0.006 in y, below.
        let (x, y) = xy_of(&blackbody_table(6504.0));
        assert!((x - 0.3127).abs() < 0.002, "x {x}");
        assert!((y - 0.3290).abs() < 0.006 && y < 0.3290, "y {y}");
        // Warmer is redder: x falls with temperature.
        let xs: Vec<f64> = [2000.0, 3200.0, 5000.0, 9000.0]
            .iter()
            .map(|&t| xy_of(&blackbody_table(t)).0)
            .collect();
        assert!(xs.windows(2).all(|w| w[0] > w[1]), "{xs:?}");
    }

    #[test]
    fn csv_spectra_parse_by_name_index_or_sole_column() {
        let text = "# source line\nwavelength_nm,white,green,red\n400,0.343,0.092,0.040\n\n404,0.445,0.096,0.046\n408,0.551,,0.048\n";
        let red = Tabulated::spectrum_from_csv(text, CsvColumn::Name("red")).unwrap();
        assert_eq!(red.lambda, vec![400.0, 404.0, 408.0]);
        assert_eq!(red.value, vec![0.040, 0.046, 0.048]);
        // A blank cell skips the row for that column only.
        let green = Tabulated::spectrum_from_csv(text, CsvColumn::Index(2)).unwrap();
        assert_eq!(green.lambda, vec![400.0, 404.0]);
        assert!((red.at(402.0) - 0.043).abs() < 1e-6, "linear between rows");
        assert_eq!(red.at(300.0), 0.040, "end values are held");
        assert_eq!(red.at(900.0), 0.048);
        let one = Tabulated::spectrum_from_csv("400,1\n500,2\n", CsvColumn::Only).unwrap();
        assert_eq!(one.value, vec![1.0, 2.0]);
    }

    #[test]
    fn csv_spectrum_errors_name_the_line() {
        let err = |text: &str, c: CsvColumn| Tabulated::spectrum_from_csv(text, c).unwrap_err();
        let e = err("w,a,b\n400,1,2\n", CsvColumn::Only);
        assert!(e.contains("line 2") && e.contains("\"a\", \"b\""), "{e}");
        let e = err("w,a\n400,1\n500,x\n", CsvColumn::Only);
        assert!(
            e.starts_with("line 3:") && e.contains("'x' is not a number"),
            "{e}"
        );
        let e = err("w,a\n400,1\n390,1\n", CsvColumn::Only);
        assert!(
            e.starts_with("line 3:") && e.contains("must increase"),
            "{e}"
        );
        let e = err("w,a\n400,1\n\n500,-0.5\n", CsvColumn::Only);
        assert!(e.starts_with("line 4:") && e.contains("negative"), "{e}");
        let e = err("w,a\n400,1\n500,1\n", CsvColumn::Name("red"));
        assert!(
            e.contains("no column named \"red\"") && e.contains("\"a\""),
            "{e}"
        );
        let e = err("w,a\n400,1\n500,1\n", CsvColumn::Index(2));
        assert!(e.contains("column 2 does not exist"), "{e}");
        let e = err("w,a\n400,1\n", CsvColumn::Only);
        assert!(e.contains("at least two rows"), "{e}");
        let e = err("w,a\n400,1\nfoo,1\n", CsvColumn::Only);
        assert!(
            e.starts_with("line 3:") && e.contains("not a wavelength"),
            "{e}"
        );
    }

    #[test]
    fn table_lookup_finds_the_right_interval_on_any_grid() {
        // The O(1) guess must give what bisection gives, on even and uneven grids.
        let even = Tabulated::new(
            (0..=100).map(|i| 360.0 + 4.7 * i as f32).collect(),
            (0..=100).map(|i| (i * i) as f32).collect(),
            false,
        );
        let uneven = Tabulated::new(
            vec![380.0, 381.0, 500.0, 501.5, 700.0, 829.0],
            vec![1.0, 5.0, 2.0, 8.0, 0.5, 3.0],
            true,
        );
        for t in [&even, &uneven] {
            for k in 0..=9400 {
                let l = 355.0 + k as f32 * 0.05;
                let (lo, hi) = (t.lambda[0], *t.lambda.last().unwrap());
                if l <= lo || l >= hi {
                    continue;
                }
                let i = t.lambda.partition_point(|&x| x <= l) - 1;
                let u = (l - t.lambda[i]) / (t.lambda[i + 1] - t.lambda[i]);
                let expect = t.value[i] * (1.0 - u) + t.value[i + 1] * u;
                assert_eq!(t.at(l), expect, "at {l}");
            }
        }
    }

    #[test]
    fn dense_spectra_interpolate_the_1nm_samples() {
        let d = DenseSpectrum::from_fn(|l| 2.0 * l);
        assert!((d.at(500.25) - 1000.5).abs() < 1e-3);
        assert_eq!(d.at(100.0), 720.0);
        assert_eq!(d.at(900.0), 1660.0);
    }
}
