//! The orthographic camera in the tracer: parallel primary rays, and a unit square seen
//! where its projection says whatever its distance.

use lustre_core::scene::Scene;
use lustre_testkit::load;
use lustre_testkit::scenes::orthographic_square;
use std::path::Path;

/// The testkit's orthographic unit square, traced with direct light.
fn square_scene(distance: f32) -> Scene {
    load(
        &orthographic_square(distance, "renderer = \"direct\"\nspp = 4"),
        Path::new("."),
    )
}

#[test]
fn orthographic_primary_rays_are_parallel_and_start_on_the_film_plane() {
    let s = square_scene(7.0);
    let (_, d0) = s.camera.ray_through([0.5, 0.5].into());
    for (x, y) in [(0.5, 0.5), (79.5, 0.5), (40.0, 20.0), (3.25, 39.75)] {
        let (o, d) = s.camera.ray_through([x, y].into());
        assert_eq!(d, d0);
        assert_eq!(d, -lustre_core::math::Vec3::Z);
        assert!((o.z - 7.0).abs() < 1e-6);
        // 10 pixels per world unit, centred on the eye.
        assert!((o.x - (x / 10.0 - 4.0)).abs() < 1e-5, "{o}");
        assert!((o.y - (2.0 - y / 10.0)).abs() < 1e-5, "{o}");
    }
}

#[test]
fn an_orthographic_unit_square_is_seen_at_its_pixel_extent_at_any_distance() {
    for distance in [3.0f32, 40.0] {
        let s = square_scene(distance);
        let opts = lustre_trace::TraceOptions {
            integrator: lustre_trace::Integrator::Direct,
            spp: 4,
            seed: 7,
            max_depth: 1,
            crop: None,
            progress: None,
        };
        let film = lustre_trace::render(&s, &opts);
        // The square is columns 35..45, rows 15..25; the pixel filter reaches one pixel,
        // so the pixels a full pixel inside are all square and those a full pixel outside
        // see none of it.
        for y in 0..40u32 {
            for x in 0..80u32 {
                let v = film.pixels[(y * 80 + x) as usize];
                let inside = (36..44).contains(&x) && (16..24).contains(&y);
                let outside = !((34..46).contains(&x) && (14..26).contains(&y));
                if inside {
                    assert!(v[1] > 0.0, "pixel ({x}, {y}) at distance {distance}: {v:?}");
                }
                if outside {
                    assert_eq!(v, [0.0; 3], "pixel ({x}, {y}) at distance {distance}");
                }
            }
        }
    }
}
