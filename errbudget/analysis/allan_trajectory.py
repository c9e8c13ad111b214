"""The Allan deviation of omega_hat along a trajectory, by the linearised route (:func:`trajectory_allan`).

``omega_hat(t) - omega(t) = J(t) n(t) + J_static(t) v`` with the compiled Jacobians along the
motion: the white part and the deterministic part (the bias ramp and every constant source,
:attr:`errbudget.model.sources.Source.constant`) exactly, the other processes by their
time-mean gains.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .._validate import as_choice, as_int, as_seed, check_memory
from ..model.noise import check_dt as _check_dt
from ..model.sources import SOURCES, constant_offsets, reading_sigma
from .sensitivity import check_estimator, worst_axis_for

__all__ = ["EXACT_PARTS", "TrajectoryAllan", "trajectory_allan"]

#: parts of :class:`TrajectoryAllan` that are exact (to first order) and those approximate
EXACT_PARTS = ("white", "deterministic")


@dataclass
class TrajectoryAllan:
    """The linearised route along a trajectory (:func:`trajectory_allan`).

    Attributes
    ----------
    tau : ndarray, shape (k,)
        Averaging times, s.
    m : ndarray of int, shape (k,)
    n_terms : ndarray of int, shape (k,)
        Second differences behind each point.
    series : errbudget.analysis.allan.AllanDeviation
        The Allan deviation of one realisation of the linearised error series
        ``J(t) n(t)`` (plus the deterministic part), from the same random streams as
        :func:`errbudget.simulate` with the same seed (so it can be compared with the
        simulated run sample by sample).
    parts : dict of ndarray, each (k, 3)
        The expected Allan variance per component: ``'white'`` (exact: the sum over the
        windows of the time-varying variance ``sum_e J_ie(t)^2 sigma_e^2``),
        ``'deterministic'`` (exact: the bias ramp and the static errors through
        ``J(t)``, a series without randomness), and one entry per other process
        (approximate: its time-mean gain ``mean_t G_ii(t)`` times its unit Allan
        variance, exact only when J does not change).
    exact : tuple of str
        The keys of ``parts`` that are exact.
    error : ndarray, shape (n, 3)
        The linearised error series, rad/s.
    """

    tau: np.ndarray
    m: np.ndarray
    n_terms: np.ndarray
    series: object
    parts: dict
    exact: tuple
    error: np.ndarray

    def expected(self, which="total", parts=None):
        """The expected Allan variance, rad^2/s^2, shape (k,) (or (k, 3) for ``which='components'``).

        Parameters
        ----------
        which : {'total', 'axis', 'components'}
        parts : list of str, optional
            Keys of :attr:`parts` (default all).
        """
        keys = list(self.parts) if parts is None else list(parts)
        bad = [k for k in keys if k not in self.parts]
        if bad:
            raise InputError("parts", f"expected keys of {sorted(self.parts)}, got {bad[0]!r:.60}")
        v = sum((self.parts[k] for k in keys), np.zeros((len(self.tau), 3)))
        which = as_choice(which, "which", ("total", "axis", "components"))
        return v.sum(axis=1) if which == "total" else v.mean(axis=1) if which == "axis" else v


def trajectory_allan(array, motion, errors, duration, dt=0.25, estimator="rotated", seed=0, taus="octave",
                     chunk=4096):
    """The Allan deviation of omega_hat along a trajectory, by the linearised route.

    ``omega_hat(t) - omega(t) = J(t) n(t) + J_static(t) v``, with ``J(t) = d omega_hat /
    d y`` from the compiled Jacobians at the trajectory's ``omega(t), alpha(t)`` and specific
    force ``s(t)`` (gravity turning with the body as in the simulator, so that the static
    errors that multiply it are periodic here too)
    (:class:`errbudget.analysis.compiled.CompiledArray`), ``n(t)`` the sensors' additive
    processes drawn from the streams :func:`errbudget.simulate` draws them from (same
    seed, same numbers), and the static errors ``v`` through their own blocks.

    Parameters
    ----------
    array : errbudget.Array
    motion : errbudget.model.motion.Motion
    errors : SensorErrors
    duration, dt : float
        s, as for :func:`errbudget.simulate`.
    estimator : {'rotated', 'naive', 'nullspace', 'nullspace_trace'}
    seed : int or sequence of int or numpy.random.SeedSequence
    taus : str or array_like
        As for :func:`errbudget.analysis.allan.oadev`.
    chunk : int
        Samples per evaluation of the Jacobians.

    Returns
    -------
    TrajectoryAllan

    Raises
    ------
    ValueError, TypeError
        Naming the parameter; ``motion``: ``|omega| = 0`` at a sample (the estimator's
        first-order sensitivity needs a direction of omega), or a singular linearisation.
    """
    from ..model.readings import ReadingModel, fill_x_true, head_delays
    from .compiled import compiled_for
    from .static_draw import realize_static

    errors, est, n, dt, chunk, streams = _checked_run(array, motion, errors, duration, dt, estimator, seed, chunk)
    real = realize_static(array, motion, errors, streams, est.name)
    model = ReadingModel(array, real, dt, streams)
    comp = compiled_for(array, est.name)
    sf = np.asarray(real.specific_force, float)
    g = np.asarray(real.gravity, float)
    gb = g.copy() if np.any(g != 0) else np.zeros(0)  # gravity in the body frame, turned sample by sample
    vals = real.values
    ramp, sig2, constant = _deterministic_inputs(array, errors, vals, dt)
    delays = head_delays(array, real)[array.sensor]  # (E,), s: every 'schedule' record's, to first order
    curvature = sum(s.window_curvature(vals) for s in SOURCES)  # s^2: a window read as its centre's sample

    def scales(om):  # the white noises whose size the rotation sets: (sigma at rest, factor per sample)
        return [x for x in (s.noise_scale(vals, array, om) for s in SOURCES) if x is not None]

    t0 = model.schedule.start  # an atom head's first window's centre
    if t0 and gb.size:  # the attitude at the first sample (as the reading model's)
        w0_, a0_ = motion.sample(np.zeros(1))
        fill_x_true(w0_, a0_, sf, gb, t0, np.empty((1, 12)))
    w0 = motion.sample(np.zeros(1))[0][0]
    worst = worst_axis_for(errors, array, w0, est.name)
    ctx = {"array": array, "dt": dt, "worst_axes": None if worst is None else worst[None]}
    colored = [s for s in errors.active_sources() if s.kind == "process"]
    err = np.empty((n, 3))
    det = np.zeros((n, 3))
    v_white = np.empty((n, 3))
    gsum, models = {}, {}
    for n0 in range(0, n, chunk):
        m = min(chunk, n - n0)
        blocks = {"noise"}.union(b for b, _, _ in constant)
        t, J, Jn, om, X = _chunk_jacobians(comp, motion, est, sf, gb, dt, n0, m, blocks, t0)
        wbar = np.broadcast_to(om[:, None, :], (m, array.n_elements, 3))  # each window's mean omega, to second order
        add = model.additive(n0, m, omega_bar=wbar)
        err[n0:n0 + m] = np.einsum("nie,ne->ni", Jn, add)
        s2 = sig2 + sum(sig**2 * (scale**2 - 1) for sig, scale in scales(om))  # an atom head's contrast (m, E)
        v_white[n0:n0 + m] = np.einsum("nie,ne->ni", Jn**2, np.broadcast_to(s2, (m, array.n_elements)))
        if np.any(delays):  # a head read late: delay * dy/dt, not in the additive part
            det[n0:n0 + m] += np.einsum("nie,ne->ni", Jn, delays * _reading_rates(motion, model.design, om, X, sf, gb,
                                                                                  t, (n - 1) * dt))
        if curvature:  # a window average read as an instantaneous sample: c d^2y/dt^2, second order
            det[n0:n0 + m] += np.einsum("nie,ne->ni", Jn, curvature * _reading_curvature(
                motion, model.design, om, X, sf, gb, t))
        for block, v, additive in constant:
            if additive:
                continue
            det[n0:n0 + m] += J[block] @ v  # not in the readings' additive part: added to the error series
        err[n0:n0 + m] += det[n0:n0 + m]
        for block, v, additive in constant:
            if additive:  # in the additive part already: only in the deterministic series
                det[n0:n0 + m] += J[block] @ v
        if ramp is not None:  # in the additive part already: only in the deterministic series
            det[n0:n0 + m] += np.einsum("nie,e->ni", Jn, ramp) * t[:, None]
        _add_process_gains(colored, errors, vals, Jn, ctx, gsum, models)
    series, parts = _expected_parts(err, det, v_white, gsum, models, dt, taus)
    return TrajectoryAllan(np.asarray(series.tau), np.asarray(series.m), np.asarray(series.n_terms), series, parts,
                           EXACT_PARTS, err)


def _checked_run(array, motion, errors, duration, dt, estimator, seed, chunk):
    """The checked run of :func:`trajectory_allan`: ``(errors, estimator record, n, dt, chunk, streams)``."""
    from .simulation import sample_count
    from .static_draw import N_STREAMS, check_models

    errors = check_models(array, motion, errors)
    est = check_estimator(estimator)
    if est.consumes != "W":
        raise InputError("estimator", f"the trajectory route uses the compiled Jacobians of an estimator from W, not "
                         f"{est.name!r}")
    n = sample_count(duration, dt)
    dt = _check_dt(dt)
    if n < 3:
        raise InputError("duration", f"{n} sample(s) of dt = {dt:g} s; an Allan deviation needs at least 3")
    check_memory(8.0 * n * 3 * 4, "duration", f"the error series of {n:.4g} samples (three components, kept with "
                 "their white variance, deterministic part and phase)")
    motion.check_duration((n - 1) * dt + max(s.check_dt(errors, dt) for s in SOURCES))  # an atom head's window
    chunk = as_int(chunk, "chunk", minimum=1, maximum=1 << 20)
    streams = as_seed(seed).spawn(N_STREAMS)
    return errors, est, n, dt, chunk, streams


def _deterministic_inputs(array, errors, vals, dt):
    """``(ramp, sig2, constant)``: the bias ramp per element (m/s^2/s, shape (E,), or None), the white variance
    per element (shape (E,)) and the constant sources as ``(block, value, additive)``."""
    k = array.sensor
    ramp = None
    if errors.bias is not None and errors.bias.rate > 0:
        ramp = vals["bias_rate"][k] * np.sum(array.directions * vals["bias_directions"][k], axis=1)  # (E,)
    sig2 = reading_sigma(vals, dt) ** 2  # (E,): an atom head's projection noise at rest included
    # every constant source (static, or an additive offset such as the turn-on bias) through its own block; an
    # additive one is in the readings' additive part already, so only in the deterministic series
    constant = [(block, v, src.stage == "additive")
                for src, block, v in constant_offsets(errors.active_sources(), vals)]
    return ramp, sig2, constant


def _reading_rates(motion, design, om, X, sf, gb, t, t_end):
    """``dy_e/dt`` of the true elements along the motion, (m, E), m/s^3: ``G_true dx/dt``, ``dW/dt`` by a central
    difference of the motion (the angular jerk included; one-sided at the run's ends) and ``ds/dt = omega x
    g_body`` from the gravity of each sample (``gb`` non-empty: ``g_body = sf - s``)."""
    from ..model.readings import fill_x_true

    h = 1e-6 * max(t_end, 1.0)
    lo, hi = np.maximum(t - h, 0.0), np.minimum(t + h, t_end)
    W = []
    for ts in (lo, hi):
        o, a = motion.sample(ts)
        Xs = np.empty((len(ts), 12))
        fill_x_true(np.ascontiguousarray(o, float), np.ascontiguousarray(a, float), np.zeros(3), np.zeros(0), 1.0, Xs)
        W.append(Xs[:, :9])
    xdot = np.zeros((len(t), 12))
    xdot[:, :9] = (W[1] - W[0]) / (hi - lo)[:, None]
    if gb.size:
        xdot[:, 9:] = np.cross(om, sf - X[:, 9:12])
    return xdot @ design.T


def _reading_curvature(motion, design, om, X, sf, gb, t):
    """``d^2y_e/dt^2`` of the true elements along the motion, (m, E), m/s^4: ``d^2W/dt^2`` by a central second
    difference of the motion (the angular jerk included; the motion is known over the windows, which reach past
    both ends of the samples), and ``s'' = -(g' x omega + g x alpha)``, ``g' = g x omega`` with the gravity of
    each sample (``gb`` non-empty: ``g_body = sf - s``)."""
    from ..model.readings import fill_x_true

    h = 1e-3
    W = []
    for ts in (t - h, t, t + h):
        o, a = motion.sample(ts)
        Xs = np.empty((len(ts), 12))
        fill_x_true(np.ascontiguousarray(o, float), np.ascontiguousarray(a, float), np.zeros(3), np.zeros(0), 1.0, Xs)
        W.append(Xs[:, :9])
    xdd = np.zeros((len(t), 12))
    xdd[:, :9] = (W[2] - 2 * W[1] + W[0]) / h**2
    if gb.size:
        _, al = motion.sample(t)
        g = sf - X[:, 9:12]
        xdd[:, 9:] = -(np.cross(np.cross(g, om), om) + np.cross(g, al))
    return xdd @ design.T


def _chunk_jacobians(comp, motion, est, sf, gb, dt, n0, m, blocks, t0=0.0):
    """``(t, J, J['noise'], omega, X)`` for samples ``n0 .. n0 + m - 1``: the Jacobians at the trajectory's omega,
    alpha and specific force (``X`` (m, 12), ``[vec W; s]``); a ValueError naming ``motion`` where omega is zero or
    the linearisation singular."""
    from ..model.readings import fill_x_true

    t = (n0 + np.arange(m)) * dt + t0
    om, al = motion.sample(t)
    om, al = np.ascontiguousarray(om, float), np.ascontiguousarray(al, float)
    at_rest = np.all(om == 0, axis=1)
    if np.any(at_rest):  # the Jacobians' own refusal would name their omega, not a parameter of this function
        i = int(np.flatnonzero(at_rest)[0])
        raise InputError("motion", f"|omega| = 0 at t = {t[i]:g} s; the {est.name!r} estimator's first-order "
                         "sensitivity needs a direction of omega (the centripetal estimators do not observe "
                         "omega at rest), so the linearised route has no Allan deviation there; use "
                         "errbudget.simulate and errbudget.analysis.allan.oadev of its error")
    X = np.empty((m, 12))
    fill_x_true(om, al, sf, gb, dt, X)  # the specific force of each sample, gravity turning with the body
    with np.errstate(all="ignore"):  # a singular linearisation: refused just below
        _, J = comp.jacobians_many(om, al, X[:, 9:12], blocks=blocks)
    Jn = J["noise"]  # (m, 3, E)
    if not np.all(np.isfinite(Jn)):
        i = int(np.flatnonzero(~np.all(np.isfinite(Jn.reshape(m, -1)), axis=1))[0])
        raise InputError("motion", f"at t = {t[i]:g} s, omega = {np.array2string(np.asarray(om[i]), precision=6)} "
                         f"rad/s, the {est.name!r} estimator has no finite first-order sensitivity (singular "
                         "there); the simulator gives the error")
    return t, J, Jn, om, X


def _add_process_gains(colored, errors, vals, Jn, ctx, gsum, models):
    """Add one chunk's time-summed gains of the approximate processes to ``gsum`` (and their unit models to
    ``models``), by key."""
    for src in colored:
        for term in src.allan_terms(errors, vals, Jn, ctx):
            if term["process"] in ("white", "ramp"):
                continue  # exact parts
            key = term["source"] if term["source"] != "bias" else f"bias:{term['process']}"
            g = np.einsum("nii->ni", term["gains"]).sum(axis=0)
            gsum[key] = gsum.get(key, 0.0) + g
            models[key] = term["model"]


def _expected_parts(err, det, v_white, gsum, models, dt, taus):
    """``(series, parts)``: the Allan deviation of the error series and the expected Allan variance per part
    (:attr:`TrajectoryAllan.parts`)."""
    from .allan import oadev

    series = oadev(err, dt, taus)
    ms, N = np.asarray(series.m), len(err)
    # white, exact: E sigma^2(m) = sum_{j=2m}^{N} (C_j - C_{j-2m}) / (2 m^2 (N + 1 - 2m)), C the cumulative variance
    C = np.concatenate([np.zeros((1, 3)), np.cumsum(v_white, axis=0)])
    white = np.stack([(C[2 * q:].sum(axis=0) - C[:N + 1 - 2 * q].sum(axis=0)) / (2.0 * q * q * (N + 1 - 2 * q))
                      for q in ms])
    parts = {"white": white}
    det_dev = oadev(det, dt, series.m * dt) if np.any(det != 0) else None
    parts["deterministic"] = np.zeros_like(white) if det_dev is None else np.asarray(det_dev.dev) ** 2
    for key, g in gsum.items():
        parts[key] = (g / N)[None, :] * models[key].avar(ms * dt, dt)[:, None]
    return series, parts
