#!/usr/bin/env python3
"""The live monitor's two measured promises (issue 17, docs/monitor.md "Measured"):

1. The recording comes first: `daq record` from a replayed log at full speed, with `--serve` and
   five event-stream clients reading, keeps >= 95 % of its throughput without them.
2. <= 1 s from a sample reaching the recorder to its point in a client: a real-time source
   (virtual rig, speed=1) recorded with `--serve`, five clients on /api/events; for every event
   each client receives, latency = the client's clock at receipt - the status's
   latest_sample_received_unix_ms (the recorder's clock when the newest sample in it arrived:
   the same machine, the same clock). The page adds its drawing on top (measured by the browser
   test, tests/app/browser).

  monitor_load.py [--rigtwin build/rigtwin] [--repeats 5] [--rows 2000000] [--clients 5]
                  [--latency-s 20] > docs/monitor_load.json

Throughput is ticks per second of wall time (`--json`'s samples / wall_time_s), each repeat a fresh
database; with and without clients alternate, so a drift of the machine's speed hits both. Two
ratios: of the means (u propagated from their standard errors) and the mean of each back-to-back
pair's ratio (its standard error; the drift between repeats cancels). Pure standard library.
"""
import argparse
import json
import math
import os
import re
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import twin_size_study  # noqa: E402  (machine())


class StreamClient(threading.Thread):
    """Reads /api/events until told to stop; keeps (receipt ms, status) of every event."""

    def __init__(self, port, keep_latency):
        super().__init__(daemon=True)
        self.port = port
        self.keep_latency = keep_latency
        self.latencies_ms = []
        self.events = 0
        self.stop = threading.Event()
        self.error = None

    def run(self):
        try:
            s = socket.create_connection(("127.0.0.1", self.port), timeout=5)
            s.sendall(b"GET /api/events HTTP/1.1\r\nHost: bench\r\n\r\n")
            buf = b""
            while not self.stop.is_set():
                try:
                    chunk = s.recv(1 << 16)
                except socket.timeout:
                    continue
                if not chunk:
                    break
                buf += chunk
                while b"\n\n" in buf:
                    msg, buf = buf.split(b"\n\n", 1)
                    now_ms = time.time() * 1000.0
                    at = msg.find(b"data: ")
                    if at < 0:
                        continue
                    self.events += 1
                    if self.keep_latency:
                        status = json.loads(msg[at + 6:])
                        sent = status.get("latest_sample_received_unix_ms", 0)
                        if sent > 0 and status.get("state") == "recording":
                            self.latencies_ms.append(now_ms - sent)
            s.close()
        except OSError as e:
            self.error = str(e)


def start_recorder(rigtwin, source, db, serve, extra=()):
    args = [rigtwin, "daq", "record", "--source", source, "--db", db, "--json", "--quiet", *extra]
    if serve:
        args += ["--serve", "127.0.0.1:0"]
    return subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def wait_port(proc):
    """The port from the recorder's "live monitor at http://127.0.0.1:PORT/" line."""
    line = proc.stderr.readline()
    m = re.search(r"live monitor at http://127\.0\.0\.1:(\d+)/", line)
    if not m:
        raise RuntimeError(f"no monitor URL from the recorder: {line!r}")
    return int(m.group(1))


def run_with_clients(proc, clients, keep_latency):
    """Connects `clients` stream readers to the recorder's monitor, waits for it to end; its
    stdout and the readers."""
    readers = []
    if clients > 0:
        port = wait_port(proc)
        readers = [StreamClient(port, keep_latency) for _ in range(clients)]
        for r in readers:
            r.start()
    out, err = proc.communicate()
    for r in readers:
        r.stop.set()
        r.join(timeout=2)
    if proc.returncode != 0:
        raise RuntimeError(f"record failed ({proc.returncode}): {err}")
    return out, readers


def record_once(rigtwin, log, workdir, clients, index):
    db = os.path.join(workdir, f"t{index}.sqlite")
    proc = start_recorder(rigtwin, f"replay:{log}?speed=max", db, serve=clients > 0)
    out, readers = run_with_clients(proc, clients, keep_latency=False)
    res = json.loads(out)
    os.remove(db)
    return {"samples": res["samples"], "wall_s": res["wall_time_s"], "rate_ticks_s": res["samples"] / res["wall_time_s"],
            "events_received": [r.events for r in readers]}


def mean_se(xs):
    m = statistics.fmean(xs)
    se = statistics.stdev(xs) / math.sqrt(len(xs)) if len(xs) > 1 else float("nan")
    return m, se


def throughput(rigtwin, workdir, rows, repeats, clients):
    log = os.path.join(workdir, "big.csv")
    rate_hz = 5000
    subprocess.run([rigtwin, "daq", "simulate", "--source",
                    f"virtual:?rate_hz={rate_hz}&duration_s={rows / rate_hz}&noise_mm=0.002&seed=7",
                    "--out", log, "--start-time", "2026-12-21T00:00:00Z"], check=True, capture_output=True)
    alone, served = [], []
    for i in range(repeats):
        alone.append(record_once(rigtwin, log, workdir, 0, 2 * i))
        served.append(record_once(rigtwin, log, workdir, clients, 2 * i + 1))
    m0, se0 = mean_se([r["rate_ticks_s"] for r in alone])
    m1, se1 = mean_se([r["rate_ticks_s"] for r in served])
    ratio = m1 / m0
    ratio_u = ratio * math.sqrt((se0 / m0) ** 2 + (se1 / m1) ** 2)
    # Each pair ran back to back: their ratio cancels the machine's drift between repeats.
    paired, paired_se = mean_se([b["rate_ticks_s"] / a["rate_ticks_s"] for a, b in zip(alone, served)])
    return {"rows": rows, "channels": 9, "repeats": repeats, "clients": clients,
            "without_clients_ticks_s": {"mean": m0, "se": se0},
            "with_clients_ticks_s": {"mean": m1, "se": se1},
            "ratio": ratio, "ratio_u": ratio_u, "ratio_paired": paired, "ratio_paired_se": paired_se,
            "runs_without": alone, "runs_with": served}


def latency(rigtwin, workdir, seconds, clients):
    db = os.path.join(workdir, "latency.sqlite")
    source = f"virtual:?rate_hz=5000&duration_s={seconds}&speed=1&noise_mm=0.002&seed=9"
    proc = start_recorder(rigtwin, source, db, serve=True)
    _, readers = run_with_clients(proc, clients, keep_latency=True)
    lat = sorted(x for r in readers for x in r.latencies_ms)
    events = [r.events for r in readers]

    def q(p):
        return lat[min(len(lat) - 1, int(p * len(lat)))] if lat else float("nan")

    return {"seconds": seconds, "clients": clients, "events_per_client": events,
            "events_per_s": statistics.fmean(events) / seconds, "samples": len(lat),
            "latency_ms": {"median": q(0.5), "p95": q(0.95), "max": lat[-1] if lat else float("nan"),
                           "mean": statistics.fmean(lat) if lat else float("nan")},
            "errors": [r.error for r in readers if r.error]}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rigtwin", default="build/rigtwin")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--rows", type=int, default=2000000)
    ap.add_argument("--clients", type=int, default=5)
    ap.add_argument("--latency-s", type=float, default=20.0)
    a = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="rigtwin-monitor-bench-") as workdir:
        start = twin_size_study.machine()
        result = {"benchmark": "monitor_load", "machine": start,
                  "throughput": throughput(a.rigtwin, workdir, a.rows, a.repeats, a.clients),
                  "latency": latency(a.rigtwin, workdir, a.latency_s, a.clients),
                  "load_average_end": os.getloadavg()}
    json.dump(result, sys.stdout, indent=2)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
