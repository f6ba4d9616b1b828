//! Limit-aware timing under a TCP speed cap that varies along the path (a scheduled feed as the
//! upper bound, `SpeedCap`), and on paths with corners (a mesh job's segments), where the timing
//! comes to rest at every corner: the cap holds at every 1 ms sample, the TCP runs at the cap
//! wherever no joint limit binds, and the TCP stays on the path through the corners.

use burnish::math::{Vec3, pose_from_xyz_rpy};
use burnish::nodes::NodeOptions;
use burnish::paper::{WORKPIECE_XYZ_M, default_helix};
use burnish::path::{Line, Path, PathPoint, Placement, ToolOrientation};
use burnish::timing::TimeScaling;
use burnish::timing::joint_path::{CartesianJointPath, JointPath};
use burnish::timing::topp::{
    Law, Limits, Options, SLOWDOWN_REL, SpeedCap, time_cartesian, time_optimal_capped,
};
use burnish::{Error, Joints, Real, Robot};

/// A smooth cap between `lo` and `hi` [m/s] with `waves` periods over `length` [m].
#[derive(Debug)]
struct WavyCap {
    lo: Real,
    hi: Real,
    waves: Real,
    length: Real,
}

impl SpeedCap for WavyCap {
    fn max_speed(&self, s: Real) -> Real {
        let u = 0.5 * (1.0 - (std::f64::consts::TAU * self.waves * s / self.length).cos());
        self.lo + (self.hi - self.lo) * u
    }
    fn peak_speed(&self) -> Real {
        self.hi
    }
}

fn accel_limits(robot: &Robot) -> Limits {
    Limits::from_robot(robot).with_accel(Joints::from([10.0, 10.0, 10.0, 20.0, 20.0, 20.0]))
}

#[test]
fn a_varying_cap_bounds_the_tcp_speed_and_is_followed_where_no_joint_binds() {
    let robot = Robot::irb120();
    let (helix, _) = default_helix(&robot).unwrap();
    let limits = accel_limits(&robot);
    let plain = time_cartesian(
        &helix,
        &robot,
        &NodeOptions::default(),
        &limits,
        Law::Feed { speed: 0.06 },
        &Options::default(),
    )
    .unwrap();
    let cap = WavyCap {
        lo: 0.02,
        hi: 0.06,
        waves: 3.0,
        length: helix.length(),
    };
    let capped = plain
        .retimed(
            &robot,
            &limits,
            Law::Feed { speed: 0.06 },
            &cap,
            &Options::default(),
        )
        .unwrap();
    let sol = &capped.solution;
    assert!(sol.certificate.holds(), "{:?}", sol.certificate);
    assert!(sol.duration() > plain.solution.duration() * 1.2);
    let (mut t, mut followed) = (0.0, 0);
    while t <= sol.duration() {
        let pt = sol.scaling.at(t);
        let c = cap.max_speed(pt.s);
        // s is arc length: sd is the TCP speed.
        assert!(
            pt.sd <= c * (1.0 + 1e-9),
            "{} m/s over the cap {c} at s = {}",
            pt.sd,
            pt.s
        );
        let inside = sol
            .slowdowns
            .iter()
            .any(|z| pt.s >= z.s_start - 1e-9 && pt.s <= z.s_end + 1e-9);
        if !inside {
            assert!(
                (pt.sd - c).abs() <= SLOWDOWN_REL * c,
                "{} m/s, cap {c} at s = {}",
                pt.sd,
                pt.s
            );
            followed += 1;
        }
        t += 1e-3;
    }
    // Rest to rest: only the ends are slow, the rest follows the wave.
    assert!(
        followed as Real > 0.9 * sol.duration() / 1e-3,
        "{followed} samples followed the cap"
    );
}

#[test]
fn a_cap_that_is_not_positive_is_refused_with_its_place() {
    #[derive(Debug)]
    struct Broken;
    impl SpeedCap for Broken {
        fn max_speed(&self, s: Real) -> Real {
            if s > 0.01 { Real::NAN } else { 0.05 }
        }
        fn peak_speed(&self) -> Real {
            0.05
        }
    }
    let robot = Robot::irb120();
    let (helix, _) = default_helix(&robot).unwrap();
    let jp = CartesianJointPath::new(&helix, &robot, &NodeOptions::default()).unwrap();
    let limits = accel_limits(&robot);
    let err = time_optimal_capped(
        &jp,
        Some(&robot),
        &limits,
        Some(&Broken),
        &Options::default(),
    )
    .unwrap_err();
    assert!(matches!(err, Error::InvalidInput { .. }), "{err}");
    let text = err.to_string();
    assert!(
        text.contains("tcp_speed_profile") && text.contains("NaN"),
        "{text}"
    );
}

/// Two lines at a right angle: one corner at the end of the first.
#[derive(Debug)]
struct Ell {
    a: Line,
    b: Line,
}

impl Path for Ell {
    fn length(&self) -> Real {
        self.a.length() + self.b.length()
    }
    fn sample(&self, s: Real) -> PathPoint {
        // The later segment at the corner itself, as a mesh tool path does.
        if s < self.a.length() {
            self.a.sample(s)
        } else {
            self.b.sample(s - self.a.length())
        }
    }
    fn describe(&self) -> String {
        "an L of two lines".into()
    }
    fn corners(&self) -> Vec<Real> {
        vec![self.a.length()]
    }
}

#[test]
fn a_path_with_a_corner_is_timed_to_rest_there_and_stays_on_the_path() {
    let robot = Robot::irb120();
    let frame = pose_from_xyz_rpy(WORKPIECE_XYZ_M, [0.0; 3]);
    let placement = Placement {
        base_from_workpiece: frame,
        orientation: ToolOrientation::Home.in_base(&robot, &frame),
    };
    let (p0, p1, p2) = (
        Vec3::new(0.0, -0.05, 0.0),
        Vec3::new(0.0, 0.05, 0.0),
        Vec3::new(0.0, 0.05, 0.08),
    );
    let ell = Ell {
        a: Line::new(p0, p1, placement).unwrap(),
        b: Line::new(p1, p2, placement).unwrap(),
    };
    let corner = ell.a.length();
    let feed = 0.1;
    let ct = time_cartesian(
        &ell,
        &robot,
        &NodeOptions::default(),
        &accel_limits(&robot),
        Law::Feed { speed: feed },
        &Options::default(),
    )
    .unwrap();
    assert_eq!(ct.joint_path.pieces(), 2);
    assert_eq!(ct.joint_path.breakpoints(), &[corner]);
    assert!(ct.joint_path.max_error() <= 1e-10);
    let sol = &ct.solution;
    assert!(sol.certificate.holds(), "{:?}", sol.certificate);
    let tc = sol.scaling.time_at(corner);
    // From rest at the start: time 0, not the first grid segment's end.
    assert_eq!(sol.scaling.time_at(0.0), 0.0);
    assert!(tc > 0.0 && tc < sol.duration());
    let at = sol.scaling.at(tc);
    assert!(at.sd.abs() < 1e-9, "{} m/s at the corner", at.sd);
    assert!((at.s - corner).abs() < 1e-9);
    // The slowdowns of both pieces, in the whole path's s: the stop at the corner is one of them.
    assert!(
        sol.slowdowns
            .iter()
            .any(|z| z.s_start < corner && corner <= z.s_end + 1e-12)
    );
    let (mut t, mut at_feed) = (0.0, 0);
    while t <= sol.duration() {
        let pt = sol.scaling.at(t);
        let x = robot.forward(&ct.joint_path.eval(pt.s).q);
        let want = ell.sample(pt.s).pose;
        let d = (x.translation.vector - want.translation.vector).norm();
        assert!(d < 1e-9, "at {t} s (s = {}): {d:e} m off the path", pt.s);
        assert!(pt.sd <= feed * (1.0 + 1e-9));
        if (pt.sd - feed).abs() <= SLOWDOWN_REL * feed {
            at_feed += 1;
        }
        t += 1e-3;
    }
    assert!(at_feed > 0, "the feed is never reached");
}
