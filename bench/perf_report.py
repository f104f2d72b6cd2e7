#!/usr/bin/env python3
"""Tables and the Pareto plot of docs/performance.md from the benchmark JSON.

  perf_report.py pareto PARETO.json [--svg docs/pareto.svg]   # Pareto tables (+ the SVG plot)
  perf_report.py scaling SCALING.json                          # N-scaling and physics-term tables

PARETO.json is what build/bench/accuracy_pareto prints; SCALING.json is Google Benchmark's
--benchmark_format=json output of sim_scaling_bench (with --benchmark_repetitions, the mean and
standard deviation rows are used). Markdown goes to stdout.
"""
import json
import math
import sys

COLOURS = {1e7: "#1f77b4", 1e8: "#2ca02c", 1e9: "#d62728", 1.93e11: "#7f7f7f"}


def fmt(x, digits=3):
    return "—" if x is None else f"{x:.{digits}g}"


def bed_points(doc):
    """(Y, f, bed, error vs the stiffest converged bed) for every bed that ran."""
    refs = [y for y in doc["youngs_moduli"] if "phi_vibrated" in y.get("bed_reference", {})]
    stiff = max(refs, key=lambda y: y["youngs_modulus_pa"])["bed_reference"] if refs else None
    out = []
    for y in doc["youngs_moduli"]:
        for p in y["points"]:
            b = p.get("bed", {})
            if "phi_vibrated" not in b:
                continue
            total = abs(b["phi_vibrated"] - stiff["phi_vibrated"]) if stiff else None
            out.append((y["youngs_modulus_pa"], p["dt_fraction_of_rayleigh"], b, total))
    return out


def front(points):
    """Indices of the points no other point beats in both CPU seconds and total error."""
    keep = []
    for i, (_, _, b, e) in enumerate(points):
        if not any(q[2]["cpu_s"] <= b["cpu_s"] and q[3] <= e and (q[2]["cpu_s"], q[3]) != (b["cpu_s"], e)
                   for q in points):
            keep.append(i)
    return keep


def pareto_tables(doc):
    print(f"mode `{doc['mode']}`, total {doc['total_cpu_s']:.0f} CPU s ({doc['total_wall_s']:.0f} wall s); "
          f"precision: double ({doc['precisions'][1]['skipped']})\n")
    print("| Y (Pa) | dt / t_R | steps / contact | e err | t_c err | φ settled err | φ vibrated err | "
          "φ vib. err vs stiffest | bed CPU s | bed wall s | front |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|:-:|")
    pts = bed_points(doc)
    beds = {(y, f): (b, t) for y, f, b, t in pts}
    on_front = {(pts[i][0], pts[i][1]) for i in front(pts)}
    for y in doc["youngs_moduli"]:
        for p in y["points"]:
            c, b = p["collision"], p.get("bed", {})
            key = (y["youngs_modulus_pa"], p["dt_fraction_of_rayleigh"])
            if "skipped" in b or "unstable" in b:
                bed = ["skipped" if "skipped" in b else "unstable"] + [""] * 5
            else:
                bed = [fmt(b["phi_settled_abs_error"], 2), fmt(b["phi_vibrated_abs_error"], 2),
                       fmt(beds[key][1], 2), f"{b['cpu_s']:.1f}", f"{b['wall_s']:.1f}", "●" if key in on_front else ""]
            print(f"| {y['youngs_modulus_pa']:.3g} | {p['dt_fraction_of_rayleigh']} | {c['steps_per_contact']:.1f} | "
                  f"{c['restitution_rel_error']:.2%} | {c['contact_time_rel_error']:.2%} | " + " | ".join(bed) + " |")
    print("\n| Y (Pa) | t_R (s) | default dt (s) | = t_R × | limit | reference φ settled / vibrated | seed spread settled / vibrated |")
    print("|---:|---:|---:|---:|---|---|---|")
    for y in doc["youngs_moduli"]:
        d, r, s = y["default_time_step"], y.get("bed_reference", {}), y.get("bed_seed_spread", {})
        ref = f"{r['phi_settled']:.4f} / {r['phi_vibrated']:.4f}" if "phi_vibrated" in r else "skipped"
        spr = (f"{s['phi_settled_spread']:.4f} / {s['phi_vibrated_spread']:.4f}" if "phi_vibrated_spread" in s
               else s.get("skipped", "—"))
        print(f"| {y['youngs_modulus_pa']:.3g} | {y['rayleigh_time_s']:.3g} | {d['dt_s']:.3g} | "
              f"{d['fraction_of_rayleigh']:.3f} | {d['limit']} | {ref} | {spr} |")


def svg_plot(doc, path):
    W, H, pad = 960, 400, 60
    pw = (W - 3 * pad) / 2
    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="12">',
             f'<rect width="{W}" height="{H}" fill="white"/>']

    def axes(x0, title, xlabel, ylabel):
        parts.append(f'<rect x="{x0}" y="{pad}" width="{pw}" height="{H - 2 * pad}" fill="none" stroke="black"/>')
        parts.append(f'<text x="{x0 + pw / 2}" y="{pad - 20}" text-anchor="middle" font-size="14">{title}</text>')
        parts.append(f'<text x="{x0 + pw / 2}" y="{H - 15}" text-anchor="middle">{xlabel}</text>')
        parts.append(f'<text x="{x0 - 45}" y="{H / 2}" transform="rotate(-90 {x0 - 45} {H / 2})" '
                     f'text-anchor="middle">{ylabel}</text>')

    def ymap(v, lo, hi):
        return H - pad - (math.log10(max(v, 10 ** lo)) - lo) / (hi - lo) * (H - 2 * pad)

    def yticks(x0, lo, hi):
        for k in range(lo, hi + 1):
            parts.append(f'<text x="{x0 - 5}" y="{ymap(10 ** k, lo, hi) + 4}" text-anchor="end">1e{k}</text>')

    # Left: collision errors against dt / t_R.
    x0, lo, hi = pad, -6, 0
    axes(x0, "binary collision (v = 0.5 m/s)", "dt / t_R", "relative error")
    yticks(x0, lo, hi)
    xm = lambda f: x0 + f / 0.45 * pw
    for f in (0.1, 0.2, 0.3, 0.4):
        parts.append(f'<text x="{xm(f)}" y="{H - pad + 15}" text-anchor="middle">{f}</text>')
    for y in doc["youngs_moduli"]:
        col = COLOURS.get(y["youngs_modulus_pa"], "black")
        for key, dash in (("restitution_rel_error", ""), ("contact_time_rel_error", ' stroke-dasharray="5,3"')):
            pts = " ".join(f"{xm(p['dt_fraction_of_rayleigh']):.1f},{ymap(p['collision'][key], lo, hi):.1f}"
                           for p in y["points"])
            parts.append(f'<polyline points="{pts}" fill="none" stroke="{col}" stroke-width="2"{dash}/>')
    for i, y in enumerate(doc["youngs_moduli"]):
        col = COLOURS.get(y["youngs_modulus_pa"], "black")
        parts.append(f'<text x="{x0 + 10}" y="{pad + 15 + 14 * i}" fill="{col}">Y = {y["youngs_modulus_pa"]:.3g} Pa</text>')
    parts.append(f'<text x="{x0 + 10}" y="{pad + 75}">solid: e, dashed: contact time</text>')

    # Right: bed error against CPU seconds, the front joined.
    pts = bed_points(doc)
    x0, lo, hi = 2 * pad + pw, -4, -1
    axes(x0, "bed φ after vibration vs the stiffest converged run", "CPU s per bed run (log)", "|Δφ|")
    yticks(x0, lo, hi)
    if pts:
        cl = math.floor(math.log10(min(b["cpu_s"] for _, _, b, _ in pts)))
        ch = math.ceil(math.log10(max(b["cpu_s"] for _, _, b, _ in pts)))
        xb = lambda s: x0 + (math.log10(s) - cl) / max(ch - cl, 1) * pw
        for k in range(cl, ch + 1):
            parts.append(f'<text x="{xb(10 ** k)}" y="{H - pad + 15}" text-anchor="middle">{10 ** k:g}</text>')
        fr = sorted((pts[i] for i in front(pts)), key=lambda q: q[2]["cpu_s"])
        line = " ".join(f"{xb(b['cpu_s']):.1f},{ymap(e, lo, hi):.1f}" for _, _, b, e in fr)
        parts.append(f'<polyline points="{line}" fill="none" stroke="black" stroke-dasharray="2,2"/>')
        for y, f, b, e in pts:
            cx, cy = xb(b["cpu_s"]), ymap(e, lo, hi)
            parts.append(f'<circle cx="{cx:.1f}" cy="{cy:.1f}" r="4" fill="{COLOURS.get(y, "black")}"/>')
            parts.append(f'<text x="{cx + 5:.1f}" y="{cy - 4:.1f}" font-size="10">{f}</text>')
        parts.append(f'<text x="{x0 + 10}" y="{pad + 15}">labels: dt / t_R; dotted: Pareto front</text>')
    parts.append("</svg>")
    with open(path, "w") as fh:
        fh.write("\n".join(parts) + "\n")


def scaling_tables(doc):
    rows = {}
    for b in doc["benchmarks"]:
        if b.get("run_type") == "aggregate" and b["aggregate_name"] not in ("mean", "stddev"):
            continue
        name = b.get("run_name", b["name"]).replace("/process_time/real_time", "")
        kind = b.get("aggregate_name", "mean")
        rows.setdefault(name, {})[kind] = b
    def cell(r, key, scale=1e6):
        m, s = r["mean"].get(key), r.get("stddev", {}).get(key)
        return f"{m / scale:.2f} ± {s / scale:.2f}" if s is not None else f"{m / scale:.2f}"
    print("| scene | N | threads | particle-steps / s (M) | per CPU s (M) | contacts / s (M) | B / particle | contacts / particle | φ |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for name, r in rows.items():
        if not name.startswith(("BM_Settle", "BM_Vibrate")):
            continue
        scene, n, t = name.split("/")
        m = r["mean"]
        print(f"| {scene[3:].lower()} | {int(m['N'])} | {t.split(':')[1]} | {cell(r, 'particle_steps_per_s')} | "
              f"{cell(r, 'particle_steps_per_cpu_s')} | {cell(r, 'contacts_per_s')} | {m['bytes_per_particle']:.0f} | "
              f"{m['contacts_per_particle']:.2f} | {m['phi']:.3f} |")
    base = rows.get("BM_Term/baseline_s1", {}).get("mean", {}).get("particle_steps_per_s")
    print("\n| term row (10 000 settled, 1 thread) | particle-steps / s (M) | / baseline | contacts / s (M) | per CPU s (M) | B / particle |")
    print("|---|---:|---:|---:|---:|---:|")
    for name, r in rows.items():
        if not name.startswith("BM_Term/"):
            continue
        m = r["mean"]
        print(f"| {name[8:]} | {cell(r, 'particle_steps_per_s')} | {m['particle_steps_per_s'] / base:.3f} | "
              f"{cell(r, 'contacts_per_s')} | {cell(r, 'particle_steps_per_cpu_s')} | {m['bytes_per_particle']:.0f} |")


def main(argv):
    if len(argv) < 3 or argv[1] not in ("pareto", "scaling"):
        sys.exit(__doc__)
    with open(argv[2]) as fh:
        doc = json.load(fh)
    if argv[1] == "pareto":
        pareto_tables(doc)
        if "--svg" in argv:
            svg_plot(doc, argv[argv.index("--svg") + 1])
    else:
        scaling_tables(doc)


if __name__ == "__main__":
    main(sys.argv)
