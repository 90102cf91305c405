"""Rendering across many processes or machines on Dask.distributed.

A frame is cut into tiles (crop windows); each tile is one Dask task that renders its
window with ``lustre.render(..., crop=window)``; the tiles are pasted into the frame in
NumPy. Pixels depend only on (pixel, sample, seed), so the joined frame is the
single-machine render, byte for byte. Sequences of frames and parameter sweeps are one
task per image. Scheduling, retries after a lost worker and moving the results are
Dask's: this module only says what the tasks are.

Command line (see docs/distributed.md)::

    python -m lustre.farm tiles SCENE -o frame.exr --tiles 16 --local 2
    python -m lustre.farm tiles SCENE -o frame.png --scheduler tcp://HOST:8786
    python -m lustre.farm frames A.toml B.toml ... -o 'frame_{i:04d}.png' --local 2
    python -m lustre.farm sweep SCENE --set 'materials[0].alpha=0.05,0.1,0.2' -o 'a_{i}.png'
"""

from __future__ import annotations

import argparse
import copy
import math
import os
import re
import sys
from typing import Any, Dict, Iterable, List, Optional, Sequence, Tuple

import numpy as np

import lustre

Window = Tuple[int, int, int, int]


def tile_windows(width: int, height: int, tiles: int) -> List[Window]:
    """``tiles`` half-open windows covering a width x height frame exactly once: a grid of
    rows x columns as near square as the count allows, uneven where the sides do not
    divide."""
    if tiles < 1:
        raise ValueError("tiles: give at least one")
    tiles = min(tiles, width * height)
    cols = max(1, round(math.sqrt(tiles * width / height)))
    cols = min(cols, tiles, width)
    while tiles % cols and cols > 1:
        cols -= 1
    rows = min(tiles // cols, height)
    xs = [width * i // cols for i in range(cols + 1)]
    ys = [height * j // rows for j in range(rows + 1)]
    return [(xs[i], ys[j], xs[i + 1], ys[j + 1]) for j in range(rows) for i in range(cols)]


def scene_source(scene: Any, base_dir: Optional[str] = None) -> Dict[str, Any]:
    """A scene as plain data a task can carry to another process: TOML text and the folder
    its relative paths are anchored at (which must exist on every worker), or a dict."""
    if isinstance(scene, dict):
        return {"dict": scene, "base_dir": base_dir}
    if isinstance(scene, os.PathLike) or (
        isinstance(scene, str) and "\n" not in scene and os.path.exists(scene)
    ):
        path = os.path.abspath(os.fspath(scene))
        with open(path, encoding="utf-8") as f:
            return {"toml": f.read(), "base_dir": os.path.dirname(path), "name": path}
    if isinstance(scene, str) and scene.startswith("example:"):
        return {"example": scene[len("example:"):]}
    if isinstance(scene, str):
        return {"toml": scene, "base_dir": base_dir}
    raise TypeError("scene: give a path, TOML text, example:NAME or a dict (a loaded Scene cannot travel)")


def _load(source: Dict[str, Any]) -> "lustre.Scene":
    if "example" in source:
        return lustre.Scene.example(source["example"])
    if "dict" in source:
        return lustre.Scene.from_dict(source["dict"], source.get("base_dir"))
    return lustre.Scene.from_toml(source["toml"], source.get("base_dir"), source.get("name", "<farm>"))


def render_tile(source: Dict[str, Any], window: Optional[Window], options: Dict[str, Any]):
    """One task: render a window (or the whole frame) of the scene. Runs on a worker."""
    image = lustre.render(_load(source), crop=window, **options)
    return tuple(image.window), np.asarray(image), image.exposure, image.tonemap


def join_tiles(parts: Iterable[Tuple[Window, np.ndarray]], width: int, height: int) -> np.ndarray:
    """Paste tiles into a frame; every pixel must be covered exactly once."""
    frame = np.zeros((height, width, 3), np.float32)
    covered = np.zeros((height, width), np.int32)
    for (x0, y0, x1, y1), tile in parts:
        frame[y0:y1, x0:x1] = tile
        covered[y0:y1, x0:x1] += 1
    if not (covered == 1).all():
        missing = np.argwhere(covered == 0)
        twice = np.argwhere(covered > 1)
        raise ValueError(
            f"tiles cover {len(missing)} pixels zero times and {len(twice)} more than once "
            f"(first uncovered (x, y): {tuple(missing[0][::-1]) if len(missing) else None})"
        )
    return frame


def render_tiles(client, scene: Any, tiles: int = 16, *, retries: int = 2, **options: Any) -> "lustre.Image":
    """Render one frame as ``tiles`` Dask tasks on ``client`` and join them.

    ``options`` are ``lustre.render``'s keywords (renderer, spp, seed, width, ...). The size
    is read from the scene with those options on the client, so the tiles cover the frame
    the workers render."""
    source = scene_source(scene)
    size_opts = {k: options[k] for k in ("width", "height") if k in options}
    width, height = _frame_size(source, size_opts)
    windows = tile_windows(width, height, tiles)
    futures = [
        client.submit(render_tile, source, w, options, key=f"lustre-tile-{i}-{_token(source, options)}", retries=retries)
        for i, w in enumerate(windows)
    ]
    results = client.gather(futures)
    exposure, tonemap = results[0][2], results[0][3]
    frame = join_tiles(((w, a) for w, a, _, _ in results), width, height)
    return lustre.Image(frame, (0, 0, width, height), exposure, tonemap)


def _token(source: Dict[str, Any], options: Dict[str, Any]) -> str:
    from dask.base import tokenize

    return tokenize(source, sorted(options.items()))


def _frame_size(source: Dict[str, Any], size_opts: Dict[str, Any]) -> Tuple[int, int]:
    w, h = _load(source).size
    if "width" in size_opts and "height" in size_opts:
        return int(size_opts["width"]), int(size_opts["height"])
    if "width" in size_opts:
        nw = int(size_opts["width"])
        return nw, max(1, round(nw * h / w))
    if "height" in size_opts:
        nh = int(size_opts["height"])
        return max(1, round(nh * w / h)), nh
    return w, h


def render_frames(client, scenes: Sequence[Any], *, retries: int = 2, **options: Any) -> List["lustre.Image"]:
    """Render a sequence of scenes, one task per frame, in order."""
    sources = [scene_source(s) for s in scenes]
    futures = [
        client.submit(render_tile, s, None, options, key=f"lustre-frame-{i}-{_token(s, options)}", retries=retries)
        for i, s in enumerate(sources)
    ]
    return [lustre.Image(a, w, e, t) for w, a, e, t in client.gather(futures)]


_STEP = re.compile(r"([^.\[\]]+)|\[(\d+)\]")


def set_path(tree: Dict[str, Any], path: str, value: Any) -> Dict[str, Any]:
    """A deep copy of a scene dict with the field at ``path`` (``materials[0].alpha``) set."""
    out = copy.deepcopy(tree)
    steps = [m.group(1) if m.group(1) is not None else int(m.group(2)) for m in _STEP.finditer(path)]
    if not steps:
        raise ValueError(f"set: '{path}' names no field")
    node: Any = out
    for s in steps[:-1]:
        try:
            node = node[s]
        except (KeyError, IndexError, TypeError):
            raise ValueError(f"set: the scene has no '{path}' (stopped at {s!r})") from None
    node[steps[-1]] = value
    return out


def render_sweep(client, scene: Dict[str, Any], path: str, values: Sequence[Any], **options: Any) -> List["lustre.Image"]:
    """Render one image per value of the scene field ``path`` (a parameter sweep)."""
    return render_frames(client, [set_path(scene, path, v) for v in values], **options)


# ----------------------------------------------------------------------------- command line


def _scene_dict(path: str) -> Dict[str, Any]:
    import tomllib  # Python 3.11+; the sweep reads the scene as data

    with open(path, "rb") as f:
        return tomllib.load(f)


def _value(text: str) -> Any:
    for conv in (int, float):
        try:
            return conv(text)
        except ValueError:
            pass
    return {"true": True, "false": False}.get(text, text)


def _save(image: "lustre.Image", path: str) -> None:
    if path.lower().endswith(".exr"):
        lustre._lustre.write_exr(path, np.ascontiguousarray(image, dtype=np.float32))
    elif path.lower().endswith(".png"):
        with open(path, "wb") as f:
            f.write(image.to_png())
    else:
        raise SystemExit(f"error: {path}: use .png or .exr")


def _client(args):
    from dask.distributed import Client, LocalCluster

    if args.scheduler:
        return Client(args.scheduler), None
    cluster = LocalCluster(n_workers=args.local, threads_per_worker=args.threads_per_worker, processes=True,
                           dashboard_address=":0")
    return Client(cluster), cluster


def main(argv: Optional[Sequence[str]] = None) -> int:
    p = argparse.ArgumentParser(prog="python -m lustre.farm", description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="command", required=True)

    def common(sp):
        where = sp.add_mutually_exclusive_group()
        where.add_argument("--scheduler", help="address of a running dask scheduler (tcp://HOST:8786)")
        where.add_argument("--local", type=int, default=2, help="start a local cluster of N worker processes (default 2)")
        sp.add_argument("--threads-per-worker", type=int, default=1)
        sp.add_argument("-o", "--output", required=True, help=".png or .exr; frames/sweep: a pattern with {i}")
        sp.add_argument("--renderer", choices=["raster", "direct", "path"])
        sp.add_argument("--spp", type=int)
        sp.add_argument("--seed", type=int)
        sp.add_argument("--width", type=int)
        sp.add_argument("--height", type=int)
        sp.add_argument("--max-depth", type=int)

    t = sub.add_parser("tiles", help="one frame as tiles, joined")
    t.add_argument("scene", help="scene file or example:NAME")
    t.add_argument("--tiles", type=int, default=16)
    common(t)
    f = sub.add_parser("frames", help="a sequence of scene files, one task each")
    f.add_argument("scenes", nargs="+")
    common(f)
    s = sub.add_parser("sweep", help="one image per value of a scene field")
    s.add_argument("scene")
    s.add_argument("--set", required=True, metavar="FIELD=V1,V2,...", help="e.g. materials[0].alpha=0.05,0.1")
    common(s)
    args = p.parse_args(argv)

    options = {
        k: getattr(args, k)
        for k in ("renderer", "spp", "seed", "width", "height", "max_depth")
        if getattr(args, k) is not None
    }
    client, cluster = _client(args)
    try:
        if args.command == "tiles":
            _save(render_tiles(client, args.scene, args.tiles, **options), args.output)
            written = [args.output]
        else:
            if args.command == "frames":
                images = render_frames(client, args.scenes, **options)
            else:
                field, _, values = args.set.partition("=")
                scene = _scene_dict(args.scene)
                images = render_sweep(client, scene, field.strip(), [_value(v) for v in values.split(",")], **options)
            written = []
            for i, im in enumerate(images):
                out = args.output.format(i=i)
                _save(im, out)
                written.append(out)
    except (ValueError, OSError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    print(f"wrote {len(written)} image(s): {', '.join(written[:4])}{' ...' if len(written) > 4 else ''}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
