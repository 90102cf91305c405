//! Render the area-lit Cornell box and report the time per frame.
//!
//! `cargo run --release -p lustre-trace --example cornell -- [direct|path] [spp] [size] [out.exr|out.png]`
//! (defaults: direct, 64, 512). Path uses max_depth 8 (Mitsuba max_depth 9). The output
//! is what `compare/mitsuba_cornell.py` compares against Mitsuba 3.

#[path = "../benches/common/scenes.rs"]
mod scenes;

use lustre_trace::{render, Integrator};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let integrator = match args.get(1).map(String::as_str) {
        Some("path") => Integrator::Path,
        _ => Integrator::Direct,
    };
    let spp: u32 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(64);
    let size: u32 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(512);
    let scene = scenes::cornell_area(size, size);
    let opts = scenes::cornell_options(integrator, spp, 0);
    let t = Instant::now();
    let film = render(&scene, &opts);
    let secs = t.elapsed().as_secs_f64();
    let threads = rayon::current_num_threads();
    println!("lustre {integrator:?} {size}x{size} {spp} spp: {secs:.3} s on {threads} threads");
    let mean: [f64; 3] = std::array::from_fn(|c| {
        film.pixels.iter().map(|p| p[c] as f64).sum::<f64>() / film.pixels.len() as f64
    });
    println!("mean rgb {:.5} {:.5} {:.5}", mean[0], mean[1], mean[2]);
    if let Some(out) = args.get(4) {
        // By extension: .exr keeps the linear floats, .png is for looking at.
        film.write(
            std::path::Path::new(out),
            0.0,
            lustre_core::scene::ToneMap::Clamp,
        )
        .expect("write image");
    }
}
