//! Tool paths on the tessellated analytic surfaces of tools/refgen/meshes_trimesh.py (issue 11,
//! items 3, 4, 7): contact points on the mesh and on the analytic surface, tool axis on the analytic
//! normal, lead and tilt, point spacing, step-over (planar and along the surface), coverage, and the
//! smooth passes' fidelity; the composite path and its time law.

use std::path::PathBuf;

use burnish::math::Vec3;
use burnish::mesh::{Mesh, MeshOptions};
use burnish::path::Path;
use burnish::toolpath::{
    NO_TRIANGLE, Pass, PlannerKind, Spacing, SpanKind, Toolpath, ToolpathRequest, plan,
};
use serde_json::Value;

fn case(kind: &str) -> (Mesh, Value) {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    let doc: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("meshes_trimesh.json")).unwrap())
            .unwrap();
    let c = doc["cases"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["analytic"]["kind"] == kind)
        .unwrap()
        .clone();
    let mesh = Mesh::load(
        &dir.join(c["file"].as_str().unwrap()),
        &MeshOptions::default(),
    )
    .unwrap();
    (mesh, c["analytic"].clone())
}

/// Distance from the analytic surface and its unit normal at the nearest point [m].
fn analytic(kind: &str, p: &Vec3) -> (f64, Vec3) {
    match kind {
        "plane" => (p.z.abs(), Vec3::z()),
        "cylinder" => {
            let r = (p.x * p.x + p.z * p.z).sqrt();
            ((r - 0.05).abs(), Vec3::new(p.x / r, 0.0, p.z / r))
        }
        "sphere" => ((p.norm() - 0.1).abs(), p.normalize()),
        _ => {
            // z = (x² - y²) / 0.4 in metres; vertical distance times the normal's z bounds the distance.
            let f = p.z - (p.x * p.x - p.y * p.y) / 0.4;
            let n = Vec3::new(-2.0 * p.x / 0.4, 2.0 * p.y / 0.4, 1.0).normalize();
            ((f * n.z).abs(), n)
        }
    }
}

fn request(planner: PlannerKind, line_mm: f64, point_mm: f64) -> ToolpathRequest {
    let mut r = ToolpathRequest::default();
    r.planner.planner = planner;
    r.planner.line_spacing_mm = line_mm;
    r.planner.point_spacing_mm = point_mm;
    r
}

/// Contact points on their triangles, on the analytic surface, normals on the analytic normal, and
/// point spacing from each pass's start with the last step shorter.
fn check_points(kind: &str, mesh: &Mesh, passes: &[Pass], spacing: f64) {
    let mut worst_spacing: f64 = 0.0;
    for (i, pass) in passes.iter().enumerate() {
        for c in &pass.points {
            assert_ne!(c.triangle, NO_TRIANGLE);
            let w = mesh.barycentric(c.triangle, &c.p);
            assert!(
                w.iter().all(|&x| x > -1e-9 && x < 1.0 + 1e-9),
                "{kind} pass {i}: {w:?}"
            );
            assert!(mesh.distance(&c.p) < 1e-10, "{kind}: off the mesh");
            let (d, n) = analytic(kind, &c.p);
            assert!(d < 0.02e-3, "{kind}: {d} m from the analytic surface");
            assert!(
                c.n.dot(&n).clamp(-1.0, 1.0).acos() < 0.5f64.to_radians(),
                "{kind}: normal"
            );
        }
        let k = pass.points.len();
        for (j, w) in pass.points.windows(2).enumerate() {
            let step = (w[1].p - w[0].p).norm();
            // Points are spaced along the polyline; where it turns (a boundary pass cutting a
            // corner) the chord between two points is shorter than their spacing.
            let turns = |a: usize| {
                a >= 1 && a + 1 < k && {
                    let (u, v) = (
                        pass.points[a].p - pass.points[a - 1].p,
                        pass.points[a + 1].p - pass.points[a].p,
                    );
                    u.normalize().dot(&v.normalize()) < 5f64.to_radians().cos()
                }
            };
            if pass.closed && (turns(j) || turns(j + 1)) {
                continue;
            }
            if j + 2 < k {
                worst_spacing = worst_spacing.max((step / spacing - 1.0).abs());
            } else {
                assert!(
                    step <= spacing * 1.02 && step > 0.0,
                    "{kind}: last step {step}"
                );
            }
        }
    }
    assert!(
        worst_spacing < 0.02,
        "{kind}: point spacing off by {worst_spacing}"
    );
}

fn check_fidelity(kind: &str, mesh: &Mesh, job: &Toolpath) {
    let f = job.fidelity;
    assert!(
        f.max_mesh_distance_m < 0.01e-3,
        "{kind}: {} mm from the mesh",
        f.max_mesh_distance_m * 1e3
    );
    assert!(
        f.max_normal_angle_rad < 0.5f64.to_radians(),
        "{kind}: {} deg",
        f.max_normal_angle_rad.to_degrees()
    );
    assert!(
        f.max_speed_error < 5e-5,
        "{kind}: |dq/ds| - 1 = {}",
        f.max_speed_error
    );
    // Against the analytic surface along the smooth curves.
    for c in &job.curves {
        for k in 0..=200 {
            let jet = c.jet(c.length() * k as f64 / 200.0);
            let (d, n) = analytic(kind, &jet.p[0]);
            assert!(d < 0.02e-3, "{kind}: curve {} mm off the surface", d * 1e3);
            assert!(jet.n[0].normalize().dot(&n).clamp(-1.0, 1.0).acos() < 0.5f64.to_radians());
        }
    }
    let _ = mesh;
}

#[test]
fn raster_on_the_plane_spacing_step_over_and_coverage() {
    let (mesh, _) = case("plane");
    for direction in [0.0, 30.0, 90.0] {
        let mut r = request(PlannerKind::Raster, 5.0, 1.0);
        r.planner.direction_deg = direction;
        let job = plan(&mesh, &r).unwrap();
        check_points("plane", &mesh, &job.passes, 1e-3);
        check_fidelity("plane", &mesh, &job);
        // Planar step-over: each pass lies in one slicing plane; neighbours 5 mm apart.
        let a = direction.to_radians();
        let m = Vec3::new(-a.sin(), a.cos(), 0.0);
        let mut heights: Vec<f64> = job.passes.iter().map(|p| p.points[0].p.dot(&m)).collect();
        for p in &job.passes {
            assert!(
                p.points
                    .iter()
                    .all(|c| (c.p.dot(&m) - p.points[0].p.dot(&m)).abs() < 1e-12)
            );
        }
        heights.sort_by(f64::total_cmp);
        heights.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        for w in heights.windows(2) {
            assert!(
                ((w[1] - w[0]) / 5e-3 - 1.0).abs() < 0.01,
                "step-over {}",
                w[1] - w[0]
            );
        }
        // The outer passes sit half a step-over inside the plate when the width is a whole number of
        // step-overs (80 mm / 5 mm), never on the rim.
        if direction == 0.0 {
            let (lo, hi) = heights
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &h| {
                    (a.min(h), b.max(h))
                });
            assert!(
                (lo + 0.0375).abs() < 1e-12 && (hi - 0.0375).abs() < 1e-12,
                "{lo} {hi}"
            );
        }
        // Snake: neighbouring passes run opposite ways along the direction.
        let d = Vec3::new(a.cos(), a.sin(), 0.0);
        let dir = |p: &Pass| {
            (p.points[p.points.len() - 1].p - p.points[0].p)
                .dot(&d)
                .signum()
        };
        for w in job.passes.windows(2) {
            assert_eq!(dir(&w[0]), -dir(&w[1]));
        }
        // Coverage: every point of the plate farther than a step-over from the rim is within half
        // a step-over of a pass, so no gap inside the boundary is wider than the step-over.
        let near_pass = |q: &Vec3| {
            job.passes
                .iter()
                .flat_map(|p| p.points.windows(2))
                .map(|w| {
                    let (a, b) = (w[0].p, w[1].p);
                    let t = ((q - a).dot(&(b - a)) / (b - a).norm_squared()).clamp(0.0, 1.0);
                    (a + (b - a) * t - q).norm()
                })
                .fold(f64::INFINITY, f64::min)
        };
        for i in 0..=44 {
            for j in 0..=28 {
                let q = Vec3::new(
                    -0.055 + 0.11 * i as f64 / 44.0,
                    -0.035 + 0.07 * j as f64 / 28.0,
                    0.0,
                );
                let near = near_pass(&q);
                assert!(near <= 2.5e-3 * (1.0 + 1e-9), "gap at {q}: {near}");
            }
        }
    }
}

#[test]
fn raster_on_the_cylinder_surface_step_over_along_the_arc() {
    let (mesh, _) = case("cylinder");
    // Passes along the axis (y), planes x = const; "surface" spaces them 5 mm apart along the arc.
    let mut r = request(PlannerKind::Raster, 5.0, 1.0);
    r.planner.direction_deg = 90.0;
    r.planner.spacing = Spacing::Surface;
    let job = plan(&mesh, &r).unwrap();
    check_points("cylinder", &mesh, &job.passes, 1e-3);
    check_fidelity("cylinder", &mesh, &job);
    let mut angles: Vec<f64> = job
        .passes
        .iter()
        .map(|p| p.points[0].p.z.atan2(p.points[0].p.x))
        .collect();
    angles.sort_by(f64::total_cmp);
    assert!(angles.len() > 25);
    for w in angles.windows(2) {
        let arc = (w[1] - w[0]) * 0.05;
        assert!(
            (arc / 5e-3 - 1.0).abs() < 0.01,
            "step-over along the surface {arc}"
        );
    }
    // The planar step-over on the same part is not equal along the arc.
    r.planner.spacing = Spacing::Planar;
    let planar = plan(&mesh, &r).unwrap();
    let mut xs: Vec<f64> = planar.passes.iter().map(|p| p.points[0].p.x).collect();
    xs.sort_by(f64::total_cmp);
    for w in xs.windows(2) {
        assert!(((w[1] - w[0]) / 5e-3 - 1.0).abs() < 0.01);
    }
    // Passes across the axis: arcs over the top, 1 mm point spacing along the curve.
    let across = plan(&mesh, &request(PlannerKind::Raster, 4.0, 1.0)).unwrap();
    check_points("cylinder", &mesh, &across.passes, 1e-3);
    check_fidelity("cylinder", &mesh, &across);
}

#[test]
fn raster_on_the_sphere_surface_step_over_on_the_middle_meridian() {
    let (mesh, _) = case("sphere");
    let mut r = request(PlannerKind::Raster, 6.0, 1.0);
    r.planner.spacing = Spacing::Surface;
    let job = plan(&mesh, &r).unwrap();
    check_points("sphere", &mesh, &job.passes, 1e-3);
    check_fidelity("sphere", &mesh, &job);
    // Planes y = h; on the meridian x = 0 the passes are 6 mm apart along the sphere.
    let mut polar: Vec<f64> = job
        .passes
        .iter()
        .map(|p| {
            let c = p
                .points
                .iter()
                .min_by(|a, b| a.p.x.abs().total_cmp(&b.p.x.abs()))
                .unwrap();
            c.p.y.atan2(c.p.z)
        })
        .collect();
    polar.sort_by(f64::total_cmp);
    for w in polar.windows(2) {
        let arc = (w[1] - w[0]) * 0.1;
        assert!(
            (arc / 6e-3 - 1.0).abs() < 0.01,
            "step-over along the meridian {arc}"
        );
    }
}

#[test]
fn raster_and_cross_hatch_on_the_saddle() {
    let (mesh, _) = case("saddle");
    let job = plan(&mesh, &request(PlannerKind::Raster, 5.0, 1.0)).unwrap();
    check_points("saddle", &mesh, &job.passes, 1e-3);
    check_fidelity("saddle", &mesh, &job);
    let mut r = request(PlannerKind::CrossHatch, 10.0, 2.0);
    r.planner.cross_angle_deg = 90.0;
    let hatch = plan(&mesh, &r).unwrap();
    check_points("saddle", &mesh, &hatch.passes, 2e-3);
    let families: Vec<usize> = hatch.passes.iter().map(|p| p.family).collect();
    assert!(families.contains(&0) && families.contains(&1));
    assert_eq!(hatch.passes.len(), 20);
}

#[test]
fn lead_and_tilt_are_met_on_the_curved_passes() {
    let (mesh, _) = case("sphere");
    let mut r = request(PlannerKind::Raster, 10.0, 1.0);
    let plain = plan(&mesh, &r).unwrap();
    r.tool.lead_deg = 8.0;
    r.tool.tilt_deg = -3.0;
    let turned = plan(&mesh, &r).unwrap();
    let (a, b) = (plain.rows().unwrap(), turned.rows().unwrap());
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        let qa = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
            x.qw, x.qx, x.qy, x.qz,
        ));
        let qb = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
            y.qw, y.qx, y.qy, y.qz,
        ));
        let (roll, pitch, yaw) = (qa.inverse() * qb).euler_angles();
        assert!(
            (pitch.to_degrees() - 8.0).abs() < 0.05
                && (roll.to_degrees() + 3.0).abs() < 0.05
                && yaw.abs() < 1e-9
        );
        // Before lead and tilt: tool z is the inward analytic normal within 0.5 deg.
        let p = Vec3::new(x.x_m, x.y_m, x.z_m);
        let (_, n) = analytic("sphere", &p);
        assert!((qa * Vec3::z()).dot(&-n).clamp(-1.0, 1.0).acos() < 0.5f64.to_radians());
    }
}

#[test]
fn boundary_passes_run_inside_the_rim_at_the_offset() {
    let (mesh, _) = case("plane");
    let mut r = request(PlannerKind::Boundary, 5.0, 1.0);
    r.planner.offset_mm = 4.0;
    r.planner.count = 2;
    let job = plan(&mesh, &r).unwrap();
    assert_eq!(job.passes.len(), 2);
    check_points("plane", &mesh, &job.passes, 1e-3);
    assert!(job.fidelity.max_speed_error < 1e-3, "{:?}", job.fidelity);
    for p in &job.passes {
        let o = 4e-3 * (p.family + 1) as f64;
        // Never nearer the rim than the offset; at the offset except where the pass rounds a corner.
        let mut exact = 0;
        for c in &p.points {
            let d = (0.06 - c.p.x.abs()).min(0.04 - c.p.y.abs());
            assert!(d > o - 1e-9, "offset {d} vs {o}");
            exact += ((d - o).abs() < 1e-9) as usize;
        }
        // Corners are rounded over about one offset on each side.
        assert!(
            exact as f64 > 0.7 * p.points.len() as f64,
            "{exact} of {}",
            p.points.len()
        );
        assert!(p.closed);
    }
}

#[test]
fn spiral_on_the_cylinder_advances_one_pitch_per_turn() {
    let (mesh, _) = case("cylinder");
    let mut r = request(PlannerKind::Spiral, 5.0, 1.0);
    r.planner.axis = [0.0, 1.0, 0.0];
    r.planner.pitch_mm = 6.0;
    let job = plan(&mesh, &r).unwrap();
    // Half a cylinder: one piece per half turn that meets it.
    assert!(job.passes.len() >= 10, "{}", job.passes.len());
    for p in &job.passes {
        for c in &p.points {
            assert!(analytic("cylinder", &c.p).0 < 0.02e-3);
        }
    }
    // Consecutive pieces start one pitch apart along the axis.
    let mut ys: Vec<f64> = job
        .passes
        .iter()
        .map(|p| p.points.iter().map(|c| c.p.y).sum::<f64>() / p.points.len() as f64)
        .collect();
    ys.sort_by(f64::total_cmp);
    for w in ys.windows(2) {
        assert!(((w[1] - w[0]) / 6e-3 - 1.0).abs() < 0.01, "{}", w[1] - w[0]);
    }
}

#[test]
fn the_composite_path_is_smooth_inside_its_spans_and_timed_at_the_feed() {
    let (mesh, _) = case("cylinder");
    let mut r = request(PlannerKind::Raster, 10.0, 1.0);
    r.tool.standoff_mm = 2.0;
    let job = plan(&mesh, &r).unwrap();
    let frame = burnish::math::pose_from_xyz_rpy([0.35, 0.0, 0.2], [0.0, 0.0, 0.3]);
    let path = job.path(frame, None).unwrap();
    let spans = path.spans();
    assert!(matches!(spans[0].kind, SpanKind::Approach(0)));
    assert!(matches!(spans[1].kind, SpanKind::Pass(0)));
    assert_eq!(
        spans
            .iter()
            .filter(|s| matches!(s.kind, SpanKind::Pass(_)))
            .count(),
        job.passes.len()
    );
    // Inside each span: d1 and d2 are the derivatives of the poses (C2), and |dp/ds| = 1.
    let h = 1e-6;
    for sp in spans {
        for k in 1..10 {
            let s = sp.start + (sp.end - sp.start) * k as f64 / 10.0;
            let (a, b, c) = (path.sample(s - h), path.sample(s), path.sample(s + h));
            let v = (c.pose.translation.vector - a.pose.translation.vector) / (2.0 * h);
            assert!((v - b.d1.fixed_rows::<3>(0)).norm() < 1e-5, "{:?}", sp.kind);
            assert!((v.norm() - 1.0).abs() < 1e-4);
            let w = (c.pose.rotation * a.pose.rotation.inverse()).scaled_axis() / (2.0 * h);
            assert!(
                (w - b.d1.fixed_rows::<3>(3)).norm() < 1e-4 * (1.0 + w.norm()),
                "{:?}: w",
                sp.kind
            );
            let dd = (c.d1 - a.d1) / (2.0 * h);
            assert!(
                (dd - b.d2).norm() < 1e-2 * (1.0 + b.d2.norm()),
                "{:?}: d2",
                sp.kind
            );
        }
    }
    // The TCP stands off the mesh by 2 mm on the passes.
    let sp = spans[1];
    let p = path
        .sample(0.5 * (sp.start + sp.end))
        .pose
        .translation
        .vector;
    let local = frame
        .inverse_transform_point(&nalgebra::Point3::from(p))
        .coords;
    assert!((mesh.distance(&local) - 2e-3).abs() < 0.01e-3);
    // Feed on the passes, at rest at every span end.
    let timing = job.timing(&path).unwrap();
    let mid = timing.at(timing.time_at(0.5 * (sp.start + sp.end)));
    assert!((mid.sd - 0.02).abs() < 1e-12 && mid.sdd == 0.0);
    for sp in spans {
        for s in [sp.start, sp.end] {
            let t = timing.at(timing.time_at(s));
            assert!(
                t.sd.abs() < 1e-9 && t.sdd.abs() < 1e-6,
                "{:?} at {s}: {t:?}",
                sp.kind
            );
            assert!((t.s - s).abs() < 1e-9);
        }
    }
    // time_at inverts at.
    for k in 0..200 {
        let t = timing.duration() * k as f64 / 199.0;
        let st = timing.at(t);
        assert!((timing.time_at(st.s) - t).abs() < 1e-6 || st.sd < 1e-6);
    }
}

#[test]
fn a_planner_that_misses_the_part_is_an_error_naming_the_file() {
    let (mesh, _) = case("cylinder");
    let mut r = request(PlannerKind::Spiral, 5.0, 1.0);
    r.planner.axis = [0.0, 1.0, 0.0];
    r.planner.axis_point_mm = [500.0, 0.0, 500.0];
    // A spiral about an axis beside the part: its rays cross the half-cylinder from the side, and the
    // hits jump between the near and far flanks.
    let e = plan(&mesh, &r).unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains("cylinder.stl: pass ") && text.contains("do not make a smooth pass"),
        "{text}"
    );
    // A spiral shorter than one pitch along its axis.
    r.planner.axis_point_mm = [0.0; 3];
    r.planner.pitch_mm = 500.0;
    assert!(
        plan(&mesh, &r)
            .unwrap_err()
            .to_string()
            .contains("shorter along the axis than one pitch")
    );
}

#[test]
fn a_mesh_wound_inconsistently_is_refused_naming_the_edge_count() {
    // One triangle of a plate flipped: the passes were cut in two there and the run said nothing;
    // many flipped made NaN knots ("t: node 2 is not finite").
    let (n, step) = (21usize, 5.0);
    let v: Vec<[f64; 3]> = (0..n * n)
        .map(|k| [step * (k / n) as f64, step * (k % n) as f64, 0.0])
        .collect();
    let mut t = Vec::new();
    for i in 0..n - 1 {
        for j in 0..n - 1 {
            let (k, m) = ((i * n + j) as u32, n as u32);
            t.push([k, k + m, k + m + 1]);
            t.push([k, k + m + 1, k + 1]);
        }
    }
    let good = Mesh::from_triangles("plate", &v, &t, &MeshOptions::default()).unwrap();
    let r = request(PlannerKind::Raster, 10.0, 1.0);
    assert!(plan(&good, &r).is_ok());
    t[200].swap(1, 2);
    let flipped = Mesh::from_triangles("plate", &v, &t, &MeshOptions::default()).unwrap();
    // Triangle 200 is at the plate's edge: two of its edges are shared.
    assert_eq!(flipped.defects().inconsistent_edges, 2);
    let e = plan(&flipped, &r).unwrap_err().to_string();
    assert!(
        e.starts_with("plate: winding: 2 edge(s) join triangles wound in opposite directions"),
        "{e}"
    );
    assert!(e.contains("fix_winding"), "{e}");
    // Loaded with fix_winding, the plate is whole again and plans as the good one.
    let fixed = Mesh::from_triangles(
        "plate",
        &v,
        &t,
        &MeshOptions {
            fix_winding: true,
            ..MeshOptions::default()
        },
    )
    .unwrap();
    assert_eq!(fixed.defects().inconsistent_edges, 0);
    assert_eq!(fixed.face_normals(), good.face_normals());
    let (a, b) = (plan(&good, &r).unwrap(), plan(&fixed, &r).unwrap());
    assert_eq!(a.passes.len(), b.passes.len());
}

/// A 100 x 60 mm plate (2 mm grid) with a 20 x 20 mm hole at x in [40, 60], y in [20, 40].
fn holed_plate() -> Mesh {
    let (nx, ny) = (51, 31);
    let mut v = Vec::new();
    for i in 0..nx {
        for j in 0..ny {
            v.push([2.0 * i as f64, 2.0 * j as f64, 0.0]);
        }
    }
    let mut t = Vec::new();
    for i in 0..nx - 1 {
        for j in 0..ny - 1 {
            if (20..30).contains(&i) && (10..20).contains(&j) {
                continue;
            }
            let k = (i * ny + j) as u32;
            let n = ny as u32;
            t.push([k, k + n, k + n + 1]);
            t.push([k, k + n + 1, k + 1]);
        }
    }
    Mesh::from_triangles("holed", &v, &t, &MeshOptions::default()).unwrap()
}

#[test]
fn holes_split_passes_unless_bridged_and_short_pieces_can_be_dropped() {
    let mesh = holed_plate();
    assert_eq!(mesh.defects().boundary_loops, 2);
    let crosses = |p: &Pass| p.points.iter().any(|c| (0.02..0.04).contains(&c.p.y));
    // Plain: the passes through the hole's rows come in two pieces each.
    let job = plan(&mesh, &request(PlannerKind::Raster, 5.0, 1.0)).unwrap();
    let through: Vec<&Pass> = job.passes.iter().filter(|p| crosses(p)).collect();
    assert_eq!(through.len(), 8, "4 rows through the hole, 2 pieces each");
    for p in &through {
        let len = (p.points[p.points.len() - 1].p - p.points[0].p).norm();
        assert!((len - 0.04).abs() < 1e-9);
    }
    // min_hole_mm above the hole's width bridges it: one pass per row, its bridge on no triangle.
    let mut r = request(PlannerKind::Raster, 5.0, 1.0);
    r.planner.min_hole_mm = 25.0;
    let bridged = plan(&mesh, &r).unwrap();
    let through: Vec<&Pass> = bridged.passes.iter().filter(|p| crosses(p)).collect();
    assert_eq!(through.len(), 4);
    for p in &through {
        let off: Vec<&burnish::toolpath::ContactPoint> = p
            .points
            .iter()
            .filter(|c| c.triangle == NO_TRIANGLE)
            .collect();
        assert!(
            off.len() >= 19 && off.iter().all(|c| (0.04..=0.06).contains(&c.p.x)),
            "{}",
            off.len()
        );
    }
    // A hole wider than min_hole_mm stays open.
    r.planner.min_hole_mm = 15.0;
    assert_eq!(
        plan(&mesh, &r)
            .unwrap()
            .passes
            .iter()
            .filter(|p| crosses(p))
            .count(),
        8
    );
    // min_segment_mm above the pieces' 40 mm drops them; the full-width passes (100 mm) stay.
    let mut r = request(PlannerKind::Raster, 5.0, 1.0);
    r.planner.min_segment_mm = 45.0;
    let trimmed = plan(&mesh, &r).unwrap();
    assert_eq!(trimmed.passes.iter().filter(|p| crosses(p)).count(), 0);
    assert_eq!(trimmed.passes.len(), job.passes.len() - 8);
}

#[test]
fn spacings_that_imply_too_much_work_are_refused_before_it_starts() {
    // A hostile-input probe: line_spacing_mm = 1e-5 aborted on a 10 GB allocation, a spiral pitch of
    // 1e-5 mm never finished, and a boundary offset of 1e9 mm blamed point_spacing_mm.
    let (plane, _) = case("plane");
    let (cylinder, _) = case("cylinder");
    let cases: [(PlannerKind, &str, f64, &str); 5] = [
        (PlannerKind::Raster, "line", 1e-5, "line_spacing_mm"),
        (PlannerKind::Raster, "line", 1e-3, "point_spacing_mm"),
        (PlannerKind::CrossHatch, "line", 1e-4, "line_spacing_mm"),
        (PlannerKind::Spiral, "pitch", 1e-5, "pitch_mm"),
        (PlannerKind::Boundary, "offset", 1e9, "offset_mm"),
    ];
    for (planner, what, value, key) in cases {
        let mut r = request(planner, 5.0, 1.0);
        match what {
            "line" => r.planner.line_spacing_mm = value,
            "pitch" => {
                // The test cylinder's axis is y.
                r.planner.pitch_mm = value;
                r.planner.axis = [0.0, 1.0, 0.0];
            }
            _ => r.planner.offset_mm = value,
        }
        if key == "point_spacing_mm" {
            r.planner.point_spacing_mm = 1e-4;
        }
        let start = std::time::Instant::now();
        let mesh = if planner == PlannerKind::Spiral {
            &cylinder
        } else {
            &plane
        };
        let e = burnish::toolpath::plan_passes(mesh, &r.planner)
            .err()
            .unwrap_or_else(|| panic!("{planner:?} {what} = {value}: planned"));
        let msg = e.to_string();
        assert!(msg.contains(key), "{planner:?} {what} = {value}: {msg}");
        assert!(
            start.elapsed().as_secs_f64() < 1.0,
            "{planner:?} {what} = {value}: took {:?} to refuse",
            start.elapsed()
        );
    }
}

#[test]
fn planner_and_tool_values_beyond_any_part_are_named() {
    use burnish::toolpath::{PlannerParams, ToolParams};
    // Each was accepted and failed later as "the planner finds no pass", or passed silently.
    let d = PlannerParams::default();
    for (p, key, says) in [
        (
            PlannerParams {
                line_spacing_mm: 1e300,
                ..d.clone()
            },
            "line_spacing_mm",
            "1e300 mm is beyond 20000 mm",
        ),
        (
            PlannerParams {
                point_spacing_mm: 1e300,
                ..d.clone()
            },
            "point_spacing_mm",
            "beyond 20000 mm",
        ),
        (
            PlannerParams {
                direction_deg: 1e300,
                ..d.clone()
            },
            "direction_deg",
            "within +-360",
        ),
        (
            PlannerParams {
                planner: PlannerKind::Spiral,
                axis_point_mm: [1e300, 0.0, 0.0],
                ..d.clone()
            },
            "axis_point_mm[0]",
            "1e300 mm",
        ),
    ] {
        let err = p.check().unwrap_err().to_string();
        assert!(err.contains(key) && err.contains(says), "{err}");
    }
    d.check().unwrap();
    let t = ToolParams::default();
    for (tool, key) in [
        (
            ToolParams {
                speed_mm_s: 1e300,
                ..t.clone()
            },
            "speed_mm_s",
        ),
        (
            ToolParams {
                blend_time_s: 1e300,
                ..t.clone()
            },
            "blend_time_s",
        ),
    ] {
        let err = tool.check().unwrap_err().to_string();
        assert!(err.contains(key) && err.contains("1e300"), "{err}");
    }
    t.check().unwrap();
}
