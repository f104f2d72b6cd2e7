#!/usr/bin/env python3
"""Finite-size study of the twin's prediction, and its run time against its error (issue 14).

  twin_size_study.py [--rigtwin build/rigtwin] [--experiment 5] [--sizes 800,1600,3200]
                     [--replicas 3] [--jobs 2] [--front] [--budget-s 2700] > docs/twin_size.json
  twin_size_study.py --report docs/twin_size.json    # the Markdown tables of docs/twin.md, docs/performance.md
  twin_size_study.py --refit docs/twin_size.json     # the fits and the front again, from the runs
  twin_size_study.py --plot docs/twin_size.json docs/twin_front.svg   # the front as a plot

Each configuration (particles N, dt, cycles cap, settle window) runs in a fresh lab database made
by `rigtwin demo --no-twin` (embedded demo: iron 30 +- 6 um Gaussian powder; experiments 3, 5 and
11 have sensor runs), so every run pays its own settle and nothing is reused from another. It runs

  rigtwin twin run --db F --experiment E --particles N --replicas K --jobs J --dt-s DT
                   --cycles C --settle-window-cycles W --json

and keeps the `prediction` object, the wall time and the CPU time of the process and its threads
(os.wait4: user + system). The twin's container never drops below 20 mean particle radii, so a
request below the floor (~806 particles for the demo's 30 mm container) is raised to it: the fit
uses the particle count the twin reports, not the one requested.

The value fitted is the prediction as stored: corrected to the real container (the wall-layer
correction, docs/twin.md) where the twin applies it; size_fit_raw fits the twin's own reading.

Size law. rho(N) = rho_inf + c N^(-1/3), weighted least squares with weights 1/u^2: the looser
layers at the container's wall and at the free surface hold a share of the bed that scales as
surface / volume ~ N^(-1/3) for a bed scaled at a fixed aspect ratio. u of rho_inf and c from the
covariance (X^T W X)^-1, scaled by sqrt(chi2/dof) when that exceeds 1 (Birge ratio). The size
error at each N is e(N) = rho(N) - rho_inf (u: both u in quadrature; their positive correlation is
ignored, so u errs large) and the fitted one c N^(-1/3) (u: u_c N^(-1/3)).

Front (--front). At the default size it also runs other steps, caps and windows; each point's
error is |rho - rho_ref| against the run of most CPU seconds (the largest / longest run made),
u = both u in quadrature. A point is on the Pareto front when no other point has both fewer CPU
seconds and a smaller error. An error below 2 u is not resolved: the front then has no more
resolution than the replicas' scatter.

--budget-s: before each configuration the script predicts its wall time from the first one
(scaled by N and 1/dt) and skips it, saying so in the JSON, when it would end past the budget.
--partial FILE rewrites FILE with the document so far after each configuration.
"""
import argparse
import json
import math
import os
import platform
import shlex
import shutil
import subprocess
import sys
import tempfile
import time

DEFAULT = {"dt_s": "auto", "cycles": 30.0, "settle_window_cycles": 6.0}
# The step `--dt-s auto` takes on the demo powder (twin_step_rule_s: 0.044 r_min at the settle's
# fall speed, 1.986e-6 s); used only to order and budget configurations by their cost.
AUTO_DT_ESTIMATE_S = 2e-6


def dt_value(dt):
    """A configuration's step for cost estimates: seconds, or the rule's estimate for "auto"."""
    return AUTO_DT_ESTIMATE_S if dt == "auto" else float(dt)


def dt_text(dt):
    return "auto" if dt == "auto" else f"{float(dt):g}"


def parse_dt(text):
    return "auto" if text == "auto" else float(text)


def machine():
    model, cores = "unknown", os.cpu_count()
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        load = os.getloadavg()
    except OSError:
        load = None
    return {"cpu_model": model, "cpu_cores": cores, "kernel": platform.release(),
            "load_average_1_5_15_min": list(load) if load else None}


def git_commit(repo):
    try:
        out = subprocess.run(["git", "-C", repo, "rev-parse", "HEAD"], capture_output=True, text=True, check=True)
        dirty = subprocess.run(["git", "-C", repo, "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True).stdout.strip()
        return out.stdout.strip() + ("-dirty" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return None


def timed(cmd, stdout_path, stderr_path):
    """Run cmd; (exit status, wall s, CPU s of the process and its threads)."""
    t0 = time.monotonic()
    with open(stdout_path, "wb") as out, open(stderr_path, "wb") as err:
        p = subprocess.Popen(cmd, stdout=out, stderr=err)
        _, status, ru = os.wait4(p.pid, 0)
        p.returncode = os.waitstatus_to_exitcode(status)
    return p.returncode, time.monotonic() - t0, ru.ru_utime + ru.ru_stime


def run_config(args, cfg, workdir):
    tag = f"n{cfg['particles']}_dt{dt_text(cfg['dt_s'])}_c{cfg['cycles']:g}_w{cfg['settle_window_cycles']:g}"
    d = os.path.join(workdir, tag)
    shutil.rmtree(d, ignore_errors=True)
    rc = subprocess.run([args.rigtwin, "demo", "--no-twin", "--dir", d],
                        capture_output=True, text=True)
    if rc.returncode != 0:
        raise SystemExit(f"rigtwin demo --no-twin failed: {rc.stderr.strip()}")
    db = os.path.join(d, "rigtwin-demo.db")
    cmd = [args.rigtwin, "twin", "run", "--db", db, "--experiment", str(args.experiment),
           "--particles", str(cfg["particles"]), "--replicas", str(args.replicas), "--jobs", str(args.jobs),
           "--dt-s", cfg["dt_s"] if cfg["dt_s"] == "auto" else repr(cfg["dt_s"]), "--cycles", f"{cfg['cycles']:g}",
           "--settle-window-cycles", f"{cfg['settle_window_cycles']:g}", "--json"]
    if args.max_vibration_s is not None:
        cmd += ["--max-vibration-s", f"{args.max_vibration_s:g}"]
    code, wall, cpu = timed(cmd, os.path.join(d, "twin.json"), os.path.join(d, "twin.log"))
    point = dict(cfg)
    point.update({"particles_requested": cfg["particles"], "command": shlex.join(cmd), "exit_status": code,
                  "wall_s": wall, "cpu_s": cpu})
    del point["particles"]
    if code != 0:
        with open(os.path.join(d, "twin.log")) as f:
            point["error"] = f.read()[-2000:]
        return point
    with open(os.path.join(d, "twin.json")) as f:
        doc = json.load(f)
    pr = doc["prediction"]
    point.update({k: pr.get(k) for k in ("packing_density_bulk_eq8", "packing_density_bulk_eq8_u", "u_replicas",
                                         "u_extrapolation", "law", "converged", "particles", "replicas",
                                         "extrapolated_to_s", "replica_values", "replica_u",
                                         "raw_packing_density_bulk_eq8", "correction", "container_correction",
                                         "u_correction")})
    point["replica_container_corrections"] = pr.get("replica_container_corrections")
    # The twin's own reading before the container correction; its u has no correction part.
    if point.get("raw_packing_density_bulk_eq8") is not None:
        point["raw_packing_density_bulk_eq8_u"] = math.hypot(point["u_replicas"], point["u_extrapolation"])
    point["code_version"] = pr.get("code_version")
    cycles, steps, final, dts = [], [], [], []
    for r in doc.get("replica_runs", []):
        res = r.get("results", {})
        dts.append(r.get("dt_s"))
        cycles.append(res.get("vibrated_cycles"))
        steps.append(res.get("steps"))
        final.append(res.get("packing_density_bulk_eq8"))
    point["dt_s_used"] = dts[0] if dts else None
    point["replica_vibrated_cycles"] = cycles
    point["replica_steps"] = steps
    # The bed as measured at the end of each replica's vibration (not extrapolated): a size trend
    # free of the extrapolation's law choice.
    point["replica_final_packing_density_bulk_eq8"] = final
    vals = [v for v in final if v is not None]
    if vals:
        m = sum(vals) / len(vals)
        sd = math.sqrt(sum((v - m) ** 2 for v in vals) / (len(vals) - 1)) if len(vals) > 1 else None
        point["final_packing_density_bulk_eq8"] = m
        point["final_packing_density_bulk_eq8_u"] = sd / math.sqrt(len(vals)) if sd is not None else None
    if not args.keep:
        shutil.rmtree(d, ignore_errors=True)
    return point


def wls_line(xs, ys, us):
    """y = a + c x by weighted least squares (w = 1/u^2): a, c, cov, chi2, dof."""
    w = [1.0 / (u * u) for u in us]
    s, sx, sxx = sum(w), sum(wi * x for wi, x in zip(w, xs)), sum(wi * x * x for wi, x in zip(w, xs))
    sy, sxy = sum(wi * y for wi, y in zip(w, ys)), sum(wi * x * y for wi, x, y in zip(w, xs, ys))
    det = s * sxx - sx * sx
    a = (sxx * sy - sx * sxy) / det
    c = (s * sxy - sx * sy) / det
    cov = [[sxx / det, -sx / det], [-sx / det, s / det]]
    chi2 = sum(wi * (y - a - c * x) ** 2 for wi, x, y in zip(w, xs, ys))
    return a, c, cov, chi2, len(xs) - 2


def size_fit(points, key="packing_density_bulk_eq8"):
    ok = [p for p in points if p.get(key) is not None and p.get(key + "_u")]
    ns = sorted({p["particles"] for p in ok})
    out = {"law": "rho(N) = rho_inf + c * N^(-1/3)",
           "why_n_to_minus_one_third": "the looser layers at the container wall and at the free surface hold a share "
                                       "of the bed ~ surface / volume ~ N^(-1/3) for a bed scaled at a fixed aspect ratio",
           "value": key, "weights": f"1 / {key}_u^2", "distinct_sizes": len(ns)}
    if len(ns) < 2:
        out["skipped"] = "fewer than two distinct particle counts ran"
        return out
    xs = [p["particles"] ** (-1.0 / 3.0) for p in ok]
    ys = [p[key] for p in ok]
    us = [p[key + "_u"] for p in ok]
    a, c, cov, chi2, dof = wls_line(xs, ys, us)
    birge = math.sqrt(chi2 / dof) if dof > 0 else None
    scale = max(1.0, birge) if birge is not None else 1.0
    ua, uc = math.sqrt(cov[0][0]) * scale, math.sqrt(cov[1][1]) * scale
    out.update({"rho_inf": a, "rho_inf_u": ua, "c": c, "c_u": uc,
                "corr_rho_inf_c": cov[0][1] / math.sqrt(cov[0][0] * cov[1][1]),
                "chi2": chi2, "dof": dof, "birge_ratio": birge,
                "u_scaled_by_birge_ratio": scale > 1.0})
    out["size_error"] = [{
        "particles": p["particles"], key: p[key], key + "_u": p[key + "_u"],
        "size_error": p[key] - a,
        "size_error_u": math.hypot(p[key + "_u"], ua),
        "size_error_fitted": c * p["particles"] ** (-1.0 / 3.0),
        "size_error_fitted_u": uc * p["particles"] ** (-1.0 / 3.0)} for p in ok]
    return out


def replica_corrected_values(p):
    """Each replica's value corrected to the real container (its extrapolated raw value plus its
    own container correction), or [] where the run stored no corrections."""
    vals, corr = p.get("replica_values") or [], p.get("replica_container_corrections") or []
    if len(vals) != len(corr) or any(c is None for c in corr):
        return []
    return [v + c for v, c in zip(vals, corr) if v is not None]


def size_fit_replicas(points, corrected=False):
    """The same law by ordinary least squares over every replica's own prediction, u from the
    residual scatter (s^2 (X^T X)^-1): the replicas' spread weighs the sizes, not their stated u
    (which one poorly identified law can inflate, and whose container-layer model part is the same
    doubt at every size, see docs/twin.md). corrected: each replica's value plus its own container
    correction (the value the twin stores), else the twin's raw reading."""
    xs, ys = [], []
    for p in points:
        for v in (replica_corrected_values(p) if corrected else p.get("replica_values") or []):
            xs.append(p["particles"] ** (-1.0 / 3.0))
            ys.append(v)
    out = {"law": "rho(N) = rho_inf + c * N^(-1/3)",
           "value": "replica_values + replica_container_corrections" if corrected else "replica_values",
           "weights": "equal", "u_from": "residual scatter", "points": len(xs)}
    if len(set(xs)) < 2 or len(xs) < 3:
        out["skipped"] = "fewer than two sizes or three replicas"
        return out
    a, c, cov, chi2, dof = wls_line(xs, ys, [1.0] * len(xs))
    s2 = chi2 / dof
    out.update({"rho_inf": a, "rho_inf_u": math.sqrt(cov[0][0] * s2), "c": c, "c_u": math.sqrt(cov[1][1] * s2),
                "residual_sd": math.sqrt(s2), "dof": dof})
    out["size_error_fitted"] = [{"particles": n, "size_error_fitted": c * n ** (-1.0 / 3.0),
                                 "size_error_fitted_u": out["c_u"] * n ** (-1.0 / 3.0)}
                                for n in sorted({p["particles"] for p in points if p.get("replica_values")})]
    return out


def pareto(points):
    ok = [p for p in points if "packing_density_bulk_eq8" in p]
    if not ok:
        return {"skipped": "no configuration ran"}
    ref = max(ok, key=lambda p: p["cpu_s"])
    rows = []
    for p in ok:
        e = abs(p["packing_density_bulk_eq8"] - ref["packing_density_bulk_eq8"])
        u = 0.0 if p is ref else math.hypot(p["packing_density_bulk_eq8_u"], ref["packing_density_bulk_eq8_u"])
        rows.append({"particles": p["particles"], "dt_s": p["dt_s"], "dt_s_used": p.get("dt_s_used"),
                     "cycles": p["cycles"],
                     "settle_window_cycles": p["settle_window_cycles"],
                     "packing_density_bulk_eq8": p["packing_density_bulk_eq8"],
                     "packing_density_bulk_eq8_u": p["packing_density_bulk_eq8_u"],
                     "abs_error_vs_reference": e, "abs_error_vs_reference_u": u,
                     "error_resolved": p is not ref and e > 2.0 * u,
                     "cpu_s": p["cpu_s"], "wall_s": p["wall_s"], "reference": p is ref,
                     "default": (p["particles_requested"] == 800 and p["dt_s"] == DEFAULT["dt_s"]
                                 and p["cycles"] == DEFAULT["cycles"]
                                 and p["settle_window_cycles"] == DEFAULT["settle_window_cycles"])})
    for r in rows:
        r["on_front"] = not any(q is not r and q["cpu_s"] <= r["cpu_s"]
                                and q["abs_error_vs_reference"] <= r["abs_error_vs_reference"]
                                and (q["cpu_s"], q["abs_error_vs_reference"]) != (r["cpu_s"], r["abs_error_vs_reference"])
                                for q in rows)
    rows.sort(key=lambda r: r["cpu_s"])
    default = [r for r in rows if r["default"]]
    return {"reference": "the run of most CPU seconds: " + (
                f"{ref['particles']} particles, dt {dt_text(ref['dt_s'])} s, cycles {ref['cycles']:g}, "
                f"window {ref['settle_window_cycles']:g}"),
            "error": "|rho - rho_ref|, u = both u in quadrature (independent replicas); resolved when > 2 u",
            "points": rows,
            "default_on_front": default[0]["on_front"] if default else None}


def refit(doc, front=None):
    """The size fits and the front of a document, from its runs (also `--refit FILE`). front:
    compute the front (default: where the document has one or a front point)."""
    sized = [p for p in doc["runs"] if p["role"] == "size"]
    doc["size_fit"] = size_fit(sized)
    # The twin's own reading before the container correction (the correction maps the wall layer
    # of the twin's small container onto the real one, so most of the raw size trend should go).
    doc["size_fit_raw"] = size_fit(sized, key="raw_packing_density_bulk_eq8")
    # The same law fitted to the beds as measured at the end of the vibration (mean of the replicas
    # ± sd / sqrt(K)): the size trend without the extrapolation to the experiment's duration.
    doc["size_fit_final"] = size_fit(sized, key="final_packing_density_bulk_eq8")
    # The fits twin/size_error.hpp takes its constants from (each replica a point, u from the
    # residual scatter): the stored value's (corrected) and the raw reading's.
    doc["size_fit_replicas"] = size_fit_replicas(sized)
    doc["size_fit_replicas_corrected"] = size_fit_replicas(sized, corrected=True)
    if front is None:
        front = "front" in doc or any(p["role"] == "front" for p in doc["runs"])
    if front:
        doc["front"] = pareto(doc["runs"])


def plot_front(doc, path):
    """An SVG of the front (stdlib only): CPU s (log) against |rho - rho_ref| with its u as a bar,
    front points filled, the default marked; written to `path`."""
    fr = doc.get("front", {})
    pts = [p for p in fr.get("points", []) if not p["reference"]]
    if not pts:
        raise SystemExit("plot: the document has no front points")
    W, H, L, R, T, B = 640, 400, 70, 20, 30, 55
    lo, hi = math.log10(min(p["cpu_s"] for p in pts) / 1.5), math.log10(max(p["cpu_s"] for p in pts) * 1.5)
    ymax = max(p["abs_error_vs_reference"] + p["abs_error_vs_reference_u"] for p in pts) * 1.1
    X = lambda c: L + (math.log10(c) - lo) / (hi - lo) * (W - L - R)
    Y = lambda e: H - B - e / ymax * (H - T - B)
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="12">',
           f'<rect width="{W}" height="{H}" fill="white"/>',
           f'<line x1="{L}" y1="{H - B}" x2="{W - R}" y2="{H - B}" stroke="black"/>',
           f'<line x1="{L}" y1="{T}" x2="{L}" y2="{H - B}" stroke="black"/>',
           f'<text x="{(L + W - R) / 2}" y="{H - 15}" text-anchor="middle">CPU s of one prediction (log)</text>',
           f'<text x="15" y="{(T + H - B) / 2}" transform="rotate(-90 15 {(T + H - B) / 2})" text-anchor="middle">'
           f'|ρ − ρ_ref| (bar: ± u)</text>',
           f'<text x="{L}" y="18">Twin prediction of demo experiment 5: error against the {fr["reference"].split(": ")[-1]} run</text>']
    for k in range(int(math.floor(lo)), int(math.ceil(hi)) + 1):
        for m in (1, 2, 5):
            c = m * 10 ** k
            if lo <= math.log10(c) <= hi:
                out.append(f'<line x1="{X(c):.1f}" y1="{H - B}" x2="{X(c):.1f}" y2="{H - B + 5}" stroke="black"/>')
                out.append(f'<text x="{X(c):.1f}" y="{H - B + 18}" text-anchor="middle">{c:g}</text>')
    for i in range(5):
        e = ymax * i / 4
        out.append(f'<text x="{L - 6}" y="{Y(e) + 4:.1f}" text-anchor="end">{e:.3f}</text>')
        out.append(f'<line x1="{L}" y1="{Y(e):.1f}" x2="{W - R}" y2="{Y(e):.1f}" stroke="#ddd"/>')
    for i, p in enumerate(sorted(pts, key=lambda q: q["cpu_s"])):
        x, y = X(p["cpu_s"]), Y(p["abs_error_vs_reference"])
        y1, y2 = Y(max(0.0, p["abs_error_vs_reference"] - p["abs_error_vs_reference_u"])), Y(
            p["abs_error_vs_reference"] + p["abs_error_vs_reference_u"])
        out.append(f'<line x1="{x:.1f}" y1="{y1:.1f}" x2="{x:.1f}" y2="{y2:.1f}" stroke="#888"/>')
        fill = "#1f77b4" if p["on_front"] else "white"
        out.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="5" fill="{fill}" stroke="#1f77b4"/>')
        label = (f'{p["particles"]}, dt {dt_text(p["dt_s"])}, cap {p["cycles"]:g}, w {p["settle_window_cycles"]:g}'
                 + (" (default)" if p["default"] else ""))
        # Neighbours in CPU s alternate above and below their point, so their labels do not overlap.
        out.append(f'<text x="{x + 8:.1f}" y="{y - 6 if i % 2 == 0 else y + 16:.1f}">{label}</text>')
    out.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")


def report(path):
    """Markdown tables of a document this script wrote (docs/twin.md, docs/performance.md)."""
    with open(path) as f:
        doc = json.load(f)
    fit = doc.get("size_fit", {})
    print("| N (particles) | dt (s) | cycles cap | window | ρ predicted ± u | u_replicas | u_extrapolation | "
          "ρ at the end ± u | vibrated cycles | law | converged | CPU s | wall s |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---|---|:-:|---:|---:|")
    for p in doc["runs"]:
        if "packing_density_bulk_eq8" not in p:
            continue
        fin = p.get("final_packing_density_bulk_eq8")
        finu = p.get("final_packing_density_bulk_eq8_u")
        vib = ", ".join(f"{c:.1f}" for c in p.get("replica_vibrated_cycles", []) if c is not None)
        print(f"| {p['particles']} | {dt_text(p['dt_s'])} | {p['cycles']:g} | {p['settle_window_cycles']:g} | "
              f"{p['packing_density_bulk_eq8']:.4f} ± {p['packing_density_bulk_eq8_u']:.4f} | {p['u_replicas']:.4f} | "
              f"{p['u_extrapolation']:.4f} | " + (f"{fin:.4f} ± {finu:.4f}" if fin is not None and finu is not None else "—")
              + f" | {vib} | {p['law']} | {'yes' if p['converged'] else 'no'} | {p['cpu_s']:.0f} | {p['wall_s']:.0f} |")
    if "rho_inf" in fit:
        print(f"\nρ_inf = {fit['rho_inf']:.4f} ± {fit['rho_inf_u']:.4f}, c = {fit['c']:.3f} ± {fit['c_u']:.3f} "
              f"(χ² = {fit['chi2']:.2f}, {fit['dof']} dof)")
        for e in fit["size_error"]:
            print(f"- N = {e['particles']}: e = {e['size_error']:+.4f} ± {e['size_error_u']:.4f}, "
                  f"fitted c N^-1/3 = {e['size_error_fitted']:+.4f} ± {e['size_error_fitted_u']:.4f}")
    for name in ("size_fit_replicas", "size_fit_replicas_corrected"):
        f3 = doc.get(name, {})
        if "rho_inf" not in f3:
            continue
        print(f"\n{name}: ρ_inf = {f3['rho_inf']:.4f} ± {f3['rho_inf_u']:.4f}, c = {f3['c']:.3f} ± {f3['c_u']:.3f} "
              f"(residual sd {f3['residual_sd']:.4f}, {f3['dof']} dof)")
        for e in f3["size_error_fitted"]:
            print(f"- N = {e['particles']}: c N^-1/3 = {e['size_error_fitted']:+.4f} ± {e['size_error_fitted_u']:.4f}")
    for key in ("size_fit_raw", "size_fit_final"):
        f2 = doc.get(key, {})
        if "rho_inf" in f2:
            print(f"\n{key}: ρ_inf = {f2['rho_inf']:.4f} ± {f2['rho_inf_u']:.4f}, c = {f2['c']:.3f} ± {f2['c_u']:.3f} "
                  f"(χ² = {f2['chi2']:.2f}, {f2['dof']} dof)")
    fr = doc.get("front")
    if fr and "points" in fr:
        print(f"\nreference: {fr['reference']}\n")
        print("| N | dt (s) | cycles cap | window | ρ ± u | \\|ρ − ρ_ref\\| ± u | resolved | CPU s | wall s | front |")
        print("|---:|---:|---:|---:|---:|---:|:-:|---:|---:|:-:|")
        for r in fr["points"]:
            tag = " (reference)" if r["reference"] else (" (default)" if r["default"] else "")
            print(f"| {r['particles']}{tag} | {dt_text(r['dt_s'])} | {r['cycles']:g} | {r['settle_window_cycles']:g} | "
                  f"{r['packing_density_bulk_eq8']:.4f} ± {r['packing_density_bulk_eq8_u']:.4f} | "
                  f"{r['abs_error_vs_reference']:.4f} ± {r['abs_error_vs_reference_u']:.4f} | "
                  f"{'yes' if r['error_resolved'] else 'no'} | {r['cpu_s']:.0f} | {r['wall_s']:.0f} | "
                  f"{'on' if r['on_front'] else ''} |")
        print(f"\ndefault on the front: {fr['default_on_front']}")


def main():
    if len(sys.argv) == 3 and sys.argv[1] == "--report":
        report(sys.argv[2])
        return 0
    if len(sys.argv) == 4 and sys.argv[1] == "--plot":
        with open(sys.argv[2]) as f:
            plot_front(json.load(f), sys.argv[3])
        return 0
    if len(sys.argv) == 3 and sys.argv[1] == "--refit":
        # Recompute the fits and the front of a document (e.g. after the fits changed); points that
        # lack their replicas' corrections take them from their kept run folder's twin.json.
        with open(sys.argv[2]) as f:
            doc = json.load(f)
        for p in doc["runs"]:
            if p.get("replica_container_corrections") is None and "command" in p:
                argv = shlex.split(p["command"])
                if "--db" in argv:
                    twin_json = os.path.join(os.path.dirname(argv[argv.index("--db") + 1]), "twin.json")
                    if os.path.exists(twin_json):
                        with open(twin_json) as f:
                            p["replica_container_corrections"] = json.load(f)["prediction"].get(
                                "replica_container_corrections")
        refit(doc)
        json.dump(doc, sys.stdout, indent=1)
        print()
        return 0
    here = os.path.dirname(os.path.abspath(__file__))
    repo = os.path.dirname(here)
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--rigtwin", default=os.path.join(repo, "build", "rigtwin"))
    ap.add_argument("--experiment", type=int, default=5, help="demo experiment with a sensor run (3, 5 or 11)")
    ap.add_argument("--sizes", default="800,1600,3200", help="particle counts, comma separated")
    ap.add_argument("--replicas", type=int, default=3)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--dt-s", type=parse_dt, default=DEFAULT["dt_s"], help="seconds, or auto (the twin's step rule)")
    ap.add_argument("--cycles", type=float, default=DEFAULT["cycles"], help="cycles cap of the size runs")
    ap.add_argument("--settle-window-cycles", type=float, default=DEFAULT["settle_window_cycles"])
    ap.add_argument("--max-vibration-s", type=float, default=None)
    ap.add_argument("--front", action="store_true", help="also run time against error at the first size")
    ap.add_argument("--front-dt-s", default="4e-6,1e-6")
    ap.add_argument("--front-cycles", default="15,60")
    ap.add_argument("--front-windows", default="3")
    ap.add_argument("--front-configs", default=None,
                    help="explicit front points particles:dt_s:cycles:window,... (replaces the three lists above)")
    ap.add_argument("--import", dest="import_", default=None,
                    help="a document this script wrote before: its runs whose configuration, replicas and experiment "
                         "match a planned one are taken over instead of run again (marked imported)")
    ap.add_argument("--budget-s", type=float, default=None, help="skip configurations predicted to end past this wall time")
    ap.add_argument("--parallel-configs", type=int, default=1,
                    help="configurations run at once (each with its --jobs replicas); above 1, --budget-s is ignored")
    ap.add_argument("--dir", default=None, help="work folder (default: a temporary one, removed)")
    ap.add_argument("--keep", action="store_true", help="keep each run's database and logs")
    ap.add_argument("--partial", default=None, help="rewrite this file with the document after each configuration")
    args = ap.parse_args()
    if args.replicas < 1 or args.jobs < 1:
        ap.error("--replicas and --jobs must be at least 1")
    sizes = [int(s) for s in args.sizes.split(",") if s]
    if not sizes:
        ap.error("--sizes: at least one size")
    base = {"dt_s": args.dt_s, "cycles": args.cycles, "settle_window_cycles": args.settle_window_cycles}
    plan = [dict(base, particles=n, role="size") for n in sizes]
    if args.front:
        n0 = sizes[0]
        if args.front_configs is not None:
            front = []
            for item in (x for x in args.front_configs.split(",") if x):
                n, dt, cyc, win = item.split(":")
                front.append({"dt_s": parse_dt(dt), "cycles": float(cyc), "settle_window_cycles": float(win),
                              "particles": int(n), "role": "front"})
        else:
            front = [dict(base, particles=n0, dt_s=parse_dt(x), role="front") for x in args.front_dt_s.split(",") if x]
            front += [dict(base, particles=n0, cycles=float(x), role="front") for x in args.front_cycles.split(",") if x]
            front += [dict(base, particles=n0, settle_window_cycles=float(x), role="front")
                      for x in args.front_windows.split(",") if x]
        if args.front_configs is not None:
            plan += front  # in the order given, after the sizes
        else:
            # Interleave by predicted cost (N / dt), the size runs keeping their order among themselves.
            plan = [plan[0]] + sorted(plan[1:] + front,
                                      key=lambda c: c["particles"] / dt_value(c["dt_s"]) * (2 if c["role"] == "front" else 1))

    workdir = args.dir or tempfile.mkdtemp(prefix="twin_size_")
    os.makedirs(workdir, exist_ok=True)
    t_start, started = time.monotonic(), time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
    doc = {"program": "bench/twin_size_study.py", "command": shlex.join([sys.executable] + sys.argv),
           "commit": git_commit(repo), "machine": machine(), "started_utc": started,
           "experiment": args.experiment, "replicas": args.replicas, "jobs": args.jobs,
           "niceness": os.nice(0), "defaults": {**DEFAULT, "particles": 800},
           "cpu_s_means": "user + system of the rigtwin process and all its threads (os.wait4)",
           "runs": [], "skipped": []}
    imported = []
    if args.import_:
        with open(args.import_) as f:
            old = json.load(f)
        if old.get("experiment") == args.experiment and old.get("replicas") == args.replicas:
            imported = [p for p in old.get("runs", []) if "packing_density_bulk_eq8" in p]
        doc["imported_from"] = {"file": args.import_, "command": old.get("command"), "commit": old.get("commit"),
                                "started_utc": old.get("started_utc"), "machine": old.get("machine")}
    first, pending = None, []
    for cfg in plan:
        role = cfg.pop("role")
        key = (cfg["particles"], cfg["dt_s"], cfg["cycles"], cfg["settle_window_cycles"])
        match = [p for p in imported
                 if (p["particles_requested"], p["dt_s"], p["cycles"], p["settle_window_cycles"]) == key]
        if match:
            point = dict(match[0], role=role, imported=True)
            imported.remove(match[0])
            doc["runs"].append(point)
            first = first or point
            print(f"[twin_size_study] {role}: {cfg} imported", file=sys.stderr, flush=True)
            continue
        if args.parallel_configs > 1:
            pending.append((cfg, role))
            continue
        if args.budget_s is not None and first is not None:
            vib = [c for c in first.get("replica_vibrated_cycles", []) if c]
            cyc = (cfg["cycles"] + 2.0) / (sum(vib) / len(vib)) if vib else cfg["cycles"] / first["cycles"]
            pred = (first["wall_s"] * (cfg["particles"] / first["particles_requested"])
                    * (dt_value(first["dt_s"]) / dt_value(cfg["dt_s"])) * cyc)
            elapsed = time.monotonic() - t_start
            if elapsed + pred > args.budget_s:
                doc["skipped"].append(dict(cfg, role=role, predicted_wall_s=pred,
                                           reason=f"predicted to end at {elapsed + pred:.0f} s, past --budget-s {args.budget_s:g}"))
                continue
        print(f"[twin_size_study] {role}: {cfg}", file=sys.stderr, flush=True)
        point = run_config(args, cfg, workdir)
        point["role"] = role
        print(f"[twin_size_study]   -> rho {point.get('packing_density_bulk_eq8')} +- {point.get('packing_density_bulk_eq8_u')}"
              f" N {point.get('particles')} cpu {point['cpu_s']:.1f} s wall {point['wall_s']:.1f} s", file=sys.stderr, flush=True)
        doc["runs"].append(point)
        if first is None and "packing_density_bulk_eq8" in point:
            first = point
        doc["size_fit"] = size_fit([p for p in doc["runs"] if p["role"] == "size"])
        if args.front:
            doc["front"] = pareto(doc["runs"])
        doc["total_wall_s"] = time.monotonic() - t_start
        doc["total_cpu_s"] = sum(p["cpu_s"] for p in doc["runs"])
        if args.partial:
            with open(args.partial + ".tmp", "w") as f:
                json.dump(doc, f, indent=1)
            os.replace(args.partial + ".tmp", args.partial)
    if pending:
        from concurrent.futures import ThreadPoolExecutor
        with ThreadPoolExecutor(max_workers=args.parallel_configs) as pool:
            points = list(pool.map(lambda cr: run_config(args, cr[0], workdir), pending))
        for (cfg, role), point in zip(pending, points):
            point["role"] = role
            doc["runs"].append(point)
    refit(doc, front=args.front)
    doc["total_wall_s"] = time.monotonic() - t_start
    doc["total_cpu_s"] = sum(p["cpu_s"] for p in doc["runs"])
    doc["finished_utc"] = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
    doc["machine"]["load_average_1_5_15_min_at_end"] = list(os.getloadavg())
    if not args.dir:
        shutil.rmtree(workdir, ignore_errors=True)
    json.dump(doc, sys.stdout, indent=1)
    print()
    failed = [p for p in doc["runs"] if p.get("exit_status") != 0]
    return 1 if failed or not doc["runs"] else 0


if __name__ == "__main__":
    sys.exit(main())
