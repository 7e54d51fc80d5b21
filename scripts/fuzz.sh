#!/usr/bin/env bash
# Builds the libFuzzer targets in fuzz/ (clang-14, ASan+UBSan; see fuzz/README.md) and runs every
# target for SECONDS seconds, two at a time (the two cores), starting from the committed seed
# corpus fuzz/corpus/<target>/. New inputs go to build-fuzz/corpus/<target>/, crashes to
# build-fuzz/crashes/. Exits 1 when any target crashed, timed out or ran out of memory.
# Usage: scripts/fuzz.sh SECONDS [TARGET ...]   (targets: ply pcd xyz obj scene_json result_json annotations)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:?usage: scripts/fuzz.sh SECONDS [TARGET ...]}
shift
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(ply pcd xyz obj scene_json result_json annotations)
command -v clang++-14 > /dev/null || { echo "fuzz.sh: clang++-14 is missing (apt-get install clang-14 libclang-rt-14-dev)"; exit 1; }

/usr/bin/cmake -S fuzz -B build-fuzz -G Ninja -DCMAKE_MAKE_PROGRAM=/usr/bin/ninja -DCMAKE_CXX_COMPILER=clang++-14 > /dev/null
/usr/bin/ninja -C build-fuzz -j2 > build-fuzz/ninja.log 2>&1 || { cat build-fuzz/ninja.log; exit 1; }
mkdir -p build-fuzz/crashes build-fuzz/logs

run_one() {
  local t=$1 seconds=$2
  mkdir -p "build-fuzz/corpus/$t"
  # -timeout: an input that takes 10 s is a hang; -rss_limit_mb: a reader that needs 2 GB for a
  # small file is a memory blow-up. Both are findings.
  if build-fuzz/fuzz_"$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
       -artifact_prefix="build-fuzz/crashes/$t-" "build-fuzz/corpus/$t" "fuzz/corpus/$t" \
       > "build-fuzz/logs/$t.log" 2>&1; then
    echo "fuzz $t: $(grep -o 'stat::number_of_executed_units: *[0-9]*' "build-fuzz/logs/$t.log" | grep -o '[0-9]*$') runs, no crash"
  else
    echo "fuzz $t: FAILED (build-fuzz/logs/$t.log):"
    grep -E 'ERROR|SUMMARY|fuzz:|Test unit written' "build-fuzz/logs/$t.log" | head -20
    return 1
  fi
}
export -f run_one
printf '%s\n' "${targets[@]}" | xargs -P 2 -I{} bash -c "run_one {} $seconds"
