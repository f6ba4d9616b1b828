//! The planners: raster, cross-hatch, boundary, spiral (issue 11, item 3). Each turns a mesh and its
//! parameters into passes of contact points that lie on triangles, with normals interpolated from the
//! vertex normals.

use crate::error::{Error, Result};
use crate::math::{Real, Vec3};
use crate::mesh::Mesh;
use crate::mesh::slice::{Polyline, SliceWorkspace, slice};

use super::params::{MAX_POINTS, PlannerKind, PlannerParams, Spacing};

/// Marks a contact point that bridges a hole (`min_hole_mm`): it lies on no triangle.
pub const NO_TRIANGLE: u32 = u32::MAX;

/// A point where the tool touches the part.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactPoint {
    /// Position in the workpiece frame [m].
    pub p: Vec3,
    /// Unit outward normal, interpolated from the vertex normals.
    pub n: Vec3,
    /// The triangle the point lies on ([`NO_TRIANGLE`] across a bridged hole).
    pub triangle: u32,
}

/// One pass: contact points in the order of travel.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Pass {
    /// The points, `point_spacing_mm` apart along the pass (the last step shorter).
    pub points: Vec<ContactPoint>,
    /// The pass closes on itself (boundary loops).
    pub closed: bool,
    /// Which raster of a cross-hatch (0 or 1), or which ring of a boundary (0-based).
    pub family: usize,
    /// The polyline the points were spaced along, kept so that a reversed pass is spaced again from
    /// its new start.
    outline: Outline,
}

/// The polyline of a pass and how its points are made from it.
#[derive(Debug, Clone, PartialEq, Default)]
struct Outline {
    knots: Vec<Knot>,
    spacing: Real,
    /// The knots are near the mesh, not on it: project the spaced points (boundary, spiral).
    project: bool,
}

impl Pass {
    fn new(
        mesh: &Mesh,
        knots: Vec<Knot>,
        spacing: Real,
        project: bool,
        closed: bool,
        family: usize,
    ) -> Result<Pass> {
        let mut pass = Pass {
            points: Vec::new(),
            closed,
            family,
            outline: Outline {
                knots,
                spacing,
                project,
            },
        };
        pass.respace(mesh)?;
        Ok(pass)
    }

    fn respace(&mut self, mesh: &Mesh) -> Result<()> {
        let mut pts = Vec::new();
        resample(&self.outline.knots, self.outline.spacing, &mut pts)?;
        self.points = if self.outline.project {
            project(mesh, &pts)
        } else {
            pts
        };
        Ok(())
    }

    /// Reverses the direction of travel; the points are spaced again from the new start.
    ///
    /// # Errors
    /// As the planners (a point count beyond [`MAX_POINTS`]).
    pub fn reverse(&mut self, mesh: &Mesh) -> Result<()> {
        reverse_knots(&mut self.outline.knots);
        self.respace(mesh)
    }
}

/// Reverses a polyline: segment `i` then runs from knot `i` to `i + 1` in the triangle that was
/// stored one knot later.
fn reverse_knots(k: &mut [Knot]) {
    k.reverse();
    for i in 0..k.len().saturating_sub(1) {
        k[i].triangle = k[i + 1].triangle;
    }
}

/// A polyline vertex for resampling: position, un-normalised normal, and the triangle of the segment
/// that leaves it.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Knot {
    p: Vec3,
    n: Vec3,
    triangle: u32,
}

/// Points every `spacing` [m] along the polyline from its start, and its end (the last step shorter).
/// Positions and normals are linear along each segment, so the points lie on the segments'
/// triangles and the normals are the barycentric interpolation of the vertex normals there.
fn resample(knots: &[Knot], spacing: Real, out: &mut Vec<ContactPoint>) -> Result<()> {
    let length: Real = knots.windows(2).map(|w| (w[1].p - w[0].p).norm()).sum();
    let expected = (length / spacing).ceil() + 1.0;
    if !(expected < MAX_POINTS as Real) || out.len() + expected as usize > MAX_POINTS {
        return Err(Error::config(
            "point_spacing_mm",
            format!(
                "{} mm gives more than {MAX_POINTS} points",
                crate::error::approx(spacing * 1e3)
            ),
        ));
    }
    let point = |k: &Knot, k2: &Knot, lam: Real| {
        let n = k.n * (1.0 - lam) + k2.n * lam;
        ContactPoint {
            p: k.p + (k2.p - k.p) * lam,
            n: n.normalize(),
            triangle: k.triangle,
        }
    };
    let mut next = 0.0;
    let mut walked = 0.0;
    for w in knots.windows(2) {
        let len = (w[1].p - w[0].p).norm();
        while next <= walked + len && len > 0.0 {
            out.push(point(&w[0], &w[1], ((next - walked) / len).clamp(0.0, 1.0)));
            next += spacing;
        }
        walked += len;
    }
    // The end point, unless the last regular step landed on it.
    if let Some(last) = knots.last() {
        let end_gap = out.last().map_or(Real::INFINITY, |c| (c.p - last.p).norm());
        if end_gap > 1e-9 * spacing.max(1e-3) {
            let k = &knots[knots.len() - 1];
            let prev = knots
                .get(knots.len().wrapping_sub(2))
                .map_or(k.triangle, |p| p.triangle);
            out.push(ContactPoint {
                p: k.p,
                n: k.n.normalize(),
                triangle: prev,
            });
        }
    }
    Ok(())
}

fn knots_of(mesh: &Mesh, line: &Polyline) -> Vec<Knot> {
    line.points
        .iter()
        .enumerate()
        .map(|(i, e)| Knot {
            p: e.p,
            n: e.normal_sum(mesh),
            triangle: line
                .triangles
                .get(i)
                .or(line.triangles.last())
                .copied()
                .unwrap_or(NO_TRIANGLE),
        })
        .collect()
}

/// Plans the passes of `params.planner` on `mesh`.
///
/// # Errors
/// [`Error::Config`] for bad parameters; [`Error::Mesh`] when the planner finds no pass on the mesh
/// (for example a spiral axis that misses the part).
pub fn plan_passes(mesh: &Mesh, params: &PlannerParams) -> Result<Vec<Pass>> {
    params.check()?;
    check_work(mesh, params)?;
    let passes = match params.planner {
        PlannerKind::Raster => raster(mesh, params, params.direction_deg.to_radians(), 0)?,
        PlannerKind::CrossHatch => {
            let mut a = raster(mesh, params, params.direction_deg.to_radians(), 0)?;
            let b = raster(
                mesh,
                params,
                (params.direction_deg + params.cross_angle_deg).to_radians(),
                1,
            )?;
            a.extend(b);
            a
        }
        PlannerKind::Boundary => boundary(mesh, params)?,
        PlannerKind::Spiral => spiral(mesh, params)?,
    };
    if passes.iter().all(|p| p.points.len() < 2) {
        return Err(Error::mesh(
            mesh.name(),
            params.planner.name(),
            "the planner finds no pass on the mesh",
        ));
    }
    Ok(passes.into_iter().filter(|p| p.points.len() >= 2).collect())
}

/// Most slicing planes a raster may use (a pass every 5 um across a 1 m part).
pub const MAX_PASSES: usize = 200_000;

/// The work a planner's spacings imply on this mesh, estimated from its bounding box and area and
/// refused before anything is sliced or allocated, naming the key that sets it
/// (robustness: a spacing typed in the wrong unit must not turn into an allocation of gigabytes).
fn check_work(mesh: &Mesh, params: &PlannerParams) -> Result<()> {
    let (lo, hi) = mesh.bounds();
    let diagonal = (hi - lo).norm();
    let area: Real = mesh
        .triangles()
        .iter()
        .map(|t| {
            let v = mesh.vertices();
            let (a, b, c) = (v[t[0] as usize], v[t[1] as usize], v[t[2] as usize]);
            0.5 * (b - a).cross(&(c - a)).norm()
        })
        .sum();
    let point = params.point_spacing_mm * 1e-3;
    match params.planner {
        PlannerKind::Raster | PlannerKind::CrossHatch => {
            let line = params.line_spacing_mm * 1e-3;
            let planes = diagonal / line;
            if !(planes <= MAX_PASSES as Real) {
                return Err(Error::config(
                    "line_spacing_mm",
                    format!(
                        "{} mm gives about {planes:.3e} slicing planes across the part ({:.1} mm), more than {MAX_PASSES}",
                        params.line_spacing_mm,
                        diagonal * 1e3
                    ),
                ));
            }
            let points = area / (line * point);
            if !(points <= MAX_POINTS as Real) {
                return Err(Error::config(
                    "point_spacing_mm",
                    format!(
                        "{} mm with line_spacing_mm = {} mm gives about {points:.3e} points on the part's {:.0} mm², more than {MAX_POINTS}",
                        params.point_spacing_mm,
                        params.line_spacing_mm,
                        area * 1e6
                    ),
                ));
            }
        }
        PlannerKind::Boundary => {
            let widest = params.offset_mm * 1e-3 * params.count as Real;
            if !(widest <= diagonal) {
                return Err(Error::config(
                    "offset_mm",
                    format!(
                        "{} mm x count {} reaches farther in than the part is wide ({:.1} mm across)",
                        params.offset_mm,
                        params.count,
                        diagonal * 1e3
                    ),
                ));
            }
        }
        PlannerKind::Spiral => {}
    }
    Ok(())
}

/// The slicing heights: `count = ceil(span / spacing)` planes centred on the range, so the outer
/// planes are at most half a spacing inside it (never on the rim, where a plane would graze).
fn centred(lo: Real, span: Real, spacing: Real) -> Result<Vec<Real>> {
    // A span that is a whole number of spacings must not gain a plane on the rim from rounding.
    let count = (span / spacing * (1.0 - 1e-12)).ceil().max(1.0);
    if !(count < MAX_POINTS as Real) {
        return Err(Error::config(
            "line_spacing_mm",
            format!(
                "{} mm gives more than {MAX_POINTS} passes",
                crate::error::approx(spacing * 1e3)
            ),
        ));
    }
    let count = count as usize;
    let margin = 0.5 * (span - (count - 1) as Real * spacing);
    Ok((0..count)
        .map(|k| lo + margin + k as Real * spacing)
        .collect())
}

/// The heights `m · x` of the planes whose passes lie `spacing` apart along the surface: measured on
/// the section through the middle of the part across the passes (the spine).
fn surface_heights(
    mesh: &Mesh,
    d: &Vec3,
    m: &Vec3,
    spacing: Real,
    ws: &mut SliceWorkspace,
) -> Result<Vec<Real>> {
    let (lo, hi) = mesh.bounds();
    let centre = 0.5 * (lo + hi);
    let sections = slice(mesh, d, &[centre.dot(d)], ws);
    let spine = sections
        .into_iter()
        .flatten()
        .max_by(|a, b| a.length().total_cmp(&b.length()))
        .ok_or_else(|| {
            Error::mesh(
                mesh.name(),
                "spacing",
                "no section across the passes through the middle of the part",
            )
        })?;
    let mut u: Vec<Real> = spine.points.iter().map(|e| e.p.dot(m)).collect();
    let mut pts: Vec<Vec3> = spine.points.iter().map(|e| e.p).collect();
    if u.first() > u.last() {
        u.reverse();
        pts.reverse();
    }
    if u.windows(2).any(|w| w[1] < w[0]) {
        return Err(Error::mesh(
            mesh.name(),
            "spacing",
            "\"surface\" spacing needs a part whose middle section advances across the passes without folding back",
        ));
    }
    let mut sigma = vec![0.0];
    for w in pts.windows(2) {
        sigma.push(sigma[sigma.len() - 1] + (w[1] - w[0]).norm());
    }
    let total = sigma[sigma.len() - 1];
    let targets = centred(0.0, total, spacing)?;
    Ok(targets
        .iter()
        .map(|&s| {
            let k = sigma.partition_point(|&x| x < s).clamp(1, sigma.len() - 1);
            let f = ((s - sigma[k - 1]) / (sigma[k] - sigma[k - 1]).max(Real::MIN_POSITIVE))
                .clamp(0.0, 1.0);
            u[k - 1] + (u[k] - u[k - 1]) * f
        })
        .collect())
}

fn raster(mesh: &Mesh, params: &PlannerParams, angle: Real, family: usize) -> Result<Vec<Pass>> {
    let d = Vec3::new(angle.cos(), angle.sin(), 0.0);
    let m = Vec3::z().cross(&d);
    let spacing = params.line_spacing_mm * 1e-3;
    let mut ws = SliceWorkspace::default();
    let heights = match params.spacing {
        Spacing::Planar => {
            let (lo, hi) = mesh
                .vertices()
                .iter()
                .fold((Real::INFINITY, Real::NEG_INFINITY), |(a, b), v| {
                    (a.min(v.dot(&m)), b.max(v.dot(&m)))
                });
            centred(lo, hi - lo, spacing)?
        }
        Spacing::Surface => surface_heights(mesh, &d, &m, spacing, &mut ws)?,
    };
    let sections = slice(mesh, &m, &heights, &mut ws);
    let (min_segment, min_hole) = (params.min_segment_mm * 1e-3, params.min_hole_mm * 1e-3);
    let point_spacing = params.point_spacing_mm * 1e-3;
    let mut passes = Vec::new();
    let mut line_index = 0;
    let mut total = 0;
    for lines in sections {
        // Pieces along the travel direction: oriented along +d, ordered by where they start.
        let mut pieces: Vec<Vec<Knot>> = lines
            .iter()
            .filter(|l| l.points.len() >= 2)
            .map(|l| {
                let mut k = knots_of(mesh, l);
                if (k[k.len() - 1].p - k[0].p).dot(&d) < 0.0 {
                    reverse_knots(&mut k);
                }
                k
            })
            .collect();
        pieces.sort_by(|a, b| a[0].p.dot(&d).total_cmp(&b[0].p.dot(&d)));
        // Bridge holes shorter than min_hole (the bridge's points lie on no triangle).
        let mut joined: Vec<Vec<Knot>> = Vec::new();
        for piece in pieces {
            match joined.last_mut() {
                Some(prev)
                    if min_hole > 0.0
                        && (piece[0].p - prev[prev.len() - 1].p).norm() < min_hole =>
                {
                    let last = prev.len() - 1;
                    prev[last].triangle = NO_TRIANGLE;
                    prev.extend(piece);
                }
                _ => joined.push(piece),
            }
        }
        let mut any = false;
        let mut line_passes = Vec::new();
        let reversed = params.snake && line_index % 2 == 1;
        if reversed {
            joined.reverse();
        }
        for mut knots in joined {
            let len: Real = knots.windows(2).map(|w| (w[1].p - w[0].p).norm()).sum();
            if len < min_segment || len <= 0.0 {
                continue;
            }
            if reversed {
                reverse_knots(&mut knots);
            }
            let pass = Pass::new(mesh, knots, point_spacing, false, false, family)?;
            total += pass.points.len();
            if total > MAX_POINTS {
                return Err(Error::config(
                    "point_spacing_mm",
                    format!("more than {MAX_POINTS} points"),
                ));
            }
            line_passes.push(pass);
            any = true;
        }
        if any {
            line_index += 1;
        }
        passes.extend(line_passes);
    }
    Ok(passes)
}

/// Moves a polyline's resampled points onto the mesh (closest point), so each lies on a triangle.
fn project(mesh: &Mesh, pts: &[ContactPoint]) -> Vec<ContactPoint> {
    pts.iter()
        .filter_map(|c| {
            mesh.closest_point(&c.p).map(|q| ContactPoint {
                p: q.point,
                n: q.normal,
                triangle: q.triangle,
            })
        })
        .collect()
}

fn boundary(mesh: &Mesh, params: &PlannerParams) -> Result<Vec<Pass>> {
    let spacing = params.point_spacing_mm * 1e-3;
    let offset = params.offset_mm * 1e-3;
    let v = mesh.vertices();
    let n = mesh.vertex_normals();
    let mut passes = Vec::new();
    for lp in mesh.boundary_loops() {
        if lp.len() < 3 {
            continue;
        }
        for ring in 0..params.count {
            let o = offset * (ring + 1) as Real;
            let len = lp.len();
            let mut knots: Vec<Knot> = (0..=len)
                .map(|i| {
                    let (a, b, c) = (lp[(i + len - 1) % len], lp[i % len], lp[(i + 1) % len]);
                    let t = (v[c as usize] - v[a as usize]).normalize();
                    // The surface lies to the left of the loop seen from the normal: n x t.
                    let inward = n[b as usize].cross(&t).normalize();
                    Knot {
                        p: v[b as usize] + inward * o,
                        n: n[b as usize],
                        triangle: NO_TRIANGLE,
                    }
                })
                .collect();
            // Where the offsets of neighbouring rim vertices cross (corners, rim vertices closer
            // together than the offset), an offset point lands nearer the rim than the offset:
            // drop it, so the pass cuts the corner instead of looping back.
            let rim: Vec<Vec3> = lp.iter().map(|&k| v[k as usize]).collect();
            let keep = |p: &Vec3| polyline_distance(&rim, p) >= o * (1.0 - 1e-6);
            knots.retain(|k| keep(&k.p));
            knots.dedup_by(|a, b| (a.p - b.p).norm() < 1e-12);
            if knots.len() >= 2 {
                if knots[0].p != knots[knots.len() - 1].p {
                    knots.push(knots[0]);
                }
                let knots = round_corners(&knots, spacing, o)?;
                passes.push(Pass::new(mesh, knots, spacing, true, true, ring)?);
            }
        }
    }
    Ok(passes)
}

/// Rounds the corners of a closed offset loop: a smooth pass cannot turn on the spot, and a spline
/// through a sharp corner overshoots and loses its arc-length parameter. The loop is spaced evenly at
/// a quarter of the point spacing, then averaged over a window of the offset on each side
/// (a corner becomes a curve of radius comparable to the offset; straight stretches stay where they
/// are); the caller projects the result back onto the mesh.
fn round_corners(knots: &[Knot], spacing: Real, offset: Real) -> Result<Vec<Knot>> {
    let h = 0.25 * spacing;
    let mut even = Vec::new();
    resample(knots, h, &mut even)?;
    // The loop without its repeated end point.
    if even.len() > 2 && (even[0].p - even[even.len() - 1].p).norm() < 1e-9 {
        even.pop();
    }
    let n = even.len();
    let k = ((offset / h).ceil() as usize).clamp(1, n.saturating_sub(1) / 2);
    if n < 4 {
        return Ok(knots.to_vec());
    }
    let mut out: Vec<Knot> = (0..n)
        .map(|i| {
            let mut p = Vec3::zeros();
            let mut nn = Vec3::zeros();
            for d in 0..=2 * k {
                let c = &even[(i + n + d - k) % n];
                p += c.p;
                nn += c.n;
            }
            Knot {
                p: p / (2 * k + 1) as Real,
                n: nn,
                triangle: NO_TRIANGLE,
            }
        })
        .collect();
    // Start the loop where it is straightest (the smallest turn over the window), so that the
    // pass's ends, where the spline's end derivatives are estimated, lie on a straight stretch.
    let turn = |i: usize| {
        let (a, b, c) = (out[(i + n - 1) % n].p, out[i].p, out[(i + 1) % n].p);
        let (u, v) = (b - a, c - b);
        u.cross(&v).norm().atan2(u.dot(&v)).abs()
    };
    let turns: Vec<Real> = (0..n).map(turn).collect();
    let start = (0..n)
        .min_by(|&a, &b| {
            let w = |i: usize| {
                (0..=2 * k)
                    .map(|d| turns[(i + n + d - k) % n])
                    .sum::<Real>()
            };
            w(a).total_cmp(&w(b))
        })
        .unwrap_or(0);
    out.rotate_left(start);
    out.push(out[0]);
    Ok(out)
}

/// Distance from `p` to a closed polyline [m].
fn polyline_distance(pts: &[Vec3], p: &Vec3) -> Real {
    let n = pts.len();
    (0..n)
        .map(|i| {
            let (a, b) = (pts[i], pts[(i + 1) % n]);
            let ab = b - a;
            let t = ((p - a).dot(&ab) / ab.norm_squared().max(Real::MIN_POSITIVE)).clamp(0.0, 1.0);
            (a + ab * t - p).norm()
        })
        .fold(Real::INFINITY, Real::min)
}

fn spiral(mesh: &Mesh, params: &PlannerParams) -> Result<Vec<Pass>> {
    let axis = Vec3::from(params.axis).normalize();
    let origin = Vec3::from(params.axis_point_mm) * 1e-3;
    let pitch = params.pitch_mm * 1e-3;
    let spacing = params.point_spacing_mm * 1e-3;
    let e1 = if axis.x.abs() < 0.9 {
        Vec3::x()
    } else {
        Vec3::y()
    };
    let e1 = (e1 - axis * e1.dot(&axis)).normalize();
    let e2 = axis.cross(&e1);
    let (mut lo, mut hi, mut rmax) = (Real::INFINITY, Real::NEG_INFINITY, 0.0 as Real);
    for p in mesh.vertices() {
        let r = p - origin;
        let h = r.dot(&axis);
        lo = lo.min(h);
        hi = hi.max(h);
        rmax = rmax.max((r - axis * h).norm());
    }
    let start = lo + 0.5 * pitch;
    let turns = (hi - lo - pitch) / pitch;
    if !(turns > 0.0) {
        return Err(Error::mesh(
            mesh.name(),
            "spiral",
            format!(
                "the part is shorter along the axis than one pitch ({} mm)",
                crate::error::num(params.pitch_mm)
            ),
        ));
    }
    let theta_end = turns * std::f64::consts::TAU;
    // The ray casts the loop below makes: steps of a quarter point spacing at the outer radius, or
    // 0.05 rad where that is finer; refused before the first cast.
    let per_turn = (std::f64::consts::TAU * rmax.max(1e-3) / (0.25 * spacing))
        .max(std::f64::consts::TAU / 0.05);
    let casts = turns * per_turn;
    if !(casts <= MAX_POINTS as Real) {
        return Err(Error::config(
            "pitch_mm",
            format!(
                "{} mm with point_spacing_mm = {} mm needs about {casts:.3e} ray casts ({turns:.0} turns), more than {MAX_POINTS}",
                crate::error::num(params.pitch_mm),
                crate::error::num(params.point_spacing_mm)
            ),
        ));
    }
    let reach = 2.0 * rmax + 1e-3;
    // Rays from outside the part towards the axis: the first hit is the outer surface.
    let mut passes = Vec::new();
    let mut current: Vec<Knot> = Vec::new();
    let mut theta = 0.0;
    let mut r_last = rmax.max(1e-3);
    let mut steps = 0usize;
    let flush = |current: &mut Vec<Knot>, passes: &mut Vec<Pass>| -> Result<()> {
        if current.len() >= 2 {
            passes.push(Pass::new(
                mesh,
                std::mem::take(current),
                spacing,
                true,
                false,
                0,
            )?);
        }
        current.clear();
        Ok(())
    };
    while theta <= theta_end {
        steps += 1;
        if steps > MAX_POINTS {
            return Err(Error::config(
                "pitch_mm",
                "the spiral needs too many points",
            ));
        }
        let (s, c) = theta.sin_cos();
        let radial = e1 * c + e2 * s;
        let h = start + pitch * theta / std::f64::consts::TAU;
        let from = origin + axis * h + radial * reach;
        match mesh.cast_ray(&from, &(-radial), reach) {
            Some(hit) => {
                r_last = (reach - hit.distance).max(1e-4);
                current.push(Knot {
                    p: hit.point,
                    n: hit.normal,
                    triangle: hit.triangle,
                });
            }
            None => flush(&mut current, &mut passes)?,
        }
        // Steps of a quarter of the point spacing along the turn; resampling sets the spacing.
        theta += (0.25 * spacing / r_last).min(0.05);
    }
    flush(&mut current, &mut passes)?;
    Ok(passes)
}
