"""The run specification: what one run is, and the one table of its defaults.

A run is an array, a motion, the sensors' errors, a duration and a sample interval, an
estimator, a prior and a seed (:class:`RunSpec`). :data:`RUN_DEFAULTS` holds the
defaults of the last five, the paper's run (Shettell & Dumke, Sec. "Long-term
stability": T = 2000 s, dt = 0.25 s, the rotated-frame estimator, the self-contained
prior, seed 0). It is the one home of these numbers: the configuration's ``[run]`` keys
(:data:`errbudget.config.CONFIG_KEYS`) and the command line's options take their
defaults from it, and a test checks that the signatures of
:func:`errbudget.simulate`, :func:`errbudget.iter_simulate`,
:func:`errbudget.analysis.simulation.simulate_to_file` and
:func:`errbudget.experiments.assessment.assess` agree with it.

This module imports nothing of errbudget: it sits below every layer that uses it.
"""
from __future__ import annotations

from dataclasses import dataclass, fields

__all__ = ["RUN_DEFAULTS", "RUN_KEYS", "RunSpec"]

#: the defaults of a run's settings: duration (s), dt (s), estimator, prior, seed
RUN_DEFAULTS = {"duration": 2000.0, "dt": 0.25, "estimator": "rotated", "prior": "self", "seed": 0}
#: the settings of a run beside its array, motion and errors, in the order of :func:`errbudget.simulate`
RUN_KEYS = tuple(RUN_DEFAULTS)


@dataclass(frozen=True)
class RunSpec:
    """One run: the arguments of :func:`errbudget.simulate` as a value.

    The fields are not checked here: :func:`errbudget.simulate` (and every public
    function given them) checks them, naming the parameter.

    Attributes
    ----------
    array : errbudget.Array
        The nominal array (positions in m).
    motion : errbudget.motion.Motion
        The true motion (rad/s, rad/s^2).
    errors : errbudget.SensorErrors or None
        The sensors' error sources (None: noiseless).
    duration : float
        The run's length, s (default :data:`RUN_DEFAULTS`).
    dt : float
        The sample interval, s.
    estimator : str or estimator
        The estimator's name (``'rotated'``) or object.
    prior : str or GyroPrior or Gyroscope
        ``'true'``, ``'self'``, or a gyroscope prior.
    seed : int or sequence of int or numpy.random.SeedSequence
        The run's seed.
    """

    array: object
    motion: object
    errors: object = None
    duration: float = RUN_DEFAULTS["duration"]
    dt: float = RUN_DEFAULTS["dt"]
    estimator: object = RUN_DEFAULTS["estimator"]
    prior: object = RUN_DEFAULTS["prior"]
    seed: object = RUN_DEFAULTS["seed"]

    def settings(self):
        """The run's settings beside its models (:data:`RUN_KEYS`).

        Returns
        -------
        dict
            ``duration``, ``dt`` (s), ``estimator``, ``prior``, ``seed``.
        """
        return {k: getattr(self, k) for k in RUN_KEYS}

    def kwargs(self):
        """Keyword arguments of :func:`errbudget.simulate` (every field).

        Returns
        -------
        dict
        """
        return {f.name: getattr(self, f.name) for f in fields(self)}
