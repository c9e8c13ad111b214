"""Dead time: how an array of atom heads, read once per cycle, aliases a platform's angular vibration into omega.

Each shot's reading is the window average of the specific force (:mod:`errbudget.model.atom`), so to
first order the emulated gyroscope's omega_hat of shot ``n`` is the window average of omega about the
shot's centre ``t_n``, weighted by ``f(t - t_n) / S``. As a rate sensor read once per cycle ``T_c``, its
error is against the cycle's mean rate (whose sum over the cycles is the angle): for a vibration
``delta omega(t)`` of one-sided PSD ``S(f)`` along a fixed axis,

.. math::

    e_n = \\int \\delta\\omega(t)\\,\\Big[\\frac{f(t - t_n)}{S} - \\frac{1}{T_c} \\Pi\\Big(\\frac{t - t_n}{T_c}\\Big)\\Big] dt,
    \\qquad
    \\langle e_n^2 \\rangle = \\int_0^\\infty S(f)\\, \\big|F(2 \\pi f) - \\mathrm{sinc}(f T_c)\\big|^2 df,

``F`` the normalised transfer of the window (:func:`errbudget.model.atom.transfer`) and
``sinc x = sin(pi x) / (pi x)`` the cycle's box. Without dead time (``T_c = 2 T``) the triangle windows
still do not tile the time flat; with dead time the vibration between the windows is missed, and a
vibration near the harmonics ``k / T_c`` of the cycle rate aliases into the reading (the Dick effect of
atomic clocks and interferometers). For a sum of tones (:class:`errbudget.model.motion.VibratingRotation`)
the error of each shot is known tone by tone (:func:`aliased_errors`).
"""
from __future__ import annotations

import numpy as np

from ..errors import InputError
from .._validate import as_positive
from ..model.atom import transfer

__all__ = ["aliased_errors", "aliasing_gain", "aliasing_rms"]


def aliasing_gain(f, T, tau, cycle):
    """``|F(2 pi f) - sinc(f T_c)|^2``: how a vibration at frequency ``f`` enters one shot's error, dimensionless.

    Parameters
    ----------
    f : array_like
        Hz.
    T, tau : float
        The head's pulse separation and pi/2 duration, s.
    cycle : float
        ``T_c``, s (>= ``2 T + 4 tau``).

    Returns
    -------
    ndarray, shape of ``f``
    """
    cycle = as_positive(cycle, "cycle", "s")
    if cycle < (2 * T + 4 * tau) * (1 - 1e-12):
        raise InputError("cycle", f"expected a cycle >= the window 2 T + 4 tau = {2 * T + 4 * tau:g} s, got {cycle:g}")
    f = np.asarray(f, float)
    return (transfer(2 * np.pi * f, T, tau, normalised=True) - np.sinc(f * cycle)) ** 2


def aliased_errors(motion, T, tau, cycle, t):
    """The first-order error of each shot of omega_hat against the cycle's mean rate, for a sum of tones.

    Parameters
    ----------
    motion : errbudget.model.motion.VibratingRotation
    T, tau, cycle : float
        s.
    t : array_like, shape (n,)
        The shots' instants (the windows' centres), s.

    Returns
    -------
    ndarray, shape (n, 3)
        rad/s.
    """
    f, a, ph = motion.frequencies, motion.amplitudes, motion.phases
    g = transfer(2 * np.pi * f, T, tau, normalised=True) - np.sinc(f * cycle)  # (k,), real: both are even
    e = np.cos(2 * np.pi * f * np.asarray(t, float)[:, None] + ph) @ (a * g)
    return e[:, None] * motion.axis


def aliasing_rms(T, tau, cycle, psd=None, band=None, motion=None):
    """The rms of one shot's aliased error, rad/s: from a flat PSD over a band, or from a sum of tones.

    Parameters
    ----------
    T, tau, cycle : float
        s.
    psd : float, optional
        A flat one-sided PSD of the vibration, (rad/s)^2/Hz, over ``band`` (Hz, ``(f_lo, f_hi)``).
    band : tuple of float, optional
    motion : errbudget.model.motion.VibratingRotation, optional
        Instead: its tones, ``sqrt(sum_j a_j^2 / 2 gain(f_j))``.

    Returns
    -------
    float
    """
    if motion is not None:
        return float(np.sqrt(np.sum(motion.amplitudes**2 / 2 * aliasing_gain(motion.frequencies, T, tau, cycle))))
    if psd is None or band is None:
        raise InputError("psd", "give psd and band, or motion")
    from scipy.integrate import quad

    lo, hi = band
    edges = np.unique(np.concatenate([[lo, hi], np.arange(np.ceil(lo * cycle), np.floor(hi * cycle) + 1) / cycle]))
    edges = edges[(edges >= lo) & (edges <= hi)]
    total = sum(quad(lambda x: float(aliasing_gain(x, T, tau, cycle)), a, b, limit=200)[0]
                for a, b in zip(edges[:-1], edges[1:]))
    return float(np.sqrt(psd * total))
