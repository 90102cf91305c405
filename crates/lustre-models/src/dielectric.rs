//! # Dielectric — a smooth interface between two transparent media (glass, water)
//!
//! A polished piece of glass both reflects and refracts: at every angle it splits the light
//! by Fresnel's equations into a mirror reflection and a refracted ray bent by Snell's law.
//! Both are Dirac delta lobes, so the model is seen only through what it reflects and what
//! is behind it; light arriving from inside beyond the critical angle is totally reflected.
//!
//! **References.** Fresnel reflectance F of a dielectric (M. Born and E. Wolf, *Principles of
//! Optics*, 7th ed., Sec. 1.5.2; fresnel module, Eq. 1). With eta = n_t / n_i for the side
//! the light goes to (the standard form, e.g. M. Pharr, W. Jakob, G. Humphreys,
//! *Physically Based Rendering*, 4th ed., Sec. 9.5, Eqs. 9.3-9.5 and 9.10-9.11):
//!
//! 1. Snell's law: eta_i sin theta_i = eta_t sin theta_t;
//! 2. reflection: f = F(cos theta_o) delta(wi - R(wo)) / |cos theta_i|, R(wo) = (-x, -y, z);
//! 3. refraction (radiance): f = (1 - F) / eta'^2 delta(wi - T(wo)) / |cos theta_i|, eta' = n on
//!    wi's side over n on wo's side (Veach 1997, Eq. 5.7: radiance scales by eta'^2 across the
//!    interface, importance does not; [`Dielectric::sample_mode`] gives both);
//! 4. sampling chooses reflection with probability F, so the weight f |cos| / pdf is 1 for
//!    reflection and 1 / eta'^2 for refraction: R + T = 1 in energy at every angle (tested).
//!
//! The frame's +z is the object's outside; wo.z < 0 is a path inside it.
//!
//! | parameter | default | range | meaning |
//! |---|---|---|---|
//! | `ior` | 1.5 | [0.01, 10] | interior index (constant) |
//! | `ior_table`, `ior_file`, `ior_formula` | "" | | measured / formula index (see `refractive_index`) |
//! | `ext_ior` | 1 | [0.01, 10] | exterior index |
//! | `absorption_color`, `absorption_distance` | white, 1 | | Beer-Lambert interior |
//!
//! **Deviations.** In spectral mode the index is read at the hero wavelength and a
//! dispersive one makes the tracer drop the other three (refraction directions differ by
//! wavelength); in RGB mode all lanes use n(589.3 nm).
//!
//! ```toml
//! [[material]]
//! name = "glass"
//! model = "dielectric"
//! ior_table = "BK7"
//! ```

use crate::common;
use crate::fresnel;
use crate::refractive_index::{Interface, INTERFACE};
use lustre_core::brdf::{
    Brdf, BrdfSample, Built, EvalContext, LobeFlags, ModelInfo, ParamError, ParamSet,
};
use lustre_core::bsdf::{refract, BsdfSample, TransportMode};
use lustre_core::math::{Vec2, Vec3};
use lustre_core::spectrum::Spectrum;

#[derive(Clone, Debug)]
pub struct Dielectric {
    pub interface: Interface,
}

impl Dielectric {
    pub fn new(interface: Interface) -> Dielectric {
        Dielectric { interface }
    }

    /// Eqs. (2)-(4) for a relative index `eta` (interior over exterior) in transport `mode`.
    pub fn sample_mode(
        &self,
        wo: Vec3,
        uc: f32,
        eta: f64,
        mode: TransportMode,
    ) -> Option<BsdfSample> {
        if wo.z == 0.0 || !wo.is_finite() {
            return None;
        }
        let r = fresnel::dielectric(wo.z as f64, eta) as f32;
        let cos_o = wo.z.abs();
        if uc < r {
            let wi = Vec3::new(-wo.x, -wo.y, wo.z);
            return Some(BsdfSample {
                wi,
                f: Spectrum::splat(r / cos_o), // Eq. (2)
                pdf: r,
                is_delta: true,
                eta: 1.0,
            });
        }
        let etap = if wo.z > 0.0 { eta } else { 1.0 / eta } as f32;
        let wi = refract(wo, etap)?; // Eq. (1)
        let t = 1.0 - r;
        let scale = match mode {
            TransportMode::Radiance => 1.0 / (etap * etap), // Eq. (3)
            TransportMode::Importance => 1.0,
        };
        Some(BsdfSample {
            wi,
            f: Spectrum::splat(t * scale / wi.z.abs()),
            pdf: t,
            is_delta: true,
            eta: etap,
        })
    }
}

impl Brdf for Dielectric {
    fn eval(&self, _wo: Vec3, _wi: Vec3, _ctx: &EvalContext) -> Spectrum {
        Spectrum::ZERO // delta lobes only
    }

    fn pdf(&self, _wo: Vec3, _wi: Vec3, _ctx: &EvalContext) -> f32 {
        0.0
    }

    fn sample(&self, wo: Vec3, u: Vec2, ctx: &EvalContext) -> Option<BrdfSample> {
        self.sample_bsdf(wo, u.x, u, ctx).map(common::without_eta)
    }

    fn sample_bsdf(&self, wo: Vec3, uc: f32, _u: Vec2, ctx: &EvalContext) -> Option<BsdfSample> {
        self.sample_mode(wo, uc, self.interface.eta(ctx), TransportMode::Radiance)
    }

    fn lobes(&self) -> LobeFlags {
        LobeFlags::SPECULAR | LobeFlags::TRANSMISSION
    }

    fn interior(&self, ctx: &EvalContext) -> Option<Spectrum> {
        self.interface.sigma_a(ctx)
    }

    fn dispersive(&self, ctx: &EvalContext) -> bool {
        self.interface.dispersive(ctx)
    }
}

pub static INFO: ModelInfo = ModelInfo {
    key: "dielectric",
    title: "Smooth dielectric (glass, water)",
    citation: "M. Born and E. Wolf, Principles of Optics, 7th ed., Sec. 1.5 (Fresnel's formulae); \
               E. Veach, Robust Monte Carlo Methods for Light Transport Simulation, PhD thesis, \
               Stanford 1997, Sec. 5.2 (non-symmetric scattering due to refraction)",
    summary:
        "A smooth transparent interface: Fresnel-weighted mirror reflection and Snell refraction",
    params: &INTERFACE.infos(),
    build,
};

fn build(p: &ParamSet) -> Result<Built, ParamError> {
    let interface = INTERFACE.read(p)?;
    Ok(Built::new(Dielectric::new(interface)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(deg: f32, below: bool) -> Vec3 {
        let t = deg.to_radians();
        Vec3::new(t.sin(), 0.0, if below { -t.cos() } else { t.cos() })
    }

    /// Energy: reflected plus transmitted power is exactly 1 at every angle, from both sides
    /// (importance weights are power; radiance ones carry the 1/eta'^2 of Eq. 3).
    #[test]
    fn reflected_plus_transmitted_is_one_at_every_angle() {
        let m = Dielectric::new(Interface::constant(1.5));
        for below in [false, true] {
            for i in 0..90 {
                let wo = dir(i as f32 + 0.5, below);
                let weight = |uc: f32, mode| {
                    m.sample_mode(wo, uc, 1.5, mode)
                        .map(|s| (s.f[0] * s.wi.z.abs() / s.pdf, s.pdf, s))
                };
                let r = fresnel::dielectric(wo.z as f64, 1.5) as f32;
                let (wr, pr, sr) = weight(0.0, TransportMode::Importance).unwrap();
                assert!(sr.wi.z * wo.z > 0.0 && (wr - 1.0).abs() < 1e-5);
                let mut total = pr * wr;
                if r < 1.0 {
                    let (wt, pt, st) = weight(0.999_999, TransportMode::Importance).unwrap();
                    assert!(st.wi.z * wo.z < 0.0 && (wt - 1.0).abs() < 1e-4);
                    total += pt * wt;
                    let (wrad, _, _) = weight(0.999_999, TransportMode::Radiance).unwrap();
                    let etap = if below { 1.0 / 1.5 } else { 1.5f32 };
                    assert!((wrad - 1.0 / (etap * etap)).abs() < 1e-4);
                }
                assert!(
                    (total - 1.0).abs() < 1e-5,
                    "{i} deg, below {below}: R + T = {total}"
                );
            }
        }
    }

    /// From inside glass (n = 1.5) every angle beyond asin(1/1.5) = 41.81 degrees reflects
    /// all of the light; just inside it some is transmitted.
    #[test]
    fn total_internal_reflection_beyond_the_critical_angle() {
        let m = Dielectric::new(Interface::constant(1.5));
        let critical = (1.0f64 / 1.5).asin().to_degrees() as f32;
        for deg in [critical + 0.05, 50.0, 70.0, 89.0] {
            for uc in [0.0, 0.5, 0.999] {
                let s = m
                    .sample_mode(dir(deg, true), uc, 1.5, TransportMode::Radiance)
                    .unwrap();
                assert!(s.wi.z < 0.0 && s.pdf == 1.0, "{deg}: {s:?}");
            }
        }
        let s = m
            .sample_mode(
                dir(critical - 0.5, true),
                0.999,
                1.5,
                TransportMode::Radiance,
            )
            .unwrap();
        assert!(s.wi.z > 0.0, "transmitted below the critical angle");
        // From outside there is no critical angle.
        let s = m
            .sample_mode(dir(89.0, false), 0.999, 1.5, TransportMode::Radiance)
            .unwrap();
        assert!(s.wi.z < 0.0);
    }

    /// At Brewster's angle atan(n) the p-polarised reflectance vanishes, so the unpolarised
    /// reflectance is half the s-polarised one, and it is the minimum of r_p^2 over angle.
    #[test]
    fn brewster_angle_reflects_only_s_polarised_light() {
        let eta = 1.5f64;
        let tb = eta.atan();
        let (ci, si) = (tb.cos(), tb.sin());
        let ct = (1.0 - si * si / (eta * eta)).sqrt();
        let rp = (eta * ci - ct) / (eta * ci + ct);
        assert!(rp.abs() < 1e-12, "r_p = {rp}");
        let rs = (ci - eta * ct) / (ci + eta * ct);
        let f = fresnel::dielectric(ci, eta);
        assert!((f - 0.5 * rs * rs).abs() < 1e-12);
        // Brewster's angle for glass is 56.31 degrees; the sampler reflects F there.
        assert!((tb.to_degrees() - 56.3099).abs() < 1e-3);
        let m = Dielectric::new(Interface::constant(eta));
        let s = m
            .sample_mode(
                dir(tb.to_degrees() as f32, false),
                0.0,
                eta,
                TransportMode::Radiance,
            )
            .unwrap();
        assert!((s.pdf as f64 - f).abs() < 1e-6);
        // And from inside, at atan(1/n) (33.69 degrees), the same holds.
        let tb_in = (1.0 / eta).atan();
        let (ci, si) = (tb_in.cos(), tb_in.sin());
        let e = 1.0 / eta;
        let ct = (1.0 - si * si / (e * e)).sqrt();
        assert!(((e * ci - ct) / (e * ci + ct)).abs() < 1e-12);
    }

    /// A slab of glass (two parallel smooth interfaces, no absorption) transmits
    /// (1 - R)^2 / (1 - R^2) of the incident light, summed over all internal reflections:
    /// followed here by an explicit random walk between the interfaces with this model's
    /// sampler, independent of the closed form of `thin_dielectric`.
    #[test]
    fn a_glass_slab_transmits_one_minus_r_squared_over_one_minus_r_squared() {
        let m = Dielectric::new(Interface::constant(1.5));
        let mut rng = lustre_core::sampling::Rng::new(7, 3);
        for deg in [0.0f32, 30.0, 60.0] {
            let n = 200_000;
            let mut through = 0.0f64;
            for _ in 0..n {
                // Enter at the top face (its outside is +z).
                let s = m
                    .sample_mode(
                        dir(deg, false),
                        rng.uniform(),
                        1.5,
                        TransportMode::Importance,
                    )
                    .unwrap();
                if !s.is_transmission(dir(deg, false)) {
                    continue; // reflected off the top
                }
                let mut weight = s.f[0] * s.wi.z.abs() / s.pdf;
                // Inside, every face is met at the same angle; in that face's frame (outside
                // away from the glass) the path arrives from inside.
                let wo_in = Vec3::new(-s.wi.x, -s.wi.y, s.wi.z);
                for face in 0..200 {
                    let s = m
                        .sample_mode(wo_in, rng.uniform(), 1.5, TransportMode::Importance)
                        .unwrap();
                    weight *= s.f[0] * s.wi.z.abs() / s.pdf;
                    if s.is_transmission(wo_in) {
                        if face % 2 == 0 {
                            through += weight as f64; // out through the bottom face
                        }
                        break;
                    }
                }
            }
            let r = fresnel::dielectric((deg as f64).to_radians().cos(), 1.5);
            let expected = (1.0 - r) * (1.0 - r) / (1.0 - r * r);
            let got = through / n as f64;
            let sigma = (expected * (1.0 - expected) / n as f64).sqrt();
            assert!(
                (got - expected).abs() < 5.0 * sigma,
                "{deg} deg: {got} vs {expected}"
            );
        }
    }

    #[test]
    fn a_dispersive_table_reads_the_hero_wavelength() {
        let built = INFO
            .instantiate(&ParamSet::new().with(
                "ior_table",
                lustre_core::brdf::ParamValue::Text("BK7".into()),
            ))
            .unwrap();
        let ctx = EvalContext::spectral(lustre_core::spectrum::Wavelengths([
            486.1, 589.3, 656.3, 700.0,
        ]));
        assert!(built.brdf.dispersive(&ctx));
        assert!(!built.brdf.dispersive(&EvalContext::RGB));
        let wo = dir(45.0, false);
        let s = built.brdf.sample_bsdf(wo, 0.999, Vec2::ZERO, &ctx).unwrap();
        let n = lustre_core::color::ior::named("BK7").unwrap().n.at(486.1);
        assert!((s.eta - n).abs() < 1e-6);
    }
}
