//! Texture lookups at eight shading points together ([`Texture::eval_lanes`]): a
//! trilinear image's level of detail, tap positions, weights and blends in lanes
//! ([`MipMap::trilinear_lanes`](super::mip::MipMap::trilinear_lanes)), every other node
//! point by point; each lane's value is [`Texture::eval`]'s at its point, bit for bit.

use super::{Filter, TexPoint, Texture};

/// Points looked up together.
pub const LANES: usize = 8;

impl Texture {
    /// Whether [`Texture::eval_lanes`] computes in lanes (a trilinear image); elsewhere it
    /// looks each point up in turn.
    #[inline]
    pub fn looks_up_in_lanes(&self) -> bool {
        matches!(self, Texture::Image(img) if img.filter == Filter::Trilinear)
    }

    /// [`Texture::eval`] at the points of the lanes where `active` is set (the others
    /// read zero).
    #[inline(always)]
    pub fn eval_lanes(&self, p: &[TexPoint; LANES], active: &[bool; LANES]) -> [[f64; 3]; LANES] {
        match self {
            Texture::Image(img) if img.filter == Filter::Trilinear => {
                // As `eval`: the UV transform, then v = 0 at the image's bottom row.
                let q: [TexPoint; LANES] = std::array::from_fn(|i| {
                    let mut q = img.transform.apply(&p[i]);
                    q.uv.y = 1.0 - q.uv.y;
                    q
                });
                img.map.trilinear_lanes(
                    &q.map(|q| q.uv.x),
                    &q.map(|q| q.uv.y),
                    &q.map(|q| q.duv_dx.to_array()),
                    &q.map(|q| q.duv_dy.to_array()),
                    img.wrap,
                    active,
                )
            }
            Texture::Constant(c) => [c.rgb; LANES],
            _ => std::array::from_fn(|i| {
                if active[i] {
                    self.eval(&p[i])
                } else {
                    [0.0; 3]
                }
            }),
        }
    }
}
