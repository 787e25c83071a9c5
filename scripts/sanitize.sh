#!/usr/bin/env bash
# Sanitizer builds and test runs (docs/testing.md, "Sanitizers"), run by .ci/run:
#   scripts/sanitize.sh asan   AddressSanitizer + UBSan: build-asan/, the whole ctest suite
#                              except the consumer_* projects and the Python tests
#   scripts/sanitize.sh tsan   ThreadSanitizer: build-tsan/, the tests of TBB-parallel code
#   scripts/sanitize.sh        both, asan first
# Environment: JOBS (default 2), IL_TSAN_TESTS (test programs for TSan, overrides the list).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT="$PWD"
JOBS="${JOBS:-2}"
LAUNCHER=()
if command -v ccache >/dev/null; then LAUNCHER=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi

# Runtime options, exported before the builds too: gtest_discover_tests runs every test
# program at build time to list its tests.
#  ASan: leak checking on (LeakSanitizer, with tests/lsan.supp: one entry, Assimp's own leak,
#    justified there); use-after-return and initialisation-order checks, off by default, on.
#  UBSan: -fno-sanitize-recover makes every finding fatal; print the stack.
#  TSan: tests/tsan.supp (empty: see its comment); report every race, not the first one
#    only, then exit 66; both stacks of a lock-order inversion.
export ASAN_OPTIONS="detect_leaks=1:detect_stack_use_after_return=1:check_initialization_order=1:strict_init_order=1"
export LSAN_OPTIONS="suppressions=$ROOT/tests/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export TSAN_OPTIONS="suppressions=$ROOT/tests/tsan.supp:second_deadlock_stack=1:halt_on_error=0"

# The ctest runs leave out what is not this project's code under a sanitizer: consumer_*
# (label consumer) configure and build other CMake projects without the sanitizer flags,
# and the Python tests would load an ASan-instrumented module into an uninstrumented
# interpreter (IL_BUILD_PYTHON=OFF, so they are not even registered).
EXCLUDE_LABELS=consumer

# The TSan subset: the test programs of code that runs tbb::parallel_* (sph, drivers,
# landscape, analysis, scenes' runner and pipeline), each run whole (all its tests in one
# process: no per-test start-up under TSan). Left out: sph_hydrostatic_test (a settling
# WCSPH tank: 15 s normally, 3.5 min under ASan, over 12 min under TSan, with the solver
# loops the dam break runs too) and the portable neighbour-grid variants
# (sph_neighbor_grid_test's loops on other SIMD paths).
TSAN_TESTS="${IL_TSAN_TESTS:-sph_solver_test sph_viscosity_test sph_driver_test sph_emitter_test sph_boundary_test
  sph_neighbor_grid_test sph_particles_test sph_dam_break_test sph_validation_test recorder_test
  sensor_field_test encoder_test motion_sampling_test skinned_mesh_test skinned_driver_test
  rigid_driver_test replay_driver_test composite_driver_test distance_matrix_test retrieval_test
  saliency_test correspondence_test shape_distribution_test closest_point_test runner_test
  pipeline_test light_field_test}"

configure() {  # dir, sanitizer list
  cmake -S . -B "$1" -G Ninja -DIL_SANITIZE="$2" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DIL_BUILD_BENCHMARKS=OFF -DIL_BUILD_EXAMPLES=OFF -DIL_BUILD_PYTHON=OFF "${LAUNCHER[@]}" \
    >/dev/null
}

run_asan() {
  local t0=$SECONDS
  configure build-asan 'address;undefined'
  cmake --build build-asan -j "$JOBS"
  local t1=$SECONDS
  ctest --test-dir build-asan --output-on-failure -j "$JOBS" -LE "$EXCLUDE_LABELS"
  echo "sanitize: asan build $((t1 - t0)) s, tests $((SECONDS - t1)) s"
}

# ThreadSanitizer sees only what is instrumented. Debian's libtbb is not: the hand-over of
# work to TBB's worker threads and the wait for them happen inside it, so TSan misses those
# synchronisations and reports every parallel loop's data as a race (tbb::parallel_for
# writing a vector that the caller then reads: tests/tsan.supp explains). The run therefore
# uses the same oneTBB release as the installed headers (Debian's source package, fetched
# with apt-get into build-tsan/_deps/), built with TBB_SANITIZE=thread and put first on
# LD_LIBRARY_PATH. It is built once per build folder.
tsan_tbb() {
  local deps="$ROOT/build-tsan/_deps" version
  TSAN_TBB_LIB="$deps/onetbb-install/lib"
  [ -e "$TSAN_TBB_LIB/libtbb.so.12" ] && return 0
  version="$(dpkg-query -W -f='${Version}' libtbb-dev)"
  rm -rf "$deps/apt" "$deps/onetbb-src" "$deps/onetbb-build"
  mkdir -p "$deps/apt/lists/partial" "$deps/apt/cache/archives/partial" "$deps/apt/parts"
  # A private source list and state: the machine's apt configuration is left as it is.
  local codename
  codename="$(. /etc/os-release && echo "$VERSION_CODENAME")"
  printf 'Types: deb-src\nURIs: http://deb.debian.org/debian\nSuites: %s %s-updates\nComponents: main\nSigned-By: /usr/share/keyrings/debian-archive-keyring.gpg\n' \
    "$codename" "$codename" >"$deps/apt/parts/debian-src.sources"
  local apt=(-o Dir::Etc::SourceList=/dev/null -o "Dir::Etc::SourceParts=$deps/apt/parts"
             -o "Dir::State::Lists=$deps/apt/lists" -o "Dir::Cache=$deps/apt/cache")
  apt-get -qq "${apt[@]}" update
  (cd "$deps/apt" && apt-get -qq "${apt[@]}" source --download-only "onetbb=$version" 2>/dev/null)
  mkdir -p "$deps/onetbb-src"
  tar -xf "$deps"/apt/onetbb_*.orig.tar.* -C "$deps/onetbb-src" --strip-components=1
  cmake -S "$deps/onetbb-src" -B "$deps/onetbb-build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DTBB_SANITIZE=thread -DTBB_TEST=OFF -DTBB_EXAMPLES=OFF -DTBB_STRICT=OFF \
    -DTBBMALLOC_BUILD=OFF -DTBB_ENABLE_IPO=OFF -DCMAKE_INSTALL_PREFIX="$deps/onetbb-install" \
    -DCMAKE_INSTALL_LIBDIR=lib >/dev/null
  cmake --build "$deps/onetbb-build" -j "$JOBS" >/dev/null
  cmake --install "$deps/onetbb-build" >/dev/null
}

run_tsan() {
  local t0=$SECONDS
  tsan_tbb
  export LD_LIBRARY_PATH="$TSAN_TBB_LIB${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
  configure build-tsan thread
  # shellcheck disable=SC2086  # the list is words
  cmake --build build-tsan -j "$JOBS" --target $TSAN_TESTS
  local t1=$SECONDS
  mkdir -p build-tsan/logs
  # TSan exits 66 when it reported anything; a test failure exits 1.
  # shellcheck disable=SC2086
  printf '%s\n' $TSAN_TESTS | xargs -P "$JOBS" -I{} sh -c \
    'cd build-tsan/tests && ./{} >../logs/{}.log 2>&1; echo $? >../logs/{}.rc'
  local failed=0
  for t in $TSAN_TESTS; do
    if [ "$(cat "build-tsan/logs/$t.rc")" != 0 ]; then
      echo "--- $t (exit $(cat "build-tsan/logs/$t.rc")): build-tsan/logs/$t.log"
      grep -E "^(SUMMARY|\[  FAILED)" "build-tsan/logs/$t.log" | sort | uniq -c | head -20
      failed=1
    fi
  done
  echo "sanitize: tsan build $((t1 - t0)) s, tests $((SECONDS - t1)) s"
  return "$failed"
}

case "${1:-all}" in
  asan) run_asan ;;
  tsan) run_tsan ;;
  all) run_asan; run_tsan ;;
  *) echo "usage: scripts/sanitize.sh [asan|tsan|all]" >&2; exit 2 ;;
esac
