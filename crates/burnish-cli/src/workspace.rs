//! `burnish workspace`: the reachable workspace by Monte Carlo sampling, and whether the configured
//! path lies inside it (the paper's Fig. 4).

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use anyhow::{Result, bail};
use burnish::analysis::workspace::{DEFAULT_SEED, path_in_workspace, sample_workspace};
use burnish_report::plots::workspace_svg;
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::{Value, json};

use crate::config::Config;
use crate::output::Output;

/// Voxel edge of the position test against the cloud at the default 200 000 samples [m]; fewer samples
/// fill space more thinly, so the edge grows with the cube root of the density.
pub const VOXEL_M: f64 = 0.02;

/// The voxel edge for `samples` samples [m].
pub fn voxel_for(samples: usize) -> f64 {
    let ratio = burnish::analysis::workspace::DEFAULT_SAMPLES as f64 / samples.max(1) as f64;
    VOXEL_M * ratio.cbrt().max(1.0)
}
/// Path points checked.
pub const PATH_POINTS: usize = 361;

/// The cloud and the path check, ready to write.
pub struct WorkspaceResult {
    /// TCP positions [m].
    pub cloud: Vec<[f64; 3]>,
    /// Path positions [m].
    pub path: Vec<[f64; 3]>,
    /// Summary document.
    pub summary: Value,
    /// Seconds spent sampling.
    pub seconds: f64,
}

/// Samples the workspace of the configured robot and checks the configured path.
pub fn compute(
    config: &Config,
    samples: usize,
    seed: u64,
    show_progress: bool,
) -> Result<WorkspaceResult> {
    if samples == 0 {
        bail!("--samples: must be at least 1");
    }
    let exp = config.build()?;
    let bar = if show_progress {
        let b = ProgressBar::new(samples as u64);
        b.set_style(
            ProgressStyle::with_template("sampling joint space {bar:40} {pos}/{len} ({eta})")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        b
    } else {
        ProgressBar::hidden()
    };
    let start = Instant::now();
    let cloud = sample_workspace(&exp.robot, samples, seed, |done| {
        bar.set_position(done as u64)
    });
    let seconds = start.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let check = path_in_workspace(
        &exp.robot,
        &cloud,
        exp.path.as_ref(),
        PATH_POINTS,
        voxel_for(samples),
    );
    let path: Vec<[f64; 3]> = (0..PATH_POINTS)
        .map(|i| {
            let s = exp.path.length() * i as f64 / (PATH_POINTS - 1) as f64;
            exp.path.sample(s).pose.translation.vector.into()
        })
        .collect();
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for p in &cloud {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let reach = cloud
        .iter()
        .map(|p| (p - nalgebra::Vector3::new(0.0, 0.0, 0.0)).norm())
        .fold(0.0, f64::max);
    let summary = json!({
        "robot": exp.robot.name(),
        "samples": samples,
        "seed": seed,
        "sampling_s": seconds,
        "bounding_box_min_m": lo,
        "bounding_box_max_m": hi,
        "max_distance_from_base_m": reach,
        "path": {
            "description": exp.path.describe(),
            "points_checked": check.points,
            "inside_cloud": check.inside_cloud,
            "voxel_m": check.voxel_m,
            "reachable_with_tool_orientation": check.reachable_pose,
            "first_unreachable_point": check.first_unreachable,
            "inside": check.inside(),
        },
    });
    Ok(WorkspaceResult {
        cloud: cloud.iter().map(|p| [p.x, p.y, p.z]).collect(),
        path,
        summary,
        seconds,
    })
}

/// The queued files of a workspace result: `workspace.csv`, `workspace.json`, `plots/workspace.svg`.
pub fn add_files(out: &mut Output, r: &WorkspaceResult, robot_name: &str) {
    let mut csv = String::with_capacity(r.cloud.len() * 64);
    csv.push_str("x_m,y_m,z_m\n");
    for p in &r.cloud {
        let _ = writeln!(csv, "{},{},{}", p[0], p[1], p[2]);
    }
    out.add("workspace.csv", csv);
    out.add(
        "workspace.json",
        serde_json::to_string_pretty(&r.summary).unwrap_or_default() + "\n",
    );
    out.add(
        "plots/workspace.svg",
        workspace_svg(
            &format!(
                "{robot_name}: reachable TCP positions ({} samples) and the path",
                r.cloud.len()
            ),
            &r.cloud,
            &r.path,
        ),
    );
}

/// The text summary.
pub fn text(r: &WorkspaceResult) -> String {
    let p = &r.summary["path"];
    let inside = p["inside"].as_bool().unwrap_or(false);
    format!(
        "workspace {} samples in {:.1} ms, farthest TCP {:.1} mm from the base\npath      {}/{} points inside the sampled cloud ({:.0} mm voxels), {}/{} poses reachable with the tool orientation\n          {}\n",
        r.cloud.len(),
        r.seconds * 1e3,
        r.summary["max_distance_from_base_m"]
            .as_f64()
            .unwrap_or(0.0)
            * 1e3,
        p["inside_cloud"],
        p["points_checked"],
        p["voxel_m"].as_f64().unwrap_or(VOXEL_M) * 1e3,
        p["reachable_with_tool_orientation"],
        p["points_checked"],
        if inside {
            "the path lies inside the workspace".to_string()
        } else {
            format!(
                "the path leaves the workspace (first unreachable point: {})",
                p["first_unreachable_point"]
            )
        }
    )
}

/// Runs `burnish workspace` and writes its files into `out_dir`.
pub fn run(
    config: &Config,
    samples: usize,
    seed: Option<u64>,
    out_dir: &Path,
    quiet: bool,
    json_out: bool,
) -> Result<String> {
    let r = compute(
        config,
        samples,
        seed.unwrap_or(DEFAULT_SEED),
        !quiet && !json_out,
    )?;
    let mut out = Output::default();
    let robot = config.build()?.robot;
    add_files(&mut out, &r, robot.name());
    out.commit(out_dir)?;
    Ok(if json_out {
        serde_json::to_string_pretty(&r.summary)? + "\n"
    } else {
        text(&r)
            + &format!(
                "wrote workspace.csv, workspace.json, plots/workspace.svg in {}\n",
                out_dir.display()
            )
    })
}
