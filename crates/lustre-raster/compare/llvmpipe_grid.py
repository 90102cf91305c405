#!/usr/bin/env python3
"""Time the raster benchmark's sphere grid in Lustre and in Mesa's llvmpipe, in one run.

The scene is the one of crates/lustre-raster/benches/grid_scene.rs (and
examples/bench_spheres.toml): `side` x `side` UV spheres of radius 0.45 with 140 x 70
segments (19,320 triangles each: the zero-area pole triangles are not generated), 1.0
apart and centred on the origin, 1920 x 1080, camera at (0, 0, 12) looking at the origin,
45 degree vertical field of view, near 0.1, far 100, one point light at (5, 5, 10) of
intensity 1 without falloff, the lecture's Phong model ka 0.1 kd 0.6 ks 0.3 n 32, colour
(0.8, 0.3, 0.2), lit per pixel (Phong shading), ambient 1, black background.

llvmpipe draws the same triangles (built here exactly as `lustre_scene::shapes::uv_sphere`
builds them, one vertex buffer drawn once per sphere by instancing) into an RGBA8 colour
buffer with a 24-bit depth buffer through EGL (moderngl's standalone context), with a
fragment shader that evaluates I = (ka + kd N.L) C + ks (R.V)^n and encodes sRGB as
Lustre's PNG writer does. Its frame is clear + draw + glFinish into a framebuffer made once
(RGBA8 colour, 24-bit depth), the geometry uploaded once beforehand. Lustre's frame is one
call on a scene already in memory, which transforms every vertex again and writes every
pixel of its image; `--targets` says into what (several alternate within each round):
`srgb8` (the default), `render_into` a RenderTarget kept across frames holding 8-bit sRGB
RGBA, the bytes of the linear film's PNG, as llvmpipe's colour buffer holds, which skips
rewriting the background tiles it already holds (llvmpipe clears its whole framebuffer each
frame); `srgb8-rewrite`, the same target made to write every pixel of every frame (its
pixels borrowed mutably before each frame); `linear`, a
kept target of linear floats (12 bytes per pixel); `fresh`, `render`, which returns a new
linear film each frame. With `--msaa N` both render N-sample antialiasing.

Timing: the two renderers alternate for `--rounds` rounds (a Lustre process rendering
1 + `--frames` frames, then llvmpipe rendering 1 + `--frames` frames; the first frame of
each is a warm-up and not counted), so that load from other processes on a shared machine
falls on both alike. Printed: the median and minimum of each frame's wall time, their
ratio, the median CPU time of a frame (all threads of the process: Lustre's from
/proc/self/task/*/schedstat, llvmpipe's as Python's process_time; both include threads
spinning while they wait for work), and the load average before and after. Each renderer uses every core: Lustre's rayon pool and
llvmpipe's rasterizer threads default to the number of CPUs (LP_NUM_THREADS and
RAYON_NUM_THREADS change that, and the script passes them on).

Same image: with `--compare DIR` the last frame of each is written to DIR as PNG and the
8-bit difference printed (mean and the share of channel values more than 2 levels apart):
the pictures differ only along silhouettes and in rounding, since neither renderer
antialiases without `--msaa`.

Usage, from the repository root:
    cargo build --release -p lustre-raster --example sphere_grid
    python3 crates/lustre-raster/compare/llvmpipe_grid.py [--sides 10 1] [--rounds 5]
        [--frames 5] [--msaa 1] [--compare out/llvmpipe] [--lustre PATH [PATH ...]]
        [--targets srgb8 srgb8-rewrite linear fresh]

Without moderngl the script makes a virtual environment in target/llvmpipe-venv (moderngl,
numpy and Pillow from PyPI) and runs itself there. EGL and llvmpipe come from the system
(Debian: libegl1, libegl-mesa0, libgl1-mesa-dri).
"""

import argparse
import math
import os
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", "..", ".."))
VENV = os.path.join(ROOT, "target", "llvmpipe-venv")
LUSTRE = os.path.join(ROOT, "target", "release", "examples", "sphere_grid")
PACKAGES = ["moderngl==5.13.0", "numpy", "pillow"]


def ensure_packages():
    """Run inside a virtual environment that has moderngl, numpy and Pillow."""
    try:
        import moderngl  # noqa: F401
        import numpy  # noqa: F401
        import PIL  # noqa: F401

        return
    except ImportError:
        pass
    python = os.path.join(VENV, "bin", "python")
    if os.path.abspath(sys.executable) == os.path.abspath(python):
        sys.exit("llvmpipe_grid: the virtual environment lacks moderngl, numpy or Pillow")
    if not os.path.exists(python):
        print(f"making {VENV} (moderngl, numpy, Pillow)", file=sys.stderr)
        subprocess.check_call([sys.executable, "-m", "venv", VENV])
    subprocess.check_call([python, "-m", "pip", "install", "-q", *PACKAGES])
    os.execv(python, [python, os.path.abspath(__file__), *sys.argv[1:]])


WIDTH, HEIGHT = 1920, 1080
EYE = (0.0, 0.0, 12.0)
LIGHT = (5.0, 5.0, 10.0)
FOV_Y = math.radians(45.0)
NEAR, FAR = 0.1, 100.0

VERTEX_SHADER = """
#version 330
uniform mat4 view_projection;
in vec3 position;
in vec3 normal;
in vec3 centre;
out vec3 world;
out vec3 world_normal;
void main() {
    world = position + centre;
    world_normal = normal;
    gl_Position = view_projection * vec4(world, 1.0);
}
"""

FRAGMENT_SHADER = """
#version 330
uniform vec3 eye;
uniform vec3 light;
in vec3 world;
in vec3 world_normal;
out vec4 colour;
const vec3 C = vec3(0.8, 0.3, 0.2);
const float KA = 0.1, KD = 0.6, KS = 0.3, N = 32.0;
vec3 encode(vec3 c) {
    c = clamp(c, 0.0, 1.0);
    return mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(0.0031308, c));
}
void main() {
    vec3 v = normalize(eye - world);
    vec3 n = normalize(world_normal);
    if (dot(n, v) < 0.0) n = -n;
    vec3 l = normalize(light - world);
    float nl = dot(n, l);
    vec3 i = KA * C;
    if (nl > 0.0) {
        vec3 r = 2.0 * nl * n - l;
        i += KD * nl * C + KS * pow(max(dot(r, v), 0.0), N);
    }
    colour = vec4(encode(i), 1.0);
}
"""


def uv_sphere(np, radius, nu, nv):
    """Positions, normals and triangles as lustre_scene::shapes::uv_sphere makes them."""
    j = np.arange(nv + 1)
    theta = math.pi * j / nv
    sin_t, cos_t = np.sin(theta).astype(np.float32), np.cos(theta).astype(np.float32)
    sin_t[0], cos_t[0], sin_t[-1], cos_t[-1] = 0.0, 1.0, 0.0, -1.0
    phi = 2.0 * math.pi * np.arange(nu + 1) / nu
    cos_p, sin_p = np.cos(phi).astype(np.float32), np.sin(phi).astype(np.float32)
    cos_p[-1], sin_p[-1] = 1.0, 0.0
    n = np.stack(
        [
            np.outer(sin_t, cos_p),
            np.outer(sin_t, sin_p),
            np.repeat(cos_t[:, None], nu + 1, axis=1),
        ],
        axis=-1,
    ).reshape(-1, 3).astype(np.float32)
    row = nu + 1
    tris = []
    for jj in range(nv):
        for ii in range(nu):
            a = jj * row + ii
            b, c = a + 1, a + row
            d = c + 1
            if jj != 0:
                tris.append((a, c, b))
            if jj != nv - 1:
                tris.append((b, c, d))
    return n * radius, n, np.array(tris, dtype=np.uint32)


def view_projection(np):
    """Right-handed look-at from EYE to the origin (up +y) and an OpenGL perspective."""
    f = 1.0 / math.tan(FOV_Y / 2.0)
    aspect = WIDTH / HEIGHT
    proj = np.array(
        [
            [f / aspect, 0, 0, 0],
            [0, f, 0, 0],
            [0, 0, (FAR + NEAR) / (NEAR - FAR), 2 * FAR * NEAR / (NEAR - FAR)],
            [0, 0, -1, 0],
        ],
        dtype=np.float64,
    )
    view = np.eye(4)
    view[2, 3] = -EYE[2]  # the eye looks down -z from (0, 0, 12)
    return proj @ view


class Llvmpipe:
    def __init__(self, side, msaa):
        import moderngl
        import numpy as np

        self.np = np
        self.ctx = moderngl.create_context(standalone=True, backend="egl")
        self.renderer = self.ctx.info["GL_RENDERER"]
        samples = 0 if msaa <= 1 else msaa
        self.fbo = self.ctx.framebuffer(
            color_attachments=[self.ctx.renderbuffer((WIDTH, HEIGHT), 4, samples=samples)],
            depth_attachment=self.ctx.depth_renderbuffer((WIDTH, HEIGHT), samples=samples),
        )
        prog = self.ctx.program(vertex_shader=VERTEX_SHADER, fragment_shader=FRAGMENT_SHADER)
        prog["view_projection"].write(view_projection(np).T.astype("f4").tobytes())
        prog["eye"].value = EYE
        prog["light"].value = LIGHT
        positions, normals, tris = uv_sphere(np, 0.45, 140, 70)
        offset = (side - 1) / 2.0
        centres = np.array(
            [(i - offset, j - offset, 0.0) for j in range(side) for i in range(side)],
            dtype="f4",
        )
        vbo = self.ctx.buffer(np.hstack([positions, normals]).astype("f4").tobytes())
        ibo = self.ctx.buffer(tris.tobytes())
        cbo = self.ctx.buffer(centres.tobytes())
        self.vao = self.ctx.vertex_array(
            prog,
            [(vbo, "3f 3f", "position", "normal"), (cbo, "3f/i", "centre")],
            index_buffer=ibo,
            index_element_size=4,
        )
        self.instances = side * side
        self.triangles = len(tris) * self.instances
        self.ctx.enable(moderngl.DEPTH_TEST)
        self.msaa = samples

    def frame(self):
        """(wall, CPU) seconds of one frame."""
        start, cpu = time.perf_counter(), time.process_time()
        self.fbo.use()
        self.fbo.clear(0.0, 0.0, 0.0, 1.0, depth=1.0)
        self.vao.render(instances=self.instances)
        self.ctx.finish()
        return time.perf_counter() - start, time.process_time() - cpu

    def image(self):
        np = self.np
        if self.msaa:
            resolved = self.ctx.simple_framebuffer((WIDTH, HEIGHT))
            self.ctx.copy_framebuffer(resolved, self.fbo)
            data = resolved.read(components=3)
        else:
            data = self.fbo.read(components=3)
        # OpenGL's rows run bottom to top.
        return np.frombuffer(data, dtype=np.uint8).reshape(HEIGHT, WIDTH, 3)[::-1]


def lustre_frames(binary, side, frames, msaa, png, target):
    """(wall, CPU) seconds of each frame (the warm-up frame dropped) from the sphere_grid
    example; CPU is None where the example does not print it to 0.01 ms."""
    args = [binary, "phong", str(side), str(frames + 1), png or "-", "-", str(msaa), target]
    out = subprocess.run(args, check=True, capture_output=True, text=True).stdout
    times = []
    for line in out.splitlines():
        if " ms wall" not in line:
            continue
        wall = float(line.split(": ")[1].split(" ms wall")[0]) / 1e3
        cpu = line.split(" ms wall, ")[1].split(" ms CPU")[0]
        times.append((wall, float(cpu) / 1e3 if "." in cpu else None))
    return times[1:]


def cpu_median(times):
    cpu = [c for _, c in times if c is not None]
    return f"{statistics.median(cpu) * 1e3:.1f} ms" if len(cpu) == len(times) else "?"


def load():
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def main():
    ensure_packages()
    import numpy as np

    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--sides", type=int, nargs="+", default=[10, 1])
    p.add_argument("--rounds", type=int, default=5)
    p.add_argument("--frames", type=int, default=5)
    p.add_argument("--msaa", type=int, default=1)
    p.add_argument("--compare", metavar="DIR")
    p.add_argument(
        "--lustre",
        nargs="+",
        default=[LUSTRE],
        help="sphere_grid binaries; several (e.g. two builds) alternate within each round",
    )
    p.add_argument(
        "--targets",
        nargs="+",
        default=["srgb8"],
        choices=["srgb8", "srgb8-rewrite", "linear", "fresh"],
        help="what Lustre renders into (a binary that predates the choice renders fresh)",
    )
    a = p.parse_args()
    for binary in a.lustre:
        if not os.path.exists(binary):
            sys.exit(f"{binary} not found: cargo build --release -p lustre-raster --example sphere_grid")
    runs = [(binary, target) for binary in a.lustre for target in a.targets]
    print(f"load average before: {load()}; CPUs: {os.cpu_count()}")
    for side in a.sides:
        gl = Llvmpipe(side, a.msaa)
        ours, theirs = [[] for _ in runs], []
        for r in range(a.rounds):
            for k, (binary, target) in enumerate(runs):
                png = None
                if a.compare and r == a.rounds - 1 and k == len(runs) - 1:
                    os.makedirs(a.compare, exist_ok=True)
                    png = os.path.join(a.compare, f"lustre_{side}.png")
                ours[k] += lustre_frames(binary, side, a.frames, a.msaa, png, target)
            gl.frame()  # warm-up: the shaders are compiled at the first draw
            theirs += [gl.frame() for _ in range(a.frames)]
        walls = [w for w, _ in theirs]
        mt = statistics.median(walls)
        print(
            f"{side} x {side} spheres ({gl.triangles} triangles), {WIDTH} x {HEIGHT}, Phong, "
            f"msaa {a.msaa}, {a.rounds} x {a.frames} frames each:\n"
            f"  llvmpipe: median {mt * 1e3:7.1f} ms, min {min(walls) * 1e3:7.1f} ms, "
            f"CPU {cpu_median(theirs)} ({gl.renderer})"
        )
        for (binary, target), times in zip(runs, ours):
            ws = [w for w, _ in times]
            mo = statistics.median(ws)
            print(
                f"  Lustre {binary}, target {target}:\n"
                f"    median {mo * 1e3:7.1f} ms, min {min(ws) * 1e3:7.1f} ms, CPU {cpu_median(times)}; "
                f"llvmpipe / Lustre: {mt / mo:.2f}x (medians), {min(walls) / min(ws):.2f}x (minima)"
            )
        if a.compare:
            from PIL import Image

            mine = np.asarray(Image.open(os.path.join(a.compare, f"lustre_{side}.png")).convert("RGB"))
            other = gl.image()
            Image.fromarray(other).save(os.path.join(a.compare, f"llvmpipe_{side}.png"))
            d = np.abs(mine.astype(np.int32) - other.astype(np.int32))
            print(
                f"  image difference (8-bit): mean {d.mean():.3f}, "
                f"{(d > 2).mean() * 100:.3f} % of channel values off by more than 2"
            )
    print(f"load average after: {load()}")


if __name__ == "__main__":
    main()
