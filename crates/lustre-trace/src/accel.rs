//! The scene's ray-intersection structure: a two-level BVH.
//!
//! * **Bottom level.** One BVH per triangle mesh. A mesh that several objects share (the same
//!   `Arc<TriangleMesh>`) is built once in object space and each object becomes an
//!   *instance*: rays are carried into object space by the inverse transform (direction not
//!   renormalised, so the ray parameter t means the same in both spaces). A mesh used by a
//!   single object is flattened instead: its triangles are transformed to world space once
//!   and join one shared world-space BVH, which spares the per-ray transform for the common
//!   case of a scene made of distinct meshes (the Cornell box). The trees are 8-wide
//!   (`bvh::wide8`) over packets of eight triangles.
//! * **Top level.** A 4-wide BVH over the instances, the world-space mesh BVH and the
//!   analytic shapes of area lights (quads, discs, spheres), tested in a loop when it has at
//!   most four items, and skipped when it is the world-space tree alone.
//! * **Two builds.** The two queries ([`Accel::intersect`], [`Accel::occluded`]) exist in a
//!   baseline build and, on x86-64, an AVX2 build chosen at run time; both return the same
//!   hits bit for bit (see `bvh::lanes`).
//!
//! Triangles are intersected with the watertight test of Woop, Benthin and Wald (JCGT 2013):
//! shared edges and vertices are hit by exactly one or both neighbours, never by neither,
//! with a double-precision fallback when an edge function is exactly zero. Box tests are
//! enlarged by pbrt's error bound so they cannot cull what the triangle test would hit.

#[cfg(target_arch = "x86_64")]
use crate::bvh::lanes::{Avx2Build, Avx512Build};
use crate::bvh::lanes::{BaselineBuild, Build};
use crate::bvh::wide::{self, Node4, PackHit, RayBox4, TriPack, WoopRayPack, PACK_LANES};
use crate::bvh::wide8::{self, Node8, RayBox8};
use crate::bvh::{self, gamma, PrimRef};
use glam::{Affine3A, Mat3, Vec3};
use lustre_core::brdf::{Brdf, LobeFlags};
use lustre_core::light::AreaShape;
use lustre_core::light_shape::LightShape;
use lustre_core::scene::Scene;
use std::collections::HashMap;
use std::sync::Arc;

mod emitter_packs;
mod hit_object;
mod primitive;
mod query;
mod relief;
mod surface;

use surface::unit_face_normal;

#[cfg(test)]
pub(crate) use primitive::WoopRay;

/// Relative size of the offset that moves a ray origin off the surface it starts on.
///
/// A hit point computed from barycentrics and transformed to world space carries an error of
/// a few ulps of its largest coordinate (pbrt-v3 section 3.9 bounds it by gamma(7) |p| for
/// the interpolation plus the same again for the transform, about 1e-6 |p|); the offset is
/// 20x that bound, along the geometric normal, so a spawned ray can never re-hit its own
/// triangle or, on a curved mesh, the neighbouring one (no acne), while staying far below
/// any feature size (0.01 mm at 500 mm).
pub const OFFSET_REL: f32 = 2e-5;

/// A ray: origin, direction (any length, not necessarily unit) and the largest parameter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    pub o: Vec3,
    pub d: Vec3,
    pub tmax: f32,
}

impl Ray {
    pub fn new(o: Vec3, d: Vec3, tmax: f32) -> Ray {
        Ray { o, d, tmax }
    }
}

/// The closest intersection: which primitive and where on it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    pub t: f32,
    /// Index of the top-level instance.
    pub inst: u32,
    /// Triangle slot in the instance's bottom-level tree (0 for analytic shapes).
    pub slot: u32,
    /// Barycentric weights of the second and third vertex.
    pub b1: f32,
    pub b2: f32,
}

/// What the integrators need to know about a hit point, in world space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Surface {
    pub p: Vec3,
    /// Unit geometric normal, on the same side as `ns`.
    pub ng: Vec3,
    /// Unit shading normal (interpolated vertex normals, or `ng` without them).
    pub ns: Vec3,
    /// World tangent (unnormalised) where the mesh has tangents and the object's material
    /// is anisotropic (an isotropic model is the same in every frame about the normal, so
    /// its hits skip the tangent and take any frame).
    pub tangent: Option<Vec3>,
    /// The scene object hit (None for an area light's analytic shape).
    pub object: Option<usize>,
    /// The area light this surface belongs to, if it emits.
    pub light: Option<usize>,
}

#[derive(Clone, Copy, Debug)]
enum Shape {
    Mesh {
        blas: u32,
    },
    Sphere {
        center: Vec3,
        radius: f32,
    },
    Quad {
        corner: Vec3,
        eu: Vec3,
        ev: Vec3,
        /// eu x ev, computed once instead of per ray.
        n: Vec3,
        /// The dual edges (ev x n, n x eu) / |n|^2: a point `corner + s eu + r ev` of the
        /// plane has s = rel . du and r = rel . dv, so the inside test is two dot products
        /// (instead of two cross products and two divisions per ray).
        du: Vec3,
        dv: Vec3,
    },
    Disc {
        center: Vec3,
        normal: Vec3,
        radius: f32,
    },
}

#[derive(Clone, Copy, Debug)]
struct Instance {
    shape: Shape,
    /// World -> object, None for the identity (flattened meshes and analytic shapes).
    to_obj: Option<Affine3A>,
    /// The object an instanced mesh belongs to.
    object: u32,
    light: Option<u32>,
}

struct Blas {
    /// The 8-wide tree; its leaves are ranges of `packs`.
    nodes: Vec<Node8>,
    /// The triangles again, eight to a packet in leaf order, for the SIMD test; each lane's
    /// id is its slot in `tris`.
    packs: Vec<TriPack>,
    /// Box of the whole tree (None if it is empty).
    bounds: Option<(Vec3, Vec3)>,
    /// Triangles in leaf order (object space for instanced meshes, world for the flat one).
    tris: Vec<[Vec3; 3]>,
    /// The world-space tree only (empty for instanced meshes): each slot's shading as far
    /// as it does not depend on where the triangle is hit ([`FaceShading`]).
    faces: Vec<FaceShading>,
    /// (object, triangle index in its mesh) per slot; object is `NO_OBJECT` for instanced
    /// meshes, whose object is the instance's.
    ids: Vec<(u32, u32)>,
    /// At most [`BRUTE_PACKS`] packets: closest-hit queries test them all in order instead
    /// of walking `nodes` (the Cornell box's 32 triangles: nearly every ray meets every
    /// wall's box, so the box tests and the stack only add work; about 5 % of a Cornell box
    /// frame in A/B renders). Any-hit queries still walk the tree: shadow rays are short
    /// segments whose boxes let them skip most packets (testing every packet measured
    /// slower for them).
    brute: bool,
}

impl Blas {
    /// The packets of a leaf of `nodes`, read without bounds checks (three compare-and-branch
    /// pairs per leaf visit): every leaf's range is one that [`build_blas`] made in `packs`.
    #[inline(always)]
    fn leaf_packs(&self, first: u32, count: u32) -> &[TriPack] {
        let (first, end) = (first as usize, first as usize + count as usize);
        debug_assert!(first <= end && end <= self.packs.len());
        // SAFETY: the collapse gives each leaf the range of the packets made for it, all
        // within `packs`, and leaves the nodes unchanged afterwards.
        unsafe { self.packs.get_unchecked(first..end) }
    }

    /// The most packets any leaf holds (for tests of the leaf sizes).
    #[cfg(test)]
    fn leaf_packs_most(&self) -> u32 {
        self.nodes
            .iter()
            .flat_map(|n| (0..wide8::WIDTH).map(move |s| n.kind(s)))
            .map(|k| match k {
                wide::Child::Leaf { count, .. } => count,
                _ => 0,
            })
            .max()
            .unwrap_or(0)
    }
}

/// Largest number of triangle packets a bottom level tests without its tree.
const BRUTE_PACKS: usize = 4;

const NO_OBJECT: u32 = u32::MAX;

/// Vertex normals closer than this (relative) make a face flat ([`FaceShading`]): far below
/// any shading difference, far above the rounding of normals averaged in f32.
const FLAT_NORMALS: f32 = 1e-6;

/// What a world-space triangle's hits share: its unit face normal (counter-clockwise
/// winding, +z for a degenerate triangle) and, where the shading normal is the same at
/// every point, that normal, with the face normal turned to its side. The same means no
/// vertex normals, or three that differ by less than [`FLAT_NORMALS`]: a faceted mesh such
/// as the Cornell box's walls and blocks, whose vertex normals differ only by the rounding
/// of their averaging. Filled once the structure is built, by [`Accel::shading`] at the
/// face's centroid ([`Accel::shade_faces`]; within 1e-6 of shading each hit: tested).
#[derive(Clone, Copy, Debug)]
struct FaceShading {
    ng: Vec3,
    /// The shading normal if it is constant over the face, else None (interpolate per hit).
    flat_ns: Option<Vec3>,
}

/// Per-object data that shading needs: the transform, normal matrix, and orientation.
#[derive(Clone, Copy, Debug)]
struct ObjectXf {
    to_world: Affine3A,
    normal: Mat3,
    /// -1 if the transform mirrors space: then the world-space winding is reversed.
    det_sign: f32,
    valid: bool,
    /// The mesh has usable tangents and the object's material is anisotropic: only then
    /// do its hits compute a tangent.
    tangents: bool,
}

/// The built acceleration structure of one scene.
pub struct Accel {
    blas: Vec<Blas>,
    instances: Vec<Instance>,
    /// The 4-wide top level; its leaves are ranges of `instances`.
    tlas: Vec<Node4>,
    objects: Vec<ObjectXf>,
    object_light: Vec<Option<u32>>,
    meshes: Vec<Arc<lustre_core::mesh::TriangleMesh>>,
    /// Largest absolute world coordinate of the scene's bounds (for offsets).
    extent: f32,
    /// The least offset scale before [`OFFSET_REL`]: `(extent * 1e-3).max(1e-6)`, made once
    /// here rather than at every spawned ray.
    offset_floor: f32,
    triangles: usize,
    /// The build of the ray queries that runs (the same results, see [`Accel::intersect`]).
    simd: SimdLevel,
    /// So few top-level items (at most [`LINEAR_TOP`]) that rays test them one after the
    /// other instead of traversing `tlas` (a scene of one flattened tree and a light or
    /// two: the tree walk and its stack cost more than the boxes it could skip).
    linear_top: bool,
    /// The bottom level of a scene whose top level is that one world-space tree and nothing
    /// else (a scene of distinct meshes and no analytic lights, the comparison scenes): the
    /// queries walk it at once, without the top level's loop and the instance's dispatch.
    /// None where the tree is small enough to be tested without its tree ([`Blas::brute`]).
    world_tree: Option<u32>,
    /// Top-level indices of the analytic shapes (area lights' quads, discs, spheres).
    analytic: Vec<u32>,
    /// Every emitter can be tested on its own: an analytic shape, or a mesh whose
    /// triangles are in `emitter_packs` ([`Accel::visible_emitter`]).
    emitters_alone: bool,
    /// The emissive meshes' triangles (when every emissive mesh is flattened).
    emitter_packs: emitter_packs::EmitterPacks,
}

/// Largest number of top-level items tested in a loop rather than through the top tree.
const LINEAR_TOP: usize = 4;

impl std::fmt::Debug for Accel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Accel")
            .field("instances", &self.instances.len())
            .field("bottom_levels", &self.blas.len())
            .field("triangles", &self.triangles)
            .finish()
    }
}

/// Which build of the ray queries runs (see [`Accel::intersect`]). Every level returns the
/// same hits; the higher ones are faster.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum SimdLevel {
    /// Portable lane loops (SSE2 on x86-64, NEON on aarch64).
    Baseline,
    /// Eight-lane AVX2 packet tests.
    Avx2,
    /// The AVX2 build, whose small bottom levels test pairs of packets in sixteen AVX-512
    /// lanes.
    Avx512,
}

impl SimdLevel {
    /// The highest level this processor supports, lowered by the environment variables
    /// `LUSTRE_NO_AVX512` (at most AVX2) and `LUSTRE_NO_AVX2` (the baseline), for tests and
    /// comparisons.
    pub fn detect() -> SimdLevel {
        #[cfg(target_arch = "x86_64")]
        {
            let off = |v: &str| std::env::var_os(v).is_some();
            if off("LUSTRE_NO_AVX2") || !std::arch::is_x86_feature_detected!("avx2") {
                return SimdLevel::Baseline;
            }
            if off("LUSTRE_NO_AVX512")
                || !std::arch::is_x86_feature_detected!("avx512f")
                || !std::arch::is_x86_feature_detected!("avx512dq")
            {
                return SimdLevel::Avx2;
            }
            SimdLevel::Avx512
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            SimdLevel::Baseline
        }
    }
}

fn max_abs(v: Vec3) -> f32 {
    v.abs().max_element()
}

fn triangle_ref(t: &[Vec3; 3], id: u32) -> Option<PrimRef> {
    let lo = t[0].min(t[1]).min(t[2]);
    let hi = t[0].max(t[1]).max(t[2]);
    PrimRef::new(lo, hi, id)
}

fn build_blas(tris: Vec<[Vec3; 3]>, ids: Vec<(u32, u32)>) -> Blas {
    let refs: Vec<PrimRef> = tris
        .iter()
        .enumerate()
        .filter_map(|(i, t)| triangle_ref(t, i as u32))
        .collect();
    let leaves = if refs.len() <= bvh::SMALL_TREE {
        bvh::Leaves::PACKET_PAIRS
    } else {
        bvh::Leaves::PACKETS
    };
    let tree = bvh::build_with(refs, leaves);
    let tris_ordered: Vec<[Vec3; 3]> = tree.order.iter().map(|&i| tris[i as usize]).collect();
    let ids_ordered = tree.order.iter().map(|&i| ids[i as usize]).collect();
    // Slots first..first+count of a binary leaf become ceil(count / PACK_LANES) packets.
    let mut packs = Vec::with_capacity(tris_ordered.len().div_ceil(3));
    let nodes = wide8::collapse(&tree.nodes, |first, count| {
        let start = packs.len() as u32;
        let slots: Vec<([Vec3; 3], u32)> = (first..first + count)
            .map(|s| (tris_ordered[s as usize], s))
            .collect();
        for chunk in slots.chunks(PACK_LANES) {
            packs.push(TriPack::new(chunk));
        }
        (start, packs.len() as u32 - start)
    });
    Blas {
        nodes,
        faces: Vec::new(),
        bounds: tree
            .nodes
            .first()
            .map(|r| (Vec3::from_array(r.min), Vec3::from_array(r.max))),
        tris: tris_ordered,
        ids: ids_ordered,
        brute: packs.len() <= BRUTE_PACKS,
        packs,
    }
}

/// The triangles of a mesh that can be used: all three indices in range.
fn mesh_triangles(
    mesh: &lustre_core::mesh::TriangleMesh,
    xf: Option<&Affine3A>,
    object: u32,
    tris: &mut Vec<[Vec3; 3]>,
    ids: &mut Vec<(u32, u32)>,
) {
    let n = mesh.positions.len();
    for (k, idx) in mesh.indices.iter().enumerate() {
        if idx.iter().any(|&i| i as usize >= n) {
            continue;
        }
        let mut t = idx.map(|i| mesh.positions[i as usize]);
        if let Some(xf) = xf {
            t = t.map(|p| xf.transform_point3(p));
        }
        if t.iter().all(|p| p.is_finite()) {
            tris.push(t);
            ids.push((object, k as u32));
        }
    }
}

impl Accel {
    /// Build the structure for a scene: bottom levels in parallel, then the top level.
    /// Objects with a non-invertible or non-finite transform, or a material index out of
    /// range, are left out.
    pub fn new(scene: &Scene) -> Accel {
        let objects: Vec<ObjectXf> = scene
            .objects
            .iter()
            .map(|o| {
                let m3 = Mat3::from_mat4(o.transform);
                let det = m3.determinant();
                // An object without a material is left out, as the raster leaves it out
                // (Scene::invalid_material: the loader refuses such a scene).
                let valid = det.is_finite()
                    && det.abs() > 1e-30
                    && o.transform.is_finite()
                    && o.material < scene.materials.len();
                ObjectXf {
                    to_world: Affine3A::from_mat4(o.transform),
                    normal: if valid {
                        m3.inverse().transpose()
                    } else {
                        Mat3::IDENTITY
                    },
                    det_sign: if det < 0.0 { -1.0 } else { 1.0 },
                    valid,
                    tangents: o
                        .mesh
                        .tangents
                        .as_ref()
                        .is_some_and(|t| t.len() == o.mesh.positions.len())
                        && scene
                            .materials
                            .get(o.material)
                            .is_some_and(|m| m.lobes().contains(LobeFlags::ANISOTROPIC)),
                }
            })
            .collect();

        // Group objects by the mesh they share.
        let mut groups: Vec<Vec<u32>> = Vec::new();
        let mut by_ptr: HashMap<*const lustre_core::mesh::TriangleMesh, usize> = HashMap::new();
        for (i, o) in scene.objects.iter().enumerate() {
            if !objects[i].valid || o.mesh.indices.is_empty() {
                continue;
            }
            let key = Arc::as_ptr(&o.mesh);
            let g = *by_ptr.entry(key).or_insert_with(|| {
                groups.push(Vec::new());
                groups.len() - 1
            });
            groups[g].push(i as u32);
        }

        // One job per shared mesh, plus one for all flattened meshes.
        enum Job {
            Shared(Vec<u32>),
            Flat(Vec<u32>),
        }
        let mut jobs = Vec::new();
        let mut flat = Vec::new();
        for g in &groups {
            if g.len() > 1 {
                jobs.push(Job::Shared(g.clone()));
            } else {
                flat.extend_from_slice(g);
            }
        }
        if !flat.is_empty() {
            jobs.push(Job::Flat(flat));
        }
        use rayon::prelude::*;
        let blas: Vec<Blas> = jobs
            .par_iter()
            .map(|job| {
                let mut tris = Vec::new();
                let mut ids = Vec::new();
                match job {
                    Job::Shared(group) => {
                        let mesh = &scene.objects[group[0] as usize].mesh;
                        mesh_triangles(mesh, None, NO_OBJECT, &mut tris, &mut ids);
                    }
                    Job::Flat(objs) => {
                        for &o in objs {
                            let xf = objects[o as usize].to_world;
                            let mesh = &scene.objects[o as usize].mesh;
                            mesh_triangles(mesh, Some(&xf), o, &mut tris, &mut ids);
                        }
                    }
                }
                build_blas(tris, ids)
            })
            .collect();

        let mut object_light = vec![None; scene.objects.len()];
        for (i, l) in scene.area_lights.iter().enumerate() {
            if let AreaShape::Mesh { object } = l.shape {
                if object < object_light.len() && object_light[object].is_none() {
                    object_light[object] = Some(i as u32);
                }
            }
        }

        let mut instances = Vec::new();
        for (bi, job) in jobs.iter().enumerate() {
            if blas[bi].nodes.is_empty() {
                continue;
            }
            match job {
                Job::Shared(group) => {
                    for &o in group {
                        instances.push(Instance {
                            shape: Shape::Mesh { blas: bi as u32 },
                            to_obj: Some(objects[o as usize].to_world.inverse()),
                            object: o,
                            light: None,
                        });
                    }
                }
                Job::Flat(_) => instances.push(Instance {
                    shape: Shape::Mesh { blas: bi as u32 },
                    to_obj: None,
                    object: NO_OBJECT,
                    light: None,
                }),
            }
        }
        for (i, l) in scene.area_lights.iter().enumerate() {
            // A degenerate light is no surface either (the sampler never chooses it).
            let shape = match LightShape::of(&l.shape) {
                Some(LightShape::Quad {
                    corner,
                    eu,
                    ev,
                    cross: n,
                    ..
                }) => {
                    let nn = n.length_squared();
                    Shape::Quad {
                        corner,
                        eu,
                        ev,
                        n,
                        du: ev.cross(n) / nn,
                        dv: n.cross(eu) / nn,
                    }
                }
                Some(LightShape::Disc {
                    center,
                    normal,
                    radius,
                    ..
                }) => Shape::Disc {
                    center,
                    normal,
                    radius,
                },
                Some(LightShape::Sphere { center, radius }) => Shape::Sphere { center, radius },
                Some(LightShape::Mesh { .. }) | None => continue,
            };
            instances.push(Instance {
                shape,
                to_obj: None,
                object: NO_OBJECT,
                light: Some(i as u32),
            });
        }

        let meshes = scene.objects.iter().map(|o| o.mesh.clone()).collect();
        let mut accel = Accel {
            blas,
            instances: Vec::new(),
            tlas: Vec::new(),
            objects,
            object_light,
            meshes,
            extent: 0.0,
            offset_floor: 1e-6,
            triangles: 0,
            simd: SimdLevel::detect(),
            linear_top: false,
            world_tree: None,
            analytic: Vec::new(),
            emitters_alone: false,
            emitter_packs: Default::default(),
        };
        let refs: Vec<PrimRef> = instances
            .iter()
            .enumerate()
            .filter_map(|(i, inst)| {
                let (lo, hi) = accel.instance_bounds(inst)?;
                PrimRef::new(lo, hi, i as u32)
            })
            .collect();
        let tree = bvh::build(refs);
        accel.instances = tree.order.iter().map(|&i| instances[i as usize]).collect();
        accel.tlas = wide::collapse(&tree.nodes, |first, count| (first, count));
        accel.linear_top = accel.instances.len() <= LINEAR_TOP;
        accel.world_tree = match accel.instances.as_slice() {
            [Instance {
                shape: Shape::Mesh { blas },
                to_obj: None,
                ..
            }] if !accel.blas[*blas as usize].brute => Some(*blas),
            _ => None,
        };
        accel.analytic = (0..accel.instances.len() as u32)
            .filter(|&i| !matches!(accel.instances[i as usize].shape, Shape::Mesh { .. }))
            .collect();
        if accel.object_light.iter().all(Option::is_none) {
            accel.emitters_alone = true;
        } else if let Some(packs) = emitter_packs::EmitterPacks::new(&accel) {
            accel.emitter_packs = packs;
            accel.emitters_alone = true;
        }
        if let Some(root) = tree.nodes.first() {
            accel.extent =
                max_abs(Vec3::from_array(root.min)).max(max_abs(Vec3::from_array(root.max)));
        }
        accel.offset_floor = (accel.extent * 1e-3).max(1e-6);
        accel.triangles = accel
            .instances
            .iter()
            .map(|i| match i.shape {
                Shape::Mesh { blas } => accel.blas[blas as usize].tris.len(),
                _ => 0,
            })
            .sum();
        accel.shade_faces();
        accel
    }

    /// The world-space tree's [`FaceShading`], through the one shading function.
    fn shade_faces(&mut self) {
        let world = self
            .instances
            .iter()
            .find_map(|i| match (i.shape, i.to_obj) {
                (Shape::Mesh { blas }, None) => Some(blas as usize),
                _ => None,
            });
        let Some(world) = world else {
            return;
        };
        let bl = &self.blas[world];
        let third = 1.0 / 3.0;
        let faces = bl
            .tris
            .iter()
            .zip(&bl.ids)
            .map(|(t, &(object, prim))| {
                let (object, prim) = (object as usize, prim as usize);
                let ng = unit_face_normal((t[1] - t[0]).cross(t[2] - t[0]));
                if !self.constant_normals(object, prim) {
                    return FaceShading { ng, flat_ns: None };
                }
                let (ng, ns, _) = self.shading_unit(object, prim, third, third, ng);
                FaceShading {
                    ng,
                    flat_ns: Some(ns),
                }
            })
            .collect();
        self.blas[world].faces = faces;
    }

    /// Whether triangle `prim` of `object` has the same shading normal everywhere: no
    /// vertex normals, or three within [`FLAT_NORMALS`] of each other.
    fn constant_normals(&self, object: usize, prim: usize) -> bool {
        let mesh = &self.meshes[object];
        if mesh.normals.len() != mesh.positions.len() {
            return true;
        }
        let [a, b, c] = mesh.indices[prim].map(|i| mesh.normals[i as usize]);
        let tolerance = FLAT_NORMALS * a.length();
        (a - b).length() <= tolerance && (a - c).length() <= tolerance
    }

    /// Number of triangles the top level references (instances counted each time).
    pub fn triangle_count(&self) -> usize {
        self.triangles
    }

    /// Number of top-level entries (instances, the flattened mesh tree, analytic shapes).
    pub fn instance_count(&self) -> usize {
        self.instances.len()
    }

    fn instance_bounds(&self, inst: &Instance) -> Option<(Vec3, Vec3)> {
        match inst.shape {
            Shape::Mesh { blas } => {
                let (lo, hi) = self.blas[blas as usize].bounds?;
                match inst.to_obj {
                    None => Some((lo, hi)),
                    Some(_) => {
                        let xf = self.objects[inst.object as usize].to_world;
                        let mut a = Vec3::splat(f32::INFINITY);
                        let mut b = Vec3::splat(f32::NEG_INFINITY);
                        for i in 0..8 {
                            let c = Vec3::new(
                                if i & 1 == 0 { lo.x } else { hi.x },
                                if i & 2 == 0 { lo.y } else { hi.y },
                                if i & 4 == 0 { lo.z } else { hi.z },
                            );
                            let w = xf.transform_point3(c);
                            a = a.min(w);
                            b = b.max(w);
                        }
                        // Transformed corners are rounded: widen by a relative margin.
                        let pad =
                            (b - a).abs() * 1e-6 + Vec3::splat(max_abs(a).max(max_abs(b)) * 1e-6);
                        Some((a - pad, b + pad))
                    }
                }
            }
            Shape::Sphere { center, radius } => {
                if !(radius > 0.0) {
                    return None;
                }
                let r = Vec3::splat(radius * (1.0 + 1e-5));
                Some((center - r, center + r))
            }
            Shape::Quad { corner, eu, ev, .. } => {
                let pts = [corner, corner + eu, corner + ev, corner + eu + ev];
                let lo = pts
                    .iter()
                    .fold(Vec3::splat(f32::INFINITY), |a, p| a.min(*p));
                let hi = pts
                    .iter()
                    .fold(Vec3::splat(f32::NEG_INFINITY), |a, p| a.max(*p));
                if eu.cross(ev).length_squared() > 0.0 {
                    Some((lo, hi))
                } else {
                    None
                }
            }
            Shape::Disc {
                center,
                normal,
                radius,
            } => {
                if !(radius > 0.0) || normal == Vec3::ZERO {
                    return None;
                }
                Some((center - Vec3::splat(radius), center + Vec3::splat(radius)))
            }
        }
    }

    /// Distance a spawned ray's origin is moved off the surface at `p`:
    /// `OFFSET_REL * max(|p|_inf, extent * 1e-3, 1e-6)`.
    ///
    /// The largest component is taken with plain comparisons, not `f32::max`, whose NaN
    /// rule costs a compare and three masks per step; the two agree wherever `p` is finite,
    /// and where it is not the spawned origin is not finite either way.
    #[inline(always)]
    pub fn offset_scale(&self, p: Vec3) -> f32 {
        let a = p.abs();
        let m = if a.x > a.y { a.x } else { a.y };
        let m = if m > a.z { m } else { a.z };
        OFFSET_REL
            * if m > self.offset_floor {
                m
            } else {
                self.offset_floor
            }
    }

    /// A ray origin just off the surface at `p` (geometric normal `ng`) on the side that
    /// the direction `w` leaves toward. Always inlined: a call passes its three vectors
    /// through memory and makes the caller spill its live vector registers around it.
    #[inline(always)]
    pub fn offset(&self, p: Vec3, ng: Vec3, w: Vec3) -> Vec3 {
        Self::offset_by(p, ng, w, self.offset_scale(p))
    }

    /// [`Accel::offset`] with the point's offset scale `e` ([`Accel::offset_scale`]) given,
    /// for a vertex that spawns several rays from one point.
    #[inline(always)]
    pub fn offset_by(p: Vec3, ng: Vec3, w: Vec3, e: f32) -> Vec3 {
        if w.dot(ng) >= 0.0 {
            p + ng * e
        } else {
            p - ng * e
        }
    }
}

/// gamma is used by the box test; re-exported so tests can reason about the bound.
pub const BOX_GROW: f32 = 1.0 + 2.0 * gamma(3);

#[cfg(test)]
mod on_face_tests;
#[cfg(test)]
mod tests;
