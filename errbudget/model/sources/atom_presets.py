"""Presets of atom-interferometer arrays: every figure with its source, and what is assumed where none is given.

Each preset is a ``[sensors]`` table (SI numbers; :data:`ATOM_PRESETS`): ``preset = "atom_paper"`` in a
configuration, or :func:`atom_preset` for the :class:`~errbudget.model.sources.SensorErrors`. The figures:

``atom_paper`` -- a head like the paper's (Shettell & Dumke, Sec. "Long-term stability"):
    the single-shot resolution 7.6e-5 m/s^2 of the norm (``resolution``: 4.39e-5 m/s^2 per axis) and the
    bias drift 5.9e-7 m/s^2/day, both the paper's (after Templier et al. 2022); the cycle ``dt = 0.25 s``, the
    paper's. The paper gives no pulse separation: T = 14 ms is assumed, the T at which Rb-87's fringe range
    ``a_max = pi / (k_eff T^2)`` is 1e-3 m/s^2, the top of the paper's "1e-4 - 1e-3 m/s^2" (Sec. "Discussion",
    after Geiger et al. 2020). The noise is technical (the paper's figure), so no atom number is set.
``atom_hybrid_triad`` -- a hybrid triad like Templier et al.'s (S. Templier et al., "Tracking the vector
    acceleration with a hybrid quantum accelerometer triad", Sci. Adv. 8 (2022) eadd3854; arXiv:2209.13209):
    the same 7.6e-5 m/s^2 per shot and 5.9e-7 m/s^2/day of the atom measurement (the paper's figures from that
    work), the cycle 1.65 s (the paper's "Delta t ~ 1.65 s in Ref. [Templier]", Sec. "Long-term stability"),
    hybrid heads; the classical triad's bias instability: the abstract's "50-fold improvement in stability
    (6e-8 g) over our classical accelerometers", so a flicker floor 50 x 6e-8 g = 2.94e-5 m/s^2 (Allan
    plateau), ``B = plateau / 0.664``. T = 20 ms is assumed (not given in the sources here).
``atom_gravimeter`` -- a transportable gravimeter head: T = 60 ms, a 1.85 Hz cycle, 1e6 atoms at 2 uK (the
    example figures of errbudget's issue 26, typical of transportable cold-atom gravimeters); contrast 1 is
    assumed (none given), which makes the projection noise a lower bound.
"""
from __future__ import annotations

from ..paper import PAPER_DRIFT_PER_DAY, PAPER_RESOLUTION
from .params import STANDARD_GRAVITY

__all__ = ["ATOM_PRESETS", "atom_preset"]

#: the presets as ``[sensors]`` tables, SI numbers (the module's docstring gives each figure's source)
ATOM_PRESETS = {
    "atom_paper": {"resolution": PAPER_RESOLUTION, "drift_per_day": PAPER_DRIFT_PER_DAY,
                   "atom_head": {"T": 0.014, "cycle": 0.25}},
    "atom_hybrid_triad": {"resolution": PAPER_RESOLUTION, "drift_per_day": PAPER_DRIFT_PER_DAY,
                          "bias_instability": 50 * 6e-8 * STANDARD_GRAVITY / 0.664,
                          "atom_head": {"T": 0.020, "cycle": 1.65, "hybrid": True}},
    "atom_gravimeter": {"atom_head": {"T": 0.060, "cycle": 1 / 1.85, "atoms": 1e6, "temperature": 2e-6}},
}


def atom_preset(name, **kw):
    """The :class:`~errbudget.model.sources.SensorErrors` of a preset of :data:`ATOM_PRESETS` (the figures' sources:
    this module's docstring), with further keywords.

    Parameters
    ----------
    name : str
        ``'atom_paper'``, ``'atom_hybrid_triad'`` or ``'atom_gravimeter'``.
    **kw
        Keywords of :class:`~errbudget.model.sources.SensorErrors` that replace the preset's.

    Returns
    -------
    SensorErrors

    Raises
    ------
    ValueError
        Naming ``name``.
    """
    from ...errors import InputError
    from .drift import BiasDrift
    from .errors import SensorErrors
    from .params import noise_from_resolution

    if not isinstance(name, str) or name not in ATOM_PRESETS:
        raise InputError("name", f"expected one of {', '.join(ATOM_PRESETS)}, got {name!r:.60}")
    p = ATOM_PRESETS[name]
    out = {"atom_head": dict(p["atom_head"])}
    if "resolution" in p:
        out["noise"] = noise_from_resolution(p["resolution"])
    if "drift_per_day" in p:
        out["bias"] = BiasDrift.per_day(p["drift_per_day"])  # worst-case directions, as the paper's
    if "bias_instability" in p:
        out["bias_instability"] = p["bias_instability"]
    out.update(kw)
    return SensorErrors(**out)
