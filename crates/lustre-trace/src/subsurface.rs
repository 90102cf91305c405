//! Subsurface scattering in the ray tracer: Jensen and Buhler's two-pass method for
//! Jensen et al.'s diffusion dipole.
//!
//! **References.** H. W. Jensen, S. R. Marschner, M. Levoy, P. Hanrahan, "A Practical Model
//! for Subsurface Light Transport", *Proc. SIGGRAPH 2001* (the dipole Rd(r), the BSSRDF
//! S_d = F_t(w_i) Rd(|x_i - x_o|) F_t(w_o) / pi, Sec. 2.4); H. W. Jensen and J. Buhler, "A
//! Rapid Hierarchical Rendering Technique for Translucent Materials", *ACM Trans. Graph.*
//! 21(3), SIGGRAPH 2002 (the two passes below, Sec. 3-4). The dipole and its coefficient
//! table are `lustre_models::bssrdf::dipole`, the point cloud and the tabulated profile
//! [`crate::bssrdf`]; this file feeds them the tracer's geometry and lights.
//!
//! **Pass 1, at the start of a render** (for every object whose material has a
//! [`Subsurface`] description):
//!
//! 1. irradiance samples are spread over the object's world-space triangles by area
//!    ([`place_samples`]), by default one per (mean free path)^2, so that the sum below
//!    resolves Rd's peak (Jensen and Buhler, Sec. 4.1);
//! 2. at each, the irradiance transmitted into the medium,
//!    `E_t = sum_lights F_t(cos) E_light cos` with the tracer's own lighting: point, spot and
//!    directional lights with a shadow ray each, [`AREA_SAMPLES`] samples of the area
//!    lights (the same light sampling as the integrators, with shadow rays) and
//!    [`ENV_SAMPLES`] samples of the scene's environment (its importance sampler, the sun
//!    included, with shadow rays). Only light that arrives from outside the object (the
//!    side its normals face) enters it;
//! 3. the samples go into the octree of [`PointCloud`] with the material's error criterion.
//!
//! **Pass 2, at every ray hit on such an object:**
//! `L_o(x, w_o) = F_t(eta, w_o) / pi * sum_i Rd(|x - x_i|) E_t(x_i) A_i`, the hierarchical
//! sum (clusters far enough away used whole). This is the diffusion term only: the
//! single-scattering term and any surface reflection are BRDF lobes of the material (the
//! scene loader adds the former), which the integrators light as usual.
//!
//! **Determinism.** Sample positions depend on (object, triangle index) only, each sample's
//! area-light random numbers on (object, sample index), and the octree is built
//! sequentially from the samples in their fixed order: the cloud, and therefore the image,
//! is the same for any number of threads (a test renders with 1 and 2).
//!
//! **Units.** The profile works in mm; [`DipoleMaterial`] converts distances and areas with
//! the material's `mm_per_unit`, so the sum is formed in scene units.
//!
//! **Limits** (see docs/subsurface.md): the irradiance is direct light only, also under the
//! path integrator (light that reaches the object indirectly does not diffuse through it,
//! though the light leaving it does light the rest of the scene); one cloud per object, so
//! two touching objects of one material do not exchange light; the medium is semi-infinite
//! locally (the dipole's assumption), which overestimates transmission through parts much
//! thinner than the mean free path; closed meshes with outward normals are assumed.

use crate::accel::{Accel, Ray};
use crate::bssrdf::pointcloud::{place_samples, IrradianceSample, PointCloud};
use crate::bssrdf::profile::ProfileTable;
use crate::environment::EnvLight;
use crate::lights::Emitters;
use glam::Vec3;
use lustre_core::brdf::EvalContext;
use lustre_core::material::Subsurface;
use lustre_core::sampling::{mix64, Rng};
use lustre_core::scene::Scene;
use lustre_core::spectrum::Spectrum;
use lustre_models::bssrdf::dipole::{lanes_from_channels, DipoleMaterial};
use rayon::prelude::*;
use std::f32::consts::FRAC_1_PI;

/// Area-light samples per irradiance sample. Their noise averages out in the sum over the
/// many samples inside one profile radius.
pub const AREA_SAMPLES: u32 = 16;

/// Environment samples per irradiance sample; as with [`AREA_SAMPLES`], the sum over many
/// samples inside the profile's radius averages their noise.
pub const ENV_SAMPLES: u32 = 16;
/// The most irradiance samples one object gets when the material leaves the count to the
/// renderer (beyond this the spacing grows past the mean free path; say so in the docs).
pub const MAX_AUTO_POINTS: usize = 1_000_000;
/// The fewest samples an object gets, however large its mean free path.
pub const MIN_AUTO_POINTS: usize = 2_000;
/// Entries of the tabulated Rd profile (uniform in sqrt(r)).
const PROFILE_ENTRIES: usize = 4096;
/// Seed of sample placement (fixed: the cloud is part of the scene, not of the pixel noise).
const CLOUD_SEED: u64 = 0x4a42_2002;

/// One translucent object's pass-1 result.
#[derive(Debug)]
struct ObjectCloud {
    material: DipoleMaterial,
    cloud: PointCloud,
    profile: ProfileTable,
}

/// The irradiance point clouds of a scene's translucent objects, by object index.
#[derive(Debug, Default)]
pub struct SubsurfaceLight {
    objects: Vec<Option<ObjectCloud>>,
}

/// What pass 1 built for one object, for tests and the benchmark's notes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CloudStats {
    pub object: usize,
    pub samples: usize,
    /// Sum of the samples' areas (scene units^2).
    pub area: f32,
}

impl SubsurfaceLight {
    /// Pass 1 for every object whose material has a subsurface description. Scenes without
    /// one cost nothing. A description the dipole refuses (the loader validates, so only a
    /// hand-built scene can have one) leaves the object without diffusion.
    pub fn build(scene: &Scene, accel: &Accel) -> SubsurfaceLight {
        let wanted = scene.objects.iter().any(|o| {
            scene
                .materials
                .get(o.material)
                .is_some_and(|m| m.subsurface.is_some())
        });
        if !wanted {
            return SubsurfaceLight::default();
        }
        // Irradiance in RGB: the paper's coefficients are per RGB channel; the result is
        // read into the render's lanes at pass 2.
        let emitters = Emitters::new(scene, accel, &EvalContext::RGB);
        let env = scene.environment.as_ref().map(EnvLight::new);
        let objects = scene
            .objects
            .iter()
            .enumerate()
            .map(|(i, o)| {
                let desc = scene.materials.get(o.material)?.subsurface.as_ref()?;
                let material = DipoleMaterial::from_description(desc).ok()?;
                Some(build_object(
                    scene,
                    accel,
                    &emitters,
                    env.as_ref(),
                    i,
                    desc,
                    material,
                ))
            })
            .collect();
        SubsurfaceLight { objects }
    }

    /// True when no object scatters beneath its surface.
    pub fn is_empty(&self) -> bool {
        self.objects.iter().all(Option::is_none)
    }

    /// The irradiance point cloud of an object (pass 1's result), for tests and tools.
    pub fn cloud(&self, object: usize) -> Option<&PointCloud> {
        Some(&self.objects.get(object)?.as_ref()?.cloud)
    }

    /// Sample counts per translucent object.
    pub fn stats(&self) -> Vec<CloudStats> {
        self.objects
            .iter()
            .enumerate()
            .filter_map(|(object, c)| {
                let c = c.as_ref()?;
                Some(CloudStats {
                    object,
                    samples: c.cloud.samples.len(),
                    area: c.cloud.samples.iter().map(|s| s.area).sum(),
                })
            })
            .collect()
    }

    /// Pass 2: the diffusion radiance leaving `object` at `p` toward `wo` (unit, world),
    /// radiometric, in the lanes of `ctx`. `ng` is the geometric normal, `ns` the shading
    /// normal, both as the mesh orients them (outward); a point seen from inside gives zero.
    pub fn radiance(
        &self,
        object: Option<usize>,
        p: Vec3,
        ng: Vec3,
        ns: Vec3,
        wo: Vec3,
        ctx: &EvalContext,
    ) -> Spectrum {
        let Some(c) = object
            .and_then(|o| self.objects.get(o))
            .and_then(Option::as_ref)
        else {
            return Spectrum::ZERO;
        };
        if !(wo.dot(ng) > 0.0) {
            return Spectrum::ZERO;
        }
        let cos_o = wo.dot(ns).clamp(0.0, 1.0);
        let mo = c.cloud.integrate(p, &c.profile);
        let l = mo * (c.material.transmittance(cos_o) * FRAC_1_PI);
        lanes_from_channels([l[0] as f64, l[1] as f64, l[2] as f64], ctx).sanitized()
    }
}

/// Irradiance samples of one object (or none if it has no area).
fn build_object(
    scene: &Scene,
    accel: &Accel,
    emitters: &Emitters,
    env: Option<&EnvLight>,
    object: usize,
    desc: &Subsurface,
    material: DipoleMaterial,
) -> ObjectCloud {
    let triangles = accel.mesh_of(object).map_or(0, |m| m.indices.len());
    let world: Vec<Option<([Vec3; 3], Vec3)>> = (0..triangles)
        .map(|k| accel.world_triangle(object, k))
        .collect();
    let areas: Vec<f32> = world
        .iter()
        .map(|t| t.map_or(0.0, |(_, n)| 0.5 * n.length()))
        .collect();
    let total: f32 = areas.iter().filter(|a| a.is_finite()).sum();
    let points = if desc.points > 0 {
        desc.points as usize
    } else {
        let l = material.mean_free_path_scene();
        ((total / (l * l)) as usize).clamp(MIN_AUTO_POINTS, MAX_AUTO_POINTS)
    };
    let seed = CLOUD_SEED ^ mix64(object as u64);
    let placed = place_samples(&areas, points, seed, |t, u, v| {
        let (tri, n) = world[t]?;
        let p = tri[0] * (1.0 - u - v) + tri[1] * u + tri[2] * v;
        // The tracer's own shading normal (interpolated vertex normals, oriented with the
        // face): the same normal a camera ray hitting this point would see.
        let (ng, ns, _) = accel.shading(object, t, u, v, n);
        Some((p, ng, ns))
    });
    let lights: Vec<Spectrum> = scene
        .lights
        .iter()
        .map(|l| EvalContext::RGB.light(&l.color))
        .collect();
    let samples: Vec<IrradianceSample> = placed
        .into_par_iter()
        .enumerate()
        .filter_map(|(i, (point, area))| {
            let (p, ng, ns) = point?;
            let mut rng = Rng::new(seed, i as u64);
            let e = transmitted_irradiance(
                scene, accel, emitters, env, &lights, &material, p, ng, ns, &mut rng,
            );
            Some(IrradianceSample { p, n: ns, area, e })
        })
        .collect();
    ObjectCloud {
        profile: ProfileTable::new(&material, PROFILE_ENTRIES),
        cloud: PointCloud::new(samples, desc.max_solid_angle),
        material,
    }
}

/// E_t at a surface point: the irradiance from every light that reaches it from outside,
/// each direction weighted by the Fresnel transmittance into the medium. RGB, radiometric
/// (the convention's scale is applied with the rest of the path's radiance).
#[allow(clippy::too_many_arguments)]
fn transmitted_irradiance(
    scene: &Scene,
    accel: &Accel,
    emitters: &Emitters,
    env: Option<&EnvLight>,
    light_colors: &[Spectrum],
    material: &DipoleMaterial,
    p: Vec3,
    ng: Vec3,
    ns: Vec3,
    rng: &mut Rng,
) -> Spectrum {
    let mut e = Spectrum::ZERO;
    for (light, color) in scene.lights.iter().zip(light_colors) {
        let Some(inc) = light.incidence(p, *color) else {
            continue;
        };
        let cos = inc.wi.dot(ns);
        if !(cos > 0.0) || !(inc.wi.dot(ng) > 0.0) {
            continue;
        }
        let o = accel.offset(p, ng, inc.wi);
        let tmax = if inc.distance.is_finite() {
            (inc.distance - (o - p).length()) * (1.0 - 1e-4)
        } else {
            f32::INFINITY
        };
        if tmax > 0.0 && accel.occluded(&Ray::new(o, inc.wi, tmax)) {
            continue;
        }
        e += inc.scale * (cos * material.transmittance(cos));
    }
    if !emitters.is_empty() {
        let mut area = Spectrum::ZERO;
        for k in 0..AREA_SAMPLES {
            // Stratified light selection across the samples of one point.
            let u_sel = (k as f32 + rng.uniform()) / AREA_SAMPLES as f32;
            let Some(ls) = emitters.sample(accel, p, u_sel, rng.uniform2()) else {
                continue;
            };
            let cos = ls.wi.dot(ns);
            if !(cos > 0.0) || !(ls.wi.dot(ng) > 0.0) || ls.le.is_black() || !(ls.pdf > 0.0) {
                continue;
            }
            let o = accel.offset(p, ng, ls.wi);
            let target = accel.offset(ls.p, ls.n, o - ls.p);
            if accel.occluded(&Ray::new(o, target - o, 1.0 - 1e-4)) {
                continue;
            }
            area += ls.le * (cos * material.transmittance(cos) / ls.pdf);
        }
        e += area * (1.0 / AREA_SAMPLES as f32);
    }
    if let Some(env) = env {
        let mut sky = Spectrum::ZERO;
        for k in 0..ENV_SAMPLES {
            let u_sel = (k as f32 + rng.uniform()) / ENV_SAMPLES as f32;
            let Some(es) = env.sample(u_sel, rng.uniform2()) else {
                continue;
            };
            let cos = es.wi.dot(ns);
            if !(cos > 0.0) || !(es.wi.dot(ng) > 0.0) {
                continue;
            }
            let le = env.env.radiance(es.wi, &EvalContext::RGB);
            if le.is_black() {
                continue;
            }
            let o = accel.offset(p, ng, es.wi);
            if accel.occluded(&Ray::new(o, es.wi, f32::INFINITY)) {
                continue;
            }
            sky += le * (cos * material.transmittance(cos) / es.pdf);
        }
        e += sky * (1.0 / ENV_SAMPLES as f32);
    }
    e.sanitized()
}
