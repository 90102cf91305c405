//! The cost of textures: the teapot with a constant Cook-Torrance material, then with its
//! colour, roughness and specular weight textured (a checker, a 512 x 512 image, a grid),
//! in the tracer (`direct`, 4 spp) and the rasterizer (Phong shading); and the mip-pyramid
//! build of a 4096 x 4096 image. Prints the median of several runs of each.
//!
//! `cargo run -p lustre-cli --example texture_cost`

use lustre_core::scene::Scene;
use lustre_core::texture::mip::MipMap;
use std::time::Instant;

fn scene(dir: &std::path::Path, params: &str, renderer: &str) -> Scene {
    let text = format!(
        r#"
background = [0.05, 0.05, 0.05]
[camera]
eye = [0.0, -8.5, 4.2]
look_at = [0.2, 0.0, 1.35]
up = [0.0, 0.0, 1.0]
fov = 40
width = 640
height = 480
[render]
renderer = "{renderer}"
spp = 4
convention = "radiometric"
[[material]]
name = "teapot"
model = "cook_torrance"
{params}
[[light]]
name = "key"
type = "point"
position = [-5.0, -8.0, 8.0]
intensity = 150
[[object]]
name = "teapot"
shape = "teapot"
level = 8
material = "teapot"
"#
    );
    lustre_scene::load_str(&text, "texture_cost.toml", dir)
        .unwrap_or_else(|e| panic!("{e}"))
        .scene
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn time(runs: usize, mut f: impl FnMut()) -> f64 {
    f(); // warm-up
    median(
        (0..runs)
            .map(|_| {
                let t = Instant::now();
                f();
                t.elapsed().as_secs_f64() * 1e3
            })
            .collect(),
    )
}

fn main() {
    let dir = std::env::temp_dir().join(format!("lustre-texture-cost-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    lustre_core::film::Film::new(512, 512, [0.3, 0.3, 0.3])
        .write_exr(&dir.join("rough.exr"))
        .unwrap();
    let constant = "color = [0.8, 0.4, 0.2]\nalpha = 0.3\nks = 0.5\nkd = 0.5";
    let textured = r#"color = { texture = "checker", a = [0.8, 0.4, 0.2], b = [0.2, 0.4, 0.8], scale = 4 }
alpha = { image = "rough.exr", scale = 2 }
ks = { texture = "grid", line = 0.2, fill = 0.5, scale = 8 }
kd = 0.5"#;
    for renderer in ["raster", "direct"] {
        let (a, b) = (
            scene(&dir, constant, renderer),
            scene(&dir, textured, renderer),
        );
        let runs = if renderer == "raster" { 7 } else { 3 };
        let frame = |s: &Scene| {
            if renderer == "raster" {
                let _ = lustre_raster::render(s, &lustre_raster::RasterOptions::default());
            } else {
                let _ = lustre_trace::render(s, &lustre_trace::TraceOptions::from_scene(s));
            }
        };
        let (ta, tb) = (time(runs, || frame(&a)), time(runs, || frame(&b)));
        println!(
            "{renderer}: constant {ta:.1} ms, textured {tb:.1} ms, ratio {:.2}",
            tb / ta
        );
    }
    let n = 4096;
    let t = time(3, || {
        let _ = MipMap::build(n, n, vec![[0.5, 0.25, 0.125]; n * n]);
    });
    println!("mip pyramid of {n} x {n}: {t:.0} ms (including the level-0 allocation)");
}
