#!/usr/bin/env bash
# The whole test suite, as CI runs it (.ci/run calls this and nothing else):
#   1. install the Debian packages (scripts/install-deps.sh)
#   2. Release build with -Werror, then every ctest test (labels: unit, oracle, regression,
#      slow, python (pytest on the Python module), fault, soak, campaign (a small vsep
#      campaign); see tests/CMakeLists.txt)
#   3. AddressSanitizer + UndefinedBehaviorSanitizer build (without the Python module, which
#      a non-instrumented interpreter cannot load), unit, oracle, regression and fault tests
#      under it
#      (except the wall-clock contract tests, label timing)
#   4. vsep compare on a one-node Slurm cluster that the test starts on 127.0.0.1 and stops
#      (label slurm; needs root, as CI runs)
#   5. ThreadSanitizer build, tests labelled "tsan" under it
#   6. libFuzzer build (clang 14, ASan + UBSan; tests/fuzz): each fuzz target replays its
#      stored crash inputs, then fuzzes for 30 s from its seed corpus (label fuzz)
# The ROS 1 parts (label ros: replay, recording, the node on a ROS master the test starts on
# 127.0.0.1) are built and tested in steps 2 and 3: install-deps.sh --ros installs them.
# Every counted stage fails when it selects fewer tests than it should (stage() below), and
# every label has a floor (labels() below), so that nothing passes by running nothing.
# Usage: scripts/test.sh [--skip-install] [--fast]   (--fast: step 2 only, without "slow")
set -euo pipefail
cd "$(dirname "$0")/.."

skip_install=0
fast=0
for a in "$@"; do
  case "$a" in
    --skip-install) skip_install=1 ;;
    --fast) fast=1 ;;
    *) echo "usage: $0 [--skip-install] [--fast]" >&2; exit 2 ;;
  esac
done

jobs=$(nproc)
step() { printf '\n==== %s (%s)\n' "$1" "$(date +%T)"; }
# stage MIN CTEST_ARGS...: ctest that fails when its selection holds fewer than MIN tests (a
# label that lost its tests, a test that is no longer built) as well as when a test fails.
# The minimums are a little under today's counts; raise them as tests are added.
stage() {
  local min=$1 n
  shift
  n=$(ctest "$@" -N | sed -n 's/^Total Tests: //p')
  if [ "${n:-0}" -lt "$min" ]; then
    echo "test.sh: ctest $* selects ${n:-0} tests; this stage needs at least $min" >&2
    exit 1
  fi
  echo "test.sh: $n tests"
  ctest "$@" --output-on-failure --no-tests=error
}

if [ "$skip_install" -eq 0 ]; then
  step "install dependencies"
  ./scripts/install-deps.sh --slurm --ros --fuzz
fi

# labels MIN_SPEC... (label:min): fails when a label selects fewer tests than today, so that
# no test file or label can vanish unnoticed behind a stage's total. Today's counts
# (2026-12-25); raise them as tests are added.
labels() {
  local dir=$1 spec label min n
  shift
  for spec in "$@"; do
    label=${spec%%:*} min=${spec##*:}
    n=$(ctest --test-dir "$dir" -N -L "^$label\$" | sed -n 's/^Total Tests: //p')
    if [ "${n:-0}" -lt "$min" ]; then
      echo "test.sh: label $label selects ${n:-0} tests in $dir, at least $min expected" >&2
      exit 1
    fi
  done
}

step "Release build with -Werror"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DVSEP_WERROR=ON -DVSEP_ROS=ON
cmake --build build -j"$jobs"

step "tests (Release)"
if [ "$fast" -eq 1 ]; then
  stage 437 --test-dir build -j"$jobs" -LE "slow|known_failure|slurm|bench"
  exit 0
fi
labels build unit:374 oracle:55 regression:19 mission:11 python:1 package:1 bench:1 tsan:2 \
  timing:3 slurm:1 ros:14 fault:6 soak:1 campaign:1 slow:12
stage 456 --test-dir build -j"$jobs" -LE "known_failure|slurm"
step "vsep compare on a one-node Slurm cluster (label slurm)"
stage 1 --test-dir build -L slurm
step "known failures (reported, not counted; see tests/CMakeLists.txt)"
ctest --test-dir build --output-on-failure -L known_failure || true

step "AddressSanitizer + UBSan build"
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVSEP_WERROR=ON -DVSEP_SANITIZE=ON -DVSEP_BUILD_BENCH=OFF -DVSEP_BUILD_PYTHON=OFF -DVSEP_ROS=ON
cmake --build build-asan -j"$jobs"
step "unit, oracle, regression and fault tests under ASan + UBSan"
labels build-asan unit:374 oracle:55 regression:19 ros:14 fault:6
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  stage 422 --test-dir build-asan -j"$jobs" -L "unit|oracle|regression|fault" -LE timing

step "ThreadSanitizer build"
cmake -S . -B build-tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVSEP_WERROR=ON -DVSEP_TSAN=ON -DVSEP_BUILD_BENCH=OFF -DVSEP_BUILD_PYTHON=OFF
cmake --build build-tsan -j"$jobs" --target tsan_tests
step "tests labelled tsan under ThreadSanitizer"
TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 stage 2 --test-dir build-tsan -L tsan

step "libFuzzer build (clang 14, ASan + UBSan)"
cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVSEP_FUZZ=ON -DVSEP_WERROR=ON -DVSEP_ROS=ON
cmake --build build-fuzz -j"$jobs" --target fuzz_targets
step "fuzz targets, 30 s each (label fuzz)"
labels build-fuzz fuzz:9
stage 9 --test-dir build-fuzz -j"$jobs" -L fuzz

step "all test stages passed"
