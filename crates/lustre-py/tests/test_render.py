"""Scenes and renders from Python: the CLI's bytes, dict scenes, progress and errors."""

import threading

import numpy as np
import pytest

import lustre
from conftest import ROOT, cargo_run

CORNELL = ROOT / "examples" / "cornell_box.toml"


@pytest.mark.parametrize("renderer", ["path", "raster"])
def test_render_equals_the_cli_bytes(renderer, tmp_path):
    opts = dict(renderer=renderer, spp=4, seed=7, width=48)
    image = lustre.render(CORNELL, **opts)
    assert isinstance(image, np.ndarray) and image.dtype == np.float32
    assert image.shape == (48, 48, 3) and image.max() > 0
    exr, png = tmp_path / "cli.exr", tmp_path / "cli.png"
    for out in (exr, png):
        r = cargo_run("render", CORNELL, "-q", "-o", out, "--renderer", renderer,
                      "--spp", 4, "--seed", 7, "--width", 48)
        assert r.returncode == 0, r.stderr
    mine = tmp_path / "py.exr"
    lustre._lustre.write_exr(str(mine), np.ascontiguousarray(image))
    assert mine.read_bytes() == exr.read_bytes()
    assert image.to_png() == png.read_bytes()
    assert image._repr_png_() == png.read_bytes()


def test_crop_is_the_window_of_the_full_render():
    full = lustre.render(CORNELL, renderer="path", spp=2, width=40)
    tile = lustre.render(CORNELL, renderer="path", spp=2, width=40, crop=(5, 7, 29, 31))
    assert tile.shape == (24, 24, 3) and tile.window == (5, 7, 29, 31)
    assert tile.tobytes() == np.ascontiguousarray(full[7:31, 5:29]).tobytes()


def test_scene_from_toml_and_dict_render_the_same():
    import tomllib

    text = CORNELL.read_text()
    data = tomllib.loads(text)
    a = lustre.render(lustre.Scene.from_toml(text), renderer="direct", spp=1, width=32)
    b = lustre.render(data, renderer="direct", spp=1, width=32)
    assert a.tobytes() == b.tobytes()


def test_dict_scene_with_a_bad_field_names_the_field():
    import tomllib

    data = tomllib.loads(CORNELL.read_text())
    data["material"][1]["color"] = [0.63, 2.5, 0.05]
    with pytest.raises(ValueError, match="color"):
        lustre.Scene.from_dict(data)
    data = tomllib.loads(CORNELL.read_text())
    data["camera"]["fvo"] = 40
    with pytest.raises(ValueError, match="fvo"):
        lustre.Scene.from_dict(data)


def test_bad_render_options_name_the_option():
    scene = lustre.Scene.from_file(str(CORNELL))
    with pytest.raises(ValueError, match="renderer"):
        lustre.render(scene, renderer="pathtracer")
    with pytest.raises(ValueError, match="spp"):
        lustre.render(scene, spp=0)
    with pytest.raises(ValueError, match="crop"):
        lustre.render(scene, renderer="path", width=32, crop=(0, 0, 64, 64))


def test_sampler_and_pixel_filter_keywords_replace_the_scenes():
    # The example writes both keys with their defaults; the keywords must give exactly the
    # image of the scene file that names the alternatives.
    text = CORNELL.read_text()
    other = text.replace('sampler = "sobol"', 'sampler = "independent"').replace(
        'pixel_filter = "splat"', 'pixel_filter = "importance"')
    assert other.count('sampler = "independent"') == 1
    assert other.count('pixel_filter = "importance"') == 1
    opts = dict(renderer="path", spp=4, seed=3, width=32)
    default = lustre.render(CORNELL, **opts)
    from_file = lustre.render(lustre.Scene.from_toml(other), **opts)
    from_keywords = lustre.render(CORNELL, sampler="independent", pixel_filter="importance", **opts)
    assert from_keywords.tobytes() == from_file.tobytes()
    assert from_keywords.tobytes() != default.tobytes()
    # Each keyword on its own changes the image, and the defaults named change nothing.
    assert lustre.render(CORNELL, sampler="independent", **opts).tobytes() != default.tobytes()
    assert lustre.render(CORNELL, pixel_filter="importance", **opts).tobytes() != default.tobytes()
    named = lustre.render(CORNELL, sampler="sobol", pixel_filter="splat", **opts)
    assert named.tobytes() == default.tobytes()
    with pytest.raises(ValueError, match="sampler: 'halton' is not one of: sobol, independent"):
        lustre.render(CORNELL, sampler="halton", **opts)
    with pytest.raises(ValueError, match="pixel_filter: 'box'"):
        lustre.render(CORNELL, pixel_filter="box", **opts)


def test_the_wavefront_schedule_keyword_gives_the_batch_image():
    # The two schedules order the same per-path work differently, so the bytes agree.
    opts = dict(renderer="path", spp=4, seed=3, width=32)
    batch = lustre.render(CORNELL, **opts)
    wavefront = lustre.render(CORNELL, trace_schedule="wavefront", **opts)
    assert wavefront.tobytes() == batch.tobytes()
    with pytest.raises(ValueError, match="trace_schedule: 'streams' is not one of: batch, wavefront"):
        lustre.render(CORNELL, trace_schedule="streams", **opts)


def test_the_sample_clamp_keyword_darkens_only_the_path_tracers_indirect_light():
    glass = ROOT / "examples" / "glass_cornell.toml"
    opts = dict(spp=4, seed=3, width=24)
    free = lustre.render(glass, renderer="path", **opts)
    clamped = lustre.render(glass, renderer="path", sample_clamp=0.5, **opts)
    assert clamped.tobytes() != free.tobytes()
    assert float(clamped.mean()) < float(free.mean())
    # `direct` has no indirect light: the clamp leaves its image alone.
    direct = lustre.render(glass, renderer="direct", **opts)
    assert lustre.render(glass, renderer="direct", sample_clamp=0.5, **opts).tobytes() == direct.tobytes()
    with pytest.raises(ValueError, match="sample_clamp: must be a finite number > 0"):
        lustre.render(glass, sample_clamp=0.0, **opts)


def test_progress_is_called_and_ends_at_one():
    seen = []
    lustre.render(CORNELL, renderer="path", spp=8, width=64, progress=seen.append)
    assert seen and seen[-1] == 1.0
    assert all(0.0 <= s <= 1.0 for s in seen)


def test_an_exception_in_the_callback_stops_the_render():
    def stop(_):
        raise RuntimeError("enough")

    with pytest.raises(RuntimeError, match="enough"):
        lustre.render(CORNELL, renderer="path", spp=64, width=128, progress=stop)


def test_keyboard_interrupt_cancels_the_render():
    import _thread
    import signal

    # Ctrl-C is SIGINT to the main thread; interrupt_main raises it the same way, and
    # the render must notice it between polls and stop. A process started in the
    # background of a non-interactive shell inherits SIGINT ignored, and then Python
    # installs no handler and interrupt_main does nothing: the test sets Python's own.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.3, _thread.interrupt_main)
    try:
        timer.start()
        with pytest.raises(KeyboardInterrupt):
            lustre.render(CORNELL, renderer="path", spp=4096, width=256)
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)


def test_two_threads_render_at_once_and_agree():
    out = [None, None]

    def job(i):
        out[i] = lustre.render(CORNELL, renderer="path", spp=2, width=32)

    ts = [threading.Thread(target=job, args=(i,)) for i in range(2)]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    assert out[0].tobytes() == out[1].tobytes()


def test_lab_gonio_fit_compare():
    data = lustre.gonio("cook_torrance", alpha=0.25, theta_i_deg=[15, 45], theta_o_steps=12, phi_o_steps=24)
    assert len(data) == 2 * 12 * 24 and data.value.shape == (len(data), 3)
    assert len(data.reflectance) == 2
    rep = lustre.fit(data, "cook_torrance", restarts=1)
    assert isinstance(rep, lustre.FitReport)
    assert rep.params["alpha"] == pytest.approx(0.25, rel=0.05)
    assert rep.error < 0.05
    reports, failed = lustre.compare(data, ["cook_torrance", "lambert"], restarts=1)
    assert [r.model for r in reports] == ["cook_torrance", "lambert"] and not failed
    assert reports[0].error < reports[1].error
