"""Vibration records: channels sampled every ``ts`` seconds with optional speed information."""

from __future__ import annotations

from dataclasses import KW_ONLY, dataclass, field

import numpy as np

from ..._validation import check_positive
from .units import accepts_fs

__all__ = ["VibrationRecord"]


@accepts_fs
@dataclass(frozen=True, eq=False)
class VibrationRecord:
    """Vibration channels sampled every ``ts`` seconds with optional speed information.

    Parameters
    ----------
    channels : dict
        Name -> 1-D array (acceleration).
    ts : float
        Sampling period in seconds (keyword).  The deprecated ``fs=`` (Hz) is accepted with a
        :class:`DeprecationWarning`; :attr:`fs` reads the rate.
    rpm : float or None
        Nominal shaft speed.
    angle, speed : ndarray or None
        Shaft angle (rad) and speed (rad/s) at the samples, when known.
    meta : dict
        Source, fault type, impact times, ...

    Examples
    --------
    >>> import numpy as np
    >>> from orthodiff.detection import VibrationRecord
    >>> rec = VibrationRecord({"acc": np.zeros(2400)}, ts=1 / 12000, rpm=1797.0)
    >>> rec.names, rec.n_samples, rec.duration, rec.fs
    (('acc',), 2400, 0.2, 12000.0)
    """

    channels: dict
    _: KW_ONLY
    ts: float
    rpm: float | None = None
    angle: np.ndarray | None = None
    speed: np.ndarray | None = None
    meta: dict = field(default_factory=dict)

    def __post_init__(self):
        object.__setattr__(self, "ts", check_positive("ts", self.ts))
        if not self.channels:
            raise ValueError("a record needs at least one channel")
        if self.rpm is not None:
            object.__setattr__(self, "rpm", check_positive("rpm", self.rpm))

    @property
    def fs(self) -> float:
        """Sampling rate in Hz, ``1 / ts`` (read-only)."""
        return 1.0 / self.ts

    @property
    def names(self) -> tuple:
        """The channel names, in order."""
        return tuple(self.channels)

    def channel(self, name: str | None = None) -> np.ndarray:
        """One channel (the first one by default).

        Parameters
        ----------
        name : str, optional
            Channel name; must be in :attr:`names`.

        Returns
        -------
        ndarray
            The samples.

        Examples
        --------
        >>> import numpy as np
        >>> from orthodiff.detection import VibrationRecord
        >>> rec = VibrationRecord({"DE": np.ones(3), "FE": np.zeros(3)}, ts=1e-4)
        >>> rec.channel().tolist(), rec.channel("FE").tolist()
        ([1.0, 1.0, 1.0], [0.0, 0.0, 0.0])
        """
        if name is None:
            return self.channels[self.names[0]]
        if name not in self.channels:
            raise ValueError(f"channel={name!r} is not in the record; it has {self.names}")
        return self.channels[name]

    @property
    def n_samples(self) -> int:
        """Samples in the first channel."""
        return int(np.size(self.channel()))

    @property
    def duration(self) -> float:
        """Length in seconds (``n_samples * ts``)."""
        return self.n_samples / self.fs
