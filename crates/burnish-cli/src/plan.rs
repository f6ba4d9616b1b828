//! `burnish plan`: the experiment, from configuration to files.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};
use burnish::kinematics::condition_number;
use burnish::nodes::{NodeState, plan_nodes};
use burnish::{Real, paper};
use serde_json::{Value, json};

use crate::config::{Config, Experiment};
use crate::output::Output;

/// Everything `plan` computed, before it is written.
pub struct PlanResult {
    /// The effective configuration.
    pub config: Config,
    /// Robot, path, timing.
    pub experiment: Experiment,
    /// The node states.
    pub nodes: Vec<NodeState>,
}

/// Runs the experiment of `config` (no files touched).
pub fn compute(config: Config) -> Result<PlanResult> {
    let experiment = config.build()?;
    let nodes = plan_nodes(
        &experiment.robot,
        experiment.path.as_ref(),
        &experiment.timing,
        &experiment.nodes,
    )
    .context("computing the joint states at the nodes")?;
    Ok(PlanResult {
        config,
        experiment,
        nodes,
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

fn per_joint(f: impl Fn(usize) -> Real) -> Value {
    json!((0..6).map(f).collect::<Vec<_>>())
}

/// The `summary.json` document.
pub fn summary(r: &PlanResult) -> Value {
    let robot = &r.experiment.robot;
    let nodes = &r.nodes;
    let conditions: Vec<Real> = nodes
        .iter()
        .map(|n| condition_number(&robot.jacobian(&n.joints.q)))
        .collect();
    let (worst_node, worst_condition) = conditions.iter().enumerate().fold(
        (0, 0.0),
        |(bi, bc), (i, &c)| if c > bc { (i, c) } else { (bi, bc) },
    );
    let max_abs = |f: &dyn Fn(&NodeState) -> burnish::Joints, j: usize| {
        nodes.iter().map(|n| f(n)[j].abs()).fold(0.0, Real::max)
    };
    let limits = robot.limits();
    json!({
        "burnish_version": env!("CARGO_PKG_VERSION"),
        "robot": robot.name(),
        "path": {
            "description": r.experiment.path.describe(),
            "length_m": r.experiment.path.length(),
        },
        "duration_s": r.experiment.timing.duration(),
        "config": serde_json::to_value(&r.config).unwrap_or(Value::Null),
        "nodes": {
            "count": nodes.len(),
            "interval_s": nodes.get(1).map(|n| n.t - nodes[0].t),
            "max_condition_number": worst_condition,
            "max_condition_node": worst_node,
            "min_manipulability_m3": nodes.iter().map(|n| robot.manipulability(&n.joints.q)).fold(Real::INFINITY, Real::min),
            "q_min_rad": per_joint(|j| nodes.iter().map(|n| n.joints.q[j]).fold(Real::INFINITY, Real::min)),
            "q_max_rad": per_joint(|j| nodes.iter().map(|n| n.joints.q[j]).fold(Real::NEG_INFINITY, Real::max)),
            "max_abs_qd_rad_s": per_joint(|j| max_abs(&|n| n.joints.qd, j)),
            "max_abs_qdd_rad_s2": per_joint(|j| max_abs(&|n| n.joints.qdd, j)),
            "speed_utilisation": per_joint(|j| max_abs(&|n| n.joints.qd, j) / limits[j].max_speed),
            "max_joint_step_rad": per_joint(|j| nodes.windows(2).map(|w| (w[1].joints.q[j] - w[0].joints.q[j]).abs()).fold(0.0, Real::max)),
        },
        "departures_from_paper": paper::DEPARTURES.iter().map(|d| json!({
            "paper": d.paper, "paper_says": d.paper_says, "burnish": d.burnish,
        })).collect::<Vec<_>>(),
    })
}

/// The short text summary printed to the terminal.
pub fn text_summary(r: &PlanResult, summary: &Value) -> String {
    let mut s = String::new();
    let n = &r.nodes;
    let _ = writeln!(s, "robot     {}", r.experiment.robot.name());
    let _ = writeln!(s, "path      {}", r.experiment.path.describe());
    let _ = writeln!(
        s,
        "timing    {:.3} s, {} nodes {:.4} s apart",
        r.experiment.timing.duration(),
        n.len(),
        n.get(1).map_or(0.0, |x| x.t - n[0].t)
    );
    let _ = writeln!(
        s,
        "Jacobian  worst condition number {:.1} at node {}",
        summary["nodes"]["max_condition_number"]
            .as_f64()
            .unwrap_or(0.0),
        summary["nodes"]["max_condition_node"]
    );
    let _ = writeln!(
        s,
        "joint     q range [deg]        max |qd| [deg/s]  max |qdd| [deg/s2]  speed use"
    );
    for j in 0..6 {
        let lo = n
            .iter()
            .map(|x| x.joints.q[j])
            .fold(Real::INFINITY, Real::min);
        let hi = n
            .iter()
            .map(|x| x.joints.q[j])
            .fold(Real::NEG_INFINITY, Real::max);
        let qd = n.iter().map(|x| x.joints.qd[j].abs()).fold(0.0, Real::max);
        let qdd = n.iter().map(|x| x.joints.qdd[j].abs()).fold(0.0, Real::max);
        let _ = writeln!(
            s,
            "  {}       {:>8.3} .. {:>8.3}  {:>14.4}  {:>18.5}  {:>8.3} %",
            j + 1,
            lo.to_degrees(),
            hi.to_degrees(),
            qd.to_degrees(),
            qdd.to_degrees(),
            100.0 * qd / r.experiment.robot.limits()[j].max_speed
        );
    }
    s
}

/// Runs `plan` and writes its files into `out_dir`; returns the text summary.
pub fn run(config: Config, out_dir: &Path) -> Result<String> {
    let result = compute(config)?;
    let summary = summary(&result);
    let mut out = Output::default();
    out.add("nodes.csv", nodes_csv(&result.nodes)?);
    out.add(
        "summary.json",
        serde_json::to_string_pretty(&summary)? + "\n",
    );
    let text = text_summary(&result, &summary);
    let written: Vec<String> = out.paths().map(|p| p.display().to_string()).collect();
    out.commit(out_dir)?;
    Ok(format!(
        "{text}wrote {} in {}\n",
        written.join(", "),
        out_dir.display()
    ))
}
