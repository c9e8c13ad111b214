"""The usable window of an array of atom heads: the rates |omega| at which it measures omega, and its best error.

An array that finds omega from the centripetal part of ``W = [alpha]x + [omega]x^2`` errs by
``sigma_omega ~ K / |omega|`` (first order, ``K`` proportional to ``sigma_a / l``), so the
linearisation needs ``sigma_omega / |omega| = K / |omega|^2`` small: the window opens at
``omega_min`` where it reaches :data:`errbudget._validate.DOUBTFUL` (10 %). An atom head reads
only within ``a_max = pi / (k_eff S)`` of its set point, and its readings grow as
``|omega|^2 l``: the window closes at ``omega_max`` (range), where the largest reading leaves its
fringe. Under rotation the cloud's velocity spread washes the fringe out, the contrast
``C0 exp(-(2 k_eff sigma_v S |Omega_perp|)^2 / 2)`` and with it the shot noise: the window also
closes where the contrast falls by 1/e (``omega_max`` from contrast). The best achievable error
is the smallest ``sigma_omega`` (and relative error) inside the window.

At the top of a fringe-limited window, ``|omega|^2 l q = a_max`` (``q`` the geometry's largest
reading per ``|omega|^2 l``), so ``sigma_omega / |omega| = K / |omega|^2 = c sigma_a / a_max`` with
``c`` a number of the layout, the direction and the estimator alone: independent of ``l``.
:func:`usable_window` gives ``c`` (:attr:`UsableWindow.law`), and the tests check it against the
simulator at two sizes.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from .._validate import DOUBTFUL, as_positive, as_vector
from .linear_budget import covariances_many

__all__ = ["UsableWindow", "usable_window"]


@dataclass
class UsableWindow:
    """The usable window of an array of atom heads along one direction of omega (:func:`usable_window`).

    Attributes
    ----------
    direction : ndarray, shape (3,)
        The unit direction of omega.
    rates : ndarray, shape (k,)
        The rates |omega| of the curve, rad/s.
    sigma : ndarray, shape (k,)
        The linearised rms error of omega_hat (norm) at each rate, rad/s (the atom heads' projection
        noise with its contrast, and every other source of the errors).
    contrast : ndarray, shape (k,)
        The lowest contrast of an element at each rate.
    reading : ndarray, shape (k,)
        The largest distance of a reading from its set point, in units of ``a_max``.
    omega_min : float
        Where ``sigma / |omega|`` falls to ``DOUBTFUL`` (10 %), rad/s.
    omega_max_range : float
        Where the largest reading leaves its fringe (``reading = 1``), rad/s (inf for a hybrid head).
    omega_max_contrast : float
        Where the lowest contrast falls to ``C0 / e``, rad/s (inf without a velocity spread).
    contrast_at_edge : float
        The lowest contrast at the window's top.
    omega_top : float
        The window's top, ``min(omega_max_range, omega_max_contrast)``, rad/s.
    best_rate, best_sigma : float
        The rate inside the window of the smallest ``sigma``, and that ``sigma``, rad/s.
    best_relative : float
        The smallest ``sigma / |omega|`` inside the window.
    law : float
        ``c`` of ``sigma_omega / |omega| = c sigma_a / a_max`` at the top of a fringe-limited window
        (``sigma_a`` the projection noise per shot at rest), or nan when the window is contrast-limited.
    sigma_a, a_max : float
        The shot noise at rest and the fringe's half range, m/s^2.
    open : bool
        True when ``omega_min < omega_top``: the array measures omega somewhere.
    assumptions : list of str
    """

    direction: np.ndarray
    rates: np.ndarray
    sigma: np.ndarray
    contrast: np.ndarray
    reading: np.ndarray
    omega_min: float
    omega_max_range: float
    omega_max_contrast: float
    contrast_at_edge: float
    omega_top: float
    best_rate: float
    best_sigma: float
    best_relative: float
    law: float
    sigma_a: float
    a_max: float
    open: bool
    assumptions: list = field(default_factory=list)

    def to_dict(self):
        """The figures as a dict of floats (for a report or a table)."""
        keys = ("omega_min", "omega_max_range", "omega_max_contrast", "contrast_at_edge", "omega_top", "best_rate",
                "best_sigma", "best_relative", "law", "sigma_a", "a_max")
        return {k: float(getattr(self, k)) for k in keys} | {"open": bool(self.open)}


def _crossing(x, y, level, rising=True):
    """The first x where y crosses ``level`` (log-linear interpolation), or nan."""
    s = (y >= level) if rising else (y <= level)
    idx = np.flatnonzero(s)
    if idx.size == 0:
        return np.nan
    i = int(idx[0])
    if i == 0:
        return float(x[0])
    lx0, lx1 = np.log(x[i - 1]), np.log(x[i])
    ly0, ly1 = np.log(y[i - 1]), np.log(y[i])
    f = (np.log(level) - ly0) / (ly1 - ly0)
    return float(np.exp(lx0 + f * (lx1 - lx0)))


def _range_edge(array, head, u, s):
    """The smallest rate along ``u`` at which a reading leaves its fringe (exact: the readings are
    ``|omega|^2 q_e + b_e`` at a constant rotation), rad/s (inf if none does)."""
    W = np.outer(u, u) - np.eye(3)  # [u]x^2
    q = np.einsum("ij,ej,ei->e", W, array.positions, array.directions)
    b = array.directions @ s - np.broadcast_to(head.set_point, (array.n_elements,))
    if np.any(np.abs(b) >= head.a_max):
        return 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        r2 = np.where(q > 0, (head.a_max - b) / q, np.where(q < 0, (head.a_max + b) / -q, np.inf))
    return float(np.sqrt(np.min(r2)))


def _contrast_edge(array, head, u):
    """The rate along ``u`` at which the lowest contrast falls to C0/e (exact), rad/s (inf without a spread)."""
    d = array.directions / np.linalg.norm(array.directions, axis=1, keepdims=True)
    perp = np.max(np.linalg.norm(np.cross(u, d), axis=1))
    if head.spread == 0 or perp == 0:
        return np.inf
    return float(head.contrast_rate() / perp)


def usable_window(array, errors, direction=(1.0, 1.0, 1.0), dt=None, estimator="rotated", rates=None):
    """The usable window of an array of atom heads along a direction of omega (constant rotation, first order).

    Parameters
    ----------
    array : errbudget.Array
    errors : SensorErrors
        With ``atom_head`` (:class:`errbudget.model.atom.AtomHead`) and its ``atoms`` (the projection noise).
    direction : array_like, shape (3,)
        The direction of omega (normalised here).
    dt : float, optional
        The cycle, s (default the head's ``cycle``; the budget of a noise density needs it).
    estimator : str
        An estimator from W.
    rates : array_like, shape (k,), optional
        The rates of the curve, rad/s (default 400 log-spaced rates around the window).

    Returns
    -------
    UsableWindow

    Raises
    ------
    ValueError
        Naming ``errors`` (no atom head, or no atom number), ``direction`` or ``rates``.
    """
    head = getattr(errors, "atom_head", None)
    if head is None or head.atoms is None:
        raise InputError("errors", "the usable window is that of atom heads: give atom_head with its atoms")
    u = as_vector(direction, "direction")
    if not np.linalg.norm(u) > 0:
        raise InputError("direction", "expected a non-zero direction of omega")
    u = u / np.linalg.norm(u)
    dt = head.cycle if dt is None else as_positive(dt, "dt", "s")
    # the rates: from the fringe and the contrast's scales, a decade beyond each
    pos = np.max(np.linalg.norm(array.positions, axis=1))
    scale = np.sqrt(head.a_max / max(pos, 1e-12))
    top = min(scale, head.contrast_rate())
    if rates is None:  # a decade past the top, short of where the budget refuses a washed-out fringe
        rates = np.geomspace(top * 1e-3, min(top * 10.0, 3.5 * head.contrast_rate()), 400)
    rates = np.asarray(rates, float)
    if rates.ndim != 1 or rates.size < 3 or np.any(rates <= 0) or np.any(np.diff(rates) <= 0):
        raise InputError("rates", "expected at least 3 increasing rates > 0, rad/s")
    omega = rates[:, None] * u
    with warnings.catch_warnings():  # the curve runs past the fringe on purpose: no warning per rate
        warnings.simplefilter("ignore")
        cov = covariances_many(array, omega, errors, estimator=estimator, dt=dt)["total"]
    sigma = np.sqrt(np.trace(cov, axis1=1, axis2=2))
    contrast = head.contrast_at(omega, array.directions).min(axis=1)
    W = np.einsum("ni,nj->nij", omega, omega) - np.einsum("ni,ni->n", omega, omega)[:, None, None] * np.eye(3)
    s = np.zeros(3) if errors.specific_force is None else np.asarray(errors.specific_force, float)
    y = np.einsum("nij,ej,ei->ne", W, array.positions, array.directions) + array.directions @ s
    reading = np.max(np.abs(y - np.broadcast_to(head.set_point, (array.n_elements,))), axis=1) / head.a_max
    rel = sigma / rates
    omega_min = _crossing(rates, rel, DOUBTFUL, rising=False)
    omega_range = np.inf if head.hybrid else _range_edge(array, head, u, s)
    omega_contrast = _contrast_edge(array, head, u)
    omega_top = min(omega_range, omega_contrast)
    lo = 0.0 if np.isnan(omega_min) else omega_min
    inside = (rates >= lo) & (rates <= omega_top)
    if inside.any():
        i = int(np.argmin(np.where(inside, sigma, np.inf)))
        j = int(np.argmin(np.where(inside, rel, np.inf)))
        best_rate, best_sigma, best_rel = float(rates[i]), float(sigma[i]), float(rel[j])
    else:
        best_rate = best_sigma = best_rel = np.nan
    edge = omega_top if np.isfinite(omega_top) else rates[-1]
    c_edge = float(head.contrast_at(edge * u, array.directions).min())
    law = np.nan
    if np.isfinite(omega_range) and omega_range <= omega_contrast and rates[0] <= omega_range <= rates[-1]:
        rel_top = float(np.exp(np.interp(np.log(omega_range), np.log(rates), np.log(rel))))
        law = rel_top * head.a_max / head.sigma()
    assumptions = ["constant rotation, first order (linearised budget) in every source; omega_min where sigma/|omega| "
                   f"= {DOUBTFUL:g}; the contrast's edge at C0/e on the worst element; the range at the largest "
                   "reading's distance from its set point"]
    return UsableWindow(u, rates, sigma, contrast, reading, float(omega_min), float(omega_range),
                        float(omega_contrast), c_edge, float(omega_top), best_rate, best_sigma, best_rel, float(law),
                        float(head.sigma()), float(head.a_max), bool(lo < omega_top), assumptions)
