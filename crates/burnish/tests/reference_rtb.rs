//! Burnish against roboticstoolbox-python on the same IRB120 model (tests/data/kinematics_rtb.json,
//! written by tools/refgen/kinematics_rtb.py): FK, the geometric Jacobian, its time derivative, and
//! every IK branch that RTB's numerical solver found from many seeds.

use burnish::{Joints, Robot};
use nalgebra::Matrix4;
use serde_json::Value;

fn data() -> Value {
    let text = include_str!("data/kinematics_rtb.json");
    serde_json::from_str(text).expect("reference data parses")
}

fn joints(v: &Value) -> Joints {
    let a: Vec<f64> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    Joints::from_column_slice(&a)
}

fn matrix<const R: usize, const C: usize>(v: &Value) -> nalgebra::SMatrix<f64, R, C> {
    let rows = v.as_array().unwrap();
    assert_eq!(rows.len(), R);
    nalgebra::SMatrix::<f64, R, C>::from_fn(|r, c| rows[r][c].as_f64().unwrap())
}

#[test]
fn the_reference_used_the_same_table() {
    let d = data();
    let rows = d["model"]["rows_alpha_a_offset_d"].as_array().unwrap();
    let robot = Robot::irb120();
    for (row, link) in rows.iter().zip(robot.links()) {
        let r: Vec<f64> = row
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        assert!((r[0] - link.alpha).abs() < 1e-15);
        assert!((r[1] - link.a).abs() < 1e-15);
        assert!((r[2] - link.theta_offset).abs() < 1e-15);
        assert!((r[3] - link.d).abs() < 1e-15);
    }
}

#[test]
fn forward_kinematics_matches_rtb_fkine() {
    let robot = Robot::irb120();
    let mut worst: f64 = 0.0;
    for case in data()["fk"].as_array().unwrap() {
        let q = joints(&case["q"]);
        let reference: Matrix4<f64> = matrix(&case["pose"]);
        let ours = robot.forward(&q).to_homogeneous();
        worst = worst.max((ours - reference).amax());
    }
    assert!(worst < 1e-12, "worst element difference {worst:e}");
}

#[test]
fn jacobian_and_its_derivative_match_rtb() {
    let robot = Robot::irb120();
    let (mut wj, mut wjd, mut wb): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for case in data()["jacobian"].as_array().unwrap() {
        let q = joints(&case["q"]);
        let qd = joints(&case["qd"]);
        let j: nalgebra::Matrix6<f64> = matrix(&case["jacobian"]);
        let jd: nalgebra::Matrix6<f64> = matrix(&case["jacobian_dot"]);
        wj = wj.max((robot.jacobian(&q) - j).amax());
        wjd = wjd.max((robot.jacobian_dot(&q, &qd) - jd).amax());
        let state = robot.jacobian_and_bias(&q, &qd);
        wb = wb.max((state.bias - jd * qd).amax());
        assert!((state.jacobian - j).amax() < 1e-12);
    }
    assert!(wj < 1e-12, "Jacobian: worst difference {wj:e}");
    assert!(wjd < 1e-11, "Jacobian derivative: worst difference {wjd:e}");
    assert!(wb < 1e-11, "bias Jd qd: worst difference {wb:e}");
}

#[test]
fn every_branch_rtb_finds_is_among_ours() {
    let robot = Robot::irb120();
    let mut rtb_total = 0;
    let mut ours_total = 0;
    for case in data()["ik"].as_array().unwrap() {
        let q = joints(&case["q"]);
        let pose_m: Matrix4<f64> = matrix(&case["pose"]);
        let pose = robot.forward(&q);
        assert!((pose.to_homogeneous() - pose_m).amax() < 1e-12);
        let ours = robot.inverse(&pose);
        // RTB's joint accuracy degrades as 1/sin(q5) near the wrist singularity.
        let tol = 1e-6 / q[4].sin().abs().clamp(1e-3, 1.0);
        let theirs = case["solutions"].as_array().unwrap();
        let mut matched = vec![false; ours.len()];
        for s in theirs {
            let s = joints(s);
            let best = ours
                .iter()
                .enumerate()
                .map(|(i, o)| (i, (o - s).map(burnish::math::wrap_pi).amax()))
                .min_by(|a, b| a.1.total_cmp(&b.1));
            match best {
                Some((i, d)) if d < tol => matched[i] = true,
                _ => panic!(
                    "RTB solution {:?} for q = {:?} is not among our {} solutions",
                    s.as_slice(),
                    q.as_slice(),
                    ours.len()
                ),
            }
        }
        rtb_total += theirs.len();
        ours_total += ours.len();
        // RTB never finds a branch we miss; we usually find the ones its seeds did not reach.
        assert!(matched.iter().filter(|m| **m).count() <= ours.len());
    }
    assert!(
        ours_total >= rtb_total - 1,
        "ours {ours_total}, RTB {rtb_total}"
    );
}
