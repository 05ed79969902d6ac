#!/usr/bin/env bash
# Regenerates docs/performance.md: run time against error for every knob that trades
# accuracy for speed (bench/performance/performance_tables.cpp). Release build in its own
# build dir; real inputs from ../shared/data when present, seeded synthetic ones always.
#
# Usage: bash scripts/performance.sh [build-dir]         (default build-perf)
# Env:   PERF_JOBS (2), FORCESCAPE_SHARED_DATA (../shared/data).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD="${1:-build-perf}"
cmake -S bench/performance -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD" -j"${PERF_JOBS:-2}" --target bench_performance_tables
out=docs/performance.md
tmp="$out.tmp"
"$BUILD/bench_performance_tables" "${FORCESCAPE_SHARED_DATA:-$PWD/../shared/data}" > "$tmp"
{
  cat "$tmp"
  echo "Machine: $(nproc) cores, $(uname -srm); generated $(date -u +%Y-%m-%dT%H:%MZ) by scripts/performance.sh."
} > "$out"
rm -f "$tmp"
echo "wrote $out"
