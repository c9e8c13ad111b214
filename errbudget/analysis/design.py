"""Geometry design: the Cramer-Rao bound, and the information an array carries.

Per sample, the readings of an array are (package convention, :mod:`errbudget`)

.. math:: y = h(\\omega) + H \\phi + n, \\qquad \\phi = [\\alpha; s], \\qquad n \\sim N(0, Q),

with ``h_e(omega) = d_e^T [omega]x^2 r_e`` and ``H_e = [(r_e x d_e)^T, d_e^T]`` (since
``d^T [alpha]x r = alpha . (r x d)``). The Fisher information of ``theta = (omega,
alpha, s)`` is (Skog, Nilsson, Handel & Nehorai, "Inertial sensor arrays, maximum
likelihood, and Cramer-Rao bound", IEEE TSP 64, 2016, Sec. III)

.. math:: F = [J\\ H]^T Q^{-1} [J\\ H], \\qquad
          J_e = \\partial h_e / \\partial\\omega = (\\omega . r_e) d_e + (d_e . \\omega) r_e
                - 2 (d_e . r_e) \\omega,

and the bound on any unbiased estimator is ``cov(theta_hat) >= F^-1``; its omega
block is the bound on omega_hat. Gyros measuring omega with white noise sigma_g add
``I / sigma_g^2`` to the omega block. The bound scales as ``1/(size^2 |omega|^2)``
and depends on the direction of omega.

Range: the noise ``sigma`` must keep ``sigma^2`` and ``1/sigma^2`` finite (about
1e-154 < sigma < 1e154 m/s^2); an information or a bound beyond the float range is
refused (naming ``omega`` or ``array``), never NaN. :func:`crb` tests and inverts the
information after a diagonal (Jacobi) scaling, so that the test of observability does
not depend on the units of (omega, alpha, s) or on the size of the array.
:func:`optimize` solves on a region of unit size with unit noise and scales the
design and its criteria back (the design is invariant: positions scale with the
region, the criteria by known powers of its size and of sigma).

Physical units: the omega bound scales as ``sigma^2 / (|omega|^2 L^2)`` (J is linear in
omega and in the positions, H's columns only rescale), so the A criterion of a design
on a region of size L at noise sigma, ``A = mean_j trace(CRB_omega(u_j))`` over the
unit omega directions u_j, gives the bound on the rms error of omega_hat

.. math:: \\mathrm{rms} = \\sqrt{A_1}\\, \\sigma / (|\\omega|\\, L)
          = \\sqrt{A(\\sigma, L)} / |\\omega|   \\quad \\mathrm{rad/s},

with A_1 the criterion at unit noise, unit size and unit |omega| (:attr:`Design.refined`
is ``A(sigma, L)`` for the sigma given to :func:`optimize`). :func:`rms_bound` computes
it from :func:`crb` for any array; :func:`compare_layouts` sets a design against the
standard layouts in the same sphere; :func:`optimal_like` designs the optimum of an
array's sensor count in its bounding sphere.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validate import (ValidityWarning, as_array, as_bool, as_choice, as_int, as_nonnegative, as_positive, as_seed,
                         as_vector, as_vectors, check_memory, warn_validity)
from ..model.geometry import COND_MAX, Array, check_array, design_rows, model_rows
from ..model.sources import PAPER_RESOLUTION
from .sensitivity import estimator_jacobian

__all__ = ["ALREADY_OPTIMAL", "CRB", "Design", "LayoutRow", "LIKE_CANDIDATES", "MAX_CANDIDATES", "MAX_ROUNDINGS", "OBJECTIVES",
           "OptimalLike", "PAPER_SIGMA", "RELAXATION_GAP", "RelaxationWarning", "bounding_sphere", "certify_relaxation",
           "compare_layouts", "crb", "design_objective", "fisher_information", "layouts_text", "model_jacobian",
           "optimal_like", "optimize", "rms_bound"]


def model_jacobian(array, omega):
    """``[J H]``: derivatives of the noiseless readings with respect to (omega, alpha, s).

    Parameters
    ----------
    array : errbudget.Array
    omega : array_like, shape (3,) or (n, 3)
        rad/s.

    Returns
    -------
    ndarray, shape (E, 9) or (n, E, 9)
        Columns: d y / d omega (m/s^2 per rad/s), d y / d alpha (m), d y / d s (1).
    """
    check_array(array)
    w = as_vectors(omega, "omega")
    with np.errstate(over="ignore", invalid="ignore"):
        A = model_rows(array.positions, array.directions, w)
    if not np.all(np.isfinite(A)):
        raise _overflow(array, w, "the readings' derivatives")
    return A


def _overflow(array, w, what):
    """The ValueError for a quantity beyond the float range: named after omega or the array, whichever is
    the larger factor (|omega| |r| against |r|)."""
    size = float(np.max(np.abs(array.positions))) if array.positions.size else 0.0
    speed = float(np.max(np.abs(w)))
    name = "omega" if speed > 1 else "array"
    return ValueError(f"{name}: {what} exceed the float64 range (max |omega| component {speed:.3g} rad/s, largest "
                      f"position coordinate {size:.3g} m)")


def _check_sigma(sigma, n_elements, name="sigma"):
    """White noise per element: a number or shape (E,), > 0, with sigma^2 and 1/sigma^2 finite; shape (E,)."""
    if isinstance(sigma, (bool, np.bool_)) or (isinstance(sigma, np.ndarray) and sigma.dtype == bool):
        raise TypeError(f"{name}: expected white noise in m/s^2 (a number or one per element), got {sigma!r:.60}")
    sig = as_array(sigma, name)
    if sig.ndim == 0:
        sig = np.full(n_elements, float(sig))
    elif sig.shape != (n_elements,):
        raise ValueError(f"{name}: expected a number or one value per element, shape ({n_elements},), got shape "
                         f"{sig.shape}")
    if np.any(sig <= 0):
        raise ValueError(f"{name}: expected white noise > 0 m/s^2, got {sigma!r:.60}")
    with np.errstate(over="ignore", under="ignore", divide="ignore"):
        ok = np.isfinite(sig**2) & np.isfinite(1.0 / sig**2) & (sig**2 > 0)
    if not np.all(ok):
        raise ValueError(f"{name}: expected white noise within the float range (sigma^2 and the information "
                         f"1/sigma^2 finite: about 1e-154 < sigma < 1e154 m/s^2), got {sig[~ok][0]:.3g} m/s^2")
    return sig


def _check_gyro(gyro_sigma):
    """A gyro's white noise (> 0, 1/gyro_sigma^2 finite) as its information 1/gyro_sigma^2, or None."""
    if gyro_sigma is None:
        return None
    g = as_nonnegative(gyro_sigma, "gyro_sigma", "rad/s")
    if g == 0:
        raise ValueError("gyro_sigma: expected > 0 rad/s (None for no gyro)")
    with np.errstate(over="ignore", under="ignore"):
        info = np.float64(1.0 / g) ** 2  # a huge sigma gives no information (0), not an OverflowError
    if not np.isfinite(info):
        raise ValueError(f"gyro_sigma: its information 1/gyro_sigma^2 overflows float64 (gyro_sigma = {g:.3g} rad/s; "
                         "expected more than about 1e-154 rad/s)")
    return float(info)


def fisher_information(array, omega, sigma, gyro_sigma=None):
    """Per-sample Fisher information of (omega, alpha, s).

    Parameters
    ----------
    array : errbudget.Array
    omega : array_like, shape (3,) or (n, 3)
        rad/s.
    sigma : float or array_like, shape (E,)
        White noise of each element, m/s^2 (> 0; sigma^2 and 1/sigma^2 finite).
    gyro_sigma : float, optional
        White noise of a three-axis gyro per component, rad/s (None: no gyro).

    Returns
    -------
    ndarray, shape (9, 9) or (n, 9, 9)
        In the units of (omega, alpha, s): (s/rad)^2 ... .

    Raises
    ------
    ValueError
        ``sigma``: not a number or shape (E,), not > 0, beyond the float range;
        ``gyro_sigma``: not > 0 or its information overflows; ``omega`` or ``array``:
        the information overflows float64.
    """
    check_array(array)
    w = as_vectors(omega, "omega")
    sig = _check_sigma(sigma, array.n_elements)
    g_info = _check_gyro(gyro_sigma)
    with np.errstate(over="ignore", invalid="ignore"):
        A = model_jacobian(array, w) / sig[:, None]
        F = np.swapaxes(A, -1, -2) @ A
    if not np.all(np.isfinite(A)) or not np.all(np.isfinite(F)):
        raise _overflow(array, w, "the Fisher information's entries")
    if g_info is not None:
        F = F.copy()
        F[..., :3, :3] += np.eye(3) * g_info
    return F


@dataclass
class CRB:
    """The per-sample Cramer-Rao bound.

    Attributes
    ----------
    covariance : ndarray, shape (9, 9)
        ``F^-1`` for (omega, alpha, s).
    omega : ndarray, shape (3, 3)
        Its omega block: the bound on cov(omega_hat), rad^2/s^2.
    alpha : ndarray, shape (3, 3)
        rad^2/s^4.
    s : ndarray, shape (3, 3)
        m^2/s^4.
    rms_omega : float
        ``sqrt(trace(omega))``: the bound on the rms of ||omega_hat - omega||, rad/s.
    """

    covariance: np.ndarray
    omega: np.ndarray
    alpha: np.ndarray
    s: np.ndarray
    rms_omega: float

    def efficiency(self, omega_hat, omega):
        """Bound over Monte-Carlo variance per component (1 for an efficient estimator).

        Parameters
        ----------
        omega_hat : array_like, shape (n, 3)
            Estimates from independent samples at this configuration, rad/s.
        omega : array_like, shape (3,)
            The true value, rad/s.

        Returns
        -------
        ndarray, shape (3,)

        Raises
        ------
        ValueError
            ``omega_hat``: not shape (n, 3) with n >= 2, or a component that does not
            vary (its variance is 0, so the ratio has no value).
        """
        wh = as_array(omega_hat, "omega_hat", ndim=2)
        if wh.shape[1] != 3 or len(wh) < 2:
            raise ValueError(f"omega_hat: expected shape (n, 3) with n >= 2 independent estimates, got {wh.shape}")
        e = wh - as_vector(omega, "omega")
        with np.errstate(over="ignore"):
            var = e.var(axis=0, ddof=1)
        if np.any(var == 0):
            raise ValueError(f"omega_hat: component {int(np.flatnonzero(var == 0)[0])} does not vary over the "
                             f"{len(wh)} estimates (variance 0): the efficiency needs independent noisy samples")
        return np.diag(self.omega) / var


def crb(array, omega, sigma, gyro_sigma=None):
    """Per-sample Cramer-Rao bound of (omega, alpha, s) for an array.

    Parameters
    ----------
    array : errbudget.Array
        Triads or single-axis elements.
    omega : array_like, shape (3,)
        Angular velocity, rad/s.
    sigma : float or array_like, shape (E,)
        White noise per element, m/s^2 (> 0; sigma^2 and 1/sigma^2 finite, about
        1e-154 < sigma < 1e154).
    gyro_sigma : float, optional
        An added three-axis gyro's white noise, rad/s.

    Returns
    -------
    CRB

    Raises
    ------
    ValueError
        ``omega`` if the information is singular (the array does not observe omega at
        this omega, e.g. |omega| = 0 for an array without gyro: tested on the
        information scaled to a unit diagonal, condition number up to 1e12);
        ``omega`` or ``array`` if the information or the bound overflows; ``sigma``,
        ``gyro_sigma`` as :func:`fisher_information`.

    Examples
    --------
    >>> b = crb(Array.paper(1.0), [0.5, 0.5, 0.5], 7.6e-5 / 3**0.5)
    >>> round(b.rms_omega * 0.866 / 7.6e-5, 3)  # per res/(l |omega|), |omega| = 0.866 rad/s
    0.935
    """
    check_array(array)
    w = as_vector(omega, "omega")
    F = fisher_information(array, w, sigma, gyro_sigma)
    # Jacobi scaling: F = D Fs D with unit diagonal, so that the tests below and the inverse do not depend on the
    # units of (omega, alpha, s) or on the size of the array
    d = np.sqrt(np.diag(F))
    unobserved = "the array does not observe omega there (|omega| = 0, or an information that underflows)"
    if not np.all(d > 0):
        raise ValueError(f"omega: the Fisher information is singular at omega = {w.tolist()} (parameter "
                         f"{int(np.flatnonzero(~(d > 0))[0])} carries none); {unobserved}")
    Fs = F / d[:, None] / d[None, :]
    sv = np.linalg.svd(Fs, compute_uv=False)
    if sv[-1] <= 1e-12 * sv[0]:
        raise ValueError(f"omega: the Fisher information is singular at omega = {w.tolist()} (smallest singular value "
                         f"{sv[-1]:.2g} of {sv[0]:.2g}, after scaling to a unit diagonal); {unobserved}")
    with np.errstate(over="ignore", invalid="ignore"):
        C = np.linalg.inv(Fs) / d[:, None] / d[None, :]
    C = 0.5 * (C + C.T)
    if not np.all(np.isfinite(C)):
        raise _overflow(array, w, "the bound's entries (the array barely observes omega)")
    return CRB(C, C[:3, :3], C[3:6, 3:6], C[6:, 6:], float(np.sqrt(np.trace(C[:3, :3]))))


# --------------------------------------------------------------------------- optimal design
OBJECTIVES = ("A", "D", "E")
MAX_CANDIDATES = 100_000  #: the convex relaxation has one weight per candidate (cvxpy's time grows fast beyond)
MAX_ROUNDINGS = 100_000  #: about 0.1 ms each: a minute at most


def _directions(spec, n=12):
    """Unit omega directions for an objective: one given vector, or a fixed spread set."""
    if isinstance(spec, str):
        if spec not in ("average", "worst"):
            raise ValueError(f"omega: expected a direction (3,), 'average' or 'worst', got {spec!r}")
        k = np.arange(n) + 0.5
        z = 1 - 2 * k / n
        phi = np.pi * (1 + 5**0.5) * k
        rho = np.sqrt(1 - z**2)
        return np.stack([rho * np.cos(phi), rho * np.sin(phi), z], axis=1)
    w = as_vector(spec, "omega")
    big = np.max(np.abs(w))
    if big == 0:
        raise ValueError("omega: expected a non-zero direction")
    u = w / big  # largest component 1: the norm neither overflows (1e300) nor underflows (1e-320)
    return (u / np.linalg.norm(u))[None, :]


def design_objective(positions, directions, omegas, objective="A", worst=False, sigma=1.0):
    """The design criterion of an array (smaller is better), on the omega information.

    ``A``: trace of the omega bound (rad^2/s^2 per unit |omega|^-2); ``D``:
    ``-log det`` of the omega information; ``E``: ``-lambda_min`` of it. Averaged
    over ``omegas`` (unit directions), or their worst case.

    Parameters
    ----------
    positions, directions : array_like, shape (E, 3)
        Element positions, m, and sensing directions.
    omegas : array_like, shape (k, 3) or (3,)
        Omega directions (normalised to unit length here).
    objective : {'A', 'D', 'E'}
    worst : bool
    sigma : float
        White noise per element, m/s^2 (> 0, sigma^2 and 1/sigma^2 finite).

    Returns
    -------
    float
        ``inf`` for an array that does not observe omega. Evaluated on the array
        scaled to unit size with unit noise and scaled back (:func:`optimize`), so the
        test of observability does not depend on the array's size.

    Raises
    ------
    ValueError
        A bad shape or value (naming it); ``sigma`` when the criterion scaled back is
        beyond the float range.
    """
    P = as_array(positions, "positions", ndim=2)
    if P.shape[1] != 3 or len(P) == 0:
        raise ValueError(f"positions: expected shape (E, 3) with E >= 1, got {P.shape}")
    Dd = as_array(directions, "directions", ndim=2)
    if Dd.shape != P.shape:
        raise ValueError(f"directions: expected shape {P.shape} (one per position), got {Dd.shape}")
    O = as_vectors(omegas, "omegas").reshape(-1, 3)
    if len(O) == 0:
        raise ValueError("omegas: expected at least one direction, got shape (0, 3)")
    objective = as_choice(objective, "objective", OBJECTIVES)
    worst = as_bool(worst, "worst")
    sigma = float(_check_sigma(as_positive(sigma, "sigma", "m/s^2"), 1)[0])
    L = float(np.max(np.hypot.reduce(P, axis=1)))
    if not L > 0:
        return np.inf  # every element at the origin observes nothing of omega
    big = np.max(np.abs(O), axis=1, keepdims=True)
    O = O / np.where(big > 0, big, 1.0)  # largest component 1 (no overflow or underflow in the norm)
    O = O / np.linalg.norm(O, axis=1, keepdims=True).clip(1.0)  # unit directions (a zero row stays 0)
    # on the unit-size array with unit noise, scaled back (see optimize): the test of observability does not
    # depend on the size, and a criterion beyond the float range is refused rather than returned as inf
    return _rescale(_objective(P / L, Dd, O, objective, worst, 1.0), objective, sigma, L)


def _rescale(v, objective, sigma, L):
    """A criterion of the problem of unit size and unit noise in the units of size L (m) and noise sigma
    (m/s^2): A (and 'budget') times ``(sigma/L)^2``, E over it, D plus ``6 log(sigma/L)``; inf stays inf."""
    if not np.isfinite(v):
        return float(v)
    with np.errstate(over="ignore", under="ignore"):
        if objective == "D":
            out = v + 6 * np.log(sigma) - 6 * np.log(L)
        elif objective == "E":
            out = v / (sigma / L) / (sigma / L)
        else:
            out = v * (sigma / L) * (sigma / L)
    if not np.isfinite(out) or (out == 0 and v != 0):
        raise ValueError(f"sigma: the criterion {v:.3g} of the unit problem, scaled by (sigma / L)^2 with sigma = "
                         f"{sigma:.3g} m/s^2 and the array's size L = {L:.3g} m, is beyond the float range")
    return float(out)


def _objective(positions, directions, omegas, objective, worst, sigma):
    """:func:`design_objective` without the checks (the inner loop of :func:`optimize`); ``inf`` for a
    design that does not observe omega or whose information is not finite."""
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        A = model_rows(positions, directions, omegas) / sigma  # (k, E, 9), all directions at once
        F = np.swapaxes(A, 1, 2) @ A
        if not np.all(np.isfinite(F)):
            return np.inf
        # F is positive definite iff its (alpha, s) block and the Schur complement are: the block is tested
        # after Jacobi scaling (condition 1e12, as crb tests F), since solving a singular block need not raise
        # LinAlgError and would leave a finite, meaningless complement (a design that observes nothing)
        Fww, Fwp, Fpp = F[:, :3, :3], F[:, :3, 3:], F[:, 3:, 3:]
        dg = np.sqrt(np.einsum("kii->ki", Fpp))
        if not np.all(dg > 0):
            return np.inf
        try:
            ev_p, V = np.linalg.eigh(Fpp / dg[:, :, None] / dg[:, None, :])
        except np.linalg.LinAlgError:
            return np.inf
        if not np.all(np.isfinite(ev_p)) or np.any(ev_p[:, 0] <= 1e-12 * ev_p[:, -1]):
            return np.inf
        B = (Fwp / dg[:, None, :]) @ V  # (k, 3, 6)
        try:
            ev = np.linalg.eigvalsh(Fww - (B / ev_p[:, None, :]) @ np.swapaxes(B, 1, 2))  # (k, 3)
        except np.linalg.LinAlgError:
            return np.inf
    if not np.all(np.isfinite(ev)) or np.any(ev[:, 0] <= 1e-12 * np.maximum(ev[:, -1], 1e-300)):
        return np.inf
    vals = {"A": np.sum(1 / ev, axis=1), "D": -np.sum(np.log(ev), axis=1), "E": -ev[:, 0]}[objective]
    return float(max(vals) if worst else np.mean(vals))


@dataclass
class Design:
    """The result of :func:`optimize`.

    Attributes
    ----------
    array : errbudget.Array
        The refined design.
    objective : str
    relaxed : float
        The convex relaxation's optimum: a bound no N-sensor design on the candidate
        grid can beat (refinement off the grid may).
    rounded : float
        The criterion after rounding the relaxation to N sensors.
    refined : float
        After local refinement of the positions (the value of :attr:`array`).
    settings : dict
        The call's settings: ``region``, ``n_candidates``, ``kind``, ``omega``,
        ``criterion``, ``sigma`` (m/s^2, the noise the criteria are in), ``status``,
        ``solver``, ``iterations``.
    status : str
        The cvxpy status of the convex relaxation: ``'optimal'``, or
        ``'optimal_inaccurate'`` (the solver met only its reduced tolerances). Empty for a
        Design built by hand.
    solver : str
        The solver that solved the relaxation (``'CLARABEL'``).
    gap : float
        The certified relative gap of the relaxation (:func:`certify_relaxation`): its
        optimum lies within ``gap * max(|relaxed|, 1)`` of :attr:`relaxed` (at unit size and
        noise); nan for a Design built by hand.
    verified : bool
        ``gap <= RELAXATION_GAP`` and the solver's value within the certified bounds
        (else :func:`optimize` warns, :class:`RelaxationWarning`, whatever the status).

    Notes
    -----
    The criteria are at the noise ``settings['sigma']`` and for the region's size, per
    unit ``|omega|``: objective A (criterion 'fisher') is the mean over the omega
    directions of ``trace(CRB_omega)``, rad^2/s^2 at |omega| = 1 rad/s, so the rms bound
    on ``||omega_hat - omega||`` at noise sigma and speed ``|omega|`` is
    ``sqrt(refined) * (sigma / settings['sigma']) / |omega|`` (:meth:`rms_bound`
    computes it from :func:`crb` for any objective).
    """

    array: Array
    objective: str
    relaxed: float
    rounded: float
    refined: float
    settings: dict
    status: str = ""
    solver: str = ""
    gap: float = float("nan")
    verified: bool = False

    def rms_bound(self, sigma, w=1.0):
        """The design's bound on the rms error of omega_hat, rad/s (:func:`rms_bound`).

        Over the omega directions the design was made for (``settings['omega']``).

        Parameters
        ----------
        sigma : float or array_like, shape (E,)
            White noise per element, m/s^2.
        w : float
            ``|omega|``, rad/s (> 0).

        Returns
        -------
        float
            rad/s.
        """
        return rms_bound(self.array, sigma, w, self.settings.get("omega", "average"))


def _region(region):
    """A region checked and brought to unit size: ``(spec, L)`` with L (m) its size and spec one of
    ``('sphere', 1.0)``, ``('box', half_sides / L)`` (largest 1) or an (M, 3) array (largest norm 1)."""
    if isinstance(region, (tuple, list)) and len(region) == 2 and isinstance(region[0], str):
        if region[0] == "sphere":
            R = as_positive(region[1], "region", "m")
            return ("sphere", 1.0), R
        if region[0] == "box":
            half = as_array(region[1], "region")
            if half.shape not in ((), (3,)):
                raise ValueError(f"region: the box's half-sides are one number or three, got shape {half.shape}")
            half = np.broadcast_to(half, (3,))
            if np.any(half <= 0):
                raise ValueError(f"region: the box's half-sides must be > 0 m, got {region[1]!r}")
            L = float(half.max())
            return ("box", half / L), L
        raise ValueError(f"region: expected ('sphere', R), ('box', half_sides) or an (M, 3) list of positions, "
                         f"got {region[0]!r}")
    pts = as_array(region, "region", ndim=2)
    if pts.shape[1] != 3 or len(pts) == 0:
        raise ValueError(f"region: expected ('sphere', R), ('box', half_sides) or an (M, 3) list of positions, "
                         f"got shape {pts.shape}")
    L = float(np.max(np.hypot.reduce(pts, axis=1)))
    if not L > 0:
        raise ValueError("region: every candidate position is at the origin")
    return pts / L, L


def _candidates(region, n, rng):
    """Candidate positions in a region of unit size (:func:`_region`): ('sphere', 1), ('box', half) or (M, 3)."""
    if isinstance(region, tuple) and region[0] == "sphere":
        R = float(region[1])
        m = int(0.8 * n)
        k = np.arange(m) + 0.5
        z = 1 - 2 * k / m
        phi = np.pi * (1 + 5**0.5) * k
        surf = np.stack([np.sqrt(1 - z**2) * np.cos(phi), np.sqrt(1 - z**2) * np.sin(phi), z], axis=1) * R
        v = rng.normal(size=(n - m, 3))
        inner = v / np.linalg.norm(v, axis=1, keepdims=True) * R * rng.uniform(0, 1, (n - m, 1)) ** (1 / 3)
        return np.vstack([surf, inner])
    if isinstance(region, tuple) and region[0] == "box":
        half = region[1]
        # the optimum sits on the boundary: the corners, half the points on the faces, the rest inside
        corners = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], float)
        m = max((n - 8) // 2, 0)
        face = rng.uniform(-1, 1, size=(m, 3))
        axis = rng.integers(0, 3, m)
        face[np.arange(m), axis] = np.sign(face[np.arange(m), axis])
        inner = rng.uniform(-1, 1, size=(max(n - 8 - m, 0), 3))
        return np.vstack([corners, face, inner]) * half
    return region


def optimize(n_sensors, region=("sphere", 1.0), objective="A", omega="average", sigma=1.0, n_candidates=1000,
             seed=0, refine=True, roundings=200, kind="triads", criterion="fisher"):
    """Choose the positions of N triads (or N single-axis elements and their directions)
    to minimise a design criterion (cvxpy).

    Convex relaxation over a candidate grid: weights ``0 <= w_i <= 1``, ``sum w = N``,
    information ``F(w) = sum_i w_i F_i`` (F_i of a triad at candidate i) and, for each
    omega direction, the omega block's information ``S <= F_ww - F_wp F_pp^-1 F_pw``
    as an LMI. A: minimise ``sum_j matrix_frac(e_j, F)``; D: maximise ``log det S``;
    E: maximise ``lambda_min(S)`` (averaged over the directions, or their worst case).
    The relaxation is rounded to N sensors (the best of ``roundings`` draws in
    proportion to the weights, and the N largest), then the positions are refined
    locally (SLSQP) within the region (sphere and box; a list of positions is not
    refined).

    For ``kind='single'`` every candidate is a (position, direction) pair, 12 spread
    directions at each of ``n_candidates / 12`` positions, and the refinement moves the
    directions too; the result observes omega nonlinearly at least (an
    ``Array(..., nonlinear=True)``; the 'ml' estimator reads it). Triads that
    :class:`errbudget.Array` would refuse (a scaled design's condition number beyond
    :data:`errbudget.model.geometry.COND_MAX`) score ``inf`` in the rounding and the
    refinement.

    The problem is solved for a region of unit size L (the sphere's radius, the box's
    largest half-side, the largest norm of a list) and unit noise, then scaled back:
    positions by L; criteria A (and 'budget') by ``sigma^2 / L^2``, E by
    ``L^2 / sigma^2``, D shifted by ``6 log(sigma / L)``. The design does not depend on
    L or sigma, and the solver sees well-scaled numbers for any of them.

    Parameters
    ----------
    n_sensors : int
        N triads (>= 4), or N single-axis elements (>= 9).
    region : ('sphere', R) or ('box', half_sides) or array_like (M, 3)
        m (R > 0; half_sides one number or three, > 0; a list of candidate positions,
        not all at the origin). A list ``['sphere', R]`` is read as the tuple.
    objective : {'A', 'D', 'E'}
    omega : array_like (3,) or 'average' or 'worst'
        The omega direction the design is for, or 12 spread directions.
    sigma : float
        White noise per element, m/s^2 (scales the criterion only; sigma^2 and
        1/sigma^2 finite).
    n_candidates : int
        Candidate positions (for a sphere: 80 % on its surface), 1 ..
        :data:`MAX_CANDIDATES`.
    seed : int or sequence of int or numpy.random.SeedSequence
        Fixes the candidates and the roundings.
    refine : bool
    roundings : int
        Random roundings tried, 0 .. :data:`MAX_ROUNDINGS` (each costs one evaluation
        of the criterion).
    kind : {'triads', 'single'}
    criterion : {'fisher', 'budget'}
        ``'fisher'``: the criterion on the omega Fisher information (the bound);
        ``'budget'``: the white-noise row of the linearised budget of the rotated-frame
        estimator, ``trace(F_W [(G^T G)^-1]_WW F_W^T) sigma^2`` (F_W the estimator's
        sensitivity to W at omega, :mod:`errbudget.analysis.compiled`; G the design rows), with
        objective 'A' only: it is ``sum_j matrix_frac(f_j, G^T G)``, convex in the weights.

    Returns
    -------
    Design

    Raises
    ------
    TypeError
        A parameter of the wrong type (``n_sensors`` not an integer, ``refine`` not a
        bool, ...).
    ValueError
        A bad value, naming the parameter; ``region`` when its candidates do not
        observe omega, or the relaxation over them does not solve (a region too thin
        for its candidates); ``n_candidates`` when the candidates' information would
        exceed the memory budget; ``sigma`` when a criterion scaled back is beyond the
        float range.
    RuntimeError
        The solver returned no solution without failing (its status is given).
    """
    import cvxpy as cp

    N = as_int(n_sensors, "n_sensors")
    sigma_in = as_positive(sigma, "sigma", "m/s^2")
    _check_sigma(sigma_in, 1)
    n_candidates = as_int(n_candidates, "n_candidates", minimum=1, maximum=MAX_CANDIDATES)
    roundings = as_int(roundings, "roundings", minimum=0, maximum=MAX_ROUNDINGS)
    refine = as_bool(refine, "refine")
    kind = as_choice(kind, "kind", ("triads", "single"))
    criterion = as_choice(criterion, "criterion", ("fisher", "budget"))
    objective = as_choice(objective, "objective", OBJECTIVES)
    if criterion == "budget" and (objective != "A" or kind != "triads"):
        raise ValueError("criterion: 'budget' goes with objective 'A' and kind 'triads' (the linearised noise "
                         "covariance of the rotated-frame estimator)")
    if kind == "triads" and N < 4:
        raise ValueError(f"n_sensors: at least 4 triads (off one plane) are needed to observe omega, got {n_sensors!r}")
    if kind == "single" and N < 9:
        raise ValueError(f"n_sensors: at least 9 single-axis elements are needed to observe (omega, alpha, s), "
                         f"got {n_sensors!r}")
    worst = isinstance(omega, str) and omega == "worst"
    dirs = _directions(omega)
    rng = np.random.default_rng(as_seed(seed))
    if n_candidates < N:
        raise ValueError(f"n_candidates: expected at least n_sensors = {N}, got {n_candidates!r}")
    spec, L = _region(region)
    check_memory(8.0 * 3 * n_candidates * len(dirs) * (144 if criterion == "budget" else 81), "n_candidates",
                 f"the information of {n_candidates} candidates for {len(dirs)} omega directions")
    sigma = 1.0  # solved for unit noise and a region of unit size, scaled back at the end
    tri = np.eye(3)
    if kind == "triads":
        cand = _candidates(spec, int(n_candidates), rng)
        cdir = None
    else:
        sdir = _directions("average")  # 12 spread sensing directions (sign is irrelevant)
        pos = _candidates(spec, max(int(n_candidates) // len(sdir), 1), rng)
        cand = np.repeat(pos, len(sdir), axis=0)
        cdir = np.tile(sdir, (len(pos), 1))
    if len(cand) < N:
        raise ValueError(f"region: {len(cand)} candidate positions for {N} sensors")
    if kind == "triads" and np.linalg.matrix_rank(np.column_stack([cand, np.ones(len(cand))])) < 4:
        raise ValueError("region: its candidate positions are coplanar (or collinear): triads need four off one "
                         "plane to determine W")

    def elements(P, Dd=None):
        if kind == "triads":
            return np.repeat(P, 3, axis=0), np.tile(tri, (len(P), 1))
        return P, Dd / np.linalg.norm(Dd, axis=1, keepdims=True)

    # F_i (9 x 9) of each candidate (a triad, or one element), for each direction; the relaxation in cvxpy
    Fi, blocks = [], []  # blocks: (rows (M, k, n), selector (n, 3)) per direction, for the certificate
    for w in dirs:
        if kind == "triads":
            rows = model_rows(np.repeat(cand, 3, axis=0), np.tile(tri, (len(cand), 1)), w).reshape(len(cand), 3, 9)
        else:
            rows = model_rows(cand, cdir, w)[:, None, :]  # (M, 1, 9)
        Fi.append(np.einsum("mki,mkj->mij", rows, rows) / sigma**2)
        blocks.append((rows / sigma, np.eye(9)[:, :3]))
    wvar = cp.Variable(len(cand), nonneg=True)
    cons = [wvar <= 1, cp.sum(wvar) == N]
    eig_cons = []  # objective E: S_j >= t_j I, one per direction
    terms = []
    if criterion == "budget":

        FWs = list(estimator_jacobian(dirs))  # d omega_hat / d vec(W), (3, 9) per direction
        Gk = np.stack([design_rows(np.repeat(c[None], 3, 0), tri) for c in cand])  # (M, 3, 12)
        Mk = np.einsum("mki,mkj->mij", Gk, Gk).reshape(len(cand), 144)
        GG = cp.reshape(Mk.T @ wvar, (12, 12), order="C")
        GG = 0.5 * (GG + GG.T)
        for FW in FWs:
            f = np.hstack([FW, np.zeros((3, 3))])
            terms.append(sigma**2 * sum(cp.matrix_frac(f[j], GG) for j in range(3)))
        Fi = []
        blocks = [(Gk, sigma * np.hstack([FW, np.zeros((3, 3))]).T) for FW in FWs]
    for F_stack in Fi:
        Fw = cp.reshape(F_stack.reshape(len(cand), 81).T @ wvar, (9, 9), order="C")
        Fw = 0.5 * (Fw + Fw.T)
        if objective == "A":
            terms.append(sum(cp.matrix_frac(np.eye(9)[:, j], Fw) for j in range(3)))
        else:
            S = cp.Variable((3, 3), symmetric=True)
            cons.append(cp.bmat([[Fw[:3, :3] - S, Fw[:3, 3:]], [Fw[3:, :3], Fw[3:, 3:]]]) >> 0)
            if objective == "D":
                terms.append(-cp.log_det(S))
            else:  # lambda_min(S) as max t with S >= t I: the constraint's multiplier is the certificate's Z
                t_min = cp.Variable()
                eig_cons.append(S - t_min * np.eye(3) >> 0)
                terms.append(-t_min)
    cons += eig_cons
    if worst:
        t = cp.Variable()
        cons += [t >= term for term in terms]
        goal = t
    else:
        goal = sum(terms) / len(terms)
    prob = cp.Problem(cp.Minimize(goal), cons)

    def refused(P):
        """True for triads that errbudget.Array would refuse: the scaled design's condition number (positions
        over their extent, errbudget.model.geometry) beyond COND_MAX, or rank deficient."""
        if kind != "triads":
            return False  # single-axis designs are read as nonlinear arrays (by 'ml'), not by least squares
        rho = np.max(np.hypot.reduce(P, axis=1))
        if not rho > 0:
            return True
        sv = np.linalg.svd(design_rows(*elements(P / rho)), compute_uv=False)
        return not sv[-1] * COND_MAX > sv[0]

    def value(P, Dd=None, crit=objective):
        if refused(P):
            return np.inf
        if criterion == "budget":
            G = design_rows(*elements(P, Dd))
            C = np.linalg.inv(G.T @ G)[:9, :9]  # well conditioned: refused() tested G
            vals = [sigma**2 * np.trace(FW @ C @ FW.T) for FW in FWs]
            return float(max(vals) if worst else np.mean(vals))
        return _objective(*elements(P, Dd), dirs, crit, worst, sigma)

    def pick(idx):
        return cand[idx], (None if cdir is None else cdir[idx])

    if not np.isfinite(value(*pick(np.arange(len(cand))))):  # even every candidate at once
        raise ValueError(f"region: its {len(cand)} candidate positions do not observe omega (coplanar, or all on a "
                         "line?): no choice of sensors among them has a finite criterion")
    import warnings

    with warnings.catch_warnings():  # cvxpy's own warning of an inaccurate solution: ours below says what it means
        warnings.simplefilter("ignore", UserWarning)
        try:
            prob.solve(solver=cp.CLARABEL)
        except cp.error.SolverError:
            # the data are of unit scale (region and sigma normalised): what is left is the geometry of the
            # candidates (SCS, the other conic solver installed, takes minutes on such a problem)
            raise ValueError(f"region: the convex relaxation over its {len(cand)} candidates did not solve (CLARABEL "
                             "failed): a region this thin, or this few candidates, makes it numerically ill-posed; "
                             "widen the region or give more candidates") from None
    if wvar.value is None:
        raise RuntimeError(f"the relaxation did not solve: {prob.status}")
    status, solver, iterations = _solver_report(prob)
    mu = None
    if worst:  # the multipliers of t >= term_j: the weights of the directions at the minimax optimum
        mu = np.array([float(c.dual_value) if c.dual_value is not None else 0.0 for c in cons[-len(terms):]])
    Z = None
    if eig_cons:  # the multipliers of S_j >= t_j I (PSD, trace 1 at the optimum; normalised in the certificate)
        Z = [None if c.dual_value is None else np.asarray(c.dual_value, float) for c in eig_cons]
    upper, lower = certify_relaxation(blocks, wvar.value, N, objective, worst, mu, Z=Z)
    solved = float(prob.value)
    scale = max(abs(upper), 1.0) if np.isfinite(upper) else np.inf
    gap = (upper - lower) / scale if np.isfinite(scale) else np.inf
    verified = bool(gap <= RELAXATION_GAP and lower - RELAXATION_GAP * scale <= solved <= upper + RELAXATION_GAP * scale)
    if not verified:
        warn_validity(f"optimize: the convex relaxation over {len(cand)} candidates ended with status {status!r} "
                      f"({solver}, {iterations} iterations: {_STATUS_MEANING.get(status, 'not solved to tolerance')}) "
                      f"and its certificate fails: the relaxation's optimum lies in [{lower:.8g}, {upper:.8g}] "
                      f"(relative gap {gap:.3g}, accepted up to {RELAXATION_GAP:g}) and the solver's value is {solved:.8g}; its value "
                      f"'relaxed' is a lower bound on the criterion only to that accuracy (the rounded and refined "
                      f"designs are evaluated exactly)", RelaxationWarning)
    weights = np.clip(wvar.value, 0, 1)

    best = np.argsort(-weights)[:N]
    best_val = value(*pick(best))
    p = np.clip(weights, 1e-12, None)
    p = p / p.sum()
    for _ in range(int(roundings)):
        idx = rng.choice(len(cand), N, replace=False, p=p)
        v = value(*pick(idx))
        if v < best_val:
            best, best_val = idx, v
    if not np.isfinite(best_val):
        raise ValueError(f"region: no rounding of the relaxation to {N} sensors observes omega (try more "
                         "roundings or candidates)")
    P0, D0 = pick(best)
    rounded = best_val
    P, Dd = P0, D0
    nv = 3 if kind == "triads" else 6  # variables per sensor: position (and direction)
    if refine and isinstance(spec, tuple):
        from scipy.optimize import minimize

        def split(x):
            X = x.reshape(N, nv)
            return X[:, :3], (X[:, 3:] if nv == 6 else None)

        if spec[0] == "sphere":
            R2 = float(spec[1]) ** 2
            cons_s = [{"type": "ineq", "fun": lambda x, k=k: R2 - np.sum(split(x)[0][k] ** 2)} for k in range(N)]
            bounds = None
        else:
            half = np.broadcast_to(np.asarray(spec[1], float), (3,))
            cons_s = []
            bounds = [(-h, h) for h in half] + ([(None, None)] * 3 if nv == 6 else [])
            bounds = bounds * N
        x0 = P0 if nv == 3 else np.hstack([P0, D0])
        # E (a smallest eigenvalue) is not smooth: refine on the smooth D criterion as its proxy and keep
        # the result if it is better by E (isotropic information maximises both)
        crit = "D" if objective == "E" else objective
        # SLSQP with numerical gradients: 6 N variables for single-axis elements, so fewer iterations
        res = minimize(lambda x: value(*split(x), crit=crit), x0.ravel(), method="SLSQP", constraints=cons_s,
                       bounds=bounds, options={"maxiter": 200 if nv == 3 else 50, "ftol": 1e-10 if nv == 3 else 1e-8})
        Pr, Dr = split(res.x)
        # an unfinished SLSQP run may sit slightly outside: project back onto the region
        if spec[0] == "sphere":
            rad = np.linalg.norm(Pr, axis=1, keepdims=True)
            Pr = np.where(rad > np.sqrt(R2), Pr * np.sqrt(R2) / np.maximum(rad, 1e-300), Pr)
        else:
            Pr = np.clip(Pr, -half, half)
        vr = value(Pr, Dr)
        if np.isfinite(vr) and vr < value(P, Dd):
            P, Dd = Pr, Dr
    relaxed, rounded, refined = (_rescale(v, objective, sigma_in, L) for v in (float(prob.value), rounded, value(P, Dd)))
    label = f"optimised {N} {kind} ({objective}-{criterion}, {omega if isinstance(omega, str) else 'given'})"
    try:
        if kind == "triads":
            arr = Array.triads(P * L, name=label)
        else:
            pe, de = elements(P, Dd)
            arr = Array(pe * L, de, name=label, nonlinear=True)
    except ValueError as exc:  # the optimum of this region is no array errbudget can read
        raise ValueError(f"region: the best {N} {kind} found in {region!r:.60} do not make an observable array "
                         f"({exc})") from None
    named = isinstance(region, (tuple, list)) and len(region) == 2 and isinstance(region[0], str)
    settings = {"region": tuple(region) if named else "list", "n_candidates": len(cand), "kind": kind,
                "omega": omega if isinstance(omega, str) else list(map(float, omega)), "status": status,
                "criterion": criterion, "sigma": sigma_in, "solver": solver, "iterations": iterations,
                "relaxation_gap": float(gap), "verified": verified}
    return Design(arr, objective, relaxed, rounded, refined, settings, status, solver, float(gap), verified)


class RelaxationWarning(ValidityWarning):
    """The convex relaxation of :func:`optimize` is not certified to :data:`RELAXATION_GAP`.

    The solver's weights are checked independently (:func:`certify_relaxation`): the
    criterion at the weights made feasible is an upper bound on the relaxation's optimum,
    and its linearisation (convexity) gives a lower bound. When the two differ by more
    than :data:`RELAXATION_GAP`, or the solver's value lies outside them, ``Design.relaxed``
    is a lower bound on the criterion only to that accuracy. The rounded and refined
    designs are evaluated exactly, whatever the outcome.

    The status ``'optimal_inaccurate'`` alone is no reason to warn: on these problems
    CLARABEL (0.11) stops with it on nearly every run, because its dual residual stalls at
    about 1.05e-8, just above its default tolerance 1e-8 (its static regularisation, 1e-8,
    perturbs each Newton step by about that much: with it switched off the A and D
    relaxations end 'optimal', the worst-direction and E ones still do not; the optimal
    face is degenerate, since every weighting with the same information is optimal), while
    the certificate bounds its value within about 1e-8 (objective A averaged over the
    directions) to 6e-5.
    """


#: a gain (a layout's bound over the optimum's) up to which an array counts as already optimal: the optimiser's
#: own tolerance is about 1e-5, and a 1 % better bound is no reason to rebuild an array
ALREADY_OPTIMAL = 1.01

#: the certified relative gap (to max(|criterion|, 1); the relaxation is solved at unit size and noise) up to which
#: the relaxation's solution is accepted, whatever the solver's status: CLARABEL's own reduced tolerance is of this
#: order (relative gap 5e-5). Measured: about 1e-8 for objective A averaged over the directions (the default, after
#: polishing), 1e-6 to 6e-5 for D, E and the worst direction (first order only)
RELAXATION_GAP = 1e-4


def _project_weights(w, N):
    """Weights made feasible: clipped to [0, 1], their sum brought to N (raised along the room below 1, or scaled)."""
    w = np.clip(np.asarray(w, float), 0.0, 1.0)
    total = float(w.sum())
    if total < N:
        room = 1.0 - w
        w = w + (N - total) * room / room.sum()
    elif total > N:
        w = w * (N / total)
    return np.clip(w, 0.0, 1.0)


def _direction_terms(R, E, x, objective, clusters=(1e-6,), Z=None):
    """One direction's criterion at weights x, and convex minorants (value, gradient (M,)) touching it there.

    A: ``trace C``; D: ``log det C``; E: ``-lambda_min(C^-1)``, with one minorant ``-trace(Z C^-1)`` per eigenvalue
    cluster of relative width in ``clusters`` (Z the cluster's projector over its size: a minorant of the largest
    eigenvalue's opposite, exact where the cluster is). ``C = E^T F(x)^-1 E``.
    """
    F = np.einsum("m,mki,mkj->ij", x, R, R)
    M = np.linalg.solve(0.5 * (F + F.T), E)  # (n, 3)
    C = E.T @ M
    lam, V = np.linalg.eigh(0.5 * (C + C.T))
    if not lam[0] > 0 or not np.all(np.isfinite(lam)):
        raise np.linalg.LinAlgError("singular information")

    def grad(K):
        return -np.sum(np.einsum("mki,ij->mkj", R, K) ** 2, axis=(1, 2))

    if objective == "A":
        return float(lam.sum()), [(float(lam.sum()), grad(M))], M
    if objective == "D":
        f = float(np.sum(np.log(lam)))
        return f, [(f, grad(M @ (V / np.sqrt(lam)) @ V.T))], M
    s_ev = 1.0 / lam  # eigenvalues of S = C^-1 (the Schur complement), descending
    out = []
    for c in clusters:
        near = s_ev <= s_ev.min() * (1 + c)
        out.append((-float(s_ev[near].mean()), grad(M @ (V[:, near] / lam[near]) / np.sqrt(near.sum()))))
    if Z is not None:  # -trace(Z S) with Z PSD of trace 1: a minorant of -lambda_min(S), its gradient via Z^(1/2)
        zl, zv = np.linalg.eigh(0.5 * (Z + Z.T))
        zl = np.clip(zl, 0.0, None)
        if zl.sum() > 0:
            root = zv * np.sqrt(zl / zl.sum())  # Z^(1/2) (its columns)
            Sm = (V / lam) @ V.T  # S = C^-1
            out.append((-float(np.sum(root * (Sm @ root))), grad(M @ Sm @ root)))
    return -float(s_ev.min()), out, M


def _polish_a(blocks, w, n_sensors, steps=1):
    """Newton steps on the A criterion averaged over directions, on the support of ``w`` (weights > 1e-3 of the
    largest; the others stay) with ``sum w = N`` kept: an interior-point solution is near the optimal face only to about the square
    root of its gap, and a first-order certificate is as loose as that; from the polished point it is tight."""
    w = _project_weights(w, n_sensors)
    sup = np.flatnonzero(w > 1e-3 * w.max())
    if len(sup) < 2:
        return w

    def fval(x):
        return float(np.mean([_direction_terms(R, E, x, "A")[0] for R, E in blocks]))

    f0 = fval(w)
    for _ in range(steps):
        g = np.zeros(len(sup))
        H = np.zeros((len(sup), len(sup)))
        for R, E in blocks:
            Rs = R[sup].reshape(-1, R.shape[2])  # (S k, n): the support's rows
            F = np.einsum("m,mki,mkj->ij", w, R, R)
            Finv = np.linalg.inv(0.5 * (F + F.T))
            Q = Rs @ (Finv @ E)  # R_i M, (S k, 3)
            P = Rs @ Finv @ Rs.T  # R_i F^-1 R_k^T, (S k, S k)
            k = R.shape[1]
            g -= np.sum(Q.reshape(len(sup), k, 3) ** 2, axis=(1, 2))
            H += 2.0 * (P * (Q @ Q.T)).reshape(len(sup), k, len(sup), k).sum(axis=(1, 3))
        g, H = g / len(blocks), H / len(blocks)
        # the Newton step within sum d = 0: the pseudo-inverse of H projected on that subspace (H is singular on
        # the degenerate optimal face: every weighting with the same information is optimal)
        Hp = H - H.mean(axis=0)[None, :]
        Hp = Hp - Hp.mean(axis=1)[:, None]
        lam, U = np.linalg.eigh(0.5 * (Hp + Hp.T))
        keep = lam > 1e-12 * max(float(lam[-1]), 1e-300)
        d = -U[:, keep] @ ((U[:, keep].T @ (g - g.mean())) / lam[keep])
        t = 1.0  # a projected step: weights that the step takes below 0 leave the support
        while t > 1e-6:
            x = w.copy()
            x[sup] = np.clip(x[sup] + t * d, 0.0, 1.0)
            x = _project_weights(x, n_sensors)
            try:
                f1 = fval(x)
            except np.linalg.LinAlgError:
                f1 = np.inf
            if f1 <= f0:
                w, f0 = x, f1
                break
            t /= 2
        else:
            break
    return w


def certify_relaxation(blocks, weights, n_sensors, objective="A", worst=False, mu=None, polish=None, Z=None):
    """Bounds on the optimum of :func:`optimize`'s relaxation, from a solver's weights (a check of the solver).

    Each direction j has the information ``F_j(w) = sum_i w_i R_ij^T R_ij`` and the criterion
    of ``C_j = E_j^T F_j(w)^-1 E_j`` (A: ``trace C``; D: ``log det C``, that is
    ``-log det S`` of the Schur complement ``S = C^-1``; E: ``-lambda_min(S)``), averaged
    over the directions or their largest. The upper bound is the criterion at the weights
    made feasible (clipped to [0, 1], summing to N). The lower bound is convexity: at any
    w, ``f(w*) >= h(w) + g . (w* - w)`` for a convex minorant h of f with gradient g
    (``g_i = -||R_ij K_j||^2``), and ``min g . w*`` over the feasible set puts weight 1 on
    the N smallest ``g_i`` (a Frank-Wolfe bound). For E, h is ``-trace(Z S)`` with Z on the
    eigenspace of the smallest eigenvalues of S (clusters of relative width 1e-8 to 1e-2,
    the best bound kept); for the worst direction, the directions weighted by ``mu`` (the
    multipliers of the solver's epigraph constraints; any weights on the simplex give a
    valid bound), or by the largest one's. The A criterion averaged over directions (the
    default, and the 'budget' criterion) is first polished by Newton steps on the
    weights' support (:func:`_polish_a`): from an interior-point solution the first-order
    gap is about the square root of the solver's. The bounds need nothing of the solver
    but its weights, so a wrong solution is found.

    Parameters
    ----------
    blocks : list of (ndarray (M, k, n), ndarray (n, 3))
        Per direction: each candidate's rows ``R_ij`` and the selector ``E_j``.
    weights : array_like, shape (M,)
    n_sensors : int
        N.
    objective : {'A', 'D', 'E'}
    worst : bool
    mu : array_like, shape (J,), optional
        With ``worst``: weights of the directions (default: the largest criterion's).
    polish : bool, optional
        Polish the weights first (default: for objective A averaged over directions).
    Z : list of ndarray (3, 3), optional
        Objective E: per direction, a PSD matrix for the minorant ``-trace(Z S)`` (normalised to trace 1; the
        multipliers of the solver's ``S_j >= t_j I``), tried besides the eigenvalue clusters.

    Returns
    -------
    upper, lower : float
        ``inf, -inf`` where the information at the weights is singular.
    """
    N = int(n_sensors)
    w = np.asarray(weights, float)
    if polish is None:
        polish = objective == "A" and not worst
    clusters = (1e-8, 1e-6, 1e-4, 1e-3, 1e-2) if objective == "E" else (0.0,)
    try:
        if polish:
            w = _polish_a(blocks, w, N)  # one step brings the bound from ~1e-5 to ~1e-8 on the layouts tried
        wf = _project_weights(w, N)
        f_at = np.array([_direction_terms(R, E, wf, objective)[0] for R, E in blocks])
        if objective == "E" and Z is not None and len(Z) == len(blocks) and all(z is not None for z in Z):
            at_w = [_direction_terms(R, E, w, objective, clusters, z) for (R, E), z in zip(blocks, Z)]
            clusters = clusters + ("Z",)
        else:
            at_w = [_direction_terms(R, E, w, objective, clusters) for R, E in blocks]
    except np.linalg.LinAlgError:
        return np.inf, -np.inf
    f_w = np.array([t[0] for t in at_w])
    if worst:
        m = np.zeros(len(f_w)) if mu is None else np.clip(np.asarray(mu, float), 0.0, None)
        choices = [m / m.sum()] if m.sum() > 0 else []
        choices.append((f_w == f_w.max()) / float(np.sum(f_w == f_w.max())))
        upper = float(f_at.max())
    else:
        choices = [np.full(len(f_w), 1.0 / len(f_w))]
        upper = float(f_at.mean())
    lower = -np.inf
    for m in choices:
        for c in range(len(clusters)):
            h = float(sum(mj * t[1][c][0] for mj, t in zip(m, at_w)))
            g = sum(mj * t[1][c][1] for mj, t in zip(m, at_w))
            lower = max(lower, h + float(np.sort(g)[:N].sum()) - float(g @ w))
    return upper, lower


_STATUS_MEANING = {"optimal_inaccurate": "the solver met only its reduced tolerances (CLARABEL 'AlmostSolved': "
                                         "relative gap 5e-5 and feasibility 1e-4 instead of 1e-8)"}


def _solver_report(prob):
    """(status, solver name, iterations) of a solved cvxpy problem."""
    stats = getattr(prob, "solver_stats", None)
    solver = str(getattr(stats, "solver_name", "") or "CLARABEL")
    iters = getattr(stats, "num_iters", None)
    return str(prob.status), solver, (int(iters) if iters is not None else -1)


# --------------------------------------------------------------------------- physical units, comparisons
#: the paper's white noise per element, m/s^2: its single-shot norm resolution 7.6e-5 m/s^2 over sqrt(3)
#: (:func:`errbudget.noise_from_resolution`)
PAPER_SIGMA = PAPER_RESOLUTION / np.sqrt(3)
#: the candidates :func:`optimal_like` uses: its optimisation takes 1.2-1.8 s for 4-8 triads (2 cores; 7-10 s
#: at optimize's default of 1000), its criterion within 2e-6 of the 1000-candidate one
LIKE_CANDIDATES = 200


def rms_bound(array, sigma, w=1.0, omega="average"):
    """The Cramer-Rao bound on the rms error of omega_hat, rad/s, over omega directions.

    The rms of ``||omega_hat - omega||`` that no unbiased estimator beats per sample,
    ``sqrt(mean_j trace(crb(array, w u_j, sigma).omega))`` over the unit directions u_j
    :func:`optimize` designs for (the 12 spread directions for ``'average'``, their
    largest trace for ``'worst'``, or one direction). It scales as
    ``sigma / (|omega| L)`` for an array of size L; for a design of objective A,
    ``rms_bound(d.array, sigma, w) = sqrt(d.refined) * (sigma / d.settings['sigma']) / w``.

    Parameters
    ----------
    array : errbudget.Array
    sigma : float or array_like, shape (E,)
        White noise per element, m/s^2 (> 0; sigma^2 and 1/sigma^2 finite).
    w : float
        ``|omega|``, rad/s (> 0).
    omega : {'average', 'worst'} or array_like, shape (3,)
        The omega directions (a vector: its direction only; its length is ``w``).

    Returns
    -------
    float
        rad/s.

    Raises
    ------
    ValueError
        ``w`` not > 0; ``omega`` not a direction; ``sigma``, ``omega``, ``array`` as
        :func:`crb` (an array that does not observe omega, a bound beyond the float
        range).

    Examples
    --------
    >>> b = rms_bound(Array.paper(1.0), 7.6e-5 / 3**0.5, w=0.866, omega=[1, 1, 1])
    >>> round(b * 0.866 / 7.6e-5, 3)  # as crb's example: omega = (0.5, 0.5, 0.5) rad/s
    0.935
    """
    check_array(array)
    w = as_positive(w, "w", "rad/s")
    worst = isinstance(omega, str) and omega == "worst"
    dirs = _directions(omega)
    sig = _check_sigma(sigma, array.n_elements)
    traces = np.array([np.trace(crb(array, w * u, sig).omega) for u in dirs])
    return float(np.sqrt(traces.max() if worst else traces.mean()))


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
        raise ValueError(f"points: expected shape (n, 3) with n >= 1, got {P.shape}")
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
        White noise per element, m/s^2 (default :data:`PAPER_SIGMA`, the paper's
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
        raise TypeError(f"design_or_array: expected a Design or an errbudget.Array, got "
                        f"{type(design_or_array).__name__}")
    sig = float(_check_sigma(as_positive(sigma, "sigma", "m/s^2"), 1)[0])
    w = as_positive(w, "w", "rad/s")
    if omega is None:
        omega = settings.get("omega", "average")
    _directions(omega)  # checked before the work
    _, r_arr = bounding_sphere(arr.sensor_positions)
    if radius is None:
        region = settings.get("region")
        named = isinstance(region, tuple) and len(region) == 2 and region[0] == "sphere"
        R = float(region[1]) if named else r_arr
    else:
        R = as_positive(radius, "radius", "m")
        if r_arr > R * (1 + 1e-9):
            raise ValueError(f"radius: the array's sensors need a sphere of radius {r_arr:.6g} m (their smallest "
                             f"bounding sphere), more than the {R:.6g} m given")
    try:
        layouts = [Array.tetrahedron(R), Array.octahedron(R), Array.cube(R), _paper_in_sphere(R)]
    except ValueError as exc:
        raise ValueError(f"radius: the standard layouts of radius {R:.3g} m are no arrays ({exc})") from None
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


@dataclass
class OptimalLike:
    """The result of :func:`optimal_like`.

    Attributes
    ----------
    design : Design
        The optimum (objective A) of the array's sensor count in its bounding sphere
        (centred on the origin).
    gain : float
        ``rms_array / rms_design``: how many times the optimum lowers the bound (>= 1
        up to the optimiser's tolerance, about 1e-5, when the array is itself optimal).
    radius : float
        The sphere's radius R, m: that of the smallest sphere that bounds the array's
        sensors.
    centre : ndarray, shape (3,)
        That sphere's centre in the array's frame, m.
    rms_array : float
        The array's :func:`rms_bound`, rad/s.
    rms_design : float
        The design's, rad/s.
    """

    design: Design
    gain: float
    radius: float
    centre: np.ndarray
    rms_array: float
    rms_design: float


def optimal_like(array, sigma, w=1.0, omega="average", n_candidates=LIKE_CANDIDATES, roundings=200, seed=0):
    """The optimal array like a given one: as many sensors, in the same sphere.

    Runs :func:`optimize` (objective A, criterion 'fisher') for the array's sensor
    count: N triads if every head of ``array`` has three elements, else N single-axis
    elements (``kind='single'``, N its element count), in a sphere of the radius of the
    smallest sphere that bounds the array's sensors (:func:`bounding_sphere`: not the
    largest distance from their centroid, which is larger for an array such as the
    paper's, whose origin triad is off-centre). The bound does not depend on where an
    array sits (:func:`compare_layouts`), so the design, centred on the origin, is
    compared with the array where it is.

    Parameters
    ----------
    array : errbudget.Array
    sigma : float
        White noise per element, m/s^2 (> 0).
    w : float
        ``|omega|``, rad/s (> 0).
    omega : {'average', 'worst'} or array_like (3,)
        The omega directions of the design and of the bounds (:func:`rms_bound`).
    n_candidates : int
        Candidate positions (:func:`optimize`); default :data:`LIKE_CANDIDATES` (200),
        1.2-1.8 s for 4-8 triads on two cores.
    roundings : int
        Random roundings (:func:`optimize`).
    seed : int or sequence of int or numpy.random.SeedSequence

    Returns
    -------
    OptimalLike

    Raises
    ------
    TypeError, ValueError
        As :func:`optimize` and :func:`rms_bound`.

    Warns
    -----
    RelaxationWarning
        As :func:`optimize`.
    """
    check_array(array)
    sig = float(_check_sigma(as_positive(sigma, "sigma", "m/s^2"), 1)[0])
    w = as_positive(w, "w", "rad/s")
    rms_array = rms_bound(array, sig, w, omega)  # also checks omega, before the optimisation
    counts = np.bincount(array.sensor)
    kind, N = ("triads", array.n_sensors) if np.all(counts == 3) else ("single", array.n_elements)
    centre, R = bounding_sphere(array.sensor_positions)
    d = optimize(N, ("sphere", R), "A", omega, sigma=sig, n_candidates=n_candidates, seed=seed,
                 roundings=roundings, kind=kind)
    rms_design = d.rms_bound(sig, w)
    return OptimalLike(d, rms_array / rms_design, R, centre, rms_array, rms_design)
