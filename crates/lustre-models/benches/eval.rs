//! eval() throughput per model: evaluations per second over a fixed set of 1024 direction
//! pairs in the upper hemisphere (the same pairs for every model; deterministic).
//!
//! Run: `cargo bench -p lustre-models --bench eval` (figures in docs/models.md).

use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};
use lustre_core::brdf::{EvalContext, ParamSet, ParamValue};
use lustre_core::math::Vec3;
use lustre_core::sampling::{cosine_hemisphere, Rng};
use std::time::Duration;

const PAIRS: usize = 1024;

fn pairs() -> Vec<(Vec3, Vec3)> {
    let mut rng = Rng::new(2024, 7);
    (0..PAIRS)
        .map(|_| {
            (
                cosine_hemisphere(rng.uniform2()),
                cosine_hemisphere(rng.uniform2()),
            )
        })
        .collect()
}

fn eval_per_model(c: &mut Criterion) {
    let pairs = pairs();
    let ctx = EvalContext::RGB;
    let t = |s: &str| ParamValue::Text(s.into());
    // Every registered model with its defaults, plus the microfacet variants worth comparing.
    let mut cases: Vec<(String, ParamSet)> = lustre_models::REGISTRY
        .iter()
        .filter(|m| !lustre_models::measured::needs_file(m))
        .map(|m| (m.key.to_string(), ParamSet::new()))
        .collect();
    cases.push((
        "cook_torrance/ggx+smith".into(),
        ParamSet::new()
            .with("distribution", t("ggx"))
            .with("shadowing", t("smith")),
    ));
    cases.push((
        "cook_torrance/gaussian".into(),
        ParamSet::new().with("distribution", t("gaussian")),
    ));
    cases.push((
        "cook_torrance/schlick".into(),
        ParamSet::new().with("fresnel", t("schlick")),
    ));
    cases.push((
        "conductor/beckmann".into(),
        ParamSet::new().with("distribution", t("beckmann")),
    ));
    cases.push((
        "oren_nayar/qualitative".into(),
        ParamSet::new().with("form", t("qualitative")),
    ));

    let mut group = c.benchmark_group("eval");
    group.throughput(Throughput::Elements(PAIRS as u64));
    group.warm_up_time(Duration::from_millis(500));
    group.measurement_time(Duration::from_secs(2));
    group.sample_size(20);
    for (name, params) in &cases {
        let key = name.split('/').next().unwrap();
        let model = lustre_models::find(key)
            .unwrap()
            .instantiate(params)
            .unwrap()
            .brdf;
        group.bench_function(name.as_str(), |b| {
            b.iter(|| {
                let mut acc = 0.0f32;
                for &(wo, wi) in &pairs {
                    acc += model.eval(black_box(wo), black_box(wi), &ctx)[0];
                }
                acc
            })
        });
    }
    group.finish();
}

criterion_group!(benches, eval_per_model);
criterion_main!(benches);
