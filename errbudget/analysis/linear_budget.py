"""The linearised error budget: every error source propagated to omega_hat.

``budget(array, omega, errors)`` evaluates the compiled Jacobians of
:mod:`errbudget.analysis.compiled` at one configuration and asks each error-source
record of :data:`errbudget.model.sources.SOURCES` that is switched on for its rows
(:meth:`~errbudget.model.sources.Source.moments`): a covariance (random sources) or
an offset (systematic ones) of ``omega_hat - omega``, to first order. A random source of
covariance ``Sigma`` on its block gives ``J Sigma J^T``, ``J`` the Jacobian of omega_hat with
respect to the block; a systematic one along given directions (or axes) the offset
``J delta``, and along random ones a covariance (``E[u u^T] = I/3``). Which sources there
are, and which inputs each row needs (``average`` for white noise, ``duration`` or ``dt``
for the bias drift and some noise processes: a row that cannot be formed is left out and
said so in :attr:`Budget.assumptions`), is each record's: the sources are listed, generated from
:data:`~errbudget.model.sources.SOURCES`, in the documentation's theory pages
(:doc:`/theory/sources`). The misalignment's rows hold the specific force (``specific_force``
minus ``gravity`` at t = 0): this is where gravity enters.

Where the linearisation is singular the budget is refused (a ValueError naming
``omega``, with the reason and the index of the configuration), never NaN: the naive
estimator's ``sqrt(M_ii)`` has an infinite slope where a component of omega is zero;
the nine-single-axis (``'offdiag'``) completion of M divides by ``omega_j omega_k``;
``|omega|^2`` beyond the float range. The Monte Carlo (:func:`errbudget.ensemble`)
gives the error there. A row whose second moment overflows (sizes near the float
range) is refused too, naming ``errors`` (or ``duration`` for the bias rows).

A :class:`Budget` is data: typed :class:`BudgetRow` rows sorted by size and the total
second moment ``sum_i cov_i + m m^T`` (``m`` the vector sum of the offsets);
:mod:`errbudget.report.tables` renders it. :func:`covariances_many` is the same
computation for many configurations at once (one code path: :func:`budget` is its
n = 1 case with labels).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit

from ..errors import InputError, InputTypeError
from .._validate import (DOUBTFUL, LinearisationWarning, as_array, as_int, as_positive, as_seed, as_vector, as_vectors,
                         check_memory, warn_validity)
from ..estimation.base import Estimator
from ..estimation.registry import ESTIMATORS, W_METHODS
from ..model.geometry import check_array
from ..model.noise import check_time
from ..model.sources import SensorErrors
from .compiled import compiled_for
from .sensitivity import worst_axis_for

__all__ = ["DOUBTFUL", "Budget", "BudgetRow", "MeanNorm", "NoSuchRow", "budget", "cov_factor", "covariances_many",
           "linearisation_text", "mean_norm"]

# DOUBTFUL (errbudget._validate, its one home): a budget whose rms error exceeds this fraction of |omega|
# warns (LinearisationWarning) and says in its assumptions that first order is doubtful


def mean_norm(mean, cov, n=1 << 14, seed=20261213):
    """``E ||x||`` for ``x ~ N(mean, cov)`` in 3-D, by seeded sampling of the Gaussian.

    ``MeanNorm(cov, n, seed, batch)(mean)`` with ``batch`` the broadcast of the two
    stacks: for many means with the same covariances and draws, build a
    :class:`MeanNorm` once.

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
        In the unit of ``mean`` (the draws are taken on a power-of-two scale per
        Gaussian, exact, so values near the float range neither overflow nor underflow).
    """
    mean = as_array(mean, "mean")
    if mean.ndim == 0 or mean.shape[-1] != 3:
        raise InputError("mean", f"expected shape (..., 3), got {mean.shape}")
    L = cov_factor(cov)
    try:
        batch = np.broadcast_shapes(mean.shape[:-1], L.shape[:-2])
    except ValueError:
        raise InputError("cov", f"expected a stack (..., 3, 3) matching mean {mean.shape}, got {L.shape}") from None
    return MeanNorm(L, n, seed, batch, factored=True)(mean)


class MeanNorm:
    """``E ||m + x||``, ``x ~ N(0, cov)``, for many means m with the same covariances and draws.

    The draws (``n/2`` antithetic pairs per Gaussian from ``seed``) and their product
    with the factor of ``cov`` are made once; each call then costs one fused pass over
    them (numba). A call gives exactly what :func:`mean_norm` gives for the same
    ``mean``, ``cov``, ``n`` and ``seed`` (it is that function's one code path).

    Parameters
    ----------
    cov : array_like, shape (..., 3, 3)
        Covariances (or their factors L with ``factored=True``).
    n : int
        Draws per Gaussian (at least 2).
    seed : int
    batch : tuple of int, optional
        The stack of Gaussians (default ``cov``'s); ``cov`` must broadcast to it.
    factored : bool
        ``cov`` is already :func:`cov_factor`'s L.

    Notes
    -----
    Each Gaussian is evaluated on the power-of-two scale of its largest entry of L or
    of its mean (exact), so values near the float range neither overflow nor underflow.
    The draws take ``8 * 3 * n/2`` bytes per Gaussian (checked against the memory limit).
    """

    def __init__(self, cov, n=1 << 14, seed=20261213, batch=None, factored=False):
        L = as_array(cov, "cov") if factored else cov_factor(cov)
        if L.ndim < 2 or L.shape[-2:] != (3, 3):
            raise InputError("cov", f"expected shape (..., 3, 3), got {L.shape}")
        n = as_int(n, "n", minimum=2)
        batch = L.shape[:-2] if batch is None else tuple(batch)
        try:
            Lb = np.broadcast_to(L, batch + (3, 3))
        except ValueError:
            raise InputError("cov", f"expected a stack (..., 3, 3) broadcasting to {batch}, got {L.shape}") from None
        check_memory(8.0 * 4 * max(int(np.prod(batch)), 1) * (n // 2) * 3, "n", f"{n} draws per Gaussian")
        rng = np.random.default_rng(as_seed(seed))
        self.batch, self.n = batch, n
        self.big = np.max(np.abs(Lb), axis=(-1, -2))  # (batch)
        self.e = self._exponent(self.big)
        z = rng.standard_normal(batch + (n // 2, 3))
        # rows L z on the scale of L alone (a call rescales them by a power of two, exact), stored as
        # (batch, 3, n/2): the fused pass runs along the draws
        x = np.matmul(z, np.swapaxes(Lb * np.ldexp(1.0, -self.e)[..., None, None], -1, -2))
        self.x = np.ascontiguousarray(np.swapaxes(x, -1, -2))

    @staticmethod
    def _exponent(big):
        return np.clip(np.where(big > 0, np.frexp(big)[1], 0), -1021, 1021)

    def __call__(self, mean):
        """``E ||mean + x||``.

        Parameters
        ----------
        mean : array_like, shape (..., 3)
            Broadcasting to the sampler's batch.

        Returns
        -------
        ndarray, shape batch
            In the unit of ``mean``.
        """
        mean = as_array(mean, "mean")
        if mean.ndim == 0 or mean.shape[-1] != 3:
            raise InputError("mean", f"expected shape (..., 3), got {mean.shape}")
        try:
            mb = np.broadcast_to(mean, self.batch + (3,))
        except ValueError:
            raise InputError("mean", f"expected a stack broadcasting to {self.batch + (3,)}, got "
                             f"{mean.shape}") from None
        e = self._exponent(np.maximum(self.big, np.max(np.abs(mb), axis=-1)))
        m = mb * np.ldexp(1.0, -e)[..., None]
        f = np.ldexp(1.0, self.e - e)  # <= 1: the draws' rescaling, a power of two
        k = self.x.shape[-1]
        plus, minus = _antithetic_norms(self.x.reshape(-1, 3, k), np.ascontiguousarray(m.reshape(-1, 3)),
                                        np.ascontiguousarray(f.reshape(-1)))
        r = 0.5 * (plus.mean(-1) + minus.mean(-1))
        with np.errstate(over="ignore"):
            out = np.ldexp(r.reshape(self.batch), e)
        if not np.all(np.isfinite(out)):
            raise InputError("mean", "E ||x|| exceeds the float64 range")
        return out


@njit(cache=True, nogil=True)
def _antithetic_norms(x, m, f):  # pragma: no cover - compiled
    """``|m_b + f_b x_b[:, p]|`` and ``|m_b - f_b x_b[:, p]|``, shape (B, P), for x (B, 3, P), m (B, 3),
    f (B,): the operations of numpy's ``sqrt(((m + x)**2).sum(-1))`` in its order (bit for bit)."""
    B, P = x.shape[0], x.shape[2]
    plus = np.empty((B, P))
    minus = np.empty((B, P))
    for b in range(B):
        m0, m1, m2, fb = m[b, 0], m[b, 1], m[b, 2], f[b]
        X0, X1, X2, pl, mi = x[b, 0], x[b, 1], x[b, 2], plus[b], minus[b]
        for p in range(P):
            x0, x1, x2 = X0[p] * fb, X1[p] * fb, X2[p] * fb
            a0, a1, a2 = m0 + x0, m1 + x1, m2 + x2
            pl[p] = np.sqrt(a0 * a0 + a1 * a1 + a2 * a2)
            a0, a1, a2 = m0 - x0, m1 - x1, m2 - x2
            mi[p] = np.sqrt(a0 * a0 + a1 * a1 + a2 * a2)
    return plus, minus


def cov_factor(cov):
    """A square root L of covariance matrices (``L L^T = cov``), valid when rank deficient.

    Parameters
    ----------
    cov : array_like, shape (..., 3, 3)
        Symmetric (only the lower triangle is read), finite.

    Returns
    -------
    ndarray, shape (..., 3, 3)
        Negative eigenvalues (rounding) are clipped to 0. Factored on a power-of-two
        scale per matrix (exact), so entries near the float range do not overflow.
    """
    c = as_array(cov, "cov")
    if c.ndim < 2 or c.shape[-2:] != (3, 3):
        raise InputError("cov", f"expected shape (..., 3, 3), got {c.shape}")
    big = np.max(np.abs(c), axis=(-1, -2)) if c.size else np.zeros(c.shape[:-2])
    e = np.clip(np.where(big > 0, np.frexp(big)[1], 0), -1020, 1020) & ~1  # even: sqrt(2^-e) = 2^(-e/2)
    vals, vecs = np.linalg.eigh(c * np.ldexp(1.0, -e)[..., None, None])
    return vecs * np.ldexp(np.sqrt(np.clip(vals, 0, None)), (e // 2)[..., None])[..., None, :]


class NoSuchRow(KeyError, ValueError):
    """:meth:`Budget.row` of a source the budget has no row for: a KeyError (a lookup) and a ValueError
    (the errors of the package), whose message names the parameter ``source``."""

    def __str__(self):
        return str(self.args[0]) if self.args else ""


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
        ``sqrt(trace(covariance))``, rad/s: the rms of ``||omega_hat - omega||``, random
        and systematic parts together.
    omega : ndarray, shape (3,)
    assumptions : list of str

    Notes
    -----
    :attr:`relative_error` (``total_rms / |omega|``) and :attr:`linear_valid` give the
    validity of the linearisation as data (:func:`budget` warns with the same figure).
    """

    rows: list
    covariance: np.ndarray
    offset: np.ndarray
    total_rms: float
    omega: np.ndarray
    assumptions: list

    @property
    def relative_error(self):
        """``total_rms / |omega|``: the rms error of omega_hat as a fraction of ``|omega|`` (float, >= 0)."""
        return float(self.total_rms / np.hypot.reduce(self.omega))

    @property
    def linear_valid(self):
        """True when first order holds here: :attr:`relative_error` <= :data:`DOUBTFUL` (10 %)."""
        return bool(self.relative_error <= DOUBTFUL)

    @property
    def random_covariance(self):
        """Covariance of the random rows only, rad^2/s^2."""
        return self.covariance - np.outer(self.offset, self.offset)

    def mean_error_norm(self):
        """``E ||omega_hat - omega||`` for the Gaussian with this offset and covariance, rad/s."""
        return float(mean_norm(self.offset, self.random_covariance))

    def row(self, source):
        """The row of a source key.

        Parameters
        ----------
        source : str
            ``'noise'``, ``'bias'``, ``'bias_walk'``, ``'position'``, ``'misalignment'``,
            ``'scale_factor'``.

        Returns
        -------
        BudgetRow

        Raises
        ------
        NoSuchRow
            (a KeyError and a ValueError) when the budget has no row of that source.
        TypeError
            ``source`` not a string.
        """
        if not isinstance(source, str):
            raise InputTypeError("source", f"expected a source key (a string), got {type(source).__name__} "
                                 f"{source!r:.60}")
        for r in self.rows:
            if r.source == source:
                return r
        raise NoSuchRow(f"source: this budget has no {source!r:.60} row (its rows: "
                        f"{', '.join(r.source for r in self.rows) or 'none'})")


def _singular_reason(w, estimator, mode):
    """Why the linearisation of the record ``estimator`` is not finite at omega = w (3,): a phrase for the error
    message."""
    with np.errstate(over="ignore", under="ignore"):
        w2 = float(np.sum(w * w))
    if not np.isfinite(w2):
        return "|omega|^2 overflows float64 (W holds omega omega^T)"
    if w2 < np.finfo(float).tiny ** 0.5:
        return "|omega|^2 underflows float64 (W holds omega omega^T)"
    small = np.abs(w) <= np.sqrt(np.finfo(float).eps) * np.sqrt(w2)
    if estimator.singular_hint and np.any(small):
        return estimator.singular_hint
    if mode == "offdiag" and np.any(small):
        return ("the nine-single-axis completion of M divides by omega_j omega_k, zero when omega lies on an axis "
                "or in a coordinate plane")
    return _GENERIC


_GENERIC = "the estimator's first-order sensitivity is not finite there"


_J_MAX = 1e150  #: a sensitivity beyond this has a square (a second moment) beyond the float range


def _where(bad, w):
    """'omega = [...]' or 'omega[i] = [...] (k of n configurations, indices ...)' for the indices ``bad``."""
    if len(w) == 1:
        return f"omega = {w[bad[0]].tolist()}"
    return (f"omega[{bad[0]}] = {w[bad[0]].tolist()} ({len(bad)} of {len(w)} configurations, indices "
            f"{bad[:10].tolist()}{' ...' if len(bad) > 10 else ''})")


def _refuse_singular(J, w, estimator, mode):
    """Refuse the configurations where the estimator's Jacobian is not finite: the linearisation is singular.

    Every column of the noise block ``d omega_hat / d y = (d omega_hat / d vec W) P`` carries every NaN
    or inf of the estimator's Jacobian (NaN * 0 and inf * 0 are NaN), so one column is scanned; the
    rest is checked through the rows built on it (:func:`_refuse_overflow`).
    """
    col = J["noise"][:, :, 0]
    if np.isfinite(col).all():
        return
    bad = np.flatnonzero(~np.all(np.isfinite(col), axis=1))
    raise InputError("omega", f"the linearised budget is singular at {_where(bad, w)}: "
                     f"{_singular_reason(w[bad[0]], estimator, mode)}; the Monte Carlo (errbudget.ensemble) "
                     "gives the error there")


def _refuse_overflow(rows, J, w, al, s_force, estimator, mode, duration):
    """Refuse the configurations where a row's second moment or offset is not finite, naming the cause: a
    reading Jacobian beyond the float range (omega, alpha, the specific force), a sensitivity whose square
    overflows (omega near a singular point), or the source's size (errors, or duration for the bias)."""
    with np.errstate(over="ignore", invalid="ignore"):  # a sum overflows only when an entry is near the range
        if all(np.isfinite(r["covariance"].sum()) and np.isfinite(r["offset"].sum()) for r in rows):
            return
    bad = np.zeros(len(w), dtype=bool)
    for r in rows:
        bad |= ~(np.all(np.isfinite(r["covariance"]), axis=(1, 2)) & np.all(np.isfinite(r["offset"]), axis=1))
    if not bad.any():
        return
    idx = np.flatnonzero(bad)
    i = idx[0]
    with np.errstate(invalid="ignore"):
        big = max(float(np.max(np.abs(v[i]), initial=0.0)) for v in J.values())  # NaN/inf when not finite
    if np.isnan(big):  # a NaN of the chain that the scanned column did not carry
        raise InputError("omega", f"the linearised budget is singular at {_where(idx, w)}: "
                         f"{_singular_reason(w[i], estimator, mode)}; the Monte Carlo (errbudget.ensemble) "
                         "gives the error there")
    if not big <= _J_MAX:
        if np.max(np.abs(s_force)) > _J_MAX ** 0.5:
            name, why = "errors", f"the specific force (|s| = {np.hypot.reduce(s_force):.3g} m/s^2)"
        elif np.max(np.abs(al[i])) > _J_MAX ** 0.5:
            name, why = "alpha", f"the angular acceleration (|alpha| = {np.hypot.reduce(al[i]):.3g} rad/s^2)"
        else:
            reason = _singular_reason(w[i], estimator, mode)
            name, why = "omega", (f"|omega| = {np.hypot.reduce(w[i]):.3g} rad/s" if reason == _GENERIC else
                                  f"|omega| = {np.hypot.reduce(w[i]):.3g} rad/s, near a singular point ({reason})")
        raise InputError(name, f"the sensitivity of omega_hat reaches {big:.3g} at {_where(idx, w)}, from {why}: "
                         "the second moments of the budget are beyond the float range")
    r = next(r for r in rows if not (np.all(np.isfinite(r["covariance"][i])) and np.all(np.isfinite(r["offset"][i]))))
    name = "duration" if r["source"].startswith("bias") and duration is not None else "errors"
    raise InputError(name, f"the {r['label']!r} row overflows float64 (size {r['size']:.3g} {r['unit']}, at "
                     f"{_where(idx, w)}); its second moment is beyond the float range")


def _moments(array, omega, errors, alpha, estimator, average, duration, dt=None, single=False):
    """The rows of every active source for n configurations, and the assumptions stated: the checks of
    :func:`budget` (``single``: omega of shape (3,)) and :func:`covariances_many`, made once; what it calls trusts
    them."""
    w = as_vector(omega, "omega") if single else None  # in the order budget() has always checked them
    check_array(array)
    if not isinstance(errors, SensorErrors):
        raise InputTypeError("errors", f"expected SensorErrors, got {type(errors).__name__}")
    w = (as_vectors(omega, "omega") if w is None else w).reshape(-1, 3)
    n = len(w)
    # a bound on the peak of the rows and Jacobians of n configurations, 256 (8 + E) bytes each (its measure:
    # docs/theory/estimation_notes.rst)
    check_memory(256.0 * (8 + array.n_elements) * n, "omega", f"the budgets of {n:.4g} configurations of "
                 f"{array.n_elements} elements", hint="pass omega in batches")
    if n == 0:
        raise InputError("omega", "expected at least one configuration, got shape (0, 3)")
    if np.any(np.all(w == 0, axis=1)):
        i = int(np.flatnonzero(np.all(w == 0, axis=1))[0])
        raise InputError("omega", f"|omega| = 0{'' if n == 1 else f' at index {i}'}; a budget needs a non-zero "
                         "angular velocity")
    if alpha is None:
        al = np.zeros((n, 3))
    else:
        al = as_vectors(alpha, "alpha")
        if al.ndim == 2 and len(al) != n:
            raise InputError("alpha", f"expected shape (3,) or ({n}, 3) (one per omega), got {al.shape}")
        al = np.broadcast_to(al, (n, 3))
    average = as_int(average, "average", minimum=1)
    if duration is not None:  # at most TAU_LIMIT, as the processes' second moments take
        duration = check_time(as_positive(duration, "duration", "s"), "duration")
    if dt is not None:
        dt = as_positive(dt, "dt", "s")
    if not (isinstance(estimator, str) or isinstance(estimator, Estimator) and estimator.linearisation == "jacobian"):
        raise InputTypeError("estimator", f"expected a name (one of {', '.join(W_METHODS)}) or a WEstimator, got "
                        f"{type(estimator).__name__} {estimator!r:.60}")
    comp = compiled_for(array, estimator)  # checks the estimator and the array's mode
    record = comp.record  # its singular points named in messages
    s_force = np.zeros(3) if errors.specific_force is None else errors.specific_force
    if errors.gravity is not None:
        s_force = s_force - errors.gravity  # body = world frame at t = 0
    # the blocks of the sources switched on (and the noise block, which carries the estimator's singular points)
    blocks = {"noise"}.union(*(src.budget_blocks() for src in errors.active_sources()))
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):  # a singular linearisation: refused below
        _, J = comp.jacobians_many(w, al, s_force, blocks=blocks, checked=True)
    _refuse_singular(J, w, record, array.mode)
    worst = worst_axis_for(errors, array, w, estimator, checked=True)
    real = errors.realize(array, np.random.default_rng(0), None if worst is None else worst[0])
    ctx = {"average": average, "duration": duration, "dt": dt, "worst_axes": worst, "array": array,
           "s_force": s_force, "blocks": J, "omega": w, "alpha": al, "assumptions": []}
    rows = []
    with np.errstate(over="ignore", invalid="ignore"):  # an overflowing row is refused just below
        for src in errors.active_sources():  # a process without a block of its own reads ctx['blocks']
            rows += src.moments(errors, real.values, J.get(src.name), ctx)
    _refuse_overflow(rows, J, w, al, s_force, record, array.mode, duration)
    return w, rows, ctx["assumptions"]


def _total(rows, n):
    offset = sum((r["offset"] for r in rows), np.zeros((n, 3)))
    cov = sum((r["covariance"] for r in rows if r["kind"] == "random"), np.zeros((n, 3, 3)))
    with np.errstate(over="ignore", invalid="ignore"):
        total = cov + np.einsum("ni,nj->nij", offset, offset)
        ok = np.isfinite(total.sum()) or np.all(np.isfinite(total))
    if not ok:
        raise InputError("errors", "the total second moment of the rows overflows float64 (sizes near the float "
                         "range)")
    return total, offset


def budget(array, omega, errors, alpha=None, estimator="rotated", average=1, duration=None, dt=None):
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
    estimator : {'rotated', 'naive', 'nullspace', 'nullspace_trace', 'fused'} or WEstimator
        A name, or an estimator from W (``'rotated'`` with a frame angle). For the fused
        filter the budget is its steady state for a constant rotation (the discrete
        Riccati equation, :func:`errbudget.estimation.fusion.steady_state`): one white-noise
        row; it needs ``dt``, and the other sources are left out (stated in the assumptions).
    average : int
        White noise averaged over this many samples (default 1: one sample).
    duration : float, optional
        Time since the biases were zero, s (> 0, at most :data:`errbudget.model.noise.TAU_LIMIT`): needed for a
        bias-drift and a random-walk row (without it they are left out, and :attr:`Budget.assumptions` says so).
    dt : float, optional
        Sample interval, s: needed for white noise given as a density
        (``noise_density``) and for quantisation (left out without it, said
        so in the assumptions).

    Returns
    -------
    Budget

    Raises
    ------
    ValueError
        Naming the parameter: |omega| = 0, non-finite values, negative sizes (from
        SensorErrors), an unknown estimator; ``omega`` where the linearisation is
        singular (the naive estimator with a zero component of omega, the
        nine-single-axis layout with omega in a coordinate plane, ``|omega|^2``
        beyond the float range: use :func:`errbudget.ensemble` there); ``errors``,
        ``duration`` or ``alpha`` when a second moment overflows.
    TypeError
        ``estimator`` not a string, ``errors`` not a SensorErrors, a parameter of the
        wrong type.

    Warns
    -----
    LinearisationWarning
        When the total rms error (:attr:`Budget.total_rms`, random and systematic
        parts) exceeds :data:`DOUBTFUL` (10 %) of ``|omega|``: the estimator's
        second-order terms are then no longer small and the figures are not the
        estimator's; the budget's :attr:`~Budget.assumptions` carry the same line and
        :attr:`Budget.linear_valid` is False.

    Examples
    --------
    >>> import errbudget as eb
    >>> b = eb.budget(eb.Array.paper(1.0), [0.5, 0.5, 0.5], eb.SensorErrors.paper(), duration=86400.0)
    >>> [r.source for r in b.rows]
    ['noise', 'bias']
    """
    record = ESTIMATORS.get(estimator) if isinstance(estimator, str) else estimator
    if isinstance(record, Estimator) and record.linearisation == "steady_state":
        return _steady_state_budget(array, as_vector(omega, "omega"), errors, record, dt, alpha, average, duration)
    w, rows, assumptions = _moments(array, omega, errors, alpha, estimator, average, duration, dt, single=True)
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
    total = float(np.sqrt(np.trace(cov[0])))
    speed = float(np.hypot.reduce(w[0]))
    if not total <= DOUBTFUL * speed:
        text = linearisation_text(total, speed)
        assumptions.append(text)
        warn_validity(text, LinearisationWarning)
    return Budget(out, cov[0], offset[0], total, w[0], assumptions)


def _steady_state_budget(array, w, errors, estimator, dt, alpha=None, average=1, duration=None):
    """A filter's budget: its steady state under the errors' white noise (see :func:`budget`; the fused filter's
    Riccati steady state, :meth:`errbudget.estimation.base.Estimator.steady_state`).

    ``alpha``, ``average`` and ``duration`` are checked as the other estimators' (a filter's steady state reads
    none of them)."""
    from ..model.noise import DT_RANGE
    from ..model.sources import reading_sigma

    if not isinstance(errors, SensorErrors):
        raise InputTypeError("errors", f"expected SensorErrors, got {type(errors).__name__}")
    if alpha is not None:
        as_vector(alpha, "alpha")
    as_int(average, "average", minimum=1)
    if duration is not None:
        as_positive(duration, "duration", "s")
    if dt is None:
        raise InputError("dt", f"the {estimator.name} filter's steady state depends on the sample interval; give dt")
    dt = as_positive(dt, "dt", "s")
    if not DT_RANGE[0] <= dt <= DT_RANGE[1]:
        raise InputError("dt", f"expected a sample interval in [{DT_RANGE[0]:g}, {DT_RANGE[1]:g}] s, got {dt:g}")
    check_array(array)
    estimator.check(array)
    if not np.any(w != 0):
        raise InputError("omega", f"|omega| = 0: the {estimator.name} filter's update carries no information there "
                         "(H = 0) and its covariance has no steady state (it grows as a random walk)")
    real = errors.realize(array, np.random.default_rng(0), np.ones(3) / np.sqrt(3))
    with np.errstate(all="ignore"):
        sigma = np.broadcast_to(np.asarray(reading_sigma(real.values, dt), float), (array.n_elements,))
    if not np.all(sigma > 0):
        raise InputError("errors", f"the {estimator.name} filter's budget is its steady state under white noise; give "
                         "noise > 0")
    if not np.all(np.isfinite(sigma)):
        raise InputError("errors", f"the white noise per sample at dt = {dt:g} s is beyond the float range")
    ss = estimator.steady_state(array, w, np.array(sigma), dt)
    size = float(sigma.max())
    row = BudgetRow("noise", f"white noise ({estimator.name} filter, steady state)", size, "m/s^2", "random", ss.std,
                    ss.rms, ss.rms / size, 1.0, ss.P, np.zeros(3))
    left = [s.name for s in errors.active_sources() if s.name not in ("noise",)]
    assumptions = [f"the {estimator.name} filter's steady state for a constant rotation (discrete Riccati equation), "
                   f"dt = {dt:g} s; it settles in about {ss.settling_samples:.3g} samples"]
    if left:
        assumptions.append(f"white noise only: {', '.join(left)} not propagated through the filter")
    return Budget([row], ss.P, np.zeros(3), ss.rms, w, assumptions)


def linearisation_text(rms, speed):
    """The line of a :class:`~errbudget.LinearisationWarning` of a budget: the rms error against ``|omega|``.

    Parameters
    ----------
    rms : float
        The linearised rms error of omega_hat, rad/s.
    speed : float
        ``|omega|``, rad/s (> 0).

    Returns
    -------
    str
    """
    return (f"linearisation invalid (first order is doubtful) at |omega| = {speed:.3g} rad/s: the linearised rms "
            f"error of omega_hat {rms:.3g} rad/s is {100 * rms / speed:.3g} % of |omega| (first order needs it << "
            f"{100 * DOUBTFUL:g} %): the budget's figures are not the estimator's, and a run may lose the sign of "
            "omega; errbudget.ensemble (the Monte Carlo) gives the error there")


def covariances_many(array, omega, errors, alpha=None, estimator="rotated", average=1, duration=None, dt=None):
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
    estimator : {'rotated', 'naive', 'nullspace', 'nullspace_trace'} or WEstimator
        A name, or an estimator from W (``'rotated'`` with a frame angle).
    average : int
        White noise averaged over this many samples.
    duration : float, optional
        Time since the biases were zero, s (> 0, at most :data:`errbudget.model.noise.TAU_LIMIT`; bias rows need
        it).
    dt : float, optional
        Sample interval, s (a noise density and quantisation need it).

    Returns
    -------
    dict of ndarray
        For each row of :func:`budget` (``'noise'``, ``'bias'``, ``'bias_walk'``,
        ``'position'``, ``'misalignment'``, ``'scale_factor'``, those present) its
        second moment, shape (n, 3, 3) (the covariance of a random row, ``m m^T`` of a
        systematic one), rad^2/s^2; ``'total'`` (n, 3, 3), the random covariances plus
        the outer product of the summed offsets (zeros when no source is on); and
        ``'offset'`` (n, 3), the summed systematic offset, rad/s.

    Raises
    ------
    ValueError
        As :func:`budget`; a singular configuration is named by its index in ``omega``.
    """
    w, rows, _ = _moments(array, omega, errors, alpha, estimator, average, duration, dt)
    out = {r["source"]: r["covariance"] for r in rows}
    out["total"], out["offset"] = _total(rows, len(w))
    return out
