"""The type stubs carry the registry's current schema."""

import pathlib

import lustre
from lustre import _stubs


def test_stub_block_matches_the_schema():
    stub = pathlib.Path(lustre.__file__).with_name("__init__.pyi").read_text()
    assert _stubs.block() in stub, "run: python -m lustre._stubs --write"
