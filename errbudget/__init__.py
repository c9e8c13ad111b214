"""errbudget: error budgets for accelerometer arrays used as gyroscopes.

An array of accelerometers on a rigid body measures the gradient of the specific
force, from which angular velocity follows (Shettell & Dumke, "Emulating an Atomic
Gyroscope with Multiple Accelerometers"). errbudget simulates such arrays, estimates
omega exactly as the paper does, propagates every error source to the angular
velocity (linearised and by Monte Carlo), and designs geometries.

Conventions (stated here once; every module follows them)
---------------------------------------------------------
Units
    SI inside: m, s, rad, m/s^2, rad/s, rad/s^2. Drift rates are per second inside;
    ``DAY = 86400.0`` converts the per-day figures of datasheets at the edges
    (``BiasDrift.per_day``). At the edges (the Python API's sizes and every
    configuration value) a string with a unit is accepted and converted with pint
    (``'25 ug/sqrt(Hz)'``, ``'0.15 mg'``, ``'5.9e-7 m/s^2/day'``, ``'10 urad'``;
    ``g`` is standard gravity, 9.80665 m/s^2, as on accelerometer datasheets); a plain
    number keeps meaning SI (:mod:`errbudget.units`).
White noise
    A noise density N follows IEEE Std 952: ``sigma_Allan(tau) = N / sqrt(tau)``, so
    the per-sample sigma at interval dt is ``N / sqrt(dt)``. A one-sided amplitude
    spectral density is read by name (``noise_convention='asd_one_sided'``:
    ``N = ASD / sqrt(2)``). The gyroscope's figures follow the same standard (angle
    random walk N, bias instability B with plateau ``0.664 B``, rate random walk K,
    rate ramp R, quantisation Q).
Frame
    Everything is in the body frame of the rigid array. ``omega`` is the angular
    velocity of the body with respect to inertial space, ``alpha = d omega/dt``.
Kinematics
    The specific force at body position r is ``a(r) = s + W r`` with

        W = [alpha]x + [omega]x^2,   [omega]x^2 = omega omega^T - |omega|^2 I,

    ``[v]x u = v x u``. The paper writes ``W = dOmega/dt + Omega^2`` with
    ``Omega = -[omega]x``: the same symmetric part, the antisymmetric part of opposite
    sign (``kinematics.W_paper``).
Shapes
    Time-major: one sample ``(3,)``, a series ``(n, 3)``, matrices ``(n, 3, 3)``,
    positions ``(E, 3)`` for E elements or ``(S, 3)`` for S sensor heads.
Sensor pipeline
    A reading goes through five stages, each a named object with a contract
    (:mod:`errbudget.model.readings`, whose docstring says what each may and may not
    do): (1) the specific force at each element (kinematics and the static errors of
    the geometry and gains), (2) the sensor's transfer (instantaneous; a window average
    next), (3) the sampling schedule (every head at ``n dt``; per-head offsets next),
    (4) the error processes (noise and drifts, each from its own stream), (5) the output
    mapping (wrap, range, quantisation; the identity today). A new static error is a
    ``static`` source record (stage 1), a new noise a ``process`` record (stage 4); a
    new kind of head replaces stage 2, 3 or 5.
Randomness
    Every stochastic function takes ``seed`` or ``rng``; runs draw from
    ``numpy.random.SeedSequence(seed).spawn(...)`` streams, one per use with a fixed
    index. Same seed, same numbers, whatever the chunk size.
Errors
    Bad input raises ValueError (TypeError for a wrong type) naming the parameter
    (``errbudget.errors.InputError``, which carries the parameter's name and unit);
    finite valid input never gives NaN or inf (a singular linearisation, a lost sign,
    an ill-conditioned array are refused or warned: ``IllConditionedArrayWarning``,
    ``SignFlipWarning``).
Limits
    Work is estimated before it starts and refused above a stated limit, the message
    giving what it would need (``name: <what> needs <size> (limit <limit>;
    ERRBUDGET_X sets it)``): the memory of a result kept or loaded (8 GiB;
    ``$ERRBUDGET_MEMORY_LIMIT``), the disk of a file written (the free space less a
    margin; ``$ERRBUDGET_DISK_LIMIT``), the samples of a streamed run, a sweep or a
    report's comparison (1e11, about 4 h; ``$ERRBUDGET_WORK_LIMIT``). A file read (a
    configuration, a sweep and its base) must be a regular file of at most 64 MiB;
    a damaged result file is refused naming it (:mod:`errbudget._validate`).
Files
    Every file is written to a temporary file in its directory and renamed over the
    target (an interrupt leaves the previous file whole); an existing file is refused
    unless ``overwrite=True`` (``--force``).

Map (layers; each imports only from the layers above it in this list)
-----------------------------------------------------------------------
====================  ================================================================
``model``             what the sensors read: ``kinematics`` (W), ``geometry`` (``Array``),
                      ``motion``, ``noise`` (the noise processes, their Allan variances),
                      ``sources`` (one record per error source, ``SensorErrors``),
                      ``readings`` (the reading model, written once), ``gyro`` (a classical gyroscope),
                      ``paper`` (the seed paper's numbers)
``estimation``        from readings or W to omega: ``base`` (the estimator interface, what
                      each record declares), ``registry`` (every estimator by name;
                      ``protocol`` re-exports both), ``w_estimators`` (naive, rotated, null
                      space), ``ml`` (maximum likelihood), ``priors``, ``fusion``, ``filters``
                      and ``hybrid`` (the filters)
``analysis``          ``simulation`` (the chunked Monte-Carlo loop), ``ensemble``,
                      ``sensitivity`` (every first-order sensitivity), ``symbolic``
                      (SymPy), ``compiled`` (CasADi), ``linear_budget``, ``allan``,
                      ``allan_budget`` (the analytic Allan budget and the gyroscope's
                      datasheet), ``stability``, ``design`` (Cramer-Rao bound, cvxpy placement),
                      ``frames`` (the free rotation of the rotated frame)
``config``            TOML run configurations parsed into values (a parser, below the
                      experiments)
``experiments``       the seed paper's experiments by name (``paper``, ``resolution``,
                      ``scaling``), ``assessment`` (the report's numbers), ``estimators`` and
                      ``low_rate`` (estimators compared on simulated runs), ``plan`` (studies as calls)
``report``            every table and figure, rendered from results, with provenance
``workflows``         a configuration's assessment and report; ``sweeps`` (Dask); ``cli``
                      (the ``errbudget`` command)
====================  ================================================================

``import errbudget as eb`` loads none of these until a name is used (PEP 562):
``eb.simulate``, ``eb.budget``, ``eb.Array``, ... and the modules ``eb.allan``,
``eb.design``, ``eb.paper``, ``eb.resolution``, ``eb.stability``, ``eb.symbolic``, ...
"""
import types
from importlib import import_module

from . import report as _report_package  # light: the package's __init__ imports nothing
from ._version import __version__


class _ReportPackage(types.ModuleType):
    """``errbudget.report``: the package of tables and figures, and callable as the report's entry point.

    ``eb.report(config=None, out='errbudget-report', mc=False, force=False, **kwargs)``
    writes the error-budget report of a configuration (a TOML path, a
    :class:`errbudget.config.RunConfig` or None for the paper's run):
    :func:`errbudget.workflows.report`.
    """

    def __call__(self, config=None, out="errbudget-report", mc=False, force=False, **kwargs):
        from .workflows import report

        return report(config, out, mc=mc, force=force, **kwargs)


_report_package.__class__ = _ReportPackage  # submodule imports keep the attribute this same object

#: public name -> module that defines it
_NAMES = {
    "Array": "errbudget.model.geometry",
    "AtomHead": "errbudget.model.atom",
    "IllConditionedArrayWarning": "errbudget.errors",
    "SignFlipWarning": "errbudget.errors",
    "ValidityWarning": "errbudget.errors",
    "LinearisationWarning": "errbudget.errors",
    "ImplausibleInputWarning": "errbudget.errors",
    "ShortRunWarning": "errbudget.errors",
    "FringeWrapWarning": "errbudget.errors",
    "W_matrix": "errbudget.model.kinematics",
    "W_paper": "errbudget.model.kinematics",
    "omega_squared": "errbudget.model.kinematics",
    "skew": "errbudget.model.kinematics",
    "vee": "errbudget.model.kinematics",
    "ConstantRotation": "errbudget.model.motion",
    "RandomRotation": "errbudget.model.motion",
    "SampledTrajectory": "errbudget.model.motion",
    "load_trajectory": "errbudget.model.motion",
    "paper_trajectory": "errbudget.model.motion",
    "DAY": "errbudget.model.sources",
    "BiasDrift": "errbudget.model.sources",
    "BiasInstability": "errbudget.model.sources",
    "GaussMarkov": "errbudget.model.sources",
    "Quantisation": "errbudget.model.sources",
    "RandomWalk": "errbudget.model.sources",
    "SensorErrors": "errbudget.model.sources",
    "SOURCES": "errbudget.model.sources",
    "noise_from_resolution": "errbudget.model.sources",
    "GyroPrior": "errbudget.estimation.priors",
    "Gyroscope": "errbudget.model.gyro",
    "ESTIMATORS": "errbudget.estimation.registry",
    "estimate": "errbudget.estimation.w_estimators",
    "estimate_ml": "errbudget.estimation.ml",
    "SimulationResult": "errbudget.analysis.simulation",
    "iter_simulate": "errbudget.analysis.simulation",
    "simulate": "errbudget.analysis.simulation",
    "Ensemble": "errbudget.analysis.ensemble",
    "ensemble": "errbudget.analysis.ensemble",
    "Budget": "errbudget.analysis.linear_budget",
    "budget": "errbudget.analysis.linear_budget",
    "covariances_many": "errbudget.analysis.linear_budget",
    "AllanBudget": "errbudget.analysis.allan_budget",
    "GyroDatasheet": "errbudget.analysis.allan_budget",
    "allan_budget": "errbudget.analysis.allan_budget",
    "trajectory_allan": "errbudget.analysis.allan_budget",
    "AllanDeviation": "errbudget.analysis.allan",
    "StreamingAllan": "errbudget.analysis.allan",
    "oadev": "errbudget.analysis.allan",
    "StabilityRun": "errbudget.analysis.stability",
    "stability_run": "errbudget.analysis.stability",
    "crb": "errbudget.analysis.design",
    "optimal_frame": "errbudget.analysis.frames",
    "WEstimator": "errbudget.estimation.w_estimators",
    "Fig3aResult": "errbudget.experiments.paper",
    "Fig3bResult": "errbudget.experiments.paper",
    "DirectionsResult": "errbudget.experiments.paper",
    "Fig4Result": "errbudget.experiments.resolution",
    "Fig4Study": "errbudget.experiments.resolution",
    "budget_text": "errbudget.report.tables",
    "budget_markdown": "errbudget.report.tables",
    "load_config": "errbudget.config",
    "sweep": "errbudget.sweeps",
    "load_sweep": "errbudget.sweeps",
    "load": "errbudget.results",
    "datasheet_text": "errbudget.report.datasheet",
    "to_si": "errbudget.units",
    "from_si": "errbudget.units",
}
#: module names reachable as attributes (``eb.design``, ...)
_MODULES = {
    "model": "errbudget.model",
    "estimation": "errbudget.estimation",
    "analysis": "errbudget.analysis",
    "experiments": "errbudget.experiments",
    "report": "errbudget.report",
    "config": "errbudget.config",
    "tables": "errbudget.report.tables",
    "kinematics": "errbudget.model.kinematics",
    "geometry": "errbudget.model.geometry",
    "motion": "errbudget.model.motion",
    "sources": "errbudget.model.sources",
    "readings": "errbudget.model.readings",
    "estimators": "errbudget.estimation.w_estimators",
    "priors": "errbudget.estimation.priors",
    "simulation": "errbudget.analysis.simulation",
    "sensitivity": "errbudget.analysis.sensitivity",
    "symbolic": "errbudget.analysis.symbolic",
    "compiled": "errbudget.analysis.compiled",
    "linear_budget": "errbudget.analysis.linear_budget",
    "allan": "errbudget.analysis.allan",
    "noise": "errbudget.model.noise",
    "units": "errbudget.units",
    "stability": "errbudget.analysis.stability",
    "design": "errbudget.analysis.design",
    "frames": "errbudget.analysis.frames",
    "paper": "errbudget.experiments.paper",
    "resolution": "errbudget.experiments.resolution",
    "scaling": "errbudget.experiments.scaling",
    "sweeps": "errbudget.sweeps",
}

__all__ = ["__version__"] + sorted(_NAMES) + sorted(_MODULES)


def __getattr__(name):
    if name in _NAMES:
        value = getattr(import_module(_NAMES[name]), name)
    elif name in _MODULES:
        value = import_module(_MODULES[name])
    else:
        raise AttributeError(f"module 'errbudget' has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
