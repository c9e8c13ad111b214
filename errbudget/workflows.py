"""The workflows of a run configuration: its assessment and its report.

:class:`errbudget.config.RunConfig` is what a configuration says (parsed and checked:
:mod:`errbudget.config`, a parser below the experiments); what is done with it lives here,
above the experiments and the report it calls: :func:`assess_config`, :func:`report_config`
(``errbudget report``), :func:`report` (``eb.report``) and the work budget of the
``[report]`` section (:func:`check_report_work`, checked before the work).
"""
from __future__ import annotations

from .errors import relabel
from ._validate import check_work

__all__ = ["ASSESS_LABELS", "assess_config", "check_report_work", "report", "report_config"]

#: the parameters of :func:`errbudget.experiments.assessment.assess` a configuration's sections give -> their
#: labels in messages
ASSESS_LABELS = {"motion": "config [motion]", "errors": "config [sensors]", "omega": "config [array]",
                 "array": "config [array]"}


def assess_config(cfg, mc=False, **kwargs):
    """Assess a configuration: the numbers of the error-budget report.

    Parameters
    ----------
    cfg : errbudget.config.RunConfig
    mc : bool
        Also simulate the run and compare its Allan deviation with the budget.
    **kwargs
        Passed to :func:`errbudget.experiments.assessment.assess` (``rates``,
        ``members``, ``optimise``, ``compare``, ...), over the configuration's
        :attr:`~errbudget.config.RunConfig.report_options`.

    Returns
    -------
    errbudget.experiments.assessment.Assessment

    Raises
    ------
    ValueError
        ``config [motion]: ...`` for a configuration the report cannot serve
        (``|omega| = 0``), ``config [array]: ...`` for an array that does not observe
        omega, ``config [report] runs: ...`` for a comparison beyond the work budget.
    """
    from .experiments.assessment import assess

    r = cfg.run
    options = {**cfg.report_options, **kwargs}
    if "compare_runs" in options or "compare" in options:  # the comparison asked for: its work, before it
        check_report_work(options, r)
    if mc is True:  # the whole run simulated, before the work
        check_work(float(cfg.n_samples), "config [run] duration", f"the report's simulated run of "
                   f"{cfg.n_samples:.4g} samples", hint="a shorter run, or the report without --mc")
    try:
        return assess(cfg.array, cfg.motion, cfg.errors, duration=r["duration"], dt=r["dt"],
                      estimator=r["estimator"], prior=r["prior"], seed=r["seed"], mc=mc,
                      full_scale=getattr(cfg.errors, "full_scale", None), **options)
    except ValueError as exc:  # the parameters of assess that the configuration's sections give
        new = relabel(exc, ASSESS_LABELS)
        if new is None:
            raise
        raise new from None


def report_config(cfg, out, mc=False, force=False, command=None, date=None, **kwargs):
    """Write the error-budget report of a configuration into the directory ``out``.

    Parameters
    ----------
    cfg : errbudget.config.RunConfig
    out : str or os.PathLike
        The directory (``index.html``, ``report.md``, ``report.json``, the figures
        as PNG); an existing non-empty one is refused unless ``force``.
    mc : bool
        Add the Monte-Carlo run (see :func:`assess_config`).
    force : bool
        Replace an existing directory (only once the new one is complete).
    command : str, optional
        The command line or call recorded as the report's provenance (default: a
        description of this call).
    date : str, optional
        The date shown (default: today, ISO 8601, UTC).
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
    a = assess_config(cfg, mc=mc, **kwargs)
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


def report(config=None, out="errbudget-report", mc=False, force=False, **kwargs):
    """Write the error-budget report of a configuration (``eb.report``, ``errbudget report``).

    Parameters
    ----------
    config : str or path-like or errbudget.config.RunConfig or None
        A TOML file, a parsed configuration, or None for the paper's run.
    out : str or os.PathLike
        The report's directory (see :func:`report_config`).
    mc : bool
    force : bool
    **kwargs
        As for :func:`report_config`.

    Returns
    -------
    list of pathlib.Path
    """
    from .config import RunConfig, load_config

    cfg = config if isinstance(config, RunConfig) else load_config(config)
    return report_config(cfg, out, mc=mc, force=force, **kwargs)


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
