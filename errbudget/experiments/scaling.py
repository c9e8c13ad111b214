"""The paper's scaling law, measured: mean error x l x |omega| / resolution (noise only).

The paper (Sec. "Resolution analysis") states that the error scales as
``||a_hat - a|| / (sqrt(M) l ||omega||)``; on its layout with its white noise
(resolution ``res`` = 7.6e-5 m/s^2) and omega along (1,1,1) the constant is
``c = mean ||omega_hat - omega|| l |omega| / res``, whose first-order value
:func:`errbudget.analysis.symbolic.paper_constant_c` gives in closed form.
"""
from __future__ import annotations

import numpy as np

from ..analysis.simulation import simulate
from ..model.geometry import Array
from ..model.motion import ConstantRotation
from ..model.sources import PAPER_RESOLUTION, SensorErrors

__all__ = ["PAPER_W", "paper_rows"]

#: |omega| of the ``paper`` command's runs, rad/s
PAPER_W = (0.05, 0.5, 5.0)


def paper_rows(duration=2e4, dt=0.25, seed=0, l=1.0, ws=PAPER_W):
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
        Per w: ``w`` (rad/s), ``mean_error`` (mean ``|omega_hat - omega|``, rad/s) and
        ``scaling`` (``mean_error * l * w / 7.6e-5``, with 7.6e-5 m/s^2 the
        resolution: the paper's scaling-law constant, dimensionless).
    """
    array = Array.paper(l)
    errors = SensorErrors.paper(bias=False)
    rows = []
    for w in ws:
        r = simulate(array, ConstantRotation.paper(w), errors, duration=duration, dt=dt, prior="self", seed=seed)
        en = np.linalg.norm(r.error, axis=1)
        rows.append({"w": float(w), "mean_error": float(en.mean()),
                     "scaling": float(en.mean() * l * w / PAPER_RESOLUTION), "samples": len(en)})
    return rows
