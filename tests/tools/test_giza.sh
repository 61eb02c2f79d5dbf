#!/usr/bin/env bash
# The Giza pipeline end to end on the real data, with the issue's checks as thresholds: registration consistent
# between the views and edges within about a pixel, the cast shadow where the images are dark, the pseudo-albedo
# of shaded sand like that of sunlit sand, every GeoTIFF readable by gdalinfo.
set -euo pipefail
bin=$1; data=$2; out=$3; source_dir=$4
if [ ! -e "$data/giza/img1.tif" ]; then
  echo "SKIPPED: real test data $data/giza is absent (it lives in ../shared/data beside the project; see README)"
  exit 0
fi
fail() { echo "FAILED: $*" >&2; exit 1; }
rm -rf "$out"; mkdir -p "$(dirname "$out")"
make -s -C "$source_dir" -f pipelines/giza.mk BIN="$bin" DATA="$data/giza" OUT="$out" -j2 > "$out.log" 2>&1 || { cat "$out.log"; fail "pipeline"; }
jq -e 'all(.views[]; .disagreement_px < 0.6 and .edge_residuals_after_translation.creases.strong_within_3px.median_abs_px < 1.0)' \
  "$out/registration.json" > /dev/null || fail "registration: $(jq -c '[.views[] | [.disagreement_px, .edge_residuals_after_translation.creases.strong_within_3px.median_abs_px]]' "$out/registration.json")"
jq -e -s 'all(.[]; .compare.iou >= 0.9)' "$out/shadows.jsonl" > /dev/null || fail "shadow IoU: $(jq -c '.compare.iou' "$out/shadows.jsonl")"
for v in img1 img2; do
  jq -e '((.check.ground_shadow_over_sun_albedo - 1) | fabs) < 0.05 and .check.ground_shadow_over_sun_original < 0.7' \
    "$out/albedo-$v.json" > /dev/null || fail "albedo $v: $(jq -c .check "$out/albedo-$v.json")"
done
for f in "$out/dsm.tif" "$out/ortho-img1.tif" "$out/ortho-img2.tif" "$out/buffers/img1.depth.tif"; do
  gdalinfo "$f" > /dev/null || fail "gdalinfo cannot read $f"
done
gdalinfo "$out/buffers/img1.depth.tif" | grep -q "RPC Metadata" || fail "the RPC view's depth lost its RPC"
# New views: view 2 from view 1 alone, view 1 relit under its own sun (from either view's pseudo-albedo).
jq -e '.compare.objects["0"].ncc > 0.95 and .compare.objects["1"].ncc > 0.95' "$out/render/img2-from-img1.json" > /dev/null \
  || fail "view 2 from view 1: $(jq -c '.compare.objects' "$out/render/img2-from-img1.json")"
for v in img1 img2; do
  jq -e '.compare.render.ncc >= 0.95' "$out/render/img1-relit-from-$v.json" > /dev/null \
    || fail "view 1 relit from $v: $(jq -c '.compare.render' "$out/render/img1-relit-from-$v.json")"
done
gdalinfo "$out/render/img2-from-img1.tif" | grep -q "RPC Metadata" || fail "the RPC render lost its RPC"
# A sun from the west changes which faces and which ground are in shade.
oiiotool "$out/render/img1-relit-from-img1.shadow.png" "$out/render/img1-west.shadow.png" --sub --abs --printstats \
  | grep -q 'Stats Avg: 0\.0*[1-9]' || fail "a western sun must move the shadows"
echo "giza pipeline passed"
