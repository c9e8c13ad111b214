"""Motions: angular velocity and angular acceleration as functions of time.

A motion is evaluated at any times, in any order and in chunks, and always gives the
same numbers for the same times (its randomness is fixed when it is built), so that a
chunked simulation does not depend on the chunk size.

Every motion has ``sample(t) -> (omega, alpha)`` with ``t`` of shape (n,) in s and
``omega``, ``alpha`` of shape (n, 3) in rad/s and rad/s^2, body frame, and
``alpha = d omega / dt`` exactly (analytically, not by differences).
"""
from __future__ import annotations

from importlib import resources

import numpy as np
from scipy.interpolate import CubicSpline

from .._validate import as_array, as_int, as_positive, as_vector

__all__ = ["Motion", "ConstantRotation", "RandomRotation", "SampledTrajectory", "paper_trajectory", "load_trajectory",
           "load_paper_omega", "TRAJECTORIES"]


class Motion:
    """Base class of motions.

    Subclasses implement :meth:`sample`. ``duration`` is the longest time the motion
    is defined for (``inf`` when unbounded), s.
    """

    duration: float = np.inf
    constant: bool = False

    def sample(self, t):  # pragma: no cover - interface
        """Angular velocity and acceleration at times ``t``.

        Parameters
        ----------
        t : ndarray, shape (n,)
            Times, s.

        Returns
        -------
        omega : ndarray, shape (n, 3)
            rad/s, body frame.
        alpha : ndarray, shape (n, 3)
            rad/s^2, ``d omega / dt``.
        """
        raise NotImplementedError

    def check_duration(self, duration):
        """Raise ValueError if the motion is not defined up to ``duration``.

        Parameters
        ----------
        duration : float
            s.
        """
        if duration > self.duration * (1 + 1e-12):
            raise ValueError(
                f"duration: {duration:g} s is longer than the motion {self!r}, defined for {self.duration:g} s"
            )


class ConstantRotation(Motion):
    """Rotation at a constant angular velocity (alpha = 0).

    Parameters
    ----------
    omega : array_like, shape (3,)
        Angular velocity in the body frame, rad/s.

    Examples
    --------
    The paper's Fig. 3a motion, ``omega = w (1, 1, 1)/sqrt(3)``:

    >>> m = ConstantRotation.paper(5.0)
    >>> np.round(m.omega, 4)
    array([2.8868, 2.8868, 2.8868])
    """

    constant = True

    def __init__(self, omega):
        self.omega = as_vector(omega, "omega")

    @classmethod
    def paper(cls, w):
        """``omega = w (1, 1, 1)/sqrt(3)``, the paper's Fig. 3a motion.

        Parameters
        ----------
        w : float
            |omega|, rad/s.
        """
        w = as_array(w, "w", shape=())
        return cls(float(w) * np.ones(3) / np.sqrt(3))

    def sample(self, t):
        """Angular velocity and acceleration at times ``t``, as read-only broadcast views (no copy).

        Parameters
        ----------
        t : array_like, shape (n,)
            Times, s.

        Returns
        -------
        omega : ndarray, shape (n, 3)
            rad/s, body frame.
        alpha : ndarray, shape (n, 3)
            rad/s^2, ``d omega / dt``.
        """
        n = len(t)
        return np.broadcast_to(self.omega, (n, 3)), np.broadcast_to(np.zeros(3), (n, 3))

    def __repr__(self):
        return f"ConstantRotation(omega={np.array2string(self.omega, precision=4)} rad/s)"


def _normalised(v, dv, magnitude):
    """``omega = m v/|v|`` and its time derivative, for v, dv of shape (n, 3)."""
    nv = np.linalg.norm(v, axis=1, keepdims=True)
    u = v / nv
    du = (dv - u * np.sum(u * dv, axis=1, keepdims=True)) / nv
    return magnitude * u, magnitude * du


class RandomRotation(Motion):
    """A smooth random rotation at fixed ``|omega|``, seeded.

    The direction is ``v(t)/|v(t)|`` with ``v`` a random Fourier series,

    .. math:: v(t) = \\sum_{k=1}^{K} a_k \\cos(\\nu_k t) + b_k \\sin(\\nu_k t),
              \\quad a_k, b_k \\sim N(0, I_3/K),\\ \\nu_k = |N(0,1)|/\\tau,

    and ``omega = magnitude * v/|v|``; alpha is its exact derivative.

    Parameters
    ----------
    magnitude : float
        ``|omega|``, rad/s (> 0).
    timescale : float, optional
        ``tau``, s: the direction turns by about one radian per ``tau`` (default 50 s,
        close to the paper's trajectory read at 0.1 s per row).
    n_modes : int, optional
        K, number of Fourier modes (default 8).
    seed : int or numpy.random.SeedSequence, optional
        Fixes the trajectory.
    """

    def __init__(self, magnitude=1.0, timescale=50.0, n_modes=8, seed=0):
        self.magnitude = as_positive(magnitude, "magnitude", "rad/s")
        self.timescale = as_positive(timescale, "timescale", "s")
        K = as_int(n_modes, "n_modes", minimum=1)
        rng = np.random.default_rng(seed)
        self._a = rng.standard_normal((K, 3)) / np.sqrt(K)
        self._b = rng.standard_normal((K, 3)) / np.sqrt(K)
        self._nu = np.abs(rng.standard_normal(K)) / self.timescale

    def sample(self, t):
        """Angular velocity and acceleration at times ``t``.

        Parameters
        ----------
        t : array_like, shape (n,)
            Times, s.

        Returns
        -------
        omega : ndarray, shape (n, 3)
            rad/s, body frame.
        alpha : ndarray, shape (n, 3)
            rad/s^2, ``d omega / dt``.
        """
        t = np.asarray(t, dtype=float)
        ph = t[:, None] * self._nu[None, :]
        c, s = np.cos(ph), np.sin(ph)
        v = c @ self._a + s @ self._b
        dv = (s * -self._nu) @ self._a + (c * self._nu) @ self._b
        return _normalised(v, dv, self.magnitude)

    def __repr__(self):
        return f"RandomRotation(|omega|={self.magnitude:g} rad/s, timescale={self.timescale:g} s)"


class SampledTrajectory(Motion):
    """A trajectory given as samples, resampled by a cubic spline.

    Parameters
    ----------
    t : array_like, shape (m,)
        Sample times, strictly increasing, s.
    omega : array_like, shape (m, 3)
        Angular velocity at those times, rad/s.
    magnitude : float, optional
        If given, ``omega`` is rescaled to this fixed ``|omega|`` (rad/s) after
        interpolation (``omega = m v/|v|``), so that a unit-norm trajectory keeps its
        norm between the samples.
    name : str, optional
        A label for summaries.

    Notes
    -----
    alpha is the exact derivative of the interpolant (of the normalised one when
    ``magnitude`` is given). Times outside ``[t[0], t[-1]]`` are refused.
    """

    def __init__(self, t, omega, magnitude=None, name="sampled"):
        t = as_array(t, "t", ndim=1)
        w = as_array(omega, "omega", shape=(len(t), 3))
        if len(t) < 4:
            raise ValueError(f"t: need at least 4 samples for a cubic spline, got {len(t)}")
        if np.any(np.diff(t) <= 0):
            raise ValueError("t: sample times must be strictly increasing")
        self.t0, self.t1 = float(t[0]), float(t[-1])
        self.duration = self.t1 - self.t0
        self.magnitude = None if magnitude is None else as_positive(magnitude, "magnitude", "rad/s")
        self.name = name
        self._spline = CubicSpline(t - self.t0, w, axis=0)
        self._dspline = self._spline.derivative()

    def sample(self, t):
        """Angular velocity and acceleration at times ``t``, counted from the first sample.

        Parameters
        ----------
        t : array_like, shape (n,)
            Times, s.

        Returns
        -------
        omega : ndarray, shape (n, 3)
            rad/s, body frame.
        alpha : ndarray, shape (n, 3)
            rad/s^2, ``d omega / dt``.
        """
        t = np.asarray(t, dtype=float)
        if t.size and (t.min() < -1e-9 or t.max() > self.duration * (1 + 1e-12) + 1e-9):
            raise ValueError(f"t: times must lie in [0, {self.duration:g}] s for {self!r}")
        v, dv = self._spline(t), self._dspline(t)
        if self.magnitude is None:
            return v, dv
        return _normalised(v, dv, self.magnitude)

    def __repr__(self):
        m = "" if self.magnitude is None else f", |omega|={self.magnitude:g} rad/s"
        return f"SampledTrajectory({self.name}, {self.duration:g} s{m})"


def load_paper_omega():
    """The paper's random trajectory as published (Fig. 2 data, file ``Fig3``).

    Returns
    -------
    ndarray, shape (20001, 3)
        Unit angular-velocity vectors, rad/s. See ``errbudget/data/README.md``.
    """
    text = resources.files("errbudget").joinpath("data/paper_fig3_omega.csv").read_text()
    rows = [line.strip().strip("[]").split() for line in text.splitlines()[1:] if line.strip()]
    return np.array(rows, dtype=float)


def paper_trajectory(magnitude=1.0, duration=2000.0):
    """The paper's random motion (its Fig. 2), scaled to ``|omega| = magnitude``.

    Parameters
    ----------
    magnitude : float, optional
        Fixed ``|omega|``, rad/s (default 1).
    duration : float, optional
        Time spanned by the 20,001 published rows, s. The paper does not state the
        sample interval; the default 2000 s is the length of its random-motion runs
        (Fig. 4: T = 2e3 s), i.e. 0.1 s per row.

    Returns
    -------
    SampledTrajectory
    """
    duration = as_positive(duration, "duration", "s")
    w = load_paper_omega()
    t = np.linspace(0.0, duration, len(w))
    return SampledTrajectory(t, w, magnitude=magnitude, name="paper Fig. 2")


#: packaged trajectories, by name (see errbudget/data/README.md)
TRAJECTORIES = {"paper": paper_trajectory}


def load_trajectory(name, magnitude=1.0, duration=2000.0):
    """A packaged trajectory by name.

    Parameters
    ----------
    name : str
        One of :data:`TRAJECTORIES`: ``'paper'`` (the seed paper's Fig. 2 motion).
    magnitude : float, optional
        Fixed ``|omega|``, rad/s.
    duration : float, optional
        Time spanned by the published rows, s.

    Returns
    -------
    SampledTrajectory
    """
    try:
        make = TRAJECTORIES[name]
    except (KeyError, TypeError):
        raise ValueError(f"name: expected one of {sorted(TRAJECTORIES)}, got {name!r}") from None
    return make(magnitude=magnitude, duration=duration)
