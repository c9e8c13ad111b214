"""Rigid-body kinematics of an accelerometer array: the matrix W.

The convention (stated once, for the whole package; see :mod:`errbudget`):

.. math::

    a(r) = s + W r, \\qquad W = [\\alpha]_\\times + [\\omega]_\\times^2,
    \\qquad [\\omega]_\\times^2 = \\omega\\omega^T - |\\omega|^2 I,

with every vector in the body frame, ``omega`` the angular velocity of the body
relative to inertial space (rad/s), ``alpha = d omega / dt`` (rad/s^2), ``s`` the
specific force at the body origin (m/s^2) and ``a(r)`` the specific force at body
position ``r`` (m).

The paper (Shettell & Dumke, Eq. 2-3) writes :math:`W = \\dot\\Omega + \\Omega^2` with
:math:`\\Omega = -[\\omega]_\\times`.  Its symmetric part equals ours, its antisymmetric
part has the opposite sign: ``W_paper(omega, alpha) == W(-omega, -alpha)``, i.e. the
paper's relation ``a1 - a2 = W (r1 - r2)`` holds for its W when its omega is read as
the rotation of the inertial frame seen from the body.  :func:`W_paper` gives the
paper's matrix so that the relation can be checked both ways (tests/test_kinematics).
"""
from __future__ import annotations

import numpy as np

from ..errors import InputError
from .._validate import as_array, as_vectors

__all__ = ["skew", "vee", "omega_squared", "W_matrix", "W_paper", "split_W"]


def _last3(x, name):
    """A finite float array of shape (..., 3) (ValueError/TypeError naming ``name``)."""
    a = as_array(x, name)
    if a.ndim == 0 or a.shape[-1] != 3:
        raise InputError(name, f"expected shape (..., 3), got {a.shape}")
    return a


def _last33(x, name):
    """A finite float array of shape (..., 3, 3) (ValueError/TypeError naming ``name``)."""
    a = as_array(x, name)
    if a.ndim < 2 or a.shape[-2:] != (3, 3):
        raise InputError(name, f"expected shape (..., 3, 3), got {a.shape}")
    return a


def skew(v):
    """Cross-product matrix ``[v]x`` with ``[v]x u = v x u``.

    Parameters
    ----------
    v : array_like, shape (..., 3)
        Vector(s), any unit.

    Returns
    -------
    ndarray, shape (..., 3, 3)
    """
    v = _last3(v, "v")
    out = np.zeros(v.shape + (3,))
    out[..., 0, 1] = -v[..., 2]
    out[..., 0, 2] = v[..., 1]
    out[..., 1, 0] = v[..., 2]
    out[..., 1, 2] = -v[..., 0]
    out[..., 2, 0] = -v[..., 1]
    out[..., 2, 1] = v[..., 0]
    return out


def vee(A):
    """Vector of the antisymmetric part of ``A``: the inverse of :func:`skew`.

    Parameters
    ----------
    A : array_like, shape (..., 3, 3)

    Returns
    -------
    ndarray, shape (..., 3)
        ``v`` with ``skew(v) == (A - A^T)/2``.
    """
    A = _last33(A, "A")
    return 0.5 * np.stack(
        [A[..., 2, 1] - A[..., 1, 2], A[..., 0, 2] - A[..., 2, 0], A[..., 1, 0] - A[..., 0, 1]],
        axis=-1,
    )


def omega_squared(omega):
    """``[omega]x^2 = omega omega^T - |omega|^2 I`` (rad^2/s^2).

    Parameters
    ----------
    omega : array_like, shape (..., 3)
        Angular velocity, rad/s.

    Returns
    -------
    ndarray, shape (..., 3, 3)
    """
    return _omega_squared(_last3(omega, "omega"))


def _omega_squared(w):
    """:func:`omega_squared` of a checked float array (..., 3)."""
    with np.errstate(over="ignore", invalid="ignore"):
        outer = w[..., :, None] * w[..., None, :]
        out = outer - np.einsum("...i,...i->...", w, w)[..., None, None] * np.eye(3)
    _check_square(out, "omega")
    return out


def _check_square(out, name):
    """Refuse (naming ``name``) a result that overflowed: ``|omega|^2`` beyond the float range."""
    if not np.all(np.isfinite(out)):
        raise InputError(name, "|omega|^2 overflows (|omega| above ~1.3e154 rad/s)")


def _alpha_like(alpha, w):
    """alpha (3,) or (n, 3) that broadcasts with omega ``w`` (ValueError naming ``alpha`` otherwise)."""
    a = as_vectors(alpha, "alpha")
    if a.ndim == 2 and (len(a) == 0 or (w.ndim == 2 and len(a) not in (1, len(w)))):  # would not broadcast
        raise InputError("alpha", f"expected shape (3,) or ({len(w) if w.ndim == 2 else 'n'}, 3) like omega, got "
                         f"{a.shape}")
    return a


def W_matrix(omega, alpha=None, *, checked=False):
    """The matrix W of the package convention, ``[alpha]x + [omega]x^2``.

    Parameters
    ----------
    omega : array_like, shape (3,) or (n, 3)
        Angular velocity in the body frame, rad/s.
    alpha : array_like, shape (3,) or (n, 3), optional
        Angular acceleration in the body frame, rad/s^2 (default zero).
    checked : bool
        ``omega`` is checked already (a finite float ndarray of shape (3,) or (n, 3)): the caller, a public
        function, validated it once.

    Returns
    -------
    ndarray, shape (3, 3) or (n, 3, 3)
        W in 1/s^2, such that ``a(r1) - a(r2) = W (r1 - r2)``.

    Raises
    ------
    ValueError
        If ``omega`` or ``alpha`` is not finite or has the wrong shape, or W overflows
        (``|omega|`` above ~1.3e154 rad/s).
    """
    w = omega if checked else as_vectors(omega, "omega")
    W = _omega_squared(w)
    if alpha is not None:
        a = _alpha_like(alpha, w)
        with np.errstate(over="ignore", invalid="ignore"):
            W = W + skew(a)
        if not np.all(np.isfinite(W)):
            raise InputError("alpha", "[alpha]x + [omega]x^2 overflows")
    return W


def W_paper(omega, alpha=None):
    """The paper's ``W = dOmega/dt + Omega^2`` with ``Omega = -[omega]x`` (its Eq. 3).

    Parameters
    ----------
    omega, alpha : array_like, shape (3,) or (n, 3)
        As in :func:`W_matrix`.

    Returns
    -------
    ndarray, shape (3, 3) or (n, 3, 3)
        Equal to ``W_matrix(omega, -alpha)``: the same symmetric part, the
        antisymmetric part negated.
    """
    w = as_vectors(omega, "omega")
    Om = -skew(w)
    with np.errstate(over="ignore", invalid="ignore"):
        W = Om @ Om
    _check_square(W, "omega")
    if alpha is not None:
        with np.errstate(over="ignore", invalid="ignore"):
            W = W - skew(_alpha_like(alpha, w))
        if not np.all(np.isfinite(W)):
            raise InputError("alpha", "Omega^2 - [alpha]x overflows")
    return W


def split_W(W):
    """Symmetric and antisymmetric parts of W and what each gives.

    Parameters
    ----------
    W : array_like, shape (..., 3, 3)
        In the package convention, 1/s^2.

    Returns
    -------
    M : ndarray, shape (..., 3, 3)
        ``W_S - tr(W_S)/2 I``, equal to ``omega omega^T`` for a noiseless W.
    alpha : ndarray, shape (..., 3)
        ``vee(W)``: the angular acceleration, rad/s^2.
    """
    W = _last33(W, "W")
    WS = 0.5 * (W + np.swapaxes(W, -1, -2))
    tr = np.trace(WS, axis1=-2, axis2=-1)
    M = WS - 0.5 * tr[..., None, None] * np.eye(3)
    return M, vee(W)
