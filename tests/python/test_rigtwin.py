"""The rigtwin Python module against the real lab database of make_lab.py (RIGTWIN_LAB) and the
real rigtwin command (RIGTWIN_BINARY): every value is checked against what the command itself
prints or exports, not against the module's own reading."""
import csv
import io
import json
import math
import os
import pathlib
import signal
import sqlite3
import struct
import subprocess
import threading
import time
import unittest

import numpy as np
import pandas as pd

import rigtwin

LAB = pathlib.Path(os.environ["RIGTWIN_LAB"])
DB = str(LAB / "lab.db")
BINARY = os.environ["RIGTWIN_BINARY"]


def cli(*args):
    r = subprocess.run([BINARY, *args], cwd=LAB, capture_output=True, text=True)
    if r.returncode != 0:
        raise AssertionError(f"rigtwin {' '.join(args)}: {r.returncode} {r.stderr}")
    return r.stdout


def read_csv(text):
    return list(csv.DictReader(io.StringIO(text)))


class Experiments(unittest.TestCase):
    def test_densities_equal_experiment_show_json(self):
        with rigtwin.open_database(DB) as db:
            for e in db.experiments():
                shown = json.loads(cli("experiment", "show", str(e["experiment_id"]), "--db", DB, "--json"))
                self.assertEqual(e["powder"], shown["powder"])
                self.assertEqual(e["container"], shown["container"])
                self.assertAlmostEqual(e["powder_mass_kg"] * 1e3, shown["powder_mass_g"], places=12)
                phases = {p["phase"]: p for p in shown["phases"]}
                for phase in ("before", "after"):
                    if phase not in phases:
                        self.assertIsNone(e["packing_density_" + phase])
                        self.assertEqual(len(e["heights_" + phase + "_m"]), 0)
                        continue
                    p = phases[phase]
                    self.assertEqual(e["packing_density_" + phase], p["packing_density"])
                    self.assertEqual(e["packing_density_" + phase + "_u"], p["standard_uncertainty"])
                    np.testing.assert_allclose(e["heights_" + phase + "_m"] * 1e3, p["heights_mm"], rtol=1e-14)
        self.assertEqual(len(shown["phases"]), 1)  # the second experiment: before only

    def test_the_view_read_by_pandas_equals_the_module(self):
        with sqlite3.connect(f"file:{DB}?mode=ro", uri=True) as con:
            view = pd.read_sql("SELECT * FROM experiments_view ORDER BY experiment_id", con)
        with rigtwin.open_database(DB, read_only=True) as db:
            mod = pd.DataFrame(db.experiments())
        self.assertEqual(list(view["experiment_id"]), [1, 2])
        for col in ("powder_mass_kg", "packing_density_before", "packing_density_before_u", "mean_height_before_m",
                    "inverter_frequency_z_hz", "vibration_duration_s"):
            np.testing.assert_array_equal(view[col].to_numpy(float), mod[col].to_numpy(float), err_msg=col)
        self.assertTrue(math.isnan(view["packing_density_after"][1]))  # NULL: not measured
        self.assertEqual(view["operator"][0], "ana")
        self.assertGreater(view["packing_density_gain"][0], 0.0)

    def test_unknown_id_is_a_value_error_naming_the_field(self):
        with rigtwin.open_database(DB) as db:
            with self.assertRaises(ValueError) as c:
                db.experiment(99)
            self.assertIsInstance(c.exception, rigtwin.InputError)
            self.assertEqual(c.exception.where, "experiment")
            self.assertIn("experiment 99 not found", str(c.exception))
            with self.assertRaises(rigtwin.InputError) as r:
                db.sensor_run(42)
            self.assertEqual(r.exception.where, "--run")

    def test_a_missing_file_and_a_closed_database_raise(self):
        with self.assertRaises(rigtwin.DatabaseError) as c:
            rigtwin.open_database(str(LAB / "nope.db"))
        self.assertIn("nope.db", str(c.exception))
        db = rigtwin.open_database(DB)
        db.close()
        self.assertTrue(db.closed)
        with self.assertRaises(rigtwin.InputError):
            db.experiments()


class SensorRuns(unittest.TestCase):
    def test_arrays_equal_the_recorded_log_and_the_exported_blobs(self):
        with rigtwin.open_database(DB) as db:
            runs = db.sensor_runs()
            self.assertEqual(len(runs), 1)
            run = db.sensor_run(runs[0]["run_id"])
        self.assertEqual(run["channels"], ["top.x", "top.z"])
        self.assertEqual(run["status"], "complete")
        self.assertEqual(run["experiment_id"], 1)
        self.assertEqual(run["time_s"].dtype, np.float64)
        self.assertEqual(runs[0]["sample_count"], len(run["time_s"]))
        self.assertEqual(run["metadata"]["rig"], "virtual")
        # The log `daq record --log-out` wrote while recording: time_s and the channels in mm.
        with open(LAB / "run1.csv") as f:
            rows = [r for r in csv.reader(f) if r and not r[0].startswith("#")]
        self.assertEqual(rows[0], ["time_s", "top.x_mm", "top.z_mm"])
        log = rows[1:]
        self.assertEqual(len(log), len(run["time_s"]))
        # The log prints time from the ticks (1 us): the same ticks, and time_s = tick x 1e-6.
        log_time_s = np.array([float(r[0]) for r in log])
        np.testing.assert_array_equal(run["ticks"], np.round(log_time_s * 1e6).astype(np.int64))
        np.testing.assert_allclose(run["time_s"], log_time_s, rtol=1e-15, atol=0)
        np.testing.assert_array_equal(run["time_s"], run["ticks"] * run["tick_resolution_s"])
        for k, ch in enumerate(("top.x", "top.z")):
            expected = np.array([float(r[k + 1]) * 1e-3 if r[k + 1] else np.nan for r in log])
            np.testing.assert_allclose(run[ch + "_m"], expected, rtol=1e-12, atol=0, equal_nan=True)
        dropouts = np.isnan(run["top.x_m"]) | np.isnan(run["top.z_m"])
        self.assertGreater(dropouts.sum(), 0)  # the fixture's virtual rig blanks channels
        self.assertTrue(any(e["kind"] == "dropout" for e in run["events"]))
        # Bit for bit against `rigtwin export table sensor_samples` (the BLOBs as hex).
        samples = sorted(read_csv(cli("export", "table", "sensor_samples", "--db", DB)),
                         key=lambda r: (int(r["tick"]), int(r["seq"])))
        ticks = np.array([int(r["tick"]) for r in samples])
        np.testing.assert_array_equal(run["ticks"], ticks)
        values = np.array([struct.unpack("<2d", bytes.fromhex(r["values_le"])) for r in samples])
        np.testing.assert_array_equal(run["top.x_m"], values[:, 0])
        np.testing.assert_array_equal(run["top.z_m"], values[:, 1])

    def test_the_view_summarises_the_run(self):
        with sqlite3.connect(DB) as con:
            v = pd.read_sql("SELECT * FROM sensor_runs_view", con)
        with rigtwin.open_database(DB) as db:
            run = db.sensor_run(1)
        self.assertEqual(v["sample_count"][0], len(run["time_s"]))
        self.assertEqual(v["first_time_s"][0], run["time_s"][0])
        self.assertEqual(v["last_time_s"][0], run["time_s"][-1])
        self.assertEqual(v["channel_count"][0], 2)
        self.assertEqual(v["event_count"][0], len(run["events"]))


class Simulations(unittest.TestCase):
    def test_series_equal_export_series(self):
        with rigtwin.open_database(DB) as db:
            sims = db.simulations()
            twin = [s for s in sims if s["kind"] == "twin"]
            self.assertEqual(len(twin), 1)
            self.assertEqual({s["kind"] for s in sims}, {"settle", "twin"})
            sid = twin[0]["simulation_id"]
            series = db.simulation_series(sid)
            one = db.simulation(sid)
        self.assertEqual(twin[0]["experiment_id"], 1)
        self.assertAlmostEqual(twin[0]["frequency_z_hz"], 19.2, delta=0.1)  # 2880/3000 x 20 Hz (Eq. 2)
        self.assertIsNone(twin[0]["amplitude_y_m"])  # y did not move
        self.assertIn("[scene]", one["scene_text"])
        exported = read_csv(cli("export", "series", "--db", DB, "--simulation", str(sid)))
        self.assertEqual(set(series), set(exported[0]))
        self.assertIn("kinetic_energy_j", series)
        for name, column in series.items():
            expected = [float(r[name]) if r[name] else np.nan for r in exported]
            np.testing.assert_allclose(column, expected, rtol=1e-15, atol=0, equal_nan=True, err_msg=name)
        with sqlite3.connect(DB) as con:
            v = pd.read_sql("SELECT * FROM simulations_view WHERE simulation_id = ?", con, params=(sid,))
            p = pd.read_sql("SELECT * FROM twin_predictions_view", con)
        self.assertEqual(v["powder"][0], "steel300")
        self.assertEqual(v["particle_count"][0], twin[0]["particle_count"])
        self.assertEqual(v["packing_density_bulk_eq8"][0], twin[0]["results"]["packing_density_bulk_eq8"])
        self.assertEqual(list(p["experiment_id"]), [1])


HERTZ = LAB / "hertz_collision.toml"

SETTLE = """
[scene]
name = "test settle"
[[materials]]
name = "steel"
youngs_modulus_pa = 5e7
poisson_ratio = 0.3
density_kg_m3 = 7980
restitution = 0.5
friction = 0.3
[particles]
count = 200
[particles.psd]
kind = "mono"
diameter_m = 300e-6
[container]
diameter_m = 6e-3
height_m = 20e-3
[insertion]
method = "random"
seed = 7
[[stages]]
kind = "settle"
max_time_s = 0.01
check_interval_s = 2e-3
"""


class RunScene(unittest.TestCase):
    def test_head_on_elastic_collision_swaps_the_velocities(self):
        r = rigtwin.run_scene(str(HERTZ))
        self.assertEqual(r["positions_m"].shape, (2, 3))
        order = np.argsort(r["ids"])
        v = r["velocities_m_s"][order]
        # e = 1, equal masses, head on: they rebound with the approach speeds (0.5 m/s each).
        np.testing.assert_allclose(v[:, 0], [-0.5, 0.5], rtol=2e-3)
        np.testing.assert_allclose(r["radii_m"], [150e-6, 150e-6])
        self.assertEqual(r["report"]["particles"], 2)

    def test_settled_particles_are_inside_the_container_with_finite_values(self):
        r = rigtwin.run_scene(SETTLE)  # engine.threads: 1 (two threads on a busy 2-core CI machine spin in OpenMP barriers)
        n = len(r["ids"])
        self.assertEqual(n, 200)
        self.assertEqual(len(set(r["ids"].tolist())), n)
        for key in ("positions_m", "velocities_m_s", "angular_velocities_rad_s"):
            self.assertEqual(r[key].shape, (n, 3))
            self.assertTrue(np.isfinite(r[key]).all(), key)
        x, y, z = r["positions_m"].T
        radius = r["container_diameter_m"] / 2
        overlap = 0.05 * r["radii_m"]  # soft contacts: a few percent of a radius into a wall
        self.assertTrue((np.hypot(x, y) + r["radii_m"] <= radius + overlap).all())
        self.assertTrue((z - r["radii_m"] >= r["container_floor_z_m"] - overlap).all())
        self.assertTrue((z <= r["container_floor_z_m"] + r["container_height_m"]).all())
        self.assertEqual(r["report"]["particles_lost"], 0)

    def test_the_gil_is_released_while_the_engine_runs(self):
        ticks = []
        stop = threading.Event()

        def count():
            while not stop.is_set():
                ticks.append(1)
                time.sleep(0.001)

        t = threading.Thread(target=count)
        t.start()
        before = len(ticks)
        r = rigtwin.run_scene(SETTLE, threads=1)
        during = len(ticks) - before
        stop.set()
        t.join()
        # Holding the GIL, run_scene would let the counter run at most once; released, it ticks
        # about once a millisecond of the run.
        self.assertGreater(r["report"]["wall_time_s"], 0.02)
        self.assertGreater(during, 5)

    def test_ctrl_c_ends_a_long_run(self):
        long_settle = SETTLE.replace("max_time_s = 0.01", "max_time_s = 100.0")
        timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
        start = time.monotonic()
        timer.start()
        with self.assertRaises(KeyboardInterrupt):
            rigtwin.run_scene(long_settle)  # about 2 h of wall time if not interrupted
        timer.join()
        self.assertLess(time.monotonic() - start, 30.0)

    def test_a_bad_scene_is_a_value_error_naming_the_key(self):
        with self.assertRaises(ValueError) as c:
            rigtwin.run_scene(SETTLE.replace("count = 200", "count = -3"))
        self.assertIn("particles.count", str(c.exception))
        self.assertIn("<scene text>", c.exception.where)
        with self.assertRaises(rigtwin.InputError):
            rigtwin.run_scene(str(LAB / "missing.toml"))
        with self.assertRaises(rigtwin.InputError) as t:
            rigtwin.run_scene(str(HERTZ), threads=-1)
        self.assertEqual(t.exception.where, "threads")
        with self.assertRaises(ValueError) as lv:
            rigtwin.set_log_level("loud")
        self.assertEqual(lv.exception.where, "level")


if __name__ == "__main__":
    unittest.main()
