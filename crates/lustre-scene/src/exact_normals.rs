//! Normals of the exact surface a tessellation approximates, at its vertices.
//!
//! The lecture's honours point: Phong shading interpolates vertex normals, and those can come
//! either from the polygons (averaged face normals, what any mesh gives) or from the surface
//! the polygons were cut from. The second is exact at the vertices whatever the tessellation,
//! so a coarse mesh shades like the smooth surface away from its silhouette.
//!
//! - Sphere, box, quad, cylinder and cone: the shape generators already write the analytic
//!   normals ([`crate::shapes`]); nothing is computed here.
//! - Teapot: the normal of each bicubic Bézier patch, dP/dv x dP/du at the vertex's (u, v)
//!   (Newell's nets run so that this faces outward). Where a row of control points collapses
//!   (the lid's knob, the bottom's centre) both partial derivatives cannot span a plane; the
//!   normal there is the limit taken a small step toward the patch's centre.
//! - Surface of revolution: the profile is read as samples of a smooth curve; the tangent at
//!   each interior point is the tangent of the circle through it and its two neighbours,
//!   `a |b| / |a| + b |a| / |b|` with `a`, `b` the chords before and after (exact for a
//!   profile sampled from any circle, evenly or not: a sphere's or a torus's profile gets its
//!   true normals). An end point on the axis (r = 0) gets the axial normal (its mirror image
//!   across the axis is its other neighbour); another end point uses its one chord. Corners
//!   of the profile are rounded by this reading: keep `normals = "angle"` for a goblet's rim.

use crate::normals::{azimuthal_tangents, clean};
use crate::shapes;
use crate::teapot::{parse_patches, push_patch_triangles, NEWELL_PATCHES};
use lustre_core::math::{Vec2, Vec3};
use lustre_core::mesh::TriangleMesh;
use std::f32::consts::PI;

/// The cubic Bernstein polynomials at t and their derivatives.
fn bernstein_with_derivative(t: f32) -> ([f32; 4], [f32; 4]) {
    let s = 1.0 - t;
    (
        [s * s * s, 3.0 * t * s * s, 3.0 * t * t * s, t * t * t],
        [
            -3.0 * s * s,
            3.0 * s * s - 6.0 * t * s,
            6.0 * t * s - 3.0 * t * t,
            3.0 * t * t,
        ],
    )
}

/// The point and the two partial derivatives (d/du along the net's rows, d/dv along its
/// columns) of a row-major 4x4 Bézier net.
fn patch_point(net: &[Vec3; 16], u: f32, v: f32) -> (Vec3, Vec3, Vec3) {
    let ((bu, du), (bv, dv)) = (bernstein_with_derivative(u), bernstein_with_derivative(v));
    let (mut p, mut pu, mut pv) = (Vec3::ZERO, Vec3::ZERO, Vec3::ZERO);
    for i in 0..4 {
        for j in 0..4 {
            let c = net[i * 4 + j];
            p += c * (bu[i] * bv[j]);
            pu += c * (du[i] * bv[j]);
            pv += c * (bu[i] * dv[j]);
        }
    }
    (p, pu, pv)
}

/// The outward unit normal of a patch at (u, v); at a collapsed edge, the limit approached
/// from inside the patch.
pub fn patch_normal(net: &[Vec3; 16], u: f32, v: f32) -> Vec3 {
    let scale = net
        .iter()
        .fold(0.0f32, |m, c| m.max((*c - net[0]).length()))
        .max(f32::MIN_POSITIVE);
    let (mut u, mut v) = (u, v);
    for _ in 0..8 {
        let (_, pu, pv) = patch_point(net, u, v);
        // Across a collapsed row one derivative is zero up to rounding (about 1e-6 of the
        // net's size), which must not pass for a direction: the bar is far above that and
        // far below the cross product anywhere the patch is regular.
        let n = pv.cross(pu);
        if n.length() > 1e-4 * scale * scale {
            return n.normalize();
        }
        // Step toward the centre: off a collapsed row the derivatives span the tangent
        // plane again, and the normal converges to the limit as the step shrinks.
        u += (0.5 - u) * 2e-3;
        v += (0.5 - v) * 2e-3;
    }
    Vec3::ZERO
}

/// The teapot tessellated as [`crate::teapot::teapot`] does (`level` steps per patch side,
/// the triangles that collapse dropped), with each patch's exact normals at its vertices.
/// Vertices on patch seams stay one per patch, each with its own patch's normal.
pub fn teapot(level: u32) -> TriangleMesh {
    let nets = parse_patches(NEWELL_PATCHES).expect("the embedded teapot data is valid");
    let n = level.max(1);
    let mut m = TriangleMesh::default();
    for net in &nets {
        let base = m.positions.len() as u32;
        for i in 0..=n {
            for j in 0..=n {
                let (u, v) = (i as f32 / n as f32, j as f32 / n as f32);
                m.positions.push(patch_point(net, u, v).0);
                m.normals.push(patch_normal(net, u, v));
            }
        }
        push_patch_triangles(&mut m, base, n);
    }
    clean(&mut m);
    m.tangents = Some(azimuthal_tangents(&m.normals));
    m
}

/// The unit normal, in the (r, z) plane, of the smooth curve through the profile at each
/// point: on the right of the direction of travel, as [`shapes::revolution`] orients it.
pub fn profile_normals(profile: &[Vec2]) -> Vec<Vec2> {
    let right = |t: Vec2| Vec2::new(t.y, -t.x).normalize_or_zero();
    let k_max = profile.len().saturating_sub(1);
    (0..profile.len())
        .map(|k| {
            let p = profile[k];
            // An end on the axis: the mirror image of its neighbour across the axis is its
            // other neighbour, so the curve crosses the axis at a right angle.
            let mirror = |q: Vec2| Vec2::new(-q.x, q.y);
            let (prev, next) = match (k, k == k_max) {
                (0, true) => return Vec2::ZERO,
                (0, false) if p.x == 0.0 => (mirror(profile[1]), profile[1]),
                (0, false) => return right(profile[1] - p),
                (_, true) if p.x == 0.0 => (profile[k - 1], mirror(profile[k - 1])),
                (_, true) => return right(p - profile[k - 1]),
                _ => (profile[k - 1], profile[k + 1]),
            };
            let (a, b) = (p - prev, next - p);
            let (la, lb) = (a.length(), b.length());
            if la == 0.0 || lb == 0.0 {
                return right(next - prev);
            }
            // The tangent at p of the circle through prev, p and next.
            right(a * (lb / la) + b * (la / lb))
        })
        .collect()
}

/// A surface of revolution with the smooth profile's normals (see [`profile_normals`]).
/// The mesh is [`shapes::revolution`]'s: `segments + 1` vertices per profile point, in
/// profile order, around the ring from angle 0.
pub fn revolution(profile: &[Vec2], segments: u32) -> TriangleMesh {
    let mut m = shapes::revolution(profile, segments);
    let n = segments.max(3);
    let row = (n + 1) as usize;
    let in_plane = profile_normals(profile);
    for (v, normal) in m.normals.iter_mut().enumerate() {
        let (k, i) = (v / row, (v % row) as u32);
        let phi = 2.0 * PI * (i % n) as f32 / n as f32;
        let q = in_plane.get(k).copied().unwrap_or(Vec2::ZERO);
        *normal = Vec3::new(q.x * phi.cos(), q.x * phi.sin(), q.y);
    }
    // A zero normal (a profile of one repeated point) gets its face's from `clean`.
    clean(&mut m);
    m.tangents = Some(azimuthal_tangents(&m.normals));
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn teapot_exact_normals_face_the_same_way_as_the_triangles() {
        let m = teapot(6);
        let area = |t: usize| m.face_normal_area(t).length();
        let mean_area = (0..m.triangle_count()).map(area).sum::<f32>() / m.triangle_count() as f32;
        let mut checked = 0;
        for t in 0..m.triangle_count() {
            // Slivers where two coinciding control points round apart (the knob's top) have
            // a face normal made of rounding error.
            if area(t) < 1e-3 * mean_area {
                continue;
            }
            let face = m.face_normal_area(t).normalize();
            for v in m.indices[t] {
                let (p, n) = (m.positions[v as usize], m.normals[v as usize]);
                assert!((n.length() - 1.0).abs() < 1e-4, "normal {n}");
                // The spout's lip curls through more than 60 degrees within one coarse
                // triangle; everywhere else a corner's exact normal is near its face's.
                assert!(
                    n.dot(face) > 0.5 || p.x > 3.3,
                    "normal {n} at {p}, face {face}"
                );
                checked += 1;
            }
        }
        assert!(checked > 6000, "{checked}");
    }

    #[test]
    fn teapot_exact_normals_are_the_patch_normals_where_the_mesh_ones_are_not() {
        // A finely cut teapot's averaged normals converge to the exact ones; a coarse one's
        // differ, which is what `normals = "exact"` is for.
        let coarse_exact = teapot(2);
        let coarse_mesh = crate::teapot::teapot(2);
        let fine_mesh = crate::teapot::teapot(32);
        let nearest = |m: &TriangleMesh, p: Vec3| -> Vec3 {
            let mut best = (f32::INFINITY, Vec3::ZERO);
            for (q, n) in m.positions.iter().zip(&m.normals) {
                let d = (*q - p).length_squared();
                if d < best.0 {
                    best = (d, *n);
                }
            }
            best.1
        };
        // Sample the body only (away from seams where the spout and handle meet it).
        let body: Vec<(Vec3, Vec3)> = coarse_exact
            .positions
            .iter()
            .zip(&coarse_exact.normals)
            .filter(|(p, _)| p.z > 0.5 && p.z < 2.0 && p.x.abs() < 0.8)
            .map(|(p, n)| (*p, *n))
            .collect();
        assert!(body.len() >= 4);
        let mut exact_err = 0.0f32;
        let mut mesh_err = 0.0f32;
        for (p, n) in body {
            let reference = nearest(&fine_mesh, p);
            exact_err = exact_err.max(n.angle_between(reference));
            mesh_err = mesh_err.max(nearest(&coarse_mesh, p).angle_between(reference));
        }
        assert!(exact_err < 0.02, "exact {exact_err}");
        assert!(mesh_err > 0.05, "mesh {mesh_err}");
    }

    #[test]
    fn a_circular_profile_gets_the_sphere_normals_even_when_unevenly_sampled() {
        let angles = [0.0f32, 0.2, 0.5, 0.9, 1.6, 2.1, 2.8, PI];
        // From the bottom pole up the outside: (r, z) = (sin a, -cos a).
        let profile: Vec<Vec2> = angles
            .iter()
            .map(|&a| Vec2::new(if a == PI { 0.0 } else { a.sin() }, -a.cos()))
            .collect();
        for (p, n) in profile.iter().zip(profile_normals(&profile)) {
            assert!((n - *p).length() < 1e-5, "normal {n} at {p}");
        }
        let m = revolution(&profile, 12);
        for (p, n) in m.positions.iter().zip(&m.normals) {
            assert!((*n - *p).length() < 1e-5, "normal {n} at {p}");
        }
    }

    #[test]
    fn a_cylinder_profile_has_radial_normals() {
        let profile = [
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 0.5),
            Vec2::new(1.0, 2.0),
        ];
        for n in profile_normals(&profile) {
            assert!((n - Vec2::X).length() < 1e-6, "{n}");
        }
    }
}
