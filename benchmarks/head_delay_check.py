"""The per-head sampling delay's linearised rows against the simulator, on the paper's trajectory.

The paper's layout (``Array.paper(1.0)``, four triads, the first at the origin) on the paper's trajectory
(``paper_trajectory(1.0)``, |omega| = 1 rad/s, 2000 s at dt = 0.25 s), the estimator 'rotated', the delay the
only error. K delay sets (default 20): head h read ``tau_h`` late, ``tau_h`` uniform in [0, 5] ms, each set
stated (no draw inside a run); every other set with gravity (9.81 m/s^2 along the world's z, turning with the
body). The reference is :func:`errbudget.simulate`, which samples each delayed head's motion at its own
instants (no first-order approximation; with gravity, the error of the same run without delay is subtracted,
so that the figure is the delay's). Two linearised routes:

- ``trajectory``: :func:`errbudget.analysis.allan_trajectory.trajectory_allan`'s error series (first order in
  the delay, ``dy/dt`` of the motion itself);
- ``budget``: :func:`errbudget.budget` at every 40th sample from that sample's omega, alpha and gravity in the
  body frame (first order, the angular jerk neglected).

Printed per set: the rms of |omega_hat - omega| over the run by the simulator, each route's rms over the
simulator's (the criterion: within 5 % of 1) and the sample-by-sample relative rms difference. The worst
``|ratio - 1|`` of each route closes the table.

The trajectory's rate of change matters to ``budget``, not to the trajectory route: the same paper trajectory
played ten times faster (``paper_trajectory(1.0, duration=201.0)``, run for 200 s) leaves the trajectory route
within 0.12 % and budget() 9.5 % off (4 sets), the angular jerk it neglects then no longer small.

Usage: ``python benchmarks/head_delay_check.py [--quick] [--sets 20]`` (``--quick``: 4 sets of 200 s).
"""
import argparse
import warnings

import numpy as np

import errbudget as eb
from errbudget.analysis.allan_trajectory import trajectory_allan
from errbudget.model.motion import paper_trajectory
from errbudget.model.readings import fill_x_true
from errbudget.model.sources import SensorErrors


def _rms(x):
    return float(np.sqrt(np.mean(np.sum(x**2, axis=1))))


def _gravity_in_body(omega, alpha, gravity, dt):
    """The world's gravity in the body frame at each sample, as the simulator turns it (None without)."""
    if gravity is None:
        return [None] * len(omega)
    gb = np.array(gravity, float)
    X = np.empty((len(omega), 12))
    fill_x_true(np.ascontiguousarray(omega), np.ascontiguousarray(alpha), np.zeros(3), gb, dt, X)
    return -X[:, 9:12]  # s = -g_body without a specific force


def one_set(arr, motion, delays, gravity, duration, dt):
    """``(sim rms, trajectory/sim, budget/sim, trajectory rel. diff, budget rel. diff)`` of one delay set."""
    e = SensorErrors(head_delay=delays, gravity=gravity)
    r = eb.simulate(arr, motion, e, duration=duration, dt=dt, seed=1)
    es = r.omega_hat - r.omega
    if gravity is not None:
        r0 = eb.simulate(arr, motion, SensorErrors(gravity=gravity), duration=duration, dt=dt, seed=1)
        es = es - (r0.omega_hat - r0.omega)
    el = trajectory_allan(arr, motion, e, duration, dt=dt, seed=1).error
    idx = np.arange(0, len(es), 40)
    _, alpha = motion.sample(r.t)
    g_body = _gravity_in_body(r.omega, alpha, gravity, dt)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the single-instant budgets' own first-order notes
        eb_ = np.array([eb.budget(arr, r.omega[i], SensorErrors(head_delay=delays, gravity=g_body[i]),
                                  alpha=alpha[i]).offset for i in idx])
    rs = _rms(es)
    return rs, _rms(el) / rs, _rms(eb_) / _rms(es[idx]), _rms(es - el) / rs, _rms(es[idx] - eb_) / _rms(es[idx])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--sets", type=int, default=20)
    a = ap.parse_args()
    sets, duration, dt = (4, 200.0, 0.25) if a.quick else (a.sets, 2000.0, 0.25)
    arr = eb.Array.paper(1.0)
    motion = paper_trajectory(1.0, duration=2001.0)  # the paper's trajectory (--quick: its first 200 s)
    rng = np.random.default_rng(20261224)
    print(f"{eb.__version__}: paper layout, paper trajectory |omega| = 1 rad/s, {duration:g} s at dt = {dt:g} s, "
          f"{sets} delay sets")
    print(f"{'set':>3} {'gravity':>7} {'delays (ms)':>23} {'sim rms rad/s':>13} {'traj/sim':>9} {'budget/sim':>10} "
          f"{'traj diff':>9} {'budget diff':>11}")
    worst = np.zeros(2)
    for k in range(sets):
        delays = rng.uniform(0.0, 5e-3, arr.n_sensors)
        gravity = [0.0, 0.0, 9.81] if k % 2 else None
        rs, qt, qb, dtj, dbg = one_set(arr, motion, delays, gravity, duration, dt)
        worst = np.maximum(worst, np.abs([qt - 1, qb - 1]))
        ms = " ".join(f"{1e3 * d:.2f}" for d in delays)
        print(f"{k:3d} {'yes' if gravity else 'no':>7} {ms:>23} {rs:13.4g} {qt:9.5f} {qb:10.5f} {dtj:9.2e} {dbg:11.2e}")
    print(f"worst |ratio - 1|: trajectory route {100 * worst[0]:.3g} %, budget() {100 * worst[1]:.3g} % "
          f"(criterion 5 %): {'pass' if worst.max() <= 0.05 else 'FAIL'}")


if __name__ == "__main__":
    main()
