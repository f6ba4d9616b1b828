//! The composite tool path: passes joined by approach, departure and link moves, one
//! [`crate::path::Path`] for the whole job, and a time law that keeps the feed on the passes.
//!
//! Segments meet at corners (a pass ends, the tool lifts along the normal); the time law
//! [`FeedTiming`] brings the parameter rate and acceleration to zero at every segment end, so joint
//! motion stays smooth through them (`xd = x' sd = 0` there) while each segment is C2 or better inside:
//! a pass is a quintic spline ([`PassCurve`]), a straight move turns the tool by a quintic smoothstep
//! about one fixed axis.

use nalgebra::{Matrix3, UnitQuaternion};

use crate::error::{Error, Result};
use crate::math::{Pose, Real, Spatial, Vec3};
use crate::path::frames::tool_frame;
use crate::path::{Path, PathPoint};
use crate::timing::PathTime;

use super::curve::PassCurve;

/// A spin law about the tool axis along a pass: `psi(s)` with its first two derivatives
/// [rad, rad/m, rad/m²].
pub trait SpinLaw: Send + Sync + std::fmt::Debug {
    /// `(psi, psi', psi'')` at `s` [m].
    fn at(&self, s: Real) -> (Real, Real, Real);
}

/// One pass as a path segment: the curve, the lead-tilt rotation, an optional spin law.
#[derive(Debug)]
pub struct PassSegment {
    /// The smooth TCP curve and normals.
    pub curve: PassCurve,
    /// `Ry(lead) Rx(tilt)`.
    pub angles: Matrix3<Real>,
    /// Spin about the tool axis (none: tool x along the travel).
    pub spin: Option<Box<dyn SpinLaw>>,
}

/// The tool frame on a pass at `s`, in the workpiece frame: orientation, `w_s`, `dw_s/ds`, with the
/// spin `R = F C Rz(psi)`: `w = w_F + psi' a`, `w' = w_F' + psi'' a + psi' (w_F × a)` with `a = F C e_z`
/// the tool axis (a turn about the body z axis adds its rate along the spatial tool axis).
fn pass_point(
    seg: &PassSegment,
    s: Real,
) -> Option<(Vec3, Vec3, Vec3, UnitQuaternion<Real>, Vec3, Vec3)> {
    let jet = seg.curve.jet(s);
    let f = tool_frame(&jet, &seg.angles)?;
    let (mut rot, mut w, mut dw) = (f.rotation, f.w, f.dw);
    if let Some(spin) = &seg.spin {
        let (psi, d1, d2) = spin.at(s);
        let a = rot * Vec3::z();
        rot *= UnitQuaternion::from_axis_angle(&Vec3::z_axis(), psi);
        dw += a * d2 + f.w.cross(&a) * d1;
        w += a * d1;
    }
    Some((jet.p[0], jet.p[1], jet.p[2], rot, w, dw))
}

/// A straight move from `from` to `to` turning the tool from `r0` to `r1` by a quintic smoothstep
/// about the fixed axis of `r0^-1 r1`.
#[derive(Debug, Clone, PartialEq)]
pub struct StraightSegment {
    from: Vec3,
    dir: Vec3,
    length: Real,
    r0: UnitQuaternion<Real>,
    /// The turn `r0^-1 r1` as a rotation vector, in the frame of `r0` [rad].
    turn: Vec3,
}

impl StraightSegment {
    /// The move; `from` and `to` must differ by more than a nanometre.
    pub fn new(
        from: Vec3,
        to: Vec3,
        r0: UnitQuaternion<Real>,
        r1: UnitQuaternion<Real>,
    ) -> Option<StraightSegment> {
        let d = to - from;
        let length = d.norm();
        (length > 1e-9).then(|| StraightSegment {
            from,
            dir: d / length,
            length,
            r0,
            turn: (r0.inverse() * r1).scaled_axis(),
        })
    }

    fn point(&self, s: Real) -> (Vec3, Vec3, Vec3, UnitQuaternion<Real>, Vec3, Vec3) {
        let x = (s / self.length).clamp(0.0, 1.0);
        let x2 = x * x;
        let sigma = x2 * x * (10.0 + x * (-15.0 + 6.0 * x));
        let d1 = x2 * (30.0 + x * (-60.0 + 30.0 * x)) / self.length;
        let d2 = x * (60.0 + x * (-180.0 + 120.0 * x)) / (self.length * self.length);
        let rot = self.r0 * UnitQuaternion::from_scaled_axis(self.turn * sigma);
        // A turn about a fixed body axis: the spatial axis is r0 * turn at every s.
        let axis = self.r0 * self.turn;
        (
            self.from + self.dir * (s.clamp(0.0, self.length)),
            self.dir,
            Vec3::zeros(),
            rot,
            axis * d1,
            axis * d2,
        )
    }
}

/// What a span of the tool path is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase", tag = "kind", content = "pass")]
pub enum SpanKind {
    /// Down along the normal onto pass `i`.
    Approach(usize),
    /// Pass `i` (0-based, in the order travelled).
    Pass(usize),
    /// Up along the normal from pass `i`.
    Departure(usize),
    /// A move at a safe height after pass `i`.
    Link(usize),
}

/// A span of the path parameter.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Span {
    /// What it is.
    pub kind: SpanKind,
    /// First parameter value [m].
    pub start: Real,
    /// Last parameter value [m].
    pub end: Real,
}

#[derive(Debug)]
enum Segment {
    Pass(PassSegment),
    Straight(StraightSegment),
}

impl Segment {
    fn length(&self) -> Real {
        match self {
            Segment::Pass(p) => p.curve.length(),
            Segment::Straight(l) => l.length,
        }
    }
}

/// Passes and their joining moves as one path in the base frame; `s` is the TCP arc length over the
/// whole job (to the accuracy of [`PassCurve::speed_error`] on the passes, exact on straight moves).
#[derive(Debug)]
pub struct ToolPath {
    base_from_workpiece: Pose,
    segments: Vec<Segment>,
    spans: Vec<Span>,
    length: Real,
}

/// How passes are joined.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Joining {
    /// Approach and departure length along the normal [m].
    pub approach: Real,
    /// Height of the link moves along workpiece z [m] (at least the approach points' height).
    pub safe_z: Real,
}

impl ToolPath {
    /// Joins the passes (in the order given) with approach, departure and link moves.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for no pass, or a pass whose tool frame is undefined at an end (travel
    /// along the normal).
    pub fn new(
        base_from_workpiece: Pose,
        passes: Vec<PassSegment>,
        joining: &Joining,
    ) -> Result<ToolPath> {
        if passes.is_empty() {
            return Err(Error::invalid("tool path", "no pass"));
        }
        let mut segments = Vec::new();
        let mut kinds = Vec::new();
        let mut prev_top: Option<(Vec3, UnitQuaternion<Real>)> = None;
        let n = passes.len();
        for (i, pass) in passes.into_iter().enumerate() {
            let ends = [0.0, pass.curve.length()].map(|s| {
                let jet = pass.curve.jet(s);
                pass_point(&pass, s).map(|p| (p.0, jet.n[0].normalize(), p.3))
            });
            let [Some((p0, n0, r0)), Some((p1, n1, r1))] = ends else {
                return Err(Error::invalid(
                    format!("pass {i}"),
                    "the tool frame is undefined at an end (travel along the normal)",
                ));
            };
            let top0 = p0 + n0 * joining.approach;
            if let Some((top, rot)) = prev_top {
                // Link: up to the safe height, across, down to the next approach point.
                let up = Vec3::new(top.x, top.y, joining.safe_z.max(top.z));
                let down = Vec3::new(top0.x, top0.y, joining.safe_z.max(top0.z));
                for (a, b, ra, rb) in [
                    (top, up, rot, rot),
                    (up, down, rot, r0),
                    (down, top0, r0, r0),
                ] {
                    if let Some(l) = StraightSegment::new(a, b, ra, rb) {
                        segments.push(Segment::Straight(l));
                        kinds.push(SpanKind::Link(i - 1));
                    }
                }
            }
            if let Some(l) = StraightSegment::new(top0, p0, r0, r0) {
                segments.push(Segment::Straight(l));
                kinds.push(SpanKind::Approach(i));
            }
            segments.push(Segment::Pass(pass));
            kinds.push(SpanKind::Pass(i));
            let top1 = p1 + n1 * joining.approach;
            if let Some(l) = StraightSegment::new(p1, top1, r1, r1) {
                segments.push(Segment::Straight(l));
                kinds.push(SpanKind::Departure(i));
            }
            prev_top = Some((top1, r1));
            let _ = n;
        }
        let mut spans = Vec::with_capacity(segments.len());
        let mut acc = 0.0;
        for (seg, kind) in segments.iter().zip(kinds) {
            let l = seg.length();
            spans.push(Span {
                kind,
                start: acc,
                end: acc + l,
            });
            acc += l;
        }
        Ok(ToolPath {
            base_from_workpiece,
            segments,
            spans,
            length: acc,
        })
    }

    /// The spans in order of travel.
    pub fn spans(&self) -> &[Span] {
        &self.spans
    }

    /// The span index at `s` (the later span at a shared end).
    pub fn span_at(&self, s: Real) -> usize {
        self.spans
            .partition_point(|sp| sp.end <= s)
            .min(self.spans.len() - 1)
    }

    /// The workpiece frame in the base frame.
    pub fn base_from_workpiece(&self) -> &Pose {
        &self.base_from_workpiece
    }

    /// The pass segments, in order (for measurements).
    pub fn passes(&self) -> impl Iterator<Item = &PassSegment> {
        self.segments.iter().filter_map(|s| match s {
            Segment::Pass(p) => Some(p),
            Segment::Straight(_) => None,
        })
    }
}

impl Path for ToolPath {
    fn length(&self) -> Real {
        self.length
    }

    fn sample(&self, s: Real) -> PathPoint {
        let s = s.clamp(0.0, self.length);
        let k = self.span_at(s);
        let local = s - self.spans[k].start;
        let (p, d1, d2, rot, w, dw) = match &self.segments[k] {
            Segment::Pass(pass) => match pass_point(pass, local) {
                Some(x) => x,
                // Checked at the ends when built; inside a pass the travel never runs along the
                // normal for a curve fitted to surface points, but keep the last frame if it does.
                None => {
                    let j = pass.curve.jet(local);
                    (
                        j.p[0],
                        j.p[1],
                        j.p[2],
                        UnitQuaternion::identity(),
                        Vec3::zeros(),
                        Vec3::zeros(),
                    )
                }
            },
            Segment::Straight(l) => l.point(local),
        };
        let r = &self.base_from_workpiece.rotation;
        let pos = self.base_from_workpiece * nalgebra::Point3::from(p);
        let (d1, d2, w, dw) = (r * d1, r * d2, r * w, r * dw);
        PathPoint {
            pose: Pose::from_parts(pos.coords.into(), r * rot),
            d1: Spatial::new(d1.x, d1.y, d1.z, w.x, w.y, w.z),
            d2: Spatial::new(d2.x, d2.y, d2.z, dw.x, dw.y, dw.z),
        }
    }

    /// Every span end inside the path: the segments meet at corners (see the module docs).
    fn corners(&self) -> Vec<Real> {
        let n = self.spans.len();
        self.spans
            .iter()
            .take(n.saturating_sub(1))
            .map(|sp| sp.end)
            .filter(|&e| e > 0.0 && e < self.length)
            .collect()
    }

    fn describe(&self) -> String {
        let passes = self
            .spans
            .iter()
            .filter(|s| matches!(s.kind, SpanKind::Pass(_)))
            .count();
        format!(
            "mesh tool path: {passes} pass(es), {:.1} mm in all",
            self.length * 1e3
        )
    }
}

/// Smoothstep `S(x) = 10x³ - 15x⁴ + 6x⁵`, its integral `I(x) = 2.5x⁴ - 3x⁵ + x⁶` and derivative.
#[inline]
fn ramp(x: Real) -> (Real, Real, Real) {
    let (i, s, ds, _) = ramp3(x);
    (i, s, ds)
}

/// [`ramp`] and the second derivative `S''(x) = 60x - 180x² + 120x³`.
#[inline]
fn ramp3(x: Real) -> (Real, Real, Real, Real) {
    let x2 = x * x;
    (
        x2 * x2 * (2.5 + x * (-3.0 + x)),
        x2 * x * (10.0 + x * (-15.0 + 6.0 * x)),
        x2 * (30.0 + x * (-60.0 + 30.0 * x)),
        x * (60.0 + x * (-180.0 + 120.0 * x)),
    )
}

/// One segment's motion: rest to cruise in `blend`, cruise, cruise to rest.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Move {
    start_s: Real,
    length: Real,
    start_t: Real,
    speed: Real,
    blend: Real,
    duration: Real,
}

/// The time law of a [`ToolPath`]: the feed on passes and the link speed elsewhere, with smoothstep
/// blends from and to rest at each segment end (`sd`, `sdd` zero there; `s(t)` is C3).
#[derive(Debug, Clone, PartialEq)]
pub struct FeedTiming {
    moves: Vec<Move>,
    duration: Real,
}

impl FeedTiming {
    /// The law for `path`: `feed` [m/s] on passes, `link` [m/s] elsewhere, blends of `blend` [s] (a
    /// move too short to reach its speed in two blends runs at `length / blend`).
    ///
    /// # Errors
    /// [`Error::Config`] for a non-positive speed or blend.
    pub fn new(path: &ToolPath, feed: Real, link: Real, blend: Real) -> Result<FeedTiming> {
        super::params::positive("speed_mm_s", feed)?;
        super::params::positive("link_speed_mm_s", link)?;
        super::params::positive("blend_time_s", blend)?;
        let mut moves = Vec::with_capacity(path.spans.len());
        let mut t = 0.0;
        for sp in &path.spans {
            let length = sp.end - sp.start;
            let v = match sp.kind {
                SpanKind::Pass(_) => feed,
                _ => link,
            };
            let speed = v.min(length / blend);
            let duration = if speed > 0.0 {
                blend + length / speed
            } else {
                0.0
            };
            moves.push(Move {
                start_s: sp.start,
                length,
                start_t: t,
                speed,
                blend,
                duration,
            });
            t += duration;
        }
        if moves.is_empty() || !(t > 0.0) {
            return Err(crate::Error::invalid(
                "tool path",
                "has no motion to time (no spans of positive length)",
            ));
        }
        Ok(FeedTiming { moves, duration: t })
    }

    /// Total duration [s].
    pub fn duration(&self) -> Real {
        self.duration
    }

    /// `s`, `sd`, `sdd` at `t` [s] (clamped).
    pub fn at(&self, t: Real) -> PathTime {
        let t = t.clamp(0.0, self.duration);
        let k = self
            .moves
            .partition_point(|m| m.start_t + m.duration <= t)
            .min(self.moves.len() - 1);
        let m = &self.moves[k];
        let local = t - m.start_t;
        let (v, b) = (m.speed, m.blend);
        if !(m.duration > 0.0) {
            return PathTime {
                s: m.start_s,
                ..PathTime::default()
            };
        }
        let (s, sd, sdd, sddd) = if local < b {
            let (i, r, dr, ddr) = ramp3(local / b);
            (v * b * i, v * r, v * dr / b, v * ddr / (b * b))
        } else if local > m.duration - b {
            let (i, r, dr, ddr) = ramp3((m.duration - local) / b);
            (m.length - v * b * i, v * r, -v * dr / b, v * ddr / (b * b))
        } else {
            (0.5 * v * b + v * (local - b), v, 0.0, 0.0)
        };
        PathTime {
            s: m.start_s + s.clamp(0.0, m.length),
            sd,
            sdd,
            sddd,
        }
    }

    /// The parameter at the end [m].
    pub fn length(&self) -> Real {
        self.moves.last().map_or(0.0, |m| m.start_s + m.length)
    }

    /// The time [s] at which the parameter reaches `s` [m].
    pub fn time_at(&self, s: Real) -> Real {
        let k = self
            .moves
            .partition_point(|m| m.start_s + m.length <= s)
            .min(self.moves.len() - 1);
        let m = &self.moves[k];
        let local = (s - m.start_s).clamp(0.0, m.length);
        if !(m.duration > 0.0) {
            return m.start_t;
        }
        let (v, b) = (m.speed, m.blend);
        let ramp_len = 0.5 * v * b;
        // Inverse of the blend: I(x) = target by bisection (I is increasing on [0, 1]).
        let invert = |target: Real| {
            let (mut lo, mut hi) = (0.0, 1.0);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if ramp(mid).0 < target {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            0.5 * (lo + hi)
        };
        let local_t = if local < ramp_len {
            b * invert(local / (v * b))
        } else if local > m.length - ramp_len {
            m.duration - b * invert((m.length - local) / (v * b))
        } else {
            b + (local - ramp_len) / v
        };
        m.start_t + local_t
    }
}

impl crate::timing::TimeScaling for FeedTiming {
    fn length(&self) -> Real {
        FeedTiming::length(self)
    }
    fn duration(&self) -> Real {
        FeedTiming::duration(self)
    }
    fn at(&self, t: Real) -> PathTime {
        FeedTiming::at(self, t)
    }
    fn time_at(&self, s: Real) -> Real {
        FeedTiming::time_at(self, s)
    }
}
