"""A simulated run's Allan deviation against the analytic budget (:func:`compare_with_run`)."""
from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ..errors import InputError, InputTypeError
from .._validate import as_choice, as_float, as_int
from .allan_records import AllanBudget, AllanMismatchWarning, FirstOrderWarning
from .linear_budget import DOUBTFUL

__all__ = ["PROCESS_ALPHA", "AllanComparison", "compare_with_run", "mismatch_allowed"]


#: the power-law noise type (alpha of the rate PSD, NIST SP 1065) whose edf a point dominated by a process takes
#: (a ramp and a sinusoid are deterministic: their points take random-walk FM's edf, the smallest, hence the widest
#: interval)
PROCESS_ALPHA = {"white": 0, "flicker": -1, "random_walk": -2, "ramp": -2, "quantisation": 2, "periodic": -2}


@dataclass
class AllanComparison:
    """A measured Allan deviation (a simulated run) against the analytic budget, point by point.

    Attributes
    ----------
    tau : ndarray, shape (k,)
        s.
    measured, analytic : ndarray, shape (k,)
        The deviation of ``which`` (rad/s): the run's, the budget's.
    edf : ndarray, shape (k,)
        Equivalent degrees of freedom of each measured point: Greenhall's
        (:func:`errbudget.analysis.allan.edf_greenhall`) for the noise type of the
        point's dominant term (:data:`PROCESS_ALPHA`; Gauss-Markov: random-walk FM below
        its correlation time, white FM above), and for the total the edf of a sum of the
        correlated components, ``nu (sum lambda)^2 / sum lambda^2`` over the eigenvalues
        of the budget's 3 x 3 covariance at that tau.
    lo, hi : ndarray, shape (k,)
        The chi-squared interval of the measured point at level ``ci`` (rad/s).
    dominant : list of str
    ci : float
    min_edf : float
    """

    tau: np.ndarray
    measured: np.ndarray
    analytic: np.ndarray
    edf: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    dominant: list
    ci: float
    min_edf: float

    @property
    def used(self):
        """Points with ``edf >= min_edf`` (bool, (k,))."""
        return self.edf >= self.min_edf

    @property
    def inside(self):
        """The analytic value inside the measured point's interval (bool, (k,))."""
        return (self.analytic >= self.lo) & (self.analytic <= self.hi)

    @property
    def n_used(self):
        return int(self.used.sum())

    @property
    def n_outside(self):
        """Used points whose interval misses the analytic value."""
        return int((self.used & ~self.inside).sum())

    @property
    def expected_outside(self):
        """``(1 - ci) n_used``: what the level leaves outside by chance."""
        return (1.0 - self.ci) * self.n_used

    @property
    def ratio(self):
        """``analytic / measured`` (k,)."""
        return self.analytic / self.measured

    def worst_ratio(self):
        """The used point's ratio farthest from 1 (in log), or nan without one."""
        r = self.ratio[self.used]
        return float(r[np.argmax(np.abs(np.log(r)))]) if r.size else float("nan")


def compare_with_run(budget, adev, which="total", ci=0.99, min_edf=10.0, rate_index=0):
    """Compare a simulated run's Allan deviation with the analytic budget at the run's taus.

    Parameters
    ----------
    budget : AllanBudget
        Of the run's array, errors, rotation (the given direction) and ``dt``.
    adev : errbudget.analysis.allan.AllanDeviation
        Of ``omega_hat - omega`` of the run (three components).
    which : {'total', 0, 1, 2}
    ci : float
        Confidence level of the intervals, in (0, 1).
    min_edf : float
        Points with fewer degrees of freedom are reported but not counted.
    rate_index : int

    Returns
    -------
    AllanComparison

    Warns
    -----
    FirstOrderWarning
        When one sample of omega_hat errs by more than :data:`DOUBTFUL` of ``|omega|``
        over the run (:meth:`AllanBudget.sample_rms` after the run's length).
    """
    from scipy.stats import chi2

    from .allan import AllanDeviation, edf_greenhall

    if not isinstance(budget, AllanBudget):
        raise InputTypeError("budget", f"expected an AllanBudget, got {type(budget).__name__}")
    if not isinstance(adev, AllanDeviation):
        raise InputTypeError("adev", f"expected an AllanDeviation, got {type(adev).__name__}")
    ci = as_float(ci, "ci")
    if not 0 < ci < 1:
        raise InputError("ci", f"expected a level in (0, 1), got {ci!r}")
    min_edf = as_float(min_edf, "min_edf")
    if not budget.terms:
        raise InputError("budget", "its errors have no noise process, so it has no Allan deviation to compare with")
    r = as_int(rate_index, "rate_index", minimum=0, maximum=len(budget.rates) - 1)
    tau = np.asarray(adev.tau, float)
    m = np.asarray(adev.m)
    if adev.dev.shape[1] != 3:
        raise InputError("adev", f"expected three components, got {adev.dev.shape[1]}")
    if not np.allclose(tau / budget.dt, m, rtol=1e-9):
        raise InputError("adev", f"its tau0 differs from the budget's dt = {budget.dt:g} s")
    T = (int(adev.n_phase) - 1) * budget.dt
    rel = float(budget.sample_rms(T)[r] / budget.rates[r])
    if rel > DOUBTFUL:
        warnings.warn(f"first order is doubtful over this run: one sample of omega_hat errs by {rel:.3g} of |omega| "
                      f"= {budget.rates[r]:.3g} rad/s after {T:g} s (more than {DOUBTFUL:g}); the comparison measures "
                      "the nonlinearity", FirstOrderWarning, stacklevel=2)
    unit = budget._unit(budget.terms, tau)[:, r]  # (T, k)
    C = np.einsum("tij,tk->kij", np.stack([t.matrix[r] for t in budget.terms]), unit)  # (k, 3, 3)
    per = np.stack([np.trace(t.matrix[r]) * u for t, u in zip(budget.terms, unit)])  # (T, k)
    dom = np.argmax(per, axis=0)
    alpha = np.array([_alpha_of(budget.terms[d], t) for d, t in zip(dom, tau)])
    nu = np.array([edf_greenhall(a, 2, int(q), int(adev.n_phase)) for a, q in zip(alpha, m)])
    if isinstance(which, str):
        as_choice(which, "which", ("total",))
        lam = np.clip(np.linalg.eigvalsh(C), 0, None)
        s1, s2 = lam.sum(axis=1), (lam**2).sum(axis=1)
        edf = nu * np.where(s2 > 0, s1**2 / np.where(s2 > 0, s2, 1.0), 1.0)
        measured, analytic = np.asarray(adev.total), np.sqrt(np.trace(C, axis1=1, axis2=2))
    else:
        i = as_int(which, "which", minimum=0, maximum=2)
        edf, measured, analytic = nu, np.asarray(adev.dev[:, i]), np.sqrt(C[:, i, i])
    lo = measured * np.sqrt(edf / chi2.ppf(0.5 + ci / 2, edf))
    hi = measured * np.sqrt(edf / chi2.ppf(0.5 - ci / 2, edf))
    keys = budget.keys()
    out = AllanComparison(tau, measured, analytic, edf, lo, hi, [keys[d] for d in dom], ci, float(min_edf))
    allowed = mismatch_allowed(out.n_used, ci)
    if out.n_outside > allowed:
        k = int(np.flatnonzero(out.used & ~out.inside)[np.argmax(np.abs(np.log(out.ratio[out.used & ~out.inside])))])
        warnings.warn(f"the simulated run's Allan deviation lies outside the analytic budget's {ci:.0%} intervals at "
                      f"{out.n_outside} of {out.n_used} points with edf >= {min_edf:g} (chance allows {allowed}); the "
                      f"worst is {out.ratio[k]:.3g} times the budget at tau = {tau[k]:g} s (dominated there by "
                      f"{out.dominant[k]!r}): the budget leaves out what the run has", AllanMismatchWarning,
                      stacklevel=2)
    return out


def mismatch_allowed(n_used, ci):
    """The most points outside their ``ci`` intervals that chance explains: the 99.9 % quantile of
    ``Binomial(n_used, 1 - ci)`` (the points are taken as independent; neighbouring taus are correlated,
    which widens the real spread, so this errs towards warning).

    Parameters
    ----------
    n_used : int
    ci : float
        In (0, 1).

    Returns
    -------
    int
    """
    from scipy.stats import binom

    return int(binom.ppf(0.999, int(n_used), 1.0 - float(ci))) if n_used > 0 else 0


def _alpha_of(term, tau):
    if term.process == "gauss_markov":
        return -2 if tau < term.model.tc else 0
    return PROCESS_ALPHA[term.process]
