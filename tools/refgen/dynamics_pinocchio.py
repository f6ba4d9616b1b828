#!/usr/bin/env python3
"""Reference rigid-body dynamics from Pinocchio (pin), an independent implementation.

For each model (the IRB120 robot file as shipped, the same with a payload, and a made-up standard-DH
arm with a payload and tilted gravity) the script parses the Burnish robot file itself (tomllib), builds
the Pinocchio model from the table (joint placements from the MDH / DH link transforms, link inertias
attached in the table's link frames, the payload in the flange frame) and evaluates, at random states:
flange pose, rnea, generalized gravity, crba (mass matrix), nonLinearEffects, the Coriolis matrix times
qd, kinetic and potential energy, centre of mass.

Writes crates/burnish/tests/data/dynamics_pinocchio.json, which carries each robot file's text so the
Rust test builds exactly the robot that was used (and checks that the shipped file did not change).
Run: /opt/refvenv/bin/python tools/refgen/dynamics_pinocchio.py   (needs pin 4.x, numpy)
"""
import tomllib

import numpy as np
import pinocchio as pin

from common import REPO, header, tolist, write

RNG = np.random.default_rng(20261214)
STATES = 40

IRB120_TOML = (REPO / "crates" / "burnish" / "robots" / "irb120.toml").read_text()

PAYLOAD = """
[payload]
mass_kg = 2.5
com_mm = [12.0, -7.0, 65.0]
inertia_kg_m2 = [0.0041, 0.0052, 0.0033, 0.0001, -0.0002, 0.0003]
"""

# A made-up arm of the IRB120's structure as a standard-DH table (shoulder offset a1, other lengths),
# with made-up inertial data, a payload and gravity tilted off -z, to cover the DH path.
DH_ARM_TOML = """
name = "made-up DH arm (test only)"
convention = "dh"
gravity_m_s2 = [0.4, -0.25, -9.78]

[[joint]]
alpha_deg = -90.0
a_mm = 60.0
d_mm = 350.0
min_deg = -170.0
max_deg = 170.0
max_speed_deg_s = 200.0
mass_kg = 6.2
com_mm = [-30.0, 40.0, 15.0]
inertia_kg_m2 = [0.061, 0.052, 0.047, 0.002, -0.003, 0.0015]

[[joint]]
alpha_deg = 0.0
a_mm = 320.0
d_mm = 0.0
theta_offset_deg = -90.0
min_deg = -120.0
max_deg = 120.0
max_speed_deg_s = 200.0
mass_kg = 7.4
com_mm = [-160.0, 3.0, 45.0]
inertia_kg_m2 = [0.021, 0.093, 0.088, -0.004, 0.006, 0.001]

[[joint]]
alpha_deg = -90.0
a_mm = 45.0
d_mm = 0.0
min_deg = -150.0
max_deg = 80.0
max_speed_deg_s = 220.0
mass_kg = 3.8
com_mm = [-20.0, -15.0, 30.0]
inertia_kg_m2 = [0.024, 0.019, 0.021, 0.0012, 0.0008, -0.0022]

[[joint]]
alpha_deg = 90.0
a_mm = 0.0
d_mm = 380.0
min_deg = -180.0
max_deg = 180.0
max_speed_deg_s = 300.0
mass_kg = 2.1
com_mm = [1.0, -90.0, -4.0]
inertia_kg_m2 = [0.0095, 0.0031, 0.0091, 0.0002, -0.0001, 0.0004]

[[joint]]
alpha_deg = -90.0
a_mm = 0.0
d_mm = 0.0
min_deg = -125.0
max_deg = 125.0
max_speed_deg_s = 300.0
mass_kg = 0.9
com_mm = [0.5, 12.0, 2.0]
inertia_kg_m2 = [0.0011, 0.0009, 0.0012, 0.00003, 0.00002, -0.00004]

[[joint]]
alpha_deg = 0.0
a_mm = 0.0
d_mm = 95.0
theta_offset_deg = 180.0
min_deg = -360.0
max_deg = 360.0
max_speed_deg_s = 400.0
mass_kg = 0.25
com_mm = [0.3, -0.4, -12.0]
inertia_kg_m2 = [0.00021, 0.00022, 0.00031, 0.000004, -0.000003, 0.000002]

[payload]
mass_kg = 1.7
com_mm = [-8.0, 15.0, 45.0]
inertia_kg_m2 = [0.0032, 0.0027, 0.0019, -0.0002, 0.0001, 0.00015]
"""


def rot_x(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_z(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def se3(r=np.eye(3), p=(0, 0, 0)):
    return pin.SE3(np.asarray(r, float), np.asarray(p, float))


def inertia(entry):
    ixx, iyy, izz, ixy, ixz, iyz = entry["inertia_kg_m2"]
    tensor = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    return pin.Inertia(entry["mass_kg"], np.asarray(entry["com_mm"], float) * 1e-3, tensor)


def build(text):
    """A Pinocchio model of a Burnish robot file, and the flange placement on joint 6."""
    doc = tomllib.loads(text)
    rows = [
        (np.radians(j["alpha_deg"]), j["a_mm"] * 1e-3, np.radians(j.get("theta_offset_deg", 0.0)), j["d_mm"] * 1e-3)
        for j in doc["joint"]
    ]
    model = pin.Model()
    model.gravity = pin.Motion(np.concatenate([doc.get("gravity_m_s2", [0.0, 0.0, -9.81]), np.zeros(3)]))
    parent = 0
    bodies = []
    for i, (alpha, a, offset, d) in enumerate(rows):
        if doc["convention"] == "mdh":
            # Craig: RotX(alpha_{i-1}) TransX(a_{i-1}) RotZ(theta_i) TransZ(d_i); the offset is folded into
            # the placement, the joint turns about the z axis of MDH frame i (= the joint frame).
            placement = se3(rot_x(alpha)) * se3(p=(a, 0, 0)) * se3(rot_z(offset)) * se3(p=(0, 0, d))
            body = se3()  # link i's data are given in MDH frame i
        else:
            # Standard DH: joint i turns about z of DH frame i-1; joint frame i = DH_{i-1} RotZ(theta_i).
            if i == 0:
                placement = se3(rot_z(offset))
            else:
                pa, pa_len, _, pd = rows[i - 1]
                placement = se3(p=(0, 0, pd)) * se3(p=(pa_len, 0, 0)) * se3(rot_x(pa)) * se3(rot_z(offset))
            # DH frame i = joint frame i * TransZ(d_i) TransX(a_i) RotX(alpha_i).
            body = se3(p=(0, 0, d)) * se3(p=(a, 0, 0)) * se3(rot_x(alpha))
        lim = doc["joint"][i]
        jid = model.addJoint(
            parent,
            pin.JointModelRZ(),
            placement,
            f"joint{i + 1}",
            np.array([1e3]),
            np.array([1e3]),
            np.array([np.radians(lim["min_deg"])]),
            np.array([np.radians(lim["max_deg"])]),
        )
        model.appendBodyToJoint(jid, inertia(lim), body)
        bodies.append(body)
        parent = jid
    flange = bodies[-1]
    if "payload" in doc:
        model.appendBodyToJoint(parent, inertia(doc["payload"]), flange)
    return model, flange


def cases(model, flange, n):
    data = model.createData()
    lo, hi = model.lowerPositionLimit, model.upperPositionLimit
    out = []
    qs = [np.zeros(6)] + [lo + (hi - lo) * RNG.random(6) for _ in range(n - 1)]
    for k, q in enumerate(qs):
        qd = np.zeros(6) if k == 0 else RNG.uniform(-2.0, 2.0, 6)
        qdd = np.zeros(6) if k == 0 else RNG.uniform(-5.0, 5.0, 6)
        tau = pin.rnea(model, data, q, qd, qdd).copy()
        grav = pin.computeGeneralizedGravity(model, data, q).copy()
        m = pin.crba(model, data, q).copy()
        m = np.triu(m) + np.triu(m, 1).T
        nle = pin.nonLinearEffects(model, data, q, qd).copy()
        coriolis = pin.computeCoriolisMatrix(model, data, q, qd) @ qd
        ke = pin.computeKineticEnergy(model, data, q, qd)
        pe = pin.computePotentialEnergy(model, data, q)
        com = pin.centerOfMass(model, data, q).copy()
        pin.forwardKinematics(model, data, q)
        flange_pose = (data.oMi[6] * flange).homogeneous
        out.append(
            {
                "q": tolist(q),
                "qd": tolist(qd),
                "qdd": tolist(qdd),
                "tau": tolist(tau),
                "gravity": tolist(grav),
                "mass_matrix": tolist(m),
                "nle": tolist(nle),
                "coriolis": tolist(coriolis),
                "kinetic_energy": float(ke),
                "potential_energy": float(pe),
                "com": tolist(com),
                "total_mass": float(sum(model.inertias[i].mass for i in range(1, model.njoints))),
                "flange": tolist(flange_pose),
            }
        )
    return out


def main():
    doc = {"header": header("dynamics_pinocchio.py", ["pin", "numpy"]), "models": []}
    for name, text in [
        ("irb120", IRB120_TOML),
        ("irb120_payload", IRB120_TOML + PAYLOAD),
        ("dh_arm", DH_ARM_TOML),
    ]:
        model, flange = build(text)
        doc["models"].append({"name": name, "robot_toml": text, "cases": cases(model, flange, STATES)})
    write("dynamics_pinocchio.json", doc)


if __name__ == "__main__":
    main()
