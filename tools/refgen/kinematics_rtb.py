#!/usr/bin/env python3
"""Reference kinematics of the IRB120 from roboticstoolbox-python (Peter Corke), an independent
implementation: forward kinematics (fkine), the geometric Jacobian (jacob0), its time derivative
(jacob0_dot) and inverse-kinematics solutions found by RTB's numerical solver (ikine_LM) from many
seeds, so that every branch it can reach is listed.

Writes crates/burnish/tests/data/kinematics_rtb.json.
Run: python3 tools/refgen/kinematics_rtb.py   (needs numpy, roboticstoolbox-python)
"""
import numpy as np
import roboticstoolbox as rtb
from roboticstoolbox import DHRobot, RevoluteMDH

from common import IRB120_LIMITS, IRB120_MDH, header, tolist, write

RNG = np.random.default_rng(20261213)


def irb120():
    links = [
        RevoluteMDH(alpha=alpha, a=a, offset=offset, d=d, qlim=list(lim))
        for (alpha, a, offset, d), lim in zip(IRB120_MDH, IRB120_LIMITS)
    ]
    return DHRobot(links, name="IRB120 (paper Table 1)")


def random_q(n):
    lo = np.array([l[0] for l in IRB120_LIMITS])
    hi = np.array([l[1] for l in IRB120_LIMITS])
    return lo + (hi - lo) * RNG.random((n, 6))


def wrap(x):
    return (x + np.pi) % (2 * np.pi) - np.pi


def in_range(q):
    """True if some representative of each joint (mod 2 pi) lies in its range."""
    for x, (lo, hi) in zip(q, IRB120_LIMITS):
        k0 = np.ceil((lo - x) / (2 * np.pi) - 1e-12)
        if x + k0 * 2 * np.pi > hi + 1e-9:
            return False
    return True


def ik_solutions(robot, pose, seeds):
    found = []
    for q0 in seeds:
        sol = robot.ikine_LM(pose, q0=q0, ilimit=200, slimit=1, tol=1e-16, joint_limits=False)
        if not sol.success and sol.residual > 1e-10:
            continue
        q = wrap(np.asarray(sol.q))
        err = np.abs(robot.fkine(q).A - pose.A).max()
        if err > 1e-10 or not in_range(q):
            continue
        if all(np.abs(wrap(q - f)).max() > 1e-6 for f in found):
            found.append(q)
    return found


def main():
    robot = irb120()
    doc = {
        "header": header("kinematics_rtb.py", ["roboticstoolbox-python", "spatialmath-python", "numpy"]),
        "model": {
            "convention": "mdh",
            "rows_alpha_a_offset_d": [list(r) for r in IRB120_MDH],
        },
        "fk": [],
        "jacobian": [],
        "ik": [],
    }
    for q in random_q(200):
        doc["fk"].append({"q": tolist(q), "pose": tolist(robot.fkine(q).A)})
    for q in random_q(200):
        qd = RNG.uniform(-2.0, 2.0, 6)
        doc["jacobian"].append({
            "q": tolist(q),
            "qd": tolist(qd),
            "jacobian": tolist(robot.jacob0(q)),
            "jacobian_dot": tolist(robot.jacob0_dot(q, qd)),
        })
    # IK: random configurations plus poses near the wrist (q5 ~ 0) and elbow singularities.
    qs = list(random_q(60))
    for eps in (1e-3, 1e-5):
        q = random_q(1)[0]
        q[4] = eps
        qs.append(q)
    for q in qs:
        pose = robot.fkine(q)
        seeds = list(random_q(48)) + [q + RNG.normal(0, 0.05, 6)]
        sols = ik_solutions(robot, pose, seeds)
        doc["ik"].append({"q": tolist(q), "pose": tolist(pose.A), "solutions": [tolist(s) for s in sols]})
    write("kinematics_rtb.json", doc)


if __name__ == "__main__":
    main()
