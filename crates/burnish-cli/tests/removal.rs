//! `burnish removal` end to end: an analytic Gaussian pass, an error, and a feed schedule.

use std::io::Write;
use std::process::{Command, Output, Stdio};

use serde_json::{Value, json};

fn removal(input: &str) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_burnish"))
        .arg("removal")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let _ = child.stdin.take().unwrap().write_all(input.as_bytes());
    child.wait_with_output().unwrap()
}

fn answer(o: &Output) -> Value {
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn a_gaussian_pass_gives_the_analytic_depth() {
    let req = json!({
        "tool": {"footprint": "gaussian", "sigma_mm": 2.0, "peak_rate_um_s": 1.0},
        "surface": {"type": "plane", "x_mm": [0, 40], "y_mm": [-10, 10], "resolution_mm": 0.2},
        "trajectory": {"t_s": [0.0, 8.0], "xyz_mm": [[-20, 0, 0], [60, 0, 0]]}
    });
    let o = removal(&req.to_string());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let a = answer(&o);
    let (xs, ys) = (a["x_mm"].as_array().unwrap(), a["y_mm"].as_array().unwrap());
    assert_eq!((xs.len(), ys.len()), (201, 101));
    let depth = a["depth_um"].as_array().unwrap();
    assert_eq!(depth.len(), 101);
    // h(y) = A sqrt(2 pi) sigma / f exp(-y² / 2 sigma²), A = 1 um/s, f = 10 mm/s.
    let peak = (2.0 * std::f64::consts::PI).sqrt() * 2.0 / 10.0;
    for (j, row) in depth.iter().enumerate() {
        let y = ys[j].as_f64().unwrap();
        let h = row[100].as_f64().unwrap();
        let exact = peak * (-y * y / 8.0).exp();
        assert!(
            (h - exact).abs() < 0.01 * peak,
            "y = {y}: {h} against {exact}"
        );
    }
    let m = &a["metrics"];
    assert!(m["mean_um"].as_f64().unwrap() > 0.0);
    assert!(m["coverage"].as_f64().unwrap() > 0.5, "{m}");
}

#[test]
fn a_bad_request_gets_an_error_object_and_exit_1() {
    for (req, key) in [
        (
            json!({"tool": {"footprint": "gaussian", "sigma_mm": 2.0},
                   "surface": {"type": "plane", "x_mm": [0, 40], "y_mm": [0, 10]},
                   "trajectory": {"t_s": [0, 1], "xyz_mm": [[0, 0, 0], [1, 0, 0]]}})
            .to_string(),
            "tool.peak_rate_um_s",
        ),
        (
            json!({"tool": {"footprint": "gaussian", "sigma_mm": 2.0, "peak_rate_um_s": 1.0},
                   "surface": {"type": "plane", "x_mm": [0, 40], "y_mm": [0, 10]},
                   "trajectory": {"t_s": [0, 1, 0.5], "xyz_mm": [[0, 0, 0], [1, 0, 0], [2, 0, 0]]}})
            .to_string(),
            "trajectory.t_s[2]",
        ),
        ("{\"tool\": ".to_string(), "request"),
    ] {
        let o = removal(&req);
        assert_eq!(o.status.code(), Some(1));
        let a = answer(&o);
        let e = a["error"].as_str().unwrap();
        assert!(e.starts_with(key), "{e}");
    }
    // Arrays of the wrong length: named with both lengths (an x range of three numbers was
    // "trailing characters"; a fourth coordinate likewise).
    for (req, words) in [
        (
            json!({"tool": {"footprint": "gaussian", "sigma_mm": 2.0, "peak_rate_um_s": 1.0},
                   "surface": {"type": "plane", "x_mm": [0, 40, 80], "y_mm": [0, 10]},
                   "trajectory": {"t_s": [0, 1], "xyz_mm": [[0, 0, 0], [1, 0, 0]]}}),
            "expected 2 numbers, got 3",
        ),
        (
            json!({"tool": {"footprint": "gaussian", "sigma_mm": 2.0, "peak_rate_um_s": 1.0},
                   "surface": {"type": "plane", "x_mm": [0, 40], "y_mm": [0, 10]},
                   "trajectory": {"t_s": [0, 1], "xyz_mm": [[0, 0, 0], [1, 0, 0, 7]]}}),
            "row 1: expected 3 numbers, got 4",
        ),
    ] {
        let o = removal(&req.to_string());
        assert_eq!(o.status.code(), Some(1));
        let e = answer(&o)["error"].as_str().unwrap().to_string();
        assert!(e.contains(words), "{e}");
    }
}

#[test]
fn optimize_schedules_a_raster_for_an_error_map() {
    // A 30 x 20 mm plate at 0.4 mm, sigma 2 mm: a tilted plane plus a bowl as the error map.
    let (nx, ny) = (76, 51);
    let target: Vec<Vec<f64>> = (0..ny)
        .map(|j| {
            (0..nx)
                .map(|i| {
                    let (u, v) = (i as f64 / 37.5 - 1.0, j as f64 / 25.0 - 1.0);
                    4.0 * (0.5 * (3.0 * u * u - 1.0)) + 3.0 * v
                })
                .collect()
        })
        .collect();
    let req = json!({
        "tool": {"footprint": "gaussian", "sigma_mm": 2.0, "peak_rate_um_s": 20.0},
        "surface": {"type": "plane", "x_mm": [0, 30], "y_mm": [0, 20], "resolution_mm": 0.4},
        "optimize": {"target_um": target,
                     "raster": {"direction_deg": 0.0, "line_spacing_mm": 2.0, "point_spacing_mm": 1.0},
                     "feed_mm_s": [5.0, 50.0]}
    });
    let o = removal(&req.to_string());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let a = answer(&o);
    let feeds: Vec<f64> = a["path"]["feed_mm_s"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_f64().unwrap())
        .collect();
    assert!(feeds.iter().all(|f| (5.0 - 1e-9..=50.0 + 1e-9).contains(f)));
    assert_eq!(feeds.len(), a["path"]["xyz_mm"].as_array().unwrap().len());
    let r = &a["residual"];
    let ratio = r["ratio_to_target"].as_f64().unwrap();
    assert!(ratio <= 0.35, "{r}");
    assert_eq!(a["residual_um"].as_array().unwrap().len(), ny);
    // The constant feed leaves the shape; the schedule removes most of it.
    let after = r["rms_after_um"][0].as_f64().unwrap();
    assert!(after < 0.35 * r["rms_before_um"].as_f64().unwrap(), "{r}");
    let t = a["path"]["t_s"].as_array().unwrap();
    assert!(t.windows(2).all(|w| w[1].as_f64() > w[0].as_f64()));
    assert_eq!(t.last().unwrap().as_f64(), r["duration_s"].as_f64());
}
