"""The estimator interface: what an estimator of omega declares and how it runs a chunk.

An :class:`Estimator` is a record: its class attributes declare what it needs, and the
layers above read those declarations, never its name (:data:`CAPABILITIES`):

``consumes``
    ``'W'`` (the least-squares ``[vec W; s]`` of the readings) or ``'readings'`` (the
    raw readings).
``is_filter``
    A filter: stateful over a time series (its error is not a function of one sample;
    an ensemble of independent samples does not suit it).
``needs_noise``
    It is given the elements' white noise per sample (``sigma`` of :meth:`Estimator.start`).
``needs_gyroscope``
    It reads a classical gyroscope, the run's prior (``prior=Gyroscope(...)``).
``linearisation``
    How :mod:`errbudget.analysis.linear_budget` linearises it: ``'jacobian'`` (the
    compiled chain rule of :mod:`errbudget.analysis.compiled`, from the record's
    :meth:`~Estimator.symbolic_form`), ``'steady_state'`` (a filter's steady state,
    :meth:`~Estimator.steady_state`), or None (no linearised budget).

:meth:`Estimator.start` returns an :class:`EstimatorRun`, which carries the
estimator's state from chunk to chunk and turns each chunk of readings into omega_hat
and alpha_hat. Each record lives beside its kernel (:mod:`.w_estimators`, :mod:`.ml`,
:mod:`.fusion`, :mod:`.hybrid`); :mod:`errbudget.estimation.registry` lists them. This module imports
neither (nor numpy).
"""
from __future__ import annotations

from dataclasses import dataclass

__all__ = ["CAPABILITIES", "Capabilities", "Estimator", "EstimatorRun"]

#: the declared capabilities of an :class:`Estimator`, in the order of :class:`Capabilities`
CAPABILITIES = ("consumes", "is_filter", "needs_noise", "needs_gyroscope", "linearisation")


@dataclass(frozen=True)
class Capabilities:
    """What an estimator declares (see the module docstring).

    Attributes
    ----------
    consumes : {'W', 'readings'}
    is_filter : bool
    needs_noise : bool
    needs_gyroscope : bool
    linearisation : {'jacobian', 'steady_state'} or None
    """

    consumes: str
    is_filter: bool
    needs_noise: bool
    needs_gyroscope: bool
    linearisation: str | None


class EstimatorRun:
    """The state of one estimator over one run (returned by :meth:`Estimator.start`)."""

    def step(self, Y, prior, t):
        """Estimate a chunk of samples, in time order.

        Parameters
        ----------
        Y : ndarray, shape (m, E)
            Readings, m/s^2.
        prior : ndarray, shape (m, 3) or (1, 3)
            :meth:`errbudget.estimation.priors.RunPrior.directions` of the chunk, rad/s.
        t : ndarray, shape (m,)
            Sample times, s (named in errors).

        Returns
        -------
        omega_hat : ndarray, shape (m, 3)
            rad/s.
        alpha_hat : ndarray, shape (m, 3)
            rad/s^2.
        x_hat : ndarray, shape (m, 12) or None
            The least-squares ``[vec W; s]`` (estimators that consume W).
        """
        raise NotImplementedError


class Estimator:
    """An estimator of omega (see the module docstring).

    Attributes
    ----------
    name : str
    consumes : {'W', 'readings'}
    is_filter, needs_noise, needs_gyroscope : bool
    linearisation : {'jacobian', 'steady_state'} or None
    """

    name = ""
    consumes = "W"
    is_filter = False
    needs_noise = False
    needs_gyroscope = False
    linearisation = None
    #: ``linearisation = 'jacobian'``: why its linearisation is singular where a component of omega is zero
    #: (named in the budget's refusal), or None
    singular_hint = None

    @property
    def capabilities(self):
        """The declared capabilities, :class:`Capabilities`."""
        return Capabilities(*(getattr(self, k) for k in CAPABILITIES))

    def check(self, array, sigma=None):
        """Raise ValueError if this estimator cannot read ``array``.

        Parameters
        ----------
        array : errbudget.Array
        sigma : ndarray, shape (E,), optional
            White noise per element, m/s^2.
        """

    def start(self, array, prior, dt, sigma=None):
        """Begin a run.

        Parameters
        ----------
        array : errbudget.Array
            The nominal array.
        prior : errbudget.estimation.priors.RunPrior
        dt : float
            Sample interval, s.
        sigma : ndarray, shape (E,), optional
            White noise per element, m/s^2 (the weights of estimators that need them).

        Returns
        -------
        EstimatorRun
        """
        raise NotImplementedError

    def symbolic_form(self, S, M, u):
        """The SymPy form of omega_hat from M (``linearisation = 'jacobian'`` only).

        Parameters
        ----------
        S : module
            :mod:`errbudget.analysis.symbolic` (passed in: this layer does not import the analysis).
        M : sympy.Matrix, shape (3, 3)
            ``omega omega^T`` from W, 1/s^2.
        u : sympy.Matrix, shape (3, 1)
            The a-priori direction, rad/s.

        Returns
        -------
        selector : sympy.Expr or None
            With two branches: the first is taken where ``selector >= 0``.
        branches : tuple of sympy.Matrix, shape (3, 1)
            omega_hat, rad/s (one, or two with a selector).
        """
        raise NotImplementedError(f"estimator: {self.name!r} has no symbolic form")

    def steady_state(self, array, omega, sigma, dt):
        """A filter's steady state for a constant omega (``linearisation = 'steady_state'`` only).

        Parameters
        ----------
        array : errbudget.Array
        omega : ndarray, shape (3,)
            rad/s.
        sigma : ndarray, shape (E,)
            White noise per sample, m/s^2.
        dt : float
            s.

        Returns
        -------
        errbudget.estimation.fusion.SteadyState
        """
        raise NotImplementedError(f"estimator: {self.name!r} has no steady state")

    def __repr__(self):
        return f"<estimator {self.name!r} ({self.consumes})>"
