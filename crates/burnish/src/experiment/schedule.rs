//! Feed scheduling in the experiment (`[process] target = "uniform"` with `depth_um`, or
//! `target_file`): the feed along the planned path that makes the removal match the target
//! ([`crate::process::schedule_on_path`]), then the limit-aware timing again with that feed as the
//! upper bound of the TCP speed ([`crate::timing::topp::CartesianTiming::retimed`]), so that every
//! joint limit still holds and the places where the robot cannot follow the schedule are reported as
//! slowdowns. The new timing is the experiment's timing: nodes, methods, exports and report all run
//! on it, and each method's removal is measured against the same target ([`ExecutedResidual`]).

use std::path::Path as FsPath;

use serde::Serialize;

use super::config::{ProcessSetup, ScheduleRequest};
use crate::error::{Error, Result};
use crate::math::{Pose, Real};
use crate::path::Path;
use crate::process::config::ScheduleTarget;
use crate::process::plan::PathContacts;
use crate::process::{
    ExecutedResidual, FeedProfile, RemovalModel, RemovalSurface, ResidualSummary, ScheduleOptions,
    SimOptions, SurfaceKind, Target, schedule_on_path,
};
use crate::toolpath::Span;

/// Path samples used to place the removal grid of a helix, line or arc job.
const PLANE_PROBE_SAMPLES: usize = 2001;
/// Largest target file read [bytes].
const MAX_TARGET_FILE_BYTES: u64 = 256 << 20;

/// The schedule the experiment's timing follows, and what it is measured against.
#[derive(Debug, Clone)]
pub struct FeedSchedule {
    /// The surface the removal is computed on (the methods' removal uses it too).
    pub surface: RemovalSurface,
    /// The target depth per surface point [m] (an error map as given, before its free offset).
    pub target: Vec<Real>,
    /// Whether the target is matched up to a constant (an error map).
    pub up_to_constant: bool,
    /// The fit region of the schedule (one entry per surface point).
    pub region: Vec<bool>,
    /// The scheduled feed along the path: the TCP speed cap of the timing.
    pub profile: FeedProfile,
    /// Arc length [m] and scheduled feed [m/s] at each schedule node.
    pub nodes: Vec<[Real; 2]>,
    /// The plan's report: the summary's `schedule`.
    pub summary: ScheduleSummary,
}

/// `schedule` in `summary.json`: the target, the scheduler's prediction on the planned path, and the
/// timing that follows it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScheduleSummary {
    /// `"uniform"`, or the target file as given.
    pub target: String,
    /// Feed bounds of the scheduler [mm/s].
    pub feed_bounds_mm_s: [Real; 2],
    /// Smoothness weight [-].
    pub smoothness: Real,
    /// Scheduler nodes along the path.
    pub nodes: usize,
    /// Their spacing along the path [mm].
    pub node_spacing_mm: Real,
    /// The scheduler's own prediction on the planned path (before: the best constant feed; after:
    /// the scheduled feed, each pass).
    pub planned: ResidualSummary,
    /// Duration of the limit-aware timing without the schedule [s].
    pub unscheduled_duration_s: Real,
    /// Duration of the timing that follows the schedule [s].
    pub scheduled_duration_s: Real,
}

impl FeedSchedule {
    /// The residual of a method's executed removal (`depth` per surface point [m]) against this
    /// schedule's target over its region.
    pub fn residual_of(&self, depth: &[Real]) -> ExecutedResidual {
        ExecutedResidual::of(
            depth,
            &self.target,
            &self.region,
            self.up_to_constant,
            self.summary.planned.target_rms_um * 1e-6,
        )
    }
}

/// The removal surface of a job: the mesh's vertices, or a grid on the workpiece x-y plane around
/// the path's samples that touch it.
///
/// # Errors
/// [`Error::InvalidInput`] naming `process` when no sample of a helix, line or arc comes within the
/// contact gap of the workpiece plane; the surfaces' own errors.
pub fn job_surface(
    path: &dyn Path,
    mesh: Option<(&crate::mesh::Mesh, &Pose)>,
    process: &ProcessSetup,
) -> Result<RemovalSurface> {
    if let Some((m, frame)) = mesh {
        return RemovalSurface::from_mesh(m, frame, process.resolution);
    }
    let length = path.length();
    let tcp = (0..PLANE_PROBE_SAMPLES).map(|k| {
        let s = length * k as Real / (PLANE_PROBE_SAMPLES - 1) as Real;
        path.sample(s).pose.translation.vector
    });
    plane_around(tcp, process, path)
}

/// The grid on the workpiece x-y plane around the TCP positions `tcp` [m, base frame] that come
/// within the contact gap of it, plus the tool's support radius.
///
/// # Errors
/// [`Error::InvalidInput`] naming `process` when none does; the grid's own errors.
pub(crate) fn plane_around(
    tcp: impl Iterator<Item = crate::math::Vec3>,
    process: &ProcessSetup,
    path: &dyn Path,
) -> Result<RemovalSurface> {
    let inv = process.base_from_workpiece.inverse();
    let gap = SimOptions::default().contact_gap;
    let contacts: Vec<[Real; 3]> = tcp
        .map(|p| inv * nalgebra::Point3::from(p))
        .filter(|p| p.z <= gap)
        .map(|p| [p.x, p.y, p.z])
        .collect();
    if contacts.is_empty() {
        return Err(Error::invalid(
            "process",
            format!(
                "no point of the {} comes within {} mm of the workpiece x-y plane, the part surface \
                 of a helix, line or arc job: place the path on it (z = 0 in the workpiece frame)",
                path.describe(),
                gap * 1e3
            ),
        ));
    }
    RemovalSurface::plane_covering(
        &process.base_from_workpiece,
        &contacts,
        process.tool.support_radius(),
        process.resolution,
    )
}

/// Schedules the feed along `path` (its pass `spans`, if any) over `surface` for `request`; a relative
/// `target_file` is read from `base_dir`. The durations in the summary are left at 0: the caller
/// fills them in once it has timed the path with and without the schedule.
///
/// # Errors
/// A target file that cannot be read or does not fit the surface; the scheduler's errors (keys
/// named under `process.`).
pub(crate) fn schedule(
    path: &dyn Path,
    spans: Option<&[Span]>,
    surface: RemovalSurface,
    process: &ProcessSetup,
    request: &ScheduleRequest,
    base_dir: Option<&FsPath>,
) -> Result<FeedSchedule> {
    let tool = &process.tool;
    // A node every quarter tool radius (half a sigma for the Gaussian): the removal cannot resolve a
    // finer feed change, and the scheduler's cost grows with the nodes.
    let spacing = (tool.tool_radius() / 4.0).max(surface.resolution());
    let contacts = PathContacts::from_path(path, spans, &surface, spacing)?;
    let (target, up_to_constant, name) = match &request.target {
        ScheduleTarget::Uniform(d) => (vec![*d; surface.len()], false, "uniform".to_string()),
        ScheduleTarget::File(f) => {
            let full = match base_dir {
                Some(dir) if f.is_relative() => dir.join(f),
                _ => f.clone(),
            };
            let map = read_target(&full, &surface)
                .map_err(|e| e.within(format!("process.target_file {}", full.display())))?;
            (map, true, f.display().to_string())
        }
    };
    let mut options = ScheduleOptions::new(request.feed_bounds);
    if let Some(m) = request.smoothness {
        options.smoothness = m;
    }
    options.passes = request.passes;
    let t = match &request.target {
        ScheduleTarget::Uniform(d) => Target::Uniform(*d),
        ScheduleTarget::File(_) => Target::Map {
            depth: &target,
            up_to_constant: true,
        },
    };
    let solved = schedule_on_path(&surface, tool, &contacts, t, &options).map_err(|e| match e {
        Error::Config { key, reason } if !key.starts_with("process") && key != "path" => {
            Error::Config {
                key: format!("process.{key}"),
                reason,
            }
        }
        e => e,
    })?;
    let planned = solved.summary(Some(&contacts.in_contact));
    let nodes: Vec<[Real; 2]> = contacts
        .s
        .iter()
        .zip(&solved.feed)
        .map(|(&s, &f)| [s, f])
        .collect();
    let summary = ScheduleSummary {
        target: name,
        feed_bounds_mm_s: request.feed_bounds.map(|v| v * 1e3),
        smoothness: options.smoothness,
        nodes: nodes.len(),
        node_spacing_mm: spacing * 1e3,
        planned,
        unscheduled_duration_s: 0.0,
        scheduled_duration_s: 0.0,
    };
    Ok(FeedSchedule {
        surface,
        target,
        up_to_constant,
        region: solved.region,
        profile: solved.profile,
        nodes,
        summary,
    })
}

/// A measured error map from a JSON file: `{"depth_um": [[nx values] x ny]}` on the removal grid,
/// `{"depth_um": [one per vertex]}` on a mesh, or, on either, a map on its own grid in the workpiece
/// x-y plane, `{"x_mm": [...], "y_mm": [...], "depth_um": [[nx] x ny]}` (axes increasing), sampled
/// bilinearly at each surface point (clamped to the map's edge outside it). Returns metres.
fn read_target(file: &FsPath, surface: &RemovalSurface) -> Result<Vec<Real>> {
    #[derive(serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct TargetFile {
        #[serde(default)]
        x_mm: Option<Vec<Real>>,
        #[serde(default)]
        y_mm: Option<Vec<Real>>,
        depth_um: serde_json::Value,
    }
    let size = std::fs::metadata(file)
        .map_err(|e| Error::io("reading the target file", &e))?
        .len();
    if size > MAX_TARGET_FILE_BYTES {
        return Err(Error::invalid(
            "target_file",
            format!("is {size} bytes, more than {MAX_TARGET_FILE_BYTES}"),
        ));
    }
    let text =
        std::fs::read_to_string(file).map_err(|e| Error::io("reading the target file", &e))?;
    let parsed: TargetFile = serde_json::from_str(&text).map_err(|e| {
        Error::invalid(
            "target_file",
            format!(
                "not a target map: {}",
                crate::error::plain_serde_message(&e.to_string(), "an object")
            ),
        )
    })?;
    let rows_of = |v: &serde_json::Value| -> Result<Vec<Vec<Real>>> {
        serde_json::from_value::<Vec<Vec<Real>>>(v.clone()).map_err(|e| {
            Error::invalid(
                "depth_um",
                format!("must be rows of numbers [[nx] x ny]: {e}"),
            )
        })
    };
    let um = match (&parsed.x_mm, &parsed.y_mm) {
        (Some(x), Some(y)) => {
            let rows = rows_of(&parsed.depth_um)?;
            let map = AxisMap::new(x, y, rows)?;
            match surface.kind() {
                SurfaceKind::Grid(g) => (0..g.ny())
                    .flat_map(|j| (0..g.nx()).map(move |i| (i, j)))
                    .map(|(i, j)| map.at(g.x(i) * 1e3, g.y(j) * 1e3))
                    .collect(),
                SurfaceKind::Points { surface: pts, .. } => pts
                    .points()
                    .iter()
                    .map(|p| map.at(p[0] * 1e3, p[1] * 1e3))
                    .collect(),
            }
        }
        (None, None) => match surface.kind() {
            SurfaceKind::Grid(g) => {
                let rows = rows_of(&parsed.depth_um)?;
                if rows.len() != g.ny() || rows.iter().any(|r| r.len() != g.nx()) {
                    return Err(Error::invalid(
                        "depth_um",
                        format!(
                            "must be {} rows of {} values (the removal grid, y then x), got {} rows; \
                             or give x_mm and y_mm for a map on its own grid",
                            g.ny(),
                            g.nx(),
                            rows.len()
                        ),
                    ));
                }
                rows.concat()
            }
            SurfaceKind::Points { surface: pts, .. } => {
                let v: Vec<Real> =
                    serde_json::from_value(parsed.depth_um.clone()).map_err(|e| {
                        Error::invalid(
                            "depth_um",
                            format!(
                                "on a mesh must be one number per vertex ({}), or give x_mm and \
                                 y_mm for a map on a grid: {e}",
                                pts.len()
                            ),
                        )
                    })?;
                if v.len() != pts.len() {
                    return Err(Error::invalid(
                        "depth_um",
                        format!(
                            "has {} values, the mesh has {} vertices",
                            v.len(),
                            pts.len()
                        ),
                    ));
                }
                v
            }
        },
        _ => {
            return Err(Error::invalid(
                "target_file",
                "give both x_mm and y_mm, or neither",
            ));
        }
    };
    crate::error::check_finite("depth_um", &um)?;
    Ok(um.into_iter().map(|v| v * 1e-6).collect())
}

/// A map on its own rectilinear grid, sampled bilinearly.
struct AxisMap<'a> {
    x: &'a [Real],
    y: &'a [Real],
    v: Vec<Vec<Real>>,
}

impl<'a> AxisMap<'a> {
    fn new(x: &'a [Real], y: &'a [Real], v: Vec<Vec<Real>>) -> Result<AxisMap<'a>> {
        for (key, a) in [("x_mm", x), ("y_mm", y)] {
            if a.len() < 2 {
                return Err(Error::invalid(key, "needs at least two values"));
            }
            if let Some(k) = a
                .windows(2)
                .position(|w| !(w[0].is_finite() && w[1].is_finite() && w[1] > w[0]))
            {
                return Err(Error::invalid(
                    format!("{key}[{}]", k + 1),
                    format!(
                        "the axis must be finite and increasing, got {} after {}",
                        a[k + 1],
                        a[k]
                    ),
                ));
            }
        }
        if v.len() != y.len() || v.iter().any(|r| r.len() != x.len()) {
            return Err(Error::invalid(
                "depth_um",
                format!(
                    "must be {} rows (y_mm) of {} values (x_mm), got {} rows",
                    y.len(),
                    x.len(),
                    v.len()
                ),
            ));
        }
        Ok(AxisMap { x, y, v })
    }

    fn at(&self, x: Real, y: Real) -> Real {
        let cell = |a: &[Real], t: Real| -> (usize, Real) {
            let t = t.clamp(a[0], a[a.len() - 1]);
            let i = a.partition_point(|&v| v <= t).clamp(1, a.len() - 1) - 1;
            (i, (t - a[i]) / (a[i + 1] - a[i]))
        };
        let (i, u) = cell(self.x, x);
        let (j, w) = cell(self.y, y);
        let r0 = self.v[j][i] * (1.0 - u) + self.v[j][i + 1] * u;
        let r1 = self.v[j + 1][i] * (1.0 - u) + self.v[j + 1][i + 1] * u;
        r0 * (1.0 - w) + r1 * w
    }
}
