"""The free rotation of the rotated frame, and the one of least linearised error.

The paper's estimator takes the prior direction ``u`` to ``e = (1,1,1)/sqrt(3)`` with a
rotation Q and reads ``omega' = sqrt(diag(Q M Q^T))``. Any ``R(phi) Q`` with R a
rotation about e does the same, so the estimator is defined up to the angle phi
(:func:`errbudget.estimation.w_estimators.frame_rotation`; ``phi`` matters modulo
``2 pi/3``, which permutes the axes). To first order at ``u = omega`` (derivations/d3),

.. math:: \\delta\\omega = \\frac{\\sqrt3}{2|\\omega|} \\sum_i q_i\\, (q_i^T \\delta M q_i),
          \\qquad \\delta M = \\mathrm{sym}(\\delta W) - \\tfrac12 \\mathrm{tr}(\\delta W) I,

with ``q_i`` the rows of ``R(phi) Q``. For a symmetric array the angle changes nothing;
for a general one it changes how the error is shared between directions.

What it does not change, for arrays of triads with the same isotropic white noise on
every element: the trace of the covariance, the mean square of ``|omega_hat - omega|``
(equal at every angle to rounding, 1e-15 relative). Their least-squares W has noise
isotropic in its row index, ``cov(vec W) = I_3 kron K``. For a general covariance of W
(anisotropic noise, elements of different noise) the trace changes too.

:func:`optimal_frame` finds the angle that minimises a criterion of the linearised
covariance of omega_hat under white noise, for an array and a direction of omega:

- ``'max'``, its largest eigenvalue: the variance in the worst direction, the default;
- ``'trace'``;
- ``'det'``.

It returns the estimator that uses that angle, ``WEstimator('rotated', frame_angle=...)``,
usable by ``simulate``, ``ensemble`` and ``budget``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .._validate import as_float, as_int, as_positive, as_vector
from ..estimation.w_estimators import WEstimator
from ..estimation.w_estimators import rotation_to_equal_components
from ..model.geometry import check_array
from ..model.motion import OMEGA_RANGE

__all__ = ["CRITERIA", "FRAME_PERIOD", "NO_GAIN", "FrameChoice", "frame_covariance", "frame_jacobian", "optimal_frame"]

#: what :func:`optimal_frame` minimises, by name: a function of the covariance (3, 3)
CRITERIA = {"max": lambda c: float(np.linalg.eigvalsh(c)[-1]), "trace": lambda c: float(np.trace(c)),
            "det": lambda c: float(np.linalg.det(c))}

#: the angle of the frame matters modulo this (a rotation by it about (1,1,1) permutes the axes), rad
FRAME_PERIOD = 2 * np.pi / 3
#: a relative gain below this is rounding: :func:`optimal_frame` keeps the paper's frame
NO_GAIN = 1e-9
_VEC_I = np.eye(3).reshape(9)


def frame_jacobian(omega, angle=0.0):
    """``d omega_hat / d vec(W)`` of the rotated-frame estimator with frame ``angle``, at ``W(omega)``, prior omega.

    Parameters
    ----------
    omega : array_like, shape (3,)
        rad/s (``|omega|`` in :data:`errbudget.model.motion.OMEGA_RANGE`, 1e-100 to 1e100).
    angle : float
        The frame's rotation about (1,1,1)/sqrt(3), rad.

    Returns
    -------
    ndarray, shape (3, 9)
        rad/s per 1/s^2, columns in the row-major order of vec(W) (as
        :func:`errbudget.analysis.sensitivity.estimator_jacobian`).
    """
    w = as_vector(omega, "omega")
    angle = as_float(angle, "angle", "rad")  # checked here: rotation_to_equal_components names it frame_angle
    m = float(np.abs(w).max())
    n = m * float(np.linalg.norm(w / m)) if m > 0 else 0.0  # |omega| without the overflow of omega . omega
    if not n > 0:
        raise InputError("omega", "|omega| = 0; the rotated frame needs a direction")
    lo, hi = OMEGA_RANGE
    if not lo <= n <= hi:
        raise InputError("omega", f"|omega| = {n:.3g} rad/s is outside the accepted range [{lo:g}, {hi:g}] rad/s")
    Q = rotation_to_equal_components(w, angle)
    # q^T dM q = (q kron q) . vec(dW) - tr(dW)/2 |q|^2, |q| = 1
    rows = [np.outer(q, np.kron(q, q) - 0.5 * _VEC_I) for q in Q]
    return np.sqrt(3.0) / (2.0 * n) * sum(rows)


def frame_covariance(array, omega, sigma, angle=0.0):
    """Linearised covariance of omega_hat under white noise, rotated frame with ``angle``.

    Parameters
    ----------
    array : errbudget.Array
        An array whose least-squares W is linear in the readings (mode ``'full'`` or ``'offdiag'``
        is refused for the latter: its completed diagonal is not in this form; use :func:`errbudget.budget`).
    omega : array_like, shape (3,)
        rad/s.
    sigma : float or array_like, shape (E,)
        White noise per element, m/s^2.
    angle : float
        rad.

    Returns
    -------
    ndarray, shape (3, 3)
        (rad/s)^2.
    """
    check_array(array)
    if array.mode != "full":
        raise InputError("array", f"{array.name!r} is in mode {array.mode!r}; the frame's covariance here needs the "
                         "full least-squares W (mode 'full'); use errbudget.budget with WEstimator('rotated', "
                         "frame_angle=...)")
    sig = np.asarray(as_positive(sigma, "sigma", "m/s^2", scalar=False), float)
    if sig.ndim > 1 or (sig.ndim == 1 and sig.shape != (array.n_elements,)):
        raise InputError("sigma", f"expected a float or {array.n_elements} values (one per element), got shape "
                         f"{sig.shape}")
    sig = np.broadcast_to(sig, (array.n_elements,))
    G = frame_jacobian(omega, angle) @ array.pinv[:9]  # (3, E)
    with np.errstate(over="ignore", invalid="ignore"):
        Gs = G * sig
        cov = Gs @ Gs.T
    if not np.all(np.isfinite(cov)):
        raise InputError("sigma", f"the covariance of omega_hat at this sigma (max {float(sig.max()):.3g} m/s^2) and "
                         "|omega| is beyond the float range (1.8e308 (rad/s)^2)")
    return cov


@dataclass(frozen=True)
class FrameChoice:
    """The frame of least linearised error for an array (:func:`optimal_frame`).

    Attributes
    ----------
    angle : float
        The frame's rotation about (1,1,1)/sqrt(3), rad, in ``[-pi/3, pi/3)``.
    criterion : str
        What was minimised (a key of :data:`CRITERIA`).
    value_paper, value, value_worst : float
        The criterion in the paper's frame (angle 0), at ``angle`` and at the worst angle
        ((rad/s)^2, or (rad/s)^6 for ``'det'``).
    gain : float
        ``value_paper / value`` (>= 1).
    cov_paper, cov : ndarray, shape (3, 3)
        The linearised covariance of omega_hat in the paper's frame and at ``angle``, (rad/s)^2.
    estimator : WEstimator
        ``WEstimator('rotated', frame_angle=angle)``.
    """

    angle: float
    criterion: str
    value_paper: float
    value: float
    value_worst: float
    gain: float
    cov_paper: np.ndarray
    cov: np.ndarray
    estimator: WEstimator


def optimal_frame(array, omega, sigma, criterion="max", grid=720):
    """The frame angle that minimises a criterion of the linearised covariance of omega_hat (white noise).

    The covariance is a trigonometric polynomial in the angle of period
    :data:`FRAME_PERIOD`; the criterion is scanned on ``grid`` angles and refined by a
    bounded scalar minimisation around the best.

    Parameters
    ----------
    array : errbudget.Array
        Mode ``'full'``.
    omega : array_like, shape (3,)
        The direction (and size) of omega the frame is chosen for, rad/s.
    sigma : float or array_like, shape (E,)
        White noise per element, m/s^2.
    criterion : {'max', 'trace', 'det'}
        The largest eigenvalue (the worst direction's variance), the trace (the mean
        square of ``|omega_hat - omega|``; the same at every angle for triads of equal
        isotropic noise) or the determinant.
    grid : int
        Angles of the scan (at least 12).

    Returns
    -------
    FrameChoice
    """
    from scipy.optimize import minimize_scalar

    from .._validate import as_choice

    criterion = as_choice(criterion, "criterion", tuple(CRITERIA))
    f = CRITERIA[criterion]
    grid = as_int(grid, "grid", minimum=12)
    angles = -np.pi / 3 + FRAME_PERIOD * np.arange(grid) / grid

    def value(a):
        return f(frame_covariance(array, omega, sigma, a))

    values = np.array([value(a) for a in angles])
    k = int(np.argmin(values))
    step = FRAME_PERIOD / grid
    res = minimize_scalar(value, bounds=(angles[k] - step, angles[k] + step), method="bounded",
                          options={"xatol": 1e-10})
    best, best_value = (float(res.x), float(res.fun)) if res.fun < values[k] else (float(angles[k]), float(values[k]))
    best = float(np.remainder(best + np.pi / 3, FRAME_PERIOD) - np.pi / 3)
    cov_paper = frame_covariance(array, omega, sigma, 0.0)
    paper = f(cov_paper)
    if not paper > best_value * (1 + NO_GAIN):  # no gain beyond rounding: keep the paper's frame
        best, best_value = 0.0, paper
    return FrameChoice(best, criterion, paper, best_value, float(values.max()), paper / best_value, cov_paper,
                       frame_covariance(array, omega, sigma, best), WEstimator("rotated", frame_angle=best))
