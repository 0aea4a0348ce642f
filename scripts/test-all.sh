#!/usr/bin/env bash
# The whole test suite as CI runs it (README Quick start, second command; .ci/run):
#  1. build/           the normal build (Release; the tests at -O1, tests/CMakeLists.txt) and
#                      every ctest test (Python module and consumer.install_and_build included);
#                      tests and examples are switched on here, since the Quick start's first
#                      command configures build/ with the CLI alone;
#  2. build-sanitize/  gcc with ASan + UBSan (-DAXXB_SANITIZE=ON, RelWithDebInfo at -O1 with
#                      assertions on; -g1: the line tables a sanitizer's stack trace needs, at a
#                      fraction of -g's compile and link time; UBSan without its costliest
#                      checks, CMakeLists.txt), every ctest test, except: the
#                      Python module is not built (an ASan-instrumented extension needs the ASan
#                      runtime preloaded into the interpreter) and consumer.install_and_build is
#                      skipped (it installs and links a consumer against the tree, which step 1
#                      already checks; benches are off by default in both). UBSan findings abort
#                      (-fno-sanitize-recover and halt_on_error=1), ASan findings too, each
#                      failing its test;
#  3. build-fuzz/      clang with -DAXXB_FUZZ=ON: each libFuzzer target of tests/fuzz runs for
#                      FUZZ_SECONDS (default 30) from a copy of its seed corpus
#                      (tests/fuzz/corpus/<target>), two at a time; a crash, a sanitizer finding
#                      or a violated invariant fails the run and leaves the input in
#                      build-fuzz/fuzz-runs/<target>/.
# Usage: scripts/test-all.sh [normal|sanitize|fuzz ...]   (default: all three, in that order)
# Environment: JOBS (build and ctest parallelism, default 2), FUZZ_SECONDS (default 30: six of
#              the seven targets drive one reader, and CI has 45 minutes on 2 cores;
#              FUZZ_SECONDS=600 for a longer run).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${JOBS:-2}
fuzz_seconds=${FUZZ_SECONDS:-30}
steps=("$@")
((${#steps[@]})) || steps=(normal sanitize fuzz)

export ASAN_OPTIONS=${ASAN_OPTIONS:-halt_on_error=1:abort_on_error=1:detect_leaks=1:strict_string_checks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}

stamp() { echo "== axxb test-all: $* ($(date -u +%H:%M:%S))" >&2; }

normal() {
  stamp "normal build and tests"
  cmake -S . -B build -DAXXB_BUILD_TESTS=ON -DAXXB_BUILD_EXAMPLES=ON
  cmake --build build -j"$jobs" && ctest --test-dir build --output-on-failure -j"$jobs"
}

sanitize() {
  stamp "ASan + UBSan build and tests"
  cmake -S . -B build-sanitize -DAXXB_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" -DCMAKE_DISABLE_FIND_PACKAGE_Python3=ON
  cmake --build build-sanitize -j"$jobs"
  ctest --test-dir build-sanitize --output-on-failure -j"$jobs" -E '^consumer\.'
}

fuzz() {
  stamp "fuzz build and ${fuzz_seconds} s per target"
  cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DAXXB_FUZZ=ON -DAXXB_BUILD_TESTS=OFF \
    -DAXXB_BUILD_EXAMPLES=OFF -DCMAKE_DISABLE_FIND_PACKAGE_Python3=ON \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g"
  cmake --build build-fuzz -j"$jobs" --target axxb_fuzz_targets
  local runs=build-fuzz/fuzz-runs targets=() pids=() failed=0
  rm -rf "$runs" && mkdir -p "$runs"
  for seeds in tests/fuzz/corpus/*/; do targets+=("$(basename "$seeds")"); done
  run_target() {
    local t=$1 dir=$runs/$1
    mkdir -p "$dir/corpus" && cp tests/fuzz/corpus/"$t"/* "$dir/corpus/"
    (cd "$dir" && "../../tests/fuzz/$t" -max_total_time="$fuzz_seconds" -timeout=10 -max_len=4096 \
      -print_final_stats=1 corpus >log.txt 2>&1)
  }
  local i=0
  while ((i < ${#targets[@]})); do
    pids=()
    for ((k = 0; k < jobs && i < ${#targets[@]}; ++k, ++i)); do
      run_target "${targets[i]}" &
      pids+=("$!:${targets[i]}")
    done
    for p in "${pids[@]}"; do
      if ! wait "${p%%:*}"; then
        echo "axxb test-all: fuzz target ${p#*:} FAILED; log $runs/${p#*:}/log.txt:" >&2
        tail -n 40 "$runs/${p#*:}/log.txt" >&2
        failed=1
      fi
    done
  done
  for t in "${targets[@]}"; do
    awk -v t="$t" '/stat::number_of_executed_units/ {n=$2} /stat::average_exec_per_sec/ {r=$2}
      END {printf "fuzz %-18s %10s executions, %6s exec/s\n", t, n, r}' "$runs/$t/log.txt"
  done
  return "$failed"
}

for s in "${steps[@]}"; do
  case $s in
    normal | sanitize | fuzz) "$s" ;;
    *) echo "usage: scripts/test-all.sh [normal|sanitize|fuzz ...]" >&2; exit 2 ;;
  esac
done
stamp "all green"
