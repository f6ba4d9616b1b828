//! The limits along the path as rows in `(u, x) = (sdd, sd²)`, normalised by their limit.
//!
//! With `qd = q' sd`, `qdd = q' u + q'' x` and the RNEA split `tau = a u + b x + c` (`a = M q'`,
//! `b = M q'' + C(q, q') q'`, `c = g`), at one path parameter:
//! - first order (bounds on x): `(q'_j / v_j)² x <= 1`, and `(|p'| / v_tcp)² x <= 1` for the TCP;
//! - second order (two-sided): `alpha u + beta x + gamma` in `[-1, 1]` for the acceleration and the
//!   torque of each joint;
//! - third order: `qddd = sd (q' w + 3 q'' u + q''' x)` with `w = du/ds`, so `|sd (j1 w + j2 u + j3 x)|
//!   <= 1` with `j = (q', 3 q'', q''') / J`.
//!
//! Rows of absent limits are zero and so always hold.

use crate::dynamics::{Workspace, rnea};
use crate::error::{Error, Result};
use crate::math::{DOF, Joints, Real};
use crate::robot::Robot;
use crate::timing::joint_path::{JointPath, JointPathPoint};
use crate::timing::topp::SpeedCap;

use super::{LimitKind, Limits};

/// First-order rows: six joint velocities and the TCP speed.
pub(crate) const NV: usize = DOF + 1;
/// Second-order rows: six joint accelerations, then six joint torques.
pub(crate) const N2: usize = 2 * DOF;
/// Third-order rows: six joint jerks.
pub(crate) const NJ: usize = DOF;
/// All rows, in the order velocity, TCP, acceleration, torque, jerk (the margin layout).
pub(crate) const NROWS: usize = NV + N2 + NJ;

/// Which limit a row index of [`NROWS`] stands for, with the joint (1-based) where there is one.
pub(crate) fn row_kind(k: usize) -> (LimitKind, Option<usize>) {
    match k {
        k if k < DOF => (LimitKind::Velocity, Some(k + 1)),
        k if k == DOF => (LimitKind::TcpSpeed, None),
        k if k < NV + DOF => (LimitKind::Acceleration, Some(k - NV + 1)),
        k if k < NV + N2 => (LimitKind::Torque, Some(k - NV - DOF + 1)),
        k => (LimitKind::Jerk, Some(k - NV - N2 + 1)),
    }
}

/// The rows at one path parameter.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Rows {
    /// First order: `xb[k] x <= 1`.
    pub xb: [Real; NV],
    /// Second order: `a[k] u + b[k] x + c[k]` in `[-1, 1]`.
    pub a: [Real; N2],
    pub b: [Real; N2],
    pub c: [Real; N2],
    /// Third order: `|sd (j[k][0] w + j[k][1] u + j[k][2] x)| <= 1`.
    pub j: [[Real; 3]; NJ],
}

impl Rows {
    /// The largest x the first-order rows allow, each tightened by its margin (`m[k]`, the normalised
    /// bound is `1 - m[k]`).
    #[inline]
    pub fn x_max(&self, margins: Option<&[Real; NROWS]>) -> Real {
        let mut x = Real::INFINITY;
        for k in 0..NV {
            let m = margins.map_or(0.0, |m| m[k]);
            if self.xb[k] > 0.0 {
                x = x.min((1.0 - m).max(0.0) / self.xb[k]);
            }
        }
        x
    }
}

/// Evaluates the rows of a path under a set of limits.
#[derive(Debug)]
pub(crate) struct Evaluator<'a> {
    pub path: &'a dyn JointPath,
    robot: Option<&'a Robot>,
    inv_v: Joints,
    inv_a: Option<Joints>,
    inv_j: Option<Joints>,
    inv_tau: Option<Joints>,
    inv_tcp: Option<Real>,
    cap: Option<&'a dyn SpeedCap>,
    ws: Workspace,
}

impl<'a> Evaluator<'a> {
    /// Checks the limits against what they need (a robot with inertia for torques, a robot for the
    /// TCP speed) and keeps their reciprocals.
    pub fn new(path: &'a dyn JointPath, robot: Option<&'a Robot>, limits: &Limits) -> Result<Self> {
        let inv = |v: &Joints| v.map(|x| 1.0 / x);
        if limits.tau_max.is_some() {
            match robot {
                Some(r) if r.has_inertia() => {}
                Some(_) => {
                    return Err(Error::invalid(
                        "limits.tau_max",
                        "torque limits need a robot with inertial data",
                    ));
                }
                None => {
                    return Err(Error::invalid(
                        "limits.tau_max",
                        "torque limits need a robot (its RNEA)",
                    ));
                }
            }
        }
        if limits.tcp_speed_max.is_some() && robot.is_none() {
            return Err(Error::invalid(
                "limits.tcp_speed_max",
                "a TCP speed limit needs a robot (its Jacobian)",
            ));
        }
        Ok(Evaluator {
            path,
            robot,
            inv_v: inv(&limits.qd_max),
            inv_a: limits.qdd_max.as_ref().map(inv),
            inv_j: limits.qddd_max.as_ref().map(inv),
            inv_tau: limits.tau_max.as_ref().map(inv),
            inv_tcp: limits.tcp_speed_max.map(|v| 1.0 / v),
            cap: None,
            ws: Workspace::new(),
        })
    }

    /// With a TCP speed cap that varies along the path, below `limits.tcp_speed_max` (which must be
    /// set): the TCP row at `s` is the tighter of the two.
    pub fn with_cap(mut self, cap: Option<&'a dyn SpeedCap>) -> Self {
        self.cap = cap;
        self
    }

    /// The inverse TCP speed limit at `s` [s/m], when there is one.
    #[inline]
    pub fn inv_tcp_at(&self, s: Real) -> Option<Real> {
        let inv = self.inv_tcp?;
        Some(match self.cap {
            Some(c) => inv.max(1.0 / c.max_speed(s)),
            None => inv,
        })
    }

    /// The path point and its rows at `s`.
    pub fn rows(&mut self, s: Real) -> (JointPathPoint, Rows) {
        let p = self.path.eval(s);
        let r = self.rows_of(s, &p);
        (p, r)
    }

    /// The rows at a path point, at parameter `s`.
    pub fn rows_of(&mut self, s: Real, p: &JointPathPoint) -> Rows {
        let mut r = Rows::default();
        for j in 0..DOF {
            let v = p.d1[j] * self.inv_v[j];
            r.xb[j] = v * v;
        }
        if let (Some(inv), Some(robot)) = (self.inv_tcp_at(s), self.robot) {
            let jac = robot.jacobian(&p.q);
            let pd = jac.fixed_rows::<3>(0) * p.d1;
            r.xb[DOF] = pd.norm_squared() * inv * inv;
        }
        if let Some(inv) = &self.inv_a {
            for j in 0..DOF {
                r.a[j] = p.d1[j] * inv[j];
                r.b[j] = p.d2[j] * inv[j];
            }
        }
        if let (Some(inv), Some(robot)) = (&self.inv_tau, self.robot) {
            // The robot was checked for inertia at construction, so the RNEA cannot fail here.
            let z = Joints::zeros();
            let g = rnea(robot, &mut self.ws, &p.q, &z, &z).map_or(z, |t| *t);
            let a = rnea(robot, &mut self.ws, &p.q, &z, &p.d1).map_or(z, |t| *t) - g;
            let b = rnea(robot, &mut self.ws, &p.q, &p.d1, &p.d2).map_or(z, |t| *t) - g;
            for j in 0..DOF {
                r.a[DOF + j] = a[j] * inv[j];
                r.b[DOF + j] = b[j] * inv[j];
                r.c[DOF + j] = g[j] * inv[j];
            }
        }
        if let Some(inv) = &self.inv_j {
            for j in 0..NJ {
                r.j[j] = [p.d1[j] * inv[j], 3.0 * p.d2[j] * inv[j], p.d3[j] * inv[j]];
            }
        }
        r
    }

    /// The first-order rows and `(alpha, beta, gamma)` of the `active` second-order rows at a path
    /// point, appended to `out` (the compact form of [`Evaluator::rows_of`] the interior checks use).
    pub fn compact_into(
        &mut self,
        s: Real,
        p: &JointPathPoint,
        active: &[usize],
        out: &mut Vec<Real>,
    ) {
        let mut xb = [0.0; NV];
        for j in 0..DOF {
            let v = p.d1[j] * self.inv_v[j];
            xb[j] = v * v;
        }
        if let (Some(inv), Some(robot)) = (self.inv_tcp_at(s), self.robot) {
            let pd = robot.jacobian(&p.q).fixed_rows::<3>(0) * p.d1;
            xb[DOF] = pd.norm_squared() * inv * inv;
        }
        out.extend_from_slice(&xb);
        let torque = active.iter().any(|&k| k >= DOF);
        if torque {
            let r = self.rows_of(s, p);
            for &k in active {
                out.extend_from_slice(&[r.a[k], r.b[k], r.c[k]]);
            }
            return;
        }
        if let Some(inv) = &self.inv_a {
            for &k in active {
                out.extend_from_slice(&[p.d1[k] * inv[k], p.d2[k] * inv[k], 0.0]);
            }
        }
    }

    /// Rigid-body torques at a joint state [N m] (for the certificate), or `None` without torque
    /// limits.
    pub fn torque(&mut self, q: &Joints, qd: &Joints, qdd: &Joints) -> Option<Joints> {
        self.inv_tau?;
        let robot = self.robot?;
        rnea(robot, &mut self.ws, q, qd, qdd).ok().copied()
    }

    /// The TCP speed [m/s] at a joint state at parameter `s` and its limit there [m/s], or `None`
    /// without a TCP limit.
    pub fn tcp_speed(&self, s: Real, q: &Joints, qd: &Joints) -> Option<(Real, Real)> {
        let inv = self.inv_tcp_at(s)?;
        let robot = self.robot?;
        Some((
            (robot.jacobian(q).fixed_rows::<3>(0) * qd).norm(),
            1.0 / inv,
        ))
    }
}
