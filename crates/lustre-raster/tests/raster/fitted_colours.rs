//! Spectral rasterising reads no coefficient table: every colour of the testkit's colour
//! scene is fitted when the scene loads, so flat, Gouraud and Phong frames evaluate only the
//! stored sigmoid polynomials.

use lustre_raster::{render, RasterOptions};
use lustre_testkit::colours::{scene, table_reads, write_images};
use lustre_testkit::{load, mean_channel, scratch_dir};

#[test]
fn spectral_frames_read_no_coefficient_table_in_any_shading_mode() {
    let dir = scratch_dir("raster-fitted-colours");
    write_images(&dir);
    for shading in ["flat", "gouraud", "phong"] {
        let text = scene(&format!("shading = \"{shading}\""));
        let (s, at_load) = table_reads(|| load(&text, &dir));
        assert!(at_load > 0, "{shading}: loading fits the scene's colours");
        // An image's texel spectra are made on its first spectral lookup, once per
        // pyramid: the first frame may make them, a second one reads nothing.
        let (_, first) = table_reads(|| render(&s, &RasterOptions::default()));
        let (film, reads) = table_reads(|| render(&s, &RasterOptions::default()));
        assert!(
            first <= 4 * 60,
            "{shading}: {first} reads: more than once per texel"
        );
        assert_eq!(reads, 0, "{shading}: the frame read the coefficient table");
        let lit = film
            .pixels
            .iter()
            .filter(|p| mean_channel(p) > 0.05)
            .count();
        assert!(lit > film.pixels.len() / 2, "{shading}: the frame is lit");
    }
}
