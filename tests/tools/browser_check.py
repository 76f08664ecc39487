#!/usr/bin/env python3
"""Opens a page in headless Chromium and reads what it shows, through the Chrome DevTools
protocol over a pipe (--remote-debugging-pipe: fds 3 and 4, no port, no extra package).

The web monitor's page keeps a server-sent event stream open, so chromium --dump-dom
returns before the first event and --virtual-time-budget never returns (virtual time
waits for the never-ending fetch): this script polls the live DOM instead, until the
trials chart shows --trials trials or --timeout passes, then saves a screenshot and the DOM.

Prints one line per change of what the page shows ("seen trials=N points=M rows=..."),
then the final facts as key=value lines. Exit 0 when the chart reached --trials, else 1.
Usage: browser_check.py URL --trials N [--timeout S] [--screenshot PNG] [--dom HTML]
"""
import argparse
import base64
import json
import os
import select
import shutil
import subprocess
import sys
import tempfile
import time

# What the test reads off the page: the charts' data-* attributes, the node rows, and
# whether uPlot drew a canvas in each chart.
FACTS = """JSON.stringify({
  trials: Number(document.getElementById('trials-chart').dataset.trials),
  trials_canvas: !!document.querySelector('#trials-chart canvas'),
  error_trial: Number(document.getElementById('error-chart').dataset.trial),
  points: Number(document.getElementById('error-chart').dataset.points),
  error_canvas: !!document.querySelector('#error-chart canvas'),
  link: document.getElementById('link').textContent,
  progress: document.getElementById('progress-text').textContent,
  // the chart's own data (monitor.js's charts): the newest trial's e_MAX
  last_e_max: charts.trials ? charts.trials.data[1].at(-1) : null,
  rows: [...document.querySelectorAll('#nodes tbody tr[data-role]')].map(r => r.dataset.role + ':' + r.dataset.state),
})"""


class Browser:
    def __init__(self, chromium, profile, width, height):
        to_chrome_r, self.to_chrome = os.pipe()
        self.from_chrome, from_chrome_w = os.pipe()
        # Chromium reads the protocol on fd 3 and writes it on fd 4.
        def fds():
            os.dup2(to_chrome_r, 3)
            os.dup2(from_chrome_w, 4)
        self.proc = subprocess.Popen(
            [chromium, "--headless=new", "--no-sandbox", "--disable-gpu", "--remote-debugging-pipe",
             "--no-first-run", "--no-default-browser-check", f"--user-data-dir={profile}",
             f"--window-size={width},{height}", "about:blank"],
            pass_fds=(3, 4), preexec_fn=fds,  # kept open: what fds() put there
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(to_chrome_r)
        os.close(from_chrome_w)
        self.buf = b""
        self.next_id = 0
        self.session = None

    def call(self, method, params=None, timeout=30.0):
        self.next_id += 1
        msg = {"id": self.next_id, "method": method, "params": params or {}}
        if self.session:
            msg["sessionId"] = self.session
        os.write(self.to_chrome, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + timeout
        while True:
            while b"\0" in self.buf:
                raw, self.buf = self.buf.split(b"\0", 1)
                reply = json.loads(raw)
                if reply.get("id") == self.next_id:
                    if "error" in reply:
                        raise RuntimeError(f"{method}: {reply['error']}")
                    return reply["result"]
            if time.monotonic() > deadline:
                raise TimeoutError(f"{method}: no answer in {timeout} s")
            ready, _, _ = select.select([self.from_chrome], [], [], 0.5)
            if ready:
                chunk = os.read(self.from_chrome, 1 << 20)
                if not chunk:
                    raise RuntimeError("chromium closed the protocol pipe")
                self.buf += chunk

    def open(self, url):
        target = self.call("Target.createTarget", {"url": url})["targetId"]
        self.session = self.call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]

    def evaluate(self, expression):
        r = self.call("Runtime.evaluate", {"expression": expression, "returnByValue": True})
        return r["result"].get("value")

    def close(self):
        try:
            self.session = None
            self.call("Browser.close", timeout=5)
        except Exception:
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("url")
    ap.add_argument("--trials", type=int, required=True, help="wait until the trials chart shows this many")
    ap.add_argument("--timeout", type=float, default=120.0)
    ap.add_argument("--screenshot")
    ap.add_argument("--dom")
    ap.add_argument("--chromium", default=shutil.which("chromium") or "chromium")
    ap.add_argument("--size", default="1400x1000")
    a = ap.parse_args()
    width, height = (int(x) for x in a.size.split("x"))
    profile = tempfile.mkdtemp(prefix="iterum-chromium-")
    b = Browser(a.chromium, profile, width, height)
    facts, seen, ok = {}, None, False
    try:
        b.open(a.url)
        deadline = time.monotonic() + a.timeout
        while time.monotonic() < deadline:
            try:
                facts = json.loads(b.evaluate(FACTS) or "{}")
            except (RuntimeError, ValueError):  # the page is still loading
                facts = {}
            now = (facts.get("trials"), facts.get("points"), tuple(facts.get("rows", [])))
            if facts and now != seen:
                seen = now
                print(f"seen trials={now[0]} points={now[1]} rows={' '.join(now[2])}", flush=True)
            if facts.get("trials", 0) >= a.trials and facts.get("error_trial", 0) >= a.trials:
                ok = True
                break
            time.sleep(0.3)
        time.sleep(0.5)  # let the last event's drawing finish before the picture
        if a.screenshot:
            png = b.call("Page.captureScreenshot", {"format": "png"})["data"]
            with open(a.screenshot, "wb") as f:
                f.write(base64.b64decode(png))
        if a.dom:
            with open(a.dom, "w") as f:
                f.write(b.evaluate("document.documentElement.outerHTML") or "")
    finally:
        b.close()
        shutil.rmtree(profile, ignore_errors=True)
    for k, v in facts.items():
        print(f"{k}={' '.join(v) if isinstance(v, list) else v}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
