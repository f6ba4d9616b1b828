#!/usr/bin/env python3
"""Fits the polynomial kernels of crates/burnish/src/math.rs (sin, cos, atan) in 50-digit arithmetic.

Least squares on Chebyshev nodes, weighted for relative error; prints the coefficients and the worst
relative error of the f64 evaluation (Horner) against math.sin/cos/atan. Requires mpmath and numpy.
Run: python3 tools/refgen/fit_kernels.py
"""
import math

import mpmath as mp
import numpy as np

mp.mp.dps = 50


def fit(f, lo_u, hi_u, deg, basis_scale):
    """Fits f(u) ~ sum c_j u^j, minimising error weighted by basis_scale(u)."""
    n = 6 * deg + 60
    us = [lo_u + (hi_u - lo_u) * (1 - mp.cos(mp.pi * (k + 0.5) / n)) / 2 for k in range(n)]
    a = mp.matrix(n, deg + 1)
    b = mp.matrix(n, 1)
    for i, u in enumerate(us):
        w = basis_scale(u)
        for j in range(deg + 1):
            a[i, j] = u ** j * w
        b[i] = f(u) * w
    sol = mp.lu_solve(a.T * a, a.T * b)
    return [float(c) for c in sol]


def horner(c, u):
    p = 0.0
    for cc in reversed(c):
        p = p * u + cc
    return p


def main():
    q = mp.pi / 4
    # sin x = x + x^3 P(x^2)
    for deg in (5, 6):
        c = fit(lambda u: (mp.sin(mp.sqrt(u)) - mp.sqrt(u)) / mp.sqrt(u) ** 3, mp.mpf(0), q * q, deg,
                lambda u: u)
        xs = np.linspace(1e-6, float(q), 40001)
        err = max(abs((x + x * x * x * horner(c, x * x)) - math.sin(x)) / math.sin(x) for x in xs)
        print(f"sin deg {deg}: rel err {err:.3e}\n  {c}")
    # cos x = 1 - x^2/2 + x^4 Q(x^2)
    for deg in (5, 6):
        c = fit(lambda u: (mp.cos(mp.sqrt(u)) - 1 + u / 2) / u ** 2 if u > 0 else mp.mpf(1) / 24, mp.mpf(0),
                q * q, deg, lambda u: u * u)
        xs = np.linspace(0, float(q), 40001)
        err = max(abs((1 - x * x / 2 + (x * x) ** 2 * horner(c, x * x)) - math.cos(x)) / math.cos(x) for x in xs)
        print(f"cos deg {deg}: rel err {err:.3e}\n  {c}")
    # atan x = x + x^3 P(x^2) on |x| <= tan(pi/12)
    a = mp.tan(mp.pi / 12)
    for deg in (7, 8):
        c = fit(lambda u: (mp.atan(mp.sqrt(u)) - mp.sqrt(u)) / mp.sqrt(u) ** 3, mp.mpf(0), a * a, deg,
                lambda u: u)
        xs = np.linspace(1e-6, float(a), 40001)
        err = max(abs((x + x * x * x * horner(c, x * x)) - math.atan(x)) / math.atan(x) for x in xs)
        print(f"atan deg {deg}: rel err {err:.3e}\n  {c}")


if __name__ == "__main__":
    main()
