"""errbudget: error budgets for accelerometer arrays used as gyroscopes.

An array of accelerometers on a rigid body measures the gradient of the specific
force, from which angular velocity follows (Shettell & Dumke, "Emulating an Atomic
Gyroscope with Multiple Accelerometers"). errbudget simulates such arrays, estimates
omega exactly as the paper does, and (in later modules) propagates every error source
to the angular velocity.

Conventions (stated here once; every module follows them)
---------------------------------------------------------
Units
    SI inside: m, s, rad, m/s^2, rad/s, rad/s^2. Drift rates are per second inside;
    ``DAY = 86400.0`` converts the per-day figures of datasheets at the edges
    (``BiasDrift.per_day``).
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
Randomness
    Every stochastic function takes ``seed`` or ``rng``; runs draw from
    ``numpy.random.SeedSequence(seed).spawn(...)`` streams. Same seed, same numbers,
    whatever the chunk size.
Errors
    Bad input raises ValueError (TypeError for a wrong type) naming the parameter.

Map
---
``kinematics``  W from omega and alpha, the paper's W
``geometry``    ``Array``: elements, standard layouts, least squares for W and s
``motion``      constant, random and sampled (the paper's) rotations
``sensors``     white noise, bias drift, position error, misalignment, specific force
``estimators``  naive, rotated-frame and null-space estimators; priors
``simulate``    the chunked Monte-Carlo time loop
``allan``       overlapping Allan deviation, whole or streamed, confidence intervals
``stability``   datasheet figures (ARW, bias instability, drift), streamed stability runs
``paper``       the seed paper's experiments by name (Fig. 3a, Fig. 3b, directions)
``symbolic``    SymPy results (derivations in ``derivations/``)
``compiled``    CasADi functions built from them: Jacobians of omega_hat
``budget``      the linearised error budget (typed rows, renderings)
``resolution``  the paper's Fig. 4 by Monte Carlo and linearised
``design``      Cramer-Rao bound, optimal sensor placement (cvxpy)
``config``      TOML run configurations
``cli``         the ``errbudget`` command
"""
from . import allan, design, paper, resolution, stability, symbolic
from .allan import AllanDeviation, StreamingAllan, oadev
from .estimators import GyroPrior, estimate
from .geometry import Array
from .kinematics import W_matrix, W_paper, omega_squared, skew, vee
from .motion import ConstantRotation, RandomRotation, SampledTrajectory, load_trajectory, paper_trajectory
from .sensors import DAY, BiasDrift, SensorErrors, noise_from_resolution
from .budget import Budget, budget
from .simulate import SimulationResult, ensemble, iter_simulate, simulate

__version__ = "0.1.0"

__all__ = [
    "AllanDeviation",
    "Array",
    "Budget",
    "BiasDrift",
    "ConstantRotation",
    "DAY",
    "GyroPrior",
    "RandomRotation",
    "SampledTrajectory",
    "SensorErrors",
    "SimulationResult",
    "StreamingAllan",
    "W_matrix",
    "W_paper",
    "budget",
    "ensemble",
    "estimate",
    "iter_simulate",
    "load_trajectory",
    "noise_from_resolution",
    "oadev",
    "omega_squared",
    "paper_trajectory",
    "simulate",
    "skew",
    "vee",
]
