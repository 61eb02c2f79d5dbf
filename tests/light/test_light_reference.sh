#!/usr/bin/env bash
# The light model against Blender's path tracer (pipelines/light-reference.mk on tests/data/light-reference): the
# paper's model and the one with sky visibility and four bounces (as Cycles), fitted on the five source renders under each
# sun and relit under every sun. Checks what the issue asks of the model (issue 14) where it is met, and that
# the terms beyond the paper's improve on it where it is not yet: numbers in docs/light.md.
set -euo pipefail
# LIGHT: the pipeline's output folder; by default the demo's (ctest runs tool_examples, whose demo makes it,
# first), where make finds everything made; else this test's own, made here.
bin=$1; scratch=$2; src=$3; light=${4:-$2/pipeline}
fail() { echo "FAILED: $*" >&2; exit 1; }
rm -rf "$scratch"; mkdir -p "$scratch"
make -s -C "$src" -f pipelines/light-reference.mk BIN="$bin" OUT="$light" MODELS="paper bounces4" > "$scratch/make.log" 2>&1 \
  || { tail -20 "$scratch/make.log"; fail "the light reference pipeline"; }
s=$light/summary.jsonl
# jq over the lines of one model and kind: the worst (min or max) of a class's number, classes of 200 pixels or more.
worst() { jq -s --arg m "$1" --arg k "$2" "map(select(.model == \$m and .kind == \$k) | $3 | select(.pixels >= 200) | $4) | $5" "$s"; }
cat "$light/summary.md" "$light/cost.md"
relit_sunlit=$(worst bounces4 relight .sunlit .psnr_db min)
relit_was_shade=$(worst bounces4 relight .sunlit_was_shade .psnr_db min)
paper_was_shade=$(worst paper relight .sunlit_was_shade .psnr_db min)
relit_shade=$(worst bounces4 relight .shade .psnr_db min)
paper_shade=$(worst paper relight .shade .psnr_db min)
albedo_sun=$(worst bounces4 albedo .sunlit .mae max)
albedo_shade=$(worst bounces4 albedo .shade .mae max)
paper_albedo_shade=$(worst paper albedo .shade .mae max)
albedo_shade_median=$(jq -s 'map(select(.model == "bounces4" and .kind == "albedo" and .shade.pixels >= 200) | .shade.mae) | sort | .[length / 2 | floor]' "$s")
echo "bounces4: relit sunlit >= $relit_sunlit dB, was in shade >= $relit_was_shade dB (paper $paper_was_shade), shade >= $relit_shade dB (paper $paper_shade)"
echo "bounces4: albedo MAE sunlit <= $albedo_sun, shade <= $albedo_shade (median $albedo_shade_median; paper $paper_albedo_shade)"
awk -v v="$relit_sunlit" 'BEGIN { exit !(v >= 38) }' || fail "relit sunlit pixels: worst $relit_sunlit dB < 38"
awk -v v="$relit_was_shade" -v p="$paper_was_shade" 'BEGIN { exit !(v >= 32 && v >= p + 10) }' \
  || fail "relit surfaces that were in shade: worst $relit_was_shade dB (paper $paper_was_shade): expected >= 32 and 10 dB over the paper's"
awk -v v="$relit_shade" -v p="$paper_shade" 'BEGIN { exit !(v >= 36 && v > p) }' \
  || fail "relit shade: worst $relit_shade dB (paper $paper_shade)"
awk -v v="$albedo_sun" 'BEGIN { exit !(v <= 0.003) }' || fail "pseudo-albedo MAE in sun: worst $albedo_sun > 0.003"
awk -v v="$albedo_shade" -v m="$albedo_shade_median" -v p="$paper_albedo_shade" 'BEGIN { exit !(v <= 0.03 && m <= 0.012 && v < p / 4) }' \
  || fail "pseudo-albedo MAE in shade: worst $albedo_shade, median $albedo_shade_median (paper $paper_albedo_shade)"
# The light model alone (umbra's light on Cycles' albedo): 40 dB in every class and pair, so what the relit
# views still lack is the albedo (its estimate in the sources and their mapping into the view).
for class in sunlit sunlit_was_shade shade; do
  light_only=$(worst bounces4 relight ".light_only.$class" .psnr_db min)
  echo "bounces4: light only, $class >= $light_only dB"
  awk -v v="$light_only" 'BEGIN { exit !(v >= 40) }' || fail "the light model alone, $class: worst $light_only dB < 40"
done
# Every fit found the light within 1.5% of the reference's a = π·L / (E·sin(elevation) + π·L) per channel.
for sun in sun60 sun30 sun8; do
  jq -e --slurpfile scene "$light/scene/scene.json" --arg s "$sun" '
    ($scene[0]) as $d | ($d.suns[] | select(.name == $s) | .elevation_deg * 3.141592653589793 / 180 | sin) as $h
    | [range(0; 3) as $c | (3.141592653589793 * $d.sky_radiance[$c]) / ($d.sun_irradiance * $h + 3.141592653589793 * $d.sky_radiance[$c])] as $truth
    | [range(0; 3) as $c | (.channels[$c].a - $truth[$c]) / $truth[$c] | fabs] | max < 0.015' "$light/bounces4/$sun/light.json" > /dev/null \
    || fail "the fit under $sun: a = $(jq -c '[.channels[].a]' "$light/bounces4/$sun/light.json"), more than 1.5% from the reference's"
done
# Extreme cases through the tools, on the same scene: clear errors (exit 1 for bad input, 2 for a command line
# that cannot be; the reason named, no output) or finite outputs.
sc=$light/scene; views="--view src-ne --view src-top"
expect_error() {  # WHAT EXIT PATTERN COMMAND...
  local what=$1 expected=$2 pattern=$3; shift 3
  set +e; "$@" > "$scratch/err.out" 2> "$scratch/err.txt"; local rc=$?; set -e
  [ $rc -eq "$expected" ] && grep -q "$pattern" "$scratch/err.txt" || fail "$what: exit $rc, $(head -3 "$scratch/err.txt")"
}
# The white level withheld, as a real photo states none: umbra-fit-light finds it from the bounced light. Under
# the 30-degree sun within 3% per channel (1.9% measured; the 8-degree sun's is 7.4%, docs/light.md), every channel determined,
# and both new views relit from it under every sun within 1 dB of those relit with the level given.
truth_white() { jq -c --arg s "$1" '.sun_irradiance as $e | (.suns[] | select(.name == $s) | .elevation_deg * 3.141592653589793 / 180 | sin) as $h
  | [.sky_radiance[] | ($e * $h + 3.141592653589793 * .) / 3.141592653589793]' "$light/scene/scene.json"; }
mkdir -p "$scratch/fit" && ln -s "$light/sky-cache" "$scratch/fit/sky-cache"
make -s -C "$src" -f pipelines/light-reference.mk BIN="$bin" OUT="$scratch/fit" WHITE=fit "$scratch/fit/bounces4/sun30/light.json" "$scratch/fit/bounces4/sun30/relight.jsonl" \
  > "$scratch/fit.log" 2>&1 || { tail -20 "$scratch/fit.log"; fail "the light reference pipeline with the white level withheld"; }
fitted=$scratch/fit/bounces4/sun30/light.json
echo "white level under sun30: fitted $(jq -c '.white_fit.value' "$fitted"), true $(truth_white sun30)"
jq -e --argjson truth "$(truth_white sun30)" '[range(0; 3) as $c | (.white_fit.value[$c] / $truth[$c] - 1) | fabs] | max < 0.03' "$fitted" > /dev/null \
  || fail "the fitted white level $(jq -c .white_fit.value "$fitted") is more than 3% from $(truth_white sun30)"
jq -e '[.white_fit.channels[].determined] | all' "$fitted" > /dev/null || fail "the fitted white level is not determined in every channel"
for class in sunlit sunlit_was_shade shade; do
  worst_of() { jq -s "map(.$class | select(.pixels >= 200) | .psnr_db) | min" "$1"; }
  given=$(worst_of "$light/bounces4/sun30/relight.jsonl"); found=$(worst_of "$scratch/fit/bounces4/sun30/relight.jsonl")
  echo "relit from sun30, $class: worst $found dB with the white level found, $given dB with it given"
  awk -v f="$found" -v g="$given" 'BEGIN { exit !(f >= g - 1) }' || fail "relit $class with the white level found: $found dB, given $given dB"
done
# The fallbacks the user can name: a region of known reflectance (block-c's wall in src-ne) within 2%; the sunlit
# ground's median, finite.
"$bin/tools/umbra-fit-light" --views "$sc/sources.sun30.jsonl" $(printf -- '--view %s ' src-ne src-se src-sw src-nw src-top) \
  --mesh "$sc/mesh.obj" --sun "$sc/sun30.sun.json" --sun-disc 0.53 --sky rays --bounces 4 \
  --sky-cache "$light/sky-cache" --white region:src-ne:148,108,168,128:0.7,0.68,0.64 -q -o "$scratch/region.json" || fail "the white level from a region"
jq -e --argjson truth "$(truth_white sun30)" '[range(0; 3) as $c | (.white_fit.value[$c] / $truth[$c] - 1) | fabs] | max < 0.02' \
  "$scratch/region.json" > /dev/null || fail "the white level from a region: $(jq -c .white_fit.value "$scratch/region.json")"
"$bin/tools/umbra-fit-light" --views "$sc/sources.sun30.jsonl" --view src-ne --view src-top --mesh "$sc/mesh.obj" \
  --sun "$sc/sun30.sun.json" --sky rays --bounces 2 --sky-cache "$light/sky-cache" --white ground:0.15 -q -o "$scratch/ground.json" \
  || fail "the white level from the ground"
jq -e '.white_fit.value | length == 3 and all(isfinite and . > 0)' "$scratch/ground.json" > /dev/null || fail "the white level from the ground"
expect_error "a white level to find without bounces" 2 "only bounced light" "$bin/tools/umbra-fit-light" --views "$sc/sources.sun60.jsonl" \
  $views --mesh "$sc/mesh.obj" --sun "$sc/sun60.sun.json" --white fit -o "$scratch/no-bounce.json"
expect_error "a region of a view not fitted" 1 "no view named" "$bin/tools/umbra-fit-light" --views "$sc/sources.sun60.jsonl" \
  $views --mesh "$sc/mesh.obj" --sun "$sc/sun60.sun.json" --sky rays --bounces 1 --white region:src-sw:0,0,10,10:0.5 -o "$scratch/no-view.json"
[ ! -e "$scratch/no-bounce.json" ] && [ ! -e "$scratch/no-view.json" ] || fail "a refused fit left a light file"
jq 'del(.terms.white)' "$light/bounces4/sun60/light.json" > "$scratch/light-no-white.json"
expect_error "a light file with bounces and no white level" 1 "terms.white" "$bin/tools/umbra-albedo" --views "$sc/sources.sun60.jsonl" \
  $views --mesh "$sc/mesh.obj" --sun "$sc/sun60.sun.json" --light "$scratch/light-no-white.json" --out-dir "$scratch/refused-albedo"
[ ! -e "$scratch/refused-albedo" ] || fail "a refused albedo left its folder"
expect_error "a sun 1 degree up" 1 "grazing sun" "$bin/tools/umbra-fit-light" --views "$sc/sources.sun60.jsonl" $views --mesh "$sc/mesh.obj" \
  --toward-sun 0.9998 0 0.01745 -o "$scratch/grazing.json"
expect_error "a sun below the horizon" 1 "below the horizon" "$bin/tools/umbra-albedo" --views "$sc/sources.sun60.jsonl" $views \
  --mesh "$sc/mesh.obj" --toward-sun 0.3 0.3 -0.9055 --light "$light/bounces4/sun60/light.json" --out-dir "$scratch/below"
[ ! -e "$scratch/below" ] || fail "a refused albedo left its folder"
# A sun 2 degrees up with the bounces: every albedo finite (black and saturated pixels are in the images too).
"$bin/tools/umbra-albedo" --views "$sc/sources.sun60.jsonl" $views --mesh "$sc/mesh.obj" --toward-sun 0.9994 0 0.0349 \
  --light "$light/bounces4/sun60/light.json" --out-dir "$scratch/low" -q > /dev/null || fail "albedo under a sun 2 degrees up"
for v in src-ne src-top; do
  oiiotool --stats "$scratch/low/$v.albedo.tif" | grep -q "InfCount: 0 0 0" || fail "$v: infinite albedo under a sun 2 degrees up"
done
# Several views scored in one run need one image and one reference each.
expect_error "two views, one image" 2 "one for each --view" "$bin/tools/umbra-eval-light" --views "$sc/sources.sun60.jsonl" \
  --mesh "$sc/mesh.obj" --sun "$sc/sun60.sun.json" --view src-ne --view src-top --image "$scratch/low/src-ne.albedo.tif" \
  --reference "$src/tests/data/light-reference/src-ne.albedo.exr" --reference "$src/tests/data/light-reference/src-top.albedo.exr"
echo "light reference: passed"
