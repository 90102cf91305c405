//! The error of an image against a reference, both linear EXR of the same size:
//!
//! ```sh
//! cargo run -p lustre-cli --example image_error -- test.exr reference.exr
//! ```
//!
//! Prints the mean relative error of the pixel means (|test - ref| / ref) and the relative
//! error of their sum, over the pixels whose reference mean lies in [0.01, 1] (lit surfaces
//! in display range: neither black nor an emitter seen directly), and how many pixels took
//! part. Used for the raster's area lights against the tracer's direct integrator
//! (docs/raster.md).

use lustre_core::film::Film;
use std::path::Path;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [test, reference] = args.as_slice() else {
        eprintln!("usage: image_error TEST.exr REFERENCE.exr");
        std::process::exit(2);
    };
    let read = |p: &str| {
        Film::read_exr(Path::new(p)).unwrap_or_else(|e| {
            eprintln!("{p}: {e}");
            std::process::exit(1)
        })
    };
    let (t, r) = (read(test), read(reference));
    if (t.width, t.height) != (r.width, r.height) {
        eprintln!("the images differ in size");
        std::process::exit(1);
    }
    let mean = |p: &[f32; 3]| (p[0] as f64 + p[1] as f64 + p[2] as f64) / 3.0;
    let (mut sum, mut count) = (0.0f64, 0usize);
    let (mut total_t, mut total_r) = (0.0f64, 0.0f64);
    for (a, b) in t.pixels.iter().zip(&r.pixels) {
        let (a, b) = (mean(a), mean(b));
        if (0.01..=1.0).contains(&b) {
            total_t += a;
            total_r += b;
            sum += (a - b).abs() / b;
            count += 1;
        }
    }
    println!(
        "mean relative error {:.4}, error of the mean {:+.4}, over {count} of {} pixels",
        sum / count.max(1) as f64,
        total_t / total_r - 1.0,
        r.pixels.len()
    );
}
