#!/usr/bin/env bash
# What VK_LAYER_IMPASTO_paint costs an application: vkcube's frames per second under Xvfb, without the
# layer and with it in each style, at two window sizes (one run each, side by side; the lavapipe CPU
# driver paints on the same cores vkcube renders on). Usage: bench/vulkan_layer.sh [BUILD_DIR] [FRAMES]
set -euo pipefail
build=$(cd "${1:-build/release}" && pwd)
frames=${2:-40}
work=$(mktemp -d)
trap 'kill "$xvfb" 2>/dev/null || true; rm -rf "$work"' EXIT
export XDG_RUNTIME_DIR=$work/run
mkdir -m 700 "$XDG_RUNTIME_DIR"
export XDG_DATA_DIRS=$build/layer/share:${XDG_DATA_DIRS:-/usr/local/share:/usr/share}
display=
for n in $(seq 121 150); do [ -e "/tmp/.X11-unix/X$n" ] || [ -e "/tmp/.X$n-lock" ] || { display=$n; break; }; done
Xvfb ":$display" -screen 0 1280x1024x24 >/dev/null 2>&1 &
xvfb=$!
export DISPLAY=:$display
for _ in $(seq 150); do xdpyinfo >/dev/null 2>&1 && break; sleep 0.2; done
fps() {  # fps SIZE FRAMES [env...]
    local size=$1 n=$2
    shift 2
    local start end
    start=$(date +%s.%N)
    # (the fps include the layer's start: the PostProcess is made when the swapchain is)
    env "$@" vkcube --c "$n" --width "$size" --height "$size" >"$work/cube.log" 2>&1
    end=$(date +%s.%N)
    awk -v n="$n" -v a="$start" -v b="$end" 'BEGIN { printf "%.1f", n / (b - a) }'
}
printf '%-9s %12s %12s %14s\n' size unpainted curly impressionist
for size in 256 500; do
    printf 'style = curly\n' >"$work/curly.conf"
    printf 'style = impressionist\n' >"$work/impressionist.conf"
    off=$(fps "$size" $((frames * 5)) DISABLE_IMPASTO=1)
    curly=$(fps "$size" "$frames" ENABLE_IMPASTO=1 IMPASTO_LAYER_STATS=1 IMPASTO_CONFIG_FILE="$work/curly.conf")
    curlyHook=$(grep -o "the present hook took .*" "$work/cube.log" || true)
    imp=$(fps "$size" "$frames" ENABLE_IMPASTO=1 IMPASTO_LAYER_STATS=1 IMPASTO_CONFIG_FILE="$work/impressionist.conf")
    impHook=$(grep -o "the present hook took .*" "$work/cube.log" || true)
    printf '%-9s %12s %12s %14s\n' "${size}x$size" "$off fps" "$curly fps" "$imp fps"
    echo "  curly: $curlyHook"
    echo "  impressionist: $impHook"
done
