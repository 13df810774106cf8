#!/usr/bin/env python3
"""The fraction of a Perlin octave's power below the grid's Nyquist limit (kNyquistFraction in
lib/src/noise/Fractal.cc; OctaveWeighting::Nyquist in OctaveSchedule.h).

Perlin noise is N(x) = sum_j g_j . (x - j) prod_a psi(x_a - j_a) with psi(t) = 1 - fade(|t|)
(quintic fade, |t| < 1) and gradients g_j independent from corner to corner with uncorrelated,
zero-mean components (pbrt's 16 gradients: the sign bits are independent). Its power spectrum
is therefore S(k) = sum_a s_a |phi^(k_a)|^2 prod_{b != a} |psi^(k_b)|^2 with phi(t) = t psi(t)
and s_a the variance of gradient component a. The grid of voxel size h samples without aliasing
the cube max |k_a| <= c = 1/(2h) (cycles per unit): the alias-error truth (bench/AliasError.cc)
zeroes every wavenumber outside that cube. The fraction of the power inside the cube is

    F(c) = B(c) A(c)^2 / (B(inf) A(inf)^2),  A(c) = int_{-c}^{c} |psi^|^2,  B(c) = int |phi^|^2,

whatever the s_a are. A(inf) = int psi^2 and B(inf) = int t^2 psi^2 (Parseval). Printed as the
C++ table over log2(c) = -3, -2.75, ..., 2.25; the C++ table adds a node 0 at -3.25 (F is
0 below it) and takes F as 1 above 2.25.
Run: python3 bench/perlin_spectrum.py
"""
import math

NT = 2000  # Simpson intervals over t in [0, 1]


def fade(t):
    return t * t * t * (t * (t * 6 - 15) + 10)


def psi(t):
    return 1.0 - fade(t)


def simpson(f, a, b, n):
    h = (b - a) / n
    s = f(a) + f(b)
    for i in range(1, n):
        s += (4 if i % 2 else 2) * f(a + i * h)
    return s * h / 3


TS = [i / NT for i in range(NT + 1)]
WS = [(1 if i in (0, NT) else 4 if i % 2 else 2) / (3 * NT) for i in range(NT + 1)]
PS = [psi(t) for t in TS]


def psi_hat(k):  # real, even
    return 2 * sum(w * p * math.cos(2 * math.pi * k * t) for t, w, p in zip(TS, WS, PS))


def phi_hat(k):  # |.|, odd
    return 2 * sum(w * t * p * math.sin(2 * math.pi * k * t) for t, w, p in zip(TS, WS, PS))


def main():
    a_inf = 2 * simpson(lambda t: psi(t) ** 2, 0, 1, NT)
    b_inf = 2 * simpson(lambda t: (t * psi(t)) ** 2, 0, 1, NT)
    log2s = [-3 + 0.25 * i for i in range(22)]
    dk = 1.0 / 512
    kmax = 2.0 ** log2s[-1]
    ks = [i * dk for i in range(int(kmax / dk) + 1)]
    pa = [psi_hat(k) ** 2 for k in ks]
    pb = [phi_hat(k) ** 2 for k in ks]
    # Cumulative trapezoid integrals over [0, k] (times 2 for [-k, k]).
    ca, cb = [0.0], [0.0]
    for i in range(1, len(ks)):
        ca.append(ca[-1] + dk * (pa[i] + pa[i - 1]))
        cb.append(cb[-1] + dk * (pb[i] + pb[i - 1]))

    def cum(c, table):  # linear between the nodes
        x = c / dk
        i = min(int(x), len(ks) - 2)
        return table[i] + (x - i) * (table[i + 1] - table[i])

    values = []
    for l2 in log2s:
        c = 2.0 ** l2
        values.append(cum(c, cb) * cum(c, ca) ** 2 / (b_inf * a_inf ** 2))
    print("// log2(c) = -3 + 0.25 i, i = 0 .. %d (bench/perlin_spectrum.py)" % (len(values) - 1))
    for i in range(0, len(values), 4):
        print("    " + ", ".join("%.6f" % v for v in values[i:i + 4]) + ",")


if __name__ == "__main__":
    main()
