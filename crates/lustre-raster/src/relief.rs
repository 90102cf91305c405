//! Normal and bump maps in the raster: the shading frame of a lit point replaced by the
//! material's relief (`lustre_core::texture::relief`, the one rule both renderers use),
//! read on the original (unclipped) triangle with the camera's footprint, and lit with
//! light from below the geometric surface rejected.
//!
//! Where each mode reads the map: Phong at every pixel; flat at each triangle's centroid
//! (one perturbed normal per triangle, as flat shading has one normal per triangle);
//! Gouraud at each triangle's three corners, whose intensities are interpolated (detail
//! finer than a triangle is lost, as Gouraud loses a highlight between vertices). Fast
//! Phong fits its series to Phong's values, maps included, so it smooths the map over each
//! triangle.

use crate::fragment::TriangleRef;
use crate::{Context, Geometry};
use lustre_core::brdf::Brdf;
use lustre_core::math::{Frame, Vec3};
use lustre_core::spectrum::Spectrum;
use lustre_core::texture::footprint::UvTriangle;
use lustre_core::texture::relief::ReliefTriangle;

/// The perturbed shading frame at world point `p` of `tri` (None where the object's
/// material has no relief, the mesh no UVs, or the map leaves the point as it is).
/// `frame`, `ng` and `wo` as for `Relief::shading_frame`.
pub(crate) fn relief_frame(
    ctx: &Context,
    geo: &Geometry,
    tri: &TriangleRef,
    p: Vec3,
    frame: &Frame,
    ng: Vec3,
    wo: Vec3,
) -> Option<Frame> {
    let o = &geo.objects[tri.object];
    let relief = ctx.scene.materials.get(o.material)?.relief.as_ref()?;
    let mesh = &ctx.scene.objects[o.index].mesh;
    let uvs = mesh.uvs.as_ref()?;
    let idx = mesh.indices.get((tri.original - o.tri_base) as usize)?;
    let world = idx.map(|i| {
        geo.vertices
            .world
            .get((o.vertex_base + i) as usize)
            .copied()
    });
    let uv = idx.map(|i| uvs.get(i as usize).copied());
    let ([Some(a), Some(b), Some(c)], [Some(x), Some(y), Some(z)]) = (world, uv) else {
        return None;
    };
    let tangents = mesh.tangents.as_ref().and_then(|t| {
        let t = idx.map(|i| t.get(i as usize).copied());
        match t {
            [Some(a), Some(b), Some(c)] => {
                Some([a, b, c].map(|v| o.model.transform_vector3(v).normalize_or_zero()))
            }
            _ => None,
        }
    });
    let uv_tri = UvTriangle {
        p: [a, b, c],
        uv: [x, y, z],
    };
    let tp = ctx.footprint.at(&uv_tri, p);
    let relief_tri = ReliefTriangle {
        p: uv_tri.p,
        uv: uv_tri.uv,
        tangents,
    };
    relief.shading_frame(&tp, &relief_tri, p, frame, ng, wo)
}

/// Lighting with a perturbed frame: as `Context::light`, and light from below the
/// geometric surface (`ng` on the viewer's side) rejected.
pub(crate) fn light_above(
    ctx: &Context,
    material: usize,
    brdf: &dyn Brdf,
    p: Vec3,
    ng: Vec3,
    frame: &Frame,
    wo: Vec3,
) -> Spectrum {
    let ng = if ng.dot(wo) < 0.0 { -ng } else { ng };
    match ctx.visibility {
        None => ctx
            .shader
            .shade_material(Some(material), brdf, p, frame, wo, |_, inc| {
                inc.wi.dot(ng) > 0.0
            }),
        Some(visible) => ctx
            .shader
            .shade_material(Some(material), brdf, p, frame, wo, |q, inc| {
                inc.wi.dot(ng) > 0.0 && visible(q, ng, inc)
            }),
    }
}
