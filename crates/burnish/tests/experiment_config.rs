//! The experiment file's robot, orientation and mesh-path keys, through the whole run: a preset
//! other than the IRB120, the tool on the surface normal with a lead angle, and the example panel's
//! mesh tool path with a free and a fixed spin.

use std::path::PathBuf;

use burnish::experiment::{Config, NoProgress, run};
use nalgebra::Vector3;

fn example(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(name)
}

#[test]
fn a_preset_robot_with_the_tool_on_the_normal_and_a_lead_angle() {
    let config = Config::parse(
        r#"
        [robot]
        preset = "ur5e"
        [path]
        type = "line"
        start_mm = [300.0, -100.0, 300.0]
        end_mm = [300.0, 100.0, 300.0]
        [timing]
        law = "tcp-speed"
        speed_mm_s = 20.0
        [tool_orientation]
        mode = "normal"
        lead_deg = 10.0
        "#,
        "test",
    )
    .unwrap();
    let plan = run(config, &NoProgress).unwrap();
    assert!(
        plan.setup.robot.name().contains("UR5e"),
        "{}",
        plan.setup.robot.name()
    );
    assert!(plan.violating_methods().is_empty());
    // The line's natural surface is the workpiece x-y plane (here the base's): the tool axis before
    // the lead points into it (-z), and the lead turns it by 10 deg about tool y.
    let into = -Vector3::z();
    for (i, node) in plan.nodes.iter().enumerate() {
        let fk = plan.setup.robot.forward(&node.joints.q);
        let pose = &node.cartesian.pose;
        assert!(
            (fk.translation.vector - pose.translation.vector).norm() < 1e-9,
            "node {i}: FK misses the pose"
        );
        assert!(fk.rotation.angle_to(&pose.rotation) < 1e-9, "node {i}");
        let axis = pose.rotation * Vector3::z();
        let angle = axis.angle(&into).to_degrees();
        assert!(
            (angle - 10.0).abs() < 1e-9,
            "node {i}: tool axis {angle} deg off the normal"
        );
        // x along the travel (+y), turned by the lead within the plane of travel and normal.
        let x = pose.rotation * Vector3::x();
        assert!(
            x.x.abs() < 1e-9,
            "node {i}: tool x leaves the plane of travel: {x}"
        );
    }
    // Energy needs drive data the UR5e preset does not have: said, not computed.
    let summary = serde_json::to_value(plan.summary()).unwrap();
    assert_eq!(
        summary["energy"]["computed"], false,
        "{}",
        summary["energy"]
    );
}

#[test]
fn the_example_panel_plans_with_a_free_spin_and_fails_with_a_fixed_one() {
    let config = Config::read(&example("panel.toml")).unwrap();
    let spacing = config.path.point_spacing_mm.unwrap() * 1e-3;
    let plan = run(config.clone(), &NoProgress).unwrap();
    let mesh = plan.setup.mesh.as_ref().expect("a mesh setup");
    assert_eq!(mesh.job.passes.len(), 3);
    assert!(mesh.spin.is_some(), "the spin is free");
    assert!(
        plan.violating_methods().is_empty(),
        "{:?}",
        plan.violating_methods()
    );
    // Nodes every point_spacing_mm along the whole tool path (the last step shorter).
    let length = plan.setup.path.length();
    assert_eq!(plan.nodes.len() - 1, (length / spacing).ceil() as usize);
    // The summary says what was planned.
    let summary = serde_json::to_value(plan.summary()).unwrap();
    assert!(
        summary["path"].to_string().contains("mesh"),
        "{}",
        summary["path"]
    );

    // With the spin fixed along the travel, joint 6 would have to turn back a whole turn.
    let mut fixed = config;
    fixed.tool.as_mut().unwrap().spin = burnish::toolpath::Spin::Fixed;
    let err = run(fixed, &NoProgress).unwrap_err().to_string();
    assert!(err.contains("joint 6"), "{err}");
}

#[test]
fn mesh_keys_are_checked_where_they_are_given() {
    for (text, key) in [
        (
            "[path]\ntype = \"mesh\"\nplanner = \"raster\"\n",
            "path.file",
        ),
        ("[tool]\nspin = \"free\"\n", "tool"),
        (
            "[path]\ntype = \"mesh\"\nfile = \"examples/panel.stl\"\n[tool_orientation]\nmode = \"normal\"\n",
            "tool_orientation",
        ),
        ("[tool_orientation]\nlead_deg = 5.0\n", "tool_orientation"),
        ("[robot]\npreset = \"irb9000\"\n", "robot"),
        (
            "[path]\ntype = \"helix\"\nline_spacing_mm = 2.0\n",
            "line_spacing_mm",
        ),
        // The winding fix is a key of mesh paths only.
        (
            "[path]\ntype = \"helix\"\nfix_winding = true\n",
            "fix_winding",
        ),
        (
            "[path]\ntype = \"mesh\"\nfile = \"examples/panel.stl\"\nfix_winding = \"yes\"\n",
            "fix_winding",
        ),
    ] {
        let err = Config::parse(text, "test")
            .and_then(|c| c.build().map(|_| ()))
            .unwrap_err()
            .to_string();
        assert!(err.contains(key), "{text:?}: {err}");
    }
}

#[test]
fn process_feed_bounds_take_exactly_two_numbers() {
    // Three were read as the first two, silently.
    let e = Config::parse("[process]\nfeed_mm_s = [4.0, 40.0, 50.0]\n", "test")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("feed_mm_s") && e.contains("expected 2 numbers, got 3"),
        "{e}"
    );
}

#[test]
fn path_sizes_beyond_the_largest_part_are_named() {
    // A helix of radius 1e300 mm used to fail as "axial-speed needs a path that advances at a
    // constant rate", with the radius printed in 301 digits.
    for (text, key) in [
        ("[path]\nradius_mm = 1e300\n", "path.radius_mm"),
        ("[path]\npitch_mm = 2.5e4\n", "path.pitch_mm"),
        (
            "[path]\ntype = \"line\"\nstart_mm = [0.0, 0.0, 0.0]\nend_mm = [0.0, -1e30, 0.0]\n",
            "path.end_mm[1]",
        ),
        (
            "[path]\ntype = \"arc\"\ncentre_mm = [1e9, 0.0, 0.0]\nradius_mm = 50.0\nsweep_deg = 90.0\n",
            "path.centre_mm[0]",
        ),
    ] {
        let err = Config::parse(text, "test")
            .and_then(|c| c.build().map(|_| ()))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains(key) && err.contains("beyond 20000 mm"),
            "{text:?}: {err}"
        );
    }
    // At the bound, the size is the robot's business (unreachable when the run solves the nodes),
    // not the configuration's.
    assert!(
        Config::parse("[path]\nradius_mm = 20000.0\n", "test")
            .unwrap()
            .build()
            .is_ok()
    );
}

#[test]
fn the_feed_law_keeps_the_feed_outside_the_reported_slowdowns() {
    let config = Config::parse(
        r#"
        [path]
        type = "arc"
        radius_mm = 50.0
        sweep_deg = 180.0
        [timing]
        law = "feed"
        speed_mm_s = 500.0
        [nodes]
        count = 201
        [interpolation]
        sample_period_ms = 1.0
        limit_check_period_ms = 1.0
        "#,
        "test",
    )
    .unwrap();
    let plan = run(config, &NoProgress).unwrap();
    let lt = plan
        .setup
        .limit_timing
        .as_ref()
        .expect("a limit-aware timing");
    assert!(
        lt.limits_source.contains("ASSUMPTION"),
        "{}",
        lt.limits_source
    );
    assert!(
        lt.certificate.max_ratio() <= 1.0 + 1e-9,
        "{:?}",
        lt.certificate
    );
    // Rest to rest: the ramps at both ends are zones, and the arc's curvature makes a joint bind
    // in between at this feed.
    assert!(lt.slowdowns.len() >= 3, "{:?}", lt.slowdowns);
    let inside = |s: f64| {
        lt.slowdowns
            .iter()
            .any(|z| z.s_start - 1e-9 <= s && s <= z.s_end + 1e-9)
    };
    let mut outside = 0;
    for node in &plan.nodes {
        let v = node.cartesian.twist.fixed_rows::<3>(0).norm();
        assert!(v <= 0.5 * (1.0 + 1e-3), "at s = {}: {v} m/s", node.s);
        if !inside(node.s) {
            assert!((v / 0.5 - 1.0).abs() <= 1e-3, "at s = {}: {v} m/s", node.s);
            outside += 1;
        }
    }
    assert!(outside > 10, "only {outside} nodes at the feed");
    // The joint accelerations of the exact Cartesian reference stay within the assumed limits.
    let a_max = burnish::robot::assumed_accel("irb120", &plan.setup.robot)
        .unwrap()
        .0;
    let cart = plan
        .method(burnish::experiment::MethodKind::Cartesian)
        .expect("the Cartesian reference");
    for (j, m) in cart.rates.max_abs_qdd.iter().enumerate() {
        assert!(
            *m <= a_max[j] * (1.0 + 1e-6),
            "joint {}: {m} > {}",
            j + 1,
            a_max[j]
        );
    }
    let summary = serde_json::to_value(plan.summary()).unwrap();
    assert_eq!(summary["timing"]["law"], "feed");
    assert!(summary["timing"]["slowdowns"].as_array().unwrap().len() >= 3);
}

#[test]
fn the_feed_law_times_the_example_panels_tool_path_and_rests_at_its_corners() {
    // Issue 12 item 4 on a mesh tool path: law "feed" at 40 mm/s on the panel's boundary job. Its
    // segments meet at corners (the passes, the approach and departure along the normal, the links),
    // so the TCP comes to rest at each; elsewhere it keeps the feed unless a limit binds.
    let mut config = Config::read(&example("panel.toml")).unwrap();
    config.timing.law = "feed".into();
    config.timing.speed_mm_s = Some(40.0);
    config.interpolation.methods = vec!["cartesian".into()];
    config.energy.enabled = false;
    config.report.workspace_samples = 0;
    let plan = run(config, &NoProgress).unwrap();
    let lt = plan
        .setup
        .limit_timing
        .as_ref()
        .expect("a limit-aware timing");
    assert_eq!(lt.law, "feed");
    assert!(lt.certificate.holds(), "{:?}", lt.certificate);
    assert!(plan.violating_methods().is_empty());
    let timing = &plan.setup.timing;
    let corners = plan.setup.path.corners();
    assert!(corners.len() >= 8, "{corners:?}");
    for &c in &corners {
        let sd = timing.at(timing.time_at(c)).sd;
        assert!(sd.abs() < 1e-9, "{sd} m/s at the corner s = {c}");
        // Each stop is inside a reported slowdown zone.
        assert!(
            lt.slowdowns
                .iter()
                .any(|z| z.s_start - 1e-9 <= c && c <= z.s_end + 1e-9),
            "no zone around the corner at {c}"
        );
    }
    // Outside the zones the TCP runs at the feed, within 0.1 %.
    let (mut t, mut at_feed) = (0.0, 0);
    while t <= timing.duration() {
        let pt = timing.at(t);
        let inside = lt
            .slowdowns
            .iter()
            .any(|z| z.s_start - 1e-9 <= pt.s && pt.s <= z.s_end + 1e-9);
        // The TCP speed: s is the tool path's own parameter, arc length to within its fit.
        let v = pt.sd * plan.setup.path.sample(pt.s).d1.fixed_rows::<3>(0).norm();
        assert!(v <= 0.04 * (1.0 + 1e-9), "{v} m/s at s = {}", pt.s);
        if !inside {
            assert!((v / 0.04 - 1.0).abs() <= 1e-3, "{v} m/s at s = {}", pt.s);
            at_feed += 1;
        }
        t += 1e-3;
    }
    assert!(
        at_feed as f64 > 0.5 * timing.duration() / 1e-3,
        "{at_feed} ms at the feed"
    );
}

#[test]
fn timing_and_node_keys_are_named_as_written_and_bounded() {
    // The timing limits went to the time scaling converted to SI and came back under its names
    // ("limits.qdd_max[2]: 1.7453292519943297e298", "limits.tcp_speed_max ... 1e297"), and a feed
    // of 1e-6 mm/s failed as "certify_period"; a node spacing of 1e300 mm gave a two-node helix.
    let arc = "[path]\ntype = \"arc\"\nradius_mm = 50.0\nsweep_deg = 90.0\n";
    for (tail, key, says) in [
        (
            "[timing]\nlaw = \"feed\"\nspeed_mm_s = 1e300\n",
            "timing.speed_mm_s",
            "1e300 mm/s is outside",
        ),
        (
            "[timing]\nlaw = \"feed\"\nspeed_mm_s = 1e-6\n",
            "timing.speed_mm_s",
            "raise the feed",
        ),
        (
            "[timing]\nlaw = \"feed\"\nspeed_mm_s = 20.0\nmax_accel_deg_s2 = [100.0, 100.0, 1e300, 100.0, 100.0, 100.0]\n",
            "timing.max_accel_deg_s2[2]",
            "1e300 deg/s² is outside",
        ),
        (
            "[timing]\nlaw = \"time-optimal\"\nmax_tcp_speed_mm_s = 1e-300\n",
            "timing.max_tcp_speed_mm_s",
            "1e-300 mm/s is outside",
        ),
        (
            "[nodes]\nspacing_mm = 1e300\n",
            "nodes.spacing_mm",
            "longer than",
        ),
    ] {
        let text = format!("{arc}{tail}");
        let err = Config::parse(&text, "test")
            .and_then(|c| c.build().map(|_| ()))
            .unwrap_err()
            .to_string();
        assert!(err.contains(key) && err.contains(says), "{tail:?}: {err}");
        assert!(
            !err.contains("limits.") && !err.contains("certify"),
            "{err}"
        );
    }
    // Ordinary values of the same keys build.
    let ok = format!(
        "{arc}[timing]\nlaw = \"feed\"\nspeed_mm_s = 20.0\nmax_accel_deg_s2 = [100.0, 100.0, 100.0, 100.0, 100.0, 100.0]\n[nodes]\nspacing_mm = 5.0\n"
    );
    Config::parse(&ok, "test").unwrap().build().unwrap();
}

#[test]
fn the_default_max_step_prints_as_written() {
    // It was 29.999999999999996 in --print-config (a degrees-radians round trip).
    let text = Config::default().to_toml();
    assert!(text.contains("max_step_deg = 30.0"), "{text}");
}

#[test]
fn each_robot_gets_its_controllers_program_by_default() {
    // The IRB120 (and every arm that is not UR-class) gets RAPID, a UR arm URScript; either key, set,
    // wins over the default.
    let config = |extra: &str| {
        Config::parse(&format!("[robot]\npreset = \"ur5e\"\n{extra}"), "test").unwrap()
    };
    let irb = Config::paper();
    let setup = irb.build().unwrap();
    assert!(irb.export.writes_rapid(&setup.robot));
    assert!(!irb.export.writes_urscript(&setup.robot));
    let kuka = Config::parse("[robot]\npreset = \"kr16-2\"\n", "test").unwrap();
    let robot = kuka.load_robot().unwrap();
    assert!(kuka.export.writes_rapid(&robot) && !kuka.export.writes_urscript(&robot));
    let ur = config("");
    let robot = ur.load_robot().unwrap();
    assert!(!ur.export.writes_rapid(&robot));
    assert!(ur.export.writes_urscript(&robot));
    let both = config("[export]\nrapid = true\n");
    assert!(both.export.writes_rapid(&robot) && both.export.writes_urscript(&robot));
    let none = config("[export]\nurscript = false\n");
    assert!(!none.export.writes_rapid(&robot) && !none.export.writes_urscript(&robot));
    // A bad module name is refused unless RAPID is switched off, even where no module is written.
    let e = config("[export]\nrapid_module = \"9lives\"\n")
        .build()
        .unwrap_err();
    assert!(e.to_string().contains("export.rapid_module"), "{e}");
    assert!(
        config("[export]\nrapid = false\nrapid_module = \"9lives\"\n")
            .build()
            .is_ok()
    );
    // An unset key stays out of the printed configuration.
    assert!(!ur.to_toml().contains("rapid ="), "{}", ur.to_toml());
}
