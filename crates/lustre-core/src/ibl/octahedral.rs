//! A prefiltered level baked at one roughness into an octahedral map of half floats: what
//! a lit raster pixel reads for a glossy part of fixed roughness.
//!
//! The octahedral map (Praun and Hoppe 2003, "Spherical parametrization and remeshing";
//! the unit-square layout of Engelhardt and Dachsbacher 2008, "Octahedron environment
//! maps") projects a direction d onto the octahedron |x| + |y| + |z| = 1, unfolds the
//! lower half (y < 0, the map frame's +Y being up) over the corners of the upper half's
//! square, and reads that square: one division and a few absolute values per lookup,
//! where the equirectangular (u, v) needs two arctangents. Its texels are close to equal
//! in solid angle (no crowding at the poles), so it needs fewer texels than an
//! equirectangular level for the same detail at the horizon.
//!
//! Baking: every texel is [`Pyramid::lookup`] at its centre's direction and at the part's
//! roughness; a one-texel border holds the texels across each fold of the square (the
//! square's edge is mirrored about its midpoint), so a bilinear read needs no wrapping.
//! The side is matched to the roughness: the equirectangular pyramid's width at that
//! roughness (512 texels at a mirror, halving per level) divided by 2 sqrt(2), a quarter of
//! that level's texels but about as fine at the horizon, where an equirectangular level's
//! texels are largest: two to three texels across the half-width of the kernel. Texels are
//! stored as IEEE half floats (11 significant bits, relative error below 2^-11), scaled
//! per map so the largest fits, 8 bytes for four lanes: the level for the sphere grid's
//! Phong lobe (exponent 32, equivalent GGX alpha 0.064) is 66 x 66 texels, 35 KB, against
//! 512 KB for the equirectangular level it replaces, about the size of a first-level cache.
//!
//! What it costs: a lookup reads the bake's bilinear interpolation of the two-level
//! lookup, so between texel centres the pyramid's levels are interpolated twice (a slight
//! extra blur, well under the kernel's own width at the sides chosen here); the half
//! floats lose less than 0.05 % of each value and flush values below 6.1e-5 (relative to
//! the map's brightest texel, if that is above 60000) to zero.

use super::lanes::{F8, LANES as POINTS, V8};
use super::prefilter::{Pyramid, BASE_WIDTH, LEVELS};
use crate::math::{Vec2, Vec3};
use crate::spectrum::{Spectrum, LANES};

/// The largest side of a baked map (a mirror's: 512 / (2 sqrt(2)), rounded up to even).
const MAX_SIDE: u32 = 182;
/// The smallest side: the map is linear within each octant, so its bilinear interpolant
/// bends along the octants' edges (the planes x = 0, y = 0 and z = 0); below about 32 texels
/// that crease shows as a faint line across a rough sphere.
const MIN_SIDE: u32 = 32;
/// The largest value stored as it is; a map brighter than this is scaled down to it.
const HALF_RANGE: f32 = 60_000.0;

/// One roughness of the environment as an octahedral map of half floats (see the module).
#[derive(Clone, Debug)]
pub struct OctLevel {
    /// Texels along each side of the square, without the border.
    side: u32,
    /// The roughness it was baked at.
    pub alpha: f32,
    /// What a decoded half float is multiplied by (1, or the map's brightest texel over
    /// the half floats' range).
    unit: f32,
    /// `groups` blocks of `(side + 2)^2` texels, row-major, border included.
    texels: Vec<[u16; LANES]>,
}

/// The unit-square position of a direction (not necessarily unit, not zero).
#[inline(always)]
pub fn encode(d: Vec3) -> Vec2 {
    let s = 1.0 / (d.x.abs() + d.y.abs() + d.z.abs());
    let (mut px, mut pz) = (d.x * s, d.z * s);
    if d.y < 0.0 {
        let (ax, az) = (px.abs(), pz.abs());
        px = (1.0 - az).copysign(px);
        pz = (1.0 - ax).copysign(pz);
    }
    Vec2::new(0.5 * px + 0.5, 0.5 * pz + 0.5)
}

/// [`encode`] of each lane's direction: the lanes' u and v, each with `encode`'s bits.
#[inline(always)]
pub fn encode_lanes(d: &V8) -> (F8, F8) {
    let s = (d.x.map(f32::abs) + d.y.map(f32::abs) + d.z.map(f32::abs)).map(|a| 1.0 / a);
    let (px, pz) = (d.x * s, d.z * s);
    let below = d.y.test(F8::splat(0.0), |a, b| a < b);
    let (ax, az) = (px.map(f32::abs), pz.map(f32::abs));
    let folded_x = az.zip(px, |a, p| (1.0 - a).copysign(p));
    let folded_z = ax.zip(pz, |a, p| (1.0 - a).copysign(p));
    let (px, pz) = (F8::pick(below, folded_x, px), F8::pick(below, folded_z, pz));
    let half = F8::splat(0.5);
    (half * px + half, half * pz + half)
}

/// The unit direction at unit-square position `uv` (any real `uv`: a point outside the
/// square is first folded back across its edges, each mirrored about its midpoint).
pub fn decode(uv: Vec2) -> Vec3 {
    let (mut u, mut v) = (uv.x, uv.y);
    if u > 1.0 {
        (u, v) = (2.0 - u, 1.0 - v);
    } else if u < 0.0 {
        (u, v) = (-u, 1.0 - v);
    }
    if v > 1.0 {
        (u, v) = (1.0 - u, 2.0 - v);
    } else if v < 0.0 {
        (u, v) = (1.0 - u, -v);
    }
    let (mut px, mut pz) = (2.0 * u - 1.0, 2.0 * v - 1.0);
    let y = 1.0 - px.abs() - pz.abs();
    if y < 0.0 {
        let (ax, az) = (px.abs(), pz.abs());
        px = (1.0 - az).copysign(px);
        pz = (1.0 - ax).copysign(pz);
    }
    Vec3::new(px, y, pz).normalize()
}

/// f32 (finite, >= 0, at most 65504) to a half float, rounded to nearest; below the
/// smallest normal half, 0.
fn to_half(v: f32) -> u16 {
    if !(v >= 6.104e-5) {
        return 0;
    }
    let bits = v.min(65_504.0).to_bits() + 0x1000;
    ((bits >> 13) - ((127 - 15) << 10)) as u16
}

/// A half float's value (one written by [`to_half`]: zero or normal).
#[inline]
fn from_half(h: u16) -> f32 {
    // The half's exponent and mantissa in an f32's place read as an f32 are the value
    // times 2^-112 (the exponents' biases, 15 and 127, differ by 112), a normal f32 for a
    // normal half and 0 for 0; the exact product by 2^112 undoes it without a branch, so
    // the four texels of a lookup convert as one vector.
    const UNBIAS: f32 = f32::from_bits((127 + 112) << 23);
    f32::from_bits((h as u32) << 13) * UNBIAS
}

impl OctLevel {
    /// The side of the square for roughness `alpha` (see the module page).
    pub fn side_for(alpha: f32) -> u32 {
        let r = alpha.clamp(0.0, 1.0).sqrt() * (LEVELS - 1) as f32;
        let width = BASE_WIDTH as f32 * (-r).exp2();
        let side = (width / (2.0 * std::f32::consts::SQRT_2)).ceil() as u32;
        (side.div_ceil(2) * 2).clamp(MIN_SIDE, MAX_SIDE)
    }

    /// Bake `pyramid` at roughness `alpha`, every group.
    pub fn bake(pyramid: &Pyramid, alpha: f32) -> OctLevel {
        let side = OctLevel::side_for(alpha);
        let stride = (side + 2) as usize;
        let mut values = Vec::with_capacity(pyramid.groups * stride * stride);
        for g in 0..pyramid.groups {
            for j in 0..stride {
                for i in 0..stride {
                    let uv = Vec2::new(
                        (i as f32 - 0.5) / side as f32,
                        (j as f32 - 0.5) / side as f32,
                    );
                    values.push(pyramid.lookup(g, decode(uv), alpha));
                }
            }
        }
        let brightest = values
            .iter()
            .flat_map(|s| s.0)
            .filter(|v| v.is_finite())
            .fold(0.0f32, f32::max);
        let scale = (brightest / HALF_RANGE).max(1.0);
        let texels = values
            .iter()
            .map(|s| s.0.map(|v| to_half(v.max(0.0) / scale)))
            .collect();
        OctLevel {
            side,
            alpha,
            unit: scale,
            texels,
        }
    }

    /// The bilinear read along map direction `d` (any length, not zero), in group
    /// `group`'s lanes. Inlined into the raster's per-pixel caller, whose registers it
    /// would otherwise spill.
    #[inline(always)]
    pub fn lookup(&self, group: usize, d: Vec3) -> Spectrum {
        self.read(group, encode(d))
    }

    /// The bilinear read at unit-square position `uv` ([`encode`]'s), in group `group`'s
    /// lanes.
    #[inline(always)]
    pub fn read(&self, group: usize, uv: Vec2) -> Spectrum {
        let side = self.side as f32;
        let stride = self.side as usize + 2;
        // Border-relative coordinates: in [0.5, side + 0.5], so truncation is the floor.
        let (sx, sy) = (uv.x * side + 0.5, uv.y * side + 0.5);
        let (x0, y0) = (
            (sx as usize).min(self.side as usize),
            (sy as usize).min(self.side as usize),
        );
        let (fx, fy) = (sx - x0 as f32, sy - y0 as f32);
        self.blend(group * stride * stride + y0 * stride + x0, fx, fy)
    }

    /// [`OctLevel::read`]'s texel positions in group 0 for each lane's (u, v): the top left
    /// texel's index and the two bilinear weights, each lane with `read`'s values.
    #[inline(always)]
    pub fn positions_lanes(&self, u: F8, v: F8) -> ([usize; POINTS], F8, F8) {
        let side = F8::splat(self.side as f32);
        let half = F8::splat(0.5);
        let (sx, sy) = (u * side + half, v * side + half);
        // `(s as usize).min(side)` for every f32 s, NaN and negatives included (both give
        // 0 there), as a conversion the compiler vectorises.
        let floor = |s: F8| -> [i32; POINTS] {
            std::array::from_fn(|i| (s.0[i] as i32).clamp(0, self.side as i32))
        };
        let (x0, y0) = (floor(sx), floor(sy));
        let fx = F8(std::array::from_fn(|i| sx.0[i] - x0[i] as f32));
        let fy = F8(std::array::from_fn(|i| sy.0[i] - y0[i] as f32));
        let stride = self.side as i32 + 2;
        let base = std::array::from_fn(|i| (y0[i] * stride + x0[i]) as usize);
        (base, fx, fy)
    }

    /// The bilinear blend of the texels `base` (top left), `base + 1` and the two below
    /// them with weights `fx`, `fy`: the end of [`OctLevel::read`].
    #[inline(always)]
    pub fn blend(&self, base: usize, fx: f32, fy: f32) -> Spectrum {
        let stride = self.side as usize + 2;
        // Two texels side by side are eight halves in a row, decoded as one vector.
        let halves = self.texels.as_flattened();
        let lerp = |k: usize| {
            let pair: &[u16; 8] = halves[4 * k..4 * k + 8].try_into().expect("eight halves");
            let p = pair.map(from_half);
            Spectrum([p[0], p[1], p[2], p[3]]) * (1.0 - fx)
                + Spectrum([p[4], p[5], p[6], p[7]]) * fx
        };
        let (top, bottom) = (lerp(base), lerp(base + stride));
        (top * (1.0 - fy) + bottom * fy) * self.unit
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ibl::prefilter::RgbImage;

    #[test]
    fn decoding_inverts_encoding() {
        for i in 0..2000 {
            let t = i as f32 * 0.6180339 % 1.0;
            let z = 2.0 * (i as f32 + 0.5) / 2000.0 - 1.0;
            let r = (1.0 - z * z).sqrt();
            let phi = 2.0 * std::f32::consts::PI * t;
            let d = Vec3::new(r * phi.cos(), z, r * phi.sin());
            let uv = encode(d * 3.0);
            assert!(
                (0.0..=1.0).contains(&uv.x) && (0.0..=1.0).contains(&uv.y),
                "{uv}"
            );
            assert!((decode(uv) - d).length() < 1e-5, "{d}: {}", decode(uv));
        }
    }

    #[test]
    fn the_border_continues_the_square_across_its_folds() {
        // A step across an edge, into the border, moves as far on the sphere as the same
        // step inside the square (a wrong fold would jump to the far side of the edge).
        let h = 0.02;
        for (edge, along) in [
            (Vec2::new(1.0, 0.3), Vec2::new(1.0, 0.0)),
            (Vec2::new(0.0, 0.8), Vec2::new(-1.0, 0.0)),
            (Vec2::new(0.4, 1.0), Vec2::new(0.0, 1.0)),
            (Vec2::new(0.7, 0.0), Vec2::new(0.0, -1.0)),
        ] {
            let (inner, near, outside) = (
                decode(edge - along * (1.5 * h)),
                decode(edge - along * (0.5 * h)),
                decode(edge + along * (0.5 * h)),
            );
            let (inside_step, across) = ((near - inner).length(), (outside - near).length());
            assert!(
                across < 1.5 * inside_step,
                "{edge}: {across} against {inside_step}"
            );
        }
    }

    #[test]
    fn half_floats_keep_eleven_bits() {
        for i in 0..5000 {
            let v = 6.2e-5 * 1.0037f32.powi(i);
            if v > 65_000.0 {
                break;
            }
            let back = from_half(to_half(v));
            assert!((back - v).abs() <= v * (1.0 / 2048.0), "{v} -> {back}");
        }
        assert_eq!(from_half(to_half(0.0)), 0.0);
        assert_eq!(to_half(f32::NAN), 0);
    }

    fn pyramid_of(texels: Vec<[f32; 3]>, w: u32) -> Pyramid {
        let base = RgbImage {
            width: w,
            height: w / 2,
            texels,
        };
        Pyramid::build(&base, 1, |t, out| out[0] = Spectrum::rgb(t[0], t[1], t[2]))
    }

    #[test]
    fn a_constant_map_bakes_to_the_same_constant() {
        let p = pyramid_of(vec![[0.5, 1.0, 2.0e5]; 64 * 32], 64);
        for alpha in [0.0, 0.06, 0.3, 1.0] {
            let level = OctLevel::bake(&p, alpha);
            for d in [
                Vec3::Y,
                -Vec3::Y,
                Vec3::new(0.6, -0.1, 0.8),
                Vec3::new(-1.0, 0.0, 0.0),
            ] {
                let v = level.lookup(0, d);
                for (c, want) in [0.5, 1.0, 2.0e5].into_iter().enumerate() {
                    assert!((v[c] - want).abs() <= 1e-3 * want, "{alpha} {d}: {v:?}");
                }
            }
        }
    }

    #[test]
    fn a_baked_map_reads_as_the_two_level_lookup() {
        // A smooth map with structure everywhere: the bake stays within 2.5 % of the value
        // of the lookup it replaces, across the folds and at the poles.
        let w = 128u32;
        let texels = (0..w * w / 2)
            .map(|i| {
                let (x, y) = ((i % w) as f32 / w as f32, (i / w) as f32 / (w / 2) as f32);
                let phi = 2.0 * std::f32::consts::PI * x;
                [
                    2.0 + phi.sin() * (3.0 * y).cos(),
                    1.0 + y,
                    1.5 + (2.0 * phi).cos() * 0.5,
                ]
            })
            .collect();
        let p = pyramid_of(texels, w);
        for alpha in [0.06, 0.3] {
            let level = OctLevel::bake(&p, alpha);
            let mut worst = 0.0f32;
            for i in 0..500 {
                let z = 2.0 * (i as f32 + 0.5) / 500.0 - 1.0;
                let r = (1.0 - z * z).sqrt();
                let phi = i as f32 * 2.399_963;
                let d = Vec3::new(r * phi.cos(), z, r * phi.sin());
                let (got, want) = (level.lookup(0, d), p.lookup(0, d, alpha));
                for c in 0..3 {
                    worst = worst.max((got[c] - want[c]).abs() / want[c]);
                }
            }
            assert!(worst < 0.025, "alpha {alpha}: worst {worst}");
        }
    }
}
