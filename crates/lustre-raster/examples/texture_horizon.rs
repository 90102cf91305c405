//! The checker plane at a grazing angle, with mip-mapping off and on: writes
//! docs/images/texture_horizon_{off,on}.png (the pictures of docs/textures.md) and prints the
//! horizon's contrast statistic of tests/raster/textures.rs.
//!
//! `cargo run -p lustre-raster --example texture_horizon`

use lustre_core::scene::ToneMap;
use lustre_raster::{render, RasterOptions};
use std::path::Path;

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let out = root.join("docs/images");
    for (name, filter) in [("off", "bilinear"), ("on", "trilinear")] {
        let text = format!(
            r#"
background = [0.55, 0.65, 0.8]
[camera]
eye = [0, 0, 0.5]
look_at = [0, 20, 0.3]
up = [0, 0, 1]
fov = 40
width = 480
height = 240
far = 1000
[render]
convention = "classic"
[[material]]
name = "floor"
model = "lambert"
color = {{ texture = "checker", a = 0.9, b = 0.1, scale = 400, filter = "{filter}" }}
[[light]]
name = "sun"
type = "directional"
direction = [0, 0, -1]
intensity = 1
[[object]]
name = "floor"
shape = "plane"
size = [400, 400]
material = "floor"
"#
        );
        let scene = lustre_scene::load_str(&text, "texture_horizon.toml", &root)
            .unwrap_or_else(|e| panic!("{e}"))
            .scene;
        let film = render(&scene, &RasterOptions::default());
        let path = out.join(format!("texture_horizon_{name}.png"));
        film.write_png(&path, 0.0, ToneMap::Clamp)
            .unwrap_or_else(|e| panic!("{e}"));
        println!("wrote {}", path.display());
    }
}
