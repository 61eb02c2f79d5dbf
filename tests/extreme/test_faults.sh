#!/usr/bin/env bash
# Faults while writing, on the demo pipeline (every tool it runs): killed with SIGKILL at many points and resumed
# by make, run out of disk space (a small tmpfs where this machine lets us mount one, and always a file-size
# limit), and asked to write into a read-only folder. After each fault every file a Makefile could take as done
# is whole (the same as in an undisturbed run), the inputs are untouched, the failing tool said which file and
# why, and resuming gives what an undisturbed run gives.
#   test_faults.sh BUILD_DIR SCRATCH SOURCE_DIR
set -euo pipefail
bin=$(realpath "$1"); mkdir -p "$2"; out=$(realpath "$2"); src=$(realpath "$3")
cd "$src"  # the pipelines name each other relative to the project's root
fail() { echo "FAILED: $*" >&2; exit 1; }
# The sample's own outputs: the light model's check against Cycles runs the same tools (fit-light, albedo, render)
# on test data for a minute more, and would only repeat what the kills below find.
demo() { local dir=$1; shift; make -s -f pipelines/sample.mk BIN="$bin" OUT="$dir" sample "$@"; }

# A file as it can be compared across runs: JSON without timings, memory and the run's own folder; HTML and
# tables of timings only whole or not (their timings differ); anything else byte for byte.
comparable() {  # FILE RUN_DIR
  case $1 in
    *.json | *.jsonl)
      sed "s|$2|RUN|g" "$1" | jq -S 'walk(if type == "object" then with_entries(select(.key | test("seconds|rss|mib|time|timing") | not)) else . end)' ;;
    *.html) tail -c 200 "$1" | grep -c '</html>' ;;
    */cost.md) grep -c '^| ' "$1" ;;  # a table of timings: whole, its numbers differ
    *) md5sum < "$1" ;;
  esac
}
is_temporary() { [[ $1 =~ \.tmp[0-9]*$ ]]; }  # a tool's NAME.tmpPID or a recipe's $@.tmp: never a target

# Every file of RUN that is not a temporary is in the reference and the same as there; with "complete", RUN
# also has every file of the reference.
check_against_reference() {  # RUN LABEL [complete]
  local run=$1 label=$2 f
  [ -d "$run" ] || return 0  # killed before make made the folder
  while IFS= read -r f; do
    is_temporary "$f" && continue
    [ -e "$ref/$f" ] || fail "$label: $f is not an output of the pipeline"
    [ "$(comparable "$run/$f" "$run")" = "$(comparable "$ref/$f" "$ref")" ] || fail "$label: $f is not whole (differs from an undisturbed run)"
  done < <(cd "$run" && find . -type f | sort)
  if [ "${3:-}" = complete ]; then
    while IFS= read -r f; do [ -e "$run/$f" ] || fail "$label: $f is missing after the pipeline completed"; done \
      < <(cd "$ref" && find . -type f | sort)
  fi
}

# The reference runs every tool on one thread, the disturbed runs on all cores: comparing them also shows that
# the whole demo gives the same bytes on any thread count.
ref=$out/reference
rm -rf "$out"/*
UMBRA_THREADS=1 demo "$ref" > "$out/reference.log" 2>&1 || fail "the undisturbed demo failed: $(tail -5 "$out/reference.log")"
outputs=$(cd "$ref" && find . -type f | wc -l)
checksums() { (cd "$1" && find . -type f | sort | xargs md5sum); }
inputs_before=$(checksums "$ref")  # the read-only runs read the reference as their inputs

# --- SIGKILL at growing delays, make resumed each time, until it completes -----------------------------------
# The scene the sample maker writes is copied in, timestamps kept: the kills then land in the pipeline's tools.
run=$out/killed kills=0 in_tools=""
mkdir -p "$run"; cp -a "$ref/scene" "$run/scene"
for d in 0.2 0.3 0.45 0.7 1 1.5 2.2 3.3 5 7.5 11 16; do
  setsid make -s -f pipelines/sample.mk BIN="$bin" OUT="$run" sample > "$out/killed.log" 2>&1 &
  pid=$!
  sleep "$d"
  kill -0 "$pid" 2> /dev/null || { wait "$pid" || fail "the resumed demo failed: $(tail -5 "$out/killed.log")"; break; }
  tool=$(pgrep -g "$pid" -a | grep -o -m 1 'umbra-[a-z-]*' || true)
  kill -KILL -- "-$pid"
  wait "$pid" || true
  kills=$((kills + 1)) in_tools="$in_tools ${tool:-make}"
  check_against_reference "$run" "killed after ${d} s (in ${tool:-make})"
done
demo "$run" > "$out/killed.log" 2>&1 || fail "the demo did not complete after the kills: $(tail -5 "$out/killed.log")"
check_against_reference "$run" "resumed after $kills kills" complete
[ $kills -ge 6 ] || fail "only $kills kills landed before the demo finished"

# A kill between the two renames of a rule with several outputs leaves one of them missing; make must make it
# again even though nothing downstream needs it (a CI run once killed umbra-ortho's rule just after its DSM).
rm -f "$run/stereo/model-dsm.json" "$run/stereo/summary.json" "$run/stereo/report.html" "$run/stereo/report.json"
demo "$run" > "$out/killed.log" 2>&1 || fail "the demo did not complete after a side output was lost: $(tail -5 "$out/killed.log")"
check_against_reference "$run" "stereo/model-dsm.json lost between two renames" complete
echo "faults: $kills SIGKILLs (in:$in_tools), each left only whole files; resumed on 2 threads, the $outputs outputs are those of the undisturbed run on 1"

# --- out of space: the failing tool names its file, nothing half-written is left as done ----------------------
# expect_out_of_space DIR LOG PATTERN: the demo in DIR failed with PATTERN, a tool said which file, all whole.
expect_out_of_space() {
  local dir=$1 log=$2 pattern=$3
  grep -q "$pattern" "$log" || fail "out of space in $dir: no '$pattern' in the messages: $(tail -5 "$log")"
  grep -q "umbra-[a-z-]*: error: .*$dir" "$log" || fail "out of space in $dir: no tool named the file: $(tail -5 "$log")"
  check_against_reference "$dir" "out of space ($pattern)"
  ! find "$dir" -name '*.tmp[0-9]*' | grep -q . || fail "out of space in $dir: a tool left its temporary: $(find "$dir" -name '*.tmp[0-9]*')"
}
limit=$out/size-limit
rm -rf "$limit"; mkdir -p "$limit"
# The first file over 600 kB is the relit view's ground layer: the limit stops the run inside umbra-render.
if (ulimit -f 600; demo "$limit/demo") > "$out/size-limit.log" 2>&1; then fail "the demo ran under a 600 kB file limit"; fi
expect_out_of_space "$limit/demo" "$out/size-limit.log" "File too large"
disk=$out/small-disk
mkdir -p "$disk"
if mount -t tmpfs -o size=3m umbra-test "$disk" 2> /dev/null; then
  rc=0
  demo "$disk/demo" > "$out/small-disk.log" 2>&1 || rc=$?
  status=ok
  [ $rc -ne 0 ] || status="the demo fitted in 3 MB"
  [ "$status" = ok ] && (expect_out_of_space "$disk/demo" "$out/small-disk.log" "No space left on device") || status=failed
  umount "$disk"
  [ "$status" = ok ] || fail "a full disk: $status"
  echo "faults: a full 3 MB tmpfs and a 600 kB file-size limit each stopped the demo with the file named, nothing half-written"
else
  echo "faults: a 600 kB file-size limit stopped the demo with the file named (no tmpfs: this machine does not let the test mount one)"
fi

# --- a standard output that is full or closed early ------------------------------------------------------------
rc=0
"$bin/tools/umbra-import-colmap" "$ref/scene/sparse" -o - -q > /dev/full 2> "$out/full.err" || rc=$?
[ $rc -eq 1 ] && grep -q "standard output: No space left on device" "$out/full.err" || \
  fail "views to a full standard output: exit $rc: $(head -c 300 "$out/full.err")"
# A reader that stops after one byte (| head -c 1): the run ends by SIGPIPE as Unix tools do, no temporary left.
rm -rf "$out/piped"
rc=0
"$bin/tools/umbra-itembuf" --views "$ref/views.jsonl" --mesh "$ref/mesh.ply" --out-dir "$out/piped" -q | head -c 1 > /dev/null \
  || rc=$?
[ $rc -eq 141 ] || fail "itembuf into a closed pipe: exit $rc, expected 141 (SIGPIPE)"
! find "$out/piped" -name '*.tmp*' | grep -q . || fail "SIGPIPE left temporaries: $(find "$out/piped" -name '*.tmp*')"
echo "faults: a full standard output is an error that says so; a closed pipe ends the run by SIGPIPE with no temporary"

# --- a read-only output folder ------------------------------------------------------------------------------
# root writes anywhere: the tools then run as nobody.
as_user() { if [ "$(id -u)" = 0 ]; then setpriv --reuid=65534 --regid=65534 --clear-groups "$@"; else "$@"; fi; }
ro=$out/read-only
mkdir -p "$ro"; chmod 555 "$ro"
if ! as_user test -x "$bin/tools/umbra-render" -a -r "$ref/views.jsonl" 2> /dev/null; then
  echo "faults: read-only folder not tested: nobody cannot reach the build folder here (its parents are private)"
  exit 0
fi
expect_refused() {  # LABEL COMMAND...
  local label=$1; shift
  local rc=0
  as_user "$@" > "$out/ro.out" 2> "$out/ro.err" || rc=$?
  [ $rc -eq 1 ] || fail "read-only folder, $label: exit $rc: $(head -c 300 "$out/ro.err")"
  grep -q "$ro.*ermission denied" "$out/ro.err" || fail "read-only folder, $label: the message lacks the path and the reason: $(head -c 300 "$out/ro.err")"
  [ -z "$(ls -A "$ro")" ] || fail "read-only folder, $label: something was written: $(ls "$ro")"
}
expect_refused "import-mesh" "$bin/tools/umbra-import-mesh" "$ref/scene/mesh.obj" -o "$ro/mesh.ply" -q
expect_refused "itembuf" "$bin/tools/umbra-itembuf" --views "$ref/views.jsonl" --mesh "$ref/mesh.ply" --out-dir "$ro/buffers" -q
expect_refused "render" "$bin/tools/umbra-render" --views "$ref/views.jsonl" --mesh "$ref/mesh.ply" --new "$ref/new.jsonl" \
  -o "$ro/new.png" --truth depth -q
expect_refused "fit-light" "$bin/tools/umbra-fit-light" --views "$ref/views.jsonl" --view view2.png --mesh "$ref/mesh.ply" \
  --sun "$ref/scene/sun.json" -o "$ro/light.json"
chmod 755 "$ro"
[ "$(checksums "$ref")" = "$inputs_before" ] || fail "an input of the read-only runs changed"
echo "faults: a read-only folder refused by 4 tools with the path and the reason, nothing written; inputs untouched"
