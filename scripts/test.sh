#!/usr/bin/env bash
# Runs every test: C++ (GoogleTest via CTest), the Python binding (pytest), and the add-on in
# Debian's Blender 3.4 and in the PyPI bpy module (Blender 4.5). Needs scripts/setup.sh first.
# Tests that need the team's real data in ../shared/data skip with a message when it is absent.
set -uo pipefail
cd "$(dirname "$0")/.."
status=0
run() { echo; echo "== $1"; shift; "$@" || status=1; }

run "C++ core (ctest)" ctest --test-dir build --output-on-failure -j2
run "Python binding (pytest)" .venv/bin/python -m pytest -q tests/python
run "add-on in Blender 4.5 (PyPI bpy)" .venv/bin/python -m pytest -q tests/blender
run "add-on in Debian's Blender 3.4" blender -b --factory-startup --python-exit-code 1 \
  --python tests/blender/run_in_blender.py -- -q tests/blender

echo
if [ "$status" -eq 0 ]; then echo "ALL TEST SUITES PASSED"; else echo "SOME TEST SUITES FAILED"; fi
exit "$status"
