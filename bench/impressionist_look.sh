#!/usr/bin/env bash
# How far a change to the impressionist analysis moves the painting: paints fruits, baboon and building
# (640x480 stills) and the first frames of vtest.avi (640x480) with a reference binary and with this
# build, says whether each pair is byte-identical, and prints the dE76 (OpenCV Lab) between them.
#   bench/impressionist_look.sh BUILD_DIR REF_IMPASTO [FRAMES]
#   e.g. bench/impressionist_look.sh build/release /work/main/build/release/impasto 6
set -euo pipefail
build=${1:?usage: impressionist_look.sh BUILD_DIR REF_IMPASTO [FRAMES]}
ref=${2:?usage: impressionist_look.sh BUILD_DIR REF_IMPASTO [FRAMES]}
frames=${3:-6}
data=/usr/share/doc/opencv-doc/examples/data
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
g++ -O2 -std=c++20 -w "$(dirname "$0")/lab_diff.cpp" -o "$tmp/lab_diff" $(pkg-config --cflags --libs opencv4)
compare() {
  if cmp -s "$1" "$2"; then same="byte-identical"; else same="differs"; fi
  printf '%-12s %-15s %s\n' "$3" "$same" "$("$tmp/lab_diff" "$1" "$2")"
}
for photo in fruits baboon building; do
  "$ref" paint "$data/$photo.jpg" "$tmp/ref_$photo.png" --style impressionist --size 640x480 --quiet
  "$build/impasto" paint "$data/$photo.jpg" "$tmp/new_$photo.png" --style impressionist --size 640x480 --quiet
  compare "$tmp/ref_$photo.png" "$tmp/new_$photo.png" "$photo"
done
"$ref" paint "$data/vtest.avi" "$tmp/ref_%03d.png" --style impressionist --size 640x480 --frames "$frames" --quiet
"$build/impasto" paint "$data/vtest.avi" "$tmp/new_%03d.png" --style impressionist --size 640x480 --frames "$frames" --quiet
for ((i = 0; i < frames; i++)); do
  f=$(printf '%03d' "$i")
  compare "$tmp/ref_$f.png" "$tmp/new_$f.png" "vtest $f"
done
