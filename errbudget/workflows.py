"""The workflows of a run configuration: its assessment and its report.

:class:`errbudget.config.RunConfig` is what a configuration says (parsed and checked:
:mod:`errbudget.config`); what is done with it lives here, above the experiments and the
report it calls: :func:`assess_config` (``RunConfig.assess``), :func:`report_config`
(``RunConfig.report``, ``errbudget report``) and the work budget of the ``[report]``
section (:func:`check_report_work`, called by the parser).
"""
from __future__ import annotations

from .errors import relabel
from ._validate import check_work

__all__ = ["ASSESS_LABELS", "assess_config", "check_report_work", "report_config"]

#: the parameters of :func:`errbudget.experiments.assessment.assess` a configuration's sections give -> their
#: labels in messages
ASSESS_LABELS = {"motion": "config [motion]", "errors": "config [sensors]", "omega": "config [array]",
                 "array": "config [array]"}


def assess_config(cfg, mc=False, **kwargs):
    """Assess a configuration: the numbers of the error-budget report (:meth:`errbudget.config.RunConfig.assess`).

    Parameters
    ----------
    cfg : errbudget.config.RunConfig
    mc : bool
        Also simulate the run and compare its Allan deviation with the budget.
    **kwargs
        Passed to :func:`errbudget.experiments.assessment.assess`, over the
        configuration's ``report_options``.

    Returns
    -------
    errbudget.experiments.assessment.Assessment
    """
    from .experiments.assessment import assess

    r = cfg.run
    if mc is True:  # the whole run simulated, before the work
        check_work(float(cfg.n_samples), "config [run] duration", f"the report's simulated run of "
                   f"{cfg.n_samples:.4g} samples", hint="a shorter run, or the report without --mc")
    try:
        return assess(cfg.array, cfg.motion, cfg.errors, duration=r["duration"], dt=r["dt"],
                      estimator=r["estimator"], prior=r["prior"], seed=r["seed"], mc=mc,
                      full_scale=getattr(cfg.errors, "full_scale", None),
                      **{**cfg.report_options, **kwargs})
    except ValueError as exc:  # the parameters of assess that the configuration's sections give
        new = relabel(exc, ASSESS_LABELS)
        if new is None:
            raise
        raise new from None


def report_config(cfg, out, mc=False, force=False, command=None, date=None, **kwargs):
    """Write the error-budget report of a configuration into the directory ``out``
    (:meth:`errbudget.config.RunConfig.report`, which documents the parameters).

    Parameters
    ----------
    cfg : errbudget.config.RunConfig
    out : str or os.PathLike
    mc : bool
    force : bool
    command : str, optional
    date : str, optional
    **kwargs
        As for :func:`assess_config`.

    Returns
    -------
    list of pathlib.Path
        The files written.
    """
    import datetime

    from .report.assessment import check_report_dir, write_report
    from .report.provenance import provenance

    check_report_dir(out, force)  # before the work
    a = cfg.assess(mc=mc, **kwargs)
    if command is None:
        command = f"errbudget.report({str(cfg.source) if cfg.source else None!r}, mc={mc})"
    if date is None:
        date = datetime.datetime.now(datetime.timezone.utc).date().isoformat()
    defaults = cfg.defaults_for(("duration", "dt", "estimator", "prior", "seed"))
    if "averaging" not in {**cfg.report_options, **kwargs}:
        defaults.append("[report] averaging = 1.0 s")
    inputs = {"source": None if cfg.source is None else str(cfg.source), "sensors": cfg.sensor_inputs(),
              "motion": repr(cfg.motion), "defaults": defaults}
    return write_report(a, out, inputs, provenance(command), date=date, force=force)


def check_report_work(options, run):
    """Refuse (naming ``[report] runs``) a comparison of estimators of more samples than the work budget: runs x
    rates x estimators x the samples of a run (:func:`errbudget._validate.check_work`).

    Parameters
    ----------
    options : dict
        The ``[report]`` section as keyword arguments of :func:`assess_config` (``compare``,
        ``compare_runs``, ``compare_duration``).
    run : dict
        The run's keyword arguments (``duration``, ``dt`` in s, ``estimator``).

    Raises
    ------
    ValueError
        Naming ``config [report] runs``: more work than the budget.
    """
    from .estimation.registry import get_estimator
    from .experiments.assessment import COMPARE_ALL, COMPARE_DURATION, COMPARE_RUNS
    from .experiments.estimators import COMPARE_RATES

    est = run["estimator"] if isinstance(run["estimator"], str) else getattr(run["estimator"], "name", "")
    compare = options.get("compare")
    if compare is None and get_estimator(run["estimator"]).is_filter:
        compare = "all"
    names = set(COMPARE_ALL if compare == "all" else compare or ()) | {est}
    runs = options.get("compare_runs", COMPARE_RUNS)
    samples = options.get("compare_duration", min(run["duration"], COMPARE_DURATION)) / run["dt"]
    rates = len(COMPARE_RATES) + 1
    check_work(float(runs) * rates * len(names) * samples, "config [report] runs",
               f"the comparison of {len(names)} estimators, {runs:.4g} runs at each of {rates} rates, of "
               f"{samples:.4g} samples each", hint="fewer runs, or a shorter [report] duration")
