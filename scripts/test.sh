#!/usr/bin/env bash
# Runs every test: C++ (GoogleTest via CTest), the Python binding (pytest), the add-on in
# Debian's Blender 3.4 and in the PyPI bpy module (Blender 4.5), and a short fuzz run of the
# readers (scripts/fuzz.sh, which builds fuzz/ with clang). Needs scripts/setup.sh first.
# Tests that need the team's real data in ../shared/data skip with a message when it is absent.
set -uo pipefail
cd "$(dirname "$0")/.."
status=0
run() {
  local name=$1 start=$SECONDS
  shift
  echo; echo "== $name"
  "$@" || status=1
  echo "== $name: $((SECONDS - start)) s"
}

run "C++ core (ctest)" ctest --test-dir build --output-on-failure -j2
run "Python binding (pytest)" .venv/bin/python -m pytest -q tests/python
# Every reader's fuzz target for a few seconds (fuzz/README.md; the long runs are in
# docs/hardening.md). Its clang build runs beside the two add-on suites, which leave a core
# idle much of the time; its output is shown after them.
fuzz_name="fuzz the readers (libFuzzer, ${INFERMOD_FUZZ_SECONDS:-8} s per target)"
fuzz_log=$(mktemp)
fuzz_start=$SECONDS
scripts/fuzz.sh "${INFERMOD_FUZZ_SECONDS:-8}" > "$fuzz_log" 2>&1 &
fuzz_pid=$!
run "add-on in Blender 4.5 (PyPI bpy)" .venv/bin/python -m pytest -q tests/blender
run "add-on in Debian's Blender 3.4" blender -b --factory-startup --python-exit-code 1 \
  --python tests/blender/run_in_blender.py -- -q tests/blender
echo; echo "== $fuzz_name"
wait "$fuzz_pid" || status=1
cat "$fuzz_log"; rm -f "$fuzz_log"
echo "== $fuzz_name: $((SECONDS - fuzz_start)) s, beside the add-on suites"

echo
if [ "$status" -eq 0 ]; then echo "ALL TEST SUITES PASSED"; else echo "SOME TEST SUITES FAILED"; fi
exit "$status"
