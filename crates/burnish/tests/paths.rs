//! Paths (geometry) and time laws: derivatives against finite differences, the paper's helix
//! (Eq. 10-13), and the default experiment's timing (Section 3).

use std::f64::consts::PI;

use burnish::math::{Vec3, pose_from_xyz_rpy};
use burnish::path::{Arc, Handedness, Helix, Line, Path, Placement, ToolOrientation};
use burnish::timing::{Profile, TimeLaw};
use burnish::{Joints, Robot};

fn placement(robot: &Robot) -> Placement {
    let frame = pose_from_xyz_rpy([0.2, 0.3, 0.4], [0.0; 3]);
    Placement {
        base_from_workpiece: frame,
        orientation: ToolOrientation::Home.in_base(robot, &frame),
    }
}

fn paper_helix() -> Helix {
    Helix::new(
        0.1,
        0.06,
        1.0,
        0.0,
        Handedness::Right,
        placement(&Robot::irb120()),
    )
    .unwrap()
}

/// d1 and d2 against central differences, and unit speed (arc-length parametrisation).
fn check_derivatives(path: &dyn Path) {
    let h = 1e-5;
    let l = path.length();
    for k in 1..50 {
        let s = l * k as f64 / 50.0;
        let (a, b, c) = (path.sample(s - h), path.sample(s), path.sample(s + h));
        let d1 = (c.pose.translation.vector - a.pose.translation.vector) / (2.0 * h);
        let d2 = (c.pose.translation.vector - b.pose.translation.vector * 2.0
            + a.pose.translation.vector)
            / (h * h);
        let v = Vec3::new(b.d1[0], b.d1[1], b.d1[2]);
        let acc = Vec3::new(b.d2[0], b.d2[1], b.d2[2]);
        assert!((v - d1).norm() < 1e-7, "{}: d1 at s = {s}", path.describe());
        assert!(
            (acc - d2).norm() < 1e-4,
            "{}: d2 at s = {s}",
            path.describe()
        );
        assert!((v.norm() - 1.0).abs() < 1e-12, "not unit speed");
        // Constant orientation: no angular rate.
        assert_eq!(b.d1.fixed_rows::<3>(3).norm(), 0.0);
        assert_eq!(b.pose.rotation, a.pose.rotation);
    }
}

#[test]
fn helix_follows_eq_10_in_the_eq_11_frame() {
    let helix = paper_helix();
    let (r, p) = (0.1, 0.06);
    for k in 0..=70 {
        // Eq. 10 with phi = z: x = r cos(2 pi phi / p), y = r sin(2 pi phi / p), z = phi, offset by Eq. 11.
        let phi = p * k as f64 / 70.0;
        let expected = Vec3::new(
            0.2 + r * (2.0 * PI * phi / p).cos(),
            0.3 + r * (2.0 * PI * phi / p).sin(),
            0.4 + phi,
        );
        let s = helix.length() * k as f64 / 70.0;
        let got = helix.sample(s).pose.translation.vector;
        assert!((got - expected).norm() < 1e-15, "node {k}");
    }
    // The paper's inclination phi0 = atan(p / (2 pi r)) = 0.0952.
    assert!((helix.inclination() - 0.0952).abs() < 5e-5);
    // Section 3's step angle: 2 pi / 70 = 0.0898 rad (the paper: "<= 0.089").
    assert!((helix.angle_at(helix.length() / 70.0) - 2.0 * PI / 70.0).abs() < 1e-14);
    check_derivatives(&helix);
}

#[test]
fn helix_handedness_turns_and_start_angle() {
    let robot = Robot::irb120();
    let left = Helix::new(
        0.05,
        0.02,
        2.0,
        PI / 2.0,
        Handedness::Left,
        placement(&robot),
    )
    .unwrap();
    let start = left.sample(0.0).pose.translation.vector - Vec3::new(0.2, 0.3, 0.4);
    assert!((start - Vec3::new(0.0, 0.05, 0.0)).norm() < 1e-15);
    // A quarter turn later, clockwise: at angle 0.
    let q = left.sample(left.length() / 8.0).pose.translation.vector - Vec3::new(0.2, 0.3, 0.4);
    assert!((q - Vec3::new(0.05, 0.0, 0.005)).norm() < 1e-15);
    let end = left.sample(left.length()).pose.translation.vector;
    assert!((end.z - 0.44).abs() < 1e-15);
    check_derivatives(&left);
}

#[test]
fn helix_in_a_rotated_frame() {
    let robot = Robot::irb120();
    let frame = pose_from_xyz_rpy([0.3, 0.0, 0.3], [0.4, -0.3, 1.0]);
    let placement = Placement {
        base_from_workpiece: frame,
        orientation: ToolOrientation::Home.in_base(&robot, &frame),
    };
    let helix = Helix::new(0.04, 0.01, 1.5, 0.3, Handedness::Right, placement).unwrap();
    check_derivatives(&helix);
    // The axial advance is along the workpiece z axis.
    let a = helix.sample(0.0).pose.translation.vector;
    let b = helix.sample(helix.length()).pose.translation.vector;
    let axis = frame.rotation * Vec3::z();
    let along = (b - a).dot(&axis);
    assert!((along - 0.015).abs() < 1e-15);
}

#[test]
fn line_and_arc() {
    let robot = Robot::irb120();
    let line = Line::new(
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(0.1, -0.05, 0.02),
        placement(&robot),
    )
    .unwrap();
    assert!((line.length() - (0.01f64 + 0.0025 + 0.0004).sqrt()).abs() < 1e-15);
    check_derivatives(&line);
    let arc = Arc::new(Vec3::zeros(), 0.08, 0.2, -1.5, placement(&robot)).unwrap();
    assert!((arc.length() - 0.12).abs() < 1e-15);
    check_derivatives(&arc);
    // Curvature 1/r towards the centre.
    let p = arc.sample(0.05);
    let acc = Vec3::new(p.d2[0], p.d2[1], p.d2[2]);
    assert!((acc.norm() - 1.0 / 0.08).abs() < 1e-12);
}

#[test]
fn bad_geometry_is_rejected_with_the_key() {
    let robot = Robot::irb120();
    let e = Helix::new(-0.1, 0.06, 1.0, 0.0, Handedness::Right, placement(&robot)).unwrap_err();
    assert!(e.to_string().contains("path.radius_mm"), "{e}");
    let e = Helix::new(
        0.1,
        f64::NAN,
        1.0,
        0.0,
        Handedness::Right,
        placement(&robot),
    )
    .unwrap_err();
    assert!(e.to_string().contains("path.pitch_mm"), "{e}");
    let e = Line::new(Vec3::zeros(), Vec3::zeros(), placement(&robot)).unwrap_err();
    assert!(e.to_string().contains("path.end_mm"), "{e}");
    let e = Arc::new(Vec3::zeros(), 0.1, 0.0, 0.0, placement(&robot)).unwrap_err();
    assert!(e.to_string().contains("sweep"), "{e}");
}

#[test]
fn paper_timing_2_mm_s_along_z() {
    let helix = paper_helix();
    let timing = TimeLaw::AxialSpeed(0.002)
        .timing(&helix, Profile::Constant)
        .unwrap();
    // One turn of 60 mm at 2 mm/s: 30 s, 30 / 70 = 0.4286 s between 71 nodes (paper-notes.md item 6).
    assert!((timing.duration() - 30.0).abs() < 1e-12);
    let dt = timing.time_at(helix.length() / 70.0);
    assert!((dt - 30.0 / 70.0).abs() < 1e-12);
    // The TCP speed along the helix is 2 mm/s divided by sin(inclination).
    let sd = timing.at(10.0).sd;
    assert!((sd - 0.002 / helix.inclination().sin()).abs() < 1e-12);
}

#[test]
fn time_laws_and_profiles() {
    let helix = paper_helix();
    let tcp = TimeLaw::TcpSpeed(0.01)
        .timing(&helix, Profile::Constant)
        .unwrap();
    assert!((tcp.duration() - helix.length() / 0.01).abs() < 1e-12);
    let dur = TimeLaw::Duration(12.0)
        .timing(&helix, Profile::Smooth)
        .unwrap();
    assert_eq!(dur.duration(), 12.0);
    let start = dur.at(0.0);
    let end = dur.at(12.0);
    assert_eq!((start.s, start.sd, start.sdd), (0.0, 0.0, 0.0));
    assert!(
        (end.s - helix.length()).abs() < 1e-15 && end.sd.abs() < 1e-15 && end.sdd.abs() < 1e-15
    );
    // Derivatives by finite differences, and time_at inverts at().
    let h = 1e-5;
    for k in 1..60 {
        let t = 12.0 * k as f64 / 60.0;
        let (a, b, c) = (dur.at(t - h), dur.at(t), dur.at(t + h));
        assert!(((c.s - a.s) / (2.0 * h) - b.sd).abs() < 1e-9);
        assert!(((c.sd - a.sd) / (2.0 * h) - b.sdd).abs() < 1e-9);
        assert!((dur.time_at(b.s) - t).abs() < 1e-9);
    }
    // Axial speed on a path without a constant axial rate is refused, naming the law.
    let arc = Arc::new(Vec3::zeros(), 0.08, 0.0, 1.0, placement(&Robot::irb120())).unwrap();
    let e = TimeLaw::AxialSpeed(0.002)
        .timing(&arc, Profile::Constant)
        .unwrap_err();
    assert!(e.to_string().contains("timing.law"), "{e}");
    let e = TimeLaw::TcpSpeed(0.0)
        .timing(&arc, Profile::Constant)
        .unwrap_err();
    assert!(e.to_string().contains("timing.speed_mm_s"), "{e}");
    let e = TimeLaw::Duration(f64::INFINITY)
        .timing(&arc, Profile::Constant)
        .unwrap_err();
    assert!(e.to_string().contains("timing.duration_s"), "{e}");
}

#[test]
fn home_orientation_is_the_flange_at_q0() {
    let robot = Robot::irb120();
    let p = placement(&robot);
    let z = p.orientation * Vec3::z();
    assert!((z - Vec3::x()).norm() < 1e-12);
    assert_eq!(p.orientation, robot.forward(&Joints::zeros()).rotation);
}
