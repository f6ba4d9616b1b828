//! The removal heat map: a depth (or residual) map on a plane grid as an SVG image with axes in mm and
//! a colour bar. Large grids are block-averaged to at most [`MAX_CELLS`] cells per side, so that the
//! file stays small (a 1000 x 1000 grid would otherwise be a million rectangles).

use plotters::prelude::*;

/// Most cells drawn along each side.
pub const MAX_CELLS: usize = 160;

/// A scalar field on a regular grid, row-major (`j nx + i`), in the units of its label.
#[derive(Debug, Clone, Copy)]
pub struct GridField<'a> {
    /// x of the first column [mm].
    pub x0_mm: f64,
    /// y of the first row [mm].
    pub y0_mm: f64,
    /// Grid spacing [mm].
    pub spacing_mm: f64,
    /// Columns.
    pub nx: usize,
    /// Rows.
    pub ny: usize,
    /// Values, `nx * ny` of them.
    pub values: &'a [f64],
}

/// Viridis, sampled at nine points (matplotlib's colormap, interpolated linearly between them).
pub(crate) const VIRIDIS: [(u8, u8, u8); 9] = [
    (68, 1, 84),
    (71, 44, 122),
    (59, 81, 139),
    (44, 113, 142),
    (33, 144, 141),
    (39, 173, 129),
    (92, 200, 99),
    (170, 220, 50),
    (253, 231, 37),
];

/// The colour of `f` in [0, 1].
pub fn viridis(f: f64) -> RGBColor {
    let f = if f.is_finite() {
        f.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = f * (VIRIDIS.len() - 1) as f64;
    let k = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let t = x - k as f64;
    let (a, b) = (VIRIDIS[k], VIRIDIS[k + 1]);
    let mix = |p: u8, q: u8| (p as f64 + t * (q as f64 - p as f64)).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Block means of the field: `(cells_x, cells_y, block side in grid points, means)`.
fn blocks(f: &GridField<'_>) -> (usize, usize, usize, Vec<f64>) {
    let b = f.nx.max(f.ny).div_ceil(MAX_CELLS).max(1);
    let (cx, cy) = (f.nx.div_ceil(b), f.ny.div_ceil(b));
    let mut sum = vec![0.0; cx * cy];
    let mut count = vec![0usize; cx * cy];
    for j in 0..f.ny {
        for i in 0..f.nx {
            if let Some(&v) = f.values.get(j * f.nx + i)
                && v.is_finite()
            {
                let k = (j / b) * cx + i / b;
                sum[k] += v;
                count[k] += 1;
            }
        }
    }
    let means = sum
        .iter()
        .zip(&count)
        .map(|(s, &c)| if c > 0 { s / c as f64 } else { f64::NAN })
        .collect();
    (cx, cy, b, means)
}

/// A field known at scattered points (a mesh's vertices), binned onto a grid in x-y for a top view:
/// each cell holds the mean of the points in it (none: not drawn). The cell is 1.5 times the mean
/// point spacing (from the points' bounding box and count), so that nearly every cell inside the part
/// holds a point, and at most [`MAX_CELLS`] cells along the longer side.
#[derive(Debug, Clone)]
pub struct BinnedField {
    /// x of the first column's centre [mm].
    pub x0_mm: f64,
    /// y of the first row's centre [mm].
    pub y0_mm: f64,
    /// Cell size [mm].
    pub spacing_mm: f64,
    /// Columns.
    pub nx: usize,
    /// Rows.
    pub ny: usize,
    /// Cell means (NaN where no point falls), `nx * ny`.
    pub values: Vec<f64>,
}

impl BinnedField {
    /// Bins `values` at the points `xy_mm` (non-finite pairs skipped); `None` without a finite one.
    pub fn new(xy_mm: &[[f64; 2]], values: &[f64]) -> Option<BinnedField> {
        let pts: Vec<([f64; 2], f64)> = xy_mm
            .iter()
            .zip(values)
            .filter(|(p, v)| p[0].is_finite() && p[1].is_finite() && v.is_finite())
            .map(|(p, v)| (*p, *v))
            .collect();
        if pts.is_empty() {
            return None;
        }
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for (p, _) in &pts {
            for d in 0..2 {
                lo[d] = lo[d].min(p[d]);
                hi[d] = hi[d].max(p[d]);
            }
        }
        let (w, h) = ((hi[0] - lo[0]).max(1e-9), (hi[1] - lo[1]).max(1e-9));
        let side = w.max(h);
        let spacing =
            (1.5 * (w * h / pts.len() as f64).sqrt()).clamp(side / MAX_CELLS as f64, side);
        let (nx, ny) = (
            ((w / spacing).floor() as usize + 1).max(1),
            ((h / spacing).floor() as usize + 1).max(1),
        );
        let (mut sum, mut count) = (vec![0.0; nx * ny], vec![0usize; nx * ny]);
        for (p, v) in &pts {
            let i = (((p[0] - lo[0]) / spacing).floor() as usize).min(nx - 1);
            let j = (((p[1] - lo[1]) / spacing).floor() as usize).min(ny - 1);
            sum[j * nx + i] += v;
            count[j * nx + i] += 1;
        }
        Some(BinnedField {
            x0_mm: lo[0] + 0.5 * spacing,
            y0_mm: lo[1] + 0.5 * spacing,
            spacing_mm: spacing,
            nx,
            ny,
            values: sum
                .iter()
                .zip(&count)
                .map(|(s, &c)| if c > 0 { s / c as f64 } else { f64::NAN })
                .collect(),
        })
    }

    /// The binned field as a [`GridField`].
    pub fn grid(&self) -> GridField<'_> {
        GridField {
            x0_mm: self.x0_mm,
            y0_mm: self.y0_mm,
            spacing_mm: self.spacing_mm,
            nx: self.nx,
            ny: self.ny,
            values: &self.values,
        }
    }
}

/// The field as a heat map with a colour bar labelled `label` (with its unit, e.g. `"depth [um]"`).
pub fn heatmap_svg(title: &str, label: &str, field: &GridField<'_>) -> String {
    let mut svg = String::new();
    draw_heatmap(&mut svg, title, label, field);
    svg
}

fn draw_heatmap(svg: &mut String, title: &str, label: &str, field: &GridField<'_>) {
    {
        let root = SVGBackend::with_string(svg, (900, 700)).into_drawing_area();
        let _ = root.fill(&WHITE);
        let (cx, cy, b, means) = blocks(field);
        let (lo, hi) = means
            .iter()
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, c), &v| {
                (a.min(v), c.max(v))
            });
        let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) };
        let span = if hi > lo { hi - lo } else { 1.0 };
        let (main, bar) = root.split_horizontally(780);
        let cell = field.spacing_mm * b as f64;
        let (x0, y0) = (
            field.x0_mm - 0.5 * field.spacing_mm,
            field.y0_mm - 0.5 * field.spacing_mm,
        );
        let (x1, y1) = (x0 + cx as f64 * cell, y0 + cy as f64 * cell);
        let Ok(mut chart) = ChartBuilder::on(&main)
            .caption(title, ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d(x0..x1, y0..y1)
        else {
            return;
        };
        let _ = chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("x [mm]")
            .y_desc("y [mm]")
            .label_style(("sans-serif", 12))
            .draw();
        let _ = chart.draw_series(means.iter().enumerate().filter(|(_, v)| v.is_finite()).map(
            |(k, v)| {
                let (i, j) = ((k % cx) as f64, (k / cx) as f64);
                let c = viridis((v - lo) / span);
                Rectangle::new(
                    [
                        (x0 + i * cell, y0 + j * cell),
                        (x0 + (i + 1.0) * cell, y0 + (j + 1.0) * cell),
                    ],
                    c.filled(),
                )
            },
        ));
        // Colour bar.
        if let Ok(mut cb) = ChartBuilder::on(&bar)
            .margin_top(50)
            .margin_bottom(55)
            .margin_right(10)
            .y_label_area_size(55)
            .build_cartesian_2d(0.0..1.0, lo..lo + span)
        {
            let _ = cb
                .configure_mesh()
                .disable_mesh()
                .disable_x_axis()
                .y_desc(label)
                .label_style(("sans-serif", 11))
                .draw();
            let steps = 64;
            let _ = cb.draw_series((0..steps).map(|s| {
                let (a, c) = (s as f64 / steps as f64, (s + 1) as f64 / steps as f64);
                Rectangle::new(
                    [(0.0, lo + a * span), (1.0, lo + c * span)],
                    viridis(a + 0.5 / steps as f64).filled(),
                )
            }));
        }
        let _ = root.present();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scattered_points_bin_to_their_cell_means() {
        // A 21 x 11 lattice 1 mm apart, the value its x: every cell averages the x inside it.
        let mut xy = Vec::new();
        let mut v = Vec::new();
        for j in 0..11 {
            for i in 0..21 {
                xy.push([i as f64, j as f64]);
                v.push(i as f64);
            }
        }
        let b = BinnedField::new(&xy, &v).unwrap();
        // 1.5 x the mean spacing of 231 points over 20 x 10 mm.
        let cell = 1.5 * (200.0f64 / 231.0).sqrt();
        assert!((b.spacing_mm - cell).abs() < 1e-12, "{}", b.spacing_mm);
        assert_eq!((b.nx, b.ny), (15, 8));
        // Cell 0 holds x = 0 and 1; cell 1 holds x = 2 (1.40 <= x < 2.79).
        assert_eq!(b.values[0], 0.5);
        assert_eq!(b.values[1], 2.0);
        assert!(b.values.iter().all(|x| x.is_finite()));
        assert!(BinnedField::new(&[[f64::NAN, 0.0]], &[1.0]).is_none());
        let svg = heatmap_svg("t", "depth [um]", &b.grid());
        assert!(svg.starts_with("<svg"));
    }

    #[test]
    fn heatmap_is_an_svg_with_block_means() {
        let (nx, ny) = (1000, 400);
        let values: Vec<f64> = (0..nx * ny).map(|k| (k % nx) as f64).collect();
        let f = GridField {
            x0_mm: 0.0,
            y0_mm: 0.0,
            spacing_mm: 0.1,
            nx,
            ny,
            values: &values,
        };
        let (cx, cy, b, means) = blocks(&f);
        assert_eq!((cx, cy, b), (143, 58, 7));
        // The first block averages columns 0..7: 3.
        assert_eq!(means[0], 3.0);
        let svg = heatmap_svg("depth", "depth [um]", &f);
        assert!(svg.starts_with("<svg") && svg.contains("depth [um]"));
        assert!(svg.matches("<rect").count() >= cx * cy);
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
    }
}
