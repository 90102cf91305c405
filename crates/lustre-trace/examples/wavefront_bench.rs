//! Time the two path schedules, batch and wavefront, on the same scenes in the same run,
//! round-robin, and check that they give the same image bit for bit.
//!
//! `cargo run --release -p lustre-trace --example wavefront_bench -- [--spp N]
//! [--size W] [--rounds R] [--waves A,B,..] SCENE...`
//!
//! Each scene is rendered with the path integrator at its own aspect ratio scaled to width
//! W (default 256), N samples per pixel (default 16), R rounds (default 3) of batch then
//! wavefront at each wave size (default [`WAVE`]), odd rounds in reverse order. Prints per
//! scene and schedule the median wall time and the median process CPU time per camera
//! sample (user + system, from /proc/self/stat; Linux only, else 0).

use lustre_trace::wavefront::{Schedule, WAVE};
use lustre_trace::{render_window_scheduled, Integrator, TraceOptions};

fn fail(message: &str) -> ! {
    eprintln!("wavefront_bench: {message}");
    std::process::exit(2);
}

/// Process CPU seconds (user + system), or 0 where /proc is missing.
fn cpu_seconds() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return 0.0;
    };
    // Fields after the command name's closing parenthesis: utime is the 12th, stime the 13th.
    let Some(rest) = stat.rsplit(')').next() else {
        return 0.0;
    };
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    // The kernel's USER_HZ is 100 on every Linux this runs on.
    (ticks(11) + ticks(12)) / 100.0
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let mut spp = 16u32;
    let mut size = 256u32;
    let mut rounds = 3usize;
    let mut waves = vec![WAVE];
    let mut files = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut number = |name: &str| -> u64 {
            args.next()
                .and_then(|v| v.parse().ok())
                .unwrap_or_else(|| fail(&format!("{name} needs a whole number")))
        };
        match a.as_str() {
            "--spp" => spp = number("--spp").max(1) as u32,
            "--size" => size = number("--size").max(1) as u32,
            "--rounds" => rounds = number("--rounds").max(1) as usize,
            "--waves" => {
                waves = args
                    .next()
                    .map(|v| v.split(',').filter_map(|w| w.parse().ok()).collect())
                    .filter(|w: &Vec<usize>| !w.is_empty())
                    .unwrap_or_else(|| fail("--waves needs sizes, e.g. 256,1024"))
            }
            _ => files.push(a),
        }
    }
    if files.is_empty() {
        fail("usage: wavefront_bench [--spp N] [--size W] [--rounds R] SCENE.toml...");
    }
    println!(
        "{} threads, {spp} spp, width {size}, {rounds} rounds, waves {waves:?}",
        rayon::current_num_threads()
    );
    for file in &files {
        let mut scene = lustre_scene::load_file(std::path::Path::new(file))
            .unwrap_or_else(|e| fail(&e.to_string()))
            .scene;
        let aspect = scene.camera.height as f64 / scene.camera.width as f64;
        scene.camera.width = size;
        scene.camera.height = ((size as f64 * aspect).round() as u32).max(1);
        let mut opts = TraceOptions::from_scene(&scene);
        opts.integrator = Integrator::Path;
        opts.spp = spp;
        let samples = (scene.camera.width * scene.camera.height * spp) as f64;
        let mut schedules = vec![Schedule::Batch];
        schedules.extend(waves.iter().map(|&wave| Schedule::Wavefront { wave }));
        let mut wall = vec![Vec::new(); schedules.len()];
        let mut cpu = vec![Vec::new(); schedules.len()];
        let mut images: Vec<Option<Vec<[u32; 3]>>> = vec![None; schedules.len()];
        for round in 0..rounds {
            // Odd rounds run the schedules in reverse, so none always runs first.
            let mut turn: Vec<usize> = (0..schedules.len()).collect();
            if round % 2 == 1 {
                turn.reverse();
            }
            for k in turn {
                let schedule = schedules[k];
                let (c0, t0) = (cpu_seconds(), std::time::Instant::now());
                let (film, _) = render_window_scheduled(&scene, &opts, schedule);
                wall[k].push(t0.elapsed().as_secs_f64());
                cpu[k].push(cpu_seconds() - c0);
                images[k] = Some(film.pixels.iter().map(|p| p.map(f32::to_bits)).collect());
            }
        }
        let (batch_wall, batch_cpu) = (median(&mut wall[0]), median(&mut cpu[0]));
        for (k, schedule) in schedules.iter().enumerate() {
            let (w, c) = (median(&mut wall[k]), median(&mut cpu[k]));
            let name = match schedule {
                Schedule::Batch => "batch".to_string(),
                Schedule::Wavefront { wave } => format!("wave {wave}"),
            };
            println!(
                "{file}: {name:10} wall {w:.3} s, cpu {c:.3} s, cpu per sample {:.3} us, \
                 cpu / batch {:.3}, wall / batch {:.3}, image {}",
                c / samples * 1e6,
                c / batch_cpu,
                w / batch_wall,
                if images[k] == images[0] {
                    "= batch"
                } else {
                    "DIFFERS"
                }
            );
        }
    }
}
