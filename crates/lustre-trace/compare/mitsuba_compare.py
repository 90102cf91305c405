#!/usr/bin/env python3
"""Lustre against Mitsuba 3 (scalar_rgb, llvm_ad_rgb): time at a fixed spp and time to a fixed error.

Every scene is written once as Mitsuba 3 XML and both renderers read that same file (Lustre
through its Mitsuba importer, lustre_scene::formats::mitsuba), so camera, geometry, materials
and lights cannot drift apart:

* cornell_direct, cornell_path: the area-lit Cornell box of mitsuba_cornell.py
  (data/cornell_box.obj in mm, Lambertian paints, the quad light 130 x 105 mm at y = 548.7
  with radiance 15 x (1, 0.85, 0.65)); Mitsuba `direct` / `path` max_depth 9 (Lustre 8
  bounces: the importer subtracts the camera segment);
* copper: the same box with both blocks in rough copper (`roughconductor`, GGX, alpha 0.15,
  eta and k of copper at R, G, B), path traced;
* teapot: the box without its blocks and the Utah teapot (Lustre's tessellation, written by
  examples/mesh_obj.rs with its smooth vertex normals) in orange Lambert, path traced;
* sphere_grid: the benchmark grid of docs/trace.md, 10 x 10 UV spheres of radius 0.45 and
  140 x 70 segments spaced 1.0 (1.93 M triangles; one OBJ written by examples/mesh_obj.rs,
  placed 100 times, so each renderer builds one tree over all of them), camera at (0, 0, 12)
  with a vertical field of view of 45 degrees, at --grid-width x 9/16 of it; the spheres in
  Lambert (0.8, 0.3, 0.2) lit by a 4 x 4 quad light at (5, 5, 10) facing the origin, path
  traced to max_depth 4 (3 bounces: every other ray leaves the grid). Not in the default
  --scenes: its BVH build (reported apart, "build") outweighs its tracing at a small size.

Method (round-robin, so that load from other processes falls on every renderer alike):
  1. a reference per scene: Lustre and one Mitsuba variant (llvm_ad_rgb if it loads) at
     --ref-spp; their agreement (mean ratio, 16x16 block RMS) is printed, and the reference
     is their average;
  2. a warm-up render of every Mitsuba variant on every scene (llvm_ad_rgb's JIT compiles its
     kernels there, so the timed renders are warm);
  3. --seeds rounds: each renderer renders each scene at --spp with the round's seed; wall
     and CPU time are recorded and the MSE of the image against the reference.
The MSE is over pixels and RGB channels, less the reference's own noise (a quarter of the
mean squared difference of the two reference renders, the variance of their average).
Time to error: Monte Carlo MSE falls as 1/spp and time grows as spp, so a renderer reaches
the error E in t(spp) x MSE(spp) / E; E is llvm_ad_rgb's MSE at --spp (or --target-mse), so
llvm_ad_rgb's time to E is its own time at --spp. Wall and CPU times are medians over the
rounds, MSEs means.

Lustre is run as a command template (--lustre-cmd) with {scene} {out} {spp} {seed}
substituted, and --lustre-args appended, so that any build or option of Lustre (a sampler,
a pixel filter, a thread count) is compared without editing this script. Its wall time is the
`trace S s (CPU C s)` line the default command (examples/compare_render.rs) prints: the
rendering with the BVH built beforehand, wall and CPU time of all threads (its `build` line
is reported apart); a command that prints only a `render S s` line (build and tracing) has
that as its wall time and the child process's CPU time, and one that prints neither is timed
as a whole process. Mitsuba's time is mi.render only (scene loading and its BVH build excluded).
Build times are printed apart, per scene and renderer: Lustre's `build S s (CPU C s)` line
(the BVH; medians over the rounds) and Mitsuba's mi.load_file (the file
read, the OBJ parse and its Embree build together, excluded from its render time; once per
scene and variant, at the reference or warm-up render), and within that the Embree build
Mitsuba itself logs ("Embree ready. (took ...)"; its Info log is captured for this and only
its warnings are printed).

Usage (from the repository root; see docs/trace.md):
    python3 -m venv target/mitsuba-venv && target/mitsuba-venv/bin/pip install mitsuba numpy
    cargo build --release -p lustre-trace --example compare_render --example mesh_obj
    target/mitsuba-venv/bin/python crates/lustre-trace/compare/mitsuba_compare.py \\
        [--scenes cornell_direct cornell_path copper teapot sphere_grid] [--size 256] \\
        [--grid-width 480] [--spp 64] \\
        [--seeds 3] [--ref-spp 1024] [--variants scalar_rgb llvm_ad_rgb] \\
        [--lustre-cmd 'target/release/examples/compare_render {scene} {out} --spp {spp} --seed {seed}'] \\
        [--lustre-args '...'] [--json results.json]
"""

import argparse
import glob
import json
import os
import re
import resource
import shlex
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from mitsuba_cornell import COLORS, LIGHT, OBJ, PAINT, ROOT, block_rms, median, split_obj  # noqa: E402

EXAMPLES = os.path.join(ROOT, "target", "release", "examples")
DEFAULT_CMD = os.path.join(EXAMPLES, "compare_render") + " {scene} {out} --spp {spp} --seed {seed}"
SCENES = ["cornell_direct", "cornell_path", "copper", "teapot"]
ALL_SCENES = SCENES + ["sphere_grid"]
# The benchmark grid (docs/trace.md, Benchmarks): sphere radius, segments, grid side.
GRID_SPHERE = (0.45, 140, 70)
GRID_SIDE = 10
# Copper's complex index of refraction at about 650 / 550 / 450 nm (Johnson and Christy 1972,
# as tabulated in pbrt-v3's scenes): eta and k per RGB channel.
COPPER_ETA = [0.200438, 0.924033, 1.10221]
COPPER_K = [3.91295, 2.45285, 2.14219]
TEAPOT_LEVEL = 24
LOG = None  # Mitsuba's captured log (capture_mitsuba_log), set in main


def rgb(name, v):
    return '<rgb name="%s" value="%r, %r, %r"/>' % (name, v[0], v[1], v[2])


def grid_xml(sphere_obj, width, spp):
    """The sphere grid as Mitsuba 3 XML text: GRID_SIDE^2 placements of one sphere OBJ."""
    height = width * 9 // 16
    parts = [
        '<scene version="3.0.0">',
        '<integrator type="path"><integer name="max_depth" value="4"/></integrator>',
        '<sensor type="perspective"><float name="fov" value="45"/>'
        '<string name="fov_axis" value="y"/><float name="near_clip" value="0.1"/>'
        '<float name="far_clip" value="100"/>'
        '<transform name="to_world"><lookat origin="0, 0, 12" target="0, 0, 0" up="0, 1, 0"/></transform>'
        '<sampler type="independent"><integer name="sample_count" value="%d"/></sampler>'
        '<film type="hdrfilm"><integer name="width" value="%d"/><integer name="height" value="%d"/>'
        '<rfilter type="tent"/><string name="pixel_format" value="rgb"/></film></sensor>' % (spp, width, height),
        # The unit square [-1, 1]^2 (normal +z) scaled to 4 x 4, its normal turned toward the
        # origin from (5, 5, 10).
        '<shape type="rectangle"><transform name="to_world"><scale value="2, 2, 1"/>'
        '<lookat origin="5, 5, 10" target="0, 0, 0" up="0, 1, 0"/></transform>'
        '<bsdf type="diffuse">%s</bsdf><emitter type="area">%s</emitter></shape>'
        % (rgb("reflectance", [0, 0, 0]), rgb("radiance", [20.0, 20.0, 20.0])),
    ]
    half = (GRID_SIDE - 1) / 2.0
    for i in range(GRID_SIDE):
        for j in range(GRID_SIDE):
            parts.append(
                '<shape type="obj" id="sphere_%d_%d"><string name="filename" value="%s"/>'
                '<transform name="to_world"><translate value="%r, %r, 0"/></transform>'
                '<bsdf type="diffuse">%s</bsdf></shape>'
                % (i, j, sphere_obj, j - half, i - half, rgb("reflectance", [0.8, 0.3, 0.2]))
            )
    parts.append("</scene>")
    return "\n".join(parts) + "\n"


def scene_xml(kind, files, teapot_obj, size):
    """The scene as Mitsuba 3 XML text (both renderers read it)."""
    integrator = (
        '<integrator type="direct"/>'
        if kind == "cornell_direct"
        else '<integrator type="path"><integer name="max_depth" value="9"/>'
        '<integer name="rr_depth" value="5"/></integrator>'
    )
    parts = [
        '<scene version="3.0.0">',
        integrator,
        '<sensor type="perspective"><float name="fov" value="39.31"/>'
        '<string name="fov_axis" value="y"/><float name="near_clip" value="10"/>'
        '<float name="far_clip" value="3000"/>'
        '<transform name="to_world"><lookat origin="278, 273, -800" target="278, 273, 0" up="0, 1, 0"/></transform>'
        '<sampler type="independent"><integer name="sample_count" value="64"/></sampler>'
        '<film type="hdrfilm"><integer name="width" value="%d"/><integer name="height" value="%d"/>'
        '<rfilter type="tent"/><string name="pixel_format" value="rgb"/></film></sensor>' % (size, size),
        # The unit square [-1, 1]^2 (normal +z) scaled to 130 x 105 mm, turned so the normal
        # points down, centred on the light patch.
        '<shape type="rectangle"><transform name="to_world"><scale value="65, 52.5, 1"/>'
        '<rotate x="1" angle="90"/><translate value="278, %r, 279.5"/></transform>'
        '<bsdf type="diffuse">%s</bsdf><emitter type="area">%s</emitter></shape>'
        % (LIGHT["y"], rgb("reflectance", [0, 0, 0]), rgb("radiance", [LIGHT["radiance"] * c for c in LIGHT["color"]])),
    ]
    for name, fn in files.items():
        if kind == "teapot" and name in ("short_block", "tall_block"):
            continue
        if kind == "copper" and name in ("short_block", "tall_block"):
            bsdf = (
                '<bsdf type="roughconductor"><string name="distribution" value="ggx"/>'
                '<float name="alpha" value="0.15"/>%s%s</bsdf>' % (rgb("eta", COPPER_ETA), rgb("k", COPPER_K))
            )
        else:
            bsdf = '<bsdf type="diffuse">%s</bsdf>' % rgb("reflectance", COLORS[PAINT[name]])
        parts.append(
            '<shape type="obj" id="%s"><string name="filename" value="%s"/>'
            '<boolean name="face_normals" value="true"/>%s</shape>' % (name, fn, bsdf)
        )
    if kind == "teapot":
        # The teapot is z up, about 6.4 x 4 x 3.15 units: turned y up, 55 mm a unit, on the
        # floor in the middle of the box.
        parts.append(
            '<shape type="obj" id="teapot"><string name="filename" value="%s"/>'
            '<transform name="to_world"><rotate x="1" angle="-90"/><scale value="55"/>'
            '<rotate y="1" angle="-30"/><translate value="278, 0, 280"/></transform>'
            '<bsdf type="diffuse">%s</bsdf></shape>' % (teapot_obj, rgb("reflectance", [0.75, 0.42, 0.18]))
        )
    parts.append("</scene>")
    return "\n".join(parts) + "\n"


def cpu_self():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


class Lustre:
    name = "lustre"

    def __init__(self, template, extra):
        self.template = shlex.split(template) + shlex.split(extra)

    def render(self, mi, xml, spp, seed, out):
        cmd = [a.format(scene=xml, out=out, spp=spp, seed=seed) for a in self.template]
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t = time.perf_counter()
        r = subprocess.run(cmd, capture_output=True, text=True)
        wall = time.perf_counter() - t
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        if r.returncode != 0:
            sys.exit("lustre failed (%s):\n%s%s" % (" ".join(cmd), r.stdout, r.stderr))
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        m = re.search(r"^render ([0-9.]+) s", r.stdout, re.M)
        if m:
            wall = float(m.group(1))
        # With the BVH build timed apart, Lustre's times are the tracing's alone, as
        # Mitsuba's are its render's without the load and build.
        tr = re.search(r"^trace ([0-9.]+) s \(CPU ([0-9.]+) s\)", r.stdout, re.M)
        if tr:
            wall, cpu = float(tr.group(1)), float(tr.group(2))
        b = re.search(r"^build ([0-9.]+) s(?: \(CPU ([0-9.]+) s\))?", r.stdout, re.M)
        self.build = float(b.group(1)) if b else float("nan")
        self.build_cpu = float(b.group(2)) if b and b.group(2) else float("nan")
        return wall, cpu, np.array(mi.Bitmap(out), dtype=np.float64)[..., :3]


class Mitsuba:
    def __init__(self, variant, sampler="independent"):
        self.variant = variant
        self.sampler = sampler
        self.name = "mitsuba " + variant + ("" if sampler == "independent" else " " + sampler)
        self.scenes = {}
        self.build = float("nan")
        self.embree = float("nan")

    def render(self, mi, xml, spp, seed, out):
        mi.set_variant(self.variant)
        key = (xml, self.variant)
        if key not in self.scenes:
            if self.sampler != "independent":
                # The same scene with another of Mitsuba's samplers (e.g. its (0,2)-sequence
                # `ldsampler`, the counterpart of Lustre's scrambled Sobol').
                with open(xml) as f:
                    text = f.read().replace('<sampler type="independent">', '<sampler type="%s">' % self.sampler)
                xml = xml[: -len(".xml")] + "." + self.sampler + ".xml"
                with open(xml, "w") as f:
                    f.write(text)
            # Loaded once per scene and variant (a new scene object would make Dr.Jit trace
            # its kernels again); the load's time (file, OBJ parse, Embree build) is kept.
            t = time.perf_counter()
            del LOG.lines[:]
            scene = mi.load_file(xml)
            self.scenes[key] = (scene, time.perf_counter() - t, embree_build_seconds(LOG.lines))
        scene, self.build, self.embree = self.scenes[key]
        t, c = time.perf_counter(), cpu_self()
        img = np.array(mi.render(scene, spp=spp, seed=seed), dtype=np.float64)  # forces evaluation
        return time.perf_counter() - t, cpu_self() - c, img[..., :3]


def embree_build_seconds(lines):
    """Mitsuba's own figure for its BVH build: the last "Embree ready. (took 12.8s)" line."""
    found = float("nan")
    for line in lines:
        m = re.search(r"Embree ready\. \(took ([0-9.]+)(ms|s|m)\)", line)
        if m:
            found = float(m.group(1)) * {"ms": 1e-3, "s": 1.0, "m": 60.0}[m.group(2)]
    return found


def capture_mitsuba_log(mi):
    """Keep Mitsuba's Info lines (they name its build time) and print only its warnings."""

    class Capture(mi.Appender):
        def __init__(self):
            super().__init__()
            self.lines = []

        def append(self, level, text):
            self.lines.append(text)
            if level >= mi.LogLevel.Warn:
                print(text, file=sys.stderr)

        def log_progress(self, *args):
            pass

    capture = Capture()
    logger = mi.logger()
    logger.clear_appenders()
    logger.add_appender(capture)
    logger.set_log_level(mi.LogLevel.Info)
    return capture


def mse(a, b):
    return float(np.mean((a - b) ** 2))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scenes", nargs="+", default=SCENES, choices=ALL_SCENES)
    ap.add_argument("--variants", nargs="+", default=["scalar_rgb", "llvm_ad_rgb"])
    ap.add_argument(
        "--mitsuba-samplers",
        nargs="+",
        default=["independent"],
        help="Mitsuba samplers timed for every variant (e.g. independent ldsampler); list "
        "independent first: the error E is llvm_ad_rgb's with it",
    )
    ap.add_argument("--size", type=int, default=256, help="image width and height")
    ap.add_argument("--grid-width", type=int, default=480, help="sphere_grid's width (height 9/16 of it)")
    ap.add_argument("--spp", type=int, default=64)
    ap.add_argument("--seeds", type=int, default=3, help="timed rounds, one seed each")
    ap.add_argument("--ref-spp", type=int, default=1024)
    ap.add_argument("--target-mse", type=float, help="the error E (default: llvm_ad_rgb's MSE at --spp)")
    ap.add_argument("--lustre-cmd", default=DEFAULT_CMD, help="command template: {scene} {out} {spp} {seed}")
    ap.add_argument("--lustre-args", default="", help="appended to every Lustre command")
    ap.add_argument("--json", help="write every measurement here")
    args = ap.parse_args()
    # Dr.Jit's LLVM backend needs a recent libLLVM (15 fails with "Cannot select fmaximum";
    # Debian's libllvm19 works): use the newest one installed unless the user chose.
    if "DRJIT_LIBLLVM_PATH" not in os.environ:
        found = sorted(glob.glob("/usr/lib/x86_64-linux-gnu/libLLVM.so.1[6-9]*"))
        if found:
            os.environ["DRJIT_LIBLLVM_PATH"] = found[-1]
    import mitsuba as mi

    global LOG
    LOG = capture_mitsuba_log(mi)
    tmp = tempfile.mkdtemp(prefix="lustre-compare-")
    files = split_obj(OBJ, tmp)
    teapot = os.path.join(tmp, "teapot.obj")
    subprocess.run([os.path.join(EXAMPLES, "mesh_obj"), "teapot", str(TEAPOT_LEVEL), teapot], check=True, capture_output=True)
    if "sphere_grid" in args.scenes:
        sphere = os.path.join(tmp, "sphere.obj")
        subprocess.run(
            [os.path.join(EXAMPLES, "mesh_obj"), "sphere"] + [str(x) for x in GRID_SPHERE] + [sphere],
            check=True,
            capture_output=True,
        )
    xmls = {}
    for kind in args.scenes:
        xmls[kind] = os.path.join(tmp, kind + ".xml")
        with open(xmls[kind], "w") as f:
            if kind == "sphere_grid":
                f.write(grid_xml(sphere, args.grid_width, args.spp))
            else:
                f.write(scene_xml(kind, files, teapot, args.size))

    renderers = [Lustre(args.lustre_cmd, args.lustre_args)]
    for variant in args.variants:
        try:
            mi.set_variant(variant)
            renderers.extend(Mitsuba(variant, sampler) for sampler in args.mitsuba_samplers)
        except Exception as e:  # e.g. llvm_ad_rgb without libLLVM
            print("%s: unavailable (%s)" % (variant, e))
    mitsubas = [r for r in renderers if isinstance(r, Mitsuba)]
    mi.set_variant(mitsubas[-1].variant if mitsubas else "scalar_rgb")
    print("machine: %d logical CPUs, load average %.1f" % (os.cpu_count(), os.getloadavg()[0]))
    # Paths inside the checkout print relative to it, so a logged command reads anywhere.
    shown = [os.path.relpath(a, ROOT) if os.path.isabs(a) and a.startswith(ROOT) else a
             for a in renderers[0].template]
    print("lustre command:", " ".join(shown))
    out = lambda tag: os.path.join(tmp, tag + ".exr")  # noqa: E731

    # 1. References: Lustre and the last Mitsuba variant (llvm_ad_rgb by default), averaged.
    refs, report = {}, {"args": vars(args), "scenes": {}}
    for kind in args.scenes:
        imgs = []
        for r in [renderers[0]] + mitsubas[-1:]:
            _, _, img = r.render(mi, xmls[kind], args.ref_spp, 1_000_003, out("ref_" + kind))
            imgs.append(img)
        refs[kind] = np.mean(imgs, axis=0)
        entry = {"ref_noise_mse": 0.0}
        if len(imgs) == 2:
            a, b = imgs
            entry = {
                "ref_noise_mse": mse(a, b) / 4.0,
                "ref_mean_ratio": (a.reshape(-1, 3).mean(0) / b.reshape(-1, 3).mean(0)).tolist(),
                "ref_block_rms": block_rms(a, b),
            }
            print(
                "%s reference (%d spp): lustre / %s mean ratio %s, 16x16-block RMS %.4f"
                % (kind, args.ref_spp, mitsubas[-1].variant, np.round(entry["ref_mean_ratio"], 4), entry["ref_block_rms"])
            )
        report["scenes"][kind] = entry

    # 2. Warm-up: Dr.Jit compiles llvm_ad_rgb's kernels on a scene's first render.
    for kind in args.scenes:
        for r in mitsubas:
            r.render(mi, xmls[kind], args.spp, 999, out("warm"))

    # 3. Timed rounds, round-robin over scenes and renderers.
    runs = {}  # (kind, renderer) -> [(wall, cpu, mse, load)]
    for seed in range(1, args.seeds + 1):
        for kind in args.scenes:
            for r in renderers:
                load = os.getloadavg()[0]
                wall, cpu, img = r.render(mi, xmls[kind], args.spp, seed, out("run"))
                e = mse(img, refs[kind]) - report["scenes"][kind]["ref_noise_mse"]
                runs.setdefault((kind, r.name), []).append((wall, cpu, e, load, r.build, getattr(r, "build_cpu", float("nan"))))

    print()
    sizes = []
    if any(k != "sphere_grid" for k in args.scenes):
        sizes.append("%d x %d" % (args.size, args.size))
    if "sphere_grid" in args.scenes:
        sizes.append("sphere_grid %d x %d" % (args.grid_width, args.grid_width * 9 // 16))
    print(
        "%s, %d spp, %d seeds; medians of wall / CPU s, mean MSE; time to error E = t x MSE / E; "
        "build: Lustre's BVH (wall; its CPU in brackets), Mitsuba's load_file (its Embree build "
        "printed apart); neither is in wall or CPU" % (", ".join(sizes), args.spp, args.seeds)
    )
    for kind in args.scenes:
        rows = {}
        for r in renderers:
            rs = runs[(kind, r.name)]
            rows[r.name] = {
                "wall": median([x[0] for x in rs]),
                "cpu": median([x[1] for x in rs]),
                "mse": float(np.mean([x[2] for x in rs])),
                "build": median([x[4] for x in rs]),
                "build_cpu": median([x[5] for x in rs]),
                "rounds": rs,
            }
        target = args.target_mse or rows.get("mitsuba llvm_ad_rgb", rows["lustre"])["mse"]
        print("%s (E = %.4g):" % (kind, target))
        for r in mitsubas:
            scene = r.scenes.get((xmls[kind], r.variant))
            if scene:
                rows[r.name]["embree"] = scene[2]
                print("  %-22s load_file %.3f s, of which Embree's build %.3f s" % (r.name, scene[1], scene[2]))
        for name, row in rows.items():
            row["wall_to_E"] = row["wall"] * row["mse"] / target
            row["cpu_to_E"] = row["cpu"] * row["mse"] / target
            print(
                "  %-22s wall %7.3f  CPU %7.3f  build %7.3f%s  MSE %.4g  to E: wall %7.3f CPU %7.3f  | %s"
                % (
                    name,
                    row["wall"],
                    row["cpu"],
                    row["build"],
                    " [%.2f]" % row["build_cpu"] if row["build_cpu"] == row["build_cpu"] else "",
                    row["mse"],
                    row["wall_to_E"],
                    row["cpu_to_E"],
                    "  ".join("%.2f/%.2f@%.1f" % (x[0], x[1], x[3]) for x in row["rounds"]),
                )
            )
        report["scenes"][kind].update({"target_mse": target, "renderers": rows})
    if args.json:
        with open(args.json, "w") as f:
            json.dump(report, f, indent=1)
    print("scenes and images in", tmp)


if __name__ == "__main__":
    sys.exit(main())
