"""Every estimator of omega, by name: the registry of the records of :mod:`errbudget.estimation.base`.

Each record lives beside its kernel; this module lists where. Its names
(:data:`METHODS`) are read without importing any kernel (the command line's choices,
``errbudget --help`` without numpy); :data:`ESTIMATORS` is made on first use.

===================  ===========  ========  ==================================================
name                 consumes     module    what it is
===================  ===========  ========  ==================================================
``naive``            W            W         square roots in the body frame
``rotated``          W            W         the paper's rotated frame (after Cardou & Angeles 2008)
``nullspace``        W            W         eigenvector of W_S with eigenvalue nearest 0, scaled
                                            to ``|omega|^2 = (lambda_max(W_S) - tr W_S)/2``
``nullspace_trace``  W            W         the same eigenvector, ``|omega|^2 = -tr(W_S)/2``
``ml``               readings     ml        maximum likelihood, Gauss-Newton (Skog et al. 2016)
``fused``            W            filters   extended Kalman filter on omega: alpha integrated,
                                            updated with W_S (:mod:`.fusion`); a filter
``integrate``        W            filters   alpha integrated alone (the filter without updates)
``hybrid``           W            hybrid    a Kalman filter on omega and a gyroscope's bias,
                                            fusing the gyroscope (the run's prior, which it
                                            needs) with the array; a filter
``rts``              W            smoother  the fixed-interval (Rauch-Tung-Striebel) smoother of
                                            ``fused``, for a run of one chunk (a recorded run:
                                            :func:`~errbudget.estimation.smoother.rts_smooth`)
===================  ===========  ========  ==================================================

(``W``: :mod:`.w_estimators`, where a new estimator from W is an entry of
:data:`~errbudget.estimation.w_estimators.W_FORMS` and a branch of its kernel.) What each
declares (:class:`~errbudget.estimation.base.Capabilities`) is its record's, never read
from its name. A new estimator is its module and one line of :data:`_ENTRIES`;
:func:`register` adds one at run time.
"""
from __future__ import annotations
from ..errors import InputError, InputTypeError

# numpy is imported where it is used: the command line reads METHODS without loading it

__all__ = ["ESTIMATORS", "METHODS", "W_METHODS", "get_estimator", "register", "unregister"]

#: (name, module, class, arguments) of every built-in record, in the order of METHODS
_ENTRIES = (
    ("naive", "w_estimators", "WEstimator", ("naive",)),
    ("rotated", "w_estimators", "WEstimator", ("rotated",)),
    ("nullspace", "w_estimators", "WEstimator", ("nullspace",)),
    ("nullspace_trace", "w_estimators", "WEstimator", ("nullspace_trace",)),
    ("ml", "ml", "MLEstimator", ()),
    ("fused", "filters", "FusedEstimator", ()),
    ("integrate", "filters", "IntegrateEstimator", ()),
    ("hybrid", "hybrid", "HybridEstimator", ()),
    ("rts", "smoother", "RTSSmoother", ()),
)
#: names of every built-in estimator
METHODS = tuple(e[0] for e in _ENTRIES)

_made = {}  # ESTIMATORS, once made


def _estimators():
    """ESTIMATORS, made on first use (importing the records' modules)."""
    if not _made:
        from importlib import import_module

        for name, module, cls, args in _ENTRIES:
            _made[name] = getattr(import_module(f".{module}", __package__), cls)(*args)
    return _made


def __getattr__(name):
    if name == "ESTIMATORS":  # every estimator, by name (the built-in ones and those registered)
        return _estimators()
    if name == "W_METHODS":  # the estimators linearised from W (:func:`errbudget.estimate` reads the built-in ones)
        return tuple(k for k, v in _estimators().items() if v.linearisation == "jacobian")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def register(estimator):
    """Add an estimator to the registry (under its ``name``; a name taken is refused).

    Parameters
    ----------
    estimator : errbudget.estimation.base.Estimator

    Returns
    -------
    Estimator
        ``estimator``.

    Raises
    ------
    TypeError
        Not an Estimator.
    ValueError
        Its name empty or already registered.
    """
    from .base import Estimator

    if not isinstance(estimator, Estimator):
        raise InputTypeError("estimator", f"expected an Estimator, got {type(estimator).__name__}")
    known = _estimators()
    if not isinstance(estimator.name, str) or not estimator.name or estimator.name in known:
        raise InputError("estimator", f"expected a new name, got {estimator.name!r:.60} (registered: {sorted(known)})")
    known[estimator.name] = estimator
    return estimator


def unregister(name):
    """Remove an estimator added by :func:`register` (the built-in ones stay).

    Parameters
    ----------
    name : str
    """
    if name in METHODS:
        raise InputError("name", f"{name!r} is a built-in estimator")
    _estimators().pop(name, None)


def get_estimator(name):
    """The estimator of a name (ValueError naming ``estimator`` otherwise).

    Parameters
    ----------
    name : str or Estimator
        A key of :data:`ESTIMATORS`, or an :class:`~errbudget.estimation.base.Estimator` (returned as is).

    Returns
    -------
    Estimator

    Raises
    ------
    TypeError
        ``name`` neither a string nor an Estimator (e.g. a list).
    ValueError
        An unknown name.
    """
    from .base import Estimator

    if isinstance(name, Estimator):
        return name
    known = _estimators()
    if not isinstance(name, str):
        raise InputTypeError("estimator", f"expected a name, one of {sorted(known)}, or an Estimator; got "
                        f"{type(name).__name__} {name!r:.60}")
    try:
        return known[name]
    except KeyError:
        raise InputError("estimator", f"expected one of {sorted(known)}, got {name!r:.60}") from None
