#!/usr/bin/env bash
# The README's swatch sheet of the shipped brushes (bench/brushes/): fruits.jpg painted with each brush
# alone (curly: every layer with it; dab: impressionist textured strokes), stacked and labelled.
#   bench/brush_swatches.sh BUILD_DIR OUT.png [WxH]
set -euo pipefail
build=$1
out=$2
size=${3:-240x180}
here=$(cd "$(dirname "$0")" && pwd)
photo=/usr/share/doc/opencv-doc/examples/data/fruits.jpg
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
items=()
for brush in flat round knife; do
  printf '{"curly": {"layers": [{"brushes": "%s"}, {"brushes": "%s"}, {"brushes": "%s"}]}}\n' \
    "$brush" "$brush" "$brush" > "$work/$brush.json"
  "$build/impasto" paint "$photo" "$work/$brush.png" --size "$size" --quiet --brush-dir "$here/brushes" \
    --config "$work/$brush.json"
  items+=("$brush (curly)=$work/$brush.png")
done
echo '{"impressionist": {"brushes": "dab", "radiusMin": 3, "radiusMax": 4, "spacingPx": 3}}' > "$work/dab.json"
"$build/impasto" paint "$photo" "$work/dab.png" --size "$size" --quiet --style impressionist \
  --brush-dir "$here/brushes" --config "$work/dab.json"
items+=("dab (impressionist)=$work/dab.png")
"$build/tests/impasto_make_brushes" --sheet "$out" "${items[@]}"
echo "wrote $out"
