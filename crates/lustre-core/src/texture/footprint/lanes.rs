//! [`FootprintPlane::at`] at eight points of one plane together: the same IEEE-754
//! single-precision operations in the same order (glam's `dot` is `(x x' + y y') + z z'`),
//! with no fused multiply-add, so each lane's texture point is the one-point function's bit
//! for bit. The eight points are lanes of plain `[f32; 8]` arrays (structure of arrays)
//! whose loops the compiler vectorises; the tests and the failure branches select per lane.

use super::{FootprintPlane, HUGE};
use crate::math::Vec2;
use crate::texture::TexPoint;

/// Points handled together.
pub const LANES: usize = 8;

type Lane = [f32; LANES];

#[inline(always)]
fn lane(f: impl Fn(usize) -> f32) -> Lane {
    std::array::from_fn(f)
}

/// glam's `dot` of a vector with each lane's: `(x x' + y y') + z z'`.
#[inline(always)]
fn dot(g: crate::math::Vec3, a: &Lane, b: &Lane, c: &Lane) -> Lane {
    lane(|i| (g.x * a[i] + g.y * b[i]) + g.z * c[i])
}

impl FootprintPlane {
    /// [`FootprintPlane::at`] at the points `(x[i], y[i], z[i])`, lane by lane.
    #[inline(always)]
    pub fn at_lanes(&self, x: &Lane, y: &Lane, z: &Lane) -> [TexPoint; LANES] {
        let (qx, qy, qz) = (
            lane(|i| x[i] - self.p0.x),
            lane(|i| y[i] - self.p0.y),
            lane(|i| z[i] - self.p0.z),
        );
        let gu = dot(self.grad_u, &qx, &qy, &qz);
        let gv = dot(self.grad_v, &qx, &qy, &qz);
        let u = lane(|i| self.uv0.x + gu[i]);
        let v = lane(|i| self.uv0.y + gv[i]);
        let (ax, ay, az) = (
            lane(|i| x[i] - self.eye.x),
            lane(|i| y[i] - self.eye.y),
            lane(|i| z[i] - self.eye.z),
        );
        let depth = dot(self.forward, &ax, &ay, &az);
        let ([dx_u, dx_v], ok_x) = self.step_lanes(0, &ax, &ay, &az, &depth);
        let ([dy_u, dy_v], ok_y) = self.step_lanes(1, &ax, &ay, &az, &depth);
        std::array::from_fn(|i| {
            let uv = Vec2::new(u[i], v[i]);
            if !uv.is_finite() {
                TexPoint::at(self.uv0)
            } else if ok_x[i] && ok_y[i] {
                TexPoint {
                    uv,
                    duv_dx: Vec2::new(dx_u[i], dx_v[i]),
                    duv_dy: Vec2::new(dy_u[i], dy_v[i]),
                }
            } else {
                TexPoint {
                    uv,
                    duv_dx: Vec2::splat(HUGE),
                    duv_dy: Vec2::splat(HUGE),
                }
            }
        })
    }

    /// The UV change along pixel step `k` at each lane's point (`a` the offset from the
    /// eye, `depth` its depth), and whether it is usable (`None` in `at`).
    #[inline(always)]
    fn step_lanes(
        &self,
        k: usize,
        ax: &Lane,
        ay: &Lane,
        az: &Lane,
        depth: &Lane,
    ) -> ([Lane; 2], [bool; LANES]) {
        let sn = self.step_n[k];
        let su = self.step_uv[k];
        if self.orthographic {
            let r = sn / self.forward_n;
            let d = [su.x - self.forward_uv.x * r, su.y - self.forward_uv.y * r];
            let ok = std::array::from_fn(|i| {
                let t = depth[i] - r;
                (t > 0.0 && t.is_finite()) && (d[0].is_finite() && d[1].is_finite())
            });
            return ([[d[0]; LANES], [d[1]; LANES]], ok);
        }
        let an = dot(self.n, ax, ay, az);
        let r = lane(|i| 1.0 / (an[i] + depth[i] * sn));
        let t = lane(|i| depth[i] * an[i] * r[i]);
        let ga_u = dot(self.grad_u, ax, ay, az);
        let ga_v = dot(self.grad_v, ax, ay, az);
        let s = lane(|i| -depth[i] * sn * r[i]);
        let du = lane(|i| ga_u[i] * s[i] + su.x * t[i]);
        let dv = lane(|i| ga_v[i] * s[i] + su.y * t[i]);
        let ok = std::array::from_fn(|i| {
            depth[i] > 0.0
                && (t[i] > 0.0 && t[i].is_finite())
                && (du[i].is_finite() && dv[i].is_finite())
        });
        ([du, dv], ok)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::{Camera, Projection};
    use crate::math::Vec3;
    use crate::texture::footprint::{PixelFootprint, UvTriangle};

    /// Random triangles and points (some behind the eye, some far off the plane), seen by a
    /// perspective and an orthographic camera: every lane's point has `at`'s bits.
    #[test]
    fn the_lanes_give_the_one_point_bits() {
        let base = Camera {
            eye: Vec3::new(0.3, -4.0, 1.5),
            look_at: Vec3::new(0.0, 0.0, 0.5),
            up: Vec3::Z,
            fov_y: 40f32.to_radians(),
            width: 640,
            height: 480,
            near: 0.1,
            far: 100.0,
            projection: Projection::Perspective,
        };
        let ortho = Camera {
            projection: Projection::Orthographic { height: 3.0 },
            ..base
        };
        let mut seed = 99u32;
        let mut rnd = || {
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (seed >> 8) as f32 / (1u32 << 24) as f32
        };
        let bits =
            |t: &TexPoint| [t.uv, t.duv_dx, t.duv_dy].map(|v| [v.x.to_bits(), v.y.to_bits()]);
        let mut planes = 0;
        for cam in [base, ortho] {
            let fp = PixelFootprint::new(&cam);
            for round in 0..300 {
                let mut v = || Vec3::new(rnd() * 4.0 - 2.0, rnd() * 8.0 - 6.0, rnd() * 3.0);
                let p = [v(), v(), v()];
                let uv = [0, 1, 2].map(|_| Vec2::new(rnd() * 4.0 - 1.0, rnd() * 4.0 - 1.0));
                let Some(plane) = fp.plane(&UvTriangle { p, uv }) else {
                    continue;
                };
                planes += 1;
                let points: [Vec3; LANES] = std::array::from_fn(|_| {
                    let (b1, b2) = (rnd() * 1.4 - 0.2, rnd() * 1.4 - 0.2);
                    let q = p[0] * (1.0 - b1 - b2) + p[1] * b1 + p[2] * b2;
                    if round % 5 == 0 {
                        q + Vec3::new(0.0, -6.0 * rnd(), 0.0)
                    } else {
                        q
                    }
                });
                let got = plane.at_lanes(
                    &points.map(|q| q.x),
                    &points.map(|q| q.y),
                    &points.map(|q| q.z),
                );
                for (q, g) in points.iter().zip(&got) {
                    assert_eq!(bits(g), bits(&plane.at(q)), "{q:?}");
                }
            }
        }
        assert!(planes > 500, "{planes}");
    }
}
