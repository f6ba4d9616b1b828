//! `burnish interp`: one JSON object on stdin, one on stdout, SI units.
//!
//! ```json
//! {"method": "bspline", "degree": 5, "t": [n], "q": [[dof] x n],
//!  "qd": [[dof] x n], "qdd": [[dof] x n],
//!  "start": {"qd": [dof], "qdd": [dof]}, "end": {"qd": [dof], "qdd": [dof]},
//!  "eval": [m], "derivatives": 3}
//! ```
//! gives `{"values": [order 0, ..., order derivatives]}`, each `[[dof] x m]`, and for the B-spline
//! `"knots"` and `"coefficients"` (`[[dof] x (n + k - 1)]`). Per-node `qd`/`qdd` are needed by
//! `quintic` only; `start`/`end` by `bspline` (zero when absent; `qddd` as well for degree 7);
//! `blend_time` (s) optionally by `lspb`.

use anyhow::{Result, anyhow, bail};
use burnish::interp::{BSpline, Interpolant, Linear, Lspb, PiecewiseQuintic};
use serde::Deserialize;
use serde_json::{Value, json};

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct Ends {
    qd: Option<Vec<f64>>,
    qdd: Option<Vec<f64>>,
    qddd: Option<Vec<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Input {
    method: String,
    degree: Option<usize>,
    t: Vec<f64>,
    q: Vec<Vec<f64>>,
    qd: Option<Vec<Vec<f64>>>,
    qdd: Option<Vec<Vec<f64>>>,
    start: Option<Ends>,
    end: Option<Ends>,
    blend_time: Option<f64>,
    eval: Vec<f64>,
    derivatives: Option<usize>,
}

/// Flattens `[[dof] x n]` row-major, checking every row has `dof` values.
use burnish::interp::MAX_ABS_VALUE;

fn flatten(name: &str, rows: &[Vec<f64>], dof: usize, n: usize) -> Result<Vec<f64>> {
    if rows.len() != n {
        bail!(
            "{name}: has {} rows, expected one per node ({n})",
            rows.len()
        );
    }
    let mut out = Vec::with_capacity(n * dof);
    for (i, r) in rows.iter().enumerate() {
        if r.len() != dof {
            bail!(
                "{name}[{i}]: has {} values, expected {dof} (the length of q[0])",
                r.len()
            );
        }
        // The library's B-spline leaves finite values unscanned for speed; a request's values are
        // checked here, where the JSON parse costs far more (a node of 1e300 gave coefficients of
        // 3e300 and exit 0).
        if let Some(j) = r.iter().position(|v| !(v.abs() <= MAX_ABS_VALUE)) {
            bail!(
                "{name}[{i}][{j}]: {} is beyond {} in magnitude",
                burnish::error::num(r[j]),
                burnish::error::approx(MAX_ABS_VALUE)
            );
        }
        out.extend_from_slice(r);
    }
    Ok(out)
}

fn end_values(name: &str, ends: &Option<Ends>, orders: usize, dof: usize) -> Result<Vec<f64>> {
    let e = ends.as_ref();
    let mut out = Vec::with_capacity(orders * dof);
    for order in 1..=orders {
        let (key, v) = match order {
            1 => ("qd", e.and_then(|e| e.qd.as_ref())),
            2 => ("qdd", e.and_then(|e| e.qdd.as_ref())),
            _ => ("qddd", e.and_then(|e| e.qddd.as_ref())),
        };
        match v {
            Some(v) if v.len() == dof => out.extend_from_slice(v),
            Some(v) => bail!("{name}.{key}: has {} values, expected {dof}", v.len()),
            None => out.extend(std::iter::repeat_n(0.0, dof)),
        }
    }
    Ok(out)
}

/// Computes the answer to one request.
pub fn answer(text: &str) -> Result<Value> {
    let input: Input =
        serde_json::from_str(text).map_err(|e| anyhow!("input: {}", crate::io::json_reason(&e)))?;
    let n = input.t.len();
    let dof = input
        .q
        .first()
        .map(Vec::len)
        .ok_or_else(|| anyhow!("q: needs at least one node"))?;
    if dof == 0 {
        bail!("q[0]: needs at least one value per node");
    }
    let q = flatten("q", &input.q, dof, n)?;
    let derivatives = input.derivatives.unwrap_or(0);
    if derivatives > 10 {
        bail!("derivatives: at most 10, got {derivatives}");
    }
    let mut extra = serde_json::Map::new();
    let interpolant: Box<dyn Interpolant> = match input.method.as_str() {
        "linear" => Box::new(Linear::new(&input.t, &q, dof)?),
        "lspb" => Box::new(match input.blend_time {
            Some(b) => Lspb::with_blend_time(&input.t, &q, dof, b)?,
            None => Lspb::new(&input.t, &q, dof)?,
        }),
        "quintic" => {
            let qd = flatten(
                "qd",
                input
                    .qd
                    .as_deref()
                    .ok_or_else(|| anyhow!("qd: quintic needs qd at every node"))?,
                dof,
                n,
            )?;
            let qdd = flatten(
                "qdd",
                input
                    .qdd
                    .as_deref()
                    .ok_or_else(|| anyhow!("qdd: quintic needs qdd at every node"))?,
                dof,
                n,
            )?;
            Box::new(PiecewiseQuintic::new(&input.t, &q, &qd, &qdd, dof)?)
        }
        "bspline" => {
            let degree = input.degree.unwrap_or(burnish::interp::DEFAULT_DEGREE);
            if ![3, 5, 7].contains(&degree) {
                bail!("degree: must be 3, 5 or 7, got {degree}");
            }
            let orders = (degree - 1) / 2;
            let start = end_values("start", &input.start, orders, dof)?;
            let end = end_values("end", &input.end, orders, dof)?;
            let s = BSpline::interpolate(&input.t, &q, dof, degree, &start, &end)?;
            extra.insert("knots".into(), json!(s.knots()));
            let coefficients: Vec<&[f64]> = s.coefficients().chunks(dof).collect();
            extra.insert("coefficients".into(), json!(coefficients));
            Box::new(s)
        }
        other => bail!(
            "method: must be \"bspline\", \"quintic\", \"lspb\" or \"linear\", got {}",
            burnish::error::quote(other)
        ),
    };
    // The node times were validated by the constructor.
    let (t0, tn) = (interpolant.start_time(), interpolant.end_time());
    for (i, &x) in input.eval.iter().enumerate() {
        if !(x >= t0 && x <= tn) {
            bail!("eval[{i}]: {x} s lies outside the node times [{t0}, {tn}] s (no extrapolation)");
        }
    }
    let mut values = Vec::with_capacity(derivatives + 1);
    let mut buf = vec![0.0; input.eval.len() * dof];
    for order in 0..=derivatives {
        interpolant.eval_sorted(&input.eval, order, &mut buf);
        if let Some(k) = buf.iter().position(|x| !x.is_finite()) {
            bail!(
                "derivative {order} at eval[{}] is {} (the data are out of any representable range)",
                k / dof,
                buf[k]
            );
        }
        let rows: Vec<&[f64]> = buf.chunks(dof).collect();
        values.push(json!(rows));
    }
    let mut out = json!({ "values": values });
    if let Value::Object(map) = &mut out {
        map.extend(extra);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn numbers(n: std::ops::Range<usize>) -> impl Strategy<Value = String> {
        prop::collection::vec(
            prop_oneof![
                (-1e3f64..1e3).prop_map(|x| format!("{x:?}")),
                Just("1e308".to_string()),
                Just("-0.0".to_string()),
                Just("null".to_string()),
            ],
            n,
        )
        .prop_map(|v| format!("[{}]", v.join(",")))
    }

    proptest! {
        #![proptest_config(ProptestConfig { failure_persistence: None, ..ProptestConfig::with_cases(300) })]

        #[test]
        fn arbitrary_requests_answer_or_fail_cleanly(
            method in prop_oneof![Just("linear"), Just("lspb"), Just("quintic"), Just("bspline"), Just("cubic")],
            degree in 0usize..9,
            t in numbers(0..6),
            q in prop::collection::vec(numbers(0..3), 0..6),
            eval in numbers(0..4),
            derivatives in 0usize..12,
            junk in ".{0,20}",
        ) {
            let text = format!(
                "{{\"method\":\"{method}\",\"degree\":{degree},\"t\":{t},\"q\":[{}],\"eval\":{eval},\"derivatives\":{derivatives}}}{junk}",
                q.join(",")
            );
            if let Ok(v) = answer(&text) {
                prop_assert!(!v.to_string().contains("null"), "{}", v);
            }
        }
    }
}
