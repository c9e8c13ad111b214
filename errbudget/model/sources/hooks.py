"""The hooks of a source record at the stages a window-averaged sensor adds (:class:`StageHooks`).

:class:`~errbudget.model.sources.base.Source` inherits them; each returns "nothing" by default, so a
record that is not such a sensor declares none. The atom heads' records
(:mod:`~errbudget.model.sources.atom_head`, :mod:`~errbudget.model.sources.atom_fringe`) give them.
"""
from __future__ import annotations

__all__ = ["StageHooks"]


class StageHooks:
    """The stage hooks of a record: the sensor's window, its run checks, rotation terms, noise scales, output."""

    def transfer(self, values):
        """Stage ``'transfer'``: the sensor's window, or None (an instantaneous sample).

        At most one record of a run gives one.

        Parameters
        ----------
        values : dict
            One static draw (:meth:`~errbudget.model.sources.base.Source.realize`).

        Returns
        -------
        errbudget.model.transfer.WindowTransfer or None
        """
        return None

    def window_curvature(self, values):
        """Stage ``'transfer'``: ``c`` of the error ``c d^2y/dt^2`` of a window read as the sample at its centre.

        To second order (an atom head's ``T^2/12`` for short pulses); the trajectory route adds it.

        Parameters
        ----------
        values : dict
            One static draw.

        Returns
        -------
        float
            s^2 (0: no window).
        """
        return 0.0

    def check_dt(self, errors, dt):
        """Check a run's sample interval against the keywords (ValueError naming ``dt``).

        Parameters
        ----------
        errors : SensorErrors
        dt : float
            s.

        Returns
        -------
        float
            How long after the instant ``(n - 1) dt`` of its last sample a run of n samples reads the
            motion, s (an atom head's window; default 0).
        """
        return 0.0

    def rotation_terms(self, values, array, omega_bar):
        """Stage ``'force'``: the reading error the rotation sets (an atom head's Coriolis bias), or None.

        Parameters
        ----------
        values : dict
            One static draw.
        array : errbudget.Array
        omega_bar : ndarray, shape (m, E, 3)
            The angular velocity each element's reading averages (its window mean), rad/s.

        Returns
        -------
        ndarray, shape (m, E), or None
            m/s^2.
        """
        return None

    def noise_scale(self, values, array, omega):
        """Processes with ``reads_rotation``: their white sigma at rest and its factor under rotation, or None.

        Parameters
        ----------
        values : dict
            One static draw.
        array : errbudget.Array
        omega : ndarray, shape (m, 3)
            The angular velocity of each sample, rad/s.

        Returns
        -------
        (ndarray, shape (E,), ndarray, shape (m, E)) or None
            m/s^2, and the dimensionless factor.
        """
        return None

    def output(self, values, array):
        """Stage ``'output'``: a stateful mapping of each element's readings in time order, or None.

        Parameters
        ----------
        values : dict
            One static draw.
        array : errbudget.Array

        Returns
        -------
        callable or None
            ``f(atom, classical=None) -> readings`` (:class:`errbudget.model.sources.Fringe`).
        """
        return None
