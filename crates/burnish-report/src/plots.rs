//! SVG plots with plotters: stacked time-series panels and a 3D path view, with axes in units and
//! legends. Long series are decimated by min/max buckets so that files stay small without hiding
//! spikes.

use plotters::coord::Shift;
use plotters::prelude::*;

pub use plotters::style::RGBColor;

/// Colours for series, in order (colour-blind friendly: Okabe-Ito).
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
    RGBColor(120, 120, 120),
];

/// Most points drawn per series; longer series are decimated to min/max pairs per bucket.
pub const MAX_POINTS: usize = 1600;

/// One line on a panel.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text.
    pub name: String,
    /// Colour.
    pub color: RGBColor,
    /// Dashed (for references).
    pub dashed: bool,
    /// Points (x, y).
    pub points: Vec<(f64, f64)>,
}

impl Series {
    /// A solid series.
    pub fn new(name: impl Into<String>, color: RGBColor, points: Vec<(f64, f64)>) -> Series {
        Series {
            name: name.into(),
            color,
            dashed: false,
            points,
        }
    }

    /// The same series drawn dashed.
    pub fn dashed(mut self) -> Series {
        self.dashed = true;
        self
    }
}

/// One panel of a figure: a y-axis label (with unit) and its series.
#[derive(Debug, Clone)]
pub struct Panel {
    /// Y axis label, with the unit, e.g. `"qd [deg/s]"`.
    pub y_label: String,
    /// Lines.
    pub series: Vec<Series>,
}

/// Keeps at most [`MAX_POINTS`] points: the first and last, and per bucket the minimum and maximum.
pub fn decimate(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    if points.len() <= MAX_POINTS {
        return points.to_vec();
    }
    let buckets = MAX_POINTS / 2;
    let per = points.len().div_ceil(buckets);
    let mut out = Vec::with_capacity(MAX_POINTS + 2);
    for chunk in points.chunks(per) {
        let (mut lo, mut hi) = (chunk[0], chunk[0]);
        for &p in chunk {
            if p.1 < lo.1 {
                lo = p;
            }
            if p.1 > hi.1 {
                hi = p;
            }
        }
        if lo.0 <= hi.0 {
            out.push(lo);
            out.push(hi);
        } else {
            out.push(hi);
            out.push(lo);
        }
    }
    if let Some(&last) = points.last() {
        out.push(last);
    }
    out
}

fn range(panel: &Panel) -> ((f64, f64), (f64, f64)) {
    let mut x = (f64::INFINITY, f64::NEG_INFINITY);
    let mut y = (f64::INFINITY, f64::NEG_INFINITY);
    for s in &panel.series {
        for &(a, b) in &s.points {
            if a.is_finite() && b.is_finite() {
                x = (x.0.min(a), x.1.max(a));
                y = (y.0.min(b), y.1.max(b));
            }
        }
    }
    if !x.0.is_finite() {
        x = (0.0, 1.0);
    }
    if !y.0.is_finite() {
        y = (-1.0, 1.0);
    }
    if x.1 - x.0 <= 0.0 {
        x.1 = x.0 + 1.0;
    }
    let span = y.1 - y.0;
    let pad = if span > 0.0 {
        0.05 * span
    } else {
        1e-9_f64.max(y.0.abs() * 0.05)
    };
    ((x.0, x.1), (y.0 - pad, y.1 + pad))
}

fn draw_panel(
    area: &DrawingArea<SVGBackend, Shift>,
    panel: &Panel,
    x_label: &str,
    caption: Option<&str>,
) {
    let ((x0, x1), (y0, y1)) = range(panel);
    let mut builder = ChartBuilder::on(area);
    builder
        .margin(8)
        .x_label_area_size(36)
        .y_label_area_size(72);
    if let Some(c) = caption {
        builder.caption(c, ("sans-serif", 18));
    }
    let Ok(mut chart) = builder.build_cartesian_2d(x0..x1, y0..y1) else {
        return;
    };
    let _ = chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(panel.y_label.as_str())
        .label_style(("sans-serif", 12))
        .axis_desc_style(("sans-serif", 13))
        .light_line_style(RGBColor(235, 235, 235))
        .draw();
    for s in &panel.series {
        let pts = decimate(&s.points);
        let color = s.color;
        let style = ShapeStyle::from(&color).stroke_width(if s.dashed { 2 } else { 1 });
        let drawn = if s.dashed {
            chart.draw_series(DashedLineSeries::new(pts, 6, 4, style))
        } else {
            chart.draw_series(LineSeries::new(pts, style))
        };
        if let Ok(d) = drawn {
            d.label(s.name.as_str()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
            });
        }
    }
    if panel.series.iter().any(|s| !s.name.is_empty()) {
        let _ = chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(200, 200, 200))
            .label_font(("sans-serif", 12))
            .draw();
    }
}

/// A figure of panels stacked vertically sharing the x label, as an SVG document.
pub fn panels_svg(
    title: &str,
    x_label: &str,
    panels: &[Panel],
    width: u32,
    panel_height: u32,
) -> String {
    let mut svg = String::new();
    {
        let height = 40 + panel_height * panels.len().max(1) as u32;
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        let _ = root.fill(&WHITE);
        let (top, rest) = root.split_vertically(40);
        let _ = top.titled(title, ("sans-serif", 20));
        let areas = rest.split_evenly((panels.len().max(1), 1));
        for (panel, area) in panels.iter().zip(areas.iter()) {
            draw_panel(area, panel, x_label, None);
        }
        let _ = root.present();
    }
    svg
}

/// A 3D view of paths (e.g. the ideal helix and each method's TCP trace) with axes in mm.
pub fn path3d_svg(title: &str, series: &[(String, RGBColor, Vec<[f64; 3]>)]) -> String {
    let mut svg = String::new();
    draw_path3d(&mut svg, title, series);
    svg
}

fn draw_path3d(svg: &mut String, title: &str, series: &[(String, RGBColor, Vec<[f64; 3]>)]) {
    {
        let root = SVGBackend::with_string(svg, (900, 760)).into_drawing_area();
        let _ = root.fill(&WHITE);
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for (_, _, pts) in series {
            for p in pts {
                for k in 0..3 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
            }
        }
        for k in 0..3 {
            if !lo[k].is_finite() {
                lo[k] = 0.0;
                hi[k] = 1.0;
            }
            let pad = 0.05 * (hi[k] - lo[k]).max(1e-6);
            lo[k] -= pad;
            hi[k] += pad;
        }
        let Ok(mut chart) = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(20)
            .build_cartesian_3d(lo[0]..hi[0], lo[2]..hi[2], lo[1]..hi[1])
        else {
            return;
        };
        chart.with_projection(|mut p| {
            p.pitch = 0.45;
            p.yaw = 0.6;
            p.scale = 0.85;
            p.into_matrix()
        });
        let _ = chart
            .configure_axes()
            .light_grid_style(RGBColor(230, 230, 230))
            .label_style(("sans-serif", 11))
            .max_light_lines(3)
            .x_formatter(&|v| format!("x {v:.0}"))
            .y_formatter(&|v| format!("z {v:.0}"))
            .z_formatter(&|v| format!("y {v:.0}"))
            .draw();
        for (name, color, pts) in series {
            let color = *color;
            let step = pts.len().div_ceil(MAX_POINTS).max(1);
            let line: Vec<(f64, f64, f64)> = pts
                .iter()
                .step_by(step)
                .map(|p| (p[0], p[2], p[1]))
                .collect();
            if let Ok(d) = chart.draw_series(LineSeries::new(line, color.stroke_width(2))) {
                d.label(name.as_str()).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
                });
            }
        }
        let _ = chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(200, 200, 200))
            .label_font(("sans-serif", 13))
            .draw();
        let _ = root.present();
    }
}

/// Occupancy cell of the workspace projections [m].
pub const WORKSPACE_CELL_M: f64 = 0.015;

/// The workspace cloud projected on the XY (top) and XZ (side) planes as occupancy maps (cells of
/// [`WORKSPACE_CELL_M`], shaded by how many samples fall in them), with the path drawn over them, as
/// an SVG document (the paper's Fig. 4).
pub fn workspace_svg(title: &str, cloud: &[[f64; 3]], path: &[[f64; 3]]) -> String {
    let mut svg = String::new();
    draw_workspace(&mut svg, title, cloud, path);
    svg
}

fn draw_workspace(svg: &mut String, title: &str, cloud: &[[f64; 3]], path: &[[f64; 3]]) {
    use std::collections::HashMap;
    let root = SVGBackend::with_string(svg, (1300, 640)).into_drawing_area();
    let _ = root.fill(&WHITE);
    let (top, rest) = root.split_vertically(40);
    let _ = top.titled(title, ("sans-serif", 20));
    let halves = rest.split_evenly((1, 2));
    for (area, (a, b, la, lb, name)) in halves.iter().zip([
        (0usize, 1usize, "x [mm]", "y [mm]", "top view (XY)"),
        (0usize, 2usize, "x [mm]", "z [mm]", "side view (XZ)"),
    ]) {
        let mut cells: HashMap<(i64, i64), u32> = HashMap::new();
        for p in cloud {
            let key = (
                (p[a] / WORKSPACE_CELL_M).floor() as i64,
                (p[b] / WORKSPACE_CELL_M).floor() as i64,
            );
            *cells.entry(key).or_insert(0) += 1;
        }
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in cloud.iter().chain(path) {
            lo = [lo[0].min(p[a]), lo[1].min(p[b])];
            hi = [hi[0].max(p[a]), hi[1].max(p[b])];
        }
        if !lo[0].is_finite() {
            lo = [-1.0, -1.0];
            hi = [1.0, 1.0];
        }
        let mm = |x: f64| x * 1e3;
        // Equal scales on both axes: pad the shorter range.
        let (wa, wb) = (hi[0] - lo[0], hi[1] - lo[1]);
        let w = wa.max(wb) * 1.05;
        let (ca, cb) = (0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]));
        let Ok(mut chart) = ChartBuilder::on(area)
            .caption(name, ("sans-serif", 15))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(56)
            .build_cartesian_2d(
                mm(ca - w / 2.0)..mm(ca + w / 2.0),
                mm(cb - w / 2.0)..mm(cb + w / 2.0),
            )
        else {
            continue;
        };
        let _ = chart
            .configure_mesh()
            .x_desc(la)
            .y_desc(lb)
            .label_style(("sans-serif", 11))
            .light_line_style(RGBColor(240, 240, 240))
            .draw();
        let max = cells.values().copied().max().unwrap_or(1) as f64;
        let cell = mm(WORKSPACE_CELL_M);
        let _ = chart.draw_series(cells.iter().map(|(&(i, j), &count)| {
            let shade = 0.15 + 0.85 * (count as f64 / max).sqrt();
            let x0 = i as f64 * cell;
            let y0 = j as f64 * cell;
            Rectangle::new(
                [(x0, y0), (x0 + cell, y0 + cell)],
                PALETTE[5].mix(shade).filled(),
            )
        }));
        if !path.is_empty() {
            let line: Vec<(f64, f64)> = path.iter().map(|p| (mm(p[a]), mm(p[b]))).collect();
            if let Ok(d) = chart.draw_series(LineSeries::new(line, PALETTE[1].stroke_width(3))) {
                d.label("path").legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], PALETTE[1].stroke_width(3))
                });
            }
            let _ = chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .background_style(WHITE.mix(0.85))
                .label_font(("sans-serif", 12))
                .draw();
        }
    }
    let _ = root.present();
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimation_keeps_extremes_and_ends() {
        let pts: Vec<(f64, f64)> = (0..100_000)
            .map(|i| {
                (
                    i as f64,
                    if i == 54_321 {
                        9.0
                    } else {
                        (i as f64 * 0.01).sin()
                    },
                )
            })
            .collect();
        let d = decimate(&pts);
        assert!(d.len() <= MAX_POINTS + 2);
        assert!(d.iter().any(|p| p.1 == 9.0));
        assert_eq!(d[0], pts[0]);
        assert_eq!(*d.last().unwrap(), *pts.last().unwrap());
        assert!(d.windows(2).all(|w| w[0].0 <= w[1].0));
    }

    #[test]
    fn svg_has_axes_legend_and_title() {
        let p = Panel {
            y_label: "q [deg]".into(),
            series: vec![Series::new(
                "joint 1",
                PALETTE[0],
                vec![(0.0, 0.0), (1.0, 2.0)],
            )],
        };
        let svg = panels_svg("Joint displacement", "t [s]", &[p], 800, 300);
        assert!(svg.starts_with("<svg"));
        for needle in ["Joint displacement", "t [s]", "q [deg]", "joint 1"] {
            assert!(svg.contains(needle), "missing {needle}");
        }
        let svg3 = path3d_svg(
            "TCP path",
            &[(
                "ideal".into(),
                PALETTE[6],
                vec![[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]],
            )],
        );
        assert!(svg3.contains("TCP path") && svg3.contains("ideal"));
    }
}
