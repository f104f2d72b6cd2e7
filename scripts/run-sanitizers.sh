#!/usr/bin/env bash
# The default test suite under the sanitizer presets (CMakePresets.json):
#   asan  ASan + UBSan (build-asan): every default test (labels long/stress excluded), the CLI
#         tests running the instrumented rigtwin as their child process;
#   tsan  ThreadSanitizer (build-tsan): every default test of the suites whose threads are
#         std::thread, not OpenMP — test_daq (the recorder's bounded queue; the serial, TCP and
#         replay sources, single-threaded Asio loops, against peer threads in the tests), test_db
#         (run liveness across threads and processes, the crash tests) and test_record (the
#         recorder's reader/writer thread pair in-process) and test_monitor (the monitor's HTTP
#         server: its Asio thread against the tests' client threads). The DEM core's OpenMP threads are not
#         run under TSan: libgomp is not instrumented, so TSan cannot see its barriers and reports
#         false races; their determinism tests (tests/sim) check them instead. That also leaves
#         out `sweep --jobs` (a std::thread pool, but each point a DEM run inside libgomp, and the
#         whole DEM core and app to build under TSan for it): see docs/reliability.md.
#   asan-fast  the model, daq, db, recorder-thread and monitor suites under asan (no DEM core, no
#         instrumented rigtwin): about a third of the full asan build, for a quick check by hand
#   all   asan, then tsan: what CI runs (.ci/run)
#   scripts/run-sanitizers.sh [asan|asan-fast|tsan|all] [ctest arguments]   (default all)
# Installs only what scripts/install-deps.sh does (GCC's libasan/libubsan/libtsan come with g++).
# Exits non-zero on any sanitizer report (halt_on_error) or failed test.
set -euo pipefail
cd "$(dirname "$0")/.."
which=${1:-all}
jobs=${SANITIZE_JOBS:-2}
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:halt_on_error=1
export TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1

# Builds `targets` in build-<preset> and runs the default tests that were built (the suites not
# built register as *_NOT_BUILT placeholders), timing both.
build_and_test() {
  local preset=$1 name=$2
  shift 2
  [ -f "build-$preset/build.ninja" ] || cmake --preset "$preset" >/dev/null
  local t0=$SECONDS
  cmake --build "build-$preset" --target "$@" -j "$jobs"
  echo "$name: build $((SECONDS - t0)) s"
  t0=$SECONDS
  ctest --preset "$preset" -E '_NOT_BUILT$' "${CTEST_ARGS[@]}"
  echo "$name: tests $((SECONDS - t0)) s"
}

scripts/install-deps.sh
CTEST_ARGS=("${@:2}")
case "$which" in
  asan) build_and_test asan asan rigtwin test_model test_daq test_db test_record test_twin test_report test_monitor test_app test_sim ;;
  asan-fast) build_and_test asan asan-fast test_model test_daq test_db test_record test_monitor ;;
  tsan) build_and_test tsan tsan test_daq test_db test_record test_monitor ;;
  all)
    build_and_test asan asan rigtwin test_model test_daq test_db test_record test_twin test_report test_monitor test_app test_sim
    build_and_test tsan tsan test_daq test_db test_record test_monitor
    ;;
  *) echo "usage: $0 [asan|asan-fast|tsan|all] [ctest arguments]" >&2; exit 2 ;;
esac
