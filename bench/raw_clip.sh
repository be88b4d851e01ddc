# Sourced by the CPU bench scripts (cpu_stages.sh, impressionist_mesh.sh): checks their common arguments
# and writes the clip's first frames as the bench sees them (area-resized RGB) to $out/frames.rgb.
# Sets build, frames, mode, tool, w, h and out (a temporary folder, removed on exit).
#   raw_clip NAME TOOL DEFAULT_FRAMES "$@"
raw_clip() {
  local name=$1 binary=$2 default_frames=$3
  shift 3
  build=${1:-build/release}
  local size=${2:-1024x768}
  frames=${3:-$default_frames}
  mode=${4:-}
  tool="$build/tests/$binary"
  [[ -x "$tool" ]] || { echo "$name: $tool is missing: build the tests first (cmake --build --preset release)" >&2; exit 1; }
  [[ "$size" =~ ^([0-9]+)x([0-9]+)$ ]] || { echo "$name: size must be WxH, not $size" >&2; exit 2; }
  w=${BASH_REMATCH[1]}
  h=${BASH_REMATCH[2]}
  if [[ "$mode" == --callgrind ]]; then
    command -v valgrind >/dev/null || { echo "$name: valgrind is not installed (apt-get install valgrind)" >&2; exit 1; }
  fi
  out=$(mktemp -d)
  trap 'rm -rf "$out"' EXIT
  ffmpeg -loglevel error -i /usr/share/doc/opencv-doc/examples/data/vtest.avi -vf "scale=$w:$h:flags=area" \
    -frames:v "$frames" -f rawvideo -pix_fmt rgb24 "$out/frames.rgb"
}
