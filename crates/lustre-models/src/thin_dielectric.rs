//! # Thin dielectric — a sheet of glass (a window pane, a soap film without interference)
//!
//! A pane is two parallel smooth interfaces so close together that the ray's sideways shift
//! between them does not matter: light either reflects or passes straight through, with
//! every internal bounce summed in closed form. Modelled as a single surface, it needs no
//! closed volume and casts a transmitted image that is not displaced.
//!
//! **Reference.** The incoherent sum of multiple reflections in a slab (M. Born and E. Wolf,
//! *Principles of Optics*, 7th ed., Sec. 7.6 without the phase term; the form of pbrt-v4's
//! ThinDielectricBxDF, M. Pharr, W. Jakob, G. Humphreys, *Physically Based Rendering*, 4th
//! ed., Sec. 9.5.4). With R the Fresnel reflectance of one interface at the angle of
//! incidence (fresnel module, Eq. 1) and T = 1 - R:
//!
//! 1. R' = R + T^2 R / (1 - R^2), the geometric series R + T R T + T R^3 T + ...;
//! 2. T' = 1 - R' = (1 - R)^2 / (1 - R^2) = (1 - R) / (1 + R);
//! 3. reflection f = R' delta(wi - R(wo)) / |cos theta_i|, transmission f = T'
//!    delta(wi + wo) / |cos theta_i|, chosen with probability R' / (R' + T') averaged over
//!    the lanes.
//!
//! The sheet reads R in every lane at that lane's wavelength (the direction does not depend
//! on the index, so nothing is dropped in spectral mode). It has no interior: no absorption.
//!
//! | parameter | default | range | meaning |
//! |---|---|---|---|
//! | `ior`, `ior_table`, `ior_file`, `ior_formula`, `ext_ior` | 1.5 ... | | as `dielectric` |
//!
//! ```toml
//! [[material]]
//! name = "window"
//! model = "thin_dielectric"
//! ior = 1.5
//! ```

use crate::common;
use crate::fresnel;
use crate::refractive_index::{Interface, INTERFACE};
use lustre_core::brdf::{
    Brdf, BrdfSample, Built, EvalContext, LobeFlags, ModelInfo, ParamError, ParamSet,
};
use lustre_core::bsdf::BsdfSample;
use lustre_core::math::{Vec2, Vec3};
use lustre_core::spectrum::{Spectrum, LANES};

#[derive(Clone, Debug)]
pub struct ThinDielectric {
    pub interface: Interface,
}

/// Eqs. (1)-(2): the sheet's reflectance for one interface's reflectance r.
pub fn sheet_reflectance(r: f64) -> f64 {
    if r >= 1.0 {
        return 1.0;
    }
    let t = 1.0 - r;
    r + t * t * r / (1.0 - r * r) // Eq. (1)
}

impl ThinDielectric {
    pub fn new(interface: Interface) -> ThinDielectric {
        ThinDielectric { interface }
    }

    /// The sheet's reflectance in each lane at |cos theta| = `cos`.
    pub fn reflectance(&self, cos: f64, ctx: &EvalContext) -> Spectrum {
        let eta = self.interface.eta_lanes(ctx);
        Spectrum(eta.map(|e| sheet_reflectance(fresnel::dielectric(cos.abs(), e)) as f32))
    }
}

impl Brdf for ThinDielectric {
    fn eval(&self, _wo: Vec3, _wi: Vec3, _ctx: &EvalContext) -> Spectrum {
        Spectrum::ZERO
    }

    fn pdf(&self, _wo: Vec3, _wi: Vec3, _ctx: &EvalContext) -> f32 {
        0.0
    }

    fn sample(&self, wo: Vec3, u: Vec2, ctx: &EvalContext) -> Option<BrdfSample> {
        self.sample_bsdf(wo, u.x, u, ctx).map(common::without_eta)
    }

    fn sample_bsdf(&self, wo: Vec3, uc: f32, _u: Vec2, ctx: &EvalContext) -> Option<BsdfSample> {
        if wo.z == 0.0 || !wo.is_finite() {
            return None;
        }
        let r = self.reflectance(wo.z as f64, ctx);
        let lanes = match ctx.mode {
            lustre_core::spectrum::ColorMode::Rgb => 3,
            lustre_core::spectrum::ColorMode::Spectral => LANES,
        };
        let p_r = (r.0[..lanes].iter().sum::<f32>() / lanes as f32).clamp(0.0, 1.0);
        let cos = wo.z.abs();
        if uc < p_r {
            return Some(BsdfSample {
                wi: Vec3::new(-wo.x, -wo.y, wo.z),
                f: r / cos, // Eq. (3)
                pdf: p_r,
                is_delta: true,
                eta: 1.0,
            });
        }
        (p_r < 1.0).then(|| BsdfSample {
            wi: -wo,
            f: (Spectrum::ONE - r) / cos, // Eqs. (2)-(3)
            pdf: 1.0 - p_r,
            is_delta: true,
            eta: 1.0,
        })
    }

    fn lobes(&self) -> LobeFlags {
        LobeFlags::SPECULAR | LobeFlags::TRANSMISSION
    }
}

pub static INFO: ModelInfo = ModelInfo {
    key: "thin_dielectric",
    title: "Thin dielectric sheet",
    citation: "M. Born and E. Wolf, Principles of Optics, 7th ed., Sec. 7.6 (multiple reflections \
               in a plane-parallel plate, summed incoherently)",
    summary: "A pane of glass as one surface: internal reflections summed, no refraction offset",
    params: &INTERFACE.index_infos(),
    build,
};

fn build(p: &ParamSet) -> Result<Built, ParamError> {
    let interface = INTERFACE.read_index(p)?;
    Ok(Built::new(ThinDielectric::new(interface)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sheet's transmittance is (1 - R)^2 / (1 - R^2) at every angle, from either side,
    /// and reflection plus transmission is 1.
    #[test]
    fn the_sheet_transmits_one_minus_r_squared_over_one_minus_r_squared() {
        let m = ThinDielectric::new(Interface::constant(1.5));
        let ctx = EvalContext::RGB;
        for deg in [0.0f32, 20.0, 45.0, 70.0, 89.0] {
            for sign in [1.0f32, -1.0] {
                let t = deg.to_radians();
                let wo = Vec3::new(t.sin(), 0.0, sign * t.cos());
                let r = fresnel::dielectric(t.cos() as f64, 1.5);
                let expected_t = (1.0 - r) * (1.0 - r) / (1.0 - r * r);
                let st = m.sample_bsdf(wo, 0.999_999, Vec2::ZERO, &ctx).unwrap();
                assert_eq!(st.wi, -wo);
                let wt = st.f[0] * st.wi.z.abs();
                assert!(
                    (wt as f64 - expected_t).abs() < 1e-6,
                    "{deg}: {wt} vs {expected_t}"
                );
                let sr = m.sample_bsdf(wo, 0.0, Vec2::ZERO, &ctx).unwrap();
                let wr = sr.f[0] * sr.wi.z.abs();
                assert!((wr + wt - 1.0).abs() < 1e-6);
                assert!((sr.pdf + st.pdf - 1.0).abs() < 1e-6);
            }
        }
        // At normal incidence: R = 0.04, T' = 0.96 / 1.04.
        let s = m.sample_bsdf(Vec3::Z, 0.999, Vec2::ZERO, &ctx).unwrap();
        assert!((s.f[0] - 0.96 / 1.04).abs() < 1e-6);
    }
}
