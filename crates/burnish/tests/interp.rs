//! Joint interpolation: the B-spline against SciPy's `make_interp_spline` (tests/data/bspline_scipy.json,
//! written by tools/refgen/bspline_scipy.py), identities every interpolant must satisfy (nodes, end
//! conditions, finite differences, continuity orders), closed forms, and every bad-input error.
//!
//! `cargo test --release -p burnish --test interp -- --nocapture` prints the worst errors against SciPy.
//! The property tests run `PROPTEST_CASES` cases each (default below; raise it for a long campaign).

use burnish::interp::{
    BSpline, BandWorkspace, DEFAULT_BLEND_FRACTION, Interpolant, JointTrajectory, Linear, Lspb,
    PiecewiseQuintic,
};
use burnish::{Error, Real, Trajectory};
use proptest::prelude::*;
use serde_json::Value;

/// Agreement with SciPy, relative to the largest magnitude of the same quantity (per case, channel
/// and derivative order) [-].
const SCIPY_REL_TOL: Real = 1e-9;
/// Distance from the exact spline, relative to the evaluation scale `max_x sum_j |c_j| |B_j^(d)(x)|`
/// of each derivative order: what rounding the coefficients and the sum can cause (SciPy: <= 1.4e-15) [-].
const EVAL_SCALE_TOL: Real = 1e-14;
/// Interpolation and end conditions, relative to the scale of the data [-].
const CONDITION_REL_TOL: Real = 1e-9;
/// Finite differences against analytic derivatives, relative to the magnitudes involved [-].
const FD_REL_TOL: Real = 1e-6;
/// Continuity of a derivative across a knot, relative to the magnitudes summed in its left limit [-].
const CONTINUITY_REL_TOL: Real = 1e-8;
/// A derivative counts as jumping when the jump exceeds this fraction of its magnitude [-].
const JUMP_REL_MIN: Real = 1e-6;

const DEFAULT_CASES: u32 = 128;

fn cases() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(DEFAULT_CASES)
}

// ---------------------------------------------------------------------------------------------------
// SciPy reference.

fn data() -> Value {
    serde_json::from_str(include_str!("data/bspline_scipy.json")).expect("reference data parses")
}

/// Flattens nested JSON arrays of numbers, row-major.
fn flat(v: &Value) -> Vec<Real> {
    match v {
        Value::Array(a) => a.iter().flat_map(flat).collect(),
        Value::Number(n) => vec![n.as_f64().expect("a number")],
        other => panic!("not a number array: {other}"),
    }
}

/// Exact f64 values from their IEEE-754 bit patterns (serde_json may misround decimals by an ulp).
fn bits(v: &Value) -> Vec<Real> {
    v.as_array()
        .expect("an array of bit patterns")
        .iter()
        .map(|b| Real::from_bits(b.as_u64().expect("a u64")))
        .collect()
}

/// Largest |a - b| / scale_c over the columns of `dim`-wide row-major blocks, where scale_c is the
/// largest magnitude of column c of `scale_of`.
fn column_rel_error(ours: &[Real], reference: &[Real], scale_of: &[Real], dim: usize) -> Real {
    assert_eq!(ours.len(), reference.len());
    let mut worst: Real = 0.0;
    for c in 0..dim {
        let scale = scale_of
            .iter()
            .skip(c)
            .step_by(dim)
            .fold(0.0, |m: Real, v| m.max(v.abs()));
        let scale = if scale > 0.0 { scale } else { 1.0 };
        for (a, b) in ours
            .iter()
            .skip(c)
            .step_by(dim)
            .zip(reference.iter().skip(c).step_by(dim))
        {
            worst = worst.max((a - b).abs() / scale);
        }
    }
    worst
}

/// Worst errors of one derivative order of one case, relative to the order's magnitude per channel.
#[derive(Default, Clone, Copy)]
struct OrderErrors {
    /// Burnish against SciPy.
    vs_scipy: Real,
    /// Burnish against the 40-digit spline.
    ours: Real,
    /// SciPy against the 40-digit spline.
    scipy: Real,
    /// Burnish against the 40-digit spline, relative to the evaluation scale.
    ours_scaled: Real,
    /// SciPy against the 40-digit spline, relative to the evaluation scale.
    scipy_scaled: Real,
}

/// Knots, coefficients, values and derivatives 0..=k against `make_interp_spline` and against the
/// same spline in 40-digit arithmetic (mpmath), through `eval`, `eval_upto` and `eval_sorted`.
///
/// Two assertions per derivative order:
/// 1. Wherever SciPy is itself within `SCIPY_REL_TOL / 10` of the exact spline, Burnish matches SciPy
///    to `SCIPY_REL_TOL`, relative to the magnitude of the derivative.
/// 2. Everywhere, Burnish is within `EVAL_SCALE_TOL` of the exact spline relative to the evaluation
///    scale `sum_j |c_j| |B_j^(d)|`. High derivatives of a smooth spline are ill-conditioned in its
///    coefficients (a k-th derivative is a k-th difference of coefficients of size ~1 divided by h^k,
///    and it may be ~1e-4): both libraries are then off by up to ~2e-7 (k = 5) or ~6e-5 (k = 7)
///    relative to the derivative in the top orders, so no double-precision code matches SciPy to 1e-9
///    there; against the evaluation scale both are at rounding level.
#[test]
fn bspline_matches_scipy_make_interp_spline() {
    let doc = data();
    let mut worst_vs_scipy: Real = 0.0;
    let mut worst_vs_scipy_reliable: Real = 0.0;
    println!("error of each derivative order 0..=k, relative to its magnitude per channel:");
    println!("  burnish-scipy / burnish-exact / scipy-exact (exact = 40-digit mpmath),");
    println!(
        "  then burnish-exact / scipy-exact relative to the evaluation scale sum |c_j| |B_j^(d)|"
    );
    for case in doc["cases"].as_array().unwrap() {
        let name = case["name"].as_str().unwrap();
        let k = case["degree"].as_u64().unwrap() as usize;
        let dim = case["dim"].as_u64().unwrap() as usize;
        let t = bits(&case["t_bits"]);
        let y = bits(&case["y_bits"]);
        let start = bits(&case["start_bits"]);
        let end = bits(&case["end_bits"]);
        let spline = BSpline::interpolate(&t, &y, dim, k, &start, &end)
            .unwrap_or_else(|e| panic!("{name}: {e}"));

        // Knots are copies of the node times: identical, not just close.
        assert_eq!(
            spline.knots(),
            &bits(&case["knots_bits"])[..],
            "{name}: knots"
        );
        let coefs = flat(&case["coefficients"]);
        assert_eq!(
            spline.coefficients().len(),
            coefs.len(),
            "{name}: control points"
        );
        let e_coef = column_rel_error(spline.coefficients(), &coefs, &coefs, dim);
        assert!(
            e_coef <= SCIPY_REL_TOL,
            "{name}: coefficients differ from SciPy by {e_coef:e}"
        );
        worst_vs_scipy = worst_vs_scipy.max(e_coef);
        worst_vs_scipy_reliable = worst_vs_scipy_reliable.max(e_coef);

        let times = bits(&case["eval_times_bits"]);
        let derivs = case["derivatives"].as_array().unwrap();
        let exact = case["exact_derivatives"].as_array().unwrap();
        let eval_scale = case["evaluation_scale"].as_array().unwrap();
        assert_eq!(derivs.len(), k + 1);
        let mut errors = vec![OrderErrors::default(); k + 1];
        let mut all = vec![0.0; (k + 2) * dim];
        for d in 0..=k {
            let scipy = flat(&derivs[d]);
            let exact = flat(&exact[d]);
            let mut single = vec![0.0; times.len() * dim];
            let mut upto = vec![0.0; times.len() * dim];
            for (i, &x) in times.iter().enumerate() {
                spline.eval(x, d, &mut single[i * dim..(i + 1) * dim]);
                spline.eval_upto(x, k + 1, &mut all);
                upto[i * dim..(i + 1) * dim].copy_from_slice(&all[d * dim..(d + 1) * dim]);
                // Orders above k are zero.
                assert!(all[(k + 1) * dim..].iter().all(|&v| v == 0.0));
            }
            let mut sorted = vec![0.0; times.len() * dim];
            spline.eval_sorted(&times, d, &mut sorted);
            let scale = flat(&eval_scale[d]);
            let e = &mut errors[d];
            e.scipy = column_rel_error(&scipy, &exact, &exact, dim);
            e.scipy_scaled = column_rel_error(&scipy, &exact, &scale, dim);
            for ours in [&single, &upto, &sorted] {
                e.vs_scipy = e.vs_scipy.max(column_rel_error(ours, &scipy, &exact, dim));
                e.ours = e.ours.max(column_rel_error(ours, &exact, &exact, dim));
                e.ours_scaled = e
                    .ours_scaled
                    .max(column_rel_error(ours, &exact, &scale, dim));
            }
        }
        println!(
            "{name:<22} k {k} nodes {:>4}  coefficients {e_coef:.1e}",
            t.len()
        );
        for (d, e) in errors.iter().enumerate() {
            println!(
                "    order {d}: {:.1e} / {:.1e} / {:.1e}    scaled {:.1e} / {:.1e}",
                e.vs_scipy, e.ours, e.scipy, e.ours_scaled, e.scipy_scaled
            );
            if e.scipy <= 0.1 * SCIPY_REL_TOL {
                assert!(
                    e.vs_scipy <= SCIPY_REL_TOL,
                    "{name}: order {d} differs from SciPy by {:e}",
                    e.vs_scipy
                );
                worst_vs_scipy_reliable = worst_vs_scipy_reliable.max(e.vs_scipy);
            }
            assert!(
                e.ours_scaled <= EVAL_SCALE_TOL,
                "{name}: order {d} is {:e} (of its evaluation scale) from the exact spline",
                e.ours_scaled
            );
            worst_vs_scipy = worst_vs_scipy.max(e.vs_scipy);
        }
    }
    println!(
        "worst against SciPy: {worst_vs_scipy_reliable:.2e} where SciPy is accurate to 1e-10, \
         {worst_vs_scipy:.2e} overall"
    );
}

// ---------------------------------------------------------------------------------------------------
// Generators.

/// Random nodes: times with steps in [0.05, 2] s, `dim` channels of values in [-3, 3] rad.
fn nodes(max_nodes: usize) -> impl Strategy<Value = (Vec<Real>, Vec<Real>, usize)> {
    (2..=max_nodes, 1usize..=4, -5.0f64..5.0).prop_flat_map(|(n, dim, t0)| {
        (
            prop::collection::vec(0.05f64..2.0, n - 1),
            prop::collection::vec(-3.0f64..3.0, n * dim),
            Just(dim),
            Just(t0),
        )
            .prop_map(|(steps, y, dim, t0)| {
                let mut t = vec![t0];
                for s in steps {
                    let last = *t.last().unwrap();
                    t.push(last + s);
                }
                (t, y, dim)
            })
    })
}

/// Nodes plus a degree and random end derivatives for it.
fn spline_input()
-> impl Strategy<Value = (Vec<Real>, Vec<Real>, usize, usize, Vec<Real>, Vec<Real>)> {
    (nodes(30), prop::sample::select(vec![3usize, 5, 7])).prop_flat_map(|((t, y, dim), k)| {
        let r = (k - 1) / 2;
        (
            Just(t),
            Just(y),
            Just(dim),
            Just(k),
            prop::collection::vec(-4.0f64..4.0, r * dim),
            prop::collection::vec(-4.0f64..4.0, r * dim),
        )
    })
}

fn max_abs(xs: &[Real]) -> Real {
    xs.iter().fold(0.0, |m: Real, v| m.max(v.abs()))
}

fn factorial(n: usize) -> Real {
    (1..=n).map(|i| i as Real).product()
}

/// Left limit at `tr` of derivative `d` of the polynomial piece that contains `x` (< tr): the Taylor
/// expansion of a degree-`deg` piece is exact. Returns (limit, sum of the magnitudes of its terms).
fn left_limit(f: &dyn Interpolant, x: Real, tr: Real, d: usize, deg: usize) -> Vec<(Real, Real)> {
    let dim = f.dim();
    let mut all = vec![0.0; (deg + 1) * dim];
    f.eval_upto(x, deg, &mut all);
    let delta = tr - x;
    (0..dim)
        .map(|c| {
            let mut sum = 0.0;
            let mut mag = 0.0;
            for j in 0..=(deg - d.min(deg)) {
                let term = all[(d + j) * dim + c] * delta.powi(j as i32) / factorial(j);
                sum += term;
                mag += term.abs();
            }
            (sum, mag)
        })
        .collect()
}

// ---------------------------------------------------------------------------------------------------
// B-spline properties.

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases()))]

    #[test]
    fn bspline_meets_its_nodes_and_end_conditions((t, y, dim, k, start, end) in spline_input()) {
        let s = BSpline::interpolate(&t, &y, dim, k, &start, &end).unwrap();
        let n = t.len() - 1;
        let r = (k - 1) / 2;
        prop_assert_eq!(s.control_points(), n + k);
        prop_assert_eq!(s.knots().len(), n + 2 * k + 1);
        let scale = 1.0 + max_abs(&y) + max_abs(&start) + max_abs(&end);
        let mut out = vec![0.0; dim];
        for i in 0..=n {
            s.eval(t[i], 0, &mut out);
            for c in 0..dim {
                prop_assert!((out[c] - y[i * dim + c]).abs() <= CONDITION_REL_TOL * scale,
                    "node {} channel {}: {} vs {}", i, c, out[c], y[i * dim + c]);
            }
        }
        let hmin = t.windows(2).map(|w| w[1] - w[0]).fold(Real::INFINITY, Real::min);
        for d in 1..=r {
            // A d-th derivative is of the order of the data over hmin^d.
            let scale_d = scale / hmin.powi(d as i32);
            for (x, want) in [(t[0], &start), (t[n], &end)] {
                s.eval(x, d, &mut out);
                for c in 0..dim {
                    let w = want[(d - 1) * dim + c];
                    prop_assert!((out[c] - w).abs() <= CONDITION_REL_TOL * scale_d,
                        "order {} at {}: {} vs {}", d, x, out[c], w);
                }
            }
        }
    }

    #[test]
    fn refit_gives_the_spline_interpolate_gives(
        first in spline_input(),
        second in nodes(40),
        ends in prop::collection::vec(-4.0f64..4.0, 2 * 3 * 4),
    ) {
        let (t, y, dim, k, start, end) = first;
        let mut ws = BandWorkspace::default();
        let mut s = BSpline::interpolate(&t, &y, dim, k, &start, &end).unwrap();
        s.refit(&mut ws, &t, &y, &start, &end).unwrap();
        prop_assert_eq!(&s, &BSpline::interpolate(&t, &y, dim, k, &start, &end).unwrap());
        // A different node count through the same storage and workspace: same degree and dim.
        let (t2, y2, dim2) = second;
        let r = (k - 1) / 2;
        let y2: Vec<Real> = (0..t2.len() * dim).map(|i| y2[i % (t2.len() * dim2)]).collect();
        let (s2, e2) = (&ends[..r * dim], &ends[r * dim..2 * r * dim]);
        s.refit(&mut ws, &t2, &y2, s2, e2).unwrap();
        prop_assert_eq!(&s, &BSpline::interpolate(&t2, &y2, dim, k, s2, e2).unwrap());
    }

    #[test]
    fn bspline_derivatives_match_finite_differences(
        (t, y, dim, k, start, end) in spline_input(),
        where_in in 0.2f64..0.8,
        seg_pick in 0usize..1000,
    ) {
        let s = BSpline::interpolate(&t, &y, dim, k, &start, &end).unwrap();
        let seg = seg_pick % (t.len() - 1);
        let len = t[seg + 1] - t[seg];
        let x = t[seg] + where_in * len;
        let h = 1e-4 * len;
        let mut all = vec![0.0; (k + 2) * dim];
        s.eval_upto(x, k + 1, &mut all);
        let (mut plus, mut minus) = (vec![0.0; dim], vec![0.0; dim]);
        for d in 0..k {
            s.eval(x + h, d, &mut plus);
            s.eval(x - h, d, &mut minus);
            for c in 0..dim {
                let fd = (plus[c] - minus[c]) / (2.0 * h);
                let exact = all[(d + 1) * dim + c];
                let mag = exact.abs() + all[d * dim + c].abs() / len
                    + all.get((d + 2) * dim + c).map_or(0.0, |v| v.abs()) * len;
                prop_assert!((fd - exact).abs() <= FD_REL_TOL * mag,
                    "order {} channel {}: fd {} vs {}", d + 1, c, fd, exact);
            }
        }
        // Above the degree everything is zero.
        prop_assert!(all[(k + 1) * dim..].iter().all(|&v| v == 0.0));
    }

    #[test]
    fn bspline_is_c_k_minus_1_and_its_k_th_derivative_jumps((t, y, dim, k, start, end) in spline_input()) {
        let s = BSpline::interpolate(&t, &y, dim, k, &start, &end).unwrap();
        let n = t.len() - 1;
        let mut right = vec![0.0; (k + 1) * dim];
        let mut jumps = 0usize;
        for i in 1..n {
            let xm = 0.5 * (t[i - 1] + t[i]);
            s.eval_upto(t[i], k, &mut right);
            for d in 0..=k {
                let left = left_limit(&s, xm, t[i], d, k);
                for c in 0..dim {
                    let (l, mag) = left[c];
                    let rv = right[d * dim + c];
                    let jump = (l - rv).abs();
                    let size = mag + rv.abs();
                    if d < k {
                        prop_assert!(jump <= CONTINUITY_REL_TOL * size,
                            "order {} at knot {} channel {}: left {} right {}", d, i, c, l, rv);
                    } else if jump > JUMP_REL_MIN * size {
                        jumps += 1;
                    }
                }
            }
        }
        // With random data the k-th derivative jumps at (almost) every interior knot.
        if n >= 2 {
            prop_assert!(jumps * 2 >= (n - 1) * dim, "only {} of {} k-th derivatives jump", jumps, (n - 1) * dim);
        }
    }

    #[test]
    fn every_evaluation_path_agrees(
        (t, y, dim, k, start, end) in spline_input(),
        raw in prop::collection::vec(-0.2f64..1.2, 1..40),
        order in 0usize..9,
    ) {
        let (t0, t1) = (t[0], t[t.len() - 1]);
        // Times in and slightly outside the range, unsorted, then sorted.
        let mut times: Vec<Real> = raw.iter().map(|u| t0 + u * (t1 - t0)).collect();
        times.extend_from_slice(&t);
        let spline = BSpline::interpolate(&t, &y, dim, k, &start, &end).unwrap();
        let n = t.len();
        let qd: Vec<Real> = y.iter().map(|v| 0.3 * v).collect();
        let qdd: Vec<Real> = y.iter().map(|v| -0.1 * v).collect();
        let quintic = PiecewiseQuintic::new(&t, &y, &qd[..n * dim], &qdd[..n * dim], dim).unwrap();
        let lspb = Lspb::new(&t, &y, dim).unwrap();
        let linear = Linear::new(&t, &y, dim).unwrap();
        let all: [&dyn Interpolant; 4] = [&spline, &quintic, &lspb, &linear];
        for f in all {
            for pass in 0..2 {
                if pass == 1 {
                    times.sort_by(|a, b| a.total_cmp(b));
                }
                let mut batch = vec![0.0; times.len() * dim];
                f.eval_sorted(&times, order, &mut batch);
                let mut one = vec![0.0; dim];
                let mut upto = vec![0.0; (order + 1) * dim];
                for (i, &x) in times.iter().enumerate() {
                    f.eval(x, order, &mut one);
                    f.eval_upto(x, order, &mut upto);
                    // Clamping: outside the range, the end value.
                    let mut clamped = vec![0.0; dim];
                    f.eval(x.clamp(t0, t1), order, &mut clamped);
                    for c in 0..dim {
                        let b = batch[i * dim + c];
                        let u = upto[order * dim + c];
                        let tol = 1e-12 * (1.0 + one[c].abs());
                        prop_assert!((b - one[c]).abs() <= tol, "sorted path differs: {} vs {}", b, one[c]);
                        prop_assert!((u - one[c]).abs() <= tol, "upto path differs: {} vs {}", u, one[c]);
                        prop_assert_eq!(one[c], clamped[c]);
                        if order > f.max_order() {
                            prop_assert_eq!(one[c], 0.0);
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn quintic_is_c2_through_the_nodes_and_its_jerk_jumps(
        (t, q, dim) in nodes(25),
        seed in prop::collection::vec(-2.0f64..2.0, 2 * 25 * 4),
    ) {
        let n = t.len();
        let qd = &seed[..n * dim];
        let qdd = &seed[n * dim..2 * n * dim];
        let p = PiecewiseQuintic::new(&t, &q, qd, qdd, dim).unwrap();
        let mut right = vec![0.0; 6 * dim];
        let mut jumps = 0;
        for i in 0..n {
            p.eval_upto(t[i], 5, &mut right);
            let want = [&q, qd, qdd];
            for (d, w) in want.iter().enumerate() {
                for c in 0..dim {
                    let scale = 1.0 + w[i * dim + c].abs();
                    prop_assert!((right[d * dim + c] - w[i * dim + c]).abs() <= CONDITION_REL_TOL * scale * 10.0,
                        "node {} order {} channel {}: {} vs {}", i, d, c, right[d * dim + c], w[i * dim + c]);
                }
            }
            if i == 0 {
                continue;
            }
            // The piece on the left meets the same q, qd, qdd.
            let xm = 0.5 * (t[i - 1] + t[i]);
            for d in 0..=3 {
                let left = left_limit(&p, xm, t[i], d, 5);
                for c in 0..dim {
                    let (l, mag) = left[c];
                    if d < 3 {
                        let w = want[d][i * dim + c];
                        prop_assert!((l - w).abs() <= CONTINUITY_REL_TOL * (mag + w.abs()),
                            "left piece at node {} order {}: {} vs {}", i, d, l, w);
                    } else if i < n - 1 && (l - right[3 * dim + c]).abs() > JUMP_REL_MIN * (mag + right[3 * dim + c].abs()) {
                        jumps += 1;
                    }
                }
            }
        }
        if n >= 3 {
            prop_assert!(jumps * 2 >= (n - 2) * dim, "only {} of {} jerks jump", jumps, (n - 2) * dim);
        }
    }

    #[test]
    fn lspb_is_c1_and_passes_within_the_documented_bound((t, q, dim) in nodes(25), frac in 0.0f64..1.5) {
        let median = Lspb::default_blend_time(&t) / DEFAULT_BLEND_FRACTION;
        let p = Lspb::with_blend_time(&t, &q, dim, frac * median).unwrap();
        let n = t.len() - 1;
        let mut out = vec![0.0; 3 * dim];
        // The ends are met exactly, with the first and last segment velocities.
        for (i, seg) in [(0, 0), (n, n - 1)] {
            p.eval_upto(t[i], 1, &mut out);
            for c in 0..dim {
                let v = (q[(seg + 1) * dim + c] - q[seg * dim + c]) / (t[seg + 1] - t[seg]);
                prop_assert!((out[c] - q[i * dim + c]).abs() <= 1e-12 * (1.0 + q[i * dim + c].abs()));
                prop_assert!((out[dim + c] - v).abs() <= 1e-9 * (1.0 + v.abs()));
            }
        }
        for i in 1..n {
            let b = p.blend_times()[i];
            prop_assert!(b <= 0.5 * (t[i] - t[i - 1]).min(t[i + 1] - t[i]) + 1e-15);
            // Near, not through, the node: by exactly |v_i - v_{i-1}| b / 8.
            p.eval(t[i], 0, &mut out[..dim]);
            for c in 0..dim {
                let bound = p.node_deviation_bound(i, c).unwrap();
                let miss = (out[c] - q[i * dim + c]).abs();
                prop_assert!(miss <= bound + 1e-12 * (1.0 + q[i * dim + c].abs()), "miss {} > bound {}", miss, bound);
                prop_assert!((miss - bound).abs() <= 1e-9 * (1.0 + bound));
            }
            if b == 0.0 {
                continue;
            }
            // C1 across both blend ends: values and velocities agree from both sides.
            for edge in [t[i] - 0.5 * b, t[i] + 0.5 * b] {
                let eps = 1e-9 * b;
                let (mut lo, mut hi) = (vec![0.0; 3 * dim], vec![0.0; 3 * dim]);
                p.eval_upto(edge - eps, 2, &mut lo);
                p.eval_upto(edge + eps, 2, &mut hi);
                for c in 0..dim {
                    let acc = lo[2 * dim + c].abs().max(hi[2 * dim + c].abs());
                    let vel = lo[dim + c].abs().max(hi[dim + c].abs());
                    prop_assert!((lo[c] - hi[c]).abs() <= 2.0 * eps * vel + 1e-12 * (1.0 + lo[c].abs()));
                    prop_assert!((lo[dim + c] - hi[dim + c]).abs() <= 2.0 * eps * acc + 1e-9 * (1.0 + vel));
                }
            }
        }
    }

    #[test]
    fn linear_passes_through_its_nodes((t, q, dim) in nodes(25)) {
        let l = Linear::new(&t, &q, dim).unwrap();
        let mut out = vec![0.0; dim];
        for i in 0..t.len() {
            l.eval(t[i], 0, &mut out);
            for c in 0..dim {
                prop_assert!((out[c] - q[i * dim + c]).abs() <= 1e-12 * (1.0 + q[i * dim + c].abs()));
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------------
// Closed forms and special cases.

#[test]
fn quintic_rest_to_rest_is_10s3_minus_15s4_plus_6s5() {
    // Unit segment, then a scaled one: q = q0 + dq (10 u^3 - 15 u^4 + 6 u^5), u = (t - t0) / h.
    for &(t0, h, q0, dq) in &[(0.0, 1.0, 0.0, 1.0), (2.0, 0.5, -1.0, 3.0)] {
        let p =
            PiecewiseQuintic::new(&[t0, t0 + h], &[q0, q0 + dq], &[0.0; 2], &[0.0; 2], 1).unwrap();
        let c = p.segment_coefficients(0, 0).unwrap();
        let expect = [
            q0,
            0.0,
            0.0,
            10.0 * dq / h.powi(3),
            -15.0 * dq / h.powi(4),
            6.0 * dq / h.powi(5),
        ];
        for j in 0..6 {
            assert!(
                (c[j] - expect[j]).abs() <= 1e-12 * expect[j].abs().max(1.0),
                "a{j}"
            );
        }
        let mut out = [0.0; 7];
        for i in 0..=20 {
            let u = i as Real / 20.0;
            p.eval_upto(t0 + u * h, 6, &mut out);
            let shape = [
                ((6.0 * u - 15.0) * u + 10.0) * u * u * u,
                ((30.0 * u - 60.0) * u + 30.0) * u * u / h,
                ((120.0 * u - 180.0) * u + 60.0) * u / (h * h),
                ((360.0 * u - 360.0) * u + 60.0) / h.powi(3),
                (720.0 * u - 360.0) / h.powi(4),
                720.0 / h.powi(5),
                0.0,
            ];
            for d in 0..7 {
                let want = if d == 0 {
                    q0 + dq * shape[0]
                } else {
                    dq * shape[d]
                };
                assert!(
                    (out[d] - want).abs() <= 1e-12 * want.abs().max(1.0),
                    "order {d} at u = {u}"
                );
            }
        }
    }
}

#[test]
fn a_two_node_quintic_b_spline_is_the_rest_to_rest_quintic() {
    // With qd = qdd = 0 at both ends, the single-segment quintic B-spline is 10u^3 - 15u^4 + 6u^5 too.
    let s = BSpline::interpolate(&[0.0, 2.0], &[1.0, 4.0], 1, 5, &[0.0, 0.0], &[0.0, 0.0]).unwrap();
    let mut out = [0.0];
    for i in 0..=10 {
        let u = i as Real / 10.0;
        s.eval(2.0 * u, 0, &mut out);
        let want = 1.0 + 3.0 * (((6.0 * u - 15.0) * u + 10.0) * u * u * u);
        assert!((out[0] - want).abs() < 1e-13, "{u}: {} vs {want}", out[0]);
    }
}

#[test]
fn a_large_fit_interpolates_every_node() {
    // 20 001 nodes, 6 channels, non-uniform spacing: linear-time fit, node residuals at rounding level.
    let n = 20_001;
    let mut t = Vec::with_capacity(n);
    let mut acc = 0.0;
    for i in 0..n {
        t.push(acc);
        acc += 1e-3 * (1.0 + 0.5 * (0.7 * i as Real).sin());
    }
    let dim = 6;
    let y: Vec<Real> = (0..n * dim)
        .map(|k| ((k % dim + 1) as Real * 0.37 * t[k / dim] + 0.5 * (k % dim) as Real).sin())
        .collect();
    let s = BSpline::interpolate(&t, &y, dim, 5, &[0.0; 12], &[0.0; 12]).unwrap();
    let mut out = vec![0.0; n * dim];
    s.eval_sorted(&t, 0, &mut out);
    let worst = out
        .iter()
        .zip(&y)
        .fold(0.0, |m: Real, (a, b)| m.max((a - b).abs()));
    assert!(worst < 1e-12, "worst node residual {worst:e}");
}

#[test]
fn uneven_spacing_still_fits_or_fails_cleanly() {
    // Steps alternating between 1 s and 1e-6 s: badly scaled but regular collocation systems.
    let mut t: Vec<Real> = vec![0.0];
    for i in 0..40 {
        let step = if i % 2 == 0 { 1.0 } else { 1e-6 };
        t.push(t[i] + step);
    }
    let y: Vec<Real> = t.iter().map(|x| x.sin()).collect();
    for k in [3, 5, 7] {
        let r = (k - 1) / 2;
        match BSpline::interpolate(&t, &y, 1, k, &vec![0.0; r], &vec![0.0; r]) {
            Ok(s) => {
                let mut out = vec![0.0; t.len()];
                s.eval_sorted(&t, 0, &mut out);
                let worst = out
                    .iter()
                    .zip(&y)
                    .fold(0.0, |m: Real, (a, b)| m.max((a - b).abs()));
                assert!(worst < 1e-6, "k {k}: worst node residual {worst:e}");
            }
            Err(e) => assert!(matches!(e, Error::InvalidInput { .. }), "k {k}: {e}"),
        }
    }
}

#[test]
fn nan_and_out_of_range_times_do_not_panic() {
    let t = [0.0, 1.0, 3.0];
    let q = [0.0, 1.0, -1.0];
    let s = BSpline::interpolate(&t, &q, 1, 5, &[0.0, 0.0], &[0.0, 0.0]).unwrap();
    let p = PiecewiseQuintic::new(&t, &q, &[0.0; 3], &[0.0; 3], 1).unwrap();
    let l = Lspb::new(&t, &q, 1).unwrap();
    let lin = Linear::new(&t, &q, 1).unwrap();
    let all: [&dyn Interpolant; 4] = [&s, &p, &l, &lin];
    for f in all {
        let mut out = [0.0; 4];
        f.eval(Real::NAN, 0, &mut out[..1]);
        assert!(out[0].is_nan());
        f.eval_sorted(
            &[Real::NAN, 0.5, Real::INFINITY, Real::NEG_INFINITY],
            0,
            &mut out,
        );
        assert!(out[0].is_nan());
        f.eval(1e300, 0, &mut out[..1]);
        assert!((out[0] + 1.0).abs() < 1e-12, "clamped to the last node");
        assert!((out[2] + 1.0).abs() < 1e-12 && out[3].abs() < 1e-12);
        assert_eq!(f.duration(), 3.0);
    }
}

#[test]
fn joint_trajectory_wraps_a_six_channel_interpolant() {
    let t = [0.0, 1.0, 2.0];
    let q: Vec<Real> = (0..18).map(|k| k as Real * 0.1).collect();
    let s = BSpline::interpolate(&t, &q, 6, 5, &[0.0; 12], &[0.0; 12]).unwrap();
    let traj = JointTrajectory::new(s.clone()).unwrap();
    let mut state = burnish::State::default();
    traj.at_time(1.0, &mut state);
    let mut out = [0.0; 24];
    s.eval_upto(1.0, 3, &mut out);
    assert_eq!(state.t, 1.0);
    assert_eq!(state.q.as_slice(), &out[..6]);
    assert_eq!(state.qddd.as_slice(), &out[18..]);
    assert_eq!(traj.duration(), 2.0);
    let small = Linear::new(&t, &[0.0, 1.0, 2.0], 1).unwrap();
    assert!(matches!(
        JointTrajectory::new(small),
        Err(Error::InvalidInput { .. })
    ));
}

// ---------------------------------------------------------------------------------------------------
// Bad input: every constructor, every precondition, the right error with the right names.

fn invalid(r: Result<impl std::fmt::Debug, Error>) -> (String, String) {
    match r {
        Err(Error::InvalidInput { what, reason }) => (what, reason),
        other => panic!("expected InvalidInput, got {other:?}"),
    }
}

#[test]
fn bad_input_is_an_invalid_input_error() {
    let t = [0.0, 1.0, 2.0];
    let y = [0.0, 1.0, 0.5];
    let z2 = [0.0; 2];
    let z3 = [0.0; 3];

    // Fewer than 2 nodes.
    for r in [
        invalid(BSpline::interpolate(&[0.0], &[1.0], 1, 5, &z2, &z2)),
        invalid(BSpline::interpolate(&[], &[], 1, 5, &z2, &z2)),
        invalid(PiecewiseQuintic::new(&[0.0], &[1.0], &[0.0], &[0.0], 1)),
        invalid(Lspb::new(&[0.0], &[1.0], 1)),
        invalid(Lspb::with_blend_time(&[0.0], &[1.0], 1, 0.1)),
        invalid(Linear::new(&[], &[], 1)),
    ] {
        assert_eq!(r.0, "t");
        assert!(r.1.contains("at least 2 nodes"), "{}", r.1);
    }

    // Times not strictly increasing: the message names the index and both values.
    let bad_t = [0.0, 1.0, 1.0];
    for r in [
        invalid(BSpline::interpolate(&bad_t, &y, 1, 5, &z2, &z2)),
        invalid(PiecewiseQuintic::new(&bad_t, &y, &z3, &z3, 1)),
        invalid(Lspb::new(&bad_t, &y, 1)),
        invalid(Linear::new(&bad_t, &y, 1)),
    ] {
        assert_eq!(r.0, "t");
        assert!(
            r.1.contains("t[2] = 1") && r.1.contains("t[1] = 1"),
            "{}",
            r.1
        );
    }
    let (_, reason) = invalid(Linear::new(&[0.0, 2.0, 1.5], &y, 1));
    assert!(
        reason.contains("t[2] = 1.5") && reason.contains("t[1] = 2"),
        "{reason}"
    );

    // Non-finite times and values: array, node and channel are named.
    let (what, reason) = invalid(BSpline::interpolate(
        &[0.0, Real::NAN, 2.0],
        &y,
        1,
        5,
        &z2,
        &z2,
    ));
    assert_eq!(what, "t");
    assert!(reason.contains("node 1"), "{reason}");
    let y2 = [0.0, 1.0, 2.0, Real::INFINITY, 4.0, 5.0];
    let (what, reason) = invalid(BSpline::interpolate(&t, &y2, 2, 3, &z2, &z2));
    assert_eq!(what, "y");
    assert!(
        reason.contains("node 1") && reason.contains("channel 1"),
        "{reason}"
    );
    let (what, reason) = invalid(BSpline::interpolate(&t, &y, 1, 5, &[0.0, Real::NAN], &z2));
    assert_eq!(what, "start");
    assert!(
        reason.contains("order 2") && reason.contains("channel 0"),
        "{reason}"
    );
    let (what, _) = invalid(BSpline::interpolate(&t, &y, 1, 5, &z2, &[Real::NAN, 0.0]));
    assert_eq!(what, "end");
    let (what, reason) = invalid(PiecewiseQuintic::new(
        &t,
        &y,
        &z3,
        &[0.0, 0.0, Real::NAN],
        1,
    ));
    assert_eq!(what, "qdd");
    assert!(reason.contains("node 2"), "{reason}");
    let (what, _) = invalid(PiecewiseQuintic::new(
        &t,
        &y,
        &[Real::NAN, 0.0, 0.0],
        &z3,
        1,
    ));
    assert_eq!(what, "qd");
    let (what, _) = invalid(Lspb::new(&t, &[0.0, Real::NAN, 0.0], 1));
    assert_eq!(what, "q");
    let (what, _) = invalid(Linear::new(&t, &[0.0, 0.0, Real::NEG_INFINITY], 1));
    assert_eq!(what, "q");

    // Shapes that disagree.
    let (what, reason) = invalid(BSpline::interpolate(&t, &y[..2], 1, 5, &z2, &z2));
    assert_eq!(what, "y");
    assert!(reason.contains("has 2 values, expected 3"), "{reason}");
    assert_eq!(
        invalid(BSpline::interpolate(&t, &y, 1, 5, &z3, &z2)).0,
        "start"
    );
    assert_eq!(
        invalid(BSpline::interpolate(&t, &y, 1, 5, &z2, &[0.0])).0,
        "end"
    );
    assert_eq!(
        invalid(BSpline::interpolate(&t, &y, 1, 3, &z2, &[0.0])).0,
        "start"
    );
    assert_eq!(invalid(BSpline::interpolate(&t, &y, 3, 5, &z2, &z2)).0, "y");
    assert_eq!(invalid(PiecewiseQuintic::new(&t, &y, &z2, &z3, 1)).0, "qd");
    assert_eq!(
        invalid(PiecewiseQuintic::new(&t, &y, &z3, &[0.0; 6], 1)).0,
        "qdd"
    );
    assert_eq!(invalid(Lspb::new(&t, &[0.0; 4], 1)).0, "q");
    assert_eq!(invalid(Linear::new(&t, &[0.0; 5], 2)).0, "q");
    for r in [
        invalid(BSpline::interpolate(&t, &[], 0, 5, &[], &[])),
        invalid(PiecewiseQuintic::new(&t, &[], &[], &[], 0)),
        invalid(Lspb::new(&t, &[], 0)),
        invalid(Linear::new(&t, &[], 0)),
    ] {
        assert_eq!(r.0, "dim");
    }

    // Unsupported degrees.
    for k in [0, 1, 2, 4, 6, 8, 9, 100] {
        let (what, reason) = invalid(BSpline::interpolate(&t, &y, 1, k, &z2, &z2));
        assert_eq!(what, "degree");
        assert!(reason.contains(&format!("got {k}")), "{reason}");
    }

    // Refit: the same checks; shape errors leave the spline as it was.
    let mut s = BSpline::interpolate(&t, &y, 1, 5, &z2, &z2).unwrap();
    let before = s.clone();
    let mut ws = BandWorkspace::default();
    assert_eq!(invalid(s.refit(&mut ws, &bad_t, &y, &z2, &z2)).0, "t");
    assert_eq!(invalid(s.refit(&mut ws, &t, &y[..2], &z2, &z2)).0, "y");
    assert_eq!(invalid(s.refit(&mut ws, &t, &y, &z3, &z2)).0, "start");
    assert_eq!(s, before);
    let (what, reason) = invalid(s.refit(&mut ws, &t, &[0.0, Real::NAN, 1.0], &z2, &z2));
    assert_eq!(what, "y");
    assert!(reason.contains("node 1"), "{reason}");

    // Blend time.
    for b in [-0.1, Real::NAN, Real::INFINITY] {
        assert_eq!(invalid(Lspb::with_blend_time(&t, &y, 1, b)).0, "blend_time");
    }
}

#[test]
fn node_gaps_and_magnitudes_beyond_the_arithmetic_are_named() {
    // t = [0..5, 1e300] failed as "pivot 0e0 in column 7", t = [0, 1e-300, ...] as "pivot inf",
    // and an end speed of 1e300 gave coefficients of 3e300.
    let y: Vec<Real> = (0..7).map(|i| (i % 2) as Real).collect();
    let zeros = [0.0, 0.0];
    let mut t: Vec<Real> = (0..7).map(Real::from).collect();
    t[6] = 1e300;
    let err = BSpline::interpolate(&t, &y, 1, 5, &zeros, &zeros)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("smallest gap") && err.contains("t[6] = 1e300"),
        "{err}"
    );
    let t: Vec<Real> = (0..7).map(|i| i as Real * 1e-300).collect();
    let err = BSpline::interpolate(&t, &y, 1, 5, &zeros, &zeros)
        .unwrap_err()
        .to_string();
    assert!(err.contains("at least 1e-20"), "{err}");
    let t: Vec<Real> = (0..7).map(Real::from).collect();
    let err = BSpline::interpolate(&t, &y, 1, 5, &[1e300, 0.0], &zeros)
        .unwrap_err()
        .to_string();
    assert!(err.contains("start") && err.contains("1e300"), "{err}");
    // A graded mesh within the bound still interpolates.
    let t: Vec<Real> = (0..7).map(|i| 10f64.powi(i)).collect();
    assert!(BSpline::interpolate(&t, &y, 1, 5, &zeros, &zeros).is_ok());
}
