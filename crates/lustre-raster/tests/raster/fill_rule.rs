//! The fill rule: triangles sharing edges cover each pixel of their silhouette exactly once.

use crate::common::*;
use lustre_core::math::{Vec2, Vec3};
use lustre_raster::coverage_counts;

const SIZE: u32 = 256;

/// A scene whose single object is the given screen-space mesh on the plane z = 0.
fn screen_mesh_scene(screen: &[Vec2], indices: Vec<[u32; 3]>) -> lustre_core::scene::Scene {
    let mut s = scene(screen_plane_camera(SIZE));
    s.materials.push(lambert([0.5; 3]));
    let positions = screen
        .iter()
        .map(|p| screen_to_plane(SIZE, p.x, p.y))
        .collect();
    add(&mut s, mesh(positions, indices, Vec3::Z), 0);
    s
}

/// Signed distance (pixels) of point p from the inside of a convex polygon given in order;
/// positive inside.
fn inside_distance(p: Vec2, polygon: &[Vec2]) -> f32 {
    let mut d = f32::INFINITY;
    let orientation = (polygon[1] - polygon[0])
        .perp_dot(polygon[2] - polygon[0])
        .signum();
    for i in 0..polygon.len() {
        let (a, b) = (polygon[i], polygon[(i + 1) % polygon.len()]);
        let e = (b - a).normalize();
        d = d.min(orientation * e.perp_dot(p - a));
    }
    d
}

/// Every pixel covered at most once; exactly once well inside, never well outside.
fn assert_exactly_once(counts: &[u32], silhouette: &[Vec2], margin: f32) {
    for y in 0..SIZE {
        for x in 0..SIZE {
            let c = counts[(y * SIZE + x) as usize];
            assert!(c <= 1, "pixel ({x}, {y}) drawn {c} times");
            let d = inside_distance(Vec2::new(x as f32 + 0.5, y as f32 + 0.5), silhouette);
            if d > margin {
                assert_eq!(c, 1, "pixel ({x}, {y}) inside the silhouette is a crack");
            } else if d < -margin {
                assert_eq!(c, 0, "pixel ({x}, {y}) outside the silhouette is drawn");
            }
        }
    }
}

#[test]
fn fan_around_a_pixel_centre_covers_each_pixel_once() {
    // 24 triangles around a centre vertex that sits exactly on a pixel centre.
    let centre = Vec2::new(100.5, 120.5);
    let mut pts = vec![centre];
    let n = 24;
    for k in 0..n {
        let a = k as f32 / n as f32 * std::f32::consts::TAU;
        pts.push(centre + Vec2::new(a.cos(), a.sin()) * 90.0);
    }
    let indices = (0..n).map(|k| [0, 1 + k, 1 + (k + 1) % n]).collect();
    let rim: Vec<Vec2> = pts[1..].to_vec();
    let counts = coverage_counts(&screen_mesh_scene(&pts, indices));
    assert_exactly_once(&counts, &rim, 0.01);
    // The centre pixel is drawn once although 24 triangles meet on it.
    assert_eq!(counts[(120 * SIZE + 100) as usize], 1);
}

/// Triangles of a grid of (nx + 1) x (ny + 1) vertices, each cell split in two.
fn grid(nx: usize, ny: usize) -> Vec<[u32; 3]> {
    let mut idx = Vec::new();
    let at = |i: usize, j: usize| (j * (nx + 1) + i) as u32;
    for j in 0..ny {
        for i in 0..nx {
            let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            if (i + j) % 2 == 0 {
                idx.push([a, b, c]);
                idx.push([a, c, d]);
            } else {
                // Reversed winding too: without culling the fill rule must not care.
                idx.push([b, d, a]);
                idx.push([b, c, d]);
            }
        }
    }
    idx
}

#[test]
fn grid_on_pixel_centres_covers_its_rectangle_exactly_once() {
    // Vertices on pixel centres: horizontal and vertical edges run through rows and columns
    // of centres, where the rule (top and left in, bottom and right out) decides everything.
    let (nx, ny) = (16, 12);
    let mut pts = Vec::new();
    for j in 0..=ny {
        for i in 0..=nx {
            pts.push(Vec2::new(20.5 + 10.0 * i as f32, 30.5 + 8.0 * j as f32));
        }
    }
    let idx = grid(nx, ny);
    let counts = coverage_counts(&screen_mesh_scene(&pts, idx));
    for y in 0..SIZE {
        for x in 0..SIZE {
            let inside = (20..180).contains(&x) && (30..126).contains(&y);
            assert_eq!(
                counts[(y * SIZE + x) as usize],
                inside as u32,
                "pixel ({x}, {y})"
            );
        }
    }
}

#[test]
fn jittered_grid_covers_each_pixel_once() {
    let (nx, ny) = (14, 11);
    let (x0, y0, x1, y1) = (13.3f32, 17.7f32, 241.9f32, 229.1f32);
    let mut rng = Lcg(7);
    let mut pts = Vec::new();
    for j in 0..=ny {
        for i in 0..=nx {
            let mut p = Vec2::new(
                x0 + (x1 - x0) * i as f32 / nx as f32,
                y0 + (y1 - y0) * j as f32 / ny as f32,
            );
            let (cw, ch) = ((x1 - x0) / nx as f32, (y1 - y0) / ny as f32);
            // Interior vertices move freely; boundary ones only along the boundary.
            if i != 0 && i != nx {
                p.x += (rng.next_f32() - 0.5) * 0.8 * cw;
            }
            if j != 0 && j != ny {
                p.y += (rng.next_f32() - 0.5) * 0.8 * ch;
            }
            pts.push(p);
        }
    }
    let idx = grid(nx, ny);
    let silhouette = [
        Vec2::new(x0, y0),
        Vec2::new(x1, y0),
        Vec2::new(x1, y1),
        Vec2::new(x0, y1),
    ];
    let counts = coverage_counts(&screen_mesh_scene(&pts, idx));
    assert_exactly_once(&counts, &silhouette, 0.01);
}

#[test]
fn random_fans_with_shared_vertices_cover_once() {
    // Many small fans with random centres and random rims: shared vertices everywhere.
    let mut rng = Lcg(42);
    for _ in 0..20 {
        let centre = Vec2::new(60.0 + rng.next_f32() * 136.0, 60.0 + rng.next_f32() * 136.0);
        let n = 3 + (rng.next_f32() * 10.0) as u32;
        let r = 5.0 + rng.next_f32() * 50.0;
        let mut pts = vec![centre];
        for k in 0..n {
            let a = (k as f32 + 0.3 * rng.next_f32()) / n as f32 * std::f32::consts::TAU;
            pts.push(centre + Vec2::new(a.cos(), a.sin()) * r);
        }
        let idx = (0..n).map(|k| [0, 1 + k, 1 + (k + 1) % n]).collect();
        let rim = pts[1..].to_vec();
        let counts = coverage_counts(&screen_mesh_scene(&pts, idx));
        assert_exactly_once(&counts, &rim, 0.01);
    }
}
