#!/usr/bin/env bash
# impasto view in a real window: lavapipe presenting to an Xvfb this test starts (in a temporary
# folder) and stops by its process id, validation and synchronization validation on. Without a
# display: one line, exit 1. With one: the painting is found in a screenshot of the window (normalised
# correlation >= 0.8 against impasto paint's with the same settings); a click on the seed's + button
# in the panel repaints it differently; p writes the painting, which is the window's picture to the
# byte; s saves the look, and impasto paint --config with it gives p's bytes; Escape exits 0. A clip
# plays for a few frames and says its frames per second, and a short one loops. A camera that is not there is one line, exit 1.
# Usage: view_test.sh BUILD_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
impasto=$build/impasto
find_image=$build/tests/impasto_find_image
data=/usr/share/doc/opencv-doc/examples/data
fail() { echo "FAIL: $*" >&2; exit 1; }
work=$(mktemp -d)
view=
xvfb=
cleanup() {
    [ -n "$view" ] && kill "$view" 2>/dev/null || true
    [ -n "$xvfb" ] && kill "$xvfb" 2>/dev/null || true
    wait 2>/dev/null || true
    rm -rf "$work"
}
trap cleanup EXIT
export IMPASTO_VALIDATION=1
cd "$work"  # where the view saves impasto_view.json and impasto_view.png
no_validation() {
    if grep -q "vulkan validation" "$1"; then grep "vulkan validation" "$1" | head -3; fail "$2: validation messages"; fi
}

echo "== no display: one line, exit 1"
code=0
env -u DISPLAY -u WAYLAND_DISPLAY "$impasto" view "$data/fruits.jpg" --size 160x120 >/dev/null 2>"$work/none.err" || code=$?
[ "$code" -eq 1 ] || { cat "$work/none.err"; fail "no display: exit $code, expected 1"; }
[ "$(wc -l <"$work/none.err")" -eq 1 ] || { cat "$work/none.err"; fail "no display: not one line"; }
grep -q "^impasto: cannot open a window: " "$work/none.err" || { cat "$work/none.err"; fail "no display: unclear line"; }
cat "$work/none.err"

echo "== no camera: one line, exit 1"
code=0
"$impasto" view /dev/video9 >/dev/null 2>"$work/camera.err" || code=$?
[ "$code" -eq 1 ] || { cat "$work/camera.err"; fail "no camera: exit $code, expected 1"; }
[ "$(wc -l <"$work/camera.err")" -eq 1 ] || { cat "$work/camera.err"; fail "no camera: not one line"; }
grep -q "^impasto: cannot open the camera '/dev/video9'" "$work/camera.err" || { cat "$work/camera.err"; fail "no camera: unclear line"; }
cat "$work/camera.err"

export XDG_RUNTIME_DIR=$work/run
mkdir -m 700 "$XDG_RUNTIME_DIR"
# Xvfb picks a free display number itself and writes it to fd 3 once it listens: no race with the
# other servers tests and people start.
Xvfb -displayfd 3 -screen 0 1280x720x24 -nolisten tcp 3>"$work/display" >"$work/xvfb.log" 2>&1 &
xvfb=$!
for _ in $(seq 150); do
    [ -s "$work/display" ] && break
    kill -0 "$xvfb" 2>/dev/null || { cat "$work/xvfb.log"; fail "Xvfb exited"; }
    sleep 0.2
done
[ -s "$work/display" ] || fail "Xvfb did not say its display within 30 s"
export DISPLAY=:$(head -1 "$work/display")
unset WAYLAND_DISPLAY
xdpyinfo >/dev/null 2>&1 || { cat "$work/xvfb.log"; fail "Xvfb $DISPLAY does not accept connections"; }

# wait_for PATTERN COUNT: until the view's log has COUNT lines with PATTERN (60 s at most).
wait_for() {
    for _ in $(seq 600); do
        [ "$(grep -c "$1" "$work/view.log" || true)" -ge "$2" ] && return 0
        kill -0 "$view" 2>/dev/null || { cat "$work/view.err"; fail "the view exited while waiting for '$1'"; }
        sleep 0.1
    done
    cat "$work/view.log" "$work/view.err"
    fail "the view did not say '$1' $2 times within 60 s"
}
shot() { xwd -id "$window" -silent | xwdtopnm 2>/dev/null | pnmtopng >"$1"; }
# The window's top-left 160x120 pixels, where the painting is, as a PPM.
painting_of() { pngtopnm "$1" | pamcut -left 0 -top 0 -width 160 -height 120 | pnmtoplainpnm >"$2"; }

echo "== a still in the window"
"$impasto" paint "$data/fruits.jpg" "$work/expected.png" --size 160x120 --seed 1 --quiet
IMPASTO_VIEW_TRACE=1 "$impasto" view "$data/fruits.jpg" --size 160x120 --seed 1 >"$work/view.log" 2>"$work/view.err" &
view=$!
wait_for "painted frame" 1
wait_for "seed + button at" 1
window=$(xdotool search --name "impasto view" | head -1)
[ -n "$window" ] || fail "no window named 'impasto view'"
sleep 1
shot "$work/first.png"
read -r score x y < <("$find_image" "$work/first.png" "$work/expected.png")
echo "the painting in the window: correlation $score at $x,$y"
awk -v s="$score" 'BEGIN { exit !(s >= 0.8) }' || fail "the painting is not in the window (correlation $score)"
[ "$x" -eq 0 ] && [ "$y" -eq 0 ] || fail "the painting is at $x,$y, not at the window's corner"

echo "== the seed's + button repaints it"
read -r bx by < <(sed -n 's/^view: seed + button at \([0-9]*\) \([0-9]*\)$/\1 \2/p' "$work/view.log" | head -1)
xdotool windowfocus --sync "$window" 2>/dev/null || xdotool windowfocus "$window"
xdotool mousemove --window "$window" "$bx" "$by"
sleep 0.5
xdotool mousedown 1
sleep 0.3
xdotool mouseup 1
wait_for "painted frame" 2
sleep 1
shot "$work/second.png"
painting_of "$work/first.png" "$work/first.ppm"
painting_of "$work/second.png" "$work/second.ppm"
if cmp -s "$work/first.ppm" "$work/second.ppm"; then fail "the click on the seed's + did not change the painting"; fi

echo "== p writes the painting shown, s saves the look, impasto paint --config repeats it"
xdotool key p
wait_for "wrote the painting to impasto_view.png" 1
xdotool key s
wait_for "saved the look as impasto_view.json" 1
pngtopnm "$work/impasto_view.png" | pnmtoplainpnm >"$work/written.ppm"
cmp -s "$work/written.ppm" "$work/second.ppm" || fail "impasto_view.png is not the painting the window shows"
grep -q '"seed": 2' "$work/impasto_view.json" || fail "the saved look lacks the seed the click set"
"$impasto" paint "$data/fruits.jpg" "$work/again.png" --size 160x120 --config "$work/impasto_view.json" --quiet
cmp "$work/again.png" "$work/impasto_view.png" || fail "impasto paint --config impasto_view.json differs from the view's painting"

echo "== Escape quits with exit 0"
xdotool key Escape
code=0; wait "$view" || code=$?
view=
[ "$code" -eq 0 ] || { cat "$work/view.err"; fail "the view exited $code after Escape"; }
no_validation "$work/view.err" "the still in the window"

echo "== a clip plays"
code=0
"$impasto" view "$data/vtest.avi" --size 160x120 --frames 4 --fps >"$work/clip.log" 2>"$work/clip.err" || code=$?
[ "$code" -eq 0 ] || { cat "$work/clip.err"; fail "the clip's view exited $code"; }
grep "frames per second" "$work/clip.err" || { cat "$work/clip.err"; fail "the clip's view gave no frames per second"; }
grep -q "4 frames painted" "$work/clip.err" || fail "the clip's view did not paint 4 frames"
no_validation "$work/clip.err" "the clip in the window"

echo "== a clip plays in a loop: after its last frame, its first again"
mkdir "$work/seq"
for i in 1 2 3; do cp "$work/expected.png" "$work/seq/f_0000$i.png"; done
IMPASTO_VIEW_TRACE=1 "$impasto" view "$work/seq/f_%05d.png" --frames 7 >"$work/loop.log" 2>"$work/loop.err" ||
    { cat "$work/loop.err"; fail "the looping view failed"; }
order=$(sed -n 's/^view: painted frame //p' "$work/loop.log" | tr '\n' ' ')
[ "$order" = "0 1 2 0 1 2 0 " ] || fail "the loop painted frames $order, expected 0 1 2 0 1 2 0"
no_validation "$work/loop.err" "the looping clip"

echo "impasto view: all checks passed"
