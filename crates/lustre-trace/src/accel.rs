//! The scene's ray-intersection structure: a two-level BVH.
//!
//! * **Bottom level.** One BVH per triangle mesh. A mesh that several objects share (the same
//!   `Arc<TriangleMesh>`) is built once in object space and each object becomes an
//!   *instance*: rays are carried into object space by the inverse transform (direction not
//!   renormalised, so the ray parameter t means the same in both spaces). A mesh used by a
//!   single object is flattened instead: its triangles are transformed to world space once
//!   and join one shared world-space BVH, which spares the per-ray transform for the common
//!   case of a scene made of distinct meshes (the Cornell box).
//! * **Top level.** A BVH over the instances, the world-space mesh BVH and the analytic
//!   shapes of area lights (quads, discs, spheres), tested in a loop when it has at most
//!   four items.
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
use crate::bvh::{self, gamma, PrimRef};
use glam::{Affine3A, Mat3, Vec3};
use lustre_core::brdf::{Brdf, LobeFlags};
use lustre_core::light::AreaShape;
use lustre_core::scene::Scene;
use std::collections::HashMap;
use std::sync::Arc;

mod relief;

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
    /// The 4-wide tree; its leaves are ranges of `packs`.
    nodes: Vec<Node4>,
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
    triangles: usize,
    /// The build of the ray queries that runs (the same results, see [`Accel::intersect`]).
    simd: SimdLevel,
    /// So few top-level items (at most [`LINEAR_TOP`]) that rays test them one after the
    /// other instead of traversing `tlas` (a scene of one flattened tree and a light or
    /// two: the tree walk and its stack cost more than the boxes it could skip).
    linear_top: bool,
    /// Top-level indices of the analytic shapes (area lights' quads, discs, spheres).
    analytic: Vec<u32>,
    /// No object emits (every area light is an analytic shape).
    emitters_analytic: bool,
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
    let tree = bvh::build_with(refs, bvh::Leaves::PACKETS);
    let tris_ordered: Vec<[Vec3; 3]> = tree.order.iter().map(|&i| tris[i as usize]).collect();
    let ids_ordered = tree.order.iter().map(|&i| ids[i as usize]).collect();
    // Slots first..first+count of a binary leaf become ceil(count / PACK_LANES) packets.
    let mut packs = Vec::with_capacity(tris_ordered.len().div_ceil(3));
    let nodes = wide::collapse(&tree.nodes, |first, count| {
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
            let shape = match l.shape {
                AreaShape::Quad {
                    corner,
                    edge_u,
                    edge_v,
                } => {
                    let n = edge_u.cross(edge_v);
                    let nn = n.length_squared();
                    Shape::Quad {
                        corner,
                        eu: edge_u,
                        ev: edge_v,
                        n,
                        du: edge_v.cross(n) / nn,
                        dv: n.cross(edge_u) / nn,
                    }
                }
                AreaShape::Disc {
                    center,
                    normal,
                    radius,
                } => Shape::Disc {
                    center,
                    normal: normal.normalize_or_zero(),
                    radius,
                },
                AreaShape::Sphere { center, radius } => Shape::Sphere { center, radius },
                AreaShape::Mesh { .. } => continue,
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
            triangles: 0,
            simd: SimdLevel::detect(),
            linear_top: false,
            analytic: Vec::new(),
            emitters_analytic: false,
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
        accel.analytic = (0..accel.instances.len() as u32)
            .filter(|&i| !matches!(accel.instances[i as usize].shape, Shape::Mesh { .. }))
            .collect();
        accel.emitters_analytic = accel.object_light.iter().all(Option::is_none);
        if let Some(root) = tree.nodes.first() {
            accel.extent =
                max_abs(Vec3::from_array(root.min)).max(max_abs(Vec3::from_array(root.max)));
        }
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

    /// Distance a spawned ray's origin is moved off the surface at `p`.
    #[inline]
    pub fn offset_scale(&self, p: Vec3) -> f32 {
        OFFSET_REL * max_abs(p).max(self.extent * 1e-3).max(1e-6)
    }

    /// A ray origin just off the surface at `p` (geometric normal `ng`) on the side that
    /// the direction `w` leaves toward.
    #[inline]
    pub fn offset(&self, p: Vec3, ng: Vec3, w: Vec3) -> Vec3 {
        let e = self.offset_scale(p);
        if w.dot(ng) >= 0.0 {
            p + ng * e
        } else {
            p - ng * e
        }
    }

    /// The closest hit along the ray in (0, tmax), if any.
    ///
    /// The queries are compiled twice: for the baseline of the target (SSE2 on x86-64) and,
    /// on x86-64, for AVX2, chosen at run time once per ray from the [`SimdLevel`] found
    /// when the structure is built. The packet test's lanes are portable loops in the first
    /// and AVX2 intrinsics in the second; at the AVX-512 level the AVX2 build calls one
    /// AVX-512 function that tests a small bottom level's packets two at a time. All perform
    /// the same IEEE operations in the same order (no fused multiply-add), and the pair test
    /// returns what testing the two packets in turn returns, so every level returns the
    /// same hits bit for bit (tested).
    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<Hit> {
        #[cfg(target_arch = "x86_64")]
        match self.simd {
            // SAFETY: each level is chosen only where the processor reports its features.
            SimdLevel::Avx512 | SimdLevel::Avx2 => return unsafe { self.intersect_avx2(ray) },
            SimdLevel::Baseline => {}
        }
        self.intersect_impl::<BaselineBuild>(ray)
    }

    /// True if anything blocks the ray in (0, tmax). Dispatched as [`Accel::intersect`].
    #[inline]
    pub fn occluded(&self, ray: &Ray) -> bool {
        #[cfg(target_arch = "x86_64")]
        match self.simd {
            // SAFETY: each level is chosen only where the processor reports its features.
            SimdLevel::Avx512 | SimdLevel::Avx2 => return unsafe { self.occluded_avx2(ray) },
            SimdLevel::Baseline => {}
        }
        self.occluded_impl::<BaselineBuild>(ray)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn intersect_avx2(&self, ray: &Ray) -> Option<Hit> {
        self.intersect_impl::<Avx2Build>(ray)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn occluded_avx2(&self, ray: &Ray) -> bool {
        self.occluded_impl::<Avx2Build>(ray)
    }

    /// A small bottom level's closest hit with its packets tested in pairs, in AVX-512: the
    /// one part of the queries compiled for AVX-512, called from the AVX2 build. (Compiling
    /// the whole query for AVX-512 made the instanced sphere grid 5-10 % slower than the
    /// AVX2 build, with or without pairs.)
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,avx512f,avx512dq")]
    unsafe fn closest_pairs_avx512(
        packs: &[TriPack],
        rc: &RayConsts,
        tmax: &mut f32,
        best: &mut Option<Hit>,
    ) {
        Self::closest_packs::<Avx512Build>(packs, rc, tmax, best)
    }

    /// Any hit of a small bottom level, its packets tested in pairs in AVX-512 (as
    /// [`Accel::closest_pairs_avx512`]).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,avx512f,avx512dq")]
    unsafe fn any_pairs_avx512(packs: &[TriPack], rc: &RayConsts, tmax: f32) -> bool {
        Self::any_packs::<Avx512Build>(packs, rc, tmax)
    }

    /// A small bottom level's packets, tested without its tree: in pairs where the machine
    /// has AVX-512, one by one otherwise (the same hit).
    #[inline(always)]
    fn closest_small<B: Build>(
        &self,
        packs: &[TriPack],
        rc: &RayConsts,
        tmax: &mut f32,
        best: &mut Option<Hit>,
    ) {
        #[cfg(target_arch = "x86_64")]
        if self.simd == SimdLevel::Avx512 {
            // SAFETY: the level is Avx512 only where the processor reports AVX-512 F and DQ.
            return unsafe { Self::closest_pairs_avx512(packs, rc, tmax, best) };
        }
        Self::closest_packs::<B>(packs, rc, tmax, best)
    }

    /// Any hit among a small bottom level's packets, as [`Accel::closest_small`].
    #[inline(always)]
    fn any_small<B: Build>(&self, packs: &[TriPack], rc: &RayConsts, tmax: f32) -> bool {
        #[cfg(target_arch = "x86_64")]
        if self.simd == SimdLevel::Avx512 {
            // SAFETY: as in `closest_small`.
            return unsafe { Self::any_pairs_avx512(packs, rc, tmax) };
        }
        Self::any_packs::<B>(packs, rc, tmax)
    }

    /// The SIMD build the ray queries run (see [`Accel::intersect`]).
    pub fn simd_level(&self) -> SimdLevel {
        self.simd
    }

    // Everything below the two entry points is `inline(always)`, so that it is compiled
    // into each build (a call out of the AVX2 build would run baseline code).
    #[inline(always)]
    fn intersect_impl<B: Build>(&self, ray: &Ray) -> Option<Hit> {
        if self.tlas.is_empty() || !ray.o.is_finite() || !ray.d.is_finite() {
            return None;
        }
        let world = RayConsts::new(ray.o, ray.d)?;
        let mut tmax = ray.tmax;
        let mut best: Option<Hit> = None;
        if self.linear_top {
            // The same tests the tree's one leaf would make, in the same (leaf) order.
            let all = self.instances.len() as u32;
            self.closest_instances::<B>(0, all, ray, &world, &mut tmax, &mut best);
            return best;
        }
        wide::traverse(
            &self.tlas,
            &world.rb,
            &mut tmax,
            true,
            #[inline(always)]
            |first, count, tmax| {
                self.closest_instances::<B>(first, count, ray, &world, tmax, &mut best);
                false
            },
        );
        best
    }

    #[inline(always)]
    fn occluded_impl<B: Build>(&self, ray: &Ray) -> bool {
        if self.tlas.is_empty() || !ray.o.is_finite() || !ray.d.is_finite() {
            return false;
        }
        let Some(world) = RayConsts::new(ray.o, ray.d) else {
            return false;
        };
        let mut tmax = ray.tmax;
        if self.linear_top {
            let all = self.instances.len() as u32;
            return self.any_instance::<B>(0, all, ray, &world, tmax);
        }
        let mut hit = false;
        // Unordered: any occluder will do, so sorting the children by distance buys nothing.
        wide::traverse(
            &self.tlas,
            &world.rb,
            &mut tmax,
            false,
            #[inline(always)]
            |first, count, tmax| {
                hit = self.any_instance::<B>(first, count, ray, &world, *tmax);
                hit
            },
        );
        hit
    }

    /// Closest hit among top-level items `first..first + count`, shrinking `tmax`.
    #[inline(always)]
    fn closest_instances<B: Build>(
        &self,
        first: u32,
        count: u32,
        ray: &Ray,
        world: &RayConsts,
        tmax: &mut f32,
        best: &mut Option<Hit>,
    ) {
        for i in first..first + count {
            let inst = &self.instances[i as usize];
            if let Some(h) = self.intersect_instance::<B>(inst, ray, world, *tmax) {
                *tmax = h.t;
                *best = Some(Hit { inst: i, ..h });
            }
        }
    }

    /// Whether any of the top-level items `first..first + count` blocks the ray in (0, tmax).
    /// (A loop, not `any` with a closure: a closure would not be compiled into the AVX2
    /// build.)
    #[inline(always)]
    fn any_instance<B: Build>(
        &self,
        first: u32,
        count: u32,
        ray: &Ray,
        world: &RayConsts,
        tmax: f32,
    ) -> bool {
        for i in first..first + count {
            if self.occluded_instance::<B>(&self.instances[i as usize], ray, world, tmax) {
                return true;
            }
        }
        false
    }

    /// Closest hit among triangle packets, shrinking `tmax` (the hit's `inst` is left 0):
    /// in pairs where the lanes `B` test pairs, one by one otherwise (the same hit).
    ///
    /// Only the AVX-512 loop of a small bottom level ([`Accel::closest_small`]) has pair
    /// lanes; the queries' own builds, which walk the trees, test packets one by one (tree
    /// leaves hold at most two packets, the second often part-filled).
    #[inline(always)]
    fn closest_packs<B: Build>(
        packs: &[TriPack],
        rc: &RayConsts,
        tmax: &mut f32,
        best: &mut Option<Hit>,
    ) {
        #[inline(always)]
        fn found(h: PackHit, pack: &TriPack, lane: usize, tmax: &mut f32, best: &mut Option<Hit>) {
            *tmax = h.t;
            *best = Some(Hit {
                t: h.t,
                inst: 0,
                slot: pack.id[lane],
                b1: h.b1,
                b2: h.b2,
            });
        }
        let singles = if B::PAIRS {
            let mut pairs = packs.chunks_exact(2);
            for pair in &mut pairs {
                if let Some(h) = rc.wr.closest_pair::<B::L16>(&pair[0], &pair[1], *tmax) {
                    let (pack, lane) = (&pair[h.lane / PACK_LANES], h.lane % PACK_LANES);
                    found(h, pack, lane, tmax, best);
                }
            }
            pairs.remainder()
        } else {
            packs
        };
        for pack in singles {
            if let Some(h) = rc.wr.closest::<B::L8>(pack, *tmax) {
                found(h, pack, h.lane, tmax, best);
            }
        }
    }

    /// Whether any of the triangle packets is hit in (0, tmax), in pairs as
    /// [`Accel::closest_packs`].
    #[inline(always)]
    fn any_packs<B: Build>(packs: &[TriPack], rc: &RayConsts, tmax: f32) -> bool {
        let singles = if B::PAIRS {
            let mut pairs = packs.chunks_exact(2);
            for pair in &mut pairs {
                if rc.wr.any_pair::<B::L16>(&pair[0], &pair[1], tmax) {
                    return true;
                }
            }
            pairs.remainder()
        } else {
            packs
        };
        for pack in singles {
            if rc.wr.any::<B::L8>(pack, tmax) {
                return true;
            }
        }
        false
    }

    /// The ray's constants in an instance's object space: `world` for a flattened mesh,
    /// else the transformed ray's, kept in `local` (None if that ray is degenerate).
    #[inline(always)]
    fn instance_ray<'r>(
        inst: &Instance,
        ray: &Ray,
        world: &'r RayConsts,
        local: &'r mut Option<RayConsts>,
    ) -> Option<&'r RayConsts> {
        match inst.to_obj {
            None => Some(world),
            Some(m) => {
                *local = RayConsts::new(m.transform_point3(ray.o), m.transform_vector3(ray.d));
                local.as_ref()
            }
        }
    }

    #[inline(always)]
    fn intersect_instance<B: Build>(
        &self,
        inst: &Instance,
        ray: &Ray,
        world: &RayConsts,
        tmax: f32,
    ) -> Option<Hit> {
        match inst.shape {
            Shape::Mesh { blas } => {
                let bl = &self.blas[blas as usize];
                let mut local = None;
                let rc = Self::instance_ray(inst, ray, world, &mut local)?;
                let mut tmax = tmax;
                let mut best = None;
                if bl.brute {
                    self.closest_small::<B>(&bl.packs, rc, &mut tmax, &mut best);
                    return best;
                }
                wide::traverse(
                    &bl.nodes,
                    &rc.rb,
                    &mut tmax,
                    true,
                    #[inline(always)]
                    |first, count, tmax| {
                        let packs = &bl.packs[first as usize..(first + count) as usize];
                        Self::closest_packs::<B>(packs, rc, tmax, &mut best);
                        false
                    },
                );
                best
            }
            _ => {
                let t = analytic_hit(&inst.shape, ray.o, ray.d, tmax)?;
                Some(Hit {
                    t,
                    inst: 0,
                    slot: 0,
                    b1: 0.0,
                    b2: 0.0,
                })
            }
        }
    }

    #[inline(always)]
    fn occluded_instance<B: Build>(
        &self,
        inst: &Instance,
        ray: &Ray,
        world: &RayConsts,
        tmax: f32,
    ) -> bool {
        match inst.shape {
            Shape::Mesh { blas } => {
                let bl = &self.blas[blas as usize];
                let mut local = None;
                let Some(rc) = Self::instance_ray(inst, ray, world, &mut local) else {
                    return false;
                };
                if bl.brute && self.simd == SimdLevel::Avx512 {
                    // Two pair tests beat the tree walk here (measured); one by one, the
                    // tree's boxes let short shadow rays skip packets, so it stays.
                    return self.any_small::<B>(&bl.packs, rc, tmax);
                }
                let mut tmax = tmax;
                let mut hit = false;
                wide::traverse(
                    &bl.nodes,
                    &rc.rb,
                    &mut tmax,
                    false,
                    #[inline(always)]
                    |first, count, tmax| {
                        let packs = &bl.packs[first as usize..(first + count) as usize];
                        hit = Self::any_packs::<B>(packs, rc, *tmax);
                        hit
                    },
                );
                hit
            }
            _ => analytic_hit(&inst.shape, ray.o, ray.d, tmax).is_some(),
        }
    }

    /// Whether every emitter of the scene is an analytic shape (no emissive meshes), so that
    /// [`Accel::visible_emitter`] can find what a ray sees of the emitters.
    pub fn emitters_are_analytic(&self) -> bool {
        self.emitters_analytic
    }

    /// The nearest analytic emitter along the ray if nothing blocks it: the hit
    /// [`Accel::intersect`] returns when that is an analytic emitter (tested equal), found
    /// by one test per emitter and, only when one is met, an any-hit query up to 5e-7 short
    /// of it (a blocker closer to the light than that is not seen). A path that ends at
    /// its next vertex needs nothing else (what it sees counts only if it emits), and most
    /// such rays miss every light, so this replaces their closest-hit query.
    pub fn visible_emitter(&self, ray: &Ray) -> Option<Hit> {
        if !ray.o.is_finite() || !ray.d.is_finite() {
            return None;
        }
        let mut best: Option<Hit> = None;
        let mut tmax = ray.tmax;
        for &i in &self.analytic {
            if let Some(t) = analytic_hit(&self.instances[i as usize].shape, ray.o, ray.d, tmax) {
                tmax = t;
                best = Some(Hit {
                    t,
                    inst: i,
                    slot: 0,
                    b1: 0.0,
                    b2: 0.0,
                });
            }
        }
        let hit = best?;
        // Stop a few ulps short: a sphere's t is computed in double precision and rounded,
        // so the emitter itself could otherwise count as its own occluder.
        let tmax = hit.t * (1.0 - 4.0 * f32::EPSILON);
        (!self.occluded(&Ray::new(ray.o, ray.d, tmax))).then_some(hit)
    }

    /// The area light (index into `scene.area_lights`) a hit belongs to, if any.
    pub fn hit_light(&self, hit: &Hit) -> Option<usize> {
        let inst = &self.instances[hit.inst as usize];
        if let Some(l) = inst.light {
            return Some(l as usize);
        }
        let object = self.hit_object(hit)?;
        self.object_light[object].map(|l| l as usize)
    }

    fn hit_object(&self, hit: &Hit) -> Option<usize> {
        let inst = &self.instances[hit.inst as usize];
        match inst.shape {
            Shape::Mesh { blas } => {
                let (o, _) = self.blas[blas as usize].ids[hit.slot as usize];
                Some(if o == NO_OBJECT { inst.object } else { o } as usize)
            }
            _ => None,
        }
    }

    /// World-space geometry at a hit.
    pub fn surface(&self, ray: &Ray, hit: &Hit) -> Surface {
        let inst = &self.instances[hit.inst as usize];
        match inst.shape {
            Shape::Mesh { blas } => {
                let bl = &self.blas[blas as usize];
                let tri = bl.tris[hit.slot as usize];
                let (o, prim) = bl.ids[hit.slot as usize];
                let object = if o == NO_OBJECT { inst.object } else { o } as usize;
                let (b1, b2) = (hit.b1, hit.b2);
                let b0 = 1.0 - b1 - b2;
                let p_local = tri[0] * b0 + tri[1] * b1 + tri[2] * b2;
                let light = self.object_light[object].map(|l| l as usize);
                let (p, ng) = match inst.to_obj {
                    None => {
                        let face = bl.faces[hit.slot as usize];
                        if let (Some(ns), false) = (face.flat_ns, self.objects[object].tangents) {
                            return Surface {
                                p: p_local,
                                ng: face.ng,
                                ns,
                                tangent: None,
                                object: Some(object),
                                light,
                            };
                        }
                        (p_local, face.ng)
                    }
                    Some(_) => {
                        let xf = &self.objects[object];
                        let ng_local = (tri[1] - tri[0]).cross(tri[2] - tri[0]);
                        (
                            xf.to_world.transform_point3(p_local),
                            unit_face_normal(xf.normal * ng_local * xf.det_sign),
                        )
                    }
                };
                let (ng, ns, tangent) = self.shading_unit(object, prim as usize, b1, b2, ng);
                Surface {
                    p,
                    ng,
                    ns,
                    tangent,
                    object: Some(object),
                    light,
                }
            }
            shape => {
                let (p, n) = analytic_surface(&shape, ray.o + ray.d * hit.t);
                Surface {
                    p,
                    ng: n,
                    ns: n,
                    tangent: None,
                    object: None,
                    light: inst.light.map(|l| l as usize),
                }
            }
        }
    }

    /// The hit's triangle in world space with its texture coordinates, where it is a mesh
    /// triangle and the mesh has them (for texture lookups and their footprint).
    pub fn uv_triangle(&self, hit: &Hit) -> Option<lustre_core::texture::footprint::UvTriangle> {
        let inst = self.instances.get(hit.inst as usize)?;
        let Shape::Mesh { blas } = inst.shape else {
            return None;
        };
        let (o, prim) = *self.blas.get(blas as usize)?.ids.get(hit.slot as usize)?;
        let object = if o == NO_OBJECT { inst.object } else { o } as usize;
        let mesh = self.meshes.get(object)?;
        let uvs = mesh.uvs.as_ref()?;
        let idx = mesh.indices.get(prim as usize)?.map(|i| i as usize);
        let xf = self.objects.get(object)?;
        let p = idx.map(|i| {
            mesh.positions
                .get(i)
                .map(|q| xf.to_world.transform_point3(*q))
        });
        let uv = idx.map(|i| uvs.get(i).copied());
        match (p, uv) {
            ([Some(a), Some(b), Some(c)], [Some(x), Some(y), Some(z)]) => {
                Some(lustre_core::texture::footprint::UvTriangle {
                    p: [a, b, c],
                    uv: [x, y, z],
                })
            }
            _ => None,
        }
    }

    /// Geometric normal (oriented to the shading normal), shading normal and tangent of a
    /// triangle of an object at barycentrics (b1, b2). `ng_world` is the world-space face
    /// normal (any length) with counter-clockwise world winding.
    pub(crate) fn shading(
        &self,
        object: usize,
        prim: usize,
        b1: f32,
        b2: f32,
        ng_world: Vec3,
    ) -> (Vec3, Vec3, Option<Vec3>) {
        self.shading_unit(object, prim, b1, b2, unit_face_normal(ng_world))
    }

    /// [`Accel::shading`] from the unit face normal ([`unit_face_normal`]).
    fn shading_unit(
        &self,
        object: usize,
        prim: usize,
        b1: f32,
        b2: f32,
        mut ng: Vec3,
    ) -> (Vec3, Vec3, Option<Vec3>) {
        let mesh = &self.meshes[object];
        let xf = &self.objects[object];
        let has_normals = mesh.normals.len() == mesh.positions.len();
        if !has_normals && !xf.tangents {
            return (ng, ng, None); // a faceted mesh: nothing to interpolate
        }
        let b0 = 1.0 - b1 - b2;
        let idx = mesh.indices[prim].map(|i| i as usize);
        let mut ns = ng;
        if has_normals {
            let n =
                mesh.normals[idx[0]] * b0 + mesh.normals[idx[1]] * b1 + mesh.normals[idx[2]] * b2;
            let n = (xf.normal * n).normalize_or_zero();
            if n.is_finite() && n != Vec3::ZERO {
                ns = n;
                if ng.dot(ns) < 0.0 {
                    ng = -ng;
                }
            }
        }
        let tangent = mesh
            .tangents
            .as_ref()
            .filter(|_| xf.tangents)
            .and_then(|t| {
                let v = t[idx[0]] * b0 + t[idx[1]] * b1 + t[idx[2]] * b2;
                let v = xf.to_world.transform_vector3(v);
                v.is_finite().then_some(v)
            });
        (ng, ns, tangent)
    }

    /// World-space triangle `prim` of `object` with its counter-clockwise face normal
    /// (twice the area in length), for emissive-mesh sampling.
    pub(crate) fn world_triangle(&self, object: usize, prim: usize) -> Option<([Vec3; 3], Vec3)> {
        let xf = self.objects.get(object)?;
        if !xf.valid {
            return None;
        }
        let mesh = &self.meshes[object];
        let idx = mesh.indices.get(prim)?;
        if idx.iter().any(|&i| i as usize >= mesh.positions.len()) {
            return None;
        }
        let t = idx.map(|i| xf.to_world.transform_point3(mesh.positions[i as usize]));
        // The same face normal the hit path computes: normal matrix times the object-space
        // cross product, with the mirror sign, so both agree on which side is the front.
        let local = idx.map(|i| mesh.positions[i as usize]);
        let n = xf.normal * (local[1] - local[0]).cross(local[2] - local[0]) * xf.det_sign;
        let n = n.normalize_or_zero() * (t[1] - t[0]).cross(t[2] - t[0]).length();
        t.iter().all(|p| p.is_finite()).then_some((t, n))
    }

    pub(crate) fn mesh_of(&self, object: usize) -> Option<&lustre_core::mesh::TriangleMesh> {
        self.meshes.get(object).map(|m| m.as_ref())
    }
}

/// Everything both tests need about one ray in one space (world, or an instance's object
/// space): the 4-wide slab constants and the watertight test's shear, splatted.
struct RayConsts {
    rb: RayBox4,
    wr: WoopRayPack,
}

impl RayConsts {
    #[inline(always)]
    fn new(o: Vec3, d: Vec3) -> Option<RayConsts> {
        let w = WoopRay::new(o, d)?;
        Some(RayConsts {
            rb: RayBox4::new(o, d),
            wr: WoopRayPack::new(w.o, w.k, w.shear),
        })
    }
}

/// Per-ray constants of the watertight test: the axis permutation that makes z the
/// dominant direction axis, and the shear that maps the direction to +z.
#[derive(Clone, Copy, Debug)]
pub(crate) struct WoopRay {
    pub(crate) o: Vec3,
    /// Rows of the shear-and-permute transform: for a vertex v relative to the origin,
    /// (v . rx, v . ry) are the paper's (x, y) = (v[kx] - Sx v[kz], v[ky] - Sy v[kz]) and
    /// v . rz its z = Sz v[kz]. Each row has one or two non-zero entries, so the dot products
    /// round exactly as the paper's indexed expressions do (the extra terms are exact
    /// zeros); written this way the test needs no per-vertex indexing.
    pub(crate) rx: Vec3,
    pub(crate) ry: Vec3,
    pub(crate) rz: Vec3,
    /// The same transform as the paper writes it: axes (kx, ky, kz) and shear (Sx, Sy, Sz),
    /// for the 4-lane test, which indexes the packet's coordinate arrays instead.
    pub(crate) k: [usize; 3],
    pub(crate) shear: [f32; 3],
}

impl WoopRay {
    #[inline(always)]
    pub(crate) fn new(o: Vec3, d: Vec3) -> Option<WoopRay> {
        let a = d.abs().to_array();
        let kz = if a[0] > a[1] {
            if a[0] > a[2] {
                0
            } else {
                2
            }
        } else if a[1] > a[2] {
            1
        } else {
            2
        };
        let dd = d.to_array();
        if !(dd[kz] != 0.0) || !d.is_finite() || !o.is_finite() {
            return None;
        }
        // kx, ky follow kz cyclically (a table: `% 3` on a run-time value is two integer
        // divisions, a measurable share of a small scene's ray cost).
        let (mut kx, mut ky) = [(1, 2), (2, 0), (0, 1)][kz];
        // Keep the winding: swap x and y if the dominant component is negative.
        if dd[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        let (sx, sy, sz) = (dd[kx] / dd[kz], dd[ky] / dd[kz], 1.0 / dd[kz]);
        // Rows with one or two non-zero entries: unit(kx) - unit(kz) sx, unit(ky) -
        // unit(kz) sy, unit(kz) sz (the other entries are exact zeros).
        let (mut rx, mut ry, mut rz) = ([0.0f32; 3], [0.0f32; 3], [0.0f32; 3]);
        rx[kx] = 1.0;
        rx[kz] = -sx;
        ry[ky] = 1.0;
        ry[kz] = -sy;
        rz[kz] = sz;
        Some(WoopRay {
            o,
            rx: Vec3::from_array(rx),
            ry: Vec3::from_array(ry),
            rz: Vec3::from_array(rz),
            k: [kx, ky, kz],
            shear: [sx, sy, sz],
        })
    }

    /// Watertight ray-triangle test (Woop, Benthin, Wald 2013, Fig. 4 and section 4).
    /// Returns (t, b1, b2) with t in (0, tmax).
    /// The scalar form is what the tests check the 4-lane test
    /// ([`crate::bvh::wide::WoopRayPack`]) against, bit for bit; rays use the packet one.
    #[cfg_attr(not(test), allow(dead_code))]
    #[inline(always)]
    pub(crate) fn triangle(&self, tri: &[Vec3; 3], tmax: f32) -> Option<(f32, f32, f32)> {
        let a = tri[0] - self.o;
        let b = tri[1] - self.o;
        let c = tri[2] - self.o;
        let (ax, ay) = (a.dot(self.rx), a.dot(self.ry));
        let (bx, by) = (b.dot(self.rx), b.dot(self.ry));
        let (cx, cy) = (c.dot(self.rx), c.dot(self.ry));
        let mut u = cx * by - cy * bx;
        let mut v = ax * cy - ay * cx;
        let mut w = bx * ay - by * ax;
        // An edge function exactly zero may be a rounding artefact: redo it in double
        // precision, where the products of f32 values are exact (section 4 of the paper).
        if u == 0.0 || v == 0.0 || w == 0.0 {
            let (ax, ay, bx, by, cx, cy) = (
                ax as f64, ay as f64, bx as f64, by as f64, cx as f64, cy as f64,
            );
            u = (cx * by - cy * bx) as f32;
            v = (ax * cy - ay * cx) as f32;
            w = (bx * ay - by * ax) as f32;
        }
        if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
            return None;
        }
        let det = u + v + w;
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let t = u * a.dot(self.rz) + v * b.dot(self.rz) + w * c.dot(self.rz);
        if det < 0.0 {
            if t >= 0.0 || t < tmax * det {
                return None;
            }
        } else if t <= 0.0 || t > tmax * det {
            return None;
        }
        let inv = 1.0 / det;
        let t = t * inv;
        if !(t > 0.0 && t < tmax) {
            return None;
        }
        Some((t, v * inv, w * inv))
    }
}

/// A face normal (any length) made unit; +z where it has no direction (a degenerate
/// triangle), so that every hit has a usable frame.
#[inline]
fn unit_face_normal(n: Vec3) -> Vec3 {
    let n = n.normalize_or_zero();
    if n == Vec3::ZERO {
        Vec3::Z
    } else {
        n
    }
}

/// Closest parameter in (0, tmax) where a ray meets an analytic shape.
fn analytic_hit(shape: &Shape, o: Vec3, d: Vec3, tmax: f32) -> Option<f32> {
    match *shape {
        Shape::Sphere { center, radius } => {
            // Double precision keeps the quadratic stable for rays leaving the surface.
            let oc = (o - center).as_dvec3();
            let dd = d.as_dvec3();
            let a = dd.length_squared();
            let b = oc.dot(dd);
            let r = radius as f64;
            // Discriminant in the form that avoids cancellation (Hearn-Baker / pbrt-v4).
            let f = oc - dd * (b / a);
            let disc = r * r - f.length_squared();
            if !(disc >= 0.0) || a == 0.0 {
                return None;
            }
            let c = oc.length_squared() - r * r;
            let q = -(b + b.signum() * (disc * a).sqrt());
            let (mut t0, mut t1) = if q == 0.0 { (0.0, 0.0) } else { (c / q, q / a) };
            if t0 > t1 {
                std::mem::swap(&mut t0, &mut t1);
            }
            let tmax = tmax as f64;
            // The near root if it is ahead; the far root when the origin is inside.
            for t in [t0, t1] {
                if t > 1e-9 * (oc.length() + r) / a.sqrt() && t < tmax {
                    return Some(t as f32);
                }
            }
            None
        }
        Shape::Quad {
            corner, n, du, dv, ..
        } => {
            let denom = d.dot(n);
            if denom == 0.0 {
                return None;
            }
            let t = (corner - o).dot(n) / denom;
            if !(t > 0.0 && t < tmax) {
                return None;
            }
            let rel = o + d * t - corner;
            let s = rel.dot(du);
            let r = rel.dot(dv);
            ((0.0..=1.0).contains(&s) && (0.0..=1.0).contains(&r)).then_some(t)
        }
        Shape::Disc {
            center,
            normal,
            radius,
        } => {
            let denom = d.dot(normal);
            if denom == 0.0 {
                return None;
            }
            let t = (center - o).dot(normal) / denom;
            if !(t > 0.0 && t < tmax) {
                return None;
            }
            let rel = o + d * t - center;
            (rel.length_squared() <= radius * radius).then_some(t)
        }
        Shape::Mesh { .. } => None,
    }
}

/// Position (refined onto the shape) and outward / front normal of an analytic hit.
fn analytic_surface(shape: &Shape, p: Vec3) -> (Vec3, Vec3) {
    match *shape {
        Shape::Sphere { center, radius } => {
            let n = (p - center).normalize_or_zero();
            let n = if n == Vec3::ZERO { Vec3::Z } else { n };
            // Reproject onto the sphere: removes the error that grows with t (pbrt 3.9.4).
            (center + n * radius, n)
        }
        Shape::Quad { n, .. } => (p, n.normalize_or_zero()),
        Shape::Disc { normal, .. } => (p, normal),
        Shape::Mesh { .. } => (p, Vec3::Z),
    }
}

/// gamma is used by the box test; re-exported so tests can reason about the bound.
pub const BOX_GROW: f32 = 1.0 + 2.0 * gamma(3);

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Mat4, Quat};
    use lustre_core::camera::Camera;
    use lustre_core::light::AreaLight;
    use lustre_core::mesh::{Object, TriangleMesh};
    use lustre_core::sampling::{uniform_sphere, Rng};
    use lustre_core::scene::RenderSettings;
    use lustre_core::shading::Convention;
    use lustre_core::spectrum::Rgb;

    /// An n x n height field with shared vertices: every interior edge belongs to two
    /// triangles and every interior vertex to six, the cases where a non-watertight test leaks.
    fn height_field(n: u32, rng: &mut Rng) -> TriangleMesh {
        let mut positions = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                let h = 0.3 * rng.uniform();
                positions.push(Vec3::new(i as f32 / n as f32, h, j as f32 / n as f32) * 2.0 - 1.0);
            }
        }
        let row = n + 1;
        let mut indices = Vec::new();
        for j in 0..n {
            for i in 0..n {
                let a = j * row + i;
                indices.push([a, a + row, a + 1]);
                indices.push([a + 1, a + row, a + row + 1]);
            }
        }
        TriangleMesh {
            positions,
            normals: Vec::new(),
            tangents: None,
            uvs: None,
            indices,
        }
    }

    /// Random triangles of random sizes (some needle-thin) in the cube [-1, 1]^3.
    fn soup(n: u32, rng: &mut Rng) -> TriangleMesh {
        let mut positions = Vec::new();
        let mut indices = Vec::new();
        for k in 0..n {
            let c = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 2.0 - 1.0;
            let s = 0.02 + 0.3 * rng.uniform();
            for _ in 0..3 {
                positions.push(c + uniform_sphere(rng.uniform2()) * s);
            }
            indices.push([3 * k, 3 * k + 1, 3 * k + 2]);
        }
        TriangleMesh {
            positions,
            normals: Vec::new(),
            tangents: None,
            uvs: None,
            indices,
        }
    }

    fn scene(objects: Vec<Object>, area_lights: Vec<AreaLight>) -> Scene {
        Scene {
            camera: Camera {
                eye: Vec3::new(0.0, 0.0, 5.0),
                look_at: Vec3::ZERO,
                up: Vec3::Y,
                fov_y: 0.8,
                width: 8,
                height: 8,
                near: 0.01,
                far: 100.0,
                projection: lustre_core::camera::Projection::Perspective,
            },
            objects,
            // Every object's material 0: an object without one is left out.
            materials: vec![lustre_core::material::Material::single(
                "grey",
                "lambert",
                Arc::new(lustre_models::lambert::Lambert {
                    reflectance: lustre_core::spectrum::Color::Rgb(Rgb([0.5, 0.5, 0.5])),
                }),
            )],
            lights: Vec::new(),
            area_lights,
            background: Rgb::BLACK,
            environment: None,
            ambient: Rgb::BLACK,
            convention: Convention::Radiometric,
            settings: RenderSettings::default(),
        }
    }

    fn object(mesh: Arc<TriangleMesh>, transform: Mat4) -> Object {
        Object {
            name: "o".into(),
            mesh,
            transform,
            material: 0,
        }
    }

    /// The closest hit by testing every triangle of every instance with the scalar
    /// watertight test (and the analytic shapes), no tree: (t, instance, slot).
    fn brute_force(accel: &Accel, ray: &Ray) -> Option<(f32, u32, u32)> {
        let mut best: Option<(f32, u32, u32)> = None;
        for (i, inst) in accel.instances.iter().enumerate() {
            let found = match inst.shape {
                Shape::Mesh { blas } => {
                    let (o, d) = match inst.to_obj {
                        None => (ray.o, ray.d),
                        Some(m) => (m.transform_point3(ray.o), m.transform_vector3(ray.d)),
                    };
                    let Some(wr) = WoopRay::new(o, d) else {
                        continue;
                    };
                    let mut b: Option<(f32, u32)> = None;
                    for (s, tri) in accel.blas[blas as usize].tris.iter().enumerate() {
                        if let Some((t, _, _)) = wr.triangle(tri, ray.tmax) {
                            if b.is_none_or(|(bt, _)| t < bt) {
                                b = Some((t, s as u32));
                            }
                        }
                    }
                    b
                }
                _ => analytic_hit(&inst.shape, ray.o, ray.d, ray.tmax).map(|t| (t, 0)),
            };
            if let Some((t, s)) = found {
                if best.is_none_or(|(bt, _, _)| t < bt) {
                    best = Some((t, i as u32, s));
                }
            }
        }
        best
    }

    /// Scenes: flattened meshes (a height field and a soup, one object each), the same
    /// meshes instanced (shared by three objects each, rotated, scaled, one mirrored),
    /// and both with a quad and a sphere light.
    fn scenes(rng: &mut Rng) -> Vec<(&'static str, Scene, Arc<TriangleMesh>)> {
        let field = Arc::new(height_field(12, rng));
        let soup = Arc::new(soup(300, rng));
        let lights = vec![
            AreaLight {
                name: "q".into(),
                shape: AreaShape::Quad {
                    corner: Vec3::new(-0.5, 0.9, -0.5),
                    edge_u: Vec3::X,
                    edge_v: Vec3::Z,
                },
                color: Rgb::WHITE.into(),
                radiance: 1.0,
                two_sided: false,
            },
            AreaLight {
                name: "s".into(),
                shape: AreaShape::Sphere {
                    center: Vec3::new(0.3, -0.6, 0.2),
                    radius: 0.2,
                },
                color: Rgb::WHITE.into(),
                radiance: 1.0,
                two_sided: false,
            },
        ];
        let flat = scene(
            vec![
                object(field.clone(), Mat4::IDENTITY),
                object(soup.clone(), Mat4::IDENTITY),
            ],
            lights.clone(),
        );
        let xfs = [
            Mat4::from_scale_rotation_translation(
                Vec3::splat(0.7),
                Quat::from_rotation_y(0.4),
                Vec3::new(0.2, 0.1, 0.0),
            ),
            Mat4::from_scale_rotation_translation(
                Vec3::new(1.0, 0.5, 1.2),
                Quat::from_rotation_x(1.1),
                Vec3::new(-0.3, 0.0, 0.4),
            ),
            Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0)), // mirrored
        ];
        let mut objs = Vec::new();
        for m in [&field, &soup] {
            for xf in xfs {
                objs.push(object(m.clone(), xf));
            }
        }
        let instanced = scene(objs, lights);
        vec![
            ("flattened", flat, field.clone()),
            ("instanced", instanced, field),
        ]
    }

    /// Rays from random points outside and inside the scene in random directions, and rays
    /// aimed exactly at the height field's vertices and edge midpoints (world space for the
    /// flattened copy): (ray, aimed at an edge or vertex).
    fn rays(rng: &mut Rng, field: &TriangleMesh) -> Vec<(Ray, bool)> {
        let mut out = Vec::new();
        for _ in 0..4000 {
            let o = uniform_sphere(rng.uniform2()) * (0.5 + 3.0 * rng.uniform());
            let d = uniform_sphere(rng.uniform2());
            out.push((Ray::new(o, d, f32::INFINITY), false));
        }
        for t in &field.indices {
            for k in 0..3 {
                let a = field.positions[t[k] as usize];
                let b = field.positions[t[(k + 1) % 3] as usize];
                for target in [a, 0.5 * (a + b)] {
                    let o = Vec3::new(0.0, 3.0, 0.0) + uniform_sphere(rng.uniform2()) * 0.5;
                    out.push((Ray::new(o, target - o, f32::INFINITY), true));
                }
            }
        }
        out
    }

    #[test]
    fn wide_tree_closest_hit_equals_brute_force() {
        let mut rng = Rng::new(11, 0);
        for (name, scene, field) in scenes(&mut rng) {
            let accel = Accel::new(&scene);
            let (mut hits, mut exact) = (0, 0);
            for (ray, on_edge) in rays(&mut rng, &field) {
                let got = accel.intersect(&ray);
                let want = brute_force(&accel, &ray);
                assert_eq!(got.is_some(), want.is_some(), "{name}: {ray:?}");
                let (Some(h), Some((t, inst, slot))) = (got, want) else {
                    continue;
                };
                hits += 1;
                if h.t == t {
                    exact += 1;
                } else {
                    // Only where two triangles meet can the nearest t be reached by two
                    // neighbours whose rounded t differ by an ulp or so.
                    assert!(on_edge, "{name}: {ray:?}: {h:?} vs {t} {inst} {slot}");
                    assert!((h.t - t).abs() <= 1e-6 * t, "{name}: {ray:?}: {h:?} vs {t}");
                }
                // The reported triangle really is hit there, with those barycentrics.
                let inst = &accel.instances[h.inst as usize];
                if let Shape::Mesh { blas } = inst.shape {
                    let (o, d) = match inst.to_obj {
                        None => (ray.o, ray.d),
                        Some(m) => (m.transform_point3(ray.o), m.transform_vector3(ray.d)),
                    };
                    let tri = &accel.blas[blas as usize].tris[h.slot as usize];
                    let scalar = WoopRay::new(o, d).unwrap().triangle(tri, ray.tmax);
                    assert_eq!(scalar, Some((h.t, h.b1, h.b2)), "{name}: {ray:?}");
                }
            }
            assert!(hits > 2000, "{name}: only {hits} hits");
            assert!(exact * 100 > hits * 99, "{name}: {exact} of {hits} exact");
        }
    }

    #[test]
    fn every_simd_level_and_linear_top_level_give_the_same_hits() {
        let mut rng = Rng::new(12, 0);
        let mut linear = 0;
        let top = SimdLevel::detect();
        let levels: Vec<SimdLevel> = [SimdLevel::Baseline, SimdLevel::Avx2, SimdLevel::Avx512]
            .into_iter()
            .filter(|&l| l <= top)
            .collect();
        for (name, scene, field) in scenes(&mut rng) {
            let fast = Accel::new(&scene);
            linear += fast.linear_top as usize;
            // Every combination of the two choices against the default one.
            let variants: Vec<Accel> = levels
                .iter()
                .flat_map(|&l| [(l, false), (l, true)])
                .map(|(level, linear_top)| {
                    let mut a = Accel::new(&scene);
                    a.simd = level;
                    a.linear_top = linear_top && a.instances.len() <= LINEAR_TOP;
                    a
                })
                .collect();
            for (ray, _) in rays(&mut rng, &field) {
                let short = Ray { tmax: 0.7, ..ray };
                for v in &variants {
                    assert_eq!(fast.intersect(&ray), v.intersect(&ray), "{name}: {ray:?}");
                    assert_eq!(fast.occluded(&short), v.occluded(&short), "{name}: {ray:?}");
                }
            }
        }
        assert!(linear > 0, "no test scene has a linear top level");
    }

    #[test]
    fn visible_emitter_is_the_closest_hit_when_that_is_an_emitter() {
        let mut rng = Rng::new(13, 0);
        let mut seen = 0;
        for (name, scene, field) in scenes(&mut rng) {
            let accel = Accel::new(&scene);
            if accel.analytic.is_empty() {
                continue;
            }
            // Rays aimed at the lights as well as the test's own rays.
            let mut rays: Vec<Ray> = rays(&mut rng, &field).into_iter().map(|r| r.0).collect();
            for l in &scene.area_lights {
                let target = match l.shape {
                    AreaShape::Quad {
                        corner,
                        edge_u,
                        edge_v,
                    } => corner + edge_u * rng.uniform() + edge_v * rng.uniform(),
                    AreaShape::Disc { center, .. } | AreaShape::Sphere { center, .. } => center,
                    AreaShape::Mesh { .. } => continue,
                };
                for _ in 0..500 {
                    let o = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 8.0 - 4.0;
                    rays.push(Ray::new(o, target - o, f32::INFINITY));
                }
            }
            for ray in rays {
                let want = accel
                    .intersect(&ray)
                    .filter(|h| accel.analytic.contains(&h.inst));
                assert_eq!(accel.visible_emitter(&ray), want, "{name}: {ray:?}");
                seen += want.is_some() as usize;
            }
        }
        assert!(seen > 100, "only {seen} rays saw an emitter");
    }

    #[test]
    fn any_hit_agrees_with_closest_hit() {
        let mut rng = Rng::new(12, 0);
        for (name, scene, field) in scenes(&mut rng) {
            let accel = Accel::new(&scene);
            let (mut blocked, mut clear) = (0, 0);
            for (ray, _) in rays(&mut rng, &field) {
                // Segments ending before, at about, and beyond the closest hit.
                let t = accel.intersect(&ray).map_or(10.0, |h| h.t);
                for f in [0.5, 0.999, 1.001, 2.0] {
                    let seg = Ray::new(ray.o, ray.d, t * f);
                    let any = accel.occluded(&seg);
                    assert_eq!(any, accel.intersect(&seg).is_some(), "{name}: {seg:?}");
                    if any {
                        blocked += 1;
                    } else {
                        clear += 1;
                    }
                }
            }
            assert!(
                blocked > 1000 && clear > 1000,
                "{name}: {blocked} / {clear}"
            );
        }
    }

    /// The world-space tree's precomputed face shading agrees with interpolating the vertex
    /// normals at the hit (the general path, which instanced meshes and emissive-mesh
    /// samples take): the same geometric normal, shading normals within 1e-6; and a
    /// hit has a tangent exactly where its mesh has tangents and its material is
    /// anisotropic. Faceted walls with vertex normals (Cornell box), smooth and flat
    /// teapots, and Ward's brushed steel.
    #[test]
    fn face_shading_matches_interpolation_and_tangents_follow_anisotropy() {
        for name in [
            "cornell_box",
            "teapot_phong",
            "teapot_flat",
            "brushed_steel_teapot",
        ] {
            let scene = lustre_scene::example(name).unwrap().load().unwrap().scene;
            let accel = Accel::new(&scene);
            let cam = &scene.camera;
            let (mut flat, mut smooth, mut tangents, mut hits) = (0, 0, 0, 0);
            for j in 0..48 {
                for i in 0..64 {
                    let film = glam::Vec2::new(
                        (i as f32 + 0.5) * cam.width as f32 / 64.0,
                        (j as f32 + 0.5) * cam.height as f32 / 48.0,
                    );
                    let (o, d) = cam.ray_through(film);
                    let ray = Ray::new(o, d, f32::INFINITY);
                    let Some(hit) = accel.intersect(&ray) else {
                        continue;
                    };
                    let inst = &accel.instances[hit.inst as usize];
                    let Shape::Mesh { blas } = inst.shape else {
                        continue;
                    };
                    let s = accel.surface(&ray, &hit);
                    let object = s.object.unwrap();
                    let bl = &accel.blas[blas as usize];
                    let (_, prim) = bl.ids[hit.slot as usize];
                    let t = bl.tris[hit.slot as usize];
                    let xf = &accel.objects[object];
                    let cross = (t[1] - t[0]).cross(t[2] - t[0]);
                    let ng_world = match inst.to_obj {
                        None => cross,
                        Some(_) => xf.normal * cross * xf.det_sign,
                    };
                    let (ng, ns, _) =
                        accel.shading(object, prim as usize, hit.b1, hit.b2, ng_world);
                    assert!(
                        (s.ng - ng).length() < 1e-6,
                        "{name}: ng {:?} vs {ng:?}",
                        s.ng
                    );
                    assert!(
                        (s.ns - ns).length() < 1e-6,
                        "{name}: ns {:?} vs {ns:?}",
                        s.ns
                    );
                    let o = &scene.objects[object];
                    let anisotropic = scene.materials[o.material]
                        .lobes()
                        .contains(LobeFlags::ANISOTROPIC);
                    assert_eq!(
                        s.tangent.is_some(),
                        anisotropic && o.mesh.tangents.is_some(),
                        "{name}: object {}",
                        o.name
                    );
                    hits += 1;
                    tangents += s.tangent.is_some() as usize;
                    if inst.to_obj.is_none() {
                        match bl.faces[hit.slot as usize].flat_ns {
                            Some(_) => flat += 1,
                            None => smooth += 1,
                        }
                    }
                }
            }
            assert!(hits > 500, "{name}: {hits} hits");
            match name {
                // Every face but the measured left wall, which bends a little (its two
                // triangles share averaged vertex normals), is planar.
                "cornell_box" => assert!(flat > hits * 3 / 4 && smooth > 0, "{flat} {smooth}"),
                "teapot_phong" => assert!(smooth > hits / 4, "{name}: {smooth} smooth"),
                "brushed_steel_teapot" => assert!(tangents > hits / 4, "{tangents} tangents"),
                _ => {}
            }
        }
    }
}
