//! Textured materials on the eight-lane Phong path.
//!
//! A textured lane's material is the material at its point, as the one-pixel path builds
//! it: the texture point from the original triangle's footprint constants
//! ([`TrianglePlane`], made once per triangle by the fragment stage's texture state) at the
//! lane's interpolated world position, and the point material from a store of the lane's
//! own ([`PointMaterials`]; one store per lane, so that eight point materials of one scene
//! material are held at once). A point material is the one a rebuild from the looked-up
//! values gives whatever point the store saw before, so the lanes' bytes are the one-pixel
//! path's. A material with a [`LanePlan`] (its models take their textured parameters as
//! lane values, and the scene has no environment, whose term reads a material per lane)
//! makes no point material: the lanes' values are looked up into the batch's
//! [`LaneValues`] and the scene material evaluates with them (`LanePlan::eval_lanes`, the
//! same bits as the point material's `eval`).

use super::{Batch, LaneLighting, LANES, V};
use crate::fragment::TrianglePlane;
use lustre_core::brdf::LaneValues;
use lustre_core::lanes::M8;
use lustre_core::material::Material;
use lustre_core::spectrum::{ColorMode, Spectrum};
use lustre_core::texture::footprint::FootprintPlane;
use lustre_core::texture::lane_material::LanePlan;
use lustre_core::texture::material::PointMaterials;
use lustre_core::texture::TexPoint;

/// A batch's texture state: per lane, its triangle's footprint constants (read where the
/// lane's material is textured) and its store of point materials, and the lanes' values
/// of the textured parameters of materials with a lane plan (grown to the largest plan on
/// first use).
pub(crate) struct LaneTextures {
    plane: [TrianglePlane; LANES],
    points: [PointMaterials; LANES],
    /// The texture points of the lanes whose material has a plan (kept between batches, so
    /// that a batch writes only the lanes it plans).
    at: [TexPoint; LANES],
    values: Vec<LaneValues>,
}

impl LaneTextures {
    pub(crate) fn new() -> LaneTextures {
        LaneTextures {
            plane: [TrianglePlane::NoUvs; LANES],
            points: std::array::from_fn(|_| PointMaterials::new()),
            at: [TexPoint::default(); LANES],
            values: Vec::new(),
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

/// Each queued lane's material at its point `p`, its ambient term, and its lane plan: the
/// scene material, its precomputed ambient and its plan where it is uniform or has a plan
/// (the lane's values then looked up into `texture.values`), else the point material and
/// its `brdf.ambient() * ambient light` (as `direct_lighting` starts its sum); and the
/// lanes' values, for `LanePlan::eval_lanes`.
#[inline(always)]
#[allow(clippy::type_complexity)]
pub(super) fn lane_materials<'m>(
    lighting: &'m LaneLighting,
    material: &[usize; LANES],
    len: usize,
    texture: &'m mut LaneTextures,
    materials: &'m [Material],
    p: &V,
) -> (
    [&'m Material; LANES],
    [Spectrum; LANES],
    [Option<&'m LanePlan>; LANES],
    &'m mut [LaneValues],
) {
    let fallback = &materials[material[0]];
    let mut out = [fallback; LANES];
    let mut ambient = [Spectrum::ZERO; LANES];
    let mut plans = [None; LANES];
    let LaneTextures {
        plane,
        points,
        at,
        values,
    } = texture;
    // The lanes whose material has a plan (their texture points into `at`).
    let mut is_planned = [false; LANES];
    let mut footprint = [FootprintPlane::default(); LANES];
    let mut on_plane = [false; LANES];
    for (l, store) in points.iter_mut().enumerate().take(len) {
        let m = &materials[material[l]];
        let plan = lighting.plans[material[l]].as_ref();
        match (&m.textures, plan) {
            (Some(_), Some(plan)) => {
                // A lane on a triangle with UVs takes its point from the lanes' footprints
                // below.
                match plane[l] {
                    TrianglePlane::Plane(f) => (footprint[l], on_plane[l]) = (f, true),
                    other => at[l] = other.at(&p.get(l)),
                }
                is_planned[l] = true;
                ambient[l] = lighting.ambient[material[l]].unwrap_or(Spectrum::ZERO);
                out[l] = m;
                plans[l] = Some(plan);
            }
            (Some(t), None) => {
                let tp = plane[l].at(&p.get(l));
                let at = store.at(t, m, &tp, ColorMode::Rgb);
                ambient[l] = lighting.set.ambient_term(at);
                out[l] = at;
            }
            (None, _) => {
                ambient[l] = lighting.ambient[material[l]].unwrap_or(Spectrum::ZERO);
                out[l] = m;
            }
        }
    }
    if on_plane.contains(&true) {
        FootprintPlane::at_lanes(&footprint, &p.x, &p.y, &p.z, &on_plane, at);
    }
    // Each planned material's lanes looked up together.
    let mut planned = M8::from_fn(|l| is_planned[l]);
    while let Some(first) = planned.lanes().next() {
        let group = M8::from_fn(|l| material[l] == material[first]) & planned;
        if let (Some(plan), Some(t)) = (plans[first], &materials[material[first]].textures) {
            if values.len() < plan.len() {
                values.resize(plan.len(), LaneValues::new(0));
            }
            plan.look_up(t, at, group, values);
        }
        planned = planned & !group;
    }
    (out, ambient, plans, values)
}

#[cfg(test)]
mod tests {
    use super::*;
    use lustre_core::light::{Falloff, Light, LightKind};
    use lustre_core::math::Vec3;
    use lustre_core::scene::ShadingMode;
    use lustre_core::shading::Shader;
    use lustre_core::spectrum::Rgb;
    use lustre_testkit::built;

    /// The lanes shade textured materials (the `lane_shading` integration tests compare
    /// their bytes with the one-pixel path's), not those with a normal or bump map.
    #[test]
    fn the_lane_path_takes_textured_materials() {
        let cam = built::perspective(Vec3::Z * 3.0, Vec3::ZERO, 1.0, 32, 32);
        let mut textured = built::lambert("textured", [0.5; 3]);
        textured.textures = Some(Default::default());
        let plain = built::lambert("plain", [0.5; 3]);
        let mut bumped = textured.clone();
        bumped.relief = Some(std::sync::Arc::new(
            lustre_core::texture::relief::Relief::Bump {
                texture: lustre_core::texture::Texture::constant([0.5; 3]),
                height: 0.1,
            },
        ));
        let mut s = built::scene(cam, Vec::new(), vec![plain, textured, bumped]);
        s.lights.push(Light {
            name: "key".into(),
            kind: LightKind::Point {
                position: Vec3::ONE,
            },
            color: Rgb::WHITE.into(),
            intensity: 1.0,
            falloff: Falloff::None,
        });
        let shader = Shader::new(&s.lights, s.ambient, s.convention, s.settings.color_mode);
        let lanes = LaneLighting::new(&s, &shader, ShadingMode::Phong, false).unwrap();
        assert!(lanes.accepts(0) && lanes.accepts(1));
        assert!(!lanes.accepts(2) && !lanes.accepts(3));
    }
}
