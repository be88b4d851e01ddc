#!/usr/bin/env bash
# The standard benchmark: both styles on vtest.avi (with the peers on the same frames) and on a virtual
# camera over fruits.jpg, at the papers' sizes plus 640x360 (the G'MIC figure's size) and 1920x1080.
# Writes OUT_DIR/bench.json and a chart per size, OUT_DIR/bench_WxH.svg, and prints the table.
#   bench/standard.sh [BUILD_DIR] [OUT_DIR]      e.g. bench/standard.sh build/release bench-out
set -euo pipefail
build=${1:-build/release}
out=${2:-bench-out}
data=/usr/share/doc/opencv-doc/examples/data
mkdir -p "$out"
"$build/impasto" bench "$data/vtest.avi" --known-motion "$data/fruits.jpg" \
  --size 640x360 --size 640x480 --size 1024x768 --size 1440x1050 --size 1920x1080 \
  --frames 10 --warmup 2 --peer-frames 2 --json "$out/bench.json" --svg "$out/bench.svg"
