//! Inertial parameters of the arm (link masses, centres of mass, tensors, payload, gravity) and their
//! derived, RNEA-ready form.
//!
//! The user-facing [`DynamicParams`] are given in the frames of the robot's own table (MDH frame `i`
//! for `mdh`, DH frame `i` for `dh`) and validated once by [`crate::Robot::with_dynamics`]. At that
//! point they are converted into a crate-private `RigidModel`: one body per joint, expressed in the *joint frame* of
//! that joint (z along the joint axis, moving with the link), with the payload merged into link 6. The
//! RNEA, CRBA and energy kernels only ever see that form, so they never branch on the convention.

use crate::dynamics::drive::Drive;
use crate::error::{Error, Result};
use crate::math::{DOF, Mat3, Pose, Real, Vec3};
use crate::robot::chain::Canonical;

/// Standard gravity of the default model, along base -z [m/s²].
pub const STANDARD_GRAVITY: Real = 9.81;

/// Relative slack on the physical-consistency checks of an inertia tensor (eigenvalues and the
/// triangle inequality), as a fraction of its trace [-]. Tensors printed to 6-12 digits and rotated
/// between frames keep this easily.
pub const INERTIA_TOL: Real = 1e-9;

/// Mass properties of one rigid body, in a named frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidBody {
    /// Mass [kg].
    pub mass: Real,
    /// Centre of mass in the body's frame [m].
    pub com: Vec3,
    /// Inertia tensor about the centre of mass, axes of the body's frame [kg m²].
    pub inertia: Mat3,
}

impl RigidBody {
    /// A body from its mass [kg], centre of mass [m] and the six tensor entries
    /// `[ixx, iyy, izz, ixy, ixz, iyz]` about the centre of mass [kg m²] (the robot-file order).
    pub fn from_entries(mass: Real, com: [Real; 3], inertia: [Real; 6]) -> RigidBody {
        let [ixx, iyy, izz, ixy, ixz, iyz] = inertia;
        RigidBody {
            mass,
            com: Vec3::from(com),
            inertia: Mat3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz),
        }
    }

    /// The six tensor entries `[ixx, iyy, izz, ixy, ixz, iyz]` [kg m²].
    pub fn inertia_entries(&self) -> [Real; 6] {
        let i = &self.inertia;
        [
            i[(0, 0)],
            i[(1, 1)],
            i[(2, 2)],
            i[(0, 1)],
            i[(0, 2)],
            i[(1, 2)],
        ]
    }

    /// A massless body (mass 0, zero tensor).
    pub fn zero() -> RigidBody {
        RigidBody {
            mass: 0.0,
            com: Vec3::zeros(),
            inertia: Mat3::zeros(),
        }
    }

    /// Checks that the body is physical; `key` prefixes the keys in the messages (`joint[3]`).
    ///
    /// # Errors
    /// [`Error::Config`] naming `key.mass_kg`, `key.com_mm` or `key.inertia_kg_m2` for non-finite
    /// values, a negative mass, an asymmetric tensor, a tensor that is not positive semi-definite, or
    /// principal moments that violate the triangle inequality `I1 + I2 >= I3` (which every real body
    /// satisfies, since `I1 + I2 - I3 = 2 * integral of r3² dm`).
    pub fn validate(&self, key: &str) -> Result<()> {
        if !(self.mass.is_finite() && self.mass >= 0.0) {
            return Err(Error::config(
                format!("{key}.mass_kg"),
                format!("must be finite and >= 0, got {}", self.mass),
            ));
        }
        if !self.com.iter().all(|x| x.is_finite()) {
            return Err(Error::config(
                format!("{key}.com_mm"),
                format!(
                    "must be finite, got [{}, {}, {}] mm",
                    self.com.x * 1e3,
                    self.com.y * 1e3,
                    self.com.z * 1e3
                ),
            ));
        }
        let entries = self.inertia_entries();
        let shown = || format!("{entries:?} kg m^2 ([ixx, iyy, izz, ixy, ixz, iyz])");
        let ikey = format!("{key}.inertia_kg_m2");
        if !self.inertia.iter().all(|x| x.is_finite()) {
            return Err(Error::config(
                ikey,
                format!("must be finite, got {}", shown()),
            ));
        }
        let asym = (self.inertia - self.inertia.transpose()).amax();
        if asym > INERTIA_TOL * self.inertia.amax() {
            return Err(Error::config(
                ikey,
                format!("must be symmetric, asymmetry {asym:e}"),
            ));
        }
        let trace = self.inertia.trace();
        let mut ev: [Real; 3] = self.inertia.symmetric_eigenvalues().into();
        ev.sort_by(|a, b| a.total_cmp(b));
        let slack = INERTIA_TOL * trace.abs();
        if ev[0] < -slack {
            return Err(Error::config(
                ikey,
                format!(
                    "must be positive semi-definite, got {} with principal moments {ev:?}",
                    shown()
                ),
            ));
        }
        if ev[0] + ev[1] < ev[2] - slack {
            return Err(Error::config(
                ikey,
                format!(
                    "violates the triangle inequality I1 + I2 >= I3 of a real body: {} has principal \
                     moments {ev:?}",
                    shown()
                ),
            ));
        }
        Ok(())
    }

    /// The origin-referenced form used by the kernels: first moment `m c` and the tensor about the
    /// frame origin `I_c + m (|c|² 1 - c cᵀ)` (parallel-axis theorem).
    pub(crate) fn about_origin(&self) -> BodyParams {
        let c = self.com;
        let m = self.mass;
        BodyParams {
            mass: m,
            first_moment: c * m,
            inertia: self.inertia + (Mat3::identity() * c.dot(&c) - c * c.transpose()) * m,
        }
    }

    /// This body seen from a frame in which its own frame has rotation `r` and origin `p`.
    pub(crate) fn transformed(&self, r: &Mat3, p: &Vec3) -> RigidBody {
        RigidBody {
            mass: self.mass,
            com: r * self.com + p,
            inertia: r * self.inertia * r.transpose(),
        }
    }
}

/// Everything the dynamics needs beyond the kinematic table, in the frames of the robot file.
///
/// Link `i`'s body is in link frame `i` of the table (MDH frame `i`, or DH frame `i`) or of the chain
/// (the URDF child link of joint `i`), the payload in the flange frame. `None` marks data a file did not give; the kinematics never needs it, and the
/// dynamics names the first missing key.
#[derive(Debug, Clone, PartialEq)]
pub struct DynamicParams {
    /// Mass properties of links 1..6, in their link frames.
    pub links: [Option<RigidBody>; DOF],
    /// A payload (tool, workpiece) rigidly attached to the flange, in the flange frame.
    pub payload: Option<RigidBody>,
    /// Gravitational acceleration in the base frame [m/s²]; default `(0, 0, -9.81)`.
    pub gravity: Vec3,
    /// Drive train of joints 1..6 (gear, motor, friction).
    pub drives: [Option<Drive>; DOF],
}

impl Default for DynamicParams {
    fn default() -> Self {
        DynamicParams {
            links: [None; DOF],
            payload: None,
            gravity: Vec3::new(0.0, 0.0, -STANDARD_GRAVITY),
            drives: [None; DOF],
        }
    }
}

impl DynamicParams {
    /// Checks every value that is present.
    ///
    /// # Errors
    /// [`Error::Config`] naming the key (`joint[3].inertia_kg_m2`, `payload.mass_kg`, `gravity_m_s2`,
    /// `joint[2].drive.gear_efficiency`, ...) and the value, see [`RigidBody::validate`] and
    /// [`Drive::validate`].
    pub fn validate(&self) -> Result<()> {
        for (i, body) in self.links.iter().enumerate() {
            if let Some(b) = body {
                b.validate(&format!("joint[{}]", i + 1))?;
            }
        }
        if let Some(p) = &self.payload {
            p.validate("payload")?;
        }
        if !self.gravity.iter().all(|x| x.is_finite()) {
            return Err(Error::config(
                "gravity_m_s2",
                format!(
                    "must be finite, got [{}, {}, {}]",
                    self.gravity.x, self.gravity.y, self.gravity.z
                ),
            ));
        }
        for (i, drive) in self.drives.iter().enumerate() {
            if let Some(d) = drive {
                d.validate(&format!("joint[{}].drive", i + 1))?;
            }
        }
        Ok(())
    }

    /// The error for the first link without inertial data, if any.
    pub(crate) fn missing_inertia(&self) -> Option<Error> {
        let i = self.links.iter().position(Option::is_none)?;
        Some(Error::config(
            format!("joint[{}].mass_kg", i + 1),
            format!(
                "link {} has no inertial data (mass_kg, com_mm, inertia_kg_m2); the dynamics needs \
                 all six links",
                i + 1
            ),
        ))
    }

    /// The drive trains of all joints, or an error naming the first joint without one.
    ///
    /// # Errors
    /// [`Error::Config`] with key `joint[i].drive`.
    pub fn complete_drives(&self) -> Result<[Drive; DOF]> {
        let mut out = [Drive::ideal(); DOF];
        for i in 0..DOF {
            out[i] = self.drives[i].ok_or_else(|| {
                Error::config(
                    format!("joint[{}].drive", i + 1),
                    format!(
                        "joint {} has no drive train; the energy model needs one per joint",
                        i + 1
                    ),
                )
            })?;
        }
        Ok(out)
    }
}

/// One body in the origin-referenced form of the kernels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct BodyParams {
    /// Mass [kg].
    pub mass: Real,
    /// First moment `m c` [kg m].
    pub first_moment: Vec3,
    /// Inertia about the frame origin [kg m²].
    pub inertia: Mat3,
}

/// How joint frame `i` sits on joint frame `i - 1` (or the base):
/// `T = Trans(p) RotX(alpha) RotZ(q_i + theta_offset)`, `p` in the parent frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct JointPlacement {
    /// cos(alpha), sin(alpha) of the fixed twist before the joint rotation.
    pub ca: Real,
    pub sa: Real,
    /// The twist's class: the multiples of 90 deg rotate by signed swaps, without multiplications.
    pub quarter: Quarter,
    /// Origin of the joint frame in the parent joint frame [m].
    pub p: Vec3,
    /// Joint-angle offset [rad].
    pub theta_offset: Real,
}

/// The validated, convention-free model the kernels run on.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct RigidModel {
    pub joints: [JointPlacement; DOF],
    /// Link `i` (payload merged into link 6) in joint frame `i`.
    pub bodies: [BodyParams; DOF],
    /// Gravity in MDH frame 0 [m/s²].
    pub gravity: Vec3,
    /// MDH frame 0 in the base frame (for positions in the base frame).
    pub base: Pose,
}

/// A link twist `alpha` by its exact cosine and sine: 0, +90, -90 or 180 deg, or any other.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Quarter {
    Zero,
    Plus90,
    Minus90,
    Half,
    General,
}

impl Quarter {
    fn of(ca: Real, sa: Real) -> Quarter {
        match (ca, sa) {
            (1.0, 0.0) => Quarter::Zero,
            (0.0, 1.0) => Quarter::Plus90,
            (0.0, -1.0) => Quarter::Minus90,
            (-1.0, 0.0) => Quarter::Half,
            _ => Quarter::General,
        }
    }
}

/// Cosine and sine of a link twist, exact for the multiples of 90 deg that robot files hold, so that
/// the kernels multiply by exact zeros and ones.
fn cos_sin(alpha: Real) -> (Real, Real) {
    let quarter = alpha / std::f64::consts::FRAC_PI_2;
    let k = quarter.round();
    if (quarter - k).abs() < 1e-14 {
        match (k as i64).rem_euclid(4) {
            0 => (1.0, 0.0),
            1 => (0.0, 1.0),
            2 => (-1.0, 0.0),
            _ => (0.0, -1.0),
        }
    } else {
        (alpha.cos(), alpha.sin())
    }
}

impl RigidModel {
    /// Derives the kernel model from a canonical chain and complete inertial data; `None` when a link
    /// lacks it.
    ///
    /// Joint frame `i` is canonical MDH frame `i`: `RotX(a) TransX(a) RotZ(t) TransZ(d)` equals
    /// `Trans(RotX(alpha) (a, 0, d)) RotX(alpha) RotZ(t)` because `TransZ(d)` commutes with `RotZ`.
    /// Link `i`'s body, given in its own frame (the table's link frame, or the URDF link), is carried
    /// into it by `body_frames[i]`, the payload by the flange transform; gravity is expressed in MDH
    /// frame 0.
    pub(crate) fn derive(c: &Canonical, params: &DynamicParams) -> Option<RigidModel> {
        let mut bodies = [RigidBody::zero(); DOF];
        for i in 0..DOF {
            bodies[i] = params.links[i]?;
        }
        let moved = |b: RigidBody, p: &Pose| {
            if *p == Pose::identity() {
                b
            } else {
                b.transformed(
                    p.rotation.to_rotation_matrix().matrix(),
                    &p.translation.vector,
                )
            }
        };
        for i in 0..DOF {
            bodies[i] = moved(bodies[i], &c.body_frames[i]);
        }
        let payload = params.payload.map(|b| moved(b, &c.flange));
        let joints = c.links.map(|l| {
            let (ca, sa) = cos_sin(l.alpha);
            JointPlacement {
                ca,
                sa,
                quarter: Quarter::of(ca, sa),
                p: Vec3::new(l.a, -sa * l.d, ca * l.d),
                theta_offset: l.theta_offset,
            }
        });
        let mut params_out = bodies.map(|b| b.about_origin());
        if let Some(p) = payload {
            // Origin-referenced parameters of bodies in the same frame simply add.
            let p = p.about_origin();
            let last = &mut params_out[DOF - 1];
            last.mass += p.mass;
            last.first_moment += p.first_moment;
            last.inertia += p.inertia;
        }
        let base_r = *c.base.rotation.to_rotation_matrix().matrix();
        Some(RigidModel {
            joints,
            bodies: params_out,
            gravity: if c.base == Pose::identity() {
                params.gravity
            } else {
                base_r.transpose() * params.gravity
            },
            base: c.base,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_twists() {
        use std::f64::consts::FRAC_PI_2;
        assert_eq!(cos_sin(0.0), (1.0, 0.0));
        assert_eq!(cos_sin(FRAC_PI_2), (0.0, 1.0));
        assert_eq!(cos_sin(-FRAC_PI_2), (0.0, -1.0));
        assert_eq!(cos_sin(2.0 * FRAC_PI_2), (-1.0, 0.0));
        let (c, s) = cos_sin(0.3);
        assert_eq!((c, s), (0.3f64.cos(), 0.3f64.sin()));
    }

    #[test]
    fn parallel_axis_and_transform() {
        let b = RigidBody::from_entries(2.0, [0.1, 0.0, 0.0], [1e-3, 2e-3, 2e-3, 0.0, 0.0, 0.0]);
        let o = b.about_origin();
        assert!((o.inertia[(1, 1)] - (2e-3 + 2.0 * 0.01)).abs() < 1e-15);
        assert!((o.inertia[(0, 0)] - 1e-3).abs() < 1e-15);
        assert!(b.validate("x").is_ok());
        let bad = RigidBody::from_entries(1.0, [0.0; 3], [1.0, 1.0, 3.0, 0.0, 0.0, 0.0]);
        assert!(bad.validate("x").is_err());
    }
}
