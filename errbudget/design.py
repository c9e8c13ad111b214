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

from ._validate import as_array, as_nonnegative, as_vector
from .geometry import Array

__all__ = ["CRB", "crb", "fisher_information", "model_jacobian"]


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
    w = np.asarray(omega, float)
    r, d = array.positions, array.directions
    wr = w @ r.T if w.ndim == 1 else np.einsum("ni,ei->ne", w, r)
    dw = w @ d.T if w.ndim == 1 else np.einsum("ni,ei->ne", w, d)
    dr = np.sum(d * r, axis=1)
    J = wr[..., None] * d + dw[..., None] * r - 2 * dr[:, None] * w[..., None, :]
    H = np.concatenate([np.cross(r, d), d], axis=1)
    return np.concatenate([J, np.broadcast_to(H, J.shape[:-1] + (6,))], axis=-1)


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
    if not isinstance(array, Array):
        raise TypeError(f"array: expected an errbudget.Array, got {type(array).__name__}")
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
