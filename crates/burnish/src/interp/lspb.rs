//! Linear segments with parabolic blends (LSPB) through the nodes: the controller-style baseline that
//! stands in for the paper's "no interpolation" (paper-notes item 11; RobotStudio hands the raw nodes
//! to the controller, which blends them itself).
//!
//! Per channel, segment `i` is the line through nodes `i` and `i + 1`, with velocity
//! `v_i = (q_{i+1} - q_i) / (t_{i+1} - t_i)`. At each interior node `i` a parabola of duration
//! `b_i = min(blend_time, min(t_i - t_{i-1}, t_{i+1} - t_i) / 2)`, centred on `t_i`, joins the two lines
//! tangentially with constant acceleration `(v_i - v_{i-1}) / b_i` (Biagiotti & Melchiorri,
//! *Trajectory Planning for Automatic Machines and Robots*, 2008, §4.2 "linear trajectory with
//! circular/parabolic blends"; Craig, *Introduction to Robotics*, §7.3). Half-widths of at most a
//! quarter of each neighbouring segment keep consecutive blends apart. The ends are not blended: the
//! curve starts at `q_0` with velocity `v_0` and ends at `q_n` with `v_{n-1}`.
//!
//! Because the blend cuts the corner, the curve passes **near, not through**, the interior nodes: at
//! `t_i` it is `q_i + (v_i - v_{i-1}) b_i / 8`, so the miss is `|v_i - v_{i-1}| b_i / 8`
//! ([`Lspb::node_deviation_bound`]). It is C1; acceleration is piecewise constant (zero on the lines)
//! and jumps at blend ends, so jerk is zero except for impulses there, which evaluation reports as 0.

use super::{Interpolant, Pieces, check_block, check_dim, check_times};
use crate::error::{Error, Result};
use crate::math::Real;

/// Default blend duration as a fraction of the median node spacing [-]: 40 %, so that on evenly
/// spaced nodes the lines keep 60 % of each segment and the blends do not reach the half-way limit.
pub const DEFAULT_BLEND_FRACTION: Real = 0.4;

/// Linear segments with parabolic blends at the interior nodes (controller-style baseline).
///
/// ```
/// use burnish::interp::Lspb;
/// // A corner: up at 1 rad/s, then flat. Blend 0.4 s around t = 1 s.
/// let p = Lspb::with_blend_time(&[0.0, 1.0, 2.0], &[0.0, 1.0, 1.0], 1, 0.4)?;
/// let mut q = [0.0; 3];
/// p.eval_upto(1.0, 2, &mut q);
/// assert!((q[0] - (1.0 - 0.4 / 8.0)).abs() < 1e-15); // misses the node by |dv| b / 8
/// assert!((q[1] - 0.5).abs() < 1e-15 && (q[2] + 2.5).abs() < 1e-15);
/// # Ok::<(), burnish::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Lspb {
    t: Vec<Real>,
    q: Vec<Real>,
    /// Segment velocities, `(nodes - 1) x dim` [rad/s].
    v: Vec<Real>,
    /// Blend duration at each node (0 at the two ends) [s].
    blend: Vec<Real>,
    dim: usize,
}

impl Lspb {
    /// LSPB with the default blend time: [`DEFAULT_BLEND_FRACTION`] of the median node spacing.
    ///
    /// `t`: node times [s], at least 2, strictly increasing; `q`: `t.len() x dim` row-major [rad].
    ///
    /// # Errors
    /// As [`Lspb::with_blend_time`].
    pub fn new(t: &[Real], q: &[Real], dim: usize) -> Result<Lspb> {
        check_times(t)?;
        Lspb::with_blend_time(t, q, dim, Lspb::default_blend_time(t))
    }

    /// [`DEFAULT_BLEND_FRACTION`] times the median spacing of `t` [s] (the mean of the two middle
    /// spacings for an even count); 0 for fewer than 2 times.
    pub fn default_blend_time(t: &[Real]) -> Real {
        if t.len() < 2 {
            return 0.0;
        }
        let mut dt: Vec<Real> = t.windows(2).map(|w| w[1] - w[0]).collect();
        dt.sort_by(|a, b| a.total_cmp(b));
        let m = dt.len();
        let median = if m % 2 == 1 {
            dt[m / 2]
        } else {
            0.5 * (dt[m / 2 - 1] + dt[m / 2])
        };
        DEFAULT_BLEND_FRACTION * median
    }

    /// LSPB with blends of at most `blend_time` [s] (each limited to half its shorter neighbouring
    /// segment). `blend_time = 0` gives the piecewise linear curve.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for fewer than 2 nodes, non-finite or not strictly increasing times,
    /// non-finite values (naming the node and channel), a length of `q` that disagrees with `dim`,
    /// `dim = 0`, or a negative or non-finite `blend_time`.
    pub fn with_blend_time(t: &[Real], q: &[Real], dim: usize, blend_time: Real) -> Result<Lspb> {
        check_dim(dim)?;
        check_times(t)?;
        check_block("q", q, t.len(), dim, "node", 0)?;
        if !(blend_time.is_finite() && blend_time >= 0.0) {
            return Err(Error::invalid(
                "blend_time",
                format!("must be finite and non-negative, got {blend_time} s"),
            ));
        }
        let n = t.len() - 1;
        let mut v = Vec::with_capacity(n * dim);
        for i in 0..n {
            let h = t[i + 1] - t[i];
            for c in 0..dim {
                v.push((q[(i + 1) * dim + c] - q[i * dim + c]) / h);
            }
        }
        let mut blend = vec![0.0; n + 1];
        for i in 1..n {
            let shorter = (t[i] - t[i - 1]).min(t[i + 1] - t[i]);
            blend[i] = blend_time.min(0.5 * shorter);
        }
        Ok(Lspb {
            t: t.to_vec(),
            q: q.to_vec(),
            v,
            blend,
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

    /// Blend duration at each node [s]; 0 at the first and last node.
    pub fn blend_times(&self) -> &[Real] {
        &self.blend
    }

    /// `|v_i - v_{i-1}| b_i / 8`, how far the curve passes from interior node `i` in channel `c`
    /// [rad] (exact, not just a bound); 0 at the ends, `None` out of range.
    pub fn node_deviation_bound(&self, i: usize, c: usize) -> Option<Real> {
        let n = self.t.len() - 1;
        if i > n || c >= self.dim {
            return None;
        }
        if i == 0 || i == n {
            return Some(0.0);
        }
        let dv = self.v[i * self.dim + c] - self.v[(i - 1) * self.dim + c];
        Some(dv.abs() * self.blend[i] / 8.0)
    }

    /// First node time [s].
    pub fn start_time(&self) -> Real {
        self.t[0]
    }

    /// Last node time [s].
    pub fn end_time(&self) -> Real {
        self.t[self.t.len() - 1]
    }

    /// The `deriv`-th derivative at `t` [s] (clamped) into `out[..dim]`; zero for `deriv > 2`.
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

    /// Evaluates on segment `i`: the blend around node `i` if `x` is in its second half, the blend
    /// around node `i + 1` if in its first half, else the line.
    #[inline(always)]
    fn eval_in(&self, i: usize, x: Real, deriv: usize, out: &mut [Real]) {
        let dim = self.dim;
        if deriv > 2 {
            out.fill(0.0);
            return;
        }
        let (b0, b1) = (self.blend[i], self.blend[i + 1]);
        let (node, tau) = if x < self.t[i] + 0.5 * b0 {
            (i, x - self.t[i])
        } else if x > self.t[i + 1] - 0.5 * b1 {
            (i + 1, x - self.t[i + 1])
        } else {
            // On the line of segment i.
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
            return;
        };
        // Blend of duration b around node `node` (interior, so b > 0 here), tau = x - t_node in
        // [-b/2, b/2]: q = q_node + v_in tau + a/2 (tau + b/2)^2 with a = (v_out - v_in) / b.
        let b = self.blend[node];
        let u = tau + 0.5 * b;
        let q = &self.q[node * dim..(node + 1) * dim];
        let vin = &self.v[(node - 1) * dim..node * dim];
        let vout = &self.v[node * dim..(node + 1) * dim];
        for c in 0..dim {
            let a = (vout[c] - vin[c]) / b;
            out[c] = match deriv {
                0 => q[c] + vin[c] * tau + 0.5 * a * u * u,
                1 => vin[c] + a * u,
                _ => a,
            };
        }
    }
}

impl Pieces for Lspb {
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

impl Interpolant for Lspb {
    fn dim(&self) -> usize {
        self.dim
    }
    fn start_time(&self) -> Real {
        Lspb::start_time(self)
    }
    fn end_time(&self) -> Real {
        Lspb::end_time(self)
    }
    fn max_order(&self) -> usize {
        2
    }
    fn eval(&self, t: Real, deriv: usize, out: &mut [Real]) {
        Lspb::eval(self, t, deriv, out)
    }
    fn eval_upto(&self, t: Real, max_deriv: usize, out: &mut [Real]) {
        Lspb::eval_upto(self, t, max_deriv, out)
    }
    fn eval_sorted(&self, times: &[Real], deriv: usize, out: &mut [Real]) {
        Lspb::eval_sorted(self, times, deriv, out)
    }
}
