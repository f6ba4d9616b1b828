//! `burnish`: plan, check, simulate and export joint trajectories for polishing and grinding robots.
//!
//! Run `burnish --help` for the commands. Exit statuses: 0 success, 1 error (one line on stderr),
//! 2 usage, 3 a result that breaks a joint limit (see [`io::Status`]).

// Units are written in brackets, `[m]`, `[s]` (STYLE.md); rustdoc would take the one-word ones for
// links to items that do not exist.
#![allow(rustdoc::broken_intra_doc_links)]

mod interp_cmd;
mod io;
mod jsonl;
mod plan;
mod removal_cmd;
mod table;
mod toolpath;
mod topp_cmd;
mod workspace;

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use burnish::experiment::Config;
use clap::{Parser, Subcommand};

use crate::io::{Status, emit};

#[derive(Parser)]
#[command(
    name = "burnish",
    version,
    about = "Plan, check, simulate and export joint trajectories for polishing and grinding robots",
    long_about = "Plan, check, simulate and export joint trajectories for polishing and grinding robots.\n\
                  `burnish plan` with no arguments runs the default experiment of the paper (ABB IRB120, \
                  helix r = 100 mm, p = 60 mm, 71 nodes, 2 mm/s along z) and writes its results to out/.\n\n\
                  Exit status: 0 success, 1 error, 2 usage error, 3 a result that breaks a joint limit \
                  (plan) or a path that leaves the workspace (workspace)."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run an experiment: nodes, joint states and results, written to an output folder.
    Plan {
        /// Experiment configuration (TOML); without it, the default experiment (examples/paper.toml).
        config: Option<PathBuf>,
        /// Output folder, replaced whole by the run (staged beside it, swapped in at the end).
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Replace the output folder even if it is not empty and was not written by Burnish.
        #[arg(long)]
        force: bool,
        /// Write controller exports (RAPID, URScript, ROS, CSV) also for methods that break a joint limit.
        #[arg(long)]
        allow_violations: bool,
        /// Print the effective configuration, every default included, and exit.
        #[arg(long)]
        print_config: bool,
        /// Print nothing on success.
        #[arg(long, short)]
        quiet: bool,
        /// Print the summary as JSON instead of the table (for scripts).
        #[arg(long)]
        json: bool,
    },
    /// Sample the reachable workspace (Monte Carlo) and check that the path lies inside it.
    Workspace {
        /// Experiment configuration (robot and path); without it, the default experiment.
        config: Option<PathBuf>,
        /// Number of joint-space samples, uniform within the ranges (1 to 10 000 000).
        #[arg(long, default_value_t = burnish::analysis::workspace::DEFAULT_SAMPLES)]
        samples: usize,
        /// Seed of the sampler (the same seed draws the same cloud).
        #[arg(long)]
        seed: Option<u64>,
        /// Output folder, replaced whole by the run.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Replace the output folder even if it is not empty and was not written by Burnish.
        #[arg(long)]
        force: bool,
        /// No progress bar, no text on success.
        #[arg(long, short)]
        quiet: bool,
        /// Print the summary as JSON (for scripts).
        #[arg(long)]
        json: bool,
        /// The robot, in place of the configuration's `[robot]`.
        #[command(flatten)]
        robot: RobotArgs,
    },
    /// Plan tool passes on a mesh (STL, PLY, OBJ): toolpath.csv, toolpath.json, toolpath.svg.
    Toolpath(Box<toolpath::ToolpathArgs>),
    /// Inspect a robot model.
    Robot {
        #[command(subcommand)]
        command: RobotCommand,
    },
    /// Forward kinematics: JSON lines `{"q":[6]}` on stdin -> `{"pose":[[4] x 4]}` (m, rad).
    Fk {
        #[command(flatten)]
        robot: RobotArgs,
    },
    /// Inverse kinematics: `{"pose":[[4] x 4], "seed":[6]?}` -> `{"solutions":[[6], ...]}` (all in range).
    Ik {
        #[command(flatten)]
        robot: RobotArgs,
    },
    /// Geometric Jacobian at the TCP in the base frame: `{"q":[6]}` -> `{"jacobian":[[6] x 6]}`.
    Jacobian {
        #[command(flatten)]
        robot: RobotArgs,
    },
    /// Interpolate: one JSON object on stdin (method, t, q, ..., eval, derivatives), one on stdout
    /// (`values` per derivative order; `knots` and `coefficients` for the B-spline). SI units.
    Interp,
    /// Material removal of a polishing tool along a TCP trajectory on a plane grid or point surface, or
    /// the feed along a raster that removes a target: one JSON object on stdin, one on stdout
    /// (`depth_um`, `metrics`; with `optimize`: `path`, `residual_um`). Units in the keys.
    Removal,
    /// Time-optimal timing of a joint path: one JSON object on stdin (s, q, bc_type, limits, ...), one
    /// on stdout (duration_s and the samples t, s, sd, q, qd, qdd, qddd; slowdowns). SI units.
    Topp,
    /// Rigid-body inverse dynamics with gravity (N m, no drive train):
    /// `{"q":[6],"qd":[6],"qdd":[6]}` -> `{"tau":[6]}`; `{"q":[6]}` -> `{"mass_matrix":[[6] x 6],"gravity":[6]}`.
    Dynamics {
        #[command(flatten)]
        robot: RobotArgs,
    },
}

#[derive(Subcommand)]
enum RobotCommand {
    /// Print the link table, ranges and speeds.
    Show {
        #[command(flatten)]
        robot: RobotArgs,
        /// `table` (default) or `toml` (a robot file you can edit).
        #[arg(long, default_value = "table")]
        format: String,
        /// Print the description as JSON: name, IK solver ("opw", "ur", "numeric") and why, OPW
        /// parameters (m, rad), joints and limits (SI), an IK round-trip check.
        #[arg(long)]
        json: bool,
    },
    /// List the built-in robots (names for --robot).
    List,
}

/// The robot of a command: a preset, a robot file or a URDF, and a URDF's chain.
#[derive(clap::Args)]
struct RobotArgs {
    /// NAME (see `burnish robot list`), FILE.toml or FILE.urdf; default: the irb120 preset.
    #[arg(long)]
    robot: Option<String>,
    /// URDF base link (default: the root link).
    #[arg(long)]
    base_link: Option<String>,
    /// URDF tip link (default: the single leaf six moving joints below the base).
    #[arg(long)]
    tip_link: Option<String>,
}

/// The configuration file, or the built-in default experiment.
fn load_config(path: &Option<PathBuf>) -> Result<Config> {
    Ok(match path {
        Some(path) => Config::read(path)?,
        None => Config::parse(
            burnish::experiment::config::PAPER_TOML,
            "examples/paper.toml (built in)",
        )?,
    })
}

/// `--robot` (with `--base-link`, `--tip-link`) in place of a configuration's `[robot]`: a preset
/// name, or a file relative to the working directory.
fn override_robot(cfg: &mut Config, args: &RobotArgs) -> Result<()> {
    let Some(spec) = &args.robot else {
        if args.base_link.is_some() || args.tip_link.is_some() {
            anyhow::bail!(
                "--base-link and --tip-link choose the chain of a URDF given with --robot"
            );
        }
        return Ok(());
    };
    // Loaded here too, so that a bad --robot is reported as the flag's, not as the configuration
    // file's (the built-in one when no file is given).
    robot_from(args)?;
    let lower = spec.to_ascii_lowercase();
    let file = lower.ends_with(".toml") || lower.ends_with(".urdf");
    cfg.robot = burnish::experiment::config::RobotSection {
        preset: if file { "irb120".into() } else { spec.clone() },
        file: if file {
            Some(std::env::current_dir()?.join(spec))
        } else {
            None
        },
        base_link: args.base_link.clone(),
        tip_link: args.tip_link.clone(),
    };
    Ok(())
}

fn robot_from(args: &RobotArgs) -> Result<burnish::Robot> {
    let (base, tip) = (args.base_link.as_deref(), args.tip_link.as_deref());
    match &args.robot {
        Some(p) if p.to_ascii_lowercase().ends_with(".toml") && base.is_none() && tip.is_none() => {
            Ok(burnish::experiment::config::load_robot_file(
                std::path::Path::new(p),
            )?)
        }
        Some(spec) => Ok(burnish::robot::load(spec, base, tip)?),
        None if base.is_some() || tip.is_some() => {
            anyhow::bail!(
                "--base-link and --tip-link choose the chain of a URDF given with --robot"
            )
        }
        None => Ok(burnish::Robot::irb120()),
    }
}

fn show_robot(robot: &burnish::Robot) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{} ({} table)",
        robot.name(),
        match robot.convention() {
            _ if robot.is_from_chain() => "a chain, shown as its canonical modified DH",
            burnish::Convention::ModifiedDh => "modified DH (Craig)",
            burnish::Convention::StandardDh => "standard DH",
        }
    );
    let d = robot.ik_detection();
    let _ = writeln!(
        s,
        "IK solver: {}{}",
        d.solver.name(),
        match (&d.not_opw, &d.not_ur) {
            (None, _) => String::new(),
            (Some(o), None) => format!(" (not OPW: {o})"),
            (Some(o), Some(u)) => format!(" (not OPW: {o}; not UR: {u})"),
        }
    );
    let _ = writeln!(
        s,
        "joint  alpha [deg]    a [mm]  theta offset [deg]    d [mm]      range [deg]      max speed [deg/s]"
    );
    for (i, (l, lim)) in robot.links().iter().zip(robot.limits()).enumerate() {
        let _ = writeln!(
            s,
            "  {}    {:>9.3}  {:>8.3}  {:>18.3}  {:>8.3}  {:>7.1} .. {:>7.1}  {:>10.1}",
            i + 1,
            l.alpha.to_degrees(),
            l.a * 1e3,
            l.theta_offset.to_degrees(),
            l.d * 1e3,
            lim.min.to_degrees(),
            lim.max.to_degrees(),
            lim.max_speed.to_degrees()
        );
    }
    let t = robot.flange_from_tool();
    let (r, p, y) = t.rotation.euler_angles();
    let _ = writeln!(
        s,
        "tool   xyz = ({:.3}, {:.3}, {:.3}) mm, rpy = ({:.3}, {:.3}, {:.3}) deg",
        t.translation.x * 1e3,
        t.translation.y * 1e3,
        t.translation.z * 1e3,
        r.to_degrees(),
        p.to_degrees(),
        y.to_degrees()
    );
    let home = robot.forward(&burnish::Joints::zeros());
    let _ = writeln!(
        s,
        "home   TCP at ({:.3}, {:.3}, {:.3}) mm",
        home.translation.x * 1e3,
        home.translation.y * 1e3,
        home.translation.z * 1e3
    );
    // The masses the dynamics will use, so that a folded-in flange or gripper can be seen.
    let d = robot.dynamics();
    let masses: Vec<String> = d
        .links
        .iter()
        .map(|b| b.map_or("-".to_string(), |b| format!("{:.3}", b.mass)))
        .collect();
    let _ = writeln!(
        s,
        "mass   links 1..6 = {} kg{}{}",
        masses.join(", "),
        d.payload
            .map_or(String::new(), |p| format!(", payload {:.3} kg", p.mass)),
        if robot.has_inertia() {
            ""
        } else {
            " (incomplete: no torques or energies)"
        }
    );
    s
}

/// A JSON-lines command over stdin/stdout; status 1 if any line failed.
fn json_lines(kind: jsonl::Kind, robot: &RobotArgs) -> Result<Status> {
    let robot = robot_from(robot)?;
    let failed = jsonl::run(
        kind,
        &robot,
        std::io::stdin().lock(),
        std::io::stdout().lock(),
    )?;
    Ok(if failed > 0 {
        Status::Error
    } else {
        Status::Success
    })
}

/// Largest `interp` or `topp` request [bytes].
const MAX_INTERP_BYTES: u64 = 1 << 30;

/// A one-object JSON tool (`interp`, `topp`): the request from stdin (bounded, UTF-8), the answer
/// or `{"error": ...}` on stdout, a closed stdout quiet.
fn one_json(answer: fn(&str) -> Result<serde_json::Value>) -> Result<Status> {
    use std::io::Read;
    let mut bytes = Vec::new();
    let read = std::io::stdin()
        .lock()
        .take(MAX_INTERP_BYTES + 1)
        .read_to_end(&mut bytes);
    let answer = match read {
        Err(e) => Err(anyhow::anyhow!("reading standard input: {e}")),
        Ok(_) if bytes.len() as u64 > MAX_INTERP_BYTES => Err(anyhow::anyhow!(
            "input: longer than {MAX_INTERP_BYTES} bytes"
        )),
        Ok(_) => match std::str::from_utf8(&bytes) {
            Err(e) => Err(anyhow::anyhow!(
                "input: not valid UTF-8 (invalid byte at offset {})",
                e.valid_up_to()
            )),
            Ok(text) => answer(text),
        },
    };
    match answer {
        Ok(v) => {
            emit(&format!("{v}\n"))?;
            Ok(Status::Success)
        }
        Err(e) => {
            let line = format!("{e:#}").replace('\n', " ");
            emit(&format!("{}\n", serde_json::json!({ "error": line })))?;
            Err(e)
        }
    }
}

fn run(cli: Cli) -> Result<Status> {
    match cli.command {
        Command::Plan {
            config,
            out,
            force,
            allow_violations,
            print_config,
            quiet,
            json,
        } => {
            let cfg = load_config(&config)?;
            if print_config {
                emit(&cfg.to_toml())?;
                return Ok(Status::Success);
            }
            use std::io::IsTerminal;
            let color = std::io::stdout().is_terminal() && std::env::var_os("NO_COLOR").is_none();
            let options = burnish_report::WriteOptions {
                force,
                allow_violations,
            };
            let done = plan::run(cfg, &out, &options, !quiet && !json)?;
            let summary = done.plan.summary();
            if json {
                emit(&(serde_json::to_string_pretty(&summary)? + "\n"))?;
            } else if !quiet {
                emit(&table::text_summary(&done.plan, &summary, color))?;
                emit(&format!(
                    "wrote {} files in {}\n",
                    done.written.files.len(),
                    out.display()
                ))?;
            }
            let violating = done.plan.violating_methods();
            if violating.is_empty() {
                return Ok(Status::Success);
            }
            let names: Vec<&str> = violating.iter().map(|k| k.name()).collect();
            io::error_line(&format!(
                "{} break joint limits; the analysis is in {}{}",
                names.join(", "),
                out.display(),
                if done.written.exports_withheld.is_empty() {
                    String::new()
                } else {
                    ", their controller exports were not written (--allow-violations writes them)"
                        .to_string()
                }
            ));
            Ok(Status::LimitBroken)
        }
        Command::Workspace {
            config,
            samples,
            seed,
            out,
            force,
            quiet,
            json,
            robot,
        } => {
            let mut cfg = load_config(&config)?;
            override_robot(&mut cfg, &robot)?;
            let (text, inside) = workspace::run(&cfg, samples, seed, &out, force, quiet, json)?;
            if !quiet || json {
                emit(&text)?;
            }
            if inside {
                Ok(Status::Success)
            } else {
                io::error_line(&format!(
                    "the path leaves the reachable workspace; see {}",
                    out.display()
                ));
                Ok(Status::LimitBroken)
            }
        }
        Command::Toolpath(args) => {
            let text = toolpath::run(&args)?;
            if !args.quiet || args.json {
                emit(&text)?;
            }
            Ok(Status::Success)
        }
        Command::Robot {
            command: RobotCommand::List,
        } => {
            let mut text = String::new();
            for name in burnish::robot::preset_names() {
                text.push_str(name);
                text.push('\n');
            }
            emit(&text)?;
            Ok(Status::Success)
        }
        Command::Robot {
            command:
                RobotCommand::Show {
                    robot,
                    format,
                    json,
                },
        } => {
            let robot = robot_from(&robot)?;
            if json {
                emit(&(serde_json::to_string_pretty(&robot.describe())? + "\n"))?;
                return Ok(Status::Success);
            }
            match format.as_str() {
                "table" => emit(&show_robot(&robot))?,
                "toml" => emit(&robot.to_toml_string())?,
                other => anyhow::bail!(
                    "--format: must be \"table\" or \"toml\", got {}",
                    burnish::error::quote(other)
                ),
            }
            Ok(Status::Success)
        }
        Command::Fk { robot } => json_lines(jsonl::Kind::Fk, &robot),
        Command::Ik { robot } => json_lines(jsonl::Kind::Ik, &robot),
        Command::Jacobian { robot } => json_lines(jsonl::Kind::Jacobian, &robot),
        Command::Dynamics { robot } => json_lines(jsonl::Kind::Dynamics, &robot),
        Command::Interp => one_json(interp_cmd::answer).context("interp"),
        Command::Removal => {
            removal_cmd::run(std::io::stdin().lock(), std::io::stdout().lock())
                .context("removal")?;
            Ok(Status::Success)
        }
        Command::Topp => one_json(topp_cmd::answer).context("topp"),
    }
}

/// On SIGINT, SIGTERM or SIGHUP: remove the staging folders of any output being written (waiting
/// for a swap in progress to finish, so an output folder is always the old one or the new one),
/// then exit with 128 + the signal number, as a shell reports a signal.
fn install_signal_handler() {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) else {
        return;
    };
    std::thread::spawn(move || {
        if let Some(signal) = signals.forever().next() {
            burnish_report::output::clean_up_after_signal();
            use std::io::{IsTerminal, Write};
            if std::io::stderr().is_terminal() {
                // A spinner may have hidden the cursor.
                let _ = write!(std::io::stderr(), "\x1b[?25h");
            }
            std::process::exit(128 + signal);
        }
    });
}

fn main() -> ExitCode {
    install_signal_handler();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // Help and version go to stdout with status 0; usage errors to stderr with status 2.
            let status = if e.use_stderr() {
                Status::Usage
            } else {
                Status::Success
            };
            let _ = e.print();
            return status.into();
        }
    };
    match run(cli) {
        Ok(status) => status.into(),
        Err(e) => {
            // One line: the context chain joined with ": ", control characters escaped.
            io::error_line(&format!("{e:#}"));
            Status::Error.into()
        }
    }
}
