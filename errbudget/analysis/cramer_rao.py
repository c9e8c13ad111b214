"""The per-sample Fisher information and Cramer-Rao bound of (omega, alpha, s) for an array.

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
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError, InputTypeError
from .._validate import as_array, as_nonnegative, as_vector, as_vectors
from ..model.geometry import Array, check_array, model_rows

__all__ = ["CRB", "check_sigma", "crb", "fisher_information", "model_jacobian"]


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
    return InputError(name, f"{what} exceed the float64 range (max |omega| component {speed:.3g} rad/s, largest "
                      f"position coordinate {size:.3g} m)")


def check_sigma(sigma, n_elements, name="sigma"):
    """White noise per element, checked: a number or one per element, > 0, sigma^2 and 1/sigma^2 finite.

    Parameters
    ----------
    sigma : float or array_like, shape (E,)
        m/s^2.
    n_elements : int
        E.
    name : str
        The parameter named in the errors.

    Returns
    -------
    ndarray, shape (E,)

    Raises
    ------
    TypeError, ValueError
        Naming ``name``.
    """
    if isinstance(sigma, (bool, np.bool_)) or (isinstance(sigma, np.ndarray) and sigma.dtype == bool):
        raise InputTypeError(name, f"expected white noise in m/s^2 (a number or one per element), got {sigma!r:.60}")
    sig = as_array(sigma, name)
    if sig.ndim == 0:
        sig = np.full(n_elements, float(sig))
    elif sig.shape != (n_elements,):
        raise InputError(name, f"expected a number or one value per element, shape ({n_elements},), got shape "
                         f"{sig.shape}")
    if np.any(sig <= 0):
        raise InputError(name, f"expected white noise > 0 m/s^2, got {sigma!r:.60}")
    with np.errstate(over="ignore", under="ignore", divide="ignore"):
        ok = np.isfinite(sig**2) & np.isfinite(1.0 / sig**2) & (sig**2 > 0)
    if not np.all(ok):
        raise InputError(name, "expected white noise within the float range (sigma^2 and the information "
                         f"1/sigma^2 finite: about 1e-154 < sigma < 1e154 m/s^2), got {sig[~ok][0]:.3g} m/s^2")
    return sig


def _check_gyro(gyro_sigma):
    """A gyro's white noise (> 0, 1/gyro_sigma^2 finite) as its information 1/gyro_sigma^2, or None."""
    if gyro_sigma is None:
        return None
    g = as_nonnegative(gyro_sigma, "gyro_sigma", "rad/s")
    if g == 0:
        raise InputError("gyro_sigma", "expected > 0 rad/s (None for no gyro)")
    with np.errstate(over="ignore", under="ignore"):
        info = np.float64(1.0 / g) ** 2  # a huge sigma gives no information (0), not an OverflowError
    if not np.isfinite(info):
        raise InputError("gyro_sigma", f"its information 1/gyro_sigma^2 overflows float64 (gyro_sigma = {g:.3g} rad/s; "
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
    sig = check_sigma(sigma, array.n_elements)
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
            raise InputError("omega_hat", f"expected shape (n, 3) with n >= 2 independent estimates, got {wh.shape}")
        e = wh - as_vector(omega, "omega")
        with np.errstate(over="ignore"):
            var = e.var(axis=0, ddof=1)
        if np.any(var == 0):
            raise InputError("omega_hat", f"component {int(np.flatnonzero(var == 0)[0])} does not vary over the "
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
        raise InputError("omega", f"the Fisher information is singular at omega = {w.tolist()} (parameter "
                         f"{int(np.flatnonzero(~(d > 0))[0])} carries none); {unobserved}")
    Fs = F / d[:, None] / d[None, :]
    sv = np.linalg.svd(Fs, compute_uv=False)
    if sv[-1] <= 1e-12 * sv[0]:
        raise InputError("omega", f"the Fisher information is singular at omega = {w.tolist()} (smallest singular "
                         "value "
                         f"{sv[-1]:.2g} of {sv[0]:.2g}, after scaling to a unit diagonal); {unobserved}")
    with np.errstate(over="ignore", invalid="ignore"):
        C = np.linalg.inv(Fs) / d[:, None] / d[None, :]
    C = 0.5 * (C + C.T)
    if not np.all(np.isfinite(C)):
        raise _overflow(array, w, "the bound's entries (the array barely observes omega)")
    return CRB(C, C[:3, :3], C[3:6, 3:6], C[6:, 6:], float(np.sqrt(np.trace(C[:3, :3]))))

