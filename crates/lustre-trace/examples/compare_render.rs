//! Render a scene file (Lustre TOML, glTF or Mitsuba 3 XML) with the tracer, overriding its
//! sampling settings from the command line, and write linear EXR: the Lustre side of
//! `compare/mitsuba_compare.py`.
//!
//! `cargo run --release -p lustre-trace --example compare_render -- SCENE OUT.exr
//! [--spp N] [--seed S] [--integrator direct|path] [--max-depth N]`
//!
//! Prints `build S s (CPU C s)` (the BVH build), `trace S s (CPU C s)` (the rendering with
//! that BVH), `render S s` (the two together, not the scene load or the EXR write) and the
//! image's mean RGB. CPU times are the process's, all threads (Linux; absent elsewhere). Every option it does not name is the scene's, so
//! a sampler or filter chosen in the scene file carries through.

use lustre_trace::accel::Accel;
use lustre_trace::{render_with_accel, Integrator, TraceOptions};

/// The process's user and system CPU time so far, all threads: fields 14 and 15 of
/// /proc/self/stat, in clock ticks of 1/100 s (Linux's USER_HZ).
fn process_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // The command name (field 2) is in parentheses and may hold spaces: count from after it.
    let rest = &stat[stat.rfind(')')? + 1..];
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| fields.get(i)?.parse::<f64>().ok();
    // After the name, field 3 (state) is index 0, so fields 14 and 15 are 11 and 12.
    Some((ticks(11)? + ticks(12)?) / 100.0)
}

/// " (CPU S s)" for the CPU time between two readings, or nothing without them.
fn cpu_note(from: Option<f64>, to: Option<f64>) -> String {
    match (from, to) {
        (Some(a), Some(b)) => format!(" (CPU {:.2} s)", b - a),
        _ => String::new(),
    }
}

fn fail(message: &str) -> ! {
    eprintln!("compare_render: {message}");
    std::process::exit(2);
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 2 {
        fail("usage: compare_render SCENE OUT.exr [--spp N] [--seed S] [--integrator direct|path] [--max-depth N]");
    }
    let loaded = lustre_scene::load_file(std::path::Path::new(&args[0]))
        .unwrap_or_else(|e| fail(&e.to_string()));
    let scene = loaded.scene;
    let mut opts = TraceOptions::from_scene(&scene);
    let mut rest = args[2..].iter();
    while let Some(flag) = rest.next() {
        let value = rest
            .next()
            .unwrap_or_else(|| fail(&format!("{flag} needs a value")));
        let number = || -> u64 {
            value
                .parse()
                .unwrap_or_else(|_| fail(&format!("{flag}: not a whole number: {value:?}")))
        };
        match flag.as_str() {
            "--spp" => opts.spp = number() as u32,
            "--seed" => opts.seed = number(),
            "--max-depth" => opts.max_depth = number() as u32,
            "--integrator" => {
                opts.integrator = match value.as_str() {
                    "direct" => Integrator::Direct,
                    "path" => Integrator::Path,
                    _ => fail(&format!("--integrator: direct or path, not {value:?}")),
                }
            }
            _ => fail(&format!("unknown option {flag:?}")),
        }
    }
    let cpu_start = process_cpu_seconds();
    let t = std::time::Instant::now();
    let accel = Accel::new(&scene);
    let build = t.elapsed().as_secs_f64();
    let cpu_built = process_cpu_seconds();
    let film = render_with_accel(&scene, &accel, &opts);
    let secs = t.elapsed().as_secs_f64();
    let cpu_done = process_cpu_seconds();
    println!("build {build:.4} s{}", cpu_note(cpu_start, cpu_built));
    println!(
        "trace {:.4} s{}",
        secs - build,
        cpu_note(cpu_built, cpu_done)
    );
    println!(
        "render {secs:.4} s on {} threads, {:?} {} spp seed {}",
        rayon::current_num_threads(),
        opts.integrator,
        opts.spp,
        opts.seed
    );
    let mean: [f64; 3] = std::array::from_fn(|c| {
        film.pixels.iter().map(|p| p[c] as f64).sum::<f64>() / film.pixels.len() as f64
    });
    println!("mean rgb {:.6} {:.6} {:.6}", mean[0], mean[1], mean[2]);
    if let Err(e) = film.write(
        std::path::Path::new(&args[1]),
        0.0,
        lustre_core::scene::ToneMap::Clamp,
    ) {
        fail(&e.to_string());
    }
}
