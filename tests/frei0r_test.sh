#!/usr/bin/env bash
# The frei0r filter as ffmpeg runs it, from an install in a fresh prefix (FREI0R_PATH), with validation
# on: every frame painted (the CLI's painting of the same frames, to the pixel), a jump in time starts a
# new painting exactly as the CLI starts one, a bad look is said and painting goes on, and a device that
# cannot be made fails ffmpeg with one line instead of a crash.
# Usage: frei0r_test.sh BUILD_DIR CMAKE
set -euo pipefail
build=$(cd "$1" && pwd)
cmake=${2:-cmake}
fail() { echo "FAIL: $*" >&2; exit 1; }
work=$build/frei0r_test
prefix=$work/prefix
rm -rf "$work" && mkdir -p "$work"
"$cmake" --install "$build" --prefix "$prefix" >"$work/install.log" || { cat "$work/install.log"; fail "cmake --install"; }
[ -f "$prefix/lib/frei0r-1/impasto.so" ] || fail "lib/frei0r-1/impasto.so is not installed"
export FREI0R_PATH=$prefix/lib/frei0r-1 IMPASTO_VALIDATION=1
photos=/usr/share/doc/opencv-doc/examples/data
impasto=$build/impasto

# Lossless frames, so that ffmpeg and the CLI read the same pixels.
mkdir -p "$work/clip" "$work/late"
"$build/tests/impasto_known_motion_clip" "$photos/fruits.jpg" 160x120 24 walk "$work/clip/f_%05d.png" >/dev/null
for i in $(seq 16 23); do cp "$work/clip/f_$(printf %05d "$i").png" "$work/late/f_$(printf %05d $((i - 16))).png"; done
look="curly|default|0.001|y|0.5|0.5|1/1/1"

# PSNR of two images in dB ("inf" when identical).
psnr() { ffmpeg -hide_banner -nostats -i "$1" -i "$2" -lavfi psnr -f null - 2>&1 | sed -n 's/.*average:\([a-z0-9.]*\).*/\1/p'; }
no_validation() { if grep -q "vulkan validation" "$1"; then grep "vulkan validation" "$1" | head -3; fail "$2: validation messages"; fi; }

echo "== every frame painted, as the CLI paints it"
mkdir -p "$work/plugin" "$work/cli"
ffmpeg -loglevel error -y -i "$work/clip/f_%05d.png" -vf "format=rgba,frei0r=impasto:$look" -fps_mode passthrough \
    "$work/plugin/f_%05d.png" 2>"$work/ffmpeg.err" || { cat "$work/ffmpeg.err"; fail "ffmpeg with the filter"; }
no_validation "$work/ffmpeg.err" "ffmpeg"
[ "$(ls "$work/plugin" | wc -l)" -eq 24 ] || fail "$(ls "$work/plugin" | wc -l) frames out of 24"
IMPASTO_VALIDATION=1 "$impasto" paint "$work/clip/f_%05d.png" "$work/cli/f_%05d.png" -q 2>"$work/cli.err"
no_validation "$work/cli.err" "the CLI"
for i in 0 1 12 23; do
    # ffmpeg numbers its outputs from 1.
    p=$(psnr "$work/plugin/f_$(printf %05d $((i + 1))).png" "$work/cli/f_$(printf %05d "$i").png")
    [ "$p" = inf ] || fail "frame $i differs from the CLI's painting (PSNR $p dB)"
    p=$(psnr "$work/plugin/f_$(printf %05d $((i + 1))).png" "$work/clip/f_$(printf %05d "$i").png")
    awk -v p="$p" 'BEGIN { exit !(p < 30) }' || fail "frame $i is a copy of the input (PSNR $p dB)"
done
"$impasto" eval "$work/clip/f_%05d.png" "$work/plugin/f_%05d.png" --json "$work/plugin.json" >/dev/null
"$impasto" eval "$work/clip/f_%05d.png" "$work/cli/f_%05d.png" --json "$work/cli.json" >/dev/null
e() { sed -n 's/.*"temporal_warping_error": *\([0-9.e+-]*\).*/\1/p' "$1" | head -1; }
echo "temporal warping error: plugin $(e "$work/plugin.json"), CLI $(e "$work/cli.json")"
awk -v a="$(e "$work/plugin.json")" -v b="$(e "$work/cli.json")" 'BEGIN { exit !(a <= 1.2 * b) }' ||
    fail "the plugin's painting is less steady than the CLI's"

echo "== a jump in time starts a new painting"
mkdir -p "$work/jump" "$work/fresh"
ffmpeg -loglevel error -y -i "$work/clip/f_%05d.png" -vf "select='lt(n\,8)+gte(n\,16)',format=rgba,frei0r=impasto:$look" \
    -fps_mode passthrough "$work/jump/f_%05d.png" 2>"$work/jump.err" || { cat "$work/jump.err"; fail "ffmpeg with a jump"; }
no_validation "$work/jump.err" "ffmpeg with a jump"
[ "$(ls "$work/jump" | wc -l)" -eq 16 ] || fail "$(ls "$work/jump" | wc -l) frames out of 16"
"$impasto" paint "$work/late/f_%05d.png" "$work/fresh/f_%05d.png" -q
for i in 0 1 7; do
    p=$(psnr "$work/jump/f_$(printf %05d $((i + 9))).png" "$work/fresh/f_$(printf %05d "$i").png")
    [ "$p" = inf ] || fail "frame $((i + 16)) after the jump is not a fresh painting's (PSNR $p dB)"
done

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
