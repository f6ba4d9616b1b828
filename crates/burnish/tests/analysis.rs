//! The Cartesian reference, TCP deviation and limit checks.

use burnish::analysis::{LimitKind, check_limits, tcp_deviation};
use burnish::nodes::NodeOptions;
use burnish::path::Helix;
use burnish::reference::CartesianReference;
use burnish::timing::Timing;
use burnish::trajectory::{State, Trajectory, sample};
use burnish::{Joints, Robot};

fn paper(robot: &Robot) -> (Helix, Timing) {
    let (helix, timing) = burnish::paper::default_helix(robot).unwrap();
    (helix, timing)
}

#[test]
fn reference_is_exact_on_its_grid_and_smooth_between() {
    let robot = Robot::irb120();
    let (helix, timing) = paper(&robot);
    let r =
        CartesianReference::new(&robot, &helix, &timing, &NodeOptions::default(), 0.004).unwrap();
    assert_eq!(r.times().len(), 7501);
    let s = sample(&r, 0.004).unwrap();
    let d = tcp_deviation(&robot, &helix, &timing, &s);
    assert!(
        d.sync_max_m < 1e-12 && d.geometric_max_m < 1e-12 && d.orientation_max_rad < 1e-9,
        "{d:?}"
    );
    // Between grid points: the Hermite interpolant stays within nanometres of the path.
    let fine = sample(&r, 0.0013).unwrap();
    let d = tcp_deviation(&robot, &helix, &timing, &fine);
    assert!(d.sync_max_m < 1e-9, "{d:?}");
    // Its rates agree with the exact ones at off-grid times (recomputed by a fresh tracker).
    let mut st = State::default();
    r.at_time(12.3456, &mut st);
    let exact = CartesianReference::new(
        &robot,
        &helix,
        &timing,
        &NodeOptions::default(),
        12.3456 / 3.0,
    )
    .unwrap();
    let mut ex = State::default();
    exact.at_time(12.3456, &mut ex);
    assert!((st.q - ex.q).amax() < 1e-12);
    assert!((st.qd - ex.qd).amax() < 1e-10);
    assert!((st.qdd - ex.qdd).amax() < 1e-8);
}

#[test]
fn deviation_sees_an_offset_trajectory() {
    let robot = Robot::irb120();
    let (helix, timing) = paper(&robot);
    let r =
        CartesianReference::new(&robot, &helix, &timing, &NodeOptions::default(), 0.01).unwrap();
    let mut s = sample(&r, 0.01).unwrap();
    // Turn joint 1 by 1 mrad: the TCP moves by about 1 mrad times its distance from axis 1, sideways.
    for q in s.q.iter_mut() {
        q[0] += 1e-3;
    }
    let d = tcp_deviation(&robot, &helix, &timing, &s);
    let radius = robot.forward(&s.q[0]).translation.vector.xy().norm();
    assert!(
        (d.sync_max_m - 1e-3 * radius).abs() < 1e-3 * radius * 0.3,
        "{d:?}"
    );
    assert!(d.geometric_max_m <= d.sync_max_m + 1e-15);
    assert!(d.orientation_max_rad > 0.9e-3 && d.orientation_max_rad < 1.1e-3);
}

/// A trajectory q(t) = a sin(w t) per joint, for limit checks.
struct Sines {
    a: Joints,
    w: f64,
}
impl Trajectory for Sines {
    fn start_time(&self) -> f64 {
        0.0
    }
    fn end_time(&self) -> f64 {
        2.0
    }
    fn at_time(&self, t: f64, s: &mut State) {
        let w = self.w;
        s.t = t;
        s.q = self.a * (w * t).sin();
        s.qd = self.a * (w * (w * t).cos());
        s.qdd = self.a * (-w * w * (w * t).sin());
        s.qddd = self.a * (-w * w * w * (w * t).cos());
    }
}

#[test]
fn limit_checks_find_range_and_speed_violations_between_samples() {
    let robot = Robot::irb120();
    // Joint 3: range -110..70 deg; amplitude 75 deg exceeds +70 around t = pi/(2w).
    let mut a = Joints::zeros();
    a[2] = 75f64.to_radians();
    // Joint 6: speed limit 420 deg/s; amplitude 50 deg at w = 10 rad/s gives 500 deg/s peaks.
    a[5] = 50f64.to_radians();
    let traj = Sines { a, w: 10.0 };
    let v = check_limits(&robot, &traj, 0.001).unwrap();
    let pos: Vec<_> = v.iter().filter(|x| x.kind == LimitKind::Position).collect();
    assert!(pos.iter().all(|x| x.joint == 3));
    assert!(!pos.is_empty());
    let first = pos[0];
    assert!(
        (first.t - std::f64::consts::PI / 20.0).abs() < 2e-3,
        "{first:?}"
    );
    assert!((first.value - 75f64.to_radians()).abs() < 1e-5);
    assert!((first.limit - 70f64.to_radians()).abs() < 1e-12);
    // Joint 3 also exceeds its 250 deg/s (750 deg/s peaks); joint 6 its 420 deg/s.
    let speed: Vec<_> = v
        .iter()
        .filter(|x| x.kind == LimitKind::Speed && x.joint == 6)
        .collect();
    assert!(
        v.iter()
            .filter(|x| x.kind == LimitKind::Speed)
            .all(|x| x.joint == 3 || x.joint == 6)
    );
    assert!(
        speed
            .iter()
            .all(|x| (x.value.abs() - 500f64.to_radians()).abs() < 1e-3)
    );
    // One violation per contiguous interval: speed peaks at t = k pi / 10 within [0, 2]: 7 of them.
    assert_eq!(speed.len(), 7, "{speed:?}");
    // No acceleration or jerk limits are set for the IRB120, so none are reported.
    assert!(
        v.iter()
            .all(|x| matches!(x.kind, LimitKind::Position | LimitKind::Speed))
    );
}
