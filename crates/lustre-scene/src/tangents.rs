//! Tangents from texture coordinates with MikkTSpace (Mikkelsen, "Simulation of Wrinkled
//! Surfaces Revisited", MSc thesis, University of Copenhagen, 2008), through the
//! `bevy_mikktspace` crate (a port of the reference implementation): the frame content tools
//! bake normal maps against, and the direction of increasing u that an anisotropic model's x
//! axis follows.
//!
//! MikkTSpace works per face corner; a mesh here has one tangent per vertex, so the corners'
//! tangents at a vertex are summed (they agree wherever the UVs are continuous; a vertex on a
//! UV seam is split by the loader already) and made orthonormal to the vertex normal by one
//! Gram-Schmidt step. A vertex whose tangent vanishes (degenerate UVs) takes any unit
//! vector perpendicular to its normal.

use lustre_core::math::{Vec2, Vec3};
use lustre_core::mesh::TriangleMesh;

struct Corners<'m> {
    mesh: &'m TriangleMesh,
    uvs: &'m [Vec2],
    sums: Vec<Vec3>,
}

impl bevy_mikktspace::Geometry for Corners<'_> {
    fn num_faces(&self) -> usize {
        self.mesh.indices.len()
    }
    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }
    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.mesh.positions[self.mesh.indices[face][vert] as usize].to_array()
    }
    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        self.mesh.normals[self.mesh.indices[face][vert] as usize].to_array()
    }
    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        self.uvs[self.mesh.indices[face][vert] as usize].to_array()
    }
    fn set_tangent(
        &mut self,
        tangent: Option<bevy_mikktspace::TangentSpace>,
        face: usize,
        vert: usize,
    ) {
        // None: a degenerate corner the algorithm found no value for; it adds nothing.
        let Some(tangent) = tangent else { return };
        let t = Vec3::from_array(tangent.tangent());
        if t.is_finite() {
            self.sums[self.mesh.indices[face][vert] as usize] += t;
        }
    }
}

/// Unit tangents orthogonal to the vertex normals, one per vertex, or None when the mesh
/// has no UVs (or they, its normals or its indices do not match its positions).
pub fn mikktspace_tangents(mesh: &TriangleMesh) -> Option<Vec<Vec3>> {
    let n = mesh.positions.len();
    let uvs = mesh.uvs.as_deref().filter(|u| u.len() == n)?;
    if mesh.normals.len() != n || mesh.indices.iter().flatten().any(|&i| i as usize >= n) {
        return None;
    }
    let mut corners = Corners {
        mesh,
        uvs,
        sums: vec![Vec3::ZERO; n],
    };
    bevy_mikktspace::generate_tangents(&mut corners).ok()?;
    let tangents = corners
        .sums
        .iter()
        .zip(&mesh.normals)
        .map(|(t, nrm)| {
            let nrm = nrm.normalize_or_zero();
            let t = (*t - nrm * nrm.dot(*t)).normalize_or_zero();
            if t != Vec3::ZERO && t.is_finite() {
                t
            } else {
                nrm.any_orthonormal_vector()
            }
        })
        .collect();
    Some(tangents)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tangents_are_unit_and_orthogonal_to_the_normals_and_follow_u() {
        let mut sphere = crate::shapes::uv_sphere(1.0, 24, 12);
        let analytic = sphere.tangents.take().unwrap();
        let t = mikktspace_tangents(&sphere).unwrap();
        let mut max_dot = 0f32;
        for ((t, n), (a, p)) in t
            .iter()
            .zip(&sphere.normals)
            .zip(analytic.iter().zip(&sphere.positions))
        {
            assert!((t.length() - 1.0).abs() < 1e-5);
            max_dot = max_dot.max(t.dot(*n).abs());
            // Away from the poles MikkTSpace's u direction is the longitude tangent.
            if p.z.abs() < 0.9 {
                assert!(t.dot(*a) > 0.99, "{t} vs {a} at {p}");
            }
        }
        assert!(max_dot < 1e-5, "{max_dot}");
    }

    #[test]
    fn a_mesh_without_uvs_has_none() {
        let mut quad = crate::shapes::quad(Vec2::ONE);
        quad.uvs = None;
        assert!(mikktspace_tangents(&quad).is_none());
    }
}
