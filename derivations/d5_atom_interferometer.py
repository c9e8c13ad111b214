"""
d5: the light-pulse atom interferometer head
============================================

The closed forms of ``errbudget.model.atom``, derived from the sensitivity function.

A pi/2 - pi - pi/2 sequence, pulse separation T, pi/2 duration tau (Rabi frequency
Omega_R = pi/(2 tau)), time from the centre of the pi pulse. The sensitivity function of
P. Cheinet et al., IEEE Trans. Instrum. Meas. 57 (2008) 1141, for t >= 0 (odd in t)::

    g = sin(Omega_R t)           0 <= t < tau
        1                        tau <= t < T + tau
        -sin(Omega_R (T - t))    T + tau <= t < T + 2 tau

The phase of an acceleration a(t) is k_eff int f a dt with f = -int_{-inf}^t g (even). Here,
from g alone:

1. f on each piece (continuous, f' = -g) and the scale factor S = int f = (T + 2 tau)(T + 4 tau/pi).
2. int f^2 (the white-vibration coupling) and int t^2 f (the window's second moment), as
   polynomials in T and tau; for short pulses 2 T^3/3 and T^4/6.
3. The transfer function F(w) = int f cos(w t) dt, each piece integrated by 40-digit
   quadrature (mpmath), against Cheinet's closed form divided by i w and against the
   library's singularity-free form, at rational points; its short-pulse limit (4/w^2) sin^2(w T/2)
   exactly; Parseval int F^2 dw / 2 pi = int f^2 for short pulses, exactly.
4. White vibration of one-sided PSD S_a: sigma_phi^2 = k^2 (S_a/2) int f^2 = k^2 S_a T^3/3.
5. A Gaussian cloud's contrast: E cos(c v) = exp(-c^2 sigma_v^2 / 2) for v ~ N(0, sigma_v^2),
   ``c = 2 k_eff S |Omega_perp|``: the contrast law.
6. The fringe range a_max = pi/(k_eff S): Rb87 at T = 14 ms and 44 ms (short pulses).

Every result is compared with the library's numbers (``main`` returns them; the tests
assert them).
"""
import sympy as sp

T, tau, s, w = sp.symbols("T tau s omega", positive=True)
OM = sp.pi / (2 * tau)
EDGES = [0, tau, T + tau, T + 2 * tau]
G = [sp.sin(OM * s), sp.Integer(1), -sp.sin(OM * (T - s))]


def pieces():
    """f on each piece for s >= 0, integrated from the end of the sequence: f(s) = int_s^end g."""
    out = []
    for i in range(3):
        tail = sum(sp.integrate(G[j], (s, EDGES[j], EDGES[j + 1])) for j in range(i + 1, 3))
        out.append(sp.simplify(sp.integrate(G[i], (s, s, EDGES[i + 1])) + tail))
    return out


def main(verbose=True):
    from mpmath import mp

    from errbudget.model import atom

    mp.dps = 40
    out = {}
    F = pieces()
    stated = [sp.cos(OM * s) / OM + T + 1 / OM, T + tau - s + 1 / OM, (1 + sp.cos(OM * (s - T))) / OM]
    out["pieces_vs_stated"] = all(sp.simplify(a - b) == 0 for a, b in zip(F, stated))
    out["derivative"] = all(sp.simplify(sp.diff(a, s) + g) == 0 for a, g in zip(F, G))
    out["continuity"] = all(sp.simplify(F[i].subs(s, EDGES[i + 1]) - F[i + 1].subs(s, EDGES[i + 1])) == 0
                            for i in range(2)) and sp.simplify(F[2].subs(s, EDGES[3])) == 0

    def total(expr_of_piece):
        return sp.expand(sp.simplify(2 * sum(sp.integrate(expr_of_piece(F[i]), (s, EDGES[i], EDGES[i + 1]))
                                             for i in range(3))))

    S = total(lambda f: f)
    out["scale_factor"] = sp.factor(S)
    out["scale_factor_vs_stated"] = sp.simplify(S - (T + 2 * tau) * (T + 4 * tau / sp.pi)) == 0
    energy = total(lambda f: f**2)
    moment = total(lambda f: s**2 * f)
    out["energy"], out["moment"] = sp.collect(energy, T), sp.collect(moment, T)
    out["energy_short"] = sp.limit(energy, tau, 0)
    out["moment_short"] = sp.limit(moment, tau, 0)

    # the library's numbers at random rational points
    pts = [(sp.Rational(14, 1000), sp.Rational(2, 100000)), (sp.Rational(3, 100), sp.Rational(7, 10000)),
           (sp.Rational(1, 1000), sp.Rational(1, 5000))]
    worst = 0.0
    for Tv, tv in pts:
        for expr, fun in ((S, atom.scale_factor), (energy, atom.response_energy), (moment, atom.response_moment)):
            ref = float(expr.subs({T: Tv, tau: tv}))
            worst = max(worst, abs(fun(float(Tv), float(tv)) / ref - 1))
    out["library_polynomials"] = worst

    # the transfer function: each piece's integral by 40-digit quadrature (mpmath; a symbolic integral of the three
    # pieces takes SymPy over 20 s) against Cheinet's form and the library's
    def direct_transfer(sub):
        total = mp.mpf(0)
        for i in range(3):
            f = sp.lambdify(s, (F[i] * sp.cos(w * s)).subs(sub), "mpmath")
            lo, hi = (mp.mpf(sp.N(sp.sympify(EDGES[j]).subs(sub), 45)) for j in (i, i + 1))
            total += mp.quad(f, [lo, hi])
        return 2 * total

    cheinet = (4 * OM / (w * (OM**2 - w**2)) * sp.sin(w * (T + 2 * tau) / 2)
               * (sp.cos(w * (T + 2 * tau) / 2) + OM / w * sp.sin(w * T / 2)))
    worst_c, worst_l = 0.0, 0.0
    for Tv, tv in pts:
        for wv in (sp.Rational(3, 1), sp.Rational(701, 7), sp.Rational(52001, 13), sp.Rational(123457, 3)):
            sub = {T: Tv, tau: tv, w: wv}
            direct = direct_transfer(sub)
            worst_c = max(worst_c, float(abs(mp.mpf(sp.N(cheinet.subs(sub), 45)) / direct - 1)))
            worst_l = max(worst_l, abs(float(atom.transfer(float(wv), float(Tv), float(tv))) / float(direct) - 1))
    out["transfer_cheinet_vs_integral"] = worst_c
    out["transfer_library_vs_integral"] = worst_l
    short = sp.integrate(2 * (T - s) * sp.cos(w * s), (s, 0, T))
    out["transfer_short"] = sp.simplify(sp.expand_trig(short - 4 * sp.sin(w * T / 2) ** 2 / w**2)) == 0
    x = sp.Symbol("x", positive=True)  # x = w T / 2: F^2 = T^4 sin^4 x / x^4, dw = 2 dx / T, both signs of w
    parseval = 2 * sp.integrate(T**4 * sp.sin(x) ** 4 / x**4 * 2 / T, (x, 0, sp.oo)) / (2 * sp.pi)
    out["parseval_short"] = sp.simplify(parseval - out["energy_short"]) == 0

    # white vibration, one-sided PSD S_a (two-sided S_a/2): sigma_phi^2 = k^2 S_a/2 int f^2
    k, Sa = sp.symbols("k S_a", positive=True)
    out["vibration_short"] = sp.simplify(k**2 * Sa / 2 * out["energy_short"] - k**2 * Sa * T**3 / 3) == 0

    # contrast: E cos(c v), v ~ N(0, sigma^2)
    v, c, sig = sp.symbols("v c sigma", positive=True)
    mean_cos = sp.integrate(sp.cos(c * v) * sp.exp(-v**2 / (2 * sig**2)) / sp.sqrt(2 * sp.pi * sig**2),
                            (v, -sp.oo, sp.oo))
    out["contrast_law"] = sp.simplify(mean_cos - sp.exp(-c**2 * sig**2 / 2)) == 0

    # the fringe range of Rb87
    k_rb = 4 * sp.pi / sp.Float(atom.SPECIES["Rb87"].wavelength, 20)
    out["a_max_14ms"] = float(sp.pi / (k_rb * sp.Rational(14, 1000) ** 2))
    out["a_max_44ms"] = float(sp.pi / (k_rb * sp.Rational(44, 1000) ** 2))
    out["a_max_library"] = max(abs(atom.fringe_range(t, atom.k_eff("Rb87")) / out[key] - 1)
                               for t, key in ((0.014, "a_max_14ms"), (0.044, "a_max_44ms")))
    if verbose:
        for key, val in out.items():
            print(f"{key:32s} {val}")
    return out


if __name__ == "__main__":
    main()
