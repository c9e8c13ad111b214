"""errbudget.units: datasheet strings to SI, exactly; the white-noise conventions; pint imported lazily.

Tolerances
----------
- A value read with a unit is the 15-significant-digit decimal of the converted value
  (``float(f"{x:.15g}")``). So an SI value with at most 15 significant digits comes back
  *exactly* (bit for bit) from any unit: ``from_si`` divides by the unit's factor (error
  <= 1 ulp ~ 1.1e-16 relative, plus pint's factor, itself within ~2 ulp), ``to_si``
  multiplies back (a few ulp in all, < 1e-15 relative) and the rounding snaps to the
  nearest 15-digit decimal, which is the original as long as the error stays below half
  a unit in the 15th digit (>= 5e-16 relative). For an arbitrary float (17 digits) the
  round trip is within the rounding itself: <= 5e-15 relative (half a unit in the 15th
  digit of a mantissa >= 1), plus those few ulp (we allow 5e-15 + 1e-15).
- Exact values involving pi are compared with the 15-digit rounding of the value computed
  in 40-digit decimal arithmetic (exact equality), and with the true value to 5e-15.
"""
from __future__ import annotations

import math
import subprocess
import sys
import zlib
from decimal import Decimal, localcontext

import numpy as np
import pytest

from errbudget import units
from errbudget.units import (DIMENSIONS, NOISE_CONVENTIONS, convert, format_quantity, from_si, to_si, white_density,
                             to_unit, white_sigma)

PI = Decimal("3.1415926535897932384626433832795028841971693993751")
G0 = Decimal("9.80665")


def r15(d):
    """The 15-significant-digit decimal of an exact Decimal, as a float."""
    return float(format(d, ".15g"))


def exact(expr):
    """Evaluate an arithmetic expression in 40-digit decimals (PI, G0, D are names)."""
    with localcontext() as ctx:
        ctx.prec = 40
        return eval(expr, {"PI": PI, "G0": G0, "D": Decimal, "sqrt": lambda x: Decimal(x).sqrt()})


# ----------------------------------------------------------------------------- lazy pint
def test_pint_is_imported_only_for_strings_and_quantities():
    code = (
        "import errbudget, sys\n"
        "assert 'pint' not in sys.modules, 'import errbudget'\n"
        "import errbudget.units as u\n"
        "assert 'pint' not in sys.modules, 'import errbudget.units'\n"
        "u.to_si(1.5, 'acceleration', 'a'); u.to_si([1.0, 2.0], 'length', 'l')\n"
        "u.to_si(2.0, 'drift_rate', 'd', plain_unit='m/s^3'); u.white_sigma(1e-3, 0.01)\n"
        "assert 'pint' not in sys.modules, 'plain numbers'\n"
        "assert u.to_si('0.15 mg', 'acceleration', 'a') == 1.4709975e-3\n"
        "assert 'pint' in sys.modules\n"
        "assert u.unit_registry() is u.unit_registry()\n"
        "print('ok')\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr


# ----------------------------------------------------------------------------- known values
KNOWN = [  # (string, kind, exact value in SI as a 40-digit expression)
    ("1 ug", "acceleration", "G0 * D('1e-6')"),
    ("1 mg", "acceleration", "G0 * D('1e-3')"),
    ("1 ng", "acceleration", "G0 * D('1e-9')"),
    ("1 g", "acceleration", "G0"),
    ("1 kg", "acceleration", "G0 * 1000"),  # kilo-g, loudly: never the kilogram
    ("0.15 mg", "acceleration", "D('0.15') * G0 / 1000"),
    ("25 ug/sqrt(Hz)", "noise_density", "25 * G0 * D('1e-6')"),
    ("25 ug/√Hz", "noise_density", "25 * G0 * D('1e-6')"),
    ("25 ug/rtHz", "noise_density", "25 * G0 * D('1e-6')"),
    ("25 ug/Hz^0.5", "noise_density", "25 * G0 * D('1e-6')"),
    ("25 ug/Hz**0.5", "noise_density", "25 * G0 * D('1e-6')"),
    ("1 um/s^2/sqrt(Hz)", "noise_density", "D('1e-6')"),
    ("1 (m/s)/sqrt(h)", "noise_density", "D(1) / 60"),
    ("1 m/s^2/sqrt(s)", "accel_random_walk", "D(1)"),
    ("1 m/s^2/day", "drift_rate", "D(1) / 86400"),
    ("5.9e-7 m/s^2/day", "drift_rate", "D('5.9e-7') / 86400"),
    ("1 ug/day", "drift_rate", "G0 * D('1e-6') / 86400"),
    ("1 mg/h", "drift_rate", "G0 * D('1e-3') / 3600"),
    ("3 mm/s", "velocity", "D('3e-3')"),
    ("30 um", "length", "D('30e-6')"),
    ("10 urad", "angle", "D('1e-5')"),
    ("1 arcsec", "angle", "PI / 648000"),
    ("1 mdeg", "angle", "PI / 180000"),
    ("1 h", "time", "D(3600)"),
    ("1 d", "time", "D(86400)"),
    ("1 day", "time", "D(86400)"),
    ("1 kHz", "frequency", "D(1000)"),
    ("1 ppm", "dimensionless", "D('1e-6')"),
    ("100 ppm", "dimensionless", "D('1e-4')"),
    ("50 %", "dimensionless", "D('0.5')"),
    ("1 deg/h", "angular_rate", "PI / 180 / 3600"),
    ("0.01 deg/h", "angular_rate", "PI / 180 / 3600 / 100"),
    ("1 rpm", "angular_rate", "2 * PI / 60"),
    ("1 deg/sqrt(h)", "angle_random_walk", "PI / 180 / 60"),
    ("1 deg/h/sqrt(Hz)", "angle_random_walk", "PI / 180 / 3600"),
    ("1 deg/h/sqrt(h)", "rate_random_walk", "PI / 180 / 3600 / 60"),
    ("1 deg/h^2", "rate_ramp", "PI / 180 / 3600 / 3600"),
    ("1 rad/s/day", "rate_ramp", "D(1) / 86400"),
]


@pytest.mark.parametrize("text, kind, expr", KNOWN)
def test_known_values(text, kind, expr):
    true = exact(expr)
    got = to_si(text, kind, "x")
    assert got == r15(true)  # bit for bit: the 15-digit decimal of the exact value
    assert abs(Decimal(got) - true) <= Decimal("5e-15") * abs(true)


def test_the_spec_examples():
    assert to_si("1 ug", "acceleration", "a") == 9.80665e-6
    assert to_si("1 deg/h", "angular_rate", "w") == pytest.approx(math.pi / 180 / 3600, rel=5e-15, abs=0)
    assert to_si("1 deg/sqrt(h)", "angle_random_walk", "arw") == pytest.approx(math.pi / 180 / 60, rel=5e-15, abs=0)
    assert to_si("1 m/s^2/day", "drift_rate", "d") == pytest.approx(1 / 86400, rel=5e-15, abs=0)
    assert to_si("1 ppm", "dimensionless", "s") == 1e-6


@pytest.mark.parametrize("text, kind, decimal", [
    ("25 ug/sqrt(Hz)", "noise_density", "2.4516625e-4"),
    ("0.15 mg", "acceleration", "1.4709975e-3"),
    ("7 ng/rtHz", "noise_density", "6.864655e-8"),
    ("12.5 ug", "acceleration", "1.2258312500e-4"),
    ("3 mm/s", "velocity", "3e-3"),
    ("30 um", "length", "3e-5"),
    ("10 urad", "angle", "1e-5"),
    ("100 ppm", "dimensionless", "1e-4"),
    ("864 ug/day", "drift_rate", "9.80665e-8"),
])
def test_datasheet_units_and_si_decimal_give_the_same_float(text, kind, decimal):
    a, b, c = to_si(text, kind, "x"), to_si(decimal, kind, "x"), to_si(float(decimal), kind, "x")
    assert a.hex() == b.hex() == c.hex() == float(decimal).hex()


@pytest.mark.parametrize("number", ["1.08769728405384623699224614590", "2.76785248041031634656075491053"])
def test_decimal_arithmetic_rounds_next_to_a_tie_on_the_right_side(number):
    """These values in ug/day are 1e-24 above a 15-digit tie in m/s^3 (1.234567890123455e-10 and
    3.141592653589795e-10): the exact product rounds up; a float chain (float(number) * float(factor),
    each correctly rounded) lands below the tie and rounds down."""
    true = exact(f"D('{number}') * G0 * D('1e-6') / 86400")
    got = to_si(f"{number} ug/day", "drift_rate", "d")
    assert got == r15(true)
    factor = float(exact("G0 * D('1e-6') / 86400"))
    assert float(f"{float(number) * factor:.15g}") != got  # what the decimals are for


def test_plain_numbers_are_si_unchanged_and_plain_unit_reads_like_a_string():
    x = 0.1 + 0.2  # 0.30000000000000004: 17 digits, not rounded
    assert to_si(x, "acceleration", "a") == x and to_si(str(x), "acceleration", "a") == x
    assert type(to_si(3, "time", "t")) is float
    drift = to_si(5.9e-7, "drift_rate", "drift", plain_unit="m/s^2/day")
    assert drift == to_si("5.9e-7 m/s^2/day", "drift_rate", "drift") == to_si("5.9e-7", "drift_rate", "d",
                                                                               plain_unit="m/s^2/day")
    assert drift == pytest.approx(5.9e-7 / 86400, rel=5e-15, abs=0)
    assert to_si("1 ug/day", "drift_rate", "d", plain_unit="m/s^2/day") == to_si("1 ug/day", "drift_rate", "d")
    assert to_si(x, "acceleration", "a", plain_unit="m/s^2") == x  # the SI unit: unchanged


def test_to_unit_reads_in_a_plain_unit():
    x = 0.1 + 0.2
    assert to_unit(x, "drift_rate", "drift", "m/s^2/day") == x  # plain numbers: in the unit, unchanged
    assert to_unit("5.9e-7 m/s^2/day", "drift_rate", "drift", "m/s^2/day") == 5.9e-7
    assert to_unit("1 ug/day", "drift_rate", "drift", "m/s^2/day") == 9.80665e-6
    assert to_unit("1 m/s^3", "drift_rate", "drift", "m/s^2/day") == 86400.0
    assert to_unit(["1 deg/h", 2.0], "angular_rate", "w", "deg/s").tolist() == [float(f"{1 / 3600:.15g}"), 2.0]
    assert to_unit("3 mm/s", "velocity", "v", "m/s") == to_si("3 mm/s", "velocity", "v")
    with pytest.raises(ValueError, match=r"^drift: expected a value >= 0 m/s\^2/day, got '-1 ug/day' \(-9.80665e-06 "
                                         r"m/s\^2/day\)"):
        to_unit("-1 ug/day", "drift_rate", "drift", "m/s^2/day", minimum=0.0)
    with pytest.raises(ValueError, match=r"^unit: expected a unit of dimension acceleration/time \(m/s\^3\), got "
                                         r"'mg' \(an acceleration\)"):
        to_unit(1.0, "drift_rate", "drift", "mg")
    with pytest.raises(ValueError, match=r"^drift: expected a quantity of dimension acceleration/time"):
        to_unit("1 mg", "drift_rate", "drift", "ug/day")


# ----------------------------------------------------------------------------- round trips
def _decimals(rng, n):
    """SI values with at most 15 significant digits, over 30 decades."""
    mant = rng.integers(10**14, 10**15, size=n)
    exps = rng.integers(-25, 5, size=n)
    return [float(f"{m}e{e}") for m, e in zip(mant, exps)] + [1.0, 2.4516625e-4, 3e-9, 0.5, 123456.789012345]


CASES = [(k.name, u) for k in DIMENSIONS.values() for u in k.units]


def test_every_kind_lists_units():
    assert len(DIMENSIONS) == 15 and all(len(k.units) >= 4 for k in DIMENSIONS.values())
    assert [k.name for k in DIMENSIONS.values()] == list(DIMENSIONS)
    for k in DIMENSIONS.values():  # the example reads as its kind, and the SI unit is 1
        assert to_si(k.example, k.name, "x") > 0
        assert from_si(1.0, k.si) == 1.0


@pytest.mark.parametrize("kind, unit", CASES)
def test_round_trip_exact_for_15_digit_values(kind, unit):
    rng = np.random.default_rng(zlib.crc32(f"{kind} {unit}".encode()))  # fixed, and different for each case
    for x in _decimals(rng, 12):
        v = from_si(x, unit)
        for text in (f"{v!r} {unit}", format_quantity(x, unit, digits=17)):
            assert to_si(text, kind, "x") == x, (text, x)
        assert to_si(-x, kind, "x") == -x  # plain numbers: unchanged, sign and all


@pytest.mark.parametrize("kind, unit", CASES)
def test_round_trip_of_arbitrary_floats_within_the_rounding(kind, unit):
    rng = np.random.default_rng(7)
    xs = 10.0 ** rng.uniform(-25, 5, size=20)
    back = to_si([f"{from_si(x, unit)!r} {unit}" for x in xs], kind, "x")
    assert np.all(np.abs(back - xs) <= 6e-15 * xs)  # 5e-15 (the 15-digit rounding) + 1e-15 (a few ulp)


def test_from_si_gives_the_short_decimal_when_it_reads_back():
    assert from_si(9.80665e-6, "ug") == 1.0  # pint's factor alone gives 1.0000000000000002
    assert from_si(2.4516625e-4, "ug/sqrt(Hz)") == 25.0
    assert from_si(to_si("0.15 deg/sqrt(h)", "angle_random_walk", "a"), "deg/sqrt(h)") == 0.15
    assert from_si([3600.0, 7200.0], "h").tolist() == [1.0, 2.0]
    assert format_quantity(to_si("0.0123 deg/sqrt(h)", "angle_random_walk", "a"), "deg/sqrt(h)") \
        == "0.0123 deg/sqrt(h)"
    assert format_quantity(2.4516625e-4, "ug/sqrt(Hz)", digits=5) == "25 ug/sqrt(Hz)"
    assert format_quantity(0.5, "") == "0.5" and format_quantity(5e-3, "%") == "0.5 %"


def test_convert():
    assert convert(25, "ug/sqrt(Hz)", "m/s^2/sqrt(Hz)") == 2.4516625e-4
    assert convert(1.0, "deg/h", "deg/s") == float(f"{1 / 3600:.15g}")
    assert convert(0.01, "deg/h", "urad/s") == 0.0484813681109536
    assert convert([1.0, 2.0], "ug", "mg").tolist() == [1e-3, 2e-3]
    assert convert(7.0, "m", "m") == 7.0
    with pytest.raises(ValueError, match=r"^to_unit: expected a unit of the dimension of 'mg' \(an acceleration\), "
                                         r"got 'deg/h' \(an angular rate\)"):
        convert(1.0, "mg", "deg/h")
    with pytest.raises(ValueError, match=r"^from_unit: unknown unit 'furlongz'"):
        convert(1.0, "furlongz", "m")
    with pytest.raises(TypeError, match="^value: "):
        convert(True, "m", "mm")


# ----------------------------------------------------------------------------- arrays and Quantities
def test_lists_and_arrays_elementwise():
    got = to_si([["0.15 mg", 1e-3], ["1 ug", "2 g"]], "acceleration", "bias")
    assert got.shape == (2, 2) and got.tolist() == [[1.4709975e-3, 1e-3], [9.80665e-6, 19.6133]]
    a = np.array([0.1 + 0.2, 1.0])
    out = to_si(a, "acceleration", "a")
    assert out.dtype == float and out.tolist() == a.tolist() and out is not a
    assert to_si(np.array([1, 2]), "time", "t").dtype == float
    obj = np.array(["1 h", 60.0], dtype=object)
    assert to_si(obj, "time", "t").tolist() == [3600.0, 60.0]
    assert to_si(np.array(["1 h", "1 d"]), "time", "t").tolist() == [3600.0, 86400.0]
    assert to_si([1.0, 2.0], "drift_rate", "d", plain_unit="m/s^2/day").tolist() == \
        [to_si("1 m/s^2/day", "drift_rate", "d"), to_si("2 m/s^2/day", "drift_rate", "d")]
    assert to_si(np.array([1.0]), "drift_rate", "d", plain_unit="m/s^2/day")[0] == to_si("1 m/s^2/day", "drift_rate",
                                                                                        "d")
    assert to_si([], "time", "t").shape == (0,)
    with pytest.raises(ValueError, match=r"^bias\[1\]: unknown unit 'furlongz'"):
        to_si(["1 mg", "1 furlongz"], "acceleration", "bias")
    with pytest.raises(TypeError, match=r"^bias\[0\]: expected a number .* got bool True"):
        to_si([True, 1.0], "acceleration", "bias")
    with pytest.raises(ValueError, match=r"^bias: expected a rectangular list"):
        to_si([[1.0, 2.0], [3.0]], "acceleration", "bias")
    with pytest.raises(ValueError, match=r"^bias: expected a value >= 0 m/s\^2"):
        to_si(["1 mg", "-1 mg"], "acceleration", "bias", minimum=0)
    with pytest.raises(ValueError, match=r"^bias: expected a finite value"):
        to_si(np.array([1.0, np.nan]), "acceleration", "bias")


def test_pint_quantities_of_any_registry():
    ureg = units.unit_registry()
    q = ureg.Quantity(25, "ug/Hz**0.5")
    assert to_si(q, "noise_density", "n") == 2.4516625e-4
    assert to_si(ureg.Quantity(np.array([1.0, 2.0]), "deg/h"), "angular_rate", "w").tolist() == \
        [to_si("1 deg/h", "angular_rate", "w"), to_si("2 deg/h", "angular_rate", "w")]

    import pint

    other = pint.UnitRegistry()  # here g is the gram
    assert to_si(other.Quantity(25e-6, "g0/Hz**0.5"), "noise_density", "n") == 2.4516625e-4
    assert to_si(other.Quantity(0.01, "degree/hour"), "angular_rate", "w") == to_si("0.01 deg/h", "angular_rate", "w")
    with pytest.raises(ValueError, match=r"^n: expected a quantity of dimension acceleration/sqrt\(frequency\).*"
                                         r"microgram.*\[mass\].*standard gravity"):
        to_si(other.Quantity(25, "ug/Hz**0.5"), "noise_density", "n")
    with pytest.raises(ValueError, match=r"^w: expected a quantity of dimension angle/time .*\(a frequency\)"):
        to_si(other.Quantity(10, "Hz"), "angular_rate", "w")  # pint's dimensionless radian: refused here
    with pytest.raises(TypeError, match="^w: "):
        to_si(ureg.Unit("deg/h"), "angular_rate", "w")


# ----------------------------------------------------------------------------- errors
def test_wrong_dimension_message():
    with pytest.raises(ValueError) as err:
        to_si("25 ug", "noise_density", "noise_density")
    assert str(err.value) == ("noise_density: expected a quantity of dimension acceleration/sqrt(frequency) "
                              "(m/s^2/sqrt(Hz), e.g. '25 ug/sqrt(Hz)'), got '25 ug' (an acceleration)")


def test_unknown_unit_message():
    with pytest.raises(ValueError) as err:
        to_si("3 furlongz", "noise_density", "noise_density")
    assert str(err.value) == "noise_density: unknown unit 'furlongz' in '3 furlongz'"


@pytest.mark.parametrize("value, kind, kw, exc, match", [
    ("-25 ug/sqrt(Hz)", "noise_density", {"minimum": 0}, ValueError,
     r"^noise_density: expected a value >= 0 m/s\^2/sqrt\(Hz\), got '-25 ug/sqrt\(Hz\)' \(-0.000245166 m/s"),
    (-1e-3, "noise_density", {"minimum": 0}, ValueError, r"^noise_density: expected a value >= 0 m/s\^2/sqrt\(Hz\)"),
    ("0 Hz", "frequency", {"strictly_positive": True}, ValueError, r"^noise_density: expected a value > 0 Hz"),
    (0.0, "time", {"strictly_positive": True}, ValueError, r"^noise_density: expected a value > 0 s, got 0.0"),
    ("nan ug/sqrt(Hz)", "noise_density", {}, ValueError, r"^noise_density: expected a finite value"),
    ("inf ug/sqrt(Hz)", "noise_density", {}, ValueError, r"^noise_density: expected a finite value"),
    (float("inf"), "noise_density", {}, ValueError, r"^noise_density: expected a finite value"),
    ("1e400 m", "length", {}, ValueError, r"^noise_density: expected a finite value, got '1e400 m'"),
    ("1e999999999 m", "length", {}, ValueError, r"^noise_density: expected a finite value"),
    (10**400, "length", {}, ValueError, r"^noise_density: 1000.* is too large for a float"),
    ("nan", "noise_density", {}, ValueError, r"^noise_density: expected a finite value"),
    (True, "noise_density", {}, TypeError, r"^noise_density: expected a number \(m/s\^2/sqrt\(Hz\)\) or a string "
                                           r"with a unit \(e.g. '25 ug/sqrt\(Hz\)'\), got bool True"),
    (np.bool_(False), "noise_density", {}, TypeError, r"^noise_density: .* got bool"),
    (None, "noise_density", {}, TypeError, r"^noise_density: .* got NoneType None"),
    (1 + 2j, "noise_density", {}, TypeError, r"^noise_density: .* got complex"),
    ("", "noise_density", {}, ValueError,
     r"^noise_density: expected a number and a unit, e.g. '25 ug/sqrt\(Hz\)', got ''"),
    ("mg", "acceleration", {}, ValueError, r"^noise_density: expected a number and a unit, e.g. '0.15 mg', got 'mg'"),
    ("1 degC", "acceleration", {}, ValueError, r"^noise_density: cannot read the unit 'degC' .*offset units"),
    ("1 sqrt(Hz", "noise_density", {}, ValueError, r"^noise_density: cannot read the unit .*unbalanced"),
    ("10 Hz", "angular_rate", {}, ValueError, r"^noise_density: expected a quantity of dimension angle/time "
                                              r"\(rad/s, e.g. '0.01 deg/h'\), got '10 Hz' \(a frequency\)"),
    ("1 deg/h", "frequency", {}, ValueError, r"\(an angular rate\)$"),
    ("100 ppm", "angle", {}, ValueError, r"got '100 ppm' \(a pure number\)$"),
    ("1 rad", "dimensionless", {}, ValueError, r"got '1 rad' \(an angle\)$"),
    ("1 gram", "acceleration", {}, ValueError, r"\(dimension \[mass\]; errbudget reads 'g' as standard gravity"),
    ("1 m/s", "angle_random_walk", {}, ValueError,
     r"^noise_density: expected a quantity of dimension angle/sqrt\(time\) \(rad/sqrt\(s\), e.g. '0.15 deg/sqrt\(h\)'\)"
     r", got '1 m/s' \(a velocity\)"),
])
def test_errors_name_the_key_and_the_dimension(value, kind, kw, exc, match):
    with pytest.raises(exc, match=match):
        to_si(value, kind, "noise_density", **kw)


def test_bad_arguments():
    with pytest.raises(ValueError, match=r"^kind: expected one of 'acceleration', 'noise_density'"):
        to_si(1.0, "accel", "a")
    with pytest.raises(ValueError, match=r"^plain_unit: expected a unit of dimension acceleration/time \(m/s\^3\), "
                                         r"got 'm/s\^2' \(an acceleration\)"):
        to_si(1.0, "drift_rate", "d", plain_unit="m/s^2")
    with pytest.raises(TypeError, match="^plain_unit: "):
        to_si(1.0, "drift_rate", "d", plain_unit=3)
    with pytest.raises(TypeError, match="^minimum: "):
        to_si(1.0, "time", "t", minimum="0")
    with pytest.raises(TypeError, match="^unit: "):
        from_si(1.0, None)
    with pytest.raises(ValueError, match="^value: expected a finite number"):
        from_si(float("nan"), "m")
    with pytest.raises(ValueError, match="^digits: "):
        format_quantity(1.0, "m", digits=0)


def test_minimum_and_positive_pass_valid_values():
    assert to_si(0.0, "noise_density", "n", minimum=0) == 0.0
    assert to_si("2 h", "time", "t", minimum=3600, strictly_positive=True) == 7200.0
    with pytest.raises(ValueError, match=r"^t: expected a value >= 3600 s, got '0.5 h' \(1800 s\)"):
        to_si("0.5 h", "time", "t", minimum=3600)


# ----------------------------------------------------------------------------- white noise
def test_white_noise_conventions_differ_by_sqrt2():
    rng = np.random.default_rng(1)
    N = 10.0 ** rng.uniform(-12, 0, size=10_000)
    dt = 10.0 ** rng.uniform(-4, 1, size=10_000)
    ieee = white_sigma(N, dt)
    asd = white_sigma(N, dt, "asd_one_sided")
    assert np.array_equal(ieee, N / np.sqrt(dt))  # per-sample sigma = N / sqrt(dt)
    assert np.all(np.abs(asd * math.sqrt(2.0) - ieee) <= np.spacing(ieee))  # to 1 ulp
    # (N/sqrt(dt))/sqrt(2) and N/sqrt(2 dt): three roundings against two (and sqrt(2)'s own): <= 3 ulp
    assert np.all(np.abs(asd - N / np.sqrt(2 * dt)) <= 3 * np.spacing(asd))
    for conv in NOISE_CONVENTIONS:  # the inverse, to 2 ulp (two roundings each way)
        assert np.all(np.abs(white_density(white_sigma(N, dt, conv), dt, conv) - N) <= 2 * np.spacing(N))
    assert white_sigma(1e-3, 0.01) == 0.01 and type(white_sigma(1e-3, 0.01)) is float
    assert white_density(0.01, 0.01, "asd_one_sided") == pytest.approx(1e-3 * math.sqrt(2), rel=1e-15)
    assert white_sigma(0.0, 1.0) == 0.0


def test_white_noise_errors():
    with pytest.raises(ValueError, match=r"^convention: expected one of 'ieee952', 'asd_one_sided', "
                                         r"got 'two_sided'"):
        white_sigma(1.0, 1.0, "two_sided")
    with pytest.raises(ValueError, match="^convention: "):
        white_density(1.0, 1.0, None)
    with pytest.raises(ValueError, match="^dt: expected a sample interval > 0 s"):
        white_sigma(1.0, 0.0)
    with pytest.raises(ValueError, match="^density: expected a value >= 0"):
        white_sigma(-1.0, 1.0)
    with pytest.raises(ValueError, match="^sigma: expected a value >= 0"):
        white_density([1.0, -1.0], 1.0)
    with pytest.raises(TypeError, match="^density: "):
        white_sigma(True, 1.0)


# Simulated check. 2**18 white samples at dt = 0.01 s, overlapping Allan deviation at
# tau = 1 s (m = 100). For white FM (alpha = 0) the equivalent degrees of freedom are
# edf ~ 3930 (Greenhall & Riley; allantools.edf_greenhall, and edf_simple agrees to
# 1e-4), so the estimate s of sigma_A has relative standard deviation
# sigma_rel = 1/sqrt(2 edf) ~ 0.0113 (s^2 edf / sigma_A^2 ~ chi2(edf)). We accept
# |s / expected - 1| <= k sigma_rel with k = 5 (5.6%): a correct implementation fails
# with probability < 1e-6, and a convention error (a factor sqrt(2), 29% or 41%)
# cannot pass. The seed is fixed anyway.
# The periodogram check: for white Gaussian samples, the periodogram bins 0 < j < n/2
# are independent exponentials of mean S1 (one-sided PSD), so their mean over
# K = n/2 - 1 bins has relative standard deviation 1/sqrt(K) ~ 0.00276; k = 5 again.
N_SAMPLES, DT, TAU, K_SIGMA = 2**18, 0.01, 1.0, 5.0


def _adev_and_tolerance(x):
    allantools = pytest.importorskip("allantools")
    taus, adev, _, _ = allantools.oadev(x, rate=1 / DT, data_type="freq", taus=[TAU])
    assert taus[0] == pytest.approx(TAU)
    m = int(round(TAU / DT))
    edf = allantools.edf_greenhall(alpha=0, d=2, m=m, N=len(x) + 1, overlapping=True, modified=False)
    assert 3800 < edf < 4000
    return float(adev[0]), K_SIGMA / math.sqrt(2 * edf)


def _mean_one_sided_psd(x):
    from scipy.signal import periodogram

    _, pxx = periodogram(x, fs=1 / DT, window="boxcar", detrend=False, scaling="density", return_onesided=True)
    bins = pxx[1:-1]  # without the DC and Nyquist bins (chi2 with 1 degree of freedom)
    return float(np.mean(bins)), K_SIGMA / math.sqrt(bins.size)


def test_ieee952_reading_recovers_N_from_the_allan_deviation():
    N = 2.4516625e-4  # 25 ug/sqrt(Hz)
    x = np.random.default_rng(20240601).standard_normal(N_SAMPLES) * white_sigma(N, DT)
    adev, tol = _adev_and_tolerance(x)
    expected = N / math.sqrt(TAU)
    assert abs(adev / expected - 1) <= tol, (adev, expected, tol)
    assert abs(adev / (expected / math.sqrt(2)) - 1) > tol  # the other reading is excluded
    psd, ptol = _mean_one_sided_psd(x)  # the one-sided ASD of these samples is sqrt(2) N
    assert abs(psd / (2 * N**2) - 1) <= ptol


def test_one_sided_asd_reading_recovers_asd_over_sqrt2():
    asd = 2.4516625e-4
    x = np.random.default_rng(20240602).standard_normal(N_SAMPLES) * white_sigma(asd, DT, "asd_one_sided")
    adev, tol = _adev_and_tolerance(x)
    expected = asd / math.sqrt(2) / math.sqrt(TAU)
    assert abs(adev / expected - 1) <= tol, (adev, expected, tol)
    assert abs(adev / (asd / math.sqrt(TAU)) - 1) > tol
    psd, ptol = _mean_one_sided_psd(x)  # the samples' one-sided PSD is the datasheet's ASD squared
    assert abs(psd / asd**2 - 1) <= ptol
