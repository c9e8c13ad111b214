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

from .reading import DIMENSIONS, NOISE_CONVENTIONS, Dimension, to_si, to_unit, unit_registry
from .writing import convert, format_quantity, from_si, kind_of_unit, white_density, white_sigma

__all__ = ["Dimension", "DIMENSIONS", "NOISE_CONVENTIONS", "to_si", "to_unit", "from_si", "convert", "format_quantity",
           "kind_of_unit", "white_sigma", "white_density", "unit_registry"]
