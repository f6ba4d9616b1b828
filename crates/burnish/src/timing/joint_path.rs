//! Joint-space paths `q(s)`: the geometry a time-optimal scaling ([`crate::timing::topp`]) works on.
//!
//! A [`JointPath`] gives the joint position and its first three derivatives with respect to the path
//! parameter `s` on `[0, length]`. Two kinds exist: [`CubicSplinePath`], the cubic spline through
//! `(s, q)` nodes with SciPy's `CubicSpline` end conditions (what toppra's `SplineInterpolator` fits),
//! and [`CartesianJointPath`], a Cartesian path solved by IK.

pub use crate::timing::cartesian_path::CartesianJointPath;

use crate::error::{Error, Result, check_finite};
use crate::interp::BandMatrix;
use crate::math::{DOF, Joints, Real};
use crate::timing::{PathTime, TimeScaling};
use crate::trajectory::{State, Trajectory};

/// Joint position and its derivatives with respect to the path parameter at one `s`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JointPathPoint {
    /// `q(s)` [rad].
    pub q: Joints,
    /// `q'(s) = dq/ds` [rad per unit of s].
    pub d1: Joints,
    /// `q''(s)` [rad per unit of s²].
    pub d2: Joints,
    /// `q'''(s)` [rad per unit of s³].
    pub d3: Joints,
}

/// A joint-space path of the six-axis arm, parametrised by `s` in `[0, length()]`.
///
/// The chain rule turns a time scaling `s(t)` into joint motion: `qd = q' sd`,
/// `qdd = q' sdd + q'' sd²`, `qddd = q' sddd + 3 q'' sd sdd + q''' sd³`.
pub trait JointPath: Send + Sync + std::fmt::Debug {
    /// The end of the parameter range (the start is 0) [unit of s].
    fn length(&self) -> Real;
    /// `q` and its first three derivatives at `s`, clamped to `[0, length]`.
    fn eval(&self, s: Real) -> JointPathPoint;
    /// [`JointPath::eval`] for sweeps in increasing `s`: `hint` is state the path keeps between the
    /// calls of one sweep (start it at 0), e.g. the spline interval of the last call.
    #[inline]
    fn eval_sweep(&self, s: Real, hint: &mut usize) -> JointPathPoint {
        let _ = hint;
        self.eval(s)
    }
    /// Parameters where a derivative of `q` may jump (the knots of a spline), increasing; a TOPP grid
    /// includes them so that every grid segment sees a smooth path. None by default.
    fn breakpoints(&self) -> &[Real] {
        &[]
    }
}

/// An end condition of a [`CubicSplinePath`], with SciPy's `CubicSpline` `bc_type` names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EndCondition {
    /// `"not-a-knot"`: the third derivative is continuous at the second (second-to-last) node, so
    /// the first two (last two) intervals are one cubic. SciPy's and toppra's default.
    NotAKnot,
    /// `"clamped"`: zero first derivative at the end.
    Clamped,
    /// `"natural"`: zero second derivative at the end.
    Natural,
}

impl EndCondition {
    /// Parses SciPy's name (`"not-a-knot"`, `"clamped"`, `"natural"`).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `what` for any other name.
    pub fn parse(what: &str, name: &str) -> Result<EndCondition> {
        match name {
            "not-a-knot" => Ok(EndCondition::NotAKnot),
            "clamped" => Ok(EndCondition::Clamped),
            "natural" => Ok(EndCondition::Natural),
            other => Err(Error::invalid(
                what,
                format!("must be \"not-a-knot\", \"clamped\" or \"natural\", got \"{other}\""),
            )),
        }
    }
}

/// The C² cubic spline through `(s_i, q_i)`, as `scipy.interpolate.CubicSpline(s, q, bc_type)`.
///
/// The unknowns are the slopes at the nodes: continuity of the second derivative at every interior
/// node gives the tridiagonal rows `h_i m_{i-1} + 2 (h_{i-1} + h_i) m_i + h_{i-1} m_{i+1} =
/// 3 (h_i d_{i-1} + h_{i-1} d_i)` (`h` the interval lengths, `d` the chord slopes, `m` the node
/// slopes), and each end adds one row for its [`EndCondition`] (de Boor, *A Practical Guide to
/// Splines*, ch. IV; SciPy's `CubicSpline`). One factorisation of the tridiagonal matrix (LU with
/// partial pivoting, [`BandMatrix`]) serves all six joints. As in SciPy, two nodes give the straight
/// line when an end is not-a-knot, and three nodes with not-a-knot at both ends give the parabola.
///
/// Largest joint value of a [`CubicSplinePath`] node [rad] (about 1600 turns): beyond it the
/// time scaling's squared path derivatives overflow (a node of 1e300 rad was reported as
/// "infeasible at s = 0").
pub const MAX_JOINT_VALUE: Real = 1e4;

/// The parameter is shifted to start at 0 ([`JointPath`]); [`CubicSplinePath::start`] keeps the first
/// node's `s`.
#[derive(Debug, Clone)]
pub struct CubicSplinePath {
    start: Real,
    /// Node parameters, shifted so that the first is 0.
    knots: Vec<Real>,
    /// Per interval, per joint: `[c0, c1, c2, c3]` of `q = c0 + c1 x + c2 x² + c3 x³`, `x = s - s_i`.
    coeffs: Vec<[Joints; 4]>,
}

impl CubicSplinePath {
    /// The spline through `q[i]` at `s[i]` with the given end conditions.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for fewer than two nodes, different lengths of `s` and `q`, or `s` not
    /// strictly increasing; [`Error::NonFinite`] for a non-finite value.
    pub fn new(
        s: &[Real],
        q: &[Joints],
        start: EndCondition,
        end: EndCondition,
    ) -> Result<CubicSplinePath> {
        let n = s.len();
        if n < 2 {
            return Err(Error::invalid(
                "s",
                format!("needs at least 2 nodes, got {n}"),
            ));
        }
        if q.len() != n {
            return Err(Error::invalid(
                "q",
                format!("has {} rows, expected one per node of s ({n})", q.len()),
            ));
        }
        check_finite("s", s)?;
        for (i, row) in q.iter().enumerate() {
            check_finite(&format!("q[{i}]"), row.as_slice())?;
        }
        if let Some(i) = (1..n).find(|&i| !(s[i] > s[i - 1])) {
            return Err(Error::invalid(
                "s",
                format!(
                    "must be strictly increasing: s[{}] = {} is not above s[{}] = {}",
                    i,
                    crate::error::num(s[i]),
                    i - 1,
                    crate::error::num(s[i - 1])
                ),
            ));
        }
        crate::interp::check_gaps("s", s)?;
        for (i, row) in q.iter().enumerate() {
            if let Some(j) = row.iter().position(|v| v.abs() > MAX_JOINT_VALUE) {
                return Err(Error::invalid(
                    format!("q[{i}][{j}]"),
                    format!(
                        "{} rad is beyond {} rad, more turns than any joint makes",
                        crate::error::num(row[j]),
                        crate::error::num(MAX_JOINT_VALUE)
                    ),
                ));
            }
        }
        let h: Vec<Real> = s.windows(2).map(|w| w[1] - w[0]).collect();
        let d: Vec<Joints> = (0..n - 1).map(|i| (q[i + 1] - q[i]) / h[i]).collect();
        let slopes = if n == 2 {
            two_node_slopes(&d[0], start, end)
        } else if n == 3 && start == EndCondition::NotAKnot && end == EndCondition::NotAKnot {
            // Not-a-knot twice at the middle node: the parabola through the three nodes.
            parabola_slopes(&h, &d)
        } else {
            solve_slopes(&h, &d, start, end)?
        };
        let coeffs = (0..n - 1)
            .map(|i| {
                let (m0, m1) = (slopes[i], slopes[i + 1]);
                let c2 = (d[i] * 3.0 - m0 * 2.0 - m1) / h[i];
                let c3 = (m0 + m1 - d[i] * 2.0) / (h[i] * h[i]);
                [q[i], m0, c2, c3]
            })
            .collect();
        Ok(CubicSplinePath {
            start: s[0],
            knots: s.iter().map(|&x| x - s[0]).collect(),
            coeffs,
        })
    }

    /// The `s` of the first node (the path parameter of this type starts at 0) [unit of s].
    pub fn start(&self) -> Real {
        self.start
    }

    /// The node parameters, shifted to start at 0 [unit of s].
    pub fn knots(&self) -> &[Real] {
        &self.knots
    }
}

fn two_node_slopes(d: &Joints, start: EndCondition, end: EndCondition) -> Vec<Joints> {
    // SciPy turns a not-a-knot end of a two-node spline into "first derivative = chord slope". Each
    // end is then a row `a0 m0 + a1 m1 = r d`; the two rows are solved by Cramer's rule.
    let (a0, a1, r0) = match start {
        EndCondition::NotAKnot => (1.0, 0.0, 1.0),
        EndCondition::Clamped => (1.0, 0.0, 0.0),
        EndCondition::Natural => (2.0, 1.0, 3.0),
    };
    let (b0, b1, r1) = match end {
        EndCondition::NotAKnot => (0.0, 1.0, 1.0),
        EndCondition::Clamped => (0.0, 1.0, 0.0),
        EndCondition::Natural => (1.0, 2.0, 3.0),
    };
    let det = a0 * b1 - a1 * b0;
    vec![
        d * ((r0 * b1 - a1 * r1) / det),
        d * ((a0 * r1 - r0 * b0) / det),
    ]
}

fn parabola_slopes(h: &[Real], d: &[Joints]) -> Vec<Joints> {
    // The parabola's slope is linear in s: the chord slopes are its values at the interval midpoints.
    let c = (d[1] - d[0]) / (0.5 * (h[0] + h[1]));
    vec![
        d[0] - c * (0.5 * h[0]),
        d[0] + c * (0.5 * h[0]),
        d[1] + c * (0.5 * h[1]),
    ]
}

fn solve_slopes(
    h: &[Real],
    d: &[Joints],
    start: EndCondition,
    end: EndCondition,
) -> Result<Vec<Joints>> {
    let n = h.len() + 1;
    let mut a = BandMatrix::zeros(n, 1, 1)?;
    let mut b = vec![0.0; n * DOF];
    let mut put =
        |row: usize, rhs: Joints| b[row * DOF..(row + 1) * DOF].copy_from_slice(rhs.as_slice());
    for i in 1..n - 1 {
        a.set_row(i, i - 1, &[h[i], 2.0 * (h[i - 1] + h[i]), h[i - 1]])?;
        put(i, (d[i - 1] * h[i] + d[i] * h[i - 1]) * 3.0);
    }
    match start {
        EndCondition::NotAKnot => {
            // q''' continuous at s_1, with m_2 eliminated through the row of node 1.
            let sum = h[0] + h[1];
            a.set_row(0, 0, &[h[1], sum])?;
            put(
                0,
                (d[0] * ((h[0] + 2.0 * sum) * h[1]) + d[1] * (h[0] * h[0])) / sum,
            );
        }
        EndCondition::Clamped => {
            a.set(0, 0, 1.0)?;
            put(0, Joints::zeros());
        }
        EndCondition::Natural => {
            // q''(s_0) = (6 d_0 - 4 m_0 - 2 m_1) / h_0 = 0.
            a.set_row(0, 0, &[2.0, 1.0])?;
            put(0, d[0] * 3.0);
        }
    }
    let (k, hl, hp) = (n - 1, h[n - 2], h[n - 3]);
    match end {
        EndCondition::NotAKnot => {
            let sum = hl + hp;
            a.set_row(k, k - 1, &[sum, hp])?;
            put(
                k,
                (d[n - 2] * ((hl + 2.0 * sum) * hp) + d[n - 3] * (hl * hl)) / sum,
            );
        }
        EndCondition::Clamped => {
            a.set(k, k, 1.0)?;
            put(k, Joints::zeros());
        }
        EndCondition::Natural => {
            // q''(s_n) = (-6 d + 2 m_{n-1} + 4 m_n) / h = 0.
            a.set_row(k, k - 1, &[1.0, 2.0])?;
            put(k, d[n - 2] * 3.0);
        }
    }
    a.factor()?.solve(&mut b, DOF)?;
    Ok(b.chunks_exact(DOF).map(Joints::from_column_slice).collect())
}

impl JointPath for CubicSplinePath {
    fn length(&self) -> Real {
        self.knots[self.knots.len() - 1]
    }

    fn breakpoints(&self) -> &[Real] {
        &self.knots
    }

    #[inline]
    fn eval(&self, s: Real) -> JointPathPoint {
        let k = &self.knots;
        let s = s.clamp(0.0, k[k.len() - 1]);
        // The interval whose left node is the last one at or below s (the last interval at the end).
        let i = k.partition_point(|&x| x <= s).clamp(1, k.len() - 1) - 1;
        self.eval_in(i, s)
    }

    #[inline]
    fn eval_sweep(&self, s: Real, hint: &mut usize) -> JointPathPoint {
        let k = &self.knots;
        let s = s.clamp(0.0, k[k.len() - 1]);
        let mut i = (*hint).min(k.len() - 2);
        if s < k[i] {
            i = k.partition_point(|&x| x <= s).clamp(1, k.len() - 1) - 1;
        } else {
            while i + 2 < k.len() && s >= k[i + 1] {
                i += 1;
            }
        }
        *hint = i;
        self.eval_in(i, s)
    }
}

impl CubicSplinePath {
    /// The spline on interval `i` at `s`.
    #[inline]
    fn eval_in(&self, i: usize, s: Real) -> JointPathPoint {
        let x = s - self.knots[i];
        let [c0, c1, c2, c3] = &self.coeffs[i];
        JointPathPoint {
            q: c0 + (c1 + (c2 + c3 * x) * x) * x,
            d1: c1 + (c2 * 2.0 + c3 * (3.0 * x)) * x,
            d2: c2 * 2.0 + c3 * (6.0 * x),
            d3: c3 * 6.0,
        }
    }
}

/// A joint path moved along by a time scaling: the joint trajectory `q(s(t))` with its derivatives
/// by the chain rule (see [`JointPath`]).
#[derive(Debug, Clone, Copy)]
pub struct ScaledPath<'a> {
    /// The geometry.
    pub path: &'a dyn JointPath,
    /// The timing along it.
    pub scaling: &'a dyn TimeScaling,
}

impl ScaledPath<'_> {
    /// The state at `t` [s] and the path time `(s, sd, sdd, sddd)` there.
    #[inline]
    pub fn state(&self, t: Real, state: &mut State) -> PathTime {
        let pt = self.scaling.at(t);
        let p = self.path.eval(pt.s);
        state.t = t.clamp(0.0, self.scaling.duration());
        state.q = p.q;
        state.qd = p.d1 * pt.sd;
        state.qdd = p.d1 * pt.sdd + p.d2 * (pt.sd * pt.sd);
        state.qddd =
            p.d1 * pt.sddd + p.d2 * (3.0 * pt.sd * pt.sdd) + p.d3 * (pt.sd * pt.sd * pt.sd);
        pt
    }
}

impl Trajectory for ScaledPath<'_> {
    fn start_time(&self) -> Real {
        0.0
    }
    fn end_time(&self) -> Real {
        self.scaling.duration()
    }
    fn at_time(&self, t: Real, state: &mut State) {
        self.state(t, state);
    }
}
