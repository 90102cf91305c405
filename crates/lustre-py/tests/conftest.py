"""Shared helpers: the repository root, the CLI and the Rust reference binaries."""

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]


def cargo_run(*args, package="lustre-cli", example=None):
    """Run a workspace binary through cargo (built once, then reused)."""
    cmd = ["cargo", "run", "--quiet", "--locked", "-p", package]
    if example:
        cmd += ["--example", example]
    cmd += ["--", *map(str, args)]
    return subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, env={**os.environ})


@pytest.fixture(scope="session")
def root():
    return ROOT
