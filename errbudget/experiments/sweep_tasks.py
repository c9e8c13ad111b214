"""The tasks of a sweep (:mod:`errbudget.sweeps`): what one point computes, and its outputs.

Each task takes a run configuration (:class:`errbudget.config.RunConfig`), the point's
``numpy.random.SeedSequence`` and the sweep's ``[task]`` options, and returns its
outputs' values; :data:`TASKS` names them with their dimensions, units and meaning.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from ..errors import InputError

__all__ = ["TASKS", "Output"]


@dataclass(frozen=True)
class Output:
    """One variable of a task's result.

    Attributes
    ----------
    dims : tuple of str
        Its dimensions beyond the sweep's (``('component',)``, ``('tau',)`` or ``()``).
    units : str
        CF / UDUNITS unit string.
    long_name : str
    """

    dims: tuple
    units: str
    long_name: str


def _task_budget(cfg, seed, opts):
    from ..analysis.linear_budget import budget

    w, a = cfg.motion.sample([0.0])
    b = budget(cfg.array, w[0], cfg.errors, alpha=a[0], estimator=cfg.run["estimator"],
               duration=opts.get("duration", cfg.run["duration"]), dt=cfg.run["dt"])
    return {"total_rms": b.total_rms, "rms": np.sqrt(np.diag(b.covariance) + b.offset**2),
            "relative_error": b.total_rms / float(np.linalg.norm(w[0]))}


def _task_datasheet(cfg, seed, opts):
    from ..analysis.allan_budget import allan_budget

    w = cfg.motion.sample([0.0])[0][0]
    b = allan_budget(cfg.array, cfg.errors, w, estimator=cfg.run["estimator"], dt=cfg.run["dt"])
    ds = b.datasheet(0, "given", opts.get("which", "axis"))
    taus = np.asarray(opts["taus"], float)
    at = _multiples(taus, b.dt)  # the sampled series has no other averaging times: NaN at the others
    if not at.any():
        raise InputError("taus", f"none of the averaging times is a multiple of this point's dt = {b.dt:g} s")
    adev = np.full(len(taus), np.nan)
    adev[at] = b.adev(taus[at], None, "given", opts.get("which", "axis"))[0]
    return {"angle_random_walk": ds.angle_random_walk, "bias_instability": ds.bias_instability,
            "rate_random_walk": ds.rate_random_walk, "rate_ramp": ds.rate_ramp, "sigma_min": ds.sigma_min,
            "tau_min": ds.tau_min, "adev": adev}


def _multiples(taus, dt):
    """Which of ``taus`` are multiples ``m dt`` (m >= 1) of ``dt`` (to 1e-9 relative, as the Allan budget)."""
    m = np.rint(taus / dt)
    return (m >= 1) & (np.abs(taus / dt - m) <= 1e-9 * np.maximum(m, 1.0))


def _task_ensemble(cfg, seed, opts):
    from ..analysis.ensemble import ensemble

    w, a = cfg.motion.sample([0.0])
    e = ensemble(cfg.array, w[0], cfg.errors, int(opts.get("members", 1000)), alpha=a[0],
                 duration=opts.get("duration", cfg.run["duration"]), estimator=cfg.run["estimator"], seed=seed).error
    n = np.linalg.norm(e, axis=1)
    return {"rms_error_norm": float(np.sqrt(np.mean(n**2))), "mean_error_norm": float(n.mean()),
            "rms_error": np.sqrt(np.mean(e**2, axis=0)), "mean_error": e.mean(axis=0)}


def _task_simulate(cfg, seed, opts):
    s = cfg.simulate(seed=seed).summary()
    return {"mean_error_norm": s["mean_error_norm"], "rms_error": np.asarray(s["rms_error"]),
            "mean_error": np.asarray(s["mean_error"]), "sign_flips": float(s["sign_flips"])}


def _task_stability(cfg, seed, opts):
    from ..analysis.stability import stability_run

    r = cfg.run
    dt = r["dt"]
    taus = np.asarray(opts["taus"], float)
    at = _multiples(taus, dt)  # the tau grid is the sweep's (the first point's dt): this point's run has only
    if not at.any():  # its own multiples of dt, so it is reduced at those, NaN at the others
        raise InputError("taus", f"none of the averaging times is a multiple of this point's dt = {dt:g} s")
    st = stability_run(cfg.array, cfg.motion, cfg.errors, r["duration"], dt, taus=taus[at],
                       estimator=r["estimator"], prior=r["prior"], seed=seed)
    dev = np.full(len(taus), np.nan)
    got = dict(zip(np.rint(np.asarray(st.adev.tau, float) / dt).astype(np.int64), np.asarray(st.adev.total, float)))
    for k in np.flatnonzero(at):  # by the averaging factor m: the run's tau is m dt, the grid's may differ in ulps
        dev[k] = got.get(int(np.rint(taus[k] / dt)), np.nan)
    return {"adev_total": dev, "mean_error_norm": st.mean_error_norm, "sign_flips": float(st.sign_flips)}


def _task_design(cfg, seed, opts):
    from ..analysis.design import optimize

    n = int(opts.get("n_sensors", cfg.array.n_sensors))
    radius = float(opts.get("radius", 1.0))
    d = optimize(n, ("sphere", radius), opts.get("objective", "A"), n_candidates=int(opts.get("candidates", 200)),
                 seed=seed)
    sigma = float(opts.get("sigma", 7.6e-5 / math.sqrt(3.0)))
    return {"refined": d.refined, "rms_bound": d.rms_bound(sigma, float(opts.get("w", 1.0)))}


#: task name -> (function, outputs); a function takes (RunConfig, SeedSequence, options) and returns a dict of
#: its outputs' values (float, or an ndarray with the output's extra dimensions)
TASKS = {
    "budget": (_task_budget, {
        "total_rms": Output((), "rad s-1", "linearised total rms error of omega_hat"),
        "rms": Output(("component",), "rad s-1", "linearised rms error of omega_hat per component"),
        "relative_error": Output((), "1", "linearised total rms error over |omega|")}),
    "datasheet": (_task_datasheet, {
        "angle_random_walk": Output((), "rad s-1 Hz-1/2", "angle random walk N (IEEE Std 952)"),
        "bias_instability": Output((), "rad s-1", "bias instability B (IEEE Std 952)"),
        "rate_random_walk": Output((), "rad s-2 Hz-1/2", "rate random walk K (IEEE Std 952)"),
        "rate_ramp": Output((), "rad s-2", "rate ramp R (IEEE Std 952)"),
        "sigma_min": Output((), "rad s-1", "minimum of the analytic Allan deviation"),
        "tau_min": Output((), "s", "averaging time of the minimum"),
        "adev": Output(("tau",), "rad s-1", "analytic Allan deviation of omega_hat")}),
    "ensemble": (_task_ensemble, {
        "rms_error_norm": Output((), "rad s-1", "Monte-Carlo rms of ||omega_hat - omega||"),
        "mean_error_norm": Output((), "rad s-1", "Monte-Carlo mean of ||omega_hat - omega||"),
        "rms_error": Output(("component",), "rad s-1", "Monte-Carlo rms error per component"),
        "mean_error": Output(("component",), "rad s-1", "Monte-Carlo mean error per component")}),
    "simulate": (_task_simulate, {
        "mean_error_norm": Output((), "rad s-1", "mean of ||omega_hat - omega|| over the run"),
        "rms_error": Output(("component",), "rad s-1", "rms error per component over the run"),
        "mean_error": Output(("component",), "rad s-1", "mean error per component over the run"),
        "sign_flips": Output((), "1", "samples with omega_hat . omega < 0")}),
    "stability": (_task_stability, {
        "adev_total": Output(("tau",), "rad s-1", "total Allan deviation of omega_hat - omega (simulated run)"),
        "mean_error_norm": Output((), "rad s-1", "mean of ||omega_hat - omega|| over the run"),
        "sign_flips": Output((), "1", "samples with omega_hat . omega < 0")}),
    "design": (_task_design, {
        "refined": Output((), "1", "design criterion after refinement (objective, unit noise and size)"),
        "rms_bound": Output((), "rad s-1", "Cramer-Rao bound on the rms error of omega_hat")}),
}
