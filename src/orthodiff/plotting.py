"""Plots of continuous differentiators and their discrete realisations (matplotlib, optional).

matplotlib is imported only when a function is called (``pip install orthodiff[plot]``).
Every function takes ``ax=None`` (a new figure is created) and returns the axes it drew on;
nothing is shown or saved (call ``plt.show()`` or ``ax.figure.savefig(...)`` yourself).

Examples
--------
>>> import matplotlib; matplotlib.use("Agg")
>>> import matplotlib.pyplot as plt, orthodiff as od
>>> fig, ax = plt.subplots()
>>> plot_phase(od.Laguerre(alpha=3, N=1, T=1e-3), ax=ax) is ax
True
>>> plt.close(fig)
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "plot_amplitude",
    "plot_phase",
    "plot_impulse_response",
    "plot_step_response",
    "plot_error_spectrum",
    "plot_front",
]


def _plt():
    try:
        import matplotlib.pyplot as plt
    except ImportError as exc:  # pragma: no cover - exercised only without matplotlib
        raise ImportError(
            "orthodiff.plotting needs matplotlib: pip install matplotlib (or orthodiff[plot])"
        ) from exc
    return plt


def _axes(ax):
    if ax is None:
        _, ax = _plt().subplots()
    return ax


def _split(obj):
    """(continuous parent, discrete filter or None) of a design or a filter."""
    if hasattr(obj, "frequency_response") and hasattr(obj, "ts") and hasattr(obj, "order"):
        parent = getattr(obj, "differentiator", None)
        return parent, obj
    return obj, None


def _default_w(d, filt, w):
    if w is not None:
        return np.asarray(w, dtype=float)
    hi = 100.0 * d.cutoff
    if filt is not None:
        hi = math.pi / filt.ts
    return np.geomspace(1e-2 * d.cutoff, hi, 800)


def plot_amplitude(
    obj,
    w=None,
    *,
    order: int | None = None,
    ax=None,
    db: bool = True,
    approximation: bool = True,
    envelopes: bool = True,
    label: str | None = None,
):
    """Amplitude spectrum of a continuous differentiator or a discrete filter.

    With a filter, both its (phase-aligned) discrete response and the continuous parent are
    drawn (the discrete response aligned to the parent's delay,
    :func:`orthodiff.discrete.analysis.error_spectrum`), with a line at Nyquist.

    Parameters
    ----------
    obj : Differentiator or filter
        A continuous design, or a discrete realisation (``FIRFilter``, ``IIRFilter``, ...)
        whose ``differentiator`` is its continuous parent.
    w : array_like of float, optional
        Angular frequencies in rad/s (log axis); default 800 points from ``cutoff / 100`` to
        ``100 cutoff`` (to Nyquist ``pi / ts`` for a filter).
    order : int, optional
        Derivative order; default the filter's order, or 0 for a design.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; default a new figure.
    db : bool
        Amplitude in dB.
    approximation : bool
        Add the low-pass approximation (3.2)/(3.7) and a line at the cutoff (Jacobi and
        Laguerre only).
    envelopes : bool
        Add the envelopes (3.4) above the cutoff (Jacobi only).
    label : str, optional
        Legend label of the continuous curve.

    Returns
    -------
    matplotlib.axes.Axes
        The axes drawn on.

    Raises
    ------
    ValueError
        If a filter has no continuous parent.

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> import matplotlib.pyplot as plt, orthodiff as od
    >>> ax = plot_amplitude(od.Laguerre(alpha=3, N=1, T=1e-3))
    >>> ax.get_xscale(), [line.get_label() for line in ax.lines]
    ('log', ['laguerre (continuous)', 'low-pass approx.', 'cutoff'])
    >>> plt.close(ax.figure)
    """
    from . import spectra

    d, filt = _split(obj)
    if d is None:
        raise ValueError(f"{obj!r} has no continuous parent to plot")
    n = (filt.order if filt is not None else 0) if order is None else order
    w = _default_w(d, filt, w)
    ax = _axes(ax)

    def conv(a):
        if not db:
            return a
        with np.errstate(divide="ignore"):
            return 20 * np.log10(a)

    cont = conv(np.abs(d.frequency_response(w, n)))
    ax.plot(w, cont, label=label or f"{d.family} (continuous)")
    if filt is not None:
        from .discrete.analysis import error_spectrum

        hd, _ = error_spectrum(filt, w)
        ax.plot(w, conv(np.abs(hd)), "--", label="discrete")
        ax.axvline(math.pi / filt.ts, color="0.6", lw=0.8, ls=":", label="Nyquist")
    if approximation and d.family in ("jacobi", "laguerre"):
        ax.plot(w, conv(spectra.lowpass_approximation(d, w, n)), ":", label="low-pass approx.")
        ax.axvline(d.cutoff, color="0.4", lw=0.8, ls="-.", label="cutoff")
    if envelopes and d.family == "jacobi":
        lo, up = spectra.envelopes(d, w, n)
        sel = w > d.cutoff
        ax.plot(w[sel], conv(up[sel]), color="0.5", lw=0.8, label="envelopes (3.4)")
        with np.errstate(divide="ignore"):
            ax.plot(w[sel], conv(lo[sel]), color="0.5", lw=0.8)
    ax.set_xscale("log")
    if db:
        # zeros of a discrete response (bilinear at Nyquist) or of the envelopes go to -inf:
        # keep the view on the continuous spectrum
        finite = cont[np.isfinite(cont)]
        if finite.size:
            ax.set_ylim(bottom=max(ax.get_ylim()[0], float(finite.min()) - 40.0))
    ax.set_xlabel("frequency (rad/s)")
    ax.set_ylabel("amplitude (dB)" if db else "amplitude")
    ax.legend(fontsize="small")
    return ax


def plot_phase(obj, w=None, *, order: int | None = None, ax=None, label: str | None = None):
    """Phase spectrum (unwrapped, radians) of a design, or of a filter and its parent.

    A filter's phase is drawn aligned to its parent's delay (the response of
    :func:`orthodiff.discrete.analysis.error_spectrum`, i.e. ``arg H(w) - w (parent.delay -
    filt.delay)``): the half-sample lag of the mid-point rule is taken out, so the two curves
    differ only by the discretisation error.

    Parameters
    ----------
    obj : Differentiator or filter
        A continuous design, or a discrete realisation (``FIRFilter``, ``IIRFilter``, ...)
        whose ``differentiator`` is its continuous parent.
    w : array_like of float, optional
        Angular frequencies in rad/s (linear axis); default 2000 points from 0 to
        ``20 cutoff`` (to Nyquist ``pi / ts`` for a filter).
    order : int, optional
        Derivative order; default the filter's order, or 0 for a design.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; default a new figure.
    label : str, optional
        Legend label of the continuous curve.

    Returns
    -------
    matplotlib.axes.Axes
        The axes drawn on.

    Raises
    ------
    ValueError
        If a filter has no continuous parent.

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> import matplotlib.pyplot as plt, orthodiff as od
    >>> ax = plot_phase(od.Laguerre(alpha=3, N=1, T=1e-3))
    >>> ax.get_ylabel()
    'phase (rad)'
    >>> plt.close(ax.figure)
    """
    d, filt = _split(obj)
    if d is None:
        raise ValueError(f"{obj!r} has no continuous parent to plot")
    n = (filt.order if filt is not None else 0) if order is None else order
    if w is None:
        w = np.linspace(0.0, (math.pi / filt.ts) if filt is not None else 20 * d.cutoff, 2000)
    w = np.asarray(w, dtype=float)
    ax = _axes(ax)
    ax.plot(w, np.unwrap(np.angle(d.frequency_response(w, n))), label=label or "continuous")
    if filt is not None:
        from .discrete.analysis import error_spectrum

        hd, _ = error_spectrum(filt, w)
        ax.plot(w, np.unwrap(np.angle(hd)), "--", label="discrete")
    ax.set_xlabel("frequency (rad/s)")
    ax.set_ylabel("phase (rad)")
    ax.legend(fontsize="small")
    return ax


def _time_grid(d, t):
    if t is not None:
        return np.asarray(t, dtype=float)
    lo, hi = d.support
    if not math.isfinite(hi):
        hi = max(4.0 * d.delay, 0.0) + 10.0 * d.T
        if d.family == "hermite":
            hi = d.mu + 6.0 * d.T
    lo = max(lo, 0.0)
    return np.linspace(lo, hi, 1000)


def plot_impulse_response(obj, t=None, *, order: int | None = None, ax=None):
    """Impulse response ``g^(n)(t)`` of a design; with an FIR filter also its taps divided by
    ts (at the lags they sample).

    Parameters
    ----------
    obj : Differentiator or filter
        A continuous design, or a discrete realisation (``FIRFilter``, ``IIRFilter``, ...)
        whose ``differentiator`` is its continuous parent.
    t : array_like of float, optional
        Lags in seconds; default 1000 points over the support (for an infinite kernel up to
        ``4 delay + 10 T``; Hermite ``mu + 6 T``).
    order : int, optional
        Derivative order; default the filter's order, or 0 for a design.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; default a new figure.

    Returns
    -------
    matplotlib.axes.Axes
        The axes drawn on.

    Raises
    ------
    ValueError
        If a filter has no continuous parent.

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> import matplotlib.pyplot as plt, orthodiff as od
    >>> f = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=1)
    >>> ax = plot_impulse_response(f)
    >>> [line.get_label() for line in ax.lines], len(ax.lines[1].get_xdata())  # 10 taps
    (['continuous', 'taps / ts'], 10)
    >>> plt.close(ax.figure)
    """
    d, filt = _split(obj)
    if d is None:
        raise ValueError(f"{obj!r} has no continuous parent to plot")
    n = (filt.order if filt is not None else 0) if order is None else order
    t = _time_grid(d, t)
    ax = _axes(ax)
    with np.errstate(all="ignore"):
        ax.plot(t, d.kernel_derivative(t, n), label="continuous")
    if filt is not None and hasattr(filt, "taps"):
        lag = np.arange(len(filt.taps)) * filt.ts + (d.delay - filt.delay)
        ax.plot(lag, np.asarray(filt.taps) / filt.ts, "o", ms=3, label="taps / ts")
    ax.set_xlabel("lag t (s)")
    ax.set_ylabel(f"g^({n})(t)")
    ax.legend(fontsize="small")
    return ax


def plot_step_response(obj, t=None, *, ax=None):
    """Step response (closed form) of a design; with an order-0 FIR filter also the discrete
    step response (cumulative sum of the taps, drawn at the lags they realise).

    Parameters
    ----------
    obj : Differentiator or filter
        A continuous design, or a discrete realisation (``FIRFilter``, ``IIRFilter``, ...)
        whose ``differentiator`` is its continuous parent.
    t : array_like of float, optional
        Times in seconds; default as for :func:`plot_impulse_response`.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; default a new figure.

    Returns
    -------
    matplotlib.axes.Axes
        The axes drawn on.

    Raises
    ------
    ValueError
        If a filter has no continuous parent.

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> import matplotlib.pyplot as plt, orthodiff as od
    >>> ax = plot_step_response(od.Hermite(N=1, T=1e-3, mu=5e-3))
    >>> round(float(ax.lines[0].get_ydata()[-1]), 6)  # at mu + 6 T: all of the mass
    1.0
    >>> plt.close(ax.figure)
    """
    d, filt = _split(obj)
    if d is None:
        raise ValueError(f"{obj!r} has no continuous parent to plot")
    t = _time_grid(d, t)
    ax = _axes(ax)
    ax.plot(t, d.step_response(t), label="continuous")
    if filt is not None and hasattr(filt, "taps") and filt.order == 0:
        k = np.arange(len(filt.taps))
        ax.step(
            k * filt.ts + (d.delay - filt.delay),
            np.cumsum(filt.taps),
            where="post",
            label="discrete",
        )
    ax.set_xlabel("t (s)")
    ax.set_ylabel("step response")
    ax.legend(fontsize="small")
    return ax


def plot_error_spectrum(filt, w=None, *, ax=None):
    """``|H_d(w) - (i w)^n G(w)|`` and ``|(i w)^n G(w)|`` in dB up to Nyquist: the parts of
    the error norm (3.12), whose value J is the title.

    ``H_d`` is the discrete response aligned to the parent's delay
    (:func:`orthodiff.discrete.analysis.error_spectrum`).

    Parameters
    ----------
    filt : filter
        A discrete realisation whose ``differentiator`` is its continuous parent.
    w : array_like of float, optional
        Angular frequencies in rad/s; default 1999 points in ``(0, pi / ts]``.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; default a new figure.

    Returns
    -------
    matplotlib.axes.Axes
        The axes drawn on.

    Raises
    ------
    ValueError
        If ``filt`` is not a discrete filter with a continuous parent.

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> import matplotlib.pyplot as plt, orthodiff as od
    >>> f = od.Jacobi(alpha=3, beta=3, N=1, T=1e-2).discretize(1e-3, order=1)
    >>> ax = plot_error_spectrum(f)
    >>> ax.get_title()  # J = error_norm(f), in dB
    'J = -34.5 dB'
    >>> plt.close(ax.figure)
    """
    from .discrete.analysis import error_norm, error_spectrum

    d, filt = _split(filt)
    if filt is None or d is None:
        raise ValueError("plot_error_spectrum needs a discrete filter with a continuous parent")
    w = np.linspace(0.0, math.pi / filt.ts, 2000)[1:] if w is None else np.asarray(w, float)
    hd, hc = error_spectrum(filt, w)
    ax = _axes(ax)
    with np.errstate(divide="ignore"):
        ax.plot(w, 20 * np.log10(np.abs(hd - hc)), label="|H_d - (iw)^n G|")
        ax.plot(w, 20 * np.log10(np.abs(hc)), ":", label="|(iw)^n G|")
    ax.set_title(f"J = {error_norm(filt):.1f} dB")
    ax.set_xlabel("frequency (rad/s)")
    ax.set_ylabel("dB")
    ax.legend(fontsize="small")
    return ax


def plot_front(front, *, ax=None, unit: str = "samples", candidates: bool = True):
    """The delay/accuracy front of an autotune result: estimated RMSE against delay.

    The front's points are the first line of the axes (markers joined as a staircase: within
    a delay budget, the best error available is that of the last point to its left); the
    design autotune returned is the second line (a star), on the front or above it; with
    ``candidates``, every design evaluated (with a trusted estimate) is a grey dot behind
    them.

    Parameters
    ----------
    front : orthodiff.tuning.front.Front
        E.g. ``res.front`` of :func:`orthodiff.autotune`.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; default a new figure.
    unit : {"samples", "s"}
        The delay axis.
    candidates : bool
        Draw the dominated designs too.

    Returns
    -------
    matplotlib.axes.Axes
        The axes drawn on.

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> import matplotlib.pyplot as plt, numpy as np, orthodiff as od
    >>> s = od.examples.two_sines()
    >>> front = od.autotune(s.y, s.ts, family="hermite").front
    >>> ax = plot_front(front)
    >>> bool(np.allclose(ax.lines[0].get_ydata(), front.rmses))
    True
    >>> plt.close(ax.figure)
    """
    if unit not in ("samples", "s"):
        raise ValueError(f"unit={unit!r} must be 'samples' or 's'")
    scale = 1.0 / front.ts if unit == "samples" else 1.0
    ax = _axes(ax)
    pts = list(front)
    if candidates and front.candidates is not None and len(front.candidates) and pts:
        c = np.asarray(front.candidates, dtype=float)
        top = 3.0 * max(p.rmse for p in pts)
        keep = np.isfinite(c[:, 1]) & (c[:, 1] <= top)
        ax.scatter(c[keep, 0] * scale, c[keep, 1], s=4, color="0.75", zorder=1,
                   label="designs evaluated")
    ax.plot([p.delay * scale for p in pts], [p.rmse for p in pts], "o-",
            drawstyle="steps-post", zorder=3, label="front (Pareto-optimal)")
    ch = front.chosen
    if ch is not None:
        ax.plot([ch.delay * scale], [ch.rmse], "*", markersize=14, zorder=4,
                label=f"autotune's choice ({ch.family})")
    ax.set_yscale("log")
    ax.set_xlabel("delay (samples)" if unit == "samples" else "delay (s)")
    ax.set_ylabel(f"estimated RMSE of d^{front.order}y/dt^{front.order}")
    ax.set_title(f"delay/accuracy front, order {front.order}")
    ax.legend(fontsize="small")
    return ax
