//! Near-plane clipping: a triangle crossing the near plane renders its visible part with the
//! right depth and shading; one entirely behind the camera renders nothing.

use crate::common::*;
use lustre_core::math::{Vec2, Vec3};
use lustre_core::scene::{Scene, ShadingMode};
use lustre_raster::{depth_buffer, render, RasterOptions};

const W: u32 = 160;
const H: u32 = 120;
const LIGHT: Vec3 = Vec3::new(0.5, 3.0, -3.0);
const ALBEDO: f32 = 0.6;

/// A ground triangle (y = 0) seen from a camera standing on it.
fn ground_scene(corners: [Vec3; 3]) -> Scene {
    let cam = camera(
        Vec3::new(0.0, 1.0, 0.0),
        Vec3::new(0.0, 0.0, -4.0),
        60.0,
        W,
        H,
    );
    let mut s = with_shading(scene(cam), ShadingMode::Phong);
    s.materials.push(lambert([ALBEDO; 3]));
    s.lights.push(point_light(LIGHT));
    add(&mut s, mesh(corners.to_vec(), vec![[0, 1, 2]], Vec3::Y), 0);
    s
}

/// Where the ray through a screen point meets the ground, if it does inside the triangle
/// (xz plane), with the smallest barycentric weight as a margin.
fn hit(s: &Scene, sx: f32, sy: f32, t: &[Vec3; 3]) -> Option<(Vec3, f32)> {
    let (o, d) = s.camera.ray_through(Vec2::new(sx, sy));
    if d.y >= 0.0 {
        return None;
    }
    let p = o + d * (-o.y / d.y);
    let xz = |v: Vec3| Vec2::new(v.x, v.z);
    let b = barycentric(xz(p), xz(t[0]), xz(t[1]), xz(t[2]));
    Some((p, b[0].min(b[1]).min(b[2])))
}

#[test]
fn triangle_crossing_the_near_plane_is_drawn_where_visible() {
    // One corner behind the camera (z = +5), the far corner in front of it.
    let t = [
        Vec3::new(-6.0, 0.0, 5.0),
        Vec3::new(6.0, 0.0, 5.0),
        Vec3::new(0.0, 0.0, -20.0),
    ];
    let s = ground_scene(t);
    let film = render(&s, &RasterOptions::default());
    let depth = depth_buffer(&s);
    let vp = s.camera.view_projection();
    let (mut inside, mut outside) = (0, 0);
    for y in 0..H {
        for x in 0..W {
            let (sx, sy) = (x as f32 + 0.5, y as f32 + 0.5);
            // Decide only for pixels whose neighbourhood is on one side of the edges.
            let probes = [(0.0, 0.0), (-1.0, 0.0), (1.0, 0.0), (0.0, -1.0), (0.0, 1.0)];
            let states: Vec<bool> = probes
                .iter()
                .map(|(dx, dy)| hit(&s, sx + dx, sy + dy, &t).is_some_and(|(_, m)| m > 0.0))
                .collect();
            if states.iter().all(|&v| v) {
                inside += 1;
                let (p, _) = hit(&s, sx, sy, &t).unwrap();
                assert!(!is_background(&film, x, y), "crack at ({x}, {y})");
                // Depth: the projected depth of the visible ground point.
                let c = vp * p.extend(1.0);
                let expect_depth = (c.z / c.w + 1.0) * 0.5;
                let got = depth[(y * W + x) as usize];
                assert!(
                    (got - expect_depth).abs() < 1e-4,
                    "depth at ({x}, {y}): {got} vs {expect_depth}"
                );
                // Shading used the clipped world position: Lambert under a point light.
                let l = (LIGHT - p).normalize();
                let expect = ALBEDO * l.y.max(0.0);
                let got = film.get(x, y)[0];
                assert!(
                    (got - expect).abs() < 2e-3,
                    "colour at ({x}, {y}): {got} vs {expect}"
                );
            } else if states.iter().all(|&v| !v) {
                outside += 1;
                assert!(is_background(&film, x, y), "({x}, {y}) should be empty");
                assert_eq!(depth[(y * W + x) as usize], f32::INFINITY);
            }
        }
    }
    // The test saw both parts of the picture.
    assert!(inside > 2000 && outside > 2000, "{inside} {outside}");
}

#[test]
fn triangle_entirely_behind_the_camera_draws_nothing() {
    let t = [
        Vec3::new(-6.0, 0.0, 5.0),
        Vec3::new(6.0, 0.0, 5.0),
        Vec3::new(0.0, 0.0, 0.5),
    ];
    let s = ground_scene(t);
    let film = render(&s, &RasterOptions::default());
    assert!(film.pixels.iter().all(|p| *p == BACKGROUND));
    assert!(depth_buffer(&s).iter().all(|d| *d == f32::INFINITY));
}

#[test]
fn triangle_beyond_the_far_plane_is_clipped_there() {
    // A vertical wall crossing the far plane (100): the near part is drawn, nothing beyond.
    let mut s = ground_scene([
        Vec3::new(-6.0, 0.0, 5.0),
        Vec3::new(6.0, 0.0, 5.0),
        Vec3::new(0.0, 0.0, -500.0),
    ]);
    s.camera.far = 30.0;
    let depth = depth_buffer(&s);
    let drawn: Vec<f32> = depth.iter().copied().filter(|d| d.is_finite()).collect();
    assert!(!drawn.is_empty());
    assert!(drawn.iter().all(|&d| (0.0..=1.0 + 1e-5).contains(&d)));
    // The row through the horizon is empty: those points lie beyond the far plane.
    let horizon_row = (0..H)
        .find(|&y| {
            let (_, d) = pixel_ray(&s.camera, W / 2, y);
            d.y < 0.0
        })
        .unwrap();
    assert_eq!(depth[(horizon_row * W + W / 2) as usize], f32::INFINITY);
}

#[test]
fn clipped_grid_stays_watertight() {
    // A ground grid running from behind the camera to far ahead: many triangles are cut by
    // the near plane, and the cut edges they share must still be drawn exactly once.
    let (nx, nz) = (12, 25);
    let mut positions = Vec::new();
    for j in 0..=nz {
        for i in 0..=nx {
            positions.push(Vec3::new(-6.0 + i as f32, 0.0, 5.0 - j as f32));
        }
    }
    let at = |i: u32, j: u32| j * (nx + 1) + i;
    let mut indices = Vec::new();
    for j in 0..nz {
        for i in 0..nx {
            indices.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
            indices.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
        }
    }
    let mut s = ground_scene([Vec3::ZERO, Vec3::X, Vec3::Z]);
    s.objects.clear();
    add(&mut s, mesh(positions, indices, Vec3::Y), 0);
    let counts = lustre_raster::coverage_counts(&s);
    let mut inside = 0;
    for y in 0..H {
        for x in 0..W {
            let c = counts[(y * W + x) as usize];
            assert!(c <= 1, "({x}, {y}) drawn {c} times");
            // Well inside the grid's extent (|x| < 6, -20 < z < 5): drawn.
            let (o, d) = pixel_ray(&s.camera, x, y);
            if d.y < -1e-3 {
                let p = o + d * (-o.y / d.y);
                if p.x.abs() < 5.9 && p.z > -19.9 && p.z < 4.9 {
                    assert_eq!(c, 1, "crack at ({x}, {y})");
                    inside += 1;
                }
            }
        }
    }
    assert!(inside > 5000, "{inside}");
}

#[test]
fn huge_triangle_reaching_past_the_guard_band_covers_the_screen() {
    // Corners a million units away: clipped against the guard band, then cut by the tiles.
    let cam = camera(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, 60.0, W, H);
    let mut s = scene(cam);
    s.materials.push(lambert([0.5; 3]));
    let r = 1.0e6;
    add(
        &mut s,
        mesh(
            vec![
                Vec3::new(-r, -r, 0.0),
                Vec3::new(r, -r, 0.0),
                Vec3::new(0.0, r, 0.0),
            ],
            vec![[0, 1, 2]],
            Vec3::Z,
        ),
        0,
    );
    assert!(lustre_raster::coverage_counts(&s).iter().all(|&c| c == 1));
    let depth = depth_buffer(&s);
    let c = s.camera.view_projection() * Vec3::ZERO.extend(1.0);
    let centre = depth[(H / 2 * W + W / 2) as usize];
    assert!((centre - (c.z / c.w + 1.0) * 0.5).abs() < 1e-4);
}
