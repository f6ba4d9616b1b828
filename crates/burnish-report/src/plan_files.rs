//! The files of an experiment ([`burnish::experiment::Plan`]): the node table, `summary.json`,
//! per-method samples, exports for controllers, plots and the HTML report, written all at once into
//! an output folder ([`crate::output::OutputDir`]). The CLI's `plan` and the Python package's
//! `Plan.write` both call [`write_plan`].

use std::path::Path;

use burnish::analysis::deviation::deviation_at;
use burnish::experiment::findings::{
    compares_with_paper, drive_assumptions, energy_ratio, energy_statement, paper_energy,
    zoom_finding,
};
use burnish::experiment::summary::Summary;
use burnish::experiment::{MethodKind, MethodResult, Plan};
use burnish::nodes::NodeState;
use burnish::trajectory::State;
use burnish::{Error, Real, Result, paper};

use crate::export::{
    ExtraColumns, RapidOptions, UrScriptOptions, rapid_module, ros_joint_trajectory, samples_csv,
    urscript_program,
};
use crate::html::{Figure, ReportData, Scene, SceneMethod, Section, Table, render};
use crate::output::OutputDir;
use crate::plots::{PALETTE, Panel, RGBColor, Series, panels_svg, path3d_svg, workspace_svg};

/// How [`write_plan`] writes.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct WriteOptions {
    /// Replace a non-empty folder that is not a Burnish output (`--force`).
    pub force: bool,
    /// Write controller exports (RAPID, ROS JSON, CSV) also for methods that break a joint limit
    /// (`--allow-violations`); without it they are left out, and the analysis says why.
    pub allow_violations: bool,
}

/// What [`write_plan`] wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Written {
    /// The folder (absolute).
    pub dir: std::path::PathBuf,
    /// The files, relative to it.
    pub files: Vec<std::path::PathBuf>,
    /// Methods whose controller exports were left out because they break a joint limit.
    pub exports_withheld: Vec<MethodKind>,
}

/// Writes every file of `plan` into `dir`, all or nothing (see [`crate::output`]).
///
/// # Errors
/// The output folder's errors ([`OutputDir::begin`]: a foreign non-empty folder without `force`),
/// write errors naming the file, and the exports' errors (a RAPID target outside a joint range).
pub fn write_plan(plan: &Plan, dir: &Path, options: &WriteOptions) -> Result<Written> {
    let mut out = OutputDir::begin(dir, options.force)?;
    let summary = plan.summary();
    out.write("nodes.csv", nodes_csv(&plan.nodes))?;
    let json = serde_json::to_string_pretty(&summary)
        .map_err(|e| Error::invalid("summary.json", e.to_string()))?;
    out.write("summary.json", json + "\n")?;
    add_method_files(&mut out, plan)?;
    let withheld = add_exports(&mut out, plan, options.allow_violations)?;
    let report = &plan.config.report;
    if report.plots || report.html {
        let figures = plots(plan);
        if report.plots {
            for f in &figures {
                out.write(format!("plots/{}.svg", f.file), &f.svg)?;
            }
        }
        if report.html {
            out.write(
                "report.html",
                report_html(plan, &summary, &figures, &withheld)?,
            )?;
        }
    }
    let dir = out.dest().to_path_buf();
    let files = out.files().to_vec();
    out.commit()?;
    Ok(Written {
        dir,
        files,
        exports_withheld: withheld,
    })
}

/// `nodes.csv`: one row per node, `t_s, x_m, y_m, z_m, qw, qx, qy, qz, q1_rad.., qd1_rad_s..,
/// qdd1_rad_s2..`.
pub fn nodes_csv(nodes: &[NodeState]) -> String {
    use std::fmt::Write as _;
    let mut s = String::with_capacity(64 + nodes.len() * 600);
    s.push_str("t_s,x_m,y_m,z_m,qw,qx,qy,qz");
    for (prefix, unit) in [("q", "rad"), ("qd", "rad_s"), ("qdd", "rad_s2")] {
        for j in 1..=6 {
            let _ = write!(s, ",{prefix}{j}_{unit}");
        }
    }
    s.push('\n');
    for n in nodes {
        let p = n.cartesian.pose.translation.vector;
        let q = n.cartesian.pose.rotation.quaternion();
        // Negative zeros as `0` (`x + 0.0`), as in the trajectory CSVs.
        let _ = write!(s, "{}", n.t + 0.0);
        for x in [p.x, p.y, p.z, q.w, q.i, q.j, q.k] {
            let _ = write!(s, ",{}", x + 0.0);
        }
        for v in [&n.joints.q, &n.joints.qd, &n.joints.qdd] {
            for x in v.iter() {
                let _ = write!(s, ",{}", x + 0.0);
            }
        }
        s.push('\n');
    }
    s
}

/// The colour of a method in every plot and in the 3D view.
pub fn color(kind: MethodKind) -> RGBColor {
    match kind {
        MethodKind::Linear => PALETTE[4],
        MethodKind::Lspb => PALETTE[2],
        MethodKind::Quintic => PALETTE[1],
        MethodKind::BSpline => PALETTE[0],
        MethodKind::Cartesian => PALETTE[6],
    }
}

fn css(c: RGBColor) -> String {
    format!("#{:02x}{:02x}{:02x}", c.0, c.1, c.2)
}

/// `<method>.csv` for every method: t, q, qd, qdd, qddd per joint.
///
/// # Errors
/// Write errors.
pub fn add_method_files(out: &mut OutputDir, r: &Plan) -> Result<()> {
    for m in &r.methods {
        out.write(
            format!("{}.csv", m.kind().name()),
            samples_csv(&m.samples, &[]),
        )?;
    }
    Ok(())
}

/// `export/<method>.mod` (RAPID), `.script` (URScript), `.csv` (with torques and power) and `.json`
/// (ROS) per the `[export]` section,
/// for every method that keeps its joint limits (every method with `allow_violations`); returns the
/// methods left out.
///
/// # Errors
/// Write errors; the RAPID export's errors.
pub fn add_exports(
    out: &mut OutputDir,
    r: &Plan,
    allow_violations: bool,
) -> Result<Vec<MethodKind>> {
    let x = &r.config.export;
    let robot = &r.setup.robot;
    let names: [String; 6] = std::array::from_fn(|i| format!("joint_{}", i + 1));
    let rapid = x.writes_rapid(robot);
    let urscript = x.writes_urscript(robot);
    let mut withheld = Vec::new();
    for m in &r.methods {
        let name = m.kind().name();
        if !m.violations.is_empty() && !allow_violations {
            if rapid || urscript || x.csv || x.ros_json {
                withheld.push(m.kind());
            }
            continue;
        }
        if rapid {
            let options = RapidOptions {
                module: format!("{}_{}", x.rapid_module, name),
                procedure: x.rapid_procedure.clone(),
                period_s: x.rapid_period_ms * 1e-3,
                comment: format!(
                    "Method: {}; path: {}",
                    m.kind().label(),
                    r.setup.path.describe()
                ),
                ..RapidOptions::default()
            };
            let text = rapid_module(robot, m.built.trajectory.as_ref(), &options)
                .map_err(|e| e.within(format!("RAPID export of {name}")))?;
            out.write(format!("export/{name}.mod"), text)?;
        }
        if urscript {
            let options = UrScriptOptions::from_section(
                x,
                format!("{}_{}", x.urscript_program, name),
                format!(
                    "Method: {}; path: {}",
                    m.kind().label(),
                    r.setup.path.describe()
                ),
            );
            let text = urscript_program(robot, m.built.trajectory.as_ref(), &options)
                .map_err(|e| e.within(format!("URScript export of {name}")))?;
            out.write(format!("export/{name}.script"), text)?;
        }
        if x.csv {
            let (tau, power): (Vec<[Real; 6]>, Vec<[Real; 6]>) = match &m.energy_trace {
                Some(t) => (
                    t.link_torque.iter().map(|v| (*v).into()).collect(),
                    t.electrical_power.iter().map(|v| (*v).into()).collect(),
                ),
                None => (Vec::new(), Vec::new()),
            };
            let extra = if tau.is_empty() {
                vec![]
            } else {
                vec![
                    ExtraColumns {
                        prefix: "tau",
                        unit: "nm",
                        values: &tau,
                    },
                    ExtraColumns {
                        prefix: "power",
                        unit: "w",
                        values: &power,
                    },
                ]
            };
            out.write(
                format!("export/{name}.csv"),
                samples_csv(&m.samples, &extra),
            )?;
        }
        if x.ros_json {
            let v = ros_joint_trajectory(&m.samples, &names, "base_link");
            let text = serde_json::to_string(&v)
                .map_err(|e| Error::invalid(format!("ROS export of {name}"), e.to_string()))?;
            out.write(format!("export/{name}.json"), text + "\n")?;
        }
    }
    Ok(withheld)
}

/// A plot and where it goes.
pub struct NamedFigure {
    /// File stem under `plots/`.
    pub file: String,
    /// Caption for the report.
    pub caption: String,
    /// The SVG document.
    pub svg: String,
}

fn series(m: &MethodResult, joint: usize, f: &dyn Fn(&State) -> Real) -> Series {
    let pts = (0..m.samples.len())
        .map(|i| (m.samples.t[i], f(&m.samples.state(i))))
        .collect();
    let _ = joint;
    Series::new(m.kind().label(), color(m.kind()), pts)
}

/// Every plot of the experiment.
pub fn plots(r: &Plan) -> Vec<NamedFigure> {
    let mut figs = Vec::new();
    let deg = Real::to_degrees;
    // Figs. 5-8: per method, q, qd, qdd, qddd of the six joints.
    for m in &r.methods {
        let quantity = |label: &str, f: &dyn Fn(&State, usize) -> Real| Panel {
            y_label: label.to_string(),
            series: (0..6)
                .map(|j| {
                    let pts = (0..m.samples.len())
                        .map(|i| (m.samples.t[i], f(&m.samples.state(i), j)))
                        .collect();
                    Series::new(format!("joint {}", j + 1), PALETTE[j], pts)
                })
                .collect(),
        };
        let panels = [
            quantity("q [deg]", &|s, j| deg(s.q[j])),
            quantity("qd [deg/s]", &|s, j| deg(s.qd[j])),
            quantity("qdd [deg/s2]", &|s, j| deg(s.qdd[j])),
            quantity("qddd [deg/s3]", &|s, j| deg(s.qddd[j])),
        ];
        figs.push(NamedFigure {
            file: format!("{}_joints", m.kind().name()),
            caption: format!(
                "{}: joint displacement, velocity, acceleration and jerk (the paper's Figs. 5-8).",
                m.kind().label()
            ),
            svg: panels_svg(
                &format!("{}: joints 1-6", m.kind().label()),
                "t [s]",
                &panels,
                1100,
                260,
            ),
        });
    }
    // Figs. 6b-c, 7b-c: zoom on joints 4 and 6, around the middle of the motion, with the deviation
    // from the Cartesian reference where the sawtooth shows.
    let reference = r.method(MethodKind::Cartesian);
    let n = r.nodes.len();
    if n >= 4 {
        let mid = n / 2;
        let (t0, t1) = (r.nodes[mid - 1].t, r.nodes[(mid + 2).min(n - 1)].t);
        for joint in [3usize, 5] {
            let window = |m: &MethodResult, f: &dyn Fn(&State, Option<&State>) -> Real| {
                let mut pts = Vec::new();
                let mut rs = State::default();
                for i in 0..m.samples.len() {
                    let t = m.samples.t[i];
                    if t < t0 || t > t1 {
                        continue;
                    }
                    let s = m.samples.state(i);
                    let rref = reference.map(|c| {
                        c.built.trajectory.at_time(t, &mut rs);
                        &rs
                    });
                    pts.push((t, f(&s, rref)));
                }
                Series::new(m.kind().label(), color(m.kind()), pts)
            };
            let mut panels = vec![Panel {
                y_label: format!("q{} [deg]", joint + 1),
                series: r
                    .methods
                    .iter()
                    .map(|m| window(m, &|s, _| deg(s.q[joint])))
                    .collect(),
            }];
            if reference.is_some() {
                panels.push(Panel {
                    y_label: format!("q{} - reference [deg]", joint + 1),
                    series: r
                        .methods
                        .iter()
                        .map(|m| window(m, &|s, c| deg(s.q[joint] - c.map_or(0.0, |c| c.q[joint]))))
                        .collect(),
                });
            }
            panels.push(Panel {
                y_label: format!("qdd{} [deg/s2]", joint + 1),
                series: r
                    .methods
                    .iter()
                    .map(|m| window(m, &|s, _| deg(s.qdd[joint])))
                    .collect(),
            });
            figs.push(NamedFigure {
                file: format!("zoom_joint{}", joint + 1),
                caption: format!(
                    "Joint {} between nodes {} and {} (the paper's Figs. 6{} and 7{}): displacement, its deviation from the Cartesian reference, and acceleration. {}",
                    joint + 1,
                    mid - 1,
                    (mid + 2).min(n - 1),
                    if joint == 3 { "b" } else { "c" },
                    if joint == 3 { "b" } else { "c" },
                    zoom_finding(r, joint)
                ),
                svg: panels_svg(
                    &format!("Joint {} around the middle of the helix", joint + 1),
                    "t [s]",
                    &panels,
                    1100,
                    280,
                ),
            });
        }
    }
    // Fig. 8: joint 6, q, qd, qdd of every method.
    let j6 = |label: &str, f: &dyn Fn(&State) -> Real| Panel {
        y_label: label.to_string(),
        series: r.methods.iter().map(|m| series(m, 5, f)).collect(),
    };
    figs.push(NamedFigure {
        file: "joint6_comparison".into(),
        caption:
            "Joint 6 by every method: displacement, velocity and acceleration (the paper's Fig. 8)."
                .into(),
        svg: panels_svg(
            "Joint 6: every method",
            "t [s]",
            &[
                j6("q6 [deg]", &|s| deg(s.q[5])),
                j6("qd6 [deg/s]", &|s| deg(s.qd[5])),
                j6("qdd6 [deg/s2]", &|s| deg(s.qdd[5])),
            ],
            1100,
            260,
        ),
    });
    // Fig. 9: TCP path in 3D with the ideal helix.
    let robot = &r.setup.robot;
    let ideal: Vec<[Real; 3]> = (0..=720)
        .map(|i| {
            let s = r.setup.path.length() * i as Real / 720.0;
            (r.setup.path.sample(s).pose.translation.vector * 1e3).into()
        })
        .collect();
    let mut traces = vec![("ideal path".to_string(), PALETTE[7], ideal)];
    for m in &r.methods {
        let pts: Vec<[Real; 3]> = m
            .samples
            .q
            .iter()
            .step_by(4)
            .map(|q| (robot.forward(q).translation.vector * 1e3).into())
            .collect();
        traces.push((m.kind().label().to_string(), color(m.kind()), pts));
    }
    figs.push(NamedFigure {
        file: "tcp_path_3d".into(),
        caption: "The TCP path of every method and the ideal helix, in mm (the paper's Fig. 9). At this scale they coincide; the deviation plot shows the differences.".into(),
        svg: path3d_svg("TCP path [mm]", &traces),
    });
    // TCP deviation against time.
    let dev = Panel {
        y_label: "TCP deviation [mm]".into(),
        series: r
            .methods
            .iter()
            .map(|m| {
                let pts = (0..m.samples.len())
                    .step_by(2)
                    .map(|i| {
                        let (sync, _, _) = deviation_at(
                            robot,
                            r.setup.path.as_ref(),
                            &r.setup.timing,
                            m.samples.t[i],
                            &m.samples.q[i],
                        );
                        (m.samples.t[i], sync * 1e3)
                    })
                    .collect();
                Series::new(m.kind().label(), color(m.kind()), pts)
            })
            .collect(),
    };
    figs.push(NamedFigure {
        file: "tcp_deviation".into(),
        caption: "Distance of the TCP from the ideal path point of the same time, every method."
            .into(),
        svg: panels_svg(
            "TCP deviation from the ideal path",
            "t [s]",
            &[dev],
            1100,
            340,
        ),
    });
    // Figs. 10-11: total motor power and cumulative energy.
    let with_energy: Vec<&MethodResult> = r
        .methods
        .iter()
        .filter(|m| m.energy_trace.is_some())
        .collect();
    if !with_energy.is_empty() {
        let trace_panel =
            |label: &str, f: &dyn Fn(&burnish::dynamics::EnergyTrace, usize) -> Real| Panel {
                y_label: label.to_string(),
                series: with_energy
                    .iter()
                    .map(|m| {
                        let t = m.energy_trace.as_ref().map_or(&[][..], |t| &t.t[..]);
                        let tr = m.energy_trace.as_ref();
                        let pts = (0..t.len())
                            .filter_map(|i| tr.map(|tr| (t[i], f(tr, i))))
                            .collect();
                        Series::new(m.kind().label(), color(m.kind()), pts)
                    })
                    .collect(),
            };
        figs.push(NamedFigure {
            file: "power".into(),
            caption: "Total electrical power of the six motors (the paper's Fig. 10). Drive-train parameters are assumptions.".into(),
            svg: panels_svg("Total motor power", "t [s]", &[trace_panel("power [W]", &|t, i| t.total_power[i])], 1100, 340),
        });
        figs.push(NamedFigure {
            file: "energy".into(),
            caption: "Cumulative electrical energy of the six motors (the paper's Fig. 11). Drive-train parameters are assumptions.".into(),
            svg: panels_svg("Cumulative motor energy", "t [s]", &[trace_panel("energy [J]", &|t, i| t.energy[i])], 1100, 340),
        });
    }
    if let Some(burnish::experiment::WorkspaceCheck { cloud, .. }) = &r.workspace {
        let path: Vec<[Real; 3]> = (0..=360)
            .map(|i| {
                let s = r.setup.path.length() * i as Real / 360.0;
                r.setup.path.sample(s).pose.translation.vector.into()
            })
            .collect();
        figs.push(NamedFigure {
            file: "workspace".into(),
            caption: format!(
                "Reachable TCP positions ({} Monte Carlo samples of the joint space) with the path (the paper's Fig. 4).",
                cloud.len()
            ),
            svg: workspace_svg(&format!("{}: workspace and path", robot.name()), cloud, &path),
        });
    }
    if let Some(f) = feed_figure(r) {
        figs.push(f);
    }
    figs.extend(removal_figures(r));
    figs
}

/// Every method's removal depth as a heat map: on the plane grid of a helix, line or arc job, or a
/// top view of a mesh job's per-vertex depth binned in the workpiece x-y plane
/// (`plots/removal_<method>.svg`); with a feed schedule also the residual `target + offset - depth`
/// over the schedule's region (`plots/residual_<method>.svg`).
fn removal_figures(r: &Plan) -> Vec<NamedFigure> {
    use crate::removal::{BinnedField, GridField, heatmap_svg};
    use burnish::process::DepthField;
    let Some(removal) = &r.removal else {
        return Vec::new();
    };
    // A field per surface point as a heat map: the grid itself, or the mesh's vertices binned.
    let heat = |title: &str, label: &str, values: &[f64], depth: &DepthField| -> Option<String> {
        match depth {
            DepthField::Grid(map) => {
                let g = &map.grid;
                let [x0, y0] = g.origin();
                Some(heatmap_svg(
                    title,
                    label,
                    &GridField {
                        x0_mm: x0 * 1e3,
                        y0_mm: y0 * 1e3,
                        spacing_mm: g.spacing() * 1e3,
                        nx: g.nx(),
                        ny: g.ny(),
                        values,
                    },
                ))
            }
            DepthField::Points(_) => {
                let mesh = r.setup.mesh.as_ref()?;
                let xy: Vec<[f64; 2]> = mesh
                    .mesh
                    .vertices()
                    .iter()
                    .map(|p| [p.x * 1e3, p.y * 1e3])
                    .collect();
                let binned = BinnedField::new(&xy, values)?;
                Some(heatmap_svg(title, label, &binned.grid()))
            }
        }
    };
    let mut figs = Vec::new();
    for (m, rm) in r.methods.iter().zip(removal) {
        let um: Vec<f64> = rm.depth.values().iter().map(|d| d * 1e6).collect();
        let u = &rm.summary.uniformity;
        let (place, view) = match rm.depth {
            DepthField::Grid(_) => ("on the workpiece x-y plane", ""),
            DepthField::Points(_) => (
                "on the part's vertices",
                ", seen from above (workpiece +z), binned in x-y",
            ),
        };
        if let Some(svg) = heat(
            &format!("{}: removal depth", m.kind().label()),
            "depth [um]",
            &um,
            &rm.depth,
        ) {
            figs.push(NamedFigure {
                file: format!("removal_{}", m.kind().name()),
                caption: format!(
                    "{}: removal depth {place}{view} (mean {:.4} um, PV/mean {:.1} %, coverage {:.1} %).",
                    m.kind().label(),
                    u.mean_um,
                    u.pv_over_mean_percent,
                    u.coverage * 100.0
                ),
                svg,
            });
        }
        let (Some(sched), Some(res)) = (&r.setup.schedule, &rm.summary.residual) else {
            continue;
        };
        let residual: Vec<f64> = burnish::process::ExecutedResidual::field(
            rm.depth.values(),
            &sched.target,
            &sched.region,
            sched.up_to_constant,
        )
        .into_iter()
        .map(|r| r * 1e6)
        .collect();
        if let Some(svg) = heat(
            &format!("{}: residual to the target", m.kind().label()),
            "target + offset - depth [um]",
            &residual,
            &rm.depth,
        ) {
            figs.push(NamedFigure {
                file: format!("residual_{}", m.kind().name()),
                caption: format!(
                    "{}: residual of the executed removal to the schedule's target ({}) {place}{view}, over the region (RMS about its mean {:.4} um{}).",
                    m.kind().label(),
                    sched.summary.target,
                    res.rms_about_mean_um,
                    if sched.up_to_constant {
                        format!(", {:.1} % of the target's", res.ratio_to_target * 100.0)
                    } else {
                        String::new()
                    }
                ),
                svg,
            });
        }
    }
    figs
}

/// The TCP feed of every method along the path with the limit-aware timing's slowdown zones (laws
/// "time-optimal" and "feed") and, on a mesh job, the commanded feed: `plots/feed.svg`. The feed
/// is `|v|` of `J(q) qd` at each sample of the method's own joint motion; its arc length is the
/// commanded path parameter at that time.
fn feed_figure(r: &Plan) -> Option<NamedFigure> {
    use crate::plots::{FeedAxis, FeedSeries, FeedZone, feed_svg};
    let lt = r.setup.limit_timing.as_ref();
    let commanded = match (lt, &r.config.tool) {
        (Some(t), _) => t.feed_mm_s.map(|f| f * 1e-3),
        (None, Some(tool)) if r.setup.mesh.is_some() => Some(tool.speed_mm_s * 1e-3),
        _ => return None,
    };
    let robot = &r.setup.robot;
    let series = r
        .methods
        .iter()
        .map(|m| {
            let n = m.samples.len();
            let (mut t_s, mut s_m, mut feed) = (
                Vec::with_capacity(n),
                Vec::with_capacity(n),
                Vec::with_capacity(n),
            );
            for i in 0..n {
                let st = m.samples.state(i);
                let v = robot.jacobian(&st.q) * st.qd;
                t_s.push(m.samples.t[i]);
                s_m.push(r.setup.timing.at(m.samples.t[i]).s);
                feed.push(v.fixed_rows::<3>(0).norm());
            }
            FeedSeries {
                name: m.kind().label().to_string(),
                color: color(m.kind()),
                t_s,
                s_m,
                feed_m_s: feed,
            }
        })
        .collect::<Vec<_>>();
    let mut series = series;
    if let Some(sched) = &r.setup.schedule {
        // The scheduled feed, the timing's upper bound: where a method runs below it, a joint
        // limit binds (a shaded zone).
        series.push(FeedSeries {
            name: "scheduled feed ([process] target)".into(),
            color: plotters::style::RGBColor(204, 121, 167),
            t_s: sched
                .nodes
                .iter()
                .map(|n| r.setup.timing.time_at(n[0]))
                .collect(),
            s_m: sched.nodes.iter().map(|n| n[0]).collect(),
            feed_m_s: sched.nodes.iter().map(|n| n[1]).collect(),
        });
    }
    let zones = lt
        .map(|t| {
            t.slowdowns
                .iter()
                .map(|z| FeedZone {
                    s_start_m: z.s_start,
                    s_end_m: z.s_end,
                    lowest_feed_m_s: z.lowest_speed,
                    joint: z.joint,
                    limit: serde_json::to_value(z.limit)
                        .ok()
                        .and_then(|v| v.as_str().map(str::to_string))
                        .unwrap_or_default(),
                })
                .collect::<Vec<_>>()
        })
        .unwrap_or_default();
    let law = lt.map_or("mesh passes".to_string(), |t| format!("law \"{}\"", t.law))
        + if r.setup.schedule.is_some() {
            ", following the scheduled feed"
        } else {
            ""
        };
    Some(NamedFigure {
        file: "feed".into(),
        caption: format!(
            "TCP feed along the path ({law}){}.",
            if zones.is_empty() {
                String::new()
            } else {
                format!(
                    "; {} slowdown zone(s) shaded, each labelled with its binding joint and limit",
                    zones.len()
                )
            }
        ),
        svg: feed_svg(
            "TCP feed along the path",
            FeedAxis::ArcLength,
            &series,
            commanded,
            &zones,
        ),
    })
}

/// The tool orientation as the settings table shows it: a mesh job's tool stands on the surface
/// normal ([tool] lead, tilt, spin), the analytic paths follow `[tool_orientation]`.
fn orientation_setting(r: &Plan) -> String {
    let c = &r.config;
    match (&r.setup.mesh, &c.tool) {
        (Some(_), tool) => {
            let t = tool.clone().unwrap_or_default();
            format!(
                "on the surface normal: lead {} deg, tilt {} deg, spin {}",
                t.lead_deg,
                t.tilt_deg,
                match t.spin {
                    burnish::toolpath::Spin::Free => "free",
                    burnish::toolpath::Spin::Fixed => "fixed",
                }
            )
        }
        (None, _) => c.tool_orientation.mode.clone(),
    }
}

/// The time law as the settings table shows it, with the limit-aware timing's duration and
/// slowdowns when one was used.
fn timing_setting(r: &Plan) -> String {
    let c = &r.config;
    if let Some(lt) = &r.setup.limit_timing {
        return format!(
            "{}{}, {} slowdown zone(s); limits: {}",
            lt.law,
            lt.feed_mm_s
                .map(|v| format!(" at {v} mm/s"))
                .unwrap_or_default(),
            lt.slowdowns.len(),
            lt.limits_source
        );
    }
    if r.setup.mesh.is_some() {
        let t = c.tool.clone().unwrap_or_default();
        return format!(
            "passes at {} mm/s, approach, departure and links at {} mm/s",
            t.speed_mm_s, t.link_speed_mm_s
        );
    }
    let amount = c
        .timing
        .speed_mm_s
        .map(|v| format!(" {v} mm/s"))
        .or(c.timing.duration_s.map(|v| format!(" {v} s")))
        .unwrap_or_default();
    format!("{}{amount}, profile {}", c.timing.law, c.timing.profile)
}

fn fmt(x: Real, digits: usize) -> String {
    format!("{x:.digits$}")
}

/// The HTML report.
///
/// `withheld` lists the methods whose controller exports were left out (they break a joint limit),
/// so that the report says so.
///
/// # Errors
/// The 3D view's errors (a trajectory that cannot be sampled).
pub fn report_html(
    r: &Plan,
    summary: &Summary,
    figures: &[NamedFigure],
    withheld: &[MethodKind],
) -> Result<String> {
    let robot = &r.setup.robot;
    let mut data = ReportData::new(format!(
        "Burnish report: {} on the {}",
        r.setup.path.describe(),
        robot.name()
    ));
    data.subtitle = format!(
        "{} nodes, {:.3} s; methods: {}",
        r.nodes.len(),
        r.setup.timing.duration(),
        r.methods
            .iter()
            .map(|m| m.kind().label())
            .collect::<Vec<_>>()
            .join(", ")
    );
    let c = &r.config;
    data.settings = vec![
        ("robot".into(), robot.name().to_string()),
        ("path".into(), r.setup.path.describe()),
        (
            "workpiece frame".into(),
            format!(
                "({}, {}, {}) mm, rpy ({}, {}, {}) deg",
                c.workpiece.xyz_mm[0],
                c.workpiece.xyz_mm[1],
                c.workpiece.xyz_mm[2],
                c.workpiece.rpy_deg[0],
                c.workpiece.rpy_deg[1],
                c.workpiece.rpy_deg[2]
            ),
        ),
        ("tool orientation".into(), orientation_setting(r)),
        ("time law".into(), timing_setting(r)),
        (
            "duration".into(),
            format!("{:.3} s", r.setup.timing.duration()),
        ),
        (
            "nodes".into(),
            format!(
                "{}, {:.4} s apart",
                r.nodes.len(),
                r.nodes.get(1).map_or(0.0, |x| x.t - r.nodes[0].t)
            ),
        ),
        (
            "sampling".into(),
            format!("{} ms", c.interpolation.sample_period_ms),
        ),
        (
            "B-spline degree".into(),
            c.interpolation.bspline_degree.to_string(),
        ),
        (
            "limit check".into(),
            format!("every {} ms", c.interpolation.limit_check_period_ms),
        ),
        (
            "worst Jacobian condition".into(),
            format!(
                "{:.1} at node {}",
                summary.nodes.max_condition_number, summary.nodes.max_condition_node
            ),
        ),
    ];
    // The comparison of the interpolation methods.
    let mut t = Table::new(
        "Interpolation methods compared",
        vec![
            "method",
            "max |qdd| [deg/s2]",
            "max |qddd| [deg/s3]",
            "squared jerk [rad2/s5]",
            "sawtooth (qdd reversals)",
            "continuity",
            "TCP deviation max / RMS [mm]",
            "geometric max [mm]",
            "limit violations",
        ],
    );
    for m in &r.methods {
        let rt = &m.rates;
        t = t.with_row(vec![
            m.kind().label().into(),
            fmt(rt.max_abs_qdd.max().to_degrees(), 4),
            fmt(rt.max_abs_qddd.max().to_degrees(), 3),
            format!("{:.3e}", rt.squared_jerk_total()),
            rt.sawtooth_total().to_string(),
            m.continuity
                .as_ref()
                .map_or("exact path".into(), |c| format!("C{}", c.class.max(0))),
            format!(
                "{:.4} / {:.4}",
                m.deviation.sync_max_m * 1e3,
                m.deviation.sync_rms_m * 1e3
            ),
            fmt(m.deviation.geometric_max_m * 1e3, 4),
            m.violations.len().to_string(),
        ]);
    }
    data.tables.push(t.with_note(
        "Maxima over the six joints; squared jerk is the integral of qddd squared summed over the joints; continuity is measured from one-sided derivatives at the interior nodes (the highest order k such that derivatives 0..k are continuous).",
    ));
    // Continuity in numbers.
    let mut ct = Table::new(
        "Jumps at the interior nodes, relative to each derivative's largest magnitude",
        vec!["method", "q", "qd", "qdd", "qddd", "q''''"],
    );
    for m in r.methods.iter().filter(|m| m.continuity.is_some()) {
        let c = m
            .continuity
            .as_ref()
            .map(|c| c.relative_jump)
            .unwrap_or_default();
        let mut row = vec![m.kind().label().to_string()];
        row.extend(c.iter().map(|x| format!("{x:.1e}")));
        ct = ct.with_row(row);
    }
    data.tables
        .push(ct.with_note("Below 1e-6 counts as continuous."));
    if r.methods.iter().any(|m| m.energy.is_some()) {
        // The paper's RobotStudio columns only where the run is the paper's setting.
        let with_paper = compares_with_paper(r);
        let mut columns = vec!["method", "energy [J]", "peak power [W]", "ratio to LSPB"];
        if with_paper {
            columns.extend(["paper (RobotStudio)", "paper ratio"]);
        }
        let mut et = Table::new(
            if with_paper {
                "Motor energy: Burnish and the paper"
            } else {
                "Motor energy"
            },
            columns,
        );
        for m in r.methods.iter().filter(|m| m.energy.is_some()) {
            let e = m.energy.as_ref().map_or(0.0, |e| e.energy_j);
            let p = m.energy.as_ref().map_or(0.0, |e| e.peak_power_w);
            let paper_row = paper_energy(r, m.kind());
            let mut row: Vec<String> = vec![
                m.kind().label().into(),
                fmt(e, 2),
                fmt(p, 2),
                energy_ratio(r, m.kind()).map_or("-".into(), |x| fmt(x, 3)),
            ];
            if with_paper {
                row.push(paper_row.map_or("-".into(), |p| format!("{:.2} \"Wh\"", p.1)));
                row.push(paper_row.map_or("-".into(), |p| fmt(p.2, 3)));
            }
            et = et.with_row(row);
        }
        data.tables
            .push(et.with_note(energy_statement(r).unwrap_or_default()));
    }
    if let Some(s) = &r.sensitivity {
        let mut st = Table::new("Energy ranking under changed assumptions", {
            let mut cols = vec!["case".to_string()];
            cols.extend(s.methods.iter().map(|m| format!("{m} [J]")));
            cols.push("order".into());
            cols.push("same as nominal".into());
            cols
        });
        let mut add = |label: &str, energies: &[Real], order: &[usize], same: bool| {
            let mut row = vec![label.to_string()];
            row.extend(energies.iter().map(|e| fmt(*e, 2)));
            row.push(
                order
                    .iter()
                    .map(|&i| s.methods[i].as_str())
                    .collect::<Vec<_>>()
                    .join(" < "),
            );
            row.push(if same { "yes".into() } else { "NO".into() });
            st = st.clone().with_row(row);
        };
        add("nominal", &s.nominal.energy_j, &s.nominal.order, true);
        for case in &s.cases {
            add(
                &case.label,
                &case.ranking.energy_j,
                &case.ranking.order,
                case.same_as_nominal,
            );
        }
        data.tables.push(st.with_note(format!(
            "The lowest-energy method is kept in {} of {} cases, the full order in {} of {}.",
            s.best_kept(),
            s.cases.len(),
            s.order_kept(),
            s.cases.len()
        )));
    }
    let violations: Vec<String> = r
        .methods
        .iter()
        .flat_map(|m| {
            m.violations.iter().map(move |v| {
                format!(
                    "{}: joint {} {} {:.4} at t = {:.3} s (limit {:.4})",
                    m.kind().label(),
                    v.joint,
                    v.kind.name(),
                    v.value,
                    v.t,
                    v.limit
                )
            })
        })
        .collect();
    for f in figures {
        data.plots.push(Figure::new(&f.caption, &f.svg));
    }
    let mut findings = Section::new("Findings");
    if let Some(s) = energy_statement(r) {
        findings = findings.with_paragraph(&s);
    }
    findings = findings.with_paragraph(format!(
        "Limit violations on the continuous trajectories (checked every {} ms): {}.",
        c.interpolation.limit_check_period_ms,
        if violations.is_empty() {
            "none".to_string()
        } else {
            violations.len().to_string()
        }
    ));
    for v in violations.iter().take(20) {
        findings = findings.with_item(v);
    }
    if !withheld.is_empty() {
        findings = findings.with_paragraph(format!(
            "No controller exports (RAPID, ROS, CSV) were written for {}: their trajectories break a joint limit. Fix the motion, or run with --allow-violations to write them anyway.",
            withheld
                .iter()
                .map(|k| k.label())
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    if let burnish::experiment::EnergyPlan::Skipped(why) = &r.setup.energy {
        findings = findings.with_paragraph(format!("Energy was not computed: {why}."));
    }
    data.sections.push(findings);
    let mut dep = Section::new("Where Burnish departs from the paper");
    for d in paper::DEPARTURES.iter() {
        dep = dep.with_item(format!(
            "{}: the paper: {}. Burnish: {}.",
            d.paper, d.paper_says, d.burnish
        ));
    }
    data.sections.push(dep);
    if r.methods.iter().any(|m| m.energy.is_some()) {
        let mut a = Section::new("Drive-train and inertia assumptions");
        for line in drive_assumptions(r) {
            a = a.with_item(&line);
        }
        data.sections.push(a);
    }
    // The 3D view.
    let mut scene = Scene {
        ideal_path: (0..=720)
            .map(|i| {
                let s = r.setup.path.length() * i as Real / 720.0;
                r.setup.path.sample(s).pose.translation.vector.into()
            })
            .collect(),
        workspace: r
            .workspace
            .as_ref()
            .map(|w| w.cloud.clone())
            .unwrap_or_default(),
        ..Scene::default()
    };
    if let Some(m) = &r.setup.mesh {
        // The part under the passes; decimated by the renderer when it is large.
        let mut part = crate::html::SceneMesh::from_mesh(&m.mesh, &m.base_from_workpiece);
        // With [process] on a mesh job the removal is per vertex of this mesh: each method's depth
        // colours the part when that method is selected (Plan::removal is in the order of methods).
        if let Some(removal) = &r.removal {
            for (k, (method, rem)) in r.methods.iter().zip(removal).enumerate() {
                if let burnish::process::simulate::DepthField::Points(depth) = &rem.depth {
                    part.fields.push(crate::html::SceneField::removal_depth(
                        method.kind().label(),
                        Some(k),
                        depth.clone(),
                    ));
                }
            }
        }
        scene.mesh = Some(part);
        scene
            .add_tool_path(&m.path, 1e-3)
            .map_err(|e| e.within("3D view of the tool path"))?;
    }
    let period = c.report.animation_period_ms * 1e-3;
    for m in &r.methods {
        let sm = SceneMethod::from_trajectory(
            robot,
            m.kind().label(),
            css(color(m.kind())),
            m.built.trajectory.as_ref(),
            period,
        )
        .map_err(|e| e.within(format!("3D view of {}", m.kind().name())))?;
        scene.methods.push(sm);
    }
    data.scene = scene;
    Ok(render(&data))
}
