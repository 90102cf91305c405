//! The second factor of the split sum, tabulated from the model itself.
//!
//! Karis (2013) writes the glossy environment integral as a product: the environment
//! averaged over the lobe ([`super::prefilter`]) times the BRDF's directional albedo
//! `A(v) = integral f(v, l) cos(theta_l) dl`, tabulated against (roughness, n . v) for the
//! GGX model with Schlick's Fresnel as a scale and a bias on F0. Lustre's materials are any
//! weighted sum of any models (the renderer sees them only through
//! [`Brdf`]), so instead of one table for one model this module
//! pre-integrates each material's own lobes, once per scene:
//!
//! For each lobe and each of [`COS_BINS`] view angles (cos(theta_o) at bin centres) the
//! lobe is sampled with its own importance sampler on a fixed 16 x 16 stratified grid, and
//! the estimator weights `W = f cos(theta_i) / pdf` give
//!
//! - the directional albedo `A = mean W` in every colour context's lanes (the split sum's
//!   second factor, here exact up to the quadrature for every model, Lustre's microfacet
//!   models with their full Fresnel included);
//! - the lobe's mean direction `m = sum W l / |sum W l|` (the centre of the reflected
//!   light: the mirror direction for a sharp lobe, off-specular toward the horizon for a
//!   rough one at grazing view) and its mean resultant length `R = |sum W l| / sum W`;
//! - the **equivalent roughness**: the GGX alpha whose reflection lobe has the same mean
//!   resultant length ([`super::prefilter::lobe_concentration`]). This is the rule for
//!   every model, microfacet or not: a Phong lobe cos^n, a Blinn lobe, Ward's Gaussian or a
//!   measured table are all lit by the prefiltered level of the GGX lobe that spreads light
//!   as widely as they do. For a GGX microfacet model it returns about the model's own alpha
//!   (tested).
//!
//! A lobe whose flags are DIFFUSE only is lit by the irradiance ([`super::sh`]) times its
//! albedo over pi, which for a Lambertian is exact up to the SH truncation. A lobe with a diffuse and a glossy
//! part in one model (plastic, principled) is split: the diffuse level is pi f at the lower
//! quartile of f over cosine-distributed directions (the part of f that does not depend on
//! direction), the rest is the glossy part with its own moments.
//!
//! Cost per material ([`Quadrature::Full`]): 16 view angles x 256 samples per colour context,
//! plus 256 more in RGB for the lobe's shape in spectral mode (in RGB mode the albedo's own
//! samples give it): 4 096 model samples in RGB mode, 36 864 in spectral mode, and 4 096
//! evaluations for the split. [`Quadrature::Preview`] takes a quarter of each.

use crate::brdf::{Brdf, EvalContext, LobeFlags};
use crate::material::Material;
use crate::math::{Vec2, Vec3};
use crate::spectrum::{luminance, Spectrum};
use std::f32::consts::PI;
use std::sync::OnceLock;

/// View angles tabulated, uniform in cos(theta_o).
pub const COS_BINS: usize = 16;

/// How many samples a response is fitted with, per view angle.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Quadrature {
    /// A 16 x 16 stratified grid: the tables of docs/raster.md's measured bounds.
    #[default]
    Full,
    /// An 8 x 8 grid, a quarter of the samples, for a quick first image (the editor's while a
    /// slider moves, refined with [`Quadrature::Full`] once it stops); the difference
    /// between the two is measured in docs/editor.md.
    Preview,
}

impl Quadrature {
    /// The side of the stratified grid.
    pub fn grid(self) -> u32 {
        match self {
            Quadrature::Full => 16,
            Quadrature::Preview => 8,
        }
    }
}

/// cos(theta_o) at the centre of bin `j`.
pub fn bin_cos(j: usize) -> f32 {
    (j as f32 + 0.5) / COS_BINS as f32
}

/// One glossy part of a material: per view angle, its albedo (per group), equivalent
/// roughness and mean direction `(toward the mirror side, along the normal)`.
#[derive(Clone, Debug)]
pub struct GlossyPart {
    /// `groups` blocks of `COS_BINS` values.
    pub albedo: Vec<Spectrum>,
    pub alpha: [f32; COS_BINS],
    pub direction: [(f32, f32); COS_BINS],
}

/// What a material reflects of an environment, per view angle (see the module page).
#[derive(Clone, Debug)]
pub struct Response {
    pub groups: usize,
    /// `groups` blocks of `COS_BINS` diffuse albedos.
    pub diffuse: Vec<Spectrum>,
    pub glossy: Vec<GlossyPart>,
    /// The classic ambient reflectance per group.
    pub ambient: Vec<Spectrum>,
}

/// A point of a response read at one cos(theta_o): linear interpolation between bins.
#[derive(Clone, Copy, Debug)]
pub struct BinWeight {
    pub lo: usize,
    pub hi: usize,
    pub t: f32,
}

impl BinWeight {
    #[inline]
    pub fn at(cos_o: f32) -> BinWeight {
        let p = (cos_o * COS_BINS as f32 - 0.5).clamp(0.0, (COS_BINS - 1) as f32);
        // p >= 0: truncation is its floor (`floor` is a library call on this target).
        let lo = p as usize;
        BinWeight {
            lo,
            hi: (lo + 1).min(COS_BINS - 1),
            t: p - lo as f32,
        }
    }
    #[inline]
    pub fn spectrum(&self, v: &[Spectrum]) -> Spectrum {
        v[self.lo] * (1.0 - self.t) + v[self.hi] * self.t
    }
    #[inline]
    pub fn scalar(&self, v: &[f32; COS_BINS]) -> f32 {
        v[self.lo] * (1.0 - self.t) + v[self.hi] * self.t
    }
}

impl Response {
    /// The response of a material: its lobes, each weighted.
    pub fn of_material(m: &Material, contexts: &[EvalContext]) -> Response {
        Response::of_material_with(m, contexts, Quadrature::Full)
    }

    /// As [`Response::of_material`], fitted with `quadrature`.
    pub fn of_material_with(
        m: &Material,
        contexts: &[EvalContext],
        quadrature: Quadrature,
    ) -> Response {
        let groups = contexts.len();
        let mut r = Response {
            groups,
            diffuse: vec![Spectrum::ZERO; groups * COS_BINS],
            glossy: Vec::new(),
            ambient: contexts.iter().map(|c| m.ambient(c)).collect(),
        };
        for lobe in &m.lobes {
            r.add_lobe(lobe.brdf.as_ref(), lobe.weight, contexts, quadrature.grid());
        }
        r
    }

    /// The response of a single model.
    pub fn of_brdf(brdf: &dyn Brdf, contexts: &[EvalContext]) -> Response {
        let groups = contexts.len();
        let mut r = Response {
            groups,
            diffuse: vec![Spectrum::ZERO; groups * COS_BINS],
            glossy: Vec::new(),
            ambient: contexts.iter().map(|c| brdf.ambient(c)).collect(),
        };
        r.add_lobe(brdf, 1.0, contexts, Quadrature::Full.grid());
        r
    }

    fn add_lobe(&mut self, brdf: &dyn Brdf, weight: f32, contexts: &[EvalContext], grid: u32) {
        let flags = brdf.lobes();
        let has_glossy = flags.contains(LobeFlags::GLOSSY) || flags.contains(LobeFlags::SPECULAR);
        let has_diffuse = flags.contains(LobeFlags::DIFFUSE);
        let groups = contexts.len();
        let mut part = GlossyPart {
            albedo: vec![Spectrum::ZERO; groups * COS_BINS],
            alpha: [0.0; COS_BINS],
            direction: [(0.0, 1.0); COS_BINS],
        };
        let mut any_glossy = false;
        for j in 0..COS_BINS {
            let c = bin_cos(j);
            let wo = Vec3::new((1.0 - c * c).max(0.0).sqrt(), 0.0, c);
            let split = has_diffuse && has_glossy;
            let fit = fit_lobe(brdf, wo, contexts, grid, split, !has_glossy);
            for g in 0..groups {
                self.diffuse[g * COS_BINS + j] += fit.diffuse[g] * weight;
                part.albedo[g * COS_BINS + j] = fit.glossy[g] * weight;
            }
            part.alpha[j] = fit.alpha;
            part.direction[j] = fit.direction;
            any_glossy |= fit.glossy.iter().any(|s| !s.is_black());
        }
        if any_glossy {
            self.glossy.push(part);
        }
    }
}

struct LobeFit {
    diffuse: Vec<Spectrum>,
    glossy: Vec<Spectrum>,
    alpha: f32,
    direction: (f32, f32),
}

/// Fit one lobe at one view direction (see the module page).
fn fit_lobe(
    brdf: &dyn Brdf,
    wo: Vec3,
    contexts: &[EvalContext],
    side: u32,
    split: bool,
    all_diffuse: bool,
) -> LobeFit {
    let n = side * side;
    let groups = contexts.len();
    let grid = |i: u32| {
        Vec2::new(
            ((i % side) as f32 + 0.5) / side as f32,
            ((i / side) as f32 + 0.5) / side as f32,
        )
    };
    // The direction-independent level of f (mixed lobes only): the lower quartile of
    // luminance(f) over cosine-distributed directions, read in every context there.
    let mut floor_dir = None;
    if split {
        let mut vals: Vec<(f32, Vec3)> = (0..n)
            .map(|i| {
                let wi = crate::sampling::cosine_hemisphere(grid(i));
                (luminance(brdf.eval(wo, wi, &EvalContext::RGB)), wi)
            })
            .collect();
        vals.sort_by(|a, b| a.0.total_cmp(&b.0));
        floor_dir = Some(vals[vals.len() / 4].1);
    }
    let floor: Vec<Spectrum> = contexts
        .iter()
        .map(|ctx| {
            floor_dir.map_or(Spectrum::ZERO, |wi| {
                brdf.eval(wo, wi, ctx).map(|v| v.max(0.0))
            })
        })
        .collect();
    // The lobe's shape is read in RGB whatever the colour mode, so both modes use the same
    // directions and roughness; in RGB mode its samples are the albedo's own.
    let mut sum_w = 0.0f64;
    let mut sum_l = Vec3::ZERO.as_dvec3();
    let mut moments = |wi: Vec3, w: Spectrum| {
        let lw = luminance(w).max(0.0) as f64;
        sum_w += lw;
        sum_l += wi.as_dvec3() * lw;
    };
    let mut albedo = vec![Spectrum::ZERO; groups];
    let mut shape_done = false;
    for (g, ctx) in contexts.iter().enumerate() {
        let shape = !shape_done && *ctx == EvalContext::RGB;
        for i in 0..n {
            if let Some((wi, w)) = weight(brdf, wo, grid(i), ctx, floor[g]) {
                albedo[g] += w;
                if shape {
                    moments(wi, w);
                }
            }
        }
        shape_done |= shape;
        albedo[g] = (albedo[g] / n as f32).map(|v| v.max(0.0));
    }
    if !shape_done {
        let rgb_floor = floor_dir.map_or(Spectrum::ZERO, |wi| {
            brdf.eval(wo, wi, &EvalContext::RGB).map(|v| v.max(0.0))
        });
        for i in 0..n {
            if let Some((wi, w)) = weight(brdf, wo, grid(i), &EvalContext::RGB, rgb_floor) {
                moments(wi, w);
            }
        }
    }
    let diffuse: Vec<Spectrum> = floor.iter().map(|f| *f * PI).collect();
    if all_diffuse {
        return LobeFit {
            diffuse: albedo,
            glossy: vec![Spectrum::ZERO; groups],
            alpha: 1.0,
            direction: (0.0, 1.0),
        };
    }
    let len = sum_l.length();
    let concentration = if sum_w > 0.0 {
        (len / sum_w) as f32
    } else {
        1.0
    };
    let m = if len > 0.0 {
        (sum_l / len).as_vec3()
    } else {
        Vec3::new(-wo.x, 0.0, wo.z)
    };
    // In the plane of incidence (an isotropic lobe is symmetric about it): the component
    // toward the mirror side (-x, since wo leans toward +x) and the normal component.
    let (mt, mn) = (-m.x, m.z);
    let norm = (mt * mt + mn * mn).sqrt().max(1e-12);
    LobeFit {
        diffuse,
        glossy: albedo,
        alpha: equivalent_alpha(concentration),
        direction: (mt / norm, mn / norm),
    }
}

/// One estimator weight (f - floor) cos(theta_i) / pdf of the lobe's own sampler, with the
/// sampled direction; None where the sampler fails or the weight is not finite.
fn weight(
    brdf: &dyn Brdf,
    wo: Vec3,
    u: Vec2,
    ctx: &EvalContext,
    floor: Spectrum,
) -> Option<(Vec3, Spectrum)> {
    let s = brdf.sample(wo, u, ctx)?;
    if !(s.pdf > 0.0) || !(s.wi.z > 0.0) {
        return None;
    }
    let w = (s.f - floor) * (s.wi.z / s.pdf);
    w.is_finite().then_some((s.wi, w))
}

/// The GGX alpha whose reflection lobe has mean resultant length `r` (1 for a mirror);
/// lobes wider than GGX at alpha = 1 get 1.
pub fn equivalent_alpha(r: f32) -> f32 {
    static TABLE: OnceLock<Vec<(f32, f32)>> = OnceLock::new();
    let table = TABLE.get_or_init(|| {
        (0..=64)
            .map(|i| {
                let a = (i as f32 / 64.0).powi(2);
                (a, super::prefilter::lobe_concentration(a))
            })
            .collect()
    });
    if r >= 1.0 {
        return 0.0;
    }
    for w in table.windows(2) {
        let ((a0, c0), (a1, c1)) = (w[0], w[1]);
        if r <= c0 && r >= c1 {
            let t = if c0 > c1 { (c0 - r) / (c0 - c1) } else { 0.0 };
            return a0 + t * (a1 - a0);
        }
    }
    1.0
}
