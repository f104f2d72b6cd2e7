#!/usr/bin/env bash
# The engine tables of docs/performance.md in one command (issue 6): builds the two programs,
# runs the N / physics-term rates (sim_scaling_bench, Google Benchmark, 3 repetitions) and the
# run time against error (accuracy_pareto), and prints both as one JSON document on stdout
# ({"machine", "scaling", "pareto"}; progress on stderr). In --out DIR it also leaves
# scaling.json, pareto.json, performance.json, tables.md (the Markdown tables) and pareto.svg
# (copy it to docs/pareto.svg to update the page).
#
#   bench/engine_perf.sh [--quick] [--out DIR] [--no-build] [--filter REGEX]
#
# Full: 6 min CPU for the Pareto run and ~6 min for the rates on the 2-core CI machine.
# --quick: Pareto --quick and one repetition of the rates at N <= 10 000 (~3 min).
# Run it under nice on a shared machine; the programs report CPU seconds beside wall seconds.
set -euo pipefail

HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/.." && pwd)
OUT=${OUT:-$ROOT/build/engine_perf}
QUICK=0
BUILD=1
FILTER=.
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) QUICK=1; shift ;;
    --out) OUT=$2; shift 2 ;;
    --no-build) BUILD=0; shift ;;
    --filter) FILTER=$2; shift 2 ;;
    *) sed -n '2,14p' "$0" >&2; exit 2 ;;
  esac
done
mkdir -p "$OUT"

if [ "$BUILD" = 1 ]; then
  (cd "$ROOT" && cmake --preset ci >&2 && cmake --build build -j2 --target sim_scaling_bench accuracy_pareto >&2)
fi
BIN=${BIN:-$ROOT/build/bench}

REPS=3
PARETO_MODE=
if [ "$QUICK" = 1 ]; then
  REPS=1
  PARETO_MODE=--quick
  [ "$FILTER" = . ] && FILTER='N:(1000|10000)/|BM_Term/(baseline|rolling:none|adhesion:auto_skipped)'
fi

echo "rates: sim_scaling_bench ($REPS repetitions)" >&2
# Repetitions interleaved at random, so that a change of load over the minutes of the run spreads
# over all rows instead of shifting some against others.
"$BIN/sim_scaling_bench" --benchmark_filter="$FILTER" --benchmark_repetitions="$REPS" \
  --benchmark_enable_random_interleaving=true \
  --benchmark_format=json --benchmark_out="$OUT/scaling.json" --benchmark_out_format=json >/dev/null
echo "run time against error: accuracy_pareto $PARETO_MODE" >&2
"$BIN/accuracy_pareto" $PARETO_MODE >"$OUT/pareto.json"

{
  python3 "$HERE/perf_report.py" scaling "$OUT/scaling.json"
  echo
  python3 "$HERE/perf_report.py" pareto "$OUT/pareto.json" --svg "$OUT/pareto.svg"
} >"$OUT/tables.md"

LOAD=$(cut -d' ' -f1-3 /proc/loadavg)
CPU=$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')
jq -n --arg cpu "$CPU" --arg load "$LOAD" --argjson cores "$(nproc)" \
  --slurpfile s "$OUT/scaling.json" --slurpfile p "$OUT/pareto.json" \
  '{machine: {cpu: $cpu, cores: $cores, load_average_at_end: $load}, scaling: $s[0], pareto: $p[0]}' \
  | tee "$OUT/performance.json"
echo "tables: $OUT/tables.md, plot: $OUT/pareto.svg" >&2
