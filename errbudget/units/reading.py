"""Datasheet strings and Quantities read into SI (:func:`to_si`, :func:`to_unit`), on the dimensions
of :data:`DIMENSIONS` and pint's registry (the conventions: :mod:`errbudget.units`)."""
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

from ..errors import InputError, InputTypeError
from .._validate import as_array, as_bool, as_choice, finite_real, integer_digits

__all__ = ["Dimension", "DIMENSIONS", "NOISE_CONVENTIONS", "to_si", "to_unit", "unit_registry", "DECIMAL_CONTEXT", "SQRT2", "describe_dimensionality", "divide_by", "multiply_by", "unit_factor", "kind_dimensionalities", "parse_unit"]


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
    ("temperature", "K", "temperature", "a temperature", "an atom cloud's temperature (atom heads)", "2 uK",
     ("K", "mK", "uK", "µK", "nK")),
)

#: names of the white-noise conventions (see the module docstring)
NOISE_CONVENTIONS = ("ieee952", "asd_one_sided")

SQRT2 = math.sqrt(2.0)
#: the decimal arithmetic of unit factors (pint's definitions give pi to 50 digits)
DECIMAL_CONTEXT = Context(prec=34, rounding=ROUND_HALF_EVEN)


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
    with localcontext(DECIMAL_CONTEXT):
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
def parse_unit(unit):
    """(factor to coherent SI, pint dimensionality) of a unit string; raises _UnitSyntax or pint's errors."""
    ureg = unit_registry()
    import pint

    text = _rewrite(unit)
    with localcontext(DECIMAL_CONTEXT):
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
def kind_dimensionalities():
    return {parse_unit(k.si)[1]: k for k in DIMENSIONS.values()}


def multiply_by(x, factor):
    """``x * factor`` in 34 digits, rounded to 15 digits: a float.

    Parameters
    ----------
    x : float or str
        A float or a decimal string.
    factor : decimal.Decimal
        A unit's factor to SI.

    Returns
    -------
    float
        inf beyond the decimals' exponent range.
    """
    with localcontext(DECIMAL_CONTEXT):
        try:
            return float(format(Decimal(x) * factor, ".15g"))
        except ArithmeticError:  # beyond the decimals' exponent range (1e999999): not finite, refused later
            return math.inf


def divide_by(x, factor):
    """``x / factor``, correctly rounded to a float.

    Parameters
    ----------
    x : float or str
    factor : decimal.Decimal

    Returns
    -------
    float
        inf beyond the decimals' exponent range.
    """
    with localcontext(DECIMAL_CONTEXT):
        try:
            return float(Decimal(x) / factor)
        except ArithmeticError:
            return math.inf


def describe_dimensionality(dimensionality):
    """Words for a dimensionality in a message: its kind's noun, or the dimension (with the gram's note).

    Parameters
    ----------
    dimensionality : pint.util.UnitsContainer

    Returns
    -------
    str
    """
    kind = kind_dimensionalities().get(dimensionality)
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


def unit_factor(unit, name, shown):
    """:func:`parse_unit` of ``unit``, its failure as an error naming ``name``.

    Parameters
    ----------
    unit : str
    name : str
        The parameter the unit belongs to.
    shown : str
        The text shown in the message.

    Returns
    -------
    tuple
        :func:`parse_unit`'s (factor, dimensionality).

    Raises
    ------
    ValueError
        Naming ``name``.
    """
    try:
        return parse_unit(unit)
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
    factor, dims = unit_factor(unit, name, unit)
    if dims != parse_unit(kind.si)[1]:
        raise InputError(name, f"expected a unit of dimension {kind.dimension} ({kind.si}), got {unit!r} "
                         f"({describe_dimensionality(dims)})")
    return factor


def _convert_to(number, factor, target):
    """``number`` (a float or a decimal string) in a unit of factor ``factor``, in the target unit, rounded."""
    if target.out is None:
        return multiply_by(number, factor)
    with localcontext(DECIMAL_CONTEXT):
        return multiply_by(number, factor / target.out)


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
    return float(x) if target.plain is None else multiply_by(float(x), target.plain)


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
    factor, dims = unit_factor(unit, name, shown)
    if dims != parse_unit(kind.si)[1]:
        raise InputError(name, f"expected {_expected(kind)}, got {shown!r:.80} ({describe_dimensionality(dims)})")
    return factor


def _from_quantity(q, target, name):
    kind = target.kind
    shown = f"{q!r:.80}"
    if q._REGISTRY is unit_registry():
        unit = str(q.units)
    else:  # another registry: its unit names, one by one (its own formatting may be pretty-printed)
        unit = " * ".join(f"({n})**({float(e)!r})" for n, e in q.unit_items()) or ""
    factor, dims = unit_factor(unit, name, shown)
    if dims != parse_unit(kind.si)[1]:
        raise InputError(name, f"expected {_expected(kind)}, got {shown} ({describe_dimensionality(dims)})")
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
