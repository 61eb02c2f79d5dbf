#!/usr/bin/env bash
# Runs every libFuzzer harness of tests/fuzz for SECONDS each, from the seed corpus and the regressions, and
# reports executions and findings. A finding (crash, leak, sanitizer report, hang, an exception other than
# umbra::Error) is kept in BUILD/fuzz-findings/HARNESS/ and makes the run fail: copy it into
# tests/fuzz/regressions/HARNESS/ once fixed, so every `make test` replays it.
# With a third argument "fixed", each harness instead runs a fixed number of inputs from seed 1 (about 10 s each
# here): the same build then finds the same things on any machine, so CI cannot fail by chance. "runs:N" runs
# N inputs per harness (the long campaigns: runs:1000000).
#   scripts/fuzz.sh BUILD_DIR SECONDS [timed|fixed|runs:N]
set -euo pipefail
build=$(realpath "$1"); seconds=$2; mode=${3:-timed}
declare -A fixed_runs=([mesh]=3000 [colmap]=20000 [json_files]=25000 [rpc]=25000 [time]=250000 [sensor_files]=10000)
here=$(cd "$(dirname "$0")/.." && pwd)
# Any undefined behaviour stops a run, but for the dependencies' cases named (and explained) in the suppressions.
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1:suppressions=$here/tests/fuzz/ubsan-suppressions.txt
status=0
for harness in mesh colmap json_files rpc time sensor_files; do
  work=$build/fuzz-corpus/$harness findings=$build/fuzz-findings/$harness
  mkdir -p "$work" "$findings"
  cp -n "$here"/tests/fuzz/corpus/$harness/* "$here"/tests/fuzz/regressions/$harness/* "$work"/ 2> /dev/null || true
  log=$build/fuzz-$harness.log
  limit=(-max_total_time="$seconds")
  [ "$mode" = fixed ] && limit=(-runs="${fixed_runs[$harness]}" -seed=1)
  [[ $mode == runs:* ]] && limit=(-runs="${mode#runs:}")
  rc=0
  (cd "$findings" && "$build/tests/fuzz_$harness" "${limit[@]}" -timeout=10 -rss_limit_mb=4096 \
     -max_len=65536 -print_final_stats=1 "$work") > "$log" 2>&1 || rc=$?
  runs=$(grep -a -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  found=$(find "$findings" -type f | wc -l)
  echo "fuzz $harness: $runs executions ($mode), corpus $(ls "$work" | wc -l), findings $found (exit $rc)"
  if [ "$rc" -ne 0 ] || [ "$found" -ne 0 ]; then
    status=1
    grep -a -m 5 -E 'ERROR|SUMMARY|deadly|uncaught|what\(\)' "$log" >&2 || true
  fi
done
exit $status
