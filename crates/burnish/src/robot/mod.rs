//! The robot model: a 6-axis serial chain ([`SerialChain`]: six revolute joints, each a fixed
//! transform from its parent and an axis, between a base and a flange transform), joint limits, a tool
//! (TCP) transform on the flange, inertial and drive data. Modified-DH (Craig) and standard-DH tables
//! ([`RobotFile`]) and URDF ([`urdf`]) are input formats converted to it; the built-in robots are in
//! [`preset_names`], and [`load`] reads any of the three.
//!
//! A [`Robot`] is model data, immutable and validated once, at construction: the numbers are finite
//! and the ranges ordered. What the solvers need is derived from that data into their own types (the
//! canonical modified-DH form and kinematic kernel, the IK solver chosen for the axes' structure, the
//! rigid-body model), each built from the model's parts, so per-pose work never re-checks it.

pub mod chain;
mod describe;
mod file;
mod presets;
pub mod urdf;
mod urdf_schema;

use std::sync::Arc;

use crate::dynamics::model::{DynamicParams, RigidModel};
use crate::error::{Error, Result};
use crate::kinematics::forward::Kinematics;
use crate::kinematics::ik::{IkSolver, SolverKind};
use crate::kinematics::ik_numeric::NumericOptions;
use crate::kinematics::select::{Detection, select};
use crate::math::{DOF, Joints, Pose, Real, Vec3};

pub use chain::{ChainJoint, SerialChain};
pub use describe::{DetectionDescription, IkCheck, JointDescription, RobotDescription};
pub use file::{DriveEntry, JointEntry, PayloadEntry, RobotFile, ToolEntry};
pub use presets::{IRB120_ASSUMED_RAMP_S, assumed_accel, load, preset_names, preset_text};

use chain::Canonical;

/// The IRB120 robot file with the ROS-I inertia set, `crates/burnish/robots/irb120-rosi-inertia.toml`.
const IRB120_ROSI_INERTIA_TOML: &str = include_str!("../../robots/irb120-rosi-inertia.toml");

/// Joint ranges beyond this many radians (100 turns) are rejected as input errors [rad].
pub const MAX_RANGE_RAD: Real = 200.0 * std::f64::consts::PI;

/// How the link table is to be read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Convention {
    /// Modified DH (Craig): `T_i = RotX(alpha_{i-1}) TransX(a_{i-1}) RotZ(theta_i) TransZ(d_i)`, the paper's
    /// Eq. 1. Joint `i` turns about the z axis of frame `i`.
    ModifiedDh,
    /// Standard DH: `T_i = RotZ(theta_i) TransZ(d_i) TransX(a_i) RotX(alpha_i)`. Joint `i` turns about the
    /// z axis of frame `i-1`.
    StandardDh,
}

impl Convention {
    /// The name used in robot files: `"mdh"` or `"dh"`.
    pub fn file_name(self) -> &'static str {
        match self {
            Convention::ModifiedDh => "mdh",
            Convention::StandardDh => "dh",
        }
    }
}

/// One row of the link table (one per joint), in SI units.
///
/// For [`Convention::ModifiedDh`] `alpha` and `a` are the paper's `alpha_{i-1}` and `a_{i-1}`; for
/// [`Convention::StandardDh`] they are `alpha_i` and `a_i`. The joint angle is `theta_i = q_i + theta_offset`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Link {
    /// Link twist [rad].
    pub alpha: Real,
    /// Link length [m].
    pub a: Real,
    /// Offset added to the joint coordinate to give the table's theta [rad].
    pub theta_offset: Real,
    /// Link offset [m].
    pub d: Real,
}

/// Range and rate limits of one joint, in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimit {
    /// Lower end of the range [rad].
    pub min: Real,
    /// Upper end of the range [rad].
    pub max: Real,
    /// Maximum speed [rad/s].
    pub max_speed: Real,
    /// Maximum acceleration [rad/s²], if known.
    pub max_accel: Option<Real>,
    /// Maximum jerk [rad/s³], if known.
    pub max_jerk: Option<Real>,
    /// Maximum joint torque [N m], if known (URDF `effort`).
    pub max_effort: Option<Real>,
}

impl JointLimit {
    /// True if `q` lies in the range (with [`crate::math::RANGE_SLACK`]).
    #[inline]
    pub fn contains(&self, q: Real) -> bool {
        q >= self.min - crate::math::RANGE_SLACK && q <= self.max + crate::math::RANGE_SLACK
    }

    /// True if the range is at least one full turn wide, so a joint angle has several representatives.
    pub fn is_multi_turn(&self) -> bool {
        self.max - self.min >= std::f64::consts::TAU
    }
}

/// A validated 6-axis serial robot.
///
/// # Example
/// ```
/// use burnish::{Robot, Joints};
/// let robot = Robot::irb120();
/// let flange = robot.forward(&Joints::zeros());
/// // The IRB120's flange sits at (374, 0, 630) mm at the home pose.
/// assert!((flange.translation.vector - nalgebra::Vector3::new(0.374, 0.0, 0.630)).norm() < 1e-12);
/// ```
#[derive(Debug, Clone)]
pub struct Robot {
    name: String,
    /// How `links` is read.
    convention: Convention,
    /// The table the robot was built from, or the canonical MDH table of its chain.
    links: [Link; DOF],
    /// The general model every input converts to.
    chain: SerialChain,
    /// Built from a chain (URDF) rather than a table.
    from_chain: bool,
    /// Read from a URDF (errors name its links).
    pub(crate) urdf: bool,
    limits: [JointLimit; DOF],
    flange_from_tool: Pose,
    dynamics: DynamicParams,
    // Derived at construction, each from the model data above.
    /// The chain's canonical modified-DH form.
    pub(crate) canonical: Canonical,
    /// The kinematic kernel (FK, Jacobian).
    pub(crate) kin: Kinematics,
    /// The IK solver chosen at load.
    pub(crate) ik: Arc<dyn IkSolver>,
    /// Which solver was asked for (`None`: the first that applies), and the numeric settings.
    ik_choice: Option<SolverKind>,
    numeric: NumericOptions,
    /// How the solver was chosen.
    detection: Detection,
    /// The wrist centre in the TCP frame when the wrist is spherical (axes 4-6 meet) [m]: the Jacobian
    /// then inverts through it (two 3x3 inverses).
    pub(crate) wrist_centre: Option<Vec3>,
    /// The kernel form of the inertial data, `None` while some link has none.
    pub(crate) rigid: Option<RigidModel>,
}

impl Robot {
    /// Builds and validates a robot, without inertial or drive-train data (add them with
    /// [`Robot::with_dynamics`]).
    ///
    /// # Errors
    /// [`Error::Config`] for non-finite table entries, `min > max`, a non-positive speed limit. Any
    /// table loads: the IK solver is the first of OPW-class, UR-class and numeric that applies
    /// ([`Robot::ik_detection`] says why).
    pub fn new(
        name: impl Into<String>,
        convention: Convention,
        links: [Link; DOF],
        limits: [JointLimit; DOF],
        flange_from_tool: Pose,
    ) -> Result<Robot> {
        for (i, l) in links.iter().enumerate() {
            for (key, v) in [
                ("alpha", l.alpha),
                ("a", l.a),
                ("theta_offset", l.theta_offset),
                ("d", l.d),
            ] {
                if !v.is_finite() {
                    return Err(Error::config(
                        format!("joint[{}].{key}", i + 1),
                        format!("must be finite, got {v}"),
                    ));
                }
            }
        }
        Robot::assemble(
            name.into(),
            convention,
            links,
            SerialChain::from_table(convention, &links),
            false,
            Canonical::of_table(convention, &links),
            limits,
            flange_from_tool,
        )
    }

    /// Builds and validates a robot from a general serial chain (see [`SerialChain`]; the URDF
    /// importer produces one), without inertial or drive-train data.
    ///
    /// # Errors
    /// [`Error::Config`] for non-finite transforms, axes that are not unit vectors, `min > max`, a
    /// non-positive speed limit; [`Error::Structure`] for a degenerate chain.
    pub fn from_chain(
        name: impl Into<String>,
        chain: SerialChain,
        limits: [JointLimit; DOF],
        flange_from_tool: Pose,
    ) -> Result<Robot> {
        chain.validate()?;
        let canonical = chain.canonical()?;
        Robot::assemble(
            name.into(),
            Convention::ModifiedDh,
            canonical.links,
            chain,
            true,
            canonical,
            limits,
            flange_from_tool,
        )
    }

    /// A modified-DH table between fixed `base` (MDH frame 0 in the base frame) and `flange` (the
    /// flange in MDH frame 6) transforms: the general-chain form of robot files.
    pub(crate) fn from_mdh(
        name: String,
        links: [Link; DOF],
        base: Pose,
        flange: Pose,
        limits: [JointLimit; DOF],
        flange_from_tool: Pose,
    ) -> Result<Robot> {
        let mut chain = SerialChain::from_table(Convention::ModifiedDh, &links);
        chain.base = base;
        chain.flange = flange;
        chain.validate()?;
        let mut canonical = Canonical::of_table(Convention::ModifiedDh, &links);
        canonical.base = base;
        canonical.flange = flange;
        let mut robot = Robot::new(
            name,
            Convention::ModifiedDh,
            links,
            limits,
            Pose::identity(),
        )?;
        robot.chain = chain;
        robot.canonical = canonical;
        robot.from_chain = true;
        robot.with_tool(flange_from_tool)
    }

    /// Validates the limits and the tool and derives the solver data.
    fn assemble(
        name: String,
        convention: Convention,
        links: [Link; DOF],
        chain: SerialChain,
        from_chain: bool,
        canonical: Canonical,
        limits: [JointLimit; DOF],
        flange_from_tool: Pose,
    ) -> Result<Robot> {
        validate_limits(&limits)?;
        let t = flange_from_tool.translation.vector;
        let r = flange_from_tool.rotation.coords;
        if !(t.iter().all(|x| x.is_finite()) && r.iter().all(|x| x.is_finite())) {
            return Err(Error::config("tool", "transform must be finite"));
        }
        let kin = Kinematics::new(&canonical, &flange_from_tool);
        let selected = select(&kin, &limits, None, NumericOptions::default())?;
        Ok(Robot {
            name,
            convention,
            links,
            chain,
            from_chain,
            urdf: false,
            limits,
            flange_from_tool,
            dynamics: DynamicParams::default(),
            canonical,
            wrist_centre: selected.wrist_centre,
            ik: selected.solver,
            ik_choice: None,
            numeric: NumericOptions::default(),
            detection: selected.detection,
            kin,
            rigid: None,
        })
    }

    /// The ABB IRB120 (3 kg / 0.58 m): the paper's Table 1 (modified DH), with the data-sheet ranges and
    /// speeds of ABB ROB0149EN_D, flange as TCP; CAD inertial data (irb120.md section 2.6: ROS-I masses
    /// and centres of mass, SolidWorks-exporter tensors) and an ASSUMED drive train (irb120.md section
    /// 3.4: gear ratios 120/120/120/100/100/80, no regeneration); see `robots/irb120.toml`.
    pub fn irb120() -> Robot {
        presets::irb120()
    }

    /// A copy of this robot with another IK solver: `Some(kind)` forces one (for example the numeric
    /// solver on an arm that has an analytic one, to compare them), `None` takes the first that
    /// applies (OPW, UR, numeric); `numeric` sets the numeric solver's restarts and iterations.
    ///
    /// # Errors
    /// [`Error::Structure`] when a forced analytic solver does not apply, naming the axes.
    pub fn with_ik(&self, kind: Option<SolverKind>, numeric: NumericOptions) -> Result<Robot> {
        let selected = select(&self.kin, &self.limits, kind, numeric)?;
        let mut robot = self.clone();
        robot.ik = selected.solver;
        robot.detection = selected.detection;
        robot.wrist_centre = selected.wrist_centre;
        robot.ik_choice = kind;
        robot.numeric = numeric;
        Ok(robot)
    }

    /// How the IK solver was chosen: the solver, why the analytic classes do or do not apply, and
    /// the OPW parameters where the chain has the OPW form.
    pub fn ik_detection(&self) -> &Detection {
        &self.detection
    }

    /// The IRB120 with the ROS-Industrial URDF's inertial data as published (irb120.md section 2.1,
    /// the upper-bound tensors and the 0.137 kg link-6 placeholder), for sensitivity studies; same
    /// kinematics and drive train as [`Robot::irb120`]. See `robots/irb120-rosi-inertia.toml`.
    pub fn irb120_rosi_inertia() -> Robot {
        static CELL: std::sync::OnceLock<Robot> = std::sync::OnceLock::new();
        CELL.get_or_init(|| {
            // Checked by the test suite, like the main preset: a failure is a build defect.
            Robot::from_toml_str(IRB120_ROSI_INERTIA_TOML)
                .expect("embedded IRB120 robot file is valid")
        })
        .clone()
    }

    /// Parses a robot file (TOML, units in the key names; see [`RobotFile`]).
    ///
    /// # Errors
    /// [`Error::Config`] naming the key for malformed TOML, unknown keys, a wrong joint count, non-finite
    /// numbers or `min > max` (any structure loads, see [`Robot::new`]).
    pub fn from_toml_str(text: &str) -> Result<Robot> {
        RobotFile::parse(text)?.build()
    }

    /// The robot's display name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// How the link table is read.
    pub fn convention(&self) -> Convention {
        self.convention
    }

    /// The link table, one row per joint: the table the robot was built from, or for a robot built
    /// from a chain (URDF) the modified-DH table of its canonical form, which sits between
    /// [`Robot::mdh_base`] and [`Robot::mdh_flange`].
    pub fn links(&self) -> &[Link; DOF] {
        &self.links
    }

    /// The general serial-chain model of the robot (for a table, the chain it converts to).
    pub fn chain(&self) -> &SerialChain {
        &self.chain
    }

    /// True when the robot was built from a chain (URDF) rather than a table.
    pub fn is_from_chain(&self) -> bool {
        self.from_chain
    }

    /// MDH frame 0 of the canonical form in the base frame (the identity for tables) [m].
    pub fn mdh_base(&self) -> &Pose {
        &self.canonical.base
    }

    /// The flange in MDH frame 6 of the canonical form (the identity for MDH tables;
    /// `TransX(a_6) RotX(alpha_6)` for DH tables) [m].
    pub fn mdh_flange(&self) -> &Pose {
        &self.canonical.flange
    }

    /// True when `other` has the same kinematics (the same canonical chain and tool), so that
    /// inertial data of one fit the other.
    pub fn same_kinematics(&self, other: &Robot) -> bool {
        self.canonical == other.canonical && self.flange_from_tool == other.flange_from_tool
    }

    /// Range and rate limits per joint.
    pub fn limits(&self) -> &[JointLimit; DOF] {
        &self.limits
    }

    /// The tool (TCP) frame in the flange frame.
    pub fn flange_from_tool(&self) -> &Pose {
        &self.flange_from_tool
    }

    /// A copy of this robot with another tool transform (inertial and drive data kept).
    ///
    /// # Errors
    /// As [`Robot::new`].
    pub fn with_tool(&self, flange_from_tool: Pose) -> Result<Robot> {
        self.reassembled(self.limits, flange_from_tool)
    }

    /// A copy of this robot with other joint limits (ranges, speeds and the optional rate and effort
    /// limits; kinematics, tool, inertial and drive data kept), e.g. a preset's ranges narrowed to a
    /// cell's safe zone. The IK solver is chosen again, as at load.
    ///
    /// # Errors
    /// As [`Robot::new`]: [`Error::Config`] naming the joint and the value of the first invalid limit.
    pub fn with_limits(&self, limits: [JointLimit; DOF]) -> Result<Robot> {
        self.reassembled(limits, self.flange_from_tool)
    }

    /// This robot rebuilt with `limits` and `flange_from_tool`, the rest of its data kept.
    fn reassembled(&self, limits: [JointLimit; DOF], flange_from_tool: Pose) -> Result<Robot> {
        Robot::assemble(
            self.name.clone(),
            self.convention,
            self.links,
            self.chain.clone(),
            self.from_chain,
            self.canonical.clone(),
            limits,
            flange_from_tool,
        )
        .map(|mut r| {
            r.urdf = self.urdf;
            r
        })?
        .with_dynamics(self.dynamics.clone())?
        .with_ik(self.ik_choice, self.numeric)
    }

    /// A copy of this robot with inertial data, payload, gravity and drive trains (see
    /// [`DynamicParams`]; link bodies in the link frames of the table, the payload in the flange frame).
    /// Data may be partial: the kinematics never needs them, and the dynamics names what is missing.
    ///
    /// # Errors
    /// [`Error::Config`] naming the key and value of the first invalid entry
    /// ([`DynamicParams::validate`]): non-finite values, negative masses, tensors that are not
    /// positive semi-definite or break the triangle inequality, drive parameters out of their domain.
    pub fn with_dynamics(&self, dynamics: DynamicParams) -> Result<Robot> {
        dynamics.validate()?;
        let mut robot = self.clone();
        robot.rigid = RigidModel::derive(&self.canonical, &dynamics);
        robot.dynamics = dynamics;
        Ok(robot)
    }

    /// The inertial data, payload, gravity and drive trains, as given (see [`Robot::with_dynamics`]).
    pub fn dynamics(&self) -> &DynamicParams {
        &self.dynamics
    }

    /// True if every link has inertial data, so the rigid-body dynamics can run.
    pub fn has_inertia(&self) -> bool {
        self.rigid.is_some()
    }

    /// The first joint whose value lies outside its range, as an [`Error::JointLimit`].
    pub fn check_ranges(&self, q: &Joints) -> Result<()> {
        for i in 0..DOF {
            let l = &self.limits[i];
            if !l.contains(q[i]) {
                return Err(Error::JointLimit {
                    joint: i + 1,
                    value: q[i],
                    min: l.min,
                    max: l.max,
                });
            }
        }
        Ok(())
    }

    /// The robot file (TOML) that describes this robot.
    pub fn to_toml_string(&self) -> String {
        RobotFile::from_robot(self).to_toml_string()
    }
}

/// Checks ranges, speeds and the optional rate and effort limits.
fn validate_limits(limits: &[JointLimit; DOF]) -> Result<()> {
    for (i, l) in limits.iter().enumerate() {
        let key = |k: &str| format!("joint[{}].{k}", i + 1);
        if !l.min.is_finite() || !l.max.is_finite() {
            return Err(Error::config(
                key("range"),
                format!("must be finite, got [{}, {}]", l.min, l.max),
            ));
        }
        if l.min.abs() > MAX_RANGE_RAD || l.max.abs() > MAX_RANGE_RAD {
            return Err(Error::config(
                key("range"),
                format!(
                    "[{:.1}, {:.1}] deg exceeds +-{:.0} deg",
                    l.min.to_degrees(),
                    l.max.to_degrees(),
                    MAX_RANGE_RAD.to_degrees()
                ),
            ));
        }
        if l.min > l.max {
            return Err(Error::config(
                key("min"),
                format!(
                    "min {:.4} deg is greater than max {:.4} deg",
                    l.min.to_degrees(),
                    l.max.to_degrees()
                ),
            ));
        }
        if !(l.max_speed.is_finite() && l.max_speed > 0.0) {
            return Err(Error::config(
                key("max_speed"),
                format!("must be finite and positive, got {}", l.max_speed),
            ));
        }
        for (k, v) in [
            ("max_accel", l.max_accel),
            ("max_jerk", l.max_jerk),
            ("max_effort", l.max_effort),
        ] {
            if let Some(v) = v
                && !(v.is_finite() && v > 0.0)
            {
                return Err(Error::config(
                    key(k),
                    format!("must be finite and positive, got {v}"),
                ));
            }
        }
    }
    Ok(())
}
