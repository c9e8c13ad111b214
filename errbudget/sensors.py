"""Sensor error models: white noise, bias drift, position error, misalignment, specific force.

Every source is off unless asked for. The reading of element ``e`` of sensor head
``k`` at time ``t_n`` is (the paper's model, Eqs. 5, 7 and the text of its Sec.
"Resolution analysis", made explicit for single-axis elements):

.. math::

    y_e(t_n) = (M_k^T d_e)^T \\big(s + W(t_n)\\,(r_e + \\delta r\\, u_k)\\big)
               + \\sigma_e\\, z_{e,n} + \\beta_k(t_n)\\, d_e^T b_k

- ``sigma_e`` white noise per element (m/s^2); for a triad with isotropic noise this
  equals the paper's ``M_theta (a + eta)``, since a rotated isotropic Gaussian is
  the same Gaussian.
- ``beta_k(t_n) = rate * t_n + walk * sqrt(dt) * sum_{m<=n} z_m`` (m/s^2), starting
  at 0: the paper's ``beta(t_n) ~ N(beta(t_{n-1}) + beta_dot dt, sigma_walk^2)`` with
  ``sigma_walk = walk sqrt(dt)`` (the paper leaves it unstated; default 0).
- ``b_k`` the unit drift direction of head ``k``.
- ``delta_r u_k``: the true position is off the nominal one by ``delta_r`` along a
  random unit ``u_k``, fixed in time; estimators use the nominal positions.
- ``M_k``: rotation by ``theta`` about a random unit axis, fixed in time.
- ``s``: a common specific force (linear acceleration, or gravity held fixed in the
  body frame), m/s^2, body frame, plus ``-R(t)^T g`` for a gravitational acceleration
  ``g`` given in the world frame (``gravity``): the body frame coincides with the
  world frame at t = 0 and turns with the motion, so a rotating array sees gravity
  turn. The paper leaves both out; with misalignment they give the large term
  ``theta |g|``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._validate import as_array, as_nonnegative, as_vector

__all__ = [
    "DAY",
    "PAPER_RESOLUTION",
    "PAPER_DRIFT_PER_DAY",
    "noise_from_resolution",
    "rotation_about",
    "BiasDrift",
    "SensorErrors",
    "drift_gain_matrix",
    "worst_bias_axis",
    "RealizedErrors",
]

DAY = 86400.0  #: seconds per day, for drift rates given per day
PAPER_RESOLUTION = 7.6e-5  #: single-shot norm resolution of the paper's sensors, m/s^2
PAPER_DRIFT_PER_DAY = 5.9e-7  #: the paper's bias drift rate, m/s^2/day


def noise_from_resolution(resolution):
    """Per-component white noise from a single-shot norm resolution.

    The paper (Sec. "Long-term stability") models each component of a three-axis
    sensor with the same sigma, ``sigma = resolution / sqrt(3)``.

    Parameters
    ----------
    resolution : float
        Single-shot resolution of the norm of the acceleration vector, m/s^2 (>= 0).

    Returns
    -------
    float
        sigma per component, m/s^2.
    """
    return as_nonnegative(resolution, "resolution", "m/s^2") / np.sqrt(3.0)


def rotation_about(axis, angle):
    """Rotation matrices by ``angle`` about unit ``axis`` (Rodrigues).

    Parameters
    ----------
    axis : ndarray, shape (..., 3)
        Rotation axes (normalised here).
    angle : float or ndarray, shape (...)
        rad.

    Returns
    -------
    ndarray, shape (..., 3, 3)
    """
    from .kinematics import skew

    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a, axis=-1, keepdims=True)
    K = skew(a)
    th = np.asarray(angle, dtype=float)[..., None, None]
    return np.eye(3) + np.sin(th) * K + (1.0 - np.cos(th)) * (K @ K)


def _unit_rows(rng, n):
    v = rng.standard_normal((n, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def _directions(value, n, rng, name):
    """'random' or an (n, 3) array of directions -> unit rows (n, 3)."""
    if isinstance(value, str):
        if value != "random":
            raise ValueError(f"{name}: expected 'random' or an array of shape ({n}, 3), got {value!r}")
        return _unit_rows(rng, n)
    d = as_array(value, name, shape=(n, 3))
    nrm = np.linalg.norm(d, axis=1)
    if np.any(nrm < 1e-12):
        raise ValueError(f"{name}: direction {int(np.argmin(nrm))} is zero")
    return d / nrm[:, None]


@dataclass(frozen=True, eq=False)
class BiasDrift:
    """Bias drift of each sensor head, as in the paper.

    Parameters
    ----------
    rate : float
        Drift rate ``beta_dot``, m/s^2 per second (>= 0). Use :meth:`per_day` for a
        rate per day, as datasheets give it.
    walk : float, optional
        Random-walk coefficient of the bias, m/s^2/sqrt(s) (default 0; the paper does
        not state it). The step standard deviation is ``walk * sqrt(dt)``.
    direction : {'worst', 'random', 'same'} or array_like, shape (S, 3)
        Drift direction of each head. ``'worst'``: the paper's worst case, the
        reference head (index 0, the paper's central sensor) drifts along ``+axis``
        and every other head along ``-axis``; ``'random'``: an independent random
        unit vector per head; ``'same'``: all along ``axis`` (cancels exactly in W);
        an array gives them.
    axis : array_like, shape (3,), optional
        Direction used by ``'worst'`` and ``'same'``. The paper does not state its
        choice, and it matters: on the paper's layout at ``omega = w (1,1,1)/sqrt(3)``
        the drift of omega_hat is twice as large for an axis perpendicular to omega as
        for one along it. Default (None): for ``'worst'`` the axis that makes the
        first-order drift largest for the run's initial omega
        (:func:`worst_bias_axis`, found by the simulator), so that 'worst' is the worst
        case of the pattern; for ``'same'`` ``(1, 1, 1)/sqrt(3)``.
    """

    rate: float
    walk: float = 0.0
    direction: object = "worst"
    axis: object = None

    def __post_init__(self):
        object.__setattr__(self, "rate", as_nonnegative(self.rate, "rate", "m/s^2/s"))
        object.__setattr__(self, "walk", as_nonnegative(self.walk, "walk", "m/s^2/sqrt(s)"))
        if self.axis is not None:
            ax = as_vector(self.axis, "axis")
            if np.linalg.norm(ax) < 1e-12:
                raise ValueError("axis: expected a non-zero vector")
            object.__setattr__(self, "axis", ax / np.linalg.norm(ax))
        if isinstance(self.direction, str) and self.direction not in ("worst", "random", "same"):
            raise ValueError(f"direction: expected 'worst', 'random', 'same' or an (S, 3) array, got {self.direction!r}")

    @classmethod
    def per_day(cls, rate_per_day, **kw):
        """A drift given in m/s^2 per day (``rate = rate_per_day / DAY``)."""
        return cls(as_nonnegative(rate_per_day, "rate_per_day", "m/s^2/day") / DAY, **kw)

    @classmethod
    def paper(cls, **kw):
        """The paper's drift: 5.9e-7 m/s^2/day, worst-case directions."""
        return cls.per_day(PAPER_DRIFT_PER_DAY, **kw)

    @property
    def needs_worst_axis(self):
        """True if the 'worst' axis must be found for the run (``axis`` left None)."""
        return isinstance(self.direction, str) and self.direction == "worst" and self.axis is None

    def directions(self, n_sensors, rng, worst_axis=None):
        """Unit drift direction of each head, shape (S, 3).

        ``worst_axis`` (3,) is used by ``'worst'`` when ``axis`` is None.
        """
        if isinstance(self.direction, str):
            if self.direction == "random":
                return _unit_rows(rng, n_sensors)
            sign = np.ones(n_sensors)
            if self.direction == "worst":
                sign[1:] = -1.0
                axis = self.axis if self.axis is not None else worst_axis
                if axis is None:
                    raise ValueError("axis: 'worst' needs an axis, or worst_axis from worst_bias_axis()")
            else:
                axis = self.axis if self.axis is not None else np.ones(3) / np.sqrt(3)
            return sign[:, None] * np.asarray(axis, dtype=float)
        return _directions(self.direction, n_sensors, rng, "direction")


def drift_gain_matrix(array, omega, estimator="rotated"):
    """First-order drift of omega_hat per unit bias drift, for the paper's pattern.

    With head 0 drifting along +u and every other head along -u at the rate
    ``beta_dot``, ``d omega_hat/dt = J u beta_dot``. J (3 x 3) is built column by
    column from the array's least-squares map and a central difference of the
    estimator at W(omega) with prior omega.

    Parameters
    ----------
    array : errbudget.Array
    omega : array_like, shape (3,)
        Angular velocity, rad/s (non-zero).
    estimator : str
        As in :func:`errbudget.simulate`.

    Returns
    -------
    ndarray, shape (3, 3)
        rad/s per (m/s^2).
    """
    from .estimators import estimate
    from .kinematics import W_matrix

    w = as_vector(omega, "omega")
    if np.linalg.norm(w) == 0:
        raise ValueError("omega: |omega| = 0 at t = 0, so there is no worst drift axis; give BiasDrift(axis=...)")
    W0 = W_matrix(w)
    k = array.sensor
    sign = np.where(k == 0, 1.0, -1.0)
    off = array.mode == "offdiag"
    J = np.empty((3, 3))
    for i in range(3):
        y = array.directions[:, i] * sign  # readings of a unit drift along axis i, one per element
        if estimator == "ml":  # the maximum-likelihood estimator works on the readings (equal weights)
            from .estimators import estimate_ml

            y0 = array.design @ np.concatenate([W0.ravel(), np.zeros(3)])
            eps = 1e-6 * np.abs(y0).max() / np.abs(y).max()
            est = estimate_ml(np.vstack([y0 + eps * y, y0 - eps * y]), array, 1.0, prior=w)[0]
            J[:, i] = (est[0] - est[1]) / (2 * eps)
            continue
        dW = (array.pinv @ y)[:9].reshape(3, 3)
        eps = 1e-6 * np.linalg.norm(W0) / max(np.linalg.norm(dW), 1e-300)
        wp = estimate(W0 + eps * dW, prior=w, estimator=estimator, offdiag=off)[0]
        wm = estimate(W0 - eps * dW, prior=w, estimator=estimator, offdiag=off)[0]
        J[:, i] = (wp - wm) / (2 * eps)
    return J


def worst_bias_axis(array, omega, estimator="rotated"):
    """The axis u of the paper's drift pattern (+u on head 0, -u on the others) that
    makes the first-order drift of omega_hat largest: the top right singular vector of
    :func:`drift_gain_matrix` (sign fixed by ``u . (1,1,1) >= 0``).

    Parameters
    ----------
    array, omega, estimator
        As in :func:`drift_gain_matrix`.

    Returns
    -------
    u : ndarray, shape (3,)
        Unit axis.
    gains : ndarray, shape (3,)
        Singular values of J: the drift of ``|omega_hat|`` per unit bias drift, rad/s
        per m/s^2, for the worst, middle and best axes.
    """
    _, sv, Vt = np.linalg.svd(drift_gain_matrix(array, omega, estimator))
    u = Vt[0]
    return (u if u.sum() >= 0 else -u), sv


@dataclass(frozen=True, eq=False)
class SensorErrors:
    """The error sources of an array's sensors; every one is off unless given.

    Parameters
    ----------
    noise : float or array_like, shape (E,), optional
        White-noise standard deviation of each element per sample, m/s^2 (>= 0).
        A float applies to every element. See :func:`noise_from_resolution`.
    bias : BiasDrift, optional
        Bias drift per sensor head.
    position_error : float, optional
        ``delta_r``, m (>= 0): each head's true position is off by this distance.
    position_directions : 'random' or array_like, shape (S, 3)
        Directions ``u_k`` of the position errors (default random unit vectors).
    misalignment : float, optional
        ``theta``, rad (>= 0): each head is rotated by this angle.
    misalignment_axes : 'random' or array_like, shape (S, 3)
        Rotation axes (default random unit vectors).
    specific_force : array_like, shape (3,), optional
        Common specific force at the body origin, constant in the body frame, m/s^2
        (a linear acceleration; gravity on a body that does not turn); default zero
        as in the paper.
    gravity : array_like, shape (3,), optional
        Gravitational acceleration in the world frame, m/s^2, e.g. ``(0, 0, -9.81)``.
        The sensors feel ``-R(t)^T g``, with the attitude ``R(0) = I`` following the
        motion (exact for a constant rotation, second order in dt otherwise).

    Examples
    --------
    The paper's sensors (Sec. "Long-term stability"):

    >>> e = SensorErrors.paper()
    >>> round(float(e.noise), 10), round(e.bias.rate * DAY, 10)
    (4.38786e-05, 5.9e-07)
    """

    noise: object = None
    bias: BiasDrift | None = None
    position_error: float = 0.0
    position_directions: object = "random"
    misalignment: float = 0.0
    misalignment_axes: object = "random"
    specific_force: object = None
    gravity: object = None

    def __post_init__(self):
        if self.noise is not None:
            n = as_nonnegative(self.noise, "noise", "m/s^2")
            object.__setattr__(self, "noise", n)
        if self.bias is not None and not isinstance(self.bias, BiasDrift):
            raise TypeError(f"bias: expected a BiasDrift, got {type(self.bias).__name__}")
        object.__setattr__(self, "position_error", as_nonnegative(self.position_error, "position_error", "m"))
        object.__setattr__(self, "misalignment", as_nonnegative(self.misalignment, "misalignment", "rad"))
        if self.specific_force is not None:
            object.__setattr__(self, "specific_force", as_vector(self.specific_force, "specific_force"))
        if self.gravity is not None:
            object.__setattr__(self, "gravity", as_vector(self.gravity, "gravity"))

    @classmethod
    def paper(cls, noise=True, bias=True, **kw):
        """The paper's sensors: sigma = 7.6e-5/sqrt(3) m/s^2, drift 5.9e-7 m/s^2/day (worst case)."""
        return cls(
            noise=noise_from_resolution(PAPER_RESOLUTION) if noise else None,
            bias=BiasDrift.paper() if bias else None,
            **kw,
        )

    def worst_axis_for(self, array, omega, estimator="rotated"):
        """The axis a 'worst' drift without one takes for this array at ``omega`` (rad/s), else None.

        See :func:`worst_bias_axis`; pass the result to :meth:`realize`.
        """
        if self.bias is None or not self.bias.needs_worst_axis:
            return None
        return worst_bias_axis(array, omega, estimator)[0]

    def realize(self, array, rng, worst_axis=None):
        """Draw the static random parts (directions, axes) for one array.

        Parameters
        ----------
        array : errbudget.Array
        rng : numpy.random.Generator
            Used only for the directions left ``'random'``.
        worst_axis : array_like, shape (3,), optional
            The axis of a ``'worst'`` bias drift left without one
            (:func:`worst_bias_axis`).

        Returns
        -------
        RealizedErrors
        """
        E, S = array.n_elements, array.n_sensors
        if np.ndim(self.noise) > 1 or (np.ndim(self.noise) == 1 and np.shape(self.noise) != (E,)):
            raise ValueError(f"noise: expected a float or {E} values (one per element), got shape {np.shape(self.noise)}")
        sigma = np.zeros(E) if self.noise is None else np.broadcast_to(np.asarray(self.noise, float), (E,)).copy()
        # fixed draw order, so that each source's directions do not depend on the others
        r_pos, r_mis, r_bias = rng.spawn(3)
        dr = np.zeros((S, 3))
        if self.position_error > 0:
            dr = self.position_error * _directions(self.position_directions, S, r_pos, "position_directions")
        rot = np.broadcast_to(np.eye(3), (S, 3, 3)).copy()
        if self.misalignment > 0:
            axes = _directions(self.misalignment_axes, S, r_mis, "misalignment_axes")
            rot = rotation_about(axes, self.misalignment)
        if self.bias is not None:
            bdir = self.bias.directions(S, r_bias, worst_axis)
            rate, walk = np.full(S, self.bias.rate), np.full(S, self.bias.walk)
        else:
            bdir, rate, walk = np.zeros((S, 3)), np.zeros(S), np.zeros(S)
        s = np.zeros(3) if self.specific_force is None else self.specific_force
        g = np.zeros(3) if self.gravity is None else self.gravity
        return RealizedErrors(sigma, rate, walk, bdir, dr, rot, s, g)


@dataclass(frozen=True, eq=False)
class RealizedErrors:
    """One draw of an array's static errors: every direction fixed.

    Attributes
    ----------
    sigma : ndarray, shape (E,)
        White noise per element, m/s^2.
    bias_rate : ndarray, shape (S,)
        m/s^2/s.
    bias_walk : ndarray, shape (S,)
        m/s^2/sqrt(s).
    bias_directions : ndarray, shape (S, 3)
        Unit drift direction per head.
    position_offsets : ndarray, shape (S, 3)
        ``delta_r u_k``, m.
    rotations : ndarray, shape (S, 3, 3)
        Misalignment ``M_k``.
    specific_force : ndarray, shape (3,)
        Body frame, m/s^2.
    gravity : ndarray, shape (3,)
        World frame, m/s^2.
    """

    sigma: np.ndarray
    bias_rate: np.ndarray
    bias_walk: np.ndarray
    bias_directions: np.ndarray
    position_offsets: np.ndarray
    rotations: np.ndarray
    specific_force: np.ndarray
    gravity: np.ndarray

    def true_design(self, array):
        """Design rows of the real (displaced, misaligned) elements, shape (E, 12)."""
        from .geometry import design_rows

        k = array.sensor
        pos = array.positions + self.position_offsets[k]
        dirs = np.einsum("eji,ej->ei", self.rotations[k], array.directions)  # M_k^T d_e
        return design_rows(pos, dirs)

    def bias_map(self, array):
        """``B[e, k] = d_e . b_k`` for the head k of element e, else 0; shape (E, S)."""
        B = np.zeros((array.n_elements, array.n_sensors))
        k = array.sensor
        B[np.arange(array.n_elements), k] = np.sum(array.directions * self.bias_directions[k], axis=1)
        return B

    @property
    def has_bias(self):
        """True if any head drifts."""
        return bool(np.any(self.bias_rate > 0) or np.any(self.bias_walk > 0))
