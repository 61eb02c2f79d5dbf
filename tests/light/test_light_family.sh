#!/usr/bin/env bash
# The light model on a scene of the family it was never tuned on (pipelines/light-family.mk's held-out scene 1001,
# tests/data/light-family/1001, Cycles with its default pixel filter): the generator draws the same scene the
# reference was rendered from, and with the tools' defaults the fit under the mid sun relights the three new views
# (nadir, 10-13 degrees high, 25-65 degrees; half the nine sources' resolution) under every sun. Bounds below what
# is measured (35.7 dB sunlit, 33.9 dB was in shade, linear against a white sunlit surface; albedo MAE 0.0021 /
# 0.0115), so that a regression fails; the issue's goals are 32 and 30 dB on every pair.
set -euo pipefail
bin=$1; scratch=$2; src=$3
fail() { echo "FAILED: $*" >&2; exit 1; }
rm -rf "$scratch"; mkdir -p "$scratch"
# One seed, one scene: twice the same files, a scene unlike another seed's.
"$bin/samples/umbra-make-light-scene" "$scratch/a" --family 1001 --renders /renders > /dev/null
"$bin/samples/umbra-make-light-scene" "$scratch/b" --family 1001 --renders /renders > /dev/null
"$bin/samples/umbra-make-light-scene" "$scratch/c" --family 2001 > /dev/null
for f in mesh.obj scene.json novel.jsonl sources.sun-low.jsonl; do cmp -s "$scratch/a/$f" "$scratch/b/$f" || fail "--family 1001 twice: $f differs"; done
cmp -s "$scratch/a/scene.json" "$scratch/c/scene.json" && fail "--family 1001 and 2001 wrote the same scene"
jq -e '(.objects | length) >= 5 and (.suns | map(.elevation_deg) | min >= 5 and max <= 70) and .pixel_filter.type == "BLACKMAN_HARRIS"
       and ([.cameras[] | select(.role == "novel")] | length) == 3 and ([.cameras[] | select(.role == "source")] | length) == 9
       and ([.cameras[] | select(.role == "novel") | .width] | unique) == [160]' "$scratch/a/scene.json" > /dev/null \
  || fail "family scene 1001: $(jq -c '[(.objects | length), [.suns[].elevation_deg], .pixel_filter]' "$scratch/a/scene.json")"
make -s -C "$src" -f pipelines/light-reference.mk BIN="$bin" FAMILY=1001 OUT="$scratch/run" MODELS=bounces4 \
  "$scratch/run/bounces4/sun-mid/albedo.jsonl" "$scratch/run/bounces4/sun-mid/relight.jsonl" > "$scratch/make.log" 2>&1 \
  || { tail -20 "$scratch/make.log"; fail "the light reference pipeline on family scene 1001"; }
worst() { jq -s "map($1 | select(.pixels >= 200) | $2) | $3" "$4"; }
relight=$scratch/run/bounces4/sun-mid/relight.jsonl albedo=$scratch/run/bounces4/sun-mid/albedo.jsonl
sunlit=$(worst .sunlit .psnr_db min "$relight"); was_shade=$(worst .sunlit_was_shade .psnr_db min "$relight")
albedo_sun=$(worst .sunlit .mae max "$albedo"); albedo_shade=$(worst .shade .mae max "$albedo")
echo "family 1001, from the mid sun: relit sunlit >= $sunlit dB, was in shade >= $was_shade dB; albedo MAE sunlit <= $albedo_sun, shade <= $albedo_shade"
awk -v v="$sunlit" 'BEGIN { exit !(v >= 35) }' || fail "relit sunlit: worst $sunlit dB < 35"
awk -v v="$was_shade" 'BEGIN { exit !(v >= 33) }' || fail "relit surfaces that were in shade: worst $was_shade dB < 33"
awk -v s="$albedo_sun" -v d="$albedo_shade" 'BEGIN { exit !(s <= 0.02 && d <= 0.02) }' || fail "pseudo-albedo MAE: $albedo_sun, $albedo_shade > 0.02"
[ "$(jq -s 'length' "$relight")" -eq 9 ] || fail "expected 9 relit pairs (3 views x 3 suns)"
echo "light family: passed"
