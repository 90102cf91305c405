//! # Principled — Disney's "principled" BRDF (Burley 2012)
//!
//! One artist-friendly model for almost everything opaque: a base colour and a handful of
//! 0-1 sliders (metallic, roughness, specular, sheen, clearcoat, ...) that blend a
//! retro-reflective diffuse, a sheen for cloth, a GGX specular lobe (coloured for metals)
//! and a second, sharper clear-coat lobe. It is fitted to the MERL measurements by eye, not
//! derived; it is not strictly energy conserving.
//!
//! **Reference.** B. Burley, "Physically-Based Shading at Disney", SIGGRAPH 2012 course
//! *Practical Physically Based Shading in Film and Game Production*, course notes Sec. 5 and
//! its appendix B; the BRDF Explorer source `disney.brdf` that accompanies them. Equations
//! as implemented (numbered for this page; theta_d is the angle between wi and h):
//!
//! 1. Diffuse: f_d = C/pi (1 + (F_D90 - 1)(1 - cos theta_l)^5)(1 + (F_D90 - 1)(1 - cos theta_v)^5),
//!    F_D90 = 0.5 + 2 roughness cos^2 theta_d;
//! 2. Subsurface (Hanrahan-Krueger-like flattening): F_ss90 = roughness cos^2 theta_d,
//!    F_ss = (1 + (F_ss90 - 1) F_L)(1 + (F_ss90 - 1) F_V), f_ss = 1.25 C/pi (F_ss (1/(cos l + cos v)
//!    - 0.5) + 0.5), with F_L = (1 - cos theta_l)^5; the two are blended by `subsurface`;
//! 3. Sheen: f_sh = sheen C_sheen (1 - cos theta_d)^5, C_sheen = lerp(1, C_tint, sheen_tint),
//!    C_tint = C / luminance(C);
//! 4. Specular: D_GTR2 (GGX, anisotropic alpha_x = r^2/aspect, alpha_y = r^2 aspect,
//!    aspect = sqrt(1 - 0.9 anisotropic)), F = Schlick with
//!    C_spec0 = lerp(0.08 specular lerp(1, C_tint, specular_tint), C, metallic),
//!    G = Smith G1(l) G1(v) for GGX; f_s = D F G / (4 cos l cos v);
//! 5. Clearcoat: D_GTR1 with alpha = lerp(0.1, 0.001, clearcoat_gloss),
//!    D_GTR1 = (alpha^2 - 1)/(pi ln(alpha^2) (1 + (alpha^2 - 1) cos^2 theta_h)), F = Schlick
//!    with F0 = 0.04, G = Smith GGX with alpha = 0.25; f_c = 0.25 clearcoat D F G/(4 cos cos);
//! 6. f_r = (1 - metallic)(lerp(f_d, f_ss, subsurface) + f_sh) + f_s + f_c.
//!
//! **Parameters.** Declared once, as the `Param` handles before `PARAMS` in this file;
//! `lustre models principled` and docs/models.md list them with their defaults, ranges and
//! the choices they depend on.
//!
//! **Deviations.** BRDF only (no transmission, as in the 2012 notes). The specular G uses
//! the anisotropic alphas directly (as the BRDF Explorer code does), not the notes'
//! roughness remapping (0.5 + r/2)^2. alpha is clamped to >= 0.001. Sampling: a mixture of
//! cosine-weighted (diffuse, sheen), GGX visible normals (specular) and D_GTR1 cos theta_h
//! (clear coat), weighted by each lobe's rough share.
//!
//! ```toml
//! [[material]]
//! name = "car_paint"
//! model = "principled"
//! base_color = [0.6, 0.05, 0.05]
//! roughness = 0.4
//! clearcoat = 1.0
//! clearcoat_gloss = 0.9
//! ```

use crate::common;
use crate::microfacet::{d3, Ggx, Ndf};
use glam::DVec3;
use lustre_core::brdf::{
    Brdf, BrdfSample, Built, EvalContext, LobeFlags, ModelInfo, ParamError, ParamInfo, ParamSet,
};
use lustre_core::math::{Vec2, Vec3};
use lustre_core::sampling;
use lustre_core::schema::{Colour, Float, Param};
use lustre_core::spectrum::{luminance, Color, Spectrum};
use std::f64::consts::PI;

#[derive(Clone, Debug)]
pub struct Principled {
    pub base_color: Color,
    pub metallic: f64,
    pub subsurface: f64,
    pub specular: f64,
    pub specular_tint: f64,
    pub roughness: f64,
    pub anisotropic: f64,
    pub sheen: f64,
    pub sheen_tint: f64,
    pub clearcoat: f64,
    pub clearcoat_gloss: f64,
    spec: Ggx,
    coat_alpha: f64,
    coat_g: Ggx,
}

#[inline]
fn schlick_weight(c: f64) -> f64 {
    let m = (1.0 - c).clamp(0.0, 1.0);
    let m2 = m * m;
    m2 * m2 * m
}

#[inline]
fn lerp(a: f64, b: f64, t: f64) -> f64 {
    a + (b - a) * t
}

impl Principled {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        base_color: impl Into<Color>,
        metallic: f64,
        subsurface: f64,
        specular: f64,
        specular_tint: f64,
        roughness: f64,
        anisotropic: f64,
        sheen: f64,
        sheen_tint: f64,
        clearcoat: f64,
        clearcoat_gloss: f64,
    ) -> Principled {
        let aspect = (1.0 - 0.9 * anisotropic).sqrt();
        let a = (roughness * roughness).max(1e-3);
        Principled {
            base_color: base_color.into(),
            metallic,
            subsurface,
            specular,
            specular_tint,
            roughness,
            anisotropic,
            sheen,
            sheen_tint,
            clearcoat,
            clearcoat_gloss,
            spec: Ggx::new((a / aspect).max(1e-3), (a * aspect).max(1e-3)), // Eq. (4)
            coat_alpha: lerp(0.1, 0.001, clearcoat_gloss),                  // Eq. (5)
            coat_g: Ggx::new(0.25, 0.25),                                   // Eq. (5)
        }
    }

    /// D_GTR1 (Eq. 5).
    fn d_gtr1(&self, cos_h: f64) -> f64 {
        let a2 = self.coat_alpha * self.coat_alpha;
        (a2 - 1.0) / (PI * a2.ln() * (1.0 + (a2 - 1.0) * cos_h * cos_h))
    }

    /// Lobe-choice probabilities (diffuse, specular, clearcoat).
    fn weights(&self) -> (f64, f64, f64) {
        let d = (1.0 - self.metallic)
            * (common::mean(self.base_color.reflectance_rgb()) as f64).max(0.05);
        let s = 1.0;
        let c = 0.25 * self.clearcoat;
        let t = d + s + c;
        (d / t, s / t, c / t)
    }

    fn tint(&self, ctx: &EvalContext) -> Spectrum {
        let lum = luminance(self.base_color.reflectance_rgb().to_spectrum()) as f64;
        if lum > 0.0 {
            ctx.reflectance(&self.base_color) * (1.0 / lum) as f32
        } else {
            Spectrum::ONE
        }
    }
}

impl Brdf for Principled {
    fn eval(&self, wo: Vec3, wi: Vec3, ctx: &EvalContext) -> Spectrum {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return Spectrum::ZERO;
        }
        let (v, l) = (d3(wo), d3(wi));
        let h = (v + l).normalize();
        let (nl, nv, ld) = (l.z, v.z, l.dot(h));
        let base = ctx.reflectance(&self.base_color);
        let tint = self.tint(ctx);
        let (fl, fv, fd_w) = (schlick_weight(nl), schlick_weight(nv), schlick_weight(ld));
        // Eq. (1).
        let fd90 = 0.5 + 2.0 * self.roughness * ld * ld;
        let fd = (1.0 + (fd90 - 1.0) * fl) * (1.0 + (fd90 - 1.0) * fv);
        // Eq. (2).
        let fss90 = self.roughness * ld * ld;
        let fss = (1.0 + (fss90 - 1.0) * fl) * (1.0 + (fss90 - 1.0) * fv);
        let ss = 1.25 * (fss * (1.0 / (nl + nv) - 0.5) + 0.5);
        let diffuse = lerp(fd, ss, self.subsurface) / PI;
        // Eq. (3).
        let sheen_c = Spectrum::ONE + (tint - Spectrum::ONE) * self.sheen_tint as f32;
        let sheen = sheen_c * (self.sheen * fd_w) as f32;
        // Eq. (4).
        let dielectric_c = (Spectrum::ONE + (tint - Spectrum::ONE) * self.specular_tint as f32)
            * (0.08 * self.specular) as f32;
        let c_spec0 = dielectric_c + (base - dielectric_c) * self.metallic as f32;
        let f_spec = c_spec0 + (Spectrum::ONE - c_spec0) * fd_w as f32;
        let ds = self.spec.d(h);
        let gs = self.spec.g1(v) * self.spec.g1(l);
        let spec = f_spec * (ds * gs / (4.0 * nl * nv)) as f32;
        // Eq. (5).
        let dr = self.d_gtr1(h.z);
        let fr = lerp(0.04, 1.0, fd_w);
        let gr = self.coat_g.g1(v) * self.coat_g.g1(l);
        let coat = 0.25 * self.clearcoat * dr * fr * gr / (4.0 * nl * nv);
        // Eq. (6).
        (base * diffuse as f32 + sheen) * (1.0 - self.metallic) as f32
            + spec
            + Spectrum::splat(coat as f32)
    }

    fn sample(&self, wo: Vec3, u: Vec2, ctx: &EvalContext) -> Option<BrdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        let (pd, ps, _) = self.weights();
        let v = d3(wo);
        let ux = u.x as f64;
        let wi = if ux < pd {
            let u = Vec2::new(((ux / pd) as f32).min(common::ONE_MINUS_EPS), u.y);
            sampling::cosine_hemisphere(u)
        } else {
            let h = if ux < pd + ps {
                let u0 = ((ux - pd) / ps).min(1.0 - 1e-9);
                self.spec.sample_wm(v, glam::DVec2::new(u0, u.y as f64))
            } else {
                // D_GTR1 cos theta_h: cos^2 theta_h = (1 - a^(2(1 - u)))/(1 - a^2).
                let u0 = ((ux - pd - ps) / (1.0 - pd - ps)).clamp(0.0, 1.0 - 1e-9);
                let a2 = self.coat_alpha * self.coat_alpha;
                let cos2 = ((1.0 - a2.powf(1.0 - u0)) / (1.0 - a2)).clamp(0.0, 1.0);
                let (c, s) = (cos2.sqrt(), (1.0 - cos2).sqrt());
                let phi = 2.0 * PI * u.y as f64;
                DVec3::new(s * phi.cos(), s * phi.sin(), c)
            };
            let c = v.dot(h);
            if c <= 0.0 {
                return None;
            }
            (2.0 * c * h - v).as_vec3()
        };
        BrdfSample::at(self, wo, wi, ctx)
    }

    fn pdf(&self, wo: Vec3, wi: Vec3, _ctx: &EvalContext) -> f32 {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return 0.0;
        }
        let (pd, ps, pc) = self.weights();
        let (v, l) = (d3(wo), d3(wi));
        let h = (v + l).normalize();
        let c = v.dot(h);
        let (spec, coat) = if c > 0.0 {
            (
                self.spec.pdf_wm(v, h) / (4.0 * c),
                self.d_gtr1(h.z) * h.z / (4.0 * c),
            )
        } else {
            (0.0, 0.0)
        };
        (pd * common::cosine_pdf(l.z) + ps * spec + pc * coat) as f32
    }

    fn lobes(&self) -> LobeFlags {
        let mut f = LobeFlags::GLOSSY | LobeFlags::NOT_ENERGY_CONSERVING;
        if self.metallic < 1.0 {
            f = f | LobeFlags::DIFFUSE;
        }
        if self.anisotropic > 0.0 {
            f = f | LobeFlags::ANISOTROPIC;
        }
        f
    }
}

/// A weight in [0, 1], the kind of most of Burley's parameters.
const fn unit_param(name: &'static str, default: f64, doc: &'static str) -> Param<Float> {
    Param::float(name, 0.0, 1.0, default, doc)
}

const BASE_COLOR: Param<Colour> =
    Param::colour("base_color", 0.0, 1.0, [0.8, 0.8, 0.8], "surface colour");
const METALLIC: Param<Float> = unit_param(
    "metallic",
    0.0,
    "0 = dielectric, 1 = metal (coloured specular, no diffuse)",
);
const SUBSURFACE: Param<Float> = unit_param(
    "subsurface",
    0.0,
    "blend the diffuse toward a flattened subsurface look",
);
const SPECULAR: Param<Float> = unit_param(
    "specular",
    0.5,
    "dielectric specular: F0 = 0.08 specular (0.5 = 4%)",
);
const SPECULAR_TINT: Param<Float> = unit_param(
    "specular_tint",
    0.0,
    "tint the dielectric specular toward the base colour",
);
const ROUGHNESS: Param<Float> =
    unit_param("roughness", 0.5, "perceptual roughness r (GGX alpha = r^2)");
const ANISOTROPIC: Param<Float> =
    unit_param("anisotropic", 0.0, "highlight aspect ratio (0 = isotropic)");
const SHEEN: Param<Float> = unit_param("sheen", 0.0, "grazing sheen for cloth");
const SHEEN_TINT: Param<Float> =
    unit_param("sheen_tint", 0.5, "tint the sheen toward the base colour");
const CLEARCOAT: Param<Float> = unit_param(
    "clearcoat",
    0.0,
    "strength of the second, clear-coat specular lobe",
);
const CLEARCOAT_GLOSS: Param<Float> = unit_param(
    "clearcoat_gloss",
    1.0,
    "clear-coat glossiness (0 = satin, 1 = gloss)",
);

static PARAMS: &[ParamInfo] = &[
    BASE_COLOR.info,
    METALLIC.info,
    SUBSURFACE.info,
    SPECULAR.info,
    SPECULAR_TINT.info,
    ROUGHNESS.info,
    ANISOTROPIC.info,
    SHEEN.info,
    SHEEN_TINT.info,
    CLEARCOAT.info,
    CLEARCOAT_GLOSS.info,
];

fn build(p: &ParamSet) -> Result<Built, ParamError> {
    Ok(Built::new(Principled::new(
        BASE_COLOR.read(p),
        METALLIC.read(p),
        SUBSURFACE.read(p),
        SPECULAR.read(p),
        SPECULAR_TINT.read(p),
        ROUGHNESS.read(p),
        ANISOTROPIC.read(p),
        SHEEN.read(p),
        SHEEN_TINT.read(p),
        CLEARCOAT.read(p),
        CLEARCOAT_GLOSS.read(p),
    )))
}

pub static INFO: ModelInfo = ModelInfo {
    key: "principled",
    title: "Disney principled BRDF",
    citation: "B. Burley, Physically-Based Shading at Disney, SIGGRAPH 2012 Course: Practical \
               Physically Based Shading in Film and Game Production, 2012",
    summary: "Base colour plus 0-1 sliders: retro-reflective diffuse, sheen, GGX, clear coat.",
    params: PARAMS,
    build,
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::conformance::{self, Expect};
    use lustre_core::spectrum::Rgb;

    #[test]
    fn conformance() {
        let c = Rgb([0.8, 0.4, 0.1]);
        for m in [
            Principled::new(c, 0.0, 0.0, 0.5, 0.0, 0.5, 0.0, 0.0, 0.5, 0.0, 1.0),
            Principled::new(c, 1.0, 0.0, 0.5, 0.0, 0.2, 0.8, 0.0, 0.5, 0.0, 1.0),
            Principled::new(c, 0.3, 1.0, 1.0, 1.0, 0.9, 0.0, 1.0, 1.0, 1.0, 0.5),
            Principled::new(c, 0.0, 0.0, 0.5, 0.0, 0.1, 0.0, 0.0, 0.5, 1.0, 0.0),
        ] {
            let label = format!("principled {:?}", (m.metallic, m.roughness));
            conformance::check_printing(&m, &Expect::reciprocal_unbounded(), label);
        }
    }

    #[test]
    fn gtr1_is_normalised() {
        let m = Principled::new(
            Rgb([0.5; 3]),
            0.0,
            0.0,
            0.5,
            0.0,
            0.5,
            0.0,
            0.0,
            0.0,
            1.0,
            0.7,
        );
        let n = 200_000;
        let mut s = 0.0;
        for i in 0..n {
            let c = (i as f64 + 0.5) / n as f64; // cos theta_h
            s += m.d_gtr1(c) * c * 2.0 * PI / n as f64;
        }
        assert!((s - 1.0).abs() < 1e-3, "{s}");
    }

    #[test]
    fn metal_has_no_diffuse_and_a_base_coloured_highlight() {
        let m = Principled::new(
            Rgb([0.9, 0.5, 0.2]),
            1.0,
            0.0,
            0.5,
            0.0,
            0.3,
            0.0,
            0.0,
            0.0,
            0.0,
            1.0,
        );
        let f = m.eval(Vec3::Z, Vec3::Z, &EvalContext::RGB);
        assert!(f[0] > f[1] && f[1] > f[2]);
        let off = m.eval(
            Vec3::Z,
            Vec3::new(0.9, 0.0, 0.436).normalize(),
            &EvalContext::RGB,
        );
        assert!(off[0] < 0.05 * f[0]);
    }
}
