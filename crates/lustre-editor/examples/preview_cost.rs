//! What the server spends on one preview of the editor's timing test (the Cook-Torrance gold
//! sphere under the studio, 96 px as the first image after a change, 320 px as the refined
//! one), each case rendered 15 times with a new `alpha` every time (as a slider drag asks),
//! the cases alternating: prints the median and the minimum of each, the split-sum response
//! fit of the material alone (full and quick), and how far the quick first image is from
//! the same image with the full fit (8-bit sRGB levels over the sphere's pixels, each of
//! the 15 values of alpha). Then the table of docs/editor.md ("On the server"): each sample
//! shape and size under the studio and under the lights, 15 renders each with a new `alpha`
//! (or Phong `n`), the cases alternating.
//!
//!   cargo run -p lustre-editor --example preview_cost

use lustre_core::brdf::EvalContext;
use lustre_core::ibl::split_sum::{Quadrature, Response};
use lustre_editor::render::{render, PreviewRequest, Stage};
use serde_json::json;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

fn stats(mut ms: Vec<f64>) -> String {
    ms.sort_by(f64::total_cmp);
    format!("median {:.1} ms, minimum {:.1} ms", ms[ms.len() / 2], ms[0])
}

fn main() -> anyhow::Result<()> {
    let scenes = lustre_editor::scenes::Scenes::new(None)?;
    let request = |size: u32, environment: &str, quick: bool, alpha: f64| {
        let v = json!({
            "model": "cook_torrance",
            "params": {"alpha": alpha, "kd": 0, "ks": 1, "f0": [1.0, 0.76, 0.33]},
            "size": size,
            "environment": environment,
            "quick": quick,
        });
        let req: PreviewRequest = serde_json::from_value(v)?;
        req.resolve(&scenes)
            .map_err(|e| anyhow::anyhow!("{}", e.message))
    };
    let cancel = AtomicBool::new(false);
    let draw = |(stage, material): (Stage, _)| -> anyhow::Result<lustre_core::film::Film> {
        render(&stage, material, &cancel).map_err(|e| anyhow::anyhow!("{e}"))
    };
    // The environments' maps and tables are made once per process, before the first image.
    draw(request(96, "studio", false, 0.2)?)?;
    let cases = [
        (96, "studio", true),
        (96, "studio", false),
        (96, "lights", false),
        (320, "studio", false),
        (320, "lights", false),
    ];
    let mut times = vec![Vec::new(); cases.len() + 2];
    let (mut diff_sum, mut diff_count, mut diff_max) = (0.0f64, 0u64, 0u8);
    for i in 0..15 {
        let alpha = 0.1 + 0.02 * i as f64;
        let mut first = Vec::new();
        for (k, (size, env, quick)) in cases.into_iter().enumerate() {
            let job = request(size, env, quick, alpha)?;
            let t = Instant::now();
            let film = draw(job)?;
            times[k].push(t.elapsed().as_secs_f64() * 1e3);
            if size == 96 && env == "studio" {
                first.push(film.to_srgb8(0.0, lustre_core::scene::ToneMap::Clamp));
            }
        }
        // The sphere's pixels: those not black in the full-fit image (the background is black).
        for (q, f) in first[0].chunks(3).zip(first[1].chunks(3)) {
            if f.iter().all(|&v| v == 0) {
                continue;
            }
            for (a, b) in q.iter().zip(f) {
                let d = a.abs_diff(*b);
                diff_sum += d as f64;
                diff_count += 1;
                diff_max = diff_max.max(d);
            }
        }
        let (_, material) = request(96, "studio", false, alpha)?;
        for (k, q) in [Quadrature::Full, Quadrature::Preview]
            .into_iter()
            .enumerate()
        {
            let t = Instant::now();
            std::hint::black_box(Response::of_material_with(
                &material,
                &[EvalContext::RGB],
                q,
            ));
            times[cases.len() + k].push(t.elapsed().as_secs_f64() * 1e3);
        }
    }
    let names = [
        "96 px, studio, quick fit (first image)",
        "96 px, studio, full fit",
        "96 px, lights",
        "320 px, studio (refined image)",
        "320 px, lights",
        "response fit, full",
        "response fit, quick",
    ];
    for (name, t) in names.iter().zip(times) {
        println!("{name}: {}", stats(t));
    }
    println!(
        "quick against full fit, 96 px: mean {:.3} levels, largest {diff_max} levels (8-bit sRGB)",
        diff_sum / diff_count.max(1) as f64
    );
    shape_table(&scenes, &draw)
}

/// The render time of each sample shape and size, under the studio and under the lights.
fn shape_table(
    scenes: &lustre_editor::scenes::Scenes,
    draw: &dyn Fn(
        (Stage, lustre_core::material::Material),
    ) -> anyhow::Result<lustre_core::film::Film>,
) -> anyhow::Result<()> {
    let goblet = json!({"scene": "goblet", "object": "goblet"});
    let cases = [
        ("Cook-Torrance sphere", "cook_torrance", json!("sphere"), 96),
        (
            "Cook-Torrance sphere",
            "cook_torrance",
            json!("sphere"),
            320,
        ),
        (
            "Cook-Torrance sphere",
            "cook_torrance",
            json!("sphere"),
            512,
        ),
        ("Phong sphere", "phong", json!("sphere"), 96),
        ("Phong sphere", "phong", json!("sphere"), 320),
        ("Cook-Torrance teapot", "cook_torrance", json!("teapot"), 96),
        (
            "Cook-Torrance teapot",
            "cook_torrance",
            json!("teapot"),
            320,
        ),
        (
            "Cook-Torrance goblet (scene mesh)",
            "cook_torrance",
            goblet,
            96,
        ),
    ];
    let environments = ["studio", "lights"];
    let request = |model: &str, shape: &serde_json::Value, size: u32, env: &str, i: usize| {
        let params = if model == "phong" {
            json!({"n": 10.0 + 4.0 * i as f64})
        } else {
            json!({"alpha": 0.1 + 0.02 * i as f64, "kd": 0, "ks": 1, "f0": [1.0, 0.76, 0.33]})
        };
        let v = json!({
            "model": model, "params": params, "shape": shape, "size": size, "environment": env,
        });
        let req: PreviewRequest = serde_json::from_value(v)?;
        req.resolve(scenes)
            .map_err(|e| anyhow::anyhow!("{}", e.message))
    };
    let mut times = vec![vec![Vec::new(); environments.len()]; cases.len()];
    for i in 0..15 {
        for (k, (_, model, shape, size)) in cases.iter().enumerate() {
            for (e, env) in environments.iter().enumerate() {
                let job = request(model, shape, *size, env, i)?;
                let t = Instant::now();
                std::hint::black_box(draw(job)?);
                times[k][e].push(t.elapsed().as_secs_f64() * 1e3);
            }
        }
    }
    println!("| preview | under the studio | under the lights |");
    println!("|---|---|---|");
    for ((name, _, _, size), t) in cases.iter().zip(times) {
        let [studio, lights] = [0, 1].map(|e| stats(t[e].clone()));
        println!("| {name}, {size} px | {studio} | {lights} |");
    }
    Ok(())
}
