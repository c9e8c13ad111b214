"""The reading model, written once: what every element of an array reads, as five stages.

.. math::

    y_e(t_{n,h}) = Q\\Big( \\big(T\\, G_{true} x\\big)_e(t_{n,h}) + \\sum_p n_{p,e}(t_{n,h}) \\Big), \\qquad
    x = [\\mathrm{vec}(W(\\omega, \\alpha));\\ s(t)]

for element ``e`` on head ``h`` at its ``n``-th sample. One run's model is a
:class:`ReadingModel`; the simulator, the Allan budget's check and the datasheet's tests
read through it. Each stage is a named object with a contract: what it may and may not
do, so that a new sensor or error source changes one stage and leaves the others (and
the estimators) alone.

The sensor pipeline
-------------------
1. **Specific force at each element** (:class:`Kinematics`, kinematics). From the
   motion's samples ``omega, alpha`` (m, 3), the specific force every real element
   senses along its real axis, ``f_e = g_e d_e . (s + W r_e)`` (m, E), m/s^2: the design
   rows ``G_true`` (E, 12) of the displaced, misaligned, scaled elements (every static
   source of :data:`errbudget.model.sources.SOURCES` applied in order: :func:`true_design`)
   times ``x``; ``s(t) = specific_force - R(t)^T g``, the attitude R following the
   motion from ``R(0) = I`` (:func:`fill_x_true`). *May*: read the motion's samples and
   the static draw; carry the attitude from chunk to chunk (so it is called in time
   order). *May not*: draw random numbers, read another sample's motion than its own
   (beyond the attitude's recurrence), or know the sensor's bandwidth or clock.
2. **The sensor's transfer** (:mod:`errbudget.model.transfer`). What the sensor makes of
   the specific force over time before it is sampled: instantaneous (:class:`InstantaneousTransfer`,
   the identity), or a window average (:class:`WindowTransfer`: an atom interferometer's pulse
   sequence, given by the ``'transfer'`` record :data:`~errbudget.model.sources.atom_head.ATOM_HEAD`),
   whose readings are stage 1 evaluated at the window's quadrature nodes along the motion and
   weighted (:meth:`Kinematics.window_mean`); the sample's instant is then its window's centre,
   the first window beginning at ``t = 0``. *May*: act along time, per element, linearly.
   *May not*: mix elements, draw random numbers, or change the number of samples.
3. **The sampling schedule** (:class:`UniformSchedule`). The sample instants of each
   head: ``t_n = n dt`` for ``n = 0 .. N - 1`` plus the head's delay, the sum of the
   ``'schedule'`` records' :meth:`~errbudget.model.sources.Source.sample_delays` (zero
   unless a delay is given: every head then reads at the same instants, ``common``,
   and the motion is sampled once per instant; ``head_times`` is (m, S)); dead time is a
   cycle ``dt`` longer than stage 2's window. A delayed head's specific force is stage 1 at its own instants, its attitude
   carried from its first one. *May*: set the instants per head, from the sample index
   and the static draw. *May not*: depend on the motion or on random numbers (a random
   clock jitter would be an error process of its own stream).
4. **The error processes** (:class:`ErrorProcesses`). Every ``kind == 'process'``
   source (white noise, bias drift and walk, bias instability, random walk,
   Gauss-Markov, quantisation noise...) adds its values, in the fixed order of
   ``SOURCES``, each drawn from its own stream (``process_stream``) in time order, so
   that the numbers depend only on the seed, never on the chunking. The draws (random
   numbers only) may run ahead in a background thread; the values are deterministic
   given the draws. *May*: draw from its own stream, carry its own state in time order,
   read the static draw and the sample index; a record with ``reads_rotation`` (an atom
   head's shot noise, whose contrast falls under rotation) reads the window-mean angular
   velocity of each element. *May not*: read the readings (an error that depends on the signal, such as a scale factor, is static and
   belongs to stage 1's ``G_true``), or touch another process's stream.
5. **The output mapping** (:class:`OutputMapping`). What the electronics make of the
   sum: a reading modulo a period (``wrap``), clipped to the range (``full_scale``),
   quantised to a step (``step``), in that order, element by element and sample by
   sample. The identity today: ``SensorErrors.full_scale`` is a record the report
   reads, not a clip, and the quantisation source is an additive noise of stage 4.
   *May*: map each reading by itself (memoryless, deterministic). *May not*: mix
   samples or elements, or draw random numbers.

Where a new source or sensor plugs in: a static error of the geometry or the gain (a
displacement, a misalignment, a cross-axis sensitivity) is a ``static`` source record
applied by :func:`true_design` (stage 1); a noise or drift that adds to the reading is a
``process`` record (stage 4); a sensor that averages the signal over a window replaces
stage 2; a head sampled late is a ``'schedule'`` record with
:meth:`~errbudget.model.sources.Source.sample_delays` (stage 3); saturation,
digitisation and phase wrapping are stage 5. The estimators see only the readings
``Y`` (m, E) and the nominal array.
"""
from __future__ import annotations

import numpy as np

from .geometry import design_rows
from .kernels import apply_design, fill_x_true, mean_x_true
from .transfer import InstantaneousTransfer, WindowTransfer
from .sources import SOURCES

__all__ = ["ErrorProcesses", "InstantaneousTransfer", "Kinematics", "OutputMapping", "ReadingModel", "UniformSchedule",
           "WindowTransfer", "apply_design", "fill_x_true", "head_delays", "mean_x_true", "true_design"]


def head_delays(array, real):
    """Each head's sampling delay after ``n dt``: the sum of the records' delays.

    Every record's :meth:`~errbudget.model.sources.Source.sample_delays` (stage 3).

    Parameters
    ----------
    array : errbudget.Array
        The nominal array.
    real : errbudget.model.sources.RealizedErrors
        One draw of the static errors.

    Returns
    -------
    ndarray, shape (S,)
        s (zeros: every head on time).
    """
    out = np.zeros(array.n_sensors)
    for s in SOURCES:
        d = s.sample_delays(real.values, array)
        if d is not None:
            out = out + d
    return out


def true_design(array, real):
    """Design rows of the real (displaced, misaligned, scaled) elements.

    Parameters
    ----------
    array : errbudget.Array
        The nominal array.
    real : errbudget.model.sources.RealizedErrors
        One draw of the static errors (or stacked draws, ``members=`` of
        :meth:`errbudget.SensorErrors.realize`).

    Returns
    -------
    ndarray, shape (E, 12) or (members, E, 12)
        ``y = G x`` for ``x = [vec(W) row-major; s]``.
    """
    pos, dirs, gain = array.positions, array.directions, np.ones(array.n_elements)
    for s in SOURCES:
        if s.kind == "static":
            pos, dirs, gain = s.apply_design(real.values, array, pos, dirs, gain)
    return gain[..., None] * design_rows(pos, dirs)


# ------------------------------------------------------------------------------------------- the stages
class Kinematics:
    """Stage 1: the specific force each real element senses along its real axis.

    ``F = G_true x`` (m, E), ``x = [vec W(omega, alpha); s]`` per sample (:func:`fill_x_true`,
    :func:`apply_design`). Deterministic; with gravity it carries the attitude from chunk to
    chunk, so it is called in time order. It draws no random numbers and knows nothing of
    the sensor's transfer or clock.

    Parameters
    ----------
    array : errbudget.Array
        The nominal array.
    real : errbudget.model.sources.RealizedErrors
        The static draw (positions, directions, gains; specific force and gravity).
    dt : float
        Sample interval, s (the attitude's step).
    constant_omega : ndarray, shape (3,), optional
        The angular velocity of a constant rotation, rad/s: without gravity every sample
        then reads the same, computed once (:attr:`constant`).
    start : tuple, optional
        ``(omega0, alpha0, delay)``: the first sample is ``delay`` s after ``t = 0``, where the
        motion is ``omega0, alpha0`` ((3,), rad/s and rad/s^2): the gravity it sees is turned
        by one step of ``delay`` (a delayed head, stage 3). Default: the first sample at 0.

    Attributes
    ----------
    design : ndarray, shape (E, 12)
        ``G_true`` (:func:`true_design`).
    constant : ndarray, shape (E,) or None
        The specific force of every sample of a constant rotation without gravity, m/s^2.
    """

    def __init__(self, array, real, dt, constant_omega=None, start=None):
        self.dt = float(dt)
        self.design = true_design(array, real)
        self.n_elements = array.n_elements
        self._sf = np.asarray(real.specific_force, float)
        g = np.asarray(real.gravity, float)
        self._gb = g.copy() if np.any(g != 0) else np.zeros(0)  # body = world frame at t = 0
        if start is not None and self._gb.size:  # the attitude at the first sample, ``delay`` after t = 0
            omega0, alpha0, delay = start
            fill_x_true(np.reshape(omega0, (1, 3)), np.reshape(alpha0, (1, 3)), self._sf, self._gb, float(delay),
                        np.empty((1, 12)))
        self.constant = None
        if constant_omega is not None and self._gb.size == 0:
            x0 = np.empty((1, 12))
            fill_x_true(np.reshape(constant_omega, (1, 3)), np.zeros((1, 3)), self._sf, self._gb, self.dt, x0)
            y0 = np.empty((1, self.n_elements))
            apply_design(x0, self.design, y0)
            self.constant = y0[0]

    def __call__(self, omega, alpha):
        """The specific force of a chunk of samples, in time order.

        Parameters
        ----------
        omega, alpha : ndarray, shape (m, 3)
            True angular velocity and acceleration, rad/s and rad/s^2.

        Returns
        -------
        ndarray, shape (m, E)
            m/s^2: a fresh array, or a read-only broadcast view of :attr:`constant`.
        """
        m = len(omega)
        if self.constant is not None:
            return np.broadcast_to(self.constant, (m, self.n_elements))
        X = np.empty((m, 12))
        fill_x_true(np.ascontiguousarray(omega), np.ascontiguousarray(alpha), self._sf, self._gb, self.dt, X)
        F = np.empty((m, self.n_elements))
        apply_design(X, self.design, F)
        return F

    def window_mean(self, omega, alpha, transfer):
        """The window averages of a chunk of samples (stage 1 at the nodes of a :class:`WindowTransfer`), in time order.

        Parameters
        ----------
        omega, alpha : ndarray, shape (m K, 3)
            The motion at the nodes (:meth:`WindowTransfer.nodes`), rad/s and rad/s^2; the
            attitude (with gravity) is that of the first node of the run's first sample.
        transfer : WindowTransfer

        Returns
        -------
        ndarray, shape (m, E)
            m/s^2: a fresh array, or a read-only broadcast view of :attr:`constant`.
        """
        m = len(omega) // transfer.offsets.size
        if self.constant is not None:  # a constant reading averages to itself
            return np.broadcast_to(self.constant, (m, self.n_elements))
        X = np.empty((m, 12))
        mean_x_true(np.ascontiguousarray(omega), np.ascontiguousarray(alpha), self._sf, self._gb,
                    transfer.steps(self.dt), transfer.weights, X)
        F = np.empty((m, self.n_elements))
        apply_design(X, self.design, F)
        return F


class UniformSchedule:
    """Stage 3: the sample instants, ``t_n = n dt`` plus each head's delay (none: the same for every head).

    A schedule sets each head's instants from the sample index and the static draw (not from
    the motion or from random numbers). Without a delay all heads share them (:attr:`common`),
    so the motion is sampled once per instant. Dead time is a sample interval longer than the
    transfer's window.

    Parameters
    ----------
    dt : float
        Sample interval, s.
    n_heads : int
        S, the array's sensor heads.
    offsets : array_like, shape (S,), optional
        Each head's delay after ``start + n dt``, s (default zeros).
    start : float, optional
        The first instant, s (default 0; a window transfer's half window, so that the first
        window begins at ``t = 0``).

    Attributes
    ----------
    offsets : ndarray, shape (S,)
        Each head's delay after ``start + n dt``, s.
    start : float
        s.
    """

    def __init__(self, dt, n_heads, offsets=None, start=0.0):
        self.dt = float(dt)
        self.start = float(start)
        self.offsets = np.zeros(int(n_heads)) if offsets is None else np.asarray(offsets, float).reshape(int(n_heads))

    @property
    def common(self):
        """True: every head samples at :meth:`times` (no delay)."""
        return not np.any(self.offsets)

    def times(self, n0, m):
        """The common instants ``start + n dt`` of samples ``n0 .. n0 + m - 1``.

        Parameters
        ----------
        n0 : int
            Index of the chunk's first sample.
        m : int
            Samples.

        Returns
        -------
        ndarray, shape (m,)
            s.
        """
        t = (n0 + np.arange(m)) * self.dt
        return t + self.start if self.start else t

    def head_times(self, n0, m):
        """Each head's instants of samples ``n0 .. n0 + m - 1``.

        Parameters
        ----------
        n0 : int
            Index of the chunk's first sample.
        m : int
            Samples.

        Returns
        -------
        ndarray, shape (m, S)
            s.
        """
        return self.times(n0, m)[:, None] + self.offsets


class ErrorProcesses:
    """Stage 4: the error processes that add to the readings, in the order of ``SOURCES``.

    Each ``kind == 'process'`` source record gives a ``draw`` (random numbers from its own
    stream, ``process_stream``) and a ``value`` (deterministic given the draws, with its
    own state); both are called in time order, so the numbers depend only on the seed.
    :meth:`draw` touches only the processes' streams and may run in a background thread.
    A process may not read the motion or the readings, nor another process's stream.

    Parameters
    ----------
    array : errbudget.Array
    real : errbudget.model.sources.RealizedErrors
    dt : float
        Sample interval, s.
    streams : sequence of numpy.random.SeedSequence
        The run's streams.
    """

    def __init__(self, array, real, dt, streams):
        self.n_elements = array.n_elements
        self._processes = []
        self._records = []
        for s in SOURCES:
            if s.kind == "process":
                rng = None if s.process_stream < 0 else np.random.default_rng(streams[s.process_stream])  # < 0: none
                p = s.process(real.values, array, dt, rng)
                if p is not None:
                    self._processes.append(p)
                    self._records.append(s)
        self.reads_rotation = any(s.reads_rotation for s in self._records)

    def __len__(self):
        return len(self._processes)

    def draw(self, n0, m):
        """The random numbers of samples ``n0 .. n0 + m - 1``, in time order.

        Parameters
        ----------
        n0 : int
            Index of the chunk's first sample.
        m : int
            Samples.

        Returns
        -------
        tuple
            One opaque entry per process.
        """
        return tuple(draw(n0, m) for draw, _ in self._processes)

    def values(self, n0, m, drawn=None, omega_bar=None):
        """The sum of the processes' values over a chunk, or None without a process.

        Parameters
        ----------
        n0 : int
            Index of the chunk's first sample.
        m : int
            Samples.
        drawn : tuple, optional
            :meth:`draw` for the same samples (default: drawn now).
        omega_bar : ndarray, shape (m, E, 3), optional
            The window-mean angular velocity of each element, rad/s, for the processes that read
            it (an atom head's contrast; default: their gain at rest).

        Returns
        -------
        ndarray, shape (m, E), or None
            m/s^2, a fresh array (summed in the order of the processes).
        """
        return self.split(n0, m, drawn, omega_bar, split=False)[0]

    def split(self, n0, m, drawn=None, omega_bar=None, split=True):
        """The processes' values over a chunk in two sums: the classical sensor's, and the atom measurement's.

        Parameters
        ----------
        n0, m, drawn, omega_bar
            As for :meth:`values`.
        split : bool
            False: every process in the first sum (the second None).

        Returns
        -------
        (ndarray or None, ndarray or None)
            Each shape (m, E), m/s^2, a fresh array, summed in the order of the processes; None
            where no process adds to it.
        """
        if not self._processes:
            return None, None
        drawn = self.draw(n0, m) if drawn is None else drawn
        sums = [None, None]
        for (_, value), z, s in zip(self._processes, drawn, self._records):
            v = value(n0, m, z, omega_bar) if s.reads_rotation else value(n0, m, z)
            i = int(split and s.atom_part)
            if sums[i] is None:
                sums[i] = v
            else:
                sums[i] += v
        return sums[0], sums[1]


class OutputMapping:
    """Stage 5: what the electronics make of each reading: wrap, range, quantisation.

    In that order, element by element and sample by sample: ``y`` modulo ``wrap`` into
    ``[-wrap/2, wrap/2)``, clipped to ``+-full_scale``, rounded to a multiple of ``step``
    (half to even). Memoryless and deterministic: it may not mix samples or elements, nor
    draw random numbers. With every parameter None (the default, and the simulator's
    today) it is the identity and does not touch the readings.

    Parameters
    ----------
    step : float, optional
        Quantisation step, m/s^2 (> 0).
    full_scale : float, optional
        Range, m/s^2 (> 0): readings beyond ``+-full_scale`` read ``+-full_scale``.
    wrap : float, optional
        Period of a reading known only modulo it, m/s^2 (> 0).

    Raises
    ------
    ValueError
        Naming the parameter: not a finite number > 0.
    """

    def __init__(self, step=None, full_scale=None, wrap=None):
        from .._validate import as_positive

        self.step = None if step is None else as_positive(step, "step", "m/s^2")
        self.full_scale = None if full_scale is None else as_positive(full_scale, "full_scale", "m/s^2")
        self.wrap = None if wrap is None else as_positive(wrap, "wrap", "m/s^2")

    @property
    def identity(self):
        """True when the mapping changes nothing."""
        return self.step is None and self.full_scale is None and self.wrap is None

    def __call__(self, Y):
        """The readings as output.

        Parameters
        ----------
        Y : ndarray, shape (m, E)
            m/s^2; mapped in place when writeable.

        Returns
        -------
        ndarray, shape (m, E)
            ``Y`` itself for the identity; else the mapped readings.
        """
        if self.identity:
            return Y
        Y = Y if Y.flags.writeable else np.array(Y)
        if self.wrap is not None:
            Y -= self.wrap * np.floor(Y / self.wrap + 0.5)
        if self.full_scale is not None:
            np.clip(Y, -self.full_scale, self.full_scale, out=Y)
        if self.step is not None:
            np.multiply(np.rint(Y / self.step), self.step, out=Y)
        return Y


def _add(F, add):
    """``F + add`` (either may be None: no process), in the array that may be written."""
    if add is None:
        return F if F.flags.writeable else F.copy()
    if F.flags.writeable:
        F += add
        return F
    add += F  # a read-only F (a constant rotation): the processes' fresh array takes the sum
    return add


# ----------------------------------------------------------------------------------------- the model
class ReadingModel:
    """The readings of one run of an array: the five stages of the sensor pipeline composed.

    ``Y = output(processes + transfer(kinematics(omega, alpha)))`` at the instants of the
    schedule (see the module's docstring for each stage's contract).

    Parameters
    ----------
    array : errbudget.Array
        The nominal array.
    real : errbudget.model.sources.RealizedErrors
        The static draw of the run.
    dt : float
        Sample interval, s.
    streams : sequence of numpy.random.SeedSequence
        The run's streams; process ``p`` draws from ``streams[p.process_stream]``.
    constant_omega : ndarray, shape (3,), optional
        The angular velocity of a constant rotation (rad/s): the true readings are
        then computed once, unless gravity turns with the body.
    transfer : InstantaneousTransfer or WindowTransfer, optional
        Stage 2 (default instantaneous). A window needs ``dt >= transfer.window`` (one
        shot per cycle); the schedule then starts at ``transfer.half``, so that the first
        window begins at ``t = 0``, and each sample's instant is its window's centre.

    Raises
    ------
    ValueError
        Naming ``dt``: a sample interval shorter than the window.

    Attributes
    ----------
    kinematics : Kinematics
        Stage 1.
    transfer : InstantaneousTransfer or WindowTransfer
        Stage 2.
    schedule : UniformSchedule
        Stage 3.
    processes : ErrorProcesses
        Stage 4.
    output : OutputMapping
        Stage 5 (the identity).
    design : ndarray, shape (E, 12)
        ``G_true``.
    """

    def __init__(self, array, real, dt, streams, constant_omega=None, transfer=None):
        self.array, self.real, self.dt = array, real, float(dt)
        for s in SOURCES:  # a record's stage 2 (an atom head's window)
            if transfer is None:
                transfer = s.transfer(real.values)
        self.transfer = InstantaneousTransfer() if transfer is None else transfer
        if self.transfer.window > self.dt * (1 + 1e-12):
            raise ValueError(f"dt: the sample interval (the cycle) {self.dt!r} s is shorter than the sensor's window "
                             f"{self.transfer.window!r} s (2 T + 4 tau of an atom interferometer): one shot per cycle "
                             "needs dt >= the window")
        self.kinematics = Kinematics(array, real, dt, constant_omega)
        self.schedule = UniformSchedule(dt, array.n_sensors, head_delays(array, real), start=self.transfer.half)
        self.processes = ErrorProcesses(array, real, dt, streams)
        self.output = OutputMapping()
        fringes = [f for f in (s.output(real.values, array) for s in SOURCES) if f is not None]
        #: stage 5 of atom heads (:class:`errbudget.model.sources.atom_head.Fringe`), or None
        self.fringe = fringes[0] if fringes else None
        probe = np.zeros((1, array.n_elements, 3))  # the records whose reading error the rotation sets
        self._rotation = [s for s in SOURCES if s.rotation_terms(real.values, array, probe) is not None]
        self._needs_omega = bool(self._rotation) or self.processes.reads_rotation
        self._constant_omega = constant_omega
        self._windowed = self.transfer.window > 0
        self._heads = None  # [(delay, element columns, Kinematics)], made at the first chunk that needs them

    @property
    def design(self):
        """``G_true``, shape (E, 12)."""
        return self.kinematics.design

    def draw(self, n0, m):
        """The random numbers of samples ``n0 .. n0 + m - 1``, for :meth:`readings`.

        Call in time order; it touches only the processes' own streams, so it may run in
        a background thread while the previous chunk is being estimated.

        Parameters
        ----------
        n0 : int
            Index of the first sample.
        m : int
            Samples.

        Returns
        -------
        tuple
            One entry per process (opaque).
        """
        return self.processes.draw(n0, m)

    def additive(self, n0, m, drawn=None, omega_bar=None):
        """The processes' additive readings of a chunk (the readings' errors from noise and biases), in time order.

        Parameters
        ----------
        n0 : int
            Index of the chunk's first sample.
        m : int
            Samples.
        drawn : tuple, optional
            :meth:`draw` for the same samples (default: drawn now).
        omega_bar : ndarray, shape (m, E, 3), optional
            The angular velocity each element's reading averages, rad/s, for the processes that read it (an
            atom head's contrast; default: their gain at rest).

        Returns
        -------
        ndarray, shape (m, E)
            m/s^2 (zeros without a process); the same numbers as in :meth:`readings`.
        """
        add = self.processes.values(n0, m, drawn, omega_bar)
        return np.zeros((m, self.array.n_elements)) if add is None else add

    def readings(self, omega, alpha, n0=0, drawn=None):
        """The readings of a chunk of samples, in time order, every head at the common instants.

        A delayed schedule (stage 3) or a window transfer (stage 2) needs the motion at other
        instants than the samples': :meth:`sample`.

        Parameters
        ----------
        omega, alpha : ndarray, shape (m, 3)
            True angular velocity and acceleration at the schedule's instants, rad/s and
            rad/s^2.
        n0 : int
            Index of the chunk's first sample.
        drawn : tuple, optional
            :meth:`draw` for the same samples (default: drawn now).

        Returns
        -------
        ndarray, shape (m, E)
            m/s^2, a fresh array.

        Raises
        ------
        ValueError
            Naming ``transfer``: a window transfer (its readings need the motion inside each
            window: :meth:`sample`).
        """
        if self._windowed:
            raise ValueError("transfer: a window average needs the motion inside each window; use "
                             "ReadingModel.sample(motion, ...)")
        return self._after_kinematics(self.kinematics(omega, alpha), n0, drawn)

    def sample(self, motion, n0, m, drawn=None):
        """One chunk through the whole pipeline: the instants, the motion there, the readings.

        Parameters
        ----------
        motion : errbudget.model.motion.Motion
        n0 : int
            Index of the chunk's first sample.
        m : int
            Samples.
        drawn : tuple, optional
            :meth:`draw` for the same samples (default: drawn now).

        Returns
        -------
        t : ndarray, shape (m,)
            The instants, s.
        omega, alpha : ndarray, shape (m, 3)
            The motion at ``t``, rad/s and rad/s^2.
        Y : ndarray, shape (m, E)
            The readings, m/s^2.
        """
        t = self.schedule.times(n0, m)
        omega, alpha = motion.sample(t)
        if self.schedule.common and not self._windowed:
            F = self.kinematics(omega, alpha)
            wbar = np.broadcast_to(omega[:, None, :], (m, self.array.n_elements, 3)) if self._needs_omega else None
        else:
            F, wbar = self._force(motion, t, omega, alpha)
        return t, omega, alpha, self._after_kinematics(F, n0, drawn, wbar)

    def _after_kinematics(self, F, n0, drawn, wbar=None):
        """Stages 2, 4 and 5 on stage 1's specific force ``F`` (m, E) of the chunk from ``n0``: the readings.

        ``wbar`` (m, E, 3): the angular velocity each element's reading averages, rad/s, for the
        errors the rotation sets (None: not needed).
        """
        fringe = self.fringe
        if fringe is None and not self._needs_omega:
            add = self.processes.values(n0, len(F), drawn)
            return self.output(_add(self.transfer(F, n0) if not self._windowed else F, add))
        hybrid = fringe is not None and fringe.head.hybrid
        classical, atom = self.processes.split(n0, len(F), drawn, wbar, split=hybrid)
        rot = None
        for s in self._rotation:
            r = s.rotation_terms(self.real.values, self.array, wbar)
            rot = r if rot is None else rot + r
        if hybrid:  # the atom measurement and the classical accelerometer that tracks its fringe
            a = F + rot if rot is not None else np.array(F)
            if atom is not None:
                a += atom
            return self.output(fringe(a, _add(F, classical)))
        Y = _add(_add(F, classical), atom)
        if rot is not None:
            Y += rot
        return self.output(Y if fringe is None else fringe(Y))

    def _first_node(self, delay):
        """The time of a head's first evaluation of stage 1 (its first sample's first node), s."""
        return self.schedule.start + delay + (self.transfer.offsets[0] if self._windowed else 0.0)

    def _force(self, motion, t, omega, alpha):
        """Stage 1 at each head's own instants (a delayed schedule), or at its window's nodes.

        Returns ``F`` (m, E), m/s^2, and the angular velocity each element's reading averages
        (m, E, 3), rad/s, or None when no error needs it.
        """
        offsets = self.schedule.offsets
        if self._heads is None:  # one Kinematics per distinct delay, its attitude from its first instant
            w0, a0 = motion.sample(np.zeros(1))
            self._heads = []
            for d in np.unique(offsets):
                first = self._first_node(d)
                kin = (self.kinematics if first == 0 else
                       Kinematics(self.array, self.real, self.dt, self._constant_omega, (w0[0], a0[0], first)))
                self._heads.append((d, np.flatnonzero(offsets[self.array.sensor] == d), kin))
        end = float(t[-1] + offsets.max() + (self.transfer.offsets[-1] if self._windowed else 0.0))
        motion.check_duration(end)  # a head read (or a window ending) after the motion's end: named
        m, E = len(t), self.array.n_elements
        F = np.empty((m, E))
        wbar = np.empty((m, E, 3)) if self._needs_omega else None
        for d, cols, kin in self._heads:
            if self._windowed:
                om, al = motion.sample(self.transfer.nodes(t + d))
                F[:, cols] = kin.window_mean(om, al, self.transfer)[:, cols]
                if wbar is not None:  # the window mean of omega (the weights sum to 1)
                    wbar[:, cols] = np.einsum("mki,k->mi", om.reshape(m, -1, 3), self.transfer.weights)[:, None, :]
            else:
                om, al = (omega, alpha) if d == 0 else motion.sample(t + d)
                F[:, cols] = kin(om, al)[:, cols]
                if wbar is not None:
                    wbar[:, cols] = om[:, None, :]
        return F, wbar
