//! What a hit is: the emitter or object it belongs to, its world-space surface (position,
//! geometric and shading normals, UVs) and its shading frame.

use super::primitive::{analytic_hit, both_finite};
use super::*;

impl Accel {
    /// Whether every emitter of the scene can be tested on its own, so that
    /// [`Accel::visible_emitter`] can find what a ray sees of the emitters: analytic shapes,
    /// and emissive meshes flattened into the world tree (not instanced ones).
    pub fn emitters_testable_alone(&self) -> bool {
        self.emitters_alone
    }

    /// The nearest emitter along the ray if nothing blocks it: the hit [`Accel::intersect`]
    /// returns when that is an emitter (tested equal), found by one test per analytic
    /// emitter and one packet test per eight emissive mesh triangles and, only when one is
    /// met, an any-hit query up to 5e-7 short of it (a blocker closer to the light than
    /// that is not seen). A path that ends at its next vertex needs nothing else (what it
    /// sees counts only if it emits), and most such rays miss every light, so this replaces
    /// their closest-hit query.
    pub fn visible_emitter(&self, ray: &Ray) -> Option<Hit> {
        if !both_finite(ray.o, ray.d) {
            return None;
        }
        let mut best = self.closest_emitter_triangle(ray, ray.tmax);
        let mut tmax = best.map_or(ray.tmax, |h| h.t);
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
        let object = self.object_of(hit)?;
        self.object_light[object].map(|l| l as usize)
    }

    /// World-space geometry at a hit.
    #[inline(always)]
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
    pub(super) fn shading_unit(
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

    /// The geometric normal [`Accel::shading`] returns for triangle `prim` of `object` (world
    /// face normal `ng_world`, any length) at every point of the triangle, where that does
    /// not depend on the point: always for a mesh without vertex normals, and for one with
    /// them where all three vertex normals (through the normal matrix) lie clearly on one
    /// side of the face, more than 1e-3 of the longest of them from its plane. Then every
    /// convex combination lies on that side too, with a margin far above rounding (and the
    /// few 1e-7 by which a rounded barycentric can fall below zero), so the orientation
    /// `shading` picks from the interpolated normal is that side's. None otherwise.
    pub(crate) fn constant_geometric_normal(
        &self,
        object: usize,
        prim: usize,
        ng_world: Vec3,
    ) -> Option<Vec3> {
        let ng = unit_face_normal(ng_world);
        let mesh = self.meshes.get(object)?;
        let xf = self.objects.get(object)?;
        if mesh.normals.len() != mesh.positions.len() {
            return Some(ng);
        }
        let idx = mesh.indices.get(prim)?;
        let normals = idx.map(|i| xf.normal * mesh.normals[i as usize]);
        let longest = normals.iter().map(|n| n.length()).fold(0.0f32, f32::max);
        // Lengths far from 1 could underflow or overflow in the interpolation's squares.
        if !(longest > 1e-10 && longest < 1e10) {
            return None;
        }
        let margin = 1e-3 * longest;
        if normals.iter().all(|n| ng.dot(*n) > margin) {
            Some(ng)
        } else if normals.iter().all(|n| ng.dot(*n) < -margin) {
            Some(-ng)
        } else {
            None
        }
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

/// A face normal (any length) made unit; +z where it has no direction (a degenerate
/// triangle), so that every hit has a usable frame.
#[inline]
pub(super) fn unit_face_normal(n: Vec3) -> Vec3 {
    let n = n.normalize_or_zero();
    if n == Vec3::ZERO {
        Vec3::Z
    } else {
        n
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
