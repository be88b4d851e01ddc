#!/usr/bin/env bash
# The frame budget's three ratios, for several impasto binaries run in turn ROUNDS times (the machine
# is shared and whole runs drift, so binaries alternate), each round the same bench command:
#   impasto bench vtest.avi --style both --size 640x480 --size 1024x768 --frames 8 --warmup 2 --peers off
# Per binary, the medians over the rounds of: the impressionist frame / the curly frame at 640x480
# (total against total, each round's own ratio), the curly CPU stages (tracking + warping + tracing)
# at 1024x768, and the painting / the mask-only draw at both sizes; and the frames' totals.
#   bench/frame_budget.sh ROUNDS IMPASTO...
#   e.g. bench/frame_budget.sh 4 /tmp/ref/impasto build/release/impasto
set -euo pipefail
rounds=${1:?usage: frame_budget.sh ROUNDS IMPASTO...}
shift
[ $# -ge 1 ] || { echo "usage: frame_budget.sh ROUNDS IMPASTO..." >&2; exit 2; }
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
clip=/usr/share/doc/opencv-doc/examples/data/vtest.avi
for round in $(seq "$rounds"); do
  i=0
  for bin in "$@"; do
    "$bin" bench "$clip" --style both --size 640x480 --size 1024x768 --frames 8 --warmup 2 --peers off --quiet \
      --json "$dir/$i.$round.json" >/dev/null
    i=$((i + 1))
  done
done
python3 - "$dir" "$rounds" "$@" <<'PY'
import json, statistics as st, sys
folder, rounds, binaries = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
print(f"{'binary':36s} {'n':>2s} {'curly':>6s} {'impr.':>6s} {'impr/curly':>10s} {'CPU 1024':>8s} "
      f"{'paint/mask 640':>14s} {'1024':>6s}")
for i, b in enumerate(binaries):
    rows = []
    for r in range(1, rounds + 1):
        runs = {(x["style"], x["width"]): x for x in json.load(open(f"{folder}/{i}.{r}.json"))["runs"]}
        med = lambda style, w, stage: runs[(style, w)]["summary"]["median_ms"][stage]
        curly, impr = med("curly", 640, "total"), med("impressionist", 640, "total")
        cpu = sum(med("curly", 1024, s) for s in ("tracking", "warping", "tracing"))
        lit = [med("curly", w, "painting") / runs[("curly", w)]["mask_draw_ms"] for w in (640, 1024)]
        rows.append((curly, impr, impr / curly, cpu, lit[0], lit[1]))
    m = [st.median(col) for col in zip(*rows)]
    print(f"{b:36s} {len(rows):2d} {m[0]:6.1f} {m[1]:6.1f} {m[2]:10.2f} {m[3]:8.1f} {m[4]:14.3f} {m[5]:6.3f}")
PY
