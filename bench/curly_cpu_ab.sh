#!/usr/bin/env bash
# The curly style's CPU stages (tracking, warping, tracing) of two builds side by side: ROUNDS rounds,
# each running `impasto bench` on vtest (FRAMES frames after 2 of warm-up, no peers) with the old build,
# then the new, then the driverless tool (bench/cpu_stages.sh's, 12 frames) with each; alternating
# keeps the machine's load alike for both. Prints the median over the rounds of each run's medians.
#   bench/curly_cpu_ab.sh OLD_BUILD NEW_BUILD [ROUNDS] [SIZE] [FRAMES]
#   e.g. bench/curly_cpu_ab.sh /work/main/build/release build/release 5 1024x768 8
set -euo pipefail
old=$1 new=$2 rounds=${3:-5} size=${4:-1024x768} frames=${5:-8}
[[ "$size" =~ ^([0-9]+)x([0-9]+)$ ]] || { echo "curly_cpu_ab: size must be WxH, not $size" >&2; exit 2; }
w=${BASH_REMATCH[1]} h=${BASH_REMATCH[2]}
clip=/usr/share/doc/opencv-doc/examples/data/vtest.avi
for b in "$old" "$new"; do
  [[ -x "$b/impasto" && -x "$b/tests/impasto_cpu_stages" ]] || { echo "curly_cpu_ab: build $b first" >&2; exit 1; }
done
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
ffmpeg -loglevel error -i "$clip" -vf "scale=$w:$h:flags=area" -frames:v 12 -f rawvideo -pix_fmt rgb24 "$out/frames.rgb"
for ((r = 0; r < rounds; ++r)); do
  for side in old new; do
    b=$old
    [[ $side == new ]] && b=$new
    "$b/impasto" bench "$clip" --style curly --size "$size" --frames "$frames" --warmup 2 --peers off --quiet \
      --json "$out/$side.$r.json" >/dev/null
    "$b/tests/impasto_cpu_stages" "$out/frames.rgb" "$w" "$h" 12 2>/dev/null | tail -1 >"$out/$side.$r.txt"
  done
done
python3 - "$out" "$rounds" <<'EOF'
import json, re, statistics, sys
out, rounds = sys.argv[1], int(sys.argv[2])
stages = ["tracking", "warping", "tracing"]
def bench(side, r):
    m = json.load(open(f"{out}/{side}.{r}.json"))["runs"][0]["summary"]["median_ms"]
    return [m[s] for s in stages]
def tool(side, r):
    line = open(f"{out}/{side}.{r}.txt").read()
    return [float(re.search(rf"\b{s} ([0-9.]+)", line).group(1)) for s in stages]
for name, get in (("impasto bench", bench), ("cpu_stages tool", tool)):
    print(f"{name}: median over {rounds} rounds of the per-run medians (ms)")
    print(f"  {'':4} " + " ".join(f"{s:>9}" for s in stages + ["sum"]))
    for side in ("old", "new"):
        runs = [get(side, r) for r in range(rounds)]
        cols = [statistics.median(c) for c in zip(*runs)] + [statistics.median(sum(x) for x in runs)]
        print(f"  {side:4} " + " ".join(f"{c:9.1f}" for c in cols))
EOF
