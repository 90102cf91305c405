//! Textured materials on the eight-lane Phong path.
//!
//! A textured lane's material is the material at its point, as the one-pixel path builds
//! it: the texture point from the original triangle's footprint constants
//! ([`TrianglePlane`], made once per triangle by the fragment stage's texture state) at the
//! lane's interpolated world position, and the point material from a store of the lane's
//! own ([`PointMaterials`]; one store per lane, so that eight point materials of one scene
//! material are held at once). A point material is the one a rebuild from the looked-up
//! values gives whatever point the store saw before, so the lanes' bytes are the one-pixel
//! path's.

use super::{Batch, LaneLighting, LANES, V};
use crate::fragment::TrianglePlane;
use lustre_core::brdf::{Brdf, EvalContext};
use lustre_core::material::Material;
use lustre_core::spectrum::{ColorMode, Spectrum};
use lustre_core::texture::material::PointMaterials;

/// A batch's texture state: per lane, its triangle's footprint constants (read where the
/// lane's material is textured) and its store of point materials.
pub(crate) struct LaneTextures {
    plane: [TrianglePlane; LANES],
    points: [PointMaterials; LANES],
}

impl LaneTextures {
    pub(crate) fn new() -> LaneTextures {
        LaneTextures {
            plane: [TrianglePlane::NoUvs; LANES],
            points: std::array::from_fn(|_| PointMaterials::new()),
        }
    }
}

impl Batch<'_> {
    /// The footprint constants of the last queued pixel's triangle (its material is
    /// textured).
    #[inline]
    pub(crate) fn set_texture_plane(&mut self, plane: TrianglePlane) {
        self.texture.plane[self.len - 1] = plane;
    }
}

/// Each queued lane's material at its point `p` and its ambient term: the scene material
/// and its precomputed ambient where it is uniform, else the point material and its
/// `brdf.ambient() * ambient light` (as `direct_lighting` starts its sum).
#[inline(always)]
pub(super) fn lane_materials<'m>(
    lighting: &LaneLighting,
    material: &[usize; LANES],
    len: usize,
    texture: &'m mut LaneTextures,
    materials: &'m [Material],
    p: &V,
    ctx: &EvalContext,
) -> ([&'m Material; LANES], [Spectrum; LANES]) {
    let fallback = &materials[material[0]];
    let mut out = [fallback; LANES];
    let mut ambient = [Spectrum::ZERO; LANES];
    let stores = texture.points.iter_mut();
    for (l, store) in stores.enumerate().take(len) {
        let m = &materials[material[l]];
        match (&m.textures, lighting.ambient[material[l]]) {
            (Some(t), _) => {
                let tp = texture.plane[l].at(&p.get(l));
                let at = store.at(t, m, &tp, ColorMode::Rgb);
                ambient[l] = (at as &dyn Brdf).ambient(ctx) * lighting.set.ambient;
                out[l] = at;
            }
            (None, a) => {
                ambient[l] = a.unwrap_or(Spectrum::ZERO);
                out[l] = m;
            }
        }
    }
    (out, ambient)
}
