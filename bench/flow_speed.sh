#!/usr/bin/env bash
# The core's own Lucas-Kanade and dense flows (src/track/) against OpenCV's opencv_video, which the core
# does not link: the curly tracker's forward-backward KLT (window 21, 3 levels) of up to 500 corners
# and each dense flow preset, on a photo moved by a small affine map. Wall-time medians of runs that
# alternate ours and OpenCV's; with --callgrind, each side's instruction count instead (one run, less a
# run that does neither: loading and corner detection).
#   bench/flow_speed.sh [BUILD_DIR] [SIZE] [RUNS] [PHOTO] [--callgrind]   (PHOTO: a name in opencv-doc's data folder, or a path)
#   e.g. bench/flow_speed.sh build/release 1024x768 15 baboon.jpg --callgrind
set -euo pipefail
build=${1:-build/release}
size=${2:-1024x768}
runs=${3:-15}
photo=${4:-baboon.jpg}
tool="$build/tests/impasto_flow_speed"
[[ -x "$tool" ]] || { echo "flow_speed: $tool is missing: build the tests first (cmake --build --preset release)" >&2; exit 1; }
if [[ "${5:-}" != --callgrind ]]; then
  exec "$tool" "$size" "$runs" "$photo"
fi
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
count() {
  IMPASTO_FLOW_SPEED_ONLY="$1" valgrind --tool=callgrind --callgrind-out-file="$out/cg" "$tool" "$size" 1 "$photo" \
    2>&1 | sed -n 's/.*Collected : \([0-9]*\).*/\1/p'
}
base=$(count none)
printf '%-14s %14s %14s %6s   (%s, instructions less %s for loading)\n' stage ours OpenCV ratio "$size" "$base"
for stage in klt dis-ultrafast dis-fast dis-medium farneback; do
  ours=$(( $(count "$stage:ours") - base ))
  theirs=$(( $(count "$stage:opencv") - base ))
  printf '%-14s %14d %14d %6s\n' "$stage" "$ours" "$theirs" "$(python3 -c "print(f'{$ours / $theirs:.2f}')")"
done
