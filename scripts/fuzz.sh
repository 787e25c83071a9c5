#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz with clang (build-fuzz/, IL_FUZZ=ON: ASan +
# UBSan + coverage) and runs each for a bounded time on its seed corpus (docs/testing.md,
# "Fuzzing"). Run by .ci/run.
#   scripts/fuzz.sh [SECONDS_PER_TARGET [TARGET...]]     default 45 s, every target
# A target that finds a crash, a leak, a timeout or an out-of-memory fails the script; the
# input is kept as build-fuzz/artifacts/<target>/crash-* (add it to the corpus and a
# regression test). New corpus entries go to build-fuzz/corpus/<target>/, not to the seeds.
# Environment: JOBS (targets run side by side, default 2), IL_FUZZ_BUILD (default build-fuzz).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT="$PWD"
SECONDS_PER_TARGET="${1:-45}"
shift || true
JOBS="${JOBS:-2}"
BUILD="${IL_FUZZ_BUILD:-build-fuzz}"
LAUNCHER=()
if command -v ccache >/dev/null; then LAUNCHER=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi

t0=$SECONDS
CC=clang CXX=clang++ cmake -S . -B "$BUILD" -G Ninja -DIL_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DIL_BUILD_TESTS=OFF -DIL_BUILD_BENCHMARKS=OFF -DIL_BUILD_EXAMPLES=OFF -DIL_BUILD_PYTHON=OFF \
  "${LAUNCHER[@]}" >/dev/null
cmake --build "$BUILD" --target il_fuzzers -j "$JOBS"
echo "fuzz: build $((SECONDS - t0)) s"

if [ $# -gt 0 ]; then
  targets=("$@")
else
  targets=()
  for src in tests/fuzz/*_fuzz.cpp; do targets+=("$(basename "$src" .cpp)"); done
fi

# The targets write their inputs to files: a RAM-backed TMPDIR keeps the disk (and the
# fsync of atomic writes) out of the measurement.
if [ -d /dev/shm ] && [ -w /dev/shm ]; then export TMPDIR=/dev/shm; fi
# Leaks are findings too (libFuzzer's -detect_leaks, on by default); UBSan is fatal
# (-fno-sanitize-recover) and prints its stack.
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export ASAN_OPTIONS="detect_leaks=1"

run_target() {  # name -> log in $BUILD/logs/<name>.log, status in $BUILD/logs/<name>.rc
  local name="$1" seeds="tests/fuzz/corpus/${1%_fuzz}"
  local corpus="$BUILD/corpus/$name" artifacts="$BUILD/artifacts/$name/"
  mkdir -p "$corpus" "$artifacts" "$BUILD/logs"
  local dict=()
  [ -f "tests/fuzz/${1%_fuzz}.dict" ] && dict=(-dict="tests/fuzz/${1%_fuzz}.dict")
  # -timeout: one input taking 10 s is a hang; -rss_limit_mb: 2 GiB resident (and, through
  # -malloc_limit_mb's default, one allocation of 2 GiB) is a huge size taken from the file.
  set +e
  "$BUILD/fuzz/$name" -max_total_time="$SECONDS_PER_TARGET" -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$artifacts" "${dict[@]}" "$corpus" "$seeds" \
    >"$BUILD/logs/$name.log" 2>&1
  echo $? >"$BUILD/logs/$name.rc"
  set -e
}

pids=()
for name in "${targets[@]}"; do
  run_target "$name" &
  pids+=($!)
  if [ "${#pids[@]}" -ge "$JOBS" ]; then wait "${pids[0]}"; pids=("${pids[@]:1}"); fi
done
wait

failed=0
printf '%-20s %10s %10s %8s %s\n' target execs exec/s seconds result
for name in "${targets[@]}"; do
  log="$BUILD/logs/$name.log"
  rc=$(cat "$BUILD/logs/$name.rc")
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  took=$(sed -n 's/.*Done [0-9]* runs in \([0-9]*\) second.*/\1/p' "$log" | tail -1)
  result=ok
  if [ "$rc" != 0 ]; then
    result="FAILED (exit $rc): $(ls "$BUILD/artifacts/$name/" 2>/dev/null | tr '\n' ' ')"
    failed=1
  fi
  printf '%-20s %10s %10s %8s %s\n' "$name" "${execs:-?}" "${rate:-?}" "${took:-?}" "$result"
done
if [ "$failed" != 0 ]; then
  for name in "${targets[@]}"; do
    [ "$(cat "$BUILD/logs/$name.rc")" = 0 ] || { echo "--- $name"; tail -60 "$BUILD/logs/$name.log"; }
  done
  echo "fuzz: FAILED (reproduce: $BUILD/fuzz/<target> <crash file>)" >&2
  exit 1
fi
echo "fuzz: every target ran ${SECONDS_PER_TARGET} s without a finding ($((SECONDS - t0)) s in all)"
