#!/usr/bin/env bash
# What painting a still at its depth costs next to painting it at 8 bits: the same photo (fruits.jpg)
# written as an 8-bit and a 16-bit PNG by oiiotool, each painted RUNS times per style, alternating
# (8, 16, 8, 16 ...) so that a slow spell of the machine hits both; medians per stage.
#   bench/colour_depth.sh [BUILD_DIR] [SIZE] [RUNS]      e.g. bench/colour_depth.sh build/release 1024x768 5
set -euo pipefail
build=${1:-build/release}
size=${2:-1024x768}
runs=${3:-5}
data=/usr/share/doc/opencv-doc/examples/data
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
oiiotool "$data/fruits.jpg" --resize "$size" -d uint8 -o "$out/in8.png"
oiiotool "$data/fruits.jpg" --resize "$size" -d uint16 -o "$out/in16.png"
for style in curly impressionist; do
  for i in $(seq 1 "$runs"); do
    for depth in 8 16; do
      "$build/impasto" paint "$out/in$depth.png" "$out/out.png" --style "$style" --quiet \
        --timings "$out/${style}_${depth}_$i.json"
    done
  done
done
python3 - "$out" "$runs" <<'PY'
import json, statistics, sys
out, runs = sys.argv[1], int(sys.argv[2])
stages = ["tensor_field", "tracing", "colour", "painting", "readback", "total"]
print("style          bits" + "".join(f"{s:>14}" for s in stages))
for style in ["curly", "impressionist"]:
    for depth in [8, 16]:
        frames = [json.load(open(f"{out}/{style}_{depth}_{i}.json"))["frames"][0] for i in range(1, runs + 1)]
        med = {s: statistics.median(f["total_ms"] if s == "total" else f["stages_ms"].get(s, 0.0) for f in frames)
               for s in stages}
        print(f"{style:<15}{depth:>4}" + "".join(f"{med[s]:>14.1f}" for s in stages))
last = json.load(open(f"{out}/curly_16_{runs}.json"))
print(f"device: {last['device']}; size {last['width']}x{last['height']}; median of {runs} runs")
PY
