#!/usr/bin/env bash
# Opens an HTML page in headless Chromium as a person would, takes a screenshot and reads the browser's console:
# the page must load with no console error, and its own check must report every image loaded.
#   check_page.sh PAGE SCREENSHOT
# Exits 77 (skipped) with a message when Debian's chromium is not installed.
set -euo pipefail
page=$1; shot=$2
command -v chromium > /dev/null || { echo "SKIPPED: chromium is not installed (apt-get install chromium)"; exit 77; }
log=$(mktemp); trap 'rm -f "$log"' EXIT
# --no-sandbox: CI runs as root in a container, where Chromium's sandbox cannot start; --disable-dev-shm-usage:
# a container's small /dev/shm.
timeout 120 chromium --headless=new --no-sandbox --disable-gpu --disable-dev-shm-usage --hide-scrollbars --no-first-run --enable-logging=stderr \
  --v=0 --window-size=1400,3200 --virtual-time-budget=10000 --screenshot="$shot" "file://$(realpath "$page")" \
  > /dev/null 2> "$log" || { cat "$log" >&2; echo "FAILED: chromium could not open $page" >&2; exit 1; }
console=$(grep 'CONSOLE' "$log" || true)
[ -s "$shot" ] || { echo "FAILED: no screenshot of $page" >&2; exit 1; }
if grep -qiE 'error|uncaught|failed to load|not found' <<< "$console"; then
  echo "FAILED: console errors on $page:" >&2; echo "$console" >&2; exit 1
fi
grep -q 'umbra-report: all [0-9]* images loaded' <<< "$console" \
  || { echo "FAILED: $page did not report its images loaded; console: $console" >&2; exit 1; }
echo "$console" | grep -o 'all [0-9]* images loaded'
