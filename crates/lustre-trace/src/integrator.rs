//! The two integrators, written as one path loop.
//!
//! `direct` is the path loop stopped after the first diffuse or glossy bounce (it follows
//! mirror bounces, so a mirror shows the directly lit scene); `path` continues with Russian
//! roulette. At every vertex: emission found by the previous BRDF sample (MIS-weighted),
//! point/spot/directional lights through [`direct_lighting`] with a shadow-ray closure, one
//! area-light sample (MIS-weighted), then one BRDF sample to continue.
//!
//! Everything is computed in radiance (radiometric units) and multiplied by the convention's
//! scale at the end; only the first vertex's lecture lights go through `direct_lighting`
//! with the scene's own convention, which already includes that scale and the ambient term.
//! So the classic convention is exactly pi times the radiometric picture for every light
//! path (see docs/trace.md), plus the ambient term and the background colour.

use crate::accel::{Accel, Ray};
use crate::lights::Emitters;
use crate::subsurface::SubsurfaceLight;
use crate::Integrator;
use glam::Vec3;
use lustre_core::brdf::{Brdf, EvalContext};
use lustre_core::light::Incidence;
use lustre_core::math::Frame;
use lustre_core::sampling::{power_heuristic, Rng};
use lustre_core::scene::Scene;
use lustre_core::shading::{direct_lighting, Convention, LightSet};
use lustre_core::spectrum::{ColorMode, Spectrum, Wavelengths};

/// Russian roulette starts after this many bounces.
const RR_START: u32 = 3;
/// Shadow rays toward sampled light points stop this fraction short of the (offset) target.
const SHADOW_SHORTEN: f32 = 1e-4;

pub struct Tracer<'a> {
    scene: &'a Scene,
    accel: &'a Accel,
    emitters: Emitters,
    first: LightSet<'a>,
    deep: LightSet<'a>,
    ctx: EvalContext,
    scale: f32,
    background: Spectrum,
    /// Pass 1 of the subsurface materials (empty when the scene has none).
    subsurface: SubsurfaceLight,
}

/// The evaluation context of a render. Spectral mode reads colours at the four
/// representative wavelengths, whose first three lanes stand for R, G, B on the film (core
/// has no lane-to-RGB conversion yet).
pub fn eval_context(scene: &Scene) -> EvalContext {
    match scene.settings.color_mode {
        ColorMode::Rgb => EvalContext::RGB,
        ColorMode::Spectral => EvalContext {
            mode: ColorMode::Spectral,
            lambdas: Wavelengths::RGB_REPRESENTATIVE,
        },
    }
}

impl<'a> Tracer<'a> {
    pub fn new(scene: &'a Scene, accel: &'a Accel) -> Tracer<'a> {
        let ctx = eval_context(scene);
        let first = LightSet::new(&scene.lights, scene.ambient, scene.convention, ctx);
        let mut deep = LightSet::new(&scene.lights, scene.ambient, Convention::Radiometric, ctx);
        deep.ambient = Spectrum::ZERO;
        Tracer {
            scene,
            accel,
            emitters: Emitters::new(scene, accel, &ctx),
            first,
            deep,
            ctx,
            scale: scene.convention.scale(),
            background: ctx.color(scene.background).sanitized(),
            subsurface: SubsurfaceLight::build(scene, accel),
        }
    }

    /// The value one camera ray carries back, in the scene's convention.
    pub fn radiance(
        &self,
        origin: Vec3,
        dir: Vec3,
        rng: &mut Rng,
        integrator: Integrator,
        max_depth: u32,
    ) -> Spectrum {
        let accel = self.accel;
        let path = integrator == Integrator::Path;
        // `fixed` is already in output units; `phys` is radiance, scaled at the end.
        let mut fixed = Spectrum::ZERO;
        let mut phys = Spectrum::ZERO;
        let mut beta = Spectrum::ONE;
        let mut ray = Ray::new(origin, dir, f32::INFINITY);
        let mut specular = true; // the camera ray sees emitters with full weight
        let mut only_delta = true;
        let mut prev_pdf = 0.0f32;
        let mut prev_p = origin;
        let mut bounce = 0u32;
        loop {
            let Some(hit) = accel.intersect(&ray) else {
                if bounce == 0 {
                    fixed += self.background;
                }
                break;
            };
            let s = accel.surface(&ray, &hit);
            let wo = (-ray.d).normalize_or_zero();

            if let Some(li) = s.light {
                let le = self.emitters.le(li, s.ng, wo);
                if !le.is_black() {
                    let w = if specular {
                        1.0
                    } else {
                        let pl = self.emitters.pdf(li, prev_p, s.p, s.ng);
                        power_heuristic(1.0, prev_pdf, 1.0, pl)
                    };
                    phys += beta * le * w;
                }
            }

            let may_scatter = bounce < max_depth && (path || only_delta);
            if !may_scatter {
                break;
            }
            let Some(material) = s
                .object
                .and_then(|o| self.scene.objects.get(o))
                .and_then(|o| self.scene.materials.get(o.material))
            else {
                break; // a pure emitter, or a bad material index: black
            };

            let base = match s.tangent {
                Some(t) => Frame::from_normal_tangent(s.ns, t),
                None => Frame::from_normal(s.ns),
            };
            // Two-sided: the frame faces the viewer (as direct_lighting does). The geometric
            // side of the viewer decides which directions are reflection.
            let frame = if wo.dot(base.n) < 0.0 {
                Frame {
                    s: base.s,
                    t: -base.t,
                    n: -base.n,
                }
            } else {
                base
            };
            let ng = s.ng;
            let side = if wo.dot(ng) >= 0.0 { 1.0 } else { -1.0 };
            let wo_l = frame.to_local(wo);

            // Lecture lights: the one lighting function, with a shadow ray as visibility.
            let set = if bounce == 0 { &self.first } else { &self.deep };
            let dl = direct_lighting(set, material, s.p, &base, wo, |p, inc: &Incidence| {
                // Light from behind the geometric surface is blocked by the surface itself.
                if inc.wi.dot(ng) * side <= 0.0 {
                    return false;
                }
                let o = accel.offset(p, ng, inc.wi);
                let tmax = if inc.distance.is_finite() {
                    (inc.distance - (o - p).length()) * (1.0 - SHADOW_SHORTEN)
                } else {
                    f32::INFINITY
                };
                !accel.occluded(&Ray::new(o, inc.wi, tmax))
            });
            if bounce == 0 {
                fixed += beta * dl;
            } else {
                phys += beta * dl;
            }
            // Light diffused beneath the surface (pass 2 of subsurface.rs), radiometric.
            if material.subsurface.is_some() {
                let sss = self.subsurface.radiance(s.object, s.p, s.ng, s.ns, wo, &self.ctx);
                phys += beta * sss;
            }

            // One area-light sample, MIS-weighted against BRDF sampling.
            let u_sel = rng.uniform();
            let u_light = rng.uniform2();
            if !self.emitters.is_empty() && !material.is_purely_specular() {
                if let Some(ls) = self.emitters.sample(accel, s.p, u_sel, u_light) {
                    let wi_l = frame.to_local(ls.wi);
                    if wi_l.z > 0.0 && ls.wi.dot(ng) * side > 0.0 && !ls.le.is_black() {
                        let f = material.eval(wo_l, wi_l, &self.ctx);
                        if !f.is_black() {
                            let o = accel.offset(s.p, ng, ls.wi);
                            let target = accel.offset(ls.p, ls.n, o - ls.p);
                            let ray = Ray::new(o, target - o, 1.0 - SHADOW_SHORTEN);
                            if !accel.occluded(&ray) {
                                let pb = material.pdf(wo_l, wi_l, &self.ctx);
                                let w = power_heuristic(1.0, ls.pdf, 1.0, pb);
                                phys += beta * f * ls.le * (wi_l.z * w / ls.pdf);
                            }
                        }
                    }
                }
            }

            // Continue by sampling the BRDF.
            let Some(bs) = material.sample(wo_l, rng.uniform2(), &self.ctx) else {
                break;
            };
            if !(bs.pdf > 0.0) || bs.f.is_black() {
                break;
            }
            let wi = frame.to_world(bs.wi).normalize_or_zero();
            if wi.dot(ng) * side <= 0.0 {
                break; // would pass through the surface: no transmission in a BRDF
            }
            beta *= bs.f * (bs.wi.z.abs() / bs.pdf);
            if !beta.is_finite() || beta.is_black() {
                break;
            }
            specular = bs.is_delta;
            only_delta &= bs.is_delta;
            prev_pdf = bs.pdf;
            prev_p = s.p;
            bounce += 1;
            if path && bounce > RR_START {
                let m = beta.max_value();
                if m < 1.0 {
                    let q = (1.0 - m).max(0.05);
                    if rng.uniform() < q {
                        break;
                    }
                    beta *= 1.0 / (1.0 - q);
                }
            }
            ray = Ray::new(accel.offset(s.p, ng, wi), wi, f32::INFINITY);
        }
        (fixed + phys * self.scale).sanitized()
    }
}
