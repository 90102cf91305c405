"""The Dask farm on a local cluster of worker processes."""

import os
import signal
import time

import numpy as np
import pytest

distributed = pytest.importorskip("distributed")

import lustre
from lustre import farm
from conftest import ROOT

CORNELL = ROOT / "examples" / "cornell_box.toml"


@pytest.fixture(scope="module")
def client():
    from dask.distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0")
    c = Client(cluster)
    yield c
    c.close()
    cluster.close()


def test_tile_windows_cover_the_frame_once():
    for w, h, n in [(64, 48, 16), (97, 31, 6), (10, 10, 7), (3, 200, 16)]:
        ws = farm.tile_windows(w, h, n)
        cover = np.zeros((h, w), int)
        for x0, y0, x1, y1 in ws:
            cover[y0:y1, x0:x1] += 1
        assert (cover == 1).all(), (w, h, n)


def test_sixteen_tiles_joined_equal_the_single_render(client):
    opts = dict(renderer="path", spp=4, seed=3, width=64)
    single = lustre.render(CORNELL, **opts)
    joined = farm.render_tiles(client, str(CORNELL), 16, **opts)
    assert len(farm.tile_windows(64, 64, 16)) == 16
    assert joined.shape == single.shape
    assert joined.tobytes() == single.tobytes()


def test_frames_and_sweep(client):
    import tomllib

    scene = tomllib.loads(CORNELL.read_text())
    images = farm.render_sweep(client, scene, "material[1].color", [[0.2, 0.2, 0.2], [0.9, 0.1, 0.1]],
                               renderer="direct", spp=1, width=24)
    assert len(images) == 2 and images[0].tobytes() != images[1].tobytes()
    direct = lustre.render(farm.set_path(scene, "material[1].color", [0.9, 0.1, 0.1]), renderer="direct", spp=1, width=24)
    assert images[1].tobytes() == direct.tobytes()


def test_a_killed_worker_does_not_lose_the_frame(client):
    opts = dict(renderer="path", spp=48, seed=5, width=96)
    futures_done = {}

    pids = client.run(os.getpid)

    def kill_busy_worker():
        # Wait until a worker is busy with a tile, then kill its process (SIGKILL); the nanny
        # starts a new one and the scheduler reruns the lost tiles.
        deadline = time.time() + 60
        while time.time() < deadline:
            busy = [w for w, tasks in client.processing().items() if any("lustre-tile" in str(t) for t in tasks)]
            if busy and busy[0] in pids:
                time.sleep(0.2)
                os.kill(pids[busy[0]], signal.SIGKILL)
                futures_done["killed"] = busy[0]
                return
            time.sleep(0.05)

    import threading

    t = threading.Thread(target=kill_busy_worker)
    t.start()
    joined = farm.render_tiles(client, str(CORNELL), 16, **opts)
    t.join()
    assert "killed" in futures_done, "no worker was busy to kill"
    single = lustre.render(CORNELL, **opts)
    assert joined.tobytes() == single.tobytes()


def test_the_command_line_writes_the_cli_bytes(tmp_path):
    from conftest import cargo_run

    out = tmp_path / "farm.exr"
    rc = farm.main(["tiles", str(CORNELL), "-o", str(out), "--tiles", "4", "--local", "2",
                    "--renderer", "path", "--spp", "2", "--width", "32"])
    assert rc == 0
    cli = tmp_path / "cli.exr"
    r = cargo_run("render", CORNELL, "-q", "-o", cli, "--renderer", "path", "--spp", 2, "--width", 32)
    assert r.returncode == 0, r.stderr
    assert out.read_bytes() == cli.read_bytes()
