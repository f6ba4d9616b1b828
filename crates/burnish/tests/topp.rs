//! Time-optimal path timing against toppra 0.6.10 at 30000 grid points (tests/data/topp_toppra.json,
//! written by tools/refgen/topp_toppra.py) on the IRB120 test paths in joint space and random 6-joint
//! splines; the certificate of every solution; identities of the scaling; bad input.
//!
//! `cargo test --release -p burnish --test topp -- --nocapture` prints the durations.

use burnish::timing::TimeScaling;
use burnish::timing::joint_path::{CubicSplinePath, EndCondition, JointPath};
use burnish::timing::topp::{Limits, Options, time_optimal};
use burnish::{Joints, Real};
use serde_json::Value;

/// Burnish's default grid against toppra at 30000 grid points, relative [-] (the 0.1 %).
const OPTIMALITY_REL_TOL: Real = 1e-3;

/// The solution sampled every millisecond from 0 to its duration: `f(point, inside)`, with `inside`
/// true where the point lies in one of the reported slowdown zones (to 1e-9 m).
fn each_ms(
    sol: &burnish::timing::topp::Solution,
    mut f: impl FnMut(&burnish::timing::PathTime, bool),
) {
    let mut t = 0.0;
    while t <= sol.duration() {
        let pt = sol.scaling.at(t);
        let inside = sol
            .slowdowns
            .iter()
            .any(|z| pt.s >= z.s_start - 1e-9 && pt.s <= z.s_end + 1e-9);
        f(&pt, inside);
        t += 1e-3;
    }
}

fn reals(v: &Value) -> Vec<Real> {
    v.as_array()
        .expect("numbers")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

fn joints(v: &Value) -> Joints {
    Joints::from_column_slice(&reals(v))
}

struct Case {
    name: String,
    path: CubicSplinePath,
    limits: Limits,
    options: Options,
    toppra_30000: Real,
    toppra_1000: Real,
}

fn cases() -> Vec<Case> {
    let doc: Value = serde_json::from_str(include_str!("data/topp_toppra.json")).unwrap();
    doc["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            let s = reals(&c["s"]);
            let q: Vec<Joints> = c["q"].as_array().unwrap().iter().map(joints).collect();
            let bc = EndCondition::parse("bc_type", c["bc_type"].as_str().unwrap()).unwrap();
            Case {
                name: c["name"].as_str().unwrap().to_string(),
                path: CubicSplinePath::new(&s, &q, bc, bc).unwrap(),
                limits: Limits::new(joints(&c["qd_max"])).with_accel(joints(&c["qdd_max"])),
                options: Options {
                    sd_start: c["sd_start"].as_f64().unwrap(),
                    sd_end: c["sd_end"].as_f64().unwrap(),
                    ..Options::default()
                },
                toppra_30000: c["duration_s"].as_f64().unwrap(),
                toppra_1000: c["duration_1000_s"].as_f64().unwrap(),
            }
        })
        .collect()
}

#[test]
fn default_grid_is_within_a_tenth_of_a_percent_of_toppra_at_30000_points() {
    let cases = cases();
    assert!(cases.len() >= 24);
    let mut worst: Real = 0.0;
    for c in &cases {
        let sol = time_optimal(&c.path, None, &c.limits, &c.options).unwrap();
        let at_1000 = time_optimal(
            &c.path,
            None,
            &c.limits,
            &Options {
                gridpoints: Some(1000),
                ..c.options
            },
        )
        .unwrap();
        let rel = sol.duration() / c.toppra_30000 - 1.0;
        worst = worst.max(rel.abs());
        println!(
            "{:20} toppra@30000 {:.6} s, Burnish default ({:5} points) {:.6} s ({:+.4} %), at 1000 points {:+.4} % (toppra {:+.4} %), certificate {:.12}, {} segments tightened at 1000 points",
            c.name,
            c.toppra_30000,
            sol.gridpoints,
            sol.duration(),
            rel * 100.0,
            (at_1000.duration() / c.toppra_30000 - 1.0) * 100.0,
            (c.toppra_1000 / c.toppra_30000 - 1.0) * 100.0,
            sol.certificate.max_ratio(),
            at_1000.tightened_segments
        );
        assert!(
            rel.abs() < OPTIMALITY_REL_TOL,
            "{}: {} s vs toppra {} s",
            c.name,
            sol.duration(),
            c.toppra_30000
        );
        assert!(sol.certificate.holds(), "{}: {:?}", c.name, sol.certificate);
        assert!(
            at_1000.certificate.holds(),
            "{}: {:?}",
            c.name,
            at_1000.certificate
        );
        // The ends: the requested speeds.
        let (a, b) = (sol.scaling.at(0.0), sol.scaling.at(sol.duration()));
        assert!((a.sd - c.options.sd_start).abs() < 1e-9 * (1.0 + c.options.sd_start));
        assert!((b.sd - c.options.sd_end).abs() < 1e-9 * (1.0 + c.options.sd_end));
        assert_eq!(b.s, c.path.length());
    }
    println!(
        "worst relative difference from toppra@30000: {:.4} %",
        worst * 100.0
    );
}

/// Instruction-count probe for `perf stat -e instructions:u` (stable where wall-clock timings on a
/// loaded machine are not): 100 solves at 1000 grid points of the random-00 case.
#[test]
#[ignore]
fn probe_solve_1000() {
    let c = cases().into_iter().find(|c| c.name == "random-00").unwrap();
    let options = Options {
        gridpoints: Some(1000),
        ..c.options
    };
    let start = std::time::Instant::now();
    for _ in 0..100 {
        std::hint::black_box(time_optimal(&c.path, None, &c.limits, &options).unwrap());
    }
    println!("{:.3} ms per solve", start.elapsed().as_secs_f64() * 10.0);
}

// ---------------------------------------------------------------------------------------------------
// Cartesian paths: the IRB120 test paths solved by IK (the joint path the reference nodes came from).

use burnish::Robot;
use burnish::math::{Vec3, pose_from_xyz_rpy};
use burnish::nodes::NodeOptions;
use burnish::paper::{WORKPIECE_XYZ_M, default_helix};
use burnish::path::{Arc, Line, Path, Placement, ToolOrientation};
use burnish::timing::joint_path::CartesianJointPath;
use burnish::timing::topp::{Law, LimitKind, SLOWDOWN_REL, time_cartesian};

/// The TCP stays on the Cartesian path to this [m] (the joint path is within 1e-10 rad of the IK).
const TCP_ON_PATH_TOL: Real = 1e-9;

/// The Cartesian test paths of the reference data, rebuilt from their definitions there.
/// A reference case with its Cartesian path and the reference nodes `(s, q)`.
type CartesianCase = (Case, Box<dyn Path>, Vec<Real>, Vec<Joints>);

fn cartesian_cases(robot: &Robot) -> Vec<CartesianCase> {
    let doc: Value = serde_json::from_str(include_str!("data/topp_toppra.json")).unwrap();
    let frame = pose_from_xyz_rpy(WORKPIECE_XYZ_M, [0.0; 3]);
    let placement = Placement {
        base_from_workpiece: frame,
        orientation: ToolOrientation::Home.in_base(robot, &frame),
    };
    let v3 = |v: &Value| Vec3::from_column_slice(&reals(v));
    let all = cases();
    doc["cases"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c.get("path").is_some())
        .map(|c| {
            let def = &c["path"];
            let path: Box<dyn Path> = match def["kind"].as_str().unwrap() {
                "helix" => Box::new(default_helix(robot).unwrap().0),
                "line" => {
                    Box::new(Line::new(v3(&def["start_m"]), v3(&def["end_m"]), placement).unwrap())
                }
                "arc" => Box::new(
                    Arc::new(
                        v3(&def["centre_m"]),
                        def["radius_m"].as_f64().unwrap(),
                        def["start_angle_rad"].as_f64().unwrap(),
                        def["sweep_rad"].as_f64().unwrap(),
                        placement,
                    )
                    .unwrap(),
                ),
                other => panic!("{other}"),
            };
            let name = c["name"].as_str().unwrap();
            let case = all.iter().position(|k| k.name == name).unwrap();
            let q = c["q"].as_array().unwrap().iter().map(joints).collect();
            (cases().swap_remove(case), path, reals(&c["s"]), q)
        })
        .collect()
}

#[test]
fn cartesian_paths_in_joint_space_match_their_nodes_and_toppra() {
    let robot = Robot::irb120();
    let cases = cartesian_cases(&robot);
    assert_eq!(cases.len(), 4);
    for (c, path, s, q) in &cases {
        let jp = CartesianJointPath::new(path.as_ref(), &robot, &NodeOptions::default()).unwrap();
        assert!(jp.max_error() <= 1e-10);
        // The reference nodes are Burnish's IK at 2001 nodes: the joint path passes through them.
        let worst = s
            .iter()
            .zip(q)
            .map(|(&s, q)| (burnish::timing::joint_path::JointPath::eval(&jp, s).q - q).amax())
            .fold(0.0, Real::max);
        assert!(worst < 1e-9, "{}: {worst:e} rad from the nodes", c.name);
        let sol = time_optimal(&jp, Some(&robot), &c.limits, &Options::default()).unwrap();
        let rel = sol.duration() / c.toppra_30000 - 1.0;
        println!(
            "{:20} exact IK path ({} intervals, {:.1e} rad): {:.6} s, toppra@30000 on the 2001-node spline {:.6} s ({:+.4} %)",
            c.name,
            jp.intervals(),
            jp.max_error(),
            sol.duration(),
            c.toppra_30000,
            rel * 100.0
        );
        assert!(rel.abs() < OPTIMALITY_REL_TOL, "{}", c.name);
        assert!(sol.certificate.holds(), "{}: {:?}", c.name, sol.certificate);
        // The TCP on the Cartesian path, every 1 ms.
        let mut t = 0.0;
        while t <= sol.duration() {
            let pt = sol.scaling.at(t);
            let x = robot.forward(&burnish::timing::joint_path::JointPath::eval(&jp, pt.s).q);
            let want = path.sample(pt.s).pose;
            let d = (x.translation.vector - want.translation.vector).norm();
            assert!(
                d < TCP_ON_PATH_TOL,
                "{} at {t} s: {d:e} m off the path",
                c.name
            );
            assert!(x.rotation.angle_to(&want.rotation) < TCP_ON_PATH_TOL / 0.1);
            t += 1e-3;
        }
    }
}

#[test]
fn feed_law_keeps_the_feed_outside_its_slowdowns() {
    let robot = Robot::irb120();
    let (helix, _) = default_helix(&robot).unwrap();
    let accel = Joints::from([10.0, 10.0, 10.0, 20.0, 20.0, 20.0]);
    let fast = Limits::from_robot(&robot).with_accel(accel);
    // A tenth of the data-sheet speeds: joint velocity limits bind in the middle of the helix.
    let slow = Limits::new(fast.qd_max * 0.1).with_accel(accel);
    for (feed, limits) in [
        (0.05, fast),
        (0.3, fast),
        (0.6, fast),
        (0.08, slow),
        (0.12, slow),
    ] {
        let ct = time_cartesian(
            &helix,
            &robot,
            &NodeOptions::default(),
            &limits,
            Law::Feed { speed: feed },
            &Options::default(),
        )
        .unwrap();
        let sol = &ct.solution;
        assert!(sol.certificate.holds());
        println!(
            "feed {feed} m/s: {:.4} s, {} zones",
            sol.duration(),
            sol.slowdowns.len()
        );
        for z in &sol.slowdowns {
            println!("   {z:?}");
            assert!(z.limit != LimitKind::TcpSpeed);
            assert!(z.lowest_speed < feed * (1.0 - SLOWDOWN_REL));
        }
        // Outside the zones the TCP moves at the feed (the TCP speed is sd: s is arc length).
        let mut checked = 0;
        each_ms(sol, |pt, inside| {
            if !inside {
                assert!(
                    (pt.sd - feed).abs() <= SLOWDOWN_REL * feed,
                    "feed {feed}: {} m/s at s = {}",
                    pt.sd,
                    pt.s
                );
                checked += 1;
            }
        });
        println!("   {checked} samples at the feed");
        if limits == slow && feed > 0.1 {
            // Slowed in the middle of the path by a joint's velocity limit, and said so.
            assert!(sol.slowdowns.iter().any(|z| z.limit == LimitKind::Velocity
                && z.joint.is_some()
                && z.s_start > 0.0
                && z.s_end < helix.length()));
        }
    }
}

/// Limit-aware timing under a TCP speed cap that varies along the path (a scheduled feed as the
/// upper bound, `SpeedCap`), and on paths with corners (a mesh job's segments), where the timing
/// comes to rest at every corner: the cap holds at every 1 ms sample, the TCP runs at the cap
/// wherever no joint limit binds, and the TCP stays on the path through the corners.
mod varying_cap_and_corners {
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
        let mut followed = 0;
        super::each_ms(sol, |pt, inside| {
            let c = cap.max_speed(pt.s);
            // s is arc length: sd is the TCP speed.
            assert!(
                pt.sd <= c * (1.0 + 1e-9),
                "{} m/s over the cap {c} at s = {}",
                pt.sd,
                pt.s
            );
            if !inside {
                assert!(
                    (pt.sd - c).abs() <= SLOWDOWN_REL * c,
                    "{} m/s, cap {c} at s = {}",
                    pt.sd,
                    pt.s
                );
                followed += 1;
            }
        });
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
}
