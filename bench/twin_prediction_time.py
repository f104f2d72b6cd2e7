#!/usr/bin/env python3
"""Wall and CPU time of the twin's default prediction (issue 14: "a converged, extrapolated
prediction of one experiment with 3 replicas at the default size in <= 90 s wall on this 2-core
machine").

  twin_prediction_time.py [--rigtwin build/rigtwin] [--experiments 5,3,11] [--repeats 2]
                          [--flags "..."] > docs/twin_prediction_time.json
  twin_prediction_time.py --report docs/twin_prediction_time.json   # the Markdown table

Each run is `rigtwin twin run --db F --experiment E --json` on its defaults (3 replicas, all at
once, the step rule's dt, the stop rule) in a fresh lab database made by `rigtwin demo --no-twin`
(the embedded demo: iron 30 +- 6 um, experiments 3, 5 and 11 have sensor runs), so every run
pays its own three settles and nothing is reused. Kept per run: the wall time, the CPU time of the
process and its threads (os.wait4: user + system), the prediction (value, u, law, converged) and
each replica's vibrated cycles. Summary per experiment: the mean wall and CPU time and their
standard deviation over the repeats (n - 1). Run it on an otherwise idle machine: the load
average at the start and end is recorded beside the figures.
"""
import argparse
import json
import os
import shlex
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import twin_size_study  # noqa: E402  (machine())


def machine():
    """The machine facts of twin_size_study.py (one definition), the load at the start included."""
    return twin_size_study.machine()


def run_one(rigtwin, experiment, flags, workdir):
    subprocess.run([rigtwin, "demo", "--no-twin", "--dir", workdir], check=True, capture_output=True)
    db = os.path.join(workdir, "rigtwin-demo.db")
    cmd = [rigtwin, "twin", "run", "--db", db, "--experiment", str(experiment), "--json"] + flags
    t0 = time.monotonic()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    out, err = proc.communicate()
    wall = time.monotonic() - t0
    # communicate() has reaped the child; its rusage is in the children's totals.
    return cmd, proc.returncode, out, err, wall


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rigtwin", default="build/rigtwin")
    ap.add_argument("--experiments", default="5,3,11")
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--flags", default="", help="extra `twin run` flags, e.g. \"--dt-s 2e-6\"")
    ap.add_argument("--report", help="print the Markdown table of a JSON written before")
    a = ap.parse_args()
    if a.report:
        with open(a.report) as f:
            d = json.load(f)
        sittings = [("", d)] + ([(" (earlier sitting)", d["earlier_sitting"])] if "earlier_sitting" in d else [])
        print("| experiment | f (Hz) | runs | wall s (mean ± sd) | CPU s | replicas' cycles | converged | ρ predicted ± u |")
        print("|---:|---:|---:|---:|---:|---|:-:|---:|")
        for tag, sit in sittings:
            for s in sit["summary"]:
                cyc = ", ".join(f"{c:.1f}" for c in (s["vibrated_cycles"][0] or []))
                pred = s["prediction"].split("; ")[0]
                print(f"| {s['experiment']}{tag} | {s['frequency_hz']:.1f} | {s['runs']} | {s['wall_s_mean']:.1f} ± "
                      f"{s['wall_s_sd']:.1f} | {s['cpu_s_mean']:.0f} ± {s['cpu_s_sd']:.0f} | {cyc} | "
                      f"{'yes' if s['converged'] else 'no'} | {pred} |")
        return 0
    if a.repeats < 1:
        ap.error("--repeats must be at least 1")
    rigtwin = os.path.abspath(a.rigtwin)
    flags = shlex.split(a.flags)
    doc = {"program": "bench/twin_prediction_time.py", "command": " ".join(map(shlex.quote, sys.argv)),
           "machine": machine(), "started_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
           "flags": flags, "cpu_s_means": "user + system of the rigtwin process and all its threads (os.wait4)",
           "runs": [], "summary": []}
    version = subprocess.run([rigtwin, "--version"], capture_output=True, text=True).stdout.strip()
    doc["rigtwin_version"] = version
    doc["commit"] = twin_size_study.git_commit(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    for e in [int(x) for x in a.experiments.split(",") if x]:
        rows = []
        for k in range(a.repeats):
            work = tempfile.mkdtemp(prefix=f"rt-time-e{e}-")
            try:
                before = os.times()
                cmd, rc, out, err, wall = run_one(rigtwin, e, flags, work)
                after = os.times()
                cpu = (after.children_user - before.children_user) + (after.children_system - before.children_system)
                row = {"experiment": e, "repeat": k, "exit_status": rc, "wall_s": wall, "cpu_s": cpu,
                       "command": " ".join(map(shlex.quote, cmd))}
                if rc != 0:
                    row["error"] = err.strip().splitlines()[-1] if err.strip() else "(no stderr)"
                else:
                    j = json.loads(out)
                    p = j["prediction"]
                    row.update({k2: p.get(k2) for k2 in ("packing_density_bulk_eq8", "packing_density_bulk_eq8_u",
                                                         "law", "converged", "replicas", "particles")})
                    row["dt_s"] = j.get("dt_s")
                    row["frequency_hz"] = min(m["frequency_hz"] for m in j["motion"])
                    row["replica_vibrated_cycles"] = [r.get("results", {}).get("vibrated_cycles")
                                                      for r in j.get("replica_runs", [])] or None
                rows.append(row)
                doc["runs"].append(row)
                print(f"experiment {e} repeat {k}: {wall:.1f} s wall, {cpu:.1f} s CPU, exit {rc}", file=sys.stderr)
            finally:
                shutil.rmtree(work, ignore_errors=True)
        ok = [r for r in rows if r["exit_status"] == 0]
        if not ok:
            continue
        walls = [r["wall_s"] for r in ok]
        cpus = [r["cpu_s"] for r in ok]
        doc["summary"].append({
            "experiment": e, "frequency_hz": ok[0]["frequency_hz"], "runs": len(ok),
            "wall_s_mean": statistics.mean(walls), "wall_s_sd": statistics.stdev(walls) if len(walls) > 1 else 0.0,
            "cpu_s_mean": statistics.mean(cpus), "cpu_s_sd": statistics.stdev(cpus) if len(cpus) > 1 else 0.0,
            "vibrated_cycles": [r.get("replica_vibrated_cycles") for r in ok],
            "converged": all(bool(r["converged"]) for r in ok),
            "prediction": "; ".join(f"{r['packing_density_bulk_eq8']:.3f} ± {r['packing_density_bulk_eq8_u']:.3f}"
                                    for r in ok)})
    doc["machine"]["load_average_1_5_15_min_at_end"] = list(os.getloadavg())
    doc["finished_utc"] = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
    json.dump(doc, sys.stdout, indent=1)
    print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
