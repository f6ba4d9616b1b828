//! The reusable scratch memory of the dynamics kernels (Pinocchio's model/data split: the [`Robot`]
//! is the model, a [`Workspace`] the data). Everything is fixed-size, so no kernel allocates.
//!
//! [`Robot`]: crate::Robot

use crate::math::{DOF, Joints, Mat3, Mat6, Real, Vec3};

/// Scratch space and outputs of [`crate::dynamics::rnea()`] and its siblings.
///
/// One workspace serves any robot: it holds no model data, only per-call buffers, so a caller keeps
/// one per thread and passes it to every call.
#[derive(Debug, Clone)]
pub struct Workspace {
    /// sin / cos of the joint angles `q_i + theta_offset_i`.
    pub(crate) sin: [Real; DOF],
    pub(crate) cos: [Real; DOF],
    /// Net spatial force of each link (RNEA forward pass), frame i.
    pub(crate) f: [Vec3; DOF],
    pub(crate) n: [Vec3; DOF],
    /// Composite bodies of the CRBA: mass, first moment, inertia about the origin, frame i.
    pub(crate) c_mass: [Real; DOF],
    pub(crate) c_first: [Vec3; DOF],
    pub(crate) c_inertia: [Mat3; DOF],
    /// The last joint-torque result [N m].
    pub(crate) tau: Joints,
    /// The last mass matrix [kg m²].
    pub(crate) mass: Mat6,
}

impl Default for Workspace {
    fn default() -> Self {
        Workspace::new()
    }
}

impl Workspace {
    /// An empty workspace.
    pub fn new() -> Workspace {
        Workspace {
            sin: [0.0; DOF],
            cos: [1.0; DOF],
            f: [Vec3::zeros(); DOF],
            n: [Vec3::zeros(); DOF],
            c_mass: [0.0; DOF],
            c_first: [Vec3::zeros(); DOF],
            c_inertia: [Mat3::zeros(); DOF],
            tau: Joints::zeros(),
            mass: Mat6::zeros(),
        }
    }

    /// The joint torques of the last torque computation [N m].
    pub fn tau(&self) -> &Joints {
        &self.tau
    }

    /// The mass matrix of the last [`crate::dynamics::mass_matrix`] call [kg m²].
    pub fn mass_matrix(&self) -> &Mat6 {
        &self.mass
    }
}
