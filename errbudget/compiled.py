"""CasADi functions compiled from the SymPy results of :mod:`errbudget.symbolic`.

For one array and estimator, :class:`CompiledArray` builds the whole measurement
chain as a CasADi expression graph, every piece translated from SymPy (nothing is
written a second time by hand):

1. each element's reading, :func:`errbudget.symbolic.reading_expr`, with the
   element's nominal position and direction as constants;
2. the least-squares map ``x = P y`` of the array (:attr:`errbudget.Array.pinv`);
3. M from W (:func:`~errbudget.symbolic.M_expr`, or the rank-one completion for an
   ``'offdiag'`` array) and the estimator with prior omega
   (:func:`~errbudget.symbolic.rotated_estimator_expr` with both branches of Q
   joined by ``if_else``; the naive square roots; the null space through its
   first-order form :func:`~errbudget.symbolic.nullspace_first_order`).

CasADi's automatic differentiation then gives the Jacobian of omega_hat with respect
to every error input at zero error, for any omega, alpha and specific force s:

======================  ======  =============================================
block                   size    input
======================  ======  =============================================
``noise``               E       white noise of each element, m/s^2
``bias``                3 S     bias vector of each head (``d_e . b_k``), m/s^2
``position``            3 S     position error of each head, m
``misalignment``        3 S     rotation vector of each head's misalignment, rad
``specific_force``      3       s itself (zero at zero error: s is observed)
======================  ======  =============================================

:meth:`CompiledArray.jacobians` evaluates one configuration;
:meth:`CompiledArray.jacobians_many` a stack of them through ``Function.map``.
"""
from __future__ import annotations

import warnings
from functools import lru_cache

import casadi as ca
import numpy as np
import sympy as sp

from . import symbolic as S
from ._validate import as_array, as_vectors
from .estimators import W_METHODS
from .geometry import check_array

__all__ = ["BLOCKS", "CompiledArray", "to_casadi"]

BLOCKS = ("noise", "bias", "position", "misalignment", "specific_force")
_CASADI_MODULE = {"sqrt": ca.sqrt, "Abs": ca.fabs, "sign": ca.sign, "acos": ca.acos, "pi": np.pi}


def to_casadi(args, expr):
    """Translate a SymPy expression (or Matrix) into a CasADi function of ``args``.

    Parameters
    ----------
    args : list of sympy.Symbol
        The inputs, in order.
    expr : sympy.Expr or sympy.Matrix

    Returns
    -------
    callable
        Takes CasADi SX (or numbers) for ``args`` and returns an SX (a column for a
        Matrix).
    """
    if isinstance(expr, sp.MatrixBase):
        flat = list(expr)
        f = sp.lambdify(args, flat, modules=[_CASADI_MODULE, "math"])
        return lambda *v: ca.vertcat(*f(*v))
    return sp.lambdify(args, expr, modules=[_CASADI_MODULE, "math"])


@lru_cache(maxsize=None)
def _jit_dir():
    """One directory (per user) for CasADi's generated C and shared objects; CasADi
    removes its files when the function is freed."""
    import os
    import tempfile

    d = os.path.join(tempfile.gettempdir(), f"errbudget-casadi-{os.getuid()}")
    os.makedirs(d, exist_ok=True)
    return d


@lru_cache(maxsize=None)
def _reading_fun():
    y, sy = S.reading_expr()
    order = [sy["w"], sy["a"], sy["s"], sy["r"], sy["d"], sy["dr"], sy["th"], sp.Matrix([sy["eta"]]), sy["b"]]
    args = [c for m in order for c in m]
    f = to_casadi(args, y)

    def reading(w, a, s, r, d, dr, th, eta, b):
        vals = [w[i] for i in range(3)] + [a[i] for i in range(3)] + [s[i] for i in range(3)] + list(r) + list(d)
        vals += [dr[i] for i in range(3)] + [th[i] for i in range(3)] + [eta] + [b[i] for i in range(3)]
        return f(*vals)

    return reading


@lru_cache(maxsize=None)
def _estimator_funs(estimator, offdiag):
    """CasADi callables (M or W entries, u) -> omega_hat, from the SymPy estimators."""
    Wm = sp.Matrix(3, 3, sp.symbols("W0:9", real=True))
    u = S.vec3("u")
    M = S.completion_expr(Wm) if offdiag else S.M_expr(Wm)
    args = list(Wm) + list(u)
    if estimator == "rotated":
        return (to_casadi(args, S.rotated_estimator_expr(M, u, flip=False)),
                to_casadi(args, S.rotated_estimator_expr(M, u, flip=True)))
    if estimator == "naive":
        # sign(u_i) sqrt(M_ii), with the sign written as u_i/|u_i| (smooth where u_i != 0)
        est = sp.Matrix([u[i] / sp.sqrt(u[i] ** 2) * sp.sqrt(M[i, i]) for i in range(3)])
        return (to_casadi(args, est),)
    # null space: omega_hat = u + first-order change for dM = M - u u^T (exact to first order
    # at the nominal point, which is all the Jacobian needs)
    est = u + S.nullspace_first_order(u, M - u * u.T)
    return (to_casadi(args, est),)


class CompiledArray:
    """The compiled measurement chain of one array (see the module docstring).

    Parameters
    ----------
    array : errbudget.Array
    estimator : {'rotated', 'naive', 'nullspace'}
    jit : bool
        Compile the function to machine code with the system's C compiler (CasADi's
        ``jit``, about 1 s once; ~5x faster). Falls back to CasADi's interpreter, with a
        warning, where no compiler works.

    Attributes
    ----------
    function : casadi.Function
        ``(omega (3), alpha (3), s (3)) -> [omega_hat (3); vec(J) (3 n_inputs)]`` at
        zero error, prior omega; J is 3 x n_inputs, column-major.
    slices : dict
        Column range of each block of J (keys of :data:`BLOCKS`).
    """

    def __init__(self, array, estimator="rotated", jit=True):
        check_array(array)
        if estimator not in W_METHODS:
            raise ValueError(f"estimator: expected 'rotated', 'naive' or 'nullspace', got {estimator!r} (the "
                             "maximum-likelihood estimator attains errbudget.design.crb to first order)")
        self.array, self.estimator = array, estimator
        E, Sn = array.n_elements, array.n_sensors
        w, a, s = ca.SX.sym("w", 3), ca.SX.sym("a", 3), ca.SX.sym("s", 3)
        eta, b = ca.SX.sym("eta", E), ca.SX.sym("b", 3 * Sn)
        dr, th = ca.SX.sym("dr", 3 * Sn), ca.SX.sym("th", 3 * Sn)
        ds = ca.SX.sym("ds", 3)
        reading = _reading_fun()
        ys = []
        for e in range(E):
            k = int(array.sensor[e])
            sl = slice(3 * k, 3 * k + 3)
            ys.append(reading(w, a, s + ds, array.positions[e], array.directions[e], dr[sl], th[sl], eta[e], b[sl]))
        y = ca.vertcat(*ys)
        x = ca.mtimes(ca.DM(array.pinv), y)
        est = _estimator_funs(estimator, array.mode == "offdiag")
        args = [x[i] for i in range(9)] + [w[i] for i in range(3)]
        if estimator == "rotated":
            c = w[0] + w[1] + w[2]  # sign of u . e selects the branch of Q, as in the kernel
            omega_hat = ca.if_else(c >= 0, est[0](*args), est[1](*args))
        else:
            omega_hat = est[0](*args)
        z = ca.vertcat(eta, b, dr, th, ds)
        J = ca.jacobian(omega_hat, z)
        zero = ca.DM.zeros(z.shape[0])
        omega0, J0 = ca.substitute([omega_hat, J], [z], [zero])
        # common subexpressions: the SymPy expressions repeat Q's terms (22e3 -> 2.4e3 operations)
        flat = ca.cse(ca.vertcat(omega0, ca.vec(ca.densify(J0))))
        self.jit = False
        opts = {}
        if jit:
            opts = {"jit": True, "compiler": "shell",
                    "jit_options": {"flags": ["-O2"], "verbose": False, "directory": _jit_dir()}}
        try:
            self.function = ca.Function("omega_jacobian", [w, a, s], [flat], ["omega", "alpha", "s"], ["out"], opts)
            self.jit = bool(jit)
        except RuntimeError as exc:  # no C compiler: CasADi's virtual machine, ~5x slower
            warnings.warn(f"CasADi JIT compilation failed ({str(exc).splitlines()[0]}); using the interpreter")
            self.function = ca.Function("omega_jacobian", [w, a, s], [flat], ["omega", "alpha", "s"], ["out"])
        sizes = [E, 3 * Sn, 3 * Sn, 3 * Sn, 3]
        edges = np.concatenate([[0], np.cumsum(sizes)])
        self.slices = {name: slice(int(lo), int(hi)) for name, lo, hi in zip(BLOCKS, edges[:-1], edges[1:])}
        self.n_inputs = int(edges[-1])
        self._maps = {}

    def jacobians(self, omega, alpha=None, specific_force=None):
        """omega_hat at zero error and its Jacobian for one configuration.

        Parameters
        ----------
        omega : array_like, shape (3,)
            rad/s.
        alpha : array_like, shape (3,), optional
            rad/s^2 (default 0).
        specific_force : array_like, shape (3,), optional
            m/s^2 (default 0).

        Returns
        -------
        omega_hat : ndarray, shape (3,)
        J : dict of ndarray
            One (3, size) block per name of :data:`BLOCKS`.
        """
        w_hat, J = self.jacobians_many(np.reshape(omega, (1, 3)),
                                       None if alpha is None else np.reshape(alpha, (1, 3)),
                                       None if specific_force is None else np.reshape(specific_force, (1, 3)))
        return w_hat[0], {k: v[0] for k, v in J.items()}

    def jacobians_many(self, omega, alpha=None, specific_force=None):
        """Vectorised :meth:`jacobians` over n configurations (``Function.map``).

        Parameters
        ----------
        omega : array_like, shape (n, 3)
        alpha, specific_force : array_like, shape (n, 3) or (3,), optional

        Returns
        -------
        omega_hat : ndarray, shape (n, 3)
        J : dict of ndarray, each (n, 3, size)
        """
        w = as_vectors(omega, "omega").reshape(-1, 3)
        n = len(w)
        a = np.zeros((n, 3)) if alpha is None else np.broadcast_to(as_array(alpha, "alpha"), (n, 3))
        s = np.zeros((n, 3)) if specific_force is None else np.broadcast_to(as_array(specific_force, "specific_force"),
                                                                          (n, 3))
        if np.any(np.all(w == 0, axis=1)):
            raise ValueError("omega: |omega| = 0; the estimator's Jacobian needs a direction")
        f = self._maps.get(n)
        if f is None:
            f = self.function.map(n, "serial") if n > 1 else self.function
            if len(self._maps) < 8:
                self._maps[n] = f
        # evaluate through a zero-copy buffer: CasADi's column-major (size, n) result is
        # numpy's C-ordered (n, size); converting a DM would cost ten times the evaluation
        ins = [np.ascontiguousarray(v, dtype=float) for v in (w, a, s)]
        out = np.empty((n, 3 + 3 * self.n_inputs))
        buf, run = f.buffer()
        for i, v in enumerate(ins):
            buf.set_arg(i, memoryview(v))
        buf.set_res(0, memoryview(out))
        run()
        w_hat = out[:, :3]
        J = out[:, 3:].reshape(n, self.n_inputs, 3).transpose(0, 2, 1)
        return w_hat, {k: J[:, :, sl] for k, sl in self.slices.items()}
