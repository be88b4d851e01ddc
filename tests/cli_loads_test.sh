#!/usr/bin/env bash
# The command loads only what its input needs: a JPEG still painted to a PNG never loads OpenImageIO or
# the media module (libpng and libjpeg serve it), a video does load the module and OpenCV's video I/O;
# neither loads the window of impasto view (its module, GLFW), which `impasto view` does load.
#   tests/cli_loads_test.sh BUILD_DIR
set -euo pipefail
build=$1
data=/usr/share/doc/opencv-doc/examples/data
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
loaded() {  # the shared objects the dynamic loader opened for the command "$@"
  LD_DEBUG=files LD_DEBUG_OUTPUT="$out/ld" "$@" >/dev/null || [ -n "${MAY_FAIL:-}" ]
  cat "$out"/ld.* | grep -o 'file=[^ ]*' | sort -u
  rm -f "$out"/ld.*
}
still=$(loaded "$build/impasto" paint "$data/fruits.jpg" "$out/fruits.png" --size 160x120 --quiet)
[[ -s "$out/fruits.png" ]] || { echo "FAIL: the still was not painted"; exit 1; }
for lib in libOpenImageIO libimpasto_media libopencv_videoio libopencv_imgcodecs libavcodec libgdal libimpasto_view \
           libglfw; do
  if grep -q "$lib" <<<"$still"; then echo "FAIL: painting a JPEG still loaded $lib"; exit 1; fi
done
echo "still: $(grep -c . <<<"$still") shared objects, none of OpenImageIO, videoio, imgcodecs, FFmpeg, GDAL, GLFW"
clip=$(loaded "$build/impasto" paint "$data/vtest.avi" "$out/clip_%03d.png" --size 160x120 --frames 2 --quiet)
[[ -s "$out/clip_001.png" ]] || { echo "FAIL: the clip was not painted"; exit 1; }
for lib in libimpasto_media libopencv_videoio; do
  grep -q "$lib" <<<"$clip" || { echo "FAIL: painting a video did not load $lib"; exit 1; }
done
for lib in libimpasto_view libglfw; do
  if grep -q "$lib" <<<"$clip"; then echo "FAIL: painting a video loaded $lib"; exit 1; fi
done
echo "clip: $(grep -c . <<<"$clip") shared objects, the media module among them"
if [ -f "$build/libimpasto_view.so" ]; then
  # Without a display the window cannot open (exit 1), after the module and GLFW have loaded.
  view=$(MAY_FAIL=1 loaded env -u DISPLAY -u WAYLAND_DISPLAY "$build/impasto" view "$data/fruits.jpg" --size 160x120 2>/dev/null)
  for lib in libimpasto_view libglfw; do
    grep -q "$lib" <<<"$view" || { echo "FAIL: impasto view did not load $lib"; exit 1; }
  done
  echo "view: $(grep -c . <<<"$view") shared objects, the window module and GLFW among them"
fi
