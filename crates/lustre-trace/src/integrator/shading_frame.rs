//! The frames a path vertex is shaded in: the surface's own (shading normal and tangent,
//! replaced by a normal or bump map's), and the one its models are evaluated in, made
//! two-sided by the rule of `lustre_core::two_sided` or, for a transmitting material, turned
//! outward (transmission.rs).

use super::Tracer;
use crate::accel::{Hit, Surface};
use crate::transmission::outward_frame;
use glam::Vec3;
use lustre_core::material::Material;
use lustre_core::math::Frame;
use lustre_core::texture::footprint::UvTriangle;
use lustre_core::texture::relief::Relief;
use lustre_core::two_sided::{facing_viewer, frame_facing, MIN_VIEW_COSINE};

impl Tracer<'_> {
    /// `(base, frame)` at the surface point `s` of `hit`, seen along `wo` (toward the
    /// viewer): `base` is the surface's frame after any relief map, `frame` the one the
    /// material is evaluated in. Always inlined into the vertex (a call there costs the
    /// spills of its live values); the relief map's frame is a call.
    #[inline(always)]
    pub(super) fn shading_frames(
        &self,
        material: &Material,
        hit: &Hit,
        s: &Surface,
        wo: Vec3,
        transmissive: bool,
    ) -> (Frame, Frame) {
        let base = match s.tangent {
            Some(t) => Frame::from_normal_tangent(s.ns, t),
            None => Frame::from_normal(s.ns),
        };
        // A normal or bump map replaces the frame (it then faces the viewer); light from
        // below the geometric surface is rejected below whatever the frame (`usable` in
        // the integrator).
        let base = match &material.relief {
            Some(relief) => self.relief_frame(relief, hit, s, wo, base),
            None => base,
        };
        // Two-sided: the rule of lustre_core::two_sided, the raster's too. The geometric
        // side of the viewer decides which directions are reflection; the shading normal
        // is taken on that side and, at a silhouette, tilted until it faces the viewer.
        let frame = if transmissive {
            outward_frame(base, s.ng)
        } else {
            viewer_frame(&base, s.ng, s.tangent, wo)
        };
        (base, frame)
    }

    /// The frame of a normal or bump map at `s`, or `base` where the hit has no relief
    /// triangle or the map gives no frame.
    #[inline(never)]
    fn relief_frame(
        &self,
        relief: &Relief,
        hit: &Hit,
        s: &Surface,
        wo: Vec3,
        base: Frame,
    ) -> Frame {
        let Some(tri) = self.accel.relief_triangle(hit) else {
            return base;
        };
        let tp = self.footprint.at(
            &UvTriangle {
                p: tri.p,
                uv: tri.uv,
            },
            s.p,
        );
        relief
            .shading_frame(&tp, &tri, s.p, &base, s.ng, wo)
            .unwrap_or(base)
    }
}

/// The frame a reflecting material is evaluated in at a point of frame `base` (its
/// shading normal `base.n`, `tangent` the surface's if it has one) and geometric normal
/// `ng`, seen along `wo`: [`viewer_frame_by_rule`], with the common flat-shaded case taken
/// without its call (the same bits, tested).
#[inline(always)]
fn viewer_frame(base: &Frame, ng: Vec3, tangent: Option<Vec3>, wo: Vec3) -> Frame {
    if base.n == ng && wo.dot(base.n).abs() >= MIN_VIEW_COSINE {
        // A flat-shaded point (its shading normal the geometric one) seen above the grazing
        // limit: `facing_viewer` turns both normals to the viewer and returns the shading
        // normal unchanged but for its sign (its cosine is this one's magnitude), so the
        // frame is the rule's first arm.
        frame_facing(base, wo)
    } else {
        viewer_frame_by_rule(base, ng, tangent, wo)
    }
}

/// The rule of `lustre_core::two_sided`, the raster's too: the geometric side of the viewer
/// decides which directions are reflection; the shading normal is taken on that side and,
/// at a silhouette, tilted until it faces the viewer.
#[inline(always)]
fn viewer_frame_by_rule(base: &Frame, ng: Vec3, tangent: Option<Vec3>, wo: Vec3) -> Frame {
    match facing_viewer(base.n, ng, wo).0 {
        n if n == base.n || n == -base.n => frame_facing(base, wo),
        n => match tangent {
            Some(t) => Frame::from_normal_tangent(n, t),
            None => Frame::from_normal(n),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use lustre_core::sampling::Rng;

    fn unit(rng: &mut Rng) -> Vec3 {
        Vec3::new(
            rng.uniform() * 2.0 - 1.0,
            rng.uniform() * 2.0 - 1.0,
            rng.uniform() * 2.0 - 1.0,
        )
        .normalize()
    }

    /// The flat-shaded shortcut gives the rule's frame bit for bit: flat and smooth points,
    /// with and without tangents, seen from both sides, at grazing angles and at the limit.
    #[test]
    fn the_flat_shortcut_is_the_rules_frame_bit_for_bit() {
        let bits = |f: Frame| [f.s, f.t, f.n].map(|v| v.to_array().map(f32::to_bits));
        let mut rng = Rng::new(24, 11);
        for k in 0..20_000 {
            let ng = match k % 5 {
                0 => Vec3::Y,
                1 => -Vec3::Z,
                _ => unit(&mut rng),
            };
            let ns = if k % 3 == 0 { unit(&mut rng) } else { ng };
            let tangent = (k % 4 == 0).then(|| unit(&mut rng));
            let base = match tangent {
                Some(t) => Frame::from_normal_tangent(ns, t),
                None => Frame::from_normal(ns),
            };
            let wo = match k % 7 {
                // Grazing: the cosine just below, at and just above the limit, either side.
                0 | 1 => {
                    let c = MIN_VIEW_COSINE * [0.5, 1.0, 1.0001][k % 3];
                    let side = if k % 2 == 0 { 1.0 } else { -1.0 };
                    let along = base.s * (1.0 - c * c).sqrt() + base.n * (c * side);
                    along.normalize()
                }
                _ => unit(&mut rng),
            };
            assert_eq!(
                bits(viewer_frame(&base, ng, tangent, wo)),
                bits(viewer_frame_by_rule(&base, ng, tangent, wo)),
                "ns {ns} ng {ng} wo {wo}"
            );
        }
    }
}
