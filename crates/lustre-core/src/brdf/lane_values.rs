//! Per-lane values of a model's textured parameters, for [`super::Brdf::eval_lanes_with`].

use crate::lanes::LANES;

/// One slot's value in each of eight lanes: the slot of [`super::Brdf::param_slot`] and,
/// per lane, the value a texture gives the parameter at that lane's point, as
/// [`crate::texture::Texture::eval`] gives it (a `Float` parameter in channel 0, a `Color`
/// in all three; lanes outside the evaluation's mask are unspecified).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LaneValues {
    pub slot: u32,
    pub lanes: [[f64; 3]; LANES],
}

impl LaneValues {
    pub fn new(slot: u32) -> LaneValues {
        LaneValues {
            slot,
            lanes: [[0.0; 3]; LANES],
        }
    }
}
