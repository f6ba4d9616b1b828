//! The hostile-input probe's reproductions (../shared/reference/robustness-defects.md, D1-D25), each
//! turned into a test of the behaviour that replaced the defect, plus further hostile cases.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

mod common;
use common::{TempDir, bin, run_in};

fn tempdir(name: &str) -> TempDir {
    common::tempdir("robust", name)
}

fn with_stdin_bytes(args: &[&str], input: &[u8]) -> Output {
    let mut child = bin()
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let _ = child.stdin.take().unwrap().write_all(input);
    child.wait_with_output().unwrap()
}

/// Exactly one line on stderr, starting with `error: `; returned without the prefix.
fn error_line(o: &Output) -> String {
    let s = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(s.trim_end().lines().count(), 1, "not one line: {s:?}");
    assert!(s.starts_with("error: "), "{s:?}");
    s.trim_end().trim_start_matches("error: ").to_string()
}

fn lines(o: &Output) -> Vec<Value> {
    String::from_utf8(o.stdout.clone())
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

/// Every file below `dir`, relative, sorted, with its contents.
fn snapshot(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    fn walk(root: &Path, dir: &Path, out: &mut Vec<(PathBuf, Vec<u8>)>) {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                out.push((
                    p.strip_prefix(root).unwrap().to_path_buf(),
                    std::fs::read(&p).unwrap_or_default(),
                ));
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, dir, &mut out);
    out.sort();
    out
}

/// Names in `dir` that belong to Burnish's staging or backup folders.
fn debris(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().to_string())
        .filter(|n| n.contains(".burnish-staging-") || n.contains(".burnish-old-"))
        .collect()
}

const R80: &str = "[path]\ntype = \"helix\"\nradius_mm = 80.0\n";

#[test]
fn d1_a_failing_run_leaves_the_output_as_it_was() {
    let dir = tempdir("d1");
    // A run that fails after the computation: an output name the staging cannot hold is not
    // possible any more (the folder is swapped whole), so make the failure a RAPID export of a
    // trajectory outside the joint range, written with --allow-violations.
    assert!(run_in(&dir, &["plan", "--out", "d", "-q"]).status.success());
    let before = snapshot(&dir.join("d"));
    std::fs::write(
        dir.join("v.toml"),
        "[path]\ntype = \"helix\"\npitch_mm = 0.001\nturns = 1e4\n",
    )
    .unwrap();
    let o = run_in(
        &dir,
        &["plan", "v.toml", "--out", "d", "-q", "--allow-violations"],
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(error_line(&o).contains("RAPID export"), "{o:?}");
    assert_eq!(snapshot(&dir.join("d")), before);
    assert!(debris(&dir).is_empty());
    // The probe's cases: files and folders of the old output in the way of new ones.
    std::fs::remove_dir_all(dir.join("d/export")).unwrap();
    std::fs::write(dir.join("d/export"), "x").unwrap();
    std::fs::remove_dir_all(dir.join("d/plots")).unwrap();
    std::fs::write(dir.join("d/plots"), "x").unwrap();
    std::fs::remove_file(dir.join("d/report.html")).unwrap();
    std::fs::create_dir(dir.join("d/report.html")).unwrap();
    std::fs::write(dir.join("r80.toml"), R80).unwrap();
    let o = run_in(&dir, &["plan", "r80.toml", "--out", "d", "-q"]);
    assert!(o.status.success(), "{o:?}");
    let summary = std::fs::read_to_string(dir.join("d/summary.json")).unwrap();
    let report = std::fs::read_to_string(dir.join("d/report.html")).unwrap();
    assert!(summary.contains("\"radius_mm\": 80.0"));
    assert!(report.contains("helix r = 80.000 mm"));
    assert!(dir.join("d/export").is_dir() && dir.join("d/plots").is_dir());
}

/// Starts a slow plan, waits until its staging folder exists, sends `signal`.
fn interrupt(dir: &Path, out: &str, signal: &str) -> Output {
    std::fs::write(
        dir.join("slow.toml"),
        "[interpolation]\nsample_period_ms = 0.4\n",
    )
    .unwrap();
    let child = bin()
        .current_dir(dir)
        .args(["plan", "slow.toml", "--out", out, "-q"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let staging = format!(".{out}.burnish-staging-{}", child.id());
    while !dir.join(&staging).exists() {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no staging folder"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    std::thread::sleep(Duration::from_millis(100));
    let killed = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    child.wait_with_output().unwrap()
}

#[test]
fn d2_a_signal_leaves_no_staging_folder_and_the_old_output_whole() {
    let dir = tempdir("d2");
    // Into a folder that did not exist: it still does not, and nothing is left beside it.
    let o = interrupt(&dir, "fresh", "-INT");
    assert_eq!(o.status.code(), Some(130), "{o:?}");
    assert!(!dir.join("fresh").exists());
    assert!(debris(&dir).is_empty(), "{:?}", debris(&dir));
    // Over an earlier run: SIGTERM leaves it byte for byte.
    assert!(
        run_in(&dir, &["plan", "--out", "old", "-q"])
            .status
            .success()
    );
    let before = snapshot(&dir.join("old"));
    let o = interrupt(&dir, "old", "-TERM");
    assert_eq!(o.status.code(), Some(143), "{o:?}");
    assert_eq!(snapshot(&dir.join("old")), before);
    assert!(debris(&dir).is_empty());
    // SIGKILL cannot be caught: the staging folder stays, and the next run removes it.
    let o = interrupt(&dir, "old", "-KILL");
    assert_eq!(o.status.code(), None);
    assert_eq!(debris(&dir).len(), 1);
    assert_eq!(snapshot(&dir.join("old")), before);
    assert!(
        run_in(&dir, &["plan", "--out", "old", "-q"])
            .status
            .success()
    );
    assert!(debris(&dir).is_empty());
}

#[test]
fn d3_a_closed_stdout_is_quiet_and_a_full_one_is_an_error() {
    let dir = tempdir("d3");
    for args in [
        &["robot", "show", "--format", "toml"][..],
        &["plan", "--print-config"][..],
        &["plan", "--out", "p"][..],
        &["workspace", "--samples", "20000", "--out", "w"][..],
    ] {
        let mut child = bin()
            .current_dir(&dir)
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // Close the reading end at once: every write fails with a broken pipe.
        drop(child.stdout.take());
        let o = child.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(0), "{args:?}: {o:?}");
        assert!(o.stderr.is_empty(), "{args:?}: {o:?}");
    }
    assert!(dir.join("p/summary.json").is_file());
    if Path::new("/dev/full").exists() {
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let o = bin()
            .current_dir(&dir)
            .args(["plan", "--out", "f"])
            .stdout(full)
            .stderr(Stdio::piped())
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(1));
        assert!(error_line(&o).contains("No space left"));
    }
}

#[test]
fn d4_d5_d25_counts_are_bounded_before_anything_is_allocated() {
    let dir = tempdir("d4");
    for (toml, key) in [
        ("[timing]\nspeed_mm_s = 1e-9\n", "timing.speed_mm_s"),
        (
            "[timing]\nspeed_mm_s = 0.001\n",
            "interpolation.sample_period_ms",
        ),
        (
            "[timing]\nlaw = \"duration\"\nduration_s = 1e9\n",
            "timing.duration_s",
        ),
        (
            "[path]\ntype = \"arc\"\nradius_mm = 100.0\nsweep_deg = 1e6\n[timing]\nlaw = \"tcp-speed\"\n",
            "interpolation.sample_period_ms",
        ),
        (
            "[interpolation]\nsample_period_ms = 0.01\n",
            "interpolation.sample_period_ms",
        ),
        (
            "[interpolation]\nlimit_check_period_ms = 0.001\n",
            "interpolation.limit_check_period_ms",
        ),
        ("[nodes]\ncount = 10000000\n", "nodes.count"),
        ("[nodes]\ncount = 18446744073709551615\n", "nodes.count"),
        ("[nodes]\ncount = 1\n", "nodes.count"),
        (
            "[report]\nworkspace_samples = 100000000\n",
            "report.workspace_samples",
        ),
        (
            "[report]\nanimation_period_ms = 1.0\n[timing]\nspeed_mm_s = 0.03\n",
            "report.animation_period_ms",
        ),
        (
            "[export]\nrapid_period_ms = 1.0\n[timing]\nspeed_mm_s = 0.2\n",
            "export.rapid_period_ms",
        ),
        (
            "[interpolation]\nsample_period_ms = 1e9\n",
            "interpolation.sample_period_ms",
        ),
    ] {
        std::fs::write(dir.join("c.toml"), toml).unwrap();
        let start = Instant::now();
        let o = run_in(&dir, &["plan", "c.toml", "--out", "o"]);
        assert_eq!(o.status.code(), Some(1), "{toml}: {o:?}");
        let line = error_line(&o);
        assert!(
            line.starts_with(&format!("c.toml: {key}: ")),
            "{toml}: {line}"
        );
        assert!(
            start.elapsed() < Duration::from_secs(5),
            "{toml}: checked late"
        );
        assert!(!dir.join("o").exists());
    }
    for samples in ["0", "18446744073709551615", "10000001"] {
        let o = run_in(&dir, &["workspace", "--samples", samples, "--out", "o"]);
        assert_eq!(o.status.code(), Some(1));
        assert!(error_line(&o).contains("--samples"));
    }
}

#[test]
fn d6_fixed_length_arrays_are_exact() {
    let dir = tempdir("d6");
    for (toml, what) in [
        (
            "[workpiece]\nxyz_mm = [200.0, 300.0, 400.0, \"junk\", {a=1}]\n",
            "expected 3 numbers, got 5",
        ),
        (
            "[workpiece]\nxyz_mm = [200.0, 300.0, 400.0, 1.0]\n",
            "expected 3 numbers, got 4",
        ),
        (
            "[nodes]\nstart_reference_deg = [0, 0, 0, 0, 0, 0, 0]\n",
            "expected 6 numbers, got 7",
        ),
        (
            "[workpiece]\nxyz_mm = [200.0, 300.0]\n",
            "expected 3 numbers, got 2",
        ),
    ] {
        std::fs::write(dir.join("c.toml"), toml).unwrap();
        let o = run_in(&dir, &["plan", "c.toml", "--print-config"]);
        assert_eq!(o.status.code(), Some(1));
        let line = error_line(&o);
        assert!(
            line.contains("c.toml, line 2") && line.contains(what),
            "{line}"
        );
    }
}

#[test]
fn d7_d8_d20_d21_every_line_gets_one_numbered_answer() {
    let mut input =
        b"{\"q\":[0,0,0,0,0,0]}\n\xff\n{\"q\":[1,2,3,4,5]}\n{\"q\":[0,0,0,0,0,0,0]}\n".to_vec();
    input.extend(vec![b' '; jsonl_max() + 5]);
    input.extend(b"\n{\"q\":[0,0,0,0,0,0]}\n");
    let o = with_stdin_bytes(&["fk"], &input);
    assert_eq!(o.status.code(), Some(1), "a failed line makes the status 1");
    let out = lines(&o);
    assert_eq!(out.len(), 6);
    assert!(out[0]["pose"].is_array() && out[5]["pose"].is_array());
    let err = |i: usize| out[i]["error"].as_str().unwrap().to_string();
    assert!(err(1).starts_with("line 2: not valid UTF-8"));
    assert!(
        err(2).starts_with("line 3: expected 6 numbers, got 5"),
        "{}",
        err(2)
    );
    assert!(
        err(3).starts_with("line 4: expected 6 numbers, got 7"),
        "{}",
        err(3)
    );
    assert!(err(4).starts_with("line 5: longer than"), "{}", err(4));
    let o = with_stdin_bytes(&["fk"], b"garbage\n");
    assert_eq!(o.status.code(), Some(1));
    let o = with_stdin_bytes(&["fk"], b"{\"q\":[0,0,0,0,0,0]}\n");
    assert_eq!(o.status.code(), Some(0));
    let o = with_stdin_bytes(
        &["ik"],
        b"{\"pose\":[[1,0,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}\n",
    );
    assert!(
        lines(&o)[0]["error"]
            .as_str()
            .unwrap()
            .contains("row 0: expected 4 numbers, got 5")
    );
}

fn jsonl_max() -> usize {
    1 << 20
}

#[test]
fn d9_energy_skipped_is_said_everywhere() {
    let dir = tempdir("d9");
    let robots = Path::new(env!("CARGO_MANIFEST_DIR")).join("../burnish/robots/irb120-dh.toml");
    std::fs::write(
        dir.join("e.toml"),
        format!(
            "[robot]\nfile = \"{}\"\n[energy]\nenabled = true\n",
            robots.display()
        ),
    )
    .unwrap();
    let o = run_in(&dir, &["plan", "e.toml", "--out", "o"]);
    assert!(o.status.success(), "{o:?}");
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(text.contains("energy not computed") && text.contains("inertial data"));
    let s: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("o/summary.json")).unwrap())
            .unwrap();
    assert_eq!(s["energy"]["computed"], false);
    assert!(s["energy"]["reason"].as_str().unwrap().contains("mass_kg"));
    let report = std::fs::read_to_string(dir.join("o/report.html")).unwrap();
    assert!(report.contains("Energy was not computed"));
}

#[test]
fn d10_d11_non_finite_results_are_errors() {
    let dir = tempdir("d10");
    std::fs::write(
        dir.join("sing.toml"),
        "[path]\ntype = \"line\"\nstart_mm = [324.0, 0.0, 630.0]\nend_mm = [424.0, 0.0, 630.0]\n\
         [workpiece]\nxyz_mm = [0.0, 0.0, 0.0]\n[timing]\nlaw = \"tcp-speed\"\nspeed_mm_s = 10.0\n\
         [nodes]\ncount = 71\nmax_condition = 1e300\n",
    )
    .unwrap();
    let o = run_in(&dir, &["plan", "sing.toml", "--out", "o"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(error_line(&o).contains("node 35 is near-singular: condition number inf"));
    assert!(!dir.join("o").exists());
    let o = with_stdin_bytes(
        &["dynamics"],
        b"{\"q\":[0,0,0,0,0,0],\"qd\":[1e160,1e160,0,0,0,0],\"qdd\":[0,0,0,0,0,0]}\n",
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(lines(&o)[0]["error"].as_str().unwrap().contains("is NaN"));
}

#[test]
fn d12_a_limit_violation_is_status_3_and_withholds_the_controller_exports() {
    let dir = tempdir("d12");
    std::fs::write(
        dir.join("v.toml"),
        "[path]\ntype = \"helix\"\npitch_mm = 0.001\nturns = 1e4\n[export]\nrapid = false\n",
    )
    .unwrap();
    let o = run_in(&dir, &["plan", "v.toml", "--out", "o", "-q"]);
    assert_eq!(o.status.code(), Some(3), "{o:?}");
    assert!(error_line(&o).contains("break joint limits"));
    assert!(dir.join("o/summary.json").is_file() && dir.join("o/report.html").is_file());
    assert!(!dir.join("o/export").exists());
    let report = std::fs::read_to_string(dir.join("o/report.html")).unwrap();
    assert!(report.contains("No controller exports"));
    let o = run_in(
        &dir,
        &["plan", "v.toml", "--out", "o", "-q", "--allow-violations"],
    );
    assert_eq!(o.status.code(), Some(3));
    assert!(dir.join("o/export/quintic.csv").is_file());
}

#[test]
fn d13_no_file_of_an_earlier_run_survives() {
    let dir = tempdir("d13");
    assert!(run_in(&dir, &["plan", "--out", "o", "-q"]).status.success());
    std::fs::write(
        dir.join("lin.toml"),
        format!("{R80}[interpolation]\nmethods = [\"linear\"]\n"),
    )
    .unwrap();
    assert!(
        run_in(&dir, &["plan", "lin.toml", "--out", "o", "-q"])
            .status
            .success()
    );
    let mut names: Vec<String> = std::fs::read_dir(dir.join("o/export"))
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().to_string())
        .collect();
    names.sort();
    assert_eq!(names, ["linear.csv", "linear.json", "linear.mod"]);
    // A folder Burnish did not write is refused, and replaced whole with --force.
    std::fs::create_dir(dir.join("mine")).unwrap();
    std::fs::write(dir.join("mine/notes.txt"), "mine").unwrap();
    let o = run_in(&dir, &["plan", "--out", "mine", "-q"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(error_line(&o).contains("--force"));
    assert!(dir.join("mine/notes.txt").is_file());
    assert!(
        run_in(&dir, &["plan", "--out", "mine", "-q", "--force"])
            .status
            .success()
    );
    assert!(!dir.join("mine/notes.txt").exists());
    // Never the working directory, never a file.
    let o = run_in(&dir, &["plan", "--out", ".", "-q", "--force"]);
    assert!(error_line(&o).contains("working directory"));
    let o = run_in(&dir, &["plan", "--out", "lin.toml", "-q", "--force"]);
    assert!(error_line(&o).contains("not a folder"));
}

#[test]
fn d14_relative_files_resolve_against_the_configuration_folder() {
    let dir = tempdir("d14");
    std::fs::create_dir(dir.join("cfg")).unwrap();
    let rosi =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../burnish/robots/irb120-rosi-inertia.toml");
    std::fs::copy(rosi, dir.join("cfg/rosi.toml")).unwrap();
    std::fs::write(
        dir.join("cfg/c.toml"),
        "[energy]\ninertia_sets = [\"rosi.toml\"]\n[robot]\nfile = \"rosi.toml\"\n",
    )
    .unwrap();
    // Run from elsewhere: both files are found next to the configuration.
    let o = bin()
        .current_dir("/")
        .args([
            "plan",
            dir.join("cfg/c.toml").to_str().unwrap(),
            "--out",
            dir.join("o").to_str().unwrap(),
            "-q",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{o:?}");
}

#[test]
fn d15_d16_d17_messages_name_the_key_in_its_unit_shortened_and_escaped() {
    let dir = tempdir("d15");
    let check = |toml: &str, expect: &[&str]| {
        std::fs::write(dir.join("c.toml"), toml).unwrap();
        let o = run_in(&dir, &["plan", "c.toml", "--out", "o"]);
        assert_eq!(o.status.code(), Some(1), "{toml}");
        let line = error_line(&o);
        for e in expect {
            assert!(line.contains(e), "{toml}: {line}");
        }
        assert!(line.len() < 600, "{line}");
        line
    };
    // D15: [path] without a type is the helix; keys of other types are named.
    std::fs::write(dir.join("p.toml"), "[path]\nradius_mm = 80.0\n").unwrap();
    let o = run_in(&dir, &["plan", "p.toml", "--print-config"]);
    assert!(o.status.success());
    assert!(
        String::from_utf8(o.stdout)
            .unwrap()
            .contains("type = \"helix\"")
    );
    check(
        "[path]\ntype = \"line\"\nstart_mm = [0, 0, 0]\nend_mm = [1, 0, 0]\nradius_mm = 80.0\n",
        &["path.radius_mm: not a key of path type \"line\""],
    );
    check("[path]\nradius_mm = \"a\"\n", &["line 2", "radius_mm"]);
    // D16: values in the key's unit, exactly.
    check("[path]\nradius_mm = -1.0\n", &["path.radius_mm", "got -1"]);
    check("[path]\npitch_mm = -2.5\n", &["path.pitch_mm", "got -2.5"]);
    check(
        "[timing]\nspeed_mm_s = -3.0\n",
        &["timing.speed_mm_s", "got -3"],
    );
    check("[nodes]\nmax_step_deg = 0.001\n", &["max step 0.001 deg"]);
    // D17: long values shortened, huge numbers short, control characters escaped.
    let long = format!("[export]\nrapid_module = \"{}\"\n", "a-".repeat(50_000));
    check(&long, &["export.rapid_module", "more characters"]);
    check(
        &format!("x = {}\n", "[".repeat(50_000)),
        &["c.toml, line 1"],
    );
    check(
        "[workpiece]\nxyz_mm = [1e308, 1e308, 1e308]\n",
        &["1e308 mm", "workpiece.xyz_mm[0]"],
    );
    let line = check("[robot]\npreset = \"a\0b\"\n", &["\\u{0}"]);
    assert!(!line.contains('\0'));
    // A mistyped float is quoted as written, not in its 301 digits; a mistyped section is "a
    // table", not the Rust struct behind it.
    let line = check(
        "[robot]\npreset = 1e300\n",
        &["line 2", "floating point `1e300`, expected a string"],
    );
    assert!(line.len() < 120, "{line}");
    check("[robot]\npreset = -1e-300\n", &["floating point `-1e-300`"]);
    let line = check("robot = 5\n", &["line 1", "expected a table"]);
    assert!(!line.contains("struct"), "{line}");
}

#[test]
fn json_requests_say_object_not_the_rust_struct() {
    let limits = r#"{"s":[0,1],"q":[[0,0,0,0,0,0],[1,1,1,1,1,1]],"limits":5}"#;
    let start = r#"{"method":"bspline","t":[0,1],"q":[[0],[1]],"start":5}"#;
    let surface = r#"{"tool":{"footprint":"flat","radius_mm":5},"surface":5}"#;
    for (command, request) in [("topp", limits), ("interp", start), ("removal", surface)] {
        let o = with_stdin_bytes(&[command], request.as_bytes());
        assert_eq!(o.status.code(), Some(1), "{command}");
        let line = error_line(&o);
        assert!(
            line.contains("expected an object") && !line.contains("struct"),
            "{command}: {line}"
        );
    }
    let o = with_stdin_bytes(&["fk"], b"5\n{\"q\":5}\n");
    let answers = lines(&o);
    assert!(
        answers.iter().all(|a| !a.to_string().contains("struct")),
        "{answers:?}"
    );
}

#[test]
fn d18_a_singular_reference_sample_is_called_a_sample() {
    let dir = tempdir("d18");
    std::fs::write(
        dir.join("c.toml"),
        "[path]\ntype = \"line\"\nstart_mm = [72.0, -50.0, 500.0]\nend_mm = [72.0, 50.0, 500.0]\n\
         [workpiece]\nxyz_mm = [0.0, 0.0, 0.0]\n[timing]\nlaw = \"tcp-speed\"\nspeed_mm_s = 10.0\n\
         [nodes]\ncount = 70\n",
    )
    .unwrap();
    let o = run_in(&dir, &["plan", "c.toml", "--out", "o"]);
    assert_eq!(o.status.code(), Some(1));
    let line = error_line(&o);
    assert!(
        line.contains("Cartesian reference at t = ") && line.contains("(sample "),
        "{line}"
    );
    assert!(!line.contains("node"), "{line}");
}

#[test]
fn d19_too_short_motions_are_named_as_such() {
    let dir = tempdir("d19");
    for (toml, key) in [
        ("[timing]\nspeed_mm_s = 1e9\n", "timing.speed_mm_s"),
        ("[path]\nturns = 1e-9\n", "timing.speed_mm_s"),
        (
            "[timing]\nlaw = \"duration\"\nduration_s = 1e-6\n",
            "timing.duration_s",
        ),
    ] {
        std::fs::write(dir.join("c.toml"), toml).unwrap();
        let o = run_in(&dir, &["plan", "c.toml", "--out", "o"]);
        let line = error_line(&o);
        assert!(
            line.contains(key) && line.contains("at least 0.001 s"),
            "{line}"
        );
    }
}

#[test]
fn d22_interp_answers_json_on_every_failure() {
    let o = with_stdin_bytes(
        &["interp"],
        b"{\"method\":\"linear\",\"t\":[0,1],\"q\":[[0],[1]],\"eval\":[0.5]} \xff",
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(lines(&o)[0]["error"].as_str().unwrap().contains("UTF-8"));
    let o = with_stdin_bytes(&["interp"], b"");
    assert_eq!(o.status.code(), Some(1));
    assert!(lines(&o)[0]["error"].is_string());
}

#[test]
fn d23_ik_without_a_seed_returns_every_in_range_representative() {
    let q = [0.5, 1.0, 0.8, 1.6, 1.0, 6.5];
    let o = with_stdin_bytes(&["fk"], format!("{{\"q\":{q:?}}}\n").as_bytes());
    let pose = lines(&o)[0]["pose"].clone();
    let has = |sols: &Value, want: &[f64; 6]| {
        sols.as_array()
            .unwrap()
            .iter()
            .any(|s| (0..6).all(|j| (s[j].as_f64().unwrap() - want[j]).abs() < 1e-9))
    };
    let o = with_stdin_bytes(&["ik"], format!("{{\"pose\":{pose}}}\n").as_bytes());
    let sols = lines(&o)[0]["solutions"].clone();
    // q6 = 6.5 rad and its turn 6.5 - 2 pi are both in the +-400 deg range.
    assert!(has(&sols, &q));
    let mut turned = q;
    turned[5] -= std::f64::consts::TAU;
    assert!(has(&sols, &turned));
    // With a seed: the same set, nearest the seed first.
    let o = with_stdin_bytes(
        &["ik"],
        format!("{{\"pose\":{pose},\"seed\":{turned:?}}}\n").as_bytes(),
    );
    let seeded = lines(&o)[0]["solutions"].clone();
    assert_eq!(
        seeded.as_array().unwrap().len(),
        sols.as_array().unwrap().len()
    );
    let first: Vec<f64> = (0..6).map(|j| seeded[0][j].as_f64().unwrap()).collect();
    assert!(
        (0..6).all(|j| (first[j] - turned[j]).abs() < 1e-9),
        "{first:?}"
    );
}

#[test]
fn d24_the_workspace_verdict_comes_from_ik_and_fails_with_status_3() {
    let dir = tempdir("d24");
    let o = run_in(
        &dir,
        &["workspace", "--samples", "1", "--json", "--out", "o"],
    );
    assert!(o.status.success());
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["path"]["voxel_m"].as_f64().unwrap() <= 0.1);
    assert_eq!(v["path"]["inside"], true);
    std::fs::write(
        dir.join("far.toml"),
        "[workpiece]\nxyz_mm = [900.0, 0.0, 300.0]\n",
    )
    .unwrap();
    let o = run_in(
        &dir,
        &["workspace", "far.toml", "--samples", "1", "--out", "f"],
    );
    assert_eq!(o.status.code(), Some(3));
}

#[test]
fn usage_errors_are_status_2_and_help_is_0() {
    let o = bin().args(["plan", "--no-such-flag"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let o = bin().args(["--help"]).output().unwrap();
    assert_eq!(o.status.code(), Some(0));
    assert!(String::from_utf8(o.stdout).unwrap().contains("Exit status"));
}

#[test]
fn huge_finite_request_values_are_named_not_computed() {
    // Each of these used to answer with exit 0: spline coefficients of 3e300, a removal of 1e299 um,
    // all depths 0 for a sample 1e300 mm away.
    let cases: [(&[&str], &str, &str); 4] = [
        (
            &["interp"],
            r#"{"method":"bspline","degree":5,"t":[0,1,2,3,4,5,6],"q":[[0],[1],[0],[1e300],[0],[1],[0]],"eval":[0.5]}"#,
            "q[3][0]: 1e300 is beyond 1e100",
        ),
        (
            &["topp"],
            r#"{"s":[0,0.5,1],"q":[[0,0,0,0,0,0],[0.5,0.2,0.1,0,0,0],[1e300,0.3,0.2,0.1,0,0]],"limits":{"qd_max":[1,1,1,1,1,1],"qdd_max":[2,2,2,2,2,2]}}"#,
            "q[2][0]: 1e300 rad",
        ),
        (
            &["removal"],
            r#"{"tool":{"footprint":"gaussian","sigma_mm":2,"peak_rate_um_s":1},"surface":{"type":"plane","x_mm":[0,40],"y_mm":[0,10]},"trajectory":{"t_s":[0,1e300],"xyz_mm":[[0,5,0],[40,5,0]]}}"#,
            "trajectory.t_s[1]: 1e300 s",
        ),
        (
            &["removal"],
            r#"{"tool":{"footprint":"gaussian","sigma_mm":1e300,"peak_rate_um_s":1},"surface":{"type":"plane","x_mm":[0,40],"y_mm":[0,10]},"trajectory":{"t_s":[0,1],"xyz_mm":[[0,5,0],[40,5,0]]}}"#,
            "tool.sigma_mm: 1e300 mm is beyond",
        ),
    ];
    for (args, input, says) in cases {
        let o = with_stdin_bytes(args, input.as_bytes());
        let err = String::from_utf8_lossy(&o.stderr).to_string();
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
}
