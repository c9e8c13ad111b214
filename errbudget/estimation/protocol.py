"""One protocol for every estimator of omega: what it consumes and how it runs a chunk.

An :class:`Estimator` says what it reads (``consumes``: ``'W'``, the least-squares W
of the readings, or ``'readings'``, the raw readings) and which arrays it can read
(:meth:`Estimator.check`); :meth:`Estimator.start` returns an
:class:`EstimatorRun`, which carries the estimator's state from chunk to chunk
(the self-contained prior, a filter's covariance, ...) and turns each chunk of
readings into omega_hat and alpha_hat. The simulator, the ensemble and the
sweeps only use this protocol; a new estimator (a Kalman filter, say) is one more
entry of :data:`ESTIMATORS`.

===================  ===========  ======================================================
name                 consumes     what it is
===================  ===========  ======================================================
``rotated``          W            the paper's rotated frame (after Cardou & Angeles 2008)
``naive``            W            square roots in the body frame
``nullspace``        W            eigenvector of W_S with eigenvalue nearest 0, scaled
                                  to ``|omega|^2 = (lambda_max(W_S) - tr W_S)/2``
``nullspace_trace``  W            the same eigenvector, ``|omega|^2 = -tr(W_S)/2``
                                  (the former ``nullspace``)
``ml``               readings     maximum likelihood, Gauss-Newton (Skog et al. 2016)
``fused``            W            extended Kalman filter on omega: alpha integrated,
                                  updated with W_S (:mod:`errbudget.estimation.fusion`)
``integrate``        W            alpha integrated alone (the filter without updates)
``hybrid``           W            a Kalman filter on omega and a gyroscope's bias, fusing
                                  the gyroscope (the run's prior) with the array
===================  ===========  ======================================================
"""
from __future__ import annotations

# numpy is imported where it is used: the command line reads METHODS without loading it
# (errbudget --help stays under 0.3 s)

__all__ = ["ESTIMATORS", "Estimator", "EstimatorRun", "FusedEstimator", "HybridEstimator", "IntegrateEstimator",
           "MLEstimator", "METHODS", "MAX_ITERS", "TURN_ON_BIAS_MAX", "WEstimator", "W_METHODS", "get_estimator"]

MAX_ITERS = 1000  #: the most Gauss-Newton steps per sample of the 'ml' estimator
#: the largest ``turn_on_bias`` of :class:`HybridEstimator`, rad/s: its square, a variance of the filter's state, is
#: then 1e300, within the float range with room for the filter's sums (1e200 made them overflow)
TURN_ON_BIAS_MAX = 1e150


class EstimatorRun:
    """The state of one estimator over one run (returned by :meth:`Estimator.start`)."""

    def step(self, Y, prior, t):
        """Estimate a chunk of samples, in time order.

        Parameters
        ----------
        Y : ndarray, shape (m, E)
            Readings, m/s^2.
        prior : ndarray, shape (m, 3) or (1, 3)
            :meth:`errbudget.estimation.priors.RunPrior.directions` of the chunk, rad/s.
        t : ndarray, shape (m,)
            Sample times, s (named in errors).

        Returns
        -------
        omega_hat : ndarray, shape (m, 3)
            rad/s.
        alpha_hat : ndarray, shape (m, 3)
            rad/s^2.
        x_hat : ndarray, shape (m, 12) or None
            The least-squares ``[vec W; s]`` (estimators that consume W).
        """
        raise NotImplementedError


class Estimator:
    """An estimator of omega (see the module docstring).

    Attributes
    ----------
    name : str
    consumes : {'W', 'readings'}
    """

    name = ""
    consumes = "W"

    def check(self, array, sigma=None):
        """Raise ValueError if this estimator cannot read ``array``.

        Parameters
        ----------
        array : errbudget.Array
        sigma : ndarray, shape (E,), optional
            White noise per element, m/s^2.
        """

    def start(self, array, prior, dt, sigma=None):
        """Begin a run.

        Parameters
        ----------
        array : errbudget.Array
            The nominal array.
        prior : errbudget.estimation.priors.RunPrior
        dt : float
            Sample interval, s.
        sigma : ndarray, shape (E,), optional
            White noise per element, m/s^2 (the weights of estimators that need them).

        Returns
        -------
        EstimatorRun
        """
        raise NotImplementedError

    def __repr__(self):
        return f"<estimator {self.name!r} ({self.consumes})>"


W_MAX_ = 1e300  # errbudget.estimation.w_estimators.W_MAX (not imported here: numpy stays unloaded)


class _WRun(EstimatorRun):
    def __init__(self, code, array, prior, dt, needs_direction, frame):
        import numpy as np

        from .w_estimators import N_STATE

        self.code, self.prior, self.dt, self.frame = code, prior, float(dt), frame
        self.offdiag = array.mode == "offdiag"
        self.P = np.ascontiguousarray(array.pinv)
        self.state = np.zeros(N_STATE)
        self.needs_direction = needs_direction and not prior.is_recurrence

    def step(self, Y, prior, t):
        import numpy as np

        from .priors import check_directions
        from .w_estimators import _estimate_stack, check_W_total, least_squares

        m = len(Y)
        X = np.empty((m, 12))
        least_squares(np.ascontiguousarray(Y), self.P, X)  # the same rounding in every chunk
        if self.needs_direction:
            if self.prior.name == "true":
                check_directions(np.asarray(prior), "motion", t, "the true omega (prior 'true')")
            else:
                check_directions(np.asarray(prior), "prior", t, "the gyro's direction")
        w, a = np.empty((m, 3)), np.empty((m, 3))
        total = _estimate_stack(X, self.code, self.offdiag, self.prior.kind, np.ascontiguousarray(prior), self.dt,
                                self.state, w, a, self.frame)
        if not total <= W_MAX_:
            if not np.all(np.isfinite(X[:, :9])):
                raise ValueError("readings: non-finite readings (NaN or infinite) reached the estimator")
            check_W_total(total, X, "readings")
        return w, a, X


class WEstimator(Estimator):
    """An estimator from the least-squares W of the readings (``consumes = 'W'``).

    Parameters
    ----------
    name : {'naive', 'rotated', 'nullspace', 'nullspace_trace'}
    frame_angle : float
        ``'rotated'`` only: the free rotation of the rotated frame about
        ``(1,1,1)/sqrt(3)``, rad (``Q = R(frame_angle) Q_0``; 0 is the paper's frame,
        the angle matters modulo ``2 pi/3``; :func:`errbudget.analysis.design.optimal_frame`
        finds the one of least linearised error for an array).
    """

    consumes = "W"
    _CODES = {"naive": 0, "rotated": 1, "nullspace": 2, "nullspace_trace": 3}

    def __init__(self, name, frame_angle=0.0):
        import math

        from .._validate import as_float

        if not isinstance(name, str) or name not in self._CODES:
            raise ValueError(f"name: expected one of {', '.join(map(repr, self._CODES))}, got {name!r:.60}")
        angle = as_float(frame_angle, "frame_angle", "rad")
        if angle != 0 and name != "rotated":
            raise ValueError(f"frame_angle: only the 'rotated' estimator has a frame to turn, not {name!r}")
        self.name = name
        self.code = self._CODES[name]
        self.needs_direction = name == "rotated"
        self.frame_angle = math.remainder(angle, 2 * math.pi / 3) if angle else 0.0

    @property
    def frame(self):
        """The kernels' ``frame`` argument: the rotation about (1,1,1)/sqrt(3), row-major, shape (9,)."""
        from .w_estimators import NO_FRAME, frame_rotation

        return NO_FRAME if self.frame_angle == 0 else frame_rotation(self.frame_angle).reshape(9)

    @property
    def key(self):
        """``(name, frame_angle)``: what identifies the estimator's compiled functions."""
        return (self.name, self.frame_angle)

    def check(self, array, sigma=None):
        """See :meth:`Estimator.check`: arrays observable only nonlinearly have no W.

        Parameters
        ----------
        array : errbudget.Array
        sigma : ndarray, shape (E,), optional
            Unused.
        """
        if array.mode == "nonlinear":
            raise ValueError(f"estimator: array {array.name!r} observes omega only nonlinearly (mode "
                             f"'nonlinear'); {self.name!r} needs W, use estimator='ml'")

    def start(self, array, prior, dt, sigma=None):
        self.check(array)
        return _WRun(self.code, array, prior, dt, self.needs_direction, self.frame)

    def __repr__(self):
        if self.frame_angle:
            return f"<estimator {self.name!r} ({self.consumes}), frame angle {self.frame_angle:.6g} rad>"
        return super().__repr__()


class _MLRun(EstimatorRun):
    def __init__(self, array, prior, dt, sigma, iters):
        import numpy as np

        self.array, self.prior, self.dt, self.iters = array, prior, float(dt), int(iters)
        sigma = np.asarray(sigma, float)
        with np.errstate(over="ignore", under="ignore", divide="ignore"):
            self.winv = 1.0 / sigma**2
        if not (np.all(np.isfinite(self.winv)) and np.all(self.winv > 0)):
            raise ValueError(f"errors: the 'ml' estimator weighs the readings by 1/noise^2, which is not a float "
                             f"for noise {float(sigma.min()):.3g} .. {float(sigma.max()):.3g} m/s^2 (keep it within "
                             "1e-150 .. 1e150)")
        self.state = np.zeros(10)

    def step(self, Y, prior, t):
        import numpy as np

        from .ml import _ml_stack

        m = len(Y)
        w, a = np.empty((m, 3)), np.empty((m, 3))
        _ml_stack(np.ascontiguousarray(Y), self.array.positions, self.array.directions, self.winv, self.prior.kind,
                  np.ascontiguousarray(prior), self.dt, self.state, self.iters, w, a)
        if not np.all(np.isfinite(w)):
            raise ValueError("readings: the maximum-likelihood search did not converge to finite values")
        return w, a, None


class MLEstimator(Estimator):
    """Maximum likelihood on the raw readings (Gauss-Newton per sample; ``consumes = 'readings'``).

    Parameters
    ----------
    iters : int
        Gauss-Newton steps per sample (1 .. :data:`MAX_ITERS`).
    """

    name = "ml"
    consumes = "readings"

    def __init__(self, iters=6):
        from .._validate import as_int

        self.iters = as_int(iters, "iters", minimum=1, maximum=MAX_ITERS)

    def check(self, array, sigma=None):
        """See :meth:`Estimator.check`: the weights need white noise > 0 on every element.

        Parameters
        ----------
        array : errbudget.Array
        sigma : ndarray, shape (E,), optional
            White noise per element, m/s^2.
        """
        import numpy as np

        if sigma is not None and not np.all(np.asarray(sigma) > 0):
            raise ValueError("errors: the 'ml' estimator weighs the readings by their white noise; give noise > 0")

    def start(self, array, prior, dt, sigma=None):
        if sigma is None:
            raise ValueError("errors: the 'ml' estimator weighs the readings by their white noise; give noise > 0")
        self.check(array, sigma)
        return _MLRun(array, prior, dt, sigma, self.iters)


def _filter_rows(Y, P):
    """The least-squares rows ``[vec W; s]`` (m, 12) of a chunk of readings (m, E), checked: the filters' input."""
    import numpy as np

    from .w_estimators import check_W_total, least_squares

    X = np.empty((len(Y), 12))
    least_squares(np.ascontiguousarray(Y), P, X)
    check_W_total(float(np.abs(X[:, :9]).sum()) if len(Y) else 0.0, X, "readings")
    return X


def _filter_failure(what, k, t, omega, readings, Q, R, C, dt, P=None, per_axis=0, gyro_std=0.0):
    """The ValueError of a filter stopped at sample ``k`` (its state ``omega`` and covariance ``P`` those of the
    sample's prediction; ``P`` and ``per_axis`` for the hybrid, whose update factors ``S = H P H^T + R_e``):
    naming ``motion`` where its (finite) rate makes the update singular in float64 (a condition number above
    :data:`errbudget.estimation.fusion.SINGULAR_CONDITION`, of ``R_e`` or ``S``), or ``prior`` (the hybrid's
    gyroscope) where that rate is within 10 times the gyroscope's own error ``gyro_std`` (rad/s: its white noise
    per sample and its bias's prior std), which then set it; else the readings (the ``readings`` of
    :meth:`EstimatorRun.step`: huge or non-finite ones)."""
    import numpy as np

    from .fusion import SINGULAR_CONDITION, measurement_jacobian, noise_condition

    at = f"at sample {k} (t = {t:.6g} s)"
    w = np.asarray(omega, float)
    with np.errstate(all="ignore"):
        rate = float(np.linalg.norm(w))
    cond, which = float("nan"), "R_e"
    if np.all(np.isfinite(w)):
        Hw = measurement_jacobian(w)
        if P is not None:  # the gyro's rows: omega + the sum of the axis's bias states
            Hw = np.vstack([Hw, np.eye(3)])
        cond = noise_condition(Hw, Q, R, C, dt)
        if P is not None and np.all(np.isfinite(P)) and cond <= SINGULAR_CONDITION:  # (False for NaN)
            n = P.shape[0]
            H = np.zeros((9, n))
            H[:, :3] = Hw
            for a in range(3):
                H[6 + a, 3 + a * per_axis: 3 + (a + 1) * per_axis] = 1.0
            Re = R - 0.5 * dt * (Hw @ C + C.T @ Hw.T) + Hw @ (0.25 * Q) @ Hw.T
            lam = np.linalg.eigvalsh(0.5 * ((H @ P @ H.T + Re) + (H @ P @ H.T + Re).T))
            cs = float(lam[-1] / lam[0]) if lam[0] > 0 else float("inf")
            if cs > cond:
                cond, which = cs, "innovation covariance S"
    if np.all(np.isfinite(readings)) and np.isfinite(rate) and rate > 1e3 and 10.0 * gyro_std >= rate:
        return ValueError(f"prior: the gyroscope's error (white noise per sample and bias, {gyro_std:.3g} rad/s) "
                          f"puts the {what}'s omega at {rate:.3g} rad/s {at}, beyond its numerical range for this "
                          f"array, noise and dt (the update's condition number {cond:.3g}); give a gyroscope of "
                          "realistic figures")
    if np.all(np.isfinite(readings)) and np.isfinite(rate) and cond > SINGULAR_CONDITION:  # not NaN: R_e finite
        part = ("update's noise covariance R_e (whose angular-acceleration part grows as |omega|^2)" if which == "R_e"
                else "update's innovation covariance S (omega's variance times |omega|^2 against the readings' "
                     "noise)")
        return ValueError(f"motion: |omega| = {rate:.3g} rad/s {at} is beyond the {what}'s numerical range for this "
                          f"array, noise and dt: its {part} has condition number {cond:.3g} > "
                          f"{SINGULAR_CONDITION:.2g}, singular in float64; use a W estimator ('rotated') at such "
                          "rates")
    if np.all(np.isfinite(readings)) and np.isfinite(rate) and rate > 1e3:
        # finite readings at a high rate: the update lost positive definiteness by rounding (its condition
        # number just below the threshold): the motion's rate is the cause, not the readings
        return ValueError(f"motion: |omega| = {rate:.3g} rad/s {at} is beyond the {what}'s numerical range for this "
                          f"array, noise and dt: its covariance lost positive definiteness in float64 (condition "
                          f"number {cond:.3g}); use a W estimator ('rotated') at such rates")
    return ValueError(f"readings: the {what}'s state became non-finite or its covariance lost positive "
                      f"definiteness {at}; the readings there are "
                      f"{'not finite' if not np.all(np.isfinite(readings)) else 'finite'}")


def _noise_needed(name):
    return ValueError(f"errors: the {name!r} filter derives its noise covariances from the elements' white noise; "
                      "give noise > 0")


class _FusedRun(EstimatorRun):
    def __init__(self, array, prior, dt, sigma, P0, update=True):
        import numpy as np

        from .fusion import N_FUSED_STATE, fused_noise

        self.prior, self.dt, self.P0, self.update = prior, float(dt), P0, bool(update)
        self.P = np.ascontiguousarray(array.pinv)
        self.Q, self.R, self.C = (np.ascontiguousarray(m) for m in fused_noise(array, sigma, self.dt))
        self.state = np.zeros(N_FUSED_STATE)
        self.started = False
        self.std = None
        self.n0 = 0  # samples before this chunk

    def step(self, Y, prior, t):
        import numpy as np

        from .fusion import initial_state, run_chunk

        m = len(Y)
        X = _filter_rows(Y, self.P)
        if not self.started and m:
            u = np.asarray(prior, float)[0] if np.size(prior) else np.zeros(3)
            self.state = initial_state(X[0], np.where(np.isfinite(u), u, 0.0), self.R, self.P0)
            self.started = True
        w, a, std = np.empty((m, 3)), np.empty((m, 3)), np.empty((m, 3))
        bad = run_chunk(X, self.Q, self.R, self.C, self.dt, self.state, w, a, std, self.update)
        if bad >= 0:
            raise _filter_failure("fused filter" if self.update else "integration", self.n0 + bad, float(t[bad]),
                                  self.state[0:3], Y[bad], self.Q, self.R, self.C, self.dt)
        self.n0 += m
        self.std = std
        return w, a, X


class FusedEstimator(Estimator):
    """The fused estimator: an extended Kalman filter on omega from both parts of W (:mod:`.fusion`).

    Parameters
    ----------
    P0 : array_like, shape (3, 3), optional
        The initial covariance of the filter's state (``xi = omega + dt/2 a``, omega's to
        ``Q/4``), (rad/s)^2, symmetric positive definite (default: from the first sample,
        :func:`errbudget.estimation.fusion.initial_state`).

    Notes
    -----
    It needs the white noise of the elements (its noise covariances come from them) and
    a time series: ``simulate`` gives it both; an ensemble of independent samples does
    not suit a filter. Each chunk's own standard deviation of omega_hat is the run's
    attribute ``std`` (rad/s, shape (m, 3)).
    """

    name = "fused"
    consumes = "W"
    needs_noise = True
    is_filter = True
    update = True

    def __init__(self, P0=None):
        import numpy as np

        if P0 is not None:
            if np.iscomplexobj(P0) or isinstance(P0, complex):
                raise TypeError("P0: expected a real 3x3 covariance, (rad/s)^2, got complex values")
            try:
                P = np.asarray(P0, dtype=float) if not isinstance(P0, (str, bytes)) else None
            except (TypeError, ValueError, OverflowError):
                P = None
            if P is None or P.shape != (3, 3) or not np.all(np.isfinite(P)):
                raise ValueError(f"P0: expected a finite 3x3 covariance, got {P0!r:.60}")
            # judged on the correlations D^-1/2 P D^-1/2 (D = diag P; positive definite iff P is), whose entries
            # are near 1 whatever P's scale: P's own products and eigenvalues may overflow (1e300 * ones)
            d = np.sqrt(np.abs(np.diag(P)))
            with np.errstate(all="ignore"):
                Cn = P / d[:, None] / d[None, :]
                ok = (np.all(np.diag(P) > 0) and np.all(np.isfinite(Cn)) and np.allclose(Cn, Cn.T, rtol=1e-12, atol=0)
                      and np.all(np.linalg.eigvalsh(0.5 * (Cn + Cn.T)) > 0))
                if not ok:
                    shown = ", ".join(f"{v:.6g}" for v in np.linalg.eigvalsh(0.5 * P + 0.5 * P.T))
            if not ok:
                raise ValueError(f"P0: expected a symmetric positive-definite covariance (its eigenvalues [{shown}] "
                                 "are not all > 0, or it is not symmetric)")
            tiny = np.finfo(float).tiny
            if np.min(np.diag(P)) < tiny:  # the update reads the information 1/P0: it must be a float
                raise ValueError(f"P0: expected variances >= {tiny:.3g} (rad/s)^2 (the filter's update reads its "
                                 f"inverse, beyond the float range below), got {float(np.min(np.diag(P))):.3g}")
            P0 = 0.5 * (P + P.T)
        self.P0 = P0

    def check(self, array, sigma=None):
        """See :meth:`Estimator.check`: a full least-squares W, and white noise > 0 on every element.

        Parameters
        ----------
        array : errbudget.Array
        sigma : ndarray, shape (E,), optional
            White noise per element, m/s^2.
        """
        import numpy as np

        if array.mode != "full":
            raise ValueError(f"estimator: the {self.name!r} filter reads the whole least-squares W; array "
                             f"{array.name!r} is in mode {array.mode!r}")
        if sigma is not None and not np.all(np.asarray(sigma) > 0):
            raise _noise_needed(self.name)

    def start(self, array, prior, dt, sigma=None):
        if sigma is None:
            raise _noise_needed(self.name)
        self.check(array, sigma)
        return _FusedRun(array, prior, dt, sigma, self.P0, self.update)


class IntegrateEstimator(FusedEstimator):
    """Angular-acceleration integration alone: the fused filter without its updates.

    ``omega_k = omega_{k-1} + dt alpha_hat_{k-1}`` from the first sample's null-space
    estimate (as :class:`FusedEstimator` starts); its own covariance ``P_0 + k Q`` grows
    as a random walk. No 1/|omega| penalty, no correction either: the reference against
    which the fusion's updates are measured.

    Parameters
    ----------
    P0 : array_like, shape (3, 3), optional
        As :class:`FusedEstimator`.
    """

    name = "integrate"
    update = False


class _HybridRun(EstimatorRun):
    def __init__(self, array, prior, dt, sigma, turn_on_bias=None):
        import numpy as np

        from .hybrid import hybrid_model

        if prior.gyroscope is None:
            raise ValueError("prior: the 'hybrid' estimator fuses a gyroscope with the array; give "
                             "prior=Gyroscope(...)")
        self.gyro, self.dt, self.turn_on_bias = prior.gyroscope, float(dt), turn_on_bias
        self.P = np.ascontiguousarray(array.pinv)
        self.model = hybrid_model(array, sigma, self.gyro, self.dt)
        self.per_axis = 1 + self.model["n_gm"]
        n = len(self.model["phi"])
        self.x, self.Pk = np.zeros(n), np.zeros((n, n))
        self.prev_a, self.started = np.zeros(3), np.zeros(1)
        self.first, self.std, self.n0, self.gyro_std = True, None, 0, 0.0

    def _start(self, g0):
        """The state before the first update: omega at the first gyro reading ``g0`` with a variance far larger
        than the first update's posterior (so that the update, which reads ``g0`` and the array's first sample,
        makes the posterior; ``g0`` is not counted twice), the bias states at zero with their prior variances.

        That variance is 1e6 times the smaller of the gyro reading's (its white noise and bias states) and the
        array's first sample's along its worst direction (``1 / lambda_min(H^T R_e^-1 H)`` at ``g0``): both bound
        the posterior's in every direction. Not larger: a variance 1e6 times the gyro's alone, when the array
        reads omega far better (a large turn-on bias, a high rate), made the update's covariance singular in
        float64 (a bare LinAlgError at |omega| = 3e4 rad/s, or a turn-on bias of 10 rad/s at 1 rad/s)."""
        import numpy as np

        from .fusion import SINGULAR_CONDITION, measurement_jacobian, noise_condition

        self.x[:3] = g0
        var = np.array(self.model["stationary"], float)
        white = self.gyro.arw * self.gyro.arw / self.dt
        b = 10.0 * self.gyro.bias_instability + abs(self.gyro.bias)
        own = b * b + white  # (float products: inf beyond the range, no OverflowError)
        for a in range(3):
            base = 3 + a * self.per_axis
            var[base] = own if self.turn_on_bias is None else self.turn_on_bias * self.turn_on_bias
        self.Pk[:, :] = np.diag(var)
        gyro = white + float(var[3:].max(initial=0.0))
        # the gyro's own error, from its figures (a turn_on_bias given to the estimator is not the prior's)
        self.gyro_std = float(np.sqrt(white + max(own, float(np.max(self.model["stationary"], initial=0.0)))))
        md = self.model
        array = np.inf
        if np.all(np.isfinite(g0)):
            with np.errstate(all="ignore"):
                H = measurement_jacobian(np.asarray(g0, float))
                Re = md["R"][:6, :6] - 0.5 * self.dt * (H @ md["C"][:, :6] + md["C"][:, :6].T @ H.T) \
                    + H @ (0.25 * md["Q"][:3, :3]) @ H.T
                Re = 0.5 * (Re + Re.T)
                # R_e singular in float64 at g0 (a huge rate, or a gyro whose first reading is its huge noise):
                # the array's bound is then unknown here, and the first update refuses the state
                # (_filter_failure) as at any sample
                if np.all(np.isfinite(Re)) and noise_condition(H, md["Q"][:3, :3], md["R"][:6, :6], md["C"][:, :6],
                                                               self.dt) <= SINGULAR_CONDITION:
                    lam = np.linalg.eigvalsh(H.T @ np.linalg.solve(Re, H))
                    array = 1.0 / lam[0] if lam[0] > 0 else np.inf
        self.Pk[:3, :3] = 1e6 * min(gyro, array) * np.eye(3)

    def step(self, Y, prior, t):
        import numpy as np

        from .hybrid import run_hybrid_chunk

        m = len(Y)
        X = _filter_rows(Y, self.P)
        G = np.ascontiguousarray(prior, dtype=float)
        if self.first and m:
            self._start(G[0])
            self.first = False
        w, a, std = np.empty((m, 3)), np.empty((m, 3)), np.empty((m, 3))
        md = self.model
        bad = run_hybrid_chunk(X, G, md["phi"], md["Q"], md["R"], md["C"], self.per_axis, self.dt, self.x, self.Pk,
                               self.prev_a, self.started, w, a, std)
        if bad >= 0:
            raise _filter_failure("hybrid filter", self.n0 + bad, float(t[bad]), self.x[:3],
                                  np.concatenate([Y[bad], G[bad]]), md["Q"][:3, :3], md["R"], md["C"], self.dt,
                                  self.Pk, self.per_axis, self.gyro_std)
        self.n0 += m
        self.std = std
        return w, a, X


class HybridEstimator(Estimator):
    """The array fused with a classical gyroscope, whose bias the filter estimates (:mod:`.hybrid`).

    The gyroscope is the run's prior (``prior=Gyroscope(...)``: its readings are simulated
    in the time loop); the array's noise comes from the run's errors.

    Parameters
    ----------
    turn_on_bias : float, optional
        The standard deviation of the gyroscope's unknown constant (turn-on) bias that the
        filter starts with, rad/s (0 .. :data:`TURN_ON_BIAS_MAX`; 0: the bias is known to be the datasheet's, e.g.
        after a calibration). Default ``sqrt((10 B + |b|)^2 + N^2/dt)`` from the gyroscope's
        figures (:mod:`.hybrid`).
    """

    name = "hybrid"
    consumes = "W"
    needs_noise = True
    is_filter = True

    def __init__(self, turn_on_bias=None):
        from .._validate import as_nonnegative

        self.turn_on_bias = None if turn_on_bias is None else as_nonnegative(turn_on_bias, "turn_on_bias", "rad/s")
        if self.turn_on_bias is not None and self.turn_on_bias > TURN_ON_BIAS_MAX:
            raise ValueError(f"turn_on_bias: expected at most {TURN_ON_BIAS_MAX:g} rad/s (its variance, the filter's "
                             f"initial one, must leave the float range room), got {self.turn_on_bias:.3g}")

    def check(self, array, sigma=None):
        """See :meth:`Estimator.check`: as the fused filter's.

        Parameters
        ----------
        array : errbudget.Array
        sigma : ndarray, shape (E,), optional
            White noise per element, m/s^2.
        """
        FusedEstimator.check(self, array, sigma)

    def start(self, array, prior, dt, sigma=None):
        if sigma is None:
            raise _noise_needed(self.name)
        self.check(array, sigma)
        return _HybridRun(array, prior, dt, sigma, self.turn_on_bias)


#: every estimator, by name
ESTIMATORS = {"naive": WEstimator("naive"), "rotated": WEstimator("rotated"), "nullspace": WEstimator("nullspace"),
              "nullspace_trace": WEstimator("nullspace_trace"), "ml": MLEstimator(), "fused": FusedEstimator(),
              "integrate": IntegrateEstimator(), "hybrid": HybridEstimator()}
#: names of every estimator
METHODS = tuple(ESTIMATORS)
#: the estimators that work from W, sample by sample (:func:`errbudget.estimate`)
W_METHODS = tuple(k for k, v in ESTIMATORS.items() if isinstance(v, WEstimator))


def get_estimator(name):
    """The estimator of a name (ValueError naming ``estimator`` otherwise).

    Parameters
    ----------
    name : str or Estimator
        A key of :data:`ESTIMATORS`, or an :class:`Estimator` (returned as is).

    Returns
    -------
    Estimator

    Raises
    ------
    TypeError
        ``name`` neither a string nor an Estimator (e.g. a list).
    ValueError
        An unknown name.
    """
    if isinstance(name, Estimator):
        return name
    if not isinstance(name, str):
        raise TypeError(f"estimator: expected a name, one of {sorted(ESTIMATORS)}, or an Estimator; got "
                        f"{type(name).__name__} {name!r:.60}")
    try:
        return ESTIMATORS[name]
    except KeyError:
        raise ValueError(f"estimator: expected one of {sorted(ESTIMATORS)}, got {name!r:.60}") from None
