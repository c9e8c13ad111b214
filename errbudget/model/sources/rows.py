"""The rows of the linearised budget a source's :meth:`~errbudget.model.sources.base.Source.moments` returns,
and the products of Jacobian blocks they are made of."""
from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["budget_row", "gram", "random_cov", "systematic"]


def budget_row(source, label, size, unit, kind, cov, offset):
    """One row of the linearised budget (:meth:`Source.moments`).

    Parameters
    ----------
    source : str
        The source's name.
    label : str
        The row's words.
    size : float
        The source's size, in ``unit``.
    unit : str
    kind : {'random', 'systematic'}
    cov : ndarray, shape (n, 3, 3)
        Covariance of omega_hat, (rad/s)^2.
    offset : ndarray, shape (n, 3)
        Offset of omega_hat, rad/s.

    Returns
    -------
    dict
    """
    return {"source": source, "label": label, "size": float(size), "unit": unit, "kind": kind,
            "covariance": cov, "offset": offset}


def gram(J, weights=None):
    """``J diag(weights) J^T`` for a stack J (n, 3, k), shape (n, 3, 3).

    numpy's batched product loops over the n tiny matrices; beyond 256 of them this is one
    compiled pass.

    Parameters
    ----------
    J : ndarray, shape (n, 3, k)
    weights : array_like, shape (k,), optional
        Default ones.

    Returns
    -------
    ndarray, shape (n, 3, 3)
    """
    w = np.ones(J.shape[2]) if weights is None else np.ascontiguousarray(np.broadcast_to(weights, J.shape[2:]))
    if J.shape[0] <= 256:  # a few configurations: numpy (no numba start-up for a single budget)
        return (J * w) @ np.swapaxes(J, 1, 2)
    out = np.empty((J.shape[0], 3, 3))
    _gram_kernel(J, w, out)
    return out


@njit(cache=True, nogil=True)
def _gram_kernel(J, w, out):
    n, _, k = J.shape
    for c in range(n):
        for i in range(3):
            for j in range(i, 3):
                acc = 0.0
                for q in range(k):
                    acc += J[c, i, q] * w[q] * J[c, j, q]
                out[c, i, j] = acc
                out[c, j, i] = acc


def random_cov(scale2, J):
    """``scale2 * J J^T`` for a stack J (n, 3, k).

    Parameters
    ----------
    scale2 : float
        The variance of each entry of the block.
    J : ndarray, shape (n, 3, k)

    Returns
    -------
    ndarray, shape (n, 3, 3)
    """
    return scale2 * gram(J)


def systematic(J, v):
    """Offset ``J v`` (n, 3) and its outer product (n, 3, 3) for a stack J (n, 3, k).

    Parameters
    ----------
    J : ndarray, shape (n, 3, k)
    v : ndarray, shape (k,) or (n, k)

    Returns
    -------
    (ndarray, shape (n, 3, 3), ndarray, shape (n, 3))
    """
    m = np.einsum("nik,nk->ni", J, np.broadcast_to(v, J.shape[:1] + J.shape[2:]))
    return np.einsum("ni,nj->nij", m, m), m
