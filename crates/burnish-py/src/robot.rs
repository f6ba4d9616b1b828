//! `burnish.Robot`: a validated 6-axis arm and its kinematics and dynamics on NumPy arrays.

use std::path::PathBuf;

use burnish::dynamics::{Workspace, gravity_torques, mass_matrix, rnea};
use burnish::{Joints, Pose};
use nalgebra::{Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use numpy::{PyArray2, PyArrayDyn, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PySlice;
use rayon::prelude::*;

use burnish::kinematics::{NumericOptions, SolverKind};

use crate::convert::{Array, Batch, PARALLEL_MIN, batch, err, invalid, to_array, to_py};

/// A rotation part whose `R^T R` differs from the identity by more than this is refused [-].
const ORTHONORMAL_TOL: f64 = 1e-6;
/// The last row of a homogeneous pose must be (0, 0, 0, 1) to within this [-].
const BOTTOM_ROW_TOL: f64 = 1e-9;

/// A validated 6-axis serial robot (a general chain of revolute joints from a modified-DH or DH
/// table or a URDF; joint ranges, tool, inertia) with the IK solver chosen for its structure.
///
/// Units are SI: metres, radians, seconds, newton metres. Build one with
/// ``Robot.preset("ur5e")``, ``Robot.from_urdf("cell.urdf")``, ``Robot.from_file("robot.toml")``
/// or ``Robot.load(spec)``.
#[pyclass(module = "burnish", frozen)]
pub struct Robot {
    robot: burnish::Robot,
}

/// Runs `f(item, out)` over every item of a batch: `inputs[i]` has `per_in` values, `out[i]` has
/// `per_out`; split over the cores when the batch is large.
fn map_items<F>(inputs: &[&[f64]], per_in: usize, out: &mut [f64], per_out: usize, f: F)
where
    F: Fn(&[&[f64]], &mut [f64]) + Sync,
{
    let count = out.len() / per_out;
    let run = |first: usize, chunk: &mut [f64]| {
        let mut items: Vec<&[f64]> = Vec::with_capacity(inputs.len());
        for (i, o) in chunk.chunks_exact_mut(per_out).enumerate() {
            let k = first + i;
            items.clear();
            items.extend(inputs.iter().map(|a| &a[k * per_in..(k + 1) * per_in]));
            f(&items, o);
        }
    };
    if count >= PARALLEL_MIN {
        const CHUNK: usize = 1024;
        out.par_chunks_mut(CHUNK * per_out)
            .enumerate()
            .for_each(|(c, chunk)| run(c * CHUNK, chunk));
    } else {
        run(0, out);
    }
}

fn joints(v: &[f64]) -> Joints {
    Joints::from_column_slice(v)
}

/// The shape of a result: `item` for a single input, `(N,) + item` for a batch.
fn out_shape(b: &Batch<'_>, item: &[usize]) -> Vec<usize> {
    let mut s = if b.single { vec![] } else { vec![b.count] };
    s.extend_from_slice(item);
    s
}

/// A 4x4 homogeneous pose (row-major) as a rigid transform, checked.
fn pose_from(m: &[f64], index: Option<usize>) -> PyResult<Pose> {
    let name = match index {
        Some(i) => format!("pose[{i}]"),
        None => "pose".to_string(),
    };
    let bottom = [m[12], m[13], m[14], m[15] - 1.0];
    if bottom.iter().any(|v| v.abs() > BOTTOM_ROW_TOL) {
        return Err(invalid(
            &name,
            format!(
                "the last row must be (0, 0, 0, 1), got ({}, {}, {}, {})",
                m[12], m[13], m[14], m[15]
            ),
        ));
    }
    let r = Matrix3::new(m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]);
    let off = (r.transpose() * r - Matrix3::identity()).amax();
    if !(off <= ORTHONORMAL_TOL) || r.determinant() < 0.0 {
        return Err(invalid(
            &name,
            format!(
                "the upper-left 3x3 block is not a rotation (|R^T R - I| = {off:.3e}, det = {:.6})",
                r.determinant()
            ),
        ));
    }
    let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    Ok(Pose::from_parts(
        Translation3::from(Vector3::new(m[3], m[7], m[11])),
        rotation,
    ))
}

/// Rows of `(k, 6)` solutions as a NumPy array.
fn solutions_array<'py>(py: Python<'py>, sols: &[Joints]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = sols.iter().flat_map(|q| q.iter().copied()).collect();
    numpy::PyArray1::from_vec(py, flat).reshape([sols.len(), 6])
}

#[pymethods]
impl Robot {
    /// The built-in robot called ``name`` (see ``Robot.preset_names()``): ``"irb120"`` (the
    /// paper's ABB IRB120, modified DH, CAD inertia) or one of the URDF presets from public data
    /// (ABB IRB 1600 / 4600, KUKA KR 6 R900-2 / KR 16-2, FANUC LR Mate 200iD, Yaskawa GP7, UR5e,
    /// UR10e), between the vendor's base frame and flange.
    #[staticmethod]
    fn preset(name: &str) -> PyResult<Robot> {
        Ok(Robot {
            robot: burnish::Robot::preset(name).map_err(err)?,
        })
    }

    /// The names ``Robot.preset`` accepts.
    #[staticmethod]
    fn preset_names() -> Vec<&'static str> {
        burnish::Robot::preset_names().to_vec()
    }

    /// A robot file (TOML, units in the key names: ``a_mm``, ``min_deg``, ...; see the Burnish
    /// README). Raises ``BurnishError`` naming the file and the key for a bad file.
    #[staticmethod]
    fn from_file(py: Python<'_>, path: PathBuf) -> PyResult<Robot> {
        let text = std::fs::read_to_string(&path)
            .map_err(|e| invalid(&path.display().to_string(), format!("cannot read it: {e}")))?;
        let robot = py
            .detach(|| burnish::Robot::from_toml_str(&text))
            .map_err(|e| invalid(&path.display().to_string(), e))?;
        Ok(Robot { robot })
    }

    /// A robot from a URDF file, the chain between ``base_link`` (default: the root link) and
    /// ``tip_link`` (default: the single leaf six moving joints below it), TCP at the tip link.
    /// Fixed joints are folded into their neighbours; limits, velocities, efforts and
    /// ``<inertial>`` come from the file in SI. Raises ``BurnishError`` naming the element (and its
    /// line) for a prismatic, floating, planar or mimic joint in the chain, a chain without exactly
    /// six moving joints, a loop, malformed XML, non-finite numbers or xacro markup.
    #[staticmethod]
    #[pyo3(signature = (path, base_link=None, tip_link=None))]
    fn from_urdf(
        py: Python<'_>,
        path: PathBuf,
        base_link: Option<&str>,
        tip_link: Option<&str>,
    ) -> PyResult<Robot> {
        let robot = py
            .detach(|| burnish::Robot::from_urdf_file(&path, base_link, tip_link))
            .map_err(err)?;
        Ok(Robot { robot })
    }

    /// A robot as ``burnish --robot`` takes it: a preset name (``Robot.preset_names()``), a robot
    /// file (``*.toml``) or a URDF (``*.urdf``, with ``base_link`` / ``tip_link``).
    #[staticmethod]
    #[pyo3(signature = (spec, base_link=None, tip_link=None))]
    fn load(
        py: Python<'_>,
        spec: PathBuf,
        base_link: Option<&str>,
        tip_link: Option<&str>,
    ) -> PyResult<Robot> {
        let spec = spec.to_string_lossy().into_owned();
        let robot = py
            .detach(|| burnish::robot::load(&spec, base_link, tip_link))
            .map_err(err)?;
        Ok(Robot { robot })
    }

    /// The IK solver chosen at load: ``"opw"`` (closed form, OPW class: parallel shoulder and
    /// elbow axes, spherical wrist), ``"ur"`` (closed form, axes 2, 3, 4 parallel) or
    /// ``"numeric"`` (damped least squares with restarts, any 6R arm).
    #[getter]
    fn ik_solver(&self) -> &'static str {
        self.robot.ik_detection().solver.name()
    }

    /// A copy of this robot with another IK solver: ``"opw"``, ``"ur"``, ``"numeric"``, or
    /// ``None`` for the first that applies. Raises ``BurnishError`` naming the axes when a forced
    /// analytic solver does not apply to the chain.
    #[pyo3(signature = (solver=None))]
    fn with_ik_solver(&self, py: Python<'_>, solver: Option<&str>) -> PyResult<Robot> {
        let kind = match solver {
            None => None,
            Some(name) => Some(SolverKind::from_name(name).ok_or_else(|| {
                invalid(
                    "solver",
                    format!("must be \"opw\", \"ur\", \"numeric\" or None, got {name:?}"),
                )
            })?),
        };
        let robot = py
            .detach(|| self.robot.with_ik(kind, NumericOptions::default()))
            .map_err(err)?;
        Ok(Robot { robot })
    }

    /// What ``burnish robot show --json`` prints, as a dict: ``name``, ``source`` (``"mdh"``,
    /// ``"dh"`` or ``"chain"``), ``solver``, ``opw`` (the seven OPW parameters a1, a2, b, c1, c2,
    /// c3, c4 [m], ``offsets`` [rad] and ``sign_corrections``, or None), ``detection`` (why each
    /// analytic class does or does not apply), ``joints`` (names, ranges and limits in SI),
    /// ``has_inertia``, ``home_tcp_m`` and ``ik_check`` (an IK round trip on 200 configurations).
    fn describe<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let d = py.detach(|| self.robot.describe());
        to_py(py, &d)
    }

    /// The robot's name.
    #[getter]
    fn name(&self) -> &str {
        self.robot.name()
    }

    /// Joint ranges, shape (6, 2): ``[min, max]`` per joint [rad].
    #[getter]
    fn limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let v = self
            .robot
            .limits()
            .iter()
            .flat_map(|l| [l.min, l.max])
            .collect();
        to_array(py, v, &[6, 2])
    }

    /// Maximum joint speeds, shape (6,) [rad/s].
    #[getter]
    fn max_speed<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let v = self.robot.limits().iter().map(|l| l.max_speed).collect();
        to_array(py, v, &[6])
    }

    /// Whether the robot has inertial data (needed by ``rnea``, ``mass_matrix``, ``gravity``).
    #[getter]
    fn has_inertia(&self) -> bool {
        self.robot.has_inertia()
    }

    /// Forward kinematics: the TCP pose in the base frame as a 4x4 homogeneous matrix
    /// (translation in metres). ``q`` [rad] of shape (6,) gives (4, 4); (N, 6) gives (N, 4, 4).
    fn fk<'py>(&self, py: Python<'py>, q: Array<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.per_configuration(py, &q, 4, |robot, q, o| {
            let m = robot.forward_matrix(q);
            for r in 0..4 {
                for c in 0..4 {
                    o[4 * r + c] = m[(r, c)];
                }
            }
        })
    }

    /// Every in-range inverse-kinematics solution of a TCP pose (4x4 homogeneous, metres), as a
    /// (k, 6) array [rad]; shape (0, 6) when there is none. Joints whose range exceeds a turn give
    /// every in-range representative. With ``seed`` (shape (6,)) the solutions are sorted by their
    /// largest single-joint distance to it, nearest first, and singular joints keep its value.
    ///
    /// A batch of poses, shape (N, 4, 4), gives an ``IkBatch``: a sequence of N such arrays
    /// (``batch[i]``, ``len(batch)``, iteration), all of them rows of ``batch.solutions`` (M, 6)
    /// from ``batch.offsets[i]`` to ``batch.offsets[i + 1]``; ``seed`` is then (6,) for all or
    /// (N, 6), one per pose.
    #[pyo3(signature = (pose, seed=None))]
    fn ik<'py>(
        &self,
        py: Python<'py>,
        pose: Array<'py>,
        seed: Option<Array<'py>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let b = batch(&pose, "pose", &[4, 4])?;
        let seeds = match &seed {
            Some(s) => Some(batch(s, "seed", &[6])?),
            None => None,
        };
        if let Some(s) = &seeds
            && !s.single
            && (b.single || s.count != b.count)
        {
            return Err(invalid(
                "seed",
                format!(
                    "a batch of {} seeds needs a batch of as many poses (got {})",
                    s.count,
                    if b.single {
                        "one pose".to_string()
                    } else {
                        b.count.to_string()
                    }
                ),
            ));
        }
        let poses: Vec<Pose> = (0..b.count)
            .map(|i| pose_from(&b.data[16 * i..16 * (i + 1)], (!b.single).then_some(i)))
            .collect::<PyResult<_>>()?;
        let robot = &self.robot;
        let seed_of = |i: usize| {
            seeds.as_ref().map(|s| {
                let k = if s.single { 0 } else { i };
                joints(&s.data[6 * k..6 * (k + 1)])
            })
        };
        if b.single {
            let mut sols = Vec::with_capacity(24);
            py.detach(|| robot.inverse_all(&poses[0], seed_of(0).as_ref(), &mut sols))
                .map_err(err)?;
            return Ok(solutions_array(py, &sols)?.into_any());
        }
        // Chunks of poses solved into one buffer each (a vector per pose would be as many
        // allocations, and page faults, as poses); the per-pose arrays are made on access.
        let chunks = b.count.div_ceil(IK_CHUNK);
        let work = |c: usize| -> Result<(Vec<f64>, Vec<usize>), (usize, burnish::Error)> {
            let (lo, hi) = (c * IK_CHUNK, ((c + 1) * IK_CHUNK).min(b.count));
            let mut flat = Vec::with_capacity((hi - lo) * 6 * 8);
            let mut counts = Vec::with_capacity(hi - lo);
            let mut buf = Vec::with_capacity(64);
            for i in lo..hi {
                robot
                    .inverse_all(&poses[i], seed_of(i).as_ref(), &mut buf)
                    .map_err(|e| (i, e))?;
                flat.extend(buf.iter().flat_map(|q| q.iter().copied()));
                counts.push(buf.len());
            }
            Ok((flat, counts))
        };
        let solved: Vec<_> = py.detach(|| {
            if b.count >= PARALLEL_MIN {
                (0..chunks).into_par_iter().map(work).collect()
            } else {
                (0..chunks).map(work).collect()
            }
        });
        let mut offsets = Vec::with_capacity(b.count + 1);
        offsets.push(0usize);
        let mut arrays = Vec::with_capacity(chunks);
        let mut bases = Vec::with_capacity(chunks);
        for r in solved {
            let (flat, counts) = r.map_err(|(i, e)| invalid(&format!("pose[{i}]"), e))?;
            bases.push(*offsets.last().unwrap_or(&0));
            for k in counts {
                offsets.push(offsets.last().unwrap_or(&0) + k);
            }
            let rows = flat.len() / 6;
            let a = numpy::PyArray1::from_vec(py, flat).reshape([rows, 6])?;
            a.readwrite().make_nonwriteable();
            arrays.push(a.unbind());
        }
        Ok(Bound::new(
            py,
            IkBatch {
                chunks: arrays,
                bases,
                offsets,
            },
        )?
        .into_any())
    }

    /// The geometric Jacobian at the TCP in the base frame, linear rows first (rows vx vy vz wx wy
    /// wz) [m/rad; -]. ``q`` of shape (6,) gives (6, 6); (N, 6) gives (N, 6, 6).
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: Array<'py>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.per_configuration(py, &q, 6, |robot, q, o| {
            let j = robot.jacobian(q);
            for r in 0..6 {
                for c in 0..6 {
                    o[6 * r + c] = j[(r, c)];
                }
            }
        })
    }

    /// Inverse dynamics (recursive Newton-Euler, gravity and payload included): the joint torques
    /// [N m] for positions ``q`` [rad], velocities ``qd`` [rad/s] and accelerations ``qdd``
    /// [rad/s^2], each of shape (6,) (gives (6,)) or (N, 6) (gives (N, 6)).
    fn rnea<'py>(
        &self,
        py: Python<'py>,
        q: Array<'py>,
        qd: Array<'py>,
        qdd: Array<'py>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let b = batch(&q, "q", &[6])?;
        let bd = batch(&qd, "qd", &[6])?;
        let bdd = batch(&qdd, "qdd", &[6])?;
        for (name, other) in [("qd", &bd), ("qdd", &bdd)] {
            if other.single != b.single || other.count != b.count {
                return Err(invalid(
                    name,
                    format!(
                        "must have the shape of q ({}), got {}",
                        crate::convert::shape_text(&out_shape(&b, &[6])),
                        crate::convert::shape_text(&out_shape(other, &[6]))
                    ),
                ));
            }
        }
        self.dynamics(
            py,
            &[&b.data, &bd.data, &bdd.data],
            out_shape(&b, &[6]),
            6,
            |r, ws, x, o| {
                let tau = rnea(r, ws, &joints(x[0]), &joints(x[1]), &joints(x[2]))?;
                o.copy_from_slice(tau.as_slice());
                Ok(())
            },
        )
    }

    /// The joint-space mass matrix M(q) [kg m^2], symmetric, positive semi-definite (definite when
    /// every joint moves some inertia; the ur5e preset's link 6 has a mass on its axis but no
    /// published inertia tensor, so its row and column are zero): ``q`` (6,) gives (6, 6), (N, 6)
    /// gives (N, 6, 6).
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: Array<'py>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let b = batch(&q, "q", &[6])?;
        self.dynamics(py, &[&b.data], out_shape(&b, &[6, 6]), 36, |r, ws, x, o| {
            let m = mass_matrix(r, ws, &joints(x[0]))?;
            for i in 0..6 {
                for j in 0..6 {
                    o[6 * i + j] = m[(i, j)];
                }
            }
            Ok(())
        })
    }

    /// The gravity torques g(q) = rnea(q, 0, 0) [N m]: ``q`` (6,) gives (6,), (N, 6) gives (N, 6).
    fn gravity<'py>(
        &self,
        py: Python<'py>,
        q: Array<'py>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let b = batch(&q, "q", &[6])?;
        self.dynamics(py, &[&b.data], out_shape(&b, &[6]), 6, |r, ws, x, o| {
            o.copy_from_slice(gravity_torques(r, ws, &joints(x[0]))?.as_slice());
            Ok(())
        })
    }

    fn __repr__(&self) -> String {
        format!("Robot({:?})", self.robot.name())
    }
}

impl Robot {
    /// A kinematic kernel `f(robot, q, out)` writing a `side x side` matrix (row-major) per
    /// configuration of `q` ((6,) or (N, 6)).
    fn per_configuration<'py, F>(
        &self,
        py: Python<'py>,
        q: &Array<'py>,
        side: usize,
        f: F,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>>
    where
        F: Fn(&burnish::Robot, &Joints, &mut [f64]) + Sync,
    {
        let b = batch(q, "q", &[6])?;
        let shape = out_shape(&b, &[side, side]);
        let robot = &self.robot;
        let data: &[f64] = &b.data;
        let per = side * side;
        let out = py.detach(|| {
            let mut out = vec![0.0; b.count * per];
            map_items(&[data], 6, &mut out, per, |q, o| f(robot, &joints(q[0]), o));
            out
        });
        to_array(py, out, &shape)
    }

    /// A dynamics kernel over a batch, one [`Workspace`] per thread.
    fn dynamics<'py, F>(
        &self,
        py: Python<'py>,
        inputs: &[&[f64]],
        shape: Vec<usize>,
        per_out: usize,
        f: F,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>>
    where
        F: Fn(&burnish::Robot, &mut Workspace, &[&[f64]], &mut [f64]) -> burnish::Result<()> + Sync,
    {
        let robot = &self.robot;
        // The kernels fail only without inertial data: ask once, before the batch.
        let mut ws = Workspace::new();
        let zero = [0.0; 6];
        let mut probe = vec![0.0; per_out];
        f(robot, &mut ws, &vec![&zero[..]; inputs.len()], &mut probe).map_err(err)?;
        let count: usize = shape.iter().product::<usize>() / per_out;
        let out = py.detach(|| {
            let mut out = vec![0.0; count * per_out];
            let run = |first: usize, chunk: &mut [f64], ws: &mut Workspace| {
                let mut items: Vec<&[f64]> = Vec::with_capacity(inputs.len());
                for (i, o) in chunk.chunks_exact_mut(per_out).enumerate() {
                    let k = first + i;
                    items.clear();
                    items.extend(inputs.iter().map(|a| &a[6 * k..6 * (k + 1)]));
                    // Cannot fail: the robot has inertial data (checked above).
                    let _ = f(robot, ws, &items, o);
                }
            };
            if count >= PARALLEL_MIN {
                const CHUNK: usize = 1024;
                out.par_chunks_mut(CHUNK * per_out)
                    .enumerate()
                    .for_each_init(Workspace::new, |ws, (c, chunk)| run(c * CHUNK, chunk, ws));
            } else {
                run(0, &mut out, &mut ws);
            }
            out
        });
        // Finite inputs can still overflow (qd = 1e200 squares past f64): an error, as in the CLI,
        // not an array of NaN.
        if let Some(i) = out.iter().position(|x| !x.is_finite()) {
            let k = i / per_out;
            let at = if count == 1 {
                String::new()
            } else {
                format!(" of configuration {k}")
            };
            return Err(invalid(
                "dynamics",
                format!(
                    "the result{at} is {} (the inputs overflow the computation)",
                    out[i]
                ),
            ));
        }
        to_array(py, out, &shape)
    }
}

/// The inverse kinematics of a batch of N poses: a sequence of N arrays of shape (k_i, 6) [rad]
/// (``batch[i]``, ``len(batch)``, ``for sols in batch``), all rows of one read-only array
/// ``solutions`` (M, 6): pose ``i`` has rows ``offsets[i]:offsets[i + 1]``, ``counts[i]`` of them.
#[pyclass(module = "burnish", frozen)]
pub struct IkBatch {
    /// The solutions of poses `c * IK_CHUNK..`, `(m_c, 6)` each.
    chunks: Vec<Py<PyArray2<f64>>>,
    /// The global row of each chunk's first solution.
    bases: Vec<usize>,
    /// Global rows: pose `i` has `offsets[i]..offsets[i + 1]`.
    offsets: Vec<usize>,
}

/// Poses per chunk of a batch `ik`.
const IK_CHUNK: usize = 1024;

#[pymethods]
impl IkBatch {
    fn __len__(&self) -> usize {
        self.offsets.len() - 1
    }

    /// The solutions of pose ``i`` (negative counts from the end), shape (k, 6): a view.
    fn __getitem__<'py>(&self, py: Python<'py>, i: isize) -> PyResult<Bound<'py, PyAny>> {
        let n = self.__len__() as isize;
        let j = if i < 0 { i + n } else { i };
        if !(0..n).contains(&j) {
            return Err(pyo3::exceptions::PyIndexError::new_err(format!(
                "pose {i} out of range for a batch of {n}"
            )));
        }
        let (j, c) = (j as usize, j as usize / IK_CHUNK);
        let base = self.bases[c];
        let (a, z) = (self.offsets[j] - base, self.offsets[j + 1] - base);
        self.chunks[c]
            .bind(py)
            .get_item(PySlice::new(py, a as isize, z as isize, 1))
    }

    /// Every solution of every pose, shape (M, 6) [rad] (read-only; joined on access).
    #[getter]
    fn solutions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        if let [one] = &self.chunks[..] {
            return Ok(one.bind(py).clone().into_any());
        }
        let parts: Vec<_> = self.chunks.iter().map(|c| c.bind(py).clone()).collect();
        let all = py.import("numpy")?.call_method1("concatenate", (parts,))?;
        all.getattr("flags")?.setattr("writeable", false)?;
        Ok(all)
    }

    /// Where each pose's rows start in ``solutions``, shape (N + 1,).
    #[getter]
    fn offsets<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<i64>> {
        numpy::PyArray1::from_iter(py, self.offsets.iter().map(|&o| o as i64))
    }

    /// The number of solutions of each pose, shape (N,).
    #[getter]
    fn counts<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<i64>> {
        numpy::PyArray1::from_iter(py, self.offsets.windows(2).map(|w| (w[1] - w[0]) as i64))
    }

    fn __repr__(&self) -> String {
        format!(
            "IkBatch({} poses, {} solutions)",
            self.__len__(),
            self.offsets.last().copied().unwrap_or(0)
        )
    }
}
