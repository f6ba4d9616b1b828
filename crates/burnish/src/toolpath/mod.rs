//! Tool paths on meshes (issue 11): planners lay passes of contact points on a [`Mesh`]
//! ([`planners`]), each pass becomes a smooth curve parametrised by TCP arc length ([`curve`]), the
//! passes are ordered to shorten travel and joined by approach, departure and link moves into one
//! [`crate::path::Path`] ([`path::ToolPath`]) with its time law ([`path::FeedTiming`]), and the spin
//! about the tool axis can be chosen by dynamic programming over (spin x IK branch) ([`spin`]).
//!
//! The whole job from one parameter set: [`ToolpathRequest`] (serde, mm and degrees in the keys, as
//! in files and flags) -> [`plan`] -> [`Toolpath`] (passes, curves, measurements, CSV rows).
//!
//! ```
//! use burnish::mesh::{Mesh, MeshOptions};
//! use burnish::toolpath::{ToolpathRequest, plan};
//! // A 100 x 60 mm plate of two triangles, rastered at 10 mm.
//! let v = [[0.0, 0.0, 0.0], [100.0, 0.0, 0.0], [100.0, 60.0, 0.0], [0.0, 60.0, 0.0]];
//! let mesh = Mesh::from_triangles("plate", &v, &[[0, 1, 2], [0, 2, 3]], &MeshOptions::default())?;
//! let mut request = ToolpathRequest::default();
//! request.planner.line_spacing_mm = 10.0;
//! let job = plan(&mesh, &request)?;
//! assert_eq!(job.passes.len(), 6);
//! assert!(job.fidelity.max_mesh_distance_m < 1e-5);
//! # Ok::<(), burnish::Error>(())
//! ```

pub mod curve;
pub mod params;
pub mod path;
pub mod planners;
pub mod spin;

use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::math::{Pose, Real, Vec3};
use crate::mesh::Mesh;
use crate::path::ToolAngles;

pub use curve::PassCurve;
pub use params::{PlannerKind, PlannerParams, Spacing, Spin, ToolParams};
pub use path::{
    FeedTiming, Joining, PassSegment, Span, SpanKind, SpinLaw, StraightSegment, ToolPath,
};
pub use planners::{ContactPoint, NO_TRIANGLE, Pass, plan_passes};

/// Everything a tool path needs besides the mesh: planner and tool parameters.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ToolpathRequest {
    /// Planner parameters.
    #[serde(flatten)]
    pub planner: PlannerParams,
    /// Tool parameters (`[tool]` in experiment files).
    #[serde(skip)]
    pub tool: ToolParams,
}

/// How faithful the smooth passes are to the mesh, measured on a dense grid along every pass
/// (issue 11, item 4).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Fidelity {
    /// Largest distance of a contact point of the smooth curve (TCP minus standoff) from the mesh [m].
    pub max_mesh_distance_m: Real,
    /// Largest angle between the tool axis before lead and tilt and the mesh normal at the closest
    /// point [rad].
    pub max_normal_angle_rad: Real,
    /// Largest `| |dq/ds| - 1 |` of the pass curves: how far `s` is from the TCP arc length [-].
    pub max_speed_error: Real,
    /// Number of points measured.
    pub samples: usize,
}

/// A planned job: ordered passes, their curves, the measurements.
#[derive(Debug)]
pub struct Toolpath {
    /// The passes in the order of travel.
    pub passes: Vec<Pass>,
    /// Each pass's smooth curve (same order).
    pub curves: Vec<PassCurve>,
    /// The measurements of the curves against the mesh.
    pub fidelity: Fidelity,
    /// Travel between passes (end to next start, straight) before and after ordering [m].
    pub travel_m: (Real, Real),
    /// The request.
    pub request: ToolpathRequest,
}

/// One CSV row: a node of a pass (issue 11 item 6: `pass,s_m,x_m,y_m,z_m,nx,ny,nz,qw,qx,qy,qz`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Row {
    /// Pass number (0-based, in the order of travel).
    pub pass: usize,
    /// Arc length along the pass [m].
    pub s_m: Real,
    /// Contact point [m].
    pub x_m: Real,
    /// Contact point [m].
    pub y_m: Real,
    /// Contact point [m].
    pub z_m: Real,
    /// Outward unit normal.
    pub nx: Real,
    /// Outward unit normal.
    pub ny: Real,
    /// Outward unit normal.
    pub nz: Real,
    /// Tool orientation (x along the travel, then lead and tilt), unit quaternion.
    pub qw: Real,
    /// Quaternion x.
    pub qx: Real,
    /// Quaternion y.
    pub qy: Real,
    /// Quaternion z.
    pub qz: Real,
}

/// Orders passes to shorten the straight travel between one's end and the next one's start: greedy
/// nearest neighbour from the first pass, open passes allowed to run either way; kept only when
/// shorter than the planner's own order (a raster's snake is usually already best). Returns the
/// travel before and after [m].
///
/// # Errors
/// As [`Pass::reverse`].
pub fn order_passes(mesh: &Mesh, passes: &mut Vec<Pass>) -> Result<(Real, Real)> {
    let travel = |ps: &[Pass]| -> Real {
        ps.windows(2)
            .map(|w| (w[1].points[0].p - w[0].points[w[0].points.len() - 1].p).norm())
            .sum()
    };
    let before = travel(passes);
    if passes.len() < 3 {
        return Ok((before, before));
    }
    let mut left: Vec<Pass> = passes.clone();
    let mut out = vec![left.remove(0)];
    while !left.is_empty() {
        let end = out[out.len() - 1].points[out[out.len() - 1].points.len() - 1].p;
        let mut best = (Real::INFINITY, 0, false);
        for (i, p) in left.iter().enumerate() {
            let d0 = (p.points[0].p - end).norm();
            if d0 < best.0 {
                best = (d0, i, false);
            }
            let d1 = (p.points[p.points.len() - 1].p - end).norm();
            if !p.closed && d1 < best.0 {
                best = (d1, i, true);
            }
        }
        let mut p = left.remove(best.1);
        if best.2 {
            p.reverse(mesh)?;
        }
        out.push(p);
    }
    let after = travel(&out);
    if after < before {
        *passes = out;
        Ok((before, after))
    } else {
        Ok((before, before))
    }
}

/// Largest accepted `| |dq/ds| - 1 |` of a pass curve [-]: beyond it the points jump about (a planner
/// that left the surface) and `s` is no longer the arc length the time laws assume.
pub const MAX_SPEED_ERROR: Real = 0.01;

/// Points measured per node interval of a pass curve.
pub const FIDELITY_SAMPLES_PER_INTERVAL: usize = 4;

/// Measures the curves against the mesh (see [`Fidelity`]).
pub fn measure(mesh: &Mesh, curves: &[PassCurve], standoff: Real) -> Fidelity {
    let mut f = Fidelity::default();
    for c in curves {
        f.max_speed_error = f.max_speed_error.max(c.speed_error());
        let n = (c.length() / 2e-4).ceil().max(2.0) as usize;
        let steps = n.min(100_000);
        for k in 0..=steps {
            let s = c.length() * k as Real / steps as Real;
            let jet = c.jet(s);
            let normal = jet.n[0].normalize();
            let contact = jet.p[0] - normal * standoff;
            if let Some(q) = mesh.closest_point(&contact) {
                f.max_mesh_distance_m = f.max_mesh_distance_m.max(q.distance);
                let angle = normal.dot(&q.normal).clamp(-1.0, 1.0).acos();
                f.max_normal_angle_rad = f.max_normal_angle_rad.max(angle);
            }
            f.samples += 1;
        }
    }
    f
}

/// Plans a whole job on a mesh: passes, order, curves, measurements.
///
/// # Errors
/// [`crate::Error::Mesh`] for a mesh whose triangles are not wound consistently (the slices chain
/// head to tail, and the vertex normals are sums, only on a consistent one: a flipped triangle cut
/// the passes there, many made NaN); the errors of [`plan_passes`], [`ToolParams::check`] and
/// [`PassCurve::fit`].
pub fn plan(mesh: &Mesh, request: &ToolpathRequest) -> Result<Toolpath> {
    request.tool.check()?;
    let bad = mesh.defects().inconsistent_edges;
    if bad > 0 {
        return Err(crate::Error::mesh(
            mesh.name(),
            "winding",
            format!(
                "{bad} edge(s) join triangles wound in opposite directions (their normals \
                 disagree), so passes and tool axes would break there; load it with \
                 fix_winding to orient the faces coherently (`burnish toolpath --fix-winding`, \
                 `fix_winding = true` in the experiment's mesh path, `fix_winding=True` in \
                 Python)"
            ),
        ));
    }
    let mut passes = plan_passes(mesh, &request.planner)?;
    let travel = order_passes(mesh, &mut passes)?;
    let standoff = request.tool.standoff_mm * 1e-3;
    let curves = passes
        .iter()
        .map(|p| PassCurve::fit(&p.points, standoff))
        .collect::<Result<Vec<_>>>()?;
    for (i, c) in curves.iter().enumerate() {
        if !(c.speed_error() <= MAX_SPEED_ERROR) {
            return Err(crate::Error::mesh(
                mesh.name(),
                format!("pass {i}"),
                format!(
                    "the contact points do not make a smooth pass (the parameter is off the arc length by {:.1} %, more than {} %): the {} planner leaves the surface or folds back here",
                    c.speed_error() * 100.0,
                    MAX_SPEED_ERROR * 100.0,
                    request.planner.planner.name()
                ),
            ));
        }
    }
    let fidelity = measure(mesh, &curves, standoff);
    Ok(Toolpath {
        passes,
        curves,
        fidelity,
        travel_m: travel,
        request: request.clone(),
    })
}

impl Toolpath {
    /// The lead-tilt rotation of the request.
    ///
    /// # Errors
    /// [`crate::Error::Config`] for angles out of range.
    pub fn angles(&self) -> Result<nalgebra::Matrix3<Real>> {
        Ok(
            ToolAngles::from_degrees(self.request.tool.lead_deg, self.request.tool.tilt_deg)?
                .rotation(),
        )
    }

    /// The CSV rows: every node of every pass curve (the contact points), tool x along the travel.
    ///
    /// # Errors
    /// As [`Toolpath::angles`].
    pub fn rows(&self) -> Result<Vec<Row>> {
        let angles = self.angles()?;
        let standoff = self.request.tool.standoff_mm * 1e-3;
        let mut rows = Vec::new();
        for (i, c) in self.curves.iter().enumerate() {
            for &s in c.node_times() {
                let jet = c.jet(s);
                let n = jet.n[0].normalize();
                let p = jet.p[0] - n * standoff;
                let q = crate::path::frames::tool_frame(&jet, &angles)
                    .map_or(nalgebra::UnitQuaternion::identity(), |f| f.rotation);
                rows.push(Row {
                    pass: i,
                    s_m: s,
                    x_m: p.x,
                    y_m: p.y,
                    z_m: p.z,
                    nx: n.x,
                    ny: n.y,
                    nz: n.z,
                    qw: q.w,
                    qx: q.i,
                    qy: q.j,
                    qz: q.k,
                });
            }
        }
        Ok(rows)
    }

    /// The composite path (fixed spin, or the given spin laws per pass) in the base frame.
    ///
    /// # Errors
    /// As [`ToolPath::new`]; [`crate::Error::InvalidInput`] when `spins` does not have one law per
    /// pass.
    pub fn path(
        &self,
        base_from_workpiece: Pose,
        spins: Option<Vec<Box<dyn SpinLaw>>>,
    ) -> Result<ToolPath> {
        let angles = self.angles()?;
        let tool = &self.request.tool;
        let mut spins = spins.map(|v| v.into_iter().map(Some).collect::<Vec<_>>());
        if let Some(s) = &spins
            && s.len() != self.curves.len()
        {
            return Err(crate::Error::invalid(
                "spins",
                format!("{} spin laws for {} passes", s.len(), self.curves.len()),
            ));
        }
        let segments = self
            .curves
            .iter()
            .enumerate()
            .map(|(i, c)| PassSegment {
                curve: c.clone(),
                angles,
                spin: spins.as_mut().and_then(|s| s[i].take()),
            })
            .collect();
        let approach = tool.approach_mm * 1e-3;
        let top = self
            .curves
            .iter()
            .flat_map(|c| {
                [0.0, c.length()].map(|s| {
                    let j = c.jet(s);
                    (j.p[0] + j.n[0].normalize() * approach).z
                })
            })
            .fold(Real::NEG_INFINITY, Real::max);
        let joining = Joining {
            approach,
            safe_z: top + tool.clearance_mm * 1e-3,
        };
        ToolPath::new(base_from_workpiece, segments, &joining)
    }

    /// The feed law of the request on a path built by [`Toolpath::path`].
    ///
    /// # Errors
    /// As [`FeedTiming::new`].
    pub fn timing(&self, path: &ToolPath) -> Result<FeedTiming> {
        let t = &self.request.tool;
        FeedTiming::new(
            path,
            t.speed_mm_s * 1e-3,
            t.link_speed_mm_s * 1e-3,
            t.blend_time_s,
        )
    }

    /// Total length of the pass curves [m].
    pub fn pass_length(&self) -> Real {
        self.curves.iter().map(|c| c.length()).sum()
    }
}

/// What `toolpath.json` holds besides the rows: the request, the mesh statistics, the counts and
/// the measurements.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ToolpathSummary {
    /// Planner parameters.
    pub planner: PlannerParams,
    /// Tool parameters.
    pub tool: ToolParams,
    /// Mesh statistics and defects.
    pub mesh: crate::mesh::MeshStats,
    /// Number of passes.
    pub passes: usize,
    /// Number of contact points.
    pub points: usize,
    /// Total length of the pass curves [m].
    pub pass_length_m: Real,
    /// Straight travel between passes in the planner's order and after ordering [m].
    pub travel_before_m: Real,
    /// After ordering [m].
    pub travel_after_m: Real,
    /// The smooth passes against the mesh.
    pub fidelity: Fidelity,
}

impl Toolpath {
    /// The summary of this job on `mesh`.
    pub fn summary(&self, mesh: &Mesh) -> ToolpathSummary {
        ToolpathSummary {
            planner: self.request.planner.clone(),
            tool: self.request.tool.clone(),
            mesh: mesh.stats(),
            passes: self.passes.len(),
            points: self.curves.iter().map(|c| c.node_times().len()).sum(),
            pass_length_m: self.pass_length(),
            travel_before_m: self.travel_m.0,
            travel_after_m: self.travel_m.1,
            fidelity: self.fidelity,
        }
    }
}

/// The `[path] type = "mesh"` section of an experiment file as the library reads it (the lead wires
/// it into the CLI's config): the file, its units and placement, and the planner's keys flattened.
///
/// ```
/// let spec: burnish::toolpath::MeshPathSpec = toml::from_str(
///     "file = \"panel.stl\"\nunits = \"mm\"\nplanner = \"boundary\"\noffset_mm = 10.0\ncount = 3",
/// ).unwrap();
/// assert_eq!(spec.planner.count, 3);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshPathSpec {
    /// The mesh file (relative paths are the caller's to resolve).
    pub file: std::path::PathBuf,
    /// Units of the file (default mm).
    #[serde(default)]
    pub units: crate::mesh::Units,
    /// The part's frame in the workpiece frame: translation [mm] (default zero).
    #[serde(default)]
    pub part_xyz_mm: [Real; 3],
    /// The part's frame in the workpiece frame: roll, pitch, yaw [deg] (default zero).
    #[serde(default)]
    pub part_rpy_deg: [Real; 3],
    /// Wind the faces of each piece coherently on loading (default false; see
    /// [`crate::mesh::MeshOptions::fix_winding`]).
    #[serde(default)]
    pub fix_winding: bool,
    /// Planner parameters.
    #[serde(flatten)]
    pub planner: PlannerParams,
}

/// Everything the pipeline needs from a mesh job: the mesh, the planned job, the composite path in
/// the base frame (free or fixed spin as `tool.spin` says) and its feed timing.
#[derive(Debug)]
pub struct MeshJob {
    /// The loaded mesh.
    pub mesh: Mesh,
    /// Passes, curves, measurements.
    pub job: Toolpath,
    /// The path the node planner and the methods consume.
    pub path: ToolPath,
    /// Feed on the passes, link speed elsewhere.
    pub timing: FeedTiming,
    /// The spin search's answer (free spin only).
    pub spin: Option<FreeSpin>,
}

impl MeshPathSpec {
    /// Loads the mesh, plans the job and builds the path for `robot` with the workpiece frame at
    /// `base_from_workpiece`; the mesh path is relative to `base_dir`.
    ///
    /// # Errors
    /// The errors of [`Mesh::load`], [`plan`], [`free_spin`] and [`Toolpath::path`].
    pub fn build(
        &self,
        base_dir: &std::path::Path,
        tool: &ToolParams,
        robot: &crate::Robot,
        base_from_workpiece: Pose,
    ) -> Result<MeshJob> {
        for i in 0..3 {
            params::within_part(&format!("part_xyz_mm[{i}]"), self.part_xyz_mm[i])?;
            if !(self.part_rpy_deg[i].abs() <= 360.0) {
                return Err(crate::Error::config(
                    format!("part_rpy_deg[{i}]"),
                    format!(
                        "must be within +-360, got {}",
                        crate::error::num(self.part_rpy_deg[i])
                    ),
                ));
            }
        }
        let r = self.part_rpy_deg.map(Real::to_radians);
        let options = crate::mesh::MeshOptions {
            units: self.units,
            workpiece_from_part: crate::math::pose_from_xyz_rpy(
                self.part_xyz_mm.map(|x| x * 1e-3),
                r,
            ),
            flip: false,
            fix_winding: self.fix_winding,
        };
        let mesh = Mesh::load(&base_dir.join(&self.file), &options)?;
        let request = ToolpathRequest {
            planner: self.planner.clone(),
            tool: tool.clone(),
        };
        let job = plan(&mesh, &request)?;
        let (path, spin) = match tool.spin {
            Spin::Fixed => (job.path(base_from_workpiece, None)?, None),
            Spin::Free => {
                let options = spin::SpinOptions {
                    step: tool.spin_step_deg.to_radians(),
                    ..spin::SpinOptions::default()
                };
                let mut fs = free_spin(robot, &job, base_from_workpiece, &options)?;
                let path = std::mem::replace(&mut fs.path, job.path(base_from_workpiece, None)?);
                (path, Some(fs))
            }
        };
        let timing = job.timing(&path)?;
        Ok(MeshJob {
            mesh,
            job,
            path,
            timing,
            spin,
        })
    }
}

/// A job with its spin chosen: the DP's answer, the smoothed laws, the path with them, and the spots
/// the smoothed spin fails.
#[derive(Debug)]
pub struct FreeSpin {
    /// The DP's answer at the waypoints.
    pub plan: spin::SpinPlan,
    /// The composite path with the smoothed spin laws.
    pub path: ToolPath,
    /// Waypoints where the smoothed spin is not feasible.
    pub after_smoothing: Vec<spin::Infeasible>,
}

/// Chooses the spin of a job for `robot` with the workpiece frame at `base_from_workpiece`: builds
/// the fixed-spin path, runs the DP over its pass nodes ([`spin::plan_spin`]), smooths the result
/// ([`spin::smooth`]) and rebuilds the path with it.
///
/// # Errors
/// The errors of [`Toolpath::path`] and [`spin::plan_spin`].
pub fn free_spin(
    robot: &crate::Robot,
    job: &Toolpath,
    base_from_workpiece: Pose,
    options: &spin::SpinOptions,
) -> Result<FreeSpin> {
    let fixed = job.path(base_from_workpiece, None)?;
    let nodes: Vec<Vec<Real>> = job.curves.iter().map(|c| c.node_times().to_vec()).collect();
    let waypoints = spin::waypoints(&fixed, &nodes, job.request.tool.speed_mm_s * 1e-3);
    let plan = spin::plan_spin(
        robot,
        &waypoints,
        options,
        &mut spin::SpinWorkspace::default(),
    )?;
    let laws = spin::smooth(&plan, &waypoints, job.curves.len(), options)?;
    let after_smoothing = spin::check_smoothed(robot, &plan, &waypoints, &laws, options);
    let path = job.path(base_from_workpiece, Some(laws))?;
    Ok(FreeSpin {
        plan,
        path,
        after_smoothing,
    })
}

/// Follows the IK branch along `path` under `timing` every `dt` [s] (the node planner's tracker:
/// branch continuity, condition number, exact joint rates) and returns the first failure, if any,
/// with the time it happens [s].
pub fn track(
    robot: &crate::Robot,
    path: &ToolPath,
    timing: &FeedTiming,
    dt: Real,
    options: &crate::nodes::NodeOptions,
) -> Option<(Real, crate::Error)> {
    use crate::path::Path as _;
    let mut tracker = crate::nodes::BranchTracker::new(robot, options);
    let n = (timing.duration() / dt.max(1e-4)).ceil().min(1e7) as usize;
    for k in 0..=n {
        let t = (k as Real * dt).min(timing.duration());
        let pt = timing.at(t);
        let p = path.sample(pt.s);
        let state = crate::nodes::CartesianState {
            pose: p.pose,
            twist: p.d1 * pt.sd,
            accel: p.d2 * (pt.sd * pt.sd) + p.d1 * pt.sdd,
        };
        if let Err(e) = tracker.next(k, &state) {
            return Some((t, e));
        }
    }
    None
}

/// A point of a pass in the workpiece frame, for callers that only need positions (plots).
pub fn pass_positions(curve: &PassCurve) -> Vec<Vec3> {
    curve
        .node_times()
        .iter()
        .map(|&s| curve.jet(s).p[0])
        .collect()
}
