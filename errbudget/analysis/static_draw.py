"""The static draw of a run: its random streams and the errors fixed for the whole run.

``SeedSequence(seed).spawn(N_STREAMS)`` (:func:`run_streams`) gives every run the same
streams for the same seed: :data:`STATIC_STREAM` for the static errors (directions,
axes, scale factors; each source its own child), :data:`PRIOR_STREAM` for the external
gyroscope's prior, one per process
(:attr:`errbudget.model.sources.Source.process_stream`). :func:`static_errors` is the
draw a run of :func:`errbudget.simulate` makes with a seed; :func:`check_models` and
:func:`realize_static` are its two steps, for the analyses that draw as a run does
(:func:`errbudget.analysis.allan_trajectory.trajectory_allan`).
"""
from __future__ import annotations

import numpy as np

from ..errors import InputError, InputTypeError
from .._validate import as_seed
from ..estimation.registry import get_estimator
from ..model.geometry import check_array
from ..model.motion import Motion
from ..model.sources import SensorErrors
from .sensitivity import worst_axis_for

__all__ = ["N_STREAMS", "PRIOR_STREAM", "STATIC_STREAM", "check_models", "realize_static", "run_streams",
           "static_errors"]

N_STREAMS = 16  #: streams of a run: ``SeedSequence(seed).spawn(N_STREAMS)``; indices fixed per use
STATIC_STREAM = 0  #: the stream of the static errors
PRIOR_STREAM = 3  #: the stream of the external gyroscope's prior


def check_models(array, motion, errors):
    """The type checks of a run's array, motion and errors.

    Parameters
    ----------
    array : errbudget.Array
    motion : errbudget.model.motion.Motion
    errors : SensorErrors or None
        None: no errors.

    Returns
    -------
    SensorErrors
        ``errors`` (an empty one for None).

    Raises
    ------
    TypeError
        Naming ``array``, ``motion`` or ``errors``.
    """
    check_array(array)
    if not isinstance(motion, Motion):
        raise InputTypeError("motion", "expected an errbudget motion (ConstantRotation, ...), got "
                             f"{type(motion).__name__}")
    errors = SensorErrors() if errors is None else errors
    if not isinstance(errors, SensorErrors):
        raise InputTypeError("errors", f"expected SensorErrors, got {type(errors).__name__}")
    return errors


def run_streams(seed):
    """The run's streams: ``SeedSequence(seed).spawn(N_STREAMS)`` (0 static errors, 3 the gyro prior,
    each process its own: :attr:`errbudget.model.sources.Source.process_stream`).

    Parameters
    ----------
    seed : int or sequence of int or numpy.random.SeedSequence
        :func:`errbudget._validate.as_seed` (a SeedSequence is not changed).

    Returns
    -------
    list of numpy.random.SeedSequence
        ``N_STREAMS`` of them.
    """
    return as_seed(seed).spawn(N_STREAMS)


def realize_static(array, motion, errors, streams, estimator):
    """The static draw of a run from its streams (see :func:`static_errors`).

    A filter's error is not a function of one sample's readings: a drift on its 'worst' axis
    takes the worst axis of the paper's estimator (``'rotated'``). The inputs are trusted
    (:func:`check_models` and the estimator's checks come first).

    Parameters
    ----------
    array : errbudget.Array
    motion : errbudget.model.motion.Motion
    errors : SensorErrors
    streams : list of numpy.random.SeedSequence
        The run's ``N_STREAMS`` streams (:data:`STATIC_STREAM` is drawn).
    estimator : str or errbudget.estimation.base.Estimator

    Returns
    -------
    errbudget.model.sources.RealizedErrors

    Raises
    ------
    ValueError
        Naming ``motion`` (no worst axis at t = 0) or ``errors`` (a size or directions
        that do not fit the array).
    """
    if get_estimator(estimator).is_filter:
        estimator = "rotated"
    try:
        worst = worst_axis_for(errors, array, motion.sample(np.zeros(1))[0][0], estimator)
    except InputError as exc:  # the omega it names is the motion's at t = 0
        if exc.parameter != "omega":
            raise
        raise InputError("motion", "at t = 0 s, " + exc.message, exc.unit) from None
    try:
        return errors.realize(array, np.random.default_rng(streams[STATIC_STREAM]), worst)
    except ValueError as exc:  # a size or directions that do not fit the array
        raise InputError("errors", str(exc)) from None


def static_errors(array, motion, errors, seed=0, estimator="rotated"):
    """The static errors a run with this seed draws (directions, axes; :meth:`SensorErrors.realize`).

    The first of the run's ``SeedSequence(seed).spawn(...)`` streams; a 'worst' drift
    without an axis takes :func:`errbudget.analysis.sensitivity.worst_bias_axis` at the
    motion's initial omega.

    Parameters
    ----------
    array : errbudget.Array
    motion : errbudget.model.motion.Motion
    errors : SensorErrors or None
        None: no errors.
    seed : int or sequence of int or numpy.random.SeedSequence
        As for :func:`simulate` (a SeedSequence is not changed).
    estimator : str or errbudget.estimation.base.Estimator

    Returns
    -------
    errbudget.model.sources.RealizedErrors

    Raises
    ------
    TypeError, ValueError
        Naming the parameter.
    """
    errors = check_models(array, motion, errors)
    est = get_estimator(estimator)
    return realize_static(array, motion, errors, run_streams(seed), est.name)
