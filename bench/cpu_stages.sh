#!/usr/bin/env bash
# The curly style's CPU stages alone (tracking, warping, tracing with the quads) over a clip, with the
# tensor field from the CPU reference so that no driver runs: per-frame and median milliseconds, or,
# with --callgrind, instruction counts (single-threaded, repeatable to a few in a million), which judge
# a change where wall time on a shared machine cannot.
#   bench/cpu_stages.sh [BUILD_DIR] [SIZE] [FRAMES] [--callgrind]
#   e.g. bench/cpu_stages.sh build/release 1024x768 12 --callgrind
set -euo pipefail
source "$(dirname "$0")/raw_clip.sh"
raw_clip cpu_stages impasto_cpu_stages 12 "$@"
if [[ "$mode" == --callgrind ]]; then
  IMPASTO_CPU_THREADS=1 OPENCV_FOR_THREADS_NUM=1 valgrind --tool=callgrind --instr-atstart=no \
    --callgrind-out-file="$out/callgrind.out" "$tool" "$out/frames.rgb" "$w" "$h" "$frames" 2>&1 | grep -E "refs|median"
  callgrind_annotate --inclusive=yes "$out/callgrind.out" 2>/dev/null |
    grep -E "impasto::(FeatureTracker::track|SceneCutDetector::histogram|warpAnchors|CurlyStrokeSet::advance|makeReference|buildQuads|CurlyStrokeSet::drawable)\(" |
    sed -E 's/^ *([0-9,]+) \( *([0-9.]+%)\) +[^:]*:impasto::([A-Za-z:]+)\(.*/\1 \2 \3/' | tr -d , |
    sort -u -k3,3 | sort -k1,1 -rn | awk '{printf "%15s Ir %7s  %s\n", $1, $2, $3}'
  echo "(instructions from frame 1 on, one thread; inclusive, so makeReference is within CurlyStrokeSet::advance)"
else
  "$tool" "$out/frames.rgb" "$w" "$h" "$frames"
fi
