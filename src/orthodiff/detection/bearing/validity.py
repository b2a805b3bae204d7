"""Is a vibration record usable at all?  Dead, stuck, clipped and non-finite records.

A residual test compares a record against a model of the healthy machine; a record that holds
no vibration (a dead sensor reads 0, or a constant offset), only a few distinct values (a
stuck sensor toggling between codes), saturated samples (the sensor or the ADC clips at its
rails) or NaN/inf (dropped samples) says nothing about the bearing, and a verdict on it would
be noise: a dead sensor has a zero residual and would pass as healthy.  :func:`check_record`
names what is wrong; :meth:`BearingModel.monitor` returns the verdict ``"invalid"`` with that
reason instead of ``"healthy"``/``"fault"``, and fitting or calibrating on such a record is a
``ValueError``.

The criteria (in this order; the first that holds is the reason):

1. *non-finite*: any sample is NaN or inf;
2. *constant*: every sample is equal (all zero: a dead sensor), or the peak-to-peak range is at
   most ``flat_rtol = 1e-9`` of the largest magnitude (far below any ADC's resolution);
3. *stuck*: fewer than ``min_levels = 4`` distinct values;
4. *clipped*: the maximum or the minimum value (a rail) is taken by at least ``clip_fraction
   = 1 %`` of the samples **and** in a run of at least ``clip_run = 2`` consecutive samples.
   In an unclipped record of broadband vibration the extremes are isolated peaks, taken by
   one sample (for 1 % of the samples to share the top code, the ADC step would have to be
   about 1.5 standard deviations: then the record is stuck); a saturated channel piles
   samples up at its rail, in runs, since sampled vibration is correlated from sample to
   sample.  Limits: white noise clipped at exactly 1 % of its samples has no two adjacent
   rail samples in about 30 % of 12,000-sample records (give ``clip_run=1`` to rely on the
   fraction alone); a slowly varying, coarsely quantised signal can spend runs at its
   extreme code (raise ``clip_fraction`` for such data).

Examples
--------
>>> import numpy as np
>>> from orthodiff.detection.bearing import check_record
>>> y = np.random.default_rng(0).normal(size=12000)
>>> check_record(y) is None
True
>>> check_record(np.zeros(12000))
'all 12000 samples are 0 (a dead sensor or an unconnected channel)'
>>> print(check_record(np.clip(y, -1.5, 1.5)))  # doctest: +ELLIPSIS
clipped: 6.56 % of the samples sit at the maximum 1.5 ...
"""

from __future__ import annotations

import numpy as np

from ..._validation import as_float_array, check_int, check_real

__all__ = ["CLIP_FRACTION", "CLIP_RUN", "MIN_LEVELS", "RecordCheck", "check_record"]

#: Fraction of the samples at one rail from which a record counts as clipped.
CLIP_FRACTION = 0.01
#: Run of consecutive samples at a rail that a clipped record must also show.
CLIP_RUN = 2
#: A record with fewer distinct values is stuck.
MIN_LEVELS = 4
_FLAT_RTOL = 1e-9


def _longest_run(mask: np.ndarray) -> int:
    if not mask.any():
        return 0
    edges = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return int(np.max(np.flatnonzero(edges == -1) - np.flatnonzero(edges == 1)))


def check_record(y, *, clip_fraction: float = CLIP_FRACTION, clip_run: int = CLIP_RUN,
                 min_levels: int = MIN_LEVELS) -> str | None:
    """Why the record ``y`` is unusable for a residual test, or None if it is usable.

    Parameters
    ----------
    y : array_like (n,)
        One channel of acceleration samples.
    clip_fraction : float in (0, 1]
        Fraction of the samples at the maximum (or at the minimum) from which the record
        counts as clipped, together with ``clip_run``.
    clip_run : int >= 1
        Longest run of consecutive samples at that rail needed to call it clipped.
    min_levels : int >= 2
        Fewer distinct values make the record stuck.

    Returns
    -------
    str or None
        The reason (the criteria of the module docstring, with the numbers), or None.

    Raises
    ------
    ValueError
        If ``y`` is not 1-D or a parameter is out of range.

    Examples
    --------
    >>> import numpy as np
    >>> from orthodiff.detection.bearing import check_record
    >>> check_record(np.full(100, 2.5))
    'constant record: all 100 samples equal 2.5 (a dead sensor with an offset, or a stuck channel)'
    >>> check_record(np.r_[np.ones(10), np.nan, np.ones(5)])
    '1 of 16 samples are NaN or inf (first at sample 10, counted from 0)'
    """
    y = as_float_array("y", y)
    if y.ndim != 1:
        raise ValueError(f"y must be one channel (1-D), got shape {y.shape}")
    check = RecordCheck(clip_fraction=clip_fraction, clip_run=clip_run, min_levels=min_levels)
    check.add(y)
    return check.reason()


def _runs(at: np.ndarray) -> tuple[int, int, int]:
    """(longest, leading, trailing) runs of True in ``at`` (non-empty)."""
    if not at.any():
        return 0, 0, 0
    lead = at.size if at.all() else int(np.argmin(at))
    trail = at.size if at.all() else int(np.argmin(at[::-1]))
    return _longest_run(at), lead, trail


class RecordCheck:
    """:func:`check_record` of a channel that arrives in pieces (a file read in chunks): the
    same reason, word for word, from bounded memory (the extremes with their counts and runs,
    at most ``min_levels`` distinct values, the first non-finite sample).

    Parameters
    ----------
    clip_fraction, clip_run, min_levels
        As :func:`check_record`.

    Attributes
    ----------
    samples : int
        Samples fed so far.
    nonfinite : int
        NaN or inf samples among them.
    first_nonfinite : int or None
        The first of them (counted from 0).

    Examples
    --------
    >>> import numpy as np
    >>> y = np.clip(np.random.default_rng(0).normal(size=12000), -1.5, 1.5)
    >>> check = RecordCheck()
    >>> for piece in np.array_split(y, 7):
    ...     check.add(piece)
    >>> check.reason() == check_record(y)
    True
    """

    def __init__(self, *, clip_fraction: float = CLIP_FRACTION, clip_run: int = CLIP_RUN,
                 min_levels: int = MIN_LEVELS):
        frac = check_real("clip_fraction", clip_fraction)
        if not 0.0 < frac <= 1.0:
            raise ValueError(f"clip_fraction={clip_fraction!r} must be in (0, 1] (e.g. 0.01: "
                             "1 %)")
        self.frac = frac
        self.clip_run = check_int("clip_run", clip_run, 1)
        self.min_levels = check_int("min_levels", min_levels, 2)
        self.samples = 0
        self.nonfinite = 0  # non-finite samples
        self.first_nonfinite = None
        self._levels: list | None = []  # distinct values while fewer than min_levels
        # per rail: [value, count, longest run, trailing run]
        self._hi = None
        self._lo = None

    def add(self, y) -> None:
        """Feed the next samples.

        Parameters
        ----------
        y : array_like (n,)
            The next samples of the channel, in order.
        """
        y = as_float_array("y", y)
        if y.ndim != 1:
            raise ValueError(f"y must be one channel (1-D), got shape {y.shape}")
        n0 = self.samples
        self.samples += y.size
        if y.size == 0:
            return
        bad = ~np.isfinite(y)
        if bad.any():
            if self.first_nonfinite is None:
                self.first_nonfinite = n0 + int(np.argmax(bad))
            self.nonfinite += int(bad.sum())
        if self.nonfinite:
            return  # the reason is known; the count goes on
        if self._levels is not None:
            k = self.min_levels
            found = self._levels
            rest = y[:4096]
            if np.unique(rest).size >= k:
                self._levels = None
            else:
                rest = y[~np.isin(y, found)] if found else y
                while rest.size and len(found) < k:
                    found.append(float(rest[0]))
                    rest = rest[rest != rest[0]]
                self._levels = found if len(found) < k else None
        self._hi = self._rail(self._hi, y, float(y.max()), 1)
        self._lo = self._rail(self._lo, y, float(y.min()), -1)

    @staticmethod
    def _rail(state, y, v, sign):
        longest, lead, trail = _runs(y == v)
        if state is None or sign * v > sign * state[0]:
            return [v, int(np.count_nonzero(y == v)), longest, trail]
        if v == state[0]:
            full = lead == y.size
            state[2] = max(state[2], longest, state[3] + lead)
            state[1] += int(np.count_nonzero(y == v))
            state[3] = state[3] + y.size if full else trail
            return state
        state[3] = 0
        return state

    def reason(self) -> str | None:
        """Why the channel fed so far is unusable for a residual test, or None (the words of
        :func:`check_record`).

        Returns
        -------
        str or None
        """
        n = self.samples
        if n == 0:
            return "the record is empty (0 samples)"
        if self.nonfinite:
            return (f"{self.nonfinite} of {n} samples are NaN or inf (first at sample "
                    f"{self.first_nonfinite}, counted from 0)")
        lo, hi = self._lo[0], self._hi[0]
        if hi == lo:
            if lo == 0.0:
                return f"all {n} samples are 0 (a dead sensor or an unconnected channel)"
            return (f"constant record: all {n} samples equal {lo:.6g} (a dead sensor with an "
                    "offset, or a stuck channel)")
        level = max(abs(lo), abs(hi))
        if hi - lo <= _FLAT_RTOL * level:
            return (f"flat record: the peak-to-peak range {hi - lo:.3g} is below "
                    f"{_FLAT_RTOL:g} of its level {level:.6g} (a dead sensor with an offset)")
        if self._levels is not None:
            values = np.sort(np.array(self._levels))
            shown = ", ".join(f"{v:.6g}" for v in values)
            return (f"stuck record: only {values.size} distinct values ({shown}) in {n} "
                    f"samples (fewer than min_levels={self.min_levels}; a stuck sensor or an "
                    "ADC toggling between codes)")
        for (rail, count, run, _), name in ((self._hi, "maximum"), (self._lo, "minimum")):
            share = count / n
            if share >= self.frac and run >= self.clip_run:
                return (f"clipped: {100 * share:.3g} % of the samples sit at the {name} "
                        f"{rail:.6g} (runs of up to {run} samples; the criterion is >= "
                        f"{100 * self.frac:g} % at a rail and a run >= {self.clip_run}): the "
                        "sensor or the ADC saturates; lower the gain or widen the input range")
        return None
