"""Rolling-element bearing geometry, its characteristic frequencies and the fault types."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..._validation import check_choice, check_int, check_positive

__all__ = ["BearingGeometry", "SKF_6205_2RS", "SKF_6203_2RS", "FAULT_TYPES", "INCH",
           "severity_for_diameter"]

#: The localised faults the simulator and the readers know.
FAULT_TYPES = ("outer-race", "inner-race", "ball")
#: One inch in metres.
INCH = 0.0254


@dataclass(frozen=True)
class BearingGeometry:
    """Rolling-element bearing geometry and its characteristic frequencies.

    Ratios to the shaft frequency ``fr`` (McFadden & Smith 1984), ``r = d/D cos(phi)``:
    ``bpfo = n/2 (1 - r)``, ``bpfi = n/2 (1 + r)``, ``ftf = (1 - r)/2``,
    ``bsf = D/(2 d) (1 - r^2)`` (ball spin).  A ball defect strikes both races once per spin,
    so its impacts come at ``2 bsf`` (the "rolling element" frequency CWRU lists).

    Parameters
    ----------
    n_elements : int
        Number of rolling elements.
    ball_diameter, pitch_diameter : float
        Diameters in metres (ball smaller than pitch).
    contact_angle : float
        Contact angle in radians.
    name : str
        A label.

    Examples
    --------
    >>> from orthodiff.detection.bearing import SKF_6205_2RS
    >>> [round(v, 4) for v in (SKF_6205_2RS.bpfi, SKF_6205_2RS.bpfo, SKF_6205_2RS.ftf,
    ...                        2 * SKF_6205_2RS.bsf)]
    [5.4152, 3.5848, 0.3983, 4.7134]
    """

    n_elements: int
    ball_diameter: float  # m
    pitch_diameter: float  # m
    contact_angle: float = 0.0  # rad
    name: str = "custom"

    def __post_init__(self):
        check_int("n_elements", self.n_elements, 1)
        check_positive("ball_diameter", self.ball_diameter)
        check_positive("pitch_diameter", self.pitch_diameter)
        if self.ball_diameter >= self.pitch_diameter:
            raise ValueError(f"ball_diameter={self.ball_diameter!r} must be smaller than "
                             f"pitch_diameter={self.pitch_diameter!r}")

    @property
    def _r(self) -> float:
        return self.ball_diameter / self.pitch_diameter * math.cos(self.contact_angle)

    @property
    def bpfo(self) -> float:
        """Ball-pass frequency of the outer race, per shaft revolution."""
        return self.n_elements / 2 * (1 - self._r)

    @property
    def bpfi(self) -> float:
        """Ball-pass frequency of the inner race, per shaft revolution."""
        return self.n_elements / 2 * (1 + self._r)

    @property
    def ftf(self) -> float:
        """Fundamental train (cage) frequency, per shaft revolution."""
        return (1 - self._r) / 2

    @property
    def bsf(self) -> float:
        """Ball spin frequency, per shaft revolution."""
        return self.pitch_diameter / (2 * self.ball_diameter) * (1 - self._r**2)

    def impact_ratio(self, fault: str) -> float:
        """Impacts per shaft revolution of a localised ``fault``.

        Parameters
        ----------
        fault : str
            One of :data:`FAULT_TYPES`.

        Returns
        -------
        float
            ``bpfo``, ``bpfi`` or ``2 bsf``.

        Examples
        --------
        >>> from orthodiff.detection.bearing import SKF_6205_2RS
        >>> round(SKF_6205_2RS.impact_ratio("outer-race"), 4)
        3.5848
        """
        check_choice("fault", fault, FAULT_TYPES)
        return {"outer-race": self.bpfo, "inner-race": self.bpfi, "ball": 2 * self.bsf}[fault]

    def frequencies(self, shaft_hz: float) -> dict:
        """Characteristic frequencies in Hz at a shaft frequency ``shaft_hz``.

        Parameters
        ----------
        shaft_hz : float
            Shaft rotation frequency in Hz (rpm / 60).

        Returns
        -------
        dict
            ``shaft``, ``bpfo``, ``bpfi``, ``ftf``, ``bsf`` and ``ball_impacts`` in Hz.

        Examples
        --------
        >>> from orthodiff.detection.bearing import SKF_6205_2RS
        >>> round(SKF_6205_2RS.frequencies(30.0)["bpfi"], 2)
        162.46
        """
        f = check_positive("shaft_hz", shaft_hz)
        return {"shaft": f, "bpfo": self.bpfo * f, "bpfi": self.bpfi * f, "ftf": self.ftf * f,
                "bsf": self.bsf * f, "ball_impacts": 2 * self.bsf * f}


#: Drive-end bearing of the CWRU rig (dimensions in inches from the data set's description).
SKF_6205_2RS = BearingGeometry(9, 0.3126 * INCH, 1.537 * INCH, 0.0, "6205-2RS JEM SKF")
#: Fan-end bearing of the CWRU rig.
SKF_6203_2RS = BearingGeometry(8, 0.2656 * INCH, 1.122 * INCH, 0.0, "6203-2RS JEM SKF")


def severity_for_diameter(mil: float) -> float:
    """Impulse strength (N s) the simulator uses for a defect of ``mil`` thousandths of an inch.

    ``3e-5 * mil / 7`` (a stated assumption: proportional to the defect size, the 7-mil
    defect of CWRU being the smallest synthetic fault).

    Parameters
    ----------
    mil : float
        Defect diameter in thousandths of an inch (> 0).

    Returns
    -------
    float
        Impulse strength in N s.

    Examples
    --------
    >>> severity_for_diameter(14)
    6e-05
    """
    return 3e-5 * check_positive("mil", mil) / 7.0
