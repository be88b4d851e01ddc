#!/usr/bin/env bash
# The bump-lit painting against the mask-only draw of the same quads, for several impasto binaries
# run in turn ROUNDS times (the machine is shared and whole runs drift, so binaries alternate), on
# vtest.avi at 640x480 and 1024x768: per binary and size the medians over the rounds of the bench's
# painting, raw and mask-only figures and of painting / mask and mask / raw.
# Both draws run the same opaque-core pass and depth test, so painting / mask is what the fragment
# shader's relief and light cost over the brush mask alone.
#   bench/lit_vs_mask.sh ROUNDS IMPASTO...
#   e.g. bench/lit_vs_mask.sh 5 /tmp/ref/impasto build/release/impasto
set -euo pipefail
rounds=${1:?usage: lit_vs_mask.sh ROUNDS IMPASTO...}
shift
[ $# -ge 1 ] || { echo "usage: lit_vs_mask.sh ROUNDS IMPASTO..." >&2; exit 2; }
log=$(mktemp)
trap 'rm -f "$log"' EXIT
clip=/usr/share/doc/opencv-doc/examples/data/vtest.avi
for _ in $(seq "$rounds"); do
  for bin in "$@"; do
    "$bin" bench "$clip" --style curly --size 640x480 --size 1024x768 --frames 8 --warmup 2 --peers off 2>&1 |
      awk -v b="$bin" '/^vtest/{s=$3; p=$7; r=$8} /mask-only/{print b, s, p, r, $9}' >>"$log"
  done
done
python3 - "$log" <<'PY'
import collections, statistics as st, sys
runs = collections.defaultdict(list)
for line in open(sys.argv[1]):
    b, s, p, r, m = line.split()
    runs[(b, s)].append((float(p), float(r), float(m)))
print(f"{'binary':40s} {'size':9s} {'n':>2s} {'painting':>8s} {'raw':>6s} {'mask':>6s} {'paint/mask':>10s} {'mask/raw':>8s}")
for (b, s), v in sorted(runs.items(), key=lambda kv: (kv[0][1], kv[0][0])):
    med = lambda xs: st.median(list(xs))
    print(f"{b:40s} {s:9s} {len(v):2d} {med(p for p, _, _ in v):8.1f} {med(r for _, r, _ in v):6.1f} "
          f"{med(m for _, _, m in v):6.1f} {med(p / m for p, _, m in v):10.3f} {med(m / r for _, r, m in v):8.3f}")
PY
