#!/usr/bin/env bash
# The impressionist style's bookkeeping alone (moving the centres by the flow, the Delaunay mesh, adding
# and deleting strokes: the bench's "triangulation" stage) over a clip, with no driver: per-frame and
# median milliseconds, or, with --callgrind, the instructions of that stage alone (one thread,
# repeatable), which judge a change where wall time on a shared machine cannot.
#   bench/impressionist_mesh.sh [BUILD_DIR] [SIZE] [FRAMES] [--callgrind]
#   e.g. bench/impressionist_mesh.sh build/release 1024x768 6 --callgrind
set -euo pipefail
source "$(dirname "$0")/raw_clip.sh"
raw_clip impressionist_mesh impasto_impressionist_mesh 8 "$@"
if [[ "$mode" == --callgrind ]]; then
  IMPASTO_CPU_THREADS=1 OPENCV_FOR_THREADS_NUM=1 valgrind --tool=callgrind --instr-atstart=no \
    --callgrind-out-file="$out/callgrind.out" "$tool" "$out/frames.rgb" "$w" "$h" "$frames" 2>&1 | grep -E "refs|median"
  callgrind_annotate --inclusive=yes "$out/callgrind.out" 2>/dev/null |
    grep -E "impasto::(ImpressionistStrokeSet::moveAddDelete|refineMesh|DelaunayMesh::insert|removalCost)\(" |
    sed -E 's/^ *([0-9,]+) \( *([0-9.]+%)\) +[^:]*:impasto::([A-Za-z:]+)\(.*/\1 \2 \3/' | tr -d , |
    sort -u -k3,3 | sort -k1,1 -rn | awk '{printf "%15s Ir %7s  %s\n", $1, $2, $3}'
  echo "(instructions of frames 1 on, the bookkeeping alone, one thread; inclusive)"
else
  "$tool" "$out/frames.rgb" "$w" "$h" "$frames"
fi
