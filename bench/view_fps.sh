#!/usr/bin/env bash
# The frames per second of `impasto view` playing a clip, in each style, under an Xvfb of its own, and
# beside it the rate of the painting alone, from `impasto paint`'s summary of the same frames (its mean
# milliseconds per frame, without the start or the writing): what the window, the panel, the composing
# and the present add. One run each, on the same cores the lavapipe driver paints on.
# Usage: bench/view_fps.sh [BUILD_DIR] [CLIP] [WxH] [FRAMES]
set -euo pipefail
build=$(cd "${1:-build/release}" && pwd)
clip=${2:-/usr/share/doc/opencv-doc/examples/data/vtest.avi}
size=${3:-640x480}
frames=${4:-60}
work=$(mktemp -d)
xvfb=
trap '[ -n "$xvfb" ] && kill "$xvfb" 2>/dev/null; rm -rf "$work"' EXIT
export XDG_RUNTIME_DIR=$work/run
mkdir -m 700 "$XDG_RUNTIME_DIR"
Xvfb -displayfd 3 -screen 0 1920x1080x24 -nolisten tcp 3>"$work/display" >/dev/null 2>&1 &
xvfb=$!
for _ in $(seq 150); do [ -s "$work/display" ] && break; sleep 0.2; done
export DISPLAY=:$(head -1 "$work/display")
for style in curly impressionist; do
    # The view's figure runs from its first painted frame to its last.
    view=$("$build/impasto" view "$clip" --size "$size" --style "$style" --frames "$frames" --fps 2>&1 |
           sed -n 's/.* \([0-9.]*\) frames per second.*/\1/p')
    ms=$("$build/impasto" paint "$clip" "$work/p_%05d.png" --size "$size" --style "$style" --frames "$frames" 2>&1 |
         sed -n 's/.*, \([0-9.]*\) ms per frame on .*/\1/p')
    paint=$(awk -v ms="$ms" 'BEGIN { printf "%.2f", 1000 / ms }')
    printf '%-14s %s frames at %s: view %s fps; the painting alone %s fps (%s ms per frame)\n' "$style" "$frames" \
        "$size" "$view" "$paint" "$ms"
    rm -f "$work"/p_*.png
done
