//! The removal of a planned motion: the surface of a plan ([`RemovalSurface`]: the vertices of a part
//! mesh, or a grid on the workpiece x-y plane around the contact points), the removal of each method's
//! executed trajectory on it ([`evaluate`]: FK of every joint sample, the sub-stepped simulation, the
//! uniformity over the region) and the feed along any tool path that removes a target
//! ([`schedule_on_path`]).
//!
//! Frames: a surface lives in its own frame (the workpiece frame), placed in the robot's base frame
//! by `base_from_surface`; the TCP poses from [`Robot::forward`] are mapped into it, and the tool
//! axis is the TCP frame's z axis (pointing from the tool into the part).

use rayon::prelude::*;
use serde::Serialize;

use super::metrics::{
    Passes, Region, Uniformity, UniformitySummary, plane_region, points_region, uniformity_plane,
    uniformity_points,
};
use super::model::RemovalModel;
use super::schedule::{
    Problem, Schedule, ScheduleOptions, Target, arc_lengths, check_schedule, iteration_step, solve,
    target_values,
};
use super::simulate::{DepthField, DepthMap, PlaneSweep, PointSweep, SimOptions, SparseSweep};
use super::surface::{PlaneGrid, PointSurface, TcpTrajectory};
use crate::error::{Error, Result};
use crate::math::{Pose, Real, Vec3};
use crate::mesh::Mesh;
use crate::path::Path;
use crate::robot::Robot;
use crate::toolpath::{Span, SpanKind};
use crate::trajectory::Samples;

/// At most this many points on a plan's removal surface (a 2000 x 2000 grid: 32 MB per depth
/// field). A resolution asking for more is an error naming `process.resolution_mm`.
pub const MAX_SURFACE_POINTS: usize = 4_000_000;

/// The feed scheduler on a point surface stores its operator when it has at most this many entries
/// (16 bytes each: 800 MB at most); beyond, it recomputes the footprints at every iteration.
pub const MAX_STORED_ENTRIES: usize = 50_000_000;

/// At most this many path samples for [`PathContacts::from_path`].
pub const MAX_PATH_SAMPLES: usize = 1_000_000;

/// The kind of a [`RemovalSurface`].
#[derive(Debug, Clone, PartialEq)]
pub enum SurfaceKind {
    /// A grid on the plane `z = 0` of the surface frame (normal `+z`).
    Grid(PlaneGrid),
    /// Points with normals and areas (the vertices of a mesh), with points along the surface's own
    /// edge that bound the uniformity region (empty: only uncovered points bound it).
    Points {
        /// The points.
        surface: PointSurface,
        /// Points along the surface's edge [m] (the mesh's boundary loops, sampled at the
        /// resolution).
        boundary: Vec<[Real; 3]>,
    },
}

/// The surface material is removed from in a plan, in its own frame, with its pose in the base frame
/// and the simulation's resolution.
#[derive(Debug, Clone, PartialEq)]
pub struct RemovalSurface {
    kind: SurfaceKind,
    base_from_surface: Pose,
    resolution: Real,
}

fn check_resolution(resolution: Real) -> Result<()> {
    if resolution.is_finite() && resolution > 0.0 {
        Ok(())
    } else {
        Err(Error::config(
            "process.resolution_mm",
            format!("must be positive and finite, got {}", resolution * 1e3),
        ))
    }
}

impl RemovalSurface {
    /// The vertices of `mesh` (workpiece frame, placed by `base_from_workpiece`): positions, the
    /// angle-weighted vertex normals, and as area a third of each adjacent triangle's (so the areas
    /// sum to the mesh's). The boundary loops, sampled every `resolution` [m] (the sub-step of the
    /// simulation is half of it), bound the uniformity region.
    ///
    /// # Errors
    /// [`Error::Config`] for a non-positive `resolution` or more than [`MAX_SURFACE_POINTS`]
    /// vertices.
    pub fn from_mesh(
        mesh: &Mesh,
        base_from_workpiece: &Pose,
        resolution: Real,
    ) -> Result<RemovalSurface> {
        check_resolution(resolution)?;
        let v = mesh.vertices();
        if v.len() > MAX_SURFACE_POINTS {
            return Err(Error::config(
                "process",
                format!(
                    "the mesh has {} vertices, more than the removal's limit of {MAX_SURFACE_POINTS}",
                    v.len()
                ),
            ));
        }
        let mut areas = vec![0.0; v.len()];
        for t in mesh.triangles() {
            let [a, b, c] = t.map(|k| v[k as usize]);
            let third = (b - a).cross(&(c - a)).norm() / 6.0;
            for k in t {
                areas[*k as usize] += third;
            }
        }
        let points: Vec<[Real; 3]> = v.iter().map(|p| [p.x, p.y, p.z]).collect();
        let normals: Vec<[Real; 3]> = mesh
            .vertex_normals()
            .iter()
            .map(|n| [n.x, n.y, n.z])
            .collect();
        // Degenerate vertices (no area, so no weight) may lack a normal: give them any unit one.
        let normals = normals
            .into_iter()
            .map(|n| {
                if n.iter().map(|x| x * x).sum::<Real>() > 1e-24 {
                    n
                } else {
                    [0.0, 0.0, 1.0]
                }
            })
            .collect();
        let surface = PointSurface::new(points, normals, Some(areas))?;
        let mut boundary = Vec::new();
        for lp in mesh.boundary_loops() {
            for (k, &a) in lp.iter().enumerate() {
                let b = lp[(k + 1) % lp.len()];
                let (pa, pb) = (v[a as usize], v[b as usize]);
                let n = (((pb - pa).norm() / resolution).ceil() as usize).clamp(1, 10_000);
                for i in 0..n {
                    let p = pa + (pb - pa) * (i as Real / n as Real);
                    boundary.push([p.x, p.y, p.z]);
                }
                if boundary.len() > MAX_SURFACE_POINTS {
                    return Err(Error::config(
                        "process.resolution_mm",
                        "the mesh's boundary at this resolution has too many points",
                    ));
                }
            }
        }
        Ok(RemovalSurface {
            kind: SurfaceKind::Points { surface, boundary },
            base_from_surface: *base_from_workpiece,
            resolution,
        })
    }

    /// A grid of spacing `resolution` [m] on the x-y plane of the surface frame (placed by
    /// `base_from_surface`) covering the `contacts` [m, surface frame] in x and y plus `margin` [m]
    /// (the tool's support radius, so that every footprint fits).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for no contact point; [`Error::NonFinite`] for a non-finite one;
    /// [`Error::Config`] naming `process.resolution_mm` for a bad resolution or a grid of more than
    /// [`MAX_SURFACE_POINTS`] points.
    pub fn plane_covering(
        base_from_surface: &Pose,
        contacts: &[[Real; 3]],
        margin: Real,
        resolution: Real,
    ) -> Result<RemovalSurface> {
        check_resolution(resolution)?;
        if contacts.is_empty() {
            return Err(Error::invalid(
                "process",
                "no contact point on the workpiece plane to place the removal grid around",
            ));
        }
        crate::error::check_finite("process contact points", contacts.as_flattened())?;
        let margin = margin.max(0.0);
        let (mut lo, mut hi) = ([Real::INFINITY; 2], [Real::NEG_INFINITY; 2]);
        for p in contacts {
            for d in 0..2 {
                lo[d] = lo[d].min(p[d]);
                hi[d] = hi[d].max(p[d]);
            }
        }
        // At least one spacing across, so that contacts on a line still get a grid.
        let x = [
            lo[0] - margin,
            (hi[0] + margin).max(lo[0] - margin + resolution),
        ];
        let y = [
            lo[1] - margin,
            (hi[1] + margin).max(lo[1] - margin + resolution),
        ];
        let count = |r: [Real; 2]| ((r[1] - r[0]) / resolution).floor() + 1.0;
        let points = count(x) * count(y);
        if points > MAX_SURFACE_POINTS as Real {
            return Err(Error::config(
                "process.resolution_mm",
                format!(
                    "a grid of {} mm over {:.1} x {:.1} mm would have {points:.0} points, more than \
                     {MAX_SURFACE_POINTS}; use a coarser resolution",
                    resolution * 1e3,
                    (x[1] - x[0]) * 1e3,
                    (y[1] - y[0]) * 1e3
                ),
            ));
        }
        let grid = PlaneGrid::new(x, y, resolution)?;
        Ok(RemovalSurface {
            kind: SurfaceKind::Grid(grid),
            base_from_surface: *base_from_surface,
            resolution,
        })
    }

    /// A surface of any points (e.g. a cylinder sampled at the resolution), with points along its
    /// edge bounding the region, placed by `base_from_surface`.
    ///
    /// # Errors
    /// [`Error::Config`] for a bad resolution or more than [`MAX_SURFACE_POINTS`] points.
    pub fn points(
        base_from_surface: &Pose,
        surface: PointSurface,
        boundary: Vec<[Real; 3]>,
        resolution: Real,
    ) -> Result<RemovalSurface> {
        check_resolution(resolution)?;
        if surface.len() > MAX_SURFACE_POINTS {
            return Err(Error::config(
                "process",
                format!(
                    "{} surface points exceed {MAX_SURFACE_POINTS}",
                    surface.len()
                ),
            ));
        }
        Ok(RemovalSurface {
            kind: SurfaceKind::Points { surface, boundary },
            base_from_surface: *base_from_surface,
            resolution,
        })
    }

    /// The surface's points and edge.
    pub fn kind(&self) -> &SurfaceKind {
        &self.kind
    }

    /// The surface frame in the base frame.
    pub fn base_from_surface(&self) -> &Pose {
        &self.base_from_surface
    }

    /// Grid spacing, or twice the largest sub-step on points [m].
    pub fn resolution(&self) -> Real {
        self.resolution
    }

    /// Number of surface points (grid points or vertices).
    pub fn len(&self) -> usize {
        match &self.kind {
            SurfaceKind::Grid(g) => g.len(),
            SurfaceKind::Points { surface, .. } => surface.len(),
        }
    }

    /// Never true once built.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The default uniformity region of a depth field on this surface: the covered points farther
    /// than `tool_radius` [m] from every uncovered point and from the surface's edge.
    pub fn region(&self, depth: &[Real], tool_radius: Real) -> Vec<bool> {
        match &self.kind {
            SurfaceKind::Grid(grid) => plane_region(
                &DepthMap {
                    grid: *grid,
                    depth: depth.to_vec(),
                },
                tool_radius,
            ),
            SurfaceKind::Points { surface, boundary } => {
                points_region(surface, depth, tool_radius, boundary)
            }
        }
    }

    /// Maps base-frame points and tool axes into the surface frame.
    fn to_surface(&self, p: &Vec3, axis: &Vec3) -> ([Real; 3], [Real; 3]) {
        let inv = self.base_from_surface.inverse();
        let q = inv * nalgebra::Point3::from(*p);
        let a = inv.rotation * axis;
        ([q.x, q.y, q.z], [a.x, a.y, a.z])
    }
}

/// The TCP of every joint sample in the frame of `surface`: time, position and tool axis (the TCP's
/// z axis), by [`Robot::forward`] on all cores.
///
/// # Errors
/// As [`TcpTrajectory::new`]: fewer than two samples, decreasing times, non-finite values.
pub fn tcp_trajectory(
    robot: &Robot,
    samples: &Samples,
    surface: &RemovalSurface,
) -> Result<TcpTrajectory> {
    let tcp: Vec<([Real; 3], [Real; 3])> = samples
        .q
        .par_iter()
        .map(|q| {
            let pose = robot.forward(q);
            surface.to_surface(&pose.translation.vector, &(pose.rotation * Vec3::z()))
        })
        .collect();
    let (position, axis) = tcp.into_iter().unzip();
    TcpTrajectory::new(samples.t.clone(), position, Some(axis))
}

/// Options of [`evaluate`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EvaluateOptions {
    /// Simulation options (the contact gap).
    pub sim: SimOptions,
    /// The raster's passes, for the ripple metric (plane grids only).
    pub passes: Option<Passes>,
}

/// The removal of one method's executed trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct MethodRemoval {
    /// Depth per surface point [m]: the heat map on a grid, per vertex on a mesh.
    pub depth: DepthField,
    /// The uniformity region (one entry per surface point).
    pub region: Vec<bool>,
    /// Uniformity over the region.
    pub uniformity: Uniformity,
    /// The summary for `summary.json`.
    pub summary: RemovalSummary,
}

/// `methods.<name>.removal` of `summary.json`: the uniformity with units in the keys, and what it was
/// computed on.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RemovalSummary {
    /// `"grid"` or `"mesh"` (points).
    pub surface: &'static str,
    /// Surface points.
    pub points: usize,
    /// Grid spacing or the points' resolution [mm].
    pub resolution_mm: Real,
    /// Trajectory samples simulated.
    pub samples: usize,
    /// Time with the tool on the part (sample intervals whose mid TCP is within the contact gap or
    /// below the surface's nearest point) [s]. Only on a grid; null on points.
    pub contact_s: Option<Real>,
    /// Largest depth anywhere [um].
    pub peak_um: Real,
    /// The uniformity over the region.
    #[serde(flatten)]
    pub uniformity: UniformitySummary,
    /// Against the feed schedule's target, when the experiment schedules the feed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub residual: Option<super::schedule::ExecutedResidual>,
}

/// The removal of the motion `samples` of `robot` on `surface` by `model`: FK of every sample, the
/// sub-stepped simulation (the TCP moves at most half the resolution per step) on all cores, and the
/// uniformity over the covered area minus the tool radius.
///
/// # Errors
/// As [`tcp_trajectory`], [`super::simulate_plane`] and [`super::simulate_points`].
pub fn evaluate<M: RemovalModel + ?Sized>(
    robot: &Robot,
    samples: &Samples,
    surface: &RemovalSurface,
    model: &M,
    options: &EvaluateOptions,
) -> Result<MethodRemoval> {
    let traj = tcp_trajectory(robot, samples, surface)?;
    evaluate_tcp(&traj, surface, model, options)
}

/// [`evaluate`] on TCP samples already in the surface frame.
///
/// # Errors
/// As [`super::simulate_plane`] and [`super::simulate_points`].
pub fn evaluate_tcp<M: RemovalModel + ?Sized>(
    traj: &TcpTrajectory,
    surface: &RemovalSurface,
    model: &M,
    options: &EvaluateOptions,
) -> Result<MethodRemoval> {
    let r = model.tool_radius();
    let (depth, region, uniformity, contact_s) = match &surface.kind {
        SurfaceKind::Grid(grid) => {
            let map = super::simulate_plane(grid, model, traj, &options.sim)?;
            let region = plane_region(&map, r);
            let u = uniformity_plane(&map, r, Region::Mask(&region), options.passes);
            let gap = options.sim.contact_gap;
            let contact: Real = (0..traj.len() - 1)
                .filter(|&k| {
                    let z = 0.5 * (traj.position()[k][2] + traj.position()[k + 1][2]);
                    z <= gap
                })
                .map(|k| traj.t()[k + 1] - traj.t()[k])
                .sum();
            (DepthField::Grid(map), region, u, Some(contact))
        }
        SurfaceKind::Points { surface: s, .. } => {
            let d = super::simulate_points(s, model, traj, surface.resolution, &options.sim)?;
            let region = surface.region(&d, r);
            let u = uniformity_points(s, &d, r, Region::Mask(&region));
            (DepthField::Points(d), region, u, None)
        }
    };
    let peak = depth.values().iter().copied().fold(0.0, Real::max);
    let summary = RemovalSummary {
        surface: match surface.kind {
            SurfaceKind::Grid(_) => "grid",
            SurfaceKind::Points { .. } => "mesh",
        },
        points: surface.len(),
        resolution_mm: surface.resolution * 1e3,
        samples: traj.len(),
        contact_s,
        peak_um: peak * 1e6,
        uniformity: uniformity.summary(),
        residual: None,
    };
    Ok(MethodRemoval {
        depth,
        region,
        uniformity,
        summary,
    })
}

/// The contact points along a tool path, in the surface frame: arc length, TCP position, tool axis
/// at each sample, and which segments between samples may touch (false on approach, departure and
/// link moves).
#[derive(Debug, Clone, PartialEq)]
pub struct PathContacts {
    /// Path parameter (arc length) of each sample [m], increasing.
    pub s: Vec<Real>,
    /// TCP positions [m].
    pub position: Vec<[Real; 3]>,
    /// Tool axes (unit, into the part).
    pub axis: Vec<[Real; 3]>,
    /// One per segment: whether it is in contact.
    pub in_contact: Vec<bool>,
}

impl PathContacts {
    /// Samples `path` every `spacing` [m] at most (and at its span ends), maps the TCP poses into the
    /// frame of `surface`, and marks the segments inside a [`SpanKind::Pass`] of `spans` as in
    /// contact (all of them without spans: a line, an arc, a raster on the plane).
    ///
    /// # Errors
    /// [`Error::Config`] naming `process.resolution_mm` for a non-positive spacing or more than
    /// [`MAX_PATH_SAMPLES`] samples; [`Error::InvalidInput`] for a path of zero length.
    pub fn from_path(
        path: &dyn Path,
        spans: Option<&[Span]>,
        surface: &RemovalSurface,
        spacing: Real,
    ) -> Result<PathContacts> {
        check_resolution(spacing)?;
        let length = path.length();
        if !(length.is_finite() && length > 0.0) {
            return Err(Error::invalid(
                "path",
                format!("has no length ({length} m) to schedule along"),
            ));
        }
        // Break points: every span end, so no segment straddles a pass and a link.
        let mut breaks = vec![0.0];
        if let Some(sp) = spans {
            breaks.extend(sp.iter().map(|x| x.end.clamp(0.0, length)));
        }
        breaks.push(length);
        breaks.sort_by(|a, b| a.total_cmp(b));
        breaks.dedup_by(|a, b| (*a - *b).abs() <= 1e-12);
        let total: Real = breaks
            .windows(2)
            .map(|w| ((w[1] - w[0]) / spacing).ceil())
            .sum();
        if total > MAX_PATH_SAMPLES as Real {
            return Err(Error::config(
                "process.resolution_mm",
                format!(
                    "{total:.0} path samples at {} mm exceed {MAX_PATH_SAMPLES}",
                    spacing * 1e3
                ),
            ));
        }
        let mut s = vec![0.0];
        for w in breaks.windows(2) {
            let n = (((w[1] - w[0]) / spacing).ceil() as usize).max(1);
            for i in 1..=n {
                s.push(w[0] + (w[1] - w[0]) * i as Real / n as Real);
            }
        }
        let (position, axis): (Vec<_>, Vec<_>) = s
            .par_iter()
            .map(|&x| {
                let p = path.sample(x).pose;
                surface.to_surface(&p.translation.vector, &(p.rotation * Vec3::z()))
            })
            .collect::<Vec<_>>()
            .into_iter()
            .unzip();
        let in_contact = s
            .windows(2)
            .map(|w| match spans {
                None => true,
                Some(sp) => {
                    let mid = 0.5 * (w[0] + w[1]);
                    let k = sp
                        .partition_point(|x| x.end <= mid)
                        .min(sp.len().saturating_sub(1));
                    sp.get(k)
                        .is_some_and(|x| matches!(x.kind, SpanKind::Pass(_)))
                }
            })
            .collect();
        PathContacts::new(s, position, axis, in_contact)
    }

    /// Contacts from their parts.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for fewer than two samples, lengths that differ or a decreasing `s`;
    /// [`Error::NonFinite`] for a non-finite value.
    pub fn new(
        s: Vec<Real>,
        position: Vec<[Real; 3]>,
        axis: Vec<[Real; 3]>,
        in_contact: Vec<bool>,
    ) -> Result<PathContacts> {
        // The trajectory's checks: at least two samples, equal lengths, s increasing, finite.
        TcpTrajectory::new(s.clone(), position.clone(), Some(axis.clone()))?;
        if in_contact.len() + 1 != s.len() {
            return Err(Error::invalid(
                "in_contact",
                format!(
                    "has {} segments, s has {} samples",
                    in_contact.len(),
                    s.len()
                ),
            ));
        }
        Ok(PathContacts {
            s,
            position,
            axis,
            in_contact,
        })
    }
}

/// A feed scheduled along a tool path on any surface, and what it achieves (the depth per grid
/// point or per vertex).
pub type PathSchedule = Schedule<DepthField>;

/// Schedules the feed along `contacts` on `surface` so that `model` removes `target` (uniform, or
/// a map with one value per surface point: grid index `j nx + i`, or vertex), within
/// `options.feed_bounds`, smoothed by `options.smoothness`, with `options.passes` passes. The node
/// dwells `tau = 1 / f` are linear in the removal (see [`super::schedule`]); segments not in contact
/// carry neither removal nor dwell.
///
/// # Errors
/// As [`super::schedule_feed`]: a feed-dependent model, bad bounds or smoothness, a target of the
/// wrong size, or a path that covers no part of the surface.
pub fn schedule_on_path<M: RemovalModel + ?Sized>(
    surface: &RemovalSurface,
    model: &M,
    contacts: &PathContacts,
    target: Target<'_>,
    options: &ScheduleOptions,
) -> Result<PathSchedule> {
    let tau_bounds = check_schedule(model, options)?;
    let (tgt, centre) = target_values(target, surface.len(), || match &surface.kind {
        SurfaceKind::Grid(g) => format!("{} grid points ({} x {})", g.len(), g.ny(), g.nx()),
        SurfaceKind::Points { surface, .. } => format!("{} points", surface.len()),
    })?;
    if !contacts.in_contact.iter().any(|&c| c) {
        return Err(Error::config(
            "path",
            "no segment of the path is in contact (no pass)",
        ));
    }
    // The sweep's own times do not matter to feed-independent models: arc length stands in.
    let (s_geo, len) = arc_lengths(&contacts.position);
    let traj = TcpTrajectory::new(
        s_geo,
        contacts.position.clone(),
        Some(contacts.axis.clone()),
    )?;
    let r = model.tool_radius();
    let region_of = |unit: &[Real]| surface.region(unit, r);
    let problem = Problem {
        len,
        active: contacts.in_contact.clone(),
        target: tgt,
        centre,
        tau_bounds,
        region_of: &region_of,
    };
    let step = iteration_step(model, surface.resolution);
    let solved = match &surface.kind {
        SurfaceKind::Grid(grid) => solve(
            PlaneSweep::new(grid, model, &traj, &options.sim)?.with_step(step),
            PlaneSweep::new(grid, model, &traj, &options.sim)?,
            contacts.s.clone(),
            problem,
            options,
        )?,
        SurfaceKind::Points { surface: pts, .. } => {
            let coarse = PointSweep::new(pts, model, &traj, surface.resolution, &options.sim)?
                .with_step(step);
            let exact = PointSweep::new(pts, model, &traj, surface.resolution, &options.sim)?;
            // The iterations repeat the same operator: stored once, each is a sparse product
            // instead of the nearest-point searches and footprints again.
            match SparseSweep::new(&coarse, MAX_STORED_ENTRIES) {
                Some(stored) => solve(stored, exact, contacts.s.clone(), problem, options)?,
                None => solve(coarse, exact, contacts.s.clone(), problem, options)?,
            }
        }
    };
    Ok(solved.map_depth(|depth| match &surface.kind {
        SurfaceKind::Grid(grid) => DepthField::Grid(DepthMap { grid: *grid, depth }),
        SurfaceKind::Points { .. } => DepthField::Points(depth),
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::process::model::Tool;
    use crate::process::simulate::Sweep;

    /// The stored operator deposits and gathers what the sweep it was built from does.
    #[test]
    fn the_stored_operator_is_the_point_sweep() {
        let (h, n) = (2e-4, 60);
        let mut pts = Vec::new();
        for j in 0..n {
            for i in 0..n {
                let (x, y) = (i as Real * h, j as Real * h);
                // A gentle bump, so the normals vary.
                pts.push([x, y, 1e-4 * (x * 300.0).sin()]);
            }
        }
        let normals: Vec<[Real; 3]> = pts
            .iter()
            .map(|p| [-0.03 * (p[0] * 300.0).cos(), 0.0, 1.0])
            .collect();
        let surface = PointSurface::new(pts, normals, None).unwrap();
        let tool = Tool::gaussian(1e-3, 1e-6).unwrap();
        let m = 40;
        let t: Vec<Real> = (0..m).map(|k| k as Real * 0.1).collect();
        let p: Vec<[Real; 3]> = (0..m)
            .map(|k| {
                let x = 0.002 + 0.008 * k as Real / (m - 1) as Real;
                [
                    x,
                    0.006 + 0.002 * (k as Real * 0.3).sin(),
                    1e-4 * (x * 300.0).sin(),
                ]
            })
            .collect();
        let traj = TcpTrajectory::new(t, p, None).unwrap();
        let sweep = PointSweep::new(&surface, &tool, &traj, 2e-4, &SimOptions::default()).unwrap();
        let stored = SparseSweep::new(&sweep, usize::MAX).unwrap();
        assert!(SparseSweep::new(&sweep, 10).is_none());
        let dt: Vec<Real> = (0..m - 1)
            .map(|k| 0.05 + 0.01 * (k as Real).cos())
            .collect();
        let (mut a, mut b) = (vec![0.0; surface.len()], vec![0.0; surface.len()]);
        sweep.deposit(&dt, &mut a);
        stored.deposit(&dt, &mut b);
        let peak = a.iter().copied().fold(0.0, Real::max);
        assert!(peak > 0.0);
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() <= 1e-12 * peak);
        }
        let field: Vec<Real> = (0..surface.len())
            .map(|k| (k as Real * 0.01).cos())
            .collect();
        let (mut ga, mut gb) = (vec![0.0; m - 1], vec![0.0; m - 1]);
        sweep.gather(&field, &mut ga);
        stored.gather(&field, &mut gb);
        for (x, y) in ga.iter().zip(&gb) {
            assert!((x - y).abs() <= 1e-12 * x.abs().max(1e-30), "{x} {y}");
        }
    }
}
