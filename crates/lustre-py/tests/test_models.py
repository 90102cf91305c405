"""The models from Python: the schema, and eval equal to the Rust value bit for bit."""

import numpy as np
import pytest

import lustre
from conftest import cargo_run

# Parameters that need a data file are left to the models' own Rust tests.
NEEDS_FILE = {"measured"}
# Smooth interfaces: their reflection and refraction are delta lobes, so f is zero for any
# pair of directions drawn at random (the lobes are reached through `sample` only).
DELTA_ONLY = {"dielectric", "thin_dielectric"}


def random_directions(rng, n):
    """Directions over the whole sphere (below-horizon rows included: the models must give
    the same zeros there) and a few exactly at the normal."""
    v = rng.normal(size=(n, 3)).astype(np.float32)
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    v[:4] = [0.0, 0.0, 1.0]
    return np.ascontiguousarray(v, dtype=np.float32)


def test_schema_lists_every_model_with_params():
    models = lustre.models()
    keys = [m.key for m in models]
    assert "cook_torrance" in keys and "lambert" in keys
    assert len(set(keys)) == len(keys)
    for m in models:
        for p in m.params:
            assert p.doc, f"{m.key}.{p.name} has no doc"
            assert p.kind in {"float", "color", "bool", "choice", "text", "file"}
            if p.kind == "float":
                assert p.min <= p.default <= p.max, (m.key, p.name)
            if p.kind == "choice":
                assert p.default in p.choices
    ct = next(m for m in models if m.key == "cook_torrance")
    assert "alpha" in [p.name for p in ct.params]
    assert "cook_torrance" in lustre.Brdf.__doc__


def _cli_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (list, tuple)):
        return ",".join(repr(float(x)) for x in v)
    return str(v)


def _params_off_default(model):
    """Non-default values for the float parameters, inside their ranges, so the test also
    checks that keyword parameters arrive."""
    out = {}
    for p in model.params:
        if p.kind == "float" and p.max > p.min:
            out[p.name] = float(np.float32(p.min + 0.37 * (min(p.max, p.min + 10.0) - p.min)))
    return out


@pytest.mark.parametrize("model", [m for m in lustre.models() if m.key not in NEEDS_FILE], ids=lambda m: m.key)
def test_eval_equals_rust_bit_for_bit(model, tmp_path):
    rng = np.random.default_rng(20261220)
    n = 10_000
    wi, wo = random_directions(rng, n), random_directions(rng, n)
    for params in ({}, _params_off_default(model)):
        try:
            brdf = lustre.Brdf(model.key, **params)
        except ValueError:
            # A cross-parameter rule (ka + kd + ks <= 1, say) refuses the made-up set.
            params = {}
            brdf = lustre.Brdf(model.key)
        py = brdf.eval(wi, wo)
        assert py.shape == (n, 3) and py.dtype == np.float32
        dirs = tmp_path / "dirs.f32"
        out = tmp_path / "out.f32"
        np.hstack([wi, wo]).astype("<f4").tofile(dirs)
        r = cargo_run(
            model.key, dirs, out, *[f"{k}={_cli_value(v)}" for k, v in params.items()],
            package="lustre-render", example="brdf_values",
        )
        assert r.returncode == 0, r.stderr
        rust = np.fromfile(out, dtype="<f4").reshape(n, 3)
        assert py.tobytes() == rust.tobytes(), f"{model.key} {params}: {np.sum(py != rust)} values differ"
        if model.key in DELTA_ONLY:
            assert not np.any(py), f"{model.key}: a delta lobe has no value off its direction"
        else:
            assert np.any(py > 0), f"{model.key}: every value is zero, the check proves nothing"


def test_classic_convention_is_pi_times_radiometric():
    m = lustre.Brdf("lambert")
    w = np.array([[0.0, 0.0, 1.0], [0.6, 0.0, 0.8]], np.float32)
    r = m.eval(w, w)
    c = m.eval(w, w, convention="classic")
    np.testing.assert_array_equal(c, r * np.float32(np.pi))


def test_spectral_eval_gives_one_column_per_wavelength():
    m = lustre.Brdf("lambert", color=[0.8, 0.2, 0.1])
    w = np.array([[0.0, 0.0, 1.0]] * 3, np.float32)
    s = m.eval(w, w, wavelengths=[450, 500, 550, 600, 650])
    assert s.shape == (3, 5)
    # A red reflectance: more at 650 nm than at 450 nm.
    assert s[0, 4] > s[0, 0] > 0


def test_sample_pdf_and_albedo_agree_with_eval():
    m = lustre.Brdf("cook_torrance", alpha=0.3)
    rng = np.random.default_rng(1)
    n = 4096
    wo = np.tile(np.array([[0.3, 0.1, 0.9486833]], np.float32), (n, 1))
    u = rng.random((n, 2), dtype=np.float32)
    wi, f, pdf, delta, valid = m.sample(wo, u)
    assert valid.any() and not delta.any()
    np.testing.assert_array_equal(f[valid], m.eval(wi[valid], wo[valid]))
    np.testing.assert_array_equal(pdf[valid], m.pdf(wi[valid], wo[valid]))
    # The albedo is the mean of f cos / pdf over the samples, within Monte Carlo noise.
    est = np.where(valid[:, None], f * wi[:, 2:3] / np.where(valid, pdf, 1)[:, None], 0).mean(axis=0)
    alb = m.albedo(wo[:1])[0]
    np.testing.assert_allclose(est, alb, rtol=0.05)


def test_bad_parameter_names_the_field():
    with pytest.raises(ValueError, match="alpha"):
        lustre.Brdf("cook_torrance", alpha=7.0)
    with pytest.raises(ValueError, match="albedo_typo"):
        lustre.Brdf("lambert", albedo_typo=0.5)
    with pytest.raises(ValueError, match="cook_torrance"):
        lustre.Brdf("cook_torance")
