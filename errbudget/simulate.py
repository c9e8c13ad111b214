"""The Monte-Carlo simulator: readings over time, and omega estimated as the paper does.

:func:`simulate` draws the sensors' readings sample by sample (model in
:mod:`errbudget.sensors`), fits W and s by least squares with the *nominal* array
(:mod:`errbudget.geometry`) and estimates omega and alpha
(:mod:`errbudget.estimators`). It works in chunks: memory is bounded by the chunk
size plus what is kept, and :func:`iter_simulate` hands the chunks out one by one for
runs too long to keep (for example streaming Allan deviations).

Randomness. ``seed`` feeds ``numpy.random.SeedSequence(seed).spawn(4)``: one stream
each for the static errors (directions, axes), the white noise, the bias random walk
and the external-gyro prior. Each stream is drawn in time order, so the numbers
depend only on ``seed``, never on ``chunk`` (tests/test_simulate.py checks this).
The noise of the next chunk is drawn in a background thread while the compiled loop
runs on the current one (numpy's generators and the numba loop release the GIL).

Times are ``t_n = n dt`` for ``n = 0 .. round(duration/dt) - 1``.
"""
from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from ._validate import as_int, as_positive, as_vector
from .estimators import _PRIOR_GIVEN, _PRIOR_SELF, _PRIOR_TRUE, GyroPrior, _estimate_stack, _method_id, _ml_stack
from .geometry import check_array
from .kinematics import W_matrix, omega_squared
from .motion import Motion
from .sensors import SensorErrors

__all__ = ["simulate", "iter_simulate", "static_errors", "ensemble", "Ensemble", "SimulationResult", "Chunk"]

DEFAULT_CHUNK = 1 << 15


@njit(cache=True, nogil=True)
def _readings_to_x(omega, alpha, sf, gb, const_motion, base, A, a_identity, NT, z, CT, rate, wstep, zw, wstate, n0, dt,
                   X):
    """Fill X (m, 12) with the least-squares [vec W; s] of the simulated readings.

    ``x = A x_true + N z + C beta`` with ``x_true = [vec W(omega, alpha); sf]``
    (``base = A x_true`` for a constant motion without gravity; ``a_identity`` skips the product when
    there are no static errors), ``NT = N^T`` (E, 12), ``CT = C^T``
    (S, 12), ``beta_k = rate_k t_n + walk_k``, ``walk_k(n) = walk_k(n-1) + wstep_k zw``.
    ``gb`` (3,) is the world-frame gravity seen in the body frame at the current sample,
    or empty: the specific force is then ``sf - gb``, and ``gb`` is advanced from
    sample to sample by the exact rotation ``exp(-[omega_mid]x dt)``, with
    ``omega_mid = omega + alpha dt/2`` (exact for a constant rotation, second order
    otherwise; ``d gb/dt = gb x omega``). The twelve entries are kept in scalars: this
    loop runs at memory speed.
    """
    m = X.shape[0]
    S = rate.shape[0]
    E = NT.shape[0] if z.shape[0] > 0 else 0
    has_walk = zw.shape[0] > 0
    xt = np.empty(12)
    xl = np.empty(12)
    for j in range(12):
        xl[j] = base[j]
    grav = gb.shape[0] > 0
    for i in range(m):
        if grav or not const_motion:
            w0, w1, w2 = omega[i, 0], omega[i, 1], omega[i, 2]
            a0, a1, a2 = alpha[i, 0], alpha[i, 1], alpha[i, 2]
            ww = w0 * w0 + w1 * w1 + w2 * w2
            xt[0] = w0 * w0 - ww
            xt[1] = w0 * w1 - a2
            xt[2] = w0 * w2 + a1
            xt[3] = w1 * w0 + a2
            xt[4] = w1 * w1 - ww
            xt[5] = w1 * w2 - a0
            xt[6] = w2 * w0 - a1
            xt[7] = w2 * w1 + a0
            xt[8] = w2 * w2 - ww
            xt[9] = sf[0]
            xt[10] = sf[1]
            xt[11] = sf[2]
            if grav:
                xt[9] -= gb[0]
                xt[10] -= gb[1]
                xt[11] -= gb[2]
                # advance gb by the rotation exp(-[om]x dt), om = omega + alpha dt/2 (Rodrigues)
                o0, o1, o2 = w0 + 0.5 * dt * a0, w1 + 0.5 * dt * a1, w2 + 0.5 * dt * a2
                on = np.sqrt(o0 * o0 + o1 * o1 + o2 * o2)
                if on > 0.0:
                    k0, k1, k2 = -o0 / on, -o1 / on, -o2 / on
                    th = on * dt
                    cth, sth = np.cos(th), np.sin(th)
                    g0, g1, g2 = gb[0], gb[1], gb[2]
                    kg = k0 * g0 + k1 * g1 + k2 * g2
                    gb[0] = g0 * cth + (k1 * g2 - k2 * g1) * sth + k0 * kg * (1.0 - cth)
                    gb[1] = g1 * cth + (k2 * g0 - k0 * g2) * sth + k1 * kg * (1.0 - cth)
                    gb[2] = g2 * cth + (k0 * g1 - k1 * g0) * sth + k2 * kg * (1.0 - cth)
            if a_identity:
                for j in range(12):
                    xl[j] = xt[j]
            else:
                for j in range(12):
                    acc = 0.0
                    for k in range(12):
                        acc += A[j, k] * xt[k]
                    xl[j] = acc
        x0, x1, x2, x3, x4, x5 = xl[0], xl[1], xl[2], xl[3], xl[4], xl[5]
        x6, x7, x8, x9, x10, x11 = xl[6], xl[7], xl[8], xl[9], xl[10], xl[11]
        for e in range(E):
            ze = z[i, e]
            r = NT[e]
            x0 += r[0] * ze
            x1 += r[1] * ze
            x2 += r[2] * ze
            x3 += r[3] * ze
            x4 += r[4] * ze
            x5 += r[5] * ze
            x6 += r[6] * ze
            x7 += r[7] * ze
            x8 += r[8] * ze
            x9 += r[9] * ze
            x10 += r[10] * ze
            x11 += r[11] * ze
        if S > 0:
            t = (n0 + i) * dt
            for k in range(S):
                if has_walk and n0 + i > 0:
                    wstate[k] += wstep[k] * zw[i, k]
                b = rate[k] * t + wstate[k]
                r = CT[k]
                x0 += r[0] * b
                x1 += r[1] * b
                x2 += r[2] * b
                x3 += r[3] * b
                x4 += r[4] * b
                x5 += r[5] * b
                x6 += r[6] * b
                x7 += r[7] * b
                x8 += r[8] * b
                x9 += r[9] * b
                x10 += r[10] * b
                x11 += r[11] * b
        X[i, 0], X[i, 1], X[i, 2], X[i, 3], X[i, 4], X[i, 5] = x0, x1, x2, x3, x4, x5
        X[i, 6], X[i, 7], X[i, 8], X[i, 9], X[i, 10], X[i, 11] = x6, x7, x8, x9, x10, x11


@dataclass
class Chunk:
    """One chunk of a run (see :func:`iter_simulate`); arrays as in :class:`SimulationResult`."""

    start: int
    t: np.ndarray
    omega: np.ndarray
    alpha: np.ndarray
    omega_hat: np.ndarray
    alpha_hat: np.ndarray
    x_hat: np.ndarray | None = None


@dataclass
class SimulationResult:
    """The record of a run.

    Attributes
    ----------
    dt : float
        Sample interval, s.
    omega, alpha : ndarray, shape (n, 3)
        True angular velocity (rad/s) and acceleration (rad/s^2); read-only
        broadcast views for a constant rotation.
    omega_hat, alpha_hat : ndarray, shape (n, 3)
        Estimates, rad/s and rad/s^2.
    W_hat : ndarray, shape (n, 3, 3) or None
        Least-squares W (1/s^2), if asked for (``keep_W=True``).
    s_hat : ndarray, shape (n, 3) or None
        Least-squares specific force at the origin (m/s^2), with ``W_hat``.
    meta : dict
        The run's settings (array, motion, errors, estimator, prior, seed).
    """

    dt: float
    omega: np.ndarray
    alpha: np.ndarray
    omega_hat: np.ndarray
    alpha_hat: np.ndarray
    W_hat: np.ndarray | None = None
    s_hat: np.ndarray | None = None
    meta: dict = field(default_factory=dict)

    @property
    def t(self):
        """Sample times ``n dt``, shape (n,), s."""
        return np.arange(len(self.omega_hat)) * self.dt

    @property
    def error(self):
        """``omega_hat - omega``, shape (n, 3), rad/s."""
        return self.omega_hat - self.omega

    def summary(self):
        """Headline numbers of the run, as a dict (rad/s)."""
        e = self.error
        en = np.linalg.norm(e, axis=1)
        flips = np.sum(np.einsum("ij,ij->i", self.omega_hat, self.omega) < 0)
        return {
            "samples": len(e),
            "duration_s": len(e) * self.dt,
            "mean_error_norm": float(en.mean()),
            "rms_error": [float(v) for v in np.sqrt(np.mean(e**2, axis=0))],
            "mean_error": [float(v) for v in e.mean(axis=0)],
            "max_error_norm": float(en.max()),
            "sign_flips": int(flips),
        }

    def save(self, path):
        """Write the run to a ``.npz`` file (numpy arrays, settings as JSON text).

        Parameters
        ----------
        path : str or path-like
        """
        import json

        arrays = {"t": self.t, "omega": np.asarray(self.omega), "alpha": np.asarray(self.alpha),
                  "omega_hat": self.omega_hat, "alpha_hat": self.alpha_hat}
        if self.W_hat is not None:
            arrays["W_hat"], arrays["s_hat"] = self.W_hat, self.s_hat
        arrays["meta_json"] = np.array(json.dumps(self.meta, default=str))
        np.savez(path, **arrays)


def _parse_prior(prior, motion, prior0):
    if isinstance(prior, GyroPrior):
        return _PRIOR_GIVEN, prior
    if prior == "true":
        return _PRIOR_TRUE, None
    if prior == "self":
        if prior0 is None:
            prior0 = motion.sample(np.zeros(1))[0][0]
            name = "prior0 (default: the true omega at t = 0)"
        else:
            name = "prior0"
        p0 = as_vector(prior0, "prior0")
        if np.linalg.norm(p0) == 0:
            raise ValueError(f"{name}: |omega| = 0, the self-contained prior needs a starting direction")
        return _PRIOR_SELF, p0
    raise ValueError(f"prior: expected 'true', 'self' or GyroPrior(sigma), got {prior!r}")


def static_errors(array, motion, errors, seed=0, estimator="rotated"):
    """The static errors a run with this seed draws (directions, axes; :meth:`SensorErrors.realize`).

    The first of the run's four ``SeedSequence(seed).spawn(4)`` streams; a 'worst'
    drift without an axis takes :func:`errbudget.sensors.worst_bias_axis` at the
    motion's initial omega.

    Returns
    -------
    errbudget.sensors.RealizedErrors
    """
    ss_static = np.random.SeedSequence(seed).spawn(4)[0]
    worst = errors.worst_axis_for(array, motion.sample(np.zeros(1))[0][0], estimator)
    return errors.realize(array, np.random.default_rng(ss_static), worst)


def iter_simulate(array, motion, errors=None, duration=2000.0, dt=0.25, estimator="rotated", prior="true",
                  seed=0, prior0=None, keep_W=False, chunk=DEFAULT_CHUNK):
    """Run the simulation chunk by chunk; yields :class:`Chunk` records in time order.

    Parameters are those of :func:`simulate`. The chunks' arrays are fresh for each
    chunk and may be kept. The inputs are checked here, before the first chunk.

    Returns
    -------
    iterator of Chunk
    """
    check_array(array)
    if not isinstance(motion, Motion):
        raise TypeError(f"motion: expected an errbudget motion (ConstantRotation, ...), got {type(motion).__name__}")
    errors = SensorErrors() if errors is None else errors
    if not isinstance(errors, SensorErrors):
        raise TypeError(f"errors: expected SensorErrors, got {type(errors).__name__}")
    dt = as_positive(dt, "dt", "s")
    duration = as_positive(duration, "duration", "s")
    n = int(round(duration / dt))
    if n < 1:
        raise ValueError(f"duration: {duration:g} s is shorter than one sample (dt = {dt:g} s)")
    chunk = as_int(chunk, "chunk", minimum=1)
    motion.check_duration((n - 1) * dt)
    mid = _method_id(estimator)
    if array.mode == "nonlinear" and mid != 3:
        raise ValueError(f"estimator: array {array.name!r} observes omega only nonlinearly (mode 'nonlinear'); "
                         "use estimator='ml'")
    kind, pinfo = _parse_prior(prior, motion, prior0)
    if mid == 1 and kind == _PRIOR_TRUE and motion.constant and np.linalg.norm(motion.omega) == 0:
        raise ValueError("omega: |omega| = 0; the 'rotated' estimator with prior 'true' needs a direction")

    _, ss_noise, ss_walk, ss_gyro = np.random.SeedSequence(seed).spawn(4)
    real = static_errors(array, motion, errors, seed, estimator)
    P = array.pinv
    G1 = real.true_design(array)
    A = P @ G1
    a_identity = bool(np.array_equal(G1, array.design))
    if a_identity:
        A = np.eye(12)  # no static errors: exactly the identity, not P G0 up to rounding
    if array.mode == "offdiag":  # the unobserved diagonal of W stays 0, as in Array.fit_W
        A[[0, 4, 8]] = 0.0
        a_identity = False
    NT = np.ascontiguousarray((P * real.sigma[None, :]).T)
    has_noise = bool(np.any(real.sigma > 0))
    CT = np.ascontiguousarray((P @ real.bias_map(array)).T)
    rate = real.bias_rate.copy() if real.has_bias else np.zeros(0)
    wstep = real.bias_walk * np.sqrt(dt) if real.has_bias else np.zeros(0)
    has_walk = bool(np.any(wstep > 0))
    wstate = np.zeros(len(rate))
    sf = real.specific_force
    grav_on = bool(np.any(real.gravity != 0))
    gb = real.gravity.copy() if grav_on else np.zeros(0)  # body = world frame at t = 0
    const = motion.constant
    x_true0 = np.concatenate([omega_squared(motion.omega).ravel(), sf]) if const else np.zeros(12)
    base = A @ x_true0  # the least-squares x of a constant motion without errors (unused otherwise)

    rng_noise = np.random.default_rng(ss_noise)
    rng_walk = np.random.default_rng(ss_walk)
    rng_gyro = np.random.default_rng(ss_gyro)
    E, S = array.n_elements, len(rate)
    empty2 = np.zeros((0, 1))

    def draw(m):
        z = rng_noise.standard_normal((m, E)) if has_noise else empty2
        zw = rng_walk.standard_normal((m, S)) if has_walk else empty2
        zg = rng_gyro.standard_normal((m, 3)) if kind == _PRIOR_GIVEN else None
        return z, zw, zg

    state = np.zeros(10 if mid == 3 else 7)
    if mid == 3:  # maximum likelihood on the raw readings: y = G1 x_true + noise + bias
        if not np.all(real.sigma > 0):
            raise ValueError("errors: the 'ml' estimator weighs the readings by their white noise; give noise > 0")
        G1T = np.ascontiguousarray(G1.T)
        BT = np.ascontiguousarray(real.bias_map(array).T)
        eye, noNT, noCT, empty0 = np.eye(12), np.zeros((E, 12)), np.zeros((0, 12)), np.zeros(0)
        winv = 1.0 / real.sigma**2
    if kind == _PRIOR_SELF:
        pself = pinfo.reshape(1, 3).copy()
    starts = list(range(0, n, chunk))
    estimate_args = (mid, array.mode == "offdiag", kind)

    def chunks():
        with ThreadPoolExecutor(max_workers=1) as pool:
            fut = pool.submit(draw, min(chunk, n))
            for c, n0 in enumerate(starts):
                m = min(chunk, n - n0)
                z, zw, zg = fut.result()
                if c + 1 < len(starts):
                    fut = pool.submit(draw, min(chunk, n - starts[c + 1]))
                t = (n0 + np.arange(m)) * dt
                om, al = motion.sample(t)
                if mid == 1 and kind == _PRIOR_TRUE and not const:
                    zero = np.flatnonzero(np.all(om == 0, axis=1))
                    if zero.size:
                        raise ValueError(f"omega: |omega| = 0 at t = {t[zero[0]]:g} s; the 'rotated' estimator "
                                         "with prior 'true' needs a direction")
                X = np.empty((m, 12))
                if mid == 3:
                    # the true [vec W; s] (gravity turning with the body), then the readings themselves
                    _readings_to_x(om, al, sf, gb, const and not grav_on, x_true0, eye, True, noNT, empty2, noCT,
                                   empty0, empty0, empty2, empty0, n0, dt, X)
                    Y = X @ G1T
                    if has_noise:
                        Y += z * real.sigma
                    if S:
                        steps = wstep * zw if has_walk else np.zeros((m, S))
                        if has_walk and n0 == 0:
                            steps[0] = 0.0  # beta(t_0) = 0
                        walk = wstate + np.cumsum(steps, axis=0)
                        wstate[:] = walk[-1]
                        Y += (rate[None, :] * t[:, None] + walk) @ BT
                else:
                    _readings_to_x(om, al, sf, gb, const and not grav_on, base, A, a_identity, NT, z, CT, rate,
                                   wstep, zw, wstate, n0, dt, X)
                if kind == _PRIOR_TRUE:
                    pr = om
                elif kind == _PRIOR_SELF:
                    pr = pself
                else:
                    pr = om + pinfo.sigma * zg
                w_hat, a_hat = np.empty((m, 3)), np.empty((m, 3))
                if mid == 3:
                    _ml_stack(np.ascontiguousarray(Y), array.positions, array.directions, winv, kind, pr, dt, state,
                              6, w_hat, a_hat)
                else:
                    _estimate_stack(X, *estimate_args, pr, dt, state, w_hat, a_hat)
                yield Chunk(n0, t, om, al, w_hat, a_hat, X if keep_W else None)

    return chunks()

def simulate(array, motion, errors=None, duration=2000.0, dt=0.25, estimator="rotated", prior="true", seed=0,
             prior0=None, keep_W=False, chunk=DEFAULT_CHUNK, progress=False):
    """Simulate an accelerometer array over time and estimate its angular velocity.

    Parameters
    ----------
    array : errbudget.Array
        The nominal array; the estimator uses its nominal positions and directions.
    motion : errbudget.motion.Motion
        ``ConstantRotation``, ``RandomRotation``, ``SampledTrajectory`` or
        ``paper_trajectory()``.
    errors : SensorErrors, optional
        Sensor errors (default: none, noiseless readings).
    duration : float
        T, s (> 0). The run has ``round(T/dt)`` samples.
    dt : float
        Sample interval, s (> 0).
    estimator : {'rotated', 'naive', 'nullspace'}
        See :mod:`errbudget.estimators`.
    prior : {'true', 'self'} or GyroPrior
        A-priori direction for the sign and the rotated frame.
    seed : int or SeedSequence
        Fixes every random draw (same seed, same numbers).
    prior0 : array_like, shape (3,), optional
        Start of the self-contained prior, rad/s (default the true omega at t = 0).
    keep_W : bool
        Keep the least-squares W and s of every sample (12 floats a sample).
    chunk : int
        Samples per chunk (memory ~ 200 bytes x chunk x elements); the numbers do not
        depend on it.
    progress : bool
        Show a progress bar (tqdm) over the chunks.

    Returns
    -------
    SimulationResult

    Raises
    ------
    ValueError
        Bad shapes or values (named), an unobservable array (raised by ``Array``),
        ``|omega| = 0`` where the estimator needs a direction.

    Examples
    --------
    >>> import errbudget as eb
    >>> r = eb.simulate(eb.Array.paper(1.0), eb.ConstantRotation.paper(1.0),
    ...                 eb.SensorErrors.paper(bias=False), duration=100.0, dt=0.25, seed=1)
    >>> r.omega_hat.shape
    (400, 3)
    """
    n = int(round(as_positive(duration, "duration", "s") / as_positive(dt, "dt", "s")))
    it = iter_simulate(array, motion, errors, duration, dt, estimator, prior, seed, prior0, keep_W, chunk)
    w_hat = np.empty((n, 3))
    a_hat = np.empty((n, 3))
    X = np.empty((n, 12)) if keep_W else None
    if motion.constant:
        omega, alpha = motion.sample(np.zeros(n))
    else:
        omega, alpha = np.empty((n, 3)), np.empty((n, 3))
    from tqdm import tqdm

    with tqdm(total=n, unit="sample", unit_scale=True, desc="simulate", disable=not progress) as bar:
        for ch in it:
            sl = slice(ch.start, ch.start + len(ch.t))
            w_hat[sl], a_hat[sl] = ch.omega_hat, ch.alpha_hat
            if not motion.constant:
                omega[sl], alpha[sl] = ch.omega, ch.alpha
            if keep_W:
                X[sl] = ch.x_hat
            bar.update(len(ch.t))
    meta = {
        "array": array.to_dict(),
        "motion": repr(motion),
        "errors": repr(errors),
        "duration": float(duration),
        "dt": float(dt),
        "estimator": estimator,
        "prior": repr(prior),
        "seed": repr(seed),
    }
    W_hat = X[:, :9].reshape(n, 3, 3) if keep_W else None
    s_hat = X[:, 9:] if keep_W else None
    return SimulationResult(float(dt), omega, alpha, w_hat, a_hat, W_hat, s_hat, meta)


@dataclass
class Ensemble:
    """Independent realisations of the array at one instant (see :func:`ensemble`).

    Attributes
    ----------
    omega : ndarray, shape (3,)
        True angular velocity, rad/s.
    omega_hat : ndarray, shape (n, 3)
        One estimate per member, rad/s.
    """

    omega: np.ndarray
    omega_hat: np.ndarray

    @property
    def error(self):
        """``omega_hat - omega``, shape (n, 3), rad/s."""
        return self.omega_hat - self.omega


def ensemble(array, omega, errors, n, alpha=None, duration=None, estimator="rotated", seed=0):
    """Monte Carlo over independent realisations at one instant, every error redrawn.

    Each member draws its own static errors (directions of the position errors,
    misalignment axes, 'random' drift directions; :meth:`SensorErrors.realize`), its
    white noise, and its bias after ``duration`` (``rate T + walk sqrt(T) z``, the
    simulator's model at ``t = T``); the readings, the least squares with the nominal
    array and the estimator (prior: the true omega) are those of :func:`simulate`. This
    is the Monte-Carlo reference of the linearised budget (:func:`errbudget.budget`).

    Parameters
    ----------
    array : errbudget.Array
    omega : array_like, shape (3,)
        rad/s.
    errors : SensorErrors
    n : int
        Members.
    alpha : array_like, shape (3,), optional
        rad/s^2.
    duration : float, optional
        Time since the biases were zero, s (default: no bias).
    estimator : str
    seed : int

    Returns
    -------
    Ensemble
    """
    check_array(array)
    w = as_vector(omega, "omega")
    if np.linalg.norm(w) == 0:
        raise ValueError("omega: |omega| = 0; the estimator needs a direction")
    al = np.zeros(3) if alpha is None else as_vector(alpha, "alpha")
    n = as_int(n, "n", minimum=1)
    mid = _method_id(estimator)
    T = 0.0 if duration is None else as_positive(duration, "duration", "s")
    ss = np.random.SeedSequence(seed)
    ss_static, ss_noise = ss.spawn(2)
    worst = errors.worst_axis_for(array, w, estimator)
    E, S = array.n_elements, array.n_sensors
    G = np.empty((n, E, 12))
    B = np.empty((n, E, S))
    sig = None
    for i, child in enumerate(ss_static.spawn(n)):
        real = errors.realize(array, np.random.default_rng(child), worst)
        G[i] = real.true_design(array)
        B[i] = real.bias_map(array)
        sig = real.sigma
    s_force = real.specific_force - real.gravity  # body = world frame at t = 0
    x_true = np.concatenate([W_matrix(w, al).ravel(), s_force])
    rng = np.random.default_rng(ss_noise)
    y = np.einsum("nek,k->ne", G, x_true) + sig * rng.standard_normal((n, E))
    if errors.bias is not None and T > 0:
        beta = errors.bias.rate * T + errors.bias.walk * np.sqrt(T) * rng.standard_normal((n, S))
        y += np.einsum("nes,ns->ne", B, np.broadcast_to(beta, (n, S)))
    X = np.ascontiguousarray(y @ array.pinv.T)
    out_w, out_a = np.empty((n, 3)), np.empty((n, 3))
    prior = np.ascontiguousarray(np.broadcast_to(w, (n, 3)))
    _estimate_stack(X, mid, array.mode == "offdiag", _PRIOR_GIVEN, prior, 0.0, np.zeros(7), out_w, out_a)
    return Ensemble(w, out_w)
