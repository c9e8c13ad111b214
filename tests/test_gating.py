"""Validity gating: a figure beyond the linearisation limit is marked in its own block, text and JSON.

The MEMS cube of issue 23 (eight triads on a 10 cm cube, 60 ug/sqrt(Hz), 20 ug, 200 Hz): one sample
of omega_hat errs by 7.65 |omega| at 0.1 rad/s (a simulation loses the sign of omega in about half of
its samples), 7.6 % at 1 rad/s and 0.076 % at 10 rad/s.
"""
import json
import subprocess
import sys

import numpy as np

import errbudget as eb

CUBE_TOML = """
[array]
layout = "cube"
radius = 0.08660254037844386

[motion]
kind = "constant"
w = 1.0

[sensors]
noise_density = "60 ug/sqrt(Hz)"
bias_instability = "20 ug"

[run]
dt = 0.005
"""


def test_datasheet_marks_the_invalid_rate_in_text_and_json(tmp_path):
    (tmp_path / "cube.toml").write_text(CUBE_TOML)
    p = subprocess.run([sys.executable, "-m", "errbudget", "datasheet", "cube.toml", "--rates", "0.1,1,10", "--json",
                        "cube.json"], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    blocks = p.stdout.split("\nEmulated gyroscope at ")[1:]
    assert [b.splitlines()[0] for b in blocks] == [
        "|omega| = 0.1 rad/s: [INVALID: these figures are not the estimator's]",
        "|omega| = 1 rad/s: [DOUBTFUL: see validity]", "|omega| = 10 rad/s:"]
    assert "INVALID: first order fails: one sample of omega_hat errs by 765 % of |omega|" in blocks[0]
    assert blocks[2].splitlines()[1].split()[1] == "VALID:"
    data = json.loads((tmp_path / "cube.json").read_text())
    assert [r["validity"] for r in data["rates"]] == ["invalid", "doubtful", "valid"]
    assert np.isclose(data["rates"][0]["sample_error"], 7.65, rtol=1e-3)
    assert data["provenance"][1].startswith("command: errbudget datasheet --rates 0.1,1,10 --json cube.json")
    assert data["defaults"] == ['[sensors] noise_convention = "ieee952"', '[run] estimator = "rotated"']


def test_budget_text_marks_an_invalid_budget_in_its_head():
    cube = eb.Array.cube(0.05 * 3**0.5)
    errs = eb.SensorErrors(noise_density="60 ug/sqrt(Hz)")
    for w, mark in ((0.1, "INVALID:"), (1.0, "DOUBTFUL:"), (10.0, None)):
        with __import__("warnings").catch_warnings():
            __import__("warnings").simplefilter("ignore", eb.ValidityWarning)
            b = eb.budget(cube, w * np.ones(3) / np.sqrt(3), errs, dt=0.005)
        head = eb.budget_text(b).splitlines()[1]
        md = eb.budget_markdown(b)
        if mark is None:
            assert head.startswith("source") and "**" not in md.splitlines()[2]
        else:
            assert head.startswith(mark) and md.splitlines()[2].startswith(f"**{mark[:-1]}**")
