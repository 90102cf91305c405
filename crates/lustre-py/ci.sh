#!/usr/bin/env bash
# Build the Python package into a fresh venv and run its tests (called by .ci/run).
# The wheel is built with cargo's dev profile, which reuses the dependencies the workspace
# build has already compiled (a release build recompiles everything: see docs/bench-log.md).
set -euo pipefail
cd "$(dirname "$0")/../.."
python=${PYTHON:-python3}
venv=$(mktemp -d)/venv
"$python" -m venv "$venv"
"$venv/bin/pip" install -q -r crates/lustre-py/requirements-ci.txt
PATH="$venv/bin:$PATH" MATURIN_PEP517_ARGS="--profile dev" "$venv/bin/pip" install -q --no-build-isolation ./crates/lustre-py
"$venv/bin/python" -m pytest -q crates/lustre-py/tests
