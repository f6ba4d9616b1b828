//! The inverse-kinematics seam: one trait that every solver implements, chosen when the robot is
//! loaded, and the fixed-capacity solution set they all return.
//!
//! A solver is built from the robot's model data (its kinematic kernel and joint ranges) and owns what
//! it derived from them; [`crate::Robot::inverse`] and [`crate::Robot::inverse_seeded`] call the one the
//! robot was loaded with.

use std::fmt;

use crate::math::{Joints, Pose, Real, ceil_fast, floor_fast, round_fast};
use crate::robot::JointLimit;

/// Most solutions a solver returns for one pose.
pub const MAX_SOLUTIONS: usize = 8;

/// The family of an IK solver, as shown by `burnish robot show`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum SolverKind {
    /// Closed form by geometric subproblems for arms with parallel shoulder and elbow axes and a
    /// spherical wrist (the OPW class).
    Opw,
    /// Closed form for arms with axes 2, 3 and 4 parallel and axes 5 and 6 meeting (the UR class).
    Ur,
    /// Damped least squares from the seed with deterministic restarts, for any 6R arm.
    Numeric,
}

impl SolverKind {
    /// The name used in files and output: `"opw"`, `"ur"` or `"numeric"`.
    pub fn name(self) -> &'static str {
        match self {
            SolverKind::Opw => "opw",
            SolverKind::Ur => "ur",
            SolverKind::Numeric => "numeric",
        }
    }

    /// The kind of a name (`"opw"`, `"ur"`, `"numeric"`).
    pub fn from_name(name: &str) -> Option<SolverKind> {
        match name {
            "opw" => Some(SolverKind::Opw),
            "ur" => Some(SolverKind::Ur),
            "numeric" => Some(SolverKind::Numeric),
            _ => None,
        }
    }
}

/// An inverse-kinematics solver for one robot: every in-range joint solution of a TCP pose.
///
/// Implementations return all the solutions they find inside the joint ranges (at most
/// [`MAX_SOLUTIONS`]). Multi-turn joints take the representative nearest the seed (or 0 without one);
/// at a singularity the free joint keeps its seed value (or 0). No solution is an empty set whose
/// [`IkSolutions::why_none`] says why.
pub trait IkSolver: fmt::Debug + Send + Sync {
    /// Which family the solver belongs to.
    fn kind(&self) -> SolverKind;

    /// Every in-range solution of `pose` (TCP in the base frame [m]), branch choices and free joints
    /// taken from `seed` [rad] when given.
    fn solve(&self, pose: &Pose, seed: Option<&Joints>) -> IkSolutions;
}

/// Why a pose has no solution inside the joint ranges.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum NoSolution {
    /// The wrist centre is farther from (or nearer to) the shoulder axis than the arm reaches.
    OutOfReach {
        /// Distance from axis 2 to the wrist centre, in the arm plane [m].
        distance_m: Real,
        /// Nearest reachable distance [m].
        min_m: Real,
        /// Farthest reachable distance [m].
        max_m: Real,
    },
    /// The wrist centre cannot be turned into the arm's plane (its lateral offset exceeds its distance
    /// from axis 1).
    LateralOffset {
        /// Required offset along axis 2 [m].
        offset_m: Real,
        /// Achievable offset [m].
        max_m: Real,
    },
    /// The wrist cannot reach the tool orientation (only for non-orthogonal wrists).
    Orientation,
    /// Geometric solutions exist, but each has a joint outside its range.
    OutsideRanges {
        /// How many geometric candidates were examined (arm configurations rejected early count once).
        candidates: usize,
        /// A joint (1-based) that is out of range in one of them.
        joint: usize,
        /// Its value [rad].
        value: Real,
    },
    /// The pose contains non-finite numbers.
    NonFinite,
    /// The numeric solver converged from none of its starts (the pose is probably out of reach).
    NotConverged {
        /// How many starts were tried.
        starts: usize,
    },
}

/// A length [m] in millimetres for messages: one decimal, or in exponent form beyond a kilometre
/// (a pose a googol of metres away would otherwise print three hundred digits).
struct Mm(Real);

impl fmt::Display for Mm {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mm = self.0 * 1e3;
        if mm.abs() < 1e6 {
            write!(f, "{mm:.1}")
        } else {
            write!(f, "{mm:.3e}")
        }
    }
}

impl fmt::Display for NoSolution {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            NoSolution::OutOfReach {
                distance_m,
                min_m,
                max_m,
            } => write!(
                f,
                "wrist centre {} mm from the shoulder axis, reachable {}..{} mm",
                Mm(distance_m),
                Mm(min_m),
                Mm(max_m)
            ),
            NoSolution::LateralOffset { offset_m, max_m } => write!(
                f,
                "wrist centre needs a lateral offset of {} mm, at most {} mm possible",
                Mm(offset_m),
                Mm(max_m)
            ),
            NoSolution::Orientation => write!(f, "the wrist cannot reach the tool orientation"),
            NoSolution::OutsideRanges {
                candidates,
                joint,
                value,
            } => write!(
                f,
                "every geometric solution ({candidates} examined) violates a joint range (e.g. joint {joint} at {:.2} deg)",
                value.to_degrees()
            ),
            NoSolution::NonFinite => write!(f, "the pose is not finite"),
            NoSolution::NotConverged { starts } => write!(
                f,
                "the numeric solver found no solution from {starts} starts (out of reach?)"
            ),
        }
    }
}

/// The in-range IK solutions of one pose: at most [`MAX_SOLUTIONS`], in a fixed-capacity array (no
/// allocation). Dereferences to a slice of [`Joints`].
#[derive(Debug, Clone, Copy)]
pub struct IkSolutions {
    len: usize,
    q: [Joints; MAX_SOLUTIONS],
    pub(crate) none: Option<NoSolution>,
}

impl IkSolutions {
    pub(crate) const EMPTY: IkSolutions = IkSolutions {
        len: 0,
        q: [Joints::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0); MAX_SOLUTIONS],
        none: None,
    };

    /// Why there is no solution, when there is none.
    pub fn why_none(&self) -> Option<NoSolution> {
        if self.len == 0 { self.none } else { None }
    }

    /// Appends a solution (ignored when full).
    pub(crate) fn push(&mut self, q: Joints) {
        if self.len < MAX_SOLUTIONS {
            self.q[self.len] = q;
            self.len += 1;
        }
    }
}

impl IkSolutions {
    /// Puts joints `from..6` of `q` at their in-range representatives of the raw angles `raw[i - from]`
    /// (nearest `seed`, or 0), and pushes `q` unless a joint has none (recorded in `out_of_range`) or,
    /// when `near_double` roots may have rounded together, `q` is already there.
    #[inline(always)]
    pub(crate) fn push_in_range(
        &mut self,
        mut q: Joints,
        from: usize,
        raw: &[Real],
        limits: &[JointLimit; 6],
        seed: Option<&Joints>,
        near_double: bool,
        out_of_range: &mut Option<(usize, Real)>,
    ) {
        for i in from..6 {
            let x = raw[i - from];
            match representative(x, &limits[i], seed.map_or(0.0, |s| s[i])) {
                Some(x) => q[i] = x,
                None => {
                    out_of_range.get_or_insert((i + 1, x));
                    return;
                }
            }
        }
        if !(near_double
            && self
                .iter()
                .any(|s| (s - q).amax() < crate::math::SAME_SOLUTION_TOL))
        {
            self.push(q);
        }
    }

    /// Records why there is no solution when the set is empty: a range violation first, else the
    /// geometric reason.
    pub(crate) fn finish(
        &mut self,
        candidates: usize,
        out_of_range: Option<(usize, Real)>,
        reason: Option<NoSolution>,
    ) {
        if self.is_empty() {
            self.none = Some(match (out_of_range, reason) {
                (Some((joint, value)), _) => NoSolution::OutsideRanges {
                    candidates,
                    joint,
                    value,
                },
                (None, Some(r)) => r,
                (None, None) => NoSolution::Orientation,
            });
        }
    }
}

impl std::ops::Deref for IkSolutions {
    type Target = [Joints];
    fn deref(&self) -> &[Joints] {
        &self.q[..self.len]
    }
}

/// Picks the representative of the angle `x` (given in (-pi, pi]) that lies in `lim`, nearest `target`.
#[inline(always)]
pub(crate) fn representative(x: Real, lim: &JointLimit, target: Real) -> Option<Real> {
    use std::f64::consts::{PI, TAU};
    let slack = crate::math::RANGE_SLACK;
    let (lo, hi) = (lim.min - slack, lim.max + slack);
    if hi - lo < TAU && lo > -3.0 * PI && hi < 3.0 * PI {
        // Narrower than a turn and within (-3 pi, 3 pi): at most one of x, x +- 2 pi is in range.
        for c in [x, x + TAU, x - TAU] {
            if c >= lo && c <= hi {
                return Some(c);
            }
        }
        return None;
    }
    const INV_TAU: Real = 1.0 / TAU;
    let kmin = ceil_fast((lo - x) * INV_TAU);
    let kmax = floor_fast((hi - x) * INV_TAU);
    if kmin > kmax {
        return None;
    }
    let k = round_fast((target - x) * INV_TAU).clamp(kmin, kmax);
    Some(x + k * TAU)
}

impl crate::Robot {
    /// All inverse-kinematics solutions of a TCP pose inside the joint ranges (up to 8), from the
    /// solver the robot was loaded with (for the IRB120 the subproblem solver: Eq. 3-8 made robust).
    /// Each multi-turn joint (range of a full turn or more) takes its representative nearest 0; at a
    /// wrist or shoulder singularity the free joint is set to 0.
    ///
    /// An unreachable pose gives an empty result; [`IkSolutions::why_none`] says why.
    ///
    /// # Example
    /// ```
    /// use burnish::{Robot, Joints};
    /// let robot = Robot::irb120();
    /// let q = Joints::from([0.3, -0.2, 0.4, 1.0, 0.8, -0.5]);
    /// let solutions = robot.inverse(&robot.forward(&q));
    /// assert!(solutions.iter().any(|s| (s - q).amax() < 1e-9));
    /// ```
    #[inline]
    pub fn inverse(&self, pose: &Pose) -> IkSolutions {
        self.ik.solve(pose, None)
    }

    /// Like [`crate::Robot::inverse`], but multi-turn joints take the representative nearest `seed`,
    /// and at a singularity the free joint keeps its seed value, so that a path stays continuous.
    #[inline]
    pub fn inverse_seeded(&self, pose: &Pose, seed: &Joints) -> IkSolutions {
        self.ik.solve(pose, Some(seed))
    }

    /// The solver the robot was loaded with.
    pub fn ik_solver(&self) -> &dyn IkSolver {
        &*self.ik
    }
}
