//! The z-buffer: the nearer surface wins whatever the submission order; exact ties keep the
//! triangle submitted first.

use crate::common::*;
use lustre_core::math::Vec3;
use lustre_core::scene::{Scene, ShadingMode};
use lustre_raster::{render, RasterOptions};

const RED: [f32; 3] = [0.9, 0.1, 0.1];
const GREEN: [f32; 3] = [0.1, 0.9, 0.1];

fn square(cx: f32, cy: f32, z: f32, half: f32) -> lustre_core::mesh::TriangleMesh {
    quad(
        Vec3::new(cx - half, cy - half, z),
        Vec3::new(cx + half, cy - half, z),
        Vec3::new(cx + half, cy + half, z),
        Vec3::new(cx - half, cy + half, z),
    )
}

/// Two overlapping squares: red at depth z_red, green at z_green, submitted in that order
/// or reversed.
fn two_squares(z_red: f32, z_green: f32, red_first: bool) -> Scene {
    let cam = camera(Vec3::new(0.0, 0.0, 6.0), Vec3::ZERO, 60.0, 96, 96);
    let mut s = with_shading(scene(cam), ShadingMode::Flat);
    s.materials.push(lambert(RED));
    s.materials.push(lambert(GREEN));
    s.lights.push(directional_light(-Vec3::Z));
    let red = square(-0.4, 0.0, z_red, 1.0);
    let green = square(0.4, 0.0, z_green, 1.0);
    if red_first {
        add(&mut s, red, 0);
        add(&mut s, green, 1);
    } else {
        add(&mut s, green, 1);
        add(&mut s, red, 0);
    }
    s
}

/// The colour at the centre of the image, where the squares overlap.
fn centre(s: &Scene) -> [f32; 3] {
    let film = render(s, &RasterOptions::default());
    film.get(48, 48)
}

fn close(a: [f32; 3], b: [f32; 3]) -> bool {
    (0..3).all(|i| (a[i] - b[i]).abs() < 1e-5)
}

#[test]
fn nearer_square_wins_in_either_order() {
    for red_first in [true, false] {
        // Red nearer (z = 1 is toward the camera at z = 6).
        assert!(close(centre(&two_squares(1.0, 0.0, red_first)), RED));
        // Green nearer.
        assert!(close(centre(&two_squares(0.0, 1.0, red_first)), GREEN));
    }
}

#[test]
fn nearer_wins_across_the_whole_overlap() {
    let s = two_squares(0.0, 0.5, true);
    let film = render(&s, &RasterOptions::default());
    let mut greens = 0;
    for y in 0..96 {
        for x in 0..96 {
            let p = film.get(x, y);
            assert!(!close(p, RED) || x < 48, "red over green at ({x}, {y})");
            greens += close(p, GREEN) as u32;
        }
    }
    assert!(greens > 500);
}

#[test]
fn exact_tie_keeps_the_first_submitted() {
    assert!(close(centre(&two_squares(0.0, 0.0, true)), RED));
    assert!(close(centre(&two_squares(0.0, 0.0, false)), GREEN));
}
