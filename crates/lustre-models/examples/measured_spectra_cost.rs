//! What a measured table costs in spectral mode: fitting every bin's spectrum once (time and
//! memory, for a full 90 x 90 x 180 MERL table), and one evaluation reading the stored bin
//! spectra against the per-evaluation upsampling of the interpolated triple (one lookup of
//! the coefficient table at every evaluation), with RGB mode for scale; and how far the
//! two spectral readings differ.
//!
//! `cargo run --release -p lustre-models --example measured_spectra_cost -- [rounds]`
//!
//! Times are the thread's CPU time (`/proc/thread-self/schedstat`, so other processes on a
//! shared machine do not count), the variants alternated within each round; the medians
//! over the rounds are printed.

use lustre_core::brdf::{ParamSet, ParamValue};
use lustre_core::color::rgb_table::lookups_on_this_thread;
use lustre_core::color::upsample;
use lustre_core::sampling::{cosine_hemisphere, Rng};
use lustre_core::spectrum::{Rgb, Spectrum, Wavelengths};
use lustre_models::measured::{to_f64, BinSpectrum, Bins, MeasuredBrdf, MERL_DIMS};
use std::hint::black_box;

/// The thread's CPU time in ns.
fn cpu_ns() -> u64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse().ok())
        .expect("/proc/thread-self/schedstat")
}

/// One evaluation variant: f_r at four wavelengths for a direction pair (wi, wo).
type Eval<'a> = &'a dyn Fn([f64; 3], [f64; 3], &Wavelengths) -> Spectrum;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The per-evaluation upsampling of one interpolated triple: its hue (over its largest
/// channel) looked up in the coefficient table, times that channel.
fn upsampled_triple(v: [f64; 3], lambdas: &Wavelengths) -> Spectrum {
    let c = Rgb(v.map(|x| {
        if x.is_finite() {
            x.max(0.0) as f32
        } else {
            0.0
        }
    }));
    // f32::max passes over NaN, so the peak is a number >= 0.
    let peak = c.0.iter().copied().fold(0.0f32, f32::max);
    if peak <= 0.0 {
        return Spectrum::ZERO;
    }
    upsample::reflectance(Rgb(c.0.map(|x| x / peak)), lambdas) * peak
}

fn main() {
    let rounds: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(5);
    let params = ParamSet::new()
        .with("fresnel", ParamValue::Text("schlick".into()))
        .with("f0", ParamValue::Color([0.95, 0.64, 0.3]))
        .with("color", ParamValue::Color([0.2, 0.5, 0.7]))
        .with("alpha", ParamValue::Float(0.3));
    let cook = lustre_models::find("cook_torrance")
        .unwrap()
        .instantiate(&params)
        .unwrap()
        .brdf;
    let table = MeasuredBrdf::from_brdf(cook.as_ref(), MERL_DIMS);
    let cells: usize = table.dims.iter().product();

    // Fitting: a fresh copy of the table each round (the fit is made once per table).
    let mut fit_ms = Vec::new();
    let mut fit_reads = 0;
    for _ in 0..rounds {
        let t = MeasuredBrdf::new(table.dims, table.values.clone());
        let (c0, r0) = (cpu_ns(), lookups_on_this_thread());
        black_box(t.bin_spectra());
        fit_ms.push((cpu_ns() - c0) as f64 * 1e-6);
        fit_reads = lookups_on_this_thread() - r0;
    }
    let values_mb = (table.values.len() * std::mem::size_of::<f64>()) as f64 / 1e6;
    let spectra_mb = (cells * std::mem::size_of::<BinSpectrum>()) as f64 / 1e6;
    println!(
        "MERL {} x {} x {} = {cells} cells: fit {:.1} ms CPU (median of {rounds}), {fit_reads} \
         table reads; bin spectra {spectra_mb:.1} MB ({} bytes a cell) beside the table's \
         {values_mb:.1} MB of values",
        MERL_DIMS[0],
        MERL_DIMS[1],
        MERL_DIMS[2],
        median(fit_ms),
        std::mem::size_of::<BinSpectrum>(),
    );

    let mut rng = Rng::new(2024, 7);
    let pairs: Vec<([f64; 3], [f64; 3])> = (0..4096)
        .map(|_| {
            (
                to_f64(cosine_hemisphere(rng.uniform2())),
                to_f64(cosine_hemisphere(rng.uniform2())),
            )
        })
        .collect();
    let lambdas: Vec<Wavelengths> = (0..8)
        .map(|i| {
            let l = 360.0 + i as f32 * 14.6;
            Wavelengths([l, l + 117.5, l + 235.0, (l + 352.5).min(829.0)])
        })
        .collect();
    let stored = table.bin_spectra();
    let evals = (pairs.len() * lambdas.len()) as f64;
    let time = |f: Eval| {
        let c0 = cpu_ns();
        let mut acc = Spectrum::ZERO;
        for w in &lambdas {
            for &(wi, wo) in &pairs {
                acc += f(black_box(wi), black_box(wo), w);
            }
        }
        black_box(acc);
        (cpu_ns() - c0) as f64 / evals
    };
    let names = [
        "RGB mode (the interpolated triple)",
        "spectral, the triple upsampled at each evaluation",
        "spectral, the stored bin spectra blended",
        "spectral, each bin fitted at each evaluation (reference)",
    ];
    let variants: [Eval; 4] = [
        &|wi, wo, _| {
            let v = table.eval_dirs(wi, wo);
            Spectrum::rgb(v[0] as f32, v[1] as f32, v[2] as f32)
        },
        &|wi, wo, w| upsampled_triple(table.eval_dirs(wi, wo), w),
        &|wi, wo, w| table.eval_spectral_with(wi, wo, w, Bins::Stored(stored)),
        &|wi, wo, w| table.eval_spectral_with(wi, wo, w, Bins::Fresh),
    ];
    let mut ns = vec![Vec::new(); variants.len()];
    for _ in 0..rounds {
        for (k, f) in variants.iter().enumerate() {
            ns[k].push(time(*f));
        }
    }
    let med: Vec<f64> = ns.into_iter().map(median).collect();
    for (name, m) in names.iter().zip(&med) {
        println!("{name}: {m:.1} ns an evaluation");
    }
    println!(
        "stored blend / per-evaluation upsampling: {:.2}",
        med[2] / med[1]
    );

    // Values: the stored blend against the reference (bit for bit) and against the
    // upsampled interpolated triple (relative to the value, or to 0.05 sr^-1 where darker).
    let (mut same, mut worst, mut sum, mut n) = (0usize, 0f64, 0f64, 0usize);
    for w in &lambdas {
        for &(wi, wo) in &pairs {
            let a = table.eval_spectral_with(wi, wo, w, Bins::Stored(stored));
            same += (a.0.map(f32::to_bits)
                == table
                    .eval_spectral_with(wi, wo, w, Bins::Fresh)
                    .0
                    .map(f32::to_bits)) as usize;
            let b = upsampled_triple(table.eval_dirs(wi, wo), w);
            for l in 0..4 {
                let d = (a[l] - b[l]).abs() as f64 / (b[l].abs() as f64).max(0.05);
                worst = worst.max(d);
                sum += d;
                n += 1;
            }
        }
    }
    println!(
        "stored blend = per-evaluation fits bit for bit at {same} of {} evaluations",
        pairs.len() * lambdas.len()
    );
    println!(
        "stored blend vs upsampled interpolated triple: worst {worst:.2e}, mean {:.2e} \
         (relative, floor 0.05 sr^-1)",
        sum / n as f64
    );
}
