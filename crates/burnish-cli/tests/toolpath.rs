//! `burnish toolpath` end to end: files and their header, the JSON summary, bad input as one-line
//! errors with a non-zero exit.

use std::path::PathBuf;

mod common;
use common::bin;

fn mesh(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../burnish/tests/data/meshes")
        .join(name)
}

/// A fresh temporary directory (removed when the test passes) and the output folder in it, which
/// the command creates.
fn tmp(name: &str) -> (common::TempDir, PathBuf) {
    let dir = common::tempdir("toolpath", name);
    let out = dir.join("out");
    (dir, out)
}

#[test]
fn raster_on_the_saddle_writes_csv_json_and_svg() {
    let (_dir, out) = tmp("saddle");
    let o = bin()
        .args(["toolpath"])
        .arg(mesh("saddle.ply"))
        .args([
            "--planner",
            "raster",
            "--line-spacing-mm",
            "10",
            "--point-spacing-mm",
            "2",
            "--lead-deg",
            "5",
            "--direction-deg",
            "-30",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(
        text.contains("raster planner:") && text.contains("pass(es)"),
        "{text}"
    );
    let csv = std::fs::read_to_string(out.join("toolpath.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "pass,s_m,x_m,y_m,z_m,nx,ny,nz,qw,qx,qy,qz"
    );
    let first: Vec<f64> = lines
        .next()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    assert_eq!(first.len(), 12);
    // A unit normal and a unit quaternion, metres on a 100 mm part.
    assert!(
        ((first[5] * first[5] + first[6] * first[6] + first[7] * first[7]).sqrt() - 1.0).abs()
            < 1e-12
    );
    assert!(first[2].abs() <= 0.0501 && first[3].abs() <= 0.0501);
    let q: f64 = first[8..12].iter().map(|x| x * x).sum();
    assert!((q - 1.0).abs() < 1e-12);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("toolpath.json")).unwrap()).unwrap();
    assert_eq!(json["summary"]["planner"]["direction_deg"], -30.0);
    assert_eq!(json["summary"]["tool"]["lead_deg"], 5.0);
    assert_eq!(json["summary"]["mesh"]["triangles"], 12800);
    assert!(
        json["summary"]["fidelity"]["max_mesh_distance_m"]
            .as_f64()
            .unwrap()
            < 1e-5
    );
    assert_eq!(
        json["rows"].as_array().unwrap().len(),
        csv.lines().count() - 1
    );
    let svg = std::fs::read_to_string(out.join("toolpath.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("<polyline"));
    // --json prints the summary alone.
    let o = bin()
        .arg("toolpath")
        .arg(mesh("plane.obj"))
        .args(["--json", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["planner"]["planner"], "raster");
    // --quiet writes the files and prints nothing, as `plan` and `workspace` do.
    std::fs::remove_file(out.join("toolpath.csv")).unwrap();
    let o = bin()
        .arg("toolpath")
        .arg(mesh("plane.obj"))
        .args(["-q", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        o.stdout.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    assert!(out.join("toolpath.csv").exists());
}

#[test]
fn bad_input_is_one_line_and_a_failure() {
    let (dir, out) = tmp("bad");
    let empty = dir.join("empty.stl");
    std::fs::write(&empty, b"").unwrap();
    let truncated = dir.join("cut.stl");
    let bytes = std::fs::read(mesh("cylinder.stl")).unwrap();
    std::fs::write(&truncated, &bytes[..bytes.len() / 2]).unwrap();
    let cases: Vec<(Vec<String>, String)> = vec![
        (
            vec![empty.display().to_string()],
            format!("error: {}: file: the file is empty", empty.display()),
        ),
        (
            vec![truncated.display().to_string()],
            format!(
                "error: {}: triangle 9959: truncated binary STL",
                truncated.display()
            ),
        ),
        (
            vec![
                mesh("plane.obj").display().to_string(),
                "--units".into(),
                "m".into(),
            ],
            "units: the part is".into(),
        ),
        (
            vec![
                mesh("plane.obj").display().to_string(),
                "--planner".into(),
                "zigzag".into(),
            ],
            "error: planner: unknown planner \"zigzag\"".into(),
        ),
        (
            vec![
                mesh("plane.obj").display().to_string(),
                "--point-spacing-mm".into(),
                "0".into(),
            ],
            "point_spacing_mm: must be finite and positive".into(),
        ),
        (
            vec![
                mesh("plane.obj").display().to_string(),
                "--planner".into(),
                "spiral".into(),
                "--axis".into(),
                "0,0,0".into(),
            ],
            "axis: must be a finite non-zero vector".into(),
        ),
    ];
    for (args, want) in cases {
        let o = bin()
            .arg("toolpath")
            .args(&args)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        let err = String::from_utf8(o.stderr).unwrap();
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains(&want), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(!out.join("toolpath.csv").exists());
    }
}

#[test]
fn fix_winding_lets_a_mesh_with_a_flipped_face_through() {
    // A 20 x 20 mm plate of 2 x 2 quads, one triangle turned over.
    let (dir, _) = tmp("winding");
    let mut obj = String::new();
    for i in 0..3 {
        for j in 0..3 {
            obj += &format!("v {} {} 0\n", 10 * i, 10 * j);
        }
    }
    for i in 0..2 {
        for j in 0..2 {
            let k = 3 * i + j + 1;
            obj += &format!("f {} {} {}\n", k, k + 3, k + 4);
            if (i, j) == (1, 1) {
                obj += &format!("f {} {} {}\n", k, k + 1, k + 4);
            } else {
                obj += &format!("f {} {} {}\n", k, k + 4, k + 1);
            }
        }
    }
    let part = dir.join("plate.obj");
    std::fs::write(&part, obj).unwrap();
    let run = |extra: &[&str]| {
        bin()
            .arg("toolpath")
            .arg(&part)
            .args(["--line-spacing-mm", "5", "--point-spacing-mm", "1"])
            .args(extra)
            .arg("--out")
            .arg(dir.join("out"))
            .output()
            .unwrap()
    };
    let o = run(&[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("winding") && err.contains("--fix-winding"),
        "{err}"
    );
    assert!(!dir.join("out/toolpath.csv").exists());
    let o = run(&["--fix-winding"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(dir.join("out/toolpath.csv").exists());
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(
        said.contains("0 inconsistently wound edge(s) (1 triangle(s) turned over"),
        "{said}"
    );
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("out/toolpath.json")).unwrap()).unwrap();
    assert_eq!(json["summary"]["mesh"]["rewound_triangles"], 1);
}
