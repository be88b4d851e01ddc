#!/usr/bin/env bash
# The curly style's CPU stages alone (tracking, warping, tracing with the quads) over a clip, with the
# tensor field from the CPU reference so that no driver runs: per-frame and median milliseconds, or,
# with --callgrind, instruction counts (single-threaded, repeatable to a few in a million), which judge
# a change where wall time on a shared machine cannot.
# --gpu-references models a GPU that makes the tracer's reference images as well, and --gpu-harris one
# that makes the tracker's Harris response, so that only the corners' selection from it is timed (in
# tracking, FeatureTracker::setCorners); --host-field models a CPU driver, whose host makes the tensor
# field beside the tracking (HostTensorField, timed as tensor_field) and whose tracer makes its own
# reference images; the flags go to impasto_cpu_stages.
#   bench/cpu_stages.sh [BUILD_DIR] [SIZE] [FRAMES] [--callgrind] [--gpu-references] [--gpu-harris] [--host-field]
#   e.g. bench/cpu_stages.sh build/release 1024x768 12 --callgrind
set -euo pipefail
source "$(dirname "$0")/cpu_bench.sh"
prepare_clip cpu_stages impasto_cpu_stages 12 "$@"
run_tool 'HostTensorField::compute|FeatureTracker::track|FeatureTracker::setCorners|SceneCutDetector::histogram|warpAnchors|CurlyStrokeSet::advance|CurlyStrokeSet::prepareReferences|makeReferences|copyReferences|buildQuads|CurlyStrokeSet::drawable' \
  '(instructions from frame 1 on, one thread; inclusive, so makeReferences is within CurlyStrokeSet::prepareReferences, which runs beside the tracking)'
