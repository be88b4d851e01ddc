#!/usr/bin/env bash
# Resident memory of a long video paint: samples VmRSS of `impasto paint` every half second and prints
# the growth after warm-up (the first 20% of the run) and the peak. The clip is vtest.avi (795 frames of walking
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
# Growth: the median of the last tenth of the samples against the median of the tenth right after warm-up
# (a leak shows as a rising trend); the peak is reported apart, since one frame's transient buffers (a
# triangulation, a scene cut's fresh painting) are not growth.
printf '%s\n' "${samples[@]}" | python3 -c "
import statistics, sys
s = [int(x) for x in sys.stdin.read().split()]
n = len(s)
warm = statistics.median(s[n // 5 : n * 3 // 10])
last = statistics.median(s[n * 9 // 10 :])
peak = max(s[n // 5 :])
print(f'$style, $frames frames at $size: RSS after warm-up {warm:.0f} KiB, at the end {last:.0f} KiB, peak {peak} KiB')
print(f'growth after warm-up: {100 * (last - warm) / warm:.1f}% (peak {100 * (peak - warm) / warm:+.1f}%)')
"
