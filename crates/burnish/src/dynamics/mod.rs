//! Rigid-body dynamics and the drive-train energy model.
//!
//! - [`model`]: inertial data ([`RigidBody`], [`DynamicParams`]) in the robot file's link frames.
//! - [`rnea`](mod@rnea): inverse dynamics ([`rnea()`], [`gravity_torques`], [`nonlinear_effects`],
//!   [`coriolis_centrifugal`]), the mass matrix ([`mass_matrix`], CRBA), [`kinetic_energy`],
//!   [`potential_energy`], [`center_of_mass`], all on a reusable [`Workspace`].
//! - [`drive`]: gear, motor and friction per joint ([`Drive`]); [`energy`]: power and energy along
//!   sampled trajectories ([`evaluate`], [`EnergyTrace`], [`EnergySummary`]);
//!   [`sensitivity`](mod@sensitivity): how robust an energy ranking of several trajectories is.
//!
//! Units are SI. The IRB120 preset's inertial data are CAD values (irb120.md section 2.6) and its
//! drive train is an ASSUMPTION (irb120.md section 3.4): energies are model outputs, not measurements.
//!
//! ```
//! use burnish::{Robot, Joints};
//! use burnish::dynamics::{rnea, mass_matrix, nonlinear_effects, Workspace};
//! let robot = Robot::irb120();
//! let mut ws = Workspace::new();
//! let (q, qd, qdd) = (Joints::repeat(0.3), Joints::repeat(0.5), Joints::repeat(1.0));
//! let tau = *rnea(&robot, &mut ws, &q, &qd, &qdd)?;
//! let b = *nonlinear_effects(&robot, &mut ws, &q, &qd)?;
//! let m = *mass_matrix(&robot, &mut ws, &q)?;
//! assert!((tau - (m * qdd + b)).amax() < 1e-12);
//! # Ok::<(), burnish::Error>(())
//! ```

pub mod drive;
pub mod energy;
pub mod model;
pub mod rnea;
pub mod sensitivity;
pub mod workspace;

pub use drive::{Drive, DriveParameter, DriveSample};
pub use energy::{
    EnergySummary, EnergyTrace, apply_drives, check_samples, drive_energy, evaluate,
    evaluate_with_drives, rigid_torques,
};
pub use model::{DynamicParams, RigidBody, STANDARD_GRAVITY};
pub use rnea::{
    CenterOfMass, center_of_mass, coriolis_centrifugal, gravity_torques, kinetic_energy,
    mass_matrix, nonlinear_effects, potential_energy, rnea,
};
pub use sensitivity::{
    Perturbation, Ranking, Sensitivity, SensitivityCase, SensitivityOptions, sensitivity,
};
pub use workspace::Workspace;
