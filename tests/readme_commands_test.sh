#!/usr/bin/env bash
# The README must not lie: its quick-start test command is the one .ci/run runs, and its demo
# command names files that exist.
set -euo pipefail
root=$1
readme=$root/README.md
# The fenced sh blocks of the "Quick start" section, one command each.
mapfile -t commands < <(awk '/^## Quick start/{q=1;next} /^## /{q=0} q&&/^```sh/{b=1;next} q&&/^```/{b=0} q&&b' "$readme")
[ ${#commands[@]} -eq 2 ] || { echo "expected 2 quick-start commands, found ${#commands[@]}"; exit 1; }
grep -qxF -- "${commands[1]}" "$root/.ci/run" || { echo ".ci/run does not run the README test command: ${commands[1]}"; exit 1; }
for f in $(grep -o '/usr/share/doc/opencv-doc/[^ ]*' <<<"${commands[0]}"); do
  [ -f "$f" ] || { echo "the demo input $f does not exist"; exit 1; }
done
grep -q 'tests/install_deps.sh' <<<"${commands[0]}" || { echo "the demo command does not install packages"; exit 1; }
echo "README quick start and .ci/run agree"
