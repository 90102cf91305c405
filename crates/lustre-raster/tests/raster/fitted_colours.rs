//! Spectral rasterising reads no coefficient table: every colour of the testkit's colour
//! scene is fitted when the scene loads, so flat, Gouraud and Phong frames evaluate only the
//! stored sigmoid polynomials.

use lustre_raster::{render, RasterOptions};
use lustre_testkit::colours::{check_frames_read_no_table, write_images};
use lustre_testkit::scratch_dir;

#[test]
fn spectral_frames_read_no_coefficient_table_in_any_shading_mode() {
    let dir = scratch_dir("raster-fitted-colours");
    write_images(&dir);
    for shading in ["flat", "gouraud", "phong"] {
        check_frames_read_no_table(shading, &format!("shading = \"{shading}\""), &dir, |s| {
            render(s, &RasterOptions::default())
        });
    }
}
