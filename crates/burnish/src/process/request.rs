//! The `burnish removal` request and answer (JSON at the edge, so millimetres, micrometres and degrees
//! in the key names; SI inside).
//!
//! ```json
//! {"tool": {"footprint": "gaussian", "sigma_mm": 2.0, "peak_rate_um_s": 1.0},
//!  "surface": {"type": "plane", "x_mm": [0, 100], "y_mm": [0, 60], "resolution_mm": 0.2},
//!  "trajectory": {"t_s": [...], "xyz_mm": [[x, y, z], ...], "tool_axis": [[...], ...]}}
//! ```
//! answers `{"x_mm": [nx], "y_mm": [ny], "depth_um": [[nx] x ny], "metrics": {...}}`. The plane is
//! `z = 0` with normal `+z`; `tool_axis` is optional (default `-z`). Other keys: `"contact_gap_mm"`
//! (default 0.05), `"passes": {"direction_deg", "spacing_mm"}` for the ripple metric of a raster
//! trajectory. A point surface `{"type": "points", "xyz_mm": [...], "normals": [...],
//! "areas_mm2": [...]?, "resolution_mm": ...?}` answers per-point `depth_um`; a mesh surface
//! `{"mesh": "file.stl", "units": "mm", "resolution_mm": ...?}` (STL, PLY or OBJ, relative to the
//! working directory) answers per-vertex `depth_um`, with the region bounded by the mesh's edge.
//!
//! With `"optimize": {"target_um": [[nx] x ny], "raster": {"direction_deg", "line_spacing_mm",
//! "point_spacing_mm"}, "feed_mm_s": [min, max]}` in place of `trajectory`, the answer adds
//! `"path": {"xyz_mm", "feed_mm_s", "t_s"}` (the scheduled raster), `"residual_um"`, `"metrics_before"`
//! (the raster at the constant feed matching the target's mean) and `"residual"` (RMS before and
//! after). Optional keys of `optimize`: `"up_to_constant"` (default true: the target is an error map),
//! `"smoothness"`, `"iterations"` (passes), `"max_iterations"`.

use serde::ser::{SerializeMap, SerializeSeq};
use serde::{Deserialize, Serialize, Serializer};

use super::config::{
    MAX_DEPTH_UM, MAX_TOOL_RADIUS_MM, ToolSpec, default_resolution, feed_bounds_m_s,
};
use super::metrics::{Passes, Region, UniformitySummary, uniformity_plane, uniformity_points};
use super::model::{RemovalModel, Tool};
use super::plan::{EvaluateOptions, RemovalSurface, evaluate_tcp};
use super::raster::RasterSpec;
use super::schedule::{ResidualSummary, ScheduleOptions, Target, schedule_feed};
use super::simulate::{
    DEFAULT_CONTACT_GAP, DepthField, SimOptions, simulate_plane, simulate_points,
};
use super::surface::{PlaneGrid, PointSurface, TcpTrajectory};
use crate::error::{Error, Result, num};
use crate::math::Real;
use crate::mesh::{Mesh, MeshOptions, Units};

/// The surface of a request.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SurfaceSpec {
    /// `"plane"` or `"points"`.
    #[serde(rename = "type")]
    pub kind: Option<String>,
    /// Plane: x range [mm].
    #[serde(deserialize_with = "crate::exact::option::<_, 2>")]
    pub x_mm: Option<[Real; 2]>,
    /// Plane: y range [mm].
    #[serde(deserialize_with = "crate::exact::option::<_, 2>")]
    pub y_mm: Option<[Real; 2]>,
    /// Grid spacing (plane) or largest sub-step x 2 (points) [mm]; default: tool radius / 20.
    pub resolution_mm: Option<Real>,
    /// A mesh file (STL, PLY, OBJ), relative to the working directory.
    pub mesh: Option<String>,
    /// Units of the mesh file: `"mm"` (default) or `"m"`.
    pub units: Option<String>,
    /// Points: positions [mm].
    #[serde(deserialize_with = "crate::exact::option_rows::<_, 3>")]
    pub xyz_mm: Option<Vec<[Real; 3]>>,
    /// Points: outward normals.
    #[serde(deserialize_with = "crate::exact::option_rows::<_, 3>")]
    pub normals: Option<Vec<[Real; 3]>>,
    /// Points: area each point stands for [mm²].
    pub areas_mm2: Option<Vec<Real>>,
}

/// The executed TCP motion of a request.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrajectorySpec {
    /// Times [s].
    pub t_s: Vec<Real>,
    /// TCP positions [mm].
    #[serde(deserialize_with = "crate::exact::rows::<_, 3>")]
    pub xyz_mm: Vec<[Real; 3]>,
    /// Tool axes (any length; pointing into the part); default `[0, 0, -1]`.
    #[serde(default, deserialize_with = "crate::exact::option_rows::<_, 3>")]
    pub tool_axis: Option<Vec<[Real; 3]>>,
}

/// Raster passes, for the ripple metric.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PassesSpec {
    /// Direction of the passes from x [deg].
    pub direction_deg: Real,
    /// Spacing [mm].
    pub spacing_mm: Real,
}

/// The raster of an optimisation request.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RasterRequest {
    /// Direction of the passes from x [deg].
    pub direction_deg: Real,
    /// Spacing between passes [mm].
    pub line_spacing_mm: Real,
    /// Largest spacing of the points along a pass [mm].
    pub point_spacing_mm: Real,
}

/// Feed scheduling on a raster.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OptimizeSpec {
    /// Target removal on the request's grid, `[[nx] x ny]` [um].
    pub target_um: Vec<Vec<Real>>,
    /// The raster.
    pub raster: RasterRequest,
    /// Feed bounds `[min, max]` [mm/s].
    #[serde(deserialize_with = "crate::exact::array::<_, 2>")]
    pub feed_mm_s: [Real; 2],
    /// Match the target up to a constant (an error map); default true.
    #[serde(default)]
    pub up_to_constant: Option<bool>,
    /// Smoothness weight [-].
    #[serde(default)]
    pub smoothness: Option<Real>,
    /// Scheduling passes; default 1.
    #[serde(default)]
    pub iterations: Option<usize>,
    /// Projected-gradient iterations per pass.
    #[serde(default)]
    pub max_iterations: Option<usize>,
}

/// A `burnish removal` request.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Request {
    /// The tool (units in the keys).
    pub tool: ToolSpec,
    /// The surface.
    pub surface: SurfaceSpec,
    /// The executed motion.
    #[serde(default)]
    pub trajectory: Option<TrajectorySpec>,
    /// Feed scheduling, in place of a trajectory.
    #[serde(default)]
    pub optimize: Option<OptimizeSpec>,
    /// Largest TCP height above the surface that still touches [mm].
    #[serde(default)]
    pub contact_gap_mm: Option<Real>,
    /// Raster passes of the trajectory, for the ripple metric.
    #[serde(default)]
    pub passes: Option<PassesSpec>,
}

/// The scheduled raster of an answer.
#[derive(Debug, Clone, PartialEq)]
pub struct PathAnswer {
    /// Raster points [m].
    pub xyz: Vec<[Real; 3]>,
    /// Feed at each point [m/s].
    pub feed: Vec<Real>,
    /// Time at each point [s].
    pub t: Vec<Real>,
}

/// Removed depth in an answer [m]: the simulation's [`DepthField`].
pub type DepthAnswer = DepthField;

/// The answer to a request; serialises with units in the keys.
#[derive(Debug, Clone, PartialEq)]
pub struct Answer {
    /// The depth.
    pub depth: DepthAnswer,
    /// Uniformity of the depth.
    pub metrics: UniformitySummary,
    /// For a schedule: the raster.
    pub path: Option<PathAnswer>,
    /// For a schedule: target + offset - depth [m].
    pub residual: Option<Vec<Real>>,
    /// For a schedule: uniformity at the constant feed.
    pub metrics_before: Option<UniformitySummary>,
    /// For a schedule: RMS before and after.
    pub residual_summary: Option<ResidualSummary>,
}

/// Serialises `data` (row-major, `nx` per row) as nested rows, scaled.
struct Rows<'a> {
    data: &'a [Real],
    nx: usize,
    scale: Real,
}

impl Serialize for Rows<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        let mut seq = s.serialize_seq(Some(self.data.len() / self.nx.max(1)))?;
        for row in self.data.chunks(self.nx.max(1)) {
            seq.serialize_element(&Scaled(row, self.scale))?;
        }
        seq.end()
    }
}

/// A slice serialised scaled.
struct Scaled<'a>(&'a [Real], Real);

impl Serialize for Scaled<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        let mut seq = s.serialize_seq(Some(self.0.len()))?;
        for v in self.0 {
            seq.serialize_element(&(v * self.1))?;
        }
        seq.end()
    }
}

/// Points serialised scaled.
struct Points<'a>(&'a [[Real; 3]], Real);

impl Serialize for Points<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        let mut seq = s.serialize_seq(Some(self.0.len()))?;
        for p in self.0 {
            seq.serialize_element(&p.map(|x| x * self.1))?;
        }
        seq.end()
    }
}

impl Serialize for Answer {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(None)?;
        match &self.depth {
            DepthAnswer::Grid(m) => {
                let xs: Vec<Real> = (0..m.grid.nx()).map(|i| m.grid.x(i) * 1e3).collect();
                let ys: Vec<Real> = (0..m.grid.ny()).map(|j| m.grid.y(j) * 1e3).collect();
                map.serialize_entry("x_mm", &xs)?;
                map.serialize_entry("y_mm", &ys)?;
                let rows = |data| Rows {
                    data,
                    nx: m.grid.nx(),
                    scale: 1e6,
                };
                map.serialize_entry("depth_um", &rows(&m.depth))?;
                if let Some(r) = &self.residual {
                    map.serialize_entry("residual_um", &rows(r))?;
                }
            }
            DepthAnswer::Points(d) => map.serialize_entry("depth_um", &Scaled(d, 1e6))?,
        }
        map.serialize_entry("metrics", &self.metrics)?;
        if let Some(p) = &self.path {
            struct PathOut<'a>(&'a PathAnswer);
            impl Serialize for PathOut<'_> {
                fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
                    let mut m = s.serialize_map(Some(3))?;
                    m.serialize_entry("xyz_mm", &Points(&self.0.xyz, 1e3))?;
                    m.serialize_entry("feed_mm_s", &Scaled(&self.0.feed, 1e3))?;
                    m.serialize_entry("t_s", &self.0.t)?;
                    m.end()
                }
            }
            map.serialize_entry("path", &PathOut(p))?;
        }
        if let Some(b) = &self.metrics_before {
            map.serialize_entry("metrics_before", b)?;
        }
        if let Some(r) = &self.residual_summary {
            map.serialize_entry("residual", r)?;
        }
        map.end()
    }
}

fn mm3(v: Vec<[Real; 3]>) -> Vec<[Real; 3]> {
    v.into_iter().map(|p| p.map(|x| x * 1e-3)).collect()
}

/// Answers a request.
///
/// # Errors
/// [`Error::Config`] / [`Error::InvalidInput`] / [`Error::NonFinite`] naming the key of any bad value,
/// a request with both or neither of `trajectory` and `optimize`, or a schedule on anything but a
/// plane; [`Error::Mesh`] for a mesh file that cannot be read.
pub fn answer(request: Request) -> Result<Answer> {
    let tool: Tool = request.tool.tool_spec_checked()?;
    let gap = match request.contact_gap_mm {
        None => DEFAULT_CONTACT_GAP,
        Some(g) if (0.0..=MAX_TOOL_RADIUS_MM).contains(&g) => g * 1e-3,
        Some(g) => {
            return Err(Error::config(
                "contact_gap_mm",
                format!(
                    "must be non-negative, finite and at most {} mm, got {}",
                    num(MAX_TOOL_RADIUS_MM),
                    num(g)
                ),
            ));
        }
    };
    let sim = SimOptions { contact_gap: gap };
    let resolution = match request.surface.resolution_mm {
        None => default_resolution(&tool),
        Some(r) if r.is_finite() && r > 0.0 && r <= MAX_TOOL_RADIUS_MM => r * 1e-3,
        Some(r) => {
            return Err(Error::config(
                "surface.resolution_mm",
                format!(
                    "must be positive, finite and at most {} mm, got {}",
                    num(MAX_TOOL_RADIUS_MM),
                    num(r)
                ),
            ));
        }
    };
    let passes = match request.passes {
        None => None,
        Some(p) => {
            if !(p.spacing_mm.is_finite()
                && p.spacing_mm > 0.0
                && p.spacing_mm <= MAX_TOOL_RADIUS_MM
                && p.direction_deg.abs() <= 360.0)
            {
                return Err(Error::config(
                    "passes",
                    format!(
                        "needs direction_deg within +-360 and spacing_mm positive and at most {} \
                         mm, got {} deg and {} mm",
                        num(MAX_TOOL_RADIUS_MM),
                        num(p.direction_deg),
                        num(p.spacing_mm)
                    ),
                ));
            }
            Some(Passes {
                direction: p.direction_deg.to_radians(),
                spacing: p.spacing_mm * 1e-3,
            })
        }
    };
    let surface = request.surface;
    if let Some(file) = &surface.mesh {
        return mesh_answer(
            &surface,
            file,
            request.trajectory,
            request.optimize,
            &tool,
            resolution,
            sim,
        );
    }
    if surface.units.is_some() {
        return Err(Error::config(
            "surface.units",
            "belongs to a \"mesh\" surface",
        ));
    }
    match surface.kind.as_deref() {
        Some("plane") => {
            if surface.xyz_mm.is_some() || surface.normals.is_some() || surface.areas_mm2.is_some()
            {
                return Err(Error::config(
                    "surface",
                    "xyz_mm, normals and areas_mm2 belong to \"type\": \"points\"",
                ));
            }
            let x = surface
                .x_mm
                .ok_or_else(|| Error::config("surface.x_mm", "the plane needs [min, max]"))?;
            let y = surface
                .y_mm
                .ok_or_else(|| Error::config("surface.y_mm", "the plane needs [min, max]"))?;
            let grid = PlaneGrid::new(x.map(|v| v * 1e-3), y.map(|v| v * 1e-3), resolution)
                .map_err(|e| e.in_section("surface"))?;
            match (request.trajectory, request.optimize) {
                (Some(t), None) => {
                    let traj = trajectory_of(t)?;
                    let map = simulate_plane(&grid, &tool, &traj, &sim)?;
                    let metrics =
                        uniformity_plane(&map, tool.tool_radius(), Region::Covered, passes)
                            .summary();
                    Ok(Answer {
                        depth: DepthAnswer::Grid(map),
                        metrics,
                        path: None,
                        residual: None,
                        metrics_before: None,
                        residual_summary: None,
                    })
                }
                (None, Some(o)) => optimize(&grid, &tool, o, sim),
                _ => Err(Error::config(
                    "trajectory",
                    "give either \"trajectory\" or \"optimize\"",
                )),
            }
        }
        Some("points") => {
            if surface.x_mm.is_some() || surface.y_mm.is_some() {
                return Err(Error::config(
                    "surface",
                    "x_mm and y_mm belong to \"type\": \"plane\"",
                ));
            }
            let pts = surface
                .xyz_mm
                .ok_or_else(|| Error::config("surface.xyz_mm", "the points surface needs it"))?;
            let normals = surface
                .normals
                .ok_or_else(|| Error::config("surface.normals", "the points surface needs it"))?;
            let areas = surface
                .areas_mm2
                .map(|a| a.into_iter().map(|x| x * 1e-6).collect());
            let s = PointSurface::new(mm3(pts), normals, areas)?;
            let t = match (request.trajectory, request.optimize) {
                (Some(t), None) => t,
                (_, Some(_)) => {
                    return Err(Error::config(
                        "optimize",
                        "feed scheduling works on \"type\": \"plane\" surfaces",
                    ));
                }
                (None, None) => return Err(Error::config("trajectory", "is missing")),
            };
            let traj = trajectory_of(t)?;
            let depth =
                simulate_points(&s, &tool, &traj, resolution, &sim).map_err(resolution_key)?;
            let metrics =
                uniformity_points(&s, &depth, tool.tool_radius(), Region::Covered).summary();
            Ok(Answer {
                depth: DepthAnswer::Points(depth),
                metrics,
                path: None,
                residual: None,
                metrics_before: None,
                residual_summary: None,
            })
        }
        other => Err(Error::config(
            "surface.type",
            match other {
                Some(t) => format!("must be \"plane\" or \"points\", got \"{t}\""),
                None => "missing: \"plane\" or \"points\"".to_string(),
            },
        )),
    }
}

/// The answer on a mesh surface `{"mesh": "file.stl", "units": "mm"}` (the file relative to the
/// working directory): per-vertex depth, in the order of the mesh's vertices after equal positions
/// are merged (the order of first appearance in the file).
fn mesh_answer(
    surface: &SurfaceSpec,
    file: &str,
    trajectory: Option<TrajectorySpec>,
    optimize: Option<OptimizeSpec>,
    tool: &Tool,
    resolution: Real,
    sim: SimOptions,
) -> Result<Answer> {
    if !matches!(surface.kind.as_deref(), None | Some("mesh")) {
        return Err(Error::config(
            "surface.mesh",
            format!(
                "belongs to a mesh surface, not \"type\": {:?}",
                surface.kind.as_deref().unwrap_or_default()
            ),
        ));
    }
    if surface.x_mm.is_some()
        || surface.y_mm.is_some()
        || surface.xyz_mm.is_some()
        || surface.normals.is_some()
        || surface.areas_mm2.is_some()
    {
        return Err(Error::config(
            "surface",
            "a mesh surface takes only \"mesh\", \"units\" and \"resolution_mm\"",
        ));
    }
    let units = match &surface.units {
        None => Units::Mm,
        Some(u) => Units::parse(u).map_err(|e| e.in_section("surface"))?,
    };
    let t = match (trajectory, optimize) {
        (Some(t), None) => t,
        (_, Some(_)) => {
            return Err(Error::config(
                "optimize",
                "the JSON tool schedules rasters on \"type\": \"plane\" surfaces; on a mesh, \
                 the library's schedule_on_path",
            ));
        }
        (None, None) => return Err(Error::config("trajectory", "is missing")),
    };
    let mesh = Mesh::load(
        std::path::Path::new(file),
        &MeshOptions {
            units,
            ..MeshOptions::default()
        },
    )?;
    let on = RemovalSurface::from_mesh(&mesh, &crate::math::Pose::identity(), resolution)
        .map_err(resolution_key)?;
    let removal = evaluate_tcp(
        &trajectory_of(t)?,
        &on,
        tool,
        &EvaluateOptions { sim, passes: None },
    )
    .map_err(resolution_key)?;
    Ok(Answer {
        depth: removal.depth,
        metrics: removal.uniformity.summary(),
        path: None,
        residual: None,
        metrics_before: None,
        residual_summary: None,
    })
}

/// The simulation's resolution errors under the request's key (`surface.resolution_mm`; the library
/// names the bare key, or the experiment file's `process.resolution_mm`).
fn resolution_key(e: Error) -> Error {
    e.rekeyed(|key, reason| match key.as_str() {
        "resolution_mm" | "process.resolution_mm" => ("surface.resolution_mm".into(), reason),
        _ => (key, reason),
    })
}

impl ToolSpec {
    /// [`ToolSpec::tool`] with the keys prefixed `tool.` in errors.
    fn tool_spec_checked(&self) -> Result<Tool> {
        self.tool().map_err(|e| e.in_section("tool"))
    }
}

fn trajectory_of(t: TrajectorySpec) -> Result<TcpTrajectory> {
    TcpTrajectory::new(t.t_s, mm3(t.xyz_mm), t.tool_axis)
}

fn optimize(grid: &PlaneGrid, tool: &Tool, o: OptimizeSpec, sim: SimOptions) -> Result<Answer> {
    let (nx, ny) = (grid.nx(), grid.ny());
    if o.target_um.len() != ny {
        return Err(Error::config(
            "optimize.target_um",
            format!(
                "has {} rows, the grid has {ny} (one per y)",
                o.target_um.len()
            ),
        ));
    }
    let mut target = Vec::with_capacity(grid.len());
    for (j, row) in o.target_um.iter().enumerate() {
        if row.len() != nx {
            return Err(Error::config(
                format!("optimize.target_um[{j}]"),
                format!("has {} values, the grid has {nx} (one per x)", row.len()),
            ));
        }
        if let Some(i) = row.iter().position(|v| !(v.abs() <= MAX_DEPTH_UM)) {
            return Err(Error::config(
                format!("optimize.target_um[{j}][{i}]"),
                format!(
                    "{} um is not a depth within +-{} um",
                    num(row[i]),
                    num(MAX_DEPTH_UM)
                ),
            ));
        }
        target.extend(row.iter().map(|v| v * 1e-6));
    }
    let raster = RasterSpec {
        direction: o.raster.direction_deg.to_radians(),
        line_spacing: o.raster.line_spacing_mm * 1e-3,
        point_spacing: o.raster.point_spacing_mm * 1e-3,
    }
    .plan(grid)?;
    let mut options = ScheduleOptions::new(feed_bounds_m_s("optimize.feed_mm_s", o.feed_mm_s)?);
    options.sim = sim;
    if let Some(s) = o.smoothness {
        options.smoothness = s;
    }
    if let Some(p) = o.iterations {
        if p == 0 || p > 100 {
            return Err(Error::config(
                "optimize.iterations",
                format!("must be 1 to 100, got {p}"),
            ));
        }
        options.passes = p;
    }
    if let Some(m) = o.max_iterations {
        if m > 100_000 {
            return Err(Error::config(
                "optimize.max_iterations",
                format!("at most 100000, got {m}"),
            ));
        }
        options.max_iterations = m;
    }
    let schedule = schedule_feed(
        grid,
        tool,
        &raster.points,
        Target::Map {
            depth: &target,
            up_to_constant: o.up_to_constant.unwrap_or(true),
        },
        &options,
    )?;
    let region = Region::Mask(&schedule.region);
    let metrics = uniformity_plane(
        &schedule.depth,
        tool.tool_radius(),
        region,
        Some(raster.passes),
    )
    .summary();
    // The constant feed matching the target's mean, for the metrics before.
    let t_const: Vec<Real> = {
        let traj = TcpTrajectory::new(schedule.profile.s().to_vec(), raster.points.clone(), None)?;
        let unit = simulate_plane(grid, tool, &traj, &sim)?;
        let mask = &schedule.region;
        let cells = mask.iter().filter(|&&m| m).count().max(1) as Real;
        let mean = |v: &[Real]| {
            v.iter()
                .zip(mask)
                .filter(|(_, m)| **m)
                .map(|(x, _)| x)
                .sum::<Real>()
                / cells
        };
        let [fmin, fmax] = options.feed_bounds;
        let tau = (mean(&target) / mean(&unit.depth)).clamp(1.0 / fmax, 1.0 / fmin);
        schedule.profile.s().iter().map(|s| s * tau).collect()
    };
    let before = simulate_plane(
        grid,
        tool,
        &TcpTrajectory::new(t_const, raster.points.clone(), None)?,
        &sim,
    )?;
    let metrics_before =
        uniformity_plane(&before, tool.tool_radius(), region, Some(raster.passes)).summary();
    let residual_summary = schedule.summary(None);
    Ok(Answer {
        depth: DepthAnswer::Grid(schedule.depth),
        metrics,
        path: Some(PathAnswer {
            xyz: raster.points,
            feed: schedule.feed,
            t: schedule.t,
        }),
        residual: Some(schedule.residual),
        metrics_before: Some(metrics_before),
        residual_summary: Some(residual_summary),
    })
}
