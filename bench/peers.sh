#!/usr/bin/env bash
# rigtwin beside LIGGGHTS and LAMMPS on the peer scenes (shared/peer-scene.md; the peers' inputs
# and tools are copied into bench/peers/), on this machine, from the same initial state, in
# alternating order, and printed as one JSON document on stdout (progress on stderr).
#
#   bench/peers.sh [--scenes S1,S2] [--n 10000] [--rounds 1] [--codes rigtwin,liggghts,lammps]
#                  [--threads 1] [--work DIR] [--s2-time-s 0.5] [--seeds 12345]
#
# --seeds: the gen_init.py seeds of the initial beds, comma-separated. Every round runs once per
# seed, all codes from that seed's bed, so the spread of phi over seeds (shared/peer-scene.md:
# "show the spread over a few seeds") is a spread of packings, not of reruns: all three codes are
# deterministic, and a second round from the same bed repeats phi to the last digit.
#
# Per scene and code: wall time of the whole process, particle-steps per second over it (the
# peers' own definition, peers/run.sh), and the packing fraction that peers/phi.py measures in
# each code's final dump (the same tool for all three codes). Per scene: the ratio rigtwin/peer
# of the median rates, and the spread of phi over the rounds. Rates per CPU second (user +
# system) are printed beside the wall-clock ones: on a machine that is not idle they are the
# fairer comparison; each run also records the 1-minute load average as it ended.
#
# S2 starts, for every code, from that code's own settled S1 state (positions only), as run.sh
# does; the S1 runs of the same round provide it, so S2 needs S1 in --scenes.
# Runs are long (S1 at N = 10 000: about 3-4 min per peer run, S2 about 10 min) and belong to no
# test suite. Installs liggghts, lammps, openmpi-bin and time with apt-get when they are missing.
set -euo pipefail

HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/.." && pwd)
PEERS=$HERE/peers
SCENES=S1,S2
N=10000
ROUNDS=1
CODES=rigtwin,liggghts,lammps
THREADS=1
WORK=${WORK:-/tmp/rigtwin_peers}
S2T=0.5
SEEDS=12345
RIGTWIN=${RIGTWIN:-$ROOT/build/rigtwin}

while [ $# -gt 0 ]; do
  case "$1" in
    --scenes) SCENES=$2; shift 2 ;;
    --n) N=$2; shift 2 ;;
    --rounds) ROUNDS=$2; shift 2 ;;
    --codes) CODES=$2; shift 2 ;;
    --threads) THREADS=$2; shift 2 ;;
    --work) WORK=$2; shift 2 ;;
    --s2-time-s) S2T=$2; shift 2 ;;
    --seeds) SEEDS=$2; shift 2 ;;
    -h|--help) sed -n '2,24p' "$0"; exit 0 ;;
    *) echo "peers.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[[ $N =~ ^[0-9]+$ ]] && [ "$N" -ge 100 ] || { echo "peers.sh: --n must be an integer >= 100, got '$N'" >&2; exit 2; }
[[ $ROUNDS =~ ^[0-9]+$ ]] && [ "$ROUNDS" -ge 1 ] || { echo "peers.sh: --rounds must be an integer >= 1" >&2; exit 2; }
[[ $SEEDS =~ ^[0-9]+(,[0-9]+)*$ ]] || { echo "peers.sh: --seeds must be comma-separated integers, got '$SEEDS'" >&2; exit 2; }
[ -x "$RIGTWIN" ] || { echo "peers.sh: $RIGTWIN not built (run scripts/run-demo.sh or cmake --build --preset ci)" >&2; exit 2; }
case ",$SCENES," in *,S2,*) case ",$SCENES," in *,S1,*) ;; *) echo "peers.sh: S2 needs S1 in --scenes (it starts from S1's bed)" >&2; exit 2 ;; esac ;; esac

need=()
case ",$CODES," in *,liggghts,*) command -v liggghts >/dev/null || need+=(liggghts) ;; esac
case ",$CODES," in *,lammps,*) command -v lmp >/dev/null || need+=(lammps) ;; esac
[ -x /usr/bin/time ] || need+=(time)
command -v mpirun >/dev/null || need+=(openmpi-bin)
if [ ${#need[@]} -gt 0 ]; then
  echo "peers.sh: installing ${need[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq >&2 && apt-get install -y -qq --no-install-recommends "${need[@]}" >&2
fi

mkdir -p "$WORK"
RESULTS=$WORK/results.jsonl
: > "$RESULTS"
init=  # the initial bed of the seed being run (set in the round loop)
make_init() {  # make_init SEED: the bed of that seed, made once per work folder
  init=$WORK/init_mono_${N}_s$1.data
  [ -f "$init" ] || python3 "$PEERS/gen_init.py" "$N" "$init" --psd mono --seed "$1" --stl "$WORK/floor.stl" >&2
}

wall_of() {  # seconds of "Elapsed (wall clock) time" in a /usr/bin/time -v file
  python3 - "$1" <<'EOF'
import sys
for l in open(sys.argv[1]):
    if "Elapsed (wall clock) time" in l:
        s = 0.0
        for x in l.split("):")[-1].strip().split(":"): s = s * 60 + float(x)
        print("%.3f" % s)
EOF
}

cpu_of() {  # user + system seconds of a /usr/bin/time -v file
  awk -F': ' '/User time \(seconds\)|System time \(seconds\)/ {s += $2} END {printf "%.3f", s}' "$1"
}

record() {  # record CODE SCENE ROUND STEPS WALL PHI RSS_KB N CPU   (the seed is $seed)
  python3 - "$@" "$seed" >> "$RESULTS" <<'EOF'
import json, sys
code, scene, rnd, steps, wall, phi, rss = sys.argv[1:8]
n, cpu, seed = int(sys.argv[8]), float(sys.argv[9]), int(sys.argv[10])
print(json.dumps({"code": code, "scene": scene, "round": int(rnd), "seed": seed, "particles": n, "steps": int(steps),
                  "wall_s": float(wall), "cpu_s": cpu, "particle_steps_per_s": n * int(steps) / float(wall),
                  "particle_steps_per_cpu_s": n * int(steps) / cpu if cpu > 0 else None,
                  "phi": float(phi) if phi not in ("", "nan") else None, "peak_rss_kb": int(rss),
                  "load_average_1min": float(open("/proc/loadavg").read().split()[0])}))
EOF
}

# rigtwin: the example scenes with the initial state and N of this run.
run_rigtwin() {  # run_rigtwin SCENE ROUND
  local scene=$1 rnd=$2 dir=$WORK/rigtwin_${1}_r$2_s$seed toml
  mkdir -p "$dir"
  toml=$dir/scene.toml
  if [ "$scene" = S1 ]; then
    sed -e "s#^path = .*#path = \"$init\"#" "$ROOT/examples/scenes/s1_settle.toml" > "$toml"
  else
    local settled=$WORK/settled_rigtwin_r${rnd}_s$seed.data
    python3 "$PEERS/phi.py" --todata "$WORK/rigtwin_S1_r${rnd}_s$seed/dump.lammpstrj" "$settled" >&2
    # S2 from the settled bed: no settle stage, vibrate + rest as the peers.
    python3 - "$ROOT/examples/scenes/s2_vibrate.toml" "$toml" "$settled" "$S2T" <<'EOF'
import re, sys
src, dst, data, t = sys.argv[1:5]
text = open(src).read()
text = re.sub(r'^path = .*$', 'path = "%s"' % data, text, flags=re.M)
# drop the settle stage: the bed comes settled from S1
text = re.sub(r'\[\[stages\]\]\nkind = "settle"\n(?:[^\[\n][^\n]*\n)*\n', '', text)
cycles = round(float(t) * 30.0)
text = re.sub(r'^cycles = .*$', 'cycles = %d' % cycles, text, flags=re.M)
open(dst, "w").write(text)
EOF
  fi
  /usr/bin/time -v "$RIGTWIN" sim run "$toml" --json --threads "$THREADS" --out "$dir" > "$dir/summary.json" 2> "$dir/time.txt" || {
    echo "peers.sh: rigtwin failed on $scene, see $dir/time.txt" >&2; tail -5 "$dir/time.txt" >&2; exit 1; }
  local steps phi wall rss
  steps=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['steps'])" "$dir/summary.json")
  phi=$(python3 "$PEERS/phi.py" "$dir/dump.lammpstrj" | sed -n 's/^phi=//p')
  wall=$(wall_of "$dir/time.txt")
  rss=$(grep 'Maximum resident set size' "$dir/time.txt" | awk '{print $NF}')
  record rigtwin "$scene" "$rnd" "$steps" "$wall" "$phi" "$rss" "$N" "$(cpu_of "$dir/time.txt")"
}

run_peer() {  # run_peer CODE SCENE ROUND
  local code=$1 scene=$2 rnd=$3 line detail
  local pw=$WORK/${code}_r${rnd}_s$seed
  mkdir -p "$pw"
  [ -f "$pw/$(basename "$init")" ] || cp "$init" "$pw/"
  [ -f "$pw/floor.stl" ] || cp "$WORK/floor.stl" "$pw/"
  local out
  out=$(WORK=$pw SEED=$seed NP=1 T=$([ "$scene" = S2 ] && echo "$S2T" || echo 0.20) bash "$PEERS/run.sh" "$code" "$scene" "$N" 2> "$pw/$scene.stderr")
  line=$(echo "$out" | tail -1)
  detail=$(echo "$out" | grep '^detail:' | tail -1)
  local steps wall phi rss
  steps=$(echo "$line" | sed -n 's/.*steps=\([0-9]*\).*/\1/p')
  wall=$(echo "$line" | sed -n 's/.*wall_s=\([0-9.]*\).*/\1/p')
  phi=$(echo "$line" | sed -n 's/.*phi=\(nan\|[0-9.][0-9.]*\).*/\1/p')  # nan: a bed too shallow for phi.py's region
  rss=$(echo "$detail" | sed -n 's/.*peak_rss_kB_per_rank=\([0-9]*\).*/\1/p')
  [ -n "$wall" ] && [ -n "$phi" ] || { echo "peers.sh: could not read $code's result line: '$line'" >&2; exit 1; }
  local log cpu=0
  log=$(echo "$detail" | sed -n 's/.*log=\([^ ]*\).*/\1/p')
  [ -n "$log" ] && [ -f "${log%.log}.time" ] && cpu=$(cpu_of "${log%.log}.time")
  record "$code" "$scene" "$rnd" "$steps" "$wall" "$phi" "${rss:-0}" "$N" "$cpu"
}

IFS=, read -r -a codes <<< "$CODES"
IFS=, read -r -a scenes <<< "$SCENES"
IFS=, read -r -a seeds <<< "$SEEDS"
turn=0
for ((r = 1; r <= ROUNDS; ++r)); do
 for seed in "${seeds[@]}"; do
  make_init "$seed"
  for scene in "${scenes[@]}"; do
    # rotate the order every round and seed so no code always runs first (or on a warm machine)
    order=()
    for ((k = 0; k < ${#codes[@]}; ++k)); do order+=("${codes[$(((k + turn) % ${#codes[@]}))]}"); done
    turn=$((turn + 1))
    for code in "${order[@]}"; do
      echo "peers.sh: round $r/$ROUNDS seed $seed $scene $code ..." >&2
      if [ "$code" = rigtwin ]; then run_rigtwin "$scene" "$r"; else run_peer "$code" "$scene" "$r"; fi
      tail -1 "$RESULTS" >&2
    done
  done
 done
done

python3 - "$RESULTS" "$THREADS" <<'EOF'
import json, platform, statistics, subprocess, sys
rows = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
def cpu():
    try:
        for l in open("/proc/cpuinfo"):
            if l.startswith("model name"): return l.split(":", 1)[1].strip()
    except OSError: pass
    return platform.processor()
out = {"machine": {"cpu": cpu(), "cores": __import__("os").cpu_count()}, "rigtwin_threads": int(sys.argv[2]),
       "peer_ranks": 1, "runs": rows, "scenes": {}}
for scene in sorted({r["scene"] for r in rows}):
    s = {}
    for code in sorted({r["code"] for r in rows if r["scene"] == scene}):
        rs = [r for r in rows if r["scene"] == scene and r["code"] == code]
        rates = [r["particle_steps_per_s"] for r in rs]
        cpu_rates = [r["particle_steps_per_cpu_s"] for r in rs if r.get("particle_steps_per_cpu_s")]
        phis = [r["phi"] for r in rs if r["phi"] is not None]
        by_seed = {}
        for r in rs:
            if r["phi"] is not None: by_seed.setdefault(r.get("seed", 12345), []).append(r["phi"])
        s[code] = {"particle_steps_per_s_median": statistics.median(rates),
                   "particle_steps_per_s_min": min(rates), "particle_steps_per_s_max": max(rates),
                   "particle_steps_per_cpu_s_median": statistics.median(cpu_rates) if cpu_rates else None,
                   "phi_mean": statistics.fmean(phis) if phis else None,
                   "phi_spread": (max(phis) - min(phis)) if len(phis) > 1 else None,
                   "phi_stdev": statistics.stdev(phis) if len(phis) > 1 else None,
                   "phi_by_seed": {str(k): statistics.fmean(v) for k, v in sorted(by_seed.items())},
                   "runs": len(rs)}
    if "rigtwin" in s:
        for peer in ("liggghts", "lammps"):
            if peer in s:
                s["ratio_rigtwin_over_" + peer] = s["rigtwin"]["particle_steps_per_s_median"] / s[peer]["particle_steps_per_s_median"]
                a, b = s["rigtwin"]["particle_steps_per_cpu_s_median"], s[peer]["particle_steps_per_cpu_s_median"]
                if a and b: s["cpu_ratio_rigtwin_over_" + peer] = a / b
                if s["rigtwin"]["phi_mean"] is not None and s[peer]["phi_mean"] is not None:
                    s["phi_difference_rigtwin_minus_" + peer] = s["rigtwin"]["phi_mean"] - s[peer]["phi_mean"]
                # paired by seed: the same initial bed in both codes
                common = sorted(set(s["rigtwin"]["phi_by_seed"]) & set(s[peer]["phi_by_seed"]))
                d = [s["rigtwin"]["phi_by_seed"][k] - s[peer]["phi_by_seed"][k] for k in common]
                if len(d) > 1:
                    s["phi_paired_difference_stdev_rigtwin_minus_" + peer] = statistics.stdev(d)
    out["scenes"][scene] = s
print(json.dumps(out, indent=2))
EOF
