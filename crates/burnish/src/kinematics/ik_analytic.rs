//! Analytic inverse kinematics for arms with parallel shoulder and elbow axes and a spherical wrist
//! (the IRB120's structure): the paper's Eq. 3-8, rebuilt so that it is exact at every branch and
//! defined at the singularities.
//!
//! The solver does not hard-code one robot. At load it reads the joint axes `h_i` and points `p_i` of
//! the table's zero configuration (q = 0), checks the structure, and finds the wrist centre `c0` where
//! axes 4, 5 and 6 meet. A pose is then solved with four geometric subproblems (product of exponentials,
//! `R(q) = R(h1,q1)...R(h6,q6) R_home`):
//!
//! 1. **q1** (up to 2): the wrist centre, turned back about axis 1, must lie in the plane of the
//!    shoulder-elbow chain (axes 2 and 3 are parallel, so that chain keeps the wrist centre's coordinate
//!    along `h2`): `h2 . R(h1,-q1)(c - p1) = h2 . (c0 - p1)`.
//! 2. **q3** (up to 2 per q1): the distance from axis 2 to the wrist centre, in the plane normal to `h2`,
//!    depends on q3 alone (law of cosines).
//! 3. **q2** (1): the angle that turns the elbow chain onto the wrist centre about `h2`.
//! 4. **q4, q5** (up to 2): `R(h4,q4) R(h5,q5) h6 = Rw h6` with `Rw = R123^T R R_home^T`, two rotations
//!    about intersecting axes (Paden-Kahan subproblem 2); then **q6** (1) turns a vector normal to `h6`
//!    into place.
//!
//! The rotation matrices are never formed: every subproblem yields the cosine and sine of its angle
//! directly, vectors are turned by Rodrigues' formula, and `atan2` runs once per output angle.
//!
//! Singularities. Shoulder (wrist centre on axis 1): q1 is taken from the seed (or 0). Wrist (axes 4 and
//! 6 aligned, `sin q5 = 0` on the IRB120): q4 is taken from the seed (or 0) and q6 takes the rest.
//! Elbow (arm stretched): the two q3 roots merge into one.

use crate::error::{Error, Result};
use crate::kinematics::forward::Kinematics;
use crate::kinematics::ik::{
    IkSolutions, IkSolver, MAX_SOLUTIONS, NoSolution, SolverKind, representative,
};
use crate::math::{
    DOF, GEOMETRY_TOL, Joints, Mat3, Pose, Real, Vec3, atan2_n, atan2_slice, rotate_vector,
    rotation_about,
};
use crate::robot::JointLimit;

/// Axes whose cross product is below this are parallel (structure check) [-].
pub(crate) const PARALLEL_TOL: Real = 1e-9;
/// Axes that must not be parallel need a cross product above this [-].
pub(crate) const NOT_PARALLEL_MIN: Real = 1e-6;
/// Relative slack on the reach tests (|cos| <= 1 + REACH_TOL is clamped to the boundary) [-].
const REACH_TOL: Real = 1e-12;
/// A subproblem whose rotation radius is below this is degenerate (point on the axis) [m or -].
pub(crate) const DEGENERATE_TOL: Real = 1e-12;
/// Below this `|sin|` between the turned axis 6 and axis 4 the wrist is singular [-].
const WRIST_SINGULAR_TOL: Real = 1e-10;

/// Below this sine of the half-angle between two roots, they may round to the same solution [-].
pub(crate) const NEAR_DOUBLE_ROOT: Real = 1e-8;
/// Batch lanes: (q4, q5, q6) for up to 8 wrist roots.
const LANES: usize = 3 * MAX_SOLUTIONS;
/// Arm batch lanes: q1 for 2 shoulder roots, then q3 and then q2 for 2 elbow roots of each.
const ARM_LANES: usize = 2 + 2 * 2 + 2 * 2;

/// `x + pi` wrapped into (-pi, pi].
#[inline(always)]
fn flip(x: Real) -> Real {
    use std::f64::consts::PI;
    if x > 0.0 { x - PI } else { x + PI }
}

/// Geometry of the zero configuration that the solver needs, derived from the table once.
#[derive(Debug, Clone)]
pub(crate) struct IkGeometry {
    h: [Vec3; DOF],
    p: [Vec3; DOF],
    /// Wrist centre in the TCP frame (constant: axes 4-6 turn about it) [m].
    pub(crate) c_in_tool: Vec3,
    /// TCP rotation at q = 0, transposed.
    r_home_t: Mat3,
    /// `h2 . (c0 - p1)`: the wrist centre's offset along axis 2 [m].
    lateral: Real,
    /// Elbow chain in the plane normal to h2: axis 2 -> axis 3 (`a`) and axis 3 -> wrist centre (`b`).
    a: Vec3,
    b: Vec3,
    a2_plus_b2: Real,
    ab: Real,
    /// `h3 x b`: with `b` normal to h3, `R(h3, q3) b = cos q3 b + sin q3 (h3 x b)`.
    h3_cross_b: Vec3,
    /// Law-of-cosines constants for q3: `a . b` and `a . (h3 x b)`.
    a3: Real,
    b3: Real,
    /// `h2 . h3` (+1 or -1: the axes are parallel), so `R(h2,q2) R(h3,q3) = R(h2, q2 + sigma q3)`.
    sigma23: Real,
    /// Subproblem-2 constants for the wrist (k1 = h4, k2 = h5, p = h6).
    k12: Real,
    k2p: Real,
    denom: Real,
    cross12: Vec3,
    cross12_sq: Real,
    /// `k2 - k1 (k1 . k2)`: with `cross12` it gives q4 from the target without normalising.
    k2_perp1: Vec3,
    /// q5 as `atan2(alpha P3 + gamma P4, alpha P1 + gamma P2)`.
    q5_terms: [Real; 4],
    /// A unit vector normal to h6, and `h6 x x6` (for q6).
    x6: Vec3,
    w6: Vec3,
    /// Axes 4 and 6 parallel and both normal to axis 5 at q = 0 (most industrial wrists): the second
    /// wrist solution is then `(q4 + pi, -q5, q6 + pi)` and need not be solved for.
    wrist_flip: bool,
}

impl IkGeometry {
    /// Reads the zero configuration of the kernel `kin` and checks its structure.
    pub(crate) fn derive(kin: &Kinematics) -> Result<IkGeometry> {
        let (axes, points, tool) = kin.axes_and_tool(&Joints::zeros());
        let h = axes.map(|a| a.normalize());
        let p = points;
        let structure = |reason: String| Error::Structure { reason };
        let scale = kin
            .links
            .iter()
            .map(|l| l.a.abs() + l.d.abs())
            .sum::<Real>()
            .max(1.0);
        let pos_tol = GEOMETRY_TOL * scale;

        if h[0].cross(&h[1]).norm() < NOT_PARALLEL_MIN {
            return Err(structure(
                "axes 1 and 2 are parallel; the solver needs a shoulder axis 2 across axis 1"
                    .into(),
            ));
        }
        let s23 = h[1].cross(&h[2]).norm();
        if s23 > PARALLEL_TOL {
            return Err(structure(format!(
                "axes 2 and 3 are not parallel (angle {:.6} deg)",
                s23.asin().to_degrees()
            )));
        }
        let perp = |x: Vec3| x - h[1] * h[1].dot(&x);
        let a = perp(p[2] - p[1]);
        if a.norm() < pos_tol {
            return Err(structure("axes 2 and 3 coincide".into()));
        }
        // Wrist centre: the common point of axes 4 and 5, which axis 6 must pass through.
        let k45 = h[3].dot(&h[4]);
        if h[3].cross(&h[4]).norm() < NOT_PARALLEL_MIN {
            return Err(structure("axes 4 and 5 are parallel".into()));
        }
        if h[4].cross(&h[5]).norm() < NOT_PARALLEL_MIN {
            return Err(structure("axes 5 and 6 are parallel".into()));
        }
        let w0 = p[3] - p[4];
        let (d, e) = (h[3].dot(&w0), h[4].dot(&w0));
        let den = 1.0 - k45 * k45;
        let t = (k45 * e - d) / den;
        let u = (e - k45 * d) / den;
        let on4 = p[3] + h[3] * t;
        let on5 = p[4] + h[4] * u;
        let gap45 = (on4 - on5).norm();
        if gap45 > pos_tol {
            return Err(structure(format!(
                "axes 4 and 5 do not intersect (they pass {:.6} mm apart): the wrist is not spherical",
                gap45 * 1e3
            )));
        }
        let c0 = (on4 + on5) * 0.5;
        let gap6 = (c0 - p[5]).cross(&h[5]).norm();
        if gap6 > pos_tol {
            return Err(structure(format!(
                "axis 6 misses the intersection of axes 4 and 5 by {:.6} mm: the wrist is not spherical",
                gap6 * 1e3
            )));
        }
        let b = perp(c0 - p[2]);
        if b.norm() < pos_tol {
            return Err(structure(
                "the wrist centre lies on axis 3, so joint 3 cannot move it".into(),
            ));
        }
        let r_home = tool.rotation();
        let c_in_tool = r_home.transpose() * (c0 - tool.p);

        let k12 = h[3].dot(&h[4]);
        let cross12 = h[3].cross(&h[4]);
        // Any unit vector normal to h6.
        let helper = if h[5].x.abs() < 0.9 {
            Vec3::x()
        } else {
            Vec3::y()
        };
        let x6 = h[5].cross(&helper).normalize();
        // q5 turns h6 about h5 onto z = alpha k1 + beta k2 + gamma (k1 x k2); in the plane normal to k2
        // that is alpha k1_perp + gamma (k1 x k2), so its angle is linear in (alpha, gamma).
        let (k1, k2) = (h[3], h[4]);
        let p_perp = h[5] - k2 * k2.dot(&h[5]);
        let k1_perp = k1 - k2 * k12;
        let q5_terms = [
            p_perp.dot(&k1_perp),
            p_perp.dot(&cross12),
            k2.dot(&p_perp.cross(&k1_perp)),
            k2.dot(&p_perp.cross(&cross12)),
        ];
        Ok(IkGeometry {
            h,
            p,
            c_in_tool,
            r_home_t: r_home.transpose(),
            lateral: h[1].dot(&(c0 - p[0])),
            a,
            b,
            a2_plus_b2: a.norm_squared() + b.norm_squared(),
            ab: a.norm() * b.norm(),
            h3_cross_b: h[2].cross(&b),
            a3: a.dot(&b),
            b3: a.dot(&h[2].cross(&b)),
            sigma23: h[1].dot(&h[2]).signum(),
            k12,
            k2p: h[4].dot(&h[5]),
            denom: k12 * k12 - 1.0,
            cross12,
            cross12_sq: cross12.norm_squared(),
            k2_perp1: k2 - k1 * k12,
            q5_terms,
            x6,
            w6: h[5].cross(&x6),
            wrist_flip: h[3].cross(&h[5]).norm() < PARALLEL_TOL
                && h[3].dot(&h[4]).abs() < PARALLEL_TOL
                && h[5].dot(&h[4]).abs() < PARALLEL_TOL,
        })
    }
}

/// A TCP farther than this from the base origin is out of every arm's reach [m]. The solvers reject
/// it before any arithmetic: squares of coordinates beyond about 1e154 m overflow, and an infinite
/// radius made the shoulder equation return a "root" (0, 0) and with it solutions of a pose a
/// googol of metres away.
pub(crate) const FAR_M: Real = 1e9;

/// The Euclidean norm without overflow for huge components (for messages about far poses).
pub(crate) fn stable_norm(v: &Vec3) -> Real {
    let m = v.amax();
    if m > 0.0 && m.is_finite() {
        m * (v / m).norm()
    } else {
        m
    }
}

/// Cosine and sine of the angle that turns `from` into `to` about the unit axis `k` (subproblem 1),
/// or `None` when either vector is (nearly) on the axis.
#[inline(always)]
pub(crate) fn sp1(k: &Vec3, from: &Vec3, to: &Vec3) -> Option<(Real, Real)> {
    let fp = from - k * k.dot(from);
    let tp = to - k * k.dot(to);
    let c = fp.dot(&tp);
    let s = k.dot(&fp.cross(&tp));
    let r = (c * c + s * s).sqrt();
    if r < DEGENERATE_TOL {
        None
    } else {
        Some((c / r, s / r))
    }
}

/// Roots of `A cos x + B sin x = C` as (cos, sin) pairs: 0, 1 or 2 of them. `Err(ratio)` when there is
/// none (`|C| > rho`), with `ratio = C / rho`.
#[inline(always)]
pub(crate) fn harmonic_roots(
    a: Real,
    b: Real,
    c: Real,
    rho: Real,
) -> std::result::Result<([(Real, Real); 2], usize), Real> {
    let (c0, s0) = (a / rho, b / rho);
    let mut cpsi = c / rho;
    if cpsi.abs() > 1.0 + REACH_TOL {
        return Err(cpsi);
    }
    cpsi = cpsi.clamp(-1.0, 1.0);
    let spsi = (1.0 - cpsi * cpsi).sqrt();
    // x = x0 +- psi
    let r1 = (c0 * cpsi - s0 * spsi, s0 * cpsi + c0 * spsi);
    let r2 = (c0 * cpsi + s0 * spsi, s0 * cpsi - c0 * spsi);
    Ok(([r1, r2], if spsi == 0.0 { 1 } else { 2 }))
}

/// The subproblem solver of the module docs for one robot: its zero-configuration geometry and its
/// joint ranges.
#[derive(Debug, Clone)]
pub(crate) struct SubproblemSolver {
    pub(crate) geometry: IkGeometry,
    limits: [JointLimit; DOF],
}

impl SubproblemSolver {
    /// The solver for the kernel `kin` and the ranges `limits`.
    ///
    /// # Errors
    /// [`Error::Structure`] when the structure is not one this solver handles.
    pub(crate) fn new(kin: &Kinematics, limits: &[JointLimit; DOF]) -> Result<SubproblemSolver> {
        Ok(SubproblemSolver {
            geometry: IkGeometry::derive(kin)?,
            limits: *limits,
        })
    }
}

impl IkSolver for SubproblemSolver {
    fn kind(&self) -> SolverKind {
        SolverKind::Opw
    }

    fn solve(&self, pose: &Pose, seed: Option<&Joints>) -> IkSolutions {
        self.solve_impl(pose, seed)
    }
}

impl SubproblemSolver {
    #[inline]
    fn solve_impl(&self, pose: &Pose, seed: Option<&Joints>) -> IkSolutions {
        let mut out = IkSolutions::EMPTY;
        let g = &self.geometry;
        let h = &g.h;
        let rt = pose.rotation.to_rotation_matrix();
        let rt = rt.matrix();
        let pt = pose.translation.vector;
        if !(rt.iter().all(|x| x.is_finite()) && pt.iter().all(|x| x.is_finite())) {
            out.none = Some(NoSolution::NonFinite);
            return out;
        }
        if !(pt.amax() < FAR_M) {
            let (na, nb) = (g.a.norm(), g.b.norm());
            out.none = Some(NoSolution::OutOfReach {
                distance_m: stable_norm(&(pt - g.p[1])),
                min_m: (na - nb).abs(),
                max_m: na + nb,
            });
            return out;
        }
        let seed_or_zero = |i: usize| seed.map_or(0.0, |s| s[i]);
        let c = pt + rt * g.c_in_tool;
        let rw0 = rt * g.r_home_t;
        let g6 = rw0 * h[5];
        let gx = rw0 * g.x6;

        // Wrist angles as (sin, cos) pairs, turned into angles in one batch at the end: three lanes
        // (q4, q5, q6) per solved wrist root. Arm angles (q1, q2, q3) are final once range-checked.
        let mut ys = [0.0; LANES];
        let mut xs = [1.0; LANES];
        let mut arm_q = [[0.0; 3]; 4];
        let mut arms = 0usize;
        let mut wrist_lanes = 0usize;
        let mut candidates = 0usize;
        let mut out_of_range: Option<(usize, Real)> = None;
        // Per candidate: its arm, its wrist lane, and whether it is the flipped twin of that root.
        let mut cands = [(0usize, 0usize, false); MAX_SOLUTIONS];
        let mut n = 0usize;
        let mut reason: Option<NoSolution> = None;
        // Only nearly double roots can produce duplicate solutions; skip the pairwise check otherwise.
        let mut near_double = false;

        // q1: h2 . R(h1, -q1) v = lateral.
        let v = c - g.p[0];
        let v_par = h[0] * h[0].dot(&v);
        let v_perp = v - v_par;
        let a1 = h[1].dot(&v_perp);
        let b1 = h[1].dot(&h[0].cross(&v));
        let c1 = g.lateral - h[1].dot(&v_par);
        let rho1 = (a1 * a1 + b1 * b1).sqrt();
        let mut q1_roots = [(1.0, 0.0); 2];
        let n1;
        if rho1 < DEGENERATE_TOL {
            // Shoulder singularity: the wrist centre is on axis 1 and q1 is free.
            if c1.abs() > GEOMETRY_TOL {
                out.none = Some(NoSolution::LateralOffset {
                    offset_m: g.lateral,
                    max_m: rho1,
                });
                return out;
            }
            let (s, c) = crate::math::sin_cos(seed_or_zero(0));
            q1_roots[0] = (c, s);
            n1 = 1;
        } else {
            match harmonic_roots(a1, b1, c1, rho1) {
                // The roots are for the angle -q1.
                Ok((r, k)) => {
                    q1_roots = [(r[0].0, -r[0].1), (r[1].0, -r[1].1)];
                    n1 = k;
                    near_double |=
                        (r[0].1 - r[1].1).abs() + (r[0].0 - r[1].0).abs() < NEAR_DOUBLE_ROOT;
                }
                Err(_) => {
                    out.none = Some(NoSolution::LateralOffset {
                        offset_m: g.lateral,
                        max_m: rho1,
                    });
                    return out;
                }
            }
        }

        // Arm stage, in two passes. The first does the geometry of every (q1, q3) root pair and
        // collects the sines and cosines of q1, q3 and q2 in one atan2 batch (ARM_LANES); the second
        // range-checks them in the order q1, q3, q2 and solves the wrist of the usable ones only.
        // Scalar atan2 calls, one after the other, were a quarter of the solve.
        let q3_lane = |i: usize, j: usize| 2 + 2 * i + j;
        let q2_lane = |i: usize, j: usize| 6 + 2 * i + j;
        let mut ya = [0.0; ARM_LANES];
        let mut xa = [1.0; ARM_LANES];
        let mut turned = [(Vec3::zeros(), Vec3::zeros()); 2];
        let mut q3_pairs = [[(1.0, 0.0); 2]; 2];
        let mut n3s = [0usize; 2];
        let mut reach_failed = [None; 2];
        for (i, &(cq1, sq1)) in q1_roots[..n1].iter().enumerate() {
            // The wrist centre, and the wrist targets, with joint 1 turned back to zero.
            let r1t = rotation_about(&h[0], cq1, -sq1);
            let w = g.p[0] + r1t * v;
            turned[i] = (r1t * g6, r1t * gx);
            let u = w - g.p[1];
            let u_perp = u - h[1] * h[1].dot(&u);
            let dist_sq = u_perp.norm_squared();
            (ya[i], xa[i]) = (sq1, cq1);
            // q3: |a + R(h3, q3) b| = |u_perp| (law of cosines).
            let c3 = 0.5 * (dist_sq - g.a2_plus_b2);
            match harmonic_roots(g.a3, g.b3, c3, g.ab) {
                Ok((r, k)) => {
                    let [(c1a, s1a), (c1b, s1b)] = r;
                    near_double |= (c1a - c1b).abs() + (s1a - s1b).abs() < NEAR_DOUBLE_ROOT;
                    q3_pairs[i] = r;
                    n3s[i] = k;
                }
                Err(_) => {
                    reach_failed[i] = Some(dist_sq.sqrt());
                    continue;
                }
            }
            for (j, &(cq3, sq3)) in q3_pairs[i][..n3s[i]].iter().enumerate() {
                let elbow = g.a + g.b * cq3 + g.h3_cross_b * sq3;
                let (cq2, sq2) = match sp1(&h[1], &elbow, &u_perp) {
                    Some(cs) => cs,
                    None => {
                        let (s, c) = crate::math::sin_cos(seed_or_zero(1));
                        (c, s)
                    }
                };
                (ya[q3_lane(i, j)], xa[q3_lane(i, j)]) = (sq3, cq3);
                (ya[q2_lane(i, j)], xa[q2_lane(i, j)]) = (sq2, cq2);
            }
        }
        let mut arm_raw = [0.0; ARM_LANES];
        atan2_n(&ya, &xa, &mut arm_raw);

        let limits = &self.limits;
        for i in 0..n1 {
            if let Some(distance_m) = reach_failed[i] {
                let (na, nb) = (g.a.norm(), g.b.norm());
                reason.get_or_insert(NoSolution::OutOfReach {
                    distance_m,
                    min_m: (na - nb).abs(),
                    max_m: na + nb,
                });
                continue;
            }
            // Arm joints are checked against their ranges as soon as they are known (after the reach test,
            // so that an unreachable pose says so), and the wrist is only solved for arm configurations
            // that can be used: q3 spans half a turn on the IRB120.
            let q1_raw = arm_raw[i];
            let Some(q1) = representative(q1_raw, &limits[0], seed_or_zero(0)) else {
                out_of_range.get_or_insert((1, q1_raw));
                candidates += 1;
                continue;
            };
            let (g6_1, gx_1) = turned[i];
            for (j, &(cq3, sq3)) in q3_pairs[i][..n3s[i]].iter().enumerate() {
                let q3_raw = arm_raw[q3_lane(i, j)];
                let Some(q3) = representative(q3_raw, &limits[2], seed_or_zero(2)) else {
                    out_of_range.get_or_insert((3, q3_raw));
                    candidates += 1;
                    continue;
                };
                let (sq2, cq2) = (ya[q2_lane(i, j)], xa[q2_lane(i, j)]);
                let q2_raw = arm_raw[q2_lane(i, j)];
                let Some(q2) = representative(q2_raw, &limits[1], seed_or_zero(1)) else {
                    out_of_range.get_or_insert((2, q2_raw));
                    candidates += 1;
                    continue;
                };
                // Axes 2 and 3 are parallel: R(h2,q2) R(h3,q3) = R(h2, q2 + sigma q3).
                let c23 = cq2 * cq3 - g.sigma23 * sq2 * sq3;
                let s23 = sq2 * cq3 + g.sigma23 * cq2 * sq3;
                let t = rotate_vector(&h[1], c23, -s23, &g6_1);
                let y0 = rotate_vector(&h[1], c23, -s23, &gx_1);
                // Subproblem 2: R(h4,q4) R(h5,q5) h6 = t, via z = alpha k1 + beta k2 +- gamma k1 x k2.
                let k1t = h[3].dot(&t);
                let alpha = (g.k12 * g.k2p - k1t) / g.denom;
                let beta = (g.k12 * k1t - g.k2p) / g.denom;
                // gamma from |t_perp|² = (beta² + gamma²) |k1 x k2|² (R4 keeps the part of z normal to
                // k1), not from 1 - |alpha k1 + beta k2|²: near the wrist singularity alpha -> 1 and that
                // difference loses half the digits of gamma.
                let t_perp = t - h[3] * k1t;
                let t_perp_sq = t_perp.norm_squared();
                let gamma_sq = t_perp_sq / g.cross12_sq - beta * beta;
                if gamma_sq < -1e-12 {
                    reason.get_or_insert(NoSolution::Orientation);
                    continue;
                }
                let gamma0 = gamma_sq.max(0.0).sqrt();
                near_double |= gamma0 < NEAR_DOUBLE_ROOT;
                let m1 = g.k2_perp1.dot(&t);
                let m2 = g.cross12.dot(&t);
                let singular = t_perp_sq.sqrt() < WRIST_SINGULAR_TOL;
                let roots = if gamma0 == 0.0 || singular { 1 } else { 2 };
                let arm = arms;
                arm_q[arm] = [q1, q2, q3];
                arms += 1;
                // With a flip wrist the second root is the twin of the first: solve one only.
                let solve_roots = if g.wrist_flip { 1 } else { roots };
                for zi in 0..solve_roots {
                    let gamma = if zi == 0 { gamma0 } else { -gamma0 };
                    let (mut c4, mut s4, mut c5, mut s5);
                    if singular {
                        // Wrist singularity: q4 keeps the seed, q5 and q6 take the rest.
                        (s4, c4) = crate::math::sin_cos(seed_or_zero(3));
                        let t4 = rotate_vector(&h[3], c4, -s4, &t);
                        (c5, s5) = sp1(&h[4], &h[5], &t4).unwrap_or((1.0, 0.0));
                    } else {
                        let [p1, p2, p3, p4] = g.q5_terms;
                        c5 = alpha * p1 + gamma * p2;
                        s5 = alpha * p3 + gamma * p4;
                        c4 = beta * m1 + gamma * m2;
                        s4 = beta * m2 - gamma * m1;
                        let r4 = (c4 * c4 + s4 * s4).sqrt().recip();
                        let r5 = (c5 * c5 + s5 * s5).sqrt().recip();
                        (c4, s4, c5, s5) = (c4 * r4, s4 * r4, c5 * r5, s5 * r5);
                    }
                    let y = rotate_vector(&h[3], c4, -s4, &y0);
                    let y = rotate_vector(&h[4], c5, -s5, &y);
                    let (c6, s6) = (g.x6.dot(&y), g.w6.dot(&y));
                    let k = wrist_lanes;
                    ys[k..k + 3].copy_from_slice(&[s4, s5, s6]);
                    xs[k..k + 3].copy_from_slice(&[c4, c5, c6]);
                    wrist_lanes += 3;
                    cands[n] = (arm, k, false);
                    n += 1;
                    if g.wrist_flip && roots == 2 {
                        cands[n] = (arm, k, true);
                        n += 1;
                    }
                }
            }
        }

        let mut raw = [0.0; LANES];
        atan2_slice(
            &ys[..wrist_lanes],
            &xs[..wrist_lanes],
            &mut raw[..wrist_lanes],
        );
        candidates += n;
        for &(arm, wrist, flipped) in &cands[..n] {
            let mut w = [raw[wrist], raw[wrist + 1], raw[wrist + 2]];
            if flipped {
                w = [flip(w[0]), -w[1], flip(w[2])];
            }
            let [q1, q2, q3] = arm_q[arm];
            out.push_in_range(
                Joints::new(q1, q2, q3, 0.0, 0.0, 0.0),
                3,
                &w,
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
