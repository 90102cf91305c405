#!/usr/bin/env python3
"""Render the area-lit Cornell box with Lustre and with Mitsuba 3 and compare time and image.

The scene is the one of crates/lustre-trace/benches/common/scenes.rs: data/cornell_box.obj
(mm), white/red/green Lambertian paints, the data page's camera (fov 39.31 deg), the quad
light 213..343 x 227..332 at y = 548.7 emitting downward radiance 15 x (1, 0.85, 0.65),
512 x 512, 64 spp, tent filter of radius 1 pixel on both sides.

Integrators: Lustre `direct` = Mitsuba `direct` (one emitter and one BSDF sample, MIS);
Lustre `path` max_depth 8 = Mitsuba `path` max_depth 9 (Mitsuba counts the camera
segment). Russian roulette differs (Lustre after 3 bounces, Mitsuba after rr_depth 5):
both are unbiased, so only the noise differs.

Usage (from the repository root):
    python3 -m venv /tmp/mitsuba-venv && /tmp/mitsuba-venv/bin/pip install mitsuba
    cargo build --release -p lustre-trace --example cornell
    /tmp/mitsuba-venv/bin/python crates/lustre-trace/compare/mitsuba_cornell.py \
        [--variants scalar_rgb llvm_ad_rgb] [--integrators direct path] [--spp 64] \
        [--rounds 3] [--lustre target/release/examples/cornell [another build ...]]

Timing: every renderer renders `--rounds` times, round-robin (Lustre builds, then each
Mitsuba variant), so that load from other processes on a shared machine falls on all of
them alike; medians of wall and CPU time are printed with every round's wall/CPU@load.
Mitsuba's time is `mi.render` only (scene loading and BVH build excluded; its first round
includes Dr.Jit's kernel compilation for llvm_ad_rgb), Lustre's wall time is the `render`
call and its CPU time the whole process. Several `--lustre` binaries (e.g. a build of an
older commit) are timed side by side.

"Matches within noise" is judged on 16 x 16 pixel block means: their RMS difference
(relative to the image mean) Lustre vs Mitsuba is printed next to Mitsuba vs Mitsuba with
another seed, the noise floor.
"""

import argparse
import glob
import os
import resource
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", "..", ".."))
OBJ = os.path.join(ROOT, "data", "cornell_box.obj")
OURS = os.path.join(ROOT, "target", "release", "examples", "cornell")

COLORS = {
    "white": [0.73, 0.73, 0.73],
    "red": [0.63, 0.065, 0.05],
    "green": [0.14, 0.45, 0.09],
}
# Object -> paint, as examples/cornell_box.toml maps them.
PAINT = {
    "floor": "white",
    "light": "white",
    "ceiling": "white",
    "back_wall": "white",
    "right_wall": "green",
    "left_wall": "red",
    "short_block": "white",
    "tall_block": "white",
}
LIGHT = {"y": 548.7, "radiance": 15.0, "color": [1.0, 0.85, 0.65]}


def split_obj(path, out_dir):
    """One triangulated OBJ per object (Mitsuba's loader makes one mesh per file)."""
    verts, objects, name = [], {}, None
    for line in open(path):
        t = line.split()
        if not t or t[0].startswith("#"):
            continue
        if t[0] == "o":
            name = t[1]
            objects[name] = []
        elif t[0] == "v":
            verts.append([float(x) for x in t[1:4]])
        elif t[0] == "f":
            idx = [int(x.split("/")[0]) - 1 for x in t[1:]]
            for k in range(1, len(idx) - 1):
                objects[name].append((idx[0], idx[k], idx[k + 1]))
    files = {}
    for name, faces in objects.items():
        used = sorted({i for f in faces for i in f})
        remap = {old: new + 1 for new, old in enumerate(used)}
        fn = os.path.join(out_dir, name + ".obj")
        with open(fn, "w") as f:
            for i in used:
                f.write("v %r %r %r\n" % tuple(verts[i]))
            for a, b, c in faces:
                f.write("f %d %d %d\n" % (remap[a], remap[b], remap[c]))
        files[name] = fn
    return files


def scene_dict(mi, files, integrator, spp, seed):
    T = mi.ScalarTransform4f
    d = {
        "type": "scene",
        "integrator": (
            {"type": "direct"}
            if integrator == "direct"
            else {"type": "path", "max_depth": 9, "rr_depth": 5}
        ),
        "sensor": {
            "type": "perspective",
            "fov": 39.31,
            "fov_axis": "y",
            "near_clip": 10.0,
            "far_clip": 3000.0,
            "to_world": T().look_at(origin=[278, 273, -800], target=[278, 273, 0], up=[0, 1, 0]),
            "sampler": {"type": "independent", "sample_count": spp, "seed": seed},
            "film": {
                "type": "hdrfilm",
                "width": 512,
                "height": 512,
                "rfilter": {"type": "tent"},
                "pixel_format": "rgb",
            },
        },
        "area_light": {  # not "light": that is an OBJ object's name
            "type": "rectangle",
            # The unit square [-1, 1]^2 (normal +z) scaled to 130 x 105 mm, turned so the
            # normal points down, centred on the light patch.
            "to_world": T()
            .translate([278.0, LIGHT["y"], 279.5])
            .rotate([1, 0, 0], 90)
            .scale([65.0, 52.5, 1.0]),
            "emitter": {
                "type": "area",
                "radiance": {"type": "rgb", "value": [LIGHT["radiance"] * c for c in LIGHT["color"]]},
            },
        },
    }
    for name, fn in files.items():
        d[name] = {
            "type": "obj",
            "filename": fn,
            "face_normals": True,
            "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": COLORS[PAINT[name]]}},
        }
    return d


def cpu_self():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def render_mitsuba(mi, files, integrator, spp, seed):
    """Wall and CPU seconds of mi.render (scene loading and BVH build excluded)."""
    scene = mi.load_dict(scene_dict(mi, files, integrator, spp, seed))
    t, c = time.perf_counter(), cpu_self()
    img = np.array(mi.render(scene, spp=spp, seed=seed))  # np.array forces evaluation
    return time.perf_counter() - t, cpu_self() - c, img[..., :3]


def render_ours(binary, integrator, spp, out):
    """Wall seconds of the render call (as the example prints it) and the process's CPU
    seconds (BVH build, scene load and EXR writing included)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    r = subprocess.run([binary, integrator, str(spp), "512", out], capture_output=True, text=True, check=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    secs = float(r.stdout.split(":")[1].split("s")[0])
    return secs, cpu, r.stdout.strip()


def block_rms(a, b, k=16):
    """RMS difference of k x k block means, relative to the image mean. (Relative to each
    block's own mean, the nearly black blocks of the umbrae would dominate with pure noise.)"""
    h, w = a.shape[0] // k * k, a.shape[1] // k * k
    ba = a[:h, :w].reshape(h // k, k, w // k, k, 3).mean(axis=(1, 3))
    bb = b[:h, :w].reshape(h // k, k, w // k, k, 3).mean(axis=(1, 3))
    return float(np.sqrt(np.mean((ba - bb) ** 2)) / (0.5 * (ba.mean() + bb.mean())))


def median(xs):
    xs = sorted(xs)
    n = len(xs)
    return xs[n // 2] if n % 2 else 0.5 * (xs[n // 2 - 1] + xs[n // 2])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--variants", nargs="+", default=["scalar_rgb", "llvm_ad_rgb"])
    ap.add_argument("--integrators", nargs="+", default=["direct", "path"])
    ap.add_argument("--spp", type=int, default=64)
    ap.add_argument(
        "--lustre",
        nargs="+",
        default=[OURS],
        help="Lustre cornell example binaries to time (e.g. a baseline and the current one)",
    )
    ap.add_argument(
        "--rounds",
        type=int,
        default=3,
        help="renders per renderer, alternated round-robin; medians are reported",
    )
    args = ap.parse_args()
    # Dr.Jit's LLVM backend needs a recent libLLVM (15 fails with "Cannot select fmaximum";
    # Debian's libllvm19 works): use the newest one installed unless the user chose.
    if "DRJIT_LIBLLVM_PATH" not in os.environ:
        found = sorted(glob.glob("/usr/lib/x86_64-linux-gnu/libLLVM.so.1[6-9]*"))
        if found:
            os.environ["DRJIT_LIBLLVM_PATH"] = found[-1]
    import mitsuba as mi

    tmp = tempfile.mkdtemp(prefix="lustre-cbox-")
    files = split_obj(OBJ, tmp)
    print("machine: %d logical CPUs, load average %.1f" % (os.cpu_count(), os.getloadavg()[0]))
    variants = []
    for variant in args.variants:
        try:
            mi.set_variant(variant)
            variants.append(variant)
        except Exception as e:  # e.g. llvm_ad_rgb without libLLVM
            print("  %s: unavailable (%s)" % (variant, e))
    for integ in args.integrators:
        times = {}  # name -> [(wall, cpu, load)]
        images = {}
        for rnd in range(args.rounds):
            # Round-robin, so that a burst of load from other processes hits all renderers.
            for k, binary in enumerate(args.lustre):
                name = "lustre[%d] %s" % (k, os.path.basename(binary))
                out = os.path.join(tmp, "lustre%d_%s.exr" % (k, integ))
                load = os.getloadavg()[0]
                secs, cpu, _ = render_ours(binary, integ, args.spp, out)
                times.setdefault(name, []).append((secs, cpu, load))
                images[name] = out
            for variant in variants:
                mi.set_variant(variant)
                load = os.getloadavg()[0]
                t, c, img = render_mitsuba(mi, files, integ, args.spp, 1)
                times.setdefault("mitsuba " + variant, []).append((t, c, load))
                images["mitsuba " + variant] = img
                if rnd == 0:
                    # The noise floor: the same renderer with another seed.
                    _, _, img2 = render_mitsuba(mi, files, integ, args.spp, 2)
                    images["mitsuba2 " + variant] = img2
                    mi.Bitmap(img).write(os.path.join(tmp, "mitsuba_%s_%s.exr" % (variant, integ)))
        print("%s, %d spp, %d rounds (wall s, CPU s; median, then every round):" % (integ, args.spp, args.rounds))
        for name, ts in times.items():
            print(
                "  %-32s wall %7.2f  CPU %7.2f   | %s"
                % (
                    name,
                    median([t[0] for t in ts]),
                    median([t[1] for t in ts]),
                    "  ".join("%.2f/%.2f@%.1f" % t for t in ts),
                )
            )
        for variant in variants:
            ref = images["mitsuba " + variant]
            print(
                "  image vs mitsuba %s: 16x16-block RMS diff / mean, noise floor (mitsuba seed 1 vs 2) %.4f"
                % (variant, block_rms(images["mitsuba2 " + variant], ref))
            )
            for k in range(len(args.lustre)):
                name = "lustre[%d] %s" % (k, os.path.basename(args.lustre[k]))
                mi.set_variant(variant)
                ours = np.array(mi.Bitmap(images[name]))[..., :3]
                print(
                    "    %-32s %.4f; mean ratio lustre/mitsuba %s"
                    % (
                        name,
                        block_rms(ours, ref),
                        np.round(ours.reshape(-1, 3).mean(0) / ref.reshape(-1, 3).mean(0), 4),
                    )
                )
    print("images in", tmp)


if __name__ == "__main__":
    sys.exit(main())
