"""Robot construction, attributes, dynamics against Pinocchio (dynamics_pinocchio.json)."""
import threading
import time

import numpy as np
import pytest

import burnish
from conftest import DATA, load, random_q

PIN = load("dynamics_pinocchio.json")


def test_presets_and_attributes(robot):
    assert "irb120" in burnish.Robot.preset_names()
    for name in burnish.Robot.preset_names():
        burnish.Robot.preset(name)
    assert robot.name == "ABB IRB120"
    assert robot.limits.shape == (6, 2) and robot.limits.dtype == np.float64
    # Data-sheet ranges: joint 1 +-165 deg, joint 6 +-400 deg.
    assert np.allclose(np.degrees(robot.limits[0]), [-165, 165])
    assert np.allclose(np.degrees(robot.limits[5]), [-400, 400])
    assert robot.max_speed.shape == (6,) and np.all(robot.max_speed > 0)
    assert robot.has_inertia
    assert "IRB120" in repr(robot)


def test_unknown_preset_and_bad_files(tmp_path):
    with pytest.raises(burnish.BurnishError, match=r"robot: unknown preset \"irb9000\"; the presets are irb120"):
        burnish.Robot.preset("irb9000")
    missing = tmp_path / "nope.toml"
    with pytest.raises(burnish.BurnishError, match="nope.toml: cannot read it"):
        burnish.Robot.from_file(missing)
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\nconvention = "mdh"\n')
    with pytest.raises(burnish.BurnishError, match="bad.toml"):
        burnish.Robot.from_file(str(bad))


@pytest.mark.parametrize("model", PIN["models"], ids=[m["name"] for m in PIN["models"]])
def test_dynamics_match_pinocchio(model, tmp_path):
    path = tmp_path / "robot.toml"
    path.write_text(model["robot_toml"])
    robot = burnish.Robot.from_file(path)
    cases = model["cases"]
    q, qd, qdd = (np.array([c[k] for c in cases]) for k in ("q", "qd", "qdd"))

    def close(got, key):
        want = np.array([c[key] for c in cases])
        assert got.shape == want.shape
        scale = np.abs(want).max(axis=tuple(range(1, want.ndim)), keepdims=True)
        assert (np.abs(got - want) / np.maximum(scale, 1e-300)).max() < 1e-12, key

    close(robot.rnea(q, qd, qdd), "tau")
    close(robot.gravity(q), "gravity")
    close(robot.mass_matrix(q), "mass_matrix")
    # One sample at a time gives the same.
    assert np.array_equal(robot.rnea(q[5], qd[5], qdd[5]), robot.rnea(q, qd, qdd)[5])
    assert np.array_equal(robot.mass_matrix(q[5]), robot.mass_matrix(q)[5])
    assert np.array_equal(robot.gravity(q[5]), robot.gravity(q)[5])


def test_dynamics_identities_on_a_large_batch(robot, rng):
    n = 10000
    q = random_q(robot, rng, n)
    qd = rng.normal(size=(n, 6))
    qdd = rng.normal(size=(n, 6))
    tau = robot.rnea(q, qd, qdd)
    m = robot.mass_matrix(q)
    b = robot.rnea(q, qd, np.zeros((n, 6)))
    # rnea = M qdd + b, M symmetric positive definite.
    assert np.abs(tau - (np.einsum("nij,nj->ni", m, qdd) + b)).max() < 1e-9
    assert np.abs(m - m.transpose(0, 2, 1)).max() < 1e-12
    assert np.all(np.linalg.eigvalsh(m[:100]) > 0)
    assert np.abs(robot.gravity(q) - robot.rnea(q, 0 * qd, 0 * qdd)).max() < 1e-12


def test_dynamics_shapes_must_agree(robot):
    with pytest.raises(burnish.BurnishError, match=r"qd: must have the shape of q \(\(2, 6\)\), got \(6,\)"):
        robot.rnea(np.zeros((2, 6)), np.zeros(6), np.zeros((2, 6)))
    # One configuration: the entry is the index (not "item 0, entry 3").
    with pytest.raises(burnish.BurnishError, match=r"^qdd\[3\]: is not finite \(inf\)$"):
        robot.rnea(np.zeros(6), np.zeros(6), [0, 0, 0, np.inf, 0, 0])


def test_a_robot_file_without_inertia_has_kinematics_and_names_the_missing_key(robot, rng):
    # The repository's standard-DH table of the same IRB120, without inertial data.
    path = DATA.parent.parent / "robots" / "irb120-dh.toml"
    dh = burnish.Robot.from_file(path)
    assert not dh.has_inertia and dh.name == "IRB120 (standard DH)"
    q = random_q(robot, rng, 100)
    assert np.abs(dh.fk(q) - robot.fk(q)).max() < 1e-12
    with pytest.raises(burnish.BurnishError, match="mass_kg"):
        dh.gravity(np.zeros(6))


def test_the_gil_is_released_while_rust_computes(robot, rng):
    # A Python thread keeps counting while a large batch runs in Rust.
    q = random_q(robot, rng, 400000)
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    th = threading.Thread(target=count)
    th.start()
    t0 = time.perf_counter()
    robot.fk(q)
    robot.jacobian(q)
    t1 = time.perf_counter()
    done.set()
    th.join()
    during = [t for t in ticks if t0 < t < t1]
    # With the GIL held the counter could not run at all during the calls.
    assert len(during) >= 3, (len(during), t1 - t0)


def test_complex_and_none_inputs_are_type_errors(robot):
    # NumPy's cast kept the real part with only a ComplexWarning: fk(1j * ones) was fk(0).
    q = np.full(6, 0.1)
    for bad in (q + 1j, list(q + 0j), np.complex64(1) * q):
        with pytest.raises(TypeError, match="complex values are not supported"):
            robot.fk(bad)
    with pytest.raises(TypeError, match="complex"):
        burnish.make_interp_spline(np.arange(6.0), np.exp(1j * np.arange(6.0)), k=3)
    with pytest.raises(TypeError, match="got None"):
        robot.fk(None)
    # NumPy's ValueError named no argument; as a TypeError it carries the argument's name.
    with pytest.raises(TypeError, match=r"(?s)^expected an array of numbers: could not convert string to float.*'q'"):
        robot.fk("abc")
    with pytest.raises(TypeError, match=r"(?s)^expected an array of numbers: .*'q'"):
        robot.fk(["a", 1, 2, 3, 4, 5])
    # Real input of any dtype still converts.
    q32 = q.astype(np.float32)
    assert np.array_equal(robot.fk(q32), robot.fk(q32.astype(np.float64)))
    assert robot.fk([0, 0, 0, 0, 0, 0]).shape == (4, 4)


def test_dynamics_that_overflow_are_errors_not_nan(robot):
    z = np.zeros(6)
    with pytest.raises(burnish.BurnishError, match=r"^dynamics: the result is (NaN|inf|-inf) \(the inputs overflow"):
        robot.rnea(z, np.full(6, 1e200), z)
    batch = np.zeros((3, 6))
    qd = batch.copy()
    qd[2] = 1e200
    with pytest.raises(burnish.BurnishError, match=r"of configuration 2 is"):
        robot.rnea(batch, qd, batch)
    assert np.all(np.isfinite(robot.rnea(batch, batch, batch)))
