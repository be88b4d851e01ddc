#!/usr/bin/env bash
# VK_LAYER_IMPASTO_paint in a program no one here wrote: vkcube on lavapipe under an Xvfb this test
# starts and stops by its process id, the layer installed into a fresh prefix and enabled the way a
# user enables it (ENABLE_IMPASTO=1), validation and synchronization validation enabled through the
# loader. vulkaninfo lists the layer and exits 0, vkcube exits 0; the window is painted (strokes on
# vkcube's flat background, the composition and colours kept), the toggle key turns it off (vkcube's
# own picture) and on again, in either latency; a still scene (impasto_still_presenter) painted
# through the layer stays still; a bad settings file is one line and vkcube runs unpainted.
# Usage: vulkan_layer_test.sh BUILD_DIR CMAKE
set -euo pipefail
build=$(cd "$1" && pwd)
cmake=${2:-cmake}
# shellcheck source=plugin_checks.sh
source "$(dirname "$0")/plugin_checks.sh"  # fail, psnr
work=$build/vulkan_layer_test
prefix=$work/prefix
rm -rf "$work" && mkdir -p "$work"
"$cmake" --install "$build" --prefix "$prefix" >"$work/install.log" || { cat "$work/install.log"; fail "cmake --install"; }
manifest=$prefix/share/vulkan/implicit_layer.d/VkLayer_IMPASTO_paint.json
[ -f "$manifest" ] && [ -f "$prefix/lib/libVkLayer_impasto.so" ] || fail "the layer is not installed"

photos=/usr/share/doc/opencv-doc/examples/data
export XDG_RUNTIME_DIR=$work/run
mkdir -m 700 "$XDG_RUNTIME_DIR"
export XDG_DATA_DIRS=$prefix/share:${XDG_DATA_DIRS:-/usr/local/share:/usr/share}
export ENABLE_IMPASTO=1
export VK_INSTANCE_LAYERS=VK_LAYER_KHRONOS_validation
export VK_LAYER_ENABLES=VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT
unset IMPASTO_VALIDATION  # the loader enables validation here, as a user would
printf '# the test'"'"'s settings\nseed = 3\n[app:vkcube]\ntoggleKey = Home\n' >"$work/impasto.conf"
export IMPASTO_CONFIG_FILE=$work/impasto.conf
no_validation() {
    if grep -E "Validation (Error|Warning)|VUID-|SYNC-HAZARD" "$1" >/dev/null; then
        grep -E "Validation (Error|Warning)|VUID-|SYNC-HAZARD" "$1" | head -3; fail "$2: validation messages"
    fi
}

# Xvfb picks a free display number itself and writes it to fd 3 once it listens: no race with the
# other servers tests and people start.
Xvfb -displayfd 3 -screen 0 800x600x24 -nolisten tcp 3>"$work/display" >"$work/xvfb.log" 2>&1 &
xvfb=$!
cube=
cleanup() {
    [ -n "$cube" ] && kill "$cube" 2>/dev/null || true
    kill "$xvfb" 2>/dev/null || true
    wait 2>/dev/null || true
}
trap cleanup EXIT
for _ in $(seq 150); do
    [ -s "$work/display" ] && break
    kill -0 "$xvfb" 2>/dev/null || { cat "$work/xvfb.log"; fail "Xvfb exited"; }
    sleep 0.2
done
[ -s "$work/display" ] || fail "Xvfb did not say its display within 30 s"
display=$(head -1 "$work/display")
export DISPLAY=:$display
unset WAYLAND_DISPLAY
xdpyinfo >/dev/null 2>&1 || { cat "$work/xvfb.log"; fail "Xvfb :$display does not accept connections"; }

echo "== vulkaninfo lists the layer and exits 0"
# Without a display: vulkaninfo's own XCB connection for its surface report fails now and then under
# Xvfb, with or without the layer; the layer's instance and devices are what it checks here, and vkcube
# below checks presentation.
code=0; env -u DISPLAY vulkaninfo >"$work/vulkaninfo.txt" 2>&1 || code=$?
[ "$code" -eq 0 ] || { tail -20 "$work/vulkaninfo.txt"; fail "vulkaninfo exited $code"; }
grep -q VK_LAYER_IMPASTO_paint "$work/vulkaninfo.txt" || fail "vulkaninfo does not list VK_LAYER_IMPASTO_paint"

echo "== vkcube runs painted and exits 0"
code=0; vkcube --c 20 >"$work/cube_short.log" 2>&1 || code=$?
[ "$code" -eq 0 ] || { tail -5 "$work/cube_short.log"; fail "vkcube exited $code"; }
no_validation "$work/cube_short.log" "vkcube with the layer"

shot() { xwd -root -silent | xwdtopnm 2>/dev/null | pnmtopng >"$1"; }
# The spread of grey values (90th minus 10th percentile) over a region x:y:w:h of a screenshot.
spread() {
    ffmpeg -hide_banner -nostats -i "$1" -vf "crop=$2,signalstats,metadata=print:file=-" -f null - 2>/dev/null |
        awk -F= '/YLOW/ { lo = $2 } /YHIGH/ { hi = $2 } END { print hi - lo }'
}
# background SHOT MIN WHAT: a screenshot SHOT.png whose background corner has a grey spread of at
# least MIN (painted), or at most 1 when MIN is 0 (vkcube's flat colour).
background() {
    shot "$work/$1.png"
    local s
    s=$(spread "$work/$1.png" "$corner")
    echo "background spread $3: $s"
    if [ "$2" -gt 0 ]; then
        awk -v s="$s" -v m="$2" 'BEGIN { exit !(s >= m) }' || fail "$3: no strokes on vkcube's background (spread $s)"
    else
        awk -v s="$s" 'BEGIN { exit !(s <= 1) }' || fail "$3: the background is not vkcube's flat colour (spread $s)"
    fi
}
vkcube --c 100000 >"$work/cube.log" 2>&1 &
cube=$!
window=
# vkcube's window has no name: it is the root's only child.
for _ in $(seq 150); do
    window=$(xwininfo -root -children 2>/dev/null | awk '/^ +0x[0-9a-f]+ / { print $1; exit }')
    [ -n "$window" ] && break
    sleep 0.2
done
[ -n "$window" ] || fail "vkcube's window did not appear"
eval "$(xdotool getwindowgeometry --shell "$window")"
# A corner of vkcube's background, which it draws in one flat colour.
corner="64:64:$((X + 8)):$((Y + 8))"
whole="$WIDTH:$HEIGHT:$X:$Y"
sleep 8
background painted 4 "painted"

xdotool windowfocus --sync "$window" 2>/dev/null || xdotool windowfocus "$window"
# Held long enough for a present to see it: the layer reads the key state at present (XQueryKeymap),
# and under validation vkcube presents a few frames a second.
press() { xdotool keydown Home; sleep 1.5; xdotool keyup Home; }
press
sleep 3
background off 0 "toggled off"
grep -q "impasto layer: painting off" "$work/cube.log" || fail "the layer did not say it stopped painting"

press
sleep 6
background on 4 "toggled on again"
# The painting keeps the frame's composition and colours: at 8x8 the painted and the unpainted window agree.
small() { ffmpeg -loglevel error -y -i "$1" -vf "crop=$whole,scale=8:8:flags=area" "$2"; }
small "$work/on.png" "$work/on8.png"
small "$work/off.png" "$work/off8.png"
composition=$(psnr "$work/on8.png" "$work/off8.png")
echo "painted against unpainted at 8x8: PSNR $composition dB"
awk -v p="$composition" 'BEGIN { exit !(p == "inf" || p >= 18) }' ||
    fail "the painting lost the frame's composition (PSNR $composition dB)"
# A resized window: vkcube makes a new swapchain, and the layer paints that one.
xdotool windowsize "$window" 300 200
sleep 6
background resized 3 "after a resize to 300x200"
kill "$cube"
wait "$cube" 2>/dev/null || true
cube=
no_validation "$work/cube.log" "vkcube painted, toggled and resized"

echo "== enabled explicitly instead"
code=0
env -u ENABLE_IMPASTO VK_LAYER_PATH="$prefix/share/vulkan/implicit_layer.d" \
    VK_INSTANCE_LAYERS="VK_LAYER_IMPASTO_paint:VK_LAYER_KHRONOS_validation" IMPASTO_LAYER_STATS=1 \
    vkcube --c 10 >"$work/cube_explicit.log" 2>&1 || code=$?
[ "$code" -eq 0 ] || fail "vkcube exited $code with the layer enabled explicitly"
grep -q "impasto layer: 10 frames painted" "$work/cube_explicit.log" || { cat "$work/cube_explicit.log"; fail "the explicit layer did not paint"; }
no_validation "$work/cube_explicit.log" "vkcube with the layer enabled explicitly"

echo "== the synchronous latency: painted, and validation says nothing"
printf 'latency = synchronous\n' >"$work/sync.conf"
IMPASTO_CONFIG_FILE=$work/sync.conf vkcube --c 100000 >"$work/cube_sync.log" 2>&1 &
cube=$!
sleep 10
background sync 4 "synchronous"
kill "$cube"
wait "$cube" 2>/dev/null || true
cube=
no_validation "$work/cube_sync.log" "vkcube painted synchronously"

echo "== a still scene painted through the layer stays still"
presenter=$build/tests/impasto_still_presenter
DISABLE_IMPASTO=1 "$presenter" "$photos/fruits.jpg" 320 240 0 >"$work/still_off.log" 2>&1 &
cube=$!
sleep 3
shot "$work/still_off.png"
kill "$cube"
wait "$cube" 2>/dev/null || true
"$presenter" "$photos/fruits.jpg" 320 240 0 >"$work/still.log" 2>&1 &
cube=$!
sleep 8
shot "$work/still_a.png"
sleep 3
shot "$work/still_b.png"
kill "$cube"
wait "$cube" 2>/dev/null || true
cube=
no_validation "$work/still.log" "the still scene painted"
# The window of the presenter sits at the root's corner.
mse() {
    ffmpeg -hide_banner -nostats -i "$1" -i "$2" -lavfi "[0]crop=320:240:0:0[a];[1]crop=320:240:0:0[b];[a][b]psnr" \
        -f null - 2>&1 | sed -n 's/.* average:\([a-z0-9.]*\).*/\1/p'
}
between=$(mse "$work/still_a.png" "$work/still_b.png")
painted=$(mse "$work/still_a.png" "$work/still_off.png")
echo "still scene: PSNR $between dB between two painted frames 3 s apart, $painted dB against the unpainted picture"
awk -v p="$painted" 'BEGIN { exit !(p != "inf" && p < 30) }' || fail "the still scene was not painted (PSNR $painted dB)"
# 48.13 dB is a mean squared change of 1 (0..255), which bounds the mean change by 1.
awk -v p="$between" 'BEGIN { exit !(p == "inf" || p >= 48.13) }' || fail "the painted still scene moves (PSNR $between dB)"

echo "== a bad settings file: one line, vkcube runs unpainted"
printf 'style = oil\n' >"$work/bad.conf"
code=0; IMPASTO_CONFIG_FILE=$work/bad.conf vkcube --c 5 >"$work/cube_bad.log" 2>&1 || code=$?
[ "$code" -eq 0 ] || fail "vkcube exited $code with a bad settings file"
grep -q "impasto layer: .*bad.conf line 1: style must be curly or impressionist.*runs unpainted" "$work/cube_bad.log" ||
    { cat "$work/cube_bad.log"; fail "the bad settings were not named"; }

echo "vulkan layer: all checks passed"
