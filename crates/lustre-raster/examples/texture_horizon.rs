//! The checker plane at a grazing angle, with mip-mapping off and on: writes
//! docs/images/texture_horizon_{off,on}.png (the pictures of docs/textures.md) from the scene
//! of tests/raster/textures.rs (`lustre_testkit::scenes::checker_horizon`), larger and under
//! a sky.
//!
//! `cargo run -p lustre-raster --example texture_horizon`

use lustre_core::scene::ToneMap;
use lustre_raster::{render, RasterOptions};
use std::path::Path;

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let out = root.join("docs/images");
    for (name, filter) in [("off", "bilinear"), ("on", "trilinear")] {
        let color = format!(
            r#"{{ texture = "checker", a = 0.9, b = 0.1, scale = 400, filter = "{filter}" }}"#
        );
        let text = lustre_testkit::scenes::checker_horizon(&color, [0.55, 0.65, 0.8], 480, 240);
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
