//! The Rust side of the Python package's bit-for-bit test: f_r of one model on a list of
//! direction pairs, computed one pair at a time with the CLI's parameter parser.
//!
//! ```text
//! cargo run -p lustre-render --example brdf_values -- MODEL DIRS.f32 OUT.f32 [NAME=VALUE ...]
//! ```
//!
//! DIRS.f32 holds N rows of six little-endian f32 (wi x, y, z, wo x, y, z); OUT.f32 receives
//! N rows of three (f_r in RGB, 1/sr). With `LUSTRE_TIME=1` in the environment the
//! evaluation loop's rate (one thread) is printed to stderr, for docs/bench-log.md.

use lustre_core::brdf::EvalContext;
use lustre_core::math::Vec3;
use std::process::ExitCode;

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [model, input, output, assignments @ ..] = &args[..] else {
        return Err("usage: brdf_values MODEL DIRS.f32 OUT.f32 [NAME=VALUE ...]".into());
    };
    let info = lustre_analysis::find_model(model).map_err(|e| e.to_string())?;
    let assignments: Vec<&str> = assignments.iter().map(String::as_str).collect();
    let params = lustre_analysis::parse_params(info, &assignments).map_err(|e| e.to_string())?;
    let brdf = info.instantiate(&params).map_err(|e| e.to_string())?.brdf;
    let bytes = std::fs::read(input).map_err(|e| format!("{input}: {e}"))?;
    if bytes.len() % 24 != 0 {
        return Err(format!("{input}: not a whole number of 6-float rows"));
    }
    let floats: Vec<f32> = bytes
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect();
    let mut out = Vec::with_capacity(floats.len() / 2 * 4);
    let start = std::time::Instant::now();
    for row in floats.chunks_exact(6) {
        let wi = Vec3::new(row[0], row[1], row[2]);
        let wo = Vec3::new(row[3], row[4], row[5]);
        let f = brdf.eval(wo, wi, &EvalContext::RGB);
        for c in 0..3 {
            out.extend_from_slice(&f.0[c].to_le_bytes());
        }
    }
    if std::env::var_os("LUSTRE_TIME").is_some() {
        let n = floats.len() / 6;
        let s = start.elapsed().as_secs_f64();
        eprintln!(
            "{n} evaluations in {s:.4} s: {:.3e} per second",
            n as f64 / s
        );
    }
    std::fs::write(output, out).map_err(|e| format!("{output}: {e}"))
}
