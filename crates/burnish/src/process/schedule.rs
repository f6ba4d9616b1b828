//! Feed scheduling: the feed along a path over a plane that makes the removal match a target.
//!
//! With a removal rate independent of the feed (a Gaussian tool influence function, or Preston's law
//! with a fixed relative speed), the removed depth is linear in the dwell per unit length
//! `tau = 1 / f` [s/m]. The path's nodes carry `tau_j`; a segment of length `L_k` lasts
//! `dt_k = L_k (tau_k + tau_k+1) / 2` and is travelled at constant speed, exactly as the simulation
//! ([`super::simulate_plane`]) runs the scheduled trajectory, so `depth = B M tau` with `M` the node to
//! segment map and `B` the simulation's own deposit operator. The schedule minimises
//!
//! `J(tau) = 1/2 |P (B M tau - target)|²_region + mu/2 sum_k (tau_k+1 - tau_k)²`
//!
//! subject to `1 / f_max <= tau <= 1 / f_min`, where `P` removes the mean over the region when the
//! target is an error map (any constant extra removal is free) and is the identity for a uniform
//! depth. `mu = smoothness x |B M e_j|²` ties the smoothness weight to the curvature of the data term at
//! a typical node, so that `smoothness` is dimensionless.
//!
//! Solver: [`super::lsq::solve_box_lsq`], the spectral projected gradient method (Barzilai-Borwein steps projected on the box;
//! Birgin, Martinez and Raydan, SIAM J. Optim. 10, 2000) with an exact line search, which for a
//! quadratic `J` costs one application of `B M` per iteration; the gradient costs one application of
//! the adjoint (the simulation's gather). Neither `B` nor the normal equations are stored: at
//! 0.1 mm resolution `B` would hold thousands of entries per node. The iteration is monotone and
//! every iterate is feasible, so every feed is within its bounds by construction.

use serde::Serialize;

use super::lsq::{LinearMap, LsqOptions, solve_box_lsq};
use super::metrics::plane_region;
use super::model::RemovalModel;
use super::simulate::{DepthMap, PlaneSweep, SimOptions, Sweep};
use super::surface::{PlaneGrid, TcpTrajectory};
use crate::error::{Error, Result};
use crate::math::Real;

/// The default smoothness weight [-].
pub const DEFAULT_SMOOTHNESS: Real = 0.05;
/// The default number of projected-gradient iterations per pass.
pub const DEFAULT_MAX_ITERATIONS: usize = 30;

/// Options of [`schedule_feed`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScheduleOptions {
    /// Feed bounds `[min, max]` [m/s].
    pub feed_bounds: [Real; 2],
    /// Smoothness weight [-] (default [`DEFAULT_SMOOTHNESS`]); see the module documentation.
    pub smoothness: Real,
    /// Projected-gradient iterations per pass (default [`DEFAULT_MAX_ITERATIONS`]).
    pub max_iterations: usize,
    /// Scheduling passes (default 1): each continues the solve from the last pass's feeds and
    /// simulates the result again.
    pub passes: usize,
    /// Stop a pass when an iteration lowers `J` by less than this fraction of the initial `J` [-].
    pub tolerance: Real,
    /// Simulation options.
    pub sim: SimOptions,
}

impl ScheduleOptions {
    /// Default options with the given feed bounds [m/s].
    pub fn new(feed_bounds: [Real; 2]) -> ScheduleOptions {
        ScheduleOptions {
            feed_bounds,
            smoothness: DEFAULT_SMOOTHNESS,
            max_iterations: DEFAULT_MAX_ITERATIONS,
            passes: 1,
            tolerance: 1e-5,
            sim: SimOptions::default(),
        }
    }
}

/// What the removal should be.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Target<'a> {
    /// A uniform depth [m].
    Uniform(Real),
    /// A depth map on the grid [m] (index `j nx + i`), matched up to a constant when `up_to_constant`
    /// (a measured error map: removing it plus any uniform layer flattens the part).
    Map {
        /// Target depth per grid point [m].
        depth: &'a [Real],
        /// Match up to a constant.
        up_to_constant: bool,
    },
}

/// The feed upper bound along the path, for the limit-aware timing: the timing may go slower where
/// the joint limits demand (and reports the slowdown), never faster.
#[derive(Debug, Clone, PartialEq)]
pub struct FeedProfile {
    s: Vec<Real>,
    tau: Vec<Real>,
}

impl crate::timing::topp::SpeedCap for FeedProfile {
    fn max_speed(&self, s: Real) -> Real {
        self.at(s)
    }

    fn peak_speed(&self) -> Real {
        // The dwell is linear between nodes, so the fastest feed is at a node.
        1.0 / self.tau.iter().copied().fold(Real::INFINITY, Real::min)
    }

    fn kinks(&self) -> Vec<Real> {
        self.s.clone()
    }
}

impl FeedProfile {
    /// Arc length of each node [m].
    pub fn s(&self) -> &[Real] {
        &self.s
    }

    /// Path length [m].
    pub fn length(&self) -> Real {
        self.s.last().copied().unwrap_or(0.0)
    }

    /// The scheduled feed at arc length `s` [m] (clamped to the path), with the dwell `1 / f` linear
    /// between nodes [m/s].
    pub fn at(&self, s: Real) -> Real {
        let n = self.s.len();
        let k = self.s.partition_point(|&x| x <= s).clamp(1, n.max(2) - 1);
        let (s0, s1) = (self.s[k - 1], self.s[k]);
        let f = if s1 > s0 {
            ((s - s0) / (s1 - s0)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        1.0 / (self.tau[k - 1] + f * (self.tau[k] - self.tau[k - 1]))
    }
}

/// A scheduled feed and what it achieves; `D` the achieved depth: a [`DepthMap`] on a plane
/// ([`schedule_feed`]), a [`super::DepthField`] on any surface ([`super::schedule_on_path`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Schedule<D = DepthMap> {
    /// Feed at each node [m/s] (nodes on links only: the fastest feed, their dwell removes nothing).
    pub feed: Vec<Real>,
    /// Time at each node [s], from 0.
    pub t: Vec<Real>,
    /// The feed profile along the path (upper bound for the timing).
    pub profile: FeedProfile,
    /// Removal achieved by the scheduled trajectory.
    pub depth: D,
    /// `target + offset - depth` at each surface point [m] (the offset: the free constant of an
    /// error map, chosen as the mean over the region; 0 otherwise).
    pub residual: Vec<Real>,
    /// The constant added to the target [m].
    pub offset: Real,
    /// The fit region (the covered area of a constant feed minus the tool radius).
    pub region: Vec<bool>,
    /// Mean of the target over the region [m].
    pub target_mean: Real,
    /// RMS over the region of the target about its mean [m] (0 for a uniform target).
    pub target_rms: Real,
    /// RMS over the region of the residual about its mean at the constant feed that best matches the
    /// target's mean, before scheduling [m].
    pub rms_before: Real,
    /// RMS over the region of the residual about its mean after each pass [m].
    pub rms_after: Vec<Real>,
    /// RMS over the region of the residual itself (not about its mean) after the last pass [m].
    pub residual_rms: Real,
    /// Projected-gradient iterations run, over all passes.
    pub iterations: usize,
}

/// The residual of a schedule, units in the keys (`burnish removal`'s `"residual"`, and
/// `summary.json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResidualSummary {
    /// Mean of the target over the region [um].
    pub target_mean_um: Real,
    /// RMS of the target about its mean over the region [um].
    pub target_rms_um: Real,
    /// RMS of the residual about its mean at a constant feed [um].
    pub rms_before_um: Real,
    /// RMS of the residual about its mean after each pass [um].
    pub rms_after_um: Vec<Real>,
    /// `rms_after / target_rms` of the last pass [-] (0 for a uniform target).
    pub ratio_to_target: Real,
    /// RMS of the residual itself after the last pass [um].
    pub residual_rms_um: Real,
    /// The constant added to the target [um].
    pub offset_um: Real,
    /// Projected-gradient iterations.
    pub iterations: usize,
    /// Slowest and fastest scheduled feed on the segments in contact [mm/s].
    pub feed_range_mm_s: [Real; 2],
    /// Duration at the scheduled feed [s].
    pub duration_s: Real,
}

impl<D> Schedule<D> {
    /// The same schedule with its depth mapped by `f`.
    pub(crate) fn map_depth<E>(self, f: impl FnOnce(D) -> E) -> Schedule<E> {
        Schedule {
            feed: self.feed,
            t: self.t,
            profile: self.profile,
            depth: f(self.depth),
            residual: self.residual,
            offset: self.offset,
            region: self.region,
            target_mean: self.target_mean,
            target_rms: self.target_rms,
            rms_before: self.rms_before,
            rms_after: self.rms_after,
            residual_rms: self.residual_rms,
            iterations: self.iterations,
        }
    }

    /// The summary with units in the keys; the feed range over the segments where `in_contact`
    /// holds (all without it).
    pub fn summary(&self, in_contact: Option<&[bool]>) -> ResidualSummary {
        let (mut lo, mut hi): (Real, Real) = (Real::INFINITY, 0.0);
        for k in 0..self.feed.len().saturating_sub(1) {
            if in_contact.is_none_or(|c| c.get(k).copied().unwrap_or(false)) {
                for f in [self.feed[k], self.feed[k + 1]] {
                    lo = lo.min(f);
                    hi = hi.max(f);
                }
            }
        }
        let last = self.rms_after.last().copied().unwrap_or(0.0);
        ResidualSummary {
            target_mean_um: self.target_mean * 1e6,
            target_rms_um: self.target_rms * 1e6,
            rms_before_um: self.rms_before * 1e6,
            rms_after_um: self.rms_after.iter().map(|r| r * 1e6).collect(),
            // A uniform target's RMS about its mean is rounding noise: no ratio.
            ratio_to_target: if self.target_rms > 1e-9 * self.target_mean.abs() {
                last / self.target_rms
            } else {
                0.0
            },
            residual_rms_um: self.residual_rms * 1e6,
            offset_um: self.offset * 1e6,
            iterations: self.iterations,
            feed_range_mm_s: [lo * 1e3, hi * 1e3],
            duration_s: self.t.last().copied().unwrap_or(0.0),
        }
    }
}

/// A removal against a target over a region: `methods.<name>.removal.residual` in `summary.json`
/// (a method's executed removal against the experiment's schedule target).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExecutedResidual {
    /// RMS of `target - depth` about its mean [um] (what an error map is judged by).
    pub rms_about_mean_um: Real,
    /// RMS of `target + offset - depth` [um], the offset of an error map being the mean residual
    /// (0 for a uniform target).
    pub rms_um: Real,
    /// `rms_about_mean / target_rms` [-] (0 for a uniform target).
    pub ratio_to_target: Real,
    /// Mean removal over the region [um].
    pub mean_depth_um: Real,
}

impl ExecutedResidual {
    /// The residual of `depth` against `target` (both per surface point [m]) over `region`; an error
    /// map (`up_to_constant`) is judged about its mean, against its own RMS `target_rms` [m].
    pub fn of(
        depth: &[Real],
        target: &[Real],
        region: &[bool],
        up_to_constant: bool,
        target_rms: Real,
    ) -> ExecutedResidual {
        let inside = || {
            depth
                .iter()
                .zip(target)
                .zip(region)
                .filter(|(_, m)| **m)
                .map(|((d, t), _)| (*d, *t))
        };
        let n = inside().count().max(1) as Real;
        let mean_r = mean_residual(depth, target, region);
        let mean_d = inside().map(|(d, _)| d).sum::<Real>() / n;
        let offset = if up_to_constant { mean_r } else { 0.0 };
        let rms = |c: Real| (inside().map(|(d, t)| (t - d - c).powi(2)).sum::<Real>() / n).sqrt();
        let rms_c = rms(mean_r);
        ExecutedResidual {
            rms_about_mean_um: rms_c * 1e6,
            rms_um: rms(offset) * 1e6,
            ratio_to_target: if up_to_constant && target_rms > 0.0 {
                rms_c / target_rms
            } else {
                0.0
            },
            mean_depth_um: mean_d * 1e6,
        }
    }

    /// The residual per surface point [m]: `target - depth`, less its mean over `region` for an
    /// error map (`up_to_constant`, as [`ExecutedResidual::of`] judges it), NaN outside `region`
    /// (what the report's residual map draws).
    pub fn field(
        depth: &[Real],
        target: &[Real],
        region: &[bool],
        up_to_constant: bool,
    ) -> Vec<Real> {
        let offset = if up_to_constant {
            mean_residual(depth, target, region)
        } else {
            0.0
        };
        target
            .iter()
            .zip(depth)
            .zip(region)
            .map(|((t, d), &m)| if m { t - d - offset } else { Real::NAN })
            .collect()
    }
}

/// The mean of `target - depth` over `region` [m] (0 for an empty region).
fn mean_residual(depth: &[Real], target: &[Real], region: &[bool]) -> Real {
    let (mut n, mut sum) = (0usize, 0.0);
    for ((d, t), m) in depth.iter().zip(target).zip(region) {
        if *m {
            n += 1;
            sum += t - d;
        }
    }
    sum / n.max(1) as Real
}

/// RMS about the mean of `v` over `mask`.
fn rms_about_mean(v: &[Real], mask: &[bool]) -> Real {
    let (mut n, mut s) = (0usize, 0.0);
    for (x, m) in v.iter().zip(mask) {
        if *m {
            n += 1;
            s += x;
        }
    }
    if n == 0 {
        return 0.0;
    }
    let mean = s / n as Real;
    let ss: Real = v
        .iter()
        .zip(mask)
        .filter(|(_, m)| **m)
        .map(|(x, _)| (x - mean) * (x - mean))
        .sum();
    (ss / n as Real).sqrt()
}

/// Zeroes `v` outside the mask and, if `centre`, removes its mean over the mask.
fn project(v: &mut [Real], mask: &[bool], centre: bool) -> Real {
    let mut mean = 0.0;
    if centre {
        let (mut n, mut s) = (0usize, 0.0);
        for (x, m) in v.iter().zip(mask) {
            if *m {
                n += 1;
                s += x;
            }
        }
        mean = if n > 0 { s / n as Real } else { 0.0 };
    }
    for (x, m) in v.iter_mut().zip(mask) {
        *x = if *m { *x - mean } else { 0.0 };
    }
    mean
}

/// The operator `tau -> P B M tau` and its adjoint on one path (`P`: the region mask, and the mean
/// over the region removed when the target is matched up to a constant).
struct Operator<S: Sweep> {
    sweep: S,
    len: Vec<Real>,
    /// Segments that may touch (false: a link, whose dwell removes nothing).
    active: Vec<bool>,
    dt: Vec<Real>,
    seg: Vec<Real>,
    region: Vec<bool>,
    centre: bool,
    field: Vec<Real>,
}

impl<S: Sweep> Operator<S> {
    /// `out = B M tau` (no projection).
    fn deposit(&mut self, tau: &[Real], out: &mut [Real]) {
        for (k, d) in self.dt.iter_mut().enumerate() {
            *d = if self.active[k] {
                0.5 * self.len[k] * (tau[k] + tau[k + 1])
            } else {
                0.0
            };
        }
        out.iter_mut().for_each(|x| *x = 0.0);
        self.sweep.deposit(&self.dt, out);
    }
}

impl<S: Sweep> LinearMap for Operator<S> {
    fn rows(&self) -> usize {
        self.region.len()
    }

    fn cols(&self) -> usize {
        self.sweep.segments() + 1
    }

    fn apply(&mut self, tau: &[Real], out: &mut [Real]) {
        self.deposit(tau, out);
        project(out, &self.region, self.centre);
    }

    fn adjoint(&mut self, y: &[Real], out: &mut [Real]) {
        // P is symmetric: project first, then gather.
        self.field.copy_from_slice(y);
        project(&mut self.field, &self.region, self.centre);
        self.sweep.gather(&self.field, &mut self.seg);
        out.iter_mut().for_each(|x| *x = 0.0);
        for (k, g) in self.seg.iter().enumerate() {
            if !self.active[k] {
                continue;
            }
            let w = 0.5 * self.len[k] * g;
            out[k] += w;
            out[k + 1] += w;
        }
    }
}

fn dot(a: &[Real], b: &[Real]) -> Real {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The dwell bounds `[1 / f_max, 1 / f_min]` [s/m] after checking the model and the options.
pub(crate) fn check_schedule<M: RemovalModel + ?Sized>(
    model: &M,
    options: &ScheduleOptions,
) -> Result<(Real, Real)> {
    if !model.feed_independent() {
        return Err(Error::config(
            "footprint",
            "feed scheduling needs a removal rate independent of the feed: a gaussian footprint, or \
             hertz/flat with relative_speed_mm_s (with the speed from the feed every feed removes the \
             same depth; a spindle's speed field depends on the feed)",
        ));
    }
    let [fmin, fmax] = options.feed_bounds;
    if !(fmin.is_finite() && fmax.is_finite() && fmin > 0.0 && fmin <= fmax) {
        return Err(Error::config(
            "feed_mm_s",
            format!(
                "must be [min, max] with 0 < min <= max, got [{}, {}]",
                fmin * 1e3,
                fmax * 1e3
            ),
        ));
    }
    if !(options.smoothness.is_finite() && options.smoothness >= 0.0) {
        return Err(Error::config(
            "smoothness",
            format!("must be non-negative, got {}", options.smoothness),
        ));
    }
    Ok((1.0 / fmax, 1.0 / fmin))
}

/// The target depth at each of `points` surface points [m] and whether it is matched up to a
/// constant; `size` describes the surface for the error of a map of the wrong length.
pub(crate) fn target_values(
    target: Target<'_>,
    points: usize,
    size: impl FnOnce() -> String,
) -> Result<(Vec<Real>, bool)> {
    match target {
        Target::Uniform(d) => {
            if !(d.is_finite() && d > 0.0) {
                return Err(Error::config(
                    "depth_um",
                    format!("must be positive and finite, got {}", d * 1e6),
                ));
            }
            Ok((vec![d; points], false))
        }
        Target::Map {
            depth,
            up_to_constant,
        } => {
            if depth.len() != points {
                return Err(Error::config(
                    "target_um",
                    format!("has {} values, the surface has {}", depth.len(), size()),
                ));
            }
            crate::error::check_finite("target_um", depth)?;
            Ok((depth.to_vec(), up_to_constant))
        }
    }
}

/// Arc length at each node of a polyline [m] and its segment lengths.
pub(crate) fn arc_lengths(path: &[[Real; 3]]) -> (Vec<Real>, Vec<Real>) {
    let len: Vec<Real> = path
        .windows(2)
        .map(|w| {
            (w[1][0] - w[0][0])
                .hypot(w[1][1] - w[0][1])
                .hypot(w[1][2] - w[0][2])
        })
        .collect();
    let mut s = Vec::with_capacity(path.len());
    s.push(0.0);
    for l in &len {
        s.push(s.last().copied().unwrap_or(0.0) + l);
    }
    (s, len)
}

/// The scheduling problem on one surface, independent of its kind.
pub(crate) struct Problem<'r> {
    /// Segment lengths [m].
    pub len: Vec<Real>,
    /// Segments that may touch the part (false: links, which carry no removal and no dwell).
    pub active: Vec<bool>,
    /// Target per surface point [m].
    pub target: Vec<Real>,
    /// Matched up to a constant.
    pub centre: bool,
    /// Dwell bounds [s/m].
    pub tau_bounds: (Real, Real),
    /// The fit region of a depth field (the covered area minus the tool radius).
    pub region_of: &'r dyn Fn(&[Real]) -> Vec<bool>,
}

/// Solves the bounded, smoothed least squares for the node dwells with `coarse` (the iterations'
/// sweep) and reports the depth and residual with `exact` (the simulation's sweep), along the path
/// of node arc lengths `s` [m].
pub(crate) fn solve<C: Sweep, E: Sweep>(
    coarse: C,
    exact: E,
    s: Vec<Real>,
    problem: Problem<'_>,
    options: &ScheduleOptions,
) -> Result<Schedule<Vec<Real>>> {
    let Problem {
        len,
        active,
        target: tgt,
        centre,
        tau_bounds: (tau_lo, tau_hi),
        region_of,
    } = problem;
    let n = len.len() + 1;
    let m = tgt.len();
    let mut op = Operator {
        sweep: coarse,
        dt: vec![0.0; n - 1],
        seg: vec![0.0; n - 1],
        len,
        active,
        region: vec![true; m],
        centre: false,
        field: vec![0.0; m],
    };
    // Unit dwell everywhere: the fit region and the constant-feed reference.
    let mut unit = vec![0.0; m];
    op.deposit(&vec![1.0; n], &mut unit);
    let region = region_of(&unit);
    let cells = region.iter().filter(|&&r| r).count();
    if cells == 0 {
        return Err(Error::config(
            "path",
            "the path covers no part of the surface farther than a tool radius from its edge",
        ));
    }
    op.region.copy_from_slice(&region);
    op.centre = centre;
    let mean_over = |v: &[Real]| -> Real {
        v.iter()
            .zip(&region)
            .filter(|(_, r)| **r)
            .map(|(x, _)| x)
            .sum::<Real>()
            / cells as Real
    };
    let target_rms = rms_about_mean(&tgt, &region);
    // The constant dwell that best matches the target's mean (what an unscheduled pass would use).
    let tau_c = (mean_over(&tgt) / mean_over(&unit)).clamp(tau_lo, tau_hi);
    let before: Vec<Real> = tgt.iter().zip(&unit).map(|(t, u)| t - tau_c * u).collect();
    let rms_before = rms_about_mean(&before, &region);

    // Curvature of the data term at a typical node, for the smoothness scale: the middle node of
    // the segments that touch.
    let touching: Vec<bool> = (0..n)
        .map(|j| (j > 0 && op.active[j - 1]) || (j + 1 < n && op.active[j]))
        .collect();
    let nodes: Vec<usize> = (0..n).filter(|&j| touching[j]).collect();
    let mut e = vec![0.0; n];
    e[nodes.get(nodes.len() / 2).copied().unwrap_or(n / 2)] = 1.0;
    let mut col = vec![0.0; m];
    op.apply(&e, &mut col);
    let lsq = LsqOptions {
        smoothness: options.smoothness * dot(&col, &col),
        max_iterations: options.max_iterations,
        tolerance: options.tolerance,
    };
    let mut b = tgt.clone();
    project(&mut b, &region, centre);
    let (lo, hi) = (vec![tau_lo; n], vec![tau_hi; n]);
    // Start: the fastest feed for an error map (the solver adds dwell where the target is high and
    // the free constant stays as small as the bounds allow), the constant feed for a uniform depth.
    let mut tau = vec![if centre { tau_lo } else { tau_c }; n];
    let mut rms_after = Vec::with_capacity(options.passes);
    let mut iterations = 0;
    let mut r = vec![0.0; m];
    let mut exact = Operator {
        sweep: exact,
        dt: vec![0.0; n - 1],
        seg: vec![0.0; n - 1],
        len: op.len.clone(),
        active: op.active.clone(),
        region: region.clone(),
        centre,
        field: Vec::new(),
    };
    for _ in 0..options.passes.max(1) {
        iterations += solve_box_lsq(&mut op, &b, &lo, &hi, &mut tau, &lsq)?.iterations;
        exact.apply(&tau, &mut r);
        for (x, t) in r.iter_mut().zip(&b) {
            *x -= t;
        }
        rms_after.push(rms_about_mean(&r, &region));
    }
    // A node on links only carries no removal: its dwell is free, so it takes the fastest feed.
    for (t, touches) in tau.iter_mut().zip(&touching) {
        if !touches {
            *t = tau_lo;
        }
    }
    let mut t = Vec::with_capacity(n);
    t.push(0.0);
    for k in 0..n - 1 {
        t.push(t[k] + 0.5 * op.len[k] * (tau[k] + tau[k + 1]));
    }
    // The depth of the timed path itself (durations from the node times, as a simulation of the
    // scheduled trajectory takes them), links excluded.
    let dt: Vec<Real> = t
        .windows(2)
        .zip(&exact.active)
        .map(|(w, a)| if *a { w[1] - w[0] } else { 0.0 })
        .collect();
    let mut depth = vec![0.0; m];
    exact.sweep.deposit(&dt, &mut depth);
    let diff: Vec<Real> = tgt.iter().zip(&depth).map(|(t, d)| d - t).collect();
    let offset = if centre { mean_over(&diff) } else { 0.0 };
    let residual: Vec<Real> = tgt
        .iter()
        .zip(&depth)
        .map(|(t, d)| t + offset - d)
        .collect();
    let residual_rms = (residual
        .iter()
        .zip(&region)
        .filter(|(_, m)| **m)
        .map(|(x, _)| x * x)
        .sum::<Real>()
        / cells as Real)
        .sqrt();
    Ok(Schedule {
        feed: tau.iter().map(|t| 1.0 / t).collect(),
        t,
        profile: FeedProfile { s, tau },
        depth,
        residual,
        offset,
        target_mean: mean_over(&tgt),
        region,
        target_rms,
        rms_before,
        rms_after,
        residual_rms,
        iterations,
    })
}

/// Schedules the feed along `path` (points on the plane `z = 0` [m], in order, the tool normal to the
/// plane) over `grid` so that `model` removes `target`, within the feed bounds.
///
/// # Errors
/// [`Error::Config`] for a model whose removal does not depend on the dwell (Preston's law with the
/// relative speed from the feed or a spindle), bad feed bounds or smoothness, a target map of the wrong
/// size or with non-finite values, a non-positive uniform depth, or a path that never touches the grid;
/// [`Error::InvalidInput`] for a path of fewer than two points.
pub fn schedule_feed<M: RemovalModel + ?Sized>(
    grid: &PlaneGrid,
    model: &M,
    path: &[[Real; 3]],
    target: Target<'_>,
    options: &ScheduleOptions,
) -> Result<Schedule> {
    let tau_bounds = check_schedule(model, options)?;
    let n = path.len();
    if n < 2 {
        return Err(Error::invalid("path", "needs at least two points"));
    }
    let (tgt, centre) = target_values(target, grid.len(), || {
        format!("{} ({} x {})", grid.len(), grid.ny(), grid.nx())
    })?;
    let (s, len) = arc_lengths(path);
    // The sweep's own times do not matter to feed-independent models: arc length stands in.
    let traj = TcpTrajectory::new(s.clone(), path.to_vec(), None)?;
    let tool_radius = model.tool_radius();
    let region_of = |unit: &[Real]| {
        plane_region(
            &DepthMap {
                grid: *grid,
                depth: unit.to_vec(),
            },
            tool_radius,
        )
    };
    let solved = solve(
        PlaneSweep::new(grid, model, &traj, &options.sim)?
            .with_step(iteration_step(model, grid.spacing())),
        PlaneSweep::new(grid, model, &traj, &options.sim)?,
        s,
        Problem {
            active: vec![true; n - 1],
            len,
            target: tgt,
            centre,
            tau_bounds,
            region_of: &region_of,
        },
        options,
    )?;
    Ok(solved.map_depth(|depth| DepthMap { grid: *grid, depth }))
}

/// The iterations may take coarser sub-steps than the simulation (`resolution`: the simulation's
/// spacing [m]): a Gaussian summed every sigma / 4 is exact to about exp(-c²/2) (c sigma / 4) /
/// (sqrt(2 pi) sigma) of its integral (the cut-off's jump; 3e-5 at c = 4), ten times less work at the
/// default grid of sigma / 10. Every reported depth and residual comes from the simulation's own
/// sub-steps.
pub(crate) fn iteration_step<M: RemovalModel + ?Sized>(model: &M, resolution: Real) -> Real {
    match model.gaussian() {
        Some(g) => (0.25 * g.sigma).max(0.5 * resolution),
        None => 0.5 * resolution,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::process::model::{Footprint, RelativeSpeed, Tool};

    #[test]
    fn the_residual_field_is_what_the_residual_summary_measures() {
        let n = 50;
        let depth: Vec<Real> = (0..n)
            .map(|i| 1e-6 * (1.0 + 0.3 * (i as Real).sin()))
            .collect();
        let target: Vec<Real> = (0..n)
            .map(|i| 2e-6 + 1e-7 * (i as Real * 0.7).cos())
            .collect();
        let region: Vec<bool> = (0..n).map(|i| i % 7 != 3).collect();
        for up_to_constant in [false, true] {
            let f = ExecutedResidual::field(&depth, &target, &region, up_to_constant);
            let s = ExecutedResidual::of(&depth, &target, &region, up_to_constant, 1e-7);
            assert!(f.iter().zip(&region).all(|(r, m)| r.is_nan() != *m));
            let inside: Vec<Real> = f.iter().copied().filter(|r| !r.is_nan()).collect();
            let rms = (inside.iter().map(|r| r * r).sum::<Real>() / inside.len() as Real).sqrt();
            assert!(
                (rms * 1e6 - s.rms_um).abs() < 1e-12 * s.rms_um,
                "{rms} vs {}",
                s.rms_um
            );
            let mean = inside.iter().sum::<Real>() / inside.len() as Real;
            if up_to_constant {
                assert!(mean.abs() < 1e-20, "{mean}");
            } else {
                let i = region.iter().position(|m| *m).unwrap();
                assert_eq!(f[i], target[i] - depth[i]);
            }
        }
    }

    /// `<A x, y> = <x, A' y>` for the scheduler's operator (the solver's gradient relies on it), for
    /// the Gaussian fast path and the general path, with and without the mean removed.
    #[test]
    fn adjoint_is_the_transpose() {
        let grid = PlaneGrid::new([0.0, 0.02], [0.0, 0.015], 2e-4).unwrap();
        let path: Vec<[Real; 3]> = (0..40)
            .map(|k| {
                let s = k as Real / 39.0;
                [0.002 + 0.016 * s, 0.003 + 0.01 * s * s, 0.0]
            })
            .collect();
        let tools = [
            Tool::gaussian(1e-3, 1e-6).unwrap(),
            Tool::new(
                Footprint::Hertz {
                    contact_radius: 1.5e-3,
                    peak_pressure: 1e5,
                },
                RelativeSpeed::Fixed(0.05),
                Some(1e-13),
            )
            .unwrap(),
        ];
        for tool in &tools {
            let s: Vec<Real> = (0..path.len()).map(|k| k as Real).collect();
            let traj = TcpTrajectory::new(s, path.clone(), None).unwrap();
            let m = grid.len();
            for centre in [false, true] {
                let mut op = Operator {
                    sweep: PlaneSweep::new(&grid, tool, &traj, &SimOptions::default()).unwrap(),
                    len: path
                        .windows(2)
                        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
                        .collect(),
                    dt: vec![0.0; path.len() - 1],
                    seg: vec![0.0; path.len() - 1],
                    active: (0..path.len() - 1).map(|k| k % 5 != 3).collect(),
                    region: (0..m).map(|k| !k.is_multiple_of(7)).collect(),
                    centre,
                    field: vec![0.0; m],
                };
                let x: Vec<Real> = (0..path.len()).map(|k| (k as Real * 0.7).sin()).collect();
                let y: Vec<Real> = (0..m).map(|k| (k as Real * 0.013).cos()).collect();
                let (mut ax, mut aty) = (vec![0.0; m], vec![0.0; path.len()]);
                op.apply(&x, &mut ax);
                op.adjoint(&y, &mut aty);
                let (l, r) = (dot(&ax, &y), dot(&x, &aty));
                assert!((l - r).abs() <= 1e-12 * l.abs().max(r.abs()), "{l} != {r}");
            }
        }
    }
}
