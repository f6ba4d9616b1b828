//! The general serial-chain model and URDF import against Pinocchio's URDF parser
//! (tests/data/robots_pinocchio.json, written by tools/refgen/robots_pinocchio.py): forward
//! kinematics of every preset and test URDF at 1000 configurations each, the dynamics of a URDF with
//! merged fixed links, and the error of every hostile URDF.

use burnish::dynamics::{self, Workspace};
use burnish::{Error, Joints, Robot};
use nalgebra::Matrix4;
use serde_json::Value;

fn data() -> Value {
    let text = include_str!("data/robots_pinocchio.json");
    serde_json::from_str(text).expect("reference data parses")
}

fn vector(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn joints(v: &Value) -> Joints {
    Joints::from_column_slice(&vector(v))
}

fn matrix<const R: usize, const C: usize>(v: &Value) -> nalgebra::SMatrix<f64, R, C> {
    let rows = v.as_array().unwrap();
    nalgebra::SMatrix::<f64, R, C>::from_fn(|r, c| rows[r][c].as_f64().unwrap())
}

/// The robot a reference entry was computed for, from the same file.
fn load(entry: &Value) -> Robot {
    let file = entry["file"].as_str().unwrap();
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(file);
    Robot::from_urdf_file(
        &path,
        entry["base_link"].as_str(),
        entry["tip_link"].as_str(),
    )
    .unwrap_or_else(|e| panic!("{file}: {e}"))
}

#[test]
fn forward_kinematics_of_every_preset_and_test_urdf_matches_pinocchio() {
    let d = data();
    let robots = d["robots"].as_object().unwrap();
    assert!(robots.len() >= 10);
    for (name, entry) in robots {
        let robot = load(entry);
        let cases = entry["fk"].as_array().unwrap();
        assert_eq!(cases.len(), 1000, "{name}");
        let mut worst: f64 = 0.0;
        for case in cases {
            let q = joints(&case["q"]);
            robot.check_ranges(&q).unwrap();
            let reference: Matrix4<f64> = matrix(&case["pose"]);
            let ours = robot.forward(&q).to_homogeneous();
            worst = worst.max((ours - reference).amax());
        }
        assert!(worst < 1e-12, "{name}: worst element difference {worst:e}");
        // The presets by name are the same robots as their files.
        if let Ok(preset) = Robot::preset(name) {
            let q = joints(&cases[0]["q"]);
            let d =
                (preset.forward(&q).to_homogeneous() - robot.forward(&q).to_homogeneous()).amax();
            assert!(d < 1e-15, "{name}");
        }
    }
}

#[test]
fn ur_description_layout_is_the_same_ur5e() {
    let d = data();
    let a = load(&d["robots"]["ur5e"]);
    let b = load(&d["robots"]["ur5e_ros"]);
    for case in d["robots"]["ur5e"]["fk"].as_array().unwrap() {
        let q = joints(&case["q"]);
        let diff = (a.forward(&q).to_homogeneous() - b.forward(&q).to_homogeneous()).amax();
        assert!(diff < 1e-12, "{diff:e}");
    }
    // ur_description has two leaves six joints away (tool0 and ft_frame): the default tip is refused
    // with both named.
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/urdf/ur5e_ros.urdf");
    match Robot::from_urdf_file(&path, None, None) {
        Err(Error::Urdf { reason, .. }) => {
            assert!(
                reason.contains("ft_frame") && reason.contains("tool0"),
                "{reason}"
            )
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn dynamics_of_a_urdf_with_fixed_links_matches_pinocchio() {
    let d = data();
    for name in ["twisted", "ur5e"] {
        let entry = &d["robots"][name];
        let robot = load(entry);
        assert!(robot.has_inertia(), "{name}");
        let mut ws = Workspace::new();
        let (mut wt, mut wm, mut wg) = (0.0f64, 0.0f64, 0.0f64);
        for case in entry["dynamics"].as_array().unwrap() {
            let (q, qd, qdd) = (
                joints(&case["q"]),
                joints(&case["qd"]),
                joints(&case["qdd"]),
            );
            let tau = *dynamics::rnea(&robot, &mut ws, &q, &qd, &qdd).unwrap();
            let m = *dynamics::mass_matrix(&robot, &mut ws, &q).unwrap();
            let g = *dynamics::gravity_torques(&robot, &mut ws, &q).unwrap();
            let (rt, rm, rg) = (
                joints(&case["tau"]),
                matrix::<6, 6>(&case["mass_matrix"]),
                joints(&case["gravity"]),
            );
            wt = wt.max((tau - rt).amax() / rt.amax().max(1.0));
            wm = wm.max((m - rm).amax() / rm.amax().max(1e-3));
            wg = wg.max((g - rg).amax() / rg.amax().max(1.0));
        }
        assert!(
            wt < 1e-10 && wm < 1e-10 && wg < 1e-10,
            "{name}: tau {wt:e} M {wm:e} g {wg:e}"
        );
    }
}

#[test]
fn masses_beyond_moving_joints_off_the_chain_count_with_those_joints_at_zero() {
    // twisted.urdf's reel (revolute, on l3, with a fixed cap) and finger (prismatic, on the flange)
    // carry mass: the Pinocchio reference above counts them with the joints locked at zero, and so
    // does Burnish. A reel that mimics a chain joint moves with the arm: its links are left out,
    // which is the robot without their inertials; one that mimics a joint off the chain stays locked.
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/urdf/twisted.urdf");
    let text = std::fs::read_to_string(&path).unwrap();
    let drop_inertial = |text: &str, link: &str| {
        let at = text.find(&format!("<link name=\"{link}\">")).unwrap();
        let (i0, i1) = (
            at + text[at..].find("<inertial>").unwrap(),
            at + text[at..].find("</inertial>").unwrap() + "</inertial>".len(),
        );
        format!("{}{}", &text[..i0], &text[i1..])
    };
    let reel_axis = "<axis xyz=\"0 0.8 0.6\"/>";
    assert_eq!(text.matches(reel_axis).count(), 1);
    let mimic = |leader: &str| {
        text.replace(
            reel_axis,
            &format!("{reel_axis}\n    <mimic joint=\"{leader}\"/>"),
        )
    };
    let torques = |text: &str| {
        let r = Robot::from_urdf_str(text, None, None).unwrap();
        let q = Joints::from([0.3, -0.7, 0.4, 1.1, -0.5, 0.9]);
        let qd = Joints::from([0.5, -0.2, 0.8, -1.0, 0.6, 0.3]);
        let qdd = Joints::from([1.0, 2.0, -1.5, 0.5, -2.5, 3.0]);
        *dynamics::rnea(&r, &mut Workspace::new(), &q, &qd, &qdd).unwrap()
    };
    let all = torques(&text);
    let without_reel = torques(&drop_inertial(&drop_inertial(&text, "reel"), "reel_cap"));
    let without_finger = torques(&drop_inertial(&text, "finger"));
    // Each off-chain mass changes the torques (else the Pinocchio comparison could not tell).
    assert!((all - without_reel).amax() > 1e-3, "{}", all - without_reel);
    assert!(
        (all - without_finger).amax() > 1e-4,
        "{}",
        all - without_finger
    );
    // The reel is on l3: joints 4 to 6 do not carry it.
    for k in 3..6 {
        assert!((all[k] - without_reel[k]).abs() < 1e-12, "joint {}", k + 1);
    }
    let follows_j4 = torques(&mimic("j4"));
    assert!(
        (follows_j4 - without_reel).amax() < 1e-12,
        "{follows_j4} {without_reel}"
    );
    let follows_finger = torques(&mimic("finger"));
    assert!((follows_finger - all).amax() < 1e-12);
    // Through another mimic joint: the finger follows j4, the reel the finger; both are left out.
    let finger_axis = "<axis xyz=\"1 0 0\"/>";
    assert_eq!(text.matches(finger_axis).count(), 1);
    let chained = mimic("finger").replace(
        finger_axis,
        &format!("{finger_axis}\n    <mimic joint=\"j4\"/>"),
    );
    let without_both = torques(&drop_inertial(
        &drop_inertial(&drop_inertial(&text, "reel"), "reel_cap"),
        "finger",
    ));
    assert!((torques(&chained) - without_both).amax() < 1e-12);
    // A <mimic> on a fixed joint means nothing: the camera still counts.
    let camera = text.replace(
        "<child link=\"camera\"/>",
        "<child link=\"camera\"/>\n    <mimic joint=\"j3\"/>",
    );
    assert_ne!(camera, text);
    assert!((torques(&camera) - all).amax() < 1e-12);
    // The origin of a joint off the chain is read now: a non-finite one is named.
    let nan = text.replace(
        "<origin xyz=\"0.04 -0.06 0.03\"",
        "<origin xyz=\"0.04 nan 0.03\"",
    );
    assert_ne!(nan, text);
    match Robot::from_urdf_str(&nan, None, None) {
        Err(e) => assert!(
            e.to_string().contains("\"reel_joint\"") && e.to_string().contains("<origin>"),
            "{e}"
        ),
        Ok(_) => panic!("a NaN origin loaded"),
    }
}

#[test]
fn hostile_urdfs_give_errors_naming_the_element() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/urdf/hostile");
    // (file, words the message must hold)
    let cases: [(&str, &[&str]); 13] = [
        ("prismatic_in_chain", &["joint \"j3\"", "prismatic", "line"]),
        ("floating_in_chain", &["joint \"j3\"", "floating"]),
        ("planar_in_chain", &["joint \"j3\"", "planar"]),
        ("mimic_in_chain", &["joint \"j5\"", "mimic"]),
        ("five_joints", &["5 moving joints", "exactly six"]),
        ("nan_origin", &["joint \"j2\"", "<origin>", "finite"]),
        ("inf_limit", &["joint \"j5\"", "upper", "finite"]),
        ("zero_axis", &["joint \"j2\"", "<axis>"]),
        ("no_velocity", &["joint \"j1\"", "velocity", "positive"]),
        ("loop", &["l5", "loop"]),
        ("unknown_link", &["joint \"j4\"", "l3x"]),
        (
            "malformed",
            &["malformed XML", "\"<robot\" does not end", "line"],
        ),
        ("xacro", &["xacro", "line 4"]),
    ];
    for (file, words) in cases {
        let path = dir.join(format!("{file}.urdf"));
        let err = match Robot::from_urdf_file(&path, Some("world"), Some("tool0")) {
            Err(e @ Error::Urdf { .. }) => e.to_string(),
            other => panic!("{file}: expected a URDF error, got {other:?}"),
        };
        for w in words {
            assert!(err.contains(w), "{file}: {err:?} lacks {w:?}");
        }
    }
    // The line is the element's: j3 is on line 38 of the file.
    let e = Robot::from_urdf_file(&dir.join("prismatic_in_chain.urdf"), None, Some("tool0"));
    let text = std::fs::read_to_string(dir.join("prismatic_in_chain.urdf")).unwrap();
    let line = text
        .lines()
        .position(|l| l.contains("<joint name=\"j3\""))
        .unwrap()
        + 1;
    match e {
        Err(Error::Urdf { line: Some(l), .. }) => assert_eq!(l, line),
        other => panic!("{other:?}"),
    }
}

#[test]
fn deeply_nested_xml_is_an_error_not_a_stack_overflow() {
    // 20000 levels overflowed the parser's recursion (a crash, not an error) before the depth scan.
    let deep = format!(
        "<robot name=\"x\">\n{}{}</robot>",
        "<a>".repeat(20_000),
        "</a>".repeat(20_000)
    );
    match Robot::from_urdf_str(&deep, None, None) {
        Err(e @ Error::Urdf { .. }) => {
            let m = e.to_string();
            assert!(
                m.contains("nested more than 100") && m.contains("line 2"),
                "{m}"
            );
        }
        other => panic!("expected a URDF error, got {other:?}"),
    }
    // The scan skips comments, CDATA and quoted `>`: a real URDF with all of them still loads, and
    // 100 levels of an unknown element are the parser's business, not the scan's.
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/urdf/twisted.urdf");
    let text = std::fs::read_to_string(&path).unwrap();
    let noisy = text.replacen(
        "<link name=\"l1\"",
        &format!(
            "<!-- {} --><![CDATA[{}]]><link name=\"l1\" note=\">>\"",
            "<a>".repeat(500),
            "<b>".repeat(500)
        ),
        1,
    );
    assert_ne!(noisy, text);
    let a = Robot::from_urdf_str(&noisy, None, None).unwrap();
    let b = Robot::from_urdf_file(&path, None, None).unwrap();
    let q = Joints::from([0.1, 0.2, -0.3, 0.4, 0.5, -0.6]);
    assert_eq!(a.forward(&q), b.forward(&q));
    let hundred = format!(
        "<robot name=\"x\">{}{}</robot>",
        "<a>".repeat(99),
        "</a>".repeat(99)
    );
    match Robot::from_urdf_str(&hundred, None, None) {
        Err(e) => assert!(!e.to_string().contains("nested"), "{e}"),
        Ok(_) => panic!("a robot without links loaded"),
    }
}

#[test]
fn rings_trailing_content_comments_and_entities_are_read_as_the_parser_reads_them() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/urdf/twisted.urdf");
    let text = std::fs::read_to_string(&path).unwrap();
    let err =
        |t: &str, base: Option<&str>, tip: Option<&str>| match Robot::from_urdf_str(t, base, tip) {
            Err(e) => e.to_string(),
            Ok(_) => panic!("loaded"),
        };
    // The root fixed back under the tip: every link has one parent, and the joints form a ring.
    let ring = text.replace(
        "</robot>",
        "<joint name=\"back\" type=\"fixed\"><parent link=\"tool0\"/><child link=\"world\"/></joint>\n</robot>",
    );
    for (base, tip) in [(Some("world"), Some("tool0")), (None, None)] {
        let m = err(&ring, base, tip);
        assert!(m.contains("loop"), "{m}");
    }
    // Content after the root element was dropped by the parser, not refused.
    for tail in ["junk", "<robot name=\"second\"/>"] {
        let m = err(&format!("{text}{tail}"), None, None);
        assert!(m.contains("after the root element"), "{m}");
    }
    assert!(err("<robot name=\"x\"/>", None, None).contains("no <link>"));
    // A commented-out <inertial> is no inertial: the dynamics names the link (it used to take the
    // comment for data and call the robot complete).
    let with = Robot::from_urdf_str(&text, None, None).unwrap();
    assert!(with.has_inertia());
    // (l2_mount, fixed to l2, carries inertia of its own, which counts for l2: both are commented
    // out.)
    let comment_out = |text: &str, link: &str| {
        let at = text.find(&format!("<link name=\"{link}\"")).unwrap();
        let (i0, i1) = (
            at + text[at..].find("<inertial>").unwrap(),
            at + text[at..].find("</inertial>").unwrap() + "</inertial>".len(),
        );
        format!("{}<!--{}-->{}", &text[..i0], &text[i0..i1], &text[i1..])
    };
    let commented = comment_out(&comment_out(&text, "l2"), "l2_mount");
    let r = Robot::from_urdf_str(&commented, None, None).unwrap();
    assert!(!r.has_inertia());
    // Either one alone leaves l2 with the other's inertia.
    for link in ["l2", "l2_mount"] {
        let r = Robot::from_urdf_str(&comment_out(&text, link), None, None).unwrap();
        assert!(r.has_inertia(), "{link}");
    }
    // An entity in a link's name is the character it stands for.
    let amp = text.replace("\"l2\"", "\"l&amp;2\"");
    assert_ne!(amp, text);
    let r = Robot::from_urdf_str(&amp, None, None).unwrap();
    assert!(r.has_inertia());
}

#[test]
fn parser_faults_name_the_element_and_its_line() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/urdf/twisted.urdf");
    let text = std::fs::read_to_string(&path).unwrap();
    let line_of = |t: &str, needle: &str| t[..t.find(needle).unwrap()].matches('\n').count() + 1;
    let j2 = line_of(&text, "<joint name=\"j2\"");
    let j2_origin = line_of(&text, "<origin xyz=\"0.12 -0.03 0.18\"");
    let j2_limit = line_of(&text, "<limit lower=\"-2.0\"");
    let l1_mass = line_of(&text, "<mass value=\"4.1\"/>");
    let l1_inertial = l1_mass - 2;
    // (from, to, the element and line the message must name, words it must hold)
    let cases: [(&str, &str, String, &str); 12] = [
        // The parser dropped the word and loaded `0.12 -0.03 0.18`: a silently wrong arm.
        (
            "xyz=\"0.12 -0.03 0.18\"",
            "xyz=\"0.12 O.5 -0.03 0.18\"",
            format!("joint \"j2\" <origin> (line {j2_origin})"),
            "\"O.5\" is not a number",
        ),
        (
            "xyz=\"0.12 -0.03 0.18\"",
            "xyz=\"0.12 -0.03\"",
            format!("joint \"j2\" <origin> (line {j2_origin})"),
            "has 2 numbers; it needs 3",
        ),
        (
            "<joint name=\"j2\" type=\"revolute\">",
            "<joint type=\"revolute\">",
            format!("<joint> (line {j2})"),
            "lacks the attribute name",
        ),
        (
            "<joint name=\"j2\" type=\"revolute\">",
            "<joint name=\"j2\">",
            format!("joint \"j2\" (line {j2})"),
            "lacks the attribute type",
        ),
        (
            "<joint name=\"j2\" type=\"revolute\">",
            "<joint name=\"j2\" type=\"hinge\">",
            format!("joint \"j2\" (line {j2})"),
            "\"hinge\" is not a joint type",
        ),
        (
            "lower=\"-2.0\"",
            "lower=\"-2.O\"",
            format!("joint \"j2\" <limit> (line {j2_limit})"),
            "lower=\"-2.O\" is not a number",
        ),
        (
            "lower=\"-2.0\" upper=\"2.2\" effort=\"100\" velocity=\"2.5\"",
            "lower=\"-2.0\" upper=\"2.2\" effort=\"100\"",
            format!("joint \"j2\" <limit> (line {j2_limit})"),
            "lacks the attribute velocity",
        ),
        (
            "<child link=\"l2\"/>",
            "",
            format!("joint \"j2\" (line {j2})"),
            "lacks the element <child>",
        ),
        (
            "<mass value=\"4.1\"/>",
            "<mass value=\"heavy\"/>",
            format!("link \"l1\" <inertial> <mass> (line {l1_mass})"),
            "is not a number",
        ),
        (
            "<mass value=\"4.1\"/>",
            "",
            format!("link \"l1\" <inertial> (line {l1_inertial})"),
            "lacks the element <mass>",
        ),
        (
            "<child link=\"l2\"/>",
            "<child link=\"l2\">",
            format!("joint \"j2\" <child> (line {})", j2 + 3),
            "is not closed before </joint>",
        ),
        // XML syntax: the parser's own line, where it noticed (the unclosed quote runs on into the
        // next line).
        (
            "<mass value=\"4.1\"/>",
            "<mass value=\"4.1/>",
            format!("document (line {})", l1_mass + 1),
            "malformed XML",
        ),
    ];
    for (from, to, place, words) in cases {
        let bad = text.replacen(from, to, 1);
        assert_ne!(bad, text, "{from}");
        let m = match Robot::from_urdf_str(&bad, None, None) {
            Err(e @ Error::Urdf { .. }) => e.to_string(),
            other => panic!("{from} -> {to}: expected a URDF error, got {other:?}"),
        };
        assert!(
            m.contains(&place) && m.contains(words),
            "{from} -> {to}: {m:?} lacks {place:?} or {words:?}"
        );
    }
    // Values that parse but no body has: the message names the element and shows the numbers as
    // written (l1's <inertial> has an rpy, so the tensor in the link frame would differ).
    let l1 = line_of(&text, "<link name=\"l1\">");
    let inertia = "<inertia ixx=\"0.03\" ixy=\"0.001\" ixz=\"-0.002\" iyy=\"0.025\"";
    for (from, to, place, words) in [
        (
            "<mass value=\"4.1\"/>",
            "<mass value=\"-4.1\"/>",
            format!("link \"l1\" <inertial> <mass> (line {l1})"),
            "must be finite and >= 0, got -4.1",
        ),
        (
            inertia,
            "<inertia ixx=\"-0.03\" ixy=\"0.001\" ixz=\"-0.002\" iyy=\"0.025\"",
            format!("link \"l1\" <inertial> <inertia> (line {l1})"),
            "positive semi-definite, got [-0.03, 0.025, 0.02, 0.001, -0.002, 0.0005]",
        ),
        (
            inertia,
            "<inertia ixx=\"0.06\" ixy=\"0.001\" ixz=\"-0.002\" iyy=\"0.025\"",
            format!("link \"l1\" <inertial> <inertia> (line {l1})"),
            "triangle inequality",
        ),
    ] {
        let bad = text.replacen(from, to, 1);
        assert_ne!(bad, text, "{from}");
        let m = Robot::from_urdf_str(&bad, None, None)
            .unwrap_err()
            .to_string();
        assert!(
            m.contains(&place) && m.contains(words) && !m.contains("mass_kg"),
            "{from} -> {to}: {m:?} lacks {place:?} or {words:?}"
        );
    }
    // Outside the schema's places nothing is checked, as the parser reads nothing there: an
    // <origin> inside a <gazebo> extension, a <joint> inside a <transmission>.
    let extended = text.replace(
        "</robot>",
        "<gazebo reference=\"l1\"><origin xyz=\"not numbers\"/></gazebo>\n\
         <transmission name=\"t\"><joint name=\"j1\"><hardwareInterface>x</hardwareInterface>\
         </joint></transmission>\n</robot>",
    );
    let q = Joints::from([0.1, 0.2, -0.3, 0.4, 0.5, -0.6]);
    let a = Robot::from_urdf_str(&extended, None, None).unwrap();
    let b = Robot::from_urdf_str(&text, None, None).unwrap();
    assert_eq!(a.forward(&q), b.forward(&q));
}

#[test]
fn base_and_tip_choices() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/urdf/twisted.urdf");
    // Defaults: the root (world) and the single leaf six joints away (tool0; camera, reel_cap and
    // finger are not).
    let r = Robot::from_urdf_file(&path, None, None).unwrap();
    let explicit = Robot::from_urdf_file(&path, Some("world"), Some("tool0")).unwrap();
    let q = Joints::from([0.1, 0.2, -0.3, 0.4, 0.5, -0.6]);
    assert_eq!(r.forward(&q), explicit.forward(&q));
    // Unknown links, a tip that is not below the base, a chain of the wrong length.
    for (base, tip, words) in [
        (Some("nowhere"), None, "\"nowhere\""),
        (None, Some("nowhere"), "\"nowhere\""),
        (Some("l3"), Some("l1"), "not below"),
        (Some("world"), Some("l4"), "4 moving joints"),
        (Some("world"), Some("finger"), "prismatic"),
    ] {
        match Robot::from_urdf_file(&path, base, tip) {
            Err(e) => assert!(e.to_string().contains(words), "{e}"),
            Ok(_) => panic!("{base:?} {tip:?} loaded"),
        }
    }
    // A robot without inertia: the dynamics names the link and says what to add.
    let kr6 = Robot::preset("kr6-r900-2").unwrap();
    assert!(!kr6.has_inertia());
    let err = dynamics::rnea(&kr6, &mut Workspace::new(), &q, &q, &q).unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.contains("link_1") && msg.contains("<inertial>"),
        "{msg}"
    );
}

#[test]
fn a_urdf_robot_writes_a_robot_file_that_reads_back_as_the_same_robot() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/urdf/twisted.urdf");
    let r = Robot::from_urdf_file(&path, None, None).unwrap();
    let text = r.to_toml_string();
    let back = Robot::from_toml_str(&text).unwrap();
    let mut ws = Workspace::new();
    for k in 0..50 {
        let q = Joints::from_fn(|i, _| ((k * 7 + i * 3) % 17) as f64 * 0.3 - 2.4);
        let qd = Joints::from_fn(|i, _| ((k + i) % 5) as f64 * 0.4 - 1.0);
        let d = (r.forward(&q).to_homogeneous() - back.forward(&q).to_homogeneous()).amax();
        assert!(d < 1e-9, "{d:e}");
        let t1 = *dynamics::rnea(&r, &mut ws, &q, &qd, &qd).unwrap();
        let t2 = *dynamics::rnea(&back, &mut ws, &q, &qd, &qd).unwrap();
        assert!((t1 - t2).amax() < 1e-6 * t1.amax().max(1.0), "{t1} {t2}");
    }
}

mod properties {
    use burnish::math::{Vec3, pose_from_xyz_rpy};
    use burnish::robot::{ChainJoint, SerialChain};
    use burnish::{JointLimit, Joints, Robot};
    use proptest::prelude::*;

    fn limit() -> JointLimit {
        JointLimit {
            min: -4.0,
            max: 4.0,
            max_speed: 1.0,
            max_accel: None,
            max_jerk: None,
            max_effort: None,
        }
    }

    fn xyz() -> impl Strategy<Value = [f64; 3]> {
        [-0.5f64..0.5, -0.5f64..0.5, -0.5f64..0.5]
    }

    fn rpy() -> impl Strategy<Value = [f64; 3]> {
        [-3.1f64..3.1, -1.5f64..1.5, -3.1f64..3.1]
    }

    fn axis() -> impl Strategy<Value = [f64; 3]> {
        [-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0]
            .prop_filter("non-zero", |a| Vec3::from(*a).norm() > 0.1)
    }

    fn chain() -> impl Strategy<Value = SerialChain> {
        (
            (xyz(), rpy()),
            proptest::collection::vec((xyz(), rpy(), axis()), 6),
            (xyz(), rpy()),
        )
            .prop_map(|(b, js, f)| SerialChain {
                base: pose_from_xyz_rpy(b.0, b.1),
                joints: std::array::from_fn(|i| ChainJoint {
                    name: format!("j{i}"),
                    link: format!("l{i}"),
                    origin: pose_from_xyz_rpy(js[i].0, js[i].1),
                    axis: Vec3::from(js[i].2).normalize(),
                }),
                flange: pose_from_xyz_rpy(f.0, f.1),
            })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]

        /// The canonical MDH kernel reproduces any chain, and its Jacobian is the derivative of FK.
        #[test]
        fn any_chain_is_its_canonical_form(c in chain(), q in [-3.0f64..3.0, -3.0f64..3.0,
            -3.0f64..3.0, -3.0f64..3.0, -3.0f64..3.0, -3.0f64..3.0]) {
            let robot = Robot::from_chain("p", c.clone(), [limit(); 6], burnish::Pose::identity()).unwrap();
            let q = Joints::from(q);
            let (a, b) = (c.forward(&q), robot.forward(&q));
            // Rounding grows with the chain's size, and nearly parallel random axes put their common
            // normals far out, where the canonical form's long offsets cancel: 1e-10 m (0.1 nm)
            // per metre of chain. The presets are held to 1e-12 m against Pinocchio.
            let size = 1.0 + c.base.translation.vector.norm() + c.flange.translation.vector.norm()
                + c.joints.iter().map(|j| j.origin.translation.vector.norm()).sum::<f64>();
            let dp = (a.translation.vector - b.translation.vector).norm();
            prop_assert!(dp < 1e-10 * size, "FK differs by {:e} m on a chain of {} m", dp, size);
            prop_assert!(a.rotation.angle_to(&b.rotation) < 1e-11);
            let j = robot.jacobian(&q);
            let h = 1e-6;
            for i in 0..6 {
                let mut qp = q; qp[i] += h;
                let mut qm = q; qm[i] -= h;
                let (pp, pm) = (robot.forward(&qp), robot.forward(&qm));
                let v = (pp.translation.vector - pm.translation.vector) / (2.0 * h);
                let w = (pp.rotation * pm.rotation.inverse()).scaled_axis() / (2.0 * h);
                for r in 0..3 {
                    prop_assert!((j[(r, i)] - v[r]).abs() < 1e-6);
                    prop_assert!((j[(r + 3, i)] - w[r]).abs() < 1e-6);
                }
            }
        }

        /// Arbitrary text never panics the URDF reader.
        #[test]
        fn arbitrary_text_into_the_urdf_reader_never_panics(s in ".{0,400}") {
            let _ = Robot::from_urdf_str(&s, None, None);
            let wrapped = format!("<robot name=\"x\">{s}</robot>");
            let _ = Robot::from_urdf_str(&wrapped, None, None);
        }

        /// Mutations of a valid URDF never panic the reader (and valid ones load).
        #[test]
        fn mutated_urdfs_never_panic(cut in 0usize..7000, insert in "[<>/\"= a-z0-9.-]{0,12}") {
            let text = include_str!("data/urdf/twisted.urdf");
            let mut at = cut.min(text.len());
            while !text.is_char_boundary(at) { at -= 1; }
            let mutated = format!("{}{insert}{}", &text[..at], &text[at..]);
            let _ = Robot::from_urdf_str(&mutated, None, None);
        }
    }
}

/// A moving link without `<inertial>` whose mass sits on a link fixed to it (a flange carrying the
/// inertia) has that mass: the dynamics equals the robot with the same inertia written on the moving
/// link itself, its origin composed by hand from the fixed joint's pose (URDF's own semantics of an
/// inertial frame, independent of the import's merge). It used to leave the robot without inertia.
#[test]
fn inertia_on_a_fixed_child_of_a_bare_moving_link_counts() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/urdf/twisted.urdf");
    let text = std::fs::read_to_string(&path).unwrap();
    let l6_inertial = "    <inertial>\n      <origin xyz=\"0 0 0.02\" rpy=\"0.1 0 0\"/>\n      <mass value=\"0.4\"/>\n      <inertia ixx=\"0.0003\" ixy=\"0.0\" ixz=\"0.0\" iyy=\"0.0003\" iyz=\"0.0\" izz=\"0.0002\"/>\n    </inertial>\n";
    let flange_inertial = "    <inertial>\n      <origin xyz=\"0 0 0.01\" rpy=\"0 0 0\"/>\n      <mass value=\"0.25\"/>\n      <inertia ixx=\"0.0002\" ixy=\"0.0\" ixz=\"0.0\" iyy=\"0.0002\" iyz=\"0.0\" izz=\"0.0003\"/>\n    </inertial>\n";
    assert!(text.contains(l6_inertial) && text.contains(flange_inertial));
    // l6 bare, the flange (fixed to l6 at xyz 0.01 0 0.04, rpy 0.3 0 0) with its inertia.
    let on_flange = text.replace(l6_inertial, "");
    // The flange bare, its inertia on l6: the centre at (0.01, 0, 0.04) + Rx(0.3) (0, 0, 0.01),
    // the inertial frame rotated by Rx(0.3).
    let (s, c) = 0.3f64.sin_cos();
    let moved = flange_inertial.replace(
        "<origin xyz=\"0 0 0.01\" rpy=\"0 0 0\"/>",
        &format!(
            "<origin xyz=\"0.01 {:.17} {:.17}\" rpy=\"0.3 0 0\"/>",
            -0.01 * s,
            0.04 + 0.01 * c
        ),
    );
    let on_l6 = text
        .replace(flange_inertial, "")
        .replace(l6_inertial, &moved);
    let a = Robot::from_urdf_str(&on_flange, None, None).unwrap();
    let b = Robot::from_urdf_str(&on_l6, None, None).unwrap();
    assert!(a.has_inertia() && b.has_inertia());
    let mut ws = Workspace::new();
    let mut rng = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        (rng >> 11) as f64 / (1u64 << 53) as f64 * 4.0 - 2.0
    };
    for _ in 0..100 {
        let q = Joints::from_fn(|_, _| next());
        let qd = Joints::from_fn(|_, _| next());
        let qdd = Joints::from_fn(|_, _| next());
        let ta = *dynamics::rnea(&a, &mut ws, &q, &qd, &qdd).unwrap();
        let tb = *dynamics::rnea(&b, &mut ws, &q, &qd, &qdd).unwrap();
        for k in 0..6 {
            assert!(
                (ta[k] - tb[k]).abs() <= 1e-12 * (1.0 + tb[k].abs()),
                "joint {}: {} against {}",
                k + 1,
                ta[k],
                tb[k]
            );
        }
    }
}
