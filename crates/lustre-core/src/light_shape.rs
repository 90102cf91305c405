//! An area light's shape, checked and prepared once: the one conversion of
//! [`crate::light::AreaShape`] that every renderer builds on (the tracer's intersection
//! structure and light sampler, the raster's area-light cells), so a light one part never
//! chooses is never hit or lit from by another.
//!
//! A shape with no area or a non-finite coordinate (a scene built in code can hold one; the
//! scene loader refuses them) is `None`: it neither emits nor blocks light.

use crate::light::AreaShape;
use glam::Vec3;
use std::f32::consts::PI;

/// A light's surface with what both users derive from it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightShape {
    /// The parallelogram `corner + s eu + t ev`, s, t in [0, 1].
    Quad {
        corner: Vec3,
        eu: Vec3,
        ev: Vec3,
        /// eu x ev, unnormalised.
        cross: Vec3,
        /// |eu x ev|.
        area: f32,
    },
    /// A disc of unit `normal`.
    Disc {
        center: Vec3,
        normal: Vec3,
        radius: f32,
        area: f32,
    },
    Sphere {
        center: Vec3,
        radius: f32,
    },
    /// Every triangle of the scene object with this index (checked against the scene by
    /// its users, who hold the meshes).
    Mesh {
        object: usize,
    },
}

impl LightShape {
    /// The shape prepared, or `None` when it is degenerate.
    pub fn of(shape: &AreaShape) -> Option<LightShape> {
        match *shape {
            AreaShape::Quad {
                corner,
                edge_u,
                edge_v,
            } => {
                let cross = edge_u.cross(edge_v);
                let area = cross.length();
                let finite = corner.is_finite() && edge_u.is_finite() && edge_v.is_finite();
                (area > 0.0 && area.is_finite() && finite).then_some(LightShape::Quad {
                    corner,
                    eu: edge_u,
                    ev: edge_v,
                    cross,
                    area,
                })
            }
            AreaShape::Disc {
                center,
                normal,
                radius,
            } => {
                let normal = normal.normalize_or_zero();
                let ok = radius > 0.0 && radius.is_finite() && normal != Vec3::ZERO;
                (ok && center.is_finite()).then_some(LightShape::Disc {
                    center,
                    normal,
                    radius,
                    area: PI * radius * radius,
                })
            }
            AreaShape::Sphere { center, radius } => {
                let ok = radius > 0.0 && radius.is_finite() && center.is_finite();
                ok.then_some(LightShape::Sphere { center, radius })
            }
            AreaShape::Mesh { object } => Some(LightShape::Mesh { object }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn degenerate_shapes_are_no_lights() {
        let z = Vec3::ZERO;
        let (x, y) = (Vec3::X, Vec3::Y);
        let bad = [
            AreaShape::Quad {
                corner: z,
                edge_u: x,
                edge_v: 2.0 * x,
            },
            AreaShape::Quad {
                corner: Vec3::new(f32::NAN, 0.0, 0.0),
                edge_u: x,
                edge_v: y,
            },
            AreaShape::Disc {
                center: z,
                normal: z,
                radius: 1.0,
            },
            AreaShape::Disc {
                center: z,
                normal: y,
                radius: 0.0,
            },
            AreaShape::Sphere {
                center: z,
                radius: f32::INFINITY,
            },
        ];
        for s in &bad {
            assert_eq!(LightShape::of(s), None, "{s:?}");
        }
        let quad = LightShape::of(&AreaShape::Quad {
            corner: z,
            edge_u: 2.0 * x,
            edge_v: 3.0 * y,
        });
        assert!(matches!(quad, Some(LightShape::Quad { area, .. }) if area == 6.0));
        let disc = LightShape::of(&AreaShape::Disc {
            center: z,
            normal: 4.0 * y,
            radius: 2.0,
        });
        assert!(matches!(disc, Some(LightShape::Disc { normal, .. }) if normal == y));
    }
}
