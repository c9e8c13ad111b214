"""CasADi functions compiled from the SymPy results of :mod:`errbudget.analysis.symbolic`.

For one array and estimator, :class:`CompiledArray` builds the whole measurement
chain as a CasADi expression graph, every piece translated from SymPy (nothing is
written a second time by hand):

1. each element's reading, :func:`errbudget.analysis.symbolic.reading_expr`, built
   from the error-source records (:data:`errbudget.model.sources.SOURCES`), as a
   function of the element's nominal position and direction;
2. the least-squares map ``x = P y`` of the array (:attr:`errbudget.Array.pinv`);
3. M from W (:func:`~errbudget.analysis.symbolic.M_expr`, or the rank-one completion
   for an ``'offdiag'`` array) and the estimator with prior omega: the symbolic form
   its record declares (:meth:`errbudget.estimation.base.Estimator.symbolic_form`, for
   every estimator with ``linearisation = 'jacobian'``; two branches, as the rotated
   frame's Q, are joined by ``if_else`` on the record's selector).

CasADi's automatic differentiation gives the Jacobian of omega_hat with respect to
every error input at zero error, for any omega, alpha and specific force s, by the
chain rule of the simulator's path: the estimator's Jacobian with respect to W
(:func:`estimator_function`), the array's least-squares map, and each element's
reading Jacobian (:func:`element_function`). One block per record of
:data:`SOURCES` that has symbols (:data:`BLOCKS`; its size is ``dim`` per element,
per head or for the array: ``noise`` E, ``bias`` 3 S, ``position`` 3 S,
``misalignment`` 3 S, ``scale_factor`` E, ``specific_force`` 3). Neither compiled
function depends on the geometry, so a new array costs no compilation.

Compiled functions are cached on disk across processes (:func:`cache_dir`): the C
code CasADi generates is compiled once with the system's C compiler into a shared
object keyed on the function, the errbudget version and the source of the modules
that define it; other processes load it instead of compiling. Without
a C compiler the function is kept in CasADi's serialised form (run by its interpreter,
slower, with a warning). Writers go through a private temporary file and an
atomic rename, so concurrent processes never read a partial file. The directory is
private (mode 0700, owned by the user, no symbolic link, checked with its parent before
every load and store; every directory above them owned by root or the user and not
writable by others unless sticky, as ``/tmp``) and only regular files owned by the user
are loaded: a shared object planted by someone else is never run. No other temporary directory is used
(CasADi's own JIT options are not; numba's ``cache=True`` files live in its own
``__pycache__`` or ``$NUMBA_CACHE_DIR``).
"""
from __future__ import annotations

import hashlib
import os
import shutil
import stat
import subprocess
import tempfile
import warnings
from functools import lru_cache
from pathlib import Path

import numpy as np
from numba import njit

from ..errors import InputError
from .._validate import as_array, as_vectors
from ..model.geometry import check_array
from ..model.sources import SOURCES

__all__ = ["BLOCKS", "ELEMENT_BATCH", "SMALL", "CompiledArray", "cache_dir", "cached_function", "compiled_for", "element_function",
           "estimator_function", "evaluate", "to_casadi"]

#: the Jacobian blocks, in order: the records of SOURCES that have symbols
BLOCKS = tuple(s.name for s in SOURCES if s.has_block)
#: elements per call of :func:`element_function`
ELEMENT_BATCH = 64
#: up to this many configurations, :meth:`CompiledArray.jacobians_many` assembles with numpy (start-up),
#: beyond with its compiled pass (throughput); tests/test_budget.py checks that the two agree
SMALL = 256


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
    import casadi as ca
    import sympy as sp

    module = {"sqrt": ca.sqrt, "Abs": ca.fabs, "sign": ca.sign, "acos": ca.acos, "pi": np.pi}
    if isinstance(expr, sp.MatrixBase):
        f = sp.lambdify(args, list(expr), modules=[module, "math"])
        return lambda *v: ca.vertcat(*f(*v))
    return sp.lambdify(args, expr, modules=[module, "math"])


# ------------------------------------------------------------------------ disk cache
class _Refused(OSError):
    """A cache directory or entry that is not private to this user (a link, another owner, writable by others)."""


def _check_private(path, kind):
    """Refuse ``path`` unless it is (by ``lstat``, links not followed) a ``kind`` ('dir' or 'file') owned by
    this user and not writable by group or others."""
    st = os.lstat(path)
    what = {"dir": stat.S_ISDIR, "file": stat.S_ISREG}[kind]
    if stat.S_ISLNK(st.st_mode):
        raise _Refused(f"{path} is a symbolic link")
    if not what(st.st_mode):
        raise _Refused(f"{path} is not a {'directory' if kind == 'dir' else 'regular file'}")
    if st.st_uid != os.getuid():
        raise _Refused(f"{path} is owned by uid {st.st_uid}, not by this user (uid {os.getuid()})")
    if st.st_mode & 0o022:
        who = "group and others" if st.st_mode & 0o022 == 0o022 else "group" if st.st_mode & 0o020 else "others"
        raise _Refused(f"{path} is writable by {who} (mode {stat.S_IMODE(st.st_mode):o})")
    return st


def _check_ancestors(path):
    """Refuse the directories above the cache's parent that someone else could change: every ancestor of
    ``path`` (``path`` included, up to ``/``; by ``lstat``) must be a directory owned by root or this user, and
    not writable by group or others unless its sticky bit is set (as ``/tmp``: others may add entries there,
    not rename or delete this user's). A symbolic link among them is followed and its target's ancestors are
    checked the same way (the link itself can be replaced only by whoever can write the directory holding it,
    which is checked too). Components that do not exist yet are skipped (they are created with mode 0700)."""
    uid = os.getuid()
    seen = set()
    todo = [Path(os.path.abspath(path))]
    while todo:
        p = todo.pop()
        for a in (p, *p.parents):
            if a in seen:
                continue
            seen.add(a)
            try:
                st = os.lstat(a)
            except FileNotFoundError:
                continue
            if stat.S_ISLNK(st.st_mode):
                todo.append(Path(os.path.realpath(a)))
                continue
            if not stat.S_ISDIR(st.st_mode):
                raise _Refused(f"{a}, above the cache directory, is not a directory")
            if st.st_uid not in (0, uid):
                raise _Refused(f"{a}, above the cache directory, is owned by uid {st.st_uid}, neither root nor this "
                               f"user (uid {uid})")
            if st.st_mode & 0o022 and not st.st_mode & stat.S_ISVTX:
                who = ("group and others" if st.st_mode & 0o022 == 0o022 else "group" if st.st_mode & 0o020
                       else "others")
                raise _Refused(f"{a}, above the cache directory, is writable by {who} without the sticky bit "
                               f"(mode {stat.S_IMODE(st.st_mode):o}): they could replace what lies below it")


def _cache_path():
    """The cache directory's path (not created, not checked)."""
    from .._version import __version__

    base = os.environ.get("ERRBUDGET_CACHE_DIR")
    if not base:
        base = os.path.join(os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"),
                            "errbudget")
    return Path(base) / f"casadi-{__version__}"


def _check_cache_dir(d):
    """The directory and its parent are private to this user, and no one else can change the directories above
    them (checked before every load and store)."""
    _check_ancestors(d.parent.parent)
    _check_private(d.parent, "dir")
    _check_private(d, "dir")


def _make_private(path):
    """Create ``path`` and its missing parents, each with mode 0700 (``mkdir(parents=True)`` makes the parents
    0777 & ~umask: group-writable under a umask of 002)."""
    path = Path(os.path.abspath(path))
    missing = [a for a in (path, *path.parents) if not os.path.lexists(a)]
    for a in reversed(missing):
        try:
            os.mkdir(a, 0o700)
        except FileExistsError:
            pass


def cache_dir():
    """The directory of compiled functions: ``$ERRBUDGET_CACHE_DIR``, else ``$XDG_CACHE_HOME/errbudget``
    (``~/.cache/errbudget``), one subdirectory ``casadi-<version>`` per errbudget version.

    Both that directory and its parent (``$ERRBUDGET_CACHE_DIR`` itself) are created
    with mode 0700 when missing (and so are missing directories above them), and refused
    (None, with a warning: nothing is cached or loaded) when either is a symbolic link,
    not owned by this user, or writable by group or others. Every directory above them,
    up to ``/``, is checked too: each must be owned by root or this user and not
    writable by group or others unless its sticky bit is set (``/tmp`` passes, a
    world-writable ``$XDG_CACHE_HOME`` does not: whoever can write it could rename the
    cache away and put their own in its place); a symbolic link among them is followed
    and its target checked the same way. The directories are checked before anything
    is created in them, so a planted link receives nothing. :func:`cached_function`
    checks them all again before every load and every store, and checks each entry too.

    Returns
    -------
    pathlib.Path or None
    """
    d = _cache_path()
    try:
        _check_ancestors(d.parent.parent)  # before creating anything below them
        if not os.path.lexists(d.parent):
            _make_private(d.parent)
        _check_private(d.parent, "dir")  # before creating anything in it
        try:
            os.mkdir(d, 0o700)
        except FileExistsError:
            pass
        _check_cache_dir(d)
    except OSError as exc:
        warnings.warn(f"errbudget: not caching compiled functions ({exc})", stacklevel=3)
        return None
    return d


@lru_cache(maxsize=None)
def _code_hash():
    """Hash of the modules that define a compiled chain (a change rebuilds the cache entries)."""
    here = Path(__file__).resolve().parent  # the files, not the modules: importing symbolic would load SymPy
    h = hashlib.sha256()
    for f in (*sorted((here.parent / "model" / "sources").glob("*.py")), here / "symbolic.py", here / "compiled.py",
              here.parent / "estimation" / "w_estimators.py"):  # the estimators' symbolic forms
        h.update(f.read_bytes())
    return h.hexdigest()


def _entries(d, key, name):
    """The cache entries of a function: its shared object and its serialised form."""
    digest = hashlib.sha256(key + _code_hash().encode()).hexdigest()[:32]
    return d / f"{name}-{digest}.so", d / f"{name}-{digest}.casadi"


def _compile_so(fun, path):
    """Generate C for ``fun`` and compile it into the shared object ``path``; False if no compiler works."""
    cc = os.environ.get("CC", "cc")
    if shutil.which(cc) is None:
        return False
    import casadi as ca

    tmpdir = tempfile.mkdtemp(prefix=".build-", dir=path.parent)  # mode 0700, inside the checked directory
    try:
        cg = ca.CodeGenerator(fun.name(), {"with_header": False})
        cg.add(fun)
        src = os.path.join(tmpdir, f"{fun.name()}.c")
        Path(src).write_text(cg.dump())
        so = os.path.join(tmpdir, "out.so")
        res = subprocess.run([cc, "-O2", "-shared", "-fPIC", "-o", so, src], capture_output=True, text=True)
        if res.returncode != 0:
            warnings.warn(f"errbudget: C compilation failed ({res.stderr.strip().splitlines()[:1]}); using CasADi's "
                          "interpreter (slower)", stacklevel=4)
            return False
        os.chmod(so, 0o700)
        _check_cache_dir(path.parent)  # again: the compiler ran for a while
        os.replace(so, path)  # atomic: readers see the whole file or none; replaces a link, never follows it
        return True
    finally:
        shutil.rmtree(tmpdir, ignore_errors=True)


def _load(d, so, ser, name):
    """Load a cached entry, after checking the directory and the entry; None if there is none or it is refused."""
    import casadi as ca

    for path, load in ((so, lambda p: ca.external(name, p)), (ser, ca.Function.load)):
        if not os.path.lexists(path):
            continue
        try:
            _check_cache_dir(d)
            _check_private(path, "file")
        except OSError as exc:
            warnings.warn(f"errbudget: not loading the cached {name} ({exc}); building it again", stacklevel=4)
            continue
        return load(str(path))
    return None


def _store(fun, d, so, ser, name):
    """Store a built function (shared object, else serialised form), after checking the directory;
    the function to use (the loaded shared object, or ``fun``)."""
    import casadi as ca

    try:
        _check_cache_dir(d)
        if _compile_so(fun, so):
            return ca.external(name, str(so))
    except _Refused as exc:
        warnings.warn(f"errbudget: not caching {name} ({exc})", stacklevel=4)
        return fun
    except OSError as exc:
        warnings.warn(f"errbudget: could not compile {name} ({exc}); using CasADi's interpreter", stacklevel=4)
    try:
        _check_cache_dir(d)
        fd, tmp = tempfile.mkstemp(prefix=".ser-", dir=d)
    except OSError as exc:
        warnings.warn(f"errbudget: not caching {name} ({exc})", stacklevel=4)
        return fun
    os.close(fd)
    try:
        fun.save(tmp)
        os.replace(tmp, ser)
    finally:
        if os.path.lexists(tmp):
            os.unlink(tmp)
    return fun


def cached_function(key, name, build):
    """A CasADi function from the disk cache, or built by ``build()`` and stored.

    The cache directory (:func:`cache_dir`) and its parent are checked before every
    load and every store, and an entry is loaded only if it is a regular file (not a
    link) owned by this user and not writable by others: ``casadi.external`` loads a
    shared object, i.e. runs its code. A refused directory or entry is not used (a
    warning; the function is built, and stored only in a directory that passes).

    Parameters
    ----------
    key : bytes
        Identifies the function (hashed with the errbudget version and code).
    name : str
        The function's name (as ``build`` names it).
    build : callable
        ``() -> casadi.Function`` (an SX function).

    Returns
    -------
    casadi.Function
    """
    d = cache_dir()
    if d is not None:
        so, ser = _entries(d, key, name)
        fun = _load(d, so, ser, name)
        if fun is not None:
            return fun
    fun = build()
    if d is None:
        return fun
    return _store(fun, d, so, ser, name)


# ------------------------------------------------------------------------ the chain
@lru_cache(maxsize=None)
def _reading_fun():
    """The reading of one element, (w, a, s, r, d, block symbols...) -> y, from the SymPy records."""
    from . import symbolic as S

    y, sy = S.reading_expr()
    blocks = [sy[name] for name in BLOCKS]
    args = [c for m in (sy["w"], sy["a"], sy["s"], sy["r"], sy["d"]) for c in m] + [c for b in blocks for c in b]
    f = to_casadi(args, y)

    def reading(w, a, s, r, d, block_values):
        vals = [v[i] for v in (w, a, s, r, d) for i in range(3)]
        for v in block_values:
            vals += [v[i] for i in range(v.shape[0])]
        return f(*vals)

    return reading


@lru_cache(maxsize=None)
def _estimator_exprs(estimator, offdiag, frame_angle=0.0):
    """The selector (or None) and the CasADi callables (W entries, u) -> omega_hat of a registered record's
    symbolic form (:meth:`errbudget.estimation.base.Estimator.symbolic_form`)."""
    import sympy as sp

    from . import symbolic as S

    record = _RECORDS[(estimator, frame_angle)]
    Wm = sp.Matrix(3, 3, sp.symbols("W0:9", real=True))
    u = S.vec3("u")
    M = S.completion_expr(Wm) if offdiag else S.M_expr(Wm)
    args = list(Wm) + list(u)
    selector, branches = record.symbolic_form(S, M, u)
    return (None if selector is None else to_casadi(args, selector)), tuple(to_casadi(args, b) for b in branches)


_RECORDS = {}  # the records seen by _check_estimator, by key: their symbolic forms build the compiled functions


def _check_estimator(estimator):
    """``(name, frame_angle)`` of an estimator linearised from W (``linearisation = 'jacobian'``): a name of the
    registry or its record (ValueError naming ``estimator`` otherwise)."""
    from ..estimation.base import Estimator
    from ..estimation.registry import ESTIMATORS, W_METHODS

    record = estimator if isinstance(estimator, Estimator) else ESTIMATORS.get(estimator) \
        if isinstance(estimator, str) else None
    if record is None or record.linearisation != "jacobian":
        raise InputError("estimator", f"expected one of {', '.join(map(repr, W_METHODS))}, got {estimator!r} (the "
                         "maximum-likelihood estimator's sensitivity is errbudget.analysis.sensitivity."
                         "readings_jacobian; it attains errbudget.design.crb to first order)")
    _RECORDS.setdefault(record.key, record)
    return record.key


def _omega_hat(x9, u, estimator, offdiag, frame_angle=0.0):
    import casadi as ca

    selector, est = _estimator_exprs(estimator, offdiag, frame_angle)
    args = [x9[i] for i in range(9)] + [u[i] for i in range(3)]
    if selector is not None:  # two branches (the rotated frame's Q), chosen as in the kernel
        return ca.if_else(selector(*args) >= 0, est[0](*args), est[1](*args))
    return est[0](*args)


def estimator_function(estimator="rotated", offdiag=False):
    """The estimator alone as a compiled function, with its Jacobian.

    Parameters
    ----------
    estimator : {'rotated', 'naive', 'nullspace', 'nullspace_trace'} or WEstimator
        A name, or an estimator from W (``'rotated'`` with a frame angle).
    offdiag : bool
        The rank-one completion of an ``'offdiag'`` array.

    Returns
    -------
    casadi.Function
        ``(W (9, row-major vec), u (3)) -> [omega_hat (3); vec(d omega_hat / d vec W) (27, column-major)]``,
        1/s^2 and rad/s in, rad/s and rad/s per (1/s^2) out.
    """
    name, angle = _check_estimator(estimator)
    return _estimator_function(name, bool(offdiag), angle)


@lru_cache(maxsize=None)
def _estimator_function(estimator, offdiag, frame_angle):
    def build():
        import casadi as ca

        W, u = ca.SX.sym("W", 9), ca.SX.sym("u", 3)
        w_hat = _omega_hat(W, u, estimator, offdiag, frame_angle)
        out = ca.cse(ca.vertcat(w_hat, ca.vec(ca.densify(ca.jacobian(w_hat, W)))))
        return ca.Function("estimator_jacobian", [W, u], [out], ["W", "u"], ["out"])

    frame = f"|frame {frame_angle!r}" if frame_angle else ""  # the paper's frame (angle 0): no frame in the key
    return cached_function(f"estimator|{estimator}|{offdiag}{frame}".encode(), "estimator_jacobian", build)


@lru_cache(maxsize=None)
def element_function():
    """One element's reading Jacobian at zero error, as a compiled function.

    Returns
    -------
    casadi.Function
        ``(omega (3), alpha (3), s (3), r (3), d (3)) -> dy/dz (n_z)`` for
        :data:`ELEMENT_BATCH` elements at once (each input 3 x ELEMENT_BATCH, the
        output n_z x ELEMENT_BATCH; :func:`evaluate` with ``batch``): the derivative of
        the reading of an element at position r (m) sensing along d, in the
        configuration (omega rad/s, alpha rad/s^2, s m/s^2), with respect to the symbols
        of every block of :data:`BLOCKS` in order (its own entries: one element's, or
        its head's, or the array's), at zero error.
    """
    def build():
        import casadi as ca

        by_name = {s.name: s for s in SOURCES}
        w, a, s, r, d = (ca.SX.sym(n, 3) for n in ("w", "a", "s", "r", "d"))
        z = [ca.SX.sym(b, by_name[b].dim) for b in BLOCKS]
        y = _reading_fun()(w, a, s, r, d, z)
        zz = ca.vertcat(*z)
        J = ca.substitute(ca.jacobian(y, zz), zz, ca.DM.zeros(zz.shape[0]))
        one = ca.Function("element_jacobian_1", [w, a, s, r, d], [ca.cse(ca.vec(ca.densify(J)))])
        # ELEMENT_BATCH elements per call: the compiled loop, not a call per element (CasADi's fixed cost of
        # a call is many times one element's arithmetic)
        many = one.map(ELEMENT_BATCH, "serial")
        ins = [ca.SX.sym(n, 3, ELEMENT_BATCH) for n in ("w", "a", "s", "r", "d")]
        return ca.Function("element_jacobian", ins, [many(*ins)], ["omega", "alpha", "s", "r", "d"], ["dy_dz"])

    return cached_function(f"element|{ELEMENT_BATCH}|".encode() + "|".join(BLOCKS).encode(), "element_jacobian",
                           build)


class CompiledArray:
    r"""The compiled measurement chain of one array (see the module docstring).

    The Jacobian of omega_hat with respect to every error input is the chain rule of
    the simulator's path, every factor compiled from SymPy:

    .. math:: J = \frac{\partial \hat\omega}{\partial\, \mathrm{vec} W}\; P_W\;
              \frac{\partial y}{\partial z},

    the estimator's Jacobian (:func:`estimator_function`), the rows of the array's
    least-squares map that give W, and each element's reading Jacobian
    (:func:`element_function`), assembled per block. Neither compiled function
    depends on the geometry: a new array costs no compilation.

    Parameters
    ----------
    array : errbudget.Array
    estimator : {'rotated', 'naive', 'nullspace', 'nullspace_trace'}

    Attributes
    ----------
    slices : dict
        Column range of each block of J (keys of :data:`BLOCKS`).
    n_inputs : int
        Columns of J.
    """

    def __init__(self, array, estimator="rotated"):
        check_array(array)
        name, angle = _check_estimator(estimator)
        if array.mode == "nonlinear":
            raise InputError("array", f"{array.name!r} observes omega only nonlinearly (mode 'nonlinear'): there is no "
                             f"least-squares W for the {name!r} estimator; use errbudget.design.crb for the "
                             "bound that the 'ml' estimator attains")
        self.array, self.estimator, self.frame_angle = array, name, angle
        self.record = _RECORDS[(name, angle)]  # the estimator's record (its declared singular points, ...)
        by_name = {s.name: s for s in SOURCES}
        self._blocks = [by_name[b] for b in BLOCKS]
        sizes = [src.block_size(array) for src in self._blocks]
        edges = np.concatenate([[0], np.cumsum(sizes)])
        self.slices = {name: slice(int(lo), int(hi)) for name, lo, hi in zip(BLOCKS, edges[:-1], edges[1:])}
        self.n_inputs = int(edges[-1])
        self._P9 = np.ascontiguousarray(array.pinv[:9])
        # every entry of every block: which columns of dy/dz, which elements (a head's, the array's, one)
        col, rows = 0, []
        for src in self._blocks:
            for members in _groups(array, src.per):
                for j in range(src.dim):
                    rows.append((col + j, members))
            col += src.dim
        self._entry_col = np.array([r[0] for r in rows], dtype=np.int64)
        self._entry_count = np.array([len(r[1]) for r in rows], dtype=np.int64)
        self._entry_elems = np.zeros((len(rows), int(self._entry_count.max())), dtype=np.int64)
        for k, (_, members) in enumerate(rows):
            self._entry_elems[k, :len(members)] = members
        self._estimator = _estimator_function(name, array.mode == "offdiag", angle)
        self._element = element_function()
        self._maps = {}
        self._selections = {}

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

    def _entries(self, blocks):
        """The entries (columns of J) of ``blocks`` (None: all) and their column ranges, cached per selection."""
        key = None if blocks is None else tuple(b for b in BLOCKS if b in set(blocks))
        if key not in self._selections:
            if key is None:
                idx, slices = np.arange(self.n_inputs), self.slices
            else:
                if set(blocks) - set(BLOCKS):
                    raise InputError("blocks", f"expected names of {BLOCKS}, got {sorted(set(blocks) - set(BLOCKS))}")
                idx = np.concatenate([np.arange(self.slices[b].start, self.slices[b].stop) for b in key]
                                     + [np.zeros(0, np.int64)])
                edges = np.cumsum([0] + [self.slices[b].stop - self.slices[b].start for b in key])
                slices = {b: slice(int(lo), int(hi)) for b, lo, hi in zip(key, edges[:-1], edges[1:])}
            self._selections[key] = (np.ascontiguousarray(self._entry_col[idx]),
                                     np.ascontiguousarray(self._entry_count[idx]),
                                     np.ascontiguousarray(self._entry_elems[idx]), slices)
        return self._selections[key]

    def jacobians_many(self, omega, alpha=None, specific_force=None, blocks=None, *, checked=False):
        """Vectorised :meth:`jacobians` over n configurations (``Function.map``).

        Parameters
        ----------
        omega : array_like, shape (n, 3)
            rad/s.
        alpha, specific_force : array_like, shape (n, 3) or (3,), optional
            rad/s^2, m/s^2.
        blocks : iterable of str, optional
            Only these blocks of :data:`BLOCKS` (default all): the chain rule costs in proportion to the
            blocks' columns, so a budget assembles the blocks of its sources only (each block's numbers
            are the same either way).
        checked : bool
            The inputs are checked already (finite float ndarrays, ``omega`` of shape (n, 3)): the caller, a
            public function, validated them once.

        Returns
        -------
        omega_hat : ndarray, shape (n, 3)
        J : dict of ndarray, each (n, 3, size)
            By block name.
        """
        from ..model.kinematics import W_matrix

        check = (lambda x, name: x) if checked else as_array  # noqa: E731
        w = omega if checked else as_vectors(omega, "omega").reshape(-1, 3)
        n = len(w)
        a = np.zeros((n, 3)) if alpha is None else np.broadcast_to(check(alpha, "alpha"), (n, 3))
        s = np.zeros((n, 3)) if specific_force is None else np.broadcast_to(check(specific_force, "specific_force"),
                                                                          (n, 3))
        if np.any(np.all(w == 0, axis=1)):
            raise InputError("omega", "|omega| = 0; the estimator's Jacobian needs a direction")
        arr = self.array
        E = arr.n_elements
        est = evaluate(self._estimator, (W_matrix(w, checked=True).reshape(n, 9), w), 30, self._maps)
        rep = lambda v: np.repeat(v, E, axis=0)  # noqa: E731  (configuration-major, element-minor)
        til = lambda v: np.tile(v, (n, 1))  # noqa: E731
        Dy = evaluate(self._element, (rep(w), rep(a), rep(s), til(arr.positions), til(arr.directions)), None,
                      self._maps, batch=ELEMENT_BATCH).reshape(n, E, -1)
        entry_col, entry_count, entry_elems, slices = self._entries(blocks)
        out = np.empty((n, 3, len(entry_col)))
        if n <= SMALL:  # numpy: a first budget in a new process does not pay numba's start-up (~0.7 s)
            FW = est[:, 3:].reshape(n, 9, 3).transpose(0, 2, 1)
            Jy = FW @ self._P9
            for k, (col, cnt) in enumerate(zip(entry_col, entry_count)):
                e = entry_elems[k, :cnt]
                out[:, :, k] = np.einsum("nie,ne->ni", Jy[:, :, e], Dy[:, e, col])
        else:
            _chain(est, self._P9, Dy, entry_col, entry_count, entry_elems, out)
        return est[:, :3], {k: out[:, :, sl] for k, sl in slices.items()}


def _groups(array, per):
    """The elements that share each entry of a block (a list of element indices per entry)."""
    if per == "element":
        return [[e] for e in range(array.n_elements)]
    if per == "array":
        return [list(range(array.n_elements))]
    return [list(np.flatnonzero(array.sensor == k)) for k in range(array.n_sensors)]


@njit(cache=True, nogil=True)
def _chain(est, P9, Dy, entry_col, entry_count, entry_elems, out):
    """The chain rule, one configuration at a time (its numbers stay in cache).

    ``Jy = FW P9`` (d omega_hat / d y, 3 x E, with FW = d omega_hat / d vec W from
    ``est[c, 3:]``, column-major) and for every entry k of the blocks
    ``out[c, i, k] = sum over its elements e of Jy[i, e] Dy[c, e, entry_col[k]]``.
    """
    n, E = Dy.shape[0], Dy.shape[1]
    Jy = np.empty((E, 3))
    for c in range(n):
        for e in range(E):  # three accumulators side by side: the sums do not wait on each other
            j0 = j1 = j2 = 0.0
            for q in range(9):
                p = P9[q, e]
                j0 += est[c, 3 + 3 * q] * p
                j1 += est[c, 4 + 3 * q] * p
                j2 += est[c, 5 + 3 * q] * p
            Jy[e, 0], Jy[e, 1], Jy[e, 2] = j0, j1, j2
        for k in range(entry_col.shape[0]):
            col = entry_col[k]
            a0 = a1 = a2 = 0.0
            for m in range(entry_count[k]):
                e = entry_elems[k, m]
                d = Dy[c, e, col]
                a0 += Jy[e, 0] * d
                a1 += Jy[e, 1] * d
                a2 += Jy[e, 2] * d
            out[c, 0, k], out[c, 1, k], out[c, 2, k] = a0, a1, a2


def evaluate(fun, inputs, size, maps=None, batch=1):
    """Evaluate a CasADi function on n stacked inputs through a zero-copy buffer.

    Parameters
    ----------
    fun : casadi.Function
        One output of ``size`` rows.
    inputs : sequence of ndarray, each (n, k)
    size : int or None
        Rows of the output (None: from the function).
    maps : dict, optional
        Cache of ``fun.map(n)`` by (function, n) (a few are kept).
    batch : int
        Rows ``fun`` takes per call (a function mapped over ``batch`` columns inside); the
        rows are padded to a multiple of it.

    Returns
    -------
    ndarray, shape (n, size)
        CasADi's column-major (size, n) result is numpy's C-ordered (n, size), written in
        place: a DM and its conversion would cost many times the evaluation
        (:doc:`/theory/estimation_notes`).
    """
    n_rows = len(inputs[0])
    size = fun.size1_out(0) * fun.size2_out(0) // batch if size is None else size
    n = -(-n_rows // batch)  # calls
    if n * batch != n_rows:  # pad with copies of the first row (any valid input)
        inputs = [np.concatenate([v, np.broadcast_to(v[:1], (n * batch - n_rows,) + v.shape[1:])]) for v in inputs]
    key = (id(fun), n)
    maps = {} if maps is None else maps
    f = maps.get(key)
    if f is None:
        f = fun.map(n, "serial") if n > 1 else fun
        if len(maps) < 16:
            maps[key] = f
    ins = [np.ascontiguousarray(v, dtype=float) for v in inputs]
    out = np.empty((n * batch, size))
    buf, run = f.buffer()
    for i, v in enumerate(ins):
        buf.set_arg(i, memoryview(v))
    buf.set_res(0, memoryview(out))
    run()
    return out[:n_rows]


_COMPILED = {}
_COMPILED_MAX = 32


def compiled_for(array, estimator="rotated"):
    """The :class:`CompiledArray` of an array, built once per geometry (and loaded from disk after).

    Keeps the last 32 geometries in memory (a sweep over geometries does not grow
    without bound).

    Parameters
    ----------
    array : errbudget.Array
    estimator : {'rotated', 'naive', 'nullspace', 'nullspace_trace'} or WEstimator

    Returns
    -------
    CompiledArray
    """
    check_array(array)
    key = (array.positions.tobytes(), array.directions.tobytes(), array.sensor.tobytes(), _check_estimator(estimator))
    c = _COMPILED.pop(key, None)
    if c is None:
        c = CompiledArray(array, estimator)
    _COMPILED[key] = c  # most recent last
    while len(_COMPILED) > _COMPILED_MAX:
        _COMPILED.pop(next(iter(_COMPILED)))
    return c
