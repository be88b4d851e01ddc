#!/usr/bin/env bash
# How far a change to the bump-lit stroke shader moves the look: paints fruits, baboon and building
# (curly, 1024x768) with a reference binary and with this build, says whether each pair is byte-identical,
# and prints the mean dE76 (OpenCV Lab) between them.
#   bench/relief_look.sh BUILD_DIR REF_IMPASTO
#   e.g. bench/relief_look.sh build/release /tmp/relief_ref/impasto
set -euo pipefail
build=${1:?usage: relief_look.sh BUILD_DIR REF_IMPASTO}
ref=${2:?usage: relief_look.sh BUILD_DIR REF_IMPASTO}
data=/usr/share/doc/opencv-doc/examples/data
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
g++ -O2 -std=c++20 -w "$(dirname "$0")/lab_diff.cpp" -o "$tmp/lab_diff" $(pkg-config --cflags --libs opencv4)
for photo in fruits baboon building; do
  "$ref" paint "$data/$photo.jpg" "$tmp/ref_$photo.png" --style curly --size 1024x768 >/dev/null 2>&1
  "$build/impasto" paint "$data/$photo.jpg" "$tmp/new_$photo.png" --style curly --size 1024x768 >/dev/null 2>&1
  if cmp -s "$tmp/ref_$photo.png" "$tmp/new_$photo.png"; then same="byte-identical"; else same="differs"; fi
  printf '%-9s %-15s %s\n' "$photo" "$same" "$("$tmp/lab_diff" "$tmp/ref_$photo.png" "$tmp/new_$photo.png")"
done
