#!/usr/bin/env bash
# Sanitizer run (CI): the whole test suite built with AddressSanitizer (+ LeakSanitizer)
# and UndefinedBehaviorSanitizer, in its own build dir. Any report stops the test that
# triggered it (halt_on_error) and fails the run.
#
# Usage: bash scripts/sanitize.sh [build-dir]        (default build-asan)
# Env:   SANITIZE_JOBS (2), SANITIZE_CTEST_ARGS (extra ctest arguments, e.g. "-R stress"),
#        SANITIZE_TIMEOUT (per-test timeout in s, default 1800: sanitized code is ~3x slower).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD="${1:-build-asan}"
JOBS="${SANITIZE_JOBS:-2}"

cmake -S . -B "$BUILD" -DFORCESCAPE_SANITIZE=address,undefined \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFORCESCAPE_BUILD_BENCH=OFF -DFORCESCAPE_BUILD_TESTS=ON
cmake --build "$BUILD" -j"$JOBS"

# Leaks inside system libraries we do not own (their one-time caches) are not ours to fix;
# anything else is a finding.
SUPP="$PWD/$BUILD/lsan.supp"
cat > "$SUPP" <<'SUPP_EOF'
leak:libfontconfig
leak:libpython3
leak:libhdf5
SUPP_EOF
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:abort_on_error=0:detect_stack_use_after_return=1:strict_string_checks=1:check_initialization_order=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export LSAN_OPTIONS="suppressions=$SUPP:print_suppressions=0"
# Python oracles (python3-gudhi, cv2, ...) are not sanitized: they must not inherit the
# ASan runtime through LD_PRELOAD; the tests run our sanitized executables themselves.
read -r -a extra <<< "${SANITIZE_CTEST_ARGS:-}"
ctest --test-dir "$BUILD" --output-on-failure -j"$JOBS" --timeout "${SANITIZE_TIMEOUT:-1800}" "${extra[@]}"
