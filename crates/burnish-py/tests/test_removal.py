"""Material removal from Python (issue 13): the analytic Gaussian single pass, SciPy's quadrature
of the same pass (removal_scipy.json), point surfaces, feed scheduling on an error map, the CLI's
answer to the same request, and bad requests."""
import json
import os
import subprocess

import numpy as np
import pytest

import burnish
from conftest import load

GAUSSIAN = {"footprint": "gaussian", "sigma_mm": 2.0, "peak_rate_um_s": 1.0}
PLANE = {"type": "plane", "x_mm": [0, 40], "y_mm": [-12, 12], "resolution_mm": 0.2}


def line(x_a, x_b, y0, feed, step):
    """A straight pass along x at y0 [mm] and a constant feed [mm/s], sampled every step [mm]."""
    n = int(np.ceil((x_b - x_a) / step)) + 1
    x = x_a + step * np.arange(n)
    return {"t_s": (x - x_a) / feed, "xyz_mm": np.stack([x, np.full(n, y0), np.zeros(n)], axis=1)}


@pytest.mark.parametrize("step", [1.0, 0.037])
def test_a_gaussian_single_pass_gives_the_analytic_depth(step):
    sigma, a, f = 2.0, 1.0, 10.0  # mm, um/s, mm/s
    out = burnish.removal(GAUSSIAN, PLANE, line(-20, 60, 0, f, step))
    x, y, depth = out["x_mm"], out["y_mm"], out["depth_um"]
    assert x.shape == (201,) and y.shape == (121,) and depth.shape == (121, 201)
    assert np.allclose(x, np.linspace(0, 40, 201), rtol=0, atol=1e-9)
    # h(y) = A sqrt(2 pi) sigma / f exp(-y^2 / 2 sigma^2) across the pass, away from its ends.
    peak = a * np.sqrt(2 * np.pi) * sigma / f
    exact = peak * np.exp(-y**2 / (2 * sigma**2))
    middle = (x > 10) & (x < 30)
    worst = np.abs(depth[:, middle] - exact[:, None]).max() / peak
    # The issue asks for 1 % of the peak; the 4-sigma cut-off leaves well under 1e-3.
    assert worst < 1e-3, worst
    m = out["metrics"]
    assert m["mean_um"] > 0 and 0 < m["coverage"] <= 1
    assert set(out) == {"x_mm", "y_mm", "depth_um", "metrics"}


def test_a_gaussian_pass_matches_scipy_quadrature():
    g = load("removal_scipy.json")["gaussian_pass"]
    h = g["spacing"] * 1e3  # mm
    ys = np.array(g["y"]) * 1e3
    tool = {"footprint": "gaussian", "sigma_mm": g["sigma"] * 1e3,
            "peak_rate_um_s": g["peak_rate"] * 1e6, "cutoff_sigma": g["cutoff_sigma"]}
    reach = g["cutoff_sigma"] * g["sigma"] * 1e3
    surface = {"type": "plane", "x_mm": [0, 40 * h], "y_mm": [ys[0], ys[-1]], "resolution_mm": h}
    out = burnish.removal(tool, surface, line(-2 * reach, 40 * h + 2 * reach, 0, g["feed"] * 1e3, 7.3 * h))
    assert out["y_mm"].shape == ys.shape
    want = np.array(g["depth"]) * 1e6
    got = out["depth_um"][:, 20]
    assert np.abs(got - want).max() / want.max() < 2e-5


def test_a_point_surface_gives_the_same_depth_as_the_plane():
    plane = burnish.removal(GAUSSIAN, PLANE, line(-20, 60, 0, 10.0, 1.0))
    xx, yy = np.meshgrid(plane["x_mm"], plane["y_mm"])
    pts = np.stack([xx.ravel(), yy.ravel(), np.zeros(xx.size)], axis=1)
    normals = np.tile([0.0, 0.0, 1.0], (len(pts), 1))
    surface = {"type": "points", "xyz_mm": pts, "normals": normals,
               "areas_mm2": np.full(len(pts), 0.04), "resolution_mm": 0.2}
    points = burnish.removal(GAUSSIAN, surface, line(-20, 60, 0, 10.0, 1.0))
    assert points["depth_um"].shape == (len(pts),) and "x_mm" not in points
    peak = plane["depth_um"].max()
    assert np.abs(points["depth_um"] - plane["depth_um"].ravel()).max() < 1e-3 * peak


def legendre_target(nx, ny):
    u = np.linspace(-1, 1, nx)[None, :]
    v = np.linspace(-1, 1, ny)[:, None]
    return 4.0 * 0.5 * (3 * u * u - 1) + 3.0 * v + 0 * u


def test_feed_scheduling_flattens_an_error_map():
    surface = {"type": "plane", "x_mm": [0, 30], "y_mm": [0, 20], "resolution_mm": 0.4}
    target = legendre_target(76, 51)
    optimize = {"target_um": target, "feed_mm_s": [5.0, 50.0],
                "raster": {"direction_deg": 0.0, "line_spacing_mm": 2.0, "point_spacing_mm": 1.0}}
    tool = dict(GAUSSIAN, peak_rate_um_s=20.0)
    out = burnish.removal(tool, surface, optimize=optimize)
    assert out["depth_um"].shape == (51, 76) and out["residual_um"].shape == (51, 76)
    path = out["path"]
    k = len(path["t_s"])
    assert path["xyz_mm"].shape == (k, 3) and path["feed_mm_s"].shape == (k,)
    assert np.all((path["feed_mm_s"] >= 5 - 1e-9) & (path["feed_mm_s"] <= 50 + 1e-9))
    assert np.all(np.diff(path["t_s"]) > 0)
    r = out["residual"]
    assert r["ratio_to_target"] <= 0.35, r
    assert r["duration_s"] == path["t_s"][-1]
    assert set(out["metrics_before"]) == set(out["metrics"])
    # The achieved depth is the removal of the scheduled path, run again as a trajectory: equal to
    # the sub-stepping's quadrature error (the millimetres of the answer round the positions, which
    # can change a segment's sub-step count).
    again = burnish.removal(tool, surface, {"t_s": path["t_s"], "xyz_mm": path["xyz_mm"]})
    assert np.abs(again["depth_um"] - out["depth_um"]).max() < 1e-4 * out["depth_um"].max()
    # residual = target + offset - depth at every grid point.
    res = target + r["offset_um"] - out["depth_um"]
    assert np.abs(res - out["residual_um"]).max() < 1e-12 * np.abs(target).max()


@pytest.mark.skipif(not os.environ.get("BURNISH_EXE"), reason="set BURNISH_EXE to compare with the CLI")
def test_the_answer_is_the_clis(tmp_path):
    traj = line(-20, 60, 1.5, 10.0, 0.5)
    traj["tool_axis"] = np.tile([0.1, 0.0, -1.0], (len(traj["t_s"]), 1))
    surface = dict(PLANE, resolution_mm=0.4)
    request = {"tool": GAUSSIAN, "surface": surface,
               "trajectory": {k: v.tolist() for k, v in traj.items()},
               "passes": {"direction_deg": 0.0, "spacing_mm": 4.0}, "contact_gap_mm": 0.1}
    cli = subprocess.run([os.environ["BURNISH_EXE"], "removal"], input=json.dumps(request),
                         capture_output=True, text=True, check=True)
    want = json.loads(cli.stdout)
    got = burnish.removal(GAUSSIAN, surface, traj, passes=request["passes"], contact_gap_mm=0.1)
    assert set(got) == set(want)
    for key in ("x_mm", "y_mm", "depth_um"):
        assert np.array_equal(got[key], np.array(want[key])), key
    assert got["metrics"] == want["metrics"]


def test_lists_numpy_views_and_dtypes_are_accepted():
    traj = line(-20, 60, 0, 10.0, 1.0)
    a = burnish.removal(GAUSSIAN, PLANE, traj)
    as_lists = {k: v.tolist() for k, v in traj.items()}
    b = burnish.removal(GAUSSIAN, PLANE, as_lists)
    fortran = burnish.removal(GAUSSIAN, PLANE, {"t_s": traj["t_s"], "xyz_mm": np.asfortranarray(traj["xyz_mm"])})
    assert np.array_equal(a["depth_um"], b["depth_um"]) and np.array_equal(a["depth_um"], fortran["depth_um"])
    surface = dict(PLANE, x_mm=np.array([0, 40]), resolution_mm=np.float64(0.2))
    assert np.array_equal(burnish.removal(GAUSSIAN, surface, traj)["depth_um"], a["depth_um"])


def test_bad_requests_name_the_key():
    traj = line(-20, 60, 0, 10.0, 1.0)

    def raises(pattern, *args, **kwargs):
        with pytest.raises(burnish.BurnishError, match=pattern):
            burnish.removal(*args, **kwargs)

    raises(r"^tool\.peak_rate_um_s", {"footprint": "gaussian", "sigma_mm": 2.0}, PLANE, traj)
    raises(r"^tool\.sigma: unknown field `sigma`", {"footprint": "gaussian", "sigma": 2.0}, PLANE, traj)
    raises(r"^surface\.x_mm: expected 2 numbers, got 3", GAUSSIAN, dict(PLANE, x_mm=[0, 1, 2]), traj)
    raises(r"^trajectory\.speed: unknown field", GAUSSIAN, PLANE, dict(traj, speed=3))
    raises(r"^trajectory\.xyz_mm: expected shape \(N, 3\), got \(81, 2\)", GAUSSIAN, PLANE,
           dict(traj, xyz_mm=traj["xyz_mm"][:, :2]))
    bad = traj["xyz_mm"].copy()
    bad[7, 1] = np.nan
    raises(r"^trajectory\.xyz_mm\[7\]: entry 1 is not finite", GAUSSIAN, PLANE, dict(traj, xyz_mm=bad))
    t = traj["t_s"].copy()
    t[2] = t[1] - 0.5
    raises(r"^trajectory\.t_s\[2\]", GAUSSIAN, PLANE, dict(traj, t_s=t))
    raises(r"^trajectory\.t_s: must be an array of numbers", GAUSSIAN, PLANE, dict(traj, t_s="fast"))
    raises(r"^trajectory: give either", GAUSSIAN, PLANE)
    raises(r"^contact_gap_mm: must be finite", GAUSSIAN, PLANE, traj, contact_gap_mm=float("nan"))
    raises(r"^surface: must be a dict", GAUSSIAN, [1, 2], traj)
    raises(r"^optimize\.target_um: expected shape \(ny, nx\)", GAUSSIAN, PLANE,
           optimize={"target_um": np.zeros(5), "feed_mm_s": [1, 2],
                     "raster": {"direction_deg": 0, "line_spacing_mm": 2, "point_spacing_mm": 1}})
    raises(r"^optimize\.target_um", GAUSSIAN, PLANE,
           optimize={"target_um": np.zeros((3, 4)), "feed_mm_s": [1, 2],
                     "raster": {"direction_deg": 0, "line_spacing_mm": 2, "point_spacing_mm": 1}})
    raises(r"^tool\.footprint", {"footprint": object()}, PLANE, traj)


def test_deeply_nested_or_self_containing_requests_are_errors():
    # The conversion to JSON recursed once per level: 20 000 levels killed the interpreter (SIGSEGV).
    deep = 1.0
    for _ in range(20000):
        deep = [deep]
    with pytest.raises(burnish.BurnishError, match=r"^tool\.sigma_mm[\[\]0]+\.\.\.: nests lists or dicts more than 64 levels deep$"):
        burnish.removal({"footprint": "gaussian", "sigma_mm": deep, "peak_rate_um_s": 1.0}, PLANE, line(0, 10, 0, 10.0, 1.0))
    loop = []
    loop.append(loop)
    with pytest.raises(burnish.BurnishError, match="more than 64 levels"):
        burnish.removal({"footprint": "gaussian", "sigma_mm": loop}, PLANE, line(0, 10, 0, 10.0, 1.0))


def test_tool_errors_show_the_value_in_the_key_unit():
    # The check runs on SI values; the message used to show sigma_mm = -1 as "got -0.001".
    for key, value in (("sigma_mm", -1.0), ("peak_rate_um_s", -2.0)):
        tool = dict(GAUSSIAN, **{key: value})
        with pytest.raises(burnish.BurnishError, match=rf"{key}: must be positive and finite, got {value:g}$"):
            burnish.removal(tool, PLANE, line(0, 10, 0, 10.0, 1.0))
    with pytest.raises(burnish.BurnishError, match=r'^surface\.type: must be "plane" or "points", got "sphere"$'):
        burnish.removal(GAUSSIAN, dict(PLANE, type="sphere"), line(0, 10, 0, 10.0, 1.0))


def test_a_removal_that_would_overflow_is_refused_by_its_key():
    # Finite keys, infinite depths: the map held inf while its metrics said 0. The coefficient is
    # now refused where it is given; the largest values every key allows still give finite depths.
    tool = {"footprint": "hertz", "contact_radius_mm": 3.0, "peak_pressure_kpa": 50.0,
            "preston_m2_n": 1e300, "relative_speed_mm_s": 100.0}
    with pytest.raises(burnish.BurnishError, match=r"^tool\.preston_m2_n: 1e300 m²/N is beyond 0\.001 m²/N"):
        burnish.removal(tool, PLANE, line(0, 40, 0, 10.0, 1.0))
    top = dict(tool, preston_m2_n=1e-3, peak_pressure_kpa=1e8, relative_speed_mm_s=1e6)
    depth = np.asarray(burnish.removal(top, PLANE, line(0, 40, 0, 10.0, 1.0))["depth_um"])
    assert np.isfinite(depth).all() and depth.max() > 0
