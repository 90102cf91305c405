//! A textured material evaluated over eight lanes with its textured parameters as lane
//! values, where every textured lobe's model takes them ([`crate::brdf::Brdf::takes_lane_values`]).
//!
//! The point-material path ([`super::material::PointMaterials`]) gives each textured point
//! a model of its own: it looks the textures up, compares the values with the previous
//! point's and writes the changed ones into the model's slots. A [`LanePlan`] makes no
//! model: each lane's values go from the textures into [`LaneValues`], and the load-time
//! model evaluates with them ([`crate::brdf::Brdf::eval_lanes_with`]), whose contract is the bits of
//! the model `set_slot` makes from the same values, so both paths give the same bytes.
//! RGB mode only (a spectral point's colour carries its texel's spectrum).

use super::material::MaterialTextures;
use super::TexPoint;
use crate::brdf::{EvalContext, LaneValues, ParamKind};
use crate::lanes::{LANES, M8, S8, V8};
use crate::material::Material;

/// Where a material's lane values go: per lobe of the material, the range of its textured
/// parameters in the lane values (empty for an untextured lobe), and each value's slot.
#[derive(Clone, Debug)]
pub struct LanePlan {
    lobes: Vec<std::ops::Range<usize>>,
    slots: Vec<u32>,
    /// Per lane value: a colour (all three channels looked up) or a scalar (channel 0).
    colour: Vec<bool>,
}

impl LanePlan {
    /// The plan for `material`, if it is textured and every textured lobe's model takes
    /// lane values of all of its textured parameters; None otherwise (the point-material
    /// path then shades it).
    pub fn new(material: &Material) -> Option<LanePlan> {
        let textures = material.textures.as_ref()?;
        let mut lobes = vec![0..0; material.lobes.len()];
        let (mut slots, mut colour) = (Vec::new(), Vec::new());
        for tl in &textures.lobes {
            let lobe = material.lobes.get(tl.lobe)?;
            if !lobes[tl.lobe].is_empty() {
                return None;
            }
            let start = slots.len();
            for tp in &tl.params {
                slots.push(lobe.brdf.param_slot(&tp.name)?);
                colour.push(matches!(tp.kind, ParamKind::Color { .. }));
            }
            if !lobe.brdf.takes_lane_values(&slots[start..]) {
                return None;
            }
            lobes[tl.lobe] = start..slots.len();
        }
        Some(LanePlan {
            lobes,
            slots,
            colour,
        })
    }

    /// How many lane values the material has (its textured parameters).
    pub fn len(&self) -> usize {
        self.slots.len()
    }

    pub fn is_empty(&self) -> bool {
        self.slots.is_empty()
    }

    /// The values at `points[l]` of each lane `l` of `active`, into `values` (at least
    /// [`LanePlan::len`] long): each texture looked up over the lanes as the point-material
    /// path looks it up at each (a colour by `Texture::eval`, a scalar by
    /// `Texture::eval_scalar`).
    #[inline]
    pub fn look_up(
        &self,
        textures: &MaterialTextures,
        points: &[TexPoint; LANES],
        active: M8,
        values: &mut [LaneValues],
    ) {
        let params = textures.lobes.iter().flat_map(|tl| tl.params.iter());
        let outs = values.iter_mut().zip(&self.colour);
        for (tp, (out, &colour)) in params.zip(outs) {
            if colour {
                tp.texture.eval_lanes::<3>(points, active, &mut out.lanes);
            } else {
                let mut scalar = [[0.0; 1]; LANES];
                tp.texture.eval_lanes::<1>(points, active, &mut scalar);
                for l in active.lanes() {
                    out.lanes[l] = [scalar[l][0], 0.0, 0.0];
                }
            }
        }
    }

    /// `material`'s `eval_lanes` at the lanes' values (`values` as
    /// [`LanePlan::look_up`] filled them): each lobe weighted and summed as `Material`'s
    /// `eval` sums them, a textured lobe through its model's `eval_lanes_with`.
    #[inline]
    pub fn eval_lanes(
        &self,
        material: &Material,
        values: &mut [LaneValues],
        wo: &V8,
        wi: &V8,
        active: M8,
        ctx: &EvalContext,
    ) -> S8 {
        for (v, &slot) in values.iter_mut().zip(&self.slots) {
            v.slot = slot;
        }
        material.sum_lobes_lanes(|i, l| match self.lobes[i].clone() {
            r if r.is_empty() => l.brdf.eval_lanes(wo, wi, active, ctx),
            r => l.brdf.eval_lanes_with(wo, wi, active, &values[r], ctx),
        })
    }
}
