#!/usr/bin/env bash
# The hostile-input suite, run through the executables as a user would: every input here is wrong, absurd or
# built to collide, and each must end in exit 1 with a message naming the file and the field, nothing written;
# outputs of one run never share a name, no input is read from outside the folders given, a killed run leaves
# no temporary and no image without its truth, and the same command gives the same bytes.
set -euo pipefail
bin=$(realpath "$1"); out=$2
rm -rf "$out"; mkdir -p "$out"
cd "$out"
fail() { echo "FAILED: $*" >&2; exit 1; }
tools=$bin/tools

# expect_exit CODE LABEL PATTERN COMMAND...: exit CODE (not a crash, not 0) and PATTERN in the message.
expect_exit() {
  local code=$1 label=$2 pattern=$3; shift 3
  local rc=0
  "$@" > stdout.txt 2> err.txt || rc=$?
  [ $rc -eq "$code" ] || fail "$label: exit $rc, expected $code: $(head -c 400 err.txt)"
  grep -q -- "$pattern" err.txt || fail "$label: the message lacks '$pattern': $(head -c 400 err.txt)"
}
expect_error() { expect_exit 1 "$@"; }        # bad data: exit 1
expect_usage_error() { expect_exit 2 "$@"; }  # a command line refused before any work: exit 2
# no_files DIR: DIR is absent or empty.
no_files() { [ ! -e "$1" ] || [ -z "$(ls -A "$1")" ] || fail "partial output left in $1: $(ls "$1" | head)"; }

"$bin/samples/umbra-make-sample" scene > /dev/null 2>&1
"$tools/umbra-import-colmap" scene/sparse --images scene/images -o views.jsonl -q
"$tools/umbra-import-mesh" scene/mesh.obj -o mesh.ply -q > /dev/null 2>&1
line1=$(head -1 views.jsonl)
with_names() {  # the first view under each of the given names, one line each
  for n in "$@"; do jq -c --arg n "$n" '.name = $n' <<< "$line1"; done
}

# --- names that collide or escape -------------------------------------------------------------------
with_names x.png x.jpg > same-stem.jsonl
expect_error "x.png and x.jpg" "written twice" "$tools/umbra-itembuf" --views same-stem.jsonl --mesh mesh.ply --out-dir collide
no_files collide
with_names v.png v.mask.jpg > layer-clash.jsonl  # v.mask.jpg renders v.mask.png, v.png's mask layer
expect_error "a render named like another's layer" "written twice" "$tools/umbra-render" --views views.jsonl --mesh mesh.ply \
  --new layer-clash.jsonl --sequence --out-dir clash --truth mask
no_files clash
with_names a/dir.png b/dir.png > subfolders.jsonl  # a rig's cameras: the same file name in two folders
"$tools/umbra-itembuf" --views subfolders.jsonl --mesh mesh.ply --out-dir rig -q > /dev/null
[ -s rig/a/dir.ids.tif ] && [ -s rig/b/dir.ids.tif ] || fail "views a/dir.png and b/dir.png: $(find rig -type f)"
with_names "" > empty.jsonl
expect_error "an empty name" 'empty.jsonl:1.*name "": empty' "$tools/umbra-itembuf" --views empty.jsonl --mesh mesh.ply --out-dir empty
with_names same.png same.png > twice.jsonl
expect_error "a name used twice" "twice.jsonl:2.*already the name of the view on line 1" \
  "$tools/umbra-itembuf" --views twice.jsonl --mesh mesh.ply --out-dir twice
for bad in ../up.png /abs.png a//b.png ./here.png; do
  with_names "$bad" > escape.jsonl
  expect_error "view name '$bad'" "escape.jsonl:1.*name \"$bad\"" "$tools/umbra-itembuf" --views escape.jsonl --mesh mesh.ply --out-dir escape
  no_files escape
done
for bad in ../../etc/passwd /etc/passwd; do
  rm -rf model; cp -r scene/sparse model
  sed -i "s| view1.png\$| $bad|" model/images.txt
  expect_error "COLMAP image '$bad'" "images.txt\|image 1" "$tools/umbra-import-colmap" model --images scene/images -o escaped.jsonl
  grep -q "stays inside\|absolute" err.txt || fail "COLMAP image '$bad': $(cat err.txt)"
  [ ! -e escaped.jsonl ] || fail "COLMAP image '$bad': views written"
done
rm -rf images-empty && cp -r scene/images images-empty && : > images-empty/view2.png
expect_error "a zero-byte photo" "view2.png.*empty file" "$tools/umbra-import-colmap" scene/sparse --images images-empty -o e.jsonl

# --- an output that is an input, or two outputs with one name: refused before any work, inputs untouched ---
before=$(md5sum mesh.ply scene/sparse/*)
ln -sf mesh.ply link.ply
expect_usage_error "-o is the input mesh" "never writes over its inputs" "$tools/umbra-import-mesh" mesh.ply -o mesh.ply
expect_usage_error "-o is the input mesh through ./" "never writes over its inputs" "$tools/umbra-import-mesh" mesh.ply -o ./mesh.ply
expect_usage_error "-o is the input mesh through a link" "never writes over its inputs" "$tools/umbra-import-mesh" link.ply -o mesh.ply
expect_usage_error "-o is a file of the COLMAP model" "belongs to MODEL_DIR" "$tools/umbra-import-colmap" scene/sparse -o scene/sparse/images.txt
expect_usage_error "--model-out is the model" "never writes over its inputs" "$tools/umbra-align" scene/sparse --mesh mesh.ply \
  -o aligned.jsonl --model-out scene/sparse
expect_usage_error "-o and --report name one file" "both write" "$tools/umbra-import-mesh" scene/mesh.obj -o same.ply --report ./same.ply
[ "$before" = "$(md5sum mesh.ply scene/sparse/*)" ] || fail "an input changed"
[ ! -e same.ply ] && [ ! -e aligned.jsonl ] || fail "output written despite the refusal"

# --- values that wrap or make no sense ---------------------------------------------------------------
jq -c '.camera.width = 4294967936' <<< "$line1" > wrap.jsonl  # 2^32 + 640
expect_error "width 2^32 + 640" "wrap.jsonl:1.*camera.width" "$tools/umbra-itembuf" --views wrap.jsonl --mesh mesh.ply --out-dir wrap
rpc_view() {  # a 1000 x 1000 image of a 0.01-degree square: column = longitude, row = -latitude
  jq -nc '{name: "rpc.tif", utc_time: "2020-01-01T12:00:00Z", camera: {model: "RPC", width: 1000, height: 1000, crop_offset: [0, 0], pixel_centre: "integer",
    rpc: {line_off: 500, line_scale: 500, samp_off: 500, samp_scale: 500, lat_off: 30, lat_scale: 0.005,
          lon_off: 31, lon_scale: 0.005, height_off: 0, height_scale: 100,
          line_num: ([0, 0, -1] + [range(17) | 0]), line_den: ([1] + [range(19) | 0]),
          samp_num: ([0, 1] + [range(18) | 0]), samp_den: ([1] + [range(19) | 0])}}}'
}
rpc_view > rpc-good.jsonl
"$tools/umbra-sun" --views rpc-good.jsonl --lat 30 --lon 31 > /dev/null 2> err.txt || fail "a sound RPC refused: $(cat err.txt)"
rpc_view | jq -c '.camera.rpc.line_den = [range(20) | 0]' > rpc-zero.jsonl
expect_error "RPC line_den all zero" "rpc-zero.jsonl:1 camera.rpc.*line_den" "$tools/umbra-itembuf" --views rpc-zero.jsonl --mesh mesh.ply --out-dir rpc
rpc_view | jq -c '.camera.rpc.lat_scale = 1e300' > rpc-huge.jsonl
expect_error "RPC lat_scale 1e300" "rpc-huge.jsonl:1 camera.rpc.*lat_scale" "$tools/umbra-itembuf" --views rpc-huge.jsonl --mesh mesh.ply --out-dir rpc
printf '{"type": "local", "up": [0, 0, 1]} and then garbage\n' > garbage-frame.json
expect_error "a frame file with garbage after its JSON" "garbage-frame.json" "$tools/umbra-sun" --time 2020-01-01T12:00:00Z --frame garbage-frame.json
for err in -5 nan; do
  rm -rf model; cp -r scene/sparse model
  awk -v e="$err" '!/^#/ && NF > 8 && !done { $8 = e; done = 1 } { print }' scene/sparse/points3D.txt > model/points3D.txt
  expect_error "a point error of $err" "points3D.txt.*ERROR" "$tools/umbra-import-colmap" model --check -o p.jsonl
  [ ! -e p.jsonl ] || fail "point error $err: views written"
done
sun() { "$tools/umbra-sun" --lat 29.98 --lon 31.13 "$@"; }
expect_error "12:00:60 (no leap second at noon)" "second 60" sun --time 2016-06-30T12:00:60Z
expect_error "23:59:60 on a day without a leap second" "this day has none" sun --time 2016-06-30T23:59:60Z
for leap in 2016-12-31T23:59:60Z 2015-06-30T23:59:60.5Z 2017-01-01T00:59:60+01:00; do
  sun --time "$leap" > leap.json 2> err.txt || fail "the real leap second $leap refused: $(cat err.txt)"
done
expect_error "a time with 100,000 fraction digits" "longer than 64" sun --time "2020-01-01T12:00:00.$(printf '1%.0s' $(seq 100000))Z"
expect_error "a time with 100,000 spaces" "longer than 64" sun --time "2020-01-01T12:00:00Z$(printf ' %.0s' $(seq 100000))"
jq -c '.utc_time = "2020-01-01T12:00:60Z"' <<< "$line1" > bad-time.jsonl
expect_error "a views file's bad utc_time" "bad-time.jsonl:view1.png: utc_time: .*second 60" sun --views bad-time.jsonl
expect_error "--height 1e12" "height" sun --time 2020-01-01T12:00:00Z --height 1e12
expect_error "--delta-t 1e300" "delta-t" sun --time 2020-01-01T12:00:00Z --delta-t 1e300
jq -c '.name = "new" | .image = "" | .cam_from_world.translation[0] -= 3' <<< "$line1" > new.jsonl
printf '{"cos_theta1": 0.8, "channels": [{"a": 0.3, "b": 0.875, "u": 0.01, "v": 0.9}]}\n' > light.json
for toward in "0.6 0.5 -0.1" "1 0 -0.005"; do  # 5.7 and 0.29 deg below the horizon: walls facing it would be lit
  expect_error "--toward-sun $toward" "below the horizon" "$tools/umbra-render" --views views.jsonl --mesh mesh.ply \
    --new new.jsonl -o below/new.png --toward-sun $toward --albedo-dir . --light light.json
  no_files below
done

# --- mesh files that crashed or hung the readers, or claim more than they hold ---------------------------
printf 'ply\nformat ascii 1.0\nproperty float x\nend_header\n' > property-first.ply  # crashed CGAL's reader
expect_error "a PLY property before any element" "property-first.ply:header line 3: a property before any element" \
  "$tools/umbra-import-mesh" property-first.ply -o m.ply
printf 'ply\nformat ascii x\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n' \
  > bad-format.ply
expect_error "a PLY format line 'format ascii x'" "bad-format.ply:header line 2" "$tools/umbra-import-mesh" bad-format.ply -o m.ply
sed 's/element vertex 3/element vertex 999999999999/' bad-format.ply | sed 's/format ascii x/format ascii 1.0/' > huge-count.ply
expect_error "a PLY claiming 10^12 vertices" "huge-count.ply:header: declares more elements than the file holds" \
  "$tools/umbra-import-mesh" huge-count.ply -o m.ply
sed 's/format ascii x/format ascii 1.0/; s/^3 0 1 2$/2000000000 0 1 2/' bad-format.ply > huge-list.ply
expect_error "an ASCII PLY face of 2*10^9 corners" "huge-list.ply:element face record 0: a list of 2000000000 items" \
  "$tools/umbra-import-mesh" huge-list.ply -o m.ply
{ printf 'ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n'
  printf 'element face 1\nproperty list int32 int vertex_indices\nend_header\n'
  head -c 36 /dev/zero; printf '\xff\xff\xff\x7f'; head -c 12 /dev/zero; } > huge-binary-list.ply  # made CGAL take 6.8 GB
expect_error "a binary PLY face of 2^31 - 1 corners" "huge-binary-list.ply:element face record 0: a list of 2147483647 items" \
  "$tools/umbra-import-mesh" huge-binary-list.ply -o m.ply
{ printf 'ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n'
  printf 'element face 1\nproperty list int32 int vertex_indices\nend_header\n'
  head -c 36 /dev/zero; printf '\xfd\xff\xff\xff'; head -c 12 /dev/zero; } > negative-list.ply
expect_error "a binary PLY face of -3 corners" "negative-list.ply:element face record 0: a list count must be a non-negative" \
  "$tools/umbra-import-mesh" negative-list.ply -o m.ply
printf 'OFF\n100000000 1 0\n0 0 0\n' > huge.off
expect_error "an OFF claiming 10^8 vertices" "huge.off:line 2" "$tools/umbra-import-mesh" huge.off -o m.ply
{ head -c 80 /dev/zero; printf '\xff\xff\xff\x0f'; head -c 100 /dev/zero; } > huge.stl
expect_error "a binary STL claiming 268 M triangles" "huge.stl:header: declares 268435455 triangles" "$tools/umbra-import-mesh" huge.stl -o m.ply
[ ! -e m.ply ] || fail "a mesh written from a refused file"

# --- images that claim more than memory, or end early -------------------------------------------------------
python3 - scene/images/view1.png huge.png <<'PY'
import struct, sys, zlib
d = open(sys.argv[1], 'rb').read()
ihdr = struct.pack('>II', 100000, 100000) + d[24:29]  # 100000 x 100000 pixels, the rest of the header kept
open(sys.argv[2], 'wb').write(d[:16] + ihdr + struct.pack('>I', zlib.crc32(b'IHDR' + ihdr)) + d[33:])
PY
head -c 3000 scene/images/view1.png > truncated.png
for image in huge truncated; do
  jq -c --arg f "$image.png" '.image = $f' <<< "$line1" > "$image-image.jsonl"
done
expect_error "a PNG claiming 100000 x 100000" "huge.png: 100000 x 100000 pixels would need .* GiB, more than the memory budget" \
  "$tools/umbra-itembuf" --views huge-image.jsonl --mesh mesh.ply --out-dir img --register
expect_error "a truncated PNG" "truncated.png: cannot read image pixels" "$tools/umbra-itembuf" --views truncated-image.jsonl --mesh mesh.ply --out-dir img --register
no_files img
jq -c '.camera.width = 100000 | .camera.height = 100000 | .image = ""' <<< "$line1" > huge-view.jsonl
expect_error "a 100000 x 100000 render under --memory-gb 1" "render would need" "$tools/umbra-render" --views views.jsonl --mesh mesh.ply \
  --new huge-view.jsonl -o huge-render.png --memory-gb 1

# --- values no camera, light or option has -----------------------------------------------------------------
for change in '.camera.params[4] = 1e300' '.camera.params[2] = 1e308' '.camera.params[0] = 1e308' '.camera.params[1] = -5'; do
  jq -c "$change" <<< "$line1" > absurd.jsonl
  expect_error "a camera with $change" "absurd.jsonl:1" "$tools/umbra-itembuf" --views absurd.jsonl --mesh mesh.ply --out-dir absurd
done
sed 's/"translation":\[[^]]*\]/"translation":[0,0,1e400]/' <<< "$line1" > overflow.jsonl
expect_error "a number beyond double in JSON" "overflow.jsonl:1: not valid JSON.*number overflow" \
  "$tools/umbra-itembuf" --views overflow.jsonl --mesh mesh.ply --out-dir overflow
for light in '{"cos_theta1": 0, "channels": [{"a": 0.3, "b": 0.8, "u": 0, "v": 1}]}' \
             '{"cos_theta1": 0.8, "channels": [{"a": 0, "b": 0, "u": 0, "v": 1}]}'; do
  printf '%s\n' "$light" > absurd-light.json
  expect_error "the light $light" "absurd-light.json" "$tools/umbra-albedo" --views views.jsonl --view view1.png --mesh mesh.ply \
    --toward-sun 0 0 1 --light absurd-light.json --out-dir absurd-albedo
  no_files absurd-albedo
done
expect_usage_error "--crease-deg nan" "crease-deg" "$tools/umbra-itembuf" --views views.jsonl --mesh mesh.ply --out-dir c --crease-deg nan
expect_usage_error "--toward-sun inf" "expected a finite number" "$tools/umbra-shadowbuf" --views views.jsonl --mesh mesh.ply \
  --out-dir c --toward-sun 0 inf 1
no_files c

# --- a camera too far for the ray caster (Embree aborted the process on it) ------------------------------
jq -c '.cam_from_world.translation = [0, 0, 1e19]' <<< "$line1" > far.jsonl
expect_error "a camera 1e19 m away (views file)" "far.jsonl:1.*cam_from_world" "$tools/umbra-itembuf" --views far.jsonl --mesh mesh.ply --out-dir far
no_files far
expect_error "a camera 1e19 m away (render)" "far.jsonl:1.*cam_from_world" "$tools/umbra-render" --views views.jsonl --mesh mesh.ply --new far.jsonl -o far.png
rm -rf model; cp -r scene/sparse model
awk '!/^#/ && NF == 10 && !done { $8 = "1e19"; done = 1 } { print }' scene/sparse/images.txt > model/images.txt
expect_error "a camera 1e19 m away (images.txt)" "image 1.*cam_from_world" "$tools/umbra-import-colmap" model -o far-views.jsonl
[ ! -e far-views.jsonl ] || fail "far COLMAP camera: views written"

# --- a killed run: no temporary left, never an image without its truth ------------------------------------
jq -c '.name = "big" | .image = "" | .camera.width = 1600 | .camera.height = 1200 | .camera.params[2] = 800 | .camera.params[3] = 600' \
  <<< "$line1" > big.jsonl
for signal in TERM INT; do
  rm -rf killed; mkdir killed
  # A background job of a script inherits SIGINT ignored, and umbra keeps an inherited "ignore" (nohup): the
  # signal is given back its default for this run.
  env --default-signal=INT "$tools/umbra-render" --views views.jsonl --mesh mesh.ply --new big.jsonl -o killed/big.png --truth all --previews -q \
    > /dev/null 2>&1 &
  pid=$!
  # Wait for the truth to begin (its first layer), then stop the run in the middle of writing its set.
  for _ in $(seq 3000); do [ -e killed/big.depth.tif ] && break; sleep 0.01; done
  [ -e killed/big.depth.tif ] || { kill $pid; fail "the render never wrote its first layer"; }
  kill -$signal $pid
  rc=0; wait $pid || rc=$?
  [ $rc -gt 128 ] || fail "SIG$signal: the render ended with $rc (finished before the signal?)"
  [ -z "$(find killed -name '*.tmp*')" ] || fail "SIG$signal left temporaries: $(find killed -name '*.tmp*')"
  [ ! -e killed/big.png ] || fail "SIG$signal: the image exists without all its truth"
done

# SIGKILL cannot be caught: it may leave a temporary, never the image without its truth.
rm -rf killed; mkdir killed
"$tools/umbra-render" --views views.jsonl --mesh mesh.ply --new big.jsonl -o killed/big.png --truth all --previews -q \
  > /dev/null 2>&1 &
pid=$!
for _ in $(seq 3000); do [ -e killed/big.depth.tif ] && break; sleep 0.01; done
kill -KILL $pid; wait $pid || true
[ ! -e killed/big.png ] || fail "SIGKILL: the image exists without all its truth"

# --- an output path that is a folder: a clear error, no temporary left --------------------------------------
mkdir -p a-folder
expect_error "-o naming a folder" "a-folder: is a folder, not a file to write" "$tools/umbra-import-mesh" scene/mesh.obj -o a-folder
expect_error "a views file named like a folder" "a-folder: is a folder" "$tools/umbra-import-colmap" scene/sparse -o a-folder
[ -z "$(ls -A a-folder)" ] && [ -z "$(find . -maxdepth 1 -name 'a-folder.tmp*')" ] || fail "a temporary left beside a-folder"

# --- values a writer accepted and every reader refuses: one set of limits --------------------------------
expect_error "a plan 1e12 m away" "from the origin; expected at most" \
  "$tools/umbra-plan" stereo --target 0 0 0 --distance 1e12 --base-to-height 0.3 --width 100 --height 100 -o far-plan.jsonl
expect_error "a plan with base-to-height 1e9" "from the origin; expected at most" \
  "$tools/umbra-plan" stereo --target 0 0 0 --distance 30 --base-to-height 1e9 --width 100 --height 100 -o wide-plan.jsonl
[ ! -e far-plan.jsonl ] && [ ! -e wide-plan.jsonl ] || fail "a plan beyond the readers' bounds was written"
expect_usage_error "--flying-height 1e-9" "flying-height" \
  "$tools/umbra-plan" survey --mesh mesh.ply --flying-height 1e-9 --forward-overlap 0.6 --side-overlap 0.3 --width 100 --height 100 -o s.jsonl
rm -rf model; cp -r scene/sparse model
awk '!/^#/ && NF >= 5 && !done { $3 = 1073741824; $4 = 1073741824; done = 1 } { print }' scene/sparse/cameras.txt > model/cameras.txt
expect_error "a 2^30 x 2^30 COLMAP camera" "1 to 1048576 pixels a side" "$tools/umbra-import-colmap" model -o big-views.jsonl
[ ! -e big-views.jsonl ] || fail "a 2^30 camera: views written"
jq -c '.camera.params[0] = 1e-6' <<< "$line1" > tiny-focal.jsonl
expect_error "a 1e-6 px focal length" "under a thousandth of the image's side" \
  "$tools/umbra-itembuf" --views tiny-focal.jsonl --mesh mesh.ply --out-dir tiny-focal
for year in 0000 1000 9999; do
  expect_error "the year $year" "year.*expected 1800 to 2200" "$tools/umbra-sun" --time "$year-06-01T12:00:00Z" --lat 30 --lon 31
done
sensor='{"type": "pushbroom", "focal_length_mm": 62.5, "line_period_ms": 7.4, "arrays": [{"detectors": 200, "pitch_um": 6.5}]}'
platform='{"type": "flight_line", "start": [0, 0, 40], "heading_deg": 0, "speed_m_s": 10}'
pushbroom() {  # NAME SENSOR PLATFORM: a views line of a line scanner over the sample, inline files
  jq -nc --arg n "$1" --argjson s "$2" --argjson p "$3" '{name: $n, camera: {model: "SENSOR", sensor: $s, platform: $p, lines: 50}}'
}
pushbroom fast "$sensor" "$(jq -c '.speed_m_s = 3e8' <<< "$platform")" > fast.jsonl
expect_error "a platform at 3e8 m/s" "fast.jsonl:1.*speed_m_s: expected a number in" \
  "$tools/umbra-itembuf" --views fast.jsonl --mesh mesh.ply --out-dir fast
pushbroom jitter "$sensor" "$(jq -c '.errors = {roll: {sinusoids: [{amplitude_urad: 10, frequency_hz: 1e9}]}}' <<< "$platform")" > jitter.jsonl
expect_error "a 1e9 Hz jitter" "frequency_hz: expected a number in" "$tools/umbra-itembuf" --views jitter.jsonl --mesh mesh.ply --out-dir jitter
pushbroom lens "$(jq -c '.lens = {k1: 1e6}' <<< "$sensor")" "$platform" > lens.jsonl
expect_error "lens k1 = 1e6" "lens: k1 k2 k3 p1 p2 move the detectors" "$tools/umbra-itembuf" --views lens.jsonl --mesh mesh.ply --out-dir lens
printf 'ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\nproperty double z\nelement face 1\nproperty list uchar int vertex_indices\nproperty int object_id\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 -1\n' > negative-id.ply
expect_error "a negative PLY object_id" "negative-id.ply:face 0.*object_id -1" "$tools/umbra-import-mesh" negative-id.ply -o n.ply
printf 'v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 0 0\nf 1 2 3\nf 1 4 2\n' > degenerate.obj
expect_error "a mesh of degenerate faces only" "no face is left after the repair" "$tools/umbra-import-mesh" degenerate.obj -o d.ply
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1e12 0 0\nf 1 2 3\nf 2 4 3\n' > stray.obj
expect_error "a vertex 1e12 m away" "vertex 3.*expected at most" "$tools/umbra-import-mesh" stray.obj -o stray.ply
[ ! -e n.ply ] && [ ! -e d.ply ] && [ ! -e stray.ply ] || fail "a refused mesh was written"
gdal_translate -q -of GTiff -ot Float32 -b 1 -a_srs EPSG:32636 -a_ullr 0 4.8e-7 6.4e-7 0 \
  scene/images/view1.png nano-cells.tif 2> /dev/null
expect_error "a DSM of 1e-9 m cells" "nano-cells.tif:ModelPixelScale: cells of.*expected 1 mm to 100 km" \
  "$tools/umbra-import-dsm" nano-cells.tif -o nano.ply --frame-out nano-frame.json
[ ! -e nano.ply ] && [ ! -e nano-frame.json ] || fail "a DSM of 1e-9 m cells: outputs written"

# --- messages name their place, and command lines that make no sense exit 2 -------------------------------
expect_usage_error "--base-to-height nan" "finite" \
  "$tools/umbra-plan" stereo --target 0 0 0 --distance 30 --base-to-height nan --width 100 --height 100 -o nan.jsonl
expect_usage_error "--truth foo" "--truth foo" "$tools/umbra-render" --views views.jsonl --mesh mesh.ply --like view2.png -o t.png --truth foo
expect_usage_error "-o r.jpg" "must end in .png, .tif, .tiff or .exr" \
  "$tools/umbra-render" --views views.jsonl --mesh mesh.ply --like view2.png -o r.jpg
expect_usage_error "an inverted --boundary-box" "X0 < X1" \
  "$tools/umbra-itembuf" --views views.jsonl --mesh mesh.ply --view view2.png --register --boundary-box 100 100 50 50 --out-dir bb
expect_usage_error "--toward-sun 0 0 0" "--toward-sun 0 0 0" "$tools/umbra-shadowbuf" --views views.jsonl --mesh mesh.ply \
  --toward-sun 0 0 0 --out-dir zero-sun
expect_usage_error "umbra-sun --lat 100" "--lat" "$tools/umbra-sun" --time 2020-06-01T12:00:00Z --lat 100 --lon 0
expect_usage_error "a negative distance" "expected a number above 0, got -1" \
  "$tools/umbra-plan" stereo --target 0 0 0 --distance -1 --base-to-height 0.3 --width 100 --height 100 -o neg.jsonl
[ "$(wc -c < err.txt)" -lt 400 ] || fail "a range message of $(wc -c < err.txt) bytes: $(head -c 200 err.txt)"
pushbroom walk "$sensor" "$(jq -c '.errors = {walk_step_s: 1e-6, yaw: {random_walk_urad_per_sqrt_s: 10}}' <<< "$platform")" \
  | jq -c '.camera.lines = 1000000 | .camera.start_time_s = 0' > walk.jsonl
expect_error "a random walk too long" "errors of view 'walk'.*random walk" "$tools/umbra-itembuf" --views walk.jsonl --mesh mesh.ply --out-dir walk
jq -c '.camera.width = 400000 | .camera.height = 400000 | .camera.params[2] = 200000 | .camera.params[3] = 200000' <<< "$line1" > huge.jsonl
expect_error "an item buffer past the memory budget" "huge.jsonl: view 'view1.png'.*memory budget" \
  "$tools/umbra-itembuf" --views huge.jsonl --mesh mesh.ply --out-dir huge

# --- the same command, the same bytes (any thread count) ---------------------------------------------------
for threads in 1 2; do
  "$tools/umbra-render" --views views.jsonl --mesh mesh.ply --new new.jsonl -o same-$threads/new.png --truth all --previews \
    --adaptive -k 4 --threads $threads -q > render-$threads.json
  "$tools/umbra-itembuf" --views views.jsonl --mesh mesh.ply --out-dir same-$threads/buffers --adaptive -k 4 --threads $threads -q \
    > itembuf-$threads.jsonl
done
n=0
for f in $(cd same-1 && find . -type f | sort); do
  cmp -s "same-1/$f" "same-2/$f" || fail "$f differs between runs (1 and 2 threads)"
  n=$((n + 1))
done
[ $n -ge 25 ] || fail "only $n files compared"
untimed() { jq -S 'walk(if type == "object" then with_entries(select(.key | test("seconds") | not)) else . end)' "$1" | sed 's/same-[12]/same-N/g'; }
[ "$(untimed render-1.json)" = "$(untimed render-2.json)" ] || fail "render reports differ beyond their timings"
[ "$(untimed itembuf-1.jsonl)" = "$(untimed itembuf-2.jsonl)" ] || fail "item buffer reports differ beyond their timings"
! iinfo -v same-1/new.depth.tif | grep -q DateTime || fail "a TIFF carries the time it was written"
SOURCE_DATE_EPOCH=0 "$tools/umbra-itembuf" --views views.jsonl --mesh mesh.ply --view view1.png --out-dir stamped -q > /dev/null
iinfo -v stamped/view1.ids.tif | grep -q 'DateTime: "1970:01:01 00:00:00"' || fail "SOURCE_DATE_EPOCH is not the TIFF's DateTime"
echo "hostile inputs: all cases refused or handled ($n files byte-identical across thread counts)"
