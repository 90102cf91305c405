//! # Image-based lighting for the raster renderer
//!
//! How a renderer without rays lights a surface with a whole environment, the way real-time
//! engines do, from Lustre's own models. The reflected radiance
//! `L_o(v) = integral L_env(l) f(v, l) cos(theta_l) dl` is approximated by three terms:
//!
//! 1. **Diffuse**: `A_d(n . v) E(n) / pi`, with E the irradiance from eighteen
//!    spherical-harmonic coefficients of the map, bands 0-2 and 4 ([`sh`], Ramamoorthi and
//!    Hanrahan 2001) and A_d the diffuse albedo of the material at this view angle;
//! 2. **Glossy** (the split sum, Karis 2013): for each glossy part of the material,
//!    `A_g(n . v) * P(m, alpha(n . v))`, with P the environment prefiltered by a GGX
//!    kernel of the part's equivalent roughness ([`prefilter`]), read along the part's mean
//!    direction m, and A_g its directional albedo ([`split_sum`]: both tabulated from the
//!    material's own sampler and `eval`, once per scene). A part whose equivalent roughness
//!    hardly changes with the view angle ([`fixed_roughness`]) is read at one roughness
//!    from a level baked for it once per render ([`octahedral`]: one read per lit pixel,
//!    small enough to stay in cache), any other part between the two levels around its
//!    roughness at the pixel's view angle;
//! 3. **Sun**: a sky's sun disc is far too small for either approximation; it is lit
//!    exactly as a directional light of irradiance `L_sun * solid_angle` along its direction,
//!    with the model's own f (and no shadow).
//!
//! **Conventions.** Radiometric: the sum above is radiance. Classic: it is multiplied by pi,
//! as the classic convention does for every light ("the classic convention's pi applies to
//! environment light", docs/environment.md). **Ambient**: with an environment the scene's ambient
//! colour is not used; the environment *is* the ambient light, and the classic ka term
//! reads it as a diffuse reflectance would: `ambient_reflectance * E(n) / pi * (pi in the
//! classic convention)`, i.e. ka C E(n) for the lecture's models.
//!
//! **Spectral mode.** The map is filtered once in RGB; then every SH coefficient source
//! texel and every prefiltered texel is upsampled once as a light colour (the environment's
//! own rule, RGB white is D65) at each of the raster's wavelength groups, and the tables are
//! read in those lanes. Nothing is upsampled per pixel.
//!
//! **Cost** (measured against the path tracer in docs/raster.md, "Image-based lighting"):
//! SH irradiance has Ramamoorthi and Hanrahan's error (about 3 % for natural light); the
//! split sum assumes the lobe's shape does not change over the reflected directions and
//! that n = v in the prefilter, which loses the stretching of reflections at grazing angles;
//! the equivalent roughness replaces a lobe's exact shape by GGX's; and there is no
//! occlusion (a concave object lights itself with the whole environment).
//!
//! The environment-only tables (SH and the levels) depend on the map and the colour mode
//! only: [`EnvTables::shared`] keeps the last few, so rotating or rescaling an environment
//! (the editor's drag) and re-rendering does not filter the map again.

pub mod equirect;
pub mod lanes;
pub mod octahedral;
pub mod prefilter;
pub mod sh;
pub mod split_sum;

use crate::brdf::{Brdf, EvalContext};
use crate::environment::{EnvMap, EnvSource, Environment};
use crate::material::Material;
use crate::math::{Frame, Mat3, Vec3};
use crate::spectrum::{ColorMode, Spectrum};
use crate::texture::TexPoint;
use octahedral::OctLevel;
use prefilter::{Pyramid, RgbImage};
use sh::{IrradianceSeries, ShCoeffs};
use split_sum::{BinWeight, GlossyPart, Quadrature, Response};
use std::f32::consts::PI;
use std::sync::{Arc, Mutex, Weak};

/// The environment's tables: SH coefficients and prefiltered levels, per colour group, in
/// the map frame and without the environment's scale (both are applied at lookup).
#[derive(Debug)]
pub struct EnvTables {
    pub sh: Vec<ShCoeffs>,
    pub pyramid: Pyramid,
}

type CacheEntry = (Weak<EnvMap>, Vec<EvalContext>, Arc<EnvTables>);
static CACHE: Mutex<Vec<CacheEntry>> = Mutex::new(Vec::new());
const CACHE_SIZE: usize = 4;

impl EnvTables {
    /// Build the tables of `source` in the lanes of each context.
    pub fn new(source: &EnvSource, contexts: &[EvalContext]) -> EnvTables {
        let base = match source {
            EnvSource::Constant(c) => RgbImage {
                width: 8,
                height: 4,
                texels: vec![c.0; 32],
            },
            EnvSource::Map(m) => {
                let full = RgbImage {
                    width: m.width,
                    height: m.height,
                    texels: m.texels.clone(),
                };
                RgbImage::resampled(&full, m.width.min(prefilter::BASE_WIDTH))
            }
        };
        let groups = contexts.len();
        let mut cache = std::collections::HashMap::new();
        let mut convert = |t: [f32; 3], out: &mut [Spectrum]| {
            if contexts[0].mode == ColorMode::Rgb {
                out[0] = Spectrum::rgb(t[0], t[1], t[2]);
            } else {
                let k = crate::environment::illuminant_coefficients(
                    crate::spectrum::Rgb(t),
                    &mut cache,
                );
                for (o, ctx) in out.iter_mut().zip(contexts) {
                    *o = crate::environment::eval_illuminant(k, &ctx.lambdas);
                }
            }
        };
        let pyramid = Pyramid::build(&base, groups, &mut convert);
        // SH projection (Eq. 10) of the base level, each texel weighted by its solid angle;
        // a constant source has its exact coefficients.
        let sh = match source {
            EnvSource::Constant(_) => {
                let level = &pyramid.levels[0];
                let count = (level.width * level.height) as usize;
                (0..groups)
                    .map(|g| sh::constant(level.texels[g * count]))
                    .collect()
            }
            EnvSource::Map(_) => {
                let level = &pyramid.levels[0];
                let (w, h) = (level.width, level.height);
                let count = (w * h) as usize;
                let probe = EnvMap::new(w, h, Vec::new());
                (0..groups)
                    .map(|g| {
                        let mut p = sh::Projector::default();
                        for y in 0..h {
                            let d_omega = probe.texel_solid_angle(y);
                            for x in 0..w {
                                let uv = crate::math::Vec2::new(
                                    (x as f32 + 0.5) / w as f32,
                                    (y as f32 + 0.5) / h as f32,
                                );
                                let d = crate::environment::direction_of_uv(uv);
                                p.add(d, level.texels[g * count + (y * w + x) as usize], d_omega);
                            }
                        }
                        p.finish()
                    })
                    .collect()
            }
        };
        EnvTables { sh, pyramid }
    }

    /// The tables of `source`, shared with earlier calls for the same map (by identity)
    /// and contexts; a constant source is cheap and always built.
    pub fn shared(source: &EnvSource, contexts: &[EvalContext]) -> Arc<EnvTables> {
        let EnvSource::Map(map) = source else {
            return Arc::new(EnvTables::new(source, contexts));
        };
        let Ok(mut cache) = CACHE.lock() else {
            return Arc::new(EnvTables::new(source, contexts));
        };
        cache.retain(|(w, _, _)| w.strong_count() > 0);
        if let Some((_, _, t)) = cache.iter().find(|(w, c, _)| {
            w.upgrade().is_some_and(|m| Arc::ptr_eq(&m, map)) && c.as_slice() == contexts
        }) {
            return t.clone();
        }
        let tables = Arc::new(EnvTables::new(source, contexts));
        if cache.len() >= CACHE_SIZE {
            cache.remove(0);
        }
        cache.push((Arc::downgrade(map), contexts.to_vec(), tables.clone()));
        tables
    }
}

/// Everything the raster needs to light a scene's materials with its environment.
#[derive(Clone, Debug)]
pub struct EnvShading<'a> {
    contexts: Vec<EvalContext>,
    tables: Arc<EnvTables>,
    materials: &'a [Material],
    responses: Vec<Response>,
    /// Each textured material at its textures' means (whose response is in `responses`):
    /// its value at [`texture_ratio`]'s pair of directions, per group. It is the same at
    /// every point, so it is evaluated here once rather than once per point.
    means: Vec<Option<Vec<Spectrum>>>,
    /// Per material, per glossy part: the prefiltered environment at the part's one
    /// roughness ([`fixed_roughness`]), baked once so that a lit pixel reads one level;
    /// None for a part whose roughness changes too much with the view angle.
    glossy_levels: Vec<Vec<Option<OctLevel>>>,
    /// Per material: its bins packed for one read per pixel ([`PackedBins`]), where the
    /// material is untextured and has at most one glossy part, read from a baked level.
    packed: Vec<Option<PackedBins>>,
    /// Per group, the SH irradiance with the environment's scale, the convention's and the
    /// diffuse term's 1/pi folded into its coefficients.
    irradiance: Vec<IrradianceSeries>,
    /// The environment's scale times the convention's, for the glossy term.
    glossy_scale: f32,
    /// World -> map frame (the transpose of the environment's orientation, made once);
    /// None when it is the identity.
    to_map: Option<Mat3>,
    /// The sun: world direction and perpendicular irradiance per group, the convention's
    /// scale included.
    sun: Option<(Vec3, Vec<Spectrum>)>,
}

impl<'a> EnvShading<'a> {
    /// Prepare the environment's tables (shared, see [`EnvTables::shared`]) and each
    /// material's response, in the lanes of each context (one RGB context, or the
    /// wavelength groups of a spectral render).
    pub fn new(
        env: &'a Environment,
        materials: &'a [Material],
        contexts: &[EvalContext],
        convention_scale: f32,
    ) -> EnvShading<'a> {
        EnvShading::with_quadrature(env, materials, contexts, convention_scale, Quadrature::Full)
    }

    /// As [`EnvShading::new`], the materials' responses fitted with `quadrature`.
    pub fn with_quadrature(
        env: &'a Environment,
        materials: &'a [Material],
        contexts: &[EvalContext],
        convention_scale: f32,
        quadrature: Quadrature,
    ) -> EnvShading<'a> {
        let sun = env.sun.as_ref().and_then(|s| {
            let dir = env.sun_direction()?;
            let e = contexts
                .iter()
                .map(|c| env.sun_radiance(c) * (s.solid_angle() * convention_scale))
                .collect();
            Some((dir, e))
        });
        let mean_materials: Vec<Option<Material>> = materials
            .iter()
            .map(|m| {
                m.textures
                    .as_ref()
                    .map(|_| m.at_point(&TexPoint::whole()).into_owned())
            })
            .collect();
        let means: Vec<Option<Vec<Spectrum>>> = mean_materials
            .iter()
            .map(|mean| {
                mean.as_ref()
                    .map(|m| contexts.iter().map(|c| ratio_probe(m, c)).collect())
            })
            .collect();
        let tables = EnvTables::shared(&env.source, contexts);
        // A response is a fit over directions, too slow to make per point: a textured
        // material's is made once, at its textures' means.
        let responses: Vec<Response> = materials
            .iter()
            .zip(&mean_materials)
            .map(|(m, mean)| {
                Response::of_material_with(mean.as_ref().unwrap_or(m), contexts, quadrature)
            })
            .collect();
        let glossy_levels: Vec<Vec<Option<OctLevel>>> = responses
            .iter()
            .map(|r| {
                r.glossy
                    .iter()
                    .map(|part| fixed_roughness(part).map(|a| OctLevel::bake(&tables.pyramid, a)))
                    .collect()
            })
            .collect();
        let irradiance = tables
            .sh
            .iter()
            .map(|c| IrradianceSeries::new(c, env.scale * convention_scale / PI))
            .collect();
        let glossy_scale = env.scale * convention_scale;
        let packed = responses
            .iter()
            .zip(&glossy_levels)
            .zip(&means)
            .map(|((r, levels), mean)| PackedBins::of(r, levels, mean.is_some(), glossy_scale))
            .collect();
        let to_map = env.orientation.transpose();
        EnvShading {
            contexts: contexts.to_vec(),
            tables,
            materials,
            responses,
            means,
            glossy_levels,
            packed,
            irradiance,
            glossy_scale,
            to_map: (to_map != Mat3::IDENTITY).then_some(to_map),
            sun,
        }
    }

    /// The index of `brdf` if it is one of the scene's materials (`&materials[i]`), found
    /// by address.
    #[inline]
    fn index_of(&self, brdf: &dyn Brdf) -> Option<usize> {
        let p = brdf as *const dyn Brdf as *const u8 as usize;
        let base = self.materials.as_ptr() as usize;
        let size = std::mem::size_of::<Material>();
        if p < base || size == 0 {
            return None;
        }
        let i = (p - base) / size;
        (i < self.materials.len() && base + i * size == p).then_some(i)
    }

    /// The environment's contribution at a surface point, in group `group`'s lanes: the
    /// three terms of the module page, plus the ambient term. `frame` and `wo` as
    /// [`crate::shading::direct_lighting`] takes them (two-sided: the frame is flipped to
    /// the viewer's side).
    pub fn shade(&self, group: usize, brdf: &dyn Brdf, frame: &Frame, wo: Vec3) -> Spectrum {
        self.shade_with_sun(group, brdf, frame, wo, true)
    }

    /// The sun's world direction (toward it), if the environment has one.
    pub fn sun_direction(&self) -> Option<Vec3> {
        self.sun.as_ref().map(|(d, _)| *d)
    }

    /// As [`EnvShading::shade`], with the sun's term only where `sun_visible` (a caller with
    /// shadow rays tests the sun's direction once per point).
    pub fn shade_with_sun(
        &self,
        group: usize,
        brdf: &dyn Brdf,
        frame: &Frame,
        wo: Vec3,
        sun_visible: bool,
    ) -> Spectrum {
        self.shade_material(group, None, brdf, frame, wo, sun_visible)
    }

    /// As [`EnvShading::shade_with_sun`], with `brdf` standing for material number
    /// `material` (`None`: found by address): its diffuse and glossy terms come from that
    /// material's response. A textured material's response is made at its textures' means;
    /// its diffuse term is scaled per channel by the ratio of `brdf` to that mean material
    /// at one off-specular pair of directions, so a textured colour shows in the
    /// environment's diffuse light, while its glossy term stays the mean's (a roughness
    /// texture changes only the lights' and the sun's terms, which evaluate `brdf`). A
    /// `brdf` that is none of the materials gets no environment light.
    pub fn shade_material(
        &self,
        group: usize,
        material: Option<usize>,
        brdf: &dyn Brdf,
        frame: &Frame,
        wo: Vec3,
        sun_visible: bool,
    ) -> Spectrum {
        let Some((resp, index)) = material
            .or_else(|| self.index_of(brdf))
            .and_then(|i| Some((self.responses.get(i)?, i)))
        else {
            return Spectrum::ZERO;
        };
        let frame = crate::two_sided::frame_facing(frame, wo);
        let n = frame.n;
        let cos_o = wo.dot(n).clamp(0.0, 1.0);
        let bins = BinWeight::at(cos_o);
        let mut out = match &self.packed[index] {
            Some(packed) => self.packed_terms(packed, group, &bins, n, wo, cos_o),
            None => self.general_terms(resp, index, group, &bins, brdf, n, wo, cos_o),
        };
        if let Some((dir, e_sun)) = self.sun.as_ref().filter(|_| sun_visible) {
            let wi = frame.to_local(*dir);
            if wi.z > 0.0 {
                let f = brdf.eval(frame.to_local(wo), wi, &self.contexts[group]);
                out += f * e_sun[group] * wi.z;
            }
        }
        out.sanitized()
    }

    #[inline]
    fn to_map(&self, v: Vec3) -> Vec3 {
        self.to_map.map_or(v, |m| m * v)
    }

    /// The diffuse and glossy terms of a material with [`PackedBins`]: the same sums as
    /// [`EnvShading::general_terms`], with the ambient reflectance and the glossy scale
    /// already in the bins.
    #[inline]
    fn packed_terms(
        &self,
        packed: &PackedBins,
        group: usize,
        bins: &BinWeight,
        n: Vec3,
        wo: Vec3,
        cos_o: f32,
    ) -> Spectrum {
        let k = split_sum::COS_BINS;
        let table = &packed.bins[group * k..(group + 1) * k];
        let (lo, hi) = (&table[bins.lo], &table[bins.hi]);
        let (s, t) = (1.0 - bins.t, bins.t);
        let e = self.irradiance[group].eval(self.to_map(n));
        let mut out = e * (lo.diffuse * s + hi.diffuse * t);
        if let Some(level) = &packed.level {
            // m = n mn + tangent mt, with the tangent (toward the mirror side, in the plane
            // of n and wo) left unnormalised: both terms are scaled by its length, which
            // changes m's length only, and the map's (u, v) does not depend on it.
            let v = n * cos_o - wo;
            let (mt, mn) = (
                lo.direction.0 * s + hi.direction.0 * t,
                lo.direction.1 * s + hi.direction.1 * t,
            );
            let m = n * (mn * v.length()) + v * mt;
            let m = self.to_map(if m.length_squared() > 0.0 { m } else { n });
            out += (lo.glossy * s + hi.glossy * t) * level.lookup(group, m);
        }
        out
    }

    /// The diffuse and glossy terms of any material (see [`EnvShading::shade_material`]).
    #[allow(clippy::too_many_arguments)]
    fn general_terms(
        &self,
        resp: &Response,
        index: usize,
        group: usize,
        bins: &BinWeight,
        brdf: &dyn Brdf,
        n: Vec3,
        wo: Vec3,
        cos_o: f32,
    ) -> Spectrum {
        let k = split_sum::COS_BINS;
        let block = group * k..(group + 1) * k;
        let to_map = |v: Vec3| self.to_map(v);
        // E(n) with the scale, the convention's and 1/pi already in the coefficients.
        let e = self.irradiance[group].eval(to_map(n));
        let mut diffuse = bins.spectrum(&resp.diffuse[block.clone()]) + resp.ambient[group];
        if let Some(mean) = self.means.get(index).and_then(Option::as_ref) {
            diffuse *= texture_ratio(brdf, mean[group], &self.contexts[group]);
        }
        let mut out = e * diffuse;
        if !resp.glossy.is_empty() {
            // Toward the mirror side, in the plane of n and wo.
            let tangent = (n * cos_o - wo).normalize_or_zero();
            let baked = &self.glossy_levels[index];
            for (part, level) in resp.glossy.iter().zip(baked) {
                let albedo = bins.spectrum(&part.albedo[block.clone()]);
                if albedo.is_black() {
                    continue;
                }
                let (mt, mn) = (
                    part.direction[bins.lo].0 * (1.0 - bins.t) + part.direction[bins.hi].0 * bins.t,
                    part.direction[bins.lo].1 * (1.0 - bins.t) + part.direction[bins.hi].1 * bins.t,
                );
                // The map's (u, v) depends on the direction only, not its length: m is
                // not normalised.
                let m = n * mn + tangent * mt;
                let m = to_map(if m.length_squared() > 0.0 { m } else { n });
                let l = match level {
                    Some(level) => level.lookup(group, m),
                    None => self
                        .tables
                        .pyramid
                        .lookup(group, m, bins.scalar(&part.alpha)),
                };
                out += albedo * l * self.glossy_scale;
            }
        }
        out
    }
}

/// One view-angle bin of a material's response, everything a lit pixel reads of it in one
/// place.
#[derive(Clone, Copy, Debug)]
struct PackedBin {
    /// The diffuse albedo plus the ambient reflectance (both multiply E(n)).
    diffuse: Spectrum,
    /// The glossy part's albedo times the environment's scale (zero without one).
    glossy: Spectrum,
    /// The glossy part's mean direction (toward the mirror side, along the normal).
    direction: (f32, f32),
}

/// A material's response packed per bin, for an untextured material with at most one
/// glossy part, that part read from a baked level.
#[derive(Clone, Debug)]
struct PackedBins {
    /// `groups` blocks of `COS_BINS` bins.
    bins: Vec<PackedBin>,
    level: Option<OctLevel>,
}

impl PackedBins {
    fn of(
        r: &Response,
        levels: &[Option<OctLevel>],
        textured: bool,
        glossy_scale: f32,
    ) -> Option<PackedBins> {
        if textured || r.glossy.len() > 1 || levels.iter().any(Option::is_none) {
            return None;
        }
        let k = split_sum::COS_BINS;
        let part = r.glossy.first();
        let bins = (0..r.groups * k)
            .map(|i| PackedBin {
                diffuse: r.diffuse[i] + r.ambient[i / k],
                glossy: part.map_or(Spectrum::ZERO, |p| p.albedo[i] * glossy_scale),
                direction: part.map_or((0.0, 1.0), |p| p.direction[i % k]),
            })
            .collect();
        Some(PackedBins {
            bins,
            level: levels.first().cloned().flatten(),
        })
    }
}

/// How far, in levels of the pyramid, a glossy part's roughness may stray from its mean
/// over the view angles and still be lit at that mean: [`fixed_roughness`].
pub const FIXED_ROUGHNESS_SPREAD: f32 = 0.75;

/// The one roughness at which a glossy part is lit, when its equivalent roughness hardly
/// changes with the view angle: the mean of the bins' level coordinates sqrt(alpha) (the
/// pyramid's axis), each bin weighted by its cos(theta_o), the share of a sphere's
/// projected area seen at that angle; None (the roughness read per pixel between two
/// levels) when some bin lies more than [`FIXED_ROUGHNESS_SPREAD`] levels from the mean.
pub fn fixed_roughness(part: &GlossyPart) -> Option<f32> {
    let last = (prefilter::LEVELS - 1) as f32;
    let level = |a: f32| a.clamp(0.0, 1.0).sqrt() * last;
    let (mut sum, mut weight) = (0.0, 0.0);
    for (j, a) in part.alpha.iter().enumerate() {
        let w = split_sum::bin_cos(j);
        sum += w * level(*a);
        weight += w;
    }
    let mean = sum / weight;
    let spread = part
        .alpha
        .iter()
        .map(|a| (level(*a) - mean).abs())
        .fold(0.0, f32::max);
    (spread <= FIXED_ROUGHNESS_SPREAD && mean.is_finite()).then(|| {
        let r = mean / last;
        r * r
    })
}

/// The pair of directions at which [`texture_ratio`] compares a point's model with the
/// mean's: seen from the normal with light 37 degrees off it (away from a mirror lobe's
/// peak, so a diffuse colour dominates).
const PROBE_WO: Vec3 = Vec3::Z;
const PROBE_WI: Vec3 = Vec3::new(0.6, 0.0, 0.8);

/// A model's value at the probe pair.
#[inline]
fn ratio_probe(brdf: &dyn Brdf, ctx: &EvalContext) -> Spectrum {
    brdf.eval(PROBE_WO, PROBE_WI, ctx)
}

/// The per-channel ratio of a textured point's model to its material at the textures'
/// means (`f_mean`: the mean's [`ratio_probe`]) at the probe pair; 1 in a channel where the
/// mean reflects nothing.
fn texture_ratio(point: &dyn Brdf, f_mean: Spectrum, ctx: &EvalContext) -> Spectrum {
    let f = ratio_probe(point, ctx);
    let mut r = Spectrum::ONE;
    for ((r, f), m) in r.0.iter_mut().zip(f.0).zip(f_mean.0) {
        if m > 1e-6 {
            *r = (f / m).max(0.0);
        }
    }
    r
}

#[cfg(test)]
mod tests;
