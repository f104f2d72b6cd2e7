#!/usr/bin/env bash
# Builds the libFuzzer harnesses (fuzz/, clang + ASan + UBSan) in build-fuzz and runs each for a
# fixed time from its seed corpus (fuzz/corpus/<target>/), then reports executions per target.
#   scripts/run-fuzz.sh [seconds per target, default 30] [target ...]
# A crash leaves its input in build-fuzz/artifacts/<target>/ and makes the script fail; turn it
# into a regression test in tests/ and fix the parser. The seed corpus in the repo is not
# modified (the run works on a copy in build-fuzz/corpus/).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-30}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(fuzz_log_line fuzz_fixed_width fuzz_replay fuzz_scene fuzz_cli_values)
command -v clang++ >/dev/null || { echo "run-fuzz: clang++ not found (apt-get install clang)" >&2; exit 2; }
if [ ! -f build-fuzz/build.ninja ]; then
  cmake -S . -B build-fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DRIGTWIN_FUZZ=ON -DRIGTWIN_BUILD_TESTS=OFF -DRIGTWIN_BUILD_BENCH=OFF >/dev/null
fi
cmake --build build-fuzz --target "${targets[@]}" -j "${FUZZ_JOBS:-2}"
status=0
summary=()
for t in "${targets[@]}"; do
  work=build-fuzz/corpus/$t
  art=build-fuzz/artifacts/$t
  mkdir -p "$work" "$art"
  [ -d fuzz/corpus/$t ] && cp -n fuzz/corpus/$t/* "$work"/ 2>/dev/null || true
  log=build-fuzz/$t.log
  set +e
  ASAN_OPTIONS=detect_leaks=1 build-fuzz/fuzz/$t "$work" -max_total_time="$seconds" -print_final_stats=1 \
    -max_len=8192 -rss_limit_mb=2048 -timeout=10 -artifact_prefix="$art/" >"$log" 2>&1
  rc=$?
  set -e
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*')
  crashes=$(find "$art" -type f | wc -l)
  summary+=("$(printf '%-18s %12s execs  cov %6s  corpus %5s  crashes %s  rc %s' "$t" "${execs:-?}" "${cov:-?}" \
    "$(find "$work" -type f | wc -l)" "$crashes" "$rc")")
  if [ "$rc" -ne 0 ] || [ "$crashes" -ne 0 ]; then
    status=1
    echo "run-fuzz: $t FAILED (rc $rc); see $log and $art" >&2
    grep -m5 -E 'ERROR|SUMMARY|uncaught|deadly' "$log" >&2 || true
  fi
done
echo "fuzz run: ${seconds} s per target ($(date -u +%Y-%m-%dT%H:%M:%SZ))"
printf '%s\n' "${summary[@]}"
exit $status
