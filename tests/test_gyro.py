"""A classical three-axis gyroscope (issue 13, item 2, first part): its errors, simulated in the time loop."""
import numpy as np
import pytest

import errbudget as eb
from errbudget.analysis.allan import oadev
from errbudget.model.gyro import Gyroscope


def test_tactical_figures_and_datasheet_units():
    g = Gyroscope.tactical()
    assert g.arw == pytest.approx(0.125 * np.pi / 180 / 60)  # 0.125 deg/sqrt(h) in rad/sqrt(s)
    assert g.bias_instability == pytest.approx(np.pi / 180 / 3600)  # 1 deg/h in rad/s
    assert "arw 0.125 deg/sqrt(h)" in g.describe() and "bias_instability 1 deg/h" in g.describe()
    with pytest.raises(ValueError, match="^arw: expected a value >= 0"):
        Gyroscope(arw=-1e-5)
    with pytest.raises(ValueError, match="^arw"):
        Gyroscope.from_datasheet(arw="-0.1 deg/sqrt(h)")
    with pytest.raises(ValueError, match="^noise: not a gyroscope figure"):
        Gyroscope.from_datasheet(noise="1 deg/h")


def test_errors_do_not_depend_on_the_chunks_and_have_the_datasheets_allan_deviation():
    """The simulated errors of each axis against the exact discrete ADEV of its processes, at tau = m dt: within
    4 standard errors, about 1/sqrt(n/m) relative for an overlapping ADEV of n samples at m (white-dominated)."""
    g = Gyroscope(arw=3e-5, bias_instability=5e-6, rate_random_walk=1e-8, drift=1e-10, bias=2e-6)
    dt, n = 0.25, 200_000
    e = g.stream(dt, np.random.default_rng(7))
    whole = np.concatenate([e(0, 1000), e(1000, n - 1000)])
    assert np.array_equal(whole, g.stream(dt, np.random.default_rng(7))(0, n))
    assert whole[0] == pytest.approx(2e-6, abs=5 * 3e-5 / np.sqrt(dt))  # the bias is there
    m = np.array([4, 40, 400])
    expected = g.adev(m * dt, dt)
    taus, dev, _, _ = oadev(whole, rate=1 / dt, data_type="freq", taus=m * dt)  # allantools' form, (k, 3)
    np.testing.assert_allclose(taus, m * dt)
    for axis in range(3):
        assert np.all(np.abs(dev[:, axis] / expected - 1) < 4 / np.sqrt(n / m)), (axis, dev[:, axis] / expected)


def test_a_gyroscope_as_the_prior_of_a_run():
    g = Gyroscope.tactical()
    arr, err = eb.Array.paper(1.0), eb.SensorErrors.paper(bias=False)
    a = eb.simulate(arr, eb.ConstantRotation.paper(1.0), err, 200.0, 0.25, prior=g, seed=1, chunk=100)
    b = eb.simulate(arr, eb.ConstantRotation.paper(1.0), err, 200.0, 0.25, prior=g, seed=1)
    assert np.array_equal(a.omega_hat, b.omega_hat) and "Gyroscope(" in a.meta["prior"]
    with pytest.raises(TypeError, match="^prior: expected 'true', 'self', GyroPrior"):
        eb.simulate(arr, eb.ConstantRotation.paper(1.0), err, 10.0, 0.25, prior=3.0)


def test_the_hybrid_is_below_both_and_its_own_covariance_is_its_error():
    """The hybrid (the paper's array fused with the HG1700, 1 rad/s, 1000 s): the total ADEV of its error at
    0.25 s and 16 s is at most the lower of the gyroscope's and the array's (the fused filter's) within 4
    standard errors (1/sqrt(n/m) each); its own std matches the std of its error over the second half within 4
    standard errors of a std from n/2 correlated samples (taken as n/(2*16) independent ones: the filter's error
    is correlated over ~16 samples at this rate)."""
    g = Gyroscope.tactical()
    arr, err, m = eb.Array.paper(1.0), eb.SensorErrors.paper(bias=False), eb.ConstantRotation.paper(1.0)
    dt, T = 0.25, 1000.0
    hyb = eb.simulate(arr, m, err, T, dt, estimator="hybrid", prior=g, seed=2)
    fus = eb.simulate(arr, m, err, T, dt, estimator="fused", seed=2)
    n = len(hyb.t)
    gyro = g.stream(dt, np.random.default_rng(3))(0, n)
    mm = np.array([1, 64])
    devs = {}
    for name, e in (("gyro", gyro), ("array", fus.error), ("hybrid", hyb.error)):
        devs[name] = oadev(e, rate=1 / dt, data_type="freq", taus=mm * dt)[1]
    lower = np.minimum(devs["gyro"], devs["array"])
    assert np.all(devs["hybrid"] <= lower * (1 + 4 / np.sqrt(n / mm))[:, None]), devs
    half = hyb.error[n // 2:]
    ratio = half.std(axis=0) / hyb.omega_std[-1]
    assert np.all(np.abs(ratio - 1) < 4 / np.sqrt(2 * n / (2 * 16))), ratio


def test_the_filters_are_the_same_whatever_the_chunks():
    """The hybrid, the fused filter and alpha integration carry their state (xi, its covariance with the
    correlation's Q', the last alpha) from one chunk to the next: chunks of 97 samples give the same numbers, to
    the bit, as one chunk."""
    g = Gyroscope.tactical()
    arr, err, m = eb.Array.paper(1.0), eb.SensorErrors.paper(bias=False), eb.ConstantRotation.paper(0.05)
    for est, prior in (("hybrid", g), ("fused", "self"), ("integrate", "self")):
        a = eb.simulate(arr, m, err, 100.0, 0.25, estimator=est, prior=prior, seed=4, chunk=97)
        b = eb.simulate(arr, m, err, 100.0, 0.25, estimator=est, prior=prior, seed=4)
        assert np.array_equal(a.omega_hat, b.omega_hat) and np.array_equal(a.omega_std, b.omega_std), est


def test_the_hybrid_needs_a_gyroscope_with_white_noise():
    arr, err, m = eb.Array.paper(1.0), eb.SensorErrors.paper(bias=False), eb.ConstantRotation.paper(1.0)
    with pytest.raises(ValueError, match="^prior: the 'hybrid' estimator fuses a gyroscope"):
        eb.simulate(arr, m, err, 10.0, 0.25, estimator="hybrid")
    with pytest.raises(ValueError, match="^prior: the 'hybrid' estimator weighs the gyroscope's readings"):
        eb.simulate(arr, m, err, 10.0, 0.25, estimator="hybrid", prior=Gyroscope(bias_instability=1e-6))


def test_a_gyroscope_in_the_configuration(tmp_path):
    from click.testing import CliRunner

    from errbudget.cli import main
    from errbudget.config import config_from_dict, load_config

    text = """
[run]
estimator = "hybrid"
prior = "gyro"
duration = 50.0
[gyroscope]
arw = "0.125 deg/sqrt(h)"
bias_instability = "1 deg/h"
"""
    path = tmp_path / "hybrid.toml"
    path.write_text(text)
    cfg = load_config(path)
    assert cfg.run["prior"] == Gyroscope.tactical() and cfg.prior_name == "gyro"
    assert "gyroscope: arw 0.125 deg/sqrt(h)" in cfg.describe()["run"]
    doc = cfg.document()
    assert config_from_dict(doc).run == cfg.run  # the document rebuilds it (the gyroscope in SI)
    res = CliRunner().invoke(main, ["simulate", str(path), "--out", str(tmp_path / "r.npz"), "--no-progress"])
    assert res.exit_code == 0, res.output
    for bad, match in (({"gyroscope": {"arw": "-0.1 deg/sqrt(h)"}, "run": {"prior": "gyro"}},
                        r"^config \[gyroscope\] arw"),
                       ({"gyroscope": {"noise": 1.0}, "run": {"prior": "gyro"}},
                        r"^config \[gyroscope\] noise: unknown"),
                       ({"gyroscope": {"arw": 1e-5}}, r"^config \[run\] prior: the \[gyroscope\] section"),
                       ({"gyroscope": {"arw": 1e-5}, "run": {"prior": "gyro", "gyro_noise": 1e-3}},
                        r"^config \[run\] gyro_noise: the \[gyroscope\] section"),
                       ({"run": {"estimator": "hybrid"}}, r"^config \[run\] estimator: 'hybrid' fuses a gyroscope")):
        with pytest.raises(ValueError, match=match):
            config_from_dict(bad)
