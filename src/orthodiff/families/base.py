"""What the three families share: the reproducing-kernel construction of section 2.2-2.3.

A differentiator is the weighted reproducing kernel ``g(u) = w(u) * sum_m c_m p_m(u)`` with
``c_m = p_m(theta) / ||p_m||^2`` (thesis (2.21), (2.28)), expressed in the *lag* variable
``t >= 0`` (age of a sample) through the affine map ``u = u0 + du_dt * t`` of Table 2.2.
In lag form the estimate is a convolution::

    y_hat^(n)(t_now - delay) = integral g_lag^(n)(t) y(t_now - t) dt,

where ``g_lag(t) = |du_dt| g(u(t))`` integrates to one.  Every family provides the closed form of
``d^l/du^l [w p_m]`` (DLMF 18.9.16, 18.9.24, 18.9.25), so derivatives of any order are exact.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from typing import TYPE_CHECKING, ClassVar

import numpy as np

from .._format import (
    FORMAT_VERSION,
    LIMITS,
    check_realised,
    check_type,
    dumps,
    get_int,
    jsonable,
    loads,
    lookup,
    registered_types,
    require,
    short_repr,
)
from .._validation import (
    ORDER_NOT_GIVEN,
    WindowRoundingWarning,
    as_float_array,
    check_int,
    check_order,
    check_positive,
    check_real,
    order_or_default,
    warn,
)

if TYPE_CHECKING:  # pragma: no cover
    from ..discrete.fir import FIRFilter

THETA_MODES = ("min-delay", "delay-free")


class Differentiator(ABC):
    """Common behaviour of :class:`Jacobi`, :class:`Laguerre` and :class:`Hermite`.

    The abstract base of the three families: it is not instantiated itself.  Subclasses are
    frozen dataclasses holding the parameters of a continuous differentiator (section 2.2);
    this class turns the family's closed forms (norms, polynomials, weight derivatives, lag
    map) into the kernel, its spectra, the delay, the degree of exactness, serialisation and
    the discrete realisations.  Use ``isinstance(d, Differentiator)`` to accept any family and
    :meth:`from_dict` to load a design of any family.

    Attributes
    ----------
    family : str
        ``"jacobi"``, ``"laguerre"`` or ``"hermite"`` (class attribute, also the ``"type"`` of
        :meth:`to_dict`).
    N : int
        Polynomial degree of the projection (N = 0: minimal differentiator).
    T : float
        Time scale in seconds (the window length for Jacobi).
    theta : float
        The realised evaluation point (a mode string given to the constructor is resolved to
        its float value).
    theta_mode : str
        How ``theta`` was requested: ``"min-delay"``, ``"delay-free"`` or ``"custom"`` (a
        float was given).

    Examples
    --------
    >>> import orthodiff as od
    >>> d = od.Laguerre(alpha=1, N=0, T=1.0)
    >>> isinstance(d, od.Differentiator), d.family, d.theta, d.theta_mode
    (True, 'laguerre', 2.0, 'min-delay')
    """

    family: ClassVar[str]
    N: int
    T: float
    theta: float
    theta_mode: str

    # ------------------------------------------------------------------ family hooks
    @abstractmethod
    def _norm2_log(self, m: np.ndarray) -> np.ndarray:
        """log of the squared norm ||p_m||^2 (Table 2.1)."""

    @abstractmethod
    def _poly(self, m: int, x):
        """p_m(x)."""

    @abstractmethod
    def _zeros(self, k: int) -> np.ndarray:
        """Zeros of p_k, ascending."""

    @abstractmethod
    def _wd(self, u: np.ndarray, m: int, l: int) -> np.ndarray:
        """d^l/du^l [w(u) p_m(u)] (zero outside the orthogonality interval)."""

    @abstractmethod
    def _u_of_lag(self, t: np.ndarray) -> np.ndarray:
        """Orthogonality variable u of the lag t."""

    @property
    @abstractmethod
    def _du_dt(self) -> float:
        """The constant du/dt of the affine lag map."""

    @abstractmethod
    def _delay_of_theta(self, theta: float) -> float:
        """Table 2.3."""

    @abstractmethod
    def _delay_free_theta(self) -> float:
        """The evaluation point with zero delay."""

    @abstractmethod
    def _pick_min_delay(self, zeros: np.ndarray) -> float:
        """The zero of p_{N+1} with the smallest delay."""

    @abstractmethod
    def _check_order_rule(self, n: int) -> None:
        """Raise ValueError if derivative order n is not admissible for the parameters."""

    @property
    @abstractmethod
    def support(self) -> tuple[float, float]:
        """Lag interval ``(start, end)`` in seconds outside which the kernel is zero (may be
        infinite): ``(0, T)`` for Jacobi, ``(0, inf)`` for Laguerre, ``(-inf, inf)`` for
        Hermite.

        Examples
        --------
        >>> import orthodiff as od
        >>> od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).support
        (0.0, 0.01)
        """

    @property
    @abstractmethod
    def cutoff(self) -> float:
        """Cutoff frequency in rad/s, per the family's definition of section 3.1.

        Jacobi (3.6) and Laguerre (3.2b): where the stop-band asymptote ``q / (w T)^mu``
        meets 0 dB; Hermite: the -3 dB frequency.  Proportional to ``1 / T``.  A ValueError
        if the asymptote vanishes (no cutoff).

        Examples
        --------
        >>> import orthodiff as od
        >>> od.Laguerre(alpha=1, N=0, T=1.0).cutoff  # q = L_0 = 1, so 1 / T
        1.0
        >>> round(od.Jacobi.from_cutoff(500.0, alpha=3, beta=3, N=1).cutoff, 9)
        500.0
        """

    @abstractmethod
    def _frequency_response0(self, w: np.ndarray) -> np.ndarray:
        """Continuous-time Fourier transform G(w) of the kernel (n = 0)."""

    @abstractmethod
    def _moment_ratio(self, w: np.ndarray) -> np.ndarray:
        """``F{t g}(w) / G(w)`` in seconds: its real part is the group delay and
        ``w Im(...)`` the logarithmic slope ``d ln|G| / d ln w`` (closed forms)."""

    @abstractmethod
    def _step_response(self, t: np.ndarray) -> np.ndarray:
        """``int_0^t g`` at finite times t (closed form of the family)."""

    @abstractmethod
    def _primitive2(self, t: np.ndarray) -> np.ndarray:
        """``int_0^t int_0^s g(r) dr ds`` at finite times t >= 0 (closed form of the family)."""

    @property
    @abstractmethod
    def stopband_exponent(self) -> float:
        """mu of the stop-band decay ``|G(w)| ~ q / (w T)^mu`` (``inf`` for a Gaussian).

        Examples
        --------
        >>> import orthodiff as od
        >>> od.Laguerre(alpha=3, N=1, T=1.0).stopband_exponent
        4.0
        """

    @abstractmethod
    def asymptote_coefficient(self) -> float:
        """q of the stop-band asymptote ``|G(w)| ~ q / (w T)^mu`` (ValueError if none).

        Returns
        -------
        float
            The dimensionless coefficient q (``w`` in rad/s, ``T`` in seconds).

        Raises
        ------
        ValueError
            For Hermite, whose stop band is Gaussian.

        Examples
        --------
        >>> import orthodiff as od
        >>> od.Laguerre(alpha=2, N=0, T=1.0).asymptote_coefficient()
        1.0
        """

    @abstractmethod
    def _fir_window(self, ts: float, order: int, tol: float) -> tuple[Differentiator, int]:
        """:meth:`fir_window` for validated arguments."""

    @abstractmethod
    def params(self) -> dict:
        """The constructor arguments of this design, ``theta`` as requested.

        ``theta`` is the mode string (``"min-delay"``, ``"delay-free"``) if one was given,
        else the float; ``type(d)(**d.params()) == d``.

        Examples
        --------
        >>> import orthodiff as od
        >>> od.Laguerre(alpha=3, N=1, T=1e-3).params()
        {'alpha': 3.0, 'N': 1, 'T': 0.001, 'theta': 'min-delay'}
        """

    # ------------------------------------------------------------------ the sampled window
    def fir_window(
        self, ts: float, order: int = ORDER_NOT_GIVEN, tol: float = 1e-4
    ) -> tuple[Differentiator, int]:
        """The design an FIR filter of sampling period ``ts`` realises, and its number of cells.

        Parameters
        ----------
        ts : float
            Sampling period in seconds.
        order : int
            Derivative order (the truncation of infinite kernels depends on it).
            Always pass it: omitting it is deprecated (it falls back to 0, the smoother,
            with a ``DeprecationWarning``).
        tol : float
            Mass of ``|g^(order)|`` left out at each truncated end (3.9); unused for Jacobi.

        Returns
        -------
        realised : Differentiator
            The design whose kernel is negligible outside the lags ``[0, cells * ts]``: Jacobi
            with its window rounded to whole samples, Hermite shifted so that the window starts
            at lag 0, Laguerre unchanged.
        cells : int
            Number of sampling cells the window covers.

        Raises
        ------
        ValueError
            If ``ts`` is not positive, ``order`` is not admissible, ``tol`` is not in
            ``(0, 0.5)``, a Jacobi window is shorter than half a sample, or a Hermite ``mu``
            is too small for the truncated kernel to start at lag >= 0.

        Warns
        -----
        WindowRoundingWarning
            If a Jacobi ``T`` is not a whole number of samples (it is rounded).

        Examples
        --------
        >>> import orthodiff as od
        >>> d, cells = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).fir_window(1e-3, order=0)
        >>> cells, d.T
        (10, 0.01)
        """
        order = order_or_default(order, "fir_window")
        ts = check_positive("ts", ts)
        order = check_order(order)
        self._check_order_rule(order)
        tol = check_positive("tol", tol)
        if tol >= 0.5:
            raise ValueError(f"tol={tol!r} must be < 0.5")
        return self._fir_window(ts, order, tol)


    # ------------------------------------------------------------------ shared setup
    def _setup_theta(self) -> None:
        """Resolve ``theta`` (spec) into the realised float; called from ``__post_init__``."""
        spec = self.theta
        N = self.N
        if isinstance(spec, str):
            if spec not in THETA_MODES:
                raise ValueError(f"theta={spec!r} must be a float or one of {THETA_MODES}")
            mode = spec
        else:
            mode = "custom"
            spec = check_real("theta", spec)
        if N == 0:
            # Corollary 2.3: R_0 does not depend on theta; the delay is that of the zero of p_1.
            z1 = float(self._zeros(1)[0])
            if mode == "delay-free":
                raise ValueError(
                    "theta='delay-free' is impossible for N=0: a minimal differentiator is "
                    "always delayed (Corollary 2.3); use N >= 1 or theta='min-delay'"
                )
            if mode == "custom" and not math.isclose(spec, z1, rel_tol=1e-9, abs_tol=1e-12):
                raise ValueError(
                    f"theta={spec!r} has no effect for N=0: the evaluation point is the zero of "
                    f"p_1, {z1!r} (Corollary 2.3); use theta='min-delay'"
                )
            value = z1
            mode = "min-delay"
        elif mode == "min-delay":
            value = float(self._pick_min_delay(self._zeros(N + 1)))
        elif mode == "delay-free":
            value = float(self._delay_free_theta())
        else:
            value = spec
        object.__setattr__(self, "theta", value)
        object.__setattr__(self, "theta_mode", mode)
        m = np.arange(N + 1)
        pm = np.array([self._poly(int(k), value) for k in m], dtype=float)
        coeffs = pm * np.exp(-self._norm2_log(m))
        if not np.all(np.isfinite(coeffs)):
            raise ValueError(
                f"theta={value!r} gives non-finite kernel coefficients for N={N}; "
                "choose an evaluation point nearer the orthogonality interval"
            )
        object.__setattr__(self, "_coeffs", coeffs)

    # ------------------------------------------------------------------ public API
    @property
    def delay(self) -> float:
        """Estimation delay in seconds: the lag at which the estimate applies.

        The estimate at time ``t_now`` is that of the derivative at ``t_now - delay``
        (Corollary 2.3, Table 2.3): ``(1 - theta) T / 2`` for Jacobi, ``theta T`` for Laguerre,
        ``mu - theta T`` for Hermite.  Zero for ``theta="delay-free"``.

        Examples
        --------
        >>> import orthodiff as od
        >>> od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).delay  # symmetric kernel: T / 2
        0.005
        >>> od.Laguerre(alpha=1, N=0, T=1.0).delay  # the zero of L_1^(1) is alpha + 1
        2.0
        """
        return float(self._delay_of_theta(self.theta))

    @property
    def theta_is_zero(self) -> bool:
        """True if theta is a zero of ``p_{N+1}`` (or N = 0): the degree of exactness is raised
        by one (section 2.3.1).

        Examples
        --------
        >>> import orthodiff as od
        >>> od.Jacobi(alpha=2, beta=2, N=1, T=1.0).theta_is_zero  # min-delay: a zero of P_2
        True
        >>> od.Jacobi(alpha=2, beta=2, N=1, T=1.0, theta="delay-free").theta_is_zero
        False
        """
        if self.N == 0:
            return True
        z = self._zeros(self.N + 1)
        scale = max(1.0, float(np.max(np.abs(z))))
        return bool(np.min(np.abs(z - self.theta)) <= 1e-10 * scale)

    def check_order(self, order) -> int:
        """``order`` as an int if this design can estimate that derivative, else ValueError.

        The rule of the family: Jacobi needs ``alpha, beta > order - 1``, Laguerre
        ``alpha > order - 1`` (the kernel's n-th derivative must be integrable); Hermite
        takes any order.

        Parameters
        ----------
        order : int
            Derivative order (>= 0).

        Returns
        -------
        int
            The validated order.

        Examples
        --------
        >>> import orthodiff as od
        >>> od.Jacobi(alpha=2, beta=2, N=0, T=1.0).check_order(2)
        2
        >>> od.Jacobi(alpha=1, beta=2, N=0, T=1.0).check_order(3)
        Traceback (most recent call last):
        ...
        ValueError: alpha=1.0, beta=2.0: a Jacobi differentiator of order n=3 needs ...
        """
        order = check_order(order)
        self._check_order_rule(order)
        return order

    def degree_of_exactness(self, n: int = 0) -> int:
        """Polynomial degree up to which the n-th derivative is exact up to ``delay``.

        Corollary 2.2 plus section 2.3.1: ``n + N + 1`` if ``N = 0`` or theta is a zero of
        ``p_{N+1}`` (:attr:`theta_is_zero`), else ``n + N``.  For every polynomial ``y`` of at
        most that degree the estimate equals ``y^(n)(t_now - delay)`` exactly.

        Parameters
        ----------
        n : int
            Derivative order (>= 0).

        Returns
        -------
        int
            The degree of exactness.

        Raises
        ------
        ValueError
            If ``n`` is negative or not admissible for the family's parameters (Jacobi:
            alpha, beta > n - 1; Laguerre: alpha > n - 1).

        Examples
        --------
        >>> import orthodiff as od
        >>> od.Jacobi(alpha=3, beta=3, N=1, T=1e-2).degree_of_exactness(1)
        3
        >>> od.Jacobi(alpha=3, beta=3, N=1, T=1e-2, theta="delay-free").degree_of_exactness(1)
        2
        """
        n = check_order(n)
        self._check_order_rule(n)
        return n + self.N + (1 if self.theta_is_zero else 0)

    def kernel(self, t) -> np.ndarray:
        """The kernel ``g(t)`` at the lags ``t`` (seconds), integrating to one.

        The impulse response of the smoothing (order 0) estimator: the estimate is
        ``int g(t) y(t_now - t) dt`` (section 2.2, lag form).  Same as
        ``kernel_derivative(t, 0)``.

        Parameters
        ----------
        t : array_like of float
            Lags in seconds (age of the sample; 0 is the newest).  Outside :attr:`support`
            the kernel is zero.

        Returns
        -------
        numpy.ndarray
            ``g(t)`` in 1/s, the shape of ``t``.

        Examples
        --------
        >>> import orthodiff as od
        >>> d = od.Laguerre(alpha=0, N=0, T=1.0)  # g(t) = exp(-t)
        >>> [round(float(v), 6) for v in d.kernel([0.0, 1.0])]
        [1.0, 0.367879]
        """
        return self.kernel_derivative(t, 0)

    def kernel_derivative(self, t, n: int = 0) -> np.ndarray:
        """``d^n g / dt^n`` at the lags ``t``: the impulse response of the n-th derivative
        estimator.

        The estimate of ``y^(n)(t_now - delay)`` is ``int g^(n)(t) y(t_now - t) dt``
        (closed forms DLMF 18.9.16, 18.9.24, 18.9.25, no finite differences).

        Parameters
        ----------
        t : array_like of float
            Lags in seconds.
        n : int
            Derivative order (>= 0; see :meth:`degree_of_exactness` for the family's rule).

        Returns
        -------
        numpy.ndarray
            ``g^(n)(t)`` in 1/s^(n+1), the shape of ``t`` (``inf`` where the kernel has an
            integrable singularity at a window end).

        Raises
        ------
        ValueError
            If ``n`` is not admissible for the family's parameters.

        Examples
        --------
        Exactness on a cubic (degree of exactness 3): the estimate of ``d/ds s^3`` at
        ``s = -delay`` is ``3 delay^2``.

        >>> from scipy.integrate import quad
        >>> import orthodiff as od
        >>> d = od.Jacobi(alpha=2, beta=2, N=1, T=1.0)
        >>> est = quad(lambda t: d.kernel_derivative(t, 1) * (-t) ** 3, 0.0, d.T)[0]
        >>> round(est, 9), round(3 * d.delay**2, 9)
        (0.290196148, 0.290196148)
        """
        n = check_order(n)
        self._check_order_rule(n)
        t = as_float_array("t", t)
        u = self._u_of_lag(t)
        a = self._du_dt
        acc = np.zeros(np.shape(u), dtype=float)
        with np.errstate(invalid="ignore", over="ignore"):
            for m, c in enumerate(self._coeffs):
                if c != 0.0:
                    acc = acc + c * self._wd(u, m, n)
        bad = np.isnan(acc)
        if np.any(bad):  # inf - inf of the terms at a singular window end: the sum's limit
            acc = np.where(bad, self._singular_limit(u, n), acc)
        return abs(a) * a**n * acc

    def _singular_limit(self, u, n: int) -> np.ndarray:
        """The limit of ``sum_m c_m w_d(u, m, n)`` where its terms are infinite of mixed signs
        (NaN elsewhere): families with singular window ends override it."""
        return np.full(np.shape(u), np.nan)

    def frequency_response(self, w, n: int = 0) -> np.ndarray:
        """Fourier transform of ``g^(n)``: ``(i w)^n G(w)`` with ``G(w) = int g(t) e^{-iwt} dt``.

        Closed forms for Laguerre and Hermite (section 3.1); for Jacobi the transform of
        :mod:`orthodiff.families.jacobi_fourier`, accurate in relative terms also deep in the
        stop band.  ``G(0) = 1``.

        Parameters
        ----------
        w : array_like of float
            Angular frequencies in rad/s (finite; any sign).
        n : int
            Derivative order (>= 0).

        Returns
        -------
        numpy.ndarray of complex
            The response, the shape of ``w``.

        Raises
        ------
        ValueError
            If ``w`` is not finite or ``n`` is not admissible.

        Examples
        --------
        >>> import orthodiff as od
        >>> d = od.Laguerre(alpha=1, N=0, T=1.0)  # G(w) = 1 / (1 + i w)^2
        >>> complex(d.frequency_response([0.0])[0])
        (1+0j)
        >>> z = complex(d.frequency_response([1.0], n=1)[0])  # i / (1 + i)^2 = 1/2
        >>> round(z.real, 12), round(z.imag, 12)
        (0.5, 0.0)
        """
        n = check_order(n)
        self._check_order_rule(n)
        w = _finite_freqs(w)
        g = self._frequency_response0(w)
        return (1j * w) ** n * g

    def amplitude(self, w, n: int = 0, db: bool = False) -> np.ndarray:
        """Amplitude ``|(i w)^n G(w)|`` of :meth:`frequency_response`, optionally in dB.

        Parameters
        ----------
        w : array_like of float
            Angular frequencies in rad/s.
        n : int
            Derivative order (>= 0).
        db : bool
            Return ``20 log10`` of the amplitude (``-inf`` at a zero).

        Returns
        -------
        numpy.ndarray
            The amplitude, the shape of ``w``.

        Examples
        --------
        >>> import orthodiff as od
        >>> d = od.Laguerre(alpha=1, N=0, T=1.0)  # |G(w)| = 1 / (1 + w^2)
        >>> round(float(d.amplitude([1.0])[0]), 12)
        0.5
        >>> round(float(d.amplitude([1.0], db=True)[0]), 4)
        -6.0206
        """
        a = np.abs(self.frequency_response(w, n))
        if db:
            with np.errstate(divide="ignore"):
                return 20 * np.log10(a)
        return a

    def phase(self, w, n: int = 0, unwrap: bool = True) -> np.ndarray:
        """Phase of ``(i w)^n G(w)`` in radians, unwrapped along the last axis by default.

        Sample ``w`` densely enough for the unwrapping: steps well below ``pi / group delay``.

        Parameters
        ----------
        w : array_like of float
            Angular frequencies in rad/s.
        n : int
            Derivative order (>= 0); adds ``n pi / 2`` for ``w > 0``.
        unwrap : bool
            Unwrap the phase along the last axis of ``w`` (:func:`numpy.unwrap`).

        Returns
        -------
        numpy.ndarray
            Phase in radians, the shape of ``w``.

        Examples
        --------
        >>> import numpy as np, orthodiff as od
        >>> d = od.Jacobi(alpha=2, beta=2, N=0, T=1.0)
        >>> float(np.round(d.phase([0.0, 0.1])[1], 6))  # -w T / 2 for a symmetric kernel
        -0.05
        """
        ph = np.angle(self.frequency_response(w, n))
        return np.unwrap(ph) if unwrap and ph.ndim else ph

    def group_delay(self, w) -> np.ndarray:
        """Group delay ``-d arg G / d w`` in seconds at ``w``; the factor ``(i w)^n`` of a
        derivative adds none.

        Computed in closed form as ``Re(F{t g}(w) / G(w))``, so ``group_delay(0)`` is the
        first moment of the kernel, equal to :attr:`delay` whenever the degree of exactness
        is at least one.

        Parameters
        ----------
        w : array_like of float
            Angular frequencies in rad/s.

        Returns
        -------
        numpy.ndarray
            Group delay in seconds, the shape of ``w`` (NaN or inf at a zero of ``G``).

        Examples
        --------
        >>> import orthodiff as od
        >>> d = od.Laguerre(alpha=3, N=1, T=1e-3)
        >>> bool(abs(d.group_delay([0.0])[0] - d.delay) < 1e-15)
        True
        """
        w = _finite_freqs(w)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore", under="ignore"):
            return np.real(self._moment_ratio(w))

    def local_slope(self, w, n: int = 0) -> np.ndarray:
        """Slope of the amplitude spectrum of ``(i w)^n G`` in dB per decade at ``w``.

        ``20 (n + d ln|G| / d ln w)``, in closed form (no finite differences).  At high
        frequency it approaches :attr:`stopband_slope` ``+ 20 n`` for Laguerre and for Jacobi
        with ``alpha != beta`` (with ``alpha = beta`` the spectrum has zeros and the slope
        oscillates).

        Parameters
        ----------
        w : array_like of float
            Angular frequencies in rad/s.
        n : int
            Derivative order (>= 0).

        Returns
        -------
        numpy.ndarray
            Slope in dB/decade, the shape of ``w``.

        Examples
        --------
        >>> import orthodiff as od
        >>> round(float(od.Laguerre(alpha=3, N=0, T=1.0).local_slope([1e6])[0]), 3)
        -80.0
        """
        n = check_order(n)
        w = _finite_freqs(w)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore", under="ignore"):
            return 20.0 * (n + w * np.imag(self._moment_ratio(w)))

    @property
    def stopband_slope(self) -> float:
        """Asymptotic stop-band slope of ``|G|`` in dB per decade, ``-20 stopband_exponent``.

        ``-20 (1 + min(alpha, beta))`` for Jacobi (3.3), ``-20 (1 + alpha)`` for Laguerre
        (3.2), ``-inf`` for Hermite (Gaussian decay); see
        :func:`orthodiff.spectra.stopband_slope` for a derivative of order n.

        Examples
        --------
        >>> import orthodiff as od
        >>> od.Jacobi(alpha=3, beta=5, N=1, T=1.0).stopband_slope
        -80.0
        """
        return -20.0 * self.stopband_exponent

    def step_response(self, t) -> np.ndarray:
        """Step response ``h(t) = int_0^t g``: the output for a unit step at t = 0.

        Closed forms: Hermite (2.45), Laguerre (2.55), Jacobi the regularised incomplete beta
        function (thesis section 2.4.3, corrected: the sum runs over ``m >= 1`` and carries
        a factor ``1 / (2 m)``).  ``h = 0`` for ``t < 0``; for Jacobi ``h = 1`` for
        ``t >= T``.

        Parameters
        ----------
        t : array_like of float
            Times in seconds after the step (finite).

        Returns
        -------
        numpy.ndarray
            ``h(t)``, the shape of ``t``.

        Raises
        ------
        ValueError
            If ``t`` is not finite.

        Examples
        --------
        >>> import orthodiff as od
        >>> d = od.Jacobi(alpha=2, beta=2, N=0, T=1.0)
        >>> [float(v) for v in d.step_response([-1.0, 0.5, 2.0])]  # symmetric: 1/2 at T/2
        [0.0, 0.5, 1.0]
        """
        t = as_float_array("t", t)
        if not np.all(np.isfinite(t)):
            raise ValueError("t must contain finite times only (seconds)")
        return np.where(t < 0, 0.0, self._step_response(t))

    def kernel_primitive(self, t, k: int = 1) -> np.ndarray:
        """The ``k``-fold integral of the kernel from lag 0: ``G_1(t) = int_0^t g`` (the step
        response) and ``G_2(t) = int_0^t G_1``.

        Closed forms, no quadrature: Jacobi through the regularised incomplete beta function
        and DLMF 18.9.16 inverted (the primitive of ``w^(a,b) P_m^(a,b)`` is
        ``w^(a+1,b+1) P_{m-1}^(a+1,b+1) / (-2m)`` for ``m >= 1``, and
        ``int I_x(p,q) dx = x I_x(p,q) - p/(p+q) I_x(p+1,q)`` for ``m = 0``); Laguerre through
        the regularised lower incomplete gamma function and the analogous relation of DLMF
        18.9.24; Hermite through ``erfc``.  The kernel is taken as zero at negative lags (the
        causal part, as in :meth:`step_response`), so ``G_k(t) = 0`` for ``t < 0``; for
        Jacobi ``G_1 = 1`` and ``G_2(t) = G_2(T) + t - T`` beyond the window.  With
        :meth:`kernel_derivative` of orders ``n - 1`` and ``n - 2`` these are the primitives
        the exact quadrature of :meth:`estimate` on irregular time stamps needs.

        Parameters
        ----------
        t : array_like of float
            Lags in seconds (finite).
        k : {1, 2}
            How many times the kernel is integrated.

        Returns
        -------
        numpy.ndarray
            ``G_k(t)`` in s^(k-1), the shape of ``t``.

        Raises
        ------
        ValueError
            If ``t`` is not finite or ``k`` is not 1 or 2.

        Examples
        --------
        >>> import orthodiff as od
        >>> d = od.Laguerre(alpha=0, N=0, T=1.0)  # g = exp(-t): G_2(t) = t - 1 + exp(-t)
        >>> [round(float(v), 12) for v in d.kernel_primitive([0.0, 1.0], k=2)]
        [0.0, 0.367879441171]
        >>> j = od.Jacobi(alpha=2, beta=2, N=0, T=1.0)  # G_2(T) = T - delay (first moment)
        >>> round(float(j.kernel_primitive([1.0], k=2)[0]), 12)
        0.5
        """
        if isinstance(k, bool) or k not in (1, 2):
            raise ValueError(f"k={k!r} must be 1 (the step response) or 2 (its integral)")
        t = as_float_array("t", t)
        if not np.all(np.isfinite(t)):
            raise ValueError("t must contain finite lags only (seconds)")
        if k == 1:
            return np.where(t < 0, 0.0, self._step_response(t))
        return np.where(t < 0, 0.0, self._primitive2(np.maximum(t, 0.0)))

    def attenuation(self, w, n: int = 0, db: bool = False, reference=None):
        """Relative attenuation ``w^n |G(w)| / (w_r^n |G(w_r)|)`` (left side of (3.30c)).

        With ``w`` the Nyquist frequency ``pi / ts`` and the default reference (the cutoff)
        this is the aliasing measure of the automatic tuning (3.30c).

        Parameters
        ----------
        w : float or array_like of float
            Angular frequencies in rad/s (the sign is ignored).
        n : int
            Derivative order (>= 0).
        db : bool
            Return ``20 log10`` of the ratio.
        reference : float, optional
            Reference frequency ``w_r`` in rad/s (> 0); default :attr:`cutoff`.

        Returns
        -------
        float or numpy.ndarray
            The ratio (or dB), a scalar for a scalar ``w``.

        Raises
        ------
        ValueError
            If ``reference`` is not positive or the cutoff is undefined.

        Examples
        --------
        >>> import math, orthodiff as od
        >>> d = od.Jacobi.from_cutoff(500.0, alpha=3, beta=3, N=0)
        >>> float(d.attenuation(math.pi / 1e-3, db=True)) < -60
        True
        >>> lag = od.Laguerre(alpha=1, N=0, T=1.0)  # |G| = 1 / (1 + w^2): 2 / 101
        >>> round(float(lag.attenuation(10.0, reference=1.0)), 6)
        0.019802
        """
        n = check_order(n)
        wr = self.cutoff if reference is None else check_positive("reference", reference)
        w = _finite_freqs(w)
        num = np.abs(self.frequency_response(np.abs(w), n))
        den = float(np.abs(self.frequency_response([wr], n))[0])
        r = num / den
        if db:
            with np.errstate(divide="ignore"):
                r = 20.0 * np.log10(r)
        return r[()] if np.ndim(r) == 0 else r

    @property
    def cutoff_hz(self) -> float:
        """Cutoff frequency in Hz (:attr:`cutoff` ``/ 2 pi``).

        Examples
        --------
        >>> import math, orthodiff as od
        >>> round(od.Laguerre(alpha=1, N=0, T=1.0 / (2 * math.pi)).cutoff_hz, 12)
        1.0
        """
        return self.cutoff / (2 * math.pi)

    def with_params(self, **changes) -> Differentiator:
        """A new design of the same family with some constructor arguments changed.

        ``theta`` keeps its mode: a ``"min-delay"`` or ``"delay-free"`` design is re-resolved
        for the new parameters (a custom float theta stays that float).

        Parameters
        ----------
        **changes
            Constructor arguments to replace (e.g. ``T=...``, ``N=...``); see
            :meth:`params` for the names.

        Returns
        -------
        Differentiator
            The new design (the original is frozen and unchanged).

        Raises
        ------
        ValueError
            If a changed value breaks a rule of the family; an unknown name raises TypeError.

        Examples
        --------
        >>> import orthodiff as od
        >>> d = od.Jacobi(alpha=3, beta=3, N=1, T=1e-2)
        >>> d2 = d.with_params(T=2e-2)
        >>> d2.theta_mode, round(d2.delay / d.delay, 12)  # the delay scales with T
        ('min-delay', 2.0)
        """
        p = self.params()
        p.update(changes)
        return type(self)(**p)

    # ------------------------------------------------------------------ serialisation
    def to_dict(self) -> dict:
        """JSON-ready description of the design.

        ``params`` holds the constructor arguments (``theta`` as requested: a mode string such
        as ``"min-delay"``, or a float); ``realised`` holds, for information and as a
        consistency check on loading, the realised ``theta``, ``theta_mode``, ``delay`` (s) and
        ``cutoff`` (rad/s, ``None`` if undefined).

        Returns
        -------
        dict
            ``{"type", "format_version", "params", "realised"}``, JSON-serialisable.

        Examples
        --------
        >>> import orthodiff as od
        >>> od.Laguerre(alpha=3, N=1, T=6e-4).to_dict()["params"]
        {'alpha': 3.0, 'N': 1, 'T': 0.0006, 'theta': 'min-delay'}
        """
        try:
            cutoff = float(self.cutoff)
        except ValueError:
            cutoff = None
        return {
            "type": self.family,
            "format_version": FORMAT_VERSION,
            "params": {k: jsonable(v) for k, v in self.params().items()},
            "realised": {
                "theta": float(self.theta),
                "theta_mode": self.theta_mode,
                "delay": float(self.delay),
                "cutoff": cutoff,
            },
        }

    def to_json(self, **kwargs) -> str:
        """JSON text of :meth:`to_dict` (``kwargs`` go to :func:`json.dumps`, e.g.
        ``indent=2``); ``from_json`` reads it back exactly.

        Parameters
        ----------
        **kwargs
            Keyword arguments of :func:`json.dumps`.

        Returns
        -------
        str

        Examples
        --------
        >>> import orthodiff as od
        >>> d = od.Laguerre(alpha=3, N=1, T=6e-4)
        >>> od.Laguerre.from_json(d.to_json()) == d
        True
        """
        return dumps(self.to_dict(), **kwargs)

    @classmethod
    def from_dict(cls, d: dict, *, check: bool = True) -> Differentiator:
        """Inverse of :meth:`to_dict`.  Called on a family class, the ``"type"`` must name that
        family; on :class:`Differentiator`, any family.

        With ``check`` (default) the realised theta, delay and cutoff are compared with the
        stored ones (relative tolerance 1e-9) and an
        :class:`~orthodiff.export.ExportMismatchWarning` is issued if they differ.

        Parameters
        ----------
        d : dict
            A dict written by :meth:`to_dict`.
        check : bool
            Compare the realised values with the stored ones.

        Returns
        -------
        Differentiator
            A design of the family named by ``d["type"]``.

        Raises
        ------
        ValueError
            If ``d`` is not a differentiator dict (or not of this family), its format
            version is newer than this orthodiff writes, its ``params`` do not fit the
            family (``N`` at most ``orthodiff._format.LIMITS["N"]`` = 1000, checked before
            the design is built), or its ``realised`` entry is not a dict of numbers.

        Examples
        --------
        >>> import orthodiff as od
        >>> d = od.Jacobi(alpha=2, beta=3, N=1, T=1e-2)
        >>> od.Differentiator.from_dict(d.to_dict()) == d
        True
        """
        families = tuple(
            k for k in registered_types() if issubclass(lookup(k), Differentiator)
        )
        kind = check_type(d, families)
        target = lookup(kind)
        if not issubclass(target, cls):
            raise ValueError(f"type={kind!r} does not describe a {cls.__name__}")
        params = require(d, "params", kind)
        if not isinstance(params, dict):
            msg = f"params={short_repr(params)} must be a dict of constructor arguments"
            raise ValueError(msg)  # noqa: TRY004
        if "N" in params:  # bounded before the constructor allocates N + 1 coefficients
            get_int(params, "N", f"{kind} params", 0, LIMITS["N"])
        try:
            obj = target(**params)
        except TypeError as exc:  # unknown or missing keyword
            raise ValueError(
                f"params={short_repr(params)} do not fit {target.__name__}: {exc}"
            ) from None
        info = d.get("realised")
        if info is not None and not isinstance(info, dict):
            msg = f"realised={short_repr(info)} must be a dict (theta, delay, cutoff) or null"
            raise ValueError(msg)  # noqa: TRY004
        if check and info is not None:
            check_realised(obj, info)
        return obj

    @classmethod
    def from_json(cls, s: str) -> Differentiator:
        """Inverse of :meth:`to_json`: the design described by the JSON text ``s``.

        Called on a family class the ``"type"`` must name that family; on
        :class:`Differentiator`, any family (see :meth:`from_dict`, whose checks apply).

        Examples
        --------
        >>> import orthodiff as od
        >>> s = od.Jacobi(alpha=2, beta=3, N=1, T=1e-2).to_json()
        >>> od.Differentiator.from_json(s)
        Jacobi(alpha=2.0, beta=3.0, N=1, T=0.01, theta='min-delay')
        """
        return cls.from_dict(loads(s))

    # ------------------------------------------------------------------ discretisation
    def discretize(
        self,
        ts: float,
        order: int = ORDER_NOT_GIVEN,
        method: str = "midpoint",
        *,
        tol: float = 1e-4,
        normalize: str | None = "poly",
    ) -> FIRFilter:
        """FIR filter estimating the ``order``-th derivative from samples spaced ``ts``.

        Parameters
        ----------
        ts : float
            Sampling period in seconds.
        order : int
            Derivative order n (validity: Jacobi alpha, beta > n - 1; Laguerre alpha > n - 1).
            Always pass it: omitting it is deprecated (it falls back to 0, the smoother,
            with a ``DeprecationWarning``).
        method : {"midpoint", "trapezoidal", "zoh", "foh"}
            Quadrature rule of section 3.2.1.  ``midpoint`` samples the kernel at cell centres
            and reduces the delay by half a sample; ``trapezoidal`` samples cell edges;
            ``zoh`` integrates the kernel exactly over each cell (signal held constant around
            each sample, half-sample shift like midpoint); ``foh`` integrates the kernel
            exactly against the piecewise-linear interpolant of the samples (no shift).
        tol : float
            Truncation tolerance of the distribution function (3.9) for the infinite Laguerre
            and Hermite kernels (mass left out at each truncated end).  Unused for Jacobi.
        normalize : {"poly", "doe", "moment", None}
            ``"poly"`` (default): the smallest change of the taps that makes the filter exact
            for every polynomial of degree <= order (no offset or ramp leaks into a
            derivative).  ``"doe"``: exact, at the filter's stated delay, for every polynomial
            up to the degree of exactness.  ``"moment"``: the thesis' (3.11) scaling only (as
            the reference toolbox does).  ``None``: raw quadrature taps.

        Returns
        -------
        FIRFilter
            With ``taps``, ``ts``, ``order``, ``delay`` (seconds), ``delay_samples``, ``apply``.
            ``differentiator`` is the realised continuous design (window rounded to whole
            samples for Jacobi, shifted centre ``mu`` for Hermite).

        Raises
        ------
        ValueError
            For a bad ``ts``, ``order``, ``method``, ``tol`` or ``normalize`` (see
            :meth:`fir_window` and :func:`orthodiff.discrete.fir.design_fir`).

        Examples
        --------
        >>> import numpy as np, orthodiff as od
        >>> d = od.Jacobi.from_cutoff(2010.6, alpha=3, beta=3, N=1, ts=2e-4)
        >>> f = d.discretize(2e-4, order=1)
        >>> len(f.taps), round(f.delay_samples, 3)
        (19, 5.833)

        The default ``normalize="poly"`` makes the filter exact on a ramp: slope 3 comes out.

        >>> y = 3.0 * np.arange(40) * 2e-4
        >>> round(float(f.apply(y)[-1]), 9)
        3.0
        """
        from ..discrete.fir import design_fir

        order = order_or_default(order, "discretize")
        return design_fir(self, ts, order, method, tol=tol, normalize=normalize)

    # ------------------------------------------------------------------ irregular stamps
    def estimate(
        self,
        t,
        y,
        order: int,
        at=None,
        max_gap: float | None = None,
        *,
        normalize: str | None = "poly",
        tol: float = 1e-4,
        nan_policy: str = "raise",
        ts: float | None = None,
    ):
        """Estimate ``y^(order)`` from samples on irregular time stamps ``t`` (seconds).

        For each output time (each stamp, or each of ``at``) the estimate of
        ``y^(order)(t_out - delay)``: the exact integral of ``g^(order)`` over the lags
        ``[0, W]`` against the piecewise-linear interpolant of the real samples, then the
        least-norm correction of the window's weights that makes them exact for every
        polynomial of degree <= ``order`` (``normalize="poly"``).  ``W`` is ``T`` for Jacobi,
        the FIR window at the nominal step ``ts`` (the median step) for Laguerre and Hermite;
        uniform stamps give ``discretize(ts, order, method="foh")``.  Windows not yet filled,
        holding a step longer than ``max_gap`` or too few samples give NaN, counted by reason
        in ``dropped``.  Shorthand for :func:`orthodiff.discrete.irregular.estimate`, which
        documents the details; :class:`orthodiff.IrregularStream` gives the same estimates
        sample by sample.

        Parameters
        ----------
        t : array_like of float
            Time stamps in seconds, strictly increasing and finite (at least 2).
        y : array_like of float
            One sample per stamp.
        order : int
            Derivative order n.
        at : array_like of float, optional
            Ascending output times within ``[t[0], t[-1]]`` (default: the stamps).
        max_gap : float, optional
            Longest step in seconds a window may hold (default 4 nominal steps; ``np.inf``:
            no limit).
        normalize : {"poly", "doe", None}
            Exactness correction of each window's weights.
        tol : float
            Truncation tolerance of the infinite Laguerre and Hermite kernels.
        nan_policy : {"raise", "propagate"}
            Non-finite ``y``: refuse, or NaN exactly where a window holds one.
        ts : float, optional
            Nominal step in seconds (default the median step of ``t``).

        Returns
        -------
        orthodiff.IrregularEstimate
            ``t``, ``values`` (NaN where dropped), ``time`` (``t - delay``), ``delay``,
            ``window``, ``order``, ``valid``, ``dropped``, ``max_gap``.

        Raises
        ------
        ValueError
            For unsorted, repeated or non-finite stamps, ``t`` and ``y`` of different
            lengths, ``at`` unsorted or outside the stamps, fewer than 2 samples, or
            non-finite ``y`` under ``nan_policy="raise"``.

        Warns
        -----
        orthodiff.GapWarning
            If outputs were dropped for a gap (not for the warm-up).

        Examples
        --------
        >>> import numpy as np, orthodiff as od
        >>> t = np.cumsum(np.random.default_rng(0).uniform(0.6, 1.4, 200)) * 1e-3
        >>> r = od.Jacobi(alpha=3, beta=3, N=1, T=2e-2).estimate(t, 5.0 * t + 1.0, order=1)
        >>> bool(np.allclose(r.values[r.valid], 5.0)), r.dropped["not filled"] > 0
        (True, True)
        """
        from ..discrete.irregular import estimate

        return estimate(self, t, y, order, at, max_gap, normalize=normalize, tol=tol,
                        nan_policy=nan_policy, ts=ts)

    # ------------------------------------------------------------------ helpers
    def _round_window_warning(self, requested: float, realised: float, ts: float) -> None:
        if not math.isclose(requested, realised, rel_tol=1e-9):
            warn(
                f"T={requested!r} is not a whole number of samples of ts={ts!r}; the window "
                f"was rounded to T={realised!r} ({round(realised / ts)} samples). Pass ts to "
                "from_cutoff (or a T that is a multiple of ts) to design on the sample grid.",
                WindowRoundingWarning,
            )

    def __repr__(self) -> str:
        p = ", ".join(f"{k}={v!r}" for k, v in self.params().items())
        return f"{type(self).__name__}({p})"


def _finite_freqs(w) -> np.ndarray:
    w = as_float_array("w", w)
    if not np.all(np.isfinite(w)):
        raise ValueError("w must contain finite frequencies only (rad/s)")
    return w


def _check_N(N) -> int:
    return check_int("N", N, 0)


def _check_exponent(name: str, value, maximum: float, why: str) -> float:
    """A weight exponent (alpha, beta): real, > -1 (integrable) and <= ``maximum``, beyond
    which the family's numerics break down for the reason ``why`` (in the message)."""
    v = check_real(name, value)
    if v <= -1:
        raise ValueError(f"{name}={value!r} must be > -1")
    if v > maximum:
        raise ValueError(f"{name}={value!r} must be <= {maximum:g}: {why}")
    return v


def truncation_lags(d: Differentiator, order: int, grid: np.ndarray, tol: float):
    """Lags where the distribution function (3.9) of ``|g^(order)|`` reaches tol and 1 - tol.

    The truncation rule of the infinite Hermite kernel in :meth:`fir_window` (Laguerre's is
    exact, from the sign changes of its kernel and its closed-form primitive): the
    distribution function is the cumulative trapezoidal integral of ``|g^(order)|`` on
    ``grid``, normalised to end at one.

    Parameters
    ----------
    d : Differentiator
        The continuous design.
    order : int
        Derivative order of the kernel whose mass is measured.
    grid : numpy.ndarray
        Ascending lag grid in seconds covering all but a negligible part of the kernel's mass.
    tol : float
        Mass left out at each end (0 < tol < 0.5).

    Returns
    -------
    start, end : float
        Lags in seconds (interpolated on ``grid``).

    Examples
    --------
    >>> import numpy as np, orthodiff as od
    >>> d = od.Laguerre(alpha=0, N=0, T=1.0)  # g = exp(-t): mass 1 - tol before -ln(tol)
    >>> start, end = truncation_lags(d, 0, np.linspace(0.0, 40.0, 40001), 1e-3)
    >>> round(start, 4), round(end, 2)
    (0.001, 6.91)
    """
    from scipy.integrate import cumulative_trapezoid

    absk = np.abs(d.kernel_derivative(grid, order))
    absk = np.where(np.isfinite(absk), absk, 0.0)
    cum = cumulative_trapezoid(absk, grid, initial=0.0)
    total = cum[-1]
    if not total > 0:  # pragma: no cover - kernels are never identically zero
        raise ValueError("kernel has no mass on the truncation grid")
    phi = cum / total
    start = float(np.interp(tol, phi, grid))
    end = float(np.interp(1.0 - tol, phi, grid))
    return start, end
