"""Sensitivities of omega_hat, in one place.

Every first-order question the toolkit asks of an estimator goes through here:

:func:`estimator_jacobian`
    ``d omega_hat / d vec(W)`` (3 x 9) of an estimator from W at ``W(omega)`` with
    prior omega: the compiled SymPy estimator (:func:`errbudget.analysis.compiled.estimator_function`).
:func:`readings_jacobian`
    ``d omega_hat / d y`` (3 x E): for an estimator from W, ``estimator_jacobian @ P``
    with the array's least-squares map ``P`` (the chain rule of the simulator's path);
    for maximum likelihood, the weighted least squares of the linearised model,
    the first three rows of ``(A^T Q^-1 A)^-1 A^T Q^-1`` with ``A = [J H]``
    (:func:`errbudget.model.geometry.model_rows`).
:func:`drift_gain_matrix`, :func:`worst_bias_axis`, :func:`worst_axis_for`
    The paper's bias pattern through :func:`readings_jacobian`: the 'worst' drift
    axis of the simulator, the ensemble and the budget, and the first-order drifts of
    the paper's experiments.

The full chain with every error source (position, misalignment, ...) is
:class:`errbudget.analysis.compiled.CompiledArray`; it agrees with these to rounding
(tests/test_sensitivity.py).

Scale. Every estimator is homogeneous: ``omega_hat(c^2 W) = c omega_hat(W)``, so
``d omega_hat / d y`` at ``c omega`` is ``1/c`` times its value at ``omega``. The
Jacobians are evaluated at ``omega / 2^k`` (``2^k`` the power of two just above the
largest component: scaling by it changes no digit) and scaled back, so that
``W ~ |omega|^2`` never overflows or underflows (``|omega|`` from about 1e-300 to 1e300
rad/s). For the estimators from W the result is bit for bit the unscaled one; the
maximum-likelihood solve mixes scaled and unscaled columns and changes at rounding
(~1e-15). The weights ``sigma`` of maximum likelihood are scaled the same way. Where an
estimator has no finite first-order sensitivity (the naive estimator where a component
of omega vanishes, the rank-one completion of an ``'offdiag'`` array on a body plane,
an unobservable maximum-likelihood model), a ValueError names ``omega``.
"""
from __future__ import annotations

import numpy as np

from ..errors import InputError, InputTypeError
from .._validate import as_bool, as_positive, as_vector, as_vectors
from ..estimation.base import Estimator
from ..estimation.registry import METHODS, get_estimator
from ..model.geometry import check_array, model_rows
from ..model.kinematics import W_matrix
from ..model.sources import SensorErrors

__all__ = ["check_estimator", "drift_gain_matrix", "estimator_jacobian", "readings_jacobian", "worst_axis_for",
           "worst_bias_axis"]


def check_estimator(estimator):
    """The estimator of a name or an Estimator (the registry's record).

    Parameters
    ----------
    estimator : str or errbudget.estimation.base.Estimator
        A name of :data:`errbudget.estimation.registry.METHODS`, or an Estimator.

    Returns
    -------
    errbudget.estimation.base.Estimator

    Raises
    ------
    TypeError
        Naming ``estimator``, for anything else (a list, None...).
    ValueError
        For an unknown name.
    """
    if not isinstance(estimator, (str, Estimator)):
        raise InputTypeError("estimator", f"expected a name (one of {', '.join(METHODS)}) or an "
                        f"Estimator, got {type(estimator).__name__} {estimator!r:.60}")
    return get_estimator(estimator)


_check_estimator = check_estimator  # its former name, kept while errbudget.analysis.simulation still imports it


def _binary_scale(w):
    """``(u, k)`` with ``w = u 2^k`` per row and ``max |u_i|`` in [0.5, 1): exact, no rounding.

    ``w`` is (3,) or (n, 3) with no zero row."""
    _, k = np.frexp(np.max(np.abs(w), axis=-1))
    return np.ldexp(w, -k[..., None] if np.ndim(k) else -k), k


def _unscale(J, k):
    """A Jacobian at ``omega / 2^k`` (shape (3, m) or (n, 3, m)) back at omega: times ``2^-k``."""
    with np.errstate(over="ignore"):  # beyond float range: inf, refused by _check_finite_jacobian
        return np.ldexp(J, -k[..., None, None] if np.ndim(k) else -k)


def _check_finite_jacobian(J, w, estimator, single):
    """ValueError naming omega where the first-order sensitivity is not finite."""
    bad = ~np.all(np.isfinite(J.reshape(len(J), -1)), axis=1)
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        at = np.array2string(w[i], precision=6) + ("" if single else f" (row {i})")
        raise InputError("omega", f"the {estimator!r} estimator has no finite first-order sensitivity at omega = {at} "
                         "rad/s: it is singular there (the naive estimator where a component of omega vanishes, the "
                         "rank-one completion of an 'offdiag' array where omega lies on a body plane); give a "
                         "direction away from it, or another estimator")


def estimator_jacobian(omega, estimator="rotated", offdiag=False):
    """``d omega_hat / d vec(W)`` of an estimator from W, at ``W(omega)`` with prior omega.

    Parameters
    ----------
    omega : array_like, shape (3,) or (n, 3)
        rad/s (non-zero).
    estimator : {'rotated', 'naive', 'nullspace', 'nullspace_trace'} or WEstimator
        A name, or an estimator from W (``'rotated'`` with a frame angle).
    offdiag : bool
        The rank-one completion of an ``'offdiag'`` array (diagonal of W unused).

    Returns
    -------
    ndarray, shape (3, 9) or (n, 3, 9)
        rad/s per 1/s^2; columns in the row-major order of vec(W).

    Raises
    ------
    ValueError
        Naming ``omega``: a zero row, or a point where the estimator has no finite
        sensitivity; naming ``estimator``: an unknown name or ``'ml'``.
    TypeError
        Naming ``estimator`` or ``offdiag``: a wrong type.
    """
    return _estimator_jacobian(as_vectors(omega, "omega"), check_estimator(estimator), offdiag)


def _estimator_jacobian(w, est, offdiag):
    """:func:`estimator_jacobian` of a checked omega (3,) or (n, 3) and estimator."""
    from .compiled import estimator_function, evaluate

    if est.is_filter:
        raise InputError("estimator", f"{est.name!r} is a filter: its error is not a function of one sample's W "
                         "(its steady state is errbudget.estimation.fusion's)")
    if est.consumes != "W":
        raise InputError("estimator", f"{est.name!r} works on the readings and has no d omega_hat / d W; use "
                         "readings_jacobian")
    offdiag = as_bool(offdiag, "offdiag")
    single = w.ndim == 1
    w = w.reshape(-1, 3)
    if np.any(np.all(w == 0, axis=1)):
        raise InputError("omega", "|omega| = 0; the estimator's Jacobian needs a direction")
    u, k = _binary_scale(w)  # exact: W(u) = W(w) 4^-k neither overflows nor underflows
    W = W_matrix(u, checked=True).reshape(-1, 9)
    out = evaluate(estimator_function(est, offdiag), (W, u), 30)
    J = _unscale(out[:, 3:].reshape(-1, 9, 3).transpose(0, 2, 1), k)
    _check_finite_jacobian(out[:, 3:], w, est.name, single)
    return J[0] if single else J


def readings_jacobian(array, omega, estimator="rotated", sigma=None):
    """``d omega_hat / d y``: the first-order change of omega_hat per change of each reading.

    Parameters
    ----------
    array : errbudget.Array
    omega : array_like, shape (3,) or (n, 3)
        rad/s (non-zero).
    estimator : str or Estimator
        A name of :data:`errbudget.estimation.protocol.ESTIMATORS`, or an estimator
        (e.g. ``'rotated'`` with a frame angle).
    sigma : float or array_like, shape (E,), optional
        White noise per element, m/s^2 (> 0): the weights of ``'ml'`` (default equal).

    Returns
    -------
    ndarray, shape (3, E) or (n, 3, E)
        rad/s per m/s^2.

    Raises
    ------
    ValueError
        Naming ``omega``: a zero row, or a point where the estimator has no finite
        sensitivity (for ``'ml'``: a linearised model that does not observe omega);
        naming ``sigma``: a value <= 0 or a wrong length.
    """
    check_array(array)
    est = check_estimator(estimator)
    return _readings_jacobian(array, as_vectors(omega, "omega"), est, sigma)


def _readings_jacobian(array, w, est, sigma):
    """:func:`readings_jacobian` of a checked array, omega (3,) or (n, 3) and estimator."""
    if est.is_filter:
        raise InputError("estimator", f"{est.name!r} is a filter: its error is not a function of one sample's readings")
    if est.consumes == "W":
        est.check(array)
        FW = _estimator_jacobian(w, est, array.mode == "offdiag")
        with np.errstate(over="ignore", invalid="ignore"):  # finite FW whose product overflows: refused below
            J = FW @ array.pinv[:9]
        _check_finite_jacobian(J.reshape(-1, *J.shape[-2:]), w.reshape(-1, 3), est.name, w.ndim == 1)
        return J
    E = array.n_elements
    if sigma is None:
        sig = np.ones(E)
    else:
        sig = np.asarray(as_positive(sigma, "sigma", "m/s^2", scalar=False), float)
        if sig.ndim > 1 or (sig.ndim == 1 and sig.shape != (E,)):
            raise InputError("sigma", f"expected a float or {E} values (one per element), got shape {sig.shape}")
        sig = np.broadcast_to(sig, (E,))
        sig = np.ldexp(sig, -np.frexp(sig.max())[1])  # the weights' scale cancels: exact, and no overflow
    single = w.ndim == 1
    w2 = w.reshape(-1, 3)
    if np.any(np.all(w2 == 0, axis=1)):
        raise InputError("omega", "|omega| = 0; the maximum-likelihood model needs a direction")
    # homogeneous: the omega rows of the weighted least squares scale as 1/|omega| (A(c u) = A(u) diag(c I3, I9))
    u, k = _binary_scale(w2)
    A = model_rows(array.positions, array.directions, u) / sig[:, None]  # (n, E, 9), whitened
    At = np.swapaxes(A, -1, -2)
    try:
        G = np.linalg.solve(At @ A, At)  # (n, 9, E)
    except np.linalg.LinAlgError:
        G = np.full(A.shape[:1] + (9, E), np.nan)
    J = G[..., :3, :] / sig
    if not np.all(np.isfinite(J)):
        bad = int(np.flatnonzero(~np.all(np.isfinite(J.reshape(len(J), -1)), axis=1))[0])
        raise InputError("omega", f"the maximum-likelihood model of array {array.name!r} does not observe omega to "
                         f"first order at omega = {np.array2string(w2[bad], precision=6)} rad/s (singular normal "
                         "equations)")
    J = _unscale(J, k)
    return J[0] if single else J


def drift_gain_matrix(array, omega, estimator="rotated", sigma=None):
    """First-order drift of omega_hat per unit bias drift, for the paper's pattern.

    With head 0 drifting along +u and every other head along -u at the rate
    ``beta_dot``, ``d omega_hat/dt = J u beta_dot``.

    Parameters
    ----------
    array : errbudget.Array
    omega : array_like, shape (3,)
        Angular velocity, rad/s (non-zero).
    estimator : str
        As in :func:`errbudget.simulate`.
    sigma : float or array_like, shape (E,), optional
        The weights of ``'ml'`` (white noise per element, m/s^2).

    Returns
    -------
    ndarray, shape (3, 3)
        rad/s per (m/s^2).
    """
    check_array(array)
    return _drift_gain(array, as_vector(omega, "omega"), estimator, sigma)


def _drift_gain(array, w, estimator, sigma):
    """:func:`drift_gain_matrix` of a checked array and omega (3,)."""
    if not np.any(w):
        raise InputError("omega", "|omega| = 0 at t = 0, so there is no worst drift axis; give BiasDrift(axis=...)")
    if sigma is not None:  # checked even where the estimator does not weigh by it
        as_positive(sigma, "sigma", "m/s^2", scalar=False)
    return _pattern_gain(array, w, estimator, sigma)


def _pattern_gain(array, omega, estimator, sigma):
    """The drift gain of the paper's pattern, for a checked omega (3,) or a stack (n, 3): shape (3, 3) or
    (n, 3, 3)."""
    sign = np.where(array.sensor == 0, 1.0, -1.0)
    J = _readings_jacobian(array, omega, check_estimator(estimator), sigma)
    with np.errstate(over="ignore", invalid="ignore"):  # a product beyond float range: the callers refuse it
        return J @ (array.directions * sign[:, None])


def worst_bias_axis(array, omega, estimator="rotated", sigma=None):
    """The axis u of the paper's drift pattern (+u on head 0, -u on the others) that
    makes the first-order drift of omega_hat largest.

    The top right singular vector of :func:`drift_gain_matrix`. When the largest
    singular value is repeated (on the paper's layout with omega along (1,1,1) every
    axis perpendicular to omega is equally bad), the axis is made canonical, so that it
    does not depend on the LAPACK build: the projection onto the worst subspace of the
    first body axis with the largest projection. The sign makes ``u . (1,1,1) > 0``, or
    the first non-zero component positive when that sum is zero.

    Parameters
    ----------
    array, omega, estimator, sigma
        As in :func:`drift_gain_matrix`.

    Returns
    -------
    u : ndarray, shape (3,)
        Unit axis.
    gains : ndarray, shape (3,)
        Singular values of J: the drift of ``|omega_hat|`` per unit bias drift, rad/s
        per m/s^2, for the worst, middle and best axes.

    Raises
    ------
    ValueError
        Naming ``omega``: ``|omega| = 0``, or a point where the estimator has no finite
        sensitivity (no worst axis exists there: give ``BiasDrift(axis=...)``).
    """
    check_array(array)
    return _worst_bias_axis(array, as_vector(omega, "omega"), estimator, sigma)


def _worst_bias_axis(array, omega, estimator, sigma):
    """:func:`worst_bias_axis` of a checked array and omega (3,)."""
    J = _drift_gain(array, omega, estimator, sigma)
    with np.errstate(over="ignore", invalid="ignore"):
        finite = bool(np.all(np.isfinite(J)))
        try:
            _, sv, Vt = np.linalg.svd(J) if finite else (None, None, None)
        except np.linalg.LinAlgError:  # finite but so large (a near-singular point) that LAPACK gives up
            finite = False
    if not finite:
        raise InputError("omega", f"the {estimator!r} estimator's drift sensitivity at omega = "
                         f"{np.array2string(np.asarray(omega, dtype=float), precision=6)} rad/s is beyond the float "
                         "range (the point is all but singular), so there is no worst axis; give "
                         "BiasDrift(axis=...) or an omega away from it")
    return _canonical_axis(sv, Vt), sv


def _canonical_axis(sv, Vt, rtol=1e-9):
    """The worst axis from an SVD (see :func:`worst_bias_axis`): unique up to repeated singular values."""
    k = int(np.sum(sv >= sv[0] * (1 - rtol)))  # dimension of the worst subspace
    if k == 1:
        u = Vt[0]
    else:
        V = Vt[:k]  # (k, 3) orthonormal rows
        proj = np.linalg.norm(V, axis=0)  # |projection of e_i| for each body axis i
        i = int(np.flatnonzero(proj >= proj.max() * (1 - rtol))[0])
        u = V.T @ V[:, i]
        u = u / np.linalg.norm(u)
    total = u.sum()
    if abs(total) > rtol:
        return u if total > 0 else -u
    first = u[np.flatnonzero(np.abs(u) > rtol)[0]]
    return u if first > 0 else -u


def worst_axis_for(errors, array, omega, estimator="rotated", *, checked=False):
    """The axis a 'worst' drift without one takes for this array at ``omega``, else None.

    Parameters
    ----------
    errors : errbudget.SensorErrors
    array : errbudget.Array
    omega : array_like, shape (3,) or (n, 3)
        rad/s: the run's initial omega, or one per configuration.
    estimator : str
    checked : bool
        ``omega`` is checked already (a finite float ndarray of shape (3,) or (n, 3)) and ``array`` an Array: the
        caller, a public function, validated them once.

    Returns
    -------
    ndarray, shape (3,) or (n, 3), or None
        See :func:`worst_bias_axis`; pass it to :meth:`errbudget.SensorErrors.realize`.
    """
    if not isinstance(errors, SensorErrors):
        raise InputTypeError("errors", f"expected SensorErrors, got {type(errors).__name__}")
    if not errors.needs_worst_axis:
        return None
    w = omega if checked else as_vectors(omega, "omega")
    if not checked:
        check_array(array)
    sigma = errors.noise if errors.noise is not None and np.all(np.asarray(errors.noise) > 0) else None
    if w.ndim == 1:
        return _worst_bias_axis(array, w, estimator, sigma)[0]
    if np.any(np.all(w == 0, axis=1)):
        raise InputError("omega", "|omega| = 0 in a row, so there is no worst drift axis; give BiasDrift(axis=...)")
    _, sv, Vt = np.linalg.svd(_pattern_gain(array, w, estimator, sigma))  # (n, 3, 3)
    return np.stack([_canonical_axis(sv[i], Vt[i]) for i in range(len(sv))])
