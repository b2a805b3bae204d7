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

from . import model
from .model import *  # noqa: F403  (the model's __all__)

__all__ = list(model.__all__)
