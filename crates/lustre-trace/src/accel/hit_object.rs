//! Which scene object a hit lies on, without rebuilding its surface: the wavefront
//! integrator bins its hits by material before shading them (see `wavefront/`).

use super::{Accel, Hit, Shape, NO_OBJECT};

impl Accel {
    /// The scene object (index into `scene.objects`) a hit lies on, or None for an area
    /// light's analytic shape. The same object as [`Accel::surface`]'s `object`.
    #[inline]
    pub fn object_of(&self, hit: &Hit) -> Option<usize> {
        let inst = &self.instances[hit.inst as usize];
        match inst.shape {
            Shape::Mesh { blas } => {
                let (o, _) = self.blas[blas as usize].ids[hit.slot as usize];
                Some(if o == NO_OBJECT { inst.object } else { o } as usize)
            }
            _ => None,
        }
    }
}
