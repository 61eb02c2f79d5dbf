#!/usr/bin/env bash
# Writes the fuzz seed corpus (tests/fuzz/corpus) from the sample scene and a few small hand-made files. Each
# seed starts with the harness's selector byte (which format or which file, see fuzz_*.cpp).
#   tests/fuzz/make-corpus.sh BUILD_DIR
set -euo pipefail
bin=$(realpath "$1")
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
"$bin/samples/umbra-make-sample" "$work/scene" > /dev/null 2>&1
(cd "$work" && "$bin/tools/umbra-import-colmap" scene/sparse --images scene/images -o views.jsonl -q)
"$bin/tools/umbra-import-mesh" "$work/scene/mesh.obj" -o "$work/mesh.ply" -q 2> /dev/null
corpus=$here/corpus
rm -rf "$corpus"; mkdir -p "$corpus"/{mesh,colmap,json_files,rpc,time,sensor_files}
seed() { local dir=$1 name=$2 selector=$3 file=$4; { printf "\\x$(printf %02x "$selector")"; cat "$file"; } > "$corpus/$dir/$name"; }
seed mesh sample.ply 0 "$work/mesh.ply"
seed mesh sample.obj 1 "$work/scene/mesh.obj"
printf 'OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n4 0 1 2 3\n' > "$work/quad.off"; seed mesh quad.off 2 "$work/quad.off"
printf 'solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n' > "$work/t.stl"
seed mesh ascii.stl 3 "$work/t.stl"
printf 'ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nproperty int object_id\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 7\n' > "$work/ascii.ply"
seed mesh ascii.ply 0 "$work/ascii.ply"
for f in cameras images points3D; do  # text form, selector: (file index << 1) | 0
  case $f in cameras) i=0;; images) i=1;; points3D) i=2;; esac
  grep -v '^#' "$work/scene/sparse/$f.txt" | head -c 4000 > "$work/$f.txt"
  seed colmap "$f.txt" $((i << 1)) "$work/$f.txt"
done
head -2 "$work/views.jsonl" > "$work/two.jsonl"; seed json_files views.jsonl 0 "$work/two.jsonl"
seed json_files views-pushbroom.jsonl 0 "$here/../../samples/sensors/pushbroom.jsonl"
for frame in "$here"/../../samples/frames/*.json; do seed json_files "frame-$(basename "$frame")" 1 "$frame"; done
printf '{"cos_theta1": 0.8, "channels": [{"a": 0.3, "b": 0.8, "u": 0.01, "v": 0.9}]}\n' > "$work/light.json"
seed json_files light.json 2 "$work/light.json"
{ echo "type: ossimRpcModel"; echo "polynomial_format: B"
  for k in line_off:500 line_scale:500 samp_off:500 samp_scale:500 lat_off:30 lat_scale:0.005 long_off:31 \
           long_scale:0.005 height_off:0 height_scale:100; do echo "${k%%:*}: ${k##*:}"; done
  for p in line_num line_den samp_num samp_den; do
    for i in $(seq 0 19); do
      v=0
      { [ $p = line_den ] || [ $p = samp_den ]; } && [ $i = 0 ] && v=1
      [ $p = line_num ] && [ $i = 2 ] && v=-1
      [ $p = samp_num ] && [ $i = 1 ] && v=1
      printf '%s_coeff_%02d: %s\n' $p $i $v
    done
  done; } > "$work/rpc.geom"
seed rpc square.geom 1 "$work/rpc.geom"
"$bin/tools/umbra-make-pyramid" --lat 29.97917 --lon 31.13417 --base-height 75 --side 20 --height 10 --slope-deg 45 \
  --ground 40 -o "$work/p.ply" --frame-out "$work/p.json" -q 2> /dev/null
"$bin/tools/umbra-ortho" --mesh "$work/p.ply" --frame "$work/p.json" --cell 8 --dsm "$work/dsm.tif" > /dev/null
seed rpc dsm.tif 0 "$work/dsm.tif"
sensors=$here/../../samples/sensors
for f in line-scanner-errors pleiades-like-errors; do seed sensor_files "sensor-$f.json" 0 "$sensors/$f.json"; done
for f in flight-over-sample-jitter orbit-over-giza-jitter orbit-pass-giza; do seed sensor_files "platform-$f.json" 1 "$sensors/$f.json"; done
{ printf '{"type": "samples", "coordinates": "scene", "interpolation_order": 2, "samples": [\n'
  for t in 0 1 2 3; do printf '  {"t": %s, "position": [%s, 0, 100], "attitude": [0, 1, 0, 0]}%s\n' $t $((t * 10)) "$([ $t = 3 ] || echo ,)"; done
  printf '], "errors": {"seed": 2, "roll": {"bias_urad": 5, "random_walk_urad_per_sqrt_s": 3}}}\n'; } > "$work/samples.json"
seed sensor_files platform-samples.json 1 "$work/samples.json"
seed sensor_files dataset-sample.json 2 "$here/../../samples/datasets/sample.json"
printf '{"up": [0, 0, 1], "pairs": [{"corner": [2, 2, 3], "view": "a", "tip_pixel": [400, 300]},\n  {"corner": [-2, 2, 3], "view": "a", "tip_pixel": [250, 310]}]}\n' > "$work/pairs.json"
seed sensor_files pairs.json 3 "$work/pairs.json"
for t in 2003-10-17T12:30:30-07:00 "2016-12-31 23:59:60.5Z" "2013:02:08 08:36:09 +0100"; do
  printf '%s' "$t" > "$corpus/time/$(echo "$t" | tr -c 'A-Za-z0-9' _)"
done
echo "corpus: $(find "$corpus" -type f | wc -l) seeds, $(du -sk "$corpus" | cut -f1) KiB"
