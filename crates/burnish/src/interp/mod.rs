//! Joint interpolation through nodes (the paper's Section 2.2-2.3): linear, LSPB, piecewise quintic,
//! quintic B-spline.
//!
//! Every interpolant is generic in the number of channels `dim` (joints): node data are row-major
//! `&[Real]` slices with `dim` values per node, times in seconds, positions in radians. Construction
//! validates the input once and allocates once; evaluation writes into caller-owned slices and never
//! allocates, so it can run in per-sample loops.
//!
//! | Type | Continuity | Paper |
//! |---|---|---|
//! | [`Linear`] | C0 | reference only |
//! | [`Lspb`] | C1, passes near (not through) interior nodes | "no interpolation" stand-in (paper-notes item 11) |
//! | [`PiecewiseQuintic`] | C2, meets q, qd, qdd at every node | Eq. 21-22 |
//! | [`BSpline`] | C^{k-1} (C4 for the default k = 5) | Eq. 23 |
//!
//! [`Interpolant`] evaluates any of them uniformly, and [`JointTrajectory`] turns a six-channel one
//! into a [`Trajectory`].
//!
//! Times outside `[start_time, end_time]` are clamped to the range, as [`Trajectory::at_time`]
//! specifies: an interpolant is not extrapolated. A NaN time gives NaN outputs.
//!
//! ```
//! use burnish::interp::{BSpline, Interpolant};
//! // Three nodes, one channel, quintic with rest-to-rest ends (velocity and acceleration zero).
//! let t = [0.0, 1.0, 2.0];
//! let q = [0.0, 0.5, 1.0];
//! let spline = BSpline::interpolate(&t, &q, 1, 5, &[0.0, 0.0], &[0.0, 0.0])?;
//! let mut out = [0.0; 3];
//! spline.eval_upto(1.0, 2, &mut out); // q, qd, qdd at t = 1 s
//! assert!((out[0] - 0.5).abs() < 1e-12);
//! # Ok::<(), burnish::Error>(())
//! ```

pub mod banded;
pub mod bspline;
pub mod linear;
pub mod lspb;
pub mod quintic;

pub use banded::{BandLu, BandMatrix, BandWorkspace};
pub use bspline::{
    BSpline, BSplineView, DEFAULT_DEGREE, EndConditions, EndDerivative, MAX_DEGREE, OutOfRange,
};
pub use linear::Linear;
pub use lspb::{DEFAULT_BLEND_FRACTION, Lspb};
pub use quintic::PiecewiseQuintic;

use crate::error::{Error, Result, approx, num};
use crate::math::{DOF, Joints, Real};
use crate::trajectory::{State, Trajectory};

/// Uniform evaluation of the joint interpolants of this module.
///
/// Output layout: [`eval`](Interpolant::eval) writes `dim` values; [`eval_upto`](Interpolant::eval_upto)
/// writes derivative orders `0..=max_deriv`, order-major (`out[d * dim + c]` is the `d`-th derivative
/// of channel `c`, in rad/s^d); [`eval_sorted`](Interpolant::eval_sorted) writes `dim` values per time,
/// time-major. Orders above [`max_order`](Interpolant::max_order) are identically zero and written as
/// zero. Output slices longer than needed are left untouched beyond the written part.
///
/// # Panics
/// If an output slice is shorter than the layout above requires (a programming error, like an index
/// out of bounds). Times are clamped into range, so no time value panics.
pub trait Interpolant: Send + Sync {
    /// Number of channels (joints).
    fn dim(&self) -> usize;
    /// First node time [s].
    fn start_time(&self) -> Real;
    /// Last node time [s].
    fn end_time(&self) -> Real;
    /// Highest derivative order that is not identically zero (the polynomial degree per piece).
    fn max_order(&self) -> usize;
    /// The `deriv`-th time derivative at `t` [s] into `out[..dim]` [rad/s^deriv].
    fn eval(&self, t: Real, deriv: usize, out: &mut [Real]);
    /// Derivatives `0..=max_deriv` at `t` [s] into `out[..(max_deriv + 1) * dim]`, order-major.
    fn eval_upto(&self, t: Real, max_deriv: usize, out: &mut [Real]);
    /// The `deriv`-th derivative at each of `times` [s] into `out[..times.len() * dim]`, time-major.
    ///
    /// Fastest for non-decreasing times (the piece is found by walking forward), correct for any.
    fn eval_sorted(&self, times: &[Real], deriv: usize, out: &mut [Real]);
    /// Duration [s].
    fn duration(&self) -> Real {
        self.end_time() - self.start_time()
    }
}

/// A six-channel [`Interpolant`] seen as a joint [`Trajectory`] (q, qd, qdd, qddd of the arm).
#[derive(Debug, Clone, PartialEq)]
pub struct JointTrajectory<I> {
    inner: I,
}

impl<I: Interpolant> JointTrajectory<I> {
    /// Wraps `inner`.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] if `inner` does not have exactly [`DOF`] channels.
    pub fn new(inner: I) -> Result<JointTrajectory<I>> {
        if inner.dim() != DOF {
            return Err(Error::invalid(
                "interpolant",
                format!(
                    "has {} channels, a joint trajectory needs {DOF}",
                    inner.dim()
                ),
            ));
        }
        Ok(JointTrajectory { inner })
    }

    /// The wrapped interpolant.
    pub fn inner(&self) -> &I {
        &self.inner
    }
}

impl<I: Interpolant> Trajectory for JointTrajectory<I> {
    fn start_time(&self) -> Real {
        self.inner.start_time()
    }
    fn end_time(&self) -> Real {
        self.inner.end_time()
    }
    fn at_time(&self, t: Real, state: &mut State) {
        let mut buf = [0.0; 4 * DOF];
        self.inner.eval_upto(t, 3, &mut buf);
        state.t = t.clamp(self.start_time(), self.end_time());
        state.q = Joints::from_column_slice(&buf[..DOF]);
        state.qd = Joints::from_column_slice(&buf[DOF..2 * DOF]);
        state.qdd = Joints::from_column_slice(&buf[2 * DOF..3 * DOF]);
        state.qddd = Joints::from_column_slice(&buf[3 * DOF..]);
    }
}

// ---------------------------------------------------------------------------------------------------
// Validation shared by the constructors.

/// `dim >= 1`.
pub(crate) fn check_dim(dim: usize) -> Result<()> {
    if dim == 0 {
        return Err(Error::invalid(
            "dim",
            "the number of channels must be at least 1",
        ));
    }
    Ok(())
}

/// Largest ratio of the node times' span to their smallest gap [-]: beyond it the collocation
/// systems of the splines are singular to working precision.
pub const MAX_GAP_RATIO: Real = 1e12;

/// Smallest gap between node times (1e-20 s: far below any controller's period; the splines divide
/// by its seventh power).
pub const MIN_GAP: Real = 1e-20;

/// Largest magnitude of a node value or end derivative: the splines' derivatives divide it by powers
/// of the node gaps and the timing squares them, so values near `f64::MAX` overflow (a node of 1e300
/// gave coefficients of 3e300).
pub const MAX_ABS_VALUE: Real = 1e100;

/// At least two finite, strictly increasing node times, whose smallest gap is at most
/// [`MAX_GAP_RATIO`] times smaller than their span and at least [`MIN_GAP`].
pub(crate) fn check_times(t: &[Real]) -> Result<()> {
    if t.len() < 2 {
        return Err(Error::invalid(
            "t",
            format!("needs at least 2 nodes, got {}", t.len()),
        ));
    }
    // Branch-free scans first (they vectorise); the offending index only on failure.
    if !t.iter().fold(true, |ok, v| ok & v.is_finite())
        && let Some(i) = t.iter().position(|v| !v.is_finite())
    {
        return Err(Error::invalid(
            "t",
            format!("node {i} is not finite ({})", t[i]),
        ));
    }
    if !t.windows(2).fold(true, |ok, w| ok & (w[1] > w[0]))
        && let Some(i) = (1..t.len()).find(|&i| !(t[i] > t[i - 1]))
    {
        return Err(Error::invalid(
            "t",
            format!(
                "times must be strictly increasing: t[{i}] = {} is not greater than t[{}] = {}",
                num(t[i]),
                i - 1,
                num(t[i - 1])
            ),
        ));
    }
    check_gaps("t", t)
}

/// The gaps of strictly increasing nodes `t` (named `key` in errors): the smallest at least
/// [`MIN_GAP`] and at most [`MAX_GAP_RATIO`] times smaller than the span.
pub(crate) fn check_gaps(key: &str, t: &[Real]) -> Result<()> {
    // Gaps of wildly different sizes: the collocation systems lose every digit (t = [0, ..., 5,
    // 1e300] gave "pivot 0 in column 7"), so say which gap it is.
    let span = t[t.len() - 1] - t[0];
    let min_gap = t.windows(2).fold(Real::INFINITY, |m, w| m.min(w[1] - w[0]));
    // The smallest gap's index, only when a bound fails: the scan above is branch-free.
    let at_min = || (1..t.len()).find(|&i| t[i] - t[i - 1] == min_gap);
    if !(min_gap >= MIN_GAP)
        && let Some(i) = at_min()
    {
        return Err(Error::invalid(
            key,
            format!(
                "the gap from {key}[{}] = {} to {key}[{i}] = {} is {}; at least {} (the derivatives \
                 divide by powers of the gaps and would overflow)",
                i - 1,
                num(t[i - 1]),
                num(t[i]),
                approx(min_gap),
                approx(MIN_GAP)
            ),
        ));
    }
    if !(span <= MAX_GAP_RATIO * min_gap)
        && let Some(i) = at_min()
    {
        return Err(Error::invalid(
            key,
            format!(
                "the smallest gap, {key}[{}] = {} to {key}[{i}] = {}, is {} of the span from {key}[0] = {} \
                 to {key}[{}] = {}; it may be at most {} times smaller (the interpolation systems \
                 cannot be solved)",
                i - 1,
                num(t[i - 1]),
                num(t[i]),
                approx(min_gap / span),
                num(t[0]),
                t.len() - 1,
                num(t[t.len() - 1]),
                approx(MAX_GAP_RATIO)
            ),
        ));
    }
    Ok(())
}

/// `values` holds `rows x dim` numbers (not checked for finiteness).
pub(crate) fn check_shape(
    name: &str,
    values: &[Real],
    rows: usize,
    dim: usize,
    row_name: &str,
) -> Result<()> {
    let expected = rows.checked_mul(dim);
    if expected != Some(values.len()) {
        let reason = match expected {
            Some(e) => format!(
                "has {} values, expected {e} ({rows} {row_name}s x {dim} channels)",
                values.len()
            ),
            None => format!("{rows} {row_name}s x {dim} channels overflows"),
        };
        return Err(Error::invalid(name, reason));
    }
    Ok(())
}

/// `values` holds `rows x dim` finite numbers; errors name the array, the row and the channel.
/// `row_name` says what a row is ("node", "order").
pub(crate) fn check_block(
    name: &str,
    values: &[Real],
    rows: usize,
    dim: usize,
    row_name: &str,
    first_row: usize,
) -> Result<()> {
    check_shape(name, values, rows, dim, row_name)?;
    // A branch-free scan first (it vectorises); the position only on failure.
    if !values
        .iter()
        .fold(true, |ok, v| ok & (v.abs() <= MAX_ABS_VALUE))
        && let Some(k) = values.iter().position(|v| !(v.abs() <= MAX_ABS_VALUE))
    {
        let (row, channel, v) = (k / dim + first_row, k % dim, values[k]);
        let reason = if v.is_finite() {
            format!(
                "{row_name} {row}, channel {channel} is {}, beyond {} in magnitude (its \
                 derivatives would overflow)",
                num(v),
                approx(MAX_ABS_VALUE)
            )
        } else {
            format!("{row_name} {row}, channel {channel} is not finite ({v})")
        };
        return Err(Error::invalid(name, reason));
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------------
// Locating the piece that contains a time.

/// The segment `i` with `nodes[i] <= x < nodes[i + 1]` (right-continuous), the last segment for
/// `x >= nodes[last]`, segment 0 for `x < nodes[0]` or NaN. `nodes.len() >= 2`.
#[inline]
pub(crate) fn segment(nodes: &[Real], x: Real) -> usize {
    let count = nodes.partition_point(|&v| v <= x);
    count.saturating_sub(1).min(nodes.len() - 2)
}

/// As [`segment`], starting from a previous answer `hint`: O(1) when `x` lies in the hinted segment or
/// the next one (sorted evaluation), O(log distance) by galloping forward otherwise (a binary search
/// over the whole rest would touch cold memory far ahead), a binary search when `x` lies behind.
#[inline(always)]
pub(crate) fn segment_from(nodes: &[Real], hint: usize, x: Real) -> usize {
    let last = nodes.len() - 2;
    let i = hint.min(last);
    if nodes[i] <= x {
        if i == last || x < nodes[i + 1] {
            return i;
        }
        if i + 1 == last || x < nodes[i + 2] {
            return i + 1;
        }
        // nodes[i + 2] <= x: double the step until it brackets x.
        let mut lo = i + 2;
        let mut step = 2;
        loop {
            let probe = lo + step;
            if probe > last || x < nodes[probe] {
                let hi = probe.min(last + 1);
                return lo + segment(&nodes[lo..=hi], x);
            }
            lo = probe;
            step *= 2;
        }
    }
    segment(nodes, x)
}

/// Piecewise interpolants evaluated one node interval at a time (linear, LSPB, quintic): each type
/// evaluates a piece, and the provided methods do the clamping, the piece search and the output
/// layout of [`Interpolant`].
pub(crate) trait Pieces {
    /// The node times [s].
    fn breaks(&self) -> &[Real];
    /// Number of channels.
    fn channels(&self) -> usize;
    /// The `deriv`-th derivative on interval `i` at `x` (in range) into `out[..dim]`.
    fn eval_piece(&self, i: usize, x: Real, deriv: usize, out: &mut [Real]);

    /// [`Interpolant::eval`].
    #[inline]
    fn eval_at(&self, t: Real, deriv: usize, out: &mut [Real]) {
        let (b, dim) = (self.breaks(), self.channels());
        check_out(out, dim);
        let x = t.clamp(b[0], b[b.len() - 1]);
        self.eval_piece(segment(b, x), x, deriv, &mut out[..dim]);
    }

    /// [`Interpolant::eval_upto`].
    #[inline]
    fn eval_upto_at(&self, t: Real, max_deriv: usize, out: &mut [Real]) {
        let (b, dim) = (self.breaks(), self.channels());
        check_out(out, (max_deriv + 1).saturating_mul(dim));
        let x = t.clamp(b[0], b[b.len() - 1]);
        let i = segment(b, x);
        for d in 0..=max_deriv {
            self.eval_piece(i, x, d, &mut out[d * dim..(d + 1) * dim]);
        }
    }

    /// [`Interpolant::eval_sorted`]: walks the intervals forward for sorted times.
    #[inline]
    fn eval_sorted_at(&self, times: &[Real], deriv: usize, out: &mut [Real]) {
        let (b, dim) = (self.breaks(), self.channels());
        check_out(out, times.len().saturating_mul(dim));
        let mut i = 0;
        for (&t, o) in times.iter().zip(out.chunks_exact_mut(dim)) {
            let x = t.clamp(b[0], b[b.len() - 1]);
            i = segment_from(b, i, x);
            self.eval_piece(i, x, deriv, o);
        }
    }
}

/// Checks an output slice length (a caller bug, so a panic with a clear message).
#[inline(always)]
#[track_caller]
pub(crate) fn check_out(out: &[Real], needed: usize) {
    assert!(
        out.len() >= needed,
        "output slice has {} values, {needed} needed",
        out.len()
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_search_is_right_continuous_and_clamped() {
        let nodes = [0.0, 1.0, 2.0, 4.0];
        assert_eq!(segment(&nodes, -1.0), 0);
        assert_eq!(segment(&nodes, 0.0), 0);
        assert_eq!(segment(&nodes, 0.5), 0);
        assert_eq!(segment(&nodes, 1.0), 1);
        assert_eq!(segment(&nodes, 3.9), 2);
        assert_eq!(segment(&nodes, 4.0), 2);
        assert_eq!(segment(&nodes, 5.0), 2);
        assert_eq!(segment(&nodes, Real::NAN), 0);
        for hint in 0..5 {
            for x in [-1.0, 0.0, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 9.0, Real::NAN] {
                assert_eq!(
                    segment_from(&nodes, hint, x),
                    segment(&nodes, x),
                    "{hint} {x}"
                );
            }
        }
        // Galloping over long distances, from every kind of hint.
        let long: Vec<Real> = (0..1000).map(|i| (i as Real).powf(1.3)).collect();
        let last = *long.last().unwrap();
        for k in 0..3000 {
            let x = last * ((k * 7919) % 3001) as Real / 3000.0 - 1.0;
            let hint = (k * 104_729) % 1100;
            assert_eq!(
                segment_from(&long, hint, x),
                segment(&long, x),
                "{hint} {x}"
            );
        }
        assert_eq!(segment(&[0.0, 1.0], 0.7), 0);
        assert_eq!(segment_from(&[0.0, 1.0], 3, 1.0), 0);
    }
}
