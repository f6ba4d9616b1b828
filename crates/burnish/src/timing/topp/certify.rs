//! The certificate of a TOPP solution: every limit checked on the continuous trajectory, sampled at a
//! fixed period (1 ms by default), through the chain rule on the exact path and scaling.

use serde::Serialize;

use crate::math::{DOF, Joints, Real};
use crate::timing::TimeScaling;

use super::rows::{Evaluator, NV};
use super::scaling::PathScaling;
use super::{LimitKind, Limits};

/// A sample is a violation when a limit is exceeded by more than this, relative [-].
pub const CERTIFICATE_TOL: Real = 1e-9;

/// The largest value reached against one limit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Extreme {
    /// The limit.
    pub limit: LimitKind,
    /// Joint (1-based), `None` for the TCP speed.
    pub joint: Option<usize>,
    /// `|value| / limit` [-].
    pub ratio: Real,
    /// When [s].
    pub t: Real,
    /// Where [unit of s].
    pub s: Real,
}

/// The dense check of a solution: for each kind of limit set, its worst sample.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Certificate {
    /// Sampling period [s].
    pub period_s: Real,
    /// Number of samples, both ends included.
    pub samples: usize,
    /// The worst sample of each limit kind that is set.
    pub extremes: Vec<Extreme>,
}

impl Certificate {
    /// The largest ratio of all [-].
    pub fn max_ratio(&self) -> Real {
        self.extremes.iter().map(|e| e.ratio).fold(0.0, Real::max)
    }

    /// True if no sample exceeds a limit by more than [`CERTIFICATE_TOL`].
    pub fn holds(&self) -> bool {
        self.max_ratio() <= 1.0 + CERTIFICATE_TOL
    }

    /// The worst sample of one kind, if that limit is set.
    pub fn extreme(&self, limit: LimitKind) -> Option<&Extreme> {
        self.extremes.iter().find(|e| e.limit == limit)
    }
}

/// A sample above its limit: which segment, which row (of [`super::rows::NROWS`]), the row value in
/// normalised units (`ratio²` for the first-order rows, `ratio` otherwise).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Breach {
    pub segment: usize,
    pub row: usize,
    pub value: Real,
}

/// Checks `scaling` every `period` seconds (and at its end); appends the samples above their limit by
/// more than [`CERTIFICATE_TOL`] to `breaches`.
pub(crate) fn certify(
    ev: &mut Evaluator,
    limits: &Limits,
    scaling: &PathScaling,
    period: Real,
    breaches: &mut Vec<Breach>,
) -> Certificate {
    let duration = scaling.duration();
    let steps = (duration / period).floor();
    // Bounded by the caller's checks (a finite positive period, a bounded number of samples).
    let count = steps as usize + 1 + usize::from(steps * period < duration);
    let inv = |v: &Joints| v.map(|x| 1.0 / x);
    // Per kind (in LimitKind order: velocity, acceleration, jerk, torque): the inverse limits and the
    // first row index; the TCP speed apart.
    let kinds: [(LimitKind, Option<Joints>, usize); 4] = [
        (LimitKind::Velocity, Some(inv(&limits.qd_max)), 0),
        (
            LimitKind::Acceleration,
            limits.qdd_max.as_ref().map(inv),
            NV,
        ),
        (
            LimitKind::Jerk,
            limits.qddd_max.as_ref().map(inv),
            NV + 2 * DOF,
        ),
        (
            LimitKind::Torque,
            limits.tau_max.as_ref().map(inv),
            NV + DOF,
        ),
    ];
    let mut worst: [Extreme; 5] = std::array::from_fn(|k| Extreme {
        limit: [
            LimitKind::Velocity,
            LimitKind::Acceleration,
            LimitKind::Jerk,
            LimitKind::Torque,
            LimitKind::TcpSpeed,
        ][k],
        joint: None,
        ratio: Real::NEG_INFINITY,
        t: 0.0,
        s: 0.0,
    });
    let (mut seg, mut hint) = (0usize, 0usize);
    let last_seg = scaling.pieces.len() - 1;
    let mut values = [Joints::zeros(); 4];
    for k in 0..count {
        let t = if k + 1 == count {
            duration
        } else {
            k as Real * period
        };
        // Samples come in increasing time: walk the segments instead of searching them.
        while seg < last_seg && t >= scaling.t[seg + 1] {
            seg += 1;
        }
        let pt = scaling.at_segment(seg, t);
        let p = ev.path.eval_sweep(pt.s, &mut hint);
        let sd2 = pt.sd * pt.sd;
        values[0] = p.d1 * pt.sd;
        values[1] = p.d1 * pt.sdd + p.d2 * sd2;
        if kinds[2].1.is_some() {
            values[2] = p.d1 * pt.sddd + p.d2 * (3.0 * pt.sd * pt.sdd) + p.d3 * (sd2 * pt.sd);
        }
        if kinds[3].1.is_some() {
            values[3] = ev
                .torque(&p.q, &values[0], &values[1])
                .unwrap_or_else(Joints::zeros);
        }
        for (kind, (_, inv, row0)) in kinds.iter().enumerate() {
            let Some(inv) = inv else { continue };
            let ratios = values[kind].abs().component_mul(inv);
            let top = ratios.max();
            let w = &mut worst[kind];
            if top > w.ratio {
                *w = Extreme {
                    limit: w.limit,
                    joint: Some(ratios.imax() + 1),
                    ratio: top,
                    t,
                    s: pt.s,
                };
            }
            if top > 1.0 + CERTIFICATE_TOL {
                for (j, &r) in ratios.iter().enumerate() {
                    if r > 1.0 + CERTIFICATE_TOL {
                        breaches.push(Breach {
                            segment: seg,
                            row: row0 + j,
                            value: if kind == 0 { r * r } else { r },
                        });
                    }
                }
            }
        }
        if let Some((v, max)) = ev.tcp_speed(pt.s, &p.q, &values[0]) {
            let r = v / max;
            let w = &mut worst[4];
            if r > w.ratio {
                *w = Extreme {
                    limit: LimitKind::TcpSpeed,
                    joint: None,
                    ratio: r,
                    t,
                    s: pt.s,
                };
            }
            if r > 1.0 + CERTIFICATE_TOL {
                breaches.push(Breach {
                    segment: seg,
                    row: DOF,
                    value: r * r,
                });
            }
        }
    }
    Certificate {
        period_s: period,
        samples: count,
        extremes: worst.into_iter().filter(|e| e.ratio >= 0.0).collect(),
    }
}
