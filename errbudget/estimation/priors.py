"""A-priori directions of omega: what fixes the global sign (and the rotated frame).

Every estimator from W or from the quadratic readings model finds omega up to its
sign; the a-priori ``u`` picks the one with ``omega . u >= 0``. The kinds:

``'true'``
    the true omega (a perfect external reference);
``'self'``
    the paper's self-contained prior (its Eq. selfcontained),
    ``u(t_n) = omega_hat(t_{n-1}) + dt/2 (alpha_hat(t_{n-1}) + alpha_hat(t_n))``,
    started from ``prior0``: a recurrence, run inside the estimators' compiled loops;
:class:`GyroPrior`
    an external gyro, ``u = omega + sigma z`` per sample;
an array of directions
    given, shape (n, 3) (:func:`errbudget.estimate`).

:func:`run_prior` resolves the argument of a run into a :class:`RunPrior`, which
hands each chunk's directions to the estimator (:mod:`errbudget.estimation.protocol`).
"""
from __future__ import annotations
from ..errors import InputError, InputTypeError

# numpy is imported where it is used: the command line reads PRIORS without loading it (errbudget --help's
# start-up: benchmarks/bench_startup.py)

__all__ = ["GyroPrior", "PRIORS", "RunPrior", "check_directions", "parse_prior", "run_prior"]

#: names of the priors of a run
PRIORS = ("true", "self", "gyro")
# how the compiled loops read the prior array: given per sample, or the start of the recurrence
KIND_GIVEN, KIND_SELF = 0, 1


class GyroPrior:
    """An external gyro as a-priori direction: ``u = omega + sigma z`` per sample.

    Parameters
    ----------
    sigma : float
        White noise of the gyro per sample and component, rad/s (>= 0).
    """

    def __init__(self, sigma):
        from .._validate import as_nonnegative

        self.sigma = as_nonnegative(sigma, "sigma", "rad/s")

    def __repr__(self):
        return f"GyroPrior(sigma={self.sigma:g} rad/s)"


class RunPrior:
    """The prior of one run (see :func:`run_prior`).

    Parameters
    ----------
    name : {'true', 'self', 'gyro'}
    start : array_like, shape (3,), optional
        The start of the self-contained recurrence, rad/s (``'self'``).
    sigma : float
        The gyro's noise, rad/s (``'gyro'``).
    gyroscope : errbudget.model.gyro.Gyroscope, optional
        A gyroscope whose simulated readings are the directions (``'gyro'``).
    dt : float, optional
        Sample interval, s (with ``gyroscope``).

    Attributes
    ----------
    kind : int
        How the compiled loops read :meth:`directions` (private to the estimators).
    """

    def __init__(self, name, start=None, sigma=0.0, gyroscope=None, dt=None):
        import numpy as np

        self.name, self.sigma = name, float(sigma)
        self.start = None if start is None else np.asarray(start, float).reshape(1, 3).copy()
        self.kind = KIND_SELF if name == "self" else KIND_GIVEN
        self.gyroscope, self.dt = gyroscope, dt
        self._errors, self._n0 = None, 0

    @property
    def is_recurrence(self):
        """True for the self-contained prior (the estimator carries it from sample to sample)."""
        return self.kind == KIND_SELF

    def directions(self, omega, rng=None):
        """The prior array of a chunk: shape (m, 3) per sample, or (1, 3) (the recurrence's start).

        Parameters
        ----------
        omega : ndarray, shape (m, 3)
            True angular velocity of the chunk, rad/s.
        rng : numpy.random.Generator, optional
            The gyro's noise stream (``'gyro'``).
        """
        import numpy as np

        if self.name == "true":
            return omega
        if self.name == "self":
            return self.start
        if self.gyroscope is not None:  # the gyroscope's readings, simulated chunk after chunk
            if self._errors is None:
                self._errors = self.gyroscope.stream(self.dt, rng)
            m = len(omega)
            out = omega + self._errors(self._n0, m)
            self._n0 += m
            return out
        return omega + self.sigma * rng.standard_normal(np.shape(omega))

    def __repr__(self):
        if self.gyroscope is not None:
            return repr(self.gyroscope)
        return {"true": "'true'", "self": "'self'"}.get(self.name, f"GyroPrior(sigma={self.sigma:g} rad/s)")


def run_prior(prior, omega0, prior0=None, dt=None):
    """Resolve the ``prior`` argument of a run.

    Parameters
    ----------
    prior : {'true', 'self'}, GyroPrior or errbudget.model.gyro.Gyroscope
        A Gyroscope's readings (omega and its errors, simulated in the time loop) are
        the directions.
    omega0 : array_like, shape (3,)
        True omega at t = 0 (rad/s): the default start of ``'self'``.
    prior0 : array_like, shape (3,), optional
        Start of the self-contained recurrence, rad/s; only with ``'self'`` (with any
        other prior it would be ignored, so it is refused).
    dt : float, optional
        Sample interval, s (needed by a Gyroscope's noise processes).

    Returns
    -------
    RunPrior

    Raises
    ------
    ValueError
        Unknown prior; ``'self'`` without a direction to start from; ``prior0`` given
        with another prior.
    TypeError
        ``prior`` neither a name nor a GyroPrior.
    """
    import numpy as np

    from .._validate import as_vector

    from ..model.gyro import Gyroscope

    if not isinstance(prior, (str, GyroPrior, Gyroscope)):
        raise InputTypeError("prior", "expected 'true', 'self', GyroPrior(sigma) or a Gyroscope, got "
                        f"{type(prior).__name__} {prior!r:.60}")
    if prior0 is not None and not (isinstance(prior, str) and prior == "self"):
        raise InputError("prior0", f"only the self-contained prior ('self') starts from prior0; got prior={prior!r}")
    if isinstance(prior, GyroPrior):
        return RunPrior("gyro", sigma=prior.sigma)
    if isinstance(prior, Gyroscope):
        if dt is None:
            raise InputError("dt", "a gyroscope's noise processes need the sample interval")
        return RunPrior("gyro", gyroscope=prior, dt=float(dt))
    if prior == "true":
        return RunPrior("true")
    if prior == "self":
        if prior0 is None:
            prior0, name = omega0, "prior0 (default: the true omega at t = 0)"
        else:
            name = "prior0"
        p0 = as_vector(prior0, "prior0")
        if not np.any(p0):  # not the norm: it overflows for 1e154 (1,1,1)
            raise InputError(name, "|omega| = 0, the self-contained prior needs a starting direction")
        return RunPrior("self", start=p0)
    raise InputError("prior", f"expected 'true', 'self' or GyroPrior(sigma), got {prior!r:.60}")


def parse_prior(prior, n, dt, prior0, need_direction):
    """The a-priori argument of :func:`errbudget.estimate` and :func:`errbudget.estimate_ml`.

    Parameters
    ----------
    prior : 'self' or array_like, shape (3,) or (n, 3)
    n : int
        Samples.
    dt : float or None
        s, with ``'self'``.
    prior0 : array_like, shape (3,) or None
        rad/s, with ``'self'`` (refused with given directions, which would ignore it).
    need_direction : bool
        Refuse a zero given direction.

    Returns
    -------
    p : ndarray, shape (1, 3) or (n, 3)
        The start of the recurrence, or the given directions.
    kind : int
        How the compiled loops read ``p``.
    dt : float
        s (0 if unused).
    """
    import numpy as np

    from .._validate import as_array, as_positive, as_vector

    if prior is None:
        raise InputTypeError("prior", "expected 'self' or an array of directions, got None")
    if isinstance(prior, str):
        if prior != "self":
            raise InputError("prior", f"expected 'self' or an array of directions, got {prior!r:.60}")
        if dt is None or prior0 is None:
            raise InputError("prior", "'self' needs dt (s) and prior0 (rad/s, shape (3,))")
        dt = as_positive(dt, "dt", "s")
        p = as_vector(prior0, "prior0").reshape(1, 3)
        if not np.any(p):  # not the norm: it overflows for 1e154 (1,1,1)
            raise InputError("prior0", "|prior0| = 0, the self-contained prior needs a direction")
        return p, KIND_SELF, float(dt)
    if prior0 is not None:
        raise InputError("prior0", "only the self-contained prior ('self') starts from prior0; the prior given here "
                         "is an array of directions")
    if dt is not None:  # not needed by given directions, but a NaN or negative dt is still a mistake
        as_positive(dt, "dt", "s")
    p = as_array(prior, "prior", ndim=(1, 2))
    if p.shape[-1] != 3 or (p.ndim == 2 and len(p) not in (1, n)):
        raise InputError("prior", f"expected shape (3,) or ({n}, 3), got {p.shape}")
    p = np.ascontiguousarray(np.broadcast_to(p, (n, 3)))
    if need_direction:
        check_directions(p, "prior")
    return p, KIND_GIVEN, 0.0


def check_directions(p, name="prior", t=None, what="a direction"):
    """Raise ValueError if a row of ``p`` (n, 3) is zero (the rotated and ML estimators need a direction).

    Parameters
    ----------
    p : ndarray, shape (n, 3)
    name : str
        The parameter named at the start of the message.
    t : ndarray, shape (n,), optional
        Times of the rows, s (named in the message).
    what : str
        What the rows are, for the message.
    """
    import numpy as np

    zero = np.flatnonzero((p[:, 0] == 0) & (p[:, 1] == 0) & (p[:, 2] == 0))
    if zero.size:
        when = "" if t is None else f" at t = {t[zero[0]]:g} s"
        raise InputError(name, f"{what} is zero{when}; the estimator needs a non-zero direction (the rotated "
                         "frame of 'rotated', the start of the 'ml' search)")
