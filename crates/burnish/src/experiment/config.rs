//! The experiment configuration: what `burnish plan` reads, what `burnish.plan(...)` takes from Python.
//!
//! TOML (or any serde format: the Python package passes a dict) with the units in the key names
//! (millimetres and degrees at this edge only; SI from [`Config::build`] on). Every key is optional:
//! the defaults are the paper's experiment (paper-notes.md, "The default experiment"). Unknown keys,
//! wrong types and fixed-length arrays of the wrong length are errors that name the key.
//!
//! [`Config::build`] checks every value in the unit of its key, and every count the settings imply
//! (nodes, samples, limit-check points, animation frames, RAPID targets, workspace samples) against
//! the bounds of [`super::bounds`] before anything is allocated, so that no configuration can make a
//! run abort.

use std::path::{Path, PathBuf};

use nalgebra::{Quaternion, UnitQuaternion};
use serde::{Deserialize, Serialize};

use super::bounds;
use super::methods::{
    DEFAULT_LIMIT_CHECK_PERIOD_S, DEFAULT_SAMPLE_PERIOD_S, MethodKind, MethodOptions,
};
use crate::error::{Error, Result, approx, num, quote, toml_error};
// Path lengths and coordinates [mm] within the largest part: the toolpath keys' bound, so that a huge
// finite value is named where it is given, not as a non-finite sample further on.
use crate::exact;
use crate::math::{Joints, Real, Vec3, pose_from_xyz_rpy};
use crate::nodes::{NodeOptions, NodeRates};
use crate::path::frames::ToolAngles;
use crate::path::{
    Arc, Handedness, Helix, Line, OrientationLaw, Path as BurnishPath, Placement, ToolOrientation,
};
use crate::robot::Robot;
use crate::timing::{Profile, TimeLaw, Timing};
use crate::toolpath::params::within_part;
use crate::toolpath::{MeshPathSpec, PlannerKind, PlannerParams, Spacing, ToolParams};

/// The paper's speed along the helix axis, the default of the speed laws [mm/s].
pub const DEFAULT_SPEED_MM_S: Real = crate::paper::AXIAL_SPEED_M_S * 1e3;
/// Default resampling period of the RAPID targets [ms].
pub const DEFAULT_RAPID_PERIOD_MS: Real = 40.0;

/// Default resampling period of the URScript export [ms]: one `servoj` per 8 ms, the CB3 control
/// period and four e-series periods.
pub const DEFAULT_URSCRIPT_PERIOD_MS: Real = 8.0;
/// Default frame period of the report's 3D animation [ms].
pub const DEFAULT_ANIMATION_PERIOD_MS: Real = 40.0;
/// Default number of Monte Carlo workspace samples shown in the report.
pub const DEFAULT_REPORT_WORKSPACE_SAMPLES: usize = 20_000;

/// The default experiment as a file: `examples/paper.toml`, embedded.
pub const PAPER_TOML: &str = include_str!("../../../../examples/paper.toml");

/// The whole configuration file. Every section and key is optional.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct Config {
    /// `[robot]`: which robot.
    pub robot: RobotSection,
    /// `[path]`: path geometry.
    pub path: PathSection,
    /// `[workpiece]`: the workpiece frame in the robot base frame (the paper's Eq. 11).
    pub workpiece: FrameSection,
    /// `[tool_orientation]`: tool orientation along a helix, line or arc.
    pub tool_orientation: OrientationSection,
    /// `[tool]`: the tool on a mesh tool path (`[path] type = "mesh"`): lead, tilt, standoff,
    /// approach, spin, feed on the passes and speed on the links (mm, deg, mm/s in the key names).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tool: Option<ToolParams>,
    /// `[timing]`: the time law.
    pub timing: TimingSection,
    /// `[nodes]`: nodes and their checks.
    pub nodes: NodesSection,
    /// `[interpolation]`: joint interpolation through the nodes and sampling.
    pub interpolation: InterpolationSection,
    /// `[energy]`: motor power and energy.
    pub energy: EnergySection,
    /// `[export]`: files for controllers and other tools.
    pub export: ExportSection,
    /// `[report]`: plots and the HTML report.
    pub report: ReportSection,
    /// `[process]`: the polishing tool whose removal every method's motion is evaluated with
    /// (`methods.<name>.removal` of `summary.json`); absent from the default experiment.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub process: Option<crate::process::ProcessSection>,
    /// The folder that relative file names in the configuration are resolved against: the
    /// configuration file's own folder ([`Config::read`]); the working directory when `None`.
    #[serde(skip)]
    pub base_dir: Option<PathBuf>,
    /// Where the configuration came from (a file name), to name it in errors; `None` for one built
    /// in memory.
    #[serde(skip)]
    pub source: Option<String>,
}

/// `[robot]`: a built-in preset, a robot file (TOML) or a URDF.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotSection {
    /// Built-in robot (`burnish robot list`): `"irb120"` (default), `"ur5e"`, `"kr6-r900-2"`, ...
    /// Ignored when `file` is set.
    pub preset: String,
    /// A robot file (`*.toml`) or a URDF (`*.urdf`), relative to the configuration file.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub file: Option<PathBuf>,
    /// The URDF link the chain starts at (default: the root link).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub base_link: Option<String>,
    /// The URDF link the chain ends at (default: the single leaf six moving joints below the base).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tip_link: Option<String>,
}

impl Default for RobotSection {
    fn default() -> Self {
        RobotSection {
            preset: "irb120".into(),
            file: None,
            base_link: None,
            tip_link: None,
        }
    }
}

/// `[path]`: the TCP path in the workpiece frame. `type` selects the kind (default `"helix"`); each
/// kind has its own keys, and a key of another kind is an error.
///
/// - `helix` (Eq. 10): `radius_mm` (100), `pitch_mm` (60, advance per turn along +z), `turns` (1),
///   `start_angle_deg` (0, from the workpiece x axis), `handedness` (`"right"`: counter-clockwise about
///   +z, or `"left"`);
/// - `line`: `start_mm`, `end_mm` (required);
/// - `arc` (in the workpiece xy plane): `centre_mm` ([0, 0, 0]), `radius_mm` (required),
///   `start_angle_deg` (0), `sweep_deg` (required, positive counter-clockwise about +z);
/// - the lengths and coordinates of these three are at most 20000 mm in size (the largest part,
///   [`crate::mesh::MAX_PART_SIZE_M`]);
/// - `mesh` (a tool path planned on a part, issue 11): `file` (STL, PLY or OBJ, relative to the
///   configuration file), `units` (`"mm"` or `"m"`), `part_xyz_mm`, `part_rpy_deg` (the part in the
///   workpiece frame), `fix_winding` (orient the faces coherently on loading, default false),
///   `planner` (`"raster"`, `"cross-hatch"`, `"boundary"`, `"spiral"`) and the
///   planner's keys (`burnish::toolpath::PlannerParams`: `direction_deg`, `line_spacing_mm`,
///   `point_spacing_mm`, `min_segment_mm`, `min_hole_mm`, `spacing`, `snake`, `cross_angle_deg`,
///   `offset_mm`, `count`, `axis_point_mm`, `axis`, `pitch_mm`); the tool in `[tool]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PathSection {
    /// `"helix"`, `"line"` or `"arc"`.
    #[serde(rename = "type")]
    pub kind: String,
    /// Radius (helix, arc) [mm].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub radius_mm: Option<Real>,
    /// Advance per turn along +z (helix) [mm].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pitch_mm: Option<Real>,
    /// Number of turns (helix).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub turns: Option<Real>,
    /// Angle of the first point about z from the workpiece x axis (helix, arc) [deg].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub start_angle_deg: Option<Real>,
    /// `"right"` (counter-clockwise about +z) or `"left"` (helix).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub handedness: Option<String>,
    /// Start point in the workpiece frame (line) [mm].
    #[serde(
        skip_serializing_if = "Option::is_none",
        deserialize_with = "exact::option::<_, 3>"
    )]
    pub start_mm: Option<[Real; 3]>,
    /// End point in the workpiece frame (line) [mm].
    #[serde(
        skip_serializing_if = "Option::is_none",
        deserialize_with = "exact::option::<_, 3>"
    )]
    pub end_mm: Option<[Real; 3]>,
    /// Centre in the workpiece frame (arc) [mm].
    #[serde(
        skip_serializing_if = "Option::is_none",
        deserialize_with = "exact::option::<_, 3>"
    )]
    pub centre_mm: Option<[Real; 3]>,
    /// Swept angle, positive counter-clockwise about +z (arc) [deg].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sweep_deg: Option<Real>,
    /// The part's mesh file (mesh).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub file: Option<PathBuf>,
    /// Units of the mesh file: `"mm"` or `"m"` (mesh).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub units: Option<crate::mesh::Units>,
    /// The part's origin in the workpiece frame (mesh) [mm].
    #[serde(
        skip_serializing_if = "Option::is_none",
        deserialize_with = "exact::option::<_, 3>"
    )]
    pub part_xyz_mm: Option<[Real; 3]>,
    /// The part's roll, pitch, yaw in the workpiece frame (mesh) [deg].
    #[serde(
        skip_serializing_if = "Option::is_none",
        deserialize_with = "exact::option::<_, 3>"
    )]
    pub part_rpy_deg: Option<[Real; 3]>,
    /// Orient the part's faces coherently on loading (mesh; default false).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fix_winding: Option<bool>,
    /// The planner (mesh).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub planner: Option<PlannerKind>,
    /// Raster direction in the part's x-y plane from +x (mesh) [deg].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub direction_deg: Option<Real>,
    /// Distance between raster planes (mesh) [mm].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub line_spacing_mm: Option<Real>,
    /// Distance between points along a pass (mesh) [mm].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub point_spacing_mm: Option<Real>,
    /// Shorter pieces of a pass are dropped (mesh) [mm].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_segment_mm: Option<Real>,
    /// Smaller holes are bridged (mesh) [mm].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_hole_mm: Option<Real>,
    /// Step-over measured between `"planar"` planes or `"surface"` along the surface (mesh).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spacing: Option<Spacing>,
    /// Snake order: every other pass reversed (mesh).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub snake: Option<bool>,
    /// Angle of the second raster of a cross-hatch (mesh) [deg].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cross_angle_deg: Option<Real>,
    /// Inward offset of boundary passes from each boundary loop (mesh) [mm].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub offset_mm: Option<Real>,
    /// Number of boundary passes (mesh).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub count: Option<usize>,
    /// A point on the spiral's axis in the part frame (mesh) [mm].
    #[serde(
        skip_serializing_if = "Option::is_none",
        deserialize_with = "exact::option::<_, 3>"
    )]
    pub axis_point_mm: Option<[Real; 3]>,
    /// The spiral's axis direction in the part frame (mesh).
    #[serde(
        skip_serializing_if = "Option::is_none",
        deserialize_with = "exact::option::<_, 3>"
    )]
    pub axis: Option<[Real; 3]>,
}

impl Default for PathSection {
    fn default() -> Self {
        PathSection {
            kind: "helix".into(),
            radius_mm: None,
            pitch_mm: None,
            turns: None,
            start_angle_deg: None,
            handedness: None,
            start_mm: None,
            end_mm: None,
            centre_mm: None,
            sweep_deg: None,
            file: None,
            units: None,
            part_xyz_mm: None,
            part_rpy_deg: None,
            fix_winding: None,
            planner: None,
            direction_deg: None,
            line_spacing_mm: None,
            point_spacing_mm: None,
            min_segment_mm: None,
            min_hole_mm: None,
            spacing: None,
            snake: None,
            cross_angle_deg: None,
            offset_mm: None,
            count: None,
            axis_point_mm: None,
            axis: None,
        }
    }
}

impl PathSection {
    /// The keys each path type takes, in the order of the documentation.
    fn keys_of(kind: &str) -> Option<&'static [&'static str]> {
        match kind {
            "helix" => Some(&[
                "radius_mm",
                "pitch_mm",
                "turns",
                "start_angle_deg",
                "handedness",
            ]),
            "line" => Some(&["start_mm", "end_mm"]),
            "arc" => Some(&["centre_mm", "radius_mm", "start_angle_deg", "sweep_deg"]),
            "mesh" => Some(&[
                "file",
                "units",
                "part_xyz_mm",
                "part_rpy_deg",
                "fix_winding",
                "planner",
                "direction_deg",
                "line_spacing_mm",
                "point_spacing_mm",
                "min_segment_mm",
                "min_hole_mm",
                "spacing",
                "snake",
                "cross_angle_deg",
                "offset_mm",
                "count",
                "axis_point_mm",
                "axis",
                "pitch_mm",
            ]),
            _ => None,
        }
    }

    /// The keys that are set, by name.
    fn present(&self) -> Vec<&'static str> {
        let mut v = Vec::new();
        let mut add = |name, set: bool| {
            if set {
                v.push(name);
            }
        };
        add("radius_mm", self.radius_mm.is_some());
        add("pitch_mm", self.pitch_mm.is_some());
        add("turns", self.turns.is_some());
        add("start_angle_deg", self.start_angle_deg.is_some());
        add("handedness", self.handedness.is_some());
        add("start_mm", self.start_mm.is_some());
        add("end_mm", self.end_mm.is_some());
        add("centre_mm", self.centre_mm.is_some());
        add("sweep_deg", self.sweep_deg.is_some());
        add("file", self.file.is_some());
        add("units", self.units.is_some());
        add("part_xyz_mm", self.part_xyz_mm.is_some());
        add("part_rpy_deg", self.part_rpy_deg.is_some());
        add("fix_winding", self.fix_winding.is_some());
        add("planner", self.planner.is_some());
        add("direction_deg", self.direction_deg.is_some());
        add("line_spacing_mm", self.line_spacing_mm.is_some());
        add("point_spacing_mm", self.point_spacing_mm.is_some());
        add("min_segment_mm", self.min_segment_mm.is_some());
        add("min_hole_mm", self.min_hole_mm.is_some());
        add("spacing", self.spacing.is_some());
        add("snake", self.snake.is_some());
        add("cross_angle_deg", self.cross_angle_deg.is_some());
        add("offset_mm", self.offset_mm.is_some());
        add("count", self.count.is_some());
        add("axis_point_mm", self.axis_point_mm.is_some());
        add("axis", self.axis.is_some());
        v
    }

    /// Checks the type and that every key set belongs to it.
    fn check_keys(&self) -> Result<()> {
        let Some(allowed) = PathSection::keys_of(&self.kind) else {
            return Err(Error::config(
                "path.type",
                format!(
                    "must be \"helix\", \"line\", \"arc\" or \"mesh\", got {}",
                    quote(&self.kind)
                ),
            ));
        };
        for key in self.present() {
            if !allowed.contains(&key) {
                return Err(Error::config(
                    format!("path.{key}"),
                    format!(
                        "not a key of path type \"{}\" (its keys: {})",
                        self.kind,
                        allowed.join(", ")
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Fills in the defaults of the chosen type (the paper's helix for `helix`).
    fn normalized(mut self) -> PathSection {
        match self.kind.as_str() {
            "helix" => {
                self.radius_mm
                    .get_or_insert(crate::paper::HELIX_RADIUS_M * 1e3);
                self.pitch_mm
                    .get_or_insert(crate::paper::HELIX_PITCH_M * 1e3);
                self.turns.get_or_insert(1.0);
                self.start_angle_deg.get_or_insert(0.0);
                self.handedness.get_or_insert_with(|| "right".into());
            }
            "arc" => {
                self.centre_mm.get_or_insert([0.0; 3]);
                self.start_angle_deg.get_or_insert(0.0);
            }
            "mesh" => {
                let d = PlannerParams::default();
                self.units.get_or_insert(crate::mesh::Units::default());
                self.part_xyz_mm.get_or_insert([0.0; 3]);
                self.part_rpy_deg.get_or_insert([0.0; 3]);
                self.fix_winding.get_or_insert(false);
                self.planner.get_or_insert(d.planner);
                self.point_spacing_mm.get_or_insert(d.point_spacing_mm);
                // The planner's own keys only, so that the printed configuration shows what it uses.
                match self.planner.unwrap_or_default() {
                    PlannerKind::Raster | PlannerKind::CrossHatch => {
                        self.direction_deg.get_or_insert(d.direction_deg);
                        self.line_spacing_mm.get_or_insert(d.line_spacing_mm);
                        self.min_segment_mm.get_or_insert(d.min_segment_mm);
                        self.min_hole_mm.get_or_insert(d.min_hole_mm);
                        self.spacing.get_or_insert(d.spacing);
                        self.snake.get_or_insert(d.snake);
                        if self.planner == Some(PlannerKind::CrossHatch) {
                            self.cross_angle_deg.get_or_insert(d.cross_angle_deg);
                        }
                    }
                    PlannerKind::Boundary => {
                        self.offset_mm.get_or_insert(d.offset_mm);
                        self.count.get_or_insert(d.count);
                    }
                    PlannerKind::Spiral => {
                        self.axis_point_mm.get_or_insert(d.axis_point_mm);
                        self.axis.get_or_insert(d.axis);
                        self.pitch_mm.get_or_insert(d.pitch_mm);
                    }
                }
            }
            _ => {}
        }
        self
    }

    /// The mesh path's specification (type `mesh`), every key defaulted as the planner's.
    fn mesh_spec(&self) -> Result<MeshPathSpec> {
        let d = PlannerParams::default();
        let file = self.file.clone().ok_or_else(|| {
            Error::config("path.file", "path type \"mesh\" needs the part's mesh file")
        })?;
        Ok(MeshPathSpec {
            file,
            units: self.units.unwrap_or_default(),
            part_xyz_mm: self.part_xyz_mm.unwrap_or([0.0; 3]),
            part_rpy_deg: self.part_rpy_deg.unwrap_or([0.0; 3]),
            fix_winding: self.fix_winding.unwrap_or(false),
            planner: PlannerParams {
                planner: self.planner.unwrap_or(d.planner),
                direction_deg: self.direction_deg.unwrap_or(d.direction_deg),
                line_spacing_mm: self.line_spacing_mm.unwrap_or(d.line_spacing_mm),
                point_spacing_mm: self.point_spacing_mm.unwrap_or(d.point_spacing_mm),
                min_segment_mm: self.min_segment_mm.unwrap_or(d.min_segment_mm),
                min_hole_mm: self.min_hole_mm.unwrap_or(d.min_hole_mm),
                spacing: self.spacing.unwrap_or(d.spacing),
                snake: self.snake.unwrap_or(d.snake),
                cross_angle_deg: self.cross_angle_deg.unwrap_or(d.cross_angle_deg),
                offset_mm: self.offset_mm.unwrap_or(d.offset_mm),
                count: self.count.unwrap_or(d.count),
                axis_point_mm: self.axis_point_mm.unwrap_or(d.axis_point_mm),
                axis: self.axis.unwrap_or(d.axis),
                pitch_mm: self.pitch_mm.unwrap_or(d.pitch_mm),
            },
        })
    }
}

/// A frame given by its origin [mm] and roll-pitch-yaw [deg] (fixed X, Y, Z axes).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FrameSection {
    /// Origin [mm].
    #[serde(deserialize_with = "exact::array::<_, 3>")]
    pub xyz_mm: [Real; 3],
    /// Roll, pitch, yaw [deg].
    #[serde(deserialize_with = "exact::array::<_, 3>")]
    pub rpy_deg: [Real; 3],
}

impl Default for FrameSection {
    fn default() -> Self {
        FrameSection {
            xyz_mm: crate::paper::WORKPIECE_XYZ_M.map(|x| x * 1e3),
            rpy_deg: [0.0; 3],
        }
    }
}

/// `[tool_orientation]` of a helix, line or arc: `mode = "home"` (the flange orientation at q = 0, the
/// default), a fixed orientation in the workpiece frame as `rpy_deg` or `quaternion_wxyz`, or
/// `"normal"`: the tool on the normal of the path's natural surface (the helix's cylinder, with the tool
/// axis pointing at the helix axis; the workpiece x-y plane for the line and the arc), x along the
/// travel, turned by `lead_deg` (about tool y) then `tilt_deg` (about the new tool x).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OrientationSection {
    /// `"home"`, `"fixed"` or `"normal"`.
    pub mode: String,
    /// Lead: a right-hand turn about the tool y axis (mode "normal") [deg].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lead_deg: Option<Real>,
    /// Tilt: then about the new tool x axis (mode "normal") [deg].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tilt_deg: Option<Real>,
    /// Roll, pitch, yaw in the workpiece frame [deg] (mode "fixed").
    #[serde(
        skip_serializing_if = "Option::is_none",
        deserialize_with = "exact::option::<_, 3>"
    )]
    pub rpy_deg: Option<[Real; 3]>,
    /// Unit quaternion, scalar first, in the workpiece frame (mode "fixed").
    #[serde(
        skip_serializing_if = "Option::is_none",
        deserialize_with = "exact::option::<_, 4>"
    )]
    pub quaternion_wxyz: Option<[Real; 4]>,
}

impl Default for OrientationSection {
    fn default() -> Self {
        OrientationSection {
            mode: "home".into(),
            lead_deg: None,
            tilt_deg: None,
            rpy_deg: None,
            quaternion_wxyz: None,
        }
    }
}

/// `[timing]`: the time law.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TimingSection {
    /// `"axial-speed"` (constant speed along the workpiece z axis, the paper's; the default of the
    /// helix, line and arc), `"tcp-speed"`, `"duration"`, or `"passes"` (mesh paths, their default:
    /// `[tool] speed_mm_s` on the passes, `link_speed_mm_s` on approaches and links, smooth blends
    /// at every span end).
    pub law: String,
    /// Speed for the two speed laws [mm/s] (default 2 mm/s, the paper's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speed_mm_s: Option<Real>,
    /// Total duration for the duration law [s].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub duration_s: Option<Real>,
    /// `"constant"` rate (the paper's) or `"smooth"` rest-to-rest.
    pub profile: String,
    /// Joint acceleration limits for laws `"time-optimal"` and `"feed"` [deg/s²] (default: the
    /// robot's `max_accel_deg_s2`; for the IRB120 preset, labelled assumptions).
    #[serde(
        skip_serializing_if = "Option::is_none",
        deserialize_with = "exact::option::<_, 6>"
    )]
    pub max_accel_deg_s2: Option<[Real; 6]>,
    /// Joint jerk limits for laws `"time-optimal"` and `"feed"` [deg/s³] (default: the robot's
    /// `max_jerk_deg_s3`; none: no jerk limit).
    #[serde(
        skip_serializing_if = "Option::is_none",
        deserialize_with = "exact::option::<_, 6>"
    )]
    pub max_jerk_deg_s3: Option<[Real; 6]>,
    /// TCP speed cap for law `"time-optimal"` [mm/s] (default: none).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_tcp_speed_mm_s: Option<Real>,
    /// Grid points of the limit-aware timing (default: refined until the duration settles).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gridpoints: Option<usize>,
}

impl Default for TimingSection {
    fn default() -> Self {
        // The law (by path type) and the speed (for the speed laws only, so that a file saying
        // `law = "duration"` does not inherit a default speed) are filled in by `Config::normalized`.
        TimingSection {
            law: String::new(),
            speed_mm_s: None,
            duration_s: None,
            profile: "constant".into(),
            max_accel_deg_s2: None,
            max_jerk_deg_s3: None,
            max_tcp_speed_mm_s: None,
            gridpoints: None,
        }
    }
}

/// What the limit-aware timing (`[timing] law = "time-optimal"` or `"feed"`) found: `timing` in
/// `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LimitTiming {
    /// `"time-optimal"` or `"feed"`.
    pub law: String,
    /// The feed (law "feed") [mm/s].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub feed_mm_s: Option<Real>,
    /// Duration of the motion [s].
    pub duration_s: Real,
    /// Grid points of the solve.
    pub gridpoints: usize,
    /// Where the path runs below the feed (or the time-optimal speed is bound), and why; arc
    /// lengths [m], speeds [m/s].
    pub slowdowns: Vec<crate::timing::topp::Slowdown>,
    /// The relative duration penalty of the jerk limit over the second-order optimum [-].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub jerk_penalty: Option<Real>,
    /// The check of every limit every 1 ms along the timed path.
    pub certificate: crate::timing::topp::Certificate,
    /// Where the acceleration and jerk limits came from (an assumption is said so).
    pub limits_source: String,
}

/// A limit-aware timing and what it was solved under (to time the same joint path again).
struct LimitSolve {
    solved: crate::timing::topp::CartesianTiming,
    limits: crate::timing::topp::Limits,
    law: crate::timing::topp::Law,
    options: crate::timing::topp::Options,
    source: String,
}

impl LimitSolve {
    /// The summary's `timing` of this solve under law `law_name`.
    fn report(&self, law_name: &str) -> LimitTiming {
        use crate::timing::topp::Law;
        let s = &self.solved.solution;
        LimitTiming {
            law: law_name.to_string(),
            feed_mm_s: match self.law {
                Law::Feed { speed } => Some(speed * 1e3),
                Law::TimeOptimal => None,
            },
            duration_s: s.duration(),
            gridpoints: s.gridpoints,
            slowdowns: s.slowdowns.clone(),
            jerk_penalty: s.jerk_penalty(),
            certificate: s.certificate.clone(),
            limits_source: self.source.clone(),
        }
    }
}

/// `[nodes]`: how many nodes and how their joint states are checked.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NodesSection {
    /// Number of nodes, evenly spaced along the path, ends included (2 to [`bounds::MAX_NODES`];
    /// default 71 on a helix, line or arc).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub count: Option<usize>,
    /// Instead of `count`: the distance between nodes along the path [mm] (the default of mesh
    /// paths: the planner's `point_spacing_mm`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spacing_mm: Option<Real>,
    /// Largest single-joint change between consecutive nodes [deg].
    pub max_step_deg: Real,
    /// Largest Jacobian condition number (2-norm, SI units) at a node.
    pub max_condition: Real,
    /// The first node takes the IK solution nearest this configuration [deg].
    #[serde(deserialize_with = "exact::array::<_, 6>")]
    pub start_reference_deg: [Real; 6],
    /// Cartesian rates at the nodes: "exact" (from the path) or "paper-eq17" (the paper's Eq. 17 and
    /// 20 as printed, wrong, to reproduce its results; helix only).
    pub rates: String,
}

impl Default for NodesSection {
    fn default() -> Self {
        let d = NodeOptions::default();
        NodesSection {
            count: None,
            spacing_mm: None,
            max_step_deg: crate::nodes::DEFAULT_MAX_STEP_DEG,
            max_condition: d.max_condition,
            start_reference_deg: [0.0; 6],
            rates: "exact".into(),
        }
    }
}

/// `[interpolation]`: which methods, and how they are sampled.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InterpolationSection {
    /// Methods to run: any of "linear", "lspb", "quintic", "bspline", "cartesian" (default: all).
    pub methods: Vec<String>,
    /// B-spline degree: 3, 5 or 7.
    pub bspline_degree: usize,
    /// LSPB blend time [s]; absent: 40 % of the median node spacing.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lspb_blend_s: Option<Real>,
    /// Sampling period of the trajectories and of the Cartesian reference [ms] (4 ms: ABB EGM); at
    /// least 0.01 ms and at most the time between two nodes.
    pub sample_period_ms: Real,
    /// Period of the dense limit check between the nodes [ms]; at least 0.01 ms and at most the time
    /// between two nodes.
    pub limit_check_period_ms: Real,
}

impl Default for InterpolationSection {
    fn default() -> Self {
        InterpolationSection {
            methods: MethodKind::ALL
                .iter()
                .map(|m| m.name().to_string())
                .collect(),
            bspline_degree: crate::interp::DEFAULT_DEGREE,
            lspb_blend_s: None,
            sample_period_ms: DEFAULT_SAMPLE_PERIOD_S * 1e3,
            limit_check_period_ms: DEFAULT_LIMIT_CHECK_PERIOD_S * 1e3,
        }
    }
}

/// `[energy]`: the drive-train energy model and its sensitivity study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EnergySection {
    /// Compute torques, power and energy where the robot has inertial and drive-train data; where it
    /// has not, the run says so (terminal, `summary.json` key `energy`, report) and names what the
    /// robot file lacks.
    pub enabled: bool,
    /// Rank the methods under changed drive-train parameters and inertia sets.
    pub sensitivity: bool,
    /// Relative change of each drive-train parameter in the sensitivity study (0.5 = +-50 %).
    pub relative_change: Real,
    /// Other inertia sets for the study: robot files (relative to the configuration file), or
    /// "irb120-rosi" (the ROS-Industrial tensors). Absent: "irb120-rosi" for the irb120 preset, none
    /// otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub inertia_sets: Option<Vec<String>>,
}

impl Default for EnergySection {
    fn default() -> Self {
        EnergySection {
            enabled: true,
            sensitivity: true,
            relative_change: 0.5,
            inertia_sets: None,
        }
    }
}

/// `[export]`: one file per method and format in `out/export/`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ExportSection {
    /// ABB RAPID modules (`<method>.mod`); unset: for every robot but those with the UR-class IK
    /// solver (a UR controller runs URScript, see `urscript`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rapid: Option<bool>,
    /// Module name prefix (the method is appended: `BurnishPath_bspline`).
    pub rapid_module: String,
    /// Procedure name.
    pub rapid_procedure: String,
    /// Resampling period of the RAPID targets [ms].
    pub rapid_period_ms: Real,
    /// Universal Robots URScript programs (`<method>.script`, one `servoj` per period); unset: for
    /// robots with the UR-class IK solver only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub urscript: Option<bool>,
    /// Program name prefix (the method is appended: `burnish_path_bspline`).
    pub urscript_program: String,
    /// Resampling period of the `servoj` targets [ms]: a multiple of 2 ms (the e-series control
    /// period; use 8 ms, the default, or a multiple of it, on a CB3).
    pub urscript_period_ms: Real,
    /// `servoj` lookahead time [ms], 30 to 200 (UR's range).
    pub urscript_lookahead_ms: Real,
    /// `servoj` proportional gain, 100 to 2000 (UR's range).
    pub urscript_gain: Real,
    /// Joint speed of the `movej` approach to the first target [deg/s].
    pub urscript_approach_deg_s: Real,
    /// ROS trajectory_msgs/JointTrajectory JSON (`<method>.json`).
    pub ros_json: bool,
    /// CSV with torques and power per joint (`<method>.csv`).
    pub csv: bool,
}

impl ExportSection {
    /// Whether RAPID modules are written for `robot`: `rapid` as set, or when unset, for every robot
    /// whose IK is not the UR-class solver.
    pub fn writes_rapid(&self, robot: &Robot) -> bool {
        self.rapid.unwrap_or_else(|| !is_ur_class(robot))
    }

    /// Whether URScript programs are written for `robot`: `urscript` as set, or when unset, for
    /// robots whose IK is the UR-class solver (the UR3e/5e/10e/16e structure).
    pub fn writes_urscript(&self, robot: &Robot) -> bool {
        self.urscript.unwrap_or_else(|| is_ur_class(robot))
    }
}

/// The robot's IK is the UR-class solver: the default choice between the RAPID and URScript exports.
fn is_ur_class(robot: &Robot) -> bool {
    robot.ik_solver().kind() == crate::kinematics::ik::SolverKind::Ur
}

impl Default for ExportSection {
    fn default() -> Self {
        ExportSection {
            rapid: None,
            rapid_module: "BurnishPath".into(),
            rapid_procedure: "main".into(),
            rapid_period_ms: DEFAULT_RAPID_PERIOD_MS,
            urscript: None,
            urscript_program: "burnish_path".into(),
            urscript_period_ms: DEFAULT_URSCRIPT_PERIOD_MS,
            urscript_lookahead_ms: 100.0,
            urscript_gain: 300.0,
            urscript_approach_deg_s: 20.0,
            ros_json: true,
            csv: true,
        }
    }
}

/// `[report]`: SVG plots and the HTML report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReportSection {
    /// SVG plots in `out/plots/`.
    pub plots: bool,
    /// The self-contained `out/report.html`.
    pub html: bool,
    /// Frame period of the report's 3D animation [ms].
    pub animation_period_ms: Real,
    /// Monte Carlo samples of the workspace shown in the report and plots (0: none; at most
    /// [`bounds::MAX_REPORT_WORKSPACE_SAMPLES`]).
    pub workspace_samples: usize,
}

impl Default for ReportSection {
    fn default() -> Self {
        ReportSection {
            plots: true,
            html: true,
            animation_period_ms: DEFAULT_ANIMATION_PERIOD_MS,
            workspace_samples: DEFAULT_REPORT_WORKSPACE_SAMPLES,
        }
    }
}

/// Whether and why the energy model runs.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum EnergyPlan {
    /// Torques, power and energy are computed.
    On,
    /// Switched off in the configuration.
    Off,
    /// Not computed because the robot lacks data: the reason, naming what to add.
    Skipped(String),
}

/// A configuration turned into library objects, every value checked, SI units.
#[derive(Debug)]
pub struct Setup {
    /// The robot.
    pub robot: Robot,
    /// The path.
    pub path: Box<dyn BurnishPath>,
    /// The timing on that path.
    pub timing: Timing,
    /// Node options.
    pub nodes: NodeOptions,
    /// The methods to compare.
    pub methods: Vec<MethodKind>,
    /// Their options.
    pub method_options: MethodOptions,
    /// Whether the energy model runs.
    pub energy: EnergyPlan,
    /// Other inertia sets for the sensitivity study: (name, robot).
    pub inertia_sets: Vec<(String, Robot)>,
    /// True when the robot is a built-in preset (its drive train is an assumption).
    pub preset_robot: bool,
    /// The part and its planned job, for a mesh path.
    pub mesh: Option<MeshSetup>,
    /// The limit-aware timing's report (laws "time-optimal" and "feed").
    pub limit_timing: Option<LimitTiming>,
    /// The removal evaluation of `[process]`, when the section is present.
    pub process: Option<ProcessSetup>,
    /// The feed schedule the timing follows (`[process] target` or `target_file`).
    pub schedule: Option<super::schedule::FeedSchedule>,
}

/// The checked `[process]` section in SI units.
#[derive(Debug, Clone)]
pub struct ProcessSetup {
    /// The tool's removal model.
    pub tool: crate::process::Tool,
    /// The removal surface's resolution (grid spacing, mesh sub-step scale) [m].
    pub resolution: Real,
    /// Whether [`resolution`](Self::resolution) is the tool's default (radius / 20): the user gave
    /// no `resolution_mm`, so an error about it says where the value came from.
    pub resolution_is_default: bool,
    /// The workpiece frame in the base frame: its x-y plane is the part surface of a helix, line or
    /// arc job.
    pub base_from_workpiece: crate::math::Pose,
    /// Feed scheduling, when `target` or `target_file` asks for it.
    pub schedule: Option<ScheduleRequest>,
}

/// The feed scheduling asked for by `[process]`, checked, in SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct ScheduleRequest {
    /// What the removal should be.
    pub target: crate::process::config::ScheduleTarget,
    /// Feed bounds `[min, max]` [m/s]: `feed_mm_s`, by default a tenth of the feed to the feed of
    /// law "feed".
    pub feed_bounds: [Real; 2],
    /// Smoothness weight [-] (`None`: the scheduler's default).
    pub smoothness: Option<Real>,
    /// Scheduling passes (`iterations`, default 1).
    pub passes: usize,
}

/// The part of a mesh path and the job planned on it (what the report draws and the summary
/// describes).
#[derive(Debug)]
pub struct MeshSetup {
    /// The tool path (also [`Setup::path`]): approach, passes, departure and links.
    pub path: std::sync::Arc<crate::toolpath::ToolPath>,
    /// The part, in the workpiece frame.
    pub mesh: crate::mesh::Mesh,
    /// The planned job: passes, smooth curves, fidelity.
    pub job: crate::toolpath::Toolpath,
    /// The workpiece frame in the base frame.
    pub base_from_workpiece: crate::math::Pose,
    /// The free-spin search's answer, when the spin is free.
    pub spin: Option<crate::toolpath::FreeSpin>,
}

/// Largest configuration or robot file read [bytes] (16 MiB; real ones are a few kilobytes).
pub const MAX_CONFIG_BYTES: u64 = 16 << 20;

/// Reads a file to a string, with the error naming it. The read is bounded: a path to a device or a
/// pipe (a link to /dev/zero) has no length to check first and would be read until memory ran out.
fn read_text(path: &Path, what: &str) -> Result<String> {
    use std::io::Read;
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(MAX_CONFIG_BYTES + 1).read_to_end(&mut bytes))
        .map_err(|e| Error::io(format!("reading {what} {}", path.display()), &e))?;
    if bytes.len() as u64 > MAX_CONFIG_BYTES {
        return Err(Error::invalid(
            format!("{what} {}", path.display()),
            format!("longer than the limit of {MAX_CONFIG_BYTES} bytes"),
        ));
    }
    String::from_utf8(bytes).map_err(|e| {
        Error::invalid(
            format!("{what} {}", path.display()),
            format!(
                "not UTF-8 text (invalid byte at offset {})",
                e.utf8_error().valid_up_to()
            ),
        )
    })
}

impl Config {
    /// The default experiment (`examples/paper.toml`).
    pub fn paper() -> Config {
        Config::default().normalized()
    }

    /// Parses a configuration's TOML text; `source` names it in errors ("examples/paper.toml").
    ///
    /// # Errors
    /// [`Error::Parse`] naming the line for malformed TOML, unknown keys, wrong types or array
    /// lengths.
    pub fn parse(text: &str, source: &str) -> Result<Config> {
        let mut config: Config = toml::from_str(text).map_err(|e| toml_error(source, text, &e))?;
        config.source = Some(source.to_string());
        Ok(config.normalized())
    }

    /// Reads and parses a configuration file; relative file names in it are resolved against its
    /// folder.
    ///
    /// # Errors
    /// [`Error::Io`] when the file cannot be read; as [`Config::parse`].
    pub fn read(path: &Path) -> Result<Config> {
        let text = read_text(path, "config")?;
        let mut config = Config::parse(&text, &path.display().to_string())?;
        config.base_dir = Some(match path.parent() {
            Some(dir) if !dir.as_os_str().is_empty() => dir.to_path_buf(),
            _ => PathBuf::from("."),
        });
        Ok(config)
    }

    /// Fills in the defaults that depend on other keys: the speed of the paper (2 mm/s) for the speed
    /// laws when none is given, and the path type's defaults. [`Config::parse`] and [`Config::read`]
    /// call it; call it yourself on a configuration built another way (a Python dict).
    pub fn normalized(mut self) -> Config {
        self.path = self.path.normalized();
        let mesh = self.path.kind == "mesh";
        if self.timing.law.is_empty() {
            self.timing.law = if mesh { "passes" } else { "axial-speed" }.into();
        }
        if matches!(self.timing.law.as_str(), "axial-speed" | "tcp-speed")
            && self.timing.speed_mm_s.is_none()
        {
            self.timing.speed_mm_s = Some(DEFAULT_SPEED_MM_S);
        }
        if mesh {
            self.tool.get_or_insert_with(ToolParams::default);
        }
        if self.nodes.count.is_none() && self.nodes.spacing_mm.is_none() {
            if mesh {
                self.nodes.spacing_mm = self.path.point_spacing_mm;
            } else {
                self.nodes.count = Some(NodeOptions::default().count);
            }
        }
        self
    }

    /// The effective configuration as TOML, every default written out.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_else(|e| format!("# cannot print the configuration: {e}\n"))
    }

    /// A file name of the configuration, resolved against [`Config::base_dir`].
    pub fn resolve(&self, file: &Path) -> PathBuf {
        match &self.base_dir {
            Some(dir) if file.is_relative() => dir.join(file),
            _ => file.to_path_buf(),
        }
    }

    /// Builds the robot, path, timing and options, checking every value in the unit of its key and
    /// every implied count against [`super::bounds`].
    ///
    /// # Errors
    /// [`Error::Config`] naming the key and its value (in the key's unit); the robot file's and the
    /// path constructors' errors.
    pub fn build(&self) -> Result<Setup> {
        self.build_unnamed().map_err(|e| match &self.source {
            Some(source) => e.within(crate::error::shorten(source)),
            None => e,
        })
    }

    fn build_unnamed(&self) -> Result<Setup> {
        let robot = self.load_robot()?;
        let frame = {
            let f = &self.workpiece;
            finite_all("workpiece.xyz_mm", &f.xyz_mm)?;
            if let Some(i) = f
                .xyz_mm
                .iter()
                .position(|x| x.abs() > bounds::MAX_DISTANCE_MM)
            {
                return Err(Error::config(
                    format!("workpiece.xyz_mm[{i}]"),
                    format!(
                        "{} mm is beyond any robot's reach (at most {} mm from the base)",
                        num(f.xyz_mm[i]),
                        num(bounds::MAX_DISTANCE_MM)
                    ),
                ));
            }
            finite_all("workpiece.rpy_deg", &f.rpy_deg)?;
            pose_from_xyz_rpy(f.xyz_mm.map(|x| x * 1e-3), f.rpy_deg.map(Real::to_radians))
        };
        let o = &self.tool_orientation;
        let mesh_path = self.path.kind == "mesh";
        if mesh_path && *o != OrientationSection::default() {
            return Err(Error::config(
                "tool_orientation",
                "a mesh path takes its tool orientation from the surface: set lead_deg, tilt_deg and spin in [tool]",
            ));
        }
        if !mesh_path && self.tool.is_some() {
            return Err(Error::config(
                "tool",
                format!(
                    "is for mesh paths ([path] type = \"mesh\"); a {} takes [tool_orientation]",
                    self.path.kind
                ),
            ));
        }
        let angle_keys = o.lead_deg.is_some() || o.tilt_deg.is_some();
        let (orientation, law) = match o.mode.as_str() {
            "home" | "fixed" | "normal" if o.mode != "normal" && angle_keys => {
                return Err(Error::config(
                    "tool_orientation",
                    format!(
                        "lead_deg and tilt_deg turn the tool off the surface normal: set mode = \"normal\" (mode is {})",
                        quote(&o.mode)
                    ),
                ));
            }
            "home" | "normal" => {
                if o.rpy_deg.is_some() || o.quaternion_wxyz.is_some() {
                    return Err(Error::config(
                        "tool_orientation",
                        format!(
                            "mode {} takes no rpy_deg or quaternion_wxyz (set mode = \"fixed\")",
                            quote(&o.mode)
                        ),
                    ));
                }
                let law = if o.mode == "normal" {
                    let lead = o.lead_deg.unwrap_or(0.0);
                    let tilt = o.tilt_deg.unwrap_or(0.0);
                    OrientationLaw::Normal(
                        ToolAngles::from_degrees(lead, tilt)
                            .map_err(|e| e.within("tool_orientation"))?,
                    )
                } else {
                    OrientationLaw::Constant
                };
                (ToolOrientation::Home, law)
            }
            "fixed" => (
                ToolOrientation::Fixed(fixed_orientation(o)?),
                OrientationLaw::Constant,
            ),
            other => {
                return Err(Error::config(
                    "tool_orientation.mode",
                    format!(
                        "must be \"home\", \"fixed\" or \"normal\", got {}",
                        quote(other)
                    ),
                ));
            }
        };
        let placement = Placement {
            base_from_workpiece: frame,
            orientation: orientation.in_base(&robot, &frame),
        };
        let (path, mesh_timing, mesh) = if mesh_path {
            let (path, timing, mesh) = self.build_mesh_path(&robot, frame)?;
            (path, Some(timing), Some(mesh))
        } else {
            (self.build_path(placement, law)?, None, None)
        };
        let n = &self.nodes;
        let count = match (n.count, n.spacing_mm) {
            (Some(_), Some(_)) => {
                return Err(Error::config("nodes", "give count or spacing_mm, not both"));
            }
            (Some(c), None) => c,
            (None, Some(d)) => {
                positive("nodes.spacing_mm", d)?;
                if d * 1e-3 > path.length() {
                    return Err(Error::config(
                        "nodes.spacing_mm",
                        format!(
                            "{} mm is longer than the {} mm path; at most its length",
                            num(d),
                            approx(path.length() * 1e3)
                        ),
                    ));
                }
                let c = (path.length() / (d * 1e-3)).ceil() + 1.0;
                if !(c <= bounds::MAX_NODES as Real) {
                    return Err(Error::config(
                        "nodes.spacing_mm",
                        format!(
                            "{} mm along a {} mm path gives {} nodes; at most {}",
                            num(d),
                            crate::error::approx(path.length() * 1e3),
                            crate::error::approx(c),
                            bounds::MAX_NODES
                        ),
                    ));
                }
                (c as usize).max(2)
            }
            (None, None) => NodeOptions::default().count,
        };
        if !(2..=bounds::MAX_NODES).contains(&count) {
            return Err(Error::config(
                "nodes.count",
                format!("must be 2 to {}, got {count}", bounds::MAX_NODES),
            ));
        }
        positive("nodes.max_step_deg", n.max_step_deg)?;
        if !(n.max_condition.is_finite() && n.max_condition >= 1.0) {
            return Err(Error::config(
                "nodes.max_condition",
                format!(
                    "must be finite and at least 1, got {}",
                    num(n.max_condition)
                ),
            ));
        }
        finite_all("nodes.start_reference_deg", &n.start_reference_deg)?;
        let nodes = NodeOptions {
            count,
            max_step: n.max_step_deg.to_radians(),
            max_condition: n.max_condition,
            start_reference: Joints::from(n.start_reference_deg.map(Real::to_radians)),
            rates: match n.rates.as_str() {
                "exact" => NodeRates::Exact,
                "paper-eq17" => NodeRates::PaperEq17,
                other => {
                    return Err(Error::config(
                        "nodes.rates",
                        format!("must be \"exact\" or \"paper-eq17\", got {}", quote(other)),
                    ));
                }
            },
        };
        let process = self.process_setup(frame)?;
        let (timing, limit_timing, schedule) = match mesh_timing {
            Some(t) if self.timing.law == "passes" => {
                self.check_passes_timing()?;
                (t, None, None)
            }
            _ if matches!(self.timing.law.as_str(), "time-optimal" | "feed") => {
                let solve = self.build_limit_timing(path.as_ref(), &robot, &nodes)?;
                match process
                    .as_ref()
                    .and_then(|p| p.schedule.as_ref().map(|r| (p, r)))
                {
                    None => (
                        solve.solved.timing(),
                        Some(solve.report(&self.timing.law)),
                        None,
                    ),
                    Some((p, request)) => {
                        let (timing, report, schedule) = self.build_schedule(
                            path.as_ref(),
                            mesh.as_ref(),
                            &robot,
                            p,
                            request,
                            &solve,
                        )?;
                        (timing, Some(report), Some(schedule))
                    }
                }
            }
            _ => (self.build_timing(path.as_ref())?, None, None),
        };
        let duration = timing.duration();
        let node_interval_ms = duration / (count - 1) as Real * 1e3;
        let it = &self.interpolation;
        if it.methods.is_empty() {
            return Err(Error::config(
                "interpolation.methods",
                "name at least one method",
            ));
        }
        let mut methods = Vec::new();
        for name in &it.methods {
            let m = MethodKind::parse(name)?;
            if methods.contains(&m) {
                return Err(Error::config(
                    "interpolation.methods",
                    format!("{} is listed twice", quote(name)),
                ));
            }
            methods.push(m);
        }
        if ![3, 5, 7].contains(&it.bspline_degree) {
            return Err(Error::config(
                "interpolation.bspline_degree",
                format!("must be 3, 5 or 7, got {}", it.bspline_degree),
            ));
        }
        for (key, v) in [
            ("interpolation.sample_period_ms", it.sample_period_ms),
            (
                "interpolation.limit_check_period_ms",
                it.limit_check_period_ms,
            ),
        ] {
            if !(v.is_finite() && v >= bounds::MIN_PERIOD_MS) {
                return Err(Error::config(
                    key,
                    format!(
                        "must be at least {} ms, got {}",
                        bounds::MIN_PERIOD_MS,
                        num(v)
                    ),
                ));
            }
            // A period longer than the node spacing would step over nodes: the metrics would come
            // from a few samples and say nothing (robustness-defects.md D25).
            if v > node_interval_ms * (1.0 + 1e-9) {
                return Err(Error::config(
                    key,
                    format!(
                        "{} ms is longer than the time between two nodes ({} ms): sample at least once per node interval",
                        num(v),
                        crate::error::approx(node_interval_ms)
                    ),
                ));
            }
        }
        bounds::check_count(
            "interpolation.sample_period_ms",
            duration,
            it.sample_period_ms * 1e-3,
            bounds::MAX_SAMPLES,
            "samples per trajectory",
        )?;
        bounds::check_count(
            "interpolation.limit_check_period_ms",
            duration,
            it.limit_check_period_ms * 1e-3,
            bounds::MAX_LIMIT_CHECKS,
            "limit-check points per trajectory",
        )?;
        if let Some(b) = it.lspb_blend_s {
            positive("interpolation.lspb_blend_s", b)?;
        }
        let e = &self.energy;
        if !(e.relative_change.is_finite() && e.relative_change > 0.0 && e.relative_change < 1.0) {
            return Err(Error::config(
                "energy.relative_change",
                format!("must lie in (0, 1), got {}", num(e.relative_change)),
            ));
        }
        let energy = match (e.enabled, energy_data_missing(&robot)) {
            (false, _) => EnergyPlan::Off,
            (true, None) => EnergyPlan::On,
            (true, Some(why)) => EnergyPlan::Skipped(why),
        };
        let method_options = MethodOptions {
            bspline_degree: it.bspline_degree,
            lspb_blend_time: it.lspb_blend_s,
            sample_period: it.sample_period_ms * 1e-3,
            limit_check_period: it.limit_check_period_ms * 1e-3,
            energy: energy == EnergyPlan::On,
        };
        let preset_robot = self.robot.file.is_none();
        let sets = match &e.inertia_sets {
            Some(list) => list.clone(),
            None if preset_robot && self.robot.preset == "irb120" => vec!["irb120-rosi".into()],
            None => Vec::new(),
        };
        let mut inertia_sets = Vec::new();
        if energy == EnergyPlan::On && e.sensitivity {
            for name in sets {
                let r = if name == "irb120-rosi" {
                    Robot::irb120_rosi_inertia()
                } else {
                    load_robot_file(&self.resolve(Path::new(&name))).map_err(|err| {
                        err.within(format!("energy.inertia_sets: {}", quote(&name)))
                    })?
                };
                inertia_sets.push((name, r));
            }
        }
        let x = &self.export;
        // Each program's options unless it is switched off; its per-method names and its target
        // count only where programs are written (a UR arm writes no RAPID, other arms no URScript).
        if x.rapid != Some(false) {
            check_rapid_options(x)?;
        }
        if x.writes_rapid(&robot) {
            check_programs(
                (
                    "export.rapid_module",
                    &x.rapid_module,
                    check_rapid_identifier,
                ),
                &methods,
                ("export.rapid_period_ms", x.rapid_period_ms, duration),
                "RAPID targets per module",
            )?;
        }
        if x.urscript != Some(false) {
            check_urscript_options(x)?;
        }
        if x.writes_urscript(&robot) {
            check_programs(
                (
                    "export.urscript_program",
                    &x.urscript_program,
                    check_urscript_identifier,
                ),
                &methods,
                ("export.urscript_period_ms", x.urscript_period_ms, duration),
                "servoj targets per program",
            )?;
        }
        let r = &self.report;
        if !(r.animation_period_ms.is_finite() && r.animation_period_ms >= 1.0) {
            return Err(Error::config(
                "report.animation_period_ms",
                format!("must be at least 1 ms, got {}", num(r.animation_period_ms)),
            ));
        }
        if r.html {
            bounds::check_count(
                "report.animation_period_ms",
                duration,
                r.animation_period_ms * 1e-3,
                bounds::MAX_ANIMATION_FRAMES,
                "animation frames",
            )?;
        }
        if r.workspace_samples > bounds::MAX_REPORT_WORKSPACE_SAMPLES {
            return Err(Error::config(
                "report.workspace_samples",
                format!(
                    "must be at most {}, got {}",
                    bounds::MAX_REPORT_WORKSPACE_SAMPLES,
                    r.workspace_samples
                ),
            ));
        }
        Ok(Setup {
            robot,
            path,
            timing,
            nodes,
            methods,
            method_options,
            energy,
            inertia_sets,
            preset_robot,
            mesh,
            limit_timing,
            process,
            schedule,
        })
    }

    /// Feed scheduling: the schedule on the planned path, then the same joint path timed again with
    /// the scheduled feed as the TCP speed cap.
    fn build_schedule(
        &self,
        path: &dyn BurnishPath,
        mesh: Option<&MeshSetup>,
        robot: &Robot,
        process: &ProcessSetup,
        request: &ScheduleRequest,
        solve: &LimitSolve,
    ) -> Result<(Timing, LimitTiming, super::schedule::FeedSchedule)> {
        let surface = super::schedule::job_surface(
            path,
            mesh.map(|m| (&m.mesh, &m.base_from_workpiece)),
            process,
        )
        .map_err(|e| e.within("feed scheduling ([process])"))?;
        let spans = mesh.map(|m| m.path.spans());
        let mut schedule = super::schedule::schedule(
            path,
            spans,
            surface,
            process,
            request,
            self.base_dir.as_deref(),
        )
        .map_err(|e| e.within("feed scheduling ([process])"))?;
        let retimed = solve
            .solved
            .retimed(
                robot,
                &solve.limits,
                solve.law,
                &schedule.profile,
                &solve.options,
            )
            .map_err(|e| {
                e.within(format!(
                    "timing the scheduled feed (law \"{}\")",
                    self.timing.law
                ))
            })?;
        schedule.summary.unscheduled_duration_s = solve.solved.solution.duration();
        schedule.summary.scheduled_duration_s = retimed.solution.duration();
        let retimed = LimitSolve {
            solved: retimed,
            limits: solve.limits,
            law: solve.law,
            options: solve.options,
            source: solve.source.clone(),
        };
        Ok((
            retimed.solved.timing(),
            retimed.report(&self.timing.law),
            schedule,
        ))
    }

    /// The `[process]` section checked and in SI units, if present.
    ///
    /// # Errors
    /// [`Error::Config`] naming the `process.*` key of a missing, conflicting or out-of-domain
    /// value, and for scheduling keys without a target or a target without a limit-aware timing law.
    fn process_setup(&self, frame: crate::math::Pose) -> Result<Option<ProcessSetup>> {
        let Some(p) = &self.process else {
            return Ok(None);
        };
        // The tool's own errors name the bare key; in the experiment file it sits in [process].
        let in_section = |e: Error| e.in_section("process");
        let tool = p.tool_spec().tool().map_err(in_section)?;
        let resolution = p.resolution().map_err(in_section)?;
        let resolution_is_default = p.resolution_mm.is_none();
        let schedule = match p.schedule_target().map_err(in_section)? {
            None => {
                for (key, set) in [
                    ("process.feed_mm_s", p.feed_mm_s.is_some()),
                    ("process.smoothness", p.smoothness.is_some()),
                    ("process.iterations", p.iterations.is_some()),
                    ("process.depth_um", p.depth_um.is_some()),
                ] {
                    if set {
                        return Err(Error::config(
                            key,
                            "is for feed scheduling: set target = \"uniform\" (with depth_um) or \
                             target_file",
                        ));
                    }
                }
                None
            }
            Some(target) => {
                if !matches!(self.timing.law.as_str(), "feed" | "time-optimal") {
                    return Err(Error::config(
                        "process.target",
                        format!(
                            "feed scheduling times the path within the robot's limits: set [timing] \
                             law = \"feed\" (or \"time-optimal\" with process.feed_mm_s); law is {}",
                            quote(&self.timing.law)
                        ),
                    ));
                }
                if matches!(target, crate::process::config::ScheduleTarget::File(_))
                    && p.depth_um.is_some()
                {
                    return Err(Error::config(
                        "process.depth_um",
                        "is the uniform target's depth; a target_file gives its own map",
                    ));
                }
                let default = match (self.timing.law.as_str(), self.timing.speed_mm_s) {
                    ("feed", Some(v)) if v.is_finite() && v > 0.0 => [v * 1e-4, v * 1e-3],
                    _ => {
                        if p.feed_mm_s.is_none() {
                            return Err(Error::config(
                                "process.feed_mm_s",
                                "law \"time-optimal\" has no feed to schedule around: give the \
                                 feed bounds [min, max]",
                            ));
                        }
                        [0.0, 0.0]
                    }
                };
                let feed_bounds = p.feed_bounds(default).map_err(in_section)?;
                if let Some(m) = p.smoothness
                    && !(m.is_finite() && m >= 0.0)
                {
                    return Err(Error::config(
                        "process.smoothness",
                        format!("must be finite and non-negative, got {}", num(m)),
                    ));
                }
                let passes = p.iterations.unwrap_or(1);
                if !(1..=super::bounds::MAX_SCHEDULE_PASSES).contains(&passes) {
                    return Err(Error::config(
                        "process.iterations",
                        format!(
                            "must be 1 to {}, got {passes}",
                            super::bounds::MAX_SCHEDULE_PASSES
                        ),
                    ));
                }
                Some(ScheduleRequest {
                    target,
                    feed_bounds,
                    smoothness: p.smoothness,
                    passes,
                })
            }
        };
        Ok(Some(ProcessSetup {
            tool,
            resolution,
            resolution_is_default,
            base_from_workpiece: frame,
            schedule,
        }))
    }

    /// The robot of the `[robot]` section.
    ///
    /// # Errors
    /// An unknown preset; the robot file's errors, naming the file.
    pub fn load_robot(&self) -> Result<Robot> {
        let r = &self.robot;
        let (base, tip) = (r.base_link.as_deref(), r.tip_link.as_deref());
        match &r.file {
            Some(file) => {
                let path = self.resolve(file);
                let urdf = path
                    .extension()
                    .and_then(|e| e.to_str())
                    .is_some_and(|e| e.eq_ignore_ascii_case("urdf"));
                if urdf {
                    Robot::from_urdf_file(&path, base, tip)
                        .map_err(|e| e.within(format!("robot file {}", path.display())))
                } else if base.is_some() || tip.is_some() {
                    Err(Error::config(
                        "robot.base_link",
                        "base_link and tip_link choose the chain of a URDF (file = \"*.urdf\")",
                    ))
                } else {
                    load_robot_file(&path)
                }
            }
            None => {
                if base.is_some() || tip.is_some() {
                    return Err(Error::config(
                        "robot.base_link",
                        "base_link and tip_link choose the chain of a URDF (file = \"*.urdf\"); the presets run from base_link to tool0",
                    ));
                }
                Robot::preset(&r.preset).map_err(|e| match e {
                    Error::Config { reason, .. } => Error::Config {
                        key: "robot.preset".into(),
                        reason,
                    },
                    other => other,
                })
            }
        }
    }

    /// The mesh path of `[path] type = "mesh"` and `[tool]`: the part loaded and placed, the job
    /// planned, the spin chosen, the composite path and its pass timing.
    fn build_mesh_path(
        &self,
        robot: &Robot,
        frame: crate::math::Pose,
    ) -> Result<(Box<dyn BurnishPath>, Timing, MeshSetup)> {
        let spec = self.path.mesh_spec()?;
        let tool = self.tool.clone().unwrap_or_default();
        let base_dir = self.base_dir.clone().unwrap_or_else(|| PathBuf::from("."));
        let job = spec
            .build(&base_dir, &tool, robot, frame)
            .map_err(|e| e.within("path"))?;
        let timing = Timing::from_scaling(std::sync::Arc::new(job.timing));
        let path = std::sync::Arc::new(job.path);
        Ok((
            Box::new(path.clone()),
            timing,
            MeshSetup {
                path,
                mesh: job.mesh,
                job: job.job,
                base_from_workpiece: frame,
                spin: job.spin,
            },
        ))
    }

    /// The `[timing]` of law "passes": the speeds live in `[tool]`.
    fn check_passes_timing(&self) -> Result<()> {
        let t = &self.timing;
        if t.speed_mm_s.is_some() || t.duration_s.is_some() || t.profile != "constant" {
            return Err(Error::config(
                "timing",
                "law \"passes\" takes its speeds from [tool] (speed_mm_s, link_speed_mm_s, blend_time_s); remove speed_mm_s, duration_s and profile here",
            ));
        }
        Ok(())
    }

    fn build_path(
        &self,
        placement: Placement,
        law: OrientationLaw,
    ) -> Result<Box<dyn BurnishPath>> {
        let p = &self.path;
        p.check_keys()?;
        let need = |key: &str, v: Option<Real>| {
            v.ok_or_else(|| {
                Error::config(
                    format!("path.{key}"),
                    format!("path type \"{}\" needs it", p.kind),
                )
            })
        };
        let need3 = |key: &str, v: Option<[Real; 3]>| {
            v.ok_or_else(|| {
                Error::config(
                    format!("path.{key}"),
                    format!("path type \"{}\" needs it", p.kind),
                )
            })
        };
        Ok(match p.kind.as_str() {
            "helix" => {
                let radius = positive("path.radius_mm", need("radius_mm", p.radius_mm)?)?;
                within_part("path.radius_mm", radius)?;
                let pitch = positive("path.pitch_mm", need("pitch_mm", p.pitch_mm)?)?;
                within_part("path.pitch_mm", pitch)?;
                let turns = positive("path.turns", need("turns", p.turns)?)?;
                let start = finite(
                    "path.start_angle_deg",
                    need("start_angle_deg", p.start_angle_deg)?,
                )?;
                let hand = match p.handedness.as_deref().unwrap_or("right") {
                    "right" => Handedness::Right,
                    "left" => Handedness::Left,
                    other => {
                        return Err(Error::config(
                            "path.handedness",
                            format!("must be \"right\" or \"left\", got {}", quote(other)),
                        ));
                    }
                };
                Box::new(
                    Helix::new(
                        radius * 1e-3,
                        pitch * 1e-3,
                        turns,
                        start.to_radians(),
                        hand,
                        placement,
                    )?
                    .with_orientation(law),
                )
            }
            "line" => {
                let a = need3("start_mm", p.start_mm)?;
                let b = need3("end_mm", p.end_mm)?;
                finite_all("path.start_mm", &a)?;
                finite_all("path.end_mm", &b)?;
                within_part3("path.start_mm", &a)?;
                within_part3("path.end_mm", &b)?;
                if a == b {
                    return Err(Error::config(
                        "path.end_mm",
                        "must differ from path.start_mm (a line needs a length)",
                    ));
                }
                Box::new(
                    Line::new(Vec3::from(a) * 1e-3, Vec3::from(b) * 1e-3, placement)?
                        .with_orientation(law)?,
                )
            }
            _ => {
                let centre = need3("centre_mm", p.centre_mm)?;
                finite_all("path.centre_mm", &centre)?;
                within_part3("path.centre_mm", &centre)?;
                let radius = positive("path.radius_mm", need("radius_mm", p.radius_mm)?)?;
                within_part("path.radius_mm", radius)?;
                let start = finite(
                    "path.start_angle_deg",
                    need("start_angle_deg", p.start_angle_deg)?,
                )?;
                let sweep = need("sweep_deg", p.sweep_deg)?;
                if !(sweep.is_finite() && sweep != 0.0) {
                    return Err(Error::config(
                        "path.sweep_deg",
                        format!("must be finite and non-zero, got {}", num(sweep)),
                    ));
                }
                Box::new(
                    Arc::new(
                        Vec3::from(centre) * 1e-3,
                        radius * 1e-3,
                        start.to_radians(),
                        sweep.to_radians(),
                        placement,
                    )?
                    .with_orientation(law),
                )
            }
        })
    }

    /// Laws `"time-optimal"` and `"feed"`: the path solved into joint space on the nodes' IK
    /// branch and timed within the robot's speed, acceleration (and jerk) limits
    /// ([`crate::timing::topp::time_cartesian`]), rest to rest.
    fn build_limit_timing(
        &self,
        path: &dyn BurnishPath,
        robot: &Robot,
        nodes: &NodeOptions,
    ) -> Result<LimitSolve> {
        use crate::timing::topp::{self, Law, Limits, Options};
        let t = &self.timing;
        if t.duration_s.is_some() {
            return Err(Error::config(
                "timing.duration_s",
                format!("not used by law \"{}\"", t.law),
            ));
        }
        if t.profile != "constant" {
            return Err(Error::config(
                "timing.profile",
                format!(
                    "law \"{}\" makes its own speed profile; remove profile",
                    t.law
                ),
            ));
        }
        let law = if t.law == "feed" {
            if t.max_tcp_speed_mm_s.is_some() {
                return Err(Error::config(
                    "timing.max_tcp_speed_mm_s",
                    "law \"feed\" caps the TCP speed at speed_mm_s; remove max_tcp_speed_mm_s",
                ));
            }
            let v = t
                .speed_mm_s
                .ok_or_else(|| Error::config("timing.speed_mm_s", "law \"feed\" needs the feed"))?;
            let speed = in_limit_range("timing.speed_mm_s", v, 1e-3, "mm/s")?;
            // The motion must fit the longest one the samplers take; a feed of 1e-6 mm/s was
            // refused later under the internal name certify_period.
            let duration = path.length() / speed;
            if duration > crate::experiment::bounds::MAX_DURATION_S {
                return Err(Error::config(
                    "timing.speed_mm_s",
                    format!(
                        "{} mm/s takes {} s over the {} mm path, longer than {} s; raise the feed",
                        num(v),
                        approx(duration),
                        approx(path.length() * 1e3),
                        num(crate::experiment::bounds::MAX_DURATION_S)
                    ),
                ));
            }
            Law::Feed { speed }
        } else {
            if t.speed_mm_s.is_some() {
                return Err(Error::config(
                    "timing.speed_mm_s",
                    "not used by law \"time-optimal\" (a TCP cap is max_tcp_speed_mm_s)",
                ));
            }
            Law::TimeOptimal
        };
        let mut limits = Limits::from_robot(robot);
        let deg = |key: &str, v: [Real; 6]| -> Result<Joints> {
            let unit = if key.ends_with("s3") {
                "deg/s³"
            } else {
                "deg/s²"
            };
            for (j, x) in v.iter().enumerate() {
                in_limit_range(&format!("timing.{key}[{j}]"), *x, 1f64.to_radians(), unit)?;
            }
            Ok(Joints::from(v.map(Real::to_radians)))
        };
        let mut source = Vec::new();
        if let Some(a) = t.max_accel_deg_s2 {
            limits.qdd_max = Some(deg("max_accel_deg_s2", a)?);
            source.push("acceleration from [timing] max_accel_deg_s2");
        } else if limits.qdd_max.is_some() {
            source.push("acceleration from the robot");
        }
        if let Some(j) = t.max_jerk_deg_s3 {
            limits.qddd_max = Some(deg("max_jerk_deg_s3", j)?);
            source.push("jerk from [timing] max_jerk_deg_s3");
        } else if limits.qddd_max.is_some() {
            source.push("jerk from the robot");
        }
        if limits.qdd_max.is_none() {
            match crate::robot::assumed_accel(&self.robot.preset, robot) {
                Some((a, why)) if self.robot.file.is_none() => {
                    limits.qdd_max = Some(a);
                    source.push(why);
                }
                _ => {
                    return Err(Error::config(
                        "timing.law",
                        format!(
                            "\"{}\" needs joint acceleration limits: give max_accel_deg_s2 for every joint in the robot file or in [timing]",
                            t.law
                        ),
                    ));
                }
            }
        }
        if let Some(v) = t.max_tcp_speed_mm_s {
            limits.tcp_speed_max = Some(in_limit_range(
                "timing.max_tcp_speed_mm_s",
                v,
                1e-3,
                "mm/s",
            )?);
        }
        let options = Options {
            gridpoints: t.gridpoints,
            ..Options::default()
        };
        let solved = topp::time_cartesian(path, robot, nodes, &limits, law, &options)
            .map_err(|e| e.within(format!("timing (law \"{}\")", t.law)))?;
        Ok(LimitSolve {
            solved,
            limits,
            law,
            options,
            source: source.join("; "),
        })
    }

    fn build_timing(&self, path: &dyn BurnishPath) -> Result<Timing> {
        let t = &self.timing;
        let profile = match t.profile.as_str() {
            "constant" => Profile::Constant,
            "smooth" => Profile::Smooth,
            other => {
                return Err(Error::config(
                    "timing.profile",
                    format!("must be \"constant\" or \"smooth\", got {}", quote(other)),
                ));
            }
        };
        for (key, given) in [
            ("max_accel_deg_s2", t.max_accel_deg_s2.is_some()),
            ("max_jerk_deg_s3", t.max_jerk_deg_s3.is_some()),
            ("max_tcp_speed_mm_s", t.max_tcp_speed_mm_s.is_some()),
            ("gridpoints", t.gridpoints.is_some()),
        ] {
            if given {
                return Err(Error::config(
                    format!("timing.{key}"),
                    format!(
                        "is for laws \"time-optimal\" and \"feed\"; law \"{}\" does not use it",
                        t.law
                    ),
                ));
            }
        }
        let law = match t.law.as_str() {
            "axial-speed" | "tcp-speed" => {
                if t.duration_s.is_some() {
                    return Err(Error::config(
                        "timing.duration_s",
                        format!(
                            "not used by law \"{}\" (remove it or set law = \"duration\")",
                            t.law
                        ),
                    ));
                }
                let v = t.speed_mm_s.ok_or_else(|| {
                    Error::config(
                        "timing.speed_mm_s",
                        format!("law \"{}\" needs a speed", t.law),
                    )
                })?;
                let v = positive("timing.speed_mm_s", v)? * 1e-3;
                if t.law == "axial-speed" {
                    TimeLaw::AxialSpeed(v)
                } else {
                    TimeLaw::TcpSpeed(v)
                }
            }
            "duration" => {
                if t.speed_mm_s.is_some() {
                    return Err(Error::config(
                        "timing.speed_mm_s",
                        "not used by law \"duration\" (remove it or choose a speed law)",
                    ));
                }
                let d = t.duration_s.ok_or_else(|| {
                    Error::config("timing.duration_s", "law \"duration\" needs a duration")
                })?;
                TimeLaw::Duration(positive("timing.duration_s", d)?)
            }
            "passes" => {
                return Err(Error::config(
                    "timing.law",
                    "\"passes\" times a mesh tool path ([path] type = \"mesh\")",
                ));
            }
            other => {
                return Err(Error::config(
                    "timing.law",
                    format!(
                        "must be \"axial-speed\", \"tcp-speed\", \"duration\", \"passes\", \"time-optimal\" or \"feed\", got {}",
                        quote(other)
                    ),
                ));
            }
        };
        let timing = law.timing(path, profile)?;
        let d = timing.duration();
        let key = match law {
            TimeLaw::Duration(_) => "timing.duration_s",
            _ => "timing.speed_mm_s",
        };
        if !(d.is_finite() && d <= bounds::MAX_DURATION_S) {
            return Err(Error::config(
                key,
                format!(
                    "gives a motion of {} s on {}; at most {} s",
                    crate::error::approx(d),
                    path.describe(),
                    num(bounds::MAX_DURATION_S)
                ),
            ));
        }
        if d < bounds::MIN_DURATION_S {
            return Err(Error::config(
                key,
                format!(
                    "gives a motion of {} s on {}; at least {} s",
                    crate::error::approx(d),
                    path.describe(),
                    num(bounds::MIN_DURATION_S)
                ),
            ));
        }
        Ok(timing)
    }
}

/// What the robot lacks for the energy model, naming what to add; `None` when it has everything.
pub fn energy_data_missing(robot: &Robot) -> Option<String> {
    if !robot.has_inertia() {
        return Some(format!(
            "robot {} has no inertial data (add mass_kg, com_mm and inertia_kg_m2 to every [[joint]] of its robot file)",
            quote(robot.name())
        ));
    }
    if let Some(j) = robot.dynamics().drives.iter().position(Option::is_none) {
        return Some(format!(
            "robot {} has no drive train for joint {} (add a [joint.drive] table to every [[joint]] of its robot file)",
            quote(robot.name()),
            j + 1
        ));
    }
    None
}

/// Loads a robot file (TOML).
///
/// # Errors
/// [`Error::Io`] when it cannot be read; its parse and validation errors, naming the file.
pub fn load_robot_file(path: &Path) -> Result<Robot> {
    let source = format!("robot file {}", path.display());
    let text = read_text(path, "robot file")?;
    let file = toml::from_str::<crate::robot::RobotFile>(&text)
        .map_err(|e| toml_error(&source, &text, &e))?;
    file.build().map_err(|e| e.within(source))
}

/// An ASCII letter, then ASCII letters, digits or underscores: the identifiers of RAPID and URScript
/// alike.
fn is_identifier(name: &str) -> bool {
    name.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
        && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// Longest identifier RAPID accepts [characters].
pub const RAPID_MAX_IDENT: usize = 32;

/// Checks that `name` is a RAPID identifier: a letter, then letters, digits or underscores, at most
/// [`RAPID_MAX_IDENT`] characters (RAPID reference manual, "Identifiers"); `key` names the setting in
/// the error.
///
/// # Errors
/// [`Error::Config`] naming the key and the (quoted, shortened) value.
pub fn check_rapid_identifier(key: &str, name: &str) -> Result<()> {
    if !is_identifier(name) {
        return Err(Error::config(
            key,
            format!(
                "{} is not a RAPID identifier (a letter, then letters, digits or _)",
                quote(name)
            ),
        ));
    }
    if name.len() > RAPID_MAX_IDENT {
        return Err(Error::config(
            key,
            format!(
                "{} has {} characters; RAPID identifiers have at most {RAPID_MAX_IDENT}",
                quote(name),
                name.len()
            ),
        ));
    }
    Ok(())
}

/// A name check of the controller programs' identifiers: `(key, name)`.
type IdentifierCheck = fn(&str, &str) -> Result<()>;

/// The programs one export writes per method: each name, `prefix_<method>`, passes `check`, and a
/// program of `duration` [s] resampled every `period_ms` has at most [`bounds::MAX_RAPID_TARGETS`]
/// targets (`what` names them in the error).
fn check_programs(
    (name_key, prefix, check): (&str, &str, IdentifierCheck),
    methods: &[MethodKind],
    (period_key, period_ms, duration): (&str, Real, Real),
    what: &str,
) -> Result<()> {
    for m in methods {
        check(name_key, &format!("{prefix}_{}", m.name()))?;
    }
    bounds::check_count(
        period_key,
        duration,
        period_ms * 1e-3,
        bounds::MAX_RAPID_TARGETS,
        what,
    )
}

/// Checks the RAPID keys of `[export]`: the module and procedure names and a period of at least
/// 1 ms.
///
/// # Errors
/// [`Error::Config`] naming the key and the value.
fn check_rapid_options(x: &ExportSection) -> Result<()> {
    check_rapid_identifier("export.rapid_module", &x.rapid_module)?;
    check_rapid_identifier("export.rapid_procedure", &x.rapid_procedure)?;
    if !(x.rapid_period_ms.is_finite() && x.rapid_period_ms >= 1.0) {
        return Err(Error::config(
            "export.rapid_period_ms",
            format!("must be at least 1 ms, got {}", num(x.rapid_period_ms)),
        ));
    }
    Ok(())
}

/// Checks that `name` is a URScript identifier: a letter, then ASCII letters, digits or underscores
/// (URScript manual, "Variables and types"); `key` names the setting in the error.
///
/// # Errors
/// [`Error::Config`] naming the key and the (quoted, shortened) value.
pub fn check_urscript_identifier(key: &str, name: &str) -> Result<()> {
    if !is_identifier(name) || name.len() > 63 {
        return Err(Error::config(
            key,
            format!(
                "{} is not a URScript name (a letter, then letters, digits or _, at most 63)",
                quote(name)
            ),
        ));
    }
    Ok(())
}

/// Checks the URScript keys of `[export]`: the program name, a period that is a whole number of
/// 2 ms control steps (the controller rounds `servoj`'s time to its period, so another value would
/// stretch or shrink the motion), and the lookahead, gain and approach speed within UR's ranges.
///
/// # Errors
/// [`Error::Config`] naming the key and the value.
pub fn check_urscript_options(x: &ExportSection) -> Result<()> {
    check_urscript_identifier("export.urscript_program", &x.urscript_program)?;
    let p = x.urscript_period_ms;
    let steps = p / 2.0;
    if !(p.is_finite() && p >= 2.0 && (steps - steps.round()).abs() < 1e-9) {
        return Err(Error::config(
            "export.urscript_period_ms",
            format!(
                "must be a whole number of 2 ms control steps (2, 4, 8, ...), got {}",
                num(p)
            ),
        ));
    }
    for (key, v, lo, hi, unit) in [
        (
            "export.urscript_lookahead_ms",
            x.urscript_lookahead_ms,
            30.0,
            200.0,
            " ms",
        ),
        ("export.urscript_gain", x.urscript_gain, 100.0, 2000.0, ""),
        (
            "export.urscript_approach_deg_s",
            x.urscript_approach_deg_s,
            0.1,
            180.0,
            " deg/s",
        ),
    ] {
        if !(v.is_finite() && (lo..=hi).contains(&v)) {
            return Err(Error::config(
                key,
                format!("must lie in [{lo}, {hi}]{unit}, got {}", num(v)),
            ));
        }
    }
    Ok(())
}

/// The fixed orientation of a `[tool_orientation]` section: exactly one of rpy_deg, quaternion_wxyz.
fn fixed_orientation(o: &OrientationSection) -> Result<UnitQuaternion<Real>> {
    match (o.rpy_deg, o.quaternion_wxyz) {
        (Some(_), Some(_)) => Err(Error::config(
            "tool_orientation",
            "give rpy_deg or quaternion_wxyz, not both",
        )),
        (None, None) => Err(Error::config(
            "tool_orientation",
            "mode \"fixed\" needs rpy_deg or quaternion_wxyz",
        )),
        (Some(rpy), None) => {
            finite_all("tool_orientation.rpy_deg", &rpy)?;
            let r = rpy.map(Real::to_radians);
            Ok(UnitQuaternion::from_euler_angles(r[0], r[1], r[2]))
        }
        (None, Some(q)) => {
            finite_all("tool_orientation.quaternion_wxyz", &q)?;
            let quat = Quaternion::new(q[0], q[1], q[2], q[3]);
            let norm = quat.norm();
            if (norm - 1.0).abs() > 1e-6 {
                return Err(Error::config(
                    "tool_orientation.quaternion_wxyz",
                    format!("must have unit norm, got norm {}", num(norm)),
                ));
            }
            Ok(UnitQuaternion::from_quaternion(quat))
        }
    }
}

fn finite_all(key: &str, xs: &[Real]) -> Result<()> {
    match xs.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(Error::config(
            format!("{key}[{i}]"),
            format!("must be finite, got {}", num(xs[i])),
        )),
        None => Ok(()),
    }
}

fn finite(key: &str, v: Real) -> Result<Real> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Error::config(
            key,
            format!("must be finite, got {}", num(v)),
        ))
    }
}

/// [`within_part`] for each coordinate of a point [mm].
fn within_part3(key: &str, v: &[Real; 3]) -> Result<()> {
    for (i, &x) in v.iter().enumerate() {
        within_part(&format!("{key}[{i}]"), x)?;
    }
    Ok(())
}

/// A limit given in the unit of its key (`to_si` converts it), checked against the range the time
/// scaling takes ([`crate::timing::topp::LIMIT_RANGE`], SI) in that unit, so that the message names
/// the user's key and value and not the converted limit (`limits.qdd_max[2]: 1.745e298`). Returns
/// the SI value.
fn in_limit_range(key: &str, v: Real, to_si: Real, unit: &str) -> Result<Real> {
    let v = positive(key, v)?;
    let (lo, hi) = crate::timing::topp::LIMIT_RANGE;
    let si = v * to_si;
    if si < lo || si > hi {
        return Err(Error::config(
            key,
            format!(
                "{} {unit} is outside {} to {} {unit}",
                num(v),
                approx(lo / to_si),
                approx(hi / to_si)
            ),
        ));
    }
    Ok(si)
}

fn positive(key: &str, v: Real) -> Result<Real> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(Error::config(
            key,
            format!("must be finite and positive, got {}", num(v)),
        ))
    }
}
