"""The error sources of one design (:class:`SensorErrors`) and one draw of them (:class:`RealizedErrors`)."""
from __future__ import annotations

import inspect

import numpy as np

from ...errors import InputTypeError
from ..._validate import ImplausibleInputWarning, warn_validity
from .drift import BIAS, BiasDrift
from ..paper import PAPER_SIGMA
from .registry import ALIASES, N_STATIC_STREAMS, PARAMS, SOURCES, resolve_aliases, source
from .atom_head import reading_sigma

__all__ = ["RealizedErrors", "SensorErrors", "element_white_sigma"]


def element_white_sigma(errors, array, dt):
    """The white noise per element and sample of a design, m/s^2, shape (E,): its ``noise`` or ``noise_density`` at
    ``dt`` and an atom head's shot noise at rest (what the fused filters' noise covariances are built from,
    :func:`~errbudget.model.sources.reading_sigma` of its static draw).

    Not :func:`errbudget.units.white_sigma`, which converts one density to a sigma per sample.

    Parameters
    ----------
    errors : SensorErrors
    array : errbudget.Array
    dt : float
        s.

    Returns
    -------
    ndarray, shape (E,)
    """
    rng = np.random.default_rng(0)
    values = {**source("noise").realize(errors, array, rng), **source("atom_head").realize(errors, array, rng)}
    return reading_sigma(values, dt)


def _params_doc():
    lines = []
    for p in PARAMS.values():
        lines.append(f"{p.name} : {p.type}")
        lines.append(f"    {p.doc}")
    for alias, key in ALIASES.items():
        lines.append(f"{alias} : float or str, optional")
        lines.append(f"    The datasheet's name of ``{key}`` (one rms); give one of the two.")
    return "\n    ".join(lines)


class SensorErrors:
    """The error sources of an array's sensors; every one is off unless given.

    The keywords are the parameters of the records of :data:`SOURCES` (one record per
    source), all keyword-only.

    Parameters
    ----------
    {params}

    Raises
    ------
    TypeError
        For an unknown keyword or a value of the wrong type (named).
    ValueError
        For a bad value (named).

    Warns
    -----
    ImplausibleInputWarning
        For a value beyond the plausible range of its kind (:data:`PLAUSIBLE`, e.g.
        white noise above 1 g per sample): kept as given, most likely a unit slip;
        :meth:`implausible` gives the same lines. :meth:`replace` warns about the
        changed keywords only.

    Examples
    --------
    The paper's sensors (Sec. "Long-term stability"):

    >>> e = SensorErrors.paper()
    >>> round(float(e.noise), 10), round(e.bias.rate * DAY, 10)
    (4.38786e-05, 5.9e-07)
    """

    def __init__(self, **kw):
        self._build(kw, None)

    def _build(self, kw, changed):
        """Check and set the keywords ``kw``; warn about implausible values of the keys ``changed`` (None: all)."""
        kw = resolve_aliases(kw)
        if changed is not None:
            changed = {ALIASES.get(k, k) for k in changed}
        for key in kw:
            if key not in PARAMS:
                raise InputTypeError(key, f"unknown error parameter; expected one of {', '.join(PARAMS)}")
        for name, p in PARAMS.items():
            value = kw.get(name, p.default)
            object.__setattr__(self, name, p.check(value) if value is not None or p.default is not None
                               else None)
        for s in SOURCES:
            s.check(self)
        for text in self.implausible(changed):
            warn_validity(text, ImplausibleInputWarning)

    def implausible(self, keys=None):
        """The lines of the values beyond their plausible range (:data:`PLAUSIBLE`), one per figure.

        :class:`SensorErrors` warns with each of them
        (:class:`errbudget.ImplausibleInputWarning`) when it is built; this gives them
        as data (for a report).

        Parameters
        ----------
        keys : iterable of str, optional
            Only these keywords (default: every one).

        Returns
        -------
        list of str
            Empty when every value is plausible.
        """
        out = []
        for name, p in PARAMS.items():
            value = getattr(self, name)
            if value is None or (keys is not None and name not in keys):
                continue
            out += [m for m in (b.message(value) for b in p.plausible) if m]
        return out

    def __setattr__(self, name, value):
        raise AttributeError("SensorErrors is immutable; use replace(**changes)")

    def replace(self, **changes):
        """A copy with some parameters changed.

        Parameters
        ----------
        **changes
            Keywords of :class:`SensorErrors`.

        Returns
        -------
        SensorErrors
        """
        new = object.__new__(SensorErrors)
        new._build({**self.as_dict(), **changes}, set(changes))  # the values kept are not warned about again
        return new

    def as_dict(self):
        """The parameters as given (after their checks), as a dict of keyword -> value."""
        return {name: getattr(self, name) for name in PARAMS}

    def __repr__(self):
        parts = []
        for name, p in PARAMS.items():
            v = getattr(self, name)
            if v is None or (isinstance(v, (str, float)) and v == p.default):
                continue
            text = ("[" + ", ".join(f"{x:.6g}" for x in np.ravel(v)) + "]" if isinstance(v, np.ndarray) and v.ndim == 1
                    else np.array2string(v, precision=4, separator=", ", max_line_width=10**6)
                    if isinstance(v, np.ndarray) else repr(v))
            parts.append(f"{name}={text}")
        return f"SensorErrors({', '.join(parts)})"

    @classmethod
    def paper(cls, noise=True, bias=True, **kw):
        """The paper's sensors: sigma = 7.6e-5/sqrt(3) m/s^2, drift 5.9e-7 m/s^2/day (worst case).

        Parameters
        ----------
        noise, bias : bool
            Include the paper's white noise, its bias drift.
        **kw
            Further keywords of :class:`SensorErrors`.
        """
        return cls(noise=PAPER_SIGMA if noise else None,
                   bias=BiasDrift.paper() if bias else None, **kw)

    def active_sources(self):
        """The records of the sources these errors switch on, in block order (list of Source)."""
        return [s for s in SOURCES if s.active(self)]

    @property
    def needs_worst_axis(self):
        """True if a 'worst' pattern without an axis (of the bias drift, or of a process on the heads) must be
        given its axis for a run (the worst axis of the paper's drift pattern,
        :func:`errbudget.analysis.sensitivity.worst_axis_for`)."""
        return any(s.needs_worst_axis(self) for s in SOURCES)

    def realize(self, array, rng, worst_axis=None, members=None):
        """Draw the static random parts (directions, axes, scale factors) for one array.

        Parameters
        ----------
        array : errbudget.Array
        rng : numpy.random.Generator
            Parent of each source's own stream (``rng.spawn``; index fixed per source).
        worst_axis : array_like, shape (3,), optional
            The axis of a ``'worst'`` bias drift left without one
            (:func:`errbudget.analysis.sensitivity.worst_bias_axis`).
        members : int, optional
            Draw this many independent realisations at once (an ensemble): the values
            of the sources get a leading axis of this length (the conditions, specific
            force and gravity, stay (3,)).

        Returns
        -------
        RealizedErrors
        """
        streams = rng.spawn(N_STATIC_STREAMS)
        values = {}
        for s in SOURCES:
            values.update(s.realize(self, array, streams[s.stream], worst_axis, members))
        return RealizedErrors(values)


SensorErrors.__doc__ = SensorErrors.__doc__.replace("{params}", _params_doc())
SensorErrors.__init__.__signature__ = inspect.Signature(
    [inspect.Parameter("self", inspect.Parameter.POSITIONAL_OR_KEYWORD)]
    + [inspect.Parameter(p.name, inspect.Parameter.KEYWORD_ONLY, default=p.default) for p in PARAMS.values()]
    + [inspect.Parameter(a, inspect.Parameter.KEYWORD_ONLY, default=None) for a in ALIASES])


class RealizedErrors:
    """One draw of an array's static errors: every direction fixed.

    Values by name, also readable as attributes (each source's :meth:`Source.realize`):
    ``sigma`` (E,) white noise per element, m/s^2; ``bias_rate`` (S,) m/s^2/s;
    ``bias_walk`` (S,) m/s^2/sqrt(s); ``bias_directions`` (S, 3) unit drift directions;
    ``position_offsets`` (S, 3) ``delta_r u_k``, m; ``rotations`` (S, 3, 3) misalignment
    ``M_k`` and ``misalignment_vectors`` (S, 3) their rotation vectors, rad;
    ``scale_factors`` (E,); ``specific_force`` (3,) body frame, m/s^2; ``gravity`` (3,)
    world frame, m/s^2.

    Parameters
    ----------
    values : dict of ndarray
    """

    def __init__(self, values):
        self.values = dict(values)

    def __getattr__(self, name):
        try:
            return self.__dict__["values"][name]
        except KeyError:
            raise AttributeError(name) from None

    def bias_map(self, array):
        """``B[e, k] = d_e . b_k`` for the head k of element e, else 0; shape (E, S).

        Parameters
        ----------
        array : errbudget.Array
        """
        return BIAS.bias_map(self.values, array)

    @property
    def has_bias(self):
        """True if any head drifts."""
        return bool(np.any(self.bias_rate > 0) or np.any(self.bias_walk > 0))
