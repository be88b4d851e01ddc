# What the plugin tests share (sourced by frei0r_test.sh and gstreamer_test.sh): an install into a
# fresh prefix, a lossless clip that the host program and the CLI read to the same pixels, and the
# checks that a host's painting is the CLI's and that a jump starts a fresh painting.
# The sourcing test sets: build (the build folder), cmake, work (its own scratch folder).
fail() { echo "FAIL: $*" >&2; exit 1; }
# PSNR of two images in dB ("inf" when identical).
psnr() { ffmpeg -hide_banner -nostats -i "$1" -i "$2" -lavfi psnr -f null - 2>&1 | sed -n 's/.*average:\([a-z0-9.]*\).*/\1/p'; }
no_validation() { if grep -q "vulkan validation" "$1"; then grep "vulkan validation" "$1" | head -3; fail "$2: validation messages"; fi; }
frame() { echo "$1/f_$(printf %05d "$2").png"; }

# plugin_setup LIBRARY: installs into $work/prefix and checks LIBRARY (relative to it) is there; makes
# $work/clip (24 frames of a known walk over fruits.jpg), $work/early (its frames 0-7) and $work/late
# (16-23, numbered from 0).
plugin_setup() {
    prefix=$work/prefix
    impasto=$build/impasto
    rm -rf "$work" && mkdir -p "$work/clip" "$work/early" "$work/late"
    "$cmake" --install "$build" --prefix "$prefix" >"$work/install.log" || { cat "$work/install.log"; fail "cmake --install"; }
    [ -f "$prefix/$1" ] || fail "$1 is not installed"
    "$build/tests/impasto_known_motion_clip" /usr/share/doc/opencv-doc/examples/data/fruits.jpg 160x120 24 walk \
        "$work/clip/f_%05d.png" >/dev/null
    for i in $(seq 0 7); do cp "$(frame "$work/clip" "$i")" "$(frame "$work/early" "$i")"; done
    for i in $(seq 16 23); do cp "$(frame "$work/clip" "$i")" "$(frame "$work/late" $((i - 16)))"; done
}

# expect_painted_as_cli DIR FIRST: the host's 24 frames in DIR (numbered from FIRST) are the CLI's
# painting of the clip to the pixel, not copies of it, and as steady.
expect_painted_as_cli() {
    local dir=$1 first=$2 p
    [ "$(ls "$dir" | wc -l)" -eq 24 ] || fail "$(ls "$dir" | wc -l) frames out of 24"
    mkdir -p "$work/cli"
    "$impasto" paint "$work/clip/f_%05d.png" "$work/cli/f_%05d.png" -q 2>"$work/cli.err"
    no_validation "$work/cli.err" "the CLI"
    for i in 0 1 12 23; do
        p=$(psnr "$(frame "$dir" $((i + first)))" "$(frame "$work/cli" "$i")")
        [ "$p" = inf ] || fail "frame $i differs from the CLI's painting (PSNR $p dB)"
        p=$(psnr "$(frame "$dir" $((i + first)))" "$(frame "$work/clip" "$i")")
        awk -v p="$p" 'BEGIN { exit !(p < 30) }' || fail "frame $i is a copy of the input (PSNR $p dB)"
    done
    "$impasto" eval "$work/clip/f_%05d.png" "$dir/f_%05d.png" --json "$work/host.json" >/dev/null
    "$impasto" eval "$work/clip/f_%05d.png" "$work/cli/f_%05d.png" --json "$work/cli.json" >/dev/null
    e() { sed -n 's/.*"temporal_warping_error": *\([0-9.e+-]*\).*/\1/p' "$1" | head -1; }
    echo "temporal warping error: host $(e "$work/host.json"), CLI $(e "$work/cli.json")"
    awk -v a="$(e "$work/host.json")" -v b="$(e "$work/cli.json")" 'BEGIN { exit !(a <= 1.2 * b) }' ||
        fail "the host's painting is less steady than the CLI's"
}

# expect_fresh_after_jump DIR FIRST: the 16 frames in DIR are the early then the late frames, and the
# late ones (from number FIRST on) are the CLI's fresh painting of $work/late to the pixel.
expect_fresh_after_jump() {
    local dir=$1 first=$2 p
    [ "$(ls "$dir" | wc -l)" -eq 16 ] || fail "$(ls "$dir" | wc -l) frames out of 16"
    mkdir -p "$work/fresh"
    "$impasto" paint "$work/late/f_%05d.png" "$work/fresh/f_%05d.png" -q
    for i in 0 1 7; do
        p=$(psnr "$(frame "$dir" $((i + first)))" "$(frame "$work/fresh" "$i")")
        [ "$p" = inf ] || fail "frame $((i + 16)) after the jump is not a fresh painting's (PSNR $p dB)"
    done
}
