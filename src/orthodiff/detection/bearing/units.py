"""Sampling period of the bearing tools: seconds (``ts``) like the rest of orthodiff.

Until this release the bearing tools took the sampling rate ``fs`` in Hz.  ``fs=`` is still
accepted for one release, with a :class:`DeprecationWarning`: :func:`sampling_period` converts
it and :func:`accepts_fs` adds it to a dataclass constructor whose field is ``ts``.
"""

from __future__ import annotations

import functools

from ..._validation import check_positive, warn

__all__ = ["sampling_period", "accepts_fs"]


def sampling_period(ts: float | None = None, fs: float | None = None, *,
                    default: float | None = None, where: str = "") -> float:
    """The sampling period in seconds from ``ts`` or from the deprecated rate ``fs`` (Hz).

    Parameters
    ----------
    ts : float, optional
        Sampling period in seconds.
    fs : float, optional
        Deprecated: sampling rate in Hz (``ts = 1 / fs``); a :class:`DeprecationWarning` is
        emitted when it is given.
    default : float, optional
        Returned when neither is given (None: one of them is required).
    where : str
        Name of the caller, for the messages.

    Returns
    -------
    float
        ``ts`` in seconds.

    Examples
    --------
    >>> from orthodiff.detection.bearing.units import sampling_period
    >>> sampling_period(ts=1e-4)
    0.0001
    >>> import warnings
    >>> with warnings.catch_warnings(record=True) as w:
    ...     warnings.simplefilter("always")
    ...     ts = sampling_period(fs=12000.0, where="f")
    >>> ts == 1 / 12000.0, w[0].category.__name__
    (True, 'DeprecationWarning')
    """
    pre = f"{where}: " if where else ""
    if fs is not None:
        if ts is not None:
            raise ValueError(f"{pre}give ts={ts!r} (s) or the deprecated fs={fs!r} (Hz), "
                             "not both")
        fs = check_positive("fs", fs)
        warn(f"{pre}fs= (sampling rate in Hz) is deprecated; pass ts= (sampling period in "
             f"seconds, here ts = 1/fs = {1.0 / fs!r})", DeprecationWarning)
        return 1.0 / fs
    if ts is None:
        if default is None:
            raise ValueError(f"{pre}the sampling period ts (seconds) is required")
        return default
    return check_positive("ts", ts)


def accepts_fs(cls):
    """Class decorator: the dataclass ``cls`` (with a field ``ts``) also accepts the deprecated
    keyword ``fs=`` (Hz) in its constructor, converted to ``ts = 1/fs`` with a
    :class:`DeprecationWarning`.

    Parameters
    ----------
    cls : type
        A dataclass with a ``ts`` field.

    Returns
    -------
    type
        ``cls`` with the wrapped ``__init__``.

    Examples
    --------
    >>> from dataclasses import dataclass
    >>> import warnings
    >>> @accepts_fs
    ... @dataclass
    ... class Rate:
    ...     ts: float
    >>> with warnings.catch_warnings():
    ...     warnings.simplefilter("ignore")
    ...     Rate(fs=4.0).ts
    0.25
    """
    init = cls.__init__

    @functools.wraps(init)
    def __init__(self, *args, fs=None, **kw):
        if fs is not None:
            kw["ts"] = sampling_period(kw.pop("ts", None), fs, where=cls.__name__)
        init(self, *args, **kw)

    cls.__init__ = __init__
    return cls
