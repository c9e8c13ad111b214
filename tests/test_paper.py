"""The paper's experiments at reduced scale (full scale: `errbudget paper all`, benchmarks)."""
import numpy as np
import pytest

from errbudget import paper
from errbudget.analysis.sensitivity import worst_bias_axis
from errbudget.analysis.simulation import simulate
from errbudget.model.geometry import Array
from errbudget.model.motion import ConstantRotation
from errbudget.model.paper import PAPER_DRIFT_PER_DAY
from errbudget.model.sources import DAY, BiasDrift, SensorErrors
from errbudget.report.paper import write_fig3a, write_fig3b
from errbudget.report.provenance import rounded

T = 2e5  # s; the paper's T = 2e6 s is run by `make paper`


@pytest.fixture(scope="module")
def fig3a():
    return paper.fig3a(duration=T, dt=0.25, seed=1)


def test_fig3a_drift_scales_with_w(fig3a):
    """Paper: ten times w gives ten times less drift. The drift is deterministic (bias),
    so the line-fit ratio must be 10 within the fits' standard errors (5 of them)."""
    rows = fig3a.rows()
    for a, b in zip(rows, rows[1:]):
        ratio = a["drift_fit_rad_s_day"] / b["drift_fit_rad_s_day"]
        err = ratio * np.hypot(a["drift_fit_err"] / a["drift_fit_rad_s_day"],
                               b["drift_fit_err"] / b["drift_fit_rad_s_day"])
        assert abs(ratio - 10) < 5 * err, (ratio, err)


def test_fig3a_matches_first_order_and_minimum_independent_of_w(fig3a):
    """The fitted drift equals the first-order drift of the worst axis, sqrt(3) beta_dot/(l w)
    (5.9e-7 m/s^2/day), within 5 standard errors; the axis along omega gives half of it; the
    minimum falls at the same tau for every w (paper: 'regardless of the values of omega')."""
    for r in fig3a.rows():
        expect = np.sqrt(3) * 5.9e-7 / r["w_rad_s"]
        assert r["drift_first_order_this_axis"] == pytest.approx(expect, rel=1e-6)
        assert r["drift_first_order_worst_axis"] == pytest.approx(expect, rel=1e-6)
        assert r["drift_first_order_along_omega"] == pytest.approx(expect / 2, rel=1e-6)
        assert abs(r["drift_fit_rad_s_day"] - expect) < 5 * r["drift_fit_err"]
        # tau of the minimum of N^2/tau + R^2 tau^2/2, R the first-order drift
        R = expect / DAY
        assert r["tau_min_first_order_worst_axis_s"] == pytest.approx((r["arw_rad_s_sqrtHz"] / R) ** (2 / 3))
    assert len({r["tau_min_s"] for r in fig3a.rows()}) == 1


def test_fig3a_writes(fig3a, tmp_path):
    paths = write_fig3a(fig3a, tmp_path)
    assert [p.name for p in paths] == ["fig3a.csv", "fig3a_table.csv", "fig3a.md", "fig3a.png"]
    curves = np.loadtxt(paths[0], delimiter=",")  # provenance and column names are '# ' lines
    # written to DIGITS significant digits (the BLAS kernel's last bits left out): the numbers, so rounded
    np.testing.assert_array_equal(curves[:, 1], rounded(fig3a.runs[0].adev.total))
    assert "1.2e-07" in paths[2].read_text()  # the paper's value is quoted beside ours
    table = np.genfromtxt(paths[1], delimiter=",", comments="#")
    np.testing.assert_allclose(table[:, 0], fig3a.ws)


def _noiseless_drift(array, omega, bias):
    """The former measurement: drift of ||omega_hat - omega|| of a noiseless run (rad/s per s),
    two samples 1e5 s apart, with the true prior (the self-contained prior extrapolates over the
    1e5 s step and adds ~1e-2 relative)."""
    r = simulate(array, ConstantRotation(omega), SensorErrors(bias=bias), duration=2e5, dt=1e5, prior="true")
    return float(np.linalg.norm(r.error[-1]) / r.t[-1])


@pytest.mark.parametrize("l, w", [(1.0, 5.0), (2.0, 0.5)])
def test_first_order_drift_matches_noiseless_runs(l, w):
    """The first-order drifts (readings Jacobian x drift of the readings) against noiseless
    simulator runs: equal to second order (beta / (w^2 l) ~ 1e-8 relative here)."""
    arr = Array.paper(l)
    omega = ConstantRotation.paper(w).omega
    rate = PAPER_DRIFT_PER_DAY / DAY
    rng = np.random.default_rng(7)
    u, b = rng.normal(size=3), rng.normal(size=(arr.n_sensors, 3))
    cases = [(paper.pattern_directions(arr, u), BiasDrift(rate, axis=u)),
             (b, BiasDrift(rate, direction=b)),
             (paper.pattern_directions(arr, worst_bias_axis(arr, omega)[0]), BiasDrift(rate))]
    for directions, bias in cases:
        new = paper.first_order_drift(arr, omega, directions, rate)
        assert new == pytest.approx(_noiseless_drift(arr, omega, bias), rel=1e-6)
    # many sets at once give the same as one at a time
    sets = rng.normal(size=(5, arr.n_sensors, 3))
    many = paper.first_order_drift(arr, omega, sets, rate)
    np.testing.assert_allclose(many, [paper.first_order_drift(arr, omega, s, rate) for s in sets], rtol=1e-12)


def test_fig3b_constant_is_a_ramp_random_is_not(tmp_path):
    r = paper.fig3b(duration=T, dt=0.25, n_points=500)
    slope, icpt = np.polyfit(r.t, r.constant, 1)
    np.testing.assert_allclose(r.constant, slope * r.t + icpt, atol=1e-6 * np.abs(r.constant).max())
    assert slope > 0 and r.slope() == pytest.approx(slope)
    # random motion: the error changes sign many times and its envelope grows with time
    assert r.sign_changes() > 10
    half = len(r.t) // 2
    assert r.random_envelope[half:].max() > r.random_envelope[:half].max()
    paths = write_fig3b(r, tmp_path)
    assert len(paths) == 3
    assert f"changes sign {r.sign_changes()} times" in paths[2].read_text()


def test_random_directions_rms_factor_is_sqrt2():
    """Paper: random directions improve on the worst case by ~sqrt(2) on average. With the
    pattern's axis random too, the rms ratio should be sqrt(2): its differences u_k - u_0 have
    squared length 4, independent unit vectors 2 on average. Tolerance: 4 standard errors of
    the ratio of rms values (delta method on the samples)."""
    r = paper.random_directions(n_sets=400, seed=3)
    f = r.factors()
    p2, s2 = r.pattern_random_axis**2, r.random_sets**2
    n = len(p2)
    rel = 0.5 * np.sqrt(p2.var(ddof=1) / (n * p2.mean() ** 2) + s2.var(ddof=1) / (n * s2.mean() ** 2))
    assert abs(f["pattern_rms_over_random_rms"] - np.sqrt(2)) < 4 * rel * np.sqrt(2)
    # the worst axis is never beaten, the axis along omega gives half of it (first order)
    assert r.pattern_random_axis.max() <= r.worst * (1 + 1e-6)
    assert r.along == pytest.approx(r.worst / 2, rel=1e-5)
    assert f["worst_over_mean_random"] > np.sqrt(2)
    assert r.pattern_sq_difference == pytest.approx(4.0)
    assert r.random_sq_difference == pytest.approx(2.0, abs=0.15)


def test_bad_input():
    with pytest.raises(ValueError, match="axis"):
        paper.fig3a(duration=1e3, axis="sideways")
    with pytest.raises(ValueError, match="duration"):
        paper.fig3a(duration=-1.0)
    with pytest.raises(ValueError, match="n_sets"):
        paper.random_directions(n_sets=1)
    with pytest.raises(ValueError, match="directions"):
        paper.first_order_drift(Array.paper(1.0), [0, 0, 1.0], np.ones((3, 3)))


def test_csv_numbers_are_rounded_to_fixed_significant_digits(tmp_path):
    """Issue 23.6: write_csv printed 19 digits ('%.18e'), so a regeneration on another BLAS kernel rewrote every
    file. Now DIGITS significant digits: numbers a few ulps apart write the same bytes; -0.0 is 0.0; an absolute
    step (an error whose precision is absolute) rounds a value near zero to 0."""
    from errbudget.report.provenance import DIGITS, provenance, write_csv

    x = np.array([1 / 3, 2.5e-3, -7.0, 0.25 * 2**19])
    near = np.nextafter(np.nextafter(x, np.inf), np.inf)  # two ulps away
    err = np.array([3e-16, -4e-16, 1.2345678e-6, 0.0])
    prov = provenance("test")
    a = write_csv(tmp_path / "a.csv", [x, err], ["x", "err"], prov, steps=(None, 1e-9))
    b = write_csv(tmp_path / "b.csv", [near, -err[[1, 0, 2, 3]] * [1, 1, -1, 1]], ["x", "err"], prov,
                  steps=(None, 1e-9))
    assert DIGITS == 6
    rows = [line.split(",") for line in a.read_text().splitlines() if not line.startswith("#")]
    assert [r[0] for r in rows] == ["3.33333e-01", "2.50000e-03", "-7.00000e+00", "1.31072e+05"]
    assert [r[1] for r in rows] == ["0.00000e+00", "0.00000e+00", "1.23500e-06", "0.00000e+00"]
    assert a.read_bytes() == b.read_bytes()
    np.testing.assert_array_equal(np.loadtxt(a, delimiter=",")[:, 0], rounded(x))


def test_paper_files_do_not_depend_on_the_blas_kernel_or_the_cache(tmp_path):
    """Issue 23.6: `make paper` in a fresh clone rewrote 12 tracked files. The cause: OpenBLAS's kernel (chosen by
    CPU, or OPENBLAS_CORETYPE) changes the last bits of Array.pinv and of the linear algebra, hence of every
    simulated omega_hat; printed to 19 digits and drawn unrounded, they changed the CSV and PNG bytes. Short runs
    of Fig. 3a and 3b under two kernels, one with an empty compiled-function cache: the same bytes in every file.
    (Where OpenBLAS does not know the kernel's name, or numpy does not use it, both runs are the same kernel.)"""
    import os
    import subprocess
    import sys

    outs = {}
    for name, env in (("default", {}), ("prescott", {"OPENBLAS_CORETYPE": "Prescott",
                                                      "ERRBUDGET_CACHE_DIR": str(tmp_path / "cache")})):
        e = {k: v for k, v in os.environ.items() if not k.startswith("OPENBLAS_CORETYPE")} | env
        out = tmp_path / name
        # both commands in one child per kernel (the kernel is chosen when numpy loads): half the interpreter starts
        argvs = [["paper", *args, "--out", str(out), "--no-progress"]
                 for args in (["fig3a", "--duration", "2e4"], ["fig3b", "--duration", "2e4"])]
        code = ("import sys\nfrom errbudget.cli import main\n"
                f"for argv in {argvs!r}:\n    main(argv, prog_name='errbudget', standalone_mode=False)\n")
        r = subprocess.run([sys.executable, "-c", code], env=e, capture_output=True, text=True, timeout=600)
        assert r.returncode == 0, r.stderr
        outs[name] = {p.name: p.read_bytes() for p in sorted(out.iterdir())}
    assert sorted(outs["default"]) == ["fig3a.csv", "fig3a.md", "fig3a.png", "fig3a_table.csv", "fig3b.csv",
                                       "fig3b.md", "fig3b.png"]
    for f, data in outs["default"].items():
        assert outs["prescott"][f] == data, f
