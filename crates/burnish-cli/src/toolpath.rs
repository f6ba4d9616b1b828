//! `burnish toolpath PART`: plans passes on a mesh and writes `toolpath.csv`, `toolpath.json` and an
//! SVG preview. Every planner and tool parameter is a flag of the same name as its key
//! (`line_spacing_mm` -> `--line-spacing-mm`); the library does the work (`burnish::toolpath`).

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{Context, Result};
use burnish::mesh::{Mesh, MeshOptions, Units};
use burnish::toolpath::{PlannerKind, Spacing, Toolpath, ToolpathRequest, plan};

use burnish_report::OutputDir;

/// The flags of `burnish toolpath` (defaults: those of `burnish::toolpath::PlannerParams` and
/// `ToolParams`).
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct ToolpathArgs {
    /// Mesh file: .stl (binary or ASCII), .ply (ASCII or binary) or .obj.
    pub part: PathBuf,
    /// raster, cross-hatch, boundary or spiral.
    #[arg(long, default_value = "raster")]
    pub planner: String,
    /// Units of the file: mm or m.
    #[arg(long, default_value = "mm")]
    pub units: String,
    /// Wind the faces of each piece of the mesh coherently on loading (closed pieces outward;
    /// open ones to the side most faces had), instead of refusing a mesh wound inconsistently.
    #[arg(long)]
    pub fix_winding: bool,
    /// Raster: direction of the passes from +x in the part's x-y plane [deg] (default 0).
    #[arg(long)]
    pub direction_deg: Option<f64>,
    /// Raster: distance between passes [mm] (default 5).
    #[arg(long)]
    pub line_spacing_mm: Option<f64>,
    /// Distance between contact points along a pass [mm] (default 1).
    #[arg(long)]
    pub point_spacing_mm: Option<f64>,
    /// Raster: drop pieces shorter than this [mm] (default 0).
    #[arg(long)]
    pub min_segment_mm: Option<f64>,
    /// Raster: bridge holes shorter than this [mm] (default 0).
    #[arg(long)]
    pub min_hole_mm: Option<f64>,
    /// Raster: step-over measured planar or along the surface (default planar).
    #[arg(long)]
    pub spacing: Option<String>,
    /// Raster: true (default) reverses every other pass.
    #[arg(long)]
    pub snake: Option<bool>,
    /// Cross-hatch: angle between the two rasters [deg] (default 90).
    #[arg(long)]
    pub cross_angle_deg: Option<f64>,
    /// Boundary: inward offset of the passes [mm] (default 5).
    #[arg(long)]
    pub offset_mm: Option<f64>,
    /// Boundary: passes per boundary loop (default 1).
    #[arg(long)]
    pub count: Option<usize>,
    /// Spiral: a point of the axis, `x,y,z` [mm] (default 0,0,0).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub axis_point_mm: Option<Vec<f64>>,
    /// Spiral: axis direction `x,y,z` (default 0,0,1).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub axis: Option<Vec<f64>>,
    /// Spiral: advance per turn [mm] (default 5).
    #[arg(long)]
    pub pitch_mm: Option<f64>,
    /// Lead: right-hand turn about tool y [deg] (default 0).
    #[arg(long)]
    pub lead_deg: Option<f64>,
    /// Tilt: then about the new tool x [deg] (default 0).
    #[arg(long)]
    pub tilt_deg: Option<f64>,
    /// TCP distance from the contact point along the normal [mm] (default 0).
    #[arg(long)]
    pub standoff_mm: Option<f64>,
    /// Output folder, replaced whole by the run (staged beside it, swapped in at the end).
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Replace the output folder even if it is not empty and was not written by Burnish.
    #[arg(long)]
    pub force: bool,
    /// Print the summary as JSON (for scripts).
    #[arg(long)]
    pub json: bool,
    /// No text on success (as `plan` and `workspace`); `--json` still prints the summary.
    #[arg(long, short)]
    pub quiet: bool,
}

fn three(key: &str, v: &[f64]) -> Result<[f64; 3]> {
    <[f64; 3]>::try_from(v).map_err(|_| anyhow::anyhow!("--{key}: needs three values x,y,z"))
}

/// The request from the flags.
fn request(a: &ToolpathArgs) -> Result<ToolpathRequest> {
    let mut r = ToolpathRequest::default();
    let p = &mut r.planner;
    p.planner = PlannerKind::parse(&a.planner)?;
    macro_rules! set {
        ($($field:ident),*) => { $( if let Some(v) = a.$field { p.$field = v; } )* };
    }
    set!(
        direction_deg,
        line_spacing_mm,
        point_spacing_mm,
        min_segment_mm,
        min_hole_mm,
        snake,
        cross_angle_deg,
        offset_mm,
        count,
        pitch_mm
    );
    if let Some(s) = &a.spacing {
        p.spacing = match s.as_str() {
            "planar" => Spacing::Planar,
            "surface" => Spacing::Surface,
            other => anyhow::bail!("--spacing: must be \"planar\" or \"surface\", got \"{other}\""),
        };
    }
    if let Some(v) = &a.axis_point_mm {
        p.axis_point_mm = three("axis-point-mm", v)?;
    }
    if let Some(v) = &a.axis {
        p.axis = three("axis", v)?;
    }
    let t = &mut r.tool;
    if let Some(v) = a.lead_deg {
        t.lead_deg = v;
    }
    if let Some(v) = a.tilt_deg {
        t.tilt_deg = v;
    }
    if let Some(v) = a.standoff_mm {
        t.standoff_mm = v;
    }
    Ok(r)
}

/// Runs the command; returns what to print.
pub fn run(a: &ToolpathArgs) -> Result<String> {
    let request = request(a)?;
    let options = MeshOptions {
        units: Units::parse(&a.units)?,
        fix_winding: a.fix_winding,
        ..MeshOptions::default()
    };
    let mesh = Mesh::load(&a.part, &options)?;
    // Mesh errors name the file already; the others (tool and planner keys) get it here.
    let job = plan(&mesh, &request).map_err(|e| match e {
        e @ burnish::Error::Mesh { .. } => anyhow::Error::new(e),
        e => anyhow::Error::new(e).context(format!("planning on {}", a.part.display())),
    })?;
    let rows = job.rows()?;
    let mut csv = csv::Writer::from_writer(Vec::new());
    for r in &rows {
        csv.serialize(r)?;
    }
    let csv = csv.into_inner().context("writing toolpath.csv")?;
    let summary = job.summary(&mesh);
    let json = serde_json::json!({ "summary": &summary, "rows": &rows });
    let mut out = OutputDir::begin(&a.out, a.force)?;
    out.write("toolpath.csv", csv)?;
    out.write("toolpath.json", serde_json::to_vec_pretty(&json)?)?;
    out.write("toolpath.svg", svg(&mesh, &job))?;
    out.commit()?;
    if a.json {
        return Ok(format!("{}\n", serde_json::to_string_pretty(&summary)?));
    }
    let f = &summary.fidelity;
    let d = &summary.mesh.defects;
    let rewound = if a.fix_winding {
        format!(
            " ({} triangle(s) turned over to wind coherently)",
            mesh.rewound()
        )
    } else {
        String::new()
    };
    Ok(format!(
        "{}: {} triangles, {} vertices; {} boundary loop(s), {} non-manifold edge(s), {} inconsistently wound edge(s){rewound}, {} degenerate triangle(s)\n\
         {} planner: {} pass(es), {} points, {:.1} mm of passes, travel {:.1} -> {:.1} mm\n\
         smooth passes: within {:.4} mm of the mesh, tool axis within {:.3} deg of the mesh normal, |ds/ds_arc - 1| <= {:.1e}\n\
         wrote {}/toolpath.csv, toolpath.json, toolpath.svg\n",
        a.part.display(),
        summary.mesh.triangles,
        summary.mesh.vertices,
        d.boundary_loops,
        d.non_manifold_edges,
        d.inconsistent_edges,
        d.degenerate_triangles,
        request.planner.planner.name(),
        summary.passes,
        summary.points,
        summary.pass_length_m * 1e3,
        summary.travel_before_m * 1e3,
        summary.travel_after_m * 1e3,
        f.max_mesh_distance_m * 1e3,
        f.max_normal_angle_rad.to_degrees(),
        f.max_speed_error,
        a.out.display()
    ))
}

/// A top view (part x-y): the mesh's boundary loops in grey, the passes coloured by order, links
/// dashed.
fn svg(mesh: &Mesh, job: &Toolpath) -> String {
    let (lo, hi) = mesh.bounds();
    let (w, h) = ((hi.x - lo.x).max(1e-6), (hi.y - lo.y).max(1e-6));
    let size = 800.0;
    let scale = size / w.max(h);
    let (pw, ph) = (w * scale + 40.0, h * scale + 40.0);
    let px = |x: f64| 20.0 + (x - lo.x) * scale;
    let py = |y: f64| 20.0 + (hi.y - y) * scale;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{pw:.0}\" height=\"{ph:.0}\" viewBox=\"0 0 {pw:.1} {ph:.1}\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>"
    );
    for lp in mesh.boundary_loops() {
        let pts: Vec<String> = lp
            .iter()
            .chain(lp.first())
            .map(|&k| {
                let v = mesh.vertices()[k as usize];
                format!("{:.1},{:.1}", px(v.x), py(v.y))
            })
            .collect();
        let _ = writeln!(
            s,
            "<polyline points=\"{}\" fill=\"none\" stroke=\"#999\" stroke-width=\"1\"/>",
            pts.join(" ")
        );
    }
    let n = job.curves.len().max(1);
    let mut last: Option<(f64, f64)> = None;
    for (i, c) in job.curves.iter().enumerate() {
        let pts = burnish::toolpath::pass_positions(c);
        if let (Some((x0, y0)), Some(p)) = (last, pts.first()) {
            let _ = writeln!(
                s,
                "<line x1=\"{x0:.1}\" y1=\"{y0:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"#bbb\" stroke-dasharray=\"4 3\"/>",
                px(p.x),
                py(p.y)
            );
        }
        let hue = 240.0 * i as f64 / n as f64;
        let line: Vec<String> = pts
            .iter()
            .map(|p| format!("{:.1},{:.1}", px(p.x), py(p.y)))
            .collect();
        let _ = writeln!(
            s,
            "<polyline points=\"{}\" fill=\"none\" stroke=\"hsl({hue:.0},80%,40%)\" stroke-width=\"1.5\"><title>pass {i}</title></polyline>",
            line.join(" ")
        );
        last = pts.last().map(|p| (px(p.x), py(p.y)));
    }
    let _ = writeln!(
        s,
        "<text x=\"20\" y=\"14\" font-family=\"sans-serif\" font-size=\"12\">{} ({} passes, top view, x right, y up)</text>\n</svg>",
        mesh.name(),
        job.curves.len()
    );
    s
}
