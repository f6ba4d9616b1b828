//! Joint states at the path nodes (Eq. 14-20, corrected): the default experiment, the identities
//! J qd = xd and J qdd + Jd qd = xdd, finite differences along the path, and the errors.

use burnish::math::{Vec3, pose_from_xyz_rpy};
use burnish::nodes::{BranchTracker, CartesianState, NodeOptions, plan_nodes};
use burnish::path::{Handedness, Helix, Line, Path, Placement, ToolOrientation};
use burnish::timing::{Profile, TimeLaw, Timing};
use burnish::{Error, Joints, Robot};

fn setup(robot: &Robot, xyz: [f64; 3]) -> (Helix, Timing) {
    let frame = pose_from_xyz_rpy(xyz, [0.0; 3]);
    let placement = Placement {
        base_from_workpiece: frame,
        orientation: ToolOrientation::Home.in_base(robot, &frame),
    };
    let helix = Helix::new(0.1, 0.06, 1.0, 0.0, Handedness::Right, placement).unwrap();
    let timing = TimeLaw::AxialSpeed(0.002)
        .timing(&helix, Profile::Constant)
        .unwrap();
    (helix, timing)
}

#[test]
fn default_experiment_nodes_satisfy_eq_16_and_19() {
    let robot = Robot::irb120();
    let (helix, timing) = setup(&robot, [0.2, 0.3, 0.4]);
    let nodes = plan_nodes(&robot, &helix, &timing, &NodeOptions::default()).unwrap();
    assert_eq!(nodes.len(), 71);
    assert!((nodes[70].t - 30.0).abs() < 1e-12);
    assert!((nodes[1].t - 30.0 / 70.0).abs() < 1e-12);
    for (i, n) in nodes.iter().enumerate() {
        let q = n.joints.q;
        robot.check_ranges(&q).unwrap();
        // FK(q) is the node pose.
        let p = robot.forward(&q);
        assert!((p.translation.vector - n.cartesian.pose.translation.vector).norm() < 1e-12);
        assert!(p.rotation.angle_to(&n.cartesian.pose.rotation) < 1e-7);
        // Eq. 15: J qd = xd; Eq. 18: J qdd + Jd qd = xdd.
        let s = robot.jacobian_and_bias(&q, &n.joints.qd);
        assert!(
            (s.jacobian * n.joints.qd - n.cartesian.twist).amax() < 1e-15,
            "node {i}"
        );
        let xdd = s.jacobian * n.joints.qdd + s.bias;
        assert!((xdd - n.cartesian.accel).amax() < 1e-15, "node {i}");
        // Constant orientation: zero angular velocity (not the paper's Eq. 17 w_z).
        assert_eq!(n.cartesian.twist.fixed_rows::<3>(3).norm(), 0.0);
        // Constant speed on a helix: a centripetal acceleration of magnitude v_t² / r towards the axis
        // (not the paper's Eq. 20 zero).
        let v_t = 0.002 / helix.inclination().sin() * helix.inclination().cos();
        let a = n.cartesian.accel.fixed_rows::<3>(0).norm();
        assert!((a - v_t * v_t / 0.1).abs() < 1e-15, "node {i}: {a}");
    }
    // Branch continuity: consecutive nodes move each joint by a few degrees at most.
    for w in nodes.windows(2) {
        assert!((w[1].joints.q - w[0].joints.q).amax() < 10f64.to_radians());
    }
}

#[test]
fn joint_rates_match_finite_differences_of_the_ik_along_the_path() {
    let robot = Robot::irb120();
    let (helix, timing) = setup(&robot, [0.2, 0.3, 0.4]);
    let nodes = plan_nodes(&robot, &helix, &timing, &NodeOptions::default()).unwrap();
    let h = 1e-3;
    for n in nodes.iter().skip(1).take(69) {
        let q_at = |t: f64| {
            let (c, _) = CartesianState::on_path(&helix, &timing, t);
            let sols = robot.inverse_seeded(&c.pose, &n.joints.q);
            let best = burnish::kinematics::nearest(&sols, &n.joints.q).unwrap();
            sols[best.index]
        };
        let (qm, q0, qp) = (q_at(n.t - h), q_at(n.t), q_at(n.t + h));
        let qd = (qp - qm) / (2.0 * h);
        let qdd = (qp - q0 * 2.0 + qm) / (h * h);
        assert!((qd - n.joints.qd).amax() < 1e-8, "qd at t = {}", n.t);
        assert!((qdd - n.joints.qdd).amax() < 1e-5, "qdd at t = {}", n.t);
    }
}

#[test]
fn smooth_profile_starts_and_ends_at_rest() {
    let robot = Robot::irb120();
    let (helix, _) = setup(&robot, [0.2, 0.3, 0.4]);
    let timing = TimeLaw::Duration(30.0)
        .timing(&helix, Profile::Smooth)
        .unwrap();
    let nodes = plan_nodes(&robot, &helix, &timing, &NodeOptions::default()).unwrap();
    let (first, last) = (&nodes[0].joints, &nodes[70].joints);
    assert!(
        first.qd.amax() < 1e-15 && last.qd.amax() < 1e-12,
        "qd {:?} {:?}",
        first.qd.as_slice(),
        last.qd.as_slice()
    );
    assert!(
        first.qdd.amax() < 1e-15 && last.qdd.amax() < 1e-12,
        "qdd {:?} {:?}",
        first.qdd.as_slice(),
        last.qdd.as_slice()
    );
    // Nodes are evenly spaced along the path, not in time.
    let ds = nodes[1].s - nodes[0].s;
    assert!(
        nodes
            .windows(2)
            .all(|w| ((w[1].s - w[0].s) - ds).abs() < 1e-12)
    );
    assert!(nodes[1].t - nodes[0].t > nodes[36].t - nodes[35].t);
}

#[test]
fn start_reference_picks_the_first_branch() {
    let robot = Robot::irb120();
    let (helix, timing) = setup(&robot, [0.2, 0.3, 0.4]);
    let home = plan_nodes(&robot, &helix, &timing, &NodeOptions::default()).unwrap();
    // The wrist twin of the home branch: q4 + pi, -q5, q6 + pi.
    let q0 = home[0].joints.q;
    let twin = Joints::from([
        q0[0],
        q0[1],
        q0[2],
        q0[3] - std::f64::consts::PI,
        -q0[4],
        q0[5] + std::f64::consts::PI,
    ]);
    let options = NodeOptions {
        start_reference: twin,
        ..NodeOptions::default()
    };
    let flipped = plan_nodes(&robot, &helix, &timing, &options).unwrap();
    assert!((flipped[0].joints.q - twin).amax() < 1e-9);
    assert!((flipped[0].joints.q[4] + home[0].joints.q[4]).abs() < 1e-9);
}

#[test]
fn unreachable_node_names_the_node_and_the_reason() {
    let robot = Robot::irb120();
    let (helix, timing) = setup(&robot, [0.55, 0.3, 0.4]);
    let e = plan_nodes(&robot, &helix, &timing, &NodeOptions::default()).unwrap_err();
    match &e {
        Error::Unreachable {
            node, position_m, ..
        } => {
            assert!(
                (helix
                    .sample(helix.length() * *node as f64 / 70.0)
                    .pose
                    .translation
                    .vector
                    - Vec3::from(*position_m))
                .norm()
                    < 1e-12
            );
        }
        other => panic!("expected Unreachable, got {other:?}"),
    }
    let text = e.to_string();
    assert!(
        text.starts_with("node ") && text.contains("unreachable"),
        "{text}"
    );
}

#[test]
fn branch_jump_names_node_joint_and_step() {
    let robot = Robot::irb120();
    let (helix, timing) = setup(&robot, [0.2, 0.3, 0.4]);
    let options = NodeOptions {
        max_step: 0.5f64.to_radians(),
        ..NodeOptions::default()
    };
    let e = plan_nodes(&robot, &helix, &timing, &options).unwrap_err();
    match e {
        Error::BranchJump {
            node,
            joint,
            step_rad,
            ..
        } => {
            assert_eq!(node, 1);
            assert!((1..=6).contains(&joint) && step_rad > 0.5f64.to_radians());
        }
        other => panic!("expected BranchJump, got {other:?}"),
    }
    let text = e.to_string();
    assert!(
        text.contains("branch discontinuity at node 1: joint"),
        "{text}"
    );
}

#[test]
fn near_singular_jacobian_is_refused_with_its_condition_number() {
    let robot = Robot::irb120();
    let (helix, timing) = setup(&robot, [0.2, 0.3, 0.4]);
    let options = NodeOptions {
        max_condition: 2.0,
        ..NodeOptions::default()
    };
    match plan_nodes(&robot, &helix, &timing, &options).unwrap_err() {
        Error::Singular {
            node,
            condition,
            bound,
        } => {
            assert_eq!(node, 0);
            assert_eq!(bound, 2.0);
            let q = plan_nodes(&robot, &helix, &timing, &NodeOptions::default()).unwrap()[0]
                .joints
                .q;
            assert!((condition - robot.condition_number(&q)).abs() < 1e-9 * condition);
        }
        other => panic!("expected Singular, got {other:?}"),
    }
    // A straight line through the home pose passes the wrist singularity (q5 = 0).
    let frame = robot.forward(&Joints::zeros());
    let placement = Placement {
        base_from_workpiece: pose_from_xyz_rpy(frame.translation.vector.into(), [0.0; 3]),
        orientation: frame.rotation,
    };
    let line = Line::new(
        Vec3::new(0.0, -0.05, 0.0),
        Vec3::new(0.0, 0.05, 0.0),
        placement,
    )
    .unwrap();
    let timing = TimeLaw::TcpSpeed(0.01)
        .timing(&line, Profile::Constant)
        .unwrap();
    let options = NodeOptions {
        count: 11,
        ..NodeOptions::default()
    };
    match plan_nodes(&robot, &line, &timing, &options) {
        Err(Error::Singular { node, .. }) => assert_eq!(node, 5),
        other => panic!("expected Singular at the middle node, got {other:?}"),
    }
}

#[test]
fn bad_options_are_refused() {
    let robot = Robot::irb120();
    let (helix, timing) = setup(&robot, [0.2, 0.3, 0.4]);
    for (options, key) in [
        (
            NodeOptions {
                count: 1,
                ..NodeOptions::default()
            },
            "nodes.count",
        ),
        (
            NodeOptions {
                max_step: -1.0,
                ..NodeOptions::default()
            },
            "nodes.max_step_deg",
        ),
        (
            NodeOptions {
                max_condition: f64::NAN,
                ..NodeOptions::default()
            },
            "nodes.max_condition",
        ),
    ] {
        let e = plan_nodes(&robot, &helix, &timing, &options).unwrap_err();
        assert!(e.to_string().contains(key), "{e}");
    }
    // The tracker can be driven sample by sample, e.g. for dense Cartesian references.
    let mut tracker = BranchTracker::new(&robot, &NodeOptions::default());
    for k in 0..10 {
        let (c, _) = CartesianState::on_path(&helix, &timing, k as f64 * 0.01);
        tracker.next(k, &c).unwrap();
    }
    assert!(helix.length() > 0.0);
}
