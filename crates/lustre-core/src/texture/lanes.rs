//! A texture looked up at several points at once (the lanes of a renderer's batch): the
//! texture's kind, a uniform image and a pattern's inputs found once for all of them, then
//! each point's value by the operations of [`Texture::eval`], so each has its bits.

use super::{blend, procedural, TexPoint, Texture};
use crate::lanes::{LANES, M8};

impl Texture {
    /// [`Texture::eval`]'s first `N` channels (`N` <= 3; `N` = 1 is
    /// [`Texture::eval_scalar`]) at `points[l]` for each lane `l` of `active`, into
    /// `out[l]`; the other lanes of `out` are left as they are.
    #[inline]
    pub fn eval_lanes<const N: usize>(
        &self,
        points: &[TexPoint; LANES],
        active: M8,
        out: &mut [[f64; N]; LANES],
    ) {
        match self {
            Texture::Constant(c) => {
                let v = std::array::from_fn(|k| c.rgb[k]);
                active.lanes().for_each(|l| out[l] = v);
            }
            Texture::Image(img) => match img.map.uniform() {
                Some(t) => {
                    let v = std::array::from_fn(|k| t[k] as f64);
                    active.lanes().for_each(|l| out[l] = v);
                }
                None => active
                    .lanes()
                    .for_each(|l| out[l] = img.read::<N>(&points[l])),
            },
            Texture::Checker {
                a,
                b,
                transform,
                filter,
            } => {
                for l in active.lanes() {
                    let w = procedural::checker_weight(&transform.apply(&points[l]), *filter);
                    out[l] = blend::<N>(a, b, w, &points[l]);
                }
            }
            Texture::Grid {
                line,
                fill,
                width,
                transform,
                filter,
            } => {
                for l in active.lanes() {
                    let q = transform.apply(&points[l]);
                    let w = procedural::grid_line_weight(&q, *width, *filter);
                    out[l] = blend::<N>(fill, line, w, &points[l]);
                }
            }
            _ => active
                .lanes()
                .for_each(|l| out[l] = self.eval_channels::<N>(&points[l])),
        }
    }
}
