#!/usr/bin/env bash
# The embedding's two latency modes side by side: per-frame record cost, CPU stages and
# latency of impasto::PostProcess at 1024x768, curly, in a host engine that owns its device (the
# host-engine test's measuring case). Usage: bench/embed_modes.sh [BUILD_DIR]   (default build/release)
set -euo pipefail
build="${1:-build/release}"
exe="$build/tests/post_process_test"
[ -x "$exe" ] || { echo "embed_modes: $exe not built (build with tests on)" >&2; exit 1; }
# Validation off: it is a measurement, and the layers' cost is not Impasto's.
IMPASTO_VALIDATION=0 "$exe" --gtest_filter='PostProcess.MeasuresRecordCostAt1024x768' | grep -v '^\[' | sed '/^$/d'
