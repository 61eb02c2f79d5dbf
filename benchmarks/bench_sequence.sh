#!/usr/bin/env bash
# Frames per second of a camera-path movie rendered in one process (umbra-render --sequence: mesh, BVH, sources
# and their normalisation made once) against one process per frame (each loading everything again), on the same
# views and frames. Prints one JSON line. Timings, not a test: run it on the machine you want numbers for.
#   benchmarks/bench_sequence.sh BIN VIEWS MESH OUT "KEYS" [FRAMES [SINGLE [SIZE [FOCAL [UP]]]]]
# SINGLE: how many of the frames the one-process-per-frame side renders (its time per frame is what counts).
set -euo pipefail
bin=$1; views=$2; mesh=$3; out=$4; keys=$5; frames=${6:-60}; single=${7:-5}; size=${8:-1000}; focal=${9:-900}; up=${10:-0 0 1}
rm -rf "$out"; mkdir -p "$out"
# shellcheck disable=SC2086  # KEYS and UP are lists of words
"$bin/tools/umbra-plan" path $keys --frames "$frames" --up $up --width "$size" --height "$size" --focal "$focal" \
  --name frame -o "$out/path.jsonl" 2> /dev/null
now() { date +%s.%N; }
t0=$(now)
"$bin/tools/umbra-render" --views "$views" --mesh "$mesh" --new "$out/path.jsonl" --sequence --out-dir "$out/sequence" -q \
  > "$out/sequence.jsonl"
t1=$(now)
for ((i = 0; i < single; i++)); do
  name=$(printf 'frame-%04d' $((i * frames / single)))
  "$bin/tools/umbra-render" --views "$views" --mesh "$mesh" --new "$out/path.jsonl" --new-view "$name" \
    -o "$out/single-$name.png" -q > /dev/null
  cmp -s "$out/single-$name.png" "$out/sequence/$name.png" || { echo "bench_sequence: $name differs between the two" >&2; exit 1; }
done
t2=$(now)
tail -1 "$out/sequence.jsonl" | jq -c --argjson seq "$(awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }')" \
  --argjson per "$(awk -v a="$t1" -v b="$t2" -v n="$single" 'BEGIN { print (b - a) / n }')" \
  --argjson frames "$frames" --arg size "${size}x${size}" \
  '{size: $size, frames: $frames, sequence_seconds: $seq, sequence_fps: ($frames / $seq),
    sequence_render_fps: .sequence.frames_per_second, setup_seconds: .sequence.setup_seconds,
    process_per_frame_seconds: $per, process_per_frame_fps: (1 / $per), speedup: (($per * $frames) / $seq)}'
