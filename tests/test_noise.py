"""errbudget.model.noise: closed-form Allan variances (continuous and exact discrete) and streams.

References the values are checked against:
- allantools ``oadev(y, rate=1/dt, data_type="freq")`` (NIST SP 1065 Eq. 11) of long seeded
  simulations, with the chi-squared interval of each point (edf from allantools'
  ``edf_greenhall``, Greenhall & Riley 2004);
- IEEE Std 952-1997 Annex C closed forms, written as printed there;
- an independent route for every exact discrete formula: the variance of the linear map
  from the random numbers to ``sum_{i<m} (y_{i+m} - y_i)``, by brute-force linear algebra.
"""
from __future__ import annotations

import math

import allantools
import numpy as np
import pytest
from scipy import integrate, stats

from errbudget.model import noise as nz
from errbudget.model.noise import (FLICKER_FACTOR, Flicker, GaussMarkovProcess as GaussMarkov, Ramp, White,
                                   QuantisationProcess as Quantisation, RandomWalkProcess as RandomWalk,
                                   avar_from_autocovariance, gauss_markov_avar)

DT = 0.01  # s
N = 2**18  # samples per channel of the Monte-Carlo runs
SCALE = np.array([1.0, 2.0, 0.5, 3.0])  # four channels, different amplitudes
LEVEL = 0.999  # two-sided chi-squared level of each point

# (record, seed, noise types alpha (S_y ~ f^alpha) of the edf; several = the smallest edf of them, conservative)
CASES = {
    "white": (White(), 11, (0,)),
    "random_walk": (RandomWalk(), 12, (-2,)),
    "gauss_markov_long": (GaussMarkov(50 * DT), 13, (0, -1, -2)),
    "gauss_markov_short": (GaussMarkov(2 * DT), 14, (0, -1, -2)),
    "quantisation": (Quantisation(), 15, (2,)),
    "flicker": (Flicker(10 * DT, 1e4 * DT), 16, (0, -1, -2)),
    "flicker_fitted_for_dt": (Flicker(10 * DT, 1e4 * DT, dt=DT), 17, (0, -1, -2)),
}


def _edf(alphas, m):
    """The smallest Greenhall edf of the noise types (N + 1 phase points). allantools has no formula for
    white PM (alpha = 2) at the longest factors: there flicker PM's (alpha = 1), which is smaller at
    every factor where both exist (conservative: a wider interval)."""
    out = []
    for a in alphas:
        try:
            out.append(allantools.edf_greenhall(alpha=a, d=2, m=int(m), N=N + 1, overlapping=True))
        except NotImplementedError:
            assert a == 2
            out.append(allantools.edf_greenhall(alpha=1, d=2, m=int(m), N=N + 1, overlapping=True))
    return min(out)


@pytest.fixture(scope="module")
def monte_carlo():
    """Per case: the ratio oadev^2 / (scale^2 avar(tau, dt)) and the chi-squared bounds, per octave and channel."""
    out = {}
    for key, (proc, seed, alphas) in CASES.items():
        y = proc.sample(SCALE, DT, N, np.random.default_rng(seed), chunk=50_000)
        ms, lo, hi = [], [], []
        for m in 2 ** np.arange(0, 20):
            edf = _edf(alphas, m)
            if edf < 10 or 2 * m > N:
                break
            ms.append(m)
            lo.append(stats.chi2.ppf((1 - LEVEL) / 2, edf) / edf)
            hi.append(stats.chi2.ppf((1 + LEVEL) / 2, edf) / edf)
        ms = np.array(ms)
        ratio = np.empty((len(SCALE), len(ms)))
        for c, s in enumerate(SCALE):
            taus, dev, _, _ = allantools.oadev(y[:, c], rate=1 / DT, data_type="freq", taus=ms * DT)
            assert np.array_equal(np.rint(taus / DT), ms)
            ratio[c] = dev**2 / (s**2 * proc.avar(ms * DT, DT))
        out[key] = (ms, ratio, np.array(lo), np.array(hi))
    return out


@pytest.mark.parametrize("key", list(CASES))
def test_exact_discrete_avar_against_allantools(monte_carlo, key):
    """Each (channel, octave tau) point lies in its 99.9 % chi-squared interval (edf >= 10). Under the
    model the number of outliers is about Binomial(n, 1e-3) (n = 4 channels x 15-17 octaves = 60-68
    points; neighbouring octaves are weakly correlated): P(>= 2 outliers) < 0.3 %, so one is allowed.
    Measured with these seeds: 0 outliers in every case. A wrong discrete correction (e.g. the
    continuous K^2 tau/3 for the random walk, 33 % low at m = 1, where the interval is +-1 %) fails."""
    ms, ratio, lo, hi = monte_carlo[key]
    assert len(ms) >= 12
    out = (ratio < lo) | (ratio > hi)
    assert out.sum() <= 1, (key, ms[out.any(axis=0)], ratio[:, out.any(axis=0)])


def test_monte_carlo_outliers_overall(monte_carlo):
    """All cases together: n ~ 430 points at 99.9 %: expected 0.43 outliers, P(>= 4) < 0.1 %."""
    total = sum(int(((r < lo) | (r > hi)).sum()) for _, r, lo, hi in monte_carlo.values())
    points = sum(r.size for _, r, _, _ in monte_carlo.values())
    assert points > 350
    assert total <= 3, total


def test_mean_over_channels_is_tight_at_short_tau(monte_carlo):
    """At m = 1 the edf is ~N (2.6e5 per channel); the mean ratio of 4 channels has a relative standard
    deviation < sqrt(2 / (4 * 2.6e4)) = 0.44 % even for the most correlated case (edf >= N/10 there):
    within 2 % of 1 (4.5 sigma), for every process."""
    for key, (ms, ratio, _, _) in monte_carlo.items():
        assert ms[0] == 1
        assert abs(ratio[:, 0].mean() - 1) < 0.02, key


def test_ramp_is_exact():
    """A ramp has no randomness: allantools' oadev equals R^2 tau^2 / 2 to rounding (a short run keeps
    the phase sums small: relative rounding ~ eps n^2 / m^2 < 1e-9)."""
    n = 1024
    y = Ramp().sample([2.0, 0.5], DT, n, np.random.default_rng(0))
    assert np.array_equal(y[:, 0], 2.0 * np.arange(n) * DT)
    ms = 2 ** np.arange(0, 9)
    for c, s in enumerate([2.0, 0.5]):
        taus, dev, _, _ = allantools.oadev(y[:, c], rate=1 / DT, data_type="freq", taus=ms * DT)
        np.testing.assert_allclose(dev**2, s**2 * Ramp().avar(taus, DT), rtol=1e-9)
        np.testing.assert_allclose(dev**2, s**2 * taus**2 / 2, rtol=1e-9)


# ----------------------------------------------------------------------------- independent exact routes
def _brute_avar(L, m):
    """Exact E[S^2] / (2 m^2) for y = L z (z iid with unit variance), S = sum_{i<m} (y_{i+m} - y_i)."""
    a = np.zeros(L.shape[0])
    a[m:2 * m] += 1
    a[:m] -= 1
    v = L.T @ a
    return float(v @ v) / (2 * m * m)


def _linear_maps(n, dt, tc):
    """Matrices mapping iid unit-variance numbers to y_0..y_{n-1} for each process (unit amplitude)."""
    white = np.eye(n) / math.sqrt(dt)
    walk = np.tril(np.ones((n, n))) * math.sqrt(dt)
    walk[:, 0] = 0.0  # y_0 = 0: the first number is not a step
    phi = math.exp(-dt / tc)
    gm = np.zeros((n, n))  # y_0 = z_0, y_k = phi y_{k-1} + sqrt(1 - phi^2) z_k
    gm[0, 0] = 1.0
    for k in range(1, n):
        gm[k] = phi * gm[k - 1]
        gm[k, k] = math.sqrt(1 - phi**2)
    quant = np.zeros((n, n + 1))  # e_{-1} .. e_{n-1}, variance 1/12 each: y_k = (e_k - e_{k-1}) / dt
    for k in range(n):
        quant[k, k + 1], quant[k, k] = 1 / dt, -1 / dt
    return {"white": white, "walk": walk, "gm": gm, "quant": quant / math.sqrt(12.0)}


def test_discrete_formulas_by_linear_algebra():
    """Every exact discrete AVAR equals the variance of its linear map (m = 1..8, to 1e-12)."""
    dt, tc = 0.3, 1.7
    for m in range(1, 9):
        maps = _linear_maps(2 * m, dt, tc)
        tau = np.array([m * dt])
        assert _brute_avar(maps["white"], m) == pytest.approx(White().avar(tau, dt)[0], rel=1e-12)
        assert _brute_avar(maps["walk"], m) == pytest.approx(RandomWalk().avar(tau, dt)[0], rel=1e-12)
        assert _brute_avar(maps["walk"], m) == pytest.approx(dt * (2 * m * m + 1) / (6 * m), rel=1e-12)
        assert _brute_avar(maps["gm"], m) == pytest.approx(GaussMarkov(tc).avar(tau, dt)[0], rel=1e-12)
        assert _brute_avar(maps["quant"], m) == pytest.approx(Quantisation().avar(tau, dt)[0], rel=1e-12)


def test_random_walk_discrete_is_continuous_plus_correction():
    m = np.array([1, 2, 3, 10, 1000, 10**6])
    dt = 0.25
    np.testing.assert_allclose(RandomWalk().avar(m * dt, dt), m * dt / 3 + dt / (6 * m), rtol=1e-14)
    m = m[:-1]  # (at 1e6 the ratio's 1 + 5e-13 - 1 keeps 4 digits)
    np.testing.assert_allclose(RandomWalk().avar(m * dt, dt) / RandomWalk().avar(m * dt) - 1, 1 / (2 * m**2.0),
                               rtol=1e-8)


def test_general_autocovariance_formula():
    """avar_from_autocovariance against (i) the linear map of an MA(2) process and (ii) the AR(1) closed
    form (tc = 20 dt: the general form's cancellation costs ~1.3 digits; agreement 1e-12)."""
    b = np.array([1.0, 0.5, -0.3])  # y_n = z_n + 0.5 z_{n-1} - 0.3 z_{n-2}
    R = np.zeros(64)
    R[:3] = [b @ b, b[:2] @ b[1:], b[0] * b[2]]
    ms = np.arange(1, 17)
    got = avar_from_autocovariance(R, ms)
    for m in ms:
        n = 2 * m
        L = np.zeros((n, n + 2))  # numbers z_{-2} .. z_{n-1}
        for k in range(n):
            L[k, k + 2], L[k, k + 1], L[k, k] = b
        assert got[m - 1] == pytest.approx(_brute_avar(L, m), rel=1e-12)
    dt, tc = 1.0, 20.0
    ms = 2 ** np.arange(0, 13)
    R = np.exp(-np.arange(2 * ms.max()) * dt / tc)
    np.testing.assert_allclose(avar_from_autocovariance(R, ms), GaussMarkov(tc).avar(ms * dt, dt), rtol=1e-12)
    np.testing.assert_allclose(avar_from_autocovariance(np.r_[4.0, np.zeros(99)], ms[:6]), 4.0 / ms[:6],
                               rtol=1e-15)


# ----------------------------------------------------------------------------- continuous forms and limits
def test_gauss_markov_continuous_is_ieee_952_formula():
    """IEEE 952 Annex C as printed, (2 s^2 Tc / tau)[1 - (Tc/2tau)(3 - 4e^-x + e^-2x)], where it is well
    conditioned (x = tau/Tc in 0.1 .. 1e3; cancellation costs it ~ eps/x^2)."""
    tc = 3.0
    tau = tc * np.geomspace(0.1, 1e3, 50)
    x = tau / tc
    ieee = (2 * tc / tau) * (1 - (tc / (2 * tau)) * (3 - 4 * np.exp(-x) + np.exp(-2 * x)))
    np.testing.assert_allclose(GaussMarkov(tc).avar(tau), ieee, rtol=1e-12)
    np.testing.assert_allclose(gauss_markov_avar(tau, tc), ieee, rtol=1e-12)


def test_gauss_markov_limits():
    """tau >> Tc: white with N^2 = 2 s^2 Tc (relative error 3 Tc / (2 tau)); tau << Tc: random walk with
    K^2 = 2 s^2 / Tc (relative error 3x/4); the series terms keep full precision at x = 1e-12."""
    tc = 2.0
    gm = GaussMarkov(tc)
    big = tc * np.array([1e4, 1e6, 1e8])
    np.testing.assert_allclose(gm.avar(big) / White().avar(big) / (2 * tc), 1 - 1.5 * tc / big, rtol=1e-7)
    small = tc * np.array([1e-12, 1e-8, 1e-4])
    x = small / tc
    np.testing.assert_allclose(gm.avar(small) / (RandomWalk().avar(small) * 2 / tc), 1 - 0.75 * x, rtol=1e-7)
    series = 2 * x / 3 - x**2 / 2 + 7 * x**3 / 30 - x**4 / 12  # G(x)/x^2 to fourth order
    np.testing.assert_allclose(gm.avar(small), series, rtol=1e-13)


@pytest.mark.parametrize("proc", [White(), RandomWalk(), GaussMarkov(5.0), GaussMarkov(0.5), Quantisation(),
                                  Ramp(), Flicker(0.5, 500.0)])
def test_discrete_converges_to_continuous(proc):
    """At a fixed tau, as dt = tau / m shrinks, exact discrete -> continuous like 1/m^2: |rel. difference|
    <= 3/m^2 (random walk: 1/(2m^2); Gauss-Markov at tau << tc the same, at tau >> tc (dt/tc)^2/12;
    measured: GM(5 s) 0.58 %, GM(0.5 s) 1.4 %, the flicker 2.7 % at m = 10), shrinking >= 50x a decade."""
    tau = np.array([1.0, 10.0, 100.0])
    diffs = []
    for m in (10, 100, 1000, 10000):
        d = np.max(np.abs(proc.avar(tau, tau[0] / m) / proc.avar(tau) - 1))
        assert d <= 3.0 / m**2, (proc, m, d)
        diffs.append(d)
    if diffs[0] > 1e-12:  # not exact already
        assert all(b <= a / 50 for a, b in zip(diffs, diffs[1:])), diffs


def test_gauss_markov_discrete_limits():
    """m = 1: s^2 (1 - phi); dt >> tc: the series is white, s^2 / m; dt << tc: no loss of precision."""
    dt = 0.1
    for tc in (1e-3, 0.05, 1.0, 1e6):
        assert GaussMarkov(tc).avar(np.array([dt]), dt)[0] == pytest.approx(-math.expm1(-dt / tc), rel=1e-14)
    m = np.array([1, 7, 1000])
    np.testing.assert_allclose(GaussMarkov(1e-4).avar(m * dt, dt), 1.0 / m, rtol=1e-14)
    np.testing.assert_allclose(GaussMarkov(1e9).avar(m * dt, dt), (2 / 1e9) * RandomWalk().avar(m * dt, dt),
                               rtol=1e-6)


def test_quantisation_forms_are_equal():
    """q^2 / (4 tau^2) = 3 Q^2 / tau^2 with Q = q / sqrt(12), continuous = discrete at tau = m dt."""
    dt = 0.25
    tau = dt * np.array([1, 2, 5, 64, 10**6])
    q = Quantisation()
    np.testing.assert_allclose(q.avar(tau), 3 * Quantisation.ieee_q(1.0) ** 2 / tau**2, rtol=1e-15)
    np.testing.assert_allclose(q.avar(tau), q.avar(tau, dt), rtol=1e-15)
    np.testing.assert_allclose(q.avar(tau), 0.25 / tau**2, rtol=1e-15)
    assert Quantisation.ieee_q(np.array([math.sqrt(12.0)])).tolist() == pytest.approx([1.0])


def test_power_law_records():
    tau = np.array([0.5, 2.0, 8.0])
    np.testing.assert_allclose(White().avar(tau), 1 / tau, rtol=1e-15)
    np.testing.assert_allclose(RandomWalk().avar(tau), tau / 3, rtol=1e-15)
    np.testing.assert_allclose(Ramp().avar(tau), tau**2 / 2, rtol=1e-15)
    np.testing.assert_allclose(White().avar(tau, 0.5), 1 / tau, rtol=1e-15)
    np.testing.assert_allclose(White().adev(tau), 1 / np.sqrt(tau), rtol=1e-15)
    for proc in (White(), RandomWalk(), Ramp(), Quantisation()):
        a = proc.avar(tau)
        assert np.allclose(np.diff(np.log(a)) / np.diff(np.log(tau)), proc.slope)
    assert nz.PROCESSES["gauss_markov"] is GaussMarkov and len(nz.PROCESSES) == 6


# ----------------------------------------------------------------------------- flicker
def test_flicker_ideal_plateau():
    """IEEE 952 Annex C: AVAR = (2 ln 2 / pi) B^2, ADEV = 0.664 B."""
    assert FLICKER_FACTOR == pytest.approx(0.4412712, abs=1e-7)
    assert math.sqrt(FLICKER_FACTOR) == pytest.approx(0.664, abs=5e-4)
    np.testing.assert_array_equal(Flicker().ideal_avar(np.array([1.0, 1e3])), [FLICKER_FACTOR] * 2)


def test_equal_variance_sum_is_one_over_f():
    """The closed-form choice behind the fit: int_0^inf AVAR_GM(x) dx/x = 2 ln 2, so equal variances ln(r)/pi
    at a ratio r between adjacent correlation times give the flicker plateau in the middle of the band."""
    val, _ = integrate.quad(lambda u: gauss_markov_avar(np.array([math.exp(u)]), 1.0)[0], -40, 40, limit=400)
    assert val == pytest.approx(2 * math.log(2), rel=1e-9)
    tc = 10.0 ** np.arange(-6, 12, 0.5)
    w = math.log(10**0.5) / math.pi
    tau = np.geomspace(1.0, 1e4, 41)
    avar = sum(w * gauss_markov_avar(tau, t) for t in tc)
    assert np.max(np.abs(avar / FLICKER_FACTOR - 1)) < 1e-3


def test_flicker_flatness_default():
    """Measured: continuous ADEV within 0.42 % of 0.664 B over [1 s, 1e5 s] (13 terms); the attribute agrees
    with an independent dense check (2001 taus a decade); < 2 % is the brief's aim, 5 % its bound."""
    f = Flicker()
    assert (f.tau_min, f.tau_max, f.per_decade, f.dt) == (1.0, 1e5, 2, None)
    assert len(f.tc) == 13 and f.draws_per_sample == 13
    tau = np.geomspace(f.tau_min, f.tau_max, 10001)
    dev = np.max(np.abs(np.sqrt(f.avar(tau) / FLICKER_FACTOR) - 1))
    assert dev < 0.0045 and f.max_deviation < 0.0045
    assert f.max_deviation == pytest.approx(dev, abs=2e-4)
    assert np.all(f.variances > 0) and np.all(np.diff(f.tc) > 0)


@pytest.mark.parametrize("per_decade, k, bound", [(1, 7, 0.013), (2, 13, 0.0045), (3, 17, 0.003)])
def test_flicker_flatness_per_decade(per_decade, k, bound):
    """Measured maxima: 1.16 %, 0.41 %, 0.28 %."""
    f = Flicker(per_decade=per_decade)
    assert len(f.tc) == k and f.max_deviation < bound


@pytest.mark.parametrize("lo, hi", [(10.0, 1e4), (1.0, 2.0), (1e-3, 1e9)])
def test_flicker_flatness_other_ranges(lo, hi):
    assert Flicker(lo, hi).max_deviation < 0.0045


def test_flicker_discrete_flatness():
    """Sampled at dt, the continuous fit is within 0.7 % for tau_min = 10 dt but 4.3 % at 4 dt (measured);
    a record fitted for dt is within 0.15 % at 4 dt (the paper's dt = 0.25 s), 0.94 % at tau_min = dt."""
    f = Flicker()
    for dt, bound in ((0.1, 0.0075), (0.25, 0.045)):
        tau = dt * np.unique(np.rint(np.geomspace(f.tau_min / dt, f.tau_max / dt, 20001)))
        assert np.max(np.abs(f.deviation(tau, dt))) < bound, dt
    for dt, bound in ((0.25, 0.0016), (0.1, 0.0042), (1.0, 0.0095)):
        g = Flicker(dt=dt)
        tau = dt * np.unique(np.rint(np.geomspace(g.tau_min / dt, g.tau_max / dt, 20001)))
        d = np.max(np.abs(g.deviation(tau, dt)))
        assert d < bound and g.max_deviation == pytest.approx(d, abs=5e-4), dt


def test_flicker_outside_range():
    """Below tau_min the AVAR rises like a random walk's (slope +1), above tau_max it falls like white
    noise (slope -1); within 5 % from 0.56 tau_min to 5.8 tau_max (measured, defaults)."""
    f = Flicker()
    t = np.array([1e-4, 1e-3])
    assert np.diff(np.log(f.avar(t))) / np.diff(np.log(t)) == pytest.approx(1.0, abs=0.01)
    t = np.array([1e9, 1e10])
    assert np.diff(np.log(f.avar(t))) / np.diff(np.log(t)) == pytest.approx(-1.0, abs=0.01)
    assert abs(f.deviation(np.array([0.6]))[0]) < 0.05 and abs(f.deviation(np.array([5.5e5]))[0]) < 0.05
    assert f.deviation(np.array([0.4]))[0] < -0.05 and f.deviation(np.array([8e5]))[0] < -0.05


def test_flicker_streamed_adev_statistics(monte_carlo):
    """The streamed sum of Gauss-Markov terms against its closed form (all octaves: the Monte-Carlo test
    above) and, inside [tau_min, tau_max] where it is flicker noise (Greenhall edf for alpha = -1), the
    mean of the 4 channels' AVARs at each octave with edf >= 1000: its relative standard deviation is
    sqrt(2 / edf) / 2, the tolerance 4.5 of them (e.g. 2.3 % at m = 16); the same means against the
    ideal plateau, whose distance from the closed form there is < 0.7 % (discrete, tau_min = 10 dt)."""
    ms, ratio, _, _ = monte_carlo["flicker"]
    f = CASES["flicker"][0]
    checked = 0
    for j, m in enumerate(ms):
        edf = allantools.edf_greenhall(alpha=-1, d=2, m=int(m), N=N + 1, overlapping=True)
        if not (f.tau_min <= m * DT <= f.tau_max) or edf < 1000:
            continue
        tol = 4.5 * math.sqrt(2 / edf) / 2
        mean = ratio[:, j].mean()
        assert abs(mean - 1) < tol, (m, mean, tol)
        to_ideal = mean * f.avar(np.array([m * DT]), DT)[0] / FLICKER_FACTOR
        assert abs(to_ideal - 1) < tol + 0.014, (m, to_ideal)
        checked += 1
    assert checked >= 5


# ----------------------------------------------------------------------------- streams
PROCS = [White(), RandomWalk(), Ramp(), GaussMarkov(0.3), Quantisation(), Flicker(0.1, 100.0),
         Flicker(0.05, 50.0, per_decade=1, dt=0.01)]


@pytest.mark.parametrize("proc", PROCS, ids=lambda p: p.name)
def test_chunking_is_bitwise_invariant(proc):
    """Same seed -> the same series to the bit, for chunks of 1, 7, 4096 or all at once, and when every
    draw runs ahead of every value (as in the simulator's background thread)."""
    n, scale, dt = 9000, [1.0, 0.0, 3e-5], 0.01
    ref = proc.sample(scale, dt, n, np.random.default_rng(5))
    assert ref.shape == (n, 3) and np.all(np.isfinite(ref))
    assert not np.any(ref[:, 1]) and np.any(ref[:, 0])
    for chunk in (1, 7, 4096):
        got = proc.sample(scale, dt, n, np.random.default_rng(5), chunk=chunk)
        assert np.array_equal(got, ref), chunk
    draw, value = proc.stream(scale, dt, np.random.default_rng(5))
    edges = list(range(0, n, 1000)) + [n]
    drawn = [draw(a, b - a) for a, b in zip(edges, edges[1:])]  # all ahead
    got = np.concatenate([value(a, b - a, z) for (a, b), z in zip(zip(edges, edges[1:]), drawn)])
    assert np.array_equal(got, ref)


def test_stream_values_and_scaling():
    """Scale multiplies the unit process; the first samples follow the stated recursions."""
    dt = 0.04
    z = np.random.default_rng(3).standard_normal((5, 2))
    y = White().sample([2.0, 0.5], dt, 5, np.random.default_rng(3))
    np.testing.assert_array_equal(y, z * (np.array([2.0, 0.5]) / math.sqrt(dt)))
    w = RandomWalk().sample([2.0, 0.5], dt, 5, np.random.default_rng(3))
    assert np.all(w[0] == 0)
    np.testing.assert_allclose(w[1:], np.cumsum(z[1:], axis=0) * np.array([2.0, 0.5]) * math.sqrt(dt), rtol=1e-14)
    tc = 0.1
    g = GaussMarkov(tc).sample([2.0], dt, 3, np.random.default_rng(3))
    zz = np.random.default_rng(3).standard_normal((3, 1, 1))[:, 0, 0]
    phi = math.exp(-dt / tc)
    x0 = zz[0]
    x1 = phi * x0 + math.sqrt(1 - phi**2) * zz[1]
    np.testing.assert_allclose(g[:2, 0], 2.0 * np.array([x0, x1]), rtol=1e-14)
    u = np.random.default_rng(3).random((4, 1)) - 0.5
    qy = Quantisation().sample(0.2, dt, 3, np.random.default_rng(3))
    np.testing.assert_allclose(qy[:, 0], 0.2 * np.diff(u[:, 0]) / dt, rtol=1e-14)
    assert Ramp().stream([1.0], dt, np.random.default_rng(0))[0](0, 4) is None


def test_stream_must_run_in_time_order():
    draw, value = White().stream([1.0], 0.1, np.random.default_rng(0))
    value(0, 3, draw(0, 3))
    with pytest.raises(ValueError, match=r"^n0: expected the chunk that starts at sample 3"):
        value(5, 2, draw(5, 2))


# ----------------------------------------------------------------------------- named errors
def test_named_errors():
    with pytest.raises(ValueError, match=r"^tc: expected a correlation time > 0 s, got 0.0"):
        GaussMarkov(0.0)
    with pytest.raises(ValueError, match=r"^tc: expected a correlation time > 0 s, got -1.0"):
        GaussMarkov(-1)
    with pytest.raises(ValueError, match=r"^tc: expected a correlation time > 0 s"):
        gauss_markov_avar(np.array([1.0]), 0.0)
    with pytest.raises(TypeError, match=r"^tc:"):
        GaussMarkov("1 s")
    with pytest.raises(ValueError, match=r"^tau_min: expected tau_min < tau_max"):
        Flicker(tau_min=10.0, tau_max=1.0)
    with pytest.raises(ValueError, match=r"^tau_min: expected tau_min < tau_max"):
        Flicker(tau_min=10.0, tau_max=10.0)
    with pytest.raises(ValueError, match=r"^tau_min: expected a value > 0"):
        Flicker(tau_min=0.0)
    with pytest.raises(ValueError, match=r"^tau_min: expected tau_min >= dt"):
        Flicker(tau_min=0.1, dt=0.25)
    with pytest.raises(ValueError, match=r"^per_decade: expected an integer >= 1"):
        Flicker(per_decade=0)
    with pytest.raises(ValueError, match=r"^dt: this Flicker was fitted for dt = 0.25 s"):
        Flicker(dt=0.25).stream([1.0], 0.1, np.random.default_rng(0))
    rng = np.random.default_rng(0)
    for proc in (White(), GaussMarkov(1.0), Flicker()):
        with pytest.raises(ValueError, match=r"^scale: expected amplitudes >= 0"):
            proc.stream([1.0, -1e-9], 0.1, rng)
        with pytest.raises(ValueError, match=r"^scale: expected finite values"):
            proc.stream([np.nan], 0.1, rng)
        with pytest.raises(ValueError, match=r"^scale: expected finite values"):
            proc.stream([np.inf], 0.1, rng)
        with pytest.raises(ValueError, match=r"^dt: expected a value > 0"):
            proc.stream([1.0], 0.0, rng)
        with pytest.raises(ValueError, match=r"^dt: expected a value > 0"):
            proc.stream([1.0], -0.1, rng)
        with pytest.raises(TypeError, match=r"^rng: expected a numpy.random.Generator"):
            proc.stream([1.0], 0.1, 42)
        with pytest.raises(ValueError, match=r"^dt: expected a value > 0"):
            proc.avar(np.array([1.0]), 0.0)
        with pytest.raises(ValueError, match=r"^tau: expected multiples m dt"):
            proc.avar(np.array([1.0, 0.15]), 0.1)
        with pytest.raises(ValueError, match=r"^tau: expected averaging times > 0 s"):
            proc.avar(np.array([0.0]))
    with pytest.raises(ValueError, match=r"^acov: expected at least 2 max\(m\) = 8 lags"):
        avar_from_autocovariance(np.ones(5), [4])
    with pytest.raises(ValueError, match=r"^m: expected a non-empty 1-d array of integers >= 1"):
        avar_from_autocovariance(np.ones(5), [0])
