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
rm -rf "$out" "$out-extra"; mkdir -p "$(dirname "$out")" "$out-extra"
scratch=$out-extra
make -s -C "$source_dir" -f pipelines/giza.mk BIN="$bin" DATA="$data/giza" OUT="$out" -j2 > "$out.log" 2>&1 || { cat "$out.log"; fail "pipeline"; }
# The shading search weighs every shading change, not the creases alone (under a sun an image's edge at a
# break sits off the break: docs/tools/umbra-register.md), so the creases' residual is a looser check than it
# was when the creases were searched: 1.08 px in img1 now, 0.94 px before. Both shifts are applied (clear
# peaks), and through them the model matches each photo better than as given.
jq -e 'all(.views[]; .disagreement_px < 0.6 and .edge_residuals_after_translation.creases.strong_within_3px.median_abs_px < 1.25
                     and .search == "shading" and .shift_applied and .match.after_shift > .match.as_given)
       and .translation_applied' \
  "$out/registration.json" > /dev/null || fail "registration: $(jq -c '[.views[] | [.disagreement_px, .edge_residuals_after_translation.creases.strong_within_3px.median_abs_px, .shift_applied, .match]]' "$out/registration.json")"
jq -e -s 'all(.[]; .compare.iou >= 0.9)' "$out/shadows.jsonl" > /dev/null || fail "shadow IoU: $(jq -c '.compare.iou' "$out/shadows.jsonl")"
# The refinement and residual renders cast only the band where edges can be: the report is the full renders'.
"$bin/tools/umbra-register" --views "$out/views.jsonl" --mesh "$out/pyramid.ply" --frame "$out/frame.json" --radius 40 \
  --full-renders -o "$scratch/registered-full.jsonl" --report "$scratch/registration-full.json" -q
cmp -s "$out/registration.json" "$scratch/registration-full.json" \
  || fail "the banded registration differs from full renders: $(diff <(jq -S . "$out/registration.json") <(jq -S . "$scratch/registration-full.json") | head -5)"
# The acquisition times come from the products' metadata; the registration predicts the edges under their sun
# and says how well the common translation is determined.
jq -e -s '.[0].utc_time == "2013-02-08T08:36:09.1Z" and .[1].utc_time == "2013-02-08T08:36:01.3Z"' "$out/views.jsonl" > /dev/null \
  || fail "acquisition times: $(jq -c -s 'map(.utc_time)' "$out/views.jsonl")"
jq -e 'all(.views[]; .edge_model == "shading" and (.relative_shift_px | length) == 2) and (.translation_sigma | length) == 3
       and (.absolute_poorly_determined | type) == "boolean"' "$out/registration.json" > /dev/null \
  || fail "registration report: $(jq -c '[.views[] | .edge_model], .absolute_warnings' "$out/registration.json")"
# umbra-itembuf --register checks the registered views on the same predicted edges: they are where the images'
# edges are, to within a pixel.
jq -e -s 'length == 2 and all(.[]; .registration.edge_model == "shading" and .registration.boundaries == "predicted"
          and (.registration.best_shift_px | map(fabs) | max) <= 1)' "$out/itembuf.jsonl" > /dev/null \
  || fail "itembuf registration: $(jq -c -s 'map([.registration.edge_model, .registration.best_shift_px])' "$out/itembuf.jsonl")"
"$bin/tools/umbra-import-rpc" "$data/giza/img1.tif" --utc 2013-02-08T09:00:00Z -o "$scratch/late.jsonl" \
  --report "$scratch/late.json" 2> "$scratch/late.err"
jq -e '(.warnings | length) == 1 and .images[0].time_source == "--utc"' "$scratch/late.json" > /dev/null \
  && grep -q "differs from the product's 2013-02-08T08:36:09.1Z" "$scratch/late.err" || fail "a --utc against the metadata: $(cat "$scratch/late.err")"
# An RPC view's baseline: the other image carried onto its pixels through the model. Under the same sun (8 s apart)
# a render from one source is that, less what the source does not see: the two agree to the third decimal.
jq -e '.compare.baseline.resampled_through_model and .compare.baseline.photo == "img1.tif"
       and ((.compare.render.ncc - .compare.baseline.ncc) | fabs) < 0.003' "$out/render/img2-from-img1.json" > /dev/null \
  || fail "RPC baseline: $(jq -c '[.compare.render.ncc, .compare.baseline]' "$out/render/img2-from-img1.json")"
for v in img1 img2; do
  jq -e '((.check.ground_shadow_over_sun_albedo - 1) | fabs) < 0.05 and .check.ground_shadow_over_sun_original < 0.7' \
    "$out/albedo-$v.json" > /dev/null || fail "albedo $v: $(jq -c .check "$out/albedo-$v.json")"
done
for f in "$out/dsm.tif" "$out/ortho-img1.tif" "$out/ortho-img2.tif" "$out/buffers/img1.depth.tif"; do
  gdalinfo "$f" > /dev/null || fail "gdalinfo cannot read $f"
done
gdalinfo "$out/buffers/img1.depth.tif" | grep -q "RPC Metadata" || fail "the RPC view's depth lost its RPC"
# That depth's RPC is re-based to its own pixels (crop and shift folded in, no tie point): importing it asks for
# --rpc-of-image, and with it the view sees the model where the registered view does.
set +e
"$bin/tools/umbra-import-rpc" "$out/buffers/img1.depth.tif" -o "$scratch/rebased.jsonl" 2> "$scratch/err.txt"; rc=$?
set -e
[ $rc -eq 1 ] && grep -q "no ModelTransformation or tie point.*--rpc-of-image" "$scratch/err.txt" \
  && [ ! -e "$scratch/rebased.jsonl" ] || fail "a re-based RPC crop without --rpc-of-image: exit $rc, $(cat "$scratch/err.txt")"
"$bin/tools/umbra-import-rpc" "$out/buffers/img1.depth.tif" --rpc-of-image -o "$scratch/rebased.jsonl"
"$bin/tools/umbra-itembuf" --views "$scratch/rebased.jsonl" --mesh "$out/pyramid.ply" --frame "$out/frame.json" \
  --out-dir "$scratch/rebased" > /dev/null
# (OIIO's statistics do not read uint32 ids: GDAL's XYZ text, pixel by pixel; at most 0.1% may differ)
gdal_translate -q -of XYZ "$scratch/rebased/img1.depth.ids.tif" "$scratch/rebased.xyz"
gdal_translate -q -of XYZ "$out/buffers/img1.ids.tif" "$scratch/registered.xyz"
differing=$(paste -d' ' "$scratch/rebased.xyz" "$scratch/registered.xyz" \
  | awk '{ n++; if ($3 != $6) d++ } END { print (n > 0 ? d / n : 1) }')
awk -v d="$differing" 'BEGIN { exit !(d <= 0.001) }' || fail "the re-based RPC's item buffer differs from the registered view's on a share $differing of the pixels"
# New views: view 2 from view 1 alone, view 1 relit under its own sun (from either view's pseudo-albedo).
jq -e '.compare.objects["0"].ncc > 0.95 and .compare.objects["1"].ncc > 0.95' "$out/render/img2-from-img1.json" > /dev/null \
  || fail "view 2 from view 1: $(jq -c '.compare.objects' "$out/render/img2-from-img1.json")"
for v in img1 img2; do
  jq -e '.compare.render.ncc >= 0.95' "$out/render/img1-relit-from-$v.json" > /dev/null \
    || fail "view 1 relit from $v: $(jq -c '.compare.render' "$out/render/img1-relit-from-$v.json")"
done
# The light beyond the paper's (sky visibility and two bounces, the white level from the sand's assumed
# reflectance; docs/light.md): view 1 relit from view 2's pseudo-albedo scores better in sun than the paper's
# model (33.0 against 31.8 dB), and stays near it in shade (NCC 0.952 against 0.960; 33.5 against 36.4 dB).
paper=$out/render/img1-relit-from-img2.json terms=$out/render/img1-relit-terms-from-img2.json
echo "view 1 relit from view 2, paper: $(jq -c '.compare.light_classes | map_values({ncc, psnr_db})' "$paper")"
echo "view 1 relit from view 2, sky and bounces: $(jq -c '.compare.light_classes | map_values({ncc, psnr_db})' "$terms")"
jq -e --slurpfile p "$paper" '.compare as $t | $p[0].compare as $q
  | $t.light_classes.sunlit.psnr_db >= $q.light_classes.sunlit.psnr_db + 0.5 and $t.light_classes.shade.ncc >= 0.94
    and $t.render.ncc >= $q.render.ncc' "$terms" > /dev/null || fail "view 1 relit with the new terms against the paper's model"
jq -e '.white_fit.source | test("reflectance 0.35")' "$out/light-terms-img1.json" > /dev/null || fail "the Giza white level's source"
gdalinfo "$out/render/img2-from-img1.tif" | grep -q "RPC Metadata" || fail "the RPC render lost its RPC"
# A sun from the west changes which faces and which ground are in shade.
oiiotool "$out/render/img1-relit-from-img1.shadow.png" "$out/render/img1-west.shadow.png" --sub --abs --printstats \
  | grep -q 'Stats Avg: 0\.0*[1-9]' || fail "a western sun must move the shadows"
# Sensors that do not exist yet (pipelines/pushbroom.mk): img2's RPC as a physical pushbroom, well under a
# pixel; img2 rendered through it from img1 as well as through the RPC; the perturbed sensor's displacement truth;
# GDAL's RPC transformer on the simulated image agrees with the exact model's ground truth.
P=$out/pushbroom
make -s -C "$source_dir" -f pipelines/pushbroom.mk BIN="$bin" OUT="$out" -j2 "$P/img2-physical-from-img1.json" \
  "$P/img2-physical-errors.json" >> "$out.log" 2>&1 || { cat "$out.log"; fail "pushbroom pipeline"; }
jq -e '.check_max_px < 0.05 and .converged' "$P/img2-physical-fit.json" > /dev/null \
  || fail "physical pushbroom fit: $(jq -c '[.check_rms_px, .check_max_px, .converged]' "$P/img2-physical-fit.json")"
rpc_ncc=$(jq '.compare.render.ncc' "$out/render/img2-from-img1.json")
jq -e --argjson rpc "$rpc_ncc" '.compare.render.ncc > $rpc - 0.002' "$P/img2-physical-from-img1.json" > /dev/null \
  || fail "img2 through the physical pushbroom: $(jq -c '.compare.render.ncc' "$P/img2-physical-from-img1.json") against the RPC's $rpc_ncc"
oiiotool --stats "$P/img2-physical-errors.displacement.tif" | grep -q "StdDev: [01]\." || fail "displacement truth of the perturbed sensor"
gdalinfo "$P/img2-physical-from-img1.tif" | grep -q "RPC Metadata" || fail "the simulated image carries no RPC"
"$bin/tools/umbra-render" --views "$out/registered.jsonl" --mesh "$out/pyramid.ply" --frame "$out/frame.json" \
  --new "$P/img2-physical.jsonl" --only img1.tif -o "$P/ground-check.tif" --truth ground -q > /dev/null
python3 - "$P" <<'PY' || fail "GDAL's RPC transformer against the exact model"
import math, subprocess, sys
p = sys.argv[1]
for x, y in [(100, 100), (400, 400), (700, 650)]:
    lon, lat, h = map(float, subprocess.run(["gdallocationinfo", "-valonly", p + "/ground-check.lonlath.tif", str(x), str(y)],
                                            capture_output=True, text=True, check=True).stdout.split())
    # Ground to pixel: GDAL evaluates the RPC directly (its pixel-to-ground inverse stops at 0.1 px by default).
    out = subprocess.run(["gdaltransform", "-i", "-rpc", p + "/ground-check.tif"],
                         input="%.12f %.12f %.6f\n" % (lon, lat, h), capture_output=True, text=True, check=True).stdout.split()
    miss = math.hypot(float(out[0]) - (x + 0.5), float(out[1]) - (y + 0.5))
    assert miss < 0.001, (x, y, miss)  # pixels
PY

# The evaluation loop (pipelines/giza-stereo.mk) at 300 x 300 pixels of 2.5 m: OpenCV's SGBM on a rectified frame
# pair and on along-track pushbroom pairs without and with jitter, scored against the model; then the study, on
# 9 of its 20 points (the pipeline's rules are the same for any list; a point costs 6 tool runs).
S=$out/stereo
make -s -C "$source_dir" -f pipelines/giza-stereo.mk BIN="$bin" GIZA="$out" OUT="$S" SIZE=300 GSD=2.5 CELL=2.5 -j2 \
  BASE_TO_HEIGHT="0.2 0.5" SUN_ELEVATION="40 10" NOISE="0 20 80" JITTER_URAD="0 40" \
  all study >> "$out.log" 2>&1 || { tail -40 "$out.log"; fail "stereo pipeline"; }
jq -e '.["disparity-score"].visible.mean_error_px < 0.2 and .["disparity-score"].visible.density > 0.8
       and .["dsm-score"].all.mae_m < 1 and .["dsm-score"].all.completeness["2m"] > 0.8' "$S/frame/summary.json" > /dev/null \
  || fail "SGBM on the frame pair: $(jq -c '[.["disparity-score"].visible, .["dsm-score"].all]' "$S/frame/summary.json")"
jq -e '.["disparity-score"].visible.mean_error_px < 0.3 and .["dsm-score"].all.mae_m < 1.5' "$S/along/summary.json" > /dev/null \
  || fail "SGBM on the along-track pair: $(jq -c '[.["disparity-score"].visible, .["dsm-score"].all]' "$S/along/summary.json")"
[ "$(jq -r '.timings | keys | join(" ")' "$S/frame/summary.json")" = "algorithm render-left render-right triangulate" ] \
  || fail "timings per stage: $(jq -c .timings "$S/frame/summary.json")"
# The run's page loads in a browser with every image, and the screenshot is kept to look at.
jq -e '.missing == 0 and .images >= 10' "$S/frame/report.json" > /dev/null || fail "report: $(cat "$S/frame/report.json")"
rc=0; "$source_dir/tests/tools/check_page.sh" "$S/frame/report.html" "$S/frame/report-screenshot.png" || rc=$?
[ $rc -eq 0 ] || [ $rc -eq 77 ] || fail "the report page in Chromium"
if [ $rc -eq 0 ]; then  # and the check sees a missing image
  cp -r "$S/frame" "$S/frame-broken"; rm "$S/frame-broken/report/3.png"
  "$source_dir/tests/tools/check_page.sh" "$S/frame-broken/report.html" "$S/frame-broken/shot.png" > "$out.page.log" 2>&1 \
    && fail "a page with a missing image passed"
  grep -q "image not found: report/3.png" "$out.page.log" || fail "the missing image is not named: $(cat "$out.page.log")"
fi
# The study: a row per point, and the errors grow with the noise.
[ "$(tail -n +2 "$S/study.tsv" | wc -l)" -eq 9 ] || fail "study table: $(cat "$S/study.tsv")"
awk -F'\t' '$1 == "noise" { if (NR > 1 && $6 + 0 < last) bad = 1; last = $6 } END { exit bad }' "$S/study.tsv" \
  || fail "the DSM error should grow with the noise: $(grep noise "$S/study.tsv")"
[ -s "$S/study.png" ] || fail "no study plot"
# The algorithm is a make variable; one that fails, or writes nothing, stops the pair with a clear error and
# leaves no output behind.
for bad in false true; do
  rm -rf "$S/bad"
  if make -s -C "$source_dir" -f pipelines/giza-stereo.mk BIN="$bin" GIZA="$out" OUT="$S/bad" SIZE=100 GSD=7.5 CELL=7.5 \
       ALGORITHM="$bad" "$S/bad/frame/summary.json" > "$out.bad.log" 2>&1; then fail "ALGORITHM=$bad should fail the pipeline"; fi
  grep -q "stereo.mk: the algorithm \(failed\|wrote nothing\)" "$out.bad.log" || fail "ALGORITHM=$bad: $(cat "$out.bad.log")"
  [ ! -e "$S/bad/frame/algorithm-output.tif" ] && [ ! -e "$S/bad/frame/summary.json" ] || fail "ALGORITHM=$bad left an output"
  [ -s "$S/bad/frame/left.tif" ] || fail "ALGORITHM=$bad: the finished renders should be kept"
done
echo "giza pipeline passed"
