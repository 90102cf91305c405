//! A model's `eval_lanes` against its `eval`, bit for bit (test-only).
//!
//! [`check`] evaluates a model at batches of eight random direction pairs, in RGB mode and
//! in a spectral context, with random lane masks, and requires each active lane to hold
//! `eval`'s bits and each inactive lane zero. The pairs are drawn to reach every branch of
//! the models with a lane form: both hemispheres, grazing and horizon directions (z = 0 and
//! z = -0), mirror pairs and near-mirror pairs (the highlight's peak, where powf's argument
//! is near 1), a direction with itself and with its opposite, and unnormalised vectors.

use lustre_core::brdf::{Brdf, EvalContext};
use lustre_core::lanes::{M8, V8};
use lustre_core::math::{reflect, Vec3};
use lustre_core::sampling::Rng;
use lustre_core::spectrum::{Spectrum, Wavelengths};

/// Eight pairs per batch.
const LANES: usize = lustre_core::lanes::LANES;

/// A unit direction, uniform on the sphere.
fn sphere(rng: &mut Rng) -> Vec3 {
    let z = 2.0 * rng.uniform() - 1.0;
    let phi = 2.0 * std::f32::consts::PI * rng.uniform();
    let r = (1.0 - z * z).max(0.0).sqrt();
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

/// A view direction: mostly above the surface, some grazing, on the horizon or below.
fn view(rng: &mut Rng) -> Vec3 {
    let w = sphere(rng);
    match (rng.uniform() * 16.0) as u32 {
        0 => Vec3::new(w.x, w.y, 0.0),
        1 => Vec3::new(w.x, w.y, -0.0),
        2 => Vec3::new(w.x, w.y, 1e-4 * w.z.abs()).normalize(),
        3 => w,
        4 => w * (0.5 + rng.uniform()),
        _ => Vec3::new(w.x, w.y, w.z.abs()),
    }
}

/// An incident direction for the view `wo`: its mirror, near it, `wo` itself, its
/// opposite, or a view-like direction of its own.
fn incident(rng: &mut Rng, wo: Vec3) -> Vec3 {
    let mirror = reflect(wo, Vec3::Z);
    match (rng.uniform() * 8.0) as u32 {
        0 => mirror,
        1 | 2 => (mirror + sphere(rng) * (0.1 * rng.uniform()).powi(2)).normalize(),
        3 => wo,
        4 => -wo,
        _ => view(rng),
    }
}

fn bits(s: Spectrum) -> [u32; 4] {
    s.0.map(f32::to_bits)
}

/// `batches` batches of eight pairs for `m` in each context; panics at the first lane that
/// differs, naming `label`.
pub fn check(m: &dyn Brdf, rng: &mut Rng, batches: usize, label: &str) {
    let contexts = [
        EvalContext::RGB,
        EvalContext::spectral(Wavelengths([412.0, 498.0, 575.0, 690.0])),
    ];
    for ctx in &contexts {
        for batch in 0..batches {
            let wo: [Vec3; LANES] = std::array::from_fn(|_| view(rng));
            let wi: [Vec3; LANES] = std::array::from_fn(|l| incident(rng, wo[l]));
            let active = match batch % 4 {
                0 => M8::ALL,
                _ => {
                    let on: [bool; LANES] = std::array::from_fn(|_| rng.uniform() < 0.7);
                    M8::from_fn(|l| on[l])
                }
            };
            let lanes = |v: &[Vec3; LANES]| V8 {
                x: lustre_core::lanes::F8(v.map(|v| v.x)),
                y: lustre_core::lanes::F8(v.map(|v| v.y)),
                z: lustre_core::lanes::F8(v.map(|v| v.z)),
            };
            let f = m.eval_lanes(&lanes(&wo), &lanes(&wi), active, ctx);
            for l in 0..LANES {
                let want = if active.is_set(l) {
                    m.eval(wo[l], wi[l], ctx)
                } else {
                    Spectrum::ZERO
                };
                assert_eq!(
                    bits(f.get(l)),
                    bits(want),
                    "{label}: lane {l} (active {}), wo {:?}, wi {:?}, {:?}: {:?} against {:?}",
                    active.is_set(l),
                    wo[l],
                    wi[l],
                    ctx.mode,
                    f.get(l),
                    want
                );
            }
        }
    }
}

/// One textured parameter of [`check_values`]: its name, whether it is a colour, and the
/// range its random lane values are drawn from.
pub struct LaneParam<'a> {
    pub name: &'a str,
    pub colour: bool,
    pub range: (f64, f64),
}

/// `eval_lanes_with` of the model `info` builds from `base` against the model `set_slot`
/// makes from each lane's values: `batches` batches of eight random direction pairs, each
/// lane with values of `params` of its own, random lane masks; panics at the first lane
/// whose bits differ from that model's `eval` (RGB mode), naming `label`.
pub fn check_values(
    info: &lustre_core::brdf::ModelInfo,
    base: &lustre_core::brdf::ParamSet,
    params: &[LaneParam],
    rng: &mut Rng,
    batches: usize,
    label: &str,
) {
    use lustre_core::brdf::{LaneValues, ParamValue};
    use lustre_core::spectrum::{FittedRgb, Rgb};
    let model = (info.build)(base).expect("the base builds").brdf;
    let slots: Vec<u32> = params
        .iter()
        .map(|p| model.param_slot(p.name).expect("a slot"))
        .collect();
    assert!(
        model.takes_lane_values(&slots),
        "{label}: takes lane values"
    );
    let ctx = EvalContext::RGB;
    for batch in 0..batches {
        let wo: [Vec3; LANES] = std::array::from_fn(|_| view(rng));
        let wi: [Vec3; LANES] = std::array::from_fn(|l| incident(rng, wo[l]));
        let active = match batch % 4 {
            0 => M8::ALL,
            _ => {
                let on: [bool; LANES] = std::array::from_fn(|_| rng.uniform() < 0.7);
                M8::from_fn(|l| on[l])
            }
        };
        let mut values: Vec<LaneValues> = slots.iter().map(|&s| LaneValues::new(s)).collect();
        for (v, p) in values.iter_mut().zip(params) {
            let (lo, hi) = p.range;
            for lane in v.lanes.iter_mut() {
                let mut draw = || lo + (hi - lo) * rng.uniform_f64();
                *lane = if p.colour {
                    [draw(), draw(), draw()]
                } else {
                    [draw(), 0.0, 0.0]
                };
            }
        }
        let lanes = |v: &[Vec3; LANES]| V8 {
            x: lustre_core::lanes::F8(v.map(|v| v.x)),
            y: lustre_core::lanes::F8(v.map(|v| v.y)),
            z: lustre_core::lanes::F8(v.map(|v| v.z)),
        };
        let f = model.eval_lanes_with(&lanes(&wo), &lanes(&wi), active, &values, &ctx);
        for l in 0..LANES {
            let want = if active.is_set(l) {
                // The point-material path's model: the load-time one, its slots set.
                let mut point = (info.build)(base).expect("the base builds").brdf;
                let only = std::sync::Arc::get_mut(&mut point).expect("unshared");
                for ((v, &slot), p) in values.iter().zip(&slots).zip(params) {
                    let x = v.lanes[l];
                    let value = if p.colour {
                        ParamValue::Fitted(FittedRgb::rgb_mode(Rgb(x.map(|c| c as f32))))
                    } else {
                        ParamValue::Float(x[0])
                    };
                    assert!(only.set_slot(slot, &value), "{label}: set_slot");
                }
                point.eval(wo[l], wi[l], &ctx)
            } else {
                Spectrum::ZERO
            };
            assert_eq!(
                bits(f.get(l)),
                bits(want),
                "{label}: lane {l} (active {}), wo {:?}, wi {:?}: {:?} against {:?}",
                active.is_set(l),
                wo[l],
                wi[l],
                f.get(l),
                want
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use lustre_core::material::{Lobe, Material};
    use std::sync::Arc;

    fn lobe(key: &str, weight: f32) -> Lobe {
        let info = crate::find(key).expect("registered model");
        Lobe {
            weight,
            brdf: info
                .instantiate(&Default::default())
                .expect("defaults")
                .brdf,
            model: key.to_string(),
        }
    }

    /// A material's lanes sum its lobes' lanes as `eval` sums the lobes: one lobe, several,
    /// and lobes without a lane form of their own (the trait's default).
    #[test]
    fn a_materials_lanes_have_its_evals_bits() {
        let mut rng = Rng::new(23, 1);
        let materials = [
            vec![lobe("phong", 1.0)],
            vec![lobe("lambert", 0.7)],
            vec![lobe("cook_torrance", 1.0)],
            vec![lobe("phong", 0.6), lobe("lambert", 0.4)],
            vec![
                lobe("blinn_phong", 0.3),
                lobe("ward", 0.5),
                lobe("lambert", 0.2),
            ],
        ];
        for lobes in materials {
            let label = format!("{:?}", lobes.iter().map(|l| &l.model).collect::<Vec<_>>());
            let mut m = Material::single("m", "phong", Arc::clone(&lobes[0].brdf));
            m.lobes = lobes;
            check(&m, &mut rng, 200, &label);
        }
    }
}
