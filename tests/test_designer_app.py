"""The designer's server, command and page logic without a browser (issue 14): the security
defaults (loopback only, own host names, own websocket origins, nothing fetched from the
internet), ``orthodiff designer`` (URL on stdout, Ctrl-C, a taken port, a bad INPUT, no
Bokeh), and the page's reactions (errors next to their control keeping the last design,
consistent dependent controls, uploads, exports) on a Bokeh document in this process.

The same page in a real browser: tests/test_designer_browser.py.
"""

from __future__ import annotations

import asyncio
import base64
import http.client
import json
import math
import os
import signal
import socket
import subprocess
import sys
import threading
from pathlib import Path

import needs
import numpy as np
import pytest

import orthodiff as od

needs.module("bokeh")

from bokeh.document import Document  # noqa: E402

from orthodiff.cli import main  # noqa: E402
from orthodiff.designer import model  # noqa: E402
from orthodiff.designer import server as dserver  # noqa: E402
from orthodiff.designer.app import DesignerApp  # noqa: E402

SRC = str(Path(od.__file__).resolve().parents[1])


def _env():
    return dict(os.environ, PYTHONPATH=SRC + os.pathsep + os.environ.get("PYTHONPATH", ""))


# ----------------------------------------------------------------------------- the server


@pytest.fixture(scope="module")
def running():
    """A designer server on its own loop in a thread: ``(server, port)``."""
    box: dict = {}
    ready = threading.Event()

    def run():
        asyncio.set_event_loop(asyncio.new_event_loop())
        s = dserver.make_server()
        s.start()
        box["server"] = s
        ready.set()
        s.io_loop.start()

    th = threading.Thread(target=run, daemon=True)
    th.start()
    assert ready.wait(30)
    s = box["server"]
    yield s, s.port

    def stop():
        s.stop()
        s.io_loop.stop()

    s.io_loop.add_callback(stop)
    th.join(10)


def _get(port, path="/", host=None, headers=None, address="127.0.0.1"):
    c = http.client.HTTPConnection(address, port, timeout=10)
    h = {"Host": host or f"127.0.0.1:{port}", **(headers or {})}
    c.request("GET", path, headers=h)
    r = c.getresponse()
    body = r.read().decode("utf-8", "replace")
    c.close()
    return r.status, body


def test_the_page_is_served_at_its_own_names_only(running):
    _, port = running
    status, page = _get(port)
    assert status == 200 and "<title>orthodiff designer</title>" in page
    assert _get(port, host=f"localhost:{port}")[0] == 200
    # a page of another site whose name resolves to this computer (DNS rebinding)
    status, body = _get(port, host=f"evil.example:{port}")
    assert status in (302, 403)
    if status == 302:
        status, body = _get(port, "/refused", host=f"evil.example:{port}")
    assert status == 403 and "refused" in body


def test_the_page_fetches_nothing_from_the_internet(running):
    _, port = running
    _, page = _get(port)
    import re

    sources = re.findall(r"""(?:src|href)=["']([^"']+)""", page)
    assert sources and all(s.startswith("/") or s.startswith("static/") for s in sources), \
        sources
    assert "cdn.bokeh.org" not in page and "https://" not in page.split("<script")[0]


def _upgrade(port, origin):
    return _get(port, "/ws", headers={
        "Origin": origin, "Connection": "Upgrade", "Upgrade": "websocket",
        "Sec-WebSocket-Version": "13", "Sec-WebSocket-Key": "dGhlIHNhbXBsZSBub25jZQ=="})


def test_the_websocket_refuses_other_origins(running):
    _, port = running
    status, body = _upgrade(port, "http://evil.example")
    assert status == 403 and "Cross origin" in body
    status, body = _upgrade(port, f"http://evil.example:{port}")
    assert status == 403 and "Cross origin" in body
    # the page's own origin passes that check (and then needs a session token)
    status, body = _upgrade(port, f"http://127.0.0.1:{port}")
    assert "Cross origin" not in body


def test_the_server_listens_on_the_loopback_address_only(running):
    s, port = running
    assert s.address == "127.0.0.1"
    # another address of this computer's loopback network (Linux routes all of 127/8 here)
    with socket.socket() as c:
        c.settimeout(2)
        with pytest.raises(OSError):
            c.connect(("127.0.0.2", port))


def test_a_taken_port_is_one_line_naming_it(capsys):
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        code = main(["designer", "--no-browser", "--port", str(port)])
    err = capsys.readouterr().err
    assert code == 1 and err.count("\n") == 1
    assert f"port {port} is in use" in err and "--port" in err


@pytest.mark.parametrize("port", ["-1", "70000", "abc"])
def test_a_bad_port_is_a_usage_error(port, capsys):
    assert main(["designer", "--no-browser", "--port", port]) == 2
    assert "--port" in capsys.readouterr().err


def test_a_bad_input_fails_before_serving(tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    bad.write_text("t,y\n0,1\n0.001,x\n")
    assert main(["designer", "--no-browser", str(bad)]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "bad.csv" in err
    assert main(["designer", "--no-browser", str(tmp_path / "missing.csv")]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "missing.csv" in err


def test_without_bokeh_the_command_names_the_extra():
    code = ("import sys; sys.modules['bokeh'] = None; "
            "from orthodiff.cli import main; sys.exit(main(sys.argv[1:]))")
    r = subprocess.run([sys.executable, "-c", code, "designer", "--no-browser"],
                       capture_output=True, text=True, env=_env(), timeout=60)
    assert r.returncode == 1 and r.stderr.count("\n") == 1
    assert 'pip install "orthodiff[designer]"' in r.stderr


def test_the_command_prints_the_url_and_stops_on_ctrl_c(tmp_path):
    csv = tmp_path / "s.csv"
    t = np.arange(500) * 1e-3
    csv.write_text("t,y\n" + "".join(f"{a!r},{math.sin(a)!r}\n" for a in t.tolist()))
    p = subprocess.Popen([sys.executable, "-m", "orthodiff", "designer", "--no-browser",
                          str(csv)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True, env=_env(), preexec_fn=needs.default_sigint)
    try:
        line = p.stdout.readline()
        assert line.startswith("orthodiff designer: serving http://127.0.0.1:"), line
        port = int(line.split("http://127.0.0.1:", 1)[1].split("/", 1)[0])
        status, page = _get(port)
        assert status == 200 and "orthodiff designer" in page
    finally:
        p.send_signal(signal.SIGINT)
        try:
            out, err = p.communicate(timeout=20)
        finally:
            p.kill()  # never leave a server behind for the next tests
            p.wait()
    assert p.returncode == 0, err
    assert "Traceback" not in err


# ----------------------------------------------------------------------------- the page


@pytest.fixture
def app():
    return DesignerApp(Document(), query={})


def test_a_fresh_page_is_the_default_design(app):
    assert app.state == model.DesignState() and app.errors == {}
    assert app.design.filter.to_json() == model.build(model.DesignState()).filter.to_json()
    from urllib.parse import parse_qsl

    assert dict(parse_qsl(app.query.text, keep_blank_values=True)) == \
        model.state_to_query(app.state)


def test_an_invalid_value_keeps_the_last_design_and_names_the_control(app):
    app.set_values(alpha="4")
    good, query = app.design, app.query.text
    taps = np.array(app.sources["impulse"].data["h"])
    app.set_values(order=2, alpha="0.5")
    assert "alpha" in app.errors and app.error_divs["alpha"].visible
    assert app.design is good and app.query.text == query
    assert np.array_equal(app.sources["impulse"].data["h"], taps)
    app.set_values(alpha="3", cutoff="1e9")
    assert "cutoff" in app.errors and app.design is good
    app.set_values(cutoff="nan")
    assert "cutoff" in app.errors and app.design is good
    app.set_values(cutoff="2000")
    assert app.errors == {} and app.state.order == 2 and app.state.cutoff == 2000.0
    assert not app.error_divs["alpha"].visible


def test_a_window_longer_than_the_signal_is_an_error_at_the_signal(app):
    good = app.design
    app.set_values(cutoff="10")  # ~3800 taps, the example has 2000 samples
    assert "signal" in app.errors and "longer than the signal" in app.errors["signal"]
    assert app.design is good


def test_a_sampling_period_the_signal_does_not_have_is_named_at_ts(app):
    app.set_values(ts="0.0003")
    assert "ts" in app.errors and "0.0002" in app.errors["ts"]
    assert app.state.ts == 2e-4


def test_dependent_controls_keep_the_design(app):
    w0 = app.design.figures["cutoff_rad_s"]
    app.widgets["cutoff_unit"].value = "Hz"  # as the browser sets it
    assert app.state.cutoff_unit == "Hz"
    assert math.isclose(app.state.cutoff, model.EXAMPLE_CUTOFF / (2 * math.pi), rel_tol=1e-15)
    assert math.isclose(app.design.figures["cutoff_rad_s"], w0, rel_tol=1e-12)
    app.widgets["spec"].value = "T"
    assert app.state.spec == "T" and app.state.T == app.design.figures["T"]
    assert math.isclose(app.design.figures["cutoff_rad_s"], w0, rel_tol=1e-12)
    app.widgets["realisation"].value = "recursive"
    assert app.state.realisation == "recursive"
    app.widgets["family"].value = "laguerre"  # has no recursive realisation
    assert app.state.family == "laguerre" and app.state.realisation == "fir"
    assert app.widgets["realisation"].options == list(model.REALISATIONS_BY_FAMILY["laguerre"])
    assert not app.widgets["beta"].visible and app.widgets["alpha"].visible


def test_a_query_is_the_state_and_a_bad_query_is_reported():
    q = model.state_to_query(model.DesignState(family="hermite", N=2, cutoff=3000.0))
    a = DesignerApp(Document(), query={k: [v.encode()] for k, v in q.items()})
    assert a.state == model.DesignState(family="hermite", N=2, cutoff=3000.0)
    b = DesignerApp(Document(), query={"alpha": [b"1e999"], "N": [b"two"],
                                       "signal": [b"upload"]})
    assert {"alpha", "N", "signal"} <= set(b.errors)
    assert b.state.signal == "example" and b.design is not None


def test_a_preloaded_input_is_the_uploaded_signal(tmp_path):
    t = np.arange(800) * 1e-4
    sig = model.parse_upload(("t,y\n" + "".join(f"{a!r},{b!r}\n" for a, b in
                                                zip(t.tolist(), np.cos(t).tolist()))).encode(),
                             "pre.csv")
    a = DesignerApp(Document(), signal=sig, query={})
    assert a.state.signal == "upload" and a.state.ts == 1e-4
    assert np.array_equal(a.sources["signal"].data["y"], sig.y)
    a.set_values(signal="example")
    assert a.state.signal == "example" and a.state.ts == 2e-4 and a.errors == {}


def _upload(app, name, data: bytes):
    app.upload._property_values["value"] = base64.b64encode(data).decode()
    app.upload._property_values["filename"] = name
    app._on_upload("filename", None, name)


def test_uploads_good_and_bad(app):
    t = np.arange(1000) * 1e-4
    good = ("t,y\n" + "".join(f"{a!r},{3 * a!r}\n" for a in t.tolist())).encode()
    _upload(app, "ramp.csv", good)
    assert app.upload_status.text.startswith("loaded ramp.csv")
    assert app.state.signal == "upload" and app.state.ts == 1e-4
    est = np.array(app.sources["signal"].data["estimate"])
    w = app.design.filter.window
    np.testing.assert_allclose(est[w:], 3.0, rtol=1e-9)
    shown = app.design
    for name, data in [("x.csv", b"\x00\xff garbage"), ("x.npy", b"\x93NUMPY broken"),
                       ("x.exe", b"MZ"), ("empty.csv", b"")]:
        _upload(app, name, data)
        assert name in app.upload_status.text and "loaded" not in app.upload_status.text
        assert app.design is shown
    app.upload._property_values["value"] = "not base64 !!!"
    app._on_upload("filename", None, "x.csv")
    assert "damaged" in app.upload_status.text


def test_exports_are_the_models(app):
    app.set_values(family="laguerre", alpha="2", realisation="iir")
    app._on_export("json")
    d = app.download.data
    assert d["filename"] == ["orthodiff_filter.json"]
    assert json.loads(d["text"][0]) == json.loads(model.export_json(app.design))
    assert od.from_json(d["text"][0]).to_json() == app.design.filter.to_json()
    app.c_name.value = "my_diff"
    app._on_export("h")
    assert app.download.data["filename"] == ["my_diff.h"]
    assert app.download.data["text"][0] == model.export_c(app.design, "my_diff")["my_diff.h"]
    app._on_export("py")
    assert app.download.data["text"][0] == model.export_python(app.state)
    app.c_name.value = "1 bad name"
    app._on_export("c")
    assert "1 bad name" in app.export_status.text
    assert app.download.data["filename"] == ["orthodiff_design.py"]  # nothing new sent


# ----------------------------------------------------------------------------- any input

_SPINNERS = [n for n, f in model.FIELDS.items() if f.kind == "int" and not f.optional]
_BOXES = [n for n, f in model.FIELDS.items() if f.kind != "choice" and n not in _SPINNERS]
_APP: list = []


def _shared_app():
    if not _APP:
        _APP.append(DesignerApp(Document(), query={}))
    return _APP[0]


def _typed():
    from hypothesis import strategies as st

    return st.one_of(
        st.floats(allow_nan=True, allow_infinity=True).map(repr),
        st.floats(1e-7, 1e7).map(repr),
        st.integers(-10**6, 10**6).map(str),
        st.sampled_from(["", "auto", "1e400", "-0", "0x10", "1_000", "3,5", " 7 ", "nan"]),
        st.text(max_size=12),
    )


def _change():
    from hypothesis import strategies as st

    return st.one_of(
        st.tuples(st.sampled_from(_BOXES), _typed()),
        st.tuples(st.sampled_from(_SPINNERS), st.integers(-50, 300).map(str)),
        st.tuples(st.sampled_from([n for n, f in model.FIELDS.items() if f.kind == "choice"
                                   and n != "signal"]),
                  st.sampled_from(sorted({c for f in model.FIELDS.values()
                                          for c in f.choices}))),
    )


# the Jacobi envelopes of views() overflow in numpy for a beta of some hundreds (beta=500:
# "overflow encountered in power", jacobi.py); the plot shows NaN there, the design is fine
@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")
def test_any_typed_value_updates_the_design_or_names_its_control():
    """Whatever a user types into any control (a change after another, from the defaults):
    the page never fails; it shows exactly the design of its state and that state's URL,
    and a refused value leaves the shown design as it was, with the message under a
    control (or in the page's status line)."""
    from hypothesis import given, settings
    from hypothesis import strategies as st

    @settings(max_examples=25, deadline=None, derandomize=True)
    @given(st.lists(_change(), min_size=1, max_size=3))
    def check(changes):
        app = _shared_app()
        app.show_state(model.DesignState())
        assert app.state == model.DesignState() and app.errors == {}
        for name, text in changes:
            before = app.design
            app.set_values(**{name: text})
            if app.errors:
                assert app.design is before
                assert all(k == "" or k in model.FIELDS for k in app.errors)
            else:
                assert app.design is not before
            want = model.build(app.state).filter.to_json()
            assert app.design.filter.to_json() == want
            from urllib.parse import parse_qsl

            assert dict(parse_qsl(app.query.text, keep_blank_values=True)) == \
                model.state_to_query(app.state)

    check()
