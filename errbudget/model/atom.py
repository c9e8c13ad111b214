"""The light-pulse atom interferometer head: its sensitivity, its noise, its range, its rotation effects.

A Mach-Zehnder sequence pi/2 - pi - pi/2 of counter-propagating Raman pulses, pulse
separation ``T`` (s), pi/2-pulse duration ``tau`` (s; the pi pulse lasts ``2 tau``, the
Rabi frequency is ``Omega_R = pi / (2 tau)``), effective wave vector
``k_eff = 4 pi / lambda`` (rad/m). Time ``t`` (s) is measured from the centre of the pi
pulse; the sequence spans ``|t| <= T + 2 tau``. The phase is

.. math::

    \\Phi = k_{eff} \\int f(t)\\, a(t)\\, dt, \\qquad f(t) = -\\int_{-\\infty}^{t} g(t')\\, dt',

``g`` the sensitivity function (P. Cheinet et al., "Measurement of the sensitivity function
in a time-domain atomic interferometer", IEEE Trans. Instrum. Meas. 57 (2008) 1141, eq. 4
and its finite-pulse form) and ``f`` the acceleration response (s): the triangle
``T - |t|`` for short pulses. A head's reading is the window average
``a_bar = int f a dt / S``, ``S = int f dt = (T + 2 tau)(T + 4 tau / pi)`` (s^2; ``T^2``
for short pulses) its scale factor.

Everything here is a pure function of floats or arrays (SI units throughout); the
reading model's window transfer (:class:`errbudget.model.transfer.WindowTransfer`) and
the head record read them. The closed forms are derived in
``derivations/d5_atom_interferometer.py`` and checked there and in ``tests/test_atom.py``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validate import as_float, as_positive

__all__ = ["SPECIES", "AtomHead", "Species", "BOLTZMANN", "coriolis_bias", "contrast", "fringe_range", "k_eff",
           "laser_phase_variance", "projection_noise", "response", "response_energy", "response_moment", "scale_factor", "sensitivity",
           "species", "transfer", "velocity_spread", "vibration_phase_variance", "window_nodes"]

#: Boltzmann's constant, J/K (exact, SI 2019).
BOLTZMANN = 1.380649e-23


@dataclass(frozen=True)
class Species:
    """An atomic species of a head: the laser line that sets ``k_eff`` and the mass that sets the cloud's velocity.

    Attributes
    ----------
    name : str
        Key in :data:`SPECIES`.
    wavelength : float
        Vacuum wavelength of the D2 line, m.
    mass : float
        Atomic mass, kg.
    reference : str
        Where the figures come from.
    """

    name: str
    wavelength: float
    mass: float
    reference: str

    @property
    def k_eff(self):
        """Effective wave vector of counter-propagating Raman beams, ``4 pi / lambda``, rad/m."""
        return 4.0 * np.pi / self.wavelength


#: The species a head may use, by name.
SPECIES = {
    "Rb87": Species("Rb87", 780.241209686e-9, 1.443160648e-25,
                    "D. A. Steck, 'Rubidium 87 D Line Data', rev. 2.2.2 (2021), Tables 1 and 3"),
    "Cs133": Species("Cs133", 852.34727582e-9, 2.20694650e-25,
                     "D. A. Steck, 'Cesium D Line Data', rev. 2.2.1 (2019), Tables 1 and 3"),
}


def species(name):
    """The :class:`Species` of a name in :data:`SPECIES`.

    Parameters
    ----------
    name : str or Species

    Returns
    -------
    Species

    Raises
    ------
    ValueError
        Naming ``species``: an unknown name (the known ones listed).
    """
    if isinstance(name, Species):
        return name
    if not isinstance(name, str) or name not in SPECIES:
        raise ValueError(f"species: expected one of {', '.join(SPECIES)}, got {name!r}")
    return SPECIES[name]


def k_eff(name):
    """``4 pi / lambda`` of a species' D2 line, rad/m (Rb87: 1.6105e7).

    Parameters
    ----------
    name : str or Species

    Returns
    -------
    float
    """
    return species(name).k_eff


def _psd(value, name):
    """A PSD >= 0 (ValueError naming ``name``)."""
    v = as_float(value, name, "")
    if v < 0:
        raise ValueError(f"{name}: expected a PSD >= 0, got {value!r}")
    return v


def _times(T, tau):
    """Validated pulse separation ``T`` (> 0) and pi/2 duration ``tau`` (>= 0), s."""
    T = as_positive(T, "T", "s")
    tau = as_float(tau, "tau", "s")
    if tau < 0:
        raise ValueError(f"tau: expected a pulse duration >= 0 s, got {tau!r}")
    return T, tau


def sensitivity(t, T, tau=0.0):
    """The sensitivity function ``g(t)`` of the phase to a laser phase jump at ``t`` (Cheinet et al. 2008).

    Odd in ``t``: ``g = sin(Omega_R t)`` in the pi pulse (``0 <= t < tau``), 1 between the pulses,
    ``-sin(Omega_R (T - t))`` in the last pulse, 0 outside; for ``tau = 0`` the sign function on
    ``|t| < T``.

    Parameters
    ----------
    t : array_like
        s, from the centre of the pi pulse.
    T, tau : float
        Pulse separation and pi/2 duration, s.

    Returns
    -------
    ndarray, shape of ``t``
        Dimensionless.
    """
    T, tau = _times(T, tau)
    t = np.asarray(t, float)
    s = np.abs(t)
    if tau == 0.0:
        out = np.where(s < T, 1.0, 0.0)
    else:
        om = np.pi / (2.0 * tau)
        out = np.select([s < tau, s < T + tau, s < T + 2 * tau],
                        [np.sin(om * s), 1.0, -np.sin(om * (T - s))], 0.0)
    return np.sign(t) * out


def response(t, T, tau=0.0):
    """The acceleration response ``f(t) = -int_{-inf}^t g``, s: the weight of ``a(t)`` in the phase.

    Even in ``t``; ``T - |t|`` on ``|t| < T`` for short pulses. For finite pulses (``Omega_R = pi/(2 tau)``,
    ``s = |t|``): ``cos(Omega_R s)/Omega_R + T + 1/Omega_R`` (``s < tau``), ``T + tau - s + 1/Omega_R``
    (``s < T + tau``), ``(1 + cos(Omega_R (s - T)))/Omega_R`` (``s < T + 2 tau``), 0 beyond.

    Parameters
    ----------
    t : array_like
        s, from the centre of the pi pulse.
    T, tau : float
        s.

    Returns
    -------
    ndarray, shape of ``t``
        s.
    """
    T, tau = _times(T, tau)
    s = np.abs(np.asarray(t, float))
    if tau == 0.0:
        return np.where(s < T, T - s, 0.0)
    om = np.pi / (2.0 * tau)
    return np.select([s < tau, s < T + tau, s < T + 2 * tau],
                     [np.cos(om * s) / om + T + 1 / om, T + tau - s + 1 / om, (1 + np.cos(om * (s - T))) / om], 0.0)


def scale_factor(T, tau=0.0):
    """``S = int f dt = (T + 2 tau)(T + 4 tau / pi)``, s^2: the phase of a constant acceleration is ``k_eff S a``.

    Parameters
    ----------
    T, tau : float
        s.

    Returns
    -------
    float
        s^2 (``T^2`` for short pulses).
    """
    T, tau = _times(T, tau)
    return (T + 2 * tau) * (T + 4 * tau / np.pi)


def response_energy(T, tau=0.0):
    """``int f^2 dt = int |F(w)|^2 dw / 2 pi`` (Parseval), s^3: how white acceleration noise enters the phase.

    ``2 T^3/3 + T^2 tau (2 + 4/pi) + T tau^2 (8/pi + 24/pi^2) + 24 tau^3/pi^2`` (``2 T^3 / 3`` for
    short pulses; derived in ``d5``).

    Parameters
    ----------
    T, tau : float
        s.

    Returns
    -------
    float
        s^3.
    """
    T, tau = _times(T, tau)
    pi = np.pi
    return (2 * T**3 / 3 + T**2 * tau * (2 + 4 / pi) + T * tau**2 * (8 / pi + 24 / pi**2) + 24 * tau**3 / pi**2)


def response_moment(T, tau=0.0):
    """``int t^2 f dt``, s^4: the window's second moment (``T^4 / 6`` for short pulses; derived in ``d5``).

    The window average of a smooth ``a`` is ``a(0) + a''(0) M / (2 S) + O(T^4 a'''')``, ``M`` this
    moment: ``a'' T^2 / 12`` for short pulses, the error of reading a window average as a sample.

    Parameters
    ----------
    T, tau : float
        s.

    Returns
    -------
    float
        s^4.
    """
    T, tau = _times(T, tau)
    pi = np.pi
    return (T**4 / 6 + T**3 * tau * (4 / (3 * pi) + 2 / 3) + T**2 * tau**2 * (1 - 8 / pi**2 + 8 / pi)
            + T * tau**3 * (2 / 3 + 16 / pi - 16 / pi**2 - 32 / pi**3) + tau**4 * (32 / (3 * pi) - 64 / pi**3))


def transfer(omega, T, tau=0.0, normalised=False):
    """The acceleration transfer function ``F(w) = int f(t) e^{-i w t} dt``, s^2 (real: ``f`` is even).

    Short pulses: ``(4 / w^2) sin^2(w T / 2)``. Finite pulses (Cheinet et al. 2008, their ``G(w)``
    divided by ``i w``):

    .. math::

        F(\\omega) = \\frac{4 \\Omega_R}{\\omega (\\Omega_R^2 - \\omega^2)}
        \\sin\\frac{\\omega (T + 2\\tau)}{2}
        \\Big[\\cos\\frac{\\omega (T + 2\\tau)}{2} + \\frac{\\Omega_R}{\\omega} \\sin\\frac{\\omega T}{2}\\Big],

    evaluated in the equivalent form without the removable singularity at ``w = Omega_R``
    (``u = (w - Omega_R) tau``, ``sinc z = sin z / z``):

    .. math::

        F(\\omega) = \\frac{4 \\Omega_R}{\\omega (\\Omega_R + \\omega)} \\sin\\frac{\\omega (T + 2\\tau)}{2}
        \\Big[\\tau \\cos\\frac{\\omega T}{2}\\, \\mathrm{sinc}\\, u + \\frac{1}{\\omega}\\sin\\frac{\\omega T}{2}
        - \\tau \\sin\\frac{\\omega T}{2} \\sin\\frac{u}{2}\\, \\mathrm{sinc}\\frac{u}{2}\\Big],

    and ``F(0) = S``.

    Parameters
    ----------
    omega : array_like
        Angular frequency, rad/s (any sign).
    T, tau : float
        s.
    normalised : bool
        Divide by ``S`` (so that ``F(0) = 1``: the transfer of the reading ``a_bar``).

    Returns
    -------
    ndarray, shape of ``omega``
        s^2 (or dimensionless when ``normalised``).
    """
    T, tau = _times(T, tau)
    w = np.abs(np.asarray(omega, float))
    S = scale_factor(T, tau)
    if tau == 0.0:
        with np.errstate(divide="ignore", invalid="ignore"):
            out = np.where(w > 0, 4 * np.sin(w * T / 2) ** 2 / np.where(w > 0, w, 1.0) ** 2, S)
        return out / S if normalised else out
    om = np.pi / (2.0 * tau)
    x = np.where(w > 0, w, 1.0)
    u = (x - om) * tau
    half = x * T / 2
    bracket = (tau * np.cos(half) * np.sinc(u / np.pi) + np.sin(half) / x
               - tau * np.sin(half) * np.sin(u / 2) * np.sinc(u / (2 * np.pi)))
    out = np.where(w > 0, 4 * om / (x * (om + x)) * np.sin(x * (T + 2 * tau) / 2) * bracket, S)
    return out / S if normalised else out


def window_nodes(T, tau=0.0, order=4):
    """Quadrature nodes and weights of the window average: ``a_bar = sum_i w_i a(t_i)``.

    Gauss-Legendre of ``order`` nodes on each smooth piece of ``f`` (2 pieces for short pulses, 6 for
    finite ones), the weights ``GL weight * f(t_i) / S`` (they sum to 1). Exact for a polynomial
    ``a`` of degree ``2 order - 2`` (short pulses, ``f`` linear on each piece).

    Parameters
    ----------
    T, tau : float
        s.
    order : int
        Nodes per piece (>= 1).

    Returns
    -------
    offsets : ndarray, shape (K,)
        The nodes, s from the centre of the window, increasing.
    weights : ndarray, shape (K,)
        Dimensionless, summing to 1.
    """
    T, tau = _times(T, tau)
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or order < 1:
        raise ValueError(f"order: expected an integer >= 1, got {order!r}")
    x, wq = np.polynomial.legendre.leggauss(int(order))
    edges = [0.0, T] if tau == 0.0 else [0.0, tau, T + tau, T + 2 * tau]
    edges = np.array([-e for e in edges[:0:-1]] + edges)
    t, w = [], []
    for a, b in zip(edges[:-1], edges[1:]):
        t.append((a + b) / 2 + (b - a) / 2 * x)
        w.append((b - a) / 2 * wq)
    t, w = np.concatenate(t), np.concatenate(w)
    w = w * response(t, T, tau)
    return t, w / w.sum()


def projection_noise(T, atoms, fringe_contrast, k, tau=0.0):
    """Quantum projection noise of one shot as an acceleration: ``1 / (C sqrt(N) k_eff S)``, m/s^2.

    The phase noise of a shot at mid-fringe is ``sigma_phi = 1 / (C sqrt(N))`` rad (N detected
    atoms, fringe contrast C); the head's white density is this times ``sqrt(T_c)`` for a cycle
    ``T_c``.

    Parameters
    ----------
    T : float
        s.
    atoms : float
        Detected atoms per shot (> 0).
    fringe_contrast : float
        In (0, 1].
    k : float
        ``k_eff``, rad/m (> 0).
    tau : float
        s.

    Returns
    -------
    float
        m/s^2 per shot.

    Raises
    ------
    ValueError
        Naming ``atoms`` or ``fringe_contrast`` (or ``T``, ``tau``, ``k``).
    """
    atoms = as_positive(atoms, "atoms", "atoms")
    c = as_float(fringe_contrast, "fringe_contrast", "")
    if not 0 < c <= 1:
        raise ValueError(f"fringe_contrast: expected a contrast in (0, 1], got {fringe_contrast!r}")
    k = as_positive(k, "k_eff", "rad/m")
    return 1.0 / (c * np.sqrt(atoms) * k * scale_factor(T, tau))


def fringe_range(T, k, tau=0.0):
    """``a_max = pi / (k_eff S)``, m/s^2: a head alone reads only within this of its set point.

    Beyond it the phase is ambiguous by whole fringes (``2 a_max`` in acceleration). Rb87:
    9.95e-4 m/s^2 at T = 14 ms, 1.008e-4 m/s^2 at T = 44 ms (short pulses).

    Parameters
    ----------
    T : float
        s.
    k : float
        ``k_eff``, rad/m.
    tau : float
        s.

    Returns
    -------
    float
        m/s^2.
    """
    k = as_positive(k, "k_eff", "rad/m")
    return np.pi / (k * scale_factor(T, tau))


def velocity_spread(temperature, mass):
    """One-axis rms velocity of a thermal cloud, ``sqrt(k_B T_atoms / m)``, m/s.

    Parameters
    ----------
    temperature : float
        Cloud temperature, K (>= 0).
    mass : float
        kg (> 0).

    Returns
    -------
    float
        m/s (Rb87 at 2 uK: 0.01383).
    """
    temperature = as_float(temperature, "temperature", "K")
    if temperature < 0:
        raise ValueError(f"temperature: expected a cloud temperature >= 0 K, got {temperature!r}")
    return float(np.sqrt(BOLTZMANN * temperature / as_positive(mass, "mass", "kg")))


def contrast(omega, axis, c0, T, k, sigma_v, tau=0.0):
    """The fringe contrast of a Gaussian cloud under rotation: ``C0 exp(-(2 k_eff |Omega_perp| sigma_v S)^2 / 2)``.

    The Coriolis phase ``2 k_eff S axis . (Omega x v)`` of an atom of velocity ``v`` averaged over
    a cloud with independent Gaussian velocity components of rms ``sigma_v``; ``Omega_perp`` is the
    part of ``omega`` across the sensing axis.

    Parameters
    ----------
    omega : array_like, shape (..., 3)
        rad/s.
    axis : array_like, shape (3,)
        The head's sensing direction (normalised here).
    c0 : float
        Contrast at rest, in (0, 1].
    T, k, sigma_v, tau : float
        s, rad/m, m/s, s.

    Returns
    -------
    ndarray, shape (...)
        The contrast.
    """
    omega = np.asarray(omega, float)
    axis = np.asarray(axis, float)
    axis = axis / np.linalg.norm(axis)
    perp = np.linalg.norm(np.cross(omega, axis), axis=-1)
    spread = 2 * as_positive(k, "k_eff", "rad/m") * perp * float(sigma_v) * scale_factor(T, tau)
    return float(c0) * np.exp(-0.5 * spread**2)


def coriolis_bias(omega, velocity):
    """The Coriolis acceleration a cloud of mean velocity ``v`` adds to the reading: ``2 Omega x v``, m/s^2.

    Projected on a head's axis it is that head's bias; only differences between heads enter ``W``.

    Parameters
    ----------
    omega : array_like, shape (..., 3)
        rad/s.
    velocity : array_like, shape (..., 3)
        The cloud's mean velocity in the body frame, m/s.

    Returns
    -------
    ndarray, shape (..., 3)
        m/s^2.
    """
    return 2.0 * np.cross(np.asarray(omega, float), np.asarray(velocity, float))


def vibration_phase_variance(psd, T, k, tau=0.0):
    """Phase variance from white platform vibration of one-sided PSD ``S_a``: ``k_eff^2 (S_a / 2) int f^2 dt``, rad^2.

    ``k_eff^2 S_a T^3 / 3`` for short pulses.

    Parameters
    ----------
    psd : float
        One-sided acceleration PSD, (m/s^2)^2/Hz (>= 0).
    T, k, tau : float
        s, rad/m, s.

    Returns
    -------
    float
        rad^2.
    """
    psd = as_float(psd, "psd", "(m/s^2)^2/Hz")
    if psd < 0:
        raise ValueError(f"psd: expected a PSD >= 0, got {psd!r}")
    return as_positive(k, "k_eff", "rad/m") ** 2 * psd / 2 * response_energy(T, tau)


def laser_phase_variance(psd, tau):
    """Phase variance of a shot from white laser phase noise of one-sided PSD ``S_phi``: ``(S_phi / 2) int g'^2 dt``.

    ``Phi = int g dphi`` with ``g`` the sensitivity function; by Parseval the white phase noise enters through
    ``int g'(t)^2 dt = 2 Omega_R^2 tau = pi^2 / (2 tau)`` (``g'`` is non-zero only during the pulses, ``Omega_R =
    pi / (2 tau)``), so ``pi^2 S_phi / (4 tau)``: finite only for pulses of finite duration (short pulses pass
    white phase noise of every frequency).

    Parameters
    ----------
    psd : float
        One-sided phase PSD, rad^2/Hz (>= 0).
    tau : float
        pi/2 duration, s (> 0).

    Returns
    -------
    float
        rad^2.
    """
    psd = as_float(psd, "laser_phase_psd", "rad^2/Hz")
    if psd < 0:
        raise ValueError(f"laser_phase_psd: expected a PSD >= 0, got {psd!r}")
    tau = as_positive(tau, "tau", "s")
    return np.pi**2 * psd / (4.0 * tau)


class AtomHead:
    """The light-pulse atom interferometers of an array's heads: one specification for every head.

    Every element of the array is one such interferometer (a triad: three, along its axes),
    read once per cycle ``dt`` of the run: the window average of the specific force
    (:class:`errbudget.model.transfer.WindowTransfer`), the projection noise of a shot
    (contrast-scaled under rotation), the Coriolis bias of the cloud's mean velocity, and
    the fringe: a reading known only modulo ``2 a_max`` about the set point, unless a
    hybrid classical accelerometer tracks it.

    Parameters
    ----------
    T : float
        Pulse separation, s (> 0).
    tau : float, optional
        pi/2-pulse duration, s (>= 0; default 0: short pulses).
    species : str, optional
        ``'Rb87'`` (default) or ``'Cs133'`` (:data:`SPECIES`): ``k_eff`` and the mass.
    k_eff : float, optional
        Effective wave vector, rad/m (> 0), instead of the species' ``4 pi / lambda``.
    cycle : float, optional
        Cycle time, s (>= the window ``2 T + 4 tau``): the run's ``dt`` must equal it. Default: the run's ``dt``.
    dead_time : float, optional
        Instead of ``cycle``: loading, cooling and detection time, s (>= 0); ``cycle = 2 T + 4 tau + dead_time``.
    atoms : float, optional
        Detected atoms per shot (> 0): the projection noise ``1 / (C sqrt(N) k_eff S)`` of each
        shot. Default None: no projection noise (the sensors' ``noise`` keywords give the noise).
    contrast : float, optional
        Fringe contrast at rest, in (0, 1] (default 1).
    temperature : float, optional
        Cloud temperature, K (>= 0): its velocity spread ``sqrt(k_B T / m)`` sets the contrast under
        rotation. Default None (and no ``sigma_v``): no contrast loss.
    sigma_v : float, optional
        Instead of ``temperature``: the one-axis rms velocity, m/s (>= 0).
    velocity : array_like, shape (3,) or (S, 3), optional
        The cloud's mean velocity in the body frame, m/s (one for every head, or one per head):
        the Coriolis bias ``2 Omega x v`` of each head. Default zero.
    set_point : float or array_like, shape (E,), optional
        The acceleration at the centre of each element's fringe, m/s^2 (default 0): a pure atom
        head reads within ``a_max`` of it.
    hybrid : bool, optional
        A hybrid head: a classical accelerometer, whose errors are the sensors' other error
        processes, tracks the fringe (it sets each shot's set point), and each shot's atom reading
        corrects its bias (default False: pure atom heads). The range is then the classical
        sensor's, as long as its error changes by less than ``a_max`` over a cycle.
    hybrid_gain : float, optional
        The gain of each shot's correction of the classical bias, in (0, 1] (default 1: the output
        is the atom reading, its fringe resolved by the classical one; below 1 the output is the
        classical reading less a low-passed bias, the classical noise at short times).
    unwrap : bool, optional
        Pure atom heads: remove a wrap where it is detectable, a jump of more than ``a_max`` between
        an element's successive readings (default False: wrapped readings go to the estimator).
    order : int, optional
        Gauss-Legendre nodes per smooth piece of the response (default 4).
    vibration_psd : float, optional
        One-sided PSD of white vibration of each head's reference (its retro-reflecting mirror), (m/s^2)^2/Hz,
        independent from head to head: a white error per shot ``sqrt(S_a int f^2 dt / 2) / S``
        (:func:`vibration_phase_variance`; ``S_a T^3 / 3`` in phase over ``k_eff^2`` for short pulses).
    laser_phase_psd : float, optional
        One-sided PSD of white phase noise of the Raman lasers, rad^2/Hz, independent from element to
        element: ``pi^2 S_phi / (4 tau)`` in phase per shot (:func:`laser_phase_variance`; needs ``tau > 0``).

    Attributes
    ----------
    k : float
        ``k_eff``, rad/m.
    window : float
        ``2 T + 4 tau``, s.
    scale : float
        ``S``, s^2 (:func:`scale_factor`).
    a_max : float
        The fringe's half range ``pi / (k_eff S)``, m/s^2 (:func:`fringe_range`).
    spread : float
        ``sigma_v``, m/s (0: no contrast loss).

    Raises
    ------
    ValueError
        Naming the parameter: ``T``, ``tau``, ``species``, ``k_eff``, ``cycle``, ``dead_time``, ``atoms``,
        ``contrast``, ``temperature``, ``sigma_v``, ``velocity``, ``set_point``, ``hybrid``, ``hybrid_gain``,
        ``unwrap``, ``order``.
    """

    KEYS = ("T", "tau", "species", "k_eff", "cycle", "dead_time", "atoms", "contrast", "temperature", "sigma_v",
            "velocity", "set_point", "hybrid", "hybrid_gain", "unwrap", "order", "vibration_psd", "laser_phase_psd")

    def __init__(self, T, tau=0.0, species="Rb87", k_eff=None, cycle=None, dead_time=None, atoms=None,
                 contrast=1.0, temperature=None, sigma_v=None, velocity=None, set_point=0.0, hybrid=False,
                 hybrid_gain=1.0, unwrap=False, order=4, vibration_psd=None, laser_phase_psd=None):
        self.T, self.tau = _times(T, tau)
        self.species = globals()["species"](species)
        self.k = self.species.k_eff if k_eff is None else as_positive(k_eff, "k_eff", "rad/m")
        self.window = 2 * self.T + 4 * self.tau
        self.scale = scale_factor(self.T, self.tau)
        self.a_max = fringe_range(self.T, self.k, self.tau)
        if cycle is not None and dead_time is not None:
            raise ValueError("dead_time: give either cycle or dead_time, not both")
        if dead_time is not None:
            d = as_float(dead_time, "dead_time", "s")
            if d < 0:
                raise ValueError(f"dead_time: expected a dead time >= 0 s (the cycle 2 T + 4 tau + dead_time may not be "
                                 f"shorter than the window {self.window!r} s), got {dead_time!r}")
            cycle = self.window + d
        if cycle is not None:
            cycle = as_positive(cycle, "cycle", "s")
            if cycle < self.window * (1 - 1e-12):
                raise ValueError(f"cycle: expected a cycle time >= the window 2 T + 4 tau = {self.window!r} s, "
                                 f"got {cycle!r}")
        self.cycle = cycle
        self.atoms = None if atoms is None else as_positive(atoms, "atoms", "atoms")
        c = as_float(contrast, "contrast", "")
        if not 0 < c <= 1:
            raise ValueError(f"contrast: expected a fringe contrast in (0, 1], got {contrast!r}")
        self.contrast = c
        if temperature is not None and sigma_v is not None:
            raise ValueError("sigma_v: give either temperature or sigma_v, not both")
        self.temperature = None if temperature is None else as_float(temperature, "temperature", "K")
        if self.temperature is not None:
            self.spread = velocity_spread(self.temperature, self.species.mass)
        elif sigma_v is not None:
            self.spread = as_float(sigma_v, "sigma_v", "m/s")
            if self.spread < 0:
                raise ValueError(f"sigma_v: expected a velocity spread >= 0 m/s, got {sigma_v!r}")
        else:
            self.spread = 0.0
        v = np.zeros(3) if velocity is None else np.asarray(velocity, float)
        if v.ndim not in (1, 2) or v.shape[-1] != 3 or not np.all(np.isfinite(v)):
            raise ValueError(f"velocity: expected a finite mean velocity (3,) or one per head (S, 3), m/s, got "
                             f"{velocity!r:.80}")
        self.velocity = v
        sp = np.asarray(set_point, float)
        if sp.ndim > 1 or not np.all(np.isfinite(sp)):
            raise ValueError(f"set_point: expected a finite acceleration or one per element (E,), m/s^2, got "
                             f"{set_point!r:.80}")
        self.set_point = float(sp) if sp.ndim == 0 else sp
        if not isinstance(hybrid, (bool, np.bool_)):
            raise ValueError(f"hybrid: expected true or false, got {hybrid!r}")
        g = as_float(hybrid_gain, "hybrid_gain", "")
        if not 0 < g <= 1:
            raise ValueError(f"hybrid_gain: expected a gain in (0, 1], got {hybrid_gain!r}")
        self.hybrid, self.hybrid_gain = bool(hybrid), g
        if not isinstance(unwrap, (bool, np.bool_)):
            raise ValueError(f"unwrap: expected true or false, got {unwrap!r}")
        if unwrap and hybrid:
            raise ValueError("unwrap: a hybrid head tracks the fringe itself; unwrap applies to pure atom heads")
        self.unwrap = bool(unwrap)
        if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or order < 1:
            raise ValueError(f"order: expected an integer >= 1, got {order!r}")
        self.order = int(order)
        self.vibration_psd = None if vibration_psd is None else _psd(vibration_psd, "vibration_psd")
        self.laser_phase_psd = None if laser_phase_psd is None else _psd(laser_phase_psd, "laser_phase_psd")
        if self.laser_phase_psd and self.tau == 0:
            raise ValueError("tau: white laser phase noise passes through pulses of zero duration unbounded; give the "
                             "pi/2 duration tau > 0 with laser_phase_psd")

    def technical(self):
        """The white error per shot of the vibration and of the laser phase, m/s^2 each (0 where not given)."""
        vib = 0.0 if not self.vibration_psd else np.sqrt(
            vibration_phase_variance(self.vibration_psd, self.T, self.k, self.tau)) / (self.k * self.scale)
        las = 0.0 if not self.laser_phase_psd else np.sqrt(
            laser_phase_variance(self.laser_phase_psd, self.tau)) / (self.k * self.scale)
        return float(vib), float(las)

    def __repr__(self):
        return (f"AtomHead(T={self.T!r}, tau={self.tau!r}, species={self.species.name!r}, k_eff={self.k!r}, "
                f"atoms={self.atoms!r}, contrast={self.contrast!r}, sigma_v={self.spread!r}, "
                f"hybrid={self.hybrid!r}, hybrid_gain={self.hybrid_gain!r}, vibration_psd={self.vibration_psd!r}, "
                f"laser_phase_psd={self.laser_phase_psd!r})")

    def __eq__(self, other):
        return isinstance(other, AtomHead) and repr(self) == repr(other) and self.cycle == other.cycle and \
            np.array_equal(self.velocity, other.velocity) and np.array_equal(self.set_point, other.set_point) and \
            self.unwrap == other.unwrap and self.order == other.order

    __hash__ = None

    def sigma(self, c=None):
        """Projection noise of one shot, m/s^2 (0 without atoms).

        Parameters
        ----------
        c : float, optional
            The contrast (default the contrast at rest).

        Returns
        -------
        float
        """
        if self.atoms is None:
            return 0.0
        return projection_noise(self.T, self.atoms, self.contrast if c is None else c, self.k, self.tau)

    def density(self, dt=None):
        """The projection noise's white density at rest, ``sigma sqrt(T_c)``, m/s^2/sqrt(Hz) (IEEE 952's N).

        Parameters
        ----------
        dt : float, optional
            The cycle, s (default :attr:`cycle`).
        """
        cycle = self.cycle if dt is None else dt
        if cycle is None:
            raise ValueError("cycle: the density of a shot's noise needs the cycle time")
        return self.sigma() * np.sqrt(cycle)

    def contrast_at(self, omega, axes):
        """The contrast of each element under rotation ``omega``.

        Parameters
        ----------
        omega : array_like, shape (..., 3) or (..., E, 3)
            rad/s (the window mean).
        axes : array_like, shape (E, 3)
            The elements' sensing directions.

        Returns
        -------
        ndarray, shape (..., E)
        """
        omega = np.asarray(omega, float)
        if omega.ndim == 1 or omega.shape[-2:] != np.shape(axes):
            omega = omega[..., None, :]
        axes = np.asarray(axes, float)
        axes = axes / np.linalg.norm(axes, axis=-1, keepdims=True)
        perp2 = np.sum(np.cross(omega, axes) ** 2, axis=-1)
        return self.contrast * np.exp(-2.0 * (self.k * self.spread * self.scale) ** 2 * perp2)

    def contrast_rate(self):
        """The rate across the axis at which the contrast falls by 1/e, ``1 / (sqrt(2) k_eff sigma_v S)``, rad/s (inf at 0 K)."""
        if self.spread == 0:
            return np.inf
        return 1.0 / (np.sqrt(2.0) * self.k * self.spread * self.scale)

    def check_cycle(self, dt):
        """Refuse a run whose sample interval is not the head's cycle (or is shorter than its window).

        Parameters
        ----------
        dt : float
            s.

        Raises
        ------
        ValueError
            Naming ``dt``.
        """
        if dt < self.window * (1 - 1e-12):
            raise ValueError(f"dt: the sample interval (the cycle) {dt!r} s is shorter than the atom head's window "
                             f"2 T + 4 tau = {self.window!r} s: one shot per cycle needs dt >= the window")
        if self.cycle is not None and abs(dt - self.cycle) > 1e-9 * self.cycle:
            raise ValueError(f"dt: the run's sample interval {dt!r} s is not the atom head's cycle {self.cycle!r} s "
                             "(one reading per shot): give dt = cycle")
