//! The experiment configuration of `burnish plan`: TOML with the units in the key names, every key
//! optional with the default experiment of paper-notes.md, unknown keys rejected.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, anyhow, bail};
use burnish::Robot;
use burnish::experiment::{MethodKind, MethodOptions};
use burnish::math::{Joints, Real, Vec3, pose_from_xyz_rpy};
use burnish::nodes::{NodeOptions, NodeRates};
use burnish::path::{
    Arc, Handedness, Helix, Line, Path as BurnishPath, Placement, ToolOrientation,
};
use burnish::robot::RobotFile;
use burnish::timing::{Profile, TimeLaw, Timing};
use nalgebra::{Quaternion, UnitQuaternion};
use serde::{Deserialize, Serialize};

/// The whole configuration file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct Config {
    /// Which robot.
    pub robot: RobotSection,
    /// Path geometry.
    pub path: PathSection,
    /// The workpiece frame in the robot base frame (the paper's Eq. 11).
    pub workpiece: FrameSection,
    /// Tool orientation along the path (constant).
    pub tool_orientation: OrientationSection,
    /// Time law.
    pub timing: TimingSection,
    /// Nodes and their checks.
    pub nodes: NodesSection,
    /// Joint interpolation through the nodes and sampling.
    pub interpolation: InterpolationSection,
    /// Motor power and energy.
    pub energy: EnergySection,
    /// Files for controllers and other tools.
    pub export: ExportSection,
    /// Plots and the HTML report.
    pub report: ReportSection,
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
    /// Sampling period of the trajectories and of the Cartesian reference [ms] (4 ms: ABB EGM).
    pub sample_period_ms: Real,
    /// Period of the dense limit check between the nodes [ms].
    pub limit_check_period_ms: Real,
}

impl Default for InterpolationSection {
    fn default() -> Self {
        InterpolationSection {
            methods: MethodKind::ALL
                .iter()
                .map(|m| m.name().to_string())
                .collect(),
            bspline_degree: burnish::interp::DEFAULT_DEGREE,
            lspb_blend_s: None,
            sample_period_ms: burnish::experiment::DEFAULT_SAMPLE_PERIOD_S * 1e3,
            limit_check_period_ms: burnish::experiment::DEFAULT_LIMIT_CHECK_PERIOD_S * 1e3,
        }
    }
}

/// `[energy]`: the drive-train energy model and its sensitivity study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EnergySection {
    /// Compute torques, power and energy (needs inertial and drive data in the robot file).
    pub enabled: bool,
    /// Rank the methods under changed drive-train parameters and inertia sets.
    pub sensitivity: bool,
    /// Relative change of each drive-train parameter in the sensitivity study (0.5 = +-50 %).
    pub relative_change: Real,
    /// Other inertia sets for the study: robot files, or "irb120-rosi" (the ROS-Industrial tensors).
    /// Absent: "irb120-rosi" for the irb120 preset, none otherwise.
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
    /// ABB RAPID modules (`<method>.mod`).
    pub rapid: bool,
    /// Module name prefix (the method is appended: `BurnishPath_bspline`).
    pub rapid_module: String,
    /// Procedure name.
    pub rapid_procedure: String,
    /// Resampling period of the RAPID targets [ms].
    pub rapid_period_ms: Real,
    /// ROS trajectory_msgs/JointTrajectory JSON (`<method>.json`).
    pub ros_json: bool,
    /// CSV with torques and power per joint (`<method>.csv`).
    pub csv: bool,
}

impl Default for ExportSection {
    fn default() -> Self {
        ExportSection {
            rapid: true,
            rapid_module: "BurnishPath".into(),
            rapid_procedure: "main".into(),
            rapid_period_ms: burnish_report::export::RAPID_DEFAULT_PERIOD_S * 1e3,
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
    /// Monte Carlo samples of the workspace shown in the report and plots (0: none).
    pub workspace_samples: usize,
}

impl Default for ReportSection {
    fn default() -> Self {
        ReportSection {
            plots: true,
            html: true,
            animation_period_ms: 40.0,
            workspace_samples: 20_000,
        }
    }
}

/// `[robot]`: a built-in preset or a robot file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotSection {
    /// Built-in robot: `"irb120"`. Ignored when `file` is set.
    pub preset: String,
    /// A robot file (TOML), relative to the configuration file.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub file: Option<PathBuf>,
}

impl Default for RobotSection {
    fn default() -> Self {
        RobotSection {
            preset: "irb120".into(),
            file: None,
        }
    }
}

/// `[path]`: the TCP path in the workpiece frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "kebab-case", deny_unknown_fields)]
pub enum PathSection {
    /// A helix about the workpiece z axis (Eq. 10).
    Helix {
        /// Radius [mm].
        #[serde(default = "default_radius")]
        radius_mm: Real,
        /// Advance per turn along +z [mm].
        #[serde(default = "default_pitch")]
        pitch_mm: Real,
        /// Number of turns.
        #[serde(default = "default_turns")]
        turns: Real,
        /// Angle of the first point about z, from the workpiece x axis [deg].
        #[serde(default)]
        start_angle_deg: Real,
        /// `"right"` (counter-clockwise about +z) or `"left"`.
        #[serde(default = "default_handedness")]
        handedness: String,
    },
    /// A straight line.
    Line {
        /// Start point in the workpiece frame [mm].
        start_mm: [Real; 3],
        /// End point in the workpiece frame [mm].
        end_mm: [Real; 3],
    },
    /// A circular arc in the workpiece xy plane.
    Arc {
        /// Centre in the workpiece frame [mm].
        #[serde(default)]
        centre_mm: [Real; 3],
        /// Radius [mm].
        radius_mm: Real,
        /// Angle of the first point about z [deg].
        #[serde(default)]
        start_angle_deg: Real,
        /// Swept angle, positive counter-clockwise about +z [deg].
        sweep_deg: Real,
    },
}

fn default_radius() -> Real {
    100.0
}
fn default_pitch() -> Real {
    60.0
}
fn default_turns() -> Real {
    1.0
}
fn default_handedness() -> String {
    "right".into()
}

impl Default for PathSection {
    fn default() -> Self {
        PathSection::Helix {
            radius_mm: default_radius(),
            pitch_mm: default_pitch(),
            turns: default_turns(),
            start_angle_deg: 0.0,
            handedness: default_handedness(),
        }
    }
}

/// A frame given by its origin [mm] and roll-pitch-yaw [deg] (fixed X, Y, Z axes).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FrameSection {
    /// Origin [mm].
    pub xyz_mm: [Real; 3],
    /// Roll, pitch, yaw [deg].
    pub rpy_deg: [Real; 3],
}

impl Default for FrameSection {
    fn default() -> Self {
        FrameSection {
            xyz_mm: [200.0, 300.0, 400.0],
            rpy_deg: [0.0; 3],
        }
    }
}

/// `[tool_orientation]`: `mode = "home"` (the flange orientation at q = 0, the default) or a fixed
/// orientation in the workpiece frame as `rpy_deg` or `quaternion_wxyz`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OrientationSection {
    /// `"home"` or `"fixed"`.
    pub mode: String,
    /// Roll, pitch, yaw in the workpiece frame [deg] (mode "fixed").
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rpy_deg: Option<[Real; 3]>,
    /// Unit quaternion, scalar first, in the workpiece frame (mode "fixed").
    #[serde(skip_serializing_if = "Option::is_none")]
    pub quaternion_wxyz: Option<[Real; 4]>,
}

impl Default for OrientationSection {
    fn default() -> Self {
        OrientationSection {
            mode: "home".into(),
            rpy_deg: None,
            quaternion_wxyz: None,
        }
    }
}

/// `[timing]`: the time law.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TimingSection {
    /// `"axial-speed"` (constant speed along the workpiece z axis, the paper's), `"tcp-speed"` or
    /// `"duration"`.
    pub law: String,
    /// Speed for the two speed laws [mm/s].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speed_mm_s: Option<Real>,
    /// Total duration for the duration law [s].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub duration_s: Option<Real>,
    /// `"constant"` rate (the paper's) or `"smooth"` rest-to-rest.
    pub profile: String,
}

impl Default for TimingSection {
    fn default() -> Self {
        // The speed is filled in by `Config::normalized` only for the speed laws, so that a file
        // saying `law = "duration"` does not inherit a default speed.
        TimingSection {
            law: "axial-speed".into(),
            speed_mm_s: None,
            duration_s: None,
            profile: "constant".into(),
        }
    }
}

/// `[nodes]`: how many nodes and how their joint states are checked.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NodesSection {
    /// Number of nodes, evenly spaced along the path, ends included.
    pub count: usize,
    /// Largest single-joint change between consecutive nodes [deg].
    pub max_step_deg: Real,
    /// Largest Jacobian condition number (2-norm, SI units) at a node.
    pub max_condition: Real,
    /// The first node takes the IK solution nearest this configuration [deg].
    pub start_reference_deg: [Real; 6],
    /// Cartesian rates at the nodes: "exact" (from the path) or "paper-eq17" (the paper's Eq. 17 and
    /// 20 as printed, wrong, to reproduce its results; helix only).
    pub rates: String,
}

impl Default for NodesSection {
    fn default() -> Self {
        let d = NodeOptions::default();
        NodesSection {
            count: d.count,
            max_step_deg: d.max_step.to_degrees(),
            max_condition: d.max_condition,
            start_reference_deg: [0.0; 6],
            rates: "exact".into(),
        }
    }
}

/// A configuration turned into library objects.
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
    /// Other inertia sets for the sensitivity study: (name, robot).
    pub inertia_sets: Vec<(String, Robot)>,
}

/// Turns a toml error into one line naming the source, the line and the table.
fn toml_error(source: &str, text: &str, e: &toml::de::Error) -> anyhow::Error {
    let mut location = source.to_string();
    if let Some(span) = e.span() {
        let start = span.start.min(text.len());
        let line_no = text[..start].matches('\n').count() + 1;
        let line = text.lines().nth(line_no - 1).unwrap_or("").trim();
        location = format!("{source}, line {line_no} `{line}`");
    }
    anyhow!("{location}: {}", e.message().replace('\n', " ").trim())
}

impl Config {
    /// Parses a configuration file's text; `source` names it in errors.
    pub fn parse(text: &str, source: &str) -> Result<Config> {
        let config: Config = toml::from_str(text).map_err(|e| toml_error(source, text, &e))?;
        Ok(config.normalized())
    }

    /// Fills in the defaults that depend on other keys: the speed of the paper (2 mm/s) for the speed
    /// laws when none is given.
    pub fn normalized(mut self) -> Config {
        if matches!(self.timing.law.as_str(), "axial-speed" | "tcp-speed")
            && self.timing.speed_mm_s.is_none()
        {
            self.timing.speed_mm_s = Some(crate::DEFAULT_SPEED_MM_S);
        }
        self
    }

    /// Reads and parses a configuration file.
    pub fn read(path: &Path) -> Result<Config> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("reading config {}", path.display()))?;
        let mut config = Config::parse(&text, &path.display().to_string())?;
        // Robot files are relative to the configuration file.
        if let Some(file) = &config.robot.file
            && file.is_relative()
            && let Some(dir) = path.parent()
        {
            config.robot.file = Some(dir.join(file));
        }
        Ok(config)
    }

    /// The effective configuration as TOML, every default written out.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_else(|e| format!("# cannot print the configuration: {e}\n"))
    }

    /// Builds the robot, path, timing and node options, checking every value.
    pub fn build(&self) -> Result<Setup> {
        let robot = load_robot(&self.robot)?;
        let frame = {
            let f = &self.workpiece;
            check_all("workpiece.xyz_mm", &f.xyz_mm)?;
            check_all("workpiece.rpy_deg", &f.rpy_deg)?;
            pose_from_xyz_rpy(f.xyz_mm.map(|x| x * 1e-3), f.rpy_deg.map(Real::to_radians))
        };
        let o = &self.tool_orientation;
        let orientation = match o.mode.as_str() {
            "home" => {
                if o.rpy_deg.is_some() || o.quaternion_wxyz.is_some() {
                    bail!(
                        "tool_orientation: mode \"home\" takes no rpy_deg or quaternion_wxyz (set mode = \"fixed\")"
                    );
                }
                ToolOrientation::Home
            }
            "fixed" => ToolOrientation::Fixed(fixed_orientation(o)?),
            other => bail!("tool_orientation.mode: must be \"home\" or \"fixed\", got \"{other}\""),
        };
        let placement = Placement {
            base_from_workpiece: frame,
            orientation: orientation.in_base(&robot, &frame),
        };
        let path: Box<dyn BurnishPath> = match &self.path {
            PathSection::Helix {
                radius_mm,
                pitch_mm,
                turns,
                start_angle_deg,
                handedness,
            } => {
                let hand = match handedness.as_str() {
                    "right" => Handedness::Right,
                    "left" => Handedness::Left,
                    other => {
                        bail!("path.handedness: must be \"right\" or \"left\", got \"{other}\"")
                    }
                };
                Box::new(Helix::new(
                    radius_mm * 1e-3,
                    pitch_mm * 1e-3,
                    *turns,
                    start_angle_deg.to_radians(),
                    hand,
                    placement,
                )?)
            }
            PathSection::Line { start_mm, end_mm } => Box::new(Line::new(
                Vec3::from(*start_mm) * 1e-3,
                Vec3::from(*end_mm) * 1e-3,
                placement,
            )?),
            PathSection::Arc {
                centre_mm,
                radius_mm,
                start_angle_deg,
                sweep_deg,
            } => Box::new(Arc::new(
                Vec3::from(*centre_mm) * 1e-3,
                radius_mm * 1e-3,
                start_angle_deg.to_radians(),
                sweep_deg.to_radians(),
                placement,
            )?),
        };
        let t = &self.timing;
        let profile = match t.profile.as_str() {
            "constant" => Profile::Constant,
            "smooth" => Profile::Smooth,
            other => bail!("timing.profile: must be \"constant\" or \"smooth\", got \"{other}\""),
        };
        let law = match t.law.as_str() {
            "axial-speed" | "tcp-speed" => {
                if t.duration_s.is_some() {
                    bail!(
                        "timing.duration_s: not used by law \"{}\" (remove it or set law = \"duration\")",
                        t.law
                    );
                }
                let v = t
                    .speed_mm_s
                    .ok_or_else(|| anyhow!("timing.speed_mm_s: law \"{}\" needs a speed", t.law))?
                    * 1e-3;
                if t.law == "axial-speed" {
                    TimeLaw::AxialSpeed(v)
                } else {
                    TimeLaw::TcpSpeed(v)
                }
            }
            "duration" => {
                if t.speed_mm_s.is_some() {
                    bail!(
                        "timing.speed_mm_s: not used by law \"duration\" (remove it or choose a speed law)"
                    );
                }
                TimeLaw::Duration(t.duration_s.ok_or_else(|| {
                    anyhow!("timing.duration_s: law \"duration\" needs a duration")
                })?)
            }
            other => bail!(
                "timing.law: must be \"axial-speed\", \"tcp-speed\" or \"duration\", got \"{other}\""
            ),
        };
        let timing = law.timing(path.as_ref(), profile)?;
        let n = &self.nodes;
        check_all("nodes.start_reference_deg", &n.start_reference_deg)?;
        let nodes = NodeOptions {
            count: n.count,
            max_step: n.max_step_deg.to_radians(),
            max_condition: n.max_condition,
            start_reference: Joints::from(n.start_reference_deg.map(Real::to_radians)),
            rates: match n.rates.as_str() {
                "exact" => NodeRates::Exact,
                "paper-eq17" => NodeRates::PaperEq17,
                other => bail!("nodes.rates: must be \"exact\" or \"paper-eq17\", got \"{other}\""),
            },
        };
        let it = &self.interpolation;
        if it.methods.is_empty() {
            bail!("interpolation.methods: name at least one method");
        }
        let mut methods = Vec::new();
        for name in &it.methods {
            let m = MethodKind::parse(name)?;
            if methods.contains(&m) {
                bail!("interpolation.methods: \"{name}\" is listed twice");
            }
            methods.push(m);
        }
        if ![3, 5, 7].contains(&it.bspline_degree) {
            bail!(
                "interpolation.bspline_degree: must be 3, 5 or 7, got {}",
                it.bspline_degree
            );
        }
        for (key, v) in [
            ("interpolation.sample_period_ms", it.sample_period_ms),
            (
                "interpolation.limit_check_period_ms",
                it.limit_check_period_ms,
            ),
        ] {
            if !(v.is_finite() && v >= 0.01) {
                bail!("{key}: must be at least 0.01 ms, got {v}");
            }
        }
        if let Some(b) = it.lspb_blend_s
            && !(b.is_finite() && b > 0.0)
        {
            bail!("interpolation.lspb_blend_s: must be finite and positive, got {b}");
        }
        let method_options = MethodOptions {
            bspline_degree: it.bspline_degree,
            lspb_blend_time: it.lspb_blend_s,
            sample_period: it.sample_period_ms * 1e-3,
            limit_check_period: it.limit_check_period_ms * 1e-3,
            energy: self.energy.enabled,
        };
        let e = &self.energy;
        if !(e.relative_change.is_finite() && e.relative_change > 0.0 && e.relative_change < 1.0) {
            bail!(
                "energy.relative_change: must lie in (0, 1), got {}",
                e.relative_change
            );
        }
        let sets = match &e.inertia_sets {
            Some(list) => list.clone(),
            None if self.robot.file.is_none() && self.robot.preset == "irb120" => {
                vec!["irb120-rosi".into()]
            }
            None => Vec::new(),
        };
        let mut inertia_sets = Vec::new();
        for name in sets {
            let r = if name == "irb120-rosi" {
                Robot::irb120_rosi_inertia()
            } else {
                load_robot_file(Path::new(&name))
                    .with_context(|| format!("energy.inertia_sets: \"{name}\""))?
            };
            inertia_sets.push((name, r));
        }
        let x = &self.export;
        if x.rapid {
            burnish_report::export::check_rapid_identifier("export.rapid_module", &x.rapid_module)?;
            burnish_report::export::check_rapid_identifier(
                "export.rapid_procedure",
                &x.rapid_procedure,
            )?;
            for m in &methods {
                burnish_report::export::check_rapid_identifier(
                    "export.rapid_module",
                    &format!("{}_{}", x.rapid_module, m.name()),
                )?;
            }
            if !(x.rapid_period_ms.is_finite() && x.rapid_period_ms >= 1.0) {
                bail!(
                    "export.rapid_period_ms: must be at least 1 ms, got {}",
                    x.rapid_period_ms
                );
            }
        }
        let r = &self.report;
        if !(r.animation_period_ms.is_finite() && r.animation_period_ms >= 1.0) {
            bail!(
                "report.animation_period_ms: must be at least 1 ms, got {}",
                r.animation_period_ms
            );
        }
        Ok(Setup {
            robot,
            path,
            timing,
            nodes,
            methods,
            method_options,
            inertia_sets,
        })
    }
}

/// The fixed orientation of a `[tool_orientation]` section: exactly one of rpy_deg, quaternion_wxyz.
fn fixed_orientation(o: &OrientationSection) -> Result<UnitQuaternion<Real>> {
    match (o.rpy_deg, o.quaternion_wxyz) {
        (Some(_), Some(_)) => bail!("tool_orientation: give rpy_deg or quaternion_wxyz, not both"),
        (None, None) => bail!("tool_orientation: mode \"fixed\" needs rpy_deg or quaternion_wxyz"),
        (Some(rpy), None) => {
            check_all("tool_orientation.rpy_deg", &rpy)?;
            let r = rpy.map(Real::to_radians);
            Ok(UnitQuaternion::from_euler_angles(r[0], r[1], r[2]))
        }
        (None, Some(q)) => {
            check_all("tool_orientation.quaternion_wxyz", &q)?;
            let quat = Quaternion::new(q[0], q[1], q[2], q[3]);
            let norm = quat.norm();
            if (norm - 1.0).abs() > 1e-6 {
                bail!("tool_orientation.quaternion_wxyz: must have unit norm, got norm {norm:.9}");
            }
            Ok(UnitQuaternion::from_quaternion(quat))
        }
    }
}

fn check_all(key: &str, xs: &[Real]) -> Result<()> {
    if let Some(i) = xs.iter().position(|x| !x.is_finite()) {
        bail!("{key}[{i}]: must be finite, got {}", xs[i]);
    }
    Ok(())
}

/// Loads the robot of a `[robot]` section.
pub fn load_robot(section: &RobotSection) -> Result<Robot> {
    match &section.file {
        Some(path) => load_robot_file(path),
        None => match section.preset.as_str() {
            "irb120" => Ok(Robot::irb120()),
            other => bail!("robot.preset: unknown preset \"{other}\" (available: \"irb120\")"),
        },
    }
}

/// Loads a robot file.
pub fn load_robot_file(path: &Path) -> Result<Robot> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("reading robot file {}", path.display()))?;
    let file = toml::from_str::<RobotFile>(&text)
        .map_err(|e| toml_error(&format!("robot file {}", path.display()), &text, &e))?;
    file.build()
        .with_context(|| format!("robot file {}", path.display()))
}
