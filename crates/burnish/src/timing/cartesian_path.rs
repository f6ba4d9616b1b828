//! A Cartesian path as a joint path: `q(s)` by IK along the path with branch continuity, the
//! derivatives through the Jacobian.
//!
//! At a parameter `s` the TCP pose `x(s)` and its derivatives `x'`, `x''` come from the [`Path`];
//! `q` is the IK solution continuing the branch (nodes.rs [`BranchTracker`]), `q' = J⁻¹ x'` and
//! `q'' = J⁻¹ (x'' - J' q')` (the bias term of the Jacobian with `q'` as the rate), the paper's Eq. 16
//! and 19 with `s` for `t`. The third derivative would need `x'''`, which the [`Path`] trait does not
//! give, and `J''`; it is taken instead as the fourth-order central difference of the exact `q''`
//! (Richardson: `(8 (f(s+h) - f(s-h)) - (f(s+2h) - f(s-2h))) / 12h`, one-sided at the ends).
//!
//! Between nodes `q` is the septic Hermite interpolant of the exact `q, q', q'', q'''` at the two
//! neighbouring nodes (error of order `h⁸ q⁽⁸⁾`), so evaluation is a polynomial, not an IK solve.
//! The node spacing is halved until `q` at every interval midpoint agrees with the exact IK to
//! [`CARTESIAN_PATH_TOL`], so a timing of this joint path moves the TCP along the Cartesian path to
//! that accuracy in joint space.
//!
//! Where the path has corners ([`Path::corners`]: a mesh tool path's segments meet at an angle),
//! `q'` jumps and no single smooth table could converge: each smooth piece between corners gets a
//! table of its own, the IK branch continuing from the end of the one before, and the corners are
//! the joint path's [`JointPath::breakpoints`]. The timings of [`crate::timing::topp`] come to rest
//! at each.

use crate::error::{Error, Result};
use crate::math::{Joints, Real};
use crate::nodes::{BranchTracker, CartesianState, NodeOptions};
use crate::path::Path;
use crate::robot::Robot;
use crate::timing::joint_path::{JointPath, JointPathPoint};

/// Largest joint-space distance between the tabulated joint path and the exact IK at the interval
/// midpoints [rad].
pub const CARTESIAN_PATH_TOL: Real = 1e-10;
/// The first table has this many intervals.
const FIRST_INTERVALS: usize = 64;
/// The table is not refined beyond this many intervals.
const MAX_INTERVALS: usize = 1 << 17;
/// Step of the differences for `q'''`, relative to the path length [-].
const THIRD_DERIVATIVE_STEP: Real = 2e-4;

/// A Cartesian path solved into joint space, tabulated (see the module docs); one table per smooth
/// piece between the path's corners ([`Path::corners`]).
#[derive(Debug, Clone)]
pub struct CartesianJointPath {
    length: Real,
    /// The pieces in order; piece `k` covers `[tables[k].start, tables[k + 1].start)`.
    tables: Vec<Table>,
    /// The interior corners (the starts of the pieces after the first).
    corners: Vec<Real>,
    /// The largest midpoint error found when the tables were accepted [rad].
    max_error: Real,
}

/// The table of one smooth piece.
#[derive(Debug, Clone)]
struct Table {
    start: Real,
    length: Real,
    h: Real,
    /// Per interval, per joint: the coefficients `c_0..c_7` of `q = sum c_j t^j`, `t = (s - s_i) / h`.
    coeffs: Vec<[Joints; 8]>,
    max_error: Real,
}

/// The piece `[start, start + length]` of a path as a path of its own; its end is the left limit at
/// a corner (the path gives the later segment's derivatives at a shared end).
#[derive(Debug)]
struct Piece<'a> {
    path: &'a dyn Path,
    start: Real,
    length: Real,
}

impl Path for Piece<'_> {
    fn length(&self) -> Real {
        self.length
    }

    fn sample(&self, s: Real) -> crate::path::PathPoint {
        let s = s.clamp(0.0, self.length);
        let at = self.start + s;
        if s >= self.length && self.start + self.length < self.path.length() {
            self.path.sample(at.next_down())
        } else {
            self.path.sample(at)
        }
    }

    fn describe(&self) -> String {
        format!(
            "{} from s = {} m to {} m",
            self.path.describe(),
            self.start,
            self.start + self.length
        )
    }
}

/// `q, q', q''` at one parameter, exactly.
fn exact(
    tracker: &mut BranchTracker,
    path: &dyn Path,
    index: usize,
    s: Real,
) -> Result<[Joints; 3]> {
    let p = path.sample(s);
    let state = CartesianState {
        pose: p.pose,
        twist: p.d1,
        accel: p.d2,
    };
    let j = tracker.next(index, &state)?;
    Ok([j.q, j.qd, j.qdd])
}

impl CartesianJointPath {
    /// Solves `path` for `robot`, the first pose taking the IK solution nearest
    /// `options.start_reference`, with the branch and condition checks of `options` (see
    /// [`BranchTracker`]).
    ///
    /// # Errors
    /// The errors of [`BranchTracker::next`] (unreachable pose, branch jump, singular Jacobian), with
    /// the node number of the table; [`Error::InvalidInput`] when the table does not reach
    /// [`CARTESIAN_PATH_TOL`] within its largest size.
    pub fn new(
        path: &dyn Path,
        robot: &Robot,
        options: &NodeOptions,
    ) -> Result<CartesianJointPath> {
        let length = path.length();
        if !(length.is_finite() && length > 0.0) {
            return Err(Error::invalid(
                "path",
                format!("its length must be finite and positive, got {length}"),
            ));
        }
        let mut bounds = vec![0.0];
        bounds.extend(
            path.corners()
                .into_iter()
                .filter(|&c| c > 0.0 && c < length),
        );
        bounds.push(length);
        let mut tables: Vec<Table> = Vec::with_capacity(bounds.len() - 1);
        let mut options = *options;
        for w in bounds.windows(2) {
            let piece = Piece {
                path,
                start: w[0],
                length: w[1] - w[0],
            };
            let table = Self::refine(&piece, robot, &options)?;
            // The next piece continues the branch from where this one ends.
            options.start_reference = table.eval(table.length).q;
            tables.push(Table {
                start: w[0],
                ..table
            });
        }
        let max_error = tables.iter().map(|t| t.max_error).fold(0.0, Real::max);
        Ok(CartesianJointPath {
            length,
            corners: bounds[1..bounds.len() - 1].to_vec(),
            tables,
            max_error,
        })
    }

    /// The table of one smooth piece, its intervals halved until it meets [`CARTESIAN_PATH_TOL`].
    fn refine(path: &dyn Path, robot: &Robot, options: &NodeOptions) -> Result<Table> {
        let mut intervals = FIRST_INTERVALS;
        loop {
            let table = Self::tabulate(path, robot, options, intervals)?;
            if table.max_error <= CARTESIAN_PATH_TOL {
                return Ok(table);
            }
            if 2 * intervals > MAX_INTERVALS {
                return Err(Error::invalid(
                    "path",
                    format!(
                        "its joint-space form does not reach {CARTESIAN_PATH_TOL:e} rad with {intervals} intervals (error {:.3e} rad) on {}: a singularity on the path?",
                        table.max_error,
                        path.describe()
                    ),
                ));
            }
            intervals *= 2;
        }
    }

    fn tabulate(
        path: &dyn Path,
        robot: &Robot,
        options: &NodeOptions,
        intervals: usize,
    ) -> Result<Table> {
        let length = path.length();
        let h = length / intervals as Real;
        let step = THIRD_DERIVATIVE_STEP * length;
        let mut tracker = BranchTracker::new(robot, options);
        let mut nodes: Vec<[Joints; 4]> = Vec::with_capacity(intervals + 1);
        for k in 0..=intervals {
            let s = if k == intervals {
                length
            } else {
                k as Real * h
            };
            let [q, d1, d2] = exact(&mut tracker, path, k, s)?;
            // q''' from the exact q'' around s, each evaluation seeded by q(s).
            let f = |ds: Real| -> Result<Joints> {
                Ok(exact(&mut tracker.clone(), path, k, s + ds)?[2])
            };
            let d3 = if s - 2.0 * step < 0.0 {
                let [f1, f2, f3, f4] = [f(step)?, f(2.0 * step)?, f(3.0 * step)?, f(4.0 * step)?];
                (d2 * -25.0 + f1 * 48.0 - f2 * 36.0 + f3 * 16.0 - f4 * 3.0) / (12.0 * step)
            } else if s + 2.0 * step > length {
                let [f1, f2, f3, f4] =
                    [f(-step)?, f(-2.0 * step)?, f(-3.0 * step)?, f(-4.0 * step)?];
                (d2 * 25.0 - f1 * 48.0 + f2 * 36.0 - f3 * 16.0 + f4 * 3.0) / (12.0 * step)
            } else {
                let [a, b, c, e] = [f(step)?, f(-step)?, f(2.0 * step)?, f(-2.0 * step)?];
                ((a - b) * 8.0 - (c - e)) / (12.0 * step)
            };
            nodes.push([q, d1, d2, d3]);
        }
        let coeffs: Vec<[Joints; 8]> = nodes.windows(2).map(|w| septic(&w[0], &w[1], h)).collect();
        let mut table = Table {
            start: 0.0,
            length,
            h,
            coeffs,
            max_error: 0.0,
        };
        // The midpoints, solved afresh along the path (each seeded by the table's own q there).
        let mut check = BranchTracker::new(robot, options);
        for k in 0..intervals {
            let s = (k as Real + 0.5) * h;
            let [q, _, _] = exact(&mut check, path, k, s)?;
            let err = (table.eval(s).q - q).amax();
            table.max_error = table.max_error.max(err);
        }
        Ok(table)
    }

    /// The largest joint-space difference from the exact IK at the interval midpoints [rad].
    pub fn max_error(&self) -> Real {
        self.max_error
    }

    /// The number of tabulated intervals, over all pieces.
    pub fn intervals(&self) -> usize {
        self.tables.iter().map(|t| t.coeffs.len()).sum()
    }

    /// The number of smooth pieces (one more than the interior corners).
    pub fn pieces(&self) -> usize {
        self.tables.len()
    }

    /// Where piece `k` starts and its length [unit of s].
    pub fn piece_span(&self, k: usize) -> (Real, Real) {
        let t = &self.tables[k];
        (t.start, t.length)
    }

    /// Piece `k` as a joint path of its own, its parameter from 0 at the piece's start.
    pub fn piece(&self, k: usize) -> JointPiece<'_> {
        JointPiece {
            table: &self.tables[k],
        }
    }
}

/// One smooth piece of a [`CartesianJointPath`], parametrised from its own start.
#[derive(Debug, Clone, Copy)]
pub struct JointPiece<'a> {
    table: &'a Table,
}

impl JointPath for JointPiece<'_> {
    fn length(&self) -> Real {
        self.table.length
    }

    #[inline]
    fn eval(&self, s: Real) -> JointPathPoint {
        self.table.eval(s)
    }
}

impl Table {
    /// The table at `s` from the piece's start.
    #[inline]
    fn eval(&self, s: Real) -> JointPathPoint {
        let s = s.clamp(0.0, self.length);
        let n = self.coeffs.len();
        // Floor of s / h, kept in range (s = length belongs to the last interval).
        let i = ((s / self.h) as usize).min(n - 1);
        let t = (s - i as Real * self.h) / self.h;
        let c = &self.coeffs[i];
        let mut q = c[7];
        let mut d1 = c[7] * 7.0;
        let mut d2 = c[7] * 42.0;
        let mut d3 = c[7] * 210.0;
        for j in (0..7).rev() {
            q = q * t + c[j];
            if j >= 1 {
                d1 = d1 * t + c[j] * j as Real;
            }
            if j >= 2 {
                d2 = d2 * t + c[j] * (j * (j - 1)) as Real;
            }
            if j >= 3 {
                d3 = d3 * t + c[j] * (j * (j - 1) * (j - 2)) as Real;
            }
        }
        let inv = 1.0 / self.h;
        JointPathPoint {
            q,
            d1: d1 * inv,
            d2: d2 * (inv * inv),
            d3: d3 * (inv * inv * inv),
        }
    }
}

/// The septic Hermite coefficients on an interval of length `h` from `[q, q', q'', q''']` at both
/// ends, in `t = (s - s_0) / h`.
fn septic(a: &[Joints; 4], b: &[Joints; 4], h: Real) -> [Joints; 8] {
    let (h2, h3) = (h * h, h * h * h);
    let c0 = a[0];
    let c1 = a[1] * h;
    let c2 = a[2] * (h2 / 2.0);
    let c3 = a[3] * (h3 / 6.0);
    let r0 = b[0] - (c0 + c1 + c2 + c3);
    let r1 = b[1] * h - (c1 + c2 * 2.0 + c3 * 3.0);
    let r2 = b[2] * h2 - (c2 * 2.0 + c3 * 6.0);
    let r3 = b[3] * h3 - c3 * 6.0;
    // The inverse of the end-condition matrix of t^4..t^7 (values and three derivatives at t = 1).
    let c4 = r0 * 35.0 - r1 * 15.0 + r2 * 2.5 - r3 / 6.0;
    let c5 = r0 * -84.0 + r1 * 39.0 - r2 * 7.0 + r3 * 0.5;
    let c6 = r0 * 70.0 - r1 * 34.0 + r2 * 6.5 - r3 * 0.5;
    let c7 = r0 * -20.0 + r1 * 10.0 - r2 * 2.0 + r3 / 6.0;
    [c0, c1, c2, c3, c4, c5, c6, c7]
}

impl JointPath for CartesianJointPath {
    fn length(&self) -> Real {
        self.length
    }

    #[inline]
    fn eval(&self, s: Real) -> JointPathPoint {
        let s = s.clamp(0.0, self.length);
        // The piece whose start is the last at or before s (a corner belongs to the later piece).
        let k = self.corners.partition_point(|&c| c <= s);
        let t = &self.tables[k];
        t.eval(s - t.start)
    }

    fn breakpoints(&self) -> &[Real] {
        &self.corners
    }
}
