//! The orthographic camera in the rasterizer: a unit square covers exactly the pixels its
//! projection says, at any distance from the camera.

use lustre_core::math::Vec3;
use std::path::Path;

/// A unit square (the `quad` shape, [-0.5, 0.5]^2 at z = 0) under an orthographic camera
/// `distance` away, 4 world units high over 40 rows: 10 pixels per unit.
fn square_scene(distance: f32, renderer: &str) -> lustre_core::scene::Scene {
    let text = format!(
        r#"background = [0, 0, 0]
[camera]
eye = [0, 0, {distance}]
look_at = [0, 0, 0]
projection = "orthographic"
view_height = 4
width = 80
height = 40
near = 0.1
far = 1000
[render]
renderer = "{renderer}"
spp = 1
[[material]]
name = "white"
model = "lambert"
color = [0.8, 0.8, 0.8]
[[light]]
name = "sun"
type = "directional"
direction = [0, 0, -1]
intensity = 1
[[object]]
name = "square"
shape = "quad"
material = "white"
"#
    );
    lustre_scene::load_str(&text, "ortho.toml", Path::new("."))
        .unwrap_or_else(|e| panic!("{e}"))
        .scene
}

#[test]
fn an_orthographic_unit_square_covers_its_exact_pixel_extent_at_any_distance() {
    for distance in [3.0f32, 40.0] {
        let s = square_scene(distance, "raster");
        let (lo, hi) = s.objects[0].mesh.bounds();
        assert_eq!(
            (lo, hi),
            (Vec3::new(-0.5, -0.5, 0.0), Vec3::new(0.5, 0.5, 0.0))
        );
        let film = lustre_raster::render(&s, &lustre_raster::RasterOptions::default());
        // x in [-4, 4] over 80 columns, y in [-2, 2] over 40 rows (down): the square is
        // columns 35..45 and rows 15..25.
        for y in 0..40u32 {
            for x in 0..80u32 {
                let lit = film.pixels[(y * 80 + x) as usize] != [0.0; 3];
                let inside = (35..45).contains(&x) && (15..25).contains(&y);
                assert_eq!(lit, inside, "pixel ({x}, {y}) at distance {distance}");
            }
        }
    }
}
