//! `burnish plan`: the experiment, from configuration to files.

use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result};
use burnish::analysis::workspace::{
    DEFAULT_SEED, PathInWorkspace, path_in_workspace, sample_workspace,
};
use burnish::dynamics::{Sensitivity, SensitivityOptions, sensitivity};
use burnish::experiment::{MethodKind, MethodResult, Setting, compare};
use burnish::kinematics::condition_number;
use burnish::nodes::{NodeState, plan_nodes};
use burnish::{Real, paper};
use serde_json::{Value, json};

use crate::config::{Config, Setup};
use crate::output::Output;

/// How long each stage took [s] (compute only, no file writing).
#[derive(Debug, Clone, Copy, Default)]
pub struct Timings {
    /// Node states.
    pub nodes_s: f64,
    /// Interpolation, sampling, metrics and energy of every method.
    pub methods_s: f64,
    /// Energy sensitivity study.
    pub sensitivity_s: f64,
    /// Workspace cloud for the report.
    pub workspace_s: f64,
}

/// Everything `plan` computed, before it is written.
pub struct PlanResult {
    /// The effective configuration.
    pub config: Config,
    /// Robot, path, timing, options.
    pub setup: Setup,
    /// The node states.
    pub nodes: Vec<NodeState>,
    /// Per method: trajectory, samples, metrics, energy.
    pub methods: Vec<MethodResult>,
    /// The energy ranking's robustness, when computed.
    pub sensitivity: Option<Sensitivity>,
    /// Workspace cloud [m] and the path check, when sampled.
    pub workspace: Option<(Vec<[f64; 3]>, PathInWorkspace)>,
    /// Compute times.
    pub timings: Timings,
}

impl PlanResult {
    /// The result of a method, if it was run.
    pub fn method(&self, kind: MethodKind) -> Option<&MethodResult> {
        self.methods.iter().find(|m| m.kind() == kind)
    }
}

/// Stage messages on a spinner (stderr, terminals only; hidden otherwise).
pub struct Progress(indicatif::ProgressBar);

impl Progress {
    /// A spinner when `show` and stderr is a terminal, nothing otherwise.
    pub fn new(show: bool) -> Progress {
        use std::io::IsTerminal;
        if show && std::io::stderr().is_terminal() {
            let bar = indicatif::ProgressBar::new_spinner();
            bar.set_style(
                indicatif::ProgressStyle::with_template("{spinner} {msg} ({elapsed})")
                    .unwrap_or_else(|_| indicatif::ProgressStyle::default_spinner()),
            );
            bar.enable_steady_tick(std::time::Duration::from_millis(100));
            Progress(bar)
        } else {
            Progress(indicatif::ProgressBar::hidden())
        }
    }

    fn stage(&self, message: &str) {
        self.0.set_message(message.to_string());
    }

    fn done(&self) {
        self.0.finish_and_clear();
    }
}

/// Runs the experiment of `config` (no files touched), reporting its stages on `progress`.
pub fn compute_with(config: Config, progress: &Progress) -> Result<PlanResult> {
    progress.stage("checking the configuration");
    let setup = config.build()?;
    progress.stage(&format!("joint states at {} nodes", setup.nodes.count));
    let mut timings = Timings::default();
    let start = Instant::now();
    let nodes = plan_nodes(
        &setup.robot,
        setup.path.as_ref(),
        &setup.timing,
        &setup.nodes,
    )
    .context("computing the joint states at the nodes")?;
    timings.nodes_s = start.elapsed().as_secs_f64();
    let setting = Setting {
        robot: &setup.robot,
        path: setup.path.as_ref(),
        timing: &setup.timing,
        node_options: &setup.nodes,
    };
    let mut options = setup.method_options;
    options.energy = config.energy.enabled;
    let start = Instant::now();
    let methods =
        compare(&setup.methods, &setting, &nodes, &options).context("comparing the methods")?;
    timings.methods_s = start.elapsed().as_secs_f64();

    progress.stage("energy sensitivity study");
    let start = Instant::now();
    let paper_methods: Vec<(&str, &burnish::Samples)> = methods
        .iter()
        .filter(|m| m.kind().in_paper_energy_comparison() && m.energy.is_some())
        .map(|m| (m.kind().name(), &m.samples))
        .collect();
    let sensitivity =
        if config.energy.enabled && config.energy.sensitivity && paper_methods.len() >= 2 {
            let sets: Vec<(&str, &burnish::Robot)> = setup
                .inertia_sets
                .iter()
                .map(|(n, r)| (n.as_str(), r))
                .collect();
            let opts = SensitivityOptions {
                relative_change: config.energy.relative_change,
                ..SensitivityOptions::default()
            };
            Some(
                sensitivity(&setup.robot, &paper_methods, &sets, &opts)
                    .context("energy sensitivity study")?,
            )
        } else {
            None
        };
    timings.sensitivity_s = start.elapsed().as_secs_f64();

    let start = Instant::now();
    let workspace =
        if config.report.workspace_samples > 0 && (config.report.html || config.report.plots) {
            let cloud = sample_workspace(
                &setup.robot,
                config.report.workspace_samples,
                DEFAULT_SEED,
                |_| {},
            );
            let edge = crate::workspace::voxel_for(config.report.workspace_samples);
            let check = path_in_workspace(&setup.robot, &cloud, setup.path.as_ref(), 181, edge);
            Some((cloud.iter().map(|p| [p.x, p.y, p.z]).collect(), check))
        } else {
            None
        };
    timings.workspace_s = start.elapsed().as_secs_f64();
    Ok(PlanResult {
        config,
        setup,
        nodes,
        methods,
        sensitivity,
        workspace,
        timings,
    })
}

/// `nodes.csv`: one row per node.
pub fn nodes_csv(nodes: &[NodeState]) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header: Vec<String> = ["t_s", "x_m", "y_m", "z_m", "qw", "qx", "qy", "qz"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    for (prefix, unit) in [("q", "rad"), ("qd", "rad_s"), ("qdd", "rad_s2")] {
        for j in 1..=6 {
            header.push(format!("{prefix}{j}_{unit}"));
        }
    }
    w.write_record(&header)?;
    for n in nodes {
        let p = n.cartesian.pose.translation.vector;
        let q = n.cartesian.pose.rotation.quaternion();
        let mut row: Vec<Real> = vec![n.t, p.x, p.y, p.z, q.w, q.i, q.j, q.k];
        row.extend(n.joints.q.iter());
        row.extend(n.joints.qd.iter());
        row.extend(n.joints.qdd.iter());
        w.write_record(row.iter().map(|x| x.to_string()))?;
    }
    Ok(w.into_inner()?)
}

fn joints(v: &burnish::Joints) -> Value {
    json!(v.as_slice())
}

/// The energy of `kind` relative to the LSPB baseline, when both were computed.
pub fn energy_ratio(r: &PlanResult, kind: MethodKind) -> Option<Real> {
    let base = r.method(MethodKind::Lspb)?.energy?.energy_j;
    let e = r.method(kind)?.energy?.energy_j;
    Some(e / base)
}

/// The plain-language finding of the energy comparison, next to the paper's.
pub fn energy_statement(r: &PlanResult) -> Option<String> {
    let b = energy_ratio(r, MethodKind::BSpline)?;
    let q = energy_ratio(r, MethodKind::Quintic)?;
    let mut order: Vec<(MethodKind, Real)> =
        [MethodKind::Lspb, MethodKind::Quintic, MethodKind::BSpline]
            .iter()
            .filter_map(|&k| Some((k, r.method(k)?.energy?.energy_j)))
            .collect();
    order.sort_by(|a, c| a.1.total_cmp(&c.1));
    let ours: Vec<&str> = order.iter().map(|(k, _)| k.label()).collect();
    let same_order = ours
        == [
            "quintic B-spline",
            "LSPB (no interpolation)",
            "quintic polynomial",
        ];
    let spread = (b.max(q).max(1.0) - b.min(q).min(1.0)) * 100.0;
    let robust = r.sensitivity.as_ref().map(|s| {
        format!(
            " Under the sensitivity study (each drive-train parameter +-{:.0} %, and the other inertia sets) the lowest-energy method stays the same in {} of {} cases and the full order in {} of {}.",
            r.config.energy.relative_change * 100.0,
            s.best_kept(),
            s.cases.len(),
            s.order_kept(),
            s.cases.len()
        )
    });
    Some(format!(
        "Burnish finds, from lowest to highest energy: {}. Ratios to the LSPB baseline: quintic B-spline {b:.3}, quintic polynomial {q:.3} (the paper: 0.975 and 1.246, from RobotStudio). {} The methods differ by {spread:.1} % at most: they pass through the same nodes at the same times along a slow 30 s helix, so gravity, friction and copper losses of the holding torques dominate, and the differences come from the small accelerations between nodes. The paper's larger spread cannot be reproduced without RobotStudio's motor model (not public, paper-notes.md item 10); it reports joules as watt-hours (item 9); its \"no interpolation\" run was the controller's own blending, not a trajectory through the same nodes at the same times (item 11); and its three runs took different times (its Figs. 10-11 run to 80-100 s), while an arm holding itself against gravity draws power all the time, so a longer run costs more energy whatever its smoothness.{}",
        ours.join(" < "),
        if same_order {
            "The order agrees with the paper's."
        } else {
            "The order differs from the paper's (B-spline < no interpolation < quintic)."
        },
        robust.unwrap_or_default()
    ))
}

/// The drive-train lines shown wherever energy is shown.
pub fn drive_assumptions(r: &PlanResult) -> Vec<String> {
    let robot = &r.setup.robot;
    let mut lines = Vec::new();
    let preset = r.config.robot.file.is_none();
    lines.push(if preset {
        "ASSUMPTION: no public IRB120 drive-train data exist (irb120.md section 3); every number below is an estimate from other robots and generic servo motors (irb120.md section 3.4). Energies are model outputs, not measurements.".to_string()
    } else {
        format!("Drive train from the robot file of {}.", robot.name())
    });
    for (i, d) in robot.dynamics().drives.iter().enumerate() {
        if let Some(d) = d {
            lines.push(format!(
                "joint {}: gear ratio {:.0}, rotor inertia {:.2e} kg m2, Kt {:.2} N m/A, R {:.1} ohm, gear efficiency {:.2}, viscous {:.3} N m s/rad, Coulomb {:.2} N m (link side), regeneration {:.2}",
                i + 1,
                d.gear_ratio,
                d.rotor_inertia,
                d.torque_constant,
                d.resistance,
                d.gear_efficiency,
                d.viscous,
                d.coulomb,
                d.regeneration
            ));
        }
    }
    if preset {
        lines.push("Link masses and centres of mass: ROS-Industrial URDF (CAD, cable harness excluded); inertia tensors: SolidWorks export (irb120.md section 2.6).".into());
    }
    lines
}

fn method_json(r: &PlanResult, m: &MethodResult) -> Value {
    let rates = &m.rates;
    let d = &m.deviation;
    let mut v = json!({
        "label": m.kind().label(),
        "samples": m.samples.len(),
        "duration_s": rates.duration_s,
        "max_abs_qd_rad_s": joints(&rates.max_abs_qd),
        "max_abs_qdd_rad_s2": joints(&rates.max_abs_qdd),
        "max_abs_qddd_rad_s3": joints(&rates.max_abs_qddd),
        "squared_jerk_rad2_s5": joints(&rates.squared_jerk),
        "squared_jerk_total_rad2_s5": rates.squared_jerk_total(),
        "sawtooth_reversals": rates.sawtooth,
        "sawtooth_total": rates.sawtooth_total(),
        "tcp_deviation": {
            "sync_max_mm": d.sync_max_m * 1e3,
            "sync_rms_mm": d.sync_rms_m * 1e3,
            "geometric_max_mm": d.geometric_max_m * 1e3,
            "geometric_rms_mm": d.geometric_rms_m * 1e3,
            "orientation_max_deg": d.orientation_max_rad.to_degrees(),
            "orientation_rms_deg": d.orientation_rms_rad.to_degrees(),
        },
        "limit_violations": m.violations.iter().map(|x| json!({
            "joint": x.joint,
            "kind": x.kind.name(),
            "t_s": x.t,
            "value": x.value,
            "limit": x.limit,
            "interval_s": [x.interval.0, x.interval.1],
        })).collect::<Vec<_>>(),
    });
    if let Some(c) = &m.continuity {
        v["continuity"] = json!({
            "jump_by_order": c.jump,
            "relative_jump_by_order": c.relative_jump,
            "class": format!("C{}", c.class.max(0)),
            "continuous_orders": c.class,
        });
    }
    if let Some(e) = &m.energy {
        v["energy_j"] = json!(e.energy_j);
        v["peak_power_w"] = json!(e.peak_power_w);
        v["energy_per_joint_j"] = joints(&e.energy_per_joint_j);
        v["rms_torque_nm"] = joints(&e.rms_torque_nm);
        v["max_torque_nm"] = joints(&e.max_torque_nm);
        v["rms_current_a"] = joints(&e.rms_current_a);
        if let Some(ratio) = energy_ratio(r, m.kind()) {
            v["energy_ratio_to_lspb"] = json!(ratio);
        }
    }
    v
}

/// The `summary.json` document.
pub fn summary(r: &PlanResult) -> Value {
    let robot = &r.setup.robot;
    let nodes = &r.nodes;
    let conditions: Vec<Real> = nodes
        .iter()
        .map(|n| condition_number(&robot.jacobian(&n.joints.q)))
        .collect();
    let (worst_node, worst_condition) = conditions.iter().enumerate().fold(
        (0, 0.0),
        |(bi, bc), (i, &c)| if c > bc { (i, c) } else { (bi, bc) },
    );
    let per_joint = |f: &dyn Fn(usize) -> Real| json!((0..6).map(f).collect::<Vec<_>>());
    let max_abs = |f: &dyn Fn(&NodeState) -> burnish::Joints, j: usize| {
        nodes.iter().map(|n| f(n)[j].abs()).fold(0.0, Real::max)
    };
    let limits = robot.limits();
    let mut methods = serde_json::Map::new();
    for m in &r.methods {
        methods.insert(m.kind().name().to_string(), method_json(r, m));
    }
    let mut doc = json!({
        "burnish_version": env!("CARGO_PKG_VERSION"),
        "robot": robot.name(),
        "path": {
            "description": r.setup.path.describe(),
            "length_m": r.setup.path.length(),
        },
        "duration_s": r.setup.timing.duration(),
        "config": serde_json::to_value(&r.config).unwrap_or(Value::Null),
        "nodes": {
            "count": nodes.len(),
            "interval_s": nodes.get(1).map(|n| n.t - nodes[0].t),
            "max_condition_number": worst_condition,
            "max_condition_node": worst_node,
            "min_manipulability_m3": nodes.iter().map(|n| robot.manipulability(&n.joints.q)).fold(Real::INFINITY, Real::min),
            "q_min_rad": per_joint(&|j| nodes.iter().map(|n| n.joints.q[j]).fold(Real::INFINITY, Real::min)),
            "q_max_rad": per_joint(&|j| nodes.iter().map(|n| n.joints.q[j]).fold(Real::NEG_INFINITY, Real::max)),
            "max_abs_qd_rad_s": per_joint(&|j| max_abs(&|n| n.joints.qd, j)),
            "max_abs_qdd_rad_s2": per_joint(&|j| max_abs(&|n| n.joints.qdd, j)),
            "speed_utilisation": per_joint(&|j| max_abs(&|n| n.joints.qd, j) / limits[j].max_speed),
            "max_joint_step_rad": per_joint(&|j| nodes.windows(2).map(|w| (w[1].joints.q[j] - w[0].joints.q[j]).abs()).fold(0.0, Real::max)),
        },
        "methods": Value::Object(methods),
        "compute_time_s": {
            "nodes": r.timings.nodes_s,
            "methods": r.timings.methods_s,
            "sensitivity": r.timings.sensitivity_s,
            "workspace": r.timings.workspace_s,
        },
        "departures_from_paper": paper::DEPARTURES.iter().map(|d| json!({
            "paper": d.paper, "paper_says": d.paper_says, "burnish": d.burnish,
        })).collect::<Vec<_>>(),
    });
    if r.methods.iter().any(|m| m.energy.is_some()) {
        let burnish: Vec<Value> = [MethodKind::Lspb, MethodKind::Quintic, MethodKind::BSpline]
            .iter()
            .filter_map(|&k| {
                let e = r.method(k)?.energy?;
                Some(json!({
                    "method": k.name(),
                    "energy_j": e.energy_j,
                    "peak_power_w": e.peak_power_w,
                    "ratio_to_lspb": energy_ratio(r, k),
                }))
            })
            .collect();
        doc["energy_comparison"] = json!({
            "paper": paper::PAPER_ENERGY.iter().map(|(m, e, ratio)| json!({
                "method": m, "energy_as_printed": e, "unit_as_printed": "watt-hours (most likely joules)", "ratio_to_no_interpolation": ratio,
            })).collect::<Vec<_>>(),
            "burnish": burnish,
            "statement": energy_statement(r),
            "assumptions": drive_assumptions(r),
        });
    }
    if let Some(s) = &r.sensitivity {
        doc["energy_sensitivity"] = json!({
            "methods": s.methods,
            "nominal_energy_j": s.nominal.energy_j,
            "nominal_order": s.nominal.order.iter().map(|&i| s.methods[i].clone()).collect::<Vec<_>>(),
            "cases": s.cases.iter().map(|c| json!({
                "label": c.label,
                "energy_j": c.ranking.energy_j,
                "order": c.ranking.order.iter().map(|&i| s.methods[i].clone()).collect::<Vec<_>>(),
                "same_as_nominal": c.same_as_nominal,
            })).collect::<Vec<_>>(),
            "best_method_kept": s.best_kept(),
            "order_kept": s.order_kept(),
            "robust": s.robust(),
        });
    }
    if let Some((cloud, check)) = &r.workspace {
        doc["workspace"] = json!({
            "samples": cloud.len(),
            "path_points_checked": check.points,
            "path_points_inside_cloud": check.inside_cloud,
            "path_poses_reachable": check.reachable_pose,
            "voxel_m": check.voxel_m,
            "path_inside": check.inside(),
        });
    }
    doc
}

/// Runs `plan` and writes its files into `out_dir`; returns the text to print. `show_progress` shows a
/// spinner with the stages on a terminal.
pub fn run(
    config: Config,
    out_dir: &Path,
    color: bool,
    json_out: bool,
    show_progress: bool,
) -> Result<String> {
    let progress = Progress::new(show_progress);
    let result = compute_with(config, &progress);
    let result = match result {
        Ok(r) => r,
        Err(e) => {
            progress.done();
            return Err(e);
        }
    };
    progress.stage("plots, exports and the report");
    let summary = summary(&result);
    let mut out = Output::default();
    out.add("nodes.csv", nodes_csv(&result.nodes)?);
    out.add(
        "summary.json",
        serde_json::to_string_pretty(&summary)? + "\n",
    );
    crate::files::add_method_files(&mut out, &result)?;
    crate::files::add_exports(&mut out, &result)?;
    if result.config.report.plots || result.config.report.html {
        let figures = crate::files::plots(&result);
        if result.config.report.plots {
            for f in &figures {
                out.add(format!("plots/{}.svg", f.file), f.svg.clone());
            }
        }
        if result.config.report.html {
            out.add(
                "report.html",
                crate::files::report_html(&result, &summary, &figures)?,
            );
        }
    }
    let text = if json_out {
        serde_json::to_string_pretty(&summary)? + "\n"
    } else {
        crate::table::text_summary(&result, &summary, color)
    };
    let count = out.paths().count();
    progress.stage("writing files");
    let committed = out.commit(out_dir);
    progress.done();
    committed?;
    Ok(if json_out {
        text
    } else {
        format!("{text}wrote {count} files in {}\n", out_dir.display())
    })
}
