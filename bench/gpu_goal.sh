#!/usr/bin/env bash
# The real-GPU speed goal in one command: the curly style at 1920x1080 on vtest.avi, its GPU stages
# (per frame the sum of every timestamped pass: upload, tensor field, painting, readbacks) against
# 120 frames a second. Prints the device, the median and min-max, the frame rate and the verdict;
# exits 0 whenever it measured (goal met or not) and non-zero when the bench itself failed.
#   bench/gpu_goal.sh [BUILD_DIR] [OUT_DIR] [DEVICE] [FRAMES]
#   e.g. bench/gpu_goal.sh build/release gpu-goal 0        (DEVICE: index or part of its name)
# On a CPU driver (lavapipe) the figure is printed for reference only: the passes run on the CPU's
# own cores there, and the goal is about a real GPU.
set -euo pipefail
build=${1:-build/release}
out=${2:-gpu-goal}
device=${3:-}
frames=${4:-30}
[[ -x "$build/impasto" ]] || { echo "gpu_goal: $build/impasto is missing: build first (cmake --build --preset release)" >&2; exit 1; }
[[ "$frames" =~ ^[1-9][0-9]*$ ]] || { echo "gpu_goal: FRAMES must be a positive whole number, not '$frames'" >&2; exit 2; }
mkdir -p "$out"
device_args=()
[[ -n "$device" ]] && device_args=(--device "$device")
"$build/impasto" bench /usr/share/doc/opencv-doc/examples/data/vtest.avi --style curly --size 1920x1080 \
  --frames "$frames" --warmup 5 --peers off --quiet --json "$out/gpu_goal.json" "${device_args[@]}" > "$out/table.txt"
python3 - "$out/gpu_goal.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
run = j["runs"][0]
gpu = run["gpu_stages_ms"]
fps = run["gpu_stages_fps"]
print(f"device: {j['device']} ({j['device_type']}; {j['driver']})")
print(f"curly 1920x1080, {len(run['frames'])} frames: GPU stages {gpu['median']:.2f} ms median "
      f"({gpu['min']:.2f}-{gpu['max']:.2f}) = {fps:.1f} fps; whole frame {run['summary']['median_ms']['total']:.1f} ms")
verdict = "met" if fps >= 120 else "not met"
if j["device_type"] == "cpu":
    print(f"goal (>= 120 fps on a real GPU): not judged, a CPU driver ({verdict} here, for reference)")
else:
    print(f"goal (>= 120 fps on a real GPU): {verdict}")
PY
