//! Shape generators: tessellated meshes in object space with exact normals.
//!
//! Conventions shared by every shape: the z axis is the shape's axis (sphere poles, cylinder,
//! cone and surface-of-revolution axis, the teapot's up), triangles wind counter-clockwise
//! seen from outside, and the normals point outward. Points that coincide (a seam, a pole,
//! a cap's rim) are computed with the same arithmetic so they coincide bit for bit, which
//! keeps closed shapes watertight when their positions are welded.

use lustre_core::math::{Vec2, Vec3};
use lustre_core::mesh::TriangleMesh;
use std::f32::consts::PI;

/// (cos, sin) of the angle 2 pi i / n, exact at the seam (i = n gives the values of i = 0).
fn ring(i: u32, n: u32) -> (f32, f32) {
    let phi = 2.0 * PI * (i % n) as f32 / n as f32;
    (phi.cos(), phi.sin())
}

/// A UV sphere centred at the origin: `segments_u` around the z axis (longitude) and
/// `segments_v` from pole to pole (latitude), so 2 * u * (v - 1) triangles. Normals are the
/// exact sphere normals; tangents follow the longitude direction.
pub fn uv_sphere(radius: f32, segments_u: u32, segments_v: u32) -> TriangleMesh {
    let (nu, nv) = (segments_u.max(3), segments_v.max(2));
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    let mut tangents = Vec::new();
    let mut uvs = Vec::new();
    for j in 0..=nv {
        // Exact poles: sin(pi) is not 0 in floating point.
        let (sin_theta, cos_theta) = match j {
            0 => (0.0, 1.0),
            _ if j == nv => (0.0, -1.0),
            _ => (PI * j as f32 / nv as f32).sin_cos(),
        };
        for i in 0..=nu {
            let (cos_phi, sin_phi) = ring(i, nu);
            let n = Vec3::new(sin_theta * cos_phi, sin_theta * sin_phi, cos_theta);
            positions.push(n * radius);
            normals.push(n);
            tangents.push(Vec3::new(-sin_phi, cos_phi, 0.0));
            uvs.push(Vec2::new(i as f32 / nu as f32, j as f32 / nv as f32));
        }
    }
    let row = nu + 1;
    let mut indices = Vec::new();
    for j in 0..nv {
        for i in 0..nu {
            let a = j * row + i;
            let b = a + 1;
            let c = a + row;
            let d = c + 1;
            // Counter-clockwise seen from outside (theta grows toward -z, phi toward +y).
            if j != 0 {
                indices.push([a, c, b]);
            }
            if j != nv - 1 {
                indices.push([b, c, d]);
            }
        }
    }
    TriangleMesh {
        positions,
        normals,
        tangents: Some(tangents),
        uvs: Some(uvs),
        indices,
    }
}

/// Append one flat rectangle: centre `c`, half-extent vectors `u` and `v` with `u x v`
/// along the outward normal.
fn push_rect(mesh: &mut TriangleMesh, c: Vec3, u: Vec3, v: Vec3) {
    let n = u.cross(v).normalize();
    let base = mesh.positions.len() as u32;
    let corners = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)];
    for (s, t) in corners {
        mesh.positions.push(c + u * s + v * t);
        mesh.normals.push(n);
        if let Some(uvs) = &mut mesh.uvs {
            uvs.push(Vec2::new((s + 1.0) * 0.5, (t + 1.0) * 0.5));
        }
        if let Some(tangents) = &mut mesh.tangents {
            tangents.push(u.normalize());
        }
    }
    mesh.indices.push([base, base + 1, base + 2]);
    mesh.indices.push([base, base + 2, base + 3]);
}

fn empty_with_uvs() -> TriangleMesh {
    TriangleMesh {
        tangents: Some(Vec::new()),
        uvs: Some(Vec::new()),
        ..TriangleMesh::default()
    }
}

/// A rectangle in the xy plane centred at the origin, `size.x` by `size.y`, facing +z.
pub fn quad(size: Vec2) -> TriangleMesh {
    let mut m = empty_with_uvs();
    push_rect(
        &mut m,
        Vec3::ZERO,
        Vec3::X * (0.5 * size.x),
        Vec3::Y * (0.5 * size.y),
    );
    m
}

/// An axis-aligned box centred at the origin with edge lengths `size`: 6 faces of 4
/// vertices with flat outward normals.
pub fn cuboid(size: Vec3) -> TriangleMesh {
    let h = size * 0.5;
    let (x, y, z) = (Vec3::X * h.x, Vec3::Y * h.y, Vec3::Z * h.z);
    let mut m = empty_with_uvs();
    push_rect(&mut m, x, y, z); // +x
    push_rect(&mut m, -x, z, y); // -x
    push_rect(&mut m, y, z, x); // +y
    push_rect(&mut m, -y, x, z); // -y
    push_rect(&mut m, z, x, y); // +z
    push_rect(&mut m, -z, y, x); // -z
    m
}

/// A flat disc of the given radius at height `z`, facing +z (`up`) or -z, as a fan.
/// Its UVs map the disc's bounding square to [0, 1]^2 (u along +x, v along +y).
fn push_cap(mesh: &mut TriangleMesh, radius: f32, z: f32, segments: u32, up: bool) {
    let n = if up { Vec3::Z } else { -Vec3::Z };
    let centre = mesh.positions.len() as u32;
    mesh.positions.push(Vec3::new(0.0, 0.0, z));
    mesh.normals.push(n);
    if let Some(uvs) = &mut mesh.uvs {
        uvs.push(Vec2::splat(0.5));
    }
    for i in 0..segments {
        let (c, s) = ring(i, segments);
        mesh.positions.push(Vec3::new(radius * c, radius * s, z));
        mesh.normals.push(n);
        if let Some(uvs) = &mut mesh.uvs {
            uvs.push(Vec2::new(0.5 + 0.5 * c, 0.5 + 0.5 * s));
        }
    }
    for i in 0..segments {
        let a = centre + 1 + i;
        let b = centre + 1 + (i + 1) % segments;
        mesh.indices
            .push(if up { [centre, a, b] } else { [centre, b, a] });
    }
}

/// A cylinder around the z axis from z = 0 to z = `height`, with optional flat caps.
/// UVs: u = angle / 2 pi from +x, v = z / height on the side; the caps map their bounding
/// square to [0, 1]^2.
pub fn cylinder(radius: f32, height: f32, segments: u32, caps: bool) -> TriangleMesh {
    cone_frustum(radius, radius, height, segments, caps)
}

/// A cone around the z axis with its base (radius `radius`) at z = 0 and its apex at
/// z = `height`, with an optional base cap.
pub fn cone(radius: f32, height: f32, segments: u32, caps: bool) -> TriangleMesh {
    cone_frustum(radius, 0.0, height, segments, caps)
}

/// A truncated cone from radius `r0` at z = 0 to `r1` at z = `height`.
fn cone_frustum(r0: f32, r1: f32, height: f32, segments: u32, caps: bool) -> TriangleMesh {
    let n = segments.max(3);
    // UVs of the side: u = i / segments around the axis from +x, v = z / height.
    let mut m = TriangleMesh {
        uvs: Some(Vec::new()),
        ..TriangleMesh::default()
    };
    // Side normal: perpendicular to the slanted edge (r1 - r0, height) in the (r, z) plane.
    let (nr, nz) = (height, r0 - r1);
    let len = (nr * nr + nz * nz).sqrt().max(f32::MIN_POSITIVE);
    let (nr, nz) = (nr / len, nz / len);
    for i in 0..=n {
        // At the apex each segment gets its own vertex, with the normal of the segment's
        // middle, so the tip is not smeared into one averaged normal.
        let (c, s) = ring(i, n);
        for (r, z) in [(r0, 0.0), (r1, height)] {
            let (nc, ns) = if r == 0.0 {
                let mid = 2.0 * PI * (i as f32 + 0.5) / n as f32;
                (mid.cos(), mid.sin())
            } else {
                (c, s)
            };
            m.positions.push(Vec3::new(r * c, r * s, z));
            m.normals.push(Vec3::new(nr * nc, nr * ns, nz));
            if let Some(uvs) = &mut m.uvs {
                uvs.push(Vec2::new(
                    i as f32 / n as f32,
                    if z == 0.0 { 0.0 } else { 1.0 },
                ));
            }
        }
    }
    for i in 0..n {
        let (a, b) = (2 * i, 2 * i + 1); // bottom, top at segment i
        let (c, d) = (a + 2, b + 2); // bottom, top at segment i + 1
        if r0 > 0.0 {
            m.indices.push([a, c, b]);
        }
        if r1 > 0.0 || r0 == 0.0 {
            m.indices.push([b, c, d]);
        }
    }
    if caps {
        if r0 > 0.0 {
            push_cap(&mut m, r0, 0.0, n, false);
        }
        if r1 > 0.0 {
            push_cap(&mut m, r1, height, n, true);
        }
    }
    m
}

/// A surface of revolution: the 2D profile `[(r, z), ...]` swept around the z axis.
/// Walking the profile upward on the outside of a shape makes the normals point outward
/// (generally: the normal is on the right of the profile's direction in the (r, z) plane).
/// Normals are left for [`crate::normals::compute_normals`], so sharp corners of the
/// profile (a goblet's rim) can stay sharp.
pub fn revolution(profile: &[Vec2], segments: u32) -> TriangleMesh {
    let n = segments.max(3);
    let mut m = TriangleMesh {
        uvs: Some(Vec::new()),
        ..TriangleMesh::default()
    };
    let rows = profile.len() as u32;
    for (k, p) in profile.iter().enumerate() {
        for i in 0..=n {
            let (c, s) = ring(i, n);
            m.positions.push(Vec3::new(p.x * c, p.x * s, p.y));
            m.normals.push(Vec3::ZERO);
            if let Some(uvs) = &mut m.uvs {
                uvs.push(Vec2::new(
                    i as f32 / n as f32,
                    k as f32 / (rows.max(2) - 1) as f32,
                ));
            }
        }
    }
    let row = n + 1;
    for k in 0..rows.saturating_sub(1) {
        for i in 0..n {
            let a = k * row + i;
            let (b, c, d) = (a + 1, a + row, a + row + 1);
            m.indices.push([a, b, d]);
            m.indices.push([a, d, c]);
        }
    }
    m
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::normals::{clean, weld_positions};
    use std::collections::HashMap;

    /// Watertight and consistently wound: after welding positions, every directed edge
    /// appears exactly once and its reverse exactly once.
    pub(crate) fn assert_watertight(m: &TriangleMesh) {
        let w = weld_positions(&m.positions);
        let mut directed: HashMap<(usize, usize), u32> = HashMap::new();
        for t in &m.indices {
            for k in 0..3 {
                let (a, b) = (w[t[k] as usize], w[t[(k + 1) % 3] as usize]);
                *directed.entry((a, b)).or_default() += 1;
            }
        }
        for (&(a, b), &count) in &directed {
            assert_eq!(count, 1, "edge {a}->{b} used {count} times");
            assert_eq!(directed.get(&(b, a)), Some(&1), "edge {a}->{b} is a border");
        }
    }

    /// Every face normal points away from the given centre and agrees with its vertex normals.
    pub(crate) fn assert_outward(m: &TriangleMesh, centre: Vec3) {
        for t in 0..m.triangle_count() {
            let n = m.face_normal_area(t);
            let [a, b, c] = m.indices[t].map(|v| v as usize);
            let centroid = (m.positions[a] + m.positions[b] + m.positions[c]) / 3.0;
            assert!(n.dot(centroid - centre) > 0.0, "triangle {t} faces inward");
            for v in [a, b, c] {
                assert!(m.normals[v].dot(n) > 0.0, "vertex normal of {v} disagrees");
            }
        }
    }

    #[test]
    fn uv_sphere_counts_and_winding() {
        let m = uv_sphere(0.45, 140, 70);
        assert_eq!(m.triangle_count(), 2 * 140 * 69);
        assert_outward(&m, Vec3::ZERO);
        assert_watertight(&m);
    }

    #[test]
    fn box_is_watertight_and_outward() {
        let m = cuboid(Vec3::new(1.0, 2.0, 3.0));
        assert_eq!(m.positions.len(), 24);
        assert_eq!(m.triangle_count(), 12);
        assert_outward(&m, Vec3::ZERO);
        assert_watertight(&m);
        let (lo, hi) = m.bounds();
        assert_eq!(hi - lo, Vec3::new(1.0, 2.0, 3.0));
    }

    #[test]
    fn cylinder_with_caps_is_watertight() {
        let m = cylinder(0.5, 2.0, 24, true);
        assert_outward(&m, Vec3::new(0.0, 0.0, 1.0));
        assert_watertight(&m);
        let open = cylinder(0.5, 2.0, 24, false);
        assert_eq!(open.triangle_count(), 48);
    }

    #[test]
    fn cone_with_cap_is_watertight() {
        let mut m = cone(1.0, 2.0, 16, true);
        clean(&mut m);
        assert_outward(&m, Vec3::new(0.0, 0.0, 0.5));
        assert_watertight(&m);
    }

    #[test]
    fn quad_faces_plus_z() {
        let m = quad(Vec2::new(2.0, 4.0));
        for t in 0..2 {
            assert!(m.face_normal_area(t).normalize().abs_diff_eq(Vec3::Z, 1e-6));
        }
        assert_eq!(
            m.bounds(),
            (Vec3::new(-1.0, -2.0, 0.0), Vec3::new(1.0, 2.0, 0.0))
        );
    }

    #[test]
    fn revolution_of_a_closed_profile_is_watertight() {
        // A capsule-like profile from the bottom pole to the top pole: closed.
        let profile = [
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.0, 1.0),
        ];
        let mut m = revolution(&profile, 20);
        clean(&mut m);
        let m = crate::normals::compute_normals(
            &m,
            crate::normals::Weighting::Angle,
            30f32.to_radians(),
        );
        assert_outward(&m, Vec3::new(0.0, 0.0, 0.5));
        assert_watertight(&m);
    }
}
