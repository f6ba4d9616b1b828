"""Time-optimal timing from Python (issue 12 item 5): burnish.topp against the CLI's answer to the
same request (`burnish topp`), every sample within the limits, q(t) on SciPy's CubicSpline, the
samples and scalars, and bad requests raising BurnishError with the argument named."""
import json
import os
import subprocess

import numpy as np
import pytest

import burnish

QD_MAX = np.array([1.0, 0.8, 1.0, 1.2, 1.0, 1.5])        # rad/s
QDD_MAX = np.array([5.0, 4.0, 5.0, 6.0, 5.0, 8.0])       # rad/s^2
QDDD_MAX = np.array([50.0, 40.0, 50.0, 60.0, 50.0, 80.0])  # rad/s^3
BC_TYPES = ["not-a-knot", "clamped", "natural"]


def waypoints(n=9, s0=0.0):
    """n nodes of a smooth 6-joint motion at s = s0 + 0.5 i; q [rad]."""
    i = np.arange(n, dtype=float)
    s = s0 + 0.5 * i
    q = 0.4 * np.sin(0.7 * i[:, None] + np.arange(6)[None, :])
    return s, q


def solve(bc="not-a-knot", jerk=False, **kw):
    s, q = waypoints()
    kw.setdefault("gridpoints", 400)
    kw.setdefault("sample_dt_s", 0.002)
    return s, q, burnish.topp(s, q, QD_MAX, QDD_MAX, QDDD_MAX if jerk else None, bc_type=bc, **kw)


ARRAYS = {"t": 1, "s": 1, "sd": 1, "q": 2, "qd": 2, "qdd": 2, "qddd": 2}


@pytest.mark.skipif(not os.environ.get("BURNISH_EXE"), reason="set BURNISH_EXE to compare with the CLI")
@pytest.mark.parametrize("bc", BC_TYPES)
@pytest.mark.parametrize("jerk", [False, True], ids=["second-order", "jerk"])
def test_the_answer_is_the_clis(bc, jerk):
    s, q = waypoints(s0=1.25)
    limits = {"qd_max": QD_MAX.tolist(), "qdd_max": QDD_MAX.tolist()}
    kw = {"bc_type": bc, "sd_start": 0.05, "sd_end": 0.1, "sample_dt_s": 0.004}
    if jerk:
        limits["qddd_max"] = QDDD_MAX.tolist()
        kw["gridpoints"] = 300  # the default jerk grid takes a few seconds in a debug-free CI run
    request = dict(kw, s=s.tolist(), q=q.tolist(), limits=limits)
    cli = subprocess.run([os.environ["BURNISH_EXE"], "topp"], input=json.dumps(request),
                         capture_output=True, text=True, check=True)
    want = json.loads(cli.stdout)
    got = burnish.topp(s, q, QD_MAX, QDD_MAX, QDDD_MAX if jerk else None, **kw)
    assert set(got) == set(want)
    assert ("jerk_penalty" in got) == jerk
    for key, ndim in ARRAYS.items():
        assert isinstance(got[key], np.ndarray) and got[key].dtype == np.float64, key
        assert got[key].ndim == ndim, key
        assert np.array_equal(got[key], np.array(want[key])), key
    for key in set(want) - set(ARRAYS):
        assert got[key] == want[key], key
    assert isinstance(got["duration_s"], float) and isinstance(got["gridpoints"], int)
    assert isinstance(got["slowdowns"], list) and all(isinstance(z, dict) for z in got["slowdowns"])
    assert got["slowdowns"], "the request should slow down somewhere"


def test_the_cli_error_is_the_same():
    exe = os.environ.get("BURNISH_EXE")
    if not exe:
        pytest.skip("set BURNISH_EXE to compare with the CLI")
    s, q = waypoints()
    request = {"s": s.tolist(), "q": q.tolist(), "sd_start": 50.0,
               "limits": {"qd_max": QD_MAX.tolist(), "qdd_max": QDD_MAX.tolist()}}
    cli = subprocess.run([exe, "topp"], input=json.dumps(request), capture_output=True, text=True)
    assert cli.returncode != 0
    with pytest.raises(burnish.BurnishError) as e:
        burnish.topp(s, q, QD_MAX, QDD_MAX, sd_start=50.0)
    assert json.loads(cli.stdout)["error"] == str(e.value)


def worst_ratios(out, jerk):
    """The largest |value| / limit of each limited quantity over the samples."""
    checks = [("qd", QD_MAX), ("qdd", QDD_MAX)] + ([("qddd", QDDD_MAX)] if jerk else [])
    return {key: (np.abs(out[key]) / limit).max() for key, limit in checks}


@pytest.mark.parametrize("bc", BC_TYPES)
@pytest.mark.parametrize("jerk", [False, True], ids=["second-order", "jerk"])
def test_every_sample_is_within_the_limits(bc, jerk):
    # At the default period, 1 ms: the certificate's period.
    _, _, out = solve(bc, jerk, sample_dt_s=0.001)
    worst = worst_ratios(out, jerk)
    assert all(r <= 1 + 1e-9 for r in worst.values()), worst
    # Time-optimal: some limit binds (the check above is not vacuous).
    assert max(worst.values()) > 0.99, worst
    extremes = out["certificate"]["extremes"]
    assert {e["limit"] for e in extremes} == {"velocity", "acceleration"} | ({"jerk"} if jerk else set())
    assert all(e["ratio"] <= 1 + 1e-9 for e in extremes)


@pytest.mark.parametrize("bc", BC_TYPES)
def test_second_order_limits_hold_between_the_certificates_samples(bc):
    _, _, out = solve(bc, sample_dt_s=0.0001)
    worst = worst_ratios(out, False)
    assert all(r <= 1 + 1e-9 for r in worst.values()), worst


@pytest.mark.parametrize("bc", BC_TYPES)
def test_jerk_limits_hold_between_the_certificates_samples(bc):
    _, _, out = solve(bc, True, sample_dt_s=0.0005)
    worst = worst_ratios(out, True)
    assert all(r <= 1 + 1e-9 for r in worst.values()), worst


@pytest.mark.parametrize("bc", BC_TYPES)
def test_q_is_on_scipys_cubic_spline(bc):
    interpolate = pytest.importorskip("scipy.interpolate", reason="SciPy is not installed: live comparison skipped")
    s_nodes, q_nodes = waypoints(s0=-2.0)
    out = burnish.topp(s_nodes, q_nodes, QD_MAX, QDD_MAX, bc_type=bc, gridpoints=300, sample_dt_s=0.003)
    spline = interpolate.CubicSpline(s_nodes, q_nodes, bc_type=bc)
    s = out["s"]
    assert s[0] == s_nodes[0] and abs(s[-1] - s_nodes[-1]) < 1e-12
    assert np.all(np.diff(s) >= 0)
    assert np.abs(out["q"] - spline(s)).max() <= 1e-9
    # The chain rule on the same spline: qd = q'(s) sd.
    assert np.abs(out["qd"] - spline(s, 1) * out["sd"][:, None]).max() <= 1e-9


def test_the_samples_end_at_the_duration():
    _, _, out = solve(sample_dt_s=0.007)
    t, m = out["t"], len(out["t"])
    assert t[0] == 0.0 and t[-1] == out["duration_s"]
    assert np.all(np.diff(t) > 0) and np.all(np.diff(t)[:-1] == pytest.approx(0.007, rel=1e-9))
    assert np.diff(t)[-1] <= 0.007 * (1 + 1e-9)
    assert all(out[k].shape == (m,) for k in ("t", "s", "sd"))
    assert all(out[k].shape == (m, 6) for k in ("q", "qd", "qdd", "qddd"))
    assert out["sd"][0] == 0.0 and abs(out["sd"][-1]) < 1e-9
    assert out["gridpoints"] == 400
    assert "jerk_penalty" not in out and "second_order_duration_s" not in out


def test_the_jerk_penalty():
    _, _, free = solve()
    _, _, out = solve(jerk=True)
    t2 = out["second_order_duration_s"]
    assert isinstance(out["jerk_penalty"], float) and out["jerk_penalty"] >= 0.0
    assert out["jerk_penalty"] == pytest.approx(out["duration_s"] / t2 - 1.0, abs=1e-12)
    assert t2 == pytest.approx(free["duration_s"], rel=1e-9)
    assert out["duration_s"] > free["duration_s"]


def test_end_speeds_and_inputs_as_lists():
    s, q = waypoints()
    out = burnish.topp(s.tolist(), q.tolist(), QD_MAX.tolist(), QDD_MAX.tolist(),
                       gridpoints=200, sd_start=0.2, sd_end=0.3, sample_dt_s=0.01)
    assert out["sd"][0] == pytest.approx(0.2, rel=1e-12)
    assert out["sd"][-1] == pytest.approx(0.3, rel=1e-6)
    # A Fortran-ordered q and integer limits give the same answer.
    same = burnish.topp(s, np.asfortranarray(q), QD_MAX, QDD_MAX, gridpoints=200, sd_start=0.2,
                        sd_end=0.3, sample_dt_s=0.01)
    assert np.array_equal(same["q"], out["q"])
    ints = burnish.topp(s, q, [1, 1, 1, 1, 1, 1], [5, 5, 5, 5, 5, 5], gridpoints=200)
    assert ints["duration_s"] > 0


def bad(**change):
    s, q = waypoints()
    args = {"s": s, "q": q, "qd_max": QD_MAX, "qdd_max": QDD_MAX, "gridpoints": 100}
    args.update(change)
    return args


S, Q = waypoints()
UNSORTED = S.copy()
UNSORTED[[2, 3]] = UNSORTED[[3, 2]]
NEG = QDD_MAX.copy()
NEG[2] = -1.0
NAN_JERK = QDDD_MAX.copy()
NAN_JERK[1] = np.nan


@pytest.mark.parametrize("change,message", [
    ({"q": Q[:, :5]}, r"^q: expected shape \(N, 6\), got \(9, 5\)$"),
    ({"q": Q[0]}, r"^q: expected shape \(N, 6\), got \(6,\)$"),
    ({"s": S[:, None]}, r"^s: expected shape \(n,\), got \(9, 1\)$"),
    ({"s": S[:8]}, r"^q: has 9 rows, expected one per node of s \(8\)$"),
    ({"s": UNSORTED}, r"^s: must be strictly increasing: s\[3\] = 1 is not above s\[2\] = 1.5$"),
    ({"s": np.where(S == 1.0, np.nan, S)}, r"^s\[2\] is not finite \(NaN\)$"),
    ({"qd_max": QD_MAX[:5]}, r"^qd_max: expected shape \(6,\), got \(5,\)$"),
    ({"qd_max": np.zeros(6)}, r"^qd_max\[0\]: must be finite and positive, got 0$"),
    ({"qdd_max": NEG}, r"^qdd_max\[2\]: must be finite and positive, got -1$"),
    ({"qddd_max": NAN_JERK}, r"^qddd_max\[1\]: must be finite and positive, got NaN$"),
    # Finite but absurd: 1e154 underflowed the speed rows ("infeasible"), 1e-300 overflowed the samples.
    ({"qd_max": np.full(6, 1e154)}, r"^qd_max\[0\]: 1e154 is outside 1e-9 to 1e9 \(SI units\); a limit "),
    ({"qdd_max": np.full(6, 1e-300)}, r"^qdd_max\[0\]: 1e-300 is outside 1e-9 to 1e9 "),
    ({"qddd_max": QDDD_MAX[None]}, r"^qddd_max: expected shape \(6,\), got \(1, 6\)$"),
    ({"sd_start": 50.0}, r"^infeasible at path parameter s = 0: the start path speed sd_start = 50 "),
    ({"sd_end": 60.0}, r"^infeasible at path parameter s = 4: the end path speed sd_end = 60 "),
    ({"sd_start": -1.0}, r"^sd_start: must be finite and non-negative, got -1$"),
    ({"sd_start": 1e300}, r"^sd_start: 1e300 is beyond 1e9$"),
    ({"q": np.zeros((9, 6))}, r"^q: every row is the same configuration: the path does not move"),
    ({"bc_type": "periodic"}, r"^bc_type: must be \"not-a-knot\", \"clamped\" or \"natural\", got \"periodic\"$"),
    ({"gridpoints": 1}, r"^gridpoints: must lie in \[2, 100000\], got 1$"),
    ({"gridpoints": -3}, r"^gridpoints: must be 2 or more, got -3$"),
    ({"sample_dt_s": 0.0}, r"^sample_dt_s: must be finite and positive, got 0$"),
    ({"sample_dt_s": 1e-9}, r"^sample_dt_s: 0.000000001 s gives .* samples over .* s, more than 1e7$"),
])
def test_bad_requests_raise_burnish_error_naming_the_argument(change, message):
    with pytest.raises(burnish.BurnishError, match=message):
        burnish.topp(**bad(**change))


def test_burnish_error_is_a_value_error():
    with pytest.raises(ValueError):
        burnish.topp(**bad(qd_max=-QD_MAX))
