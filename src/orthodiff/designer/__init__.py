"""The browser designer of ``orthodiff designer`` (issue 14).

:mod:`orthodiff.designer.model` is the browser-independent part: the page's state
(:class:`DesignState`, its URL query form), the design it describes (:func:`build`), the
data of every plot (:func:`views`), the signal panel (:func:`example_signal`,
:func:`parse_upload`), automatic tuning (:func:`tune`) and the exports.  It needs numpy and
scipy only; the Bokeh application on top of it needs the ``designer`` extra
(``pip install "orthodiff[designer]"``) and is not imported here.

Examples
--------
>>> from orthodiff.designer import DesignState, build
>>> build(DesignState()).figures["window"]
19
"""

from __future__ import annotations

from .model import (
    FIELDS,
    MAX_UPLOAD_BYTES,
    MAX_WINDOW,
    Design,
    DesignError,
    DesignState,
    Field,
    Signal,
    build,
    example_signal,
    export_c,
    export_json,
    export_python,
    field_applies,
    parse_upload,
    signal_figures,
    state_for_signal,
    state_from_query,
    state_to_query,
    tune,
    views,
)

__all__ = [
    "FIELDS",
    "MAX_UPLOAD_BYTES",
    "MAX_WINDOW",
    "Design",
    "DesignError",
    "DesignState",
    "Field",
    "Signal",
    "build",
    "example_signal",
    "export_c",
    "export_json",
    "export_python",
    "field_applies",
    "parse_upload",
    "signal_figures",
    "state_for_signal",
    "state_from_query",
    "state_to_query",
    "tune",
    "views",
]
