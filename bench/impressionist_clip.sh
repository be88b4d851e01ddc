#!/usr/bin/env bash
# The impressionist style over a clip at one size: strokes per frame (every 10th, plus added / deleted /
# pushed out) and per-stage medians (flow, triangulation + add + delete, clipping, orientation, colour,
# painting), from one `impasto paint --timings` run.
#   bench/impressionist_clip.sh [BUILD_DIR] [CLIP] [SIZE] [FRAMES]
#   e.g. bench/impressionist_clip.sh build/release /usr/share/doc/opencv-doc/examples/data/vtest.avi 640x480 100
set -euo pipefail
build=${1:-build/release}
clip=${2:-/usr/share/doc/opencv-doc/examples/data/vtest.avi}
size=${3:-640x480}
frames=${4:-100}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$build/impasto" paint "$clip" "$out/painted.mp4" --style impressionist --size "$size" --frames "$frames" \
  --quiet --timings "$out/timings.json"
python3 - "$out/timings.json" <<'PY'
import json, statistics, sys
t = json.load(open(sys.argv[1]))
frames = t["frames"]
print("frame  strokes")
for f in frames:
    if f["index"] % 10 == 0 or f["index"] == len(frames) - 1:
        print(f"{f['index']:5d}  {f['strokes']:7d}")
counts = [f["strokes"] for f in frames]
print(f"strokes: first {counts[0]}, mean {statistics.mean(counts):.0f}, max {max(counts)}, last {counts[-1]}")
stages = sorted({s for f in frames for s in f["stages_ms"]})
warm = frames[1:] or frames  # frame 0 has no flow and pays for shader compilation
print("median ms over frames 1..: " + ", ".join(
    f"{s} {statistics.median(f['stages_ms'].get(s, 0.0) for f in warm):.1f}" for s in stages) +
    f", total {statistics.median(f['total_ms'] for f in warm):.1f}")
print(f"device: {t['device']}; {t['width']}x{t['height']}, {len(frames)} frames")
PY
