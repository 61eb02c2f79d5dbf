#!/usr/bin/env bash
# Every example a user is shown must run: the "Examples" of every tool's --help, and every umbra-... command in
# the README's and docs/tools' sh blocks. They run as the README says, from the project root after `make demo`:
# here a scratch root with its own demo-out/, samples/ beside it and ../shared/data where the real data is.
# Examples that need the real data (they name ../shared/data, or demo-out/giza-* made from it) are skipped
# with a message when it is absent. Each docs/tools page must also show its tool's --help as it is now.
set -euo pipefail
bin=$1; scratch=$2; src=$3; data=$4
fail() { echo "FAILED: $*" >&2; exit 1; }
rm -rf "$scratch"; mkdir -p "$scratch/root"
root=$scratch/root
ln -s "$src/samples" "$root/samples"
ln -s "$src/tests" "$root/tests"  # the light reference's renders (tests/data/light-reference)
have_data=0
if [ -d "$data" ]; then have_data=1; ln -s "$(cd "$data/.." && pwd)" "$scratch/shared"; fi
export PATH="$bin/tools:$bin/samples:$bin/benchmarks:$bin/algorithms:$PATH"
demo_start=$EPOCHREALTIME
make -s -C "$src" -f pipelines/sample.mk BIN="$bin" OUT="$root/demo-out" > "$scratch/demo.log" 2>&1 || { cat "$scratch/demo.log"; fail "the demo"; }
echo "the demo: $(awk -v a="$demo_start" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.1f", b - a }') s"

# The commands of a text: lines starting with "umbra-" or an algorithm under test's name (after indentation),
# joined over trailing backslashes.
commands_of() {
  awk '{ line = $0; sub(/^[ \t]+/, "", line)
         if (cont != "") { cont = cont " " line } else if (line ~ /^(umbra-|sgbm-disparity |shadow-threshold )/) { cont = line } else next
         if (cont ~ /\\$/) { sub(/[ \t]*\\$/, "", cont); next }
         print cont; cont = "" }'
}
sh_blocks_of() { awk '/^```/ { inside = !inside && ($0 ~ /^```sh/); next } inside' "$1"; }

ran=0; skipped=0
run_example() {
  local where=$1 cmd=$2
  if [ $have_data -eq 0 ] && [[ $cmd == *../shared/data* || $cmd == *demo-out/giza-* ]]; then
    echo "SKIPPED (no real data): $cmd"; skipped=$((skipped + 1)); return
  fi
  local t0=$EPOCHREALTIME
  (cd "$root" && bash -o pipefail -c "$cmd" > "$scratch/last.out" 2> "$scratch/last.err") \
    || { tail -20 "$scratch/last.err"; fail "example of $where exits non-zero: $cmd"; }
  # Each example's time, so that the slow ones show in the log (this test is CI's longest).
  echo "RUN ($where, $(awk -v a="$t0" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.2f", b - a }') s): $cmd"
  ran=$((ran + 1))
}

tools="umbra-make-sample umbra-make-light-scene umbra-import-colmap umbra-import-mesh umbra-align umbra-estimate-up umbra-sun umbra-fit-light
       umbra-albedo umbra-make-pyramid umbra-plan umbra-georef umbra-import-rpc umbra-register umbra-fit-sensor umbra-ortho
       umbra-import-dsm
       umbra-render sgbm-disparity umbra-triangulate umbra-eval-disparity umbra-eval-dsm shadow-threshold umbra-eval-shadow umbra-eval-light
       umbra-dataset umbra-report
       umbra-itembuf umbra-shadowbuf umbra-bench umbra-bench-speed"
for tool in $tools; do
  help=$("$tool" --help) || fail "$tool --help exits non-zero"
  grep -q "^Examples" <<< "$help" || fail "$tool --help shows no example"
  while IFS= read -r cmd; do run_example "$tool --help" "$cmd"; done < <(sed -n '/^Examples/,$p' <<< "$help" | commands_of)
  page="$src/docs/tools/$tool.md"
  [ -f "$page" ] || fail "no reference page $page"
  grep -qF -- "$(head -1 <<< "$help")" "$page" || fail "$page does not show the current --help (regenerate: scripts/tool-docs.sh)"
  diff <(awk '/^```text/ { inside = 1; next } /^```/ { inside = 0 } inside' "$page") <(printf '%s\n' "$help") > /dev/null \
    || fail "$page shows another --help than $tool prints (regenerate: scripts/tool-docs.sh)"
done
for page in "$src/README.md" "$src"/docs/tools/*.md; do
  while IFS= read -r cmd; do run_example "$(basename "$page")" "$cmd"; done < <(sh_blocks_of "$page" | commands_of)
done
echo "$ran passed, 0 failed, $skipped skipped"
