"""Datasheet units: quantities such as ``"25 ug/sqrt(Hz)"`` or ``"0.01 deg/h"`` read into SI floats.

Configs and the Python API accept a number (SI), a string with a unit, or a pint
Quantity for every physical parameter; :func:`to_si` turns any of them into an SI
float (or an ndarray, elementwise), checked against a named kind of
:data:`DIMENSIONS` (``'noise_density'``, ``'angle_random_walk'``, ...).

``g`` IS STANDARD GRAVITY, NOT THE GRAM
---------------------------------------
Accelerometer datasheets write accelerations in g, standard gravity
(9.80665 m/s^2): ``"ug"``, ``"mg"``, ``"ng"`` are micro-, milli- and nano-g,
``"kg"`` is kilo-g (9806.65 m/s^2, shock ratings), never the kilogram. errbudget
never needs masses, so in errbudget's unit registry the symbol ``g`` (with every
prefix) is standard gravity; the gram exists only spelled out (``gram``, a mass,
which no kind accepts). A pint Quantity made with another registry (where ``g`` is
the gram) is read through its unit names: its ``microgram`` is a mass and is
refused with a message saying so; write ``standard_gravity`` or ``g0`` there.

Other symbols: ``h`` is the hour, ``d`` and ``day`` the day, ``deg`` (``°``) the
degree, ``arcsec``/``arcmin``, ``mdeg``, ``urad`` (``µrad``), ``um`` (``µm``),
``ppm``, ``%``, ``Gal``; the rest is pint's default registry. Angles are a
dimension of their own here (pint makes the radian dimensionless, which would
let ``"10 Hz"`` pass for an angular rate or ``"100 ppm"`` for an angle): ``rad/s``
and ``Hz`` do not convert into each other, ``rpm`` is ``2 pi rad/min``.

Square roots
------------
pint cannot read ``sqrt(Hz)``; datasheets write it many ways, all accepted:
``sqrt(Hz)``, ``√Hz``, ``√(Hz)``, ``rtHz``, ``rt(Hz)``, ``Hz^0.5``, ``Hz**0.5``,
``Hz^(1/2)`` (``sqrt(...)``, ``√`` and ``rt`` are rewritten to ``(...)**0.5``,
``^`` to ``**``). Division chains left to right: ``deg/h/sqrt(h)`` is
``deg h^-1.5``; ``(m/s)/sqrt(h)`` is a velocity random walk (the same dimension
as ``m/s^2/sqrt(Hz)``).

Exactness
---------
A value read with a unit is converted in 34-digit decimal arithmetic (the
registry's factors are Decimals, from pint's definitions: pi to 50 digits, g0 =
9.80665 exactly) and then rounded to 15 significant decimal digits,
``float(f"{x:.15g}")`` of the exactly converted x, so that the same physical value
written in datasheet units or as its SI decimal gives the same float, bit for bit:
``to_si("25 ug/sqrt(Hz)", ...)`` is ``float("2.4516625e-4")``. (pint's chain of
float factors alone can be a few ulp off -- its factor for ``ug`` is not
``float("9.80665e-6")`` -- and a config that said ``2.4516625e-4`` would then not
reproduce a run that said ``25 ug/sqrt(Hz)``.) The rounding moves a value by at
most 5e-15 of itself (half a unit in the 15th digit), ten orders of magnitude
below any datasheet's precision; a value that is not a short decimal (``"1 deg/h"``
is pi/648000 rad/s) becomes the 15-digit decimal nearest to it. Plain numbers in
SI are returned unchanged (only made float). :func:`from_si` is the quotient by
the unit's factor (correctly rounded), or its 15-digit decimal when :func:`to_si`
reads that back as the same float (``from_si(9.80665e-6, "ug")`` is 1.0), so
that ``to_si(f"{from_si(x, u)!r} {u}")`` gives back ``x`` exactly for every SI
value ``x`` with at most 15 significant digits.

White-noise conventions (stated here once)
------------------------------------------
A white noise is specified by a density N (units/sqrt(Hz), e.g. m/s^2/sqrt(Hz)
or rad/s/sqrt(Hz) = rad/sqrt(s)). errbudget draws white samples at interval
``dt`` with a per-sample standard deviation sigma; two readings of the datasheet
number are supported by name (:data:`NOISE_CONVENTIONS`):

``"ieee952"`` (the default)
    IEEE Std 952-1997 (Annex C): for white rate noise the Allan deviation is
    ``sigma_Allan(tau) = N / sqrt(tau)`` (N is the angle / velocity random walk
    coefficient; equivalently the two-sided amplitude spectral density). The mean
    of m = tau/dt samples of standard deviation sigma has standard deviation
    ``sigma / sqrt(m)``, so ``sigma_Allan(tau) = sigma sqrt(dt / tau)`` and
    ``sigma = N / sqrt(dt)``.
``"asd_one_sided"``
    The datasheet gives the one-sided amplitude spectral density
    ``ASD = S1^(1/2)``, whose square integrated over ``[0, 1/(2 dt)]`` is the
    variance. White samples have ``S1 = 2 sigma^2 dt`` up to Nyquist, so
    ``sigma = ASD / sqrt(2 dt)``: the IEEE 952 coefficient is ``N = ASD / sqrt(2)``
    (``sigma_Allan(tau) = ASD / sqrt(2 tau)``).

:func:`white_sigma` gives sigma from a density, :func:`white_density` the inverse.

pint is imported only when a string or a Quantity is converted (``import errbudget``
and plain numbers never import it); the registry is built once.

Examples
--------
>>> to_si("25 ug/sqrt(Hz)", "noise_density", "noise") == 2.4516625e-4
True
>>> to_si("5.9e-7 m/s^2/day", "drift_rate", "drift")
6.8287037037037e-12
>>> to_si(["0.15 mg", 1e-3], "acceleration", "bias").tolist()
[0.0014709975, 0.001]
>>> format_quantity(to_si("0.15 deg/sqrt(h)", "angle_random_walk", "arw"), "deg/sqrt(h)")
'0.15 deg/sqrt(h)'
>>> white_sigma(2.5e-4, 0.25)  # m/s^2/sqrt(Hz) sampled at 4 Hz: m/s^2 per sample
0.0005
"""
from __future__ import annotations

import functools
import math
import numbers
import re
import sys
import types
from dataclasses import dataclass
from decimal import ROUND_HALF_EVEN, Context, Decimal, localcontext

import numpy as np

from .errors import InputError, InputTypeError
from ._validate import as_array, as_bool, as_choice, finite_real, integer_digits

__all__ = ["Dimension", "DIMENSIONS", "NOISE_CONVENTIONS", "to_si", "to_unit", "from_si", "convert", "format_quantity",
           "kind_of_unit", "white_sigma", "white_density", "unit_registry"]


@dataclass(frozen=True)
class Dimension:
    """A named kind of physical quantity that errbudget reads.

    Attributes
    ----------
    name : str
        The kind's name, a key of :data:`DIMENSIONS` (``'noise_density'``).
    si : str
        Its SI unit, the unit of the float :func:`to_si` returns (``'m/s^2/sqrt(Hz)'``).
    dimension : str
        The dimension in words, for messages (``'acceleration/sqrt(frequency)'``).
    noun : str
        What a quantity of this dimension is, with its article (``'an acceleration'``).
    description : str
        Where errbudget uses it.
    example : str
        A datasheet string of this kind (``'25 ug/sqrt(Hz)'``).
    units : tuple of str
        Unit strings of datasheets known to be read (tested; others pint knows work too).
    """

    name: str
    si: str
    dimension: str
    noun: str
    description: str
    example: str
    units: tuple


def _dims(*rows):
    return types.MappingProxyType({r[0]: Dimension(*r) for r in rows})


#: kind name -> :class:`Dimension`, every kind of quantity errbudget reads (read-only mapping)
DIMENSIONS = _dims(
    ("acceleration", "m/s^2", "acceleration", "an acceleration",
     "specific force, bias, resolution (g is standard gravity)", "0.15 mg",
     ("m/s^2", "m/s**2", "m/s²", "mm/s^2", "um/s^2", "µm/s^2", "g", "mg", "ug", "µg", "ng", "Gal", "mGal")),
    ("noise_density", "m/s^2/sqrt(Hz)", "acceleration/sqrt(frequency)",
     "an acceleration noise density (velocity random walk)",
     "white accelerometer noise; also velocity random walk, (m/s)/sqrt(h)", "25 ug/sqrt(Hz)",
     ("m/s^2/sqrt(Hz)", "ug/sqrt(Hz)", "ug/√Hz", "ug/√(Hz)", "ug/rtHz", "ug/rt(Hz)", "ug/Hz^0.5", "ug/Hz**0.5",
      "ug/Hz^(1/2)", "mg/sqrt(Hz)", "ng/sqrt(Hz)", "um/s^2/sqrt(Hz)", "m/s/sqrt(s)", "(m/s)/sqrt(h)",
      "m/s/sqrt(h)", "mm/s/sqrt(h)")),
    ("accel_random_walk", "m/s^2/sqrt(s)", "acceleration/sqrt(time)", "an acceleration random walk",
     "bias random walk of an accelerometer (m/s^3/sqrt(Hz) = m/s^2/sqrt(s))", "0.5 ug/sqrt(s)",
     ("m/s^2/sqrt(s)", "m/s^3/sqrt(Hz)", "ug/sqrt(s)", "ug/sqrt(h)", "mg/sqrt(h)", "ug/s/sqrt(Hz)",
      "m/s^2/sqrt(h)", "m/s^2/√h")),
    ("drift_rate", "m/s^3", "acceleration/time", "an acceleration drift rate",
     "bias drift rate (datasheets give ug/day, m/s^2/day, mg/h)", "5.9e-7 m/s^2/day",
     ("m/s^3", "m/s^2/s", "m/s^2/day", "m/s^2/d", "ug/day", "ug/d", "mg/h", "ug/h", "ug/s", "mg/day")),
    ("velocity", "m/s", "velocity", "a velocity",
     "velocity-increment quantisation", "3 mm/s", ("m/s", "mm/s", "um/s", "cm/s", "m/h")),
    ("length", "m", "length", "a length", "positions, lever arms, misplacement", "30 um",
     ("m", "cm", "mm", "um", "µm", "μm", "nm")),
    ("angle", "rad", "angle", "an angle", "misalignment", "10 urad",
     ("rad", "mrad", "urad", "µrad", "nrad", "deg", "°", "mdeg", "arcmin", "arcsec")),
    ("time", "s", "time", "a time", "durations, sample intervals, correlation times", "2 h",
     ("s", "ms", "us", "min", "h", "hour", "d", "day")),
    ("frequency", "Hz", "frequency", "a frequency", "sample rates, bandwidths", "100 Hz",
     ("Hz", "kHz", "mHz", "1/s")),
    ("dimensionless", "1", "dimensionless", "a pure number", "scale factors, cross-coupling (ppm, %)", "100 ppm",
     ("", "ppm", "%", "percent")),
    ("angular_rate", "rad/s", "angle/time", "an angular rate", "omega, gyro bias", "0.01 deg/h",
     ("rad/s", "mrad/s", "urad/s", "deg/s", "deg/h", "deg/hr", "deg/day", "°/h", "mdeg/s", "arcsec/s", "rpm")),
    ("angle_random_walk", "rad/sqrt(s)", "angle/sqrt(time)", "an angle random walk",
     "white rate noise (rad/s/sqrt(Hz) = rad/sqrt(s); datasheets give deg/sqrt(h))", "0.15 deg/sqrt(h)",
     ("rad/sqrt(s)", "rad/s/sqrt(Hz)", "deg/sqrt(h)", "deg/√h", "deg/rt(h)", "deg/h/sqrt(Hz)", "deg/h/√Hz",
      "deg/s/sqrt(Hz)", "urad/s/sqrt(Hz)", "mdeg/s/rtHz", "deg/hr^0.5")),
    ("rate_random_walk", "rad/s^2/sqrt(Hz)", "angle/time/sqrt(time)", "a rate random walk",
     "random walk of a gyro bias (rad/s^2/sqrt(Hz) = rad/s/sqrt(s); deg/h/sqrt(h))", "0.3 deg/h/sqrt(h)",
     ("rad/s^2/sqrt(Hz)", "rad/s/sqrt(s)", "deg/h/sqrt(h)", "deg/h/√h", "deg/h^1.5", "deg/s/sqrt(s)",
      "deg/h/rt(h)")),
    ("rate_ramp", "rad/s^2", "angle/time^2", "a rate ramp", "angular acceleration, gyro drift ramp",
     "0.02 deg/h^2", ("rad/s^2", "deg/h^2", "deg/h/h", "rad/s/day", "deg/s/h", "deg/h/day", "deg/s^2")),
)

#: names of the white-noise conventions (see the module docstring)
NOISE_CONVENTIONS = ("ieee952", "asd_one_sided")

_SQRT2 = math.sqrt(2.0)
#: the decimal arithmetic of unit factors (pint's definitions give pi to 50 digits)
_CONTEXT = Context(prec=34, rounding=ROUND_HALF_EVEN)


# ----------------------------------------------------------------------------- the registry
@functools.cache
def unit_registry():
    """errbudget's pint registry, built once: pint's defaults with ``g`` = standard gravity and angles a dimension.

    Imports pint (the only function that does). The gram loses its symbol ``g`` (standard gravity takes it, with
    every prefix: ``ug``, ``mg``, ``kg`` are micro-, milli-, kilo-g), pint's constants are rewritten from ``kg`` to
    ``kilogram``, and the radian is the base unit of a dimension ``[angle]`` (pint makes it dimensionless). Its
    numbers are Decimals (``non_int_type=Decimal``, for exact factors): its Quantities convert Decimal and int
    magnitudes, not floats (:func:`to_si` reads them all, through its own arithmetic).

    Returns
    -------
    pint.UnitRegistry
    """
    from importlib import resources

    import pint

    root = resources.files("pint")
    text = (root / "default_en.txt").read_text(encoding="utf-8")
    constants = (root / "constants_en.txt").read_text(encoding="utf-8")
    constants = re.sub(r"(?<![A-Za-z_0-9])kg(?![A-Za-z_0-9])", "kilogram", constants)
    constants = _replace_once(constants, "= g_0 = g0 = g_n = gravity", "= g = g_0 = g0 = g_n = gravity")
    text = _replace_once(text, "@import constants_en.txt", constants)
    text = _replace_once(text, "\ngram = [mass] = g\n", "\ngram = [mass]\n")
    text = _replace_once(text, "\nradian = [] = rad\n", "\nradian = [angle] = rad\n")
    with localcontext(_CONTEXT):
        ureg = pint.UnitRegistry(None, cache_folder=None, non_int_type=Decimal)
        ureg.load_definitions(text.splitlines())
        ureg._build_cache()
    return ureg


def _replace_once(text, old, new):
    if text.count(old) != 1:  # pragma: no cover - a pint release that changed its definitions
        raise RuntimeError(f"errbudget.units: pint's definitions changed ({old!r} found {text.count(old)} times)")
    return text.replace(old, new)


# ----------------------------------------------------------------------------- strings
_NUMBER = re.compile(r"\s*([+-]?(?:(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|(?:inf(?:inity)?|nan)(?![A-Za-z_])))(.*)",
                     re.IGNORECASE | re.DOTALL)
_SQRT = re.compile(r"(?<![A-Za-z_0-9])sqrt\s*\(")
_SURD = re.compile(r"√\s*(?:\(|([A-Za-zµμ°_][A-Za-z0-9µμ°_]*))")
_RT = re.compile(r"(?<![A-Za-z_0-9])rt\s*-?\s*(?:\(|([A-Za-zµμ_][A-Za-z0-9µμ_]*))")


def _rewrite(unit):
    """A datasheet unit string in pint's syntax: ``sqrt(x)``, ``√x``, ``rtx`` -> ``(x)**0.5``, ``^`` -> ``**``."""
    for pattern in (_SURD, _RT):  # the surd and 'rt' become sqrt(...) first
        unit = pattern.sub(lambda m: "sqrt(" + m.group(1) + ")" if m.group(1) else "sqrt(", unit)
    while (m := _SQRT.search(unit)) is not None:
        depth, i = 1, m.end()
        while i < len(unit) and depth:
            depth += {"(": 1, ")": -1}.get(unit[i], 0)
            i += 1
        if depth:
            raise _UnitSyntax("unbalanced parentheses")
        unit = unit[: m.start()] + "(" + unit[m.end(): i - 1] + ")**0.5" + unit[i:]
    return unit.replace("^", "**")


class _UnitSyntax(Exception):
    pass


@functools.lru_cache(maxsize=512)
def _unit(unit):
    """(factor to coherent SI, pint dimensionality) of a unit string; raises _UnitSyntax or pint's errors."""
    ureg = unit_registry()
    import pint

    text = _rewrite(unit)
    with localcontext(_CONTEXT):
        return _parse(ureg, pint, text)


def _parse(ureg, pint, text):
    try:
        q = ureg.parse_expression(text) if text.strip() else ureg.Quantity(1)
    except pint.errors.UndefinedUnitError:
        raise
    except pint.errors.OffsetUnitCalculusError:
        raise _UnitSyntax("offset units (degC, degF, ...) are refused: only multiplicative units") from None
    except Exception as exc:  # pint's tokenizer and parser raise many types
        raise _UnitSyntax(f"{type(exc).__name__}: {exc}") from None
    if not isinstance(q, ureg.Quantity):  # a bare number ("2")
        q = ureg.Quantity(q)
    if not q._is_multiplicative:
        raise _UnitSyntax("offset units (degC, degF, ...) are refused: only multiplicative units")
    base = q.to_base_units()
    factor = base.magnitude
    if not isinstance(factor, Decimal):
        factor = Decimal(factor)
    if not factor.is_finite() or factor == 0:
        raise _UnitSyntax(f"its factor to SI is {factor}")
    return factor, base.dimensionality


@functools.cache
def _kind_dimensionalities():
    return {_unit(k.si)[1]: k for k in DIMENSIONS.values()}


def _mul(x, factor):
    """``x * factor`` (x a float or a decimal string, factor a Decimal), in 34 digits, rounded to 15 digits: a float."""
    with localcontext(_CONTEXT):
        try:
            return float(format(Decimal(x) * factor, ".15g"))
        except ArithmeticError:  # beyond the decimals' exponent range (1e999999): not finite, refused later
            return math.inf


def _div(x, factor):
    """``x / factor``, correctly rounded to a float."""
    with localcontext(_CONTEXT):
        try:
            return float(Decimal(x) / factor)
        except ArithmeticError:
            return math.inf


def _describe(dimensionality):
    kind = _kind_dimensionalities().get(dimensionality)
    if kind is not None:
        return kind.noun
    text = f"dimension {dimensionality}"
    if "[mass]" in str(dimensionality):
        text += ("; errbudget reads 'g' as standard gravity (9.80665 m/s^2), so a mass comes from 'gram' "
                 "spelled out or from a pint Quantity of another registry, where g is the gram: use g0 there")
    return text


def _unit_error(name, exc, unit, shown):
    import pint

    if isinstance(exc, pint.errors.UndefinedUnitError):
        names = exc.unit_names if isinstance(exc.unit_names, (list, tuple)) else [exc.unit_names]
        return InputError(name, f"unknown unit {', '.join(repr(str(n)) for n in names)} in {shown!r}")
    return InputError(name, f"cannot read the unit {unit!r} in {shown!r} ({exc})")


def _factor(unit, name, shown):
    try:
        return _unit(unit)
    except Exception as exc:
        raise _unit_error(name, exc, unit, shown) from None


# ----------------------------------------------------------------------------- to_si, to_unit
def _kind(kind):
    if isinstance(kind, Dimension):
        return kind
    if not isinstance(kind, str) or kind not in DIMENSIONS:
        raise InputError("kind", f"expected one of {', '.join(map(repr, DIMENSIONS))}, got {kind!r:.60}")
    return DIMENSIONS[kind]


def _expected(kind):
    return f"a quantity of dimension {kind.dimension} ({kind.si}, e.g. {kind.example!r})"


def _is_quantity(value):
    pint = sys.modules.get("pint")
    return pint is not None and isinstance(value, pint.facets.plain.PlainQuantity)


@dataclass(frozen=True)
class _Target:
    """What a conversion gives: ``kind``, in ``unit`` (factor ``out`` to SI; None: SI itself); plain numbers times
    ``plain`` (None: unchanged)."""

    kind: Dimension
    unit: str
    out: Decimal | None
    plain: Decimal | None


@functools.lru_cache(maxsize=128)
def _unit_of_kind(unit, kind, name):
    """The factor to SI of ``unit``, checked to be of ``kind``'s dimension (``name`` names the argument)."""
    factor, dims = _factor(unit, name, unit)
    if dims != _unit(kind.si)[1]:
        raise InputError(name, f"expected a unit of dimension {kind.dimension} ({kind.si}), got {unit!r} "
                         f"({_describe(dims)})")
    return factor


def _convert_to(number, factor, target):
    """``number`` (a float or a decimal string) in a unit of factor ``factor``, in the target unit, rounded."""
    if target.out is None:
        return _mul(number, factor)
    with localcontext(_CONTEXT):
        return _mul(number, factor / target.out)


def _check(v, raw, target, name, minimum, strictly_positive):
    """Finite, > 0, >= minimum: the checks every converted value passes (v float or ndarray, target units)."""
    shown = f"{raw!r:.80}"
    if not np.all(np.isfinite(v)):
        raise InputError(name, f"expected a finite value, got {shown}")
    there = f" ({v:.6g} {target.unit})" if np.ndim(v) == 0 and isinstance(raw, str) else ""
    if strictly_positive and np.any(v <= 0):
        raise InputError(name, f"expected a value > 0 {target.unit}, got {shown}{there}")
    if minimum is not None and np.any(v < minimum):
        raise InputError(name, f"expected a value >= {minimum:g} {target.unit}, got {shown}{there}")
    return v


def _plain(x, target):
    """A plain number: unchanged (only made float), or times the plain factor and rounded."""
    return float(x) if target.plain is None else _mul(float(x), target.plain)


def _scalar(value, target, name):
    """One value (not a list): a number, a string or a pint Quantity -> a float (or ndarray for an array Quantity)."""
    kind = target.kind
    if isinstance(value, (bool, np.bool_)):
        raise InputTypeError(name, f"expected a number ({target.unit}) or a string with a unit "
                             f"(e.g. {kind.example!r}), "
                        f"got bool {value!r}")
    if isinstance(value, (numbers.Real, np.integer, np.floating)):
        try:
            return _plain(value, target)
        except OverflowError:
            raise InputError(name, f"{value!r:.60} is too large for a float") from None
    if isinstance(value, str):
        return _from_string(value, target, name)
    if _is_quantity(value):
        return _from_quantity(value, target, name)
    raise InputTypeError(name, f"expected a number ({target.unit}) or a string with a unit "
                         f"(e.g. {kind.example!r}), got "
                    f"{type(value).__name__} {value!r:.60}")


def _from_string(text, target, name):
    kind = target.kind
    m = _NUMBER.fullmatch(text)
    if m is None:
        raise InputError(name, f"expected a number and a unit, e.g. {kind.example!r}, got {text!r:.80}")
    number, unit = m.group(1), m.group(2).strip()
    if not math.isfinite(float(number)):
        if unit:
            _check_dimension(unit, kind, name, text)
        raise InputError(name, f"expected a finite value, got {text!r:.80}")
    if not unit:  # a number in a string: a plain number
        return _plain(float(number), target)
    factor = _check_dimension(unit, kind, name, text)
    return _convert_to(number, factor, target)


def _check_dimension(unit, kind, name, shown):
    factor, dims = _factor(unit, name, shown)
    if dims != _unit(kind.si)[1]:
        raise InputError(name, f"expected {_expected(kind)}, got {shown!r:.80} ({_describe(dims)})")
    return factor


def _from_quantity(q, target, name):
    kind = target.kind
    shown = f"{q!r:.80}"
    if q._REGISTRY is unit_registry():
        unit = str(q.units)
    else:  # another registry: its unit names, one by one (its own formatting may be pretty-printed)
        unit = " * ".join(f"({n})**({float(e)!r})" for n, e in q.unit_items()) or ""
    factor, dims = _factor(unit, name, shown)
    if dims != _unit(kind.si)[1]:
        raise InputError(name, f"expected {_expected(kind)}, got {shown} ({_describe(dims)})")
    mag = q.magnitude
    if isinstance(mag, (bool, np.bool_)) or (isinstance(mag, np.ndarray) and mag.dtype.kind == "b"):
        raise InputTypeError(name, f"expected a real magnitude, got {shown}")
    try:
        a = np.asarray(mag, dtype=float)
    except (TypeError, ValueError):
        raise InputTypeError(name, f"expected a real magnitude, got {shown}") from None
    if a.ndim == 0:
        v = float(a)
        return _convert_to(v, factor, target) if math.isfinite(v) else v
    return np.array([_convert_to(x, factor, target) if math.isfinite(x) else x
                     for x in a.ravel().tolist()]).reshape(a.shape)


def _elements(value, target, name):
    """Nested lists / arrays -> a nested list of floats (elementwise)."""
    if isinstance(value, np.ndarray):
        if value.dtype.kind in "fiu":
            a = value.astype(float)
            if target.plain is None:
                return a
            return np.array([_plain(x, target) for x in a.ravel().tolist()]).reshape(a.shape)
        if value.dtype.kind == "b":
            raise InputTypeError(name, "expected numbers or strings with units, got an array of bool")
        return np.array([_scalar(x.item() if isinstance(x, np.generic) else x, target, f"{name}[{i}]")
                         for i, x in enumerate(value.ravel())], dtype=float).reshape(value.shape)
    if isinstance(value, (list, tuple)):
        return [_elements(x, target, f"{name}[{i}]") for i, x in enumerate(value)]
    v = _scalar(value, target, name)
    if np.ndim(v):
        raise InputError(name, "expected one value per element, got an array Quantity inside a list")
    return v


def _run(value, target, name, minimum, strictly_positive):
    strictly_positive = as_bool(strictly_positive, "strictly_positive")
    if minimum is not None:
        if isinstance(minimum, (bool, np.bool_)) or not isinstance(minimum, (numbers.Real, np.integer, np.floating)) \
                or not math.isfinite(minimum):
            raise InputTypeError("minimum", f"expected a finite number, got {minimum!r:.60}")
    if isinstance(value, (list, tuple, np.ndarray)):
        nested = _elements(value, target, name)
        try:
            v = np.array(nested, dtype=float)
        except ValueError:
            raise InputError(name, f"expected a rectangular list (every row the same length), got {value!r:.80}") \
                from None
    else:
        v = _scalar(value, target, name)
    return _check(v, value, target, name, minimum, strictly_positive)


def _unit_string(unit, name):
    if not isinstance(unit, str):
        raise InputTypeError(name, f"expected a unit string, got {type(unit).__name__} {unit!r:.60}")
    return unit.strip()


def _check_name(name):
    if not isinstance(name, str):
        raise InputTypeError("name", f"expected the parameter's name (a string), got {type(name).__name__} "
                             f"{name!r:.60}")


def to_si(value, kind, name, plain_unit=None, minimum=None, strictly_positive=False):
    """A quantity in SI: a number (SI), a string with a unit, a pint Quantity, or a list/array of these.

    Parameters
    ----------
    value : float, str, pint.Quantity, or (nested) list / ndarray of these
        A real number means SI (or ``plain_unit`` when given) and is returned unchanged; a string is a number and a
        unit (``'25 ug/sqrt(Hz)'``; a number alone in a string is a plain number); a Quantity of any pint registry
        is read through its unit names. A list or an array is converted element by element (result of the same
        shape); an array Quantity gives one value per element.
    kind : str or Dimension
        The kind of quantity, a key of :data:`DIMENSIONS` (``'noise_density'``); its dimension is checked.
    name : str
        The parameter's name, used in the error messages (``'noise_density'``, ``'[sensor] noise'``).
    plain_unit : str, optional
        The unit of plain numbers (e.g. ``'m/s^2/day'`` for a config key whose numbers have always meant that);
        default SI. A plain number in ``plain_unit`` is converted and rounded like a string (and imports pint,
        unless ``plain_unit`` is the kind's SI unit as written in :data:`DIMENSIONS`).
    minimum : float, optional
        Smallest value allowed, SI (``0`` refuses negative values).
    strictly_positive : bool
        Refuse zero and negative values (True or False, numpy's too).

    Returns
    -------
    float or ndarray of float
        SI (the unit ``DIMENSIONS[kind].si``); a converted value is rounded to 15 significant digits (see the
        module docstring), a plain SI number is returned as it is.

    Raises
    ------
    ValueError
        ``name: expected a quantity of dimension acceleration/sqrt(frequency) (m/s^2/sqrt(Hz), e.g. '25
        ug/sqrt(Hz)'), got '25 ug' (an acceleration)``; ``name: unknown unit 'furlongz' in '3 furlongz'``; a
        string without a number; an offset unit (degC); NaN or infinite; below ``minimum``; not > 0 with
        ``strictly_positive``; a ragged list.
    TypeError
        A bool, None, or anything that is not a number, a string or a Quantity; ``minimum`` not a finite number;
        ``strictly_positive`` not True or False.

    Examples
    --------
    >>> to_si("0.01 deg/h", "angular_rate", "bias")
    4.84813681109536e-08
    >>> to_si("25 ug", "noise_density", "noise")
    Traceback (most recent call last):
    ...
    errbudget.errors.InputError: noise: expected a quantity of dimension acceleration/sqrt(frequency) (m/s^2/sqrt(Hz), \
e.g. '25 ug/sqrt(Hz)'), got '25 ug' (an acceleration)
    """
    _check_name(name)
    kind = _kind(kind)
    plain = None
    if plain_unit is not None:
        plain_unit = _unit_string(plain_unit, "plain_unit")
        if plain_unit != kind.si:  # SI: plain numbers unchanged, and pint is not needed
            plain = _unit_of_kind(plain_unit, kind, "plain_unit")
    return _run(value, _Target(kind, kind.si, None, plain), name, minimum, strictly_positive)


def to_unit(value, kind, name, unit, minimum=None, strictly_positive=False):
    """A quantity in ``unit``: like :func:`to_si`, but the result (and a plain number) is in ``unit``.

    For a config key whose plain numbers have always meant a unit other than SI (``'m/s^2/day'``): a plain
    number is returned unchanged, a string or a Quantity is converted to ``unit`` (34-digit decimals, rounded to
    15 significant digits), so that ``'5.9e-7'`` and ``'5.9e-7 m/s^2/day'`` give the same float.

    Parameters
    ----------
    value : float, str, pint.Quantity, or (nested) list / ndarray of these
        As for :func:`to_si`; a plain number is in ``unit``.
    kind : str or Dimension
        The kind of quantity, a key of :data:`DIMENSIONS`.
    name : str
        The parameter's name, used in the error messages.
    unit : str
        The unit of the result, of ``kind``'s dimension.
    minimum : float, optional
        Smallest value allowed, in ``unit``.
    strictly_positive : bool
        Refuse zero and negative values (True or False, numpy's too).

    Returns
    -------
    float or ndarray of float
        In ``unit``.

    Examples
    --------
    >>> to_unit("864 ug/day", "drift_rate", "drift", "ug/day"), to_unit("1 ug/s", "drift_rate", "drift", "ug/day")
    (864.0, 86400.0)
    """
    _check_name(name)
    kind = _kind(kind)
    unit = _unit_string(unit, "unit")
    out = None if unit == kind.si else _unit_of_kind(unit, kind, "unit")
    return _run(value, _Target(kind, unit, out, None), name, minimum, strictly_positive)


# ----------------------------------------------------------------------------- from_si, convert, format
def _numbers(value, name):
    if isinstance(value, (bool, np.bool_)):
        raise InputTypeError(name, f"expected a number, got bool {value!r}")
    v, why = finite_real(value)  # the one number parser
    if why == "overflow":
        raise InputError(name, f"expected a finite number, got an integer of {integer_digits(value)} digits")
    if why == "nonfinite":
        raise InputError(name, f"expected a finite number, got {v!r}")
    if why is None:
        return v
    if isinstance(value, np.ndarray) and value.dtype.kind == "b":
        raise InputTypeError(name, "expected numbers, got an array of bool")
    if isinstance(value, (list, tuple, np.ndarray)):
        return as_array(value, name)
    raise InputTypeError(name, f"expected a number or an array of numbers, got {type(value).__name__} {value!r:.60}")


def _unit_arg(unit, name):
    if not isinstance(unit, str):
        raise InputTypeError(name, f"expected a unit string, got {type(unit).__name__} {unit!r:.60}")
    return _factor(unit, name, unit)


def kind_of_unit(unit):
    """The kind of quantity (a key of :data:`DIMENSIONS`) whose dimension ``unit`` has, or None.

    Parameters
    ----------
    unit : str
        A unit (``'m/s^2/day'``, ``'ug/sqrt(Hz)'``, ``''`` for a plain number).

    Returns
    -------
    str or None

    Examples
    --------
    >>> kind_of_unit("m/s^2/day"), kind_of_unit("deg/h"), kind_of_unit("m*s")
    ('drift_rate', 'angular_rate', None)
    """
    if not isinstance(unit, str):
        raise InputTypeError("unit", f"expected a str, got {type(unit).__name__}")
    try:
        dims = _unit(unit)[1]
    except Exception:
        return None
    kind = _kind_dimensionalities().get(dims)
    return None if kind is None else next(k for k, v in DIMENSIONS.items() if v is kind)


def from_si(value, unit):
    """An SI value expressed in ``unit``: the quotient by the unit's factor, or its 15-digit decimal if that reads back.

    Parameters
    ----------
    value : float or array_like
        SI (the coherent SI unit of ``unit``'s dimension).
    unit : str
        A unit string, as :func:`to_si` reads them (``'deg/sqrt(h)'``, ``'ug/rtHz'``).

    Returns
    -------
    float or ndarray of float
        The 15-digit decimal of the quotient ``x / factor`` when :func:`to_si` reads it back as ``x`` (so that
        9.80665e-6 m/s^2 is 1.0 ug, not 1.0000000000000002, and ``to_si('0.15 deg/sqrt(h)')`` is 0.15 deg/sqrt(h),
        not 0.14999999999999986), else the quotient itself, correctly rounded:
        ``to_si(f"{from_si(x, u)!r} {u}", ...)`` is ``x`` exactly when ``x`` has at most 15 significant digits.

    Raises
    ------
    ValueError
        Naming ``unit``: a unit errbudget cannot read, or of no kind of :data:`DIMENSIONS` (``'ab'``, an area
        squared); naming ``value``: a result beyond the float range (``from_si(4, '1e-400 ug')``).

    Examples
    --------
    >>> from_si(9.80665e-6, "ug")
    1.0
    """
    return _from_si(_numbers(value, "value"), unit, "value", "unit")


def _from_si(v, unit, vname, uname):
    """:func:`from_si` of checked numbers ``v``, naming ``vname`` and ``uname`` in its errors."""
    factor, dims = _unit_arg(unit, uname)
    if dims not in _kind_dimensionalities():  # 'ab' (an area to pint), 'gram': no quantity errbudget has
        raise InputError(uname, f"expected a unit of a quantity errbudget reads ({', '.join(DIMENSIONS)}), got "
                         f"{unit!r} ({_describe(dims)})")
    out = (np.array([_from_si1(x, factor) for x in v.ravel().tolist()]).reshape(v.shape) if np.ndim(v)
           else _from_si1(v, factor))
    return _finite_result(out, v, unit, vname)


def _finite_result(out, v, unit, vname):
    """``out`` (v in ``unit``), refused naming ``vname`` if a finite ``v`` became infinite (beyond 1.8e308)."""
    if not np.all(np.isfinite(out)):
        i = int(np.argmin(np.isfinite(np.ravel(out))))
        raise InputError(vname, f"{float(np.ravel(v)[i]):.6g} is beyond the float range (1.8e308) in {unit!r}")
    return out


def _from_si1(x, factor):
    q = _div(x, factor)
    short = float(f"{q:.15g}")  # 1 ug, 0.15 deg/sqrt(h): the short decimal when to_si reads it back to x
    return short if short != q and _mul(repr(short), factor) == _mul(x, Decimal(1)) else q


def convert(value, from_unit, to_unit):
    """A value from one unit to another of the same dimension, rounded to 15 significant digits like :func:`to_si`.

    Parameters
    ----------
    value : float or array_like
        In ``from_unit``.
    from_unit, to_unit : str
        Unit strings (``'ug/sqrt(Hz)'``, ``'m/s^2/sqrt(Hz)'``).

    Returns
    -------
    float or ndarray of float
        In ``to_unit``.

    Examples
    --------
    >>> convert(0.01, "deg/h", "urad/s")
    0.0484813681109536
    """
    v = _numbers(value, "value")
    f_from, d_from = _unit_arg(from_unit, "from_unit")
    f_to, d_to = _unit_arg(to_unit, "to_unit")
    if d_from != d_to:
        raise InputError("to_unit", f"expected a unit of the dimension of {from_unit!r} ({_describe(d_from)}), got "
                         f"{to_unit!r} ({_describe(d_to)})")
    with localcontext(_CONTEXT):
        ratio = f_from / f_to
    out = np.array([_mul(x, ratio) for x in v.ravel().tolist()]).reshape(v.shape) if np.ndim(v) else _mul(v, ratio)
    return _finite_result(out, v, to_unit, "value")


def format_quantity(value_si, unit, digits=3):
    """An SI value as a string in ``unit``: ``'0.0123 deg/sqrt(h)'``.

    Parameters
    ----------
    value_si : float
        SI.
    unit : str
        The unit to write it in (as written in the result).
    digits : int
        Significant digits (``'g'`` format; 17 round-trips every float, and a value that is a 15-digit decimal is
        written with those 15 digits at most).

    Returns
    -------
    str

    Examples
    --------
    >>> format_quantity(2.4516625e-4, "ug/sqrt(Hz)")
    '25 ug/sqrt(Hz)'
    """
    from ._validate import as_int

    digits = as_int(digits, "digits", minimum=1, maximum=17)
    v = _from_si(_numbers(value_si, "value_si"), unit, "value_si", "unit")
    if np.ndim(v):
        raise InputTypeError("value_si", f"expected a single number, got an array of shape {np.shape(v)}")
    if digits > 15 and float(f"{v:.15g}") == v:  # a 15-digit decimal: its digits, not the binary's noise after them
        digits = 15
    return f"{v:.{digits}g} {unit}" if unit else f"{v:.{digits}g}"


# ----------------------------------------------------------------------------- white noise
def _noise_args(x, dt, convention, xname):
    convention = as_choice(convention, "convention", NOISE_CONVENTIONS)
    x = _numbers(x, xname)
    dt = _numbers(dt, "dt")
    try:
        np.broadcast_shapes(np.shape(x), np.shape(dt))
    except ValueError:
        raise InputError("dt", f"expected a shape that broadcasts with {xname}'s {np.shape(x)}, got {np.shape(dt)}") \
            from None
    if np.any(x < 0):
        raise InputError(xname, f"expected a value >= 0, got {x!r:.60}")
    if np.any(dt <= 0):
        raise InputError("dt", f"expected a sample interval > 0 s, got {dt!r:.60}")
    return x, dt, convention


def white_sigma(density, dt, convention="ieee952"):
    """The per-sample standard deviation of white noise of a given density, sampled at interval ``dt``.

    Parameters
    ----------
    density : float or array_like
        The density, SI (m/s^2/sqrt(Hz), rad/s/sqrt(Hz), ...), >= 0.
    dt : float or array_like
        Sample interval, s, > 0 (broadcast with ``density``).
    convention : {'ieee952', 'asd_one_sided'}
        How to read ``density`` (module docstring): the IEEE 952 coefficient N (``sigma = N / sqrt(dt)``, the
        Allan deviation at tau is ``N / sqrt(tau)``) or the one-sided amplitude spectral density
        (``sigma = ASD / sqrt(2 dt)``, i.e. ``N = ASD / sqrt(2)``).

    Returns
    -------
    float or ndarray of float
        sigma, the unit of ``density`` times sqrt(Hz).

    Examples
    --------
    >>> white_sigma(1e-3, 0.01), white_sigma(1e-3, 0.01, "asd_one_sided")
    (0.01, 0.0070710678118654745)
    """
    density, dt, convention = _noise_args(density, dt, convention, "density")
    with np.errstate(over="ignore"):
        sigma = density / np.sqrt(dt)
    if convention == "asd_one_sided":
        sigma = sigma / _SQRT2
    _finite_noise(sigma, "density", "density / sqrt(dt)")
    return sigma if np.ndim(sigma) else float(sigma)


def _finite_noise(out, xname, what):
    if not np.all(np.isfinite(out)):
        raise InputError(xname, f"{what} is beyond the float range (1.8e308)")


def white_density(sigma, dt, convention="ieee952"):
    """The density of white noise whose samples at interval ``dt`` have standard deviation ``sigma``.

    The inverse of :func:`white_sigma`.

    Parameters
    ----------
    sigma : float or array_like
        Per-sample standard deviation, >= 0.
    dt : float or array_like
        Sample interval, s, > 0.
    convention : {'ieee952', 'asd_one_sided'}
        The reading of the density returned: ``N = sigma sqrt(dt)`` or ``ASD = sigma sqrt(2 dt)``.

    Returns
    -------
    float or ndarray of float
        The density, the unit of ``sigma`` per sqrt(Hz).
    """
    sigma, dt, convention = _noise_args(sigma, dt, convention, "sigma")
    with np.errstate(over="ignore"):
        density = sigma * np.sqrt(dt)
        if convention == "asd_one_sided":
            density = density * _SQRT2
    _finite_noise(density, "sigma", "sigma sqrt(dt)")
    return density if np.ndim(density) else float(density)
