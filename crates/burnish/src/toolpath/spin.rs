//! Free spin about the tool axis (issue 11, item 5): the spin angle and the IK solution at every
//! waypoint of the job chosen by dynamic programming, then the spin smoothed into a C4 law per pass.
//!
//! States at a waypoint are (spin sample `psi_j = j step`, IK solution `i` of the pose turned by
//! `Rz(psi_j)` about the tool axis), at most `360 / step x 8`. A state is feasible when its solution is
//! inside the joint ranges (the IK returns only those) and away from the wrist singularity
//! (`|sin q5| >= sin(wrist_margin)`: for the spherical wrists the analytic IK handles, the one
//! singularity a spin can move). A transition from the previous waypoint is allowed when the spin
//! changes by at most `window` samples, no joint moves more than `max_step`, and no joint exceeds its
//! speed limit over the waypoint's time at the feed; its cost is the weighted joint motion
//! `sum_m w_m |dq_m|` (multi-turn joints compared modulo a turn). Across a link any transition is
//! allowed. The DP keeps two stages of costs and one back-pointer per state, so memory is
//! `O(waypoints x states)` bytes of back-pointers.
//!
//! Where a waypoint has no feasible state, or no allowed transition reaches it, the spot is reported
//! with its pass, arc length and cause, and the search restarts from it.

use nalgebra::UnitQuaternion;
use serde::Serialize;

use crate::error::{Error, Result};
use crate::interp::BSpline;
use crate::kinematics::NoSolution;
use crate::math::{Joints, Pose, Real, Vec3, round_fast, wrap_pi};
use crate::path::Path;
use crate::robot::Robot;

use super::path::{SpanKind, SpinLaw, ToolPath};

/// Why a waypoint cannot be reached.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Cause {
    /// No spin puts the wrist centre within reach, or the orientation is out of the wrist's reach.
    OutOfReach,
    /// Every geometric solution violates a joint range.
    JointRange,
    /// Every in-range solution is at the wrist singularity.
    Singular,
    /// Solutions exist, but none is reachable from the previous waypoint within the joint step and
    /// speed limits.
    SpeedLimit,
}

/// A waypoint no feasible state reaches.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Infeasible {
    /// Pass number (0-based, in the order of travel).
    pub pass: usize,
    /// Arc length along the pass [m].
    pub s_m: Real,
    /// The cause.
    pub cause: Cause,
}

/// A pose to reach, with where it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Waypoint {
    /// Pass number.
    pub pass: usize,
    /// Arc length along the pass [m].
    pub s: Real,
    /// TCP pose at spin 0 (tool x along the travel), base frame.
    pub pose: Pose,
    /// Time since the previous waypoint at the feed [s] (ignored after a link).
    pub dt: Real,
    /// A link separates this waypoint from the previous one (any transition allowed).
    pub after_link: bool,
    /// The spin [rad] that turns tool x onto the job's reference direction (the first waypoint's
    /// tool x, projected on this tool x-y plane): spin samples are counted from it, so a constant
    /// sample keeps the tool's orientation about its axis steady in space while the travel turns.
    pub offset: Real,
}

/// Options of the spin search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpinOptions {
    /// Spin sample step [rad] (default 5 deg; must divide a turn).
    pub step: Real,
    /// Largest spin change between consecutive waypoints, in samples (default 1).
    pub window: usize,
    /// Joint weights of the motion cost (default 1 each).
    pub weights: [Real; 6],
    /// Largest single-joint change between consecutive waypoints [rad] (default 30 deg).
    pub max_step: Real,
    /// Smallest allowed `|q5|` distance from the wrist singularity [rad] (default 5 deg).
    pub wrist_margin: Real,
    /// Half-width of the moving average applied three times before the spline (waypoints, default 4).
    pub smoothing: usize,
}

impl Default for SpinOptions {
    fn default() -> Self {
        SpinOptions {
            step: 5f64.to_radians(),
            window: 1,
            weights: [1.0; 6],
            max_step: 30f64.to_radians(),
            wrist_margin: 5f64.to_radians(),
            smoothing: 4,
        }
    }
}

/// The DP's answer.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpinPlan {
    /// Chosen spin at each waypoint relative to the travel (the spin law's value), unwrapped along
    /// each pass [rad].
    pub spin: Vec<Real>,
    /// The chosen spin sample relative to the reference direction, unwrapped [rad].
    pub absolute: Vec<Real>,
    /// Chosen joint values at each waypoint (multi-turn joints made continuous) [rad].
    #[serde(skip)]
    pub q: Vec<Joints>,
    /// Total weighted joint motion of the chosen states [rad].
    pub cost: Real,
    /// Waypoints no feasible state reaches.
    pub infeasible: Vec<Infeasible>,
    /// Number of states examined.
    pub states: usize,
}

/// The maximum number of spin samples (a 0.1 deg step).
pub const MAX_SPIN_SAMPLES: usize = 3600;

/// Reusable storage of the search.
#[derive(Debug, Default)]
pub struct SpinWorkspace {
    /// Per state of the current and previous stage: joint values.
    q: [Vec<[Real; 6]>; 2],
    cost: [Vec<Real>; 2],
    /// Solutions per spin sample in each stage.
    count: [Vec<u8>; 2],
    /// Back-pointers: previous state index per state, `u32::MAX` for a fresh start.
    back: Vec<u32>,
    /// Fast path: the base IK solution each state comes from.
    base_of: [Vec<u8>; 2],
    /// Fast path: the base solutions' joints 1-5 of the current and previous stage.
    base_q: [[[Real; 6]; 8]; 2],
    base_n: [usize; 2],
    /// Fast path: each stage's states laid out densely by spin sample and base solution (index
    /// `j * 8 + b`, infinite cost where the base has no state), so that the transition loop runs
    /// over a fixed eight lanes without branches.
    dense_cost: [Vec<Real>; 2],
    /// Fast path: joint 6 of the dense states [rad].
    dense_q6: [Vec<Real>; 2],
    /// Fast path: the state index of each dense slot.
    dense_state: [Vec<u32>; 2],
}

/// Whether turning the TCP about its z axis by `psi` is turning joint 6 by `sign psi` (the tool axis
/// on the flange axis): checked on the arm itself at the first waypoint, not assumed.
fn spin_is_joint6(robot: &Robot, wp: &Waypoint) -> Option<Real> {
    let t = robot.flange_from_tool();
    let tz = t.rotation * Vec3::z();
    if !(tz.x.abs() < 1e-12 && tz.y.abs() < 1e-12 && t.translation.vector.xy().norm() < 1e-12) {
        return None;
    }
    let sign = tz.z.signum();
    let sols = robot.inverse(&wp.pose);
    let q = *sols.first()?;
    let mut q2 = q;
    q2[5] += sign * 0.3;
    let want = wp.pose.rotation * UnitQuaternion::from_axis_angle(&Vec3::z_axis(), 0.3);
    let got = robot.forward(&q2);
    let same = got.rotation.angle_to(&want) < 1e-9
        && (got.translation.vector - wp.pose.translation.vector).norm() < 1e-9;
    same.then_some(sign)
}

/// Which base solutions lie within the wrist margin of the singularity (`|sin q5| < wrist_min`):
/// joint 5 does not turn with the spin, so once per waypoint rather than once per spin sample.
fn near_wrist(base: &[Joints], wrist_min: Real) -> [bool; 8] {
    let mut out = [false; 8];
    for (o, q) in out.iter_mut().zip(base) {
        *o = q[4].sin().abs() < wrist_min;
    }
    out
}

/// The feasible solutions of waypoint `wp` at spin sample `j` (at most 8, wrist singularity
/// excluded), with the base solution each comes from on the fast path; shared by the search and the
/// reconstruction so both see the same order.
#[allow(clippy::too_many_arguments)]
fn solutions(
    robot: &Robot,
    wp: &Waypoint,
    j: usize,
    step: Real,
    fast: Option<(Real, &[Joints], &[bool; 8])>,
    wrist_min: Real,
    out: &mut [[Real; 6]],
    from: &mut [u8],
) -> (usize, Option<NoSolution>, bool) {
    let mut c = 0;
    let mut singular = false;
    match fast {
        Some((sign, base, near_wrist)) => {
            let lim = &robot.limits()[5];
            for (b, q) in base.iter().enumerate() {
                if near_wrist[b] {
                    singular = true;
                    continue;
                }
                let q6 = q[5] + sign * j as Real * step;
                let tau = std::f64::consts::TAU;
                let Some(q6) = [q6, q6 - tau, q6 + tau]
                    .into_iter()
                    .find(|&x| lim.contains(x))
                else {
                    continue;
                };
                let mut v: [Real; 6] = (*q).into();
                v[5] = q6;
                out[c] = v;
                from[c] = b as u8;
                c += 1;
            }
            (c, None, singular)
        }
        None => {
            let rot = wp.pose.rotation
                * UnitQuaternion::from_axis_angle(&Vec3::z_axis(), wp.offset + j as Real * step);
            let sols = robot.inverse(&Pose::from_parts(wp.pose.translation, rot));
            for q in sols.iter() {
                if q[4].sin().abs() < wrist_min {
                    singular = true;
                    continue;
                }
                out[c] = (*q).into();
                from[c] = 0;
                c += 1;
            }
            (c, sols.why_none(), singular)
        }
    }
}

/// Chooses spin and IK solution at each waypoint (see the module docs).
///
/// # Errors
/// [`Error::Config`] for a step that does not divide a turn or is below 0.1 deg, non-finite weights
/// or limits.
pub fn plan_spin(
    robot: &Robot,
    waypoints: &[Waypoint],
    options: &SpinOptions,
    ws: &mut SpinWorkspace,
) -> Result<SpinPlan> {
    plan_spin_impl(robot, waypoints, options, ws, true)
}

fn plan_spin_impl(
    robot: &Robot,
    waypoints: &[Waypoint],
    options: &SpinOptions,
    ws: &mut SpinWorkspace,
    allow_fast: bool,
) -> Result<SpinPlan> {
    let samples = (std::f64::consts::TAU / options.step).round();
    if !(options.step > 0.0
        && samples <= MAX_SPIN_SAMPLES as Real
        && ((std::f64::consts::TAU / options.step) - samples).abs() < 1e-6)
    {
        return Err(Error::config(
            "spin_step_deg",
            format!(
                "must divide 360 deg into at most {MAX_SPIN_SAMPLES} steps, got {} deg",
                crate::error::approx(options.step.to_degrees())
            ),
        ));
    }
    if !(options.weights.iter().all(|w| w.is_finite() && *w >= 0.0)
        && options.max_step > 0.0
        && options.wrist_margin >= 0.0)
    {
        return Err(Error::config(
            "spin",
            "weights must be finite and not negative, max_step positive",
        ));
    }
    let ns = samples as usize;
    let per = 8usize;
    let states = ns * per;
    let limits = robot.limits();
    let multi: [bool; 6] = std::array::from_fn(|m| limits[m].is_multi_turn());
    let vmax: [Real; 6] = std::array::from_fn(|m| limits[m].max_speed);
    let wrist_min = options.wrist_margin.sin();
    let window = options.window.min(ns / 2);
    for b in 0..2 {
        ws.q[b].clear();
        ws.q[b].resize(states, [0.0; 6]);
        ws.cost[b].clear();
        ws.cost[b].resize(states, Real::INFINITY);
        ws.count[b].clear();
        ws.count[b].resize(ns, 0);
    }
    for b in 0..2 {
        ws.base_of[b].clear();
        ws.base_of[b].resize(states, 0);
        ws.dense_cost[b].clear();
        ws.dense_cost[b].resize(states, Real::INFINITY);
        ws.dense_q6[b].clear();
        ws.dense_q6[b].resize(states, 0.0);
        ws.dense_state[b].clear();
        ws.dense_state[b].resize(states, u32::MAX);
    }
    ws.back.clear();
    ws.back
        .reserve(waypoints.len().saturating_mul(states).min(1 << 30));
    let fast = waypoints
        .first()
        .filter(|_| allow_fast)
        .and_then(|wp| spin_is_joint6(robot, wp));
    let mut infeasible = Vec::new();
    let mut examined = 0usize;
    let mut fresh = true;
    let mut stage_best: Vec<Option<u32>> = Vec::with_capacity(waypoints.len());
    for (k, wp) in waypoints.iter().enumerate() {
        let (cur, prev) = (k % 2, (k + 1) % 2);
        // IK of every spin sample (on the fast path: one IK, joint 6 turned).
        let mut any = false;
        let mut why: Option<NoSolution> = None;
        let mut singular = false;
        let base_sols = fast.map(|_| {
            let rot =
                wp.pose.rotation * UnitQuaternion::from_axis_angle(&Vec3::z_axis(), wp.offset);
            robot.inverse(&Pose::from_parts(wp.pose.translation, rot))
        });
        let mut wrist = [false; 8];
        if let Some(b) = &base_sols {
            ws.base_n[cur] = b.len();
            for (i, q) in b.iter().enumerate() {
                ws.base_q[cur][i] = (*q).into();
            }
            why = b.why_none();
            wrist = near_wrist(b, wrist_min);
        }
        for j in 0..ns {
            let f = match (fast, &base_sols) {
                (Some(sign), Some(b)) => Some((sign, &b[..], &wrist)),
                _ => None,
            };
            let (c, w, sing) = solutions(
                robot,
                wp,
                j,
                options.step,
                f,
                wrist_min,
                &mut ws.q[cur][j * per..(j + 1) * per],
                &mut ws.base_of[cur][j * per..(j + 1) * per],
            );
            singular |= sing;
            if c == 0 && why.is_none() {
                why = w;
            }
            ws.count[cur][j] = c as u8;
            any |= c > 0;
            examined += c;
        }
        let base = ws.back.len();
        ws.back.resize(base + states, u32::MAX);
        if !any {
            let cause = match why {
                Some(NoSolution::OutsideRanges { .. }) => Cause::JointRange,
                _ if singular => Cause::Singular,
                _ => Cause::OutOfReach,
            };
            infeasible.push(Infeasible {
                pass: wp.pass,
                s_m: wp.s,
                cause,
            });
            ws.cost[cur].iter_mut().for_each(|c| *c = Real::INFINITY);
            ws.count[cur].iter_mut().for_each(|c| *c = 0);
            ws.dense_cost[cur]
                .iter_mut()
                .for_each(|c| *c = Real::INFINITY);
            stage_best.push(None);
            fresh = true;
            continue;
        }
        let free = fresh || wp.after_link;
        let mut reached = false;
        // Split borrows: the previous stage is read, the current one written.
        let (q_prev, q_cur) = if cur == 0 {
            let (a, b) = ws.q.split_at_mut(1);
            (&b[0], &a[0])
        } else {
            let (a, b) = ws.q.split_at_mut(1);
            (&a[0], &b[0])
        };
        let (c_prev, c_cur) = if cur == 0 {
            let (a, b) = ws.cost.split_at_mut(1);
            (&b[0], &mut a[0])
        } else {
            let (a, b) = ws.cost.split_at_mut(1);
            (&a[0], &mut b[0])
        };
        let n_prev = &ws.count[prev];
        let n_cur = &ws.count[cur];
        let back = &mut ws.back[base..base + states];
        let dt = wp.dt.max(0.0);
        let lim: [Real; 6] = std::array::from_fn(|m| options.max_step.min(vmax[m] * dt));
        // Fast path: the cost of joints 1-5 between base solutions (infinite where a joint steps
        // too far), once per stage; `pair_cost[bp * 8 + b]` from previous base `bp` to base `b`.
        let mut pair_cost = [Real::INFINITY; 64];
        if fast.is_some() && !free {
            for b in 0..ws.base_n[cur] {
                for bp in 0..ws.base_n[prev] {
                    let (qa, qb) = (&ws.base_q[cur][b], &ws.base_q[prev][bp]);
                    let mut d = 0.0;
                    let mut ok = true;
                    for m in 0..5 {
                        let mut dq = qa[m] - qb[m];
                        if multi[m] {
                            dq -= std::f64::consts::TAU
                                * round_fast(dq * (0.5 / std::f64::consts::PI));
                        }
                        ok &= dq.abs() <= lim[m];
                        d += options.weights[m] * dq.abs();
                    }
                    pair_cost[bp * per + b] = if ok { d } else { Real::INFINITY };
                }
            }
        }
        for j in 0..ns {
            if fast.is_some() && !free {
                // Joints 1-5 do not depend on the spin (pair_cost), joint 6 does. A column of
                // eight current states (one per base solution, dense) is relaxed at once against
                // each previous state: the eight lanes are independent, so the loop runs without
                // branches or a chain through one running minimum. Each current state still
                // sees its candidates in the order of the general search (spin column, then
                // base), and sums `cp + (pc + w6 |dq6|)` in the same order, so the optimum and
                // its ties are the same.
                let mut q6 = [0.0; 8];
                for i in 0..n_cur[j] as usize {
                    let s = j * per + i;
                    q6[ws.base_of[cur][s] as usize] = q_cur[s][5];
                }
                let (dc, dq6) = (&ws.dense_cost[prev], &ws.dense_q6[prev]);
                let (w6, lim6) = (options.weights[5], lim[5]);
                let mut best = [Real::INFINITY; 8];
                let mut at = [usize::MAX; 8];
                for dj in 0..=2 * window {
                    let o = ((j + ns + dj - window) % ns) * per;
                    for bp in 0..per {
                        let cp = dc[o + bp];
                        if cp == Real::INFINITY {
                            continue;
                        }
                        let qp = dq6[o + bp];
                        let row = &pair_cost[bp * per..(bp + 1) * per];
                        for b in 0..8 {
                            let mut dq = q6[b] - qp;
                            if multi[5] {
                                dq -= std::f64::consts::TAU
                                    * round_fast(dq * (0.5 / std::f64::consts::PI));
                            }
                            let a = dq.abs();
                            let c = cp + (row[b] + w6 * a);
                            let take = a <= lim6 && c < best[b];
                            best[b] = if take { c } else { best[b] };
                            at[b] = if take { o + bp } else { at[b] };
                        }
                    }
                }
                for i in 0..n_cur[j] as usize {
                    let s = j * per + i;
                    let b = ws.base_of[cur][s] as usize;
                    c_cur[s] = best[b];
                    back[s] = if at[b] == usize::MAX {
                        u32::MAX
                    } else {
                        ws.dense_state[prev][at[b]]
                    };
                    reached |= best[b].is_finite();
                }
                for i in n_cur[j] as usize..per {
                    c_cur[j * per + i] = Real::INFINITY;
                }
                continue;
            }
            for i in 0..n_cur[j] as usize {
                let s = j * per + i;
                let q = &q_cur[s];
                let mut best = Real::INFINITY;
                let mut arg = u32::MAX;
                if free {
                    if fresh {
                        best = 0.0;
                    } else {
                        for (ps, qp) in q_prev.iter().enumerate() {
                            let (jp, ip) = (ps / per, ps % per);
                            if ip >= n_prev[jp] as usize || !c_prev[ps].is_finite() {
                                continue;
                            }
                            let mut d = 0.0;
                            for m in 0..6 {
                                let mut dq = q[m] - qp[m];
                                if multi[m] {
                                    dq -= std::f64::consts::TAU
                                        * round_fast(dq * (0.5 / std::f64::consts::PI));
                                }
                                d += options.weights[m] * dq.abs();
                            }
                            if c_prev[ps] + d < best {
                                best = c_prev[ps] + d;
                                arg = ps as u32;
                            }
                        }
                    }
                } else {
                    for dj in 0..=2 * window {
                        let jp = (j + ns + dj - window) % ns;
                        for ip in 0..n_prev[jp] as usize {
                            let ps = jp * per + ip;
                            let cp = c_prev[ps];
                            if !cp.is_finite() {
                                continue;
                            }
                            let qp = &q_prev[ps];
                            let mut d = 0.0;
                            let mut ok = true;
                            for m in 0..6 {
                                let mut dq = q[m] - qp[m];
                                if multi[m] {
                                    dq -= std::f64::consts::TAU
                                        * round_fast(dq * (0.5 / std::f64::consts::PI));
                                }
                                let a = dq.abs();
                                ok &= a <= lim[m];
                                d += options.weights[m] * a;
                            }
                            if ok && cp + d < best {
                                best = cp + d;
                                arg = ps as u32;
                            }
                        }
                    }
                }
                c_cur[s] = best;
                back[s] = arg;
                reached |= best.is_finite();
            }
            for i in n_cur[j] as usize..per {
                c_cur[j * per + i] = Real::INFINITY;
            }
        }
        if !reached {
            infeasible.push(Infeasible {
                pass: wp.pass,
                s_m: wp.s,
                cause: Cause::SpeedLimit,
            });
            // Restart here: every state of this waypoint starts afresh.
            for j in 0..ns {
                for i in 0..n_cur[j] as usize {
                    c_cur[j * per + i] = 0.0;
                }
            }
        }
        if fast.is_some() {
            // This stage in the dense layout, for the next one to read.
            let (dc, dq6, ds) = (
                &mut ws.dense_cost[cur],
                &mut ws.dense_q6[cur],
                &mut ws.dense_state[cur],
            );
            dc.iter_mut().for_each(|c| *c = Real::INFINITY);
            for j in 0..ns {
                for i in 0..ws.count[cur][j] as usize {
                    let s = j * per + i;
                    let d = j * per + ws.base_of[cur][s] as usize;
                    dc[d] = c_cur[s];
                    dq6[d] = ws.q[cur][s][5];
                    ds[d] = s as u32;
                }
            }
        }
        stage_best.push(
            (0..states)
                .filter(|&s| c_cur[s].is_finite())
                .min_by(|&a, &b| c_cur[a].total_cmp(&c_cur[b]))
                .map(|s| s as u32),
        );
        fresh = false;
    }
    // Back-track from the cheapest final state; at a restart, from the cheapest state of the stage
    // before it.
    let n = waypoints.len();
    let mut choice = vec![u32::MAX; n];
    let mut at: Option<u32> = None;
    for k in (0..n).rev() {
        if at.is_none() {
            at = stage_best[k];
        }
        choice[k] = at.unwrap_or(u32::MAX);
        at = at.and_then(|s| {
            let b = ws.back[k * states + s as usize];
            (b != u32::MAX).then_some(b)
        });
    }
    // Rebuild the chosen states' joint values, multi-turn joints continuous.
    let mut spin: Vec<Real> = Vec::with_capacity(n);
    let mut qs: Vec<Joints> = Vec::with_capacity(n);
    let mut total = 0.0;
    for (k, wp) in waypoints.iter().enumerate() {
        let s = choice[k];
        if s == u32::MAX {
            spin.push(spin.last().copied().unwrap_or(wp.offset));
            qs.push(qs.last().copied().unwrap_or_else(Joints::zeros));
            continue;
        }
        let (j, i) = (s as usize / per, s as usize % per);
        let psi_abs = j as Real * options.step;
        let base_sols = fast.map(|_| {
            let rot =
                wp.pose.rotation * UnitQuaternion::from_axis_angle(&Vec3::z_axis(), wp.offset);
            robot.inverse(&Pose::from_parts(wp.pose.translation, rot))
        });
        let wrist = base_sols
            .as_ref()
            .map_or([false; 8], |b| near_wrist(b, wrist_min));
        let f = match (fast, &base_sols) {
            (Some(sign), Some(b)) => Some((sign, &b[..], &wrist)),
            _ => None,
        };
        let mut found = [[0.0; 6]; 8];
        let mut from = [0u8; 8];
        let (c, _, _) = solutions(
            robot,
            wp,
            j,
            options.step,
            f,
            wrist_min,
            &mut found,
            &mut from,
        );
        let q = if i < c {
            Joints::from(found[i])
        } else {
            Joints::zeros()
        };
        let mut psi = wp.offset + psi_abs;
        let mut q = q;
        if let (Some(&p), Some(qp)) = (spin.last(), qs.last()) {
            if k > 0 && waypoints[k - 1].pass == wp.pass {
                psi = p + wrap_pi(psi - p);
            }
            for m in 0..6 {
                if multi[m] {
                    q[m] = qp[m] + wrap_pi(q[m] - qp[m]);
                }
            }
            total += (0..6)
                .map(|m| options.weights[m] * (q[m] - qp[m]).abs())
                .sum::<Real>();
        }
        spin.push(psi);
        qs.push(q);
    }
    let absolute = spin
        .iter()
        .zip(waypoints)
        .map(|(p, w)| p - w.offset)
        .collect();
    Ok(SpinPlan {
        spin,
        absolute,
        q: qs,
        cost: total,
        infeasible,
        states: examined,
    })
}

/// The waypoints of a fixed-spin tool path: the nodes of every pass (its contact points), timed at
/// `feed` [m/s].
pub fn waypoints(path: &ToolPath, node_s: &[Vec<Real>], feed: Real) -> Vec<Waypoint> {
    let mut out: Vec<Waypoint> = Vec::new();
    let mut pass_index = 0;
    let mut reference: Option<Vec3> = None;
    for sp in path.spans() {
        if let SpanKind::Pass(i) = sp.kind {
            let nodes = node_s.get(pass_index).map_or(&[][..], |v| v.as_slice());
            let mut prev: Option<Real> = None;
            for &s in nodes {
                let pose = path.sample(sp.start + s).pose;
                let (x, y, z) = (
                    pose.rotation * Vec3::x(),
                    pose.rotation * Vec3::y(),
                    pose.rotation * Vec3::z(),
                );
                let r = *reference.get_or_insert(x);
                // The reference projected on this tool x-y plane (another axis if it is the tool
                // axis), and its angle from tool x; unwrapped along the job.
                let rp = r - z * r.dot(&z);
                let rp = if rp.norm() > 1e-6 { rp } else { y };
                let mut offset = rp.dot(&y).atan2(rp.dot(&x));
                if let Some(last) = out.last() {
                    offset = last.offset + wrap_pi(offset - last.offset);
                }
                out.push(Waypoint {
                    pass: i,
                    s,
                    pose,
                    dt: prev.map_or(0.0, |p| (s - p) / feed),
                    after_link: prev.is_none() && pass_index > 0,
                    offset,
                });
                prev = Some(s);
            }
            pass_index += 1;
        }
    }
    out
}

/// A smoothed spin law: a quintic B-spline through the averaged DP spins of one pass, zero rate and
/// acceleration at both ends (so the approach and departure keep the end orientations exactly).
#[derive(Debug, Clone, PartialEq)]
pub struct SplineSpin {
    spline: BSpline,
}

impl SpinLaw for SplineSpin {
    fn at(&self, s: Real) -> (Real, Real, Real) {
        let mut out = [0.0; 3];
        self.spline.eval_upto(s, 2, &mut out);
        (out[0], out[1], out[2])
    }
}

/// A constant spin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstantSpin(pub Real);

impl SpinLaw for ConstantSpin {
    fn at(&self, _s: Real) -> (Real, Real, Real) {
        (self.0, 0.0, 0.0)
    }
}

/// Smooths the DP spins of each pass into a [`SplineSpin`] (moving average of half-width
/// `options.smoothing`, three times, then the interpolating quintic).
///
/// # Errors
/// [`Error::InvalidInput`] when the spline cannot be fitted.
pub fn smooth(
    plan: &SpinPlan,
    waypoints: &[Waypoint],
    passes: usize,
    options: &SpinOptions,
) -> Result<Vec<Box<dyn SpinLaw>>> {
    let mut out: Vec<Box<dyn SpinLaw>> = Vec::with_capacity(passes);
    for p in 0..passes {
        let idx: Vec<usize> = (0..waypoints.len())
            .filter(|&k| waypoints[k].pass == p)
            .collect();
        let s: Vec<Real> = idx.iter().map(|&k| waypoints[k].s).collect();
        // The absolute part is averaged; the offset (the travel's own turning, smooth along the
        // pass curve) is added back unchanged.
        let mut y: Vec<Real> = idx
            .iter()
            .map(|&k| plan.spin[k] - waypoints[k].offset)
            .collect();
        if y.len() < 2 {
            out.push(Box::new(ConstantSpin(y.first().copied().unwrap_or(0.0))));
            continue;
        }
        let h = options.smoothing;
        for _ in 0..3 {
            let z = y.clone();
            for k in 0..y.len() {
                let (a, b) = (k.saturating_sub(h), (k + h).min(y.len() - 1));
                y[k] = z[a..=b].iter().sum::<Real>() / (b - a + 1) as Real;
            }
        }
        for (v, &k) in y.iter_mut().zip(&idx) {
            *v += waypoints[k].offset;
        }
        let spline = BSpline::interpolate(&s, &y, 1, 5, &[0.0, 0.0], &[0.0, 0.0])?;
        out.push(Box::new(SplineSpin { spline }));
    }
    Ok(out)
}

/// Re-checks smoothed spins at the waypoints: the solution nearest the DP's choice must exist, stay
/// away from the wrist singularity and within `max_step` of the DP's joints. Returns the spots that
/// fail.
pub fn check_smoothed(
    robot: &Robot,
    plan: &SpinPlan,
    waypoints: &[Waypoint],
    laws: &[Box<dyn SpinLaw>],
    options: &SpinOptions,
) -> Vec<Infeasible> {
    let mut bad = Vec::new();
    for (k, wp) in waypoints.iter().enumerate() {
        let Some(law) = laws.get(wp.pass) else {
            continue;
        };
        let psi = law.at(wp.s).0;
        let pose = Pose::from_parts(
            wp.pose.translation,
            wp.pose.rotation * UnitQuaternion::from_axis_angle(&Vec3::z_axis(), psi),
        );
        let seed = plan.q[k];
        let sols = robot.inverse_seeded(&pose, &seed);
        let best = crate::kinematics::nearest(&sols, &seed);
        let cause = match best {
            None => Some(match sols.why_none() {
                Some(NoSolution::OutsideRanges { .. }) => Cause::JointRange,
                _ => Cause::OutOfReach,
            }),
            Some(b) if b.step > options.max_step => Some(Cause::SpeedLimit),
            Some(b) if sols[b.index][4].sin().abs() < options.wrist_margin.sin() => {
                Some(Cause::Singular)
            }
            Some(_) => None,
        };
        if let Some(cause) = cause {
            bad.push(Infeasible {
                pass: wp.pass,
                s_m: wp.s,
                cause,
            });
        }
    }
    bad
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::JointLimit;

    /// Waypoints on an arc in front of the IRB120, tool down, the travel turning.
    /// The joint-6 shortcut and the general search on [`arc`]: both feasible throughout and equally
    /// cheap.
    fn both_searches(robot: &Robot) -> (SpinPlan, SpinPlan, SpinOptions) {
        let wps = arc();
        assert!(spin_is_joint6(robot, &wps[0]).is_some());
        let o = SpinOptions::default();
        let a = plan_spin_impl(robot, &wps, &o, &mut SpinWorkspace::default(), true).unwrap();
        let b = plan_spin_impl(robot, &wps, &o, &mut SpinWorkspace::default(), false).unwrap();
        assert!(a.infeasible.is_empty() && b.infeasible.is_empty());
        assert!(
            (a.cost - b.cost).abs() < 1e-9 * (1.0 + b.cost),
            "{} vs {}",
            a.cost,
            b.cost
        );
        (a, b, o)
    }

    /// The IRB120 with every range opened to +-180 deg.
    fn wide_irb120() -> Robot {
        let r = Robot::irb120();
        let limits = r.limits().map(|l| JointLimit {
            min: -std::f64::consts::PI,
            max: std::f64::consts::PI,
            ..l
        });
        r.with_limits(limits).unwrap()
    }

    fn arc() -> Vec<Waypoint> {
        let down = UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, 0.0);
        (0..120)
            .map(|k| {
                let a = k as Real * 0.02;
                let turn = UnitQuaternion::from_axis_angle(&Vec3::z_axis(), -a);
                Waypoint {
                    pass: k / 60,
                    s: (k % 60) as Real * 1e-3,
                    pose: Pose::from_parts(
                        nalgebra::Translation3::new(0.35 + 0.05 * a.cos(), 0.05 * a.sin(), 0.25),
                        down * turn,
                    ),
                    dt: if k % 60 == 0 { 0.0 } else { 0.05 },
                    after_link: k == 60,
                    offset: a,
                }
            })
            .collect()
    }

    #[test]
    fn the_joint6_shortcut_agrees_with_the_general_search_on_eight_branches() {
        // Every range opened to +-180 deg: all eight IK branches exist at every spin sample, the
        // case the dense eight-lane relaxation of the shortcut is written for.
        let robot = wide_irb120();
        let (a, b, o) = both_searches(&robot);
        assert!(a.states > 4 * 72 * a.q.len(), "{} states", a.states);
        assert_eq!(a.states, b.states);
        // Branches can tie exactly here (the ranges are symmetric about joint 1's +-180 deg), so
        // the two searches may pick different arms; each plan must still cost what it reports and
        // keep every joint step within `max_step`.
        for p in [&a, &b] {
            let mut total = 0.0;
            for k in 1..p.q.len() {
                let d = p.q[k] - p.q[k - 1];
                assert!(d.amax() <= o.max_step + 1e-12, "step {} at {k}", d.amax());
                total += (0..6).map(|m| o.weights[m] * d[m].abs()).sum::<Real>();
            }
            assert!((total - p.cost).abs() < 1e-9 * (1.0 + p.cost));
        }
    }

    #[test]
    fn the_joint6_shortcut_finds_the_same_optimum_as_the_general_search() {
        let robot = Robot::irb120();
        let (a, b, _) = both_searches(&robot);
        // The same arm states; a constant spin only offsets joint 6, so every constant spin ties and
        // the two searches may break the tie differently.
        for (qa, qb) in a.q.iter().zip(&b.q) {
            assert!((qa - qb).fixed_rows::<5>(0).amax() < 1e-9);
        }
        // With the offset counting spins from a fixed direction, the optimum holds the tool still
        // about its axis: the chosen absolute spin is constant along each pass.
        for k in 1..60 {
            assert!((a.absolute[k] - a.absolute[0]).abs() < 1e-12);
        }
    }

    #[test]
    fn an_unreachable_stretch_is_reported_with_its_cause() {
        let robot = Robot::irb120();
        let mut wps = arc();
        for w in &mut wps[20..25] {
            w.pose.translation.vector.x = 2.0;
        }
        let plan = plan_spin(
            &robot,
            &wps,
            &SpinOptions::default(),
            &mut SpinWorkspace::default(),
        )
        .unwrap();
        assert_eq!(plan.infeasible.len(), 5);
        assert!(
            plan.infeasible
                .iter()
                .all(|f| f.cause == Cause::OutOfReach && f.pass == 0)
        );
        assert!((plan.infeasible[0].s_m - 0.020).abs() < 1e-12);
        let e = plan_spin(
            &robot,
            &wps,
            &SpinOptions {
                step: 7f64.to_radians(),
                ..SpinOptions::default()
            },
            &mut SpinWorkspace::default(),
        )
        .unwrap_err();
        assert!(e.to_string().starts_with("spin_step_deg"), "{e}");
    }
}
