//! # Two-sided surfaces: which side of a surface a viewer sees
//!
//! Lustre's surfaces are two-sided: a triangle's winding is arbitrary (meshes from files
//! disagree about it), so a surface is shaded on whichever side it is seen from, with the
//! same material. This module is the one rule every renderer applies (the raster per pixel,
//! the tracer at every path vertex, the lighting functions of [`crate::shading`] and
//! [`crate::ibl`] on the frame they are given):
//!
//! 1. The **geometric** normal `ng` decides the side: it is flipped to face the viewer
//!    direction `wo`. The interpolated (shading) normal alone cannot decide it: near a
//!    silhouette the rim's vertex normals point past the eye, so a shading normal can face
//!    away from the viewer while its triangle faces it, and judging by it would light the
//!    far side (a dark pixel on a lit rim).
//! 2. The **shading** normal `n` is taken on the same side as the oriented `ng`.
//! 3. If it still faces away from the viewer (or within [`MIN_VIEW_COSINE`] of the
//!    tangent plane), it is tilted toward the viewer until `n . wo = MIN_VIEW_COSINE`, so a
//!    reflection model always sees its view direction in the upper hemisphere.
//!
//! A surface whose shading normal is its geometric normal (flat shading, a plane) reduces
//! to a flip; [`frame_facing`] is that case for a whole shading frame.

use crate::math::{Frame, Vec3};

/// The smallest cosine between a shading normal and the direction to the viewer.
pub const MIN_VIEW_COSINE: f32 = 1e-3;

/// Orient a point's normals to the side of the surface the viewer sees (rules 1-3 of the
/// module page). `n`: unit shading normal, `ng`: unit geometric normal, `wo`: unit
/// direction toward the viewer. Returns (shading normal, geometric normal), both on the
/// viewer's side; the shading normal falls back to the geometric one if the tilt degenerates.
#[inline]
pub fn facing_viewer(n: Vec3, ng: Vec3, wo: Vec3) -> (Vec3, Vec3) {
    let ng = if ng.dot(wo) < 0.0 { -ng } else { ng };
    let n = if n.dot(ng) < 0.0 { -n } else { n };
    let cos = n.dot(wo);
    if cos >= MIN_VIEW_COSINE {
        return (n, ng);
    }
    let tilted = (n + (MIN_VIEW_COSINE - cos) * wo).normalize_or_zero();
    (if tilted == Vec3::ZERO { ng } else { tilted }, ng)
}

/// A shading frame on the viewer's side: flipped (normal and bitangent, so it stays
/// right-handed) when its normal faces away from `wo`. This is [`facing_viewer`] for a
/// frame whose normal is taken as its own geometric normal: callers that know a separate
/// geometric normal orient with [`facing_viewer`] first, and the frame then faces already.
#[inline]
pub fn frame_facing(frame: &Frame, wo: Vec3) -> Frame {
    if wo.dot(frame.n) < 0.0 {
        Frame {
            s: frame.s,
            t: -frame.t,
            n: -frame.n,
        }
    } else {
        *frame
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_back_facing_surface_is_shaded_on_the_viewers_side() {
        let wo = Vec3::new(0.0, 0.0, 1.0);
        let (n, ng) = facing_viewer(-Vec3::Z, -Vec3::Z, wo);
        assert_eq!((n, ng), (Vec3::Z, Vec3::Z));
        // Already facing: unchanged, to the bit.
        let n0 = Vec3::new(0.3, 0.0, 1.0).normalize();
        assert_eq!(facing_viewer(n0, Vec3::Z, wo), (n0, Vec3::Z));
    }

    #[test]
    fn the_geometric_normal_decides_the_side_and_a_rim_normal_is_tilted() {
        // A rim pixel: the triangle faces the viewer, its shading normal points past it.
        let wo = Vec3::Z;
        let ng = Vec3::new(0.0, 0.6, 0.8);
        let n = Vec3::new(0.0, 0.999, -0.045).normalize();
        let (ns, g) = facing_viewer(n, ng, wo);
        assert_eq!(g, ng);
        assert!((ns.dot(wo) - MIN_VIEW_COSINE).abs() < 1e-5, "{ns}");
        assert!(ns.y > 0.99, "tilted, not flipped: {ns}");
        // Judged by itself the normal would have been flipped to the far side.
        assert!((-n).dot(wo) > 0.0);
    }

    #[test]
    fn a_frame_facing_away_is_flipped_and_stays_right_handed() {
        let f = Frame::from_normal(Vec3::new(0.2, -0.3, -0.9).normalize());
        let g = frame_facing(&f, Vec3::Z);
        assert!(g.n.dot(Vec3::Z) > 0.0);
        assert!((g.s.cross(g.t) - g.n).length() < 1e-5);
        assert_eq!(frame_facing(&g, Vec3::Z).n, g.n);
    }
}
