"""A study as independent calls and the function that assembles their results.

Every experiment of the paper is a :class:`Plan`: its calls (module-level functions
with keyword arguments, so that they can be sent to another process) depend on
nothing but their arguments, and ``assemble`` turns their results, in the order of the
calls, into the experiment's record. :meth:`Plan.run` runs the calls here, one after
the other; :func:`errbudget.experiments.engine.run_plans` runs the calls of several plans at
once on a Dask cluster (the engine of :func:`errbudget.sweep`). The numbers are the same
either way: a call's random streams come from its own arguments (seeds), never from
the order or the process it runs in.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

__all__ = ["Call", "Plan", "timed"]


@dataclass(frozen=True)
class Call:
    """One independent piece of a study: ``func(**kwargs)``.

    Attributes
    ----------
    func : callable
        A module-level function (picklable by reference).
    kwargs : dict
        Its keyword arguments (numbers, strings, tuples, arrays: picklable).
    """

    func: object
    kwargs: dict = field(default_factory=dict)

    def __call__(self):
        """Run the call here.

        Returns
        -------
        object
            ``func(**kwargs)``.
        """
        return self.func(**self.kwargs)


@dataclass
class Plan:
    """A study: its calls and how their results make its record.

    Attributes
    ----------
    name : str
        For progress and errors (e.g. ``'fig4'``).
    calls : list of Call
    assemble : callable
        ``assemble(results)`` with ``results`` the list of the calls' results, in the
        calls' order; returns the study's record.
    """

    name: str
    calls: list
    assemble: object

    def run(self, progress=False):
        """Run every call in this process, in order, and assemble.

        Parameters
        ----------
        progress : bool
            A tqdm bar over the calls, on stderr.

        Returns
        -------
        object
            The study's record.
        """
        calls = self.calls
        if progress:
            from tqdm import tqdm

            calls = tqdm(calls, desc=self.name, unit="call")
        return self.assemble([c() for c in calls])

    @classmethod
    def combine(cls, name, plans, assemble):
        """One plan of several: their calls in turn, each assembled by its own plan.

        Parameters
        ----------
        name : str
        plans : sequence of Plan
        assemble : callable
            ``assemble(records)``, ``records`` the sub-plans' records in order.

        Returns
        -------
        Plan
        """
        plans = list(plans)
        counts = [len(p.calls) for p in plans]

        def whole(results):
            records, k = [], 0
            for p, n in zip(plans, counts):
                records.append(p.assemble(results[k:k + n]))
                k += n
            return assemble(records)

        return cls(name, [c for p in plans for c in p.calls], whole)


def timed(func, **kwargs):
    """``(func(**kwargs), wall seconds)``: a call whose time the assembled record reports.

    Parameters
    ----------
    func : callable
    **kwargs
        Its arguments.

    Returns
    -------
    (object, float)
        The result and the wall time of the call, s (where it ran).
    """
    t0 = time.perf_counter()
    out = func(**kwargs)
    return out, time.perf_counter() - t0
