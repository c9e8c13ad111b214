"""The atom-interferometer head's closed forms (errbudget.model.atom) against numerics and Monte Carlo.

Each closed form is checked by a route that does not share it: the FFT of the sampled
sensitivity function, adaptive quadrature of the response, the binomial statistics of
detected atoms, a head's phase under sampled white vibration, a sampled thermal cloud.
Monte-Carlo tolerances are set from the sample count (fixed seeds).
"""
import numpy as np
import pytest
from scipy.integrate import quad

from errbudget.model import atom

RB = atom.SPECIES["Rb87"]
K = RB.k_eff


def test_species_and_k_eff():
    """k_eff = 4 pi / lambda (Steck's D2 lines): Rb87 1.6106e7 rad/m, the issue's 1.61e7."""
    assert K == pytest.approx(4 * np.pi / 780.241209686e-9, rel=1e-15)
    assert K == pytest.approx(1.61e7, rel=1e-3)
    assert atom.k_eff("Cs133") == pytest.approx(4 * np.pi / 852.34727582e-9, rel=1e-15)
    with pytest.raises(ValueError, match="species"):
        atom.species("K40")


def test_fringe_range_rb87():
    """a_max = pi/(k_eff T^2): 9.952e-4 m/s^2 at 14 ms, 1.0075e-4 at 44 ms (the paper's 1e-3 .. 1e-4)."""
    assert atom.fringe_range(0.014, K) == pytest.approx(9.952056e-4, rel=1e-6)
    assert atom.fringe_range(0.044, K) == pytest.approx(1.007543e-4, rel=1e-6)


@pytest.mark.parametrize("tau", [0.0, 20e-6])
def test_response_is_minus_the_integral_of_the_sensitivity(tau):
    """f = -int g: the cumulative integral of a finely sampled g against f (second-order accurate)."""
    T = 0.014
    h = 1e-7
    t = np.arange(-(T + 2 * tau) - 10 * h, T + 2 * tau + 10 * h, h)
    g = atom.sensitivity(t + h / 2, T, tau)  # midpoints
    f = -np.concatenate([[0.0], np.cumsum(g)[:-1]]) * h
    assert np.max(np.abs(f - atom.response(t, T, tau))) < 3 * h


def test_short_pulse_transfer_against_fft_of_the_sampled_sensitivity():
    """|F(w)| = (4/w^2) sin^2(w T/2) against |FFT(g)| / w, g sampled at the midpoints of cells whose edges
    hold its jumps (midpoint rule of a piecewise-constant g: relative error (w h)^2/24 < 2e-7 here)."""
    T = 0.014
    n_half = 20000
    h = T / n_half
    n = 2**20  # zero padding: frequency step 2 pi/(n h) = 0.6 rad/s
    t = (np.arange(n) - n // 2 + 0.5) * h
    g = atom.sensitivity(t, T)
    spec = np.fft.fft(np.fft.ifftshift(g)) * h
    wk = 2 * np.pi * np.fft.fftfreq(n, h)
    sel = (wk > 1.0) & (wk < 2000.0)
    # the shift of half a cell puts the grid's origin at -h/2: a phase only, the modulus is unchanged
    num = np.abs(spec[sel]) / wk[sel]
    ref = atom.transfer(wk[sel], T)
    assert np.max(np.abs(num - ref)) / atom.scale_factor(T) < 1e-6
    assert np.allclose(ref, 4 / wk[sel] ** 2 * np.sin(wk[sel] * T / 2) ** 2, rtol=1e-14, atol=0)


def _quad_cos(T, tau, w):
    edges = [0.0, tau, T + tau, T + 2 * tau] if tau else [0.0, T]
    return 2 * sum(quad(lambda s: atom.response(s, T, tau), a, b, weight="cos", wvar=w, epsabs=0, epsrel=1e-11,
                        limit=500)[0] for a, b in zip(edges[:-1], edges[1:]))


@pytest.mark.parametrize("T,tau", [(0.014, 20e-6), (0.06, 1e-5), (0.002, 2e-4)])
def test_finite_pulse_transfer_against_quadrature(T, tau):
    """The finite-pulse F(w) (Cheinet et al. 2008, singularity-free form) against adaptive quadrature of
    f cos(w t), at 1e-6 relative, from 0.1 rad/s to past the Rabi frequency, including w = Omega_R."""
    om = np.pi / (2 * tau)
    ws = np.concatenate([np.geomspace(0.1, 3 * om, 40), [om, om * (1 + 1e-7), om * (1 - 3e-6)]])
    S = atom.scale_factor(T, tau)
    for w in ws:
        ref = _quad_cos(T, tau, w)
        got = float(atom.transfer(w, T, tau))
        assert abs(got - ref) <= 1e-6 * abs(ref) + 1e-12 * S, (w, got, ref)
    assert atom.transfer(0.0, T, tau) == S
    assert atom.transfer(0.0, T, tau, normalised=True) == 1.0


@pytest.mark.parametrize("tau", [0.0, 20e-6])
def test_energy_of_the_transfer_function(tau):
    """int |F(w)|^2 dw/2 pi (Gauss-Legendre on each half period up to w T/2 = 4e4) against the closed form
    int f^2 = 2 T^3/3 + ... (Parseval; the tail beyond is below 1e-13 of it)."""
    T = 0.014
    x, wq = np.polynomial.legendre.leggauss(16)
    X = 4e4
    edges = np.arange(0.0, X + np.pi / 2, np.pi / 2)
    a, b = edges[:-1, None], edges[1:, None]
    xs = ((a + b) / 2 + (b - a) / 2 * x).ravel()
    ws = ((b - a) / 2 * wq).ravel()
    w = 2 * xs / T
    total = 2 * np.sum(ws * 2 / T * atom.transfer(w, T, tau) ** 2) / (2 * np.pi)
    assert total == pytest.approx(atom.response_energy(T, tau), rel=1e-9)


def test_scale_factor_and_moments_against_quadrature():
    T, tau = 0.014, 20e-6
    edges = [0.0, tau, T + tau, T + 2 * tau]

    def integ(fun):
        return 2 * sum(quad(fun, a, b, epsabs=0, epsrel=1e-13)[0] for a, b in zip(edges[:-1], edges[1:]))

    assert integ(lambda s: atom.response(s, T, tau)) == pytest.approx((T + 2 * tau) * (T + 4 * tau / np.pi), rel=1e-12)
    assert integ(lambda s: atom.response(s, T, tau) ** 2) == pytest.approx(atom.response_energy(T, tau), rel=1e-12)
    assert integ(lambda s: s**2 * atom.response(s, T, tau)) == pytest.approx(atom.response_moment(T, tau), rel=1e-12)
    assert atom.scale_factor(T) == T**2 and atom.response_energy(T) == pytest.approx(2 * T**3 / 3, rel=1e-15)
    assert atom.response_moment(T) == pytest.approx(T**4 / 6, rel=1e-15)


@pytest.mark.parametrize("tau", [0.0, 20e-6])
def test_window_nodes(tau):
    """The quadrature of the window average: weights sum to 1, exact for a cubic (short pulses: degree 6),
    second moment M/S."""
    T = 0.014
    t, w = atom.window_nodes(T, tau, order=4)
    assert np.all(np.diff(t) > 0) and w.sum() == pytest.approx(1.0, abs=1e-15)
    assert np.sum(w * t**2) == pytest.approx(atom.response_moment(T, tau) / atom.scale_factor(T, tau), rel=1e-12)
    assert abs(np.sum(w * t**3)) < 1e-18
    with pytest.raises(ValueError, match="order"):
        atom.window_nodes(T, tau, order=0)


def test_projection_noise_against_binomial_shots():
    """sigma_a = 1/(C sqrt(N) k_eff T^2) per shot: shots of N atoms each read at mid-fringe, the population
    binomial, the phase from it by the fringe's slope C/2; std of 20000 shots within 5 of its standard errors."""
    T, N, C = 0.014, 1e5, 0.6
    sig = atom.projection_noise(T, N, C, K)
    assert sig == pytest.approx(1 / (C * np.sqrt(N) * K * T**2), rel=1e-15)
    rng = np.random.default_rng(11)
    shots = 20000
    p = rng.binomial(int(N), 0.5, shots) / N  # P = (1 - C cos phi)/2 at phi = pi/2
    a = (p - 0.5) / (C / 2) / (K * T**2)
    est = a.std(ddof=1)
    assert abs(est / sig - 1) < 5 * np.sqrt(1 / (2 * (shots - 1)))


def test_vibration_coupling_against_a_head_in_white_vibration():
    """sigma_phi^2 = k_eff^2 S_a T^3/3 for white vibration of one-sided PSD S_a: 4000 heads, each the phase
    k_eff sum f(t_i) a_i h of white samples a_i of variance S_a/(2 h); within 5 standard errors of a variance."""
    T, Sa = 0.01, 1e-12
    h = T / 500
    t = (np.arange(-500, 500) + 0.5) * h
    f = atom.response(t, T)
    rng = np.random.default_rng(5)
    n = 4000
    a = rng.standard_normal((n, t.size)) * np.sqrt(Sa / (2 * h))
    phi = K * (a @ f) * h
    ref = atom.vibration_phase_variance(Sa, T, K)
    assert ref == pytest.approx(K**2 * Sa * T**3 / 3, rel=1e-12)
    disc = K**2 * Sa / 2 * h * np.sum(f**2)  # the discrete sum's own expectation: 1e-6 from the integral
    assert disc == pytest.approx(ref, rel=1e-5)
    assert abs(phi.var(ddof=1) / ref - 1) < 5 * np.sqrt(2 / (n - 1))


def test_contrast_against_a_thermal_cloud():
    """C(Omega) = C0 exp(-(2 k S |Omega_perp| sigma_v)^2/2) against 2e5 atoms of a 2 uK Rb87 cloud, each with
    the Coriolis phase 2 k S axis.(Omega x v), over |Omega| in [0, 0.1] rad/s: within 2 % of C0 everywhere
    (the MC's standard error is 0.16 % of C0), and 2 % relative where C > 0.05 C0."""
    T, C0 = 0.014, 0.8
    sv = atom.velocity_spread(2e-6, RB.mass)
    assert sv == pytest.approx(0.0138325, rel=1e-5)
    rng = np.random.default_rng(3)
    v = rng.standard_normal((200000, 3)) * sv
    axis = np.array([0.0, 0.0, 1.0])
    for mag in np.linspace(0.0, 0.1, 21):
        om = mag * np.array([0.6, 0.0, 0.8])
        phase = 2 * K * atom.scale_factor(T) * (np.cross(om, v) @ axis)
        mc = C0 * abs(np.mean(np.exp(1j * phase)))
        ref = float(atom.contrast(om, axis, C0, T, K, sv))
        assert abs(mc - ref) < 0.02 * C0, (mag, mc, ref)
        if ref > 0.05 * C0:
            assert abs(mc / ref - 1) < 0.02, (mag, mc, ref)


def test_coriolis_bias():
    om, v = np.array([0.0, 0.0, 0.1]), np.array([0.01, 0.0, 0.0])
    assert np.allclose(atom.coriolis_bias(om, v), [0.0, 2e-3, 0.0], rtol=0, atol=1e-18)


@pytest.mark.parametrize("call,name", [
    (lambda: atom.scale_factor(0.0), "T"),
    (lambda: atom.scale_factor(-0.01), "T"),
    (lambda: atom.scale_factor(0.01, -1e-6), "tau"),
    (lambda: atom.projection_noise(0.01, -5, 0.5, K), "atoms"),
    (lambda: atom.projection_noise(0.01, 1e5, 0.0, K), "fringe_contrast"),
    (lambda: atom.projection_noise(0.01, 1e5, 1.2, K), "fringe_contrast"),
    (lambda: atom.velocity_spread(-1e-6, RB.mass), "temperature"),
    (lambda: atom.vibration_phase_variance(-1.0, 0.01, K), "psd"),
    (lambda: atom.species("Sr88"), "species"),
])
def test_bad_input_names_the_parameter(call, name):
    with pytest.raises(ValueError, match=name):
        call()
