//! RAPID, ROS and CSV exports read back against the trajectory they came from.

use burnish::nodes::NodeOptions;
use burnish::reference::CartesianReference;
use burnish::trajectory::{State, Trajectory, sample};
use burnish::{Error, Joints, Robot};
use burnish_report::export::{
    ExtraColumns, RapidOptions, check_rapid_identifier, parse_rapid, rapid_module,
    ros_joint_trajectory, samples_csv,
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
