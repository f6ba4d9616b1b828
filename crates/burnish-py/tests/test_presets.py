"""Every robot preset and URDFs from Python (issue 10): FK against Pinocchio's URDF parser
(robots_pinocchio.json), IK solution sets against py-opw-kinematics and ur-analytic-ik
(ik_peers.json), the solver choice and the description, hostile URDFs."""
import json
import os
import subprocess
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import burnish
from conftest import DATA, load

PIN = load("robots_pinocchio.json")
PEERS = load("ik_peers.json")
ROOT = DATA.parents[3]
HOSTILE = DATA / "urdf" / "hostile"
# The nine presets of issue 10, item 4.
ISSUE_PRESETS = [
    "irb120", "irb1600-10-145", "irb4600-60-205", "kr6-r900-2", "kr16-2",
    "lrmate200id", "gp7", "ur5e", "ur10e",
]


def test_every_preset_of_the_issue_loads_and_is_listed():
    assert sorted(burnish.Robot.preset_names()) == sorted(ISSUE_PRESETS)
    for name in ISSUE_PRESETS:
        r = burnish.Robot.preset(name)
        assert r.limits.shape == (6, 2) and np.all(r.limits[:, 0] < r.limits[:, 1])
        assert r.max_speed.shape == (6,) and np.all(r.max_speed > 0)
        # Robot.load takes a preset name as the CLI's --robot does.
        q = np.linspace(-0.3, 0.4, 6)
        assert np.array_equal(burnish.Robot.load(name).fk(q), r.fk(q))


def fk_reference(entry):
    q = np.array([c["q"] for c in entry["fk"]])
    pose = np.array([c["pose"] for c in entry["fk"]])
    return q, pose


@pytest.mark.parametrize("name", sorted(PIN["robots"]))
def test_fk_matches_pinocchio(name):
    entry = PIN["robots"][name]
    q, want = fk_reference(entry)
    assert len(q) == 1000
    # The same file through the URDF reader, with the entry's links.
    r = burnish.Robot.from_urdf(ROOT / entry["file"], entry["base_link"], entry["tip_link"])
    got = r.fk(q)
    assert got.shape == (1000, 4, 4)
    assert np.abs(got[:, :3, 3] - want[:, :3, 3]).max() < 1e-12
    assert np.abs(got[:, :3, :3] - want[:, :3, :3]).max() < 1e-12
    if name in burnish.Robot.preset_names():
        # The preset is the same robot.
        assert np.abs(burnish.Robot.preset(name).fk(q) - want).max() < 1e-12


def test_irb120_is_a_modified_dh_robot_with_the_opw_solver(robot):
    # Its FK against Robotics Toolbox is in test_kinematics.py, its IK against py-opw-kinematics
    # below.
    assert robot.ik_solver == "opw"
    assert robot.describe()["source"] == "mdh"


def in_range(robot, sols):
    """The peer's solutions (which know no ranges) that have an in-range representative."""
    lim = robot.limits
    keep = []
    for s in sols:
        ok = True
        for i in range(6):
            ks = s[i] + 2 * np.pi * np.arange(-3, 4)
            if not np.any((ks >= lim[i, 0] - 1e-9) & (ks <= lim[i, 1] + 1e-9)):
                ok = False
                break
        if ok:
            keep.append(s)
    return np.array(keep).reshape(-1, 6)


def same_sets(ours, theirs, tol=1e-7):
    """Equal modulo a turn on every joint."""
    def wrap(d):
        return (d + np.pi) % (2 * np.pi) - np.pi

    def covered(a, b):
        return all(len(b) and np.abs(wrap(b - x)).max(axis=1).min() < tol for x in a)

    return covered(ours, theirs) and covered(theirs, ours)


def check_round_trip(robot, poses, batch):
    """Every solution in range and back to its pose to 1e-12."""
    sols = batch.solutions
    owner = np.repeat(np.arange(len(poses)), batch.counts)
    lim = robot.limits
    assert np.all((sols >= lim[:, 0] - 1e-12) & (sols <= lim[:, 1] + 1e-12))
    back = robot.fk(sols)
    assert np.abs(back[:, :3, 3] - poses[owner, :3, 3]).max() < 1e-12
    assert np.abs(back[:, :3, :3] - poses[owner, :3, :3]).max() < 1e-12


def pose_rows(rows):
    p = np.zeros((len(rows), 4, 4))
    p[:, :3, :] = rows
    p[:, 3, 3] = 1.0
    return p


@pytest.mark.parametrize("name", sorted(PEERS["opw"]))
def test_opw_presets_match_py_opw_kinematics(name):
    entry = PEERS["opw"][name]
    robot = burnish.Robot.preset(name)
    assert robot.ik_solver == "opw"
    # OPW parameters found from the geometry, in describe(), are the published ones.
    opw = robot.describe()["opw"]
    for key in ("a1", "a2", "b", "c1", "c2", "c3", "c4"):
        assert abs(opw[key] - entry["published"][key]) < 1e-9, key
    wrap = (np.array(opw["offsets"]) - entry["published"]["offsets"] + np.pi) % (2 * np.pi) - np.pi
    assert np.abs(wrap).max() < 1e-9
    assert list(opw["sign_corrections"]) == list(entry["published"]["sign_corrections"])

    cases = entry["cases"]
    poses = pose_rows([c["pose"] for c in cases])
    q = np.array([c["q"] for c in cases])
    batch = robot.ik(poses)
    assert len(batch) == len(cases)
    check_round_trip(robot, poses, batch)
    mismatches = [i for i, c in enumerate(cases)
                  if not same_sets(batch[i], in_range(robot, np.array(c["solutions"])))]
    assert not mismatches, f"{name}: {len(mismatches)} of {len(cases)} poses, first {mismatches[:5]}"
    # Seeded, the configuration that made the pose comes back first.
    seeded = robot.ik(poses, seed=q)
    assert all(np.abs(seeded[i][0] - q[i]).max() < 1e-8 for i in range(len(cases)))


@pytest.mark.parametrize("name", sorted(PEERS["ur"]))
def test_ur_presets_match_ur_analytic_ik(name):
    entry = PEERS["ur"][name]
    robot = burnish.Robot.preset(name)
    assert robot.ik_solver == "ur"
    d = robot.describe()
    assert d["opw"] is None and "spherical" in d["detection"]["not_opw"]
    yaw = entry["base_link_from_dh_yaw"]
    base = np.eye(4)
    base[:2, :2] = [[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]]
    cases = entry["cases"]
    assert len(cases) == 1000
    poses = base @ pose_rows([c["pose_dh"] for c in cases])
    batch = robot.ik(poses)
    check_round_trip(robot, poses, batch)
    mismatches = [i for i, c in enumerate(cases)
                  if not same_sets(batch[i], in_range(robot, np.array(c["solutions"])))]
    assert not mismatches, f"{name}: {len(mismatches)} of 1000 poses, first {mismatches[:5]}"


def test_numeric_solver_on_an_arm_that_is_neither_opw_nor_ur(rng):
    arm = burnish.Robot.from_file(DATA / "oblique_arm.toml")
    assert arm.ik_solver == "numeric"
    d = arm.describe()
    assert d["solver"] == "numeric" and d["opw"] is None
    assert d["detection"]["not_opw"] and d["detection"]["not_ur"]
    lim = arm.limits
    q = lim[:, 0] + (lim[:, 1] - lim[:, 0]) * rng.random((50, 6))
    poses = arm.fk(q)
    batch = arm.ik(poses, seed=np.zeros(6))
    assert np.all(batch.counts >= 1)
    check_round_trip(arm, poses, batch)
    # A forced analytic solver that does not apply says which axes break it.
    with pytest.raises(burnish.BurnishError, match="axes"):
        arm.with_ik_solver("opw")
    with pytest.raises(burnish.BurnishError, match=r"solver: must be"):
        arm.with_ik_solver("trac")


def test_numeric_solver_forced_on_the_irb120_finds_the_analytic_branches(robot, rng):
    numeric = robot.with_ik_solver("numeric")
    assert numeric.ik_solver == "numeric" and robot.ik_solver == "opw"
    lim = robot.limits
    q = lim[:, 0] + (lim[:, 1] - lim[:, 0]) * rng.random((40, 6))
    poses = robot.fk(q)
    a, n = robot.ik(poses), numeric.ik(poses)
    check_round_trip(robot, poses, n)
    same = sum(same_sets(a[i], n[i]) for i in range(len(q)))
    assert same >= 38, same


def test_describe_is_what_robot_show_json_prints():
    d = burnish.Robot.preset("ur5e").describe()
    assert d["name"] and d["source"] == "chain" and d["solver"] == "ur"
    # The URDF's moving joints, in order from the base.
    urdf = ET.parse(ROOT / "crates" / "burnish" / "robots" / "ur5e.urdf").getroot()
    moving = [j.get("name") for j in urdf.iter("joint") if j.get("type") in ("revolute", "continuous")]
    assert [j["name"] for j in d["joints"]] == moving
    r = burnish.Robot.preset("ur5e")
    assert np.allclose([[j["min_rad"], j["max_rad"]] for j in d["joints"]], r.limits, rtol=0, atol=0)
    assert np.allclose(d["home_tcp_m"], r.fk(np.zeros(6))[:3, 3], rtol=0, atol=1e-15)
    assert d["ik_check"]["configurations"] == 200
    assert d["ik_check"]["recovered"] == 200
    assert d["ik_check"]["worst_position_m"] < 1e-12


def test_urdf_links_choose_the_chain():
    twisted = PIN["robots"]["twisted"]
    path = ROOT / twisted["file"]
    # The defaults (root link, single leaf) are the entry's links here.
    q, want = fk_reference(twisted)
    assert np.abs(burnish.Robot.from_urdf(path).fk(q[:50]) - want[:50]).max() < 1e-12
    with pytest.raises(burnish.BurnishError, match="nolink"):
        burnish.Robot.from_urdf(path, tip_link="nolink")
    # Links are only for a URDF.
    with pytest.raises(burnish.BurnishError, match="only a URDF has links"):
        burnish.Robot.load("ur5e", base_link="base_link")
    assert burnish.Robot.load(str(path), "world", "tool0").ik_solver in ("opw", "ur", "numeric")


# (file, words the message must hold): as the Rust test of the URDF reader.
HOSTILE_CASES = [
    ("prismatic_in_chain", ['joint "j3"', "prismatic", "line"]),
    ("floating_in_chain", ['joint "j3"', "floating"]),
    ("planar_in_chain", ['joint "j3"', "planar"]),
    ("mimic_in_chain", ['joint "j5"', "mimic"]),
    ("five_joints", ["5 moving joints", "exactly six"]),
    ("nan_origin", ['joint "j2"', "<origin>", "finite"]),
    ("inf_limit", ['joint "j5"', "upper", "finite"]),
    ("zero_axis", ['joint "j2"', "<axis>"]),
    ("no_velocity", ['joint "j1"', "velocity", "positive"]),
    ("loop", ["l5", "loop"]),
    ("unknown_link", ['joint "j4"', "l3x"]),
    ("malformed", ["malformed XML", '"<robot" does not end', "line"]),
    ("xacro", ["xacro", "line 4"]),
]


def test_every_hostile_urdf_file_is_covered():
    assert sorted(p.stem for p in HOSTILE.glob("*.urdf")) == sorted(c for c, _ in HOSTILE_CASES)


@pytest.mark.parametrize("case", HOSTILE_CASES, ids=[c for c, _ in HOSTILE_CASES])
def test_hostile_urdfs_raise_burnish_error_naming_the_element(case):
    name, words = case
    with pytest.raises(burnish.BurnishError) as e:
        burnish.Robot.from_urdf(HOSTILE / f"{name}.urdf", "world", "tool0")
    for w in words:
        assert w in str(e.value), (name, str(e.value))


def test_urdf_file_problems(tmp_path):
    with pytest.raises(burnish.BurnishError, match="cannot read"):
        burnish.Robot.from_urdf(tmp_path / "missing.urdf")
    xacro = tmp_path / "arm.xacro"
    xacro.write_text("<robot/>")
    with pytest.raises(burnish.BurnishError, match="run xacro first"):
        burnish.Robot.load(xacro)
    empty = tmp_path / "empty.urdf"
    empty.write_text("")
    with pytest.raises(burnish.BurnishError):
        burnish.Robot.from_urdf(empty)
    binary = tmp_path / "noise.urdf"
    binary.write_bytes(bytes(range(256)) * 4)
    with pytest.raises(burnish.BurnishError):
        burnish.Robot.from_urdf(binary)


@pytest.mark.skipif(not os.environ.get("BURNISH_EXE"), reason="set BURNISH_EXE to compare with the CLI")
@pytest.mark.parametrize("spec", ["irb120", "ur10e", "urdf"])
def test_describe_equals_robot_show_json(spec):
    twisted = PIN["robots"]["twisted"]
    if spec == "urdf":
        args = ["--robot", str(ROOT / twisted["file"]), "--base-link", "world", "--tip-link", "tool0"]
        robot = burnish.Robot.from_urdf(ROOT / twisted["file"], "world", "tool0")
    else:
        args = ["--robot", spec]
        robot = burnish.Robot.preset(spec)
    out = subprocess.run([os.environ["BURNISH_EXE"], "robot", "show", *args, "--json"],
                         check=True, capture_output=True, text=True)
    assert robot.describe() == json.loads(out.stdout)
