#!/usr/bin/env bash
# Builds the core, the CLI and the C++ tests with AddressSanitizer and UndefinedBehaviorSanitizer
# (INFERMOD_SANITIZE, -O1) in build-sanitize/, then runs the whole C++ suite and the example
# heap's pile, scan, reconstruct and eval through the sanitized CLI. Any sanitizer report fails
# the run. The Python module is left out (it would need libasan preloaded into Python).
# Usage: scripts/sanitize.sh [CTEST_ARGS ...]   (for example -R SceneLoop)
set -euo pipefail
cd "$(dirname "$0")/.."
b=build-sanitize
/usr/bin/cmake -S . -B "$b" -G Ninja -DCMAKE_MAKE_PROGRAM=/usr/bin/ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" -DINFERMOD_SANITIZE=ON -DINFERMOD_BUILD_PYTHON=OFF > /dev/null
/usr/bin/ninja -C "$b" -j2 > "$b/ninja.log" 2>&1 || { tail -50 "$b/ninja.log"; exit 1; }
# leaks are reported too; TBB's worker threads keep their arenas until exit, which LSan accepts.
export ASAN_OPTIONS=abort_on_error=1:detect_leaks=1:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
ctest --test-dir "$b" --output-on-failure -j2 "$@"
[ $# -eq 0 ] || exit 0

echo "== the example heap through the sanitized CLI"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cli=$b/native/infermod
python3 blend_examples/make_example_templates.py "$work/templates" > /dev/null
templates=(--template "box=$work/templates/box.obj" --template "notched_box=$work/templates/notched_box.obj"
           --template "can=$work/templates/can.obj")
"$cli" pile "${templates[@]}" --count 8 --seed 3 --out "$work/scene.json" > /dev/null
"$cli" scan "$work/scene.json" --out "$work/cloud.ply" --views 5 --resolution 240 --normals estimated > /dev/null
"$cli" reconstruct "$work/cloud.ply" "${templates[@]}" --priors-cache none --out "$work/out" | tail -n 1
"$cli" eval --truth "$work/scene.json" --result "$work/out/RESULT.json" | tail -n 1
echo "sanitize.sh: no sanitizer report"
