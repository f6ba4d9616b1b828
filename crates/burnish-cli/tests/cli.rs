//! The `burnish` binary end to end, in temporary directories.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Output, Stdio};

use serde_json::Value;

mod common;
use common::{TempDir, bin, run_in};

fn tempdir(name: &str) -> TempDir {
    common::tempdir("cli", name)
}

fn with_stdin(args: &[&str], input: &str) -> Output {
    let mut child = bin()
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The process may exit before reading (a bad robot file): a broken pipe is not a failure here.
    let _ = child.stdin.take().unwrap().write_all(input.as_bytes());
    child.wait_with_output().unwrap()
}

fn stderr_line(o: &Output) -> String {
    let s = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(s.trim_end().lines().count(), 1, "not one line: {s:?}");
    s
}

#[test]
fn plan_runs_the_default_experiment_into_out() {
    let dir = tempdir("plan");
    let o = run_in(&dir, &["plan"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("71 nodes") && text.contains("30.000 s"),
        "{text}"
    );
    let csv = std::fs::read_to_string(dir.join("out/nodes.csv")).unwrap();
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    let mut expected = vec!["t_s", "x_m", "y_m", "z_m", "qw", "qx", "qy", "qz"]
        .into_iter()
        .map(String::from)
        .collect::<Vec<_>>();
    for (p, u) in [("q", "rad"), ("qd", "rad_s"), ("qdd", "rad_s2")] {
        for j in 1..=6 {
            expected.push(format!("{p}{j}_{u}"));
        }
    }
    assert_eq!(header, expected.join(","));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 71);
    assert!(rows.iter().all(|r| r.len() == 26));
    assert_eq!(rows[0][0], 0.0);
    assert!((rows[70][0] - 30.0).abs() < 1e-12);
    // The first node sits at the helix start: workpiece origin + (100, 0, 0) mm.
    assert!((rows[0][1] - 0.3).abs() < 1e-12 && (rows[0][2] - 0.3).abs() < 1e-12);
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["nodes"]["count"], 71);
    assert!((summary["duration_s"].as_f64().unwrap() - 30.0).abs() < 1e-12);
    assert!(summary["departures_from_paper"].as_array().unwrap().len() >= 10);
}

#[test]
fn print_config_round_trips_and_out_flag_works() {
    let dir = tempdir("printcfg");
    let o = run_in(&dir, &["plan", "--print-config"]);
    assert!(o.status.success());
    let printed = String::from_utf8(o.stdout).unwrap();
    for key in [
        "radius_mm",
        "pitch_mm",
        "speed_mm_s",
        "max_step_deg",
        "start_reference_deg",
        "xyz_mm",
    ] {
        assert!(printed.contains(key), "missing {key} in\n{printed}");
    }
    // Nothing is written by --print-config.
    assert!(!dir.join("out").exists());
    std::fs::write(dir.join("cfg.toml"), &printed).unwrap();
    let o = run_in(&dir, &["plan", "cfg.toml", "--out", "elsewhere", "--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(o.stdout.is_empty());
    let a = std::fs::read_to_string(dir.join("elsewhere/nodes.csv")).unwrap();
    let o = run_in(&dir, &["plan", "--quiet"]);
    assert!(o.status.success());
    let b = std::fs::read_to_string(dir.join("out/nodes.csv")).unwrap();
    assert_eq!(a, b, "the printed config must reproduce the default run");
}

#[test]
fn bad_configs_fail_with_one_line_and_write_nothing() {
    let dir = tempdir("badcfg");
    let cases = [
        (
            "[path]\ntype = \"helix\"\nradius_mm = 100.0\nbogus_mm = 3.0\n",
            "bogus_mm",
        ),
        ("[path]\ntype = \"spiral\"\n", "spiral"),
        (
            "[timing]\nlaw = \"axial-speed\"\nspeed_mm_s = -2.0\n",
            "timing.speed_mm_s",
        ),
        ("[timing]\nlaw = \"duration\"\n", "timing.duration_s"),
        ("[nodes]\ncount = 1\n", "nodes.count"),
        (
            "[path]\ntype = \"helix\"\nradius_mm = nan\n",
            "path.radius_mm",
        ),
        ("[workpiece]\nxyz_mm = [900.0, 0.0, 0.0]\n", "unreachable"),
        (
            "[nodes]\nmax_step_deg = 0.1\n",
            "branch discontinuity at node 1",
        ),
        ("[robot]\npreset = \"kr6\"\n", "robot.preset"),
        ("[robot]\nfile = \"missing.toml\"\n", "missing.toml"),
        ("[[path]]\n", "path"),
    ];
    for (i, (text, needle)) in cases.iter().enumerate() {
        let name = format!("c{i}.toml");
        std::fs::write(dir.join(&name), text).unwrap();
        let out = format!("out{i}");
        let o = run_in(&dir, &["plan", &name, "--out", &out]);
        assert_eq!(o.status.code(), Some(1), "case {i}: {text}");
        let err = stderr_line(&o);
        assert!(err.starts_with("error: "), "{err}");
        assert!(
            err.contains(needle),
            "case {i}: {err:?} should name {needle}"
        );
        assert!(!dir.join(&out).exists(), "case {i} wrote output");
    }
    // A failing run leaves an earlier good output untouched.
    let o = run_in(&dir, &["plan", "--quiet", "--out", "keep"]);
    assert!(o.status.success());
    let before = std::fs::read(dir.join("keep/nodes.csv")).unwrap();
    let o = run_in(&dir, &["plan", "c6.toml", "--out", "keep"]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(std::fs::read(dir.join("keep/nodes.csv")).unwrap(), before);
    let leftovers: Vec<String> = std::fs::read_dir(dir.join("keep"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    assert!(
        leftovers.iter().all(|n| !n.starts_with(".burnish-staging")),
        "staging folder left behind: {leftovers:?}"
    );
}

#[test]
fn fk_ik_jacobian_json_lines() {
    use std::f64::consts::PI;
    let q = [PI / 6.0, PI / 3.0, PI / 4.0, PI / 2.0, PI / 3.0, PI / 4.0];
    let input =
        format!("{{\"q\":{q:?}}}\nnot json\n{{\"q\":[1,2,3]}}\n\n{{\"q\":[0,0,0,0,0,0]}}\n");
    let o = with_stdin(&["fk"], &input);
    // Bad lines get their own error line, numbered, and make the exit status 1.
    assert_eq!(o.status.code(), Some(1));
    let out: Vec<Value> = String::from_utf8(o.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(out.len(), 5, "one output line per input line");
    let pose = &out[0]["pose"];
    // The paper's Eq. 9 position, in metres.
    assert!((pose[0][3].as_f64().unwrap() - 0.1541186).abs() < 1e-7);
    assert!((pose[2][2].as_f64().unwrap() + 0.4830).abs() < 1e-4);
    assert!(out[1]["error"].as_str().unwrap().starts_with("line 2: "));
    assert!(out[2]["error"].as_str().unwrap().starts_with("line 3: "));
    assert!(
        out[2]["error"]
            .as_str()
            .unwrap()
            .contains("expected 6 numbers, got 3")
    );
    assert!(out[3]["error"].as_str().unwrap().starts_with("line 4: "));
    assert!((out[4]["pose"][0][3].as_f64().unwrap() - 0.374).abs() < 1e-12);

    // IK of that pose contains q; with a seed too; an unreachable pose gives [] and a reason.
    let ik_in = format!(
        "{{\"pose\":{}}}\n{{\"pose\":{},\"seed\":{q:?}}}\n{{\"pose\":[[1,0,0,2],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}}\n{{\"pose\":[[2,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}}\n",
        pose, pose
    );
    let o = with_stdin(&["ik"], &ik_in);
    let out: Vec<Value> = String::from_utf8(o.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(out.len(), 4);
    for k in 0..2 {
        let sols = out[k]["solutions"].as_array().unwrap();
        assert!(sols.len() >= 2);
        assert!(
            sols.iter()
                .any(|s| { (0..6).all(|j| (s[j].as_f64().unwrap() - q[j]).abs() < 1e-9) })
        );
    }
    assert_eq!(out[2]["solutions"].as_array().unwrap().len(), 0);
    assert!(out[2]["reason"].as_str().unwrap().contains("reachable"));
    assert!(out[3]["error"].as_str().unwrap().contains("not a rotation"));

    let o = with_stdin(
        &["jacobian"],
        &format!("{{\"q\":{q:?}}}\n{{\"q\":[0,0,0,0,0,0],\"x\":1}}\n"),
    );
    let out: Vec<Value> = String::from_utf8(o.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let j = out[0]["jacobian"].as_array().unwrap();
    assert_eq!(j.len(), 6);
    assert!((j[5][0].as_f64().unwrap() - 1.0).abs() < 1e-12);
    assert!(out[1]["error"].as_str().unwrap().contains("unknown field"));
}

#[test]
fn cli_matches_the_rtb_reference_data() {
    let text = include_str!("../../burnish/tests/data/kinematics_rtb.json");
    let data: Value = serde_json::from_str(text).unwrap();
    let mut input = String::new();
    for case in data["jacobian"].as_array().unwrap() {
        input.push_str(&format!("{{\"q\":{}}}\n", case["q"]));
    }
    let o = with_stdin(&["jacobian"], &input);
    for (line, case) in String::from_utf8(o.stdout)
        .unwrap()
        .lines()
        .zip(data["jacobian"].as_array().unwrap())
    {
        let v: Value = serde_json::from_str(line).unwrap();
        for r in 0..6 {
            for c in 0..6 {
                let a = v["jacobian"][r][c].as_f64().unwrap();
                let b = case["jacobian"][r][c].as_f64().unwrap();
                assert!((a - b).abs() < 1e-12);
            }
        }
    }
}

#[test]
fn robot_show_and_robot_files() {
    let dir = tempdir("robot");
    let o = run_in(&dir, &["robot", "show"]);
    assert!(o.status.success());
    let table = String::from_utf8(o.stdout).unwrap();
    assert!(
        table.contains("ABB IRB120") && table.contains("374.000, 0.000, 630.000"),
        "{table}"
    );
    let o = run_in(&dir, &["robot", "show", "--format", "toml"]);
    let toml_text = String::from_utf8(o.stdout).unwrap();
    std::fs::write(dir.join("r.toml"), &toml_text).unwrap();
    let o = run_in(&dir, &["robot", "show", "--robot", "r.toml"]);
    assert!(o.status.success());
    assert_eq!(
        String::from_utf8(o.stdout).unwrap(),
        table,
        "the printed robot file describes the same robot"
    );
    // Bad robot files: unknown key, wrong joint count, non-finite number, min > max, wrong structure.
    let bad = [
        (
            toml_text.replacen("a_mm = 0.0", "a_mm = 0.0\nlength_mm = 1.0", 1),
            "length_mm",
        ),
        (
            toml_text.replacen("[[joint]]", "", 1).replacen(
                "alpha_deg = 0.0\na_mm = 0.0\nd_mm = 290.0",
                "",
                1,
            ),
            "joint",
        ),
        (
            toml_text.replacen("d_mm = 290.0", "d_mm = inf", 1),
            "joint[1].d_mm",
        ),
        (
            toml_text.replacen("min_deg = -165.0", "min_deg = 200.0", 1),
            "joint[1].min_deg",
        ),
        (
            toml_text.replacen("convention = \"mdh\"", "convention = \"xyz\"", 1),
            "convention",
        ),
        // (Axes 1 and 2 parallel used to be refused here; any 6R chain now loads, with the numeric
        // IK solver where no analytic one applies.)
        (
            toml_text.replacen("max_speed_deg_s = 250.0", "max_speed_deg_s = 0.0", 1),
            "joint[1].max_speed_deg_s",
        ),
    ];
    for (i, (text, needle)) in bad.iter().enumerate() {
        let name = format!("bad{i}.toml");
        std::fs::write(dir.join(&name), text).unwrap();
        let o = run_in(&dir, &["robot", "show", "--robot", &name]);
        assert_eq!(o.status.code(), Some(1), "case {i}");
        let err = stderr_line(&o);
        assert!(err.contains(needle), "case {i}: {err}");
        let o = with_stdin(
            &["fk", "--robot", &dir.join(&name).display().to_string()],
            "{\"q\":[0,0,0,0,0,0]}\n",
        );
        assert_eq!(o.status.code(), Some(1));
    }
}

#[test]
fn workspace_command_samples_and_checks_the_path() {
    let dir = tempdir("workspace");
    let o = run_in(&dir, &["workspace", "--samples", "20000", "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["samples"], 20000);
    assert_eq!(v["path"]["inside"], true);
    let csv = std::fs::read_to_string(dir.join("out/workspace.csv")).unwrap();
    assert_eq!(csv.lines().count(), 20001);
    assert!(
        std::fs::read_to_string(dir.join("out/plots/workspace.svg"))
            .unwrap()
            .starts_with("<svg")
    );
    // The same seed draws the same cloud.
    let o = run_in(
        &dir,
        &[
            "workspace",
            "--samples",
            "20000",
            "--quiet",
            "--out",
            "again",
        ],
    );
    assert!(o.status.success());
    assert_eq!(
        csv,
        std::fs::read_to_string(dir.join("again/workspace.csv")).unwrap()
    );
    // A helix far away: outside, and said so.
    std::fs::write(
        dir.join("far.toml"),
        "[workpiece]\nxyz_mm = [700.0, 0.0, 300.0]\n",
    )
    .unwrap();
    let o = run_in(
        &dir,
        &[
            "workspace",
            "far.toml",
            "--samples",
            "20000",
            "--out",
            "far",
        ],
    );
    // Outside: status 3, said so, and the files are still written.
    assert_eq!(o.status.code(), Some(3));
    assert!(stderr_line(&o).contains("leaves the reachable workspace"));
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(text.contains("the path leaves the workspace"), "{text}");
    assert!(dir.join("far/workspace.json").is_file());
    let o = run_in(&dir, &["workspace", "--samples", "0"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr_line(&o).contains("--samples"));
}

#[test]
fn workspace_takes_the_robot_from_the_command_line() {
    let dir = tempdir("workspace-robot");
    let o = run_in(
        &dir,
        &[
            "workspace",
            "--robot",
            "ur5e",
            "--samples",
            "2000",
            "--json",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["robot"], "Universal Robots UR5e");
    // The UR5e reaches farther than the IRB120 (0.94 m from its base frame at most): the cloud says so.
    let far = v["max_distance_from_base_m"].as_f64().unwrap();
    assert!(far > 1.0, "{far}");
    let o = run_in(
        &dir,
        &["workspace", "--robot", "irb9000", "--samples", "10"],
    );
    assert_eq!(o.status.code(), Some(1));
    // The flag's mistake, not the built-in configuration's (it said "examples/paper.toml (built
    // in): robot.preset").
    let line = stderr_line(&o);
    assert!(
        line.contains("irb9000") && !line.contains("paper.toml"),
        "{line}"
    );
    // A chain choice without a URDF to choose from is a mistake, not ignored.
    let o = run_in(
        &dir,
        &["workspace", "--tip-link", "tool0", "--samples", "10"],
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr_line(&o).contains("--robot"), "{}", stderr_line(&o));
}

#[test]
fn dynamics_json_lines_match_pinocchio() {
    let text = include_str!("../../burnish/tests/data/dynamics_pinocchio.json");
    let data: Value = serde_json::from_str(text).unwrap();
    let dir = tempdir("dynamics");
    for model in data["models"].as_array().unwrap() {
        let robot_file = dir.join(format!("{}.toml", model["name"].as_str().unwrap()));
        std::fs::write(&robot_file, model["robot_toml"].as_str().unwrap()).unwrap();
        let mut input = String::new();
        for case in model["cases"].as_array().unwrap() {
            input.push_str(&format!(
                "{{\"q\":{},\"qd\":{},\"qdd\":{}}}\n{{\"q\":{}}}\n",
                case["q"], case["qd"], case["qdd"], case["q"]
            ));
        }
        input.push_str("{\"q\":[0,0,0,0,0,0],\"qd\":[0,0,0,0,0,0]}\n");
        let o = with_stdin(
            &["dynamics", "--robot", robot_file.to_str().unwrap()],
            &input,
        );
        // The last line (qd without qdd) fails: status 1, every other line answered.
        assert_eq!(
            o.status.code(),
            Some(1),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        let lines: Vec<Value> = String::from_utf8(o.stdout)
            .unwrap()
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        let cases = model["cases"].as_array().unwrap();
        assert_eq!(lines.len(), 2 * cases.len() + 1);
        let close = |a: &Value, b: &Value| {
            let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
            (a - b).abs() <= 1e-9 * b.abs().max(1e-3)
        };
        for (k, case) in cases.iter().enumerate() {
            let tau = &lines[2 * k]["tau"];
            for j in 0..6 {
                assert!(
                    close(&tau[j], &case["tau"][j]),
                    "{} case {k} joint {j}",
                    model["name"]
                );
                assert!(close(&lines[2 * k + 1]["gravity"][j], &case["gravity"][j]));
                for c in 0..6 {
                    assert!(close(
                        &lines[2 * k + 1]["mass_matrix"][j][c],
                        &case["mass_matrix"][j][c]
                    ));
                }
            }
        }
        assert!(
            lines.last().unwrap()["error"]
                .as_str()
                .unwrap()
                .contains("qdd")
        );
    }
    // A robot file without inertial data: a one-line error.
    let o = with_stdin(&["robot", "show", "--format", "toml"], "");
    std::fs::write(dir.join("bare.toml"), &o.stdout).unwrap();
    let bare = String::from_utf8(o.stdout).unwrap();
    let stripped: String = bare
        .lines()
        .filter(|l| {
            !l.starts_with("mass_kg") && !l.starts_with("com_mm") && !l.starts_with("inertia_kg_m2")
        })
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(dir.join("bare.toml"), stripped).unwrap();
    let o = with_stdin(
        &[
            "dynamics",
            "--robot",
            dir.join("bare.toml").to_str().unwrap(),
        ],
        "{\"q\":[0,0,0,0,0,0]}\n",
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr_line(&o).contains("inertial data"));
}

#[test]
fn plan_compares_the_methods_and_writes_every_output() {
    let dir = tempdir("fullplan");
    let o = run_in(&dir, &["plan", "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: Value = serde_json::from_slice(&o.stdout).unwrap();
    let methods = s["methods"].as_object().unwrap();
    for name in ["linear", "lspb", "quintic", "bspline", "cartesian"] {
        let m = &methods[name];
        for key in [
            "energy_j",
            "peak_power_w",
            "rms_torque_nm",
            "max_torque_nm",
            "squared_jerk_total_rad2_s5",
            "tcp_deviation",
            "limit_violations",
            "sawtooth_reversals",
        ] {
            assert!(!m[key].is_null(), "{name}.{key} missing");
        }
        let csv = std::fs::read_to_string(dir.join(format!("out/{name}.csv"))).unwrap();
        let header = csv.lines().next().unwrap();
        assert!(header.starts_with("t_s,q1_rad,"), "{header}");
        assert!(
            header.contains("qd1_rad_s,")
                && header.contains("qdd1_rad_s2,")
                && header.ends_with("qddd6_rad_s3")
        );
        assert_eq!(csv.lines().count(), 7502, "7501 samples at 4 ms over 30 s");
        for ext in ["mod", "csv", "json"] {
            assert!(
                dir.join(format!("out/export/{name}.{ext}")).exists(),
                "{name}.{ext}"
            );
        }
        let export = std::fs::read_to_string(dir.join(format!("out/export/{name}.csv"))).unwrap();
        assert!(export.lines().next().unwrap().ends_with("power6_w"));
        // URScript only for UR-class robots unless asked for.
        assert!(!dir.join(format!("out/export/{name}.script")).exists());
        // Joint 2's power is tau * 0 in the paper's experiment: written `0`, never `-0`.
        for text in [&csv, &export] {
            assert!(
                text.lines()
                    .skip(1)
                    .all(|l| l.split(',').all(|x| x != "-0" && x != "-0.0")),
                "{name}: a negative zero"
            );
        }
    }
    // Continuity measured from the data: B-spline C4, quintic C2, LSPB C1, linear C0.
    for (name, class) in [
        ("bspline", "C4"),
        ("quintic", "C2"),
        ("lspb", "C1"),
        ("linear", "C0"),
    ] {
        assert_eq!(methods[name]["continuity"]["class"], class, "{name}");
    }
    // With exact node rates the quintic and the B-spline follow the path to well under a micrometre;
    // LSPB and linear cut corners by a tenth of a millimetre.
    for name in ["quintic", "bspline"] {
        assert!(
            methods[name]["tcp_deviation"]["sync_max_mm"]
                .as_f64()
                .unwrap()
                < 1e-3
        );
    }
    assert!(
        methods["lspb"]["tcp_deviation"]["sync_max_mm"]
            .as_f64()
            .unwrap()
            > 0.01
    );
    // The energy comparison next to the paper's, with the assumptions and the sensitivity study.
    let cmp = &s["energy_comparison"];
    assert_eq!(cmp["paper"].as_array().unwrap().len(), 3);
    assert!(cmp["statement"].as_str().unwrap().contains("0.975"));
    assert!(
        cmp["assumptions"][0]
            .as_str()
            .unwrap()
            .starts_with("ASSUMPTION")
    );
    let sens = &s["energy_sensitivity"];
    assert_eq!(sens["cases"].as_array().unwrap().len(), 17);
    // Plots and the report.
    for plot in [
        "bspline_joints",
        "zoom_joint4",
        "zoom_joint6",
        "joint6_comparison",
        "tcp_path_3d",
        "tcp_deviation",
        "power",
        "energy",
        "workspace",
    ] {
        let svg = std::fs::read_to_string(dir.join(format!("out/plots/{plot}.svg"))).unwrap();
        assert!(svg.starts_with("<svg"), "{plot}");
    }
    let html = std::fs::read_to_string(dir.join("out/report.html")).unwrap();
    assert!(html.contains("Where Burnish departs from the paper") && html.contains("ASSUMPTION"));
    // Self-contained: no external resource is referenced.
    for needle in ["src=\"http", "href=\"http", "url(http", "@import"] {
        assert!(!html.contains(needle), "report references {needle}");
    }
}

#[test]
fn method_list_and_its_errors() {
    let dir = tempdir("methods");
    std::fs::write(
        dir.join("two.toml"),
        "[interpolation]\nmethods = [\"bspline\", \"lspb\"]\n[report]\nhtml = false\nplots = false\n[export]\nrapid = false\n",
    )
    .unwrap();
    let o = run_in(&dir, &["plan", "two.toml", "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(s["methods"].as_object().unwrap().len(), 2);
    assert!(!dir.join("out/report.html").exists() && !dir.join("out/export/bspline.mod").exists());
    assert!(dir.join("out/export/bspline.json").exists());
    for (text, needle) in [
        (
            "[interpolation]\nmethods = [\"spline\"]\n",
            "unknown method \"spline\"",
        ),
        ("[interpolation]\nmethods = []\n", "interpolation.methods"),
        (
            "[interpolation]\nbspline_degree = 4\n",
            "interpolation.bspline_degree",
        ),
        (
            "[interpolation]\nsample_period_ms = 0.0\n",
            "interpolation.sample_period_ms",
        ),
        (
            "[export]\nrapid_module = \"9lives\"\n",
            "export.rapid_module",
        ),
        (
            "[export]\nrapid_module = \"AModuleNameThatIsMuchTooLong\"\n",
            "export.rapid_module",
        ),
        (
            "[energy]\nrelative_change = 1.5\n",
            "energy.relative_change",
        ),
    ] {
        std::fs::write(dir.join("bad.toml"), text).unwrap();
        let o = run_in(&dir, &["plan", "bad.toml", "--out", "bad"]);
        assert_eq!(o.status.code(), Some(1), "{text}");
        assert!(
            stderr_line(&o).contains(needle),
            "{text}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(!dir.join("bad").exists());
    }
}

#[test]
fn the_papers_node_rates_reproduce_its_sawtooth() {
    let dir = tempdir("paperrates");
    let cfg = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/paper-rates.toml"
    ))
    .unwrap();
    std::fs::write(
        dir.join("p.toml"),
        cfg + "[report]\nhtml = false\nplots = false\n",
    )
    .unwrap();
    let o = run_in(&dir, &["plan", "p.toml", "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: Value = serde_json::from_slice(&o.stdout).unwrap();
    let m = &s["methods"];
    let saw = |name: &str| m[name]["sawtooth_total"].as_u64().unwrap();
    let rms = |name: &str| m[name]["tcp_deviation"]["sync_rms_mm"].as_f64().unwrap();
    assert!(
        saw("quintic") > 20 * saw("cartesian"),
        "quintic {} vs reference {}",
        saw("quintic"),
        saw("cartesian")
    );
    assert!(saw("bspline") < saw("quintic") / 5);
    assert!(rms("quintic") > 1.0 && rms("bspline") < rms("quintic") / 5.0);
    // With exact rates (the default) the quintic is as good as the B-spline.
    let o = run_in(&dir, &["plan", "--json", "--out", "exact"]);
    let e: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        e["methods"]["quintic"]["sawtooth_total"],
        e["methods"]["cartesian"]["sawtooth_total"]
    );
}

#[test]
fn interp_matches_scipy_and_closed_forms() {
    let text = include_str!("../../burnish/tests/data/bspline_scipy.json");
    let data: Value = serde_json::from_str(text).unwrap();
    let f = |v: &Value| f64::from_bits(v.as_u64().unwrap());
    for case in data["cases"].as_array().unwrap() {
        let k = case["degree"].as_u64().unwrap() as usize;
        let dim = case["dim"].as_u64().unwrap() as usize;
        let t: Vec<f64> = case["t_bits"].as_array().unwrap().iter().map(f).collect();
        let y: Vec<f64> = case["y_bits"].as_array().unwrap().iter().map(f).collect();
        let rows = |v: &[f64]| v.chunks(dim).map(|c| c.to_vec()).collect::<Vec<_>>();
        let start: Vec<f64> = case["start_bits"]
            .as_array()
            .unwrap()
            .iter()
            .map(f)
            .collect();
        let end: Vec<f64> = case["end_bits"].as_array().unwrap().iter().map(f).collect();
        let names = ["qd", "qdd", "qddd"];
        let ends = |v: &[f64]| {
            let mut m = serde_json::Map::new();
            for (i, c) in v.chunks(dim).enumerate() {
                m.insert(names[i].into(), serde_json::json!(c));
            }
            Value::Object(m)
        };
        let eval: Vec<f64> = case["eval_times_bits"]
            .as_array()
            .unwrap()
            .iter()
            .map(f)
            .collect();
        let input = serde_json::json!({
            "method": "bspline", "degree": k, "t": t, "q": rows(&y),
            "start": ends(&start), "end": ends(&end), "eval": eval, "derivatives": 3,
        });
        let o = with_stdin(&["interp"], &input.to_string());
        assert!(
            o.status.success(),
            "{}: {}",
            case["name"],
            String::from_utf8_lossy(&o.stdout)
        );
        let out: Value = serde_json::from_slice(&o.stdout).unwrap();
        let knots: Vec<f64> = case["knots_bits"]
            .as_array()
            .unwrap()
            .iter()
            .map(f)
            .collect();
        let ours: Vec<f64> = out["knots"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        assert_eq!(ours, knots, "{}", case["name"]);
        assert_eq!(
            out["coefficients"].as_array().unwrap().len(),
            t.len() + k - 1
        );
        for (i, row) in case["coefficients"].as_array().unwrap().iter().enumerate() {
            for c in 0..dim {
                let (a, b) = (
                    out["coefficients"][i][c].as_f64().unwrap(),
                    row[c].as_f64().unwrap(),
                );
                assert!(
                    (a - b).abs() <= 1e-12 * b.abs().max(1.0),
                    "{} coef {i}",
                    case["name"]
                );
            }
        }
        // Values and derivatives 1-3 to 1e-9 of SciPy's evaluation scale.
        for d in 0..=3 {
            for (i, row) in case["derivatives"][d]
                .as_array()
                .unwrap()
                .iter()
                .enumerate()
            {
                for c in 0..dim {
                    let a = out["values"][d][i][c].as_f64().unwrap();
                    let b = row[c].as_f64().unwrap();
                    let scale = case["evaluation_scale"][d][c].as_f64().unwrap().max(1e-300);
                    assert!(
                        (a - b).abs() <= 1e-9 * scale,
                        "{} order {d} point {i}: {a} vs {b}",
                        case["name"]
                    );
                }
            }
        }
    }
    // Quintic: one segment rest to rest is 10 s^3 - 15 s^4 + 6 s^5.
    let input = r#"{"method":"quintic","t":[0,2],"q":[[0],[1]],"qd":[[0],[0]],"qdd":[[0],[0]],"eval":[0,0.5,1,1.5,2],"derivatives":1}"#;
    let out: Value = serde_json::from_slice(&with_stdin(&["interp"], input).stdout).unwrap();
    for (i, &s) in [0.0f64, 0.25, 0.5, 0.75, 1.0].iter().enumerate() {
        let p = 10.0 * s * s * s - 15.0 * s.powi(4) + 6.0 * s.powi(5);
        assert!((out["values"][0][i][0].as_f64().unwrap() - p).abs() < 1e-14);
        let v = (30.0 * s * s - 60.0 * s * s * s + 30.0 * s.powi(4)) / 2.0;
        assert!((out["values"][1][i][0].as_f64().unwrap() - v).abs() < 1e-13);
    }
    // LSPB and linear; errors are a JSON object, a one-line stderr and exit status 1.
    let out: Value = serde_json::from_slice(
        &with_stdin(
            &["interp"],
            r#"{"method":"linear","t":[0,1],"q":[[0,2],[1,4]],"eval":[0.25]}"#,
        )
        .stdout,
    )
    .unwrap();
    assert_eq!(out["values"][0][0], serde_json::json!([0.25, 2.5]));
    for (input, needle) in [
        (
            r#"{"method":"cubic","t":[0,1],"q":[[0],[1]],"eval":[0]}"#,
            "method",
        ),
        (
            r#"{"method":"linear","t":[0,1],"q":[[0],[1]],"eval":[2]}"#,
            "eval[0]",
        ),
        (
            r#"{"method":"linear","t":[1,0],"q":[[0],[1]],"eval":[0.5]}"#,
            "strictly increasing",
        ),
        (
            r#"{"method":"linear","t":[0,1],"q":[[0],[1,2]],"eval":[0.5]}"#,
            "q[1]",
        ),
        (
            r#"{"method":"bspline","degree":4,"t":[0,1],"q":[[0],[1]],"eval":[0.5]}"#,
            "degree",
        ),
        (
            r#"{"method":"linear","t":[0],"q":[[0]],"eval":[0]}"#,
            "at least 2",
        ),
        (
            r#"{"method":"linear","t":[0,1],"q":[[0],[1]],"eval":[0],"bogus":1}"#,
            "unknown field",
        ),
        ("not json", "input"),
    ] {
        let o = with_stdin(&["interp"], input);
        assert_eq!(o.status.code(), Some(1), "{input}");
        let v: Value = serde_json::from_slice(&o.stdout).unwrap();
        assert!(
            v["error"].as_str().unwrap().contains(needle),
            "{input}: {v}"
        );
        stderr_line(&o);
    }
}

#[path = "../../burnish-report/tests/browser/mod.rs"]
mod browser;

/// The report that `burnish plan` writes, opened in headless Chromium as a user would: it loads
/// without errors or network requests, its animation advances, and switching the method works.
#[test]
fn the_plan_report_passes_its_browser_self_test() {
    let Some(bin) = browser::chromium() else {
        return;
    };
    let dir = tempdir("reportbrowser");
    let o = run_in(&dir, &["plan", "--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (verdict, pretty) =
        browser::self_test_file(&bin, &dir, &dir.join("out/report.html"), "plan");
    assert_eq!(verdict["errors"], Value::Array(vec![]), "{pretty}");
    for name in [
        "no_errors",
        "scene_parsed",
        "drawn",
        "animation_advanced",
        "method_switch",
        "slider_sets_time",
        "orbit",
        "zoom",
        "no_network",
    ] {
        assert!(
            browser::passed(&verdict, name),
            "check {name} failed:\n{pretty}"
        );
    }
    let methods = verdict["checks"]["scene_parsed"]["methods"]
        .as_array()
        .unwrap()
        .len();
    assert_eq!(methods, 5, "{pretty}");
    assert_eq!(verdict["ok"], Value::Bool(true), "{pretty}");
}

#[test]
fn robot_show_gives_the_masses_the_dynamics_uses() {
    // twisted.urdf's moving links with what hangs on them (the inertials written by
    // tools/refgen/robots_pinocchio.py): l2 with its fixed mount, l3 with the camera and the reel
    // and its cap beyond an off-chain revolute joint, l6 with the flange and the prismatic finger.
    let dir = std::env::temp_dir();
    let urdf =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../burnish/tests/data/urdf/twisted.urdf");
    let urdf = urdf.display().to_string();
    let want = [
        4.1,
        6.3 + 0.8,
        3.2 + 0.35 + 0.6 + 0.2,
        1.9,
        1.1,
        0.4 + 0.25 + 0.15,
    ];
    let o = run_in(&dir, &["robot", "show", "--robot", &urdf, "--json"]);
    assert!(o.status.success());
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    for (j, w) in v["joints"].as_array().unwrap().iter().zip(want) {
        let m = j["mass_kg"].as_f64().unwrap();
        assert!((m - w).abs() < 1e-12, "{}: {m} against {w}", j["name"]);
    }
    assert!(v["payload_kg"].is_null());
    let o = run_in(&dir, &["robot", "show", "--robot", &urdf]);
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(
        text.contains("mass   links 1..6 = 4.100, 7.100, 4.350, 1.900, 1.100, 0.800 kg\n"),
        "{text}"
    );
    // A preset without inertial data says so.
    let o = run_in(&dir, &["robot", "show", "--robot", "kr6-r900-2"]);
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(text.contains("= -, -, -, -, -, - kg (incomplete"), "{text}");
    let o = run_in(&dir, &["robot", "show", "--robot", "kr6-r900-2", "--json"]);
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["joints"][0]["mass_kg"].is_null() && v["has_inertia"] == false);
}

#[test]
fn robot_presets_urdfs_and_their_ik_solvers() {
    let dir = std::env::temp_dir();
    let o = run_in(&dir, &["robot", "list"]);
    assert!(o.status.success());
    let list = String::from_utf8(o.stdout).unwrap();
    for name in ["irb120", "kr6-r900-2", "ur5e", "ur10e", "gp7"] {
        assert!(list.lines().any(|l| l == name), "{list}");
    }
    for (robot, solver) in [("ur5e", "ur"), ("irb4600-60-205", "opw")] {
        let o = run_in(&dir, &["robot", "show", "--robot", robot, "--json"]);
        assert!(o.status.success());
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(v["solver"], solver);
        assert_eq!(v["ik_check"]["recovered"], v["ik_check"]["configurations"]);
        if solver == "opw" {
            assert!((v["opw"]["c2"].as_f64().unwrap() - 0.9).abs() < 1e-9);
        } else {
            assert!(v["opw"].is_null() && v["detection"]["not_opw"].is_string());
        }
    }
    // A URDF by path, its tip chosen; FK and IK through it.
    let urdf =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../burnish/tests/data/urdf/ur5e_ros.urdf");
    let urdf = urdf.display().to_string();
    let o = with_stdin(&["fk", "--robot", &urdf], "{\"q\":[0,0,0,0,0,0]}\n");
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr_line(&o).contains("tip_link"), "{}", stderr_line(&o));
    let o = with_stdin(
        &["fk", "--robot", &urdf, "--tip-link", "tool0"],
        "{\"q\":[0.1,-1.2,1.0,0.3,0.5,-0.7]}\n",
    );
    assert!(o.status.success());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let pose = v["pose"].clone();
    let o = with_stdin(
        &["ik", "--robot", &urdf, "--tip-link", "tool0"],
        &format!("{}\n", serde_json::json!({ "pose": pose })),
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let sols = v["solutions"].as_array().unwrap();
    // Without a seed every in-range representative: the UR's +-360 deg joints double up.
    assert!(sols.len() > 8, "{}", sols.len());
    // Links only go with a URDF; an unknown preset lists the presets.
    let o = run_in(
        &dir,
        &["robot", "show", "--robot", "ur5e", "--tip-link", "tool0"],
    );
    assert_eq!(o.status.code(), Some(1));
    let o = run_in(&dir, &["robot", "show", "--robot", "ur6"]);
    assert!(stderr_line(&o).contains("ur5e"));
    // Dynamics on a preset without inertia says what to add.
    let o = with_stdin(&["dynamics", "--robot", "gp7"], "{\"q\":[0,0,0,0,0,0]}\n");
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr_line(&o).contains("<inertial>"));
}

#[test]
fn process_on_the_panel_colours_the_part_and_fills_the_summary() {
    // Issue 13 item 3 on the example panel: the removal per vertex of the mesh, in summary.json and as
    // each method's colouring of the part in the report's 3D view.
    let dir = tempdir("process-panel");
    let examples = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    std::fs::copy(examples.join("panel.stl"), dir.join("panel.stl")).unwrap();
    let mut toml = std::fs::read_to_string(examples.join("panel.toml")).unwrap();
    toml.push_str(
        "\n[interpolation]\nmethods = [\"bspline\", \"cartesian\"]\n[energy]\nenabled = false\n\
         [process]\nfootprint = \"gaussian\"\nsigma_mm = 3.0\npeak_rate_um_s = 1.0\n",
    );
    std::fs::write(dir.join("panel.toml"), toml).unwrap();
    let o = run_in(&dir, &["plan", "panel.toml", "--quiet", "--out", "out"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/summary.json")).unwrap())
            .unwrap();
    for m in ["bspline", "cartesian"] {
        let r = &v["methods"][m]["removal"];
        assert_eq!(r["surface"], "mesh", "{m}: {r}");
        assert!(r["mean_um"].as_f64().unwrap_or(0.0) > 0.0, "{m}: {r}");
    }
    let html = std::fs::read_to_string(dir.join("out/report.html")).unwrap();
    for label in [
        "removal depth: quintic B-spline",
        "removal depth: Cartesian reference",
    ] {
        assert!(html.contains(label), "the report lacks {label:?}");
    }
}

#[test]
fn the_schedule_example_follows_its_scheduled_feed_and_says_so() {
    // Issue 13 item 4 as a user runs it: examples/panel-schedule.toml schedules the feed for a
    // uniform 0.5 um on the panel; the timing follows it within the limits.
    let dir = tempdir("panel-schedule");
    let examples = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    for f in ["panel.stl", "panel-schedule.toml"] {
        std::fs::copy(examples.join(f), dir.join(f)).unwrap();
    }
    let o = run_in(&dir, &["plan", "panel-schedule.toml", "--out", "out"]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        stdout.contains("feed schedule: target uniform 0.5000 um"),
        "{stdout}"
    );
    assert!(stdout.contains("residual RMS [um]"), "{stdout}");
    let v: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/summary.json")).unwrap())
            .unwrap();
    let s = &v["schedule"];
    let [lo, hi] = [0, 1].map(|k| s["planned"]["feed_range_mm_s"][k].as_f64().unwrap());
    assert!(lo >= 4.0 - 1e-9 && hi <= 40.0 + 1e-9, "{s}");
    assert!(s["scheduled_duration_s"].as_f64() > s["unscheduled_duration_s"].as_f64());
    for m in ["bspline", "cartesian"] {
        let r = &v["methods"][m]["removal"];
        let mean = r["residual"]["mean_depth_um"].as_f64().unwrap();
        assert!((mean - 0.5).abs() < 0.05, "{m}: mean {mean} um");
        assert_eq!(
            v["methods"][m]["limit_violations"]
                .as_array()
                .unwrap()
                .len(),
            0
        );
        for plot in ["removal", "residual"] {
            let svg =
                std::fs::read_to_string(dir.join(format!("out/plots/{plot}_{m}.svg"))).unwrap();
            assert!(svg.starts_with("<svg"), "{plot}_{m}.svg");
        }
    }
    let feed = std::fs::read_to_string(dir.join("out/plots/feed.svg")).unwrap();
    assert!(
        feed.contains("scheduled feed"),
        "the feed plot lacks the schedule"
    );
}

#[test]
fn a_ur5e_plan_writes_urscript_programs_and_they_can_be_switched_off() {
    // examples/panel-ur5e.toml as a user runs it: the panel's boundary path on a UR5e at a constant
    // feed, out to URScript. (With its 80 deg/s2 the automatic grid's first grids leave a segment at
    // rest at both ends: the timing was refused as infeasible until a finer grid was tried.)
    let dir = tempdir("urscript");
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    for f in ["panel.stl", "panel-ur5e.toml"] {
        std::fs::copy(root.join(f), dir.join(f)).unwrap();
    }
    let o = run_in(&dir, &["plan", "panel-ur5e.toml", "--out", "o", "-q"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("o/summary.json")).unwrap())
            .unwrap();
    for name in ["linear", "lspb", "quintic", "bspline", "cartesian"] {
        assert!(
            !dir.join(format!("o/export/{name}.mod")).exists(),
            "no RAPID for a UR arm by default"
        );
        let text = std::fs::read_to_string(dir.join(format!("o/export/{name}.script"))).unwrap();
        let parsed = burnish_report::export::parse_urscript(&text).unwrap();
        assert_eq!(parsed.program, format!("burnish_path_{name}"));
        assert!(parsed.stops && parsed.approach.is_some());
        assert!(text.contains("Universal Robots UR5e"), "{name}");
        // The servoj times add up to the method's duration, to within one 2 ms control step.
        let duration = summary["methods"][name]["duration_s"].as_f64().unwrap();
        let total: f64 = parsed.servoj.iter().map(|s| s.1).sum();
        assert!(
            (total - duration).abs() <= 0.002,
            "{name}: {total} against {duration}"
        );
    }
    // Off by the key; a bad period named by its key, before anything is written.
    let config = std::fs::read_to_string(dir.join("panel-ur5e.toml")).unwrap();
    let off = config.replace("[export]", "[export]\nurscript = false\nrapid = true");
    std::fs::write(dir.join("off.toml"), off).unwrap();
    let o = run_in(&dir, &["plan", "off.toml", "--out", "off", "-q"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!dir.join("off/export/bspline.script").exists());
    assert!(dir.join("off/export/bspline.mod").exists(), "rapid = true");
    assert!(dir.join("off/export/bspline.json").exists());
    let bad = config.replace("urscript_period_ms = 8.0", "urscript_period_ms = 5.0");
    assert_ne!(bad, config);
    std::fs::write(dir.join("bad.toml"), bad).unwrap();
    let o = run_in(&dir, &["plan", "bad.toml", "--out", "bad", "-q"]);
    assert_eq!(o.status.code(), Some(1));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("export.urscript_period_ms") && e.contains("got 5"),
        "{e}"
    );
    assert!(!dir.join("bad").exists());
}
