"""A design (or any array) against the standard layouts in the same sphere.

The Cramer-Rao bound on omega does not depend on where an array sits (a shift c of
the array is absorbed by the free specific force, ``s -> s + W c``), so only the size
of the sphere that holds it matters: :func:`compare_layouts` sets an array against the
tetrahedron, octahedron, cube and the paper's layout in its sphere
(:func:`bounding_sphere`), at the same noise and ``|omega|``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError, InputTypeError
from .._validate import as_array, as_positive
from ..model.geometry import Array
from ..model.paper import PAPER_SIGMA
from .cramer_rao import check_sigma
from .design_criteria import Design, omega_directions, rms_bound

__all__ = ["ALREADY_OPTIMAL", "LayoutRow", "bounding_sphere", "compare_layouts", "layouts_text"]

#: a gain (a layout's bound over the optimum's) up to which an array counts as already optimal: the optimiser's
#: own tolerance is about 1e-5, and a 1 % better bound is no reason to rebuild an array
ALREADY_OPTIMAL = 1.01


def bounding_sphere(points):
    """The smallest sphere that holds a set of points (exact, Welzl's algorithm).

    Parameters
    ----------
    points : array_like, shape (n, 3)
        m (n >= 1).

    Returns
    -------
    centre : ndarray, shape (3,)
        m.
    radius : float
        m (0 for one point).

    Examples
    --------
    >>> c, r = bounding_sphere(Array.paper(1.0).sensor_positions)  # origin and l on each axis
    >>> np.round(c, 4).tolist(), round(r**2, 6)  # centre (l/3)(1, 1, 1), radius l sqrt(2/3)
    ([0.3333, 0.3333, 0.3333], 0.666667)
    """
    P = as_array(points, "points", ndim=2)
    if P.shape[1] != 3 or len(P) == 0:
        raise InputError("points", f"expected shape (n, 3) with n >= 1, got {P.shape}")
    P = np.unique(P, axis=0)
    P = P[np.random.default_rng(0).permutation(len(P))]  # the expected linear time; the ball is unique
    scale = float(np.max(np.abs(P - P[0]))) if len(P) > 1 else 0.0
    tol = 1e-12 * scale

    def out(c, r, x):
        return np.linalg.norm(x - c) > r + tol

    def ball2(a, b):
        return (a + b) / 2, float(np.linalg.norm(a - b)) / 2

    def ball3(a, b, c):
        u, v = b - a, c - a
        n = np.cross(u, v)
        nn = float(n @ n)
        if nn <= 1e-24 * float(u @ u) * float(v @ v):  # (nearly) collinear: the farthest pair's ball holds all three
            return max((ball2(a, b), ball2(a, c), ball2(b, c)), key=lambda cr: cr[1])
        centre = a + np.cross(float(u @ u) * v - float(v @ v) * u, n) / (2 * nn)
        return centre, float(np.linalg.norm(centre - a))

    def ball4(a, b, c, d):
        M = 2 * np.array([b - a, c - a, d - a])
        rhs = np.array([b @ b - a @ a, c @ c - a @ a, d @ d - a @ a])
        if abs(np.linalg.det(M)) <= 1e-12 * np.prod(np.linalg.norm(M, axis=1)):  # coplanar: a circle's ball
            cands = [ball3(*t) for t in ((a, b, d), (a, c, d), (b, c, d), (a, b, c))]
            ok = [cr for cr in cands if not any(out(*cr, x) for x in (a, b, c, d))]
            return min(ok or cands, key=lambda cr: cr[1])
        centre = np.linalg.solve(M, rhs)
        return centre, float(np.linalg.norm(centre - a))

    c, r = P[0], 0.0
    for i in range(1, len(P)):
        if out(c, r, P[i]):
            c, r = P[i], 0.0
            for j in range(i):
                if out(c, r, P[j]):
                    c, r = ball2(P[i], P[j])
                    for k in range(j):
                        if out(c, r, P[k]):
                            c, r = ball3(P[i], P[j], P[k])
                            for m in range(k):
                                if out(c, r, P[m]):
                                    c, r = ball4(P[i], P[j], P[k], P[m])
    return np.array(c, dtype=float) + 0.0, float(r)  # + 0.0: no -0.0 in the centre


@dataclass
class LayoutRow:
    """One row of :func:`compare_layouts`.

    Attributes
    ----------
    name : str
        The layout's name (the array's).
    n_sensors : int
        Sensor heads.
    n_elements : int
        Single-axis elements.
    rms_bound_rad_s : float
        Its :func:`rms_bound`, rad/s.
    gain : float
        ``rms_bound_rad_s`` over the design's: how many times larger this layout's
        bound is than the design's (> 1: the design is better; the design's row is 1).
    array : errbudget.Array
        The layout, its sensors within the sphere of the comparison (centred on the
        origin).
    """

    name: str
    n_sensors: int
    n_elements: int
    rms_bound_rad_s: float
    gain: float
    array: Array = None


def _paper_in_sphere(R):
    """The largest paper layout in a sphere of radius R, re-centred on its bounding sphere's centre."""
    l = R * np.sqrt(1.5)  # its smallest bounding sphere: centre (l/3)(1, 1, 1), radius l sqrt(2/3)
    P = np.vstack([np.zeros(3), l * np.eye(3)]) - l / 3
    return Array.triads(P, name=f"paper(l={l:.4g} m)")


def compare_layouts(design_or_array, radius=None, sigma=PAPER_SIGMA, w=1.0, omega=None):
    """A design (or any array) against the standard layouts in the same sphere, in rad/s.

    Rows: the design itself; :meth:`Array.tetrahedron`, :meth:`Array.octahedron` and
    :meth:`Array.cube` of circumradius R (their sensors on the sphere of radius R);
    and the paper's layout (a triad at the origin and one at l on each axis) of the
    largest ``l`` that fits in that sphere: its smallest bounding sphere has centre
    ``(l/3)(1, 1, 1)`` and radius ``l sqrt(2/3)``, so ``l = R sqrt(3/2)`` (1.22 R), the
    array re-centred on that centre (not on its centroid, which would need
    ``R = l sqrt(11)/4``, a smaller l). The bound on omega does not depend on where the
    array sits (a shift c of the array is absorbed by the free specific force,
    ``s -> s + W c``), so only the sphere's size matters. Each row's figure is the
    :func:`rms_bound` at the same ``sigma`` per element and ``|omega|``, over the same
    omega directions; the layouts have their own sensor counts (the bound falls about
    as ``1/sqrt(N)`` with N sensors of one geometry).

    Parameters
    ----------
    design_or_array : Design or errbudget.Array
    radius : float, optional
        R, m (> 0). Default: a design's sphere (``settings['region']``), else the
        smallest sphere that bounds the array's sensors (:func:`bounding_sphere`).
        The array's sensors must fit in a sphere of radius R.
    sigma : float
        White noise per element, m/s^2 (default :data:`errbudget.model.paper.PAPER_SIGMA`, the paper's
        7.6e-5/sqrt(3)).
    w : float
        ``|omega|``, rad/s (> 0).
    omega : {'average', 'worst'} or array_like (3,), optional
        Default: the design's (``settings['omega']``), else ``'average'``.

    Returns
    -------
    list of LayoutRow
        The design first (gain 1), then tetrahedron, octahedron, cube, paper.

    Raises
    ------
    TypeError
        ``design_or_array`` neither a Design nor an Array.
    ValueError
        ``radius`` not > 0, or smaller than the array's bounding sphere; ``sigma``,
        ``w``, ``omega`` as :func:`rms_bound`.
    """
    if isinstance(design_or_array, Design):
        arr, settings = design_or_array.array, design_or_array.settings
    elif isinstance(design_or_array, Array):
        arr, settings = design_or_array, {}
    else:
        raise InputTypeError("design_or_array", "expected a Design or an errbudget.Array, got "
                        f"{type(design_or_array).__name__}")
    sig = float(check_sigma(as_positive(sigma, "sigma", "m/s^2"), 1)[0])
    w = as_positive(w, "w", "rad/s")
    if omega is None:
        omega = settings.get("omega", "average")
    omega_directions(omega)  # checked before the work
    _, r_arr = bounding_sphere(arr.sensor_positions)
    if radius is None:
        region = settings.get("region")
        named = isinstance(region, tuple) and len(region) == 2 and region[0] == "sphere"
        R = float(region[1]) if named else r_arr
    else:
        R = as_positive(radius, "radius", "m")
        if r_arr > R * (1 + 1e-9):
            raise InputError("radius", f"the array's sensors need a sphere of radius {r_arr:.6g} m (their smallest "
                             f"bounding sphere), more than the {R:.6g} m given")
    try:
        layouts = [Array.tetrahedron(R), Array.octahedron(R), Array.cube(R), _paper_in_sphere(R)]
    except ValueError as exc:
        raise InputError("radius", f"the standard layouts of radius {R:.3g} m are no arrays ({exc})") from None
    ref = rms_bound(arr, sig, w, omega)
    rows = []
    for a in [arr] + layouts:
        b = ref if a is arr else rms_bound(a, sig, w, omega)
        rows.append(LayoutRow(a.name, a.n_sensors, a.n_elements, b, b / ref, a))
    return rows


def layouts_text(rows):
    """The rows of :func:`compare_layouts` as a table, one line each (with a header).

    Parameters
    ----------
    rows : list of LayoutRow

    Returns
    -------
    list of str
        Columns: layout, sensors, elements, rms bound (rad/s), gain.
    """
    names = [str(r.name) for r in rows]
    width = max([len("layout")] + [len(n) for n in names])
    out = [f"  {'layout':<{width}}  sensors  elements  rms bound rad/s    gain"]
    for n, r in zip(names, rows):
        out.append(f"  {n:<{width}}  {r.n_sensors:7d}  {r.n_elements:8d}  {r.rms_bound_rad_s:15.4e}  {r.gain:6.3f}")
    return out
