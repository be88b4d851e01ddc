#!/usr/bin/env bash
# The frei0r filter as ffmpeg runs it, from an install in a fresh prefix (FREI0R_PATH), with validation
# on: every frame painted (the CLI's painting of the same frames, to the pixel), a jump in time starts a
# new painting exactly as the CLI starts one (shown by a small host of our own, which passes the times
# it chooses), a bad look is said and painting goes on, and a device that cannot be made fails ffmpeg
# with one line instead of a crash.
# Usage: frei0r_test.sh BUILD_DIR CMAKE
set -euo pipefail
build=$(cd "$1" && pwd)
cmake=${2:-cmake}
work=$build/frei0r_test
# shellcheck source=plugin_checks.sh
source "$(dirname "$0")/plugin_checks.sh"
plugin_setup lib/frei0r-1/impasto.so
export FREI0R_PATH=$prefix/lib/frei0r-1 IMPASTO_VALIDATION=1
look="curly|default|0.001|y|0.5|0.5|1/1/1"

echo "== every frame painted, as the CLI paints it"
mkdir -p "$work/plugin"
ffmpeg -loglevel error -y -i "$work/clip/f_%05d.png" -vf "format=rgba,frei0r=impasto:$look" -fps_mode passthrough \
    "$work/plugin/f_%05d.png" 2>"$work/ffmpeg.err" || { cat "$work/ffmpeg.err"; fail "ffmpeg with the filter"; }
no_validation "$work/ffmpeg.err" "ffmpeg"
# ffmpeg numbers its outputs from 1.
expect_painted_as_cli "$work/plugin" 1

# Debian 12's ffmpeg (5.1.9) hands its frei0r filters one time for every frame, so a jump in time is
# shown to the filter by a host of our own, which gives the times a player does.
echo "== a host's times: a jump starts a new painting; one time for every frame paints them in order"
ffmpeg -loglevel error -y -i "$work/clip/f_%05d.png" -f rawvideo -pix_fmt rgba "$work/clip.rgba"
host() {
    "$build/tests/impasto_frei0r_host" "$prefix/lib/frei0r-1/impasto.so" 160 120 "$@" <"$work/clip.rgba"
}
from_raw() {
    mkdir -p "$2"
    ffmpeg -loglevel error -y -f rawvideo -pix_fmt rgba -s 160x120 -i "$1" "$2/f_%05d.png"
}
host 0.04 8 16 >"$work/jump.rgba" 2>"$work/jump.err" || { cat "$work/jump.err"; fail "the host with a jump"; }
no_validation "$work/jump.err" "the host with a jump"
from_raw "$work/jump.rgba" "$work/jump"
expect_fresh_after_jump "$work/jump" 9
host 0 >"$work/timeless.rgba" 2>"$work/timeless.err" || { cat "$work/timeless.err"; fail "the host without times"; }
no_validation "$work/timeless.err" "the host without times"
from_raw "$work/timeless.rgba" "$work/timeless"
expect_painted_as_cli "$work/timeless" 1

echo "== a bad look is said, and the painting goes on"
ffmpeg -loglevel error -y -i "$work/clip/f_%05d.png" -frames:v 3 -vf "format=rgba,frei0r=impasto:oil|default" \
    -fps_mode passthrough "$work/bad_%05d.png" 2>"$work/bad.err" || { cat "$work/bad.err"; fail "a bad style stopped ffmpeg"; }
grep -q "impasto: .*oil.*the look stays as it was" "$work/bad.err" || { cat "$work/bad.err"; fail "the bad style was not named"; }
[ "$(ls "$work"/bad_* | wc -l)" -eq 3 ] || fail "frames were lost to a bad look"

echo "== no device: ffmpeg fails with one line of ours, no crash"
set +e
IMPASTO_DEVICE=no-such-gpu ffmpeg -loglevel error -y -i "$work/clip/f_%05d.png" -vf "format=rgba,frei0r=impasto" \
    "$work/nodev_%05d.png" 2>"$work/nodev.err"
code=$?
set -e
[ "$code" -ne 0 ] && [ "$code" -lt 128 ] || fail "ffmpeg exited $code"
grep -q "impasto: the frei0r filter cannot start: .*no-such-gpu" "$work/nodev.err" || { cat "$work/nodev.err"; fail "no reason given"; }
echo "what ffmpeg says: $(head -2 "$work/nodev.err" | tr '\n' ' ')"

echo "frei0r: all checks passed"
