//! Rate maxima, integrated squared jerk, sawtooth counts and continuity at the nodes.

use crate::math::{DOF, Joints, Real};
use crate::trajectory::Samples;

/// Hysteresis of the sawtooth count: an acceleration reversal counts when `qdd` swings from above
/// `+SAWTOOTH_THRESHOLD * max|qdd|` to below minus that, or back (per joint) [-].
pub const SAWTOOTH_THRESHOLD: Real = 0.05;

/// Rates and smoothness of a sampled trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct RateMetrics {
    /// Duration [s].
    pub duration_s: Real,
    /// Largest |qd| per joint [rad/s].
    pub max_abs_qd: Joints,
    /// Largest |qdd| per joint [rad/s²].
    pub max_abs_qdd: Joints,
    /// Largest |qddd| per joint [rad/s³].
    pub max_abs_qddd: Joints,
    /// Integrated squared jerk per joint, `int qddd² dt` (trapezoid) [rad²/s⁵].
    pub squared_jerk: Joints,
    /// Acceleration sign reversals per joint above the noise threshold (the paper's "sawtooth").
    pub sawtooth: [usize; DOF],
}

impl RateMetrics {
    /// Sum of the integrated squared jerk over the joints [rad²/s⁵].
    pub fn squared_jerk_total(&self) -> Real {
        self.squared_jerk.sum()
    }

    /// Sum of the sawtooth counts over the joints.
    pub fn sawtooth_total(&self) -> usize {
        self.sawtooth.iter().sum()
    }
}

/// Rate metrics of sampled states (at least two samples; fewer give zeros).
pub fn rate_metrics(s: &Samples) -> RateMetrics {
    let n = s.len();
    let mut m = RateMetrics {
        duration_s: if n > 0 { s.t[n - 1] - s.t[0] } else { 0.0 },
        max_abs_qd: Joints::zeros(),
        max_abs_qdd: Joints::zeros(),
        max_abs_qddd: Joints::zeros(),
        squared_jerk: Joints::zeros(),
        sawtooth: [0; DOF],
    };
    for i in 0..n {
        m.max_abs_qd = m.max_abs_qd.sup(&s.qd[i].abs());
        m.max_abs_qdd = m.max_abs_qdd.sup(&s.qdd[i].abs());
        m.max_abs_qddd = m.max_abs_qddd.sup(&s.qddd[i].abs());
        if i > 0 {
            let dt = s.t[i] - s.t[i - 1];
            let a = s.qddd[i - 1].component_mul(&s.qddd[i - 1]);
            let b = s.qddd[i].component_mul(&s.qddd[i]);
            m.squared_jerk += (a + b) * (0.5 * dt);
        }
    }
    for j in 0..DOF {
        let thr = SAWTOOTH_THRESHOLD * m.max_abs_qdd[j];
        if thr == 0.0 {
            continue;
        }
        let mut sign = 0i8;
        for i in 0..n {
            let a = s.qdd[i][j];
            let now = if a > thr {
                1
            } else if a < -thr {
                -1
            } else {
                0
            };
            if now != 0 {
                if sign != 0 && now != sign {
                    m.sawtooth[j] += 1;
                }
                sign = now;
            }
        }
    }
    m
}

/// How smooth a trajectory is across its nodes, measured from its one-sided derivatives.
#[derive(Debug, Clone, PartialEq)]
pub struct Continuity {
    /// For derivative orders 0..=4: the largest jump across an interior node over all joints, in the
    /// unit of that order [rad/s^k].
    pub jump: [Real; 5],
    /// The same jumps relative to the largest magnitude of that derivative along the trajectory [-].
    pub relative_jump: [Real; 5],
    /// The highest order `k` such that orders `0..=k` are continuous (relative jump below
    /// [`CONTINUITY_TOL`]); `-1` if even the position jumps.
    pub class: i32,
}

/// Relative jump below which a derivative counts as continuous at a node [-].
pub const CONTINUITY_TOL: Real = 1e-6;

/// Measures continuity of derivatives 0..=4 at the interior `node_times` of a trajectory given by
/// `eval(t, out)`, which writes orders 0..=4 (5 x [`DOF`] values, order-major) at `t`.
///
/// Each jump is `|f_k(t_i + e) - f_k(t_i - e)|` with `e` a millionth of the shortest node interval,
/// minus the change a continuous derivative makes over `2e` (estimated from order `k+1`), so that
/// smooth orders read as zero and true jumps stand out.
pub fn continuity_at_nodes(
    node_times: &[Real],
    mut eval: impl FnMut(Real, &mut [Real; 5 * DOF]),
) -> Continuity {
    let mut jump = [0.0 as Real; 5];
    let mut scale = [0.0 as Real; 5];
    let min_dt = node_times
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(Real::INFINITY, Real::min);
    let mut left = [0.0; 5 * DOF];
    let mut right = [0.0; 5 * DOF];
    // Scale: magnitudes at and between the nodes.
    for w in node_times.windows(2) {
        for t in [w[0], 0.5 * (w[0] + w[1])] {
            eval(t, &mut left);
            for k in 0..5 {
                for j in 0..DOF {
                    scale[k] = scale[k].max(left[k * DOF + j].abs());
                }
            }
        }
    }
    if node_times.len() > 2 && min_dt.is_finite() {
        let e = min_dt * 1e-6;
        for &t in &node_times[1..node_times.len() - 1] {
            eval(t - e, &mut left);
            eval(t + e, &mut right);
            for k in 0..5 {
                for j in 0..DOF {
                    let d = (right[k * DOF + j] - left[k * DOF + j]).abs();
                    // What a continuous derivative of order k changes over 2e.
                    let drift = if k < 4 {
                        2.0 * e
                            * 0.5
                            * (right[(k + 1) * DOF + j].abs() + left[(k + 1) * DOF + j].abs())
                    } else {
                        0.0
                    };
                    jump[k] = jump[k].max((d - drift).max(0.0));
                }
            }
        }
    }
    let mut relative_jump = [0.0; 5];
    let mut class = 4;
    for k in 0..5 {
        relative_jump[k] = if scale[k] > 0.0 {
            jump[k] / scale[k]
        } else {
            0.0
        };
        if relative_jump[k] > CONTINUITY_TOL && class >= k as i32 {
            class = k as i32 - 1;
        }
    }
    Continuity {
        jump,
        relative_jump,
        class,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sawtooth_counts_reversals_with_hysteresis() {
        let mut s = Samples::default();
        for i in 0..=400 {
            let t = i as Real * 0.01;
            let mut st = crate::trajectory::State {
                t,
                ..Default::default()
            };
            // Joint 1: 4 periods of a sine: 8 zero crossings of qdd, 7 reversals after the first sign.
            st.qdd[0] = (2.0 * std::f64::consts::PI * t).sin();
            // Joint 2: noise below 5 % of its peak around a constant: no reversal.
            st.qdd[1] = 1.0 + 0.01 * (50.0 * t).sin();
            st.qddd[0] = 1.0;
            s.push(&st);
        }
        let m = rate_metrics(&s);
        assert_eq!(m.sawtooth[0], 7);
        assert_eq!(m.sawtooth[1], 0);
        assert!((m.squared_jerk[0] - 4.0).abs() < 1e-9);
        assert!((m.duration_s - 4.0).abs() < 1e-12);
    }

    #[test]
    fn continuity_classifies_piecewise_polynomials() {
        // f = |t - 1|^3 on [0, 2]: C2 at t = 1 (third derivative jumps from -6 to 6).
        let nodes = [0.0, 1.0, 2.0];
        let c = continuity_at_nodes(&nodes, |t, out| {
            let x = t - 1.0;
            let s = x.signum();
            let vals = [
                x.abs().powi(3),
                3.0 * x * x * s,
                6.0 * x.abs(),
                6.0 * s,
                0.0,
            ];
            for k in 0..5 {
                for j in 0..DOF {
                    out[k * DOF + j] = vals[k];
                }
            }
        });
        assert_eq!(c.class, 2);
        assert!((c.jump[3] - 12.0).abs() < 1e-9);
        assert!(c.jump[0] < 1e-12 && c.jump[1] < 1e-12 && c.jump[2] < 1e-9);
    }
}
