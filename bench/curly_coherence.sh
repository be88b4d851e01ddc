#!/usr/bin/env bash
# Curly coherence on clips whose motion is known: a virtual camera (walk: the default hand-held path; fast:
# 9 px, 2% zoom and 1 degree of roll a frame) over opencv-doc photos. Paints each with coherence on and off
# and prints the temporal warping error over the input's floor, off's ratio, and where on's error comes
# from (`impasto eval --explain`, in multiples of the floor).
#   bench/curly_coherence.sh [BUILD_DIR] [SIZE] [FRAMES] [PHOTO ...]
#   e.g. bench/curly_coherence.sh build/release 640x480 20 squirrel_cls.jpg aero3.jpg leuvenB.jpg
set -euo pipefail
build=${1:-build/release}
size=${2:-640x480}
frames=${3:-20}
shift $(( $# < 3 ? $# : 3 ))
photos=("$@")
[[ ${#photos[@]} -gt 0 ]] || photos=(squirrel_cls.jpg aero3.jpg leuvenB.jpg)
data=/usr/share/doc/opencv-doc/examples/data
tool="$build/tests/impasto_known_motion_clip"
[[ -x "$tool" ]] || { echo "curly_coherence: $tool is missing: build the tests first (cmake --build --preset release)" >&2; exit 1; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
printf '%-18s %-5s %8s %8s  %s\n' photo path "on/floor" "off/floor" "on's error by cause (x floor)"
for photo in "${photos[@]}"; do
  for path in walk fast; do
    dir="$out/${photo%.*}_$path"
    mkdir -p "$dir"
    "$tool" "$data/$photo" "$size" "$frames" "$path" "$dir/in_%05d.png"
    "$build/impasto" paint "$dir/in_%05d.png" "$dir/on_%05d.png" --quiet --dump-strokes "$dir/strokes"
    "$build/impasto" paint "$dir/in_%05d.png" "$dir/off_%05d.png" --quiet --coherence off
    "$build/impasto" eval "$dir/in_%05d.png" "$dir/on_%05d.png" --strokes "$dir/strokes" --explain "$dir/views" \
      --json "$dir/on.json" >/dev/null
    "$build/impasto" eval "$dir/in_%05d.png" "$dir/off_%05d.png" --json "$dir/off.json" >/dev/null
    python3 - "$dir/on.json" "$dir/off.json" "$photo" "$path" <<'PY'
import json, sys
on, off = (json.load(open(p)) for p in sys.argv[1:3])
floor = on["input_floor"]
causes = sorted(on["explain"]["causes"].items(), key=lambda kv: -kv[1]["error"])
parts = ", ".join(f"{name} {c['error'] / floor:.1f}" for name, c in causes if c["error"] / floor >= 0.05)
print(f"{sys.argv[3]:18s} {sys.argv[4]:5s} {on['error_over_floor']:8.2f} {off['error_over_floor']:8.2f}  {parts}")
PY
  done
done
