"""Progress reports of a tuning run: :class:`Throttle` limits how often the tuner calls the
user's ``progress(evaluations, elapsed_seconds)``; :class:`TerminalProgress` is such a callback
drawing a one-line indicator on a terminal (used by ``orthodiff tune``)."""

from __future__ import annotations

import sys
import time

__all__ = ["TerminalProgress", "Throttle"]


class Throttle:
    """Counts ``tick()`` calls and passes ``callback(evaluations, elapsed_seconds)`` on at most
    every ``interval`` seconds.

    Parameters
    ----------
    callback : callable
        ``callback(evaluations, elapsed_seconds)``.
    interval : float
        Least time between two calls (default 0.1 s).

    Examples
    --------
    >>> seen = []
    >>> t = Throttle(lambda n, s: seen.append(n), interval=0.0)
    >>> t.tick(); t.tick()
    >>> seen, t.count
    ([1, 2], 2)
    """

    def __init__(self, callback, interval: float = 0.1):
        self.callback = callback
        self.interval = interval
        self.t0 = time.perf_counter()
        self.last = 0.0
        self.count = 0

    def tick(self) -> None:
        """One kappa_P evaluation."""
        self.count += 1
        now = time.perf_counter() - self.t0
        if now - self.last >= self.interval:
            self.last = now
            self.callback(self.count, now)


class TerminalProgress:
    """A progress indicator on ``stream`` (stderr) shown only after ``after`` seconds and only
    if the stream is a TTY; ``close()`` erases it.  Use as ``autotune(..., progress=p)``.

    Parameters
    ----------
    stream : file-like, optional
        Where to draw (default ``sys.stderr``); nothing is written unless ``stream.isatty()``.
    after : float
        Seconds of silence before the indicator appears (short runs show nothing).
    label : str
        Text in front of the counter.

    Examples
    --------
    >>> import io
    >>> p = TerminalProgress(io.StringIO(), after=1.0)    # not a terminal: stays silent
    >>> p(10, 5.0); p.enabled
    False
    """

    def __init__(self, stream=None, after: float = 1.0, label: str = "tuning"):
        self.stream = sys.stderr if stream is None else stream
        self.after = after
        self.label = label
        self.shown = False
        isatty = getattr(self.stream, "isatty", None)
        self.enabled = bool(isatty and isatty())

    def __call__(self, evaluations: int, elapsed: float) -> None:
        if not self.enabled or elapsed < self.after:
            return
        spin = "|/-\\"[evaluations // 4 % 4]
        self.stream.write(f"\r{self.label} {spin} {evaluations} evaluations, {elapsed:.1f} s")
        self.stream.flush()
        self.shown = True

    def close(self) -> None:
        """Erase the indicator (if it was drawn)."""
        if self.shown:
            self.stream.write("\r\033[K")
            self.stream.flush()
            self.shown = False
