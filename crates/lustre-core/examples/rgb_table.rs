//! Make the RGB -> sigmoid coefficient table, or measure its error against the direct fit.
//!
//! ```text
//! cargo run --release -p lustre-core --example rgb_table -- write [res]
//! cargo run --release -p lustre-core --example rgb_table -- error [res]... [--grid n]
//! ```
//!
//! `write` fits the table (Jakob and Hanika 2019; `lustre_core::color::rgb_table`) and
//! writes `crates/lustre-core/data/colorimetry/rgb_sigmoid_table.bin`. `error` fits tables
//! of the given resolutions in memory (the embedded one when none is given) and compares
//! each with the direct Gauss-Newton fit over an n^3 grid of colours in [0, 1]^3 (greys
//! left out: both give the constant spectrum exactly): the largest and mean difference of
//! the two spectra over 360-830 nm at 1 nm, and of their linear sRGB under D65 (the
//! round trip through CIE XYZ), and each one's round-trip error against the colour asked
//! for.

use lustre_core::color::reflectance_to_srgb;
use lustre_core::color::rgb_table::{self, RgbTable, RESOLUTION};
use lustre_core::color::upsample::{fit_reflectance, SigmoidSpectrum};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("write") => write(args.get(1).map_or(RESOLUTION, |r| parse(r))),
        Some("error") => {
            let mut grid = 17;
            let mut resolutions = Vec::new();
            let mut it = args[1..].iter();
            while let Some(a) = it.next() {
                if a == "--grid" {
                    grid = it.next().map_or(17, |g| parse(g));
                } else {
                    resolutions.push(parse(a));
                }
            }
            error(&resolutions, grid);
        }
        _ => {
            eprintln!("usage: rgb_table write [res] | rgb_table error [res]... [--grid n]");
            std::process::exit(2);
        }
    }
}

fn parse(s: &str) -> usize {
    s.parse().unwrap_or_else(|_| {
        eprintln!("not a whole number: {s}");
        std::process::exit(2)
    })
}

fn write(res: usize) {
    let t = Instant::now();
    let table = RgbTable::generate(res);
    println!(
        "fitted the {res}^3 x 3 table in {:.2} s",
        t.elapsed().as_secs_f64()
    );
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/colorimetry/rgb_sigmoid_table.bin"
    );
    let bytes = table.to_bytes();
    std::fs::write(path, &bytes).unwrap_or_else(|e| {
        eprintln!("{path}: {e}");
        std::process::exit(1)
    });
    println!("wrote {path} ({} bytes)", bytes.len());
}

fn rgb_of(s: &SigmoidSpectrum) -> [f64; 3] {
    reflectance_to_srgb(|l| s.at(l) as f64)
}

fn error(resolutions: &[usize], grid: usize) {
    let step = 1.0 / (grid - 1) as f32;
    let colours: Vec<[f32; 3]> = (0..grid)
        .flat_map(|r| (0..grid).flat_map(move |g| (0..grid).map(move |b| [r, g, b])))
        .map(|c| c.map(|k| k as f32 * step))
        .filter(|c| !(c[0] == c[1] && c[1] == c[2]))
        .collect();
    let t = Instant::now();
    let fits: Vec<(SigmoidSpectrum, [f64; 3])> = colours
        .iter()
        .map(|c| {
            let s = fit_reflectance(*c);
            (s, rgb_of(&s))
        })
        .collect();
    println!(
        "{} colours on a {grid}^3 grid, direct fits in {:.2} s",
        colours.len(),
        t.elapsed().as_secs_f64()
    );
    let tables: Vec<(String, RgbTable)> = if resolutions.is_empty() {
        vec![("embedded".into(), rgb_table::table().clone())]
    } else {
        resolutions
            .iter()
            .map(|&r| {
                let t = Instant::now();
                let table = RgbTable::generate(r);
                println!("res {r}: fitted in {:.2} s", t.elapsed().as_secs_f64());
                (format!("res {r}"), table)
            })
            .collect()
    };
    for (name, table) in &tables {
        let (mut spec_max, mut spec_sum) = (0f64, 0f64);
        let (mut rgb_max, mut rgb_sum) = (0f64, 0f64);
        let (mut trip_max, mut fit_trip_max) = (0f64, 0f64);
        let mut worst = [0f32; 3];
        for (c, (fit, fit_rgb)) in colours.iter().zip(&fits) {
            let s = table.lookup(*c);
            let d = (360..=830)
                .map(|l| (s.at(l as f32) - fit.at(l as f32)).abs() as f64)
                .fold(0.0, f64::max);
            if d > spec_max {
                worst = *c;
            }
            spec_max = spec_max.max(d);
            spec_sum += d;
            let rgb = rgb_of(&s);
            let e = (0..3)
                .map(|k| (rgb[k] - fit_rgb[k]).abs())
                .fold(0.0, f64::max);
            rgb_max = rgb_max.max(e);
            rgb_sum += e;
            let trip = (0..3)
                .map(|k| (rgb[k] - c[k] as f64).abs())
                .fold(0.0, f64::max);
            trip_max = trip_max.max(trip);
            let fit_trip = (0..3)
                .map(|k| (fit_rgb[k] - c[k] as f64).abs())
                .fold(0.0, f64::max);
            fit_trip_max = fit_trip_max.max(fit_trip);
        }
        let n = colours.len() as f64;
        println!(
            "{name}: spectrum vs direct fit max {spec_max:.2e} mean {:.2e} (worst at {worst:?}); \
             linear sRGB vs direct fit max {rgb_max:.2e} mean {:.2e}; \
             round trip vs target: table {trip_max:.2e}, direct fit {fit_trip_max:.2e}",
            spec_sum / n,
            rgb_sum / n,
        );
    }
}
