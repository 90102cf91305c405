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
//!
//! Colour: in RGB mode a path carries linear sRGB lanes. In spectral mode every camera
//! sample carries its own four wavelengths (hero-wavelength sampling, stratified over the
//! pixel's samples: see [`Tracer::radiance`]); models, lecture lights and area lights are
//! read at them, and the sample's spectral radiance is converted to XYZ and linear sRGB
//! before it reaches the film, so the image converges to the spectral integral as samples
//! are added.

use crate::accel::{Accel, Ray};
use crate::lights::Emitters;
use crate::subsurface::SubsurfaceLight;
use crate::Integrator;
use glam::Vec3;
use lustre_core::brdf::{Brdf, EvalContext};
use lustre_core::color::{sample_wavelengths, SpectralSum, UNIFORM_LAMBDA_PDF};
use lustre_core::light::Incidence;
use lustre_core::math::Frame;
use lustre_core::sampling::{power_heuristic, Rng};
use lustre_core::scene::Scene;
use lustre_core::shading::{direct_lighting, Convention, LightSet, LightSpectra};
use lustre_core::spectrum::{ColorMode, Spectrum, Wavelengths, LANES};

/// Russian roulette starts after this many bounces.
const RR_START: u32 = 3;
/// Shadow rays toward sampled light points stop this fraction short of the (offset) target.
const SHADOW_SHORTEN: f32 = 1e-4;

pub struct Tracer<'a> {
    scene: &'a Scene,
    accel: &'a Accel,
    emitters: Emitters,
    /// RGB renders: the one colour context of the render and its lights.
    rgb: Wave<'a>,
    /// Spectral renders: the lecture lights' spectra, read at each sample's wavelengths.
    spectra: Option<LightSpectra>,
    scale: f32,
    /// Spectral renders: the background colour, linear sRGB, added where a camera ray
    /// leaves the scene (a display colour, not a spectrum to sample).
    background_rgb: [f32; 3],
    /// Pass 1 of the subsurface materials (empty when the scene has none).
    subsurface: SubsurfaceLight,
}

/// What one camera sample is evaluated in: its colour context (the render's RGB one, or the
/// sample's four wavelengths) and the lecture lights read in it.
pub struct Wave<'a> {
    pub ctx: EvalContext,
    /// Lights of the first vertex, in the scene's convention with the ambient term.
    first: LightSet<'a>,
    /// Lights of later vertices: radiometric, no ambient term.
    deep: LightSet<'a>,
    /// What a camera ray that leaves the scene sees, in the context's lanes (RGB renders;
    /// zero in spectral ones, which add the background in RGB).
    background: Spectrum,
}

impl<'a> Tracer<'a> {
    pub fn new(scene: &'a Scene, accel: &'a Accel) -> Tracer<'a> {
        let ctx = EvalContext::RGB;
        let first = LightSet::new(&scene.lights, scene.ambient, scene.convention, ctx);
        let mut deep = LightSet::new(&scene.lights, scene.ambient, Convention::Radiometric, ctx);
        deep.ambient = Spectrum::ZERO;
        let spectral = scene.settings.color_mode == ColorMode::Spectral;
        let emitter_ctx = if spectral {
            EvalContext::spectral(Wavelengths::RGB_REPRESENTATIVE)
        } else {
            ctx
        };
        Tracer {
            scene,
            accel,
            emitters: Emitters::new(scene, accel, &emitter_ctx),
            rgb: Wave {
                ctx,
                first,
                deep,
                background: ctx.color(scene.background).sanitized(),
            },
            spectra: spectral.then(|| LightSpectra::new(&scene.lights, scene.ambient)),
            scale: scene.convention.scale(),
            background_rgb: scene
                .background
                .0
                .map(|v| if v.is_finite() { v.max(0.0) } else { 0.0 }),
            subsurface: SubsurfaceLight::build(scene, accel),
        }
    }

    /// The value one camera ray carries back, in the scene's convention, as linear sRGB in
    /// lanes 0..3.
    ///
    /// In RGB mode that is the traced RGB. In spectral mode the ray carries the four
    /// wavelengths [`sample_wavelengths`]`(u_lambda)` (stratified with offset u_lambda, each
    /// of density 1/470 nm^-1), and its spectral radiance is integrated against the CIE
    /// observer into XYZ, then linear sRGB: an unbiased estimate of the pixel's colour, whose
    /// average over samples converges to the spectral integral. Only `u_lambda mod 1/4`
    /// matters. `u_lambda` is unused in RGB mode.
    pub fn radiance(
        &self,
        origin: Vec3,
        dir: Vec3,
        rng: &mut Rng,
        integrator: Integrator,
        max_depth: u32,
        u_lambda: f32,
    ) -> Spectrum {
        let Some(spectra) = &self.spectra else {
            return self
                .trace(&self.rgb, origin, dir, rng, integrator, max_depth)
                .0;
        };
        let lambdas = sample_wavelengths(u_lambda);
        let ctx = EvalContext::spectral(lambdas);
        let mut deep = spectra.light_set(&self.scene.lights, Convention::Radiometric, ctx);
        deep.ambient = Spectrum::ZERO;
        let wave = Wave {
            ctx,
            first: spectra.light_set(&self.scene.lights, self.scene.convention, ctx),
            deep,
            background: Spectrum::ZERO,
        };
        let (l, escaped) = self.trace(&wave, origin, dir, rng, integrator, max_depth);
        let mut sum = SpectralSum::default();
        sum.add(l, &lambdas, UNIFORM_LAMBDA_PDF);
        let mut rgb = sum.to_rgb(LANES);
        if escaped {
            for (c, b) in rgb.iter_mut().zip(self.background_rgb) {
                *c += b;
            }
        }
        Spectrum::rgb(rgb[0], rgb[1], rgb[2])
    }

    /// One path in the lanes of `wave`, and whether the camera ray left the scene.
    fn trace(
        &self,
        wave: &Wave,
        origin: Vec3,
        dir: Vec3,
        rng: &mut Rng,
        integrator: Integrator,
        max_depth: u32,
    ) -> (Spectrum, bool) {
        let ctx = &wave.ctx;
        let mut escaped = false;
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
        // Paths that end at their next vertex only need what they see of the emitters.
        let emitters_only = accel.emitters_are_analytic();
        loop {
            let may_scatter = bounce < max_depth && (path || only_delta);
            let hit = if bounce > 0 && !may_scatter && emitters_only {
                accel.visible_emitter(&ray)
            } else {
                accel.intersect(&ray)
            };
            let Some(hit) = hit else {
                if bounce == 0 {
                    fixed += wave.background;
                    escaped = true;
                }
                break;
            };
            if !may_scatter && accel.hit_light(&hit).is_none() {
                // The path ends here and the surface emits nothing: skip rebuilding its
                // geometry (the usual end of a `direct` sample's BRDF ray).
                break;
            }
            let s = accel.surface(&ray, &hit);
            let wo = (-ray.d).normalize_or_zero();

            if let Some(li) = s.light {
                let le = self.emitters.le_at(li, s.ng, wo, ctx);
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
            let set = if bounce == 0 { &wave.first } else { &wave.deep };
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
                let sss = self.subsurface.radiance(s.object, s.p, s.ng, s.ns, wo, ctx);
                phys += beta * sss;
            }

            // One area-light sample, MIS-weighted against BRDF sampling.
            let u_sel = rng.uniform();
            let u_light = rng.uniform2();
            if !self.emitters.is_empty() && !material.is_purely_specular() {
                if let Some(ls) = self.emitters.sample_at(accel, s.p, u_sel, u_light, ctx) {
                    let wi_l = frame.to_local(ls.wi);
                    if wi_l.z > 0.0 && ls.wi.dot(ng) * side > 0.0 && !ls.le.is_black() {
                        let f = material.eval(wo_l, wi_l, ctx);
                        if !f.is_black() {
                            let o = accel.offset(s.p, ng, ls.wi);
                            let target = accel.offset(ls.p, ls.n, o - ls.p);
                            let ray = Ray::new(o, target - o, 1.0 - SHADOW_SHORTEN);
                            if !accel.occluded(&ray) {
                                let pb = material.pdf(wo_l, wi_l, ctx);
                                let w = power_heuristic(1.0, ls.pdf, 1.0, pb);
                                phys += beta * f * ls.le * (wi_l.z * w / ls.pdf);
                            }
                        }
                    }
                }
            }

            // Continue by sampling the BRDF.
            let Some(bs) = material.sample(wo_l, rng.uniform2(), ctx) else {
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
        ((fixed + phys * self.scale).sanitized(), escaped)
    }
}
