"""The error sources of an accelerometer array: one record per source.

Every source is off unless asked for. The reading of element ``e`` of sensor head
``k`` at time ``t_n`` is (the paper's model, Eqs. 5, 7 and the text of its Sec.
"Resolution analysis", made explicit for single-axis elements):

.. math::

    y_e(t_n) = (1 + \\kappa_e)\\,(M_k^T d_e)^T \\big(s + W(t_n)\\,(r_e + \\delta r\\, u_k)\\big)
               + \\sigma_e\\, z_{e,n} + \\beta_k(t_n)\\, d_e^T b_k

- ``sigma_e`` white noise per element (m/s^2); for a triad with isotropic noise this
  equals the paper's ``M_theta (a + eta)``, since a rotated isotropic Gaussian is
  the same Gaussian.
- ``beta_k(t_n) = rate * t_n + walk * sqrt(dt) * sum_{0<m<=n} z_m`` (m/s^2), starting
  at 0: the paper's ``beta(t_n) ~ N(beta(t_{n-1}) + beta_dot dt, sigma_walk^2)`` with
  ``sigma_walk = walk sqrt(dt)`` (the paper leaves it unstated; default 0).
- ``b_k`` the unit drift direction of head ``k``.
- ``delta_r u_k``: the true position is off the nominal one by ``delta_r`` along a
  unit ``u_k``, fixed in time; estimators use the nominal positions.
- ``M_k``: rotation by ``theta`` about a unit axis, fixed in time.
- ``kappa_e``: scale-factor error of element ``e``, drawn once, fixed in time.
- ``s``: a common specific force (linear acceleration, or gravity held fixed in the
  body frame), m/s^2, body frame, plus ``-R(t)^T g`` for a gravitational acceleration
  ``g`` given in the world frame (``gravity``): the body frame coincides with the
  world frame at t = 0 and turns with the motion. The paper leaves both out; with
  misalignment they give the large term ``theta |g|``.

One record per source
---------------------
Each entry of :data:`SOURCES` is a :class:`Source`: its parameters (names, units,
defaults, checks) and everything every layer needs to know about it. The layers
iterate over the table and never name a source:

- how it is drawn (:meth:`Source.realize`, from its own static random stream),
- how it enters the readings: static sources change the true design rows
  (:meth:`Source.apply_design`), processes add to the readings over time
  (:meth:`Source.process`), conditions set the specific force
  (:mod:`errbudget.model.readings` composes them),
- its symbolic term (:meth:`Source.apply_symbolic`), from which
  :mod:`errbudget.analysis.symbolic` builds the reading expression and
  :mod:`errbudget.analysis.compiled` its Jacobian block,
- its budget rows (:meth:`Source.moments`, used by :mod:`errbudget.analysis.linear_budget`),
- its configuration keys and their units (:attr:`Source.config_keys`,
  :meth:`Source.from_config`) and its one-line description (:meth:`Source.describe`).

:class:`SensorErrors` takes the parameters of every record as keywords. What a source can
express, and the stage of the reading it acts at, is said by :class:`Source`.

The package's modules: :mod:`~errbudget.model.sources.base` (the record, :class:`Source`),
:mod:`~errbudget.model.sources.rows` (the helpers of its budget rows), :mod:`~errbudget.model.sources.params` (keywords, configuration keys,
their checks), :mod:`~errbudget.model.sources.plausibility` (:data:`PLAUSIBLE`),
:mod:`~errbudget.model.sources.processes` (the process specifications) and
:mod:`~errbudget.model.sources.gains` (their gains on omega_hat), one module per family
(:mod:`~errbudget.model.sources.white`, :mod:`~errbudget.model.sources.drift`,
:mod:`~errbudget.model.sources.static`, :mod:`~errbudget.model.sources.conditions`,
:mod:`~errbudget.model.sources.process_records`, :mod:`~errbudget.model.sources.turn_on`),
:mod:`~errbudget.model.sources.registry` (:data:`SOURCES` and what is derived from it) and
:mod:`~errbudget.model.sources.errors` (:class:`SensorErrors`, :class:`RealizedErrors`). Every
name is imported from the package, ``from errbudget.model.sources import SensorErrors``.
"""
from __future__ import annotations

from ..paper import PAPER_DRIFT_PER_DAY, PAPER_RESOLUTION, PAPER_SIGMA  # noqa: F401 (their home: model.paper)
from . import base, params, plausibility, processes, registry
from .base import Source, Tolerance
from .drift import BiasDrift
from .errors import RealizedErrors, SensorErrors, element_white_sigma
from .gains import channel_columns, process_gains, random_head_gains
from .params import ConfigKey, Param, noise_from_resolution
from .plausibility import Plausible
from .processes import BiasInstability, GaussMarkov, ProcessSpec, Quantisation, RandomWalk
from .registry import constant_offsets, source, tolerance_table, tolerances
from .static import rotation_about
from .white import white_sigma_of
from .atom_fringe import Fringe
from .atom_head import reading_sigma
from .atom_presets import ATOM_PRESETS, atom_preset

# the package's data, documented under its name (each is its module's object)
#: every error source and reading condition, in block order (:mod:`~errbudget.model.sources.registry`)
SOURCES = registry.SOURCES
#: other names of keywords of :class:`SensorErrors`: a datasheet's name -> the keyword
ALIASES = registry.ALIASES
#: static random streams reserved (a source's stream index is fixed, so raising it changes no number)
N_STATIC_STREAMS = registry.N_STATIC_STREAMS
#: the stages of a reading a source acts at (:class:`Source`)
STAGES = base.STAGES
#: the patterns of a bias-like process: independent per element, or the paper's per-head patterns
PATTERNS = processes.PATTERNS
#: the plausible range of each keyword of :class:`SensorErrors` with a size (:class:`Plausible`)
PLAUSIBLE = plausibility.PLAUSIBLE
#: seconds per day, for drift rates given per day
DAY = params.DAY
#: g, m/s^2 (the 'g' of accelerometer datasheets; the plausibility bounds use it)
STANDARD_GRAVITY = params.STANDARD_GRAVITY
#: the largest size of an error source (SI); larger sizes are refused
SOURCE_MAX = params.SOURCE_MAX

__all__ = [
    "ALIASES",
    "ATOM_PRESETS",
    "DAY",
    "SOURCE_MAX",
    "PLAUSIBLE",
    "Plausible",
    "STAGES",
    "STANDARD_GRAVITY",
    "BiasDrift",
    "atom_preset",
    "BiasInstability",
    "ConfigKey",
    "Fringe",
    "GaussMarkov",
    "N_STATIC_STREAMS",
    "PATTERNS",
    "ProcessSpec",
    "Quantisation",
    "RandomWalk",
    "Param",
    "RealizedErrors",
    "SOURCES",
    "SensorErrors",
    "Source",
    "Tolerance",
    "channel_columns",
    "constant_offsets",
    "element_white_sigma",
    "noise_from_resolution",
    "process_gains",
    "random_head_gains",
    "reading_sigma",
    "rotation_about",
    "source",
    "tolerance_table",
    "tolerances",
    "white_sigma_of",
]

# every public class and function is documented (and pickled) under the package's name, as before the split
for _name in __all__:
    _obj = globals()[_name]
    if isinstance(_obj, type) or callable(_obj) and hasattr(_obj, "__code__"):
        _obj.__module__ = __name__
del _name, _obj

