//! Jerk-limited path timing: sequential linear programs in `(x, u) = (sd², sdd)` at the grid points,
//! solved by the banded interior-point method of [`super::lp`].
//!
//! The path acceleration is continuous and affine in `s` on each grid segment, `u(s) = u_i + w_i
//! (s - s_i)` with `w_i = (u_{i+1} - u_i) / D_i`, so `x` is quadratic there and `x_{i+1} = x_i +
//! D_i (u_i + u_{i+1})` (exact). The joint jerk is `qddd = sd (q' w + 3 q'' u + q''' x)` ([`super::rows`]),
//! and `|qddd_j| <= J_j` reads `|q' w + 3 q'' u + q''' x| <= J / sqrt(x)`; the right side is convex in
//! `x`, so its tangent at a reference `x_r`, `J x_r^(-1/2) (3/2 - x / (2 x_r))`, lies below it and
//! the linearised constraint is conservative. Each program maximises `sum w_k x_k` with weights of
//! the linearised duration, `D x_r^(-3/2)`; the reference moves to the solution and the programs
//! repeat (sequential linear programming: each solution is feasible for the next program, whose
//! tangent touches the true limit there). This is the formulation of COPP's TOPP3-LP
//! (TOPP-THU/copp, `topp3_lp.rs`: the same variables and jerk rows, linearised at a reference
//! profile), solved here without an external solver.
//!
//! From rest an affine `sdd(s)` never leaves (`sigma = 0` solves its ODE), so a rest-to-rest
//! solution starts and ends with a segment of constant `sddd` in time, `s = c t³ / 6`, on which
//! `x_1 = 3/2 D_0 u_1` and the jerk bound is a bound on `u_1` (see [`rest_bound`]). The path
//! acceleration is zero at both ends (`u_0 = u_N = 0`) also when the end speeds are not.

use crate::error::{Error, Result};
use crate::math::Real;

use super::lp::{BandedLp, Row};
use super::ra::{Margins, x_cap};
use super::rows::{N2, NJ, NROWS, NV, Rows};
use super::scaling::{PathScaling, Piece};
use super::{INTERIOR_FRACTIONS, Interior};

/// The linearisation reference is kept above this fraction of the largest second-order x [-].
const REFERENCE_FLOOR: Real = 1e-6;
/// The program's rows are tightened by this (normalised units) so that the interior-point method's
/// residuals cannot take the solution past a limit [-].
const LP_SAFETY: Real = 1e-8;
/// The sequence of programs stops when the duration changes by less than this, relative [-].
const SLP_REL_CHANGE: Real = 1e-4;
/// A row with more slack than this at the previous solution (relative to its bound) is left out of a
/// program and checked after it [-].
const PRUNE_SLACK: Real = 0.1;
/// Largest number of programs.
pub(crate) const MAX_PROGRAMS: usize = 24;
/// An interior point whose row comes within this of its limit becomes a row of the program there
/// (normalised units) [-], not only one past it. A profile riding a velocity limit bulges over it
/// between grid points, and each program moves the bulges a little: cutting only the points past the
/// limit added a few dozen new ones per round, and a two-waypoint path ran out of programs. A cut that
/// does not bind leaves the optimum where it is.
const CUT_NEAR: Real = 1e-3;

/// What the jerk-limited solve works on.
pub(crate) struct JerkProblem<'a> {
    pub grid: &'a [Real],
    pub rows: &'a [Rows],
    /// The rows at the grid points as limits from the left (they differ from `rows` only at
    /// breakpoints, where `q'''` jumps): the rows of a segment's right end.
    pub rows_left: &'a [Rows],
    pub interior: &'a Interior,
    /// Active second-order rows.
    pub active: &'a [usize],
    pub x_start: Real,
    pub x_end: Real,
    /// The second-order solution on the same grid (the first linearisation reference).
    pub x2: &'a [Real],
}

/// Rows imposed at interior points of segments, as a bit mask per segment: bit `f * NROWS + k` for
/// row `k` at interior point `f` ([`INTERIOR_FRACTIONS`]). A row that bulges past its limit inside a
/// segment is imposed there too, rather than tightened at the segment's ends: exact where it binds.
#[derive(Debug, Clone)]
pub(crate) struct Cuts {
    mask: Vec<u128>,
}

impl Cuts {
    pub fn new(segments: usize) -> Cuts {
        Cuts {
            mask: vec![0; segments],
        }
    }

    #[inline]
    fn has(&self, i: usize, f: usize, k: usize) -> bool {
        self.mask[i] >> (f * NROWS + k) & 1 == 1
    }

    fn add(&mut self, i: usize, f: usize, k: usize) {
        self.mask[i] |= 1 << (f * NROWS + k);
    }
}

/// A jerk-limited solution on the grid.
#[derive(Debug, Clone)]
pub(crate) struct JerkSolution {
    pub x: Vec<Real>,
    pub u: Vec<Real>,
    pub rest_start: bool,
    pub rest_end: bool,
}

/// The state `(sd, sdd, sddd)` at `sigma` into segment `i` of a solution.
pub(crate) fn state_at(
    sol: &JerkSolution,
    g: &[Real],
    i: usize,
    sigma: Real,
) -> (Real, Real, Real) {
    let n = g.len() - 1;
    let d = g[i + 1] - g[i];
    if i == 0 && sol.rest_start {
        let c = rest_jerk(sol.u[1], d);
        let tau = (6.0 * sigma / c).cbrt();
        (0.5 * c * tau * tau, c * tau, c)
    } else if i == n - 1 && sol.rest_end {
        let c = rest_jerk(-sol.u[n - 1], d);
        let tau = (6.0 * (d - sigma).max(0.0) / c).cbrt();
        (0.5 * c * tau * tau, -c * tau, c)
    } else {
        let (u0, w) = (sol.u[i], (sol.u[i + 1] - sol.u[i]) / d);
        let x = (sol.x[i] + sigma * (2.0 * u0 + w * sigma)).max(0.0);
        let sd = x.sqrt();
        (sd, u0 + w * sigma, w * sd)
    }
}

/// The constant path jerk of a rest segment of length `d` that ends with path acceleration `|u|`:
/// `s = c t³/6`, `sdd = c t` give `u = c t1`, `d = c t1³/6`, so `c = u^(3/2) / sqrt(6 d)`.
fn rest_jerk(u: Real, d: Real) -> Real {
    let u = u.max(Real::MIN_POSITIVE);
    u * (u / (6.0 * d)).sqrt()
}

/// The largest `|u|` at the far end of a rest segment of length `d` allowed by the jerk rows `j`
/// (normalised: `|j1 sddd + j2 sd sdd + j3 sd³| <= 1`) with their largest magnitudes over the
/// segment: on it `sddd = c`, `sd <= sqrt(3/2 d u)`, `sdd <= u`, each term grows like `u^(3/2)`.
fn rest_bound(jmax: &[[Real; 3]; NJ], d: Real, margin: &[Real; NJ]) -> Real {
    let mut bound = Real::INFINITY;
    for (j, m) in jmax.iter().zip(margin) {
        let k = j[0] / (6.0 * d).sqrt() + j[1] * (1.5 * d).sqrt() + j[2] * (1.5 * d).powf(1.5);
        if k > 0.0 {
            bound = bound.min(((1.0 - m - LP_SAFETY) / k).powf(2.0 / 3.0));
        }
    }
    bound
}

/// Which quantity of a grid point a program variable is.
#[derive(Clone, Copy)]
enum Var {
    X(usize),
    U(usize),
}

struct Builder<'a> {
    p: &'a JerkProblem<'a>,
    /// The previous solution in program variables: rows with much slack there are left out.
    prev: Vec<Real>,
    /// The rows left out, checked at the solution.
    pruned: Vec<(Row, Real)>,
    n: usize,
    scale_x: Real,
    scale_u: Real,
    rest_start: bool,
    rest_end: bool,
    lp: BandedLp,
}

impl Builder<'_> {
    /// The program column of a variable, or its fixed value.
    fn col(&self, v: Var) -> std::result::Result<usize, Real> {
        match v {
            Var::X(0) => Err(self.p.x_start),
            Var::X(k) if k == self.n => Err(self.p.x_end),
            Var::U(0) => Err(0.0),
            Var::U(k) if k == self.n => Err(0.0),
            Var::X(k) => Ok(2 * (k - 1)),
            Var::U(k) => Ok(2 * (k - 1) + 1),
        }
    }

    /// `sum coef * var <= rhs` (or `= rhs`) in physical units, fixed variables moved to the right.
    fn row(&self, terms: &[(Var, Real)], rhs: Real) -> (Row, Real) {
        let mut pairs: Vec<(usize, Real)> = Vec::with_capacity(4);
        let mut rhs = rhs;
        for &(v, c) in terms {
            let scale = match v {
                Var::X(_) => self.scale_x,
                Var::U(_) => self.scale_u,
            };
            match self.col(v) {
                Ok(col) => match pairs.iter_mut().find(|(k, _)| *k == col) {
                    Some(p) => p.1 += c * scale,
                    None => pairs.push((col, c * scale)),
                },
                Err(value) => rhs -= c * value,
            }
        }
        (Row::new(&pairs), rhs)
    }

    fn ineq(&mut self, terms: &[(Var, Real)], rhs: Real) {
        self.ineq_maybe(terms, rhs, false);
    }

    /// A row that may be left out when it is far from binding at the previous solution (checked
    /// after the program). Only jerk rows are: the others keep every program bounded.
    fn ineq_maybe(&mut self, terms: &[(Var, Real)], rhs: Real, prunable: bool) {
        let (r, h) = self.row(terms, rhs);
        if r.len > 0 {
            if prunable && h - r.dot(&self.prev) > PRUNE_SLACK * (1.0 + h.abs()) {
                self.pruned.push((r, h));
            } else {
                self.lp.ineq.push(r);
                self.lp.h.push(h);
            }
        }
    }

    fn eq(&mut self, terms: &[(Var, Real)], rhs: Real) {
        let (r, e) = self.row(terms, rhs);
        self.lp.eq.push(r);
        self.lp.e.push(e);
    }
}

/// The program for the reference `xr` and the margins.
fn program<'a>(
    p: &'a JerkProblem<'a>,
    xr: &[Real],
    margins: &Margins,
    cuts: &Cuts,
    prev: &JerkSolution,
    scale: (Real, Real),
) -> Builder<'a> {
    let n = p.grid.len() - 1;
    let mut b = Builder {
        p,
        prev: Vec::new(),
        pruned: Vec::new(),
        n,
        scale_x: scale.0,
        scale_u: scale.1,
        rest_start: p.x_start == 0.0,
        rest_end: p.x_end == 0.0,
        lp: BandedLp::default(),
    };
    let nv = 2 * (n - 1);
    b.prev = (0..nv)
        .map(|c| {
            let k = c / 2 + 1;
            if c % 2 == 0 {
                prev.x[k] / b.scale_x
            } else {
                prev.u[k] / b.scale_u
            }
        })
        .collect();
    b.lp.var_pos = (0..nv).map(|c| 3 * (c / 2) + 1 + c % 2).collect();
    b.lp.eq_pos = (0..n).map(|k| 3 * k).collect();
    b.lp.band = 4;
    let d = |i: usize| p.grid[i + 1] - p.grid[i];
    // Dynamics, one equality per segment.
    for i in 0..n {
        if i == 0 && b.rest_start {
            b.eq(&[(Var::X(1), 1.0), (Var::U(1), -1.5 * d(0))], 0.0);
        } else if i == n - 1 && b.rest_end {
            b.eq(
                &[(Var::X(n - 1), 1.0), (Var::U(n - 1), 1.5 * d(n - 1))],
                0.0,
            );
        } else {
            b.eq(
                &[
                    (Var::X(i + 1), 1.0),
                    (Var::X(i), -1.0),
                    (Var::U(i), -d(i)),
                    (Var::U(i + 1), -d(i)),
                ],
                0.0,
            );
        }
    }
    let zero = [0.0; NROWS];
    let seg_m = |i: usize| margins.get(i).unwrap_or(&zero);
    // Grid-point rows.
    for k in 1..n {
        let r = &p.rows[k];
        let cap = x_cap(p.rows, margins, k, r.x_max(None));
        if cap.is_finite() {
            b.ineq(&[(Var::X(k), 1.0)], cap * (1.0 - LP_SAFETY));
        }
        b.ineq(&[(Var::X(k), -1.0)], 0.0);
        for &a in p.active {
            let m = seg_m(k - 1)[NV + a].max(seg_m(k)[NV + a]) + LP_SAFETY;
            let (al, be, ga) = (r.a[a], r.b[a], r.c[a]);
            b.ineq(&[(Var::U(k), al), (Var::X(k), be)], 1.0 - m - ga);
            b.ineq(&[(Var::U(k), -al), (Var::X(k), -be)], 1.0 - m + ga);
        }
    }
    // Jerk rows at both ends of every affine segment.
    let first = usize::from(b.rest_start);
    let last = if b.rest_end { n - 1 } else { n };
    for i in first..last {
        let di = d(i);
        let m = seg_m(i);
        for (e, r) in [(i, &p.rows[i]), (i + 1, &p.rows_left[i + 1])] {
            let x_ref = xr[e];
            let (r0, r1) = (1.5 / x_ref.sqrt(), 0.5 / (x_ref * x_ref.sqrt()));
            // The joint whose jerk row bounds w most tightly here is kept in every program: without
            // it the alternation of u between grid points would be free (the KKT matrix singular).
            let keep = (0..NJ)
                .max_by(|&a, &b| r.j[a][0].abs().total_cmp(&r.j[b][0].abs()))
                .unwrap_or(0);
            for j in 0..NJ {
                let [j1, j2, j3] = r.j[j];
                if j1 == 0.0 && j2 == 0.0 && j3 == 0.0 {
                    continue;
                }
                let scale = 1.0 - m[NV + N2 + j] - LP_SAFETY;
                for sign in [1.0, -1.0] {
                    b.ineq_maybe(
                        &[
                            (Var::U(i + 1), sign * j1 / di),
                            (Var::U(i), -sign * j1 / di),
                            (Var::U(e), sign * j2),
                            (Var::X(e), sign * j3 + scale * r1),
                        ],
                        scale * r0,
                        j != keep,
                    );
                }
            }
        }
    }
    // Rows at interior points where they bulged before: x(sigma) = x_i + A u_i + B u_{i+1} with
    // A = 2 sigma - sigma²/D, B = sigma²/D, and u(sigma) = (1 - sigma/D) u_i + sigma/D u_{i+1}.
    let na = p.active.len();
    for i in first..last {
        if cuts.mask[i] == 0 {
            continue;
        }
        let di = d(i);
        let m = seg_m(i);
        for (f, frac) in INTERIOR_FRACTIONS.iter().enumerate() {
            let sigma = frac * di;
            let (ca, cb) = (2.0 * sigma - sigma * sigma / di, sigma * sigma / di);
            let (ua, ub) = (1.0 - frac, *frac);
            let r = p.interior.point(i, f);
            let x_of = |coef: Real| {
                [
                    (Var::X(i), coef),
                    (Var::U(i), coef * ca),
                    (Var::U(i + 1), coef * cb),
                ]
            };
            for k in 0..NV {
                if cuts.has(i, f, k) {
                    let row = x_of(r[k]);
                    b.ineq(&row, 1.0 - m[k] - LP_SAFETY);
                }
            }
            for (c, &a) in r[NV..NV + 3 * na].chunks_exact(3).zip(p.active) {
                if cuts.has(i, f, NV + a) {
                    let bound = 1.0 - m[NV + a] - LP_SAFETY;
                    for sign in [1.0, -1.0] {
                        let xs = x_of(sign * c[1]);
                        b.ineq(
                            &[
                                xs[0],
                                (Var::U(i), xs[1].1 + sign * c[0] * ua),
                                (Var::U(i + 1), xs[2].1 + sign * c[0] * ub),
                            ],
                            bound - sign * c[2],
                        );
                    }
                }
            }
            // The tangent of 1/sqrt(x) at the previous solution's x there.
            let (sd_prev, _, _) = state_at(prev, p.grid, i, sigma);
            let x_ref = (sd_prev * sd_prev).max(xr[i].min(xr[i + 1]) * 1e-3);
            let (r0, r1) = (1.5 / x_ref.sqrt(), 0.5 / (x_ref * x_ref.sqrt()));
            for (j, c) in r[NV + 3 * na..].chunks_exact(3).enumerate() {
                if !cuts.has(i, f, NV + N2 + j) {
                    continue;
                }
                let scale = 1.0 - m[NV + N2 + j] - LP_SAFETY;
                for sign in [1.0, -1.0] {
                    // sign (c0 w + c1 u(sigma) + c2 x(sigma)) + scale r1 x(sigma) <= scale r0
                    let kx = sign * c[2] + scale * r1;
                    let xs = x_of(kx);
                    b.ineq_maybe(
                        &[
                            xs[0],
                            (Var::U(i), xs[1].1 - sign * c[0] / di + sign * c[1] * ua),
                            (Var::U(i + 1), xs[2].1 + sign * c[0] / di + sign * c[1] * ub),
                        ],
                        scale * r0,
                        true,
                    );
                }
            }
        }
    }
    // Rest segments: a bound on the path acceleration they end (start) with.
    let jmax = |i: usize| -> [[Real; 3]; NJ] {
        let mut out: [[Real; 3]; NJ] = [[0.0; 3]; NJ];
        let mut take = |j: &[Real]| {
            for (o, c) in out.iter_mut().zip(j.chunks_exact(3)) {
                for q in 0..3 {
                    o[q] = o[q].max(c[q].abs());
                }
            }
        };
        take(p.rows[i].j.as_flattened());
        take(p.rows_left[i + 1].j.as_flattened());
        for f in 0..INTERIOR_FRACTIONS.len() {
            let pt = p.interior.point(i, f);
            take(&pt[pt.len() - 3 * NJ..]);
        }
        // The interior points sample the segment; a little more covers what lies between them.
        for o in out.iter_mut() {
            for q in o.iter_mut() {
                *q *= 1.0 + 1e-3;
            }
        }
        out
    };
    let jerk_margins = |i: usize| -> [Real; NJ] { std::array::from_fn(|j| seg_m(i)[NV + N2 + j]) };
    if b.rest_start {
        let bound = rest_bound(&jmax(0), d(0), &jerk_margins(0));
        if bound.is_finite() {
            b.ineq(&[(Var::U(1), 1.0)], bound);
        }
    }
    if b.rest_end {
        let bound = rest_bound(&jmax(n - 1), d(n - 1), &jerk_margins(n - 1));
        if bound.is_finite() {
            b.ineq(&[(Var::U(n - 1), -1.0)], bound);
        }
    }
    // Objective: the linearised duration, sum over grid points of D x_r^(-3/2) x (maximised).
    let mut c = vec![0.0; nv];
    for k in 1..n {
        let w = 0.5 * (d(k - 1) + d(k)) * xr[k].powf(-1.5);
        c[2 * (k - 1)] = -w * b.scale_x;
    }
    let cmax = c.iter().fold(0.0, |m: Real, v| m.max(v.abs()));
    if cmax > 0.0 {
        c.iter_mut().for_each(|v| *v /= cmax);
    }
    b.lp.c = c;
    b
}

/// The duration of an affine segment: the root of `sigma(tau) = d` by Newton's method from the
/// trapezoidal estimate.
fn affine_duration(piece: &Piece, sd0: Real, sd1: Real, d: Real) -> Real {
    let mut tau = 2.0 * d / (sd0 + sd1);
    for _ in 0..30 {
        let (sigma, sd, _, _) = piece.eval(sd0, tau);
        let step = (sigma - d) / sd.max(Real::MIN_POSITIVE);
        tau -= step;
        if step.abs() <= 1e-15 * tau {
            break;
        }
    }
    tau
}

/// The time scaling of a jerk-limited solution.
pub(crate) fn scaling(sol: &JerkSolution, g: &[Real]) -> Result<PathScaling> {
    let n = g.len() - 1;
    let sd: Vec<Real> = sol.x.iter().map(|v| v.max(0.0).sqrt()).collect();
    let mut t = Vec::with_capacity(n + 1);
    let mut pieces = Vec::with_capacity(n);
    t.push(0.0);
    for i in 0..n {
        let d = g[i + 1] - g[i];
        let (piece, h) = if i == 0 && sol.rest_start {
            let c = rest_jerk(sol.u[1], d);
            (Piece::Cubic { a: 0.0, c }, (6.0 * d / c).cbrt())
        } else if i == n - 1 && sol.rest_end {
            let a = sol.u[n - 1];
            let c = rest_jerk(-a, d);
            (Piece::Cubic { a, c }, -a / c)
        } else {
            let piece = Piece::Affine {
                u: sol.u[i],
                w: (sol.u[i + 1] - sol.u[i]) / d,
            };
            if !(sd[i] + sd[i + 1] > 0.0) {
                return Err(Error::Infeasible {
                    s: g[i],
                    reason: "the jerk-limited timing stops on a whole grid segment".into(),
                });
            }
            (piece, affine_duration(&piece, sd[i], sd[i + 1], d))
        };
        if !(h.is_finite() && h > 0.0) {
            return Err(Error::Infeasible {
                s: g[i],
                reason: format!("a grid segment of the jerk-limited timing takes {h} s"),
            });
        }
        t.push(t[i] + h);
        pieces.push(piece);
    }
    Ok(PathScaling {
        s: g.to_vec(),
        t,
        sd,
        pieces,
    })
}

/// One program of the sequence: the solution for reference `xr`, and how many of the rows left out
/// (far from binding at `start`) it violates (then the next program includes them).
pub(crate) fn solve_program(
    p: &JerkProblem,
    xr: &[Real],
    margins: &Margins,
    cuts: &Cuts,
    start: &JerkSolution,
) -> Result<(JerkSolution, usize)> {
    let n = p.grid.len() - 1;
    let scale_x =
        p.x2.iter()
            .fold(0.0, |m: Real, v| m.max(*v))
            .max(Real::MIN_POSITIVE);
    let scale_u = start
        .u
        .iter()
        .fold(0.0, |m: Real, v| m.max(v.abs()))
        .max(1e-3 * scale_x / p.grid[n]);
    let b = program(p, xr, margins, cuts, start, (scale_x, scale_u));
    let mut v = b.prev.clone();
    b.lp.solve(&mut v)?;
    let violated = b.pruned.iter().filter(|(r, h)| r.dot(&v) > *h).count();
    let mut x = vec![p.x_start; n + 1];
    let mut u = vec![0.0; n + 1];
    x[n] = p.x_end;
    for k in 1..n {
        x[k] = (v[2 * (k - 1)] * scale_x).max(0.0);
        u[k] = v[2 * (k - 1) + 1] * scale_u;
    }
    Ok((
        JerkSolution {
            x,
            u,
            rest_start: b.rest_start,
            rest_end: b.rest_end,
        },
        violated,
    ))
}

/// The next linearisation reference: the solution, kept off zero.
pub(crate) fn reference(p: &JerkProblem, sol: &JerkSolution) -> Vec<Real> {
    let floor = REFERENCE_FLOOR * p.x2.iter().fold(0.0, |m: Real, v| m.max(*v));
    sol.x.iter().map(|&v| v.max(floor)).collect()
}

/// The first reference and start point: the second-order solution, its per-segment `u` averaged
/// onto the grid points (zero at the ends).
pub(crate) fn first_guess(p: &JerkProblem) -> (Vec<Real>, JerkSolution) {
    let n = p.grid.len() - 1;
    let seg_u: Vec<Real> = (0..n)
        .map(|i| (p.x2[i + 1] - p.x2[i]) / (2.0 * (p.grid[i + 1] - p.grid[i])))
        .collect();
    let mut u = vec![0.0; n + 1];
    for k in 1..n {
        u[k] = 0.5 * (seg_u[k - 1] + seg_u[k]);
    }
    let sol = JerkSolution {
        x: p.x2.to_vec(),
        u,
        rest_start: p.x_start == 0.0,
        rest_end: p.x_end == 0.0,
    };
    (reference(p, &sol), sol)
}

/// Checks every segment at its interior points and raises the margins of rows that come closer than
/// [`super::INTERIOR_TARGET`] to their limit there. Returns how many were raised.
pub(crate) fn tighten_interior(
    p: &JerkProblem,
    sol: &JerkSolution,
    margins: &mut Margins,
    cuts: &mut Cuts,
) -> usize {
    let n = p.grid.len() - 1;
    let na = p.active.len();
    let limit = 1.0 - super::INTERIOR_TARGET;
    let mut raised = 0;
    for i in 0..n {
        let d = p.grid[i + 1] - p.grid[i];
        let affine = !(i == 0 && sol.rest_start || i == n - 1 && sol.rest_end);
        let mut all = [Real::NEG_INFINITY; NROWS];
        let mut ends = [Real::NEG_INFINITY; NROWS];
        for (r, sigma) in [(&p.rows[i], 0.0), (&p.rows_left[i + 1], d)] {
            let (sd, sdd, sddd) = state_at(sol, p.grid, i, sigma);
            row_values(r, p.active, (sd, sdd, sddd), &mut ends);
        }
        for (f, frac) in INTERIOR_FRACTIONS.iter().enumerate() {
            let (sd, sdd, sddd) = state_at(sol, p.grid, i, frac * d);
            let x = sd * sd;
            let mut point = [Real::NEG_INFINITY; NROWS];
            let r = p.interior.point(i, f);
            for k in 0..NV {
                point[k] = point[k].max(r[k] * x);
            }
            for (c, &a) in r[NV..NV + 3 * na].chunks_exact(3).zip(p.active) {
                point[NV + a] = point[NV + a].max((c[0] * sdd + c[1] * x + c[2]).abs());
            }
            for (j, c) in r[NV + 3 * na..].chunks_exact(3).enumerate() {
                let v = (c[0] * sddd + c[1] * sd * sdd + c[2] * x * sd).abs();
                point[NV + N2 + j] = point[NV + N2 + j].max(v);
            }
            // A row near or past its limit here for the first time becomes a row of the program here;
            // only one past it means the program must be solved again.
            if affine {
                for (k, w) in point.iter_mut().enumerate() {
                    if *w > 1.0 - CUT_NEAR && !cuts.has(i, f, k) {
                        cuts.add(i, f, k);
                        if *w > limit {
                            raised += 1;
                            *w = Real::NEG_INFINITY;
                        }
                    }
                }
            }
            for k in 0..NROWS {
                all[k] = all[k].max(point[k]);
            }
        }
        raised += super::raise_margins(margins, i, &all, &ends);
    }
    raised
}

/// The largest normalised value of every row at a state `(sd, sdd, sddd)` with the rows `r`, into
/// `out` (kept where larger).
fn row_values(
    r: &Rows,
    active: &[usize],
    (sd, sdd, sddd): (Real, Real, Real),
    out: &mut [Real; NROWS],
) {
    let x = sd * sd;
    for k in 0..NV {
        out[k] = out[k].max(r.xb[k] * x);
    }
    for &a in active {
        out[NV + a] = out[NV + a].max((r.a[a] * sdd + r.b[a] * x + r.c[a]).abs());
    }
    for j in 0..NJ {
        let [j1, j2, j3] = r.j[j];
        out[NV + N2 + j] = out[NV + N2 + j].max((j1 * sddd + j2 * sd * sdd + j3 * x * sd).abs());
    }
}

/// The relative change of duration below which the sequence of programs stops.
pub(crate) fn converged(previous: Real, current: Real) -> bool {
    (previous - current).abs() <= SLP_REL_CHANGE * current
}
