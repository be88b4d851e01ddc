#!/usr/bin/env bash
# The GStreamer element as gst-launch-1.0 runs it, from an install in a fresh prefix (GST_PLUGIN_PATH),
# with validation on: gst-inspect documents every property, a PNG sequence in and out paints every
# frame as the CLI paints it (to the pixel), a new segment (what a seek or the next clip brings) starts
# a fresh painting, and a device that cannot be made is an element error, not a crash.
# Usage: gstreamer_test.sh BUILD_DIR CMAKE
set -euo pipefail
build=$(cd "$1" && pwd)
cmake=${2:-cmake}
fail() { echo "FAIL: $*" >&2; exit 1; }
work=$build/gstreamer_test
prefix=$work/prefix
rm -rf "$work" && mkdir -p "$work"
"$cmake" --install "$build" --prefix "$prefix" >"$work/install.log" || { cat "$work/install.log"; fail "cmake --install"; }
[ -f "$prefix/lib/gstreamer-1.0/libgstimpasto.so" ] || fail "lib/gstreamer-1.0/libgstimpasto.so is not installed"
export GST_PLUGIN_PATH=$prefix/lib/gstreamer-1.0 IMPASTO_VALIDATION=1
export GST_REGISTRY=$work/registry.bin  # a registry of its own, not the user's
photos=/usr/share/doc/opencv-doc/examples/data
impasto=$build/impasto

echo "== gst-inspect-1.0 documents the element"
gst-inspect-1.0 impastopaint >"$work/inspect.txt" 2>&1 || { cat "$work/inspect.txt"; fail "gst-inspect-1.0 impastopaint"; }
for p in style preset seed coherence stroke-size detail canvas; do
    grep -A1 "^  $p " "$work/inspect.txt" | grep -q "[A-Za-z]" || fail "property $p is not documented"
done

mkdir -p "$work/clip" "$work/early" "$work/late"
"$build/tests/impasto_known_motion_clip" "$photos/fruits.jpg" 160x120 24 walk "$work/clip/f_%05d.png" >/dev/null
for i in $(seq 0 7); do cp "$work/clip/f_$(printf %05d "$i").png" "$work/early/f_$(printf %05d "$i").png"; done
for i in $(seq 16 23); do cp "$work/clip/f_$(printf %05d "$i").png" "$work/late/f_$(printf %05d $((i - 16))).png"; done
psnr() { ffmpeg -hide_banner -nostats -i "$1" -i "$2" -lavfi psnr -f null - 2>&1 | sed -n 's/.*average:\([a-z0-9.]*\).*/\1/p'; }
no_validation() { if grep -q "vulkan validation" "$1"; then grep "vulkan validation" "$1" | head -3; fail "$2: validation messages"; fi; }
source_of() { echo "multifilesrc location=$1/f_%05d.png caps=image/png,framerate=25/1 ! pngdec ! videoconvert"; }
painted="video/x-raw,format=RGBA ! impastopaint ! videoconvert ! pngenc"

echo "== a PNG sequence in and out: every frame painted, as the CLI paints it"
mkdir -p "$work/gst" "$work/cli"
# shellcheck disable=SC2046
gst-launch-1.0 -q $(source_of "$work/clip") ! $painted ! multifilesink location="$work/gst/f_%05d.png" \
    >"$work/gst.out" 2>&1 || { cat "$work/gst.out"; fail "the pipeline"; }
no_validation "$work/gst.out" "gst-launch-1.0"
[ "$(ls "$work/gst" | wc -l)" -eq 24 ] || fail "$(ls "$work/gst" | wc -l) frames out of 24"
"$impasto" paint "$work/clip/f_%05d.png" "$work/cli/f_%05d.png" -q
for i in 0 1 12 23; do
    f=f_$(printf %05d "$i").png
    p=$(psnr "$work/gst/$f" "$work/cli/$f")
    [ "$p" = inf ] || fail "frame $i differs from the CLI's painting (PSNR $p dB)"
    p=$(psnr "$work/gst/$f" "$work/clip/$f")
    awk -v p="$p" 'BEGIN { exit !(p < 30) }' || fail "frame $i is a copy of the input (PSNR $p dB)"
done
"$impasto" eval "$work/clip/f_%05d.png" "$work/gst/f_%05d.png" --json "$work/gst.json" >/dev/null
"$impasto" eval "$work/clip/f_%05d.png" "$work/cli/f_%05d.png" --json "$work/cli.json" >/dev/null
e() { sed -n 's/.*"temporal_warping_error": *\([0-9.e+-]*\).*/\1/p' "$1" | head -1; }
echo "temporal warping error: element $(e "$work/gst.json"), CLI $(e "$work/cli.json")"
awk -v a="$(e "$work/gst.json")" -v b="$(e "$work/cli.json")" 'BEGIN { exit !(a <= 1.2 * b) }' ||
    fail "the element's painting is less steady than the CLI's"

echo "== a new segment starts a fresh painting"
mkdir -p "$work/jump" "$work/fresh"
# shellcheck disable=SC2046
gst-launch-1.0 -q concat name=c ! $painted ! multifilesink location="$work/jump/f_%05d.png" \
    $(source_of "$work/early") ! c. $(source_of "$work/late") ! c. >"$work/jump.out" 2>&1 ||
    { cat "$work/jump.out"; fail "the pipeline with two segments"; }
no_validation "$work/jump.out" "gst-launch-1.0 with two segments"
[ "$(ls "$work/jump" | wc -l)" -eq 16 ] || fail "$(ls "$work/jump" | wc -l) frames out of 16"
"$impasto" paint "$work/late/f_%05d.png" "$work/fresh/f_%05d.png" -q
for i in 0 1 7; do
    p=$(psnr "$work/jump/f_$(printf %05d $((i + 8))).png" "$work/fresh/f_$(printf %05d "$i").png")
    [ "$p" = inf ] || fail "frame $((i + 16)) after the new segment is not a fresh painting's (PSNR $p dB)"
done

echo "== no device: an element error, no crash"
set +e
# shellcheck disable=SC2046
IMPASTO_DEVICE=no-such-gpu gst-launch-1.0 $(source_of "$work/clip") ! $painted ! fakesink >"$work/nodev.out" 2>&1
code=$?
set -e
[ "$code" -ne 0 ] && [ "$code" -lt 128 ] || { cat "$work/nodev.out"; fail "gst-launch-1.0 exited $code"; }
grep -q "impastopaint cannot start: .*no-such-gpu" "$work/nodev.out" || { cat "$work/nodev.out"; fail "no reason given"; }
echo "what gst-launch-1.0 says: $(grep -m1 "ERROR" "$work/nodev.out")"

echo "gstreamer: all checks passed"
