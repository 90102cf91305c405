//! Spectral mode in the rasterizer with light spectra from scene files.

use lustre_core::film::Film;
use lustre_raster::{render, RasterOptions};
use std::path::Path;

/// Two coloured spheres and a grey floor under a point light of the given colour, in spectral
/// mode (the raster renderer's fixed 32 wavelengths).
fn scene(light_color: &str) -> String {
    format!(
        r#"
[camera]
eye = [0, 1.5, 5]
look_at = [0, 0.5, 0]
width = 64
height = 48

[render]
color_mode = "spectral"
convention = "radiometric"

[[material]]
name = "orange"
model = "lambert"
color = [0.8, 0.4, 0.1]

[[material]]
name = "blue"
model = "blinn_phong"
color = [0.1, 0.3, 0.8]

[[material]]
name = "floor"
model = "lambert"
color = 0.5

[[light]]
type = "point"
position = [2, 4, 3]
intensity = 20
color = {light_color}

[[object]]
shape = "sphere"
material = "orange"
transform = [{{ translate = [-0.8, 0.6, 0] }}]

[[object]]
shape = "sphere"
material = "blue"
transform = [{{ translate = [0.8, 0.6, 0] }}]

[[object]]
shape = "plane"
size = 8
material = "floor"
"#
    )
}

fn raster(text: &str, dir: &Path) -> Film {
    let loaded = lustre_scene::load_str(text, "scene.toml", dir).unwrap_or_else(|e| panic!("{e}"));
    render(&loaded.scene, &RasterOptions::default())
}

#[test]
fn a_tabulated_d65_light_gives_the_rgb_white_image() {
    // A CSV of the CIE D65 table (5 nm, scaled by an arbitrary 0.01) as the light's spectrum:
    // normalised to unit luminance it is the very spectrum RGB white becomes in spectral
    // mode, so the images agree to float rounding. Tolerance: 1e-4 relative per pixel.
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("raster_d65_light");
    std::fs::create_dir_all(&dir).unwrap();
    let mut csv = String::from("# CIE D65 x 0.01\nwavelength_nm,d65\n");
    for l in (300..=830).step_by(5) {
        csv.push_str(&format!(
            "{l},{}\n",
            0.01 * lustre_core::color::d65(l as f32)
        ));
    }
    std::fs::write(dir.join("d65.csv"), csv).unwrap();

    let white = raster(&scene("[1, 1, 1]"), &dir);
    let table = raster(&scene("{ file = \"d65.csv\" }"), &dir);
    let mut lit = 0;
    for (a, b) in white.pixels.iter().zip(&table.pixels) {
        for c in 0..3 {
            assert!(
                (a[c] - b[c]).abs() <= 1e-4 * a[c].max(1e-3),
                "RGB white {a:?} vs tabulated D65 {b:?}"
            );
        }
        lit += usize::from(a[0] > 0.01);
    }
    assert!(lit > 500, "the scene is lit");

    // And a warm light is not white: the same scene under illuminant A is redder.
    let warm = raster(&scene("{ illuminant = \"A\" }"), &dir);
    let sum = |f: &Film, c: usize| f.pixels.iter().map(|p| p[c] as f64).sum::<f64>();
    assert!(sum(&warm, 0) / sum(&warm, 2) > 1.5 * sum(&white, 0) / sum(&white, 2));
}
