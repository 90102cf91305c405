//! White balance of the raster's spectral mode: a grey scene under a white light renders the
//! same image in both colour modes, and coloured materials keep their colour.

use lustre_core::film::{encode_srgb8, Film};
use lustre_raster::{render, RasterOptions};
use lustre_testkit::load;
use lustre_testkit::scenes::TwoSpheres;
use std::path::Path;

/// A dark grey Lambertian and a grey Blinn-Phong sphere (a white highlight on a grey base)
/// on the testkit's grey floor, lit by a white and a grey point light, in the given colour
/// mode.
fn grey_scene(mode: &str) -> String {
    TwoSpheres {
        width: 80,
        height: 60,
        render: &format!(
            "color_mode = \"{mode}\"\nshading = \"phong\"\nconvention = \"radiometric\""
        ),
        left: "model = \"lambert\"\ncolor = 0.18",
        right: "model = \"blinn_phong\"\ncolor = [0.6, 0.6, 0.6]",
        lights: "[[light]]\ntype = \"point\"\nposition = [2, 4, 3]\nintensity = 20\n\
                 [[light]]\ntype = \"point\"\nposition = [-3, 2, 2]\nintensity = 6\n\
                 color = [0.7, 0.7, 0.7]",
    }
    .text()
}

fn raster(text: &str) -> Film {
    render(&load(text, Path::new(".")), &RasterOptions::default())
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
