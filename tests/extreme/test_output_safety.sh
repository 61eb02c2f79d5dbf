#!/usr/bin/env bash
# What a run may never do to the files around it, through the executables as a user runs them: replace a symbolic
# link, a named pipe or a device by a regular file; write over a file the run reads (a photo its views file
# names, a source's item buffer); hang on an input that is not a regular file; die of a signal its parent told
# it to ignore (nohup); or stop with exit 1 after it has written part of its outputs.
set -euo pipefail
bin=$(realpath "$1"); out=$2
rm -rf "$out"; mkdir -p "$out"
cd "$out"
fail() { echo "FAILED: $*" >&2; exit 1; }
tools=$bin/tools
expect_error() {  # LABEL PATTERN COMMAND...: exit 1 and PATTERN in the message
  local label=$1 pattern=$2; shift 2
  local rc=0
  timeout 60 "$@" > stdout.txt 2> err.txt || rc=$?
  [ $rc -eq 1 ] || fail "$label: exit $rc, expected 1: $(head -c 400 err.txt)"
  grep -q -- "$pattern" err.txt || fail "$label: the message lacks '$pattern': $(head -c 400 err.txt)"
}

"$bin/samples/umbra-make-sample" scene > /dev/null 2>&1
"$tools/umbra-import-colmap" scene/sparse --images scene/images -o views.jsonl -q
"$tools/umbra-import-mesh" scene/mesh.obj -o mesh.ply -q > /dev/null 2>&1

# --- outputs that are not regular files are written through, never replaced --------------------------------
ln -s target.json link.json
"$tools/umbra-import-mesh" scene/mesh.obj -o m1.ply --report link.json -q
[ -L link.json ] || fail "a symbolic link given as --report was replaced by a regular file"
jq -e '.faces > 0' target.json > /dev/null || fail "the report did not reach the file the link names: $(cat target.json 2>&1)"
"$tools/umbra-import-mesh" scene/mesh.obj -o m2.ply --report link.json -q  # an existing target, replaced whole
[ -L link.json ] && jq -e '.faces > 0' target.json > /dev/null || fail "the second write through the link"
mkfifo pipe.json
cat pipe.json > from-pipe.json &
reader=$!
timeout 60 "$tools/umbra-import-mesh" scene/mesh.obj -o m3.ply --report pipe.json -q || fail "a report into a named pipe"
wait $reader
[ -p pipe.json ] || fail "the named pipe was replaced by a regular file"
jq -e '.faces > 0' from-pipe.json > /dev/null || fail "the pipe's reader got no report: $(wc -c < from-pipe.json) bytes"
"$tools/umbra-import-mesh" scene/mesh.obj -o m4.ply --report /dev/fd/1 -q > via-stdout.json
jq -e '.faces > 0' via-stdout.json > /dev/null || fail "a report to /dev/fd/1 did not reach standard output"
[ -z "$(find . /dev -maxdepth 1 -name '*.tmp[0-9]*' 2> /dev/null)" ] || fail "temporaries left"

# --- a run never writes over what it reads ---------------------------------------------------------------
cp -r scene copy
sed 's|"image": *"scene/|"image": "copy/|; s|"image":"scene/|"image":"copy/|' views.jsonl > copy-views.jsonl
grep -q '"copy/images/view2.png"' copy-views.jsonl || fail "the copied views file: $(head -c 300 copy-views.jsonl)"
before=$(md5sum copy/images/*)
expect_error "a render named like a photo of its views" "view2.png.*photo of view 'view2.png'.*never writes over its inputs" \
  "$tools/umbra-render" --views copy-views.jsonl --mesh mesh.ply --like view2.png -o copy/images/view2.png --truth all
expect_error "an overlay named like a photo" "view3.png.*never writes over its inputs" \
  "$tools/umbra-itembuf" --views copy-views.jsonl --mesh mesh.ply --view view3.png --overlay copy/images/view3.png --out-dir ib
[ "$before" = "$(md5sum copy/images/*)" ] || fail "a photo changed"
[ ! -e ib ] && [ -z "$(ls copy/images | grep -v '^view[0-9].png$')" ] || fail "outputs written despite the refusal"
ln copy/images/view4.png hard-link.png  # the same file under another name
expect_error "a render onto a hard link of a photo" "hard-link.png.*never writes over its inputs" \
  "$tools/umbra-render" --views copy-views.jsonl --mesh mesh.ply --like view2.png -o hard-link.png
"$tools/umbra-itembuf" --views copy-views.jsonl --mesh mesh.ply --out-dir buffers -q > /dev/null
expect_error "a render onto a source's item buffer" "never writes over its inputs" \
  "$tools/umbra-render" --views copy-views.jsonl --mesh mesh.ply --source-buffers buffers --like view2.png -o buffers/view1.ids.tif
[ "$before" = "$(md5sum copy/images/*)" ] || fail "a photo changed"

# --- inputs that are not regular files are refused, not read forever -------------------------------------
jq -c 'select(.name == "view1.png") | .image = "/dev/zero"' copy-views.jsonl > zero-views.jsonl
expect_error "a photo that is /dev/zero" "/dev/zero.*not a regular file (a character device)" \
  "$tools/umbra-itembuf" --views zero-views.jsonl --mesh mesh.ply --register --out-dir zero
mkfifo photo-pipe.png
jq -c 'select(.name == "view1.png") | .image = "photo-pipe.png"' copy-views.jsonl > fifo-views.jsonl
expect_error "a photo that is a named pipe" "photo-pipe.png.*not a regular file (a named pipe)" \
  "$tools/umbra-itembuf" --views fifo-views.jsonl --mesh mesh.ply --register --out-dir fifo
expect_error "a mesh that is a named pipe" "not a regular file" "$tools/umbra-import-mesh" photo-pipe.png -o m5.ply

# --- an inherited "ignore" is kept: nohup protects a run ---------------------------------------------------
jq -c 'select(.name == "view1.png") | .name = "big" | .image = "" | .camera.width = 1600 | .camera.height = 1200
       | .camera.params[2] = 800 | .camera.params[3] = 600' copy-views.jsonl > big.jsonl
mkdir -p hup
env --ignore-signal=HUP "$tools/umbra-render" --views copy-views.jsonl --mesh mesh.ply --new big.jsonl -o hup/big.png \
  --truth all -q > /dev/null 2>&1 &
pid=$!
for _ in $(seq 3000); do [ -n "$(ls hup)" ] && break; sleep 0.01; done
kill -HUP $pid 2> /dev/null || true
rc=0; wait $pid || rc=$?
[ $rc -eq 0 ] && [ -s hup/big.png ] || fail "a run under nohup ended on SIGHUP (exit $rc)"

# --- every input and output checked before the first write ------------------------------------------------
jq -c 'select(.name == "view1.png")' copy-views.jsonl > two-views.jsonl
jq -c 'select(.name == "view2.png") | .camera = {"model": "SENSOR", "sensor": "no-such-sensor.json",
       "platform": "no-such-platform.json", "lines": 100}' copy-views.jsonl >> two-views.jsonl || true
expect_error "itembuf with a bad second view" "no-such-sensor.json" \
  "$tools/umbra-itembuf" --views two-views.jsonl --mesh mesh.ply --out-dir partial
[ ! -e partial ] || [ -z "$(find partial -type f)" ] || fail "itembuf wrote view 1's buffers: $(find partial -type f)"
mkdir read-only && chmod 555 read-only
if [ "$(id -u)" -ne 0 ]; then
  expect_error "import-mesh with an unwritable report" "read-only" \
    "$tools/umbra-import-mesh" scene/mesh.obj -o written.ply --report read-only/r.json
  [ ! -e written.ply ] || fail "the mesh was written before the report failed"
fi
touch not-a-folder
expect_error "import-mesh with a report under a file" "not-a-folder.*is not a folder" \
  "$tools/umbra-import-mesh" scene/mesh.obj -o written.ply --report not-a-folder/r.json
[ ! -e written.ply ] || fail "the mesh was written before the report failed"
echo "output safety: 1 passed, 0 failed"
