//! The time-optimal timing of the cubic spline through joint waypoints, sampled: what `burnish topp`
//! answers and `burnish.topp` returns, computed once here.
//!
//! The path is [`CubicSplinePath`] through `(s, q)` (SciPy's `CubicSpline` with one
//! [`EndCondition`] at both ends), the scaling is [`time_optimal`] under the given [`Limits`] and
//! [`Options`], and the joint motion `q(s(t))` with its derivatives by the chain rule
//! ([`ScaledPath`]) is sampled every `sample_dt` seconds with the last sample at the end. Every `s`
//! in the result (samples, slowdowns, certificate, an infeasibility) is the caller's, starting at
//! `s[0]`.

use serde::Serialize;

use super::{Certificate, Limits, Options, Slowdown, time_optimal};
use crate::error::{Error, Result};
use crate::math::{DOF, Joints, Real};
use crate::timing::joint_path::{CubicSplinePath, EndCondition, ScaledPath};
use crate::trajectory::{State, sample_times};

/// Most samples a [`JointTiming`] may hold (a sampling period far too small for the duration is
/// refused).
pub const MAX_TIMING_SAMPLES: Real = 1e7;

/// The sampled time-optimal motion along a joint spline ([`time_joint_spline`]): the keys of
/// `burnish topp`'s answer, in SI units and radians.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JointTiming {
    /// Total duration [s].
    pub duration_s: Real,
    /// Sample times, from 0 every sampling period, the last exactly at `duration_s` [s].
    pub t: Vec<Real>,
    /// The path parameter at each sample, from `s[0]` to the last node [unit of s].
    pub s: Vec<Real>,
    /// The path speed at each sample [unit of s / s].
    pub sd: Vec<Real>,
    /// Joint positions at each sample [rad].
    pub q: Vec<[Real; DOF]>,
    /// Joint velocities [rad/s].
    pub qd: Vec<[Real; DOF]>,
    /// Joint accelerations [rad/s²].
    pub qdd: Vec<[Real; DOF]>,
    /// Joint jerks [rad/s³].
    pub qddd: Vec<[Real; DOF]>,
    /// Where the path runs below its reference speed and why (positions in the caller's `s`).
    pub slowdowns: Vec<Slowdown>,
    /// Number of grid points of the solve.
    pub gridpoints: usize,
    /// The dense check of every limit: the worst sample of each (positions in the caller's `s`).
    pub certificate: Certificate,
    /// The duration of the second-order (jerk-free) optimum, with a jerk limit only [s].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub second_order_duration_s: Option<Real>,
    /// `duration_s / second_order_duration_s - 1`, with a jerk limit only [-].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub jerk_penalty: Option<Real>,
}

/// The time-optimal timing of the cubic spline through `q[i]` at `s[i]` (end condition `bc` at both
/// ends) under `limits` and `options`, sampled every `sample_dt` seconds [s] with the last sample at
/// the end.
///
/// `s` is any strictly increasing parameter (its unit is the unit of `sd`); `q` are joint positions
/// [rad]; the limits are in rad/s, rad/s², rad/s³. The duration, slowdowns, grid and certificate are
/// those of [`time_optimal`] on the [`CubicSplinePath`] (no robot: no torque limits or TCP cap).
///
/// # Errors
/// The errors of [`CubicSplinePath::new`] (naming `s` or `q`), [`Error::InvalidInput`] naming
/// `sample_dt_s` for a sampling period that is not finite and positive or gives more than
/// [`MAX_TIMING_SAMPLES`] samples, and the errors of [`time_optimal`]: bad limits (naming
/// `limits.qd_max[j]` and so on), bad options (`sd_start`, `sd_end`, `gridpoints`), and
/// [`Error::Infeasible`] (at the caller's `s`) where no speed satisfies the limits, e.g. a start
/// speed too high for them.
pub fn time_joint_spline(
    s: &[Real],
    q: &[Joints],
    bc: EndCondition,
    limits: &Limits,
    options: &Options,
    sample_dt: Real,
) -> Result<JointTiming> {
    // A path that does not move has no time-optimal timing (every speed is allowed); the solve
    // would call it infeasible, which sends the user looking at the limits.
    if let Some(first) = q.first()
        && q.iter().all(|r| r == first)
        && q.len() > 1
    {
        return Err(Error::invalid(
            "q",
            "every row is the same configuration: the path does not move, so there is nothing to time",
        ));
    }
    let path = CubicSplinePath::new(s, q, bc, bc)?;
    let dt = sample_dt;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(Error::invalid(
            "sample_dt_s",
            format!("must be finite and positive, got {dt}"),
        ));
    }
    let start = path.start();
    let shift = |v: Real| v + start;
    let solution = time_optimal(&path, None, limits, options).map_err(|e| match e {
        Error::Infeasible { s, reason } => Error::Infeasible {
            s: shift(s),
            reason,
        },
        other => other,
    })?;
    let duration = solution.duration();
    if duration / dt > MAX_TIMING_SAMPLES {
        return Err(Error::invalid(
            "sample_dt_s",
            format!(
                "{} s gives {:.3e} samples over {} s, more than {MAX_TIMING_SAMPLES:e}",
                crate::error::num(dt),
                duration / dt,
                crate::error::approx(duration)
            ),
        ));
    }
    let motion = ScaledPath {
        path: &path,
        scaling: solution.scaling.as_ref(),
    };
    let t = sample_times(0.0, duration, dt)?;
    let n = t.len();
    let (mut s, mut sd) = (Vec::with_capacity(n), Vec::with_capacity(n));
    let mut rows: [Vec<[Real; DOF]>; 4] = std::array::from_fn(|_| Vec::with_capacity(n));
    let mut state = State::default();
    let row = |v: &Joints| -> [Real; DOF] { std::array::from_fn(|j| v[j]) };
    for &time in &t {
        let pt = motion.state(time, &mut state);
        s.push(shift(pt.s));
        sd.push(pt.sd);
        rows[0].push(row(&state.q));
        rows[1].push(row(&state.qd));
        rows[2].push(row(&state.qdd));
        rows[3].push(row(&state.qddd));
    }
    let [q, qd, qdd, qddd] = rows;
    let slowdowns = solution
        .slowdowns
        .iter()
        .map(|z| Slowdown {
            s_start: shift(z.s_start),
            s_end: shift(z.s_end),
            s_lowest: shift(z.s_lowest),
            ..*z
        })
        .collect();
    let mut certificate = solution.certificate.clone();
    for e in &mut certificate.extremes {
        e.s = shift(e.s);
    }
    Ok(JointTiming {
        duration_s: duration,
        t,
        s,
        sd,
        q,
        qd,
        qdd,
        qddd,
        slowdowns,
        gridpoints: solution.gridpoints,
        certificate,
        second_order_duration_s: solution.second_order_duration,
        jerk_penalty: solution.jerk_penalty(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::timing::TimeScaling;
    use crate::timing::joint_path::JointPath;

    /// `n` waypoints of a smooth 6-joint motion at `s = offset + 0.5 i`.
    fn waypoints(n: usize, offset: Real) -> (Vec<Real>, Vec<Joints>) {
        let s = (0..n).map(|i| offset + 0.5 * i as Real).collect();
        let q = (0..n)
            .map(|i| Joints::from_fn(|j, _| 0.4 * (0.7 * i as Real + j as Real).sin()))
            .collect();
        (s, q)
    }

    fn limits() -> Limits {
        Limits::new(Joints::repeat(1.0)).with_accel(Joints::repeat(5.0))
    }

    fn options(gridpoints: usize) -> Options {
        Options {
            gridpoints: Some(gridpoints),
            ..Options::default()
        }
    }

    #[test]
    fn the_duration_is_time_optimals_and_the_samples_end_at_it() {
        let (s, q) = waypoints(8, 0.0);
        let bc = EndCondition::Natural;
        let (lim, opt) = (limits(), options(400));
        let out = time_joint_spline(&s, &q, bc, &lim, &opt, 0.01).unwrap();
        let path = CubicSplinePath::new(&s, &q, bc, bc).unwrap();
        let direct = time_optimal(&path, None, &lim, &opt).unwrap();
        assert_eq!(out.duration_s, direct.duration());
        assert_eq!(out.gridpoints, 400);
        assert_eq!(out.slowdowns, direct.slowdowns);
        assert_eq!(
            (out.second_order_duration_s, out.jerk_penalty),
            (None, None)
        );
        let n = out.t.len();
        assert_eq!(out.t[0], 0.0);
        assert_eq!(out.t[n - 1], out.duration_s);
        assert!(
            out.t
                .windows(2)
                .all(|w| w[1] > w[0] && w[1] - w[0] <= 0.01 + 1e-15)
        );
        assert!([&out.s, &out.sd].iter().all(|v| v.len() == n));
        assert!(
            [&out.q, &out.qd, &out.qdd, &out.qddd]
                .iter()
                .all(|v| v.len() == n)
        );
        // At rest at both ends, on the path from the first node to the last.
        assert!(
            out.sd[0] == 0.0 && out.sd[n - 1].abs() < 1e-12,
            "{}",
            out.sd[n - 1]
        );
        assert!(out.s[0] == s[0] && (out.s[n - 1] - s[s.len() - 1]).abs() < 1e-12);
        for k in [0, n / 3, n - 1] {
            let p = path.eval(direct.scaling.at(out.t[k]).s);
            assert_eq!(out.q[k], <[Real; DOF]>::from(p.q));
        }
        let worst = out
            .qd
            .iter()
            .chain(&out.qdd)
            .enumerate()
            .flat_map(|(k, r)| r.map(|v| v.abs() / if k < n { 1.0 } else { 5.0 }))
            .fold(0.0, Real::max);
        assert!(worst <= 1.0 + 1e-9 && worst > 0.99, "{worst}");
    }

    #[test]
    fn every_s_is_the_callers() {
        let (lim, opt) = (limits(), options(300));
        let bc = EndCondition::NotAKnot;
        let (s0, q) = waypoints(10, 0.0);
        let (s7, _) = waypoints(10, 7.0);
        let a = time_joint_spline(&s0, &q, bc, &lim, &opt, 0.005).unwrap();
        let b = time_joint_spline(&s7, &q, bc, &lim, &opt, 0.005).unwrap();
        assert!((a.duration_s - b.duration_s).abs() < 1e-9 * a.duration_s);
        assert!(!a.slowdowns.is_empty());
        let near = |x: Real, y: Real| (x + 7.0 - y).abs() < 1e-9;
        assert!(a.s.iter().zip(&b.s).all(|(x, y)| near(*x, *y)));
        assert!(
            a.slowdowns
                .iter()
                .zip(&b.slowdowns)
                .all(|(x, y)| near(x.s_start, y.s_start)
                    && near(x.s_end, y.s_end)
                    && near(x.s_lowest, y.s_lowest))
        );
        let (ea, eb) = (&a.certificate.extremes, &b.certificate.extremes);
        assert!(!ea.is_empty() && ea.iter().zip(eb).all(|(x, y)| near(x.s, y.s)));
        // An impossible end speed is reported at the last node.
        let fast = Options {
            sd_end: 100.0,
            ..opt
        };
        let e = time_joint_spline(&s7, &q, bc, &lim, &fast, 0.005).unwrap_err();
        assert!(matches!(e, Error::Infeasible { s, .. } if s == 11.5), "{e}");
        assert!(e.to_string().contains("sd_end = 100"), "{e}");
    }

    #[test]
    fn a_jerk_limit_gives_the_penalty() {
        let (s, q) = waypoints(6, 0.0);
        let lim = limits().with_jerk(Joints::repeat(50.0));
        let out =
            time_joint_spline(&s, &q, EndCondition::NotAKnot, &lim, &options(300), 0.01).unwrap();
        let t2 = out.second_order_duration_s.unwrap();
        assert!(out.duration_s > t2);
        assert_eq!(out.jerk_penalty, Some(out.duration_s / t2 - 1.0));
        let worst = out
            .qddd
            .iter()
            .flatten()
            .fold(0.0, |m: Real, v| m.max(v.abs()));
        assert!(worst <= 50.0 * (1.0 + 1e-9), "{worst}");
        let json = serde_json::to_value(&out).unwrap();
        assert!(json.get("jerk_penalty").is_some());
        let plain = time_joint_spline(
            &s,
            &q,
            EndCondition::NotAKnot,
            &limits(),
            &options(300),
            0.01,
        );
        let json = serde_json::to_value(plain.unwrap()).unwrap();
        assert!(
            json.get("jerk_penalty").is_none() && json.get("second_order_duration_s").is_none()
        );
    }

    #[test]
    fn bad_input_names_the_field_and_value() {
        let (s, q) = waypoints(5, 0.0);
        let bc = EndCondition::NotAKnot;
        let (lim, opt) = (limits(), options(100));
        let msg = |s: &[Real], q: &[Joints], lim: &Limits, opt: &Options, dt: Real| {
            time_joint_spline(s, q, bc, lim, opt, dt)
                .unwrap_err()
                .to_string()
        };
        let mut unsorted = s.clone();
        unsorted.swap(1, 2);
        assert!(msg(&unsorted, &q, &lim, &opt, 0.01).starts_with("s: must be strictly increasing"));
        assert!(msg(&s, &q[..4], &lim, &opt, 0.01).starts_with("q: has 4 rows"));
        let e = msg(&s, &q, &lim, &opt, 0.0);
        assert_eq!(e, "sample_dt_s: must be finite and positive, got 0");
        let e = msg(&s, &q, &lim, &opt, 1e-12);
        assert!(e.starts_with("sample_dt_s: 1e-12 s gives"), "{e}");
        let mut slow = lim;
        slow.qd_max[2] = -1.0;
        let e = msg(&s, &q, &slow, &opt, 0.01);
        assert_eq!(e, "limits.qd_max[2]: must be finite and positive, got -1");
        let bad = Options {
            sd_start: -0.5,
            ..opt
        };
        assert!(
            msg(&s, &q, &lim, &bad, 0.01)
                .starts_with("sd_start: must be finite and non-negative, got -0.5")
        );
        let e = msg(
            &s,
            &q,
            &lim,
            &Options {
                sd_start: 50.0,
                ..opt
            },
            0.01,
        );
        assert!(e.contains("sd_start = 50"), "{e}");
        assert!(msg(&s, &q, &lim, &options(1), 0.01).starts_with("gridpoints: must lie in [2,"));
    }
}
