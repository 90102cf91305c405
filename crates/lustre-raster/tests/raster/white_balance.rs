//! White balance of the raster's spectral mode: a grey scene under a white light renders the
//! same image in both colour modes, and coloured materials keep their colour.

use lustre_core::film::{encode_srgb8, Film};
use lustre_raster::{render, RasterOptions};
use std::path::Path;

/// Grey spheres of several albedos on a grey floor, lit by white and grey point lights, in
/// the given colour mode. Lambert and Blinn-Phong (a white highlight on a grey base).
fn grey_scene(mode: &str) -> String {
    format!(
        r#"
[camera]
eye = [0, 1.5, 5]
look_at = [0, 0.5, 0]
width = 80
height = 60

[render]
color_mode = "{mode}"
shading = "phong"
convention = "radiometric"

[[material]]
name = "dark"
model = "lambert"
color = 0.18

[[material]]
name = "shiny"
model = "blinn_phong"
color = [0.6, 0.6, 0.6]

[[material]]
name = "floor"
model = "lambert"
color = 0.5

[[light]]
type = "point"
position = [2, 4, 3]
intensity = 20

[[light]]
type = "point"
position = [-3, 2, 2]
intensity = 6
color = [0.7, 0.7, 0.7]

[[object]]
shape = "sphere"
material = "dark"
transform = [{{ translate = [-0.8, 0.6, 0] }}]

[[object]]
shape = "sphere"
material = "shiny"
transform = [{{ translate = [0.8, 0.6, 0] }}]

[[object]]
shape = "plane"
size = 8
material = "floor"
"#
    )
}

fn raster(text: &str) -> Film {
    let loaded = lustre_scene::load_str(text, "scene.toml", Path::new("."))
        .unwrap_or_else(|e| panic!("{e}"));
    render(&loaded.scene, &RasterOptions::default())
}

#[test]
fn a_grey_scene_is_the_same_image_in_rgb_and_spectral_mode() {
    // The spectral raster weights its 32 wavelengths so that D65 (RGB white) integrates to
    // white exactly and keeps its lights relative to D65, so a grey scene's linear pixels
    // are RGB mode's, bit for bit, and so are the 8-bit sRGB bytes. (Equal weights would
    // make red 0.33 % low and blue 0.11 % high.)
    let rgb = raster(&grey_scene("rgb"));
    let spectral = raster(&grey_scene("spectral"));
    let mut lit = 0;
    for (a, b) in rgb.pixels.iter().zip(&spectral.pixels) {
        for c in 0..3 {
            assert_eq!(
                a[c].to_bits(),
                b[c].to_bits(),
                "rgb {a:?} vs spectral {b:?}"
            );
            assert_eq!(encode_srgb8(a[c]), encode_srgb8(b[c]));
        }
        lit += usize::from(a[1] > 0.05);
    }
    assert!(lit > 1000, "the scene is lit ({lit} pixels)");
}
