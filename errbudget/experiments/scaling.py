"""The paper's scaling law, measured: mean error x l x |omega| / resolution (noise only).

The paper (Sec. "Resolution analysis") states that the error scales as
``||a_hat - a|| / (sqrt(M) l ||omega||)``; on its layout with its white noise
(resolution ``res`` = 7.6e-5 m/s^2) and omega along (1,1,1) the constant is
``c = mean ||omega_hat - omega|| l |omega| / res``, whose first-order value
:func:`errbudget.analysis.symbolic.paper_constant_c` gives in closed form.
:func:`errbudget.report.scaling.write_scaling` renders the rows.
"""
from __future__ import annotations

import numpy as np

from .._validate import as_positive
from ..analysis.simulation import simulate
from ..model.geometry import Array
from ..model.motion import ConstantRotation
from ..model.paper import PAPER_RATES, PAPER_RESOLUTION
from ..model.sources import SOURCES, SensorErrors
from .paper import call_text
from .plan import Call, Plan

__all__ = ["paper_rows", "scaling_plan"]


def paper_rows(duration=2e4, dt=0.25, seed=0, l=1.0, ws=PAPER_RATES):
    """The ``paper scaling`` table: mean error and the scaling-law constant per w.

    Parameters
    ----------
    duration : float
        T of each run, s.
    dt : float
        Sample interval, s.
    seed : int
        Random seed (the same for every w).
    l : float
        Separation of the paper's layout, m.
    ws : sequence of float
        ``|omega|`` of each run, rad/s; ``omega = w (1,1,1)/sqrt(3)``.

    Returns
    -------
    list of dict
        Per w: ``w`` (rad/s), ``mean_error`` (mean ``|omega_hat - omega|``, rad/s),
        ``scaling`` (``mean_error * l * w / resolution``: the paper's scaling-law
        constant, dimensionless) and ``samples``; and the run that made it, the same
        in every row: ``l`` (m), ``duration``, ``dt`` (s), ``seed``, ``resolution``
        (m/s^2), ``estimator``, ``prior``, ``array`` and ``sensors`` (descriptions),
        ``call`` (this call, as text).
    """
    return scaling_plan(duration, dt, seed, l, ws).run()


def _scaling_row(l, w, duration, dt, seed):
    """One w of :func:`paper_rows`: (mean error in rad/s, samples)."""
    r = simulate(Array.paper(l), ConstantRotation.paper(w), SensorErrors.paper(bias=False), duration=duration, dt=dt,
                 prior="self", seed=seed)
    en = np.linalg.norm(r.error, axis=1)
    return float(en.mean()), len(en)


def scaling_plan(duration=2e4, dt=0.25, seed=0, l=1.0, ws=PAPER_RATES):
    """:func:`paper_rows` as a :class:`~errbudget.experiments.plan.Plan`: one call per w.

    Parameters
    ----------
    duration, dt, seed, l, ws
        As :func:`paper_rows`.

    Returns
    -------
    Plan
        Assembling the list of rows.
    """
    duration = as_positive(duration, "duration", "s")
    dt = as_positive(dt, "dt", "s")
    ws = tuple(float(w) for w in ws)
    array = Array.paper(l)
    errors = SensorErrors.paper(bias=False)
    sensors = ", ".join(d for d in (src.describe(errors) for src in SOURCES) if d)
    call = call_text("errbudget.experiments.scaling.paper_rows", duration=duration, dt=dt, seed=seed, l=float(l),
                     ws=ws)

    def assemble(results):
        return [{"w": w, "mean_error": mean, "scaling": float(mean * l * w / PAPER_RESOLUTION), "samples": n,
                 "l": float(l), "duration": duration, "dt": dt, "seed": seed, "resolution": PAPER_RESOLUTION,
                 "estimator": "rotated", "prior": "self", "array": repr(array), "sensors": sensors, "call": call}
                for w, (mean, n) in zip(ws, results)]

    return Plan("scaling", [Call(_scaling_row, dict(l=float(l), w=w, duration=duration, dt=dt, seed=seed))
                            for w in ws], assemble)
