//! The light a path vertex gathers besides its area-light sample: which light directions
//! it can use, the lecture lights, the environment sample, and the context of a path that
//! kept a single wavelength.

use super::diffuse::DiffuseLobe;
use super::{PathState, Tracer, Wave, SHADOW_SHORTEN};
use crate::accel::Ray;
use crate::environment::EnvLight;
use crate::transmission::sides_agree;
use glam::Vec3;
use lustre_core::brdf::{Brdf, EvalContext};
use lustre_core::light::Incidence;
use lustre_core::math::Frame;
use lustre_core::sampling::power_heuristic;
use lustre_core::shading::{direct_lighting, Convention, LightSet};
use lustre_core::spectrum::{Spectrum, Wavelengths, LANES};

/// Which light directions a path vertex can use: the viewer's side for reflection models,
/// either side (shading and geometric sides agreeing) for transmission. A plain value with
/// an inlined test, so the light samples' checks need no call or captured references.
#[derive(Clone, Copy)]
pub(super) struct UsableSides {
    pub(super) transmissive: bool,
    /// The unit geometric normal.
    pub(super) ng: Vec3,
    /// The viewer's side of `ng` (1 or -1; 1 for transmission).
    pub(super) side: f32,
}

impl UsableSides {
    /// Whether light arriving along `wi` (world), `wi_l` in the shading frame, is usable.
    #[inline(always)]
    pub(super) fn accepts(self, wi_l: Vec3, wi: Vec3) -> bool {
        if self.transmissive {
            sides_agree(wi_l.z, wi, self.ng)
        } else {
            wi_l.z > 0.0 && wi.dot(self.ng) * self.side > 0.0
        }
    }
}

impl Tracer<'_> {
    /// The lecture lights of `set` at `x` through [`direct_lighting`], with a shadow ray as
    /// visibility: out of the vertex kernel, which most scenes (area lights only) never
    /// send here.
    #[allow(clippy::too_many_arguments)]
    #[inline(never)]
    pub(super) fn lecture_lights(
        &self,
        set: &LightSet,
        material: &lustre_core::material::Material,
        x: Vec3,
        lit: &Frame,
        wo: Vec3,
        ng: Vec3,
        side: f32,
    ) -> Spectrum {
        let accel = self.accel;
        direct_lighting(set, material, x, lit, wo, |q, inc: &Incidence| {
            // Light from behind the geometric surface is blocked by the surface itself.
            if inc.wi.dot(ng) * side <= 0.0 {
                return false;
            }
            let o = accel.offset(q, ng, inc.wi);
            let tmax = if inc.distance.is_finite() {
                (inc.distance - (o - q).length()) * (1.0 - SHADOW_SHORTEN)
            } else {
                f32::INFINITY
            };
            !accel.occluded(&Ray::new(o, inc.wi, tmax))
        })
    }

    /// The colour context and lecture lights of one wavelength in every lane (a spectral
    /// path that kept only that wavelength; see transmission.rs).
    pub(super) fn single_wavelength(&self, lambda: f32) -> Wave<'_> {
        let ctx = EvalContext::spectral(Wavelengths([lambda; LANES]));
        let spectra = self
            .spectra
            .as_ref()
            .expect("only spectral paths keep a single wavelength");
        let mut deep = spectra.light_set(&self.scene.lights, Convention::Radiometric, ctx);
        deep.ambient = Spectrum::ZERO;
        Wave {
            ctx,
            first: spectra.light_set(&self.scene.lights, self.scene.convention, ctx),
            deep,
            background: Spectrum::ZERO,
        }
    }

    /// One environment light sample at a surface point, MIS-weighted against BRDF
    /// sampling; its shadow ray (toward infinity) is left in `p.pending`.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn sample_environment(
        &self,
        env: &EnvLight,
        p: &mut PathState,
        material: &lustre_core::material::Material,
        frame: &Frame,
        wo_l: Vec3,
        ng: Vec3,
        usable: UsableSides,
        x: Vec3,
        u_sel: f32,
        u: glam::Vec2,
        diffuse: Option<DiffuseLobe>,
        ctx: &EvalContext,
    ) {
        let Some(es) = env.sample(u_sel, u) else {
            return;
        };
        let wi_l = frame.to_local(es.wi);
        if !usable.accepts(wi_l, es.wi) {
            return;
        }
        let le = env.env.radiance(es.wi, ctx);
        if le.is_black() {
            return;
        }
        let f = match diffuse {
            Some(d) => d.eval(wo_l, wi_l),
            None => material.eval(wo_l, wi_l, ctx),
        };
        if f.is_black() {
            return;
        }
        let pdf = self.p_env * es.pdf;
        let pb = match diffuse {
            Some(d) => d.pdf(wo_l, wi_l),
            None => material.pdf(wo_l, wi_l, ctx),
        };
        let w = power_heuristic(1.0, pdf, 1.0, pb);
        let shadow = Ray::new(self.accel.offset(x, ng, es.wi), es.wi, f32::INFINITY);
        let c = p.beta * f * le * (wi_l.z.abs() * w / pdf);
        p.pending = Some((shadow, c, p.only_delta));
    }
}
