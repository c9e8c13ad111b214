"""What a configuration says: the document that rebuilds it (:meth:`errbudget.config.RunConfig.document`),
its sensors in one line (:func:`describe_errors`), the values it took from a default (:func:`defaults_used`)."""
from __future__ import annotations

import copy
import json
import tomllib
from pathlib import Path

import numpy as np

from ..errors import InputError, is_labelled
from ..estimation.priors import GyroPrior
from ..model.sources import SOURCES
from .files import read_text
from .keys import CONFIG_KEYS, KEY_UNITS, LAYOUTS, MOTION_KINDS, PRESETS, with_preset
from .toml import toml_value

__all__ = ["defaults_used", "describe_errors", "document_of"]


def document_of(cfg, rebuild):
    """The configuration as a document (TOML-able tables) that rebuilds this run
    (:meth:`errbudget.config.RunConfig.document`, which says what it holds).

    Parameters
    ----------
    cfg : errbudget.config.RunConfig
    rebuild : callable
        The parser the document must rebuild ``cfg`` with (:func:`errbudget.config.config_from_dict`; passed in,
        so that this module does not import the package that imports it).

    Returns
    -------
    dict

    Raises
    ------
    ValueError
        As :meth:`errbudget.config.RunConfig.document`.
    """
    doc = {k: copy.deepcopy(v) for k, v in cfg.given.items() if k != "run"}
    where = "config [array] file"
    if isinstance(doc.get("array"), dict) and doc["array"].get("layout") == "file":
        name = doc["array"].get("file")
        path = Path(name)
        if not path.is_absolute() and cfg.source is not None:
            path = Path(cfg.source).parent / path
        text = read_text(path, f"{where}: {str(path)!r}")
        try:
            data = json.loads(text) if path.suffix.lower() == ".json" else tomllib.loads(text)
        except (ValueError, RecursionError) as exc:
            raise InputError(where, f"{str(path)!r} is no longer valid ({exc})") from None
        if not isinstance(data, dict):
            raise InputError(where, f"{str(path)!r} no longer holds a table")
        doc["array"] = {"layout": "elements", **{k: copy.deepcopy(data[k]) for k in
                                                 ("positions", "directions", "sensor", "nonlinear")
                                                 if data.get(k) is not None}}
    r = cfg.run
    if not isinstance(r.get("seed"), int) or isinstance(r.get("seed"), bool):
        raise InputError("config", f"[run] seed {r.get('seed')!r} is not an integer: no document holds it")
    prior = r["prior"]
    run = {"duration": float(r["duration"]), "dt": float(r["dt"]), "estimator": r["estimator"],
           "prior": prior if isinstance(prior, str) else "gyro", "seed": int(r["seed"]),
           "chunk": int(r["chunk"])}
    doc.pop("gyroscope", None)
    if isinstance(prior, GyroPrior):
        run["gyro_noise"] = float(prior.sigma)
    elif not isinstance(prior, str):  # a Gyroscope: its section, in SI
        doc["gyroscope"] = {k: float(getattr(prior, k)) for k in KEY_UNITS["gyroscope"]}
    elif "gyro_noise" in cfg.settings:
        run["gyro_noise"] = float(cfg.settings["gyro_noise"])
    doc["run"] = run
    # the document must rebuild this configuration: checked here, not found out when a run is rebuilt
    try:
        back = rebuild(doc)
    except (ValueError, TypeError) as exc:
        if doc.get("array", {}).get("layout") == "elements" and is_labelled(exc, "config [array]"):
            raise InputError(where, f"no longer holds the array of this configuration ({exc})") from None
        raise InputError("config", f"the document does not rebuild this configuration ({exc})") from None
    a, b = cfg.array, back.array
    if not (a.positions.shape == b.positions.shape and np.array_equal(a.positions, b.positions)
            and np.array_equal(a.directions, b.directions) and np.array_equal(a.sensor, b.sensor)
            and a.nonlinear == b.nonlinear):
        what = where if cfg.given.get("array", {}).get("layout") == "file" else "config [array]"
        raise InputError(what, "the document gives another array than this configuration's "
                         f"({b!r} against {a!r}): the file was edited since it was read, or the array was "
                         "not read from a document")
    for key, mine, theirs in (("motion", repr(cfg.motion), repr(back.motion)),
                              ("sensors", describe_errors(cfg.errors), describe_errors(back.errors))):
        if mine != theirs:
            raise InputError("config", f"the document's [{key}] gives {theirs}, this configuration has {mine} "
                             "(a RunConfig built from objects that no document describes)")
    rb = back.run
    same_prior = (rb["prior"] == prior if not isinstance(prior, GyroPrior) else
                  isinstance(rb["prior"], GyroPrior) and rb["prior"].sigma == prior.sigma)
    if {k: v for k, v in rb.items() if k != "prior"} != {k: v for k, v in r.items() if k != "prior"} or (
            not same_prior):
        raise InputError("config", f"the document's [run] gives {rb}, this configuration has {r}")
    return doc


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


def defaults_used(data, settings, errors):
    """The values the configuration took from a default (not written in it), as ``'[section] key = value'``.

    Only those the run uses: the layout's size, the motion's keys, the run's settings (not ``chunk``, which
    changes no number), the ``[sensors]`` keys a preset added (a missing table: the paper's preset), and the
    sensors' conventions and patterns that apply to what is given.

    Parameters
    ----------
    data : dict
        The document as read.
    settings : dict
        The ``[run]`` settings given (the file's and the overrides).
    errors : errbudget.SensorErrors

    Returns
    -------
    list of str
    """
    keys = {sec: {k.key: k for k in ks} for sec, ks in CONFIG_KEYS.items()}
    out = []

    def note(sec, key, value=None):
        k = keys[sec][key]
        v = k.default if value is None else value
        unit = f" {k.unit}" if k.unit and not isinstance(v, str) else ""
        out.append(f"[{sec}] {key} = {toml_value(v)}{unit}")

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
    _, added = with_preset(sens)
    for key in added:
        unit = keys["sensors"][key].unit
        out.append(f"[sensors] {key} = {toml_value(PRESETS[sens['preset']][key])} {unit} (preset "
                   f"{sens['preset']!r})")
    if "noise_density" in sens and "noise_convention" not in sens:
        note("sensors", "noise_convention")
    if errors.bias is not None and errors.bias.rate > 0 and "drift_direction" not in sens:
        note("sensors", "drift_direction")
    for key in ("duration", "dt", "estimator", "prior", "seed"):
        if key not in settings:
            note("run", key)
    return out
