//! Uncovered pixels show the environment along their camera ray, or the background colour
//! where the environment is hidden from the camera.

use crate::common::*;
use lustre_core::environment::Environment;
use lustre_core::math::Vec3;
use lustre_core::spectrum::Rgb;
use lustre_raster::{render, RasterOptions};

fn empty_scene(env: Option<Environment>) -> lustre_core::scene::Scene {
    let mut s = scene(camera(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, 60.0, 40, 30));
    s.environment = env;
    s
}

#[test]
fn a_visible_environment_is_the_background_and_a_hidden_one_is_not() {
    let env = Environment::constant(Rgb([0.2, 0.4, 0.8]));
    let film = render(&empty_scene(Some(env.clone())), &RasterOptions::default());
    assert!(film
        .pixels
        .iter()
        .all(|p| (0..3).all(|c| (p[c] - [0.2, 0.4, 0.8][c]).abs() < 1e-6)));
    let mut hidden = env;
    hidden.visible_to_camera = false;
    let film = render(&empty_scene(Some(hidden)), &RasterOptions::default());
    assert!(film.pixels.iter().all(|p| *p == BACKGROUND));
}

#[test]
fn each_pixel_sees_the_sky_in_its_own_direction() {
    // Every uncovered pixel equals the sky's radiance along that pixel's camera ray, in
    // tiles the quad touches and in empty ones alike.
    let env = lustre_core::environment::named("sky").expect("the built-in sky");
    let mut s = empty_scene(Some(env.clone()));
    s.camera.look_at = Vec3::new(0.0, 2.0, 0.0);
    s.materials.push(lambert([0.5; 3]));
    add(&mut s, square_at_z0(0.5), 0);
    let film = render(&s, &RasterOptions::default());
    let mut compared = 0;
    let mut distinct = std::collections::BTreeSet::new();
    for y in 0..s.camera.height {
        for x in 0..s.camera.width {
            let (o, d) = pixel_ray(&s.camera, x, y);
            // Skip the quad's pixels.
            let t = -o.z / d.z;
            let p = o + d * t;
            if t > 0.0 && p.x.abs() < 0.6 && p.y.abs() < 0.6 {
                continue;
            }
            let got = film.get(x, y);
            let close = |want: [f32; 3]| {
                (0..3).all(|c| (got[c] - want[c]).abs() <= 1e-5 * want[c].max(1.0))
            };
            // The raster's (u, v) is within 1e-6 rad of the library's
            // (`lustre_core::ibl::equirect`): a direction that close to a texel's edge may
            // show the neighbour, which a step of 3e-6 along one of the axes reaches.
            let near = [Vec3::X, Vec3::Y, Vec3::Z]
                .into_iter()
                .flat_map(|a| [a, -a])
                .map(|a| (d + a * 3e-6).normalize());
            assert!(
                close(env.radiance_rgb(d)) || near.into_iter().any(|e| close(env.radiance_rgb(e))),
                "({x}, {y}): {got:?} against {:?}",
                env.radiance_rgb(d)
            );
            distinct.insert(got[1].to_bits());
            compared += 1;
        }
    }
    assert!(compared > 900, "{compared}");
    assert!(distinct.len() > 10, "the sky should vary across the image");
}
