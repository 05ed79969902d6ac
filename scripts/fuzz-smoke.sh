#!/usr/bin/env bash
# Fuzz smoke run (CI): builds the libFuzzer harnesses of fuzz/ with clang
# (-fsanitize=fuzzer,address,undefined) in their own build dir and runs each for a short
# time on its seed corpus (fuzz/corpus/<reader>/) plus its regression inputs
# (fuzz/regressions/<reader>/, every past finding, which are also replayed one by one
# before fuzzing starts). Fails if any harness finds a crash,
# a sanitizer report, a hang (> FUZZ_TIMEOUT s on one input) or an allocation above
# FUZZ_MALLOC_MB, and prints where the reproducer was written.
#
# Usage: bash scripts/fuzz-smoke.sh [seconds-per-fuzzer]        (default 30)
# Env:   FUZZ_BUILD (build-fuzz), FUZZ_JOBS (2), FUZZ_ONLY="dump pegs2" (a subset),
#        FUZZ_RUNS=table: each harness runs the number of inputs fuzz/smoke-runs.txt gives
#        it (the seconds are then a bound; CI), FUZZ_KEEP_WORK=1: start from the last run's
#        new inputs too (by default each run starts from the committed corpus alone),
#        FUZZ_TIMEOUT (10), FUZZ_RSS_MB (2048), FUZZ_MALLOC_MB (512), CXX/CC (clang),
#        FUZZ_FORK=1: keep fuzzing after a finding (libFuzzer -fork=1 -ignore_*; long runs),
#        FUZZ_NICE (0): nice level of the fuzzers, FUZZ_NO_BUILD=1: use the built fuzzers.
# Needs clang >= 16 with its runtime (Debian 12: apt-get install clang-16 libclang-rt-16-dev;
# clang-14 cannot compile the project: it lacks C++20 lambda captures of structured bindings).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT="$PWD"
SECONDS_PER="${1:-30}"
BUILD="${FUZZ_BUILD:-build-fuzz}"
JOBS="${FUZZ_JOBS:-2}"
TIMEOUT="${FUZZ_TIMEOUT:-10}"
RSS_MB="${FUZZ_RSS_MB:-2048}"
MALLOC_MB="${FUZZ_MALLOC_MB:-512}"
ALL=(image edge_list diagram_csv dump dump_pair pegs2 series_table run_description options journal store h5md)
read -r -a FUZZERS <<< "${FUZZ_ONLY:-${ALL[*]}}"

if [[ -z "${CXX:-}" ]]; then
  for v in 18 17 16 15; do
    if command -v "clang++-$v" >/dev/null; then CXX="clang++-$v"; CC="clang-$v"; break; fi
  done
  if [[ -z "${CXX:-}" ]] && command -v clang++ >/dev/null; then CXX=clang++; CC=clang; fi
fi
if [[ -z "${CXX:-}" ]]; then
  echo "fuzz-smoke: no clang found (apt-get install clang-16 libclang-rt-16-dev)" >&2
  exit 2
fi
export CC CXX

if [[ "${FUZZ_NO_BUILD:-0}" != 1 ]]; then
  cmake -S fuzz -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
  targets=()
  for f in "${FUZZERS[@]}"; do targets+=("forcescape_fuzz_$f"); done
  t0=$(date +%s)
  cmake --build "$BUILD" -j"$JOBS" --target "${targets[@]}"
  echo "fuzz-smoke: build $(( $(date +%s) - t0 )) s"
fi

# The symbolizer of the sanitizers' LLVM (llvm-16): reports name functions and lines.
for v in 16 15 18 17 14; do
  if [[ -x /usr/lib/llvm-$v/bin/llvm-symbolizer ]]; then export ASAN_SYMBOLIZER_PATH=/usr/lib/llvm-$v/bin/llvm-symbolizer; break; fi
done
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:halt_on_error=1:allocator_may_return_null=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}"
# Address randomisation off for the fuzzing runs (below), when this machine lets a process
# ask for it; said once if not, since the sequence may then differ from CI's.
no_aslr=(setarch "$(uname -m)" -R)
if ! "${no_aslr[@]}" true 2>/dev/null; then
  echo "fuzz-smoke: setarch -R is refused here; the runs keep address randomisation" >&2
  no_aslr=()
fi
# The sanitizer reports written to PREFIX.<pid> (log_path, below), their key lines.
print_reports() {
  local r
  for r in "$1".*; do
    [[ -e "$r" ]] || continue
    echo "  sanitizer report $r:"
    { grep -E "ERROR|SUMMARY|runtime error|#[0-9] " "$r" || true; } | head -12
  done
}
failed=()
for f in "${FUZZERS[@]}"; do
  # The HDF5 harnesses (store, h5md): libhdf5's own leak on a damaged object header is
  # suppressed (fuzz/lsan-hdf5.supp, finding S1 in docs/fuzzing.md); every other harness
  # runs without.
  if [[ $f == store || $f == h5md ]]; then export LSAN_OPTIONS="suppressions=$ROOT/fuzz/lsan-hdf5.supp"; else unset LSAN_OPTIONS; fi
  exe="$ROOT/$BUILD/forcescape_fuzz_$f"
  work="$ROOT/$BUILD/work/$f"         # new inputs found in this run (not committed)
  art="$ROOT/$BUILD/artifacts/$f/"    # crash-*, timeout-*, oom-*, leak-* reproducers
  rm -rf "$art"
  # A fresh work corpus unless FUZZ_KEEP_WORK=1: with the seed fixed, the same binary then
  # mutates the same inputs in the same order here as on CI's clean clone.
  [[ "${FUZZ_KEEP_WORK:-0}" == 1 ]] || rm -rf "$work"
  mkdir -p "$work" "$art"
  dirs=("$work" "$ROOT/fuzz/corpus/$f")
  shm=""
  if [[ "${FUZZ_KEEP_WORK:-0}" != 1 ]]; then
    # The committed seeds and regressions copied, in name order, into one fresh folder on
    # tmpfs (whose listing order is the order of creation), the only folder libFuzzer reads:
    # libFuzzer orders its first inputs by size alone, and many seeds have one size, so
    # the order a folder lists them in (ext4: a hash with a per-filesystem seed) would
    # make another sequence on another machine (CI's run at 52b5101 met finding H10 that
    # the same command here had not).
    shm=$( { [[ -d /dev/shm && -w /dev/shm ]] && mktemp -d /dev/shm/forcescape-fuzz-XXXXXX; } || echo "")
    if [[ -n "$shm" ]]; then rm -rf "$work"; ln -s "$shm" "$work"; fi
    k=0
    while IFS= read -r src; do
      k=$((k + 1))
      cp "$src" "$work/$(printf 'seed-%04d' "$k")"
    done < <(find "$ROOT/fuzz/corpus/$f" "$ROOT/fuzz/regressions/$f" -type f 2>/dev/null | LC_ALL=C sort)
    dirs=("$work")
  fi
  log="$ROOT/$BUILD/fuzz-$f.log"
  # Every past finding first, each input run once on its own: a finding that came back
  # fails here with its file name, whatever the fuzzing below does.
  if [[ -d "$ROOT/fuzz/regressions/$f" ]]; then
    [[ "${FUZZ_KEEP_WORK:-0}" == 1 ]] && dirs+=("$ROOT/fuzz/regressions/$f")
    mapfile -t regs < <(find "$ROOT/fuzz/regressions/$f" -type f | sort)
    if ((${#regs[@]})); then
      rc=0
      rlog="$ROOT/$BUILD/sanitizer-logs/replay-$f"  # (reports to files: see the fuzzing run below)
      mkdir -p "$ROOT/$BUILD/sanitizer-logs" && rm -f "$rlog".*
      ASAN_OPTIONS="$ASAN_OPTIONS:log_path=$rlog" UBSAN_OPTIONS="$UBSAN_OPTIONS:log_path=$rlog" \
      "$exe" -timeout="$TIMEOUT" -rss_limit_mb="$RSS_MB" -malloc_limit_mb="$MALLOC_MB" \
        -artifact_prefix="$art" "${regs[@]}" >"$ROOT/$BUILD/replay-$f.log" 2>&1 || rc=$?
      if [[ $rc != 0 ]]; then
        echo "FAIL: $f: a regression input fails again (log $ROOT/$BUILD/replay-$f.log):"
        print_reports "$rlog"
        { grep -E "Running:|ERROR:|SUMMARY:|ALARM:|runtime error" "$ROOT/$BUILD/replay-$f.log" || tail -3 "$ROOT/$BUILD/replay-$f.log"; } | tail -6
        failed+=("$f")
        continue
      fi
      echo "== $f: ${#regs[@]} regression inputs replayed, no finding"
    fi
  fi
  echo "== fuzz $f: ${SECONDS_PER}s"
  fork=()
  [[ "${FUZZ_FORK:-0}" == 1 ]] && fork=(-fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1)
  rc=0
  # A fixed seed (FUZZ_SEED, default 1): the same binary and corpus mutate the same way on
  # every machine, so a CI finding reproduces locally with the same command.
  # FUZZ_RUNS=table (CI): a fixed number of inputs per harness (fuzz/smoke-runs.txt, about
  # 20 s each on this kind of machine) and the seconds only as a bound: CI's run is then the
  # same sequence of inputs as the same command here, cut short at worst, never longer,
  # so a CI finding reproduces here and a clean run here is a clean CI run.
  runs=()
  if [[ "${FUZZ_RUNS:-}" == table ]]; then
    n=$(awk -v h="$f" '$1 == h { print $2 }' "$ROOT/fuzz/smoke-runs.txt")
    [[ -n "$n" ]] || { echo "fuzz-smoke: $f has no line in fuzz/smoke-runs.txt" >&2; exit 2; }
    runs=(-runs="$n")
  fi
  # -reload=0: libFuzzer would otherwise read its folder again every second, at moments
  # that depend on the machine's speed.
  # The same sequence on every machine also needs the same addresses and the same bytes
  # around the program (CI's clean clone met finding F10 that the same command at the same
  # commit here had not): libFuzzer mutates with the operands of the comparisons it traced,
  # pointers among them, so the run has address randomisation off (setarch -R), an
  # environment of the variables below alone (env -i: the stack starts at the same place),
  # and a temp folder of a fixed name (fuzz/fuzz_util.hpp: no process id in the messages).
  # (Fixed, not unique: the harnesses check that their messages name the file, and
  # libFuzzer feeds the bytes of such comparisons back into its inputs. So two runs of one
  # harness at once on one machine would share it: run them one after the other.)
  tmpd="/dev/shm/forcescape-fuzz-tmp-$f"
  [[ -d /dev/shm && -w /dev/shm ]] || tmpd="/tmp/forcescape-fuzz-tmp-$f"
  rm -rf "$tmpd" && mkdir -p "$tmpd"
  # The sanitizers' reports go to files (log_path, relative to the build folder, so the
  # environment is the same bytes everywhere): while OpenCV decodes, the readers send fd 2
  # to a capture file (io::StderrCapture), and a report written there was lost (F11, F12).
  slog="sanitizer-logs/$f"
  rm -rf "$ROOT/$BUILD/sanitizer-logs/$f"* && mkdir -p "$ROOT/$BUILD/sanitizer-logs"
  fixed_env=(env -i PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin HOME=/root LANG=C.UTF-8
             "ASAN_OPTIONS=$ASAN_OPTIONS:log_path=$slog" "UBSAN_OPTIONS=$UBSAN_OPTIONS:log_path=$slog"
             "FORCESCAPE_FUZZ_TMP=$tmpd")
  [[ -n "${ASAN_SYMBOLIZER_PATH:-}" ]] && fixed_env+=("ASAN_SYMBOLIZER_PATH=$ASAN_SYMBOLIZER_PATH")
  [[ -n "${LSAN_OPTIONS:-}" ]] && fixed_env+=("LSAN_OPTIONS=$LSAN_OPTIONS")
  if ((${#no_aslr[@]})); then fixed_env=("${no_aslr[@]}" "${fixed_env[@]}"); fi
  # Paths relative to the build folder: the arguments, and so the stack, are the same
  # bytes wherever the clone lives.
  rel=()
  for d in "${dirs[@]}"; do rel+=("$(realpath -s --relative-to="$ROOT/$BUILD" "$d")"); done
  (cd "$ROOT/$BUILD" && nice -n "${FUZZ_NICE:-0}" "${fixed_env[@]}" "./forcescape_fuzz_$f" "${rel[@]}" "${fork[@]}" "${runs[@]}" \
    -reload=0 -seed="${FUZZ_SEED:-1}" -max_total_time="$SECONDS_PER" \
    -timeout="$TIMEOUT" -rss_limit_mb="$RSS_MB" -malloc_limit_mb="$MALLOC_MB" \
    -artifact_prefix="artifacts/$f/" -print_final_stats=1) >"$log" 2>&1 || rc=$?
  rm -rf "$tmpd"
  if [[ $rc == 0 && -z "$(ls -A "$art")" ]]; then
    # (fork mode prints no stat:: lines; its last "#N: cov:" line is the summary)
    { grep -E "^stat::number_of_executed_units|^stat::peak_rss_mb|^#[0-9]+ *DONE" "$log" || true; } | tr '\n' ' '
    grep -E "^#[0-9]+: cov:" "$log" | tail -1 || true
    echo
  else
    echo "FAIL: $f (log $log, reproducers in $art):"
    # (|| true: a finding whose log has none of these lines, a timeout in fork mode, must
    # not end the script here under set -e -o pipefail, before the summary line)
    { grep -E "ERROR:|FINDING:|SUMMARY:|ALARM:|Test unit written|==[0-9]+== *(WARNING|ERROR)|runtime error" "$log" || tail -3 "$log"; } | head -12
    print_reports "$ROOT/$BUILD/$slog"
    ls "$art"
    failed+=("$f")
  fi
  if [[ -n "${shm:-}" ]]; then rm -rf "$shm" "$work"; shm=""; fi  # the tmpfs copy (reproducers are in $art)
done
if ((${#failed[@]})); then
  echo "fuzz-smoke: findings in: ${failed[*]}" >&2
  exit 1
fi
echo "fuzz-smoke: ${#FUZZERS[@]} fuzzers, no findings"
