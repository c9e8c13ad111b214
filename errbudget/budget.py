"""The linearised error budget: every error source propagated to omega_hat.

``budget(array, omega, errors)`` evaluates the compiled Jacobians of
:mod:`errbudget.compiled` at one configuration and turns each error source of
:class:`errbudget.SensorErrors` into a covariance (random sources) or an offset
(systematic ones) of ``omega_hat - omega``, to first order:

``white noise``
    ``J_noise diag(sigma^2 / n_avg) J_noise^T``: white noise per sample, averaged over
    ``average`` samples (``n_avg``; the Allan deviation of white noise falls the same
    way, ``sigma(tau) = sigma(tau0) sqrt(tau0/tau)``, :mod:`errbudget.allan`).
``bias drift``
    After ``duration`` T the bias of head k is ``(rate T + walk sqrt(T) z_k) u_k``. For
    given directions (``'worst'``, ``'same'`` or an array) the ramp is an offset
    ``J_bias vec(rate T u)``, the walk a covariance; for ``'random'`` directions both
    are covariances with ``E[u u^T] = I/3``. Without ``duration`` the row is left out
    (stated in :attr:`Budget.assumptions`).
``position error``
    ``delta_r`` along random unit directions: ``delta_r^2/3 J_pos J_pos^T``; given
    directions: an offset.
``misalignment``
    ``theta`` about random axes: ``theta^2/3 J_mis J_mis^T``, with the specific force
    (``specific_force`` minus ``gravity`` at t = 0) in the Jacobian: this is where
    gravity enters. Given axes: an offset.

A :class:`Budget` is data: typed :class:`BudgetRow` rows sorted by size, the total
second moment ``sum_i cov_i + m m^T`` (``m`` the vector sum of the offsets), and
renderings (:meth:`Budget.to_text`, :meth:`Budget.to_markdown`) kept apart from it.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ._validate import as_int, as_positive, as_vector
from .compiled import CompiledArray
from .geometry import check_array
from .sensors import DAY, SensorErrors

__all__ = ["Budget", "BudgetRow", "budget", "compiled_for", "covariances_many", "mean_norm"]

_CACHE = {}


def compiled_for(array, estimator="rotated"):
    """The :class:`errbudget.compiled.CompiledArray` of an array, built once per geometry."""
    key = (array.positions.tobytes(), array.directions.tobytes(), array.sensor.tobytes(), estimator)
    c = _CACHE.get(key)
    if c is None:
        c = _CACHE[key] = CompiledArray(array, estimator)
    return c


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
        """The row of a source key (KeyError if absent)."""
        for r in self.rows:
            if r.source == source:
                return r
        raise KeyError(source)

    def to_text(self):
        """A plain-text table."""
        head = f"{'source':<50} {'size':>14} {'kind':>10} {'x':>10} {'y':>10} {'z':>10} {'||.||':>10} {'share':>7}"
        lines = [f"error budget at |omega| = {np.linalg.norm(self.omega):.4g} rad/s (rad/s, rms)", head,
                 "-" * len(head)]
        for r in self.rows:
            lines.append(f"{r.label:<50} {r.size:>9.3g} {r.unit:<4} {r.kind:>10} {r.rms[0]:>10.3e} {r.rms[1]:>10.3e} "
                         f"{r.rms[2]:>10.3e} {r.rms_norm:>10.3e} {100 * r.share:>6.1f}%")
        d = np.sqrt(np.diag(self.covariance))
        lines.append(f"{'total (root sum square)':<50} {'':>14} {'':>10} {d[0]:>10.3e} {d[1]:>10.3e} {d[2]:>10.3e} "
                     f"{self.total_rms:>10.3e}")
        lines += ["note: " + a for a in self.assumptions]
        return "\n".join(lines)

    def to_markdown(self):
        """A Markdown table."""
        lines = [f"Error budget at |omega| = {np.linalg.norm(self.omega):.4g} rad/s (rms, rad/s)", "",
                 "| source | size | kind | x | y | z | norm | share |", "|---|---|---|---|---|---|---|---|"]
        for r in self.rows:
            lines.append(f"| {r.label} | {r.size:.3g} {r.unit} | {r.kind} | {r.rms[0]:.3e} | {r.rms[1]:.3e} | "
                         f"{r.rms[2]:.3e} | {r.rms_norm:.3e} | {100 * r.share:.1f} % |")
        d = np.sqrt(np.diag(self.covariance))
        lines.append(f"| **total** | | | {d[0]:.3e} | {d[1]:.3e} | {d[2]:.3e} | **{self.total_rms:.3e}** | |")
        lines += [""] + [f"- {a}" for a in self.assumptions]
        return "\n".join(lines)


def _row(source, label, size, unit, kind, cov, offset):
    rms = np.sqrt(np.clip(np.diag(cov), 0, None))
    norm = float(np.sqrt(max(np.trace(cov), 0.0)))
    return dict(source=source, label=label, size=float(size), unit=unit, kind=kind, rms=rms, rms_norm=norm,
                sensitivity=norm / size if size > 0 else 0.0, covariance=cov, offset=offset)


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
    check_array(array)
    if not isinstance(errors, SensorErrors):
        raise TypeError(f"errors: expected SensorErrors, got {type(errors).__name__}")
    w = as_vector(omega, "omega")
    if np.linalg.norm(w) == 0:
        raise ValueError("omega: |omega| = 0; a budget needs a non-zero angular velocity")
    al = np.zeros(3) if alpha is None else as_vector(alpha, "alpha")
    average = as_int(average, "average", minimum=1)
    if duration is not None:
        duration = as_positive(duration, "duration", "s")
    comp = compiled_for(array, estimator)
    s_force = np.zeros(3) if errors.specific_force is None else errors.specific_force
    if errors.gravity is not None:
        s_force = s_force - errors.gravity  # body = world frame at t = 0
    _, J = comp.jacobians(w, al, s_force)
    S = array.n_sensors
    rows, assumptions = [], []
    real = errors.realize(array, np.random.default_rng(0), errors.worst_axis_for(array, w, estimator))
    if errors.noise is not None and np.any(real.sigma > 0):
        Jn = J["noise"]
        cov = Jn @ np.diag(real.sigma**2 / average) @ Jn.T
        sig = float(np.sqrt(np.mean(real.sigma**2)))
        label = "white noise" + (f" (mean of {average} samples)" if average > 1 else " (one sample)")
        rows.append(_row("noise", label, sig, "m/s^2", "random", cov, np.zeros(3)))
    if errors.bias is not None:
        if duration is None:
            assumptions.append("bias drift left out: give duration (s) to include it")
        else:
            Jb = J["bias"]
            beta = errors.bias.rate * duration
            wsd = errors.bias.walk * np.sqrt(duration)
            random_dirs = isinstance(errors.bias.direction, str) and errors.bias.direction == "random"
            if random_dirs:
                if beta > 0:
                    rows.append(_row("bias", f"bias drift, random directions, T = {duration:g} s", beta, "m/s^2",
                                     "random", beta**2 / 3 * Jb @ Jb.T, np.zeros(3)))
                walk_cov = wsd**2 / 3 * Jb @ Jb.T
            else:
                u = real.bias_directions.reshape(-1)
                m = Jb @ (beta * u)
                if beta > 0:
                    rows.append(_row("bias", f"bias drift ({errors.bias.direction}), T = {duration:g} s", beta,
                                     "m/s^2", "systematic", np.outer(m, m), m))
                cols = np.stack([Jb[:, 3 * k:3 * k + 3] @ real.bias_directions[k] for k in range(S)], axis=1)
                walk_cov = wsd**2 * cols @ cols.T
            if wsd > 0:
                rows.append(_row("bias_walk", f"bias random walk, T = {duration:g} s", wsd, "m/s^2", "random",
                                 walk_cov, np.zeros(3)))
            assumptions.append(f"bias: drift {errors.bias.rate * DAY:.3g} m/s^2/day over T = {duration:g} s "
                               "from zero, as in the simulator")
    if errors.position_error > 0:
        Jp = J["position"]
        dr = errors.position_error
        if isinstance(errors.position_directions, str):
            rows.append(_row("position", "position error, random directions", dr, "m", "random",
                             dr**2 / 3 * Jp @ Jp.T, np.zeros(3)))
        else:
            m = Jp @ real.position_offsets.reshape(-1)
            rows.append(_row("position", "position error, given directions", dr, "m", "systematic", np.outer(m, m), m))
    if errors.misalignment > 0:
        Jm = J["misalignment"]
        th = errors.misalignment
        extra = f", with |s| = {np.linalg.norm(s_force):.3g} m/s^2" if np.any(s_force != 0) else ""
        if isinstance(errors.misalignment_axes, str):
            rows.append(_row("misalignment", "misalignment, random axes" + extra, th, "rad", "random",
                             th**2 / 3 * Jm @ Jm.T, np.zeros(3)))
        else:
            axes = np.asarray(errors.misalignment_axes, float)
            axes = axes / np.linalg.norm(axes, axis=1, keepdims=True)
            m = Jm @ (th * axes).reshape(-1)
            rows.append(_row("misalignment", "misalignment, given axes" + extra, th, "rad", "systematic",
                             np.outer(m, m), m))
    if not rows:
        assumptions.append("no error source given")
    offset = sum((r["offset"] for r in rows), np.zeros(3))
    cov = sum((r["covariance"] for r in rows if r["kind"] == "random"), np.zeros((3, 3))) + np.outer(offset, offset)
    total_ms = sum(np.trace(r["covariance"]) for r in rows)
    out = [BudgetRow(**r, share=float(np.trace(r["covariance"]) / total_ms) if total_ms > 0 else 0.0) for r in rows]
    out.sort(key=lambda r: -r.rms_norm)
    assumptions.append("first order in every source; prior = the true omega; shares are of the sum of the rows' "
                       "mean squares (systematic offsets add as vectors in the total)")
    return Budget(out, cov, offset, float(np.sqrt(np.trace(cov))), w, assumptions)


def covariances_many(array, omega, errors, alpha=None, estimator="rotated", average=1):
    """The random rows of :func:`budget` for many configurations at once (vectorised).

    Parameters
    ----------
    array : errbudget.Array
    omega : array_like, shape (n, 3)
        rad/s.
    errors : SensorErrors
        White noise, and position error / misalignment with random directions (the
        sources whose covariance needs no duration or direction set).
    alpha : array_like, shape (n, 3) or (3,), optional
    estimator : str
    average : int

    Returns
    -------
    dict of ndarray, each (n, 3, 3)
        ``'noise'``, ``'position'``, ``'misalignment'`` (those present) and
        ``'total'``, rad^2/s^2.
    """
    comp = compiled_for(array, estimator)
    s = np.zeros(3) if errors.specific_force is None else errors.specific_force
    if errors.gravity is not None:
        s = s - errors.gravity
    _, J = comp.jacobians_many(omega, alpha, s)
    out = {}
    if errors.noise is not None:
        sig2 = np.broadcast_to(np.asarray(errors.noise, float) ** 2 / average, (array.n_elements,))
        Jn = J["noise"]
        out["noise"] = np.einsum("nie,e,nje->nij", Jn, sig2, Jn)
    if errors.position_error > 0:
        Jp = J["position"]
        out["position"] = errors.position_error**2 / 3 * np.einsum("nik,njk->nij", Jp, Jp)
    if errors.misalignment > 0:
        Jm = J["misalignment"]
        out["misalignment"] = errors.misalignment**2 / 3 * np.einsum("nik,njk->nij", Jm, Jm)
    out["total"] = sum(out.values())
    return out
