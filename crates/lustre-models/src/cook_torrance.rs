//! # Cook-Torrance — a microfacet highlight with a Fresnel colour
//!
//! The surface is a field of V-shaped mirror facets whose slopes follow a distribution D.
//! The highlight is as wide as the facets are rough, is dimmed where facets shadow and mask
//! each other (G), and takes the colour the Fresnel term F gives it: a metal's own colour
//! head-on, shifting toward the light's colour at grazing angles. It was the first model to
//! make metals look like metals rather than plastic.
//!
//! **Reference.** R. L. Cook and K. E. Torrance, "A Reflectance Model for Computer Graphics",
//! *ACM Transactions on Graphics* 1(1), 7-24, 1982. Equations as implemented (numbered for
//! this page; the paper's terms named):
//!
//! 1. R = s R_s + d R_d, s + d = 1 (the paper's bidirectional reflectance); here
//!    f_r = kd C / pi + ks R_s with R_d = C/pi Lambertian.
//! 2. R_s = F D G / (4 (N.L)(N.V)) — the modern normalisation (Walter et al. 2007, Eq. 20;
//!    microfacet Eq. M1), with D normalised so that int D cos = 1.
//! 3. With `paper_normalization = true`: R_s = F D G / (pi (N.L)(N.V)), the paper's
//!    denominator. **pi vs 4:** the 4 is the Jacobian of the half-vector map (microfacet
//!    Eq. M3); the paper's pi goes with its own scaling of D (their Beckmann D carries no
//!    1/pi). Applied to a normalised D, the paper's form is 4/pi = 1.27 times brighter, so
//!    its albedo can exceed 1 (measured in docs/models.md).
//! 4. D: Beckmann (the paper's choice), GGX or the Gaussian in the slope angle (microfacet
//!    module); alpha is the RMS slope m of the paper.
//! 5. G = min{1, 2(N.H)(N.V)/(V.H), 2(N.H)(N.L)/(V.H)} (the paper's geometrical attenuation
//!    factor, microfacet Eq. M4), or Smith's.
//! 6. F: Cook and Torrance's method, n = (1 + sqrt F0)/(1 - sqrt F0) then the dielectric
//!    formula, per lane (`cook`) or with their colour shift toward the light's colour
//!    (`cook_shift`); or Schlick, exact dielectric, exact conductor (fresnel module).
//!
//! **Parameters.** Declared once, as the `Param` handles before `PARAMS` in this file;
//! `lustre models cook_torrance` and docs/models.md list them with their defaults, ranges and
//! the choices they depend on.
//!
//! **Deviations.** The paper integrates R over the light's solid angle and adds an ambient
//! term; Lustre's point lights make the first unnecessary and the ambient term belongs to the
//! classic convention. The paper's F uses measured spectra; RGB lanes here (see fresnel).
//!
//! ```toml
//! [[material]]
//! name = "copper_like"
//! model = "cook_torrance"
//! f0 = [0.95, 0.64, 0.54]
//! alpha = 0.2
//! fresnel = "cook_shift"
//! ```

use crate::common::{self, splat};
use crate::fresnel::Fresnel;
#[cfg(test)]
use crate::microfacet::DISTRIBUTIONS;
use crate::microfacet::{self, d3, Beckmann, Ggx, MicrofacetLobe, Ndf, Shadowing};
use crate::params::{Roughness, FRESNEL};
use lustre_core::brdf::{
    Brdf, BrdfSample, Built, EvalContext, LaneValues, LobeFlags, ModelInfo, ParamError, ParamInfo,
    ParamSet, ParamValue,
};
use lustre_core::lanes::{M8, S8, V8};
use lustre_core::math::{Vec2, Vec3};
use lustre_core::schema::{Colour, Flag, Float, Param};
use lustre_core::spectrum::{Color, FittedRgb, Rgb, Spectrum};
use std::f64::consts::PI;

#[derive(Clone, Debug)]
pub struct CookTorrance {
    pub color: Color,
    pub kd: f32,
    pub ks: f32,
    pub lobe: MicrofacetLobe,
    pub fresnel: Fresnel,
    pub paper_normalization: bool,
    /// What the lobe was made from, so that a textured roughness replaces it without a
    /// rebuild: `alpha`, `alpha_x`, `alpha_y` as given and the distribution's name.
    roughness: RoughnessInputs,
}

#[derive(Clone, Copy, Debug)]
struct RoughnessInputs {
    alpha: f64,
    alpha_x: f64,
    alpha_y: f64,
    distribution: &'static str,
}

impl RoughnessInputs {
    /// [`Roughness::alphas`]'s rule: a non-zero `alpha_x` or `alpha_y` overrides `alpha`.
    fn alphas(&self) -> (f64, f64) {
        let pick = |a: f64| if a > 0.0 { a } else { self.alpha };
        (pick(self.alpha_x), pick(self.alpha_y))
    }
}

/// The slots of [`Brdf::param_slot`]: the parameters a texture may drive that map to one
/// field (Fresnel's inputs rebuild the model).
const SLOT_COLOR: u32 = 0;
const SLOT_KD: u32 = 1;
const SLOT_KS: u32 = 2;
const SLOT_ALPHA: u32 = 3;
const SLOT_ALPHA_X: u32 = 4;
const SLOT_ALPHA_Y: u32 = 5;

impl CookTorrance {
    fn specular_probability(&self) -> f32 {
        let ws = self.ks;
        let wd = self.kd * common::mean(self.color.reflectance_rgb());
        if ws + wd > 0.0 {
            ws / (ws + wd)
        } else {
            0.0
        }
    }

    /// Eq. (2) or (3) without F and ks, and the half vector, for the distribution `ndf`.
    #[inline]
    fn specular<N: Ndf + ?Sized>(&self, ndf: &N, wo: Vec3, wi: Vec3) -> Option<(f64, glam::DVec3)> {
        let (dg, m) = microfacet::lobe_eval(ndf, self.lobe.shadowing, d3(wo), d3(wi))?;
        let scale = if self.paper_normalization {
            4.0 / PI // Eq. (3): 1/(pi cos cos) = (4/pi) * 1/(4 cos cos)
        } else {
            1.0 // Eq. (2)
        };
        Some((dg * scale, m))
    }

    /// [`Brdf::eval`] with these values of the textureable parameters (the model's own,
    /// or a textured point's): `eval` itself, and each lane of `eval_lanes_with`.
    #[inline]
    fn eval_at<N: Ndf + ?Sized>(
        &self,
        at: Textureable<'_, N>,
        wo: Vec3,
        wi: Vec3,
        ctx: &EvalContext,
    ) -> Spectrum {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return Spectrum::ZERO;
        }
        let diffuse = ctx.reflectance(at.color) * (at.kd / std::f32::consts::PI); // Eq. (1)
        let Some((dg, m)) = self.specular(at.ndf, wo, wi) else {
            return diffuse;
        };
        let f = self.fresnel.eval(d3(wo).dot(m), ctx); // Eq. (6)
        diffuse + f * splat(dg * at.ks as f64) // Eq. (1)
    }

    /// Lane `l` of [`Brdf::eval_lanes_with`]: the model's fields with `values`' slots set
    /// as `set_slot` sets them, and a distribution of the model's kind on the stack where a
    /// roughness is among them.
    fn eval_lane_with(
        &self,
        l: usize,
        values: &[LaneValues],
        wo: Vec3,
        wi: Vec3,
        ctx: &EvalContext,
    ) -> Spectrum {
        let mut color = None;
        let (mut kd, mut ks) = (self.kd, self.ks);
        let mut roughness = self.roughness;
        let mut rough = false;
        for v in values {
            let x = v.lanes[l];
            match v.slot {
                SLOT_COLOR => {
                    color = Some(Color::Rgb(FittedRgb::rgb_mode(Rgb(x.map(|c| c as f32)))))
                }
                SLOT_KD => kd = x[0] as f32,
                SLOT_KS => ks = x[0] as f32,
                SLOT_ALPHA => (roughness.alpha, rough) = (x[0], true),
                SLOT_ALPHA_X => (roughness.alpha_x, rough) = (x[0], true),
                SLOT_ALPHA_Y => (roughness.alpha_y, rough) = (x[0], true),
                // Refused by `takes_lane_values`.
                _ => {}
            }
        }
        let color = color.as_ref().unwrap_or(&self.color);
        if !rough {
            let at = Textureable {
                color,
                kd,
                ks,
                ndf: &*self.lobe.ndf,
            };
            return self.eval_at(at, wo, wi, ctx);
        }
        // The distribution `set_slot` gives: `set_alphas` of the model's, which is
        // `microfacet::distribution` of its kind.
        let (ax, ay) = roughness.alphas();
        match roughness.distribution {
            "beckmann" => {
                let ndf = &Beckmann::new(ax, ay);
                self.eval_at(Textureable { color, kd, ks, ndf }, wo, wi, ctx)
            }
            _ => {
                let ndf = &Ggx::new(ax, ay);
                self.eval_at(Textureable { color, kd, ks, ndf }, wo, wi, ctx)
            }
        }
    }
}

/// The values of Cook-Torrance's textureable parameters that one evaluation reads.
struct Textureable<'a, N: ?Sized> {
    color: &'a Color,
    kd: f32,
    ks: f32,
    ndf: &'a N,
}

impl Brdf for CookTorrance {
    fn eval(&self, wo: Vec3, wi: Vec3, ctx: &EvalContext) -> Spectrum {
        let at = Textureable {
            color: &self.color,
            kd: self.kd,
            ks: self.ks,
            ndf: &*self.lobe.ndf,
        };
        self.eval_at(at, wo, wi, ctx)
    }

    /// Every slot but a roughness of the Gaussian distribution (whose making tabulates its
    /// projected areas and sampler: the point's model is made instead). `ambient` is the
    /// trait's zero whatever the values.
    fn takes_lane_values(&self, slots: &[u32]) -> bool {
        slots.iter().all(|&s| match s {
            SLOT_COLOR | SLOT_KD | SLOT_KS => true,
            SLOT_ALPHA | SLOT_ALPHA_X | SLOT_ALPHA_Y => {
                matches!(self.roughness.distribution, "beckmann" | "ggx")
            }
            _ => false,
        })
    }

    fn eval_lanes_with(
        &self,
        wo: &V8,
        wi: &V8,
        active: M8,
        values: &[LaneValues],
        ctx: &EvalContext,
    ) -> S8 {
        let mut f = S8::ZERO;
        for l in active.lanes() {
            f.set(l, self.eval_lane_with(l, values, wo.get(l), wi.get(l), ctx));
        }
        f
    }

    fn sample(&self, wo: Vec3, u: Vec2, ctx: &EvalContext) -> Option<BrdfSample> {
        let p = self.specular_probability();
        common::sample_lobe_or_cosine(self, &self.lobe, wo, u, p, ctx)
    }

    fn pdf(&self, wo: Vec3, wi: Vec3, _ctx: &EvalContext) -> f32 {
        common::lobe_or_cosine_pdf(&self.lobe, wo, wi, self.specular_probability())
    }

    fn param_slot(&self, name: &str) -> Option<u32> {
        let slots = [
            (COLOR.info.name, SLOT_COLOR),
            (KD.info.name, SLOT_KD),
            (KS.info.name, SLOT_KS),
            (ROUGHNESS.alpha.info.name, SLOT_ALPHA),
            (ROUGHNESS.alpha_x.info.name, SLOT_ALPHA_X),
            (ROUGHNESS.alpha_y.info.name, SLOT_ALPHA_Y),
        ];
        slots.iter().find(|(n, _)| *n == name).map(|&(_, s)| s)
    }

    /// The fields `build` reads these parameters into, set the way it sets them.
    fn set_slot(&mut self, slot: u32, value: &ParamValue) -> bool {
        match (slot, value) {
            (SLOT_COLOR, ParamValue::Color(c)) => {
                self.color = Color::from(Rgb(c.map(|x| x as f32)));
            }
            (SLOT_COLOR, ParamValue::Fitted(f)) => self.color = Color::Rgb(*f),
            (SLOT_COLOR, ParamValue::Texel(t)) => self.color = Color::Texel(t.clone()),
            (SLOT_KD, ParamValue::Float(v)) => self.kd = *v as f32,
            (SLOT_KS, ParamValue::Float(v)) => self.ks = *v as f32,
            (SLOT_ALPHA | SLOT_ALPHA_X | SLOT_ALPHA_Y, ParamValue::Float(v)) => {
                let r = &mut self.roughness;
                match slot {
                    SLOT_ALPHA => r.alpha = *v,
                    SLOT_ALPHA_X => r.alpha_x = *v,
                    _ => r.alpha_y = *v,
                }
                let (ax, ay) = r.alphas();
                // The distribution is of the model's kind: set in place where this model
                // alone holds it, else made anew.
                let in_place = std::sync::Arc::get_mut(&mut self.lobe.ndf)
                    .is_some_and(|n| n.set_alphas(ax, ay));
                if !in_place {
                    let ndf = microfacet::distribution(r.distribution, ax, ay);
                    self.lobe = MicrofacetLobe::new(ndf, self.lobe.shadowing);
                }
            }
            _ => return false,
        }
        true
    }

    fn lobes(&self) -> LobeFlags {
        let mut f = LobeFlags::GLOSSY;
        if self.kd > 0.0 {
            f = f | LobeFlags::DIFFUSE;
        }
        let (ax, ay) = self.lobe.ndf.alpha();
        if ax != ay {
            f = f | LobeFlags::ANISOTROPIC;
        }
        if self.paper_normalization || self.lobe.shadowing == Shadowing::None {
            f = f | LobeFlags::NOT_ENERGY_CONSERVING;
        }
        f
    }
}

const COLOR: Param<Colour> = Param::colour(
    "color",
    0.0,
    1.0,
    [0.5, 0.5, 0.5],
    "diffuse colour C (R_d = C / pi)",
);
const KD: Param<Float> = Param::float(
    "kd",
    0.0,
    1.0,
    0.0,
    "diffuse weight d (the paper's s + d = 1)",
);
const KS: Param<Float> = Param::float("ks", 0.0, 1.0, 1.0, "specular weight s");
const ROUGHNESS: Roughness = Roughness::new(0.3, 0.001, "beckmann", "vcavity");
const PAPER_NORMALIZATION: Param<Flag> = Param::flag(
    "paper_normalization",
    false,
    "use the paper's pi in the denominator instead of the modern 4 (4/pi brighter)",
);

const R: [ParamInfo; 5] = ROUGHNESS.infos();
const F: [ParamInfo; 5] = FRESNEL.infos();
static PARAMS: &[ParamInfo] = &[
    COLOR.info,
    KD.info,
    KS.info,
    R[0],
    R[1],
    R[2],
    R[3],
    R[4],
    F[0],
    F[1],
    F[2],
    F[3],
    F[4],
    PAPER_NORMALIZATION.info,
];

fn build(p: &ParamSet) -> Result<Built, ParamError> {
    let roughness = RoughnessInputs {
        alpha: ROUGHNESS.alpha.read(p),
        alpha_x: ROUGHNESS.alpha_x.read(p),
        alpha_y: ROUGHNESS.alpha_y.read(p),
        distribution: ROUGHNESS.distribution.read(p),
    };
    let (ax, ay) = roughness.alphas();
    let m = CookTorrance {
        color: COLOR.read(p),
        kd: KD.f32(p),
        ks: KS.f32(p),
        lobe: ROUGHNESS.lobe(p, ax, ay),
        fresnel: FRESNEL.read(p),
        paper_normalization: PAPER_NORMALIZATION.read(p),
        roughness,
    };
    let sum = m.kd + m.ks;
    let paper = m.paper_normalization;
    let mut built = Built::new(m);
    if sum > 1.0 + 1e-6 {
        built = built.warn(format!(
            "kd + ks = {sum:.4} exceeds 1: this material reflects more light than it \
             receives (the paper has s + d = 1)"
        ));
    }
    if paper {
        built = built.warn(
            "paper_normalization: the paper's pi with a normalised D is 4/pi brighter than \
             the microfacet derivation; the albedo can exceed 1",
        );
    }
    Ok(built)
}

pub static INFO: ModelInfo = ModelInfo {
    key: "cook_torrance",
    title: "Cook-Torrance microfacet model",
    citation: "R. L. Cook and K. E. Torrance, A Reflectance Model for Computer Graphics, ACM \
               Transactions on Graphics 1(1):7-24, 1982; modern normalisation: B. Walter, S. R. \
               Marschner, H. Li, K. E. Torrance, Microfacet Models for Refraction through Rough \
               Surfaces, EGSR 2007",
    summary: "Microfacet highlight F D G / (4 cos cos) plus Lambert; metals keep their colour.",
    params: PARAMS,
    build,
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::conformance::{self, Expect};
    use crate::fresnel;
    use lustre_core::brdf::{ParamKind, ParamValue};
    use lustre_core::spectrum::Rgb;

    fn model(dist: &str, shadow: &str, fresnel: &str, alpha: (f64, f64), paper: bool) -> Built {
        let p = ParamSet::new()
            .with("distribution", ParamValue::Text(dist.into()))
            .with("shadowing", ParamValue::Text(shadow.into()))
            .with("fresnel", ParamValue::Text(fresnel.into()))
            .with("alpha_x", ParamValue::Float(alpha.0))
            .with("alpha_y", ParamValue::Float(alpha.1))
            .with("kd", ParamValue::Float(0.3))
            .with("ks", ParamValue::Float(0.7))
            .with("color", ParamValue::Color([0.6, 0.3, 0.1]))
            .with("f0", ParamValue::Color([0.95, 0.64, 0.54]))
            .with("paper_normalization", ParamValue::Bool(paper));
        INFO.instantiate(&p).unwrap()
    }

    #[test]
    fn conformance_over_distributions_shadowing_and_roughness() {
        for dist in DISTRIBUTIONS {
            for (shadow, alpha) in [
                ("smith", (0.05, 0.05)),
                ("vcavity", (0.4, 0.4)),
                ("smith", (0.2, 0.6)),
                ("vcavity", (0.9, 0.9)),
            ] {
                let b = model(dist, shadow, "cook", alpha, false);
                conformance::check(b.brdf.as_ref(), &Expect::reciprocal_conserving());
            }
        }
    }

    #[test]
    fn conformance_fresnel_variants() {
        for fresnel in fresnel::NAMES {
            let b = model("ggx", "smith_separable", fresnel, (0.3, 0.3), false);
            conformance::check(b.brdf.as_ref(), &Expect::reciprocal_conserving());
        }
    }

    #[test]
    fn paper_normalization_is_four_over_pi_brighter() {
        let (a, b) = (
            model("beckmann", "vcavity", "cook", (0.3, 0.3), false),
            model("beckmann", "vcavity", "cook", (0.3, 0.3), true),
        );
        assert!(b.brdf.lobes().contains(LobeFlags::NOT_ENERGY_CONSERVING));
        assert_eq!(b.warnings.len(), 1);
        let ctx = EvalContext::RGB;
        let wo = Vec3::new(0.3, 0.0, 0.95).normalize();
        let wi = Vec3::new(-0.2, 0.1, 0.97).normalize();
        let diffuse = Rgb([0.6, 0.3, 0.1]).to_spectrum() * (0.3 / std::f32::consts::PI);
        let sa = a.brdf.eval(wo, wi, &ctx) - diffuse;
        let sb = b.brdf.eval(wo, wi, &ctx) - diffuse;
        for c in 0..3 {
            assert!((sb[c] / sa[c] - 4.0 / std::f32::consts::PI).abs() < 1e-4);
        }
        let label = "cook_torrance paper_normalization";
        conformance::check_printing(b.brdf.as_ref(), &Expect::reciprocal_unbounded(), label);
    }

    #[test]
    fn a_slot_set_in_place_gives_the_model_build_gives() {
        // Each slot in turn, from the model of the values so far: the model set in place
        // and the model built from the same parameters print and evaluate the same.
        let mut set = ParamSet::new()
            .with("distribution", ParamValue::Text("ggx".into()))
            .with("alpha_y", ParamValue::Float(0.4))
            .with("kd", ParamValue::Float(0.2));
        let steps = [
            ("color", ParamValue::Color([0.1, 0.7, 0.3])),
            ("kd", ParamValue::Float(0.45)),
            ("ks", ParamValue::Float(0.25)),
            ("alpha", ParamValue::Float(0.6)),
            ("alpha_x", ParamValue::Float(0.15)),
            ("alpha_y", ParamValue::Float(0.0)),
            // A textured colour in spectral mode: the texel's spectrum travels with it.
            (
                "color",
                ParamValue::Texel(std::sync::Arc::new(lustre_core::color::texel::TexelColor {
                    rgb: [0.3, 0.6, 0.2],
                    spectrum: lustre_core::color::texel::SpectralBlend::single(
                        lustre_core::color::texel::TexelCoeffs::of_rgb([0.3, 0.6, 0.2]),
                    )
                    .into(),
                })),
            ),
        ];
        let ctx = EvalContext::RGB;
        let wo = Vec3::new(0.5, 0.1, 0.8).normalize();
        let wi = Vec3::new(-0.3, -0.2, 0.9).normalize();
        for (name, value) in steps {
            let mut model = (INFO.build)(&set).unwrap().brdf;
            let slot = model.param_slot(name).unwrap();
            let only = std::sync::Arc::get_mut(&mut model).unwrap();
            assert!(only.set_slot(slot, &value), "{name}");
            set.set(name, value);
            let built = (INFO.build)(&set).unwrap().brdf;
            assert_eq!(format!("{model:?}"), format!("{built:?}"), "{name}");
            let (a, b) = (model.eval(wo, wi, &ctx), built.eval(wo, wi, &ctx));
            assert_eq!(format!("{a:?}"), format!("{b:?}"), "{name}");
        }
        // Fresnel's inputs rebuild the model; a slot refuses a value of the wrong kind.
        let mut model = (INFO.build)(&set).unwrap().brdf;
        assert_eq!(model.param_slot("f0"), None);
        let slot = model.param_slot("kd").unwrap();
        let only = std::sync::Arc::get_mut(&mut model).unwrap();
        assert!(!only.set_slot(slot, &ParamValue::Bool(true)));
    }

    #[test]
    fn a_textured_point_is_the_model_built_from_its_values() {
        // A checker colour, a roughness image that differs at every texel and a grid
        // specular weight, looked up along a path of points (each point's material dropped
        // before the next, so that the slots are set in place): every point's model prints
        // and evaluates as the model `build` makes from that point's values.
        use lustre_core::material::Material;
        use lustre_core::texture::material::{MaterialTextures, TexturedLobe, TexturedParam};
        use lustre_core::texture::mip::MipMap;
        use lustre_core::texture::{Filter, ImageTexture, TexPoint, Texture, UvTransform, Wrap};
        use std::sync::Arc;
        let base = ParamSet::new()
            .with("kd", ParamValue::Float(0.5))
            .with("distribution", ParamValue::Text("ggx".into()));
        let texels = (0..64)
            .map(|i| [0.1 + 0.6 * i as f32 / 63.0 + 0.01 * (i % 5) as f32; 3])
            .collect();
        let uv = |scale: f32| UvTransform {
            scale: lustre_core::math::Vec2::splat(scale),
            ..UvTransform::default()
        };
        let k = |c: f64| Box::new(Texture::constant([c, 0.5 * c, 0.25]));
        let params = vec![
            TexturedParam {
                name: "color".into(),
                kind: COLOR.info.kind,
                texture: Texture::Checker {
                    a: k(0.8),
                    b: k(0.2),
                    transform: uv(4.0),
                    filter: Filter::Trilinear,
                },
            },
            TexturedParam {
                name: "alpha".into(),
                kind: ROUGHNESS.alpha.info.kind,
                texture: Texture::Image(ImageTexture {
                    map: Arc::new(MipMap::build(8, 8, texels)),
                    wrap: Wrap::Repeat,
                    filter: Filter::Trilinear,
                    transform: uv(2.0),
                    source: "ramp".into(),
                }),
            },
            TexturedParam {
                name: "ks".into(),
                kind: KS.info.kind,
                texture: Texture::Grid {
                    line: Box::new(Texture::constant([0.2; 3])),
                    fill: Box::new(Texture::constant([0.5; 3])),
                    width: 0.05,
                    transform: uv(8.0),
                    filter: Filter::Trilinear,
                },
            },
        ];
        let mut material = Material::single("m", "cook_torrance", build(&base).unwrap().brdf);
        let textures = Arc::new(MaterialTextures {
            lobes: vec![TexturedLobe {
                lobe: 0,
                build,
                base: base.clone(),
                params: params.clone(),
            }],
        });
        material.textures = Some(textures);
        let ctx = EvalContext::RGB;
        let wo = Vec3::new(0.5, 0.1, 0.8).normalize();
        let wi = Vec3::new(-0.3, -0.2, 0.9).normalize();
        for i in 0..400 {
            let p = TexPoint {
                uv: lustre_core::math::Vec2::new(i as f32 * 0.0037, 0.3 + i as f32 * 0.0011),
                duv_dx: lustre_core::math::Vec2::new(0.002 * (i % 7) as f32, 0.0),
                duv_dy: lustre_core::math::Vec2::new(0.0, 0.003),
            };
            let mut set = base.clone();
            for tp in &params {
                let v = tp.texture.eval(&p);
                let value = match tp.kind {
                    ParamKind::Color { .. } => ParamValue::Color(v),
                    _ => ParamValue::Float(v[0]),
                };
                set.set(&tp.name, value);
            }
            let expect = build(&set).unwrap().brdf;
            let got = material.at_point(&p);
            let model = &got.lobes[0].brdf;
            assert_eq!(format!("{model:?}"), format!("{expect:?}"), "point {i}");
            let (a, b) = (model.eval(wo, wi, &ctx), expect.eval(wo, wi, &ctx));
            assert_eq!(format!("{a:?}"), format!("{b:?}"), "point {i}");
        }
    }

    /// Lanes with values of their own for every textureable slot (colour, kd, ks and the
    /// three roughness inputs) have the bits of the model `set_slot` makes from them, over
    /// both distributions that take them, each shadowing, isotropic and anisotropic bases,
    /// Fresnel forms and the paper's normalisation; the Gaussian's roughness is refused.
    #[test]
    fn lane_values_give_the_set_slot_models_bits() {
        use crate::lane_conformance::{check_values, LaneParam};
        let mut rng = lustre_core::sampling::Rng::new(19, 3);
        let p = |name, colour, range| LaneParam {
            name,
            colour,
            range,
        };
        let all = [
            p("color", true, (0.0, 1.0)),
            p("kd", false, (0.0, 0.6)),
            p("ks", false, (0.0, 1.0)),
            p("alpha", false, (0.0, 1.0)),
            p("alpha_x", false, (0.0, 0.8)),
            p("alpha_y", false, (0.0, 0.8)),
        ];
        let some = [p("alpha", false, (0.001, 1.0)), p("ks", false, (0.0, 1.0))];
        let colour_only = [p("color", true, (0.0, 1.0))];
        for dist in ["beckmann", "ggx"] {
            for shadow in crate::microfacet::SHADOWINGS {
                for (fresnel, paper) in [("cook", false), ("schlick", true), ("conductor", false)] {
                    let base = ParamSet::new()
                        .with("distribution", ParamValue::Text(dist.into()))
                        .with("shadowing", ParamValue::Text((*shadow).into()))
                        .with("fresnel", ParamValue::Text(fresnel.into()))
                        .with("alpha_y", ParamValue::Float(0.35))
                        .with("kd", ParamValue::Float(0.3))
                        .with("paper_normalization", ParamValue::Bool(paper));
                    let label = format!("{dist} {shadow} {fresnel} {paper}");
                    for params in [&all[..], &some[..], &colour_only[..]] {
                        check_values(&INFO, &base, params, &mut rng, 40, &label);
                    }
                }
            }
        }
        let gaussian = (INFO.build)(
            &ParamSet::new().with("distribution", ParamValue::Text("gaussian".into())),
        )
        .unwrap()
        .brdf;
        let slot = |n| gaussian.param_slot(n).unwrap();
        assert!(!gaussian.takes_lane_values(&[slot("alpha")]));
        assert!(gaussian.takes_lane_values(&[slot("color"), slot("ks"), slot("kd")]));
    }

    #[test]
    fn specular_lobe_matches_the_formula() {
        // Beckmann D, V-cavity G and Cook's F written out by hand at one pair.
        let b = model("beckmann", "vcavity", "cook", (0.3, 0.3), false);
        let ctx = EvalContext::RGB;
        let wo = Vec3::new(0.5, 0.1, 0.8).normalize();
        let wi = Vec3::new(-0.3, -0.2, 0.9).normalize();
        let h = (wo + wi).normalize();
        let m = 0.3f32;
        let tan2 = (1.0 - h.z * h.z) / (h.z * h.z);
        let d = (-tan2 / (m * m)).exp() / (std::f32::consts::PI * m * m * h.z.powi(4));
        let g = 1f32
            .min(2.0 * h.z * wo.z / wo.dot(h))
            .min(2.0 * h.z * wi.z / wo.dot(h));
        let n = fresnel::cook_ior_from_f0(0.95);
        let f = fresnel::cook(wo.dot(h) as f64, n) as f32;
        let expect = 0.3 * 0.6 / std::f32::consts::PI + 0.7 * f * d * g / (4.0 * wo.z * wi.z);
        let got = b.brdf.eval(wo, wi, &ctx)[0];
        assert!((got - expect).abs() < 1e-4 * expect, "{got} vs {expect}");
    }
}
