"""The registry of the error sources: :data:`SOURCES`, in block order, and what is derived from it."""
from __future__ import annotations

import importlib
import os

import numpy as np

from ...errors import InputError, InputTypeError
from .base import Source
from .conditions import GRAVITY, RANGE, SPECIFIC_FORCE
from .drift import BIAS
from .process_records import BIAS_INSTABILITY, GAUSS_MARKOV, QUANTISATION, RANDOM_WALK
from .static import MISALIGNMENT, POSITION, SCALE_FACTOR
from .turn_on import TURN_ON_BIAS
from .white import NOISE

__all__ = ["ALIASES", "INFRASTRUCTURE", "LISTED", "N_STATIC_STREAMS", "PARAMS", "SOURCES", "constant_offsets",
           "discovered", "resolve_aliases", "source", "tolerance_table", "tolerances"]

#: the records listed here, in block order; every later record is found in its own module (:func:`discovered`)
LISTED = (NOISE, BIAS, POSITION, MISALIGNMENT, SCALE_FACTOR, SPECIFIC_FORCE, GRAVITY, RANGE, BIAS_INSTABILITY,
          RANDOM_WALK, GAUSS_MARKOV, QUANTISATION, TURN_ON_BIAS)
#: the package's modules that hold no record (the errors module imports this one: it is never imported from here)
INFRASTRUCTURE = ("atom_presets", "base", "errors", "gains", "hooks", "params", "plausibility", "processes", "registry",
                  "rows")


def discovered(listed=LISTED, package=__package__, skip=INFRASTRUCTURE):
    """The records of the package's other modules: a new source is one module, with no line here.

    Every module of ``package`` but ``skip`` is imported, in module-name order, and each module-level
    :class:`~errbudget.model.sources.base.Source` whose class it defines is taken, in the module's order; the
    records already in ``listed`` are left out. The order fixes each record's index, so a new module's records
    come after the existing ones only if its name sorts after theirs (``cross_axis``, then ``timing``).

    Parameters
    ----------
    listed : tuple of Source
        The records already listed (left out).
    package : str
        The package's dotted name.
    skip : tuple of str
        Module names that hold no record.

    Returns
    -------
    tuple of Source
    """
    (folder,) = importlib.import_module(package).__path__
    names = sorted(f[:-3] for f in os.listdir(folder) if f.endswith(".py") and f != "__init__.py")
    found, seen = [], {id(r) for r in listed}
    for name in names:
        if name in skip:
            continue
        module = importlib.import_module(f"{package}.{name}")
        for value in vars(module).values():
            if isinstance(value, Source) and type(value).__module__ == module.__name__ and id(value) not in seen:
                seen.add(id(value))
                found.append(value)
    return tuple(found)


#: every error source and reading condition, in block order (the Jacobian blocks, the budget's rows and the
#: simulator's order of drawing follow it; each record's random streams are its own, by index)
SOURCES = LISTED + discovered()
_BY_NAME = {s.name: s for s in SOURCES}
#: every keyword of :class:`~errbudget.model.sources.SensorErrors` by name (the records' parameters, in block order)
PARAMS = {p.name: p for s in SOURCES for p in s.params}
N_STATIC_STREAMS = 16  # static streams reserved (a source's stream index is fixed; spawn's first children do
# not depend on how many are spawned, so raising it changes no source's numbers)


def source(name):
    """The record of a source by name (ValueError naming ``name`` otherwise).

    Parameters
    ----------
    name : str
        One of the names of :data:`SOURCES`.

    Returns
    -------
    Source
    """
    if not isinstance(name, str):
        raise InputTypeError("name", f"expected a string, one of {sorted(_BY_NAME)}, got {type(name).__name__}")
    try:
        return _BY_NAME[name]
    except KeyError:
        raise InputError("name", f"expected one of {sorted(_BY_NAME)}, got {name!r:.60}") from None


#: other names of keywords of :class:`SensorErrors`: a datasheet's name -> the keyword (the value is the same)
ALIASES = {"bias_repeatability": "turn_on_bias"}


def resolve_aliases(kw):
    """``kw`` with each alias (:data:`ALIASES`) renamed to its keyword (ValueError if both are given).

    Parameters
    ----------
    kw : dict
        Keywords of :class:`~errbudget.model.sources.SensorErrors`.

    Returns
    -------
    dict
    """
    out = dict(kw)
    for alias, key in ALIASES.items():
        if alias in out:
            if key in out:
                raise InputError(alias, f"give either {key} or {alias} (the datasheet's name of the same figure), "
                                 "not both")
            value = out.pop(alias)
            if value is not None and not (np.ndim(value) == 0 or isinstance(value, str)):
                raise InputError(alias, f"expected one rms (a datasheet figure), got shape {np.shape(value)}; give "
                                 f"the offsets of the elements as {key}")
            out[key] = value
    return out


def tolerances(sources=SOURCES):
    """The tolerances the report varies, in its order: each record's :attr:`~errbudget.model.sources.Source.tolerance`.

    Parameters
    ----------
    sources : sequence of Source, optional
        The records (default :data:`SOURCES`).

    Returns
    -------
    list of Tolerance
        By ascending ``rank``.
    """
    return sorted((s.tolerance for s in sources if s.tolerance is not None), key=lambda t: t.rank)


def tolerance_table(sources=SOURCES):
    """The report's tolerance sources: key -> (label, unit, keyword), in the report's order.

    Parameters
    ----------
    sources : sequence of Source, optional
        The records (default :data:`SOURCES`).

    Returns
    -------
    dict
        :data:`errbudget.experiments.assessment.TOLERANCE_SOURCES`.
    """
    return {t.key: (t.label, t.unit, t.keyword) for t in tolerances(sources)}


def constant_offsets(sources, values):
    """The constant sources of a draw, each with its Jacobian block and its vector (zero ones left out).

    What the analytic Allan budget's static terms and the trajectory route's deterministic series are made
    of: every record with :attr:`~errbudget.model.sources.base.Source.constant`, whatever its name.

    Parameters
    ----------
    sources : sequence of Source
        The records switched on (:meth:`~errbudget.model.sources.SensorErrors.active_sources`).
    values : dict of ndarray
        One static draw (:meth:`~errbudget.model.sources.SensorErrors.realize`).

    Returns
    -------
    list of (Source, str, ndarray)
        The record, the name of its block, and its vector (shape (block size,)).
    """
    out = []
    for s in sources:
        if not s.constant:
            continue
        v = s.offset_vector(values)
        if v is not None and np.any(v != 0):
            out.append((s, s.offset_block, v))
    return out
