//! The orthographic camera in the rasterizer: a unit square covers exactly the pixels its
//! projection says, at any distance from the camera.

use lustre_core::math::Vec3;
use lustre_testkit::load;
use lustre_testkit::scenes::orthographic_square;
use std::path::Path;

#[test]
fn an_orthographic_unit_square_covers_its_exact_pixel_extent_at_any_distance() {
    for distance in [3.0f32, 40.0] {
        let s = load(&orthographic_square(distance, ""), Path::new("."));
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
