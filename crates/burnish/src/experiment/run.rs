//! Running an experiment: configuration -> setup -> nodes -> methods -> energy sensitivity ->
//! workspace cloud, with the stages reported to a [`Progress`].

use std::time::Instant;

use super::config::{Config, EnergyPlan, ProcessSetup, Setup};
use super::methods::{MethodKind, MethodResult, Setting, compare};
use super::summary::Summary;
use crate::analysis::workspace::{
    DEFAULT_SEED, PathInWorkspace, path_in_workspace, sample_workspace, voxel_for,
};
use crate::dynamics::{Sensitivity, SensitivityOptions, sensitivity};
use crate::error::{Error, Result};
use crate::kinematics::condition_number;
use crate::math::Real;
use crate::nodes::{NodeState, plan_nodes};
use crate::process::{EvaluateOptions, MethodRemoval, RemovalSurface, evaluate};

/// Path points of the report's workspace check.
pub const WORKSPACE_PATH_POINTS: usize = 181;

/// Where a long run reports its stages (a spinner on a terminal, a log, nothing).
pub trait Progress: Sync {
    /// A new stage starts: `message` says what it does ("joint states at 71 nodes").
    fn stage(&self, message: &str);
}

/// A [`Progress`] that shows nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoProgress;

impl Progress for NoProgress {
    fn stage(&self, _message: &str) {}
}

/// How long each stage took [s] (compute only).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct StageTimes {
    /// Node states.
    #[serde(rename = "nodes")]
    pub nodes_s: Real,
    /// Interpolation, sampling, metrics and energy of every method.
    #[serde(rename = "methods")]
    pub methods_s: Real,
    /// Energy sensitivity study.
    #[serde(rename = "sensitivity")]
    pub sensitivity_s: Real,
    /// Workspace cloud for the report.
    #[serde(rename = "workspace")]
    pub workspace_s: Real,
    /// The removal of every method (`[process]` only).
    #[serde(rename = "removal", skip_serializing_if = "Option::is_none")]
    pub removal_s: Option<Real>,
}

/// The Monte Carlo workspace cloud shown in the report, and the path checked against it.
#[derive(Debug, Clone, PartialEq)]
pub struct WorkspaceCheck {
    /// Reachable TCP positions [m].
    pub cloud: Vec<[Real; 3]>,
    /// The path's points checked against the cloud and by IK.
    pub check: PathInWorkspace,
}

/// Everything an experiment computed: the typed result the CLI, the report, the exports and the
/// Python package render from.
#[derive(Debug)]
pub struct Plan {
    /// The effective configuration (defaults filled in).
    pub config: Config,
    /// Robot, path, timing and options.
    pub setup: Setup,
    /// The node states.
    pub nodes: Vec<NodeState>,
    /// The Jacobian's 2-norm condition number at each node (finite: an infinite one fails the run).
    pub node_conditions: Vec<Real>,
    /// Per method: trajectory, samples, metrics, energy; in the configuration's order.
    pub methods: Vec<MethodResult>,
    /// The energy ranking's robustness, when computed.
    pub sensitivity: Option<Sensitivity>,
    /// The workspace cloud and path check, when the report or plots want them.
    pub workspace: Option<WorkspaceCheck>,
    /// Per method, in the order of [`Plan::methods`]: its removal on the part, when `[process]` is
    /// present.
    pub removal: Option<Vec<MethodRemoval>>,
    /// Compute times.
    pub times: StageTimes,
}

impl Plan {
    /// The result of a method, if it was run.
    pub fn method(&self, kind: MethodKind) -> Option<&MethodResult> {
        self.methods.iter().find(|m| m.kind() == kind)
    }

    /// The methods whose continuous trajectory breaks a joint limit (range, speed, acceleration or
    /// jerk), in the configuration's order.
    pub fn violating_methods(&self) -> Vec<MethodKind> {
        self.methods
            .iter()
            .filter(|m| !m.violations.is_empty())
            .map(MethodResult::kind)
            .collect()
    }

    /// The summary (`summary.json`).
    pub fn summary(&self) -> Summary {
        Summary::of(self)
    }
}

/// Runs the experiment of `config`; no files are touched.
///
/// # Errors
/// The configuration's errors ([`Config::build`]); unreachable, singular or discontinuous nodes;
/// the interpolators' and the energy model's errors; non-finite results (a quantity that cannot be
/// represented is an error naming it, never a `null` in the summary).
pub fn run(config: Config, progress: &dyn Progress) -> Result<Plan> {
    progress.stage("checking the configuration");
    let setup = config.build()?;
    run_setup(config, setup, progress)
}

/// [`run`] on a setup already built from `config`.
///
/// # Errors
/// As [`run`], past the configuration.
pub fn run_setup(config: Config, setup: Setup, progress: &dyn Progress) -> Result<Plan> {
    let mut times = StageTimes::default();
    progress.stage(&format!("joint states at {} nodes", setup.nodes.count));
    let start = Instant::now();
    let nodes = plan_nodes(
        &setup.robot,
        setup.path.as_ref(),
        &setup.timing,
        &setup.nodes,
    )
    .map_err(|e| e.within("computing the joint states at the nodes"))?;
    let mut node_conditions = Vec::with_capacity(nodes.len());
    for (i, n) in nodes.iter().enumerate() {
        let c = condition_number(&setup.robot.jacobian(&n.joints.q));
        if !c.is_finite() {
            return Err(Error::Singular {
                node: i,
                condition: c,
                bound: setup.nodes.max_condition,
            });
        }
        node_conditions.push(c);
    }
    times.nodes_s = start.elapsed().as_secs_f64();

    progress.stage(&format!(
        "{} methods: interpolation, sampling, metrics{}",
        setup.methods.len(),
        if setup.method_options.energy {
            ", energy"
        } else {
            ""
        }
    ));
    let setting = Setting {
        robot: &setup.robot,
        path: setup.path.as_ref(),
        timing: &setup.timing,
        node_options: &setup.nodes,
    };
    let start = Instant::now();
    let methods = compare(&setup.methods, &setting, &nodes, &setup.method_options)
        .map_err(|e| e.within("comparing the methods"))?;
    times.methods_s = start.elapsed().as_secs_f64();
    for m in &methods {
        m.check_finite()?;
    }

    let start = Instant::now();
    let removal = match &setup.process {
        Some(process) => {
            progress.stage(&format!("removal of {} methods on the part", methods.len()));
            let r = method_removal(&setup, process, &methods)
                .map_err(|e| resolution_error(e, process))
                .map_err(|e| e.within("evaluating the removal ([process])"))?;
            times.removal_s = Some(start.elapsed().as_secs_f64());
            Some(r)
        }
        None => None,
    };

    let start = Instant::now();
    let paper_methods: Vec<(&str, &crate::Samples)> = methods
        .iter()
        .filter(|m| m.kind().in_paper_energy_comparison() && m.energy.is_some())
        .map(|m| (m.kind().name(), &m.samples))
        .collect();
    let sensitivity = if setup.energy == EnergyPlan::On
        && config.energy.sensitivity
        && paper_methods.len() >= 2
    {
        progress.stage("energy sensitivity study");
        let sets: Vec<(&str, &crate::Robot)> = setup
            .inertia_sets
            .iter()
            .map(|(n, r)| (n.as_str(), r))
            .collect();
        let opts = SensitivityOptions {
            relative_change: config.energy.relative_change,
            ..SensitivityOptions::default()
        };
        let s = sensitivity(&setup.robot, &paper_methods, &sets, &opts)
            .map_err(|e| e.within("energy sensitivity study"))?;
        let finite = s.nominal.energy_j.iter().all(|e| e.is_finite())
            && s.cases
                .iter()
                .all(|c| c.ranking.energy_j.iter().all(|e| e.is_finite()));
        if !finite {
            return Err(Error::invalid(
                "energy sensitivity study",
                "an energy is not finite (check the robot's gravity, inertial and drive data)",
            ));
        }
        Some(s)
    } else {
        None
    };
    times.sensitivity_s = start.elapsed().as_secs_f64();

    let start = Instant::now();
    let samples = config.report.workspace_samples;
    let workspace = if samples > 0 && (config.report.html || config.report.plots) {
        progress.stage(&format!("workspace cloud of {samples} samples"));
        let cloud = sample_workspace(&setup.robot, samples, DEFAULT_SEED, |_| {})?;
        let check = path_in_workspace(
            &setup.robot,
            &cloud,
            setup.path.as_ref(),
            WORKSPACE_PATH_POINTS,
            voxel_for(samples),
        );
        Some(WorkspaceCheck {
            cloud: cloud.iter().map(|p| [p.x, p.y, p.z]).collect(),
            check,
        })
    } else {
        None
    };
    times.workspace_s = start.elapsed().as_secs_f64();
    Ok(Plan {
        config,
        setup,
        nodes,
        node_conditions,
        methods,
        sensitivity,
        workspace,
        removal,
        times,
    })
}

/// The removal of every method's samples on the part: the mesh's vertices for a mesh job, else one
/// grid on the workpiece x-y plane covering every method's contacts (so that the methods' depth maps
/// share their points) plus the tool's support radius.
fn method_removal(
    setup: &Setup,
    process: &ProcessSetup,
    methods: &[MethodResult],
) -> Result<Vec<MethodRemoval>> {
    let tool = &process.tool;
    let options = EvaluateOptions::default();
    let surface = match (&setup.schedule, &setup.mesh) {
        // The schedule's surface, so that each method is judged on the target's own points.
        (Some(s), _) => s.surface.clone(),
        (None, Some(m)) => {
            RemovalSurface::from_mesh(&m.mesh, &m.base_from_workpiece, process.resolution)?
        }
        (None, None) => super::schedule::plane_around(
            methods
                .iter()
                .flat_map(|m| m.samples.q.iter())
                .map(|q| setup.robot.forward(q).translation.vector),
            process,
            setup.path.as_ref(),
        )?,
    };
    methods
        .iter()
        .map(|m| {
            let mut r = evaluate(&setup.robot, &m.samples, &surface, tool, &options)
                .map_err(|e| e.within(m.kind().name()))?;
            if let Some(s) = &setup.schedule {
                r.summary.residual = Some(s.residual_of(r.depth.values()));
            }
            Ok(r)
        })
        .collect()
}

/// A resolution error of the removal under the experiment file's key, saying where the value comes
/// from when it is the tool's default (the user may only have given `radius_mm` or `sigma_mm`).
fn resolution_error(e: Error, process: &crate::experiment::config::ProcessSetup) -> Error {
    e.rekeyed(|key, reason| {
        if !key.ends_with("resolution_mm") {
            return (key, reason);
        }
        let reason = if process.resolution_is_default {
            format!(
                "{reason}; it is the tool radius / 20, the default, so give a coarser \
                 resolution_mm or a larger tool"
            )
        } else {
            reason
        };
        ("process.resolution_mm".into(), reason)
    })
}
