//! Robot files: TOML with the units in the key names (millimetres and degrees at this edge only).

use serde::{Deserialize, Serialize};

use super::{Convention, JointLimit, Link, Robot};
use crate::dynamics::Drive;
use crate::dynamics::model::{DynamicParams, RigidBody, STANDARD_GRAVITY};
use crate::error::{Error, Result};
use crate::math::{DOF, Pose, Real, Vec3};

/// The contents of a robot file, as written (mm, deg). [`RobotFile::build`] converts to SI and validates.
///
/// ```toml
/// name = "ABB IRB120"
/// convention = "mdh"          # "mdh" (Craig) or "dh"
/// [[joint]]                   # six of these, base to flange
/// alpha_deg = 0.0             # alpha_{i-1} for mdh, alpha_i for dh
/// a_mm = 0.0                  # a_{i-1} for mdh, a_i for dh
/// d_mm = 290.0
/// theta_offset_deg = 0.0      # theta_i = q_i + theta_offset
/// min_deg = -165.0
/// max_deg = 165.0
/// max_speed_deg_s = 250.0
/// max_accel_deg_s2 = 1000.0   # optional
/// max_jerk_deg_s3 = 10000.0   # optional
/// mass_kg = 3.067            # optional inertial data of link i, in link frame i
/// com_mm = [0.1, -0.1, -51.6] #   (MDH frame i for mdh, DH frame i for dh); all three or none
/// inertia_kg_m2 = [0.0123, 0.0124, 0.0104, 0.0, 0.0, 0.0]  # [ixx, iyy, izz, ixy, ixz, iyz] about the COM
/// [joint.drive]               # optional drive train of joint i (needed by the energy model)
/// gear_ratio = 120.0          # motor speed / joint speed, > 0
/// rotor_inertia_kg_m2 = 2e-5  # motor side
/// torque_constant_nm_a = 0.4
/// resistance_ohm = 5.0
/// gear_efficiency = 0.8       # (0, 1]
/// viscous_nm_s_rad = 0.8      # link side
/// coulomb_nm = 1.5            # link side
/// regeneration = 0.0          # [0, 1]: share of braking power recovered; optional, default 0
/// [tool]                      # optional; TCP in the flange frame
/// xyz_mm = [0.0, 0.0, 0.0]
/// rpy_deg = [0.0, 0.0, 0.0]   # or quaternion_wxyz = [1, 0, 0, 0]
/// [payload]                   # optional; rigidly on the flange, in the flange frame
/// mass_kg = 1.0
/// com_mm = [0.0, 0.0, 50.0]
/// inertia_kg_m2 = [1e-3, 1e-3, 1e-3, 0.0, 0.0, 0.0]
/// ```
///
/// `gravity_m_s2 = [0.0, 0.0, -9.81]` (top level, optional) sets gravity in the base frame.
///
/// The general-chain form: an `mdh` table may sit between two fixed transforms, `[base]` (MDH frame 0
/// in the robot's base frame) and `[flange]` (the flange in MDH frame 6), each with the keys of
/// `[tool]`. Every 6R chain has this form exactly (see [`crate::robot::SerialChain`]); it is what
/// `burnish robot show --format toml` writes for a robot read from a URDF. `max_effort_nm` (optional,
/// per joint) is the joint's torque limit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotFile {
    /// Display name.
    pub name: String,
    /// `"mdh"` or `"dh"`.
    pub convention: String,
    /// Gravitational acceleration in the base frame [m/s²]; `[0, 0, -9.81]` when absent.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "crate::exact::option::<_, 3>"
    )]
    pub gravity_m_s2: Option<[Real; 3]>,
    /// One entry per joint, base to flange.
    pub joint: Vec<JointEntry>,
    /// MDH frame 0 in the base frame (`mdh` only); identity when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base: Option<ToolEntry>,
    /// The flange in MDH frame 6 (`mdh` only); identity when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flange: Option<ToolEntry>,
    /// TCP on the flange; identity when absent.
    #[serde(default, skip_serializing_if = "ToolEntry::is_identity")]
    pub tool: ToolEntry,
    /// A payload on the flange, in the flange frame.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub payload: Option<PayloadEntry>,
}

/// One `[[joint]]` table of a robot file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointEntry {
    /// Link twist [deg].
    pub alpha_deg: Real,
    /// Link length [mm].
    pub a_mm: Real,
    /// Link offset [mm].
    pub d_mm: Real,
    /// Joint-angle offset [deg].
    #[serde(default)]
    pub theta_offset_deg: Real,
    /// Lower range limit [deg].
    pub min_deg: Real,
    /// Upper range limit [deg].
    pub max_deg: Real,
    /// Speed limit [deg/s].
    pub max_speed_deg_s: Real,
    /// Acceleration limit [deg/s²].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_accel_deg_s2: Option<Real>,
    /// Jerk limit [deg/s³].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_jerk_deg_s3: Option<Real>,
    /// Torque limit [N m].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_effort_nm: Option<Real>,
    /// Link mass [kg].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass_kg: Option<Real>,
    /// Centre of mass in the link frame [mm].
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "crate::exact::option::<_, 3>"
    )]
    pub com_mm: Option<[Real; 3]>,
    /// Inertia tensor about the centre of mass, link-frame axes, `[ixx, iyy, izz, ixy, ixz, iyz]`
    /// [kg m²].
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "crate::exact::option::<_, 6>"
    )]
    pub inertia_kg_m2: Option<[Real; 6]>,
    /// The joint's drive train (`[joint.drive]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drive: Option<DriveEntry>,
}

/// The `[joint.drive]` table: gearbox, motor and friction of one joint (see [`Drive`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriveEntry {
    /// Gear ratio, motor speed / joint speed [-].
    pub gear_ratio: Real,
    /// Rotor inertia, motor side [kg m²].
    pub rotor_inertia_kg_m2: Real,
    /// Torque constant [N m/A].
    pub torque_constant_nm_a: Real,
    /// Winding resistance [ohm].
    pub resistance_ohm: Real,
    /// Gearbox efficiency, (0, 1] [-].
    pub gear_efficiency: Real,
    /// Viscous friction, link side [N m s/rad].
    pub viscous_nm_s_rad: Real,
    /// Coulomb friction, link side [N m].
    pub coulomb_nm: Real,
    /// Share of braking power recovered, [0, 1]; 0 when absent [-].
    #[serde(default)]
    pub regeneration: Real,
}

impl DriveEntry {
    fn to_drive(&self) -> Drive {
        Drive {
            gear_ratio: self.gear_ratio,
            rotor_inertia: self.rotor_inertia_kg_m2,
            torque_constant: self.torque_constant_nm_a,
            resistance: self.resistance_ohm,
            gear_efficiency: self.gear_efficiency,
            viscous: self.viscous_nm_s_rad,
            coulomb: self.coulomb_nm,
            regeneration: self.regeneration,
        }
    }

    fn from_drive(d: &Drive) -> DriveEntry {
        DriveEntry {
            gear_ratio: d.gear_ratio,
            rotor_inertia_kg_m2: d.rotor_inertia,
            torque_constant_nm_a: d.torque_constant,
            resistance_ohm: d.resistance,
            gear_efficiency: d.gear_efficiency,
            viscous_nm_s_rad: d.viscous,
            coulomb_nm: d.coulomb,
            regeneration: d.regeneration,
        }
    }
}

/// The `[payload]` table: a rigid body on the flange, in the flange frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PayloadEntry {
    /// Mass [kg].
    pub mass_kg: Real,
    /// Centre of mass in the flange frame [mm].
    #[serde(deserialize_with = "crate::exact::array::<_, 3>")]
    pub com_mm: [Real; 3],
    /// Inertia about the centre of mass, flange axes, `[ixx, iyy, izz, ixy, ixz, iyz]` [kg m²].
    #[serde(deserialize_with = "crate::exact::array::<_, 6>")]
    pub inertia_kg_m2: [Real; 6],
}

/// A body from the three file keys; `key` names the table in messages.
fn body_from_keys(
    key: &str,
    mass_kg: Option<Real>,
    com_mm: Option<[Real; 3]>,
    inertia_kg_m2: Option<[Real; 6]>,
) -> Result<Option<RigidBody>> {
    match (mass_kg, com_mm, inertia_kg_m2) {
        (None, None, None) => Ok(None),
        (Some(m), Some(c), Some(i)) => {
            if let Some(k) = i.iter().position(|x| !x.is_finite()) {
                return Err(Error::config(
                    format!("{key}.inertia_kg_m2[{k}]"),
                    format!("must be finite, got {}", i[k]),
                ));
            }
            if let Some(k) = c.iter().position(|x| !x.is_finite()) {
                return Err(Error::config(
                    format!("{key}.com_mm[{k}]"),
                    format!("must be finite, got {}", c[k]),
                ));
            }
            let body = RigidBody::from_entries(m, c.map(|x| x * 1e-3), i);
            body.validate(key)?;
            Ok(Some(body))
        }
        (m, c, _) => {
            let missing = if m.is_none() {
                "mass_kg"
            } else if c.is_none() {
                "com_mm"
            } else {
                "inertia_kg_m2"
            };
            Err(Error::config(
                format!("{key}.{missing}"),
                "missing: mass_kg, com_mm and inertia_kg_m2 go together",
            ))
        }
    }
}

/// The `[tool]` table: the TCP frame in the flange frame.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ToolEntry {
    /// TCP position in the flange frame [mm].
    #[serde(default, deserialize_with = "crate::exact::array::<_, 3>")]
    pub xyz_mm: [Real; 3],
    /// TCP orientation as roll, pitch, yaw about the flange's fixed X, Y, Z axes [deg].
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "crate::exact::option::<_, 3>"
    )]
    pub rpy_deg: Option<[Real; 3]>,
    /// TCP orientation as a unit quaternion, scalar first (as ABB's tooldata) [-].
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "crate::exact::option::<_, 4>"
    )]
    pub quaternion_wxyz: Option<[Real; 4]>,
}

impl ToolEntry {
    /// The entry of a pose (mm; a quaternion unless the rotation is the identity).
    pub fn from_pose(t: &Pose) -> ToolEntry {
        let q = t.rotation.quaternion();
        ToolEntry {
            xyz_mm: t.translation.vector.map(|x| tidy(x * 1e3)).into(),
            rpy_deg: None,
            quaternion_wxyz: if t.rotation.angle() == 0.0 {
                None
            } else {
                Some([q.w, q.i, q.j, q.k])
            },
        }
    }

    fn is_identity(&self) -> bool {
        self.xyz_mm == [0.0; 3] && self.rpy_deg.is_none() && self.quaternion_wxyz.is_none()
    }

    /// The TCP pose in SI units.
    ///
    /// # Errors
    /// [`Error::Config`] when both orientations are given, a value is not finite, or the quaternion is
    /// not of unit length (within 1e-6).
    pub fn to_pose(&self, key: &str) -> Result<Pose> {
        crate::error::check_finite(&format!("{key}.xyz_mm"), &self.xyz_mm)
            .map_err(|e| Error::config(format!("{key}.xyz_mm"), e.to_string()))?;
        let rotation = orientation_from_keys(key, self.rpy_deg, self.quaternion_wxyz)?
            .unwrap_or_else(nalgebra::UnitQuaternion::identity);
        let t = self.xyz_mm.map(|x| x * 1e-3);
        Ok(Pose::from_parts(
            nalgebra::Translation3::new(t[0], t[1], t[2]),
            rotation,
        ))
    }
}

/// Reads an orientation given either as `rpy_deg` or as `quaternion_wxyz` (not both) under `key`.
///
/// # Errors
/// [`Error::Config`] when both are given, a value is not finite, or the quaternion's norm differs from 1
/// by more than 1e-6.
pub fn orientation_from_keys(
    key: &str,
    rpy_deg: Option<[Real; 3]>,
    quaternion_wxyz: Option<[Real; 4]>,
) -> Result<Option<nalgebra::UnitQuaternion<Real>>> {
    match (rpy_deg, quaternion_wxyz) {
        (Some(_), Some(_)) => Err(Error::config(
            key,
            "give either rpy_deg or quaternion_wxyz, not both",
        )),
        (Some(rpy), None) => {
            if let Some(i) = rpy.iter().position(|x| !x.is_finite()) {
                return Err(Error::config(
                    format!("{key}.rpy_deg[{i}]"),
                    format!("must be finite, got {}", rpy[i]),
                ));
            }
            Ok(Some(crate::math::rotation_from_rpy(
                rpy[0].to_radians(),
                rpy[1].to_radians(),
                rpy[2].to_radians(),
            )))
        }
        (None, Some(q)) => {
            if let Some(i) = q.iter().position(|x| !x.is_finite()) {
                return Err(Error::config(
                    format!("{key}.quaternion_wxyz[{i}]"),
                    format!("must be finite, got {}", q[i]),
                ));
            }
            let quat = nalgebra::Quaternion::new(q[0], q[1], q[2], q[3]);
            let n = quat.norm();
            if (n - 1.0).abs() > 1e-6 {
                return Err(Error::config(
                    format!("{key}.quaternion_wxyz"),
                    format!("must have unit norm, got norm {n:.9}"),
                ));
            }
            Ok(Some(nalgebra::UnitQuaternion::from_quaternion(quat)))
        }
        (None, None) => Ok(None),
    }
}

/// Turns a TOML error into a one-line [`Error::Config`] that names the line and the key.
pub fn toml_error(source: &str, text: &str, e: &toml::de::Error) -> Error {
    let location = match crate::error::toml_line(text, e) {
        Some((line, _)) => format!("{source}, line {line}"),
        None => source.to_string(),
    };
    Error::config(location, crate::error::toml_message(e))
}

impl RobotFile {
    /// Parses the TOML text of a robot file without validating the values.
    ///
    /// # Errors
    /// [`Error::Config`] with the line for malformed TOML, unknown keys or wrong types.
    pub fn parse(text: &str) -> Result<RobotFile> {
        toml::from_str(text).map_err(|e| toml_error("robot file", text, &e))
    }

    /// Converts to SI and validates (see [`Robot::new`]).
    ///
    /// # Errors
    /// [`Error::Config`] naming the key for a wrong joint count, an unknown convention, non-finite
    /// numbers or `min > max`; [`Error::Structure`] for an unsupported kinematic structure.
    pub fn build(&self) -> Result<Robot> {
        let convention = match self.convention.as_str() {
            "mdh" => Convention::ModifiedDh,
            "dh" => Convention::StandardDh,
            other => {
                return Err(Error::config(
                    "convention",
                    format!("must be \"mdh\" or \"dh\", got \"{other}\""),
                ));
            }
        };
        if self.joint.len() != DOF {
            return Err(Error::config(
                "joint",
                format!("expected {DOF} [[joint]] tables, got {}", self.joint.len()),
            ));
        }
        let mut links = [Link {
            alpha: 0.0,
            a: 0.0,
            theta_offset: 0.0,
            d: 0.0,
        }; DOF];
        let mut limits = [JointLimit {
            min: 0.0,
            max: 0.0,
            max_speed: 1.0,
            max_accel: None,
            max_jerk: None,
            max_effort: None,
        }; DOF];
        for (i, j) in self.joint.iter().enumerate() {
            let n = i + 1;
            let fields: [(&str, Real); 7] = [
                ("alpha_deg", j.alpha_deg),
                ("a_mm", j.a_mm),
                ("d_mm", j.d_mm),
                ("theta_offset_deg", j.theta_offset_deg),
                ("min_deg", j.min_deg),
                ("max_deg", j.max_deg),
                ("max_speed_deg_s", j.max_speed_deg_s),
            ];
            for (k, v) in fields {
                if !v.is_finite() {
                    return Err(Error::config(
                        format!("joint[{n}].{k}"),
                        format!("must be finite, got {v}"),
                    ));
                }
            }
            if j.min_deg > j.max_deg {
                return Err(Error::config(
                    format!("joint[{n}].min_deg"),
                    format!("{} is greater than max_deg {}", j.min_deg, j.max_deg),
                ));
            }
            if j.max_speed_deg_s <= 0.0 {
                return Err(Error::config(
                    format!("joint[{n}].max_speed_deg_s"),
                    format!("must be positive, got {}", j.max_speed_deg_s),
                ));
            }
            for (k, v) in [
                ("max_accel_deg_s2", j.max_accel_deg_s2),
                ("max_jerk_deg_s3", j.max_jerk_deg_s3),
                ("max_effort_nm", j.max_effort_nm),
            ] {
                if let Some(v) = v
                    && !(v.is_finite() && v > 0.0)
                {
                    return Err(Error::config(
                        format!("joint[{n}].{k}"),
                        format!("must be finite and positive, got {v}"),
                    ));
                }
            }
            links[i] = Link {
                alpha: j.alpha_deg.to_radians(),
                a: j.a_mm * 1e-3,
                theta_offset: j.theta_offset_deg.to_radians(),
                d: j.d_mm * 1e-3,
            };
            limits[i] = JointLimit {
                min: j.min_deg.to_radians(),
                max: j.max_deg.to_radians(),
                max_speed: j.max_speed_deg_s.to_radians(),
                max_accel: j.max_accel_deg_s2.map(Real::to_radians),
                max_jerk: j.max_jerk_deg_s3.map(Real::to_radians),
                max_effort: j.max_effort_nm,
            };
        }
        let tool = self.tool.to_pose("tool")?;
        let robot = if self.base.is_some() || self.flange.is_some() {
            if convention != Convention::ModifiedDh {
                return Err(Error::config(
                    if self.base.is_some() {
                        "base"
                    } else {
                        "flange"
                    },
                    "a [base] or [flange] transform goes with convention = \"mdh\" only",
                ));
            }
            let frame = |e: &Option<ToolEntry>, key: &str| {
                e.as_ref().map_or(Ok(Pose::identity()), |e| e.to_pose(key))
            };
            Robot::from_mdh(
                self.name.clone(),
                links,
                frame(&self.base, "base")?,
                frame(&self.flange, "flange")?,
                limits,
                tool,
            )?
        } else {
            Robot::new(self.name.clone(), convention, links, limits, tool)?
        };
        let mut dynamics = DynamicParams::default();
        for (i, j) in self.joint.iter().enumerate() {
            let key = format!("joint[{}]", i + 1);
            dynamics.links[i] = body_from_keys(&key, j.mass_kg, j.com_mm, j.inertia_kg_m2)?;
            dynamics.drives[i] = j.drive.as_ref().map(DriveEntry::to_drive);
        }
        if let Some(p) = &self.payload {
            dynamics.payload = body_from_keys(
                "payload",
                Some(p.mass_kg),
                Some(p.com_mm),
                Some(p.inertia_kg_m2),
            )?;
        }
        if let Some(g) = self.gravity_m_s2 {
            dynamics.gravity = Vec3::from(g);
        }
        robot.with_dynamics(dynamics)
    }

    /// The file that describes `robot` (values converted back to mm and deg).
    pub fn from_robot(robot: &Robot) -> RobotFile {
        let dynamics = robot.dynamics();
        // A chain's inertial data are in its own link frames; the file's are the MDH frames.
        let body = |i: usize| {
            dynamics.links[i].map(|b| {
                if robot.is_from_chain() {
                    let f = &robot.canonical.body_frames[i];
                    b.transformed(
                        f.rotation.to_rotation_matrix().matrix(),
                        &f.translation.vector,
                    )
                } else {
                    b
                }
            })
        };
        let joint = robot
            .links()
            .iter()
            .zip(robot.limits())
            .enumerate()
            .map(|(i, (l, lim))| JointEntry {
                alpha_deg: tidy(l.alpha.to_degrees()),
                a_mm: tidy(l.a * 1e3),
                d_mm: tidy(l.d * 1e3),
                theta_offset_deg: tidy(l.theta_offset.to_degrees()),
                min_deg: tidy(lim.min.to_degrees()),
                max_deg: tidy(lim.max.to_degrees()),
                max_speed_deg_s: tidy(lim.max_speed.to_degrees()),
                max_accel_deg_s2: lim.max_accel.map(|v| tidy(v.to_degrees())),
                max_jerk_deg_s3: lim.max_jerk.map(|v| tidy(v.to_degrees())),
                max_effort_nm: lim.max_effort,
                mass_kg: body(i).map(|b| b.mass),
                com_mm: body(i).map(|b| com_mm(&b)),
                inertia_kg_m2: body(i).map(|b| b.inertia_entries()),
                drive: dynamics.drives[i].as_ref().map(DriveEntry::from_drive),
            })
            .collect();
        let tool = ToolEntry::from_pose(robot.flange_from_tool());
        let (base, flange) = if robot.is_from_chain() || *robot.mdh_base() != Pose::identity() {
            (
                Some(ToolEntry::from_pose(robot.mdh_base())),
                Some(ToolEntry::from_pose(robot.mdh_flange())),
            )
        } else {
            (None, None)
        };
        let g = dynamics.gravity;
        RobotFile {
            name: robot.name().to_string(),
            convention: robot.convention().file_name().to_string(),
            gravity_m_s2: if g == Vec3::new(0.0, 0.0, -STANDARD_GRAVITY) {
                None
            } else {
                Some(g.into())
            },
            joint,
            base,
            flange,
            tool,
            payload: dynamics.payload.map(|b| PayloadEntry {
                mass_kg: b.mass,
                com_mm: com_mm(&b),
                inertia_kg_m2: b.inertia_entries(),
            }),
        }
    }

    /// Serialises the file as TOML.
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).unwrap_or_else(|e| format!("# cannot serialise robot: {e}\n"))
    }
}

/// A body's centre of mass in mm, as written in files.
fn com_mm(b: &RigidBody) -> [Real; 3] {
    [
        tidy(b.com.x * 1e3),
        tidy(b.com.y * 1e3),
        tidy(b.com.z * 1e3),
    ]
}

/// Rounds away the noise of a deg/rad or mm/m round trip (keeps 12 significant digits).
fn tidy(x: Real) -> Real {
    if x == 0.0 {
        return 0.0;
    }
    let scale = 10f64.powi(11 - x.abs().log10().floor() as i32);
    (x * scale).round() / scale
}
