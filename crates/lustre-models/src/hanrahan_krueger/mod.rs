//! # Hanrahan-Krueger — reflection from layered surfaces due to subsurface scattering
//!
//! Skin, leaves, paint, snow: light refracts into a thin turbid layer (or a stack of them),
//! scatters off particles, and refracts back out. Light that scatters once keeps a memory of
//! its direction — it is a forward- or back-scattering lobe set by the phase function —
//! while light that scatters many times forgets it and leaves nearly diffusely. The colour
//! comes from what each layer absorbs on the way; the gloss from the boundary's Fresnel
//! reflection on top.
//!
//! **Reference.** P. Hanrahan and W. Krueger, "Reflection from Layered Surfaces due to
//! Subsurface Scattering", *Proc. SIGGRAPH '93*, 165-174. Implemented here:
//!
//! - Fresnel refraction in and out of the layer stack (their Sec. 4): the incident and
//!   outgoing directions are refracted into the medium (cosines mu_i', mu_o'), weighted by
//!   T12(theta_i) T21(theta_o') and the radiance compression 1/eta^2;
//! - first-order (single) scattering in closed form, the paper's first-order solution of
//!   the 1D transport equation for a layer of optical depth tau, albedo W = sigma_s/sigma_t
//!   and phase function p (Sec. 4, "first-order approximation"), in the reciprocal form
//!   f_r^(1) = W p(-w_i', w_o') (1 - e^{-tau (1/mu_i' + 1/mu_o')}) / (mu_i' + mu_o');
//!   for a stack, layer k's term is attenuated by e^{-tau_above (1/mu_i' + 1/mu_o')}, the
//!   transmission of the layers above it, in and out (Sec. 4.1, multiple layers);
//! - the Henyey-Greenstein phase function they use (Sec. 4, Eq. for p_HG);
//! - multiple scattering, everything but the closed-form first order (the paper estimates
//!   it by Monte Carlo, Sec. 5): tabulated at construction by the adding-doubling method
//!   ([`multiple`]) over the inside cosines, per colour channel, including the light that the
//!   boundary reflects back inside; the Fresnel factors T12(mu_i) T12(mu_o) are applied
//!   exactly at evaluation, and the table is symmetric, so the model is reciprocal;
//! - surface reflection on top: a smooth dielectric (a delta lobe, F(theta)) or, with
//!   `roughness` > 0, a GGX microfacet lobe ([`crate::microfacet`], separable Smith
//!   shadowing, Walter et al. 2007) with the same Fresnel ([`crate::fresnel::dielectric`]).
//!
//! Quantities are cited by section and name rather than by equation number.
//!
//! **Parameters.** Declared once, as the `Param` handles before `PARAMS` in this file;
//! `lustre models hanrahan_krueger` and docs/models.md list them with their defaults, ranges and
//! the choices they depend on.
//!
//! **Presets.** `skin`: epidermis (0.1 mm, pigment absorption rising to the blue, g = 0.79)
//! over dermis (2 mm, hemoglobin absorption in the green and blue, g = 0.81), eta = 1.38.
//! `leaf`: a palisade layer (0.1 mm) over a spongy mesophyll layer (0.15 mm), both with
//! chlorophyll-like absorption in the red and blue, eta = 1.45 (waxy cuticle). They are not
//! the paper's tabulated layer values: these presets follow
//! its setup (two layers, HG g ~ 0.8 for tissue as in van Gemert et al., IEEE Trans. Biomed.
//! Eng. 36(12), 1989, whom the paper cites) with coefficients chosen to be representative
//! of the tissue-optics literature. Treat them as illustrative.
//!
//! **Deviations.** (1) Layers in a stack share one index of refraction; only the top
//! boundary refracts (the paper allows an index per layer). (2) The multiple-scattering
//! table is azimuthally averaged (a function of mu_i, mu_o only). (3) Below the last layer
//! is a non-reflecting void (light that leaves through the bottom is lost). (4) In spectral
//! mode each lane reads the RGB-channel result interpolated linearly in wavelength between
//! 630 (R), 532 (G) and 465 nm (B): the coefficients are given per RGB channel. (5) The rough
//! top lobe uses the smooth-boundary transmittance T12 for the light that enters. (6) The
//! multiple scattering is computed by adding-doubling instead of the paper's Monte Carlo:
//! the same quantity without noise, at a cost bounded over the whole parameter range
//! (see [`multiple`]); the Henyey-Greenstein forward peak is renormalised onto the
//! quadrature (Wiscombe 1976), which matters only for g near 1.
//!
//! ```toml
//! [[material]]
//! name = "skin"
//! model = "hanrahan_krueger"
//! preset = "skin"
//!
//! [[material]]
//! name = "milky_glaze"
//! model = "hanrahan_krueger"
//! layers = 1
//! albedo_1 = [0.99, 0.98, 0.95]
//! depth_1 = 3.0
//! thickness_1 = 0.5
//! g_1 = 0.3
//! eta = 1.5
//! roughness = 0.1
//! ```

pub mod multiple;
#[cfg(test)]
mod tests;

use crate::bssrdf::{hg, lanes_from_channels, refract_away, refract_cos};
use crate::fresnel::dielectric as fresnel_dielectric;
use crate::microfacet::{d3, Ggx, MicrofacetLobe, Shadowing};
use lustre_core::brdf::{
    Brdf, BrdfSample, Built, EvalContext, LobeFlags, ModelInfo, ParamError, ParamInfo, ParamSet,
};
use lustre_core::math::{reflect, Vec2, Vec3};
use lustre_core::sampling;
use lustre_core::schema::{Choice, Colour, Float, Param};
use lustre_core::spectrum::Spectrum;
use multiple::MultipleScattering;
use std::f64::consts::PI;
use std::sync::Arc;

/// One scattering layer, coefficients per RGB channel.
#[derive(Clone, Debug, PartialEq)]
pub struct Layer {
    /// Scattering coefficient sigma_s (mm^-1), R G B.
    pub sigma_s: [f64; 3],
    /// Absorption coefficient sigma_a (mm^-1), R G B.
    pub sigma_a: [f64; 3],
    /// Thickness d (mm); `f64::INFINITY` for a semi-infinite layer.
    pub thickness: f64,
    /// Henyey-Greenstein asymmetry g.
    pub g: f64,
}

impl Layer {
    /// A layer from single-scattering albedo W and optical depth tau.
    pub fn from_albedo_depth(albedo: [f64; 3], depth: [f64; 3], thickness: f64, g: f64) -> Layer {
        let mut l = Layer {
            sigma_s: [0.0; 3],
            sigma_a: [0.0; 3],
            thickness,
            g,
        };
        for c in 0..3 {
            let st = if thickness > 0.0 && thickness.is_finite() {
                depth[c] / thickness
            } else {
                0.0
            };
            l.sigma_s[c] = albedo[c] * st;
            l.sigma_a[c] = (1.0 - albedo[c]) * st;
        }
        l
    }

    fn sigma_t(&self, c: usize) -> f64 {
        self.sigma_s[c] + self.sigma_a[c]
    }

    /// Optical depth tau of channel c (0 for an empty layer, even if semi-infinite).
    pub fn depth(&self, c: usize) -> f64 {
        let st = self.sigma_t(c);
        if st == 0.0 {
            0.0
        } else {
            st * self.thickness
        }
    }
}

/// The Hanrahan-Krueger layered BRDF.
#[derive(Clone, Debug)]
pub struct HanrahanKrueger {
    pub layers: Vec<Layer>,
    /// Index of refraction at the top boundary (relative to the outside).
    pub eta: f64,
    /// GGX alpha of the top surface; 0 = smooth.
    pub roughness: f64,
    /// The rough top lobe (GGX, separable Smith), when `roughness` > 0.
    top: Option<MicrofacetLobe>,
    /// The multiply-scattered part, tabulated over the inside cosines.
    ms: MultipleScattering,
}

impl HanrahanKrueger {
    /// The model of a layer stack (top layer first) under a boundary of index `eta`.
    pub fn new(layers: Vec<Layer>, eta: f64, roughness: f64) -> HanrahanKrueger {
        let ms = MultipleScattering::new(&layers, eta);
        let top = (roughness > 0.0).then(|| {
            MicrofacetLobe::new(
                Arc::new(Ggx::new(roughness, roughness)),
                Shadowing::SmithSeparable,
            )
        });
        HanrahanKrueger {
            layers,
            eta,
            roughness,
            top,
            ms,
        }
    }

    /// Doubling steps the multiple-scattering table took (bounded by
    /// [`multiple::MAX_DOUBLINGS`] per layer and channel).
    pub fn doublings(&self) -> u32 {
        self.ms.doublings
    }

    /// The skin preset (epidermis over dermis); see the manual page.
    pub fn skin_layers() -> (Vec<Layer>, f64) {
        (
            vec![
                Layer {
                    sigma_s: [35.0, 40.0, 45.0],
                    sigma_a: [0.6, 1.2, 2.6],
                    thickness: 0.1,
                    g: 0.79,
                },
                Layer {
                    sigma_s: [18.0, 21.0, 25.0],
                    sigma_a: [0.04, 0.35, 0.45],
                    thickness: 2.0,
                    g: 0.81,
                },
            ],
            1.38,
        )
    }

    /// The leaf preset (palisade over spongy mesophyll); see the manual page.
    pub fn leaf_layers() -> (Vec<Layer>, f64) {
        (
            vec![
                Layer {
                    sigma_s: [10.0, 10.0, 10.0],
                    sigma_a: [6.0, 1.0, 8.0],
                    thickness: 0.1,
                    g: 0.9,
                },
                Layer {
                    sigma_s: [25.0, 25.0, 25.0],
                    sigma_a: [3.0, 0.5, 4.0],
                    thickness: 0.15,
                    g: 0.85,
                },
            ],
            1.45,
        )
    }

    /// Fresnel transmittance into the stack for an outside cosine.
    fn t12(&self, cos: f64) -> f64 {
        1.0 - fresnel_dielectric(cos, self.eta)
    }

    /// Closed-form single scattering of channel c for refracted (inside, pointing-away)
    /// directions, before the Fresnel and 1/eta^2 factors.
    fn single_inside(&self, c: usize, wo_in: Vec3, wi_in: Vec3) -> f64 {
        let (mi, mo) = (wi_in.z as f64, wo_in.z as f64);
        if !(mi > 0.0 && mo > 0.0) {
            return 0.0;
        }
        // Incident light propagates along -wi', scattered light along wo'.
        let cos_s = (-wi_in).dot(wo_in) as f64;
        let s = 1.0 / mi + 1.0 / mo;
        let mut above = 0.0;
        let mut sum = 0.0;
        for l in &self.layers {
            let st = l.sigma_t(c);
            if st == 0.0 {
                continue;
            }
            let tau = l.depth(c);
            let w = l.sigma_s[c] / st;
            // Eq. (first-order solution): W p (1 - e^{-tau s}) / (mu_i + mu_o), attenuated
            // by the layers above, in and out.
            sum += w * hg(cos_s, l.g) * (-above * s).exp() * (1.0 - (-tau * s).exp()) / (mi + mo);
            above += tau;
            if !above.is_finite() {
                break;
            }
        }
        sum
    }

    /// Single-scattering BRDF of channel c (1/sr), outside directions.
    pub fn single_scatter(&self, c: usize, wo: Vec3, wi: Vec3) -> f64 {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return 0.0;
        }
        let eta = self.eta as f32;
        let (wo_in, wi_in) = (refract_away(wo, eta), refract_away(wi, eta));
        self.t12(wi.z as f64) * self.t12(wo.z as f64) / (self.eta * self.eta)
            * self.single_inside(c, wo_in, wi_in)
    }

    /// Multiple-scattering BRDF of channel c (1/sr) at outside cosines: T12(mu_i) T12(mu_o)
    /// times the table read at the refracted cosines.
    pub fn multiple_scatter(&self, c: usize, mu_i: f64, mu_o: f64) -> f64 {
        let (Some(ti), Some(to)) = (refract_cos(mu_i, self.eta), refract_cos(mu_o, self.eta))
        else {
            return 0.0;
        };
        self.t12(mu_i) * self.t12(mu_o) * self.ms.at(c, ti, to)
    }

    /// The subsurface (single + multiple) BRDF of channel c.
    pub fn subsurface(&self, c: usize, wo: Vec3, wi: Vec3) -> f64 {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return 0.0;
        }
        self.single_scatter(c, wo, wi) + self.multiple_scatter(c, wi.z as f64, wo.z as f64)
    }

    /// The rough top lobe: GGX with separable Smith shadowing and dielectric Fresnel.
    fn rough_specular(&self, wo: Vec3, wi: Vec3) -> f64 {
        let Some(top) = &self.top else {
            return 0.0;
        };
        match top.eval(d3(wo), d3(wi)) {
            Some((dg, m)) => dg * fresnel_dielectric(d3(wo).dot(m), self.eta),
            None => 0.0,
        }
    }

    /// Probability of choosing the specular lobe when sampling.
    fn spec_prob(&self, wo: Vec3) -> f64 {
        fresnel_dielectric(wo.z as f64, self.eta).clamp(0.05, 0.95)
    }
}

impl Brdf for HanrahanKrueger {
    fn eval(&self, wo: Vec3, wi: Vec3, ctx: &EvalContext) -> Spectrum {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return Spectrum::ZERO;
        }
        let spec = self.rough_specular(wo, wi);
        let ch = [0, 1, 2].map(|c| self.subsurface(c, wo, wi) + spec);
        lanes_from_channels(ch, ctx)
    }

    fn sample(&self, wo: Vec3, u: Vec2, ctx: &EvalContext) -> Option<BrdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        let ps = self.spec_prob(wo);
        if (u.x as f64) < ps {
            let u0 = Vec2::new((u.x as f64 / ps).min(0.999_999) as f32, u.y);
            if self.roughness <= 0.0 {
                let wi = reflect(wo, Vec3::Z);
                let f = fresnel_dielectric(wo.z as f64, self.eta) / wo.z as f64;
                return Some(BrdfSample {
                    wi,
                    f: Spectrum::splat(f as f32),
                    pdf: ps as f32,
                    is_delta: true,
                });
            }
            let top = self.top.as_ref()?;
            let (wi, _) = top.sample(d3(wo), glam::DVec2::new(u0.x as f64, u0.y as f64))?;
            return BrdfSample::at(self, wo, wi.as_vec3(), ctx);
        }
        let u1 = Vec2::new(
            ((u.x as f64 - ps) / (1.0 - ps)).clamp(0.0, 0.999_999) as f32,
            u.y,
        );
        BrdfSample::at(self, wo, sampling::cosine_hemisphere(u1), ctx)
    }

    fn pdf(&self, wo: Vec3, wi: Vec3, _ctx: &EvalContext) -> f32 {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return 0.0;
        }
        let ps = self.spec_prob(wo);
        let mut p = (1.0 - ps) * sampling::cosine_hemisphere_pdf(wi.z) as f64;
        if let Some(top) = &self.top {
            p += ps * top.pdf(d3(wo), d3(wi));
        }
        p as f32
    }

    fn lobes(&self) -> LobeFlags {
        let top = if self.top.is_some() {
            LobeFlags::GLOSSY
        } else {
            LobeFlags::SPECULAR
        };
        LobeFlags::DIFFUSE | LobeFlags::GLOSSY | top
    }
}

/// A frame-free helper for tests and plots: the subsurface albedo of channel c at `wo`, by
/// midpoint cubature in (mu, phi) of the closed-form and tabulated terms.
pub fn subsurface_albedo(m: &HanrahanKrueger, c: usize, wo: Vec3, single_only: bool) -> f64 {
    let (nm, np) = (256, 128);
    let mut sum = 0.0;
    for i in 0..nm {
        let mu = (i as f64 + 0.5) / nm as f64;
        let s = (1.0 - mu * mu).sqrt();
        for j in 0..np {
            let phi = 2.0 * PI * (j as f64 + 0.5) / np as f64;
            let wi = Vec3::new((s * phi.cos()) as f32, (s * phi.sin()) as f32, mu as f32);
            let f = if single_only {
                m.single_scatter(c, wo, wi)
            } else {
                m.subsurface(c, wo, wi)
            };
            sum += f * mu;
        }
    }
    sum * 2.0 * PI / (nm * np) as f64
}

// ---------------------------------------------------------------------------------------
// Parameters and construction.

const PRESET: Param<Choice> = Param::choice(
    "preset",
    &["custom", "skin", "leaf"],
    "custom",
    "a preset layer stack (skin: epidermis + dermis; leaf); 'custom' reads the layer parameters",
);
const CUSTOM: &[&str] = &["custom"];
const LAYERS: Param<Float> = Param::float("layers", 1.0, 2.0, 1.0, "number of layers (1 or 2)")
    .active_when(&PRESET, CUSTOM)
    .not_textureable();
const ETA: Param<Float> = Param::float(
    "eta",
    1.0,
    3.0,
    1.4,
    "index of refraction of the top boundary",
)
.active_when(&PRESET, CUSTOM);
const ROUGHNESS: Param<Float> = Param::float(
    "roughness",
    0.0,
    1.0,
    0.0,
    "GGX alpha of the top surface (0: smooth, a delta reflection)",
);

/// The parameters of one layer of a custom stack.
struct LayerParams {
    sigma_s: Param<Colour>,
    sigma_a: Param<Colour>,
    albedo: Param<Colour>,
    depth: Param<Colour>,
    thickness: Param<Float>,
    g: Param<Float>,
}

impl LayerParams {
    const fn infos(&self) -> [ParamInfo; 6] {
        [
            self.sigma_s.info,
            self.sigma_a.info,
            self.albedo.info,
            self.depth.info,
            self.thickness.info,
            self.g.info,
        ]
    }
}

/// Layer `$n`'s parameters, named with its number (`sigma_s_1`), with its default
/// scattering and absorption coefficients and thickness.
macro_rules! layer_params {
    ($n:literal, $ss:expr, $sa:expr, $d:expr) => {
        LayerParams {
            sigma_s: Param::colour(
                concat!("sigma_s_", $n),
                0.0,
                1e4,
                $ss,
                concat!("scattering coefficient of layer ", $n),
            )
            .unit("mm^-1")
            .active_when(&PRESET, CUSTOM),
            sigma_a: Param::colour(
                concat!("sigma_a_", $n),
                0.0,
                1e4,
                $sa,
                concat!("absorption coefficient of layer ", $n),
            )
            .unit("mm^-1")
            .active_when(&PRESET, CUSTOM),
            albedo: Param::colour(
                concat!("albedo_", $n),
                0.0,
                1.0,
                [0.0, 0.0, 0.0],
                concat!(
                    "single-scattering albedo of layer ",
                    $n,
                    " (given with depth_",
                    $n,
                    ", replaces the sigmas)"
                ),
            )
            .active_when(&PRESET, CUSTOM),
            depth: Param::colour(
                concat!("depth_", $n),
                0.0,
                1e4,
                [0.0, 0.0, 0.0],
                concat!(
                    "optical depth of layer ",
                    $n,
                    " (given with albedo_",
                    $n,
                    ")"
                ),
            )
            .active_when(&PRESET, CUSTOM),
            thickness: Param::float(
                concat!("thickness_", $n),
                0.0,
                1e3,
                $d,
                concat!("thickness of layer ", $n),
            )
            .unit("mm")
            .active_when(&PRESET, CUSTOM),
            g: Param::float(
                concat!("g_", $n),
                -0.99,
                0.99,
                0.8,
                concat!("Henyey-Greenstein asymmetry of layer ", $n),
            )
            .active_when(&PRESET, CUSTOM),
        }
    };
}

const LAYER_1: LayerParams = layer_params!("1", [20.0, 20.0, 20.0], [0.5, 1.0, 2.0], 0.2);
const LAYER_2: LayerParams = layer_params!("2", [20.0, 20.0, 20.0], [0.05, 0.3, 0.4], 2.0);
const L1: [ParamInfo; 6] = LAYER_1.infos();
const L2: [ParamInfo; 6] = LAYER_2.infos();

static PARAMS: &[ParamInfo] = &[
    PRESET.info,
    LAYERS.info,
    L1[0],
    L1[1],
    L1[2],
    L1[3],
    L1[4],
    L1[5],
    L2[0],
    L2[1],
    L2[2],
    L2[3],
    L2[4],
    L2[5],
    ETA.info,
    ROUGHNESS.info,
];

fn c64(c: lustre_core::spectrum::Rgb) -> [f64; 3] {
    c.0.map(|v| v as f64)
}

fn given<K>(p: &ParamSet, param: &Param<K>) -> bool {
    p.get(param.info.name).is_some()
}

fn read_layer(p: &ParamSet, l: &LayerParams) -> Layer {
    let thickness = l.thickness.read(p);
    let g = l.g.read(p);
    if given(p, &l.albedo) || given(p, &l.depth) {
        Layer::from_albedo_depth(c64(l.albedo.rgb(p)), c64(l.depth.rgb(p)), thickness, g)
    } else {
        Layer {
            sigma_s: c64(l.sigma_s.rgb(p)),
            sigma_a: c64(l.sigma_a.rgb(p)),
            thickness,
            g,
        }
    }
}

fn build(p: &ParamSet) -> Result<Built, ParamError> {
    let preset = PRESET.read(p);
    let roughness = ROUGHNESS.read(p);
    let (layers, eta, mut warnings) = match preset {
        "skin" | "leaf" => {
            let (l, e) = if preset == "skin" {
                HanrahanKrueger::skin_layers()
            } else {
                HanrahanKrueger::leaf_layers()
            };
            let mut w = Vec::new();
            for (k, _) in &p.values {
                if k != "preset" && k != "roughness" {
                    w.push(format!("preset '{preset}' ignores parameter '{k}'"));
                }
            }
            (l, e, w)
        }
        _ => {
            let n = LAYERS.read(p);
            if n.fract() != 0.0 {
                return Err(ParamError::new(
                    "layers",
                    format!("must be 1 or 2, got {n}"),
                ));
            }
            for l in [&LAYER_1, &LAYER_2] {
                let (a, d) = (l.albedo.info.name, l.depth.info.name);
                if given(p, &l.albedo) != given(p, &l.depth) {
                    let missing = if given(p, &l.albedo) { d } else { a };
                    return Err(ParamError::new(
                        missing,
                        format!(
                            "{a} and {d} are given together (or use {}, {})",
                            l.sigma_s.info.name, l.sigma_a.info.name
                        ),
                    ));
                }
                if given(p, &l.albedo) && (given(p, &l.sigma_s) || given(p, &l.sigma_a)) {
                    return Err(ParamError::new(
                        a,
                        format!(
                            "give either {a} + {d} or {} + {}, not both",
                            l.sigma_s.info.name, l.sigma_a.info.name
                        ),
                    ));
                }
            }
            let stack: &[&LayerParams] = if n == 2.0 {
                &[&LAYER_1, &LAYER_2]
            } else {
                &[&LAYER_1]
            };
            let layers: Vec<Layer> = stack.iter().map(|l| read_layer(p, l)).collect();
            (layers, ETA.read(p), Vec::new())
        }
    };
    let m = HanrahanKrueger::new(layers, eta, roughness);
    let mut b = Built::new(m);
    b.warnings.append(&mut warnings);
    Ok(b)
}

pub static INFO: ModelInfo = ModelInfo {
    key: "hanrahan_krueger",
    title: "Hanrahan-Krueger (layered subsurface scattering)",
    citation: "P. Hanrahan and W. Krueger, Reflection from Layered Surfaces due to Subsurface \
               Scattering, Proc. SIGGRAPH '93, 165-174, 1993",
    summary: "Turbid layers under a dielectric boundary: closed-form single scattering, \
              adding-doubling multiple scattering, Fresnel gloss on top (skin, leaves).",
    params: PARAMS,
    build,
};
