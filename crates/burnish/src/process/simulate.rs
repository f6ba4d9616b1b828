//! Removal simulation: depth = time integral of the removal rate of the footprint placed under the TCP
//! along an executed trajectory, on a plane grid or at the points of a surface.
//!
//! Between two trajectory samples the TCP moves linearly in time; each such segment is cut into
//! `n = ceil(|c1 - c0| / (h / 2))` equal sub-steps (`c` the contact centre, `h` the grid spacing), so
//! that the footprint moves at most half a grid spacing per step, and the rate at each sub-step's
//! midpoint stands for its whole duration (midpoint rule). The footprint sits where the tool axis
//! through the TCP meets the surface, and only while the TCP is at most [`SimOptions::contact_gap`]
//! above it along the axis ("contact only where the tool touches").
//!
//! On a plane the grid rows are split into bands of about equal work, one task each on the rayon pool:
//! every grid point is summed by one task in trajectory order, so the result does not depend on the
//! number of threads. Nothing is allocated per sample: the per-task scratch is sized once from the
//! footprint. The Gaussian footprint is evaluated as a product of one-dimensional factors, each obtained
//! by a two-term recurrence (`g(x + h) = g(x) r(x)`, `r(x + h) = r(x) exp(-h²/sigma²)`), so that a
//! sub-step costs four `exp` and one multiply-add per covered grid point; consecutive sub-steps at the
//! same `y` (passes along the grid's x axis) share their row factors and cost one multiply-add per
//! covered column instead.

use rayon::prelude::*;

use super::model::{Contact, GaussianKernel, RemovalModel};
use super::surface::{PlaneGrid, PointSurface, SpatialHash, TcpTrajectory};
use crate::error::{Error, Result};
use crate::math::Real;

/// The default [`SimOptions::contact_gap`] [m].
pub const DEFAULT_CONTACT_GAP: Real = 5e-5;
/// A tool axis closer than this to the tangent plane (cosine to the normal) never makes contact [-]:
/// it would meet the surface far from the TCP.
pub const MIN_AXIS_NORMAL_COS: Real = 0.1;

/// Most sub-steps of a sweep over a point or mesh surface (20 million: a 200 m tool path at a
/// resolution of 0.02 mm; each is a neighbour query, about a second per million here).
pub const MAX_SUBSTEPS: usize = 20_000_000;

/// Options of the removal simulation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimOptions {
    /// The tool touches the part while the TCP is at most this far above the surface along its axis
    /// [m] (default [`DEFAULT_CONTACT_GAP`]); below the surface (pressed in) it always touches.
    pub contact_gap: Real,
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions {
            contact_gap: DEFAULT_CONTACT_GAP,
        }
    }
}

impl SimOptions {
    fn check(&self) -> Result<()> {
        if self.contact_gap.is_finite() && self.contact_gap >= 0.0 {
            Ok(())
        } else {
            Err(Error::config(
                "contact_gap_mm",
                format!(
                    "must be non-negative and finite, got {}",
                    self.contact_gap * 1e3
                ),
            ))
        }
    }
}

/// Removed depth on a plane grid.
#[derive(Debug, Clone, PartialEq)]
pub struct DepthMap {
    /// The grid.
    pub grid: PlaneGrid,
    /// Depth at each grid point [m], index `j nx + i`.
    pub depth: Vec<Real>,
}

/// Removed depth on a surface of either kind [m].
#[derive(Debug, Clone, PartialEq)]
pub enum DepthField {
    /// On a plane grid (the heat map).
    Grid(DepthMap),
    /// Per point of a point surface (per vertex of a mesh: the coloured mesh).
    Points(Vec<Real>),
}

impl DepthField {
    /// The depths, one per surface point [m] (grid index `j nx + i`).
    pub fn values(&self) -> &[Real] {
        match self {
            DepthField::Grid(m) => &m.depth,
            DepthField::Points(d) => d,
        }
    }
}

/// Where the tool axis through one sample meets the plane.
#[derive(Debug, Clone, Copy, Default)]
struct SampleContact {
    /// Contact centre (or the TCP's own x, y when the axis cannot meet the plane) [m].
    c: [Real; 2],
    /// Distance from the TCP to the plane along the axis [m] (infinite: no contact possible).
    lambda: Real,
}

#[inline]
fn plane_contact(p: [Real; 3], a: [Real; 3]) -> SampleContact {
    if a[2] < -MIN_AXIS_NORMAL_COS {
        let lambda = -p[2] / a[2];
        SampleContact {
            c: [p[0] + lambda * a[0], p[1] + lambda * a[1]],
            lambda,
        }
    } else {
        SampleContact {
            c: [p[0], p[1]],
            lambda: Real::INFINITY,
        }
    }
}

/// A trajectory over a surface as a linear map from segment durations to depths: the removal of
/// every segment (deposit) and its adjoint (gather). The seam between the simulation of a surface
/// kind ([`PlaneSweep`] on a grid) and the feed scheduler, which works on any of them.
pub(crate) trait Sweep: Sync {
    /// Number of trajectory segments (samples - 1).
    fn segments(&self) -> usize;
    /// Adds the removal of every segment `k`, lasting `dt[k]` [s], to `depth` (one entry per
    /// surface point).
    fn deposit(&self, dt: &[Real], depth: &mut [Real]);
    /// For every segment `k`: `out[k] = d(sum_x field(x) depth(x)) / d(dt[k])`, the adjoint of
    /// [`Sweep::deposit`] with respect to the segment durations.
    fn gather(&self, field: &[Real], out: &mut [Real]);
}

/// The trajectory over a plane grid, with the contact of every sample: the sub-step iteration shared
/// by the simulation (deposit), and by the feed scheduler (deposit and its adjoint, gather).
pub(crate) struct PlaneSweep<'a, M: RemovalModel + ?Sized> {
    grid: &'a PlaneGrid,
    model: &'a M,
    traj: &'a TcpTrajectory,
    contacts: Vec<SampleContact>,
    radius: Real,
    gap: Real,
    gauss: Option<GaussianKernel>,
    step: Real,
}

impl<'a, M: RemovalModel + ?Sized> PlaneSweep<'a, M> {
    pub(crate) fn new(
        grid: &'a PlaneGrid,
        model: &'a M,
        traj: &'a TcpTrajectory,
        options: &SimOptions,
    ) -> Result<Self> {
        options.check()?;
        let contacts = (0..traj.len())
            .map(|k| plane_contact(traj.position()[k], traj.axis(k)))
            .collect();
        Ok(PlaneSweep {
            grid,
            model,
            traj,
            contacts,
            radius: model.support_radius(),
            step: 0.5 * grid.spacing(),
            gap: options.contact_gap,
            gauss: model.gaussian(),
        })
    }

    /// Sets the largest sub-step [m] (default: half the grid spacing, the simulation's).
    pub(crate) fn with_step(mut self, step: Real) -> Self {
        self.step = step;
        self
    }

    /// Number of segments.
    fn segment_count(&self) -> usize {
        self.traj.len() - 1
    }

    /// Sub-steps of segment `k`.
    #[inline]
    fn substeps(&self, k: usize) -> usize {
        let (c0, c1) = (self.contacts[k].c, self.contacts[k + 1].c);
        let len = (c1[0] - c0[0]).hypot(c1[1] - c0[1]);
        ((len / self.step).ceil() as usize).max(1)
    }

    /// Calls `f(cx, cy, fraction, contact)` for every sub-step of segment `k` whose footprint can reach
    /// the rows with `y` in `[ylo, yhi]` [m] (fraction: the sub-step's share of the segment's time).
    #[inline]
    fn for_each_substep(
        &self,
        k: usize,
        dt: Real,
        (ylo, yhi): (Real, Real),
        mut f: impl FnMut(Real, Real, Real, &Contact),
    ) {
        let (s0, s1) = (self.contacts[k], self.contacts[k + 1]);
        let r = self.radius;
        if self.traj.constant_axis()
            && (!(s0.lambda <= self.gap || s1.lambda <= self.gap)
                || s0.c[1].min(s1.c[1]) > yhi + r
                || s0.c[1].max(s1.c[1]) < ylo - r)
        {
            // With a constant axis the contact centre and the distance to the plane are linear along
            // the segment: if neither end touches, no point between does, and the centre's y stays
            // between its ends'.
            return;
        }
        let n = self.substeps(k);
        let frac = 1.0 / n as Real;
        let feed = if dt > 0.0 {
            [(s1.c[0] - s0.c[0]) / dt, (s1.c[1] - s0.c[1]) / dt]
        } else {
            [0.0, 0.0]
        };
        let mut contact = Contact::normal(feed);
        if self.traj.constant_axis() {
            // Linear contact centre: clip the sub-steps to those whose footprint meets the grid's
            // x range and the band's y range (Liang-Barsky on the parameter m in [0, 1]).
            let x_lo = self.grid.origin()[0];
            let x_hi = self.grid.end()[0];
            let mut m0: Real = 0.0;
            let mut m1: Real = 1.0;
            for (a, d, lo, hi) in [
                (s0.c[0], s1.c[0] - s0.c[0], x_lo - r, x_hi + r),
                (s0.c[1], s1.c[1] - s0.c[1], ylo - r, yhi + r),
            ] {
                if d == 0.0 {
                    if a < lo || a > hi {
                        return;
                    }
                } else {
                    let (ta, tb) = ((lo - a) / d, (hi - a) / d);
                    m0 = m0.max(ta.min(tb));
                    m1 = m1.min(ta.max(tb));
                }
            }
            if m0 > m1 {
                return;
            }
            let nf = n as Real;
            let i0 = ((m0 * nf - 0.5).ceil().max(0.0)) as usize;
            let i1 = (((m1 * nf - 0.5).floor() + 1.0).max(0.0) as usize).min(n);
            contact.axis = self.traj.axis(k);
            for i in i0..i1 {
                let m = (i as Real + 0.5) * frac;
                if s0.lambda + m * (s1.lambda - s0.lambda) > self.gap {
                    continue;
                }
                let cx = s0.c[0] + m * (s1.c[0] - s0.c[0]);
                let cy = s0.c[1] + m * (s1.c[1] - s0.c[1]);
                f(cx, cy, frac, &contact);
            }
        } else {
            let (p0, p1) = (self.traj.position()[k], self.traj.position()[k + 1]);
            let (a0, a1) = (self.traj.axis(k), self.traj.axis(k + 1));
            for i in 0..n {
                let m = (i as Real + 0.5) * frac;
                let p = std::array::from_fn(|d| p0[d] + m * (p1[d] - p0[d]));
                let a: [Real; 3] = std::array::from_fn(|d| a0[d] + m * (a1[d] - a0[d]));
                let na = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
                if !(na > 0.0) {
                    continue;
                }
                let a = a.map(|x| x / na);
                let s = plane_contact(p, a);
                if s.lambda > self.gap || s.c[1] > yhi + r || s.c[1] < ylo - r {
                    continue;
                }
                contact.axis = a;
                f(s.c[0], s.c[1], frac, &contact);
            }
        }
    }

    /// Estimated work per row (sub-steps times footprint rows spread over the rows each segment
    /// spans), for splitting the rows into bands of equal work.
    fn row_work(&self) -> Vec<Real> {
        let ny = self.grid.ny();
        let mut diff = vec![0.0; ny + 1];
        let r = self.radius;
        let fp_rows = 2.0 * r / self.grid.spacing() + 1.0;
        for k in 0..self.segment_count() {
            let (s0, s1) = (self.contacts[k], self.contacts[k + 1]);
            if !(s0.lambda <= self.gap || s1.lambda <= self.gap) {
                continue;
            }
            let (lo, hi) = self.grid.rows(
                0.5 * (s0.c[1] + s1.c[1]),
                0.5 * (s0.c[1] - s1.c[1]).abs() + r,
            );
            if lo >= hi {
                continue;
            }
            let w = self.substeps(k) as Real * fp_rows / (hi - lo) as Real;
            diff[lo] += w;
            diff[hi] -= w;
        }
        let mut acc = 0.0;
        diff.truncate(ny);
        for d in &mut diff {
            acc += *d;
            *d = acc.max(0.0);
        }
        diff
    }

    fn deposit_band(&self, dt: &[Real], r0: usize, r1: usize, band: &mut [Real]) {
        if r0 >= r1 {
            return;
        }
        let (h, nx) = (self.grid.spacing(), self.grid.nx());
        // Saturating: a footprint wider than usize::MAX cells (sigma 1e20 mm) must still be capped at
        // the grid, not wrap to a tiny buffer.
        let mut ex = vec![
            0.0;
            ((2.0 * self.radius / h) as usize)
                .saturating_add(3)
                .min(nx + 1)
        ];
        let mut run = RowRun {
            cy: Real::NAN,
            lo: usize::MAX,
            hi: 0,
            profile: if self.gauss.is_some() {
                vec![0.0; nx]
            } else {
                Vec::new()
            },
        };
        let ylim = (self.grid.y(r0), self.grid.y(r1 - 1));
        for k in 0..self.segment_count() {
            // The scheduler applies the deposit to directions, whose durations may be negative.
            let d = dt[k];
            if d == 0.0 {
                continue;
            }
            self.for_each_substep(k, d, ylim, |cx, cy, frac, contact| {
                let w = d * frac;
                match &self.gauss {
                    Some(g) => {
                        if cy != run.cy {
                            run.flush(self.grid, g, (r0, r1), band);
                            run.cy = cy;
                        }
                        run.add(self.grid, g, cx, w, &mut ex);
                    }
                    None => {
                        let offset = r0 * nx;
                        disc_points(self.grid, (cx, cy), self.radius, (r0, r1), |k, u, v| {
                            band[k - offset] += w * self.model.rate(u, v, contact);
                        });
                    }
                }
            });
        }
        if let Some(g) = &self.gauss {
            run.flush(self.grid, g, (r0, r1), band);
        }
    }
}

impl<M: RemovalModel + ?Sized> Sweep for PlaneSweep<'_, M> {
    fn segments(&self) -> usize {
        self.segment_count()
    }

    /// Adds the removal of every segment `k`, lasting `dt[k]` [s], to `depth` (the whole grid).
    fn deposit(&self, dt: &[Real], depth: &mut [Real]) {
        let (nx, ny) = (self.grid.nx(), self.grid.ny());
        let work = self.row_work();
        let total: Real = work.iter().sum();
        let bands_wanted = (4 * rayon::current_num_threads()).clamp(1, ny);
        // Cut the rows where the cumulative work passes each multiple of total / bands.
        let mut cuts = vec![0usize];
        let mut acc = 0.0;
        for (j, w) in work.iter().enumerate() {
            acc += w;
            let next = cuts.len() as Real * total / bands_wanted as Real;
            if acc >= next && j + 1 < ny && cuts.len() < bands_wanted {
                cuts.push(j + 1);
            }
        }
        cuts.push(ny);
        let mut bands = Vec::with_capacity(cuts.len());
        let mut rest = depth;
        for w in cuts.windows(2) {
            let (band, tail) = rest.split_at_mut((w[1] - w[0]) * nx);
            bands.push((w[0], w[1], band));
            rest = tail;
        }
        bands
            .into_par_iter()
            .for_each(|(r0, r1, band)| self.deposit_band(dt, r0, r1, band));
    }

    /// For every segment `k`: `out[k] = sum over its sub-steps of fraction x sum_x rate(x - c) f(x)`,
    /// the adjoint of [`Sweep::deposit`] with respect to the segment durations.
    fn gather(&self, field: &[Real], out: &mut [Real]) {
        let ny = self.grid.ny();
        let chunk = out.len().div_ceil(4 * rayon::current_num_threads()).max(1);
        out.par_chunks_mut(chunk)
            .enumerate()
            .for_each(|(c, slice)| {
                let h = self.grid.spacing();
                let mut ex = vec![
                    0.0;
                    ((2.0 * self.radius / h) as usize)
                        .saturating_add(3)
                        .min(self.grid.nx() + 1)
                ];
                let ylim = (self.grid.y(0), self.grid.y(ny - 1));
                for (o, v) in slice.iter_mut().enumerate() {
                    let k = c * chunk + o;
                    let mut acc = 0.0;
                    // Durations do not matter to the adjoint but for the contact's feed (unused by
                    // the feed-independent models the scheduler accepts).
                    let d = self.traj.t()[k + 1] - self.traj.t()[k];
                    self.for_each_substep(k, d.max(1e-300), ylim, |cx, cy, frac, contact| {
                        acc += frac
                            * match &self.gauss {
                                Some(g) => gaussian_gather(self.grid, g, (cx, cy), field, &mut ex),
                                None => {
                                    let mut t = 0.0;
                                    disc_points(
                                        self.grid,
                                        (cx, cy),
                                        self.radius,
                                        (0, ny),
                                        |k, u, v| t += self.model.rate(u, v, contact) * field[k],
                                    );
                                    t
                                }
                            };
                    });
                    *v = acc;
                }
            });
    }
}

/// The one-dimensional Gaussian factors `exp(-(x_i - c)² / 2 sigma²)` for `x_i = x_lo + i h`, by
/// the two-term recurrence (relative error about `i` ulp).
#[inline]
fn gaussian_factors(d0: Real, h: Real, sigma: Real, out: &mut [Real]) {
    let inv = 0.5 / (sigma * sigma);
    let q = (-2.0 * h * h * inv).exp();
    let mut g = (-d0 * d0 * inv).exp();
    let mut r = (-(2.0 * d0 * h + h * h) * inv).exp();
    for e in out.iter_mut() {
        *e = g;
        g *= r;
        r *= q;
    }
}

/// Consecutive Gaussian sub-steps at the same `y` (a pass along x, as rasters on the grid's axes
/// have) share their row factors: their column factors are summed into one row profile, spread over
/// the rows once when `y` changes. The same sum as sub-step by sub-step, in another order, at about a
/// thirtieth of the work; any other motion starts a new run at every sub-step.
struct RowRun {
    cy: Real,
    lo: usize,
    hi: usize,
    profile: Vec<Real>,
}

impl RowRun {
    /// Adds the column factors of a sub-step at `cx` [m], weighted by `w` [s].
    #[inline]
    fn add(&mut self, grid: &PlaneGrid, g: &GaussianKernel, cx: Real, w: Real, ex: &mut [Real]) {
        let (i_lo, i_hi) = grid.columns(cx, g.radius);
        if i_lo >= i_hi {
            return;
        }
        let ex = &mut ex[..i_hi - i_lo];
        gaussian_factors(grid.x(i_lo) - cx, grid.spacing(), g.sigma, ex);
        for (p, e) in self.profile[i_lo..i_hi].iter_mut().zip(ex.iter()) {
            *p += w * e;
        }
        self.lo = self.lo.min(i_lo);
        self.hi = self.hi.max(i_hi);
    }

    /// Spreads the profile over the rows of the band and clears it.
    fn flush(
        &mut self,
        grid: &PlaneGrid,
        g: &GaussianKernel,
        rows: (usize, usize),
        band: &mut [Real],
    ) {
        if self.lo < self.hi {
            let (lo, hi, nx) = (self.lo, self.hi, grid.nx());
            let profile = &self.profile[lo..hi];
            gaussian_row_factors(grid, g, self.cy, 1.0, rows, |j, gy| {
                let base = (j - rows.0) * nx;
                for (d, p) in band[base + lo..base + hi].iter_mut().zip(profile) {
                    *d += gy * p;
                }
            });
            self.profile[lo..hi].iter_mut().for_each(|p| *p = 0.0);
        }
        self.lo = usize::MAX;
        self.hi = 0;
    }
}

/// Calls `f(j, scale x peak x exp(-(y_j - cy)² / 2 sigma²))` for the rows `j` in `rows` within the
/// Gaussian's square. The recurrence starts at the footprint's first row whatever the band, so that
/// every row's factor, and so the sum, is the same bit for bit however the rows are split among
/// threads.
#[inline]
fn gaussian_row_factors(
    grid: &PlaneGrid,
    g: &GaussianKernel,
    cy: Real,
    scale: Real,
    (r0, r1): (usize, usize),
    mut f: impl FnMut(usize, Real),
) {
    let (j_lo, j_hi) = grid.rows(cy, g.radius);
    if j_lo.max(r0) >= j_hi.min(r1) {
        return;
    }
    let h = grid.spacing();
    let inv = 0.5 / (g.sigma * g.sigma);
    let q = (-2.0 * h * h * inv).exp();
    let dy0 = grid.y(j_lo) - cy;
    let mut gy = scale * g.peak_rate * (-dy0 * dy0 * inv).exp();
    let mut ry = (-(2.0 * dy0 * h + h * h) * inv).exp();
    for j in j_lo..j_hi.min(r1) {
        if j >= r0 {
            f(j, gy);
        }
        gy *= ry;
        ry *= q;
    }
}

/// Calls `f(j, a, b, gy, ex)` for every row `j` in `rows` that a Gaussian centred at `(cx, cy)` [m]
/// covers: columns `[a, b)` within the cut-off square, the row's factor `scale x peak x
/// exp(-dy² / 2 sigma²)`, and the column factors `ex` of those columns. The square support keeps the
/// update a rank-one product, one multiply-add per point with no per-row bounds.
#[inline]
fn gaussian_rows(
    grid: &PlaneGrid,
    g: &GaussianKernel,
    (cx, cy): (Real, Real),
    scale: Real,
    rows: (usize, usize),
    ex: &mut [Real],
    mut f: impl FnMut(usize, usize, usize, Real, &[Real]),
) {
    let (i_lo, i_hi) = grid.columns(cx, g.radius);
    if i_lo >= i_hi {
        return;
    }
    let ex = &mut ex[..i_hi - i_lo];
    gaussian_factors(grid.x(i_lo) - cx, grid.spacing(), g.sigma, ex);
    gaussian_row_factors(grid, g, cy, scale, rows, |j, gy| f(j, i_lo, i_hi, gy, ex));
}

/// `sum_x rate(x - c) f(x)` of a Gaussian centred at `(cx, cy)` over the whole grid.
#[inline]
fn gaussian_gather(
    grid: &PlaneGrid,
    g: &GaussianKernel,
    c: (Real, Real),
    field: &[Real],
    ex: &mut [Real],
) -> Real {
    let nx = grid.nx();
    let mut total = 0.0;
    gaussian_rows(grid, g, c, 1.0, (0, grid.ny()), ex, |j, a, b, gy, ex| {
        let s: Real = field[j * nx + a..j * nx + b]
            .iter()
            .zip(ex)
            .map(|(f, e)| f * e)
            .sum();
        total += gy * s;
    });
    total
}

/// Calls `f(index, u, v)` for every grid point in rows `[r0, r1)` within `r` [m] of `(cx, cy)`, with
/// its offset `(u, v)` from the centre.
#[inline]
fn disc_points(
    grid: &PlaneGrid,
    (cx, cy): (Real, Real),
    r: Real,
    (r0, r1): (usize, usize),
    mut f: impl FnMut(usize, Real, Real),
) {
    let (j_lo, j_hi) = grid.rows(cy, r);
    let nx = grid.nx();
    for j in j_lo.max(r0)..j_hi.min(r1) {
        let dy = grid.y(j) - cy;
        let (a, b) = grid.columns(cx, (r * r - dy * dy).max(0.0).sqrt());
        for i in a..b {
            f(j * nx + i, grid.x(i) - cx, dy);
        }
    }
}

/// The depth removed from the plane `z = 0` on `grid` by `model` along `trajectory`.
///
/// # Errors
/// [`Error::Config`] for a bad [`SimOptions::contact_gap`]; [`Error::InvalidInput`] when the depth
/// overflows (rates so large that a depth is not finite).
pub fn simulate_plane<M: RemovalModel + ?Sized>(
    grid: &PlaneGrid,
    model: &M,
    trajectory: &TcpTrajectory,
    options: &SimOptions,
) -> Result<DepthMap> {
    let sweep = PlaneSweep::new(grid, model, trajectory, options)?;
    let dt: Vec<Real> = trajectory.t().windows(2).map(|w| w[1] - w[0]).collect();
    let mut depth = vec![0.0; grid.len()];
    sweep.deposit(&dt, &mut depth);
    finite_depths(&depth, "grid point")?;
    Ok(DepthMap { grid: *grid, depth })
}

/// Finite inputs can still overflow (a Preston coefficient of 1e300): an error naming the first
/// point, not a map of infinities whose metrics then say 0. The bound leaves room for the answers
/// in micrometres.
fn finite_depths(depth: &[Real], what: &str) -> Result<()> {
    match depth.iter().position(|d| !(d.abs() <= Real::MAX * 1e-6)) {
        None => Ok(()),
        Some(k) => Err(Error::invalid(
            format!("removal at {what} {k}"),
            format!(
                "the depth is {:e} m: the tool's rates overflow the computation",
                depth[k]
            ),
        )),
    }
}

/// An orthonormal tangent basis `(e1, e2)` of the plane with unit normal `n`.
#[inline]
fn tangent_basis(n: [Real; 3]) -> ([Real; 3], [Real; 3]) {
    // Cross with the coordinate axis least parallel to n.
    let r = if n[0].abs() < 0.9 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let e1 = cross(n, r);
    let l = dot(e1, e1).sqrt();
    let e1 = e1.map(|x| x / l);
    (e1, cross(n, e1))
}

#[inline]
fn dot(a: [Real; 3], b: [Real; 3]) -> Real {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline]
fn cross(a: [Real; 3], b: [Real; 3]) -> [Real; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[inline]
fn sub(a: [Real; 3], b: [Real; 3]) -> [Real; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// The trajectory over a point surface: the sub-step iteration of [`simulate_points`], and its
/// adjoint for the feed scheduler.
///
/// The contact of a sub-step: the point nearest to the TCP (within the support radius plus the
/// contact gap) gives the tangent plane; the footprint is centred where the tool axis meets that
/// plane, and removes from the points within its support radius whose normals face the same side, at
/// their offsets projected on the tangent plane (curvature across the footprint is neglected).
pub(crate) struct PointSweep<'a, M: RemovalModel + ?Sized> {
    surface: &'a PointSurface,
    model: &'a M,
    traj: &'a TcpTrajectory,
    hash: SpatialHash,
    radius: Real,
    gap: Real,
    step: Real,
}

/// Where the footprint of one sub-step sits on a point surface.
struct PointContact {
    /// Centre [m].
    c: [Real; 3],
    /// Normal of the tangent plane (the nearest point's).
    n: [Real; 3],
    /// Tangent basis.
    e1: [Real; 3],
    e2: [Real; 3],
    contact: Contact,
}

impl<'a, M: RemovalModel + ?Sized> PointSweep<'a, M> {
    /// The sweep with sub-steps of at most `resolution / 2` [m] of TCP travel.
    ///
    /// # Errors
    /// [`Error::Config`] for a non-positive `resolution` or a bad [`SimOptions::contact_gap`].
    pub(crate) fn new(
        surface: &'a PointSurface,
        model: &'a M,
        traj: &'a TcpTrajectory,
        resolution: Real,
        options: &SimOptions,
    ) -> Result<Self> {
        options.check()?;
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(Error::config(
                "resolution_mm",
                format!("must be positive and finite, got {}", resolution * 1e3),
            ));
        }
        // Bounded before any work: each sub-step is a neighbour query, and a resolution of 1e-300 m
        // made the count saturate and the sweep run on for ever.
        let step = 0.5 * resolution;
        let substeps: Real = traj
            .position()
            .windows(2)
            .map(|w| {
                let d = sub(w[1], w[0]);
                (dot(d, d).sqrt() / step).ceil().max(1.0)
            })
            .sum();
        if !(substeps <= MAX_SUBSTEPS as Real) {
            return Err(Error::config(
                "resolution_mm",
                format!(
                    "{} mm gives {} sub-steps of TCP travel; at most {MAX_SUBSTEPS} (raise the \
                     resolution)",
                    crate::error::approx(resolution * 1e3),
                    crate::error::approx(substeps)
                ),
            ));
        }
        let radius = model.support_radius();
        let gap = options.contact_gap;
        Ok(PointSweep {
            surface,
            model,
            traj,
            hash: SpatialHash::new(surface.points(), radius + gap),
            radius,
            gap,
            step,
        })
    }

    /// Sets the largest sub-step [m] (default: half the resolution, the simulation's).
    pub(crate) fn with_step(mut self, step: Real) -> Self {
        self.step = step;
        self
    }

    /// Calls `f(fraction, contact)` for every sub-step of segment `k` (lasting `dt` [s], for the
    /// feed) that touches the surface.
    #[inline]
    fn for_each_substep(&self, k: usize, dt: Real, mut f: impl FnMut(Real, &PointContact)) {
        let (pts, nrm) = (self.surface.points(), self.surface.normals());
        let cell = self.radius + self.gap;
        let (p0, p1) = (self.traj.position()[k], self.traj.position()[k + 1]);
        let (a0, a1) = (self.traj.axis(k), self.traj.axis(k + 1));
        let v = if dt > 0.0 {
            sub(p1, p0).map(|x| x / dt)
        } else {
            [0.0; 3]
        };
        let len = dot(sub(p1, p0), sub(p1, p0)).sqrt();
        let n = ((len / self.step).ceil() as usize).max(1);
        let frac = 1.0 / n as Real;
        for i in 0..n {
            let m = (i as Real + 0.5) * frac;
            let p = std::array::from_fn(|d| p0[d] + m * (p1[d] - p0[d]));
            let a: [Real; 3] = std::array::from_fn(|d| a0[d] + m * (a1[d] - a0[d]));
            let na = dot(a, a).sqrt();
            if !(na > 0.0) {
                continue;
            }
            let a = a.map(|x| x / na);
            // The nearest point gives the tangent plane.
            let mut best = (cell * cell, usize::MAX);
            self.hash.near(p, |q| {
                let d = sub(pts[q], p);
                let d2 = dot(d, d);
                if d2 < best.0 {
                    best = (d2, q);
                }
            });
            if best.1 == usize::MAX {
                continue;
            }
            let (q, nq) = (pts[best.1], nrm[best.1]);
            let na_n = dot(a, nq);
            if !(na_n < -MIN_AXIS_NORMAL_COS) {
                continue;
            }
            let lambda = dot(nq, sub(q, p)) / na_n;
            if lambda > self.gap {
                continue;
            }
            let c: [Real; 3] = std::array::from_fn(|d| p[d] + lambda * a[d]);
            let (e1, e2) = tangent_basis(nq);
            let contact = Contact {
                feed: [dot(v, e1), dot(v, e2)],
                axis: [dot(a, e1), dot(a, e2), na_n],
            };
            f(
                frac,
                &PointContact {
                    c,
                    n: nq,
                    e1,
                    e2,
                    contact,
                },
            );
        }
    }

    /// Calls `f(index, rate)` for every point under the footprint of a sub-step.
    #[inline]
    fn footprint(&self, pc: &PointContact, mut f: impl FnMut(usize, Real)) {
        let (pts, nrm) = (self.surface.points(), self.surface.normals());
        let r = self.radius;
        self.hash.near(pc.c, |s| {
            let d = sub(pts[s], pc.c);
            if dot(d, d) <= r * r && dot(nrm[s], pc.n) > 0.0 {
                f(
                    s,
                    self.model.rate(dot(d, pc.e1), dot(d, pc.e2), &pc.contact),
                );
            }
        });
    }
}

impl<M: RemovalModel + ?Sized> Sweep for PointSweep<'_, M> {
    fn segments(&self) -> usize {
        self.traj.len() - 1
    }

    /// Segments are split among the rayon threads, each summing into its own depth array.
    fn deposit(&self, dt: &[Real], depth: &mut [Real]) {
        deposit_by_chunks(self.segments(), dt, depth, |k, d, part| {
            self.for_each_substep(k, d, |frac, pc| {
                let w = d * frac;
                self.footprint(pc, |s, rate| part[s] += w * rate);
            });
        });
    }

    fn gather(&self, field: &[Real], out: &mut [Real]) {
        out.par_iter_mut().enumerate().for_each(|(k, v)| {
            let d = self.traj.t()[k + 1] - self.traj.t()[k];
            let mut acc = 0.0;
            self.for_each_substep(k, d, |frac, pc| {
                let mut t = 0.0;
                self.footprint(pc, |s, rate| t += rate * field[s]);
                acc += frac * t;
            });
            *v = acc;
        });
    }
}

impl<M: RemovalModel + ?Sized> PointSweep<'_, M> {
    /// Appends segment `k`'s removal per unit of its duration to `col` as `(point, depth per
    /// second)` entries, one per point touched (sub-steps merged).
    fn column(&self, k: usize, col: &mut Vec<(u32, Real)>) {
        let start = col.len();
        let d = self.traj.t()[k + 1] - self.traj.t()[k];
        self.for_each_substep(k, d.max(1e-300), |frac, pc| {
            self.footprint(pc, |s, rate| col.push((s as u32, frac * rate)));
        });
        let seg = &mut col[start..];
        seg.sort_unstable_by_key(|e| e.0);
        // Merge the entries of the same point.
        let mut w = start;
        for r in start..col.len() {
            if w > start && col[w - 1].0 == col[r].0 {
                col[w - 1].1 += col[r].1;
            } else {
                col[w] = col[r];
                w += 1;
            }
        }
        col.truncate(w);
    }
}

/// Adds to `depth` what `segment(k, dt[k], part)` deposits into a zeroed array `part` for every
/// segment with a non-zero duration, the segments split among the rayon threads, each summing into
/// its own array (no locks in the inner loop). The scheduler applies the deposit to directions,
/// whose durations may be negative, so only zero is skipped.
fn deposit_by_chunks(
    segments: usize,
    dt: &[Real],
    depth: &mut [Real],
    segment: impl Fn(usize, Real, &mut [Real]) + Sync,
) {
    let chunks = rayon::current_num_threads().clamp(1, segments.max(1));
    let per = segments.div_ceil(chunks);
    let n = depth.len();
    let partial: Vec<Vec<Real>> = (0..chunks)
        .into_par_iter()
        .map(|c| {
            let mut part = vec![0.0; n];
            for k in c * per..((c + 1) * per).min(segments) {
                if dt[k] != 0.0 {
                    segment(k, dt[k], &mut part);
                }
            }
            part
        })
        .collect();
    for p in partial {
        for (d, x) in depth.iter_mut().zip(p) {
            *d += x;
        }
    }
}

/// A sweep stored as its sparse operator: for every segment the points it touches and their depth
/// per second of the segment's duration. Built once from a [`PointSweep`] (its nearest-point
/// searches and footprints), it makes every later deposit and gather a sparse product, which is what
/// the feed scheduler's iterations repeat.
pub(crate) struct SparseSweep {
    start: Vec<usize>,
    entries: Vec<(u32, Real)>,
}

impl SparseSweep {
    /// The stored operator of `sweep`, or `None` if it would hold more than `max_entries` entries
    /// (the caller keeps the sweep itself).
    pub(crate) fn new<M: RemovalModel + ?Sized>(
        sweep: &PointSweep<'_, M>,
        max_entries: usize,
    ) -> Option<SparseSweep> {
        let segments = sweep.segments();
        let cols: Vec<Vec<(u32, Real)>> = (0..segments)
            .into_par_iter()
            .map(|k| {
                let mut c = Vec::new();
                sweep.column(k, &mut c);
                c
            })
            .collect();
        let total: usize = cols.iter().map(Vec::len).sum();
        if total > max_entries || sweep.surface.len() > u32::MAX as usize {
            return None;
        }
        let mut start = Vec::with_capacity(segments + 1);
        let mut entries = Vec::with_capacity(total);
        for c in cols {
            start.push(entries.len());
            entries.extend(c);
        }
        start.push(entries.len());
        Some(SparseSweep { start, entries })
    }

    fn col(&self, k: usize) -> &[(u32, Real)] {
        &self.entries[self.start[k]..self.start[k + 1]]
    }
}

impl Sweep for SparseSweep {
    fn segments(&self) -> usize {
        self.start.len() - 1
    }

    fn deposit(&self, dt: &[Real], depth: &mut [Real]) {
        deposit_by_chunks(self.segments(), dt, depth, |k, d, part| {
            for &(i, v) in self.col(k) {
                part[i as usize] += d * v;
            }
        });
    }

    fn gather(&self, field: &[Real], out: &mut [Real]) {
        out.par_iter_mut().enumerate().for_each(|(k, o)| {
            *o = self
                .col(k)
                .iter()
                .map(|&(i, v)| v * field[i as usize])
                .sum();
        });
    }
}

/// The depth removed at each point of `surface` (e.g. the vertices of a mesh) by `model` along
/// `trajectory`, sub-stepped so that the TCP moves at most `resolution / 2` [m] per step (see
/// `PointSweep` for the contact). Segments are split among the rayon threads, each summing into its
/// own depth array.
///
/// # Errors
/// [`Error::Config`] for a non-positive `resolution` or a bad [`SimOptions::contact_gap`];
/// [`Error::InvalidInput`] when the depth overflows.
pub fn simulate_points<M: RemovalModel + ?Sized>(
    surface: &PointSurface,
    model: &M,
    trajectory: &TcpTrajectory,
    resolution: Real,
    options: &SimOptions,
) -> Result<Vec<Real>> {
    let sweep = PointSweep::new(surface, model, trajectory, resolution, options)?;
    let dt: Vec<Real> = trajectory.t().windows(2).map(|w| w[1] - w[0]).collect();
    let mut depth = vec![0.0; surface.len()];
    sweep.deposit(&dt, &mut depth);
    finite_depths(&depth, "point")?;
    Ok(depth)
}
