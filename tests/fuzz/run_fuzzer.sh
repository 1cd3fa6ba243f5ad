#!/usr/bin/env bash
# One fuzz target as a test (ctest fuzz.<target>; README.md here):
#   1. every stored crash input in regressions/<target>/ must now run clean;
#   2. libFuzzer then runs for SECONDS from corpus/<target>/ (the seeds, read only) and
#      WORK/<target>/corpus (what earlier runs of this build found, kept between runs).
# A finding fails the test and is kept as WORK/<target>/crash-* (or leak-, timeout-, oom-);
# copy it to regressions/<target>/ with the fix, as the README says.
# Usage: run_fuzzer.sh BINARY TARGET SECONDS WORK [extra libFuzzer flags...]
set -euo pipefail
bin=$1 target=$2 seconds=$3 work=$4
shift 4
here=$(cd "$(dirname "$0")" && pwd)
seeds=$here/corpus/$target
regressions=$here/regressions/$target
out=$work/$target
mkdir -p "$out/corpus"
dict=()
[ -f "$here/dict/$target.dict" ] && dict=(-dict="$here/dict/$target.dict")
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:allocator_may_return_null=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
# The limits a finding is measured against: 25 s for one input, 2.5 GB of memory, and no
# single allocation over 1 GB (a file that claims a huge size must be refused, not obeyed).
limits=(-timeout=25 -rss_limit_mb=2560 -malloc_limit_mb=1024)

if [ -d "$regressions" ] && [ -n "$(ls -A "$regressions")" ]; then
  n=$(ls -A "$regressions" | wc -l)
  echo "fuzz.$target: replaying $n stored crash inputs from $regressions"
  "$bin" "${limits[@]}" "$regressions"/* > "$out/regressions.log" 2>&1 || {
    cat "$out/regressions.log"
    echo "fuzz.$target: a stored crash input fails again (above)" >&2
    exit 1
  }
fi

[ -d "$seeds" ] || { echo "fuzz.$target: no seed corpus at $seeds" >&2; exit 1; }
echo "fuzz.$target: fuzzing for $seconds s from $(ls -A "$seeds" | wc -l) seeds and $(ls -A "$out/corpus" | wc -l) inputs found before"
status=0
"$bin" "${limits[@]}" "${dict[@]}" -max_total_time="$seconds" -print_final_stats=1 \
  -artifact_prefix="$out/" "$@" "$out/corpus" "$seeds" > "$out/fuzz.log" 2>&1 || status=$?
grep -E "^stat::|cov: |INFO: seed corpus" "$out/fuzz.log" | tail -8
if [ "$status" -ne 0 ]; then
  tail -60 "$out/fuzz.log"
  echo "fuzz.$target: libFuzzer found a failing input (exit $status): $(ls "$out"/{crash,leak,timeout,oom,slow-unit}-* 2>/dev/null | head -3)" >&2
  exit 1
fi
echo "fuzz.$target: no finding in $seconds s"
