//! Piecewise linear interpolation (C0), for reference: the straight joint-space segments between the
//! nodes, with the velocity of each segment and zero acceleration (the true acceleration is impulses
//! at the nodes).

use super::{Interpolant, Pieces, check_block, check_dim, check_times};
use crate::error::Result;
use crate::math::Real;

/// Straight segments between consecutive nodes in every channel.
///
/// ```
/// use burnish::interp::Linear;
/// let l = Linear::new(&[0.0, 2.0], &[1.0, 3.0], 1)?;
/// let mut q = [0.0; 2];
/// l.eval_upto(0.5, 1, &mut q);
/// assert_eq!(q, [1.5, 1.0]);
/// # Ok::<(), burnish::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Linear {
    t: Vec<Real>,
    q: Vec<Real>,
    /// Segment velocities, `(nodes - 1) x dim` [rad/s].
    v: Vec<Real>,
    dim: usize,
}

impl Linear {
    /// Through the nodes `(t[i], q[i*dim..][..dim])`: times [s] at least 2 and strictly increasing,
    /// values [rad] row-major.
    ///
    /// # Errors
    /// [`crate::Error::InvalidInput`] for fewer than 2 nodes, non-finite or not strictly increasing
    /// times, non-finite values (naming the node and channel), a length of `q` that disagrees with
    /// `dim`, or `dim = 0`.
    pub fn new(t: &[Real], q: &[Real], dim: usize) -> Result<Linear> {
        check_dim(dim)?;
        check_times(t)?;
        check_block("q", q, t.len(), dim, "node", 0)?;
        let n = t.len() - 1;
        let mut v = Vec::with_capacity(n * dim);
        for i in 0..n {
            let h = t[i + 1] - t[i];
            for c in 0..dim {
                v.push((q[(i + 1) * dim + c] - q[i * dim + c]) / h);
            }
        }
        Ok(Linear {
            t: t.to_vec(),
            q: q.to_vec(),
            v,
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

    /// First node time [s].
    pub fn start_time(&self) -> Real {
        self.t[0]
    }

    /// Last node time [s].
    pub fn end_time(&self) -> Real {
        self.t[self.t.len() - 1]
    }

    /// The `deriv`-th derivative at `t` [s] (clamped) into `out[..dim]`: the value, the velocity of
    /// the segment (the right one at a node), zero above order 1.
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

    /// The `deriv`-th derivative at each of `times` [s] into `out[..times.len() * dim]`, time-major.
    ///
    /// # Panics
    /// If `out` is shorter than `times.len() * dim`.
    pub fn eval_sorted(&self, times: &[Real], deriv: usize, out: &mut [Real]) {
        self.eval_sorted_at(times, deriv, out);
    }

    #[inline(always)]
    fn eval_in(&self, i: usize, x: Real, deriv: usize, out: &mut [Real]) {
        let dim = self.dim;
        let (q, v) = (
            &self.q[i * dim..(i + 1) * dim],
            &self.v[i * dim..(i + 1) * dim],
        );
        let s = x - self.t[i];
        for c in 0..dim {
            out[c] = match deriv {
                0 => q[c] + v[c] * s,
                1 => v[c],
                _ => 0.0,
            };
        }
    }
}

impl Pieces for Linear {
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

impl Interpolant for Linear {
    fn dim(&self) -> usize {
        self.dim
    }
    fn start_time(&self) -> Real {
        Linear::start_time(self)
    }
    fn end_time(&self) -> Real {
        Linear::end_time(self)
    }
    fn max_order(&self) -> usize {
        1
    }
    fn eval(&self, t: Real, deriv: usize, out: &mut [Real]) {
        Linear::eval(self, t, deriv, out)
    }
    fn eval_upto(&self, t: Real, max_deriv: usize, out: &mut [Real]) {
        Linear::eval_upto(self, t, max_deriv, out)
    }
    fn eval_sorted(&self, times: &[Real], deriv: usize, out: &mut [Real]) {
        Linear::eval_sorted(self, times, deriv, out)
    }
}
