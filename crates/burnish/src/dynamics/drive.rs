//! The drive train of one joint: gearbox, motor and friction, and the per-sample motor model.
//!
//! Paper-notes item 10: RobotStudio's motor model is not public, so Burnish replaces it with this
//! explicit one. For the IRB120 every drive-train number is an ASSUMPTION (irb120.md section 3.4).
//!
//! Per joint and sample, from the rigid-body torque `tau_rb` (RNEA, link side) and the joint motion:
//!
//! ```text
//! tau_f    = viscous * qd + coulomb * sign(qd)                 friction, link side [N m]
//! tau      = tau_rb + tau_f                                     torque the gear output delivers
//! tau_m    = tau / (N eta)   if tau qd >= 0 (driving)           motor torque [N m]
//!          = tau eta / N     if tau qd <  0 (braking: the gear losses now help the motor)
//!          + Jm N qdd                                           rotor inertia at motor speed N qd
//! i        = tau_m / Kt                                         current [A]
//! P_cu     = i² R                                               copper losses [W]
//! P_shaft  = tau_m N qd                                         mechanical power at the motor shaft [W]
//! P_el     = P_shaft + P_cu, times `regeneration` where negative  electrical power drawn [W]
//! ```
//!
//! `sign(0) = 0`: a joint at rest carries no Coulomb torque (static friction is not modelled), and a
//! joint at rest counts as driving, so holding a load costs `tau / (N eta)` of motor torque.

use crate::error::{Error, Result};
use crate::math::Real;

/// Gearbox, motor and friction parameters of one joint, SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drive {
    /// Gear ratio `N` = motor speed / joint speed [-], positive.
    pub gear_ratio: Real,
    /// Rotor (plus motor-side gear stage) inertia `Jm` [kg m²].
    pub rotor_inertia: Real,
    /// Motor torque constant `Kt` [N m/A].
    pub torque_constant: Real,
    /// Winding (phase) resistance `R` [ohm].
    pub resistance: Real,
    /// Gearbox efficiency `eta` in (0, 1] [-].
    pub gear_efficiency: Real,
    /// Viscous friction coefficient, link side [N m s/rad].
    pub viscous: Real,
    /// Coulomb friction torque, link side [N m].
    pub coulomb: Real,
    /// Share of braking (negative) electrical power recovered: 0 = burnt in the brake resistor,
    /// 1 = fully fed back [-].
    pub regeneration: Real,
}

/// Which drive-train parameter (for the sensitivity study and for messages).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DriveParameter {
    /// [`Drive::gear_ratio`].
    GearRatio,
    /// [`Drive::rotor_inertia`].
    RotorInertia,
    /// [`Drive::torque_constant`].
    TorqueConstant,
    /// [`Drive::resistance`].
    Resistance,
    /// [`Drive::gear_efficiency`].
    GearEfficiency,
    /// [`Drive::viscous`].
    Viscous,
    /// [`Drive::coulomb`].
    Coulomb,
    /// [`Drive::regeneration`].
    Regeneration,
}

impl DriveParameter {
    /// Every parameter, in file order.
    pub const ALL: [DriveParameter; 8] = [
        DriveParameter::GearRatio,
        DriveParameter::RotorInertia,
        DriveParameter::TorqueConstant,
        DriveParameter::Resistance,
        DriveParameter::GearEfficiency,
        DriveParameter::Viscous,
        DriveParameter::Coulomb,
        DriveParameter::Regeneration,
    ];

    /// The robot-file key (`[joint.drive]` table).
    pub fn key(self) -> &'static str {
        match self {
            DriveParameter::GearRatio => "gear_ratio",
            DriveParameter::RotorInertia => "rotor_inertia_kg_m2",
            DriveParameter::TorqueConstant => "torque_constant_nm_a",
            DriveParameter::Resistance => "resistance_ohm",
            DriveParameter::GearEfficiency => "gear_efficiency",
            DriveParameter::Viscous => "viscous_nm_s_rad",
            DriveParameter::Coulomb => "coulomb_nm",
            DriveParameter::Regeneration => "regeneration",
        }
    }
}

/// The result of the motor model for one joint at one sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DriveSample {
    /// Friction torque, link side [N m].
    pub friction_torque: Real,
    /// Total link-side torque `tau_rb + tau_f` [N m].
    pub link_torque: Real,
    /// Motor torque [N m].
    pub motor_torque: Real,
    /// Motor current [A].
    pub current: Real,
    /// Copper losses `i² R` [W].
    pub copper_loss: Real,
    /// Mechanical power at the motor shaft `tau_m N qd` [W].
    pub shaft_power: Real,
    /// Electrical power drawn, after regeneration [W].
    pub electrical_power: Real,
}

impl Drive {
    /// A lossless direct drive (N = 1, no rotor, no friction, Kt = 1, R = 0, full regeneration):
    /// electrical power equals the rigid-body power `tau . qd`.
    pub fn ideal() -> Drive {
        Drive {
            gear_ratio: 1.0,
            rotor_inertia: 0.0,
            torque_constant: 1.0,
            resistance: 0.0,
            gear_efficiency: 1.0,
            viscous: 0.0,
            coulomb: 0.0,
            regeneration: 1.0,
        }
    }

    /// The value of one parameter.
    pub fn get(&self, p: DriveParameter) -> Real {
        match p {
            DriveParameter::GearRatio => self.gear_ratio,
            DriveParameter::RotorInertia => self.rotor_inertia,
            DriveParameter::TorqueConstant => self.torque_constant,
            DriveParameter::Resistance => self.resistance,
            DriveParameter::GearEfficiency => self.gear_efficiency,
            DriveParameter::Viscous => self.viscous,
            DriveParameter::Coulomb => self.coulomb,
            DriveParameter::Regeneration => self.regeneration,
        }
    }

    /// A copy with one parameter replaced (not validated; see [`Drive::validate`]).
    pub fn with(&self, p: DriveParameter, value: Real) -> Drive {
        let mut d = *self;
        match p {
            DriveParameter::GearRatio => d.gear_ratio = value,
            DriveParameter::RotorInertia => d.rotor_inertia = value,
            DriveParameter::TorqueConstant => d.torque_constant = value,
            DriveParameter::Resistance => d.resistance = value,
            DriveParameter::GearEfficiency => d.gear_efficiency = value,
            DriveParameter::Viscous => d.viscous = value,
            DriveParameter::Coulomb => d.coulomb = value,
            DriveParameter::Regeneration => d.regeneration = value,
        }
        d
    }

    /// Checks the domain of every parameter; `key` prefixes the keys (`joint[2].drive`).
    ///
    /// # Errors
    /// [`Error::Config`] naming `key.<parameter>` and the value: non-finite values, a gear ratio or
    /// torque constant that is not positive, a negative rotor inertia, resistance or friction, an
    /// efficiency outside (0, 1], a regeneration factor outside [0, 1].
    pub fn validate(&self, key: &str) -> Result<()> {
        for p in DriveParameter::ALL {
            let v = self.get(p);
            let ok = v.is_finite()
                && match p {
                    DriveParameter::GearRatio | DriveParameter::TorqueConstant => v > 0.0,
                    DriveParameter::GearEfficiency => v > 0.0 && v <= 1.0,
                    DriveParameter::Regeneration => (0.0..=1.0).contains(&v),
                    _ => v >= 0.0,
                };
            if !ok {
                let domain = match p {
                    DriveParameter::GearRatio | DriveParameter::TorqueConstant => {
                        "must be finite and > 0"
                    }
                    DriveParameter::GearEfficiency => "must lie in (0, 1]",
                    DriveParameter::Regeneration => "must lie in [0, 1]",
                    _ => "must be finite and >= 0",
                };
                return Err(Error::config(
                    format!("{key}.{}", p.key()),
                    format!("{domain}, got {v}"),
                ));
            }
        }
        Ok(())
    }

    /// The motor model (module docs) for rigid-body torque `tau_rb` [N m] at joint velocity `qd`
    /// [rad/s] and acceleration `qdd` [rad/s²].
    #[inline(always)]
    pub fn evaluate(&self, tau_rb: Real, qd: Real, qdd: Real) -> DriveSample {
        let sign = if qd > 0.0 {
            1.0
        } else if qd < 0.0 {
            -1.0
        } else {
            0.0
        };
        let friction = self.viscous * qd + self.coulomb * sign;
        let tau = tau_rb + friction;
        let n = self.gear_ratio;
        let eta = self.gear_efficiency;
        let through_gear = if tau * qd >= 0.0 {
            tau / (n * eta)
        } else {
            tau * eta / n
        };
        let motor_torque = through_gear + self.rotor_inertia * n * qdd;
        let current = motor_torque / self.torque_constant;
        let copper_loss = current * current * self.resistance;
        let shaft_power = motor_torque * n * qd;
        let gross = shaft_power + copper_loss;
        let electrical_power = if gross < 0.0 {
            gross * self.regeneration
        } else {
            gross
        };
        DriveSample {
            friction_torque: friction,
            link_torque: tau,
            motor_torque,
            current,
            copper_loss,
            shaft_power,
            electrical_power,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ideal_drive_passes_power_through() {
        let s = Drive::ideal().evaluate(3.0, -2.0, 1.0);
        assert_eq!(s.link_torque, 3.0);
        assert_eq!(s.electrical_power, -6.0);
        assert_eq!(s.copper_loss, 0.0);
    }

    #[test]
    fn braking_uses_efficiency_the_other_way() {
        let d = Drive {
            gear_efficiency: 0.5,
            gear_ratio: 10.0,
            ..Drive::ideal()
        };
        // Driving: the motor supplies twice the output power.
        assert!((d.evaluate(4.0, 1.0, 0.0).shaft_power - 8.0).abs() < 1e-12);
        // Braking: the motor receives half the input power.
        assert!((d.evaluate(-4.0, 1.0, 0.0).shaft_power + 2.0).abs() < 1e-12);
    }
}
