//! The footprint of one pixel in texture space, from the camera.
//!
//! Both renderers take the footprint the same way, after pbrt-v4's camera-approximated
//! differentials (Pharr, Jakob and Humphreys, *Physically Based Rendering*, 4th ed.,
//! section 10.1.1): the rays through the pixel one step right and one step down are
//! intersected with the plane of the triangle at the shading point, and the UV there (from
//! the triangle's barycentrics, extrapolated across its plane) minus the UV at the point is
//! `duv/dx` and `duv/dy`. The tracer uses it at every bounce, as pbrt-v4 does; a point that
//! the camera sees edge-on gets a very large footprint, which reads the pyramid's coarsest
//! levels rather than aliasing. For an orthographic camera the neighbouring rays are
//! parallel to the pixel's and start one pixel's width (or height) of the film away.

use super::TexPoint;
use crate::camera::Camera;
use crate::lanes::LANES;
use crate::math::{Vec2, Vec3};

/// What the camera's rays share, computed once per render.
///
/// A perspective camera's ray through film point (x, y) has the direction
/// `d(x, y) = d0 + x step_x + y step_y` (unnormalised, unit depth along `forward`), so the
/// ray one pixel to the right of a point's own ray is that ray plus `step_x`; an
/// orthographic camera's rays are parallel to `forward` and start `step_x` apart.
#[derive(Clone, Copy, Debug)]
pub struct PixelFootprint {
    eye: Vec3,
    /// The unit viewing direction.
    forward: Vec3,
    /// The change of a perspective ray's direction (at unit depth), or of an orthographic
    /// ray's origin, one pixel right and one pixel down the film.
    step_x: Vec3,
    step_y: Vec3,
    orthographic: bool,
}

/// One triangle with its texture coordinates, in world space.
#[derive(Clone, Copy, Debug)]
pub struct UvTriangle {
    pub p: [Vec3; 3],
    pub uv: [Vec2; 3],
}

/// What the barycentrics of every point of one triangle's plane share: its edges and their
/// Gram determinant (computed once for the three points a footprint reads).
#[derive(Clone, Copy, Debug)]
struct PlaneBasis {
    v0: Vec3,
    v1: Vec3,
    d00: f32,
    d01: f32,
    d11: f32,
    det: f32,
}

impl UvTriangle {
    /// The triangle's basis, or None when it is degenerate.
    #[inline]
    fn basis(&self) -> Option<PlaneBasis> {
        let (v0, v1) = (self.p[1] - self.p[0], self.p[2] - self.p[0]);
        let (d00, d01, d11) = (v0.dot(v0), v0.dot(v1), v1.dot(v1));
        let det = d00 * d11 - d01 * d01;
        if !(det.abs() > 0.0) || !det.is_finite() {
            return None;
        }
        Some(PlaneBasis {
            v0,
            v1,
            d00,
            d01,
            d11,
            det,
        })
    }

    /// The UV at a point of the triangle's plane, from its barycentric weights.
    #[inline]
    fn uv_in(&self, b: &PlaneBasis, q: Vec3) -> Vec2 {
        let v2 = q - self.p[0];
        let (d20, d21) = (v2.dot(b.v0), v2.dot(b.v1));
        let b1 = (b.d11 * d20 - b.d01 * d21) / b.det;
        let b2 = (b.d00 * d21 - b.d01 * d20) / b.det;
        self.uv[0] * (1.0 - b1 - b2) + self.uv[1] * b1 + self.uv[2] * b2
    }

    /// The change of UV along an offset `d` in the triangle's plane.
    #[inline]
    fn duv_of(&self, b: &PlaneBasis, d: Vec3) -> Vec2 {
        let (d0, d1) = (d.dot(b.v0), d.dot(b.v1));
        let b1 = (b.d11 * d0 - b.d01 * d1) / b.det;
        let b2 = (b.d00 * d1 - b.d01 * d0) / b.det;
        (self.uv[1] - self.uv[0]) * b1 + (self.uv[2] - self.uv[0]) * b2
    }

    /// The UV at a point of the triangle's plane.
    #[inline]
    pub fn uv_at(&self, q: Vec3) -> Option<Vec2> {
        Some(self.uv_in(&self.basis()?, q))
    }
}

/// A footprint so large that lookups read the coarsest level.
const HUGE: f32 = 1e6;

impl PixelFootprint {
    pub fn new(camera: &Camera) -> PixelFootprint {
        let to_world = camera.view_matrix().inverse();
        let (w, h) = (camera.width as f32, camera.height as f32);
        let aspect = camera.aspect();
        // The film's extent per pixel: at unit depth for a perspective camera, in world
        // units for an orthographic one (film x = half width * ndc_x, ndc_x = 2 x / w - 1;
        // film y = half height * ndc_y, ndc_y = 1 - 2 y / h).
        let (half_height, orthographic) = match camera.projection {
            crate::camera::Projection::Perspective => ((0.5 * camera.fov_y).tan(), false),
            crate::camera::Projection::Orthographic { height } => (0.5 * height, true),
        };
        PixelFootprint {
            eye: camera.eye,
            forward: to_world.transform_vector3(-Vec3::Z).normalize_or_zero(),
            step_x: to_world.transform_vector3(Vec3::new(2.0 * half_height * aspect / w, 0.0, 0.0)),
            step_y: to_world.transform_vector3(Vec3::new(0.0, -2.0 * half_height / h, 0.0)),
            orthographic,
        }
    }

    /// The texture-space point at world point `p` on triangle `tri` (its UV interpolated
    /// from the triangle, the derivatives from the camera).
    ///
    /// The rays one pixel right and one pixel down are intersected with the triangle's
    /// plane in closed form: with a = p - eye, depth = a . forward and n the plane's normal,
    /// the perspective ray `a / depth + s` (s a pixel step) meets the plane at
    /// `p + a (t / depth - 1) + s t`, t = depth (a . n) / (a . n + depth (s . n)); the
    /// orthographic ray shifted by s meets it at `p + s - forward (s . n) / (forward . n)`.
    /// The UV difference is the plane's UV gradient applied to that offset.
    #[inline]
    pub fn at(&self, tri: &UvTriangle, p: Vec3) -> TexPoint {
        let Some(basis) = tri.basis() else {
            return TexPoint::at(tri.uv[0]);
        };
        let uv = tri.uv_in(&basis, p);
        if !uv.is_finite() {
            return TexPoint::at(tri.uv[0]);
        }
        let huge = TexPoint {
            uv,
            duv_dx: Vec2::splat(HUGE),
            duv_dy: Vec2::splat(HUGE),
        };
        // Any scale of the normal gives the same intersections.
        let n = basis.v0.cross(basis.v1);
        let a = p - self.eye;
        let depth = a.dot(self.forward);
        let offset = |s: Vec3| -> Option<Vec3> {
            if self.orthographic {
                let (fwd_n, sn) = (self.forward.dot(n), s.dot(n));
                // The shifted ray starts on the eye's plane and must meet the plane ahead.
                let t = depth - sn / fwd_n;
                return (t > 0.0 && t.is_finite()).then(|| s - self.forward * (sn / fwd_n));
            }
            if !(depth > 0.0) {
                return None;
            }
            let (an, sn) = (a.dot(n), s.dot(n));
            let t = depth * an / (an + depth * sn);
            if !(t > 0.0) || !t.is_finite() {
                return None;
            }
            Some(a * (t / depth - 1.0) + s * t)
        };
        let duv = |d: Option<Vec3>| -> Option<Vec2> {
            let d = tri.duv_of(&basis, d?);
            d.is_finite().then_some(d)
        };
        match (duv(offset(self.step_x)), duv(offset(self.step_y))) {
            (Some(dx), Some(dy)) => TexPoint {
                uv,
                duv_dx: dx,
                duv_dy: dy,
            },
            _ => huge,
        }
    }
}

/// What every footprint on one triangle shares, made once per triangle
/// ([`PixelFootprint::plane`]): the plane's UV gradients and their products with the
/// camera's pixel steps, so that a pixel's UV and footprint ([`FootprintPlane::at`]) cost a
/// few dot products and two divisions. The same intersections as [`PixelFootprint::at`],
/// with the barycentric solve folded into the gradients (equal to within rounding).
#[derive(Clone, Copy, Debug, Default)]
pub struct FootprintPlane {
    p0: Vec3,
    uv0: Vec2,
    /// The gradients of u and of v along the plane: `uv(q) = uv0 + (grad_u . (q - p0),
    /// grad_v . (q - p0))` for q in the plane.
    grad_u: Vec3,
    grad_v: Vec3,
    /// The plane's normal (any scale).
    n: Vec3,
    eye: Vec3,
    forward: Vec3,
    /// `step . n` for the steps right and down.
    step_n: [f32; 2],
    /// The UV change along each pixel step (perspective: at unit depth), and along the
    /// viewing direction (orthographic).
    step_uv: [Vec2; 2],
    forward_uv: Vec2,
    forward_n: f32,
    orthographic: bool,
}

impl PixelFootprint {
    /// The per-triangle constants of the footprints on `tri`, or None when it is
    /// degenerate (a point there reads `tri.uv[0]` with no footprint, as in
    /// [`PixelFootprint::at`]).
    pub fn plane(&self, tri: &UvTriangle) -> Option<FootprintPlane> {
        let b = tri.basis()?;
        // The barycentrics b1, b2 of an offset d are linear in d: b1 = g1 . d, b2 = g2 . d.
        let g1 = (b.v0 * b.d11 - b.v1 * b.d01) / b.det;
        let g2 = (b.v1 * b.d00 - b.v0 * b.d01) / b.det;
        let (e1, e2) = (tri.uv[1] - tri.uv[0], tri.uv[2] - tri.uv[0]);
        let grad_u = g1 * e1.x + g2 * e2.x;
        let grad_v = g1 * e1.y + g2 * e2.y;
        if !(grad_u.is_finite() && grad_v.is_finite()) {
            return None;
        }
        let n = b.v0.cross(b.v1);
        let uv_of = |d: Vec3| Vec2::new(grad_u.dot(d), grad_v.dot(d));
        Some(FootprintPlane {
            p0: tri.p[0],
            uv0: tri.uv[0],
            grad_u,
            grad_v,
            n,
            eye: self.eye,
            forward: self.forward,
            step_n: [self.step_x.dot(n), self.step_y.dot(n)],
            step_uv: [uv_of(self.step_x), uv_of(self.step_y)],
            forward_uv: uv_of(self.forward),
            forward_n: self.forward.dot(n),
            orthographic: self.orthographic,
        })
    }
}

impl FootprintPlane {
    /// The texture-space point at world point `p` of the plane: [`PixelFootprint::at`]'s
    /// UV and derivatives. Perspective: with a = p - eye, depth = a . forward, the ray one
    /// step s over meets the plane at offset `a (t / depth - 1) + s t` from p, t = depth
    /// (a . n) / (a . n + depth (s . n)), so its UV change is `G a (t / depth - 1) + G s t`
    /// (G the gradients). Orthographic: the offset is `s - forward (s . n) / (forward . n)`,
    /// the same on the whole plane.
    #[inline(always)]
    pub fn at(&self, p: &Vec3) -> TexPoint {
        let p = *p;
        let q = p - self.p0;
        let uv = self.uv0 + Vec2::new(self.grad_u.dot(q), self.grad_v.dot(q));
        if !(finite(uv.x) && finite(uv.y)) {
            return TexPoint::at(self.uv0);
        }
        let huge = TexPoint {
            uv,
            duv_dx: Vec2::splat(HUGE),
            duv_dy: Vec2::splat(HUGE),
        };
        let a = p - self.eye;
        let depth = a.dot(self.forward);
        let [sx, sy] = self.step_n;
        let (dx, dy) = if self.orthographic {
            let (rx, ry) = (sx / self.forward_n, sy / self.forward_n);
            if !(positive_finite(depth - rx) && positive_finite(depth - ry)) {
                return huge;
            }
            (
                self.step_uv[0] - self.forward_uv * rx,
                self.step_uv[1] - self.forward_uv * ry,
            )
        } else {
            if !(depth > 0.0) {
                return huge;
            }
            // One division per step: t = depth an r and t / depth - 1 = -depth sn r, with
            // r = 1 / (an + depth sn).
            let an = a.dot(self.n);
            let (rx, ry) = (1.0 / (an + depth * sx), 1.0 / (an + depth * sy));
            let (tx, ty) = (depth * an * rx, depth * an * ry);
            if !(positive_finite(tx) && positive_finite(ty)) {
                return huge;
            }
            let ga = Vec2::new(self.grad_u.dot(a), self.grad_v.dot(a));
            (
                ga * (-depth * sx * rx) + self.step_uv[0] * tx,
                ga * (-depth * sy * ry) + self.step_uv[1] * ty,
            )
        };
        if !(finite(dx.x) && finite(dx.y) && finite(dy.x) && finite(dy.y)) {
            return huge;
        }
        TexPoint {
            uv,
            duv_dx: dx,
            duv_dy: dy,
        }
    }
}

impl FootprintPlane {
    /// [`FootprintPlane::at`] at eight points, lane l the point (`x[l]`, `y[l]`, `z[l]`) of
    /// `planes[l]`: each lane's quantities computed for all eight together (loops over
    /// lanes the compiler vectorises), by `at`'s operations in its order, then each lane's
    /// branch taken from them, so every lane has `at`'s bits. Into `out[l]` for the lanes
    /// where `on[l]`; the others are left as they are.
    #[inline(always)]
    pub fn at_lanes(
        planes: &[FootprintPlane; LANES],
        x: &[f32; LANES],
        y: &[f32; LANES],
        z: &[f32; LANES],
        on: &[bool; LANES],
        out: &mut [TexPoint; LANES],
    ) {
        type L = [f32; LANES];
        let field = |f: fn(&FootprintPlane) -> f32| -> L { std::array::from_fn(|l| f(&planes[l])) };
        let zip =
            |a: &L, b: &L, f: fn(f32, f32) -> f32| -> L { std::array::from_fn(|l| f(a[l], b[l])) };
        let add = |a: &L, b: &L| zip(a, b, |a, b| a + b);
        let sub = |a: &L, b: &L| zip(a, b, |a, b| a - b);
        let mul = |a: &L, b: &L| zip(a, b, |a, b| a * b);
        // glam's `dot`: (x x' + y y') + z z'.
        let dot = |a: [&L; 3], b: [&L; 3]| {
            add(&add(&mul(a[0], b[0]), &mul(a[1], b[1])), &mul(a[2], b[2]))
        };
        let q = [
            sub(x, &field(|p| p.p0.x)),
            sub(y, &field(|p| p.p0.y)),
            sub(z, &field(|p| p.p0.z)),
        ];
        let q = [&q[0], &q[1], &q[2]];
        let gu = [
            field(|p| p.grad_u.x),
            field(|p| p.grad_u.y),
            field(|p| p.grad_u.z),
        ];
        let gv = [
            field(|p| p.grad_v.x),
            field(|p| p.grad_v.y),
            field(|p| p.grad_v.z),
        ];
        let (gu, gv) = ([&gu[0], &gu[1], &gu[2]], [&gv[0], &gv[1], &gv[2]]);
        let u = add(&field(|p| p.uv0.x), &dot(gu, q));
        let v = add(&field(|p| p.uv0.y), &dot(gv, q));
        let a = [
            sub(x, &field(|p| p.eye.x)),
            sub(y, &field(|p| p.eye.y)),
            sub(z, &field(|p| p.eye.z)),
        ];
        let a = [&a[0], &a[1], &a[2]];
        let forward = [
            field(|p| p.forward.x),
            field(|p| p.forward.y),
            field(|p| p.forward.z),
        ];
        let depth = dot(a, [&forward[0], &forward[1], &forward[2]]);
        let (sx, sy) = (field(|p| p.step_n[0]), field(|p| p.step_n[1]));
        let n = [field(|p| p.n.x), field(|p| p.n.y), field(|p| p.n.z)];
        let an = dot(a, [&n[0], &n[1], &n[2]]);
        let one = [1.0; LANES];
        // Perspective.
        let rx = zip(&one, &add(&an, &mul(&depth, &sx)), |a, b| a / b);
        let ry = zip(&one, &add(&an, &mul(&depth, &sy)), |a, b| a / b);
        let depth_an = mul(&depth, &an);
        let (tx, ty) = (mul(&depth_an, &rx), mul(&depth_an, &ry));
        let gau = dot(gu, a);
        let gav = dot(gv, a);
        let neg_depth = depth.map(|d| -d);
        let (kx, ky) = (
            mul(&mul(&neg_depth, &sx), &rx),
            mul(&mul(&neg_depth, &sy), &ry),
        );
        let (s0x, s0y) = (field(|p| p.step_uv[0].x), field(|p| p.step_uv[0].y));
        let (s1x, s1y) = (field(|p| p.step_uv[1].x), field(|p| p.step_uv[1].y));
        let pdx = [
            add(&mul(&gau, &kx), &mul(&s0x, &tx)),
            add(&mul(&gav, &kx), &mul(&s0y, &tx)),
        ];
        let pdy = [
            add(&mul(&gau, &ky), &mul(&s1x, &ty)),
            add(&mul(&gav, &ky), &mul(&s1y, &ty)),
        ];
        // Orthographic.
        let forward_n = field(|p| p.forward_n);
        let (ox, oy) = (
            zip(&sx, &forward_n, |a, b| a / b),
            zip(&sy, &forward_n, |a, b| a / b),
        );
        let (fu, fv) = (field(|p| p.forward_uv.x), field(|p| p.forward_uv.y));
        let odx = [sub(&s0x, &mul(&fu, &ox)), sub(&s0y, &mul(&fv, &ox))];
        let ody = [sub(&s1x, &mul(&fu, &oy)), sub(&s1y, &mul(&fv, &oy))];
        for l in (0..LANES).filter(|&l| on[l]) {
            out[l] = lane_branch(
                &planes[l],
                l,
                [&u, &v],
                [&depth, &ox, &oy, &tx, &ty],
                [&odx, &ody, &pdx, &pdy],
            );
        }
    }
}

/// The branch of [`FootprintPlane::at`] lane `l` takes, given the lanes' quantities: the UV,
/// (depth, the two orthographic ratios, the two perspective t), and the orthographic and
/// perspective derivatives.
#[inline(always)]
fn lane_branch(
    plane: &FootprintPlane,
    l: usize,
    [u, v]: [&[f32; LANES]; 2],
    [depth, ox, oy, tx, ty]: [&[f32; LANES]; 5],
    [odx, ody, pdx, pdy]: [&[[f32; LANES]; 2]; 4],
) -> TexPoint {
    {
        let uv = Vec2::new(u[l], v[l]);
        if !(finite(uv.x) && finite(uv.y)) {
            return TexPoint::at(plane.uv0);
        }
        let huge = TexPoint {
            uv,
            duv_dx: Vec2::splat(HUGE),
            duv_dy: Vec2::splat(HUGE),
        };
        let (dx, dy) = if plane.orthographic {
            if !(positive_finite(depth[l] - ox[l]) && positive_finite(depth[l] - oy[l])) {
                return huge;
            }
            (
                Vec2::new(odx[0][l], odx[1][l]),
                Vec2::new(ody[0][l], ody[1][l]),
            )
        } else {
            if !(depth[l] > 0.0) {
                return huge;
            }
            if !(positive_finite(tx[l]) && positive_finite(ty[l])) {
                return huge;
            }
            (
                Vec2::new(pdx[0][l], pdx[1][l]),
                Vec2::new(pdy[0][l], pdy[1][l]),
            )
        };
        if !(finite(dx.x) && finite(dx.y) && finite(dy.x) && finite(dy.y)) {
            return huge;
        }
        TexPoint {
            uv,
            duv_dx: dx,
            duv_dy: dy,
        }
    }
}

/// `x.is_finite()`, as one integer comparison of the bits (the compiler's own form of the
/// test, combined with others, classifies the float in many more instructions).
#[inline(always)]
fn finite(x: f32) -> bool {
    x.to_bits() & 0x7fff_ffff < 0x7f80_0000
}

/// `x > 0.0 && x.is_finite()`: the bits of a positive finite float are 1 ..= 0x7f7f_ffff
/// (zero, -0, negatives, infinity and NaN lie outside).
#[inline(always)]
fn positive_finite(x: f32) -> bool {
    x.to_bits().wrapping_sub(1) < 0x7f7f_ffff
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_plane_facing_the_camera_has_the_analytic_footprint() {
        // A 90-degree camera 1 unit from a plane z = 0 whose UV is (x, y): the film is
        // 2 units wide at the plane, so one pixel of 100 is 0.02 in u.
        let cam = Camera {
            eye: Vec3::new(0.0, 0.0, 1.0),
            look_at: Vec3::ZERO,
            up: Vec3::Y,
            fov_y: 90f32.to_radians(),
            width: 100,
            height: 100,
            near: 0.1,
            far: 10.0,
            projection: crate::camera::Projection::Perspective,
        };
        let fp = PixelFootprint::new(&cam);
        let tri = UvTriangle {
            p: [
                Vec3::new(-1.0, -1.0, 0.0),
                Vec3::new(1.0, -1.0, 0.0),
                Vec3::new(-1.0, 1.0, 0.0),
            ],
            uv: [
                Vec2::new(-1.0, -1.0),
                Vec2::new(1.0, -1.0),
                Vec2::new(-1.0, 1.0),
            ],
        };
        let t = fp.at(&tri, Vec3::new(0.1, 0.2, 0.0));
        assert!((t.uv - Vec2::new(0.1, 0.2)).length() < 1e-5, "{t:?}");
        assert!((t.duv_dx - Vec2::new(0.02, 0.0)).length() < 1e-4, "{t:?}");
        // One pixel down the film is -y in the world.
        assert!((t.duv_dy - Vec2::new(0.0, -0.02)).length() < 1e-4, "{t:?}");
        // Orthographic, 2 units high over 100 rows: 0.02 per pixel at any distance, on a
        // plane tilted away too (the parallel rays meet it farther apart in u).
        let ortho = Camera {
            eye: Vec3::new(0.0, 0.0, 7.0),
            projection: crate::camera::Projection::Orthographic { height: 2.0 },
            ..cam
        };
        let fp = PixelFootprint::new(&ortho);
        let t = fp.at(&tri, Vec3::new(0.1, 0.2, 0.0));
        assert!((t.duv_dx - Vec2::new(0.02, 0.0)).length() < 1e-4, "{t:?}");
        assert!((t.duv_dy - Vec2::new(0.0, -0.02)).length() < 1e-4, "{t:?}");
        let c = 60f32.to_radians().cos();
        let tilted = UvTriangle {
            p: tri
                .p
                .map(|q| Vec3::new(q.x * c, q.y, q.x * (1.0 - c * c).sqrt() - 1.0)),
            uv: tri.uv,
        };
        let q = Vec3::new(0.1 * c, 0.2, 0.1 * (1.0 - c * c).sqrt() - 1.0);
        let t = fp.at(&tilted, q);
        assert!(
            (t.duv_dx - Vec2::new(0.02 / c, 0.0)).length() < 1e-4,
            "{t:?}"
        );
    }

    #[test]
    fn the_bit_tests_are_the_float_tests() {
        let mut values = vec![
            0.0f32,
            -0.0,
            f32::MIN_POSITIVE,
            -f32::MIN_POSITIVE,
            1.0e-45,
            -1.0e-45,
            1.0,
            -1.0,
            f32::MAX,
            f32::MIN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            -f32::NAN,
            f32::from_bits(0x7f80_0001),
            f32::from_bits(0xff80_0001),
        ];
        let mut bits = 0x1234_5678u32;
        for _ in 0..100_000 {
            bits ^= bits << 13;
            bits ^= bits >> 17;
            bits ^= bits << 5;
            values.push(f32::from_bits(bits));
        }
        for x in values {
            assert_eq!(finite(x), x.is_finite(), "{x:e}");
            assert_eq!(positive_finite(x), x > 0.0 && x.is_finite(), "{x:e}");
        }
    }

    /// A perspective camera looking down at the origin, and the same as orthographic.
    fn plane_test_cameras() -> [Camera; 2] {
        let base = Camera {
            eye: Vec3::new(0.3, -4.0, 1.5),
            look_at: Vec3::new(0.0, 0.0, 0.5),
            up: Vec3::Z,
            fov_y: 40f32.to_radians(),
            width: 640,
            height: 480,
            near: 0.1,
            far: 100.0,
            projection: crate::camera::Projection::Perspective,
        };
        let ortho = Camera {
            projection: crate::camera::Projection::Orthographic { height: 3.0 },
            ..base
        };
        [base, ortho]
    }

    #[test]
    fn the_per_triangle_plane_gives_the_footprint_of_the_direct_intersections() {
        // Triangles at various tilts and distances, seen by a perspective and an
        // orthographic camera: the plane's UV and derivatives match `at` to rounding.
        let [base, ortho] = plane_test_cameras();
        let mut seed = 12345u32;
        let mut rnd = || {
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (seed >> 8) as f32 / (1u32 << 24) as f32
        };
        for cam in [base, ortho] {
            let fp = PixelFootprint::new(&cam);
            for _ in 0..200 {
                let mut v = || Vec3::new(rnd() * 2.0 - 1.0, rnd() * 2.0 - 1.0, rnd() * 2.0);
                let p = [v(), v(), v()];
                let uv = [
                    Vec2::new(rnd() * 4.0, rnd() * 4.0),
                    Vec2::new(rnd() * 4.0, rnd() * 4.0),
                    Vec2::new(rnd() * 4.0, rnd() * 4.0),
                ];
                let tri = UvTriangle { p, uv };
                let (b1, b2) = (rnd() * 0.5, rnd() * 0.5);
                let q = p[0] * (1.0 - b1 - b2) + p[1] * b1 + p[2] * b2;
                let want = fp.at(&tri, q);
                let Some(plane) = fp.plane(&tri) else {
                    continue;
                };
                let got = plane.at(&q);
                // Relative differences: up to 5e-6 on the UV and 3e-4 on the derivatives
                // (thin triangles) in this set.
                let close = |a: Vec2, b: Vec2, tolerance: f32| {
                    (a - b).length() <= tolerance * a.length().max(b.length()).max(1e-6)
                };
                assert!(close(got.uv, want.uv, 2e-5), "{got:?} {want:?}");
                // An edge-on triangle's footprint is ill-conditioned: compare where it is
                // a few texels at most.
                if want.duv_dx.length() < 10.0 && want.duv_dy.length() < 10.0 {
                    assert!(close(got.duv_dx, want.duv_dx, 1e-3), "{got:?} {want:?}");
                    assert!(close(got.duv_dy, want.duv_dy, 1e-3), "{got:?} {want:?}");
                }
            }
        }
    }

    /// Eight lanes of points, each on a plane of its own (random triangles, points inside,
    /// behind the camera, far outside and at infinity or NaN, perspective and orthographic):
    /// `at_lanes` gives each chosen lane `at`'s bits and leaves the others as they were.
    #[test]
    fn the_lanes_footprints_have_the_one_point_bits() {
        let [base, ortho] = plane_test_cameras();
        let mut seed = 977u32;
        let mut rnd = || {
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (seed >> 8) as f32 / (1u32 << 24) as f32
        };
        let bits =
            |t: &TexPoint| [t.uv, t.duv_dx, t.duv_dy].map(|v| [v.x.to_bits(), v.y.to_bits()]);
        let mut compared = 0;
        for cam in [base, ortho] {
            let fp = PixelFootprint::new(&cam);
            for _ in 0..300 {
                let mut planes = [FootprintPlane::default(); LANES];
                let (mut x, mut y, mut z) = ([0.0; LANES], [0.0; LANES], [0.0; LANES]);
                let mut on = [false; LANES];
                for l in 0..LANES {
                    let mut v = || Vec3::new(rnd() * 2.0 - 1.0, rnd() * 2.0 - 1.0, rnd() * 2.0);
                    let p = [v(), v(), v()];
                    let mut w = || Vec2::new(rnd() * 4.0, rnd() * 4.0);
                    let tri = UvTriangle {
                        p,
                        uv: [w(), w(), w()],
                    };
                    let Some(plane) = fp.plane(&tri) else {
                        continue;
                    };
                    let (b1, b2) = (rnd() * 0.5, rnd() * 0.5);
                    let q = match (rnd() * 10.0) as u32 {
                        0 => cam.eye + (cam.eye - p[0]) * rnd(),
                        1 => p[0] * 1e30,
                        2 => Vec3::new(f32::INFINITY, 0.0, 1.0),
                        3 => Vec3::new(0.0, f32::NAN, 1.0),
                        _ => p[0] * (1.0 - b1 - b2) + p[1] * b1 + p[2] * b2,
                    };
                    (planes[l], x[l], y[l], z[l], on[l]) = (plane, q.x, q.y, q.z, rnd() < 0.8);
                }
                let before = TexPoint::at(Vec2::new(-7.0, 7.0));
                let mut out = [before; LANES];
                FootprintPlane::at_lanes(&planes, &x, &y, &z, &on, &mut out);
                for l in 0..LANES {
                    let want = if on[l] {
                        planes[l].at(&Vec3::new(x[l], y[l], z[l]))
                    } else {
                        before
                    };
                    assert_eq!(
                        bits(&out[l]),
                        bits(&want),
                        "lane {l}: {:?} {want:?}",
                        out[l]
                    );
                    compared += on[l] as usize;
                }
            }
        }
        assert!(compared > 3000);
    }
}
