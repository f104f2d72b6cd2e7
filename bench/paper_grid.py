#!/usr/bin/env python3
"""The paper's frequency grid (Yang et al. 2020, Fig. 7-9) and Table 1's linear spring, run with
the twin (issue 14, "The paper, checked rather than assumed"). Drives the `rigtwin` binary and
prints ONE JSON document (docs/paper_grid.json, cited from docs/twin.md "The paper's grid ...").

  bench/paper_grid.py [--rigtwin build/rigtwin] [--dir build/paper_grid] [options] > docs/paper_grid.json
  bench/paper_grid.py --check FILE.json        # smoke check: the fields are present and finite
  bench/paper_grid.py --tables FILE.json       # its Markdown tables (docs/twin.md)

(a) Grid: `rigtwin demo --no-twin` makes the demo lab (iron 30 +- 6 um, `demo-iron-30um`, in the
30 mm container `demo-30mm`), then one `rigtwin sweep` runs A x f on x and z (the paper's 2-D
vibration), every point with the same settings, from one settled bed. Per point: the Eq. 8 bulk
density after the rest and the slabs A/B/C, Gamma = A (2 pi f)^2 / g, and the stroboscopic
series (`rigtwin export series`): its last window's mean and scatter (sample sd), which is the
uncertainty given (the sweep runs no replicas, so bed-to-bed scatter is not in it).
(b) Table 1: for each k_n a base scene (`[contact] normal = "linear_spring_dashpot"`) with a
fixed step of t_c / steps_per_contact (t_c = pi sqrt(m*/k_n) of the smallest pair, capped at the
twin's default step) replaces the twin's material, contact law and step (`--scene`); the settled
bed of that law (no vibration, as Table 1) gives porosity 1 - phi at A, B, C and 1 - Eq. 8 bulk.
The sweep needs a point to run, so each k_n bed is then shaken for one period of 10 nm at 1 kHz
(Gamma 4e-5), which is not reported; the numbers are the settle run's.

Python 3 standard library only. Runs niced (--nice, default 15), one job at a time.
"""
import argparse
import csv
import io
import json
import math
import os
import platform
import subprocess
import sys
import time

G = 9.81            # m/s^2, the DEM's gravity (the twin's scenes)
G_STANDARD = 9.80665  # m/s^2, what the twin's Gamma (model::vibration_intensity) divides by
# Yang et al. 2020, Table 1: porosity against k_n (x 1e10 N/m), 30 um rows (E1 mono, G1 Gaussian).
PAPER_KN_N_M = [0.05e10, 0.1e10, 0.5e10, 1e10, 5e10, 8e10, 9e10]
PAPER_TABLE1 = {
    "AE": [0.175, 0.255, 0.348, 0.351, 0.364, 0.367, 0.368],
    "BE": [0.245, 0.285, 0.35, 0.355, 0.365, 0.367, 0.37],
    "CE": [0.34, 0.335, 0.365, 0.365, 0.372, 0.371, 0.371],
    "AG": [0.13, 0.221, 0.302, 0.351, 0.339, 0.341, 0.342],
    "BG": [0.18, 0.256, 0.318, 0.355, 0.339, 0.342, 0.344],
    "CG": [0.26, 0.312, 0.328, 0.365, 0.348, 0.349, 0.35],
    "AE1": [0.32, 0.37, 0.42, 0.446, 0.455, 0.458, 0.461],
    "BE1": [0.33, 0.375, 0.425, 0.448, 0.456, 0.458, 0.463],
    "CE1": [0.34, 0.379, 0.429, 0.451, 0.458, 0.459, 0.464],
    "AG1": [0.35, 0.38, 0.43, 0.45, 0.46, 0.465, 0.478],
    "BG1": [0.355, 0.386, 0.433, 0.455, 0.468, 0.469, 0.48],
    "CG1": [0.358, 0.389, 0.436, 0.456, 0.468, 0.473, 0.485],
}


def finite(x):
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def num(x):
    """A JSON number or null (never NaN)."""
    return x if finite(x) else None


class Runner:
    def __init__(self, rigtwin, nice):
        self.rigtwin = rigtwin
        self.nice = nice
        self.commands = []

    def run(self, args, cwd, record=True, allow_fail=False):
        cmd = ([] if self.nice is None else ["nice", "-n", str(self.nice)]) + [self.rigtwin] + args
        t0 = time.monotonic()
        p = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
        wall = time.monotonic() - t0
        if record:
            self.commands.append({"cwd": cwd, "command": " ".join(cmd), "wall_s": round(wall, 2), "rc": p.returncode})
        if p.returncode != 0 and allow_fail:
            lines = [l for l in p.stderr.splitlines() if "failed" in l or "error" in l]
            return {"failed": (lines[0] if lines else p.stderr.strip()[-300:]), "rc": p.returncode}
        if p.returncode != 0:
            sys.stderr.write(p.stderr[-4000:])
            raise SystemExit(f"paper_grid: command failed (rc {p.returncode}): {' '.join(cmd)}")
        return p.stdout


def machine():
    model, cores = None, 0
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name") and model is None:
                    model = line.split(":", 1)[1].strip()
                if line.startswith("processor"):
                    cores += 1
    except OSError:
        pass
    return {"cpu_model": model or platform.processor(), "cores": cores or os.cpu_count(),
            "system": platform.platform()}


def git_commit():
    here = os.path.dirname(os.path.abspath(__file__))
    try:
        c = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True, text=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=here,
                               capture_output=True, text=True).stdout.strip()
        return c, bool(dirty)
    except OSError:
        return None, None


def strobe(runner, db, sim_id, cwd, window):
    """The stroboscopic Eq. 8 series of one run: readings, last window mean and sample sd."""
    text = runner.run(["export", "series", "--db", db, "--simulation", str(sim_id)], cwd, record=False)
    rows = list(csv.DictReader(io.StringIO(text)))
    key = "strobe_packing_density_bulk_eq8"
    vals = [(float(r["t_s"]), float(r[key])) for r in rows if r.get(key) not in (None, "", "nan")]
    vals = [(t, v) for t, v in vals if math.isfinite(v)]
    out = {"t_s": [t for t, _ in vals], "packing_density_bulk_eq8": [v for _, v in vals]}
    last = [v for _, v in vals[-window:]]
    if last:
        m = sum(last) / len(last)
        sd = math.sqrt(sum((v - m) ** 2 for v in last) / (len(last) - 1)) if len(last) > 1 else None
        out.update({"last_window_readings": len(last), "last_window_mean": m, "last_window_sd": sd,
                    "first_to_last_change": vals[-1][1] - vals[0][1]})
    return out


def fill_flags(height_mm, density):
    if height_mm is None:
        return []
    return ["--fill-height-mm", repr(height_mm), "--initial-density", repr(density)]


def run_grid(a, runner, lab, db):
    amps = [float(x) for x in a.amplitudes_mm.split(",")]
    freqs = [float(x) for x in a.frequencies_hz.split(",")]
    args = ["sweep", "--db", db, "--powder", a.powder, "--container", a.container,
            "--amplitudes-mm", a.amplitudes_mm, "--frequencies-hz", a.frequencies_hz, "--axes", "xz",
            "--jobs", "1", "--particles", str(a.particles), "--cycles", str(a.cycles),
            "--settle-window-cycles", "0", "--max-vibration-s", str(a.max_vibration_s),
            "--dt-s", str(a.dt_s), "--seed", str(a.seed), "--name", "paper-grid"] + fill_flags(a.fill_height_mm, a.initial_density) + ["--json"]
    doc = json.loads(runner.run(args, lab))
    pts = []
    for p in doc["points"]:
        r = p["results"]
        s = strobe(runner, db, p["simulation_id"], lab, a.strobe_window)
        u_strobe = s.get("last_window_sd")
        pts.append({
            "amplitude_mm": p["amplitude_mm"], "frequency_hz": p["frequency_hz"],
            "gamma": p["vibration_intensity"],
            "gamma_check": p["amplitude_mm"] * 1e-3 * (2 * math.pi * p["frequency_hz"]) ** 2 / G_STANDARD,
            "gamma_dem_gravity": p["amplitude_mm"] * 1e-3 * (2 * math.pi * p["frequency_hz"]) ** 2 / G,
            "packing_density_bulk_eq8": num(r.get("packing_density_bulk_eq8")),
            "packing_density_bulk_eq8_gauge_u": num(r.get("packing_density_bulk_eq8_u")),
            "packing_density_bulk_eq8_u": num(u_strobe),
            "packing_density_a": num(r.get("packing_density_a")),
            "packing_density_b": num(r.get("packing_density_b")),
            "packing_density_c": num(r.get("packing_density_c")),
            "strobe": s,
            "vibrated_cycles": num(r.get("vibrated_cycles")), "vibrated_s": num(r.get("vibrated_s")),
            "steps": num(r.get("steps")), "max_overlap_over_radius": num(r.get("max_overlap_over_radius")),
            "particles": p["particles"], "wall_s": p.get("wall_s"), "simulation_id": p["simulation_id"],
            "reused": p.get("reused"),
        })
    settle = settle_result(runner, db, lab, doc["settled_bed"])
    return {"amplitudes_mm": amps, "frequencies_hz": freqs, "settled_bed": settle, "points": pts,
            "points_wall_s_sum": sum(p["wall_s"] or 0.0 for p in pts), "points_steps_sum": sum(p["steps"] or 0 for p in pts),
            "answers": answers(pts, amps, a.z_significant)}


def u_of(p):
    u = p["packing_density_bulk_eq8_u"]
    return u if finite(u) else 0.0


def answers(pts, amps, z_sig):
    """Fig. 7/8: rise then fall with f per A; f of the maximum against A. Fig. 9: same Gamma,
    different rho (interpolated in ln Gamma along the other amplitude's curve)."""
    per_a = []
    curves = {}
    for am in amps:
        c = sorted([p for p in pts if p["amplitude_mm"] == am and finite(p["packing_density_bulk_eq8"])],
                   key=lambda p: p["frequency_hz"])
        curves[am] = c
        if not c:
            continue
        i = max(range(len(c)), key=lambda k: c[k]["packing_density_bulk_eq8"])
        top, lo, hi = c[i], c[0], c[-1]

        def z(p, q):
            du = math.hypot(u_of(p), u_of(q))
            d = p["packing_density_bulk_eq8"] - q["packing_density_bulk_eq8"]
            return d / du if du > 0 else (math.inf if d > 0 else -math.inf if d < 0 else 0.0)

        # Significant when some point below f_max and some point above it lie > z_sig combined u
        # under the maximum (the lowest or highest f alone may carry a large strobe scatter).
        z_rise = max((z(top, p) for p in c[:i]), default=0.0)
        z_fall = max((z(top, p) for p in c[i + 1:]), default=0.0)
        per_a.append({
            "amplitude_mm": am, "frequency_of_max_hz": top["frequency_hz"],
            "packing_density_max": top["packing_density_bulk_eq8"], "packing_density_max_u": u_of(top),
            "rise_from_lowest_f": top["packing_density_bulk_eq8"] - lo["packing_density_bulk_eq8"],
            "rise_z": num(z_rise), "rise_z_note": "largest z of (max - point) over the points below f_max",
            "fall_to_highest_f": top["packing_density_bulk_eq8"] - hi["packing_density_bulk_eq8"],
            "fall_z": num(z_fall), "fall_z_note": "largest z of (max - point) over the points above f_max",
            "rises_then_falls": bool(0 < i < len(c) - 1 and z_rise > z_sig and z_fall > z_sig),
            "span": max(p["packing_density_bulk_eq8"] for p in c) - min(p["packing_density_bulk_eq8"] for p in c),
        })
    fmax = [(r["amplitude_mm"], r["frequency_of_max_hz"]) for r in per_a]
    falls = None
    if len(fmax) >= 2:
        falls = all(fmax[k + 1][1] < fmax[k][1] for k in range(len(fmax) - 1))
    # Fig. 9: each point of one amplitude against the other amplitude's curve at the same Gamma.
    same_gamma = []
    for am in amps:
        for other in amps:
            if other == am or len(curves.get(other, [])) < 2:
                continue
            oc = curves[other]
            for p in curves.get(am, []):
                g = p["gamma"]
                for q0, q1 in zip(oc, oc[1:]):
                    if q0["gamma"] <= g <= q1["gamma"]:
                        w = (math.log(g) - math.log(q0["gamma"])) / (math.log(q1["gamma"]) - math.log(q0["gamma"]))
                        rho = (1 - w) * q0["packing_density_bulk_eq8"] + w * q1["packing_density_bulk_eq8"]
                        u = math.hypot((1 - w) * u_of(q0), w * u_of(q1))
                        d = p["packing_density_bulk_eq8"] - rho
                        du = math.hypot(u_of(p), u)
                        same_gamma.append({"gamma": g, "amplitude_mm": am, "frequency_hz": p["frequency_hz"],
                                           "packing_density": p["packing_density_bulk_eq8"],
                                           "other_amplitude_mm": other, "other_packing_density_at_gamma": rho,
                                           "difference": d, "z": num(d / du) if du > 0 else None})
                        break
    zs = [abs(s["z"]) for s in same_gamma if s["z"] is not None]
    return {"per_amplitude": per_a, "frequency_of_max_falls_with_amplitude": falls,
            "same_gamma": same_gamma,
            "same_gamma_max_abs_difference": max((abs(s["difference"]) for s in same_gamma), default=None),
            "same_gamma_max_abs_z": max(zs, default=None),
            "same_gamma_different_rho": (max(zs) > z_sig) if zs else None,
            "z_significant": z_sig}


def settle_result(runner, db, cwd, checkpoint):
    """The settle run whose checkpoint the sweep used: its results and physics summary."""
    runs = json.loads(runner.run(["twin", "list", "--db", db, "--kind", "settle", "--json"], cwd, record=False))
    folder = os.path.dirname(checkpoint).replace(os.sep, "/")
    for s in runs:
        if folder.endswith(s["output_dir"]) or s["output_dir"].endswith(folder):
            return {"simulation_id": s.get("simulation_id"), "particles": s["particles"], "dt_s": s["dt_s"],
                    "wall_s": s.get("wall_s"),
                    "results": {k: num(v) for k, v in s["results"].items()},
                    "stop_reason": s.get("physics", {}).get("stages", [{}])[-1].get("stop_reason"),
                    "normal_model": next((t["model"] for t in s.get("physics", {}).get("terms", [])
                                          if t["term"] == "normal"), None),
                    "adhesion": next((t["model"] + (" (active)" if t["active"] else " (skipped)")
                                      for t in s.get("physics", {}).get("terms", []) if t["term"] == "adhesion"), None),
                    "notes": s.get("physics", {}).get("notes", [])}
    raise SystemExit(f"paper_grid: no settle run for {checkpoint}")


BASE_SCENE = """# Table 1's linear spring (bench/paper_grid.py). Only [[materials]], [contact] and [time_step]
# are used by the twin (--scene); the rest makes the file a valid scene.
[scene]
name = "linear spring k_n = {k:g} N/m"

[[materials]]
name = "iron"
youngs_modulus_pa = 2.11e11
poisson_ratio = 0.29
density_kg_m3 = {rho_s}
restitution = 0.527
friction = 0.3
rolling_friction = 0.015
surface_energy_j_m2 = 0.0
rolling_damping = 0.3

[contact]
normal = "linear_spring_dashpot"
linear_stiffness_n_m = {k_s}
tangential = "mindlin_history"
rolling = "cdt"
adhesion = "none"

[time_step]
fixed_s = {dt_s}

[container]
diameter_m = 3e-4
height_m = 1e-3

[particles]
material = "iron"
count = 10

[particles.psd]
kind = "mono"
diameter_m = 3e-5

[insertion]
method = "random"
seed = 1

[[stages]]
kind = "settle"
max_time_s = 1e-3
"""


def run_kn(a, runner, lab, db):
    powders = json.loads(runner.run(["powder", "list", "--db", db, "--json"], lab, record=False))
    pw = next(p for p in powders if p["name"] == a.powder)
    rho_p = pw["particle_density_kg_m3"]
    d_mean = pw["mean_um"] * 1e-6
    d_min = (pw["mean_um"] - 3.0 * pw["std_um"]) * 1e-6  # the PSD's 3-sigma cut (scene cut_sigmas = 3)
    m_min = rho_p * math.pi / 6 * d_min ** 3
    m_mean = rho_p * math.pi / 6 * d_mean ** 3
    rows = []
    os.makedirs(os.path.join(lab, "kn"), exist_ok=True)
    for k in [float(x) for x in a.kn_n_m.split(",")]:
        t_c_min = math.pi * math.sqrt(0.5 * m_min / k)    # smallest pair, m* = m/2
        t_c_mean = math.pi * math.sqrt(0.5 * m_mean / k)
        dt = min(a.dt_s, t_c_min / a.kn_steps_per_contact)
        dt = float(f"{dt:.3g}")
        base = os.path.join("kn", f"base_kn_{k:g}.toml")
        with open(os.path.join(lab, base), "w") as f:
            f.write(BASE_SCENE.format(k=k, k_s=repr(k), dt_s=repr(dt), rho_s=repr(rho_p)))
        args = ["sweep", "--db", db, "--powder", a.powder, "--container", a.container, "--scene", base,
                "--amplitudes-mm", "1e-05", "--frequencies-hz", "1000", "--axes", "z", "--jobs", "1",
                "--particles", str(a.particles), "--cycles", "1", "--settle-window-cycles", "0",
                "--dt-s", repr(dt), "--seed", str(a.seed), "--name", f"kn {k:g}"] + fill_flags(a.kn_fill_height_mm, a.initial_density) + ["--json"]
        res = runner.run(args, lab, allow_fail=True)
        if isinstance(res, dict):  # the run refused or failed: say so, keep going
            rows.append({"k_n_n_m": k, "dt_s": dt, "contact_time_smallest_pair_s": t_c_min,
                         "contact_time_mean_pair_s": t_c_mean, "steps_per_contact_smallest_pair": t_c_min / dt,
                         "k_n_d_over_m_g": k * d_mean / (m_mean * G), "failed": res["failed"], "base_scene": base})
            continue
        doc = json.loads(res)
        s = settle_result(runner, db, lab, doc["settled_bed"])
        r = s["results"]
        por = {}
        for pos in "abc":
            phi = r.get(f"packing_density_{pos}")
            por[f"porosity_{pos}"] = (1 - phi) if finite(phi) else None
        bulk = r.get("packing_density_bulk_eq8")
        # Overlap under the twin bed's own weight at A (as bench/paper_table1.cpp: hydrostatic, Z = 6).
        h = r.get("bed_height_m")
        za = r.get("position_a_height_m")
        phi_a = r.get("packing_density_a")
        overlap = None
        if finite(h) and finite(za) and finite(phi_a):
            sigma = phi_a * rho_p * G * max(h - za, 0.0)
            force = math.pi * d_mean ** 2 * sigma / (phi_a * 6.0)
            overlap = force / k / d_mean
        rows.append({"k_n_n_m": k, "dt_s": dt, "contact_time_smallest_pair_s": t_c_min,
                     "contact_time_mean_pair_s": t_c_mean, "steps_per_contact_smallest_pair": t_c_min / dt,
                     "k_n_d_over_m_g": k * d_mean / (m_mean * G),
                     **por, "porosity_bulk_eq8": (1 - bulk) if finite(bulk) else None,
                     "packing_density_bulk_eq8_gauge_u": r.get("packing_density_bulk_eq8_u"),
                     "overlap_under_weight_at_a_over_diameter": overlap,
                     "max_overlap_over_radius": r.get("max_overlap_over_radius"),
                     "coordination_number": r.get("coordination_number"),
                     "kinetic_energy_j": r.get("kinetic_energy_j"), "bed_height_m": h,
                     "particles": s["particles"], "steps": r.get("steps"), "settle_stop_reason": s["stop_reason"],
                     "normal_model": s["normal_model"], "adhesion": s["adhesion"],
                     "settle_simulation_id": s["simulation_id"], "settle_wall_s": s["wall_s"],
                     "vibrate_point_wall_s": doc["points"][0].get("wall_s"), "base_scene": base})
    paper_kd = {"300um": [k * 300e-6 / (7980 * math.pi / 6 * 300e-6 ** 3 * G) for k in PAPER_KN_N_M],
                "30um": [k * 30e-6 / (7980 * math.pi / 6 * 30e-6 ** 3 * G) for k in PAPER_KN_N_M]}
    return {"rows": rows, "paper_table1": {"k_n_n_m": PAPER_KN_N_M, "porosity": PAPER_TABLE1,
                                           "k_n_d_over_m_g": paper_kd},
            "particle_density_kg_m3": rho_p, "mean_diameter_m": d_mean, "smallest_diameter_m": d_min}


def check(path):
    """Smoke check: the fields the docs cite are present and finite."""
    with open(path) as f:
        d = json.load(f)
    bad = []

    def need(obj, key, where):
        if key not in obj:
            bad.append(f"{where}.{key} missing")
        elif not finite(obj[key]):
            bad.append(f"{where}.{key} = {obj[key]!r} not finite")

    for k in ("machine", "git_commit", "commands", "settings", "grid", "linear_spring"):
        if k not in d:
            bad.append(f"{k} missing")
    if not bad:
        need(d["machine"], "cores", "machine")
        for i, p in enumerate(d["grid"]["points"]):
            for k in ("amplitude_mm", "frequency_hz", "gamma", "packing_density_bulk_eq8",
                      "packing_density_bulk_eq8_u", "packing_density_bulk_eq8_gauge_u"):
                need(p, k, f"grid.points[{i}]")
            for k in ("packing_density_a", "packing_density_b", "packing_density_c"):
                if k not in p:
                    bad.append(f"grid.points[{i}].{k} missing")
            if finite(p.get("gamma")) and abs(p["gamma"] - p["gamma_check"]) > 1e-9 * p["gamma"]:
                bad.append(f"grid.points[{i}].gamma {p['gamma']} != A (2 pi f)^2 / g = {p['gamma_check']}")
        if not d["grid"]["points"]:
            bad.append("grid.points empty")
        for r in d["grid"]["answers"]["per_amplitude"]:
            need(r, "frequency_of_max_hz", "grid.answers.per_amplitude")
        ok_rows = [r for r in d["linear_spring"]["rows"] if "failed" not in r]
        if not ok_rows:
            bad.append("linear_spring: no k_n row ran")
        for i, r in enumerate(ok_rows):
            for k in ("k_n_n_m", "dt_s", "contact_time_smallest_pair_s", "porosity_bulk_eq8", "steps_per_contact_smallest_pair"):
                need(r, k, f"linear_spring.rows[{i}]")
            if finite(r.get("steps_per_contact_smallest_pair")) and r["steps_per_contact_smallest_pair"] < 19.9:
                bad.append(f"linear_spring.rows[{i}]: contact resolved by < 20 steps")
        if not d["linear_spring"]["rows"]:
            bad.append("linear_spring.rows empty")
        need(d, "total_wall_s", "")
    if bad:
        print("paper_grid check FAILED:\n  " + "\n  ".join(bad))
        return 1
    print(f"paper_grid check ok: {len(d['grid']['points'])} grid points, {len(d['linear_spring']['rows'])} k_n rows")
    return 0


def fmt(x, spec=".4f"):
    return "n/a" if x is None else format(x, spec)


def tables(path):
    """The Markdown tables of docs/twin.md from a document this script printed."""
    with open(path) as f:
        d = json.load(f)
    g = d.get("grid")
    if g:
        print("| A (mm) | f (Hz) | Γ | ρ Eq. 8 after rest | u (strobe sd, last 3) | strobe mean, last 3 | A | B | C |")
        print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
        for p in g["points"]:
            print(f"| {p['amplitude_mm']:g} | {p['frequency_hz']:g} | {p['gamma']:.3f} | "
                  f"{fmt(p['packing_density_bulk_eq8'])} | {fmt(p['packing_density_bulk_eq8_u'])} | "
                  f"{fmt(p['strobe'].get('last_window_mean'))} | {fmt(p['packing_density_a'], '.3f')} | "
                  f"{fmt(p['packing_density_b'], '.3f')} | {fmt(p['packing_density_c'], '.3f')} |")
        print()
        for r in g["answers"]["per_amplitude"]:
            print(f"A {r['amplitude_mm']:g} mm: max at {r['frequency_of_max_hz']:g} Hz, rise {r['rise_from_lowest_f']:+.4f} "
                  f"(z {fmt(r['rise_z'], '.1f')}), fall {r['fall_to_highest_f']:+.4f} (z {fmt(r['fall_z'], '.1f')}), "
                  f"rises then falls: {r['rises_then_falls']}, span {r['span']:.4f}")
        a = g["answers"]
        print(f"f of max falls with A: {a['frequency_of_max_falls_with_amplitude']}; same Γ: max |Δρ| "
              f"{fmt(a['same_gamma_max_abs_difference'])}, max |z| {fmt(a['same_gamma_max_abs_z'], '.1f')}, "
              f"different: {a['same_gamma_different_rho']}")
        print()
    ls = d["linear_spring"]
    print("| k_n (N/m) | k_n d/(m g) | dt (s) | t_c smallest pair (s) | porosity A | B | C | 1 − Eq. 8 bulk | "
          "overlap at A / d | max overlap / r | Z |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in ls["rows"]:
        if "failed" in r:
            print(f"| {r['k_n_n_m']:g} | {r['k_n_d_over_m_g']:.3g} | {r['dt_s']:.3g} | "
                  f"{r['contact_time_smallest_pair_s']:.3g} | failed: {r['failed']} ||||||")
            continue
        print(f"| {r['k_n_n_m']:g} | {r['k_n_d_over_m_g']:.3g} | {r['dt_s']:.3g} | {r['contact_time_smallest_pair_s']:.3g} | "
              f"{fmt(r['porosity_a'], '.3f')} | {fmt(r['porosity_b'], '.3f')} | {fmt(r['porosity_c'], '.3f')} | "
              f"{fmt(r['porosity_bulk_eq8'], '.3f')} | {fmt(r['overlap_under_weight_at_a_over_diameter'], '.2e')} | "
              f"{fmt(r['max_overlap_over_radius'], '.3f')} | {fmt(r['coordination_number'], '.2f')} |")
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--check", metavar="FILE", help="only check FILE (a document this script printed)")
    ap.add_argument("--tables", metavar="FILE", help="only print FILE's Markdown tables (docs/twin.md)")
    ap.add_argument("--rigtwin", default="build/rigtwin")
    ap.add_argument("--dir", default="build/paper_grid", help="work folder (the lab database; runs are reused)")
    ap.add_argument("--powder", default="demo-iron-30um")
    ap.add_argument("--container", default="demo-30mm")
    ap.add_argument("--amplitudes-mm", default="0.3,0.525", help="the demo rig's two eccentric settings (40, 70)")
    ap.add_argument("--frequencies-hz", default="5,10,15,20,25,30,35")
    ap.add_argument("--particles", type=int, default=800)
    ap.add_argument("--cycles", type=float, default=3, help="vibration cycles per point (+1 ramp in, +1 out)")
    ap.add_argument("--max-vibration-s", type=float, default=4.0)
    ap.add_argument("--dt-s", type=float, default=2e-6)
    ap.add_argument("--seed", type=int, default=12345)
    ap.add_argument("--fill-height-mm", type=float, default=0.0,
                    help="the grid's bed: this fill (with --initial-density) instead of the lab's 39.75 mm (0: the lab's)")
    ap.add_argument("--kn-fill-height-mm", type=float, default=0.0, help="the k_n beds' fill (0: the lab's bed)")
    ap.add_argument("--initial-density", type=float, default=0.452, help="Eq. 8 density before vibration of those "
                    "beds (the lab's: 0.452)")
    ap.add_argument("--strobe-window", type=int, default=3, help="last strobe readings for the scatter")
    ap.add_argument("--z-significant", type=float, default=2.0)
    ap.add_argument("--kn-n-m", default="0.01,0.03,0.1,0.3,1")
    ap.add_argument("--kn-steps-per-contact", type=float, default=20.0)
    ap.add_argument("--nice", type=int, default=15)
    ap.add_argument("--skip-grid", action="store_true")
    a = ap.parse_args()
    if a.check:
        return check(a.check)
    if a.tables:
        return tables(a.tables)
    a.fill_height_mm = a.fill_height_mm or None
    a.kn_fill_height_mm = a.kn_fill_height_mm or None
    t0 = time.monotonic()
    rigtwin = os.path.abspath(a.rigtwin)
    lab = os.path.abspath(a.dir)
    os.makedirs(lab, exist_ok=True)
    runner = Runner(rigtwin, a.nice)
    runner.run(["demo", "--no-twin", "--dir", "lab"], lab)
    db = "lab/rigtwin-demo.db"
    version = subprocess.run([rigtwin, "--version"], capture_output=True, text=True).stdout.strip()
    commit, dirty = git_commit()
    out = {
        "source": "Yang et al., Materials 13 (2020) 4716: Fig. 7-9 (density against f at two amplitudes, "
                  "against Gamma) and Table 1 (porosity against the linear stiffness k_n at A, B, C)",
        "machine": machine(), "git_commit": commit, "git_dirty": dirty, "rigtwin_version": version,
        "settings": {"powder": a.powder, "container": a.container, "axes": "xz", "particles_requested": a.particles,
                     "cycles": a.cycles, "ramp_cycles_in_out": 2, "settle_window_cycles": 0,
                     "max_vibration_s": a.max_vibration_s, "dt_s": a.dt_s, "seed": a.seed, "jobs": 1,
                     "nice": a.nice, "grid_fill_height_mm": a.fill_height_mm, "kn_fill_height_mm": a.kn_fill_height_mm,
                     "initial_density": a.initial_density, "fill_note": "null fill: the lab's bed (the demo "
                     "experiments' mean fill, 39.75 mm, Eq. 8 0.452)",
                     "strobe_window_readings": a.strobe_window, "z_significant": a.z_significant,
                     "kn_steps_per_contact": a.kn_steps_per_contact,
                     "uncertainty": "packing_density_bulk_eq8_u: sample sd of the last strobe_window stroboscopic "
                                    "Eq. 8 readings (once per cycle at the upward zero crossing); one bed for all "
                                    "points, no replicas, so bed-to-bed scatter is not included; _gauge_u: the Eq. 8 "
                                    "height-spread u of the final reading"},
    }
    if not a.skip_grid:
        out["grid"] = run_grid(a, runner, lab, db)
    out["linear_spring"] = run_kn(a, runner, lab, db)
    out["commands"] = runner.commands
    out["total_wall_s"] = round(time.monotonic() - t0, 1)
    out["total_wall_note"] = ("this invocation's wall time; runs already stored are reused (content hash), so the "
                              "compute is in grid.points[].wall_s, grid.settled_bed.wall_s and the k_n rows' "
                              "settle_wall_s / vibrate_point_wall_s, each measured when the run was made")
    print(json.dumps(out, indent=1, allow_nan=False))
    return 0


if __name__ == "__main__":
    sys.exit(main())
