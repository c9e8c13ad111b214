"""Design criteria of an array on its omega information, and the design record.

The A criterion of a design on a region of size L at noise sigma,
``A = mean_j trace(CRB_omega(u_j))`` over unit omega directions u_j, gives the bound on
the rms error of omega_hat (the omega bound scales as ``sigma^2 / (|omega|^2 L^2)``:
J is linear in omega and in the positions, H's columns only rescale)

.. math:: \\mathrm{rms} = \\sqrt{A_1}\\, \\sigma / (|\\omega|\\, L)
          = \\sqrt{A(\\sigma, L)} / |\\omega|   \\quad \\mathrm{rad/s},

with A_1 the criterion at unit noise, unit size and unit |omega|. The criteria are
evaluated on the problem of unit size and unit noise and scaled back
(:func:`rescale_criterion`), so that the test of observability does not depend on
the size of the array. :func:`rms_bound` computes the bound from
:func:`~errbudget.analysis.cramer_rao.crb` for any array.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .._validate import as_array, as_bool, as_choice, as_positive, as_vector, as_vectors
from ..model.geometry import Array, check_array, model_rows
from .cramer_rao import check_sigma, crb

__all__ = ["OBJECTIVES", "Design", "design_objective", "omega_directions", "rescale_criterion", "rms_bound",
           "unit_criterion"]

OBJECTIVES = ("A", "D", "E")


def omega_directions(spec, n=12):
    """Unit omega directions for a criterion: one given vector, or a fixed spread set.

    Parameters
    ----------
    spec : {'average', 'worst'} or array_like, shape (3,)
        A direction (non-zero; its length does not matter), or n spread directions
        (a Fibonacci lattice on the sphere) for either keyword.
    n : int
        Spread directions.

    Returns
    -------
    ndarray, shape (1, 3) or (n, 3)

    Raises
    ------
    ValueError
        Naming ``omega``.
    """
    if isinstance(spec, str):
        if spec not in ("average", "worst"):
            raise InputError("omega", f"expected a direction (3,), 'average' or 'worst', got {spec!r}")
        k = np.arange(n) + 0.5
        z = 1 - 2 * k / n
        phi = np.pi * (1 + 5**0.5) * k
        rho = np.sqrt(1 - z**2)
        return np.stack([rho * np.cos(phi), rho * np.sin(phi), z], axis=1)
    w = as_vector(spec, "omega")
    big = np.max(np.abs(w))
    if big == 0:
        raise InputError("omega", "expected a non-zero direction")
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
        scaled to unit size with unit noise and scaled back
        (:func:`rescale_criterion`), so the test of observability does not depend on
        the array's size.

    Raises
    ------
    ValueError
        A bad shape or value (naming it); ``sigma`` when the criterion scaled back is
        beyond the float range.
    """
    P = as_array(positions, "positions", ndim=2)
    if P.shape[1] != 3 or len(P) == 0:
        raise InputError("positions", f"expected shape (E, 3) with E >= 1, got {P.shape}")
    Dd = as_array(directions, "directions", ndim=2)
    if Dd.shape != P.shape:
        raise InputError("directions", f"expected shape {P.shape} (one per position), got {Dd.shape}")
    O = as_vectors(omegas, "omegas").reshape(-1, 3)
    if len(O) == 0:
        raise InputError("omegas", "expected at least one direction, got shape (0, 3)")
    objective = as_choice(objective, "objective", OBJECTIVES)
    worst = as_bool(worst, "worst")
    sigma = float(check_sigma(as_positive(sigma, "sigma", "m/s^2"), 1)[0])
    L = float(np.max(np.hypot.reduce(P, axis=1)))
    if not L > 0:
        return np.inf  # every element at the origin observes nothing of omega
    big = np.max(np.abs(O), axis=1, keepdims=True)
    O = O / np.where(big > 0, big, 1.0)  # largest component 1 (no overflow or underflow in the norm)
    O = O / np.linalg.norm(O, axis=1, keepdims=True).clip(1.0)  # unit directions (a zero row stays 0)
    # on the unit-size array with unit noise, scaled back: the test of observability does not depend on the
    # size, and a criterion beyond the float range is refused rather than returned as inf
    return rescale_criterion(unit_criterion(P / L, Dd, O, objective, worst), objective, sigma, L)


def rescale_criterion(v, objective, sigma, L):
    """A criterion of the problem of unit size and unit noise, in the units of size L and noise sigma.

    A (and 'budget') times ``(sigma/L)^2``, E over it, D plus ``6 log(sigma/L)``; inf stays inf.

    Parameters
    ----------
    v : float
        The criterion at unit size and noise.
    objective : {'A', 'D', 'E'}
    sigma : float
        Noise per element, m/s^2.
    L : float
        Size of the array or region, m.

    Returns
    -------
    float

    Raises
    ------
    ValueError
        ``sigma``: the criterion scaled back is beyond the float range.
    """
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
        raise InputError("sigma", f"the criterion {v:.3g} of the unit problem, scaled by (sigma / L)^2 with sigma = "
                         f"{sigma:.3g} m/s^2 and the array's size L = {L:.3g} m, is beyond the float range")
    return float(out)


def unit_criterion(positions, directions, omegas, objective, worst):
    """:func:`design_objective` at unit noise, without the checks (the inner loop of the optimiser).

    Parameters
    ----------
    positions, directions : ndarray, shape (E, 3)
        Element positions (of unit size) and unit sensing directions.
    omegas : ndarray, shape (k, 3)
        Unit omega directions.
    objective : {'A', 'D', 'E'}
    worst : bool
        The largest over the directions, else their mean.

    Returns
    -------
    float
        ``inf`` for a design that does not observe omega or whose information is not
        finite.
    """
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        A = model_rows(positions, directions, omegas)  # (k, E, 9), all directions at once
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
    """The result of :func:`~errbudget.analysis.design.optimize`.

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
        The certified relative gap of the relaxation
        (:func:`~errbudget.analysis.relaxation.certify_relaxation`): its optimum lies
        within ``gap * max(|relaxed|, 1)`` of :attr:`relaxed` (at unit size and noise);
        nan for a Design built by hand.
    verified : bool
        ``gap <= RELAXATION_GAP`` (:data:`~errbudget.analysis.relaxation.RELAXATION_GAP`)
        and the solver's value within the certified bounds (else
        :func:`~errbudget.analysis.design.optimize` warns,
        :class:`~errbudget.errors.RelaxationWarning`, whatever the status).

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


def rms_bound(array, sigma, w=1.0, omega="average"):
    """The Cramer-Rao bound on the rms error of omega_hat, rad/s, over omega directions.

    The rms of ``||omega_hat - omega||`` that no unbiased estimator beats per sample,
    ``sqrt(mean_j trace(crb(array, w u_j, sigma).omega))`` over the unit directions u_j
    :func:`~errbudget.analysis.design.optimize` designs for (the 12 spread directions for ``'average'``, their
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
    dirs = omega_directions(omega)
    sig = check_sigma(sigma, array.n_elements)
    traces = np.array([np.trace(crb(array, w * u, sig).omega) for u in dirs])
    return float(np.sqrt(traces.max() if worst else traces.mean()))
