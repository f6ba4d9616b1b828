//! Planner and tool parameters as they appear in files and on the command line (mm and degrees in
//! the key names), with their defaults and checks.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::math::{Real, Vec3};

/// Which planner lays the passes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PlannerKind {
    /// Parallel vertical slicing planes.
    #[default]
    Raster,
    /// Two rasters at `cross_angle_deg` to each other.
    CrossHatch,
    /// Passes offset inward from each boundary loop.
    Boundary,
    /// A helix about an axis, for revolved parts.
    Spiral,
}

impl PlannerKind {
    /// The name used in files and flags.
    pub fn name(self) -> &'static str {
        match self {
            PlannerKind::Raster => "raster",
            PlannerKind::CrossHatch => "cross-hatch",
            PlannerKind::Boundary => "boundary",
            PlannerKind::Spiral => "spiral",
        }
    }

    /// Parses a planner name.
    ///
    /// # Errors
    /// [`Error::Config`] naming `planner` for an unknown name.
    pub fn parse(text: &str) -> Result<PlannerKind> {
        [
            PlannerKind::Raster,
            PlannerKind::CrossHatch,
            PlannerKind::Boundary,
            PlannerKind::Spiral,
        ]
        .into_iter()
        .find(|k| k.name() == text)
        .ok_or_else(|| {
            Error::config(
                "planner",
                format!("unknown planner \"{text}\" (raster, cross-hatch, boundary, spiral)"),
            )
        })
    }
}

/// How the raster's step-over is measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Spacing {
    /// The slicing planes are `line_spacing_mm` apart.
    #[default]
    Planar,
    /// The passes are `line_spacing_mm` apart along the surface, measured on the section of the part
    /// by the plane across the passes through the middle of the part (exact for extruded surfaces
    /// such as a cylinder cut along its axis).
    Surface,
}

/// How the tool may turn about its own axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Spin {
    /// Burnish chooses the spin along the whole path (round tools; the default).
    #[default]
    Free,
    /// Tool x stays along the direction of travel.
    Fixed,
}

/// Every planner's parameters (each planner reads its own; the others keep their defaults).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlannerParams {
    /// The planner (default raster).
    pub planner: PlannerKind,
    /// Raster: direction of the passes in the part's x-y plane from +x [deg] (default 0).
    pub direction_deg: Real,
    /// Raster: distance between passes [mm] (default 5).
    pub line_spacing_mm: Real,
    /// All: distance between contact points along a pass, from its start, the last step shorter
    /// [mm] (default 1).
    pub point_spacing_mm: Real,
    /// Raster: pieces shorter than this are dropped [mm] (default 0).
    pub min_segment_mm: Real,
    /// Raster: holes shorter than this along a pass are bridged [mm] (default 0).
    pub min_hole_mm: Real,
    /// Raster: planar or surface step-over (default planar).
    pub spacing: Spacing,
    /// Raster: every other pass reversed (default true).
    pub snake: bool,
    /// Cross-hatch: angle of the second raster to the first [deg] (default 90).
    pub cross_angle_deg: Real,
    /// Boundary: inward offset of the first pass from the boundary, and between passes [mm]
    /// (default 5).
    pub offset_mm: Real,
    /// Boundary: passes per boundary loop (default 1).
    pub count: usize,
    /// Spiral: a point of the axis in the part frame [mm] (default origin).
    pub axis_point_mm: [Real; 3],
    /// Spiral: axis direction in the part frame (default +z).
    pub axis: [Real; 3],
    /// Spiral: advance along the axis per turn [mm] (default 5).
    pub pitch_mm: Real,
}

impl Default for PlannerParams {
    fn default() -> Self {
        PlannerParams {
            planner: PlannerKind::Raster,
            direction_deg: 0.0,
            line_spacing_mm: 5.0,
            point_spacing_mm: 1.0,
            min_segment_mm: 0.0,
            min_hole_mm: 0.0,
            spacing: Spacing::Planar,
            snake: true,
            cross_angle_deg: 90.0,
            offset_mm: 5.0,
            count: 1,
            axis_point_mm: [0.0; 3],
            axis: [0.0, 0.0, 1.0],
            pitch_mm: 5.0,
        }
    }
}

/// Largest number of passes or points (or spiral ray casts) a planner may produce: a guard against a
/// spacing typed in the wrong unit turning into an allocation of billions (10 million contact points
/// take about 0.6 GB).
pub const MAX_POINTS: usize = 10_000_000;

/// Longest speed blend at the ends of a move [s] (an hour: beyond any program's need).
pub const MAX_BLEND_TIME_S: Real = 3600.0;

/// A distance on or off the part [mm], at most the largest part ([`crate::mesh::MAX_PART_SIZE_M`]),
/// so that a huge finite value is named here, not as a non-finite spline knot or "no pass" further
/// on.
pub(crate) fn within_part(key: &str, v: Real) -> Result<Real> {
    let max_mm = crate::mesh::MAX_PART_SIZE_M * 1e3;
    if v.abs() > max_mm {
        return Err(Error::config(
            key,
            format!(
                "{} mm is beyond {} mm, the largest part",
                crate::error::num(v),
                crate::error::num(max_mm)
            ),
        ));
    }
    Ok(v)
}

pub(crate) fn positive(key: &str, v: Real) -> Result<Real> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(Error::config(
            key,
            format!("must be finite and positive, got {}", crate::error::num(v)),
        ))
    }
}

pub(crate) fn non_negative(key: &str, v: Real) -> Result<Real> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(Error::config(
            key,
            format!(
                "must be finite and not negative, got {}",
                crate::error::num(v)
            ),
        ))
    }
}

impl PlannerParams {
    /// Checks every value the chosen planner reads.
    ///
    /// # Errors
    /// [`Error::Config`] naming the key and the value.
    pub fn check(&self) -> Result<()> {
        within_part(
            "point_spacing_mm",
            positive("point_spacing_mm", self.point_spacing_mm)?,
        )?;
        match self.planner {
            PlannerKind::Raster | PlannerKind::CrossHatch => {
                if !(self.direction_deg.abs() <= 360.0) {
                    return Err(Error::config(
                        "direction_deg",
                        format!(
                            "must be within +-360, got {}",
                            crate::error::num(self.direction_deg)
                        ),
                    ));
                }
                within_part(
                    "line_spacing_mm",
                    positive("line_spacing_mm", self.line_spacing_mm)?,
                )?;
                within_part(
                    "min_segment_mm",
                    non_negative("min_segment_mm", self.min_segment_mm)?,
                )?;
                within_part(
                    "min_hole_mm",
                    non_negative("min_hole_mm", self.min_hole_mm)?,
                )?;
                if self.planner == PlannerKind::CrossHatch
                    && !(self.cross_angle_deg.abs() <= 360.0
                        && self.cross_angle_deg.rem_euclid(180.0) != 0.0)
                {
                    return Err(Error::config(
                        "cross_angle_deg",
                        format!(
                            "must be within +-360 and not a multiple of 180, got {}",
                            crate::error::num(self.cross_angle_deg)
                        ),
                    ));
                }
            }
            PlannerKind::Boundary => {
                within_part("offset_mm", positive("offset_mm", self.offset_mm)?)?;
                if self.count == 0 || self.count > 1000 {
                    return Err(Error::config(
                        "count",
                        format!("must be 1 to 1000, got {}", self.count),
                    ));
                }
            }
            PlannerKind::Spiral => {
                within_part("pitch_mm", positive("pitch_mm", self.pitch_mm)?)?;
                let far = crate::experiment::bounds::MAX_DISTANCE_MM;
                if let Some(i) = self.axis_point_mm.iter().position(|x| !(x.abs() <= far)) {
                    return Err(Error::config(
                        format!("axis_point_mm[{i}]"),
                        format!(
                            "{} mm is not finite or beyond {} mm of the part's origin",
                            crate::error::num(self.axis_point_mm[i]),
                            crate::error::num(far)
                        ),
                    ));
                }
                let a = Vec3::from(self.axis);
                if !(a.iter().all(|x| x.is_finite()) && a.norm() > 1e-9) {
                    return Err(Error::config(
                        "axis",
                        format!("must be a finite non-zero vector, got {:?}", self.axis),
                    ));
                }
            }
        }
        Ok(())
    }
}

/// The tool on the passes: angles, offsets and speeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ToolParams {
    /// Lead: a right-hand turn about tool y [deg] (default 0).
    pub lead_deg: Real,
    /// Tilt: then about the new tool x [deg] (default 0).
    pub tilt_deg: Real,
    /// TCP distance from the contact point along the outward normal [mm] (default 0).
    pub standoff_mm: Real,
    /// Length of the approach and departure moves along the normal [mm] (default 20).
    pub approach_mm: Real,
    /// Extra height of the links above the highest approach point, along part z [mm] (default 10).
    pub clearance_mm: Real,
    /// Free or fixed spin about the tool axis (default free).
    pub spin: Spin,
    /// Spin sampling step of the free-spin search [deg] (default 5).
    pub spin_step_deg: Real,
    /// Feed along the passes [mm/s] (default 20).
    pub speed_mm_s: Real,
    /// Speed on approach, departure and link moves [mm/s] (default 100).
    pub link_speed_mm_s: Real,
    /// Time of each speed blend at the ends of a move [s] (default 0.2).
    pub blend_time_s: Real,
}

impl Default for ToolParams {
    fn default() -> Self {
        ToolParams {
            lead_deg: 0.0,
            tilt_deg: 0.0,
            standoff_mm: 0.0,
            approach_mm: 20.0,
            clearance_mm: 10.0,
            spin: Spin::Free,
            spin_step_deg: 5.0,
            speed_mm_s: 20.0,
            link_speed_mm_s: 100.0,
            blend_time_s: 0.2,
        }
    }
}

impl ToolParams {
    /// Checks every value.
    ///
    /// # Errors
    /// [`Error::Config`] naming the key and the value.
    pub fn check(&self) -> Result<()> {
        crate::path::ToolAngles::from_degrees(self.lead_deg, self.tilt_deg)?;
        // Distances off the part: bounded by the largest part, so that a huge finite value is named
        // here, not as a non-finite spline knot further on.
        for (key, v) in [
            ("standoff_mm", self.standoff_mm),
            ("approach_mm", self.approach_mm),
            ("clearance_mm", self.clearance_mm),
        ] {
            within_part(key, non_negative(key, v)?)?;
        }
        let step = positive("spin_step_deg", self.spin_step_deg)?;
        if step > 180.0 || (360.0 / step).fract().abs() > 1e-9 {
            return Err(Error::config(
                "spin_step_deg",
                format!(
                    "must divide 360 into a whole number of steps, got {}",
                    crate::error::num(step)
                ),
            ));
        }
        let max_feed = crate::process::config::MAX_FEED_MM_S;
        for (key, v) in [
            ("speed_mm_s", self.speed_mm_s),
            ("link_speed_mm_s", self.link_speed_mm_s),
        ] {
            if positive(key, v)? > max_feed {
                return Err(Error::config(
                    key,
                    format!(
                        "{} mm/s is beyond {} mm/s, faster than any arm",
                        crate::error::num(v),
                        crate::error::num(max_feed)
                    ),
                ));
            }
        }
        if positive("blend_time_s", self.blend_time_s)? > MAX_BLEND_TIME_S {
            return Err(Error::config(
                "blend_time_s",
                format!(
                    "{} s is beyond {} s",
                    crate::error::num(self.blend_time_s),
                    crate::error::num(MAX_BLEND_TIME_S)
                ),
            ));
        }
        Ok(())
    }
}
