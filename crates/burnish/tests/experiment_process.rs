//! `[process]` of the experiment file (issue 13): every method's removal on the part through the
//! whole run, equal to `process::plan::evaluate` called directly; absent without the section; bad
//! keys named.

use burnish::experiment::{Config, NoProgress, run};
use burnish::process::simulate::DEFAULT_CONTACT_GAP;
use burnish::process::{EvaluateOptions, RemovalModel, RemovalSurface, evaluate};
use burnish::{Pose, Real};

/// A 40 mm line on the workpiece x-y plane with the tool pointing into it; `process` is appended.
fn line_config(process: &str) -> String {
    line_job("law = \"tcp-speed\"\nspeed_mm_s = 20.0", 21, process)
}

/// A 40 mm line in front of the IRB120, tool down, with `timing` keys, `nodes` nodes and a
/// `process` section.
fn line_job(timing: &str, nodes: usize, process: &str) -> String {
    format!(
        r#"
        [path]
        type = "line"
        start_mm = [-20.0, 0.0, 0.0]
        end_mm = [20.0, 0.0, 0.0]
        [workpiece]
        xyz_mm = [400.0, 0.0, 300.0]
        [tool_orientation]
        mode = "fixed"
        rpy_deg = [180.0, 0.0, 0.0]
        [timing]
        {timing}
        [nodes]
        count = {nodes}
        [report]
        workspace_samples = 0
        {process}
        "#
    )
}

const GAUSSIAN: &str = r#"
        [process]
        footprint = "gaussian"
        sigma_mm = 2.0
        peak_rate_um_s = 5.0
        resolution_mm = 0.4
"#;

#[test]
fn every_method_has_its_removal_and_it_is_evaluate_s() {
    let config = Config::parse(&line_config(GAUSSIAN), "test").unwrap();
    let plan = run(config, &NoProgress).unwrap();
    let removal = plan.removal.as_ref().expect("a removal with [process]");
    assert_eq!(removal.len(), plan.methods.len());
    assert!(plan.methods.len() >= 2);
    let process = plan.setup.process.as_ref().unwrap();
    // The same grid as the run: every method's contacts on the workpiece plane.
    let inv: Pose = process.base_from_workpiece.inverse();
    let contacts: Vec<[Real; 3]> = plan
        .methods
        .iter()
        .flat_map(|m| m.samples.q.iter())
        .map(|q| inv * nalgebra::Point3::from(plan.setup.robot.forward(q).translation.vector))
        .filter(|p| p.z <= DEFAULT_CONTACT_GAP)
        .map(|p| [p.x, p.y, p.z])
        .collect();
    let surface = RemovalSurface::plane_covering(
        &process.base_from_workpiece,
        &contacts,
        process.tool.support_radius(),
        process.resolution,
    )
    .unwrap();
    let summary = serde_json::to_value(plan.summary()).unwrap();
    for (m, r) in plan.methods.iter().zip(removal) {
        let u = &r.summary.uniformity;
        assert!(u.mean_um > 0.0, "{}: mean {}", m.kind().name(), u.mean_um);
        let direct = evaluate(
            &plan.setup.robot,
            &m.samples,
            &surface,
            &process.tool,
            &EvaluateOptions::default(),
        )
        .unwrap();
        let d = &direct.summary.uniformity;
        assert!(
            (d.mean_um - u.mean_um).abs() <= 1e-9 * d.mean_um,
            "{}: {} vs {}",
            m.kind().name(),
            d.mean_um,
            u.mean_um
        );
        let json = &summary["methods"][m.kind().name()]["removal"];
        assert_eq!(json["surface"], "grid", "{json}");
        let mean = json["mean_um"].as_f64().unwrap();
        assert!((mean - u.mean_um).abs() <= 1e-12 * u.mean_um);
    }
    // A 40 mm pass at 20 mm/s under a 5 um/s Gaussian of sigma 2 mm: on the line the depth is
    // peak * sqrt(2 pi) sigma / v = 5 * 2.507 * 2 / 20 = 1.25 um; the region's mean is below it.
    let mean = removal[0].summary.uniformity.mean_um;
    assert!(mean > 0.1 && mean < 1.3, "{mean}");
}

#[test]
fn without_process_there_is_no_removal_key() {
    assert!(Config::paper().process.is_none());
    let paper = serde_json::to_value(Config::paper()).unwrap();
    assert!(paper.get("process").is_none());
    let plan = run(
        Config::parse(&line_config(""), "test").unwrap(),
        &NoProgress,
    )
    .unwrap();
    assert!(plan.removal.is_none());
    let summary = serde_json::to_value(plan.summary()).unwrap();
    for m in &plan.methods {
        let json = &summary["methods"][m.kind().name()];
        assert!(json.is_object());
        assert!(json.get("removal").is_none(), "{json}");
    }
    assert!(summary["compute_time_s"].get("removal").is_none());
}

#[test]
fn bad_process_keys_are_named() {
    let cases = [
        ("sigma_um = 3.0", "sigma_um"),
        ("cutoff_sigma = 1.0", "cutoff_sigma"),
        ("target = \"uniform\"\ndepth_um = 1.0", "process.target"),
    ];
    for (extra, key) in cases {
        let text = line_config(&format!("{GAUSSIAN}{extra}\n"));
        let err = match Config::parse(&text, "test") {
            Err(e) => e.to_string(),
            Ok(c) => run(c, &NoProgress).unwrap_err().to_string(),
        };
        assert!(err.contains(key), "{extra}: {err}");
    }
    let text = line_config(&GAUSSIAN.replace("resolution_mm = 0.4", "resolution_mm = -1.0"));
    let err = run(Config::parse(&text, "test").unwrap(), &NoProgress)
        .unwrap_err()
        .to_string();
    assert!(err.contains("process.resolution_mm"), "{err}");
    let text = line_config("[process]\nfootprint = \"round\"\n");
    let err = run(Config::parse(&text, "test").unwrap(), &NoProgress)
        .unwrap_err()
        .to_string();
    assert!(err.contains("footprint") && err.contains("round"), "{err}");
}

/// Feed scheduling through the whole experiment (issue 13 item 4): `[process] target` or
/// `target_file` schedules the feed on the planned path, the limit-aware timing follows it as the
/// upper bound of the TCP speed, and every method's executed removal is judged against the target.
///
/// The error map is a low-order Legendre shape on the example panel (a synthetic input, not
/// reference data): one scheduling pass must bring the RMS of the executed residual about its mean to
/// at most 35 % of the map's, with every feed within its bounds and every joint limit held.
mod feed_schedule {
    use std::path::PathBuf;

    use burnish::Real;
    use burnish::experiment::{Config, NoProgress, run};
    use burnish::path::Path;
    use burnish::timing::topp::{CERTIFICATE_TOL, SpeedCap};

    fn tempdir(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("burnish-schedule-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn panel_stl() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/panel.stl")
    }

    /// A raster over the panel at a 40 mm/s feed, sigma 3 mm passes 6 mm apart; `process` is appended.
    fn panel_config(process: &str) -> String {
        format!(
            r#"
            [workpiece]
            xyz_mm = [350.0, 0.0, 300.0]
            [path]
            type = "mesh"
            file = "{}"
            units = "mm"
            planner = "raster"
            line_spacing_mm = 6.0
            point_spacing_mm = 2.0
            [tool]
            spin = "free"
            spin_step_deg = 5.0
            approach_mm = 10.0
            speed_mm_s = 20.0
            link_speed_mm_s = 100.0
            [timing]
            law = "feed"
            speed_mm_s = 40.0
            [interpolation]
            methods = ["bspline", "cartesian"]
            [energy]
            enabled = false
            [report]
            workspace_samples = 0
            [process]
            footprint = "gaussian"
            sigma_mm = 3.0
            peak_rate_um_s = 1.0
            {process}
            "#,
            panel_stl().display()
        )
    }

    /// `P2(x) + 0.6 P1(x) P1(y) + 0.4 P2(y)` over the panel (x in +-90 mm, y in +-70 mm), 0.3 um.
    fn legendre_map(dir: &std::path::Path) -> PathBuf {
        let xs: Vec<Real> = (0..=90).map(|i| -90.0 + 2.0 * i as Real).collect();
        let ys: Vec<Real> = (0..=70).map(|j| -70.0 + 2.0 * j as Real).collect();
        let p2 = |u: Real| 1.5 * u * u - 0.5;
        let depth: Vec<Vec<Real>> = ys
            .iter()
            .map(|&y| {
                xs.iter()
                    .map(|&x| {
                        let (u, v) = (x / 90.0, y / 70.0);
                        0.3 * (p2(u) + 0.6 * u * v + 0.4 * p2(v))
                    })
                    .collect()
            })
            .collect();
        let file = dir.join("legendre.json");
        let doc = serde_json::json!({"x_mm": xs, "y_mm": ys, "depth_um": depth});
        std::fs::write(&file, doc.to_string()).unwrap();
        file
    }

    #[test]
    fn a_legendre_error_map_on_the_panel_is_met_within_the_feed_bounds_and_the_joint_limits() {
        let dir = tempdir("legendre");
        let map = legendre_map(&dir);
        let text = panel_config(&format!("target_file = \"{}\"\n", map.display()));
        let plan = run(Config::parse(&text, "test").unwrap(), &NoProgress).unwrap();
        let schedule = plan.setup.schedule.as_ref().expect("a schedule");
        let s = &schedule.summary;
        let p = &s.planned;
        println!("{}", serde_json::to_string_pretty(s).unwrap());
        assert_eq!(s.feed_bounds_mm_s, [4.0, 40.0]);
        assert!(p.feed_range_mm_s[0] >= 4.0 - 1e-9 && p.feed_range_mm_s[1] <= 40.0 + 1e-9);
        assert!(p.rms_after_um[0] < 0.35 * p.target_rms_um, "{p:?}");
        assert!(p.rms_before_um > 0.9 * p.target_rms_um, "{p:?}");
        assert!(s.scheduled_duration_s > s.unscheduled_duration_s);
        // The executed motion of every method, judged against the same map.
        let removal = plan.removal.as_ref().unwrap();
        for (m, r) in plan.methods.iter().zip(removal) {
            let res = r.summary.residual.as_ref().expect("a residual");
            println!("{}: {res:?}", m.kind().name());
            assert!(res.ratio_to_target <= 0.35, "{}: {res:?}", m.kind().name());
            assert!(
                m.violations.is_empty(),
                "{}: {:?}",
                m.kind().name(),
                m.violations
            );
        }
        // The timing's certificate: every joint limit and the scheduled feed hold every 1 ms.
        let lt = plan.setup.limit_timing.as_ref().unwrap();
        assert!(
            lt.certificate.max_ratio() <= 1.0 + CERTIFICATE_TOL,
            "{:?}",
            lt.certificate
        );
        // The executed TCP speed of the exact reference never exceeds the scheduled feed, at any of its
        // samples (which fall between the certificate's: the profile's nodes are on the timing's grid,
        // so no kink of it hides between two checks).
        let cart = plan
            .method(burnish::experiment::MethodKind::Cartesian)
            .unwrap();
        let robot = &plan.setup.robot;
        for i in 0..cart.samples.len() {
            let st = cart.samples.state(i);
            let v = (robot.jacobian(&st.q) * st.qd).fixed_rows::<3>(0).norm();
            let at = plan.setup.timing.at(cart.samples.t[i]).s;
            let cap = schedule.profile.max_speed(at);
            assert!(v <= cap * (1.0 + 1e-8), "{v} m/s over {cap} at s = {at}");
        }
        // A mesh job stops at every corner between its segments.
        let mesh = plan.setup.mesh.as_ref().unwrap();
        let corners = mesh.path.corners();
        assert!(corners.len() > 10);
        for c in corners {
            let sd = plan.setup.timing.at(plan.setup.timing.time_at(c)).sd;
            assert!(sd.abs() < 1e-9, "{sd} m/s at the corner s = {c}");
        }
        // In summary.json.
        let v = serde_json::to_value(plan.summary()).unwrap();
        assert!(
            v["schedule"]["planned"]["rms_after_um"][0]
                .as_f64()
                .is_some()
        );
        assert!(v["methods"]["cartesian"]["removal"]["residual"]["rms_about_mean_um"].is_number());
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// A 40 mm line on the workpiece plane, tool down, law "feed".
    fn line_config(timing: &str, process: &str) -> String {
        super::line_job(timing, 41, &format!("{}\n{process}", super::GAUSSIAN))
    }

    #[test]
    fn a_uniform_depth_along_a_line_sets_the_feed_that_removes_it() {
        let text = line_config(
            "law = \"feed\"\nspeed_mm_s = 40.0",
            "target = \"uniform\"\ndepth_um = 1.0\nfeed_mm_s = [2.0, 40.0]",
        );
        let plan = run(Config::parse(&text, "test").unwrap(), &NoProgress).unwrap();
        let s = &plan.setup.schedule.as_ref().unwrap().summary;
        // One Gaussian pass at feed f removes A sqrt(2 pi) sigma / f on its centre line: 1 um at
        // 5e-6 * 2.5066 * 2e-3 / 1e-6 = 25.1 mm/s (the region is the centre band, so about that).
        let analytic = 5.0 * (2.0 * std::f64::consts::PI).sqrt() * 2.0 / 1.0;
        let [lo, hi] = s.planned.feed_range_mm_s;
        assert!(lo >= 2.0 - 1e-9 && hi <= 40.0 + 1e-9);
        assert!(
            lo < analytic && analytic < hi * 1.2,
            "feeds {lo} to {hi} mm/s, analytic {analytic}"
        );
        assert_eq!(
            s.planned.ratio_to_target, 0.0,
            "a uniform target has no RMS"
        );
        let removal = plan.removal.as_ref().unwrap();
        for r in removal {
            assert_eq!(r.summary.surface, "grid");
            let res = r.summary.residual.as_ref().unwrap();
            assert!(
                (res.mean_depth_um - 1.0).abs() < 0.2,
                "mean {} um",
                res.mean_depth_um
            );
        }
    }

    #[test]
    fn scheduling_keys_are_checked_where_they_are_given() {
        let dir = tempdir("keys");
        let bad_map = dir.join("bad.json");
        std::fs::write(&bad_map, r#"{"depth_um": [[1.0, 2.0], [3.0, 4.0]]}"#).unwrap();
        let cases = [
            // Scheduling needs a limit-aware law.
            (
                "law = \"tcp-speed\"\nspeed_mm_s = 20.0",
                "target = \"uniform\"\ndepth_um = 1.0".to_string(),
                vec!["process.target", "law"],
            ),
            // Law "time-optimal" has no feed to take the bounds from.
            (
                "law = \"time-optimal\"",
                "target = \"uniform\"\ndepth_um = 1.0".to_string(),
                vec!["process.feed_mm_s"],
            ),
            // Scheduling keys without a target.
            (
                "law = \"feed\"\nspeed_mm_s = 20.0",
                "feed_mm_s = [1.0, 20.0]".to_string(),
                vec!["process.feed_mm_s", "target"],
            ),
            (
                "law = \"feed\"\nspeed_mm_s = 20.0",
                "target = \"uniform\"".to_string(),
                vec!["process.depth_um"],
            ),
            (
                "law = \"feed\"\nspeed_mm_s = 20.0",
                "target = \"uniform\"\ndepth_um = 1.0\nfeed_mm_s = [20.0, 1.0]".to_string(),
                vec!["process.feed_mm_s"],
            ),
            (
                "law = \"feed\"\nspeed_mm_s = 20.0",
                "target = \"uniform\"\ndepth_um = 1.0\niterations = 0".to_string(),
                vec!["process.iterations"],
            ),
            // A map that does not fit the removal grid names its shape.
            (
                "law = \"feed\"\nspeed_mm_s = 20.0",
                format!("target_file = \"{}\"", bad_map.display()),
                vec!["target_file", "depth_um", "rows"],
            ),
            (
                "law = \"feed\"\nspeed_mm_s = 20.0",
                format!("target_file = \"{}\"", dir.join("missing.json").display()),
                vec!["missing.json"],
            ),
        ];
        for (timing, process, keys) in cases {
            let text = line_config(timing, &process);
            let err = match Config::parse(&text, "test") {
                Err(e) => e.to_string(),
                Ok(c) => run(c, &NoProgress).unwrap_err().to_string(),
            };
            for key in keys {
                assert!(err.contains(key), "{process}: {err}");
            }
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
