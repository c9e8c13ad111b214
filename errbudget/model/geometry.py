"""Accelerometer arrays: sensing elements, standard layouts and observability.

An :class:`Array` is a set of single-axis sensing elements. Element ``e`` sits at
position ``r_e`` (m, body frame), senses along the unit direction ``d_e`` and belongs
to sensor head ``sensor[e]``; a three-axis sensor (a *triad*) is three elements at one
position along the body axes.  Error sources that belong to a physical head (bias
drift, position error, misalignment) act per sensor head.

The noiseless reading of element ``e`` is (package convention, :mod:`errbudget`)

.. math::  y_e = d_e^T (s + W r_e) = G_e\\, x, \\qquad
           x = [\\mathrm{vec}(W);\\ s] \\in \\mathbb{R}^{12},

with ``vec`` row-major (``x[3 j + k] = W[j, k]``, ``x[9:] = s``) and the design row
``G_e = [d_e \\otimes r_e,\\ d_e]``.  Least squares gives ``x = G^+ y``; for triads this
is the DESIGN formula ``[W | s] = Y R_b^T (R_b R_b^T)^{-1}`` with ``R_b = [r; 1]``.

Two kinds of array are accepted:

``'full'``
    ``G`` has rank 12: W and s are observed linearly (four or more non-coplanar
    triads, or enough single-axis elements).
``'offdiag'``
    ``G`` has rank 9 and only the diagonal of W is unobserved, as in the nine
    single-axis layout of Padgaonkar et al. (1975): the off-diagonal entries give
    ``omega_i omega_j`` and alpha, the diagonal of ``omega omega^T`` follows by rank-one
    completion (:mod:`errbudget.estimation.w_estimators`).

Any other rank raises a ValueError that names the rank found and the rank needed.

Conditioning
------------
Rank is not enough: triads at ``(0,0,0), (1,0,0), (0,1,0), (1,1,h)`` have rank 12 for
every ``h > 0``, but their least-squares map amplifies the readings' noise as ``1/h``.
The array computes the condition number ``cond`` of its *scaled* design ``G_s`` (the
positions divided by the array's extent ``rho = max |r_e|``, so that ``cond`` depends on
the shape of the layout, not on its size or unit; in ``'offdiag'`` mode over the nine
observed columns) and keeps it as :attr:`Array.condition`. For white noise ``sigma``
per reading the least-squares error of W is at most ``cond sigma / (s_1 rho)``
(``s_1`` the largest singular value of ``G_s``, between 1 and ``sqrt(E)``), so ``cond``
is the factor by which a layout amplifies the noise compared with an ideally
conditioned one of the same extent: about 1 for the tetrahedron and the cube, 4.8
for the paper's layout, 3.7 for the nine single-axis layout, at most 14 for
:meth:`Array.random_triads`.

- ``cond >`` :data:`COND_WARN` (1e3): an :class:`IllConditionedArrayWarning`; the noise
  on W is amplified more than 200 times compared with the paper's layout of the
  same extent.
- ``cond >`` :data:`COND_MAX` (1e8): refused (ValueError naming ``positions`` and
  giving ``cond``). With the paper's sensors (4.4e-5 m/s^2) at ``rho = 1`` m the
  noise on W would exceed 4e3 1/s^2, i.e. |omega|^2 for any |omega| below 60 rad/s,
  and the least-squares map keeps only 8 of the 16 digits of the readings. (The
  rank test alone let such arrays through up to ``cond ~ 5e10``.)

The least-squares map :attr:`Array.pinv` is computed from ``G_s`` and rescaled
(``pinv(G) = D^-1 pinv(G_s)``, ``G = G_s D``), so it is right at any size: computed on
``G`` itself its W columns (of size ``rho``) would fall below the SVD's cut-off for
``rho <~ 1e-13`` m and the noise would be dropped. The array's extent must lie in
:data:`EXTENT_RANGE` (1e-50 .. 1e50 m), where readings ``W r`` of any accepted motion
(:data:`errbudget.model.motion.OMEGA_RANGE`) and the map ``~ 1/rho`` stay far from
float underflow and overflow.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from ..errors import IllConditionedArrayWarning, InputError, InputTypeError
from .._validate import as_array, as_bool, as_float, as_int, as_positive

__all__ = ["Array", "check_array", "design_rows", "model_rows", "N_UNKNOWNS", "COND_WARN", "COND_MAX",
           "EXTENT_RANGE", "IllConditionedArrayWarning"]

N_UNKNOWNS = 12  # 9 entries of W and 3 of s
_DIAG = np.array([0, 4, 8])  # indices of W's diagonal in x
COND_WARN = 1e3  #: condition number of the scaled design above which an array warns (module docstring)
COND_MAX = 1e8  #: condition number of the scaled design above which an array is refused
EXTENT_RANGE = (1e-50, 1e50)  #: accepted range of an array's extent max |r_e|, m


def _size(value, name, extent_per_unit=1.0):
    """A size parameter (m, > 0; or a length with its unit, ``'8.66 cm'`` or a pint Quantity, read by
    :func:`errbudget.units.to_si`) whose layout's extent ``value * extent_per_unit`` lies in :data:`EXTENT_RANGE`
    (the error names the parameter, not the positions it makes)."""
    if isinstance(value, str) or hasattr(value, "units"):  # a quantity: as the configuration reads it
        from ..units import to_si

        value = to_si(value, "length", name, strictly_positive=True)
    value = as_positive(value, name, "m")
    lo, hi = EXTENT_RANGE
    if not lo <= value * extent_per_unit <= hi:
        raise InputError(name, f"{value:.3g} m gives an array extent of {value * extent_per_unit:.3g} m, outside "
                         f"the accepted range [{lo:g}, {hi:g}] m")
    return value




def check_array(array):
    """Raise TypeError unless ``array`` is an :class:`Array` (the one check every entry point makes).

    Parameters
    ----------
    array : object

    Returns
    -------
    Array
        ``array`` itself.
    """
    if not isinstance(array, Array):
        raise InputTypeError("array", f"expected an errbudget.Array, got {type(array).__name__}")
    return array


def model_rows(positions, directions, omega):
    """``[J H]``: derivatives of single-axis readings with respect to (omega, alpha, s).

    ``y_e = d_e^T [omega]x^2 r_e + alpha . (r_e x d_e) + d_e . s`` (package convention),
    so ``J_e = (omega . r_e) d_e + (d_e . omega) r_e - 2 (d_e . r_e) omega`` and
    ``H_e = [(r_e x d_e)^T, d_e^T]``: the rows of the Fisher information in
    :mod:`errbudget.analysis.design` (Skog et al. 2016).

    Parameters
    ----------
    positions, directions : ndarray, shape (E, 3)
        m; unit sensing directions.
    omega : array_like, shape (3,) or (n, 3)
        rad/s.

    Returns
    -------
    ndarray, shape (E, 9) or (n, E, 9)
        Columns: d y / d omega (m/s^2 per rad/s), d y / d alpha (m), d y / d s (1).
    """
    r, d = np.asarray(positions, float), np.asarray(directions, float)
    w = np.asarray(omega, float)
    dr = np.sum(d * r, axis=1)
    J = (w @ r.T)[..., None] * d + (w @ d.T)[..., None] * r - 2 * dr[:, None] * w[..., None, :]
    H = np.concatenate([np.cross(r, d), d], axis=1)
    return np.concatenate([J, np.broadcast_to(H, J.shape[:-1] + (6,))], axis=-1)


def design_rows(positions, directions):
    """Design matrix rows ``G_e = [d_e (x) r_e, d_e]`` of single-axis elements.

    Parameters
    ----------
    positions : ndarray, shape (..., E, 3)
        Element positions, m.
    directions : ndarray, shape (..., E, 3)
        Sensing directions (unit vectors, dimensionless).

    Returns
    -------
    ndarray, shape (..., E, 12)
        ``y = G x`` with ``x = [vec(W) row-major; s]``: W entries in m (per 1/s^2),
        s entries dimensionless.
    """
    d = np.asarray(directions, dtype=float)
    r = np.asarray(positions, dtype=float)
    d, r = np.broadcast_arrays(d, r)
    kron = (d[..., :, None] * r[..., None, :]).reshape(d.shape[:-1] + (9,))
    return np.concatenate([kron, d], axis=-1)


@dataclass(frozen=True, eq=False)
class Array:
    """An array of single-axis accelerometer elements.

    Parameters
    ----------
    positions : array_like, shape (E, 3)
        Position of each element in the body frame, m.
    directions : array_like, shape (E, 3)
        Sensing direction of each element; normalised to unit length.
    sensor : array_like of int, shape (E,), optional
        Sensor head of each element (``0 .. S-1``); elements of one head must share a
        position. Default: every element is its own head.
    name : str, optional
        A label used in summaries.
    nonlinear : bool, optional
        Accept an array whose readings do not determine W linearly but do determine
        (omega, alpha, s) (full-rank Fisher information at generic omega): mode
        ``'nonlinear'``, usable with the maximum-likelihood estimator only.

    Raises
    ------
    ValueError
        On non-finite or wrong-shaped input, a zero direction, a head whose elements
        are at different positions (to 1e-12 of the array's extent), an extent outside
        :data:`EXTENT_RANGE`, an array that does not observe omega (the message names
        the rank found and the rank needed), or a scaled design whose condition number
        exceeds :data:`COND_MAX` (named ``positions``, with the figure).
    TypeError
        A ``name`` that is not a string, a ``nonlinear`` that is not a bool.

    Warns
    -----
    IllConditionedArrayWarning
        If the condition number exceeds :data:`COND_WARN`.

    Examples
    --------
    >>> arr = Array.paper(1.0)
    >>> arr.n_elements, arr.n_sensors, arr.mode
    (12, 4, 'full')
    """

    positions: np.ndarray
    directions: np.ndarray
    sensor: np.ndarray = None
    name: str = "array"
    nonlinear: bool = False
    # derived, filled in __post_init__
    design: np.ndarray = field(init=False, repr=False)
    mode: str = field(init=False)
    _condition: float = field(init=False, repr=False)
    _pinv: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        if not isinstance(self.name, str):
            raise InputTypeError("name", f"expected a string, got {type(self.name).__name__}")
        nonlinear = as_bool(self.nonlinear, "nonlinear")
        pos, scale = _checked_positions(self.positions)
        dirs = _unit_directions(self.directions, pos.shape[0])
        sensor = _checked_sensor(self.sensor, pos, scale)
        G = design_rows(pos, dirs)
        mode, cond, pinv = _least_squares_map(pos, dirs, G, scale, nonlinear)
        if cond > COND_MAX and mode != "nonlinear":
            raise InputError("positions", f"the array is ill-conditioned, cond = {cond:.3g} (scaled design; limit "
                             f"{COND_MAX:g}): its least-squares map would amplify the readings' noise {cond:.2g} "
                             "times. Move the sensors off the near-degenerate plane or line")
        if cond > COND_WARN and mode != "nonlinear":
            warnings.warn(f"positions: the array {self.name!r} is ill-conditioned, cond = {cond:.3g} (scaled design; "
                          f"warning above {COND_WARN:g}): it amplifies the readings' noise {cond:.2g} times",
                          IllConditionedArrayWarning, stacklevel=3)
        object.__setattr__(self, "nonlinear", nonlinear)
        object.__setattr__(self, "_condition", cond)
        object.__setattr__(self, "positions", pos)
        object.__setattr__(self, "directions", dirs)
        object.__setattr__(self, "sensor", sensor.astype(np.int64))
        object.__setattr__(self, "design", G)
        object.__setattr__(self, "mode", mode)
        object.__setattr__(self, "_pinv", pinv)

    # ------------------------------------------------------------------ sizes
    @property
    def n_elements(self) -> int:
        """Number of single-axis sensing elements E."""
        return len(self.positions)

    @property
    def n_sensors(self) -> int:
        """Number of sensor heads S."""
        return int(self.sensor.max()) + 1

    @property
    def sensor_positions(self) -> np.ndarray:
        """Position of each sensor head, shape (S, 3), m."""
        out = np.empty((self.n_sensors, 3))
        out[self.sensor] = self.positions
        return out

    @property
    def size(self) -> float:
        """Largest distance of a sensor from the array's centroid, m."""
        p = self.sensor_positions
        return float(np.linalg.norm(p - p.mean(axis=0), axis=1).max())

    @property
    def condition(self) -> float:
        """Condition number of the scaled design (module docstring; ``inf`` in mode ``'nonlinear'``,
        which has no linear map)."""
        return self._condition

    @property
    def pinv(self) -> np.ndarray:
        """The least-squares map ``x = pinv @ y``, shape (12, E) (zero rows for unobserved x)."""
        return self._pinv

    # --------------------------------------------------------------- mapping
    def readings(self, W, s=None):
        """Noiseless readings of every element.

        Parameters
        ----------
        W : array_like, shape (3, 3) or (n, 3, 3)
            1/s^2, package convention.
        s : array_like, shape (3,) or (n, 3), optional
            Specific force at the body origin, m/s^2 (default zero).

        Returns
        -------
        ndarray, shape (E,) or (n, E)
            m/s^2.
        """
        W = as_array(W, "W", ndim=(2, 3))
        if W.shape[-2:] != (3, 3):
            raise InputError("W", f"expected shape (3, 3) or (n, 3, 3), got {W.shape}")
        s = np.zeros(W.shape[:-2] + (3,)) if s is None else as_array(s, "s")
        if s.shape not in ((3,), W.shape[:-2] + (3,)):
            raise InputError("s", f"expected shape (3,){'' if W.ndim == 2 else f' or {W.shape[:-2] + (3,)}'}, "
                             f"got {s.shape}")
        x = np.concatenate([W.reshape(W.shape[:-2] + (9,)), np.broadcast_to(s, W.shape[:-2] + (3,))], axis=-1)
        return x @ self.design.T

    def fit_W(self, readings):
        """Least-squares estimate of W and s from readings.

        Parameters
        ----------
        readings : array_like, shape (E,) or (n, E)
            m/s^2, one column per element.

        Returns
        -------
        W : ndarray, shape (3, 3) or (n, 3, 3)
            1/s^2. In ``'offdiag'`` mode the (unobserved) diagonal is zero; in
            ``'nonlinear'`` mode W is not observed and this raises ValueError.
        s : ndarray, shape (3,) or (n, 3)
            m/s^2.
        """
        if self.mode == "nonlinear":
            raise InputError("array", "mode 'nonlinear' does not observe W linearly; use estimator 'ml'")
        y = as_array(readings, "readings", ndim=(1, 2))
        if y.shape[-1] != self.n_elements:
            raise InputError("readings", f"expected last axis of length {self.n_elements} (elements), got {y.shape}")
        x = y @ self._pinv.T
        return x[..., :9].reshape(x.shape[:-1] + (3, 3)), x[..., 9:]

    # ---------------------------------------------------------- constructors
    @classmethod
    def triads(cls, positions, name="triads"):
        """Three-axis sensors aligned with the body axes.

        Parameters
        ----------
        positions : array_like, shape (S, 3)
            Position of each three-axis sensor, m.
        name : str, optional

        Returns
        -------
        Array
            ``3 S`` elements; element ``3 k + i`` of sensor ``k`` senses along axis ``i``.
        """
        p = as_array(positions, "positions", ndim=2)
        if p.shape[1] != 3:
            raise InputError("positions", f"expected shape (S, 3), got {p.shape}")
        S = len(p)
        return cls(np.repeat(p, 3, axis=0), np.tile(np.eye(3), (S, 1)), np.repeat(np.arange(S), 3), name)

    @classmethod
    def paper(cls, l=1.0):
        """The seed paper's layout: a triad at the origin and one at ``l`` on each axis.

        Parameters
        ----------
        l : float or str
            Separation, m (> 0; the extent l within :data:`EXTENT_RANGE`), or a length
            with its unit (``'10 cm'``, a pint Quantity).
        """
        l = _size(l, "l")
        return cls.triads(np.vstack([np.zeros(3), l * np.eye(3)]), name=f"paper(l={l:g} m)")

    @classmethod
    def tetrahedron(cls, radius=1.0):
        """Four triads at the vertices of a regular tetrahedron centred on the origin.

        Parameters
        ----------
        radius : float or str
            Distance of each vertex from the centre, m (> 0; the extent R/sqrt(3) within
            :data:`EXTENT_RANGE`), or a length with its unit (``'5 cm'``, a pint Quantity).
        """
        R = _size(radius, "radius", 1 / np.sqrt(3))
        v = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]]) / np.sqrt(3)
        return cls.triads(R * v, name=f"tetrahedron(R={R:g} m)")

    @classmethod
    def octahedron(cls, radius=1.0):
        """Six triads at the vertices of a regular octahedron (``+-R`` on each axis).

        Parameters
        ----------
        radius : float or str
            R, m (> 0; within :data:`EXTENT_RANGE`), or a length with its unit (``'5 cm'``, a
            pint Quantity).
        """
        R = _size(radius, "radius")
        return cls.triads(R * np.vstack([np.eye(3), -np.eye(3)]), name=f"octahedron(R={R:g} m)")

    @classmethod
    def cube(cls, radius=1.0):
        """Eight triads at the vertices of a cube with circumradius ``R``.

        Parameters
        ----------
        radius : float or str
            R, m (> 0; the extent R/sqrt(3) within :data:`EXTENT_RANGE`), or a length with its
            unit (``'8.66 cm'``, a pint Quantity).
        """
        R = _size(radius, "radius", 1 / np.sqrt(3))
        v = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)]) / np.sqrt(3)
        return cls.triads(R * v, name=f"cube(R={R:g} m)")

    @classmethod
    def nine_single_axis(cls, l=1.0):
        """Nine single-axis accelerometers in the 3-2-2-2 layout of Padgaonkar et al.

        A triad at the origin measures s; at ``l e_x`` two elements sense along y and z,
        at ``l e_y`` along x and z, at ``l e_z`` along x and y (Padgaonkar, King and
        Krieger, J. Appl. Mech. 42, 552 (1975); the nine-accelerometer idea of Schuler
        1967).  They give the six off-diagonal entries of W: mode ``'offdiag'``.

        Parameters
        ----------
        l : float or str
            Separation, m (> 0; within :data:`EXTENT_RANGE`), or a length with its unit
            (``'10 cm'``, a pint Quantity).
        """
        l = _size(l, "l")
        e = np.eye(3)
        pos = [np.zeros(3)] * 3
        dirs = [e[0], e[1], e[2]]
        for k in range(3):
            for j in range(3):
                if j != k:
                    pos.append(l * e[k])
                    dirs.append(e[j])
        sensor = [0, 0, 0, 1, 1, 2, 2, 3, 3]
        return cls(np.array(pos), np.array(dirs), np.array(sensor), name=f"nine single-axis(l={l:g} m)")

    @classmethod
    def random_triads(cls, rng, n_min=4, n_max=12, size=1.0, flatness=0.2):
        """A random non-degenerate array of triads, for tests and studies.

        Parameters
        ----------
        rng : numpy.random.Generator
        n_min, n_max : int
            Number of triads, drawn uniformly in [n_min, n_max] (4 <= n_min <= n_max <= 10000).
        size : float
            Positions uniform in the cube [-size, size]^3, m (1e-49 .. 1e50, so that the
            draw's extent lies in :data:`EXTENT_RANGE`).
        flatness : float
            Redraw until the smallest singular value of the centred positions is at
            least this fraction of the largest (well off any plane); in [0, 0.9].

        Raises
        ------
        ValueError
            Bad counts, size or flatness (named); no draw passing in 10000 tries.
        TypeError
            ``rng`` not a ``numpy.random.Generator``.
        """
        if not isinstance(rng, np.random.Generator):
            raise InputTypeError("rng", f"expected a numpy.random.Generator, got {type(rng).__name__}")
        n_min = as_int(n_min, "n_min", minimum=4, maximum=10_000)
        n_max = as_int(n_max, "n_max", minimum=n_min, maximum=10_000)
        size = as_positive(size, "size", "m")
        if not 10 * EXTENT_RANGE[0] <= size <= EXTENT_RANGE[1]:
            raise InputError("size", f"expected {10 * EXTENT_RANGE[0]:g} .. {EXTENT_RANGE[1]:g} m (the drawn "
                             f"array's extent must lie in [{EXTENT_RANGE[0]:g}, {EXTENT_RANGE[1]:g}] m), got {size:g}")
        flatness = as_float(flatness, "flatness")
        if not 0 <= flatness <= 0.9:
            raise InputError("flatness", f"expected a fraction in [0, 0.9], got {flatness!r}")
        for _ in range(10_000):
            S = int(rng.integers(n_min, n_max + 1))
            pos = rng.uniform(-size, size, size=(S, 3))
            sv = np.linalg.svd(pos - pos.mean(axis=0), compute_uv=False)
            if sv[-1] > flatness * sv[0]:
                return cls.triads(pos, name=f"random {S} triads")
        raise InputError("flatness", f"no random array of {n_min}..{n_max} triads as flat as {flatness:g} in 10000 "
                         "draws")

    # ------------------------------------------------------------------- I/O
    def to_dict(self):
        """A plain-data description (lists), for TOML/JSON/npz files."""
        return {
            "name": self.name,
            "positions": self.positions.tolist(),
            "directions": self.directions.tolist(),
            "sensor": self.sensor.tolist(),
            "nonlinear": self.nonlinear,
        }

    @classmethod
    def from_dict(cls, d):
        """Inverse of :meth:`to_dict`.

        Parameters
        ----------
        d : dict
            ``positions``, ``directions`` (lists of rows), optional ``sensor``, ``name``,
            ``nonlinear`` (a bool).
        """
        if not isinstance(d, dict):
            raise InputTypeError("d", f"expected a dict, got {type(d).__name__}")
        missing = [k for k in ("positions", "directions") if k not in d]
        if missing:
            raise InputError("d", f"missing key {missing[0]!r} (an array needs 'positions' and 'directions')")
        sensor = np.asarray(d["sensor"]) if d.get("sensor") is not None else None
        return cls(d["positions"], d["directions"], sensor, d.get("name", "array"), d.get("nonlinear", False))

    def __repr__(self):
        return f"Array({self.name!r}: {self.n_sensors} sensors, {self.n_elements} elements, mode={self.mode!r})"


def _checked_positions(positions):
    """``(pos, scale)``: the positions (m, shape (E, 3)) and the array's extent ``max |r|`` (m), checked."""
    pos = as_array(positions, "positions", ndim=2)
    if pos.shape[1] != 3 or pos.shape[0] == 0:
        raise InputError("positions", f"expected shape (E, 3) with E >= 1, got {pos.shape}")
    scale = float(np.abs(pos).max())
    if not EXTENT_RANGE[0] <= scale <= EXTENT_RANGE[1]:
        raise InputError("positions", f"the array's extent max |r| = {scale:.3g} m is outside the accepted range "
                         f"[{EXTENT_RANGE[0]:g}, {EXTENT_RANGE[1]:g}] m")
    return pos, scale


def _unit_directions(directions, n):
    """The sensing directions (shape (n, 3)) as unit vectors; a ValueError naming ``directions`` for a zero one."""
    dirs = as_array(directions, "directions", shape=(n, 3))
    with np.errstate(over="ignore"):
        norms = np.linalg.norm(dirs, axis=1)
    big = ~np.isfinite(norms)  # a row of 1e300s, whose squares overflow: a direction at any scale, so the
    if np.any(big):  # row over its largest entry first (not a zero norm, rank 0)
        dirs = dirs.copy()
        dirs[big] /= np.abs(dirs[big]).max(axis=1)[:, None]
        norms[big] = np.linalg.norm(dirs[big], axis=1)
    if np.any(norms < 1e-12):
        raise InputError("directions", f"element {int(np.argmin(norms))} has a zero sensing direction")
    return dirs / norms[:, None]


def _checked_sensor(given, pos, scale):
    """The head index of each element (default one head per element), checked: integers 0..S-1 without gaps, the
    elements of a head at one position (to ``1e-12 scale``)."""
    if given is None:
        sensor = np.arange(len(pos))
    else:
        try:
            sensor = np.asarray(given)
        except ValueError:  # ragged: numpy's 'inhomogeneous shape' message
            raise InputError("sensor", f"expected {len(pos)} integer head indices, got a ragged sequence "
                             f"{given!r:.60}") from None
        if sensor.shape != (len(pos),) or not np.issubdtype(sensor.dtype, np.integer):
            raise InputError("sensor", f"expected {len(pos)} integer head indices, got {sensor!r}")
        uniq = np.unique(sensor)
        if uniq[0] != 0 or uniq[-1] != len(uniq) - 1:
            raise InputError("sensor", f"head indices must be 0..S-1 without gaps, got {uniq.tolist()}")
    for k in np.unique(sensor):
        p = pos[sensor == k]
        if np.ptp(p, axis=0).max() > 1e-12 * scale:
            raise InputError("sensor", f"the elements of head {int(k)} are not at one position")
    return sensor


def _least_squares_map(pos, dirs, G, scale, nonlinear):
    """``(mode, cond, pinv)`` of the design ``G``: ``'full'``, ``'offdiag'`` or ``'nonlinear'``, the scaled
    design's condition number and the least-squares map; a ValueError naming ``array`` for an array that does
    not observe omega."""
    # the scaled design G_s = G D^-1, D = diag(scale (9 times), 1, 1, 1): rank, condition and least-squares
    # map are computed on it (its columns are of one size whatever the array's size)
    Gs = G.copy()
    Gs[:, :9] /= scale
    sv = np.linalg.svd(Gs, compute_uv=False)
    tol = max(Gs.shape) * np.finfo(float).eps * 1e3 * sv[0]
    rank = int(np.sum(sv > tol))
    cond = np.inf
    if rank == N_UNKNOWNS:
        mode = "full"
        cond = float(sv[0] / sv[-1])
        pinv = np.linalg.pinv(Gs)
        pinv[:9] /= scale  # pinv(G) = D^-1 pinv(G_s)
    else:
        rest = np.setdiff1d(np.arange(N_UNKNOWNS), _DIAG)
        diag_zero = np.abs(Gs[:, _DIAG]).max() <= tol
        sv_rest = np.linalg.svd(Gs[:, rest], compute_uv=False)
        rank_rest = int(np.sum(sv_rest > tol))
        if diag_zero and rank_rest == 9:
            mode = "offdiag"
            cond = float(sv_rest[0] / sv_rest[-1])
            pinv = np.zeros((N_UNKNOWNS, len(pos)))
            pinv[rest] = np.linalg.pinv(Gs[:, rest])
            pinv[rest[rest < 9]] /= scale
        elif nonlinear and _observes_nonlinearly(pos, dirs):
            mode = "nonlinear"
            pinv = np.zeros((N_UNKNOWNS, len(pos)))
        else:
            raise InputError(
                "array", f"the readings determine rank {rank} of the 12 unknowns "
                f"(9 of W, 3 of s); omega needs rank 12, or rank 9 with only the diagonal of W "
                f"unobserved (nine single-axis layout). "
                + ("The sensor positions are coplanar or collinear. " if _coplanar(pos) else "")
                + "Add sensors off the plane or change the sensing directions"
                + (", or pass nonlinear=True to accept an array that observes (omega, alpha, s) only "
                   "nonlinearly (estimator 'ml')." if not nonlinear else
                   "; it does not observe (omega, alpha, s) nonlinearly either (Fisher information rank < 9).")
            )
    return mode, cond, pinv


def _observes_nonlinearly(pos, dirs, trials=3):
    """Fisher information of (omega, alpha, s) of rank 9 at random omega (errbudget.design)."""
    if len(pos) < 9:
        return False
    for w in np.random.default_rng(12345).normal(size=(trials, 3)):
        A = model_rows(pos, dirs, w)
        if np.linalg.matrix_rank(A / np.abs(A).max(), tol=1e-9) < 9:
            return False
    return True


def _coplanar(p):
    p = np.asarray(p, dtype=float)
    if len(p) < 4:
        return True
    c = p - p.mean(axis=0)
    sv = np.linalg.svd(c, compute_uv=False)
    return sv[-1] <= 1e-9 * max(sv[0], 1e-300)
