"""Builds the small lab database the Python tests read, with the real rigtwin command.

Usage: make_lab.py RIGTWIN_BINARY SOURCE_DIR OUT_DIR

OUT_DIR/lab.db gets a mono 300 um powder, a 30 mm container and two experiments (the first
with heights before and after, the second before only), a virtual-rig sensor run of the first
experiment's top table (x and z at 20 Hz, with dropouts), also written as a CSV log
(OUT_DIR/run1.csv, `daq record --log-out`), and the smallest twin run that predicts (one replica,
150 particles, 8 cycles: a few seconds). OUT_DIR/hertz_collision.toml is the bundled scene that
docs/python.md runs. CTest runs this once as the fixture of the Python tests (tests/CMakeLists.txt).
"""
import pathlib
import shutil
import subprocess
import sys


def rigtwin(binary, *args, cwd):
    r = subprocess.run([binary, *args], cwd=cwd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"rigtwin {' '.join(args)} failed ({r.returncode}): {r.stderr}")
    return r.stdout


def main():
    binary = str(pathlib.Path(sys.argv[1]).resolve())
    source, out = pathlib.Path(sys.argv[2]).resolve(), pathlib.Path(sys.argv[3]).resolve()
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    db = "lab.db"
    ten = lambda h: ",".join(f"{h + 0.01 * i:.2f}" for i in range(10))
    rigtwin(binary, "powder", "add", "--db", db, "--name", "steel300", "--material", "316L", "--psd", "mono",
            "--diameter-um", "300", "--particle-density-kg-m3", "7980", cwd=out)
    rigtwin(binary, "container", "add", "--db", db, "--name", "c30", "--diameter-mm", "30", "--height-mm", "60",
            cwd=out)
    rigtwin(binary, "experiment", "add", "--db", db, "--powder", "steel300", "--container", "c30", "--mass-g", "31",
            "--heights-before-mm", ten(10.0), "--heights-after-mm", ten(9.5), "--inverter-hz-x", "20",
            "--inverter-hz-z", "20", "--eccentric-x", "40", "--eccentric-z", "40", "--duration-s", "30",
            "--operator", "ana", "--note", "python fixture", cwd=out)
    rigtwin(binary, "experiment", "add", "--db", db, "--powder", "steel300", "--container", "c30", "--mass-g", "30.5",
            "--heights-before-mm", ten(10.2), "--inverter-hz-z", "25", "--eccentric-z", "30", "--duration-s", "10",
            cwd=out)
    rigtwin(binary, "daq", "record", "--db", db, "--experiment", "1", "--quiet", "--log-out", "run1.csv", "--source",
            "virtual:?channels=top.x,top.z&fx=20&fz=20&ax_mm=0.3&az_mm=0.3&noise_mm=0.002&rate_hz=2000"
            "&duration_s=1.5&seed=3&dropout_hz=4", cwd=out)
    rigtwin(binary, "twin", "run", "--db", db, "--experiment", "1", "--particles", "150", "--cycles", "8",
            "--settle-window-cycles", "0", "--replicas", "1", "--dt-s", "2e-6", cwd=out)
    shutil.copy(source / "examples" / "scenes" / "hertz_collision.toml", out / "hertz_collision.toml")


if __name__ == "__main__":
    main()
