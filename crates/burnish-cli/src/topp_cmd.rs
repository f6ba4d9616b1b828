//! `burnish topp`: the time-optimal timing of a joint-space path, one JSON object in and out, SI units.
//!
//! ```json
//! {"s": [n], "q": [[6] x n], "bc_type": "not-a-knot",
//!  "limits": {"qd_max": [6], "qdd_max": [6], "qddd_max": [6]},
//!  "sd_start": 0.0, "sd_end": 0.0, "gridpoints": 1000, "sample_dt_s": 0.001}
//! ```
//! The path is the cubic spline through `(s, q)` with SciPy's `CubicSpline` end conditions
//! (`bc_type`: "not-a-knot", the default, "clamped" or "natural"); `qddd_max`, `sd_start`, `sd_end`
//! (default 0), `gridpoints` (default: chosen by Burnish) and `sample_dt_s` (default 1 ms) are
//! optional. The answer: `duration_s`, the samples `t`, `s`, `sd`, `q`, `qd`, `qdd`, `qddd` every
//! `sample_dt_s` with the last at the end, `slowdowns`, and `gridpoints`, `certificate` (the worst
//! sample of each limit), `second_order_duration_s` and `jerk_penalty` (with a jerk limit).
//! The computation is the library's `burnish::timing::topp::time_joint_spline` (as `burnish.topp` in
//! Python); every `s` in the answer is the request's.

use anyhow::{Result, anyhow, bail};
use burnish::timing::joint_path::EndCondition;
use burnish::timing::topp::{Limits, Options, time_joint_spline};
use burnish::{Joints, Real};
use serde::Deserialize;
use serde_json::Value;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LimitsIn {
    qd_max: Vec<Real>,
    qdd_max: Vec<Real>,
    qddd_max: Option<Vec<Real>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Input {
    s: Vec<Real>,
    q: Vec<Vec<Real>>,
    bc_type: Option<String>,
    limits: LimitsIn,
    sd_start: Option<Real>,
    sd_end: Option<Real>,
    gridpoints: Option<usize>,
    sample_dt_s: Option<Real>,
}

fn joints(name: &str, v: &[Real]) -> Result<Joints> {
    if v.len() != 6 {
        bail!("{name}: has {} values, expected 6", v.len());
    }
    Ok(Joints::from_column_slice(v))
}

/// Computes the answer to one request ([`time_joint_spline`], as JSON).
pub fn answer(text: &str) -> Result<Value> {
    let input: Input =
        serde_json::from_str(text).map_err(|e| anyhow!("input: {}", crate::io::json_reason(&e)))?;
    let q = input
        .q
        .iter()
        .enumerate()
        .map(|(i, r)| joints(&format!("q[{i}]"), r))
        .collect::<Result<Vec<_>>>()?;
    let bc = EndCondition::parse("bc_type", input.bc_type.as_deref().unwrap_or("not-a-knot"))?;
    let mut limits = Limits::new(joints("limits.qd_max", &input.limits.qd_max)?)
        .with_accel(joints("limits.qdd_max", &input.limits.qdd_max)?);
    if let Some(j) = &input.limits.qddd_max {
        limits = limits.with_jerk(joints("limits.qddd_max", j)?);
    }
    let options = Options {
        gridpoints: input.gridpoints,
        sd_start: input.sd_start.unwrap_or(0.0),
        sd_end: input.sd_end.unwrap_or(0.0),
        ..Options::default()
    };
    let dt = input.sample_dt_s.unwrap_or(1e-3);
    let timing = time_joint_spline(&input.s, &q, bc, &limits, &options, dt)?;
    Ok(serde_json::to_value(timing)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    /// A request through `n` waypoints of a smooth 6-joint motion, with `qddd_max` when `jerk` is
    /// given.
    fn request(n: usize, jerk: Option<Vec<Real>>) -> Value {
        let s: Vec<Real> = (0..n).map(|i| i as Real).collect();
        let q: Vec<Vec<Real>> = s
            .iter()
            .map(|&x| (0..6).map(|j| 0.4 * (0.7 * x + j as Real).sin()).collect())
            .collect();
        let mut limits = json!({"qd_max": vec![1.0; 6], "qdd_max": vec![5.0; 6]});
        if let Some(j) = jerk {
            limits["qddd_max"] = json!(j);
        }
        json!({"s": s, "q": q, "limits": limits})
    }

    fn column(out: &Value, key: &str) -> Vec<[Real; 6]> {
        out[key]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| std::array::from_fn(|j| r[j].as_f64().unwrap()))
            .collect()
    }

    #[test]
    fn qddd_max_bounds_the_sampled_jerk_and_reports_the_penalty() {
        let jerk = [50.0, 40.0, 50.0, 30.0, 50.0, 50.0];
        let out = answer(&request(12, Some(jerk.to_vec())).to_string()).unwrap();
        let free = answer(&request(12, None).to_string()).unwrap();
        let (t, t2) = (
            out["duration_s"].as_f64().unwrap(),
            out["second_order_duration_s"].as_f64().unwrap(),
        );
        // The penalty is against the jerk-free optimum, which the tool also gives without qddd_max.
        assert!((t2 - free["duration_s"].as_f64().unwrap()).abs() < 1e-9 * t2);
        assert!((out["jerk_penalty"].as_f64().unwrap() - (t / t2 - 1.0)).abs() < 1e-12);
        assert!(t > t2 && free.get("jerk_penalty").is_none());
        let qddd = column(&out, "qddd");
        let worst = qddd
            .iter()
            .flat_map(|r| r.iter().zip(&jerk).map(|(v, l)| v.abs() / l))
            .fold(0.0, Real::max);
        assert!(worst <= 1.0 + 1e-9 && worst > 0.9, "{worst}");
        // Independently of the chain rule: qdd is continuous and |qddd| <= J, so no change of qdd
        // between samples is steeper than J (mean value theorem). Without the limit it is (the
        // second-order optimum's path acceleration jumps at grid points).
        let steepest = |out: &Value| {
            let (qdd, t) = (column(out, "qdd"), out["t"].as_array().unwrap().clone());
            let mut worst: Real = 0.0;
            for k in 1..qdd.len() {
                let dt = t[k].as_f64().unwrap() - t[k - 1].as_f64().unwrap();
                for j in 0..6 {
                    worst = worst.max((qdd[k][j] - qdd[k - 1][j]).abs() / dt / jerk[j]);
                }
            }
            worst
        };
        let (ours, theirs) = (steepest(&out), steepest(&free));
        assert!(ours <= 1.0 + 1e-9 && ours > 0.9, "{ours}");
        assert!(theirs > 2.0, "{theirs}");
    }

    #[test]
    fn bad_qddd_max_is_named() {
        let e = answer(&request(5, Some(vec![50.0; 5])).to_string()).unwrap_err();
        assert!(e.to_string().contains("limits.qddd_max"), "{e}");
        let e = answer(&request(5, Some(vec![50.0, 50.0, -1.0, 50.0, 50.0, 50.0])).to_string())
            .unwrap_err();
        assert!(e.to_string().contains("qddd_max"), "{e}");
    }
}
