#!/usr/bin/env python3
"""Writes the IRB120 robot files with inertial and drive-train data (crates/burnish/robots/).

The inertial data of irb120.md section 2 come in URDF link frames; Burnish wants them in the link frames
of its own table (MDH frame i of the paper's Table 1). This script does that conversion from the source
numbers, so the robot files are reproducible:

  /opt/refvenv/bin/python tools/refgen/irb120_inertia.py --set nominal > crates/burnish/robots/irb120.toml
  /opt/refvenv/bin/python tools/refgen/irb120_inertia.py --set rosi    > crates/burnish/robots/irb120-rosi-inertia.toml

Sets (irb120.md section 2.6):
  nominal: source A (ROS-Industrial abb_irb120_support) masses and centres of mass, link 6 mass from
           source B (0.013678 kg instead of A's 0.137 kg placeholder), source B tensors (SolidWorks exporter,
           about the COM) rotated into the ROS-I link frames.
  rosi:    source A exactly as published (masses, COMs, tensors, link 6 placeholder included): the
           upper-bound set of the sensitivity study.

Frames:
  * Source B's link frames differ from ROS-I's. B's base frame is a permutation of ROS-I's base
    (x_A = z_B, y_A = x_B, z_A = y_B, read off the two base-link COMs), and B's joint origins (rpy, xyz,
    copied below from B's URDF) give B's link frames at q = 0. Both link-i frames are fixed to the same
    physical link, so R_A_from_B[i] = R_A_i(0)^T R_B_i(0) is constant; the script checks that B's joint
    axes map onto ROS-I's (up to sign) and that B's COMs land on A's within 0.05 mm.
  * URDF link i and MDH frame i both move with joint i, so T_mdh_from_urdf[i] is constant. It is computed
    at q = 0 and checked at random q (this also checks that the URDF and Table 1 joint angles agree).
  * Tensors transform as R I R^T (about the COM, so no parallel-axis term); COMs as R c + p.

Also checked: every output tensor is positive definite and satisfies the triangle inequality.
Needs numpy. Sources: irb120.md tables 2.1 (A) and 2.2 (B); B's joint origins from
ebrahimabdelghfar/ABB-IRB120-Coppeliasim-Moveit-Simulation: src/abb_irb_sim_v2/urdf/abb_irb_sim_v2.urdf.
"""
import argparse
import sys

import numpy as np

from common import IRB120_LIMITS_DEG, IRB120_MDH

# ---- Source A: ROS-I abb_irb120_support/urdf/irb120_3_58_macro.xacro (irb120.md table 2.1) ----------
# Joint origins (xyz in parent link frame, rpy all 0) and axes, links 1..6.
A_JOINTS = [
    ((0, 0, 0), (0, 0, 1)),
    ((0, 0, 0.29), (0, 1, 0)),
    ((0, 0, 0.27), (0, 1, 0)),
    ((0, 0, 0.07), (1, 0, 0)),
    ((0.302, 0, 0), (0, 1, 0)),
    ((0.072, 0, 0), (1, 0, 0)),
]
# mass, COM (link frame), ixx, ixy, ixz, iyy, iyz, izz
A_LINKS = [
    (3.067, (9.77e-05, -0.00012, 0.23841), 0.0142175, -1.28579e-05, -2.31364e-05, 0.0144041, 1.93404e-05, 0.0104533),
    (3.909, (0.00078, -0.00212, 0.10124), 0.0603111, 9.83431e-06, 5.72407e-05, 0.041569, -0.00050497, 0.0259548),
    (2.944, (0.02281, 0.00106, 0.05791), 0.00835606, -8.01545e-05, 0.00142884, 0.016713, -0.000182227, 0.0126984),
    (1.328, (0.2247, 0.00015, 0.00041), 0.00284661, -2.12765e-05, -1.6435e-05, 0.00401346, 1.31336e-05, 0.0052535),
    (0.546, (-0.00109, 3.68e-05, 6.22e-05), 0.000404891, 1.61943e-06, 8.46805e-07, 0.000892825, -1.51792e-08, 0.000815468),
    (0.137, (-0.00706, -0.00017, -1.32e-06), 0.001, 0, 0, 0.001, 0, 0.001),
]

# ---- Source B: SolidWorks-exporter URDF (irb120.md table 2.2; joint origins from the URDF file) -------
B_JOINTS = [  # xyz, rpy, axis
    ((0, 0, 0.155), (1.5708, 0, -1.5446), (0, 1, 0)),
    ((0, 0.135, 0), (0, 0, 0.021965), (0, 0, 1)),
    ((0, 0.27, 0), (0, 0, -0.005539), (0, 0, 1)),
    ((0.14346, 0.07, 0), (7.0345e-05, 0, 0), (1, 0, 0)),
    ((0.15854, 0, 0), (0, 0, -0.016426), (0, 0, 1)),
    ((0.057953, 0, 0), (-1.5708, -7.0335e-05, -1.5708), (0, 0, 1)),
]
B_LINKS = [
    (3.067, (9.7628e-05, 0.083412, 0.00011931), 0.012269, 3.8445e-08, 7.1775e-08, 0.01042, 1.0259e-05, 0.012436),
    (3.9087, (0.00077828, 0.10124, 0.002117), 0.038127, -2.3788e-07, -6.4579e-07, 0.0047265, 2.4476e-05, 0.040578),
    (2.9437, (0.022808, 0.057911, -0.0010643), 0.0056396, -0.0031992, -0.00012136, 0.0109, -0.00011295, 0.012202),
    (1.3279, (0.081241, 0.00040558, -0.00015344), 0.0010444, 5.6973e-06, 4.6406e-05, 0.0033558, -8.382e-07, 0.0038844),
    (0.54663, (-0.001095, 6.2236e-05, -3.6872e-05), 0.00040458, -4.2555e-07, 1.8448e-06, 0.00029001, -8.6564e-09, 0.00036748),
    (0.013678, (-1.3237e-06, 0.00016958, 0.0069846), 1.6577e-06, -3.0637e-12, 8.915e-11, 1.6943e-06, -7.6625e-09, 2.9768e-06),
]

# ---- Drive train: irb120.md section 3.4. EVERY NUMBER HERE IS AN ASSUMPTION, not IRB120 data. --------
DRIVE = {
    "gear_ratio": [120.0, 120.0, 120.0, 100.0, 100.0, 80.0],
    "rotor_inertia_kg_m2": [0.2e-4, 0.2e-4, 0.2e-4, 0.07e-4, 0.07e-4, 0.07e-4],
    "torque_constant_nm_a": [0.4] * 6,
    "resistance_ohm": [5.0] * 6,
    "gear_efficiency": [0.8] * 6,
    # Link side. Coulomb in the bands of section 3.4 (0.5-3 N m axes 1-3, 0.1-0.5 N m wrist); viscous
    # well below the Puma 560 link-side values of section 3.1 (an upper bound for a modern drive).
    "viscous_nm_s_rad": [0.8, 0.8, 0.8, 0.15, 0.15, 0.15],
    "coulomb_nm": [1.5, 1.5, 1.5, 0.3, 0.3, 0.3],
    # Braking energy burnt in the bleeder resistor (no recovery into the DC bus).
    "regeneration": [0.0] * 6,
}
SPEEDS_DEG_S = [250.0, 250.0, 250.0, 320.0, 320.0, 420.0]


def rot_axis(axis, q):
    k = np.asarray(axis, float)
    k = k / np.linalg.norm(k)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(q) * kx + (1 - np.cos(q)) * kx @ kx


def rpy(r, p, y):
    return rot_axis((0, 0, 1), y) @ rot_axis((0, 1, 0), p) @ rot_axis((1, 0, 0), r)


def hom(r, p):
    t = np.eye(4)
    t[:3, :3] = r
    t[:3, 3] = p
    return t


def tensor(ixx, ixy, ixz, iyy, iyz, izz):
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]], float)


def urdf_frames(joints, q, base=np.eye(4)):
    """Link frames 1..6 in the base frame of a URDF chain (xyz, rpy, axis per joint)."""
    t = base.copy()
    out = []
    for (xyz, r, axis), qi in zip(joints, q):
        t = t @ hom(rpy(*r), xyz) @ hom(rot_axis(axis, qi), np.zeros(3))
        out.append(t.copy())
    return out


def mdh_frames(q):
    """MDH frames 1..6 of the paper's Table 1: RotX(alpha) TransX(a) RotZ(q + offset) TransZ(d)."""
    t = np.eye(4)
    out = []
    for (alpha, a, offset, d), qi in zip(IRB120_MDH, q):
        t = (
            t
            @ hom(rot_axis((1, 0, 0), alpha), np.zeros(3))
            @ hom(np.eye(3), (a, 0, 0))
            @ hom(rot_axis((0, 0, 1), qi + offset), np.zeros(3))
            @ hom(np.eye(3), (0, 0, d))
        )
        out.append(t.copy())
    return out


def a_chain():
    return [(xyz, (0, 0, 0), axis) for xyz, axis in A_JOINTS]


def check(cond, what):
    if not cond:
        sys.exit(f"irb120_inertia.py: check failed: {what}")


def physical(i):
    """Positive definite and triangle inequality on the principal moments."""
    ev = np.sort(np.linalg.eigvalsh(i))
    return ev[0] > 0 and ev[0] + ev[1] >= ev[2] * (1 - 1e-12)


def kabsch(pairs):
    """The rotation R minimising sum |u_a - R u_b|^2 over direction pairs (u_b, u_a)."""
    h = sum(np.outer(ub, ua) for ub, ua in pairs)
    u, _, vt = np.linalg.svd(h)
    d = np.sign(np.linalg.det(vt.T @ u.T))
    return vt.T @ np.diag([1, 1, d]) @ u.T


def perp(v, axis):
    v = np.asarray(v, float)
    return v - (v @ axis) * axis


def b_in_a_frames():
    """R_A_from_B per link: source B's link frames expressed in the ROS-I link frames.

    B's URDF zero (its CAD assembly pose) is not the home pose: link 2 is turned by 1.26 deg about axis
    2 (joint 2 rpy yaw 0.021965) and so on, so the two chains at q = 0 do not line up. Each link is
    matched by body-fixed directions instead: its own joint axis, the next joint axis, and for link 2
    (whose two axes are parallel) the common normal from axis 2 to axis 3. Link 6 has a single axis;
    its angle about it comes from the COM's 0.17 mm offset from the axis in both sources (B's chain at
    q6 = 0 would put it 180 deg away; B's tensor is almost symmetric about the axis, so either choice
    moves it by less than 2e-8 kg m^2). Axis signs come from the two chains at q = 0 with B's base
    turned by 90 deg about z (B's arm points along its -y).
    """
    zero = np.zeros(6)
    fa = urdf_frames(a_chain(), zero)
    fb = urdf_frames(B_JOINTS, zero, base=hom(rot_axis((0, 0, 1), np.pi / 2), np.zeros(3)))
    a_axis = [np.asarray(ax, float) for _, ax in A_JOINTS]
    b_axis = [np.asarray(ax, float) for _, _, ax in B_JOINTS]
    b_rpy = [rpy(*r) for _, r, _ in B_JOINTS]
    out = []
    for i in range(6):
        naive = fa[i][:3, :3].T @ fb[i][:3, :3]
        # Axis pairs, each B axis oriented like its A partner (B's exporter picks its own signs).
        pairs = [(b_axis[i], a_axis[i])]
        if i < 5:
            pairs.append((b_rpy[i + 1] @ b_axis[i + 1], a_axis[i + 1]))
        pairs = [(ub * np.sign(ua @ (naive @ ub)), ua) for ub, ua in pairs]
        if i == 1:
            pairs.append((perp(B_JOINTS[2][0], b_axis[1]), perp(A_JOINTS[2][0], a_axis[1])))
        if i == 5:
            pairs.append((perp(B_LINKS[5][1], b_axis[5]), perp(A_LINKS[5][1], a_axis[5])))
        pairs = [(ub / np.linalg.norm(ub), ua / np.linalg.norm(ua)) for ub, ua in pairs]
        c = kabsch(pairs)
        for ub, ua in pairs:
            check(np.linalg.norm(c @ ub - ua) < 1e-4, f"link {i + 1}: B's directions map onto A's")
        angle = np.degrees(np.arccos(np.clip((np.trace(c.T @ naive) - 1) / 2, -1, 1)))
        if i < 5:
            check(angle < 3.0, f"link {i + 1}: frame match within 3 deg of the q = 0 chains ({angle:.2f} deg)")
        # COM distance from the own joint axis (both link origins lie on it) must agree.
        m, cb, *inertia = B_LINKS[i]
        ca = np.asarray(A_LINKS[i][1], float)
        gap = np.linalg.norm(perp(c @ np.asarray(cb), a_axis[i]) - perp(ca, a_axis[i]))
        check(gap < 5e-5, f"link {i + 1}: B's COM lands on A's about axis {i + 1} (gap {gap * 1e3:.4f} mm)")
        out.append((c @ np.asarray(cb), c @ tensor(*inertia) @ c.T))
    return out


def mdh_from_urdf():
    """Constant transforms from ROS-I link frame i to MDH frame i, checked at random q."""
    zero = np.zeros(6)
    fu, fm = urdf_frames(a_chain(), zero), mdh_frames(zero)
    t = [np.linalg.inv(fm[i]) @ fu[i] for i in range(6)]
    rng = np.random.default_rng(7)
    for _ in range(50):
        q = rng.uniform(-3, 3, 6)
        fu, fm = urdf_frames(a_chain(), q), mdh_frames(q)
        for i in range(6):
            check(np.allclose(np.linalg.inv(fm[i]) @ fu[i], t[i], atol=1e-12), f"MDH/URDF frame {i + 1} constant")
    return t


def links(which):
    t = mdh_from_urdf()
    b = b_in_a_frames()
    out = []
    for i in range(6):
        m_a, c_a, *i_a = A_LINKS[i]
        if which == "nominal":
            mass = B_LINKS[5][0] if i == 5 else m_a
            inertia = b[i][1]
        else:
            mass, inertia = m_a, tensor(*i_a)
        r, p = t[i][:3, :3], t[i][:3, 3]
        com = r @ np.asarray(c_a, float) + p
        inertia = r @ inertia @ r.T
        check(physical(inertia), f"link {i + 1} tensor is physical")
        out.append((mass, com, inertia))
    return out


def g(x):
    """Twelve significant digits, no noise of the frame rotations (exact zeros stay 0.0)."""
    x = float(x)
    if abs(x) < 1e-15:
        return "0.0"
    s = f"{x:.12g}"
    return s if any(ch in s for ch in ".e") else s + ".0"


def vec(xs):
    return "[" + ", ".join(g(x) for x in xs) + "]"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--set", choices=["nominal", "rosi"], default="nominal")
    args = ap.parse_args()
    data = links(args.set)
    out = []
    w = out.append
    w("# ABB IRB120 (3 kg, 0.58 m reach). GENERATED by tools/refgen/irb120_inertia.py --set " + args.set + ";")
    w("# edit the script, not this file.")
    w("# Kinematics: the paper's Table 1, modified DH (Craig). The flange frame at q = 0 sits at (374, 0, 630) mm")
    w("# with its z axis along base +x, identical to ABB's tool0 and the ROS-Industrial URDF.")
    w("# Ranges and speeds: ABB data sheet ROB0149EN_D (May 2012), as carried by the ROS-Industrial")
    w("# abb_irb120_support package (see ../shared/reference/irb120.md, section 1.3).")
    w("# No acceleration or jerk limits are published by ABB; none are set here.")
    if args.set == "nominal":
        w("# Inertial data (irb120.md section 2.6): ROS-I (source A) masses and centres of mass, link 6 mass")
        w("# 0.013678 kg from the SolidWorks-exporter URDF (source B), source B's tensors (about the COM) rotated")
        w("# into the ROS-I link frames; all converted into the MDH frames of Table 1. CAD values without the")
        w("# cable harness, not identified on a robot. The upper-bound set is irb120-rosi-inertia.toml.")
    else:
        w("# Inertial data: source A (ROS-Industrial abb_irb120_support URDF) exactly as published, link 6")
        w("# placeholder (0.137 kg, 0.001 kg m^2) included, converted into the MDH frames of Table 1. The")
        w("# upper-bound inertia set for the sensitivity study (irb120.md section 2.4); irb120.toml is nominal.")
    w("# Inertial keys are in MDH link frame i: com_mm, inertia_kg_m2 = [ixx, iyy, izz, ixy, ixz, iyz] about")
    w("# the centre of mass.")
    w("# Drive train ([joint.drive]): EVERY VALUE IS AN ASSUMPTION (irb120.md section 3.4); no IRB120 drive")
    w("# data are public. Gear ratios from motor speed / axis speed, Jm, Kt, R and efficiency from generic")
    w("# small AC servos, friction (link side) inside the bands of section 3.4, no regeneration.")
    w('name = "ABB IRB120"' if args.set == "nominal" else 'name = "ABB IRB120 (ROS-I inertia)"')
    w('convention = "mdh"')
    w("gravity_m_s2 = [0.0, 0.0, -9.81]")
    for i in range(6):
        alpha, a, offset, d = IRB120_MDH[i]
        lo, hi = IRB120_LIMITS_DEG[i]
        mass, com, inertia = data[i]
        w("")
        w("[[joint]]")
        w(f"alpha_deg = {g(round(np.degrees(alpha), 9))}")
        w(f"a_mm = {g(round(a * 1e3, 9))}")
        w(f"d_mm = {g(round(d * 1e3, 9))}")
        w(f"theta_offset_deg = {g(round(np.degrees(offset), 9))}")
        w(f"min_deg = {g(lo)}")
        w(f"max_deg = {g(hi)}")
        w(f"max_speed_deg_s = {g(SPEEDS_DEG_S[i])}")
        w(f"mass_kg = {g(mass)}")
        w(f"com_mm = {vec(com * 1e3)}")
        ii = inertia
        w(f"inertia_kg_m2 = {vec([ii[0, 0], ii[1, 1], ii[2, 2], ii[0, 1], ii[0, 2], ii[1, 2]])}")
        w("[joint.drive]  # ASSUMPTION (irb120.md section 3.4)")
        for key, values in DRIVE.items():
            w(f"{key} = {g(values[i])}")
    print("\n".join(out))


if __name__ == "__main__":
    main()
