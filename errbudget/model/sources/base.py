"""The record of an error source (:class:`Source`) and the helpers its budget rows share.

Every entry of :data:`errbudget.model.sources.SOURCES` is an instance of a subclass of
:class:`Source`. The class's docstring says what a source can express and at which stage of
the sensor's reading it acts; each consumer (the simulator, the ensemble, the linearised and
the Allan budgets, the trajectory route, the report's tolerances, the configuration) loops over
the records and reads these declarations, so that a new source is one record.
"""
from __future__ import annotations

from dataclasses import dataclass

from .hooks import StageHooks


__all__ = ["STAGES", "NoBlock", "Source", "Tolerance", "column"]

#: the stages of a reading a source acts at, in the order the reading is made (see :class:`Source`)
STAGES = {
    "force": "the specific force at the body origin (a condition of the run: it sets s)",
    "geometry": "the true position, sensing direction and gain of each element (static: the reading formula's "
                "factors, drawn once per run)",
    "transfer": "what the sensor makes of the specific force over time: an instantaneous sample, or a window "
                "average (an atom interferometer's pulse sequence, :meth:`Source.transfer`)",
    "schedule": "the instant each head is sampled at: t_n = n dt, or a stated delay after it "
                "(:meth:`Source.sample_delays`)",
    "additive": "an error added to each element's reading, sample by sample (white noise, drift, the noise "
                "processes, the turn-on bias)",
    "output": "the mapping of the sensed value to the output (the range, not a clip; an atom head's fringe, "
              ":meth:`Source.output`)",
}


@dataclass(frozen=True)
class Tolerance:
    """How the report's tolerance section varies one source.

    The rows of :data:`errbudget.experiments.assessment.TOLERANCE_SOURCES`.

    Attributes
    ----------
    key : str
        The tolerance's name in the report.
    label : str
        Its words in the report.
    unit : str
        The unit its size is given in.
    keyword : str
        The keyword of :class:`~errbudget.model.sources.SensorErrors` the size sets.
    rank : float
        Its place in the report's list (ascending).
    search_max : float
        The largest size searched, in ``unit`` per unit of the |omega| scale.
    """

    key: str
    label: str
    unit: str
    keyword: str
    rank: float
    search_max: float


class Source(StageHooks):
    """One error source (or reading condition): a row of :data:`errbudget.model.sources.SOURCES`.

    Its attributes are class attributes, set by each record.

    What a source can express. The reading of element ``e`` at ``t_n`` is made in stages (:data:`STAGES`): the specific
    force (``'force'``), the element's true position, direction and gain (``'geometry'``), the
    instant it is sampled at (``'schedule'``), the errors added to the reading (``'additive'``)
    and the output mapping (``'output'``). A source declares its stage (:attr:`stage`) and
    whether it is a term of the reading formula (:attr:`in_formula`): a source inside the
    formula changes ``y_e(t_n)`` through its symbols (:meth:`apply_symbolic`), so the compiled
    Jacobians, the linearised budget and the Allan budget see it with no change of theirs; its
    static draw enters through :meth:`apply_design` (``'geometry'``) or its series through
    :meth:`process` (``'additive'``). A source outside the formula (a per-head time offset, a
    clipping range) changes when or how the formula is read; the simulator's stage applies it.
    A delay (stage ``'schedule'``) says each element's delay (:meth:`sample_delays`): the
    simulator reads the formula at the delayed instant, the linearised consumers take
    ``delay * dy/dt`` (the budget from the configuration's omega and alpha, the trajectory route
    along the motion). The range changes no reading. A source fixed within a run (:attr:`constant`) is a constant offset of omega_hat at
    a constant rotation: it reaches omega_hat through the Jacobian block :attr:`offset_block`
    with the vector :meth:`offset_vector`, which is how the analytic Allan budget and the
    trajectory route take it (every such source, without naming it). A source varied by the
    report's tolerance section declares it (:attr:`tolerance`).

    Attributes
    ----------
    name : str
        Key: budget rows, Jacobian blocks and random streams are named by it.
    kind : {'static', 'process', 'condition'}
        Static sources are drawn once and change the true design rows; processes add
        to the readings over time; conditions set the specific force.
    stage : str
        A key of :data:`STAGES`: where in the reading the source acts.
    in_formula : bool
        True if the source is a term of the reading formula (its symbols, :meth:`apply_symbolic`).
    constant : bool
        True if the source is fixed within a run (drawn once, no Allan variance of its own at a
        constant rotation): position, misalignment, scale factor, turn-on bias.
    offset_block : str
        For a constant source: the Jacobian block it reaches omega_hat through (its own, or
        ``'noise'`` for an additive offset); ``''`` otherwise.
    tolerance : Tolerance or None
        The report's tolerance of the source, or None (not varied).
    has_block : bool
        The source has symbols of its own, hence a Jacobian block.
    per : {'element', 'head', 'array'}
        What one block entry belongs to (its Jacobian block has ``dim`` entries per
        element, per head, or ``dim`` for the array).
    dim : int
        Entries of the block per element or head.
    stream : int
        Index of the source's static random stream (``SeedSequence.spawn``); fixed
        per source, so adding a source changes no other source's numbers.
    process_stream : int
        Processes: index of the run's stream their draws in time come from (the
        simulator's ``SeedSequence(seed).spawn``); fixed per source; -1 for a process
        that draws nothing in time (a constant such as the turn-on bias).
    params : tuple of Param
    config_keys : tuple of ConfigKey
    reads_rotation : bool
        Processes: the value scales with the window-mean angular velocity (:meth:`process`).
    atom_part : bool
        Processes: an error of an atom head's atom measurement, not of its classical
        accelerometer (a hybrid head's fringe tells the two apart, :meth:`output`).
    """

    name = ""
    kind = "static"
    stage = "geometry"
    in_formula = True
    constant = False
    offset_block = ""
    tolerance = None
    per = "head"
    dim = 3
    has_block = True
    stream = -1
    process_stream = -1
    params = ()
    config_keys = ()
    reads_rotation = False
    atom_part = False

    # -- what is asked for
    def active(self, errors):
        """True if ``errors`` switch this source on.

        Parameters
        ----------
        errors : SensorErrors
        """
        raise NotImplementedError

    # -- drawing and the readings
    def realize(self, errors, array, rng, worst_axis=None, members=None):
        """Draw the source's static part for one array.

        Parameters
        ----------
        errors : SensorErrors
        array : errbudget.Array
        rng : numpy.random.Generator
            The source's own stream.
        worst_axis : ndarray, shape (3,), optional
            The axis of a 'worst' bias pattern left without one.
        members : int, optional
            Draw this many independent realisations at once (an ensemble): every
            value gets a leading axis of this length.

        Returns
        -------
        dict of ndarray
            Named values, merged into :class:`RealizedErrors`.
        """
        return {}

    def apply_design(self, values, array, positions, directions, gain):
        """Static sources: change the true positions, sensing directions and gains of the elements.

        Parameters
        ----------
        values : dict of ndarray
            The static draw (:meth:`realize`; stacked draws have a leading axis).
        array : errbudget.Array
        positions : ndarray, shape (..., E, 3)
            m.
        directions : ndarray, shape (..., E, 3)
            Unit sensing directions.
        gain : ndarray, shape (..., E)
            Gain of each element (1 without scale-factor error).

        Returns
        -------
        tuple of ndarray
            The changed ``(positions, directions, gain)``.
        """
        return positions, directions, gain

    def sample_delays(self, values, array):
        """Stage ``'schedule'``: each head's sampling delay after ``n dt`` in one draw, or None (on time).

        A delayed head's elements read the formula at ``t_n + delay`` (the simulator samples the
        motion there, :class:`errbudget.model.readings.ReadingModel`); the linearised consumers
        take ``delay * dy/dt`` as an error of their readings. The default: None.

        Parameters
        ----------
        values : dict of ndarray
            One static draw (:meth:`realize`).
        array : errbudget.Array

        Returns
        -------
        ndarray, shape (S,) or None
            s.
        """
        return None

    def process(self, values, array, dt, rng):
        """Processes: the two steps of one run's additive readings, or None when they are zero.

        Parameters
        ----------
        values : dict of ndarray
            The run's static draw.
        array : errbudget.Array
        dt : float
            s.
        rng : numpy.random.Generator
            The process's own stream, drawn in time order.

        Returns
        -------
        (draw, value) or None
            ``draw(n0, m)`` draws the random numbers of samples ``n0 .. n0 + m - 1``
            (only from ``rng``: the simulator runs it in a background thread, ahead of
            the estimator); ``value(n0, m, drawn)`` turns them into the additive
            readings, ndarray (m, E), m/s^2. Both are called in time order. A record with
            ``reads_rotation`` True takes ``value(n0, m, drawn, omega_bar)``, the window-mean
            angular velocity of each element (m, E, 3), rad/s, or None where it is not known
            (its gain at rest): the contrast of an atom head's shot.
        """
        return None

    def marginal(self, values, array, duration, rng):
        """Processes: additive readings at time ``duration`` for stacked draws (an ensemble).

        Parameters
        ----------
        values : dict of ndarray
            Stacked static draws (leading axis n).
        array : errbudget.Array
        duration : float
            s since the process started.
        rng : numpy.random.Generator

        Returns
        -------
        ndarray, shape (n, E), or None
            m/s^2.
        """
        return None

    # -- symbolic term
    def symbols(self):
        """The block's symbols for one element or head: a list of ``dim`` SymPy symbols."""
        import sympy as sp

        return list(sp.symbols(f"{self.name}_0:{self.dim}", real=True))

    def apply_symbolic(self, terms, sym):
        """Change the reading's terms by this source's symbols (SymPy).

        Parameters
        ----------
        terms : dict
            ``r`` (position), ``d`` (sensing direction), ``d0`` (nominal direction),
            ``s`` (specific force), ``gain``, ``add`` (additive part); changed in place.
        sym : list of sympy.Symbol
            :meth:`symbols`.
        """
        raise NotImplementedError

    def block_size(self, array):
        """Columns of the source's Jacobian block for an array.

        Parameters
        ----------
        array : errbudget.Array
        """
        n = {"element": array.n_elements, "head": array.n_sensors, "array": 1}[self.per]
        return n * self.dim

    # -- budget
    def moments(self, errors, values, J, ctx):
        """Rows of the linearised budget for n configurations.

        Parameters
        ----------
        errors : SensorErrors
        values : dict of ndarray
            One realisation (:meth:`realize`, directions given or drawn with seed 0).
        J : ndarray, shape (n, 3, block size)
            d omega_hat / d (this block) at zero error.
        ctx : dict
            ``average`` (samples of white-noise averaging), ``duration`` (s or None),
            ``worst_axes`` ((n, 3) or None), ``array``, ``s_force`` (m/s^2), ``omega`` and
            ``alpha`` ((n, 3), rad/s and rad/s^2), ``blocks`` (every Jacobian block assembled),
            ``assumptions`` (a list a row may append its approximation to).

        Returns
        -------
        list of dict
            Each with ``source``, ``label``, ``size``, ``unit``, ``kind`` ('random' or
            'systematic'), ``covariance`` (n, 3, 3) and ``offset`` (n, 3).
        """
        return []

    def budget_blocks(self):
        """The Jacobian blocks :meth:`moments` reads (tuple of str): its own, or ``'noise'`` without one.

        The linearised budget assembles the blocks of the sources switched on only; a source whose rows read
        other blocks of ``ctx['blocks']`` names them here.
        """
        return (self.name,) if self.has_block else ("noise",)

    def block_vector(self, values):
        """Static sources with a block: the block's values of one draw, shape (block size,), or None.

        ``d omega_hat = J_block @ block_vector`` to first order (the realised error of one run).

        Parameters
        ----------
        values : dict of ndarray
            One static draw (:meth:`realize`).
        """
        return None

    def offset_vector(self, values):
        """Constant sources: the vector of one draw that reaches omega_hat through :attr:`offset_block`.

        ``d omega_hat = J[offset_block] @ offset_vector`` to first order; the default is
        :meth:`block_vector` (a static source through its own block).

        Parameters
        ----------
        values : dict of ndarray
            One static draw (:meth:`realize`).

        Returns
        -------
        ndarray, shape (block size,) or None
        """
        return self.block_vector(values)

    def needs_worst_axis(self, errors):
        """True if a 'worst' pattern of this source is left without an axis (the run must find it).

        Parameters
        ----------
        errors : SensorErrors
        """
        return False

    def allan_terms(self, errors, values, J, ctx):
        """Processes: the terms of the analytic Allan budget (:mod:`errbudget.analysis.allan_budget`).

        Parameters
        ----------
        errors : SensorErrors
        values : dict of ndarray
            One realisation (as for :meth:`moments`).
        J : ndarray, shape (n, 3, E)
            ``d omega_hat / d y`` at n configurations, rad/s per m/s^2.
        ctx : dict
            ``array``, ``dt`` (s), ``worst_axes`` ((n, 3) or None).

        Returns
        -------
        list of dict
            Each with ``source``, ``process`` (a kind of :mod:`errbudget.model.noise`),
            ``label``, ``model`` (the unit process) and ``gains`` (n, 3, 3): the Allan
            variance of component i of omega_hat is ``gains[:, i, i] * model.avar(tau)``.
            Static sources are constant offsets of omega_hat at a constant rotation (no
            Allan variance): none.
        """
        return []

    def check(self, errors):
        """Checks across the keywords of ``errors`` (ValueError naming one); the default checks nothing.

        Parameters
        ----------
        errors : SensorErrors
        """

    # -- configuration and text
    def from_config(self, table, array, where):
        """SensorErrors keywords from a ``[sensors]`` table (keys of :attr:`config_keys`).

        Parameters
        ----------
        table : dict
            The table as parsed from TOML.
        array : errbudget.Array
            The configuration's array (per-element values are checked against it).
        where : str
            Prefix of error messages, ``'config [sensors]'``.

        Returns
        -------
        dict
        """
        return {}

    def describe(self, errors):
        """A few words for a one-line description of ``errors``, or None when off.

        Parameters
        ----------
        errors : SensorErrors
        """
        return None


class NoBlock(Source):
    """A record without symbols of its own: no Jacobian block and no term in the reading formula's symbols.

    A condition that enters through another block (gravity, through the specific force's), a
    property that changes no reading (the range), a source outside the formula (a sampling
    delay, :meth:`Source.sample_delays`).
    """

    has_block = False

    def symbols(self):
        return []

    def block_size(self, array):
        return 0

    def apply_symbolic(self, terms, sym):
        pass


def column(sym):
    """The symbols as a SymPy column matrix.

    Parameters
    ----------
    sym : list of sympy.Symbol

    Returns
    -------
    sympy.Matrix
    """
    import sympy as sp

    return sp.Matrix(sym)
