#!/usr/bin/env bash
# Regenerates docs/performance.md and its plots docs/performance/*.svg: run time against
# error for every knob that trades accuracy for speed, with the anchors (GUDHI 3.7.1, Hera,
# POT) timed on the same inputs in the same run (bench/performance/). Release build in its
# own build dir; real inputs from ../shared/data when present, seeded synthetic ones always.
# Needs libgudhi-dev, libhera-dev, libboost-dev, python3-pot and python3-gudhi (Debian's
# /usr/bin/python3). Takes about 2.5 minutes of CPU (3.5-6.5 minutes of wall time on the
# shared, loaded 2-core machine; half of it Hera), plus the first build (~1 min).
#
# Usage: bash scripts/performance.sh [build-dir]         (default build-perf)
# Env:   PERF_JOBS (2), FORCESCAPE_SHARED_DATA (../shared/data).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD="${1:-build-perf}"
cmake -S bench/performance -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD" -j"${PERF_JOBS:-2}" --target bench_performance_tables
out=docs/performance.md
figs=docs/performance
tmp="$out.tmp"
mkdir -p "$figs"
t0=$(date +%s)
"$BUILD/bench_performance_tables" "${FORCESCAPE_SHARED_DATA:-$PWD/../shared/data}" "$figs" performance/ > "$tmp"
t1=$(date +%s)
{
  cat "$tmp"
  echo "Wall time of the benchmark: $(( (t1 - t0) / 60 )) min $(( (t1 - t0) % 60 )) s (load average $(cut -d' ' -f1-3 /proc/loadavg) at the end)."
  echo
  echo "Machine: $(nproc) cores, $(uname -srm); generated $(date -u +%Y-%m-%dT%H:%MZ) by scripts/performance.sh."
} > "$out"
rm -f "$tmp"
echo "wrote $out and $figs/*.svg ($(( t1 - t0 )) s)"
