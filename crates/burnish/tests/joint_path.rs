//! Joint-space paths: the cubic spline through (s, q) against SciPy's `CubicSpline` with its three end
//! conditions (tests/data/cubic_spline_scipy.json, written by tools/refgen/cubic_spline_scipy.py),
//! identities of the spline (nodes, C² continuity, end conditions, derivatives), and bad input.

use burnish::timing::joint_path::{CubicSplinePath, EndCondition, JointPath};
use burnish::{Error, Joints, Real};
use proptest::prelude::*;
use serde_json::Value;

/// Agreement with SciPy, relative to the largest magnitude of the same quantity per case, joint and
/// derivative order [-].
const SCIPY_REL_TOL: Real = 1e-11;

fn rows(v: &Value) -> Vec<Vec<Real>> {
    v.as_array()
        .expect("rows")
        .iter()
        .map(|r| {
            r.as_array()
                .expect("a row")
                .iter()
                .map(|x| x.as_f64().expect("a number"))
                .collect()
        })
        .collect()
}

fn reals(v: &Value) -> Vec<Real> {
    v.as_array()
        .expect("numbers")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

#[test]
fn cubic_spline_matches_scipy() {
    let doc: Value = serde_json::from_str(include_str!("data/cubic_spline_scipy.json")).unwrap();
    let mut worst: Real = 0.0;
    let cases = doc["cases"].as_array().unwrap();
    assert!(cases.len() >= 40);
    for c in cases {
        let name = c["name"].as_str().unwrap();
        let s = reals(&c["s"]);
        let q: Vec<Joints> = rows(&c["q"])
            .iter()
            .map(|r| Joints::from_column_slice(r))
            .collect();
        let bc: Vec<&str> = c["bc_type"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_str().unwrap())
            .collect();
        let spline = CubicSplinePath::new(
            &s,
            &q,
            EndCondition::parse("bc_type", bc[0]).unwrap(),
            EndCondition::parse("bc_type", bc[1]).unwrap(),
        )
        .unwrap();
        assert_eq!(spline.start(), s[0]);
        let x = reals(&c["x"]);
        for (order, values) in c["values"].as_array().unwrap().iter().enumerate() {
            let want = rows(values);
            for j in 0..6 {
                // The data are of order 1 (s spacing and q), so 1 floors the scale of a vanishing derivative.
                let scale = want.iter().map(|r| r[j].abs()).fold(1.0, Real::max);
                for (k, &xk) in x.iter().enumerate() {
                    let p = spline.eval(xk - s[0]);
                    let got = [p.q, p.d1, p.d2, p.d3][order][j];
                    let err = (got - want[k][j]).abs() / scale;
                    worst = worst.max(err);
                    assert!(
                        err < SCIPY_REL_TOL,
                        "{name}: order {order}, joint {j}, s = {xk}: {got} vs SciPy {}",
                        want[k][j]
                    );
                }
            }
        }
    }
    println!("cubic spline vs SciPy: worst relative error {worst:.2e}");
}

#[test]
fn cubic_spline_bad_input() {
    let q = vec![Joints::zeros(); 3];
    let nak = EndCondition::NotAKnot;
    let e = CubicSplinePath::new(&[0.0], &q[..1], nak, nak).unwrap_err();
    assert!(e.to_string().contains("at least 2"), "{e}");
    let e = CubicSplinePath::new(&[0.0, 1.0], &q, nak, nak).unwrap_err();
    assert!(e.to_string().contains("one per node"), "{e}");
    let e = CubicSplinePath::new(&[0.0, 1.0, 1.0], &q, nak, nak).unwrap_err();
    assert!(
        e.to_string().contains("s[2] = 1 is not above s[1] = 1"),
        "{e}"
    );
    let mut bad = q.clone();
    bad[1][4] = Real::NAN;
    match CubicSplinePath::new(&[0.0, 1.0, 2.0], &bad, nak, nak).unwrap_err() {
        Error::NonFinite { what, .. } => assert_eq!(what, "q[1][4]"),
        other => panic!("{other}"),
    }
    let e = EndCondition::parse("bc_type", "periodic").unwrap_err();
    assert!(
        e.to_string().contains("bc_type") && e.to_string().contains("periodic"),
        "{e}"
    );
}

fn spline_strategy() -> impl Strategy<Value = (Vec<Real>, Vec<Joints>, usize, usize)> {
    (4usize..20).prop_flat_map(|n| {
        (
            prop::collection::vec(0.05..2.0f64, n),
            prop::collection::vec(prop::array::uniform6(-3.0..3.0f64), n),
            0usize..3,
            0usize..3,
        )
            .prop_map(|(h, q, a, b)| {
                let mut s = vec![0.3];
                for hi in &h[1..] {
                    s.push(s[s.len() - 1] + hi);
                }
                (s, q.into_iter().map(Joints::from).collect(), a, b)
            })
    })
}

const BCS: [EndCondition; 3] = [
    EndCondition::NotAKnot,
    EndCondition::Clamped,
    EndCondition::Natural,
];

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Through every node, C² at the interior nodes, q''' continuous where not-a-knot says so, the
    /// end conditions, and d/ds of each order equal to the next by finite differences.
    #[test]
    fn cubic_spline_identities((s, q, a, b) in spline_strategy()) {
        let spline = CubicSplinePath::new(&s, &q, BCS[a], BCS[b]).unwrap();
        let n = s.len();
        let scale = q.iter().map(|r| r.amax()).fold(1.0, Real::max);
        let x = |i: usize| s[i] - s[0];
        for i in 0..n {
            prop_assert!((spline.eval(x(i)).q - q[i]).amax() < 1e-12 * scale);
        }
        let e = 1e-9;
        for i in 1..n - 1 {
            let (l, r) = (spline.eval(x(i) - e), spline.eval(x(i) + e));
            let tol = 1e-6 * (1.0 + l.d2.amax() + l.d3.amax());
            prop_assert!((l.d1 - r.d1).amax() < tol && (l.d2 - r.d2).amax() < tol);
        }
        let (first, last) = (spline.eval(0.0), spline.eval(spline.length()));
        let d3_tol = 1e-6 * (1.0 + spline.eval(x(1) - e).d3.amax());
        match BCS[a] {
            EndCondition::Clamped => prop_assert!(first.d1.amax() < 1e-10 * scale),
            EndCondition::Natural => prop_assert!(first.d2.amax() < 1e-9 * scale),
            EndCondition::NotAKnot => prop_assert!(
                (spline.eval(x(1) - e).d3 - spline.eval(x(1) + e).d3).amax() < d3_tol
            ),
        }
        match BCS[b] {
            EndCondition::Clamped => prop_assert!(last.d1.amax() < 1e-10 * scale),
            EndCondition::Natural => prop_assert!(last.d2.amax() < 1e-9 * scale),
            EndCondition::NotAKnot => {
                let (l, r) = (spline.eval(x(n - 2) - e), spline.eval(x(n - 2) + e));
                prop_assert!((l.d3 - r.d3).amax() < 1e-6 * (1.0 + l.d3.amax()));
            }
        }
        let h = 1e-6;
        for k in 1..20 {
            let t = spline.length() * k as Real / 20.0;
            let (m, p, c) = (spline.eval(t - h), spline.eval(t + h), spline.eval(t));
            let tol = 1e-5 * (1.0 + c.d1.amax() + c.d2.amax() + c.d3.amax());
            prop_assert!(((p.q - m.q) / (2.0 * h) - c.d1).amax() < tol);
            prop_assert!(((p.d1 - m.d1) / (2.0 * h) - c.d2).amax() < tol);
        }
    }
}

#[test]
fn joint_values_and_parameter_gaps_beyond_the_arithmetic_are_named() {
    // A node of 1e300 rad, or s = [0, 0.5, 1e300], came back from the time scaling as "infeasible
    // at s = 0" (or at s = 4.98e299), naming neither the node nor the value.
    let q = |x: Real| {
        vec![
            Joints::zeros(),
            Joints::from([0.5, 0.2, 0.1, 0.0, 0.0, 0.0]),
            Joints::from([x, 0.3, 0.2, 0.1, 0.0, 0.0]),
        ]
    };
    let bc = EndCondition::NotAKnot;
    let err = CubicSplinePath::new(&[0.0, 0.5, 1.0], &q(1e300), bc, bc)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("q[2][0]") && err.contains("1e300 rad"),
        "{err}"
    );
    let err = CubicSplinePath::new(&[0.0, 0.5, 1e300], &q(1.0), bc, bc)
        .unwrap_err()
        .to_string();
    assert!(err.contains("s[2] = 1e300"), "{err}");
    assert!(CubicSplinePath::new(&[0.0, 0.5, 1.0], &q(1.0), bc, bc).is_ok());
}
