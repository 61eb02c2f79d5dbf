#!/usr/bin/env bash
# Runs the executables as a user would: the sample scene end to end, then bad input (exit 1, a message naming
# the file, no output left behind) and a wrong command line (exit 2).
set -euo pipefail
bin=$1; out=$2
rm -rf "$out"; mkdir -p "$out"
fail() { echo "FAILED: $*" >&2; exit 1; }

"$bin/samples/umbra-make-sample" "$out/scene"
"$bin/tools/umbra-import-colmap" "$out/scene/sparse" --images "$out/scene/images" -o "$out/views.jsonl" --check-output "$out/check.json"
[ "$(wc -l < "$out/views.jsonl")" -eq 4 ] || fail "expected 4 views"
jq -e '.max_difference_to_colmap_error_px < 1e-6 and .failed_projections == 0' "$out/check.json" > /dev/null || fail "reprojection check"
# stdout carries the views, so the tool works in a pipe
"$bin/tools/umbra-import-colmap" "$out/scene/sparse" --images "$out/scene/images" | jq -e -s 'length == 4' > /dev/null || fail "pipe"

"$bin/tools/umbra-import-mesh" "$out/scene/mesh.obj" -o "$out/mesh.ply" --report "$out/mesh.json"
jq -e '.faces == 32 and .import.objects == "obj:groups"' "$out/mesh.json" > /dev/null || fail "mesh report"

"$bin/tools/umbra-itembuf" --views "$out/views.jsonl" --mesh "$out/mesh.ply" --out-dir "$out/buffers" --register --overlays > "$out/itembuf.jsonl"
[ "$(wc -l < "$out/itembuf.jsonl")" -eq 4 ] || fail "expected 4 item buffers"
jq -e -s 'all(.[]; (.registration.best_shift_px[0] | fabs) < 1 and (.registration.best_shift_px[1] | fabs) < 1)' "$out/itembuf.jsonl" > /dev/null \
  || fail "registration shift of the sample scene should be within 1 px of zero"
for f in "$out"/buffers/view1.ids.tif "$out"/buffers/view1.depth.tif "$out"/buffers/view1.overlay.png; do
  [ -s "$f" ] || fail "missing $f"
done
iinfo -v "$out/buffers/view1.ids.tif" | grep -q "uint" || fail "item buffer should be an unsigned integer TIFF"

# The sample's points lie on its mesh: the alignment converges and moves nothing measurable.
"$bin/tools/umbra-align" "$out/scene/sparse" --mesh "$out/mesh.ply" --images "$out/scene/images" -o "$out/aligned.jsonl" \
  --report "$out/align.json" --model-out "$out/aligned-model"
jq -e '.converged and (.mesh_from_model.translation | map(fabs) | max) < 1e-4 and (.mesh_from_model.scale - 1 | fabs) < 1e-5' \
  "$out/align.json" > /dev/null || fail "alignment of the sample scene: $(jq -c '.mesh_from_model' "$out/align.json")"
[ -s "$out/aligned-model/points3D.txt" ] || fail "aligned model not written"
"$bin/tools/umbra-align" "$out/scene/sparse" --mesh "$out/mesh.ply" --check-only | jq -e '.keypoint_transfer.overall.median_error_px < 1' > /dev/null \
  || fail "keypoint transfer check"

# The sample's keypoints come from the cameras it states: the mesh bundle keeps them within the standard errors
# it reports (4 views and 90 points know the focal lengths only to a few pixels, and it says so), and its points
# stay within a fraction of a pixel (0.01 units at their range of ~20) of the surface.
"$bin/tools/umbra-align" "$out/scene/sparse" --mesh "$out/mesh.ply" --images "$out/scene/images" -o "$out/adjusted.jsonl" \
  --report "$out/adjust.json" --adjust
jq -e '.mesh_bundle | .converged and (.refined_intrinsics | length) == 8 and .reprojection_after_px < 0.3
       and .surface_median_after < 0.01
       and (.cameras["1"] as $c | [range(8)] | all(($c.after[.] - $c.before[.] | fabs) < 4 * $c.sigma[.] and $c.sigma[.] > 0))' \
  "$out/adjust.json" > /dev/null || fail "mesh bundle on the sample scene: $(jq -c '.mesh_bundle.cameras' "$out/adjust.json")"
[ "$(wc -l < "$out/adjusted.jsonl")" -eq 4 ] || fail "adjusted views"
"$bin/tools/umbra-align" "$out/scene/sparse" --mesh "$out/mesh.ply" --adjust --intrinsics fx,k9 -o "$out/bad-adjusted.jsonl" 2> "$out/err.txt" && fail "unknown intrinsic accepted"
grep -q "no parameter 'k9'" "$out/err.txt" || fail "unknown intrinsic: $(cat "$out/err.txt")"
[ ! -e "$out/bad-adjusted.jsonl" ] || fail "partial output left behind by umbra-align --adjust"

# A georeferenced model made from figures, its DSM as a GeoTIFF that GIS tools read, and frame conversions.
"$bin/tools/umbra-make-pyramid" --lat 29.97917 --lon 31.13417 --base-height 75 --side 230.3 --height 138.5 \
  --slope-deg 51.84 --ground 400 -o "$out/pyramid.ply" --frame-out "$out/pyramid-frame.json"
"$bin/tools/umbra-ortho" --mesh "$out/pyramid.ply" --frame "$out/pyramid-frame.json" --cell 2 --dsm "$out/dsm.tif" > "$out/ortho.json"
gdalinfo -json -stats "$out/dsm.tif" > "$out/dsm-info.json"
jq -e '(.coordinateSystem.wkt | test("UTM zone 36N")) and (.bands[0].noDataValue == -9999)
       and ((.bands[0].maximum - 213.5) | fabs) < 0.01 and ((.bands[0].minimum - 75) | fabs) < 0.05' "$out/dsm-info.json" > /dev/null \
  || fail "DSM GeoTIFF: $(jq -c '[.coordinateSystem.wkt[0:40], .bands[0].minimum, .bands[0].maximum]' "$out/dsm-info.json")"
printf '{"type": "utm", "zone": 36, "hemisphere": "north"}\n' > "$out/utm.json"
"$bin/tools/umbra-georef" --from "$out/pyramid-frame.json" --to "$out/utm.json" --mesh "$out/pyramid.ply" -o "$out/pyramid-utm.ply"
"$bin/tools/umbra-georef" --from "$out/utm.json" --to-enu-centre --frame-out "$out/back-frame.json" --mesh "$out/pyramid-utm.ply" -o "$out/pyramid-back.ply"
jq -e '.type == "enu" and ((.origin.lat - 29.97917) | fabs) < 1e-6' "$out/back-frame.json" > /dev/null || fail "frame of the converted mesh"
# A DSM as GDAL writes one (16-bit integers, its own nodata tag) back to a mesh, and umbra-ortho on its grid
# gives its heights again.
gdal_translate -q -ot Int16 "$out/dsm.tif" "$out/dsm16.tif"
"$bin/tools/umbra-import-dsm" "$out/dsm16.tif" -o "$out/dsm-mesh.ply" --frame "$out/pyramid-frame.json" --report "$out/dsm-mesh.json"
jq -e '.height_check.max_abs_error_m < 1e-3 and .height_check.missed == 0 and .nodata_cells > 0 and .holes.holes > 0
       and .grid.epsg == 32636 and (.warnings | not)' "$out/dsm-mesh.json" > /dev/null || fail "import-dsm report: $(cat "$out/dsm-mesh.json")"
"$bin/tools/umbra-ortho" --mesh "$out/dsm-mesh.ply" --frame "$out/pyramid-frame.json" --like "$out/dsm16.tif" --dsm "$out/dsm-again.tif" > /dev/null
gdal_translate -q -of XYZ "$out/dsm16.tif" "$out/a.xyz"; gdal_translate -q -of XYZ "$out/dsm-again.tif" "$out/b.xyz"
paste -d' ' "$out/a.xyz" "$out/b.xyz" | awk '$3 > -9000 { d = $6 - $3; if (d < 0) d = -d; if (d > m) m = d; n++ }
  $3 <= -9000 && $6 > -9000 { holes++ } END { exit !(n > 1000 && m < 0.01 && holes == 0) }' || fail "DSM round trip through import-dsm and ortho"
"$bin/tools/umbra-ortho" --mesh "$out/pyramid.ply" --frame "$out/pyramid-frame.json" --bounds 320000 3318000 320101 3318050 --cell 2 \
  --dsm "$out/dsm-bounds.tif" | jq -e '.width == 51 and .height == 25 and .x0 == 320000 and .y0 == 3318050' > /dev/null || fail "ortho --bounds"
set +e
"$bin/tools/umbra-import-dsm" "$out/dsm16.tif" -o "$out/no-frame.ply" 2> "$out/err.txt"; rc=$?
set -e
[ $rc -eq 2 ] && grep -q -- "--frame" "$out/err.txt" && [ ! -e "$out/no-frame.ply" ] || fail "import-dsm without a frame: $rc $(cat "$out/err.txt")"
gdal_translate -q -a_nodata none -outsize 50% 50% "$out/dsm.tif" "$out/dsm-untagged.tif"
set +e
"$bin/tools/umbra-import-dsm" "$out/dsm-untagged.tif" -o "$out/untagged.ply" --frame-out "$out/untagged-frame.json" 2> "$out/err.txt"; rc=$?
set -e
[ $rc -eq 1 ] && grep -q -- "--nodata -9999" "$out/err.txt" && [ ! -e "$out/untagged.ply" ] && [ ! -e "$out/untagged-frame.json" ] \
  || fail "a DSM whose nodata nobody named: $rc $(cat "$out/err.txt")"
"$bin/tools/umbra-import-dsm" "$out/dsm-untagged.tif" -o "$out/untagged.ply" --frame-out "$out/untagged-frame.json" --nodata -9999 \
  --max-height-error 0.5 --fill-holes --report "$out/untagged.json"
jq -e '.simplification.faces_after < .simplification.faces_before / 10 and .height_check.max_abs_error_m <= 0.501
       and .holes.filled_cells == .holes.cells' "$out/untagged.json" > /dev/null || fail "simplified import: $(cat "$out/untagged.json")"
set +e
"$bin/tools/umbra-georef" --from "$out/utm.json" --to "$out/pyramid-frame.json" --views "$out/views.jsonl" -o "$out/bad-views.jsonl" 2> "$out/err.txt"; rc=$?
set -e
[ $rc -eq 1 ] && grep -q "rigid" "$out/err.txt" && [ ! -e "$out/bad-views.jsonl" ] || fail "views through UTM must be refused: $(cat "$out/err.txt")"
cp "$out/dsm.tif" "$out/no-rpc.tif"
set +e
"$bin/tools/umbra-import-rpc" "$out/no-rpc.tif" -o "$out/bad-rpc.jsonl" 2> "$out/err.txt"; rc=$?
set -e
[ $rc -eq 1 ] && grep -q "no-rpc" "$out/err.txt" && [ ! -e "$out/bad-rpc.jsonl" ] || fail "TIFF without RPC: $(cat "$out/err.txt")"
for utc in 2013-02-08 2013-02-08T08:36 2013-02-08T08:36:09; do  # no time of day, no seconds, no zone
  set +e
  "$bin/tools/umbra-import-rpc" "$out/no-rpc.tif" --utc "$utc" -o "$out/bad-rpc.jsonl" 2> "$out/err.txt"; rc=$?
  set -e
  [ $rc -eq 2 ] && grep -q -- "--utc $utc: an acquisition time needs the date, the time of day and the zone" "$out/err.txt" \
    && [ ! -e "$out/bad-rpc.jsonl" ] || fail "--utc $utc: exit $rc, $(cat "$out/err.txt")"
done

# The sun: NREL's SPA test case through the tool, and a place without a north refused.
"$bin/tools/umbra-sun" --time 2003-10-17T12:30:30-07:00 --lat 39.742476 --lon -105.1786 --height 1830.14 \
  --pressure 820 --temperature 11 --delta-t 67 > "$out/sun.json"
jq -e '((.azimuth_deg - 194.340241) | fabs) < 0.001 and ((.apparent_zenith_deg - 50.111622) | fabs) < 0.001' "$out/sun.json" > /dev/null \
  || fail "umbra-sun on SPA's test case: $(jq -c . "$out/sun.json")"
printf '{"type": "local", "up": [0, 0, 1]}\n' > "$out/local-frame.json"
set +e
"$bin/tools/umbra-sun" --time 2010-10-12T12:43:07Z --frame "$out/local-frame.json" 2> "$out/err.txt"; rc=$?
set -e
[ $rc -eq 1 ] && grep -q "north" "$out/err.txt" || fail "umbra-sun with a local frame: $(cat "$out/err.txt")"

# Shadows, light and pseudo-albedo on the sample's colour photos, whose light and albedo are known: the light is
# 0.35 + 0.65·δ·cosθ, so a = 0.35 / (0.35 + 0.65·cosθ1) = 0.4849 and A / albedo = 0.35 + 0.65·cosθ1 = 0.7218.
sun="-0.5 -0.7 0.6"
"$bin/tools/umbra-shadowbuf" --views "$out/views.jsonl" --mesh "$out/mesh.ply" --toward-sun $sun --out-dir "$out/shadows" > "$out/shadows.jsonl"
jq -e -s 'length == 4 and .[1].cast > 1000 and .[1].attached > 1000' "$out/shadows.jsonl" > /dev/null || fail "shadow buffers of the sample"
"$bin/tools/umbra-fit-light" --views "$out/views.jsonl" --view view2.png --mesh "$out/mesh.ply" --toward-sun $sun \
  -o "$out/light.json"
jq -e '.linearized_srgb and (.channels | length == 3) and all(.channels[]; ((.a - 0.4849) | fabs) < 0.015)' "$out/light.json" > /dev/null \
  || fail "light of the sample: $(jq -c '[.channels[].a]' "$out/light.json")"
"$bin/tools/umbra-albedo" --views "$out/views.jsonl" --view view2.png --mesh "$out/mesh.ply" --toward-sun $sun \
  --light "$out/light.json" --out-dir "$out/albedo" > "$out/albedo.jsonl"
oiiotool "$out/albedo/view2.albedo-filtered.tif" "$out/scene/truth/view2.albedo.tif" --div --printstats > "$out/ratio.txt"
awk '/Stats Avg/ { for (i = 3; i <= 5; i++) if ($i < 0.7218 * 0.98 || $i > 0.7218 * 1.02) bad = 1 }
     /Stats StdDev/ { for (i = 3; i <= 5; i++) if ($i > 0.01) bad = 1 } END { exit bad }' "$out/ratio.txt" \
  || fail "pseudo-albedo against the sample's true albedo: $(grep -E 'Avg|StdDev' "$out/ratio.txt")"

# New views: each sample photo rendered from the other three (same light) must beat the nearest photo as it
# is by far; view2 relit from its own pseudo-albedo under its own sun comes back to the photo, a new sun moves
# the shadows.
"$bin/tools/umbra-render" --views "$out/views.jsonl" --mesh "$out/mesh.ply" --leave-one-out --out-dir "$out/loo" \
  --stats > "$out/loo.jsonl"
jq -e -s 'length == 5 and .[4].median_ncc > 0.9 and .[4].median_baseline_ncc < 0.5 and (.[4].stats | length) > 3' \
  "$out/loo.jsonl" > /dev/null || fail "leave-one-out on the sample: $(tail -1 "$out/loo.jsonl" | jq -c '[.median_ncc, .median_baseline_ncc]')"
# Each photo against the model textured from the others: the cameras are right, so the best shift is ~0.
jq -e -s '.[0:4] | all(.compare.render.best_shift_px | all(fabs < 0.5))' "$out/loo.jsonl" > /dev/null \
  || fail "leave-one-out shifts: $(jq -c -s '[.[0:4][] | .compare.render.best_shift_px]' "$out/loo.jsonl")"
"$bin/tools/umbra-render" --views "$out/views.jsonl" --mesh "$out/mesh.ply" --like view2.png --only view2.png \
  --albedo-dir "$out/albedo" --light "$out/light.json" --toward-sun $sun --output-encoding srgb \
  -o "$out/relit/view2.png" --compare view2.png --truth all --previews > "$out/relit.json"
jq -e '.compare.render.ncc > 0.97 and .shadow_rays > 10000' "$out/relit.json" > /dev/null \
  || fail "view2 relit under its own sun: $(jq -c '.compare.render' "$out/relit.json")"
for layer in depth normal face object cos_incidence shadow_mask albedo source source_pixel mask samples; do
  f=$(jq -r ".outputs.layers.$layer" "$out/relit.json"); [ -s "$f" ] || fail "ground-truth layer $layer missing"
done
"$bin/tools/umbra-render" --views "$out/views.jsonl" --mesh "$out/mesh.ply" --like view2.png --only view2.png \
  --albedo-dir "$out/albedo" --light "$out/light.json" --toward-sun 0.6 0.5 0.6 -o "$out/relit/east.tif" \
  --truth shading,object -k 4 --adaptive > "$out/east.json"
jq -e '.samples_per_pixel > 1 and .samples_per_pixel < 6 and .pixels.refined > 100' "$out/east.json" > /dev/null \
  || fail "adaptive supersampling: $(jq -c '[.samples_per_pixel, .pixels]' "$out/east.json")"
# Output formats: 16-bit PNG and float EXR of the same render agree.
"$bin/tools/umbra-render" --views "$out/views.jsonl" --mesh "$out/mesh.ply" --like view2.png --exclude view2.png \
  -o "$out/formats/view2.png" --bits 16 > /dev/null
"$bin/tools/umbra-render" --views "$out/views.jsonl" --mesh "$out/mesh.ply" --like view2.png --exclude view2.png \
  -o "$out/formats/view2.exr" > /dev/null
oiiotool --info "$out/formats/view2.png" | grep -q "uint16" || fail "16-bit PNG: $(oiiotool --info "$out/formats/view2.png")"
oiiotool "$out/formats/view2.png" "$out/formats/view2.exr" --fail 0.0001 --diff > /dev/null || fail "16-bit PNG and EXR differ"
# In the sources' own container: 8-bit photos give an 8-bit TIFF whose codes are the 8-bit PNG's.
"$bin/tools/umbra-render" --views "$out/views.jsonl" --mesh "$out/mesh.ply" --like view2.png --exclude view2.png \
  -o "$out/formats/view2-source.tif" --source-bits > /dev/null
oiiotool --info "$out/formats/view2-source.tif" | grep -q "uint8" || fail "--source-bits: $(oiiotool --info "$out/formats/view2-source.tif")"
# The item buffer cache: the first run casts and stores the sources' buffers, the second reads them (same
# image), a damaged entry is named on stderr and cast again (same image), and the user's files are untouched.
for run in 1 2 3; do
  [ $run -eq 3 ] && printf 'damaged' | dd of="$(ls "$out/cache"/*.ibuf | head -1)" bs=1 seek=200 conv=notrunc 2> /dev/null
  "$bin/tools/umbra-render" --views "$out/views.jsonl" --mesh "$out/mesh.ply" --like view2.png --exclude view2.png \
    -o "$out/formats/cached$run.png" --buffer-cache "$out/cache" > "$out/cached$run.json" 2> "$out/cached$run.err"
done
jq -e '.source_buffers == {"cast and cached": 3}' "$out/cached1.json" > /dev/null \
  || fail "cache, first run: $(jq -c .source_buffers "$out/cached1.json")"
jq -e '.source_buffers == {"cache": 3}' "$out/cached2.json" > /dev/null \
  || fail "cache, second run: $(jq -c .source_buffers "$out/cached2.json")"
jq -e '.source_buffers == {"cache": 2, "cast and cached": 1}' "$out/cached3.json" > /dev/null \
  && grep -q "cache entry not used (its pixels do not match their checksum)" "$out/cached3.err" \
  || fail "cache, damaged entry: $(jq -c .source_buffers "$out/cached3.json") $(cat "$out/cached3.err")"
cmp "$out/formats/cached1.png" "$out/formats/cached2.png" && cmp "$out/formats/cached1.png" "$out/formats/cached3.png" \
  || fail "renders from cast and cached item buffers differ"
[ "$(ls "$out/cache" | grep -c '\.ibuf$')" -eq 3 ] && [ -z "$(ls "$out/cache" | grep -v '\.ibuf$')" ] \
  || fail "cache folder: $(ls "$out/cache")"
oiiotool "$out/relit/view2.shadow.png" "$out/relit/east.shadow.png" --sub --abs --printstats > "$out/moved.txt"
grep -q 'Stats Avg: 0\.0*[1-9]' "$out/moved.txt" || fail "a new sun must move the shadows: $(grep Avg "$out/moved.txt")"
set +e
"$bin/tools/umbra-render" --views "$out/views.jsonl" --mesh "$out/mesh.ply" --like view2.png --albedo-dir "$out/albedo" \
  -o "$out/bad-relit.png" 2> "$out/err.txt"; rc=$?
set -e
[ $rc -eq 2 ] && grep -q "needs both" "$out/err.txt" || fail "relight without light: exit $rc, $(cat "$out/err.txt")"
set +e
"$bin/tools/umbra-render" --views "$out/views.jsonl" --mesh "$out/mesh.ply" --like view2.png --exclude view1.png \
  --albedo-dir "$out/albedo" --light "$out/light.json" --toward-sun $sun -o "$out/bad-relit.png" 2> "$out/err.txt"; rc=$?
set -e
[ $rc -eq 1 ] && grep -q "view3.albedo-filtered.tif" "$out/err.txt" || fail "missing albedo: exit $rc, $(cat "$out/err.txt")"
[ ! -e "$out/bad-relit.png" ] || fail "partial output left behind by umbra-render"
# A name that is no view (a typo) is an error, not a render with the target among its own sources.
for option in --exclude --only; do
  set +e
  "$bin/tools/umbra-render" --views "$out/views.jsonl" --mesh "$out/mesh.ply" --like view2.png $option view2.pgn \
    -o "$out/bad-name.png" 2> "$out/err.txt"; rc=$?
  set -e
  [ $rc -eq 1 ] && grep -q "views.jsonl: $option names 'view2.pgn', which is no view of this file (view1.png" "$out/err.txt" \
    || fail "$option with no such view: exit $rc, $(cat "$out/err.txt")"
  [ ! -e "$out/bad-name.png" ] || fail "umbra-render $option with no such view left an output"
done

# Mesh support: the sample's own points support all of its faces.
"$bin/tools/umbra-import-mesh" "$out/scene/mesh.obj" -o "$out/supported.ply" --support "$out/scene/sparse" --report "$out/supported.json"
jq -e '.support.faces_removed == 0 and .support.points > 10' "$out/supported.json" > /dev/null || fail "mesh support: $(jq -c .support "$out/supported.json")"

# Bad input: exit 1, the file named, nothing written.
set +e
"$bin/tools/umbra-align" "$out/scene/sparse" --mesh "$out/no-mesh.ply" -o "$out/bad-aligned.jsonl" 2> "$out/err.txt"; rc=$?
set -e
[ $rc -eq 1 ] || fail "missing mesh: exit $rc, expected 1"
grep -q "no-mesh.ply" "$out/err.txt" || fail "error should name the mesh: $(cat "$out/err.txt")"
[ ! -e "$out/bad-aligned.jsonl" ] || fail "partial output left behind by umbra-align"

set +e
"$bin/tools/umbra-import-colmap" "$out/nowhere" -o "$out/bad.jsonl" 2> "$out/err.txt"; rc=$?
set -e
[ $rc -eq 1 ] || fail "missing model: exit $rc, expected 1"
grep -q "nowhere" "$out/err.txt" || fail "error should name the folder"
[ ! -e "$out/bad.jsonl" ] || fail "partial output left behind"

printf '{"name":"x"}\n' > "$out/broken.jsonl"
set +e
"$bin/tools/umbra-itembuf" --views "$out/broken.jsonl" --mesh "$out/mesh.ply" --out-dir "$out/b2" 2> "$out/err.txt"; rc=$?
set -e
[ $rc -eq 1 ] || fail "broken views: exit $rc, expected 1"
grep -q "broken.jsonl:1" "$out/err.txt" || fail "error should name file and line: $(cat "$out/err.txt")"

set +e
"$bin/tools/umbra-itembuf" --no-such-option 2> /dev/null; rc=$?
set -e
[ $rc -eq 2 ] || fail "wrong command line: exit $rc, expected 2"
"$bin/tools/umbra-itembuf" --help > "$out/help.txt" && grep -q "Example" "$out/help.txt" || fail "--help shows an example"
# A wrong-typed field names file, line and field; a misspelt key is reported, not silently ignored.
jq -c '.utc_time = 12' "$out/views.jsonl" > "$out/bad-time.jsonl"
set +e
"$bin/tools/umbra-shadowbuf" --views "$out/bad-time.jsonl" --mesh "$out/mesh.ply" --out-dir "$out/b3" 2> "$out/err.txt"; rc=$?
set -e
[ $rc -eq 1 ] && grep -q "bad-time.jsonl:1: utc_time: expected an ISO 8601 string" "$out/err.txt" || fail "utc_time of the wrong type: exit $rc, $(cat "$out/err.txt")"
jq -c '.utc_tme = "2010-10-12T12:43:07Z"' "$out/views.jsonl" > "$out/typo.jsonl"
"$bin/tools/umbra-itembuf" --views "$out/typo.jsonl" --mesh "$out/mesh.ply" --view view1.png --out-dir "$out/b4" > /dev/null 2> "$out/err.txt"
grep -q "typo.jsonl:1: unknown key 'utc_tme'" "$out/err.txt" || fail "a misspelt key must be reported: $(cat "$out/err.txt")"
# Conflicting options are a command-line mistake (exit 2), not a data error.
set +e
"$bin/tools/umbra-sun" --from-shadows "$out/pairs.json" 2> "$out/err.txt"; rc=$?
set -e
[ $rc -eq 2 ] || fail "umbra-sun --from-shadows without --views: exit $rc, expected 2"
# A sensor that does not exist yet: the sample's line scanner, butted and distorted, on a jittering flight
# (samples/sensors). The ideal sensor's displacement truth is finite where the model is seen, about a pixel.
src=$(cd "$(dirname "$0")/../.." && pwd)
(cd "$src" && "$bin/tools/umbra-render" --views "$out/views.jsonl" --mesh "$out/mesh.ply" --new samples/sensors/pushbroom.jsonl \
   --new-view pushbroom-errors -o "$out/pushbroom.png" --truth ground,displacement,mask) > "$out/pushbroom.json"
jq -e '.width == 800 and .height == 800' "$out/pushbroom.json" > /dev/null || fail "pushbroom render report"
oiiotool --stats "$out/pushbroom.displacement.tif" > "$out/displacement.txt"
python3 - "$out/displacement.txt" <<'PY' || fail "displacement truth: $(cat "$out/displacement.txt")"
import sys
text = open(sys.argv[1]).read()
dev = [float(v) for v in text.split("StdDev:")[1].split("(")[0].split()]
finite = [int(v) for v in text.split("FiniteCount:")[1].split()[:2]]
assert 0.3 < dev[0] < 3 and dev[1] < 1 and finite[0] > 400000, (dev, finite)
PY
set +e
# Copied elsewhere, the line names its sensor and platform files absolutely (relative paths are the views file's).
jq -c --arg d "$src/samples/sensors/" '.camera.lines = -4 | .camera.sensor = $d + .camera.sensor | .camera.platform = $d + .camera.platform' \
  "$src/samples/sensors/pushbroom.jsonl" | head -1 > "$out/bad-sensor.jsonl"
(cd "$src" && "$bin/tools/umbra-render" --views "$out/views.jsonl" --mesh "$out/mesh.ply" --new "$out/bad-sensor.jsonl" \
   -o "$out/bad-sensor.png" 2> "$out/err.txt"); rc=$?
set -e
[ $rc -eq 1 ] && grep -q "bad-sensor.jsonl:1: camera.lines: expected a positive integer" "$out/err.txt" && [ ! -e "$out/bad-sensor.png" ] \
  || fail "a negative line count: exit $rc, $(cat "$out/err.txt")"
# A planned sequence renders in one process, each frame as a single render of it would.
"$bin/tools/umbra-plan" path --key 30 -30 25 0 0 0 --key 30 30 20 0 0 2 --frames 4 --width 320 --height 240 --focal 300 \
  -o "$out/path.jsonl"
"$bin/tools/umbra-render" --views "$out/views.jsonl" --mesh "$out/mesh.ply" --new "$out/path.jsonl" --sequence \
  --out-dir "$out/movie" > "$out/movie.jsonl"
[ "$(ls "$out"/movie/plan-*.png | wc -l)" -eq 4 ] || fail "a 4-frame sequence"
tail -1 "$out/movie.jsonl" | jq -e '.sequence.frames == 4' > /dev/null || fail "sequence summary: $(tail -1 "$out/movie.jsonl")"
"$bin/tools/umbra-render" --views "$out/views.jsonl" --mesh "$out/mesh.ply" --new "$out/path.jsonl" --new-view plan-0002 \
  -o "$out/frame2.png" > /dev/null
oiiotool --diff "$out/frame2.png" "$out/movie/plan-0002.png" > /dev/null || fail "a sequence frame differs from its single render"
# The same path as a video (pipelines/movie.mk: umbra-plan path, one --sequence render, Debian's ffmpeg).
make -s -C "$src" -f pipelines/movie.mk BIN="$bin" VIEWS="$out/views.jsonl" MESH="$out/mesh.ply" OUT="$out/movie-mk" \
  KEYS='--key 30 -30 25 0 0 0 --key 30 30 20 0 0 2 --key -30 30 25 0 0 0' FRAMES=12 WIDTH=320 HEIGHT=240 FOCAL=300 \
  > "$out/movie.log" 2>&1 || { cat "$out/movie.log"; fail "movie pipeline"; }
[ "$(ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames,width -of csv=p=0 "$out/movie-mk/movie.mp4")" \
  = "320,12" ] || fail "the movie should have 12 frames of 320 px: $(ffprobe -v error -show_streams "$out/movie-mk/movie.mp4" | head -5)"

# The evaluation loop on the sample: a rectified pair with its truth, OpenCV's SGBM (the algorithm under test)
# scored on it, a threshold shadow detector scored on the eastern-sun render.
"$bin/tools/umbra-plan" stereo --target 0 0 0 --distance 30 --base-to-height 0.2 --rectified --width 640 --height 480 \
  --focal 600 -o "$out/pair.jsonl"
"$bin/tools/umbra-render" --views "$out/views.jsonl" --mesh "$out/mesh.ply" --new "$out/pair.jsonl" --new-view plan-left \
  --pair plan-right -o "$out/pair-left.png" -q > /dev/null
"$bin/tools/umbra-render" --views "$out/views.jsonl" --mesh "$out/mesh.ply" --new "$out/pair.jsonl" --new-view plan-right \
  -o "$out/pair-right.png" -q > /dev/null
"$bin/algorithms/sgbm-disparity" "$out/pair-left.png" "$out/pair-right.png" -o "$out/sgbm.tif" --min-disparity 110 \
  --max-disparity 160 | jq -e '.matched > 150000' > /dev/null || fail "SGBM matched too little"
"$bin/tools/umbra-eval-disparity" --estimate "$out/sgbm.tif" --truth "$out/pair-left.disparity.tif" \
  --visibility "$out/pair-left.pair-visibility.png" --preview "$out/sgbm-error.png" -o "$out/sgbm-score.json"
jq -e '.visible.density > 0.75 and .visible.mean_error_px < 1.5 and .visible.bad["2"] < 0.08 and .occluded.pixels > 1000
       and .visible.pixels + .occluded.pixels == .all.pixels' "$out/sgbm-score.json" > /dev/null \
  || fail "SGBM on the sample's pair: $(jq -c .visible "$out/sgbm-score.json")"
[ -s "$out/sgbm-error.png" ] || fail "no disparity error preview"
"$bin/algorithms/shadow-threshold" "$out/relit/east.tif" -o "$out/east-shadow.png" > /dev/null
"$bin/tools/umbra-eval-shadow" --detected "$out/east-shadow.png" --truth "$out/relit/east.shadow.png" \
  --objects "$out/relit/east.object.tif" --map "$out/east-shadow-score.png" > "$out/shadow-score.json"
jq -e '.recall_cast > 0.95 and .iou > 0.25 and (.objects | length) >= 3' "$out/shadow-score.json" > /dev/null \
  || fail "threshold shadow detector: $(jq -c '{iou, precision, recall}' "$out/shadow-score.json")"
# Bad input to the scorers: the file named, exit 1, nothing written.
set +e
"$bin/tools/umbra-eval-disparity" --estimate "$out/pair-right.png" --truth "$out/sgbm.tif" --visibility "$out/pair-left.pair-visibility.png" \
  --preview "$out/bad-preview.png" 2> "$out/err.txt" > /dev/null; rc=$?
[ $rc -eq 1 ] && grep -q "pair-right.png.*channel" "$out/err.txt" && [ ! -e "$out/bad-preview.png" ] \
  || fail "a colour image as a disparity map: exit $rc, $(cat "$out/err.txt")"
"$bin/tools/umbra-eval-dsm" --reference "$out/sgbm.tif" --estimate "$out/sgbm.tif" 2> "$out/err.txt" > /dev/null; rc=$?
[ $rc -eq 1 ] && grep -q "sgbm.tif:ModelTiepoint: missing" "$out/err.txt" || fail "a DSM without georeferencing: exit $rc, $(cat "$out/err.txt")"
oiiotool --create 20x10 1 -d uint8 -o "$out/small-mask.png"
"$bin/tools/umbra-eval-shadow" --detected "$out/small-mask.png" --truth "$out/relit/east.shadow.png" 2> "$out/err.txt" > /dev/null; rc=$?
[ $rc -eq 1 ] && grep -q "small-mask.png: 20 x 10, the truth is" "$out/err.txt" || fail "a mask of the wrong size: exit $rc, $(cat "$out/err.txt")"
set -e

# A dataset (pipelines/dataset.mk): 2 views x 2 suns x 2 sensor settings from a settings file; a changed sun
# re-renders only its images; bad settings and a failing render leave clear errors and no partial output.
D=$out/dataset
jq --arg o "$out" '.scene = {views: "\($o)/views.jsonl", mesh: "\($o)/mesh.ply", albedo_dir: "\($o)/albedo", light: "\($o)/light.json", sources: ["view2.png"]}
                   | .new_views = "\($o)/dataset-views.jsonl"' "$src/samples/datasets/sample.json" > "$out/dataset.json"
cp "$src/samples/datasets/sample-views.jsonl" "$out/dataset-views.jsonl"
make -s -C "$src" -f pipelines/dataset.mk BIN="$bin" SETTINGS="$out/dataset.json" OUT="$D" -j2 > "$out/dataset.log" 2>&1 \
  || { cat "$out/dataset.log"; fail "dataset"; }
[ "$(wc -l < "$D/index.jsonl")" -eq 8 ] && [ "$(ls "$D"/renders/*/*/*/image.png | wc -l)" -eq 8 ] || fail "8 images in the dataset"
[ -s "$D/renders/survey-L01-0001/low-west/noisy/image.depth.tif" ] || fail "truth beside each image"
while IFS= read -r f; do [ -s "$f" ] || fail "the index names a file that is not there: $f"; done \
  < <(jq -r '.outputs | .. | strings' "$D/index.jsonl")
oiiotool --diff "$D/renders/survey-L01-0001/east/clean/image.png" "$D/renders/survey-L01-0001/east/noisy/image.png" > /dev/null \
  && fail "the noisy setting made the same image"
touch "$out/dataset.json"
[ "$(make -n -C "$src" -f pipelines/dataset.mk BIN="$bin" SETTINGS="$out/dataset.json" OUT="$D" | grep -c 'umbra-render ')" -eq 0 ] \
  || fail "an unchanged settings file re-renders"
jq '.suns[1].elevation_deg = 25' "$out/dataset.json" > "$out/dataset2.json" && mv "$out/dataset2.json" "$out/dataset.json"
redo=$(make -n -C "$src" -f pipelines/dataset.mk BIN="$bin" SETTINGS="$out/dataset.json" OUT="$D" | grep -o 'renders/[^ ]*\.partial/image' | sort -u)
[ "$(wc -l <<< "$redo")" -eq 4 ] && ! grep -q east <<< "$redo" || fail "a changed sun should re-render its 4 images only: $redo"
jq 'del(.scene.mesh)' "$out/dataset.json" > "$out/bad-dataset.json"
set +e
"$bin/tools/umbra-dataset" --settings "$out/bad-dataset.json" --out-dir "$out/bad-dataset" 2> "$out/err.txt"; rc=$?
[ $rc -eq 1 ] && grep -q "bad-dataset.json.*mesh" "$out/err.txt" && [ ! -e "$out/bad-dataset/dataset.mk" ] \
  || fail "settings without a mesh: exit $rc, $(cat "$out/err.txt")"
jq '.sensors[0].supersampling = "two"' "$out/dataset.json" > "$out/bad-dataset.json"
"$bin/tools/umbra-dataset" --settings "$out/bad-dataset.json" --out-dir "$out/bad-dataset" 2> "$out/err.txt"; rc=$?
[ $rc -eq 1 ] && grep -q "sensors\[0\].*supersampling" "$out/err.txt" || fail "a wrong field type: exit $rc, $(cat "$out/err.txt")"
jq 'del(.scene.light)' "$out/dataset.json" > "$out/bad-dataset.json"
"$bin/tools/umbra-dataset" --settings "$out/bad-dataset.json" --out-dir "$out/bad-dataset" 2> "$out/err.txt"; rc=$?
[ $rc -eq 1 ] && grep -q "scene.light" "$out/err.txt" || fail "relighting without a light file: exit $rc, $(cat "$out/err.txt")"
# A render that fails (the mesh is not a mesh): make stops, the finished images stay, nothing partial is left.
echo "not a mesh" > "$out/broken.ply"
jq --arg m "$out/broken.ply" '.suns[1].elevation_deg = 30 | .scene.mesh = $m' "$out/dataset.json" > "$out/dataset3.json"
make -s -C "$src" -f pipelines/dataset.mk BIN="$bin" SETTINGS="$out/dataset3.json" OUT="$D" -k > "$out/dataset.log" 2>&1; rc=$?
[ $rc -ne 0 ] && grep -q "umbra-render: error: .*broken.ply" "$out/dataset.log" \
  || fail "a failing render should stop the dataset: $(tail -3 "$out/dataset.log")"
[ "$(find "$D/renders" -name '*.partial' | wc -l)" -eq 0 ] || fail "partial renders left: $(find "$D/renders" -name '*.partial')"
[ -s "$D/renders/survey-L01-0001/east/clean/image.png" ] || fail "the finished images should be kept"
set -e
echo "tool tests passed"
