#!/usr/bin/env bash
# The GStreamer element as gst-launch-1.0 runs it, from an install in a fresh prefix (GST_PLUGIN_PATH),
# with validation on: gst-inspect documents every property, a PNG sequence in and out paints every
# frame as the CLI paints it (to the pixel), a new segment (what a seek or the next clip brings) starts
# a fresh painting, and a device that cannot be made is an element error, not a crash.
# Usage: gstreamer_test.sh BUILD_DIR CMAKE
set -euo pipefail
build=$(cd "$1" && pwd)
cmake=${2:-cmake}
work=$build/gstreamer_test
# shellcheck source=plugin_checks.sh
source "$(dirname "$0")/plugin_checks.sh"
plugin_setup lib/gstreamer-1.0/libgstimpasto.so
export GST_PLUGIN_PATH=$prefix/lib/gstreamer-1.0 IMPASTO_VALIDATION=1
export GST_REGISTRY=$work/registry.bin  # a registry of its own, not the user's

echo "== gst-inspect-1.0 documents the element"
gst-inspect-1.0 impastopaint >"$work/inspect.txt" 2>&1 || { cat "$work/inspect.txt"; fail "gst-inspect-1.0 impastopaint"; }
for p in style preset seed coherence stroke-size detail canvas; do
    grep -A1 "^  $p " "$work/inspect.txt" | grep -q "[A-Za-z]" || fail "property $p is not documented"
done

source_of() { echo "multifilesrc location=$1/f_%05d.png caps=image/png,framerate=25/1 ! pngdec ! videoconvert"; }
painted="video/x-raw,format=RGBA ! impastopaint ! videoconvert ! pngenc"

echo "== a PNG sequence in and out: every frame painted, as the CLI paints it"
mkdir -p "$work/gst"
# shellcheck disable=SC2046
gst-launch-1.0 -q $(source_of "$work/clip") ! $painted ! multifilesink location="$work/gst/f_%05d.png" \
    >"$work/gst.out" 2>&1 || { cat "$work/gst.out"; fail "the pipeline"; }
no_validation "$work/gst.out" "gst-launch-1.0"
expect_painted_as_cli "$work/gst" 0

echo "== a new segment starts a fresh painting"
mkdir -p "$work/jump"
# shellcheck disable=SC2046
gst-launch-1.0 -q concat name=c ! $painted ! multifilesink location="$work/jump/f_%05d.png" \
    $(source_of "$work/early") ! c. $(source_of "$work/late") ! c. >"$work/jump.out" 2>&1 ||
    { cat "$work/jump.out"; fail "the pipeline with two segments"; }
no_validation "$work/jump.out" "gst-launch-1.0 with two segments"
expect_fresh_after_jump "$work/jump" 8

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
