#!/usr/bin/env bash
# The default test suite under the sanitizer presets (CMakePresets.json):
#   asan  ASan + UBSan (build-asan): every default test (labels long/stress excluded), the CLI
#         tests running the instrumented rigtwin as their child process;
#   tsan  ThreadSanitizer (build-tsan): the threaded parts — the recorder's reader/writer threads
#         and their bounded queue (test_daq BatchQueue, test_record RecordThreads). The DEM core's
#         OpenMP threads are not run under TSan: libgomp is not instrumented and reports false
#         races; their determinism tests (tests/sim) check them instead.
#   asan-fast  the model, daq and db suites under asan only (what CI runs after the release suite)
#   scripts/run-sanitizers.sh [asan|asan-fast|tsan|all]   (default all)
# Exits non-zero on any sanitizer report (halt_on_error) or failed test.
set -euo pipefail
cd "$(dirname "$0")/.."
which=${1:-all}
jobs=${SANITIZE_JOBS:-2}
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:halt_on_error=1
export TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1

run_asan() {
  [ -f build-asan/build.ninja ] || cmake --preset asan >/dev/null
  local t0=$SECONDS
  cmake --build build-asan --target rigtwin test_model test_daq test_db test_record test_app test_sim -j "$jobs"
  echo "asan: build $((SECONDS - t0)) s"
  t0=$SECONDS
  ctest --preset asan "${CTEST_ARGS[@]}"
  echo "asan: tests $((SECONDS - t0)) s"
}

# The fast part CI runs: the model, daq, db and recorder-thread suites (no DEM core, no
# instrumented rigtwin),
# about a third of the objects of the full asan build; see docs/reliability.md for the timing.
run_asan_fast() {
  [ -f build-asan/build.ninja ] || cmake --preset asan >/dev/null
  local t0=$SECONDS
  cmake --build build-asan --target test_model test_daq test_db test_record -j "$jobs"
  echo "asan-fast: build $((SECONDS - t0)) s"
  t0=$SECONDS
  # Only what was built: the suites not built register as *_NOT_BUILT placeholders.
  ctest --preset asan -E '_NOT_BUILT$' "${CTEST_ARGS[@]}"
  echo "asan-fast: tests $((SECONDS - t0)) s"
}

run_tsan() {
  [ -f build-tsan/build.ninja ] || cmake --preset tsan >/dev/null
  local t0=$SECONDS
  # The threads: the batch queue (test_daq) and the recorder's reader/writer pair in-process
  # (test_record), which needs neither the DEM core nor the rigtwin binary.
  cmake --build build-tsan --target test_daq test_record -j "$jobs"
  echo "tsan: build $((SECONDS - t0)) s"
  t0=$SECONDS
  ctest --test-dir build-tsan --output-on-failure -j 2 -LE 'long|stress' -R 'BatchQueue|RecordThreads' "${CTEST_ARGS[@]}"
  echo "tsan: tests $((SECONDS - t0)) s"
}

CTEST_ARGS=()
case "$which" in
  asan) run_asan ;;
  asan-fast) run_asan_fast ;;
  tsan) run_tsan ;;
  all) run_asan; run_tsan ;;
  *) echo "usage: $0 [asan|asan-fast|tsan|all]" >&2; exit 2 ;;
esac
