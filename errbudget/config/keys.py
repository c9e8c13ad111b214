"""The configuration's keys: every section's keys with their units, defaults and meanings (:data:`CONFIG_KEYS`).

The one home of the keys: the parser's checks (:mod:`errbudget.config`), the units, the
run's defaults (from :data:`errbudget.runspec.RUN_DEFAULTS`), the configuration's
docstring and the documentation's page read it.
"""
from __future__ import annotations

from ..estimation.registry import METHODS
from ..model.paper import PAPER_DRIFT_PER_DAY, PAPER_RESOLUTION
from ..model.sources import SOURCES, ConfigKey
from ..model.sources.atom_presets import ATOM_PRESETS
from ..runspec import RUN_DEFAULTS
from .values import string

__all__ = ["CONFIG_KEYS", "KEY_UNITS", "LAYOUTS", "MOTION_KINDS", "PRESETS", "config_keys", "key_unit", "keys_doc",
           "with_preset"]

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
        _K("duration", "s", RUN_DEFAULTS["duration"], "the run's length"),
        _K("dt", "s", RUN_DEFAULTS["dt"], "the sample interval"),
        _K("estimator", "", RUN_DEFAULTS["estimator"], " | ".join(METHODS)),
        _K("prior", "", RUN_DEFAULTS["prior"], "true | self | gyro"),
        _K("gyro_noise", "rad/s", 1e-3, "with prior = \"gyro\" and no [gyroscope]: GyroPrior(sigma)"),
        _K("seed", "", RUN_DEFAULTS["seed"], "the run's seed"),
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


def keys_doc():
    """The TOML block of :mod:`errbudget.config`'s docstring, from :data:`CONFIG_KEYS`.

    Returns
    -------
    str
    """
    lines = []
    for sec, keys in CONFIG_KEYS.items():
        lines.append(f"    [{sec}]")
        for k in keys:
            lines.append(f"    {k.toml_example():<27} # {k.unit + ', ' if k.unit else ''}{k.doc}")
        lines.append("")
    return "\n".join(lines) + "\n"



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

#: the plain unit of every configuration key with one (the unit of a plain number), by section; [sensors] from the
#: source records
KEY_UNITS = {sec: {k.key: k.unit for k in keys if k.unit} for sec, keys in CONFIG_KEYS.items() if sec != "sensors"}
KEY_UNITS["gyroscope"] = {k.key: k.unit for k in CONFIG_KEYS["gyroscope"]}  # every key of the section (its check)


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
    return KEY_UNITS.get(section, {}).get(name, "")


#: the ``[sensors] preset`` values: the keys each one adds where the table leaves them out
PRESETS = {"paper": {"resolution": PAPER_RESOLUTION, "drift_per_day": PAPER_DRIFT_PER_DAY}, **ATOM_PRESETS}
#: the keys that give the white noise (a preset's resolution applies only when none of them is given)
_NOISE_KEYS = ("resolution", "noise", "noise_density")


def with_preset(table):
    """The ``[sensors]`` table with its preset's keys added where it leaves them out (the preset key removed),
    and the keys so added.

    Parameters
    ----------
    table : dict
        The ``[sensors]`` table as written.

    Returns
    -------
    tuple
        ``(table, added)``: a new dict, and the list of the keys the preset added.
    """
    where = "config [sensors]"
    if "preset" not in table:
        return dict(table), []
    name = string(table["preset"], f"{where} preset", tuple(PRESETS))
    out = {k: v for k, v in table.items() if k != "preset"}
    added = []
    for key, value in PRESETS[name].items():
        if key in out or (key in _NOISE_KEYS and any(k in out for k in _NOISE_KEYS)):
            continue
        out[key] = value
        added.append(key)
    return out, added
