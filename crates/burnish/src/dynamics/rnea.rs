//! Inverse dynamics by the recursive Newton-Euler algorithm, the mass matrix by the composite rigid
//! body algorithm, and the energies and centre of mass that the identities and checks need.
//!
//! The recursion runs in joint frames (see [`crate::dynamics::model`]): frame `i` turns with joint
//! `i` about its own z axis and sits on frame `i-1` at `Trans(p_i) RotX(alpha_i) RotZ(theta_i)`. With
//! `R_i = RotX(alpha_i) RotZ(theta_i)` (frame i-1 from frame i), the outward pass (Craig, *Introduction
//! to Robotics*, eq. 6.45-6.53; Featherstone, *Rigid Body Dynamics Algorithms*, sec. 5.3) is
//!
//! ```text
//! w_i   = R_iᵀ w_{i-1} + qd_i z
//! wd_i  = R_iᵀ wd_{i-1} + (R_iᵀ w_{i-1}) x qd_i z + qdd_i z
//! vd_i  = R_iᵀ (vd_{i-1} + wd_{i-1} x p_i + w_{i-1} x (w_{i-1} x p_i)),    vd_0 = -g
//! F_i   = m_i vd_i + wd_i x h_i + w_i x (w_i x h_i)                        (h = m c, first moment)
//! N_i   = Ibar_i wd_i + w_i x (Ibar_i w_i) + h_i x vd_i                    (Ibar about the origin)
//! ```
//!
//! and the inward pass `f_i = F_i + R_{i+1} f_{i+1}`, `n_i = N_i + R_{i+1} n_{i+1} + p_{i+1} x
//! R_{i+1} f_{i+1}`, `tau_i = n_i . z`. Referring each body to its frame origin (`m, h, Ibar`) instead of
//! its centre of mass saves a translation per link and makes a payload simply add to link 6.
//! Gravity enters as a base acceleration `-g` (Luh, Walker, Paul 1980), so it costs nothing extra.

use crate::Robot;
use crate::dynamics::model::{JointPlacement, Quarter, RigidModel};
use crate::dynamics::workspace::Workspace;
use crate::error::{Error, Result};
use crate::math::{DOF, Joints, Mat3, Mat6, Real, Vec3, sin_cos_n};

/// `RotX(alpha)ᵀ` on the (y, z) part of a vector. The multiples of 90 deg (every industrial table
/// and most URDFs) are signed swaps: the same values as the products with exact zeros and ones, up to
/// the sign of a zero, at a fraction of the cost (the match is on a per-robot constant, so it is
/// predicted every time in a loop over samples).
#[inline(always)]
fn rot_x_t(j: &JointPlacement, y: Real, z: Real) -> (Real, Real) {
    match j.quarter {
        Quarter::Zero => (y, z),
        Quarter::Plus90 => (z, -y),
        Quarter::Minus90 => (-z, y),
        Quarter::Half => (-y, -z),
        Quarter::General => (j.ca * y + j.sa * z, j.ca * z - j.sa * y),
    }
}

/// `RotX(alpha)` on the (y, z) part of a vector (see [`rot_x_t`]).
#[inline(always)]
fn rot_x(j: &JointPlacement, y: Real, z: Real) -> (Real, Real) {
    match j.quarter {
        Quarter::Zero => (y, z),
        Quarter::Plus90 => (-z, y),
        Quarter::Minus90 => (z, -y),
        Quarter::Half => (-y, -z),
        Quarter::General => (j.ca * y - j.sa * z, j.sa * y + j.ca * z),
    }
}

/// `R_iᵀ v`: a vector of the parent frame expressed in joint frame `i`.
#[inline(always)]
fn to_child(j: &JointPlacement, s: Real, c: Real, v: &Vec3) -> Vec3 {
    // RotX(alpha)ᵀ, then RotZ(theta)ᵀ.
    let (uy, uz) = rot_x_t(j, v.y, v.z);
    Vec3::new(c * v.x + s * uy, c * uy - s * v.x, uz)
}

/// `R_i v`: a vector of joint frame `i` expressed in the parent frame.
#[inline(always)]
fn to_parent(j: &JointPlacement, s: Real, c: Real, v: &Vec3) -> Vec3 {
    let ux = c * v.x - s * v.y;
    let uy = s * v.x + c * v.y;
    let (y, z) = rot_x(j, uy, v.z);
    Vec3::new(ux, y, z)
}

/// `R_i` as a matrix.
#[inline(always)]
fn rotation(j: &JointPlacement, s: Real, c: Real) -> Mat3 {
    Mat3::new(
        c,
        -s,
        0.0,
        j.ca * s,
        j.ca * c,
        -j.sa,
        j.sa * s,
        j.sa * c,
        j.ca,
    )
}

/// The validated kernel model of a robot, or the error naming the first missing inertial key.
#[inline]
pub(crate) fn model(robot: &Robot) -> Result<&RigidModel> {
    match robot.rigid.as_ref() {
        Some(m) => Ok(m),
        None => {
            let missing = robot.dynamics().links.iter().position(Option::is_none);
            Err(match missing {
                Some(i) if robot.urdf => Error::config(
                    format!("link \"{}\"", robot.chain().joints[i].link),
                    format!(
                        "has no inertial data (moving link {} of 6); torques and energies need \
                         all six: add its <inertial> (mass, origin, inertia) to the URDF, or use a \
                         robot file with mass_kg, com_mm and inertia_kg_m2 for every joint",
                        i + 1
                    ),
                ),
                _ => robot.dynamics().missing_inertia().unwrap_or_else(|| {
                    Error::config("joint", "the robot has no inertial data for its links")
                }),
            })
        }
    }
}

#[inline(always)]
fn angles(m: &RigidModel, ws: &mut Workspace, q: &Joints) {
    let mut theta = [0.0; DOF];
    for i in 0..DOF {
        theta[i] = q[i] + m.joints[i].theta_offset;
    }
    (ws.sin, ws.cos) = sin_cos_n(&theta);
}

/// The RNEA proper: joint torques for `(q, qd, qdd)` with base acceleration `base_accel` (`-g` for
/// gravity, zero without), into `ws.tau`.
#[inline(always)]
pub(crate) fn rnea_kernel(
    m: &RigidModel,
    ws: &mut Workspace,
    q: &Joints,
    qd: &Joints,
    qdd: &Joints,
    base_accel: Vec3,
) {
    angles(m, ws, q);
    let mut w_p = Vec3::zeros();
    let mut wd_p = Vec3::zeros();
    let mut vd_p = base_accel;
    for i in 0..DOF {
        let j = &m.joints[i];
        let (s, c) = (ws.sin[i], ws.cos[i]);
        let a_p = vd_p + wd_p.cross(&j.p) + w_p.cross(&w_p.cross(&j.p));
        let vd = to_child(j, s, c, &a_p);
        let wr = to_child(j, s, c, &w_p);
        let w = Vec3::new(wr.x, wr.y, wr.z + qd[i]);
        let wdr = to_child(j, s, c, &wd_p);
        let wd = Vec3::new(wdr.x + wr.y * qd[i], wdr.y - wr.x * qd[i], wdr.z + qdd[i]);
        let b = &m.bodies[i];
        let h = &b.first_moment;
        ws.f[i] = vd * b.mass + wd.cross(h) + w.cross(&w.cross(h));
        ws.n[i] = b.inertia * wd + w.cross(&(b.inertia * w)) + h.cross(&vd);
        (w_p, wd_p, vd_p) = (w, wd, vd);
    }
    let mut f_c = ws.f[DOF - 1];
    let mut n_c = ws.n[DOF - 1];
    ws.tau[DOF - 1] = n_c.z;
    for i in (0..DOF - 1).rev() {
        let jc = &m.joints[i + 1];
        let (s, c) = (ws.sin[i + 1], ws.cos[i + 1]);
        let f_up = to_parent(jc, s, c, &f_c);
        let n_up = to_parent(jc, s, c, &n_c);
        f_c = ws.f[i] + f_up;
        n_c = ws.n[i] + n_up + jc.p.cross(&f_up);
        ws.tau[i] = n_c.z;
    }
}

/// Joint torques `tau = M(q) qdd + b(q, qd)` for positions `q` [rad], velocities `qd` [rad/s] and
/// accelerations `qdd` [rad/s²], with gravity and the payload [N m] (rigid body only: no friction, no
/// rotor inertia; those are the drive train's, [`crate::dynamics::drive`]).
///
/// Recursive Newton-Euler (module docs), O(n), no allocation: the result lives in `ws`.
/// Non-finite inputs give non-finite torques; check them at the boundary.
///
/// # Errors
/// [`Error::Config`] naming the first missing key (`joint[3].mass_kg`) when the robot has no
/// inertial data.
///
/// # Example
/// ```
/// use burnish::{Robot, Joints};
/// use burnish::dynamics::{rnea, Workspace};
/// let robot = Robot::irb120();
/// let mut ws = Workspace::new();
/// let tau = rnea(&robot, &mut ws, &Joints::zeros(), &Joints::zeros(), &Joints::zeros())?;
/// // At home the upper arm stands upright; the forearm's weight pulls joint 2 forward.
/// assert!(tau[1].abs() > 1.0);
/// # Ok::<(), burnish::Error>(())
/// ```
#[inline]
pub fn rnea<'w>(
    robot: &Robot,
    ws: &'w mut Workspace,
    q: &Joints,
    qd: &Joints,
    qdd: &Joints,
) -> Result<&'w Joints> {
    let m = model(robot)?;
    rnea_kernel(m, ws, q, qd, qdd, -m.gravity);
    Ok(&ws.tau)
}

/// Gravity torques `g(q) = rnea(q, 0, 0)` [N m].
///
/// # Errors
/// As [`rnea`].
pub fn gravity_torques<'w>(robot: &Robot, ws: &'w mut Workspace, q: &Joints) -> Result<&'w Joints> {
    let z = Joints::zeros();
    rnea(robot, ws, q, &z, &z)
}

/// Nonlinear effects `b(q, qd) = C(q, qd) qd + g(q) = rnea(q, qd, 0)` [N m]: Coriolis, centrifugal and
/// gravity torques (Pinocchio's `nonLinearEffects`), so that `rnea(q, qd, qdd) = M(q) qdd + b(q, qd)`.
///
/// # Errors
/// As [`rnea`].
pub fn nonlinear_effects<'w>(
    robot: &Robot,
    ws: &'w mut Workspace,
    q: &Joints,
    qd: &Joints,
) -> Result<&'w Joints> {
    rnea(robot, ws, q, qd, &Joints::zeros())
}

/// Coriolis and centrifugal torques alone, `C(q, qd) qd` [N m]: the RNEA without gravity and with
/// `qdd = 0`.
///
/// # Errors
/// As [`rnea`].
pub fn coriolis_centrifugal<'w>(
    robot: &Robot,
    ws: &'w mut Workspace,
    q: &Joints,
    qd: &Joints,
) -> Result<&'w Joints> {
    let m = model(robot)?;
    rnea_kernel(m, ws, q, qd, &Joints::zeros(), Vec3::zeros());
    Ok(&ws.tau)
}

/// The joint-space mass matrix `M(q)` [kg m², and kg m for mixed entries of prismatic joints, which
/// Burnish has none of], symmetric and positive semi-definite: definite when every joint moves some
/// inertia (a link with its mass on its own axis and no inertia tensor, as the ur5e preset's last
/// link, leaves a zero row and column).
///
/// Composite rigid body algorithm (Walker and Orin 1982; Featherstone sec. 6.2): bodies are merged from
/// the flange inwards (`m`, first moment and inertia about the origin, moved to the parent frame with
/// the parallel-axis terms); column `i` is the force the composite body `i..6` needs for a unit
/// acceleration of joint `i`, carried inward to each joint `j < i`. O(n²), cheaper than `n` RNEA calls.
///
/// # Errors
/// As [`rnea`].
pub fn mass_matrix<'w>(robot: &Robot, ws: &'w mut Workspace, q: &Joints) -> Result<&'w Mat6> {
    let m = model(robot)?;
    angles(m, ws, q);
    // Composite bodies, flange inwards.
    let last = &m.bodies[DOF - 1];
    ws.c_mass[DOF - 1] = last.mass;
    ws.c_first[DOF - 1] = last.first_moment;
    ws.c_inertia[DOF - 1] = last.inertia;
    for i in (0..DOF - 1).rev() {
        let jc = &m.joints[i + 1];
        let r = rotation(jc, ws.sin[i + 1], ws.cos[i + 1]);
        let (mc, hc, ic) = (ws.c_mass[i + 1], ws.c_first[i + 1], ws.c_inertia[i + 1]);
        let p = jc.p;
        let rh = r * hc;
        // Inertia about the parent origin of a body with first moment R h about a point at p:
        // R I Rᵀ + 2 (p . R h) 1 - R h pᵀ - p (R h)ᵀ + m (|p|² 1 - p pᵀ).
        let moved = r * ic * r.transpose() + Mat3::identity() * (2.0 * p.dot(&rh) + mc * p.dot(&p))
            - rh * p.transpose()
            - p * rh.transpose()
            - p * p.transpose() * mc;
        let b = &m.bodies[i];
        ws.c_mass[i] = b.mass + mc;
        ws.c_first[i] = b.first_moment + rh + p * mc;
        ws.c_inertia[i] = b.inertia + moved;
    }
    for i in 0..DOF {
        let h = ws.c_first[i];
        // Unit acceleration about z: linear force z x h, moment Ibar z.
        let mut f = Vec3::new(-h.y, h.x, 0.0);
        let mut n: Vec3 = ws.c_inertia[i].column(2).into();
        ws.mass[(i, i)] = n.z;
        for j in (0..i).rev() {
            let jc = &m.joints[j + 1];
            let (s, c) = (ws.sin[j + 1], ws.cos[j + 1]);
            f = to_parent(jc, s, c, &f);
            n = to_parent(jc, s, c, &n) + jc.p.cross(&f);
            ws.mass[(j, i)] = n.z;
            ws.mass[(i, j)] = n.z;
        }
    }
    Ok(&ws.mass)
}

/// Kinetic energy `T = 1/2 qdᵀ M(q) qd` [J], summed link by link from the link velocities
/// (`1/2 m v.v + v.(w x h) + 1/2 w.Ibar w` with `v` the velocity of the frame origin).
///
/// # Errors
/// As [`rnea`].
pub fn kinetic_energy(robot: &Robot, ws: &mut Workspace, q: &Joints, qd: &Joints) -> Result<Real> {
    let m = model(robot)?;
    angles(m, ws, q);
    let mut v_p = Vec3::zeros();
    let mut w_p = Vec3::zeros();
    let mut energy = 0.0;
    for i in 0..DOF {
        let j = &m.joints[i];
        let (s, c) = (ws.sin[i], ws.cos[i]);
        let v = to_child(j, s, c, &(v_p + w_p.cross(&j.p)));
        let mut w = to_child(j, s, c, &w_p);
        w.z += qd[i];
        let b = &m.bodies[i];
        energy += 0.5 * b.mass * v.dot(&v)
            + v.dot(&w.cross(&b.first_moment))
            + 0.5 * w.dot(&(b.inertia * w));
        (v_p, w_p) = (v, w);
    }
    Ok(energy)
}

/// Each body's first moment `m c` in the base frame and its mass, link by link (payload in link 6).
fn first_moments(m: &RigidModel, ws: &mut Workspace, q: &Joints) -> [(Real, Vec3); DOF] {
    angles(m, ws, q);
    let mut r_w = *m.base.rotation.to_rotation_matrix().matrix();
    let mut p_w = m.base.translation.vector;
    let mut out = [(0.0, Vec3::zeros()); DOF];
    for i in 0..DOF {
        let j = &m.joints[i];
        p_w += r_w * j.p;
        r_w *= rotation(j, ws.sin[i], ws.cos[i]);
        let b = &m.bodies[i];
        out[i] = (b.mass, p_w * b.mass + r_w * b.first_moment);
    }
    out
}

/// Potential energy in the gravity field, `V = -sum_i m_i g . c_i` [J], zero at the base origin (the
/// convention of Pinocchio's `computePotentialEnergy`).
///
/// # Errors
/// As [`rnea`].
pub fn potential_energy(robot: &Robot, ws: &mut Workspace, q: &Joints) -> Result<Real> {
    let m = model(robot)?;
    // First moments are in the base frame, so gravity is too.
    let g = robot.dynamics().gravity;
    Ok(first_moments(m, ws, q).iter().map(|(_, h)| -g.dot(h)).sum())
}

/// Mass and centre of mass of the moving arm (links 1..6 and the payload) at `q`, base frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CenterOfMass {
    /// Total moving mass [kg].
    pub mass: Real,
    /// Combined centre of mass [m]; the base origin when the mass is zero.
    pub com: Vec3,
    /// Centre of mass of each link [m] (link 6 with the payload); the link origin for a massless link.
    pub links: [Vec3; DOF],
}

/// The centre of mass of the arm at `q` [rad], in the base frame.
///
/// # Errors
/// As [`rnea`].
pub fn center_of_mass(robot: &Robot, q: &Joints) -> Result<CenterOfMass> {
    let m = model(robot)?;
    let mut ws = Workspace::new();
    let moments = first_moments(m, &mut ws, q);
    let mut total = 0.0;
    let mut sum = Vec3::zeros();
    let mut links = [Vec3::zeros(); DOF];
    // Link origins, for massless links.
    let frames = robot.link_frames(q);
    for i in 0..DOF {
        let (mass, h) = moments[i];
        total += mass;
        sum += h;
        links[i] = if mass > 0.0 {
            h / mass
        } else {
            frames.links[i].translation.vector
        };
    }
    Ok(CenterOfMass {
        mass: total,
        com: if total > 0.0 {
            sum / total
        } else {
            Vec3::zeros()
        },
        links,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_quarter_twists_are_the_general_rotation_with_exact_zeros_and_ones() {
        // Every class against the products it replaces, on values of both signs.
        let cases = [
            (1.0, 0.0, Quarter::Zero),
            (0.0, 1.0, Quarter::Plus90),
            (0.0, -1.0, Quarter::Minus90),
            (-1.0, 0.0, Quarter::Half),
        ];
        let v = Vec3::new(0.3, -1.7, 2.9);
        let (s, c) = (0.6, 0.8);
        for (ca, sa, quarter) in cases {
            let fast = JointPlacement {
                ca,
                sa,
                quarter,
                p: Vec3::zeros(),
                theta_offset: 0.0,
            };
            let general = JointPlacement {
                quarter: Quarter::General,
                ..fast
            };
            for w in [v, -v] {
                assert_eq!(
                    to_child(&fast, s, c, &w),
                    to_child(&general, s, c, &w),
                    "{quarter:?}"
                );
                assert_eq!(
                    to_parent(&fast, s, c, &w),
                    to_parent(&general, s, c, &w),
                    "{quarter:?}"
                );
                // And R_i is the matrix of both.
                let r = rotation(&fast, s, c);
                assert!((r * w - to_parent(&fast, s, c, &w)).amax() < 1e-15);
                assert!((r.transpose() * w - to_child(&fast, s, c, &w)).amax() < 1e-15);
            }
        }
    }
}
