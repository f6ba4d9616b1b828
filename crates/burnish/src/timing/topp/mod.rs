//! Limit-aware timing: the time-optimal scaling `s(t)` of a fixed joint path under joint velocity,
//! acceleration, jerk and torque limits and a TCP speed cap (time-optimal path parameterisation,
//! TOPP), and the constant-feed law built on it.
//!
//! The path is followed exactly: the result is a [`PathScaling`] (a [`TimeScaling`]), and the joint
//! motion is `q(s(t))`. Without a jerk limit the scaling is the greedy solution of second-order
//! reachability analysis (module `ra`, TOPP-RA); with one, a sequence of linear programs in
//! `(x, u) = (sd², sdd)` solved by a banded interior-point method (module `jerk`). Every limit holds on the
//! continuous trajectory: the rows are imposed at both ends of every grid segment, the solution is
//! checked between grid points, segments that bulge past a limit get a margin and the problem is solved
//! again, and the final scaling is certified by sampling every [`Options::certify_period`] (1 ms by
//! default) through the chain rule ([`Certificate`]).
//!
//! Where the path runs slower than its reference speed (the TCP cap if one is set, otherwise what the
//! joint velocity limits allow), the solution reports a [`Slowdown`] naming the binding joint and
//! limit.
//!
//! [`time_joint_spline`] is the whole request of `burnish topp` and `burnish.topp`: the cubic spline
//! through joint waypoints, timed and sampled ([`JointTiming`]).

mod certify;
mod jerk;
mod joint_spline;
mod lp;
mod ra;
mod rows;
mod scaling;

pub use certify::{CERTIFICATE_TOL, Certificate, Extreme};
pub use joint_spline::{JointTiming, MAX_TIMING_SAMPLES, time_joint_spline};
pub use scaling::PathScaling;

use std::sync::Arc;

use serde::Serialize;

use crate::error::{Error, Result};
use crate::math::{DOF, Joints, Real};
use crate::nodes::NodeOptions;
use crate::path::Path;
use crate::robot::Robot;
use crate::timing::joint_path::{CartesianJointPath, JointPath};
use crate::timing::{TimeScaling, Timing};

use ra::Margins;
use rows::{Evaluator, N2, NROWS, NV, Rows};
use scaling::Piece;

/// Default period of the certificate [s] (the 1 ms).
pub const DEFAULT_CERTIFY_PERIOD_S: Real = 1e-3;
/// A grid segment is tightened until its rows stay this far inside their limits between grid points
/// (normalised units) [-].
pub(crate) const INTERIOR_TARGET: Real = 1e-12;
/// A margin is raised by this multiple of the excess it must absorb [-].
const MARGIN_GROWTH: Real = 1.1;
/// The multiple for a margin raised again when the secant is too flat to use [-].
const MARGIN_REGROWTH: Real = 10.0;
/// The secant of a margin's effect is used when the row moves by at least this fraction of it [-].
const SECANT_MIN_SLOPE: Real = 0.05;
/// A row within this of [`INTERIOR_TARGET`] between grid points counts as meeting it (normalised
/// units) [-]: the rows are sums of terms of order one, evaluated with a rounding error of a few ulps,
/// and an excess of that size is noise, not a bulge that a margin can remove. Without the slack, rows
/// held at their value by a neighbouring segment had their margins raised by ten times an excess of
/// 1e-16 per round until the rounds ran out.
const ROW_ROUNDING: Real = 1e-14;
/// Rounds of "solve, check between grid points, tighten" before giving up (a fine grid on a path
/// whose acceleration limit binds everywhere took 15).
const MAX_ROUNDS: usize = 40;
/// First-order margins are set before the solve only on segments whose end caps differ by less than
/// this factor [-].
const CHORD_CAP_RATIO: Real = 1.5;
/// Interior points of a segment checked after each solve, as fractions of its length.
pub(crate) const INTERIOR_FRACTIONS: [Real; 3] = [0.25, 0.5, 0.75];
/// A jerk-limited solution is also checked at the certificate's period divided by this, before it is
/// accepted (see `jerk_limited`).
const FINE_CHECK_DIVISOR: Real = 40.0;
/// The finer check takes at most this many samples.
const FINE_CHECK_MAX_SAMPLES: Real = 4e6;
/// The certificate refuses more samples than this (a period far too small for the duration).
const MAX_CERTIFY_SAMPLES: Real = 5e7;
/// Largest grid accepted [points]. Beyond about 1e5 points the segments are so short that the checks
/// between grid points and the tightening they ask for work at rounding level and stop converging
/// (a feasible request at 1e6 points was answered "infeasible"), while the duration has long since
/// settled (the automatic grid is within 0.1 % of the optimum at a few thousand).
pub const MAX_GRIDPOINTS: usize = 100_000;
/// Default number of grid points when none is given and the automatic choice is off.
const AUTO_START_POINTS: usize = 1000;
/// The automatic grid stops refining when doubling the grid changes the duration by less than this,
/// relative: with the first-order convergence of the discretisation the finer grid is then within
/// about this much of the optimum [-].
const AUTO_REL_CHANGE: Real = 4e-4;
/// The range a limit may take, in SI units (rad/s, rad/s², rad/s³, N m, m/s). The rows square the
/// path derivatives over the limits: a speed limit of 1e154 rad/s underflowed its row to zero and the
/// solve answered "infeasible"; 1e-300 asked for 1e153 certificate samples. Real limits are many
/// orders inside, and 1e9 never binds.
pub const LIMIT_RANGE: (Real, Real) = (1e-9, 1e9);
/// A point is in a slowdown zone when its speed is below the reference by more than this, relative.
pub const SLOWDOWN_REL: Real = 1e-3;

/// The kind of a limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum LimitKind {
    /// Joint velocity.
    Velocity,
    /// Joint acceleration.
    Acceleration,
    /// Joint jerk.
    Jerk,
    /// Joint torque (rigid body, RNEA).
    Torque,
    /// TCP speed (the feed).
    TcpSpeed,
    /// The boundary condition: the rest (or given speed) at the start or the end of the path.
    Boundary,
}

/// The limits of a TOPP solve, symmetric (`|qd_j| <= qd_max[j]` and so on) [SI, rad].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Joint speed limits [rad/s].
    pub qd_max: Joints,
    /// Joint acceleration limits [rad/s²].
    pub qdd_max: Option<Joints>,
    /// Joint jerk limits [rad/s³].
    pub qddd_max: Option<Joints>,
    /// Rigid-body joint torque limits [N m] (need a robot with inertial data).
    pub tau_max: Option<Joints>,
    /// TCP speed cap [m/s] (needs a robot).
    pub tcp_speed_max: Option<Real>,
}

impl Limits {
    /// Velocity limits only.
    pub fn new(qd_max: Joints) -> Limits {
        Limits {
            qd_max,
            qdd_max: None,
            qddd_max: None,
            tau_max: None,
            tcp_speed_max: None,
        }
    }

    /// The robot's limits: its joint speeds, and its accelerations and jerks where every joint has
    /// one ([`crate::JointLimit::max_accel`], [`crate::JointLimit::max_jerk`]).
    pub fn from_robot(robot: &Robot) -> Limits {
        let l = robot.limits();
        let all = |f: &dyn Fn(usize) -> Option<Real>| -> Option<Joints> {
            let mut v = Joints::zeros();
            for j in 0..DOF {
                v[j] = f(j)?;
            }
            Some(v)
        };
        Limits {
            qd_max: Joints::from_fn(|j, _| l[j].max_speed),
            qdd_max: all(&|j| l[j].max_accel),
            qddd_max: all(&|j| l[j].max_jerk),
            tau_max: None,
            tcp_speed_max: None,
        }
    }

    /// With acceleration limits [rad/s²].
    pub fn with_accel(mut self, qdd_max: Joints) -> Limits {
        self.qdd_max = Some(qdd_max);
        self
    }

    /// With jerk limits [rad/s³].
    pub fn with_jerk(mut self, qddd_max: Joints) -> Limits {
        self.qddd_max = Some(qddd_max);
        self
    }

    /// With torque limits [N m].
    pub fn with_torque(mut self, tau_max: Joints) -> Limits {
        self.tau_max = Some(tau_max);
        self
    }

    /// With a TCP speed cap [m/s].
    pub fn with_tcp_speed(mut self, v: Real) -> Limits {
        self.tcp_speed_max = Some(v);
        self
    }

    /// Every limit finite and positive, and within [`LIMIT_RANGE`], named in the error.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming the limit and joint.
    pub fn validate(&self) -> Result<()> {
        let check = |name: &str, v: &Option<Joints>| -> Result<()> {
            if let Some(v) = v {
                for j in 0..DOF {
                    if !(v[j].is_finite() && v[j] > 0.0) {
                        return Err(Error::invalid(
                            format!("limits.{name}[{j}]"),
                            format!("must be finite and positive, got {}", v[j]),
                        ));
                    }
                    if !(LIMIT_RANGE.0..=LIMIT_RANGE.1).contains(&v[j]) {
                        return Err(Error::invalid(
                            format!("limits.{name}[{j}]"),
                            format!(
                                "{:e} is outside {:e} to {:e} (SI units); a limit that should \
                                 not bind can be {:e}",
                                v[j], LIMIT_RANGE.0, LIMIT_RANGE.1, LIMIT_RANGE.1
                            ),
                        ));
                    }
                }
            }
            Ok(())
        };
        check("qd_max", &Some(self.qd_max))?;
        check("qdd_max", &self.qdd_max)?;
        check("qddd_max", &self.qddd_max)?;
        check("tau_max", &self.tau_max)?;
        if let Some(v) = self.tcp_speed_max
            && !(v.is_finite() && (LIMIT_RANGE.0..=LIMIT_RANGE.1).contains(&v))
        {
            return Err(Error::invalid(
                "limits.tcp_speed_max",
                format!(
                    "must be finite and within {:e} to {:e} m/s, got {v:e}",
                    LIMIT_RANGE.0, LIMIT_RANGE.1
                ),
            ));
        }
        if self.qddd_max.is_some() && self.qdd_max.is_none() {
            return Err(Error::invalid(
                "limits.qddd_max",
                "jerk limits need acceleration limits (qdd_max) as well",
            ));
        }
        Ok(())
    }
}

/// How a TOPP solve runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Number of grid points (both ends included); `None` (the default): refined until the duration
    /// changes by less than 0.04 % when the grid doubles, and past any grid too coarse to be
    /// feasible (only the finest, [`MAX_GRIDPOINTS`], may then call the path infeasible; with jerk
    /// limits: [`default_jerk_gridpoints`]).
    pub gridpoints: Option<usize>,
    /// Path speed at the start [unit of s / s] (default 0: rest).
    pub sd_start: Real,
    /// Path speed at the end [unit of s / s] (default 0: rest).
    pub sd_end: Real,
    /// Period of the certificate [s] (default 1 ms).
    pub certify_period: Real,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            gridpoints: None,
            sd_start: 0.0,
            sd_end: 0.0,
            certify_period: DEFAULT_CERTIFY_PERIOD_S,
        }
    }
}

/// A stretch of the path run slower than its reference speed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Slowdown {
    /// Where it starts [unit of s; m of arc length on a Cartesian path].
    pub s_start: Real,
    /// Where it ends [unit of s].
    pub s_end: Real,
    /// Where the speed is lowest relative to the reference [unit of s].
    pub s_lowest: Real,
    /// The path speed there [unit of s / s; m/s on a Cartesian path].
    pub lowest_speed: Real,
    /// The reference speed there [unit of s / s].
    pub reference_speed: Real,
    /// The binding joint (1-based), `None` for the TCP or a boundary.
    pub joint: Option<usize>,
    /// The binding limit.
    pub limit: LimitKind,
}

/// A solved time-optimal scaling with its reports.
#[derive(Debug, Clone)]
pub struct Solution {
    /// The scaling `s(t)`.
    pub scaling: Arc<PathScaling>,
    /// Where the path runs below its reference speed, and why.
    pub slowdowns: Vec<Slowdown>,
    /// Number of grid points used.
    pub gridpoints: usize,
    /// The duration of the second-order (jerk-free) optimum on the same grid, when a jerk limit is set
    /// [s].
    pub second_order_duration: Option<Real>,
    /// The dense check of every limit.
    pub certificate: Certificate,
    /// Grid segments that needed a margin for what happens between grid points.
    pub tightened_segments: usize,
}

impl Solution {
    /// Total duration [s].
    pub fn duration(&self) -> Real {
        self.scaling.duration()
    }

    /// The scaling as a [`Timing`] for the rest of the library.
    pub fn timing(&self) -> Timing {
        Timing::from_scaling(self.scaling.clone())
    }

    /// The relative duration penalty of the jerk limit over the second-order optimum [-], when a jerk
    /// limit is set.
    pub fn jerk_penalty(&self) -> Option<Real> {
        self.second_order_duration
            .map(|t2| self.duration() / t2 - 1.0)
    }
}

/// The time-optimal scaling of `path` under `limits` (rest to rest unless `options` give end speeds).
///
/// `robot` is needed for torque limits (its RNEA) and a TCP speed cap (its Jacobian).
///
/// With `limits.qddd_max` the scaling is jerk-limited (module `jerk`): the second-order optimum is solved
/// first (its duration is [`Solution::second_order_duration`], the yardstick of
/// [`Solution::jerk_penalty`]), then the sequence of linear programs on
/// [`default_jerk_gridpoints`] grid points unless `options.gridpoints` is set. Its path acceleration
/// is continuous and zero at both ends. On COPP's benchmark setting (50-waypoint random splines, about
/// 38 s, v = 1 rad/s, a = 5 rad/s², j = 50 rad/s³) the penalty measured 0.9 to 1.1 %; on short
/// rest-to-rest moves it is larger (2 to 14 % on 0.8 to 5.6 s moves, `tests/topp_jerk.rs`). The
/// jerk-limited result is the best of its programs, not a proven optimum.
///
/// # Errors
/// [`Error::InvalidInput`] for bad limits or options; [`Error::Infeasible`] where no speed satisfies the
/// limits, in particular for a start or end speed the limits do not allow.
pub fn time_optimal(
    path: &dyn JointPath,
    robot: Option<&Robot>,
    limits: &Limits,
    options: &Options,
) -> Result<Solution> {
    time_optimal_capped(path, robot, limits, None, options)
}

/// A TCP speed limit that varies along a path, such as a scheduled feed
/// ([`crate::process::FeedProfile`]): the timing may run slower where the joint limits bind (and
/// reports the slowdown), never faster.
pub trait SpeedCap: Send + Sync + std::fmt::Debug {
    /// The highest TCP speed allowed at path parameter `s` [m/s]: finite and positive.
    fn max_speed(&self, s: Real) -> Real;
    /// The largest value of [`SpeedCap::max_speed`] over the path [m/s].
    fn peak_speed(&self) -> Real;
    /// Parameters where the cap's slope may jump (the nodes of a tabulated profile), increasing: the
    /// timing's grid includes them, so that no grid segment straddles a kink that its interior
    /// checks could miss. None by default.
    fn kinks(&self) -> Vec<Real> {
        Vec::new()
    }
}

/// A joint path with a cap's kinks added to its breakpoints, so that the grid includes them.
#[derive(Debug)]
struct WithKinks<'a> {
    path: &'a dyn JointPath,
    breaks: Vec<Real>,
}

impl<'a> WithKinks<'a> {
    /// `path` with the kinks of `cap` read from `start` (those inside the path), merged with its own
    /// breakpoints.
    fn new(path: &'a dyn JointPath, cap: &dyn SpeedCap, start: Real) -> WithKinks<'a> {
        let length = path.length();
        let mut breaks: Vec<Real> = cap
            .kinks()
            .into_iter()
            .map(|k| k - start)
            .filter(|&k| k > 0.0 && k < length)
            .chain(path.breakpoints().iter().copied())
            .collect();
        breaks.sort_by(|a, b| a.total_cmp(b));
        breaks.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * length);
        WithKinks { path, breaks }
    }
}

impl JointPath for WithKinks<'_> {
    fn length(&self) -> Real {
        self.path.length()
    }
    #[inline]
    fn eval(&self, s: Real) -> crate::timing::joint_path::JointPathPoint {
        self.path.eval(s)
    }
    #[inline]
    fn eval_sweep(&self, s: Real, hint: &mut usize) -> crate::timing::joint_path::JointPathPoint {
        self.path.eval_sweep(s, hint)
    }
    fn breakpoints(&self) -> &[Real] {
        &self.breaks
    }
}

/// [`time_optimal`] with the TCP speed also capped by `cap(s)` along the path (with
/// `limits.tcp_speed_max` as well, the tighter of the two holds; without it, `cap`'s peak is the cap
/// where the profile is not tighter).
///
/// # Errors
/// As [`time_optimal`]; [`Error::InvalidInput`] for a cap that is not finite and positive at some
/// grid point, or without a robot.
pub fn time_optimal_capped(
    path: &dyn JointPath,
    robot: Option<&Robot>,
    limits: &Limits,
    cap: Option<&dyn SpeedCap>,
    options: &Options,
) -> Result<Solution> {
    let mut limits = *limits;
    if let Some(c) = cap {
        let peak = c.peak_speed();
        if !(peak.is_finite() && peak > 0.0) {
            return Err(Error::invalid(
                "limits.tcp_speed_profile",
                format!("its peak must be finite and positive, got {peak} m/s"),
            ));
        }
        limits.tcp_speed_max = Some(limits.tcp_speed_max.map_or(peak, |v| v.min(peak)));
    }
    let limits = &limits;
    limits.validate()?;
    check_options(path, options)?;
    if let Some(c) = cap {
        // The profile's own values, at its grid and breakpoints, before any solve relies on them.
        for &s in path.breakpoints().iter().chain(grid(path, 1001).iter()) {
            let v = c.max_speed(s);
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::invalid(
                    "limits.tcp_speed_profile",
                    format!("must be finite and positive, got {v} m/s at s = {s}"),
                ));
            }
        }
    }
    let mut ev = Evaluator::new(path, robot, limits)?.with_cap(cap);
    if limits.qddd_max.is_some() {
        // The second-order optimum under the same velocity, acceleration and torque limits: the
        // first reference of the jerk-limited programs and the yardstick of its penalty.
        let second = time_optimal_capped(
            path,
            robot,
            &Limits {
                qddd_max: None,
                ..*limits
            },
            cap,
            options,
        )?;
        let n = options
            .gridpoints
            .unwrap_or_else(|| default_jerk_gridpoints(path));
        return jerk_limited(&mut ev, limits, options, n, &second);
    }
    match options.gridpoints {
        Some(n) => second_order(&mut ev, limits, options, n),
        None => {
            let mut n = AUTO_START_POINTS.max(2 * path.breakpoints().len() + 1);
            let mut coarse: Option<Solution> = None;
            loop {
                let last = 2 * n - 1 > MAX_GRIDPOINTS;
                match second_order(&mut ev, limits, options, n) {
                    Ok(fine) => {
                        let settled = coarse.as_ref().is_some_and(|c| {
                            (c.duration() - fine.duration()).abs() / fine.duration()
                                < AUTO_REL_CHANGE
                        });
                        if settled || last {
                            return Ok(fine);
                        }
                        coarse = Some(fine);
                    }
                    // A grid too coarse for a sharp turn of the joint path can leave a segment
                    // whose certified bounds collapse to rest at both ends; a finer grid resolves
                    // the turn. Only the finest grid's verdict is final.
                    Err(Error::Infeasible { .. }) if !last => coarse = None,
                    Err(e) => return Err(e),
                }
                n = 2 * n - 1;
            }
        }
    }
}

/// How a Cartesian path is timed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Law {
    /// As fast as the limits allow.
    TimeOptimal,
    /// Constant TCP speed (the feed) [m/s] wherever the limits allow it, slower only where they
    /// bind: the time-optimal timing under a TCP speed cap at the feed.
    Feed {
        /// The feed [m/s].
        speed: Real,
    },
}

/// The timing of a Cartesian path under a [`Law`], with the joint path it was solved on.
#[derive(Debug, Clone)]
pub struct CartesianTiming {
    /// The path in joint space (IK along it, tabulated; its parameter is the path's own `s`).
    pub joint_path: CartesianJointPath,
    /// The scaling with its slowdowns and certificate.
    pub solution: Solution,
}

impl CartesianTiming {
    /// The timing for the rest of the library ([`crate::nodes`], [`crate::reference`]).
    pub fn timing(&self) -> Timing {
        self.solution.timing()
    }
}

/// The time-optimal or constant-feed timing of a Cartesian path for `robot`: the path solved into
/// joint space ([`CartesianJointPath`], the first pose on the IK branch nearest
/// `node_options.start_reference`), then [`time_optimal`] under `limits`, with a TCP speed cap at the
/// feed for [`Law::Feed`] (replacing any cap in `limits`). A path with corners ([`Path::corners`])
/// is timed piece by piece, at rest at every corner (turning one at speed would take an infinite
/// joint acceleration), and the pieces joined: slowdowns and the certificate in the whole path's
/// `s` and `t`. On the built-in paths `s` is arc length, so
/// the slowdown zones are in metres of path and their speeds are TCP speeds [m/s].
///
/// # Errors
/// [`Error::InvalidInput`] for a non-positive or non-finite feed; the errors of
/// [`CartesianJointPath::new`] and [`time_optimal`].
pub fn time_cartesian(
    path: &dyn Path,
    robot: &Robot,
    node_options: &NodeOptions,
    limits: &Limits,
    law: Law,
    options: &Options,
) -> Result<CartesianTiming> {
    let limits = law_limits(limits, law)?;
    let joint_path = CartesianJointPath::new(path, robot, node_options)?;
    let solution = time_pieces(&joint_path, robot, &limits, None, options)?;
    Ok(CartesianTiming {
        joint_path,
        solution,
    })
}

/// A [`SpeedCap`] read from `start` on: the cap of one piece of a path.
#[derive(Debug)]
struct ShiftedCap<'a> {
    cap: &'a dyn SpeedCap,
    start: Real,
}

impl SpeedCap for ShiftedCap<'_> {
    fn max_speed(&self, s: Real) -> Real {
        self.cap.max_speed(self.start + s)
    }
    fn peak_speed(&self) -> Real {
        self.cap.peak_speed()
    }
    fn kinks(&self) -> Vec<Real> {
        self.cap
            .kinks()
            .into_iter()
            .map(|k| k - self.start)
            .collect()
    }
}

/// [`time_optimal_capped`] on each smooth piece of `jp`, at rest at every corner between them (the
/// TCP cannot turn a corner at speed with finite joint acceleration), joined into one solution:
/// the slowdowns and the certificate's extremes in the whole path's `s` and `t`.
fn time_pieces(
    jp: &CartesianJointPath,
    robot: &Robot,
    limits: &Limits,
    cap: Option<&dyn SpeedCap>,
    options: &Options,
) -> Result<Solution> {
    let n = jp.pieces();
    if n == 1 {
        return match cap {
            Some(c) => time_optimal_capped(
                &WithKinks::new(jp, c, 0.0),
                Some(robot),
                limits,
                cap,
                options,
            ),
            None => time_optimal_capped(jp, Some(robot), limits, None, options),
        };
    }
    let mut parts = Vec::with_capacity(n);
    for k in 0..n {
        let (start, length) = jp.piece_span(k);
        let shifted = cap.map(|c| ShiftedCap { cap: c, start });
        let o = Options {
            sd_start: if k == 0 { options.sd_start } else { 0.0 },
            sd_end: if k + 1 == n { options.sd_end } else { 0.0 },
            ..*options
        };
        let piece = jp.piece(k);
        let kinked = cap.map(|c| WithKinks::new(&piece, c, start));
        let path: &dyn JointPath = match &kinked {
            Some(w) => w,
            None => &piece,
        };
        let sol = time_optimal_capped(
            path,
            Some(robot),
            limits,
            shifted.as_ref().map(|c| c as &dyn SpeedCap),
            &o,
        )
        .map_err(|e| match e {
            Error::Infeasible { s, reason } => Error::Infeasible {
                s: start + s,
                reason: format!(
                    "{reason} (on piece {} of {n}, s = {:.4} to {:.4} m)",
                    k + 1,
                    start,
                    start + length
                ),
            },
            e => e.within(format!(
                "piece {} of {n} of the path (s = {:.4} to {:.4} m)",
                k + 1,
                start,
                start + length
            )),
        })?;
        parts.push((start, sol));
    }
    Ok(join_solutions(&parts))
}

/// Solutions of consecutive pieces (each with the parameter where it starts) as one.
fn join_solutions(parts: &[(Real, Solution)]) -> Solution {
    let scalings: Vec<(Real, &PathScaling)> = parts
        .iter()
        .map(|(s0, p)| (*s0, p.scaling.as_ref()))
        .collect();
    let mut slowdowns = Vec::new();
    let mut extremes: Vec<Extreme> = Vec::new();
    let (mut t0, mut samples, mut gridpoints, mut tightened) = (0.0, 0, 0, 0);
    let mut second: Option<Real> = Some(0.0);
    for (s0, p) in parts {
        slowdowns.extend(p.slowdowns.iter().map(|z| Slowdown {
            s_start: z.s_start + s0,
            s_end: z.s_end + s0,
            s_lowest: z.s_lowest + s0,
            ..*z
        }));
        for e in &p.certificate.extremes {
            let shifted = Extreme {
                t: e.t + t0,
                s: e.s + s0,
                ..*e
            };
            match extremes.iter_mut().find(|x| x.limit == e.limit) {
                Some(x) if e.ratio > x.ratio => *x = shifted,
                Some(_) => {}
                None => extremes.push(shifted),
            }
        }
        samples += p.certificate.samples;
        gridpoints += p.gridpoints;
        tightened += p.tightened_segments;
        second = match (second, p.second_order_duration) {
            (Some(a), Some(b)) => Some(a + b),
            _ => None,
        };
        t0 += p.duration();
    }
    Solution {
        scaling: Arc::new(PathScaling::concat(&scalings)),
        slowdowns,
        gridpoints,
        second_order_duration: second,
        certificate: Certificate {
            period_s: parts[0].1.certificate.period_s,
            samples,
            extremes,
        },
        tightened_segments: tightened,
    }
}

/// The limits of a [`Law`]: a TCP cap at the feed for [`Law::Feed`].
fn law_limits(limits: &Limits, law: Law) -> Result<Limits> {
    let mut limits = *limits;
    if let Law::Feed { speed } = law {
        if !(speed.is_finite() && speed > 0.0) {
            return Err(Error::invalid(
                "timing.speed_mm_s",
                format!(
                    "the feed must be finite and positive, got {} mm/s",
                    speed * 1e3
                ),
            ));
        }
        limits.tcp_speed_max = Some(speed);
    }
    limits.validate()?;
    Ok(limits)
}

impl CartesianTiming {
    /// The same joint path timed again under `law` with the TCP speed also capped by `cap` along
    /// the path (a scheduled feed as the upper bound, [`time_optimal_capped`]); the IK is not
    /// solved again.
    ///
    /// # Errors
    /// As [`time_cartesian`] and [`time_optimal_capped`].
    pub fn retimed(
        &self,
        robot: &Robot,
        limits: &Limits,
        law: Law,
        cap: &dyn SpeedCap,
        options: &Options,
    ) -> Result<CartesianTiming> {
        let limits = law_limits(limits, law)?;
        let solution = time_pieces(&self.joint_path, robot, &limits, Some(cap), options)?;
        Ok(CartesianTiming {
            joint_path: self.joint_path.clone(),
            solution,
        })
    }
}

fn check_options(path: &dyn JointPath, o: &Options) -> Result<()> {
    let length = path.length();
    if !(length.is_finite() && length > 0.0) {
        return Err(Error::invalid(
            "path",
            format!("its length must be finite and positive, got {length}"),
        ));
    }
    for (name, v) in [("sd_start", o.sd_start), ("sd_end", o.sd_end)] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(Error::invalid(
                name,
                format!("must be finite and non-negative, got {v}"),
            ));
        }
        // Squared in the solve: 1e300 became "sd_start = inf" in the infeasibility message.
        if v > LIMIT_RANGE.1 {
            return Err(Error::invalid(
                name,
                format!("{v:e} is beyond {:e}", LIMIT_RANGE.1),
            ));
        }
    }
    if let Some(n) = o.gridpoints
        && !(2..=MAX_GRIDPOINTS).contains(&n)
    {
        return Err(Error::invalid(
            "gridpoints",
            format!("must lie in [2, {MAX_GRIDPOINTS}], got {n}"),
        ));
    }
    if !(o.certify_period.is_finite() && o.certify_period > 0.0) {
        return Err(Error::invalid(
            "certify_period",
            format!("must be finite and positive, got {} s", o.certify_period),
        ));
    }
    Ok(())
}

/// `n` grid points on `[0, length]` (at least 2). When there are at least two segments per interval
/// between the path's breakpoints, the grid includes every breakpoint, each interval divided evenly
/// with a share of the segments proportional to its length (largest remainders); otherwise it is
/// uniform (and the interior checks take care of the kinks).
pub(crate) fn grid(path: &dyn JointPath, n: usize) -> Vec<Real> {
    let length = path.length();
    let mut ends: Vec<Real> = vec![0.0];
    for &b in path.breakpoints() {
        if b > ends[ends.len() - 1] && b < length {
            ends.push(b);
        }
    }
    ends.push(length);
    if n.max(2) - 1 < 2 * (ends.len() - 1) {
        ends = vec![0.0, length];
    }
    let intervals = ends.len() - 1;
    let segments = (n.max(2) - 1).max(intervals);
    let ideal: Vec<Real> = ends
        .windows(2)
        .map(|w| (w[1] - w[0]) / length * segments as Real)
        .collect();
    let mut counts: Vec<usize> = ideal.iter().map(|&c| (c.floor() as usize).max(1)).collect();
    let mut used: usize = counts.iter().sum();
    if used < segments {
        let mut order: Vec<usize> = (0..intervals).collect();
        order.sort_by(|&a, &b| {
            let fa = ideal[a] - counts[a] as Real;
            let fb = ideal[b] - counts[b] as Real;
            fb.total_cmp(&fa)
        });
        for &k in order.iter().cycle().take(segments - used) {
            counts[k] += 1;
        }
        used = segments;
    }
    let mut g = Vec::with_capacity(used + 1);
    for (k, w) in ends.windows(2).enumerate() {
        let c = counts[k];
        for m in 0..c {
            g.push(w[0] + (w[1] - w[0]) * (m as Real) / (c as Real));
        }
    }
    g.push(length);
    g
}

/// The jerk-limited solution on `n` grid points ([`jerk`]), tightened and certified; `second` is the
/// second-order optimum (its penalty yardstick).
fn jerk_limited(
    ev: &mut Evaluator,
    limits: &Limits,
    options: &Options,
    n: usize,
    second: &Solution,
) -> Result<Solution> {
    if n < MIN_JERK_GRIDPOINTS {
        return Err(Error::invalid(
            "gridpoints",
            format!(
                "jerk-limited timing needs at least {MIN_JERK_GRIDPOINTS} grid points, got {n}"
            ),
        ));
    }
    let g = grid(ev.path, n);
    let rows: Vec<Rows> = g.iter().map(|&s| ev.rows(s).1).collect();
    // At a breakpoint q''' jumps (a cubic spline's knot): the jerk rows at the right end of the
    // segment before it need the left limit, which the path gives just below the knot.
    let breaks = ev.path.breakpoints();
    let rows_left: Vec<Rows> = g
        .iter()
        .zip(&rows)
        .map(|(&s, r)| {
            if s > 0.0 && breaks.binary_search_by(|b| b.total_cmp(&s)).is_ok() {
                ev.rows(s.next_down()).1
            } else {
                *r
            }
        })
        .collect();
    let active = active_rows(limits);
    let interior = Interior::new(ev, &g, &active, true);
    // The second-order solution on this grid: x at the grid points from its scaling.
    let x2: Vec<Real> = g
        .iter()
        .map(|&s| {
            let pt = second.scaling.at(second.scaling.time_at(s));
            pt.sd * pt.sd
        })
        .collect();
    let p = jerk::JerkProblem {
        grid: &g,
        rows: &rows,
        rows_left: &rows_left,
        interior: &interior,
        active: &active,
        x_start: options.sd_start * options.sd_start,
        x_end: options.sd_end * options.sd_end,
        x2: &x2,
    };
    let mut margins = Margins::new(g.len() - 1);
    let mut cuts = jerk::Cuts::new(g.len() - 1);
    let (mut xr, mut start) = jerk::first_guess(&p);
    let mut previous = Real::INFINITY;
    let mut breaches = Vec::new();
    for _ in 0..jerk::MAX_PROGRAMS {
        let (sol, violated) = jerk::solve_program(&p, &xr, &margins, &cuts, &start)?;
        let mut raised = violated + jerk::tighten_interior(&p, &sol, &mut margins, &mut cuts);
        let scaling = jerk::scaling(&sol, &g)?;
        let duration = scaling.duration();
        if raised == 0 && jerk::converged(previous, duration) {
            check_samples(&scaling, options.certify_period)?;
            breaches.clear();
            // A jerk-limited profile riding a limit bends between grid points on a scale shorter
            // than the certificate's period: where it bulges over the limit between two samples
            // that only touch it, the samples would not see it. A check at a finer period first
            // tightens those segments too.
            let fine = (options.certify_period / FINE_CHECK_DIVISOR)
                .max(scaling.duration() / FINE_CHECK_MAX_SAMPLES);
            if fine < options.certify_period {
                certify::certify(ev, limits, &scaling, fine, &mut breaches);
            }
            let certificate =
                certify::certify(ev, limits, &scaling, options.certify_period, &mut breaches);
            raised += raise_for_breaches(&mut margins, &mut breaches);
            if raised == 0 {
                let x: Vec<Real> = sol.x.clone();
                let slowdowns = slowdowns(&g, &rows, &x, &active, limits);
                return Ok(Solution {
                    scaling: Arc::new(scaling),
                    slowdowns,
                    gridpoints: g.len(),
                    second_order_duration: Some(second.duration()),
                    certificate,
                    tightened_segments: margins.count(),
                });
            }
        }
        previous = duration;
        xr = jerk::reference(&p, &sol);
        start = sol;
    }
    Err(Error::Infeasible {
        s: 0.0,
        reason: format!(
            "the jerk-limited programs did not settle after {} rounds",
            jerk::MAX_PROGRAMS
        ),
    })
}

/// The indices of the second-order rows that have limits: accelerations, torques.
fn active_rows(limits: &Limits) -> Vec<usize> {
    (0..N2)
        .filter(|&k| {
            if k < DOF {
                limits.qdd_max.is_some()
            } else {
                limits.tau_max.is_some()
            }
        })
        .collect()
}

/// Default number of grid points of a jerk-limited solve on a path without breakpoints.
pub const DEFAULT_JERK_GRIDPOINTS: usize = 2000;
/// A jerk-limited solve on a spline puts this many grid segments in each knot interval by default
/// (within [`DEFAULT_JERK_GRIDPOINTS`] / 2 and twice it): the jerk-limited profile bends at every
/// knot, and its discretisation error falls with the segments per bend.
const JERK_SEGMENTS_PER_KNOT: usize = 40;

/// The default grid of a jerk-limited solve of `path`.
pub fn default_jerk_gridpoints(path: &dyn JointPath) -> usize {
    match path.breakpoints().len() {
        0 | 1 => DEFAULT_JERK_GRIDPOINTS,
        k => (JERK_SEGMENTS_PER_KNOT * (k - 1) + 1)
            .clamp(DEFAULT_JERK_GRIDPOINTS / 2, 2 * DEFAULT_JERK_GRIDPOINTS),
    }
}
/// Fewest grid points of a jerk-limited solve (two rest segments and room between them).
const MIN_JERK_GRIDPOINTS: usize = 8;

/// The second-order (velocity, acceleration, torque, TCP) solution on `n` grid points, tightened and
/// certified.
fn second_order(
    ev: &mut Evaluator,
    limits: &Limits,
    options: &Options,
    n: usize,
) -> Result<Solution> {
    let g = grid(ev.path, n);
    let rows: Vec<Rows> = g.iter().map(|&s| ev.rows(s).1).collect();
    let active = active_rows(limits);
    let segments = g.len() - 1;
    // The rows between grid points do not change from round to round: evaluated once.
    let interior = Interior::new(ev, &g, &active, false);
    let mut margins = Margins::new(segments);
    bound_first_order(&rows, &interior, &mut margins);
    let mut solver = ra::Solver::default();
    let mut changed: Option<Vec<usize>> = None;
    let mut breaches = Vec::new();
    let mut look = Vec::new();
    let mut mark = vec![false; segments];
    for _ in 0..MAX_ROUNDS {
        let problem = ra::Problem {
            grid: &g,
            rows: &rows,
            margins: &margins,
            active: &active,
            x_start: options.sd_start * options.sd_start,
            x_end: options.sd_end * options.sd_end,
        };
        solver.solve(&problem, changed.as_deref())?;
        let x = &solver.x;
        // Only the segments whose ends moved, or whose margins were raised, need a new look.
        for &i in &solver.x_changed {
            if i > 0 {
                mark[i - 1] = true;
            }
            if i < segments {
                mark[i] = true;
            }
        }
        for &i in changed.iter().flatten() {
            mark[i] = true;
        }
        look.clear();
        for (i, m) in mark.iter_mut().enumerate() {
            if *m {
                look.push(i);
                *m = false;
            }
        }
        let mut raised = tighten_interior(&interior, &rows, &g, x, &active, &mut margins, &look);
        if raised == 0 {
            let scaling = second_order_scaling(&g, x)?;
            check_samples(&scaling, options.certify_period)?;
            breaches.clear();
            let certificate =
                certify::certify(ev, limits, &scaling, options.certify_period, &mut breaches);
            raised += raise_for_breaches(&mut margins, &mut breaches);
            if raised == 0 {
                let slowdowns = slowdowns(&g, &rows, x, &active, limits);
                return Ok(Solution {
                    scaling: Arc::new(scaling),
                    slowdowns,
                    gridpoints: g.len(),
                    second_order_duration: None,
                    certificate,
                    tightened_segments: margins.count(),
                });
            }
        }
        changed = Some(margins.take_changed());
    }
    Err(Error::Infeasible {
        s: 0.0,
        reason: format!(
            "the limits still break between grid points after {MAX_ROUNDS} rounds of tightening"
        ),
    })
}

/// Raises the margins for the certificate's breaches, once per segment and row from its worst sample.
fn raise_for_breaches(margins: &mut Margins, breaches: &mut [certify::Breach]) -> usize {
    breaches.sort_by_key(|b| b.segment);
    let mut raised = 0;
    for run in breaches.chunk_by(|a, b| a.segment == b.segment) {
        let mut worst = [Real::NEG_INFINITY; NROWS];
        for b in run {
            worst[b.row] = worst[b.row].max(b.value);
        }
        raised += raise_margins(
            margins,
            run[0].segment,
            &worst,
            &[Real::NEG_INFINITY; NROWS],
        );
    }
    raised
}

fn check_samples(scaling: &PathScaling, period: Real) -> Result<()> {
    let samples = scaling.duration() / period;
    if !(samples <= MAX_CERTIFY_SAMPLES) {
        return Err(Error::invalid(
            "certify_period",
            format!(
                "{period} s gives {samples:.3e} samples over {} s, more than {MAX_CERTIFY_SAMPLES:e}",
                scaling.duration()
            ),
        ));
    }
    Ok(())
}

/// The rows at the interior points of every segment ([`INTERIOR_FRACTIONS`]), compactly: per point
/// the first-order rows, then `(alpha, beta, gamma)` of each active second-order row.
pub(crate) struct Interior {
    stride: usize,
    data: Vec<Real>,
}

impl Interior {
    /// With the jerk rows (`j1, j2, j3` of each joint) after the others when `jerk` is set.
    fn new(ev: &mut Evaluator, g: &[Real], active: &[usize], jerk: bool) -> Interior {
        let stride = NV + 3 * active.len() + if jerk { 3 * rows::NJ } else { 0 };
        let points = (g.len() - 1) * INTERIOR_FRACTIONS.len();
        let mut data = Vec::with_capacity(points * stride);
        let mut hint = 0;
        for w in g.windows(2) {
            for f in INTERIOR_FRACTIONS {
                let s = w[0] + f * (w[1] - w[0]);
                let p = ev.path.eval_sweep(s, &mut hint);
                ev.compact_into(s, &p, active, &mut data);
                if jerk {
                    let r = ev.rows_of(s, &p);
                    data.extend(r.j.iter().flatten());
                }
            }
        }
        Interior { stride, data }
    }

    /// The rows of interior point `f` of segment `i`.
    #[inline]
    pub(crate) fn point(&self, i: usize, f: usize) -> &[Real] {
        let start = (i * INTERIOR_FRACTIONS.len() + f) * self.stride;
        &self.data[start..start + self.stride]
    }
}

/// Margins on the first-order rows, before any solve: on a segment, `x` is affine in `s`, so with
/// `x` at most the caps at both ends it is at most the chord of the caps in between. Where a
/// first-order row would exceed its limit on that chord, every first-order row of the segment gets
/// the margin that scales the caps at both ends down until it does not.
fn bound_first_order(rows: &[Rows], interior: &Interior, margins: &mut Margins) {
    let caps: Vec<Real> = rows.iter().map(|r| r.x_max(None)).collect();
    let limit = 1.0 - INTERIOR_TARGET;
    for i in 0..rows.len() - 1 {
        // Only where the caps are alike: a chord towards a far larger cap (a joint almost at rest at
        // one end) would cost much more than it saves; the checks after the solve take those.
        if !(caps[i].is_finite() && caps[i + 1].is_finite())
            || caps[i].max(caps[i + 1]) > CHORD_CAP_RATIO * caps[i].min(caps[i + 1])
        {
            continue;
        }
        let mut scale: Real = 1.0;
        for (f, frac) in INTERIOR_FRACTIONS.iter().enumerate() {
            let chord = (1.0 - frac) * caps[i] + frac * caps[i + 1];
            for &xb in &interior.point(i, f)[..NV] {
                let v = xb * chord;
                if v > limit {
                    scale = scale.min(limit / v);
                }
            }
        }
        if scale < 1.0 {
            for k in 0..NV {
                margins.raise(i, k, 1.0 - scale);
            }
        }
    }
    margins.take_changed();
}

/// Checks the listed segments at their interior points and raises the margin of each row that comes
/// closer than [`INTERIOR_TARGET`] to its limit there, once per segment and row from its worst point.
/// Returns how many margins were raised.
fn tighten_interior(
    interior: &Interior,
    rows: &[Rows],
    g: &[Real],
    x: &[Real],
    active: &[usize],
    margins: &mut Margins,
    segments: &[usize],
) -> usize {
    let mut raised = 0;
    for &i in segments {
        let d = g[i + 1] - g[i];
        let u = (x[i + 1] - x[i]) / (2.0 * d);
        let mut worst = [Real::NEG_INFINITY; NROWS];
        let mut ends = [Real::NEG_INFINITY; NROWS];
        for (r, xe) in [(&rows[i], x[i]), (&rows[i + 1], x[i + 1])] {
            for k in 0..NV {
                ends[k] = ends[k].max(r.xb[k] * xe);
            }
            for &k in active {
                ends[NV + k] = ends[NV + k].max((r.a[k] * u + r.b[k] * xe + r.c[k]).abs());
            }
        }
        for (f, frac) in INTERIOR_FRACTIONS.iter().enumerate() {
            let xs = (x[i] + 2.0 * u * frac * d).max(0.0);
            let r = interior.point(i, f);
            let (xb, abc) = r.split_at(NV);
            for k in 0..NV {
                worst[k] = worst[k].max(xb[k] * xs);
            }
            for (c, &k) in abc.chunks_exact(3).zip(active) {
                worst[NV + k] = worst[NV + k].max((c[0] * u + c[1] * xs + c[2]).abs());
            }
        }
        raised += raise_margins(margins, i, &worst, &ends);
    }
    raised
}

/// Raises the margins of segment `i` where a row's worst value exceeds `1 - INTERIOR_TARGET`, by that
/// excess and a little more (the bulge between grid points changes a little with the solution).
pub(crate) fn raise_margins(
    margins: &mut Margins,
    i: usize,
    worst: &[Real; NROWS],
    ends: &[Real; NROWS],
) -> usize {
    let limit = 1.0 - INTERIOR_TARGET;
    let mut raised = 0;
    for (k, &v) in worst.iter().enumerate() {
        if v > limit + ROW_ROUNDING {
            let m = margins.get(i).map_or(0.0, |m| m[k]);
            let mut next = match margins.last(i, k) {
                // Raised before without absorbing the excess: the row moves only by a fraction of
                // its margin (a neighbouring limit holds one end of the segment). The secant through
                // the last two rounds gives that fraction.
                Some((m0, v0)) if m > m0 => {
                    let slope = (v0 - v) / (m - m0);
                    if slope > SECANT_MIN_SLOPE {
                        m + MARGIN_GROWTH * (v - limit) / slope
                    } else {
                        // Too flat to use: the row hardly follows the margin, so steps of the size
                        // of the excess may never reach it. The step at least doubles each round.
                        m + (MARGIN_REGROWTH * (v - limit)).max(2.0 * (m - m0))
                    }
                }
                _ => m + MARGIN_GROWTH * (v - limit),
            };
            // Where a first-order row is not at its bound at the segment's ends (it peaks inside),
            // lowering the bound moves nothing until it reaches the ends' value: go straight to the
            // bound that scales x, and with it the peak, down to the limit.
            let end = ends[k];
            if k < NV && end > 0.0 && end < (1.0 - m) * (1.0 - 1e-9) {
                next = next.max(1.0 - limit * end / v);
            }
            margins.record(i, k, next.min(1.0), (m, v));
            raised += 1;
        }
    }
    raised
}

/// The scaling of a second-order solution: `sdd` constant on each segment.
fn second_order_scaling(g: &[Real], x: &[Real]) -> Result<PathScaling> {
    let n = g.len() - 1;
    let sd: Vec<Real> = x.iter().map(|&v| v.max(0.0).sqrt()).collect();
    let mut t = Vec::with_capacity(n + 1);
    let mut pieces = Vec::with_capacity(n);
    t.push(0.0);
    for i in 0..n {
        let d = g[i + 1] - g[i];
        let v = sd[i] + sd[i + 1];
        if !(v > 0.0) {
            return Err(Error::Infeasible {
                s: g[i],
                reason: "the limits stop the motion on a whole grid segment (zero speed at both of its ends)".into(),
            });
        }
        t.push(t[i] + 2.0 * d / v);
        pieces.push(Piece::Affine {
            u: (x[i + 1] - x[i]) / (2.0 * d),
            w: 0.0,
        });
    }
    Ok(PathScaling {
        s: g.to_vec(),
        t,
        sd,
        pieces,
    })
}

/// The slowdown zones of a solution on its grid: runs of grid points whose speed is more than
/// [`SLOWDOWN_REL`] below the reference speed (the TCP cap when set, otherwise the joint velocity
/// limits), widened to the neighbouring grid points, each with the row nearest its limit at its
/// relatively slowest point.
fn slowdowns(
    g: &[Real],
    rows: &[Rows],
    x: &[Real],
    active: &[usize],
    limits: &Limits,
) -> Vec<Slowdown> {
    let n = g.len() - 1;
    let reference = |i: usize| -> Real {
        let r = &rows[i];
        if limits.tcp_speed_max.is_some() {
            if r.xb[DOF] > 0.0 {
                1.0 / r.xb[DOF]
            } else {
                Real::INFINITY
            }
        } else {
            r.x_max(None)
        }
    };
    let keep = (1.0 - SLOWDOWN_REL) * (1.0 - SLOWDOWN_REL);
    let mut zones = Vec::new();
    let mut i = 0;
    while i <= n {
        let xr = reference(i);
        if !(xr.is_finite() && x[i] < keep * xr) {
            i += 1;
            continue;
        }
        let start = i;
        let (mut low, mut low_ratio) = (i, Real::INFINITY);
        while i <= n {
            let xr = reference(i);
            if !(xr.is_finite() && x[i] < keep * xr) {
                break;
            }
            let ratio = x[i] / xr;
            if ratio < low_ratio {
                low_ratio = ratio;
                low = i;
            }
            i += 1;
        }
        let end = i - 1;
        let (limit, joint) = binding(g, rows, x, active, low, limits.tcp_speed_max.is_some());
        // x is affine between grid points, so the zone reaches to the neighbouring grid points that are
        // not slow: every slow instant lies inside it.
        zones.push(Slowdown {
            s_start: g[start.saturating_sub(1)],
            s_end: g[(end + 1).min(n)],
            s_lowest: g[low],
            lowest_speed: x[low].max(0.0).sqrt(),
            reference_speed: reference(low).sqrt(),
            joint,
            limit,
        });
    }
    zones
}

/// The row nearest its limit at grid point `i` (over the segments on both sides), excluding the TCP
/// row when it is the reference.
fn binding(
    g: &[Real],
    rows: &[Rows],
    x: &[Real],
    active: &[usize],
    i: usize,
    tcp_is_reference: bool,
) -> (LimitKind, Option<usize>) {
    let n = g.len() - 1;
    let r = &rows[i];
    let mut best = (0.0, NROWS);
    for k in 0..NV {
        if k == DOF && tcp_is_reference {
            continue;
        }
        let v = (r.xb[k] * x[i]).max(0.0).sqrt();
        if v > best.0 {
            best = (v, k);
        }
    }
    for seg in [i.checked_sub(1), (i < n).then_some(i)]
        .into_iter()
        .flatten()
    {
        let u = (x[seg + 1] - x[seg]) / (2.0 * (g[seg + 1] - g[seg]));
        for &k in active {
            let v = (r.a[k] * u + r.b[k] * x[i] + r.c[k]).abs();
            if v > best.0 {
                best = (v, NV + k);
            }
        }
    }
    if best.1 == NROWS || (i == 0 || i == n) && best.0 < 0.5 {
        return (LimitKind::Boundary, None);
    }
    rows::row_kind(best.1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::timing::joint_path::{CubicSplinePath, EndCondition};

    fn path() -> CubicSplinePath {
        let s: Vec<Real> = (0..6).map(|i| i as Real * 0.4).collect();
        let q: Vec<Joints> = (0..6)
            .map(|i| {
                let t = i as Real;
                Joints::from_fn(|j, _| (0.7 * t + j as Real).sin() * (0.5 + 0.1 * j as Real))
            })
            .collect();
        CubicSplinePath::new(&s, &q, EndCondition::NotAKnot, EndCondition::NotAKnot).unwrap()
    }

    #[test]
    fn grid_includes_breakpoints_and_has_the_count() {
        let p = path();
        for n in [2, 7, 100, 1001] {
            let g = grid(&p, n);
            assert_eq!(g.len(), n);
            assert!(g.windows(2).all(|w| w[1] > w[0]));
            if n > 2 * p.breakpoints().len() {
                for b in p.breakpoints() {
                    assert!(g.iter().any(|x| x == b), "{n}: {b}");
                }
            }
        }
    }
}
