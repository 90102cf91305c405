//! Flat shading's one intensity per triangle, and Gouraud shading under a normal or bump
//! map (each corner of the original triangle lit with the map's normal), with the small
//! cache both keep per tile.

use super::{barycentrics, face_normal, material_at, TriangleRef};
use crate::tile::NO_TRIANGLE;
use crate::vertex::shading_frame;
use crate::{Context, Geometry};
use lustre_core::brdf::Brdf;
use lustre_core::math::{Frame, Vec3};
use lustre_core::spectrum::Spectrum;
use lustre_core::texture::TexPoint;

/// Flat shading's one intensity per triangle: lighting at the centroid of the original
/// triangle with its face normal (so the pieces of a clipped triangle agree).
pub(super) fn flat_intensity(ctx: &Context, geo: &Geometry, original: u32) -> Spectrum {
    let tri = geo.triangle(ctx, original);
    let obj = &geo.objects[tri.object];
    let centroid = tri.v.iter().map(|&i| tri.verts.world[i]).sum::<Vec3>() / 3.0;
    let material = material_at(ctx, geo, &tri, obj.material, centroid);
    let brdf: &dyn Brdf = material.as_ref();
    let ng = face_normal(&tri, obj.mirrors);
    let frame = Frame::from_normal(ng);
    let wo = ctx.scene.camera.toward_camera(centroid);
    // A normal or bump map is read at the centroid: one perturbed normal per triangle.
    match crate::relief::relief_frame(ctx, geo, &tri, centroid, &frame, ng, wo) {
        Some(perturbed) => {
            crate::relief::light_above(ctx, obj.material, brdf, centroid, ng, &perturbed, wo)
        }
        None => ctx.light(obj.material, brdf, centroid, ng, &frame, wo),
    }
}

/// A small direct-mapped cache of flat intensities, and of the corner intensities of
/// Gouraud triangles under a normal or bump map. Each value is a pure function of the
/// triangle, so caching cannot change the image.
pub(super) struct FlatCache {
    slots: [(u32, Spectrum); 64],
    corners: [(u32, [Spectrum; 3]); 64],
}

impl FlatCache {
    pub(super) fn new() -> FlatCache {
        FlatCache {
            slots: [(NO_TRIANGLE, Spectrum::ZERO); 64],
            corners: [(NO_TRIANGLE, [Spectrum::ZERO; 3]); 64],
        }
    }

    pub(super) fn get(&mut self, original: u32, compute: impl FnOnce() -> Spectrum) -> Spectrum {
        let slot = &mut self.slots[(original as usize) & 63];
        if slot.0 != original {
            *slot = (original, compute());
        }
        slot.1
    }

    fn corners(&mut self, original: u32, compute: impl FnOnce() -> [Spectrum; 3]) -> [Spectrum; 3] {
        let slot = &mut self.corners[(original as usize) & 63];
        if slot.0 != original {
            *slot = (original, compute());
        }
        slot.1
    }
}

/// Gouraud shading under a normal or bump map: each corner of the original triangle lit
/// with the map's normal there (read with the camera's footprint at the corner, in this
/// triangle's tangent frame), where the map perturbs it; elsewhere the vertex's own
/// intensity. A vertex shared by triangles gets one value per triangle: the same on a
/// smooth UV island with MikkTSpace tangents (normal maps), slightly different across
/// edges where the triangles' dp/du differ (bump maps).
fn gouraud_relief_corners(ctx: &Context, geo: &Geometry, original: u32) -> [Spectrum; 3] {
    let tri = geo.triangle(ctx, original);
    let obj = &geo.objects[tri.object];
    let mesh = &ctx.scene.objects[obj.index].mesh;
    let ng = face_normal(&tri, obj.mirrors);
    let verts = tri.verts;
    tri.v.map(|i| {
        let (p, n) = (verts.world[i], verts.normal[i]);
        let uv = mesh
            .uvs
            .as_ref()
            .and_then(|u| u.get(i - obj.vertex_base as usize))
            .copied();
        let material = ctx.scene.materials[obj.material].at_point_in(
            &TexPoint::at(uv.unwrap_or_default()),
            ctx.scene.settings.color_mode,
        );
        let brdf: &dyn Brdf = material.as_ref();
        let tangent = obj.use_tangents.then(|| verts.tangent[i]);
        let frame = shading_frame(n, tangent, obj.use_tangents);
        let wo = ctx.scene.camera.toward_camera(p);
        match crate::relief::relief_frame(ctx, geo, &tri, p, &frame, ng, wo) {
            Some(perturbed) => {
                crate::relief::light_above(ctx, obj.material, brdf, p, ng, &perturbed, wo)
            }
            None => verts.intensity[i],
        }
    })
}

/// The Gouraud colour of a point with weights (b1, b2) of a triangle whose material has a
/// normal or bump map: the original triangle's corner intensities interpolated (a clipped
/// piece finds its weights in the original triangle from the interpolated world point).
pub(super) fn gouraud_relief(
    ctx: &Context,
    geo: &Geometry,
    tri: &TriangleRef,
    b: [f32; 3],
    cache: &mut FlatCache,
) -> Spectrum {
    let c = cache.corners(tri.original, || {
        gouraud_relief_corners(ctx, geo, tri.original)
    });
    let w = if std::ptr::eq(tri.verts, &geo.vertices) {
        b
    } else {
        let p: Vec3 = (0..3).map(|k| tri.verts.world[tri.v[k]] * b[k]).sum();
        let o = geo.triangle(ctx, tri.original);
        let q = o.v.map(|i| o.verts.world[i]);
        barycentrics(q, p).unwrap_or(b)
    };
    c[0] * w[0] + c[1] * w[1] + c[2] * w[2]
}
