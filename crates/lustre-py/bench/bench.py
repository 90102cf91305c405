"""The Python package's benchmarks (docs/bench-log.md).

    python crates/lustre-py/bench/bench.py eval      # Brdf.eval, N = 10^6, vs the Rust loop
    python crates/lustre-py/bench/bench.py threads   # two renders in two threads vs one
    python crates/lustre-py/bench/bench.py farm      # 1024^2 path-traced frame, 1 and 2 workers
"""

import os
import pathlib
import subprocess
import sys
import tempfile
import threading
import time

import numpy as np

import lustre

ROOT = pathlib.Path(__file__).resolve().parents[3]
CORNELL = ROOT / "examples" / "cornell_box.toml"


def best(f, runs=3):
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return min(times)


def bench_eval():
    n = 10**6
    rng = np.random.default_rng(0)
    wi = rng.normal(size=(n, 3)).astype(np.float32)
    wi /= np.linalg.norm(wi, axis=1, keepdims=True)
    wi[:, 2] = np.abs(wi[:, 2])
    wo = np.roll(wi, 1, axis=0)
    for key, params in [("lambert", {}), ("cook_torrance", {"alpha": 0.2})]:
        m = lustre.Brdf(key, **params)
        t = best(lambda: m.eval(wi, wo))
        threads = os.environ.get("RAYON_NUM_THREADS", "all")
        print(f"python {key}: {n / t:.3e} evals/s ({t:.4f} s, rayon threads {threads})")
        with tempfile.TemporaryDirectory() as d:
            dirs = pathlib.Path(d) / "dirs.f32"
            np.hstack([wi, wo]).astype("<f4").tofile(dirs)
            args = [f"{k}={v}" for k, v in params.items()]
            for _ in range(2):
                r = subprocess.run(
                    ["cargo", "run", "-q", "--locked", "-p", "lustre-render", "--example", "brdf_values", "--",
                     key, dirs, pathlib.Path(d) / "out.f32", *args],
                    cwd=ROOT, capture_output=True, text=True, env={**os.environ, "LUSTRE_TIME": "1"})
            print(f"rust   {key}: {r.stderr.strip()} (scalar loop, one thread)")


def bench_threads():
    # One rayon thread per render: on two cores, two renders at once take about one
    # render's time only if neither holds the GIL while it runs.
    opts = dict(renderer="path", spp=16, width=256, threads=1)
    one = best(lambda: lustre.render(CORNELL, **opts), runs=2)

    def two():
        ts = [threading.Thread(target=lustre.render, args=(CORNELL,), kwargs=opts) for _ in range(2)]
        for t in ts:
            t.start()
        for t in ts:
            t.join()

    both = best(two, runs=2)
    print(f"one render {one:.3f} s; two renders in two threads {both:.3f} s ({both / one:.2f}x one)")
    # Load-independent evidence: a pure-Python thread keeps running while a render runs.
    stop, count = threading.Event(), [0]

    def spin():
        while not stop.is_set():
            count[0] += 1

    spinner = threading.Thread(target=spin)
    spinner.start()
    t = time.perf_counter()
    lustre.render(CORNELL, **opts)
    dt = time.perf_counter() - t
    stop.set()
    spinner.join()
    print(f"a Python thread looped {count[0]:,} times during a {dt:.2f} s render")


def bench_farm():
    from dask.distributed import Client, LocalCluster
    from lustre import farm

    opts = dict(renderer="path", spp=1, width=1024)
    t0 = time.perf_counter()
    single = lustre.render(CORNELL, **opts)
    print(f"single process (rayon, all cores): {time.perf_counter() - t0:.2f} s")
    for workers in (1, 2):
        with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0") as cl, Client(cl) as c:
            farm.render_tiles(c, str(CORNELL), 4, renderer="path", spp=1, width=64)  # warm the workers
            for tiles in (16,):
                t = time.perf_counter()
                img = farm.render_tiles(c, str(CORNELL), tiles, **opts)
                dt = time.perf_counter() - t
                assert img.tobytes() == single.tobytes()
                print(f"{workers} worker(s), {tiles} tiles: {dt:.2f} s (identical bytes)")
            # Per-tile overhead: tiles of one pixel, where rendering costs nothing.
            t = time.perf_counter()
            farm.render_tiles(c, str(CORNELL), 256, renderer="direct", spp=1, width=16, height=16)
            dt = time.perf_counter() - t
            print(f"{workers} worker(s): 256 one-pixel tiles in {dt:.2f} s = {dt / 256 * 1e3:.1f} ms per tile")


if __name__ == "__main__":
    {"eval": bench_eval, "threads": bench_threads, "farm": bench_farm}[sys.argv[1]]()
