"""Geometry design: where to put the sensors of an array so that it measures omega best.

:func:`optimize` chooses the positions of N triads (or N single-axis elements and
their directions) that minimise a criterion of the omega information
(:mod:`~errbudget.analysis.design_criteria`): a convex relaxation over a candidate grid
(:mod:`~errbudget.analysis.relaxation`, with its certificate), rounded to N sensors and
refined locally. The problem is solved on a region of unit size with unit noise and
the design and its criteria are scaled back (the design is invariant: positions scale
with the region, the criteria by known powers of its size and of sigma), so the
solver sees well-scaled numbers whatever the units. :func:`optimal_like` designs the
optimum of an array's sensor count in its bounding sphere.

The design layer in modules: :mod:`~errbudget.analysis.cramer_rao` (the Fisher
information and the Cramer-Rao bound), :mod:`~errbudget.analysis.design_criteria` (the
criteria, :class:`Design`, :func:`rms_bound`), :mod:`~errbudget.analysis.relaxation`
(the certificate), :mod:`~errbudget.analysis.layouts` (the standard layouts compared)
and this module (the optimiser). Every name is importable from here.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .._validate import as_array, as_bool, as_choice, as_int, as_positive, as_seed, check_memory, warn_validity
from ..model.geometry import COND_MAX, Array, check_array, design_rows, model_rows
from .cramer_rao import CRB, check_sigma, crb, fisher_information, model_jacobian
from .design_criteria import OBJECTIVES, Design, design_objective, rescale_criterion, rms_bound, unit_criterion
from .design_criteria import omega_directions as _directions
from .layouts import ALREADY_OPTIMAL, LayoutRow, bounding_sphere, compare_layouts, layouts_text
from .relaxation import RELAXATION_GAP, RelaxationWarning, certify_relaxation
from .sensitivity import estimator_jacobian

__all__ = ["ALREADY_OPTIMAL", "CRB", "Design", "LayoutRow", "LIKE_CANDIDATES", "MAX_CANDIDATES", "MAX_ROUNDINGS", "OBJECTIVES",
           "OptimalLike", "RELAXATION_GAP", "bounding_sphere", "certify_relaxation",
           "compare_layouts", "crb", "design_objective", "fisher_information", "layouts_text", "model_jacobian",
           "optimal_like", "optimize", "rms_bound"]

MAX_CANDIDATES = 100_000  #: the convex relaxation has one weight per candidate (cvxpy's time grows fast beyond)
MAX_ROUNDINGS = 100_000  #: each costs one evaluation of the criterion: the cap bounds the time
#: the candidates :func:`optimal_like` uses: fewer than :func:`optimize`'s default, for its time, at a criterion
#: close to the default's (the figures: docs/theory/notes.rst)
LIKE_CANDIDATES = 200
_TRIAD = np.eye(3)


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
                raise InputError("region", f"the box's half-sides are one number or three, got shape {half.shape}")
            half = np.broadcast_to(half, (3,))
            if np.any(half <= 0):
                raise InputError("region", f"the box's half-sides must be > 0 m, got {region[1]!r}")
            L = float(half.max())
            return ("box", half / L), L
        raise InputError("region", "expected ('sphere', R), ('box', half_sides) or an (M, 3) list of positions, "
                         f"got {region[0]!r}")
    pts = as_array(region, "region", ndim=2)
    if pts.shape[1] != 3 or len(pts) == 0:
        raise InputError("region", "expected ('sphere', R), ('box', half_sides) or an (M, 3) list of positions, "
                         f"got shape {pts.shape}")
    L = float(np.max(np.hypot.reduce(pts, axis=1)))
    if not L > 0:
        raise InputError("region", "every candidate position is at the origin")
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
    as an LMI. A: minimise ``trace(E^T F^-1 E)`` (E the omega columns: one ``matrix_frac``, one
    LMI per direction); D: maximise ``log det S``;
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
        objective 'A' only: it is ``matrix_frac(F_W^T, G^T G)``, convex in the weights.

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
    N, sigma_in, n_candidates, roundings, refine, kind, criterion, objective = _checked_settings(
        n_sensors, sigma, n_candidates, roundings, refine, kind, criterion, objective)
    worst = isinstance(omega, str) and omega == "worst"
    dirs = _directions(omega)
    rng = np.random.default_rng(as_seed(seed))
    if n_candidates < N:
        raise InputError("n_candidates", f"expected at least n_sensors = {N}, got {n_candidates!r}")
    spec, L = _region(region)
    check_memory(8.0 * 3 * n_candidates * len(dirs) * (144 if criterion == "budget" else 81), "n_candidates",
                 f"the information of {n_candidates} candidates for {len(dirs)} omega directions")
    cand, cdir = _candidate_set(spec, kind, n_candidates, N, rng)
    place = _Placement(kind, objective, criterion, worst, dirs, cand, cdir)
    prob, wvar, cons, terms, eig_cons, blocks = _relaxation(place, N)
    if not np.isfinite(place.value(*place.pick(np.arange(len(cand))))):  # even every candidate at once
        raise InputError("region", f"its {len(cand)} candidate positions do not observe omega (coplanar, or all on a "
                         "line?): no choice of sensors among them has a finite criterion")
    _solve(prob, wvar, len(cand))
    status, solver, iterations, gap, verified = _certified(prob, wvar, cons, terms, eig_cons, blocks, N, place)
    P0, D0, rounded = _rounded(place, np.clip(wvar.value, 0, 1), N, roundings, rng)
    P, Dd = P0, D0
    if refine and isinstance(spec, tuple):
        P, Dd = _refined(place, spec, P0, D0, N)
    relaxed, rounded, refined = (rescale_criterion(v, objective, sigma_in, L)
                                 for v in (float(prob.value), rounded, place.value(P, Dd)))
    arr = _design_array(place, P, Dd, L, N, omega, region)
    named = isinstance(region, (tuple, list)) and len(region) == 2 and isinstance(region[0], str)
    settings = {"region": tuple(region) if named else "list", "n_candidates": len(cand), "kind": kind,
                "omega": omega if isinstance(omega, str) else list(map(float, omega)), "status": status,
                "criterion": criterion, "sigma": sigma_in, "solver": solver, "iterations": iterations,
                "relaxation_gap": float(gap), "verified": verified}
    return Design(arr, objective, relaxed, rounded, refined, settings, status, solver, float(gap), verified)


def _checked_settings(n_sensors, sigma, n_candidates, roundings, refine, kind, criterion, objective):
    """:func:`optimize`'s scalar settings, checked: (N, sigma, n_candidates, roundings, refine, kind, criterion,
    objective)."""
    N = as_int(n_sensors, "n_sensors")
    sigma_in = as_positive(sigma, "sigma", "m/s^2")
    check_sigma(sigma_in, 1)
    n_candidates = as_int(n_candidates, "n_candidates", minimum=1, maximum=MAX_CANDIDATES)
    roundings = as_int(roundings, "roundings", minimum=0, maximum=MAX_ROUNDINGS)
    refine = as_bool(refine, "refine")
    kind = as_choice(kind, "kind", ("triads", "single"))
    criterion = as_choice(criterion, "criterion", ("fisher", "budget"))
    objective = as_choice(objective, "objective", OBJECTIVES)
    if criterion == "budget" and (objective != "A" or kind != "triads"):
        raise InputError("criterion", "'budget' goes with objective 'A' and kind 'triads' (the linearised noise "
                         "covariance of the rotated-frame estimator)")
    if kind == "triads" and N < 4:
        raise InputError("n_sensors", "at least 4 triads (off one plane) are needed to observe omega, got "
                         f"{n_sensors!r}")
    if kind == "single" and N < 9:
        raise InputError("n_sensors", "at least 9 single-axis elements are needed to observe (omega, alpha, s), "
                         f"got {n_sensors!r}")
    return N, sigma_in, n_candidates, roundings, refine, kind, criterion, objective


def _candidate_set(spec, kind, n_candidates, N, rng):
    """The candidates in a region of unit size: (positions (M, 3), None) for triads, (positions, directions) for
    single-axis elements (12 spread directions at each of ``n_candidates / 12`` positions)."""
    if kind == "triads":
        cand = _candidates(spec, int(n_candidates), rng)
        cdir = None
    else:
        sdir = _directions("average")  # 12 spread sensing directions (sign is irrelevant)
        pos = _candidates(spec, max(int(n_candidates) // len(sdir), 1), rng)
        cand = np.repeat(pos, len(sdir), axis=0)
        cdir = np.tile(sdir, (len(pos), 1))
    if len(cand) < N:
        raise InputError("region", f"{len(cand)} candidate positions for {N} sensors")
    if kind == "triads" and np.linalg.matrix_rank(np.column_stack([cand, np.ones(len(cand))])) < 4:
        raise InputError("region", "its candidate positions are coplanar (or collinear): triads need four off one "
                         "plane to determine W")
    return cand, cdir


class _Placement:
    """The candidates of one optimisation, and the criterion of a choice among them (unit size and noise)."""

    def __init__(self, kind, objective, criterion, worst, dirs, cand, cdir):
        self.kind, self.objective, self.criterion, self.worst = kind, objective, criterion, worst
        self.dirs, self.cand, self.cdir = dirs, cand, cdir
        # d omega_hat / d vec(W), (3, 9) per direction: the rotated-frame estimator's sensitivity ('budget')
        self.FWs = list(estimator_jacobian(dirs)) if criterion == "budget" else None

    def elements(self, P, Dd=None):
        """Element positions and unit directions of sensors at P (triads, or single-axis along Dd)."""
        if self.kind == "triads":
            return np.repeat(P, 3, axis=0), np.tile(_TRIAD, (len(P), 1))
        return P, Dd / np.linalg.norm(Dd, axis=1, keepdims=True)

    def pick(self, idx):
        """The positions (and directions) of the candidates ``idx``."""
        return self.cand[idx], (None if self.cdir is None else self.cdir[idx])

    def refused(self, P):
        """True for triads that errbudget.Array would refuse: the scaled design's condition number (positions
        over their extent, errbudget.model.geometry) beyond COND_MAX, or rank deficient."""
        if self.kind != "triads":
            return False  # single-axis designs are read as nonlinear arrays (by 'ml'), not by least squares
        rho = np.max(np.hypot.reduce(P, axis=1))
        if not rho > 0:
            return True
        sv = np.linalg.svd(design_rows(*self.elements(P / rho)), compute_uv=False)
        return not sv[-1] * COND_MAX > sv[0]

    def value(self, P, Dd=None, crit=None):
        """The criterion of sensors at P (and Dd) at unit noise; ``crit`` another objective than the design's."""
        if self.refused(P):
            return np.inf
        if self.criterion == "budget":
            G = design_rows(*self.elements(P, Dd))
            C = np.linalg.inv(G.T @ G)[:9, :9]  # well conditioned: refused() tested G
            vals = [np.trace(FW @ C @ FW.T) for FW in self.FWs]
            return float(max(vals) if self.worst else np.mean(vals))
        return unit_criterion(*self.elements(P, Dd), self.dirs, self.objective if crit is None else crit, self.worst)


def _relaxation(place, N):
    """The convex relaxation over the candidates (cvxpy): (problem, weights, constraints, terms, the E
    objective's constraints ``S_j >= t_j I``, the certificate's blocks (rows (M, k, n), selector (n, 3)) per
    direction)."""
    import cvxpy as cp

    wvar = cp.Variable(len(place.cand), nonneg=True)
    cons = [wvar <= 1, cp.sum(wvar) == N]
    if place.criterion == "budget":
        terms, blocks = _budget_terms(place, wvar)
        eig_cons = []
    else:
        terms, blocks, eig_cons = _fisher_terms(place, wvar, cons)
    cons += eig_cons
    if place.worst:
        t = cp.Variable()
        cons += [t >= term for term in terms]
        goal = t
    else:
        goal = sum(terms) / len(terms)
    return cp.Problem(cp.Minimize(goal), cons), wvar, cons, terms, eig_cons, blocks


def _fisher_terms(place, wvar, cons):
    """The relaxation's terms on the Fisher information, one per direction (the LMIs of D and E appended to
    ``cons``): (terms, blocks, the E objective's constraints)."""
    import cvxpy as cp

    cand = place.cand
    eig_cons, terms, blocks = [], [], []  # E: S_j >= t_j I, one per direction
    for w in place.dirs:  # F_i (9 x 9) of each candidate (a triad, or one element)
        if place.kind == "triads":
            rows = model_rows(np.repeat(cand, 3, axis=0), np.tile(_TRIAD, (len(cand), 1)), w).reshape(len(cand), 3, 9)
        else:
            rows = model_rows(cand, place.cdir, w)[:, None, :]  # (M, 1, 9)
        F_stack = np.einsum("mki,mkj->mij", rows, rows)
        blocks.append((rows, np.eye(9)[:, :3]))
        Fw = cp.reshape(F_stack.reshape(len(cand), 81).T @ wvar, (9, 9), order="C")
        Fw = 0.5 * (Fw + Fw.T)
        if place.objective == "A":
            terms.append(cp.matrix_frac(np.eye(9)[:, :3], Fw))  # trace(E^T F^-1 E): one LMI, not one per column
            continue
        S = cp.Variable((3, 3), symmetric=True)
        cons.append(cp.bmat([[Fw[:3, :3] - S, Fw[:3, 3:]], [Fw[3:, :3], Fw[3:, 3:]]]) >> 0)
        if place.objective == "D":
            terms.append(-cp.log_det(S))
        else:  # lambda_min(S) as max t with S >= t I: the constraint's multiplier is the certificate's Z
            t_min = cp.Variable()
            eig_cons.append(S - t_min * np.eye(3) >> 0)
            terms.append(-t_min)
    return terms, blocks, eig_cons


def _budget_terms(place, wvar):
    """The relaxation's terms of the 'budget' criterion, ``matrix_frac(F_W^T, G^T G)`` per direction, and the
    certificate's blocks."""
    import cvxpy as cp

    cand = place.cand
    Gk = np.stack([design_rows(np.repeat(c[None], 3, 0), _TRIAD) for c in cand])  # (M, 3, 12)
    Mk = np.einsum("mki,mkj->mij", Gk, Gk).reshape(len(cand), 144)
    GG = cp.reshape(Mk.T @ wvar, (12, 12), order="C")
    GG = 0.5 * (GG + GG.T)
    terms, blocks = [], []
    for FW in place.FWs:
        sel = np.hstack([FW, np.zeros((3, 3))]).T  # (12, 3): F_W on W's 9 entries, 0 on the 3 others
        terms.append(cp.matrix_frac(sel, GG))  # sum_j f_j^T (G^T G)^-1 f_j as one LMI
        blocks.append((Gk, sel))
    return terms, blocks


def _solve(prob, wvar, n_cand):
    """Solve the relaxation (CLARABEL); a failure is refused naming ``region``."""
    import cvxpy as cp

    with warnings.catch_warnings():  # cvxpy's own warning of an inaccurate solution: ours below says what it means
        warnings.simplefilter("ignore", UserWarning)
        try:
            prob.solve(solver=cp.CLARABEL)
        except cp.error.SolverError:
            # the data are of unit scale (region and sigma normalised): what is left is the geometry of the
            # candidates (SCS, the other conic solver installed, takes minutes on such a problem)
            raise InputError("region", f"the convex relaxation over its {n_cand} candidates did not solve (CLARABEL "
                             "failed): a region this thin, or this few candidates, makes it numerically ill-posed; "
                             "widen the region or give more candidates") from None
    if wvar.value is None:
        raise RuntimeError(f"the relaxation did not solve: {prob.status}")


def _certified(prob, wvar, cons, terms, eig_cons, blocks, N, place):
    """The solver's report and the certificate of its solution: (status, solver, iterations, gap, verified); a
    certificate that fails warns (RelaxationWarning)."""
    status, solver, iterations = _solver_report(prob)
    mu = None
    if place.worst:  # the multipliers of t >= term_j: the weights of the directions at the minimax optimum
        mu = np.array([float(c.dual_value) if c.dual_value is not None else 0.0 for c in cons[-len(terms):]])
    Z = None
    if eig_cons:  # the multipliers of S_j >= t_j I (PSD, trace 1 at the optimum; normalised in the certificate)
        Z = [None if c.dual_value is None else np.asarray(c.dual_value, float) for c in eig_cons]
    upper, lower = certify_relaxation(blocks, wvar.value, N, place.objective, place.worst, mu, Z=Z)
    solved = float(prob.value)
    scale = max(abs(upper), 1.0) if np.isfinite(upper) else np.inf
    gap = (upper - lower) / scale if np.isfinite(scale) else np.inf
    verified = bool(gap <= RELAXATION_GAP and lower - RELAXATION_GAP * scale <= solved <= upper + RELAXATION_GAP * scale)
    if not verified:
        warn_validity(f"optimize: the convex relaxation over {len(place.cand)} candidates ended with status {status!r} "
                      f"({solver}, {iterations} iterations: {_STATUS_MEANING.get(status, 'not solved to tolerance')}) "
                      f"and its certificate fails: the relaxation's optimum lies in [{lower:.8g}, {upper:.8g}] "
                      f"(relative gap {gap:.3g}, accepted up to {RELAXATION_GAP:g}) and the solver's value is {solved:.8g}; its value "
                      f"'relaxed' is a lower bound on the criterion only to that accuracy (the rounded and refined "
                      f"designs are evaluated exactly)", RelaxationWarning)
    return status, solver, iterations, gap, verified


def _rounded(place, weights, N, roundings, rng):
    """The relaxation rounded to N sensors: the N largest weights, or the best of ``roundings`` draws in
    proportion to them: (positions, directions or None, criterion)."""
    best = np.argsort(-weights)[:N]
    best_val = place.value(*place.pick(best))
    p = np.clip(weights, 1e-12, None)
    p = p / p.sum()
    for _ in range(int(roundings)):
        idx = rng.choice(len(place.cand), N, replace=False, p=p)
        v = place.value(*place.pick(idx))
        if v < best_val:
            best, best_val = idx, v
    if not np.isfinite(best_val):
        raise InputError("region", f"no rounding of the relaxation to {N} sensors observes omega (try more "
                         "roundings or candidates)")
    P0, D0 = place.pick(best)
    return P0, D0, best_val


def _refined(place, spec, P0, D0, N):
    """The positions (and directions) refined locally within the region (SLSQP), if that lowers the criterion."""
    from scipy.optimize import minimize

    nv = 3 if place.kind == "triads" else 6  # variables per sensor: position (and direction)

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
    crit = "D" if place.objective == "E" else place.objective
    # SLSQP with numerical gradients: 6 N variables for single-axis elements, so fewer iterations
    res = minimize(lambda x: place.value(*split(x), crit=crit), x0.ravel(), method="SLSQP", constraints=cons_s,
                   bounds=bounds, options={"maxiter": 200 if nv == 3 else 50, "ftol": 1e-10 if nv == 3 else 1e-8})
    Pr, Dr = split(res.x)
    # an unfinished SLSQP run may sit slightly outside: project back onto the region
    if spec[0] == "sphere":
        rad = np.linalg.norm(Pr, axis=1, keepdims=True)
        Pr = np.where(rad > np.sqrt(R2), Pr * np.sqrt(R2) / np.maximum(rad, 1e-300), Pr)
    else:
        Pr = np.clip(Pr, -half, half)
    vr = place.value(Pr, Dr)
    if np.isfinite(vr) and vr < place.value(P0, D0):
        return Pr, Dr
    return P0, D0


def _design_array(place, P, Dd, L, N, omega, region):
    """The design as an errbudget.Array, scaled back to the region's size L; refused naming ``region`` when it is
    no array errbudget can read."""
    label = (f"optimised {N} {place.kind} ({place.objective}-{place.criterion}, "
             f"{omega if isinstance(omega, str) else 'given'})")
    try:
        if place.kind == "triads":
            return Array.triads(P * L, name=label)
        pe, de = place.elements(P, Dd)
        return Array(pe * L, de, name=label, nonlinear=True)
    except ValueError as exc:  # the optimum of this region is no array errbudget can read
        raise InputError("region", f"the best {N} {place.kind} found in {region!r:.60} do not make an observable "
                         f"array ({exc})") from None


_STATUS_MEANING = {"optimal_inaccurate": "the solver met only its reduced tolerances (CLARABEL 'AlmostSolved': "
                                         "relative gap 5e-5 and feasibility 1e-4 instead of 1e-8)"}


def _solver_report(prob):
    """(status, solver name, iterations) of a solved cvxpy problem."""
    stats = getattr(prob, "solver_stats", None)
    solver = str(getattr(stats, "solver_name", "") or "CLARABEL")
    iters = getattr(stats, "num_iters", None)
    return str(prob.status), solver, (int(iters) if iters is not None else -1)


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
        Candidate positions (:func:`optimize`); default :data:`LIKE_CANDIDATES` (200).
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
    sig = float(check_sigma(as_positive(sigma, "sigma", "m/s^2"), 1)[0])
    w = as_positive(w, "w", "rad/s")
    rms_array = rms_bound(array, sig, w, omega)  # also checks omega, before the optimisation
    counts = np.bincount(array.sensor)
    kind, N = ("triads", array.n_sensors) if np.all(counts == 3) else ("single", array.n_elements)
    centre, R = bounding_sphere(array.sensor_positions)
    d = optimize(N, ("sphere", R), "A", omega, sigma=sig, n_candidates=n_candidates, seed=seed,
                 roundings=roundings, kind=kind)
    rms_design = d.rms_bound(sig, w)
    return OptimalLike(d, rms_array / rms_design, R, centre, rms_array, rms_design)
