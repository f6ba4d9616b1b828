//! The surfaces material is removed from: a grid on a plane ([`PlaneGrid`]) and a cloud of points with
//! normals ([`PointSurface`], the vertices of a mesh), and the executed TCP motion over them
//! ([`TcpTrajectory`]).

use crate::error::{Error, Result, approx, check_finite, num};
use crate::experiment::bounds::{MAX_DISTANCE_MM, MAX_DURATION_S};
use crate::math::Real;

/// At most this many grid points (a 10000 x 10000 grid: 800 MB of depths). A request asking for more
/// is an error, not an allocation the machine cannot make.
pub const MAX_GRID_POINTS: usize = 100_000_000;

/// A regular grid on the plane `z = 0` of the trajectory's frame, outward normal `+z`; point `(i, j)`
/// sits at `(x0 + i h, y0 + j h)` and its depth at index `j nx + i` (rows along x).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneGrid {
    x0: Real,
    y0: Real,
    spacing: Real,
    nx: usize,
    ny: usize,
}

impl PlaneGrid {
    /// The grid covering `x` and `y` ([min, max] [m]) with `spacing` [m]: the points
    /// `min, min + h, ...` up to `max` (within 1e-9 h).
    ///
    /// # Errors
    /// [`Error::Config`] for a non-finite or empty range, a non-positive spacing, or more than
    /// [`MAX_GRID_POINTS`] points.
    pub fn new(x: [Real; 2], y: [Real; 2], spacing: Real) -> Result<PlaneGrid> {
        if !(spacing.is_finite() && spacing > 0.0) {
            return Err(Error::config(
                "resolution_mm",
                format!("must be positive and finite, got {}", spacing * 1e3),
            ));
        }
        let count = |key: &str, r: [Real; 2]| -> Result<usize> {
            if !(r[0].is_finite() && r[1].is_finite() && r[1] > r[0]) {
                return Err(Error::config(
                    key,
                    format!(
                        "must be [min, max] with min < max, got [{}, {}]",
                        r[0] * 1e3,
                        r[1] * 1e3
                    ),
                ));
            }
            let n = ((r[1] - r[0]) / spacing + 1e-9).floor() + 1.0;
            if n > MAX_GRID_POINTS as Real {
                return Err(Error::config(
                    "resolution_mm",
                    format!(
                        "{} mm gives {n:.3e} grid points along {} over [{}, {}] mm, more than the \
                         limit of {MAX_GRID_POINTS}; use a coarser resolution",
                        crate::error::approx(spacing * 1e3),
                        &key[..1],
                        crate::error::approx(r[0] * 1e3),
                        crate::error::approx(r[1] * 1e3)
                    ),
                ));
            }
            Ok(n as usize)
        };
        let nx = count("x_mm", x)?;
        let ny = count("y_mm", y)?;
        if nx.saturating_mul(ny) > MAX_GRID_POINTS {
            return Err(Error::config(
                "resolution_mm",
                format!(
                    "{nx} x {ny} grid points exceed the limit of {MAX_GRID_POINTS}; use a coarser \
                     resolution"
                ),
            ));
        }
        Ok(PlaneGrid {
            x0: x[0],
            y0: y[0],
            spacing,
            nx,
            ny,
        })
    }

    /// Points along x.
    pub fn nx(&self) -> usize {
        self.nx
    }

    /// Points along y.
    pub fn ny(&self) -> usize {
        self.ny
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.nx * self.ny
    }

    /// True for a grid without points (never, once built).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Grid spacing [m].
    pub fn spacing(&self) -> Real {
        self.spacing
    }

    /// x of column `i` [m].
    #[inline]
    pub fn x(&self, i: usize) -> Real {
        self.x0 + i as Real * self.spacing
    }

    /// y of row `j` [m].
    #[inline]
    pub fn y(&self, j: usize) -> Real {
        self.y0 + j as Real * self.spacing
    }

    /// The first corner `(x0, y0)` [m].
    pub fn origin(&self) -> [Real; 2] {
        [self.x0, self.y0]
    }

    /// The last corner [m].
    pub fn end(&self) -> [Real; 2] {
        [self.x(self.nx - 1), self.y(self.ny - 1)]
    }

    /// The column range `[lo, hi)` of the points with `|x - c| <= r` [m].
    #[inline]
    pub(crate) fn columns(&self, c: Real, r: Real) -> (usize, usize) {
        index_range(c - self.x0, r, self.spacing, self.nx)
    }

    /// The row range `[lo, hi)` of the points with `|y - c| <= r` [m].
    #[inline]
    pub(crate) fn rows(&self, c: Real, r: Real) -> (usize, usize) {
        index_range(c - self.y0, r, self.spacing, self.ny)
    }
}

/// Indices `k` in `[0, n)` with `|k h - c| <= r`, as `[lo, hi)` (empty when `lo >= hi`).
#[inline]
fn index_range(c: Real, r: Real, h: Real, n: usize) -> (usize, usize) {
    let lo = ((c - r) / h).ceil();
    let hi = ((c + r) / h).floor() + 1.0;
    // Float-to-int casts saturate, so far-away centres give empty ranges, not wrapped ones.
    let lo = lo.max(0.0) as usize;
    let hi = (hi.max(0.0) as usize).min(n);
    (lo.min(hi), hi)
}

/// Timed TCP samples of an executed motion, in the frame of the surface: time, position of the TCP
/// (the tool's contact point at zero tilt) and the tool axis (pointing from the tool into the part).
/// Between samples the motion is linear in time.
#[derive(Debug, Clone, PartialEq)]
pub struct TcpTrajectory {
    t: Vec<Real>,
    position: Vec<[Real; 3]>,
    axis: Option<Vec<[Real; 3]>>,
}

/// The default tool axis: straight down onto the plane `z = 0`.
pub const DEFAULT_AXIS: [Real; 3] = [0.0, 0.0, -1.0];

impl TcpTrajectory {
    /// A trajectory from times [s], positions [m] and tool axes (unit after normalisation; `None`:
    /// [`DEFAULT_AXIS`] throughout).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for fewer than two samples, lengths that differ, decreasing times or a
    /// zero axis; [`Error::NonFinite`] for a non-finite value (naming `t_s[i]`, `xyz_mm[i]`,
    /// `tool_axis[i]`).
    pub fn new(
        t: Vec<Real>,
        position: Vec<[Real; 3]>,
        axis: Option<Vec<[Real; 3]>>,
    ) -> Result<TcpTrajectory> {
        if t.len() < 2 {
            return Err(Error::invalid(
                "trajectory.t_s",
                format!("needs at least two samples, got {}", t.len()),
            ));
        }
        if position.len() != t.len() {
            return Err(Error::invalid(
                "trajectory.xyz_mm",
                format!("has {} samples, t_s has {}", position.len(), t.len()),
            ));
        }
        check_finite("trajectory.t_s", &t)?;
        if let Some(k) = t.windows(2).position(|w| w[1] < w[0]) {
            return Err(Error::invalid(
                format!("trajectory.t_s[{}]", k + 1),
                format!("decreases ({} s after {} s)", t[k + 1], t[k]),
            ));
        }
        if let Some(k) = t.iter().position(|x| x.abs() > MAX_DURATION_S) {
            return Err(Error::invalid(
                format!("trajectory.t_s[{k}]"),
                format!(
                    "{} s is beyond {} s, longer than any program",
                    num(t[k]),
                    num(MAX_DURATION_S)
                ),
            ));
        }
        check_finite("trajectory.xyz_mm", position.as_flattened())?;
        check_reach("trajectory.xyz_mm", &position)?;
        let axis = match axis {
            None => None,
            Some(mut a) => {
                if a.len() != t.len() {
                    return Err(Error::invalid(
                        "trajectory.tool_axis",
                        format!("has {} samples, t_s has {}", a.len(), t.len()),
                    ));
                }
                check_finite("trajectory.tool_axis", a.as_flattened())?;
                for (k, v) in a.iter_mut().enumerate() {
                    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                    if !(n > 1e-12) {
                        return Err(Error::invalid(
                            format!("trajectory.tool_axis[{k}]"),
                            "is zero",
                        ));
                    }
                    v.iter_mut().for_each(|x| *x /= n);
                }
                Some(a)
            }
        };
        Ok(TcpTrajectory { t, position, axis })
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Never true (at least two samples).
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Times [s].
    pub fn t(&self) -> &[Real] {
        &self.t
    }

    /// Positions [m].
    pub fn position(&self) -> &[[Real; 3]] {
        &self.position
    }

    /// Tool axis at sample `k` (unit).
    #[inline]
    pub fn axis(&self, k: usize) -> [Real; 3] {
        match &self.axis {
            None => DEFAULT_AXIS,
            Some(a) => a[k],
        }
    }

    /// True if every sample has the same tool axis storage (none given).
    pub fn constant_axis(&self) -> bool {
        self.axis.is_none()
    }
}

/// A surface given as points with outward unit normals and the area each point stands for (the
/// vertices of a mesh with a third of the area of each adjacent triangle, or 1 each when unknown).
#[derive(Debug, Clone, PartialEq)]
pub struct PointSurface {
    points: Vec<[Real; 3]>,
    normals: Vec<[Real; 3]>,
    areas: Vec<Real>,
}

/// Refuses a point [m] farther than [`MAX_DISTANCE_MM`] from the origin in any coordinate (shown in
/// mm, as the request's key says): a 1e300 mm point gave "all depths 0" with exit 0.
fn check_reach(key: &str, points: &[[Real; 3]]) -> Result<()> {
    for (k, p) in points.iter().enumerate() {
        if let Some(c) = p.iter().position(|x| x.abs() * 1e3 > MAX_DISTANCE_MM) {
            return Err(Error::invalid(
                format!("{key}[{k}][{c}]"),
                format!(
                    "{} mm is beyond {} mm, farther than any robot cell",
                    approx(p[c] * 1e3),
                    num(MAX_DISTANCE_MM)
                ),
            ));
        }
    }
    Ok(())
}

impl PointSurface {
    /// A surface from points [m], normals (normalised here) and optional areas [m²] (default 1 each).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for no points, lengths that differ, a zero normal or a negative area;
    /// [`Error::NonFinite`] for a non-finite value.
    pub fn new(
        points: Vec<[Real; 3]>,
        mut normals: Vec<[Real; 3]>,
        areas: Option<Vec<Real>>,
    ) -> Result<PointSurface> {
        if points.is_empty() {
            return Err(Error::invalid("surface.xyz_mm", "needs at least one point"));
        }
        if normals.len() != points.len() {
            return Err(Error::invalid(
                "surface.normals",
                format!("has {} entries, xyz_mm has {}", normals.len(), points.len()),
            ));
        }
        check_finite("surface.xyz_mm", points.as_flattened())?;
        check_reach("surface.xyz_mm", &points)?;
        check_finite("surface.normals", normals.as_flattened())?;
        for (k, v) in normals.iter_mut().enumerate() {
            let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            if !(n > 1e-12) {
                return Err(Error::invalid(format!("surface.normals[{k}]"), "is zero"));
            }
            v.iter_mut().for_each(|x| *x /= n);
        }
        let areas = match areas {
            None => vec![1.0; points.len()],
            Some(a) => {
                if a.len() != points.len() {
                    return Err(Error::invalid(
                        "surface.areas",
                        format!("has {} entries, xyz_mm has {}", a.len(), points.len()),
                    ));
                }
                check_finite("surface.areas", &a)?;
                if let Some(k) = a.iter().position(|&x| x < 0.0) {
                    return Err(Error::invalid(format!("surface.areas[{k}]"), "is negative"));
                }
                a
            }
        };
        Ok(PointSurface {
            points,
            normals,
            areas,
        })
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Never true.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Points [m].
    pub fn points(&self) -> &[[Real; 3]] {
        &self.points
    }

    /// Unit normals.
    pub fn normals(&self) -> &[[Real; 3]] {
        &self.normals
    }

    /// Areas [m²] (or 1 each).
    pub fn areas(&self) -> &[Real] {
        &self.areas
    }
}

/// A uniform spatial hash of points: the points sorted by cell, and a map from cell to its run.
#[derive(Debug, Clone)]
pub(crate) struct SpatialHash {
    cell: Real,
    order: Vec<u32>,
    runs: std::collections::HashMap<[i64; 3], (u32, u32)>,
}

impl SpatialHash {
    /// The hash of `points` with cubic cells of side `cell` [m].
    pub(crate) fn new(points: &[[Real; 3]], cell: Real) -> SpatialHash {
        let key = |p: &[Real; 3]| p.map(|x| (x / cell).floor() as i64);
        let mut order: Vec<u32> = (0..points.len() as u32).collect();
        order.sort_unstable_by_key(|&i| key(&points[i as usize]));
        let mut runs = std::collections::HashMap::new();
        let mut start = 0;
        while start < order.len() {
            let k = key(&points[order[start] as usize]);
            let mut end = start + 1;
            while end < order.len() && key(&points[order[end] as usize]) == k {
                end += 1;
            }
            runs.insert(k, (start as u32, end as u32));
            start = end;
        }
        SpatialHash { cell, order, runs }
    }

    /// True if `pred(index)` holds for a point in the cells that the ball of radius `r <= cell`
    /// around `c` touches; stops at the first.
    #[inline]
    pub(crate) fn any_near(&self, c: [Real; 3], mut pred: impl FnMut(usize) -> bool) -> bool {
        let k = c.map(|x| (x / self.cell).floor() as i64);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(&(s, e)) = self.runs.get(&[k[0] + dx, k[1] + dy, k[2] + dz])
                        && self.order[s as usize..e as usize]
                            .iter()
                            .any(|&i| pred(i as usize))
                    {
                        return true;
                    }
                }
            }
        }
        false
    }

    /// Calls `f(index)` for every point in the cells that the ball of radius `r <= cell` around `c`
    /// touches (a superset of the points within `r`).
    #[inline]
    pub(crate) fn near(&self, c: [Real; 3], mut f: impl FnMut(usize)) {
        let k = c.map(|x| (x / self.cell).floor() as i64);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(&(s, e)) = self.runs.get(&[k[0] + dx, k[1] + dy, k[2] + dz]) {
                        for &i in &self.order[s as usize..e as usize] {
                            f(i as usize);
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_ranges() {
        let g = PlaneGrid::new([0.0, 0.1], [0.0, 0.06], 2e-4).unwrap();
        assert_eq!((g.nx(), g.ny()), (501, 301));
        assert_eq!(g.columns(0.01, 0.00105), (45, 56));
        assert_eq!(g.columns(-5.0, 0.001), (0, 0));
        assert_eq!(g.columns(5.0, 0.001), (501, 501));
        assert!(PlaneGrid::new([0.0, 1.0], [0.0, 1.0], 1e-6).is_err());
        assert!(PlaneGrid::new([0.0, 0.0], [0.0, 1.0], 1e-3).is_err());
        // Too fine along one axis: the key that sets it, the count and the limit (a probe got
        // "x_mm: too many grid points").
        let e = PlaneGrid::new([0.0, 0.1], [0.0, 0.06], 1e-12)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("resolution_mm") && e.contains("along x") && e.contains("limit of"),
            "{e}"
        );
    }

    #[test]
    fn trajectory_checks_name_the_sample() {
        let e = TcpTrajectory::new(vec![0.0, 1.0, 0.5], vec![[0.0; 3]; 3], None).unwrap_err();
        assert!(e.to_string().starts_with("trajectory.t_s[2]"), "{e}");
        let e =
            TcpTrajectory::new(vec![0.0, 1.0], vec![[0.0, Real::NAN, 0.0]; 2], None).unwrap_err();
        assert!(e.to_string().starts_with("trajectory.xyz_mm[1]"), "{e}");
    }

    #[test]
    fn hash_finds_all_neighbours() {
        let pts: Vec<[Real; 3]> = (0..1000)
            .map(|i| {
                let x = i as Real;
                [(x * 0.37).sin(), (x * 0.91).cos(), (x * 0.13).sin() * 0.5]
            })
            .collect();
        let h = SpatialHash::new(&pts, 0.2);
        let c = [0.1, -0.2, 0.05];
        let mut found = vec![];
        h.near(c, |i| found.push(i));
        for (i, p) in pts.iter().enumerate() {
            let d2: Real = (0..3).map(|k| (p[k] - c[k]).powi(2)).sum();
            if d2 <= 0.04 {
                assert!(found.contains(&i));
            }
        }
    }
}
