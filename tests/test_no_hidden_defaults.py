"""No hidden defaults: the same sensors through the API and through a config give the same numbers.

A ``[sensors]`` table that describes its own sensors gets no paper-specific source (before: the
command line added the paper's atomic drift, 5.9e-7 m/s^2/day worst, to any table without
``drift_per_day``, and its noise to any table without one); the paper's values come from
``preset = "paper"`` (or no ``[sensors]`` table at all), and every value taken from a default is
listed beside the result.
"""
import subprocess
import sys

import numpy as np
import pytest

import errbudget as eb
from errbudget.config import config_from_dict, load_config

MEMS = """
[array]
layout = "cube"
radius = "8.660254037844386 cm"    # eight triads on a 10 cm cube

[motion]
kind = "constant"
w = 10.0

[sensors]
noise_density = "60 ug/sqrt(Hz)"
bias_instability = "20 ug"
bias_repeatability = "1.2 mg"
misalignment = "1 mrad"
scale_factor = 1e-4
gravity = [0.0, 0.0, -9.80665]

[run]
dt = "5 ms"
duration = 600.0
"""


def _api():
    arr = eb.Array.cube(0.05 * 3**0.5)
    errs = eb.SensorErrors(noise_density="60 ug/sqrt(Hz)", bias_instability="20 ug", turn_on_bias="1.2 mg",
                           misalignment=1e-3, scale_factor=1e-4, gravity=[0.0, 0.0, -9.80665])
    return arr, errs, eb.ConstantRotation.paper(10.0).omega


def _cli(*args, cwd):
    p = subprocess.run([sys.executable, "-m", "errbudget", *args], cwd=cwd, capture_output=True, text=True,
                       timeout=300)
    assert p.returncode == 0, p.stderr
    return p.stdout


def test_api_and_cli_budgets_are_the_same(tmp_path):
    (tmp_path / "mems.toml").write_text(MEMS)
    arr, errs, w = _api()
    cfg = load_config(tmp_path / "mems.toml")
    assert cfg.errors.bias is None and cfg.errors.turn_on_bias == errs.turn_on_bias
    b = eb.budget(arr, w, errs, duration=600.0, dt=0.005)
    out = _cli("budget", "mems.toml", cwd=tmp_path)
    assert out.startswith(eb.budget_text(b) + "\n")
    assert "bias drift" not in out
    assert out.rstrip().splitlines()[-1] == ('defaults (not in the config): [sensors] noise_convention = "ieee952"; '
                                             '[run] estimator = "rotated"')


def test_api_and_cli_datasheets_are_the_same(tmp_path):
    (tmp_path / "mems.toml").write_text(MEMS)
    arr, errs, w = _api()
    ab = eb.allan_budget(arr, errs, rates=[1.0, 10.0], direction=w, dt=0.005)
    text = eb.datasheet_text(ab, [ab.datasheet(i) for i in range(2)], errs)
    out = _cli("datasheet", "mems.toml", "--rates", "1,10", cwd=tmp_path)
    assert out.startswith(text)


def test_the_paper_comes_from_a_preset():
    own = config_from_dict({"sensors": {"bias_instability": "20 ug"}})
    assert own.errors.noise is None and own.errors.bias is None
    assert not any(d.startswith("[sensors]") for d in own.defaults)
    preset = config_from_dict({"sensors": {"preset": "paper", "bias_instability": "20 ug"}})
    paper = eb.SensorErrors.paper(bias_instability="20 ug")
    assert preset.errors.noise == paper.noise and preset.errors.bias.rate == paper.bias.rate
    assert "[sensors] drift_per_day = 5.9e-07 m/s^2/day (preset 'paper')" in preset.defaults
    none = config_from_dict({})
    assert none.errors.noise == paper.noise and none.errors.bias.rate == paper.bias.rate
    assert '[sensors] preset = "paper" (no [sensors] table)' in none.defaults
    own_noise = config_from_dict({"sensors": {"preset": "paper", "noise_density": "20 ug/sqrt(Hz)"}})
    assert own_noise.errors.noise is None  # the preset's resolution does not override the table's noise
    with pytest.raises(ValueError, match=r"config \[sensors\] preset: expected one of 'paper'"):
        config_from_dict({"sensors": {"preset": "atomic"}})


def test_every_default_is_listed():
    cfg = config_from_dict({"array": {"layout": "cube"}, "sensors": {"noise_density": "20 ug/sqrt(Hz)",
                                                                     "drift_per_day": 1e-6}})
    d = cfg.defaults
    for line in ("[array] radius = 1.0 m", '[motion] kind = "constant"', "[motion] w = 1.0 rad/s",
                 '[sensors] noise_convention = "ieee952"', '[sensors] drift_direction = "worst"',
                 "[run] dt = 0.25 s", "[run] duration = 2000.0 s"):
        assert line in d, (line, d)
    assert not any("layout" in x for x in d)
    assert np.isclose(cfg.errors.bias.rate * 86400, 1e-6)
