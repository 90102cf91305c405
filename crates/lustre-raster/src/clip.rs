//! Stage 2: clipping in homogeneous clip space, before the perspective divide.
//!
//! Outcodes classify each vertex against the planes. A triangle with all three vertices
//! outside one plane is dropped (this also drops triangles entirely behind the camera or
//! entirely off screen). A triangle crossing the near plane (z >= -w), the far plane
//! (z <= w) or the guard band is clipped with Sutherland-Hodgman into a convex polygon and
//! re-triangulated as a fan.
//!
//! Choice for x and y: instead of clipping against the four side planes of the frustum, we
//! clip against a *guard band* (|x|, |y| <= G w, with G chosen so that screen coordinates
//! stay far inside the fixed-point range) and let the rasterizer's pixel bounds and tiles cut
//! the rest. Most triangles that poke out of the picture are then never clipped, which is
//! faster and keeps their shared edges bit-identical with their neighbours.
//!
//! Attributes are interpolated linearly in clip space. The intersection point on an edge is
//! always computed from the inside endpoint toward the outside one, so two triangles sharing
//! a clipped edge get bit-identical new vertices.

use lustre_core::math::{Vec3, Vec4};
use lustre_core::spectrum::Spectrum;

pub(crate) const NEAR: u16 = 1 << 0;
pub(crate) const FAR: u16 = 1 << 1;
pub(crate) const GUARD_LEFT: u16 = 1 << 2;
pub(crate) const GUARD_RIGHT: u16 = 1 << 3;
pub(crate) const GUARD_BOTTOM: u16 = 1 << 4;
pub(crate) const GUARD_TOP: u16 = 1 << 5;
pub(crate) const VIEW_LEFT: u16 = 1 << 6;
pub(crate) const VIEW_RIGHT: u16 = 1 << 7;
pub(crate) const VIEW_BOTTOM: u16 = 1 << 8;
pub(crate) const VIEW_TOP: u16 = 1 << 9;
/// A vertex with a non-finite coordinate: its triangles are skipped.
pub(crate) const INVALID: u16 = 1 << 15;
/// The planes a triangle is actually clipped against when it crosses them.
pub(crate) const MUST_CLIP: u16 = NEAR | FAR | GUARD_LEFT | GUARD_RIGHT | GUARD_BOTTOM | GUARD_TOP;
/// Planes used only to drop triangles entirely outside one of them.
pub(crate) const REJECT_ONLY: u16 = VIEW_LEFT | VIEW_RIGHT | VIEW_BOTTOM | VIEW_TOP;

/// The plane for an outcode bit, as a 4-vector: a point c is inside when dot(plane, c) >= 0.
fn plane(bit: u16, guard: f32) -> Vec4 {
    match bit {
        NEAR => Vec4::new(0.0, 0.0, 1.0, 1.0),
        FAR => Vec4::new(0.0, 0.0, -1.0, 1.0),
        GUARD_LEFT => Vec4::new(1.0, 0.0, 0.0, guard),
        GUARD_RIGHT => Vec4::new(-1.0, 0.0, 0.0, guard),
        GUARD_BOTTOM => Vec4::new(0.0, 1.0, 0.0, guard),
        GUARD_TOP => Vec4::new(0.0, -1.0, 0.0, guard),
        VIEW_LEFT => Vec4::new(1.0, 0.0, 0.0, 1.0),
        VIEW_RIGHT => Vec4::new(-1.0, 0.0, 0.0, 1.0),
        VIEW_BOTTOM => Vec4::new(0.0, 1.0, 0.0, 1.0),
        _ => Vec4::new(0.0, -1.0, 0.0, 1.0),
    }
}

const ALL_PLANES: [u16; 10] = [
    NEAR,
    FAR,
    GUARD_LEFT,
    GUARD_RIGHT,
    GUARD_BOTTOM,
    GUARD_TOP,
    VIEW_LEFT,
    VIEW_RIGHT,
    VIEW_BOTTOM,
    VIEW_TOP,
];

/// Which planes the clip-space point is outside of (the same tests as `plane`). The planes
/// come in pairs, bit 2k for `a + b < 0` and bit 2k + 1 for `b - a < 0`, with (a, b) =
/// (z, w), (x, Gw), (y, Gw), (x, w), (y, w); the first four pairs are tested as lanes of
/// two 4-vectors, which takes about a third of the instructions of ten scalar tests.
#[inline]
pub(crate) fn outcode(c: Vec4, guard: f32) -> u16 {
    if !c.is_finite() {
        return INVALID;
    }
    let (x, y, z, w) = (c.x, c.y, c.z, c.w);
    let gw = guard * w;
    let a = Vec4::new(z, x, y, x);
    let b = Vec4::new(w, gw, gw, w);
    let plus = (a + b).cmplt(Vec4::ZERO).bitmask() as usize;
    let minus = (b - a).cmplt(Vec4::ZERO).bitmask() as usize;
    let bit = |outside: bool, b: u16| if outside { b } else { 0 };
    EVEN_BITS[plus]
        | (EVEN_BITS[minus] << 1)
        | bit(y + w < 0.0, VIEW_BOTTOM)
        | bit(w - y < 0.0, VIEW_TOP)
}

/// Bits 0..3 of the index spread to bits 0, 2, 4, 6.
const EVEN_BITS: [u16; 16] = {
    let mut t = [0u16; 16];
    let mut i = 0;
    while i < 16 {
        t[i] = ((i & 1) | (i & 2) << 1 | (i & 4) << 2 | (i & 8) << 3) as u16;
        i += 1;
    }
    t
};

/// What the triangle with these outcodes needs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Classification {
    /// Draw as is.
    Inside,
    /// Nothing of it can be seen (or a vertex is not a number).
    Rejected,
    /// Clip against these planes first.
    Clip(u16),
}

#[inline]
pub(crate) fn classify(codes: [u16; 3]) -> Classification {
    let any = codes[0] | codes[1] | codes[2];
    let all = codes[0] & codes[1] & codes[2];
    if any & INVALID != 0 || all & (MUST_CLIP | REJECT_ONLY) != 0 {
        Classification::Rejected
    } else if any & MUST_CLIP == 0 {
        Classification::Inside
    } else {
        Classification::Clip(any & MUST_CLIP)
    }
}

/// A vertex with everything that is interpolated across a triangle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct ClipVertex {
    pub clip: Vec4,
    pub world: Vec3,
    pub normal: Vec3,
    pub tangent: Vec3,
    pub intensity: Spectrum,
}

impl ClipVertex {
    #[inline]
    fn lerp(a: &ClipVertex, b: &ClipVertex, t: f32) -> ClipVertex {
        ClipVertex {
            clip: a.clip + (b.clip - a.clip) * t,
            world: a.world + (b.world - a.world) * t,
            normal: a.normal + (b.normal - a.normal) * t,
            tangent: a.tangent + (b.tangent - a.tangent) * t,
            intensity: a.intensity + (b.intensity - a.intensity) * t,
        }
    }
}

/// A triangle clipped by up to six planes has at most 3 + 6 corners.
pub(crate) const MAX_CORNERS: usize = 9;

/// A convex polygon on the stack (no heap allocation per clipped triangle).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Polygon {
    pub corners: [ClipVertex; MAX_CORNERS],
    pub len: usize,
}

impl Polygon {
    pub fn triangle(a: ClipVertex, b: ClipVertex, c: ClipVertex) -> Polygon {
        let mut p = Polygon {
            corners: [ClipVertex::default(); MAX_CORNERS],
            len: 0,
        };
        p.push(a);
        p.push(b);
        p.push(c);
        p
    }

    #[inline]
    fn push(&mut self, v: ClipVertex) {
        // A convex polygon cannot outgrow the bound; a numerically odd one loses a corner
        // rather than overflowing.
        if self.len < MAX_CORNERS {
            self.corners[self.len] = v;
            self.len += 1;
        }
    }

    pub fn corners(&self) -> &[ClipVertex] {
        &self.corners[..self.len]
    }
}

/// Clip the polygon against each plane named in `planes` (Sutherland-Hodgman).
pub(crate) fn clip_polygon(poly: &mut Polygon, planes: u16, guard: f32) {
    for bit in ALL_PLANES {
        if planes & bit == 0 {
            continue;
        }
        let p = plane(bit, guard);
        let src = *poly;
        poly.len = 0;
        for i in 0..src.len {
            let a = src.corners[i];
            let b = src.corners[(i + 1) % src.len];
            let (da, db) = (p.dot(a.clip), p.dot(b.clip));
            if da >= 0.0 {
                poly.push(a);
            }
            if (da >= 0.0) != (db >= 0.0) {
                // From the inside endpoint toward the outside one, whichever way the polygon
                // runs, so that a neighbour sharing the edge gets the same point.
                let (inside, outside, di, dout) = if da >= 0.0 {
                    (a, b, da, db)
                } else {
                    (b, a, db, da)
                };
                let t = di / (di - dout);
                poly.push(ClipVertex::lerp(&inside, &outside, t));
            }
        }
        if poly.len < 3 {
            poly.len = 0;
            return;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(clip: Vec4) -> ClipVertex {
        ClipVertex {
            clip,
            world: clip.truncate(),
            ..Default::default()
        }
    }

    #[test]
    fn triangle_crossing_near_plane_becomes_a_quad_inside_it() {
        // One vertex behind the near plane (z < -w), two in front.
        let a = at(Vec4::new(0.0, 0.0, -3.0, 1.0));
        let b = at(Vec4::new(1.0, 0.0, 0.0, 1.0));
        let c = at(Vec4::new(0.0, 1.0, 0.0, 1.0));
        let codes = [
            outcode(a.clip, 10.0),
            outcode(b.clip, 10.0),
            outcode(c.clip, 10.0),
        ];
        let Classification::Clip(planes) = classify(codes) else {
            panic!("should clip: {codes:?}");
        };
        let mut p = Polygon::triangle(a, b, c);
        clip_polygon(&mut p, planes, 10.0);
        assert_eq!(p.len, 4);
        for v in p.corners() {
            assert!(v.clip.z + v.clip.w >= -1e-6, "{v:?}");
            // The world attribute followed the clip position linearly.
            assert!((v.world - v.clip.truncate()).length() < 1e-6);
        }
    }

    /// The ten plane tests one by one, as the lanes in `outcode` must give them.
    fn outcode_one_by_one(c: Vec4, guard: f32) -> u16 {
        if !c.is_finite() {
            return INVALID;
        }
        let (x, y, z, w) = (c.x, c.y, c.z, c.w);
        let gw = guard * w;
        let bit = |outside: bool, b: u16| if outside { b } else { 0 };
        bit(z + w < 0.0, NEAR)
            | bit(w - z < 0.0, FAR)
            | bit(x + gw < 0.0, GUARD_LEFT)
            | bit(gw - x < 0.0, GUARD_RIGHT)
            | bit(y + gw < 0.0, GUARD_BOTTOM)
            | bit(gw - y < 0.0, GUARD_TOP)
            | bit(x + w < 0.0, VIEW_LEFT)
            | bit(w - x < 0.0, VIEW_RIGHT)
            | bit(y + w < 0.0, VIEW_BOTTOM)
            | bit(w - y < 0.0, VIEW_TOP)
    }

    #[test]
    fn outcode_lanes_equal_the_plane_tests_one_by_one() {
        // A small deterministic generator: values around the planes, their edges (zeros of
        // both signs, exact ties x = -w), huge values whose sums overflow, and non-finite.
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let specials = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            10.0,
            -10.0,
            3.0e38,
            -3.0e38,
            f32::INFINITY,
        ];
        let mut seen = 0u16;
        for _ in 0..200_000 {
            let mut pick = || {
                let r = next();
                if r % 5 == 0 {
                    specials[(r >> 8) as usize % specials.len()]
                } else {
                    ((r >> 11) as f64 / (1u64 << 53) as f64 * 40.0 - 20.0) as f32
                }
            };
            let (x, y, z, w) = (pick(), pick(), pick(), pick());
            for c in [
                Vec4::new(x, y, z, w),
                Vec4::new(-w, w, -w, w),
                Vec4::new(x, -w, w, w),
            ] {
                for guard in [10.0, 1.0, 1.0e30] {
                    let code = outcode(c, guard);
                    assert_eq!(code, outcode_one_by_one(c, guard), "{c:?}, guard {guard}");
                    seen |= code;
                }
            }
        }
        // Every plane was seen crossed, and non-finite input.
        assert_eq!(seen, MUST_CLIP | REJECT_ONLY | INVALID);
    }

    #[test]
    fn triangle_behind_the_camera_is_rejected() {
        let codes = [
            outcode(Vec4::new(0.0, 0.0, -1.2, -1.0), 10.0),
            outcode(Vec4::new(1.0, 0.0, -1.2, -1.0), 10.0),
            outcode(Vec4::new(0.0, 1.0, -1.3, -1.0), 10.0),
        ];
        assert_eq!(classify(codes), Classification::Rejected);
        let nan = outcode(Vec4::new(f32::NAN, 0.0, 0.0, 1.0), 10.0);
        assert_eq!(classify([nan, 0, 0]), Classification::Rejected);
    }
}
