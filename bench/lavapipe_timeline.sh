#!/usr/bin/env bash
# Who holds the two cores while lavapipe paints: a perf sample of every thread every 0.25 ms over
# `impasto bench vtest.avi` (the frames one at a time, each with its raw draw, then the same frames on the
# command line's overlapped schedule), cut into 2 ms buckets. For the buckets where lavapipe works, in the
# first and the second half of its working time, the share where
#   binning alone:  its queue thread (vertices, triangle setup, binning) runs and nothing else does,
#   binning beside: that thread runs beside the CPU stages' threads,
#   rasterising:    its rasteriser threads run,
#   of which alone: ... and no thread of ours does.
# llvmpipe bins a painting on one thread and waits for its rasterisers before it bins the next, so in
# the frames one at a time the binning leaves a core idle.
#   bench/lavapipe_timeline.sh BUILD_DIR [STYLE] [SIZE]
#   e.g. bench/lavapipe_timeline.sh build/release impressionist 640x480
set -euo pipefail
build=${1:?usage: lavapipe_timeline.sh BUILD_DIR [STYLE] [SIZE]}
style=${2:-impressionist}
size=${3:-640x480}
command -v perf >/dev/null || { echo "lavapipe_timeline: perf is not installed (apt-get install linux-perf)" >&2; exit 1; }
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
perf record -q -F 4000 -o "$dir/perf.data" "$build/impasto" bench /usr/share/doc/opencv-doc/examples/data/vtest.avi \
  --style "$style" --size "$size" --frames 12 --warmup 2 --peers off --quiet >/dev/null 2>"$dir/perf.log"
perf script -i "$dir/perf.data" -F comm,tid,time,ip,dso 2>/dev/null >"$dir/samples.txt"
python3 - "$dir/samples.txt" <<'PY'
import collections, re, sys
rows = []
for line in open(sys.argv[1]):
    m = re.match(r"\s*(\S+)\s+(\d+)\s+([\d.]+):\s+\S+\s+\((.*)\)", line)
    if m: rows.append((m.group(1), int(m.group(2)), float(m.group(3)), m.group(4)))
if not rows: sys.exit("lavapipe_timeline: perf recorded no samples")
raster = {tid for comm, tid, _, _ in rows if comm.startswith('llvmpipe-')}
lvp = collections.Counter(tid for comm, tid, _, dso in rows if tid not in raster and 'libvulkan_lvp' in dso)
if not raster or not lvp: sys.exit("lavapipe_timeline: no lavapipe threads in the samples")
queue = lvp.most_common(1)[0][0]
start = rows[0][2]
buckets = collections.defaultdict(collections.Counter)
for _, tid, t, _ in rows:
    kind = 'q' if tid == queue else 'r' if tid in raster else 'o'
    buckets[int((t - start) / 0.002)][kind] += 1
busy = [k for k in sorted(buckets) if buckets[k]['q'] or buckets[k]['r']]
halves = (busy[:len(busy) // 2], busy[len(busy) // 2:])
print(f"{'half':6s} {'buckets':>7s} {'binning alone':>13s} {'binning beside':>14s} {'rasterising':>11s} {'of which alone':>14s}")
for name, part in zip(('first', 'second'), halves):
    n = len(part)
    count = lambda test: 100.0 * sum(1 for k in part if test(buckets[k])) / n
    alone = count(lambda c: c['q'] and not c['r'] and not c['o'])
    beside = count(lambda c: c['q'] and not c['r'] and c['o'])
    rast = count(lambda c: c['r'])
    rast_alone = count(lambda c: c['r'] and not c['o'])
    print(f"{name:6s} {n:7d} {alone:12.0f}% {beside:13.0f}% {rast:10.0f}% {rast_alone:13.0f}%")
PY
