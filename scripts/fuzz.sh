#!/usr/bin/env bash
# Runs every libFuzzer harness of tests/fuzz for SECONDS each, from the seed corpus and the regressions, and
# reports executions and findings. A finding (crash, leak, sanitizer report, hang, an exception other than
# umbra::Error) is kept in BUILD/fuzz-findings/HARNESS/ and makes the run fail: copy it into
# tests/fuzz/regressions/HARNESS/ once fixed, so every `make test` replays it.
#   scripts/fuzz.sh BUILD_DIR SECONDS
set -euo pipefail
build=$(realpath "$1"); seconds=$2
here=$(cd "$(dirname "$0")/.." && pwd)
status=0
for harness in mesh colmap json_files rpc time; do
  work=$build/fuzz-corpus/$harness findings=$build/fuzz-findings/$harness
  mkdir -p "$work" "$findings"
  cp -n "$here"/tests/fuzz/corpus/$harness/* "$here"/tests/fuzz/regressions/$harness/* "$work"/ 2> /dev/null || true
  log=$build/fuzz-$harness.log
  rc=0
  (cd "$findings" && "$build/tests/fuzz_$harness" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=4096 \
     -max_len=65536 -print_final_stats=1 "$work") > "$log" 2>&1 || rc=$?
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  found=$(find "$findings" -type f | wc -l)
  echo "fuzz $harness: $runs executions in ${seconds} s, corpus $(ls "$work" | wc -l), findings $found (exit $rc)"
  if [ "$rc" -ne 0 ] || [ "$found" -ne 0 ]; then
    status=1
    grep -m 5 -E 'ERROR|SUMMARY|deadly|uncaught|what\(\)' "$log" >&2 || true
  fi
done
exit $status
