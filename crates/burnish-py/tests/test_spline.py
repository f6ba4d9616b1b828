"""burnish.make_interp_spline against SciPy's make_interp_spline: the reference data of the Rust tests
(bspline_scipy.json, bspline_scipy_bc.json), shapes and semantics of the result, errors; and, where
SciPy is installed, live comparisons on random input."""
import numpy as np
import pytest

import burnish
from conftest import load

BC = load("bspline_scipy_bc.json")
OLD = load("bspline_scipy.json")
EPS = np.finfo(float).eps


def bc_type(v):
    """The JSON form of bc_type back to SciPy's (lists of [order, values] pairs)."""
    if v is None or isinstance(v, str):
        return v
    return tuple(None if s is None or isinstance(s, str) and False else s for s in v)


def large_inputs(n, dim):
    i = np.arange(n)
    t = i / 1024.0 + ((37 * i) % 11) / 16384.0
    c = np.arange(dim)
    y = ((i[:, None] * (2 * c + 3) * 7919 + 104729 * c) % 2048) / 1024.0 - 1.0
    return t, y


def tolerance(case):
    # As the Rust test: 1e-14 on a well-conditioned system, 4 eps cond(A) otherwise (at most 1e-9).
    return float(np.clip(4 * EPS * case.get("condition_number", 1.0), 1e-14, 1e-9))


@pytest.mark.parametrize("case", BC["cases"], ids=[c["name"] for c in BC["cases"]])
def test_matches_scipy_reference(case):
    k, dim = case["k"], case["dim"]
    if "large" in case:
        t, y = large_inputs(case["large"]["n"], case["large"]["dim"])
    else:
        t, y = np.array(case["t"]), np.array(case["y"])
    bc = case["bc_type"]
    if isinstance(bc, list):
        bc = tuple(bc)
    spl = burnish.make_interp_spline(t, y, k=k, bc_type=bc)
    assert spl.k == k
    if "knot_index" in case:
        assert np.array_equal(spl.t[case["knot_index"]], case["knots_sampled"])
        c = spl.c.reshape(len(spl.c), -1)[case["coefficient_index"]]
    else:
        assert np.array_equal(spl.t, case["knots"])
        c = spl.c.reshape(len(spl.c), -1)
    # The shape of c follows y's: (nt,) for 1-D y, (nt, dim) otherwise.
    n_coef = case["n_coefficients"]
    assert spl.c.shape == ((n_coef,) if case["y_ndim"] == 1 else (n_coef, dim))
    want = np.array(case["coefficients"])
    tol = tolerance(case)
    scale = np.maximum(np.abs(want).max(axis=0), 1e-300)
    assert (np.abs(c - want) / scale).max() <= tol
    x = np.array(case["eval_times"])
    for nu in range(k + 2):
        got = spl(x, nu=nu).reshape(len(x), -1)
        ref = np.array(case["derivatives"][nu])
        sc = np.maximum(np.array(case["evaluation_scale"][nu]), 1e-300)
        if nu > k:
            assert np.all(got == 0.0)
        else:
            assert (np.abs(got - ref) / sc).max() <= 10 * tol, nu


@pytest.mark.parametrize("case", OLD["cases"], ids=[c["name"] for c in OLD["cases"]])
def test_matches_the_clamped_reference_of_the_rust_tests(case):
    bits = lambda key: np.array(case[key], dtype=np.uint64).view(np.float64)  # noqa: E731
    k, dim = case["degree"], case["dim"]
    t, y = bits("t_bits"), bits("y_bits").reshape(-1, dim)
    r = (k - 1) // 2
    start, end = bits("start_bits").reshape(r, dim), bits("end_bits").reshape(r, dim)
    bc = ([(d + 1, start[d]) for d in range(r)], [(d + 1, end[d]) for d in range(r)])
    spl = burnish.make_interp_spline(t, y, k=k, bc_type=bc)
    assert np.array_equal(spl.t, bits("knots_bits"))
    want = np.array(case["coefficients"])
    assert (np.abs(spl.c - want) / np.abs(want).max(axis=0)).max() < 1e-13
    x = bits("eval_times_bits")
    assert np.abs(spl(x) - np.array(case["derivatives"][0])).max() <= 1e-13 * np.abs(want).max()


@pytest.mark.parametrize("case", BC["errors"], ids=[c["name"] for c in BC["errors"]])
def test_what_scipy_rejects_raises_burnish_error(case):
    bc = case["bc_type"]
    if isinstance(bc, list):
        bc = tuple(bc)
    with pytest.raises(burnish.BurnishError) as e:
        burnish.make_interp_spline(np.array(case["t"]), np.array(case["y"]), k=case["k"], bc_type=bc)
    # SciPy raises ValueError (or its subclass LinAlgError) for every one of them.
    assert isinstance(e.value, ValueError)


def smooth(n=30, dim=None):
    x = np.cumsum(0.1 + np.linspace(0, 1, n) ** 2) - 2.0
    y = np.sin(x) if dim is None else np.stack([np.sin((j + 1) * x) for j in range(dim)], axis=1)
    return x, y


def test_shapes_as_scipy():
    x, y = smooth(20, 2)
    spl = burnish.make_interp_spline(x, y, k=5)
    assert spl.c.shape == (20, 2) and spl.t.shape == (26,)
    assert spl(0.5).shape == (2,)
    assert spl([0.1, 0.2]).shape == (2, 2)
    assert spl([[0.1, 0.2, 0.3]]).shape == (1, 3, 2)
    s1 = burnish.make_interp_spline(x, y[:, 0], k=3)
    out = s1(0.5)
    assert isinstance(out, np.ndarray) and out.shape == () and out.dtype == np.float64
    assert s1(np.array([[1.0, 2.0], [3.0, 4.0]])).shape == (2, 2)
    # Trailing dimensions of y, and another interpolation axis.
    y3 = np.stack([y, 2 * y, 3 * y], axis=2)
    s3 = burnish.make_interp_spline(x, y3, k=3)
    assert s3.c.shape == (20, 2, 3) and s3(x[:4]).shape == (4, 2, 3)
    assert np.allclose(s3(x)[:, 1, 2], 3 * y[:, 1], atol=1e-12)
    sa = burnish.make_interp_spline(x, y.T, k=3, axis=1)
    sb = burnish.make_interp_spline(x, y, k=3)
    assert np.array_equal(sa.c, sb.c)
    assert np.array_equal(burnish.make_interp_spline(x, y.T, k=3, axis=-1).c, sb.c)
    # Lists and integers convert.
    si = burnish.make_interp_spline(list(range(8)), [v * v for v in range(8)])
    assert np.allclose(si(np.arange(8.0)), np.arange(8.0) ** 2, atol=1e-12)
    assert spl.axis == 0 and spl.extrapolate is True
    assert "BSpline" in repr(spl)


def test_evaluation_semantics():
    x, y = smooth(25)
    spl = burnish.make_interp_spline(x, y, k=5)
    assert np.abs(spl(x) - y).max() < 1e-12
    # Extrapolation continues the end pieces (SciPy's default); extrapolate=False gives NaN.
    far = np.array([x[0] - 1.0, x[-1] + 1.0])
    inside = spl(far)
    assert np.all(np.isfinite(inside))
    assert np.all(np.isnan(spl(far, extrapolate=False)))
    spl.extrapolate = False
    assert np.all(np.isnan(spl(far))) and np.isfinite(spl(x[3]))
    assert np.array_equal(spl(far, extrapolate=True), inside)
    spl.extrapolate = True
    # Above the degree: zero; NaN stays NaN.
    assert np.all(spl(x, nu=6) == 0.0)
    assert np.isnan(spl(np.nan)) and np.isnan(spl(np.nan, nu=5)) and np.isnan(spl(np.nan, nu=6))
    with pytest.raises(burnish.BurnishError, match="nu"):
        spl(0.5, nu=-1)
    # The arrays are the spline's storage: read-only (np.array(spl.c) is a free copy).
    assert not spl.t.flags.writeable and not spl.c.flags.writeable
    with pytest.raises(ValueError):
        spl.c[0] = 1.0
    # A large call is split over the cores: same numbers, sorted or not.
    xs = np.linspace(x[0] - 0.1, x[-1] + 0.1, 100001)
    perm = np.random.default_rng(1).permutation(len(xs))
    assert np.array_equal(spl(xs)[perm], spl(xs[perm]))
    assert np.array_equal(spl(xs[:10]), np.array([spl(v) for v in xs[:10]]))


def test_derivatives_match_finite_differences():
    x, y = smooth(30, 3)
    for k in (3, 5, 7):
        spl = burnish.make_interp_spline(x, y, k=k)
        xm = 0.5 * (x[10] + x[11])
        h = 1e-5
        for nu in range(k):
            fd = (spl(xm + h, nu=nu) - spl(xm - h, nu=nu)) / (2 * h)
            assert np.allclose(fd, spl(xm, nu=nu + 1), rtol=1e-5, atol=1e-5 * (1 + np.abs(spl(xm, nu=nu)).max()))


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(k=4), r"^k: must be 3, 5 or 7"),
        (dict(k=-1), "k"),
        (dict(k=3, t=np.arange(10.0)), "custom knot"),
        (dict(bc_type="periodic"), "periodic"),
        (dict(bc_type="foo"), "unknown boundary condition"),
        (dict(bc_type=([(1, [1.0, 2.0])], [(1, 0.0)])), r"bc_type\[0\]\[0\]: the value must have"),
        (dict(bc_type=([(1, 0.0)], [(1, 0.0)], [])), "pair"),
        (dict(bc_type=([1.0], [(1, 0.0)])), r"bc_type\[0\]"),
        (dict(bc_type=([(1.5, 0.0)], [(1, 0.0)])), "order must be an integer"),
        (dict(bc_type=([(-1, 0.0)], [(1, 0.0)])), "order must be 1 or more"),
        (dict(k=5, bc_type="clamped"), "needs 4 of them"),
        (dict(axis=2), "axis"),
    ],
)
def test_bad_arguments(kwargs, match):
    x, y = smooth(10)
    with pytest.raises(burnish.BurnishError, match=match):
        burnish.make_interp_spline(x, y, **kwargs)


def test_bad_data():
    x, y = smooth(10)
    with pytest.raises(burnish.BurnishError, match="strictly increasing"):
        burnish.make_interp_spline(x[::-1], y)
    with pytest.raises(burnish.BurnishError, match="incompatible"):
        burnish.make_interp_spline(x, y[:-1])
    with pytest.raises(burnish.BurnishError, match="1-D"):
        burnish.make_interp_spline(x[:, None], y)
    bad = y.copy()
    bad[4] = np.nan
    with pytest.raises(burnish.BurnishError, match="node 4"):
        burnish.make_interp_spline(x, bad)
    with pytest.raises(burnish.BurnishError, match="at least 6 nodes"):
        burnish.make_interp_spline(x[:5], y[:5], k=5)


def test_errors_use_the_argument_names_of_this_function():
    # The library calls the nodes t and the degree "degree"; here they are x and k (t is the knots).
    x, y = smooth(10)
    with pytest.raises(burnish.BurnishError, match=r"^x: .*strictly increasing.* x\[1\]"):
        burnish.make_interp_spline(x[::-1], y)
    with pytest.raises(burnish.BurnishError, match=r"^k: must be 3, 5 or 7"):
        burnish.make_interp_spline(x, y, k=1)
    bad = x.copy()
    bad[1] = np.nan
    with pytest.raises(burnish.BurnishError, match=r"^x: "):
        burnish.make_interp_spline(bad, y)


# ---------------------------------------------------------------------------------------------------
# Live comparisons with SciPy, where it is installed (CI installs only numpy and pytest).


def scipy_interp():
    si = pytest.importorskip("scipy.interpolate", reason="SciPy is not installed: live comparisons skipped")
    return si.make_interp_spline


@pytest.mark.parametrize("seed", range(20))
def test_random_fits_match_live_scipy(seed):
    make = scipy_interp()
    rng = np.random.default_rng(seed)
    k = [3, 5, 7][seed % 3]
    n = int(rng.integers(k + 1, 60))
    x = np.cumsum(0.2 + rng.random(n))
    y = rng.normal(size=(n, 2)).cumsum(axis=0)
    r = (k - 1) // 2
    choices = [None, ([(d + 1, rng.normal(size=2)) for d in range(r)], [(d + 1, rng.normal(size=2)) for d in range(r)])]
    if k == 3:
        choices += ["clamped", "natural", ("natural", [(1, rng.normal(size=2))])]
    for bc in choices:
        ours = burnish.make_interp_spline(x, y, k=k, bc_type=bc)
        theirs = make(x, y, k=k, bc_type=bc)
        assert np.array_equal(ours.t, theirs.t)
        assert ours.c.shape == theirs.c.shape
        assert np.abs(ours.c - theirs.c).max() <= 1e-11 * np.abs(theirs.c).max()
        xs = np.linspace(x[0] - 1, x[-1] + 1, 200)
        for nu in range(k + 2):
            scale = np.abs(theirs(xs, nu=nu)).max() + 1.0
            assert np.abs(ours(xs, nu=nu) - theirs(xs, nu=nu)).max() <= 1e-9 * scale
