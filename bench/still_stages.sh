#!/usr/bin/env bash
# Per-stage milliseconds of the curly still pipeline on real photos (opencv-doc), at one size.
# Each photo is painted RUNS times in one process-per-run loop; the table shows medians per stage,
# plus strokes and quads per layer from the last run.
#   bench/still_stages.sh [BUILD_DIR] [SIZE] [RUNS]      e.g. bench/still_stages.sh build/release 1024x768 5
set -euo pipefail
build=${1:-build/release}
size=${2:-1024x768}
runs=${3:-5}
data=/usr/share/doc/opencv-doc/examples/data
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for photo in fruits baboon building; do
  for i in $(seq 1 "$runs"); do
    "$build/impasto" paint "$data/$photo.jpg" "$out/$photo.png" --size "$size" --quiet --timings "$out/${photo}_$i.json"
  done
done
python3 - "$out" "$runs" <<'PY'
import json, statistics, sys, glob, os
out, runs = sys.argv[1], int(sys.argv[2])
stages = ["tensor_field", "tracing", "painting", "readback", "total"]
print("photo     " + "".join(f"{s:>14}" for s in stages) + "   strokes/layer        quads/layer")
for photo in ["fruits", "baboon", "building"]:
    frames = [json.load(open(f"{out}/{photo}_{i}.json")) for i in range(1, runs + 1)]
    med = {s: statistics.median(f["frames"][0]["stages_ms"].get(s, f["frames"][0]["total_ms"]) if s != "total"
                                else f["frames"][0]["total_ms"] for f in frames) for s in stages}
    last = frames[-1]["frames"][0]
    print(f"{photo:<10}" + "".join(f"{med[s]:>14.1f}" for s in stages) +
          f"   {last.get('strokes_per_layer')}   {last.get('quads_per_layer')}")
print(f"device: {frames[-1]['device']}; size {frames[-1]['width']}x{frames[-1]['height']}; median of {runs} runs")
PY
