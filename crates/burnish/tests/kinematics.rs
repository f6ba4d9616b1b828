//! Forward and inverse kinematics: the paper's worked example, the home pose, identities over random
//! configurations, singular poses, and other robot tables.

use std::f64::consts::PI;

use burnish::math::Vec3;
use burnish::{Error, Joints, Pose, Robot};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use proptest::prelude::*;

/// Pose distance: translation [m] and rotation angle [rad].
fn pose_error(a: &Pose, b: &Pose) -> (f64, f64) {
    // 2 atan2(|v|, |w|) of the relative quaternion: exact near zero, unlike 2 acos(w), which
    // cannot resolve angles below about 1e-8 rad.
    let d = a.rotation.inverse() * b.rotation;
    let q = d.quaternion();
    (
        (a.translation.vector - b.translation.vector).norm(),
        2.0 * q.imag().norm().atan2(q.w.abs()),
    )
}

/// A deterministic uniform sampler (xorshift64*), so that failures reproduce.
struct Sampler(u64);
impl Sampler {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn joints(&mut self, robot: &Robot) -> Joints {
        let mut q = Joints::zeros();
        for (i, l) in robot.limits().iter().enumerate() {
            q[i] = l.min + (l.max - l.min) * self.next();
        }
        q
    }
}

/// Number of random configurations per campaign: 1e5 by default (the issue's floor), more with
/// BURNISH_IK_SAMPLES.
fn campaign_size() -> usize {
    std::env::var("BURNISH_IK_SAMPLES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(100_000)
}

#[test]
fn paper_eq9_forward_kinematics() {
    let robot = Robot::irb120();
    let q = Joints::from([PI / 6.0, PI / 3.0, PI / 4.0, PI / 2.0, PI / 3.0, PI / 4.0]);
    let t = robot.forward(&q).to_homogeneous();
    // The paper's Eq. 9, to its four decimals, with a_z = -0.4830 (paper-notes.md item 1: the printed
    // +0.4830 does not make a rotation matrix).
    #[rustfmt::skip]
    let eq9 = [
        [0.5520, 0.6310, -0.5451, 154.1186],
        [0.7269, -0.0439, 0.6853, 160.9804],
        [0.4085, -0.7745, -0.4830, 80.3997],
    ];
    for r in 0..3 {
        for c in 0..4 {
            let value = if c == 3 { t[(r, c)] * 1e3 } else { t[(r, c)] };
            assert!(
                (value - eq9[r][c]).abs() <= 0.5e-4 + 1e-12,
                "T[{r}][{c}] = {value:.6}, paper {}",
                eq9[r][c]
            );
        }
    }
}

#[test]
fn home_pose_is_374_0_630_mm_with_tool_axis_along_base_x() {
    let robot = Robot::irb120();
    let t = robot.forward(&Joints::zeros());
    assert!((t.translation.vector - Vec3::new(0.374, 0.0, 0.630)).norm() < 1e-12);
    let z = t.rotation * Vec3::z();
    assert!((z - Vec3::x()).norm() < 1e-12);
    // ABB tool0 at home: quaternion [0.707107, 0, 0.707107, 0] (irb120.md section 1.2).
    let q = t.rotation.quaternion();
    let s = std::f64::consts::FRAC_1_SQRT_2;
    assert!(
        (q.w - s).abs() < 1e-12
            && q.i.abs() < 1e-12
            && (q.j - s).abs() < 1e-12
            && q.k.abs() < 1e-12
    );
}

#[test]
fn fig3_round_trip_recovers_the_paper_example() {
    let robot = Robot::irb120();
    let q = Joints::from([PI / 6.0, PI / 3.0, PI / 4.0, PI / 2.0, PI / 3.0, PI / 4.0]);
    let solutions = robot.inverse(&robot.forward(&q));
    // The paper's Fig. 3 prints (29.9998, 59.9993, 45.0002, 89.9995, 59.9974, 45.0402) deg; the analytic
    // solution is exact.
    let found = solutions
        .iter()
        .map(|s| (s - q).amax())
        .fold(f64::INFINITY, f64::min);
    assert!(found < 1e-12, "closest solution differs by {found:e} rad");
    // Its wrist twin (q4 - pi, -q5, q6 - pi) is also in range.
    assert!(solutions.len() >= 2);
}

#[test]
fn table2_rows_are_among_the_solutions_of_their_own_poses() {
    let robot = Robot::irb120();
    // The paper's Table 2 (deg), used as an IK check only (paper-notes.md item 7).
    let rows = [
        [52.7652, 21.8561, 18.1634, -116.0455, 62.3940, -10.7425],
        [60.7978, 29.3186, 6.4654, -106.6156, 65.5352, -18.9757],
        [84.7266, 6.5544, 34.0268, -93.3423, 85.9207, -22.0362],
        [59.7385, -9.7148, 49.1090, -112.4336, 68.9605, -15.9549],
        [52.7652, 19.2235, 15.5904, -113.4557, 60.2128, -16.1320],
    ];
    for row in rows {
        let q = Joints::from(row.map(f64::to_radians));
        let pose = robot.forward(&q);
        let solutions = robot.inverse(&pose);
        let d = solutions
            .iter()
            .map(|s| (s - q).amax())
            .fold(f64::INFINITY, f64::min);
        assert!(d < 1e-10, "row {row:?}: closest solution {d:e} rad away");
        // The paper's rows put the tool axis roughly along base +x.
        let z = pose.rotation * Vec3::z();
        assert!(z.x > 0.9, "row {row:?}: tool axis {z:?}");
    }
}

/// The identities over a random campaign: FK of every solution gives the pose back, and the
/// generating configuration is among the solutions (seeded: exactly; unseeded: modulo a turn on the
/// multi-turn joint 6).
#[test]
fn every_solution_maps_back_and_the_generating_q_is_found() {
    let robot = Robot::irb120();
    let mut rng = Sampler(0x5EED_1234_ABCD_0001);
    let n = campaign_size();
    let (mut worst_p, mut worst_r, mut worst_q) = (0.0f64, 0.0f64, 0.0f64);
    let mut counts = [0usize; 9];
    for _ in 0..n {
        let q = rng.joints(&robot);
        let pose = robot.forward(&q);
        for seeded in [true, false] {
            let solutions = if seeded {
                robot.inverse_seeded(&pose, &q)
            } else {
                robot.inverse(&pose)
            };
            let mut best = f64::INFINITY;
            for s in solutions.iter() {
                robot.check_ranges(s).expect("solution in range");
                let (ep, er) = pose_error(&robot.forward(s), &pose);
                worst_p = worst_p.max(ep);
                worst_r = worst_r.max(er);
                let mut d = s - q;
                if !seeded {
                    d[5] = burnish::math::wrap_pi(d[5]);
                }
                best = best.min(d.amax());
            }
            assert!(
                best < 1e-7,
                "q = {:?} (seeded: {seeded}): closest of {} solutions is {best:e} rad away",
                q.as_slice(),
                solutions.len()
            );
            worst_q = worst_q.max(best);
            if seeded {
                counts[solutions.len()] += 1;
            }
        }
    }
    assert!(worst_p < 1e-9, "worst position error {worst_p:e} m");
    assert!(worst_r < 1e-9, "worst rotation error {worst_r:e} rad");
    // Every pose has at least the generating solution; most have several branches in range.
    assert_eq!(counts[0], 0);
    assert!(counts[8] > n / 10, "solution counts {counts:?}");
    eprintln!(
        "{n} configurations: worst FK error {worst_p:.2e} m / {worst_r:.2e} rad, worst q recovery {worst_q:.2e} rad, counts {counts:?}"
    );
}

#[test]
fn multi_turn_joint_takes_the_representative_nearest_the_seed() {
    let robot = Robot::irb120();
    let q = Joints::from([0.2, 0.1, -0.3, 0.5, 0.7, 350f64.to_radians()]);
    let pose = robot.forward(&q);
    let seeded = robot.inverse_seeded(&pose, &q);
    assert!(seeded.iter().any(|s| (s - q).amax() < 1e-10));
    let unseeded = robot.inverse(&pose);
    // Without a seed joint 6 is the value nearest 0: 350 deg - 360 deg = -10 deg.
    assert!(
        unseeded
            .iter()
            .any(|s| (s[5] - (-10f64).to_radians()).abs() < 1e-10)
    );
    // No two solutions differ only by a turn of joint 6: one representative per branch.
    assert!(unseeded.len() <= 8 && seeded.len() == unseeded.len());
}

#[test]
fn wrist_singularity_keeps_q4_from_the_seed() {
    let robot = Robot::irb120();
    // Home pose: q5 = 0, axes 4 and 6 aligned; only q4 + q6 is defined.
    let pose = robot.forward(&Joints::zeros());
    let solutions = robot.inverse(&pose);
    assert!(!solutions.is_empty());
    for s in solutions.iter() {
        let (ep, er) = pose_error(&robot.forward(s), &pose);
        assert!(ep < 1e-12 && er < 1e-12);
    }
    // Without a seed q4 = 0 and q6 takes the rest.
    assert!(solutions.iter().any(|s| s.amax() < 1e-12));
    // With a seed q4 = 0.7 is kept and q6 = -0.7 compensates.
    let seed = Joints::from([0.0, 0.0, 0.0, 0.7, 0.0, 0.0]);
    let seeded = robot.inverse_seeded(&pose, &seed);
    let hit = seeded
        .iter()
        .find(|s| (s[3] - 0.7).abs() < 1e-12)
        .expect("a solution keeping q4 from the seed");
    assert!((hit[5] + 0.7).abs() < 1e-9, "q6 = {}", hit[5]);
    for s in seeded.iter() {
        let (ep, er) = pose_error(&robot.forward(s), &pose);
        assert!(ep < 1e-12 && er < 1e-12);
    }
}

#[test]
fn near_wrist_singularity_stays_exact() {
    let robot = Robot::irb120();
    for q5 in [1e-4, 1e-6, 1e-8, 1e-9, 1e-11, 0.0, -1e-7] {
        let q = Joints::from([0.3, 0.2, -0.1, 0.4, q5, -0.6]);
        let pose = robot.forward(&q);
        let solutions = robot.inverse_seeded(&pose, &q);
        assert!(!solutions.is_empty(), "q5 = {q5}");
        for s in solutions.iter() {
            let (ep, er) = pose_error(&robot.forward(s), &pose);
            assert!(
                ep < 1e-9 && er < 1e-9,
                "q5 = {q5}: error {ep:e} m {er:e} rad"
            );
        }
        // The generating configuration, up to the q4/q6 trade-off the singularity allows.
        let d = solutions
            .iter()
            .map(|s| {
                let mut d = s - q;
                let sum = d[3] + d[5];
                d[3] = 0.0;
                d[5] = sum;
                d.amax()
            })
            .fold(f64::INFINITY, f64::min);
        assert!(d < 1e-6, "q5 = {q5}: {d:e}");
    }
}

#[test]
fn elbow_singularity_stretched_arm() {
    let robot = Robot::irb120();
    // Arm stretched: axis 2 to wrist centre at its maximum distance. For the IRB120 that is
    // q3 = atan2(70, 302) - 90 deg... find it numerically from the wrist-centre distance.
    let wrist_distance = |q3: f64| {
        let q = Joints::from([0.0, 0.0, q3, 0.0, 0.0, 0.0]);
        let f = robot.forward_flange(&q);
        let centre = f.translation.vector - f.rotation * Vec3::z() * 0.072;
        (centre - Vec3::new(0.0, 0.0, 0.29)).norm()
    };
    let (mut lo, mut hi) = (-1.0f64, 1.0f64);
    for _ in 0..200 {
        let (m1, m2) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
        if wrist_distance(m1) < wrist_distance(m2) {
            lo = m1;
        } else {
            hi = m2;
        }
    }
    let q3 = 0.5 * (lo + hi);
    for dq in [0.0, 1e-9, -1e-9, 1e-6, -1e-6] {
        let q = Joints::from([0.4, -0.3, q3 + dq, 0.2, 0.9, 0.1]);
        let pose = robot.forward(&q);
        let solutions = robot.inverse_seeded(&pose, &q);
        assert!(!solutions.is_empty(), "dq = {dq}");
        for s in solutions.iter() {
            let (ep, er) = pose_error(&robot.forward(s), &pose);
            assert!(
                ep < 1e-9 && er < 1e-9,
                "dq = {dq}: error {ep:e} m {er:e} rad"
            );
        }
        let d = solutions
            .iter()
            .map(|s| (s - q).amax())
            .fold(f64::INFINITY, f64::min);
        // At the elbow singularity the two elbow roots merge; q3 is recovered to about sqrt(eps).
        assert!(d < 1e-4, "dq = {dq}: closest {d:e}");
    }
    // A pose beyond reach has no solution and says why.
    let far = Isometry3::from_parts(
        Translation3::new(0.9, 0.0, 0.3),
        robot.forward(&Joints::zeros()).rotation,
    );
    let none = robot.inverse(&far);
    assert!(none.is_empty());
    let why = none.why_none().expect("a reason").to_string();
    assert!(why.contains("reachable"), "{why}");
}

#[test]
fn shoulder_singularity_wrist_centre_on_axis_1() {
    let robot = Robot::irb120();
    // Put the wrist centre on the base z axis: flange pointing down (tool z = -base z) above the
    // origin, wrist centre 72 mm above the flange.
    let down = UnitQuaternion::from_axis_angle(&Vec3::y_axis(), PI);
    let pose = Isometry3::from_parts(Translation3::new(0.0, 0.0, 0.55), down);
    let solutions = robot.inverse(&pose);
    assert!(!solutions.is_empty(), "{:?}", solutions.why_none());
    for s in solutions.iter() {
        let (ep, er) = pose_error(&robot.forward(s), &pose);
        assert!(ep < 1e-9 && er < 1e-9);
        assert!(s[0].abs() < 1e-12, "q1 takes the seed (0), got {}", s[0]);
    }
    let seed = Joints::from([0.5, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let seeded = robot.inverse_seeded(&pose, &seed);
    assert!(!seeded.is_empty());
    for s in seeded.iter() {
        assert!((s[0] - 0.5).abs() < 1e-12);
        let (ep, er) = pose_error(&robot.forward(s), &pose);
        assert!(ep < 1e-9 && er < 1e-9);
    }
    // Near it (wrist centre 1 um off the axis) everything is still exact.
    let near = Isometry3::from_parts(Translation3::new(1e-6, 0.0, 0.55), down);
    for s in robot.inverse(&near).iter() {
        let (ep, er) = pose_error(&robot.forward(s), &near);
        assert!(ep < 1e-9 && er < 1e-9);
    }
}

#[test]
fn unreachable_and_non_finite_poses_give_no_solution_and_a_reason() {
    let robot = Robot::irb120();
    let nan = Isometry3::from_parts(
        Translation3::new(f64::NAN, 0.0, 0.0),
        UnitQuaternion::identity(),
    );
    let r = robot.inverse(&nan);
    assert!(r.is_empty());
    assert_eq!(r.why_none(), Some(burnish::NoSolution::NonFinite));
    // Reachable geometrically but only with joint 3 beyond its +70 deg limit: wrist centre close to
    // the shoulder.
    let pose = Isometry3::from_parts(
        Translation3::new(0.12, 0.0, 0.35),
        robot.forward(&Joints::zeros()).rotation,
    );
    let r = robot.inverse(&pose);
    if r.is_empty() {
        let why = r.why_none().unwrap().to_string();
        assert!(!why.is_empty());
    }
}

#[test]
fn poses_far_beyond_reach_have_no_solution_on_every_preset() {
    // Above about 1e154 m the squares in the shoulder equation overflowed; the analytic solvers
    // then returned "solutions" whose FK was near the robot (ur5e: 144 of them for one pose).
    for name in Robot::preset_names() {
        let robot = Robot::preset(name).unwrap();
        let rot = robot
            .forward(&Joints::from([0.1, 0.2, 0.3, 0.4, 0.5, 0.6]))
            .rotation;
        for x in [1e3, 1e10, 1e155, 1e200, 1e300, f64::MAX] {
            for t in [
                Translation3::new(x, 0.0, 0.0),
                Translation3::new(0.0, -x, 0.3),
                Translation3::new(0.0, 0.0, x),
            ] {
                let r = robot.inverse(&Isometry3::from_parts(t, rot));
                assert!(r.is_empty(), "{name}: {} solutions at {t:?}", r.len());
                let why = r.why_none().unwrap();
                assert!(
                    matches!(
                        why,
                        burnish::NoSolution::OutOfReach { .. }
                            | burnish::NoSolution::LateralOffset { .. }
                            | burnish::NoSolution::NotConverged { .. }
                    ),
                    "{name}: {why:?}"
                );
                // The message stays short: no three-hundred-digit millimetres.
                assert!(why.to_string().len() < 120, "{name}: {why}");
            }
        }
    }
}

#[test]
fn other_limits_change_the_in_range_solutions_and_are_checked() {
    let robot = Robot::irb120();
    let q = Joints::from([0.3, 0.4, -0.2, 1.0, 0.7, -0.5]);
    let pose = robot.forward(&q);
    let all = robot.inverse(&pose);
    // Joint 1 limited to [0, +165 deg]: the branches with joint 1 turned by pi leave.
    let mut limits = *robot.limits();
    limits[0].min = 0.0;
    let narrow = robot.with_limits(limits).unwrap();
    assert_eq!(narrow.limits()[0].min, 0.0);
    assert_eq!(narrow.forward(&q), robot.forward(&q));
    assert_eq!(narrow.flange_from_tool(), robot.flange_from_tool());
    let kept = narrow.inverse(&pose);
    assert!(
        !kept.is_empty() && kept.len() < all.len(),
        "{} of {}",
        kept.len(),
        all.len()
    );
    assert!(
        kept.iter()
            .all(|s| s[0] >= 0.0 && all.iter().any(|a| (a - s).amax() < 1e-12))
    );
    assert!(kept.iter().any(|s| (s - q).amax() < 1e-9));
    // A bad limit is named with its joint.
    limits[2].max_speed = f64::NAN;
    let err = robot.with_limits(limits).unwrap_err().to_string();
    assert!(
        err.contains('3') && err.to_lowercase().contains("speed"),
        "{err}"
    );
}

/// Another robot of the same structure, as a standard-DH table (ARTE's IRB120 table, irb120.md
/// section 1.1): it must give the same FK as the MDH preset and an IK derived from its own table.
const IRB120_DH: &str = include_str!("../robots/irb120-dh.toml");

#[test]
fn standard_dh_table_gives_the_same_robot() {
    let mdh = Robot::irb120();
    let dh = Robot::from_toml_str(IRB120_DH).unwrap();
    let mut rng = Sampler(42);
    for _ in 0..2000 {
        let q = rng.joints(&mdh);
        let (ep, er) = pose_error(&mdh.forward(&q), &dh.forward(&q));
        assert!(
            ep < 1e-12 && er < 1e-12,
            "DH and MDH disagree at {:?}",
            q.as_slice()
        );
        let pose = dh.forward(&q);
        let sols = dh.inverse_seeded(&pose, &q);
        assert!(sols.iter().any(|s| (s - q).amax() < 1e-7));
        for s in sols.iter() {
            let (ep, er) = pose_error(&dh.forward(s), &pose);
            assert!(ep < 1e-9 && er < 1e-9);
        }
    }
}

/// A robot whose wrist axes are not mutually orthogonal (60 deg twists) and which has a shoulder
/// offset: exercises the general subproblem-2 path and the lateral-offset q1 equation.
const OBLIQUE: &str = r#"
name = "oblique wrist, shoulder offset"
convention = "mdh"
[[joint]]
alpha_deg = 0.0
a_mm = 0.0
d_mm = 400.0
min_deg = -180.0
max_deg = 180.0
max_speed_deg_s = 200.0
[[joint]]
alpha_deg = -90.0
a_mm = 150.0
d_mm = 80.0
min_deg = -180.0
max_deg = 180.0
max_speed_deg_s = 200.0
[[joint]]
alpha_deg = 0.0
a_mm = 500.0
d_mm = 0.0
min_deg = -180.0
max_deg = 180.0
max_speed_deg_s = 200.0
[[joint]]
alpha_deg = -90.0
a_mm = 100.0
d_mm = 450.0
min_deg = -180.0
max_deg = 180.0
max_speed_deg_s = 300.0
[[joint]]
alpha_deg = 60.0
a_mm = 0.0
d_mm = 0.0
min_deg = -180.0
max_deg = 180.0
max_speed_deg_s = 300.0
[[joint]]
alpha_deg = -60.0
a_mm = 0.0
d_mm = 100.0
min_deg = -180.0
max_deg = 180.0
max_speed_deg_s = 300.0
[tool]
xyz_mm = [10.0, -20.0, 150.0]
rpy_deg = [10.0, 20.0, 30.0]
"#;

#[test]
fn oblique_wrist_and_shoulder_offset_are_solved_from_the_table() {
    let robot = Robot::from_toml_str(OBLIQUE).unwrap();
    let mut rng = Sampler(7);
    let mut total = 0;
    for _ in 0..20_000 {
        let q = rng.joints(&robot);
        let pose = robot.forward(&q);
        let sols = robot.inverse_seeded(&pose, &q);
        total += sols.len();
        assert!(
            sols.iter().any(|s| (s - q).amax() < 1e-7),
            "q = {:?} not found among {} solutions",
            q.as_slice(),
            sols.len()
        );
        for s in sols.iter() {
            let (ep, er) = pose_error(&robot.forward(s), &pose);
            assert!(ep < 1e-9 && er < 1e-9);
        }
    }
    assert!(total > 20_000 * 3, "only {total} solutions in all");
}

#[test]
fn other_structures_get_the_numeric_solver_with_the_reason() {
    use burnish::kinematics::SolverKind;
    // Axes 2 and 3 not parallel (alpha_2 = 30 deg): neither analytic class applies.
    let bad = OBLIQUE.replacen(
        "alpha_deg = 0.0\na_mm = 500.0",
        "alpha_deg = 30.0\na_mm = 500.0",
        1,
    );
    let robot = Robot::from_toml_str(&bad).unwrap();
    let d = robot.ik_detection();
    assert_eq!(d.solver, SolverKind::Numeric);
    let reason = d.not_opw.as_deref().unwrap();
    assert!(reason.contains("axes 2 and 3"), "{reason}");
    assert!(d.not_ur.as_deref().unwrap().contains("axes 2 and 3"));
    // Wrist not spherical: an offset between axes 5 and 6.
    let bad = OBLIQUE.replacen(
        "alpha_deg = -60.0\na_mm = 0.0",
        "alpha_deg = -60.0\na_mm = 25.0",
        1,
    );
    let robot = Robot::from_toml_str(&bad).unwrap();
    let reason = robot.ik_detection().not_opw.clone().unwrap();
    assert!(reason.contains("spherical"), "{reason}");
    // The analytic solver can still be asked for, and then says why it cannot be had.
    match robot.with_ik(Some(SolverKind::Opw), Default::default()) {
        Err(Error::Structure { reason }) => assert!(reason.contains("spherical"), "{reason}"),
        other => panic!("expected a structure error, got {other:?}"),
    }
    // The numeric solver solves it.
    let mut rng = Sampler(3);
    for _ in 0..200 {
        let q = rng.joints(&robot);
        let pose = robot.forward(&q);
        let sols = robot.inverse_seeded(&pose, &q);
        assert!(sols.iter().any(|s| (s - q).amax() < 1e-7));
        for s in sols.iter() {
            let (ep, er) = pose_error(&robot.forward(s), &pose);
            assert!(ep <= 1e-10 && er <= 1e-10);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// Property form of the round trip, shrinking to a minimal failing configuration if one exists.
    #[test]
    fn prop_ik_of_fk_contains_q(
        q1 in -2.87979f64..2.87979, q2 in -1.91986f64..1.91986, q3 in -1.91986f64..1.22173,
        q4 in -2.79253f64..2.79253, q5 in -2.094395f64..2.094395, q6 in -6.98132f64..6.98132,
    ) {
        let robot = Robot::irb120();
        let q = Joints::from([q1, q2, q3, q4, q5, q6]);
        let pose = robot.forward(&q);
        let sols = robot.inverse_seeded(&pose, &q);
        prop_assert!(sols.iter().any(|s| (s - q).amax() < 1e-7));
        for s in sols.iter() {
            let (ep, er) = pose_error(&robot.forward(s), &pose);
            prop_assert!(ep < 1e-9 && er < 1e-9);
        }
    }
}

/// Issue 9, D23: without a seed every in-range representative of a multi-turn joint comes back.
#[test]
fn inverse_all_returns_every_representative_of_multi_turn_joints() {
    use std::f64::consts::TAU;
    let robot = Robot::irb120();
    // The reproduction of D23: q6 = 6.5 rad (range +-400 deg).
    let q = Joints::from([0.5, 1.0, 0.8, 1.6, 1.0, 6.5]);
    let pose = robot.forward(&q);
    let mut all = Vec::new();
    robot.inverse_all(&pose, None, &mut all).unwrap();
    assert!(all.iter().any(|s| (s - q).amax() < 1e-9), "6.5 missing");
    let mut q2 = q;
    q2[5] -= TAU;
    assert!(
        all.iter().any(|s| (s - q2).amax() < 1e-9),
        "6.5 - 2 pi missing"
    );
    // Every member is in range and maps back; every branch's representatives are all there.
    let lim = robot.limits()[5];
    for s in &all {
        robot.check_ranges(s).unwrap();
        let (ep, er) = pose_error(&robot.forward(s), &pose);
        assert!(ep < 1e-9 && er < 1e-9);
    }
    for b in robot.inverse(&pose).iter() {
        let mut k = ((lim.min - b[5]) / TAU).ceil();
        while b[5] + k * TAU <= lim.max {
            let mut r = *b;
            r[5] += k * TAU;
            assert!(all.iter().any(|s| (s - r).amax() < 1e-12));
            k += 1.0;
        }
    }
    // The campaign of D23: every random in-range configuration is among the solutions of its pose.
    let mut rng = Sampler(0xD23);
    for _ in 0..20_000 {
        let q = rng.joints(&robot);
        robot
            .inverse_all(&robot.forward(&q), None, &mut all)
            .unwrap();
        assert!(
            all.iter().any(|s| (s - q).amax() < 1e-7),
            "{:?}",
            q.as_slice()
        );
    }
}
