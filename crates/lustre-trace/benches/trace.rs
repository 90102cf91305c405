//! Benchmarks: BVH build, rays per second (primary closest-hit and shadow any-hit), and the
//! time per frame of the area-lit Cornell box at 512 x 512, 64 spp (direct and path).
//!
//! `cargo bench -p lustre-trace` (figures go into docs/trace.md). Ray throughput is
//! measured on one thread; the frame times use all of the machine's threads and are
//! one-shot measurements (a frame takes seconds; criterion's minimum of 10 samples would
//! take minutes), printed after criterion's report. `LUSTRE_BENCH_FRAMES=0` skips them.

#[path = "common/scenes.rs"]
mod scenes;

use criterion::{black_box, BenchmarkId, Criterion, Throughput};
use lustre_core::math::Vec2;
use lustre_core::scene::Scene;
use lustre_trace::accel::{Accel, Ray};
use lustre_trace::{render, Integrator};
use std::time::{Duration, Instant};

/// Camera rays through every `step`-th pixel centre.
fn primary_rays(scene: &Scene, step: u32) -> Vec<Ray> {
    let cam = &scene.camera;
    let mut rays = Vec::new();
    for y in (0..cam.height).step_by(step as usize) {
        for x in (0..cam.width).step_by(step as usize) {
            let (o, d) = cam.ray_through(Vec2::new(x as f32 + 0.5, y as f32 + 0.5));
            rays.push(Ray::new(o, d, f32::INFINITY));
        }
    }
    rays
}

/// Shadow rays from the primary hits toward `target(i)`.
fn shadow_rays(
    accel: &Accel,
    primary: &[Ray],
    target: impl Fn(usize) -> lustre_core::math::Vec3,
) -> Vec<Ray> {
    let mut out = Vec::new();
    for (i, r) in primary.iter().enumerate() {
        if let Some(h) = accel.intersect(r) {
            let s = accel.surface(r, &h);
            let t = target(i);
            let o = accel.offset(s.p, s.ng, t - s.p);
            out.push(Ray::new(o, t - o, 1.0 - 1e-4));
        }
    }
    out
}

fn cases() -> Vec<(&'static str, Scene)> {
    vec![
        ("sphere_grid_instanced", scenes::sphere_grid(true)),
        ("sphere_grid_flattened", scenes::sphere_grid(false)),
        ("cornell_box", scenes::cornell_area(512, 512)),
    ]
}

fn bvh_build(c: &mut Criterion) {
    let mut g = c.benchmark_group("bvh_build");
    for (name, scene) in cases() {
        g.throughput(Throughput::Elements(scene.triangle_count() as u64));
        g.bench_function(BenchmarkId::from_parameter(name), |b| {
            b.iter(|| black_box(Accel::new(&scene)))
        });
    }
    g.finish();
}

fn rays(c: &mut Criterion) {
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let mut g = c.benchmark_group("rays_1_thread");
    for (name, scene) in cases() {
        let accel = Accel::new(&scene);
        let step = if scene.camera.width > 1000 { 4 } else { 2 };
        let primary = primary_rays(&scene, step);
        let light = match scene.lights.first() {
            Some(l) => match l.kind {
                lustre_core::light::LightKind::Point { position } => position,
                _ => lustre_core::math::Vec3::new(0.0, 100.0, 0.0),
            },
            // Cornell box: points spread over the light quad.
            None => lustre_core::math::Vec3::new(278.0, 548.6, 279.5),
        };
        let shadow = shadow_rays(&accel, &primary, |i| {
            let u = ((i * 7919) % 101) as f32 / 101.0 - 0.5;
            let v = ((i * 104729) % 97) as f32 / 97.0 - 0.5;
            if scene.lights.is_empty() {
                light + lustre_core::math::Vec3::new(130.0 * u, 0.0, 105.0 * v)
            } else {
                light
            }
        });
        g.throughput(Throughput::Elements(primary.len() as u64));
        g.bench_function(BenchmarkId::new("primary", name), |b| {
            b.iter(|| {
                one.install(|| {
                    primary
                        .iter()
                        .filter(|r| accel.intersect(r).is_some())
                        .count()
                })
            })
        });
        g.throughput(Throughput::Elements(shadow.len() as u64));
        g.bench_function(BenchmarkId::new("shadow", name), |b| {
            b.iter(|| one.install(|| shadow.iter().filter(|r| accel.occluded(r)).count()))
        });
    }
    g.finish();
}

fn frame_times() {
    if std::env::var("LUSTRE_BENCH_FRAMES").as_deref() == Ok("0") {
        return;
    }
    let scene = scenes::cornell_area(512, 512);
    println!(
        "\nframe time, Cornell box 512x512, 64 spp, {} threads (one shot each):",
        rayon::current_num_threads()
    );
    for integrator in [Integrator::Direct, Integrator::Path] {
        let opts = scenes::cornell_options(integrator, 64, 0);
        let t = Instant::now();
        let film = render(&scene, &opts);
        let secs = t.elapsed().as_secs_f64();
        black_box(&film);
        println!(
            "  {integrator:?}: {secs:.2} s ({:.2} M camera samples/s)",
            512.0 * 512.0 * 64.0 / secs / 1e6
        );
    }
}

fn main() {
    let mut c = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4))
        .configure_from_args();
    bvh_build(&mut c);
    rays(&mut c);
    c.final_summary();
    frame_times();
}
