//! The polishing process (issue 13): removal simulation against the analytic single passes and raster
//! ripple, reference integrals from SciPy (tools/refgen/removal_scipy.py), uniformity metrics, feed
//! scheduling on a Legendre error map, and identities of the simulation (linearity in time, invariance
//! to sampling, tilt, thread count).

use burnish::Real;
use burnish::process::metrics::Passes;
use burnish::process::raster::RasterSpec;
use burnish::process::{
    Footprint, PlaneGrid, PointSurface, Region, RelativeSpeed, RemovalModel, ScheduleOptions,
    SimOptions, Target, TcpTrajectory, Tool, schedule_feed, simulate_plane, simulate_points,
    uniformity_plane,
};
use proptest::prelude::*;
use serde_json::Value;

const PI: Real = std::f64::consts::PI;

/// A straight pass along x at height y0 and feed f [m/s] from x_a to x_b, sampled every `step` [m].
fn line(x_a: Real, x_b: Real, y0: Real, f: Real, step: Real) -> TcpTrajectory {
    let n = ((x_b - x_a) / step).ceil() as usize + 1;
    let t: Vec<Real> = (0..n).map(|k| k as Real * step / f).collect();
    let p: Vec<[Real; 3]> = (0..n).map(|k| [x_a + k as Real * step, y0, 0.0]).collect();
    TcpTrajectory::new(t, p, None).unwrap()
}

/// The column of a depth map nearest to x.
fn column(map: &burnish::process::DepthMap, x: Real) -> Vec<(Real, Real)> {
    let g = &map.grid;
    let i = ((x - g.origin()[0]) / g.spacing()).round() as usize;
    (0..g.ny())
        .map(|j| (g.y(j), map.depth[j * g.nx() + i]))
        .collect()
}

#[test]
fn gaussian_single_pass_matches_the_analytic_profile() {
    // sigma 2 mm, peak 1 um/s, feed 10 mm/s, grid sigma / 10.
    let (sigma, a, f) = (2e-3, 1e-6, 0.01);
    let tool = Tool::gaussian(sigma, a).unwrap();
    let grid = PlaneGrid::new([0.0, 0.04], [-0.012, 0.012], sigma / 10.0).unwrap();
    for step in [1e-3, 3.7e-5] {
        let traj = line(-0.02, 0.06, 0.0, f, step);
        let map = simulate_plane(&grid, &tool, &traj, &SimOptions::default()).unwrap();
        let peak = a * (2.0 * PI).sqrt() * sigma / f;
        let mut worst: Real = 0.0;
        for (y, h) in column(&map, 0.02) {
            let exact = peak * (-y * y / (2.0 * sigma * sigma)).exp();
            worst = worst.max((h - exact).abs() / peak);
        }
        // The bound is 1 % of the peak depth; the 4-sigma cut-off leaves at most 6e-4.
        assert!(worst < 1e-3, "step {step}: worst {worst:.3e} of the peak");
    }
}

#[test]
fn hertz_single_pass_matches_the_analytic_profile() {
    // a = 1 mm, p0 = 100 kPa, k_p = 1e-13 m²/N; dragged at v = 50 mm/s (fixed relative speed) and at
    // the feed (v = f).
    let (a, p0, k) = (1e-3, 1e5, 1e-13);
    let fp = Footprint::Hertz {
        contact_radius: a,
        peak_pressure: p0,
    };
    let f = 0.005;
    for (speed, v) in [(RelativeSpeed::Fixed(0.05), 0.05), (RelativeSpeed::Feed, f)] {
        let tool = Tool::new(fp, speed, Some(k)).unwrap();
        let h = burnish::process::config::default_resolution(&tool);
        let grid = PlaneGrid::new([0.0, 0.01], [-0.002, 0.002], h).unwrap();
        let map = simulate_plane(
            &grid,
            &tool,
            &line(-0.005, 0.015, 0.0, f, 2e-4),
            &Default::default(),
        )
        .unwrap();
        let peak = PI / 2.0 * k * v * p0 * a / f;
        let mut worst: Real = 0.0;
        for (y, d) in column(&map, 0.005) {
            let exact = if y.abs() < a {
                peak * (1.0 - y * y / (a * a))
            } else {
                0.0
            };
            worst = worst.max((d - exact).abs() / peak);
        }
        assert!(worst < 0.02, "{speed:?}: worst {worst:.3e} of the peak");
        assert!(
            worst < 5e-3,
            "{speed:?}: worst {worst:.3e} of the peak (expected ~ (h/a)^1.5)"
        );
    }
}

/// A raster of passes along x, `d` apart, covering y in [y_lo, y_hi], snake order.
fn raster(x: [Real; 2], y_lo: Real, lines: usize, d: Real, f: Real, step: Real) -> TcpTrajectory {
    let mut t = vec![];
    let mut p = vec![];
    let n = ((x[1] - x[0]) / step).ceil() as usize;
    let mut time = 0.0;
    for l in 0..lines {
        let y = y_lo + l as Real * d;
        for k in 0..=n {
            let s = k as Real / n as Real;
            let s = if !l.is_multiple_of(2) { 1.0 - s } else { s };
            let q = [x[0] + s * (x[1] - x[0]), y, 0.0];
            if let Some(last) = p.last() {
                let last: &[Real; 3] = last;
                time += (q[0] - last[0]).hypot(q[1] - last[1]) / f;
            }
            t.push(time);
            p.push(q);
        }
    }
    TcpTrajectory::new(t, p, None).unwrap()
}

#[test]
fn raster_ripple_at_two_sigma_is_the_analytic_2_877_percent() {
    let sigma = 1e-3;
    let d = 2.0 * sigma;
    let tool = Tool::gaussian(sigma, 1e-6).unwrap();
    let grid = PlaneGrid::new([0.0, 0.03], [0.0, 0.03], sigma / 10.0).unwrap();
    // 21 passes from y = -5 mm to 35 mm, well past the grid; x from -10 to 40 mm.
    let traj = raster([-0.01, 0.04], -0.005, 21, d, 0.02, 5e-4);
    let map = simulate_plane(&grid, &tool, &traj, &SimOptions::default()).unwrap();
    let analytic = 4.0 * (-2.0 * PI * PI * sigma * sigma / (d * d)).exp();
    // The covered region minus a tool radius is the whole grid less its edge.
    let passes = Passes {
        direction: 0.0,
        spacing: d,
    };
    let u = uniformity_plane(&map, tool.tool_radius(), Region::Covered, Some(passes));
    assert!(
        (u.pv_over_mean - analytic).abs() < 0.002,
        "PV/mean {:.4} % against {:.4} %",
        100.0 * u.pv_over_mean,
        100.0 * analytic
    );
    let ripple = u.ripple_pv.unwrap() / u.mean;
    eprintln!(
        "raster at 2 sigma: PV/mean {:.4} %, ripple {:.4} %, analytic {:.4} %",
        100.0 * u.pv_over_mean,
        100.0 * ripple,
        100.0 * analytic
    );
    assert!(
        (ripple - analytic).abs() < 0.002,
        "ripple {:.4} % against {:.4} %",
        100.0 * ripple,
        100.0 * analytic
    );
    // The mean is the line density times the integral of the footprint: A 2 pi sigma² / (f d).
    let mean = 1e-6 * 2.0 * PI * sigma * sigma / (0.02 * d);
    assert!((u.mean - mean).abs() < 1e-3 * mean, "{} {}", u.mean, mean);
}

/// A raster along x over the grid, passes 2 mm apart, points at most 1 mm apart.
fn raster_2mm(grid: &PlaneGrid) -> burnish::process::raster::Raster {
    RasterSpec {
        direction: 0.0,
        line_spacing: 2e-3,
        point_spacing: 1e-3,
    }
    .plan(grid)
    .unwrap()
}

/// Legendre polynomials P1, P2, P3 at `x` in [-1, 1].
fn legendre(x: Real) -> [Real; 3] {
    [
        x,
        0.5 * (3.0 * x * x - 1.0),
        0.5 * (5.0 * x * x * x - 3.0 * x),
    ]
}

#[test]
fn feed_scheduling_flattens_a_legendre_error_map() {
    // 60 x 40 mm plate, sigma 2 mm, peak 20 um/s, raster 2 mm apart, feeds 5..50 mm/s: a constant
    // feed removes between 5 um (50 mm/s) and 50 um (5 mm/s).
    let sigma = 2e-3;
    let tool = Tool::gaussian(sigma, 20e-6).unwrap();
    let grid = PlaneGrid::new([0.0, 0.06], [0.0, 0.04], sigma / 10.0).unwrap();
    let raster = raster_2mm(&grid);
    // Error map: 10 um of low-order Legendre shape.
    let (nx, ny) = (grid.nx(), grid.ny());
    let target: Vec<Real> = (0..nx * ny)
        .map(|k| {
            let u = 2.0 * grid.x(k % nx) / 0.06 - 1.0;
            let v = 2.0 * grid.y(k / nx) / 0.04 - 1.0;
            let (pu, pv) = (legendre(u), legendre(v));
            10e-6 * (0.6 * pu[1] + 0.4 * pv[0] + 0.3 * pu[0] * pv[0] + 0.2 * pv[1])
        })
        .collect();
    let bounds = [0.005, 0.05];
    let options = ScheduleOptions::new(bounds);
    let s = schedule_feed(
        &grid,
        &tool,
        &raster.points,
        Target::Map {
            depth: &target,
            up_to_constant: true,
        },
        &options,
    )
    .unwrap();
    let ratio = s.rms_after[0] / s.target_rms;
    eprintln!(
        "target RMS {:.3} um, before {:.3} um, after {:.3} um ({:.1} %), {} iterations, offset {:.2} um",
        s.target_rms * 1e6,
        s.rms_before * 1e6,
        s.rms_after[0] * 1e6,
        100.0 * ratio,
        s.iterations,
        s.offset * 1e6
    );
    assert!(
        ratio <= 0.35,
        "residual RMS {:.1} % of the target's",
        100.0 * ratio
    );
    for (k, f) in s.feed.iter().enumerate() {
        assert!(
            *f >= bounds[0] * (1.0 - 1e-12) && *f <= bounds[1] * (1.0 + 1e-12),
            "feed[{k}] = {f}"
        );
    }
    // The schedule's achieved depth is the simulation of its own timed path.
    let traj = TcpTrajectory::new(s.t.clone(), raster.points.clone(), None).unwrap();
    let again = simulate_plane(&grid, &tool, &traj, &SimOptions::default()).unwrap();
    assert_eq!(again.depth, s.depth.depth);
    // The feed profile along s gives the node feeds back.
    for (k, s_k) in s.profile.s().iter().enumerate() {
        assert!((s.profile.at(*s_k) - s.feed[k]).abs() <= 1e-12 * s.feed[k]);
    }
}

fn reference() -> Value {
    serde_json::from_str(include_str!("data/removal_scipy.json")).unwrap()
}

fn num(v: &Value, key: &str) -> Real {
    v[key].as_f64().unwrap()
}

fn nums(v: &Value, key: &str) -> Vec<Real> {
    v[key]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// Simulates a pass along x through y = 0 at the case's feed and compares the column at the middle
/// with SciPy's profile; returns the worst difference over the peak.
fn compare_pass(case: &Value, tool: &Tool) -> Real {
    let ys = nums(case, "y");
    let want = nums(case, "depth");
    let h = num(case, "spacing");
    let (y0, y1) = (ys[0], ys[ys.len() - 1]);
    let grid = PlaneGrid::new([0.0, 40.0 * h], [y0, y1], h).unwrap();
    assert_eq!(grid.ny(), ys.len());
    let r = tool.support_radius();
    let traj = line(
        -2.0 * r,
        40.0 * h + 2.0 * r,
        0.0,
        num(case, "feed"),
        7.3 * h,
    );
    let map = simulate_plane(&grid, tool, &traj, &SimOptions::default()).unwrap();
    let got = column(&map, 20.0 * h);
    let peak = want.iter().cloned().fold(0.0, Real::max);
    got.iter()
        .zip(&want)
        .map(|((_, g), w)| (g - w).abs() / peak)
        .fold(0.0, Real::max)
}

#[test]
fn single_passes_match_scipy_quadrature() {
    let r = reference();
    let g = &r["gaussian_pass"];
    let tool = Tool::new(
        Footprint::Gaussian {
            sigma: num(g, "sigma"),
            peak_rate: num(g, "peak_rate"),
            cutoff_sigma: num(g, "cutoff_sigma"),
        },
        RelativeSpeed::Feed,
        None,
    )
    .unwrap();
    // The midpoint sum over sub-steps of h / 2 of a rate that jumps by exp(-8) of the peak at the
    // cut-off: about exp(-8) (h / 2) / (sqrt(2 pi) sigma) = 7e-6 of the peak at worst.
    let e = compare_pass(g, &tool);
    eprintln!("gaussian pass: {e:.2e} of the peak");
    assert!(e < 2e-5, "gaussian: {e:.2e} of the peak");
    let h = &r["hertz_pass"];
    let tool = Tool::new(
        Footprint::Hertz {
            contact_radius: num(h, "contact_radius"),
            peak_pressure: num(h, "peak_pressure"),
        },
        RelativeSpeed::Fixed(num(h, "speed")),
        Some(num(h, "preston")),
    )
    .unwrap();
    let e = compare_pass(h, &tool);
    eprintln!("hertz pass: {e:.2e} of the peak");
    assert!(e < 2e-3, "hertz: {e:.2e} of the peak");
    let s = &r["spindle_pass"];
    let tool = Tool::new(
        Footprint::Flat {
            radius: num(s, "radius"),
            pressure: num(s, "pressure"),
        },
        RelativeSpeed::Spindle(num(s, "spindle_rpm") * std::f64::consts::TAU / 60.0),
        Some(num(s, "preston")),
    )
    .unwrap();
    let e = compare_pass(s, &tool);
    eprintln!("spindle pass: {e:.2e} of the peak");
    // A disc has a sharp edge: the midpoint sum over sub-steps of h / 2 misses up to half a step of
    // full rate at each end of a chord, about (h / 2) / (2 R) = 0.6 % of the peak per end.
    assert!(e < 2e-2, "spindle: {e:.2e} of the peak");
}

#[test]
fn raster_matches_scipy_quadrature() {
    let c = &reference()["raster"];
    let (sigma, d) = (num(c, "sigma"), num(c, "line_spacing"));
    let tool = Tool::new(
        Footprint::Gaussian {
            sigma,
            peak_rate: num(c, "peak_rate"),
            cutoff_sigma: num(c, "cutoff_sigma"),
        },
        RelativeSpeed::Feed,
        None,
    )
    .unwrap();
    let ys = nums(c, "y");
    let want = nums(c, "depth");
    let grid = PlaneGrid::new([0.0, 0.03], [ys[0], ys[ys.len() - 1]], num(c, "spacing")).unwrap();
    let traj = raster(
        [-0.01, 0.04],
        num(c, "first_line_y"),
        c["lines"].as_u64().unwrap() as usize,
        d,
        num(c, "feed"),
        5e-4,
    );
    let map = simulate_plane(&grid, &tool, &traj, &SimOptions::default()).unwrap();
    let mean = want.iter().sum::<Real>() / want.len() as Real;
    for x in [0.005, 0.015, 0.025] {
        let worst = column(&map, x)
            .iter()
            .zip(&want)
            .map(|((_, g), w)| (g - w).abs() / mean)
            .fold(0.0, Real::max);
        // The joins between passes run along x = -10 and 40 mm, outside the grid's footprint reach.
        eprintln!("raster at x = {x}: {worst:.2e} of the mean");
        assert!(worst < 5e-6, "x = {x}: {worst:.2e} of the mean");
    }
}

#[test]
fn bounded_least_squares_matches_scipy_bvls() {
    use burnish::process::lsq::{DenseMap, LsqOptions, solve_box_lsq};
    for (i, c) in reference()["lsq"].as_array().unwrap().iter().enumerate() {
        let (m, n) = (
            c["rows"].as_u64().unwrap() as usize,
            c["cols"].as_u64().unwrap() as usize,
        );
        let mut a = DenseMap {
            a: nums(c, "a"),
            rows: m,
            cols: n,
        };
        let (lo, hi) = (nums(c, "lo"), nums(c, "hi"));
        let mut x = vec![0.0; n];
        let options = LsqOptions {
            smoothness: num(c, "smoothness"),
            max_iterations: 20_000,
            tolerance: 0.0,
        };
        let report = solve_box_lsq(&mut a, &nums(c, "b"), &lo, &hi, &mut x, &options).unwrap();
        let want = nums(c, "x");
        let dx = x
            .iter()
            .zip(&want)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, Real::max);
        let obj = num(c, "objective");
        assert!(
            (report.objective - obj).abs() <= 1e-10 * obj,
            "case {i}: objective {} against {obj}",
            report.objective
        );
        assert!(
            dx < 1e-6,
            "case {i}: x differs by {dx:.2e} ({} iterations)",
            report.iterations
        );
        assert!(
            x.iter()
                .zip(&lo)
                .zip(&hi)
                .all(|((x, l), h)| x >= l && x <= h)
        );
    }
}

#[test]
fn a_footprint_wider_than_the_grid_by_any_factor_is_simulated() {
    // sigma 1e17 m: the scratch row's length saturated to usize::MAX and `+ 3` wrapped it to 2, so
    // the sub-step indexing panicked. Now the row is capped at the grid and the removal is the
    // footprint's flat top: the same everywhere on the grid.
    let grid = small_grid();
    let traj = line(0.0, 0.012, 0.005, 0.01, 1e-4);
    for sigma in [1e3, 1e17, 1e200] {
        let tool = Tool::gaussian(sigma, 1e-6).unwrap();
        let map = simulate_plane(&grid, &tool, &traj, &SimOptions::default()).unwrap();
        let (lo, hi) = map
            .depth
            .iter()
            .fold((Real::MAX, Real::MIN), |(a, b), &d| (a.min(d), b.max(d)));
        assert!(lo.is_finite() && hi.is_finite(), "sigma {sigma}");
        assert!(
            hi - lo <= 1e-9 * hi.abs().max(1e-300),
            "sigma {sigma}: {lo} to {hi}"
        );
    }
}

#[test]
fn a_point_sweep_too_fine_to_finish_is_refused_before_any_work() {
    // resolution 1e-300 m: the sub-step count saturated and the sweep ran on for ever (CLI and
    // Python `removal`, `plan` with [process] on a mesh).
    let grid = small_grid();
    let pts: Vec<[Real; 3]> = (0..grid.len())
        .map(|k| [grid.x(k % grid.nx()), grid.y(k / grid.nx()), 0.0])
        .collect();
    let surface = PointSurface::new(pts, vec![[0.0, 0.0, 1.0]; grid.len()], None).unwrap();
    let traj = segment([0.0, 0.005, 0.0], [0.012, 0.005, 0.0], 2.0, 3, None);
    let opts = SimOptions::default();
    for res in [1e-300, 1e-9] {
        let t0 = std::time::Instant::now();
        let e = simulate_points(&surface, &gaussian_tool(), &traj, res, &opts).unwrap_err();
        let m = e.to_string();
        assert!(
            m.contains("resolution_mm") && m.contains("sub-steps") && m.contains("20000000"),
            "{m}"
        );
        assert!(t0.elapsed().as_secs_f64() < 1.0);
    }
    // 12 mm at 1e-5 m: 2400 sub-steps, well within the bound.
    assert!(simulate_points(&surface, &gaussian_tool(), &traj, 1e-5, &opts).is_ok());
}

fn gaussian_tool() -> Tool {
    Tool::gaussian(1e-3, 1e-6).unwrap()
}

fn small_grid() -> PlaneGrid {
    PlaneGrid::new([0.0, 0.012], [0.0, 0.01], 1e-4).unwrap()
}

/// A straight move from `a` to `b` [m] over `duration` [s] with `samples` samples and an axis.
fn segment(
    a: [Real; 3],
    b: [Real; 3],
    duration: Real,
    samples: usize,
    axis: Option<[Real; 3]>,
) -> TcpTrajectory {
    let t: Vec<Real> = (0..samples)
        .map(|k| duration * k as Real / (samples - 1) as Real)
        .collect();
    let p: Vec<[Real; 3]> = (0..samples)
        .map(|k| {
            let f = k as Real / (samples - 1) as Real;
            std::array::from_fn(|d| a[d] + f * (b[d] - a[d]))
        })
        .collect();
    TcpTrajectory::new(t, p, axis.map(|a| vec![a; samples])).unwrap()
}

fn max_abs_diff(a: &[Real], b: &[Real]) -> Real {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, Real::max)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// The Gaussian's removal is linear in time: slowing the whole motion by c removes c times as much.
    #[test]
    fn removal_scales_with_time(c in 0.1f64..10.0, x0 in 0.0f64..0.012, y0 in 0.0f64..0.01,
                                x1 in 0.0f64..0.012, y1 in 0.0f64..0.01) {
        let grid = small_grid();
        let tool = gaussian_tool();
        let a = simulate_plane(&grid, &tool, &segment([x0, y0, 0.0], [x1, y1, 0.0], 1.0, 5, None), &SimOptions::default()).unwrap();
        let b = simulate_plane(&grid, &tool, &segment([x0, y0, 0.0], [x1, y1, 0.0], c, 5, None), &SimOptions::default()).unwrap();
        let peak = a.depth.iter().cloned().fold(0.0, Real::max);
        let scaled: Vec<Real> = a.depth.iter().map(|d| c * d).collect();
        prop_assert!(max_abs_diff(&scaled, &b.depth) <= 1e-12 * c * peak);
    }

    /// The depth does not depend on how finely the executed motion is sampled (the sub-steps do the
    /// integration), nor on tilting the tool about its contact point, nor, for a point surface made of
    /// the grid's points, on the surface type.
    #[test]
    fn removal_is_invariant_to_sampling_tilt_and_surface(x0 in 0.0f64..0.012, y0 in 0.0f64..0.01,
            x1 in 0.0f64..0.012, y1 in 0.0f64..0.01, samples in 3usize..40,
            tilt in 0.0f64..0.8, azimuth in 0.0f64..6.3) {
        let grid = small_grid();
        let tool = gaussian_tool();
        let opts = SimOptions::default();
        let (a, b) = ([x0, y0, 0.0], [x1, y1, 0.0]);
        let coarse = simulate_plane(&grid, &tool, &segment(a, b, 2.0, 2, None), &opts).unwrap();
        let fine = simulate_plane(&grid, &tool, &segment(a, b, 2.0, samples, None), &opts).unwrap();
        let peak = coarse.depth.iter().cloned().fold(0.0, Real::max).max(1e-30);
        prop_assert!(max_abs_diff(&coarse.depth, &fine.depth) <= 2e-3 * peak,
            "sampling: {:.2e}", max_abs_diff(&coarse.depth, &fine.depth) / peak);
        // The TCP 3 mm up the tilted axis from the same contact point.
        let axis = [tilt.sin() * azimuth.cos(), tilt.sin() * azimuth.sin(), -tilt.cos()];
        let lift = |p: [Real; 3]| std::array::from_fn(|d| p[d] - 3e-3 * axis[d]);
        let tilted_opts = SimOptions { contact_gap: 4e-3 };
        let tilted = simulate_plane(&grid, &tool, &segment(lift(a), lift(b), 2.0, 2, Some(axis)), &tilted_opts).unwrap();
        prop_assert!(max_abs_diff(&coarse.depth, &tilted.depth) <= 1e-9 * peak);
        // Lifted beyond the contact gap: no removal at all.
        let off = simulate_plane(&grid, &tool, &segment(lift(a), lift(b), 2.0, 2, Some(axis)), &opts).unwrap();
        prop_assert!(off.depth.iter().all(|&d| d == 0.0));
        // The grid's points as a point surface.
        let pts: Vec<[Real; 3]> = (0..grid.len()).map(|k| [grid.x(k % grid.nx()), grid.y(k / grid.nx()), 0.0]).collect();
        let surface = PointSurface::new(pts, vec![[0.0, 0.0, 1.0]; grid.len()], None).unwrap();
        let on_points = simulate_points(&surface, &tool, &segment(a, b, 2.0, 2, None), grid.spacing(), &opts).unwrap();
        prop_assert!(max_abs_diff(&coarse.depth, &on_points) <= 1e-9 * peak);
    }
}

#[test]
fn plane_removal_does_not_depend_on_the_thread_count() {
    let grid = PlaneGrid::new([0.0, 0.03], [0.0, 0.03], 1e-4).unwrap();
    let tool = gaussian_tool();
    let traj = raster([-0.005, 0.035], -0.002, 18, 2e-3, 0.02, 3e-4);
    let many = simulate_plane(&grid, &tool, &traj, &SimOptions::default()).unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let one = pool.install(|| simulate_plane(&grid, &tool, &traj, &SimOptions::default()).unwrap());
    // Bit for bit (not assert_eq!, whose message would print a million numbers).
    assert!(
        many.depth == one.depth,
        "{:.3e}",
        max_abs_diff(&many.depth, &one.depth)
    );
}

#[test]
fn passes_along_x_sum_the_same_with_and_without_shared_row_factors() {
    // A pass at constant y (off the grid rows, so no row sits on the cut-off) takes the shared-row
    // path; a jitter of 1e-12 m in y (a 3e-9 change of the depth) makes every sub-step its own run.
    let grid = small_grid();
    let tool = gaussian_tool();
    let n = 200;
    let t: Vec<Real> = (0..n).map(|k| k as Real * 0.01).collect();
    let straight: Vec<[Real; 3]> = (0..n)
        .map(|k| [-0.002 + k as Real * 8e-5, 0.00503, 0.0])
        .collect();
    let jitter: Vec<[Real; 3]> = straight
        .iter()
        .enumerate()
        .map(|(k, p)| {
            [
                p[0],
                p[1] + if k.is_multiple_of(2) { 1e-12 } else { -1e-12 },
                0.0,
            ]
        })
        .collect();
    let a = simulate_plane(
        &grid,
        &tool,
        &TcpTrajectory::new(t.clone(), straight, None).unwrap(),
        &SimOptions::default(),
    )
    .unwrap();
    let b = simulate_plane(
        &grid,
        &tool,
        &TcpTrajectory::new(t, jitter, None).unwrap(),
        &SimOptions::default(),
    )
    .unwrap();
    let peak = a.depth.iter().cloned().fold(0.0, Real::max);
    assert!(
        max_abs_diff(&a.depth, &b.depth) < 1e-8 * peak,
        "{:.2e}",
        max_abs_diff(&a.depth, &b.depth) / peak
    );
}

#[test]
fn point_surface_metrics_match_the_plane_grid() {
    // The grid's points as a point surface with unit areas: the same region rule, apart from the grid's
    // edge (a point cloud does not know its boundary), so compare over the plane's region.
    let grid = PlaneGrid::new([0.0, 0.03], [0.0, 0.02], 2e-4).unwrap();
    let tool = gaussian_tool();
    let traj = raster([0.005, 0.025], 0.005, 6, 2e-3, 0.02, 5e-4);
    let map = simulate_plane(&grid, &tool, &traj, &SimOptions::default()).unwrap();
    let pts: Vec<[Real; 3]> = (0..grid.len())
        .map(|k| [grid.x(k % grid.nx()), grid.y(k / grid.nx()), 0.0])
        .collect();
    let surface = PointSurface::new(pts, vec![[0.0, 0.0, 1.0]; grid.len()], None).unwrap();
    // A radius off the lattice distances (2 mm is 10 grid spacings), where rounding would decide.
    let r = 1.015 * tool.tool_radius();
    let region = burnish::process::plane_region(&map, r);
    let on_plane = uniformity_plane(&map, r, Region::Mask(&region), None);
    let on_points =
        burnish::process::uniformity_points(&surface, &map.depth, r, Region::Mask(&region));
    assert_eq!(on_plane.region_points, on_points.region_points);
    assert!((on_plane.mean - on_points.mean).abs() < 1e-12 * on_plane.mean);
    assert!((on_plane.rms - on_points.rms).abs() < 1e-9 * on_plane.mean);
    assert_eq!(on_plane.pv, on_points.pv);
    // The points' own region (covered minus the tool radius, by the spatial hash) is the plane's, as
    // the raster stays a tool radius inside the grid's edge.
    let own = burnish::process::uniformity_points(&surface, &map.depth, r, Region::Covered);
    assert_eq!(own.region_points, on_plane.region_points);
    assert!(on_plane.region_points > 1000);
    assert!((own.coverage - on_plane.coverage).abs() < 1e-15);
}

#[test]
fn a_uniform_target_is_met_in_depth_and_flattened_at_the_edges() {
    // 5 um everywhere on a 40 x 30 mm plate: a constant feed leaves the edge fall-off, the schedule
    // slows down there; the mean is matched (no free constant for a uniform depth).
    let sigma = 2e-3;
    let tool = Tool::gaussian(sigma, 20e-6).unwrap();
    let grid = PlaneGrid::new([0.0, 0.04], [0.0, 0.03], 4e-4).unwrap();
    let raster = raster_2mm(&grid);
    let bounds = [0.005, 0.2];
    let s = schedule_feed(
        &grid,
        &tool,
        &raster.points,
        Target::Uniform(5e-6),
        &ScheduleOptions::new(bounds),
    )
    .unwrap();
    assert!(
        s.rms_after[0] < 0.35 * s.rms_before,
        "{} vs {}",
        s.rms_after[0],
        s.rms_before
    );
    assert_eq!(s.offset, 0.0);
    let u = uniformity_plane(&s.depth, tool.tool_radius(), Region::Mask(&s.region), None);
    assert!((u.mean - 5e-6).abs() < 0.02 * 5e-6, "mean {}", u.mean);
    assert!(
        s.feed
            .iter()
            .all(|f| *f >= bounds[0] * (1.0 - 1e-12) && *f <= bounds[1] * (1.0 + 1e-12))
    );
    // Slower at the plate's edge than in its middle.
    let mid = s.feed[raster.pass_starts[7] + 20];
    let edge = s.feed[raster.pass_starts[0] + 20];
    assert!(edge < mid, "edge {edge} middle {mid}");
}

#[test]
fn huge_or_tiny_process_values_are_refused_by_their_keys() {
    use burnish::process::config::{ProcessSection, ToolSpec};
    // Each of these was accepted and gave nonsense with exit 0 (a 1x1 grid with coverage 1, a
    // removal of 1e299 um, all depths 0).
    let gauss = |sigma: Real, rate: Real| ToolSpec {
        footprint: "gaussian".into(),
        sigma_mm: Some(sigma),
        peak_rate_um_s: Some(rate),
        ..ToolSpec::default()
    };
    for (spec, key, says) in [
        (gauss(1e300, 1.0), "sigma_mm", "1e300 mm is beyond 10000 mm"),
        (
            gauss(1e-300, 1.0),
            "sigma_mm",
            "1e-300 mm is below 0.001 mm",
        ),
        (gauss(2.0, 1e300), "peak_rate_um_s", "1e300 um/s is beyond"),
        (
            ToolSpec {
                footprint: "flat".into(),
                radius_mm: Some(5.0),
                force_n: Some(1e300),
                ..ToolSpec::default()
            },
            "force_n",
            "1e300 N is beyond",
        ),
    ] {
        let err = spec.tool().unwrap_err().to_string();
        assert!(err.contains(key) && err.contains(says), "{err}");
    }
    assert!(gauss(2.0, 1.0).tool().is_ok());

    let mut p = ProcessSection {
        footprint: "gaussian".into(),
        sigma_mm: Some(2.0),
        peak_rate_um_s: Some(1.0),
        target: Some("uniform".into()),
        depth_um: Some(1e300),
        ..ProcessSection::default()
    };
    let err = p.schedule_target().unwrap_err().to_string();
    assert!(
        err.contains("process.depth_um") && err.contains("1e300 um"),
        "{err}"
    );
    p.depth_um = Some(0.3);
    assert!(p.schedule_target().unwrap().is_some());
    p.resolution_mm = Some(1e300);
    let err = p.resolution().unwrap_err().to_string();
    assert!(
        err.contains("process.resolution_mm") && err.contains("1e300 mm"),
        "{err}"
    );
    p.feed_mm_s = Some([4.0, 1e300]);
    let err = p.feed_bounds([1e-3, 1e-2]).unwrap_err().to_string();
    assert!(
        err.contains("feed_mm_s") && err.contains("1e300 mm/s"),
        "{err}"
    );

    // The trajectory and points of a request, by sample and coordinate.
    let err = TcpTrajectory::new(vec![0.0, 1e300], vec![[0.0; 3]; 2], None)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("trajectory.t_s[1]") && err.contains("1e300 s"),
        "{err}"
    );
    let err = TcpTrajectory::new(vec![0.0, 1.0], vec![[0.0; 3], [1e297, 0.0, 0.0]], None)
        .unwrap_err()
        .to_string();
    assert!(err.contains("trajectory.xyz_mm[1][0]"), "{err}");
    let err = PointSurface::new(vec![[0.0, 0.0, -1e10]], vec![[0.0, 0.0, 1.0]], None)
        .unwrap_err()
        .to_string();
    assert!(err.contains("surface.xyz_mm[0][2]"), "{err}");
}
