#!/usr/bin/env python3
"""The live monitor's page in a real browser (issue 17 "Tested in a real browser").

Headless Chromium (Debian's `chromium`) opens the page `rigtwin daq record --serve` serves while it
records a replayed log with a known A, f and phase per axis (written by `daq simulate`), and is
driven over the DevTools protocol (a minimal WebSocket client below: Python's standard library
has none). Checked, each a failure when wrong:
  - the charts have data (every table's canvas carries points) and the page keeps updating while
    the replay runs (the update count grows between two looks two seconds apart);
  - the displayed amplitude and frequency of every channel match the log's within 4 times the
    estimator's u that the page shows beside them;
  - the latency the page shows (from a sample reaching the recorder to the page drawing it, one
    machine's clock) is <= 1000 ms;
  - a screenshot is taken and is not blank (its PNG far larger than a blank page's, and more
    than one colour in its pixels' bytes).

  monitor_page_browser.py --rigtwin build/rigtwin [--chromium /usr/bin/chromium] [--out DIR]

Prints one JSON document (what was seen) and exits 0 when every check passed, 1 otherwise, 77
when there is no Chromium (CTest's SKIP_RETURN_CODE).
"""
import argparse
import base64
import json
import math
import os
import re
import shutil
import socket
import struct
import subprocess
import sys
import tempfile
import time
import urllib.request
import zlib


# --- a minimal WebSocket client (RFC 6455), enough for the DevTools protocol ---

class WebSocket:
    def __init__(self, url, timeout=30):
        m = re.match(r"ws://([^:/]+):(\d+)(/.*)", url)
        if not m:
            raise ValueError(f"not a ws:// URL: {url}")
        self.sock = socket.create_connection((m.group(1), int(m.group(2))), timeout=timeout)
        key = base64.b64encode(os.urandom(16)).decode()
        self.sock.sendall((f"GET {m.group(3)} HTTP/1.1\r\nHost: {m.group(1)}:{m.group(2)}\r\nUpgrade: websocket\r\n"
                           f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n")
                          .encode())
        head = b""
        while b"\r\n\r\n" not in head:
            chunk = self.sock.recv(4096)
            if not chunk:
                raise ConnectionError("DevTools closed the WebSocket handshake")
            head += chunk
        if b" 101 " not in head.split(b"\r\n", 1)[0]:
            raise ConnectionError(f"DevTools refused the WebSocket: {head[:200]!r}")
        self.buf = head.split(b"\r\n\r\n", 1)[1]
        self.next_id = 0

    def _read(self, n):
        while len(self.buf) < n:
            chunk = self.sock.recv(1 << 16)
            if not chunk:
                raise ConnectionError("DevTools closed the WebSocket")
            self.buf += chunk
        out, self.buf = self.buf[:n], self.buf[n:]
        return out

    def send_text(self, text):
        payload = text.encode()
        n = len(payload)
        head = bytes([0x81])
        if n < 126:
            head += bytes([0x80 | n])
        elif n < 65536:
            head += bytes([0x80 | 126]) + struct.pack(">H", n)
        else:
            head += bytes([0x80 | 127]) + struct.pack(">Q", n)
        mask = os.urandom(4)  # a client's frames are masked
        self.sock.sendall(head + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(payload)))

    def recv_text(self):
        message = b""
        while True:
            b0, b1 = self._read(2)
            n = b1 & 0x7F
            if n == 126:
                n = struct.unpack(">H", self._read(2))[0]
            elif n == 127:
                n = struct.unpack(">Q", self._read(8))[0]
            data = self._read(n)
            opcode = b0 & 0x0F
            if opcode == 0x8:
                raise ConnectionError("DevTools closed the WebSocket")
            if opcode in (0x1, 0x0):
                message += data
                if b0 & 0x80:
                    return message.decode()

    def call(self, method, **params):
        self.next_id += 1
        mid = self.next_id
        self.send_text(json.dumps({"id": mid, "method": method, "params": params}))
        while True:
            msg = json.loads(self.recv_text())
            if msg.get("id") == mid:
                if "error" in msg:
                    raise RuntimeError(f"{method}: {msg['error']}")
                return msg.get("result", {})


# --- the test ---

def log_truth(path):
    truth = {}
    with open(path) as f:
        for line in f:
            if not line.startswith("# "):
                break
            key, _, value = line[2:].partition(": ")
            try:
                truth[key] = float(value)
            except ValueError:
                pass
    return truth


def png_colours(png):
    """How many distinct bytes the first rows of the PNG's pixels hold (1 or 2: a blank page)."""
    pos, idat = 8, b""
    while pos < len(png):
        n, kind = struct.unpack(">I4s", png[pos:pos + 8])
        if kind == b"IDAT":
            idat += png[pos + 8:pos + 8 + n]
        pos += 12 + n
    raw = zlib.decompress(idat)
    return len(set(raw[: 4 * 1200 * 400]))


def value_and_u(text):
    m = re.match(r"\s*(-?[\d.]+)\s*±\s*([\d.]+)", text)
    return (float(m.group(1)), float(m.group(2))) if m else (float("nan"), float("nan"))


PAGE_STATE = """(() => {
  const fits = {};
  for (const tr of document.querySelectorAll('#fits tbody tr[id^="fit-"]')) {
    const cells = [...tr.children].map(td => td.textContent);
    fits[tr.id.slice(4)] = {amplitude: cells[1] || '', frequency: cells[2] || '', phase: cells[3] || ''};
  }
  const points = {};
  for (const c of document.querySelectorAll('canvas')) points[c.id] = Number(c.dataset.points || 0);
  return JSON.stringify({updates: Number(document.body.dataset.updates || 0), fits, points,
                         latency: document.getElementById('latency').textContent,
                         state: document.getElementById('state').textContent,
                         chart: typeof Chart});
})()"""


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rigtwin", required=True)
    ap.add_argument("--chromium", default="/usr/bin/chromium")
    ap.add_argument("--out", default=None, help="keep the screenshot and the result here")
    a = ap.parse_args()
    if not shutil.which(a.chromium):
        print(f"no {a.chromium}: skipped (scripts/run-browser-tests.sh installs Debian's chromium)")
        return 77
    work = tempfile.mkdtemp(prefix="rigtwin-monitor-browser-")
    out_dir = a.out or work
    os.makedirs(out_dir, exist_ok=True)
    failures, seen = [], {}
    recorder = browser = None
    try:
        log = os.path.join(work, "known.csv")
        subprocess.run([a.rigtwin, "daq", "simulate", "--source",
                        "virtual:?table=top&fx=30&fy=27&fz=33&ax_mm=0.4&ay_mm=0.3&az_mm=0.2&px_rad=0.3&py_rad=-1"
                        "&pz_rad=2&noise_mm=0.002&rate_hz=2000&duration_s=40&seed=5",
                        "--out", log, "--start-time", "2026-12-21T00:00:00Z"], check=True, capture_output=True)
        truth = log_truth(log)
        recorder = subprocess.Popen([a.rigtwin, "daq", "record", "--source", f"replay:{log}?speed=1", "--db",
                                     os.path.join(work, "rig.sqlite"), "--serve", "127.0.0.1:0", "--quiet"],
                                    stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        m = re.search(r"live monitor at (http://\S+)", recorder.stderr.readline())
        if not m:
            raise RuntimeError("the recorder printed no monitor URL")
        url = m.group(1)
        browser = subprocess.Popen([a.chromium, "--headless", "--no-sandbox", "--disable-gpu",
                                    "--disable-background-networking", "--disable-component-update", "--disable-sync",
                                    "--no-first-run", "--hide-scrollbars", "--remote-debugging-port=0",
                                    "--remote-allow-origins=*", f"--user-data-dir={os.path.join(work, 'profile')}",
                                    "--window-size=1200,1400", "about:blank"],
                                   stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        devtools = None
        deadline = time.time() + 60
        while devtools is None and time.time() < deadline:
            line = browser.stderr.readline()
            if not line and browser.poll() is not None:
                raise RuntimeError("chromium exited before DevTools listened")
            mm = re.search(r"DevTools listening on ws://([^/]+)/", line)
            if mm:
                devtools = mm.group(1)
        if devtools is None:
            raise RuntimeError("chromium's DevTools did not start within 60 s")
        targets = json.loads(urllib.request.urlopen(f"http://{devtools}/json/list", timeout=10).read())
        page = next(t for t in targets if t.get("type") == "page")
        ws = WebSocket(page["webSocketDebuggerUrl"])
        ws.call("Page.enable")
        ws.call("Page.navigate", url=url)
        time.sleep(6.0)  # the 2 s fit window filled, several updates drawn
        first = json.loads(ws.call("Runtime.evaluate", expression=PAGE_STATE, returnByValue=True)["result"]["value"])
        time.sleep(2.0)
        second = json.loads(ws.call("Runtime.evaluate", expression=PAGE_STATE, returnByValue=True)["result"]["value"])
        shot = base64.b64decode(ws.call("Page.captureScreenshot", format="png")["data"])
        png_path = os.path.join(out_dir, "monitor-page.png")
        with open(png_path, "wb") as f:
            f.write(shot)
        seen = {"url": url.split("?")[0], "first": first, "second": second, "screenshot": png_path,
                "screenshot_bytes": len(shot), "screenshot_distinct_bytes": png_colours(shot)}

        if first["chart"] != "function":
            failures.append("Chart.js is not loaded in the page")
        if not second["updates"] > first["updates"] >= 2:
            failures.append(f"the page did not keep updating: {first['updates']} then {second['updates']} updates")
        # 2 s at 4 updates a second: at least 2 per second, as the issue asks.
        if second["updates"] - first["updates"] < 4:
            failures.append(f"fewer than 2 updates a second: {second['updates'] - first['updates']} in 2 s")
        for table in ("chart-top",):
            if second["points"].get(table, 0) < 100:
                failures.append(f"{table} has {second['points'].get(table, 0)} points drawn")
        for name in ("top.x", "top.y", "top.z"):
            fit = second["fits"].get(name)
            if fit is None:
                failures.append(f"no fit row for {name}")
                continue
            axis = name.split(".")[1]
            for key, truth_key in (("amplitude", f"{name}.amplitude_mm"), ("frequency", f"axis.{axis}.frequency_hz")):
                v, u = value_and_u(fit[key])
                t = truth[truth_key]
                if not (math.isfinite(v) and abs(v - t) <= 4 * u + 1e-4):
                    failures.append(f"{name} {key}: page shows {fit[key]!r}, the log's is {t}")
        lat = re.match(r"(\d+) ms", second["latency"])
        if not lat or int(lat.group(1)) > 1000:
            failures.append(f"latency shown {second['latency']!r}, expected <= 1000 ms")
        seen["latency_ms"] = int(lat.group(1)) if lat else None
        if len(shot) < 40000 or seen["screenshot_distinct_bytes"] < 8:
            failures.append(f"the screenshot looks blank ({len(shot)} bytes)")
    except Exception as e:  # a failure to drive the browser is a failed test, said why
        failures.append(f"{type(e).__name__}: {e}")
    finally:
        for p in (browser, recorder):
            if p is not None and p.poll() is None:
                p.terminate()
                try:
                    p.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    p.kill()
    seen["failures"] = failures
    json.dump(seen, sys.stdout, indent=2)
    sys.stdout.write("\n")
    if a.out is None:
        shutil.rmtree(work, ignore_errors=True)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
