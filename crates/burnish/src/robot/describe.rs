//! A serialisable description of a robot (`burnish robot show --json`): name, source, joints and
//! limits, the IK solver with the reasons of its choice, the OPW parameters where they exist, and an
//! IK round-trip check on fixed configurations.

use serde::Serialize;

use super::Robot;
use crate::kinematics::OpwParameters;
use crate::math::{DOF, Joints, Pose, Real};

/// One joint in a [`RobotDescription`] (SI units).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JointDescription {
    /// Joint name.
    pub name: String,
    /// The link it moves.
    pub link: String,
    /// Range [rad].
    pub min_rad: Real,
    /// Range [rad].
    pub max_rad: Real,
    /// Speed limit [rad/s].
    pub max_speed_rad_s: Real,
    /// Acceleration limit [rad/s²], if any.
    pub max_accel_rad_s2: Option<Real>,
    /// Jerk limit [rad/s³], if any.
    pub max_jerk_rad_s3: Option<Real>,
    /// Torque limit [N m], if any.
    pub max_effort_nm: Option<Real>,
    /// Mass the joint moves as its link [kg]: the link's own, with every link fixed to it folded in
    /// (for a URDF, also those beyond a moving joint off the chain, held at zero); `null` without
    /// inertial data.
    pub mass_kg: Option<Real>,
}

/// Why the solver was chosen: for each analytic class, `null` when it applies, else the reason.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DetectionDescription {
    /// Why the OPW-class solver does not apply (`null`: it does).
    pub not_opw: Option<String>,
    /// Why the UR-class solver does not apply (`null`: it does).
    pub not_ur: Option<String>,
    /// Why there are no OPW parameters (`null`: there are).
    pub no_opw_parameters: Option<String>,
}

/// The IK round trip on fixed in-range configurations: FK, IK, and whether the configuration is
/// among the solutions, with the worst pose error of any solution.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct IkCheck {
    /// Configurations tried.
    pub configurations: usize,
    /// How many came back among their own pose's solutions (seeded with themselves).
    pub recovered: usize,
    /// Worst position error of any solution [m].
    pub worst_position_m: Real,
    /// Worst rotation error of any solution [rad].
    pub worst_rotation_rad: Real,
}

/// What `burnish robot show --json` prints.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RobotDescription {
    /// Display name.
    pub name: String,
    /// `"mdh"`, `"dh"` or `"chain"` (URDF or a robot file's general-chain form).
    pub source: String,
    /// `"opw"`, `"ur"` or `"numeric"`.
    pub solver: String,
    /// The OPW parameters (rs-opw-kinematics' convention, `q_opw = sign * q - offset`), when the
    /// chain has the OPW form.
    pub opw: Option<OpwParameters>,
    /// Why the solver was chosen.
    pub detection: DetectionDescription,
    /// Joints base to flange.
    pub joints: Vec<JointDescription>,
    /// Whether torques and energies can be computed.
    pub has_inertia: bool,
    /// Payload on the flange [kg], `null` for none.
    pub payload_kg: Option<Real>,
    /// The TCP position at q = 0 in the base frame [m].
    pub home_tcp_m: [Real; 3],
    /// The IK round trip.
    pub ik_check: IkCheck,
}

impl Robot {
    /// The description printed by `burnish robot show --json` (the IK check runs 200 fixed
    /// configurations, a few milliseconds for the analytic solvers).
    pub fn describe(&self) -> RobotDescription {
        let d = self.ik_detection();
        let opw = d.opw.as_ref().ok().copied();
        let joints = self
            .chain()
            .joints
            .iter()
            .zip(self.limits())
            .zip(&self.dynamics().links)
            .map(|((j, l), body)| JointDescription {
                name: j.name.clone(),
                link: j.link.clone(),
                min_rad: l.min,
                max_rad: l.max,
                max_speed_rad_s: l.max_speed,
                max_accel_rad_s2: l.max_accel,
                max_jerk_rad_s3: l.max_jerk,
                max_effort_nm: l.max_effort,
                mass_kg: body.map(|b| b.mass),
            })
            .collect();
        RobotDescription {
            name: self.name().to_string(),
            source: if self.is_from_chain() {
                "chain".into()
            } else {
                self.convention().file_name().into()
            },
            solver: d.solver.name().into(),
            opw,
            detection: DetectionDescription {
                not_opw: d.not_opw.clone(),
                not_ur: d.not_ur.clone(),
                no_opw_parameters: d.opw.as_ref().err().cloned(),
            },
            joints,
            has_inertia: self.has_inertia(),
            payload_kg: self.dynamics().payload.map(|b| b.mass),
            home_tcp_m: self.forward(&Joints::zeros()).translation.vector.into(),
            ik_check: self.ik_check(200),
        }
    }

    /// The IK round trip on `n` fixed configurations spread over the ranges (a Halton sequence).
    pub fn ik_check(&self, n: usize) -> IkCheck {
        const PRIMES: [u64; DOF] = [2, 3, 5, 7, 11, 13];
        let mut check = IkCheck {
            configurations: n,
            recovered: 0,
            worst_position_m: 0.0,
            worst_rotation_rad: 0.0,
        };
        for k in 1..=n as u64 {
            let q = Joints::from_fn(|i, _| {
                let (mut f, mut r, mut j) = (1.0, 0.0, k);
                while j > 0 {
                    f /= PRIMES[i] as Real;
                    r += f * (j % PRIMES[i]) as Real;
                    j /= PRIMES[i];
                }
                let l = self.limits()[i];
                l.min + (l.max - l.min) * r
            });
            let pose: Pose = self.forward(&q);
            let sols = self.inverse_seeded(&pose, &q);
            if sols.iter().any(|s| (s - q).amax() < 1e-7) {
                check.recovered += 1;
            }
            for s in sols.iter() {
                let p = self.forward(s);
                check.worst_position_m = check
                    .worst_position_m
                    .max((p.translation.vector - pose.translation.vector).norm());
                check.worst_rotation_rad = check
                    .worst_rotation_rad
                    .max(p.rotation.angle_to(&pose.rotation));
            }
        }
        check
    }
}
