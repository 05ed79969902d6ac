#!/usr/bin/env bash
# Sanitizer run (CI, gating): the whole test suite built with AddressSanitizer
# (+ LeakSanitizer) and UndefinedBehaviorSanitizer (plus float-cast-overflow, which GCC's
# -fsanitize=undefined would leave out), with clang, in its own build dir. Any report
# stops the process that triggered it (halt_on_error) and fails the run, also when the
# test that ran it expected a non-zero exit: every report is written to
# $BUILD/sanitizer-reports/ and the run fails if that folder is not empty at the end.
#
# Usage: bash scripts/sanitize.sh [build-dir]        (default build-asan)
# Env:   FORCESCAPE_REQUIRE_ORACLES, FORCESCAPE_REQUIRE_DATA (default 1: a missing oracle or
#        ../shared/data file fails its test, tests/support/require.hpp),
#        SANITIZE_JOBS (nproc), SANITIZE_CTEST_ARGS (extra ctest arguments, e.g. "-R stress"),
#        SANITIZE_TIMEOUT (per-test timeout in s, default 900),
#        SANITIZE_OPT (optimisation flags, default "-O1 -g1": a third less build time than
#        -O2 -g, line tables are enough for symbolised reports),
#        SANITIZE_EXCLUDE (ctest -E regex of tests not run sanitized, default below),
#        SANITIZE_NICE (0): nice level of the build and the tests,
#        SANITIZE_CXX / SANITIZE_CC (default: the newest clang-18..15 found, else c++/cc).
# What is left out and why: docs/fuzzing.md, "Sanitizer suite".
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD="${1:-build-asan}"
JOBS="${SANITIZE_JOBS:-$(nproc)}"
OPT="${SANITIZE_OPT:--O1 -g1}"
NICE=(nice -n "${SANITIZE_NICE:-0}")
# Left out: oracle-speed comparisons only (timing of our code against GUDHI/Hera under
# ASan measures the sanitizer, not us). Every reader, engine, DEM, pipeline and CLI
# test runs.
# Left out: the 10^4-point distance test (minutes under ASan), and the tests that cap the
# address space (RLIMIT_AS / ulimit -v) to provoke out-of-memory: ASan reserves terabytes of
# shadow memory at start, so under a cap it cannot even start (every report of the first
# run at 062fd18 was of that kind). And CliBudget.*, which compares the memory budget's
# estimate with the measured peak RSS: ASan's redzones and quarantine raise the peak
# (44 bytes a pixel against 36 in the Release build), so it would measure the sanitizer.
EXCLUDE="${SANITIZE_EXCLUDE:-LargeConsecutiveFramesCertifiedAndFast|^OutOfMemory\.|^CliBudget\.|^cli_hostile_inputs\$}"

# Compiler: clang (the fuzzers' compiler too) when there is one. GCC's -fsanitize=null
# (part of undefined) implies -fno-delete-null-pointer-checks, under which a function's
# address is no longer a constant expression: cli/main.cpp's static_assert over its
# command table (`c.run == nullptr`) does not compile with it.
if [[ -z "${SANITIZE_CXX:-}" ]]; then
  for v in 18 17 16 15; do
    if command -v "clang++-$v" >/dev/null; then SANITIZE_CXX="clang++-$v"; SANITIZE_CC="clang-$v"; break; fi
  done
fi
export CXX="${SANITIZE_CXX:-c++}" CC="${SANITIZE_CC:-cc}"
# A build dir configured with another compiler cannot be reconfigured in place.
if [[ -f "$BUILD/CMakeCache.txt" ]] &&
   ! grep -qx "CMAKE_CXX_COMPILER:[A-Z]*=$(command -v "$CXX")" "$BUILD/CMakeCache.txt"; then
  echo "sanitize: $BUILD was configured with another compiler; starting it afresh"
  rm -rf "$BUILD"
fi

t0=$(date +%s)
cmake -S . -B "$BUILD" -DFORCESCAPE_SANITIZE=address,undefined,float-cast-overflow \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$OPT -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="$OPT -DNDEBUG" \
  -DFORCESCAPE_BUILD_BENCH=OFF -DFORCESCAPE_BUILD_TESTS=ON >/dev/null
"${NICE[@]}" cmake --build "$BUILD" -j"$JOBS"
t1=$(date +%s)
echo "sanitize: build $((t1 - t0)) s; CPU time of the shell and of its children (user, system):"
times

# Suppressions: only for system libraries we do not own, each with why; anything in
# forcescape code is a finding.
SUPP="$PWD/$BUILD/lsan.supp"
cat > "$SUPP" <<'SUPP_EOF'
# HDF5 1.10.8 (Debian's libhdf5-103): one block of its free lists (H5FL, 104 bytes) not
# released by H5_term_library at exit, seen once in six sanitized runs of
# CliRun.KilledHalfwayAndResumedGivesTheSameStore, the test that polls a store while
# another process writes it (HDF5 does not support that without SWMR; the test catches
# the failed reads). The stack ends inside libhdf5 (built without frame pointers), so
# only the library can be named. The one kind of HDF5 memory that is ours to free
# (variable-length strings read back) is freed on every path in pipeline/src/store.cpp,
# also when a read fails; ids left open are closed by H5_term_library before the check.
leak:libhdf5_serial.so
SUPP_EOF
REPORTS="$PWD/$BUILD/sanitizer-reports"
rm -rf "$REPORTS"
mkdir -p "$REPORTS"
# The symbolizer of the sanitizers' LLVM (llvm-16): reports name functions and lines.
for v in 16 15 18 17 14; do
  if [[ -x /usr/lib/llvm-$v/bin/llvm-symbolizer ]]; then export ASAN_SYMBOLIZER_PATH=/usr/lib/llvm-$v/bin/llvm-symbolizer; break; fi
done
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:abort_on_error=0:detect_stack_use_after_return=1:strict_string_checks=1:check_initialization_order=1:log_path=$REPORTS/asan:log_exe_name=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:log_path=$REPORTS/ubsan:log_exe_name=1"
export LSAN_OPTIONS="suppressions=$SUPP:print_suppressions=0"
# Python oracles (python3-gudhi, cv2, ...) are not sanitized: they must not inherit the
# ASan runtime through LD_PRELOAD; the tests run our sanitized executables themselves.
# A missing oracle or ../shared/data file is a failure here too, as in CI (.ci/run);
# FORCESCAPE_REQUIRE_ORACLES=0 / FORCESCAPE_REQUIRE_DATA=0 let those tests skip instead.
export FORCESCAPE_REQUIRE_ORACLES="${FORCESCAPE_REQUIRE_ORACLES:-1}"
export FORCESCAPE_REQUIRE_DATA="${FORCESCAPE_REQUIRE_DATA:-1}"
read -r -a extra <<< "${SANITIZE_CTEST_ARGS:-}"
rc=0
"${NICE[@]}" ctest --test-dir "$BUILD" --output-on-failure -j"$JOBS" --timeout "${SANITIZE_TIMEOUT:-900}" \
  -E "$EXCLUDE" "${extra[@]}" || rc=$?
t2=$(date +%s)
echo "sanitize: tests $((t2 - t1)) s (excluded: $EXCLUDE); CPU time so far:"
times
if [[ -n "$(ls -A "$REPORTS")" ]]; then
  echo "sanitize: sanitizer reports (also from processes whose test expected a failure):"
  for f in "$REPORTS"/*; do
    echo "---- $f"
    head -60 "$f"
  done
  rc=1
fi
if ((rc)); then
  echo "sanitize: FAILED" >&2
  exit "$rc"
fi
echo "sanitize: green (build $((t1 - t0)) s, tests $((t2 - t1)) s)"
