//! Jerk-limited path timing: COPP's benchmark setting (random 6-joint cubic splines through 50
//! waypoints, v = 1 rad/s, a = 5 rad/s², j = 50 rad/s³ for every joint, about 40 s), the penalty over
//! the second-order optimum, the certificate and an independent finite-difference check of the jerk,
//! short rest-to-rest moves (their larger penalty reported), end speeds, bad input.
//!
//! `cargo test --release -p burnish --test topp_jerk -- --nocapture` prints the penalties.

use burnish::timing::TimeScaling;
use burnish::timing::joint_path::{CubicSplinePath, EndCondition, JointPath, ScaledPath};
use burnish::timing::topp::{LimitKind, Limits, Options, Solution, time_optimal};
use burnish::{Joints, Real, State};

/// The bound on the jerk penalty on COPP-like long paths [-].
const LONG_PATH_PENALTY_MAX: Real = 0.015;

/// xorshift64 from a seed, uniform in [0, 1).
struct Stream(u64);

impl Stream {
    fn uniform(&mut self) -> Real {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as Real / (1u64 << 53) as Real
    }
}

/// A random spline through `n` waypoints, each joint uniform in [-amp, amp], at s = 0, 1, ..., n - 1.
fn random_path(seed: u64, n: usize, amp: Real) -> CubicSplinePath {
    let mut r = Stream(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
    let s: Vec<Real> = (0..n).map(|i| i as Real).collect();
    let q: Vec<Joints> = (0..n)
        .map(|_| Joints::from_fn(|_, _| amp * (2.0 * r.uniform() - 1.0)))
        .collect();
    CubicSplinePath::new(&s, &q, EndCondition::NotAKnot, EndCondition::NotAKnot).unwrap()
}

fn copp_limits() -> Limits {
    Limits::new(Joints::repeat(1.0))
        .with_accel(Joints::repeat(5.0))
        .with_jerk(Joints::repeat(50.0))
}

/// The jerk from finite differences of the exact acceleration samples, against the scaling's own
/// jerk, every `period` (away from grid points, where the jerk may jump), and its largest ratio to
/// the limit.
fn check_jerk_by_differences(path: &dyn JointPath, sol: &Solution, limit: Real) -> Real {
    let motion = ScaledPath {
        path,
        scaling: sol.scaling.as_ref(),
    };
    let h = 1e-6;
    let mut worst: Real = 0.0;
    let (mut a, mut b, mut c) = (State::default(), State::default(), State::default());
    let grid = sol.scaling.grid_times();
    let mut t = 2.0 * h;
    while t < sol.duration() - 2.0 * h {
        let near_grid = grid
            .binary_search_by(|g| g.total_cmp(&t))
            .unwrap_or_else(|i| i);
        let close = [near_grid.saturating_sub(1), near_grid.min(grid.len() - 1)]
            .iter()
            .any(|&i| (grid[i] - t).abs() < 4.0 * h);
        if !close {
            motion.state(t - h, &mut a);
            motion.state(t, &mut b);
            motion.state(t + h, &mut c);
            let fd = (c.qdd - a.qdd) / (2.0 * h);
            let scale = 1.0 + b.qddd.amax();
            assert!(
                (fd - b.qddd).amax() < 1e-4 * scale,
                "t = {t}: jerk {} by differences vs {}",
                fd,
                b.qddd
            );
            worst = worst.max(fd.amax() / limit);
        }
        t += 7.3e-3;
    }
    worst
}

#[test]
fn copp_benchmark_setting_penalty_is_under_one_and_a_half_percent() {
    let mut penalties = Vec::new();
    // Seeds 7 and 8 once stalled the interior-point method's dual residual.
    for seed in 1..=10 {
        let path = random_path(seed, 50, 0.5);
        let start = std::time::Instant::now();
        let sol = time_optimal(&path, None, &copp_limits(), &Options::default()).unwrap();
        let elapsed = start.elapsed();
        let penalty = sol.jerk_penalty().unwrap();
        let jerk = sol.certificate.extreme(LimitKind::Jerk).unwrap();
        let fd = check_jerk_by_differences(&path, &sol, 50.0);
        println!(
            "seed {seed}: {:.4} s with jerk limits ({} grid points), second-order optimum {:.4} s: penalty {:.3} %; worst jerk {:.9} of its limit (differences {:.6}); {:.0} ms",
            sol.duration(),
            sol.gridpoints,
            sol.second_order_duration.unwrap(),
            penalty * 100.0,
            jerk.ratio,
            fd,
            elapsed.as_secs_f64() * 1e3
        );
        assert!(sol.certificate.holds(), "{:?}", sol.certificate);
        assert!(
            penalty > 0.0 && penalty <= LONG_PATH_PENALTY_MAX,
            "seed {seed}: {penalty}"
        );
        assert!((30.0..50.0).contains(&sol.duration()));
        assert!(fd < 1.0 + 1e-4);
        penalties.push(penalty);
    }
    let mean = penalties.iter().sum::<Real>() / penalties.len() as Real;
    println!("mean penalty {:.3} %", mean * 100.0);
}

#[test]
fn short_rest_to_rest_moves_report_their_larger_penalty() {
    // Two and three waypoints, small motions: the jerk ramps take a large share of the time.
    for (n, amp) in [(2, 0.3), (3, 0.5), (4, 1.0)] {
        let path = random_path(7, n, amp);
        let sol = time_optimal(&path, None, &copp_limits(), &Options::default()).unwrap();
        let penalty = sol.jerk_penalty().unwrap();
        println!(
            "{n} waypoints, amplitude {amp} rad: {:.4} s, second order {:.4} s, penalty {:.2} %",
            sol.duration(),
            sol.second_order_duration.unwrap(),
            penalty * 100.0
        );
        assert!(sol.certificate.holds(), "{:?}", sol.certificate);
        assert!(penalty > 0.0);
        check_jerk_by_differences(&path, &sol, 50.0);
        // Rest to rest with zero path acceleration at both ends.
        let (a, b) = (sol.scaling.at(0.0), sol.scaling.at(sol.duration()));
        assert!(a.sd == 0.0 && a.sdd == 0.0 && b.sd.abs() < 1e-12 && b.sdd.abs() < 1e-9);
    }
}

#[test]
fn jerk_limits_with_end_speeds() {
    let path = random_path(3, 8, 0.5);
    let options = Options {
        sd_start: 0.05,
        sd_end: 0.1,
        ..Options::default()
    };
    let sol = time_optimal(&path, None, &copp_limits(), &options).unwrap();
    assert!(sol.certificate.holds());
    let (a, b) = (sol.scaling.at(0.0), sol.scaling.at(sol.duration()));
    assert!((a.sd - 0.05).abs() < 1e-9 && (b.sd - 0.1).abs() < 1e-9);
    check_jerk_by_differences(&path, &sol, 50.0);
}

#[test]
fn jerk_limits_need_acceleration_limits_and_enough_grid() {
    let path = random_path(3, 8, 0.5);
    let limits = Limits::new(Joints::repeat(1.0)).with_jerk(Joints::repeat(50.0));
    let e = time_optimal(&path, None, &limits, &Options::default()).unwrap_err();
    assert!(e.to_string().contains("qdd_max"), "{e}");
    let options = Options {
        gridpoints: Some(4),
        ..Options::default()
    };
    let e = time_optimal(&path, None, &copp_limits(), &options).unwrap_err();
    assert!(e.to_string().contains("gridpoints"), "{e}");
}

#[test]
fn jerk_limits_with_a_binding_torque_limit_and_a_tcp_cap() {
    // The IRB120's joint 1 carries no gravity: a low torque limit there binds through the dynamics.
    let robot = burnish::Robot::irb120();
    let path = random_path(11, 12, 0.4);
    let base = copp_limits().with_tcp_speed(0.5);
    let free = time_optimal(&path, Some(&robot), &base, &Options::default()).unwrap();
    let limits = base.with_torque(Joints::new(0.3, 1e3, 1e3, 1e3, 1e3, 1e3));
    let sol = time_optimal(&path, Some(&robot), &limits, &Options::default()).unwrap();
    println!(
        "torque-limited: {:.4} s (without the torque limit {:.4} s), second order {:.4} s, penalty {:.2} %",
        sol.duration(),
        free.duration(),
        sol.second_order_duration.unwrap(),
        sol.jerk_penalty().unwrap() * 100.0
    );
    assert!(sol.certificate.holds(), "{:?}", sol.certificate);
    // Every kind of limit binds somewhere, the torque on joint 1.
    for kind in [
        LimitKind::Velocity,
        LimitKind::Acceleration,
        LimitKind::Jerk,
        LimitKind::Torque,
        LimitKind::TcpSpeed,
    ] {
        let e = sol.certificate.extreme(kind).unwrap();
        assert!(e.ratio > 0.999, "{kind:?}: {e:?}");
    }
    assert_eq!(
        sol.certificate.extreme(LimitKind::Torque).unwrap().joint,
        Some(1)
    );
    assert!(sol.duration() > 1.1 * free.duration());
    assert!(sol.jerk_penalty().unwrap() > 0.0);
    assert!(check_jerk_by_differences(&path, &sol, 50.0) < 1.0 + 1e-4);
}

/// Two random cases that once ran out of rounds (found by the property test below, kept in its
/// regressions file too): a three-waypoint path whose second-order solve chased an excess of one ulp
/// between grid points for 40 rounds, and a two-waypoint path riding its velocity limit whose
/// jerk-limited programs kept finding new bulges for 24. Both are timed, certified, and no faster than
/// their second-order optimum.
#[test]
fn paths_that_once_ran_out_of_rounds_are_timed() {
    for (seed, n, amp, v, a, j) in [
        (
            355_604,
            3,
            0.05,
            2.942_345_687_930_383_3,
            2.557_250_892_624_729,
            5.0,
        ),
        (
            658_256,
            2,
            0.688_649_773_020_976,
            2.019_166_807_084_823,
            11.425_720_228_263_604,
            198.929_350_337_537_13,
        ),
    ] {
        let path = random_path(seed, n, amp);
        let second = Limits::new(Joints::repeat(v)).with_accel(Joints::repeat(a));
        let free = time_optimal(&path, None, &second, &Options::default()).unwrap();
        assert!(free.certificate.holds(), "{:?}", free.certificate);
        let limits = second.with_jerk(Joints::repeat(j));
        let sol = time_optimal(&path, None, &limits, &Options::default()).unwrap();
        assert!(sol.certificate.holds(), "{:?}", sol.certificate);
        assert!(sol.duration() >= free.duration() * (1.0 - 1e-9));
        assert!(check_jerk_by_differences(&path, &sol, j) < 1.0 + 1e-4);
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig { cases: 12, ..Default::default() })]

    /// On random paths and limits the jerk-limited timing is certified, its path acceleration is
    /// zero at both ends (rest to rest), and it is not faster than the second-order optimum.
    #[test]
    fn jerk_limited_timing_is_certified_and_not_faster_than_second_order(
        seed in 1u64..1_000_000,
        n in 2usize..12,
        amp in 0.05..1.5f64,
        v in 0.3..3.0f64,
        a in 1.0..20.0f64,
        j in 5.0..200.0f64,
    ) {
        let path = random_path(seed, n, amp);
        let limits = Limits::new(Joints::repeat(v))
            .with_accel(Joints::repeat(a))
            .with_jerk(Joints::repeat(j));
        let sol = time_optimal(&path, None, &limits, &Options::default()).unwrap();
        proptest::prop_assert!(sol.certificate.holds(), "{:?}", sol.certificate);
        proptest::prop_assert!(sol.jerk_penalty().unwrap() > -1e-3, "{:?}", sol.jerk_penalty());
        let worst = check_jerk_by_differences(&path, &sol, j);
        proptest::prop_assert!(worst < 1.0 + 1e-4, "{worst}");
        let (s, e) = (sol.scaling.at(0.0), sol.scaling.at(sol.duration()));
        proptest::prop_assert!(s.sdd == 0.0 && e.sdd.abs() < 1e-9 && e.sd.abs() < 1e-12);
    }
}

/// The waypoints of the Python package's TOPP tests: 9 nodes of a smooth 6-joint motion at
/// s = 0.5 i, q = 0.4 sin(0.7 i + j).
fn python_case(bc: EndCondition) -> CubicSplinePath {
    let s: Vec<Real> = (0..9).map(|i| 0.5 * i as Real).collect();
    let q: Vec<Joints> = (0..9)
        .map(|i| Joints::from_fn(|j, _| 0.4 * (0.7 * i as Real + j as Real).sin()))
        .collect();
    CubicSplinePath::new(&s, &q, bc, bc).unwrap()
}

#[test]
fn jerk_limits_hold_between_the_certificates_samples() {
    // Sampled every 0.0371 ms from 0.013 ms (off the certificate's and the solver's own sample
    // times), 27 times denser than the certificate: every limit holds there too (the velocity once
    // bulged over qd_max by 5e-6 between the 1 ms samples).
    let qd = Joints::from([1.0, 0.8, 1.0, 1.2, 1.0, 1.5]);
    let qdd = Joints::from([5.0, 4.0, 5.0, 6.0, 5.0, 8.0]);
    let qddd = qdd * 10.0;
    let limits = Limits::new(qd).with_accel(qdd).with_jerk(qddd);
    for bc in [
        EndCondition::NotAKnot,
        EndCondition::Clamped,
        EndCondition::Natural,
    ] {
        let path = python_case(bc);
        let options = Options {
            gridpoints: Some(400),
            ..Options::default()
        };
        let sol = time_optimal(&path, None, &limits, &options).unwrap();
        assert!(sol.certificate.holds(), "{bc:?}: {:?}", sol.certificate);
        let motion = ScaledPath {
            path: &path,
            scaling: sol.scaling.as_ref(),
        };
        let mut st = State::default();
        let mut worst: [Real; 3] = [0.0; 3];
        let mut t = 1.3e-5;
        while t <= sol.duration() {
            motion.state(t, &mut st);
            for (w, (v, lim)) in worst
                .iter_mut()
                .zip([(st.qd, qd), (st.qdd, qdd), (st.qddd, qddd)])
            {
                *w = w.max(v.abs().component_div(&lim).max());
            }
            t += 3.71e-5;
        }
        println!("{bc:?}: {:.4} s, worst ratios {worst:?}", sol.duration());
        for (w, what) in worst.iter().zip(["velocity", "acceleration", "jerk"]) {
            assert!(*w <= 1.0 + 1e-9, "{bc:?}: {what} at {w} of its limit");
        }
    }
}
