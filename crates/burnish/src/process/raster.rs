//! A boustrophedon raster over the rectangle of a plane grid: the path `burnish removal` schedules a
//! feed along. (Surface tool paths on meshes belong to the tool-path module of issue 11; this one only
//! needs a rectangle.)

use super::metrics::Passes;
use super::surface::PlaneGrid;
use crate::error::{Error, Result};
use crate::math::Real;

/// At most this many raster points.
pub const MAX_RASTER_POINTS: usize = 2_000_000;

/// A raster's parameters [rad, m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RasterSpec {
    /// Direction of the passes from the x axis [rad].
    pub direction: Real,
    /// Spacing between passes [m].
    pub line_spacing: Real,
    /// Largest spacing of the points along a pass [m] (each pass is split evenly).
    pub point_spacing: Real,
}

/// The raster's points on `z = 0`, in path order, and where each pass starts.
#[derive(Debug, Clone, PartialEq)]
pub struct Raster {
    /// Points [m].
    pub points: Vec<[Real; 3]>,
    /// Index of the first point of each pass.
    pub pass_starts: Vec<usize>,
    /// Direction and spacing, for the ripple metric.
    pub passes: Passes,
}

impl RasterSpec {
    /// The raster over the grid's rectangle: passes `line_spacing` apart, centred on the rectangle and
    /// reaching its edges, alternating in direction, each pass joined to the next along the edge.
    ///
    /// # Errors
    /// [`Error::Config`] for a non-finite direction, a non-positive spacing, or more than
    /// [`MAX_RASTER_POINTS`] points.
    pub fn plan(&self, grid: &PlaneGrid) -> Result<Raster> {
        if !self.direction.is_finite() {
            return Err(Error::config(
                "raster.direction_deg",
                format!("is not finite ({})", self.direction),
            ));
        }
        for (key, v) in [
            ("raster.line_spacing_mm", self.line_spacing),
            ("raster.point_spacing_mm", self.point_spacing),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::config(
                    key,
                    format!("must be positive and finite, got {}", v * 1e3),
                ));
            }
        }
        let (s, c) = self.direction.sin_cos();
        let (along, across) = ([c, s], [-s, c]);
        let [x0, y0] = grid.origin();
        let [x1, y1] = grid.end();
        let corners = [[x0, y0], [x1, y0], [x0, y1], [x1, y1]];
        let proj = |p: [Real; 2], d: [Real; 2]| p[0] * d[0] + p[1] * d[1];
        let (wlo, whi) = corners
            .iter()
            .fold((Real::INFINITY, Real::NEG_INFINITY), |(a, b), p| {
                (a.min(proj(*p, across)), b.max(proj(*p, across)))
            });
        let lines = ((whi - wlo) / self.line_spacing + 1e-9).floor() + 1.0;
        if lines > MAX_RASTER_POINTS as Real {
            return Err(Error::config(
                "raster.line_spacing_mm",
                format!(
                    "{} passes are too many (at most {MAX_RASTER_POINTS})",
                    crate::error::approx(lines)
                ),
            ));
        }
        let lines = lines as usize;
        let w_first = 0.5 * (wlo + whi) - 0.5 * (lines - 1) as Real * self.line_spacing;
        let mut points = Vec::new();
        let mut pass_starts = Vec::with_capacity(lines);
        for l in 0..lines {
            let w = w_first + l as Real * self.line_spacing;
            // The pass {p = w across + u along} clipped to the rectangle.
            let (mut ulo, mut uhi) = (Real::NEG_INFINITY, Real::INFINITY);
            for (k, (lo, hi)) in [(x0, x1), (y0, y1)].into_iter().enumerate() {
                let (base, d) = (w * across[k], along[k]);
                if d.abs() < 1e-15 {
                    if base < lo - 1e-12 || base > hi + 1e-12 {
                        ulo = Real::INFINITY;
                    }
                } else {
                    let (a, b) = ((lo - base) / d, (hi - base) / d);
                    ulo = ulo.max(a.min(b));
                    uhi = uhi.min(a.max(b));
                }
            }
            if !(ulo <= uhi) {
                continue;
            }
            let steps = ((uhi - ulo) / self.point_spacing - 1e-9).ceil().max(1.0);
            if points.len() as Real + steps + 1.0 > MAX_RASTER_POINTS as Real {
                return Err(Error::config(
                    "raster.point_spacing_mm",
                    format!("the raster would exceed {MAX_RASTER_POINTS} points"),
                ));
            }
            let steps = steps as usize;
            pass_starts.push(points.len());
            for q in 0..=steps {
                let f = q as Real / steps as Real;
                let f = if pass_starts.len().is_multiple_of(2) {
                    1.0 - f
                } else {
                    f
                };
                let u = ulo + f * (uhi - ulo);
                points.push([
                    (w * across[0] + u * along[0]).clamp(x0, x1),
                    (w * across[1] + u * along[1]).clamp(y0, y1),
                    0.0,
                ]);
            }
        }
        if points.len() < 2 {
            return Err(Error::config(
                "raster",
                "the raster has fewer than two points on the surface",
            ));
        }
        Ok(Raster {
            points,
            pass_starts,
            passes: Passes {
                direction: self.direction,
                spacing: self.line_spacing,
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn raster_covers_the_rectangle_in_snake_order() {
        let grid = PlaneGrid::new([0.0, 0.1], [0.0, 0.06], 1e-3).unwrap();
        let r = RasterSpec {
            direction: 0.0,
            line_spacing: 0.002,
            point_spacing: 0.001,
        }
        .plan(&grid)
        .unwrap();
        assert_eq!(r.pass_starts.len(), 31);
        assert_eq!(r.points.len(), 31 * 101);
        assert_eq!(r.points[0], [0.0, 0.0, 0.0]);
        assert_eq!(r.points[100], [0.1, 0.0, 0.0]);
        assert_eq!(r.points[101][0], 0.1);
        assert!((r.points[101][1] - 0.002).abs() < 1e-15);
        // Steps along the path never exceed the point spacing, except the joins (the line spacing).
        for w in r.points.windows(2) {
            let d = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
            assert!(d <= 0.002 + 1e-12, "{d}");
        }
        let e = RasterSpec {
            direction: 0.3,
            line_spacing: 1e-9,
            point_spacing: 1e-3,
        }
        .plan(&grid)
        .unwrap_err();
        assert!(e.to_string().starts_with("raster."), "{e}");
    }
}
