#!/usr/bin/env bash
# A host engine can use an installed Impasto with nothing but the install: `cmake --install` into a
# fresh prefix, then
#   - the prefix holds the public headers only, each compiling alone with only the Vulkan headers,
#     and libimpasto.so exports impasto:: symbols only (no OpenCV, no standard-library or other
#     instantiations) and loads none of the tools' libraries (image and video codecs, OpenImageIO);
#   - tests/consumer builds with find_package(impasto) and runs;
#   - the same main.cpp builds with plain `c++ $(pkg-config --cflags --libs impasto)` and runs;
#   - the first ```cpp block of README "Use it from your engine" compiles against the installed headers.
# Neither build can see src/ or OpenCV, OpenImageIO, glm, nlohmann_json through Impasto.
# Usage: install_consume_test.sh BUILD_DIR SOURCE_DIR [CMAKE [GENERATOR [CXX]]]
set -euo pipefail
build=$(cd "$1" && pwd)
src=$(cd "$2" && pwd)
cmake=${3:-cmake}
generator=${4:-}
cxx=${5:-c++}
fail() { echo "FAIL: $*" >&2; exit 1; }

work=$build/install_consume_test
prefix=$work/prefix
rm -rf "$work"
mkdir -p "$work"

echo "== cmake --install $build --prefix $prefix"
"$cmake" --install "$build" --prefix "$prefix" >"$work/install.log" || { cat "$work/install.log"; fail "cmake --install"; }

echo "== the installed headers are the public ones only"
expected=$'include/impasto/export.hpp\ninclude/impasto/image_ref.hpp\ninclude/impasto/impasto.hpp\ninclude/impasto/post_process.hpp'
actual=$(cd "$prefix" && find include -type f | LC_ALL=C sort)
[ "$actual" = "$expected" ] || fail "installed headers differ from the public API:"$'\n'"$actual"
[ -x "$prefix/bin/impasto" ] || fail "the impasto command is not installed"
for header in $actual; do
    "$cxx" -std=c++17 -fsyntax-only -x c++ -I "$prefix/include" "$prefix/$header" ||
        fail "$header does not compile alone with only the Vulkan headers"
done
echo "each header compiles alone"

lib=$(find "$prefix" -name libimpasto.so -print -quit)
[ -n "$lib" ] || fail "no libimpasto.so under $prefix"
libdir=$(dirname "$lib")
[ -z "$(find "$prefix" -name 'libimpasto.a')" ] || fail "the internal static library was installed"
soname=$(readelf -d "$lib" | sed -n 's/.*(SONAME).*\[\(.*\)\]/\1/p')
if [ -z "$soname" ] || [ ! -e "$libdir/$soname" ]; then fail "libimpasto.so has no soname, or $soname is not installed"; fi

# A sanitizer build's library needs its runtime first in the process: the consumers are built with it.
sanitize=()
readelf -d "$lib" | grep -q 'NEEDED.*libasan' && sanitize+=(-fsanitize=address)
readelf -d "$lib" | grep -q 'NEEDED.*libubsan' && sanitize+=(-fsanitize=undefined)

echo "== $soname exports Impasto's API and nothing else"
nm -D --defined-only -C "$lib" >"$work/exports.txt"
grep -q 'impasto::PostProcess::create(' "$work/exports.txt" || { cat "$work/exports.txt"; fail "impasto::PostProcess::create is not exported"; }
if grep -q 'cv::' "$work/exports.txt"; then grep 'cv::' "$work/exports.txt" | head -20; fail "OpenCV symbols are re-exported"; fi
others=$(grep -v ' impasto::' "$work/exports.txt" || true)
[ -z "$others" ] || { echo "$others" | head -20; fail "symbols outside the impasto namespace are exported"; }
echo "$(wc -l <"$work/exports.txt") symbols, all impasto::"

echo "== $soname loads the core's libraries only"
ldd "$lib" >"$work/ldd.txt"
loaded=$(wc -l <"$work/ldd.txt")
[ "$loaded" -le 32 ] || { cat "$work/ldd.txt"; fail "libimpasto.so loads $loaded libraries (at most 32)"; }
if grep -E 'OpenImageIO|libav(codec|format|util)|libswscale|gdal|hdf5|x264|opencv_(videoio|imgcodecs)' "$work/ldd.txt"; then
    fail "libimpasto.so loads a tool's library"
fi
# The core tracks and measures flow itself (src/track/): OpenCV's video module, and the dnn, calib3d and
# protobuf that Debian's build of it pulls in, stay with the tools.
if grep -E 'opencv_(video|dnn|calib3d)\.|protobuf' "$work/ldd.txt"; then
    fail "libimpasto.so loads OpenCV's video module or what it needs"
fi
echo "$loaded libraries"

echo "== the packages mention none of Impasto's private dependencies"
mapfile -t pkgfiles < <(find "$prefix" -name 'impasto*.cmake' -o -name impasto.pc)
[ ${#pkgfiles[@]} -ge 5 ] || fail "the CMake package or impasto.pc is missing: ${pkgfiles[*]}"
if grep -il 'opencv\|openimageio\|glm\|nlohmann' "${pkgfiles[@]}"; then fail "a package file names a private dependency"; fi

echo "== find_package(impasto): configure, build and run tests/consumer"
gen_args=()
[ -n "$generator" ] && gen_args=(-G "$generator")
"$cmake" -S "$src/tests/consumer" -B "$work/consumer-build" "${gen_args[@]}" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_CXX_FLAGS="${sanitize[*]}" -DCMAKE_PREFIX_PATH="$prefix" >"$work/consumer-configure.log" \
  || { cat "$work/consumer-configure.log"; fail "configuring tests/consumer"; }
found=$(sed -n 's/^impasto_DIR:PATH=//p' "$work/consumer-build/CMakeCache.txt")
[[ $found == "$prefix"/* ]] || fail "find_package(impasto) found $found, not the fresh install"
"$cmake" --build "$work/consumer-build" || fail "building tests/consumer"
consumer=$work/consumer-build/impasto_consumer
if readelf -d "$consumer" | grep -i 'NEEDED.*\(opencv\|OpenImageIO\)'; then fail "the consumer links Impasto's private dependencies"; fi
"$consumer" || fail "the CMake consumer"

echo "== pkg-config: c++ main.cpp \$(pkg-config --cflags --libs impasto)"
export PKG_CONFIG_PATH=$libdir/pkgconfig
flags=$(pkg-config --cflags --libs impasto) || fail "pkg-config impasto"
echo "pkg-config --cflags --libs impasto: $flags"
# shellcheck disable=SC2086  # the flags are words
c++ -Wall -Wextra -Werror "${sanitize[@]}" -o "$work/consumer_pkgconfig" "$src/tests/consumer/main.cpp" $flags -Wl,-rpath,"$libdir" \
  || fail "building main.cpp with pkg-config's flags"
"$work/consumer_pkgconfig" || fail "the pkg-config consumer"

echo "== README \"Use it from your engine\": the C++ example compiles against the installed headers"
awk '/^## Use it from your engine/{s=1;next} /^## /{s=0} s&&!done&&/^```cpp/{b=1;next} b&&/^```/{b=0;done=1} b' \
  "$src/README.md" >"$work/readme_example.cpp"
[ -s "$work/readme_example.cpp" ] || fail "README has no \`\`\`cpp block under \"## Use it from your engine\""
# shellcheck disable=SC2046
c++ -std=c++17 -Wall -Wextra -Werror -Wno-missing-field-initializers -c "$work/readme_example.cpp" \
  -o "$work/readme_example.o" $(pkg-config --cflags impasto) || fail "the README example does not compile"

echo "== the installed command loads its own media module, not the build tree's"
[ -f "$prefix/lib/impasto/libimpasto_media.so" ] || fail "lib/impasto/libimpasto_media.so is not installed"
LD_DEBUG=files "$prefix/bin/impasto" paint /usr/share/doc/opencv-doc/examples/data/fruits.jpg "$work/still.tif" \
  --size 64x48 --quiet 2>"$work/ld_debug.txt" || { tail -5 "$work/ld_debug.txt"; fail "the installed command painting a TIFF"; }
grep -q "file=$prefix/lib/impasto/libimpasto_media.so" "$work/ld_debug.txt" \
  || { grep libimpasto_media "$work/ld_debug.txt" | head -3; fail "the installed command did not load the installed media module"; }

echo "install and consume: OK"
