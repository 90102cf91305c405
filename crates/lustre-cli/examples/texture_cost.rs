//! The cost of textures: the teapot with a constant Cook-Torrance material, then with its
//! colour, roughness and specular weight textured (a checker, a 512 x 512 image, a grid),
//! in the tracer (`direct`, 4 spp) and the rasterizer (Phong shading), once with a uniform
//! roughness image and once with one that differs at every texel; and the mip-pyramid
//! build of a 4096 x 4096 image; `studio` renders the raster's frames again lit by the
//! studio environment as well (the environment's diffuse term follows a textured colour
//! per point). Prints the median of several runs of each, as wall time and
//! as the CPU time of all threads (which a machine loaded by other work inflates less).
//!
//! `cargo run -p lustre-cli --example texture_cost [raster|direct|studio|mip]...` (no
//! argument: all four). With `TEXTURE_COST_WRITE=DIR` set, each raster scene's frame is also
//! written to `DIR/<renderer>_<constant|textured|varying>.exr` (to compare two builds'
//! bytes with `cmp`).

use lustre_core::scene::Scene;
use lustre_core::texture::mip::MipMap;
use lustre_testkit::timing::time;

fn scene(dir: &std::path::Path, params: &str, renderer: &str) -> Scene {
    // `studio`: the raster, with the studio environment added to the point light.
    let (renderer, environment) = match renderer {
        "studio" => ("raster", "[environment]\nname = \"studio\"\nscale = 0.5\n"),
        other => (other, ""),
    };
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
{environment}"#
    );
    lustre_scene::load_str(&text, "texture_cost.toml", dir)
        .unwrap_or_else(|e| panic!("{e}"))
        .scene
}

fn main() {
    let dir = std::env::temp_dir().join(format!("lustre-texture-cost-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    lustre_core::film::Film::new(512, 512, [0.3, 0.3, 0.3])
        .write_exr(&dir.join("rough.exr"))
        .unwrap();
    // A roughness that differs at every texel (a diagonal ramp with a fine ripple), so that
    // no two neighbouring shading points read the same value.
    let mut ramp = lustre_core::film::Film::new(512, 512, [0.0; 3]);
    for y in 0..512 {
        for x in 0..512 {
            let v =
                0.1 + 0.4 * (x + y) as f32 / 1022.0 + 0.02 * ((x * 7 + y * 13) % 17) as f32 / 17.0;
            ramp.set(x, y, [v; 3]);
        }
    }
    ramp.write_exr(&dir.join("ramp.exr")).unwrap();
    let constant = "color = [0.8, 0.4, 0.2]\nalpha = 0.3\nks = 0.5\nkd = 0.5";
    let textured = r#"color = { texture = "checker", a = [0.8, 0.4, 0.2], b = [0.2, 0.4, 0.8], scale = 4 }
alpha = { image = "rough.exr", scale = 2 }
ks = { texture = "grid", line = 0.2, fill = 0.5, scale = 8 }
kd = 0.5"#;
    let only: Vec<String> = std::env::args().skip(1).collect();
    let wanted = |what: &str| only.is_empty() || only.iter().any(|a| a == what);
    let varying = textured.replace("rough.exr", "ramp.exr");
    for renderer in ["raster", "direct", "studio"] {
        if !wanted(renderer) {
            continue;
        }
        let (a, b, c) = (
            scene(&dir, constant, renderer),
            scene(&dir, textured, renderer),
            scene(&dir, &varying, renderer),
        );
        let runs = if renderer == "direct" { 3 } else { 7 };
        let frame = |s: &Scene| {
            if renderer != "direct" {
                let _ = lustre_raster::render(s, &lustre_raster::RasterOptions::default());
            } else {
                let _ = lustre_trace::render(s, &lustre_trace::TraceOptions::from_scene(s));
            }
        };
        if let (Some(out), true) = (std::env::var_os("TEXTURE_COST_WRITE"), renderer != "direct") {
            let out = std::path::PathBuf::from(out);
            for (s, name) in [(&a, "constant"), (&b, "textured"), (&c, "varying")] {
                lustre_raster::render(s, &lustre_raster::RasterOptions::default())
                    .write_exr(&out.join(format!("{renderer}_{name}.exr")))
                    .unwrap();
            }
        }
        let (ta, tb, tc) = (
            time(runs, true, || frame(&a)),
            time(runs, true, || frame(&b)),
            time(runs, true, || frame(&c)),
        );
        println!(
            "{renderer}: wall: constant {:.1} ms, textured {:.1} ms (ratio {:.2}), varying \
             image {:.1} ms (ratio {:.2}); CPU: constant {:.1} ms, textured {:.1} ms (ratio \
             {:.2}), varying image {:.1} ms (ratio {:.2})",
            ta.0,
            tb.0,
            tb.0 / ta.0,
            tc.0,
            tc.0 / ta.0,
            ta.1,
            tb.1,
            tb.1 / ta.1,
            tc.1,
            tc.1 / ta.1
        );
    }
    if !wanted("mip") {
        return;
    }
    let n = 4096;
    let (t, c) = time(3, true, || {
        let _ = MipMap::build(n, n, vec![[0.5, 0.25, 0.125]; n * n]);
    });
    println!(
        "mip pyramid of {n} x {n}: wall {t:.0} ms, CPU {c:.0} ms (including the level-0 \
         allocation)"
    );
}
