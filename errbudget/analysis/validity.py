"""The validity checks of a run: its sign flips, its linearisation, and its summary taken chunk by chunk.

A run of :mod:`errbudget.analysis.simulation` is flagged when the prior lost the sign of
omega on more than :data:`SIGN_FLIP_LIMIT` of its samples (a flipped sample is off by
about ``2 |omega|``), or when its rms error per sample, the sign flips aside, exceeds
:data:`errbudget._validate.DOUBTFUL` of its mean ``|omega|`` (the estimator outside its
linear regime). This module holds the sums those checks need (:func:`validity_sums`,
in blocks; :func:`validity_kernel`, compiled), the warning texts, and
:class:`RunningSummary`, the summary of a run that is not kept (a streamed file).
"""
from __future__ import annotations

import numpy as np
from numba import njit

from .._validate import DOUBTFUL, LinearisationWarning, SignFlipWarning, warn_validity
from ..estimation import registry

__all__ = ["SIGN_FLIP_LIMIT", "RunningSummary", "linearisation_text", "prior_of", "relative_error", "sign_flip_text",
           "validity_kernel", "validity_sums", "warn_run"]

#: the fraction of sign-flipped samples above which a run is flagged
#: (:meth:`~errbudget.analysis.simulation.SimulationResult.summary`).
#: A flipped sample is off by about ``2 |omega|``, so at 1 % the flips alone add about ``0.02 |omega|`` to the
#: mean error norm: more than the sensors' own error in every run worth making (the paper's runs err by
#: 1e-8 to 1e-4 of |omega|), so such a run measures the lost sign, not the array. Below it, a few isolated
#: flips in the tails of the noise are reported as a count only.
SIGN_FLIP_LIMIT = 0.01
_SUM_BLOCK = 1 << 16  #: samples per block of :func:`validity_sums`


class RunningSummary:
    """The sums behind :meth:`~errbudget.analysis.simulation.SimulationResult.summary`, accumulated chunk by
    chunk (O(1) memory): :meth:`add` each chunk, then :meth:`summary`."""

    def __init__(self):
        self.n, self.en_sum, self.en_max = 0, 0.0, 0.0
        self.e_sum, self.e2_sum = np.zeros(3), np.zeros(3)
        self.flips, self.sq, self.speed = 0, 0.0, 0.0

    def add(self, omega_hat, omega):
        """Add a chunk's samples.

        Parameters
        ----------
        omega_hat, omega : ndarray, shape (m, 3)
            Estimate and truth, rad/s.
        """
        for i in range(0, len(omega_hat), _SUM_BLOCK):
            e = omega_hat[i:i + _SUM_BLOCK] - omega[i:i + _SUM_BLOCK]
            en = np.linalg.norm(e, axis=1)
            self.en_sum += float(en.sum())
            self.en_max = max(self.en_max, float(en.max()))
            self.e_sum += e.sum(axis=0)
            self.e2_sum += np.einsum("ij,ij->j", e, e)
        f_, s_, v_ = validity_sums(omega_hat, omega)
        self.n += len(omega_hat)
        self.flips, self.sq, self.speed = self.flips + f_, self.sq + s_, self.speed + v_

    def summary(self, dt, prior=None, estimator=None):
        """The dict of :meth:`~errbudget.analysis.simulation.SimulationResult.summary` (the same keys; sums
        in another order: equal to about 1e-15 relative).

        Parameters
        ----------
        dt : float
            Sample interval, s.
        prior : {'self', 'true'} or None
            The prior's name (None: a GyroPrior or a Gyroscope).
        estimator : str, optional
            The estimator's name.

        Returns
        -------
        dict
        """
        n = self.n
        texts = [sign_flip_text(self.flips, n, prior), linearisation_text(self.sq, self.speed, n, estimator)]
        return {
            "samples": n,
            "duration_s": n * dt,
            "mean_error_norm": self.en_sum / n,
            "rms_error": [float(v) for v in np.sqrt(self.e2_sum / n)],
            "mean_error": [float(v) for v in self.e_sum / n],
            "max_error_norm": self.en_max,
            "sign_flips": self.flips,
            "sign_flip_fraction": self.flips / n,
            "sign_flip_limit": SIGN_FLIP_LIMIT,
            "relative_error": relative_error(self.sq, self.speed, n),
            "relative_error_limit": DOUBTFUL,
            "warnings": [t for t in texts if t],
        }


def validity_sums(omega_hat, omega):
    """The sums the validity checks of a run need, in blocks of samples.

    Parameters
    ----------
    omega_hat, omega : ndarray, shape (m, 3)
        Estimate and truth, rad/s.

    Returns
    -------
    flips : int
        Samples with ``omega_hat . omega < 0``.
    sq : float
        Sum over the samples of ``||omega_hat - s omega||^2`` with ``s = -1`` on a flipped sample, else +1
        (the error the sign flips aside), rad^2/s^2.
    speed : float
        Sum of ``|omega|``, rad/s.
    """
    flips, sq, speed = 0, 0.0, 0.0
    for i in range(0, len(omega_hat), _SUM_BLOCK):  # in blocks: a few (block, 3) temporaries whatever m
        wh, w = omega_hat[i:i + _SUM_BLOCK], omega[i:i + _SUM_BLOCK]
        flipped = np.einsum("ij,ij->i", wh, w) < 0
        d = wh - np.where(flipped[:, None], -w, w)
        flips += int(np.count_nonzero(flipped))
        sq += float(np.einsum("ij,ij->", d, d))
        speed += float(np.linalg.norm(w, axis=1).sum())
    return flips, sq, speed


@njit(cache=True, nogil=True)
def validity_kernel(omega_hat, omega):
    """The sums of :func:`validity_sums` in one compiled pass (summed in sample order: they equal
    :func:`validity_sums`'s to rounding; only the run's warnings read them).

    Parameters
    ----------
    omega_hat, omega : ndarray, shape (m, 3)
        rad/s (``omega`` may be a broadcast view).

    Returns
    -------
    flips : int
    sq : float
        rad^2/s^2.
    speed : float
        rad/s.
    """
    flips, sq, speed = 0, 0.0, 0.0
    for i in range(omega_hat.shape[0]):
        h0, h1, h2 = omega_hat[i, 0], omega_hat[i, 1], omega_hat[i, 2]
        w0, w1, w2 = omega[i, 0], omega[i, 1], omega[i, 2]
        if h0 * w0 + h1 * w1 + h2 * w2 < 0:
            flips += 1
            w0, w1, w2 = -w0, -w1, -w2
        d0, d1, d2 = h0 - w0, h1 - w1, h2 - w2
        sq += d0 * d0 + d1 * d1 + d2 * d2
        speed += np.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
    return flips, sq, speed


def relative_error(sq, speed, n):
    """``sqrt(sq / n) / (speed / n)``: the rms error per sample over the mean |omega|.

    Parameters
    ----------
    sq, speed : float
        :func:`validity_sums`' (rad^2/s^2, rad/s).
    n : int
        Samples.

    Returns
    -------
    float
        Dimensionless; ``inf`` for an error at ``|omega| = 0``, 0 for none.
    """
    rms, mean_speed = np.sqrt(sq / n), speed / n
    if mean_speed > 0:
        return float(rms / mean_speed)
    return float("inf") if rms > 0 else 0.0


def prior_of(meta):
    """The prior of a run from its recorded settings.

    Parameters
    ----------
    meta : dict or None
        :attr:`~errbudget.analysis.simulation.SimulationResult.meta`.

    Returns
    -------
    {'self', 'true'} or None
        None: a GyroPrior, a Gyroscope, or not recorded.
    """
    p = meta.get("prior") if isinstance(meta, dict) else None
    return {"'self'": "self", "'true'": "true"}.get(p)


def sign_flip_text(flips, n, prior=None):
    """The warning line of a run with sign-flipped samples.

    Parameters
    ----------
    flips, n : int
        Samples with ``omega_hat . omega < 0``, and all samples.
    prior : {'self', 'true'} or None
        The prior's name ('self': the self-contained prior is named as the one that lost track).

    Returns
    -------
    str
        ``''`` when ``flips / n`` is within :data:`SIGN_FLIP_LIMIT`.
    """
    frac = flips / n
    if not frac > SIGN_FLIP_LIMIT:
        return ""
    who = ("the self-contained prior lost track of the sign of omega (it needs |omega| l well above the noise)"
           if prior == "self" else "the prior has lost the sign of omega")
    return (f"sign flips: {flips} of {n} samples ({100 * frac:.3g} %) have omega_hat . omega < 0, more than "
            f"{100 * SIGN_FLIP_LIMIT:g} %: {who} and those samples are off by about 2 |omega|, so the run measures "
            "the lost sign rather than the array (prior='true' or a GyroPrior keeps the sign)")


def linearisation_text(sq, speed, n, estimator=None):
    """The warning line of a run whose rms error per sample (sign flips aside) exceeds
    :data:`errbudget._validate.DOUBTFUL` of its mean |omega|.

    Parameters
    ----------
    sq, speed : float
        :func:`validity_sums`' (rad^2/s^2, rad/s).
    n : int
        Samples.
    estimator : str, optional
        The estimator's name (a filter of :data:`errbudget.estimation.registry.ESTIMATORS` is worded as one).

    Returns
    -------
    str
        ``''`` within the limit.
    """
    rel = relative_error(sq, speed, n)
    if not rel > DOUBTFUL:
        return ""
    rms, mean_speed = np.sqrt(sq / n), speed / n
    head = (f"linearisation invalid over this run: the rms error of omega_hat per sample, the sign flips aside, "
            f"{rms:.3g} rad/s is {100 * rel:.3g} % of the mean |omega| = {mean_speed:.3g} rad/s (first order needs "
            f"it << {100 * DOUBTFUL:g} %): ")
    est = registry.ESTIMATORS.get(estimator) if isinstance(estimator, str) else None
    if est is not None and est.is_filter:
        return head + (f"the {estimator!r} filter works where its measurement of W is not linear in its error, and "
                       "its own covariance (omega_std) may not describe that error (on the paper's array, a constant "
                       "rotation at 1e-3 rad/s: 0.79 to 0.83 times the Monte-Carlo error, and the exact posterior 0.88 "
                       "to 0.91: benchmarks/low_rate.py, low_rate_posterior.py; and the sign of a constant rotation is "
                       "not observable)")
    return head + ("the estimator works outside its linear regime, the linearised budget (errbudget.budget) does not "
                   "describe this run, and the self-contained prior may lose track")


def warn_run(flips, sq, speed, n, prior, estimator=None):
    """The run's validity warnings (sign flips, linearisation), once per run, after its last chunk.

    Parameters
    ----------
    flips, sq, speed
        The run's :func:`validity_sums`.
    n : int
        Samples of the run.
    prior : str or GyroPrior or Gyroscope
        The run's prior (its name words the sign flips' text).
    estimator : str, optional
        The estimator's name.
    """
    prior_name = prior if isinstance(prior, str) else None
    for text, category in ((sign_flip_text(flips, n, prior_name), SignFlipWarning),
                           (linearisation_text(sq, speed, n, estimator), LinearisationWarning)):
        if text:
            warn_validity(text, category)
