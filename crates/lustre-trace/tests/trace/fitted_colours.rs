//! Spectral tracing reads no coefficient table: every colour of the testkit's colour scene
//! is fitted when the scene loads, so paths evaluate only the stored sigmoid polynomials.

use lustre_testkit::colours::{scene, table_reads, write_images};
use lustre_testkit::{load, mean_channel, scratch_dir};
use lustre_trace::{render, TraceOptions};

#[test]
fn spectral_paths_read_no_coefficient_table() {
    let dir = scratch_dir("trace-fitted-colours");
    write_images(&dir);
    for renderer in ["direct", "path"] {
        let text = scene(&format!(
            "renderer = \"{renderer}\"\nspp = 2\nmax_depth = 3"
        ));
        let (s, at_load) = table_reads(|| load(&text, &dir));
        assert!(at_load > 0, "{renderer}: loading fits the scene's colours");
        // An image's texel spectra are made on its first spectral lookup, once per
        // pyramid: the first frame may make them, a second one reads nothing.
        let (_, first) = table_reads(|| render(&s, &TraceOptions::from_scene(&s)));
        let (film, reads) = table_reads(|| render(&s, &TraceOptions::from_scene(&s)));
        assert!(
            first <= 4 * 60,
            "{renderer}: {first} reads: more than once per texel"
        );
        assert_eq!(
            reads, 0,
            "{renderer}: the render read the coefficient table"
        );
        let lit = film
            .pixels
            .iter()
            .filter(|p| mean_channel(p) > 0.05)
            .count();
        assert!(lit > film.pixels.len() / 2, "{renderer}: the image is lit");
    }
}
