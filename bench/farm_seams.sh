#!/usr/bin/env bash
# How seamless the farm's joins are: known-motion clips (a virtual camera over opencv-doc photos) painted
# in one process and by `impasto farm --scheduler local` in CHUNKS chunks, with each overlap and seam.
# Per variant it prints the temporal warping error's worst frame over the median of the other frames,
# the frame it is, the worst of the seams' frames (a chunk's first frame to its range's first), and the
# whole clip's error over the one-process painting's. The farm's bars: worst <= 1.5, whole <= 1.1.
# The camera paths are those of impasto_known_motion_clip (CAMERA_PATHS, default "walk slow fast"); the
# seams those of `impasto join --seam` (SEAMS, default "dissolve cut").
#   bench/farm_seams.sh [BUILD_DIR] [SIZE] [FRAMES] [CHUNKS] [OVERLAPS] [PHOTO ...]
#   e.g. bench/farm_seams.sh build/release 320x240 96 4 "0 4 8 12" fruits.jpg baboon.jpg
set -euo pipefail
build=${1:-build/release}
size=${2:-320x240}
frames=${3:-48}
chunks=${4:-4}
overlaps=${5:-0 2 4 8 12}
shift $(( $# < 5 ? $# : 5 ))
photos=("$@")
[[ ${#photos[@]} -gt 0 ]] || photos=(fruits.jpg baboon.jpg)
data=/usr/share/doc/opencv-doc/examples/data
tool="$build/tests/impasto_known_motion_clip"
[[ -x "$tool" ]] || { echo "farm_seams: $tool is missing: build the tests first (cmake --build --preset release)" >&2; exit 1; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

# eval.json [reference.json plan.json] -> "worst/median frame seams/median whole/reference"; the seams'
# frames are those from a chunk's first frame to its range's first (the dissolve and the frame after).
figures() {
  python3 - "$@" <<'PY'
import json, statistics, sys
run = json.load(open(sys.argv[1]))
errors = [f["error"] for f in run["per_frame"]]
seams = set()
if len(sys.argv) > 3:
    for c in json.load(open(sys.argv[3]))["chunks"][1:]:
        seams.update(range(max(c["first"], 1), c["begin"] + 1))
worst, at, seam_worst = 0.0, 0, 0.0
for i, e in enumerate(errors):
    ratio = e / statistics.median(errors[:i] + errors[i + 1:])
    if ratio > worst:
        worst, at = ratio, run["per_frame"][i]["index"]
    if run["per_frame"][i]["index"] in seams:
        seam_worst = max(seam_worst, ratio)
whole = run["temporal_warping_error"] / json.load(open(sys.argv[2]))["temporal_warping_error"] if len(sys.argv) > 2 else 1.0
print(f"{worst:6.2f} {at:5d} {seam_worst:6.2f} {whole:6.3f}")
PY
}

printf '%-12s %-5s %-18s %6s %5s %6s %6s\n' photo path variant worst frame seams whole
for photo in "${photos[@]}"; do
  for path in ${CAMERA_PATHS:-walk slow fast}; do
    dir="$out/${photo%.*}_$path"
    mkdir -p "$dir/one"
    "$tool" "$data/$photo" "$size" "$frames" "$path" "$dir/in_%05d.png"
    "$build/impasto" paint "$dir/in_%05d.png" "$dir/one/f_%05d.png" --quiet
    "$build/impasto" eval "$dir/in_%05d.png" "$dir/one/f_%05d.png" --json "$dir/one.json" >/dev/null
    printf '%-12s %-5s %-18s %s\n' "$photo" "$path" "one process" "$(figures "$dir/one.json" "$dir/one.json")"
    for w in $overlaps; do
      for seam in ${SEAMS:-dissolve cut}; do
        [[ $w -eq 0 && $seam == cut ]] && continue
        v="$dir/w$w"
        mkdir -p "$v"
        if [[ ! -d "$v/work" ]]; then
          "$build/impasto" farm "$dir/in_%05d.png" "$v/farm_%05d.png" --chunks "$chunks" --overlap "$w" \
            --scheduler local --work "$v/work" --quiet
        fi
        mkdir -p "$v/$seam"
        chunk_patterns=()
        for c in "$v"/work/chunk_*; do chunk_patterns+=("$c/f_%06d.png"); done
        "$build/impasto" join "$v/$seam/f_%05d.png" "${chunk_patterns[@]}" --input "$dir/in_%05d.png" --seam "$seam" --quiet
        "$build/impasto" eval "$dir/in_%05d.png" "$v/$seam/f_%05d.png" --json "$v/$seam.json" >/dev/null
        printf '%-12s %-5s %-18s %s\n' "$photo" "$path" "overlap $w $seam" "$(figures "$v/$seam.json" "$dir/one.json" "$v/work/plan.json")"
      done
    done
  done
done
