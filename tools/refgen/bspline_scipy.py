#!/usr/bin/env python3
"""Reference interpolating B-splines from SciPy (scipy.interpolate.make_interp_spline), an independent
implementation of the spline Burnish's interp::BSpline builds: odd degree k, the clamped knot vector
(end times repeated k+1 times, interior node times once) and the derivatives of orders 1..(k-1)/2
prescribed at both ends through bc_type.

For each case the file holds the inputs (node times, values, end derivatives), SciPy's knots `t` and
coefficients `c`, and the values plus derivatives 0..k at evaluation times (the nodes, the midpoints
and random times), as SciPy evaluates them.

It also holds the same derivatives of the same spline computed in 40-digit arithmetic (mpmath): the
collocation system of the double-precision inputs solved exactly enough, then evaluated from the
recursive definition of the B-splines. High derivatives of a smooth spline are ill-conditioned functions
of its coefficients (the k-th derivative is a k-th difference of coefficients divided by h^k), so SciPy
itself is only accurate to about 1e-7 there; the 40-digit values show how far each double-precision
implementation is from the exact spline.

Writes crates/burnish/tests/data/bspline_scipy.json.
Run: /opt/refvenv/bin/python tools/refgen/bspline_scipy.py   (needs numpy, scipy, mpmath)
"""
from functools import lru_cache

import mpmath as mp
import numpy as np
from scipy.interpolate import make_interp_spline

from common import header, tolist, write

RNG = np.random.default_rng(20261214)


def smooth_channels(t, dim, duration):
    """Smooth joint-like functions of time and their analytic derivatives of any order."""
    amp = 0.3 + 0.7 * RNG.random(dim)
    freq = 2 * np.pi * (0.5 + 1.5 * RNG.random(dim)) / duration
    phase = 2 * np.pi * RNG.random(dim)
    drift = RNG.normal(0.0, 0.5, dim) / duration

    def deriv(x, d):
        x = np.asarray(x, dtype=float)[:, None]
        # d-th derivative of amp sin(freq x + phase) is amp freq^d sin(freq x + phase + d pi / 2).
        out = amp * freq**d * np.sin(freq * x + phase + d * np.pi / 2)
        if d == 0:
            out = out + drift * x
        elif d == 1:
            out = out + drift
        return out

    return deriv


def nonuniform_times(n_nodes, lo, hi):
    steps = lo + (hi - lo) * RNG.random(n_nodes - 1)
    return np.concatenate([[0.0], np.cumsum(steps)]) + RNG.normal(0.0, 1.0)


def eval_times(t, n_random, every=1):
    mids = 0.5 * (t[:-1] + t[1:])
    rand = np.sort(RNG.uniform(t[0], t[-1], n_random))
    return np.concatenate([t[::every], [t[-1]], mids[::every], rand])


mp.mp.dps = 40


def exact_spline(knots, k, t, y, start, end):
    """The interpolating spline in 40-digit arithmetic: returns (coefficients, span finder, basis)."""
    T = [mp.mpf(v) for v in knots]
    n = len(t) - 1
    m = n + k
    r = (k - 1) // 2

    def span(x):
        i = int(np.searchsorted(t, x, side="right")) - 1
        return k + min(max(i, 0), n - 1)

    def basis(l, x, nu):
        """nu-th derivatives of B_{l-k}, ..., B_l at x, on span l (degree-0 function B_l = 1)."""
        x = mp.mpf(x)

        @lru_cache(maxsize=None)
        def b(j, p, d):
            if p == 0:
                return mp.mpf(1) if (j == l and d == 0) else mp.mpf(0)
            g0, g1 = T[j + p] - T[j], T[j + p + 1] - T[j + 1]
            if d == 0:
                a = (x - T[j]) / g0 * b(j, p - 1, 0) if g0 != 0 else 0
                c = (T[j + p + 1] - x) / g1 * b(j + 1, p - 1, 0) if g1 != 0 else 0
            else:
                a = p / g0 * b(j, p - 1, d - 1) if g0 != 0 else 0
                c = -p / g1 * b(j + 1, p - 1, d - 1) if g1 != 0 else 0
            return a + c

        return [b(j, k, nu) for j in range(l - k, l + 1)]

    # Collocation rows (first column, values) in SciPy's order: start derivatives, nodes, end derivatives.
    rows, rhs = [], []
    for d in range(1, r + 1):
        rows.append((0, basis(k, t[0], d)))
        rhs.append([mp.mpf(v) for v in start[d - 1]])
    for i in range(n + 1):
        l = span(t[i])
        rows.append((l - k, basis(l, t[i], 0)))
        rhs.append([mp.mpf(v) for v in y[i]])
    for d in range(1, r + 1):
        rows.append((m - 1 - k, basis(m - 1, t[n], d)))
        rhs.append([mp.mpf(v) for v in end[d - 1]])
    # Banded Gaussian elimination with partial pivoting on sparse rows (dicts column -> value).
    A = [{c0 + j: v for j, v in enumerate(vals) if v != 0} for c0, vals in rows]
    B = [list(b) for b in rhs]
    for col in range(m):
        cand = [i for i in range(col, min(m, col + 2 * k + 1)) if A[i].get(col, 0) != 0]
        p = max(cand, key=lambda i: abs(A[i][col]))
        A[col], A[p] = A[p], A[col]
        B[col], B[p] = B[p], B[col]
        for i in range(col + 1, min(m, col + 2 * k + 1)):
            f = A[i].get(col, 0)
            if f == 0:
                continue
            f = f / A[col][col]
            for c, v in A[col].items():
                A[i][c] = A[i].get(c, 0) - f * v
            del A[i][col]
            B[i] = [bi - f * bc for bi, bc in zip(B[i], B[col])]
    C = [None] * m
    for i in range(m - 1, -1, -1):
        acc = list(B[i])
        for c, v in A[i].items():
            if c > i:
                acc = [a - v * cc for a, cc in zip(acc, C[c])]
        C[i] = [a / A[i][i] for a in acc]
    return C, span, basis


def exact_derivatives(C, span, basis, k, x, dim):
    """Derivatives 0..k at x, and per order and channel the evaluation scale
    max_x sum_j |c_j| |B_j^(d)(x)|: the size of the terms a d-th derivative is summed from, so that
    rounding errors of relative size eps in the coefficients move it by about eps times that scale."""
    out, scales = [], []
    for nu in range(k + 1):
        rows = []
        scale = [0.0] * dim
        for xv in x:
            l = span(xv)
            bs = basis(l, xv, nu)
            rows.append([float(sum(bj * C[l - k + j][c] for j, bj in enumerate(bs))) for c in range(dim)])
            for c in range(dim):
                mag = float(sum(abs(bj) * abs(C[l - k + j][c]) for j, bj in enumerate(bs)))
                scale[c] = max(scale[c], mag)
        out.append(rows)
        scales.append(scale)
    return out, scales


def bits(a):
    """IEEE-754 bit patterns: serde_json (without its float_roundtrip feature) may misround a decimal
    by one ulp, and a one-ulp change of a node time moves high derivatives by far more than 1e-9."""
    return np.ascontiguousarray(a, dtype=np.float64).ravel().view(np.uint64).tolist()


def case(name, t, dim, k, analytic=None, every=1, n_random=20, note=""):
    r = (k - 1) // 2
    duration = t[-1] - t[0]
    if analytic is None:
        y = RNG.normal(0.0, 1.0, (len(t), dim)).cumsum(axis=0) * 0.1
        start = [RNG.normal(0.0, 1.0 + 2.0 * d, dim) for d in range(r)]
        end = [RNG.normal(0.0, 1.0 + 2.0 * d, dim) for d in range(r)]
        source = "random walk values, random end derivatives"
    else:
        f = analytic(t, dim, duration)
        y = f(t, 0)
        start = [f([t[0]], d + 1)[0] for d in range(r)]
        end = [f([t[-1]], d + 1)[0] for d in range(r)]
        source = "sines plus drift; end derivatives of those functions"
    bc = ([(d + 1, start[d]) for d in range(r)], [(d + 1, end[d]) for d in range(r)])
    spl = make_interp_spline(t, y, k=k, bc_type=bc)
    x = eval_times(t, n_random, every)
    derivs = [tolist(spl(x, nu=d)) for d in range(k + 1)]
    C, span, basis = exact_spline(spl.t, k, t, y, start, end)
    exact, scales = exact_derivatives(C, span, basis, k, x, dim)
    return {
        "name": name,
        "note": note or source,
        "degree": k,
        "dim": dim,
        "t_bits": bits(t),
        "y_bits": bits(y),
        "start_bits": bits(start),
        "end_bits": bits(end),
        "knots_bits": bits(spl.t),
        "eval_times_bits": bits(x),
        "coefficients": tolist(spl.c),
        "derivatives": derivs,
        "exact_derivatives": exact,
        "evaluation_scale": scales,
    }


def main():
    cases = [
        # The paper's layout: 71 evenly spaced nodes over 30 s, six joints.
        case("uniform71_k5", np.linspace(0.0, 30.0, 71), 6, 5, smooth_channels),
        case("nonuniform40_k5", nonuniform_times(40, 0.05, 0.5), 6, 5),
        case("nonuniform25_k5_sines", nonuniform_times(25, 0.2, 1.0), 3, 5, smooth_channels),
        case("nonuniform30_k3", nonuniform_times(30, 0.1, 0.6), 3, 3),
        case("nonuniform50_k7", nonuniform_times(50, 0.1, 0.4), 4, 7),
        case("uniform71_k7_sines", np.linspace(0.0, 30.0, 71), 2, 7, smooth_channels),
        case("two_nodes_k5", np.array([0.5, 1.75]), 3, 5, n_random=12, note="a single quintic Bezier segment"),
        case("two_nodes_k3", np.array([-1.0, 0.0]), 2, 3, n_random=12),
        case("large1200_k5", nonuniform_times(1200, 0.01, 0.05), 2, 5, every=40, n_random=30),
        case("large1100_k3", nonuniform_times(1100, 0.01, 0.05), 1, 3, every=40, n_random=30),
        case("large1050_k7", nonuniform_times(1050, 0.01, 0.05), 1, 7, every=40, n_random=30),
    ]
    doc = {
        "header": header("bspline_scipy.py", ["numpy", "scipy", "mpmath"]),
        "layout": (
            "*_bits: IEEE-754 bit patterns (u64) of the inputs, knots and evaluation times, exact; "
            "y: nodes x dim; start/end: orders 1..(k-1)/2, each dim values; coefficients: "
            "(n + k) x dim; derivatives[d][i][c]: d-th derivative at eval_times[i], channel c, d = 0..k, "
            "as SciPy evaluates it; exact_derivatives: the same in 40-digit arithmetic (mpmath); "
            "evaluation_scale[d][c]: max over eval_times of sum_j |c_j| |B_j^(d)|"
        ),
        "cases": cases,
    }
    write("bspline_scipy.json", doc)


if __name__ == "__main__":
    main()
