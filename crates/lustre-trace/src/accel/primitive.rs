//! The per-ray constants and the primitive tests: the watertight triangle test of Woop,
//! Benthin and Wald (JCGT 2013) and the analytic shapes of area lights.

use super::*;
use glam::Vec3A;

/// Everything a bottom level's tests need about one ray in one space (world, or an
/// instance's object space): the 8-wide slab constants and the watertight test's shear.
/// (The top level's 4-wide slab constants are made apart, only where a query walks it.)
pub(super) struct RayConsts {
    pub(super) rb8: RayBox8,
    pub(super) wr: WoopRayPack,
}

impl RayConsts {
    #[inline(always)]
    pub(super) fn new(o: Vec3, d: Vec3) -> Option<RayConsts> {
        let w = WoopRay::new(o, d)?;
        Some(RayConsts {
            rb8: RayBox8::new(o, d),
            wr: WoopRayPack::permuted(w.k, w.o_k, w.shear),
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
    /// The origin's coordinates in the order (kx, ky, kz), as the packet test reads them.
    pub(crate) o_k: [f32; 3],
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
        // kx, ky follow kz cyclically, and the direction's components are read in that
        // order: one `match` whose arms are constants, so the indices need no table, no
        // bounds checks and no store and reload of the direction (a measurable share of a
        // small scene's ray cost).
        let (mut kx, mut ky, mut dx, mut dy, dz, mut ox, mut oy, oz) = match kz {
            0 => (1, 2, d.y, d.z, d.x, o.y, o.z, o.x),
            1 => (2, 0, d.z, d.x, d.y, o.z, o.x, o.y),
            _ => (0, 1, d.x, d.y, d.z, o.x, o.y, o.z),
        };
        if !(dz != 0.0) || !both_finite(o, d) {
            return None;
        }
        // Keep the winding: swap x and y if the dominant component is negative.
        if dz < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
            std::mem::swap(&mut dx, &mut dy);
            std::mem::swap(&mut ox, &mut oy);
        }
        let (sx, sy, sz) = (dx / dz, dy / dz, 1.0 / dz);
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
            o_k: [ox, oy, oz],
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

/// Whether every component of `o` and `d` is finite: x - x is 0 for every finite x and NaN
/// otherwise, so one lane sum of the six differences tests all six (glam's test component
/// by component was two dozen instructions of every query).
#[inline(always)]
#[allow(clippy::eq_op)]
pub(super) fn both_finite(o: Vec3, d: Vec3) -> bool {
    let (o, d) = (Vec3A::from(o), Vec3A::from(d));
    ((o - o) + (d - d)).cmpeq(Vec3A::ZERO).all()
}

/// Closest parameter in (0, tmax) where a ray meets an analytic shape.
pub(super) fn analytic_hit(shape: &Shape, o: Vec3, d: Vec3, tmax: f32) -> Option<f32> {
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
