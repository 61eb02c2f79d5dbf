#!/usr/bin/env bash
# The geometric core on the real Sceaux photos: COLMAP's cameras bundle-adjusted to the refined mesh (which
# OpenMVS made with its own calibration), then the paper's model check at full resolution. The issue's
# criterion: every photo's best registering shift within 1 px of zero.
set -euo pipefail
bin=$1; data=$2; out=$3; source_dir=$4
if [ ! -e "$data/sceaux/colmap/sparse/cameras.bin" ]; then
  echo "SKIPPED: real test data $data/sceaux is absent (it lives in ../shared/data beside the project; see README)"
  exit 0
fi
fail() { echo "FAILED: $*" >&2; exit 1; }
rm -rf "$out"; mkdir -p "$(dirname "$out")"
make -s -C "$source_dir" -f pipelines/sceaux.mk BIN="$bin" DATA="$data/sceaux" OUT="$out" MESH=refine -j2 \
  "$out/itembuf-refine-adjusted.jsonl" "$out/itembuf-refine-adjusted-ncc.jsonl" > "$out.log" 2>&1 || { cat "$out.log"; fail "pipeline"; }
# Square pixels (COLMAP had fy/fx = 1.0087), the keypoints as well explained as COLMAP had them (0.537 px).
jq -e '.mesh_bundle | .converged and .reprojection_after_px < 0.55
       and (.cameras["1"].after as $p | ($p[1] / $p[0] - 1 | fabs) < 1e-3)' "$out/adjust-refine.json" > /dev/null \
  || fail "mesh bundle: $(jq -c '.mesh_bundle.cameras' "$out/adjust-refine.json")"
[ "$(wc -l < "$out/itembuf-refine-adjusted-ncc.jsonl")" -eq 11 ] || fail "expected 11 photos"
jq -e -s 'all(.[]; .registration.best_shift_px | map(fabs) | max < 1)' "$out/itembuf-refine-adjusted-ncc.jsonl" > /dev/null \
  || fail "NCC registration shifts: $(jq -c -s 'map([.name, .registration.best_shift_px])' "$out/itembuf-refine-adjusted-ncc.jsonl")"
# The oriented score also weighs the mesh's occlusion outlines, which multi-view stereo places least well:
# within 1 px in x everywhere and within 1.25 px in y (100_7110, under a tree the model lacks, is the worst).
jq -e -s 'all(.[]; (.registration.best_shift_px[0] | fabs) < 1 and (.registration.best_shift_px[1] | fabs) < 1.25)' \
  "$out/itembuf-refine-adjusted.jsonl" > /dev/null \
  || fail "oriented registration shifts: $(jq -c -s 'map([.name, .registration.best_shift_px])' "$out/itembuf-refine-adjusted.jsonl")"
echo "Sceaux: $(jq -c -s 'map(.registration.best_shift_px | map(.*100 | round / 100))' "$out/itembuf-refine-adjusted-ncc.jsonl")"

# Up from plumb walls: the ground's mean normal on this mesh leans 14 degrees (its near-horizontal faces are
# mostly roof), the walls' common direction agrees with a pavilion's corner edge triangulated by hand (1.2 deg).
"$bin/tools/umbra-estimate-up" --views "$out/views-adjusted-refine.jsonl" --mesh "$out/mesh-refine.ply" > "$out/up.json"
jq -e '.walls_second_spread > 0.1 and .walls_area_fraction > 0.3' "$out/up.json" > /dev/null || fail "walls up: $(cat "$out/up.json")"
walls_up=$(jq -c '.up_from_walls' "$out/up.json")
# The sun from the bollard's shadow, above the plumb walls' horizontal, against the time and place of the EXIF.
jq --argjson up "$walls_up" '.up = $up' "$source_dir/tests/tools/sceaux-bollard-pairs.json" > "$out/bollard.json"
"$bin/tools/umbra-sun" --from-shadows "$out/bollard.json" --views "$out/views-adjusted-refine.jsonl" --mesh "$out/mesh-refine.ply" \
  > "$out/sun-measured.json" 2>&1 || { cat "$out/sun-measured.json"; fail "sun from the bollard"; }
"$bin/tools/umbra-sun" --time 2010-10-12T14:43:07+02:00 --lat 48.7772 --lon 2.2954 > "$out/sun-time.json"
jq -e -n --slurpfile m "$out/sun-measured.json" --slurpfile t "$out/sun-time.json" \
  '($m[0].elevation_above_ground_deg - $t[0].elevation_deg | fabs) < 2' > /dev/null \
  || fail "Sceaux sun: measured $(jq -c '.elevation_above_ground_deg' "$out/sun-measured.json"), from the time $(jq -c '.elevation_deg' "$out/sun-time.json")"
echo "Sceaux sun elevation: measured $(jq -c '[.elevation_above_ground_deg, .uncertainty_deg]' "$out/sun-measured.json"), from the EXIF time $(jq -c '.elevation_deg' "$out/sun-time.json")"
# A movie of the castle along the photographers' arc (make -f pipelines/sceaux.mk movie; the full one is 60 frames
# at 1000 x 1000): 6 small frames through the adjusted cameras, encoded by ffmpeg.
make -s -C "$source_dir" -f pipelines/sceaux.mk BIN="$bin" DATA="$data/sceaux" OUT="$out" MESH=refine MOVIE_FRAMES=6 \
  MOVIE_SIZE=200 movie > "$out/movie.log" 2>&1 || { tail -20 "$out/movie.log"; fail "Sceaux movie"; }
[ "$(ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames -of csv=p=0 "$out/movie/movie.mp4")" = 6 ] \
  || fail "the Sceaux movie should have 6 frames"
oiiotool --stats "$out/movie/frames/frame-0003.png" | awk '/Stats Avg/ { exit !($3 > 20) }' \
  || fail "the middle frame of the movie should see the castle: $(oiiotool --stats "$out/movie/frames/frame-0003.png" | grep Avg)"
echo "Sceaux movie: $(tail -1 "$out/movie/sequence.jsonl" | jq -c .sequence)"
