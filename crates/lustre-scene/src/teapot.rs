//! The Utah teapot from Martin Newell's 32 bicubic Bézier patches (1975).
//!
//! The patch file (`data/utah_teapot_newell.bpt`, embedded) lists 32 rows of 16 one-based
//! control-point indices, each a row-major 4x4 control net, then the control points. The
//! teapot stands on the xy plane with z up and is 3.15 units tall; this is the original
//! data, without Blinn's 1.3x vertical squash, with the rim, body, handle, spout, lid and
//! bottom. Each patch is evaluated on a (level + 1)^2 grid; normals are computed from the
//! welded triangles (so patch seams are smooth), and the triangles that collapse where
//! several control points coincide (the lid's knob, the bottom's centre) are dropped.

use crate::normals::{clean, compute_normals, Weighting};
use lustre_core::math::{Vec2, Vec3};
use lustre_core::mesh::TriangleMesh;

/// The embedded patch file.
pub const NEWELL_PATCHES: &str = include_str!("../../../data/utah_teapot_newell.bpt");

/// Control nets: each patch is 16 points, row-major 4x4.
pub fn parse_patches(text: &str) -> Result<Vec<[Vec3; 16]>, String> {
    let mut lines = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'));
    let mut next = |what: &str| lines.next().ok_or_else(|| format!("missing {what}"));
    let count_of = |line: &str, what: &str| -> Result<usize, String> {
        line.parse::<usize>()
            .map_err(|_| format!("expected the number of {what}, got '{line}'"))
    };
    let patch_count = count_of(next("patch count")?, "patches")?;
    let mut nets = Vec::with_capacity(patch_count);
    for p in 0..patch_count {
        let line = next("patch row")?;
        let indices: Result<Vec<usize>, _> =
            line.split(',').map(|s| s.trim().parse::<usize>()).collect();
        let indices = indices.map_err(|_| format!("patch {}: bad index list '{line}'", p + 1))?;
        if indices.len() != 16 {
            return Err(format!(
                "patch {} has {} indices, not 16",
                p + 1,
                indices.len()
            ));
        }
        nets.push(indices);
    }
    let point_count = count_of(next("point count")?, "points")?;
    let mut points = Vec::with_capacity(point_count);
    for k in 0..point_count {
        let line = next("control point")?;
        let xyz: Result<Vec<f32>, _> = line.split(',').map(|s| s.trim().parse::<f32>()).collect();
        match xyz.as_deref() {
            Ok([x, y, z]) => points.push(Vec3::new(*x, *y, *z)),
            _ => return Err(format!("control point {}: bad line '{line}'", k + 1)),
        }
    }
    nets.iter()
        .enumerate()
        .map(|(p, idx)| {
            let mut net = [Vec3::ZERO; 16];
            for (slot, &i) in net.iter_mut().zip(idx) {
                *slot = *points
                    .get(i.wrapping_sub(1))
                    .ok_or_else(|| format!("patch {}: index {i} out of range", p + 1))?;
            }
            Ok(net)
        })
        .collect()
}

/// The four cubic Bernstein polynomials at t.
fn bernstein(t: f32) -> [f32; 4] {
    let s = 1.0 - t;
    [s * s * s, 3.0 * t * s * s, 3.0 * t * t * s, t * t * t]
}

fn eval_patch(net: &[Vec3; 16], u: f32, v: f32) -> Vec3 {
    let (bu, bv) = (bernstein(u), bernstein(v));
    let mut p = Vec3::ZERO;
    for (i, wu) in bu.iter().enumerate() {
        for (j, wv) in bv.iter().enumerate() {
            p += net[i * 4 + j] * (wu * wv);
        }
    }
    p
}

/// The teapot tessellated with `level` steps per patch side (so 2 level^2 triangles per
/// patch before the degenerate ones are dropped), smooth normals with a 60° crease.
pub fn teapot(level: u32) -> TriangleMesh {
    let nets = parse_patches(NEWELL_PATCHES).expect("the embedded teapot data is valid");
    tessellate(&nets, level)
}

/// The triangles of one patch whose (n + 1) x (n + 1) vertices, u-major, start at `base`:
/// two per grid cell.
pub(crate) fn push_patch_triangles(m: &mut TriangleMesh, base: u32, n: u32) {
    let row = n + 1;
    for i in 0..n {
        for j in 0..n {
            let a = base + i * row + j;
            let (b, c, d) = (a + 1, a + row, a + row + 1);
            // Newell's nets run so that (a, b, d) (v before u) faces outward.
            m.indices.push([a, b, d]);
            m.indices.push([a, d, c]);
        }
    }
}

/// Tessellate control nets into one mesh.
pub fn tessellate(nets: &[[Vec3; 16]], level: u32) -> TriangleMesh {
    let n = level.max(1);
    // UVs are each patch's own (u, v) in [0, 1]^2: a texture repeats once per patch.
    let mut m = TriangleMesh {
        uvs: Some(Vec::new()),
        ..TriangleMesh::default()
    };
    for net in nets {
        let base = m.positions.len() as u32;
        for i in 0..=n {
            for j in 0..=n {
                let (u, v) = (i as f32 / n as f32, j as f32 / n as f32);
                m.positions.push(eval_patch(net, u, v));
                if let Some(uvs) = &mut m.uvs {
                    uvs.push(Vec2::new(u, v));
                }
            }
        }
        push_patch_triangles(&mut m, base, n);
    }
    m.normals = vec![Vec3::ZERO; m.positions.len()];
    clean(&mut m);
    let mut out = compute_normals(&m, Weighting::Angle, 60f32.to_radians());
    clean(&mut out);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn patch_file_has_32_patches() {
        let nets = parse_patches(NEWELL_PATCHES).unwrap();
        assert_eq!(nets.len(), 32);
    }

    #[test]
    fn teapot_is_sane() {
        let m = teapot(8);
        let (lo, hi) = m.bounds();
        assert!((hi.z - lo.z - 3.15).abs() < 0.01, "height {}", hi.z - lo.z);
        assert!(lo.z.abs() < 1e-4);
        assert!(m.triangle_count() > 32 * 2 * 64 * 9 / 10);
        // Outward: the enclosed volume by the divergence theorem is positive, and the body's
        // vertices (away from handle and spout) have normals pointing away from the z axis.
        let mut volume = 0.0;
        for t in &m.indices {
            let [a, b, c] = t.map(|v| m.positions[v as usize]);
            volume += a.dot(b.cross(c)) / 6.0;
        }
        assert!(volume > 0.0, "teapot volume {volume}");
        let mut body = 0;
        for (p, n) in m.positions.iter().zip(&m.normals) {
            let radial = Vec3::new(p.x, p.y, 0.0);
            if p.x.abs() < 1.0 && radial.length() > 1.0 && p.z > 0.3 && p.z < 2.2 {
                assert!(n.dot(radial) > 0.0, "inward normal {n} at {p}");
                body += 1;
            }
        }
        assert!(body > 50);
        // The knob's top points up, the bottom's centre down.
        let top = m
            .positions
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.z.total_cmp(&b.1.z))
            .unwrap()
            .0;
        assert!(m.normals[top].z > 0.9);
        let bottom = m
            .positions
            .iter()
            .enumerate()
            .filter(|(_, p)| p.z.abs() < 1e-4 && p.truncate().length() < 0.2)
            .map(|(i, _)| i)
            .next()
            .unwrap();
        assert!(m.normals[bottom].z < -0.9);
    }
}
