//! Wall and CPU time of repeated calls, for the cost examples. The CPU time is that of all
//! the process's threads (Linux's schedstat: the time each thread ran, not the time it
//! waited for a core), which a machine loaded by other work inflates far less than the wall
//! time.

use std::time::Instant;

/// The CPU time of every thread of this process so far, in ns, or None off Linux.
pub fn cpu_ns() -> Option<u64> {
    let mut sum = 0;
    for task in std::fs::read_dir("/proc/self/task").ok()? {
        let stat = std::fs::read_to_string(task.ok()?.path().join("schedstat")).ok()?;
        sum += stat.split_whitespace().next()?.parse::<u64>().ok()?;
    }
    Some(sum)
}

/// The middle value (the upper one of an even count).
pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// One call's wall and CPU time (all threads), in ms, with its result (NaN CPU time off
/// Linux).
pub fn measure<R>(f: impl FnOnce() -> R) -> ((f64, f64), R) {
    let c = cpu_ns();
    let t = Instant::now();
    let r = std::hint::black_box(f());
    let wall = t.elapsed().as_secs_f64() * 1e3;
    let cpu = match (c, cpu_ns()) {
        (Some(a), Some(b)) => (b - a) as f64 * 1e-6,
        _ => f64::NAN,
    };
    ((wall, cpu), r)
}

/// The median wall time and the median CPU time (all threads) of `runs` calls, in ms, after
/// one untimed call when `warm_up`.
pub fn time(runs: usize, warm_up: bool, mut f: impl FnMut()) -> (f64, f64) {
    if warm_up {
        f();
    }
    let (wall, cpu): (Vec<f64>, Vec<f64>) = (0..runs).map(|_| measure(&mut f).0).unzip();
    (median(wall), median(cpu))
}
