//! Stage 5: the fragment stage. Each visible pixel of a tile is shaded once, by the mode's
//! rule for *where* lighting is evaluated; *what* is evaluated is always the material's BRDF
//! through `lustre_core::shading::direct_lighting`.
//!
//! - Flat: the face normal, lighting evaluated once per triangle at its centroid.
//! - Gouraud: the vertex intensities of the vertex stage, interpolated.
//! - Phong: the normal interpolated and renormalised per pixel, lighting evaluated per pixel
//!   at the interpolated world position; its common case eight pixels at a time, with the
//!   same bytes (the `phong_lanes` module).

use crate::fast_phong::{self, SeriesCache, SpanWalk};
use crate::phong_lanes::Batch;
use crate::scan::PixelRect;
use crate::tile::{Visibility, NO_TRIANGLE};
use crate::vertex::{shading_frame, Vertices};
use crate::{Context, Geometry};
use lustre_core::brdf::Brdf;
use lustre_core::material::Material;
use lustre_core::math::{Vec3, Vec4};
use lustre_core::scene::ShadingMode;
use lustre_core::spectrum::Spectrum;
use lustre_core::texture::footprint::{FootprintPlane, UvTriangle};
use lustre_core::texture::material::{PointMaterial, PointMaterials};
use lustre_core::texture::TexPoint;

mod flat_gouraud;
use flat_gouraud::{flat_intensity, gouraud_relief, FlatCache};

/// One triangle as the fragment stage sees it.
#[derive(Clone, Copy)]
pub(crate) struct TriangleRef<'g> {
    pub verts: &'g Vertices,
    pub v: [usize; 3],
    /// Index into the object table.
    pub object: usize,
    /// The original (unclipped) triangle's global number.
    pub original: u32,
}

impl Geometry {
    /// Look up a triangle by its global number (original or clipped).
    pub(crate) fn triangle(&self, ctx: &Context, gid: u32) -> TriangleRef<'_> {
        self.triangle_near(ctx, gid, &mut 0)
    }

    /// As `triangle`, trying the object `hint` first (updated to the object found): pixels
    /// of a tile mostly show one object, and this skips the search.
    pub(crate) fn triangle_near(
        &self,
        ctx: &Context,
        gid: u32,
        hint: &mut usize,
    ) -> TriangleRef<'_> {
        if gid < self.total_tris {
            let in_object =
                |o: &crate::vertex::ObjectInfo| o.tri_base <= gid && gid - o.tri_base < o.tri_count;
            let object = match self.objects.get(*hint) {
                Some(o) if in_object(o) => *hint,
                _ => self.objects.partition_point(|o| o.tri_base <= gid) - 1,
            };
            *hint = object;
            let o = &self.objects[object];
            let idx = ctx.scene.objects[o.index].mesh.indices[(gid - o.tri_base) as usize];
            let base = o.vertex_base as usize;
            TriangleRef {
                verts: &self.vertices,
                v: idx.map(|i| base + i as usize),
                object,
                original: gid,
            }
        } else {
            let k = gid - self.total_tris;
            let c = self.clip_bases.partition_point(|&b| b <= k) - 1;
            let chunk = &self.chunks[c];
            let t = &chunk.clipped_tris[(k - self.clip_bases[c]) as usize];
            TriangleRef {
                verts: &chunk.clipped_verts,
                v: t.v.map(|i| i as usize),
                object: t.object as usize,
                original: t.original,
            }
        }
    }
}

/// The unit face normal of a triangle in world space, facing the side its counter-clockwise
/// winding faces (a mirroring transform reverses the cross product).
fn face_normal(tri: &TriangleRef, mirrors: bool) -> Vec3 {
    let p = tri.v.map(|i| tri.verts.world[i]);
    let n = (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero();
    if mirrors {
        -n
    } else {
        n
    }
}

/// The original (unclipped) triangle of `tri` with its UVs, or None when its mesh has none.
fn uv_triangle(ctx: &Context, geo: &Geometry, tri: &TriangleRef) -> Option<UvTriangle> {
    let o = &geo.objects[tri.object];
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
    match (world, uv) {
        ([Some(a), Some(b), Some(c)], [Some(x), Some(y), Some(z)]) => Some(UvTriangle {
            p: [a, b, c],
            uv: [x, y, z],
        }),
        _ => None,
    }
}

/// The texture-space point at world point `p` of a triangle: UV from the original (unclipped)
/// triangle's vertices, the footprint from the camera (`lustre_core::texture::footprint`).
fn texture_point(ctx: &Context, geo: &Geometry, tri: &TriangleRef, p: Vec3) -> TexPoint {
    match uv_triangle(ctx, geo, tri) {
        Some(t) => ctx.footprint.at(&t, p),
        None => TexPoint::default(),
    }
}

/// What the texture points of one original triangle share.
#[derive(Clone, Copy)]
pub(crate) enum TrianglePlane {
    /// The mesh has no UVs: every point reads UV (0, 0) with no footprint.
    NoUvs,
    /// A degenerate triangle: its first corner's UV, no footprint.
    Degenerate(lustre_core::math::Vec2),
    Plane(FootprintPlane),
}

impl TrianglePlane {
    /// The texture-space point at world point `p` of the triangle.
    #[inline]
    pub(crate) fn at(&self, p: &Vec3) -> TexPoint {
        match self {
            TrianglePlane::Plane(plane) => plane.at(p),
            TrianglePlane::Degenerate(uv) => TexPoint::at(*uv),
            TrianglePlane::NoUvs => TexPoint::default(),
        }
    }
}

/// A tile's state for textured Phong shading: the last original triangle's footprint
/// constants, and the point materials (see [`PointMaterials`]).
pub(crate) struct TextureState {
    plane: Option<(u32, TrianglePlane)>,
    points: PointMaterials,
}

impl TextureState {
    pub(crate) fn new() -> TextureState {
        TextureState {
            plane: None,
            points: PointMaterials::new(),
        }
    }

    /// The footprint constants of a triangle's original triangle, made once per original
    /// triangle.
    #[inline]
    pub(crate) fn plane(
        &mut self,
        ctx: &Context,
        geo: &Geometry,
        tri: &TriangleRef,
    ) -> TrianglePlane {
        match self.plane {
            Some((original, plane)) if original == tri.original => plane,
            _ => {
                let plane = match uv_triangle(ctx, geo, tri) {
                    None => TrianglePlane::NoUvs,
                    Some(t) => match ctx.footprint.plane(&t) {
                        Some(plane) => TrianglePlane::Plane(plane),
                        None => TrianglePlane::Degenerate(t.uv[0]),
                    },
                };
                self.plane = Some((tri.original, plane));
                plane
            }
        }
    }

    /// [`texture_point`], with the triangle's constants made once per original triangle.
    #[inline]
    fn point(&mut self, ctx: &Context, geo: &Geometry, tri: &TriangleRef, p: Vec3) -> TexPoint {
        self.plane(ctx, geo, tri).at(&p)
    }

    /// The material of a triangle at world point `p`, as [`material_at`] gives it.
    #[inline]
    fn material<'s>(
        &'s mut self,
        ctx: &'s Context,
        geo: &Geometry,
        tri: &TriangleRef,
        material: usize,
        p: Vec3,
    ) -> &'s Material {
        let m = &ctx.scene.materials[material];
        match &m.textures {
            None => m,
            Some(t) => {
                let tp = self.point(ctx, geo, tri, p);
                self.points.at(t, m, &tp, ctx.scene.settings.color_mode)
            }
        }
    }
}

/// The material of a triangle at world point `p`: itself, or rebuilt there when textured.
#[inline]
fn material_at<'m>(
    ctx: &'m Context,
    geo: &Geometry,
    tri: &TriangleRef,
    material: usize,
    p: Vec3,
) -> PointMaterial<'m> {
    let m = &ctx.scene.materials[material];
    match &m.textures {
        None => PointMaterial::Uniform(m),
        Some(_) => m.at_point_in(
            &texture_point(ctx, geo, tri, p),
            ctx.scene.settings.color_mode,
        ),
    }
}

/// Barycentric weights of a point of a triangle's plane.
fn barycentrics(t: [Vec3; 3], q: Vec3) -> Option<[f32; 3]> {
    let (v0, v1, v2) = (t[1] - t[0], t[2] - t[0], q - t[0]);
    let (d00, d01, d11) = (v0.dot(v0), v0.dot(v1), v1.dot(v1));
    let (d20, d21) = (v2.dot(v0), v2.dot(v1));
    let det = d00 * d11 - d01 * d01;
    if det.abs() <= 0.0 || !det.is_finite() {
        return None;
    }
    let b1 = (d11 * d20 - d01 * d21) / det;
    let b2 = (d00 * d21 - d01 * d20) / det;
    Some([1.0 - b1 - b2, b1, b2])
}

/// Shade one visible fragment with weights (b1, b2) of its triangle's corners 1 and 2.
fn shade(
    ctx: &Context,
    geo: &Geometry,
    tri: &TriangleRef,
    b1: f32,
    b2: f32,
    flat: &mut FlatCache,
    tex: &mut TextureState,
) -> Spectrum {
    let b0 = 1.0 - b1 - b2;
    let [i0, i1, i2] = tri.v;
    let verts = tri.verts;
    match ctx.shading {
        ShadingMode::Flat => flat.get(tri.original, || flat_intensity(ctx, geo, tri.original)),
        ShadingMode::Gouraud => {
            let obj = &geo.objects[tri.object];
            if ctx.scene.materials[obj.material].relief.is_some() {
                return gouraud_relief(ctx, geo, tri, [b0, b1, b2], flat);
            }
            verts.intensity[i0] * b0 + verts.intensity[i1] * b1 + verts.intensity[i2] * b2
        }
        ShadingMode::Phong => phong_at_in(ctx, geo, tri, b1, b2, tex),
        // The span walk of `shade_tile` or the series at a sample position: not reached.
        ShadingMode::FastPhong => phong_at(ctx, geo, tri, b1, b2),
    }
}

/// Phong shading's lighting of a triangle's point with weights (b1, b2): the normal
/// interpolated and renormalised, lit at the interpolated world position.
pub(crate) fn phong_at(
    ctx: &Context,
    geo: &Geometry,
    tri: &TriangleRef,
    b1: f32,
    b2: f32,
) -> Spectrum {
    let p = interpolated_point(tri, b1, b2);
    let material = material_at(ctx, geo, tri, geo.objects[tri.object].material, p);
    phong_lit(ctx, geo, tri, b1, b2, p, material.as_ref())
}

/// [`phong_at`] with a tile's texture state.
fn phong_at_in(
    ctx: &Context,
    geo: &Geometry,
    tri: &TriangleRef,
    b1: f32,
    b2: f32,
    tex: &mut TextureState,
) -> Spectrum {
    let p = interpolated_point(tri, b1, b2);
    let material = tex.material(ctx, geo, tri, geo.objects[tri.object].material, p);
    phong_lit(ctx, geo, tri, b1, b2, p, material)
}

/// The world point of a triangle with weights (b1, b2).
#[inline]
fn interpolated_point(tri: &TriangleRef, b1: f32, b2: f32) -> Vec3 {
    let b0 = 1.0 - b1 - b2;
    let [i0, i1, i2] = tri.v;
    let world = &tri.verts.world;
    world[i0] * b0 + world[i1] * b1 + world[i2] * b2
}

/// Phong shading's lighting at the point `p` of weights (b1, b2) with its material.
#[inline]
fn phong_lit(
    ctx: &Context,
    geo: &Geometry,
    tri: &TriangleRef,
    b1: f32,
    b2: f32,
    p: Vec3,
    material: &Material,
) -> Spectrum {
    let b0 = 1.0 - b1 - b2;
    let [i0, i1, i2] = tri.v;
    let verts = tri.verts;
    let obj = &geo.objects[tri.object];
    let brdf: &dyn Brdf = material;
    let interpolated = verts.normal[i0] * b0 + verts.normal[i1] * b1 + verts.normal[i2] * b2;
    // Renormalise; a mesh without usable normals falls back to the face normal.
    let ng = face_normal(tri, obj.mirrors);
    let mut n = interpolated.normalize_or_zero();
    if n == Vec3::ZERO {
        n = ng;
    }
    let tangent = obj
        .use_tangents
        .then(|| verts.tangent[i0] * b0 + verts.tangent[i1] * b1 + verts.tangent[i2] * b2);
    let wo = ctx.scene.camera.toward_camera(p);
    // Two-sided: the one rule of lustre_core::two_sided (the tracer applies it too).
    let (n, ng) = lustre_core::two_sided::facing_viewer(n, ng, wo);
    let frame = shading_frame(n, tangent, obj.use_tangents);
    match crate::relief::relief_frame(ctx, geo, tri, p, &frame, ng, wo) {
        Some(perturbed) => {
            crate::relief::light_above(ctx, obj.material, brdf, p, ng, &perturbed, wo)
        }
        None => ctx.light(obj.material, brdf, p, ng, &frame, wo),
    }
}

/// Shade every pixel of a resolved tile and resolve its samples (see the `samples`
/// module); pixels no triangle covers get the background. None when the render was
/// cancelled (looked at before each batch of one tile row's worth of pixels).
pub(crate) fn shade_tile(ctx: &Context, geo: &Geometry, vis: &Visibility) -> Option<Vec<[f32; 3]>> {
    let mut shader = PixelShader {
        ctx,
        geo,
        flat: FlatCache::new(),
        tex: TextureState::new(),
        series: SeriesCache::new(),
        rect: vis.rect,
        walk: None,
        last: None,
        object_hint: 0,
        run: None,
        laned: None,
    };
    let samples = vis.samples;
    let rect = vis.rect;
    let w = rect.width();
    let batch = crate::tile::TILE as usize * samples;
    let mut out = Vec::with_capacity(vis.id.len() / samples);
    // The tile's background, made once for the whole tile (interpolated over pixel blocks,
    // see the background module) where some sample shows it, in the blocks with such a
    // sample.
    let shown = |part: PixelRect| {
        (part.y0..part.y1).any(|y| {
            let row = (y - rect.y0) as usize * w;
            let (a, b) = (
                row + (part.x0 - rect.x0) as usize,
                row + (part.x1 - rect.x0) as usize,
            );
            vis.id[a * samples..b * samples].contains(&NO_TRIANGLE)
        })
    };
    let background = (!ctx.background.is_uniform() && vis.id.contains(&NO_TRIANGLE))
        .then(|| ctx.background.tile_where(rect, shown));
    let uniform = ctx.background.colour();
    let background_at = |k: usize| background.as_ref().map_or(uniform, |b| b[k]);
    // Per-pixel Phong's common case queues pixels for the eight-lane kernel; a queued
    // pixel's place in `out` is filled when its batch is shaded.
    let mut lanes = (samples == 1 && ctx.lanes.is_some()).then(Batch::new);
    for (ids, attrs) in vis.id.chunks(batch).zip(vis.attrs.chunks(batch)) {
        if ctx.cancelled() {
            return None;
        }
        for (ids, attrs) in ids.chunks_exact(samples).zip(attrs.chunks_exact(samples)) {
            let k = out.len();
            // An uncovered pixel (most of a tile at the edge of an object) needs nothing else;
            // the queue is unchanged, so it cannot have filled.
            if samples == 1 && ids[0] == NO_TRIANGLE {
                out.push(background_at(k));
                continue;
            }
            // The pixel's coordinates, made only where a pixel is shaded here (a queued
            // pixel's kernel needs none).
            let pixel = || [rect.x0 + (k % w) as i64, rect.y0 + (k / w) as i64];
            out.push(if samples == 1 {
                match ids[0] {
                    NO_TRIANGLE => background_at(k),
                    gid if lanes
                        .as_mut()
                        .is_some_and(|q| shader.queue(q, gid, attrs[0], k)) =>
                    {
                        [0.0; 3]
                    }
                    gid => shader.pixel(gid, attrs[0], pixel()),
                }
            } else {
                // The background is looked up only for a pixel some sample of which is uncovered.
                let background = if ids.contains(&NO_TRIANGLE) {
                    background_at(k)
                } else {
                    [0.0; 3]
                };
                shader.resolve(ids, attrs, pixel(), background)
            });
            if let Some(queue) = lanes.as_mut().filter(|q| q.is_full()) {
                shader.shade_queued(queue, &mut out);
            }
        }
    }
    if let Some(queue) = &mut lanes {
        shader.shade_queued(queue, &mut out);
    }
    Some(out)
}

/// The fragment stage's state while shading one tile.
struct PixelShader<'c, 'g> {
    ctx: &'c Context<'c>,
    geo: &'g Geometry,
    flat: FlatCache,
    tex: TextureState,
    series: SeriesCache,
    /// The tile being shaded.
    rect: PixelRect,
    /// Fast Phong's forward differences along the current span.
    walk: Option<SpanWalk>,
    /// Neighbouring pixels often show the same clipped triangle: its lookup is kept.
    last: Option<(u32, TriangleRef<'g>)>,
    object_hint: usize,
    /// The object of the last original triangle looked up.
    run: Option<ObjectRun<'c>>,
    /// The last object `queue` met (its index into the object table) and what it takes
    /// from it, or None where the lane kernel does not shade it (pixels of a tile mostly
    /// show one object).
    laned: Option<(usize, Option<Laned>)>,
}

/// What the lane queue takes from an object it shades.
#[derive(Clone, Copy)]
struct Laned {
    material: usize,
    /// The object's transform mirrors space.
    mirrors: bool,
    /// Its material is textured.
    textured: bool,
}

/// What [`Geometry::triangle_near`] reads of one object to find its original triangles.
#[derive(Clone, Copy)]
struct ObjectRun<'c> {
    /// Index into the object table.
    object: usize,
    tri_base: u32,
    tri_count: u32,
    vertex_base: usize,
    indices: &'c [[u32; 3]],
}

impl<'c, 'g> PixelShader<'c, 'g> {
    /// [`Geometry::triangle_near`]: an original triangle of the last object met is made
    /// from that object's index list directly, any other triangle looked up (a clipped
    /// one kept while consecutive pixels show it). The first case is inlined into the pixel
    /// loop (almost every pixel of a dense mesh), the others a call.
    #[inline(always)]
    fn triangle(&mut self, gid: u32) -> TriangleRef<'g> {
        if let Some(run) = &self.run {
            if gid.wrapping_sub(run.tri_base) < run.tri_count {
                let idx = run.indices[(gid - run.tri_base) as usize];
                return TriangleRef {
                    verts: &self.geo.vertices,
                    v: idx.map(|i| run.vertex_base + i as usize),
                    object: run.object,
                    original: gid,
                };
            }
        }
        self.triangle_looked_up(gid)
    }

    /// [`Self::triangle`] of a triangle outside the last object's run.
    #[inline(never)]
    fn triangle_looked_up(&mut self, gid: u32) -> TriangleRef<'g> {
        match &self.last {
            Some((id, tri)) if *id == gid => *tri,
            _ => {
                let tri = self.geo.triangle_near(self.ctx, gid, &mut self.object_hint);
                if gid < self.geo.total_tris {
                    let o = &self.geo.objects[tri.object];
                    self.run = Some(ObjectRun {
                        object: tri.object,
                        tri_base: o.tri_base,
                        tri_count: o.tri_count,
                        vertex_base: o.vertex_base as usize,
                        indices: &self.ctx.scene.objects[o.index].mesh.indices,
                    });
                } else {
                    self.last = Some((gid, tri));
                }
                tri
            }
        }
    }

    /// The triangle's series in this tile; `at` is a point of the triangle (where it is
    /// first met in the tile).
    fn series(&mut self, gid: u32, tri: &TriangleRef, at: [f32; 2]) -> fast_phong::Series {
        let (ctx, geo) = (self.ctx, self.geo);
        let rect = self.rect;
        self.series
            .get(gid, || fast_phong::series(ctx, geo, tri, rect, at))
    }

    /// The colour of triangle `gid` where its interpolated attributes are `a`, at screen
    /// point `at` (pixels; where fast Phong evaluates its series).
    fn at(&mut self, gid: u32, a: Vec4, at: [f32; 2]) -> [f32; 3] {
        let tri = self.triangle(gid);
        let c = if self.ctx.shading == ShadingMode::FastPhong {
            self.series(gid, &tri, at).at(at[0], at[1])
        } else {
            // Perspective-correct weights: (b/w) / (1/w). In screen mode q is 1.
            let inv_q = 1.0 / a.y;
            shade(
                self.ctx,
                self.geo,
                &tri,
                a.z * inv_q,
                a.w * inv_q,
                &mut self.flat,
                &mut self.tex,
            )
        }
        .sanitized();
        self.with_emission(&tri, [c[0], c[1], c[2]])
    }

    /// Queue pixel `slot` (triangle `gid`, attributes `a`) for the lane kernel; false (nothing queued) where its material is not the
    /// kernel's case.
    fn queue(&mut self, queue: &mut Batch<'g>, gid: u32, a: Vec4, slot: usize) -> bool {
        let Some(lanes) = &self.ctx.lanes else {
            return false;
        };
        let tri = self.triangle(gid);
        let laned = match self.laned {
            Some((object, laned)) if object == tri.object => laned,
            _ => {
                let obj = &self.geo.objects[tri.object];
                let laned = (!obj.use_tangents && lanes.accepts(obj.material)).then(|| Laned {
                    material: obj.material,
                    mirrors: obj.mirrors,
                    textured: self.ctx.scene.materials[obj.material].textures.is_some(),
                });
                self.laned = Some((tri.object, laned));
                laned
            }
        };
        let Some(Laned {
            material,
            mirrors,
            textured,
        }) = laned
        else {
            return false;
        };
        queue.push(slot, tri, material, mirrors, a);
        if textured {
            let plane = self.tex.plane(self.ctx, self.geo, &tri);
            queue.set_texture_plane(plane);
        }
        true
    }

    /// Shade the queued pixels into their places in `out` and empty the queue.
    fn shade_queued(&mut self, queue: &mut Batch<'g>, out: &mut [[f32; 3]]) {
        let Some(lanes) = &self.ctx.lanes else {
            return;
        };
        let lit = lanes.shade(queue, &self.ctx.scene.materials, &self.ctx.shader);
        let emitters = !self.ctx.emission.is_empty();
        for (l, c) in lit.iter().enumerate().take(queue.len) {
            let c = [c[0], c[1], c[2]];
            out[queue.slot[l]] = match queue.tri[l] {
                Some(tri) if emitters => self.with_emission(&tri, c),
                _ => c,
            };
        }
        queue.len = 0;
    }

    /// Add what an emissive mesh sends to the viewer from the side it sees.
    fn with_emission(&self, tri: &TriangleRef, c: [f32; 3]) -> [f32; 3] {
        let obj = &self.geo.objects[tri.object];
        let Some((le, two_sided)) = self.ctx.emission.get(obj.index).copied().flatten() else {
            return c;
        };
        let corner = tri.verts.world[tri.v[0]];
        if two_sided
            || face_normal(tri, obj.mirrors).dot(self.ctx.scene.camera.toward_camera(corner)) > 0.0
        {
            [c[0] + le[0], c[1] + le[1], c[2] + le[2]]
        } else {
            c
        }
    }

    /// One sample per pixel. Fast Phong walks its series by forward differences while
    /// consecutive pixels of a row show the same triangle.
    fn pixel(&mut self, gid: u32, a: Vec4, pixel: [i64; 2]) -> [f32; 3] {
        let centre = [pixel[0] as f32 + 0.5, pixel[1] as f32 + 0.5];
        if self.ctx.shading != ShadingMode::FastPhong {
            return self.at(gid, a, centre);
        }
        let value = match self.walk {
            Some(w) if w.gid == gid && w.y == pixel[1] && w.x + 1 == pixel[0] => {
                let value = w.value + w.step;
                self.walk = Some(SpanWalk {
                    x: pixel[0],
                    value,
                    step: w.step + w.step2,
                    ..w
                });
                value
            }
            _ => {
                let tri = self.triangle(gid);
                let s = self.series(gid, &tri, centre);
                let value = s.at(centre[0], centre[1]);
                self.walk = Some(SpanWalk {
                    gid,
                    x: pixel[0],
                    y: pixel[1],
                    value,
                    step: s.step(centre[0], centre[1]),
                    step2: s.step2(),
                });
                value
            }
        };
        let c = value.sanitized();
        if self.ctx.emission.is_empty() {
            return [c[0], c[1], c[2]];
        }
        let tri = self.triangle(gid);
        self.with_emission(&tri, [c[0], c[1], c[2]])
    }

    /// One antialiased pixel from its samples: lit once per triangle at the centroid of the
    /// samples it won (or once per sample with sample shading), weighted by its share of
    /// the samples; uncovered samples add the background.
    fn resolve(
        &mut self,
        ids: &[u32],
        attrs: &[Vec4],
        pixel: [i64; 2],
        background: [f32; 3],
    ) -> [f32; 3] {
        let offsets = &self.ctx.samples;
        let to_px = 1.0 / crate::scan::SUBPIXEL as f32;
        let position = |sum: [i64; 2], count: u32| {
            [
                pixel[0] as f32 + 0.5 + sum[0] as f32 * to_px / count as f32,
                pixel[1] as f32 + 0.5 + sum[1] as f32 * to_px / count as f32,
            ]
        };
        let mut sum = [0.0f32; 3];
        let mut add = |c: [f32; 3], weight: f32| {
            for (s, c) in sum.iter_mut().zip(c) {
                *s += c * weight;
            }
        };
        for (j, &gid) in ids.iter().enumerate() {
            if gid == NO_TRIANGLE {
                add(background, 1.0);
            } else if self.ctx.sample_shading {
                add(self.at(gid, attrs[j], position(offsets[j], 1)), 1.0);
            } else if !ids[..j].contains(&gid) {
                // The first sample of this triangle: light the group once.
                let (mut count, mut total, mut offset) = (0u32, Vec4::ZERO, [0i64; 2]);
                for k in j..ids.len() {
                    if ids[k] == gid {
                        count += 1;
                        total += attrs[k];
                        offset = [offset[0] + offsets[k][0], offset[1] + offsets[k][1]];
                    }
                }
                let c = self.at(gid, total / count as f32, position(offset, count));
                add(c, count as f32);
            }
        }
        let scale = 1.0 / ids.len() as f32;
        sum.map(|s| s * scale)
    }
}
