//! The spatial helix of the paper's Eq. 10, in a workpiece frame.

use std::f64::consts::TAU;

use nalgebra::Matrix3;

use super::frames::SurfaceJet;
use super::{
    OrientationLaw, Path, PathPoint, Placement, check_finite_value, check_positive, resolve_law,
};
use crate::error::Result;
use crate::math::Spatial;
use crate::math::{Real, Vec3, sin_cos};

/// Which way a helix winds as it advances along +z.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Handedness {
    /// Counter-clockwise about +z seen from +z (the paper's Eq. 10).
    Right,
    /// Clockwise about +z.
    Left,
}

/// A helix about the workpiece z axis (Eq. 10): radius `r`, pitch `p` (advance per turn), `turns`
/// turns from the start angle, advancing along +z:
/// `x = r cos(phi0 + sigma theta)`, `y = r sin(phi0 + sigma theta)`, `z = p theta / 2 pi`,
/// with `sigma = +1` for right-handed and the swept angle `theta = s / sqrt(r² + (p / 2 pi)²)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Helix {
    radius: Real,
    pitch: Real,
    turns: Real,
    start_angle: Real,
    sigma: Real,
    /// Arc length per radian of sweep [m/rad].
    per_rad: Real,
    placement: Placement,
    /// `None`: the placement's constant orientation; else the tool on the cylinder's normal, turned
    /// by this lead-tilt rotation.
    law: Option<Matrix3<Real>>,
}

impl Helix {
    /// A helix of `radius` [m], `pitch` [m per turn], `turns` [-], starting at `start_angle` [rad]
    /// about the workpiece z axis.
    ///
    /// # Errors
    /// [`crate::Error::Config`] for a non-positive or non-finite radius, pitch or turn count.
    pub fn new(
        radius: Real,
        pitch: Real,
        turns: Real,
        start_angle: Real,
        handedness: Handedness,
        placement: Placement,
    ) -> Result<Helix> {
        check_positive("path.radius_mm", radius)?;
        check_positive("path.pitch_mm", pitch)?;
        check_positive("path.turns", turns)?;
        check_finite_value("path.start_angle_deg", start_angle)?;
        let lead = pitch / TAU;
        Ok(Helix {
            radius,
            pitch,
            turns,
            start_angle,
            sigma: match handedness {
                Handedness::Right => 1.0,
                Handedness::Left => -1.0,
            },
            per_rad: (radius * radius + lead * lead).sqrt(),
            placement,
            law: None,
        })
    }

    /// The same helix with another orientation law. [`OrientationLaw::Normal`] stands the tool on
    /// the helix's cylinder: tool z points at the helix axis (along `-n`, `n` the outward radial),
    /// x along the travel; the tool then turns at the constant rate `sigma / sqrt(r² + (p / 2 pi)²)`
    /// about the workpiece z axis.
    pub fn with_orientation(mut self, law: OrientationLaw) -> Helix {
        self.law = resolve_law(law);
        self
    }

    /// The helix's inclination `atan(p / (2 pi r))` [rad] (the paper's phi0 = 0.0952 for r = 100 mm,
    /// p = 60 mm).
    pub fn inclination(&self) -> Real {
        (self.pitch / (TAU * self.radius)).atan()
    }

    /// The swept angle [rad] at path parameter `s` [m].
    pub fn angle_at(&self, s: Real) -> Real {
        s / self.per_rad
    }
}

impl Path for Helix {
    fn length(&self) -> Real {
        TAU * self.turns * self.per_rad
    }

    fn sample(&self, s: Real) -> PathPoint {
        let s = s.clamp(0.0, self.length());
        let theta = s / self.per_rad;
        let (sn, cs) = sin_cos(self.start_angle + self.sigma * theta);
        let (r, k) = (self.radius, 1.0 / self.per_rad);
        let lead = self.pitch / TAU;
        let p = Vec3::new(r * cs, r * sn, lead * theta);
        let dp = Vec3::new(-r * sn * self.sigma * k, r * cs * self.sigma * k, lead * k);
        let ddp = Vec3::new(-r * cs * k * k, -r * sn * k * k, 0.0);
        if let Some(angles) = &self.law {
            let sk = self.sigma * k;
            let jet = SurfaceJet {
                p: [
                    p,
                    dp,
                    ddp,
                    Vec3::new(r * sn * sk * k * k, -r * cs * sk * k * k, 0.0),
                ],
                n: [
                    Vec3::new(cs, sn, 0.0),
                    Vec3::new(-sn * sk, cs * sk, 0.0),
                    Vec3::new(-cs * k * k, -sn * k * k, 0.0),
                ],
            };
            // The tangent always has a component across the radial normal (r > 0), so the frame
            // exists; the constant placement is only a formal fallback.
            if let Some(point) = self.placement.place_on_surface(&jet, angles) {
                return point;
            }
        }
        self.placement.place(p, dp, ddp)
    }

    fn axial_rate(&self) -> Option<Real> {
        Some(self.pitch / TAU / self.per_rad)
    }

    /// Eq. 17 as printed: `v_x = w_z r sin(theta)`, `v_y = w_z r cos(theta)`, `v_z` the axial speed,
    /// `w_x = w_y = 0`, `w_z = 2 pi / (p / pi)` with `p` in millimetres (so about 0.33 rad/s for
    /// p = 60 mm); Eq. 20: zero acceleration. In the workpiece frame, turned into the base frame.
    fn paper_node_rates(&self, s: Real, sd: Real) -> Option<(Spatial, Spatial)> {
        let theta = self.start_angle + self.sigma * s.clamp(0.0, self.length()) / self.per_rad;
        let (sn, cs) = sin_cos(theta);
        let wz = TAU / (self.pitch * 1e3 / std::f64::consts::PI);
        let v = Vec3::new(
            wz * self.radius * sn,
            wz * self.radius * cs,
            self.pitch / TAU / self.per_rad * sd,
        );
        let w = Vec3::new(0.0, 0.0, wz);
        let r = &self.placement.base_from_workpiece.rotation;
        let (v, w) = (r * v, r * w);
        Some((Spatial::new(v.x, v.y, v.z, w.x, w.y, w.z), Spatial::zeros()))
    }

    fn describe(&self) -> String {
        format!(
            "helix r = {:.3} mm, pitch = {:.3} mm, {} turn(s), start {:.2} deg, {}-handed",
            self.radius * 1e3,
            self.pitch * 1e3,
            crate::error::num(self.turns),
            self.start_angle.to_degrees(),
            if self.sigma > 0.0 { "right" } else { "left" }
        )
    }
}
