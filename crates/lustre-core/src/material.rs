//! A material: a weighted sum of reflection-model lobes.
//!
//! `f = sum_i w_i f_i`. Sampling picks a lobe with probability proportional to its weight and
//! returns the mixture's pdf, so a layered look (a diffuse base plus a glossy coat given as two
//! lobes) is sampled without bias. The material is itself a [`Brdf`], so every renderer and
//! every tool treats one model and a mixture the same way.
//!
//! A material may also scatter light *beneath* its surface ([`Subsurface`]): plain data that
//! the core does not interpret. The ray tracer reads it (Jensen et al.'s dipole through
//! Jensen and Buhler's irradiance point cloud, `lustre-trace/src/subsurface.rs`); the lobes
//! are then the surface's own reflection on top of the medium.

use crate::brdf::{Brdf, BrdfSample, EvalContext, LobeFlags};
use crate::lanes::{M8, S8, V8};
use crate::math::{Vec2, Vec3};
use crate::spectrum::Spectrum;
use std::sync::Arc;

#[derive(Clone, Debug)]
pub struct Lobe {
    pub weight: f32,
    pub brdf: Arc<dyn Brdf>,
    /// The scene key of the model, for messages and listings.
    pub model: String,
}

#[derive(Clone, Debug)]
pub struct Material {
    pub name: String,
    pub lobes: Vec<Lobe>,
    /// Light transport beneath the surface, if the material has any (`None` for an opaque
    /// BRDF-only material).
    pub subsurface: Option<Subsurface>,
    /// Parameters driven by textures (`crate::texture::material`), applied per shading
    /// point by [`Material::at_point`]; `None` for a uniform material.
    pub textures: Option<Arc<crate::texture::material::MaterialTextures>>,
    /// A normal or bump map (`crate::texture::relief`), applied by the renderers to the
    /// shading frame; `None` for a surface shaded with its mesh's own normals.
    pub relief: Option<Arc<crate::texture::relief::Relief>>,
}

/// A homogeneous, highly scattering medium under the surface, described by the reduced
/// coefficients of Jensen, Marschner, Levoy and Hanrahan (SIGGRAPH 2001), per RGB channel.
///
/// Coefficients are in mm^-1 as in the paper's table; `mm_per_unit` says how many
/// millimetres one scene unit is, so the same marble looks like marble in a scene modelled in
/// centimetres (10) or metres (1000). The renderer-side settings (`points`,
/// `max_solid_angle`) control Jensen and Buhler's (2002) hierarchical point cloud.
#[derive(Clone, Debug, PartialEq)]
pub struct Subsurface {
    /// The measured material it came from (`"marble"`, `"skin1"`...) or `"custom"`.
    pub preset: String,
    /// Reduced scattering coefficient sigma_s' = sigma_s (1 - g), mm^-1, R G B.
    pub sigma_s_prime: [f32; 3],
    /// Absorption coefficient sigma_a, mm^-1, R G B.
    pub sigma_a: [f32; 3],
    /// Relative index of refraction of the medium.
    pub eta: f32,
    /// Millimetres per scene unit (> 0).
    pub mm_per_unit: f32,
    /// Irradiance samples per object; 0 lets the renderer choose from the area and the
    /// mean free path.
    pub points: u32,
    /// Jensen and Buhler's error criterion: a cluster of samples is used whole when its area
    /// over the squared distance is below this (sr).
    pub max_solid_angle: f32,
}

impl Material {
    pub fn single(name: &str, model: &str, brdf: Arc<dyn Brdf>) -> Material {
        Material {
            name: name.to_string(),
            lobes: vec![Lobe {
                weight: 1.0,
                brdf,
                model: model.to_string(),
            }],
            subsurface: None,
            textures: None,
            relief: None,
        }
    }

    fn total_weight(&self) -> f32 {
        self.lobes.iter().map(|l| l.weight).sum()
    }

    /// The lobe that a uniform number `x` in [0, 1) chooses, each with probability its weight
    /// over `total` (the sum of the weights), and `x` stretched back to [0, 1) within the
    /// chosen lobe's share, for the lobe's own sampler.
    fn choose_lobe(&self, x: f32, total: f32) -> (&Lobe, f32) {
        let mut target = x * total;
        let mut chosen = self.lobes.len() - 1;
        for (i, l) in self.lobes.iter().enumerate() {
            if target < l.weight {
                chosen = i;
                break;
            }
            target -= l.weight;
        }
        let lobe = &self.lobes[chosen];
        (lobe, (target / lobe.weight).clamp(0.0, 0.999_999_94))
    }

    /// The lobes' values over the lanes weighted and summed, `lobe_lanes(i, lobe)` giving
    /// lobe i's: the one sum behind `eval_lanes` and a lane plan's textured evaluation
    /// ([`crate::texture::lane_material::LanePlan`]), in `eval`'s order (a single lobe scaled alone).
    #[inline(always)]
    pub fn sum_lobes_lanes(&self, mut lobe_lanes: impl FnMut(usize, &Lobe) -> S8) -> S8 {
        if let [one] = self.lobes.as_slice() {
            return lobe_lanes(0, one).scale(one.weight);
        }
        let mut f = S8::ZERO;
        for (i, l) in self.lobes.iter().enumerate() {
            f = f.add(&lobe_lanes(i, l).scale(l.weight));
        }
        f
    }

    /// True when some lobe passes light through the surface ([`crate::bsdf`]).
    pub fn transmits(&self) -> bool {
        self.lobes
            .iter()
            .any(|l| l.brdf.lobes().contains(LobeFlags::TRANSMISSION))
    }

    /// True when every lobe is a Dirac delta: point lights cannot light it at all.
    pub fn is_purely_specular(&self) -> bool {
        !self.lobes.is_empty()
            && self
                .lobes
                .iter()
                .all(|l| l.brdf.lobes().contains(LobeFlags::SPECULAR) && !has_non_delta(l))
    }
}

fn has_non_delta(l: &Lobe) -> bool {
    let f = l.brdf.lobes();
    f.contains(LobeFlags::DIFFUSE) || f.contains(LobeFlags::GLOSSY)
}

impl Brdf for Material {
    fn eval(&self, wo: Vec3, wi: Vec3, ctx: &EvalContext) -> Spectrum {
        if let [one] = self.lobes.as_slice() {
            return one.brdf.eval(wo, wi, ctx) * one.weight;
        }
        let mut f = Spectrum::ZERO;
        for l in &self.lobes {
            f += l.brdf.eval(wo, wi, ctx) * l.weight;
        }
        f
    }

    /// `eval`'s sum over the lobes, each lobe's model evaluated over the lanes.
    fn eval_lanes(&self, wo: &V8, wi: &V8, active: M8, ctx: &EvalContext) -> S8 {
        self.sum_lobes_lanes(|_, l| l.brdf.eval_lanes(wo, wi, active, ctx))
    }

    fn sample(&self, wo: Vec3, u: Vec2, ctx: &EvalContext) -> Option<BrdfSample> {
        let total = self.total_weight();
        if !(total > 0.0) {
            return None;
        }
        let (lobe, ux) = self.choose_lobe(u.x, total);
        let s = lobe.brdf.sample(wo, Vec2::new(ux, u.y), ctx)?;
        let p_choice = lobe.weight / total;
        if s.is_delta {
            return Some(BrdfSample {
                f: s.f * lobe.weight,
                pdf: s.pdf * p_choice,
                ..s
            });
        }
        if let [one] = self.lobes.as_slice() {
            // One lobe: a non-delta sample already carries the model's own eval and pdf at
            // wi (every model's sample ends in `BrdfSample::at`), so the mixture's values are
            // computed from them as `eval` and `pdf` below would (the same bits) instead of
            // calling the model twice more (3.5 % of the instructions of a Cornell box
            // `direct` frame). Tested bit for bit on every model in lustre-models.
            return Some(BrdfSample {
                wi: s.wi,
                f: s.f * one.weight,
                pdf: one.weight * s.pdf / total,
                is_delta: false,
            });
        }
        Some(BrdfSample {
            wi: s.wi,
            f: self.eval(wo, s.wi, ctx),
            pdf: self.pdf(wo, s.wi, ctx),
            is_delta: false,
        })
    }

    fn pdf(&self, wo: Vec3, wi: Vec3, ctx: &EvalContext) -> f32 {
        let total = self.total_weight();
        if !(total > 0.0) {
            return 0.0;
        }
        self.lobes
            .iter()
            .map(|l| l.weight * l.brdf.pdf(wo, wi, ctx))
            .sum::<f32>()
            / total
    }

    fn sample_bsdf(
        &self,
        wo: Vec3,
        uc: f32,
        u: Vec2,
        ctx: &EvalContext,
    ) -> Option<crate::bsdf::BsdfSample> {
        let total = self.total_weight();
        if !(total > 0.0) {
            return None;
        }
        // uc, stretched back, is left for the lobe's own choice between reflection and
        // refraction.
        let (lobe, uc) = self.choose_lobe(uc, total);
        let s = lobe.brdf.sample_bsdf(wo, uc, u, ctx)?;
        if s.is_delta {
            return Some(crate::bsdf::BsdfSample {
                f: s.f * lobe.weight,
                pdf: s.pdf * lobe.weight / total,
                ..s
            });
        }
        Some(crate::bsdf::BsdfSample {
            f: self.eval(wo, s.wi, ctx),
            pdf: self.pdf(wo, s.wi, ctx),
            ..s
        })
    }

    fn interior(&self, ctx: &EvalContext) -> Option<Spectrum> {
        self.lobes.iter().find_map(|l| l.brdf.interior(ctx))
    }

    fn dispersive(&self, ctx: &EvalContext) -> bool {
        self.lobes.iter().any(|l| l.brdf.dispersive(ctx))
    }

    fn lobes(&self) -> LobeFlags {
        self.lobes
            .iter()
            .fold(LobeFlags::default(), |acc, l| acc | l.brdf.lobes())
    }

    fn albedo(&self, wo: Vec3, ctx: &EvalContext) -> Spectrum {
        let mut a = Spectrum::ZERO;
        for l in &self.lobes {
            a += l.brdf.albedo(wo, ctx) * l.weight;
        }
        a
    }

    fn ambient(&self, ctx: &EvalContext) -> Spectrum {
        let mut a = Spectrum::ZERO;
        for l in &self.lobes {
            a += l.brdf.ambient(ctx) * l.weight;
        }
        a
    }
}
