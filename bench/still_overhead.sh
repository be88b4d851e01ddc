#!/usr/bin/env bash
# What a still costs outside its stages: the wall time of `impasto paint` from process start to exit
# minus the --timings total (loading, the device, the brushes, pipelines, reading and writing the
# files). Best and median of RUNS; with a second build folder the two alternate run by run, so that
# they share the machine's state.
#   bench/still_overhead.sh [BUILD_DIR] [SIZE] [RUNS] [OTHER_BUILD_DIR]   e.g. bench/still_overhead.sh build/release 1024x768 5
set -euo pipefail
build=${1:-build/release}
size=${2:-1024x768}
runs=${3:-5}
other=${4:-}
photo=/usr/share/doc/opencv-doc/examples/data/fruits.jpg
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
builds=("$build")
[ -n "$other" ] && builds+=("$other")
for i in $(seq 1 "$runs"); do
  for b in "${!builds[@]}"; do
    start=$(date +%s%N)
    "${builds[$b]}/impasto" paint "$photo" "$out/still_$b.png" --size "$size" --quiet --timings "$out/t.json"
    end=$(date +%s%N)
    python3 -c 'import json,sys; print(sys.argv[1], (int(sys.argv[3]) - int(sys.argv[2])) / 1e6 - json.load(open(sys.argv[4]))["frames"][0]["total_ms"])' \
      "$b" "$start" "$end" "$out/t.json" >>"$out/overhead.txt"
  done
done
python3 - "$out/overhead.txt" "${builds[@]}" <<'PY'
import statistics, sys
rows = [line.split() for line in open(sys.argv[1])]
for b, name in enumerate(sys.argv[2:]):
    ms = [float(v) for k, v in rows if int(k) == b]
    print(f"{name}: outside the stages, best {min(ms):.0f} ms, median {statistics.median(ms):.0f} ms over {len(ms)} runs")
PY
