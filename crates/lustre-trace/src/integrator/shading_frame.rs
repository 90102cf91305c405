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
        } else if base.n == s.ng && wo.dot(base.n).abs() >= MIN_VIEW_COSINE {
            // A flat-shaded point (its shading normal the geometric one) seen above the
            // grazing limit: `facing_viewer` turns both normals to the viewer and returns
            // the shading normal unchanged but for its sign (its cosine is this one's
            // magnitude), so the frame is the next arm's, without the call.
            frame_facing(&base, wo)
        } else {
            match facing_viewer(base.n, s.ng, wo).0 {
                n if n == base.n || n == -base.n => frame_facing(&base, wo),
                n => match s.tangent {
                    Some(t) => Frame::from_normal_tangent(n, t),
                    None => Frame::from_normal(n),
                },
            }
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
