"""Progress reports of a tuning run: :class:`Throttle` limits how often the tuner calls the
user's ``progress(evaluations, elapsed_seconds)``; :class:`TerminalProgress` is such a callback
drawing a tqdm progress bar on a terminal (used by ``orthodiff tune``)."""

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
    """A progress bar (`tqdm <https://tqdm.github.io>`_, optional extra ``progress``) on
    ``stream`` (stderr), drawn only if the stream is a terminal and only once the work has
    lasted ``after`` seconds; ``close()`` (or leaving a ``with`` block) erases it.  Use as
    ``autotune(..., progress=p)``: it is called as ``p(evaluations, elapsed_seconds)``.

    Without tqdm, or when ``stream`` is not a terminal, it stays silent (``enabled`` is
    False; ``available`` says whether tqdm could be imported).

    Parameters
    ----------
    stream : file-like, optional
        Where to draw (default ``sys.stderr``); nothing is written unless ``stream.isatty()``.
    after : float
        Seconds of silence before the bar appears (short runs show nothing; tqdm's ``delay``).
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
        self.after = float(after)
        self.label = label
        self.shown = False
        self.available = True
        self._bar = None
        isatty = getattr(self.stream, "isatty", None)
        if isatty and isatty():
            try:
                from tqdm import tqdm
            except ImportError:
                self.available = False
            else:
                # total unknown: a counter with the rate and the elapsed time; leave=False
                # erases the line at close, so nothing remains between the outputs
                self._bar = tqdm(total=None, file=self.stream, delay=self.after,
                                 desc=self.label, unit=" evaluations", leave=False,
                                 mininterval=0.1, dynamic_ncols=True)
        self.enabled = self._bar is not None

    def __call__(self, evaluations: int, elapsed: float) -> None:
        if self._bar is None:
            return
        self._bar.update(max(0, int(evaluations) - self._bar.n))
        if elapsed >= self.after:
            self.shown = True

    def close(self) -> None:
        """Erase the bar (if it was drawn) and release it; calling it again does nothing."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None
        self.shown = False

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()
