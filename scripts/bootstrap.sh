#!/usr/bin/env bash
# Set up everything the project needs on a fresh machine: a virtualenv in .venv with the
# package (editable) and the extras CI needs: training, RL Zoo, tests, Ray. Safe to run again.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
[ -x .venv/bin/python ] || "$PY" -m venv .venv
.venv/bin/python -m pip install --quiet --upgrade pip
# pip (not uv/poetry) so that torch 2.13's CPU build on this machine's disk is found.
.venv/bin/python -m pip install --quiet -e '.[train,zoo,dev,ray]'
