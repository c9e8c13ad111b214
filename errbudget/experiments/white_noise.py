"""The readings' white noise as the error-budget report judges it: per sample, and averaged over a time.

:func:`per_sample` puts a white-noise density in the form the ensemble draws (the
per-sample sigma at ``dt``); :func:`averaged` gives the errors as read after averaging W
over ``tau`` (the white noise divided by ``sqrt(tau / dt)``, the systematic errors kept),
so that the report's window and tolerances depend on the bandwidth, not on the sample rate.
"""
from __future__ import annotations

import math

from ..errors import InputError, InputTypeError
from .._validate import as_positive
from ..model.geometry import check_array
from ..model.noise import check_dt
from ..model.sources import SensorErrors, element_white_sigma

__all__ = ["averaged", "per_sample"]


def averaged(errors, array, dt, tau):
    """``errors`` as read after averaging over ``tau``: the white noise per element ``sigma(dt) sqrt(dt / tau)``.

    W averaged over ``tau / dt`` samples before the inversion (a boxcar of bandwidth ``1/(2 tau)``) has the
    white noise of one sample divided by ``sqrt(tau / dt)``: per element ``N / sqrt(tau)`` for IEEE 952's
    density N, whatever ``dt``. The systematic errors (static errors, the drift at its time, the processes
    at their one-sample variance) are kept: they do not average down. Exact for a constant rotation and
    constant readings' errors; a rotation that turns within ``tau`` blurs W too (left out).

    Parameters
    ----------
    errors : errbudget.SensorErrors
    array : errbudget.Array
    dt, tau : float
        The sample interval and the averaging time, s (``tau >= dt``; ``dt`` in
        :data:`errbudget.model.noise.DT_RANGE`).

    Returns
    -------
    errbudget.SensorErrors
        With ``noise`` (per element, m/s^2) in place of a density.

    Raises
    ------
    TypeError, ValueError
        Naming the parameter.
    """
    _check_errors_array(errors, array)
    dt = check_dt(dt)
    tau = as_positive(tau, "tau", "s")
    if tau < dt:
        raise InputError("tau", f"expected an averaging time >= dt = {dt:g} s, got {tau:g}")
    if errors.noise is None and errors.noise_density is None:
        return errors
    sigma = _white_sigma(errors, array, dt) * math.sqrt(dt / tau)
    return _with_noise(errors, sigma, dt)


def _white_sigma(errors, array, dt):
    """:func:`errbudget.model.sources.element_white_sigma`, a noise given for another number of elements named ``errors``."""
    try:
        return element_white_sigma(errors, array, dt)
    except ValueError as e:
        raise InputError("errors", f"does not fit array {array.name!r} ({array.n_elements} elements): {e}") from None


def _check_errors_array(errors, array):
    if not isinstance(errors, SensorErrors):
        raise InputTypeError("errors", f"expected a SensorErrors, got {type(errors).__name__}")
    check_array(array)


def _with_noise(errors, sigma, dt):
    """``errors`` with the white noise per sample ``sigma`` in place of a density; a sigma beyond the sources'
    bound (a large density at a short ``dt``) refused naming ``errors``."""
    try:
        return errors.replace(noise=sigma, noise_density=None, noise_convention="ieee952")
    except ValueError as e:
        raise InputError("errors", f"its white noise per sample at dt = {dt:g} s is out of range ({e})") from None


def per_sample(errors, array, dt):
    """``errors`` with a white-noise density replaced by its per-sample sigma at ``dt`` (the ensemble's form).

    Parameters
    ----------
    errors : errbudget.SensorErrors
    array : errbudget.Array
    dt : float
        s, in :data:`errbudget.model.noise.DT_RANGE`.

    Returns
    -------
    errbudget.SensorErrors

    Raises
    ------
    TypeError, ValueError
        Naming the parameter.
    """
    _check_errors_array(errors, array)
    dt = check_dt(dt)
    if errors.noise_density is None:
        return errors
    return _with_noise(errors, _white_sigma(errors, array, dt), dt)
