//! What reading an RGB colour costs in spectral mode: the table lookup at every evaluation
//! (the per-evaluation upsampling `color::upsample::reflectance` does) against the stored
//! coefficients of a `FittedRgb`, and what fitting a colour costs once, at load.
//!
//! `cargo run --release -p lustre-core --example fitted_colour_cost` prints nanoseconds per
//! call and the ratio, both measured in the same run.

use lustre_core::color::upsample;
use lustre_core::spectrum::{FittedRgb, Rgb, Spectrum, Wavelengths};
use std::hint::black_box;
use std::time::Instant;

fn main() {
    let colours: Vec<Rgb> = (0..64)
        .map(|i| {
            let f = |k: u32| ((i * 37 + k * 11) % 97) as f32 / 97.0;
            Rgb([f(1), f(2), f(3)])
        })
        .collect();
    let fitted: Vec<FittedRgb> = colours.iter().map(|c| FittedRgb::new(*c)).collect();
    let lambdas: Vec<Wavelengths> = (0..32)
        .map(|i| {
            let l = 360.0 + i as f32 * 14.6;
            Wavelengths([l, l + 117.5, l + 235.0, (l + 352.5).min(829.0)])
        })
        .collect();
    let rounds = 2000;
    let calls = (rounds * colours.len() * lambdas.len()) as f64;
    let time = |f: &dyn Fn(usize, &Wavelengths) -> Spectrum| {
        let start = Instant::now();
        let mut acc = Spectrum::ZERO;
        for _ in 0..rounds {
            for (i, _) in colours.iter().enumerate() {
                for w in &lambdas {
                    acc += f(black_box(i), black_box(w));
                }
            }
        }
        black_box(acc);
        start.elapsed().as_secs_f64() * 1e9 / calls
    };
    let lookup = time(&|i, w| upsample::reflectance(colours[i], w));
    let stored = time(&|i, w| fitted[i].reflectance_at(w));
    let start = Instant::now();
    let fits = 200_000;
    for k in 0..fits {
        black_box(FittedRgb::new(black_box(colours[k % colours.len()])));
    }
    let fit = start.elapsed().as_secs_f64() * 1e9 / fits as f64;
    println!("reflectance at 4 wavelengths, table lookup each call: {lookup:.1} ns");
    println!("reflectance at 4 wavelengths, stored coefficients:    {stored:.1} ns");
    println!("ratio lookup / stored: {:.2}", lookup / stored);
    println!("fitting one colour at load (reflectance and light): {fit:.1} ns");
}
