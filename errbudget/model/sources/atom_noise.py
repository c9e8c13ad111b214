"""The technical noise of atom-interferometer heads: vibration of each head's reference and laser phase noise.

Both are white from shot to shot and independent from element to element (each head's reference
mirror vibrates on its own; each element's Raman beams carry their own phase noise), given in the
head's ``vibration_psd`` ((m/s^2)^2/Hz, one-sided) and ``laser_phase_psd`` (rad^2/Hz, one-sided)
(:class:`errbudget.model.atom.AtomHead`): through the response ``f``, ``k_eff^2 (S_a / 2) int f^2 dt``
in phase, and through the sensitivity function, ``(S_phi / 2) int g'^2 dt = pi^2 S_phi / (4 tau)``; an
acceleration of ``sigma_phi / (k_eff S)`` per shot. One process (stream 9), two budget rows.
A platform vibration common to every head is a common specific force: the estimators fit it.
"""
from __future__ import annotations

import numpy as np

from .atom_head import atom_of
from .base import NoBlock
from .rows import budget_row, gram

__all__ = ["ATOM_TECHNICAL"]


class _Technical(NoBlock):
    name, kind, per, dim, process_stream = "atom_technical", "process", "element", 0, 9
    stage, in_formula = "additive", False
    atom_part = True

    def active(self, errors):
        h = errors.atom_head
        return h is not None and any(h.technical())

    def process(self, values, array, dt, rng):
        head = atom_of(values)
        if head is None or not any(head.technical()):
            return None
        sigma = float(np.hypot(*head.technical()))
        E = array.n_elements

        def draw(n0, m):
            return rng.standard_normal((m, E))

        def value(n0, m, z):
            z *= sigma
            return z

        return draw, value

    def marginal(self, values, array, duration, rng):
        head = atom_of(values)
        if head is None or not any(head.technical()):
            return None
        n = values["sigma"].shape[0] if np.ndim(values["sigma"]) == 2 else 1
        return float(np.hypot(*head.technical())) * rng.standard_normal((n, array.n_elements))

    def moments(self, errors, values, J, ctx):
        head = atom_of(values)
        if head is None:
            return []
        Jn = ctx["blocks"]["noise"]
        rows = []
        for (key, label, psd, unit), s in zip((("vibration", "vibration of each head's reference (one shot)",
                                                head.vibration_psd, "(m/s^2)^2/Hz"),
                                               ("laser_phase", "laser phase noise (one shot)", head.laser_phase_psd,
                                                "rad^2/Hz")), head.technical()):
            if s > 0:
                rows.append(budget_row(f"atom_{key}", label, psd, unit, "random",
                                       gram(Jn, np.full(ctx["array"].n_elements, s**2 / ctx["average"])),
                                       np.zeros(Jn.shape[:1] + (3,))))
        return rows

    def allan_terms(self, errors, values, J, ctx):
        from ..noise import White

        head = atom_of(values)
        if head is None or not any(head.technical()):
            return []
        n2 = float(np.hypot(*head.technical())) ** 2 * ctx["dt"]
        return [{"source": self.name, "process": "white", "label": self.describe(errors), "model": White(),
                 "gains": gram(J, np.full(J.shape[2], n2))}]

    def describe(self, errors):
        if not self.active(errors):
            return None
        vib, las = errors.atom_head.technical()
        return f"atom heads' vibration {vib:.3g} and laser phase {las:.3g} m/s^2 per shot"


#: the record of the atom heads' technical noise
ATOM_TECHNICAL = _Technical()
