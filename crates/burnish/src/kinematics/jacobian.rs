//! The geometric Jacobian at the TCP and its time derivative (the paper's Eq. 15-19).
//!
//! Columns: joint `i` turns about the unit axis `z_i` through the point `o_i`; its column is
//! `[z_i x (p - o_i); z_i]`, with `p` the TCP position. Rows: `vx vy vz wx wy wz` in the base frame.
//!
//! The time derivative is analytic. Axis `z_i` is carried by the links before joint `i`, whose angular
//! velocity is `w_{i-1} = sum_{j<i} qd_j z_j`, so `dz_i/dt = w_{i-1} x z_i`, and with `r_i = p - o_i`,
//! `dr_i/dt = w_{i-1} x r_i + sum_{j>=i} qd_j z_j x r_j`. Both sums run along the chain once.

use crate::math::{DOF, Joints, Mat6, Real, Spatial, Vec3};
use crate::robot::Robot;

/// The geometric Jacobian and the bias acceleration at one state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JacobianState {
    /// Geometric Jacobian at the TCP in the base frame (rows vx vy vz wx wy wz).
    pub jacobian: Mat6,
    /// `Jd(q, qd) qd`: the TCP's linear [m/s²] and angular [rad/s²] acceleration when qdd = 0.
    pub bias: Spatial,
}

impl Robot {
    /// The geometric 6x6 Jacobian at the TCP in the base frame (rows vx vy vz wx wy wz) [m/rad, -].
    ///
    /// # Example
    /// ```
    /// use burnish::{Robot, Joints};
    /// let robot = Robot::irb120();
    /// let q = Joints::from([0.1, 0.2, 0.3, 0.4, 0.5, 0.6]);
    /// let j = robot.jacobian(&q);
    /// // Joint 1 turns about the base z axis.
    /// assert!((j[(5, 0)] - 1.0).abs() < 1e-12);
    /// ```
    #[inline]
    pub fn jacobian(&self, q: &Joints) -> Mat6 {
        let (axes, points, tool) = self.axes_and_tool(q);
        jacobian_from_axes(&axes, &points, &tool.p)
    }

    /// The Jacobian and the bias term `Jd(q, qd) qd` in one pass along the chain (analytic, no finite
    /// differences): what Eq. 19 needs, `qdd = J^-1 (xdd - Jd qd)`.
    #[inline]
    pub fn jacobian_and_bias(&self, q: &Joints, qd: &Joints) -> JacobianState {
        let (axes, points, tool) = self.axes_and_tool(q);
        JacobianState {
            jacobian: jacobian_from_axes(&axes, &points, &tool.p),
            bias: bias_from_axes(&axes, &points, &tool.p, qd),
        }
    }

    /// The bias term `Jd(q, qd) qd` alone: the TCP's linear [m/s²] and angular [rad/s²] acceleration
    /// when qdd = 0.
    #[inline]
    pub fn jacobian_bias(&self, q: &Joints, qd: &Joints) -> Spatial {
        let (axes, points, tool) = self.axes_and_tool(q);
        bias_from_axes(&axes, &points, &tool.p, qd)
    }

    /// The time derivative of the geometric Jacobian, `dJ/dt` at (q, qd) [m/s, 1/s].
    pub fn jacobian_dot(&self, q: &Joints, qd: &Joints) -> Mat6 {
        let (axes, points, tool) = self.axes_and_tool(q);
        let mut jd = Mat6::zeros();
        walk_dot(&axes, &points, &tool.p, qd, |i, lin_dot, zdot| {
            jd.fixed_view_mut::<3, 1>(0, i).copy_from(lin_dot);
            jd.fixed_view_mut::<3, 1>(3, i).copy_from(zdot);
        });
        jd
    }

    /// Yoshikawa's manipulability `sqrt(det(J J^T))`, which for a square Jacobian is `|det J|` [m³].
    pub fn manipulability(&self, q: &Joints) -> Real {
        self.jacobian(q).determinant().abs()
    }

    /// The 2-norm condition number of the Jacobian, `sigma_max / sigma_min` (SI units: metres and
    /// radians), infinite at a singularity.
    pub fn condition_number(&self, q: &Joints) -> Real {
        condition_number(&self.jacobian(q))
    }
}

/// The 2-norm condition number of a 6x6 matrix (`sigma_max / sigma_min`, infinite when singular).
pub fn condition_number(j: &Mat6) -> Real {
    let sv = j.singular_values();
    let (max, min) = sv.iter().fold((0.0 as Real, Real::INFINITY), |(a, b), &s| {
        (a.max(s), b.min(s))
    });
    if min == 0.0 {
        Real::INFINITY
    } else {
        max / min
    }
}

/// Jacobian columns `[z_i x (p - o_i); z_i]` from the joint axes, points on them and the TCP position.
#[inline(always)]
pub(crate) fn jacobian_from_axes(axes: &[Vec3; DOF], points: &[Vec3; DOF], p: &Vec3) -> Mat6 {
    let mut j = Mat6::zeros();
    for i in 0..DOF {
        let lin = axes[i].cross(&(p - points[i]));
        j.fixed_view_mut::<3, 1>(0, i).copy_from(&lin);
        j.fixed_view_mut::<3, 1>(3, i).copy_from(&axes[i]);
    }
    j
}

/// Calls `column(i, d/dt(z_i x r_i), d/dt(z_i))` for each column of `dJ/dt`.
#[inline(always)]
fn walk_dot<F: FnMut(usize, &Vec3, &Vec3)>(
    axes: &[Vec3; DOF],
    points: &[Vec3; DOF],
    p: &Vec3,
    qd: &Joints,
    mut column: F,
) {
    let mut r = [Vec3::zeros(); DOF];
    let mut lin = [Vec3::zeros(); DOF];
    for i in 0..DOF {
        r[i] = p - points[i];
        lin[i] = axes[i].cross(&r[i]);
    }
    // Suffix sums S_i = sum_{j>=i} qd_j z_j x r_j: the part of dr_i/dt from joints i..6.
    let mut suffix = [Vec3::zeros(); DOF + 1];
    for i in (0..DOF).rev() {
        suffix[i] = suffix[i + 1] + lin[i] * qd[i];
    }
    let mut w = Vec3::zeros();
    for i in 0..DOF {
        let z = &axes[i];
        let zdot = w.cross(z);
        let rdot = w.cross(&r[i]) + suffix[i];
        let lin_dot = zdot.cross(&r[i]) + z.cross(&rdot);
        column(i, &lin_dot, &zdot);
        w += z * qd[i];
    }
}

/// `Jd(q, qd) qd` from the joint axes, points on them and the TCP position.
#[inline(always)]
pub(crate) fn bias_from_axes(
    axes: &[Vec3; DOF],
    points: &[Vec3; DOF],
    p: &Vec3,
    qd: &Joints,
) -> Spatial {
    let mut lin = Vec3::zeros();
    let mut ang = Vec3::zeros();
    walk_dot(axes, points, p, qd, |i, lin_dot, zdot| {
        lin += lin_dot * qd[i];
        ang += zdot * qd[i];
    });
    Spatial::new(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z)
}
