"""
Atom-interferometer heads: the usable window, the fringe and the hybrid
=======================================================================

The paper's array with the seed's own sensors: every element a Rb-87 light-pulse atom
interferometer (T = 14 ms, 1e6 atoms, a 2 uK cloud), one shot per 0.25 s. Its usable window
along (1, 1, 1): where the linearisation holds, where the readings leave their fringe, where the
contrast washes out; then the fringe itself on a run, and a hybrid head that tracks it.
"""
import warnings

import numpy as np

import errbudget as eb
from errbudget.analysis.usable_window import usable_window
from errbudget.report.assessment_figures import atom_window_figure

array = eb.Array.paper(1.0)
errors = eb.SensorErrors(atom_head=dict(T=0.014, atoms=1e6, cycle=0.25, temperature=2e-6))
w = usable_window(array, errors, [1, 1, 1])
for k, v in w.to_dict().items():
    print(f"{k:>20}: {v:.4g}" if isinstance(v, float) else f"{k:>20}: {v}")
fig = atom_window_figure(w)

# %%
# The fringe on a run, and a hybrid head
# --------------------------------------
# A random rotation of 0.3 rad/s sweeps each reading over about 180 a_max: pure heads wrap on most shots
# (a FringeWrapWarning with the count); hybrid heads, whose classical accelerometers carry white noise and a
# bias walk, track it with no wrap, and their error is the atom heads' projection noise.
motion = eb.RandomRotation(0.3, timescale=50.0, seed=1)
pure = eb.SensorErrors(atom_head=dict(T=0.014, atoms=1e5))
hybrid = eb.SensorErrors(atom_head=dict(T=0.014, atoms=1e5, hybrid=True), noise=2e-5, random_walk=2e-5)
for name, e in (("pure", pure), ("hybrid", hybrid)):
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        r = eb.simulate(array, motion, e, duration=400.0, dt=0.25, prior="true")
    told = [str(x.message)[:90] for x in rec if issubclass(x.category, eb.FringeWrapWarning)]
    print(f"{name:>7}: wrapped readings {r.meta['fringe_wrapped']}, rms error "
          f"{np.sqrt(np.mean(np.sum((r.omega_hat - r.omega) ** 2, axis=1))):.3g} rad/s", told[:1])

# %%
# The hybrid's Allan deviation
# ----------------------------
# With its default gain (1) the hybrid's output is the atom reading, its fringe resolved: the atom head's
# noise at every tau. With a gain of 0.1 the classical accelerometer (white noise 2e-6 m/s^2 per shot) carries
# the short times and the atom head the long ones: the two curves meet at long tau.
from matplotlib.figure import Figure

quiet = eb.ConstantRotation([0.006, 0.005, 0.004])
fig3 = Figure(figsize=(7.0, 4.6), layout="constrained")
ax = fig3.add_subplot()
for label, e in (("atom head alone", eb.SensorErrors(atom_head=dict(T=0.014, atoms=1e5))),
                 ("hybrid, gain 0.1", eb.SensorErrors(atom_head=dict(T=0.014, atoms=1e5, hybrid=True, hybrid_gain=0.1),
                                                      noise=2e-6))):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = eb.simulate(array, quiet, e, duration=8000.0, dt=0.25, prior="true", seed=4)
    a = eb.oadev(r.omega_hat - r.omega, 0.25)
    dev = np.sqrt(np.mean(a.dev**2, axis=1))
    ax.loglog(a.tau, dev, "o-", ms=3, label=label)
    print(f"{label:>18}: Allan deviation per axis at tau = {a.tau[0]:g} s {dev[0]:.3g}, "
          f"at {a.tau[-1]:g} s {dev[-1]:.3g} rad/s")
ax.set_xlabel("tau (s)")
ax.set_ylabel("Allan deviation per axis (rad/s)")
ax.grid(True, which="both", alpha=0.25)
ax.legend()
