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
import math
import numbers
import os
import re
import stat
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ._validate import as_bool
from .estimation.priors import PRIORS, GyroPrior
from .estimation.registry import METHODS, get_estimator
from .model.geometry import Array
from .model.sources import PAPER_DRIFT_PER_DAY, PAPER_RESOLUTION, SOURCES, ConfigKey, SensorErrors

# errbudget.analysis.simulation and errbudget.model.motion (numba kernels, scipy.interpolate: about 0.25 s) are
# imported where they are used, so that a configuration's errors (TOML, sections, keys, units, values) appear before
# them: the command line checks a configuration first.
#: samples per chunk of the run by default: errbudget.analysis.simulation.DEFAULT_CHUNK (a test checks they agree)
_DEFAULT_CHUNK = 1 << 15

_K = ConfigKey
#: every configuration key, by section: its plain unit ('' for none), its default (None: none, or set by another
#: key), what it means and a TOML example; ``[sensors]`` from the source records. The one home of the keys: the
#: checks, the units, the run's defaults, this module's docstring and the documentation's page read it.
CONFIG_KEYS = {
    "array": (
        _K("layout", "", "paper", "paper | tetrahedron | octahedron | cube | nine_single_axis | triads | elements | "
           "file"),
        _K("l", "m", 1.0, "the separation of the triads: paper / nine_single_axis"),
        _K("radius", "m", 1.0, "tetrahedron / octahedron / cube"),
        _K("positions", "m", None, "triads (S, 3) or elements (E, 3)", "[[0, 0, 0], ...]"),
        _K("directions", "", None, "elements (E, 3), unit vectors (normalised)", "[[1, 0, 0], ...]"),
        _K("sensor", "", None, "elements: optional head index per element", "[0, 0, ...]"),
        _K("nonlinear", "", False, "elements: accept an array observable only nonlinearly (estimator \"ml\")",
           "false"),
        _K("file", "", None, "file: TOML or JSON with Array.to_dict() keys", '"array.toml"'),
    ),
    "motion": (
        _K("kind", "", "constant", "constant | random | paper"),
        _K("omega", "rad/s", None, "constant: the vector itself (instead of w)", "[0.577, 0.577, 0.577]"),
        _K("w", "rad/s", 1.0, "constant: omega = w (1,1,1)/sqrt(3) when omega is absent; |omega| for random / "
           "paper"),
        _K("timescale", "s", 50.0, "random: the direction turns by about one radian per timescale"),
        _K("seed", "", 0, "random: the trajectory's seed"),
        _K("span", "s", 2000.0, "paper: time spanned by the published rows"),
    ),
    "sensors": (_K("preset", "", None, "\"paper\": the paper's sensors (resolution 7.6e-5 m/s^2, drift 5.9e-7 "
                   "m/s^2/day worst) for the keys not given; without it the table's keys alone (no [sensors] "
                   "table at all: the paper's)", '"paper"'),)
               + tuple(k for src in SOURCES for k in src.config_keys),
    "run": (
        _K("duration", "s", 2000.0, "the run's length"),
        _K("dt", "s", 0.25, "the sample interval"),
        _K("estimator", "", "rotated", " | ".join(METHODS)),
        _K("prior", "", "self", "true | self | gyro"),
        _K("gyro_noise", "rad/s", 1e-3, "with prior = \"gyro\" and no [gyroscope]: GyroPrior(sigma)"),
        _K("seed", "", 0, "the run's seed"),
        _K("chunk", "", _DEFAULT_CHUNK, "samples per chunk (the numbers do not depend on it)"),
    ),
    "gyroscope": (  # optional: with prior = "gyro", a classical gyroscope simulated in the time loop
        _K("arw", "rad/sqrt(s)", 0.0, "angle random walk N (errbudget.model.gyro.Gyroscope)", '"0.125 deg/sqrt(h)"'),
        _K("bias_instability", "rad/s", 0.0, "bias instability B (flicker)", '"1 deg/h"'),
        _K("rate_random_walk", "rad/s/sqrt(s)", 0.0, "rate random walk K"),
        _K("drift", "rad/s^2", 0.0, "rate ramp R"),
        _K("bias", "rad/s", 0.0, "constant bias of every axis"),
    ),
    "report": (  # optional: what errbudget report adds
        _K("estimators", "", None, "a list of estimator names, or \"all\": compared on simulated runs against "
           "|omega| (with \"hybrid\": and its Allan deviation); \"all\" for a filter estimator",
           '["rotated", "integrate", "fused"]'),
        _K("runs", "", 8, "runs per estimator and rate"),
        _K("duration", "s", None, "of each run (default: the run's, at most 2000 s)", "2000.0"),
        _K("averaging", "s", 1.0, "the averaging time at which the usable window and the tolerances are judged "
           "(white noise averaged over it, systematic errors not; at least dt)", "1.0"),
    ),
}
del _K


def config_keys():
    """Every configuration key: section, key, plain unit, default and meaning (:data:`CONFIG_KEYS`).

    Returns
    -------
    list of dict
        ``section``, ``key``, ``unit`` (the unit of a plain number, ``''`` for none),
        ``default`` (the value when the key is absent, None when there is none or another
        key sets it), ``doc``, ``example`` (a TOML value), in the order of the sections.
    """
    return [{"section": sec, "key": k.key, "unit": k.unit, "default": k.default, "doc": k.doc,
             "example": k.toml_example().split(" = ", 1)[1]} for sec, keys in CONFIG_KEYS.items() for k in keys]


def _keys_doc():
    """The TOML block of the module docstring, from :data:`CONFIG_KEYS`."""
    lines = []
    for sec, keys in CONFIG_KEYS.items():
        lines.append(f"    [{sec}]")
        for k in keys:
            lines.append(f"    {k.toml_example():<27} # {k.unit + ', ' if k.unit else ''}{k.doc}")
        lines.append("")
    return "\n".join(lines) + "\n"


__doc__ = __doc__.replace("{keys}\n", _keys_doc())

__all__ = [
    "CONFIG_KEYS",
    "LAYOUTS",
    "MAX_FILE_BYTES",
    "MOTION_KINDS",
    "PRIORS",
    "RunConfig",
    "config_from_dict",
    "config_keys",
    "describe_errors",
    "key_unit",
    "load_config",
    "report",
]

#: array layouts and the keys each one uses (besides ``layout``)
LAYOUTS = {
    "paper": ("l",),
    "tetrahedron": ("radius",),
    "octahedron": ("radius",),
    "cube": ("radius",),
    "nine_single_axis": ("l",),
    "triads": ("positions",),
    "elements": ("positions", "directions", "sensor", "nonlinear"),
    "file": ("file",),
}
#: motion kinds and the keys each one uses (besides ``kind``)
MOTION_KINDS = {
    "constant": ("omega", "w"),
    "random": ("w", "timescale", "seed"),
    "paper": ("w", "span"),
}

_SECTIONS = ("array", "motion", "sensors", "run", "gyroscope", "report")
#: the ``[report]`` keys -> the keyword of :meth:`RunConfig.assess` they set
_REPORT_KEYS = {"estimators": "compare", "runs": "compare_runs", "duration": "compare_duration",
                "averaging": "averaging"}
_ARRAY_KEYS = tuple(k.key for k in CONFIG_KEYS["array"])
_MOTION_KEYS = tuple(k.key for k in CONFIG_KEYS["motion"])
_SENSOR_KEYS = tuple(k.key for k in CONFIG_KEYS["sensors"])  # each source's own keys
_RUN_KEYS = tuple(k.key for k in CONFIG_KEYS["run"])
_ARRAY_FILE_KEYS = ("name", "positions", "directions", "sensor", "nonlinear")

#: the largest configuration or ``[array] file`` read, bytes (64 MiB)
MAX_FILE_BYTES = 64 << 20

_RUN_DEFAULTS = {k.key: k.default for k in CONFIG_KEYS["run"]}


# ----------------------------------------------------------------- value checks
def _choices(names):
    return ", ".join(repr(n) for n in names)


def _check_keys(table, allowed, where):
    """Refuse keys of ``table`` that are not in ``allowed``."""
    for key in table:
        if key not in allowed:
            raise ValueError(f"{where} {key}: unknown key; expected one of {_choices(allowed)}")


def _check_used(table, used, where, what):
    """Refuse keys of ``table`` that the chosen layout/kind does not use."""
    for key in table:
        if key not in used:
            hint = f"keys for {what}: {_choices(used)}" if used else f"{what} takes no other keys"
            raise ValueError(f"{where} {key}: not used by {what} ({hint})")


#: the plain unit of a key -> the kind of quantity a string with a unit may give for it (errbudget.units)
_UNIT_KINDS = {"s": "time", "m": "length", "rad/s": "angular_rate"}


def _number(value, label, *, minimum=None, strict=False, unit=""):
    """A finite real number (TOML integer or float, not a boolean), optionally bounded; for a key with a unit,
    also a string with a unit (``"2000 s"``, ``"5 cm"``, ``"0.01 deg/h"``), converted to the key's unit
    (:func:`errbudget.units.to_unit`: rounded to 15 significant digits, so that the same figure written
    either way gives the same float)."""
    if isinstance(value, str) and unit in _UNIT_KINDS:
        from .units import to_unit

        value = to_unit(value, _UNIT_KINDS[unit], label, unit)
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{label}: expected a number{' (' + unit + ')' if unit else ''}, got {value!r}")
    try:
        x = float(value)
    except OverflowError:  # an integer beyond the float range
        raise ValueError(f"{label}: expected a finite number, got an integer of {len(str(abs(value)))} "
                         "digits") from None
    if not math.isfinite(x):
        raise ValueError(f"{label}: expected a finite number, got {value!r}")
    if minimum is not None and (x <= minimum if strict else x < minimum):
        op = ">" if strict else ">="
        raise ValueError(f"{label}: expected a value {op} {minimum:g}{' ' + unit if unit else ''}, got {value!r}")
    return x


def _integer(value, label, *, minimum=None):
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ValueError(f"{label}: expected an integer, got {value!r}")
    if minimum is not None and value < minimum:
        raise ValueError(f"{label}: expected an integer >= {minimum}, got {value!r}")
    return int(value)


def _string(value, label, names):
    if not isinstance(value, str):
        raise ValueError(f"{label}: expected a string, one of {_choices(names)}, got {value!r}")
    if value not in names:
        raise ValueError(f"{label}: expected one of {_choices(names)}, got {value!r}")
    return value


def _matrix(value, label, cols=3, unit=""):
    """A list of rows of ``cols`` finite numbers (or, with a ``unit``, quantities) -> ndarray (n, cols)."""
    if not isinstance(value, (list, tuple)) or not value:
        raise ValueError(f"{label}: expected a non-empty list of [{', '.join(['x'] * cols)}] rows, got {value!r}")
    for i, row in enumerate(value):
        if not isinstance(row, (list, tuple)) or len(row) != cols:
            raise ValueError(f"{label}: row {i}: expected a list of {cols} numbers, got {row!r}")
    return np.array([[_number(v, f"{label}: row {i}", unit=unit) for v in row] for i, row in enumerate(value)],
                    dtype=float)


def _vector(value, label, unit=""):
    """A list of three finite numbers (or, with a ``unit``, quantities) -> ndarray (3,)."""
    if not isinstance(value, (list, tuple)) or len(value) != 3:
        raise ValueError(f"{label}: expected a list of 3 numbers, got {value!r}")
    return np.array([_number(v, label, unit=unit) for v in value])


def _table(value, label):
    if not isinstance(value, dict):
        raise ValueError(f"{label}: expected a table, got {type(value).__name__} {value!r}")
    return value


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
                raise ValueError(f"{where} positions: required by layout 'triads' (S rows [x, y, z], m)")
            return Array.triads(_matrix(rest["positions"], f"{where} positions", unit="m"))
        if layout == "elements":
            return _elements(rest, where, "elements", "required by layout 'elements'")
        # layout == "file"
        return _array_from_file(rest, base_dir, where)
    except (ValueError, TypeError) as exc:
        if str(exc).startswith("config "):
            raise
        msg = str(exc)
        raise ValueError(f"{where}: {msg[len('array: '):] if msg.startswith('array: ') else msg}") from None


def _elements(data, where, name, required):
    """An Array of single-axis elements from a table with positions, directions, sensor."""
    for key in ("positions", "directions"):
        if key not in data:
            raise ValueError(f"{where} {key}: {required} (E rows [x, y, z])")
    pos = _matrix(data["positions"], f"{where} positions", unit="m")
    dirs = _matrix(data["directions"], f"{where} directions")
    if len(dirs) != len(pos):
        raise ValueError(f"{where} directions: expected {len(pos)} rows (one per position), got {len(dirs)}")
    sensor = None if data.get("sensor") is None else _int_list(data["sensor"], f"{where} sensor", len(pos))
    nonlinear = as_bool(data.get("nonlinear", False), f"{where} nonlinear")  # bool("false") would be True
    return Array(pos, dirs, sensor, name=name, nonlinear=nonlinear)


def _int_list(value, label, n):
    if not isinstance(value, (list, tuple)) or len(value) != n:
        raise ValueError(f"{label}: expected a list of {n} integers (one per element), got {value!r}")
    return np.array([_integer(v, label, minimum=0) for v in value], dtype=np.int64)


def _array_from_file(rest, base_dir, where):
    if "file" not in rest:
        raise ValueError(f"{where} file: required by layout 'file' (a TOML or JSON file of Array.to_dict() keys)")
    name = rest["file"]
    if not isinstance(name, str):
        raise ValueError(f"{where} file: expected a path string, got {name!r}")
    path = Path(name)
    if not path.is_absolute() and base_dir is not None:
        path = Path(base_dir) / path
    label = f"{where} file: {str(path)!r}"
    text = _read_text(path, label)
    kind = "JSON" if path.suffix.lower() == ".json" else "TOML"
    try:
        data = json.loads(text) if kind == "JSON" else tomllib.loads(text)
    except ValueError as exc:  # also tomllib.TOMLDecodeError, json.JSONDecodeError
        raise ValueError(f"{label} is not valid {kind} ({exc})") from None
    except RecursionError:
        raise ValueError(f"{label} is not valid {kind} (nested too deeply)") from None
    fwhere = f"{where} file {path.name}:"
    if not isinstance(data, dict):
        raise ValueError(f"{fwhere} expected a table with keys {_choices(_ARRAY_FILE_KEYS)}")
    _check_keys(data, _ARRAY_FILE_KEYS, fwhere)
    aname = data.get("name", path.stem)
    if not isinstance(aname, str):
        raise ValueError(f"{fwhere} name: expected a string, got {aname!r}")
    return _elements(data, fwhere.rstrip(":"), aname, "required")


def _read_text(path, label):
    """The text of a configuration file: a regular file of at most MAX_FILE_BYTES, in UTF-8.

    Checked with ``os.stat`` before it is opened (a FIFO would block the open, a device
    such as /dev/zero never ends), opened non-blocking and checked again on the open file.
    """
    try:
        st = os.stat(path)
        _check_regular(st, path, label)
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
        try:
            _check_regular(os.fstat(fd), path, label)  # the file opened is the file checked
            with os.fdopen(fd, "rb") as fh:
                fd = None
                raw = fh.read(MAX_FILE_BYTES + 1)
        finally:
            if fd is not None:
                os.close(fd)
    except OSError as exc:
        raise ValueError(f"{label}: cannot read it ({exc.strerror or exc})") from None
    if len(raw) > MAX_FILE_BYTES:
        raise ValueError(f"{label}: larger than the limit of {MAX_FILE_BYTES} bytes (64 MiB)")
    return _decode(raw, label)


def _check_regular(st, path, label):
    if not stat.S_ISREG(st.st_mode):
        kind = ("a directory" if stat.S_ISDIR(st.st_mode) else "a FIFO" if stat.S_ISFIFO(st.st_mode) else
                "a device" if stat.S_ISCHR(st.st_mode) or stat.S_ISBLK(st.st_mode) else
                "a socket" if stat.S_ISSOCK(st.st_mode) else "not a regular file")
        raise ValueError(f"{label}: expected a regular file, got {kind}")
    if st.st_size > MAX_FILE_BYTES:
        raise ValueError(f"{label}: {st.st_size} bytes, larger than the limit of {MAX_FILE_BYTES} bytes (64 MiB)")


_HEADER = re.compile(r"^\s*\[+\s*([^\]]*?)\s*\]+")
_KEY = re.compile(r"^\s*([A-Za-z0-9_.\-\"' ]+?)\s*=")


def _decode(raw, label):
    """UTF-8 text of ``raw``; an error names the file and, for a bad byte, its line, section and key."""
    if raw[:2] in (b"\xff\xfe", b"\xfe\xff"):
        raise ValueError(f"{label}: not UTF-8 text (it starts with a UTF-16 byte-order mark); save it as UTF-8")
    if b"\x00" in raw:
        line = raw[:raw.index(b"\x00")].count(b"\n") + 1
        raise ValueError(f"{label}: not UTF-8 text (NUL bytes from line {line}: UTF-16 or binary?); save it as UTF-8")
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        before = raw[:exc.start].decode("utf-8", errors="replace").split("\n")
        section = None
        for ln in before:
            m = _HEADER.match(ln)
            if m:
                section = m.group(1)
        m = _KEY.match(before[-1])
        where = (f", in [{section}]" if section is not None else ", before any section") \
            + (f" {m.group(1).strip()}" if m else "")
        raise ValueError(f"{label}: not UTF-8 text (byte 0x{raw[exc.start]:02x} at line {len(before)}, column "
                         f"{len(before[-1]) + 1}{where}); save it as UTF-8") from None


def _parse_motion(table):
    where = "config [motion]"
    _check_keys(table, _MOTION_KEYS, where)
    kind = _string(table.get("kind", "constant"), f"{where} kind", tuple(MOTION_KINDS))
    rest = {k: v for k, v in table.items() if k != "kind"}
    _check_used(rest, MOTION_KINDS[kind], where, f"kind {kind!r}")
    try:
        if kind == "constant":
            if "omega" in rest and "w" in rest:
                raise ValueError(f"{where} w: give either omega (rad/s, 3 numbers) or w (rad/s), not both")
            if "omega" in rest:
                omega = _vector(rest["omega"], f"{where} omega", unit="rad/s")
                from .model.motion import ConstantRotation  # after the values are read (see the imports)

                return ConstantRotation(omega)
            w = _number(rest.get("w", 1.0), f"{where} w", unit="rad/s")
            from .model.motion import ConstantRotation

            return ConstantRotation.paper(w)
        w = _number(rest.get("w", 1.0), f"{where} w", minimum=0.0, strict=True, unit="rad/s")
        if kind == "random":
            tau = _number(rest.get("timescale", 50.0), f"{where} timescale", minimum=0.0, strict=True, unit="s")
            seed = _integer(rest.get("seed", 0), f"{where} seed", minimum=0)
            from .model.motion import RandomRotation

            return RandomRotation(w, timescale=tau, seed=seed)
        span = _number(rest.get("span", 2000.0), f"{where} span", minimum=0.0, strict=True, unit="s")
        from .model.motion import paper_trajectory

        return paper_trajectory(w, duration=span)
    except (ValueError, TypeError) as exc:
        if str(exc).startswith("config "):
            raise
        raise ValueError(f"{where}: {exc}") from None


#: the ``[sensors] preset`` values: the keys each one adds where the table leaves them out
PRESETS = {"paper": {"resolution": PAPER_RESOLUTION, "drift_per_day": PAPER_DRIFT_PER_DAY}}
#: the keys that give the white noise (a preset's resolution applies only when none of them is given)
_NOISE_KEYS = ("resolution", "noise", "noise_density")


def _with_preset(table):
    """The ``[sensors]`` table with its preset's keys added where it leaves them out (the preset key removed),
    and the keys so added."""
    where = "config [sensors]"
    if "preset" not in table:
        return dict(table), []
    name = _string(table["preset"], f"{where} preset", tuple(PRESETS))
    out = {k: v for k, v in table.items() if k != "preset"}
    added = []
    for key, value in PRESETS[name].items():
        if key in out or (key in _NOISE_KEYS and any(k in out for k in _NOISE_KEYS)):
            continue
        out[key] = value
        added.append(key)
    return out, added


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
        raise ValueError(f"{where}: {exc}") from None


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
            raise ValueError(f"{lab}: unknown key; expected one of {_choices(_RUN_KEYS)}")
    return out


def _parse_gyroscope(table):
    """The ``[gyroscope]`` section: a :class:`errbudget.model.gyro.Gyroscope` (datasheet units accepted)."""
    from .model.gyro import Gyroscope

    for key, value in table.items():
        where = f"config [gyroscope] {key}"
        if key not in _KEY_UNITS["gyroscope"]:
            raise ValueError(f"{where}: unknown key; expected one of {_choices(tuple(_KEY_UNITS['gyroscope']))}")
        if isinstance(value, bool) or not isinstance(value, (int, float, str)):
            raise ValueError(f"{where}: expected a number or a string with a unit, got {type(value).__name__}")
    try:
        return Gyroscope.from_datasheet(**table)
    except (ValueError, TypeError) as exc:
        raise ValueError(f"config [gyroscope] {exc}") from None


def _parse_report(table, run, motion):
    """The ``[report]`` section: keyword arguments of :meth:`RunConfig.assess`, checked against the run."""
    out = {}
    for key, value in table.items():
        lab = f"config [report] {key}"
        if key == "estimators":
            if value == "all":
                out["compare"] = "all"
            elif isinstance(value, list) and value and all(isinstance(v, str) for v in value):
                out["compare"] = tuple(_string(v, lab, tuple(sorted(METHODS))) for v in value)
            else:
                raise ValueError(f"{lab}: expected \"all\" or a non-empty list of estimator names "
                                 f"({_choices(tuple(sorted(METHODS)))}), got {value!r:.60}")
            gyro = [n for n in out["compare"] if get_estimator(n).needs_gyroscope] if value != "all" else []
            if gyro and isinstance(run["prior"], (str, GyroPrior)):
                raise ValueError(f"{lab}: {gyro[0]!r} fuses a classical gyroscope with the array; give a [gyroscope] "
                                 "section and prior = \"gyro\"")
        elif key == "runs":
            out["compare_runs"] = _integer(value, lab, minimum=2)
        elif key == "duration":
            d = _number(value, lab, minimum=0.0, strict=True, unit="s")
            if not d <= motion.duration * (1 + 1e-12):
                raise ValueError(f"{lab}: {d:g} s is longer than the motion {motion!r}, defined for "
                                 f"{motion.duration:g} s")
            if d / run["dt"] < 4:
                raise ValueError(f"{lab}: {d:g} s is fewer than 4 samples at dt = {run['dt']:g} s")
            out["compare_duration"] = d
        elif key == "averaging":
            a = _number(value, lab, minimum=0.0, strict=True, unit="s")
            if a < run["dt"]:
                raise ValueError(f"{lab}: {a:g} s is shorter than one sample (dt = {run['dt']:g} s)")
            out["averaging"] = a
        else:
            raise ValueError(f"{lab}: unknown key; expected one of {_choices(tuple(_REPORT_KEYS))}")
    if "runs" in table or "estimators" in table:
        _check_report_work(out, run)
    return out


def _check_report_work(options, run):
    """Refuse (naming ``[report] runs``) a comparison of estimators of more samples than the work budget: runs x
    rates x estimators x the samples of a run (:func:`errbudget._validate.check_work`)."""
    from ._validate import check_work
    from .estimation.registry import get_estimator
    from .experiments.assessment import COMPARE_ALL, COMPARE_DURATION, COMPARE_RUNS
    from .experiments.estimators import COMPARE_RATES

    est = run["estimator"] if isinstance(run["estimator"], str) else getattr(run["estimator"], "name", "")
    compare = options.get("compare")
    if compare is None and get_estimator(run["estimator"]).is_filter:
        compare = "all"
    names = set(COMPARE_ALL if compare == "all" else compare or ()) | {est}
    runs = options.get("compare_runs", COMPARE_RUNS)
    samples = options.get("compare_duration", min(run["duration"], COMPARE_DURATION)) / run["dt"]
    rates = len(COMPARE_RATES) + 1
    check_work(float(runs) * rates * len(names) * samples, "config [report] runs",
               f"the comparison of {len(names)} estimators, {runs:.4g} runs at each of {rates} rates, of "
               f"{samples:.4g} samples each", hint="fewer runs, or a shorter [report] duration")


def _run_kwargs(settings, motion, label, gyroscope=None):
    """``simulate`` keyword arguments from validated settings; checks them against the motion."""
    from .analysis.simulation import MAX_SAMPLES

    s = {**_RUN_DEFAULTS, **settings}
    ratio = s["duration"] / s["dt"]
    if not ratio <= MAX_SAMPLES:  # also inf (dt = 5e-324, duration = 1e300): no int(inf)
        first, second = sorted((label("duration"), label("dt")), key=lambda x: not x.startswith("option"))
        raise ValueError(f"{first}, {second}: {s['duration']:g} s at dt = {s['dt']:g} s is "
                         f"{ratio:.3g} samples, more than {MAX_SAMPLES:.3g}")
    n = int(round(ratio))
    if n < 1:
        raise ValueError(f"{label('duration')}: {s['duration']:g} s is shorter than one sample (dt = {s['dt']:g} s)")
    last = (n - 1) * s["dt"]
    if last > motion.duration * (1 + 1e-12):
        raise ValueError(f"{label('duration')}: {s['duration']:g} s (last sample at {last:g} s) is longer than "
                         f"the motion {motion!r}, defined for {motion.duration:g} s")
    if gyroscope is not None:
        if s["prior"] != "gyro":
            raise ValueError(f"{label('prior')}: the [gyroscope] section is the run's prior only with prior = "
                             f"\"gyro\", got {s['prior']!r}")
        if "gyro_noise" in settings:
            raise ValueError(f"{label('gyro_noise')}: the [gyroscope] section gives the gyroscope; leave gyro_noise "
                             "out")
        prior = gyroscope
    else:
        prior = GyroPrior(s["gyro_noise"]) if s["prior"] == "gyro" else s["prior"]
    if get_estimator(s["estimator"]).needs_gyroscope and gyroscope is None:
        raise ValueError(f"{label('estimator')}: {s['estimator']!r} fuses a gyroscope with the array; give a "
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
        The ``[report]`` section as keyword arguments of :meth:`assess` (``compare``,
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
        from .model.gyro import Gyroscope

        gyro = self.run["prior"] if isinstance(self.run["prior"], Gyroscope) else None
        run = _run_kwargs(settings, self.motion, label, gyro)
        return dataclasses.replace(self, run=run, settings=settings,
                                   report_options=_parse_report(self.given.get("report", {}), run, self.motion))

    def simulate(self, progress=False, **kwargs):
        """Run :func:`errbudget.simulate` with this configuration.

        Parameters
        ----------
        progress : bool
            Show a tqdm progress bar on stderr.
        **kwargs
            Further keyword arguments of :func:`errbudget.simulate` (``keep_W``,
            ``prior0``); they take precedence over :attr:`run`.

        Returns
        -------
        errbudget.SimulationResult
            omega, omega_hat in rad/s; alpha, alpha_hat in rad/s^2; dt in s.
        """
        from .analysis.simulation import simulate

        try:
            return simulate(self.array, self.motion, self.errors, **{**self.run, **kwargs}, progress=progress)
        except ValueError as exc:  # the motion and the errors are the configuration's
            msg = str(exc)
            for name, sec in (("motion:", "motion"), ("errors:", "sensors")):
                if msg.startswith(name):
                    raise ValueError(f"config [{sec}]: {msg[len(name):].lstrip()}") from None
            raise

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
        from .model.sources import SOURCES
        from .units import DIMENSIONS, kind_of_unit, to_si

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

    def assess(self, mc=False, **kwargs):
        """Assess the configuration: the numbers of the error-budget report.

        Parameters
        ----------
        mc : bool
            Also simulate the run and compare its Allan deviation with the budget.
        **kwargs
            Passed to :func:`errbudget.experiments.assessment.assess` (``rates``,
            ``members``, ``optimise``, ``compare``, ...), over :attr:`report_options`.

        Returns
        -------
        errbudget.experiments.assessment.Assessment

        Raises
        ------
        ValueError
            ``config [motion]: ...`` for a configuration the report cannot serve
            (``|omega| = 0``), ``config [array]: ...`` for an array that does not observe
            omega.
        """
        from ._validate import check_work
        from .experiments.assessment import assess

        r = self.run
        if mc is True:  # the whole run simulated, before the work
            check_work(float(self.n_samples), "config [run] duration", f"the report's simulated run of "
                       f"{self.n_samples:.4g} samples", hint="a shorter run, or the report without --mc")
        try:
            return assess(self.array, self.motion, self.errors, duration=r["duration"], dt=r["dt"],
                          estimator=r["estimator"], prior=r["prior"], seed=r["seed"], mc=mc,
                          full_scale=getattr(self.errors, "full_scale", None),
                          **{**self.report_options, **kwargs})
        except ValueError as exc:
            msg = str(exc)
            for name, sec in (("motion:", "motion"), ("errors:", "sensors"), ("omega:", "array"),
                              ("array:", "array")):
                if msg.startswith(name):
                    raise ValueError(f"config [{sec}]: {msg[len(name):].lstrip()}") from None
            raise

    def report(self, out, mc=False, force=False, command=None, date=None, **kwargs):
        """Write the error-budget report of the configuration into the directory ``out``.

        Parameters
        ----------
        out : str or os.PathLike
            The directory (``index.html``, ``report.md``, ``report.json``, the figures
            as PNG); an existing non-empty one is refused unless ``force``.
        mc : bool
            Add the Monte-Carlo run (see :meth:`assess`).
        force : bool
            Replace an existing directory (only once the new one is complete).
        command : str, optional
            The command line or call recorded as the report's provenance (default: a
            description of this call).
        date : str, optional
            The date shown (default: today, ISO 8601, UTC).
        **kwargs
            As for :meth:`assess`.

        Returns
        -------
        list of pathlib.Path
            The files written.
        """
        import datetime

        from .report.assessment import check_report_dir, write_report
        from .report.provenance import provenance

        check_report_dir(out, force)  # before the work
        a = self.assess(mc=mc, **kwargs)
        if command is None:
            command = f"errbudget.report({str(self.source) if self.source else None!r}, mc={mc})"
        if date is None:
            date = datetime.datetime.now(datetime.timezone.utc).date().isoformat()
        defaults = self.defaults_for(("duration", "dt", "estimator", "prior", "seed"))
        if "averaging" not in {**self.report_options, **kwargs}:
            defaults.append("[report] averaging = 1.0 s")
        inputs = {"source": None if self.source is None else str(self.source), "sensors": self.sensor_inputs(),
                  "motion": repr(self.motion), "defaults": defaults}
        return write_report(a, out, inputs, provenance(command), date=date, force=force)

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
        import copy

        doc = {k: copy.deepcopy(v) for k, v in self.given.items() if k != "run"}
        where = "config [array] file"
        if isinstance(doc.get("array"), dict) and doc["array"].get("layout") == "file":
            name = doc["array"].get("file")
            path = Path(name)
            if not path.is_absolute() and self.source is not None:
                path = Path(self.source).parent / path
            text = _read_text(path, f"{where}: {str(path)!r}")
            try:
                data = json.loads(text) if path.suffix.lower() == ".json" else tomllib.loads(text)
            except (ValueError, RecursionError) as exc:
                raise ValueError(f"{where}: {str(path)!r} is no longer valid ({exc})") from None
            if not isinstance(data, dict):
                raise ValueError(f"{where}: {str(path)!r} no longer holds a table")
            doc["array"] = {"layout": "elements", **{k: copy.deepcopy(data[k]) for k in
                                                     ("positions", "directions", "sensor", "nonlinear")
                                                     if data.get(k) is not None}}
        r = self.run
        if not isinstance(r.get("seed"), int) or isinstance(r.get("seed"), bool):
            raise ValueError(f"config: [run] seed {r.get('seed')!r} is not an integer: no document holds it")
        prior = r["prior"]
        run = {"duration": float(r["duration"]), "dt": float(r["dt"]), "estimator": r["estimator"],
               "prior": prior if isinstance(prior, str) else "gyro", "seed": int(r["seed"]),
               "chunk": int(r["chunk"])}
        doc.pop("gyroscope", None)
        if isinstance(prior, GyroPrior):
            run["gyro_noise"] = float(prior.sigma)
        elif not isinstance(prior, str):  # a Gyroscope: its section, in SI
            doc["gyroscope"] = {k: float(getattr(prior, k)) for k in _KEY_UNITS["gyroscope"]}
        elif "gyro_noise" in self.settings:
            run["gyro_noise"] = float(self.settings["gyro_noise"])
        doc["run"] = run
        # the document must rebuild this configuration: checked here, not found out when a run is rebuilt
        try:
            back = config_from_dict(doc)
        except (ValueError, TypeError) as exc:
            if doc.get("array", {}).get("layout") == "elements" and str(exc).startswith("config [array]"):
                raise ValueError(f"{where}: no longer holds the array of this configuration ({exc})") from None
            raise ValueError(f"config: the document does not rebuild this configuration ({exc})") from None
        a, b = self.array, back.array
        if not (a.positions.shape == b.positions.shape and np.array_equal(a.positions, b.positions)
                and np.array_equal(a.directions, b.directions) and np.array_equal(a.sensor, b.sensor)
                and a.nonlinear == b.nonlinear):
            what = where if self.given.get("array", {}).get("layout") == "file" else "config [array]"
            raise ValueError(f"{what}: the document gives another array than this configuration's "
                             f"({b!r} against {a!r}): the file was edited since it was read, or the array was "
                             "not read from a document")
        for key, mine, theirs in (("motion", repr(self.motion), repr(back.motion)),
                                  ("sensors", describe_errors(self.errors), describe_errors(back.errors))):
            if mine != theirs:
                raise ValueError(f"config: the document's [{key}] gives {theirs}, this configuration has {mine} "
                                 "(a RunConfig built from objects that no document describes)")
        rb = back.run
        same_prior = (rb["prior"] == prior if not isinstance(prior, GyroPrior) else
                      isinstance(rb["prior"], GyroPrior) and rb["prior"].sigma == prior.sigma)
        if {k: v for k, v in rb.items() if k != "prior"} != {k: v for k, v in r.items() if k != "prior"} or (
                not same_prior):
            raise ValueError(f"config: the document's [run] gives {rb}, this configuration has {r}")
        return doc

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


def describe_errors(errors):
    """A one-line human description of sensor errors (each source record describes itself).

    Parameters
    ----------
    errors : errbudget.SensorErrors or None
        Noise in m/s^2 per element, drift rate in m/s^2/s (shown per day), position
        error in m, misalignment in rad, scale factor (dimensionless), specific force
        in m/s^2.

    Returns
    -------
    str
    """
    if errors is None:
        return "none (noiseless)"
    parts = [src.describe(errors) for src in SOURCES]
    return ", ".join(p for p in parts if p)


#: the plain unit of every configuration key with one (the unit of a plain number), by section; [sensors] from the
#: source records
_KEY_UNITS = {sec: {k.key: k.unit for k in keys if k.unit} for sec, keys in CONFIG_KEYS.items() if sec != "sensors"}
_KEY_UNITS["gyroscope"] = {k.key: k.unit for k in CONFIG_KEYS["gyroscope"]}  # every key of the section (its check)


def key_unit(key):
    """The unit of a configuration key's plain numbers (``'m'`` for ``'array.l'``; ``''`` for none).

    Parameters
    ----------
    key : str
        ``section.key``.

    Returns
    -------
    str
    """
    section, _, name = str(key).partition(".")
    if section == "sensors":
        return next((k.unit for src in SOURCES for k in src.config_keys if k.key == name), "")
    return _KEY_UNITS.get(section, {}).get(name, "")


def _toml_text(value):
    """A TOML value as written: ``"25 ug/sqrt(Hz)"``, ``5.9e-07``, ``{ size = "15 ug", tau_min = "1 s" }``."""
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{k} = {_toml_text(v)}" for k, v in value.items()) + " }"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_text(v) for v in value) + "]"
    return repr(value)


def report(config=None, out="errbudget-report", mc=False, force=False, **kwargs):
    """Write the error-budget report of a configuration (``errbudget report``).

    Parameters
    ----------
    config : str or path-like or RunConfig or None
        A TOML file, a parsed configuration, or None for the paper's run.
    out : str or os.PathLike
        The report's directory (see :meth:`RunConfig.report`).
    mc : bool
    force : bool
    **kwargs
        As for :meth:`RunConfig.report`.

    Returns
    -------
    list of pathlib.Path
    """
    cfg = config if isinstance(config, RunConfig) else load_config(config)
    return cfg.report(out, mc=mc, force=force, **kwargs)


# ---------------------------------------------------------------------- loading
def _as_path(value, name):
    """A path argument (str or os.PathLike of str) as a Path; a TypeError naming ``name`` otherwise."""
    if not isinstance(value, (str, os.PathLike)) or isinstance(os.fspath(value), bytes):
        raise TypeError(f"{name}: expected a file path (str or os.PathLike), got {type(value).__name__} {value!r:.60}")
    return Path(value)


def _overrides(overrides):
    """The overrides mapping (None: no overrides); a TypeError naming ``overrides`` otherwise."""
    if overrides is None:
        return {}
    if not isinstance(overrides, dict) or not all(isinstance(k, str) for k in overrides):
        raise TypeError(f"overrides: expected a dict of [run] keys, got {type(overrides).__name__} "
                        f"{overrides!r:.60}")
    return overrides


def _check_every_key(data):
    """Refuse an unknown key in any section before any value is read or any object made (the same messages as
    the sections' own checks), so that a misspelt key is reported at once."""
    allowed = {"array": _ARRAY_KEYS, "motion": _MOTION_KEYS, "sensors": _SENSOR_KEYS, "run": _RUN_KEYS,
               "gyroscope": tuple(_KEY_UNITS["gyroscope"]), "report": tuple(_REPORT_KEYS)}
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
            raise ValueError(f"config [{key}]: unknown section; expected one of "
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
                     defaults=_defaults_used(data, settings, errors))


def _defaults_used(data, settings, errors):
    """The values the configuration took from a default (not written in it), as ``'[section] key = value'``.

    Only those the run uses: the layout's size, the motion's keys, the run's settings (not ``chunk``, which
    changes no number), the ``[sensors]`` keys a preset added (a missing table: the paper's preset), and the
    sensors' conventions and patterns that apply to what is given.
    """
    keys = {sec: {k.key: k for k in ks} for sec, ks in CONFIG_KEYS.items()}
    out = []

    def note(sec, key, value=None):
        k = keys[sec][key]
        v = k.default if value is None else value
        unit = f" {k.unit}" if k.unit and not isinstance(v, str) else ""
        out.append(f"[{sec}] {key} = {_toml_text(v)}{unit}")

    arr = data.get("array", {})
    layout = arr.get("layout", "paper")
    if "layout" not in arr:
        note("array", "layout")
    for key in LAYOUTS[layout]:
        if key not in arr and keys["array"][key].default is not None and key != "nonlinear":
            note("array", key)
    mot = data.get("motion", {})
    kind = mot.get("kind", "constant")
    if "kind" not in mot:
        note("motion", "kind")
    for key in MOTION_KINDS[kind]:
        if key in mot or keys["motion"][key].default is None or (kind == "constant" and key == "w" and "omega" in mot):
            continue
        note("motion", key)
    if "sensors" not in data:
        out.append("[sensors] preset = \"paper\" (no [sensors] table)")
    sens = data.get("sensors", {"preset": "paper"})
    _, added = _with_preset(sens)
    for key in added:
        unit = keys["sensors"][key].unit
        out.append(f"[sensors] {key} = {_toml_text(PRESETS[sens['preset']][key])} {unit} (preset "
                   f"{sens['preset']!r})")
    if "noise_density" in sens and "noise_convention" not in sens:
        note("sensors", "noise_convention")
    if errors.bias is not None and errors.bias.rate > 0 and "drift_direction" not in sens:
        note("sensors", "drift_direction")
    for key in ("duration", "dt", "estimator", "prior", "seed"):
        if key not in settings:
            note("run", key)
    return out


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
        raise ValueError(f"{label}: invalid TOML: {exc}") from None
    except RecursionError:
        raise ValueError(f"{label}: invalid TOML: nested too deeply") from None
    return config_from_dict(data, source=path, overrides=overrides)
