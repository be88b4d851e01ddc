#!/usr/bin/env bash
# What the farm gains on this machine: one clip (a known walk over fruits.jpg) painted by one
# `impasto paint` and by `impasto farm --scheduler local` in each number of chunks, all at once. Prints
# the wall time and speed-up of each, the join's time alone (run again from the same chunks), and the
# seconds each chunk's task took (from its log): a cluster with a node per chunk takes the slowest chunk
# plus the film's read for its cuts and the join.
#   bench/farm_speedup.sh [BUILD_DIR] [SIZE] [FRAMES] [CHUNK COUNTS]
#   e.g. bench/farm_speedup.sh build/release 640x480 96 "1 2 4"
set -euo pipefail
build=${1:-build/release}
size=${2:-640x480}
frames=${3:-96}
counts=${4:-1 2 4}
tool="$build/tests/impasto_known_motion_clip"
[[ -x "$tool" ]] || { echo "farm_speedup: $tool is missing: build the tests first (cmake --build --preset release)" >&2; exit 1; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$tool" /usr/share/doc/opencv-doc/examples/data/fruits.jpg "$size" "$frames" walk "$out/in_%05d.png"
now() { date +%s.%N; }
mkdir -p "$out/one"
t0=$(now)
"$build/impasto" paint "$out/in_%05d.png" "$out/one/f_%05d.png" --quiet
one=$(echo "$(now) - $t0" | bc)
printf '%-22s %8s %8s %7s  %s\n' run "wall s" speed-up "join s" "per chunk s"
printf '%-22s %8.1f %8.2f\n' "paint, one process" "$one" 1
for n in $counts; do
  mkdir -p "$out/c$n"
  t0=$(now)
  "$build/impasto" farm "$out/in_%05d.png" "$out/c$n/f_%05d.png" --chunks "$n" --scheduler local --quiet --work "$out/w$n"
  wall=$(echo "$(now) - $t0" | bc)
  chunks=$(sed -n 's/.* painted in \([0-9]*\) s$/\1/p' "$out/w$n"/logs/paint_local_*.log | tr '\n' ' ')
  # The join alone again, from the same chunks: the serial part a cluster does not shorten.
  patterns=()
  for c in "$out/w$n"/chunk_*; do patterns+=("$c/f_%06d.png"); done
  mkdir -p "$out/j$n"
  t0=$(now)
  "$build/impasto" join "$out/j$n/f_%05d.png" "${patterns[@]}" --input "$out/in_%05d.png" --quiet
  join=$(echo "$(now) - $t0" | bc)
  printf '%-22s %8.1f %8.2f %7.1f  %s\n' "farm, $n chunks" "$wall" "$(echo "$one / $wall" | bc -l)" "$join" "$chunks"
done
