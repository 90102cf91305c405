//! Efficiency of the samplers and pixel filters on the area-lit Cornell box: for each of
//! sobol/independent x importance/splat, the MSE against a converged reference (averaged
//! over seeds, the image's one-pixel border left out: there splatting normalises over the
//! part of the tent inside the image and the importance-sampled tent reaches outside it),
//! the render time, and the efficiency 1 / (MSE x time) relative to independent +
//! importance. The four are rendered round-robin, seed by seed, so a machine whose speed
//! drifts slows them alike.
//!
//! `cargo run --release -p lustre-trace --example filter_efficiency -- [direct|path] [spp]
//! [size] [reference spp] [seeds] [out folder]` (defaults: direct, 16, 128, 2048, 4). With an
//! out folder it writes each configuration's first image as PNG there, and the reference.

#[path = "../benches/common/scenes.rs"]
mod scenes;

use lustre_core::film::Film;
use lustre_core::scene::{PixelFilter, SamplerKind, Scene, ToneMap};
use lustre_trace::{render, Integrator};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (integrator, name) = match args.get(1).map(String::as_str) {
        Some("path") => (Integrator::Path, "path"),
        _ => (Integrator::Direct, "direct"),
    };
    let arg = |i: usize, default: u32| args.get(i).and_then(|s| s.parse().ok()).unwrap_or(default);
    let (spp, size, ref_spp, seeds) = (arg(2, 16), arg(3, 128), arg(4, 2048), arg(5, 4));
    let out = args.get(6).map(std::path::PathBuf::from);
    let base = scenes::cornell_area(size, size);
    let with = |sampler, filter| {
        let mut s: Scene = base.clone();
        s.settings.sampler = sampler;
        s.settings.pixel_filter = filter;
        s
    };
    let opts = |spp, seed| scenes::cornell_options(integrator, spp, seed);
    let t = Instant::now();
    let reference = render(
        &with(SamplerKind::Sobol, PixelFilter::Importance),
        &opts(ref_spp, 1_000_003),
    );
    println!(
        "{name} {size}x{size}: reference {ref_spp} spp (sobol, importance) in {:.1} s",
        t.elapsed().as_secs_f64()
    );
    if let Some(dir) = &out {
        std::fs::create_dir_all(dir).expect("out folder");
        let p = dir.join(format!("{name}_reference.png"));
        reference.write(&p, 0.0, ToneMap::Clamp).expect("write");
    }
    let configs = [
        (SamplerKind::Independent, PixelFilter::Importance),
        (SamplerKind::Independent, PixelFilter::Splat),
        (SamplerKind::Sobol, PixelFilter::Importance),
        (SamplerKind::Sobol, PixelFilter::Splat),
    ];
    let scenes: Vec<Scene> = configs.iter().map(|&(s, f)| with(s, f)).collect();
    let mut mse = [0.0f64; 4];
    let mut secs = [0.0f64; 4];
    for seed in 0..seeds as u64 {
        for (i, s) in scenes.iter().enumerate() {
            let t = Instant::now();
            let film = render(s, &opts(spp, seed));
            secs[i] += t.elapsed().as_secs_f64();
            mse[i] += interior_mse(&film, &reference) / seeds as f64;
            if let (0, Some(dir)) = (seed, &out) {
                let (k, f) = configs[i];
                let p = dir.join(format!("{name}_{}_{}_{spp}spp.png", k.name(), f.name()));
                film.write(&p, 0.0, ToneMap::Clamp).expect("write");
            }
        }
    }
    println!(
        "{:<12} {:<11} {:>12} {:>9} {:>11}",
        "sampler", "filter", "MSE", "time s", "efficiency"
    );
    let e0 = 1.0 / (mse[0] * secs[0]);
    for (i, (k, f)) in configs.iter().enumerate() {
        let e = 1.0 / (mse[i] * secs[i]) / e0;
        println!(
            "{:<12} {:<11} {:>12.4e} {:>9.2} {:>11.2}",
            k.name(),
            f.name(),
            mse[i],
            secs[i] / seeds as f64,
            e
        );
    }
}

/// Mean squared error over the three channels, the one-pixel border left out.
fn interior_mse(a: &Film, b: &Film) -> f64 {
    let mut sum = 0.0;
    let mut n = 0usize;
    for y in 1..a.height - 1 {
        for x in 1..a.width - 1 {
            let (p, q) = (a.get(x, y), b.get(x, y));
            for c in 0..3 {
                let d = p[c] as f64 - q[c] as f64;
                sum += d * d;
                n += 1;
            }
        }
    }
    sum / n as f64
}
