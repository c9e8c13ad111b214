"""The constant sources in the analytic Allan budget: constant offsets, and sinusoids where they multiply gravity.

At a constant rotation a source fixed within a run (every record with
:attr:`errbudget.model.sources.Source.constant`) is a constant offset of omega_hat; where it
multiplies the specific force and gravity turns in the body frame, also a sinusoid at
``|omega|`` (:class:`errbudget.model.noise.Periodic`). :func:`static_terms` makes both for
:func:`errbudget.analysis.allan_budget.allan_budget`.
"""
from __future__ import annotations

import numpy as np

from ..model.noise import Periodic
from ..model.sources import SOURCES

__all__ = ["static_terms"]


def static_terms(array, errors, est, rates, dirs, w_all, real, seed, u, ctx, assumptions):
    """The constant sources at a constant rotation: their periodic terms and their constant offsets.

    Every record with :attr:`errbudget.model.sources.Source.constant` (position, misalignment,
    scale factor, turn-on bias, and any source declared so), through its
    :attr:`~errbudget.model.sources.Source.offset_block`; see the module docstring of
    :mod:`errbudget.analysis.allan_budget`. ``seed`` None takes the expectation over the random
    draw (each source's budget rows, :meth:`errbudget.model.sources.Source.moments`, with the
    blocks of the periodic part in place of J: the rows are linear in J), a seed the draw of that
    run.

    Parameters
    ----------
    array : errbudget.Array
    errors : errbudget.SensorErrors
    est : errbudget.estimation.protocol.Estimator
        A W-estimator (others get no static terms, stated in ``assumptions``).
    rates : ndarray, shape (R,)
        rad/s.
    dirs : ndarray, shape (D1, 3)
        The unit directions of each rate's rows.
    w_all : ndarray, shape (n, 3)
        The rows' omega, rate-major over ``dirs``, rad/s.
    real : errbudget.model.sources.RealizedErrors
        The draw with seed 0 (its values for the budget rows).
    seed : int or None
        The run's seed (its own draw), or None (the expectation).
    u : ndarray, shape (3,)
        The given direction of omega.
    ctx : dict
        As for :meth:`errbudget.model.sources.Source.moments`.
    assumptions : list of str
        Appended to.

    Returns
    -------
    (list of dict, list of dict)
        The periodic terms (raw terms of :func:`errbudget.analysis.allan_budget.allan_budget`) and the
        constant offsets (dicts with ``source``, ``label``, ``matrix`` (n, 3, 3)).
    """
    static = [src for src in errors.active_sources() if src.constant]
    if not static:
        names = ", ".join(src.name.replace("turn_on", "turn-on").replace("_", " ") for src in SOURCES if src.constant)
        assumptions.append(f"no static error given ({names}): no constant bias, no periodic term")
        return [], []
    if est.consumes != "W":
        assumptions.append(f"static errors left out: the {est.name!r} estimator has no compiled Jacobians of them "
                           "(use the simulator)")
        return [], []
    from .compiled import compiled_for  # the compiled chain (CasADi) only when a static error is given

    comp = compiled_for(array, est.name)
    n = len(w_all)
    s0 = np.zeros(3) if errors.specific_force is None else np.asarray(errors.specific_force, float)
    g = np.zeros(3) if errors.gravity is None else np.asarray(errors.gravity, float)
    D1 = len(dirs)
    ud = np.tile(dirs, (len(rates), 1))  # (n, 3): the direction of each row
    g_par = (ud @ g)[:, None] * ud
    p = g - g_par
    q = np.cross(p, ud)
    sc = s0 - g_par
    _, Jc = comp.jacobians_many(w_all, None, sc)
    turning = bool(np.any(np.abs(p) > 0))
    if turning:
        _, Ja = comp.jacobians_many(w_all, None, sc - p)
        _, Jb = comp.jacobians_many(w_all, None, sc - q)
    realised = None
    if seed is not None:
        from ..model.motion import ConstantRotation
        from .simulation import static_errors

        realised = static_errors(array, ConstantRotation(rates[0] * u), errors, seed, est.name).values
    ctx = {**ctx, "average": 1, "duration": None, "s_force": sc, "assumptions": []}

    def outer(m):
        return np.einsum("ni,nj->nij", m, m)

    def second_moment(src, blk):
        """E[m m^T] (n, 3, 3) of the offset ``blk @ v`` over the random draw."""
        rows = src.moments(errors, real.values, blk, {**ctx, "blocks": {**Jc, "noise": blk}})
        return sum((r["covariance"] + outer(r["offset"])) for r in rows)

    def block(src, J):
        return J[src.offset_block]

    def turns(src):
        """The source multiplies the specific force (not the position error, W r; not an additive offset)."""
        if not turning or src.stage == "additive":
            return False
        b = src.offset_block
        d = np.max(np.abs(Ja[b] - Jc[b])) + np.max(np.abs(Jb[b] - Jc[b]))
        return bool(d > 1e-12 * (np.max(np.abs(Jc[b])) + np.max(np.abs(Ja[b]))))

    offsets, periodic = [], []
    if realised is None:  # independent draws: each source's terms add in variance
        for src in static:
            label = src.describe(errors)
            offsets.append({"source": src.name, "label": label, "matrix": second_moment(src, block(src, Jc))})
            if turns(src):
                G = (second_moment(src, block(src, Ja) - block(src, Jc))
                     + second_moment(src, block(src, Jb) - block(src, Jc)))
                periodic.append({"source": src.name, "process": "periodic",
                                 "label": f"{label} x gravity turning at |omega|", "model": Periodic(rates),
                                 "gains": G})
    else:  # one draw: its offsets add as vectors, its sinusoids (one frequency) coherently
        def v_of(src):
            return src.offset_vector(realised)

        m = sum(np.einsum("nik,k->ni", block(src, Jc), v_of(src)) for src in static)
        offsets.append({"source": "static", "label": "static errors, the run's draw", "matrix": outer(m)})
        moving = [src for src in static if turns(src)]
        if moving:
            a = sum(np.einsum("nik,k->ni", block(src, Ja) - block(src, Jc), v_of(src)) for src in moving)
            b = sum(np.einsum("nik,k->ni", block(src, Jb) - block(src, Jc), v_of(src)) for src in moving)
            periodic.append({"source": "static", "process": "periodic",
                             "label": f"{', '.join(src.name.replace('_', ' ') for src in moving)} x gravity turning "
                                      "at |omega|, the run's draw", "model": Periodic(rates),
                             "gains": outer(a) + outer(b)})
    names = ", ".join(src.name.replace("turn_on", "turn-on").replace("_", " ") for src in static)
    what = "the expectation over their random draw" if realised is None else "the draw of the run with this seed"
    if turning:
        assumptions.append(f"static errors ({names}): constant offsets (the constant bias, no Allan variance) and, "
                           f"where they multiply gravity turning in the body frame, sinusoids at |omega|/(2 pi) "
                           f"(closed form), {what}; static error x static error (second order) left out")
    else:
        assumptions.append(f"static errors ({names}): constant offsets (the constant bias, no Allan variance), "
                           f"{what}; nothing turns in the body frame (no gravity)")
    return periodic, offsets
