#!/usr/bin/env bash
# Set up a fresh machine: a virtualenv in .venv with the package (editable) and what a command
# needs. Safe to run again.
#   bash scripts/bootstrap.sh          the main job's extras: train (train.py, its benchmark)
#   bash scripts/bootstrap.sh --test   and the tests': dev, zoo, rliable, ray (what .ci/run uses)
set -euo pipefail
cd "$(dirname "$0")/.."
case "${1:-}" in
  "") extras="train" ;;
  --test) extras="train,dev,zoo,rliable,ray" ;;
  *) echo "scripts/bootstrap.sh: error: the only option is --test (the tests' packages too), got '$1'" >&2
     exit 2 ;;
esac
PY=${PYTHON:-python3}
[ -x .venv/bin/python ] || "$PY" -m venv .venv
.venv/bin/python -m pip install --quiet --upgrade pip
# pip (not uv/poetry) so that torch 2.13's CPU build on this machine's disk is found.
.venv/bin/python -m pip install --quiet -e ".[$extras]"
