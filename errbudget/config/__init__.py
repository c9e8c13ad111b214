"""Run configurations: a TOML file -> the arguments of :func:`errbudget.simulate`.

A configuration has six optional sections; a missing section or key takes the
paper's value (Shettell & Dumke, Sec. "Long-term stability"), so that no file at all
is the paper's run: ``Array.paper(1.0)``, ``ConstantRotation.paper(1.0)``,
``SensorErrors.paper()`` (resolution 7.6e-5 m/s^2, drift 5.9e-7 m/s^2/day, worst
case), T = 2000 s, dt = 0.25 s, estimator ``'rotated'``, prior ``'self'``, seed 0.

.. code-block:: toml
   :force:

{keys}
Units: a plain number means the unit shown for its key (SI, or m/s^2/day for
``drift_per_day``); every key with a unit also takes a string with any unit of the same
dimension (``noise_density = "25 ug/sqrt(Hz)"``, ``dt = "10 ms"``, ``radius = "2.5 cm"``,
``omega = ["0.1 deg/s", 0, 0]``; :mod:`errbudget.units`, where ``g`` is standard
gravity), converted to the key's unit and rounded to 15 significant digits, so that a
configuration in datasheet units runs bit for bit as the same configuration in plain
numbers.

Every problem (unknown section or key, a key the chosen layout or kind does not use,
a wrong type, a bad value, an unknown name) raises a ValueError (a TypeError for a
non-boolean value of a boolean key such as ``nonlinear = "false"``) whose message starts
with ``config [section] key:``. Relative ``file`` paths are read from the directory
of the configuration file.

The configuration file and an ``[array] file`` must be regular files (not a device
such as ``/dev/zero``, not a FIFO: checked before they are opened) of at most
:data:`MAX_FILE_BYTES` (64 MiB), in UTF-8 (a UTF-8 byte-order mark is accepted); an
error names the file, and for a byte that is not UTF-8 its line and the section and
key where it lies.
"""
from __future__ import annotations

import dataclasses
import json
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError, InputTypeError, is_labelled, relabel
from .._validate import as_bool
from ..estimation.priors import PRIORS, GyroPrior
from ..estimation.registry import METHODS, get_estimator
from ..model.geometry import Array
from ..model.sources import SOURCES, SensorErrors
from ..runspec import RUN_KEYS, RunSpec
from .files import MAX_FILE_BYTES
from .files import as_path as _as_path
from .document import defaults_used, describe_errors
from .files import read_text as _read_text
from .keys import CONFIG_KEYS, KEY_UNITS, LAYOUTS, MOTION_KINDS, PRESETS, config_keys, key_unit, keys_doc
from .keys import with_preset as _with_preset
from .toml import toml_value as _toml_text
from .values import choices as _choices
from .values import check_keys as _check_keys
from .values import check_used as _check_used
from .values import number as _number
from .values import integer as _integer
from .values import string as _string
from .values import matrix as _matrix
from .values import vector as _vector
from .values import table as _table

# errbudget.analysis.simulation and errbudget.model.motion (numba kernels, scipy.interpolate: about 0.25 s) are
# imported where they are used, so that a configuration's errors (TOML, sections, keys, units, values) appear before
# them: the command line checks a configuration first.
__doc__ = __doc__.replace("{keys}\n", keys_doc())

__all__ = [
    "CONFIG_KEYS",
    "LAYOUTS",
    "MAX_FILE_BYTES",
    "MOTION_KINDS",
    "PRIORS",
    "RunConfig",
    "SIMULATE_LABELS",
    "config_from_dict",
    "config_keys",
    "describe_errors",
    "key_unit",
    "load_config",
]

_SECTIONS = tuple(CONFIG_KEYS)  # array, motion, sensors, run, gyroscope, report
#: the ``[report]`` keys -> the keyword of :func:`errbudget.workflows.assess_config` they set
_REPORT_KEYS = {"estimators": "compare", "runs": "compare_runs", "duration": "compare_duration",
                "averaging": "averaging"}
_ARRAY_KEYS = tuple(k.key for k in CONFIG_KEYS["array"])
_MOTION_KEYS = tuple(k.key for k in CONFIG_KEYS["motion"])
_SENSOR_KEYS = tuple(k.key for k in CONFIG_KEYS["sensors"])  # each source's own keys
_RUN_KEYS = tuple(k.key for k in CONFIG_KEYS["run"])
_ARRAY_FILE_KEYS = ("name", "positions", "directions", "sensor", "nonlinear")

_RUN_DEFAULTS = {k.key: k.default for k in CONFIG_KEYS["run"]}
#: the parameters of :func:`errbudget.simulate` a configuration's sections give -> their labels in messages
SIMULATE_LABELS = {"motion": "config [motion]", "errors": "config [sensors]"}


# ----------------------------------------------------------------- value checks
# --------------------------------------------------------------------- sections
def _parse_array(table, base_dir):
    where = "config [array]"
    _check_keys(table, _ARRAY_KEYS, where)
    layout = _string(table.get("layout", "paper"), f"{where} layout", tuple(LAYOUTS))
    rest = {k: v for k, v in table.items() if k != "layout"}
    _check_used(rest, LAYOUTS[layout], where, f"layout {layout!r}")
    try:
        if layout in ("paper", "nine_single_axis"):
            l = _number(rest.get("l", 1.0), f"{where} l", minimum=0.0, strict=True, unit="m")
            return Array.paper(l) if layout == "paper" else Array.nine_single_axis(l)
        if layout in ("tetrahedron", "octahedron", "cube"):
            r = _number(rest.get("radius", 1.0), f"{where} radius", minimum=0.0, strict=True, unit="m")
            return getattr(Array, layout)(r)
        if layout == "triads":
            if "positions" not in rest:
                raise InputError(f"{where} positions", "required by layout 'triads' (S rows [x, y, z], m)")
            return Array.triads(_matrix(rest["positions"], f"{where} positions", unit="m"))
        if layout == "elements":
            return _elements(rest, where, "elements", "required by layout 'elements'")
        # layout == "file"
        return _array_from_file(rest, base_dir, where)
    except (ValueError, TypeError) as exc:
        if is_labelled(exc, "config "):  # a key of the section named already
            raise
        raise InputError(where, exc.message if is_labelled(exc) and exc.parameter == "array" else str(exc)) from None


def _elements(data, where, name, required):
    """An Array of single-axis elements from a table with positions, directions, sensor."""
    for key in ("positions", "directions"):
        if key not in data:
            raise InputError(f"{where} {key}", f"{required} (E rows [x, y, z])")
    pos = _matrix(data["positions"], f"{where} positions", unit="m")
    dirs = _matrix(data["directions"], f"{where} directions")
    if len(dirs) != len(pos):
        raise InputError(f"{where} directions", f"expected {len(pos)} rows (one per position), got {len(dirs)}")
    sensor = None if data.get("sensor") is None else _int_list(data["sensor"], f"{where} sensor", len(pos))
    nonlinear = as_bool(data.get("nonlinear", False), f"{where} nonlinear")  # bool("false") would be True
    return Array(pos, dirs, sensor, name=name, nonlinear=nonlinear)


def _int_list(value, label, n):
    if not isinstance(value, (list, tuple)) or len(value) != n:
        raise InputError(label, f"expected a list of {n} integers (one per element), got {value!r}")
    return np.array([_integer(v, label, minimum=0) for v in value], dtype=np.int64)


def _array_from_file(rest, base_dir, where):
    if "file" not in rest:
        raise InputError(f"{where} file", "required by layout 'file' (a TOML or JSON file of Array.to_dict() keys)")
    name = rest["file"]
    if not isinstance(name, str):
        raise InputError(f"{where} file", f"expected a path string, got {name!r}")
    path = Path(name)
    if not path.is_absolute() and base_dir is not None:
        path = Path(base_dir) / path
    text = _read_text(path, f"{where} file: {str(path)!r}")
    kind = "JSON" if path.suffix.lower() == ".json" else "TOML"
    try:
        data = json.loads(text) if kind == "JSON" else tomllib.loads(text)
    except ValueError as exc:  # also tomllib.TOMLDecodeError, json.JSONDecodeError
        raise InputError(f"{where} file", f"{str(path)!r} is not valid {kind} ({exc})") from None
    except RecursionError:
        raise InputError(f"{where} file", f"{str(path)!r} is not valid {kind} (nested too deeply)") from None
    fwhere = f"{where} file {path.name}:"
    if not isinstance(data, dict):
        raise InputError(fwhere[:-1], f"expected a table with keys {_choices(_ARRAY_FILE_KEYS)}")
    _check_keys(data, _ARRAY_FILE_KEYS, fwhere)
    aname = data.get("name", path.stem)
    if not isinstance(aname, str):
        raise InputError(f"{fwhere} name", f"expected a string, got {aname!r}")
    return _elements(data, fwhere.rstrip(":"), aname, "required")


def _parse_motion(table):
    where = "config [motion]"
    _check_keys(table, _MOTION_KEYS, where)
    kind = _string(table.get("kind", "constant"), f"{where} kind", tuple(MOTION_KINDS))
    rest = {k: v for k, v in table.items() if k != "kind"}
    _check_used(rest, MOTION_KINDS[kind], where, f"kind {kind!r}")
    try:
        if kind == "constant":
            if "omega" in rest and "w" in rest:
                raise InputError(f"{where} w", "give either omega (rad/s, 3 numbers) or w (rad/s), not both")
            if "omega" in rest:
                omega = _vector(rest["omega"], f"{where} omega", unit="rad/s")
                from ..model.motion import ConstantRotation  # after the values are read (see the imports)

                return ConstantRotation(omega)
            w = _number(rest.get("w", 1.0), f"{where} w", unit="rad/s")
            from ..model.motion import ConstantRotation

            return ConstantRotation.paper(w)
        w = _number(rest.get("w", 1.0), f"{where} w", minimum=0.0, strict=True, unit="rad/s")
        if kind == "random":
            tau = _number(rest.get("timescale", 50.0), f"{where} timescale", minimum=0.0, strict=True, unit="s")
            seed = _integer(rest.get("seed", 0), f"{where} seed", minimum=0)
            from ..model.motion import RandomRotation

            return RandomRotation(w, timescale=tau, seed=seed)
        span = _number(rest.get("span", 2000.0), f"{where} span", minimum=0.0, strict=True, unit="s")
        from ..model.motion import paper_trajectory

        return paper_trajectory(w, duration=span)
    except (ValueError, TypeError) as exc:
        if is_labelled(exc, "config "):  # a key of the section named already
            raise
        raise InputError(where, str(exc)) from None


def _parse_sensors(table, array):
    """SensorErrors from the ``[sensors]`` table: each source record reads its own keys."""
    where = "config [sensors]"
    _check_keys(table, _SENSOR_KEYS, where)
    table, _ = _with_preset(table)
    kw = {}
    for src in SOURCES:
        kw.update(src.from_config(table, array, where))
    try:
        return SensorErrors(**kw)
    except (ValueError, TypeError) as exc:
        raise InputError(where, f"{exc}") from None


def _parse_run(table, label):
    """Validated run settings (names, not objects) from a table; ``label(key)`` names a key in errors."""
    out = {}
    for key, value in table.items():
        lab = label(key)
        if key in ("duration", "dt"):
            out[key] = _number(value, lab, minimum=0.0, strict=True, unit="s")
        elif key == "gyro_noise":
            out[key] = _number(value, lab, minimum=0.0, unit="rad/s")
        elif key == "estimator":
            out[key] = _string(value, lab, tuple(sorted(METHODS)))
        elif key == "prior":
            out[key] = _string(value, lab, PRIORS)
        elif key == "seed":
            out[key] = _integer(value, lab, minimum=0)
        elif key == "chunk":
            out[key] = _integer(value, lab, minimum=1)
        else:
            raise InputError(lab, f"unknown key; expected one of {_choices(_RUN_KEYS)}")
    return out


def _parse_gyroscope(table):
    """The ``[gyroscope]`` section: a :class:`errbudget.model.gyro.Gyroscope` (datasheet units accepted)."""
    from ..model.gyro import Gyroscope

    for key, value in table.items():
        where = f"config [gyroscope] {key}"
        if key not in KEY_UNITS["gyroscope"]:
            raise InputError(where, f"unknown key; expected one of {_choices(tuple(KEY_UNITS['gyroscope']))}")
        if isinstance(value, bool) or not isinstance(value, (int, float, str)):
            raise InputError(where, f"expected a number or a string with a unit, got {type(value).__name__}")
    try:
        return Gyroscope.from_datasheet(**table)
    except (ValueError, TypeError) as exc:
        if isinstance(exc, (InputError, InputTypeError)):  # the datasheet's key, in the section
            raise InputError(f"config [gyroscope] {exc.parameter}", exc.message, exc.unit) from None
        raise ValueError(f"config [gyroscope] {exc}") from None


def _parse_report(table, run, motion):
    """The ``[report]`` section: keyword arguments of :func:`errbudget.workflows.assess_config`, checked against the
    run (its work: :func:`errbudget.workflows.check_report_work`, before the work)."""
    out = {}
    for key, value in table.items():
        lab = f"config [report] {key}"
        if key == "estimators":
            if value == "all":
                out["compare"] = "all"
            elif isinstance(value, list) and value and all(isinstance(v, str) for v in value):
                out["compare"] = tuple(_string(v, lab, tuple(sorted(METHODS))) for v in value)
            else:
                raise InputError(lab, "expected \"all\" or a non-empty list of estimator names "
                                 f"({_choices(tuple(sorted(METHODS)))}), got {value!r:.60}")
            gyro = [n for n in out["compare"] if get_estimator(n).needs_gyroscope] if value != "all" else []
            if gyro and isinstance(run["prior"], (str, GyroPrior)):
                raise InputError(lab, f"{gyro[0]!r} fuses a classical gyroscope with the array; give a [gyroscope] "
                                 "section and prior = \"gyro\"")
        elif key == "runs":
            out["compare_runs"] = _integer(value, lab, minimum=2)
        elif key == "duration":
            d = _number(value, lab, minimum=0.0, strict=True, unit="s")
            if not d <= motion.duration * (1 + 1e-12):
                raise InputError(lab, f"{d:g} s is longer than the motion {motion!r}, defined for "
                                 f"{motion.duration:g} s")
            if d / run["dt"] < 4:
                raise InputError(lab, f"{d:g} s is fewer than 4 samples at dt = {run['dt']:g} s")
            out["compare_duration"] = d
        elif key == "averaging":
            a = _number(value, lab, minimum=0.0, strict=True, unit="s")
            if a < run["dt"]:
                raise InputError(lab, f"{a:g} s is shorter than one sample (dt = {run['dt']:g} s)")
            out["averaging"] = a
        else:
            raise InputError(lab, f"unknown key; expected one of {_choices(tuple(_REPORT_KEYS))}")
    return out


def _run_kwargs(settings, motion, label, gyroscope=None):
    """``simulate`` keyword arguments from validated settings; checks them against the motion."""
    from ..analysis.simulation import MAX_SAMPLES

    s = {**_RUN_DEFAULTS, **settings}
    ratio = s["duration"] / s["dt"]
    if not ratio <= MAX_SAMPLES:  # also inf (dt = 5e-324, duration = 1e300): no int(inf)
        first, second = sorted((label("duration"), label("dt")), key=lambda x: not x.startswith("option"))
        raise InputError(f"{first}, {second}", f"{s['duration']:g} s at dt = {s['dt']:g} s is "
                         f"{ratio:.3g} samples, more than {MAX_SAMPLES:.3g}")
    n = int(round(ratio))
    if n < 1:
        raise InputError(label("duration"), f"{s['duration']:g} s is shorter than one sample (dt = {s['dt']:g} s)")
    last = (n - 1) * s["dt"]
    if last > motion.duration * (1 + 1e-12):
        raise InputError(label("duration"), f"{s['duration']:g} s (last sample at {last:g} s) is longer than "
                         f"the motion {motion!r}, defined for {motion.duration:g} s")
    if gyroscope is not None:
        if s["prior"] != "gyro":
            raise InputError(label("prior"), f"the [gyroscope] section is the run's prior only with prior = "
                             f"\"gyro\", got {s['prior']!r}")
        if "gyro_noise" in settings:
            raise InputError(label("gyro_noise"), "the [gyroscope] section gives the gyroscope; leave gyro_noise "
                             "out")
        prior = gyroscope
    else:
        prior = GyroPrior(s["gyro_noise"]) if s["prior"] == "gyro" else s["prior"]
    if get_estimator(s["estimator"]).needs_gyroscope and gyroscope is None:
        raise InputError(label("estimator"), f"{s['estimator']!r} fuses a gyroscope with the array; give a "
                         "[gyroscope] section and prior = \"gyro\"")
    return {"duration": s["duration"], "dt": s["dt"], "estimator": s["estimator"], "prior": prior,
            "seed": s["seed"], "chunk": s["chunk"]}


# ------------------------------------------------------------------- the result
@dataclass
class RunConfig:
    """A parsed configuration: the objects and keyword arguments of one simulation.

    Attributes
    ----------
    array : errbudget.Array
        The nominal array (positions in m).
    motion : errbudget.motion.Motion
        The true motion (rad/s, rad/s^2).
    errors : errbudget.SensorErrors
        The sensors' error sources (m/s^2, m, rad).
    run : dict
        Keyword arguments for :func:`errbudget.simulate`: ``duration`` (s), ``dt`` (s),
        ``estimator`` (str), ``prior`` ('true', 'self' or a ``GyroPrior`` with sigma in
        rad/s), ``seed`` (int), ``chunk`` (samples).
    settings : dict
        The ``[run]`` values as given (names, not objects; absent keys left out), from
        which ``run`` is built; :meth:`with_run` overrides them.
    source : pathlib.Path or None
        The file read, or None for the built-in defaults.
    given : dict
        The document as read (its tables; empty for the built-in defaults), for reports
        that show the values as written.
    report_options : dict
        The ``[report]`` section as keyword arguments of
        :func:`errbudget.workflows.assess_config` (``compare``,
        ``compare_runs``, ``compare_duration``; absent keys left out).
    defaults : list of str
        The values taken from a default, not written in the configuration (``'[run] dt = 0.25 s'``):
        shown beside every result made from it.
    """

    array: Array
    motion: "Motion"  # errbudget.model.motion.Motion (imported where it is used)
    errors: SensorErrors
    run: dict
    settings: dict = field(default_factory=dict)
    source: Path | None = None
    given: dict = field(default_factory=dict)
    report_options: dict = field(default_factory=dict)
    defaults: list = field(default_factory=list)

    @property
    def n_samples(self):
        """Number of samples of the run, ``round(duration/dt)``."""
        return int(round(self.run["duration"] / self.run["dt"]))

    @property
    def spec(self):
        """The run as a :class:`errbudget.runspec.RunSpec` (array, motion, errors and the ``[run]`` settings; not
        ``chunk``, which changes no number)."""
        return RunSpec(self.array, self.motion, self.errors, **{k: self.run[k] for k in RUN_KEYS})

    @property
    def prior_name(self):
        """The prior as a name: ``'true'``, ``'self'`` or ``'gyro'``."""
        return self.run["prior"] if isinstance(self.run["prior"], str) else "gyro"

    def with_run(self, **overrides):
        """A copy with some ``[run]`` values replaced (None values are ignored).

        Parameters
        ----------
        **overrides
            Any of ``duration`` (s), ``dt`` (s), ``estimator``, ``prior``
            ('true' | 'self' | 'gyro'), ``gyro_noise`` (rad/s), ``seed``, ``chunk``,
            checked as in the file (errors name the key as ``option --key``).

        Returns
        -------
        RunConfig
        """
        given = {k: v for k, v in overrides.items() if v is not None}

        def label(key):
            return f"option --{key.replace('_', '-')}" if key in given else f"config [run] {key}"

        settings = {**self.settings, **_parse_run(given, label)}
        from ..model.gyro import Gyroscope

        gyro = self.run["prior"] if isinstance(self.run["prior"], Gyroscope) else None
        run = _run_kwargs(settings, self.motion, label, gyro)
        return dataclasses.replace(self, run=run, settings=settings,
                                   report_options=_parse_report(self.given.get("report", {}), run, self.motion))

    def simulate(self, progress=False, **kwargs):
        """Run :func:`errbudget.simulate` with this configuration.

        Parameters
        ----------
        progress : callable or False
            As :func:`errbudget.simulate`'s: called as ``progress(k)`` after each chunk of
            k samples (the command line passes its bar's).
        **kwargs
            Further keyword arguments of :func:`errbudget.simulate` (``keep_W``,
            ``prior0``); they take precedence over :attr:`run`.

        Returns
        -------
        errbudget.SimulationResult
            omega, omega_hat in rad/s; alpha, alpha_hat in rad/s^2; dt in s.
        """
        from ..analysis.simulation import simulate

        try:
            return simulate(self.array, self.motion, self.errors, **{**self.run, **kwargs}, progress=progress)
        except ValueError as exc:  # the motion and the errors are the configuration's
            new = relabel(exc, SIMULATE_LABELS)
            if new is None:
                raise
            raise new from None

    def defaults_for(self, run_keys):
        """:attr:`defaults` without the ``[run]`` keys a result does not use.

        Parameters
        ----------
        run_keys : iterable of str
            The ``[run]`` keys the result uses (``('dt', 'estimator')`` for a datasheet).

        Returns
        -------
        list of str
        """
        keep = {f"[run] {k} " for k in run_keys}
        return [d for d in self.defaults if not d.startswith("[run] ") or any(d.startswith(k) for k in keep)]

    def sensor_inputs(self):
        """The ``[sensors]`` keys as written and in SI, one dict per key.

        Returns
        -------
        list of dict
            ``key``, ``given`` (the TOML value as written, a str), ``si_text`` (the value
            in SI with its unit, or the parsed record for a table value), ``unit`` (SI).
            The paper's defaults when the document has no ``[sensors]`` table.
        """
        from ..model.sources import SOURCES
        from ..units import DIMENSIONS, kind_of_unit, to_si

        keys = {k.key: k for src in SOURCES for k in src.config_keys}
        table = self.given.get("sensors")
        if table is None:  # the defaults: the paper's preset
            table = dict(PRESETS["paper"])
        else:
            table, _ = _with_preset(table)
        rows = []
        for key, value in table.items():
            ck = keys[key]
            kind = kind_of_unit(ck.unit) if ck.unit else None
            row = {"key": key, "given": _toml_text(value), "unit": DIMENSIONS[kind].si if kind else ck.unit}
            if kind and isinstance(value, (int, float, str, list)) and not isinstance(value, bool):
                try:
                    si = to_si(value, kind, key, plain_unit=ck.unit)
                    row["si_text"] = (", ".join(f"{x:.6g}" for x in np.ravel(si)) if np.ndim(si)
                                      else f"{float(si):.6g}")
                except (ValueError, TypeError):
                    row["si_text"] = _toml_text(value)
            else:
                param = getattr(self.errors, key, None)
                row["si_text"] = repr(param) if param is not None and not isinstance(param, str) else _toml_text(value)
            rows.append(row)
        return rows

    def document(self):
        """The configuration as a document (TOML-able tables) that rebuilds this run.

        ``config_from_dict(cfg.document())`` gives a configuration whose
        :meth:`simulate` reproduces this one's bit for bit: the document as read
        (:attr:`given`: ``[array]``, ``[motion]``, ``[sensors]`` as written, units and
        all), with ``[run]`` replaced by the settings actually used (the file's,
        :meth:`with_run`'s and the command line's overrides, the defaults filled in:
        ``duration``, ``dt`` in s, ``estimator``, ``prior``, ``gyro_noise`` in rad/s
        with the 'gyro' prior or when given, ``seed``, ``chunk``). It stands alone: an
        ``[array] file`` is inlined as ``layout = "elements"`` with the file's
        ``positions``, ``directions`` (as written there, so that the normalisation
        gives the same floats), ``sensor`` and ``nonlinear`` (its ``name`` is a label
        only and is not kept). Every value is a str, bool, int, float, or a list or
        table of them: ``json.dumps`` and a TOML writer take it as it is (the result
        files store it as JSON: :func:`errbudget.results.load_config_of`).

        Returns
        -------
        dict
            Tables ``array``, ``motion``, ``sensors`` (those given) and ``run``; a new
            object (changing it changes nothing here).

        Raises
        ------
        ValueError
            ``config [array] file: ...``: the array file cannot be read again, or no
            longer holds the array of this configuration (edited since it was read);
            ``config: ...``: the document does not rebuild this configuration (a
            RunConfig built by hand from objects that no document describes, as far
            as their descriptions show, or a ``[run]`` value that no document can
            hold, such as a SeedSequence).

        Examples
        --------
        >>> cfg = config_from_dict({"array": {"layout": "cube", "radius": "5 cm"}},
        ...                        overrides={"duration": 10.0})
        >>> doc = cfg.document()
        >>> doc["array"], doc["run"]["duration"], doc["run"]["prior"]
        ({'layout': 'cube', 'radius': '5 cm'}, 10.0, 'self')
        >>> config_from_dict(doc).run == cfg.run
        True
        """
        from .document import document_of

        return document_of(self, config_from_dict)

    def describe(self):
        """One line of text each for the array, motion, sensors and run settings.

        Returns
        -------
        dict of str
            Keys ``'array'``, ``'motion'``, ``'sensors'``, ``'run'``.
        """
        r = self.run
        if isinstance(r["prior"], GyroPrior):
            prior = f"gyro (sigma {r['prior'].sigma:.4g} rad/s)"
        elif not isinstance(r["prior"], str):
            prior = r["prior"].describe()
        else:
            prior = r["prior"]
        return {
            "array": repr(self.array),
            "motion": repr(self.motion),
            "sensors": describe_errors(self.errors),
            "run": (f"duration {r['duration']:g} s, dt {r['dt']:g} s, estimator {r['estimator']}, "
                    f"prior {prior}, seed {r['seed']}"),
        }


# ---------------------------------------------------------------------- loading
def _overrides(overrides):
    """The overrides mapping (None: no overrides); a TypeError naming ``overrides`` otherwise."""
    if overrides is None:
        return {}
    if not isinstance(overrides, dict) or not all(isinstance(k, str) for k in overrides):
        raise InputTypeError("overrides", f"expected a dict of [run] keys, got {type(overrides).__name__} "
                        f"{overrides!r:.60}")
    return overrides


def _check_every_key(data):
    """Refuse an unknown key in any section before any value is read or any object made (the same messages as
    the sections' own checks), so that a misspelt key is reported at once."""
    allowed = {"array": _ARRAY_KEYS, "motion": _MOTION_KEYS, "sensors": _SENSOR_KEYS, "run": _RUN_KEYS,
               "gyroscope": tuple(KEY_UNITS["gyroscope"]), "report": tuple(_REPORT_KEYS)}
    for sec, table in data.items():
        _check_keys(table, allowed[sec], f"config [{sec}]")


def config_from_dict(data, source=None, overrides=None):
    """Build a :class:`RunConfig` from a parsed TOML document.

    Parameters
    ----------
    data : dict
        Tables ``array``, ``motion``, ``sensors``, ``run`` (all optional), with the keys
        and units of the module docstring.
    source : str or path-like, optional
        The file the data came from; relative ``[array] file`` paths are read from its
        directory (default: the current directory).
    overrides : dict, optional
        ``[run]`` values that replace the document's (command-line options; None
        values are ignored), checked like them and named ``option --key`` in errors.

    Returns
    -------
    RunConfig

    Raises
    ------
    ValueError
        Naming the section and key: unknown section or key, a key the chosen layout
        or kind does not use, a wrong type, a bad value, an unknown name, or an
        array that does not observe omega; an ``[array] file`` that cannot be read, is
        not a regular file, is larger than :data:`MAX_FILE_BYTES`, or is not UTF-8.
    TypeError
        ``source`` not a str or path-like, ``overrides`` not a dict, or a boolean key
        (``[array] nonlinear``) given another type, naming it.
    """
    data = _table(data, "config")
    for key, value in data.items():
        if key not in _SECTIONS:
            raise InputError(f"config [{key}]", "unknown section; expected one of "
                             + ", ".join(f"[{s}]" for s in _SECTIONS))
        _table(value, f"config [{key}]")
    source = None if source is None else _as_path(source, "source")
    base_dir = source.parent if source is not None else None
    _check_every_key(data)  # the cheapest errors first: every section's keys, then its values
    given = {k: v for k, v in _overrides(overrides).items() if v is not None}

    def label(key):
        return f"option --{key.replace('_', '-')}" if key in given else f"config [run] {key}"

    settings = {**_parse_run(data.get("run", {}), label), **_parse_run(given, label)}
    array = _parse_array(data.get("array", {}), base_dir)
    errors = _parse_sensors(data.get("sensors", {"preset": "paper"}), array)
    gyroscope = _parse_gyroscope(data["gyroscope"]) if "gyroscope" in data else None
    motion = _parse_motion(data.get("motion", {}))  # the first heavy import (errbudget.model.motion), last
    run = _run_kwargs(settings, motion, label, gyroscope)
    report_options = _parse_report(data.get("report", {}), run, motion)
    return RunConfig(array, motion, errors, run, settings, source, given=data, report_options=report_options,
                     defaults=defaults_used(data, settings, errors))


def load_config(path=None, overrides=None):
    """Read a TOML configuration file (or the paper's defaults).

    Parameters
    ----------
    path : str or path-like or None
        The TOML file; None gives the paper's run (``Array.paper(1.0)``,
        ``ConstantRotation.paper(1.0)``, ``SensorErrors.paper()``, T = 2000 s,
        dt = 0.25 s, estimator 'rotated', prior 'self', seed 0).
    overrides : dict, optional
        ``[run]`` values replacing the file's, e.g. from command-line options
        (``duration`` in s, ``dt`` in s, ``seed``, ``estimator``, ``prior``,
        ``gyro_noise`` in rad/s, ``chunk``); None values are ignored.

    Returns
    -------
    RunConfig

    Raises
    ------
    ValueError
        If the file cannot be read, is not a regular file, is larger than
        :data:`MAX_FILE_BYTES`, is not UTF-8 or not valid TOML, or a value is wrong
        (see :func:`config_from_dict`); the message names the file (and the section
        and key).
    TypeError
        ``path`` not a str or path-like, ``overrides`` not a dict, or a boolean key
        (``[array] nonlinear``) given another type.
    """
    if path is None:
        return config_from_dict({}, overrides=overrides)
    path = _as_path(path, "path")
    label = f"config {str(path)!r}"
    text = _read_text(path, label)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(label, f"invalid TOML: {exc}") from None
    except RecursionError:
        raise InputError(label, "invalid TOML: nested too deeply") from None
    return config_from_dict(data, source=path, overrides=overrides)
