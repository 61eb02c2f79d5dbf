#!/usr/bin/env bash
# Puts each tool's current --help into its reference page docs/tools/TOOL.md (the ```text block under
# "## Usage"), creating the page if it is missing; the prose around it is kept. tool_examples checks the pages.
#   scripts/tool-docs.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
mkdir -p docs/tools
for exe in "$build"/tools/umbra-* "$build"/samples/umbra-make-sample "$build"/samples/umbra-make-light-scene "$build"/benchmarks/umbra-bench "$build"/benchmarks/umbra-bench-speed \
           "$build"/algorithms/sgbm-disparity "$build"/algorithms/shadow-threshold; do
  tool=$(basename "$exe")
  page=docs/tools/$tool.md
  help=$("$exe" --help)
  if [ ! -f "$page" ]; then
    printf '# %s\n\n%s\n\n## Usage\n\n```text\n```\n' "$tool" "$(sed -n 2p <<< "$help")" > "$page"
  fi
  awk -v helpfile=<(printf '%s\n' "$help") '
    /^## Usage/ { usage = 1 }
    usage && /^```text/ { print; while ((getline line < helpfile) > 0) print line; skipping = 1; next }
    skipping && /^```/ { skipping = 0; usage = 0; print; next }
    !skipping { print }' "$page" > "$page.tmp"
  mv "$page.tmp" "$page"
done
echo "updated $(ls docs/tools/*.md | wc -l) pages in docs/tools/"
