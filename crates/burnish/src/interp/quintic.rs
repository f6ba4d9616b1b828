//! Piecewise quintic polynomials through the nodes (the paper's Eq. 21-22).
//!
//! On segment `i`, with `s = t - t_i` and `h = t_{i+1} - t_i`, each channel is
//! `q(s) = a0 + a1 s + a2 s^2 + a3 s^3 + a4 s^4 + a5 s^5` (Eq. 21) whose position, velocity and
//! acceleration equal the node values at both ends (Eq. 22). Solving Eq. 22 with
//! `dq = q1 - q0`:
//!
//! ```text
//! a0 = q0        a1 = qd0        a2 = qdd0 / 2
//! a3 = ( 20 dq - (8 qd1 + 12 qd0) h - (3 qdd0 -   qdd1) h^2) / (2 h^3)
//! a4 = (-30 dq + (14 qd1 + 16 qd0) h + (3 qdd0 - 2 qdd1) h^2) / (2 h^4)
//! a5 = ( 12 dq -  6 (qd1 +   qd0) h + (  qdd1 -   qdd0) h^2) / (2 h^5)
//! ```
//!
//! The curve is C2 at the nodes; its third derivative (jerk) generally jumps there (paper-notes item 8:
//! not C4 as the paper states).

use super::{Interpolant, Pieces, check_block, check_dim, check_times};
use crate::error::Result;
use crate::math::Real;

/// Number of coefficients per segment and channel (degree 5).
const NC: usize = 6;

/// `FALLING[d][j] = j! / (j - d)!`, the factor of `a_j s^(j-d)` in the `d`-th derivative.
const FALLING: [[Real; NC]; NC] = [
    [1.0, 1.0, 1.0, 1.0, 1.0, 1.0],
    [0.0, 1.0, 2.0, 3.0, 4.0, 5.0],
    [0.0, 0.0, 2.0, 6.0, 12.0, 20.0],
    [0.0, 0.0, 0.0, 6.0, 24.0, 60.0],
    [0.0, 0.0, 0.0, 0.0, 24.0, 120.0],
    [0.0, 0.0, 0.0, 0.0, 0.0, 120.0],
];

/// A C2 piecewise quintic through nodes with given position, velocity and acceleration (Eq. 21-22).
///
/// ```
/// use burnish::interp::PiecewiseQuintic;
/// // Rest to rest from 0 to 1 rad in 1 s: the classic 10 s^3 - 15 s^4 + 6 s^5.
/// let p = PiecewiseQuintic::new(&[0.0, 1.0], &[0.0, 1.0], &[0.0, 0.0], &[0.0, 0.0], 1)?;
/// let mut q = [0.0];
/// p.eval(0.5, 0, &mut q);
/// assert!((q[0] - 0.5).abs() < 1e-15);
/// # Ok::<(), burnish::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct PiecewiseQuintic {
    t: Vec<Real>,
    /// Segment-major, then channel, then power: `coefs[(i * dim + c) * 6 + j] = a_j`.
    coefs: Vec<Real>,
    dim: usize,
}

impl PiecewiseQuintic {
    /// One quintic per segment from `q`, `qd`, `qdd` at its two nodes (Eq. 22).
    ///
    /// `t`: node times [s], at least 2, strictly increasing; `q`, `qd`, `qdd`: `t.len() x dim`
    /// row-major [rad, rad/s, rad/s²].
    ///
    /// # Errors
    /// [`crate::Error::InvalidInput`] for fewer than 2 nodes, non-finite or not strictly increasing
    /// times, non-finite values (naming the array, node and channel), slice lengths that disagree
    /// with `dim`, or `dim = 0`.
    pub fn new(
        t: &[Real],
        q: &[Real],
        qd: &[Real],
        qdd: &[Real],
        dim: usize,
    ) -> Result<PiecewiseQuintic> {
        check_dim(dim)?;
        check_times(t)?;
        let nodes = t.len();
        check_block("q", q, nodes, dim, "node", 0)?;
        check_block("qd", qd, nodes, dim, "node", 0)?;
        check_block("qdd", qdd, nodes, dim, "node", 0)?;
        let segments = nodes - 1;
        let mut coefs = Vec::with_capacity(segments * dim * NC);
        for i in 0..segments {
            let h = t[i + 1] - t[i];
            let (h2, h3) = (h * h, h * h * h);
            let (h4, h5) = (h3 * h, h3 * h2);
            for c in 0..dim {
                let (a, b) = (i * dim + c, (i + 1) * dim + c);
                let dq = q[b] - q[a];
                let (v0, v1, a0, a1) = (qd[a], qd[b], qdd[a], qdd[b]);
                coefs.extend_from_slice(&[
                    q[a],
                    v0,
                    0.5 * a0,
                    (20.0 * dq - (8.0 * v1 + 12.0 * v0) * h - (3.0 * a0 - a1) * h2) / (2.0 * h3),
                    (-30.0 * dq + (14.0 * v1 + 16.0 * v0) * h + (3.0 * a0 - 2.0 * a1) * h2)
                        / (2.0 * h4),
                    (12.0 * dq - 6.0 * (v1 + v0) * h + (a1 - a0) * h2) / (2.0 * h5),
                ]);
            }
        }
        Ok(PiecewiseQuintic {
            t: t.to_vec(),
            coefs,
            dim,
        })
    }

    /// Number of channels.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// The node times [s].
    pub fn node_times(&self) -> &[Real] {
        &self.t
    }

    /// The coefficients `a0..a5` (Eq. 21) of segment `i`, channel `c`, in powers of `s = t - t_i`
    /// [rad/s^j]; `None` if out of range.
    pub fn segment_coefficients(&self, i: usize, c: usize) -> Option<&[Real; 6]> {
        if i + 1 >= self.t.len() || c >= self.dim {
            return None;
        }
        let k = (i * self.dim + c) * NC;
        self.coefs[k..k + NC].try_into().ok()
    }

    /// First node time [s].
    pub fn start_time(&self) -> Real {
        self.t[0]
    }

    /// Last node time [s].
    pub fn end_time(&self) -> Real {
        self.t[self.t.len() - 1]
    }

    /// The `deriv`-th derivative at `t` [s] (clamped to the node range) into `out[..dim]`
    /// [rad/s^deriv]; zero for `deriv > 5`. Horner's rule on the derivative's coefficients.
    ///
    /// # Panics
    /// If `out.len() < dim`.
    pub fn eval(&self, t: Real, deriv: usize, out: &mut [Real]) {
        self.eval_at(t, deriv, out);
    }

    /// Derivatives `0..=max_deriv` at `t` [s] into `out[..(max_deriv + 1) * dim]`, order-major.
    ///
    /// # Panics
    /// If `out` is shorter than `(max_deriv + 1) * dim`.
    pub fn eval_upto(&self, t: Real, max_deriv: usize, out: &mut [Real]) {
        self.eval_upto_at(t, max_deriv, out);
    }

    /// The `deriv`-th derivative at each of `times` [s] into `out[..times.len() * dim]`, time-major;
    /// walks the segments forward for sorted times.
    ///
    /// # Panics
    /// If `out` is shorter than `times.len() * dim`.
    pub fn eval_sorted(&self, times: &[Real], deriv: usize, out: &mut [Real]) {
        self.eval_sorted_at(times, deriv, out);
    }

    #[inline(always)]
    fn eval_in(&self, i: usize, x: Real, deriv: usize, out: &mut [Real]) {
        if deriv >= NC {
            out.fill(0.0);
            return;
        }
        let s = x - self.t[i];
        let f = &FALLING[deriv];
        let block = &self.coefs[i * self.dim * NC..(i + 1) * self.dim * NC];
        for (o, a) in out.iter_mut().zip(block.chunks_exact(NC)) {
            let mut acc = f[NC - 1] * a[NC - 1];
            for j in (deriv..NC - 1).rev() {
                acc = acc * s + f[j] * a[j];
            }
            *o = acc;
        }
    }
}

impl Pieces for PiecewiseQuintic {
    fn breaks(&self) -> &[Real] {
        &self.t
    }
    fn channels(&self) -> usize {
        self.dim
    }
    #[inline(always)]
    fn eval_piece(&self, i: usize, x: Real, deriv: usize, out: &mut [Real]) {
        self.eval_in(i, x, deriv, out);
    }
}

impl Interpolant for PiecewiseQuintic {
    fn dim(&self) -> usize {
        self.dim
    }
    fn start_time(&self) -> Real {
        PiecewiseQuintic::start_time(self)
    }
    fn end_time(&self) -> Real {
        PiecewiseQuintic::end_time(self)
    }
    fn max_order(&self) -> usize {
        5
    }
    fn eval(&self, t: Real, deriv: usize, out: &mut [Real]) {
        PiecewiseQuintic::eval(self, t, deriv, out)
    }
    fn eval_upto(&self, t: Real, max_deriv: usize, out: &mut [Real]) {
        PiecewiseQuintic::eval_upto(self, t, max_deriv, out)
    }
    fn eval_sorted(&self, times: &[Real], deriv: usize, out: &mut [Real]) {
        PiecewiseQuintic::eval_sorted(self, times, deriv, out)
    }
}
