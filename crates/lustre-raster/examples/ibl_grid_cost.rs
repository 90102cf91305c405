//! The cost of image-based lighting on the benchmark's sphere grid: the grid's frame
//! (1920 x 1080, 100 Phong spheres, one point light) rendered as it is and with the studio
//! added, the two alternating, `runs` pairs:
//! `cargo run --release -p lustre-raster --example ibl_grid_cost -- [runs] [plain|studio]`.
//!
//! Each pair's ratio is printed as wall time and as the CPU time of all threads (Linux's
//! schedstat: the time each thread ran, not the time it waited for a core, so a machine
//! loaded by other work inflates it far less), then the medians. The first render with the
//! studio also builds its tables (once per map, kept for later frames); it is reported
//! apart. With `plain` or `studio` only that frame is rendered, `runs` times (for a
//! profiler). An argument ending in `.png` writes the first studio frame there (clamped,
//! the picture of docs/raster.md's speed figures).

#[path = "../benches/grid_scene.rs"]
mod grid_scene;

use lustre_core::scene::{Scene, ShadingMode};
use lustre_testkit::timing::{measure, median};

/// One frame's wall and CPU time, in ms.
fn frame(scene: &Scene) -> (f64, f64) {
    frame_film(scene).0
}

/// As [`frame`], with the film.
fn frame_film(scene: &Scene) -> ((f64, f64), lustre_core::film::Film) {
    measure(|| lustre_raster::render(scene, &Default::default()))
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let runs: usize = args.iter().find_map(|a| a.parse().ok()).unwrap_or(5).max(1);
    let plain = grid_scene::sphere_grid(10, ShadingMode::Phong);
    let mut lit = plain.clone();
    lit.environment = lustre_core::environment::named("studio");
    let (first, film) = frame_film(&lit);
    if let Some(path) = args.iter().find(|a| a.ends_with(".png")) {
        let tonemap = lustre_core::scene::ToneMap::Clamp;
        if let Err(e) = film.write(std::path::Path::new(path), 0.0, tonemap) {
            eprintln!("{e}");
            std::process::exit(1);
        }
    }
    println!(
        "first studio frame (tables built): {:.1} ms wall, {:.1} ms CPU",
        first.0, first.1
    );
    if let Some(only) = args.iter().find(|a| *a == "plain" || *a == "studio") {
        let scene = if only == "plain" { &plain } else { &lit };
        for _ in 0..runs {
            let (wall, cpu) = frame(scene);
            println!("{only}: {wall:.1} ms wall, {cpu:.1} ms CPU");
        }
        return;
    }
    let mut ratios = (Vec::new(), Vec::new());
    frame(&plain); // warm-up
    for _ in 0..runs {
        let a = frame(&plain);
        let b = frame(&lit);
        println!(
            "point light {:.1} ms wall, {:.1} ms CPU; studio {:.1} ms wall, {:.1} ms CPU; ratio {:.2} wall, {:.2} CPU",
            a.0,
            a.1,
            b.0,
            b.1,
            b.0 / a.0,
            b.1 / a.1
        );
        ratios.0.push(b.0 / a.0);
        ratios.1.push(b.1 / a.1);
    }
    println!(
        "median ratio: {:.2} wall, {:.2} CPU",
        median(ratios.0),
        median(ratios.1)
    );
}
