//! `burnish.plan(config)` and `burnish.Plan`: the library's experiment (`burnish::experiment`) from
//! Python, its typed result as dicts of NumPy arrays, and the same files as `burnish plan`.

use std::path::PathBuf;

use burnish::experiment::{Config, MethodKind, NoProgress};
use numpy::PyArrayDyn;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::convert::{err, from_json, invalid, to_array, to_json};

/// The result of an experiment: the node states, every method's sampled trajectory with its
/// torques and power, and the summary (the dict that ``summary.json`` holds).
///
/// Made by ``burnish.plan(...)``; ``write(out_dir)`` writes the files ``burnish plan`` writes.
#[pyclass(module = "burnish", frozen)]
pub struct Plan {
    plan: burnish::experiment::Plan,
    /// `summary.json` as compact JSON, made once.
    summary_json: String,
}

/// The joint values of a list of states as one `(N, 6)` array.
fn rows<'py>(py: Python<'py>, items: &[burnish::Joints]) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let flat: Vec<f64> = items.iter().flat_map(|q| q.iter().copied()).collect();
    to_array(py, flat, &[items.len(), 6])
}

/// A configuration from Python: `None` (the default experiment), a path to a TOML file, or a dict
/// with the keys of the file.
fn config_from(py: Python<'_>, config: Option<&Bound<'_, PyAny>>) -> PyResult<Config> {
    let Some(obj) = config.filter(|c| !c.is_none()) else {
        return Config::parse(
            burnish::experiment::config::PAPER_TOML,
            "examples/paper.toml (built in)",
        )
        .map_err(err);
    };
    if obj.is_instance_of::<PyDict>() {
        // As JSON values, so that serde sees the dict exactly as it would see the TOML file.
        let value = to_json(obj, "config dict: ")?;
        let mut config: Config = from_json(value, "config dict: ")?;
        config.source = Some("config dict".into());
        return Ok(config.normalized());
    }
    let path: PathBuf = if obj.is_instance_of::<PyString>() {
        PathBuf::from(obj.extract::<String>()?)
    } else {
        // os.PathLike
        let fspath = py
            .import("os")?
            .call_method1("fspath", (obj,))
            .map_err(|_| {
                invalid(
                    "config",
                    "must be None, a path to a TOML file, or a dict with the file's keys",
                )
            })?;
        PathBuf::from(fspath.extract::<String>()?)
    };
    Config::read(&path).map_err(err)
}

/// Runs an experiment and returns its ``Plan``.
///
/// ``config``: ``None`` for the default experiment of the paper (ABB IRB120, helix r = 100 mm,
/// p = 60 mm, 71 nodes, 2 mm/s along its axis); a path to a TOML experiment file (relative file
/// names in it resolve against its folder); or a dict with the same sections and keys (units in
/// the key names: ``{"path": {"radius_mm": 80.0}, "nodes": {"count": 51}}``).
///
/// The computation runs without the GIL. Raises ``BurnishError`` with the same one-line message as
/// the CLI for a bad configuration, an unreachable or singular node, or a non-finite result.
#[pyfunction]
#[pyo3(signature = (config=None))]
pub fn plan(py: Python<'_>, config: Option<&Bound<'_, PyAny>>) -> PyResult<Plan> {
    let config = config_from(py, config)?;
    let (plan, summary_json) = py
        .detach(|| {
            let plan = burnish::experiment::run(config, &NoProgress).map_err(|e| e.to_string())?;
            let json = serde_json::to_string(&plan.summary()).map_err(|e| e.to_string())?;
            Ok::<_, String>((plan, json))
        })
        .map_err(crate::convert::BurnishError::new_err)?;
    Ok(Plan { plan, summary_json })
}

#[pymethods]
impl Plan {
    /// The summary as a dict: the same keys and values as ``summary.json`` (units in the key
    /// names).
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("json")?
            .call_method1("loads", (self.summary_json.as_str(),))
    }

    /// The method names, in the order they ran: a subset of ``"linear"``, ``"lspb"``,
    /// ``"quintic"``, ``"bspline"``, ``"cartesian"``.
    #[getter]
    fn methods(&self) -> Vec<&'static str> {
        self.plan.methods.iter().map(|m| m.kind().name()).collect()
    }

    /// The methods whose trajectory breaks a joint limit (range, speed, acceleration or jerk).
    #[getter]
    fn violating_methods(&self) -> Vec<&'static str> {
        self.plan
            .violating_methods()
            .iter()
            .map(|k| k.name())
            .collect()
    }

    /// The node states: a dict of arrays ``t`` (N,) [s], ``q`` (N, 6) [rad], ``qd`` (N, 6)
    /// [rad/s], ``qdd`` (N, 6) [rad/s²].
    #[getter]
    fn nodes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let n = &self.plan.nodes;
        let d = PyDict::new(py);
        d.set_item(
            "t",
            to_array(py, n.iter().map(|x| x.t).collect(), &[n.len()])?,
        )?;
        let q: Vec<_> = n.iter().map(|x| x.joints.q).collect();
        let qd: Vec<_> = n.iter().map(|x| x.joints.qd).collect();
        let qdd: Vec<_> = n.iter().map(|x| x.joints.qdd).collect();
        d.set_item("q", rows(py, &q)?)?;
        d.set_item("qd", rows(py, &qd)?)?;
        d.set_item("qdd", rows(py, &qdd)?)?;
        Ok(d)
    }

    /// One method's trajectory sampled at the configured period: a dict of arrays ``t`` (N,) [s],
    /// ``q``, ``qd``, ``qdd``, ``qddd`` (N, 6) [rad, rad/s, rad/s², rad/s³] and, when energy was
    /// computed (``summary["energy"]["computed"]``), ``tau`` (N, 6) link-side joint torques [N m]
    /// and ``power`` (N,) total electrical power of the six motors [W].
    fn trajectory<'py>(&self, py: Python<'py>, method: &str) -> PyResult<Bound<'py, PyDict>> {
        let kind = MethodKind::parse(method).map_err(err)?;
        let m = self.plan.method(kind).ok_or_else(|| {
            invalid(
                "method",
                format!(
                    "\"{method}\" was not run (this plan has {})",
                    self.methods().join(", ")
                ),
            )
        })?;
        let s = &m.samples;
        let d = PyDict::new(py);
        d.set_item("t", to_array(py, s.t.clone(), &[s.len()])?)?;
        d.set_item("q", rows(py, &s.q)?)?;
        d.set_item("qd", rows(py, &s.qd)?)?;
        d.set_item("qdd", rows(py, &s.qdd)?)?;
        d.set_item("qddd", rows(py, &s.qddd)?)?;
        if let Some(trace) = &m.energy_trace {
            d.set_item("tau", rows(py, &trace.link_torque)?)?;
            d.set_item(
                "power",
                to_array(py, trace.total_power.clone(), &[trace.total_power.len()])?,
            )?;
        }
        Ok(d)
    }

    /// Writes the files of ``burnish plan`` into ``out_dir`` (staged beside it and swapped in
    /// whole; a non-empty folder that Burnish did not write is refused unless ``force``) and
    /// returns their names relative to it. Controller exports of methods that break a joint limit
    /// are left out unless ``allow_violations``.
    #[pyo3(signature = (out_dir, force=false, allow_violations=false))]
    fn write(
        &self,
        py: Python<'_>,
        out_dir: PathBuf,
        force: bool,
        allow_violations: bool,
    ) -> PyResult<Vec<String>> {
        let options = burnish_report::WriteOptions {
            force,
            allow_violations,
        };
        let written = py
            .detach(|| burnish_report::write_plan(&self.plan, &out_dir, &options))
            // The library's advice names the CLI's flags; here they are arguments.
            .map_err(|e| {
                crate::convert::BurnishError::new_err(
                    e.to_string()
                        .replace("pass --force", "pass force=True")
                        .replace("--allow-violations", "allow_violations=True"),
                )
            })?;
        Ok(written
            .files
            .iter()
            .map(|p| p.to_string_lossy().replace('\\', "/"))
            .collect())
    }

    fn __repr__(&self) -> String {
        format!(
            "Plan({}, {}, {} nodes, {:.3} s, methods: {})",
            self.plan.setup.robot.name(),
            self.plan.setup.path.describe(),
            self.plan.nodes.len(),
            self.plan.setup.timing.duration(),
            self.methods().join(", ")
        )
    }
}
