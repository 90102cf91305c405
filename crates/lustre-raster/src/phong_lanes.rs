//! Phong shading eight pixels at a time: the fragment stage's common case (per-pixel Phong,
//! one sample per pixel, RGB, point and directional lights, with or without an
//! environment, uniform or textured materials without normal or bump maps, no shadow test)
//! with the geometry of lighting evaluated in lanes (a textured lane's material at its
//! point: the `lane_textures` module).
//!
//! A tile's visible pixels are queued into a [`Batch`]: per lane, its triangle's corner
//! positions and normals, its geometric normal and the pixel's interpolated weights,
//! structure of arrays. The lanes then compute, for all eight pixels together, what
//! `fragment::phong_at` and `lustre_core::shading::direct_lighting` compute for one: the
//! perspective-correct weights, the interpolated position and renormalised normal, the
//! direction to the viewer, the two-sided orientation of `lustre_core::two_sided`, the
//! shading frame (`Frame::from_normal`), and per light the incidence and both directions in
//! the local frame, and the sum over lights: each light's falloff and scale, and the
//! reflection model through `Brdf::eval_lanes` for the lanes that share a material (a
//! model without a lane form of its own evaluates them one by one with `eval`; a lane
//! alone takes `eval`). The environment's term is `Shader::environment_rgb_lanes`
//! (`lustre_core::ibl::lanes`), given the lanes' frames.
//!
//! The lane code performs the scalar path's IEEE-754 single-precision operations in the
//! same order (glam's `dot` is `(x x' + y y') + z z'`, its `normalize_or_zero` a multiply by
//! `1 / length`), with no fused multiply-add and no approximate reciprocal or square root,
//! so every pixel has the scalar path's bytes; the `lane_shading` tests compare the two on
//! scenes built to reach its branches (back faces, rim tilts, lights behind, orthographic
//! views). Lanes are plain `[f32; 8]` arrays whose loops the compiler vectorises; on x86-64
//! with AVX2 (detected at run time) the same code is compiled for AVX2's eight-wide
//! registers, elsewhere for the baseline (SSE2: two registers per lane array).

use crate::fragment::TriangleRef;
use lustre_core::brdf::{Brdf, EvalContext};
use lustre_core::ibl::lanes::FrameLanes;
use lustre_core::lanes::{above, F8, M8, S8, V8};
use lustre_core::light::LightKind;
use lustre_core::material::Material;
use lustre_core::math::{Vec3, Vec4};
use lustre_core::scene::{Scene, ShadingMode};
use lustre_core::shading::{LightSet, Shader};
use lustre_core::spectrum::{Spectrum, LANES as SPECTRUM_LANES};
use lustre_core::two_sided::MIN_VIEW_COSINE;

mod lane_textures;
pub(crate) use lane_textures::LaneTextures;

/// Pixels shaded together.
pub(crate) const LANES: usize = 8;

type Lane = [f32; LANES];
/// Lane masks: all bits set where a comparison held, none where it failed (a vector
/// compare's result, so that selections are bit operations).
type Mask = [u32; LANES];

const ALL: u32 = u32::MAX;

/// What the lane path reads about a render, made once; None where the render is not the
/// lane path's case.
pub(crate) struct LaneLighting<'a> {
    /// The lights as `lustre_core::shading::Shader` reads them in RGB mode.
    set: LightSet<'a>,
    /// Per scene material: its ambient term (`brdf.ambient() * ambient light`), or None for
    /// a textured material (its term is the point material's) or one with a normal or bump
    /// map.
    ambient: Vec<Option<Spectrum>>,
    /// Per scene material: the lanes shade it (no normal or bump map).
    shaded: Vec<bool>,
    /// Where the viewer is.
    view: View,
    /// The scene has an environment: its term (`Shader::environment_rgb_lanes`) is added to
    /// each pixel's sum of lights.
    environment: bool,
    /// Run the AVX2 build of the kernel.
    avx2: bool,
}

#[derive(Clone, Copy)]
enum View {
    /// Perspective: the direction to the viewer is toward this eye point.
    Eye(Vec3),
    /// Orthographic: one direction to the viewer for every point.
    Direction(Vec3),
}

impl<'a> LaneLighting<'a> {
    /// The lane path's setup for `scene` lit by `shader` (the render's: its lights include
    /// the area lights' point emitters), when the render is its case: Phong shading, RGB,
    /// no visibility test, point and directional lights only (an environment may light the
    /// scene too).
    pub(crate) fn new(
        scene: &'a Scene,
        shader: &Shader<'a>,
        shading: ShadingMode,
        has_visibility: bool,
    ) -> Option<LaneLighting<'a>> {
        let set = shader.rgb_set()?.clone();
        let lights_fit = set.lights.iter().all(|l| {
            matches!(
                l.kind,
                LightKind::Point { .. } | LightKind::Directional { .. }
            )
        });
        if shading != ShadingMode::Phong || has_visibility || !lights_fit {
            return None;
        }
        let environment = shader.has_environment();
        if !environment && set.lights.is_empty() && set.ambient.is_black() {
            // `direct_lighting` returns zero at once here; nothing to gain in lanes.
            return None;
        }
        let ambient = scene
            .materials
            .iter()
            .map(|m| (m.textures.is_none() && m.relief.is_none()).then(|| set.ambient_term(m)))
            .collect();
        let shaded = scene.materials.iter().map(|m| m.relief.is_none()).collect();
        let cam = &scene.camera;
        let view = match cam.projection {
            lustre_core::camera::Projection::Perspective => View::Eye(cam.eye),
            lustre_core::camera::Projection::Orthographic { .. } => {
                View::Direction(cam.toward_camera(Vec3::ZERO))
            }
        };
        Some(LaneLighting {
            set,
            ambient,
            shaded,
            view,
            environment,
            avx2: avx2_detected(),
        })
    }

    /// Does the lane path shade pixels of scene material `material`?
    #[inline]
    pub(crate) fn accepts(&self, material: usize) -> bool {
        self.shaded.get(material) == Some(&true)
    }

    /// The lit colour of each queued pixel of `batch` (lanes 0..len), as
    /// `fragment::phong_at` gives it, sanitised.
    /// `shader` is the render's: it adds the environment's term.
    pub(crate) fn shade(
        &self,
        batch: &mut Batch,
        materials: &[Material],
        shader: &Shader,
    ) -> [Spectrum; LANES] {
        #[cfg(target_arch = "x86_64")]
        if self.avx2 {
            // SAFETY: `avx2` is set only where the CPU reports AVX2.
            return unsafe { shade_avx2(self, batch, materials, shader) };
        }
        shade_lanes(self, batch, materials, shader)
    }
}

fn avx2_detected() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Up to eight visible pixels waiting to be shaded, structure of arrays.
pub(crate) struct Batch<'g> {
    pub len: usize,
    /// Each lane's pixel: its index in the tile's output, and its triangle.
    pub slot: [usize; LANES],
    pub tri: [Option<TriangleRef<'g>>; LANES],
    material: [usize; LANES],
    /// The pixel's interpolated q, q b1, q b2 (see `tile::Visibility::attrs`).
    q: Lane,
    qb1: Lane,
    qb2: Lane,
    /// The triangle's corner positions and normals (world space): `corner[k]` is corner k.
    corner: [V; 3],
    normal: [V; 3],
    /// The triangle's transform mirrors space (its face normal is reversed).
    mirrors: Mask,
    texture: LaneTextures,
}

impl<'g> Batch<'g> {
    pub(crate) fn new() -> Batch<'g> {
        let zero = V::splat(Vec3::ZERO);
        Batch {
            len: 0,
            slot: [0; LANES],
            tri: [None; LANES],
            material: [0; LANES],
            q: [1.0; LANES],
            qb1: [0.0; LANES],
            qb2: [0.0; LANES],
            corner: [zero; 3],
            normal: [zero; 3],
            mirrors: [0; LANES],
            texture: LaneTextures::new(),
        }
    }

    #[inline]
    pub(crate) fn is_full(&self) -> bool {
        self.len == LANES
    }

    /// Queue the pixel `slot` showing triangle `tri`, of scene material `material`, its
    /// transform mirroring space or not, with interpolated attributes `a`.
    #[inline]
    pub(crate) fn push(
        &mut self,
        slot: usize,
        tri: TriangleRef<'g>,
        material: usize,
        mirrors: bool,
        a: Vec4,
    ) {
        let l = self.len;
        self.slot[l] = slot;
        self.tri[l] = Some(tri);
        self.material[l] = material;
        (self.q[l], self.qb1[l], self.qb2[l]) = (a.y, a.z, a.w);
        // The normals cut to the positions' length: one bounds test a corner serves both.
        let world = &tri.verts.world[..];
        let normal = &tri.verts.normal[..world.len()];
        for k in 0..3 {
            self.corner[k].set(l, world[tri.v[k]]);
            self.normal[k].set(l, normal[tri.v[k]]);
        }
        self.mirrors[l] = if mirrors { ALL } else { 0 };
        self.len += 1;
    }
}

/// Three lanes of vectors.
#[derive(Clone, Copy)]
struct V {
    x: Lane,
    y: Lane,
    z: Lane,
}

#[inline(always)]
fn zip(a: Lane, b: Lane, f: impl Fn(f32, f32) -> f32) -> Lane {
    std::array::from_fn(|i| f(a[i], b[i]))
}

#[inline(always)]
fn map(a: Lane, f: impl Fn(f32) -> f32) -> Lane {
    std::array::from_fn(|i| f(a[i]))
}

#[inline(always)]
fn add(a: Lane, b: Lane) -> Lane {
    zip(a, b, |a, b| a + b)
}

#[inline(always)]
fn sub(a: Lane, b: Lane) -> Lane {
    zip(a, b, |a, b| a - b)
}

#[inline(always)]
fn mul(a: Lane, b: Lane) -> Lane {
    zip(a, b, |a, b| a * b)
}

#[inline(always)]
fn test(a: Lane, b: Lane, f: impl Fn(f32, f32) -> bool) -> Mask {
    std::array::from_fn(|i| if f(a[i], b[i]) { ALL } else { 0 })
}

#[inline(always)]
fn both(a: Mask, b: Mask) -> Mask {
    std::array::from_fn(|i| a[i] & b[i])
}

/// `a` where the mask is set, else `b`, lane by lane.
#[inline(always)]
fn pick(m: Mask, a: Lane, b: Lane) -> Lane {
    std::array::from_fn(|i| f32::from_bits((a[i].to_bits() & m[i]) | (b[i].to_bits() & !m[i])))
}

impl V {
    #[inline(always)]
    fn splat(v: Vec3) -> V {
        V {
            x: [v.x; LANES],
            y: [v.y; LANES],
            z: [v.z; LANES],
        }
    }

    #[inline(always)]
    fn set(&mut self, l: usize, v: Vec3) {
        (self.x[l], self.y[l], self.z[l]) = (v.x, v.y, v.z);
    }

    #[inline(always)]
    fn get(&self, l: usize) -> Vec3 {
        Vec3::new(self.x[l], self.y[l], self.z[l])
    }

    #[inline(always)]
    fn add(self, o: V) -> V {
        V {
            x: add(self.x, o.x),
            y: add(self.y, o.y),
            z: add(self.z, o.z),
        }
    }

    #[inline(always)]
    fn sub(self, o: V) -> V {
        V {
            x: sub(self.x, o.x),
            y: sub(self.y, o.y),
            z: sub(self.z, o.z),
        }
    }

    /// Each lane's vector times its lane of `k` (glam's `Vec3 * f32`).
    #[inline(always)]
    fn scale(self, k: Lane) -> V {
        V {
            x: mul(self.x, k),
            y: mul(self.y, k),
            z: mul(self.z, k),
        }
    }

    #[inline(always)]
    fn neg(self) -> V {
        V {
            x: map(self.x, |v| -v),
            y: map(self.y, |v| -v),
            z: map(self.z, |v| -v),
        }
    }

    /// glam's `dot`: `(x x' + y y') + z z'`.
    #[inline(always)]
    fn dot(self, o: V) -> Lane {
        add(add(mul(self.x, o.x), mul(self.y, o.y)), mul(self.z, o.z))
    }

    #[inline(always)]
    fn pick(m: Mask, a: V, b: V) -> V {
        V {
            x: pick(m, a.x, b.x),
            y: pick(m, a.y, b.y),
            z: pick(m, a.z, b.z),
        }
    }

    /// Lanes whose vector compares equal to zero (glam's `== Vec3::ZERO`).
    #[inline(always)]
    fn is_zero(self) -> Mask {
        let zero = [0.0; LANES];
        let eq = |a: Lane| test(a, zero, |a, b| a == b);
        both(both(eq(self.x), eq(self.y)), eq(self.z))
    }

    /// glam's `normalize_or_zero`: times `1 / length` where that is finite and positive.
    #[inline(always)]
    fn normalize_or_zero(self) -> V {
        let rcp = map(self.dot(self), |d| 1.0 / d.sqrt());
        let ok = F8(rcp).positive_finite().0;
        V::pick(ok, self.scale(rcp), V::splat(Vec3::ZERO))
    }

    /// `Frame::to_local` of the frame (s, t, n).
    #[inline(always)]
    fn to_local(self, s: &V, t: &V, n: &V) -> V {
        V {
            x: self.dot(*s),
            y: self.dot(*t),
            z: self.dot(*n),
        }
    }

    /// The same lanes in `lustre_core::ibl::lanes`' type.
    #[inline(always)]
    fn lanes(self) -> V8 {
        V8 {
            x: F8(self.x),
            y: F8(self.y),
            z: F8(self.z),
        }
    }

    /// `b0 c0 + b1 c1 + b2 c2`, summed left to right as glam's operators do.
    #[inline(always)]
    fn interpolate(c: &[V; 3], b: [Lane; 3]) -> V {
        c[0].scale(b[0]).add(c[1].scale(b[1])).add(c[2].scale(b[2]))
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn shade_avx2(
    lighting: &LaneLighting,
    batch: &mut Batch,
    materials: &[Material],
    shader: &Shader,
) -> [Spectrum; LANES] {
    shade_lanes(lighting, batch, materials, shader)
}

/// The kernel: `fragment::phong_at` and `direct_lighting` over the lanes.
#[inline(always)]
fn shade_lanes(
    lighting: &LaneLighting,
    b: &mut Batch,
    materials: &[Material],
    shader: &Shader,
) -> [Spectrum; LANES] {
    // Perspective-correct weights, as `PixelShader::at` takes them.
    let inv_q = map(b.q, |q| 1.0 / q);
    let b1 = mul(b.qb1, inv_q);
    let b2 = mul(b.qb2, inv_q);
    let b0 = sub(sub([1.0; LANES], b1), b2);
    let weights = [b0, b1, b2];
    let p = V::interpolate(&b.corner, weights);
    // Renormalise; a mesh without usable normals falls back to the face normal.
    // `fragment::face_normal`: the unit normal of the corners' winding.
    let (e1, e2) = (b.corner[1].sub(b.corner[0]), b.corner[2].sub(b.corner[0]));
    let face = V {
        x: sub(mul(e1.y, e2.z), mul(e2.y, e1.z)),
        y: sub(mul(e1.z, e2.x), mul(e2.z, e1.x)),
        z: sub(mul(e1.x, e2.y), mul(e2.x, e1.y)),
    }
    .normalize_or_zero();
    let ng = V::pick(b.mirrors, face.neg(), face);
    let n = V::interpolate(&b.normal, weights).normalize_or_zero();
    let n = V::pick(n.is_zero(), ng, n);
    let wo = match lighting.view {
        View::Eye(eye) => V::splat(eye).sub(p).normalize_or_zero(),
        View::Direction(d) => V::splat(d),
    };
    // `two_sided::facing_viewer`.
    let ng = V::pick(test(ng.dot(wo), [0.0; LANES], |a, b| a < b), ng.neg(), ng);
    let n = V::pick(test(n.dot(ng), [0.0; LANES], |a, b| a < b), n.neg(), n);
    let cos = n.dot(wo);
    let facing = test(cos, [MIN_VIEW_COSINE; LANES], |a, b| a >= b);
    let tilted = n
        .add(wo.scale(map(cos, |c| MIN_VIEW_COSINE - c)))
        .normalize_or_zero();
    let tilted = V::pick(tilted.is_zero(), ng, tilted);
    let n = V::pick(facing, n, tilted);
    // `Frame::from_normal` (Duff et al. 2017).
    let sign = map(n.z, |z| 1.0f32.copysign(z));
    let a = zip(sign, n.z, |s, z| -1.0 / (s + z));
    let bxy = mul(mul(n.x, n.y), a);
    let s = V {
        x: add([1.0; LANES], mul(mul(mul(sign, n.x), n.x), a)),
        y: mul(sign, bxy),
        z: mul(map(sign, |s| -s), n.x),
    };
    let mut t = V {
        x: bxy,
        y: add(sign, mul(mul(n.y, n.y), a)),
        z: map(n.y, |y| -y),
    };
    // The frame before `frame_facing`: the environment's term takes it.
    let (s_env, t_env, n_env) = (s, t, n);
    let mut n = n;
    // `two_sided::frame_facing`, as `direct_lighting` applies it.
    let away = test(wo.dot(n), [0.0; LANES], |a, b| a < b);
    t = V::pick(away, t.neg(), t);
    n = V::pick(away, n.neg(), n);
    let wo_local = wo.to_local(&s, &t, &n);

    let set = &lighting.set;
    let scale = set.convention.scale();
    // Each lane's material at its point, and its ambient term to start the sum from.
    let (material_at, ambient) =
        lane_textures::lane_materials(lighting, &b.material, b.len, &mut b.texture, materials, &p);
    let mut sum = S8::from_lanes(&ambient);
    let live = M8::first(b.len);
    let wo_lanes = wo_local.lanes();
    for (light, color) in set.lights.iter().zip(&set.colors) {
        let base = *color * light.intensity;
        // `Light::incidence`: the direction, and its scale (the base, times the falloff at
        // the lane's distance for a point light) where there is one.
        let (wi, incident, valid) = match light.kind {
            LightKind::Directional { direction } => {
                (V::splat(-direction), S8::splat(base), [ALL; LANES])
            }
            LightKind::Point { position } => {
                let d = V::splat(position).sub(p);
                let dist = map(d.dot(d), f32::sqrt);
                let wi = V {
                    x: zip(d.x, dist, |a, b| a / b),
                    y: zip(d.y, dist, |a, b| a / b),
                    z: zip(d.z, dist, |a, b| a / b),
                };
                let falloff = light.falloff.factor(F8(dist));
                let incident = S8(base.0.map(|c| F8::splat(c) * falloff));
                (wi, incident, test(dist, [0.0; LANES], |a, b| a > b))
            }
            // Not accepted by `LaneLighting::new`.
            LightKind::Spot { .. } => continue,
        };
        let wi_local = wi.to_local(&s, &t, &n);
        // `direct_lighting` skips a light at `cos_i <= 0`.
        let lit = M8(valid) & above(F8(wi_local.z)) & live;
        if lit == M8::NONE {
            continue;
        }
        let f = eval_by_material(&material_at, &wo_lanes, &wi_local.lanes(), lit, &set.ctx);
        // `out += f * inc.scale * (cos_i * scale)`, in the lit lanes.
        let cos_scale = F8(wi_local.z) * F8::splat(scale);
        for c in 0..SPECTRUM_LANES {
            let term = f.0[c] * incident.0[c] * cos_scale;
            sum.0[c] = F8::pick(lit, sum.0[c] + term, sum.0[c]);
        }
    }
    // `Spectrum::sanitized`.
    let sum = sum.sanitized();
    if !lighting.environment {
        return sum.to_lanes();
    }
    // `Shader::shade_material`: the lights' sanitised sum plus the environment's term,
    // sanitised again where `PixelShader::at` does.
    let frame = FrameLanes {
        s: s_env.lanes(),
        t: t_env.lanes(),
        n: n_env.lanes(),
    };
    let env =
        shader.environment_rgb_lanes(b.len, &b.material, |l| material_at[l], &frame, &wo.lanes());
    // Lanes from `len` on are zero in both.
    sum.add(&S8::from_lanes(&env)).sanitized().to_lanes()
}

/// Each lane of `lit`'s `material.eval(wo, wi)` for its own material: lanes that share a
/// material (all of them, for an untextured scene of one material) in one `eval_lanes`, a
/// lane alone (a textured lane's point material) in one `eval`. The other lanes are
/// unspecified.
#[inline(always)]
fn eval_by_material(
    material: &[&Material; LANES],
    wo: &V8,
    wi: &V8,
    lit: M8,
    ctx: &EvalContext,
) -> S8 {
    let mut f = S8::ZERO;
    let mut left = lit;
    while let Some(first) = left.lanes().next() {
        let m = material[first];
        let group = M8::from_fn(|l| std::ptr::eq(material[l], m)) & left;
        if group.lanes().nth(1).is_none() {
            f.set(first, m.eval(wo.get(first), wi.get(first), ctx));
        } else {
            f = S8::pick(group, &m.eval_lanes(wo, wi, group, ctx), &f);
        }
        left = left & !group;
    }
    f
}

#[cfg(test)]
mod tests {
    use super::*;
    use lustre_core::light::{Falloff, Light};
    use lustre_core::spectrum::ColorMode;
    use lustre_core::spectrum::Rgb;
    use lustre_testkit::built;

    fn lit_scene(kind: LightKind) -> Scene {
        let cam = built::perspective(Vec3::Z * 3.0, Vec3::ZERO, 1.0, 32, 32);
        let mut s = built::scene(cam, Vec::new(), vec![built::lambert("grey", [0.5; 3])]);
        s.lights.push(Light {
            name: "key".into(),
            kind,
            color: Rgb::WHITE.into(),
            intensity: 1.0,
            falloff: Falloff::None,
        });
        s
    }

    /// The integration tests compare the two paths on scenes of the lane path's case: they
    /// are that case (the lanes run), and the others are not.
    #[test]
    fn the_lane_path_takes_phong_with_point_and_directional_lights_only() {
        let point = lit_scene(LightKind::Point {
            position: Vec3::ONE,
        });
        let sun = lit_scene(LightKind::Directional {
            direction: -Vec3::Z,
        });
        let spot = lit_scene(LightKind::Spot {
            position: Vec3::ONE,
            direction: -Vec3::ONE.normalize(),
            cutoff: 0.5,
            profile: lustre_core::light::SpotProfile::OpenGl { exponent: 1.0 },
        });
        let takes = |s: &Scene, mode, shadows| {
            LaneLighting::new(s, &shader_of(s), mode, shadows).is_some_and(|l| l.accepts(0))
        };
        assert!(takes(&point, ShadingMode::Phong, false));
        assert!(takes(&sun, ShadingMode::Phong, false));
        assert!(!takes(&spot, ShadingMode::Phong, false));
        assert!(!takes(&point, ShadingMode::Phong, true));
        for mode in [
            ShadingMode::Gouraud,
            ShadingMode::Flat,
            ShadingMode::FastPhong,
        ] {
            assert!(!takes(&point, mode, false));
        }
        let mut spectral = point.clone();
        spectral.settings.color_mode = ColorMode::Spectral;
        assert!(!takes(&spectral, ShadingMode::Phong, false));
        let mut studio = point.clone();
        studio.environment = lustre_core::environment::named("studio");
        assert!(takes(&studio, ShadingMode::Phong, false));
        studio.lights.clear();
        assert!(takes(&studio, ShadingMode::Phong, false));
        assert!(!takes(&studio, ShadingMode::Phong, true));
    }

    /// The shader a render of `s` lights with, as `Context::new` makes it.
    fn shader_of(s: &Scene) -> Shader<'_> {
        Shader::new(&s.lights, s.ambient, s.convention, s.settings.color_mode)
            .with_environment(s.environment.as_ref(), &s.materials)
    }

    /// The AVX2 build and the baseline build of the kernel give the same bits, on random
    /// batches (degenerate ones included: zero normals, corners on the light).
    #[test]
    fn the_avx2_and_baseline_builds_agree_to_the_bit() {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            let mut s = lit_scene(LightKind::Point {
                position: Vec3::new(0.3, 0.2, 1.0),
            });
            s.lights.push(Light {
                kind: LightKind::Directional {
                    direction: Vec3::new(0.2, -0.5, -1.0).normalize(),
                },
                falloff: Falloff::InverseSquare,
                ..s.lights[0].clone()
            });
            s.environment = lustre_core::environment::named("sky");
            let shader = shader_of(&s);
            let lighting = LaneLighting::new(&s, &shader, ShadingMode::Phong, false).unwrap();
            let mut state = 0x2545_f491_u32;
            let mut next = move || {
                state ^= state << 13;
                state ^= state >> 17;
                state ^= state << 5;
                (state as f32 / u32::MAX as f32) * 2.0 - 1.0
            };
            for round in 0..200 {
                let mut b = Batch::new();
                b.len = LANES;
                for l in 0..LANES {
                    for k in 0..3 {
                        b.corner[k].set(l, Vec3::new(next(), next(), next()));
                        let n = Vec3::new(next(), next(), next());
                        b.normal[k].set(l, if round % 7 == 0 { Vec3::ZERO } else { n });
                    }
                    if round % 11 == 0 {
                        b.corner[0].set(l, Vec3::new(0.3, 0.2, 1.0));
                    }
                    b.q[l] = 0.5 + next().abs();
                    b.qb1[l] = next().abs() * 0.5;
                    b.qb2[l] = next().abs() * 0.5;
                    b.mirrors[l] = if next() > 0.0 { ALL } else { 0 };
                }
                let portable = shade_lanes(&lighting, &mut b, &s.materials, &shader);
                // SAFETY: AVX2 was detected above.
                let avx2 = unsafe { shade_avx2(&lighting, &mut b, &s.materials, &shader) };
                for (p, a) in portable.iter().zip(&avx2) {
                    assert_eq!(
                        p.0.map(f32::to_bits),
                        a.0.map(f32::to_bits),
                        "round {round}"
                    );
                }
            }
        }
    }
}
