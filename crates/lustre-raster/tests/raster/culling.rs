//! Back-face culling removes faces turned away from the camera and keeps the others,
//! including under a mirroring transform.

use crate::common::*;
use lustre_core::math::{Mat4, Vec3};
use lustre_core::scene::Scene;
use lustre_raster::{render, RasterOptions};

/// A square at z = 0 facing +z (toward the camera) or -z.
fn square(facing_camera: bool) -> lustre_core::mesh::TriangleMesh {
    let (a, b, c, d) = (
        Vec3::new(-1.0, -1.0, 0.0),
        Vec3::new(1.0, -1.0, 0.0),
        Vec3::new(1.0, 1.0, 0.0),
        Vec3::new(-1.0, 1.0, 0.0),
    );
    if facing_camera {
        quad(a, b, c, d)
    } else {
        quad(a, d, c, b)
    }
}

fn drawn_pixels(facing_camera: bool, cull: bool, transform: Mat4) -> usize {
    let mut s: Scene = scene(camera(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, 60.0, 64, 64));
    s.settings.cull_backfaces = cull;
    s.materials.push(lambert([0.5; 3]));
    s.lights.push(directional_light(-Vec3::Z));
    add_transformed(&mut s, square(facing_camera), 0, transform);
    let film = render(&s, &RasterOptions::default());
    film.pixels.iter().filter(|p| **p != BACKGROUND).count()
}

#[test]
fn culling_removes_back_faces_and_keeps_front_faces() {
    let id = Mat4::IDENTITY;
    let front = drawn_pixels(true, false, id);
    assert!(front > 200);
    assert_eq!(drawn_pixels(true, true, id), front);
    assert_eq!(drawn_pixels(false, false, id), front);
    assert_eq!(drawn_pixels(false, true, id), 0);
}

#[test]
fn mirrored_objects_are_culled_by_their_real_facing() {
    // Mirroring x reverses the screen winding but not which way the face looks.
    let mirror = Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0));
    let front = drawn_pixels(true, false, mirror);
    assert!(front > 200);
    assert_eq!(drawn_pixels(true, true, mirror), front);
    assert_eq!(drawn_pixels(false, true, mirror), 0);
}

#[test]
fn culling_a_closed_sphere_changes_nothing_visible() {
    use lustre_scene::shapes::uv_sphere;
    let render_sphere = |cull: bool| {
        let mut s = scene(camera(Vec3::new(0.0, 0.0, 3.0), Vec3::ZERO, 45.0, 80, 60));
        s.settings.cull_backfaces = cull;
        s.materials
            .push(phong([0.8, 0.3, 0.2], 0.1, 0.6, 0.3, 32.0));
        s.lights.push(point_light(Vec3::new(2.0, 2.0, 3.0)));
        add(&mut s, uv_sphere(1.0, 32, 16), 0);
        render(&s, &RasterOptions::default())
    };
    assert_eq!(render_sphere(true).pixels, render_sphere(false).pixels);
}
