//! The default scene's silhouettes: no rim pixel is lit as if seen from behind.
//!
//! An interpolated normal near a silhouette can face away from the viewer while its
//! triangle faces the viewer; two-sided lighting then flipped it and lit the far side,
//! leaving single dark pixels (ambient only) along the lit rims of the teapot and spheres.

use lustre_core::film::Film;
use lustre_raster::{render, RasterOptions};

/// Covered pixels at most ambient-bright and darker than all four neighbours by 0.1 in
/// luminance: a dark dot on a lit surface.
fn isolated_dark_pixels(film: &Film) -> Vec<(usize, usize)> {
    let (w, h) = (film.width as usize, film.height as usize);
    let lum = |x: usize, y: usize| {
        let p = film.pixels[y * w + x];
        0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]
    };
    let mut out = Vec::new();
    for y in 1..h - 1 {
        for x in 1..w - 1 {
            let c = lum(x, y);
            let around = [lum(x - 1, y), lum(x + 1, y), lum(x, y - 1), lum(x, y + 1)];
            if c < 0.15 && around.iter().all(|&v| v > c + 0.1) {
                out.push((x, y));
            }
        }
    }
    out
}

#[test]
fn the_default_scene_has_no_rim_lit_from_behind() {
    for msaa in [1, 4] {
        let mut scene = lustre_scene::default_scene().scene;
        scene.settings.msaa = msaa;
        let film = render(&scene, &RasterOptions::default());
        let dark = isolated_dark_pixels(&film);
        // Two pixels remain without antialiasing, and they are right: the lip of the spout's
        // opening and the teapot's underside at the bottom rim, which the light does not
        // reach. (Before the normals were oriented by the triangle's side there were 19.)
        assert!(dark.len() <= 2, "msaa {msaa}: {dark:?}");
    }
}
