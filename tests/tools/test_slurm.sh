#!/usr/bin/env bash
# pipelines/dataset.mk under SLURM, as on a cluster: a one-node slurmctld + slurmd started here (munge key made
# here), a small dataset of the sample scene rendered with SLURM=1 (each image through srun), every output
# checked, every job accounted for, the daemons stopped. Skipped with a message where slurm-wlm is absent.
set -euo pipefail
bin=$1; out=$2; src=$3
fail() { echo "FAILED: $*" >&2; exit 1; }
source "$src/tests/tools/slurm_cluster.sh"
rm -rf "$out"; mkdir -p "$out"
trap slurm_stop EXIT
rc=0; slurm_start "$out/cluster" || rc=$?
[ $rc -eq 77 ] && exit 0  # the message says SKIPPED and why
[ $rc -eq 0 ] || fail "the local SLURM cluster did not start"

"$bin/samples/umbra-make-sample" "$out/scene" > /dev/null
"$bin/tools/umbra-import-colmap" "$out/scene/sparse" --images "$out/scene/images" -o "$out/views.jsonl" 2> /dev/null
"$bin/tools/umbra-import-mesh" "$out/scene/mesh.obj" -o "$out/mesh.ply" 2> /dev/null
"$bin/tools/umbra-plan" survey --area -10 -10 10 10 --flying-height 20 --forward-overlap 0.3 --side-overlap 0.3 \
  --width 320 --height 240 --focal 300 --name survey -o "$out/survey.jsonl" 2> /dev/null
jq -n --arg o "$out" '{scene: {views: "\($o)/views.jsonl", mesh: "\($o)/mesh.ply"}, new_views: "\($o)/survey.jsonl",
  suns: [{name: "own", own_light: true}], sensors: [{name: "clean"}, {name: "noisy", noise_sigma: 0.02, noise_seed: 3}],
  truth: "depth,mask"}' > "$out/settings.json"
make -s -C "$src" -f pipelines/dataset.mk BIN="$bin" SETTINGS="$out/settings.json" OUT="$out/dataset" SLURM=1 -j2 \
  > "$out/dataset.log" 2>&1 || { cat "$out/dataset.log"; tail -20 "$out/cluster/slurmctld.log"; fail "the dataset under SLURM"; }
[ "$(wc -l < "$out/dataset/index.jsonl")" -eq 4 ] || fail "4 images in the index: $(cat "$out/dataset/index.jsonl")"
for f in "$out"/dataset/renders/*/own/*/image.png; do
  [ -s "$f" ] && [ -s "${f%.png}.depth.tif" ] && [ -s "${f%.png}.mask.png" ] || fail "missing outputs beside $f"
done
[ "$(find "$out/dataset/renders" -name '*.partial' | wc -l)" -eq 0 ] || fail "partial renders left"
while IFS= read -r f; do [ -s "$f" ] || fail "the index names a file that is not there: $f"; done \
  < <(jq -r '.outputs | .. | strings' "$out/dataset/index.jsonl")
# Every render ran as its own SLURM job, and each completed.
jobs=$(scontrol show jobs -o)
[ "$(grep -c 'JobName=umbra-render' <<< "$jobs")" -eq 4 ] || fail "expected 4 SLURM jobs: $jobs"
[ "$(grep 'JobName=umbra-render' <<< "$jobs" | grep -c 'JobState=COMPLETED')" -eq 4 ] || fail "jobs not completed: $jobs"
# The same image rendered without the scheduler is the same image.
"$bin/tools/umbra-render" --views "$out/views.jsonl" --mesh "$out/mesh.ply" --new "$out/dataset/parts/view-survey-L01-0001.jsonl" \
  --noise-sigma 0.02 --noise-gain 0 --noise-seed 3 -o "$out/local.png" -q > /dev/null
cmp -s "$out/local.png" "$out/dataset/renders/survey-L01-0001/own/noisy/image.png" || fail "the SLURM render differs from a local one"
echo "slurm dataset passed: 4 images through $(grep -c 'JobName=umbra-render' <<< "$jobs") jobs"
