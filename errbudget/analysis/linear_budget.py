"""The linearised error budget: every error source propagated to omega_hat.

``budget(array, omega, errors)`` evaluates the compiled Jacobians of
:mod:`errbudget.analysis.compiled` at one configuration and asks each error-source
record of :data:`errbudget.model.sources.SOURCES` that is switched on for its rows
(:meth:`~errbudget.model.sources.Source.moments`): a covariance (random sources) or
an offset (systematic ones) of ``omega_hat - omega``, to first order. Today:

``white noise``
    ``J_noise diag(sigma^2 / n_avg) J_noise^T``: white noise per sample, averaged over
    ``average`` samples (``n_avg``; the Allan deviation of white noise falls the same
    way, ``sigma(tau) = sigma(tau0) sqrt(tau0/tau)``, :mod:`errbudget.analysis.allan`).
``bias drift``
    After ``duration`` T the bias of head k is ``(rate T + walk sqrt(T) z_k) u_k``. For
    given directions (``'worst'``, ``'same'`` or an array) the ramp is an offset
    ``J_bias vec(rate T u)``, the walk a covariance; for ``'random'`` directions both
    are covariances with ``E[u u^T] = I/3``. Without ``duration`` the row is left out
    (stated in :attr:`Budget.assumptions`).
``position error``, ``misalignment``
    ``delta_r`` (``theta``) along random unit directions (axes):
    ``delta_r^2/3 J J^T``; given directions (axes): an offset. The misalignment's
    Jacobian holds the specific force (``specific_force`` minus ``gravity`` at t = 0):
    this is where gravity enters.
``scale factor``
    ``kappa^2 J_sf J_sf^T`` for independent per-element errors of rms ``kappa``.

A :class:`Budget` is data: typed :class:`BudgetRow` rows sorted by size and the total
second moment ``sum_i cov_i + m m^T`` (``m`` the vector sum of the offsets);
:mod:`errbudget.report.tables` renders it. :func:`covariances_many` is the same
computation for many configurations at once (one code path: :func:`budget` is its
n = 1 case with labels).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._validate import as_int, as_positive, as_vector, as_vectors
from ..model.geometry import check_array
from ..model.sources import SensorErrors
from .compiled import compiled_for
from .sensitivity import worst_axis_for

__all__ = ["Budget", "BudgetRow", "budget", "cov_factor", "covariances_many", "mean_norm"]


def mean_norm(mean, cov, n=1 << 14, seed=20261213):
    """``E ||x||`` for ``x ~ N(mean, cov)`` in 3-D, by seeded sampling of the Gaussian.

    Parameters
    ----------
    mean : array_like, shape (..., 3)
    cov : array_like, shape (..., 3, 3)
    n : int
        Draws per Gaussian; each Gaussian of a stack gets its own draws (antithetic
        pairs), so errors average out over a stack. Relative error ~0.4/sqrt(n) for one
        Gaussian.
    seed : int
        Fixes the draws: the same inputs give the same numbers.

    Returns
    -------
    ndarray, shape (...)
    """
    mean = np.asarray(mean, float)
    L = cov_factor(cov)
    batch = np.broadcast_shapes(mean.shape[:-1], L.shape[:-2])
    z = np.random.default_rng(seed).standard_normal(batch + (n // 2, 3))
    x = np.matmul(z, np.swapaxes(np.broadcast_to(L, batch + (3, 3)), -1, -2))  # rows L z
    m = np.broadcast_to(mean, batch + (3,))[..., None, :]
    # antithetic pairs m + Lz and m - Lz
    return 0.5 * (np.sqrt(((m + x) ** 2).sum(-1)).mean(-1) + np.sqrt(((m - x) ** 2).sum(-1)).mean(-1))


def cov_factor(cov):
    """A square root L of covariance matrices (``L L^T = cov``), valid when rank deficient.

    Parameters
    ----------
    cov : array_like, shape (..., 3, 3)

    Returns
    -------
    ndarray, shape (..., 3, 3)
    """
    vals, vecs = np.linalg.eigh(np.asarray(cov, float))
    return vecs * np.sqrt(np.clip(vals, 0, None))[..., None, :]


@dataclass(frozen=True)
class BudgetRow:
    """One error source of a :class:`Budget`.

    Attributes
    ----------
    source : str
        Key: ``'noise'``, ``'bias'``, ``'bias_walk'``, ``'position'``, ``'misalignment'``.
    label : str
        For people.
    size : float
        The source's size (sigma, drift after T, delta_r, theta).
    unit : str
        Unit of ``size``.
    kind : str
        ``'random'`` (a covariance) or ``'systematic'`` (an offset).
    rms : ndarray, shape (3,)
        Contribution to each component of omega_hat - omega (rms, or the offset's
        magnitude), rad/s.
    rms_norm : float
        ``sqrt(sum rms^2)``: contribution to ``||omega_hat - omega||`` (rms), rad/s.
    sensitivity : float
        ``rms_norm / size``: rad/s per unit of size.
    share : float
        This row's mean square over the sum of all rows' mean squares.
    covariance : ndarray, shape (3, 3)
        Its second moment (covariance, or offset outer product), rad^2/s^2.
    offset : ndarray, shape (3,)
        The systematic offset (zero for random rows), rad/s.
    """

    source: str
    label: str
    size: float
    unit: str
    kind: str
    rms: np.ndarray
    rms_norm: float
    sensitivity: float
    share: float
    covariance: np.ndarray = field(repr=False)
    offset: np.ndarray = field(repr=False)


@dataclass
class Budget:
    """A linearised error budget of omega_hat at one configuration.

    Attributes
    ----------
    rows : list of BudgetRow
        Sorted, largest first.
    covariance : ndarray, shape (3, 3)
        Total second moment of omega_hat - omega: the random covariances plus
        ``m m^T`` for the summed offset m, rad^2/s^2.
    offset : ndarray, shape (3,)
        Sum of the systematic offsets, rad/s.
    total_rms : float
        ``sqrt(trace(covariance))``, rad/s.
    omega : ndarray, shape (3,)
    assumptions : list of str
    """

    rows: list
    covariance: np.ndarray
    offset: np.ndarray
    total_rms: float
    omega: np.ndarray
    assumptions: list

    @property
    def random_covariance(self):
        """Covariance of the random rows only, rad^2/s^2."""
        return self.covariance - np.outer(self.offset, self.offset)

    def mean_error_norm(self):
        """``E ||omega_hat - omega||`` for the Gaussian with this offset and covariance, rad/s."""
        return float(mean_norm(self.offset, self.random_covariance))

    def row(self, source):
        """The row of a source key (KeyError if absent).

        Parameters
        ----------
        source : str
            ``'noise'``, ``'bias'``, ``'bias_walk'``, ``'position'``, ``'misalignment'``,
            ``'scale_factor'``.
        """
        for r in self.rows:
            if r.source == source:
                return r
        raise KeyError(source)


def _moments(array, omega, errors, alpha, estimator, average, duration):
    """The rows of every active source for n configurations, and the assumptions stated."""
    check_array(array)
    if not isinstance(errors, SensorErrors):
        raise TypeError(f"errors: expected SensorErrors, got {type(errors).__name__}")
    w = as_vectors(omega, "omega").reshape(-1, 3)
    if np.any(np.linalg.norm(w, axis=1) == 0):
        raise ValueError("omega: |omega| = 0; a budget needs a non-zero angular velocity")
    n = len(w)
    al = np.zeros((n, 3)) if alpha is None else np.broadcast_to(as_vectors(alpha, "alpha"), (n, 3))
    average = as_int(average, "average", minimum=1)
    if duration is not None:
        duration = as_positive(duration, "duration", "s")
    comp = compiled_for(array, estimator)  # checks the estimator and the array's mode
    s_force = np.zeros(3) if errors.specific_force is None else errors.specific_force
    if errors.gravity is not None:
        s_force = s_force - errors.gravity  # body = world frame at t = 0
    _, J = comp.jacobians_many(w, al, s_force)
    worst = worst_axis_for(errors, array, w, estimator)
    real = errors.realize(array, np.random.default_rng(0), None if worst is None else worst[0])
    ctx = {"average": average, "duration": duration, "worst_axes": worst, "array": array, "s_force": s_force,
           "assumptions": []}
    rows = []
    for src in errors.active_sources():
        if src.name in J:
            rows += src.moments(errors, real.values, J[src.name], ctx)
    return w, rows, ctx["assumptions"]


def _total(rows, n):
    offset = sum((r["offset"] for r in rows), np.zeros((n, 3)))
    cov = sum((r["covariance"] for r in rows if r["kind"] == "random"), np.zeros((n, 3, 3)))
    return cov + np.einsum("ni,nj->nij", offset, offset), offset


def budget(array, omega, errors, alpha=None, estimator="rotated", average=1, duration=None):
    """Linearised error budget of omega_hat for one configuration.

    Parameters
    ----------
    array : errbudget.Array
    omega : array_like, shape (3,)
        Angular velocity, rad/s (non-zero).
    errors : SensorErrors
        The sources; each present one becomes a row.
    alpha : array_like, shape (3,), optional
        Angular acceleration, rad/s^2 (default 0).
    estimator : {'rotated', 'naive', 'nullspace'}
    average : int
        White noise averaged over this many samples (default 1: one sample).
    duration : float, optional
        Time since the biases were zero, s (needed for a bias-drift row).

    Returns
    -------
    Budget

    Raises
    ------
    ValueError
        Naming the parameter: |omega| = 0, non-finite values, negative sizes (from
        SensorErrors), an unknown estimator.

    Examples
    --------
    >>> import errbudget as eb
    >>> b = eb.budget(eb.Array.paper(1.0), [0.5, 0.5, 0.5], eb.SensorErrors.paper(), duration=86400.0)
    >>> [r.source for r in b.rows]
    ['noise', 'bias']
    """
    w, rows, assumptions = _moments(array, as_vector(omega, "omega"), errors, alpha, estimator, average, duration)
    if not rows:
        assumptions.append("no error source given")
    cov, offset = _total(rows, 1)
    total_ms = sum(float(np.trace(r["covariance"][0])) for r in rows)
    out = []
    for r in rows:
        c = r["covariance"][0]
        norm = float(np.sqrt(max(np.trace(c), 0.0)))
        out.append(BudgetRow(r["source"], r["label"], r["size"], r["unit"], r["kind"],
                             np.sqrt(np.clip(np.diag(c), 0, None)), norm, norm / r["size"] if r["size"] > 0 else 0.0,
                             float(np.trace(c) / total_ms) if total_ms > 0 else 0.0, c, r["offset"][0]))
    out.sort(key=lambda r: -r.rms_norm)
    assumptions.append("first order in every source; prior = the true omega; shares are of the sum of the rows' "
                       "mean squares (systematic offsets add as vectors in the total)")
    return Budget(out, cov[0], offset[0], float(np.sqrt(np.trace(cov[0]))), w[0], assumptions)


def covariances_many(array, omega, errors, alpha=None, estimator="rotated", average=1, duration=None):
    """The budget's second moments for many configurations at once (vectorised).

    The same rows as :func:`budget` (one code path), without labels.

    Parameters
    ----------
    array : errbudget.Array
    omega : array_like, shape (n, 3)
        rad/s (non-zero).
    errors : SensorErrors
    alpha : array_like, shape (n, 3) or (3,), optional
        rad/s^2.
    estimator : {'rotated', 'naive', 'nullspace'}
    average : int
        White noise averaged over this many samples.
    duration : float, optional
        Time since the biases were zero, s (bias rows need it).

    Returns
    -------
    dict of ndarray
        For each row of :func:`budget` (``'noise'``, ``'bias'``, ``'bias_walk'``,
        ``'position'``, ``'misalignment'``, ``'scale_factor'``, those present) its
        second moment, shape (n, 3, 3) (the covariance of a random row, ``m m^T`` of a
        systematic one), rad^2/s^2; ``'total'`` (n, 3, 3), the random covariances plus
        the outer product of the summed offsets (zeros when no source is on); and
        ``'offset'`` (n, 3), the summed systematic offset, rad/s.
    """
    w, rows, _ = _moments(array, omega, errors, alpha, estimator, average, duration)
    out = {r["source"]: r["covariance"] for r in rows}
    out["total"], out["offset"] = _total(rows, len(w))
    return out
