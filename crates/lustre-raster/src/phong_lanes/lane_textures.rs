//! Textured materials on the eight-lane Phong path.
//!
//! A textured lane's material is the material at its point, as the one-pixel path builds
//! it: the texture point from the original triangle's footprint constants
//! ([`TrianglePlane`], made once per triangle by the fragment stage's texture state) at the
//! lane's interpolated world position, computed for all the lanes of one triangle together
//! (`FootprintPlane::at_lanes`, the one-point function's bits), the textures looked up for
//! all the lanes of one material together (`Texture::eval_lanes`: a trilinear image's
//! arithmetic in lanes, the one-point lookup's bits), and the point material from those
//! values in a store of the lane's own ([`PointMaterials`]; one store per lane, so that eight point materials of one scene
//! material are held at once). A point material is the one a rebuild from the looked-up
//! values gives whatever point the store saw before, so the lanes' bytes are the one-pixel
//! path's.

use super::{Batch, LaneLighting, LANES, V};
use crate::fragment::{TrianglePlane, TriangleRef};
use lustre_core::brdf::Brdf;
use lustre_core::material::Material;
use lustre_core::spectrum::Spectrum;
use lustre_core::texture::material::PointMaterials;
use lustre_core::texture::TexPoint;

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
    tri: &[Option<TriangleRef>; LANES],
    len: usize,
    texture: &'m mut LaneTextures,
    materials: &'m [Material],
    p: &V,
) -> ([&'m Material; LANES], [Spectrum; LANES]) {
    let tp = texture_points(material, tri, len, &texture.plane, materials, p);
    let values = texture_values(material, len, materials, &tp);
    let fallback = &materials[material[0]];
    let mut out = [fallback; LANES];
    let mut ambient = [Spectrum::ZERO; LANES];
    let stores = texture.points.iter_mut();
    for (l, store) in stores.enumerate().take(len) {
        let m = &materials[material[l]];
        match (&m.textures, lighting.ambient[material[l]]) {
            (Some(t), _) => {
                let at = store.at_values(t, m, |j, texture| match values[l].get(j) {
                    Some(v) if texture.looks_up_in_lanes() => *v,
                    _ => texture.eval(&tp[l]),
                });
                ambient[l] = (at as &dyn Brdf).ambient(&lighting.set.ctx) * lighting.set.ambient;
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

/// The fewest lanes on one triangle whose texture points are computed together.
const LANES_PER_PLANE: usize = 3;

/// The texture point of each textured lane (the others read the default): the lanes of
/// one original triangle together, from its footprint plane.
#[inline(always)]
fn texture_points(
    material: &[usize; LANES],
    tri: &[Option<TriangleRef>; LANES],
    len: usize,
    plane: &[TrianglePlane; LANES],
    materials: &[Material],
    p: &V,
) -> [TexPoint; LANES] {
    let mut tp = [TexPoint::default(); LANES];
    let mut pending: [bool; LANES] =
        std::array::from_fn(|l| l < len && materials[material[l]].textures.is_some());
    let original = |l: usize| tri[l].map(|t| t.original);
    for l in 0..len {
        if !pending[l] {
            continue;
        }
        let shared = (l..len).filter(|&k| pending[k] && original(k) == original(l));
        match &plane[l] {
            // Three or more lanes on the triangle: together (fewer cost more so).
            TrianglePlane::Plane(fp) if shared.count() >= LANES_PER_PLANE => {
                let all = fp.at_lanes(&p.x, &p.y, &p.z);
                for k in l..len {
                    if pending[k] && original(k) == original(l) {
                        tp[k] = all[k];
                        pending[k] = false;
                    }
                }
            }
            other => {
                tp[l] = other.at(&p.get(l));
                pending[l] = false;
            }
        }
    }
    tp
}

/// The textured parameters whose values [`texture_values`] looks up in lanes, per
/// material; a further parameter is looked up point by point.
const LANE_PARAMS: usize = 8;

/// Each textured lane's values of its material's textured parameters (in lobe order, then
/// parameter order) that look up in lanes (trilinear images; the others are looked up
/// point by point as the point material is built), for the lanes of one material together.
#[inline(always)]
fn texture_values(
    material: &[usize; LANES],
    len: usize,
    materials: &[Material],
    tp: &[TexPoint; LANES],
) -> [[[f64; 3]; LANE_PARAMS]; LANES] {
    let mut values = [[[0.0; 3]; LANE_PARAMS]; LANES];
    let mut pending: [bool; LANES] =
        std::array::from_fn(|l| l < len && materials[material[l]].textures.is_some());
    for l in 0..len {
        let Some(textures) = materials[material[l]]
            .textures
            .as_ref()
            .filter(|_| pending[l])
        else {
            continue;
        };
        let same: [bool; LANES] = std::array::from_fn(|k| pending[k] && material[k] == material[l]);
        let params = textures.lobes.iter().flat_map(|lobe| &lobe.params);
        for (j, param) in params.take(LANE_PARAMS).enumerate() {
            if !param.texture.looks_up_in_lanes() {
                continue;
            }
            let v = param.texture.eval_lanes(tp, &same);
            for k in (0..LANES).filter(|&k| same[k]) {
                values[k][j] = v[k];
            }
        }
        for k in (0..LANES).filter(|&k| same[k]) {
            pending[k] = false;
        }
    }
    values
}
