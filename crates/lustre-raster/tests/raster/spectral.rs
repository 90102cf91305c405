//! Spectral mode in the rasterizer with light spectra from scene files.

use lustre_core::film::Film;
use lustre_raster::{render, RasterOptions};
use lustre_testkit::load;
use lustre_testkit::scenes::TwoSpheres;
use std::path::Path;

/// An orange Lambertian and a blue Blinn-Phong sphere on the testkit's grey floor under a
/// point light of the given colour, in spectral mode (the raster renderer's fixed 32
/// wavelengths).
fn scene(light_color: &str) -> String {
    TwoSpheres {
        width: 64,
        height: 48,
        render: "color_mode = \"spectral\"\nconvention = \"radiometric\"",
        left: "model = \"lambert\"\ncolor = [0.8, 0.4, 0.1]",
        right: "model = \"blinn_phong\"\ncolor = [0.1, 0.3, 0.8]",
        lights: &format!(
            "[[light]]\ntype = \"point\"\nposition = [2, 4, 3]\nintensity = 20\ncolor = {light_color}"
        ),
    }
    .text()
}

fn raster(text: &str, dir: &Path) -> Film {
    render(&load(text, dir), &RasterOptions::default())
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
