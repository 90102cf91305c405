//! Spectral tracing reads no coefficient table: every colour of the testkit's colour scene
//! is fitted when the scene loads, so paths evaluate only the stored sigmoid polynomials.

use lustre_testkit::colours::{check_frames_read_no_table, write_images};
use lustre_testkit::scratch_dir;
use lustre_trace::{render, TraceOptions};

#[test]
fn spectral_paths_read_no_coefficient_table() {
    let dir = scratch_dir("trace-fitted-colours");
    write_images(&dir);
    for renderer in ["direct", "path"] {
        let settings = format!("renderer = \"{renderer}\"\nspp = 2\nmax_depth = 3");
        check_frames_read_no_table(renderer, &settings, &dir, |s| {
            render(s, &TraceOptions::from_scene(s))
        });
    }
}
