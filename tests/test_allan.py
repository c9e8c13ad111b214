"""Allan deviation against allantools, streaming against whole-array, confidence intervals."""
import allantools
import numpy as np
import pytest

from errbudget.analysis.allan import StreamingAllan, averaging_factors, edf_simple, oadev

TAU0 = 0.25


def _series(kind, n=20000, seed=0):
    rng = np.random.default_rng(seed)
    if kind == "white":
        return 1e-5 * rng.standard_normal(n)
    if kind == "walk":
        return 1e-7 * np.cumsum(rng.standard_normal(n))
    if kind == "ramp":
        return 1e-5 * rng.standard_normal(n) + 3e-9 * np.arange(n)
    raise ValueError(kind)


@pytest.mark.parametrize("kind", ["white", "walk", "ramp"])
@pytest.mark.parametrize("taus", ["octave", "decade", [0.25, 1.0, 3.0, 77.0, 1000.0]])
def test_equals_allantools_oadev(kind, taus):
    """Issue 3: our overlapping ADEV equals allantools.oadev(data_type='freq') to <= 1e-10."""
    y = _series(kind)
    ref_tau, ref_dev, _, ref_n = allantools.oadev(y, rate=1 / TAU0, data_type="freq", taus=taus)
    a = oadev(y, TAU0, taus)
    np.testing.assert_allclose(a.tau, ref_tau, rtol=1e-15)
    np.testing.assert_array_equal(a.n_terms, ref_n)
    np.testing.assert_allclose(a.dev[:, 0], ref_dev, rtol=1e-10, atol=0)


def test_components_and_total():
    y = np.column_stack([_series("white", seed=s) for s in range(3)])
    a = oadev(y, TAU0)
    for c in range(3):
        np.testing.assert_allclose(a.dev[:, c], oadev(y[:, c], TAU0).dev[:, 0], rtol=1e-14)
    np.testing.assert_allclose(a.total, np.sqrt((a.dev**2).sum(axis=1)), rtol=1e-15)


@pytest.mark.parametrize("ram_bytes", [1e3, 512e6])  # phase in a temporary file / in memory
@pytest.mark.parametrize("n_parts", [1, 7, 300])
def test_streaming_equals_whole(ram_bytes, n_parts):
    rng = np.random.default_rng(5)
    n = 150_000  # long enough for factors beyond the ring (2 m > 2^15)
    y = 1e-5 * rng.standard_normal((n, 3)) + 1e-10 * np.arange(n)[:, None] + 2.0  # a large mean
    acc = StreamingAllan(TAU0, n, ram_bytes=ram_bytes)
    assert acc._ms_long.size > 0
    for part in np.array_split(y, n_parts):
        acc.update(part)
    s = acc.result()
    acc.close()
    w = oadev(y, TAU0)
    np.testing.assert_array_equal(s.m, w.m)
    np.testing.assert_allclose(s.dev, w.dev, rtol=1e-12)


def test_streaming_bad_use():
    acc = StreamingAllan(1.0, 100, n_components=3)
    with pytest.raises(ValueError, match="columns"):
        acc.update(np.zeros((10, 2)))
    acc.update(np.zeros((60, 3)))
    with pytest.raises(ValueError, match="more samples"):
        acc.update(np.zeros((60, 3)))
    with pytest.raises(ValueError, match="received 60"):
        acc.result()


def test_white_noise_level_and_interval():
    """White rate noise: sigma(tau) = s sqrt(tau0/tau); the 1-sigma interval covers the truth
    about 68 % of the time (here: over the octave points of 40 independent series)."""
    s = 1e-4
    hits = total = 0
    for seed in range(40):
        y = s * np.random.default_rng(seed).standard_normal(4096)
        a = oadev(y, TAU0)
        lo, hi = a.interval(which=0)
        truth = s * np.sqrt(TAU0 / a.tau)
        hits += np.sum((lo <= truth) & (truth <= hi))
        total += len(truth)
    frac = hits / total
    # 40 x 11 points, correlated across tau; binomial sd for independent points ~2.2 %
    assert 0.58 < frac < 0.80, frac


def test_edf_matches_allantools():
    """edf_simple equals allantools' edf_simple (SP 1065 Table 5) except flicker FM at m = 1, where
    allantools lacks the square of SP 1065's 2 (N - 2)^2 / (2.3 N - 4.9)."""
    from allantools import ci

    for alpha in (2, 1, 0, -1, -2):
        for m in (1, 2, 16, 1000):
            if (alpha, m) == (-1, 1):
                continue
            assert edf_simple(100001, m, alpha) == pytest.approx(ci.edf_simple(100001, m, alpha), rel=1e-12)
    for n in (5, 101, 100001):
        assert edf_simple(n, 1, -1) == pytest.approx(2 * (n - 2) ** 2 / (2.3 * n - 4.9), rel=1e-15)
        assert edf_simple(n, 1, -1) == pytest.approx((n - 2) * ci.edf_simple(n, 1, -1), rel=1e-12)


def test_interval_matches_allantools_confidence_interval():
    from allantools import ci

    y = _series("white")
    a = oadev(y, TAU0)
    lo, hi = a.interval(ci=0.9, which=0, method="simple")
    for k in (0, 5, len(a.tau) - 1):
        edf = edf_simple(a.n_phase, a.m[k], 0)
        ref = ci.confidence_interval(a.dev[k, 0], edf, ci=0.9)
        assert (lo[k], hi[k]) == pytest.approx(ref, rel=1e-12)
    lo, hi = a.interval(ci=0.9, which=0)  # default: Greenhall's edf
    for k in (0, 5, len(a.tau) - 1):
        edf = ci.edf_greenhall(0, 2, a.m[k], a.n_phase, overlapping=True)
        ref = ci.confidence_interval(a.dev[k, 0], edf, ci=0.9)
        assert (lo[k], hi[k]) == pytest.approx(ref, rel=1e-12)


def test_factors_and_bad_input():
    np.testing.assert_array_equal(averaging_factors(100, 1.0), [1, 2, 4, 8, 16, 32])
    np.testing.assert_array_equal(averaging_factors(1000, 1.0, "decade"), [1, 2, 4, 10, 20, 40, 100, 200, 400])
    with pytest.raises(ValueError, match="taus"):
        averaging_factors(100, 1.0, "weekly")
    with pytest.raises(ValueError, match="taus"):
        averaging_factors(100, 1.0, [-1.0])
    with pytest.raises(ValueError, match="tau0"):
        oadev(np.ones(100), 0.0)
    with pytest.raises(ValueError, match="y"):
        oadev([1.0, np.nan, 2.0, 3.0], 1.0)
    with pytest.raises(ValueError, match="too few"):
        oadev([1.0, 2.0], 1.0)
    with pytest.raises(ValueError, match="alpha"):
        edf_simple(100, 1, 3)


def test_phase_buffer_reused():
    y = 1e-5 * np.random.default_rng(9).standard_normal((80_000, 3))
    buf = np.full((6, 90_000), np.nan)  # 3 components and their 3 pair means (the Allan covariance)
    acc = StreamingAllan(TAU0, len(y), phase_buffer=buf)
    acc.update(y)
    res, ref = acc.result(), oadev(y, TAU0)
    np.testing.assert_allclose(res.dev, ref.dev, rtol=1e-12)
    np.testing.assert_allclose(res.cov, ref.cov, rtol=1e-9, atol=1e-12 * np.max(ref.cov))
    buf3 = np.full((3, 90_000), np.nan)
    acc = StreamingAllan(TAU0, len(y), phase_buffer=buf3, covariance=False)
    acc.update(y)
    assert acc.result().corr is None
    with pytest.raises(ValueError, match="phase_buffer"):
        StreamingAllan(TAU0, len(y), phase_buffer=np.zeros((3, 10)))


def test_streamed_phase_has_one_row_per_component(tmp_path):
    """The stored phase is the components' alone, covariance or not: the pair means' long factors come from
    the components' second differences. A (3, n + 1) buffer is taken (refused before, which wanted 6 rows);
    the components' deviations are bit for bit those without the covariance, the correlation that of oadev to
    rounding, with the phase in memory and in a temporary file."""
    z = np.random.default_rng(12).standard_normal((80_000, 3))
    y = 1e-5 * np.column_stack([z[:, 0], 0.6 * z[:, 0] + 0.8 * z[:, 1], -0.9 * z[:, 0] + 0.3 * z[:, 2]])
    ref = oadev(y, TAU0)
    assert np.any(2 * ref.m > 1 << 15)  # long factors: summed from the stored phase

    def streamed(**kw):
        acc = StreamingAllan(TAU0, len(y), **kw)
        for part in np.array_split(y, 7):
            acc.update(part)
        out = acc.result()
        acc.close()
        return out

    buf = np.full((3, len(y) + 1), np.nan)
    res, plain = streamed(phase_buffer=buf), streamed(covariance=False)
    assert not np.isnan(buf).any()  # every point written
    np.testing.assert_array_equal(res.dev, plain.dev)
    assert plain.corr is None
    spilled = streamed(ram_bytes=1.0, spill_dir=tmp_path)
    for r in (res, spilled):
        np.testing.assert_allclose(r.dev, ref.dev, rtol=1e-12)
        np.testing.assert_allclose(r.corr, ref.corr, rtol=0, atol=1e-9)  # rounding; a wrong pair weight is O(0.1)
    assert np.min(ref.corr[:, 0, 2]) < -0.8 and np.max(ref.corr[:, 0, 1]) > 0.4  # the pairs are not trivial
    assert list(tmp_path.iterdir()) == []  # the file removed


def test_allan_covariance_and_the_total_edf():
    """The Allan covariance from the pair means equals the direct cross sum of second differences; the total's
    edf from it is C times one component's for independent components and one component's for identical ones,
    and for correlated ones it follows the eigenvalues (a Monte Carlo of the edf is in tests/test_allan_edf.py)."""
    rng = np.random.default_rng(4)
    n = 1 << 14
    z = rng.standard_normal((n, 3))
    a = oadev(z, 1.0)
    # direct: x_j phase, second differences per column, cross sums
    x = np.vstack([np.zeros((1, 3)), np.cumsum(z - z[:4096].mean(axis=0), axis=0)])
    for k, m in enumerate(a.m[:6]):
        d = x[2 * m:] - 2 * x[m:-m] + x[: len(x) - 2 * m]
        direct = d.T @ d / (2.0 * m * m * len(d))
        np.testing.assert_allclose(a.cov[k], direct, rtol=1e-9, atol=1e-12 * direct.max())
    one = a.edf(0)
    f = a.edf(0, which="total") / one
    assert np.all(f[:8] > 2.8) and np.all(f <= 3.0 + 1e-12)  # independent, equal levels: ~3 (estimated cov)
    same = oadev(np.repeat(z[:, :1], 3, axis=1), 1.0)  # three identical components: one component's edf
    np.testing.assert_allclose(same.edf(0, which="total"), same.edf(0), rtol=1e-9)
    assert np.all(same.edf(0, which="total", total_edf="independent") > 2.9 * same.edf(0))  # wrong there
    mixed = oadev(z @ np.array([[1.0, 0.8, 0.0], [0.0, 0.6, 0.0], [0.0, 0.0, 1.0]]), 1.0)
    lam = np.linalg.eigvalsh(np.array([[1.0, 0.8, 0], [0.8, 1.0, 0], [0, 0, 1.0]]))
    expected = lam.sum() ** 2 / (lam**2).sum()
    np.testing.assert_allclose((mixed.edf(0, which="total") / mixed.edf(0))[:6], expected, rtol=0.05)
