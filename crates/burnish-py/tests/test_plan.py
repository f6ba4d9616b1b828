"""burnish.plan and burnish.Plan: the experiment from Python, checked against the robot's own
kinematics and dynamics, the node identities, the CLI's files and the CLI's error messages."""
import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

import burnish

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"


@pytest.fixture(scope="module")
def paper():
    return burnish.plan()


def test_default_plan_is_the_papers_experiment(paper):
    s = paper.summary
    assert s["robot"] == "ABB IRB120"
    assert s["nodes"]["count"] == 71
    assert s["duration_s"] == pytest.approx(30.0, abs=1e-12)
    assert paper.methods == ["linear", "lspb", "quintic", "bspline", "cartesian"]
    assert paper.violating_methods == []
    assert s["config"]["path"]["radius_mm"] == 100.0
    assert s["energy"]["computed"] is True
    assert "Plan(ABB IRB120" in repr(paper)


def test_nodes_are_the_ik_and_jacobian_states(paper):
    robot = burnish.Robot.preset("irb120")
    n = paper.nodes
    assert n["t"].shape == (71,) and n["q"].shape == (71, 6)
    assert n["qd"].shape == (71, 6) and n["qdd"].shape == (71, 6)
    assert np.all(np.diff(n["t"]) > 0)
    poses = robot.fk(n["q"])
    # The helix's centre is the workpiece origin (200, 300, 400) mm, radius 100 mm.
    r = np.hypot(poses[:, 0, 3] - 0.2, poses[:, 1, 3] - 0.3)
    assert np.allclose(r, 0.1, atol=1e-12)
    # J qd is the TCP twist: 2 mm/s along z, tangential speed of the helix, no rotation.
    j = robot.jacobian(n["q"])
    twist = np.einsum("nij,nj->ni", j, n["qd"])
    assert np.allclose(twist[:, 2], 0.002, atol=1e-12)
    assert np.allclose(twist[:, 3:], 0.0, atol=1e-12)


def test_trajectories_carry_torques_and_power(paper):
    robot = burnish.Robot.preset("irb120")
    for name in paper.methods:
        tr = paper.trajectory(name)
        n = tr["t"].shape[0]
        assert n == paper.summary["methods"][name]["samples"]
        for key in ("q", "qd", "qdd", "qddd", "tau"):
            assert tr[key].shape == (n, 6), key
        assert tr["power"].shape == (n,)
        if name in ("linear", "lspb"):
            continue  # their qd (linear) or qdd (LSPB) jumps: no smooth derivative to compare
        # Time derivatives agree with finite differences of the samples.
        dt = np.diff(tr["t"])
        fd = np.diff(tr["q"], axis=0) / dt[:, None]
        mid = 0.5 * (tr["qd"][1:] + tr["qd"][:-1])
        assert np.max(np.abs(fd - mid)) < 1e-6
    # Link torques are rigid-body torques plus friction: for the exact reference at rest-free
    # motion the rigid part is the RNEA of the samples.
    tr = paper.trajectory("cartesian")
    tau_rb = robot.rnea(tr["q"][::500], tr["qd"][::500], tr["qdd"][::500])
    assert np.max(np.abs(tr["tau"][::500] - tau_rb)) < 3.0  # friction of the assumed drives, < 3 N m
    # Energy is the time integral of the power.
    e = np.trapezoid(tr["power"], tr["t"]) if hasattr(np, "trapezoid") else np.trapz(tr["power"], tr["t"])
    assert e == pytest.approx(paper.summary["methods"]["cartesian"]["energy_j"], rel=1e-12)


def test_write_gives_the_cli_files_and_summary(paper, tmp_path):
    files = paper.write(tmp_path / "out")
    assert "summary.json" in files and "report.html" in files and "export/bspline.mod" in files
    with open(tmp_path / "out" / "summary.json") as f:
        on_disk = json.load(f)
    assert on_disk == paper.summary
    # The same run from the CLI gives the same numbers (compute times aside).
    exe = os.environ.get("BURNISH_EXE")
    if exe:
        subprocess.run([exe, "plan", "--out", str(tmp_path / "cli"), "-q"], check=True)
        with open(tmp_path / "cli" / "summary.json") as f:
            cli = json.load(f)
        for doc in (cli, on_disk):
            doc.pop("compute_time_s")
        assert cli == on_disk


def test_a_dict_and_a_file_give_the_same_plan(tmp_path):
    cfg = {"path": {"radius_mm": 80.0}, "nodes": {"count": 41}, "report": {"html": False, "plots": False}}
    a = burnish.plan(cfg)
    (tmp_path / "c.toml").write_text(
        "[path]\nradius_mm = 80.0\n[nodes]\ncount = 41\n[report]\nhtml = false\nplots = false\n"
    )
    b = burnish.plan(tmp_path / "c.toml")
    c = burnish.plan(str(tmp_path / "c.toml"))
    for p in (a, b, c):
        assert p.summary["nodes"]["count"] == 41
    assert np.array_equal(a.nodes["q"], b.nodes["q"]) and np.array_equal(b.nodes["q"], c.nodes["q"])
    files = a.write(tmp_path / "o")
    assert "report.html" not in files
    # URScript only when asked for on an arm that is not UR-class; then one program per method.
    assert not any(f.endswith(".script") for f in files)
    cfg["export"] = {"urscript": True, "urscript_period_ms": 16.0}
    files = burnish.plan(cfg).write(tmp_path / "ur")
    scripts = sorted(f for f in files if f.endswith(".script"))
    assert len(scripts) == 5, files
    text = (tmp_path / "ur" / scripts[0]).read_text()
    assert text.startswith("def burnish_path_") and text.endswith("  stopj(2.0)\nend\n")
    assert ", 0, 0, 0.0160, 0.1000, 300)" in text


def test_errors_are_burnish_errors_with_the_cli_message(tmp_path):
    with pytest.raises(burnish.BurnishError, match=r"config dict: path.radius_mm: invalid type"):
        burnish.plan({"path": {"radius_mm": "a"}})
    with pytest.raises(burnish.BurnishError, match=r"config dict: nodes.cuont: unknown field `cuont`"):
        burnish.plan({"nodes": {"cuont": 3}})
    # A section given as a number is "a dict", not the Rust struct behind it.
    with pytest.raises(burnish.BurnishError, match=r"config dict: path: invalid type: integer `5`, expected a dict$"):
        burnish.plan({"path": 5})
    with pytest.raises(burnish.BurnishError, match=r"path.radius_mm: must be finite and positive, got -1"):
        burnish.plan({"path": {"radius_mm": -1.0}})
    with pytest.raises(burnish.BurnishError, match=r"expected 3 numbers, got 4"):
        burnish.plan({"workpiece": {"xyz_mm": [1, 2, 3, 4]}})
    with pytest.raises(burnish.BurnishError, match=r"reading config"):
        burnish.plan(tmp_path / "missing.toml")
    with pytest.raises(ValueError):
        burnish.plan({"nodes": {"count": 10**12}})
    with pytest.raises(burnish.BurnishError, match="config"):
        burnish.plan(3.5)
    p = burnish.plan({"report": {"html": False, "plots": False}, "nodes": {"count": 21}})
    with pytest.raises(burnish.BurnishError, match="unknown method"):
        p.trajectory("spline")
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("mine")
    with pytest.raises(burnish.BurnishError, match=r"pass force=True to replace it"):
        p.write(tmp_path / "mine")
    assert (tmp_path / "mine" / "notes.txt").exists()


def test_a_limit_violation_is_reported_and_exports_withheld(tmp_path):
    p = burnish.plan({"path": {"pitch_mm": 0.001, "turns": 1e4}, "export": {"rapid": False},
                      "report": {"html": False, "plots": False}})
    assert p.violating_methods
    files = p.write(tmp_path / "v")
    assert not any(f.startswith("export/") for f in files)
    files = p.write(tmp_path / "v", allow_violations=True)
    assert any(f.startswith("export/") for f in files)


def test_the_gil_is_released_while_planning():
    import threading
    import time

    ticks = []
    stop = threading.Event()

    def tick():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=tick)
    t.start()
    burnish.plan({"report": {"workspace_samples": 200000, "html": False, "plots": True}})
    stop.set()
    t.join()
    assert len(ticks) > 10


LINE_JOB = {
    "path": {"type": "line", "start_mm": [-20.0, 0.0, 0.0], "end_mm": [20.0, 0.0, 0.0]},
    "workpiece": {"xyz_mm": [400.0, 0.0, 300.0]},
    "tool_orientation": {"mode": "fixed", "rpy_deg": [180.0, 0.0, 0.0]},
    "timing": {"law": "feed", "speed_mm_s": 40.0},
    "nodes": {"count": 41},
    "energy": {"enabled": False},
    "report": {"html": False, "plots": False, "workspace_samples": 0},
    "process": {"footprint": "gaussian", "sigma_mm": 2.0, "peak_rate_um_s": 5.0, "resolution_mm": 0.4},
}


def test_a_feed_schedule_from_python_meets_its_target_and_reads_maps_beside_the_config(tmp_path):
    # A uniform 1 um: one Gaussian pass at feed f removes A sqrt(2 pi) sigma / f on its centre line,
    # so the schedule's feed must sit near 5 * 2.5066 * 2 / 1 = 25.1 mm/s.
    cfg = json.loads(json.dumps(LINE_JOB))
    cfg["process"].update({"target": "uniform", "depth_um": 1.0, "feed_mm_s": [2.0, 40.0]})
    p = burnish.plan(cfg)
    s = p.summary["schedule"]
    lo, hi = s["planned"]["feed_range_mm_s"]
    analytic = 5.0 * np.sqrt(2.0 * np.pi) * 2.0
    assert 2.0 - 1e-9 <= lo < analytic < 1.2 * hi and hi <= 40.0 + 1e-9
    assert s["scheduled_duration_s"] > 0.0 and s["unscheduled_duration_s"] > 0.0
    for name, m in p.summary["methods"].items():
        res = m["removal"]["residual"]
        assert abs(res["mean_depth_um"] - 1.0) < 0.2, (name, res)
    # The scheduled timing is the one the trajectories follow: the TCP never outruns the feed cap.
    assert p.summary["duration_s"] == pytest.approx(s["scheduled_duration_s"], rel=1e-9)

    # A measured map on its own grid, named relative to the config file that uses it.
    x = np.linspace(-30.0, 30.0, 13)
    y = np.linspace(-10.0, 10.0, 5)
    depth = 1.0 + 0.3 * np.tanh(x / 10.0)[None, :] + 0.0 * y[:, None]
    (tmp_path / "map.json").write_text(json.dumps(
        {"x_mm": x.tolist(), "y_mm": y.tolist(), "depth_um": depth.tolist()}))
    cfg = json.loads(json.dumps(LINE_JOB))
    cfg["process"].update({"target_file": "map.json", "feed_mm_s": [2.0, 40.0]})
    toml = []
    for section, keys in cfg.items():
        toml.append(f"[{section}]")
        toml += [f"{k} = {json.dumps(v)}" for k, v in keys.items()]
    (tmp_path / "job.toml").write_text("\n".join(toml) + "\n")
    q = burnish.plan(tmp_path / "job.toml")
    s = q.summary["schedule"]
    assert s["target"] == "map.json"
    # The map is judged up to a constant: the schedule cuts its RMS about the mean.
    assert s["planned"]["target_rms_um"] > 0.05
    # (one pass cannot shape the band's ends, and the shallow end wants more than the 40 mm/s cap)
    assert s["planned"]["residual_rms_um"] < 0.6 * s["planned"]["rms_before_um"]
    assert s["planned"]["ratio_to_target"] < 0.75
    for name, m in q.summary["methods"].items():
        assert m["removal"]["residual"]["ratio_to_target"] < 0.9, name
    # From a dict, a relative map is not beside any file: the error names the key and the file.
    with pytest.raises(burnish.BurnishError, match=r"process\.target_file .*map\.json"):
        burnish.plan(cfg)
