//! The environment as the integrators see it: sampling a direction toward it and the
//! density of that strategy for a direction that BRDF sampling found (the other half of
//! multiple importance sampling).
//!
//! An equirectangular map is sampled by importance, as pbrt-v4's `ImageInfiniteLight`
//! does (pbrt-v3 section 14.2.4): a piecewise-constant 2D distribution over (u, v) whose
//! cells weigh each texel's luminance by sin(theta) at its row's centre, because a row of
//! texels near a pole covers less solid angle. A sample draws (u, v) from it in O(log n)
//! (two binary searches), and the density per solid angle is
//! p(w) = p(u, v) / (2 pi^2 sin theta), theta = pi v. A constant environment is sampled
//! uniformly over the sphere (its importance is the same everywhere).
//!
//! The sun of a sky is a disc of 0.27 degrees that a map cannot hold, so it is a second
//! strategy: a direction drawn uniformly in the cone it subtends (pbrt-v3 section 14.2.2).
//! One light sample picks the sun with probability proportional to its share of the
//! environment's power (kept within [0.05, 0.95] so neither strategy starves), and the
//! density of a direction is the mixture of both strategies' densities, so the estimator
//! stays unbiased wherever either can produce the direction.

use glam::{Vec2, Vec3};
use lustre_core::distribution::Distribution2D;
use lustre_core::environment::{direction_of_uv, uv_of_direction, EnvSource, Environment};
use lustre_core::math::Frame;
use lustre_core::sampling::{uniform_sphere, UNIFORM_SPHERE_PDF};
use lustre_core::spectrum::Rgb;
use std::f32::consts::PI;

/// An environment with its sampling tables.
#[derive(Debug)]
pub struct EnvLight<'a> {
    pub env: &'a Environment,
    /// The map's distribution (None: a constant, sampled uniformly).
    dist: Option<Distribution2D>,
    /// Probability that a light sample goes to the sun.
    p_sun: f32,
    /// The sun's direction in world space and its frame.
    sun: Option<(Frame, f32)>,
}

/// A direction sampled toward the environment.
#[derive(Clone, Copy, Debug)]
pub struct EnvSample {
    /// Unit world direction from the shading point toward the environment.
    pub wi: Vec3,
    /// Density per unit solid angle of the whole strategy (both parts of the mixture).
    pub pdf: f32,
}

/// The map's sampling weights: luminance x sin(theta) at each row's centre.
pub fn map_weights(map: &lustre_core::environment::EnvMap) -> Vec<f32> {
    let (w, h) = (map.width as usize, map.height as usize);
    let mut out = Vec::with_capacity(w * h);
    for y in 0..h {
        let sin_theta = (PI * (y as f32 + 0.5) / h as f32).sin();
        out.extend(
            map.texels[y * w..(y + 1) * w]
                .iter()
                .map(|t| Rgb(*t).luminance().max(0.0) * sin_theta),
        );
    }
    out
}

impl<'a> EnvLight<'a> {
    pub fn new(env: &'a Environment) -> EnvLight<'a> {
        let (dist, map_power) = match &env.source {
            EnvSource::Constant(rgb) => (None, rgb.luminance().max(0.0) * 4.0 * PI),
            EnvSource::Map(map) => {
                let weights = map_weights(map);
                let power: f64 = (0..map.height)
                    .map(|y| {
                        let row =
                            &map.texels[(y * map.width) as usize..((y + 1) * map.width) as usize];
                        let s: f64 = row.iter().map(|t| Rgb(*t).luminance() as f64).sum();
                        s * map.texel_solid_angle(y) as f64
                    })
                    .sum();
                (
                    Some(Distribution2D::new(
                        &weights,
                        map.width as usize,
                        map.height as usize,
                    )),
                    power as f32,
                )
            }
        };
        let sun = env.sun.and_then(|s| {
            let d = env.to_world(s.direction).normalize_or_zero();
            (d != Vec3::ZERO && s.angular_radius > 0.0 && s.radiance.luminance() > 0.0)
                .then(|| (Frame::from_normal(d), s.one_minus_cos()))
        });
        let p_sun = match (&sun, env.sun) {
            (Some(_), Some(s)) => {
                let sun_power = s.radiance.luminance() * s.solid_angle();
                let total = sun_power + map_power;
                if map_power > 0.0 && total.is_finite() {
                    (sun_power / total).clamp(0.05, 0.95)
                } else {
                    1.0
                }
            }
            _ => 0.0,
        };
        EnvLight {
            env,
            dist,
            p_sun,
            sun,
        }
    }

    /// Whether light samples toward the environment are worth drawing: a map or a sun. A
    /// constant environment is left to BRDF sampling alone, which is already proportional
    /// to everything but the (constant) radiance; its light-sampling density then counts
    /// as 0 in the MIS weights (pbrt-v4's "incomplete pdf" of its uniform infinite light),
    /// so a white furnace has no variance at all.
    pub fn is_sampled(&self) -> bool {
        self.dist.is_some() || self.sun.is_some()
    }

    /// The density per solid angle with which the map (or constant) part draws `wi`.
    fn map_pdf(&self, wi: Vec3) -> f32 {
        match &self.dist {
            None => UNIFORM_SPHERE_PDF,
            Some(d) => {
                let m = self.env.to_map(wi);
                let sin_theta = (1.0 - m.y * m.y).max(0.0).sqrt();
                if !(sin_theta > 0.0) {
                    return 0.0;
                }
                d.pdf(uv_of_direction(m)) / (2.0 * PI * PI * sin_theta)
            }
        }
    }

    fn sun_pdf(&self, wi: Vec3) -> f32 {
        match &self.sun {
            Some((f, one_minus_cos)) => {
                let diff = (wi - f.n).length_squared();
                if 0.5 * diff <= *one_minus_cos {
                    1.0 / (2.0 * PI * one_minus_cos)
                } else {
                    0.0
                }
            }
            None => 0.0,
        }
    }

    /// The density per solid angle with which [`EnvLight::sample`] produces world `wi`.
    pub fn pdf(&self, wi: Vec3) -> f32 {
        (1.0 - self.p_sun) * self.map_pdf(wi) + self.p_sun * self.sun_pdf(wi)
    }

    /// Draw a direction: `u_sel` chooses sun or map (and is reused, rescaled), `u` the
    /// direction.
    pub fn sample(&self, u_sel: f32, u: Vec2) -> Option<EnvSample> {
        let wi = if u_sel < self.p_sun {
            let (f, one_minus_cos) = self.sun.as_ref()?;
            let cos_t = 1.0 - u.x * one_minus_cos;
            let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
            let phi = 2.0 * PI * u.y;
            f.to_world(Vec3::new(sin_t * phi.cos(), sin_t * phi.sin(), cos_t))
                .normalize()
        } else {
            match &self.dist {
                None => uniform_sphere(u),
                Some(d) => {
                    let (uv, pdf_uv) = d.sample(u);
                    if !(pdf_uv > 0.0) {
                        return None;
                    }
                    self.env.to_world(direction_of_uv(uv))
                }
            }
        };
        let pdf = self.pdf(wi);
        (pdf > 0.0 && pdf.is_finite() && wi.is_finite()).then_some(EnvSample { wi, pdf })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use lustre_core::brdf::EvalContext;
    use lustre_core::environment::{EnvMap, SunDisc, Up};
    use lustre_core::sampling::Rng;
    use lustre_models::special::chi2_cdf;
    use std::sync::Arc;

    /// The mass of `pdf` over the world bin z in [z0, z1], phi in [p0, p1] by an n x n
    /// midpoint rule in (z, phi) (equal-area coordinates: d omega = dz dphi).
    fn bin_mass(pdf: &dyn Fn(Vec3) -> f64, z0: f64, z1: f64, p0: f64, p1: f64, n: usize) -> f64 {
        let mut sum = 0.0;
        for i in 0..n {
            let z = z0 + (z1 - z0) * (i as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).max(0.0).sqrt();
            for j in 0..n {
                let phi = p0 + (p1 - p0) * (j as f64 + 0.5) / n as f64;
                sum += pdf(Vec3::new(
                    (r * phi.cos()) as f32,
                    (r * phi.sin()) as f32,
                    z as f32,
                ));
            }
        }
        sum * (z1 - z0) * (p1 - p0) / (n * n) as f64
    }

    fn test_map() -> Environment {
        // A smooth gradient, a bright blob and a dark band: every kind of cell.
        let map = EnvMap::from_fn(64, 32, 1, |d| {
            let blob = (-(d - Vec3::new(0.6, 0.3, -0.7).normalize()).length_squared() * 20.0).exp();
            let band = if d.y.abs() < 0.1 { 0.0 } else { 1.0 };
            [
                0.2 + 5.0 * blob,
                0.1 + 0.3 * d.y.max(0.0) + 5.0 * blob,
                band * 0.5,
            ]
        });
        let mut env = Environment::new("test", EnvSource::Map(Arc::new(map)));
        env.orient(Up::Z, 0.7);
        env
    }

    fn with_sun(mut env: Environment) -> Environment {
        env.sun = Some(SunDisc {
            direction: Vec3::new(0.3, 0.8, 0.2).normalize(),
            angular_radius: 0.05,
            radiance: Rgb([300.0, 280.0, 250.0]),
        });
        env
    }

    /// The density over the whole sphere is 1, by cubature in (theta, phi) of world space.
    #[test]
    fn the_pdf_integrates_to_one_over_the_sphere() {
        for env in [
            test_map(),
            with_sun(test_map()),
            Environment::constant(Rgb::WHITE),
        ] {
            let light = EnvLight::new(&env);
            // The map part over the whole sphere; the sun's cone (too small for the grid) by
            // a fine grid over its own cap.
            let map_only = |w: Vec3| ((1.0 - light.p_sun) * light.map_pdf(w)) as f64;
            let mut total = bin_mass(&map_only, -1.0, 1.0, 0.0, 2.0 * std::f64::consts::PI, 1500);
            if let Some((f, one_minus_cos)) = light.sun {
                let sun_only = |w: Vec3| (light.p_sun * light.sun_pdf(f.to_world(w))) as f64;
                let z0 = 1.0 - 1.5 * one_minus_cos as f64;
                total += bin_mass(&sun_only, z0, 1.0, 0.0, 2.0 * std::f64::consts::PI, 600);
            }
            assert!((total - 1.0).abs() < 2e-3, "{}: {total}", env.label);
        }
    }

    /// Sampled directions follow the density: chi-square over 16 x 32 bins of world
    /// (cos theta, phi), expected counts from cubature of the pdf.
    #[test]
    fn sampled_directions_follow_the_pdf_chi_square() {
        let mut plain = test_map();
        plain.orient(Up::Y, 0.0);
        plain.label = "plain".into();
        let mut sunny = with_sun(test_map());
        sunny.label = "sunny".into();
        for env in [plain, test_map(), sunny] {
            let light = EnvLight::new(&env);
            const TB: usize = 16;
            const PB: usize = 32;
            const N: usize = 400_000;
            let mut observed = vec![0f64; TB * PB];
            let mut rng = Rng::new(17, 3);
            let bin = |w: Vec3| {
                let t = (((w.z.clamp(-1.0, 1.0) + 1.0) * 0.5 * TB as f32) as usize).min(TB - 1);
                let mut phi = w.y.atan2(w.x);
                if phi < 0.0 {
                    phi += 2.0 * PI;
                }
                let p = ((phi / (2.0 * PI) * PB as f32) as usize).min(PB - 1);
                t * PB + p
            };
            for _ in 0..N {
                let u_sel = rng.uniform();
                if let Some(s) = light.sample(u_sel, rng.uniform2()) {
                    assert!((s.wi.length() - 1.0).abs() < 1e-4);
                    observed[bin(s.wi)] += 1.0;
                }
            }
            let mut expected = vec![0f64; TB * PB];
            let map_only = |w: Vec3| ((1.0 - light.p_sun) * light.map_pdf(w)) as f64;
            for t in 0..TB {
                let z0 = -1.0 + 2.0 * t as f64 / TB as f64;
                let z1 = -1.0 + 2.0 * (t + 1) as f64 / TB as f64;
                for p in 0..PB {
                    let p0 = 2.0 * std::f64::consts::PI * p as f64 / PB as f64;
                    let p1 = 2.0 * std::f64::consts::PI * (p + 1) as f64 / PB as f64;
                    expected[t * PB + p] = bin_mass(&map_only, z0, z1, p0, p1, 24) * N as f64;
                }
            }
            if let Some((f, one_minus_cos)) = light.sun {
                // The sun's cone may straddle bins: its share spread over them by a fine
                // equal-area grid over its cap (in the sun's frame).
                let n = 400;
                let cell = light.p_sun as f64 * N as f64 / (n * n) as f64;
                for i in 0..n {
                    let z = 1.0 - one_minus_cos * (i as f32 + 0.5) / n as f32;
                    let r = (1.0 - z * z).max(0.0).sqrt();
                    for j in 0..n {
                        let phi = 2.0 * PI * (j as f32 + 0.5) / n as f32;
                        let w = f.to_world(Vec3::new(r * phi.cos(), r * phi.sin(), z));
                        expected[bin(w)] += cell;
                    }
                }
            }
            let (mut chsq, mut dof, mut pooled_o, mut pooled_e) = (0f64, 0usize, 0f64, 0f64);
            for i in 0..TB * PB {
                if expected[i] < 5.0 {
                    pooled_o += observed[i];
                    pooled_e += expected[i];
                } else {
                    let d = observed[i] - expected[i];
                    chsq += d * d / expected[i];
                    dof += 1;
                }
            }
            if pooled_e > 0.0 {
                chsq += (pooled_o - pooled_e).powi(2) / pooled_e.max(5.0);
                dof += 1;
            }
            let p_value = 1.0 - chi2_cdf(chsq, (dof - 1) as f64);
            assert!(
                p_value > 1e-3,
                "{}: chi2 {chsq:.1}, dof {dof}, p {p_value:e}",
                env.label
            );
        }
    }

    /// A black map with one bright texel: every sample falls inside that texel's solid
    /// angle, with the density 1 / (that solid angle).
    #[test]
    fn one_bright_texel_is_sampled_inside_its_solid_angle() {
        let (w, h) = (32u32, 16u32);
        let (tx, ty) = (21u32, 5u32);
        let mut texels = vec![[0.0f32; 3]; (w * h) as usize];
        texels[(ty * w + tx) as usize] = [50.0, 40.0, 30.0];
        let map = Arc::new(EnvMap::new(w, h, texels));
        let mut env = Environment::new("one", EnvSource::Map(map.clone()));
        env.orient(Up::Y, 1.1);
        let light = EnvLight::new(&env);
        let omega = map.texel_solid_angle(ty);
        let mut rng = Rng::new(1, 1);
        for _ in 0..20_000 {
            let s = light.sample(rng.uniform(), rng.uniform2()).unwrap();
            let local = env.to_map(s.wi);
            assert_eq!(map.texel_index(local), (ty * w + tx) as usize, "{:?}", s.wi);
            // Inside the texel the density varies with 1 / sin(theta) around 1 / omega.
            assert!(
                (s.pdf * omega - 1.0).abs() < 0.12,
                "pdf {} vs 1/omega {}",
                s.pdf,
                1.0 / omega
            );
            assert!(env.radiance(s.wi, &EvalContext::RGB)[0] == 50.0);
        }
    }
}
