"""The worked cases of thesis chapter 5 as data generators (used by tests and examples).

* :func:`example_5_9` - ``Phi = [phi; dphi/dt]`` whose determinant is in L2 but not in L1.
* :func:`example_5_10` - a damped sinusoid whose extended determinants are in L1.
* :func:`example_5_11` / :func:`simulation_5_17` - regressors that lose rank.
* :func:`two_sines` - the frequency-estimation signal (5.18).
* :func:`multisine` - an excitation signal.
* :class:`FlexibleJoint` - a simulator of the rotary flexible joint (5.23).
* :func:`frequency_case` / :func:`flexible_joint_case` - the case studies 5.3.2 and 5.3.3,
  with their helpers :data:`TABLE_5_1`, :func:`frequencies_from_theta`, :func:`nrms` and
  :func:`fit_percent`.

Thesis corrections found while reproducing (checked numerically and by hand):

* Example 5.9: with the printed regressor, ``det [phi; phi'] = -sin(t+1)/(t+1) = -sinc(t+1)``,
  not ``sinc(t)``: ``(t+1) phi_1 = -(t+1) cos(t+1) + cos 1 - sin 1 + sin(t+1)`` has derivative
  ``(t+1) sin(t+1)``, and ``det = -((t+1) phi_1)' / (t+1)^2``.  The conclusion (in L2, not
  in L1) is unchanged.
* Example 5.11: the printed piecewise error dynamics are not those of (5.15) for this
  ``Phi``; the correct rates are given by :func:`example_5_11_rates`.  The conclusion
  (``e_1`` decays, ``e_2`` is constant for ``t > 1/2 + h``) holds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import linalg

from .._validation import check_positive

__all__ = [
    "example_5_9",
    "example_5_10",
    "example_5_11",
    "example_5_11_rates",
    "simulation_5_17",
    "two_sines",
    "FlexibleJoint",
    "multisine",
    "TABLE_5_1",
    "frequencies_from_theta",
    "nrms",
    "frequency_case",
    "fit_percent",
    "flexible_joint_case",
]


def example_5_9(t, theta=(1.0, 1.0)):
    """Example 5.9: ``Y = Phi theta`` with ``Phi(t) = [phi(t)^T; dphi/dt(t)^T]``.

    Parameters
    ----------
    t : array_like (n,)
        Times (s).
    theta : array_like (2,)
        True parameters.

    Returns
    -------
    Y : ndarray (n, 2)
    Phi : ndarray (n, 2, 2)
    det : ndarray (n,)
        ``det Phi = -sin(t+1)/(t+1)``.

    Examples
    --------
    >>> import numpy as np
    >>> from orthodiff.estimation import cases
    >>> Y, Phi, det = cases.example_5_9(np.array([0.0, 1.0]))
    >>> bool(np.allclose(np.linalg.det(Phi), det)), Y.shape
    (True, (2, 2))
    """
    t = np.asarray(t, dtype=float)
    s = t + 1.0
    c0 = np.cos(1.0) - np.sin(1.0)
    F = -s * np.cos(s) + c0 + np.sin(s)  # (t+1) phi_1
    phi1 = F / s
    dphi1 = (s * np.sin(s)) / s - F / s**2  # (F' s - F) / s^2 with F' = s sin s
    phi2 = 1.0 / s
    dphi2 = -1.0 / s**2
    Phi = np.stack([np.stack([phi1, phi2], -1), np.stack([dphi1, dphi2], -1)], axis=1)
    Y = Phi @ np.asarray(theta, dtype=float)
    return Y, Phi, -np.sin(s) / s


def example_5_10(t, d: float, w: float, h: float | None = None):
    """Example 5.10: ``y = exp(-d t) sin(w t)``, ``-y'' = [2 y', y] [d, w^2 + d^2]^T``.

    Parameters
    ----------
    t : array_like (n,)
        Times (s).
    d, w : float
        Damping (1/s) and frequency (rad/s).
    h : float, optional
        Delay (s) of the second equation; None (default) takes the derivative instead.

    Returns
    -------
    Y : ndarray (n, 2)
    Phi : ndarray (n, 2, 2)
        ``Phi = [phi; phi']`` (``h=None``) or ``[phi(t); phi(t-h)]`` (the analytic signal
        before t = 0).
    theta : ndarray (2,)
        ``[d, w^2 + d^2]``.

    Examples
    --------
    >>> import numpy as np
    >>> from orthodiff.estimation import cases
    >>> Y, Phi, theta = cases.example_5_10(np.linspace(0, 1, 5), 0.5, 3.0, h=0.3)
    >>> theta.tolist(), bool(np.allclose(Phi @ theta, Y))
    ([0.5, 9.25], True)
    """
    t = np.asarray(t, dtype=float)

    def derivs(tt):
        e, sn, cs = np.exp(-d * tt), np.sin(w * tt), np.cos(w * tt)
        y0 = e * sn
        y1 = e * (w * cs - d * sn)
        y2 = e * ((d * d - w * w) * sn - 2 * d * w * cs)
        y3 = -d * y2 + e * ((d * d - w * w) * w * cs + 2 * d * w * w * sn)
        return y0, y1, y2, y3

    theta = np.array([d, w * w + d * d])
    y0, y1, y2, y3 = derivs(t)
    row0 = np.stack([2 * y1, y0], -1)
    if h is None:
        row1 = np.stack([2 * y2, y1], -1)
        Y = np.stack([-y2, -y3], -1)
    else:
        z0, z1, z2, _ = derivs(t - h)
        row1 = np.stack([2 * z1, z0], -1)
        Y = np.stack([-y2, -z2], -1)
    return Y, np.stack([row0, row1], axis=1), theta


def _r_upto(t, t1):
    return (np.asarray(t) <= t1).astype(float)


def example_5_11(t, h: float = 0.5, theta=(1.0, 1.0)):
    """Example 5.11: ``phi = [1/(t+1), r(t)]``, ``r = 1`` for ``t <= 1/2``; delay ``h``
    (analytic ``phi(t - h)`` before t = h, as in the thesis).

    Parameters
    ----------
    t : array_like (n,)
        Times (s).
    h : float
        Delay (s) of the second equation.
    theta : array_like (2,)
        True parameters.

    Returns
    -------
    Y : ndarray (n, 2)
    Phi : ndarray (n, 2, 2)

    Examples
    --------
    >>> import numpy as np
    >>> from orthodiff.estimation import cases
    >>> Y, Phi = cases.example_5_11(np.array([0.0, 2.0]))
    >>> Phi[1].tolist()
    [[0.3333333333333333, 0.0], [0.4, 0.0]]
    """
    t = np.asarray(t, dtype=float)
    row0 = np.stack([1 / (t + 1), _r_upto(t, 0.5)], -1)
    row1 = np.stack([1 / (t + 1 - h), _r_upto(t - h, 0.5)], -1)
    Phi = np.stack([row0, row1], axis=1)
    return Phi @ np.asarray(theta, dtype=float), Phi


def example_5_11_rates(t, h: float = 0.5, p: float = 1.0):
    """The gDREM rates ``|det R_1|^p f_i`` of Example 5.11 in closed form (our derivation).

    ``t <= 1/2``: full rank, ``|det| = |1/(t+1) - 1/(t+1-h)|`` for both parameters;
    ``1/2 < t <= 1/2 + h``: full rank, ``|det| = 1/(t+1)``;
    ``t > 1/2 + h``: rank one, ``R_1 = |column 1| = sqrt((t+1)^-2 + (t+1-h)^-2)`` for
    parameter 1, nothing for parameter 2.

    Parameters
    ----------
    t : array_like (n,)
        Times (s).
    h : float
        Delay (s) of the second equation.
    p : float
        Exponent of gDREM.

    Returns
    -------
    ndarray (n, 2)
        The rate of each parameter.

    Examples
    --------
    >>> import numpy as np
    >>> from orthodiff.estimation import cases
    >>> t = np.array([0.0, 0.75, 2.0])
    >>> Y, Phi = cases.example_5_11(t)
    >>> from orthodiff import estimation as est
    >>> rate = est.GDREM(1e3).run(Y, Phi, 0.1).report.rate    # the rates do not depend on the gain
    >>> bool(np.allclose(rate, cases.example_5_11_rates(t)))
    True
    """
    t = np.asarray(t, dtype=float)
    a, b = 1 / (t + 1), 1 / (t + 1 - h)
    full1 = np.abs(a - b)
    full2 = a
    col = np.sqrt(a * a + b * b)
    r1 = np.where(t <= 0.5, full1, np.where(t <= 0.5 + h, full2, col)) ** p
    r2 = np.where(t <= 0.5, full1, np.where(t <= 0.5 + h, full2, 0.0)) ** p
    return np.stack([r1, r2], -1)


def simulation_5_17(ts: float, t_end: float, theta=(1.0, 1.0)):
    """The LRE (5.17): ``phi = [1/(t+1), r(t)]``, ``r = 0`` for ``t <= 1.75`` else 1.

    Extend with ``extend_delay(y, phi, [round(0.5 / ts)])`` for the thesis' delay
    ``h = 1/2`` (zero initial history).

    Parameters
    ----------
    ts : float
        Sampling period (s).
    t_end : float
        Last time (s), included.
    theta : array_like (2,)
        True parameters.

    Returns
    -------
    t : ndarray (n,)
    y : ndarray (n,)
    phi : ndarray (n, 2)

    Examples
    --------
    >>> from orthodiff.estimation import cases
    >>> t, y, phi = cases.simulation_5_17(0.5, 2.0)
    >>> t.tolist(), phi[:, 1].tolist()
    ([0.0, 0.5, 1.0, 1.5, 2.0], [0.0, 0.0, 0.0, 0.0, 1.0])
    """
    ts = check_positive("ts", ts)
    t = np.arange(int(round(t_end / ts)) + 1) * ts
    phi = np.stack([1 / (t + 1), (t > 1.75 + 1e-12).astype(float)], -1)
    return t, phi @ np.asarray(theta, dtype=float), phi


def two_sines(t, a0=1.0, a1=0.5, w1=20 * np.pi, w2=80 * np.pi, ph1=0.3, ph2=1.1):
    """The signal (5.18): ``a0 sin(w1 t + ph1) + a1 sin(w2 t + ph2)``.

    Parameters
    ----------
    t : array_like
        Times (s).
    a0, a1 : float
        Amplitudes.
    w1, w2 : float
        Frequencies (rad/s).
    ph1, ph2 : float
        Phases (rad).

    Returns
    -------
    ndarray
        The signal at ``t``.

    Examples
    --------
    >>> from orthodiff.estimation import cases
    >>> round(float(cases.two_sines(0.0, ph1=0.0, ph2=0.0)), 12)
    0.0
    """
    t = np.asarray(t, dtype=float)
    return a0 * np.sin(w1 * t + ph1) + a1 * np.sin(w2 * t + ph2)


def multisine(t, freqs_hz, amplitude=1.0, seed=0):
    """Sum of sines with random phases, normalized to peak ``amplitude`` (an excitation).

    The peak is measured over one period of the lowest frequency.

    Parameters
    ----------
    t : array_like
        Times (s).
    freqs_hz : sequence of float
        Frequencies (Hz).
    amplitude : float
        Peak value.
    seed : int
        Seed of the random phases.

    Returns
    -------
    ndarray
        The signal at ``t``.

    Examples
    --------
    >>> import numpy as np
    >>> from orthodiff.estimation import cases
    >>> u = cases.multisine(np.linspace(0, 1, 2001), [1.0, 3.0], amplitude=2.0)
    >>> round(float(np.abs(u).max()), 2)
    2.0
    """
    rng = np.random.default_rng(seed)
    t = np.asarray(t, dtype=float)
    ph = rng.uniform(0, 2 * np.pi, len(freqs_hz))
    grid = np.linspace(0, 1 / min(freqs_hz), 4096) if len(freqs_hz) else t

    def raw(tt):
        return sum(np.sin(2 * np.pi * f * tt + p) for f, p in zip(freqs_hz, ph))

    peak = max(np.max(np.abs(raw(grid))), 1e-300)
    return amplitude * raw(t) / peak


@dataclass(frozen=True)
class FlexibleJoint:
    """Rotary flexible joint (5.23) with states ``x = [phi_J, phi_J', phi_B, phi_B']``::

        phi_J'' = -Theta c phi_J - Theta D phi_J' + K phi_B' - b u
        phi_B'' =        c phi_J +       D phi_J' - K phi_B' + b u

    ``Theta = 1 + Theta_B/Theta_J``, ``D = d/Theta_B``, ``c = c_T/Theta_B``,
    ``K = K_u^2/(Theta_B R)``, ``b = K_u/(Theta_B R)``.

    Parameters
    ----------
    Theta, c, D, K, b : float
        The lumped parameters above (use :meth:`from_physical` for physical values).

    Examples
    --------
    >>> from orthodiff.estimation import cases
    >>> fj = cases.FlexibleJoint(Theta=2.0, c=100.0, D=0.5, K=10.0, b=20.0)
    >>> fj.theta2.tolist()
    [100.0, 0.5, -10.0, 20.0]
    """

    Theta: float
    c: float
    D: float
    K: float
    b: float

    @classmethod
    def from_physical(cls, Theta_B, Theta_J, c_T, d, K_u, R) -> FlexibleJoint:
        """The model from physical values.

        Parameters
        ----------
        Theta_B, Theta_J : float
            Inertias of the tower and the link (kg m^2).
        c_T : float
            Spring stiffness (N m/rad).
        d : float
            Joint damping (N m s/rad).
        K_u : float
            Motor constant through the gears (N m/A).
        R : float
            Armature resistance (Ohm).

        Returns
        -------
        FlexibleJoint

        Examples
        --------
        >>> from orthodiff.estimation import cases
        >>> fj = cases.FlexibleJoint.from_physical(1.0, 1.0, 2.0, 0.1, 0.5, 2.0)
        >>> fj.Theta, fj.c, fj.K, fj.b
        (2.0, 2.0, 0.125, 0.25)
        """
        return cls(
            Theta=1 + Theta_B / Theta_J, c=c_T / Theta_B, D=d / Theta_B,
            K=K_u**2 / (Theta_B * R), b=K_u / (Theta_B * R),
        )

    @classmethod
    def quanser_like(cls) -> FlexibleJoint:
        """Plausible values for a Quanser SRV02 with rotary flexible joint (our choice):
        tower inertia 2.1e-3 kg m^2, link 3.5e-3 kg m^2, spring 1.3 N m/rad, joint damping
        1e-3 N m s/rad, motor constant (through the gears) 0.45 N m/A, armature 2.6 Ohm.
        Joint resonance about 5 Hz.

        Returns
        -------
        FlexibleJoint

        Examples
        --------
        >>> import numpy as np
        >>> from orthodiff.estimation import cases
        >>> fj = cases.FlexibleJoint.quanser_like()
        >>> round(float(np.sqrt(fj.Theta * fj.c) / (2 * np.pi)), 1)  # resonance (Hz)
        5.0
        """
        return cls.from_physical(2.1e-3, 3.5e-3, 1.3, 1e-3, 0.45, 2.6)

    @property
    def theta1(self) -> np.ndarray:
        """Parameters of the first LRE of (5.25): ``[-Theta c, -Theta D, K, -b]``.

        Examples
        --------
        >>> from orthodiff.estimation import cases
        >>> cases.FlexibleJoint(Theta=2.0, c=100.0, D=0.5, K=10.0, b=20.0).theta1.tolist()
        [-200.0, -1.0, 10.0, -20.0]
        """
        return np.array([-self.Theta * self.c, -self.Theta * self.D, self.K, -self.b])

    @property
    def theta2(self) -> np.ndarray:
        """Parameters of the second LRE of (5.25): ``[c, D, -K, b]``.

        Examples
        --------
        >>> from orthodiff.estimation import cases
        >>> cases.FlexibleJoint(Theta=2.0, c=100.0, D=0.5, K=10.0, b=20.0).theta2.tolist()
        [100.0, 0.5, -10.0, 20.0]
        """
        return np.array([self.c, self.D, -self.K, self.b])

    @staticmethod
    def matrices(theta1, theta2):
        """State-space ``(A, B)`` of the model with identified rows ``theta1, theta2``
        (regressor order ``[phi_J, phi_J', phi_B', u]``).

        Parameters
        ----------
        theta1, theta2 : array_like (4,)
            The parameters of the two LREs of (5.25).

        Returns
        -------
        A : ndarray (4, 4)
        B : ndarray (4,)

        Examples
        --------
        >>> from orthodiff.estimation import cases
        >>> fj = cases.FlexibleJoint(Theta=2.0, c=100.0, D=0.5, K=10.0, b=20.0)
        >>> A, B = fj.matrices(fj.theta1, fj.theta2)
        >>> A[1].tolist(), B.tolist()
        ([-200.0, -1.0, 0.0, 10.0], [0.0, -20.0, 0.0, 20.0])
        """
        t1, t2 = np.asarray(theta1, float), np.asarray(theta2, float)
        A = np.array([
            [0, 1, 0, 0],
            [t1[0], t1[1], 0, t1[2]],
            [0, 0, 0, 1],
            [t2[0], t2[1], 0, t2[2]],
        ])
        B = np.array([0, t1[3], 0, t2[3]])
        return A, B

    def simulate(self, u, t_end: float, ts: float, x0=(0, 0, 0, 0), substeps: int = 20,
                 theta1=None, theta2=None):
        """Simulate with input ``u`` (callable of t, evaluated on a grid ``ts/substeps``
        and held there: practically continuous), sampled every ``ts``.

        Parameters
        ----------
        u : callable
            Input voltage ``u(t)`` (V), vectorized over an array of times.
        t_end : float
            Duration (s).
        ts : float
            Sampling period (s).
        x0 : array_like (4,)
            Initial state.
        substeps : int
            Fine steps per sample (exact ZOH discretization on the fine grid).
        theta1, theta2 : array_like (4,), optional
            Override the model rows (to simulate an identified model).

        Returns
        -------
        dict
            ``t``, ``u``, ``phiJ``, ``phiB`` (noise-free, at the samples) and the state
            ``x`` ``(n, 4)``.

        Examples
        --------
        >>> import numpy as np
        >>> from orthodiff.estimation import cases
        >>> fj = cases.FlexibleJoint.quanser_like()
        >>> sim = fj.simulate(lambda t: np.ones_like(t), 1.0, 0.01)
        >>> sim["t"].shape, sorted(sim)
        ((101,), ['phiB', 'phiJ', 't', 'u', 'x'])
        """
        A, B = self.matrices(
            self.theta1 if theta1 is None else theta1, self.theta2 if theta2 is None else theta2
        )
        h = ts / substeps
        # exact ZOH discretization on the fine grid via the augmented matrix exponential
        M = np.zeros((5, 5))
        M[:4, :4] = A * h
        M[:4, 4] = B * h
        E = linalg.expm(M)
        Ad, Bd = E[:4, :4], E[:4, 4]
        n = int(round(t_end / ts)) + 1
        tf = np.arange((n - 1) * substeps + 1) * h
        uf = np.asarray(u(tf + h / 2), dtype=float)  # cell-centre value of the smooth input
        x = np.array(x0, dtype=float)
        X = np.empty((n, 4))
        X[0] = x
        for k in range(1, n):
            for j in range((k - 1) * substeps, k * substeps):
                x = Ad @ x + Bd * uf[j]
            X[k] = x
        t = np.arange(n) * ts
        return {"t": t, "u": np.asarray(u(t), dtype=float), "phiJ": X[:, 0], "phiB": X[:, 2],
                "x": X}

    @staticmethod
    def measure(sim: dict, *, seed=0, counts_per_rev: int = 4096, u_noise: float = 0.02):
        """Noisy measurements: angles quantized like an encoder with ``counts_per_rev``
        counts (no dither), voltage with Gaussian noise of ``u_noise`` V.

        Parameters
        ----------
        sim : dict
            The output of :meth:`simulate`.
        seed : int
            Seed of the voltage noise.
        counts_per_rev : int
            Encoder resolution.
        u_noise : float
            Standard deviation of the voltage noise (V).

        Returns
        -------
        dict
            A copy of ``sim`` with quantized ``phiJ``, ``phiB`` and noisy ``u``.

        Examples
        --------
        >>> import numpy as np
        >>> from orthodiff.estimation import cases
        >>> sim = {"phiJ": np.array([0.001]), "phiB": np.array([0.01]), "u": np.zeros(1)}
        >>> m = cases.FlexibleJoint.measure(sim, counts_per_rev=4, u_noise=0.0)
        >>> m["phiJ"].tolist(), m["phiB"].tolist()
        ([0.0], [0.0])
        """
        rng = np.random.default_rng(seed)
        q = 2 * np.pi / counts_per_rev
        out = dict(sim)
        for k in ("phiJ", "phiB"):
            out[k] = np.round(sim[k] / q) * q
        out["u"] = sim["u"] + u_noise * rng.standard_normal(sim["u"].shape)
        return out


# ---------------------------------------------------------------------------- case studies

#: (alpha, beta) of the Jacobi differentiators of Table 5.1, per number of equations N_eq
TABLE_5_1 = {
    2: [(35, 36), (36, 35)],
    3: [(35, 37), (36, 36), (37, 35)],
    6: [(35, 40), (36, 39), (37, 38), (38, 37), (39, 36), (40, 35)],
}


def frequencies_from_theta(theta) -> np.ndarray:
    """``(omega_1, omega_2)`` from ``theta = [w1^2 + w2^2, w1^2 w2^2]``: the roots of
    ``lambda^2 + theta_1 lambda + theta_2`` are ``-w_i^2``.  Complex roots (a bad estimate)
    give ``sqrt(max(-Re lambda, 0))`` for both, so they count in the error, not dropped.

    Parameters
    ----------
    theta : array_like (2,) or (n, 2)
        Estimates of ``[w1^2 + w2^2, w1^2 w2^2]``.

    Returns
    -------
    ndarray (n, 2)
        ``omega_1 <= omega_2`` per row (rad/s).

    Examples
    --------
    >>> from orthodiff.estimation import cases
    >>> cases.frequencies_from_theta([4.0 + 9.0, 36.0]).tolist()
    [[2.0, 3.0]]
    """
    th = np.atleast_2d(np.asarray(theta, dtype=float))
    a, b = th[:, 0], th[:, 1]
    disc = a * a - 4 * b
    sq = np.sqrt(np.maximum(disc, 0.0))
    l1 = np.where(disc >= 0, (-a + sq) / 2, -a / 2)  # the root closer to zero
    l2 = np.where(disc >= 0, (-a - sq) / 2, -a / 2)
    return np.stack([np.sqrt(np.maximum(-l1, 0)), np.sqrt(np.maximum(-l2, 0))], axis=1)


def nrms(w_hat, w, k0: int):
    """Two readings of (5.22) for one frequency, from sample ``k0`` on.

    Returns ``(rms, literal)``: ``rms = sqrt(mean((w - w_hat)^2)) / w`` (dimensionless,
    what the thesis' values look like) and ``literal = sqrt(sum((w - w_hat)^2 / w))`` as
    printed (which has units sqrt(rad/s) and grows with the number of samples).

    Parameters
    ----------
    w_hat : array_like (n,)
        Estimated frequency (rad/s) at each sample.
    w : float
        True frequency (rad/s).
    k0 : int
        First sample counted.

    Returns
    -------
    rms, literal : float

    Examples
    --------
    >>> from orthodiff.estimation import cases
    >>> cases.nrms([0.0, 9.0, 11.0], 10.0, 1)
    (0.1, 0.4472135954999579)
    """
    e = np.asarray(w_hat, dtype=float)[k0:] - w
    return float(np.sqrt(np.mean(e * e)) / w), float(np.sqrt(np.sum(e * e / w)))


def frequency_case(noise: float = 0.01, seed: int = 0, *, t_end: float = 1.0, ts: float = 5e-3,
                   gains=(1500.0,), p: float = 2.0, a0: float = 1.0, a1: float = 0.5):
    """Case study 5.3.2 on a synthetic two-sine signal (5.18) sampled at ``ts``.

    Jacobi differentiators N = 0, cutoff 500 rad/s, (alpha, beta) of Table 5.1; gDREM with
    the two (35,36)/(36,35) differentiators and each gain of ``gains`` (p = 2); algebraic
    approach with N_eq = 2, 3, 6.

    Parameters
    ----------
    noise : float
        Standard deviation of the white measurement noise (V).
    seed : int
        Seed of the noise.
    t_end : float
        Duration (s).
    ts : float
        Sampling period (s).
    gains : sequence of float
        gDREM gains, one run each.
    p : float
        gDREM exponent.
    a0, a1 : float
        Amplitudes of the two sines.

    Returns
    -------
    dict
        ``{label: dict(traj=..., w=..., nrms=..., windows=..., start=...)}`` with
        ``nrms[i] = (rms, literal)`` for omega_i from t = 0.15 s on, and ``"_meta"`` with the
        signal ``t``, ``y``, the true ``w`` and the first counted sample ``k0``.

    Examples
    --------
    >>> from orthodiff.estimation import cases
    >>> out = cases.frequency_case(noise=0.0, t_end=0.3)
    >>> list(out)
    ['gDREM G=1500', 'Alg. Neq=2', 'Alg. Neq=3', 'Alg. Neq=6', '_meta']
    >>> [round(float(w), 3) for w in out["Alg. Neq=6"]["w"][-1]]
    [62.832, 251.327]
    """
    from ..families import Jacobi
    from . import GDREM, AlgebraicLS, model_regression

    t = np.arange(int(round(t_end / ts)) + 1) * ts
    w = np.array([20 * np.pi, 80 * np.pi])
    rng = np.random.default_rng(seed)
    y = two_sines(t, a0=a0, a1=a1, w1=w[0], w2=w[1]) + noise * rng.standard_normal(t.size)
    k0 = int(round(0.15 / ts))
    out = {}

    def record(label, traj, reg):
        W = frequencies_from_theta(traj)
        out[label] = dict(traj=traj, w=W, nrms=[nrms(W[:, i], w[i], k0) for i in range(2)],
                          windows=[f[0].window for f in reg.filters], start=reg.start)

    for neq, ab in TABLE_5_1.items():
        bank = [Jacobi.from_cutoff(500.0, alpha=a, beta=b, N=0, ts=ts) for a, b in ab]
        reg = model_regression({"y": y}, "d4(y) = -d2(y) - y", ts, bank)
        if neq == 2:
            for g in gains:
                est = GDREM(g, p=p)
                run = est.run(reg.Y, reg.Phi, ts, nan_policy="omit")
                record(f"gDREM G={g:g}", run.theta, reg)
        run = AlgebraicLS().run(reg.Y, reg.Phi, ts, nan_policy="omit")
        record(f"Alg. Neq={neq}", run.theta, reg)
    out["_meta"] = dict(t=t, y=y, w=w, k0=k0)
    return out


def fit_percent(measured, simulated) -> float:
    """``100 (1 - |y - y_sim| / |y - mean y|)`` (the usual NRMSE fit).

    Parameters
    ----------
    measured, simulated : array_like (n,)

    Returns
    -------
    float
        The fit in percent (100: perfect; 0: as good as the mean; can be negative).

    Examples
    --------
    >>> from orthodiff.estimation import cases
    >>> cases.fit_percent([0.0, 2.0], [0.0, 2.0]), cases.fit_percent([0.0, 2.0], [1.0, 1.0])
    (100.0, 0.0)
    """
    y = np.asarray(measured, dtype=float)
    return float(100 * (1 - np.linalg.norm(y - simulated) / np.linalg.norm(y - y.mean())))


def flexible_joint_case(*, seed: int = 1, t_id: float = 30.0, t_val: float = 20.0,
                        ts: float = 0.01, delay: int = 20, joint: FlexibleJoint | None = None):
    """Case study 5.3.3 on the simulator: identification with one Jacobi differentiator
    (N = 0, alpha = beta = 40, cutoff 250 rad/s), delay extension (d = 20 samples), gDREM
    (p = 1, Gamma = diag(1, 0.2, 1, 1)), the gradient estimator with the gains (5.26) and
    offline least squares; validation on a second input.

    Parameters
    ----------
    seed : int
        Seed of the measurement noise (``seed + 1`` for the validation data).
    t_id, t_val : float
        Durations (s) of the identification and the validation experiments.
    ts : float
        Sampling period (s).
    delay : int
        Delay extension step (samples): delays ``delay, 2 delay, 3 delay``.
    joint : FlexibleJoint, optional
        The simulated joint (default :meth:`FlexibleJoint.quanser_like`).

    Returns
    -------
    dict
        ``true`` (the two parameter rows), ``joint``, ``window`` (taps of the
        differentiator), ``estimates`` and ``trajectories`` per estimator (``"gDREM"``,
        ``"gradient"``, ``"LS"``; one entry per LRE), ``fits`` (validation fit in percent
        per estimator and angle) and ``validation`` (the validation measurements).

    Examples
    --------
    A short run (3 s instead of 30 s) leaves the online estimators far from converged, and
    the gradient estimator does not settle even on the full run (Fig. 5.8): they say so with
    a :class:`~orthodiff.estimation.NotAdaptedWarning`.

    >>> import warnings
    >>> from orthodiff.estimation import cases
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     r = cases.flexible_joint_case(t_id=3.0, t_val=1.0)
    >>> sorted({(w.category.__name__, str(w.message).split()[0]) for w in caught})
    [('NotAdaptedWarning', 'GDREM'), ('NotAdaptedWarning', 'Gradient')]
    >>> r["window"], sorted(r["estimates"]), r["fits"]["LS"]["phiB"] > 95
    (24, ['LS', 'gDREM', 'gradient'], True)
    """
    from ..families import Jacobi
    from . import GDREM, Gradient, extend_delay, least_squares, model_regression

    fj = FlexibleJoint.quanser_like() if joint is None else joint

    def u_id(t):
        return multisine(t, [0.4, 0.9, 1.7, 2.6, 3.9, 5.3, 7.1], amplitude=3.0, seed=3)

    def u_val(t):  # a different trajectory: smoothed steps (0.35 Hz) plus a 1.3 Hz sine
        t = np.asarray(t, dtype=float)
        steps = 1.5 * np.tanh(4 * np.sin(2 * np.pi * 0.35 * t)) + 0.8 * np.sin(2 * np.pi * 1.3 * t)
        return steps

    meas = FlexibleJoint.measure(fj.simulate(u_id, t_id, ts), seed=seed)
    d = Jacobi.from_cutoff(250.0, alpha=40, beta=40, N=0, ts=ts)
    out = {"true": (fj.theta1, fj.theta2), "joint": fj, "window": None}
    est = {"gDREM": [], "gradient": [], "LS": []}
    traj = {"gDREM": [], "gradient": []}
    for lhs in ("d2(phiJ)", "d2(phiB)"):
        reg = model_regression(meas, f"{lhs} = phiJ + d1(phiJ) + d1(phiB) + u", ts, d)
        out["window"] = reg.filters[0][2].window
        est["LS"].append(least_squares(reg.y, reg.phi))
        Y, Phi = extend_delay(reg.y, reg.phi, [delay, 2 * delay, 3 * delay], fill=np.nan)
        tg = GDREM([1.0, 0.2, 1.0, 1.0], p=1).run(Y, Phi, ts, nan_policy="omit")
        tr = Gradient([3.2, 0.04, 0.32, 36.0]).run(reg.y, reg.phi, ts, nan_policy="omit")
        traj["gDREM"].append(tg.theta)
        traj["gradient"].append(tr.theta)
        est["gDREM"].append(tg.tail_mean(100))
        est["gradient"].append(tr.tail_mean(100))
    out["estimates"] = est
    out["trajectories"] = traj
    # validation: simulate the identified models on another input from the true initial state
    val_true = fj.simulate(u_val, t_val, ts)
    val_meas = FlexibleJoint.measure(val_true, seed=seed + 1)
    fits = {}
    for name, (t1, t2) in est.items():
        sim = fj.simulate(u_val, t_val, ts, theta1=t1, theta2=t2)
        fits[name] = {k: fit_percent(val_meas[k], sim[k]) for k in ("phiJ", "phiB")}
    out["fits"] = fits
    out["validation"] = val_meas
    return out
