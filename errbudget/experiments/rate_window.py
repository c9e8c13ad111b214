"""The error against ``|omega|`` and the usable window of a design (the report's ``window`` section).

The error is computed linearised (:func:`errbudget.analysis.linear_budget.budget`) and by
Monte Carlo (:func:`errbudget.analysis.ensemble.ensemble`, one instant, every error redrawn)
along the configured direction. The linearisation fails below the largest rate at which the
two differ by more than :data:`AGREE`; the accelerometers leave their range above
:func:`range_limit`. The usable window is the rates between the two.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .._validate import as_positive, as_vector
from ..analysis.ensemble import ensemble
from ..analysis.linear_budget import budget
from ..model.geometry import check_array

__all__ = ["AGREE", "RateWindow", "range_limit", "rate_window"]

#: the linearisation holds where the Monte Carlo's rms error is within this fraction of the linearised one
AGREE = 0.05
_RATE_GRID = (1e-4, 1e2, 25)  # rad/s, the error-against-|omega| grid (lo, hi, points), plus the configured rate


@dataclass
class RateWindow:
    """The error against ``|omega|`` and the usable window.

    Attributes
    ----------
    rates : ndarray, shape (k,)
        ``|omega|``, rad/s (the grid and the configured rate).
    linear, mc : ndarray, shape (k,)
        rms of ``||omega_hat - omega||``, rad/s: linearised, Monte Carlo.
    mc_sd : ndarray, shape (k,)
        Standard error of ``mc`` (rad/s, from the members' spread).
    members : int
    linear_below : float
        The linearisation fails below this rate (rad/s; interpolated in log between grid
        points); ``rates[0]`` when it holds over the whole grid, ``inf`` when it fails
        at the top.
    linear_holds_everywhere : bool
        No grid point differs by more than :data:`AGREE`.
    full_scale : float or None
        The accelerometers' range, m/s^2 (None: not given).
    range_above : float
        The accelerometers leave their range above this rate (rad/s; ``inf`` without a
        range, 0 when even ``|omega| = 0`` is out of range).
    peak_reading : ndarray, shape (k,)
        The largest ideal reading at each rate, m/s^2.
    configured : float
        The configured ``|omega|``, rad/s.
    """

    rates: np.ndarray
    linear: np.ndarray
    mc: np.ndarray
    mc_sd: np.ndarray
    members: int
    linear_below: float
    linear_holds_everywhere: bool
    full_scale: float | None
    range_above: float
    peak_reading: np.ndarray
    configured: float

    @property
    def ratio(self):
        """``mc / linear`` per rate."""
        return self.mc / self.linear

    @property
    def window(self):
        """``(lo, hi)`` rad/s where the array is both accurate and in range, or None when empty."""
        lo, hi = self.linear_below, self.range_above
        return (lo, hi) if lo < hi else None

    @property
    def configured_in_window(self):
        """The configured rate lies in :attr:`window`."""
        w = self.window
        return w is not None and w[0] <= self.configured <= w[1]


def _gravity_part(d, u, g):
    """``max_t |d . R(t)^T g|`` for a constant rotation about ``u`` (over a full turn), per element."""
    if g is None or not np.any(g):
        return np.zeros(len(d))
    g = np.asarray(g, float)
    du = d @ u
    d_perp = np.linalg.norm(d - du[:, None] * u, axis=1)
    return np.abs(du * (g @ u)) + d_perp * np.linalg.norm(g - (g @ u) * u)


def _reading_terms(array, errors, u):
    """Per element: ``a`` with the centripetal reading ``w^2 a``, the constant part ``b = d . s`` and the
    turning gravity's bound ``c`` (m/s^2), for a constant rotation about the unit ``u``."""
    r = np.asarray(array.positions, float)
    d = np.asarray(array.directions, float)
    a = np.einsum("ij,ij->i", d, u[None, :] * (r @ u)[:, None] - r)
    f = np.zeros(3) if errors.specific_force is None else np.asarray(errors.specific_force, float)
    return a, d @ f, _gravity_part(d, u, errors.gravity)


def range_limit(array, errors, direction, full_scale):
    """The largest ``|omega|`` along ``direction`` at which every ideal reading stays within ``full_scale``.

    The reading of element e (direction ``d_e`` at ``r_e``) under a constant rotation
    ``w u`` is ``d_e . (w^2 (u (u . r_e) - r_e) + s + R(t)^T g)``: the centripetal term,
    the specific force ``s`` (constant in the body frame) and gravity turning about
    ``u`` (its largest projection over a turn). Errors are not counted (a few
    sigma of noise are far below any range).

    Parameters
    ----------
    array : errbudget.Array
    errors : errbudget.SensorErrors
        For ``specific_force`` and ``gravity``.
    direction : array_like, shape (3,)
        Of omega (normalised here).
    full_scale : float
        The range, m/s^2 (> 0): ``|reading| <= full_scale``.

    Returns
    -------
    float
        rad/s; 0 when the readings at rest are already out of range, ``inf`` when no
        reading grows with the rate.
    """
    check_array(array)
    fs = as_positive(full_scale, "full_scale", "m/s^2")
    u = as_vector(direction, "direction")
    if not np.any(u):
        raise InputError("direction", "expected a non-zero vector")
    u = u / np.linalg.norm(u)
    a, b, c = _reading_terms(array, errors, u)
    if np.any(np.abs(b) + c > fs):
        return 0.0
    grows = np.abs(a) > 0
    if not np.any(grows):
        return math.inf
    # |w^2 a + b| + c <= fs for each element: w^2 <= (fs - c - b sign(a)) / |a|
    lim = (fs - c[grows] - b[grows] * np.sign(a[grows])) / np.abs(a[grows])
    return float(np.sqrt(np.min(lim)))


def _peak(array, errors, u, rates):
    a, b, c = _reading_terms(array, errors, u)
    return np.max(np.abs(np.outer(rates**2, a) + b) + c, axis=1)


def _crossing(x, y, level):
    """Log-log interpolated x where ``y`` crosses ``level`` between two grid points (y > 0)."""
    (x0, x1), (y0, y1) = x, y
    if y0 == y1:
        return float(np.sqrt(x0 * x1))
    f = (np.log(level) - np.log(y0)) / (np.log(y1) - np.log(y0))
    return float(np.exp(np.log(x0) + min(max(f, 0.0), 1.0) * (np.log(x1) - np.log(x0))))


def _rms_and_sd(err):
    """rms of ``||e||`` over the members and its standard error (delta method on the mean square)."""
    q = np.sum(err**2, axis=1)
    m = float(q.mean())
    sd_m = float(q.std(ddof=1) / np.sqrt(len(q)))
    rms = math.sqrt(m)
    return rms, sd_m / (2 * rms) if rms > 0 else 0.0


def rate_window(array, errors, omega, alpha, est, T, dt, full_scale, seed, members, rates=None):
    """The error against ``|omega|`` along ``omega``'s direction, linearised and by Monte Carlo, and the window.

    The motion is scaled in time: at the rate w, omega is ``w u`` and alpha ``alpha (w / |omega|)^2``.
    The arguments are trusted (:func:`errbudget.experiments.assessment.assess` checks them).

    Parameters
    ----------
    array : errbudget.Array
    errors : errbudget.SensorErrors
        As the ensemble draws them (per-sample white noise).
    omega, alpha : ndarray, shape (3,)
        The configured point, rad/s and rad/s^2 (``|omega| > 0``).
    est : str
        The W-estimator.
    T, dt : float
        The budget's duration and sample interval, s.
    full_scale : float or None
        The accelerometers' range, m/s^2.
    seed : numpy.random.SeedSequence
        One child per rate.
    members : int
        Monte-Carlo members per rate.
    rates : ndarray, shape (k,), optional
        The grid, rad/s (default 25 points from 1e-4 to 1e2); the configured rate is added.

    Returns
    -------
    RateWindow
    """
    w0 = float(np.linalg.norm(omega))
    u = omega / w0
    grid = np.geomspace(*_RATE_GRID[:2], _RATE_GRID[2]) if rates is None else np.asarray(rates, float)
    grid = np.unique(np.append(grid, w0))
    lin, mc, sd = (np.empty(len(grid)) for _ in range(3))
    seeds = seed.spawn(len(grid))
    for k, w in enumerate(grid):
        s = w / w0
        a = alpha * s**2
        lin[k] = budget(array, w * u, errors, alpha=a, estimator=est, duration=T, dt=dt).total_rms
        e = ensemble(array, w * u, errors, members, alpha=a, duration=T, estimator=est, seed=seeds[k])
        mc[k], sd[k] = _rms_and_sd(e.error)
    bad = np.abs(mc / lin - 1.0) > AGREE
    if not bad.any():
        below, everywhere = float(grid[0]), True
    elif bad[-1]:
        below, everywhere = math.inf, False
    else:
        k = int(np.flatnonzero(bad)[-1])
        dev = np.abs(np.log(mc / lin))[k:k + 2]
        below, everywhere = _crossing(grid[k:k + 2], dev, math.log1p(AGREE)), False
    top = math.inf if full_scale is None else range_limit(array, errors, u, full_scale)
    return RateWindow(grid, lin, mc, sd, members, below, everywhere, full_scale, top, _peak(array, errors, u, grid),
                      w0)
