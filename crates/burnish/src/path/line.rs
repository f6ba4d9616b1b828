//! A straight line between two points of the workpiece frame.

use super::{Path, PathPoint, Placement};
use crate::error::{Error, Result};
use crate::math::{Real, Vec3};

/// A straight segment from `start` to `end` (workpiece frame) at constant tool orientation.
#[derive(Debug, Clone, PartialEq)]
pub struct Line {
    start: Vec3,
    dir: Vec3,
    length: Real,
    placement: Placement,
}

impl Line {
    /// A line from `start` to `end` [m], in the workpiece frame.
    ///
    /// # Errors
    /// [`Error::Config`] when a coordinate is not finite or the end points coincide.
    pub fn new(start: Vec3, end: Vec3, placement: Placement) -> Result<Line> {
        if !(start.iter().chain(end.iter()).all(|x| x.is_finite())) {
            return Err(Error::config("path.start_mm/end_mm", "must be finite"));
        }
        let d = end - start;
        let length = d.norm();
        if length < 1e-9 {
            return Err(Error::config(
                "path.end_mm",
                "coincides with path.start_mm: a line needs two distinct points",
            ));
        }
        Ok(Line {
            start,
            dir: d / length,
            length,
            placement,
        })
    }
}

impl Path for Line {
    fn length(&self) -> Real {
        self.length
    }

    fn sample(&self, s: Real) -> PathPoint {
        let s = s.clamp(0.0, self.length);
        self.placement
            .place(self.start + self.dir * s, self.dir, Vec3::zeros())
    }

    fn axial_rate(&self) -> Option<Real> {
        Some(self.dir.z)
    }

    fn describe(&self) -> String {
        let e = self.start + self.dir * self.length;
        format!(
            "line from ({:.3}, {:.3}, {:.3}) to ({:.3}, {:.3}, {:.3}) mm, {:.3} mm long",
            self.start.x * 1e3,
            self.start.y * 1e3,
            self.start.z * 1e3,
            e.x * 1e3,
            e.y * 1e3,
            e.z * 1e3,
            self.length * 1e3
        )
    }
}
