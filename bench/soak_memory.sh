#!/usr/bin/env bash
# Resident memory of a long curly video paint: samples VmRSS of `impasto paint` every half second and
# prints the growth after warm-up (the first 20% of the run).
#   bench/soak_memory.sh [BUILD_DIR] [FRAMES] [SIZE]        e.g. bench/soak_memory.sh build/release 300 320x240
set -euo pipefail
build=${1:-build/release}
frames=${2:-300}
size=${3:-320x240}
clip=/usr/share/doc/opencv-doc/examples/data/vtest.avi   # 795 frames, walking people
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$build/impasto" paint "$clip" "$out/soak.mp4" --frames "$frames" --size "$size" --quiet &
pid=$!
samples=()
while kill -0 "$pid" 2>/dev/null; do
  rss=$(awk '/VmRSS/ {print $2}' "/proc/$pid/status" 2>/dev/null || true)
  [ -n "$rss" ] && samples+=("$rss")
  sleep 0.5
done
wait "$pid"
n=${#samples[@]}
[ "$n" -ge 10 ] || { echo "too few samples ($n)"; exit 1; }
warm=${samples[$((n / 5))]}
peak=$(printf '%s\n' "${samples[@]:$((n / 5))}" | sort -n | tail -1)
last=${samples[$((n - 1))]}
echo "frames $frames at $size: RSS after warm-up ${warm} KiB, peak after warm-up ${peak} KiB, last ${last} KiB"
awk -v w="$warm" -v p="$peak" 'BEGIN { printf "growth after warm-up: %.1f%%\n", 100 * (p - w) / w }'
