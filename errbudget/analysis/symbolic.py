"""Symbolic results (SymPy) behind the toolkit; the derivations are in ``derivations/``.

Everything here follows the package convention (:mod:`errbudget`): body frame,
``a(r) = s + W r``, ``W = [alpha]x + [omega]x^2``. The functions return SymPy objects;
:mod:`errbudget.analysis.compiled` turns them into CasADi functions (they are not written a
second time by hand), and the tests check each one against an independent route.

Results
-------
:func:`W_expr`
    W from omega and alpha (derived from dR/dt = R [omega]x in
    ``derivations/d1_kinematics.py``).
:func:`reading_expr`
    One single-axis element's reading with every error source, to first order in
    the misalignment.
:func:`M_expr`, :func:`rotated_estimator_expr`, :func:`nullspace_first_order`, :func:`completion_expr`
    The estimators from W (``derivations/d3_estimators.py``).
:func:`paper_noise_covariance`, :func:`paper_constant_c`, :func:`paper_position_rms`, :func:`paper_misalignment_rms`
    Closed forms for the paper's layout (``derivations/d4_paper_layout.py``).
"""
from __future__ import annotations

from functools import lru_cache

import sympy as sp
from ..errors import InputError

__all__ = [
    "M_expr",
    "W_expr",
    "W_paper_expr",
    "completion_expr",
    "nullspace_first_order",
    "paper_constant_c",
    "paper_misalignment_rms",
    "paper_noise_covariance",
    "paper_position_rms",
    "reading_expr",
    "rotated_estimator_expr",
    "rotation_to_e",
    "skew",
    "vec3",
]


def vec3(name):
    """A 3-vector of real symbols ``name_x, name_y, name_z``, as a column Matrix.

    Parameters
    ----------
    name : str
    """
    return sp.Matrix(sp.symbols(f"{name}_x {name}_y {name}_z", real=True))


def skew(v):
    """Cross-product matrix ``[v]x`` (SymPy).

    Parameters
    ----------
    v : sympy.Matrix (3, 1)
    """
    return sp.Matrix([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def W_expr(w, a):
    """``W = [alpha]x + [omega]x^2`` (package convention).

    Parameters
    ----------
    w, a : sympy.Matrix (3, 1)
        omega (rad/s) and alpha (rad/s^2).
    """
    return skew(a) + skew(w) * skew(w)


def W_paper_expr(w, a):
    """The paper's ``W = dOmega/dt + Omega^2``, ``Omega = -[omega]x`` (its Eq. 2-3).

    Parameters
    ----------
    w, a : sympy.Matrix (3, 1)
        omega (rad/s) and alpha (rad/s^2).
    """
    Om = -skew(w)
    return -skew(a) + Om * Om


def M_expr(W):
    """``M = W_S - tr(W_S)/2 I`` (= omega omega^T without noise).

    Parameters
    ----------
    W : sympy.Matrix (3, 3)
    """
    WS = (W + W.T) / 2
    return WS - WS.trace() / 2 * sp.eye(3)


def completion_expr(W):
    """M for an array that sees only the off-diagonal entries of W (rank-one completion).

    ``M_ij = (W_ij + W_ji)/2`` off the diagonal and ``M_ii = M_ij M_ik / M_jk``.

    Parameters
    ----------
    W : sympy.Matrix (3, 3)
    """
    S = (W + W.T) / 2
    M = sp.zeros(3, 3)
    for i in range(3):
        for j in range(3):
            if i != j:
                M[i, j] = S[i, j]
    M[0, 0] = S[0, 1] * S[0, 2] / S[1, 2]
    M[1, 1] = S[0, 1] * S[1, 2] / S[0, 2]
    M[2, 2] = S[0, 2] * S[1, 2] / S[0, 1]
    return M


def rotation_to_e(u, flip=False):
    """The estimator's rotation Q with ``Q u/|u| = (1,1,1)/sqrt(3)`` (SymPy).

    ``flip=False``: the smallest rotation, ``Q = c I + [v]x + v v^T/(1 + c)``,
    ``v = h x e``, ``c = h . e`` (used when ``c >= 0``). ``flip=True``: the smallest
    rotation to ``-e`` followed by the half turn about ``(1,-1,0)/sqrt(2)`` (``c < 0``).
    The same construction as the compiled kernel (:mod:`errbudget.estimation.w_estimators`).

    Parameters
    ----------
    u : sympy.Matrix (3, 1)
        A-priori direction.
    flip : bool
        The branch (see above).
    """
    h = u / sp.sqrt(u.dot(u))
    t = sp.Matrix([1, 1, 1]) / sp.sqrt(3) * (-1 if flip else 1)
    c = h.dot(t)
    v = h.cross(t)
    Q = c * sp.eye(3) + skew(v) + v * v.T / (1 + c)
    if flip:
        Q = sp.Matrix([[0, -1, 0], [-1, 0, 0], [0, 0, -1]]) * Q
    return Q


def rotated_estimator_expr(M, u, flip=False, frame=None):
    """The paper's rotated-frame estimate ``omega = Q^T sqrt(diag(Q M Q^T))`` (SymPy).

    Parameters
    ----------
    M : sympy.Matrix (3, 3)
        ``omega omega^T`` estimate.
    u : sympy.Matrix (3, 1)
        A-priori direction.
    flip : bool
        Branch of Q (see :func:`rotation_to_e`).
    frame : sympy.Matrix (3, 3), optional
        A rotation R about ``(1,1,1)/sqrt(3)`` applied after Q (``Q = R Q_0``: the free
        rotation of the rotated frame, :func:`errbudget.estimation.w_estimators.frame_rotation`).
    """
    Q = rotation_to_e(u, flip) if frame is None else frame * rotation_to_e(u, flip)
    Mp = Q * M * Q.T
    wp = sp.Matrix([sp.sqrt(Mp[i, i]) for i in range(3)])
    return Q.T * wp


def nullspace_first_order(w, dM, magnitude="eigen"):
    """First-order change of the null-space estimate for a perturbation dM of M = w w^T.

    The top eigenvector of M moves by ``(I - h h^T) dM h / |w|^2`` (h = w/|w|; the
    other eigenvalues are 0) and its eigenvalue by ``h^T dM h``. The magnitude
    ``sqrt((lambda_max + tr M)/2)`` (``'eigen'``, the estimator ``'nullspace'``) moves by
    ``(h^T dM h + tr dM)/(4 |w|)``, and ``sqrt(tr M)`` (``'trace'``, ``'nullspace_trace'``)
    by ``tr(dM)/(2 |w|)``:

    .. math:: \\delta\\omega = (I - h h^T)\\, \\delta M\\, h / |w|
              + h\\, (h^T \\delta M h + \\mathrm{tr}\\,\\delta M) / (4 |w|)

    Parameters
    ----------
    w : sympy.Matrix (3, 1)
        omega, rad/s.
    dM : sympy.Matrix (3, 3)
    magnitude : {'eigen', 'trace'}

    Returns
    -------
    sympy.Matrix (3, 1)
    """
    if magnitude not in ("eigen", "trace"):
        raise InputError("magnitude", f"expected 'eigen' or 'trace', got {magnitude!r}")
    n = sp.sqrt(w.dot(w))
    h = w / n
    P = sp.eye(3) - h * h.T
    if magnitude == "trace":
        return P * dM * h / n + h * dM.trace() / (2 * n)
    return P * dM * h / n + h * ((h.T * dM * h)[0, 0] + dM.trace()) / (4 * n)


def reading_expr():
    r"""One element's reading with every error source, first order in the misalignment.

    Built from the records of :data:`errbudget.model.sources.SOURCES`: each source's
    :meth:`~errbudget.model.sources.Source.apply_symbolic` changes the element's terms
    (position ``r``, sensing direction ``d``, specific force ``s``, gain, additive
    part) by its own symbols, and

    .. math:: y = \mathrm{gain}\; d^T (s + W r) + \mathrm{add}.

    With every source of today: ``(1 + k) (d - th x d) . (s + ds + W (r + dr)) + eta + d . b``.

    Returns
    -------
    y : sympy.Expr
        m/s^2.
    symbols : dict
        ``w, a, s`` (configuration: rad/s, rad/s^2, m/s^2, Matrices), ``r, d`` (element
        position, m, and nominal sensing direction, Matrices), and for each source
        with a block, its name -> the list of its symbols for this element (or its
        head): e.g. ``'noise'`` [eta], ``'bias'`` [b_x, b_y, b_z], ``'position'`` (m),
        ``'misalignment'`` (rotation vector, rad), ``'scale_factor'`` [k].

    Notes
    -----
    The simulator rotates the sensing direction exactly, ``d' = M^T d`` with
    ``M = exp([th]x)``; ``M^T d = d - th x d + O(th^2)``, which is all the Jacobian at
    zero error needs.
    """
    from ..model.sources import SOURCES

    w, a, s, r, d = (vec3(n) for n in ("w", "a", "s", "r", "d"))
    terms = {"r": r, "d": d, "d0": d, "s": s, "gain": sp.Integer(1), "add": sp.Integer(0)}
    symbols = {"w": w, "a": a, "s": s, "r": r, "d": d}
    for src in SOURCES:
        sym = src.symbols()
        src.apply_symbolic(terms, sym)
        if sym:
            symbols[src.name] = sym
    W = W_expr(w, a)
    y = terms["gain"] * terms["d"].dot(terms["s"] + W * terms["r"]) + terms["add"]
    return y, symbols


# ------------------------------------------------------------- paper layout
def paper_noise_covariance():
    """First-order covariance of the rotated-frame estimate on the paper's layout.

    For ``omega = w (1,1,1)/sqrt(3)``, prior omega, white noise sigma per component:

    .. math:: \\mathrm{cov}(\\delta\\omega) = \\frac{3 \\sigma^2}{2 w^2 l^2} (I - J/4),

    J the all-ones matrix (``derivations/d4_paper_layout.py`` derives it).

    Returns
    -------
    cov : sympy.Matrix (3, 3)
    symbols : tuple (sigma, w, l)
    """
    sigma, w, l = sp.symbols("sigma w l", positive=True)
    return 3 * sigma**2 / (2 * w**2 * l**2) * (sp.eye(3) - sp.ones(3, 3) / 4), (sigma, w, l)


def _mean_norm_oblate(a, b):
    """E||x|| for x ~ N(0, diag(a^2, b^2, b^2)), a < b (closed form)."""
    return sp.sqrt(2 / sp.pi) * (a + b**2 / sp.sqrt(b**2 - a**2) * sp.acos(a / b))


@lru_cache(maxsize=None)
def paper_constant_c():
    """The scaling-law constant c of ``mean ||omega_hat - omega|| = c res / (l |omega|)``.

    Paper layout, rotated-frame estimator, ``omega`` along (1,1,1), white noise
    ``res/sqrt(3)`` per component (res = single-shot norm resolution). With the
    covariance of :func:`paper_noise_covariance` (eigenvalues 1/4, 1, 1 times
    ``3 sigma^2/(2 w^2 l^2) = res^2/(2 w^2 l^2)``),

    .. math:: c = \\frac{1}{\\sqrt 2} E\\|N(0, \\mathrm{diag}(1/4, 1, 1))\\|
              = \\frac{1}{\\sqrt{\\pi}} \\Big(\\frac12 + \\frac{2\\pi}{3\\sqrt 3}\\Big) .

    Returns
    -------
    sympy.Expr
        ``c`` exactly (0.964313...).
    """
    return sp.nsimplify(sp.simplify(_mean_norm_oblate(sp.Rational(1, 2), sp.Integer(1)) / sp.sqrt(2)))


def _paper_first_order_map():
    """delta omega = F(dW) for the paper's layout at omega = w e, prior omega (Q = I)."""
    w = sp.Symbol("w", positive=True)
    dW = sp.Matrix(3, 3, sp.symbols("dW0:9", real=True))
    dM = M_expr(dW)
    # rotated frame with u = omega along e: Q = I, omega'_i = sqrt(M_ii), d omega_i = dM_ii / (2 omega_i)
    dw = sp.Matrix([dM[i, i] * sp.sqrt(3) / (2 * w) for i in range(3)])
    return w, dW, dw


def _rms_over_unit_vectors(dw, U):
    """sqrt(E ||dw||^2) for dw linear in independent random unit vectors U (E[u u^T] = I/3)."""
    G = dw.jacobian(sp.Matrix(U))
    return sp.sqrt(sp.simplify((G * G.T).trace() / 3))


@lru_cache(maxsize=None)
def paper_position_rms():
    """RMS of the first-order position-error term on the paper's layout.

    Heads at ``0, l e_1, l e_2, l e_3`` displaced by ``dr u_k`` (independent random unit
    ``u_k``), omega = w (1,1,1)/sqrt(3), alpha = 0, rotated-frame estimator with prior
    omega. Least squares with the nominal positions gives column j of W as
    ``W e_j + (dr/l) W (u_j - u_0)``.

    Returns
    -------
    expr : sympy.Expr
        ``sqrt(E ||d omega||^2)`` in terms of ``dr, w, l`` (rad/s).
    symbols : tuple (dr, w, l)
    """
    w, dW, dw = _paper_first_order_map()
    dr, l = sp.symbols("dr l", positive=True)
    e = sp.Matrix([1, 1, 1]) / sp.sqrt(3)
    W = W_expr(w * e, sp.zeros(3, 1))
    u = [vec3(f"u{k}") for k in range(4)]
    D = sp.Matrix.hstack(*[u[j + 1] - u[0] for j in range(3)])
    dWv = dr / l * W * D
    sub = dw.subs(dict(zip(dW, dWv)))
    return sp.simplify(_rms_over_unit_vectors(sub, [c for v in u for c in v])), (dr, w, l)


@lru_cache(maxsize=None)
def paper_misalignment_rms():
    """RMS of the first-order misalignment term on the paper's layout.

    Each head rotated by ``theta`` about an independent random unit axis ``n_k``,
    specific force ``s = (0, 0, g)`` at the origin (g = 0: the paper's case), omega =
    w (1,1,1)/sqrt(3). Column j of the least-squares W is
    ``W e_j + theta n_j x W e_j + theta (n_j - n_0) x s / l``.

    Returns
    -------
    expr : sympy.Expr
        ``sqrt(E ||d omega||^2)`` in terms of ``theta, w, l, g`` (rad/s). Without
        gravity it is ``k |omega| theta``, independent of l; gravity adds
        ``~ g theta / (l |omega|)`` in quadrature.
    symbols : tuple (theta, w, l, g)
    """
    w, dW, dw = _paper_first_order_map()
    th, l, g = sp.symbols("theta l g", nonnegative=True)
    e = sp.Matrix([1, 1, 1]) / sp.sqrt(3)
    W = W_expr(w * e, sp.zeros(3, 1))
    s = sp.Matrix([0, 0, g])
    n = [vec3(f"n{k}") for k in range(4)]
    cols = [th * n[j + 1].cross(W[:, j]) + th * (n[j + 1] - n[0]).cross(s) / l for j in range(3)]
    dWv = sp.Matrix.hstack(*cols)
    sub = dw.subs(dict(zip(dW, dWv)))
    return sp.simplify(_rms_over_unit_vectors(sub, [c for v in n for c in v])), (th, w, l, g)
