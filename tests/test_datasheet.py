"""Datasheet units in, the emulated gyroscope's datasheet out (issue 10): configs with units, the white-noise
conventions through a simulated run, ``errbudget datasheet``, and bad input."""
from __future__ import annotations

import numpy as np
import pytest
from click.testing import CliRunner

import errbudget as eb
from errbudget.analysis.allan import oadev
from errbudget.cli import main
from errbudget.config import load_config

SI = """
[array]
layout = "cube"
radius = 0.0433012701892219
[motion]
omega = [0.0174532925199433, 0.5, -0.25]
[sensors]
noise_density = 2.4516625e-4
bias_instability = {{ size = 1.4709975e-4, tau_min = 1.0, tau_max = 1.0e4 }}
random_walk = 2.94199500e-7
gauss_markov = {{ size = 9.80665e-5, tc = 300.0 }}
quantisation = 1.0e-6
drift_per_day = {drift}
misalignment = 1.0e-5
position_error = 3.0e-5
[run]
duration = 200.0
dt = 0.01
seed = 4
"""
UNITS = """
[array]
layout = "cube"
radius = "4.33012701892219 cm"
[motion]
omega = ["1 deg/s", 0.5, "-0.25 rad/s"]
[sensors]
noise_density = "25 ug/sqrt(Hz)"
bias_instability = { size = "15 ug", tau_min = "1 s", tau_max = "1e4 s" }
random_walk = "0.03 ug/sqrt(s)"
gauss_markov = { size = "10 ug", tc = "5 min" }
quantisation = "1 um/s"
drift_per_day = "1 ug/day"
misalignment = "10 urad"
position_error = "30 um"
[run]
duration = "200 s"
dt = "10 ms"
seed = 4
"""


def _write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_a_config_in_datasheet_units_runs_bit_for_bit_as_in_si(tmp_path):
    drift = 1e-6 * 9.80665  # 1 ug/day in the key's plain unit, m/s^2/day (written as its 15-digit decimal)
    a = load_config(_write(tmp_path, "si.toml", SI.format(drift=f"{drift:.15g}")))
    b = load_config(_write(tmp_path, "units.toml", UNITS))
    for name in ("noise_density", "quantisation", "misalignment", "position_error"):
        assert np.array_equal(getattr(a.errors, name) if not hasattr(getattr(a.errors, name), "size") else
                              np.asarray(getattr(a.errors, name).size),
                              getattr(b.errors, name) if not hasattr(getattr(b.errors, name), "size") else
                              np.asarray(getattr(b.errors, name).size)), name
    ra, rb = a.simulate(), b.simulate()
    for key in ("omega", "omega_hat", "alpha_hat"):
        assert np.array_equal(getattr(ra, key), getattr(rb, key)), key
    assert a.run == b.run and np.array_equal(a.array.positions, b.array.positions)


@pytest.mark.parametrize("convention, factor", [("ieee952", 1.0), ("asd_one_sided", 1 / np.sqrt(2))])
def test_white_noise_conventions_through_a_simulated_run(convention, factor):
    """The elements' simulated noise: its Allan deviation at 1 s recovers N (IEEE 952) or ASD/sqrt(2) within
    4 sigma of the point's statistical error (sigma = 1/sqrt(2 edf), edf from Greenhall)."""
    from errbudget._validate import as_seed
    from errbudget.analysis.allan import edf_greenhall
    from errbudget.analysis.simulation import N_STREAMS, _realize
    from errbudget.model.readings import ReadingModel

    arr = eb.Array.paper(1.0)
    dt, n = 0.01, 1 << 17
    e = eb.SensorErrors(noise_density="25 ug/sqrt(Hz)", noise_convention=convention)
    streams = as_seed(5).spawn(N_STREAMS)  # the simulator's streams of seed 5
    real = _realize(arr, eb.ConstantRotation([0, 0, 1.0]), e, streams, "rotated")
    y = ReadingModel(arr, real, dt, streams).additive(0, n)
    ad = oadev(y, dt, [1.0])
    N = 25e-6 * 9.80665 * factor
    edf = edf_greenhall(0, 2, 100, n + 1) * arr.n_elements  # independent elements: their edfs add
    got = float(np.sqrt(np.mean(ad.dev[0] ** 2)))
    assert abs(got / N - 1) < 4 / np.sqrt(2 * edf), (got, N)
    # and the two differ by sqrt(2) exactly in the per-sample sigma
    from errbudget.model.sources import white_sigma_of

    assert white_sigma_of(real.values, dt)[0] == pytest.approx(N / np.sqrt(dt), rel=1e-15)


def test_datasheet_command(tmp_path):
    cfg = _write(tmp_path, "c.toml", UNITS)
    res = CliRunner().invoke(main, ["datasheet", str(cfg), "--rates", "1,10", "--plot", str(tmp_path / "a.png")])
    assert res.exit_code == 0, res.output
    out = res.output
    for text in ("Accelerometer (each element):", "white noise density", "25 ug/sqrt(Hz)", "Emulated gyroscope at "
                 "|omega| = 1 rad/s", "Emulated gyroscope at |omega| = 10 rad/s", "angle random walk", "deg/sqrt(h)",
                 "bias instability (flicker)", "rate random walk", "rate ramp", "minimum of the Allan deviation",
                 "dominant term", "written:"):
        assert text in out, text
    assert (tmp_path / "a.png").stat().st_size > 1000
    # the figures are the budget's, in gyroscope units: ARW at 10 rad/s is a tenth of that at 1 rad/s
    arw = [float(line.split()[3]) for line in out.splitlines() if line.strip().startswith("angle random walk")]
    assert len(arw) == 2 and arw[1] == pytest.approx(arw[0] / 10, rel=2e-3)
    b = eb.allan_budget(load_config(cfg).array, load_config(cfg).errors, rates=[1.0],
                        direction=load_config(cfg).motion.sample([0.0])[0][0], dt=0.01)
    assert arw[0] == pytest.approx(b.datasheet().angle_random_walk * 180 / np.pi * 60, rel=2e-3)
    # refused overwrite, one line
    res = CliRunner().invoke(main, ["datasheet", str(cfg), "--plot", str(tmp_path / "a.png")])
    assert res.exit_code == 2 and res.output.count("\n") == 1 and "Error: option --plot" in res.output


def test_datasheet_plot_draws_every_rate(tmp_path, monkeypatch):
    """Issue 23.6: ``--plot`` with several rates drew only the first. Now one panel per rate, titled with its
    |omega|, its total curve the budget's at that rate; at most 12 rates (one line, exit 2, beyond)."""
    import errbudget.report.provenance as provenance
    from errbudget.report.datasheet import allan_figure
    from errbudget.report.provenance import rounded

    figs = []
    save = provenance.save_png
    monkeypatch.setattr(provenance, "save_png", lambda fig, *a, **k: (figs.append(fig), save(fig, *a, **k))[1])
    cfg = _write(tmp_path, "c.toml", UNITS)
    res = CliRunner().invoke(main, ["datasheet", str(cfg), "--rates", "1,10,100", "--plot", str(tmp_path / "a.png")])
    assert res.exit_code == 0, res.output
    (fig,) = figs
    c = load_config(cfg)
    b = eb.allan_budget(c.array, c.errors, rates=[1.0, 10.0, 100.0], direction=c.motion.sample([0.0])[0][0],
                        dt=0.01)
    panels = [ax for ax in fig.axes if ax.get_visible()]
    marks = {"valid": "", "doubtful": " (DOUBTFUL: second order left out)", "invalid": " (INVALID: first order fails)"}
    assert [ax.get_title() for ax in panels] == [f"|omega| = {w:g} rad/s{marks[b.datasheet(i).validity]}"
                                                 for i, w in enumerate((1, 10, 100))]
    assert b.datasheet(0).validity != "valid"  # a panel that is not valid says so in its title
    taus = b.taus()
    for r, ax in enumerate(panels):
        (total,) = [ln for ln in ax.get_lines() if ln.get_label() == "total (analytic)"]
        assert np.array_equal(total.get_ydata(), rounded(b.adev(taus, which="axis")[r]))  # as save_png draws it
        assert len([ln for ln in ax.get_lines() if ln.get_linestyle() == "--"]) == len(b.terms)
    # one rate: the single figure as before
    assert len(allan_figure(b, 1, which="axis").axes) == 1
    with pytest.raises(ValueError, match="comparison"):
        allan_figure(b, None, comparison=object())
    res = CliRunner().invoke(main, ["datasheet", str(cfg), "--rates", "0.1:10:13", "--plot", str(tmp_path / "b.png")])
    assert res.exit_code == 2 and res.output.count("\n") == 1 and "Error: option --plot: draws at most 12" in res.output
    assert not (tmp_path / "b.png").exists()


@pytest.mark.parametrize("line, expected", [
    ('noise_density = "25 ug"', "noise_density: expected a quantity of dimension"),
    ('noise_density = "25 flurbs/sqrt(Hz)"', "noise_density: unknown unit"),
    ("noise_density = -2.5e-4", "noise_density: expected a value >= 0"),
    ('gauss_markov = { size = "10 ug", tc = 0 }', "gauss_markov.tc"),
    ('gauss_markov = { size = "10 ug", tc = "-5 s" }', "gauss_markov.tc"),
    ('bias_instability = "15 ug/s"', "bias_instability"),
    ('quantisation = "1 mm"', "quantisation"),
])
def test_bad_datasheet_input_is_one_line_naming_the_key(tmp_path, line, expected):
    cfg = _write(tmp_path, "bad.toml", f"[sensors]\n{line}\n")
    with pytest.raises(ValueError, match="config \\[sensors\\]") as info:
        load_config(cfg)
    assert expected in str(info.value), str(info.value)
    res = CliRunner().invoke(main, ["datasheet", str(cfg)])
    assert res.exit_code == 2 and res.output.startswith("Error: config [sensors]") and res.output.count("\n") == 1
    assert expected in res.output
