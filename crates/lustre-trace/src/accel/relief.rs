//! The triangle of a hit as a normal or bump map reads it
//! (`lustre_core::texture::relief`): world corners, UVs and vertex tangents.

use super::{Accel, Hit};
use lustre_core::texture::relief::ReliefTriangle;

impl Accel {
    /// The hit's triangle with its UVs and, where the mesh has them, its world-space unit
    /// vertex tangents; None where the hit is not on a mesh with UVs.
    pub fn relief_triangle(&self, hit: &Hit) -> Option<ReliefTriangle> {
        let tri = self.uv_triangle(hit)?;
        let inst = self.instances.get(hit.inst as usize)?;
        let super::Shape::Mesh { blas } = inst.shape else {
            return None;
        };
        let (o, prim) = *self.blas.get(blas as usize)?.ids.get(hit.slot as usize)?;
        let object = if o == super::NO_OBJECT {
            inst.object
        } else {
            o
        } as usize;
        let mesh = self.meshes.get(object)?;
        let xf = self.objects.get(object)?;
        let tangents = mesh.tangents.as_ref().and_then(|t| {
            let idx = mesh.indices.get(prim as usize)?;
            let t = idx.map(|i| t.get(i as usize).copied());
            match t {
                [Some(a), Some(b), Some(c)] => {
                    Some([a, b, c].map(|v| xf.to_world.transform_vector3(v).normalize_or_zero()))
                }
                _ => None,
            }
        });
        Some(ReliefTriangle {
            p: tri.p,
            uv: tri.uv,
            tangents,
        })
    }
}
