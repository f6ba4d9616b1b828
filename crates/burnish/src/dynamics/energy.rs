//! Motor power and energy along a sampled trajectory: RNEA at every sample, then the drive-train model
//! of [`crate::dynamics::drive`] joint by joint, then the trapezoid rule over time.
//!
//! This replaces RobotStudio's signal monitor of the paper's Fig. 10-11 (paper-notes items 9-10):
//! energies are in joules, and every drive-train number of the IRB120 preset is an assumption.

use crate::Robot;
use crate::dynamics::drive::Drive;
use crate::dynamics::rnea::{model, rnea_kernel};
use crate::dynamics::workspace::Workspace;
use crate::error::{Error, Result};
use crate::math::{DOF, Joints, Real};
use crate::trajectory::Samples;

/// Per-sample results of [`evaluate`], structure of arrays (index = sample), and the scratch space
/// of the evaluation. Reuse one across calls: once its vectors have grown to the sample count, an
/// evaluation allocates nothing.
#[derive(Debug, Clone, Default)]
pub struct EnergyTrace {
    /// Times [s].
    pub t: Vec<Real>,
    /// Rigid-body joint torques from the RNEA, link side [N m].
    pub rigid_torque: Vec<Joints>,
    /// Friction torques, link side [N m].
    pub friction_torque: Vec<Joints>,
    /// Link-side joint torques, rigid body plus friction [N m].
    pub link_torque: Vec<Joints>,
    /// Motor torques [N m].
    pub motor_torque: Vec<Joints>,
    /// Motor currents [A].
    pub current: Vec<Joints>,
    /// Copper losses `i² R` [W].
    pub copper_loss: Vec<Joints>,
    /// Mechanical power at the motor shafts [W].
    pub shaft_power: Vec<Joints>,
    /// Electrical power per motor, after regeneration [W].
    pub electrical_power: Vec<Joints>,
    /// Total electrical power of all motors [W].
    pub total_power: Vec<Real>,
    /// Cumulative electrical energy from the first sample (trapezoid rule) [J].
    pub energy: Vec<Real>,
    ws: Workspace,
}

/// Totals of one energy evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnergySummary {
    /// Electrical energy of all motors over the trajectory [J].
    pub energy_j: Real,
    /// Electrical energy per motor [J].
    pub energy_per_joint_j: Joints,
    /// Largest total electrical power [W].
    pub peak_power_w: Real,
    /// Root-mean-square link-side torque per joint, time weighted (trapezoid) [N m].
    pub rms_torque_nm: Joints,
    /// Largest absolute link-side torque per joint [N m].
    pub max_torque_nm: Joints,
    /// Root-mean-square motor current per joint, time weighted [A].
    pub rms_current_a: Joints,
    /// Duration covered by the samples [s].
    pub duration_s: Real,
}

impl EnergyTrace {
    /// An empty trace.
    pub fn new() -> EnergyTrace {
        EnergyTrace::default()
    }

    /// An empty trace with room for `n` samples.
    pub fn with_capacity(n: usize) -> EnergyTrace {
        let mut t = EnergyTrace::default();
        t.resize(n);
        t
    }

    /// Number of samples of the last evaluation.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True before the first evaluation.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    fn resize(&mut self, n: usize) {
        let z = Joints::zeros();
        self.t.resize(n, 0.0);
        for v in [
            &mut self.rigid_torque,
            &mut self.friction_torque,
            &mut self.link_torque,
            &mut self.motor_torque,
            &mut self.current,
            &mut self.copper_loss,
            &mut self.shaft_power,
            &mut self.electrical_power,
        ] {
            v.resize(n, z);
        }
        self.total_power.resize(n, 0.0);
        self.energy.resize(n, 0.0);
    }
}

/// Checks a sampled trajectory: equal lengths, at least two samples, finite values, strictly
/// increasing times.
///
/// # Errors
/// [`Error::InvalidInput`] for the shape and the times, [`Error::NonFinite`] naming the sample and
/// joint (`samples.qd[17][joint 4]`).
pub fn check_samples(samples: &Samples) -> Result<()> {
    let n = samples.t.len();
    if samples.q.len() != n || samples.qd.len() != n || samples.qdd.len() != n {
        return Err(Error::invalid(
            "samples",
            format!(
                "t, q, qd, qdd must have equal lengths, got {}, {}, {}, {}",
                n,
                samples.q.len(),
                samples.qd.len(),
                samples.qdd.len()
            ),
        ));
    }
    if n < 2 {
        return Err(Error::invalid(
            "samples",
            format!("need at least 2 samples to integrate power, got {n}"),
        ));
    }
    for k in 0..n {
        let t = samples.t[k];
        if !t.is_finite() {
            return Err(Error::NonFinite {
                what: format!("samples.t[{k}]"),
                value: t,
            });
        }
        if k > 0 && t <= samples.t[k - 1] {
            return Err(Error::invalid(
                format!("samples.t[{k}]"),
                format!(
                    "times must increase strictly, got {t} s after {} s",
                    samples.t[k - 1]
                ),
            ));
        }
        for (name, v) in [
            ("q", &samples.q[k]),
            ("qd", &samples.qd[k]),
            ("qdd", &samples.qdd[k]),
        ] {
            if let Some(j) = v.iter().position(|x| !x.is_finite()) {
                return Err(Error::NonFinite {
                    what: format!("samples.{name}[{k}][joint {}]", j + 1),
                    value: v[j],
                });
            }
        }
    }
    Ok(())
}

/// Power and energy of the robot's drive train along `samples` (module docs), written into `trace`.
///
/// For every sample: RNEA torques (gravity and payload included), then per joint friction, motor
/// torque, current, copper losses, shaft and electrical power ([`Drive::evaluate`]); the total power;
/// the cumulative energy by the trapezoid rule. Energies and RMS values are integrals over the sample
/// times, so irregular sampling is fine.
///
/// # Errors
/// As [`check_samples`]; [`Error::Config`] naming the first missing inertial key or `joint[i].drive`.
pub fn evaluate(
    robot: &Robot,
    samples: &Samples,
    trace: &mut EnergyTrace,
) -> Result<EnergySummary> {
    let drives = robot.dynamics().complete_drives()?;
    evaluate_with_drives(robot, &drives, samples, trace)
}

/// [`evaluate`] with another drive train than the robot's (used by the sensitivity study).
///
/// # Errors
/// As [`evaluate`]; [`Error::Config`] for a drive outside its domain ([`Drive::validate`]).
pub fn evaluate_with_drives(
    robot: &Robot,
    drives: &[Drive; DOF],
    samples: &Samples,
    trace: &mut EnergyTrace,
) -> Result<EnergySummary> {
    rigid_torques(robot, samples, trace)?;
    apply_drives(drives, samples, trace)
}

/// The first half of [`evaluate_with_drives`]: the rigid-body joint torques (RNEA with gravity and
/// payload) of every sample into `trace.rigid_torque`. They do not depend on the drive train, so a
/// study that varies only the drives computes them once.
///
/// # Errors
/// As [`check_samples`]; [`Error::Config`] naming the first missing inertial key.
pub fn rigid_torques(robot: &Robot, samples: &Samples, trace: &mut EnergyTrace) -> Result<()> {
    let m = model(robot)?;
    check_samples(samples)?;
    let n = samples.len();
    trace.resize(n);
    let base_accel = -m.gravity;
    for k in 0..n {
        let (q, qd, qdd) = (&samples.q[k], &samples.qd[k], &samples.qdd[k]);
        rnea_kernel(m, &mut trace.ws, q, qd, qdd, base_accel);
        trace.t[k] = samples.t[k];
        trace.rigid_torque[k] = trace.ws.tau;
    }
    Ok(())
}

/// Checks the drives and that `trace` holds the rigid-body torques of `samples` (from
/// [`rigid_torques`]), for the two drive-train passes.
fn check_drive_inputs(drives: &[Drive; DOF], samples: &Samples, trace: &EnergyTrace) -> Result<()> {
    for (i, d) in drives.iter().enumerate() {
        d.validate(&format!("joint[{}].drive", i + 1))?;
    }
    let n = samples.len();
    if trace.rigid_torque.len() != n || n < 2 || trace.t.first() != samples.t.first() {
        return Err(Error::invalid(
            "energy trace",
            "does not hold the rigid-body torques of these samples (call rigid_torques first)",
        ));
    }
    Ok(())
}

/// Only the total electrical energy [J] of the drives along `samples`, from the rigid-body torques in
/// `trace` (from [`rigid_torques`]): what a study that compares energies under many drive-train
/// variants needs, without filling the per-sample trace. Equal to [`apply_drives`]'s `energy_j`.
///
/// # Errors
/// As [`apply_drives`].
pub fn drive_energy(drives: &[Drive; DOF], samples: &Samples, trace: &EnergyTrace) -> Result<Real> {
    check_drive_inputs(drives, samples, trace)?;
    let n = samples.len();
    let power = |k: usize| -> Real {
        let (qd, qdd, tau) = (&samples.qd[k], &samples.qdd[k], &trace.rigid_torque[k]);
        (0..DOF)
            .map(|j| drives[j].evaluate(tau[j], qd[j], qdd[j]).electrical_power)
            .sum()
    };
    let mut energy = 0.0;
    let mut previous = power(0);
    for k in 1..n {
        let p = power(k);
        energy += 0.5 * (samples.t[k] - samples.t[k - 1]) * (p + previous);
        previous = p;
    }
    Ok(energy)
}

/// The second half of [`evaluate_with_drives`]: friction, motor torques, currents, losses, power and
/// energy from the rigid-body torques already in `trace` (from [`rigid_torques`] on the same
/// `samples`).
///
/// # Errors
/// [`Error::Config`] for an invalid drive; [`Error::InvalidInput`] when `trace` does not hold the rigid
/// torques of `samples`.
pub fn apply_drives(
    drives: &[Drive; DOF],
    samples: &Samples,
    trace: &mut EnergyTrace,
) -> Result<EnergySummary> {
    check_drive_inputs(drives, samples, trace)?;
    let n = samples.len();
    let mut max_torque = Joints::zeros();
    let mut peak = Real::NEG_INFINITY;
    for k in 0..n {
        let (qd, qdd) = (&samples.qd[k], &samples.qdd[k]);
        let tau = trace.rigid_torque[k];
        let mut total = 0.0;
        let mut out = [Joints::zeros(); 7];
        for j in 0..DOF {
            let s = drives[j].evaluate(tau[j], qd[j], qdd[j]);
            out[0][j] = s.friction_torque;
            out[1][j] = s.link_torque;
            out[2][j] = s.motor_torque;
            out[3][j] = s.current;
            out[4][j] = s.copper_loss;
            out[5][j] = s.shaft_power;
            out[6][j] = s.electrical_power;
            total += s.electrical_power;
            max_torque[j] = max_torque[j].max(s.link_torque.abs());
        }
        trace.friction_torque[k] = out[0];
        trace.link_torque[k] = out[1];
        trace.motor_torque[k] = out[2];
        trace.current[k] = out[3];
        trace.copper_loss[k] = out[4];
        trace.shaft_power[k] = out[5];
        trace.electrical_power[k] = out[6];
        trace.total_power[k] = total;
        peak = peak.max(total);
    }
    // Trapezoid integrals: cumulative total energy, per-joint energy, squared torque and current.
    let mut per_joint = Joints::zeros();
    let mut tau2 = Joints::zeros();
    let mut cur2 = Joints::zeros();
    let mut cumulative = 0.0;
    trace.energy[0] = 0.0;
    for k in 1..n {
        let h = 0.5 * (trace.t[k] - trace.t[k - 1]);
        cumulative += h * (trace.total_power[k] + trace.total_power[k - 1]);
        trace.energy[k] = cumulative;
        per_joint += (trace.electrical_power[k] + trace.electrical_power[k - 1]) * h;
        let (a, b) = (&trace.link_torque[k], &trace.link_torque[k - 1]);
        tau2 += (a.component_mul(a) + b.component_mul(b)) * h;
        let (a, b) = (&trace.current[k], &trace.current[k - 1]);
        cur2 += (a.component_mul(a) + b.component_mul(b)) * h;
    }
    let duration = trace.t[n - 1] - trace.t[0];
    Ok(EnergySummary {
        energy_j: cumulative,
        energy_per_joint_j: per_joint,
        peak_power_w: peak,
        rms_torque_nm: (tau2 / duration).map(Real::sqrt),
        max_torque_nm: max_torque,
        rms_current_a: (cur2 / duration).map(Real::sqrt),
        duration_s: duration,
    })
}
