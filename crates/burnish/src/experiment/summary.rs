//! `summary.json`: the typed summary of a [`Plan`], serialised as is. Units are in the key names.
//!
//! Top-level keys: `burnish_version`, `robot`, `path` (`description`, `length_m`), `duration_s`,
//! `config` (the effective configuration, every default filled in), `nodes` (count, interval,
//! condition, manipulability, joint ranges and rates at the nodes), `methods.<name>` (one per method:
//! rate maxima, squared jerk, sawtooth, continuity, TCP deviation, limit violations and, where energy
//! was computed, energy, peak power, torques and currents), `energy` (whether the energy model ran,
//! and why not), `energy_comparison` and `energy_sensitivity` (when energy ran),
//! `workspace` (when sampled), `timing` (limit-aware laws), `toolpath` (mesh paths), `schedule`
//! (feed scheduling), `compute_time_s`, `departures_from_paper`.

use serde::Serialize;
use serde::ser::{SerializeMap, Serializer};

use super::config::{Config, EnergyPlan};
use super::findings::{drive_assumptions, energy_ratio, energy_statement};
use super::methods::{MethodKind, MethodResult};
use super::run::{Plan, StageTimes};
use crate::math::{DOF, Joints, Real};
use crate::nodes::NodeState;
use crate::paper;

/// Six values, one per joint.
pub type PerJoint = [Real; DOF];

fn per_joint(v: &Joints) -> PerJoint {
    std::array::from_fn(|j| v[j])
}

/// The summary of a run (`summary.json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// The version of Burnish that made it.
    pub burnish_version: String,
    /// The robot's name.
    pub robot: String,
    /// The path.
    pub path: PathSummary,
    /// Duration of the motion [s].
    pub duration_s: Real,
    /// The effective configuration.
    pub config: Config,
    /// Statistics of the nodes.
    pub nodes: NodesSummary,
    /// Per method, in the configuration's order.
    pub methods: Methods,
    /// Whether the energy model ran.
    pub energy: EnergyStatus,
    /// Burnish's energies next to the paper's (when energy ran).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub energy_comparison: Option<EnergyComparison>,
    /// The ranking's robustness under changed assumptions (when computed).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub energy_sensitivity: Option<SensitivitySummary>,
    /// The workspace cloud and the path check (when sampled).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub workspace: Option<WorkspaceSummary>,
    /// The limit-aware timing's report: slowdowns, certificate, where the limits came from (laws
    /// "time-optimal" and "feed").
    #[serde(skip_serializing_if = "Option::is_none")]
    pub timing: Option<super::config::LimitTiming>,
    /// The tool path on the part (mesh paths): planner, tool, mesh statistics and defects, passes,
    /// travel, and the smooth passes' fidelity to the mesh.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub toolpath: Option<crate::toolpath::ToolpathSummary>,
    /// The feed schedule the timing follows (`[process] target` or `target_file`): the target, the
    /// scheduler's residual before (best constant feed) and after, and the durations without and with
    /// it. Each method's executed residual is `methods.<name>.removal.residual`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub schedule: Option<super::schedule::ScheduleSummary>,
    /// Compute time of each stage [s].
    pub compute_time_s: StageTimes,
    /// Where Burnish departs from the paper (paper-notes.md).
    pub departures_from_paper: Vec<DepartureSummary>,
}

/// `path`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PathSummary {
    /// One line with units.
    pub description: String,
    /// Length of the path parameter (arc length of the TCP) [m].
    pub length_m: Real,
}

/// `nodes`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NodesSummary {
    /// Number of nodes.
    pub count: usize,
    /// Time between the first two nodes [s].
    pub interval_s: Option<Real>,
    /// Largest Jacobian condition number (2-norm, SI units) at a node.
    pub max_condition_number: Real,
    /// The node (0-based) where it occurs.
    pub max_condition_node: usize,
    /// Smallest manipulability `sqrt(det(J J^T))` at a node [m³].
    pub min_manipulability_m3: Real,
    /// Smallest joint value at a node [rad].
    pub q_min_rad: PerJoint,
    /// Largest joint value at a node [rad].
    pub q_max_rad: PerJoint,
    /// Largest |qd| at a node [rad/s].
    pub max_abs_qd_rad_s: PerJoint,
    /// Largest |qdd| at a node [rad/s²].
    pub max_abs_qdd_rad_s2: PerJoint,
    /// Largest |qd| at a node over the joint's speed limit [-].
    pub speed_utilisation: PerJoint,
    /// Largest change of a joint between consecutive nodes [rad].
    pub max_joint_step_rad: PerJoint,
}

/// `methods`: a map from the method's name to its summary, in the configuration's order.
#[derive(Debug, Clone, PartialEq)]
pub struct Methods(pub Vec<(String, MethodSummary)>);

impl Methods {
    /// The summary of a method by name.
    pub fn get(&self, name: &str) -> Option<&MethodSummary> {
        self.0.iter().find(|(n, _)| n == name).map(|(_, m)| m)
    }
}

impl Serialize for Methods {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(self.0.len()))?;
        for (name, m) in &self.0 {
            map.serialize_entry(name, m)?;
        }
        map.end()
    }
}

/// `methods.<name>`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MethodSummary {
    /// Label for tables and plots.
    pub label: String,
    /// Number of samples at the sampling period.
    pub samples: usize,
    /// Duration [s].
    pub duration_s: Real,
    /// Largest |qd| per joint [rad/s].
    pub max_abs_qd_rad_s: PerJoint,
    /// Largest |qdd| per joint [rad/s²].
    pub max_abs_qdd_rad_s2: PerJoint,
    /// Largest |qddd| per joint [rad/s³].
    pub max_abs_qddd_rad_s3: PerJoint,
    /// Integral of qddd² per joint [rad²/s⁵].
    pub squared_jerk_rad2_s5: PerJoint,
    /// Its sum over the joints [rad²/s⁵].
    pub squared_jerk_total_rad2_s5: Real,
    /// Sign reversals of qdd per joint (the paper's "sawtooth").
    pub sawtooth_reversals: [usize; DOF],
    /// Their sum.
    pub sawtooth_total: usize,
    /// TCP deviation from the ideal path.
    pub tcp_deviation: DeviationSummary,
    /// Limit violations on the continuous trajectory.
    pub limit_violations: Vec<ViolationSummary>,
    /// Continuity at the interior breakpoints (interpolants only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub continuity: Option<ContinuitySummary>,
    /// Energy, power, torques and currents (when energy ran).
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub energy: Option<MethodEnergy>,
    /// The removal of the method's motion on the part (`[process]` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub removal: Option<crate::process::RemovalSummary>,
}

/// `methods.<name>.tcp_deviation`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DeviationSummary {
    /// Largest distance from the ideal point of the same time [mm].
    pub sync_max_mm: Real,
    /// Its RMS [mm].
    pub sync_rms_mm: Real,
    /// Largest distance from the ideal path (nearest point) [mm].
    pub geometric_max_mm: Real,
    /// Its RMS [mm].
    pub geometric_rms_mm: Real,
    /// Largest orientation error [deg].
    pub orientation_max_deg: Real,
    /// Its RMS [deg].
    pub orientation_rms_deg: Real,
}

/// One of `methods.<name>.limit_violations`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ViolationSummary {
    /// Joint (1-based).
    pub joint: usize,
    /// `range`, `speed`, `acceleration` or `jerk`.
    pub kind: String,
    /// Time of the worst value [s].
    pub t_s: Real,
    /// The worst value (rad, rad/s, rad/s², rad/s³ by kind).
    pub value: Real,
    /// The limit it breaks (same unit).
    pub limit: Real,
    /// First and last sample time of the violation [s].
    pub interval_s: [Real; 2],
}

/// `methods.<name>.continuity`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContinuitySummary {
    /// Largest jump of derivative orders 0..4 at a breakpoint.
    pub jump_by_order: [Real; 5],
    /// The same relative to each derivative's largest magnitude.
    pub relative_jump_by_order: [Real; 5],
    /// `C<k>`.
    pub class: String,
    /// k: derivatives 0..k are continuous.
    pub continuous_orders: i32,
}

/// The energy keys of `methods.<name>`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MethodEnergy {
    /// Electrical energy of all motors [J].
    pub energy_j: Real,
    /// Largest total electrical power [W].
    pub peak_power_w: Real,
    /// Electrical energy per motor [J].
    pub energy_per_joint_j: PerJoint,
    /// RMS link-side torque [N m].
    pub rms_torque_nm: PerJoint,
    /// Largest |link-side torque| [N m].
    pub max_torque_nm: PerJoint,
    /// RMS motor current [A].
    pub rms_current_a: PerJoint,
    /// Energy over the LSPB baseline's (when both ran).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub energy_ratio_to_lspb: Option<Real>,
}

/// `energy`: whether the energy model ran.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnergyStatus {
    /// True when torques, power and energy were computed.
    pub computed: bool,
    /// Why not, naming what to add to the robot file (or that the configuration switched it off).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
}

/// `energy_comparison`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnergyComparison {
    /// The paper's figures as printed.
    pub paper: Vec<PaperEnergy>,
    /// Burnish's, for the same three methods.
    pub burnish: Vec<BurnishEnergy>,
    /// The finding in words, from the numbers.
    pub statement: Option<String>,
    /// The drive-train and inertia assumptions behind the numbers.
    pub assumptions: Vec<String>,
}

/// One of `energy_comparison.paper`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PaperEnergy {
    /// The paper's method.
    pub method: String,
    /// Its energy as printed.
    pub energy_as_printed: Real,
    /// The unit as printed.
    pub unit_as_printed: String,
    /// Its ratio to "no interpolation".
    pub ratio_to_no_interpolation: Real,
}

/// One of `energy_comparison.burnish`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BurnishEnergy {
    /// Method name.
    pub method: String,
    /// Energy [J].
    pub energy_j: Real,
    /// Peak power [W].
    pub peak_power_w: Real,
    /// Energy over the LSPB baseline's.
    pub ratio_to_lspb: Option<Real>,
}

/// `energy_sensitivity`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SensitivitySummary {
    /// The methods ranked.
    pub methods: Vec<String>,
    /// Their energies under the nominal assumptions [J].
    pub nominal_energy_j: Vec<Real>,
    /// Lowest to highest.
    pub nominal_order: Vec<String>,
    /// Each changed assumption.
    pub cases: Vec<SensitivityCaseSummary>,
    /// Cases keeping the lowest-energy method.
    pub best_method_kept: usize,
    /// Cases keeping the full order.
    pub order_kept: usize,
    /// True when every case keeps the full order.
    pub robust: bool,
}

/// One of `energy_sensitivity.cases`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SensitivityCaseSummary {
    /// What was changed.
    pub label: String,
    /// Energies [J].
    pub energy_j: Vec<Real>,
    /// Lowest to highest.
    pub order: Vec<String>,
    /// Same order as nominal.
    pub same_as_nominal: bool,
}

/// `workspace`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WorkspaceSummary {
    /// Monte Carlo samples.
    pub samples: usize,
    /// Path points checked.
    pub path_points_checked: usize,
    /// Points inside the sampled cloud (voxel test, informative).
    pub path_points_inside_cloud: usize,
    /// Points whose pose has an in-range IK solution (the exact test).
    pub path_poses_reachable: usize,
    /// Voxel edge of the cloud test [m].
    pub voxel_m: Real,
    /// True when every pose is reachable.
    pub path_inside: bool,
}

/// One of `departures_from_paper`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DepartureSummary {
    /// The paper's item.
    pub paper: String,
    /// What the paper says.
    pub paper_says: String,
    /// What Burnish does.
    pub burnish: String,
}

fn fold_nodes(
    nodes: &[NodeState],
    f: impl Fn(&NodeState) -> Joints,
    init: Real,
    op: fn(Real, Real) -> Real,
) -> PerJoint {
    std::array::from_fn(|j| nodes.iter().map(|n| f(n)[j]).fold(init, op))
}

impl Summary {
    /// The summary of `plan`.
    pub fn of(plan: &Plan) -> Summary {
        let robot = &plan.setup.robot;
        let nodes = &plan.nodes;
        let (worst_node, worst_condition) =
            plan.node_conditions
                .iter()
                .enumerate()
                .fold(
                    (0, 0.0),
                    |(bi, bc), (i, &c)| if c > bc { (i, c) } else { (bi, bc) },
                );
        let max_abs_qd = fold_nodes(nodes, |n| n.joints.qd.abs(), 0.0, Real::max);
        let limits = robot.limits();
        let node_summary = NodesSummary {
            count: nodes.len(),
            interval_s: nodes.get(1).map(|n| n.t - nodes[0].t),
            max_condition_number: worst_condition,
            max_condition_node: worst_node,
            min_manipulability_m3: nodes
                .iter()
                .map(|n| robot.manipulability(&n.joints.q))
                .fold(Real::INFINITY, Real::min),
            q_min_rad: fold_nodes(nodes, |n| n.joints.q, Real::INFINITY, Real::min),
            q_max_rad: fold_nodes(nodes, |n| n.joints.q, Real::NEG_INFINITY, Real::max),
            max_abs_qd_rad_s: max_abs_qd,
            max_abs_qdd_rad_s2: fold_nodes(nodes, |n| n.joints.qdd.abs(), 0.0, Real::max),
            speed_utilisation: std::array::from_fn(|j| max_abs_qd[j] / limits[j].max_speed),
            max_joint_step_rad: std::array::from_fn(|j| {
                nodes
                    .windows(2)
                    .map(|w| (w[1].joints.q[j] - w[0].joints.q[j]).abs())
                    .fold(0.0, Real::max)
            }),
        };
        let methods = Methods(
            plan.methods
                .iter()
                .map(|m| (m.kind().name().to_string(), method_summary(plan, m)))
                .collect(),
        );
        let energy = match &plan.setup.energy {
            EnergyPlan::On => EnergyStatus {
                computed: true,
                reason: None,
            },
            EnergyPlan::Off => EnergyStatus {
                computed: false,
                reason: Some("switched off (energy.enabled = false)".into()),
            },
            EnergyPlan::Skipped(why) => EnergyStatus {
                computed: false,
                reason: Some(why.clone()),
            },
        };
        let energy_comparison =
            plan.methods
                .iter()
                .any(|m| m.energy.is_some())
                .then(|| EnergyComparison {
                    paper: paper::PAPER_ENERGY
                        .iter()
                        .map(|(m, e, ratio)| PaperEnergy {
                            method: m.to_string(),
                            energy_as_printed: *e,
                            unit_as_printed: "watt-hours (most likely joules)".into(),
                            ratio_to_no_interpolation: *ratio,
                        })
                        .collect(),
                    burnish: [MethodKind::Lspb, MethodKind::Quintic, MethodKind::BSpline]
                        .iter()
                        .filter_map(|&k| {
                            let e = plan.method(k)?.energy?;
                            Some(BurnishEnergy {
                                method: k.name().into(),
                                energy_j: e.energy_j,
                                peak_power_w: e.peak_power_w,
                                ratio_to_lspb: energy_ratio(plan, k),
                            })
                        })
                        .collect(),
                    statement: energy_statement(plan),
                    assumptions: drive_assumptions(plan),
                });
        let energy_sensitivity = plan.sensitivity.as_ref().map(|s| {
            let names = |order: &[usize]| order.iter().map(|&i| s.methods[i].clone()).collect();
            SensitivitySummary {
                methods: s.methods.clone(),
                nominal_energy_j: s.nominal.energy_j.clone(),
                nominal_order: names(&s.nominal.order),
                cases: s
                    .cases
                    .iter()
                    .map(|c| SensitivityCaseSummary {
                        label: c.label.clone(),
                        energy_j: c.ranking.energy_j.clone(),
                        order: names(&c.ranking.order),
                        same_as_nominal: c.same_as_nominal,
                    })
                    .collect(),
                best_method_kept: s.best_kept(),
                order_kept: s.order_kept(),
                robust: s.robust(),
            }
        });
        let workspace = plan.workspace.as_ref().map(|w| WorkspaceSummary {
            samples: w.cloud.len(),
            path_points_checked: w.check.points,
            path_points_inside_cloud: w.check.inside_cloud,
            path_poses_reachable: w.check.reachable_pose,
            voxel_m: w.check.voxel_m,
            path_inside: w.check.inside(),
        });
        Summary {
            burnish_version: env!("CARGO_PKG_VERSION").to_string(),
            robot: robot.name().to_string(),
            path: PathSummary {
                description: plan.setup.path.describe(),
                length_m: plan.setup.path.length(),
            },
            duration_s: plan.setup.timing.duration(),
            timing: plan.setup.limit_timing.clone(),
            toolpath: plan.setup.mesh.as_ref().map(|m| m.job.summary(&m.mesh)),
            schedule: plan.setup.schedule.as_ref().map(|s| s.summary.clone()),
            config: plan.config.clone(),
            nodes: node_summary,
            methods,
            energy,
            energy_comparison,
            energy_sensitivity,
            workspace,
            compute_time_s: plan.times,
            departures_from_paper: paper::DEPARTURES
                .iter()
                .map(|d| DepartureSummary {
                    paper: d.paper.into(),
                    paper_says: d.paper_says.into(),
                    burnish: d.burnish.into(),
                })
                .collect(),
        }
    }
}

fn method_summary(plan: &Plan, m: &MethodResult) -> MethodSummary {
    let r = &m.rates;
    let d = &m.deviation;
    MethodSummary {
        label: m.kind().label().into(),
        samples: m.samples.len(),
        duration_s: r.duration_s,
        max_abs_qd_rad_s: per_joint(&r.max_abs_qd),
        max_abs_qdd_rad_s2: per_joint(&r.max_abs_qdd),
        max_abs_qddd_rad_s3: per_joint(&r.max_abs_qddd),
        squared_jerk_rad2_s5: per_joint(&r.squared_jerk),
        squared_jerk_total_rad2_s5: r.squared_jerk_total(),
        sawtooth_reversals: r.sawtooth,
        sawtooth_total: r.sawtooth_total(),
        tcp_deviation: DeviationSummary {
            sync_max_mm: d.sync_max_m * 1e3,
            sync_rms_mm: d.sync_rms_m * 1e3,
            geometric_max_mm: d.geometric_max_m * 1e3,
            geometric_rms_mm: d.geometric_rms_m * 1e3,
            orientation_max_deg: d.orientation_max_rad.to_degrees(),
            orientation_rms_deg: d.orientation_rms_rad.to_degrees(),
        },
        limit_violations: m
            .violations
            .iter()
            .map(|x| ViolationSummary {
                joint: x.joint,
                kind: x.kind.name().into(),
                t_s: x.t,
                value: x.value,
                limit: x.limit,
                interval_s: [x.interval.0, x.interval.1],
            })
            .collect(),
        continuity: m.continuity.as_ref().map(|c| ContinuitySummary {
            jump_by_order: c.jump,
            relative_jump_by_order: c.relative_jump,
            class: format!("C{}", c.class.max(0)),
            continuous_orders: c.class,
        }),
        energy: m.energy.as_ref().map(|e| MethodEnergy {
            energy_j: e.energy_j,
            peak_power_w: e.peak_power_w,
            energy_per_joint_j: per_joint(&e.energy_per_joint_j),
            rms_torque_nm: per_joint(&e.rms_torque_nm),
            max_torque_nm: per_joint(&e.max_torque_nm),
            rms_current_a: per_joint(&e.rms_current_a),
            energy_ratio_to_lspb: energy_ratio(plan, m.kind()),
        }),
        removal: plan.removal.as_ref().and_then(|r| {
            plan.methods
                .iter()
                .position(|x| x.kind() == m.kind())
                .map(|i| r[i].summary.clone())
        }),
    }
}
