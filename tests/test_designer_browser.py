"""The browser designer in a real headless browser (issue 14): Debian's chromium driven by
Selenium through chromedriver, against ``orthodiff designer`` started as a subprocess.

What the page plots and reports is read back through BokehJS
(``Bokeh.documents[0].get_model_by_name(name)``, the names of
:mod:`orthodiff.designer.app`) and compared with the library's own values for the same
design.  Each test saves a screenshot under ``$ORTHODIFF_ARTIFACTS`` (default: the test's
``tmp_path``).  Without chromium/chromedriver (or selenium) the module is skipped with the
reason, except with ``ORTHODIFF_CI=1`` where it fails (tests/needs.py).
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from urllib.parse import parse_qs, urlsplit

import needs
import numpy as np
import pytest

import orthodiff as od

CHROME, CHROMEDRIVER = needs.browser()
needs.module("bokeh")

from selenium import webdriver  # noqa: E402
from selenium.webdriver.chrome.service import Service  # noqa: E402
from selenium.webdriver.common.keys import Keys  # noqa: E402

from orthodiff.designer import model  # noqa: E402

SRC = str(Path(od.__file__).resolve().parents[1])
TIMEOUT = 20.0
CHROME_FLAGS = ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic",
                "--no-first-run", "--disable-background-networking",
                "--disable-component-update", "--disable-sync", "--window-size=1400,1300")


# ----------------------------------------------------------------------------- fixtures


@pytest.fixture(scope="module")
def server():
    """``orthodiff designer --no-browser`` on a free port: its URL; stopped by Ctrl-C
    (SIGINT) at the end, which must end it cleanly (exit code 0)."""
    env = dict(os.environ, PYTHONPATH=SRC + os.pathsep + os.environ.get("PYTHONPATH", ""))
    proc = subprocess.Popen([sys.executable, "-m", "orthodiff", "designer", "--no-browser"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=env, preexec_fn=needs.default_sigint)
    line = proc.stdout.readline()
    if "serving http://127.0.0.1:" not in line:
        proc.kill()
        pytest.fail(f"the designer did not start: {line!r} {proc.stderr.read()[-2000:]}")
    url = line.split("serving ", 1)[1].split()[0]
    yield {"url": url, "proc": proc}
    proc.send_signal(signal.SIGINT)
    try:
        proc.wait(timeout=15)
    except subprocess.TimeoutExpired:  # pragma: no cover - reported below
        proc.kill()
        pytest.fail("Ctrl-C did not stop the designer within 15 s")
    assert proc.returncode == 0, proc.stderr.read()[-2000:]


@pytest.fixture(scope="module")
def downloads():
    with tempfile.TemporaryDirectory(prefix="orthodiff-downloads-") as d:
        yield Path(d)


@pytest.fixture(scope="module")
def driver(downloads):
    opts = webdriver.ChromeOptions()
    for flag in CHROME_FLAGS:
        opts.add_argument(flag)
    profile = tempfile.mkdtemp(prefix="orthodiff-chromium-")
    opts.add_argument(f"--user-data-dir={profile}")
    opts.binary_location = CHROME
    opts.add_experimental_option("prefs", {
        "download.default_directory": str(downloads), "download.prompt_for_download": False,
        "profile.default_content_setting_values.automatic_downloads": 1})
    drv = webdriver.Chrome(options=opts, service=Service(CHROMEDRIVER))
    drv.set_script_timeout(TIMEOUT)
    drv.execute_cdp_cmd("Page.setDownloadBehavior",
                        {"behavior": "allow", "downloadPath": str(downloads)})
    yield drv
    drv.quit()


@pytest.fixture(autouse=True)
def screenshot(request, tmp_path):
    """A screenshot of the page after each test (also after a failure)."""
    yield
    if "driver" not in request.fixturenames:
        return
    root = os.environ.get("ORTHODIFF_ARTIFACTS")
    where = Path(root) / "designer" if root else tmp_path
    where.mkdir(parents=True, exist_ok=True)
    request.getfixturevalue("driver").save_screenshot(str(where / f"{request.node.name}.png"))


# ----------------------------------------------------------------------------- page helpers

MODEL = "Bokeh.documents[0].get_model_by_name(arguments[0])"


def wait_for(fn, what, timeout=TIMEOUT):
    t0 = time.monotonic()
    while True:
        value = fn()
        if value:
            return value
        if time.monotonic() - t0 > timeout:
            raise AssertionError(f"timed out after {timeout} s waiting for {what}")
        time.sleep(0.05)


def open_page(drv, url):
    drv.get(url)
    wait_for(lambda: drv.execute_script(
        "return !!(window.Bokeh && Bokeh.documents.length && "
        "Bokeh.documents[0].get_model_by_name('revision'))"), "the page")
    return revision(drv)


def prop(drv, name, attr):
    return drv.execute_script(f"return {MODEL}[arguments[1]]", name, attr)


def revision(drv) -> int:
    return int(prop(drv, "revision", "text"))


def data(drv, name) -> dict:
    """The columns of the data source ``name`` (numbers as float arrays, NaN restored)."""
    raw = drv.execute_script(
        f"const d = {MODEL}.data; const out = {{}};"
        "for (const k of Object.keys(d)) {"
        "  out[k] = Array.from(d[k], (v) => (typeof v === 'number' && isNaN(v)) ? 'NaN' : v);"
        "} return out;", name)
    out = {}
    for k, col in raw.items():
        if col and all(isinstance(v, (int, float)) or v == "NaN" for v in col):
            out[k] = np.array([math.nan if v == "NaN" else v for v in col], dtype=float)
        else:
            out[k] = col
    return out


def figures(drv) -> dict:
    return {k: (v[0] if len(v) else None) for k, v in data(drv, "figures").items()}


def change(drv, **values):
    """Set controls ``field_<name>`` through BokehJS (as the widgets do) one by one, each
    time waiting until the server has handled it."""
    for name, value in values.items():
        before = revision(drv)
        drv.execute_script(f"{MODEL}.value = arguments[1]", f"field_{name}", value)
        wait_for(lambda b=before: revision(drv) > b, f"the server to handle {name}={value!r}")


def element(drv, name, selector):
    """The DOM element ``selector`` inside the shadow root of the view of model ``name``."""
    return drv.execute_script(
        f"const v = Bokeh.index.find_one({MODEL});"
        "return v.shadow_el.querySelector(arguments[1]);", name, selector)


def error(drv, field):
    return prop(drv, f"error_{field}", "text") if prop(drv, f"error_{field}", "visible") \
        else ""


def page_state(drv) -> model.DesignState:
    q = {k: v[-1] for k, v in parse_qs(urlsplit(drv.current_url).query,
                                       keep_blank_values=True).items()}
    state, problems = model.state_from_query(q)
    assert problems == {}
    return state


def close(a, b, rtol=1e-9):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    assert a.shape == b.shape
    np.testing.assert_allclose(a, b, rtol=rtol, atol=rtol * max(np.nanmax(np.abs(b)), 1e-300),
                               equal_nan=True)


def write_csv(path, t, y):
    path.write_text("t,y\n" + "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(t, y)))
    return path


def upload(drv, path):
    before = revision(drv)
    element(drv, "upload", "input[type=file]").send_keys(str(path))
    wait_for(lambda: revision(drv) > before, f"the upload of {path.name}")
    return prop(drv, "upload_status", "text")


# ----------------------------------------------------------------------------- the tests


def test_the_page_plots_the_library_values_of_the_design(server, driver):
    open_page(driver, server["url"])
    change(driver, alpha="4.5", cutoff="2500")
    d = od.design("jacobi", cutoff=2500.0, ts=2e-4, order=1, alpha=4.5, beta=3.0, N=1,
                  theta="min-delay")
    f = d.discretize(2e-4, order=1, method="midpoint", normalize="poly")
    imp = data(driver, "impulse")
    close(imp["h"], f.taps)
    amp = data(driver, "amplitude")
    close(amp["discrete"], np.abs(f.frequency_response(amp["w"])))
    close(amp["continuous"], np.abs(f.differentiator.frequency_response(amp["w"], 1)))
    fig = figures(driver)
    assert fig["window"] == f.window and fig["degree_of_exactness"] == \
        f.differentiator.degree_of_exactness(1)
    close(fig["delay_s"], f.delay)
    close(fig["delay_samples"], f.delay_samples)
    close(fig["error_norm_db"], f.error_norm())
    close(fig["cutoff_rad_s"], f.differentiator.cutoff)
    assert fig["cost_operations"] == f.cost().operations
    # the readouts show them
    table = prop(driver, "readouts", "text")
    assert f"<td>{f.window} taps" in table and f"({f.delay_samples:.4g} samples)" in table
    assert f"{f.error_norm():.2f} dB" in table
    # the estimate on the shipped example: the filter's output, aligned by its delay
    ex = od.examples.two_sines()
    sig = data(driver, "signal")
    close(sig["estimate"], f.apply(ex.y))
    close(sig["t_estimate"], ex.t - f.delay)
    # and everything equals the model's views of the same state (what the page is built on)
    state = page_state(driver)
    assert (state.alpha, state.cutoff) == (4.5, 2500.0)
    v = model.views(model.build(state), model.example_signal())
    for key in ("phase", "kernel", "step", "markers"):
        got = data(driver, key)
        for col, want in v[key].items():
            if want.dtype.kind == "f":
                close(got[col], want)


def test_an_uploaded_csv_gets_its_estimate(server, driver, tmp_path):
    open_page(driver, server["url"])
    ts = 1e-4
    t = np.arange(1500) * ts
    y = np.sin(2 * math.pi * 20 * t) + 0.5 * t
    status = upload(driver, write_csv(tmp_path / "ramp_sine.csv", t, y))
    assert status.startswith("loaded ramp_sine.csv: 1500 samples"), status
    state = page_state(driver)
    assert state.signal == "upload" and state.ts == ts
    f = od.design("jacobi", cutoff=model.EXAMPLE_CUTOFF, ts=ts, order=1, alpha=3.0,
                  beta=3.0, N=1).discretize(ts, order=1)
    sig = data(driver, "signal")
    close(sig["y"], y)
    close(sig["estimate"], f.apply(y))
    assert np.isnan(sig["truth"]).all()  # an upload has no known truth
    # close to the derivative at the stated delay once the window is full
    want = 0.5 + 40 * math.pi * np.cos(2 * math.pi * 20 * (t - f.delay))
    assert np.max(np.abs(sig["estimate"][f.window:] - want[f.window:])) < 0.01 * 40 * math.pi
    sf = {k: v[0] for k, v in data(driver, "signal_figures").items()}
    assert sf["samples"] == 1500 and sf["name"] == "ramp_sine.csv"
    # another file of the same name (another folder) replaces it
    (tmp_path / "again").mkdir()
    status = upload(driver, write_csv(tmp_path / "again" / "ramp_sine.csv", t[:900], y[:900]))
    assert status.startswith("loaded ramp_sine.csv: 900 samples"), status
    close(data(driver, "signal")["y"], y[:900])


def test_tune_gives_the_design_autotune_gives(server, driver, tmp_path):
    open_page(driver, server["url"])
    ts = 1e-3
    t = np.arange(400) * ts
    y = np.sin(2 * math.pi * 3 * t) + 0.01 * np.random.default_rng(1).standard_normal(t.size)
    upload(driver, write_csv(tmp_path / "short.csv", t, y))
    driver.execute_script(f"{MODEL}.value = 'laguerre'", "tune_family")
    before = revision(driver)
    element(driver, "tune", "button").click()
    wait_for(lambda: revision(driver) > before and
             "autotune" in (prop(driver, "tune_progress", "text") or ""), "the tuning")
    res = od.autotune(y, ts, order=1, family="laguerre")
    state = page_state(driver)
    assert state.family == "laguerre" and state.spec == "T"
    assert state.T == res.differentiator.T and state.alpha == res.differentiator.alpha
    assert state.N == res.differentiator.N
    imp = data(driver, "impulse")
    close(imp["h"], res.filter.taps)
    close(figures(driver)["delay_s"], res.filter.delay)
    front = data(driver, "front")
    assert len(front["delay_s"]) >= 1 and np.all(np.diff(front["delay_s"]) >= 0)
    assert not prop(driver, "tune", "disabled")


def test_the_downloaded_json_rebuilds_the_filter(server, driver, downloads):
    open_page(driver, server["url"])
    change(driver, family="laguerre", alpha="2.5", N=2)
    for p in downloads.glob("*"):
        p.unlink()
    element(driver, "export_json", "button").click()
    target = downloads / "orthodiff_filter.json"
    wait_for(lambda: target.exists() and target.stat().st_size > 0 and
             not list(downloads.glob("*.crdownload")), "the download")
    text = target.read_text()
    g = od.from_json(text)
    want = model.build(page_state(driver)).filter
    assert type(g) is type(want)
    close(g.taps, want.taps, rtol=0)
    assert g.delay == want.delay and json.loads(text) == json.loads(want.to_json())
    # the Python snippet runs and rebuilds it as well
    element(driver, "export_py", "button").click()
    snippet = downloads / "orthodiff_design.py"
    wait_for(lambda: snippet.exists() and snippet.stat().st_size > 0, "the snippet")
    ns: dict = {}
    exec(compile(snippet.read_text(), str(snippet), "exec"), ns)  # our own export
    close(ns["f"].taps, want.taps, rtol=0)


def test_a_shared_url_gives_the_same_state(server, driver):
    open_page(driver, server["url"])
    change(driver, family="hermite", N=2, cutoff_unit="Hz")
    change(driver, cutoff="300.5")
    url = driver.current_url
    state = page_state(driver)
    assert (state.family, state.N, state.cutoff_unit, state.cutoff) == \
        ("hermite", 2, "Hz", 300.5)
    fig = figures(driver)
    taps = data(driver, "impulse")["h"]
    driver.get("about:blank")
    open_page(driver, url)
    assert page_state(driver) == state
    assert prop(driver, "field_family", "value") == "hermite"
    assert prop(driver, "field_cutoff", "value") == "300.5"
    assert figures(driver) == fig
    close(data(driver, "impulse")["h"], taps, rtol=0)


def test_an_invalid_value_shows_the_error_and_keeps_the_design(server, driver):
    open_page(driver, server["url"])
    change(driver, order=2)
    fig, taps, url = figures(driver), data(driver, "impulse")["h"], driver.current_url
    change(driver, alpha="0.5")  # alpha below the order
    msg = error(driver, "alpha")
    assert "alpha" in msg and "n-1=1" in msg, msg
    assert figures(driver) == fig and driver.current_url == url
    close(data(driver, "impulse")["h"], taps, rtol=0)
    change(driver, alpha="3")
    assert error(driver, "alpha") == ""
    # a cutoff above Nyquist, typed into the text box as a user does
    box = element(driver, "field_cutoff", "input")
    before = revision(driver)
    driver.execute_script("arguments[0].value = ''", box)  # emptied as by a user
    box.send_keys("20000", Keys.ENTER)
    wait_for(lambda: revision(driver) > before, "the typed cutoff")
    msg = error(driver, "cutoff")
    assert "Nyquist" in msg and "20000" in msg, (msg, prop(driver, "field_cutoff", "value"),
                                                  prop(driver, "status", "text"))
    assert figures(driver)["window"] == fig["window"]
    # a value that is no number at all
    change(driver, cutoff="2e3x")
    assert "not a number" in error(driver, "cutoff")
    # the page keeps working
    change(driver, cutoff="1500")
    assert error(driver, "cutoff") == "" and page_state(driver).cutoff == 1500.0
    assert figures(driver)["cutoff_rad_s"] != fig["cutoff_rad_s"]


def test_a_malformed_upload_is_refused_and_the_server_goes_on(server, driver, tmp_path):
    open_page(driver, server["url"])
    bad = tmp_path / "junk.csv"
    bad.write_bytes(b"t,y\n0,1\n0.001,zzz\n\x00\xff\xfe garbage\n")
    status = upload(driver, bad)
    assert "junk.csv" in status and "loaded" not in status, status
    npy = tmp_path / "fake.npy"
    npy.write_bytes(b"\x93NUMPY not really")
    status = upload(driver, npy)
    assert "fake.npy" in status and "loaded" not in status, status
    big = tmp_path / "big.csv"
    big.write_bytes(b"t,y\n" + b"0,0\n" * (model.MAX_UPLOAD_BYTES // 4 + 10))
    before = revision(driver)
    element(driver, "upload", "input[type=file]").send_keys(str(big))
    wait_for(lambda: "upload limit" in (prop(driver, "upload_status", "text") or ""),
             "the size limit message")
    # refused in the page, before the file travels: the server never saw it
    assert f"is {big.stat().st_size} bytes" in prop(driver, "upload_status", "text")
    assert revision(driver) == before
    assert page_state(driver).signal == "example"
    change(driver, alpha="5")
    assert page_state(driver).alpha == 5.0
    assert server["proc"].poll() is None
