//! Render a fixed set of raster frames to EXR files, or compare two such sets: how a change
//! to the pipeline is checked against the images it made before.
//!
//! ```text
//! cargo run --release -p lustre-raster --example frame_regression -- write DIR
//! cargo run --release -p lustre-raster --example frame_regression -- compare DIR_A DIR_B
//! ```
//!
//! The frames: the sphere grid (Phong, Gouraud, flat, 4x MSAA, with the studio), one sphere,
//! and the default scene (Phong, fast Phong). `compare` prints, per frame, the largest
//! difference of linear values, the pixels that differ at all and the pixels whose 8-bit
//! sRGB value differs.

#[path = "../benches/grid_scene.rs"]
mod grid_scene;

use lustre_core::film::Film;
use lustre_core::scene::{Scene, ShadingMode};
use std::path::Path;

fn frames() -> Vec<(&'static str, Scene)> {
    let mut msaa = grid_scene::sphere_grid(10, ShadingMode::Phong);
    msaa.settings.msaa = 4;
    let mut studio = grid_scene::sphere_grid(10, ShadingMode::Phong);
    studio.environment = lustre_core::environment::named("studio");
    let default = |mode| {
        let mut s = lustre_scene::default_scene().scene;
        s.settings.shading = mode;
        s
    };
    vec![
        (
            "grid_phong",
            grid_scene::sphere_grid(10, ShadingMode::Phong),
        ),
        (
            "grid_gouraud",
            grid_scene::sphere_grid(10, ShadingMode::Gouraud),
        ),
        ("grid_flat", grid_scene::sphere_grid(10, ShadingMode::Flat)),
        ("grid_msaa4", msaa),
        ("grid_studio", studio),
        (
            "sphere_phong",
            grid_scene::sphere_grid(1, ShadingMode::Phong),
        ),
        ("default_phong", default(ShadingMode::Phong)),
        ("default_fast_phong", default(ShadingMode::FastPhong)),
    ]
}

fn srgb8(v: f32) -> u8 {
    let c = v.clamp(0.0, 1.0);
    let e = if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    };
    (e * 255.0 + 0.5) as u8
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    match args.get(1).map(String::as_str) {
        Some("write") if args.len() == 3 => {
            let dir = Path::new(&args[2]);
            std::fs::create_dir_all(dir).expect("output folder");
            for (name, scene) in frames() {
                let film = lustre_raster::render(&scene, &Default::default());
                film.write_exr(&dir.join(format!("{name}.exr")))
                    .expect("write");
                println!("wrote {name}");
            }
        }
        Some("compare") if args.len() == 4 => {
            for (name, _) in frames() {
                let read = |d: &str| Film::read_exr(&Path::new(d).join(format!("{name}.exr")));
                let (Ok(a), Ok(b)) = (read(&args[2]), read(&args[3])) else {
                    println!("{name}: missing");
                    continue;
                };
                let (mut max, mut differ, mut differ8) = (0f32, 0usize, 0usize);
                for (p, q) in a.pixels.iter().zip(&b.pixels) {
                    let d = (0..3).map(|c| (p[c] - q[c]).abs()).fold(0f32, f32::max);
                    max = max.max(d);
                    differ += (d > 0.0) as usize;
                    differ8 += (0..3).any(|c| srgb8(p[c]) != srgb8(q[c])) as usize;
                }
                println!(
                    "{name}: max |difference| {max:.3e}, {differ} pixels differ, {differ8} in 8-bit sRGB (of {})",
                    a.pixels.len()
                );
            }
        }
        _ => {
            eprintln!("usage: frame_regression write DIR | compare DIR_A DIR_B");
            std::process::exit(2);
        }
    }
}
