//! The Jacobian and its derivative against finite differences of the forward kinematics.

use burnish::math::Vec3;
use burnish::{Joints, Pose, Robot};
use nalgebra::Matrix6;
use proptest::prelude::*;

/// The twist that moves pose `a` to pose `b` in unit time, by the rotation's axis-angle.
fn delta(a: &Pose, b: &Pose) -> [f64; 6] {
    let dp = b.translation.vector - a.translation.vector;
    let dr = (b.rotation * a.rotation.inverse()).scaled_axis();
    [dp.x, dp.y, dp.z, dr.x, dr.y, dr.z]
}

fn fd_jacobian(robot: &Robot, q: &Joints) -> Matrix6<f64> {
    let h = 1e-6;
    let mut j = Matrix6::zeros();
    for i in 0..6 {
        let mut qp = *q;
        let mut qm = *q;
        qp[i] += h;
        qm[i] -= h;
        let d = delta(&robot.forward(&qm), &robot.forward(&qp));
        for r in 0..6 {
            j[(r, i)] = d[r] / (2.0 * h);
        }
    }
    j
}

fn sample_q(seed: u64) -> Joints {
    let mut s = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
    Joints::from_fn(|_, _| {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 * 4.0 - 2.0
    })
}

#[test]
fn jacobian_matches_finite_differences() {
    let robot = Robot::irb120();
    for k in 0..300 {
        let q = sample_q(k);
        let err = (robot.jacobian(&q) - fd_jacobian(&robot, &q)).amax();
        assert!(err < 1e-8, "q = {:?}: {err:e}", q.as_slice());
    }
}

#[test]
fn jacobian_with_a_tool_offset_matches_finite_differences() {
    let robot = Robot::irb120()
        .with_tool(burnish::math::pose_from_xyz_rpy(
            [0.02, -0.01, 0.15],
            [0.1, 0.2, 0.3],
        ))
        .unwrap();
    for k in 0..100 {
        let q = sample_q(1000 + k);
        let err = (robot.jacobian(&q) - fd_jacobian(&robot, &q)).amax();
        assert!(err < 1e-8, "{err:e}");
        // The TCP's linear velocity column agrees with v_flange + w x r.
        let j = robot.jacobian(&q);
        let flange = Robot::irb120().jacobian(&q);
        let r = robot.forward(&q).translation.vector - robot.forward_flange(&q).translation.vector;
        for c in 0..6 {
            let w = Vec3::new(flange[(3, c)], flange[(4, c)], flange[(5, c)]);
            let v = Vec3::new(flange[(0, c)], flange[(1, c)], flange[(2, c)]) + w.cross(&r);
            assert!((v - Vec3::new(j[(0, c)], j[(1, c)], j[(2, c)])).norm() < 1e-12);
        }
    }
}

#[test]
fn jacobian_dot_matches_finite_differences_along_qd() {
    let robot = Robot::irb120();
    let h = 1e-6;
    for k in 0..300 {
        let q = sample_q(k);
        let qd = sample_q(k + 7777);
        let fd = (robot.jacobian(&(q + qd * h)) - robot.jacobian(&(q - qd * h))) / (2.0 * h);
        let err = (robot.jacobian_dot(&q, &qd) - fd).amax();
        assert!(err < 1e-7, "{err:e}");
        let state = robot.jacobian_and_bias(&q, &qd);
        assert!((state.bias - robot.jacobian_dot(&q, &qd) * qd).amax() < 1e-12);
        assert!((state.bias - robot.jacobian_bias(&q, &qd)).amax() == 0.0);
    }
}

#[test]
fn bias_is_the_tcp_acceleration_at_zero_joint_acceleration() {
    // Along q(t) = q0 + qd t the TCP acceleration is exactly Jd qd: second difference of FK.
    let robot = Robot::irb120();
    let h = 1e-4;
    for k in 0..100 {
        let q = sample_q(k + 3);
        let qd = sample_q(k + 99) * 0.5;
        let p = |t: f64| robot.forward(&(q + qd * t)).translation.vector;
        let acc = (p(h) - p(0.0) * 2.0 + p(-h)) / (h * h);
        let bias = robot.jacobian_bias(&q, &qd);
        let err = (Vec3::new(bias[0], bias[1], bias[2]) - acc).norm();
        assert!(err < 1e-5, "{err:e}");
    }
}

#[test]
fn manipulability_and_condition_number() {
    let robot = Robot::irb120();
    // At the home pose the wrist is singular (q5 = 0): manipulability 0, condition infinite or huge.
    assert!(robot.manipulability(&Joints::zeros()) < 1e-12);
    assert!(robot.condition_number(&Joints::zeros()) > 1e12);
    let q = Joints::from([0.3, 0.2, -0.4, 0.5, 0.9, 0.1]);
    let m = robot.manipulability(&q);
    assert!(m > 1e-4);
    let k = robot.condition_number(&q);
    let sv = robot.jacobian(&q).singular_values();
    let (max, min) = (sv.max(), sv.min());
    assert!((k - max / min).abs() < 1e-9 * k);
    // manipulability = product of singular values for a square Jacobian.
    assert!((m - sv.iter().product::<f64>()).abs() < 1e-12);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]
    #[test]
    fn prop_jacobian_maps_joint_rates_to_the_fk_derivative(
        q in proptest::array::uniform6(-2.5f64..2.5),
        qd in proptest::array::uniform6(-1.0f64..1.0),
    ) {
        let robot = Robot::irb120();
        let q = Joints::from(q);
        let qd = Joints::from(qd);
        let h = 1e-6;
        let d = delta(&robot.forward(&(q - qd * h)), &robot.forward(&(q + qd * h)));
        let twist = robot.jacobian(&q) * qd;
        for r in 0..6 {
            prop_assert!((twist[r] - d[r] / (2.0 * h)).abs() < 1e-7);
        }
    }
}
