//! RAPID, ROS and CSV exports read back against the trajectory they came from.

use burnish::nodes::NodeOptions;
use burnish::reference::CartesianReference;
use burnish::trajectory::{State, Trajectory, sample};
use burnish::{Error, Joints, Robot};
use burnish_report::export::{
    ExtraColumns, RapidOptions, UrScriptOptions, check_rapid_identifier, parse_rapid,
    parse_urscript, rapid_module, ros_joint_trajectory, samples_csv, urscript_program,
};

fn reference(robot: &Robot) -> CartesianReference {
    let (helix, timing) = burnish::paper::default_helix(robot).unwrap();
    CartesianReference::new(robot, &helix, &timing, &NodeOptions::default(), 0.004).unwrap()
}

#[test]
fn rapid_module_reads_back_to_the_trajectory() {
    let robot = Robot::irb120();
    let traj = reference(&robot);
    let text = rapid_module(&robot, &traj, &RapidOptions::default()).unwrap();
    assert!(text.starts_with("MODULE BurnishPath\n") && text.trim_end().ends_with("ENDMODULE"));
    assert!(text.contains("PROC main()") && text.contains("ENDPROC"));
    let parsed = parse_rapid(&text).unwrap();
    // 30 s at 40 ms: 750 segments, 751 targets, one approach move plus one move per segment.
    assert_eq!(parsed.targets.len(), 751);
    assert_eq!(parsed.moves.len(), 751);
    let mut st = State::default();
    for (i, (name, q)) in parsed.targets.iter().enumerate() {
        assert!(name.len() <= 32);
        traj.at_time(0.04 * i as f64, &mut st);
        for j in 0..6 {
            assert!(
                (q[j] - st.q[j].to_degrees()).abs() < 1e-6,
                "target {i} joint {j}"
            );
        }
    }
    assert_eq!(parsed.moves[0].1, None);
    assert_eq!(parsed.moves[0].2, "fine");
    for (k, m) in parsed.moves.iter().enumerate().skip(1) {
        assert!((m.1.unwrap() - 0.04).abs() < 1e-9);
        assert_eq!(m.2, if k == 750 { "fine" } else { "z0" });
        assert_eq!(m.0, parsed.targets[k].0);
    }
    // Every line is a declaration, a move, a comment or a block keyword: the subset RAPID accepts here.
    for line in text.lines().map(str::trim).filter(|l| !l.is_empty()) {
        assert!(
            line.starts_with("CONST jointtarget ")
                || line.starts_with("MoveAbsJ ")
                || line.starts_with('!')
                || ["MODULE", "PROC", "ENDPROC", "ENDMODULE"]
                    .iter()
                    .any(|k| line.starts_with(k)),
            "{line}"
        );
    }
}

#[test]
fn rapid_refuses_bad_identifiers_and_out_of_range_targets() {
    let robot = Robot::irb120();
    let traj = reference(&robot);
    for bad in [
        "1abc",
        "has space",
        "ünïcode",
        "a_name_that_is_far_too_long_for_rapid_x",
    ] {
        assert!(
            check_rapid_identifier("export.rapid_module", bad).is_err(),
            "{bad}"
        );
        let o = RapidOptions {
            module: bad.into(),
            ..RapidOptions::default()
        };
        let e = rapid_module(&robot, &traj, &o).unwrap_err();
        assert!(e.to_string().contains("export.rapid_module"), "{e}");
    }
    // A robot whose joint 1 range excludes the path: the export refuses, naming the joint.
    let mut text = robot.to_toml_string();
    text = text.replacen("max_deg = 165.0", "max_deg = 40.0", 1);
    let narrow = Robot::from_toml_str(&text).unwrap();
    match rapid_module(&narrow, &traj, &RapidOptions::default()) {
        Err(Error::JointLimit { joint: 1, .. }) => {}
        other => panic!("expected a joint-1 limit error, got {other:?}"),
    }
}

/// A trajectory made from another: its end moved `trim` [s] earlier, and each state changed by
/// `change(t, end time, state)`.
struct Altered<T> {
    inner: T,
    trim: f64,
    change: fn(f64, f64, &mut State),
}

impl<T: Trajectory> Trajectory for Altered<T> {
    fn start_time(&self) -> f64 {
        self.inner.start_time()
    }
    fn end_time(&self) -> f64 {
        self.inner.end_time() - self.trim
    }
    fn at_time(&self, t: f64, out: &mut State) {
        self.inner.at_time(t, out);
        (self.change)(t, self.end_time(), out);
    }
}

/// A UR5e trajectory: the paper's helix timing on joint paths that the UR5e can reach (the IRB120's
/// helix lies outside it), the IRB120 reference's joint motion halved around a UR pose.
fn ur_trajectory() -> Altered<CartesianReference> {
    Altered {
        inner: reference(&Robot::irb120()),
        trim: 0.0,
        change: |_, _, out| {
            out.q = Joints::from([0.2, -1.4, 1.2, -1.2, -1.5, 0.3]) + out.q * 0.5;
            out.qd *= 0.5;
            out.qdd *= 0.5;
            out.qddd *= 0.5;
        },
    }
}

#[test]
fn urscript_program_reads_back_to_the_trajectory() {
    let robot = Robot::preset("ur5e").unwrap();
    let traj = ur_trajectory();
    let text = urscript_program(&robot, &traj, &UrScriptOptions::default()).unwrap();
    assert!(text.starts_with("def burnish_path():\n") && text.ends_with("  stopj(2.0)\nend\n"));
    let parsed = parse_urscript(&text).unwrap();
    assert_eq!(parsed.program, "burnish_path");
    assert!(parsed.stops);
    // 30 s at 8 ms: 3750 periods, 3751 samples: the first by movej, each further one by a servoj
    // that blocks for one period, so the servoj times add up to the trajectory's duration.
    assert_eq!(parsed.servoj.len(), 3750);
    let total: f64 = parsed.servoj.iter().map(|s| s.1).sum();
    assert!((total - traj.duration()).abs() < 1e-9, "{total}");
    let (q0, v) = parsed.approach.unwrap();
    assert!((v - 20f64.to_radians()).abs() < 1e-6);
    let mut st = State::default();
    traj.at_time(0.0, &mut st);
    assert!((Joints::from(q0) - st.q).amax() < 1e-7);
    for (k, (q, t, lookahead, gain)) in parsed.servoj.iter().enumerate() {
        traj.at_time(0.008 * (k + 1) as f64, &mut st);
        assert!((Joints::from(*q) - st.q).amax() < 1e-7, "sample {k}");
        assert!((t - 0.008).abs() < 1e-12 && (lookahead - 0.1).abs() < 1e-12 && *gain == 300.0);
    }
    // A duration that is no whole number of periods: the last servoj holds for the rest, in whole
    // 2 ms steps, so the program still lasts the trajectory's time to within a step.
    let cut = Altered {
        inner: ur_trajectory(),
        trim: 0.0031,
        change: |_, _, _| {},
    };
    let parsed =
        parse_urscript(&urscript_program(&robot, &cut, &UrScriptOptions::default()).unwrap())
            .unwrap();
    let last = parsed.servoj.last().unwrap();
    assert!((last.1 - 0.004).abs() < 1e-12, "{}", last.1);
    let total: f64 = parsed.servoj.iter().map(|s| s.1).sum();
    assert!((total - cut.duration()).abs() <= 0.001 + 1e-9, "{total}");
    cut.at_time(cut.end_time(), &mut st);
    assert!((Joints::from(last.0) - st.q).amax() < 1e-7);
    // The options as written.
    let o = UrScriptOptions {
        program: "polish_A".into(),
        period_s: 0.002,
        lookahead_s: 0.05,
        gain: 500.0,
        comment: "line one\nline two".into(),
        ..UrScriptOptions::default()
    };
    let text = urscript_program(&robot, &traj, &o).unwrap();
    let parsed = parse_urscript(&text).unwrap();
    assert_eq!(parsed.program, "polish_A");
    assert_eq!(parsed.servoj.len(), 15000);
    assert!(
        parsed
            .servoj
            .iter()
            .all(|s| s.1 == 0.002 && s.2 == 0.05 && s.3 == 500.0)
    );
    // The comment stays on one comment line.
    assert!(
        text.lines()
            .all(|l| !l.trim_start().starts_with("line two"))
    );
}

#[test]
fn urscript_refuses_bad_options_and_out_of_range_samples() {
    let robot = Robot::preset("ur5e").unwrap();
    let traj = ur_trajectory();
    let d = UrScriptOptions::default;
    for (o, key, words) in [
        (
            UrScriptOptions {
                program: "1st".into(),
                ..d()
            },
            "export.urscript_program",
            "not a URScript name",
        ),
        (
            UrScriptOptions {
                program: "has space".into(),
                ..d()
            },
            "export.urscript_program",
            "not a URScript name",
        ),
        (
            UrScriptOptions {
                period_s: 0.005,
                ..d()
            },
            "export.urscript_period_ms",
            "whole number of 2 ms control steps (2, 4, 8, ...), got 5",
        ),
        (
            UrScriptOptions {
                period_s: f64::NAN,
                ..d()
            },
            "export.urscript_period_ms",
            "got NaN",
        ),
        (
            UrScriptOptions {
                lookahead_s: 0.01,
                ..d()
            },
            "export.urscript_lookahead_ms",
            "[30, 200] ms, got 10",
        ),
        (
            UrScriptOptions {
                gain: 5000.0,
                ..d()
            },
            "export.urscript_gain",
            "[100, 2000], got 5000",
        ),
        (
            UrScriptOptions {
                approach_speed_rad_s: 0.0,
                ..d()
            },
            "export.urscript_approach_deg_s",
            "got 0",
        ),
    ] {
        let e = urscript_program(&robot, &traj, &o).unwrap_err().to_string();
        assert!(e.contains(key) && e.contains(words), "{e}");
    }
    // A sample beyond a joint's range: the UR5e's +-360 deg, left by a whole turn added to joint 1.
    let turned = Altered {
        inner: traj,
        trim: 0.0,
        change: |t, end, out| out.q[0] += 2.0 * std::f64::consts::TAU * t / end,
    };
    let e = urscript_program(&robot, &turned, &d()).unwrap_err();
    assert!(matches!(e, Error::JointLimit { .. }), "{e:?}");
    assert!(e.to_string().contains("joint 1"), "{e}");
}

#[test]
fn ros_json_and_csv_layouts() {
    let robot = Robot::irb120();
    let traj = reference(&robot);
    let s = sample(&traj, 0.5).unwrap();
    let names: [String; 6] = std::array::from_fn(|i| format!("joint_{}", i + 1));
    let v = ros_joint_trajectory(&s, &names, "base_link");
    assert_eq!(v["joint_names"][5], "joint_6");
    let pts = v["points"].as_array().unwrap();
    assert_eq!(pts.len(), s.len());
    assert_eq!(pts[3]["time_from_start"]["sec"], 1);
    assert_eq!(pts[3]["time_from_start"]["nanosec"], 500_000_000);
    assert_eq!(pts[0]["positions"].as_array().unwrap().len(), 6);
    assert!((pts[2]["velocities"][0].as_f64().unwrap() - s.qd[2][0]).abs() == 0.0);
    let tau: Vec<[f64; 6]> = (0..s.len()).map(|i| [i as f64; 6]).collect();
    let csv = samples_csv(
        &s,
        &[ExtraColumns {
            prefix: "tau",
            unit: "nm",
            values: &tau,
        }],
    );
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header[0], "t_s");
    assert_eq!(header[1], "q1_rad");
    assert_eq!(header[19], "qddd1_rad_s3");
    assert_eq!(header[25], "tau1_nm");
    assert_eq!(header.len(), 31);
    let row: Vec<f64> = lines
        .nth(1)
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    assert_eq!(row[25], 1.0);
    assert_eq!(Joints::from_column_slice(&row[1..7]), s.q[1]);
}
