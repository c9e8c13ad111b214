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
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validate import as_array, as_int, as_nonnegative, as_positive, as_vector
from ..model.geometry import Array, check_array, design_rows, model_rows
from .sensitivity import estimator_jacobian

__all__ = ["CRB", "Design", "OBJECTIVES", "crb", "design_objective", "fisher_information", "model_jacobian", "optimize"]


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
    return model_rows(array.positions, array.directions, omega)


def fisher_information(array, omega, sigma, gyro_sigma=None):
    """Per-sample Fisher information of (omega, alpha, s).

    Parameters
    ----------
    array : errbudget.Array
    omega : array_like, shape (3,) or (n, 3)
        rad/s.
    sigma : float or array_like, shape (E,)
        White noise of each element, m/s^2 (> 0).
    gyro_sigma : float, optional
        White noise of a three-axis gyro per component, rad/s (None: no gyro).

    Returns
    -------
    ndarray, shape (9, 9) or (n, 9, 9)
        In the units of (omega, alpha, s): (s/rad)^2 ... .
    """
    sig = np.broadcast_to(np.asarray(sigma, float), (array.n_elements,))
    A = model_jacobian(array, omega) / sig[:, None]
    F = np.swapaxes(A, -1, -2) @ A
    if gyro_sigma is not None:
        F = F.copy()
        F[..., :3, :3] += np.eye(3) / float(gyro_sigma) ** 2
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
        """
        e = np.asarray(omega_hat, float) - np.asarray(omega, float)
        return np.diag(self.omega) / e.var(axis=0, ddof=1)


def crb(array, omega, sigma, gyro_sigma=None):
    """Per-sample Cramer-Rao bound of (omega, alpha, s) for an array.

    Parameters
    ----------
    array : errbudget.Array
        Triads or single-axis elements.
    omega : array_like, shape (3,)
        Angular velocity, rad/s.
    sigma : float or array_like, shape (E,)
        White noise per element, m/s^2 (> 0).
    gyro_sigma : float, optional
        An added three-axis gyro's white noise, rad/s.

    Returns
    -------
    CRB

    Raises
    ------
    ValueError
        If the information is singular (the array does not observe omega at this
        omega, e.g. |omega| = 0 for an array without gyro), or an input is bad.

    Examples
    --------
    >>> b = crb(Array.paper(1.0), [0.5, 0.5, 0.5], 7.6e-5 / 3**0.5)
    >>> round(b.rms_omega * 0.866 / 7.6e-5, 3)  # per res/(l |omega|), |omega| = 0.866 rad/s
    0.935
    """
    check_array(array)
    w = as_vector(omega, "omega")
    sig = as_array(sigma, "sigma")
    if np.any(sig <= 0):
        raise ValueError(f"sigma: expected white noise > 0 m/s^2, got {sigma!r}")
    if gyro_sigma is not None:
        gyro_sigma = as_nonnegative(gyro_sigma, "gyro_sigma", "rad/s")
        if gyro_sigma == 0:
            raise ValueError("gyro_sigma: expected > 0 rad/s (None for no gyro)")
    F = fisher_information(array, w, sig, gyro_sigma)
    sv = np.linalg.svd(F, compute_uv=False)
    if sv[-1] <= 1e-12 * sv[0]:
        raise ValueError(f"omega: the Fisher information is singular at omega = {w} (smallest singular value "
                         f"{sv[-1]:.2g} of {sv[0]:.2g}); the array does not observe omega there (|omega| = 0?)")
    C = np.linalg.inv(F)
    C = 0.5 * (C + C.T)
    return CRB(C, C[:3, :3], C[3:6, 3:6], C[6:, 6:], float(np.sqrt(np.trace(C[:3, :3]))))


# --------------------------------------------------------------------------- optimal design
OBJECTIVES = ("A", "D", "E")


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
    if np.linalg.norm(w) == 0:
        raise ValueError("omega: expected a non-zero direction")
    return (w / np.linalg.norm(w))[None, :]


def _schur_omega(F):
    """The omega block of F^-1 inverted: F_ww - F_wp F_pp^-1 F_pw (..., 3, 3)."""
    Fww, Fwp, Fpp = F[..., :3, :3], F[..., :3, 3:], F[..., 3:, 3:]
    return Fww - Fwp @ np.linalg.solve(Fpp, np.swapaxes(Fwp, -1, -2))


def design_objective(positions, directions, omegas, objective="A", worst=False, sigma=1.0):
    """The design criterion of an array (smaller is better), on the omega information.

    ``A``: trace of the omega bound (rad^2/s^2 per unit |omega|^-2); ``D``:
    ``-log det`` of the omega information; ``E``: ``-lambda_min`` of it. Averaged
    over ``omegas`` (unit directions), or their worst case.

    Parameters
    ----------
    positions, directions : ndarray, shape (E, 3)
    omegas : ndarray, shape (k, 3)
    objective : {'A', 'D', 'E'}
    worst : bool
    sigma : float
        White noise per element, m/s^2.

    Returns
    -------
    float
        ``inf`` for an array that does not observe omega.
    """
    A = model_rows(positions, directions, np.asarray(omegas, float)) / sigma  # (k, E, 9), all directions at once
    F = np.swapaxes(A, 1, 2) @ A
    try:
        ev = np.linalg.eigvalsh(_schur_omega(F))  # (k, 3)
    except np.linalg.LinAlgError:
        return np.inf
    if np.any(ev[:, 0] <= 1e-12 * np.maximum(ev[:, -1], 1e-300)):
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
    """

    array: Array
    objective: str
    relaxed: float
    rounded: float
    refined: float
    settings: dict


def _candidates(region, n, rng):
    """Candidate positions in a region: ('sphere', R), ('box', (a, b, c)) or an (M, 3) list."""
    if isinstance(region, tuple) and len(region) == 2 and region[0] == "sphere":
        R = float(region[1])
        if not R > 0:
            raise ValueError(f"region: the sphere's radius must be > 0 m, got {region[1]!r}")
        m = int(0.8 * n)
        k = np.arange(m) + 0.5
        z = 1 - 2 * k / m
        phi = np.pi * (1 + 5**0.5) * k
        surf = np.stack([np.sqrt(1 - z**2) * np.cos(phi), np.sqrt(1 - z**2) * np.sin(phi), z], axis=1) * R
        v = rng.normal(size=(n - m, 3))
        inner = v / np.linalg.norm(v, axis=1, keepdims=True) * R * rng.uniform(0, 1, (n - m, 1)) ** (1 / 3)
        return np.vstack([surf, inner])
    if isinstance(region, tuple) and len(region) == 2 and region[0] == "box":
        half = np.broadcast_to(np.asarray(region[1], float), (3,))
        if np.any(half <= 0):
            raise ValueError(f"region: the box's half-sides must be > 0 m, got {region[1]!r}")
        # the optimum sits on the boundary: the corners, half the points on the faces, the rest inside
        corners = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], float)
        m = (n - 8) // 2
        face = rng.uniform(-1, 1, size=(m, 3))
        axis = rng.integers(0, 3, m)
        face[np.arange(m), axis] = np.sign(face[np.arange(m), axis])
        inner = rng.uniform(-1, 1, size=(n - 8 - m, 3))
        return np.vstack([corners, face, inner]) * half
    pts = as_array(region, "region", ndim=2)
    if pts.shape[1] != 3 or len(pts) == 0:
        raise ValueError(f"region: expected ('sphere', R), ('box', half_sides) or an (M, 3) list of positions, "
                         f"got shape {pts.shape}")
    return pts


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
    ``Array(..., nonlinear=True)``; the 'ml' estimator reads it).

    Parameters
    ----------
    n_sensors : int
        N triads (>= 4), or N single-axis elements (>= 9).
    region : ('sphere', R) or ('box', half_sides) or array_like (M, 3)
        m.
    objective : {'A', 'D', 'E'}
    omega : array_like (3,) or 'average' or 'worst'
        The omega direction the design is for, or 12 spread directions.
    sigma : float
        White noise per element, m/s^2 (scales the criterion only).
    n_candidates : int
        Candidate positions (for a sphere: 80 % on its surface).
    seed : int
    refine : bool
    roundings : int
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
    """
    import cvxpy as cp

    if isinstance(n_sensors, bool) or not isinstance(n_sensors, (int, float, np.integer, np.floating)) \
            or not float(n_sensors).is_integer():
        raise ValueError(f"n_sensors: expected a whole number of sensors, got {n_sensors!r}")
    N = int(n_sensors)
    sigma = as_positive(sigma, "sigma", "m/s^2")
    n_candidates = as_int(n_candidates, "n_candidates", minimum=1)
    roundings = as_int(roundings, "roundings", minimum=0)
    if not isinstance(refine, (bool, np.bool_)):
        raise TypeError(f"refine: expected True or False, got {refine!r}")
    if kind not in ("triads", "single"):
        raise ValueError(f"kind: expected 'triads' or 'single', got {kind!r}")
    if criterion not in ("fisher", "budget"):
        raise ValueError(f"criterion: expected 'fisher' or 'budget', got {criterion!r}")
    if criterion == "budget" and (objective != "A" or kind != "triads"):
        raise ValueError("criterion: 'budget' goes with objective 'A' and kind 'triads' (the linearised noise "
                         "covariance of the rotated-frame estimator)")
    if kind == "triads" and N < 4:
        raise ValueError(f"n_sensors: at least 4 triads (off one plane) are needed to observe omega, got {n_sensors!r}")
    if kind == "single" and N < 9:
        raise ValueError(f"n_sensors: at least 9 single-axis elements are needed to observe (omega, alpha, s), "
                         f"got {n_sensors!r}")
    if objective not in OBJECTIVES:
        raise ValueError(f"objective: expected one of {OBJECTIVES}, got {objective!r}")
    worst = isinstance(omega, str) and omega == "worst"
    dirs = _directions(omega)
    rng = np.random.default_rng(seed)
    if int(n_candidates) < N:
        raise ValueError(f"n_candidates: expected at least n_sensors = {N}, got {n_candidates!r}")
    tri = np.eye(3)
    if kind == "triads":
        cand = _candidates(region, int(n_candidates), rng)
        cdir = None
    else:
        sdir = _directions("average")  # 12 spread sensing directions (sign is irrelevant)
        pos = _candidates(region, max(int(n_candidates) // len(sdir), 1), rng)
        cand = np.repeat(pos, len(sdir), axis=0)
        cdir = np.tile(sdir, (len(pos), 1))
    if len(cand) < N:
        raise ValueError(f"region: {len(cand)} candidate positions for {N} sensors")

    def elements(P, Dd=None):
        if kind == "triads":
            return np.repeat(P, 3, axis=0), np.tile(tri, (len(P), 1))
        return P, Dd / np.linalg.norm(Dd, axis=1, keepdims=True)

    # F_i (9 x 9) of each candidate (a triad, or one element), for each direction; the relaxation in cvxpy
    Fi = []
    for w in dirs:
        if kind == "triads":
            rows = model_rows(np.repeat(cand, 3, axis=0), np.tile(tri, (len(cand), 1)), w).reshape(len(cand), 3, 9)
        else:
            rows = model_rows(cand, cdir, w)[:, None, :]  # (M, 1, 9)
        Fi.append(np.einsum("mki,mkj->mij", rows, rows) / sigma**2)
    wvar = cp.Variable(len(cand), nonneg=True)
    cons = [wvar <= 1, cp.sum(wvar) == N]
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
    for F_stack in Fi:
        Fw = cp.reshape(F_stack.reshape(len(cand), 81).T @ wvar, (9, 9), order="C")
        Fw = 0.5 * (Fw + Fw.T)
        if objective == "A":
            terms.append(sum(cp.matrix_frac(np.eye(9)[:, j], Fw) for j in range(3)))
        else:
            S = cp.Variable((3, 3), symmetric=True)
            cons.append(cp.bmat([[Fw[:3, :3] - S, Fw[:3, 3:]], [Fw[3:, :3], Fw[3:, 3:]]]) >> 0)
            terms.append(-cp.log_det(S) if objective == "D" else -cp.lambda_min(S))
    if worst:
        t = cp.Variable()
        cons += [t >= term for term in terms]
        goal = t
    else:
        goal = sum(terms) / len(terms)
    prob = cp.Problem(cp.Minimize(goal), cons)
    import warnings

    with warnings.catch_warnings():  # an 'optimal_inaccurate' relaxation is still a good start; its status is kept
        warnings.simplefilter("ignore", UserWarning)
        prob.solve(solver=cp.CLARABEL)
    if wvar.value is None:
        raise RuntimeError(f"the relaxation did not solve: {prob.status}")
    weights = np.clip(wvar.value, 0, 1)

    def value(P, Dd=None, crit=objective):
        if criterion == "budget":


            G = design_rows(*elements(P, Dd))
            try:
                C = np.linalg.inv(G.T @ G)[:9, :9]
            except np.linalg.LinAlgError:
                return np.inf
            vals = [sigma**2 * np.trace(FW @ C @ FW.T) for FW in FWs]
            return float(max(vals) if worst else np.mean(vals))
        return design_objective(*elements(P, Dd), dirs, crit, worst, sigma)

    def pick(idx):
        return cand[idx], (None if cdir is None else cdir[idx])

    best = np.argsort(-weights)[:N]
    best_val = value(*pick(best))
    p = np.clip(weights, 1e-12, None)
    p = p / p.sum()
    for _ in range(int(roundings)):
        idx = rng.choice(len(cand), N, replace=False, p=p)
        v = value(*pick(idx))
        if v < best_val:
            best, best_val = idx, v
    P0, D0 = pick(best)
    rounded = best_val
    P, Dd = P0, D0
    nv = 3 if kind == "triads" else 6  # variables per sensor: position (and direction)
    if refine and isinstance(region, tuple):
        from scipy.optimize import minimize

        def split(x):
            X = x.reshape(N, nv)
            return X[:, :3], (X[:, 3:] if nv == 6 else None)

        if region[0] == "sphere":
            R2 = float(region[1]) ** 2
            cons_s = [{"type": "ineq", "fun": lambda x, k=k: R2 - np.sum(split(x)[0][k] ** 2)} for k in range(N)]
            bounds = None
        else:
            half = np.broadcast_to(np.asarray(region[1], float), (3,))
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
        if region[0] == "sphere":
            rad = np.linalg.norm(Pr, axis=1, keepdims=True)
            Pr = np.where(rad > np.sqrt(R2), Pr * np.sqrt(R2) / np.maximum(rad, 1e-300), Pr)
        else:
            Pr = np.clip(Pr, -half, half)
        vr = value(Pr, Dr)
        if np.isfinite(vr) and vr < value(P, Dd):
            P, Dd = Pr, Dr
    label = f"optimised {N} {kind} ({objective}-{criterion}, {omega if isinstance(omega, str) else 'given'})"
    if kind == "triads":
        arr = Array.triads(P, name=label)
    else:
        pe, de = elements(P, Dd)
        arr = Array(pe, de, name=label, nonlinear=True)
    settings = {"region": region if isinstance(region, tuple) else "list", "n_candidates": len(cand), "kind": kind,
                "omega": omega if isinstance(omega, str) else list(map(float, omega)), "status": prob.status,
                "criterion": criterion}
    return Design(arr, objective, float(prob.value), float(rounded), float(value(P, Dd)), settings)
