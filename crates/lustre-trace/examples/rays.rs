//! Rays per second on one thread: primary (closest hit), shadow (any hit) and incoherent
//! secondary (closest hit) rays on the benchmark scenes, without criterion (quick to build), in CPU time of the tracing thread
//! (`/proc/thread-self/schedstat`, so load from other processes on a shared machine does
//! not count) and in wall time.
//!
//! `cargo run --release -p lustre-trace --example rays -- [rounds] [scene name filter]`
//!
//! The rays are those of `benches/trace.rs`: primary rays through every 4th (sphere grid)
//! or 2nd (Cornell box) pixel centre; shadow rays from their hits to the light; secondary
//! rays from the same hits in cosine-distributed directions about the facing geometric
//! normal (a diffuse bounce: neighbouring rays share no direction, so no coherence).

#[path = "../benches/common/scenes.rs"]
mod scenes;

use lustre_core::math::{Vec2, Vec3};
use lustre_core::scene::Scene;
use lustre_trace::accel::{Accel, Ray};
use std::time::Instant;

/// Nanoseconds this thread has run on a CPU (Linux), or None elsewhere.
fn thread_cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

/// A cosine-distributed direction about the unit normal `n` from two numbers in [0, 1).
fn cosine_direction(n: Vec3, u: f32, v: f32) -> Vec3 {
    let (r, phi) = (u.sqrt(), std::f32::consts::TAU * v);
    let t = if n.x.abs() > 0.9 { Vec3::Y } else { Vec3::X };
    let b1 = n.cross(t).normalize();
    let b2 = n.cross(b1);
    b1 * (r * phi.cos()) + b2 * (r * phi.sin()) + n * (1.0 - u).max(0.0).sqrt()
}

/// A number in [0, 1) from an index and a stream (a 32-bit integer hash: the rays must be
/// the same on every run, and need no statistical quality beyond being scattered).
fn hash01(i: usize, stream: u32) -> f32 {
    let mut x = (i as u32) ^ stream.wrapping_mul(0x9e37_79b9);
    x = (x ^ (x >> 16)).wrapping_mul(0x7feb_352d);
    x = (x ^ (x >> 15)).wrapping_mul(0x846c_a68b);
    x ^= x >> 16;
    (x >> 8) as f32 / (1u32 << 24) as f32
}

/// Seconds every thread of this process has run on a CPU (Linux `/proc/self/stat`, in clock
/// ticks of 1/100 s), or None elsewhere: the BVH build's cost, whatever other processes
/// take of the machine.
fn process_cpu_s() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the parenthesised command name; utime and stime are the 14th and 15th.
    let rest = s.rsplit_once(')')?.1;
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

fn rays_of(scene: &Scene, accel: &Accel) -> (Vec<Ray>, Vec<Ray>, Vec<Ray>) {
    let cam = &scene.camera;
    let step = if cam.width > 1000 { 4 } else { 2 };
    let mut primary = Vec::new();
    for y in (0..cam.height).step_by(step) {
        for x in (0..cam.width).step_by(step) {
            let (o, d) = cam.ray_through(Vec2::new(x as f32 + 0.5, y as f32 + 0.5));
            primary.push(Ray::new(o, d, f32::INFINITY));
        }
    }
    let light = match scene.lights.first().map(|l| l.kind) {
        Some(lustre_core::light::LightKind::Point { position }) => position,
        _ => Vec3::new(278.0, 548.6, 279.5),
    };
    let mut shadow = Vec::new();
    let mut secondary = Vec::new();
    for (i, r) in primary.iter().enumerate() {
        if let Some(h) = accel.intersect(r) {
            let s = accel.surface(r, &h);
            let facing = if s.ng.dot(r.d) > 0.0 { -s.ng } else { s.ng };
            let d = cosine_direction(facing, hash01(i, 1), hash01(i, 2));
            secondary.push(Ray::new(accel.offset(s.p, facing, d), d, f32::INFINITY));
            let t = if scene.lights.is_empty() {
                let u = ((i * 7919) % 101) as f32 / 101.0 - 0.5;
                let v = ((i * 104729) % 97) as f32 / 97.0 - 0.5;
                light + Vec3::new(130.0 * u, 0.0, 105.0 * v)
            } else {
                light
            };
            let o = accel.offset(s.p, s.ng, t - s.p);
            shadow.push(Ray::new(o, t - o, 1.0 - 1e-4));
        }
    }
    (primary, shadow, secondary)
}

/// Median over rounds of (CPU, wall) seconds per call of `f`. Each round repeats `f` until
/// it has run for at least 0.2 s, so that the CPU clock (advanced at scheduler ticks) is
/// read over many ticks.
fn time(rounds: usize, mut f: impl FnMut() -> usize) -> (f64, f64, usize) {
    let mut cpu = Vec::new();
    let mut wall = Vec::new();
    let mut n = 0;
    for _ in 0..rounds {
        let c0 = thread_cpu_ns();
        let t0 = Instant::now();
        let mut reps = 0u32;
        while reps == 0 || t0.elapsed().as_secs_f64() < 0.2 {
            n = std::hint::black_box(f());
            reps += 1;
        }
        wall.push(t0.elapsed().as_secs_f64() / reps as f64);
        if let (Some(a), Some(b)) = (c0, thread_cpu_ns()) {
            cpu.push((b - a) as f64 * 1e-9 / reps as f64);
        }
    }
    let med = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
    };
    (med(&mut cpu), med(&mut wall), n)
}

fn main() {
    let rounds: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    // An optional second argument keeps only the scenes whose name contains it.
    let only = std::env::args().nth(2).unwrap_or_default();
    type MakeScene = fn() -> Scene;
    let cases: Vec<(&str, MakeScene)> = vec![
        ("sphere_grid_instanced", || scenes::sphere_grid(true)),
        ("sphere_grid_flattened", || scenes::sphere_grid(false)),
        ("cornell_box", || scenes::cornell_area(512, 512)),
    ];
    println!(
        "one thread, medians of {rounds} rounds; M rays/s in CPU time (wall time); SIMD level of the ray queries: {:?}",
        lustre_trace::accel::SimdLevel::detect()
    );
    for (name, make) in cases.iter().filter(|(n, _)| n.contains(only.as_str())) {
        let scene = &make();
        let (t0, c0) = (Instant::now(), process_cpu_s());
        let accel = Accel::new(scene);
        let build = t0.elapsed().as_secs_f64();
        let build_cpu = match (c0, process_cpu_s()) {
            (Some(a), Some(b)) => b - a,
            _ => f64::NAN,
        };
        let (primary, shadow, secondary) = rays_of(scene, &accel);
        let (pc, pw, hits) = time(rounds, || {
            primary
                .iter()
                .filter(|r| accel.intersect(r).is_some())
                .count()
        });
        let (sc, sw, blocked) = time(rounds, || {
            shadow.iter().filter(|r| accel.occluded(r)).count()
        });
        let (bc, bw, bounced) = time(rounds, || {
            secondary
                .iter()
                .filter(|r| accel.intersect(r).is_some())
                .count()
        });
        let m = |n: usize, s: f64| n as f64 / s / 1e6;
        println!(
            "{name:24} build {build:7.3} s ({build_cpu:.2} s CPU) | primary {:6.2} ({:6.2}) M/s, {} rays, {hits} hits | shadow {:6.2} ({:6.2}) M/s, {} rays, {blocked} blocked | secondary {:6.2} ({:6.2}) M/s, {} rays, {bounced} hits",
            m(primary.len(), pc),
            m(primary.len(), pw),
            primary.len(),
            m(shadow.len(), sc),
            m(shadow.len(), sw),
            shadow.len(),
            m(secondary.len(), bc),
            m(secondary.len(), bw),
            secondary.len(),
        );
    }
}
