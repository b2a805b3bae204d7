"""Detection thresholds designed from fault-free data (thesis 4.1.2 and 4.2.3).

A Gaussian distribution is fitted to a fault-free (collision-free) residual and the threshold
is placed ``k`` standard deviations away from the mean, ``k`` chosen directly or from a stated
false-alarm probability per sample.  Two conventions exist in the thesis and both are offered:

* ``sided="two"`` (4.1.2, collisions): an alarm when ``|r - mean| > k * std``; the designed
  false-alarm probability is ``2 (1 - Phi(k))`` (k = 5 gives 5.7e-7, the thesis' "less than
  0.6e-4 %").
* ``sided="upper"`` (4.2.3, bearings, where the residual is a mean of absolute values and only
  an increase means a fault): an alarm when ``r - mean > k * std``; probability ``1 - Phi(k)``.
  Note that the thesis quotes 0.01 % for k = 4, which is the two-sided figure (6.3e-5); the
  one-sided probability of k = 4 is 3.2e-5.

The comparison of the empirical CDF with the fitted normal CDF (Figs. 4.4, 4.12, 4.17, 4.19) is
available as data (:meth:`GaussianThreshold.cdf_comparison`) and as a plot
(:meth:`CDFComparison.plot`, matplotlib imported only when called).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats

from .._validation import as_float_array, check_choice, check_positive

__all__ = ["GaussianThreshold", "CDFComparison", "SIDES"]

SIDES = ("two", "upper")


def _clean(name: str, x, min_samples: int = 2) -> np.ndarray:
    arr = as_float_array(name, x).ravel()
    arr = arr[np.isfinite(arr)]  # warm-up NaNs of the filters are not data
    if arr.size < min_samples:
        raise ValueError(
            f"{name} has {arr.size} finite samples; at least {min_samples} are needed to fit "
            "a Gaussian"
        )
    return arr


@dataclass(frozen=True)
class CDFComparison:
    """Empirical CDF of fault-free residual values against the fitted normal CDF.

    Attributes
    ----------
    x : ndarray
        Residual values (sorted, possibly thinned to ``n_points``).
    empirical : ndarray
        Empirical CDF at ``x``.
    gaussian : ndarray
        Normal CDF with the fitted mean and standard deviation at ``x``.
    ks_statistic : float
        Kolmogorov-Smirnov distance sup |empirical - gaussian| over all samples.
    mean, std : float
        The fitted parameters.

    Examples
    --------
    >>> import numpy as np
    >>> from orthodiff.detection import GaussianThreshold
    >>> x = np.random.default_rng(0).normal(size=5000)
    >>> cmp = GaussianThreshold.fit(x, k=4).cdf_comparison(x, n_points=50)
    >>> cmp.x.size, bool(cmp.ks_statistic < 0.03)
    (50, True)
    """

    x: np.ndarray
    empirical: np.ndarray
    gaussian: np.ndarray
    ks_statistic: float
    mean: float
    std: float

    def plot(self, ax=None, *, label: str = "residual"):
        """Draw both CDFs (matplotlib is imported here, lazily).

        Parameters
        ----------
        ax : matplotlib Axes, optional
            Where to draw (default a new figure).
        label : str
            Name of the data in the legend.

        Returns
        -------
        matplotlib Axes

        Examples
        --------
        >>> import numpy as np, matplotlib
        >>> matplotlib.use("Agg")
        >>> from orthodiff.detection import GaussianThreshold
        >>> x = np.random.default_rng(0).normal(size=500)
        >>> ax = GaussianThreshold.fit(x, k=4).cdf_comparison(x).plot()
        >>> len(ax.lines)
        2
        """
        try:
            import matplotlib.pyplot as plt
        except ImportError as exc:  # pragma: no cover - depends on the installation
            raise ImportError(
                "plotting needs matplotlib; install it (pip install matplotlib)"
            ) from exc
        if ax is None:
            _, ax = plt.subplots()
        ax.plot(self.x, self.empirical, label=f"empirical CDF ({label})")
        ax.plot(
            self.x, self.gaussian, "--",
            label=f"normal fit (mean {self.mean:.3g}, std {self.std:.3g})",
        )
        ax.set_xlabel("residual")
        ax.set_ylabel("CDF")
        ax.legend()
        return ax


@dataclass(frozen=True)
class GaussianThreshold:
    """A threshold ``mean +- k * std`` fitted to fault-free data.

    Use :meth:`fit`.  Attributes are the realised values.

    Attributes
    ----------
    mean, std : float
        Gaussian fit (sample mean and standard deviation, ddof=1) of the fault-free residual.
    k : float
        Multiple of ``std`` (the thesis' zeta_max or kappa_r).
    sided : {"two", "upper"}
        Alarm on ``|r - mean| > k std`` or on ``r - mean > k std``.
    n_samples : int
        Number of finite fault-free samples used.

    Examples
    --------
    >>> import numpy as np
    >>> from orthodiff.detection import GaussianThreshold
    >>> r = np.random.default_rng(0).normal(size=100_000)
    >>> th = GaussianThreshold.fit(r, k=5)
    >>> round(th.false_alarm, 9), round(th.upper, 1)
    (5.73e-07, 5.0)
    """

    mean: float
    std: float
    k: float
    sided: str = "two"
    n_samples: int = 0

    def __post_init__(self):
        if self.sided not in SIDES:
            raise ValueError(f"sided={self.sided!r} must be one of {SIDES}")
        object.__setattr__(self, "std", check_positive("std", self.std))
        object.__setattr__(self, "k", check_positive("k", self.k))
        object.__setattr__(self, "mean", float(self.mean))
        object.__setattr__(self, "n_samples", int(self.n_samples))

    # ------------------------------------------------------------------ design
    @classmethod
    def fit(
        cls,
        fault_free,
        *,
        k: float | None = None,
        false_alarm: float | None = None,
        sided: str = "two",
        min_samples: int = 100,
    ) -> GaussianThreshold:
        """Fit mean and std to ``fault_free`` (NaNs dropped) and place the threshold.

        Parameters
        ----------
        fault_free : array_like
            Fault-free residual values (NaNs, e.g. filter warm-up, are ignored).
        k : float, optional
            Multiple of the standard deviation.
        false_alarm : float, optional
            Probability per sample of exceeding the threshold under the Gaussian model
            (give exactly one of ``k`` and ``false_alarm``).
        sided : {"two", "upper"}
            Alarm on ``|r - mean| > k std`` or on ``r - mean > k std``.
        min_samples : int
            Fewest finite samples accepted.

        Returns
        -------
        GaussianThreshold

        Examples
        --------
        >>> import numpy as np
        >>> from orthodiff.detection import GaussianThreshold
        >>> r = np.r_[np.nan, np.random.default_rng(1).normal(3.0, 0.5, 10_000)]
        >>> th = GaussianThreshold.fit(r, false_alarm=1e-3, sided="upper")
        >>> th.n_samples, round(th.k, 3), round(th.mean, 1)
        (10000, 3.09, 3.0)
        """
        check_choice("sided", sided, SIDES)
        if (k is None) == (false_alarm is None):
            raise ValueError(f"give exactly one of k={k!r} or false_alarm={false_alarm!r}")
        if false_alarm is not None:
            k = cls.k_for(false_alarm, sided)
        x = _clean("fault_free", fault_free, min_samples)
        std = float(np.std(x, ddof=1))
        if not std > 0:
            raise ValueError("fault_free is constant (std = 0); a Gaussian cannot be fitted")
        return cls(mean=float(np.mean(x)), std=std, k=float(k), sided=sided, n_samples=x.size)

    @staticmethod
    def k_for(false_alarm: float, sided: str = "two") -> float:
        """Multiple of std giving the per-sample false-alarm probability under a Gaussian.

        Parameters
        ----------
        false_alarm : float
            Probability in (0, 1).
        sided : {"two", "upper"}
            Two-sided or upper tail.

        Returns
        -------
        float

        Examples
        --------
        >>> from orthodiff.detection import GaussianThreshold
        >>> k_for = GaussianThreshold.k_for
        >>> round(k_for(0.0027), 2), round(k_for(0.0027, "upper"), 2)
        (3.0, 2.78)
        """
        p = check_positive("false_alarm", false_alarm)
        if p >= 1:
            raise ValueError(f"false_alarm={false_alarm!r} must be a probability in (0, 1)")
        check_choice("sided", sided, SIDES)
        return float(stats.norm.isf(p / 2 if sided == "two" else p))

    # ------------------------------------------------------------------ use
    @property
    def false_alarm(self) -> float:
        """Designed per-sample false-alarm probability under the Gaussian model."""
        tail = float(stats.norm.sf(self.k))
        return 2 * tail if self.sided == "two" else tail

    @property
    def upper(self) -> float:
        """``mean + k std``."""
        return self.mean + self.k * self.std

    @property
    def lower(self) -> float:
        """``mean - k std`` (only used when ``sided="two"``)."""
        return self.mean - self.k * self.std

    @property
    def level(self) -> float:
        """``k std``: the allowed excursion from the mean."""
        return self.k * self.std

    def exceeds(self, r) -> np.ndarray:
        """Boolean alarms for the residual values ``r`` (NaN never alarms).

        Parameters
        ----------
        r : array_like
            Residual values.

        Returns
        -------
        ndarray of bool
            Same shape as ``r``.

        Examples
        --------
        >>> from orthodiff.detection import GaussianThreshold
        >>> th = GaussianThreshold(mean=0.0, std=1.0, k=3.0)
        >>> th.exceeds([0.0, -3.5, float("nan"), 4.0]).tolist()
        [False, True, False, True]
        """
        r = as_float_array("r", r)
        with np.errstate(invalid="ignore"):
            if self.sided == "two":
                return np.abs(r - self.mean) > self.level
            return (r - self.mean) > self.level

    def false_alarm_rate(self, fault_free) -> float:
        """Fraction of the finite samples of ``fault_free`` that raise an alarm.

        Parameters
        ----------
        fault_free : array_like
            Fault-free residual values (NaNs ignored).

        Returns
        -------
        float

        Examples
        --------
        >>> from orthodiff.detection import GaussianThreshold
        >>> GaussianThreshold(mean=0.0, std=1.0, k=3.0).false_alarm_rate([0, 1, 5, -4])
        0.5
        """
        x = _clean("fault_free", fault_free, 1)
        return float(np.mean(self.exceeds(x)))

    def first_alarm(self, r) -> int | None:
        """Index of the first alarm along a 1-D residual, or None.

        Parameters
        ----------
        r : array_like
            Residual values (flattened).

        Returns
        -------
        int or None

        Examples
        --------
        >>> from orthodiff.detection import GaussianThreshold
        >>> th = GaussianThreshold(mean=0.0, std=1.0, k=3.0, sided="upper")
        >>> th.first_alarm([0.0, -5.0, 3.5, 9.0]), th.first_alarm([0.0])
        (2, None)
        """
        a = self.exceeds(np.ravel(r))
        idx = np.flatnonzero(a)
        return int(idx[0]) if idx.size else None

    def cdf_comparison(self, fault_free, n_points: int = 400) -> CDFComparison:
        """Empirical vs fitted CDF of ``fault_free`` (Figs. 4.4, 4.12) as arrays.

        Parameters
        ----------
        fault_free : array_like
            Fault-free residual values (NaNs ignored).
        n_points : int
            Largest number of points kept (the KS statistic uses all samples).

        Returns
        -------
        CDFComparison

        Examples
        --------
        >>> import numpy as np
        >>> from orthodiff.detection import GaussianThreshold
        >>> u = np.random.default_rng(2).uniform(-1, 1, 20_000)
        >>> bool(GaussianThreshold.fit(u, k=4).cdf_comparison(u).ks_statistic > 0.04)
        True
        """
        x = np.sort(_clean("fault_free", fault_free, 2))
        n = x.size
        emp = np.arange(1, n + 1) / n
        gau = stats.norm.cdf(x, loc=self.mean, scale=self.std)
        ks = float(max(np.max(emp - gau), np.max(gau - (emp - 1.0 / n))))
        if n > n_points:
            idx = np.unique(np.linspace(0, n - 1, n_points).round().astype(int))
            x, emp, gau = x[idx], emp[idx], gau[idx]
        return CDFComparison(x=x, empirical=emp, gaussian=gau, ks_statistic=ks,
                             mean=self.mean, std=self.std)

    def to_dict(self) -> dict:
        """JSON-ready description (``"type": "gaussian-threshold"``, with the designed
        false-alarm probability for information).

        Examples
        --------
        >>> from orthodiff.detection import GaussianThreshold
        >>> GaussianThreshold(mean=0.0, std=2.0, k=4.0, sided="upper").to_dict()["std"]
        2.0
        """
        return {"type": "gaussian-threshold", "mean": self.mean, "std": self.std, "k": self.k,
                "sided": self.sided, "n_samples": self.n_samples,
                "false_alarm": self.false_alarm}

    @classmethod
    def from_dict(cls, d: dict) -> GaussianThreshold:
        """Rebuild from :meth:`to_dict`.

        Parameters
        ----------
        d : dict
            With ``"type": "gaussian-threshold"``.

        Returns
        -------
        GaussianThreshold

        Examples
        --------
        >>> from orthodiff.detection import GaussianThreshold
        >>> th = GaussianThreshold(mean=1.0, std=2.0, k=4.0, sided="upper", n_samples=9)
        >>> GaussianThreshold.from_dict(th.to_dict()) == th
        True
        """
        if not isinstance(d, dict) or d.get("type") != "gaussian-threshold":
            raise ValueError(f"d must be a dict with type='gaussian-threshold', got {d!r:.80}")
        return cls(mean=d["mean"], std=d["std"], k=d["k"], sided=d.get("sided", "two"),
                   n_samples=d.get("n_samples", 0))

    def __repr__(self) -> str:
        return (f"GaussianThreshold(mean={self.mean:.6g}, std={self.std:.6g}, k={self.k:.6g}, "
                f"sided={self.sided!r}, false_alarm={self.false_alarm:.3g}, "
                f"n_samples={self.n_samples})")
