"""Atom-interferometer heads: the window, the projection noise, the Coriolis bias and the fringe, one record each.

One keyword, ``atom_head`` (an :class:`errbudget.model.atom.AtomHead`, or a dict of its
parameters; ``[sensors.atom_head]`` in a configuration), makes every element of the array a
light-pulse atom interferometer read once per cycle ``dt``. Four records act on it, each at
its stage of the reading (:data:`~errbudget.model.sources.STAGES`):

- ``atom_head`` (stage ``'transfer'``): the reading is the window average of the specific
  force over the pulse sequence (:class:`errbudget.model.transfer.WindowTransfer`), evaluated
  at its quadrature nodes along the motion (numerically exact for a polynomial force of degree
  ``2 order - 2`` on each piece of the response);
- ``projection_noise`` (stage ``'additive'``): the quantum projection noise of a shot,
  ``1 / (C sqrt(N) k_eff S)``, white, with the contrast ``C`` of the window-mean angular
  velocity (a Gaussian cloud: ``C0 exp(-(2 k_eff |Omega_perp| sigma_v S)^2 / 2)``);
- ``coriolis`` (stage ``'force'``): the cloud's mean velocity ``v_h`` adds ``2 Omega x v_h``
  (window mean) along each element's axis;
- ``fringe`` (stage ``'output'``, :mod:`~errbudget.model.sources.atom_fringe`): a pure head's reading is known modulo ``2 a_max`` about its
  set point (wrapped by whole fringes, and unwrapped where a jump shows it when ``unwrap``);
  a hybrid head's classical accelerometer tracks the fringe and each shot corrects its bias.

The sensing direction of each interferometer (its ``k_eff``) is the element's nominal
direction for the contrast and the Coriolis bias.
"""
from __future__ import annotations

import numpy as np

from ...errors import InputError, InputTypeError
from ..atom import response_moment
from .base import NoBlock
from .params import ConfigKey, Param
from .rows import budget_row, systematic

def _flags():
    """The keys of :class:`~errbudget.model.atom.AtomHead` whose default is a bool (true or false in a configuration)."""
    import inspect

    from ..atom import AtomHead

    return tuple(k for k, p in inspect.signature(AtomHead).parameters.items() if isinstance(p.default, bool))


_FLAGS = _flags()

#: the smallest contrast ratio C / C0 a simulated shot may have (below it the fringe is washed out: an error)
WASHED_OUT = 1e-6

__all__ = ["ATOM_HEAD", "CORIOLIS", "PROJECTION_NOISE", "WASHED_OUT", "atom_of", "reading_sigma",
           "window_second_derivative"]


def _check_head(value):
    """None, an AtomHead, or a dict of its parameters (each checked, the key named)."""
    from ..atom import AtomHead

    if value is None or isinstance(value, AtomHead):
        return value
    if not isinstance(value, dict):
        raise InputTypeError("atom_head", f"expected an AtomHead or a dict of its parameters, got "
                             f"{type(value).__name__}")
    unknown = [k for k in value if k not in AtomHead.KEYS]
    if unknown:
        raise InputTypeError(f"atom_head {unknown[0]}", f"unknown key; expected one of {', '.join(AtomHead.KEYS)}")
    if "T" not in value:
        raise InputError("atom_head T", "the pulse separation T (s) is needed")
    try:
        return AtomHead(**value)
    except ValueError as exc:
        key = str(exc).split(":", 1)[0]
        raise InputError(f"atom_head {key}", str(exc).split(":", 1)[-1].strip()) from None


def reading_sigma(values, dt):
    """The white noise per sample of each element, m/s^2 (E,): the sensors' white noise and, for atom heads, the
    projection noise of a shot at rest and its technical noise (vibration, laser phase), in quadrature (what an
    estimator that weighs the readings is given).

    Parameters
    ----------
    values : dict
        A static draw.
    dt : float or None
        s.
    """
    from .white import white_sigma_of

    white = white_sigma_of(values, dt)
    head = atom_of(values)
    if head is None:
        return white
    vib, las = head.technical()
    return np.sqrt(np.asarray(white, float) ** 2 + head.sigma() ** 2 + vib**2 + las**2)


def _weighted_gram(J, w):
    """``J diag(w_c) J^T`` per configuration: J (n, 3, E), w (n, E) -> (n, 3, 3)."""
    return (J * w[:, None, :]) @ np.swapaxes(J, 1, 2)


def _contrast_ratio(head, omega, array, n0=None):
    """``C / C0`` of each element at ``omega`` (n, 3), or at each element's own window mean (n, E, 3), -> (n, E).

    An error naming ``atom_head`` where the fringe is washed out (``C / C0 <`` :data:`WASHED_OUT`); ``n0``: the
    index of the first sample of a run's chunk (the message names the sample), else the configurations'.
    """
    omega = np.asarray(omega, float)
    ratio = head.contrast_at(omega, array.directions) / head.contrast
    if ratio.min() < WASHED_OUT:
        i = np.unravel_index(np.argmin(ratio), ratio.shape)
        w = omega[i] if omega.ndim == 3 else omega[i[0]]
        where = f"at sample {n0 + i[0]}" if n0 is not None else f"at configuration {i[0]}"
        raise InputError("atom_head", f"the rotation washes the fringe out: omega = {np.array2string(w, precision=4)} "
                         f"rad/s {where} leaves C/C0 = {ratio[i]:.3g} (< {WASHED_OUT:g}) on element {i[1]}; the "
                         f"contrast falls by 1/e at {head.contrast_rate():.4g} rad/s across the axis (a colder cloud, "
                         "a shorter T or a slower rotation)")
    return ratio


def window_second_derivative(array, omega, alpha, gravity=None):
    """``d^2 y_e / dt^2`` of the nominal elements at configurations ``omega, alpha`` (the angular jerk neglected).

    ``W = [alpha]x + [omega]x^2`` with ``d omega/dt = alpha`` constant: ``d^2 W/dt^2 = 2 [alpha]x^2``; gravity
    seen in the body frame turns with it, ``g' = g x omega``, ``g'' = g' x omega + g x alpha``, and the specific
    force is ``s = sf - g``.

    Parameters
    ----------
    array : errbudget.Array
    omega, alpha : ndarray, shape (n, 3)
        rad/s, rad/s^2.
    gravity : ndarray, shape (3,), optional
        The gravity in the body frame at the configuration, m/s^2.

    Returns
    -------
    ndarray, shape (n, E)
        m/s^4.
    """
    from ...model.kinematics import skew

    A = skew(np.asarray(alpha, float))  # (n, 3, 3)
    Wdd = 2.0 * A @ A
    fdd = np.einsum("nij,ej->nei", Wdd, array.positions)
    if gravity is not None:
        g = np.broadcast_to(np.asarray(gravity, float), np.shape(omega))
        gd = np.cross(g, omega)
        sdd = -(np.cross(gd, omega) + np.cross(g, alpha))
        fdd = fdd + sdd[:, None, :]
    return np.einsum("nei,ei->ne", fdd, array.directions)


def atom_of(values):
    """The :class:`~errbudget.model.atom.AtomHead` of a static draw, or None (no atom heads).

    Parameters
    ----------
    values : dict
        A static draw (:meth:`errbudget.SensorErrors.realize`).
    """
    return values.get("atom_head")


class _AtomHead(NoBlock):
    name, kind, per, dim = "atom_head", "static", "element", 0
    stage, in_formula = "transfer", False
    params = (Param("atom_head", None, "AtomHead or dict, optional",
                    "Every element a light-pulse atom interferometer (:class:`errbudget.model.atom.AtomHead`, or a "
                    "dict of its parameters: ``T``, ``tau``, ``species``, ``k_eff``, ``cycle`` or ``dead_time``, "
                    "``atoms``, ``contrast``, ``temperature`` or ``sigma_v``, ``velocity``, ``set_point``, "
                    "``hybrid``, ``hybrid_gain``, ``unwrap``, ``order``, ``vibration_psd``, ``laser_phase_psd``), "
                    "read once per cycle ``dt``. Default None: ideal instantaneous accelerometers.", _check_head),)
    config_keys = (ConfigKey("atom_head", "", None, "every element an atom interferometer: a table {T, tau, species, "
                             "k_eff, cycle | dead_time, atoms, contrast, temperature | sigma_v, velocity, set_point, "
                             "hybrid, hybrid_gain, unwrap, order, vibration_psd, laser_phase_psd}",
                             '{ T = "14 ms", atoms = 1e5, temperature = "2 uK" }'),)

    _UNITS = {"T": "time", "tau": "time", "cycle": "time", "dead_time": "time", "k_eff": None, "atoms": None,
              "contrast": None, "temperature": "temperature", "sigma_v": "velocity", "set_point": "acceleration",
              "hybrid_gain": None, "order": None, "vibration_psd": None, "laser_phase_psd": None}

    def active(self, errors):
        return errors.atom_head is not None

    def realize(self, errors, array, rng, worst_axis=None, members=None):
        head = errors.atom_head
        if head is None:
            return {}
        v = head.velocity
        if v.ndim == 2 and v.shape != (array.n_sensors, 3):
            raise InputError("atom_head velocity", f"expected one velocity (3,) or one per head ({array.n_sensors}, "
                             f"3), got shape {v.shape}", "m/s")
        sp = np.asarray(head.set_point)
        if sp.ndim == 1 and sp.shape != (array.n_elements,):
            raise InputError("atom_head set_point", f"expected one set point or {array.n_elements} (one per "
                             f"element), got {sp.size}", "m/s^2")
        return {"atom_head": head}

    def window_curvature(self, values):
        head = atom_of(values)
        if head is None:
            return 0.0
        return 0.5 * response_moment(head.T, head.tau) / head.scale  # (1/2) int t^2 f dt / S: T^2 / 12, short pulses

    def transfer(self, values):
        head = atom_of(values)
        if head is None:
            return None
        from ..transfer import WindowTransfer

        return WindowTransfer.atom(head.T, head.tau, head.order)

    def check_dt(self, errors, dt):
        head = errors.atom_head
        if head is None:
            return 0.0
        head.check_cycle(dt)
        return head.window

    def moments(self, errors, values, J, ctx):
        head = atom_of(values)
        if head is None:
            return []
        arr = ctx["array"]
        g = None if errors.gravity is None else np.asarray(errors.gravity, float)
        dy = self.window_curvature(values) * window_second_derivative(arr, ctx["omega"], ctx["alpha"], g)
        cov, mean = systematic(ctx["blocks"]["noise"], dy)
        ctx["assumptions"].append("atom heads: the window average taken as the sample at its centre, to second order "
                                  "in the window (T^2/12 d^2y/dt^2 for short pulses), the angular jerk neglected; "
                                  "along a trajectory see trajectory_allan")
        return [budget_row(self.name, "window average read as an instantaneous sample", head.window, "s",
                           "systematic", cov, mean)]

    def from_config(self, table, array, where):
        if "atom_head" not in table:
            return {}
        from .params import cfg_choice, cfg_number, cfg_quantity, cfg_vector

        t = table["atom_head"]
        lab = f"{where} atom_head"
        if not isinstance(t, dict):
            raise InputError(lab, f"expected a table of the head's parameters, got {t!r:.60}")
        from ..atom import SPECIES, AtomHead

        kw = {}
        for key, value in t.items():
            k = f"{lab} {key}"
            if key not in AtomHead.KEYS:
                raise InputError(k, f"unknown key; expected one of {', '.join(AtomHead.KEYS)}")
            if key == "species":
                kw[key] = cfg_choice(value, k, tuple(SPECIES))
            elif key in _FLAGS:  # the head's true/false keys
                if not isinstance(value, bool):
                    raise InputError(k, f"expected true or false, got {value!r:.60}")
                kw[key] = value
            elif key == "order":
                if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                    raise InputError(k, f"expected an integer >= 1, got {value!r:.60}")
                kw[key] = value
            elif key == "velocity":
                if isinstance(value, list) and value and isinstance(value[0], list):
                    kw[key] = np.array([cfg_vector(v, k) for v in value])
                else:
                    kw[key] = cfg_vector(value, k)
            elif key == "set_point":
                kw[key] = cfg_quantity(value, k, "acceleration", per=array.n_elements, of=array.name, minimum=None)
            elif self._UNITS[key] is not None:
                kw[key] = cfg_quantity(value, k, self._UNITS[key], minimum=None)
            else:
                kw[key] = cfg_number(value, k, minimum=None)
        try:
            return {"atom_head": _check_head(kw)}
        except InputError as exc:
            raise InputError(f"{where} {exc.parameter}", exc.message, exc.unit) from None

    def describe(self, errors):
        h = errors.atom_head
        if h is None:
            return None
        kind = "hybrid atom heads" if h.hybrid else "atom heads"
        return (f"{kind} ({h.species.name}, T {h.T * 1e3:.4g} ms, a_max {h.a_max:.3g} m/s^2"
                + (f", {h.atoms:.3g} atoms" if h.atoms is not None else "") + ")")


class _Projection(NoBlock):
    name, kind, per, dim, process_stream = "projection_noise", "process", "element", 0, 8
    stage, in_formula = "additive", False  # no symbols: its rows and Allan terms go through the readings' block
    #: the process scales its draws by the contrast of the window-mean angular velocity (stage 4 reads omega_bar)
    reads_rotation = True
    atom_part = True

    def active(self, errors):
        return errors.atom_head is not None and errors.atom_head.atoms is not None

    def process(self, values, array, dt, rng):
        head = atom_of(values)
        if head is None or head.atoms is None:
            return None
        E = array.n_elements
        sigma0 = head.sigma()
        lossy = head.spread > 0

        def draw(n0, m):
            return rng.standard_normal((m, E))

        def value(n0, m, z, omega_bar=None):
            if lossy and omega_bar is not None:  # (m, E, 3): sigma_0 C0 / C(omega_bar)
                z *= sigma0 / _contrast_ratio(head, omega_bar, array, n0)
            else:
                z *= sigma0
            return z

        return draw, value

    def noise_scale(self, values, array, omega):
        head = atom_of(values)
        if head is None or head.atoms is None:
            return None
        return np.full(array.n_elements, head.sigma()), 1.0 / _contrast_ratio(head, omega, array)

    def marginal(self, values, array, duration, rng, omega=None):
        """One shot of every member (an ensemble at a constant rotation ``omega``, (3,) rad/s: its contrast)."""
        head = atom_of(values)
        if head is None or head.atoms is None:
            return None
        n = values["sigma"].shape[0] if values.get("sigma") is not None and np.ndim(values["sigma"]) == 2 else 1
        ratio = np.ones((1, array.n_elements)) if omega is None else _contrast_ratio(head, np.reshape(omega, (1, 3)),
                                                                                       array)
        return head.sigma() / ratio * rng.standard_normal((n, array.n_elements))

    def moments(self, errors, values, J, ctx):
        head = atom_of(values)
        if head is None or head.atoms is None:
            return []
        ratio = _contrast_ratio(head, ctx["omega"], ctx["array"])
        var = (head.sigma() / ratio) ** 2 / ctx["average"]  # (n, E)
        label = "projection noise" + (f" (mean of {ctx['average']} shots)" if ctx["average"] > 1 else " (one shot)")
        if head.spread > 0:
            label += f", contrast {ratio.min() * head.contrast:.3g}..{ratio.max() * head.contrast:.3g}"
        Jn = ctx["blocks"]["noise"]
        return [budget_row(self.name, label, head.sigma(), "m/s^2", "random", _weighted_gram(Jn, var),
                           np.zeros(Jn.shape[:1] + (3,)))]

    def allan_terms(self, errors, values, J, ctx):
        from ..noise import White

        head = atom_of(values)
        if head is None or head.atoms is None:
            return []
        omega = ctx.get("omega")
        ratio = np.ones((len(J), ctx["array"].n_elements)) if omega is None else \
            _contrast_ratio(head, omega, ctx["array"])
        n2 = (head.sigma() / ratio) ** 2 * ctx["dt"]  # IEEE 952's N^2 of one shot per cycle dt
        return [{"source": self.name, "process": "white", "label": self.describe(errors), "model": White(),
                 "gains": _weighted_gram(J, n2)}]

    def describe(self, errors):
        if not self.active(errors):
            return None
        h = errors.atom_head
        return f"projection noise {h.sigma():.3g} m/s^2 per shot at rest"


class _Coriolis(NoBlock):
    name, kind, per, dim = "coriolis", "static", "head", 0
    stage = "force"
    in_formula = False

    def active(self, errors):
        return errors.atom_head is not None and bool(np.any(errors.atom_head.velocity != 0))

    def rotation_terms(self, values, array, omega_bar):
        """The Coriolis bias of each element, ``d_e . 2 omega_bar x v_h``, m/s^2 (m, E), or None.

        Parameters
        ----------
        values : dict
            The static draw.
        array : errbudget.Array
        omega_bar : ndarray, shape (m, E, 3)
            The window-mean angular velocity each element sees, rad/s.
        """
        head = atom_of(values)
        if head is None or not np.any(head.velocity != 0):
            return None
        v = head.velocity if head.velocity.ndim == 1 else head.velocity[array.sensor]  # (3,) or (E, 3)
        return np.einsum("mei,ei->me", 2.0 * np.cross(omega_bar, v), array.directions)

    def moments(self, errors, values, J, ctx):
        arr = ctx["array"]
        w = np.asarray(ctx["omega"], float)
        dy = self.rotation_terms(values, arr, np.broadcast_to(w[:, None, :], (len(w), arr.n_elements, 3)))
        if dy is None:
            return []
        cov, mean = systematic(ctx["blocks"]["noise"], dy)
        v = np.atleast_2d(atom_of(values).velocity)
        return [budget_row(self.name, "Coriolis bias 2 Omega x v of the clouds' mean velocity",
                           float(np.max(np.linalg.norm(v, axis=1))), "m/s", "systematic", cov, mean)]

    def describe(self, errors):
        if not self.active(errors):
            return None
        return f"cloud velocity up to {np.max(np.linalg.norm(np.atleast_2d(errors.atom_head.velocity), axis=-1)):.3g} m/s"


#: the records of atom-interferometer heads
ATOM_HEAD = _AtomHead()
PROJECTION_NOISE = _Projection()
CORIOLIS = _Coriolis()
