"""The package's exceptions and warnings, in one module (the lowest layer: it imports nothing of errbudget).

A bad input raises :class:`InputError` (a :class:`ValueError`), or :class:`InputTypeError` (a
:class:`TypeError`) for a value of the wrong type. Both carry the parameter's name and unit as
attributes, and read ``"parameter: message"``. A caller that passes a value under another name
(a configuration key, a command-line option) re-labels the error with :meth:`InputError.relabel`,
keeping its message and unit, instead of rewriting its text.

A figure that is computed but not valid for its input comes with a warning of a subclass of
:class:`ValidityWarning`, emitted by :func:`errbudget._validate.warn_validity` at the user's line.
The other warnings are :class:`IllConditionedArrayWarning` (an array that amplifies noise) and
:class:`UnsecuredSchedulerWarning` (a Dask scheduler reached without TLS). Each class is also
importable from the module that emits it, as the same object.
"""
from __future__ import annotations

__all__ = ["AllanMismatchWarning", "FirstOrderWarning", "FringeWrapWarning", "IllConditionedArrayWarning", "ImplausibleInputWarning",
           "InputError", "InputTypeError", "LinearisationWarning", "RelaxationWarning", "ShortRunWarning",
           "SignFlipWarning", "UnsecuredSchedulerWarning", "ValidityWarning", "is_labelled", "kind_name", "prefixed",
           "relabel"]


class _Labelled:
    """What :class:`InputError` and :class:`InputTypeError` share: a parameter, a unit and a message."""

    def __init__(self, parameter, message, unit=None):
        self.parameter, self.message, self.unit = str(parameter), str(message), unit
        super().__init__(f"{self.parameter}: {self.message}")

    def relabel(self, parameter):
        """The same error (same class, message and unit) for the parameter named ``parameter``.

        Parameters
        ----------
        parameter : str
            The name under which the caller was given the value (``'config [sensors]'``).

        Returns
        -------
        InputError or InputTypeError
        """
        return type(self)(parameter, self.message, self.unit)

    def __reduce__(self):  # pickled across processes (the Dask workers) with its attributes
        return type(self), (self.parameter, self.message, self.unit)


class InputError(_Labelled, ValueError):
    """A bad input value: ``str(error)`` is ``"parameter: message"``.

    Parameters
    ----------
    parameter : str
        The parameter's name as the caller knows it (``'omega'``, ``'config [sensors] noise'``).
    message : str
        What was expected and what was found.
    unit : str or None
        The parameter's unit (``'rad/s'``), if it has one.

    Attributes
    ----------
    parameter, message, unit
        As given.
    """


class InputTypeError(_Labelled, TypeError):
    """An input of the wrong type: ``str(error)`` is ``"parameter: message"``.

    Parameters
    ----------
    parameter : str
        The parameter's name as the caller knows it.
    message : str
        What was expected and what was found.
    unit : str or None
        The parameter's unit, if it has one.

    Attributes
    ----------
    parameter, message, unit
        As given.
    """


def relabel(exc, names):
    """``exc`` re-labelled for the caller's name of its parameter, or None when ``names`` does not name it.

    Parameters
    ----------
    exc : BaseException
        An error caught; only an :class:`InputError` or :class:`InputTypeError` is re-labelled.
    names : dict of str to str
        The callee's parameter name -> the caller's (``{'motion': 'config [motion]'}``).

    Returns
    -------
    InputError or InputTypeError or None
    """
    if isinstance(exc, _Labelled) and exc.parameter in names:
        return exc.relabel(names[exc.parameter])
    return None


def is_labelled(exc, prefix=""):
    """Whether ``exc`` is an :class:`InputError` or :class:`InputTypeError` whose parameter starts with ``prefix``.

    Parameters
    ----------
    exc : BaseException
    prefix : str
        ``'config '``: the error already names a configuration key.

    Returns
    -------
    bool
    """
    return isinstance(exc, _Labelled) and exc.parameter.startswith(prefix)


def prefixed(exc, label):
    """An error of the kind of ``exc`` that reads ``"label: <exc>"``: the error of a value inside ``label``.

    Parameters
    ----------
    exc : ValueError or TypeError
        The error caught.
    label : str
        What holds the value (``'sweep point 3 (dt = 0.1)'``), the parameter of the new error.

    Returns
    -------
    InputError or InputTypeError or ValueError or TypeError
        An :class:`InputError` (:class:`InputTypeError`) for ``label`` with the whole text of ``exc`` as its
        message when ``exc`` is one (its unit kept), else ``type(exc)`` of the text.
    """
    if isinstance(exc, _Labelled):
        return type(exc)(label, str(exc), exc.unit)
    return type(exc)(f"{label}: {exc}")


def kind_name(exc):
    """The name of the kind of ``exc`` that a message or a record shows.

    ``'ValueError'`` for an :class:`InputError`, ``'TypeError'`` for an :class:`InputTypeError`,
    else its class's name.

    Parameters
    ----------
    exc : BaseException

    Returns
    -------
    str
    """
    if isinstance(exc, InputTypeError):
        return "TypeError"
    if isinstance(exc, InputError):
        return "ValueError"
    return type(exc).__name__


# ------------------------------------------------------------------------ warnings
class ValidityWarning(UserWarning):
    """A figure errbudget prints or returns that is not valid for the given input.

    The base of every validity warning: the number is still computed (and returned),
    but the model behind it does not hold there. The message gives the reason and
    the figures on one line. ``warnings.simplefilter('error', ValidityWarning)`` makes
    every one of them an error; ``warnings.catch_warnings(record=True)`` collects them
    (as the reports do).
    """


class LinearisationWarning(ValidityWarning):
    """The error of omega_hat is not small against ``|omega|``: first order does not hold.

    Emitted when the rms error of omega_hat exceeds :data:`errbudget._validate.DOUBTFUL` (10 %) of
    ``|omega|``: by :func:`errbudget.budget` (the linearised rms error), by
    :func:`errbudget.simulate` (the rms error of the run's samples) and, as
    :class:`FirstOrderWarning`, by the analytic Allan budget.
    """


class SignFlipWarning(ValidityWarning):
    """A run whose omega_hat has the wrong sign (``dot(omega_hat, omega) < 0``) on too many samples.

    The prior has lost the sign of omega, so those samples are off by about
    ``2 |omega|`` and the run's figures measure the lost sign rather than the array
    (emitted by :func:`errbudget.simulate` above
    :data:`errbudget.analysis.simulation.SIGN_FLIP_LIMIT`).
    """


class ImplausibleInputWarning(ValidityWarning):
    """An input far outside the range of real sensors: most likely a unit slip.

    The value is kept (it may be meant: a stress test), but the message says how far it
    is beyond the plausible bound of its kind and what the number would be in the usual
    unit (emitted when :class:`errbudget.SensorErrors` is built; the bounds are
    :data:`errbudget.model.sources.PLAUSIBLE`).
    """


class ShortRunWarning(ValidityWarning):
    """A reported figure rests on too few samples or averaging times to mean what it says.

    For example the drift fitted to the Allan deviation's ramp region when that region
    holds only a point or two (:func:`errbudget.experiments.paper.fig3a`).
    """


class FringeWrapWarning(ValidityWarning):
    """A run whose atom heads read outside their fringe: readings wrapped by whole fringes.

    A pure atom interferometer knows its phase modulo 2 pi, so a reading more than
    ``a_max = pi / (k_eff S)`` from its set point is off by a whole number of fringes
    (``2 a_max`` each), silently; a hybrid head wraps when its classical accelerometer errs
    by more than ``a_max`` over a cycle. Emitted by :func:`errbudget.simulate` with the count
    (and how many were left after unwrapping, :class:`errbudget.model.atom.AtomHead`).
    """


class FirstOrderWarning(LinearisationWarning):
    """An analytic Allan budget where one sample of omega_hat errs by more than
    :data:`errbudget._validate.DOUBTFUL` of ``|omega|``
    (:meth:`errbudget.analysis.allan_budget.AllanBudget.sample_rms`): first order is doubtful (emitted by
    :func:`errbudget.analysis.allan_budget.allan_budget`, also in its assumptions). A
    :class:`LinearisationWarning` (hence a :class:`ValidityWarning`)."""


class AllanMismatchWarning(ValidityWarning):
    """A simulated run's Allan deviation outside the analytic budget's intervals at more points than chance
    allows (:func:`errbudget.analysis.allan_budget.compare_with_run`): the budget leaves out what the run has
    (a second-order term, a static error turning with a quantity the budget holds fixed, a process it does not
    model)."""


class RelaxationWarning(ValidityWarning):
    """The convex relaxation of :func:`~errbudget.analysis.design.optimize` is not certified to
    :data:`errbudget.analysis.relaxation.RELAXATION_GAP`.

    The solver's weights are checked independently
    (:func:`errbudget.analysis.relaxation.certify_relaxation`): the criterion at the weights made
    feasible is an upper bound on the relaxation's optimum, and its linearisation (convexity) gives a
    lower bound. When the two differ by more than the gap, or the solver's value lies outside them,
    ``Design.relaxed`` is a lower bound on the criterion only to that accuracy. The rounded and refined
    designs are evaluated exactly, whatever the outcome.

    The status ``'optimal_inaccurate'`` alone is no reason to warn: CLARABEL ends with
    it on most of these problems (their optimal face is degenerate: every weighting
    with the same information is optimal) while the certificate bounds the value well
    within the gap (how and how closely: :doc:`/theory/notes`).
    """


class IllConditionedArrayWarning(RuntimeWarning):
    """An array whose scaled design has a condition number above
    :data:`errbudget.model.geometry.COND_WARN`: it amplifies the readings' noise that many times more
    than a well-conditioned layout."""


class UnsecuredSchedulerWarning(UserWarning):
    """A scheduler given by address is reached without encryption or authentication (``tcp://``, no TLS)."""
