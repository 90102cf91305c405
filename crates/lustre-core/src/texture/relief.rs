//! Normal maps and bump maps: a shading normal that varies over a surface, and the rule
//! that keeps it consistent with the geometric normal.
//!
//! Both renderers call [`Relief::shading_frame`] at a shading point with the triangle it
//! lies on, so the rule lives here once.
//!
//! **Tangent space.** The frame a map is read in is (T, B, N): N the interpolated shading
//! normal; T the mesh's vertex tangent at the point (MikkTSpace where the mesh has UVs) or,
//! without one, the triangle's dp/du, made orthogonal to N; B = sign N x T, with the sign
//! of (N x T) . dp/dv, so a mirrored UV island reads its map the right way round
//! (MikkTSpace's bitangent sign, Mikkelsen 2008, section 4.3).
//!
//! **Normal map.** A texel c in [0, 1]^3 is the tangent-space normal m = 2 c - 1 (OpenGL's
//! +Y convention: green points along +v; `NormalConvention::DirectX` negates green), its x
//! and y scaled by the strength, and n = normalize(m.x T + m.y B + m.z N). The neutral texel
//! (0.5, 0.5, 1) is m = (0, 0, 1): the point is shaded with the unperturbed frame, bit for
//! bit.
//!
//! **Bump map.** The surface is displaced along N by d(u, v) = height * h(u, v) scene units
//! (Blinn 1978; the form of Pharr, Jakob and Humphreys, *Physically Based Rendering*, 4th
//! ed., section 10.5.2, Eq. 10.12, without the d dN/du term, which vanishes on flat
//! triangles): dp'/du = dp/du + (dd/du) N, dp'/dv likewise, and n = dp'/du x dp'/dv, turned
//! to N's side. dp/du and dp/dv are the triangle's, projected onto N's plane. The
//! derivatives of h are central differences over a step of half the pixel's footprint in
//! UV, and at least one texel of the finest image in the height texture (1/1024 for a
//! pattern without one), at most 1/4.
//!
//! **Consistency with the geometric normal.** A perturbed normal can face away from the
//! viewer while the surface faces it, and can see light from below the surface. The rule:
//!
//! 1. N is first taken to the viewer's side of the geometric normal Ng;
//! 2. a perturbed normal with n . wo < [`MIN_VIEW_COSINE`] is bent toward wo until
//!    n . wo = MIN_VIEW_COSINE (before renormalising), so the outgoing direction is always
//!    in the upper hemisphere of the shading normal;
//! 3. light from below the geometric surface (wi . Ng <= 0) is rejected, whatever the
//!    shading normal says (the renderers' shadow tests do this; see docs/textures.md).
//!
//! The cost of step 3: at a tilt theta between n and Ng, a Lambertian point under uniform
//! light loses the part of its cosine lobe below the geometric horizon and returns
//! (1 + cos theta) / 2 of the unperturbed value (the sky-view factor of a tilted plane);
//! the tracer's furnace test measures it.

use super::{TexPoint, Texture};
use crate::math::{Frame, Vec2, Vec3};

/// Bending stops when the shading normal is this close to perpendicular to wo (the cosine).
pub const MIN_VIEW_COSINE: f32 = 1e-3;

/// Which way a normal map's green channel points.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum NormalConvention {
    /// Green along +v (OpenGL, Blender, glTF, Mitsuba).
    #[default]
    OpenGl,
    /// Green along -v (DirectX, Unreal): y is negated on reading.
    DirectX,
}

impl NormalConvention {
    pub const NAMES: [&'static str; 2] = ["opengl", "directx"];
    pub fn parse(s: &str) -> Option<NormalConvention> {
        match s {
            "opengl" | "+y" => Some(NormalConvention::OpenGl),
            "directx" | "-y" => Some(NormalConvention::DirectX),
            _ => None,
        }
    }
}

/// How a material's shading normal varies over its surface.
#[derive(Clone, Debug)]
pub enum Relief {
    /// A tangent-space normal map (texel colours, linear).
    NormalMap {
        texture: Texture,
        /// Scales the map's x and y (0 leaves the surface flat, 1 reads the map as made).
        strength: f32,
        convention: NormalConvention,
    },
    /// A scalar height texture (channel 0): the surface displaced by `height * h` scene units.
    Bump { texture: Texture, height: f32 },
}

/// A triangle of a shading point, in world space: corners, UVs and, where the mesh has
/// them, the corners' unit tangents.
#[derive(Clone, Copy, Debug)]
pub struct ReliefTriangle {
    pub p: [Vec3; 3],
    pub uv: [Vec2; 3],
    pub tangents: Option<[Vec3; 3]>,
}

impl ReliefTriangle {
    /// dp/du and dp/dv of the triangle, or None when its UVs are degenerate.
    pub fn dp_duv(&self) -> Option<(Vec3, Vec3)> {
        let (dp1, dp2) = (self.p[1] - self.p[0], self.p[2] - self.p[0]);
        let (d1, d2) = (self.uv[1] - self.uv[0], self.uv[2] - self.uv[0]);
        let det = d1.x * d2.y - d1.y * d2.x;
        if !(det.abs() > 1e-20) || !det.is_finite() {
            return None;
        }
        let inv = 1.0 / det;
        let dpdu = (dp1 * d2.y - dp2 * d1.y) * inv;
        let dpdv = (dp2 * d1.x - dp1 * d2.x) * inv;
        (dpdu.is_finite() && dpdv.is_finite()).then_some((dpdu, dpdv))
    }

    /// Barycentric weights of a point of the triangle's plane.
    fn barycentrics(&self, q: Vec3) -> Option<[f32; 3]> {
        let (v0, v1, v2) = (self.p[1] - self.p[0], self.p[2] - self.p[0], q - self.p[0]);
        let (d00, d01, d11) = (v0.dot(v0), v0.dot(v1), v1.dot(v1));
        let (d20, d21) = (v2.dot(v0), v2.dot(v1));
        let det = d00 * d11 - d01 * d01;
        if !(det.abs() > 0.0) || !det.is_finite() {
            return None;
        }
        let b1 = (d11 * d20 - d01 * d21) / det;
        let b2 = (d00 * d21 - d01 * d20) / det;
        Some([1.0 - b1 - b2, b1, b2])
    }

    /// The tangent at `q`: the vertex tangents interpolated, or dp/du.
    fn tangent_at(&self, q: Vec3, dpdu: Vec3) -> Vec3 {
        match (self.tangents, self.barycentrics(q)) {
            (Some(t), Some(b)) => t[0] * b[0] + t[1] * b[1] + t[2] * b[2],
            _ => dpdu,
        }
    }
}

impl Relief {
    /// The shading frame at world point `p` of `tri`: `frame` (the unperturbed shading
    /// frame, either orientation) with its normal replaced by the map's, facing the viewer
    /// by the module's rule. `ng` is the geometric normal (either orientation), `wo` the unit
    /// direction to the viewer. None where the map leaves the point as it is (a neutral
    /// texel, a flat height, degenerate UVs or tangents): the caller keeps its own frame.
    pub fn shading_frame(
        &self,
        tp: &TexPoint,
        tri: &ReliefTriangle,
        p: Vec3,
        frame: &Frame,
        ng: Vec3,
        wo: Vec3,
    ) -> Option<Frame> {
        let ng = if ng.dot(wo) < 0.0 { -ng } else { ng };
        let n = if frame.n.dot(ng) < 0.0 {
            -frame.n
        } else {
            frame.n
        };
        let (dpdu, dpdv) = tri.dp_duv()?;
        let perturbed = match self {
            Relief::NormalMap {
                texture,
                strength,
                convention,
            } => {
                let c = texture.eval(tp);
                let mut m = Vec3::new(
                    (2.0 * c[0] - 1.0) as f32,
                    (2.0 * c[1] - 1.0) as f32,
                    (2.0 * c[2] - 1.0) as f32,
                );
                if *convention == NormalConvention::DirectX {
                    m.y = -m.y;
                }
                m.x *= strength;
                m.y *= strength;
                if m.x == 0.0 && m.y == 0.0 && m.z > 0.0 {
                    return None;
                }
                let t = tri.tangent_at(p, dpdu);
                let t = (t - n * n.dot(t)).normalize_or_zero();
                if t == Vec3::ZERO {
                    return None;
                }
                let b = n.cross(t);
                let b = if b.dot(dpdv) < 0.0 { -b } else { b };
                t * m.x + b * m.y + n * m.z
            }
            Relief::Bump { texture, height } => {
                let (dhdu, dhdv) = height_gradient(texture, tp);
                let (dddu, dddv) = (*height * dhdu, *height * dhdv);
                if dddu == 0.0 && dddv == 0.0 {
                    return None;
                }
                let su = dpdu - n * n.dot(dpdu) + n * dddu;
                let sv = dpdv - n * n.dot(dpdv) + n * dddv;
                let c = su.cross(sv);
                if c.dot(n) < 0.0 {
                    -c
                } else {
                    c
                }
            }
        };
        let np = perturbed.normalize_or_zero();
        if np == Vec3::ZERO || !np.is_finite() {
            return None;
        }
        let np = facing(np, wo);
        Some(Frame::from_normal_tangent(np, frame.s))
    }
}

/// Step 2 of the module's rule: `n` bent toward the viewer until it faces it.
#[inline]
pub fn facing(n: Vec3, wo: Vec3) -> Vec3 {
    let cos = n.dot(wo);
    if cos >= MIN_VIEW_COSINE {
        return n;
    }
    let bent = (n + (MIN_VIEW_COSINE - cos) * wo).normalize_or_zero();
    if bent == Vec3::ZERO || !bent.is_finite() {
        wo
    } else {
        bent
    }
}

/// dh/du and dh/dv of a height texture's channel 0 at a point, by central differences.
fn height_gradient(texture: &Texture, tp: &TexPoint) -> (f32, f32) {
    let texel = finest_texel(texture).unwrap_or(Vec2::splat(1.0 / 1024.0));
    let half_footprint = |a: f32, b: f32| 0.5 * (a.abs() + b.abs());
    let step = |footprint: f32, texel: f32| {
        let s = if footprint.is_finite() {
            footprint.max(texel)
        } else {
            texel
        };
        s.clamp(1e-6, 0.25)
    };
    let du = step(half_footprint(tp.duv_dx.x, tp.duv_dy.x), texel.x);
    let dv = step(half_footprint(tp.duv_dx.y, tp.duv_dy.y), texel.y);
    let at = |d: Vec2| {
        texture.eval(&TexPoint {
            uv: tp.uv + d,
            ..*tp
        })[0]
    };
    let dhdu = (at(Vec2::new(du, 0.0)) - at(Vec2::new(-du, 0.0))) / (2.0 * du as f64);
    let dhdv = (at(Vec2::new(0.0, dv)) - at(Vec2::new(0.0, -dv))) / (2.0 * dv as f64);
    let finite = |x: f64| if x.is_finite() { x as f32 } else { 0.0 };
    (finite(dhdu), finite(dhdv))
}

/// The smallest texel of any image in a texture tree, in its UV units (after the image's
/// UV scale); None for a tree without images.
pub fn finest_texel(texture: &Texture) -> Option<Vec2> {
    let min = |a: Option<Vec2>, b: Option<Vec2>| match (a, b) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, None) => a,
        (None, b) => b,
    };
    match texture {
        Texture::Image(img) => {
            let level = img.map.level(0);
            let s = img.transform.scale.abs();
            let s = s.x.max(s.y).max(f32::MIN_POSITIVE);
            Some(Vec2::new(
                1.0 / (level.width.max(1) as f32 * s),
                1.0 / (level.height.max(1) as f32 * s),
            ))
        }
        Texture::Checker { a, b, .. } | Texture::Scale { a, b } => {
            min(finest_texel(a), finest_texel(b))
        }
        Texture::Grid { line, fill, .. } => min(finest_texel(line), finest_texel(fill)),
        Texture::Mix { a, b, amount } => {
            min(min(finest_texel(a), finest_texel(b)), finest_texel(amount))
        }
        Texture::Clamp { input, .. } => finest_texel(input),
        #[allow(unreachable_patterns)]
        _ => None,
    }
}

#[cfg(test)]
#[path = "relief_tests.rs"]
mod tests;
