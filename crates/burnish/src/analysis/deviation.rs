//! How far the TCP strays from the ideal path (the paper's Fig. 9, measured).

use crate::math::{Real, Vec3};
use crate::path::Path;
use crate::robot::Robot;
use crate::timing::Timing;
use crate::trajectory::Samples;

/// Newton iterations for the nearest path point; the start (the synchronous point) is already close.
const NEAREST_ITERATIONS: usize = 8;

/// TCP deviation statistics of a sampled joint trajectory from its ideal path.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Deviation {
    /// Largest distance to the path point of the same time [m].
    pub sync_max_m: Real,
    /// RMS of that distance over the samples [m].
    pub sync_rms_m: Real,
    /// Largest distance to the nearest point of the path [m].
    pub geometric_max_m: Real,
    /// RMS of that distance [m].
    pub geometric_rms_m: Real,
    /// Largest orientation error against the ideal tool orientation [rad].
    pub orientation_max_rad: Real,
    /// RMS orientation error [rad].
    pub orientation_rms_rad: Real,
}

/// Per-sample deviation: time-synchronous distance [m], geometric distance [m], orientation error [rad].
pub fn deviation_at(
    robot: &Robot,
    path: &dyn Path,
    timing: &Timing,
    t: Real,
    q: &crate::math::Joints,
) -> (Real, Real, Real) {
    let pose = robot.forward(q);
    let x: Vec3 = pose.translation.vector;
    let s0 = timing.at(t).s;
    let ideal = path.sample(s0);
    let sync = (x - ideal.pose.translation.vector).norm();
    // Nearest point: minimise |p(s) - x|^2 by Newton from the synchronous parameter.
    let mut s = s0;
    let length = path.length();
    for _ in 0..NEAREST_ITERATIONS {
        let p = path.sample(s);
        let r = p.pose.translation.vector - x;
        let d1 = Vec3::new(p.d1[0], p.d1[1], p.d1[2]);
        let d2 = Vec3::new(p.d2[0], p.d2[1], p.d2[2]);
        let g = r.dot(&d1);
        let h = d1.norm_squared() + r.dot(&d2);
        if !(h > 0.0) {
            break;
        }
        let next = (s - g / h).clamp(0.0, length);
        // 1e-13 m of path parameter is far below any deviation worth reporting.
        if (next - s).abs() < 1e-13 {
            s = next;
            break;
        }
        s = next;
    }
    let geometric = (path.sample(s).pose.translation.vector - x)
        .norm()
        .min(sync);
    let d = ideal.pose.rotation.inverse() * pose.rotation;
    let qd = d.quaternion();
    let angle = 2.0 * crate::math::atan2(qd.imag().norm(), qd.w.abs());
    (sync, geometric, angle)
}

/// Deviation statistics over every sample of `samples`.
pub fn tcp_deviation(
    robot: &Robot,
    path: &dyn Path,
    timing: &Timing,
    samples: &Samples,
) -> Deviation {
    let mut d = Deviation::default();
    let n = samples.len();
    if n == 0 {
        return d;
    }
    let (mut s2, mut g2, mut o2) = (0.0, 0.0, 0.0);
    for i in 0..n {
        let (sync, geo, ori) = deviation_at(robot, path, timing, samples.t[i], &samples.q[i]);
        d.sync_max_m = d.sync_max_m.max(sync);
        d.geometric_max_m = d.geometric_max_m.max(geo);
        d.orientation_max_rad = d.orientation_max_rad.max(ori);
        s2 += sync * sync;
        g2 += geo * geo;
        o2 += ori * ori;
    }
    let nf = n as Real;
    d.sync_rms_m = (s2 / nf).sqrt();
    d.geometric_rms_m = (g2 / nf).sqrt();
    d.orientation_rms_rad = (o2 / nf).sqrt();
    d
}
