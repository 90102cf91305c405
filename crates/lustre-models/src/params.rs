//! Parameter groups that several models share, declared once: the microfacet roughness
//! (`alpha`, `alpha_x`, `alpha_y`, `distribution`, `shadowing`) and the Fresnel choice
//! (`fresnel`, `f0`, `ior`, `eta`, `k`). A model puts the group's `infos()` in its list and
//! reads the group through it, so every model spells these parameters the same way.

use crate::fresnel::{self, Fresnel};
use crate::microfacet::{self, MicrofacetLobe, Shadowing, DISTRIBUTIONS, SHADOWINGS};
use lustre_core::brdf::{ParamInfo, ParamSet};
use lustre_core::schema::{Choice, Colour, Float, Param};

/// The roughness of a microfacet lobe.
#[derive(Clone, Copy, Debug)]
pub struct Roughness {
    pub alpha: Param<Float>,
    pub alpha_x: Param<Float>,
    pub alpha_y: Param<Float>,
    pub distribution: Param<Choice>,
    pub shadowing: Param<Choice>,
}

impl Roughness {
    /// The group with the model's default `alpha`, its lower bound (0 lets a model be a
    /// mirror) and its default distribution and shadowing.
    pub const fn new(
        alpha: f64,
        alpha_min: f64,
        distribution: &'static str,
        shadowing: &'static str,
    ) -> Roughness {
        Roughness {
            alpha: Param::float(
                "alpha",
                alpha_min,
                1.0,
                alpha,
                "roughness: the RMS slope m (Beckmann, Gaussian) or GGX's alpha",
            ),
            alpha_x: Param::float(
                "alpha_x",
                0.0,
                1.0,
                0.0,
                "roughness along the tangent x (anisotropic); 0 = use alpha",
            ),
            alpha_y: Param::float(
                "alpha_y",
                0.0,
                1.0,
                0.0,
                "roughness along the tangent y (anisotropic); 0 = use alpha",
            ),
            distribution: Param::choice(
                "distribution",
                DISTRIBUTIONS,
                distribution,
                "microfacet distribution D: ggx, beckmann, or the Torrance-Sparrow gaussian",
            ),
            shadowing: Param::choice(
                "shadowing",
                SHADOWINGS,
                shadowing,
                "shadowing-masking G: smith (height-correlated), smith_separable, \
                 vcavity (Cook-Torrance), none",
            ),
        }
    }

    pub const fn infos(&self) -> [ParamInfo; 5] {
        [
            self.alpha.info,
            self.alpha_x.info,
            self.alpha_y.info,
            self.distribution.info,
            self.shadowing.info,
        ]
    }

    /// (alpha_x, alpha_y): an explicit non-zero alpha_x / alpha_y overrides `alpha`.
    pub fn alphas(&self, p: &ParamSet) -> (f64, f64) {
        let a = self.alpha.read(p);
        let (ax, ay) = (self.alpha_x.read(p), self.alpha_y.read(p));
        (if ax > 0.0 { ax } else { a }, if ay > 0.0 { ay } else { a })
    }

    /// The lobe of the chosen distribution and shadowing with the given roughness.
    pub fn lobe(&self, p: &ParamSet, ax: f64, ay: f64) -> MicrofacetLobe {
        let ndf = microfacet::distribution(self.distribution.read(p), ax, ay);
        MicrofacetLobe::new(ndf, Shadowing::parse(self.shadowing.read(p)))
    }
}

/// The values of `fresnel` that read `f0`.
const F0_FORMS: &[&str] = &["schlick", "cook", "cook_shift"];

/// A Fresnel term chosen by name, each of its inputs active only for the forms that read it.
#[derive(Clone, Copy, Debug)]
pub struct FresnelChoice {
    pub fresnel: Param<Choice>,
    pub f0: Param<Colour>,
    pub ior: Param<Float>,
    pub eta: Param<Colour>,
    pub k: Param<Colour>,
}

/// The Fresnel group of the microfacet models (default: Cook and Torrance's method).
pub const FRESNEL: FresnelChoice = {
    let fresnel = Param::choice(
        "fresnel",
        fresnel::NAMES,
        "cook",
        "Fresnel term: schlick, cook (n from F0), cook_shift (colour shift toward the \
         light's colour), dielectric (ior), conductor (eta, k), none",
    );
    FresnelChoice {
        fresnel,
        f0: Param::colour(
            "f0",
            0.0,
            1.0,
            [0.9, 0.9, 0.9],
            "reflectance at normal incidence (schlick, cook, cook_shift)",
        )
        .active_when(&fresnel, F0_FORMS),
        ior: Param::float(
            "ior",
            1.0,
            4.0,
            1.5,
            "real index of refraction (fresnel = dielectric)",
        )
        .active_when(&fresnel, &["dielectric"]),
        eta: Param::colour(
            "eta",
            0.01,
            10.0,
            [0.2, 0.2, 0.2],
            "real part n of the complex index, per RGB lane (fresnel = conductor)",
        )
        .active_when(&fresnel, &["conductor"]),
        k: Param::colour(
            "k",
            0.0,
            20.0,
            [3.0, 3.0, 3.0],
            "extinction coefficient k, per RGB lane (fresnel = conductor)",
        )
        .active_when(&fresnel, &["conductor"]),
    }
};

impl FresnelChoice {
    pub const fn infos(&self) -> [ParamInfo; 5] {
        [
            self.fresnel.info,
            self.f0.info,
            self.ior.info,
            self.eta.info,
            self.k.info,
        ]
    }

    /// The chosen Fresnel term.
    pub fn read(&self, p: &ParamSet) -> Fresnel {
        match self.fresnel.read(p) {
            "schlick" => Fresnel::Schlick {
                f0: self.f0.fitted_or_texel(p),
            },
            "cook_shift" => Fresnel::CookShift {
                f0: self.f0.fitted_or_texel(p),
            },
            "dielectric" => Fresnel::Dielectric {
                eta: self.ior.read(p),
            },
            "conductor" => Fresnel::Conductor {
                eta: self.eta.rgb(p),
                k: self.k.rgb(p),
            },
            "none" => Fresnel::One,
            _ => Fresnel::Cook {
                f0: self.f0.fitted_or_texel(p),
            },
        }
    }
}
