#!/usr/bin/env bash
# Registration on a real stereo DSM made by another pipeline (../shared/data/s2p-pair: two Pleiades crops and
# the DSM s2p made from them). The outside truth is GDAL's alone (scripts/independent-rpc-shift.py, no umbra
# code): each image orthorectified through the DSM by GDAL's RPC transformer and correlated, by the gradients,
# with GDAL's hillshade of the DSM under the sun at its time (0.25 m grid), and the two orthos correlated with
# each other (texture, no sun: the relative shift). umbra's shifts must lie within 0.3 px of those, be applied,
# and make the render of one image from the other better than with the RPCs as given.
set -euo pipefail
bin=$1; data=$2; out=$3
if [ ! -e "$data/s2p-pair/s2p-dsm.tif" ]; then
  echo "SKIPPED: real test data $data/s2p-pair is absent (it lives in ../shared/data beside the project; see README)"
  exit 0
fi
fail() { echo "FAILED: $*" >&2; exit 1; }
d=$data/s2p-pair
rm -rf "$out"; mkdir -p "$out"
# The DSM as s2p wrote it (no GTModelTypeGeoKey in its keys, GDAL reads it): imported, its small holes filled.
"$bin/tools/umbra-import-dsm" "$d/s2p-dsm.tif" --fill-holes --fill-max-cells 16 -o "$out/dsm.ply" --frame-out "$out/frame.json" \
  --report "$out/dsm.json" -q
# The acquisition times are only in the dataset id of GDAL's GML coverage metadata.
"$bin/tools/umbra-import-rpc" --rpc-of-image "$d/img_01.tif" "$d/img_02.tif" -o "$out/views.jsonl" --report "$out/rpc.json" -q
jq -e -s '.[0].utc_time == "2013-06-29T06:37:14.4Z" and .[1].utc_time == "2013-06-29T06:37:38.9Z"' "$out/views.jsonl" > /dev/null \
  || fail "acquisition times: $(jq -c -s 'map(.utc_time)' "$out/views.jsonl")"
jq -e 'all(.images[]; .time_source == "dataset id in GDAL metadata gml.root-instance")' "$out/rpc.json" > /dev/null \
  || fail "time sources: $(jq -c '[.images[].time_source]' "$out/rpc.json")"

# The defaults: the sun is known, the shading is searched.
"$bin/tools/umbra-register" --views "$out/views.jsonl" --mesh "$out/dsm.ply" --frame "$out/frame.json" --radius 10 \
  -o "$out/registered.jsonl" --report "$out/registration.json" -q
# GDAL's estimates (scripts/independent-rpc-shift.py ... --cell 0.25 --radius 12): img_01 (-0.381, -0.494),
# img_02 (-1.111, -0.606) against the hillshade; img_02 - img_01 = (-0.725, -0.097) from the orthos' texture.
jq -e --argjson truth '[[-0.381, -0.494], [-1.111, -0.606]]' '
  def dist(a; b): ((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1])) | sqrt;
  (.views | length) == 2
  and ([range(2) as $i | dist(.views[$i].shift_px; $truth[$i]) < 0.3] | all)
  and dist([.views[1].shift_px[0] - .views[0].shift_px[0], .views[1].shift_px[1] - .views[0].shift_px[1]]; [-0.725, -0.097]) < 0.15
  and all(.views[]; .search == "shading" and .shift_applied and (.weak_peak | not) and (.at_search_edge | not)
                    and .match.after_shift > .match.as_given and (.sigma_px | max) < 0.3)
  and (.absolute_poorly_determined | not) and .translation_applied' "$out/registration.json" > /dev/null \
  || fail "registration: $(jq -c '[.views[] | {shift_px, sigma_px, peak_z, shift_applied, refusals, match}], .translation_refusals' "$out/registration.json")"
jq -e -s 'all(.[]; (.camera.image_shift | map(fabs) | max) > 0.2)' "$out/registered.jsonl" > /dev/null \
  || fail "the registered views do not carry the shifts: $(jq -c -s 'map(.camera.image_shift)' "$out/registered.jsonl")"

# img_02 rendered from img_01 through the DSM: better registered than as given.
for v in views registered; do
  "$bin/tools/umbra-render" --views "$out/$v.jsonl" --mesh "$out/dsm.ply" --frame "$out/frame.json" --like img_02.tif \
    --only img_01.tif -o "$out/img_02-from-img_01-$v.tif" --compare img_02.tif --stats -q > "$out/render-$v.json"
done
nominal=$(jq .compare.render.ncc "$out/render-views.json"); registered=$(jq .compare.render.ncc "$out/render-registered.json")
awk -v a="$registered" -v b="$nominal" 'BEGIN { exit !(a >= b && a > 0.95) }' \
  || fail "render of img_02 from img_01: NCC $registered registered against $nominal as given"

# The edges of a stereo DSM's shading and its outline are no evidence: searched by edges, the shifts are weak
# and make the model match worse; neither they nor the translation are applied, and the views are as given.
"$bin/tools/umbra-register" --views "$out/views.jsonl" --mesh "$out/dsm.ply" --frame "$out/frame.json" --radius 10 \
  --search edges -o "$out/edges.jsonl" --mesh-out "$out/edges.ply" --report "$out/edges.json" -q 2> "$out/edges.err"
jq -e 'all(.views[]; (.shift_applied | not) and (.refusals | length) > 0) and (.translation_applied | not)' "$out/edges.json" > /dev/null \
  || fail "edge search on the stereo DSM: $(jq -c '[.views[] | {shift_px, shift_applied, refusals}], .translation_applied' "$out/edges.json")"
cmp -s <(jq -c .camera.image_shift "$out/views.jsonl") <(jq -c .camera.image_shift "$out/edges.jsonl") \
  || fail "refused shifts reached the views file"
grep -q "shift not applied: weak peak" "$out/edges.err" || fail "no warning for the refused shifts: $(cat "$out/edges.err")"
echo "s2p-pair: $(jq -c '[.views[] | .shift_px | map(. * 1000 | round / 1000)]' "$out/registration.json"), render NCC $nominal -> $registered"
