//! The environment's term for eight points at once: [`EnvShading::shade_material`] in RGB
//! mode (group 0, the sun visible) over lanes, for a renderer that shades eight pixels
//! together (the raster's per-pixel Phong path).
//!
//! What depends on the point only — the orientation toward the viewer, the view-angle bins,
//! the SH irradiance series, the mirror-side direction m and its octahedral (u, v) — is
//! computed for the eight points together, structure of arrays ([`F8`], [`V8`]: plain
//! `[f32; 8]` loops that the compiler turns into vector instructions); what reads a
//! material's records or a level's texels (the two bins' records, the four half-float
//! texels, their bilinear blend, the sun's model evaluation) stays one point at a time in
//! the four colour lanes of a [`Spectrum`], as the one-point code does it. A material
//! without packed bins (`PackedBins`: textured, or with several or varying glossy parts)
//! is shaded by the one-point code, lane by lane.
//!
//! Every lane performs the one-point code's IEEE-754 single-precision operations in the
//! same order — the SH polynomials are one generic function for both ([`Arith`]), the
//! other steps are written out beside their scalar originals — with no fused multiply-add
//! and no approximate reciprocal or square root, so each lane's result has the one-point
//! result's bits (tested below on random frames, views and materials under the studio,
//! the sky and a rotated studio, and in the raster's `lane_shading` tests on whole images).

use super::{EnvShading, PackedBins};
use crate::brdf::Brdf;
use crate::math::{Frame, Vec2, Vec3};
use crate::spectrum::Spectrum;

pub use crate::lanes::{Arith, F8, LANES, M8, V8};

/// A shading frame per lane (the frame `direct_lighting` takes, before it is turned to the
/// viewer's side).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameLanes {
    pub s: V8,
    pub t: V8,
    pub n: V8,
}

impl EnvShading<'_> {
    /// [`EnvShading::shade_material`] in group 0 with the sun visible (what
    /// `Shader::environment_rgb` adds in RGB mode) for lanes `0..len`: lane l is the point
    /// with shading frame `frame`'s lane l, direction to the viewer `wo`'s lane l, scene
    /// material `material[l]`, and model `brdf(l)` (the material itself where it is
    /// untextured). Each lane has the one-point result's bits; lanes from `len` on are zero.
    #[inline(always)]
    pub fn shade_rgb_lanes<'b>(
        &self,
        len: usize,
        material: &[usize; LANES],
        brdf: impl Fn(usize) -> &'b dyn Brdf,
        frame: &FrameLanes,
        wo: &V8,
    ) -> [Spectrum; LANES] {
        let mut out = [Spectrum::ZERO; LANES];
        let mut packed: [Option<&PackedBins>; LANES] = [None; LANES];
        for l in 0..len.min(LANES) {
            let m = material[l];
            match self.packed.get(m) {
                Some(Some(p)) => packed[l] = Some(p),
                Some(None) => {
                    out[l] = self.shade_material(
                        0,
                        Some(m),
                        brdf(l),
                        &frame_at(frame, l),
                        wo.get(l),
                        true,
                    )
                }
                // Not one of the materials: no environment light, as `shade_material`.
                None => {}
            }
        }
        if packed.iter().any(Option::is_some) {
            self.packed_lanes(&packed, &brdf, frame, wo, &mut out);
        }
        out
    }

    /// The lanes with packed bins (`packed[l]`), written to `out[l]`: the one-point path of
    /// [`EnvShading::shade_material`] with [`EnvShading::packed_terms`], over lanes.
    #[inline(always)]
    fn packed_lanes<'b>(
        &self,
        packed: &[Option<&PackedBins>; LANES],
        brdf: &impl Fn(usize) -> &'b dyn Brdf,
        frame: &FrameLanes,
        wo: &V8,
        out: &mut [Spectrum; LANES],
    ) {
        // `two_sided::frame_facing`.
        let away = wo.dot(&frame.n).test(F8::splat(0.0), |a, b| a < b);
        let n = V8::pick(away, &frame.n.neg(), &frame.n);
        let cos_o = wo.dot(&n).map(|c| c.clamp(0.0, 1.0));
        // `BinWeight::at`.
        let k = super::split_sum::COS_BINS;
        let p = cos_o.map(|c| (c * k as f32 - 0.5).clamp(0.0, (k - 1) as f32));
        // p >= 0 or NaN: the i32 conversion truncates as `as usize` does (NaN to 0).
        let lo_bin: [usize; LANES] = std::array::from_fn(|i| p.0[i] as i32 as usize);
        let t = F8(std::array::from_fn(|i| p.0[i] - lo_bin[i] as f32));
        let s = F8::splat(1.0) - t;
        // `packed_terms`.
        let e = self.irradiance[0].eval_lanes(&self.to_map_lanes(&n));
        let v = n.scale(cos_o).sub(wo);
        let v_len = v.dot(&v).map(f32::sqrt);
        let mut mt = F8::splat(0.0);
        let mut mn = F8::splat(0.0);
        let mut bins = [None; LANES];
        for (l, p) in packed.iter().enumerate() {
            if let Some(p) = p {
                // Group 0's block is the first `k` bins.
                let (lo, hi) = (&p.bins[lo_bin[l]], &p.bins[(lo_bin[l] + 1).min(k - 1)]);
                let (s, t) = (s.0[l], t.0[l]);
                mt.0[l] = lo.direction.0 * s + hi.direction.0 * t;
                mn.0[l] = lo.direction.1 * s + hi.direction.1 * t;
                bins[l] = Some((lo, hi));
            }
        }
        let m = n.scale(mn * v_len).add(&v.scale(mt));
        let m = V8::pick(m.dot(&m).test(F8::splat(0.0), |a, b| a > b), &m, &n);
        let (u, w) = super::octahedral::encode_lanes(&self.to_map_lanes(&m));
        // Where every lane's level is one level (one material, the common case), the
        // texel positions are found for the lanes together.
        let mut levels = packed.iter().flatten().filter_map(|p| p.level.as_ref());
        let first = levels.next();
        let shared = first
            .filter(|f| levels.all(|l| std::ptr::eq(l, *f)))
            .map(|f| f.positions_lanes(u, w));
        let sun = self.sun.as_ref();
        let t_facing = sun.map(|_| V8::pick(away, &frame.t.neg(), &frame.t));
        for (l, bins) in bins.iter().enumerate() {
            let (Some((lo, hi)), Some(p)) = (bins, packed[l]) else {
                continue;
            };
            let (s, t) = (s.0[l], t.0[l]);
            let e = Spectrum([e[0].0[l], e[1].0[l], e[2].0[l], e[3].0[l]]);
            let mut o = e * (lo.diffuse * s + hi.diffuse * t);
            if let Some(level) = &p.level {
                let l_env = match shared {
                    Some((base, fx, fy)) => level.blend(base[l], fx.0[l], fy.0[l]),
                    None => level.read(0, Vec2::new(u.0[l], w.0[l])),
                };
                o += (lo.glossy * s + hi.glossy * t) * l_env;
            }
            if let (Some((dir, e_sun)), Some(t_facing)) = (sun, &t_facing) {
                let frame = Frame {
                    s: frame.s.get(l),
                    t: t_facing.get(l),
                    n: n.get(l),
                };
                let wi = frame.to_local(*dir);
                if wi.z > 0.0 {
                    let f = brdf(l).eval(frame.to_local(wo.get(l)), wi, &self.contexts[0]);
                    o += f * e_sun[0] * wi.z;
                }
            }
            out[l] = o;
        }
        // `Spectrum::sanitized` of the packed lanes (the others are already sanitised or
        // zero, which it leaves as they are).
        sanitize_lanes(out);
    }

    /// [`EnvShading::to_map`] of each lane (glam's `Mat3 * Vec3`: `(x_axis v.x + y_axis
    /// v.y) + z_axis v.z`).
    #[inline(always)]
    fn to_map_lanes(&self, v: &V8) -> V8 {
        let Some(m) = &self.to_map else {
            return *v;
        };
        let row = |c: fn(Vec3) -> f32| {
            F8::splat(c(m.x_axis)) * v.x
                + F8::splat(c(m.y_axis)) * v.y
                + F8::splat(c(m.z_axis)) * v.z
        };
        V8 {
            x: row(|a| a.x),
            y: row(|a| a.y),
            z: row(|a| a.z),
        }
    }
}

/// `Spectrum::sanitized` of every lane: `is_finite() && v > 0` tested on the bits as
/// integers, as `F8::positive_finite` does (positive finite floats are the bit patterns 1 to
/// 0x7f7f_ffff), a selection without branches.
#[inline(always)]
pub fn sanitize_lanes(out: &mut [Spectrum; LANES]) {
    for o in out {
        for v in &mut o.0 {
            let keep = v.to_bits().wrapping_sub(1) < 0x7f7f_ffff;
            *v = f32::from_bits(v.to_bits() & if keep { u32::MAX } else { 0 });
        }
    }
}

/// Lane `l` of `frame`.
#[inline(always)]
fn frame_at(frame: &FrameLanes, l: usize) -> Frame {
    Frame {
        s: frame.s.get(l),
        t: frame.t.get(l),
        n: frame.n.get(l),
    }
}
