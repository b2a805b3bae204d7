"""The designer's page: a Bokeh document of controls, plots and figures on top of
:mod:`orthodiff.designer.model` (which does every computation).

- The controls are built from :data:`~orthodiff.designer.model.FIELDS` (a select for a
  choice, a spinner for an integer, a text box for a number or an optional value); each has
  an error line under it.  Every change parses all controls with
  :func:`~orthodiff.designer.model.state_from_query` (no user text is evaluated), builds the
  design (:func:`~orthodiff.designer.model.build`) and redraws the plots from
  :func:`~orthodiff.designer.model.views`.  An invalid value shows the library's message
  under the control it belongs to (:attr:`DesignError.field`) and keeps the last valid
  design, plots and URL.
- The page's URL holds the whole state (``history.replaceState`` on every valid change);
  a page opened with a query starts from it (:func:`~orthodiff.designer.model.
  state_from_query` of the request's arguments).
- The signal panel shows the shipped example or an uploaded CSV/NPY (size-limited,
  :data:`~orthodiff.designer.model.MAX_UPLOAD_BYTES`, read by
  :func:`~orthodiff.designer.model.parse_upload`); "Tune automatically" runs
  :func:`orthodiff.autotune` in a thread (the server keeps answering), shows its progress and
  then the chosen design and the delay/accuracy front.
- Export buttons download the design as JSON, C (``.h`` and ``.c``) and a Python snippet
  (built on the server, handed to the browser as a file).

Stable model names (for tests and scripts reading the page through BokehJS,
``Bokeh.documents[0].get_model_by_name(name)``): the data sources ``amplitude``,
``markers``, ``phase``, ``kernel``, ``impulse``, ``step``, ``signal``, ``front`` (the columns
of :func:`~orthodiff.designer.model.views`), ``figures`` (one row: every entry of
:attr:`Design.figures`, None as NaN) and ``signal_figures``; the controls ``field_<name>``
with their error lines ``error_<name>``; ``readouts`` (the figures as a table, one row per
key of :data:`READOUTS`, ``<tr data-key=KEY>``); ``query`` (the URL query of the shown
design), ``revision`` (counts the changes handled), ``status``, ``warnings``, ``upload``,
``upload_status``, ``tune``, ``tune_family``, ``tune_progress``, ``export_json``,
``export_h``, ``export_c``, ``export_py``, ``export_status``, ``c_name``, ``download``,
``phase_view``.
"""

from __future__ import annotations

import base64
import binascii
import html
import math
import re
import threading
from functools import partial
from urllib.parse import urlencode

import numpy as np

from . import model

__all__ = ["READOUTS", "SIGNAL_POINTS", "WEBSOCKET_MAX_BYTES", "DesignerApp",
           "make_document"]

#: The largest websocket message the server accepts: an upload travels base64-encoded
#: (4/3 of its size) inside one message, so a file somewhat over the upload limit still
#: arrives and is refused with a message (the page checks the size first in any case).
WEBSOCKET_MAX_BYTES = 2 * model.MAX_UPLOAD_BYTES + 2**20

#: The most rows of the signal plot's data (every k-th sample of a longer record; the
#: figures, RMSE included, use every sample): the plot is 480 pixels wide, and a redraw of
#: a long record is bound by the browser's drawing, not the computation.
SIGNAL_POINTS = 5000

#: The rows of the figures table (the Div named ``readouts``): key and label.
READOUTS = {
    "delay": "Delay",
    "window": "Window",
    "degree_of_exactness": "Degree of exactness",
    "error_norm": "Error norm J",
    "nyquist_attenuation": "Attenuation at Nyquist",
    "cost": "Cost per sample",
    "cutoff": "Cutoff",
    "nyquist": "Nyquist frequency",
    "shape": "Realised shape",
    "signal": "Signal",
}

_GROUPS = (
    ("Differentiator", ("family", "order", "alpha", "beta", "N", "theta", "theta_value", "mu")),
    ("Bandwidth and sampling", ("spec", "cutoff", "cutoff_unit", "T", "ts")),
    ("Realisation", ("realisation", "fir_rule", "fir_normalize", "fir_tol", "iir_method",
                     "iir_prewarp", "recursive_bits", "recursive_input_bits",
                     "recursive_lsb")),
    ("Signal", ("signal",)),
)
_DEFAULT_SUFFIX = re.compile(r"; the default .* is used$")
_C_NAME = "orthodiff_filter"
_ERROR_STYLE = {"color": "#b00020", "font-size": "12px", "max-width": "300px",
                "overflow-wrap": "anywhere"}

_DOWNLOAD_JS = """
const d = cb_obj.data;
if (!d.filename || d.filename.length === 0) { return; }
const blob = new Blob([d.text[0]], {type: d.mime[0]});
const a = document.createElement("a");
a.href = URL.createObjectURL(blob);
a.download = d.filename[0];
document.body.appendChild(a);
a.click();
setTimeout(() => { URL.revokeObjectURL(a.href); a.remove(); }, 1000);
"""
_QUERY_JS = """
if (cb_obj.text) { window.history.replaceState(null, "", "?" + cb_obj.text); }
"""
# The upload's size is checked in the page before the file is read and sent (a file far
# over the limit would otherwise travel to the server first); the server checks it again.
_UPLOAD_GUARD_JS = """
const limit = %d;
const view = Bokeh.index.find_one(upload);
if (view == null) { return; }
const input = view.shadow_el ? view.shadow_el.querySelector("input[type=file]") : null;
if (input == null || input.dataset.odGuard) { return; }
input.dataset.odGuard = "1";
input.addEventListener("change", (ev) => {
  const f = input.files && input.files[0];
  if (f && f.size > limit) {
    ev.stopImmediatePropagation();
    input.value = "";
    status.text = f.name + " is " + f.size + " bytes, larger than the upload limit of "
      + limit + " bytes (" + (limit / 1048576).toFixed(1) + " MiB): upload a shorter record";
  }
}, {capture: true});
"""


#: The page: the controls on the left, the plots, figures and the tuning front on the right;
#: the roots without a place (hidden holders, data sources) in a hidden block.
_PLACED = ("od_controls", "od_plots", "od_figures", "od_front")
_TEMPLATE = """
{% block contents %}
<div style="display:flex;align-items:flex-start;gap:16px;padding:8px">
  <div>{{ embed(roots.od_controls) }}</div>
  <div>
    {{ embed(roots.od_plots) }}
    <div style="display:flex;align-items:flex-start;gap:16px">
      {{ embed(roots.od_figures) }}{{ embed(roots.od_front) }}
    </div>
  </div>
</div>
<div style="display:none">
{% for root in roots %}{% if root.name not in placed %}{{ embed(root) }}{% endif %}{% endfor %}
</div>
{% endblock %}
""".replace("placed", repr(_PLACED))


def _number_text(v) -> str:
    if v is None:
        return "auto"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def _seconds(x: float) -> str:
    """``x`` seconds in s, ms or µs, 4 significant digits."""
    if x is None or not math.isfinite(x):
        return "n/a"
    a = abs(x)
    if a >= 1 or a == 0:
        return f"{x:.4g} s"
    if a >= 1e-3:
        return f"{x * 1e3:.4g} ms"
    return f"{x * 1e6:.4g} µs"


def _readouts(fig: dict) -> dict[str, str]:
    """The text of each readout of :data:`READOUTS` from a design's figures."""
    out = {
        "delay": f"{_seconds(fig['delay_s'])} ({fig['delay_samples']:.4g} samples)",
        "window": ("infinite (recursive response)" if fig.get("window") is None else
                   f"{fig['window']} taps ({_seconds(fig['window_s'])})"),
        "degree_of_exactness": f"{fig['degree_of_exactness']} (exact up to the delay)",
        "error_norm": ("computing ..." if fig.get("error_norm_db") is None else
                       f"{fig['error_norm_db']:.2f} dB"),
        "nyquist_attenuation": f"{fig['nyquist_attenuation_db']:.1f} dB (relative to the "
                               "cutoff)",
        "cost": f"{fig['cost_operations']} operations ({fig['cost_multiplications']} "
                f"multiplications, {fig['cost_additions']} additions), "
                f"{fig['cost_storage']} stored values",
        "cutoff": f"{fig['cutoff_rad_s']:.6g} rad/s = {fig['cutoff_hz']:.6g} Hz "
                  f"(T = {_seconds(fig['T'])})",
        "nyquist": f"{fig['nyquist_rad_s']:.6g} rad/s (ts = {_seconds(fig['ts'])})",
    }
    shape = [f"{k} = {fig[k]:.6g}" for k in ("alpha", "beta", "mu") if k in fig]
    if "N" in fig:
        shape.append(f"N = {fig['N']}")
    shape.append(f"theta = {fig['theta']:.6g}")
    out["shape"] = f"{fig['family']} {fig['realisation']}, " + ", ".join(shape)
    return out


def _signal_readout(sfig: dict) -> str:
    rmse = sfig.get("rmse")
    extra = "" if rmse is None else (f"; RMSE against the truth {rmse:.6g} (from sample "
                                     f"{sfig['rmse_from']})")
    return (f"{sfig['name']} (column {sfig['column']}): {sfig['samples']} samples, "
            f"{sfig['valid']} estimates{extra}")


def _readout_table(texts: dict[str, str]) -> str:
    """The readouts as one HTML table; each row's ``data-key`` is its key of
    :data:`READOUTS`."""
    rows = "".join(
        f"<tr data-key='{key}'><th style='text-align:left;padding-right:12px;"
        f"vertical-align:top'>{html.escape(label)}</th><td>{html.escape(texts[key])}</td></tr>"
        for key, label in READOUTS.items() if key in texts)
    return f"<table style='font-size:13px;border-spacing:0 3px'>{rows}</table>"


def _column(values) -> list:
    return [float("nan") if v is None else v for v in values]


def _one_row(d: dict) -> dict:
    return {k: _column([v]) for k, v in d.items()}


class DesignerApp:
    """One page of the designer: its controls, plots and the state behind them.

    Parameters
    ----------
    doc : bokeh.document.Document
        The session's document (filled here).
    signal : Signal, optional
        A signal to show as the uploaded one from the start (``orthodiff designer INPUT``).
    query : mapping, optional
        The page's URL query (default: the session request's arguments).

    Attributes
    ----------
    state : DesignState or None
        The shown (last valid) state.
    design : Design or None
        Its design.
    widgets : dict of str to bokeh model
        The control of each field of :data:`FIELDS`.

    Examples
    --------
    >>> from bokeh.document import Document
    >>> app = DesignerApp(Document(), query={"alpha": "4.5"})
    >>> app.state.alpha, app.design.figures["window"]
    (4.5, 20)
    >>> app.set_values(alpha="0.5", order="2")
    >>> app.state.alpha, app.errors["alpha"].startswith("alpha=0.5")
    (4.5, True)
    """

    def __init__(self, doc, signal=None, query=None):
        self.doc = doc
        self.example = model.example_signal()
        self.uploaded = signal
        self.state: model.DesignState | None = None
        self.design: model.Design | None = None
        self.errors: dict[str, str] = {}
        self._quiet = False
        self._tuning = False
        self._downloads = 0
        self._texts_shown: dict[str, str] = {}
        if query is None:
            query = _request_arguments(doc)
        self._build_layout()
        self._load(query)

    # ------------------------------------------------------------------ layout

    def _build_layout(self):
        from bokeh.layouts import column, row
        from bokeh.models import (
            Button,
            ColumnDataSource,
            CustomJS,
            Div,
            FileInput,
            Select,
            TextInput,
        )

        self.widgets = {}
        self.error_divs = {}
        groups = []
        placed = set()
        for title, names in _GROUPS:
            items = []
            for name in names:
                if name in model.FIELDS:
                    items.append(self._control(model.FIELDS[name]))
                    placed.add(name)
            groups.append((title, items))
        rest = [self._control(f) for n, f in model.FIELDS.items() if n not in placed]
        if rest:  # a field the model added later: shown, in the first group
            groups[0][1].extend(rest)

        # sources, named for scripts and tests
        self.sources = {}
        for key in ("amplitude", "markers", "phase", "kernel", "impulse", "step", "signal"):
            self.sources[key] = ColumnDataSource(name=key)
        self.sources["front"] = ColumnDataSource(
            name="front", data={"delay_s": [], "delay_samples": [], "rmse": [], "window": [],
                                "family": [], "chosen": [], "color": [], "size": []})
        self.figures_source = ColumnDataSource(name="figures")
        self.signal_figures_source = ColumnDataSource(name="signal_figures")
        self.download = ColumnDataSource(name="download",
                                         data={"filename": [], "text": [], "mime": []})
        self.download.js_on_change("data", CustomJS(code=_DOWNLOAD_JS))
        self.query = Div(text="", name="query", visible=False)
        self.query.js_on_change("text", CustomJS(code=_QUERY_JS))
        self.revision = Div(text="0", name="revision", visible=False)
        self.status = Div(text="", name="status", styles=_ERROR_STYLE)
        self.warnings = Div(text="", name="warnings",
                            styles={"color": "#8a5a00", "font-size": "12px"})

        # one Div for all readouts: each changed Div re-lays out the page in the browser
        self.readout = Div(text="", name="readouts", width=480)

        # signal panel
        self.upload = FileInput(name="upload", accept=".csv,.txt,.tsv,.dat,.npy,.parquet",
                                title=f"Upload a CSV or NPY (at most "
                                f"{model.MAX_UPLOAD_BYTES / 2**20:.0f} MiB)")
        # the browser sends the file's content and name together; a file picked again
        # under the same name changes only the content
        self.upload.on_change("value", self._on_upload_change)
        self.upload.on_change("filename", self._on_upload_change)
        self._upload_pending = False
        self.upload_status = Div(text="", name="upload_status", styles=_ERROR_STYLE)
        groups[-1][1].extend([self.upload, self.upload_status])

        # tuning
        self.tune_family = Select(title="Tune family", name="tune_family",
                                  options=["same", "jacobi", "laguerre", "hermite", "all"],
                                  value="same", width=140,
                                  description="the family od.autotune searches ('same': the "
                                  "design's; 'all': the three, the best is taken)")
        self.tune_button = Button(label="Tune automatically", name="tune",
                                  button_type="primary")
        self.tune_button.on_click(self._on_tune)
        self.tune_progress = Div(text="", name="tune_progress",
                                 styles={"font-size": "12px", "max-width": "300px"})
        groups[-1][1].extend([row(self.tune_family, self.tune_button), self.tune_progress])

        # export
        self.c_name = TextInput(title="C name", value=_C_NAME, name="c_name", width=150)
        self.export_buttons = {}
        for kind, label in (("json", "JSON"), ("h", "C header .h"), ("c", "C source .c"),
                            ("py", "Python")):
            b = Button(label=label, name=f"export_{kind}", width=90)
            b.on_click(partial(self._on_export, kind))
            self.export_buttons[kind] = b
        self.export_status = Div(text="", name="export_status", styles=_ERROR_STYLE)
        export = column(Div(text="<h3>Export</h3>"), self.c_name,
                        row(*self.export_buttons.values()), self.export_status)

        controls = [self.status]
        for title, items in groups:
            controls.append(Div(text=f"<h3>{html.escape(title)}</h3>"))
            controls.extend(items)
        controls.append(export)

        plots = self._plots()
        figures = column(Div(text="<h3>Figures</h3>"), self.readout, self.warnings,
                         width=480, name="od_figures")
        # The page is made of separate roots placed by the template (_TEMPLATE): a changed
        # Div makes the browser lay out its whole root again, so the figures, the controls
        # and the plots are laid out apart, and the hidden holders are roots of their own.
        roots = (column(*controls, width=330, name="od_controls"), plots, figures,
                 self.front_plot, self.query, self.revision, self.download,
                 self.figures_source, self.signal_figures_source)
        with self.doc.models.freeze():  # one walk over the models, not one per root
            for r in roots:
                self.doc.add_root(r)
        self.doc.template = _TEMPLATE
        self.doc.title = "orthodiff designer"
        self.doc.js_on_event("document_ready", CustomJS(
            args={"upload": self.upload, "status": self.upload_status},
            code=_UPLOAD_GUARD_JS % model.MAX_UPLOAD_BYTES))

    def _control(self, f):
        from bokeh.layouts import column
        from bokeh.models import Div, Select, Spinner, TextInput

        title = f.label + (f" ({f.unit})" if f.unit else "")
        kw = {"name": f"field_{f.name}", "title": title, "width": 300}
        if f.help:
            kw["description"] = f.help
        if f.kind == "choice":
            w = Select(options=list(f.choices), value=f.default, **kw)
        elif f.kind == "int" and not f.optional:
            w = Spinner(value=f.default, step=1, mode="int", low=f.low, high=f.high, **kw)
        else:
            w = TextInput(value=_number_text(f.default), **kw)
        w.on_change("value", partial(self._on_field, f.name))
        err = Div(text="", name=f"error_{f.name}", visible=False, styles=_ERROR_STYLE)
        self.widgets[f.name] = w
        self.error_divs[f.name] = err
        return column(w, err)

    def _plots(self):
        from bokeh.layouts import column, row
        from bokeh.models import Legend, Select
        from bokeh.plotting import figure

        s = self.sources
        tools = "pan,wheel_zoom,box_zoom,reset,save,hover"
        amp = figure(title="Amplitude", x_axis_type="log", y_axis_type="log", width=480,
                     height=300, tools=tools, name="plot_amplitude")
        self.freq_renderers = []
        ranged = []
        for col, color, dash, label in (
                ("continuous", "#1f77b4", "solid", "continuous"),
                ("discrete", "#d62728", "solid", "discrete"),
                ("lowpass", "#2ca02c", "dashed", "low-pass approximation"),
                ("envelope_upper", "#7f7f7f", "dotted", "envelopes"),
                ("envelope_lower", "#7f7f7f", "dotted", "envelopes")):
            r = amp.line("w", col, source=s["amplitude"], color=color, line_dash=dash,
                         legend_label=label)
            self.freq_renderers.append(r)
            if col in ("continuous", "discrete"):
                ranged.append(r)
        # the range follows the responses (the envelopes grow without bound at low
        # frequencies and would squeeze them into a corner)
        amp.y_range.renderers = ranged
        self.markers_renderer = amp.vspan(x="w", source=s["markers"], line_color="#9467bd",
                                          line_dash="dashed", line_width=1.5,
                                          legend_label="cutoff, Nyquist")
        amp.legend.location = "bottom_left"
        amp.legend.label_text_font_size = "10px"
        amp.legend.click_policy = "hide"
        self.freq_axes = [amp.xaxis[0]]

        ph = figure(title="Phase after removing the delay", x_axis_type="log", width=480,
                    height=300, tools=tools, name="plot_phase")
        self.phase_renderers = {
            "phase": [ph.line("w", "phase_continuous", source=s["phase"], color="#1f77b4"),
                      ph.line("w", "phase_discrete", source=s["phase"], color="#d62728")],
            "group delay": [
                ph.line("w", "group_delay_continuous", source=s["phase"], color="#1f77b4",
                        visible=False),
                ph.line("w", "group_delay_discrete", source=s["phase"], color="#d62728",
                        visible=False)],
        }
        self.freq_renderers += [r for rs in self.phase_renderers.values() for r in rs]
        ph.y_range.only_visible = True  # the range follows what is shown
        self.freq_axes.append(ph.xaxis[0])
        ph.add_layout(Legend(items=[("continuous", self.phase_renderers["phase"][:1]),
                                    ("discrete", self.phase_renderers["phase"][1:])],
                             location="bottom_left", label_text_font_size="10px"))
        self.phase_plot = ph
        self.phase_view = Select(title="Show", options=["phase", "group delay"],
                                 value="phase", name="phase_view", width=140)
        self.phase_view.on_change("value", self._on_phase_view)

        imp = figure(title="Impulse response: kernel and taps / ts", width=480, height=300,
                     tools=tools, name="plot_impulse")
        imp.line("t", "g", source=s["kernel"], color="#1f77b4", legend_label="kernel")
        imp.scatter("t", "h_over_ts", source=s["impulse"], color="#d62728", size=4,
                    legend_label="taps / ts")
        imp.legend.label_text_font_size = "10px"
        imp.xaxis.axis_label = "lag (s)"

        st = figure(title="Step response", width=480, height=300, tools=tools,
                    name="plot_step")
        st.line("t", "step", source=s["kernel"], color="#1f77b4", legend_label="continuous")
        st.step("t", "s", source=s["step"], color="#d62728", mode="after",
                legend_label="discrete")
        st.legend.label_text_font_size = "10px"
        st.legend.location = "bottom_right"
        st.xaxis.axis_label = "t (s)"

        sig = figure(title="Signal", width=480, height=260, tools=tools, name="plot_signal")
        sig.line("t", "y", source=s["signal"], color="#aaaaaa", legend_label="signal")
        sig.line("t", "x", source=s["signal"], color="#000000", line_dash="dashed",
                 legend_label="noise-free")
        sig.legend.label_text_font_size = "10px"
        sig.xaxis.axis_label = "t (s)"
        est = figure(title="Derivative estimate, aligned by the delay", width=480,
                     height=260, tools=tools, x_range=sig.x_range, name="plot_estimate")
        est.line("t_estimate", "estimate", source=s["signal"], color="#d62728",
                 legend_label="estimate")
        est.line("t_estimate", "truth", source=s["signal"], color="#000000",
                 line_dash="dashed", legend_label="truth")
        est.legend.label_text_font_size = "10px"
        est.xaxis.axis_label = "t - delay (s)"

        front = figure(title="Delay/accuracy front (after tuning)", width=480, height=260,
                       tools=tools)
        front.scatter("delay_s", "rmse", source=s["front"], size="size", color="color",
                      legend_label="Pareto-optimal designs (larger, red: the tuned one)")
        front.legend.label_text_font_size = "10px"
        front.xaxis.axis_label = "delay (s)"
        front.yaxis.axis_label = "estimated RMSE of the derivative"
        self.amplitude_plot = amp
        self.front_plot = front
        front.name = "od_front"
        return column(self.phase_view, row(amp, ph), row(imp, st), row(sig, est),
                      name="od_plots")

    # ------------------------------------------------------------------ state <-> controls

    def _texts(self) -> dict[str, str]:
        out = {}
        for name, w in self.widgets.items():
            v = w.value
            if isinstance(v, float) and v.is_integer() and model.FIELDS[name].kind == "int":
                v = int(v)
            out[name] = "" if v is None else (v if isinstance(v, str) else _number_text(v))
        return out

    def _show(self, state: model.DesignState) -> None:
        """Set every control to ``state`` without reacting to the changes."""
        self._quiet = True
        try:
            for name, w in self.widgets.items():
                v = getattr(state, name)
                if model.FIELDS[name].kind == "choice":
                    w.value = v
                elif hasattr(w, "mode"):  # a spinner
                    w.value = v
                else:
                    w.value = _number_text(v)
            self._restrict(state)
        finally:
            self._quiet = False

    def _restrict(self, state: model.DesignState) -> None:
        """Show only the controls that apply; offer only the family's realisations."""
        real = self.widgets.get("realisation")
        if real is not None:
            real.options = list(model.REALISATIONS_BY_FAMILY.get(state.family,
                                                                 real.options))
        for name, w in self.widgets.items():
            shown = model.field_applies(name, state)
            w.visible = shown
            if not shown:
                self.error_divs[name].visible = False

    def show_state(self, state: model.DesignState) -> None:
        """Set every control to ``state`` (as a loaded URL or a tuning result does) and
        update once.

        Parameters
        ----------
        state : DesignState

        Examples
        --------
        >>> from bokeh.document import Document
        >>> from orthodiff.designer import DesignState
        >>> app = DesignerApp(Document())
        >>> app.show_state(DesignState(family="hermite", N=2))
        >>> app.state.family, app.design.figures["N"]
        ('hermite', 2)
        """
        self._show(state)
        self.update()

    def set_values(self, **texts) -> None:
        """Set controls (field name -> text or number) as a user would, then update once.

        Examples
        --------
        >>> from bokeh.document import Document
        >>> app = DesignerApp(Document())
        >>> app.set_values(alpha="5")
        >>> app.state.alpha, app.errors
        (5.0, {})
        """
        self._quiet = True
        try:
            for name, v in texts.items():
                w = self.widgets[name]
                old = w.value
                if hasattr(w, "mode"):  # a spinner holds a number
                    w.value = None if v in ("", None) else int(float(v))
                else:
                    w.value = v if isinstance(v, str) else _number_text(v)
                if w.value != old:
                    self._follow(name, old, w.value)
        finally:
            self._quiet = False
        self.update()

    # ------------------------------------------------------------------ reacting

    def _load(self, query) -> None:
        state, problems = model.state_from_query(query or {})
        notes = dict(problems)
        has_signal_key = any(k in ("signal", b"signal") for k in (query or {}))
        if self.uploaded is not None and not has_signal_key:
            state = model.state_for_signal(state, self.uploaded)
        elif state.signal == "upload" and self.uploaded is None:
            notes["signal"] = ("signal=upload: this page has no uploaded file yet (a URL "
                               "holds the design, not the data); the shipped example is shown")
            state = state.replace(signal="example")
        self._show(state)
        self.update(initial=True)
        for name, msg in notes.items():
            self._error(name, msg)

    def _on_field(self, name, attr, old, new) -> None:
        if self._quiet:
            return
        self._quiet = True
        try:
            self._follow(name, old, new)
        finally:
            self._quiet = False
        self.update()

    def _follow(self, name, old, new) -> None:
        """Keep dependent controls consistent with a change of ``name``: a unit change
        converts the cutoff, the bandwidth switch carries the realised value over, a family
        change picks a realisation the family has, the signal switch sets its ts."""
        w = self.widgets
        if name == "cutoff_unit" and "cutoff" in w:
            try:
                c = float(w["cutoff"].value)
            except (TypeError, ValueError):
                return
            if old == "rad/s" and new == "Hz":
                w["cutoff"].value = repr(c / (2 * math.pi))
            elif old == "Hz" and new == "rad/s":
                w["cutoff"].value = repr(c * 2 * math.pi)
        elif name == "spec" and self.design is not None:
            fig = self.design.figures
            if new == "T" and "T" in w:
                w["T"].value = repr(float(fig["T"]))
            elif new == "cutoff" and "cutoff" in w:
                unit = w["cutoff_unit"].value if "cutoff_unit" in w else "rad/s"
                w["cutoff"].value = repr(float(fig["cutoff_hz" if unit == "Hz"
                                                     else "cutoff_rad_s"]))
        elif name == "family" and "realisation" in w:
            allowed = list(model.REALISATIONS_BY_FAMILY.get(new, ()))
            if allowed:
                w["realisation"].options = allowed
                if w["realisation"].value not in allowed:
                    w["realisation"].value = allowed[0]
        elif name == "signal" and "ts" in w:
            sig = self.uploaded if new == "upload" else self.example
            if sig is not None:
                w["ts"].value = repr(float(sig.ts))

    def _signal(self, state):
        if state.signal == "upload":
            if self.uploaded is None:
                raise model.DesignError("no file is uploaded yet: upload a CSV or NPY file, "
                                        "or choose the example", "signal")
            return self.uploaded
        return self.example

    def update(self, initial: bool = False) -> None:
        """Parse the controls, build, redraw; on an invalid value show the error under its
        control and keep the last valid design."""
        self._clear_errors()
        state, problems = model.state_from_query(self._texts())
        self._restrict(state)
        if problems:
            for name, msg in problems.items():
                self._error(name, _DEFAULT_SUFFIX.sub("", msg))
            self._done()
            return
        try:
            self._update(state, initial)
        except Exception as exc:  # a defect: reported on the page, the server goes on
            self._error(None, f"internal error ({type(exc).__name__}: {exc}); please report")
        self._done()

    def _update(self, state, initial: bool) -> None:
        try:
            design = model.build(state, error_norm=False)
        except model.DesignError as exc:
            self._error(exc.field, str(exc))
            return
        signal_error = None
        try:
            signal = self._signal(state)
            v = model.views(design, signal, max_points=SIGNAL_POINTS)
            sfig = model.signal_figures(design, signal)
        except model.DesignError as exc:
            if not initial and self.design is not None:
                self._error(exc.field, str(exc))
                return
            # a first load has no valid design to keep: the design, without the signal
            signal_error, v, sfig = exc, model.views(design, None), None
        self._publish(state, design, v, sfig)
        if signal_error is not None:
            self._error(signal_error.field, str(signal_error))

    def _publish(self, state, design, v, sfig) -> None:
        self.state, self.design = state, design
        for key, cols in v.items():
            if key in self.sources:
                self.sources[key].data = dict(cols)
        if "signal" not in v:
            self.sources["signal"].data = {k: [] for k in
                                           ("t", "y", "estimate", "t_estimate", "x", "truth")}
        fig = design.figures
        self.figures_source.data = _one_row(fig)
        texts = _readouts(fig)
        if sfig is not None:
            self.signal_figures_source.data = _one_row(sfig)
            texts["signal"] = _signal_readout(sfig)
        else:
            self.signal_figures_source.data = {}
            texts["signal"] = "no signal shown"
        self._texts_shown = texts
        self.readout.text = _readout_table(texts)
        if "error_norm_db" in fig and fig["error_norm_db"] is None:
            self._error_norm_later(design)
        self.warnings.text = "<br>".join(html.escape(w) for w in design.warnings)
        unit_hz = state.cutoff_unit == "Hz" and state.spec == "cutoff"
        xcol = "f_hz" if unit_hz else "w"
        for r in self.freq_renderers:
            r.glyph.x = xcol
        self.markers_renderer.glyph.x = xcol
        for ax in self.freq_axes:
            ax.axis_label = "frequency (Hz)" if unit_hz else "ω (rad/s)"
        self.query.text = urlencode(model.state_to_query(state))

    def _error_norm_later(self, design) -> None:
        """A design whose figures leave J out (None: the model defers the one slow figure of
        long windows) gets it from a thread; the plots do not wait for it."""
        doc = self.doc

        def work():
            try:
                value = float(design.filter.error_norm())
            except Exception:  # J is a figure, not the design: shown as not available
                value = math.nan
            try:
                doc.add_next_tick_callback(partial(self._error_norm_done, design, value))
            except Exception:  # pragma: no cover - the page was closed meanwhile
                pass

        threading.Thread(target=work, name="orthodiff-designer-j", daemon=True).start()

    def _error_norm_done(self, design, value) -> None:
        if design is not self.design:  # another design is shown by now
            return
        fig = dict(design.figures, error_norm_db=value)
        self.figures_source.data = _one_row(fig)
        texts = dict(self._texts_shown, error_norm=_readouts(fig)["error_norm"])
        self._texts_shown = texts
        self.readout.text = _readout_table(texts)

    def _done(self) -> None:
        self.revision.text = str(int(self.revision.text) + 1)

    def _clear_errors(self) -> None:
        self.errors = {}
        self.status.text = ""
        for d in self.error_divs.values():
            d.text, d.visible = "", False

    def _error(self, field, message: str) -> None:
        self.errors[field or ""] = message
        div = self.error_divs.get(field) if field else None
        if div is not None and self.widgets[field].visible:
            div.text, div.visible = html.escape(message), True
        else:
            where = "" if not field else f"{field}: "
            self.status.text = (self.status.text + "<br>" if self.status.text else "") + \
                html.escape(where + message)

    def _on_phase_view(self, attr, old, new) -> None:
        for key, rs in self.phase_renderers.items():
            for r in rs:
                r.visible = key == new
        self.phase_plot.title.text = ("Phase after removing the delay" if new == "phase"
                                      else "Group delay (s)")

    # ------------------------------------------------------------------ signal

    def _on_upload_change(self, attr, old, new) -> None:
        """Read the upload once both its content and name have arrived (the next tick of
        the server's loop; at once outside a server session)."""
        if getattr(self.doc, "session_context", None) is None:
            self._on_upload(attr, old, new)
            return
        if not self._upload_pending:
            self._upload_pending = True
            self.doc.add_next_tick_callback(self._upload_now)

    def _upload_now(self) -> None:
        self._upload_pending = False
        self._on_upload("value", None, None)

    def _on_upload(self, attr, old, new) -> None:
        self.upload_status.text = ""
        self.upload_status.styles = dict(_ERROR_STYLE)
        name = self.upload.filename
        value = self.upload.value
        try:
            if not isinstance(name, str) or not isinstance(value, str):
                raise ValueError("upload one file")
            if len(value) > (model.MAX_UPLOAD_BYTES * 4) // 3 + 8:
                raise ValueError(f"{name} is larger than the upload limit of "
                                 f"{model.MAX_UPLOAD_BYTES} bytes: upload a shorter record")
            try:
                data = base64.b64decode(value, validate=True)
            except (binascii.Error, ValueError):
                raise ValueError(f"{name}: the upload arrived damaged (not base64)") from None
            ts = self.state.ts if self.state is not None else None
            signal = model.parse_upload(data, name, ts=ts)
        except (ValueError, TypeError) as exc:
            self.upload_status.text = html.escape(str(exc))
            self._done()
            return
        except Exception as exc:  # a reader's defect: reported, the server goes on
            self.upload_status.text = html.escape(
                f"{name}: could not be read ({type(exc).__name__}: {exc})")
            self._done()
            return
        self.uploaded = signal
        self.upload_status.text = html.escape(
            f"loaded {name}: {signal.y.size} samples of column {signal.column}, "
            f"ts = {signal.ts!r} s")
        self.upload_status.styles = {**_ERROR_STYLE, "color": "#1b5e20"}
        self.set_values(signal="upload", ts=repr(float(signal.ts)))

    # ------------------------------------------------------------------ tuning

    def _on_tune(self) -> None:
        if self._tuning:
            return
        state = self.state or model.DesignState()
        try:
            signal = self._signal(state)
        except model.DesignError as exc:
            self.tune_progress.text = html.escape(str(exc))
            return
        fam = self.tune_family.value
        fam = state.family if fam == "same" else fam
        self._tuning = True
        self.tune_button.disabled = True
        self.tune_progress.text = html.escape(f"tuning {fam} on {signal.name} ...")
        doc = self.doc
        order = state.order
        base = model.state_for_signal(state, signal)

        def later(fn, *args):
            try:
                doc.add_next_tick_callback(partial(fn, *args))
            except Exception:  # pragma: no cover - the page was closed meanwhile
                pass

        def progress(evaluations, elapsed):
            later(self._tune_progress, evaluations, elapsed)

        def work():
            try:
                res = model.autotune_result(signal, family=fam, order=order,
                                            progress=progress)
                new = model.state_from_result(res, base)
                try:
                    front = model.front_view(res)
                except Exception:  # the front is extra information
                    front = None
                later(self._tune_done, new, str(res), front, None)
            except Exception as exc:
                later(self._tune_done, None, None, None, exc)

        threading.Thread(target=work, name="orthodiff-designer-tune", daemon=True).start()

    def _tune_progress(self, evaluations, elapsed) -> None:
        if self._tuning:
            self.tune_progress.text = f"tuning: {int(evaluations)} designs evaluated, " \
                                      f"{float(elapsed):.1f} s"

    def _tune_done(self, state, summary, front, exc) -> None:
        self._tuning = False
        self.tune_button.disabled = False
        if exc is not None:
            self.tune_progress.text = html.escape(f"tuning failed: {exc}")
            self._done()
            return
        self.show_state(state)
        if front is not None:
            cols = {k: np.asarray(v) for k, v in front.items()}
            chosen = cols.get("chosen", np.zeros(len(cols["delay_s"]), dtype=bool))
            cols["color"] = np.where(chosen, "#d62728", "#1f77b4")
            cols["size"] = np.where(chosen, 11.0, 6.0)
            self.sources["front"].data = cols
        self.tune_progress.text = "<pre style='font-size:10px;overflow-x:auto;" \
            "max-width:310px'>" + html.escape(summary) + \
            "</pre>"

    # ------------------------------------------------------------------ export

    def _on_export(self, kind) -> None:
        self.export_status.text = ""
        if self.design is None:
            self.export_status.text = "no valid design to export yet"
            return
        try:
            if kind == "json":
                files = {"orthodiff_filter.json": (model.export_json(self.design),
                                                   "application/json")}
            elif kind in ("h", "c"):
                name = (self.c_name.value or "").strip() or _C_NAME
                src = model.export_c(self.design, name)
                fn = f"{name}.{kind}"
                files = {fn: (src[fn], "text/x-c")}
            else:
                files = {"orthodiff_design.py": (model.export_python(self.design.state),
                                                 "text/x-python")}
        except (ValueError, TypeError) as exc:
            self.export_status.text = html.escape(str(exc))
            return
        ((fn, (text, mime)),) = files.items()
        self._downloads += 1
        self.download.data = {"filename": [fn], "text": [text], "mime": [mime],
                              "n": [self._downloads]}


def _request_arguments(doc) -> dict:
    try:
        return dict(doc.session_context.request.arguments)
    except AttributeError:  # a document outside a server session
        return {}


def make_document(doc, signal=None) -> DesignerApp:
    """Fill the Bokeh document ``doc`` with the designer's page (the server's handler).

    Parameters
    ----------
    doc : bokeh.document.Document
    signal : Signal, optional
        Shown as the uploaded signal from the start.

    Returns
    -------
    DesignerApp

    Examples
    --------
    >>> from bokeh.document import Document
    >>> doc = Document()
    >>> app = make_document(doc)
    >>> "19 taps (3.8 ms)" in doc.get_model_by_name("readouts").text
    True
    """
    return DesignerApp(doc, signal=signal)
