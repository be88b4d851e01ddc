#!/usr/bin/env bash
# Resident memory of a long video paint: samples VmRSS of `impasto paint` every half second and prints
# the growth after warm-up (the first 20% of the run). The clip is vtest.avi (795 frames of walking
# people) looped by ffmpeg to as many frames as asked, so a 1000-frame soak wraps around once.
#   bench/soak_memory.sh [BUILD_DIR] [FRAMES] [SIZE] [STYLE]   e.g. bench/soak_memory.sh build/release 1000 320x240 curly
set -euo pipefail
build=${1:-build/release}
frames=${2:-1000}
size=${3:-320x240}
style=${4:-curly}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
ffmpeg -v error -stream_loop -1 -i /usr/share/doc/opencv-doc/examples/data/vtest.avi -frames:v "$frames" \
  -vf "scale=${size/x/:}" -c:v libx264 -preset ultrafast -crf 18 "$out/loop.mp4"
"$build/impasto" paint "$out/loop.mp4" "$out/soak.mp4" --style "$style" --frames "$frames" --quiet &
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
echo "$style, frames $frames at $size: RSS after warm-up ${warm} KiB, peak after warm-up ${peak} KiB, last ${last} KiB"
awk -v w="$warm" -v p="$peak" 'BEGIN { printf "growth after warm-up: %.1f%%\n", 100 * (p - w) / w }'
