//! Render the benchmark scene once and print the time, for `/usr/bin/time -v` (peak memory)
//! and quick timing:
//!
//! ```text
//! cargo run --release -p lustre-raster --example sphere_grid -- \
//!     [phong|gouraud|flat|fast-phong] [side] [runs] [out.png|-] [MODEL|-] [MSAA] [TARGET]
//! ```
//!
//! MODEL (a registry key, e.g. `cook_torrance`) replaces the Phong material by that model
//! with its default parameters and the radiometric convention (issue 3's frame benchmark).
//!
//! TARGET says what each timed frame renders into: `fresh` (the default) calls `render`,
//! which returns a new linear film each frame; `linear` and `srgb8` keep one
//! `RenderTarget` across the frames, of linear floats or of 8-bit sRGB RGBA (the bytes of
//! the linear film's PNG), and call `render_into`, whose frames skip the background tiles
//! the target already holds; `srgb8-rewrite` is `srgb8` with the target's pixels borrowed
//! mutably before each frame (`RenderTarget::rgba8_mut`, as a caller drawing over the image
//! would), so that every frame writes every pixel.

#[path = "../benches/grid_scene.rs"]
mod grid_scene;

use lustre_core::scene::ShadingMode;
use lustre_raster::{render, render_into, RasterOptions, RenderTarget, TargetFormat};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mode = args
        .get(1)
        .and_then(|s| ShadingMode::parse(s))
        .unwrap_or(ShadingMode::Phong);
    let side = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(10);
    let runs = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(1);
    let output = args.get(4).filter(|p| p.as_str() != "-");
    let mut scene = grid_scene::sphere_grid(side, mode);
    if let Some(n) = args.get(6).and_then(|s| s.parse().ok()) {
        scene.settings.msaa = n;
    }
    if let Some(key) = args.get(5).filter(|k| k.as_str() != "-") {
        let Some(info) = lustre_models::find(key) else {
            eprintln!("no model {key}");
            std::process::exit(1);
        };
        let built = info
            .instantiate(&Default::default())
            .expect("defaults are valid");
        scene.materials = vec![lustre_core::material::Material::single(
            key, key, built.brdf,
        )];
        scene.convention = lustre_core::shading::Convention::Radiometric;
        // 1 W/sr at 11.2 units would be dark: give the light a radiometric intensity.
        scene.lights[0].intensity = 120.0;
        scene.lights[0].falloff = lustre_core::light::Falloff::InverseSquare;
    }
    let target_kind = args.get(7).map_or("fresh", String::as_str);
    let mut target = match target_kind {
        "fresh" => None,
        "linear" => Some(RenderTarget::new(TargetFormat::Linear)),
        "srgb8" | "srgb8-rewrite" => Some(RenderTarget::new(TargetFormat::Srgb8 {
            exposure: 0.0,
            tonemap: lustre_core::scene::ToneMap::Clamp,
        })),
        other => {
            eprintln!("unknown target {other} (fresh, linear, srgb8 or srgb8-rewrite)");
            std::process::exit(1);
        }
    };
    for run in 0..runs {
        if target_kind == "srgb8-rewrite" {
            // The borrow drops the target's record of the background tiles it holds.
            target.as_mut().and_then(RenderTarget::rgba8_mut);
        }
        let start = Instant::now();
        let cpu_start = process_cpu_ms();
        let fresh = match &mut target {
            None => Some(render(&scene, &RasterOptions::default())),
            Some(target) => {
                render_into(&scene, &RasterOptions::default(), target);
                None
            }
        };
        let wall = start.elapsed().as_secs_f64() * 1e3;
        let cpu = process_cpu_ms().zip(cpu_start).map(|(b, a)| b - a);
        let film = fresh.as_ref().or_else(|| target.as_ref()?.film());
        // Counted after the last frame only: reading the image between frames would bring
        // it into the cache for the next frame's writes.
        let lit = match (film, target.as_ref().and_then(|t| t.rgba8())) {
            _ if run + 1 < runs => "-".to_string(),
            (Some(film), _) => film
                .pixels
                .iter()
                .filter(|p| p[0] > 0.0)
                .count()
                .to_string(),
            (None, Some(rgba)) => rgba.iter().filter(|p| p[0] > 0).count().to_string(),
            (None, None) => "-".to_string(),
        };
        println!(
            "{} x {} spheres, {}: {:.1} ms wall, {} CPU ({} triangles, {} covered pixels)",
            side,
            side,
            mode.name(),
            wall,
            cpu.map_or("?".to_string(), |c| format!("{c:.2} ms")),
            scene.triangle_count(),
            lit
        );
        if let Some(path) = output.filter(|_| run + 1 == runs) {
            let tonemap = lustre_core::scene::ToneMap::Clamp;
            let written = match film {
                Some(film) => film
                    .write(std::path::Path::new(path), 0.0, tonemap)
                    .map_err(|e| e.to_string()),
                None => write_rgba8_png(target.as_ref().expect("a target"), path),
            };
            if let Err(e) = written {
                eprintln!("{e}");
                std::process::exit(1);
            }
        }
    }
}

/// Write a display target's RGBA bytes as an RGB PNG (the bytes `Film::write_png` writes
/// for the linear image).
fn write_rgba8_png(target: &RenderTarget, path: &str) -> Result<(), String> {
    let rgb: Vec<u8> = target
        .rgba8()
        .expect("a display target")
        .iter()
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect();
    image::save_buffer(
        path,
        &rgb,
        target.width(),
        target.height(),
        image::ExtendedColorType::Rgb8,
    )
    .map_err(|e| format!("cannot write {path}: {e}"))
}

/// CPU time of the whole process (all its threads) in ms: the sum of each thread's time on
/// a CPU from /proc/self/task/*/schedstat (nanoseconds; Linux). On a shared machine this
/// says more than the wall time. The rayon pool's threads live as long as the process, so
/// no thread's time is lost between two readings.
fn process_cpu_ms() -> Option<f64> {
    let mut ns = 0u64;
    for task in std::fs::read_dir("/proc/self/task").ok()? {
        let stat = std::fs::read_to_string(task.ok()?.path().join("schedstat")).ok()?;
        ns += stat.split_whitespace().next()?.parse::<u64>().ok()?;
    }
    Some(ns as f64 * 1e-6)
}
