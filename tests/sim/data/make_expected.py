#!/usr/bin/env python3
"""Regenerates the expected numbers committed in tests/sim (python3 stdlib; not run by the tests).

  python3 /work/shared/peers/gen_init.py 1500 gauss_n1500_dc4p5mm.data --psd gauss --Dc 4.5e-3
  python3 make_expected.py /work/shared/peers/phi.py

Writes gauss_n1500_dc4p5mm.dump (a LAMMPS text dump of the data file, zero velocities) and prints
the peers/phi.py measurement at full precision, using phi.py's own functions.
"""
import importlib.util
import math
import sys

spec = importlib.util.spec_from_file_location("phi", sys.argv[1])
phi = importlib.util.module_from_spec(spec)
spec.loader.exec_module(phi)

rows = []
with open("gauss_n1500_dc4p5mm.data") as f:
    lines = f.read().split("\n")
start = lines.index("Atoms") + 2
for ln in lines[start:]:
    if not ln.strip():
        break
    v = ln.split()
    rows.append((int(v[0]), int(v[1]), 0.5 * float(v[2]), float(v[4]), float(v[5]), float(v[6])))
with open("gauss_n1500_dc4p5mm.dump", "w") as f:
    f.write("ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n%d\n" % len(rows))
    f.write("ITEM: BOX BOUNDS ff ff ff\n-0.003 0.003\n-0.003 0.003\n-0.002 0.0067\n")
    f.write("ITEM: ATOMS id type radius x y z vx vy vz\n")
    for r in rows:
        f.write("%d %d %.17g %.17g %.17g %.17g 0 0 0\n" % r)

Rc, d = 2.25e-3, 300e-6
step, box, P = phi.read_dump("gauss_n1500_dc4p5mm.dump")
zs = sorted(p["z"] for p in P)
zsurf = zs[min(len(zs) - 1, int(0.99 * len(zs)))]
Rm, zlo, zhi = 0.7 * Rc, 3 * d, zsurf - 3 * d
vs = sum(phi.sphere_in_region(p["x"], p["y"], p["z"], p["radius"], Rm, zlo, zhi) for p in P)
print("z_surf=%.17g" % zsurf)
print("phi=%.17g" % (vs / (math.pi * Rm * Rm * (zhi - zlo))))
