//! Stage 1: the vertex stage. Model -> world -> camera -> clip by 4x4 matrices, normals by
//! each object's normal matrix, and for Gouraud shading the lighting at every vertex.
//!
//! Vertices of all objects live in one structure-of-arrays so that the later stages index
//! them with one number. Each vertex is also classified against the clip planes here, and a
//! vertex inside every plane that matters is taken through the perspective divide and the
//! viewport once, so triangles that need no clipping go straight to setup.

use crate::clip::{self, INVALID};
use crate::scan::RasterVertex;
use crate::vertex_lanes::{self, transform_one, VertexTransform};
use crate::Context;
use lustre_core::brdf::{Brdf, LobeFlags};
use lustre_core::math::{Frame, Mat3, Mat4, Vec3, Vec4};
use lustre_core::spectrum::Spectrum;
use rayon::prelude::*;

/// What the pipeline knows of one scene object.
#[derive(Clone, Debug)]
pub(crate) struct ObjectInfo {
    /// Index into `scene.objects`.
    pub index: usize,
    /// Index into `scene.materials`; only meaningful when `drawable`.
    pub material: usize,
    /// False when the object names a material that does not exist: it is skipped.
    pub drawable: bool,
    pub vertex_base: u32,
    pub vertex_count: u32,
    /// The object's first triangle in the global triangle numbering.
    pub tri_base: u32,
    pub tri_count: u32,
    /// Object -> clip.
    pub mvp: Mat4,
    /// Object -> world.
    pub model: Mat4,
    pub normal_matrix: Mat3,
    /// The transform mirrors space, so screen winding is reversed.
    pub mirrors: bool,
    /// The material is anisotropic and the mesh has tangents: interpolate them.
    pub use_tangents: bool,
}

/// Vertex data, structure of arrays. `tangent` is empty unless some object uses tangents,
/// `intensity` unless the shading mode is Gouraud, `outcode` for clipped vertices.
#[derive(Clone, Debug, Default)]
pub(crate) struct Vertices {
    pub raster: Vec<RasterVertex>,
    pub outcode: Vec<u16>,
    pub world: Vec<Vec3>,
    pub normal: Vec<Vec3>,
    pub tangent: Vec<Vec3>,
    pub intensity: Vec<Spectrum>,
}

impl Vertices {
    pub fn len(&self) -> usize {
        self.raster.len()
    }

    /// No vertices, keeping the arrays' memory.
    pub fn clear(&mut self) {
        self.raster.clear();
        self.outcode.clear();
        self.world.clear();
        self.normal.clear();
        self.tangent.clear();
        self.intensity.clear();
    }

    /// Append a vertex made by the clipper.
    pub fn push_clipped(&mut self, raster: RasterVertex, v: &clip::ClipVertex, ctx: &Context) {
        self.raster.push(raster);
        self.world.push(v.world);
        self.normal.push(v.normal);
        if ctx.needs_tangents {
            self.tangent.push(v.tangent);
        }
        if ctx.gouraud() {
            self.intensity.push(v.intensity);
        }
    }

    /// The clipper's view of vertex `i` (its clip position is passed in).
    pub fn clip_vertex(&self, i: usize, clip: Vec4) -> clip::ClipVertex {
        clip::ClipVertex {
            clip,
            world: self.world[i],
            normal: self.normal[i],
            tangent: self.tangent.get(i).copied().unwrap_or(Vec3::ZERO),
            intensity: self.intensity.get(i).copied().unwrap_or(Spectrum::ZERO),
        }
    }
}

/// The object's vertex in clip space. The vertex stage and the clipper both call this, so a
/// vertex kept by the clipper has exactly the position its unclipped neighbours see.
#[inline]
pub(crate) fn clip_position(mvp: &Mat4, p: Vec3) -> Vec4 {
    *mvp * p.extend(1.0)
}

/// The table of objects (with their places in the global numbering).
pub(crate) fn object_table(ctx: &Context) -> Vec<ObjectInfo> {
    let scene = ctx.scene;
    let view_projection = scene.camera.view_projection();
    let mut objects = Vec::with_capacity(scene.objects.len());
    let (mut vertex_base, mut tri_base) = (0u32, 0u32);
    for (index, o) in scene.objects.iter().enumerate() {
        let (Ok(vertex_count), Ok(tri_count)) = (
            u32::try_from(o.mesh.positions.len()),
            u32::try_from(o.mesh.indices.len()),
        ) else {
            continue;
        };
        // Beyond 2^31 vertices or triangles the numbering would overflow: stop there.
        let (Some(next_vertex), Some(next_tri)) = (
            vertex_base
                .checked_add(vertex_count)
                .filter(|&n| n < 1 << 31),
            tri_base.checked_add(tri_count).filter(|&n| n < 1 << 31),
        ) else {
            break;
        };
        let drawable = o.material < scene.materials.len();
        let anisotropic = drawable
            && scene.materials[o.material]
                .lobes()
                .contains(LobeFlags::ANISOTROPIC);
        let has_tangents = o
            .mesh
            .tangents
            .as_ref()
            .is_some_and(|t| t.len() == o.mesh.positions.len());
        objects.push(ObjectInfo {
            index,
            material: o.material,
            drawable,
            vertex_base,
            vertex_count,
            tri_base,
            tri_count,
            mvp: view_projection * o.transform,
            model: o.transform,
            normal_matrix: o.normal_matrix(),
            mirrors: o.mirrors(),
            use_tangents: anisotropic && has_tangents,
        });
        vertex_base = next_vertex;
        tri_base = next_tri;
    }
    objects
}

/// Vertices per parallel work item of the vertex stage.
const VERTEX_CHUNK: usize = 4096;

/// Elements per parallel piece of [`resize_kept`].
const FILL_CHUNK: usize = 1 << 16;

/// Make `v` `n` elements long, keeping the elements it has below `n` and writing `value`
/// into the new ones only, in parallel (tens of megabytes for a big scene's first frame: a
/// serial fill would be a noticeable serial part of it). The vertex stage overwrites every
/// element afterwards, so a kept frame's arrays are not written twice (42 bytes a vertex).
pub(crate) fn resize_kept<T: Copy + Send + Sync>(v: &mut Vec<T>, n: usize, value: T) {
    v.truncate(n);
    let kept = v.len();
    v.reserve(n - kept);
    v.spare_capacity_mut()[..n - kept]
        .par_chunks_mut(FILL_CHUNK)
        .for_each(|piece| piece.fill(std::mem::MaybeUninit::new(value)));
    // SAFETY: the capacity is at least n, elements 0..kept were initialised before and the
    // loop above initialised elements kept..n.
    unsafe { v.set_len(n) };
}

/// Cut an output array into VERTEX_CHUNK pieces; an unused (empty) array gives `count`
/// empty pieces so that it can be zipped with the others.
fn pieces<T>(v: &mut [T], count: usize) -> Vec<&mut [T]> {
    if v.is_empty() {
        (0..count).map(|_| <&mut [T]>::default()).collect()
    } else {
        v.chunks_mut(VERTEX_CHUNK).collect()
    }
}

/// Transform, classify and (for Gouraud) light every vertex: one parallel pass over
/// fixed-size chunks of the global vertex numbering, into `v`. Every element of every
/// array it keeps is written by the transform (a vertex without a raster position, and
/// every vertex of an object that is not drawn, gets the defaults), so the arrays keep
/// their previous frame's contents until then.
pub(crate) fn run(ctx: &Context, objects: &[ObjectInfo], v: &mut Vertices) {
    let n = objects
        .last()
        .map_or(0, |o| (o.vertex_base + o.vertex_count) as usize);
    resize_kept(&mut v.raster, n, RasterVertex::default());
    resize_kept(&mut v.outcode, n, INVALID);
    resize_kept(&mut v.world, n, Vec3::ZERO);
    resize_kept(&mut v.normal, n, Vec3::ZERO);
    let tangents = if ctx.needs_tangents { n } else { 0 };
    resize_kept(&mut v.tangent, tangents, Vec3::ZERO);
    let intensities = if ctx.gouraud() { n } else { 0 };
    resize_kept(&mut v.intensity, intensities, Spectrum::ZERO);
    let count = n.div_ceil(VERTEX_CHUNK);
    (
        pieces(&mut v.raster, count),
        pieces(&mut v.outcode, count),
        pieces(&mut v.world, count),
        pieces(&mut v.normal, count),
        pieces(&mut v.tangent, count),
        pieces(&mut v.intensity, count),
    )
        .into_par_iter()
        .enumerate()
        .for_each(|(c, (raster, code, world, normal, tangent, intensity))| {
            let start = c * VERTEX_CHUNK;
            let end = start + raster.len();
            let first = objects
                .partition_point(|o| o.vertex_base as usize <= start)
                .saturating_sub(1);
            // The chunk as runs of consecutive vertices of one object, each transformed by
            // a loop over slices that knows its object, mesh and bounds once.
            for obj in objects[first..]
                .iter()
                .take_while(|o| (o.vertex_base as usize) < end)
            {
                let base = obj.vertex_base as usize;
                let (lo, hi) = (start.max(base), end.min(base + obj.vertex_count as usize));
                if lo >= hi {
                    continue;
                }
                let (k, i) = (lo - start..hi - start, lo - base..hi - base);
                if !obj.drawable {
                    // A vertex of an object without a material gets the defaults.
                    raster[k.clone()].fill(RasterVertex::default());
                    code[k.clone()].fill(INVALID);
                    world[k.clone()].fill(Vec3::ZERO);
                    normal[k.clone()].fill(Vec3::ZERO);
                    if let Some(t) = tangent.get_mut(k.clone()) {
                        t.fill(Vec3::ZERO);
                    }
                    if let Some(s) = intensity.get_mut(k) {
                        s.fill(Spectrum::ZERO);
                    }
                    continue;
                }
                let out = VertexRun {
                    raster: &mut raster[k.clone()],
                    code: &mut code[k.clone()],
                    world: &mut world[k.clone()],
                    normal: &mut normal[k.clone()],
                    tangent: tangent.get_mut(k.clone()),
                    intensity: intensity.get_mut(k),
                };
                transform_run(ctx, obj, i, out);
            }
        });
}

/// The outputs of one run of vertices (the tangent and intensity outputs when kept).
struct VertexRun<'a> {
    raster: &'a mut [RasterVertex],
    code: &'a mut [u16],
    world: &'a mut [Vec3],
    normal: &'a mut [Vec3],
    tangent: Option<&'a mut [Vec3]>,
    intensity: Option<&'a mut [Spectrum]>,
}

/// Transform, classify and (for Gouraud) light the object's vertices `range` (indices into
/// its mesh) into `out`, whose slices are as long as the range.
fn transform_run(ctx: &Context, obj: &ObjectInfo, range: std::ops::Range<usize>, out: VertexRun) {
    let mesh = &ctx.scene.objects[obj.index].mesh;
    let camera = &ctx.scene.camera;
    let positions = &mesh.positions[range.clone()];
    let n = positions.len();
    let (raster, code) = (&mut out.raster[..n], &mut out.code[..n]);
    let (world, normal) = (&mut out.world[..n], &mut out.normal[..n]);
    let transform = VertexTransform {
        mvp: &obj.mvp,
        model: &obj.model,
        normal_matrix: &obj.normal_matrix,
        camera,
        guard: ctx.guard,
        perspective: ctx.perspective,
    };
    if let Some(normals) = mesh.normals.get(range.clone()) {
        vertex_lanes::transform_all(&transform, positions, normals, raster, code, world, normal);
    } else {
        // A mesh with fewer normals than positions gives the rest the zero normal.
        for (j, &p) in positions.iter().enumerate() {
            let n_object = mesh.normals.get(range.start + j).copied();
            let v = transform_one(&transform, p, n_object.unwrap_or(Vec3::ZERO));
            raster[j] = v.raster.unwrap_or_default();
            code[j] = v.code;
            world[j] = v.world;
            normal[j] = v.normal;
        }
    }
    let mut tangent = out.tangent;
    if let (Some(tangent), false) = (tangent.as_deref_mut(), obj.use_tangents) {
        tangent[..n].fill(Vec3::ZERO);
    }
    if let (Some(tangent), true) = (tangent.as_deref_mut(), obj.use_tangents) {
        for (j, t) in tangent[..n].iter_mut().enumerate() {
            let t_object = mesh
                .tangents
                .as_ref()
                .map_or(Vec3::ZERO, |ts| ts[range.start + j]);
            *t = obj.model.transform_vector3(t_object).normalize_or_zero();
        }
    }
    let Some(intensity) = out.intensity else {
        return;
    };
    for (j, out) in intensity[..n].iter_mut().enumerate() {
        let i = range.start + j;
        // Gouraud: the reflection model evaluated at the vertex. A textured material is
        // read at the vertex's UV, finest level.
        let uv = mesh.uvs.as_ref().and_then(|u| u.get(i)).copied();
        let material = ctx.scene.materials[obj.material].at_point_in(
            &lustre_core::texture::TexPoint::at(uv.unwrap_or_default()),
            ctx.scene.settings.color_mode,
        );
        let brdf: &dyn Brdf = material.as_ref();
        let t = tangent.as_deref().map(|t| t[j]);
        let frame = shading_frame(normal[j], t, obj.use_tangents);
        let wo = camera.toward_camera(world[j]);
        // A vertex has no face: its normal stands in for the geometric one.
        *out = ctx.light(obj.material, brdf, world[j], normal[j], &frame, wo);
    }
}

/// The shading frame from a unit normal and, for anisotropic models, a tangent.
#[inline]
pub(crate) fn shading_frame(n: Vec3, tangent: Option<Vec3>, use_tangent: bool) -> Frame {
    match tangent {
        Some(t) if use_tangent => Frame::from_normal_tangent(n, t),
        _ => Frame::from_normal(n),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resized_keeps_the_old_elements_and_fills_the_new() {
        for n in [0, 1, FILL_CHUNK - 1, FILL_CHUNK, 3 * FILL_CHUNK + 7] {
            let mut v = Vec::new();
            resize_kept(&mut v, n, [1.5f32, -2.0, 0.25]);
            assert_eq!(v.len(), n);
            assert!(v.iter().all(|&p| p == [1.5, -2.0, 0.25]));
            // Into memory that held other values, longer or shorter.
            let old = 2 * FILL_CHUNK + 3;
            let mut kept = vec![[9.0f32; 3]; old];
            resize_kept(&mut kept, n, [1.5f32, -2.0, 0.25]);
            assert_eq!(kept.len(), n);
            assert!(kept[..n.min(old)].iter().all(|&p| p == [9.0, 9.0, 9.0]));
            assert!(kept[n.min(old)..].iter().all(|&p| p == [1.5, -2.0, 0.25]));
        }
    }
}
