//! Paths: geometry only, no time. A [`Path`] gives the TCP pose at a path parameter `s` (arc length of
//! the TCP position for every built-in path, [m]) and its first and second derivatives with respect to
//! `s`. A time law ([`crate::timing`]) turns `s` into a function of time.
//!
//! Built-in paths live in a workpiece frame (the paper's Eq. 11) and keep the tool orientation constant
//! (Eq. 12) by default: [`Helix`] (Eq. 10), [`Line`] and [`Arc`]. Each can instead stand the tool on
//! the normal of its natural surface ([`OrientationLaw::Normal`], issue 11 item 1): the helix's
//! cylinder (the tool axis points at the helix axis), the workpiece x-y plane for the line and the arc
//! (the tool axis along workpiece -z); the exact frame and rates come from [`frames::tool_frame`].

mod arc;
pub mod frames;
mod helix;
mod line;

pub use arc::Arc;
pub use frames::{SurfaceJet, ToolAngles};
pub use helix::{Handedness, Helix};
pub use line::Line;

use nalgebra::{Matrix3, UnitQuaternion};

use frames::tool_frame;

use crate::math::{Pose, Real, Spatial, Vec3};
use crate::robot::Robot;

/// The pose of a path at one parameter value and its derivatives with respect to the parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathPoint {
    /// TCP pose in the base frame [m].
    pub pose: Pose,
    /// First derivative: `[dp/ds; w_s]`, with `w_s` the angular rate per unit of `s` [-, rad/m].
    pub d1: Spatial,
    /// Second derivative: `[d²p/ds²; dw_s/ds]` [1/m, rad/m²].
    pub d2: Spatial,
}

/// A geometric path of the TCP, parametrised by `s` in `[0, length()]`.
pub trait Path: Send + Sync + std::fmt::Debug {
    /// The parameter range `[0, length]`; for the built-in paths, the arc length of the TCP position [m].
    fn length(&self) -> Real;

    /// Pose and derivatives at `s` (clamped to `[0, length]`).
    fn sample(&self, s: Real) -> PathPoint;

    /// The path's advance along its workpiece z axis per unit of `s`, if constant (helix, line) [-].
    /// The paper's time law (constant speed along z) needs it.
    fn axial_rate(&self) -> Option<Real> {
        None
    }

    /// A one-line description with units, for reports.
    fn describe(&self) -> String;

    /// Interior parameters where the tangent may jump (segments meeting at an angle), increasing: a
    /// timing must come to rest there. None by default (the built-in paths are smooth).
    fn corners(&self) -> Vec<Real> {
        Vec::new()
    }

    /// The paper's node twist and acceleration (Eq. 17 and Eq. 20) at `s` for a parameter rate `sd`
    /// [m/s], where the path has them (the helix). They are wrong (paper-notes.md items 4-5) and exist
    /// only to reproduce the paper: Burnish uses the exact derivatives.
    fn paper_node_rates(&self, _s: Real, _sd: Real) -> Option<(Spatial, Spatial)> {
        None
    }
}

/// A shared path is a path: the experiment's setup and the report's view of a mesh job hold one
/// [`crate::toolpath::ToolPath`].
impl<P: Path + ?Sized> Path for std::sync::Arc<P> {
    fn length(&self) -> Real {
        (**self).length()
    }
    fn sample(&self, s: Real) -> PathPoint {
        (**self).sample(s)
    }
    fn axial_rate(&self) -> Option<Real> {
        (**self).axial_rate()
    }
    fn describe(&self) -> String {
        (**self).describe()
    }
    fn paper_node_rates(&self, s: Real, sd: Real) -> Option<(Spatial, Spatial)> {
        (**self).paper_node_rates(s, sd)
    }
    fn corners(&self) -> Vec<Real> {
        (**self).corners()
    }
}

/// Where the tool points along a path: a constant orientation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ToolOrientation {
    /// The TCP orientation of the robot at q = 0 (for the IRB120 flange: tool axis along base +x).
    /// This is the default experiment's choice (paper-notes.md).
    Home,
    /// A fixed orientation in the workpiece frame.
    Fixed(UnitQuaternion<Real>),
}

impl ToolOrientation {
    /// The orientation in the base frame for a robot and a workpiece frame.
    pub fn in_base(&self, robot: &Robot, base_from_workpiece: &Pose) -> UnitQuaternion<Real> {
        match self {
            ToolOrientation::Home => robot.forward(&crate::math::Joints::zeros()).rotation,
            ToolOrientation::Fixed(q) => base_from_workpiece.rotation * q,
        }
    }
}

/// A workpiece frame and a constant tool orientation: how local curve geometry becomes TCP poses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// The workpiece frame in the base frame (Eq. 11) [m].
    pub base_from_workpiece: Pose,
    /// The tool orientation in the base frame.
    pub orientation: UnitQuaternion<Real>,
}

/// How a built-in path orients the tool along itself.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum OrientationLaw {
    /// The [`Placement`]'s constant orientation (the default experiment's choice).
    #[default]
    Constant,
    /// The tool on the normal of the path's natural surface, turned by lead and tilt
    /// ([`frames::tool_frame`]): x along the travel, z into the surface.
    Normal(ToolAngles),
}

impl Placement {
    /// A point of a curve given in the workpiece frame, with its derivatives, as a [`PathPoint`] (Eq. 13).
    #[inline]
    pub(crate) fn place(&self, p: Vec3, dp: Vec3, ddp: Vec3) -> PathPoint {
        let r = &self.base_from_workpiece.rotation;
        let pos = self.base_from_workpiece * nalgebra::Point3::from(p);
        let d1 = r * dp;
        let d2 = r * ddp;
        PathPoint {
            pose: Pose::from_parts(pos.coords.into(), self.orientation),
            d1: Spatial::new(d1.x, d1.y, d1.z, 0.0, 0.0, 0.0),
            d2: Spatial::new(d2.x, d2.y, d2.z, 0.0, 0.0, 0.0),
        }
    }

    /// A point of a curve on its natural surface (workpiece frame) as a [`PathPoint`] with the tool on
    /// the surface normal, turned by the constant `angles` rotation. `None` where the frame is
    /// undefined (the travel along the normal).
    #[inline]
    pub(crate) fn place_on_surface(
        &self,
        jet: &SurfaceJet,
        angles: &Matrix3<Real>,
    ) -> Option<PathPoint> {
        let f = tool_frame(jet, angles)?;
        let r = &self.base_from_workpiece.rotation;
        let pos = self.base_from_workpiece * nalgebra::Point3::from(jet.p[0]);
        let (d1, d2, w, dw) = (r * jet.p[1], r * jet.p[2], r * f.w, r * f.dw);
        Some(PathPoint {
            pose: Pose::from_parts(pos.coords.into(), r * f.rotation),
            d1: Spatial::new(d1.x, d1.y, d1.z, w.x, w.y, w.z),
            d2: Spatial::new(d2.x, d2.y, d2.z, dw.x, dw.y, dw.z),
        })
    }
}

/// The orientation law of a built-in path, resolved: `None` for constant, or the lead-tilt rotation.
pub(crate) fn resolve_law(law: OrientationLaw) -> Option<Matrix3<Real>> {
    match law {
        OrientationLaw::Constant => None,
        OrientationLaw::Normal(a) => Some(a.rotation()),
    }
}

pub(crate) fn check_positive(key: &str, v: Real) -> crate::Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(crate::Error::config(
            key,
            format!("must be finite and positive, got {v}"),
        ))
    }
}

pub(crate) fn check_finite_value(key: &str, v: Real) -> crate::Result<()> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(crate::Error::config(
            key,
            format!("must be finite, got {v}"),
        ))
    }
}
