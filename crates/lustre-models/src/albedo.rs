//! Reflectance read from a model's own sampler, where it is exact: the delta lobes. The
//! conformance suite and the lab's directional albedo (`lustre_analysis::albedo`) add it to
//! their cubature of the smooth lobes.

use lustre_core::brdf::{Brdf, EvalContext};
use lustre_core::math::{Vec2, Vec3};

/// The reflectance of a model's delta lobes for wo, from the delta samples of a stratified
/// sweep of its sampler. Each delta sample's weight f |cos| / pdf is exact and already
/// divides by the probability of choosing its lobe, so the plain average over all samples
/// is the delta lobes' reflectance. Lobe choice usually reads u.x, so u.x is stratified
/// finely (the count of delta samples is then within 1/2048 of its probability).
pub fn delta_albedo(m: &dyn Brdf, wo: Vec3, ctx: &EvalContext) -> [f64; 3] {
    let (nx, ny) = (2048, 4);
    let mut sum = [0f64; 3];
    for i in 0..nx {
        for j in 0..ny {
            let u = Vec2::new((i as f32 + 0.5) / nx as f32, (j as f32 + 0.5) / ny as f32);
            if let Some(s) = m.sample(wo, u, ctx) {
                if s.is_delta && s.pdf > 0.0 {
                    for (c, v) in sum.iter_mut().enumerate() {
                        *v += (s.f[c] * s.wi.z.abs() / s.pdf) as f64;
                    }
                }
            }
        }
    }
    sum.map(|v| v / (nx * ny) as f64)
}
