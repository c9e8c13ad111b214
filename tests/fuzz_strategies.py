"""Property-based fuzzing of errbudget's public entry points: strategies, classifier, runner.

Used by ``tests/test_fuzz.py`` (a small, derandomized run in ``make test``) and by
``benchmarks/fuzz.py`` (the large run). Nothing here is collected as a test.

What it does
------------
Every entry point (:data:`ENTRIES`) has a hypothesis strategy that draws one call:
realistic inputs (arrays of 4-12 triads of size 1e-3..10 m, |omega| 1e-3..10 rad/s,
noise 1e-9..1e-2, runs of a few samples) mixed with hostile ones (NaN, inf, 0,
negative, 1e300, 1e-300, subnormals, wrong shapes, empty, strings, None, bools,
nested lists, numpy scalars, huge ints). Every argument is drawn as Python source
text and evaluated, so the reproducer of a call is runnable code (with
``import numpy as np, errbudget as eb, itertools, math, tempfile`` and
``TMP = tempfile.mkdtemp()``).

The entries added since the first hardening issue (:data:`NEW_ENTRIES`) cover static
errors (turn-on bias, their periodic terms under gravity) in the analytic Allan budget, its
queries and the datasheet; the unit noise processes and the gyroscope at extreme tau, dt
and n; the filters (``fused``, ``integrate``, ``hybrid``, their steady state and budget)
at |omega| from 1e-12 to 1e9 rad/s and P0 or ``turn_on_bias`` at the float range's edges;
units with odd unit strings; the report's numbers; result files written valid by the
call's ``setup`` and then damaged (truncated, overwritten, a zip that is no result, an
npy header claiming a huge shape, a directory, a FIFO); the report with hostile strings
(:data:`PAYLOADS`); the sweep's base and axis files.

Each call ends in exactly one outcome class (:data:`OK_CLASSES`, :data:`FAIL_CLASSES`):

- ``clean result``: it returns and every float in the result (arrays, dataclass
  fields, dicts, lists, errbudget objects, recursively) is finite;
- ``clean error``: a ValueError/TypeError whose message starts with the name of a
  parameter of the function (or of a keyword passed), ``option --x`` or
  ``config [section] key`` (the section and key checked against the document);
- ``documented warning``: a clean result or error accompanied by warnings of a
  category defined by errbudget, or UserWarning/RuntimeWarning raised from
  errbudget's code whose text is not numpy's;

and the failures:

- ``timeout or memory blow-up``: over the per-call time limit (SIGALRM, and a
  watchdog in the parent that kills a child stuck in compiled code), a
  MemoryError (the child runs under ``RLIMIT_AS``), or a peak-RSS growth above
  :data:`RSS_GROWTH_LIMIT`; ``ERRBUDGET_MEMORY_LIMIT`` is set to 256M for the run;
- ``other exception``: any other exception type, or a ValueError/TypeError that
  does not name a parameter (numpy's, numba's, scipy's messages), or a crash;
- ``NaN/inf from valid input``: a non-finite float in the result of a call whose
  inputs were all drawn from the realistic pools;
- ``NaN/inf from accepted hostile input``: the same after hostile but finite input
  was accepted (e.g. 1e300);
- ``non-finite input accepted``: NaN or inf somewhere in the input, and no error;
- ``stderr noise``: text written to file descriptor 1 or 2 during the call
  (LAPACK, numba, prints; tqdm bars excepted);
- ``undocumented warning``: any other warning (numpy's RuntimeWarning, numba's,
  DeprecationWarning, cvxpy's, ...);
- ``injection``: a hostile string put into a user-controlled field (a config's file
  name, ``--out``, a name in the config, the report's command or date) found *active*
  in an HTML or Markdown file written: its marker (``<img src=x onerror=alert(1)>``,
  ``<script>alert(3)</script>``, an attribute breaking out of its quotes, a Markdown
  link ``[click](javascript:alert(6))``) literally there, outside HTML comments (ended
  as browsers end them, at ``-->`` or ``--!>``) and, in Markdown, outside code spans
  (:func:`active_payloads`). Escaped text (``&lt;img``) is not active.

Calls run in a child process (``python tests/fuzz_strategies.py worker ...``) that
reports JSON lines; :func:`run_fuzz` restarts it past a call that hangs or crashes.
"""
from __future__ import annotations

import contextlib
import dataclasses
import functools
import gc
import io
import itertools
import json
import math
import numbers
import os
import re
import resource
import select
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
import traceback
import warnings
from collections import Counter, defaultdict
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, Phase, given, reject, seed as hyp_seed, settings
from hypothesis import strategies as st

__all__ = ["ENTRIES", "OK_CLASSES", "FAIL_CLASSES", "CLI_FAIL_CLASSES", "Call", "run_fuzz", "run_cli_fuzz",
           "cli_cases", "summarize", "format_table", "format_failures", "group_key"]

ROOT = Path(__file__).resolve().parents[1]
OK_CLASSES = ("clean result", "clean error", "documented warning")
FAIL_CLASSES = ("other exception", "NaN/inf from valid input", "NaN/inf from accepted hostile input",
                "non-finite input accepted", "timeout or memory blow-up", "stderr noise", "undocumented warning",
                "injection")
CLI_FAIL_CLASSES = ("bad exit code", "traceback", "not one Error: line", "nan printed", "file left behind",
                    "timeout", "stderr noise", "injection")
CALL_TIMEOUT = 20.0  #: s per call (SIGALRM in the child; the parent kills after this + WATCHDOG_SLACK)
WATCHDOG_SLACK = 25.0
RSS_GROWTH_LIMIT = 1536 << 20  #: bytes of peak-RSS growth in one call counted as a blow-up
ADDRESS_SPACE = 4 << 30  #: RLIMIT_AS of the child beyond its size after start-up
MEMORY_LIMIT_ENV = "256M"  #: ERRBUDGET_MEMORY_LIMIT during the fuzz
OMIT = object()  #: a parameter left out of the call
#: the large run also opens a FIFO (a hang) and /dev/zero (a read without end); the test does not
FULL = os.environ.get("ERRBUDGET_FUZZ_FULL") == "1"


# =============================================================== source text <-> values
def py_repr(x):
    """Python source that evaluates to ``x`` (floats, ints, strings, numpy scalars and arrays, containers)."""
    if x is None or isinstance(x, (bool, str, bytes)):
        return repr(x)
    if isinstance(x, np.bool_):
        return "np.True_" if x else "np.False_"
    if isinstance(x, np.integer):
        return f"np.{type(x).__name__}({int(x)})"
    if isinstance(x, np.floating):
        return f"np.{type(x).__name__}({py_repr(float(x))})"
    if isinstance(x, float):
        if math.isnan(x):
            return "float('nan')"
        if math.isinf(x):
            return "float('inf')" if x > 0 else "-float('inf')"
        return repr(x)
    if isinstance(x, (int, complex)):
        return repr(x)
    if isinstance(x, list):
        return "[" + ", ".join(py_repr(v) for v in x) + "]"
    if isinstance(x, tuple):
        return "(" + ", ".join(py_repr(v) for v in x) + ("," if len(x) == 1 else "") + ")"
    if isinstance(x, dict):
        return "{" + ", ".join(f"{py_repr(k)}: {py_repr(v)}" for k, v in x.items()) + "}"
    if isinstance(x, np.ndarray):
        if x.size == 0:
            return f"np.empty({x.shape!r}, dtype={x.dtype.name!r})"
        return f"np.array({py_repr(x.tolist())}, dtype={x.dtype.name!r})"
    return repr(x)


_NS = {}


def namespace():
    """The names reproducers use: np, eb, itertools, math, TMP (the fuzz's scratch directory)."""
    if not _NS:
        import errbudget as eb

        tmp = os.environ.get("ERRBUDGET_FUZZ_TMP")
        if not tmp:  # in-process use (the classifier's own tests): a scratch directory removed at exit
            import atexit

            tmp = scratch_dir()
            atexit.register(shutil.rmtree, tmp, True)
        _NS.update(np=np, eb=eb, itertools=itertools, math=math, TMP=tmp)
    return _NS


_MARKER = ".errbudget-fuzz-scratch"


def scratch_dir():
    """A new private scratch directory for the calls' files, marked as ours (only such a directory is ever
    emptied between calls)."""
    tmp = tempfile.mkdtemp(prefix="errbudget-fuzz-")
    Path(tmp, _MARKER).write_text("errbudget fuzz scratch directory: emptied between calls\n")
    return tmp


def ev(code):
    """Evaluate argument source text (at draw time)."""
    return eval(code, namespace())  # noqa: S307 - our own generated text


@dataclasses.dataclass
class Call:
    """One drawn call: ``target(*args, **kwargs)`` then ``steps`` on its result.

    ``args``/``kwargs`` hold source text; ``values`` their evaluated objects. ``files``
    maps names under TMP to bytes written before the call; ``setup`` holds Python
    statements run after them and before the call (not timed: e.g. a valid result file
    written, then damaged). ``wrap`` is a format string around the call's text (e.g.
    ``'list(itertools.islice({}, 3))'``). A step named ``'()'`` calls the previous
    step's result (``_r.stream(dt, rng)(0, 8)``). ``payloads`` are (payload, marker)
    pairs of hostile strings put into the call's user strings: the HTML and Markdown files
    the call returns must not contain a marker where it is active (class ``injection``).
    ``check_finite=False``: the result's floats are not checked (a damaged file that
    still reads gives whatever numbers it holds).
    """

    entry: str
    target: str
    args: list
    kwargs: dict
    valid: bool
    steps: list = dataclasses.field(default_factory=list)  # (method, [codes], {name: code})
    files: dict = dataclasses.field(default_factory=dict)
    wrap: str = "{}"
    extra_names: tuple = ()
    setup: list = dataclasses.field(default_factory=list)
    payloads: tuple = ()
    check_finite: bool = True

    def call_text(self):
        parts = list(self.args) + [f"{k}={v}" for k, v in self.kwargs.items()]
        return self.wrap.format(f"{self.target}({', '.join(parts)})")

    def reproducer(self):
        lines = [f"open(TMP + {name!r}, 'wb').write({data!r})" for name, data in self.files.items()]
        lines += list(self.setup)
        if not self.steps:
            lines.append(self.call_text())
        else:
            lines.append(f"_r = {self.call_text()}")
            for meth, args, kwargs in self.steps:
                parts = list(args) + [f"{k}={v}" for k, v in kwargs.items()]
                if meth == "()":
                    lines[-1] += f"({', '.join(parts)})"
                else:
                    lines.append(f"_r.{meth}({', '.join(parts)})")
        return "; ".join(lines)


class Mode:
    """Per-call choice of which parameters get hostile values (none: a valid call)."""

    def __init__(self, draw, names, valid_weight=3):
        kind = draw(st.sampled_from(["valid"] * valid_weight + ["one"] * 3 + ["many"]))
        if kind == "valid" or not names:
            self.hostile = set()
        elif kind == "one" or len(names) < 2:
            self.hostile = {draw(st.sampled_from(names))}
        else:
            self.hostile = set(draw(st.lists(st.sampled_from(names), min_size=2, max_size=min(3, len(names)),
                                             unique=True)))
        self.draw = draw

    @property
    def valid(self):
        return not self.hostile

    def pick(self, name, valid, hostile):
        """Source text (or OMIT) for parameter ``name``."""
        return self.draw(hostile if name in self.hostile else valid)


def make_call(entry, target, args=(), kwargs=None, valid=True, steps=(), files=None, wrap="{}", extra_names=(),
              setup=(), payloads=(), check_finite=True):
    """A :class:`Call` (its texts are evaluated when it runs; an argument that fails to build is 'skipped')."""
    kwargs = {k: v for k, v in (kwargs or {}).items() if v is not OMIT}
    steps = [(meth, list(a), {k: v for k, v in kw.items() if v is not OMIT}) for meth, a, kw in steps]
    return Call(entry, target, list(args), kwargs, valid, steps, dict(files or {}), wrap, tuple(extra_names),
                list(setup), tuple(payloads), check_finite)


# ======================================================================= value pools
def f6(x):
    return float(f"{x:.6g}")


def logu(lo, hi):
    """Log-uniform floats in [lo, hi], 6 significant digits."""
    return st.floats(math.log10(lo), math.log10(hi)).map(lambda e: f6(10.0 ** e))


def code_of(strategy):
    return strategy.map(py_repr)


def one_of_codes(*items):
    """sampled_from over source texts; items may be strategies of text."""
    texts = [i for i in items if isinstance(i, str) or i is OMIT]
    strats = [i for i in items if not (isinstance(i, str) or i is OMIT)]
    parts = ([st.sampled_from(texts)] if texts else []) + strats
    return st.one_of(*parts)


HOSTILE_SCALAR_TEXT = [
    "float('nan')", "float('inf')", "-float('inf')", "0", "0.0", "-0.0", "-1.0", "-1", "1e300", "-1e300", "1e-300",
    "5e-324", "2e-310", "1e308", "10**30", "10**400", "-(10**20)", "2**63", "'abc'", "''", "'1.0'", "None", "True",
    "False", "[1.0]", "[]", "[[1.0]]", "()", "{}", "np.float64('nan')", "np.float32(1e-3)", "np.int64(-3)",
    "np.array(2.0)", "np.array([2.0])", "1j", "b'x'", "np.uint8(255)", "np.float16(65504)", "[float('nan')]",
    "np.array(float('inf'))", "np.True_", "np.float64(1e-320)",
]
HOSTILE_VECTOR_TEXT = [
    "[]", "[1.0, 2.0]", "[1.0, 2.0, 3.0, 4.0]", "[[1.0, 2.0, 3.0]]", "np.zeros((0, 3))", "np.full(3, np.nan)",
    "[float('nan'), 0.0, 0.0]", "[float('inf'), 0.0, 0.0]", "[1e300, 1e300, 1e300]", "[1e-300, 0.0, 0.0]",
    "[5e-324, 5e-324, 5e-324]", "['a', 'b', 'c']", "[None, None, None]", "np.zeros(3)", "'xyz'", "3.0",
    "[[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]", "[1.3e154, 0.0, 0.0]", "[1e154, 1e154, 1e154]", "[True, False, True]",
    "np.array([1, 0, 0], dtype=np.int8)", "np.ones((3, 1))", "[[1.0], [2.0], [3.0]]",
    "np.array([1.0, 2.0, 3.0], dtype=object)", "[1.0, [2.0], 3.0]", "{'x': 1}", "None",
    "np.float32([1e-3, 2e-3, 0.0])", "[1e-200, 1e-200, 1e-200]", "[1.0, 1e-17, 0.0]", "[10**400, 0, 0]",
    "[1e-320, 0.0, 0.0]", "np.ones((2, 2, 3))",
]
H_SCALAR = st.sampled_from(HOSTILE_SCALAR_TEXT)
H_VECTOR = st.sampled_from(HOSTILE_VECTOR_TEXT + HOSTILE_SCALAR_TEXT[:12])
H_ANY = st.sampled_from(HOSTILE_SCALAR_TEXT + HOSTILE_VECTOR_TEXT)
H_INT = st.sampled_from(["0", "-1", "1.5", "'3'", "None", "True", "10**12", "10**30", "float('nan')", "2**63",
                         "np.int64(-5)", "[4]", "np.float64(4.0)", "1e8", "-(2**63)", "3.0000001"])
H_STRING = st.sampled_from(["''", "'ROTATED'", "'rotated '", "None", "3", "['rotated']", "('rotated',)", "b'rotated'",
                            "'\\u03c9'", "'x' * 300", "'\\x00'", "{'rotated': 1}", "np.str_('x')", "True"])
H_BOOL = st.sampled_from(["'false'", "'true'", "0", "1", "None", "[]", "'no'", "2", "float('nan')", "np.array([True])"])
H_SEED = st.sampled_from(["-1", "'x'", "1.5", "None", "True", "[-1, 2]", "[]", "float('nan')", "2**200", "[1.5]",
                          "np.random.default_rng(0)", "{}", "-(2**70)", "np.int64(-1)", "'0'"])


@st.composite
def omega_code(draw, lo=1e-3, hi=10.0):
    """A realistic omega, rad/s: magnitude log-uniform in [lo, hi], various directions."""
    mag = draw(logu(lo, hi))
    kind = draw(st.sampled_from(["random", "random", "random", "diag", "axis", "plane"]))
    if kind == "random":
        v = np.array([draw(st.floats(-1, 1)) for _ in range(3)])
        if np.linalg.norm(v) < 1e-3:
            v = np.array([1.0, 1.0, 1.0])
    elif kind == "diag":
        v = np.array([1.0, 1.0, 1.0]) * np.array([draw(st.sampled_from([1, -1])) for _ in range(3)])
    elif kind == "axis":
        v = np.zeros(3)
        v[draw(st.integers(0, 2))] = draw(st.sampled_from([1.0, -1.0]))
    else:
        v = np.array([1.0, 1.0, 0.0])[np.random.default_rng(draw(st.integers(0, 5))).permutation(3)]
    v = v / np.linalg.norm(v) * mag
    return py_repr([f6(x) for x in v])


OMEGA = omega_code()
VEC3_SMALL = st.lists(st.floats(-10, 10).map(f6), min_size=3, max_size=3).map(py_repr)


@st.composite
def omega_stack_code(draw, n_max=8):
    n = draw(st.integers(1, n_max))
    rows = [ev(draw(OMEGA)) for _ in range(n)]
    return f"np.array({py_repr(rows)})"


@st.composite
def array_code(draw):
    """A realistic array: a standard layout or random triads, size 1e-3..10 m."""
    kind = draw(st.sampled_from(["paper", "paper", "tetrahedron", "octahedron", "cube", "nine", "triads", "random"]))
    size = draw(logu(1e-3, 10.0))
    if kind == "paper":
        return f"eb.Array.paper({size!r})"
    if kind in ("tetrahedron", "octahedron", "cube"):
        return f"eb.Array.{kind}({size!r})"
    if kind == "nine":
        return f"eb.Array.nine_single_axis({size!r})"
    s = draw(st.integers(0, 999))
    if kind == "triads":
        n = draw(st.integers(4, 12))
        return f"eb.Array.triads(np.random.default_rng({s}).uniform(-{size!r}, {size!r}, ({n}, 3)))"
    return f"eb.Array.random_triads(np.random.default_rng({s}), 4, 12, {size!r})"


ARRAY = array_code()
H_ARRAY = st.one_of(
    st.sampled_from(["None", "'paper'", "[[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]", "np.eye(3)",
                     "eb.ConstantRotation([1.0, 0.0, 0.0])", "3", "eb.Array.paper(1e-15)", "eb.Array.paper(1e-300)",
                     "eb.Array.paper(1e300)", "eb.Array.paper(1e-13)", "eb.Array.nine_single_axis(1e-15)",
                     "eb.Array.cube(1e200)"]),
    logu(1e-12, 1e-2).map(lambda h: f"eb.Array.triads([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, {h!r}]])"),
)


@st.composite
def motion_code(draw, span_min=400.0):
    kind = draw(st.sampled_from(["constant", "constant", "paper_w", "random", "trajectory", "sampled"]))
    if kind == "constant":
        return f"eb.ConstantRotation({draw(OMEGA)})"
    if kind == "paper_w":
        return f"eb.ConstantRotation.paper({draw(logu(1e-3, 10.0))!r})"
    if kind == "random":
        return (f"eb.RandomRotation({draw(logu(1e-3, 10.0))!r}, timescale={draw(logu(1.0, 1e3))!r}, "
                f"n_modes={draw(st.integers(1, 16))}, seed={draw(st.integers(0, 99))})")
    if kind == "trajectory":
        return f"eb.paper_trajectory({draw(logu(1e-3, 10.0))!r}, duration={draw(logu(span_min, 1e4))!r})"
    m = draw(st.integers(2, 40))
    mag = draw(st.one_of(st.just(None), logu(1e-3, 10.0)))
    return (f"eb.SampledTrajectory(np.linspace(0.0, {draw(logu(span_min, 1e4))!r}, {m}), "
            f"np.random.default_rng({draw(st.integers(0, 99))}).normal(size=({m}, 3)), magnitude={mag!r})")


MOTION = motion_code()
H_MOTION = st.sampled_from([
    "None", "'constant'", "[1.0, 0.0, 0.0]", "eb.Array.paper(1.0)", "42", "eb.RandomRotation(1e-300)",
    "eb.RandomRotation(1e300)", "eb.RandomRotation(1.0, timescale=1e-300)", "eb.ConstantRotation([1.3e154, 0.0, 0.0])",
    "eb.ConstantRotation([1e-300, 0.0, 0.0])", "eb.ConstantRotation([1e200, 1e200, 1e200])",
    "eb.SampledTrajectory(np.arange(500.0), np.zeros((500, 3)), magnitude=1.0)",
    "eb.SampledTrajectory(np.arange(500.0), np.zeros((500, 3)))", "eb.RandomRotation(1.0, n_modes=1, timescale=1e9)",
    "eb.paper_trajectory(1e-300, duration=1e4)", "eb.ConstantRotation([1.0, 0.0, 0.0])",
    "eb.ConstantRotation([0.01, 0.0, 0.0])",
])


@st.composite
def bias_code(draw):
    kind = draw(st.sampled_from(["rate", "per_day", "paper"]))
    if kind == "paper":
        return "eb.BiasDrift.paper()"
    direction = draw(st.sampled_from(["'worst'", "'random'", "'same'"]))
    axis = draw(st.one_of(st.just("None"), OMEGA))
    walk = draw(st.one_of(st.just(0.0), logu(1e-12, 1e-6)))
    if kind == "per_day":
        return f"eb.BiasDrift.per_day({draw(logu(1e-9, 1e-5))!r}, walk={walk!r}, direction={direction}, axis={axis})"
    return f"eb.BiasDrift({draw(logu(1e-14, 1e-9))!r}, walk={walk!r}, direction={direction}, axis={axis})"


BIAS = bias_code()


@st.composite
def errors_code(draw):
    """Realistic SensorErrors (or None, or the paper's)."""
    kind = draw(st.sampled_from(["none", "paper", "custom", "custom", "custom"]))
    if kind == "none":
        return "None"
    if kind == "paper":
        return "eb.SensorErrors.paper()"
    kw = {}
    if draw(st.booleans()):
        kw["noise"] = repr(draw(logu(1e-9, 1e-2)))
    if draw(st.booleans()):
        kw["bias"] = draw(BIAS)
    for key in ("position_error", "misalignment", "scale_factor"):
        if draw(st.integers(0, 3)) == 0:
            kw[key] = repr(draw(logu(1e-9, 1e-3)))
    if draw(st.integers(0, 4)) == 0:
        kw["specific_force"] = draw(VEC3_SMALL)
    if draw(st.integers(0, 4)) == 0:
        kw["gravity"] = "[0.0, 0.0, -9.81]"
    return "eb.SensorErrors(" + ", ".join(f"{k}={v}" for k, v in kw.items()) + ")"


ERRORS = errors_code()
H_ERRORS = st.sampled_from(["'paper'", "{}", "{'noise': 1e-5}", "1e-5", "eb.BiasDrift(1e-9)", "eb.Array.paper(1.0)",
                            "eb.SensorErrors(noise=1e300)", "eb.SensorErrors(noise=1e-300)",
                            "eb.SensorErrors(noise=0.0)", "eb.SensorErrors(noise=5e-324)",
                            "eb.SensorErrors(bias=eb.BiasDrift(1e300))", "eb.SensorErrors(misalignment=3.2)",
                            "eb.SensorErrors(position_error=1e200)", "eb.SensorErrors(scale_factor=-1.0)",
                            "eb.SensorErrors(gravity=[0.0, 0.0, 1e200])", "[1e-5]", "True"])

ESTIMATOR = st.sampled_from(["'rotated'", "'naive'", "'nullspace'"])
ESTIMATOR_ML = st.sampled_from(["'rotated'", "'naive'", "'nullspace'", "'ml'"])
PRIOR = st.sampled_from(["'self'", "'self'", "'true'", "eb.GyroPrior(1e-3)", "eb.GyroPrior(0.0)", OMIT])
H_PRIOR = st.sampled_from(["'x'", "None", "3", "[1.0, 0.0, 0.0]", "'SELF'", "eb.GyroPrior(1e300)", "''", "['self']"])
SEED = st.one_of(st.integers(0, 2**32).map(repr), st.sampled_from(["np.random.SeedSequence(3)", "[1, 2]",
                                                                   "np.int64(7)", OMIT]))
BOOL = st.sampled_from(["True", "False", "np.True_", OMIT])
CHUNK = st.one_of(st.sampled_from(["1", "2", "3", "7", "64", "32768", OMIT]), st.integers(4, 5000).map(repr))
H_CHUNK = st.sampled_from(["0", "-1", "1.5", "'64'", "10**12", "None", "float('inf')", "True", "[64]", "2**63"])


@st.composite
def run_length(draw):
    """(duration, dt) texts of a short run: 1..300 samples, dt 1e-3..1 s."""
    dt = draw(logu(1e-3, 1.0))
    n = draw(st.integers(1, 300))
    return repr(f6(n * dt)), repr(dt)


H_DURATION = st.sampled_from(["1e12", "1e300", "float('inf')", "float('nan')", "0", "-1.0", "1e-300", "'10'", "None",
                              "[10.0]", "5e-324", "1e15", "10**400", "np.float64(1e10)", "1e-9", "True"])
H_DT = st.sampled_from(["1e-300", "5e-324", "0", "-0.25", "float('nan')", "float('inf')", "1e300", "[0.25]", "'0.25'",
                        "None", "np.array([0.25])", "1e-12", "1e9", "True", "()"])


def y_code(n, c, scale, s, one_d=False):
    shape = f"{n}" if one_d else f"({n}, {c})"
    return f"{scale!r} * np.random.default_rng({s}).normal(size={shape})"


@st.composite
def adev_code(draw):
    """An AllanDeviation from oadev of noise (sometimes a ramp, sometimes constant)."""
    n = draw(st.integers(16, 600))
    c = draw(st.sampled_from([1, 3]))
    kind = draw(st.sampled_from(["noise", "noise", "ramp", "zero"]))
    tau0 = draw(logu(1e-2, 10.0))
    if kind == "noise":
        y = y_code(n, c, draw(logu(1e-9, 1e-2)), draw(st.integers(0, 99)))
    elif kind == "ramp":
        y = (f"{y_code(n, c, draw(logu(1e-9, 1e-2)), draw(st.integers(0, 99)))} + "
             f"{draw(logu(1e-9, 1e-3))!r} * np.arange({n})[:, None]")
    else:
        y = f"np.zeros(({n}, {c}))"
    return f"eb.oadev({y}, {tau0!r})"


ADEV = adev_code()
H_ADEV = st.sampled_from(["None", "'adev'", "np.ones(5)", "{}", "eb.Array.paper(1.0)",
                          "eb.oadev(np.zeros((16, 3)), 1.0)", "eb.oadev(1e-300 * np.ones((64, 3)), 1.0)",
                          "eb.oadev(np.arange(64.0)[:, None] * np.ones((1, 3)), 1.0)"])
WHICH = st.sampled_from(["'total'", "0", "1", "2", "np.int64(1)", OMIT])
H_WHICH = st.sampled_from(["3", "-1", "-4", "None", "'x'", "1.5", "[0]", "True", "'Total'", "10**20"])


# =========================================================================== entries
ENTRIES = {}  #: name -> (strategy of Call, weight for the example budget)


def entry(name, weight=1.0):
    def deco(fn):
        ENTRIES[name] = (st.composite(fn)(), weight)
        return fn
    return deco


def _kinematic(name, target, argname, valid, hostile, extra=None):
    @entry(name, 0.6)
    def _s(draw):
        names = [argname] + ([extra[0]] if extra else [])
        m = Mode(draw, names)
        kw = {}
        if extra:
            kw[extra[0]] = m.pick(extra[0], extra[1], extra[2])
        return make_call(name, target, [m.pick(argname, valid, hostile)], kw, m.valid)


_kinematic("skew", "eb.skew", "v", st.one_of(OMEGA, omega_stack_code()), H_VECTOR)
_kinematic("vee", "eb.vee", "A", omega_stack_code().map(lambda c: f"eb.skew({c})"),
           st.sampled_from(HOSTILE_VECTOR_TEXT + ["np.ones((3, 3))", "np.full((3, 3), np.nan)", "np.eye(4)",
                                                  "np.zeros((0, 3, 3))"]))
_kinematic("omega_squared", "eb.omega_squared", "omega", st.one_of(OMEGA, omega_stack_code()), H_VECTOR)
_kinematic("W_matrix", "eb.W_matrix", "omega", st.one_of(OMEGA, omega_stack_code()), H_VECTOR,
           ("alpha", st.one_of(st.just(OMIT), st.just("None"), VEC3_SMALL), H_VECTOR))
_kinematic("W_paper", "eb.W_paper", "omega", st.one_of(OMEGA, omega_stack_code()), H_VECTOR,
           ("alpha", st.one_of(st.just(OMIT), VEC3_SMALL), H_VECTOR))
_kinematic("rotation_to_equal_components", "eb.estimators.rotation_to_equal_components", "u", OMEGA, H_VECTOR)
_kinematic("noise_from_resolution", "eb.noise_from_resolution", "resolution", code_of(logu(1e-9, 1e-2)), H_SCALAR)
_kinematic("GyroPrior", "eb.GyroPrior", "sigma", st.one_of(st.just("0.0"), code_of(logu(1e-9, 1.0))), H_SCALAR)
_kinematic("ConstantRotation", "eb.ConstantRotation", "omega", OMEGA, H_VECTOR)
_kinematic("ConstantRotation.paper", "eb.ConstantRotation.paper", "w", code_of(logu(1e-3, 10.0)), H_SCALAR)
for _lay, _arg in (("paper", "l"), ("tetrahedron", "radius"), ("octahedron", "radius"), ("cube", "radius"),
                   ("nine_single_axis", "l")):
    _kinematic(f"Array.{_lay}", f"eb.Array.{_lay}", _arg, code_of(logu(1e-3, 10.0)),
               st.one_of(H_SCALAR, st.sampled_from(["1e-15", "1e-13", "1e-200", "1e200"])))


@entry("Array", 1.0)
def _s_array(draw):
    m = Mode(draw, ["positions", "directions", "sensor", "name", "nonlinear"])
    n_heads = draw(st.integers(1, 6))
    s = draw(st.integers(0, 99))
    size = draw(logu(1e-3, 10.0))
    per = draw(st.sampled_from([1, 2, 3]))
    e = n_heads * per
    pos = f"np.repeat(np.random.default_rng({s}).uniform(-{size!r}, {size!r}, ({n_heads}, 3)), {per}, axis=0)"
    dirs = f"np.random.default_rng({s + 1}).normal(size=({e}, 3))"
    sensor = f"np.repeat(np.arange({n_heads}), {per})"
    hv = st.one_of(H_VECTOR, st.sampled_from([f"np.zeros(({e}, 3))", f"np.full(({e}, 3), np.nan)",
                                              f"np.ones(({e}, 2))", f"np.ones(({e + 1}, 3))", "np.ones((0, 3))"]))
    return make_call("Array", "eb.Array", [m.pick("positions", st.just(pos), hv), m.pick("directions", st.just(dirs), hv)],
                     {"sensor": m.pick("sensor", st.sampled_from([sensor, "None", OMIT]),
                                       st.sampled_from([f"np.arange({e}) + 1", f"-np.ones({e}, dtype=int)",
                                                        f"np.zeros({e}) + 0.5", "'0'", "[0]", f"np.full({e}, 10**12)",
                                                        f"np.zeros({e}, dtype=bool)"])),
                      "name": m.pick("name", st.sampled_from(["'fuzz'", "'\\u03c9 array'", OMIT]),
                                     st.sampled_from(["3", "None", "b'x'", "['a']", "'x' * 10000"])),
                      "nonlinear": m.pick("nonlinear", BOOL, H_BOOL)}, m.valid and per == 3)


@entry("Array.triads", 1.0)
def _s_triads(draw):
    m = Mode(draw, ["positions", "name"])
    n = draw(st.integers(4, 12))
    size = draw(logu(1e-3, 10.0))
    pos = f"np.random.default_rng({draw(st.integers(0, 99))}).uniform(-{size!r}, {size!r}, ({n}, 3))"
    hp = st.one_of(H_VECTOR, logu(1e-14, 1e-2).map(lambda h: f"[[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, {h!r}]]"),
                   st.sampled_from(["np.zeros((4, 3))", "[[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]]",
                                    "1e-15 * np.eye(4, 3)", "1e300 * np.random.default_rng(0).normal(size=(5, 3))",
                                    "np.vstack([np.zeros(3), np.eye(3) * 1e-200])", "np.ones((3, 3))"]))
    return make_call("Array.triads", "eb.Array.triads", [m.pick("positions", st.just(pos), hp)],
                     {"name": m.pick("name", st.sampled_from(["'t'", OMIT]), st.sampled_from(["1", "None"]))}, m.valid)


@entry("Array.random_triads", 0.6)
def _s_random_triads(draw):
    m = Mode(draw, ["rng", "n_min", "n_max", "size", "flatness"])
    n_min = draw(st.integers(4, 8))
    return make_call("Array.random_triads", "eb.Array.random_triads",
                     [m.pick("rng", st.just(f"np.random.default_rng({draw(st.integers(0, 99))})"),
                             st.sampled_from(["0", "None", "'rng'", "np.random.RandomState(0)"]))],
                     {"n_min": m.pick("n_min", st.just(str(n_min)), H_INT),
                      "n_max": m.pick("n_max", st.just(str(n_min + draw(st.integers(0, 4)))), H_INT),
                      "size": m.pick("size", code_of(logu(1e-3, 10.0)), H_SCALAR),
                      "flatness": m.pick("flatness", st.sampled_from(["0.2", "0.05", "0.5", OMIT]),
                                         st.sampled_from(["1.0", "1.5", "-0.1", "float('nan')", "0.999999", "'x'"]))},
                     m.valid)


@entry("Array.from_dict", 0.6)
def _s_from_dict(draw):
    m = Mode(draw, ["d"])
    valid = st.builds(lambda a: f"{a}.to_dict()", ARRAY)
    hostile = st.sampled_from([
        "{}", "None", "[]", "{'positions': [[0, 0, 0]]}", "{'positions': 'x', 'directions': 'y'}",
        "dict(eb.Array.paper(1.0).to_dict(), nonlinear='false')", "dict(eb.Array.paper(1.0).to_dict(), extra=1)",
        "dict(eb.Array.paper(1.0).to_dict(), sensor=[0] * 12)", "dict(eb.Array.paper(1.0).to_dict(), name=None)",
        "{'positions': [[float('nan')] * 3] * 12, 'directions': [[1, 0, 0]] * 12}",
        "dict(eb.Array.paper(1.0).to_dict(), sensor=list(range(12)))", "'paper'"])
    return make_call("Array.from_dict", "eb.Array.from_dict", [m.pick("d", valid, hostile)], {}, m.valid)


@st.composite
def w_stack_code(draw, n_max=6):
    return f"eb.W_matrix({draw(omega_stack_code(n_max))})"


@entry("Array.readings", 0.8)
def _s_readings(draw):
    m = Mode(draw, ["W", "s"])
    hw = st.sampled_from(HOSTILE_VECTOR_TEXT + ["np.ones((3, 3))", "np.full((3, 3), np.nan)", "np.eye(4)",
                                                "np.zeros((0, 3, 3))", "1e300 * np.ones((2, 3, 3))"])
    return make_call("Array.readings", f"{draw(ARRAY)}.readings", [m.pick("W", w_stack_code(), hw)],
                     {"s": m.pick("s", st.one_of(st.just(OMIT), VEC3_SMALL), H_VECTOR)}, m.valid)


@entry("Array.fit_W", 0.8)
def _s_fit_w(draw):
    m = Mode(draw, ["readings"])
    arr = draw(ARRAY)
    hr = st.sampled_from(HOSTILE_VECTOR_TEXT + ["np.ones((2, 5))", "np.full((2, 12), np.nan)", "np.zeros((0, 12))",
                                                "1e300 * np.ones((2, 12))", "np.ones(12)"])
    return make_call("Array.fit_W", f"{arr}.fit_W",
                     [m.pick("readings", w_stack_code().map(lambda w: f"{arr}.readings({w})"), hr)], {}, m.valid)


@entry("RandomRotation", 1.0)
def _s_random_rotation(draw):
    m = Mode(draw, ["magnitude", "timescale", "n_modes", "seed", "t"])
    T = draw(logu(1.0, 1e3))
    return make_call("RandomRotation", "eb.RandomRotation",
                     [m.pick("magnitude", code_of(logu(1e-3, 10.0)), H_SCALAR)],
                     {"timescale": m.pick("timescale", code_of(logu(1.0, 1e3)), H_SCALAR),
                      "n_modes": m.pick("n_modes", st.integers(1, 16).map(repr),
                                        st.one_of(H_INT, st.sampled_from(["10**9", "10**6"]))),
                      "seed": m.pick("seed", SEED, H_SEED)}, m.valid,
                     steps=[("sample", [m.pick("t", st.just(f"np.linspace(0.0, {T!r}, 17)"),
                                               st.one_of(H_VECTOR, st.sampled_from(["np.array([1e300])",
                                                                                    "np.array([-1.0, 0.0])"])))], {})])


@entry("SampledTrajectory", 1.0)
def _s_sampled(draw):
    m = Mode(draw, ["t", "omega", "magnitude", "name", "sample_t"])
    k = draw(st.integers(2, 40))
    T = draw(logu(1.0, 1e4))
    t = f"np.linspace(0.0, {T!r}, {k})"
    om = f"{draw(logu(1e-3, 10.0))!r} * np.random.default_rng({draw(st.integers(0, 99))}).normal(size=({k}, 3))"
    ht = st.one_of(H_VECTOR, st.sampled_from([f"np.zeros({k})", f"np.linspace({T!r}, 0.0, {k})", "np.array([0.0])",
                                              f"np.full({k}, np.nan)", f"np.linspace(0.0, 1e-300, {k})"]))
    ho = st.one_of(H_VECTOR, st.sampled_from([f"np.zeros(({k}, 3))", f"np.ones(({k + 1}, 3))",
                                              f"np.full(({k}, 3), np.inf)", f"1e300 * np.ones(({k}, 3))"]))
    return make_call("SampledTrajectory", "eb.SampledTrajectory", [m.pick("t", st.just(t), ht),
                                                                   m.pick("omega", st.just(om), ho)],
                     {"magnitude": m.pick("magnitude", st.one_of(st.just(OMIT), code_of(logu(1e-3, 10.0))), H_SCALAR),
                      "name": m.pick("name", st.sampled_from(["'s'", OMIT]), st.sampled_from(["1", "None"]))},
                     m.valid, steps=[("sample", [m.pick("sample_t", st.just(f"np.linspace(0.0, {T!r}, 9)"),
                                                        st.one_of(H_VECTOR, st.just(f"[{2 * T!r}]")))], {})],
                     extra_names=("sample_t",))


@entry("paper_trajectory", 0.6)
def _s_paper_traj(draw):
    m = Mode(draw, ["magnitude", "duration"])
    return make_call("paper_trajectory", "eb.paper_trajectory",
                     [m.pick("magnitude", code_of(logu(1e-3, 10.0)), H_SCALAR)],
                     {"duration": m.pick("duration", code_of(logu(10.0, 1e5)), H_DURATION)}, m.valid,
                     steps=[("sample", ["np.linspace(0.0, 5.0, 11)"], {})])


@entry("load_trajectory", 0.4)
def _s_load_traj(draw):
    m = Mode(draw, ["name", "magnitude", "duration"])
    return make_call("load_trajectory", "eb.load_trajectory",
                     [m.pick("name", st.just("'paper'"), st.sampled_from(["'Paper'", "''", "None", "'../etc'",
                                                                            "'paper.csv'", "3", "'\\u03c9'"]))],
                     {"magnitude": m.pick("magnitude", st.one_of(st.just(OMIT), code_of(logu(1e-3, 10.0))), H_SCALAR),
                      "duration": m.pick("duration", st.one_of(st.just(OMIT), code_of(logu(10.0, 1e5))), H_DURATION)},
                     m.valid)


@entry("BiasDrift", 1.0)
def _s_bias(draw):
    m = Mode(draw, ["rate", "walk", "direction", "axis"])
    return make_call("BiasDrift", "eb.BiasDrift", [m.pick("rate", code_of(logu(1e-14, 1e-9)), H_SCALAR)],
                     {"walk": m.pick("walk", st.one_of(st.just(OMIT), code_of(logu(1e-12, 1e-6))), H_SCALAR),
                      "direction": m.pick("direction", st.sampled_from(["'worst'", "'random'", "'same'", OMIT,
                                                                        "np.random.default_rng(1).normal(size=(4, 3))"]),
                                          st.one_of(H_STRING, st.sampled_from(["np.zeros((4, 3))", "[[1, 0, 0]]",
                                                                               "np.full((4, 3), np.nan)", "'WORST'"]))),
                      "axis": m.pick("axis", st.one_of(st.just(OMIT), OMEGA), H_VECTOR)}, m.valid)


@entry("BiasDrift.per_day", 0.5)
def _s_bias_day(draw):
    m = Mode(draw, ["rate_per_day", "walk"])
    return make_call("BiasDrift.per_day", "eb.BiasDrift.per_day",
                     [m.pick("rate_per_day", code_of(logu(1e-9, 1e-5)), H_SCALAR)],
                     {"walk": m.pick("walk", st.one_of(st.just(OMIT), code_of(logu(1e-12, 1e-6))), H_SCALAR)}, m.valid)


SENSOR_VALID = {
    "noise": st.one_of(code_of(logu(1e-9, 1e-2)), st.just("0.0"), st.just("np.full(12, 1e-5)")),
    "bias": BIAS,
    "position_error": code_of(logu(1e-9, 1e-3)),
    "position_directions": st.sampled_from(["'random'", "np.random.default_rng(0).normal(size=(4, 3))"]),
    "misalignment": code_of(logu(1e-9, 1e-3)),
    "misalignment_axes": st.sampled_from(["'random'", "np.random.default_rng(0).normal(size=(4, 3))"]),
    "scale_factor": code_of(logu(1e-9, 1e-3)),
    "specific_force": VEC3_SMALL,
    "gravity": st.sampled_from(["[0.0, 0.0, -9.81]", "[0.0, 9.81, 0.0]"]),
}


@entry("SensorErrors", 1.5)
def _s_sensor_errors(draw):
    keys = list(SENSOR_VALID)
    m = Mode(draw, keys + ["unknown"])
    kw = {}
    for key in keys:
        if key in m.hostile:
            kw[key] = draw(st.one_of(H_ANY, st.sampled_from(["'worst'", "np.zeros((4, 3))", "-1e-5", "3.3"])))
        elif draw(st.booleans()):
            kw[key] = draw(SENSOR_VALID[key])
    if "unknown" in m.hostile:
        kw[draw(st.sampled_from(["nosie", "resolution", "drift_per_day", "Noise", "bias_rate"]))] = "1e-5"
    return make_call("SensorErrors", "eb.SensorErrors", [], kw, m.valid)


@entry("estimate", 2.0)
def _s_estimate(draw):
    m = Mode(draw, ["W", "prior", "estimator", "dt", "prior0", "offdiag"])
    omegas = draw(omega_stack_code())
    noise = draw(st.one_of(st.just(""), logu(1e-9, 1e-3).map(
        lambda s: f" + {s!r} * np.random.default_rng(1).normal(size=({len(ev(omegas))}, 3, 3))")))
    W = f"eb.W_matrix({omegas}){noise}"
    self_prior = draw(st.booleans())
    hw = st.sampled_from(HOSTILE_VECTOR_TEXT + ["np.zeros((2, 3, 3))", "'abc'", "np.full((2, 3, 3), np.nan)",
                                                "np.zeros((0, 3, 3))", "np.eye(4)", "[[1, 2], [3, 4]]",
                                                "1e300 * np.ones((2, 3, 3))", "1e-300 * np.ones((2, 3, 3))"])
    prior = st.just("'self'") if self_prior else st.one_of(st.just(f"{omegas}"), OMEGA)
    return make_call("estimate", "eb.estimate", [m.pick("W", st.just(W), hw), m.pick("prior", prior, H_PRIOR)],
                     {"estimator": m.pick("estimator", st.one_of(st.just(OMIT), ESTIMATOR), H_STRING),
                      "dt": m.pick("dt", code_of(logu(1e-3, 1.0)) if self_prior else st.just(OMIT), H_DT),
                      "prior0": m.pick("prior0", OMEGA if self_prior else st.just(OMIT), H_VECTOR),
                      "offdiag": m.pick("offdiag", BOOL, H_BOOL)}, m.valid)


@entry("estimate_ml", 1.5)
def _s_estimate_ml(draw):
    m = Mode(draw, ["readings", "array", "sigma", "prior", "dt", "prior0", "iters"])
    arr = draw(ARRAY)
    omegas = draw(omega_stack_code(5))
    y = f"{arr}.readings(eb.W_matrix({omegas}))"
    self_prior = draw(st.booleans())
    prior = st.just("'self'") if self_prior else st.one_of(st.just(omegas), OMEGA)
    return make_call("estimate_ml", "eb.estimate_ml",
                     [m.pick("readings", st.just(y), st.one_of(H_VECTOR, st.sampled_from(
                         ["np.ones((2, 5))", "np.full((2, 12), np.nan)", "1e300 * np.ones((2, 12))"]))),
                      m.pick("array", st.just(arr), H_ARRAY),
                      m.pick("sigma", code_of(logu(1e-9, 1e-2)), st.one_of(H_SCALAR, st.just("np.ones(5)"))),
                      m.pick("prior", prior, H_PRIOR)],
                     {"dt": m.pick("dt", code_of(logu(1e-3, 1.0)) if self_prior else st.just(OMIT), H_DT),
                      "prior0": m.pick("prior0", OMEGA if self_prior else st.just(OMIT),
                                       st.one_of(H_VECTOR, st.just("[0.0, 0.0, 0.0]"))),
                      "iters": m.pick("iters", st.one_of(st.just(OMIT), st.integers(1, 10).map(repr)),
                                      st.one_of(H_INT, st.just("10**6")))}, m.valid)


def _simulate_kwargs(draw, m, with_progress=False):
    duration, dt = draw(run_length())
    kw = {"errors": m.pick("errors", ERRORS, H_ERRORS),
          "duration": m.pick("duration", st.just(duration), H_DURATION),
          "dt": m.pick("dt", st.just(dt), H_DT),
          "estimator": m.pick("estimator", st.one_of(st.just(OMIT), ESTIMATOR_ML), H_STRING),
          "prior": m.pick("prior", PRIOR, H_PRIOR),
          "seed": m.pick("seed", SEED, H_SEED),
          "prior0": m.pick("prior0", st.one_of(st.just(OMIT), st.just(OMIT), OMEGA), H_VECTOR),
          "keep_W": m.pick("keep_W", BOOL, H_BOOL),
          "chunk": m.pick("chunk", CHUNK, H_CHUNK)}
    if with_progress:
        kw["progress"] = "False"
    return kw


SIM_NAMES = ["array", "motion", "errors", "duration", "dt", "estimator", "prior", "seed", "prior0", "keep_W", "chunk"]


@entry("simulate", 4.0)
def _s_simulate(draw):
    m = Mode(draw, SIM_NAMES)
    return make_call("simulate", "eb.simulate", [m.pick("array", ARRAY, H_ARRAY), m.pick("motion", MOTION, H_MOTION)],
                     _simulate_kwargs(draw, m, True), m.valid)


@entry("iter_simulate", 2.0)
def _s_iter_simulate(draw):
    m = Mode(draw, SIM_NAMES)
    return make_call("iter_simulate", "eb.iter_simulate",
                     [m.pick("array", ARRAY, H_ARRAY), m.pick("motion", MOTION, H_MOTION)], _simulate_kwargs(draw, m),
                     m.valid, wrap="list(itertools.islice({}, 3))")


@entry("SimulationResult.save", 0.8)
def _s_save(draw):
    m = Mode(draw, ["path", "metadata", "overwrite"])
    res = f"eb.simulate(eb.Array.paper(1.0), {draw(MOTION)}, {draw(ERRORS)}, duration=2.0, dt=0.25)"
    ext = draw(st.sampled_from([".npz", ".csv"]))
    name = draw(st.sampled_from(["run", "r\\u00e9sultat", "a b", "x" * 40]))
    kw = {"metadata": m.pick("metadata", st.sampled_from([OMIT, "{'command': 'fuzz'}", "{'note': '\\u03c9 \\n x'}",
                                                          "{'k': 1.5, 'n': None}"]),
                             st.sampled_from(["'x'", "{'a': object()}", "{1: 2}", "{'k': float('nan')}",
                                              "[('a', 1)]", "{'\\x00': 'y'}"]))}
    if "overwrite" in inspect_params("eb.simulate(eb.Array.paper(1.0), eb.ConstantRotation([1.0, 1.0, 1.0]), "
                                     "duration=1.0, dt=0.5).save"):
        kw["overwrite"] = m.pick("overwrite", st.sampled_from([OMIT, "True", "False"]), H_BOOL)
    return make_call("SimulationResult.save", f"{res}.save",
                     [m.pick("path", st.just(f"TMP + '/{name}{ext}'"),
                             st.sampled_from(["TMP + '/x.txt'", "TMP + '/x'", "TMP", "TMP + '/no/such/dir/x.npz'",
                                              "None", "3", "TMP + '/x.NPZ'", "TMP + '/.npz'", "''",
                                              "TMP + '/x.npz/'", "b'x.npz'", "TMP + '/fixed/file/x.npz'"]))],
                     kw, m.valid)


@entry("SimulationResult.summary", 0.4)
def _s_summary(draw):
    res = f"eb.simulate({draw(ARRAY)}, {draw(MOTION)}, {draw(ERRORS)}, duration={draw(run_length())[0]}, dt=0.25)"
    return make_call("SimulationResult.summary", f"{res}.summary", [], {}, True)


@entry("ensemble", 2.0)
def _s_ensemble(draw):
    m = Mode(draw, ["array", "omega", "errors", "n", "alpha", "duration", "estimator", "seed"])
    return make_call("ensemble", "eb.ensemble",
                     [m.pick("array", ARRAY, H_ARRAY), m.pick("omega", OMEGA, H_VECTOR),
                      m.pick("errors", ERRORS.filter(lambda c: c != "None"), H_ERRORS),
                      m.pick("n", st.integers(1, 64).map(repr), st.one_of(H_INT, st.sampled_from(["1e8", "10**8",
                                                                                                  "100000"])))],
                     {"alpha": m.pick("alpha", st.one_of(st.just(OMIT), VEC3_SMALL), H_VECTOR),
                      "duration": m.pick("duration", st.one_of(st.just(OMIT), code_of(logu(1.0, 1e6))), H_DURATION),
                      "estimator": m.pick("estimator", st.one_of(st.just(OMIT), ESTIMATOR_ML), H_STRING),
                      "seed": m.pick("seed", SEED, H_SEED)}, m.valid)


def _budget_like(name, target, omega_valid, omega_hostile):
    @entry(name, 2.0)
    def _s(draw):
        m = Mode(draw, ["array", "omega", "errors", "alpha", "estimator", "average", "duration"])
        return make_call(name, target,
                         [m.pick("array", ARRAY, H_ARRAY), m.pick("omega", omega_valid, omega_hostile),
                          m.pick("errors", ERRORS.filter(lambda c: c != "None"), H_ERRORS)],
                         {"alpha": m.pick("alpha", st.one_of(st.just(OMIT), VEC3_SMALL), H_VECTOR),
                          "estimator": m.pick("estimator", st.one_of(st.just(OMIT), ESTIMATOR), H_STRING),
                          "average": m.pick("average", st.one_of(st.just(OMIT), st.integers(1, 10**6).map(repr)), H_INT),
                          "duration": m.pick("duration", st.one_of(st.just(OMIT), code_of(logu(1.0, 1e7))), H_DURATION)},
                         m.valid)


_budget_like("budget", "eb.budget", OMEGA, H_VECTOR)
_budget_like("covariances_many", "eb.covariances_many", omega_stack_code(),
             st.one_of(H_VECTOR, st.just("np.zeros((4, 3))"), st.just("np.ones((0, 3))")))


@entry("budget_text/markdown", 0.5)
def _s_budget_text(draw):
    m = Mode(draw, ["budget"])
    fn = draw(st.sampled_from(["eb.budget_text", "eb.budget_markdown"]))
    b = f"eb.budget({draw(ARRAY)}, {draw(OMEGA)}, {draw(ERRORS.filter(lambda c: c != 'None'))}, duration=100.0)"
    return make_call("budget_text/markdown", fn, [m.pick("budget", st.just(b), st.sampled_from(
        ["None", "'x'", "{}", "[]", "eb.Array.paper(1.0)"]))], {}, m.valid)


@entry("oadev", 2.0)
def _s_oadev(draw):
    m = Mode(draw, ["y", "tau0", "taus"])
    n = draw(st.integers(2, 600))
    y = y_code(n, draw(st.sampled_from([1, 2, 3])), draw(logu(1e-9, 1e-2)), draw(st.integers(0, 99)),
               one_d=draw(st.booleans()))
    hy = st.one_of(H_VECTOR, st.sampled_from(["[]", "np.zeros((100, 0))", f"1e300 * {y}", f"1e-300 * {y}",
                                              "np.full((50, 3), np.nan)", "[1.0]", "np.ones((2, 3, 4))",
                                              "np.array(['a'] * 10)", "np.zeros((100, 3))"]))
    return make_call("oadev", "eb.oadev", [m.pick("y", st.just(y), hy), m.pick("tau0", code_of(logu(1e-3, 10.0)),
                                                                              st.one_of(H_SCALAR, st.just("()")))],
                     {"taus": m.pick("taus", st.sampled_from([OMIT, "'octave'", "'decade'", "[1, 2, 4]",
                                                              "np.array([1, 3, 9])"]),
                                     st.sampled_from(["'all'", "[]", "[0]", "[-1]", "[1.5]", "[10**9]", "None", "3",
                                                      "[float('nan')]", "np.array([[1, 2]])", "'OCTAVE'"]))}, m.valid)


@entry("StreamingAllan", 1.5)
def _s_streaming(draw):
    m = Mode(draw, ["tau0", "n", "taus", "n_components", "ram_bytes", "spill_dir", "phase_buffer", "y"])
    n = draw(st.integers(2, 400))
    c = draw(st.sampled_from([1, 3]))
    y = y_code(n, c, draw(logu(1e-9, 1e-2)), draw(st.integers(0, 99)))
    k = draw(st.integers(1, 4))
    steps = [("update", [f"({y})[{i} * {n} // {k}:{i + 1} * {n} // {k}]"], {}) for i in range(k)]
    if "y" in m.hostile:
        steps[0] = ("update", [draw(st.one_of(H_VECTOR, st.sampled_from([f"np.ones(({n} + 5, {c}))",
                                                                          f"np.ones((4, {c} + 1))",
                                                                          f"np.full((4, {c}), np.nan)"])))], {})
    steps.append(("result", [], {}))
    return make_call("StreamingAllan", "eb.StreamingAllan",
                     [m.pick("tau0", code_of(logu(1e-3, 10.0)), H_SCALAR), m.pick("n", st.just(str(n)), H_INT)],
                     {"taus": m.pick("taus", st.sampled_from([OMIT, "'octave'", "'decade'", "[1, 2]"]),
                                     st.sampled_from(["'x'", "[]", "[0]", "None", f"[{n * 10}]"])),
                      "n_components": m.pick("n_components", st.just(str(c)), H_INT),
                      "ram_bytes": m.pick("ram_bytes", st.sampled_from([OMIT, "1000.0", "1e9"]),
                                          st.sampled_from(["0", "-1", "float('nan')", "'1e6'", "float('inf')", "1e300"])),
                      "spill_dir": m.pick("spill_dir", st.sampled_from([OMIT, "TMP"]),
                                          st.sampled_from(["TMP + '/no/such'", "3", "TMP + '/fixed/file'", "''"])),
                      "phase_buffer": m.pick("phase_buffer", st.sampled_from([OMIT, f"np.zeros(({c}, {n + 1}))"]),
                                             st.sampled_from([f"np.empty(({c}, {n}))", "np.empty(3)", "[]",
                                                              f"np.empty(({c}, {n + 1}), dtype=np.float32)",
                                                              f"np.empty(({n + 1}, {c}))"]))},
                     m.valid, steps=steps, extra_names=("y",))


@entry("AllanDeviation.interval", 0.8)
def _s_interval(draw):
    m = Mode(draw, ["ci", "alpha", "which"])
    return make_call("AllanDeviation.interval", f"{draw(ADEV)}.interval", [],
                     {"ci": m.pick("ci", st.sampled_from([OMIT, "0.5", "0.95", "0.682689492137"]),
                                   st.sampled_from(["0", "1", "1.5", "-0.5", "float('nan')", "'x'", "None"])),
                      "alpha": m.pick("alpha", st.sampled_from([OMIT, "0", "-1", "-2", "1", "2"]),
                                      st.sampled_from(["5", "0.5", "'x'", "None", "-3"])),
                      "which": m.pick("which", WHICH, H_WHICH)}, m.valid)


def _adev_helper(name, target, extra=()):
    @entry(name, 0.8)
    def _s(draw):
        m = Mode(draw, ["adev", "which"] + [e[0] for e in extra])
        kw = {"which": m.pick("which", WHICH, H_WHICH)}
        for key, valid, hostile in extra:
            kw[key] = m.pick(key, valid, hostile)
        return make_call(name, target, [m.pick("adev", ADEV, H_ADEV)], kw, m.valid)


_adev_helper("angle_random_walk", "eb.stability.angle_random_walk")
_adev_helper("bias_instability", "eb.stability.bias_instability")
_adev_helper("drift_from_allan", "eb.stability.drift_from_allan",
             [("arw", st.one_of(st.just(OMIT), code_of(logu(1e-9, 1e-3))), H_SCALAR)])


@entry("datasheet", 0.8)
def _s_datasheet(draw):
    m = Mode(draw, ["adev", "fit"])
    return make_call("datasheet", "eb.stability.datasheet", [m.pick("adev", ADEV, H_ADEV)],
                     {"fit": m.pick("fit", st.sampled_from([OMIT, "None", "(1e-9, 1e-10)"]),
                                    st.sampled_from(["(1.0,)", "'fit'", "(float('nan'), 1.0)", "3",
                                                     "eb.stability.LineFit(3)"]))}, m.valid)


@entry("drift_from_fit", 0.8)
def _s_drift_fit(draw):
    m = Mode(draw, ["t", "error"])
    n = draw(st.integers(2, 300))
    dt = draw(logu(1e-2, 10.0))
    c = draw(st.sampled_from([None, 1, 3]))
    err = (f"{draw(logu(1e-9, 1e-3))!r} * np.random.default_rng({draw(st.integers(0, 99))}).normal(size="
           f"{n if c is None else (n, c)!r}) + {draw(logu(1e-12, 1e-6))!r} * np.arange({n})"
           f"{'' if c is None else '[:, None]'}")
    return make_call("drift_from_fit", "eb.stability.drift_from_fit",
                     [m.pick("t", st.just(f"{dt!r} * np.arange({n})"),
                             st.one_of(H_VECTOR, st.sampled_from([f"np.ones({n})", f"np.zeros({n})", "np.arange(3.0)",
                                                                  f"1e300 * np.arange({n})"]))),
                      m.pick("error", st.just(err), st.one_of(H_VECTOR, st.sampled_from([f"np.zeros({n})",
                                                                                          "np.zeros((0, 3))"])))],
                     {}, m.valid)


@entry("LineFit", 0.6)
def _s_linefit(draw):
    m = Mode(draw, ["n_components", "t", "e"])
    n = draw(st.integers(2, 200))
    c = draw(st.sampled_from([1, 3]))
    return make_call("LineFit", "eb.stability.LineFit", [m.pick("n_components", st.just(str(c)), H_INT)], {}, m.valid,
                     steps=[("update", [m.pick("t", st.just(f"0.25 * np.arange({n})"), H_VECTOR),
                                        m.pick("e", st.just(y_code(n, c, 1e-6, 1)), H_VECTOR)], {}),
                            ("slope", [], {})])


@entry("stability_run", 1.5)
def _s_stability_run(draw):
    m = Mode(draw, ["array", "motion", "errors", "duration", "dt", "taus", "phase_buffer", "unknown"])
    dt = draw(logu(1e-2, 1.0))
    n = draw(st.integers(8, 400))
    kw = {"taus": m.pick("taus", st.sampled_from([OMIT, "'octave'", "'decade'"]),
                         st.sampled_from(["'x'", "[]", "[0]", "None"])),
          "phase_buffer": m.pick("phase_buffer", st.sampled_from([OMIT, f"np.zeros((3, {n + 1}))"]),
                                 st.sampled_from(["np.empty((3, 2))", "[]", "np.empty(5)"])),
          "seed": draw(SEED), "estimator": draw(st.one_of(st.just(OMIT), ESTIMATOR))}
    if "unknown" in m.hostile:
        kw[draw(st.sampled_from(["keep_W", "progres", "chunk", "duration2"]))] = "1"
    return make_call("stability_run", "eb.stability_run",
                     [m.pick("array", ARRAY, H_ARRAY), m.pick("motion", MOTION, H_MOTION),
                      m.pick("errors", ERRORS, H_ERRORS), m.pick("duration", st.just(repr(f6(n * dt))), H_DURATION),
                      m.pick("dt", st.just(repr(dt)), H_DT)], kw, m.valid,
                     extra_names=("estimator", "prior", "seed", "chunk", "prior0"))


@entry("crb", 1.5)
def _s_crb(draw):
    m = Mode(draw, ["array", "omega", "sigma", "gyro_sigma"])
    return make_call("crb", "eb.crb", [m.pick("array", ARRAY, H_ARRAY), m.pick("omega", OMEGA, H_VECTOR),
                                       m.pick("sigma", code_of(logu(1e-9, 1e-2)),
                                              st.one_of(H_SCALAR, st.sampled_from(["np.ones(5)", "1e-300"])))],
                     {"gyro_sigma": m.pick("gyro_sigma", st.one_of(st.just(OMIT), code_of(logu(1e-9, 1e-2))),
                                           st.one_of(H_SCALAR, st.just("1e300")))}, m.valid)


@entry("optimal_frame", 0.8)
def _s_optimal_frame(draw):
    m = Mode(draw, ["array", "omega", "sigma", "criterion", "grid"])
    return make_call("optimal_frame", "eb.optimal_frame",
                     [m.pick("array", ARRAY, H_ARRAY), m.pick("omega", OMEGA, H_VECTOR),
                      m.pick("sigma", code_of(logu(1e-9, 1e-2)), st.one_of(H_SCALAR, st.just("np.ones(5)")))],
                     {"criterion": m.pick("criterion", st.sampled_from([OMIT, "'max'", "'trace'", "'det'"]),
                                          st.sampled_from(["'min'", "1", "None"])),
                      "grid": m.pick("grid", st.sampled_from([OMIT, "12", "60"]), st.sampled_from(["11", "0", "2.5"]))},
                     m.valid)


@entry("Gyroscope", 0.5)
def _s_gyroscope(draw):
    m = Mode(draw, ["arw", "bias_instability", "drift"])
    return make_call("Gyroscope", "eb.Gyroscope", [],
                     {"arw": m.pick("arw", st.one_of(st.just(OMIT), code_of(logu(1e-9, 1e-2))), H_SCALAR),
                      "bias_instability": m.pick("bias_instability", st.one_of(st.just(OMIT), code_of(logu(1e-9, 1e-3))),
                                                 st.sampled_from(["-1.0", "'1 deg/h'", "None"])),
                      "drift": m.pick("drift", st.one_of(st.just(OMIT), code_of(logu(1e-12, 1e-6))), H_SCALAR)},
                     m.valid)


@entry("WEstimator", 0.5)
def _s_westimator(draw):
    m = Mode(draw, ["name", "frame_angle"])
    name = m.pick("name", st.sampled_from(["'rotated'"]), st.sampled_from(["'fused'", "'ml'", "1", "None"]))
    return make_call("WEstimator", "eb.WEstimator", [name],
                     {"frame_angle": m.pick("frame_angle", st.one_of(st.just(OMIT), code_of(st.floats(-10, 10))),
                                            H_SCALAR)}, m.valid)


@entry("fisher_information", 0.8)
def _s_fisher(draw):
    m = Mode(draw, ["array", "omega", "sigma", "gyro_sigma"])
    return make_call("fisher_information", "eb.design.fisher_information",
                     [m.pick("array", ARRAY, H_ARRAY), m.pick("omega", st.one_of(OMEGA, omega_stack_code(4)), H_VECTOR),
                      m.pick("sigma", code_of(logu(1e-9, 1e-2)), H_SCALAR)],
                     {"gyro_sigma": m.pick("gyro_sigma", st.one_of(st.just(OMIT), code_of(logu(1e-9, 1e-2))),
                                           H_SCALAR)}, m.valid)


@entry("worst_bias_axis", 1.0)
def _s_worst_axis(draw):
    m = Mode(draw, ["array", "omega", "estimator", "sigma"])
    return make_call("worst_bias_axis", "eb.sensitivity.worst_bias_axis",
                     [m.pick("array", ARRAY, H_ARRAY), m.pick("omega", OMEGA, H_VECTOR)],
                     {"estimator": m.pick("estimator", st.one_of(st.just(OMIT), ESTIMATOR), H_STRING),
                      "sigma": m.pick("sigma", st.one_of(st.just(OMIT), code_of(logu(1e-9, 1e-2))), H_SCALAR)},
                     m.valid)


@entry("design.optimize", 0.25)
def _s_optimize(draw):
    m = Mode(draw, ["n_sensors", "region", "objective", "omega", "sigma", "n_candidates", "seed", "refine",
                    "roundings", "kind", "criterion"])
    kind = draw(st.sampled_from(["'triads'", "'triads'", "'triads'", "'single'"]))
    n = draw(st.integers(4, 6)) if kind == "'triads'" else draw(st.integers(9, 10))
    return make_call("design.optimize", "eb.design.optimize",
                     [m.pick("n_sensors", st.just(str(n)), st.one_of(H_INT, st.sampled_from(["'6'", "3", "None"])))],
                     {"region": m.pick("region", st.one_of(
                         code_of(logu(1e-3, 10.0)).map(lambda r: f"('sphere', {r})"),
                         st.tuples(*[logu(1e-3, 10.0)] * 3).map(lambda b: f"('box', {b!r})"),
                         st.just("np.random.default_rng(0).uniform(-1, 1, (40, 3))")),
                         st.sampled_from(["('sphere', -1.0)", "('sphere', float('nan'))", "('cone', 1.0)", "None",
                                          "('box', (1.0, 0.0, 1.0))", "np.zeros((40, 3))", "'sphere'",
                                          "('sphere', 1e300)", "('box', 1.0)", "np.ones((3, 3))"])),
                      "objective": m.pick("objective", st.sampled_from([OMIT, "'A'", "'D'", "'E'"]), H_STRING),
                      "omega": m.pick("omega", st.one_of(st.sampled_from([OMIT, "'average'", "'worst'"]), OMEGA),
                                      st.one_of(H_VECTOR, H_STRING)),
                      "sigma": m.pick("sigma", st.sampled_from([OMIT, "1e-4", "1.0"]), H_SCALAR),
                      "n_candidates": m.pick("n_candidates", st.integers(20, 60).map(repr), H_INT),
                      "seed": m.pick("seed", st.integers(0, 9).map(repr), H_SEED),
                      "refine": m.pick("refine", st.sampled_from(["False", "False", "True"]), H_BOOL),
                      "roundings": m.pick("roundings", st.integers(1, 10).map(repr), H_INT),
                      "kind": m.pick("kind", st.just(kind), H_STRING),
                      "criterion": m.pick("criterion", st.sampled_from([OMIT, "'fisher'", "'budget'"]), H_STRING)},
                     m.valid)


# ------------------------------------------------------- noise processes, units and the analytic Allan budget
def _units_of(kind):
    from errbudget.units import DIMENSIONS

    return DIMENSIONS[kind].units


@st.composite
def quantity_code(draw, kind, lo, hi, per=None, arrays=True):
    """A size of ``kind``: a plain SI number in [lo, hi], a string with one of the kind's units, a (1,) array
    (``arrays``; a record accepts it, an array of E != 1 elements does not), or one per element."""
    x = draw(logu(lo, hi))
    form = draw(st.sampled_from(["si", "si", "string", "string"] + (["array"] if arrays else [])
                                + (["per"] if per else [])))
    if form == "si":
        return repr(x)
    if form == "array":
        return f"np.array([{x!r}])"
    if form == "per":
        return f"np.full({per}, {x!r})"
    from errbudget.units import from_si

    unit = draw(st.sampled_from([u for u in _units_of(kind) if u]))
    return repr(f"{f6(from_si(x, unit)):g} {unit}")


H_QUANTITY = st.sampled_from([
    "'25 furlongz'", "'25'", "'ug'", "'25 ug ug'", "'nan ug'", "'inf ug'", "'-3 ug'", "'1e400 ug'", "'25 degC'",
    "'25 ug/sqrt(Hz'", "'√'", "'sqrt()'", "'25 s'", "'25 m'", "'1 rad'", "'0x10 ug'", "'1,5 ug'", "'25 ug' * 200",
    "['1 ug', 2.0]", "[['1 ug'], ['2 ug', '3 ug']]", "np.array(['1 ug'])", "b'25 ug'", "'25\\x00 ug'", "'1e-400 ug'",
    "'25 µg/√Hz'", "'- ug'", "'1 ug/Hz^(1/0)'", "'1 ug**1e9'", "'1 g**-1000'"]) | H_SCALAR
PATTERN = st.sampled_from(["'independent'", "'worst'", "'random'", "'same'",
                           "np.random.default_rng(0).normal(size=(4, 3))"])
H_PATTERN = st.sampled_from(["'WORST'", "''", "None", "3", "np.zeros((4, 3))", "[[1, 0, 0]]",
                             "np.full((4, 3), np.nan)", "'independant'", "['worst']"])


def _process_spec(name, target, kind, lo, hi, extra=()):
    @entry(name, 0.8)
    def _s(draw):
        m = Mode(draw, ["size", "pattern", "axis", "common"] + [e[0] for e in extra])
        pattern = m.pick("pattern", st.one_of(st.just(OMIT), PATTERN) if name != "Quantisation"
                         else st.sampled_from([OMIT, "'independent'"]), H_PATTERN)
        common = st.sampled_from([OMIT, "False"])
        if pattern not in (OMIT, "'independent'") and name != "Quantisation":
            common = st.sampled_from([OMIT, "False", "True"])
        kw = {"pattern": pattern, "axis": m.pick("axis", st.one_of(st.just(OMIT), OMEGA), H_VECTOR),
              "common": m.pick("common", common, H_BOOL)}
        for key, valid, hostile in extra:
            kw[key] = m.pick(key, valid, hostile)
        return make_call(name, target, [m.pick("size", quantity_code(kind, lo, hi), H_QUANTITY)], kw, m.valid)


H_TIME = st.one_of(H_QUANTITY, st.sampled_from(["'0 s'", "'-3 s'", "'100 ug'", "'1e300 h'"]))
_process_spec("BiasInstability", "eb.BiasInstability", "acceleration", 1e-9, 1e-3,
              [("tau_min", st.sampled_from([OMIT, "1.0", "'10 s'", "0.5"]), H_TIME),
               ("tau_max", st.sampled_from([OMIT, "1e5", "'1 day'", "3e6"]), H_TIME)])
_process_spec("RandomWalk", "eb.RandomWalk", "accel_random_walk", 1e-12, 1e-5)
_process_spec("GaussMarkov", "eb.GaussMarkov", "acceleration", 1e-9, 1e-3,
              [("tc", st.one_of(code_of(logu(1e-2, 1e6)), st.sampled_from(["'100 s'", "'2 h'", "'1 min'"])),
                st.one_of(H_TIME, st.just(OMIT)))])
_process_spec("Quantisation", "eb.Quantisation", "velocity", 1e-9, 1e-2)


@st.composite
def noise_errors_code(draw, some=True):
    """SensorErrors with the noise processes (sizes as numbers or quantity strings, or the records)."""
    kw = {}
    while not kw:
        if draw(st.booleans()):
            kw["noise_density"] = draw(quantity_code("noise_density", 1e-8, 1e-3, arrays=False))
            if draw(st.booleans()):
                kw["noise_convention"] = draw(st.sampled_from(["'ieee952'", "'asd_one_sided'"]))
        elif draw(st.integers(0, 3)) == 0:
            kw["noise"] = repr(draw(logu(1e-8, 1e-3)))
        if draw(st.integers(0, 2)) == 0:
            kw["bias"] = draw(st.one_of(BIAS, st.builds(lambda r, w: f"eb.BiasDrift({r}, walk={w})",
                                                        quantity_code("drift_rate", 1e-14, 1e-9, arrays=False),
                                                        quantity_code("accel_random_walk", 1e-12, 1e-7,
                                                                      arrays=False))))
        if draw(st.integers(0, 2)) == 0:
            kw["bias_instability"] = draw(st.one_of(
                quantity_code("acceleration", 1e-9, 1e-4, arrays=False),
                st.builds(lambda s, p: f"eb.BiasInstability({s}, pattern={p})",
                          quantity_code("acceleration", 1e-9, 1e-4, arrays=False), PATTERN)))
        if draw(st.integers(0, 2)) == 0:
            kw["random_walk"] = draw(quantity_code("accel_random_walk", 1e-12, 1e-6, arrays=False))
        if draw(st.integers(0, 2)) == 0:
            kw["gauss_markov"] = (f"eb.GaussMarkov({draw(quantity_code('acceleration', 1e-9, 1e-4, arrays=False))}, "
                                  f"tc={draw(logu(1e-1, 1e5))!r}, pattern={draw(PATTERN)})")
        if draw(st.integers(0, 2)) == 0:
            kw["quantisation"] = draw(quantity_code("velocity", 1e-9, 1e-3, arrays=False))
        for key in ("position_error", "misalignment", "scale_factor"):
            if draw(st.integers(0, 5)) == 0:
                kw[key] = repr(draw(logu(1e-9, 1e-3)))
        if not some:
            break
    return "eb.SensorErrors(" + ", ".join(f"{k}={v}" for k, v in kw.items()) + ")"


NOISE_ERRORS = noise_errors_code()
H_NOISE_ERRORS = st.one_of(H_ERRORS, st.sampled_from([
    "eb.SensorErrors(noise_density='1e300 m/s^2/sqrt(Hz)')", "eb.SensorErrors(bias_instability=1e300)",
    "eb.SensorErrors(quantisation=1e300)", "eb.SensorErrors(gauss_markov=eb.GaussMarkov(1e-5, tc=1e-300))",
    "eb.SensorErrors(gauss_markov=eb.GaussMarkov(1e-5, tc=1e300))", "eb.SensorErrors(random_walk=5e-324)",
    "eb.SensorErrors(bias_instability=eb.BiasInstability(1e-5, tau_min=1e-300, tau_max=1e300))",
    "eb.SensorErrors()", "eb.SensorErrors(noise_density=np.full(12, 1e-5))",
    "eb.SensorErrors(random_walk=np.array([1e-9]))", "eb.SensorErrors(quantisation=np.full(7, 1e-6))"]))


@entry("SensorErrors/noise", 1.0)
def _s_sensor_noise(draw):
    m = Mode(draw, ["noise_density", "noise_convention", "bias_instability", "random_walk", "gauss_markov",
                    "quantisation", "noise"])
    kw = {}
    hostile = {"noise_density": H_QUANTITY, "noise_convention": H_STRING, "bias_instability": H_QUANTITY,
               "random_walk": H_QUANTITY, "quantisation": H_QUANTITY,
               "gauss_markov": st.sampled_from(["1e-5", "'10 ug'", "eb.BiasInstability(1e-5)", "{'size': 1e-5}",
                                                "eb.GaussMarkov(1e-5, tc=1.0, pattern='worst', common=True)"]),
               "noise": st.sampled_from(["1e-5"])}  # noise with noise_density: refused
    for key in m.hostile:
        kw[key] = draw(hostile[key])
    if m.valid:
        return make_call("SensorErrors/noise", "eb.SensorErrors", [],
                         {k: v for k, v in ev_kw(draw(NOISE_ERRORS)).items()}, True)
    if "noise" in kw and "noise_density" not in kw:
        kw["noise_density"] = "1e-5"
    return make_call("SensorErrors/noise", "eb.SensorErrors", [], kw, False)


def ev_kw(code):
    """The keyword texts of an ``eb.SensorErrors(k=v, ...)`` text (top-level commas only)."""
    inner = code[code.index("(") + 1:-1]
    out, depth, cur = {}, 0, ""
    for ch in inner + ",":
        if ch in "([{":
            depth += 1
        elif ch in ")]}":
            depth -= 1
        if ch == "," and depth == 0:
            if cur.strip():
                k, v = cur.split("=", 1)
                out[k.strip()] = v.strip()
            cur = ""
        else:
            cur += ch
    return out


def _allan_budget_kwargs(draw, m, allow_rates=True):
    use_rates = allow_rates and draw(st.integers(0, 3)) == 0
    kw = {"estimator": m.pick("estimator", st.one_of(st.just(OMIT), ESTIMATOR_ML), H_STRING),
          "dt": m.pick("dt", st.one_of(st.just(OMIT), code_of(logu(1e-3, 1.0))), H_DT),
          "n_directions": m.pick("n_directions", st.one_of(st.just(OMIT), st.integers(1, 60).map(repr)),
                                 st.one_of(H_INT, st.sampled_from(["100001", "10**6"])))}
    if use_rates:
        kw["rates"] = m.pick("rates", st.one_of(code_of(logu(1e-2, 10.0)), st.lists(logu(1e-2, 10.0), min_size=1,
                                                                                   max_size=4).map(py_repr)),
                             st.one_of(H_VECTOR, st.sampled_from(["[[1.0, 2.0]]", "[1.0, 0.0]", "[-1.0]"])))
        kw["direction"] = m.pick("direction", st.one_of(st.just(OMIT), OMEGA), H_VECTOR)
        args = []
    else:
        args = [m.pick("omega", omega_code(1e-2, 10.0), st.one_of(H_VECTOR, st.just("[0.0, 0.0, 0.0]")))]
    return args, kw


AB_NAMES = ["array", "errors", "omega", "rates", "direction", "estimator", "dt", "n_directions"]


@entry("allan_budget", 2.0)
def _s_allan_budget(draw):
    m = Mode(draw, AB_NAMES)
    args, kw = _allan_budget_kwargs(draw, m)
    return make_call("allan_budget", "eb.allan_budget",
                     [m.pick("array", ARRAY, H_ARRAY), m.pick("errors", NOISE_ERRORS, H_NOISE_ERRORS)] + args, kw,
                     m.valid)


@st.composite
def allan_budget_code(draw, n_directions_max=20):
    """(args, kwargs) texts of a valid allan_budget call (rates or omega, a few directions)."""
    arr, err = draw(ARRAY), draw(NOISE_ERRORS)
    kw = {"n_directions": repr(draw(st.integers(1, n_directions_max)))}
    if draw(st.booleans()):
        return [arr, err, draw(omega_code(1e-2, 10.0))], kw
    kw["rates"] = py_repr(draw(st.lists(logu(1e-2, 10.0), min_size=1, max_size=3)))
    return [arr, err], kw


ALLAN_BUDGET = allan_budget_code()
OVER = st.sampled_from(["'given'", "'worst'", "'mean'", OMIT])
H_OVER = st.sampled_from(["'best'", "'Worst'", "None", "0", "''", "['worst']"])
AB_WHICH = st.sampled_from(["'total'", "'axis'", "0", "1", "2", OMIT])
TAU = st.one_of(code_of(logu(1e-3, 1e6)), st.lists(logu(1e-3, 1e6), min_size=1, max_size=8).map(py_repr),
                st.just("np.logspace(-1, 5, 13)"))
H_TAU = st.one_of(H_VECTOR, st.sampled_from(["[]", "[0.0]", "[-1.0]", "[[1.0, 2.0]]", "np.array([1e308, 1e-308])",
                                             "[1e300]", "[5e-324]"]))


@entry("AllanBudget", 2.0)
def _s_allan_budget_methods(draw):
    """A valid budget, then one of its queries with fuzzed arguments."""
    meth = draw(st.sampled_from(["avar", "adev", "dominant", "datasheet", "datasheet", "taus", "sample_rms", "keys"]))
    names = {"avar": ["tau", "source", "over", "which"], "adev": ["tau", "source", "over", "which"],
             "dominant": ["tau", "over", "which"], "datasheet": ["rate_index", "over", "which", "tau_max"],
             "taus": ["tau_max", "per_decade"], "sample_rms": ["duration"], "keys": []}[meth]
    m = Mode(draw, names)
    pools = {
        "tau": (TAU, H_TAU),
        "source": (st.sampled_from([OMIT, "None", "'noise'", "'bias'", "'white'", "'flicker'", "'bias_instability'",
                                    "'quantisation'", "'bias:ramp'", "'gauss_markov'"]),
                   st.sampled_from(["'nope'", "3", "''", "['noise']", "b'noise'"])),
        "over": (OVER, H_OVER),
        "which": (AB_WHICH if meth != "datasheet" else st.sampled_from(["'axis'", "'total'", OMIT]),
                  st.one_of(H_WHICH, st.just("0") if meth == "datasheet" else st.just("3"))),
        "rate_index": (st.sampled_from([OMIT, "0"]), st.one_of(H_INT, st.just("5"))),
        "tau_max": (st.one_of(st.just(OMIT), code_of(logu(10.0, 1e7))),
                    st.one_of(H_SCALAR, st.sampled_from(["1e-3", "0.25", "1e300"]))),
        "per_decade": (st.one_of(st.just(OMIT), st.integers(1, 50).map(repr)), st.one_of(H_INT, st.just("10**6"))),
        "duration": (st.one_of(st.just(OMIT), st.just("None"), code_of(logu(1.0, 1e7))), H_DURATION),
    }
    args = [m.pick("tau", *pools["tau"])] if "tau" in names else []
    kw = {k: m.pick(k, *pools[k]) for k in names if k != "tau"}
    b_args, b_kw = draw(ALLAN_BUDGET)
    return make_call("AllanBudget", "eb.allan_budget", b_args, b_kw, m.valid, steps=[(meth, args, kw)])


@entry("GyroDatasheet", 0.4)
def _s_gyro_datasheet(draw):
    """A budget's datasheet, and its reading of the minimum (a record: no constructor input is fuzzed)."""
    b_args, b_kw = draw(ALLAN_BUDGET)
    return make_call("GyroDatasheet", "eb.allan_budget", b_args, b_kw, True,
                     steps=[("datasheet", [], {"over": draw(OVER),
                                               "which": draw(st.sampled_from(["'axis'", "'total'", OMIT]))})])


@entry("datasheet_text", 0.8)
def _s_datasheet_text(draw):
    m = Mode(draw, ["budget", "datasheets", "errors"])
    arr, err = draw(ARRAY), draw(NOISE_ERRORS)
    rates = py_repr(draw(st.lists(logu(1e-2, 10.0), min_size=1, max_size=3)))
    b = f"eb.allan_budget({arr}, {err}, rates={rates}, n_directions={draw(st.integers(1, 12))})"
    over = draw(st.sampled_from(["'given'", "'worst'", "'mean'"]))
    ds = f"[{b}.datasheet(i, over={over}) for i in range(len({rates}))]"
    return make_call("datasheet_text", "eb.datasheet_text",
                     [m.pick("budget", st.just(b), st.sampled_from(["None", "'x'", "{}", "eb.Array.paper(1.0)",
                                                                     "eb.budget(eb.Array.paper(1.0), [1, 0, 0], "
                                                                     "eb.SensorErrors.paper())"])),
                      m.pick("datasheets", st.just(ds), st.sampled_from(["None", "[]", "[None]", "3", "'ds'",
                                                                          f"{b}.datasheet()", "[{}]"])),
                      m.pick("errors", st.just(err), st.sampled_from(["None", "'paper'", "{}", "1e-5"]))], {},
                     m.valid)


@entry("trajectory_allan", 1.5)
def _s_trajectory_allan(draw):
    m = Mode(draw, ["array", "motion", "errors", "duration", "dt", "estimator", "seed", "taus", "chunk"])
    duration, dt = draw(run_length())
    return make_call("trajectory_allan", "eb.trajectory_allan",
                     [m.pick("array", ARRAY, H_ARRAY), m.pick("motion", MOTION, H_MOTION),
                      m.pick("errors", NOISE_ERRORS, H_NOISE_ERRORS), m.pick("duration", st.just(duration), H_DURATION),
                      m.pick("dt", st.just(dt), H_DT)],
                     {"estimator": m.pick("estimator", st.one_of(st.just(OMIT), ESTIMATOR), st.one_of(
                         H_STRING, st.just("'ml'"))),
                      "seed": m.pick("seed", SEED, H_SEED),
                      "taus": m.pick("taus", st.sampled_from([OMIT, "'octave'", "'decade'", "[1.0, 2.0]"]),
                                     st.sampled_from(["'x'", "[]", "[0]", "None", "[-1.0]", "'all'"])),
                      "chunk": m.pick("chunk", CHUNK, H_CHUNK)}, m.valid)


KINDS = ["acceleration", "noise_density", "accel_random_walk", "drift_rate", "velocity", "length", "angle", "time",
         "frequency", "dimensionless", "angular_rate", "angle_random_walk", "rate_random_walk", "rate_ramp"]


@entry("to_si", 1.5)
def _s_to_si(draw):
    m = Mode(draw, ["value", "kind", "name", "plain_unit", "minimum", "strictly_positive"])
    kind = draw(st.sampled_from(KINDS))
    units = [u for u in _units_of(kind) if u]
    x = draw(st.one_of(logu(1e-12, 1e6), st.just(0.0), logu(1e-12, 1e6).map(lambda v: -v)))
    valid = st.one_of(st.just(repr(x)), st.sampled_from(units).map(lambda u: repr(f"{x!r} {u}")),
                      st.sampled_from(units).map(lambda u: repr([f"{x!r} {u}", f"{2 * x!r} {u}"])),
                      st.just(f"np.array([{x!r}, 1.0])"), st.just(repr(f"{x!r}")))
    return make_call("to_si", "eb.to_si",
                     [m.pick("value", valid, H_QUANTITY), m.pick("kind", st.just(repr(kind)), st.one_of(
                         H_STRING, st.sampled_from(["'Acceleration'", "'speed'"]))),
                      m.pick("name", st.just("'value'"), st.sampled_from(["None", "3", "b'value'"]))],
                     {"plain_unit": m.pick("plain_unit", st.one_of(st.just(OMIT), st.sampled_from(units).map(repr)),
                                           st.sampled_from(["'furlong'", "3", "''", "'s'", "'m'", "'1/0'"])),
                      "minimum": m.pick("minimum", st.sampled_from([OMIT, "None", "0.0", "-1.0"]),
                                        st.sampled_from(["float('nan')", "'0'", "[0.0]", "float('inf')"])),
                      "strictly_positive": m.pick("strictly_positive", BOOL, H_BOOL)}, m.valid)


@entry("from_si", 1.0)
def _s_from_si(draw):
    m = Mode(draw, ["value", "unit"])
    kind = draw(st.sampled_from(KINDS))
    units = [u for u in _units_of(kind) if u]
    x = draw(st.one_of(logu(1e-15, 1e6), st.just(0.0), logu(1e-12, 1e6).map(lambda v: -v)))
    return make_call("from_si", "eb.from_si",
                     [m.pick("value", st.one_of(st.just(repr(x)), st.just(f"np.array([{x!r}, {2 * x!r}])"),
                                                st.just(f"[{x!r}]")), H_ANY),
                      m.pick("unit", st.sampled_from(units).map(repr), st.one_of(H_STRING, H_QUANTITY))], {}, m.valid)


# ---------------------------------------------------------------------- config files
TOML_HOSTILE = ["nan", "inf", "-inf", "-1", "0", "1e300", "1e-300", "5e-324", "'text'", "true", "false", "[]", "{}",
                "{ a = 1 }", "1979-05-27T07:32:00Z", "9223372036854775807", "-9223372036854775808", "'\u03c9'",
                "[1, 2]", "[[1, 2, 3]]", "'nan'", "\"\\u0000\"", "[nan, 0, 0]", "[1e300, 1e300, 1e300]", "'false'"]


def toml_value(x):
    """TOML text of a Python value (floats as repr; nan and inf as TOML writes them)."""
    if isinstance(x, bool):
        return "true" if x else "false"
    if isinstance(x, int):
        return str(x)
    if isinstance(x, float):
        if math.isnan(x):
            return "nan"
        if math.isinf(x):
            return "inf" if x > 0 else "-inf"
        return repr(x)
    if isinstance(x, str):
        return json.dumps(x, ensure_ascii=False)
    if isinstance(x, (list, tuple)):
        return "[" + ", ".join(toml_value(v) for v in x) + "]"
    raise TypeError(x)


@st.composite
def toml_doc(draw):
    """(text, valid, files): a configuration with fuzzed values; files = extra files under TMP."""
    sections = {}
    files = {}
    hostile = draw(st.sampled_from(["none", "none", "value", "value", "value", "key", "section", "encoding",
                                    "syntax", "file"]))
    if draw(st.integers(0, 4)):
        layout = draw(st.sampled_from(["paper", "tetrahedron", "octahedron", "cube", "nine_single_axis", "triads",
                                       "elements", "file"]))
        size = draw(logu(1e-3, 10.0))
        arr = {"layout": toml_value(layout)}
        if layout in ("paper", "nine_single_axis"):
            arr["l"] = toml_value(size)
        elif layout in ("tetrahedron", "octahedron", "cube"):
            arr["radius"] = toml_value(size)
        elif layout == "triads":
            pos = np.random.default_rng(draw(st.integers(0, 99))).uniform(-size, size, (draw(st.integers(4, 8)), 3))
            arr["positions"] = toml_value([[f6(v) for v in r] for r in pos])
        elif layout == "elements":
            d = ev(f"eb.Array.paper({size!r}).to_dict()")
            arr["positions"] = toml_value([[f6(v) for v in r] for r in d["positions"]])
            arr["directions"] = toml_value(d["directions"])
            arr["nonlinear"] = "false"
        else:
            fmt = draw(st.sampled_from(["toml", "json"]))
            d = ev(f"eb.Array.tetrahedron({size!r}).to_dict()")
            if fmt == "json":
                files["/arr.json"] = json.dumps({k: (v.tolist() if hasattr(v, "tolist") else v)
                                                 for k, v in d.items()}).encode()
                arr["file"] = toml_value("arr.json")
            else:
                files["/arr.toml"] = "\n".join(f"{k} = {toml_value(v.tolist() if hasattr(v, 'tolist') else v)}"
                                               for k, v in d.items()).encode()
                arr["file"] = toml_value("arr.toml")
        sections["array"] = arr
    if draw(st.integers(0, 3)):
        kind = draw(st.sampled_from(["constant", "constant", "random", "paper"]))
        mo = {"kind": toml_value(kind)}
        if kind == "constant" and draw(st.booleans()):
            mo["omega"] = toml_value(ev(draw(OMEGA)))
        else:
            mo["w"] = toml_value(draw(logu(1e-3, 10.0)))
        if kind == "random":
            mo["timescale"] = toml_value(draw(logu(1.0, 1e3)))
            mo["seed"] = str(draw(st.integers(0, 99)))
        if kind == "paper":
            mo["span"] = toml_value(draw(logu(1e3, 1e4)))
        sections["motion"] = mo
    if draw(st.integers(0, 3)):
        se = {}
        for key, strat in (("resolution", logu(1e-9, 1e-2)), ("noise", logu(1e-9, 1e-2)),
                           ("drift_per_day", logu(1e-9, 1e-5)), ("walk", logu(1e-12, 1e-6)),
                           ("position_error", logu(1e-9, 1e-3)), ("misalignment", logu(1e-9, 1e-3)),
                           ("scale_factor", logu(1e-9, 1e-3))):
            if draw(st.integers(0, 3)) == 0:
                se[key] = toml_value(draw(strat))
        if "noise" in se and "resolution" in se:
            del se["resolution"]
        if draw(st.integers(0, 4)) == 0:
            se["drift_direction"] = toml_value(draw(st.sampled_from(["worst", "random", "same"])))
        if draw(st.integers(0, 5)) == 0:
            se["gravity"] = "[0.0, 0.0, -9.81]"
        if draw(st.integers(0, 5)) == 0:
            se["specific_force"] = toml_value(ev(draw(VEC3_SMALL)))
        sections["sensors"] = se
    dt = draw(logu(1e-2, 1.0))
    run = {"duration": toml_value(f6(dt * draw(st.integers(1, 200)))), "dt": toml_value(dt)}
    for key, strat in (("estimator", st.sampled_from(['"rotated"', '"naive"', '"nullspace"'])),
                       ("prior", st.sampled_from(['"self"', '"true"', '"gyro"'])),
                       ("gyro_noise", code_of(logu(1e-9, 1e-1))), ("seed", st.integers(0, 10**6).map(str)),
                       ("chunk", st.integers(1, 5000).map(str))):
        if draw(st.integers(0, 2)) == 0:
            run[key] = draw(strat)
    sections["run"] = run
    valid = hostile == "none"
    if hostile == "value":
        sec = draw(st.sampled_from(sorted(sections)))
        if sections[sec]:
            key = draw(st.sampled_from(sorted(sections[sec])))
            sections[sec][key] = draw(st.sampled_from(TOML_HOSTILE))
    elif hostile == "key":
        sec = draw(st.sampled_from(sorted(sections)))
        sections[sec][draw(st.sampled_from(["bogus", '"\u03c9"', "Duration", "l", "radius", "file", "omega",
                                             "seed", '"a b"', "chunk"]))] = draw(st.sampled_from(["1", "'x'", "1.5"]))
    elif hostile == "file":
        sections["array"] = {"layout": '"file"', "file": toml_value(draw(st.sampled_from(
            ["/dev/null", ".", "missing.toml", "arr.bin", "fixed/file", "fixed/big.toml", "../" * 40 + "etc"]
            + (["/dev/zero", "fixed/fifo"] if FULL else []))))}
        files["/arr.bin"] = b"\xff\xfe\x00garbage\x00" * 10
    lines = []
    if hostile == "section":
        lines += [draw(st.sampled_from(["[bogus]\nx = 1", "array = 3", "[Run]\ndt = 0.25", "[run.sub]\nx = 1",
                                        "[[run]]\ndt = 1.0", "[\u03c9]\na = 1"]))]
    for sec, table in sections.items():
        if hostile == "section" and (f"[{sec}]" in lines[0] or lines[0].startswith(sec + " ")):
            continue
        lines.append(f"[{sec}]")
        lines += [f"{k} = {v}" for k, v in table.items()]
    text = "\n".join(lines) + "\n"
    data = text.encode("utf-8")
    if hostile == "encoding":
        enc = draw(st.sampled_from(["utf-16", "utf-8-sig", "latin-1", "garbage", "utf-32", "nul"]))
        if enc == "garbage":
            data = bytes(draw(st.lists(st.integers(0, 255), min_size=1, max_size=64)))
        elif enc == "nul":
            data = data[:len(data) // 2] + b"\x00" + data[len(data) // 2:]
        elif enc == "latin-1":
            data = ("# \u00e9t\u00e9 \u00b5\n" + text).encode("latin-1")
        else:
            data = ("# \u03c9\n" + text).encode(enc)
    elif hostile == "syntax":
        cut = draw(st.integers(1, max(1, len(data) - 1)))
        data = draw(st.sampled_from([data[:cut], data + b"[run]\ndt = 1\n", data.replace(b"=", b":", 1),
                                     data + b"x = 1\nx = 2\n", b"", b"\xef\xbb\xbf" + data]))
    return data, valid, files


def _config_overrides(draw, m):
    return m.pick("overrides", st.sampled_from([OMIT, "None", "{}", "{'duration': 1.0, 'dt': 0.25}", "{'seed': 3}",
                                                "{'estimator': 'naive', 'prior': 'true'}", "{'duration': None}"]),
                  st.sampled_from(["{'duration': float('nan')}", "{'dt': -1.0}", "{'seed': -1}", "{'estimator': 'x'}",
                                   "{'bogus': 1}", "'duration=1'", "[('dt', 1.0)]", "{'chunk': 0}",
                                   "{'duration': 1e12}", "{'dt': 5e-324}", "{'prior': 3}", "{'gyro_noise': 'x'}"]))


@entry("load_config", 2.5)
def _s_load_config(draw):
    m = Mode(draw, ["path", "overrides"])
    data, valid, files = draw(toml_doc())
    files = dict(files)
    files["/cfg.toml"] = data
    return make_call("load_config", "eb.load_config",
                     [m.pick("path", st.just("TMP + '/cfg.toml'"), st.sampled_from(
                         ["TMP + '/missing.toml'", "TMP", "3", "b'cfg.toml'", "''", "TMP + '/fixed/big.toml'",
                          "'/dev/null'"] + (["TMP + '/fixed/fifo'", "'/dev/zero'"] if FULL else [])))],
                     {"overrides": _config_overrides(draw, m)}, m.valid and valid, files=files,
                     extra_names=("config",))


@entry("RunConfig.simulate", 2.0)
def _s_config_simulate(draw):
    data, valid, files = draw(toml_doc())
    files = dict(files)
    files["/cfg.toml"] = data
    m = Mode(draw, ["progress"], valid_weight=8)
    return make_call("RunConfig.simulate", "eb.load_config", ["TMP + '/cfg.toml'"], {}, m.valid and valid,
                     steps=[("simulate", [], {"progress": m.pick("progress", st.sampled_from([OMIT, "False"]), H_BOOL)}
                             if "progress" in m.hostile else {})],
                     files=files, extra_names=("config",))


_SWEEP_OK = """[sweep]\ntask = "budget"\n[[axis]]\nkey = "motion.w"\nvalues = [0.5, 1.0]\n"""
_SWEEP_DOCS = [
    _SWEEP_OK,
    _SWEEP_OK.replace('"budget"', '"nothing"'),
    _SWEEP_OK.replace("motion.w", "motion.foo"),
    _SWEEP_OK.replace("[0.5, 1.0]", "[]"),
    _SWEEP_OK.replace("[0.5, 1.0]", "[0.5, -1.0]"),
    _SWEEP_OK.replace("[0.5, 1.0]", "['x', 1.0]"),
    _SWEEP_OK.replace("[0.5, 1.0]", "[1e400]"),
    _SWEEP_OK.replace('task = "budget"', 'task = "budget"\nsampling = "sobol"\npoints = 0'),
    _SWEEP_OK.replace('task = "budget"', 'task = "budget"\nseed = -1'),
    _SWEEP_OK.replace('key = "motion.w"', 'key = "w"'),
    _SWEEP_OK + "[bogus]\nx = 1\n",
    "[sweep]\ntask = 'budget'\n",
    "not toml [",
    _SWEEP_OK.replace('task = "budget"', 'task = "budget"\nsampling = "random"\npoints = 3').replace(
        "values = [0.5, 1.0]", "lo = 0.1\nhi = 1e400"),
]


@entry("load_sweep", 1.0)
def _s_load_sweep(draw):
    doc = draw(st.sampled_from(_SWEEP_DOCS))
    m = Mode(draw, ["path"])
    path = m.pick("path", st.just("TMP + '/sweep.toml'"),
                  st.sampled_from(["TMP + '/missing.toml'", "TMP", "3", "''", "'/dev/null'"]))
    return make_call("load_sweep", "eb.load_sweep", [path], {}, m.valid and doc == _SWEEP_OK,
                     files={"/sweep.toml": doc.encode()}, extra_names=("sweep",))


@entry("load", 1.0)
def _s_load(draw):
    # the result files a fuzz can write are text: a corrupt NetCDF, CSV that is not numbers, no file at all
    files = {"/bad.nc": b"not a netcdf file", "/bad.csv": b"a,b\nc,d\n", "/run.txt": b"x"}
    path = draw(st.sampled_from(["TMP + '/bad.nc'", "TMP + '/bad.csv'", "TMP + '/run.txt'", "TMP + '/missing.nc'",
                                 "TMP + '/missing.zarr'", "TMP", "3", "None", "b'x.nc'", "''"]))
    return make_call("load", "eb.load", [path], {}, False, files=files)


# ============================================ entry points added since the first hardening issue (issue 24)
_BEFORE_24 = set(ENTRIES)  #: the entries of the first hardening issue's fuzz


def mod(name):
    """Source text of a submodule that ``eb.<name>`` does not reach (``__import__`` keeps reproducers standalone)."""
    return f"__import__({name!r}, fromlist=['_'])"


PROTOCOL = mod("errbudget.estimation.protocol")
FUSION = mod("errbudget.estimation.fusion")
NOISE = mod("errbudget.model.noise")
UNITS = mod("errbudget.units")
RESULTS = mod("errbudget.results")
ASSESSMENT = mod("errbudget.experiments.assessment")
FRAMES = mod("errbudget.analysis.frames")
ALLAN_BUDGET_MOD = mod("errbudget.analysis.allan_budget")
REPORT_DATASHEET = mod("errbudget.report.datasheet")
CONFIG = mod("errbudget.config")
WORKFLOWS = mod("errbudget.workflows")
SWEEPS = mod("errbudget.sweeps")

#: |omega| at the edges (rad/s): accepted by the API, so each must give a clean result or a clean error
EXTREME_RATES = [1e-12, 1e-9, 1e-6, 1e5, 1e7, 1e9]
H_OMEGA_EXTREME = st.builds(lambda w, d: py_repr([f6(w * x) for x in d]), st.sampled_from(EXTREME_RATES),
                            st.sampled_from([(1.0, 0.0, 0.0), (0.57735, 0.57735, 0.57735), (0.0, -0.6, 0.8)]))
#: unit strings pint may or may not take, for every function that reads a unit
ODD_UNITS = ["'ab'", "'1e-400 ug'", "'ug**1e9'", "'m/s^2/0'", "'furlong/fortnight'", "'degC'", "'delta_degC'",
             "'dimensionless'", "'%'", "'ppm'", "'1/0'", "'m**0.5'", "'√Hz'", "'Hz^-0.5'", "'ug/√Hz/√Hz'",
             "'__class__'", "'m; import os'", "'(ug'", "'ug)'", "'e'", "'pi'", "'inf ug'", "'nan'", "'1e400'",
             "'0 ug'", "'x' * 1000", "'g' * 50", "'ug ' * 100", "'planck_length'", "'bit'", "'dB'", "'ln10'",
             "'m' * 300", "'1e308 g'", "'-1 ug'", "'ug/sqrt(-Hz)'", "'ug^(1/3)'", "'gal'", "'mGal'", "'kph'",
             "'rpm'", "'turn/s'", "'deg/hr'", "'°/h'", "'µrad/s'", "'mrad'", "'arcsec'", "'c'", "'year'"]
H_UNIT = st.one_of(st.sampled_from(ODD_UNITS), H_STRING)


# ------------------------------------------------------------- static errors: turn-on bias, periodic terms
@st.composite
def static_errors_code(draw, with_noise=True, gravity=None):
    """SensorErrors with static errors (turn-on bias or bias repeatability, position, misalignment, scale
    factor) and, mostly, gravity (their periodic terms at a constant rotation); white noise mostly too."""
    kw = {}
    if with_noise and draw(st.integers(0, 3)):
        kw["noise"] = repr(draw(logu(1e-8, 1e-3)))
    key = draw(st.sampled_from(["turn_on_bias", "turn_on_bias", "bias_repeatability", None]))
    if key is not None:
        kw[key] = draw(quantity_code("acceleration", 1e-7, 1e-1, arrays=False))
    for k in ("position_error", "misalignment", "scale_factor"):
        if draw(st.integers(0, 2)) == 0:
            kw[k] = repr(draw(logu(1e-9, 1e-3)))
    if not [k for k in kw if k != "noise"]:
        kw["turn_on_bias"] = repr(draw(logu(1e-7, 1e-1)))
    g = draw(st.sampled_from(["[0.0, 0.0, -9.81]", "[0.0, 9.80665, 0.0]", "[1.0, -2.0, 9.5]", None])) \
        if gravity is None else gravity
    if g:
        kw["gravity"] = g
    if draw(st.integers(0, 5)) == 0:
        kw["specific_force"] = draw(VEC3_SMALL)
    return "eb.SensorErrors(" + ", ".join(f"{k}={v}" for k, v in kw.items()) + ")"


STATIC_ERRORS = static_errors_code()
H_STATIC = st.sampled_from(["1e300", "-1e-3", "float('inf')", "np.full((2, 3), 1e-3)", "[1e-3, float('nan')]",
                            "True", "'1.2 mg' * 3", "'1.2 mg/s'", "'-1 mg'", "np.full(7, 1e-3)", "np.full(12, 1e60)",
                            "[[1e-3]]", "10**400", "'1e400 ug'", "1e49", "np.zeros(0)", "{}", "['1 mg', '2 mg']"])


@entry("AtomHead", 0.6)
def _s_atom_head(draw):
    """An atom head's specification: its steps (sigma, contrast, a cycle's check) on a valid one."""
    names = ["T", "tau", "species", "dead_time", "atoms", "contrast", "temperature", "hybrid_gain"]
    m = Mode(draw, names)
    kw = {"T": m.pick("T", code_of(logu(1e-3, 0.2)), st.one_of(H_SCALAR, st.sampled_from(["0.0", "-0.01"]))),
          "tau": m.pick("tau", st.one_of(st.just(OMIT), code_of(logu(1e-7, 1e-4))), H_SCALAR),
          "species": m.pick("species", st.sampled_from([OMIT, "'Rb87'", "'Cs133'"]),
                            st.sampled_from(["'K39'", "'rb87'", "3", "None", "''"])),
          "dead_time": m.pick("dead_time", st.one_of(st.just(OMIT), code_of(logu(1e-3, 2.0))),
                              st.one_of(H_SCALAR, st.just("-1e-3"))),
          "atoms": m.pick("atoms", st.one_of(st.just(OMIT), code_of(logu(1e2, 1e8))),
                          st.one_of(H_SCALAR, st.just("-5.0"))),
          "contrast": m.pick("contrast", st.one_of(st.just(OMIT), code_of(logu(0.01, 1.0))),
                             st.sampled_from(["0.0", "1.5", "-0.2", "float('nan')", "'0.5'"])),
          "temperature": m.pick("temperature", st.one_of(st.just(OMIT), code_of(logu(1e-9, 1e-4))),
                                st.one_of(H_SCALAR, st.just("-1e-6"))),
          "hybrid_gain": m.pick("hybrid_gain", st.one_of(st.just(OMIT), code_of(logu(0.01, 1.0))),
                                st.sampled_from(["0.0", "1.5", "-1.0", "None"]))}
    steps = [("sigma", [], {}), ("contrast_at", ["np.array([0.01, 0.02, 0.03])", "np.eye(3)"], {})]
    return make_call("AtomHead", "eb.AtomHead", [], kw, m.valid, steps=steps)


@entry("SensorErrors/static", 1.0)
def _s_sensor_static(draw):
    """turn_on_bias / bias_repeatability (an rms or one offset per element) with the other static errors."""
    m = Mode(draw, ["turn_on_bias", "bias_repeatability", "both", "gravity", "position_error"])
    kw = ev_kw(draw(static_errors_code()))
    for key in ("turn_on_bias", "bias_repeatability"):
        if key in m.hostile:
            kw.pop("turn_on_bias", None)
            kw.pop("bias_repeatability", None)
            kw[key] = draw(st.one_of(H_STATIC, H_QUANTITY))
    if "both" in m.hostile:
        kw["turn_on_bias"], kw["bias_repeatability"] = "1e-3", "'1.2 mg'"
    elif draw(st.integers(0, 3)) == 0 and "turn_on_bias" not in m.hostile and "bias_repeatability" not in m.hostile:
        kw.pop("bias_repeatability", None)
        kw["turn_on_bias"] = (f"{draw(logu(1e-6, 1e-1))!r} * "
                              f"np.random.default_rng({draw(st.integers(0, 9))}).normal(size=12)")
    if "gravity" in m.hostile:
        kw["gravity"] = draw(st.one_of(H_VECTOR, st.just("[0.0, 0.0, 1e200]")))
    if "position_error" in m.hostile:
        kw["position_error"] = draw(st.one_of(H_SCALAR, st.just("1e200")))
    return make_call("SensorErrors/static", "eb.SensorErrors", [], kw, m.valid)


@st.composite
def static_budget_code(draw, n_directions_max=12):
    """(args, kwargs) texts of a valid allan_budget call with static errors (constant offsets, periodic terms)."""
    arr = draw(ARRAY)
    err = draw(st.one_of(STATIC_ERRORS, STATIC_ERRORS, NOISE_ERRORS))
    kw = {"n_directions": repr(draw(st.integers(1, n_directions_max)))}
    if draw(st.booleans()):
        kw["dt"] = repr(draw(logu(1e-3, 1.0)))
    if draw(st.integers(0, 2)) == 0:
        kw["duration"] = repr(draw(logu(1.0, 1e6)))
    if draw(st.integers(0, 2)) == 0:
        kw["seed"] = repr(draw(st.integers(0, 999)))
    if draw(st.booleans()):
        return [arr, err, draw(omega_code(1e-2, 10.0))], kw
    kw["rates"] = py_repr(draw(st.lists(logu(1e-2, 10.0), min_size=1, max_size=3)))
    return [arr, err], kw


STATIC_BUDGET = static_budget_code()


@entry("allan_budget/static", 1.5)
def _s_allan_budget_static(draw):
    """allan_budget with static errors under gravity (periodic terms), duration and seed, at extreme rates."""
    m = Mode(draw, AB_NAMES + ["duration", "seed", "turn_on_bias"])
    args, kw = _allan_budget_kwargs(draw, m)
    err = draw(STATIC_ERRORS)
    if "turn_on_bias" in m.hostile:
        e = ev_kw(err)
        e.pop("bias_repeatability", None)
        e["turn_on_bias"] = draw(st.sampled_from(["1e49", "1e40", "1e20", "1e12", "'1e6 g'", "1e-300", "5e-324"]))
        err = "eb.SensorErrors(" + ", ".join(f"{k}={v}" for k, v in e.items()) + ")"
    if "omega" in m.hostile and args and draw(st.booleans()):
        args = [draw(H_OMEGA_EXTREME)]
    kw["duration"] = m.pick("duration", st.one_of(st.just(OMIT), code_of(logu(1.0, 1e7))), H_DURATION)
    kw["seed"] = m.pick("seed", st.one_of(st.just(OMIT), st.integers(0, 2**32).map(repr)), H_SEED)
    return make_call("allan_budget/static", "eb.allan_budget",
                     [m.pick("array", ARRAY, H_ARRAY), m.pick("errors", st.just(err), H_NOISE_ERRORS)] + args, kw,
                     m.valid)


@entry("AllanBudget/static", 1.5)
def _s_allan_budget_static_methods(draw):
    """A budget with static errors, then one of its queries: offsets, validity, dominant, avar of a periodic term."""
    meth = draw(st.sampled_from(["validity", "validity", "dominant", "dominant", "avar", "adev", "sample_rms",
                                 "datasheet", "taus", "keys"]))
    names = {"validity": ["rate_index"], "dominant": ["tau", "over", "which"],
             "avar": ["tau", "source", "over", "which"],
             "adev": ["tau", "source", "over", "which"], "sample_rms": ["duration"],
             "datasheet": ["rate_index", "over", "which", "tau_max"], "taus": ["tau_max", "per_decade"],
             "keys": []}[meth]
    m = Mode(draw, names)
    b_args, b_kw = draw(STATIC_BUDGET)
    pools = {
        "tau": (TAU, st.one_of(H_TAU, st.sampled_from(["[1e20]", "[1e21]", "np.logspace(-12, 20, 9)"]))),
        "source": (st.sampled_from([OMIT, "None", "'turn_on_bias:periodic'", "'position_error:periodic'",
                                    "'misalignment:periodic'", "'scale_factor:periodic'", "'noise'"]),
                   st.sampled_from(["'nope'", "'turn_on_bias'", "':periodic'", "3", "['noise']"])),
        "over": (OVER, H_OVER),
        "which": (AB_WHICH if meth != "datasheet" else st.sampled_from(["'axis'", "'total'", OMIT]),
                  st.one_of(H_WHICH, st.just("0") if meth == "datasheet" else st.just("3"))),
        "rate_index": (st.just("0"), st.one_of(H_INT, st.just("5"))),
        "tau_max": (st.one_of(st.just(OMIT), code_of(logu(10.0, 1e7))), st.one_of(H_SCALAR, st.just("1e300"))),
        "per_decade": (st.one_of(st.just(OMIT), st.integers(1, 50).map(repr)), H_INT),
        "duration": (st.one_of(st.just(OMIT), st.just("None"), code_of(logu(1.0, 1e7))), H_DURATION),
    }
    args = [m.pick("tau", *pools["tau"])] if "tau" in names else []
    if meth == "validity":
        args = [m.pick("rate_index", *pools["rate_index"])]
    kw = {k: m.pick(k, *pools[k]) for k in names
          if k != "tau" and not (meth == "validity" and k == "rate_index")}
    return make_call("AllanBudget/static", "eb.allan_budget", b_args, b_kw, m.valid, steps=[(meth, args, kw)])


@entry("GyroDatasheet/static", 0.8)
def _s_gyro_datasheet_static(draw):
    """The datasheet of a budget with static errors: periodic, constant_bias, offsets, sample_error, validity,
    floor_from (its fields, checked finite where numbers)."""
    b_args, b_kw = draw(STATIC_BUDGET)
    return make_call("GyroDatasheet/static", "eb.allan_budget", b_args, b_kw, True,
                     steps=[("datasheet", [], {"over": draw(OVER),
                                               "which": draw(st.sampled_from(["'axis'", "'total'", OMIT])),
                                               "tau_max": draw(st.one_of(st.just(OMIT),
                                                                         code_of(logu(10.0, 1e7))))})])


@entry("datasheet_dict", 0.6)
def _s_datasheet_dict(draw):
    m = Mode(draw, ["budget", "datasheets", "errors", "defaults"])
    arr, err = draw(ARRAY), draw(st.one_of(STATIC_ERRORS, NOISE_ERRORS))
    rates = py_repr(draw(st.lists(logu(1e-2, 10.0), min_size=1, max_size=3)))
    b = f"eb.allan_budget({arr}, {err}, rates={rates}, n_directions={draw(st.integers(1, 8))})"
    ds = f"[{b}.datasheet(i) for i in range(len({rates}))]"
    return make_call("datasheet_dict", f"{REPORT_DATASHEET}.datasheet_dict",
                     [m.pick("budget", st.just(b), st.sampled_from(["None", "'x'", "eb.Array.paper(1.0)"])),
                      m.pick("datasheets", st.just(ds), st.sampled_from(["None", "[]", "[None]", "'ds'", "[{}]"])),
                      m.pick("errors", st.just(err), st.sampled_from(["None", "'paper'", "1e-5"]))],
                     {"defaults": m.pick("defaults", st.sampled_from([OMIT, "()", "['[run] dt = 0.25 s']"]),
                                         st.sampled_from(["3", "None", "[1, 2]", "'[run] dt'", "[None]"]))},
                     m.valid)


@entry("compare_with_run", 0.8)
def _s_compare_with_run(draw):
    """A budget against a simulated run's Allan deviation (same array, errors, rotation and dt)."""
    m = Mode(draw, ["budget", "adev", "which", "ci", "min_edf", "rate_index"])
    arr, err = draw(ARRAY), draw(st.one_of(NOISE_ERRORS, STATIC_ERRORS))
    w = draw(omega_code(1e-1, 10.0))
    dt = draw(logu(1e-2, 1.0))
    n = draw(st.integers(32, 400))
    b = f"eb.allan_budget({arr}, {err}, {w}, dt={dt!r}, n_directions=4)"
    run = (f"eb.simulate({arr}, eb.ConstantRotation({w}), {err}, duration={f6(n * dt)!r}, dt={dt!r}, "
           f"seed={draw(st.integers(0, 99))}, progress=False)")
    adev = f"eb.oadev((lambda r: r.omega_hat - r.omega)({run}), {dt!r})"
    return make_call("compare_with_run", f"{ALLAN_BUDGET_MOD}.compare_with_run",
                     [m.pick("budget", st.just(b), st.sampled_from([
                         "None", "'x'", "eb.Array.paper(1.0)", f"eb.budget({arr}, {w}, eb.SensorErrors.paper())"])),
                      m.pick("adev", st.just(adev), st.sampled_from(["None", "eb.oadev(np.zeros((16, 3)), 1.0)",
                                                                     f"eb.oadev(np.ones((64, 1)), {dt!r})",
                                                                     f"eb.oadev(1e-300 * np.ones((64, 3)), {dt!r})",
                                                                     "np.ones(5)"]))],
                     {"which": m.pick("which", st.sampled_from(["'total'", "0", "1", "2", OMIT]), H_WHICH),
                      "ci": m.pick("ci", st.sampled_from([OMIT, "0.9", "0.99", "0.5"]),
                                   st.sampled_from(["'x'", "0", "1", "1.5", "-0.5", "float('nan')", "None", "[0.5]",
                                                    "'0.9'", "1e-300"])),
                      "min_edf": m.pick("min_edf", st.sampled_from([OMIT, "1.0", "10.0", "0.0"]), H_SCALAR),
                      "rate_index": m.pick("rate_index", st.sampled_from([OMIT, "0"]), H_INT)}, m.valid)


# ------------------------------------------------------------------------------- the unit noise processes
@st.composite
def _tau_for(draw, dt):
    """Averaging times: any (dt None) or multiples m dt, m 1..1e6."""
    if dt is None:
        return draw(TAU)
    ms = draw(st.lists(st.integers(0, 6).map(lambda e: 10 ** e), min_size=1, max_size=6, unique=True))
    return f"np.array({sorted(ms)!r}) * {dt!r}"


H_TAU_EXTREME = st.one_of(H_TAU, st.sampled_from(["[5e-324]", "[1e-300]", "[1e300]", "[1e20]", "np.array([1e308])",
                                                  "[1e-12, 1e12]", "np.logspace(-300, 300, 7)"]))
H_DT_EXTREME = st.one_of(H_DT, st.sampled_from(["5e-324", "1e-300", "1e-200", "1e300", "1e200", "1e-12", "1e12"]))
H_N = st.one_of(H_INT, st.sampled_from(["10**15", "1e15", "10**9", "10**10", "2**62", "10**7"]))
H_RNG = st.sampled_from(["0", "None", "np.random.RandomState(0)", "'rng'", "np.random.default_rng", "[1]"])
H_SCALE = st.one_of(H_VECTOR, st.sampled_from(["-1.0", "1e300", "np.full(3, 1e300)", "np.ones((2, 2))", "[]"]))


def _noise_entry(name, ctor, ctor_valid, ctor_hostile, extra_meths=()):
    """An entry for one unit process: built with fuzzed parameters, then avar/adev/sample/second_moment or one
    of ``extra_meths`` (method -> its argument names) at extreme tau, dt, n."""

    @entry(f"noise.{name}", 0.8)
    def _s(draw):
        meths = ["avar", "avar", "adev", "sample", "sample", "second_moment"] + [e[0] for e in extra_meths]
        meth = draw(st.sampled_from(meths))
        extra = dict(extra_meths)
        params = {"avar": ["tau", "dt"], "adev": ["tau", "dt"], "sample": ["scale", "dt", "n", "rng", "chunk"],
                  "second_moment": ["t", "dt"], **extra}[meth]
        m = Mode(draw, list(params) + list(ctor_valid))
        ckw = {k: m.pick(k, ctor_valid[k], ctor_hostile[k]) for k in ctor_valid}
        dt_valid = st.one_of(st.just(OMIT), code_of(logu(1e-3, 1.0))) if meth in ("avar", "adev", "second_moment",
                                                                                   "envelope", "deviation") \
            else code_of(logu(1e-3, 1.0))
        dt = m.pick("dt", dt_valid, H_DT_EXTREME) if "dt" in params else OMIT
        dt_v = None if dt is OMIT or "dt" in m.hostile else ev(dt)
        n = draw(st.integers(1, 2000))
        pools = {"tau": (_tau_for(dt_v), H_TAU_EXTREME),
                 "scale": (st.one_of(code_of(logu(1e-9, 1e-2)), st.lists(logu(1e-9, 1e-2), min_size=1, max_size=3)
                                     .map(py_repr)), H_SCALE),
                 "n": (st.just(repr(n)), H_N),  # (a hostile n without chunk: a chunked loop of 1e15 samples only
                 # runs into the time limit, the same root cause as the one allocation)
                 "rng": (st.integers(0, 999).map(lambda s: f"np.random.default_rng({s})"), H_RNG),
                 "chunk": (st.one_of(st.just(OMIT), st.integers(1, n).map(repr)), H_CHUNK),
                 "t": (st.one_of(st.just(OMIT), code_of(logu(1e-3, 1e6))), H_TAU_EXTREME),
                 "q": (code_of(logu(1e-9, 1e-2)), H_SCALAR)}
        args = [m.pick(p, *pools[p]) for p in params if p not in ("dt", "chunk", "t")]
        kw = {}
        if "dt" in params:
            if meth == "sample":
                args.insert(1, dt)
            else:
                kw["dt"] = dt
        if "chunk" in params and "n" not in m.hostile:
            kw["chunk"] = m.pick("chunk", *pools["chunk"])
        if "t" in params:
            kw["t"] = m.pick("t", *pools["t"])
        if meth == "sample" and dt is OMIT:
            args.insert(1, "0.25")
        valid = m.valid and not (name == "Periodic" and meth == "sample" and ckw.get("omega", "").startswith("["))
        if meth == "ieee_q":
            return make_call(f"noise.{name}", f"{ctor}.ieee_q", args, {}, m.valid)
        return make_call(f"noise.{name}", ctor, [], ckw, valid, steps=[(meth, args, kw)],
                         extra_names=("scale", "dt", "n", "rng", "tau", "chunk", "t"))


H_TC = st.one_of(H_SCALAR, st.sampled_from(["1e-300", "1e300", "5e-324", "1e-12", "1e12", "'1 h'", "'-1 s'"]))
_noise_entry("White", f"{NOISE}.White", {}, {})
_noise_entry("RandomWalk", f"{NOISE}.RandomWalkProcess", {}, {})
_noise_entry("Ramp", f"{NOISE}.Ramp", {}, {})
_noise_entry("Quantisation", f"{NOISE}.QuantisationProcess", {}, {}, [("ieee_q", ["q"])])
_noise_entry("GaussMarkov", f"{NOISE}.GaussMarkovProcess", {"tc": code_of(logu(1e-2, 1e6))}, {"tc": H_TC})
_noise_entry("Periodic", f"{NOISE}.Periodic",
             {"omega": st.one_of(code_of(logu(1e-3, 1e3)), st.lists(logu(1e-3, 1e3), min_size=1, max_size=3)
                                 .map(py_repr))},
             {"omega": st.one_of(H_VECTOR, st.sampled_from(["[1e-12]", "1e9", "1e300", "5e-324", "0", "-1.0",
                                                            "np.ones((2, 2))", "[1.0, float('nan')]"]))},
             [("envelope", ["tau", "dt"])])
_noise_entry("Flicker", f"{NOISE}.Flicker",
             {"tau_min": st.sampled_from([OMIT, "1.0", "0.5", "10.0"]), "tau_max": st.sampled_from([OMIT, "1e5", "1e4",
                                                                                                      "1e3"]),
              "per_decade": st.sampled_from([OMIT, "1", "2", "3"])},
             {"tau_min": st.one_of(H_SCALAR, st.sampled_from(["1e-300", "1e-12", "1e6"])),
              "tau_max": st.one_of(H_SCALAR, st.sampled_from(["1e300", "1e40", "1e31"])),
              "per_decade": st.one_of(H_INT, st.sampled_from(["1000", "10**6"]))},
             [("ideal_avar", ["tau"]), ("deviation", ["tau", "dt"])])


@entry("noise.gauss_markov_avar", 0.4)
def _s_gm_avar(draw):
    m = Mode(draw, ["tau", "tc", "dt"])
    dt = m.pick("dt", st.one_of(st.just(OMIT), code_of(logu(1e-3, 1.0))), H_DT_EXTREME)
    return make_call("noise.gauss_markov_avar", f"{NOISE}.gauss_markov_avar",
                     [m.pick("tau", _tau_for(None if dt is OMIT or "dt" in m.hostile else ev(dt)), H_TAU_EXTREME),
                      m.pick("tc", code_of(logu(1e-2, 1e6)), H_TC)], {"dt": dt}, m.valid)


@entry("noise.avar_from_autocovariance", 0.3)
def _s_avar_acov(draw):
    m = Mode(draw, ["acov", "m"])
    k = draw(st.integers(1, 40))
    return make_call("noise.avar_from_autocovariance", f"{NOISE}.avar_from_autocovariance",
                     [m.pick("acov", st.just(f"np.exp(-np.arange({2 * k + 2}) / {draw(logu(0.5, 50.0))!r})"),
                             st.one_of(H_VECTOR, st.sampled_from(["np.ones(2)", "np.full(100, 1e300)",
                                                                  "np.full(100, np.nan)"]))),
                      m.pick("m", st.lists(st.integers(1, k), min_size=1, max_size=4).map(py_repr),
                             st.one_of(H_VECTOR, st.sampled_from(["[0]", "[1.5]", "[10**9]", "[-1]"])))], {}, m.valid)


# ------------------------------------------------------------------------------------ the gyroscope
GYRO_FIGS = ["arw", "bias_instability", "rate_random_walk", "drift", "bias"]
GYRO_VALID = {"arw": logu(1e-7, 1e-2), "bias_instability": logu(1e-8, 1e-3), "rate_random_walk": logu(1e-10, 1e-4),
              "drift": logu(1e-12, 1e-6), "bias": logu(1e-8, 1e-3)}
H_GYRO = st.one_of(H_SCALAR, st.sampled_from(["1e300", "1e200", "1e154", "'1 deg/h'", "1e49"]))


def _gyro_kwargs(draw, m):
    kw = {}
    for k in GYRO_FIGS:
        if k in m.hostile:
            kw[k] = draw(H_GYRO)
        elif draw(st.booleans()):
            kw[k] = repr(draw(GYRO_VALID[k]))
    return kw


@entry("Gyroscope.adev", 0.8)
def _s_gyro_adev(draw):
    m = Mode(draw, GYRO_FIGS + ["tau", "dt"])
    kw = _gyro_kwargs(draw, m)
    dt = m.pick("dt", st.one_of(st.just(OMIT), code_of(logu(1e-3, 1.0))), H_DT_EXTREME)
    tau = m.pick("tau", _tau_for(None if dt is OMIT or "dt" in m.hostile else ev(dt)),
                 st.one_of(H_TAU_EXTREME, st.sampled_from(["'abc'", "{1, 2}", "[None]", "'1 s'", "b'1'"])))
    return make_call("Gyroscope.adev", "eb.Gyroscope", [], kw, m.valid, steps=[("adev", [tau], {"dt": dt})],
                     extra_names=("tau", "dt"))


@entry("Gyroscope.stream", 0.8)
def _s_gyro_stream(draw):
    m = Mode(draw, GYRO_FIGS + ["dt", "rng", "n"])
    kw = _gyro_kwargs(draw, m)
    n = draw(st.integers(1, 2000))
    return make_call("Gyroscope.stream", "eb.Gyroscope", [], kw, m.valid,
                     steps=[("stream", [m.pick("dt", code_of(logu(1e-3, 1.0)), H_DT_EXTREME),
                                        m.pick("rng", st.integers(0, 99).map(lambda s: f"np.random.default_rng({s})"),
                                               H_RNG)], {}),
                            ("()", ["0", m.pick("n", st.just(repr(n)), H_N)], {})],
                     extra_names=("dt", "rng", "n", "n0", "m"))


@entry("Gyroscope.from_datasheet", 0.5)
def _s_gyro_datasheet_units(draw):
    m = Mode(draw, GYRO_FIGS + ["unknown"])
    units = {"arw": ["deg/sqrt(h)", "rad/sqrt(s)", "deg/h/sqrt(Hz)"], "bias_instability": ["deg/h", "rad/s"],
             "rate_random_walk": ["deg/h/sqrt(h)", "rad/s/sqrt(s)"], "drift": ["deg/h^2", "rad/s^2"],
             "bias": ["deg/h", "rad/s", "deg/s"]}
    kw = {}
    for k in GYRO_FIGS:
        if k in m.hostile:
            kw[k] = draw(st.one_of(H_QUANTITY, H_UNIT))
        elif draw(st.booleans()):
            kw[k] = repr(f"{draw(logu(1e-4, 10.0)):g} {draw(st.sampled_from(units[k]))}")
    if "unknown" in m.hostile:
        kw[draw(st.sampled_from(["ARW", "noise", "bias_stability"]))] = "'1 deg/h'"
    return make_call("Gyroscope.from_datasheet", "eb.Gyroscope.from_datasheet", [], kw, m.valid,
                     extra_names=("figures",))


# ------------------------------------------------------------------------------------ the filters
FULL_ARRAY = array_code().filter(lambda c: "nine_single_axis" not in c)
FILTER_ERRORS = st.one_of(
    code_of(logu(1e-8, 1e-3)).map(lambda s: f"eb.SensorErrors(noise={s})"),
    st.builds(lambda s, e: e.replace("eb.SensorErrors(", f"eb.SensorErrors(noise={s}, ", 1) if "noise=" not in e
              else e, code_of(logu(1e-8, 1e-3)), static_errors_code(with_noise=False)),
    quantity_code("noise_density", 1e-8, 1e-3, arrays=False).map(lambda s: f"eb.SensorErrors(noise_density={s})"))
P0_VALID = st.one_of(st.just(OMIT), code_of(logu(1e-12, 1e-2)).map(lambda v: f"{v} * np.eye(3)"))
#: covariances the constructor accepts (symmetric, positive definite) but at the float range's edges
P0_EXTREME = st.sampled_from(["1e-300 * np.eye(3)", "1e300 * np.eye(3)", "5e-324 * np.eye(3)", "1e-30 * np.eye(3)",
                              "np.diag([1e-200, 1.0, 1e200])", "1e154 * np.eye(3)", "1e-154 * np.eye(3)"])


@st.composite
def filter_motion(draw, m):
    if "omega" in m.hostile:
        return f"eb.ConstantRotation({draw(H_OMEGA_EXTREME)})"
    return draw(st.one_of(st.builds(lambda w: f"eb.ConstantRotation({w})", omega_code(1e-3, 10.0)), MOTION))


@entry("simulate/fused", 1.5)
def _s_sim_fused(draw):
    """simulate with the 'fused' and 'integrate' filters (by name or with P0), at extreme |omega| and P0."""
    m = Mode(draw, ["omega", "P0", "dt", "errors"])
    cls = draw(st.sampled_from(["FusedEstimator", "IntegrateEstimator", None]))
    if cls is None:
        est = draw(st.sampled_from(["'fused'", "'integrate'"]))
    else:
        p0 = m.pick("P0", P0_VALID, P0_EXTREME)
        est = f"{PROTOCOL}.{cls}()" if p0 is OMIT else f"{PROTOCOL}.{cls}(P0={p0})"
    duration, dt = draw(run_length())
    return make_call("simulate/fused", "eb.simulate",
                     [draw(FULL_ARRAY), draw(filter_motion(m))],
                     {"errors": m.pick("errors", FILTER_ERRORS, st.sampled_from([
                         "eb.SensorErrors(noise=1e-300)", "eb.SensorErrors(noise=1e300)",
                         "eb.SensorErrors(noise=5e-324)", "eb.SensorErrors(noise=1e-5, turn_on_bias=1e40)",
                         "eb.SensorErrors(noise=1e-5, gravity=[0, 0, 1e200])",
                         "eb.SensorErrors(noise=0.0)", "None", "eb.SensorErrors(turn_on_bias=1e-3)"])),
                      "duration": duration, "dt": m.pick("dt", st.just(dt), H_DT_EXTREME), "estimator": est,
                      "seed": draw(SEED), "progress": "False"}, m.valid,
                     extra_names=("estimator", "prior", "P0"))


@entry("simulate/hybrid", 1.5)
def _s_sim_hybrid(draw):
    """simulate with the 'hybrid' filter and a gyroscope prior, at extreme |omega|, turn_on_bias and gyro figures."""
    m = Mode(draw, ["omega", "turn_on_bias", "gyro", "dt"])
    gkw = {}
    while not gkw:
        for k in GYRO_FIGS:
            if draw(st.booleans()):
                gkw[k] = repr(draw(GYRO_VALID[k]))
    if "gyro" in m.hostile:
        gkw[draw(st.sampled_from(GYRO_FIGS))] = draw(st.sampled_from(["1e300", "1e154", "1e49", "1e20", "5e-324",
                                                                      "1e-300"]))
    gyro = "eb.Gyroscope(" + ", ".join(f"{k}={v}" for k, v in gkw.items()) + ")"
    tob = m.pick("turn_on_bias", st.one_of(st.just(OMIT), st.just("0.0"), code_of(logu(1e-8, 1e-2))),
                 st.sampled_from(["1e12", "1e300", "1e154", "5e-324", "1e-300", "1e49"]))
    est = draw(st.sampled_from(["'hybrid'", "H"]))
    if est == "H":
        est = f"{PROTOCOL}.HybridEstimator()" if tob is OMIT else f"{PROTOCOL}.HybridEstimator(turn_on_bias={tob})"
    duration, dt = draw(run_length())
    return make_call("simulate/hybrid", "eb.simulate", [draw(FULL_ARRAY), draw(filter_motion(m))],
                     {"errors": draw(FILTER_ERRORS), "duration": duration,
                      "dt": m.pick("dt", st.just(dt), H_DT_EXTREME), "estimator": est, "prior": gyro,
                      "seed": draw(SEED), "progress": "False"}, m.valid,
                     extra_names=("estimator", "prior", "turn_on_bias"))


@entry("FusedEstimator/HybridEstimator", 0.5)
def _s_filter_ctor(draw):
    """The filters' constructors: P0 (fused, integrate), turn_on_bias (hybrid)."""
    cls = draw(st.sampled_from(["FusedEstimator", "IntegrateEstimator", "HybridEstimator"]))
    m = Mode(draw, ["x"])
    if cls == "HybridEstimator":
        kw = {"turn_on_bias": m.pick("x", st.one_of(st.just(OMIT), st.just("0.0"), code_of(logu(1e-8, 1.0))),
                                     st.one_of(H_SCALAR, st.sampled_from(["'1 deg/h'", "-1e-3"])))}
    else:
        kw = {"P0": m.pick("x", P0_VALID, st.sampled_from(
            ["np.zeros((3, 3))", "-np.eye(3)", "np.ones((3, 3))", "np.eye(2)", "np.full((3, 3), np.nan)", "'x'",
             "[[1, 2, 3]]", "np.array([[1.0, 0.5, 0], [0, 1.0, 0], [0, 0, 1.0]])", "np.eye(3) * float('inf')",
             "1e300 * np.ones((3, 3))", "None", "3", "[[1e-3, 0, 0], [0, 1e-3, 0], [0, 0, -1e-3]]",
             "np.diag([1e-300, 1.0, 1e300])",
             "np.eye(3, dtype=complex)", "np.eye(3).astype(object)"]))}
    return make_call("FusedEstimator/HybridEstimator", f"{PROTOCOL}.{cls}", [], kw, m.valid)


@entry("fusion.steady_state", 0.8)
def _s_steady_state(draw):
    m = Mode(draw, ["array", "omega", "sigma", "dt"])
    arr = draw(FULL_ARRAY)
    return make_call("fusion.steady_state", f"{FUSION}.steady_state",
                     [m.pick("array", st.just(arr), H_ARRAY),
                      m.pick("omega", omega_code(1e-3, 10.0), st.one_of(H_OMEGA_EXTREME, H_VECTOR)),
                      m.pick("sigma", st.one_of(code_of(logu(1e-9, 1e-2)), logu(1e-9, 1e-2).map(
                          lambda s: f"np.full({arr}.n_elements, {s!r})")), st.one_of(H_SCALAR, st.sampled_from(
                              ["np.ones(5)", "1e-300", "1e300", "np.zeros(12)", "np.full(13, 1e-5)"]))),
                      m.pick("dt", code_of(logu(1e-3, 1.0)), H_DT_EXTREME)], {}, m.valid)


@entry("budget/fused", 1.0)
def _s_budget_fused(draw):
    """budget(estimator='fused', dt=): the filter's steady state for a constant rotation."""
    m = Mode(draw, ["array", "omega", "errors", "dt", "duration", "estimator"])
    return make_call("budget/fused", "eb.budget",
                     [m.pick("array", FULL_ARRAY, H_ARRAY),
                      m.pick("omega", omega_code(1e-3, 10.0), st.one_of(H_OMEGA_EXTREME, H_VECTOR)),
                      m.pick("errors", FILTER_ERRORS, H_ERRORS)],
                     {"estimator": m.pick("estimator", st.just("'fused'"), st.sampled_from(
                         ["'hybrid'", "'integrate'", "'Fused'", f"{PROTOCOL}.FusedEstimator()"])),
                      "dt": m.pick("dt", code_of(logu(1e-3, 1.0)), st.one_of(H_DT_EXTREME, st.just(OMIT))),
                      "duration": m.pick("duration", st.one_of(st.just(OMIT), code_of(logu(1.0, 1e7))), H_DURATION)},
                     m.valid)


# ------------------------------------------------------------------------------------ units
@entry("units.white_sigma/white_density", 1.0)
def _s_white_sigma(draw):
    fn = draw(st.sampled_from(["white_sigma", "white_density"]))
    first = "density" if fn == "white_sigma" else "sigma"
    m = Mode(draw, [first, "dt", "convention", "shapes"])
    x = st.one_of(code_of(logu(1e-9, 1e-2)), st.lists(logu(1e-9, 1e-2), min_size=1, max_size=4).map(
        lambda v: f"np.array({py_repr(v)})"))
    a = m.pick(first, x, st.one_of(H_ANY, st.sampled_from(["1e308", "5e-324", "-1e-5"])))
    dt = m.pick("dt", code_of(logu(1e-4, 10.0)), H_DT_EXTREME)
    if "shapes" in m.hostile:
        a, dt = "np.ones(3) * 1e-5", "np.full(4, 0.25)"
    return make_call("units.white_sigma/white_density", f"{UNITS}.{fn}", [a, dt],
                     {"convention": m.pick("convention", st.sampled_from([OMIT, "'ieee952'", "'asd_one_sided'"]),
                                           st.one_of(H_STRING, st.sampled_from(["'IEEE'", "'asd'", "'IEEE952'",
                                                                                "'asd_two_sided'"])))}, m.valid)


@entry("units.convert", 1.0)
def _s_convert(draw):
    m = Mode(draw, ["value", "from_unit", "to_unit"])
    kind = draw(st.sampled_from(KINDS))
    units = [u for u in _units_of(kind) if u]
    x = draw(st.one_of(logu(1e-12, 1e6), st.just(0.0), logu(1e-12, 1e6).map(lambda v: -v)))
    other = draw(st.sampled_from([u for k in KINDS if k != kind for u in _units_of(k) if u]))
    return make_call("units.convert", f"{UNITS}.convert",
                     [m.pick("value", st.one_of(st.just(repr(x)), st.just(f"np.array([{x!r}, 1.0])")),
                             st.one_of(H_ANY, st.sampled_from(["1.7e308", "-1.7e308", "1e308", "5e-324",
                                                               "np.array([1.7e308, 1.0])"]))),
                      m.pick("from_unit", st.sampled_from(units).map(repr), H_UNIT),
                      m.pick("to_unit", st.sampled_from(units).map(repr), st.one_of(H_UNIT, st.just(repr(other))))],
                     {}, m.valid)


@entry("units.to_unit", 0.6)
def _s_to_unit(draw):
    m = Mode(draw, ["value", "kind", "unit", "minimum"])
    kind = draw(st.sampled_from(KINDS))
    units = [u for u in _units_of(kind) if u]
    x = draw(logu(1e-12, 1e6))
    return make_call("units.to_unit", f"{UNITS}.to_unit",
                     [m.pick("value", st.one_of(st.just(repr(x)), st.sampled_from(units).map(
                         lambda u: repr(f"{x!r} {u}"))), st.one_of(H_QUANTITY, st.sampled_from(
                             ["'4 ab'", "'1e-400 ug'", "'1.7e308 g'", "'1e308 km'"]))),
                      m.pick("kind", st.just(repr(kind)), H_STRING), "'value'",
                      m.pick("unit", st.sampled_from(units).map(repr), H_UNIT)],
                     {"minimum": m.pick("minimum", st.sampled_from([OMIT, "None", "0.0"]),
                                        st.sampled_from(["float('nan')", "'0'", "[0.0]"]))}, m.valid)


@entry("units.format_quantity/kind_of_unit", 0.6)
def _s_format_quantity(draw):
    fn = draw(st.sampled_from(["format_quantity", "kind_of_unit"]))
    kind = draw(st.sampled_from(KINDS))
    units = [u for u in _units_of(kind) if u]
    if fn == "kind_of_unit":
        m = Mode(draw, ["unit"])
        return make_call("units.format_quantity/kind_of_unit", f"{UNITS}.kind_of_unit",
                         [m.pick("unit", st.sampled_from(units).map(repr), H_UNIT)], {}, m.valid)
    m = Mode(draw, ["value_si", "unit", "digits"])
    return make_call("units.format_quantity/kind_of_unit", f"{UNITS}.format_quantity",
                     [m.pick("value_si", code_of(logu(1e-12, 1e6)), st.one_of(H_SCALAR, st.sampled_from(
                         ["1.7e308", "np.array([1.0, 2.0])"]))),
                      m.pick("unit", st.sampled_from(units).map(repr), H_UNIT)],
                     {"digits": m.pick("digits", st.sampled_from([OMIT, "1", "3", "15", "17"]), H_INT)}, m.valid)


# ------------------------------------------------------------------------------------ the report's numbers
@entry("assessment.averaged/per_sample", 0.8)
def _s_averaged(draw):
    fn = draw(st.sampled_from(["averaged", "per_sample"]))
    names = ["errors", "array", "dt"] + (["tau"] if fn == "averaged" else [])
    m = Mode(draw, names)
    arr = draw(ARRAY)
    dt = draw(logu(1e-3, 1.0))
    args = [m.pick("errors", st.one_of(NOISE_ERRORS, STATIC_ERRORS), H_NOISE_ERRORS),
            m.pick("array", st.just(arr), H_ARRAY),
            m.pick("dt", st.just(repr(dt)), H_DT_EXTREME)]
    if fn == "averaged":
        args.append(m.pick("tau", st.integers(0, 7).map(lambda e: repr(f6(dt * 10 ** e))),
                           st.one_of(H_SCALAR, st.sampled_from([repr(dt / 2), "1e300", "5e-324", "1e20"]))))
    return make_call("assessment.averaged/per_sample", f"{ASSESSMENT}.{fn}", args, {}, m.valid)


@entry("assessment.assess", 0.12)
def _s_assess(draw):
    """The report's numbers, small: a short run, 100 members, no optimal array, no comparison."""
    m = Mode(draw, ["array", "motion", "errors", "duration", "dt", "members", "rates", "full_scale", "averaging"])
    duration, dt = draw(run_length())
    return make_call("assessment.assess", f"{ASSESSMENT}.assess",
                     [m.pick("array", ARRAY, H_ARRAY), m.pick("motion", MOTION, H_MOTION),
                      m.pick("errors", st.one_of(NOISE_ERRORS, STATIC_ERRORS), H_NOISE_ERRORS)],
                     {"duration": m.pick("duration", st.just(repr(max(ev(duration), 10.0))), H_DURATION),
                      "dt": m.pick("dt", st.just(dt), H_DT),
                      "members": m.pick("members", st.just("100"),
                                        st.sampled_from(["0", "99", "10**12", "'100'", "1.5"])),
                      "rates": m.pick("rates", st.sampled_from([OMIT, "[0.1, 1.0]", "[1.0]"]),
                                      st.sampled_from(["[]", "[0.0]", "[1e300]", "'x'", "[[1.0]]", "[-1.0]"])),
                      "full_scale": m.pick("full_scale", st.sampled_from([OMIT, "'2 g'", "50.0"]), H_QUANTITY),
                      "averaging": m.pick("averaging", st.sampled_from([OMIT, "None", "1.0"]),
                                          st.sampled_from(["0", "-1", "1e300", "'x'", "float('nan')"])),
                      "optimise": "False", "seed": draw(SEED)}, m.valid)


@entry("frames.frame_covariance", 0.5)
def _s_frame_cov(draw):
    m = Mode(draw, ["array", "omega", "sigma", "angle"])
    return make_call("frames.frame_covariance", f"{FRAMES}.frame_covariance",
                     [m.pick("array", ARRAY, H_ARRAY), m.pick("omega", OMEGA, st.one_of(H_VECTOR, H_OMEGA_EXTREME)),
                      m.pick("sigma", code_of(logu(1e-9, 1e-2)), H_SCALAR)],
                     {"angle": m.pick("angle", st.one_of(st.just(OMIT), code_of(st.floats(-10, 10).map(f6))),
                                      st.one_of(H_SCALAR, st.sampled_from(["1e300", "1e17"])))}, m.valid)


# --------------------------------------------------------------- result files, damaged (eb.load and its kin)
def _result_setup(fmt, seed):
    """Statements that write a valid result file TMP/r.<fmt> with its configuration document."""
    return [f"_c = eb.config.config_from_dict({{'run': {{'duration': 4.0, 'dt': 0.25, 'seed': {seed}}}}})",
            f"_c.simulate().save(TMP + '/r.{fmt}', metadata={{'config': _c.document()}})"]


def _zip_bytes(members):
    import zipfile

    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        for name, data in members:
            z.writestr(name, data)
    return buf.getvalue()


def _npy_bytes(arr, allow_pickle=False):
    buf = io.BytesIO()
    np.save(buf, arr, allow_pickle=allow_pickle)
    return buf.getvalue()


HUGE_SHAPES = ["(1000000000000, 3)", "(1099511627776,)", "(4000000000,)", "(-1, 3)", "(2, 3, 4, 5, 6, 7)", "()",
               "(0, 3)", "(99999999999999999999,)", "(3, 1000000000000)"]


@st.composite
def damaged_result(draw):
    """(path text, files, setup, valid): a result file, mostly damaged."""
    fmt = draw(st.sampled_from(["npz", "npz", "npz", "nc", "nc", "csv"]))
    path = f"TMP + '/r.{fmt}'"
    setup = _result_setup(fmt, draw(st.integers(0, 99)))
    kind = draw(st.sampled_from(["valid", "truncate", "truncate", "truncate", "overwrite", "overwrite", "random",
                                 "empty", "zip", "shape", "shape", "dir", "other"]
                                + (["fifo", "bomb"] if FULL else [])))
    files = {}
    rd = "_b = open(TMP + '/r.{0}', 'rb').read()".format(fmt)
    wr = "open(TMP + '/r.{0}', 'wb').write".format(fmt)
    if kind == "truncate":
        frac = draw(st.floats(0.0, 0.999).map(lambda f: round(f, 4)))
        setup = setup + [rd, f"{wr}(_b[:int(len(_b) * {frac!r})])"]
    elif kind == "overwrite":
        frac = draw(st.floats(0.0, 0.999).map(lambda f: round(f, 4)))
        junk = bytes(draw(st.lists(st.integers(0, 255), min_size=1, max_size=48)))
        setup = setup + [rd, f"_k = int(len(_b) * {frac!r})", f"{wr}(_b[:_k] + {junk!r} + _b[_k + {len(junk)}:])"]
    elif kind == "random":
        setup = []
        files[f"/r.{fmt}"] = bytes(draw(st.lists(st.integers(0, 255), min_size=0, max_size=256)))
        if fmt == "nc" and draw(st.booleans()):
            files["/r.nc"] = b"\x89HDF\r\n\x1a\n" + files["/r.nc"]
        if fmt == "npz" and draw(st.booleans()):
            files["/r.npz"] = b"PK\x03\x04" + files["/r.npz"]
    elif kind == "empty":
        setup = []
        files[f"/r.{fmt}"] = b""
    elif kind == "zip":  # a zip, not an errbudget .npz
        setup = []
        path = "TMP + '/z.npz'"
        files["/z.npz"] = draw(st.sampled_from([
            _zip_bytes([]), _zip_bytes([("a.txt", b"x")]), _zip_bytes([("t.npy", b"not npy")]),
            _zip_bytes([("meta_json.npy", _npy_bytes(np.array(["{not json"])))]),
            _zip_bytes([("meta_json.npy", _npy_bytes(np.array(['{"config": {"run": {"dt": -1}}}'])))]),
            _zip_bytes([("meta_json.npy", _npy_bytes(np.array(['{"config": 3}'])))]),
            _zip_bytes([("meta_json.npy", _npy_bytes(np.array([1.0, 2.0])))]),
            _zip_bytes([("obj.npy", _npy_bytes(np.array([{"a": 1}], dtype=object), allow_pickle=True))]),
            _zip_bytes([("t.npy", _npy_bytes(np.zeros(3))), ("t.npy", _npy_bytes(np.ones(3)))]),
            _zip_bytes([("../../evil.npy", _npy_bytes(np.zeros(3)))])]))
    elif kind == "shape":  # a valid .npz whose first array's header claims another (huge) shape
        if fmt != "npz":
            fmt, path, setup = "npz", "TMP + '/r.npz'", _result_setup("npz", 0)
            rd = "_b = open(TMP + '/r.npz', 'rb').read()"
            wr = "open(TMP + '/r.npz', 'wb').write"
        shape = draw(st.sampled_from(HUGE_SHAPES))
        setup = setup + [rd, "_i = _b.index(b\"'shape': (\")", "_j = _b.index(b'\\n', _i)",
                         f"{wr}(_b[:_i] + b\"'shape': {shape}, }}\".ljust(_j - _i) + _b[_j:])"]
    elif kind == "dir":
        setup = [f"__import__('os').mkdir(TMP + '/d.{fmt}')"]
        path = f"TMP + '/d.{fmt}'"
    elif kind == "other":
        setup = []
        path = draw(st.sampled_from(["TMP + '/missing.npz'", "TMP + '/x.zarr'", "'/dev/null'", "3", "None",
                                     "b'r.npz'", "''", "TMP + '/fixed/file'", "TMP + '/fixed/huge.nc'"]))
    elif kind == "fifo":
        setup = []
        path = draw(st.sampled_from(["TMP + '/fixed/fifo.npz'", "TMP + '/fixed/fifo.nc'"]))
    elif kind == "bomb":  # a 2 MB .npz whose one array inflates to 2 GiB of zeros (the worker writes it)
        setup = []
        path = "TMP + '/fixed/bomb.npz'"
    return path, files, setup, kind == "valid"


def _loader_entry(name, target, steps_nc=()):
    @entry(name, 1.0)
    def _s(draw):
        path, files, setup, valid = draw(damaged_result())
        steps = list(steps_nc) if path.endswith(".nc'") else []
        return make_call(name, target, [path], {}, valid, files=files, setup=setup, steps=steps,
                         check_finite=valid)


_loader_entry("load/damaged", "eb.load", [("load", [], {})])  # an .nc read whole (its data, not just its header)
_loader_entry("metadata_of", f"{RESULTS}.metadata_of")
_loader_entry("load_config_of", f"{RESULTS}.load_config_of")


# --------------------------------------------------------------- the report, with hostile strings
_REPORT_CFG = ("[array]\n{array}\n[motion]\nkind = \"constant\"\nw = {w!r}\n[sensors]\nnoise = 1e-5\n{extra}"
               "[run]\nduration = 20.0\ndt = 0.25\n[report]\nestimators = [\"rotated\"]\nruns = 2\nduration = 10.0\n")


@entry("report", 0.12)
def _s_report(draw):
    """workflows.report (eb.report) with a hostile string in the config's file name, --out, the array's name, the command and
    the date: no marker may be active in index.html or report.md (class 'injection')."""
    payload = draw(st.sampled_from(PAYLOADS))
    fpayload = draw(st.sampled_from(FILE_PAYLOADS))
    where = set(draw(st.lists(st.sampled_from(["file", "out", "name", "command", "date"]), min_size=1, max_size=5,
                              unique=True)))
    name = payload[0] if "name" in where else "cube"
    array = (f'layout = "file"\nfile = "arr.json"' if "name" in where or draw(st.booleans())
             else 'layout = "cube"\nradius = 0.05')
    files = {}
    setup = ["_d = eb.Array.cube(0.05).to_dict()",
             f"open(TMP + '/arr.json', 'w').write(__import__('json').dumps({{**{{k: getattr(v, 'tolist', lambda: v)() "
             f"for k, v in _d.items()}}, 'name': {name!r}}}))"]
    extra = draw(st.sampled_from(["", "turn_on_bias = \"1 mg\"\ngravity = [0.0, 0.0, -9.81]\n"]))
    cfg_name = f"/{fpayload[0]}.toml" if "file" in where else "/cfg.toml"
    files[cfg_name] = _REPORT_CFG.format(array=array, w=draw(logu(0.1, 10.0)), extra=extra).encode()
    out = f"TMP + {'/' + payload[0]!r}" if "out" in where else "TMP + '/rep'"
    kw = {"out": out, "optimise": "False", "members": "100"}
    if "command" in where:
        kw["command"] = repr(payload[0])
    if "date" in where:
        kw["date"] = repr(payload[0])
    used = {payload, fpayload} if "file" in where else {payload}
    return make_call("report", f"{WORKFLOWS}.report", [f"TMP + {cfg_name!r}"], kw, True, files=files, setup=setup,
                     payloads=tuple(sorted(used)), extra_names=("config", "command", "date", "optimise", "members"))


# --------------------------------------------------------------- the sweep's base and axis files
_SWEEP_HEAD = '[sweep]\ntask = "budget"\n'


@st.composite
def sweep_files(draw, hostile_only=False, endless=FULL):
    """(sweep text, files, valid): a sweep whose [sweep] base or an axis over [array] file reads fuzzed files
    (``hostile_only``: never the valid ones; ``endless``: also /dev/zero, /dev/urandom and a FIFO, only where
    RLIMIT_AS and the watchdog bound them, not in a CLI run)."""
    files = {}
    base_ok = "[array]\nlayout = \"paper\"\nl = 1.0\n[run]\nduration = 10.0\ndt = 0.25\n"
    arr_ok = "\n".join(f"{k} = {toml_value(v.tolist() if hasattr(v, 'tolist') else v)}"
                       for k, v in ev("eb.Array.tetrahedron(0.5).to_dict()").items()) + "\n"
    bad_content = [b"", b"\xff\xfe\x00garbage\x00" * 10, b"not toml [", b"[array]\nlayout = 3\n",
                   b"[bogus]\nx = 1\n", b"[run]\ndt = -1\n", b"[run]\nduration = 1e300\n",
                   ("# \u03c9\n" + base_ok).encode("utf-16"), b"\x00" * 100, b"[array]\n" + b"[" * 5000,
                   b"x = " + b"[" * 3000 + b"]" * 3000 + b"\n", base_ok.encode()[:37],
                   b"[sweep]\nbase = 'b.toml'\n", b"positions = 'x'\n",
                   b"positions = [[0, 0, 0]]\ndirections = [[1, 0, 0]]\n"]
    if hostile_only:  # an empty base (or /dev/null) is a valid sweep of the defaults: a CLI run would start a cluster
        bad_content = [c for c in bad_content if c]
    what = draw(st.sampled_from(["base", "base", "axis", "axis"]))
    kind = draw(st.sampled_from((["ok"] if not hostile_only else []) + ["bad", "bad", "path"]))
    special = ["TMP + '/fixed/huge.toml'", "TMP + '/fixed/big.toml'", "TMP + '/fixed/file'", "TMP", "'/dev/null'",
               "'missing.toml'", "'../' * 40 + 'etc/passwd'", "'.'", "''"] \
        + (["'/dev/zero'", "TMP + '/fixed/fifo'", "'/dev/urandom'"] if endless else [])
    if hostile_only:
        special = [s for s in special if s != "'/dev/null'"]
    valid = kind == "ok"
    if what == "base":
        if kind == "ok":
            files["/b.toml"] = base_ok.encode()
            ref = '"b.toml"'
        elif kind == "bad":
            files["/b.toml"] = draw(st.sampled_from(bad_content))
            ref = '"b.toml"'
        else:
            ref = json.dumps(ev(draw(st.sampled_from(special))))
        text = _SWEEP_HEAD + f"base = {ref}\n[[axis]]\nkey = \"motion.w\"\nvalues = [0.5, 1.0]\n"
    else:
        files["/a1.toml"] = arr_ok.encode()
        if kind == "ok":
            files["/a2.toml"] = arr_ok.encode()
            vals = ['"a1.toml"', '"a2.toml"']
        elif kind == "bad":
            files["/a2.toml"] = draw(st.sampled_from(bad_content))
            vals = ['"a1.toml"', '"a2.toml"']
        else:
            vals = ['"a1.toml"', json.dumps(ev(draw(st.sampled_from(special))))]
        text = (_SWEEP_HEAD + "[array]\nlayout = \"file\"\nfile = \"a1.toml\"\n[run]\nduration = 10.0\n"
                f"[[axis]]\nkey = \"array.file\"\nvalues = [{', '.join(vals)}]\n")
    return text, files, valid


@entry("load_sweep/files", 0.8)
def _s_load_sweep_files(draw):
    text, files, valid = draw(sweep_files())
    files = dict(files)
    files["/sweep.toml"] = text.encode()
    return make_call("load_sweep/files", "eb.load_sweep", ["TMP + '/sweep.toml'"], {}, valid, files=files,
                     extra_names=("sweep",))


#: the entries added for issue 24 (entry points added since the first hardening issue)
NEW_ENTRIES = tuple(n for n in ENTRIES if n not in _BEFORE_24)


# ======================================================================== classifier
@functools.lru_cache(maxsize=None)
def inspect_params(target_code):
    import inspect

    try:
        return tuple(inspect.signature(ev(target_code)).parameters)
    except Exception:  # noqa: BLE001
        return ()


_NUMPYISH = re.compile(r"encountered in|divide by zero|overflow|underflow|invalid value|[Ee]mpty slice|Degrees of "
                       r"freedom|All-NaN|Casting complex|ComplexWarning|subnormal")


#: message prefixes an entry documents besides its parameters' names (Array's Raises: "an array that does
#: not observe omega" is about the whole array, not one parameter)
DOCUMENTED_PREFIXES = {"Array": ("array",), "Array.triads": ("array",), "Array.from_dict": ("array",),
                       "Array.random_triads": ("array",)}


#: result fields an entry documents as possibly non-finite (``RateWindow.linear_below``: ``inf`` when the
#: linearisation fails at the top of the grid; ``range_above``: ``inf`` without a range)
DOCUMENTED_NONFINITE = {"assessment.assess": re.compile(r"result\.window\.(linear_below|range_above) = ")}


def _call_names(call, func):
    import inspect

    names = set(call.kwargs) | set(call.extra_names) | set(DOCUMENTED_PREFIXES.get(call.entry, ()))
    for f in [func] + [None] * 0:
        try:
            names |= set(inspect.signature(f).parameters)
        except (TypeError, ValueError):
            pass
    return names


def _config_ok(msg, call):
    m = re.match(r"config \[([^\]]+)\](?: ([^:]+))?:", msg)
    text = b"".join(call.files.values()).decode("utf-8", "replace")
    if m:
        sec, key = m.group(1), (m.group(2) or "").strip()
        if sec not in ("array", "motion", "sensors", "run") and sec not in text:
            return False
        key = key.split(",")[0].split()[0] if key else ""  # 'config [run] duration, config [run] dt: ...'
        return not key or key in text or key.strip("'\"") in text
    return bool(re.match(r"config '[^']*'[: ]", msg) or re.match(r"config \S+:", msg))


def names_parameter(msg, names, call):
    """True if a ValueError/TypeError message starts by naming one of ``names``."""
    head, sep, _ = msg.partition(":")
    if not sep:
        return False
    if "config" in names and msg.startswith("config "):
        return _config_ok(msg, call)
    if "sweep" in names and re.match(r"sweep (\[|axis |point \d+ \(|'|\S+:)", msg):
        return True  # load_sweep's documented forms: sweep [sweep] k, sweep axis 'k', sweep point i (k = v), sweep 'p'

    mo = re.match(r"option --([\w-]+)", head)
    if mo:
        return mo.group(1).replace("-", "_") in names or "overrides" in names
    m = re.match(r"\s*([A-Za-z_]\w*)", head)
    if not m or len(head) > 100:
        return False
    return m.group(1) in names


def nonfinite(obj, path="result", out=None, depth=0, seen=None):
    """Paths of the non-finite floats in ``obj`` (arrays, dataclasses, dicts, lists, errbudget objects)."""
    out = [] if out is None else out
    seen = set() if seen is None else seen
    if len(out) >= 4 or depth > 7:
        return out
    if obj is None or isinstance(obj, (bool, np.bool_, str, bytes, int, np.integer, type)):
        return out
    if isinstance(obj, (float, np.floating, complex, np.complexfloating)):
        if not np.isfinite(obj):
            out.append(f"{path} = {obj!r}")
        return out
    if id(obj) in seen:
        return out
    seen.add(id(obj))
    if isinstance(obj, np.ndarray):
        if obj.dtype.kind in "fc":
            bad = obj.size - int(np.count_nonzero(np.isfinite(obj)))
            if bad:
                out.append(f"{path}: {bad} of {obj.size} non-finite")
        elif obj.dtype.kind == "O":
            for i, v in enumerate(obj.flat[:200]):
                nonfinite(v, f"{path}.flat[{i}]", out, depth + 1, seen)
        return out
    if isinstance(obj, dict):
        for k, v in list(obj.items())[:200]:
            nonfinite(v, f"{path}[{k!r}]", out, depth + 1, seen)
        return out
    if isinstance(obj, (list, tuple)):
        for i, v in enumerate(obj[:200]):
            nonfinite(v, f"{path}[{i}]", out, depth + 1, seen)
        return out
    if dataclasses.is_dataclass(obj):  # public fields only (Array._condition = inf marks a nonlinear array)
        for f in dataclasses.fields(obj):
            if not f.name.startswith("_"):
                nonfinite(getattr(obj, f.name, None), f"{path}.{f.name}", out, depth + 1, seen)
        return out
    if type(obj).__module__.startswith("errbudget") and hasattr(obj, "__dict__"):
        for k, v in vars(obj).items():
            if not callable(v) and not k.startswith("_"):
                nonfinite(v, f"{path}.{k}", out, depth + 1, seen)
    return out


#: hostile strings for the report's user-controlled fields: (payload, marker, where the marker is active).
#: 'html': in an HTML file outside comments; 'tag': inside an HTML tag only (an attribute breaking out of its
#: quotes; as text it is harmless); 'md': in a Markdown file outside comments and code spans.
PAYLOADS = (
    ("x--!><img src=x onerror=alert(1)>", "<img src=x onerror=alert(1)>", ("html", "md")),
    ("x--><img src=x onerror=alert(2)>", "<img src=x onerror=alert(2)>", ("html", "md")),
    ("x</script><script>alert(3)</script>", "<script>alert(3)</script>", ("html", "md")),
    ('x"><svg onload=alert(4)>', "<svg onload=alert(4)>", ("html", "md")),
    ("x' onmouseover='alert(5)' y='", "onmouseover='alert(5)'", ("tag",)),
    ('x" onmouseover="alert(7)" y="', 'onmouseover="alert(7)"', ("tag",)),
    ("[click](javascript:alert(6))", "[click](javascript:alert(6))", ("md",)),
    ("![img](https://example.invalid/x.png)", "![img](https://example.invalid/x.png)", ("md",)),
    ("x<b>bold</b>", "<b>bold</b>", ("html", "md")),
)
#: those that can be a file name (no '/')
FILE_PAYLOADS = tuple(p for p in PAYLOADS if "/" not in p[0])
_COMMENT = re.compile(r"<!--.*?(?:-->|--!>|\Z)", re.S)  # as an HTML parser ends a comment
_CODE_SPAN = re.compile(r"(`+)(?!`).*?(?<!`)\1(?!`)", re.S)
_TAG = re.compile(r"<[A-Za-z][^<>]*>")


def active_payloads(res, payloads):
    """The markers of ``payloads`` found active in the ``.html`` / ``.md`` files among ``res`` (paths, or a
    directory: every such file under it); each as ``'marker in file'``."""
    paths = []
    for p in res if isinstance(res, (list, tuple)) else [res]:
        if isinstance(p, (str, os.PathLike)):
            p = Path(p)
            if p.is_dir():
                paths += sorted(p.rglob("*.html")) + sorted(p.rglob("*.md"))
            elif p.suffix in (".html", ".md") and p.is_file():
                paths.append(p)
    found = []
    for p in paths:
        text = p.read_text(encoding="utf-8", errors="replace")
        md = p.suffix == ".md"
        live = _COMMENT.sub(" ", text)
        if md:
            live = _CODE_SPAN.sub(" ", live)
        tags = " ".join(_TAG.findall(live)) if not md else ""
        for _, marker, where in payloads:
            if (("md" in where and md) or ("html" in where and not md)) and marker in live:
                found.append(f"{marker!r} in {p.name}")
            elif "tag" in where and not md and marker in tags:
                found.append(f"{marker!r} inside a tag of {p.name}")
    return found


class FuzzTimeout(BaseException):
    """Raised by SIGALRM in the child when a call runs over its time."""


def _on_alarm(signum, frame):
    raise FuzzTimeout()


@contextlib.contextmanager
def _capture_fds():
    """Everything written to fd 1 and 2 (C code included) and to sys.stdout/stderr during the block."""
    tmp = tempfile.TemporaryFile()
    saved = os.dup(1), os.dup(2)
    py = io.StringIO()
    old = sys.stdout, sys.stderr
    sys.stdout.flush()
    sys.stderr.flush()
    os.dup2(tmp.fileno(), 1)
    os.dup2(tmp.fileno(), 2)
    sys.stdout = sys.stderr = py
    box = {}
    try:
        yield box
    finally:
        sys.stdout, sys.stderr = old
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        os.close(saved[0])
        os.close(saved[1])
        tmp.seek(0)
        box["text"] = tmp.read().decode("utf-8", "replace") + py.getvalue()
        tmp.close()


def _maxrss():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def _where(exc):
    """The deepest errbudget frame of a traceback, and the deepest frame overall."""
    tb = traceback.extract_tb(exc.__traceback__)
    ours = [f for f in tb if "/errbudget/" in f.filename]
    last = tb[-1] if tb else None
    fmt = lambda f: f"{f.filename.split('/errbudget/')[-1] if '/errbudget/' in f.filename else os.path.basename(f.filename)}:{f.lineno} in {f.name}"  # noqa: E731,E501
    return (("errbudget/" + fmt(ours[-1])) if ours else "", fmt(last) if last else "")


def _classify_warning(w):
    cat = w.category
    msg = str(w.message)
    if cat.__module__.startswith("errbudget"):
        return True
    if issubclass(cat, (UserWarning, RuntimeWarning)) and not issubclass(cat, DeprecationWarning):
        fn = str(w.filename)
        if ("/errbudget/" in fn or fn.endswith("fuzz_strategies.py") or fn == "<string>") and not _NUMPYISH.search(msg):
            return True
    return False


def _clean_tqdm(text):
    lines = [ln for ln in re.split(r"[\r\n]", text) if ln.strip() and not re.search(r"\d+%\|| it/s|s/it", ln)]
    return "\n".join(lines)


def prepare_files(call, tmp):
    """Empty the scratch directory (never anything but one :func:`scratch_dir` made) and write the call's files."""
    tmp = Path(tmp)
    if not (tmp.name.startswith("errbudget-fuzz-") and (tmp / _MARKER).is_file() and not tmp.is_symlink()):
        raise RuntimeError(f"refusing to empty {tmp}: not a fuzz scratch directory")
    for sub in tmp.iterdir():
        if sub.name not in ("fixed", _MARKER):
            shutil.rmtree(sub) if sub.is_dir() and not sub.is_symlink() else sub.unlink()
    for name, data in call.files.items():
        Path(str(tmp) + name).write_bytes(data)


def execute(call, timeout=CALL_TIMEOUT):
    """Run one call and classify it: a JSON-able record."""
    rec = {"entry": call.entry, "repro": call.reproducer(), "valid": call.valid}
    ns = namespace()
    try:
        prepare_files(call, ns["TMP"])
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            for stmt in call.setup:
                exec(stmt, ns)  # noqa: S102 - our own generated text
        func = ev(call.target)
        args = [ev(a) for a in call.args]
        kwargs = {k: ev(v) for k, v in call.kwargs.items()}
        steps = [(meth, [ev(a) for a in a_], {k: ev(v) for k, v in k_.items()}) for meth, a_, k_ in call.steps]
    except Exception as exc:  # noqa: BLE001 - an argument that does not build: not a call
        rec.update(cls="skipped", detail=f"argument did not build: {type(exc).__name__}: {exc}"[:300])
        return rec
    names = _call_names(call, func)
    for v in list(args) + list(kwargs.values()):  # the keys of a dict argument (Array.from_dict(d): 'positions')
        if isinstance(v, dict):
            names |= {k for k in v if isinstance(k, str)}
    # metadata is recorded as given (a NaN there is text in the file, not a number the run uses)
    bad_input = bool(nonfinite([args, {k: v for k, v in kwargs.items() if k != "metadata"}, [s[1:] for s in steps]],
                               "input"))
    res, exc, t0, rss0 = None, None, time.perf_counter(), _maxrss()
    with _capture_fds() as cap, warnings.catch_warnings(record=True) as wrec:
        warnings.simplefilter("always")
        signal.signal(signal.SIGALRM, _on_alarm)
        signal.setitimer(signal.ITIMER_REAL, timeout)
        obj = None
        try:
            obj = res = func(*args, **kwargs)
            if call.wrap != "{}":
                obj = res = list(itertools.islice(res, 3))
            for meth, a_, k_ in steps:  # methods of the object the call made; the result is the last one's
                res = res(*a_, **k_) if meth == "()" else getattr(obj, meth)(*a_, **k_)
        except BaseException as e:  # noqa: BLE001 - we classify everything (FuzzTimeout included)
            exc = e
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
    elapsed = time.perf_counter() - t0
    grew = _maxrss() - rss0
    rec["seconds"] = round(elapsed, 4)
    noise = _clean_tqdm(cap.get("text", ""))
    warns = [{"category": w.category.__name__, "message": str(w.message)[:300],
              "where": f"{os.path.basename(str(w.filename))}:{w.lineno}", "documented": _classify_warning(w)}
             for w in wrec]
    rec["warnings"] = warns
    if exc is not None:
        rec["exc_type"] = type(exc).__name__
        rec["message"] = str(exc).split("\n")[0][:400]
        rec["where"], rec["raised_at"] = _where(exc)
    if isinstance(exc, FuzzTimeout) or elapsed > timeout:
        cls = "timeout or memory blow-up"
        rec["detail"] = f"ran over {timeout:g} s"
    elif isinstance(exc, MemoryError) or grew > RSS_GROWTH_LIMIT:
        cls = "timeout or memory blow-up"
        rec["detail"] = f"peak RSS grew by {grew / 2**20:.0f} MiB" + (" (MemoryError)" if exc is not None else "")
    elif exc is not None:
        clean = isinstance(exc, (ValueError, TypeError)) and names_parameter(str(exc), names, call)
        if not clean and call.entry in ("load_config", "RunConfig.simulate") and isinstance(exc, OSError) and \
                getattr(exc, "filename", None):
            clean = True  # documented: OSError if the file cannot be read
        if not clean and obj is not None:
            for meth, _, _ in call.steps:
                if meth != "()":
                    names |= _call_names(call, getattr(obj, meth, None))
            clean = isinstance(exc, (ValueError, TypeError)) and names_parameter(str(exc), names, call)
        cls = "clean error" if clean else "other exception"
        if not clean and isinstance(exc, (ValueError, TypeError)):
            head = re.match(r"\s*([A-Za-z_]\w*)[^:]{0,60}:", str(exc))
            if head and type(exc).__module__ == "builtins":
                rec["misnamed"] = head.group(1)  # a message of ours, naming something that is not a parameter
    else:
        bad = nonfinite(res) if call.check_finite else []
        if call.entry in DOCUMENTED_NONFINITE:
            bad = [b for b in bad if not DOCUMENTED_NONFINITE[call.entry].match(b)]
        found = active_payloads(res, call.payloads) if call.payloads else []
        if found:
            cls = "injection"
            rec["detail"] = "; ".join(found)[:400]
        elif bad_input:
            cls = "non-finite input accepted"
            rec["detail"] = "returned without an error"
        elif bad:
            cls = "NaN/inf from valid input" if call.valid else "NaN/inf from accepted hostile input"
            rec["detail"] = "; ".join(bad)[:400]
        else:
            cls = "clean result"
    if cls in OK_CLASSES and noise:
        cls = "stderr noise"
        rec["detail"] = noise[:400]
    if cls in OK_CLASSES and any(not w["documented"] for w in warns):
        cls = "undocumented warning"
        w = next(w for w in warns if not w["documented"])
        rec["detail"] = f"{w['category']}: {w['message']} ({w['where']})"
    if cls in OK_CLASSES and warns:
        cls = "documented warning"
    # the call's objects released now, and their cycles collected, so that what their release warns (a file
    # left open on an error path: ResourceWarning) is told of this call, not of a later one
    with warnings.catch_warnings(record=True) as late:
        warnings.simplefilter("always")
        obj = res = exc = args = kwargs = steps = None  # noqa: F841
        gc.collect(1)
    if late:
        more = [{"category": w.category.__name__, "message": str(w.message)[:300],
                 "where": f"{os.path.basename(str(w.filename))}:{w.lineno}", "documented": _classify_warning(w)}
                for w in late]
        rec["warnings"] += more
        bad_w = next((w for w in more if not w["documented"]), None)
        if cls in OK_CLASSES and bad_w:
            cls = "undocumented warning"
            rec["detail"] = f"{bad_w['category']}: {bad_w['message']} ({bad_w['where']}, when the call's objects " \
                            "were released)"
        elif cls in OK_CLASSES:
            cls = "documented warning"
    rec["cls"] = cls
    return rec


# ============================================================================ worker
def _write_bomb(path, nbytes=2 << 30):
    """An .npz of about 2 MB whose one array (deflated zeros) is ``nbytes`` long once read."""
    import zipfile

    header = io.BytesIO()
    np.lib.format.write_array_header_1_0(header, {"descr": "<f8", "fortran_order": False,
                                                  "shape": (nbytes // 8,)})
    zeros = bytes(1 << 20)
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED, compresslevel=1) as z:
        with z.open("omega.npy", "w", force_zip64=True) as f:
            f.write(header.getvalue())
            for _ in range(nbytes >> 20):
                f.write(zeros)


def _worker(argv):
    import argparse

    ap = argparse.ArgumentParser()
    ap.add_argument("--entries", required=True)
    ap.add_argument("--counts", required=True)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--derandomize", action="store_true")
    ap.add_argument("--timeout", type=float, default=CALL_TIMEOUT)
    opts = ap.parse_args(argv)
    proto = os.fdopen(os.dup(1), "w", buffering=1)
    os.dup2(2, 1)
    tmp = os.environ["ERRBUDGET_FUZZ_TMP"]
    fixed = Path(tmp) / "fixed"
    fixed.mkdir(exist_ok=True)
    (fixed / "file").write_text("x")
    (fixed / "big.toml").write_bytes(b"# " + b"x" * (16 << 20) + b"\n")
    for name in ("fifo", "fifo.npz", "fifo.nc"):
        if not (fixed / name).exists():
            os.mkfifo(fixed / name)
    for name in ("huge.toml", "huge.nc"):  # 80 MiB of NUL bytes, sparse (no disk): beyond any size limit
        with open(fixed / name, "wb") as fh:
            fh.truncate(80 << 20)
    if FULL and not (fixed / "bomb.npz").exists():
        _write_bomb(fixed / "bomb.npz")
    import errbudget  # noqa: F401 - start-up outside the calls

    vm = int(re.search(r"VmSize:\s+(\d+)", Path("/proc/self/status").read_text()).group(1)) * 1024
    resource.setrlimit(resource.RLIMIT_AS, (vm + ADDRESS_SPACE, resource.getrlimit(resource.RLIMIT_AS)[1]))

    def emit(**kw):
        proto.write(json.dumps(kw) + "\n")
        proto.flush()

    for name, count in zip(opts.entries.split(","), map(int, opts.counts.split(","))):
        strategy = ENTRIES[name][0]
        state = {"i": 0}

        @settings(max_examples=count, database=None, deadline=None, derandomize=opts.derandomize,
                  phases=[Phase.generate], suppress_health_check=list(HealthCheck), report_multiple_bugs=False,
                  print_blob=False)
        @given(st.data())
        def run(data):
            call = data.draw(strategy)
            if state["i"] >= count:
                reject()
            state["i"] += 1
            emit(ev="begin", entry=name, repro=call.reproducer(), valid=call.valid)
            rec = execute(call, opts.timeout)
            emit(ev="end", rec=rec)

        if not opts.derandomize:
            run = hyp_seed(opts.seed + sum(map(ord, name)))(run)
        err = ""
        try:
            run()
        except Exception as exc:  # noqa: BLE001 - hypothesis' own trouble (Unsatisfiable...)
            err = f"{type(exc).__name__}: {exc}"[:300]
        emit(ev="done", entry=name, error=err)


# ============================================================================ driver
def _child_env(tmp):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT)] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
    env["ERRBUDGET_MEMORY_LIMIT"] = MEMORY_LIMIT_ENV
    env["ERRBUDGET_FUZZ_TMP"] = tmp
    env["PYTHONWARNINGS"] = "default"
    env.setdefault("NUMBA_NUM_THREADS", "2")
    return env


def allocate(total, names=None):
    """Examples per entry for a total budget (by the entries' weights; at least 2 each)."""
    names = list(ENTRIES) if names is None else names
    wsum = sum(ENTRIES[n][1] for n in names)
    return {n: max(2, int(round(total * ENTRIES[n][1] / wsum))) for n in names}


def run_fuzz(counts, seed=0, derandomize=False, timeout=CALL_TIMEOUT, progress=None, python=sys.executable):
    """Run the entries (``{name: examples}``) in a child process; the list of records.

    A call that hangs past ``timeout + WATCHDOG_SLACK`` or kills the child is recorded
    (timeout, or a crash as 'other exception') and the child is restarted at the next
    entry. ``progress(name, n_done)`` is called after each entry.
    """
    pending = [n for n in counts if counts[n] > 0]
    records = []
    tmp = scratch_dir()
    try:
        while pending:
            errlog = tempfile.TemporaryFile()
            proc = subprocess.Popen(
                [python, str(Path(__file__).resolve()), "worker", "--entries", ",".join(pending), "--counts",
                 ",".join(str(counts[n]) for n in pending), "--seed", str(seed), "--timeout", str(timeout)]
                + (["--derandomize"] if derandomize else []),
                cwd=tmp, env=_child_env(tmp), stdout=subprocess.PIPE, stderr=errlog, start_new_session=True)
            current, buf, done_names = None, b"", set()
            last = time.monotonic()
            limit = timeout + WATCHDOG_SLACK + 60.0  # the first call also pays start-up
            fd = proc.stdout.fileno()
            while True:
                r, _, _ = select.select([fd], [], [], 1.0)
                if r:
                    chunk = os.read(fd, 1 << 16)
                    if not chunk:
                        break
                    buf += chunk
                    while b"\n" in buf:
                        line, buf = buf.split(b"\n", 1)
                        msg = json.loads(line)
                        last = time.monotonic()
                        limit = timeout + WATCHDOG_SLACK
                        if msg["ev"] == "begin":
                            current = msg
                        elif msg["ev"] == "end":
                            records.append(msg["rec"])
                            current = None
                        elif msg["ev"] == "done":
                            done_names.add(msg["entry"])
                            if msg["error"]:
                                records.append({"entry": msg["entry"], "cls": "harness", "detail": msg["error"]})
                            if progress:
                                progress(msg["entry"], sum(1 for x in records if x["entry"] == msg["entry"]))
                elif time.monotonic() - last > limit:
                    os.killpg(proc.pid, signal.SIGKILL)
                    break
            rc = proc.wait()
            if current is not None:
                errlog.seek(0)
                tail = errlog.read().decode("utf-8", "replace")[-400:]
                hung = time.monotonic() - last > limit
                records.append({"entry": current["entry"], "repro": current["repro"], "valid": current["valid"],
                                "cls": "timeout or memory blow-up" if hung else "other exception",
                                "exc_type": "hang" if hung else f"crash (exit {rc})",
                                "message": "killed by the watchdog" if hung else tail.strip().split("\n")[-1][:300],
                                "where": "", "raised_at": "", "warnings": []})
                done_names.add(current["entry"])
            elif rc != 0 and not done_names:
                errlog.seek(0)
                raise RuntimeError(f"fuzz worker failed (exit {rc}):\n{errlog.read().decode()[-3000:]}")
            pending = [n for n in pending if n not in done_names]
            errlog.close()
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return records


# ============================================================================= CLI
@st.composite
def cli_case(draw):
    """(argv after 'python -m errbudget', config bytes or None, out name or None)."""
    num = lambda valid: st.one_of(valid, st.sampled_from(["nan", "inf", "-1", "0", "1e300", "1e-300", "abc", "",  # noqa
                                                          "5e-324", "-inf", "1e12", "0x10"]))
    cmd = draw(st.sampled_from(["simulate", "simulate", "simulate", "budget", "budget", "design", "scaling",
                                "misc", "report", "datasheet", "datasheet", "sweep"]))
    if cmd == "report":
        return draw(cli_report_case())
    if cmd == "sweep":  # refused before the cluster starts (a valid sweep is tests/test_sweep.py's)
        text, files, _ = draw(sweep_files(hostile_only=True, endless=False))
        return (["sweep", "sweep.toml", "--out", "s.nc", "--workers", "1", "--no-progress"], None, "s.nc",
                {"sweep.toml": text.encode(), **{k.lstrip("/"): v for k, v in files.items()}})
    cfg = None
    if cmd in ("simulate", "budget") and draw(st.integers(0, 3)):
        cfg = draw(toml_doc())[0]
    argv = [cmd] if cmd not in ("scaling", "misc") else []
    out = None
    if cmd == "simulate":
        if cfg is not None:
            argv.append("cfg.toml")
        out = draw(st.sampled_from(["run.npz", "run.csv", "run.txt", "sub/run.npz", "run", ".", "exists.npz"]))
        argv += ["--out", out, "--no-progress"]
        if draw(st.booleans()) or cfg is None:
            argv += ["--duration", draw(num(st.sampled_from(["1", "2.5", "10", "0.25"])))]
        if draw(st.booleans()):
            argv += ["--dt", draw(num(st.sampled_from(["0.25", "0.1", "1"])))]
        if draw(st.integers(0, 2)) == 0:
            argv += ["--seed", draw(st.sampled_from(["0", "7", "-1", "x", "1.5", "99999999999999999999"]))]
        if draw(st.integers(0, 2)) == 0:
            argv += ["--estimator", draw(st.sampled_from(["rotated", "naive", "nullspace", "ml", "bogus"]))]
        if draw(st.integers(0, 2)) == 0:
            argv += ["--prior", draw(st.sampled_from(["self", "true", "gyro", "x"]))]
    elif cmd == "budget":
        if cfg is not None:
            argv.append("cfg.toml")
        if draw(st.booleans()):
            argv += ["--duration", draw(num(st.sampled_from(["1", "100", "1e4"])))]
        if draw(st.booleans()):
            argv += ["--average", draw(st.sampled_from(["1", "10", "0", "-1", "x", "1.5", "99999999999999999999"]))]
        if draw(st.booleans()):
            argv.append("--markdown")
    elif cmd == "design":
        out = draw(st.sampled_from(["design.toml", "sub/d.toml", "exists.npz"]))
        argv += ["--n", draw(st.sampled_from(["4", "5", "3", "0", "x", "-4"])), "--candidates",
                 draw(st.sampled_from(["30", "40", "0", "-1", "x"])), "--out", out]
        region = draw(st.sampled_from(["radius", "box", "both", "none"]))
        if region in ("radius", "both"):
            argv += ["--radius", draw(num(st.sampled_from(["1", "0.5"])))]
        if region in ("box", "both"):
            argv += ["--box", "1", draw(num(st.just("1"))), "1"]
        if draw(st.booleans()):
            argv += ["--objective", draw(st.sampled_from(["A", "D", "E", "Z"]))]
    elif cmd == "datasheet":
        argv = ["datasheet"]
        if draw(st.booleans()):
            static = 'turn_on_bias = "1 mg"\ngravity = [0.0, 0.0, -9.81]\n'
            cfg = draw(st.sampled_from([draw(toml_doc())[0], _REPORT_CFG.format(
                array='layout = "cube"\nradius = 0.05', w=1.0, extra=static).encode()]))
            argv.append("cfg.toml")
        if draw(st.booleans()):
            argv += ["--rates", draw(st.sampled_from(["0.1,1,10", "0.1:10:5", "1", "0", "-1", "x", "1e300", "1e-12",
                                                      "1:0.1:3", "1,,2", "nan", "1e9", "0.1:10:100000"]))]
        if draw(st.booleans()):
            argv += ["--over", draw(st.sampled_from(["given", "worst", "mean", "best"]))]
        if draw(st.booleans()):
            argv += ["--which", draw(st.sampled_from(["axis", "total", "x"]))]
        if draw(st.booleans()):
            argv += ["--tau-max", draw(num(st.sampled_from(["1e4", "100", "1e7"])))]
        if draw(st.booleans()):
            out = draw(st.sampled_from(["ds.json", "sub/ds.json", "exists.npz"]))
            argv += ["--json", out]
        if draw(st.integers(0, 3)) == 0:
            argv += ["--plot", draw(st.sampled_from(["ds.png", "ds.txt"]))]
    elif cmd == "scaling":
        out = "rep"
        argv = ["paper", "scaling", "--duration", draw(num(st.sampled_from(["2", "5"]))), "--dt",
                draw(num(st.sampled_from(["0.25", "0.5"]))), "--out", out]
    else:
        argv = draw(st.sampled_from([["--version"], ["bogus"], ["simulate", "--bogus"], ["paper", "fig9"], [],
                                     ["simulate", "missing.toml"], ["budget", "--help"]]))
    return argv, cfg, out


@st.composite
def cli_report_case(draw):
    """``errbudget report`` with hostile strings in the config's file name, --out and the array's name: a case
    (argv, config bytes, out, extra files); the HTML and Markdown written are checked for active markers."""
    payload = draw(st.sampled_from(FILE_PAYLOADS))
    where = set(draw(st.lists(st.sampled_from(["file", "out", "name"]), min_size=1, max_size=3, unique=True)))
    name = draw(st.sampled_from(PAYLOADS))[0] if "name" in where else "cube"
    d = ev("eb.Array.cube(0.05).to_dict()")
    array = 'layout = "file"\nfile = "arr.json"' if "name" in where else 'layout = "cube"\nradius = 0.05'
    cfg = _REPORT_CFG.format(array=array, w=draw(logu(0.1, 10.0)), extra="").encode()
    cfg_name = f"{payload[0]}.toml" if "file" in where else "cfg.toml"
    extra = {cfg_name: cfg, "arr.json": json.dumps({"name": name, **{k: (v.tolist() if hasattr(v, "tolist") else v)
                                                                      for k, v in d.items() if k != "name"}}).encode()}
    out = draw(st.sampled_from(PAYLOADS))[0] if "out" in where else "rep"
    return ["report", cfg_name, "--out", out, "--no-optimise", "--no-progress"], None, out, extra


def cli_cases(n, seed=0, derandomize=False):
    """n CLI cases drawn by hypothesis (nothing is run here)."""
    cases = []

    @settings(max_examples=n, database=None, deadline=None, derandomize=derandomize, phases=[Phase.generate],
              suppress_health_check=list(HealthCheck))
    @given(cli_case())
    def collect(case):
        if len(cases) < n:
            cases.append(case)

    if not derandomize:
        collect = hyp_seed(seed)(collect)
    namespace()
    with tempfile.TemporaryDirectory() as tmp:
        old = _NS["TMP"]
        _NS["TMP"] = tmp
        try:
            collect()
        finally:
            _NS["TMP"] = old
    return cases


def _in_output(rel, out):
    """``rel`` (a path relative to the case's directory) is the command's ``--out``, inside it, or a directory
    made on the way to it (an ``--out`` with ``/`` in it is nested directories)."""
    if out is None or os.path.isabs(out):
        return False
    o, p = Path(os.path.normpath(out)), Path(rel)
    return p == o or o in p.parents or p in o.parents or o == Path(".")


def _temporaries(new, out):
    """The new files of a successful command that are temporaries left behind: a hidden name or one with
    ``tmp`` in it, except the command's own output tree's files (a report's hidden marker
    ``.errbudget-report``), where only a ``.part`` or ``.old`` (an atomic write's leftover) counts."""
    found = []
    for x in new:
        name = Path(x).name
        if not (name.startswith(".") or "tmp" in name.lower()):
            continue
        if _in_output(x, out) and not name.endswith((".part", ".old")):
            continue
        found.append(x)
    return found


def run_cli_case(case, python=sys.executable, timeout=180):
    """Run one CLI case in a fresh directory; its record (cls is 'ok' or a CLI_FAIL_CLASSES entry)."""
    argv, cfg, out, *more = case
    with tempfile.TemporaryDirectory(prefix="errbudget-cli-") as tmp:
        if cfg is not None:
            Path(tmp, "cfg.toml").write_bytes(cfg)
        for name, data in (more[0] if more else {}).items():
            Path(tmp, name).write_bytes(data)
        Path(tmp, "exists.npz").write_bytes(b"previous result")
        before = {p.relative_to(tmp) for p in Path(tmp).rglob("*")}
        env = _child_env(tmp)
        env.pop("PYTHONWARNINGS", None)
        shown = "errbudget " + " ".join(map(repr, argv) if more else argv) + (
            f"   # cfg.toml = {cfg!r}" if cfg is not None else "") + (
            "".join(f"   # {k} = {v[:300]!r}" for k, v in more[0].items()) if more else "")
        rec = {"entry": "cli", "repro": shown[:2000]}
        try:
            p = subprocess.run([python, "-m", "errbudget", *argv], cwd=tmp, env=env, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, timeout=timeout, stdin=subprocess.DEVNULL)
        except subprocess.TimeoutExpired:
            rec.update(cls="timeout", detail=f"over {timeout} s")
            return rec
        after = {p_.relative_to(tmp) for p_ in Path(tmp).rglob("*")}
        new = sorted(str(x) for x in after - before)
        err_lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
        rec.update(exit=p.returncode, stderr=p.stderr[-600:], stdout=p.stdout[-300:])
        exists_changed = Path(tmp, "exists.npz").exists() and Path(tmp, "exists.npz").read_bytes() != b"previous result"
        injected = active_payloads([tmp], PAYLOADS)
        if injected:
            rec["cls"] = "injection"
            rec["detail"] = "; ".join(injected)[:400]
        elif "Traceback" in p.stderr:
            rec["cls"] = "traceback"
        elif p.returncode not in (0, 2):
            rec["cls"] = "bad exit code"
        elif p.returncode == 2 and sum(ln.startswith("Error:") for ln in err_lines) != 1:
            rec["cls"] = "not one Error: line"
        elif p.returncode == 2 and [ln for ln in err_lines if not (ln.startswith(("Error:", "Usage:", "Try ")))]:
            rec["cls"] = "stderr noise"
        elif p.returncode == 0 and _clean_tqdm(p.stderr):
            rec["cls"] = "stderr noise"
        elif p.returncode == 0 and re.search(r"\b(nan|inf)\b", p.stdout, re.I):
            rec["cls"] = "nan printed"
        elif p.returncode == 2 and new:
            rec["cls"] = "file left behind"
            rec["detail"] = f"after exit 2: {new}"
        elif p.returncode == 0 and _temporaries(new, out):
            rec["cls"] = "file left behind"
            rec["detail"] = f"temporary files: {_temporaries(new, out)} (of {new})"
        elif exists_changed and "--force" not in argv:
            rec["cls"] = "file left behind"
            rec["detail"] = "exists.npz was overwritten without --force"
        else:
            rec["cls"] = "ok"
        return rec


#: CLI cases run before the drawn ones: issue 9's reproducers (a run too large, a subnormal dt, a degenerate
#: layout on an axis, an existing --out without --force, a config with nonlinear = "false")
EXPLICIT_CLI = [
    (["simulate", "--duration", "1e12", "--out", "run.npz", "--no-progress"], None, "run.npz"),
    (["simulate", "--dt", "5e-324", "--duration", "1", "--out", "run.npz", "--no-progress"], None, "run.npz"),
    (["simulate", "cfg.toml", "--out", "run.npz", "--no-progress"],
     b'[array]\nlayout = "nine_single_axis"\n[motion]\nomega = [1.0, 0.0, 0.0]\n[sensors]\nresolution = 0.0\n'
     b'drift_per_day = 0.0\n[run]\nduration = 10.0\ndt = 1.0\n', "run.npz"),
    (["simulate", "--duration", "1", "--out", "exists.npz", "--no-progress"], None, "exists.npz"),
    (["budget", "cfg.toml"], b'[array]\nlayout = "elements"\npositions = [[0, 0, 0], [1, 0, 0], [0, 1, 0], '
     b'[0, 0, 1]]\ndirections = [[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1]]\nnonlinear = "false"\n', None),
]


def run_cli_fuzz(n, seed=0, derandomize=False, workers=2, python=sys.executable, explicit=True):
    """The explicit cases (unless ``explicit=False``) and ``n`` drawn ones, run ``workers`` at a time."""
    from concurrent.futures import ThreadPoolExecutor

    cases = (list(EXPLICIT_CLI) if explicit else []) + cli_cases(n, seed, derandomize)
    with ThreadPoolExecutor(max_workers=workers) as pool:
        return list(pool.map(lambda c: run_cli_case(c, python), cases))


# =========================================================================== reports
def group_key(rec):
    """A root-cause key: class, exception type (or warning), errbudget location, normalised message."""
    msg = rec.get("message") or rec.get("detail") or ""
    norm = re.sub(r"'[^']*'|\"[^\"]*\"", "'…'", msg)
    norm = re.sub(r"[-+]?\d[\d.e+-]*", "N", norm)[:90]
    where = rec.get("where") or rec.get("raised_at") or ""
    where = re.sub(r":\d+ in", " in", where)
    return (rec["cls"], rec.get("exc_type", ""), where, norm)


def summarize(records):
    by_entry = defaultdict(Counter)
    for r in records:
        by_entry[r["entry"]][r["cls"]] += 1
    return by_entry


def format_table(records):
    by_entry = summarize(records)
    classes = [c for c in OK_CLASSES + FAIL_CLASSES + ("skipped", "harness") if any(c in v for v in by_entry.values())]
    short = {c: c.replace("NaN/inf from ", "nan ").replace("timeout or memory blow-up", "timeout/mem")
             .replace("non-finite input accepted", "nonfinite ok").replace("undocumented warning", "undoc warn")
             .replace("documented warning", "doc warn").replace("accepted hostile input", "hostile")
             .replace("valid input", "valid") for c in classes}
    width = max(len(n) for n in by_entry) + 2
    head = f"{'entry point':<{width}}{'inputs':>7} " + " ".join(f"{short[c]:>{max(7, len(short[c]))}}" for c in classes)
    lines = [head, "-" * len(head)]
    total = Counter()
    for name in sorted(by_entry):
        cnt = by_entry[name]
        total.update(cnt)
        n = sum(v for k, v in cnt.items() if k not in ("skipped", "harness"))
        lines.append(f"{name:<{width}}{n:>7} " + " ".join(f"{cnt.get(c, 0):>{max(7, len(short[c]))}}" for c in classes))
    n = sum(v for k, v in total.items() if k not in ("skipped", "harness"))
    lines.append("-" * len(head))
    lines.append(f"{'total':<{width}}{n:>7} " + " ".join(f"{total.get(c, 0):>{max(7, len(short[c]))}}" for c in classes))
    return "\n".join(lines), total, len(by_entry)


def format_failures(records, classes=FAIL_CLASSES, limit=None):
    """One block per root cause: count, entries, the first reproducer."""
    groups = defaultdict(list)
    for r in records:
        if r["cls"] in classes:
            groups[group_key(r)].append(r)
    out = []
    for key, recs in sorted(groups.items(), key=lambda kv: (kv[0][0], -len(kv[1]))):
        r = min(recs, key=lambda x: len(x.get("repro", "")))
        entries = ", ".join(sorted({x["entry"] for x in recs}))
        what = r.get("exc_type", "") + (f" naming {r['misnamed']!r}, not a parameter" if r.get("misnamed") else "")
        msg = r.get("message") or ""
        detail = r.get("detail") or ""
        out.append(f"[{key[0]}] x{len(recs)} in {entries}: {what + ': ' if what else ''}{msg}"
                   f"{' | ' + detail if detail and detail != msg else ''}"
                   f"{'  @ ' + key[2] if key[2] else ''}\n    {r.get('repro', '')[:1500]}")
        if limit and len(out) >= limit:
            break
    return out


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "worker":
        _worker(sys.argv[2:])
    else:
        print("usage: fuzz_strategies.py worker --entries A,B --counts 5,5 [--seed S] [--derandomize]")
