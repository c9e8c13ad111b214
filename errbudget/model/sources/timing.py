"""A stated sampling delay per head: each head reads its formula a given time after ``n dt``.

Head ``h`` is sampled ``tau_h`` late (a clock offset, a trigger latency, a sequenced
readout): what it reports as the reading of ``t_n = n dt`` is

.. math:: y_e(t_n) = f_e(t_n + \\tau_{h(e)}),

while the estimator pairs it with the other heads' readings of ``t_n`` and omega_hat is
compared with ``omega(t_n)``. The source is static and stated (no draw), stage
``'schedule'``, outside the reading formula: the simulator samples the motion of each
delayed head at its own instants (:class:`errbudget.model.readings.ReadingModel`, which also
turns the gravity it sees from its first instant), so it has no approximation of its own.

The linearised consumers take the first order, ``y_e(t_n) - f_e(t_n) = tau_h(e) df_e/dt``:

- the trajectory route (:func:`errbudget.analysis.allan_trajectory.trajectory_allan`) with
  ``df/dt`` of the motion itself (a central difference of the kinematics, the angular
  jerk included), in its deterministic part;
- the budget at one configuration (:func:`errbudget.budget`) from its ``omega`` and ``alpha``
  alone: ``dW/dt = [alpha]x [omega]x + [omega]x [alpha]x`` (the angular jerk neglected: alpha
  constant over the delay) and ``ds/dt = omega x g_body`` (gravity turning with the body), a
  systematic row; at a constant rotation without gravity every reading is constant and the
  row is zero.

The analytic Allan budget at a constant rotation and the ensemble of static draws do not take
it (at a constant rotation without gravity it changes no reading).
"""
from __future__ import annotations

import numpy as np

from ...errors import InputError
from ..._validate import as_array
from .base import NoBlock
from .params import ConfigKey, Param, cfg_quantity
from .rows import budget_row, systematic

__all__ = ["HEAD_DELAY", "reading_rates"]


def _check_delay(value):
    """None (on time), or delays >= 0 s: one for every head, or one per head (shape (S,), checked with the array)."""
    if value is None:
        return None
    if isinstance(value, str):
        from ...units import to_si

        value = to_si(value, "time", "head_delay")
    a = as_array(value, "head_delay")
    if a.ndim > 1:
        raise InputError("head_delay", f"expected one delay or one per head (shape (S,)), got shape {a.shape}", "s")
    if np.any(a < 0) or np.any(a > 1e3):
        raise InputError("head_delay", f"expected delays in [0, 1000] s (a head sampled late), got {value!r:.60}", "s")
    return float(a) if a.ndim == 0 else a


def reading_rates(array, omega, alpha, gravity=None):
    """``df_e/dt`` of the nominal elements at configurations ``omega, alpha``, the angular jerk neglected.

    ``f_e = d_e . (s + W r_e)``, ``W = [alpha]x + [omega]x^2``: ``dW/dt = [alpha]x [omega]x +
    [omega]x [alpha]x`` with ``d alpha/dt = 0``, and ``ds/dt = omega x g_body`` with the world's
    gravity seen in the body frame turning with it (zero without gravity).

    Parameters
    ----------
    array : errbudget.Array
    omega, alpha : ndarray, shape (n, 3)
        rad/s, rad/s^2.
    gravity : ndarray, shape (3,), optional
        The gravity in the body frame at the configuration, m/s^2.

    Returns
    -------
    ndarray, shape (n, E)
        m/s^3.
    """
    def cross(v):
        z = np.zeros(v.shape[:1])
        return np.stack([np.stack([z, -v[:, 2], v[:, 1]], -1), np.stack([v[:, 2], z, -v[:, 0]], -1),
                         np.stack([-v[:, 1], v[:, 0], z], -1)], axis=1)

    A, O = cross(alpha), cross(omega)
    Wdot = A @ O + O @ A  # (n, 3, 3)
    sdot = np.zeros_like(omega) if gravity is None else np.cross(omega, gravity)
    fdot = np.einsum("nij,ej->nei", Wdot, array.positions) + sdot[:, None, :]  # (n, E, 3)
    return np.einsum("nei,ei->ne", fdot, array.directions)


class _HeadDelay(NoBlock):
    name, kind, per, dim = "head_delay", "static", "head", 0
    stage, in_formula = "schedule", False
    params = (Param("head_delay", None, "float, str or array_like of shape (S,), optional",
                    "Sampling delay of each head, s (or a quantity, ``'2 ms'``): head h reads its formula "
                    "``tau_h`` after ``n dt`` (one figure for every head, or one per head, each >= 0); None "
                    "(default) or 0: every head on time.", _check_delay),)
    config_keys = (ConfigKey("head_delay", "s", None, "sampling delay of each head after n dt (one figure, or a "
                             "list of one per head)", '[0.0, "1 ms", "2 ms", "3 ms"]'),)

    def active(self, errors):
        return errors.head_delay is not None and bool(np.any(np.asarray(errors.head_delay) != 0))

    def realize(self, errors, array, rng, worst_axis=None, members=None):
        d = np.zeros(array.n_sensors) if errors.head_delay is None else np.asarray(errors.head_delay, float)
        if d.ndim == 1 and d.shape != (array.n_sensors,):
            raise InputError("head_delay", f"expected one delay or {array.n_sensors} (one per head of the array), "
                             f"got {d.size}", "s")
        return {"head_delays": np.broadcast_to(d, (array.n_sensors,)).copy()}

    def sample_delays(self, values, array):
        return values["head_delays"]

    def moments(self, errors, values, J, ctx):
        arr = ctx["array"]
        g = None if errors.gravity is None else np.asarray(errors.gravity, float)
        dy = values["head_delays"][arr.sensor] * reading_rates(arr, ctx["omega"], ctx["alpha"], g)
        cov, m = systematic(ctx["blocks"]["noise"], dy)
        ctx["assumptions"].append("head delay: first order in the delay, the angular jerk neglected (alpha "
                                  "constant over the delay); along a trajectory see trajectory_allan")
        size = float(np.max(values["head_delays"]))
        return [budget_row(self.name, "sampling delay per head, stated", size, "s", "systematic", cov, m)]

    def from_config(self, table, array, where):
        if "head_delay" not in table:
            return {}
        return {"head_delay": cfg_quantity(table["head_delay"], f"{where} head_delay", "time", per=array.n_sensors)}

    def describe(self, errors):
        if not self.active(errors):
            return None
        d = np.atleast_1d(np.asarray(errors.head_delay, float))
        return f"head delay up to {d.max():.4g} s"


#: the record of the per-head sampling delay
HEAD_DELAY = _HeadDelay()
