"""Responsiveness of the browser designer (issue 14): the time from a parameter change to the
redrawn page, measured in a real browser (run by hand).

``orthodiff designer`` runs as a subprocess; headless chromium (Selenium + chromedriver)
opens the page, uploads a long record (so that windows of thousands of taps fit) and changes
the window length T of a Jacobi FIR design.  For each change the page measures, with
``performance.now()``:

- reply: from setting the control until the server's answer has arrived (the page's
  ``revision`` counter changed: every data source and readout of the redraw was updated);
- painted: until two animation frames later, i.e. the plots drawn with the new data.

Next to it, "server" is the model's own work for the same state in this process
(:func:`orthodiff.designer.model.build` without J, as the page calls it, ``views`` and
``signal_figures``), the part of the
reply that is computation rather than transport and rendering.

    python benchmarks/bench_designer.py                       # windows 50..5000, 7 changes each
    python benchmarks/bench_designer.py --screenshot docs/designer.png   # and the README's
                                                         # picture (the example, tuned)
"""

from __future__ import annotations

import argparse
import math
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
sys.path.insert(0, str(SRC))

FLAGS = ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--window-size=1400,1350")

MEASURE_JS = """
const done = arguments[arguments.length - 1];
const doc = Bokeh.documents[0];
const rev = doc.get_model_by_name("revision");
const before = rev.text;
const t0 = performance.now();
doc.get_model_by_name("field_" + arguments[0]).value = arguments[1];
function poll() {
  if (rev.text !== before) {
    const t1 = performance.now();
    const painted = () => done([t1 - t0, performance.now() - t0]);
    requestAnimationFrame(() => requestAnimationFrame(painted));
  } else {
    setTimeout(poll, 1);
  }
}
poll();
"""


def start_server():
    env = dict(os.environ, PYTHONPATH=str(SRC) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    proc = subprocess.Popen([sys.executable, "-m", "orthodiff", "designer", "--no-browser"],
                            stdout=subprocess.PIPE, text=True, env=env)
    line = proc.stdout.readline()
    return proc, line.split("serving ", 1)[1].split()[0]


def start_browser():
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    for f in FLAGS:
        opts.add_argument(f)
    opts.add_argument("--user-data-dir=" + tempfile.mkdtemp(prefix="orthodiff-bench-"))
    opts.binary_location = "/usr/bin/chromium"
    drv = webdriver.Chrome(options=opts, service=Service("/usr/bin/chromedriver"))
    drv.set_script_timeout(60)
    return drv


def wait(drv, cond, timeout=30):
    t0 = time.monotonic()
    while not drv.execute_script(cond):
        if time.monotonic() - t0 > timeout:
            raise RuntimeError(f"timed out: {cond}")
        time.sleep(0.05)


def open_page(drv, url):
    drv.get(url)
    wait(drv, "return !!(window.Bokeh && Bokeh.documents.length && "
              "Bokeh.documents[0].get_model_by_name('revision'))")


def record(path, n, ts):
    import numpy as np

    t = np.arange(n) * ts
    rng = np.random.default_rng(0)
    y = np.sin(2 * math.pi * 2 * t) + 0.2 * np.sin(2 * math.pi * 15 * t) + \
        1e-3 * rng.standard_normal(n)
    path.write_text("t,y\n" + "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(t, y)))
    return path


def server_time(state, sig, repeat=5):
    from orthodiff.designer import model

    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        d = model.build(state, error_norm=False)
        model.views(d, sig)
        model.signal_figures(d, sig)
        best = min(best, time.perf_counter() - t0)
    return best


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--windows", default="50,200,1000,2000,5000",
                    help="FIR windows (taps) to measure")
    ap.add_argument("--changes", type=int, default=7, help="changes per window")
    ap.add_argument("--samples", type=int, default=30000, help="samples of the record")
    ap.add_argument("--screenshot", help="save a screenshot of the default page here")
    a = ap.parse_args(argv)

    from orthodiff.designer import model

    ts = 2e-4
    proc, url = start_server()
    drv = start_browser()
    rows = []
    try:
        if a.screenshot:  # the shipped example, tuned automatically (the front drawn)
            drv.set_window_size(1400, 1750)
            open_page(drv, url)
            btn = drv.execute_script(
                "return Bokeh.index.find_one(Bokeh.documents[0].get_model_by_name('tune'))"
                ".shadow_el.querySelector('button')")
            btn.click()
            wait(drv, "return (Bokeh.documents[0].get_model_by_name('tune_progress').text"
                      " || '').includes('autotune')", timeout=300)
            time.sleep(1.0)  # the plots' paint
            drv.save_screenshot(a.screenshot)
            drv.set_window_size(1400, 1350)
        open_page(drv, url)
        with tempfile.TemporaryDirectory() as tmp:
            path = record(Path(tmp) / "long.csv", a.samples, ts)
            sig = model.parse_upload(path.read_bytes(), path.name)
            view = "Bokeh.index.find_one(Bokeh.documents[0].get_model_by_name('upload'))"
            el = drv.execute_script(f"return {view}.shadow_el.querySelector('input')")
            el.send_keys(str(path))
            wait(drv, "return (Bokeh.documents[0].get_model_by_name('upload_status').text"
                      " || '').startsWith('loaded')")
        drv.execute_async_script(MEASURE_JS, "spec", "T")
        for n in (int(w) for w in a.windows.split(",")):
            reply, painted = [], []
            for i in range(a.changes + 1):
                T = n * ts * (1.0 + 0.002 * (i % 2))
                r, p = drv.execute_async_script(MEASURE_JS, "T", repr(T))
                if i:  # the first change of a window size is a warm-up
                    reply.append(r)
                    painted.append(p)
            err = drv.execute_script(
                "return Bokeh.documents[0].get_model_by_name('error_T').text")
            if err:
                raise RuntimeError(f"window {n}: {err}")
            state = model.DesignState(spec="T", T=n * ts, ts=ts, signal="upload")
            window = model.build(state).figures["window"]
            rows.append((window, server_time(state, sig) * 1e3, statistics.median(reply),
                         statistics.median(painted), max(painted)))
    finally:
        drv.quit()
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=15)
    print(f"designer responsiveness: Jacobi FIR, {a.samples} samples shown, "
          f"{a.changes} changes of T per window (chromium headless, software rendering)")
    print(f"{'window':>8} {'server ms':>10} {'reply ms':>9} {'painted ms':>11} {'max ms':>8}")
    for w, s, r, p, m in rows:
        print(f"{w:>8} {s:>10.1f} {r:>9.1f} {p:>11.1f} {m:>8.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
