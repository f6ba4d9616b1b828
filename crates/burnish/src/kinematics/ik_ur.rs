//! Analytic inverse kinematics for arms whose axes 2, 3 and 4 are parallel and whose axes 5 and 6
//! intersect (Universal Robots UR3e/5e/10e/16e and their kin): up to 8 solutions.
//!
//! Like the subproblem solver of [`crate::kinematics::ik_analytic`], it reads the joint axes `h_i` and
//! points `p_i` of the zero configuration, so it does not depend on a table convention (the
//! decomposition follows Hawkins' `ur_kinematics` in geometric form; Lynch and Park, *Modern Robotics*,
//! sec. 6.1, for the product of exponentials `T = e1 ... e6 M`):
//!
//! 1. **q1** (up to 2): rotations about the parallel axes keep the component along them, `k`, so the
//!    point `c` where axes 5 and 6 meet (fixed in the TCP frame) satisfies
//!    `k . R(h1, -q1)(c - p1) = k . (c0 - p1)`.
//! 2. **q5** (up to 2): likewise for axis 6's direction: `k . R(h5, q5) h6 = k . R(h1, -q1) z6`.
//! 3. **q6** (1): `R(h6, q6) (M^T k) = R(h5, -q5) k` with `M = R1^T R R_home^T = R(k, q2+q3+q4) R5 R6`;
//!    at the wrist singularity (axis 6 parallel to `k`) q6 keeps the seed (or 0).
//! 4. **q2 + q3 + q4** (1) from `M`; **q3** (up to 2) by the law of cosines and **q2** (1) from the point
//!    of axis 4, which joints 2 and 3 alone move: `e2 e3 p4 = e1^-1 T M^-1 e6^-1 e5^-1 p4`; then q4.

use crate::error::{Error, Result};
use crate::kinematics::forward::Kinematics;
use crate::kinematics::ik::{IkSolutions, IkSolver, MAX_SOLUTIONS, NoSolution, SolverKind};
use crate::kinematics::ik_analytic::{
    DEGENERATE_TOL, FAR_M, NEAR_DOUBLE_ROOT, NOT_PARALLEL_MIN, PARALLEL_TOL, harmonic_roots, sp1,
    stable_norm,
};
use crate::math::{
    DOF, GEOMETRY_TOL, Joints, Mat3, Pose, Real, Vec3, atan2_slice, rotate_vector, rotation_about,
    sin_cos,
};

/// Batch lanes: q1 of each shoulder root (2), q5 and q6 of each wrist root (2 x 4), and q2, q3, q4 of
/// each candidate (3 x 8). Each angle is computed once, however many candidates share it.
const LANES: usize = 2 + 2 * 4 + 3 * MAX_SOLUTIONS;
use crate::robot::JointLimit;

/// The UR-class solver for one robot: its zero-configuration geometry and its joint ranges.
#[derive(Debug, Clone)]
pub(crate) struct UrSolver {
    h: [Vec3; DOF],
    p: [Vec3; DOF],
    /// The common direction of axes 2-4 (= h2).
    k: Vec3,
    /// `h3 . k`, `h4 . k`: +1 or -1.
    sigma3: Real,
    sigma4: Real,
    /// The meeting point of axes 5 and 6, and axis 6's direction, in the TCP frame.
    c_in_tool: Vec3,
    u6_in_tool: Vec3,
    /// The TCP pose at q = 0: rotation transposed, position.
    r_home_t: Mat3,
    p_home: Vec3,
    /// `k . (c0 - p1)`.
    lateral: Real,
    /// Elbow chain normal to k: axis 2 -> axis 3 (`a`), axis 3 -> axis 4 (`b`).
    a: Vec3,
    b: Vec3,
    a2_plus_b2: Real,
    ab: Real,
    h3_cross_b: Vec3,
    a3: Real,
    b3: Real,
    /// q5 as `A cos + B sin = t - C0`.
    q5_a: Real,
    q5_b: Real,
    q5_c0: Real,
    /// A unit vector normal to k (for q2 + q3 + q4).
    x_perp: Vec3,
    limits: [JointLimit; DOF],
}

impl UrSolver {
    /// The solver for the kernel `kin` and the ranges `limits`.
    ///
    /// # Errors
    /// [`Error::Structure`] naming the axes that break the structure.
    pub(crate) fn new(kin: &Kinematics, limits: &[JointLimit; DOF]) -> Result<UrSolver> {
        let (axes, points, tool) = kin.axes_and_tool(&Joints::zeros());
        let h = axes.map(|a| a.normalize());
        let p = points;
        let structure = |reason: String| Error::Structure { reason };
        let scale = p.iter().map(|x| x.norm()).fold(1.0, Real::max);
        let pos_tol = GEOMETRY_TOL * scale;
        let k = h[1];
        if h[0].cross(&k).norm() < NOT_PARALLEL_MIN {
            return Err(structure("axes 1 and 2 are parallel".into()));
        }
        for i in [2, 3] {
            let s = h[i].cross(&k).norm();
            if s > PARALLEL_TOL {
                return Err(structure(format!(
                    "axes 2 and {} are not parallel (angle {:.6} deg); the UR solver needs axes 2, 3 \
                     and 4 parallel",
                    i + 1,
                    s.asin().to_degrees()
                )));
            }
        }
        if h[4].cross(&k).norm() < NOT_PARALLEL_MIN {
            return Err(structure("axis 5 is parallel to axes 2-4".into()));
        }
        if h[4].cross(&h[5]).norm() < NOT_PARALLEL_MIN {
            return Err(structure("axes 5 and 6 are parallel".into()));
        }
        // Closest points of axes 5 and 6.
        let k56 = h[4].dot(&h[5]);
        let w0 = p[4] - p[5];
        let (d, e) = (h[4].dot(&w0), h[5].dot(&w0));
        let den = 1.0 - k56 * k56;
        let s = (k56 * e - d) / den;
        let t = (e - k56 * d) / den;
        let on5 = p[4] + h[4] * s;
        let on6 = p[5] + h[5] * t;
        let gap = (on5 - on6).norm();
        if gap > pos_tol {
            return Err(structure(format!(
                "axes 5 and 6 do not intersect (they pass {:.6} mm apart)",
                gap * 1e3
            )));
        }
        let c0 = (on5 + on6) * 0.5;
        let perp = |x: Vec3| x - k * k.dot(&x);
        let a = perp(p[2] - p[1]);
        let b = perp(p[3] - p[2]);
        if a.norm() < pos_tol {
            return Err(structure("axes 2 and 3 coincide".into()));
        }
        if b.norm() < pos_tol {
            return Err(structure("axes 3 and 4 coincide".into()));
        }
        let r_home = tool.rotation();
        let (h5, h6) = (h[4], h[5]);
        let k5 = k.dot(&h5);
        let helper = if k.x.abs() < 0.9 {
            Vec3::x()
        } else {
            Vec3::y()
        };
        Ok(UrSolver {
            h,
            p,
            k,
            sigma3: h[2].dot(&k).signum(),
            sigma4: h[3].dot(&k).signum(),
            c_in_tool: r_home.transpose() * (c0 - tool.p),
            u6_in_tool: r_home.transpose() * h6,
            r_home_t: r_home.transpose(),
            p_home: tool.p,
            lateral: k.dot(&(c0 - p[0])),
            a,
            b,
            a2_plus_b2: a.norm_squared() + b.norm_squared(),
            ab: a.norm() * b.norm(),
            h3_cross_b: h[2].cross(&b),
            a3: a.dot(&b),
            b3: a.dot(&h[2].cross(&b)),
            q5_a: k.dot(&h6) - k5 * h5.dot(&h6),
            q5_b: k.dot(&h5.cross(&h6)),
            q5_c0: k5 * h5.dot(&h6),
            x_perp: k.cross(&helper).normalize(),
            limits: *limits,
        })
    }
}

impl IkSolver for UrSolver {
    fn kind(&self) -> SolverKind {
        SolverKind::Ur
    }

    fn solve(&self, pose: &Pose, seed: Option<&Joints>) -> IkSolutions {
        let mut out = IkSolutions::EMPTY;
        let (h, p, k) = (&self.h, &self.p, &self.k);
        let rt = *pose.rotation.to_rotation_matrix().matrix();
        let pt = pose.translation.vector;
        if !(rt.iter().all(|x| x.is_finite()) && pt.iter().all(|x| x.is_finite())) {
            out.none = Some(NoSolution::NonFinite);
            return out;
        }
        if !(pt.amax() < FAR_M) {
            let (na, nb) = (self.a.norm(), self.b.norm());
            out.none = Some(NoSolution::OutOfReach {
                distance_m: stable_norm(&(pt - p[1])),
                min_m: (na - nb).abs(),
                max_m: na + nb,
            });
            return out;
        }
        let seed_or_zero = |i: usize| seed.map_or(0.0, |s| s[i]);
        let c = pt + rt * self.c_in_tool;
        let z6 = rt * self.u6_in_tool;
        let g_rot = rt * self.r_home_t;

        // q1.
        let v = c - p[0];
        let v_par = h[0] * h[0].dot(&v);
        let v_perp = v - v_par;
        let a1 = k.dot(&v_perp);
        let b1 = k.dot(&h[0].cross(&v));
        let c1 = self.lateral - k.dot(&v_par);
        let rho1 = (a1 * a1 + b1 * b1).sqrt();
        let mut q1_roots = [(1.0, 0.0); 2];
        let n1;
        let mut near_double = false;
        if rho1 < DEGENERATE_TOL {
            if c1.abs() > GEOMETRY_TOL {
                out.none = Some(NoSolution::LateralOffset {
                    offset_m: self.lateral,
                    max_m: rho1,
                });
                return out;
            }
            let (s, c) = sin_cos(seed_or_zero(0));
            q1_roots[0] = (c, s);
            n1 = 1;
        } else {
            match harmonic_roots(a1, b1, c1, rho1) {
                Ok((r, n)) => {
                    q1_roots = [(r[0].0, -r[0].1), (r[1].0, -r[1].1)];
                    n1 = n;
                    near_double |=
                        (r[0].1 - r[1].1).abs() + (r[0].0 - r[1].0).abs() < NEAR_DOUBLE_ROOT;
                }
                Err(_) => {
                    // Inside the shoulder cylinder: the lateral offset cannot be reached.
                    out.none = Some(NoSolution::LateralOffset {
                        offset_m: self.lateral,
                        max_m: rho1,
                    });
                    return out;
                }
            }
        }

        let limits = &self.limits;
        let mut reason: Option<NoSolution> = None;
        let mut out_of_range: Option<(usize, Real)> = None;
        let mut candidates = 0usize;
        let rho5 = (self.q5_a * self.q5_a + self.q5_b * self.q5_b).sqrt();
        // (sin, cos) lanes, turned into angles at the end; per candidate the lanes of its q1, of its
        // (q5, q6) and of its (q2, q3, q4).
        let mut ys = [0.0; LANES];
        let mut xs = [1.0; LANES];
        let mut lanes = 0usize;
        let mut cands = [(0usize, 0usize, 0usize); MAX_SOLUTIONS];
        let mut n = 0usize;
        for &(cq1, sq1) in &q1_roots[..n1] {
            let lane1 = lanes;
            (ys[lanes], xs[lanes]) = (sq1, cq1);
            lanes += 1;
            let r1t = rotation_about(&h[0], cq1, -sq1);
            let t5 = k.dot(&(r1t * z6)) - self.q5_c0;
            let (q5_roots, n5) = match harmonic_roots(self.q5_a, self.q5_b, t5, rho5) {
                Ok(r) => {
                    let [(c5a, s5a), (c5b, s5b)] = r.0;
                    near_double |= (c5a - c5b).abs() + (s5a - s5b).abs() < NEAR_DOUBLE_ROOT;
                    r
                }
                Err(_) => {
                    reason.get_or_insert(NoSolution::Orientation);
                    continue;
                }
            };
            let m = r1t * g_rot;
            let mtk = m.transpose() * k;
            for &(c5, s5) in &q5_roots[..n5] {
                let to = rotate_vector(&h[4], c5, -s5, k);
                let (c6, s6) = match sp1(&h[5], &mtk, &to) {
                    Some(cs) => cs,
                    None => {
                        // Wrist singularity: axis 6 along k; q6 keeps the seed.
                        let (s, c) = sin_cos(seed_or_zero(5));
                        (c, s)
                    }
                };
                let y = rotate_vector(&h[5], c6, -s6, &rotate_vector(&h[4], c5, -s5, &self.x_perp));
                let Some((c234, s234)) = sp1(k, &self.x_perp, &(m * y)) else {
                    reason.get_or_insert(NoSolution::Orientation);
                    continue;
                };
                let lane5 = lanes;
                ys[lanes..lanes + 2].copy_from_slice(&[s5, s6]);
                xs[lanes..lanes + 2].copy_from_slice(&[c5, c6]);
                lanes += 2;
                // The point of axis 4, which only joints 2 and 3 move.
                let y = p[4] + rotate_vector(&h[4], c5, -s5, &(p[3] - p[4]));
                let y = p[5] + rotate_vector(&h[5], c6, -s6, &(y - p[5]));
                let g = g_rot * (y - self.p_home) + pt;
                let t4 = p[0] + r1t * (g - p[0]);
                let u = t4 - p[1];
                let u_perp = u - k * k.dot(&u);
                let dist_sq = u_perp.norm_squared();
                let c3 = 0.5 * (dist_sq - self.a2_plus_b2);
                let (q3_roots, n3) = match harmonic_roots(self.a3, self.b3, c3, self.ab) {
                    Ok(r) => {
                        let [(c3a, s3a), (c3b, s3b)] = r.0;
                        near_double |= (c3a - c3b).abs() + (s3a - s3b).abs() < NEAR_DOUBLE_ROOT;
                        r
                    }
                    Err(_) => {
                        let (na, nb) = (self.a.norm(), self.b.norm());
                        reason.get_or_insert(NoSolution::OutOfReach {
                            distance_m: dist_sq.sqrt(),
                            min_m: (na - nb).abs(),
                            max_m: na + nb,
                        });
                        continue;
                    }
                };
                for &(cq3, sq3) in &q3_roots[..n3] {
                    let elbow = self.a + self.b * cq3 + self.h3_cross_b * sq3;
                    let (cq2, sq2) = sp1(k, &elbow, &u_perp).unwrap_or_else(|| {
                        let (s, c) = sin_cos(seed_or_zero(1));
                        (c, s)
                    });
                    // q4 = sigma4 (q234 - q2 - sigma3 q3) as a product of unit complex numbers.
                    let (c23, s23) = (
                        cq2 * cq3 - self.sigma3 * sq2 * sq3,
                        sq2 * cq3 + self.sigma3 * cq2 * sq3,
                    );
                    let (c4, s4) = (
                        c234 * c23 + s234 * s23,
                        self.sigma4 * (s234 * c23 - c234 * s23),
                    );
                    if n < MAX_SOLUTIONS {
                        ys[lanes..lanes + 3].copy_from_slice(&[sq2, sq3, s4]);
                        xs[lanes..lanes + 3].copy_from_slice(&[cq2, cq3, c4]);
                        cands[n] = (lane1, lane5, lanes);
                        lanes += 3;
                        n += 1;
                    }
                }
            }
        }
        // All angles in one vectorised batch.
        let mut raw = [0.0; LANES];
        atan2_slice(&ys[..lanes], &xs[..lanes], &mut raw[..lanes]);
        candidates += n;
        for &(l1, l5, l2) in &cands[..n] {
            out.push_in_range(
                Joints::zeros(),
                0,
                &[
                    raw[l1],
                    raw[l2],
                    raw[l2 + 1],
                    raw[l2 + 2],
                    raw[l5],
                    raw[l5 + 1],
                ],
                limits,
                seed,
                near_double,
                &mut out_of_range,
            );
        }
        out.finish(candidates, out_of_range, reason);
        out
    }
}
