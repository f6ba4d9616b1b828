//! Property tests: arbitrary bytes and arbitrary TOML into the experiment-file and robot-file
//! parsers never panic; whatever parses either builds or fails with an error (issue 9, hardening).

use burnish::Robot;
use burnish::experiment::Config;
use proptest::prelude::*;

/// A TOML value of any kind, extremes included.
fn value() -> impl Strategy<Value = String> {
    let number = prop_oneof![
        any::<f64>().prop_map(|x| {
            if x.is_nan() {
                "nan".to_string()
            } else if x.is_infinite() {
                if x > 0.0 { "inf".into() } else { "-inf".into() }
            } else {
                format!("{x:e}")
            }
        }),
        Just("0.0".to_string()),
        Just("-0.0".to_string()),
        Just("1e-300".to_string()),
        Just("1e300".to_string()),
        (-5i64..200).prop_map(|i| i.to_string()),
        any::<i64>().prop_map(|i| i.to_string()),
    ];
    let scalar = prop_oneof![
        number.clone(),
        "[a-z\\-]{0,12}".prop_map(|s| format!("\"{s}\"")),
        any::<bool>().prop_map(|b| b.to_string()),
    ];
    prop_oneof![
        scalar.clone(),
        prop::collection::vec(number, 0..9).prop_map(|v| format!("[{}]", v.join(", "))),
        prop::collection::vec(scalar, 0..4).prop_map(|v| format!("[{}]", v.join(", "))),
    ]
}

/// The sections of an experiment file and their keys, each with the kind of value it takes.
const SCHEMA: [(&str, &[(&str, Kind)]); 10] = [
    (
        "robot",
        &[
            ("preset", Kind::Word(&["irb120", "ur5e", ""])),
            ("file", Kind::Word(&["nope.toml"])),
        ],
    ),
    (
        "path",
        &[
            ("type", Kind::Word(&["helix", "line", "arc", "mesh"])),
            ("radius_mm", Kind::Num(0.0, 300.0)),
            ("pitch_mm", Kind::Num(0.0, 100.0)),
            ("turns", Kind::Num(0.0, 3.0)),
            ("start_angle_deg", Kind::Num(-360.0, 360.0)),
            ("handedness", Kind::Word(&["right", "left", "up"])),
            ("start_mm", Kind::Arr(3, -200.0, 200.0)),
            ("end_mm", Kind::Arr(3, -200.0, 200.0)),
            ("centre_mm", Kind::Arr(3, -200.0, 200.0)),
            ("sweep_deg", Kind::Num(-720.0, 720.0)),
        ],
    ),
    (
        "workpiece",
        &[
            ("xyz_mm", Kind::Arr(3, -500.0, 600.0)),
            ("rpy_deg", Kind::Arr(3, -180.0, 180.0)),
        ],
    ),
    (
        "tool_orientation",
        &[
            ("mode", Kind::Word(&["home", "fixed", "normal"])),
            ("rpy_deg", Kind::Arr(3, -180.0, 180.0)),
            ("quaternion_wxyz", Kind::Arr(4, -1.0, 1.0)),
        ],
    ),
    (
        "timing",
        &[
            (
                "law",
                Kind::Word(&["axial-speed", "tcp-speed", "duration", "feed"]),
            ),
            ("speed_mm_s", Kind::Num(0.0, 100.0)),
            ("duration_s", Kind::Num(0.0, 100.0)),
            ("profile", Kind::Word(&["constant", "smooth", "bumpy"])),
        ],
    ),
    (
        "nodes",
        &[
            ("count", Kind::Int(0, 300)),
            ("max_step_deg", Kind::Num(0.0, 60.0)),
            ("max_condition", Kind::Num(0.0, 1e5)),
            ("start_reference_deg", Kind::Arr(6, -180.0, 180.0)),
            ("rates", Kind::Word(&["exact", "paper-eq17", "guess"])),
        ],
    ),
    (
        "interpolation",
        &[
            (
                "methods",
                Kind::Words(&[
                    "linear",
                    "lspb",
                    "quintic",
                    "bspline",
                    "cartesian",
                    "spline",
                ]),
            ),
            ("bspline_degree", Kind::Int(0, 9)),
            ("lspb_blend_s", Kind::Num(0.0, 1.0)),
            ("sample_period_ms", Kind::Num(0.0, 100.0)),
            ("limit_check_period_ms", Kind::Num(0.0, 100.0)),
        ],
    ),
    (
        "energy",
        &[
            ("enabled", Kind::Bool),
            ("sensitivity", Kind::Bool),
            ("relative_change", Kind::Num(-0.5, 1.5)),
            ("inertia_sets", Kind::Words(&["irb120-rosi", "nope.toml"])),
        ],
    ),
    (
        "export",
        &[
            ("rapid", Kind::Bool),
            ("rapid_module", Kind::Word(&["Mod", "9bad", "a b", ""])),
            ("rapid_procedure", Kind::Word(&["main", "x-y"])),
            ("rapid_period_ms", Kind::Num(0.0, 100.0)),
            ("urscript", Kind::Bool),
            ("urscript_program", Kind::Word(&["prog", "9bad", "a b", ""])),
            ("urscript_period_ms", Kind::Num(0.0, 20.0)),
            ("urscript_lookahead_ms", Kind::Num(0.0, 300.0)),
            ("urscript_gain", Kind::Num(0.0, 3000.0)),
            ("urscript_approach_deg_s", Kind::Num(-10.0, 400.0)),
            ("ros_json", Kind::Bool),
            ("csv", Kind::Bool),
        ],
    ),
    (
        "report",
        &[
            ("plots", Kind::Bool),
            ("html", Kind::Bool),
            ("animation_period_ms", Kind::Num(0.0, 100.0)),
            ("workspace_samples", Kind::Int(0, 3000)),
        ],
    ),
];

/// The kind of value a key takes, for generating plausible (and implausible) values.
#[derive(Clone, Copy)]
enum Kind {
    Num(f64, f64),
    Int(i64, i64),
    Arr(usize, f64, f64),
    Word(&'static [&'static str]),
    Words(&'static [&'static str]),
    Bool,
}

/// A value of the key's kind (three times in four) or of any kind.
fn value_of(kind: Kind) -> BoxedStrategy<String> {
    let typed: BoxedStrategy<String> = match kind {
        Kind::Num(lo, hi) => (lo..hi).prop_map(|x| format!("{x:?}")).boxed(),
        Kind::Int(lo, hi) => (lo..hi).prop_map(|x| x.to_string()).boxed(),
        Kind::Arr(n, lo, hi) => (prop::collection::vec(lo..hi, n..n + 1), 0..8usize)
            .prop_map(|(v, k)| {
                let mut v: Vec<String> = v.iter().map(|x| format!("{x:?}")).collect();
                if k == 0 {
                    v.push("1.0".into());
                }
                format!("[{}]", v.join(", "))
            })
            .boxed(),
        Kind::Word(words) => (0..words.len())
            .prop_map(move |i| format!("\"{}\"", words[i]))
            .boxed(),
        Kind::Words(words) => prop::collection::vec(0..words.len(), 0..4)
            .prop_map(move |v| {
                let w: Vec<String> = v.iter().map(|&i| format!("\"{}\"", words[i])).collect();
                format!("[{}]", w.join(", "))
            })
            .boxed(),
        Kind::Bool => any::<bool>().prop_map(|b| b.to_string()).boxed(),
    };
    prop_oneof![3 => typed, 1 => value()].boxed()
}

/// A configuration file: distinct known sections, each with some of its own keys (and now and then
/// a stray one), with values mostly of the right kind.
fn config_toml() -> impl Strategy<Value = String> {
    let section = |i: usize| {
        let (name, keys) = SCHEMA[i];
        let entry = (0..keys.len() + 1).prop_flat_map(move |k| {
            let (key, kind) = keys.get(k).copied().unwrap_or(("stray_key", Kind::Bool));
            value_of(kind).prop_map(move |v| (key, v))
        });
        prop::collection::vec(entry, 0..5).prop_map(move |entries| {
            let mut seen = std::collections::HashSet::new();
            let body: String = entries
                .into_iter()
                .filter(|(k, _)| seen.insert(*k))
                .map(|(k, v)| format!("{k} = {v}\n"))
                .collect();
            format!("[{name}]\n{body}")
        })
    };
    prop::sample::subsequence((0..SCHEMA.len()).collect::<Vec<_>>(), 0..5)
        .prop_flat_map(move |picked| {
            picked
                .into_iter()
                .map(|i| section(i).boxed())
                .collect::<Vec<_>>()
        })
        .prop_map(|v| v.concat())
}

const JOINT_KEYS: [&str; 14] = [
    "alpha_deg",
    "a_mm",
    "d_mm",
    "theta_offset_deg",
    "min_deg",
    "max_deg",
    "max_speed_deg_s",
    "max_accel_deg_s2",
    "mass_kg",
    "com_mm",
    "inertia_kg_m2",
    "gear_ratio",
    "name",
    "bogus",
];

/// A robot file: the IRB120's, with some keys of some joints replaced by arbitrary values.
fn robot_toml() -> impl Strategy<Value = String> {
    let edits = prop::collection::vec((0..8usize, 0..JOINT_KEYS.len(), value()), 0..5);
    edits.prop_map(|edits| {
        let base = Robot::irb120().to_toml_string();
        let mut out = String::new();
        let mut joint = 0usize;
        for line in base.lines() {
            if line.starts_with("[[joint]]") {
                joint += 1;
            }
            let key = line.split(" =").next().unwrap_or("");
            let edit = edits
                .iter()
                .find(|(j, k, _)| *j == joint && JOINT_KEYS[*k] == key);
            match edit {
                Some((_, k, v)) => out.push_str(&format!("{} = {v}\n", JOINT_KEYS[*k])),
                None => {
                    out.push_str(line);
                    out.push('\n');
                }
            }
        }
        for (j, k, v) in &edits {
            if *j == 7 {
                out.push_str(&format!("{} = {v}\n", JOINT_KEYS[*k]));
            }
        }
        out
    })
}

proptest! {
    #![proptest_config(ProptestConfig { failure_persistence: None, ..ProptestConfig::with_cases(300) })]

    #[test]
    fn arbitrary_bytes_never_panic_the_parsers(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        let text = String::from_utf8_lossy(&bytes);
        if let Ok(c) = Config::parse(&text, "fuzz.toml") {
            let _ = c.build();
        }
        let _ = Robot::from_toml_str(&text);
    }

    #[test]
    fn arbitrary_robot_files_build_or_fail_cleanly(text in robot_toml()) {
        match Robot::from_toml_str(&text) {
            Ok(robot) => {
                let q = burnish::Joints::zeros();
                let _ = robot.forward(&q);
                let _ = robot.inverse(&robot.forward(&q));
            }
            Err(e) => prop_assert!(!e.to_string().contains('\n')),
        }
    }
}

/// Arbitrary configurations parse, print and re-read to the same configuration, and build or fail
/// with one line naming the file; run by hand so that the test can also check that the generator
/// reaches the builder (a third of the cases or more parse).
#[test]
fn arbitrary_configurations_build_or_fail_cleanly() {
    use proptest::test_runner::{Config as RunnerConfig, TestRunner};
    use std::cell::Cell;
    let parsed = Cell::new(0usize);
    let built = Cell::new(0usize);
    let ran = Cell::new(0usize);
    let mut runner = TestRunner::new(RunnerConfig {
        failure_persistence: None,
        ..RunnerConfig::with_cases(400)
    });
    runner
        .run(&config_toml(), |text| {
            if let Ok(c) = Config::parse(&text, "fuzz.toml") {
                parsed.set(parsed.get() + 1);
                let again = Config::parse(&c.to_toml(), "fuzz.toml");
                prop_assert_eq!(again.as_ref().ok(), Some(&c), "{}", c.to_toml());
                match c.build() {
                    Ok(setup) => {
                        built.set(built.get() + 1);
                        // Run the short ones end to end: an error is fine, a panic is not.
                        if ran.get() < 25 && setup.timing.duration() < 40.0 {
                            ran.set(ran.get() + 1);
                            let _ = burnish::experiment::run_setup(
                                c.clone(),
                                setup,
                                &burnish::experiment::NoProgress,
                            );
                        }
                    }
                    Err(e) => {
                        let message = e.to_string();
                        prop_assert!(message.starts_with("fuzz.toml: "), "{}", message);
                        prop_assert!(!message.contains('\n'));
                        prop_assert!(message.len() < 1000, "{}", message);
                    }
                }
            }
            Ok(())
        })
        .unwrap();
    eprintln!(
        "{} of 400 parsed, {} built, {} run",
        parsed.get(),
        built.get(),
        ran.get()
    );
    assert!(parsed.get() >= 130, "only {} parsed", parsed.get());
    assert!(built.get() >= 20, "only {} built", built.get());
    assert!(
        built.get() < parsed.get(),
        "every case built: the generator is too tame"
    );
}
