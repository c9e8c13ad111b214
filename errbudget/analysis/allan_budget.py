"""The analytic Allan budget of omega_hat: the emulated gyroscope's Allan deviation, per source.

For a constant rotation omega, to first order, the error of omega_hat is a fixed
linear map of the readings' additive errors:

.. math::

    \\hat\\omega(t) - \\omega = J\\, n(t), \\qquad J = \\partial\\hat\\omega / \\partial y
    \\quad (3 \\times E),

so each noise process of the elements (:mod:`errbudget.model.noise`) reaches each
component of omega_hat as the same kind of process, scaled. Element e reads its
channel c(e) of a unit process times a coefficient ``a_e`` (its own channel, its
head's, or one channel shared by every head: :class:`errbudget.model.sources.BiasInstability`
and its kin); independent channels add in variance and the elements of a channel add
as vectors, so

.. math::

    \\sigma_i^2(\\tau) = \\sum_{\\rm terms} G_{ii}\\, \\sigma^2_{\\rm unit}(\\tau),
    \\qquad G = \\sum_c g_c g_c^T, \\quad g_c = \\sum_{e: c(e) = c} J_{:,e}\\, a_e,

with the unit process's Allan variance in closed form (exact for the simulator's
discrete series at ``tau = m dt``). Random head directions enter by their expectation
``E[b b^T] = I/3`` (as in :func:`errbudget.budget`), so a simulated run with one draw of
directions scatters about it. The paper's total deviation is ``sqrt(sum_i sigma_i^2)``.

Static errors (turn-on bias, position, misalignment, scale factor) are fixed in the body
frame, but what they multiply need not be: gravity, given in the world frame, turns in the
body frame at a constant rotation about ``u = omega/|omega|``,

.. math::

    g_b(t) = (g \\cdot u)\\, u + \\cos(|\\omega| t)\\, p + \\sin(|\\omega| t)\\, (p \\times u),
    \\qquad p = g - (g \\cdot u)\\, u,

and the readings are linear in the specific force ``s(t) = s_0 - g_b(t)``, so the
first-order error of a static error ``v`` is ``J_v(s(t)) v = m + a cos + b sin`` with
``m = J_v(s_c) v``, ``a = (J_v(s_c - p) - J_v(s_c)) v``, ``b = (J_v(s_c - p x u) - J_v(s_c)) v``
and ``s_c = s_0 - (g . u) u`` (exact: the Jacobian blocks are linear in s). The constant part
``m`` is the emulated gyroscope's constant bias (:attr:`AllanBudget.offsets`, the datasheet's
``constant_bias``: no Allan variance); the periodic part is a term of its own
(``'<source>:periodic'``) with the gains ``G = E[a a^T + b b^T]`` over the static draw and the
unit sinusoid's Allan variance in closed form (:class:`errbudget.model.noise.Periodic`). With
``seed`` the terms are those of the draw a run with that seed makes (to compare with that run).
Second-order terms (a static error times another) are left out.

The gyroscope's noise scales as ``1/|omega|`` (W is quadratic in omega), so the budget
is computed for a set of rates ``|omega|`` and, besides the given direction, on a grid
of directions (a Fibonacci sphere): :meth:`AllanBudget.avar` reduces over it to the
worst or the mean direction.

:meth:`AllanBudget.datasheet` gives the gyroscope datasheet figures (SI inside;
:mod:`errbudget.report.datasheet` renders them in gyroscope units).
"""

from __future__ import annotations

import warnings

import numpy as np

from ..errors import InputError, InputTypeError
from .._validate import as_positive, as_vector
from ..model.geometry import check_array
from ..model.noise import DT_RANGE, TAU_LIMIT, check_dt as _check_dt, check_time
from ..model.sources import SensorErrors
from .allan_compare import PROCESS_ALPHA, AllanComparison, compare_with_run, mismatch_allowed
from .allan_records import (FLICKER_FACTOR, MINIMUM_RISE, OVER, TAU_MAX,  # noqa: F401 (FLICKER_FACTOR, OVER: as before)
                            AllanBudget, AllanMismatchWarning, AllanOffset,
                            AllanTerm, FirstOrderWarning, GyroDatasheet, sphere_directions)
from .allan_static import static_terms
from .allan_trajectory import EXACT_PARTS, TrajectoryAllan, trajectory_allan
from .linear_budget import DOUBTFUL
from .sensitivity import check_estimator, readings_jacobian, worst_axis_for

__all__ = ["AllanBudget", "AllanComparison", "AllanOffset", "AllanTerm", "EXACT_PARTS",
           "DT_RANGE", "MINIMUM_RISE", "PROCESS_ALPHA", "TAU_LIMIT", "TAU_MAX",
           "compare_with_run", "mismatch_allowed", "GyroDatasheet", "TrajectoryAllan", "allan_budget", "sphere_directions",
           "trajectory_allan"]


def allan_budget(array, errors, omega=None, rates=None, direction=None, estimator="rotated", dt=0.25,
                 n_directions=200, duration=None, seed=None):
    """The analytic Allan budget of omega_hat at a constant rotation (see the module docstring).

    Parameters
    ----------
    array : errbudget.Array
    errors : SensorErrors
        Its processes (white noise, bias drift and walk, bias instability, random
        walk, Gauss-Markov, quantisation) make the terms; static sources have none.
    omega : array_like, shape (3,), optional
        The rotation, rad/s (non-zero): one rate ``|omega|`` in its direction.
    rates : array_like, shape (R,), optional
        Rates ``|omega|`` (rad/s, > 0) instead of ``omega``, along ``direction``.
    direction : array_like, shape (3,), optional
        With ``rates``: the direction of omega (default ``(1, 1, 1)/sqrt(3)``).
    estimator : str
        A name of :data:`errbudget.estimation.protocol.ESTIMATORS`.
    dt : float
        Sample interval, s (default 0.25, the simulator's): white noise given per
        sample has density ``sigma sqrt(dt)``, and the Allan variances are exact for
        the simulated series at ``tau = m dt``.
    n_directions : int
        Directions of the grid for the worst and the mean (default 200).
    duration : float, optional
        The length of the run the budget stands for, s (> 0, at most :data:`TAU_LIMIT`): the first-order check
        (:meth:`AllanBudget.sample_rms`) then includes the random walk and the ramp
        after that time (without it they are left out of the check).
    seed : int or sequence of int or numpy.random.SeedSequence, optional
        The static errors' terms (constant offsets, periodic terms) for the draw that
        :func:`errbudget.simulate` with this seed makes (to compare with that run); default
        their expectation over the random draws (the design's budget). Processes with
        random head directions keep their expectation either way.

    Returns
    -------
    AllanBudget

    Raises
    ------
    ValueError, TypeError
        Naming the parameter (``omega`` where the estimator's linearisation is
        singular).

    Examples
    --------
    >>> import errbudget as eb
    >>> b = eb.allan_budget(eb.Array.paper(1.0), eb.SensorErrors.paper(), [0.5, 0.5, 0.5])
    >>> b.keys()
    ['noise', 'bias:ramp']
    """
    check_array(array)
    if not isinstance(errors, SensorErrors):
        raise InputTypeError("errors", f"expected SensorErrors, got {type(errors).__name__}")
    est = check_estimator(estimator)
    est.check(array)
    dt = _check_dt(dt)
    T = None if duration is None else check_time(as_positive(duration, "duration", "s"), "duration")
    rates_a, u = _rates_and_direction(omega, rates, direction)
    grid = sphere_directions(n_directions)
    R, D = len(rates_a), len(grid)
    dirs = np.concatenate([u[None], grid])  # (1 + D, 3)
    w_all = (rates_a[:, None, None] * dirs[None]).reshape(-1, 3)  # rate-major
    assumptions = ["constant rotation, first order in every process and static error; independent channels add "
                   "in variance; not modelled: a rotation that changes (errbudget.trajectory_allan), the readings' "
                   "range"]
    sigma = _readings_sigma(array, errors, est, dt)
    with np.errstate(all="ignore"):  # the given direction is refused if singular, grid directions dropped
        try:
            J = readings_jacobian(array, w_all, est, sigma).reshape(R, 1 + D, 3, -1)
            ok = np.ones(1 + D, bool)
        except ValueError:
            J, ok = _grid_jacobians(array, w_all, est, sigma, R, D)
    if not ok.all():
        assumptions.append(f"{int((~ok).sum())} of {D} grid directions dropped: the estimator's linearisation is "
                           "singular there")
    worst = _worst_axes(errors, array, w_all, est, np.broadcast_to(ok, (R, 1 + D)).reshape(-1))
    try:
        real = errors.realize(array, np.random.default_rng(0), None if worst is None else worst[0])
    except ValueError as exc:  # a size of the wrong length for this array: the errors do not fit it
        raise InputError("errors", f"{exc}") from None
    ctx = {"array": array, "dt": dt, "worst_axes": worst, "omega": w_all}
    E = array.n_elements
    with np.errstate(over="ignore", invalid="ignore"):  # gains beyond float range: refused or dropped below
        raw = [t for src in errors.active_sources() for t in src.allan_terms(errors, real.values, J.reshape(-1, 3, E),
                                                                             ctx)]
        static_raw, offsets_raw = static_terms(array, errors, est, rates_a, dirs, w_all, real, seed, u, ctx,
                                                assumptions)
    raw += static_raw
    terms = _terms_at(raw, R, D, ok)
    bad_given = [t for t in terms if not np.all(np.isfinite(t.matrix))]
    if bad_given:
        raise InputError("omega", "the linearisation at the given direction "
                         f"{np.array2string(u, precision=6)} is (nearly) singular for the {est.name!r} estimator: the "
                         f"gains of {bad_given[0].key!r} exceed the float range (a direction in or near a plane where "
                         "the estimator loses omega); the simulator gives the error there")
    grid_kept, keep = _finite_grid(terms, grid, ok, assumptions)
    offsets = _offsets_at(offsets_raw, R, D, ok, keep)
    out = AllanBudget(array.name, est.name, rates_a, u, grid_kept, dt, terms, assumptions, offsets, T)
    rel = out.sample_rms(T) / rates_a
    if np.any(rel > DOUBTFUL):
        i = int(np.argmax(rel))
        what = ("the random walk and the ramp left out: give duration" if T is None else
                f"the random walk and the ramp after {T:g} s")
        msg = (f"first order is doubtful: one sample of omega_hat errs by {rel[i]:.3g} of |omega| = "
               f"{rates_a[i]:.3g} rad/s (more than {DOUBTFUL:g}; the stationary processes at their full variance, "
               f"{what}); the simulator gives the error there")
        assumptions.append(msg)
        warnings.warn(msg, FirstOrderWarning, stacklevel=2)
    return out


def _rates_and_direction(omega, rates, direction):
    """``(rates, u)``: the rates ``|omega|`` (rad/s, shape (R,)) and the unit direction of :func:`allan_budget`'s
    ``omega`` or ``rates`` and ``direction``, checked."""
    if (omega is None) == (rates is None):
        raise InputError("omega", "give either omega (rad/s, shape (3,)) or rates (|omega|, rad/s) with a direction")
    if omega is not None:
        if direction is not None:
            raise InputError("direction", "give it with rates, not with omega")
        w = as_vector(omega, "omega")
        speed = float(np.hypot.reduce(w))
        if not speed > 0:
            raise InputError("omega", "|omega| = 0; the gyroscope's budget needs a rotation")
        return np.array([speed]), w / speed
    rates_a = np.atleast_1d(as_positive(rates, "rates", "rad/s", scalar=False)).astype(float)
    if rates_a.ndim != 1 or rates_a.size == 0:
        raise InputError("rates", f"expected one or more rates, shape (R,), got {rates_a.shape}")
    u = np.ones(3) / np.sqrt(3.0) if direction is None else as_vector(direction, "direction")
    nu = float(np.hypot.reduce(u))
    if not nu > 0:
        raise InputError("direction", "expected a non-zero vector")
    return rates_a, u / nu


def _readings_sigma(array, errors, est, dt):
    """The white sigma per element (shape (E,)) that an estimator from the readings weighs them by, or None (an
    estimator from W, or an element without white noise)."""
    if est.consumes != "readings":
        return None
    from ..model.sources import reading_sigma

    try:
        real0 = errors.realize(array, np.random.default_rng(0), np.ones(3) / np.sqrt(3))
    except ValueError as exc:
        raise InputError("errors", f"{exc}") from None
    s = reading_sigma(real0.values, dt)
    return s if np.all(s > 0) else None


def _worst_axes(errors, array, w_all, est, rows_ok):
    """The worst bias axis per row of ``w_all`` (:func:`worst_axis_for`, only at the rows ``rows_ok``; the others
    are never read: any axis), or None."""
    worst = worst_axis_for(errors, array, w_all[rows_ok], est)
    if worst is not None and not rows_ok.all():  # the dropped directions' rows are never read: any axis
        full = np.broadcast_to(worst[0], (len(w_all), 3)).copy()
        full[rows_ok] = worst
        worst = full
    return worst


def _terms_at(raw, R, D, ok):
    """The :class:`AllanTerm` of each raw term (its gains at the given direction and at the grid's kept ones)."""
    terms = []
    for t in raw:
        diag = np.einsum("nii->ni", t["gains"]).reshape(R, 1 + D, 3)
        grid_g = diag[:, 1:][:, ok[1:]]
        terms.append(AllanTerm(t["source"], t["process"], t["label"], t["model"], diag[:, 0].copy(),
                               grid_g.copy(), t["gains"].reshape(R, 1 + D, 3, 3)[:, 0].copy()))
    return terms


def _finite_grid(terms, grid, ok, assumptions):
    """``(grid_kept, keep)``: the grid directions kept (the linearisation not singular, every term's gains finite;
    the terms' grid gains cut to them) and the mask of the finite ones among ``grid[ok[1:]]`` (None without
    terms)."""
    if terms:
        keep = np.all([np.all(np.isfinite(t.grid_gains), axis=(0, 2)) for t in terms], axis=0)  # (D',)
        if not keep.all():
            assumptions.append(f"{int((~keep).sum())} more grid directions dropped: their gains exceed the float range")
            for t in terms:
                t.grid_gains = t.grid_gains[:, keep]
            return grid[ok[1:]][keep], keep
        return grid[ok[1:]], keep
    assumptions.append("no noise process given: the Allan deviation is zero")
    return grid[ok[1:]], None


def _offsets_at(offsets_raw, R, D, ok, keep):
    """The :class:`AllanOffset` of each raw offset, at the grid directions kept (``keep``: see
    :func:`_finite_grid`)."""
    offsets = []
    for o in offsets_raw:
        M = o["matrix"].reshape(R, 1 + D, 3, 3)
        grid_o = np.einsum("rdii->rdi", M[:, 1:][:, ok[1:]])
        if keep is not None and not keep.all():
            grid_o = grid_o[:, keep]
        offsets.append(AllanOffset(o["source"], o["label"], M[:, 0].copy(), grid_o.copy()))
    return offsets


def _grid_jacobians(array, w_all, est, sigma, R, D):
    """Jacobians direction by direction, marking the grid's where the linearisation is singular (the given
    direction's, index 0, is refused: a ValueError naming omega)."""
    E = array.n_elements
    J = np.zeros((R, 1 + D, 3, E))
    ok = np.ones(1 + D, bool)
    w = w_all.reshape(R, 1 + D, 3)
    J[:, 0] = readings_jacobian(array, w[:, 0], est, sigma)
    for d in range(1, 1 + D):
        try:
            J[:, d] = readings_jacobian(array, w[:, d], est, sigma)
        except ValueError:
            ok[d] = False
    return J, ok


# every public class and function is documented (and pickled) under this module's name, as before the split (the
# warnings stay errbudget.errors')
for _name in __all__:
    _obj = globals()[_name]
    if (isinstance(_obj, type) or callable(_obj) and hasattr(_obj, "__code__")) and \
            getattr(_obj, "__module__", None) != "errbudget.errors":
        _obj.__module__ = __name__
del _name, _obj
