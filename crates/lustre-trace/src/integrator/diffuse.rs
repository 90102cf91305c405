//! A material of one Lambertian lobe evaluated at a path vertex without calling its model:
//! the light sample's `eval` and `pdf` and the BRDF sample, each the same bits as the
//! material's own methods (`Material`'s one-lobe sums over its `Brdf::is_lambertian`
//! lobe), from one value of f computed when the render starts. The Cornell box, the
//! teapot's walls and most diffuse scenes are such materials, and their vertices then skip
//! three virtual calls, the lobe choice's loop and the stack traffic around each call.

use glam::{Vec2, Vec3};
use lustre_core::brdf::{BrdfSample, EvalContext};
use lustre_core::material::Material;
use lustre_core::sampling::{cosine_hemisphere, cosine_hemisphere_pdf};
use lustre_core::spectrum::Spectrum;

/// One Lambertian lobe of weight `weight` in a material whose weights sum to `total`
/// (the same number: one lobe), with `f` the material's value above the horizon.
#[derive(Clone, Copy, Debug)]
pub(super) struct DiffuseLobe {
    /// `Material::eval` at any two directions above the horizon: the lobe's value times
    /// its weight.
    f: Spectrum,
    /// The lobe's f without its weight (what the lobe's own `sample` carries).
    lobe_f: Spectrum,
    weight: f32,
    total: f32,
}

impl DiffuseLobe {
    /// The lobe of `m` in the colour context `ctx`, if `m` is one Lambertian lobe of
    /// positive finite weight without textures (a textured material is asked at its hit).
    pub(super) fn of(m: &Material, ctx: &EvalContext) -> Option<DiffuseLobe> {
        let [one] = m.lobes.as_slice() else {
            return None;
        };
        if !(one.brdf.is_lambertian() && one.weight > 0.0 && one.weight.is_finite()) {
            return None;
        }
        // `Material`'s own sum of the weights, so `total` has its bits.
        let total: f32 = m.lobes.iter().map(|l| l.weight).sum();
        let lobe_f = one.brdf.eval(Vec3::Z, Vec3::Z, ctx);
        Some(DiffuseLobe {
            f: lobe_f * one.weight,
            lobe_f,
            weight: one.weight,
            total,
        })
    }

    /// `Material::eval(wo, wi)`.
    #[inline(always)]
    pub(super) fn eval(&self, wo: Vec3, wi: Vec3) -> Spectrum {
        if !(wo.z <= 0.0) && !(wi.z <= 0.0) {
            self.f
        } else {
            Spectrum::ZERO
        }
    }

    /// `Material::pdf(wo, wi)`: the weighted sum of the lobe's (default) pdf over the total.
    #[inline(always)]
    pub(super) fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        let lobe_pdf = if wo.z <= 0.0 || wi.z <= 0.0 {
            0.0
        } else {
            cosine_hemisphere_pdf(wi.z)
        };
        std::iter::once(self.weight * lobe_pdf).sum::<f32>() / self.total
    }

    /// `Material::sample(wo, u)`: the lobe chosen (the only one) with `u.x` stretched back
    /// as `Material` does, then the lobe's default cosine sample and `BrdfSample::at`.
    #[inline(always)]
    pub(super) fn sample(&self, wo: Vec3, u: Vec2) -> Option<BrdfSample> {
        let mut target = u.x * self.total;
        if !(target < self.weight) {
            target -= self.weight;
        }
        let ux = (target / self.weight).clamp(0.0, 0.999_999_94);
        if wo.z <= 0.0 {
            return None;
        }
        let wi = cosine_hemisphere(Vec2::new(ux, u.y));
        if !(wi.z > 0.0) {
            return None;
        }
        // The lobe's pdf (wo and wi are above the horizon here).
        let lobe_pdf = cosine_hemisphere_pdf(wi.z);
        if !(lobe_pdf > 0.0 && lobe_pdf.is_finite()) {
            return None;
        }
        Some(BrdfSample {
            wi,
            f: self.lobe_f * self.weight,
            pdf: self.weight * lobe_pdf / self.total,
            is_delta: false,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use lustre_core::brdf::Brdf;
    use lustre_core::sampling::Rng;
    use lustre_core::spectrum::Rgb;
    use lustre_models::lambert::Lambert;
    use std::sync::Arc;

    fn material(rho: [f32; 3], weight: f32) -> Material {
        let mut m = Material::single(
            "m",
            "lambert",
            Arc::new(Lambert {
                reflectance: Rgb(rho).into(),
            }),
        );
        m.lobes[0].weight = weight;
        m
    }

    fn direction(rng: &mut Rng) -> Vec3 {
        // Both hemispheres, the horizon and the poles included.
        match (rng.uniform() * 8.0) as u32 {
            0 => Vec3::Z,
            1 => Vec3::new(1.0, 0.0, 0.0),
            2 => Vec3::new(0.6, 0.0, -0.8),
            _ => Vec3::new(
                rng.uniform() * 2.0 - 1.0,
                rng.uniform() * 2.0 - 1.0,
                rng.uniform() * 2.0 - 1.0,
            )
            .normalize(),
        }
    }

    #[test]
    fn the_lobe_gives_the_materials_bits() {
        let ctx = EvalContext::RGB;
        let mut rng = Rng::new(24, 7);
        for k in 0..200 {
            let rho = [rng.uniform(), rng.uniform(), rng.uniform()];
            let weight = [1.0, 0.7, 0.3 + rng.uniform()][k % 3];
            let m = material(rho, weight);
            let d = DiffuseLobe::of(&m, &ctx).expect("one Lambert lobe");
            for _ in 0..200 {
                let (wo, wi) = (direction(&mut rng), direction(&mut rng));
                assert_eq!(
                    d.eval(wo, wi).0.map(f32::to_bits),
                    m.eval(wo, wi, &ctx).0.map(f32::to_bits)
                );
                assert_eq!(d.pdf(wo, wi).to_bits(), m.pdf(wo, wi, &ctx).to_bits());
                let u = match rng.uniform() {
                    x if x < 0.05 => Vec2::new(0.999_999_94, 0.0),
                    x if x < 0.1 => Vec2::ZERO,
                    _ => Vec2::new(rng.uniform(), rng.uniform()),
                };
                let (a, b) = (d.sample(wo, u), m.sample(wo, u, &ctx));
                assert_eq!(a.is_some(), b.is_some(), "{wo} {u}");
                if let (Some(a), Some(b)) = (a, b) {
                    assert_eq!(
                        a.wi.to_array().map(f32::to_bits),
                        b.wi.to_array().map(f32::to_bits)
                    );
                    assert_eq!(a.f.0.map(f32::to_bits), b.f.0.map(f32::to_bits));
                    assert_eq!(a.pdf.to_bits(), b.pdf.to_bits());
                    assert_eq!(a.is_delta, b.is_delta);
                }
            }
        }
    }

    #[test]
    fn only_one_lambertian_lobe_qualifies() {
        let ctx = EvalContext::RGB;
        assert!(DiffuseLobe::of(&material([0.5; 3], 0.0), &ctx).is_none());
        let mut two = material([0.5; 3], 0.5);
        two.lobes.push(two.lobes[0].clone());
        assert!(DiffuseLobe::of(&two, &ctx).is_none());
        // A constant diffuse model that does not say it is Lambertian.
        #[derive(Debug)]
        struct Unsaid;
        impl Brdf for Unsaid {
            fn eval(&self, _wo: Vec3, _wi: Vec3, _ctx: &EvalContext) -> Spectrum {
                Spectrum::ONE
            }
            fn lobes(&self) -> lustre_core::brdf::LobeFlags {
                lustre_core::brdf::LobeFlags::DIFFUSE
            }
        }
        let unsaid = Material::single("u", "unsaid", Arc::new(Unsaid));
        assert!(DiffuseLobe::of(&unsaid, &ctx).is_none());
        assert!(DiffuseLobe::of(&material([0.5; 3], 1.0), &ctx).is_some());
    }
}
